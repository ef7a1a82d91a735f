//! Unit tests of the stability measures on constructed spike data with known answers.

use faer::Mat;

use super::cube::{rate_summary, SpikeCube};
use super::measures::{
    difference_summary, trial_differences, trial_pairs, trial_variability, WindowCounts,
};
use super::pca::{
    binned_means, normalised_mse, pc1_sd_per_bin, pca_gram, trial_scores, PcaVariant, TrialScores,
};
use crate::stats::numpy_sum;
use crate::stats::pca::{pca, pca_eigh_authors, SignRule};

/// A deterministic pseudo-random binary cube (xorshift), about `rate` of the cells spiking.
fn random_cube(trials: usize, neurons: usize, steps: usize, rate: f64, seed: u64) -> SpikeCube {
    let mut s = seed.max(1);
    let mut spikes = Vec::new();
    for t in 0..trials {
        for n in 0..neurons {
            for k in 0..steps {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                if (s % 10_000) as f64 / 10_000.0 < rate {
                    spikes.push((t as u16, k as u32, n as u32));
                }
            }
        }
    }
    SpikeCube::from_spikes(&spikes, trials, neurons, steps).unwrap()
}

#[test]
fn a_cube_without_the_input_neurons_keeps_the_others_in_order() {
    // 2 trials, 4 neurons, 3 steps; neurons 1 and 3 are the "patch".
    let spikes = [(0, 0, 0), (0, 1, 1), (0, 2, 2), (1, 0, 3), (1, 2, 2)];
    let c = SpikeCube::from_spikes(&spikes, 2, 4, 3).unwrap();
    let w = c.without_neurons(&[3, 1, 99]);
    assert_eq!((w.trials, w.neurons, w.steps), (2, 2, 3));
    assert_eq!(w.train(0, 0), &[1, 0, 0]);
    assert_eq!(w.train(0, 1), &[0, 0, 1]);
    assert_eq!(w.train(1, 0), &[0, 0, 0]);
    assert_eq!(w.train(1, 1), &[0, 0, 1]);
    assert_eq!(w.total_spikes(), 3);
    assert_eq!(c.without_neurons(&[]), c);
}

#[test]
fn cube_rejects_spikes_outside_and_keeps_trains_binary() {
    assert!(SpikeCube::from_spikes(&[(0, 5, 0)], 1, 1, 5).is_err());
    assert!(SpikeCube::from_spikes(&[(1, 0, 0)], 1, 1, 5).is_err());
    let c = SpikeCube::from_spikes(&[(0, 1, 0), (0, 1, 0), (0, 3, 1)], 1, 2, 4).unwrap();
    assert_eq!(c.train(0, 0), &[0, 1, 0, 0]);
    assert_eq!(c.train(0, 1), &[0, 0, 0, 1]);
    assert_eq!(c.mean_rate(), 2.0 / 8.0);
}

#[test]
fn numpy_sum_follows_pairwise_order() {
    // Below 8 values: left to right. 1e16 + 1 rounds back to 1e16 (tie to even), so a plain
    // left-to-right sum of [1e16, 1 × 7, −1e16] loses every 1; numpy's 8 accumulators add
    // the ones to each other first: ((1e16+1)+(1+1)) + ((1+1)+(1+1)) = 1e16 + 6, then −1e16.
    let mut a = vec![1e16];
    a.extend([1.0; 7]);
    a.push(-1e16);
    assert_eq!(a.iter().sum::<f64>(), 0.0);
    assert_eq!(numpy_sum(&a), 6.0);
    assert_eq!(numpy_sum(&[1.0, 2.0, 3.0]), 6.0);
    // Large exact sums (integers) are order-independent: 1 + … + 1000.
    let ints: Vec<f64> = (1..=1000).map(|i| i as f64).collect();
    assert_eq!(numpy_sum(&ints), 500_500.0);
}

#[test]
fn rate_summary_of_equal_rates_is_log_of_the_active_count() {
    // 40 of 50 neurons spike every 4th step of 200: equal rates, entropy ln(40).
    let spikes: Vec<(u16, u32, u32)> = (0..40)
        .flat_map(|n| (0..200).step_by(4).map(move |s| (0, s, n)))
        .collect();
    let c = SpikeCube::from_spikes(&spikes, 1, 50, 210).unwrap();
    let r = rate_summary(&c, 0, 200);
    assert_eq!(r.active, 40);
    assert!((r.entropy - 40f64.ln()).abs() < 1e-14);
}

