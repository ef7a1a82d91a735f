//! The read-out on designs with more columns than rows: the wide least squares against numpy
//! (`tests/vectors/readout/wide.json`, made by `tools/readout_wide_vectors.py`), against the
//! dense paths where both apply, the layout the dispatcher picks, and determinism.
//!
//! Tolerance: max over rows |ours − numpy| ≤ 1e-12 × the target's range, as for the other
//! read-out vectors (for `ill_conditioned`, κ ≈ 2e8, |ours − exact| with numpy's exact group
//! means, numpy's lstsq being off by its own 2.9e-9 there) (NRMSE is RMSE / range, so it moves by at most that). Where numpy keeps all
//! singular values both compute the same projection from exact data; numpy's own rounding is
//! about eps·κ(X)·‖Y‖ ≈ 1e-14 of the range here (κ = s_max/s_min ≤ 200). Where the cutoff drops
//! singular values (`fallback_cuts`), the kept subspace itself is determined only to
//! eps·‖X‖_F/gap (Wedin), gap = s_kept − s_next; any two backward-stable SVDs differ by that,
//! so the tolerance there is max(1e-12, 1e3·eps·‖X‖_F/gap) ≈ 1.7e-11.

use faer::Mat;
use serde_json::Value;

use super::super::counts::CountRows;
use super::super::features::{design_matrix, Binned};
use super::super::fit::{fit_cell, layout, Layout, Readout, Task};
use super::super::gram::row_gram;
use super::super::lstsq::{apply, fitted_values, LstsqPath};
use super::super::wide::fitted_values_wide;
use super::super::wide_cond::condition_certificate;
use super::settings;
use super::vectors::{load, matrix, worst_relative, OF_RANGE};
use crate::config::ReservoirFit;
use crate::stats::regression::{fit_regularized_many, ElasticNetOptions};

fn vectors() -> Value {
    load("wide.json")
}

fn binned(design: &Value) -> Binned {
    let u = |k: &str| design[k].as_u64().unwrap() as usize;
    let counts = design["counts"]
        .as_str()
        .unwrap()
        .chars()
        .map(|c| c.to_digit(11).unwrap() as u16)
        .collect();
    Binned::from_counts(u("trials"), u("neurons"), u("bins"), u("bin_steps"), counts).unwrap()
}

/// One case of wide.json: (id, counts, all trials, Y, rcond, the case's JSON).
type Case = (String, Binned, Vec<usize>, Mat<f64>, f64, Value);

/// Every case of wide.json.
fn cases() -> Vec<Case> {
    let v = vectors();
    v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let b = binned(&v["designs"][c["design"].as_str().unwrap()]);
            let trials = (0..b.trials).collect();
            let y = matrix(&c["inputs"]["Y"]);
            (
                c["id"].as_str().unwrap().to_string(),
                b,
                trials,
                y,
                c["rcond"].as_f64().unwrap(),
                c.clone(),
            )
        })
        .collect()
}

#[test]
fn wide_fitted_values_match_numpy_on_every_path() {
    for (id, b, trials, y, rcond, case) in cases() {
        let rows = CountRows::new(&b, &trials);
        let fit = fitted_values_wide(&rows, y.as_ref(), rcond, 0, y.nrows()).unwrap();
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
        let meta = &case["meta"];
        let tol = match meta["s_next"].as_f64() {
            Some(next) if rcond > 1e-6 => {
                let gap = meta["s_min_kept"].as_f64().unwrap() - next;
                OF_RANGE.max(1e3 * f64::EPSILON * meta["frobenius"].as_f64().unwrap() / gap)
            }
            _ => OF_RANGE,
        };
        let numpy = worst_relative(&fit.values, &matrix(&case["expected"]["fitted"]), &y);
        let err = match case["expected"].get("exact") {
            // κ(X) ≈ 2e8: numpy's own rounding (eps·κ·‖Y‖) is above the tolerance, so the
            // reference is the exact fitted values (the group means, computed by numpy from the
            // data), and our distance from numpy's lstsq must be numpy's own distance from them.
            Some(exact) => {
                let numpy_own = case["expected"]["numpy_vs_exact"].as_f64().unwrap();
                assert!(
                    (numpy - numpy_own).abs() <= OF_RANGE,
                    "{id}: |ours − numpy| {numpy:e} vs |numpy − exact| {numpy_own:e}"
                );
                worst_relative(&fit.values, &matrix(exact), &y)
            }
            None => numpy,
        };
        assert!(
            err <= tol,
            "{id}: max |ours − numpy| / range = {err:e} > {tol:e}"
        );
        eprintln!(
            "{id}: path {:?}, rank {}, max |ours − numpy| / range {err:.1e}",
            fit.path, fit.rank
        );
    }
}

