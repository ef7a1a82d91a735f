use super::*;
use faer::Par;
use rand::{RngExt, SeedableRng};

/// Paper-like read-out design: `trials` × `bins` rows; a leading column of ones, then one column
/// per neuron holding 10-step means of a binary spike train with the given rate (values k/10);
/// every `silent_every`-th neuron never spikes (an all-zero column). y is a smooth target tiled
/// over trials.
fn paper_like(
    trials: usize,
    bins: usize,
    neurons: usize,
    rate: f64,
    silent_every: usize,
    seed: u64,
) -> (Mat<f64>, Vec<f64>) {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let n = trials * bins;
    let mut x = Mat::<f64>::zeros(n, neurons + 1);
    for i in 0..n {
        x[(i, 0)] = 1.0;
    }
    for j in 0..neurons {
        if silent_every > 0 && j % silent_every == silent_every - 1 {
            continue;
        }
        // Each neuron is tuned to a phase of the trial so the columns carry the target.
        let phase = rng.random::<f64>() * std::f64::consts::TAU;
        for t in 0..trials {
            let spikes: Vec<f64> = (0..bins + 9)
                .map(|s| {
                    let drive =
                        1.0 + 0.8 * (phase + s as f64 * std::f64::consts::TAU / bins as f64).sin();
                    if rng.random::<f64>() < rate * drive {
                        1.0
                    } else {
                        0.0
                    }
                })
                .collect();
            for b in 0..bins {
                let count: f64 = spikes[b..b + 10].iter().sum();
                x[(t * bins + b, j + 1)] = count / 10.0;
            }
        }
    }
    let y = (0..n)
        .map(|i| (i % bins) as f64 / bins as f64 * std::f64::consts::TAU)
        .map(|u| u.sin() + 0.3 * (2.0 * u).cos())
        .collect();
    (x, y)
}

/// The README's comparison: |a − e| / max(|e|, 1e-14·max|e|).
fn max_rel_err(a: &[f64], e: &[f64]) -> f64 {
    let floor = 1e-14 * e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(e)
        .map(|(a, e)| (a - e).abs() / e.abs().max(floor))
        .fold(0.0, f64::max)
}

#[test]
fn fast_forms_reproduce_the_naive_partial_residual_iterates() {
    // Not converged after 50 sweeps, with silent columns and a penalised intercept: the regime
    // of the paper's heaviest fit, small enough for the O(n·p²) reference.
    let (x, y) = paper_like(3, 200, 160, 0.11, 17, 7);
    let opts = ElasticNetOptions::statsmodels(0.001, 0.05, x.ncols());
    let naive = elastic_net_naive(x.as_ref(), &y, &opts).unwrap();
    assert_eq!(
        naive.converged,
        Some(false),
        "this case is meant to exhaust maxiter"
    );
    let residual = fit_regularized(x.as_ref(), &y, &opts).unwrap();
    let gram = elastic_net_gram(x.as_ref(), &y, &opts, Par::Seq).unwrap();
    for (name, fast) in [("residual", &residual), ("gram", &gram)] {
        assert_eq!(
            (fast.sweeps, fast.coordinate_updates),
            (naive.sweeps, naive.coordinate_updates),
            "{name}"
        );
        let err = max_rel_err(&fast.params, &naive.params);
        assert!(err < 1e-9, "{name}: max relative difference {err:e}");
        // Silent neurons keep exactly zero coefficients.
        for j in (16..160).step_by(17) {
            assert_eq!(fast.params[j + 1], 0.0);
        }
    }
}

