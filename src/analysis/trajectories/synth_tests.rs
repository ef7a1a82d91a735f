use super::*;
use crate::analysis::trajectories::{
    load_trajectory, LoadOptions, BIN_RATE_HZ, N_SAMPLES, TRAJECTORY_NAMES,
};

fn table() -> ViaPointTable {
    builtin_via_points().unwrap()
}

#[test]
fn builtin_table_is_valid_and_in_paper_order() {
    let table = table();
    assert_eq!(table.n_samples, N_SAMPLES);
    assert_eq!(table.sample_rate_hz, BIN_RATE_HZ);
    let names: Vec<&str> = table.trajectories.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, TRAJECTORY_NAMES);
}

#[test]
fn synthesis_is_deterministic_and_shaped() {
    let a = synthesize_all();
    let b = synthesize_all();
    assert_eq!(a.len(), 7);
    for (ta, tb) in a.iter().zip(&b) {
        assert_eq!(ta.len(), N_SAMPLES);
        assert_eq!(
            ta.t_s.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            tb.t_s.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        for d in 0..3 {
            assert_eq!(ta.xyz_m[d].len(), N_SAMPLES);
            let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&ta.xyz_m[d]),
                bits(&tb.xyz_m[d]),
                "{} axis {d}",
                ta.name
            );
            assert!(ta.xyz_m[d].iter().all(|v| v.is_finite()));
        }
        for (i, t) in ta.t_s.iter().enumerate() {
            assert_eq!(*t, i as f64 / 100.0);
        }
    }
}