/// The cases exercise what they were built for: repeated rows are merged, exact dependencies
/// found and verified, and the fallback's certificate fails for the stated reason.
#[test]
fn the_wide_cases_have_the_structure_they_were_built_with() {
    for (id, b, trials, y, rcond, _) in cases() {
        let rows = CountRows::new(&b, &trials);
        let fit = fitted_values_wide(&rows, y.as_ref(), rcond, 0, y.nrows()).unwrap();
        let c = fit.certificate;
        match id.as_str() {
            "full_row_rank" => assert_eq!((fit.distinct_rows, c.dependent), (200, 0)),
            "repeated_rows" => {
                // The silent trial and the repeats: 40 + 1 + 30 + 40 distinct rows; neurons 4,
                // 13, … silent (78 of them, and any that never fired by chance).
                assert_eq!((fit.distinct_rows, c.dependent), (111, 0));
                let silent = (0..b.neurons)
                    .filter(|&n| (0..b.trials).all(|t| b.is_silent(t, n)))
                    .count();
                assert!(rows.zero_columns() == silent && silent >= 78);
                assert!(
                    c.zeros_below_cutoff,
                    "200 rows, rank 111: numpy's zeros must be certified"
                );
            }
            "dependent_rows" => {
                assert_eq!((fit.distinct_rows, c.dependent, c.verified), (159, 3, 3))
            }
            "ill_conditioned" => {
                // 150 random rows, the chain r_0..r_6 and the quiet row: full row rank, but
                // s_min/s_max ≈ 5e-9, below what the Gram's Cholesky resolves.
                assert_eq!(fit.distinct_rows, 158);
                assert!(!c.holds() && c.zeros_below_cutoff, "{id}: {c:?}");
                let k = fit.condition.expect("the preconditioned certificate ran");
                assert!(k.holds(), "{id}: {k:?}");
            }
            "ill_conditioned_cut" => {
                // numpy cuts the chain's s_min ≈ 7e-11: neither certificate may hold.
                assert_eq!(fit.distinct_rows, 161);
                let k = fit.condition.expect("the preconditioned certificate ran");
                assert!(!c.holds() && !k.holds(), "{id}: {c:?} {k:?}");
            }
            _ => {
                assert!(
                    c.sigma_min_lower <= 2.0 * rcond * c.frobenius,
                    "{id}: {c:?}"
                );
                // A rigorous bound cannot certify a margin the true s_min does not have.
                let k = fit.condition.expect("the preconditioned certificate ran");
                assert!(!k.holds(), "{id}: {k:?}");
            }
        }
        if c.holds() {
            assert_eq!(fit.condition, None, "{id}");
        }
    }
}

/// The preconditioned certificate is a lower bound of σ_min(X̃) (numpy's s_min of X, which has
/// X̃'s non-zero singular values): it certifies half of numpy's s_min of the ill-conditioned
/// design, with a bound between the two, and refuses just above it.
#[test]
fn the_preconditioned_bound_lies_below_numpys_smallest_singular_value() {
    let (_, b, trials, _, _, case) = cases()
        .into_iter()
        .find(|c| c.0 == "ill_conditioned")
        .unwrap();
    let s_min = case["meta"]["s_min_kept"].as_f64().unwrap();
    let rows = CountRows::new(&b, &trials);
    let bound =
        |needed: f64| condition_certificate(&rows, row_gram(&rows).unwrap(), needed).unwrap();
    let half = bound(0.5 * s_min);
    assert!(half.holds(), "{half:?}");
    assert!(
        half.sigma_min_lower > 0.5 * s_min && half.sigma_min_lower <= s_min,
        "{} vs numpy's s_min {s_min}",
        half.sigma_min_lower
    );
    let above = bound(1.001 * s_min);
    assert!(
        !above.holds() && above.sigma_min_lower <= s_min,
        "{above:?}"
    );
}

