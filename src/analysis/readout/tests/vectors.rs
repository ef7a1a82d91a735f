//! The read-out against numpy and statsmodels: `tests/vectors/readout/` (made by
//! `tools/readout_vectors.py`; README there). Fitted values and predictions are compared
//! relative to the target's range, which is how NRMSE scales them.

use faer::Mat;
use serde_json::Value;

use super::super::features::{bin_means, Recording};
use super::super::fit::{fit_cell, Readout, Settings, Task};
use super::super::lstsq::{fitted_values, svd_min_norm_predictions, LstsqPath};
use crate::config::ReservoirFit;
use crate::stats::regression::lstsq_min_norm_many;

pub(super) fn load(name: &str) -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/vectors/readout")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (tools/readout_vectors.py and tools/readout_wide_vectors.py write them)",
            path.display()
        )
    });
    serde_json::from_str(&text).unwrap()
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

pub(super) fn matrix(v: &Value) -> Mat<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(f64s).collect();
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn range(v: impl Iterator<Item = f64> + Clone) -> f64 {
    v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
}

/// max over columns of (max over rows |a − b|) / (range of column c of `y`).
pub(super) fn worst_relative(a: &Mat<f64>, b: &Mat<f64>, y: &Mat<f64>) -> f64 {
    (0..a.ncols())
        .map(|c| {
            let r = range((0..y.nrows()).map(|i| y[(i, c)]));
            (0..a.nrows())
                .map(|i| (a[(i, c)] - b[(i, c)]).abs())
                .fold(0.0, f64::max)
                / r
        })
        .fold(0.0, f64::max)
}

fn frobenius(x: &Mat<f64>) -> f64 {
    let mut ss = 0.0;
    for j in 0..x.ncols() {
        for i in 0..x.nrows() {
            ss += x[(i, j)] * x[(i, j)];
        }
    }
    ss.sqrt()
}

/// The tolerance of every fitted value and prediction here: 1e-12 of the target's range.
pub(super) const OF_RANGE: f64 = 1e-12;

#[test]
fn fitted_values_match_numpy_on_every_path() {
    let v = load("lstsq.json");
    for case in v["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let (x, y) = (matrix(&case["inputs"]["X"]), matrix(&case["inputs"]["Y"]));
        let want = matrix(&case["expected"]["fitted"]);
        let rcond = case["rcond"].as_f64().unwrap();
        let fit = fitted_values(x.as_ref(), y.as_ref(), rcond).unwrap();
        assert_eq!(
            fit.path.as_str(),
            case["path"].as_str().unwrap(),
            "{id}: {:?}",
            fit.certificate
        );
        assert_eq!(
            fit.rank as u64,
            case["expected"]["rank"].as_u64().unwrap(),
            "{id}"
        );
        // With a kept singular value σ near the cutoff the column space itself is determined
        // only to about eps·‖X‖/σ (Wedin): any two backward-stable algorithms differ by that
        // much. That is why the QR certificate refuses such a case; the SVD paths are compared
        // at that bound there (1e3 × eps·‖X‖_F/σ ≈ 2e-6; measured 1e-8).
        let tol = match case["meta"]["s_min_kept"].as_f64().unwrap() {
            s if s < 1e-6 => 1e3 * f64::EPSILON * frobenius(&x) / s,
            _ => OF_RANGE,
        };
        let err = worst_relative(&fit.values, &want, &y);
        assert!(
            err <= tol,
            "{id}: max |ours − numpy| / range = {err:e} > {tol:e}"
        );
        // The SVD reference and fallback on its own, on the same cases.
        let svd = svd_min_norm_predictions(x.as_ref(), y.as_ref(), x.as_ref(), rcond).unwrap();
        let err_svd = worst_relative(&svd, &want, &y);
        assert!(err_svd <= tol, "{id}, SVD path: {err_svd:e} > {tol:e}");
        eprintln!(
            "{id}: path {:?}, max |ours − numpy| / range {err:.1e} (SVD path {err_svd:.1e})",
            fit.path
        );
    }
}