#[test]
fn binary_fano_is_one_minus_rate_and_cv_follows() {
    // Neuron 0 fires in 1 of every 5 steps (rate 0.2), neuron 1 never (dropped).
    let spikes: Vec<(u16, u32, u32)> = (0..210).step_by(5).map(|s| (0, s, 0)).collect();
    let c = SpikeCube::from_spikes(&spikes, 1, 2, 210).unwrap();
    let v = trial_variability(&c, 0).unwrap();
    assert_eq!(v.active, 1);
    assert!((v.fano - 0.8).abs() < 1e-14);
    assert!((v.cv - (0.8f64 / 0.2).sqrt()).abs() < 1e-13);
}

#[test]
fn window_counts_are_forward_sliding_means_with_a_shrinking_end() {
    let c = random_cube(3, 7, 30, 0.3, 11);
    let w = 10;
    let wc = WindowCounts::new(&c, w);
    for trial in 0..3 {
        for n in 0..7 {
            for t in 0..30 {
                let window = &c.train(trial, n)[t..(t + w).min(30)];
                let mean = window.iter().map(|&v| v as f64).sum::<f64>() / window.len() as f64;
                assert!(
                    (wc.sliding_mean(trial, t, n, w) - mean).abs() < 1e-15,
                    "trial {trial} neuron {n} t {t}"
                );
            }
        }
    }
}

#[test]
fn trial_differences_match_the_float_formula_and_the_extremes() {
    let c = random_cube(4, 9, 25, 0.4, 5);
    let wc = WindowCounts::new(&c, 10);
    let d = trial_differences(&wc);
    assert_eq!(
        trial_pairs(4),
        vec![(1, 0), (2, 0), (2, 1), (3, 0), (3, 1), (3, 2)]
    );
    for (p, &(i, j)) in trial_pairs(4).iter().enumerate() {
        for (t, &diff) in d[p].iter().enumerate() {
            let b = |trial, n| wc.sliding_mean(trial, t, n, 10);
            let num: f64 = (0..9).map(|n| (b(i, n) - b(j, n)).abs()).sum();
            let den: f64 = (0..9).map(|n| b(i, n) + b(j, n)).sum();
            assert!((diff - num / den).abs() < 1e-14);
        }
    }
    // Identical trials differ by 0; trials active on disjoint neurons differ by 1.
    let same: Vec<(u16, u32, u32)> = (0..2)
        .flat_map(|t| (0..20).map(move |s| (t, s, s % 3)))
        .collect();
    let wc = WindowCounts::new(&SpikeCube::from_spikes(&same, 2, 6, 20).unwrap(), 10);
    assert!(trial_differences(&wc)[0].iter().all(|&v| v == 0.0));
    let disjoint: Vec<(u16, u32, u32)> = (0..20).flat_map(|s| [(0, s, 0), (1, s, 1)]).collect();
    let wc = WindowCounts::new(&SpikeCube::from_spikes(&disjoint, 2, 2, 20).unwrap(), 10);
    let d = trial_differences(&wc);
    assert!(d[0].iter().all(|&v| v == 1.0));
    // Mean ± SD over pairs of constant rows.
    let summary = difference_summary(&[vec![0.2, 0.4], vec![0.4, 0.4]]);
    assert!((summary[0].0 - 0.3).abs() < 1e-15 && (summary[0].1 - 0.1).abs() < 1e-15);
    assert_eq!(summary[1], (0.4, 0.0));
}

#[test]
fn silent_windows_give_nan_not_a_panic() {
    let c = SpikeCube::from_spikes(&[(0, 0, 0)], 2, 1, 30).unwrap();
    let d = trial_differences(&WindowCounts::new(&c, 10));
    assert_eq!(d[0][0], 1.0);
    assert!(d[0][20].is_nan());
}

#[test]
fn bins_are_non_overlapping_means_and_drop_the_remainder() {
    let spikes: Vec<(u16, u32, u32)> = vec![(0, 0, 0), (0, 9, 0), (0, 10, 1), (0, 24, 1)];
    let m = binned_means(&SpikeCube::from_spikes(&spikes, 1, 2, 25).unwrap(), 0, 10);
    assert_eq!((m.nrows(), m.ncols()), (2, 2));
    assert_eq!(
        (m[(0, 0)], m[(1, 0)], m[(0, 1)], m[(1, 1)]),
        (0.2, 0.0, 0.0, 0.1)
    );
}

