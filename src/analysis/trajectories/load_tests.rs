use std::path::{Path, PathBuf};

use super::*;
use crate::analysis::trajectories::{synthesize_all, write_csv};

fn opts() -> LoadOptions {
    LoadOptions::default()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn assert_same(a: &Trajectory, b: &Trajectory) {
    assert_eq!(bits(&a.t_s), bits(&b.t_s));
    for d in 0..3 {
        assert_eq!(bits(&a.xyz_m[d]), bits(&b.xyz_m[d]), "axis {d}");
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The error text (with its context chain) of loading `text` as file `name`.
fn load_err(name: &str, text: &str, o: &LoadOptions) -> (String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), name, text);
    let err = format!("{:#}", load_trajectory(&path, o).unwrap_err());
    (err, path.display().to_string())
}

fn assert_err(name: &str, text: &str, o: &LoadOptions, needles: &[&str]) {
    let (err, path) = load_err(name, text, o);
    assert!(
        err.contains(&path),
        "message does not name the file {path}: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "expected '{n}' in: {err}");
    }
}

/// Whitespace text of the authors' format: x y z plus an extra column, 200 + `extra` rows.
fn authors_text(traj: &Trajectory, lead_rows: usize) -> String {
    let mut s = String::from("# x y z qw (a comment line, then a blank line)\n\n");
    for i in 0..lead_rows {
        s.push_str(&format!("9.0 9.0 9.0 {i}\n")); // rows before the last 200 are not used
    }
    for i in 0..traj.len() {
        s.push_str(&format!(
            "{}\t{}  {} 1.0 # row {i}\n",
            traj.xyz_m[0][i], traj.xyz_m[1][i], traj.xyz_m[2][i]
        ));
    }
    s.push_str("\n# trailing comment\n");
    s
}

#[test]
fn csv_round_trips_exactly() {
    let dir = tempfile::tempdir().unwrap();
    for traj in synthesize_all() {
        let path = dir.path().join(format!("{}.csv", traj.name));
        write_csv(&traj, &path).unwrap();
        let back = load_trajectory(&path, &opts()).unwrap();
        assert_eq!(back.name, traj.name);
        assert_same(&back, &traj);
    }
}

#[test]
fn authors_text_round_trips_and_uses_the_last_rows() {
    let dir = tempfile::tempdir().unwrap();
    let traj = &synthesize_all()[0];
    for (ext, lead) in [("txt", 0), ("dat", 57)] {
        let path = write(
            dir.path(),
            &format!("hide_rec_dmp.{ext}"),
            &authors_text(traj, lead),
        );
        let back = load_trajectory(&path, &opts()).unwrap();
        assert_eq!(back.name, "hide_rec_dmp");
        assert_same(&back, traj);
    }
}

#[test]
fn from_columns_round_trips_and_keeps_the_last_rows() {
    let traj = &synthesize_all()[3];
    let pad = |v: &Vec<f64>| [vec![1.0; 13], v.clone()].concat();
    let t: Vec<f64> = (0..213).map(|i| i as f64 / 100.0).collect();
    let back = from_columns(
        "unhide",
        "u.parquet",
        Some(t),
        pad(&traj.xyz_m[0]),
        pad(&traj.xyz_m[1]),
        pad(&traj.xyz_m[2]),
        &opts(),
    )
    .unwrap();
    assert_same(&back, traj);
    let back = from_columns(
        "u",
        "u",
        None,
        traj.xyz_m[0].clone(),
        traj.xyz_m[1].clone(),
        traj.xyz_m[2].clone(),
        &opts(),
    );
    assert_same(&back.unwrap(), traj);
}

#[test]
fn csv_accepts_short_names_any_order_extra_columns_and_no_time() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("label, Z ,\"y\",x\n");
    for i in 0..200 {
        text.push_str(&format!(
            "p{i},{},\"{}\",{}\n",
            -(i as f64),
            2.0 * i as f64,
            i as f64 / 8.0
        ));
        if i == 99 {
            text.push_str("   \n");
        }
    }
    let back = load_trajectory(&write(dir.path(), "short.csv", &text), &opts()).unwrap();
    assert_eq!(back.xyz_m[0][199], 199.0 / 8.0);
    assert_eq!(back.xyz_m[1][10], 20.0);
    assert_eq!(back.xyz_m[2][5], -5.0);
    assert_eq!(back.t_s[199], 1.99);
}