#[test]
fn knots_inside_the_window_are_hit_exactly() {
    let table = table();
    let trajs = synthesize_table(&table);
    let mut checked = 0;
    for (spec, traj) in table.trajectories.iter().zip(&trajs) {
        for d in 0..3 {
            for knot in spec.knots(d) {
                if (0..N_SAMPLES as i64).contains(&knot.step) {
                    assert_eq!(
                        traj.xyz_m[d][knot.step as usize], knot.value_m,
                        "{} axis {d} step {}",
                        spec.name, knot.step
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 21, "only {checked} knots inside the window");
}

#[test]
fn held_before_first_and_after_last_knot() {
    let knots = [
        Knot {
            step: 10,
            value_m: 0.5,
        },
        Knot {
            step: 20,
            value_m: -0.25,
        },
    ];
    assert_eq!(axis_position_m(&knots, 0.0), 0.5);
    assert_eq!(axis_position_m(&knots, 10.0), 0.5);
    assert_eq!(axis_position_m(&knots, 20.0), -0.25);
    assert_eq!(axis_position_m(&knots, 199.0), -0.25);
    // Midpoint of a minimum-jerk segment: s(1/2) = 1/2 exactly.
    assert_eq!(axis_position_m(&knots, 15.0), 0.125);
    // A constant segment stays exactly constant.
    let hold = [
        Knot {
            step: 0,
            value_m: 0.6198,
        },
        Knot {
            step: 7,
            value_m: 0.6198,
        },
    ];
    for i in 0..=7 {
        assert_eq!(axis_position_m(&hold, i as f64), 0.6198);
    }
}

#[test]
fn blend_matches_closed_form_polynomial() {
    for k in 0..=100 {
        let tau = k as f64 / 100.0;
        let expected = 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5);
        // both evaluations round to within a few ulps of the sum of the terms' magnitudes
        let scale = 10.0 * tau.powi(3) + 15.0 * tau.powi(4) + 6.0 * tau.powi(5);
        assert!(
            (min_jerk_blend(tau) - expected).abs() <= 8.0 * f64::EPSILON * scale,
            "tau {tau}"
        );
    }
    assert_eq!(min_jerk_blend(0.0), 0.0);
    assert_eq!(min_jerk_blend(1.0), 1.0);
}

/// At both ends of every segment velocity and acceleration vanish. With p(a + h) − p(a) = Δ·s(h/T) and
/// s(τ) ≤ 10τ³, s(2τ) − 2s(τ) ≤ 60τ³, one-sided differences at step size h are bounded by
/// |v| ≤ 10|Δ|h²/T³ and |a| ≤ 60|Δ|h/T³ (per step, per step²), so they go to zero as h → 0, whereas
/// mid-segment the speed is 1.875|Δ|/T (a linear blend would give |Δ|/T at the ends and fail).
#[test]
fn segments_start_and_end_at_rest() {
    let table = table();
    let mut segments = 0;
    for spec in &table.trajectories {
        for d in 0..3 {
            let knots = spec.knots(d);
            for w in knots.windows(2) {
                let (a, b) = (w[0].step as f64, w[1].step as f64);
                let (big_t, delta) = (b - a, w[1].value_m - w[0].value_m);
                let p = |s: f64| axis_position_m(knots, s);
                for h in [0.1, 0.01] {
                    // rounding of positions ~1e-16 m, amplified by 1/h and 1/h²
                    let v_tol = 10.0 * delta.abs() * h * h / big_t.powi(3) + 4e-16 / h;
                    let a_tol = 60.0 * delta.abs() * h / big_t.powi(3) + 8e-16 / (h * h);
                    let v_start = (p(a + h) - p(a)) / h;
                    let v_end = (p(b) - p(b - h)) / h;
                    let acc_start = (p(a + 2.0 * h) - 2.0 * p(a + h) + p(a)) / (h * h);
                    let acc_end = (p(b) - 2.0 * p(b - h) + p(b - 2.0 * h)) / (h * h);
                    let what = format!("{} axis {d} segment {a}..{b} h {h}", spec.name);
                    assert!(
                        v_start.abs() <= v_tol && v_end.abs() <= v_tol,
                        "{what}: v {v_start} {v_end} > {v_tol}"
                    );
                    assert!(
                        acc_start.abs() <= a_tol && acc_end.abs() <= a_tol,
                        "{what}: a {acc_start} {acc_end}"
                    );
                }
                // Peak speed at the midpoint: 1.875 Δ / T (central difference, error O(h²)).
                let (m, h) = ((a + b) / 2.0, 1e-3);
                let v_mid = (p(m + h) - p(m - h)) / (2.0 * h);
                let v_peak = 1.875 * delta / big_t;
                assert!(
                    (v_mid - v_peak).abs() <= 1e-6 * delta.abs().max(1e-3),
                    "{}: {v_mid} vs {v_peak}",
                    spec.name
                );
                segments += 1;
            }
        }
    }
    assert!(segments >= 40);
}

#[test]
fn every_trajectory_stays_inside_its_picture_range() {
    let table = table();
    for (spec, traj) in table.trajectories.iter().zip(synthesize_table(&table)) {
        for d in 0..3 {
            let [lo, hi] = spec.plot_range_m.axis(d);
            let (min, max) = traj.xyz_m[d]
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
            assert!(
                lo <= min && max <= hi,
                "{} axis {d}: samples [{min}, {max}] outside [{lo}, {hi}]",
                spec.name
            );
        }
    }
}

/// The committed CSVs under data/trajectories/ are exactly what the generator writes now.
#[test]
fn committed_csvs_match_the_generator() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/trajectories");
    for (index, traj) in synthesize_all().iter().enumerate() {
        let path = dir.join(csv_file_name(index, &traj.name));
        let loaded = load_trajectory(&path, &LoadOptions::default()).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&loaded.t_s), bits(&traj.t_s), "{}", path.display());
        for d in 0..3 {
            assert_eq!(
                bits(&loaded.xyz_m[d]),
                bits(&traj.xyz_m[d]),
                "{} axis {d}",
                path.display()
            );
        }
    }
}

#[test]
fn write_synthetic_csvs_names_files_by_index_and_name() {
    let dir = tempfile::tempdir().unwrap();
    let paths = write_synthetic_csvs(dir.path(), None, TrajectoryExtension::Stretch, 1).unwrap();
    let names: Vec<String> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    let expected: Vec<String> = TRAJECTORY_NAMES
        .iter()
        .enumerate()
        .map(|(i, n)| format!("{i}_{n}.csv"))
        .collect();
    assert_eq!(names, expected);
}

