//! Similar near, distinct far? How different the activity evoked from two input locations is,
//! against the torus distance between them (the paper's hypothesis for several inputs;
//! docs/sweeps.md, "Input locations").
//!
//! * **Activity of a location**: the trial-averaged E activity in non-overlapping bins of
//!   `bin_steps` recorded steps (spikes per neuron and bin, averaged over trials), a neurons ×
//!   bins matrix A. Even and odd trials are also averaged apart, for the floor.
//! * **Dissimilarity** of two activities: D(A, B) = ‖A − B‖²_F / (‖A‖²_F + ‖B‖²_F)
//!   = 1 − 2⟨A, B⟩ / (‖A‖²_F + ‖B‖²_F), in [0, 1] for non-negative activities (0: equal; 1: no
//!   neuron active in the same bin under both, or one of them silent); NaN when both are silent.
//! * **Floor**: D(A_even, A_odd) of one location — the trial-to-trial difference — averaged over
//!   the locations.
//! * **Between networks**: D of the same location in two different networks (consecutive seeds,
//!   cyclically), averaged over locations: what "as distinct as another network" means.
//! * **Torus distance** of two patches: the Euclidean distance of their corners on the E torus
//!   (the patches have the same size, so corners and centres give the same distance).
//! * **Per seed**, Spearman's ρ between distance and D over all pairs of locations.

use crate::stats::spearman::spearman_rho;

/// The binned activity of one location in one network.
#[derive(Clone, Debug)]
pub struct LocationActivity {
    pub neurons: usize,
    pub bins: usize,
    /// Trial-averaged spikes per neuron and bin, `neuron · bins + bin`.
    pub all: Vec<f64>,
    /// The same over the even trials (0, 2, …) and over the odd ones.
    pub even: Vec<f64>,
    pub odd: Vec<f64>,
}

impl LocationActivity {
    /// From (trial, step, neuron) spikes of `trials` trials of `steps` recorded steps; the bins
    /// are `steps / bin_steps` whole bins (a last partial bin is dropped).
    pub fn from_spikes(
        spikes: &[(u16, u32, u32)],
        trials: usize,
        neurons: usize,
        steps: usize,
        bin_steps: usize,
    ) -> anyhow::Result<Self> {
        anyhow::ensure!(
            trials >= 2 && bin_steps >= 1 && steps >= bin_steps,
            "location activity: {trials} trials (at least 2) and bins of {bin_steps} of {steps} steps"
        );
        let bins = steps / bin_steps;
        let (mut even, mut odd) = (vec![0.0; neurons * bins], vec![0.0; neurons * bins]);
        for &(t, s, n) in spikes {
            let (t, s, n) = (t as usize, s as usize, n as usize);
            anyhow::ensure!(
                t < trials && s < steps && n < neurons,
                "spike (trial {t}, step {s}, neuron {n}) outside {trials} trials × {steps} steps × {neurons} neurons"
            );
            let b = s / bin_steps;
            if b < bins {
                let half = if t % 2 == 0 { &mut even } else { &mut odd };
                half[n * bins + b] += 1.0;
            }
        }
        let (n_even, n_odd) = (trials.div_ceil(2), trials / 2);
        let all = even
            .iter()
            .zip(&odd)
            .map(|(e, o)| (e + o) / trials as f64)
            .collect();
        even.iter_mut().for_each(|v| *v /= n_even as f64);
        odd.iter_mut().for_each(|v| *v /= n_odd as f64);
        Ok(LocationActivity {
            neurons,
            bins,
            all,
            even,
            odd,
        })
    }
}

/// D(A, B) = ‖A − B‖²_F / (‖A‖²_F + ‖B‖²_F); NaN when both are zero.
pub fn dissimilarity(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "activities of different shapes");
    let square = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
    let diff = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
    let scale = square(a) + square(b);
    if scale == 0.0 {
        f64::NAN
    } else {
        diff / scale
    }
}

/// Euclidean distance of two grid positions on a `side` × `side` torus.
pub fn torus_distance(a: (u32, u32), b: (u32, u32), side: u32) -> f64 {
    let wrap = |x: u32, y: u32| {
        let d = x.abs_diff(y);
        d.min(side - d) as f64
    };
    wrap(a.0, b.0).hypot(wrap(a.1, b.1))
}

/// One pair of locations in one network.
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    pub a: usize,
    pub b: usize,
    pub distance: f64,
    pub dissimilarity: f64,
}