#[test]
fn non_numeric_cells_name_line_and_column() {
    // authors_text: line 1 comment, line 2 blank, line 3 first data row, which gets a bad z
    let text = authors_text(&synthesize_all()[1], 0);
    let text3 = text
        .lines()
        .enumerate()
        .map(|(i, l)| if i == 2 { "0.1 0.2 zz 1.0" } else { l })
        .collect::<Vec<_>>()
        .join("\n");
    assert_err(
        "a.txt",
        &text3,
        &opts(),
        &["line 3", "column 3", "\"zz\"", "not a number"],
    );
    let csv = "t_s,x_m,y_m,z_m\n0,0.1,0.2,0.3\n0.01,0.1,,0.3\n";
    assert_err("a.csv", csv, &opts(), &["line 3", "column 3", "empty cell"]);
    let csv = "t_s,x_m,y_m,z_m\n0,0.1,0.2,0.3\n0.01,0.1,0.2,1,5\n";
    assert_err("b.csv", csv, &opts(), &["line 3", "5 cells", "4 columns"]);
}

#[test]
fn nan_and_inf_are_rejected_with_their_line() {
    let rows: String = (0..200).map(|i| format!("{i}.0 1.0 2.0\n")).collect();
    let bad = rows.replacen("7.0 1.0 2.0", "7.0 nan 2.0", 1);
    assert_err("n.txt", &bad, &opts(), &["line 8", "y = NaN", "finite"]);
    let bad = rows.replacen("150.0 1.0 2.0", "150.0 1.0 -inf", 1);
    assert_err("i.dat", &bad, &opts(), &["line 151", "z = -inf", "finite"]);
    let csv: String = std::iter::once("x_m,y_m,z_m\n".to_string())
        .chain((0..200).map(|i| format!("{i},1,2\n")))
        .collect();
    assert_err(
        "i.csv",
        &csv.replacen("\n3,1,2", "\ninf,1,2", 1),
        &opts(),
        &["line 5", "x = inf"],
    );
    let err = from_columns(
        "p",
        "p.parquet",
        None,
        vec![0.0; 200],
        vec![f64::NAN; 200],
        vec![0.0; 200],
        &opts(),
    );
    let err = err.unwrap_err().to_string();
    assert!(
        err.contains("p.parquet") && err.contains("row 1") && err.contains("y = NaN"),
        "{err}"
    );
}

#[test]
fn too_few_columns_and_ragged_rows() {
    assert_err(
        "c.txt",
        "# header\n0.1 0.2\n",
        &opts(),
        &["line 2", "2 column(s)", "at least 3"],
    );
    let header = "x y z\n0.1 0.2 0.3\n";
    assert_err(
        "h.txt",
        header,
        &opts(),
        &["line 1, column 1", "\"x\"", "start with '#'"],
    );
    let ragged = "0.1 0.2 0.3 4\n0.1 0.2 0.3 4\n0.1 0.2 0.3\n";
    assert_err(
        "r.txt",
        ragged,
        &opts(),
        &["line 3", "3 columns", "line 1 has 4"],
    );
}