/// Exact row dependencies (σ_min(X̃) = 0): the preconditioned certificate refuses even the
/// smallest positive margin.
#[test]
fn the_preconditioned_certificate_refuses_exact_rank_deficiency() {
    let v = vectors();
    let b = binned(&v["designs"]["dependent"]);
    let trials: Vec<usize> = (0..b.trials).collect();
    let rows = CountRows::new(&b, &trials);
    let k = condition_certificate(&rows, row_gram(&rows).unwrap(), f64::MIN_POSITIVE).unwrap();
    // It got as far as the product bound: the refusal is the bound's, not a failed factorisation.
    assert!(k.l_sigma_lower > 0.0 && k.product_error > 0.0, "{k:?}");
    assert!(!k.holds(), "{k:?}");
}

/// Where the dense QR path and the wide path both apply (a design with more columns than
/// distinct rows), they give the same fitted values: bit for bit at full row rank (both return
/// the group means), to rounding where rows are dependent (the dense path's SVD fallback).
#[test]
fn the_dense_and_the_wide_paths_agree_where_both_apply() {
    for (id, b, trials, y, rcond, _) in cases().into_iter().filter(|c| c.4 == 1e-10) {
        let x = design_matrix(&b, &trials);
        let dense = fitted_values(x.as_ref(), y.as_ref(), rcond).unwrap();
        let rows = CountRows::new(&b, &trials);
        let wide = fitted_values_wide(&rows, y.as_ref(), rcond, 0, y.nrows()).unwrap();
        assert_eq!(dense.rank, wide.rank, "{id}");
        if wide.path == LstsqPath::GramRows {
            assert_eq!(dense.path, LstsqPath::QrRows, "{id}");
            assert_eq!(dense.values, wide.values, "{id}");
        } else if wide.path == LstsqPath::CondRows {
            // Full row rank: the dense QR of the rows certifies it too (its bound is not
            // rigorous at this conditioning, which is why the wide path has its own).
            assert_eq!(dense.path, LstsqPath::QrRows, "{id}");
            assert_eq!(dense.values, wide.values, "{id}");
        } else if wide.path == LstsqPath::TsqrSvd {
            // numpy's cut: both take an SVD.
            assert_eq!(dense.path, LstsqPath::Svd, "{id}");
            let err = worst_relative(&dense.values, &wide.values, &y);
            assert!(err <= OF_RANGE, "{id}: {err:e}");
        } else {
            assert_eq!(
                (dense.path, wide.path),
                (LstsqPath::Svd, LstsqPath::GramNull),
                "{id}"
            );
            let err = worst_relative(&dense.values, &wide.values, &y);
            assert!(err <= OF_RANGE, "{id}: {err:e}");
        }
    }
}

#[test]
fn the_dispatcher_keeps_the_dense_path_at_the_papers_shape() {
    // The paper: 4800 (generalisation) and 5000 (representation) rows × 3601 features.
    assert_eq!(layout(4800, 3601, Readout::Reservoir), Layout::Dense);
    assert_eq!(layout(5000, 3601, Readout::Reservoir), Layout::Dense);
    assert_eq!(layout(4800, 73, Readout::Pool), Layout::Dense);
    assert_eq!(layout(4800, 4800, Readout::Reservoir), Layout::Dense);
    // S = 120: 14,401 features.
    assert_eq!(layout(4800, 4801, Readout::Reservoir), Layout::Wide);
    assert_eq!(layout(5000, 14_401, Readout::Reservoir), Layout::Wide);
    assert_eq!(layout(4800, 14_401, Readout::Pool), Layout::Dense);
}