#[test]
fn the_reductions_are_the_ones_the_cases_were_built_with() {
    let v = load("lstsq.json");
    let case = |id: &str| {
        let c = v["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .unwrap();
        let (x, y) = (matrix(&c["inputs"]["X"]), matrix(&c["inputs"]["Y"]));
        fitted_values(x.as_ref(), y.as_ref(), 1e-10).unwrap()
    };
    let f = case("structured_columns");
    assert_eq!(
        (f.zero_columns, f.duplicate_columns, f.dependent_columns),
        (1, 1, 1),
        "silent column, a copy, a sum"
    );
    assert_eq!(f.distinct_rows, 300);
    let f = case("silent_trials_wide");
    assert_eq!((f.distinct_rows, f.path), (81, LstsqPath::QrRows));
    let f = case("silent_trial_tall");
    assert_eq!((f.distinct_rows, f.zero_columns), (201, 4));
}

#[test]
fn minimum_norm_coefficients_match_numpy() {
    // β itself, not only X·β: the pool read-out predicts a trial it was not fitted on.
    let v = load("lstsq.json");
    for case in v["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let (x, y) = (matrix(&case["inputs"]["X"]), matrix(&case["inputs"]["Y"]));
        let want = matrix(&case["expected"]["params"]);
        let fits = lstsq_min_norm_many(x.as_ref(), y.as_ref(), Some(1e-10)).unwrap();
        // The near-cutoff case has a coefficient direction of size 1/σ ≈ 1e8: compare there
        // relative to the largest coefficient.
        for (t, fit) in fits.iter().enumerate() {
            let scale = (0..want.ncols())
                .map(|j| want[(t, j)].abs())
                .fold(0.0, f64::max);
            let err = fit
                .params
                .iter()
                .enumerate()
                .map(|(j, b)| (b - want[(t, j)]).abs())
                .fold(0.0, f64::max)
                / scale;
            let tol = if id == "near_cutoff" { 1e-6 } else { 1e-11 };
            assert!(err <= tol, "{id}, target {t}: {err:e}");
        }
    }
}

fn spikes(v: &Value) -> Vec<(u16, u32, u32)> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let s = s.as_array().unwrap();
            let n = |i: usize| s[i].as_u64().unwrap();
            (n(0) as u16, n(1) as u32, n(2) as u32)
        })
        .collect()
}

#[test]
fn read_out_cells_match_numpy_and_statsmodels_from_the_spikes() {
    let v = load("cells.json");
    for case in v["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let st = &case["settings"];
        let u = |k: &str| st[k].as_u64().unwrap() as usize;
        let en = &st["elastic_net"];
        let s = Settings {
            trials: u("trials"),
            test_trial: u("test_trial"),
            generalisation_train_trials: u("generalisation_train_trials"),
            reservoir_representation: ReservoirFit::Lstsq,
            lstsq_rcond: st["lstsq_rcond"].as_f64().unwrap(),
            elastic_net_alpha: en["alpha"].as_f64().unwrap(),
            elastic_net_l1_wt: en["L1_wt"].as_f64().unwrap(),
            elastic_net_maxiter: en["maxiter"].as_u64().unwrap() as usize,
            elastic_net_cnvrg_tol: en["cnvrg_tol"].as_f64().unwrap(),
            elastic_net_zero_tol: en["zero_tol"].as_f64().unwrap(),
            savgol_window: 21,
            savgol_polyorder: 1,
        };
        let inputs = &case["inputs"];
        let outputs: Vec<Vec<f64>> = inputs["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .map(f64s)
            .collect();
        let binned = |key: &str, neurons: &str| {
            let rec = Recording {
                trials: s.trials,
                steps: u("record_steps"),
                neurons: inputs[neurons].as_u64().unwrap() as usize,
            };
            bin_means(&spikes(&inputs[key]), rec, u("bin_steps"), u("n_bins")).unwrap()
        };
        let reservoir = binned("reservoir_spikes", "reservoir_neurons");
        let pool = binned("pool_spikes", "pool_neurons");
        for cell in case["expected"].as_array().unwrap() {
            let task = match cell["task"].as_str().unwrap() {
                "representation" => Task::Representation,
                _ => Task::Generalisation,
            };
            let readout = match cell["readout"].as_str().unwrap() {
                "reservoir" => Readout::Reservoir,
                _ => Readout::Pool,
            };
            let b = if readout == Readout::Reservoir {
                &reservoir
            } else {
                &pool
            };
            let got = fit_cell(b, &outputs, task, readout, &s).unwrap();
            let what = format!("{id} {} {}", task.as_str(), readout.as_str());
            assert_eq!(got.info.method, cell["method"].as_str().unwrap(), "{what}");
            if let Some(rank) = cell["rank"].as_u64() {
                assert_eq!(got.info.rank as u64, rank, "{what}");
            }
            let want: Vec<Vec<f64>> = cell["predictions"]
                .as_array()
                .unwrap()
                .iter()
                .map(f64s)
                .collect();
            let nrmse = f64s(&cell["nrmse"]);
            for (o, target) in outputs.iter().enumerate() {
                let r = range(target.iter().copied());
                let err = got.predictions[o]
                    .iter()
                    .zip(&want[o])
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
                    / r;
                assert!(err <= OF_RANGE, "{what}, output {o}: {err:e}");
                assert!(
                    (got.nrmse[o] - nrmse[o]).abs() <= OF_RANGE,
                    "{what}, output {o}: NRMSE {} vs {}",
                    got.nrmse[o],
                    nrmse[o]
                );
            }
            if id == "silent_trials"
                && task == Task::Representation
                && readout == Readout::Reservoir
            {
                assert_eq!(got.info.solver, "qr_rows", "{what}");
            }
        }
    }
}