#[test]
fn gram_form_is_bit_identical_for_any_thread_count() {
    let (x, y) = paper_like(2, 200, 300, 0.11, 0, 3);
    let opts = ElasticNetOptions::statsmodels(0.001, 0.05, x.ncols());
    let seq = elastic_net_gram(x.as_ref(), &y, &opts, Par::Seq).unwrap();
    let par = elastic_net_gram(x.as_ref(), &y, &opts, Par::rayon(2)).unwrap();
    assert!(seq
        .params
        .iter()
        .zip(&par.params)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn lasso_converges_to_the_kkt_conditions() {
    // At a converged lasso solution x_kᵀr/n = α·sign(β_k) for every non-zero β_k. (Zero
    // coefficients need not satisfy |x_kᵀr/n| ≤ α: statsmodels freezes a coefficient that
    // reaches 0 after the first sweep, even if it would later become active again.)
    let (x, y) = paper_like(2, 100, 20, 0.2, 0, 11);
    let alpha = 0.01;
    let mut opts = ElasticNetOptions::statsmodels(alpha, 1.0, x.ncols());
    opts.maxiter = 5000;
    let fit = fit_regularized(x.as_ref(), &y, &opts).unwrap();
    assert_eq!(fit.converged, Some(true));
    let n = x.nrows();
    let r: Vec<f64> = (0..n)
        .map(|i| {
            y[i] - (0..x.ncols())
                .map(|j| x[(i, j)] * fit.params[j])
                .sum::<f64>()
        })
        .collect();
    for k in 0..x.ncols() {
        let g = (0..n).map(|i| x[(i, k)] * r[i]).sum::<f64>() / n as f64;
        if fit.params[k] != 0.0 {
            assert!((g - alpha * fit.params[k].signum()).abs() < 1e-6, "k = {k}");
        }
    }
}

#[test]
fn zero_alpha_with_a_silent_column_gives_nan_like_statsmodels() {
    // α = 0, L1_wt > 0: the silent column has c = 0 and statsmodels computes 0/0; the NaN then
    // spreads through the partial residuals to every coefficient (statsmodels returns all NaN).
    let (x, y) = paper_like(1, 50, 4, 0.3, 2, 5);
    let opts = ElasticNetOptions::statsmodels(0.0, 0.5, x.ncols());
    let fit = fit_regularized(x.as_ref(), &y, &opts).unwrap();
    assert!(fit.params.iter().all(|b| b.is_nan()), "{:?}", fit.params);
    assert_eq!(fit.converged, Some(false));
}

#[test]
fn min_norm_lstsq_handles_silent_columns_and_rank_deficiency() {
    let (x0, y) = paper_like(2, 100, 12, 0.2, 4, 9);
    // Duplicate a column too: rank deficient beyond the zero columns.
    let p = x0.ncols();
    let x = Mat::<f64>::from_fn(x0.nrows(), p + 1, |i, j| {
        if j < p {
            x0[(i, j)]
        } else {
            x0[(i, 1)]
        }
    });
    let fit = lstsq_min_norm(x.as_ref(), &y, None).unwrap();
    assert_eq!(fit.zero_columns, vec![4, 8, 12]);
    for &j in &fit.zero_columns {
        assert_eq!(fit.params[j], 0.0);
    }
    assert_eq!(fit.rank, p - 3);
    // Minimum norm splits the duplicated column's weight equally.
    assert!((fit.params[1] - fit.params[p]).abs() < 1e-10 * fit.params[1].abs().max(1.0));
    // Same predictions as a full-rank solve on the distinct non-zero columns.
    let keep: Vec<usize> = (0..p).filter(|j| ![4, 8, 12].contains(j)).collect();
    let xr = Mat::<f64>::from_fn(x.nrows(), keep.len(), |i, c| x0[(i, keep[c])]);
    let reduced = ridge_svd(xr.as_ref(), &y, &vec![0.0; keep.len()]).unwrap();
    for (c, &j) in keep.iter().enumerate() {
        let combined = if j == 1 {
            fit.params[1] + fit.params[p]
        } else {
            fit.params[j]
        };
        assert!(
            (combined - reduced[c]).abs() < 1e-9 * reduced[c].abs().max(1e-3),
            "column {j}"
        );
    }
}

#[test]
fn ols_recovers_an_exact_linear_model() {
    let n = 30;
    let x = Mat::<f64>::from_fn(n, 2, |i, j| {
        ((i * (j + 3)) % 7) as f64 + 0.1 * (i as f64).sqrt()
    });
    let y: Vec<f64> = (0..n)
        .map(|i| 2.5 - 1.0 * x[(i, 0)] + 0.25 * x[(i, 1)])
        .collect();
    let b = ols_with_intercept(x.as_ref(), &y).unwrap();
    for (got, want) in b.iter().zip([2.5, -1.0, 0.25]) {
        assert!((got - want).abs() < 1e-12);
    }
    // A constant column already present: no second intercept (statsmodels' has_constant='skip').
    let xc = Mat::<f64>::from_fn(n, 3, |i, j| if j == 2 { 1.0 } else { x[(i, j)] });
    assert_eq!(ols_with_intercept(xc.as_ref(), &y).unwrap().len(), 3);
}

#[test]
fn ridge_with_per_coefficient_alpha_matches_normal_equations() {
    let (x, y) = paper_like(1, 80, 6, 0.3, 0, 2);
    let p = x.ncols();
    let alpha: Vec<f64> = (0..p).map(|j| 0.01 * (j + 1) as f64).collect();
    let b = ridge_svd(x.as_ref(), &y, &alpha).unwrap();
    // (XᵀX + n·diag(α)) β = Xᵀy
    let n = x.nrows() as f64;
    for k in 0..p {
        let lhs: f64 = (0..p)
            .map(|j| (0..x.nrows()).map(|i| x[(i, k)] * x[(i, j)]).sum::<f64>() * b[j])
            .sum::<f64>()
            + n * alpha[k] * b[k];
        let rhs: f64 = (0..x.nrows()).map(|i| x[(i, k)] * y[i]).sum();
        assert!((lhs - rhs).abs() < 1e-9 * rhs.abs().max(1.0), "k = {k}");
    }
}

#[test]
fn svd_paths_do_not_depend_on_the_thread_count() {
    // faer's decompositions run with its global parallelism setting; the results must not
    // change with it (determinism requirement). Large enough for faer to split the work.
    let (x, y) = paper_like(2, 300, 150, 0.11, 13, 4);
    let fits = || {
        (
            ridge_svd(x.as_ref(), &y, &vec![0.001; x.ncols()]).unwrap(),
            lstsq_min_norm(x.as_ref(), &y, None).unwrap().params,
        )
    };
    let seq = crate::stats::linalg::with_global_parallelism(Par::Seq, fits);
    let par = crate::stats::linalg::with_global_parallelism(Par::rayon(2), fits);
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(u, v)| u.to_bits() == v.to_bits());
    assert!(same(&seq.0, &par.0) && same(&seq.1, &par.1));
}

/// Targets of different shapes on one design: smooth curves, a constant, noise.
fn many_targets(x: &Mat<f64>, count: usize, seed: u64) -> Mat<f64> {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let n = x.nrows();
    let noise: Vec<f64> = (0..n * count).map(|_| rng.random::<f64>() - 0.5).collect();
    Mat::from_fn(n, count, |i, t| {
        let u = (i % 200) as f64 / 200.0 * std::f64::consts::TAU;
        match t % 4 {
            0 => 0.4 * (u + t as f64).sin() + 0.5,
            1 => 0.3 - 0.1 * t as f64,
            2 => noise[t * n + i],
            _ => 0.2 * x[(i, 1 + t % (x.ncols() - 1))] + 0.05 * (2.0 * u).cos(),
        }
    })
}

fn assert_same_fit(batched: &ElasticNetFit, single: &ElasticNetFit, what: &str) {
    assert_eq!(
        (
            batched.sweeps,
            batched.coordinate_updates,
            batched.converged
        ),
        (single.sweeps, single.coordinate_updates, single.converged),
        "{what}"
    );
    for (k, (a, b)) in batched.params.iter().zip(&single.params).enumerate() {
        assert!(
            a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
            "{what}, coefficient {k}: {a:e} vs {b:e}"
        );
    }
}

#[test]
fn batched_elastic_net_is_bit_identical_to_the_per_target_path() {
    // 11 targets (a full group of 8 and one of 3); 603 rows (a tail of three rows after the
    // 4-row classes); silent columns; the paper's penalties (not converged after 50 sweeps) and
    // a stronger lasso that converges for some targets only.
    let (x, _) = paper_like(3, 201, 90, 0.11, 13, 21);
    let ys = many_targets(&x, 11, 4);
    for (alpha, l1_wt, maxiter) in [(0.001, 0.05, 50), (0.01, 0.9, 100), (0.002, 1.0, 3)] {
        let mut opts = ElasticNetOptions::statsmodels(alpha, l1_wt, x.ncols());
        opts.maxiter = maxiter;
        let batched = elastic_net_residual_many(x.as_ref(), ys.as_ref(), &opts).unwrap();
        assert_eq!(batched.len(), 11);
        let mut converged = 0;
        for (t, b) in batched.iter().enumerate() {
            let y: Vec<f64> = (0..x.nrows()).map(|i| ys[(i, t)]).collect();
            let single = fit_regularized(x.as_ref(), &y, &opts).unwrap();
            assert_same_fit(
                b,
                &single,
                &format!("alpha {alpha}, L1_wt {l1_wt}, target {t}"),
            );
            converged += usize::from(single.converged == Some(true));
        }
        if maxiter == 100 {
            // Targets stop at sweeps 2, 88 and 100 (not converged): each keeps its own test.
            assert!(
                (1..11).contains(&converged),
                "the lasso case should converge for some targets only: {converged}"
            );
        }
    }
}

#[test]
fn batched_elastic_net_keeps_statsmodels_nan_behaviour() {
    // α = 0 with a silent column gives NaN (0/0) on the per-target path; the batched path
    // hands such targets back to it.
    let (x, y) = paper_like(1, 50, 4, 0.3, 2, 5);
    let ys = Mat::from_fn(x.nrows(), 3, |i, t| y[i] * (t + 1) as f64);
    let opts = ElasticNetOptions::statsmodels(0.0, 0.5, x.ncols());
    let batched = elastic_net_residual_many(x.as_ref(), ys.as_ref(), &opts).unwrap();
    for (t, b) in batched.iter().enumerate() {
        let yt: Vec<f64> = (0..x.nrows()).map(|i| ys[(i, t)]).collect();
        let single = fit_regularized(x.as_ref(), &yt, &opts).unwrap();
        assert!(b.params.iter().all(|v| v.is_nan()));
        assert_same_fit(b, &single, &format!("target {t}"));
    }
}

#[test]
fn batched_elastic_net_does_not_depend_on_the_thread_count() {
    let (x, _) = paper_like(2, 200, 120, 0.11, 0, 8);
    let ys = many_targets(&x, 21, 9);
    let opts = ElasticNetOptions::statsmodels(0.001, 0.05, x.ncols());
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| elastic_net_residual_many(x.as_ref(), ys.as_ref(), &opts).unwrap())
    };
    let (one, two) = (run(1), run(2));
    for (t, (a, b)) in one.iter().zip(&two).enumerate() {
        assert_same_fit(a, b, &format!("target {t}"));
    }
}

