//! The read-out on the real pipeline (default config): shapes and invariants of every artifact
//! of `readout[net]` and `readout_summary`; the least-squares cells' NRMSEs against numpy and
//! every statistic against scipy (`tests/vectors/readout/paper_networks.json`, made from this
//! pipeline's spikes by `tools/readout_paper_vectors.py`); NRMSE and smoothing against their
//! closed forms; the figures; and a snapshot of every reported number.

use crate::common::*;

use std::collections::BTreeMap;

use aniso::numbers::Numbers;
use aniso::table::Table;
use serde_json::Value;

const NETS: [&str; 2] = ["anisotropic", "random"];
const TASKS: [&str; 2] = ["representation", "generalisation"];
const READOUTS: [&str; 2] = ["reservoir", "pool"];
const DIMS: [&str; 3] = ["x", "y", "z"];

/// `v` to `digits` significant digits, as text (snapshots hold what is reported, not noise).
fn sig(v: f64, digits: usize) -> String {
    format!("{v:.*e}", digits - 1)
}

type Key = (String, String, u32, String);
/// Targets, predictions and smoothed predictions of one output, in bin order.
type Output3 = (Vec<f64>, Vec<f64>, Vec<f64>);

/// (task, readout, trajectory, dim) → (targets, predictions, smoothed) in bin order.
fn series_by_output(t: &Table) -> BTreeMap<Key, Output3> {
    let (task, readout, dim) = (
        t.strs("task").unwrap(),
        t.strs("readout").unwrap(),
        t.strs("dim").unwrap(),
    );
    let (traj, bin) = (t.u32s("trajectory").unwrap(), t.u32s("bin").unwrap());
    let (target, pred, smooth) = (
        t.f64s("target_m").unwrap(),
        t.f64s("prediction_m").unwrap(),
        t.f64s("smoothed_m").unwrap(),
    );
    let mut out: BTreeMap<Key, Output3> = BTreeMap::new();
    for i in 0..t.n_rows() {
        let e = out
            .entry((task[i].clone(), readout[i].clone(), traj[i], dim[i].clone()))
            .or_default();
        assert_eq!(
            bin[i] as usize,
            e.0.len(),
            "bins of {:?} are not 0, 1, … in order",
            (&task[i], &readout[i], traj[i], &dim[i])
        );
        e.0.push(target[i]);
        e.1.push(pred[i]);
        e.2.push(smooth[i]);
    }
    out
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    (
        m,
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt(),
    )
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-13 * b.abs().max(1e-300)
}

fn range(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - v.iter().cloned().fold(f64::INFINITY, f64::min)
}

/// The paper's NRMSE: RMSE over the range (max − min) of the target.
fn nrmse_closed_form(target: &[f64], pred: &[f64]) -> f64 {
    let mse = target
        .iter()
        .zip(pred)
        .map(|(t, p)| (t - p).powi(2))
        .sum::<f64>()
        / target.len() as f64;
    mse.sqrt() / range(target)
}

/// Savitzky–Golay (21, 1) with scipy's `mode="interp"` in closed form: inside, the value of the
/// least-squares line through 21 points at their centre is their mean; the first and last 10
/// points take the line through the first / last 21 points.
fn savgol_21_1(y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let line = |start: usize, at: usize| {
        let xs: Vec<f64> = (0..21).map(|k| k as f64).collect();
        let w = &y[start..start + 21];
        let (mx, my) = (10.0, w.iter().sum::<f64>() / 21.0);
        let slope = xs
            .iter()
            .zip(w)
            .map(|(x, v)| (x - mx) * (v - my))
            .sum::<f64>()
            / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
        my + slope * (at as f64 - mx)
    };
    (0..n)
        .map(|i| match i {
            i if i < 10 => line(0, i),
            i if i >= n - 10 => line(n - 21, i - (n - 21)),
            i => y[i - 10..=i + 10].iter().sum::<f64>() / 21.0,
        })
        .collect()
}

fn paper_vectors() -> Value {
    let path = vectors_dir().join("readout/paper_networks.json");
    serde_json::from_str(&std::fs::read_to_string(&path).expect("paper_networks.json")).unwrap()
}

/// |a − e| ≤ tol · max(|e|, 1e-300).
fn rel_close(a: f64, e: f64, tol: f64) -> bool {
    (a - e).abs() <= tol * e.abs().max(1e-300)
}

