//! One read-out for several input locations — the paper's "train multiple trajectories from
//! different input locations" (docs/sweeps.md, "Several trajectories from several inputs").
//!
//! The recordings of K locations (each the 25-trial protocol with the input patch there) are
//! stacked; the train trials of location k are paired with trajectory k, and the fit is tested
//! on the test trial of every location. The read-outs are the paper's generalisation read-outs
//! (the task that tests on a trial it did not train on): the reservoir's elastic net over every
//! E neuron (statsmodels' `fit_regularized`, as [`super::fit`]) and the pool's minimum-norm least
//! squares. One fit predicts the three coordinates (x, y, z): one output per coordinate, whose
//! target is trajectory k's on the rows of location k.
//!
//! The location sets grow from a reference location (the paper's patch) by a stated rule:
//! * **far** — greedy farthest points: each next location maximises its smallest torus distance
//!   to those already chosen (ties: lowest point index);
//! * **adjacent** — the control: the locations nearest to the reference, by torus distance
//!   (ties: lowest point index).
//!
//! A fit on one location (K = 1) is the paper's generalisation fit of one trajectory; this is
//! what each location of a set is compared with ("alone").

use anyhow::{bail, ensure, Context, Result};
use faer::Mat;

use super::features::{design_matrix, Binned};
use super::fit::{nrmse, Settings, DIMS};
use super::lstsq::apply;
use super::sparse::{elastic_net_design, predict};
use crate::analysis::locations::torus_distance;
use crate::stats::regression::{fit_regularized_sparse_many, lstsq_min_norm_many};

/// The two ways of choosing K locations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LocationSet {
    Far,
    Adjacent,
}

impl LocationSet {
    pub const ALL: [LocationSet; 2] = [LocationSet::Far, LocationSet::Adjacent];
    pub fn as_str(self) -> &'static str {
        match self {
            LocationSet::Far => "far",
            LocationSet::Adjacent => "adjacent",
        }
    }
}

/// The first `k` locations of a set, as point indices in set order (position 0 the reference).
pub fn choose_set(
    set: LocationSet,
    corners: &[(u32, u32)],
    side: u32,
    reference: usize,
    k: usize,
) -> Result<Vec<usize>> {
    ensure!(
        reference < corners.len(),
        "location set: reference point {reference} of {} points",
        corners.len()
    );
    ensure!(
        (1..=corners.len()).contains(&k),
        "location set: {k} locations of {} points",
        corners.len()
    );
    let d = |a: usize, b: usize| torus_distance(corners[a], corners[b], side);
    let mut chosen = vec![reference];
    while chosen.len() < k {
        let score = |p: usize| match set {
            LocationSet::Far => chosen
                .iter()
                .map(|&c| d(p, c))
                .fold(f64::INFINITY, f64::min),
            LocationSet::Adjacent => -d(p, reference),
        };
        let next = (0..corners.len())
            .filter(|p| !chosen.contains(p))
            // The largest score, the first index among equals.
            .fold(None, |best: Option<(usize, f64)>, p| match best {
                Some((_, s)) if score(p) <= s => best,
                _ => Some((p, score(p))),
            })
            .map(|(p, _)| p)
            .context("internal: no location left")?;
        chosen.push(next);
    }
    Ok(chosen)
}

/// The recordings of several locations as one: trial k·T + t is trial t of part k.
pub fn stack(parts: &[&Binned]) -> Result<Binned> {
    let first = parts.first().context("stack: no recordings")?;
    let mut counts = Vec::with_capacity(parts.len() * first.all_counts().len());
    for p in parts {
        if (p.trials, p.neurons, p.n_bins, p.bin_steps)
            != (first.trials, first.neurons, first.n_bins, first.bin_steps)
        {
            bail!(
                "stack: recordings of different shapes ({} trials × {} neurons × {} bins and {} × {} × {})",
                first.trials, first.neurons, first.n_bins, p.trials, p.neurons, p.n_bins
            );
        }
        counts.extend_from_slice(p.all_counts());
    }
    Binned::from_counts(
        parts.len() * first.trials,
        first.neurons,
        first.n_bins,
        first.bin_steps,
        counts,
    )
}

/// NRMSE of each location's test trial (mean over x, y, z) for both read-outs, in set order.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiFit {
    pub reservoir: Vec<f64>,
    pub pool: Vec<f64>,
}