fn spec_text(body: &str) -> String {
    format!(
        "n_samples = 200\nsample_rate_hz = 100.0\n[[trajectory]]\nindex = 0\nname = \"a\"\n\
         plot_range_m = {{ x = [0, 1], y = [0, 1], z = [0, 1] }}\n{body}"
    )
}

#[test]
fn bad_tables_are_rejected_with_reasons() {
    let ok = spec_text("x = [[0, 0.1]]\ny = [[0, 0.2]]\nz = [[0, 0.3], [10, 0.4]]\n");
    assert!(parse_via_points(&ok, "t.toml").is_ok());
    let cases = [
        (
            spec_text("x = [[0, 0.1], [0, 0.2]]\ny = [[0, 0.2]]\nz = [[0, 0.3]]\n"),
            "strictly increasing",
        ),
        (
            spec_text("x = []\ny = [[0, 0.2]]\nz = [[0, 0.3]]\n"),
            "no knots",
        ),
        (
            spec_text("x = [[0, nan]]\ny = [[0, 0.2]]\nz = [[0, 0.3]]\n"),
            "finite",
        ),
        (
            spec_text("y = [[0, 0.2]]\nz = [[0, 0.3]]\n"),
            "not a valid via-point table",
        ),
        (
            spec_text("x = [[0, 0.1]]\ny = [[0, 0.2]]\nz = [[0, 0.3]]\nw = 1\n"),
            "not a valid via-point table",
        ),
        (
            spec_text("x = [[0, 0.1]]\ny = [[0, 0.2]]\nz = [[0, 0.3]]\n")
                .replace("index = 0", "index = 3"),
            "index = 3",
        ),
        (
            spec_text("x = [[0, 0.1]]\ny = [[0, 0.2]]\nz = [[0, 0.3]]\n")
                .replace("x = [0, 1]", "x = [1, 0]"),
            "lo < hi",
        ),
    ];
    for (text, needle) in cases {
        let err = format!("{:#}", parse_via_points(&text, "t.toml").unwrap_err());
        assert!(
            err.contains("t.toml") && err.contains(needle),
            "expected '{needle}' in: {err}"
        );
    }
}