#[test]
fn batched_elastic_net_matches_statsmodels() {
    // tests/vectors/readout/elastic_net.json (tools/readout_vectors.py): 11 targets on a
    // 300 × 41 read-out-like design, statsmodels' fit_regularized one target at a time.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/vectors/readout/elastic_net.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let matrix = |v: &serde_json::Value| {
        let rows: Vec<Vec<f64>> = v
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect();
        Mat::<f64>::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    };
    let (x, ys) = (matrix(&v["inputs"]["X"]), matrix(&v["inputs"]["Y"]));
    for case in v["cases"].as_array().unwrap() {
        let p = &case["params"];
        let opts = ElasticNetOptions {
            alpha: vec![p["alpha"].as_f64().unwrap(); x.ncols()],
            l1_wt: p["L1_wt"].as_f64().unwrap(),
            maxiter: p["maxiter"].as_u64().unwrap() as usize,
            cnvrg_tol: p["cnvrg_tol"].as_f64().unwrap(),
            zero_tol: p["zero_tol"].as_f64().unwrap(),
        };
        let want = matrix(&case["expected"]["params"]);
        let fits = elastic_net_residual_many(x.as_ref(), ys.as_ref(), &opts).unwrap();
        let mut worst = 0.0f64;
        for (t, fit) in fits.iter().enumerate() {
            let e: Vec<f64> = (0..want.ncols()).map(|j| want[(t, j)]).collect();
            let err = max_rel_err(&fit.params, &e);
            assert!(err < 1e-10, "{}, target {t}: {err:e}", case["id"]);
            worst = worst.max(err);
        }
        eprintln!(
            "{}: max relative difference to statsmodels {worst:.1e}",
            case["id"]
        );
    }
}