/// The Gram-matrix route, the authors' eigh route (which itself goes through the Gram matrix
/// for wide data), the thin SVD and the full p × p covariance eigen-decomposition give the same
/// PC scores on wide binned spike data.
#[test]
fn pca_routes_agree_on_wide_binned_spikes() {
    let c = random_cube(1, 400, 210, 0.15, 3);
    let x = binned_means(&c, 0, 10);
    let (n, p) = (x.nrows(), x.ncols());
    let gram = pca_gram(x.as_ref(), 2).unwrap();
    let authors = pca_eigh_authors(x.as_ref(), 2, SignRule::MaxAbsLoadingPositive).unwrap();
    let svd = pca(x.as_ref(), 2, SignRule::MaxAbsLoadingPositive).unwrap();
    // Full covariance route: eigenvectors of the 400 × 400 ddof-1 covariance, same sign rule.
    let mean: Vec<f64> = (0..p)
        .map(|j| (0..n).map(|i| x[(i, j)]).sum::<f64>() / n as f64)
        .collect();
    let xc = Mat::<f64>::from_fn(n, p, |i, j| x[(i, j)] - mean[j]);
    let cov = Mat::<f64>::from_fn(p, p, |a, b| {
        (0..n).map(|i| xc[(i, a)] * xc[(i, b)]).sum::<f64>() / (n as f64 - 1.0)
    });
    let (_, vecs) = crate::stats::linalg::eigh(cov.as_ref()).unwrap();
    for comp in 0..2 {
        let mut v: Vec<f64> = (0..p).map(|j| vecs[(j, p - 1 - comp)]).collect();
        let big = v
            .iter()
            .cloned()
            .fold(0.0f64, |m, e| if e.abs() > m.abs() { e } else { m });
        if big < 0.0 {
            v.iter_mut().for_each(|e| *e = -*e);
        }
        let full: Vec<f64> = (0..n)
            .map(|i| (0..p).map(|j| xc[(i, j)] * v[j]).sum())
            .collect();
        for i in 0..n {
            for (name, s) in [
                ("gram", gram[comp][i]),
                ("authors", authors.scores[comp][i]),
                ("svd", svd.scores[comp][i]),
            ] {
                assert!(
                    (s - full[i]).abs() < 1e-10,
                    "{name}: component {comp}, bin {i}: {s} vs {}",
                    full[i]
                );
            }
        }
    }
    assert!(pca_gram(x.as_ref(), 21).is_err());
}

#[test]
fn a_component_without_variance_has_nan_scores() {
    // Rank 1: every row is a multiple of one pattern, so PC2 has no direction.
    let x = Mat::<f64>::from_fn(6, 4, |i, j| (i as f64) * [1.0, 2.0, 0.0, 1.0][j]);
    let s = pca_gram(x.as_ref(), 2).unwrap();
    assert!(s[0].iter().all(|v| v.is_finite()));
    assert!(s[1].iter().all(|v| v.is_nan()));
}

#[test]
fn identical_trials_have_zero_pca_spread_in_both_variants() {
    let one = random_cube(1, 60, 210, 0.2, 9);
    let spikes: Vec<(u16, u32, u32)> = (0..5u16)
        .flat_map(|t| {
            let one = &one;
            (0..60u32).flat_map(move |n| {
                one.train(0, n as usize)
                    .iter()
                    .enumerate()
                    .filter(|v| *v.1 == 1)
                    .map(move |(s, _)| (t, s as u32, n))
            })
        })
        .collect();
    let c = SpikeCube::from_spikes(&spikes, 5, 60, 210).unwrap();
    for v in PcaVariant::ALL {
        let s = trial_scores(&c, 10, 2, v).unwrap();
        assert_eq!(s.scores.len(), 5);
        assert_eq!(s.scores[0][0].len(), 21);
        let mses = super::pca::pair_mses(&s);
        assert_eq!(mses.len(), 10);
        assert!(mses.iter().all(|&m| m.abs() < 1e-20), "{v:?}: {mses:?}");
        assert!(pc1_sd_per_bin(&s).iter().all(|&sd| sd < 1e-12));
    }
}

#[test]
fn normalised_mse_and_pc1_sd_closed_forms() {
    // MSE = ((0−2)² + (2−0)²)/2 = 4, joint range 2 − 0 = 2 → 2.
    assert_eq!(normalised_mse(&[0.0, 2.0], &[2.0, 0.0]), 2.0);
    // PC1 of two trials at ±1 in every bin: population SD 1.
    let s = TrialScores {
        variant: PcaVariant::PerTrial,
        scores: vec![vec![vec![1.0; 3]], vec![vec![-1.0; 3]]],
    };
    assert_eq!(pc1_sd_per_bin(&s), vec![1.0; 3]);
}