#[test]
fn too_few_rows_names_the_rows_found() {
    let rows: String = (0..150).map(|i| format!("{i} 1 2\n")).collect();
    assert_err(
        "f.txt",
        &format!("# c\n{rows}"),
        &opts(),
        &["150 data rows", "lines 2–151", "at least 200"],
    );
    let csv = "x_m,y_m,z_m\n1,2,3\n";
    assert_err(
        "f.csv",
        csv,
        &opts(),
        &["1 data rows", "line", "at least 200"],
    );
    let err = from_columns(
        "p",
        "p.parquet",
        None,
        vec![0.0; 5],
        vec![0.0; 5],
        vec![0.0; 5],
        &opts(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("p.parquet: 5 data rows"), "{err}");
}

#[test]
fn missing_and_duplicate_csv_columns() {
    assert_err(
        "m.csv",
        "t_s,x_m,z_m\n0,1,2\n",
        &opts(),
        &["line 1", "missing column(s) y_m", "[t_s, x_m, z_m]"],
    );
    assert_err(
        "m2.csv",
        "\n\nx,y\n0,1\n",
        &opts(),
        &["line 3", "missing column(s) z_m", "[x, y]"],
    );
    assert_err(
        "m3.csv",
        "t_s\n0\n",
        &opts(),
        &["line 1", "missing column(s) x_m, y_m, z_m"],
    );
    assert_err(
        "d.csv",
        "x_m,y_m,z_m,x_m\n",
        &opts(),
        &["line 1", "appears twice"],
    );
    assert_err(
        "b.csv",
        "x_m,x,y_m,z_m\n",
        &opts(),
        &["line 1", "both \"x_m\" and \"x\""],
    );
}

#[test]
fn empty_files() {
    assert_err("e.csv", "", &opts(), &["line 1", "empty", "x_m,y_m,z_m"]);
    assert_err(
        "e.txt",
        "",
        &opts(),
        &["line 1", "empty", "at least 200 rows"],
    );
    assert_err(
        "e2.txt",
        "# only\n\n   # comments\n",
        &opts(),
        &["line 4", "end of file"],
    );
}

#[test]
fn not_utf8_and_unknown_extension() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("b.txt");
    std::fs::write(&path, b"0.1 0.2 0.3\n0.1 \xff 0.3\n").unwrap();
    let err = load_trajectory(&path, &opts()).unwrap_err().to_string();
    assert!(
        err.contains(&path.display().to_string())
            && err.contains("line 2")
            && err.contains("UTF-8"),
        "{err}"
    );
    assert_err("a.json", "{}", &opts(), &["unsupported", ".json"]);
    let err = load_trajectory(&dir.path().join("missing.csv"), &opts())
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing.csv"), "{err}");
}

#[test]
fn time_column_must_increase_and_match_the_rate() {
    let mk = |f: &dyn Fn(usize) -> f64| -> String {
        std::iter::once("t_s,x_m,y_m,z_m\n".to_string())
            .chain((0..200).map(|i| format!("{},1,2,3\n", f(i))))
            .collect()
    };
    assert_err(
        "t.csv",
        &mk(&|i| if i == 50 { 0.49 } else { i as f64 / 100.0 }),
        &opts(),
        &["line 52", "strictly increasing"],
    );
    // A 200 Hz recording read with the default (one row per 10 ms bin): rejected, not silently stretched.
    assert_err(
        "t2.csv",
        &mk(&|i| i as f64 / 200.0),
        &opts(),
        &["line", "uniform 100 Hz grid", "sample_rate_hz"],
    );
    // Small jitter (< half a period) is accepted.
    let dir = tempfile::tempdir().unwrap();
    let jitter = mk(&|i| i as f64 / 100.0 + if i % 2 == 0 { 0.002 } else { -0.002 });
    assert!(load_trajectory(&write(dir.path(), "j.csv", &jitter), &opts()).is_ok());
}

/// A linear function x(t) = a + b·t sampled at `rate_hz` for `rows` rows (t = row / rate).
fn linear_columns(rows: usize, rate_hz: f64) -> (Vec<f64>, [Vec<f64>; 3]) {
    let t: Vec<f64> = (0..rows).map(|j| j as f64 / rate_hz).collect();
    let f = |a: f64, b: f64| t.iter().map(|&t| a + b * t).collect::<Vec<f64>>();
    let xyz = [f(0.4, -0.03), f(0.6, 0.01), f(0.1, -0.09)];
    (t, xyz)
}

#[test]
fn resampling_200hz_linear_recording_gives_exact_values() {
    let rows = 451;
    let (t, xyz) = linear_columns(rows, 200.0);
    let o = LoadOptions {
        sample_rate_hz: Some(200.0),
        ..opts()
    };
    let traj = from_columns(
        "lin",
        "lin",
        Some(t.clone()),
        xyz[0].clone(),
        xyz[1].clone(),
        xyz[2].clone(),
        &o,
    )
    .unwrap();
    assert_eq!(traj.len(), 200);
    // Output sample k sits at t = T − (199 − k)/100 with T = 450/200 = 2.25 s, i.e. on input row 450 − 2(199 − k).
    for k in 0..200 {
        let row = rows - 1 - 2 * (199 - k);
        for (d, (out, input)) in traj.xyz_m.iter().zip(&xyz).enumerate() {
            assert_eq!(out[k], input[row], "k {k} axis {d}");
        }
        let t_k = 2.25 - (199 - k) as f64 / 100.0;
        let expect = 0.4 - 0.03 * t_k;
        assert!(
            (traj.xyz_m[0][k] - expect).abs() <= 1e-15,
            "k {k}: {} vs {expect}",
            traj.xyz_m[0][k]
        );
        assert_eq!(traj.t_s[k], k as f64 / 100.0);
    }
}