#[test]
fn a_longer_movement_passes_the_same_knots_at_the_stretched_times() {
    // The table's own length and rate: exactly the 2-s stand-ins.
    assert_eq!(synthesize_stretched(200, 100.0), synthesize_all());
    // 4 s: sample 2j is the 2-s sample j, bit for bit; odd samples lie between.
    let two = synthesize_all();
    let four = synthesize_stretched(400, 100.0);
    for (a, b) in two.iter().zip(&four) {
        assert_eq!(b.len(), 400);
        assert_eq!(b.t_s[399], 3.99);
        for d in 0..3 {
            for j in 0..200 {
                assert_eq!(
                    b.xyz_m[d][2 * j].to_bits(),
                    a.xyz_m[d][j].to_bits(),
                    "{} {d} {j}",
                    a.name
                );
            }
        }
    }
    // A movement of 8 s written as files has 800 rows per file.
    let dir = tempfile::tempdir().unwrap();
    let paths =
        write_synthetic_csvs(dir.path(), Some(8.0), TrajectoryExtension::Stretch, 1).unwrap();
    let text = std::fs::read_to_string(&paths[0]).unwrap();
    assert_eq!(text.lines().count(), 801);
    let e = write_synthetic_csvs(dir.path(), Some(0.005), TrajectoryExtension::Stretch, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--seconds 0.005"), "{e}");
}

#[test]
fn a_continued_movement_keeps_the_first_two_seconds_and_the_pace() {
    let two = synthesize_all();
    // The table's own length: exactly the 2-s stand-ins, whatever the seed.
    for seed in [1, 2, 99] {
        assert_eq!(synthesize_continued(200, 100.0, seed), two);
    }
    let eight = synthesize_continued(800, 100.0, 1);
    assert_eq!(eight, synthesize_continued(800, 100.0, 1), "seeded");
    assert_ne!(
        eight,
        synthesize_continued(800, 100.0, 2),
        "another seed, other knots"
    );
    assert_ne!(eight, synthesize_stretched(800, 100.0));
    let table = table();
    for ((spec, a), b) in table.trajectories.iter().zip(&two).zip(&eight) {
        assert_eq!(b.len(), 800);
        for d in 0..3 {
            // The first 2 s bit for bit.
            for j in 0..200 {
                assert_eq!(
                    b.xyz_m[d][j].to_bits(),
                    a.xyz_m[d][j].to_bits(),
                    "{} {d}",
                    a.name
                );
            }
            // Inside the picture's box (reflected at its edges), or between it and the table's
            // last knot where that lies beyond the table's end outside the box (put_on_top's x).
            let last = spec.knots(d).last().unwrap().value_m;
            let [lo, hi] = spec.plot_range_m.axis(d);
            let (lo, hi) = (lo.min(last), hi.max(last));
            let tail = &b.xyz_m[d][200..];
            assert!(
                tail.iter().all(|&v| v >= lo - 1e-12 && v <= hi + 1e-12),
                "{} {d}",
                a.name
            );
            // No faster than the axis's fastest segment in the table: a minimum-jerk segment
            // of distance D over T steps peaks at 15/8 · D / T per step.
            let knots = spec.knots(d);
            let peak = knots
                .windows(2)
                .map(|w| {
                    1.875 * (w[1].value_m - w[0].value_m).abs() / (w[1].step - w[0].step) as f64
                })
                .fold(0.0, f64::max);
            let fastest = b.xyz_m[d][199..]
                .windows(2)
                .map(|w| (w[1] - w[0]).abs())
                .fold(0.0, f64::max);
            assert!(
                fastest <= peak + 1e-12,
                "{} {d}: {fastest} > {peak}",
                a.name
            );
            if knots.len() == 1 {
                assert!(
                    tail.iter().all(|&v| v == knots[0].value_m),
                    "a held axis stays"
                );
            }
        }
    }
    // More knots, not slower ones: over 8 s the targets move about four times as far as in 2 s
    // (summed over the seven targets and three axes; stretching keeps the same distance).
    let travelled = |ts: &[Trajectory]| -> f64 {
        ts.iter()
            .flat_map(|t| t.xyz_m.iter())
            .map(|x| x.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>())
            .sum()
    };
    let (t2, t8, s8) = (
        travelled(&two),
        travelled(&eight),
        travelled(&synthesize_stretched(800, 100.0)),
    );
    // (The stretched 8 s reach table step 799 / 4 = 199.75, the 2-s samples step 199: a
    // quarter step more of the same path.)
    assert!(
        (s8 - t2).abs() < 1e-3 * t2,
        "stretching keeps the path: {s8} vs {t2}"
    );
    // Four times the time, four times the way (4.05 × with seed 1, as docs/model.md §12.4 says).
    assert!(
        t8 > 4.0 * t2 && t8 < 4.1 * t2,
        "continuing lengthens it: {t8} vs {t2}"
    );
}

#[test]
fn the_continued_stand_ins_are_written_as_files() {
    let dir = tempfile::tempdir().unwrap();
    let paths =
        write_synthetic_csvs(dir.path(), Some(4.0), TrajectoryExtension::Continue, 1).unwrap();
    assert_eq!(paths.len(), 7);
    let opts = LoadOptions {
        n_samples: 400,
        ..LoadOptions::default()
    };
    let read = load_trajectory(&paths[5], &opts).unwrap();
    let want = &synthesize_continued(400, 100.0, 1)[5];
    for d in 0..3 {
        for (a, b) in read.xyz_m[d].iter().zip(&want.xyz_m[d]) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }
}