fn outputs(nb: usize) -> Vec<Vec<f64>> {
    (0..5)
        .map(|o| {
            (0..nb)
                .map(|i| 0.3 + 0.1 * ((i as f64) * 0.13 + o as f64).sin())
                .collect()
        })
        .collect()
}

/// A wide cell's predictions are the dense computation's, bit for bit: the elastic net (coded
/// sparse design, predictions from the counts) and least squares at full row rank.
#[test]
fn wide_cells_are_the_dense_computation_bit_for_bit() {
    let v = vectors();
    let b = binned(&v["designs"]["plain"]);
    let (nb, trials) = (b.n_bins, b.trials);
    let outs = outputs(nb);
    let mut s = settings(trials);
    let bits = |v: &[Vec<f64>]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    let train: Vec<usize> = (0..trials - 1).collect();
    let y = Mat::from_fn(train.len() * nb, outs.len(), |r, o| outs[o][r % nb]);
    let x = design_matrix(&b, &train);
    let x_test = design_matrix(&b, &[trials - 1]);
    let opts = ElasticNetOptions::statsmodels(s.elastic_net_alpha, s.elastic_net_l1_wt, x.ncols());
    let dense: Vec<Vec<f64>> = fit_regularized_many(x.as_ref(), y.as_ref(), &opts)
        .unwrap()
        .iter()
        .map(|f| apply(x_test.as_ref(), &f.params))
        .collect();
    let cell = fit_cell(&b, &outs, Task::Generalisation, Readout::Reservoir, &s).unwrap();
    assert_eq!(cell.info.method, "elastic_net");
    assert_eq!(bits(&cell.predictions), bits(&dense));

    let all: Vec<usize> = (0..trials).collect();
    let y = Mat::from_fn(all.len() * nb, outs.len(), |r, o| outs[o][r % nb]);
    let x = design_matrix(&b, &all);
    let dense = fitted_values(x.as_ref(), y.as_ref(), s.lstsq_rcond).unwrap();
    let row0 = (trials - 1) * nb;
    let dense: Vec<Vec<f64>> = (0..outs.len())
        .map(|o| (0..nb).map(|i| dense.values[(row0 + i, o)]).collect())
        .collect();
    let cell = fit_cell(&b, &outs, Task::Representation, Readout::Reservoir, &s).unwrap();
    assert_eq!((cell.info.solver, cell.info.rank), ("gram_rows", 200));
    assert_eq!(bits(&cell.predictions), bits(&dense));
    // The representation elastic net takes the same wide path.
    s.reservoir_representation = ReservoirFit::ElasticNet;
    let cell = fit_cell(&b, &outs, Task::Representation, Readout::Reservoir, &s).unwrap();
    assert_eq!(
        (cell.info.method, cell.info.train_rows, cell.info.features),
        ("elastic_net", 200, 801)
    );
}

/// With silent neurons leaving fewer columns than distinct rows, the wide cell fits the design
/// without its zero columns on the dense paths: their result on the whole design, bit for bit.
#[test]
fn a_wide_design_that_is_tall_without_its_silent_neurons_takes_the_dense_paths() {
    let v = vectors();
    let full = binned(&v["designs"]["plain"]);
    let (trials, nb) = (full.trials, full.n_bins);
    // Keep 150 of the 800 neurons spiking: 151 non-zero columns, 200 distinct rows.
    let counts: Vec<u16> = (0..trials)
        .flat_map(|t| (0..full.neurons).map(move |n| (t, n)))
        .flat_map(|(t, n)| {
            let keep = n % 16 < 3;
            full.counts(t, n)
                .iter()
                .map(move |&c| if keep { c } else { 0 })
                .collect::<Vec<_>>()
        })
        .collect();
    let b = Binned::from_counts(trials, full.neurons, nb, 10, counts).unwrap();
    let outs = outputs(nb);
    let s = settings(trials);
    let cell = fit_cell(&b, &outs, Task::Representation, Readout::Reservoir, &s).unwrap();
    assert_eq!(cell.info.zero_features, 650);
    let all: Vec<usize> = (0..trials).collect();
    let y = Mat::from_fn(all.len() * nb, outs.len(), |r, o| outs[o][r % nb]);
    let dense = fitted_values(design_matrix(&b, &all).as_ref(), y.as_ref(), 1e-10).unwrap();
    assert_eq!(
        (cell.info.solver, cell.info.rank),
        (dense.path.as_str(), dense.rank)
    );
    assert_eq!(dense.path, LstsqPath::Qr);
    for (o, p) in cell.predictions.iter().enumerate() {
        let want: Vec<f64> = (0..nb)
            .map(|i| dense.values[((trials - 1) * nb + i, o)])
            .collect();
        assert_eq!(p, &want);
    }
}