#[test]
fn readout_artifacts_are_consistent_and_every_number_is_pinned() {
    let ws = paper_run().copy();
    let out = ws.aniso(&["run", "readout_summary"]);
    assert!(out.status.success(), "{}\n{}", stdout(&out), stderr(&out));

    let targets = ws.artifact("trajectories", "targets.parquet");
    let (tk, tx, ty, tz) = (
        targets.u32s("trajectory").unwrap(),
        targets.f64s("x_m").unwrap(),
        targets.f64s("y_m").unwrap(),
        targets.f64s("z_m").unwrap(),
    );
    let target_of = |traj: u32, d: usize| -> Vec<f64> {
        (0..targets.n_rows())
            .filter(|&i| tk[i] == traj)
            .map(|i| [tx[i], ty[i], tz[i]][d])
            .collect()
    };

    let vectors = paper_vectors();
    let mut snapshot: BTreeMap<String, String> = BTreeMap::new();
    let mut nrmse_of: BTreeMap<(String, String, String), Vec<f64>> = BTreeMap::new();
    for net in NETS {
        let dir = format!("readout-{net}");
        let preds = ws.artifact(&dir, "predictions.parquet");
        assert_eq!(preds.n_rows(), 2 * 2 * 7 * 3 * 200);
        let series = series_by_output(&preds);
        assert_eq!(series.len(), 2 * 2 * 7 * 3);
        for ((task, readout, traj, dim), (target, pred, smooth)) in &series {
            let d = DIMS.iter().position(|x| x == dim).unwrap();
            assert_eq!(
                target,
                &target_of(*traj, d),
                "{net} {task} {readout}: targets are the trajectories stage's"
            );
            assert!(pred.iter().all(|v| v.is_finite()));
            let closed = savgol_21_1(pred);
            let err = smooth
                .iter()
                .zip(&closed)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                err <= 1e-12 * range(pred).max(1e-3),
                "{net} {task} {readout}: smoothing is Savitzky–Golay (21, 1) of the prediction ({err:e})"
            );
        }

        let nrmse = ws.artifact(&dir, "nrmse.parquet");
        assert_eq!(nrmse.n_rows(), 84);
        let (task, readout, dim) = (
            nrmse.strs("task").unwrap(),
            nrmse.strs("readout").unwrap(),
            nrmse.strs("dim").unwrap(),
        );
        let (traj, value) = (
            nrmse.u32s("trajectory").unwrap(),
            nrmse.f64s("nrmse").unwrap(),
        );
        for i in 0..84 {
            let (t, p, _) =
                &series[&(task[i].clone(), readout[i].clone(), traj[i], dim[i].clone())];
            assert!(
                close(value[i], nrmse_closed_form(t, p)),
                "NRMSE = RMSE / range of the target: {} vs {}",
                value[i],
                nrmse_closed_form(t, p)
            );
            nrmse_of
                .entry((net.into(), task[i].clone(), readout[i].clone()))
                .or_default()
                .push(value[i]);
        }

        let numbers = Numbers::from_table(&ws.artifact(&dir, "numbers.parquet")).unwrap();
        let n = aniso::config::Net::parse(net);
        for task in TASKS {
            for readout in READOUTS {
                let v = &nrmse_of[&(net.to_string(), task.to_string(), readout.to_string())];
                assert_eq!(v.len(), 21);
                let (m, sd) = mean_sd(v);
                let cell = format!("{task}_{readout}");
                let got_m = numbers.get(&format!("nrmse_mean_{cell}"), n, "").unwrap();
                let got_sd = numbers.get(&format!("nrmse_sd_{cell}"), n, "").unwrap();
                assert!(
                    close(got_m, m) && close(got_sd, sd),
                    "{net} {cell}: mean ± population SD over 21"
                );
                snapshot.insert(format!("{net}/nrmse_mean_{cell}"), sig(m, 4));
                snapshot.insert(format!("{net}/nrmse_sd_{cell}"), sig(sd, 3));
            }
        }
        // The least-squares cells against numpy, fitted from the same spikes.
        let expected = &vectors["networks"][net];
        for (cell, want) in expected["cells"].as_object().unwrap() {
            let (task, readout) = cell.split_once('_').unwrap();
            let got = &nrmse_of[&(net.to_string(), task.to_string(), readout.to_string())];
            let want: Vec<f64> = want["nrmse"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            let worst = got
                .iter()
                .zip(&want)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-11,
                "{net} {cell}: max |NRMSE − numpy's| = {worst:e}"
            );
        }
        // Every statistic against scipy on the stage's own NRMSEs.
        let name = |s: &str| format!("{s}_generalisation_reservoir_vs_pool");
        let want = &expected["reservoir_vs_pool"];
        for (stat, conv, key) in [
            ("ttest_t", "", "ttest_t"),
            ("ttest_p", "", "ttest_p"),
            ("mwu_U", "paper", "mwu_U_paper"),
            ("mwu_p", "paper", "mwu_p_paper"),
            ("mwu_U", "modern", "mwu_U_modern"),
            ("mwu_p", "modern", "mwu_p_modern"),
        ] {
            let got = numbers
                .get(&name(stat), n, conv)
                .unwrap_or_else(|| panic!("{net}: {} [{conv}] missing", name(stat)));
            let e = want[key].as_f64().unwrap();
            // U is a count (or half-count with ties): exact.
            let ok = if stat.ends_with("_U") {
                got == e
            } else {
                rel_close(got, e, 1e-10)
            };
            assert!(ok, "{net} {} [{conv}]: {got:e} vs scipy {e:e}", name(stat));
            let shown = if stat.ends_with("_U") {
                format!("{got}")
            } else {
                sig(got, 4)
            };
            snapshot.insert(
                format!(
                    "{net}/{}{}",
                    name(stat),
                    if conv.is_empty() {
                        String::new()
                    } else {
                        format!(" [{conv}]")
                    }
                ),
                shown,
            );
        }
        assert_eq!(numbers.rows.len(), 8 + 6, "{net}: no unexpected numbers");

        let fits = ws.artifact(&dir, "fits.parquet");
        let (ft, fr, fm, fs) = (
            fits.strs("task").unwrap(),
            fits.strs("readout").unwrap(),
            fits.strs("method").unwrap(),
            fits.strs("solver").unwrap(),
        );
        let (rows, feats, sweeps) = (
            fits.u32s("train_rows").unwrap(),
            fits.u32s("features").unwrap(),
            fits.u32s("sweeps_max").unwrap(),
        );
        for i in 0..4 {
            let en = ft[i] == "generalisation" && fr[i] == "reservoir";
            assert_eq!(
                fm[i],
                if en { "elastic_net" } else { "lstsq" },
                "the authors' methods (docs/model.md §6.2)"
            );
            assert_eq!(
                rows[i],
                if ft[i] == "representation" {
                    5000
                } else {
                    4800
                }
            );
            assert_eq!(feats[i], if fr[i] == "reservoir" { 3601 } else { 73 });
            if en {
                assert!(sweeps[i] >= 1 && sweeps[i] <= 50);
            }
            // The fast path's certificate holds on both paper networks (else the stage falls
            // back to a ~1-minute SVD; see src/analysis/readout/lstsq.rs).
            if ft[i] == "representation" && fr[i] == "reservoir" {
                assert_eq!(fs[i], "qr", "{net}: certified QR path expected");
            }
            let (rank, converged) = (
                fits.u32s("rank").unwrap()[i],
                fits.u32s("converged_outputs").unwrap()[i],
            );
            if !en {
                let want =
                    &vectors["networks"][net]["cells"][format!("{}_{}", ft[i], fr[i])]["rank"];
                assert_eq!(
                    u64::from(rank),
                    want.as_u64().unwrap(),
                    "{net} {} {}: numpy's rank",
                    ft[i],
                    fr[i]
                );
            }
            let detail = if en {
                format!("sweeps {}, converged {converged}/21", sweeps[i])
            } else {
                format!("rank {rank}")
            };
            snapshot.insert(
                format!("{net}/fit {} {}", ft[i], fr[i]),
                format!("{} {}: {detail}", fm[i], fs[i]),
            );
        }
    }

    let summary = Numbers::from_table(&ws.artifact("readout_summary", "numbers.parquet")).unwrap();
    assert_eq!(summary.rows.len(), 8);
    for task in TASKS {
        for readout in READOUTS {
            for stat in ["t", "p"] {
                let name = format!("ttest_{stat}_{task}_{readout}_random_vs_anisotropic");
                let got = summary
                    .get(&name, None, "")
                    .unwrap_or_else(|| panic!("{name} missing"));
                let e = vectors["summary"][&name].as_f64().unwrap();
                assert!(rel_close(got, e, 1e-10), "{name}: {got:e} vs scipy {e:e}");
                snapshot.insert(format!("summary/{name}"), sig(got, 4));
            }
        }
    }

    for stem in ["fig6", "figS1"] {
        let png = std::fs::read(ws.path().join("figures").join(format!("{stem}.png"))).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(png));
        let info = decoder.read_info().unwrap().info().clone();
        assert_eq!(
            (info.width, info.height),
            (1200, 800),
            "{stem}.png has the configured size"
        );
        let svg =
            std::fs::read_to_string(ws.path().join("figures").join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("NRMSE"),
            "{stem}.svg"
        );
    }

    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_json_snapshot!("readout__readout_numbers", snapshot);
    });
}
