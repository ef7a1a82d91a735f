//! Read-out tests on constructed spikes whose answer is known (binning, design, a closed-form
//! fit), the fits against numpy and statsmodels ([`vectors`]), and the QR least-squares path
//! against the SVD path on the paper's networks ([`paper_networks`]).

use super::features::{bin_means, design_matrix, tile, Recording};
use super::fit::{fit_cell, Readout, Settings, Task};
use super::lstsq::fitted_values;
use crate::config::ReservoirFit;
use crate::stats::linalg::with_global_parallelism;
use faer::Mat;
use rand::{RngExt, SeedableRng};

fn rec(trials: usize, steps: usize, neurons: usize) -> Recording {
    Recording {
        trials,
        steps,
        neurons,
    }
}

#[test]
fn bins_are_forward_window_means_and_the_last_steps_are_unused() {
    // One neuron, one trial of 12 steps, spikes at steps 0, 3, 4 and 11; 3 bins of 10 steps.
    let spikes = [(0u16, 0u32, 0u32), (0, 3, 0), (0, 4, 0), (0, 11, 0)];
    let b = bin_means(&spikes, rec(1, 12, 1), 10, 3).unwrap();
    // bin i = mean over steps i..i+9: {0,3,4} → 0.3; {3,4} → 0.2; {3,4,11} → 0.3.
    assert_eq!(b.series(0, 0), &[0.3, 0.2, 0.3]);
    // Two bins: step 11 (beyond the last window 1..10) never counts.
    let b = bin_means(&spikes, rec(1, 12, 1), 10, 2).unwrap();
    assert_eq!(b.series(0, 0), &[0.3, 0.2]);
    // bin_steps = 1: the bins are the spike train itself.
    let b = bin_means(&spikes, rec(1, 12, 1), 1, 12).unwrap();
    let train: Vec<f64> = (0..12)
        .map(|s| if [0, 3, 4, 11].contains(&s) { 1.0 } else { 0.0 })
        .collect();
    assert_eq!(b.series(0, 0), &train[..]);
}

#[test]
fn binning_matches_a_direct_mean_on_random_trains() {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(3);
    let (trials, steps, neurons) = (3, 210, 5);
    let spikes: Vec<(u16, u32, u32)> = (0..trials)
        .flat_map(|t| {
            (0..steps).flat_map(move |s| (0..neurons).map(move |n| (t as u16, s as u32, n as u32)))
        })
        .filter(|_| rng.random::<f64>() < 0.15)
        .collect();
    let b = bin_means(&spikes, rec(trials, steps, neurons), 10, 200).unwrap();
    for t in 0..trials {
        for n in 0..neurons {
            let train: Vec<f64> = (0..steps)
                .map(|s| f64::from(u8::from(spikes.contains(&(t as u16, s as u32, n as u32)))))
                .collect();
            // numpy's mean of the 0/1 window: exact sum, one division.
            let direct: Vec<f64> = (0..200)
                .map(|i| train[i..i + 10].iter().sum::<f64>() / 10.0)
                .collect();
            assert_eq!(b.series(t, n), &direct[..], "trial {t}, neuron {n}");
        }
    }
}

#[test]
fn binning_edge_cases_are_errors_or_zeros() {
    // The last usable window ends exactly at the last recorded step.
    let b = bin_means(&[(0, 209, 0)], rec(1, 210, 2), 10, 201).unwrap();
    assert_eq!(b.series(0, 0)[200], 0.1);
    assert!(
        b.series(0, 1).iter().all(|&v| v == 0.0),
        "a silent neuron has all-zero bins"
    );
    let too_many = bin_means(&[], rec(1, 210, 1), 10, 202)
        .unwrap_err()
        .to_string();
    assert!(too_many.contains("need 211 recorded steps"), "{too_many}");
    assert!(bin_means(&[], rec(1, 210, 1), 0, 200).is_err());
    assert!(bin_means(&[], rec(1, 210, 1), 10, 0).is_err());
    for bad in [(1u16, 0u32, 0u32), (0, 210, 0), (0, 0, 3)] {
        let e = bin_means(&[bad], rec(1, 210, 3), 10, 200)
            .unwrap_err()
            .to_string();
        assert!(e.contains("outside the recording"), "{e}");
    }
    let e = bin_means(&[(0, 5, 1), (0, 5, 1)], rec(1, 210, 3), 10, 200)
        .unwrap_err()
        .to_string();
    assert!(e.contains("appears twice"), "{e}");
}