#[test]
fn resampling_interpolates_between_rows() {
    // 250 Hz: output times fall between input rows (2.5 rows per bin); 50 Hz: upsampling.
    for (rate, rows) in [(250.0, 600), (50.0, 101)] {
        let (t, xyz) = linear_columns(rows, rate);
        let o = LoadOptions {
            sample_rate_hz: Some(rate),
            ..opts()
        };
        let traj = from_columns(
            "lin",
            "lin",
            Some(t),
            xyz[0].clone(),
            xyz[1].clone(),
            xyz[2].clone(),
            &o,
        )
        .unwrap();
        let end_s = (rows - 1) as f64 / rate;
        for k in 0..200 {
            let t_k = end_s - (199 - k) as f64 / 100.0;
            for (d, (a, b)) in [(0.4, -0.03), (0.6, 0.01), (0.1, -0.09)]
                .into_iter()
                .enumerate()
            {
                let expect = a + b * t_k;
                // linear interpolation of a linear function is exact up to rounding of a few ulps
                assert!(
                    (traj.xyz_m[d][k] - expect).abs() <= 1e-14,
                    "rate {rate} k {k} d {d}: {} vs {expect}",
                    traj.xyz_m[d][k]
                );
            }
        }
    }
}

#[test]
fn resampling_needs_enough_rows() {
    let (t, xyz) = linear_columns(398, 200.0); // 397 / 200 s < 199 / 100 s
    let o = LoadOptions {
        sample_rate_hz: Some(200.0),
        ..opts()
    };
    let err = from_columns(
        "lin",
        "short.parquet",
        Some(t),
        xyz[0].clone(),
        xyz[1].clone(),
        xyz[2].clone(),
        &o,
    );
    let err = err.unwrap_err().to_string();
    assert!(
        err.contains("short.parquet")
            && err.contains("398 data rows")
            && err.contains("at least 399"),
        "{err}"
    );
    let (t, xyz) = linear_columns(399, 200.0);
    assert!(from_columns(
        "lin",
        "ok",
        Some(t),
        xyz[0].clone(),
        xyz[1].clone(),
        xyz[2].clone(),
        &o
    )
    .is_ok());
}

#[test]
fn resampling_from_text_file_uses_the_same_rule() {
    let dir = tempfile::tempdir().unwrap();
    let (_, xyz) = linear_columns(420, 200.0);
    let text: String = (0..420)
        .map(|j| format!("{} {} {}\n", xyz[0][j], xyz[1][j], xyz[2][j]))
        .collect();
    let path = write(dir.path(), "r.txt", &text);
    let o = LoadOptions {
        sample_rate_hz: Some(200.0),
        ..opts()
    };
    let traj = load_trajectory(&path, &o).unwrap();
    for k in 0..200 {
        assert_eq!(traj.xyz_m[1][k], xyz[1][419 - 2 * (199 - k)]);
    }
    // equal rates = no resampling: plain last 200 rows
    let o = LoadOptions {
        sample_rate_hz: Some(100.0),
        ..opts()
    };
    assert_eq!(load_trajectory(&path, &o).unwrap().xyz_m[1][0], xyz[1][220]);
}

#[test]
fn bad_options_and_mismatched_columns() {
    let v = vec![0.0; 200];
    for o in [
        LoadOptions {
            n_samples: 0,
            ..opts()
        },
        LoadOptions {
            bin_rate_hz: 0.0,
            ..opts()
        },
        LoadOptions {
            sample_rate_hz: Some(f64::NAN),
            ..opts()
        },
    ] {
        assert!(from_columns("a", "src", None, v.clone(), v.clone(), v.clone(), &o).is_err());
    }
    let err = from_columns(
        "a",
        "src",
        None,
        v.clone(),
        vec![0.0; 3],
        v.clone(),
        &opts(),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("src") && err.contains("y has 3 rows"), "{err}");
}