/// What one network of one seed says.
#[derive(Clone, Debug)]
pub struct SeedLocations {
    pub pairs: Vec<Pair>,
    /// Per location, D(even trials, odd trials).
    pub within: Vec<f64>,
    /// Spearman ρ of distance and dissimilarity over the pairs with a defined D.
    pub rho: f64,
}

/// Every pair of `activities` (one per location, at `positions` on the `side` torus).
pub fn analyse_seed(
    activities: &[LocationActivity],
    positions: &[(u32, u32)],
    side: u32,
) -> SeedLocations {
    assert_eq!(activities.len(), positions.len());
    let mut pairs = Vec::new();
    for a in 0..activities.len() {
        for b in a + 1..activities.len() {
            pairs.push(Pair {
                a,
                b,
                distance: torus_distance(positions[a], positions[b], side),
                dissimilarity: dissimilarity(&activities[a].all, &activities[b].all),
            });
        }
    }
    let defined: Vec<&Pair> = pairs
        .iter()
        .filter(|p| p.dissimilarity.is_finite())
        .collect();
    let rho = spearman_rho(
        &defined.iter().map(|p| p.distance).collect::<Vec<_>>(),
        &defined.iter().map(|p| p.dissimilarity).collect::<Vec<_>>(),
    );
    SeedLocations {
        pairs,
        within: activities
            .iter()
            .map(|a| dissimilarity(&a.even, &a.odd))
            .collect(),
        rho,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dissimilarity_is_zero_for_equal_one_for_disjoint_and_nan_for_silence() {
        assert_eq!(dissimilarity(&[1.0, 2.0], &[1.0, 2.0]), 0.0);
        assert_eq!(dissimilarity(&[1.0, 0.0], &[0.0, 3.0]), 1.0);
        assert_eq!(dissimilarity(&[2.0, 0.0], &[0.0, 0.0]), 1.0);
        // ‖(1, 1) − (1, 0)‖² = 1; ‖(1, 1)‖² + ‖(1, 0)‖² = 3.
        assert!((dissimilarity(&[1.0, 1.0], &[1.0, 0.0]) - 1.0 / 3.0).abs() < 1e-15);
        assert!(dissimilarity(&[0.0, 0.0], &[0.0, 0.0]).is_nan());
    }

    #[test]
    fn torus_distance_wraps() {
        assert_eq!(torus_distance((0, 0), (3, 4), 60), 5.0);
        assert_eq!(torus_distance((0, 0), (57, 56), 60), 5.0);
        assert_eq!(torus_distance((24, 44), (24, 12), 60), 28.0);
    }

    #[test]
    fn activity_averages_trials_and_halves() {
        // 3 trials, 2 neurons, 4 steps, bins of 2: neuron 1 fires at step 3 in trials 0 and 1.
        let a =
            LocationActivity::from_spikes(&[(0, 3, 1), (1, 3, 1), (2, 0, 0)], 3, 2, 4, 2).unwrap();
        assert_eq!(a.bins, 2);
        assert_eq!(a.all, vec![1.0 / 3.0, 0.0, 0.0, 2.0 / 3.0]);
        assert_eq!(a.even, vec![0.5, 0.0, 0.0, 0.5]);
        assert_eq!(a.odd, vec![0.0, 0.0, 0.0, 1.0]);
        assert!(LocationActivity::from_spikes(&[(3, 0, 0)], 3, 2, 4, 2).is_err());
    }

    #[test]
    fn dissimilarity_that_grows_with_distance_gives_rho_one() {
        // Location i lights neuron block i..i+2 of 8: overlap shrinks with |i − j|.
        let act = |i: usize| {
            let mut v = vec![0.0; 8];
            v[i..i + 3].fill(1.0);
            LocationActivity {
                neurons: 8,
                bins: 1,
                all: v.clone(),
                even: v.clone(),
                odd: v,
            }
        };
        let acts: Vec<_> = (0..4).map(act).collect();
        let pos: Vec<(u32, u32)> = (0..4).map(|i| (0, 2 * i as u32)).collect();
        let r = analyse_seed(&acts, &pos, 60);
        assert_eq!(r.pairs.len(), 6);
        assert_eq!(r.within, vec![0.0; 4]);
        // Distances 2, 4, 6 and D growing with the block offset: perfect rank agreement.
        assert!((r.rho - 1.0).abs() < 1e-12, "{}", r.rho);
    }
}