#[test]
fn the_wide_paths_do_not_depend_on_the_thread_count() {
    let v = vectors();
    let run = |threads: usize, f: &(dyn Fn() -> Vec<u64> + Sync)| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(f)
    };
    let dep = binned(&v["designs"]["dependent"]);
    let trials: Vec<usize> = (0..dep.trials).collect();
    let y = Mat::from_fn(trials.len() * dep.n_bins, 3, |i, t| {
        ((i * (t + 2)) as f64 * 0.01).sin()
    });
    let lstsq = || {
        let rows = CountRows::new(&dep, &trials);
        let fit = fitted_values_wide(&rows, y.as_ref(), 1e-10, 0, y.nrows()).unwrap();
        assert_eq!(fit.path, LstsqPath::GramNull);
        (0..3)
            .flat_map(|t| (0..y.nrows()).map(move |i| (i, t)))
            .map(|(i, t)| fit.values[(i, t)].to_bits())
            .collect()
    };
    assert_eq!(run(1, &lstsq), run(2, &lstsq));
    // The preconditioned certificate's parallel lanes: the same numbers and fitted values.
    let ill = binned(&v["designs"]["ill_conditioned"]);
    let trials: Vec<usize> = (0..ill.trials).collect();
    let y = Mat::from_fn(trials.len() * ill.n_bins, 3, |i, t| {
        ((i * (t + 2)) as f64 * 0.01).sin()
    });
    let cond = || {
        let rows = CountRows::new(&ill, &trials);
        let fit = fitted_values_wide(&rows, y.as_ref(), 1e-10, 0, y.nrows()).unwrap();
        assert_eq!(fit.path, LstsqPath::CondRows);
        let k = fit.condition.unwrap();
        [
            k.shift,
            k.l_sigma_lower,
            k.residual,
            k.n_norm_upper,
            k.product_error,
            k.lambda_lower,
            k.sigma_min_lower,
        ]
        .into_iter()
        .chain(
            (0..3)
                .flat_map(|t| (0..y.nrows()).map(move |i| (i, t)))
                .map(|(i, t)| fit.values[(i, t)]),
        )
        .map(f64::to_bits)
        .collect()
    };
    assert_eq!(run(1, &cond), run(2, &cond));
    // The SVD fallback's QR tree (801 columns, 200 distinct rows: two leaves and a merge).
    let (_, plain, trials, y, rcond, _) = cases()
        .into_iter()
        .find(|c| c.0 == "fallback_keeps_all")
        .unwrap();
    let svd = || {
        let rows = CountRows::new(&plain, &trials);
        let fit = fitted_values_wide(&rows, y.as_ref(), rcond, 0, y.nrows()).unwrap();
        assert_eq!(fit.path, LstsqPath::TsqrSvd);
        (0..y.ncols())
            .flat_map(|t| (0..y.nrows()).map(move |i| (i, t)))
            .map(|(i, t)| fit.values[(i, t)].to_bits())
            .collect()
    };
    assert_eq!(run(1, &svd), run(2, &svd));
    let plain = binned(&v["designs"]["plain"]);
    let outs = outputs(plain.n_bins);
    let s = settings(plain.trials);
    let enet = || {
        let cell = fit_cell(&plain, &outs, Task::Generalisation, Readout::Reservoir, &s).unwrap();
        cell.predictions
            .iter()
            .flatten()
            .map(|x| x.to_bits())
            .collect()
    };
    assert_eq!(run(1, &enet), run(2, &enet));
}