/// One read-out per kind trained on `reservoir[k]` / `pool[k]` → `targets[trajectories[k]]`.
pub fn fit_locations(
    reservoir: &[&Binned],
    pool: &[&Binned],
    targets: &[[Vec<f64>; 3]],
    trajectories: &[usize],
    s: &Settings,
) -> Result<MultiFit> {
    let k = trajectories.len();
    ensure!(
        k >= 1 && reservoir.len() == k && pool.len() == k,
        "location read-out: {k} trajectories for {} and {} recordings",
        reservoir.len(),
        pool.len()
    );
    if let Some(&t) = trajectories.iter().find(|&&t| t >= targets.len()) {
        bail!(
            "location read-out: trajectory {t} of {} available",
            targets.len()
        );
    }
    let per_location = reservoir[0].trials;
    ensure!(
        s.test_trial < per_location && s.generalisation_train_trials <= per_location,
        "location read-out: test trial {} and {} train trials of {per_location} recorded",
        s.test_trial,
        s.generalisation_train_trials
    );
    let nb = reservoir[0].n_bins;
    if targets.iter().any(|t| t.iter().any(|d| d.len() != nb)) {
        bail!("location read-out: every target needs {nb} samples (one per bin)");
    }
    let train: Vec<usize> = (0..k)
        .flat_map(|loc| (0..s.generalisation_train_trials).map(move |t| loc * per_location + t))
        .collect();
    let tests: Vec<usize> = (0..k)
        .map(|loc| loc * per_location + s.test_trial)
        .collect();
    let y = Mat::<f64>::from_fn(train.len() * nb, DIMS.len(), |r, d| {
        let loc = train[r / nb] / per_location;
        targets[trajectories[loc]][d][r % nb]
    });
    let score = |loc: usize, preds: &[Vec<f64>]| -> Result<f64> {
        let target = &targets[trajectories[loc]];
        let mut sum = 0.0;
        for (t, p) in target.iter().zip(preds) {
            sum += nrmse(t, p)?;
        }
        Ok(sum / DIMS.len() as f64)
    };

    // The reservoir: the elastic net on the coded sparse design (bit for bit the dense fit's).
    let stacked = stack(reservoir)?;
    let design = elastic_net_design(&stacked, &train)?;
    let fits =
        fit_regularized_sparse_many(&design, y.as_ref(), &s.elastic_net_options(design.ncols()))
            .context("reservoir elastic net over locations")?;
    drop(design);
    let betas: Vec<&[f64]> = fits.iter().map(|f| f.params.as_slice()).collect();
    let reservoir_nrmse = tests
        .iter()
        .enumerate()
        .map(|(loc, &trial)| score(loc, &predict(&stacked, trial, &betas)))
        .collect::<Result<Vec<_>>>()?;
    drop(stacked);

    // The pool: minimum-norm least squares on the dense design (a few dozen columns).
    let stacked = stack(pool)?;
    let x = design_matrix(&stacked, &train);
    let fits = lstsq_min_norm_many(x.as_ref(), y.as_ref(), Some(s.lstsq_rcond))
        .context("pool least squares over locations")?;
    let pool_nrmse = tests
        .iter()
        .enumerate()
        .map(|(loc, &trial)| {
            let x_test = design_matrix(&stacked, &[trial]);
            let preds: Vec<Vec<f64>> = fits
                .iter()
                .map(|f| apply(x_test.as_ref(), &f.params))
                .collect();
            score(loc, &preds)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(MultiFit {
        reservoir: reservoir_nrmse,
        pool: pool_nrmse,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::readout::fit::{fit_cell, outputs, Readout, Task};

    /// The readout tests' settings, with a smoothing window that fits 12 bins.
    fn settings(trials: usize) -> Settings {
        Settings {
            savgol_window: 5,
            ..super::super::tests::settings(trials)
        }
    }

    /// Deterministic pseudo-random counts in 0..=bin_steps.
    fn binned(trials: usize, neurons: usize, n_bins: usize, seed: u64) -> Binned {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let counts = (0..trials * neurons * n_bins)
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((x >> 33) % 4) as u16
            })
            .collect();
        Binned::from_counts(trials, neurons, n_bins, 3, counts).unwrap()
    }

    fn targets(n: usize, n_bins: usize) -> Vec<[Vec<f64>; 3]> {
        (0..n)
            .map(|t| {
                let f = |d: usize| -> Vec<f64> {
                    (0..n_bins)
                        .map(|i| ((i as f64) * 0.3 * (t + 1) as f64 + d as f64).sin())
                        .collect()
                };
                [f(0), f(1), f(2)]
            })
            .collect()
    }

    #[test]
    fn sets_grow_by_their_rule() {
        // A row of five corners on a 40-torus and one far off it.
        let corners = [(0, 0), (0, 5), (0, 10), (0, 20), (20, 20), (0, 35)];
        let far = choose_set(LocationSet::Far, &corners, 40, 0, 4).unwrap();
        // From (0, 0): (20, 20) is 28.3 away; then (0, 20) and (0, 10) are 20 and 10 from
        // (0,0) but (0, 20) is only 20 from (20, 20), (0, 10) min(10, 22.4) = 10.
        assert_eq!(far, vec![0, 4, 3, 2]);
        let adjacent = choose_set(LocationSet::Adjacent, &corners, 40, 0, 4).unwrap();
        // (0, 5) and (0, 35) are both 5 away (the torus wraps): the lower index first.
        assert_eq!(adjacent, vec![0, 1, 5, 2]);
        assert!(choose_set(LocationSet::Far, &corners, 40, 0, 7).is_err());
    }

    #[test]
    fn stacking_puts_each_location_behind_the_last() {
        let (a, b) = (binned(3, 4, 5, 1), binned(3, 4, 5, 2));
        let s = stack(&[&a, &b]).unwrap();
        assert_eq!(s.trials, 6);
        assert_eq!(s.counts(4, 2), b.counts(1, 2));
        assert_eq!(s.counts(2, 3), a.counts(2, 3));
        assert!(stack(&[&a, &binned(3, 5, 5, 3)]).is_err());
    }

    #[test]
    fn one_location_is_the_papers_generalisation_fit() {
        // K = 1 with trajectory 0: the elastic net and the pool fit of `fit_cell` on outputs
        // 0..3, the same numbers bit for bit.
        let (trials, nb) = (6, 12);
        let (res, pool) = (binned(trials, 9, nb, 5), binned(trials, 4, nb, 6));
        let tg = targets(2, nb);
        let s = settings(trials);
        let multi = fit_locations(&[&res], &[&pool], &tg, &[0], &s).unwrap();
        let outs: Vec<Vec<f64>> = outputs(&tg[..1]);
        for (readout, b, got) in [
            (Readout::Reservoir, &res, multi.reservoir[0]),
            (Readout::Pool, &pool, multi.pool[0]),
        ] {
            let cell = fit_cell(b, &outs, Task::Generalisation, readout, &s).unwrap();
            let mean = cell.nrmse.iter().sum::<f64>() / 3.0;
            assert!(
                (mean - got).abs() <= 1e-15 * mean.abs(),
                "{readout:?}: {mean} vs {got}"
            );
        }
    }

    #[test]
    fn the_pool_fit_over_two_locations_matches_numpy_lstsq() {
        // Two locations of 3 trials (train 0, 1; test 2), 3 bins, 2 pool neurons, trajectories
        // 1 and 0: X rows [1, c0/3, c1/3] of location 0's trials 0, 1, then location 1's; the
        // targets trajectory 1's rows, then trajectory 0's; predicted: trial 2 of each.
        let la = Binned::from_counts(
            3,
            2,
            3,
            3,
            vec![
                0, 1, 2, 3, 1, 0, // trial 0: neuron 0 bins, neuron 1 bins
                1, 1, 2, 2, 0, 1, // trial 1
                0, 2, 3, 3, 1, 1, // trial 2 (test)
            ],
        )
        .unwrap();
        let lb = Binned::from_counts(
            3,
            2,
            3,
            3,
            vec![
                3, 2, 0, 0, 1, 2, //
                2, 3, 1, 1, 0, 2, //
                3, 1, 1, 0, 2, 2, //
            ],
        )
        .unwrap();
        let tg = vec![
            [
                vec![0.0, 1.0, 2.0],
                vec![1.0, 0.5, 0.0],
                vec![0.2, 0.4, 0.9],
            ],
            [
                vec![2.0, 1.0, 0.5],
                vec![0.0, 0.3, 0.1],
                vec![1.0, 1.5, 2.5],
            ],
        ];
        let s = Settings {
            test_trial: 2,
            generalisation_train_trials: 2,
            ..settings(3)
        };
        let multi = fit_locations(&[&la, &lb], &[&la, &lb], &tg, &[1, 0], &s).unwrap();
        for (got, want) in multi.pool.iter().zip(NUMPY_POOL_NRMSE) {
            assert!((got - want).abs() < 1e-12, "{got} vs numpy {want}");
        }
    }

    /// numpy 2.4.6: `lstsq(X, Y, rcond=1e-10)` on the stacked 12 × 3 design (rank 3), then the
    /// mean over x, y, z of RMSE / range of the test trial of each location.
    const NUMPY_POOL_NRMSE: [f64; 2] = [0.7095098849047065, 0.38331163674472407];
}