#[test]
fn design_matrix_stacks_trials_behind_an_intercept() {
    let spikes = [(0u16, 0u32, 1u32), (2, 1, 0)];
    let b = bin_means(&spikes, rec(3, 4, 2), 2, 3).unwrap();
    let x = design_matrix(&b, &[2, 0]);
    assert_eq!(x.shape(), (6, 3));
    assert!((0..6).all(|r| x[(r, 0)] == 1.0));
    // Rows 0..3 are trial 2 (neuron 0 spikes at step 1 → bins 0 and 1), rows 3..6 trial 0.
    let col = |c: usize| (0..6).map(|r| x[(r, c)]).collect::<Vec<_>>();
    assert_eq!(col(1), vec![0.5, 0.5, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(col(2), vec![0.0, 0.0, 0.0, 0.5, 0.0, 0.0]);
    assert_eq!(tile(&[1.0, 2.0], 3), vec![1.0, 2.0, 1.0, 2.0, 1.0, 2.0]);
}

/// Settings of the paper for `trials` trials (the last one tested); also for `multi`'s tests.
pub(super) fn settings(trials: usize) -> Settings {
    Settings {
        trials,
        test_trial: trials - 1,
        generalisation_train_trials: trials - 1,
        reservoir_representation: ReservoirFit::Lstsq,
        lstsq_rcond: 1e-10,
        elastic_net_alpha: 0.001,
        elastic_net_l1_wt: 0.05,
        elastic_net_maxiter: 50,
        elastic_net_cnvrg_tol: 1e-10,
        elastic_net_zero_tol: 1e-8,
        savgol_window: 21,
        savgol_polyorder: 1,
    }
}

/// Spikes of `neurons` neurons over `trials` identical trials of 210 steps: neuron n fires at
/// step s when the deterministic hash of (n, s) falls below its rate.
fn repeated_spikes(trials: usize, neurons: usize, seed: u64) -> Vec<(u16, u32, u32)> {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let pattern: Vec<(u32, u32)> = (0..210u32)
        .flat_map(|s| (0..neurons as u32).map(move |n| (s, n)))
        .filter(|_| rng.random::<f64>() < 0.2)
        .collect();
    (0..trials as u16)
        .flat_map(|t| pattern.iter().map(move |&(s, n)| (t, s, n)))
        .collect()
}

#[test]
fn a_feature_equal_to_the_target_gives_zero_error_and_a_shuffled_one_the_closed_form() {
    let trials = 4;
    let b = bin_means(
        &repeated_spikes(trials, 3, 11),
        rec(trials, 210, 3),
        10,
        200,
    )
    .unwrap();
    let s = settings(trials);
    let feature = b.series(0, 0).to_vec();
    // 21 outputs, each an affine image of neuron 0's bin series (in metres).
    let outputs: Vec<Vec<f64>> = (0..21)
        .map(|o| {
            feature
                .iter()
                .map(|v| 0.3 + 0.01 * o as f64 + (0.05 + 0.002 * o as f64) * v)
                .collect()
        })
        .collect();
    for (task, readout) in [
        (Task::Representation, Readout::Pool),
        (Task::Generalisation, Readout::Pool),
        (Task::Representation, Readout::Reservoir),
    ] {
        let cell = fit_cell(&b, &outputs, task, readout, &s).unwrap();
        assert!(
            cell.nrmse.iter().all(|&e| e < 1e-12),
            "{task:?} {readout:?}: {:?}",
            cell.nrmse
        );
        assert_eq!(cell.nrmse.len(), 21);
    }
    // The target is the feature in a shuffled time order; with only an intercept and neuron 0
    // the fit is y ≈ a + b·s, whose in-sample residual has a closed form.
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(5);
    let mut order: Vec<usize> = (0..200).collect();
    for i in (1..200).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
    let shuffled: Vec<f64> = order.iter().map(|&i| 0.4 + 0.05 * feature[i]).collect();
    let only_neuron0: Vec<(u16, u32, u32)> = repeated_spikes(trials, 3, 11)
        .into_iter()
        .filter(|s| s.2 == 0)
        .collect();
    let b0 = bin_means(&only_neuron0, rec(trials, 210, 1), 10, 200).unwrap();
    let cell = fit_cell(
        &b0,
        &vec![shuffled.clone(); 21],
        Task::Representation,
        Readout::Pool,
        &s,
    )
    .unwrap();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (ms, my) = (mean(&feature), mean(&shuffled));
    let cov: f64 = feature
        .iter()
        .zip(&shuffled)
        .map(|(a, c)| (a - ms) * (c - my))
        .sum();
    let var: f64 = feature.iter().map(|a| (a - ms).powi(2)).sum();
    let resid: Vec<f64> = feature
        .iter()
        .zip(&shuffled)
        .map(|(a, c)| c - my - cov / var * (a - ms))
        .collect();
    let range = shuffled.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - shuffled.iter().cloned().fold(f64::INFINITY, f64::min);
    let expected = (resid.iter().map(|r| r * r).sum::<f64>() / 200.0).sqrt() / range;
    assert!(
        expected > 0.15,
        "a shuffled feature explains little: closed form {expected}"
    );
    for e in &cell.nrmse {
        assert!(
            (e - expected).abs() < 1e-12 * expected,
            "{e} vs closed form {expected}"
        );
    }
    // The generalisation reservoir (elastic net) on the shuffled feature is no better.
    let cell = fit_cell(
        &b0,
        &vec![shuffled; 21],
        Task::Generalisation,
        Readout::Reservoir,
        &s,
    )
    .unwrap();
    assert!(
        cell.nrmse.iter().all(|&e| e > 0.9 * expected),
        "{:?}",
        cell.nrmse
    );
}

#[test]
fn reservoir_representation_switches_only_the_representation_reservoir() {
    let trials = 5;
    let b = bin_means(&repeated_spikes(trials, 6, 8), rec(trials, 210, 6), 10, 200).unwrap();
    let outputs: Vec<Vec<f64>> = (0..3)
        .map(|o| {
            (0..200)
                .map(|i| 0.3 + 0.1 * ((i as f64) * 0.02 + o as f64).sin())
                .collect()
        })
        .collect();
    let mut s = settings(trials);
    let method = |s: &Settings, task, readout| {
        fit_cell(&b, &outputs, task, readout, s)
            .unwrap()
            .info
            .method
    };
    assert_eq!(
        method(&s, Task::Representation, Readout::Reservoir),
        "lstsq"
    );
    assert_eq!(
        method(&s, Task::Generalisation, Readout::Reservoir),
        "elastic_net"
    );
    s.reservoir_representation = ReservoirFit::ElasticNet;
    assert_eq!(
        method(&s, Task::Representation, Readout::Reservoir),
        "elastic_net"
    );
    assert_eq!(method(&s, Task::Representation, Readout::Pool), "lstsq");
    assert_eq!(method(&s, Task::Generalisation, Readout::Pool), "lstsq");
}

/// A paper-like design with silent neurons, duplicated columns and one column that is the sum
/// of two others: rank deficient in exactly known ways.
fn structured_design(seed: u64) -> (Mat<f64>, Mat<f64>) {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let (n, p) = (600, 61);
    let mut x = Mat::<f64>::from_fn(n, p, |_, j| {
        if j == 0 {
            1.0
        } else {
            f64::from(rng.random_range(0u8..=10)) / 10.0
        }
    });
    for i in 0..n {
        x[(i, 5)] = 0.0; // silent
        x[(i, 9)] = x[(i, 3)]; // duplicate
        x[(i, 20)] = x[(i, 11)] + x[(i, 12)]; // sum
    }
    let y = Mat::<f64>::from_fn(n, 3, |i, c| {
        ((i % 200) as f64 * 0.05 * (c + 1) as f64).sin() + 0.1 * x[(i, 7)]
    });
    (x, y)
}

fn max_abs_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let mut m = 0.0f64;
    for c in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max((a[(i, c)] - b[(i, c)]).abs());
        }
    }
    m
}

#[test]
fn qr_path_does_not_depend_on_faers_global_parallelism() {
    let (x, y) = structured_design(5);
    let fit = || fitted_values(x.as_ref(), y.as_ref(), 1e-10).unwrap();
    let seq = with_global_parallelism(faer::Par::Seq, fit);
    let par = with_global_parallelism(faer::Par::rayon(2), fit);
    assert_eq!(max_abs_diff(&seq.values, &par.values), 0.0);
}

mod paper_networks;
mod vectors;
mod wide;
