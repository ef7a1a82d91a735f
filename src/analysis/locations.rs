//! Similar near, distinct far? How different the activity evoked from two input locations is,
//! against the torus distance between them (the paper's hypothesis for several inputs;
//! docs/sweeps.md, "Input locations").
//!
//! * **Activity of a location**: the trial-averaged E activity in non-overlapping bins of
//!   `bin_steps` recorded steps (spikes per neuron and bin, averaged over trials), a neurons ×
//!   bins matrix A. Even and odd trials are also averaged apart, for the floor.
//! * **Dissimilarity** of two activities: D(A, B) = ‖A − B‖²_F / (‖A‖²_F + ‖B‖²_F)
//!   = 1 − 2⟨A, B⟩ / (‖A‖²_F + ‖B‖²_F), in [0, 1] for non-negative activities (0: equal; 1: no
//!   neuron active in the same bin under both). D is amplitude-sensitive (the same pattern at a
//!   fifth of the rate gives D ≈ 0.62), so the study's rule uses the **rate-normalised**
//!   D̂(A, B) = D(A/‖A‖, B/‖B‖) = 1 − cos(A, B), which compares patterns only.
//! * Both leave out the neurons of the two locations' input patches (driven by the generators,
//!   so they differ between locations whatever the network does), and both are undefined (NaN)
//!   when a location is **silent** (`crate::analysis::activity`): silence is a state, not the
//!   "maximally distinct" D = 1 it would otherwise score.
//! * **Floor**: D̂(A_even, A_odd) of one location — the trial-to-trial difference — averaged
//!   over the active locations.
//! * **Between networks**: D̂ of the same location in two different networks (consecutive seeds,
//!   cyclically), averaged over locations: what "as distinct as another network" means.
//! * **Torus distance** of two patches: the Euclidean distance of their corners on the E torus
//!   (the patches have the same size, so corners and centres give the same distance).
//! * **Per seed**, Spearman's ρ between distance and D̂ over the pairs of active locations (and
//!   the same for D, as reported).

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

/// The neurons × bins activities `a` and `b` restricted to the neurons `keep` marks.
fn kept<'a>(
    a: &'a [f64],
    b: &'a [f64],
    bins: usize,
    keep: &'a [bool],
) -> impl Iterator<Item = (f64, f64)> + 'a {
    assert_eq!(a.len(), b.len(), "activities of different shapes");
    assert_eq!(a.len(), keep.len() * bins, "a mask of another network");
    a.chunks(bins)
        .zip(b.chunks(bins))
        .zip(keep)
        .filter(|(_, &k)| k)
        .flat_map(|((x, y), _)| x.iter().copied().zip(y.iter().copied()))
}

/// D over the neurons `keep` marks (see [`dissimilarity`]).
pub fn dissimilarity_kept(a: &[f64], b: &[f64], bins: usize, keep: &[bool]) -> f64 {
    let (mut diff, mut scale) = (0.0, 0.0);
    for (x, y) in kept(a, b, bins, keep) {
        diff += (x - y) * (x - y);
        scale += x * x + y * y;
    }
    if scale == 0.0 {
        f64::NAN
    } else {
        diff / scale
    }
}

/// The rate-normalised D̂ = 1 − cos(A, B) over the neurons `keep` marks: D of the patterns scaled
/// to unit norm, blind to a common change of rate; NaN when either is zero.
pub fn normalised_dissimilarity(a: &[f64], b: &[f64], bins: usize, keep: &[bool]) -> f64 {
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in kept(a, b, bins, keep) {
        ab += x * y;
        aa += x * x;
        bb += y * y;
    }
    if aa == 0.0 || bb == 0.0 {
        f64::NAN
    } else {
        (1.0 - ab / (aa.sqrt() * bb.sqrt())).max(0.0)
    }
}

/// The mask of `neurons` neurons without those of the `patches`.
pub fn without_patches(neurons: usize, patches: &[&[u32]]) -> Vec<bool> {
    let mut keep = vec![true; neurons];
    for n in patches.iter().flat_map(|p| p.iter()) {
        if let Some(k) = keep.get_mut(*n as usize) {
            *k = false;
        }
    }
    keep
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
    /// D and the rate-normalised D̂ outside both input patches; NaN if either location is silent.
    pub dissimilarity: f64,
    pub normalised: f64,
}

/// What one network of one seed says.
#[derive(Clone, Debug)]
pub struct SeedLocations {
    pub pairs: Vec<Pair>,
    /// Per location, D̂(even trials, odd trials) outside its patch (NaN if silent).
    pub within: Vec<f64>,
    /// Spearman ρ of distance and D̂ over the pairs with a defined D̂ (the rule's), and of
    /// distance and D.
    pub rho: f64,
    pub rho_unnormalised: f64,
}

/// Every pair of `activities` (one per location, at `positions` on the `side` torus, with the
/// input `patches` each drives and whether it is `silent`).
pub fn analyse_seed(
    activities: &[LocationActivity],
    positions: &[(u32, u32)],
    side: u32,
    patches: &[Vec<u32>],
    silent: &[bool],
) -> SeedLocations {
    let n = activities.len();
    assert!(positions.len() == n && patches.len() == n && silent.len() == n);
    let mut pairs = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            let (x, y) = (&activities[a], &activities[b]);
            let keep = without_patches(x.neurons, &[&patches[a], &patches[b]]);
            let either_silent = silent[a] || silent[b];
            let measure = |f: fn(&[f64], &[f64], usize, &[bool]) -> f64| {
                if either_silent {
                    f64::NAN
                } else {
                    f(&x.all, &y.all, x.bins, &keep)
                }
            };
            pairs.push(Pair {
                a,
                b,
                distance: torus_distance(positions[a], positions[b], side),
                dissimilarity: measure(dissimilarity_kept),
                normalised: measure(normalised_dissimilarity),
            });
        }
    }
    let rho_of = |d: fn(&Pair) -> f64| {
        let defined: Vec<&Pair> = pairs.iter().filter(|p| d(p).is_finite()).collect();
        spearman_rho(
            &defined.iter().map(|p| p.distance).collect::<Vec<_>>(),
            &defined.iter().map(|p| d(p)).collect::<Vec<_>>(),
        )
    };
    let within = activities
        .iter()
        .zip(patches)
        .zip(silent)
        .map(|((x, patch), &s)| {
            if s {
                f64::NAN
            } else {
                let keep = without_patches(x.neurons, &[patch]);
                normalised_dissimilarity(&x.even, &x.odd, x.bins, &keep)
            }
        })
        .collect();
    SeedLocations {
        rho: rho_of(|p| p.normalised),
        rho_unnormalised: rho_of(|p| p.dissimilarity),
        pairs,
        within,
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
        let patches = vec![vec![]; 4];
        let r = analyse_seed(&acts, &pos, 60, &patches, &[false; 4]);
        assert_eq!(r.pairs.len(), 6);
        assert_eq!(r.within, vec![0.0; 4]);
        // Distances 2, 4, 6 and D growing with the block offset: perfect rank agreement.
        assert!((r.rho - 1.0).abs() < 1e-12, "{}", r.rho);
        assert!((r.rho_unnormalised - 1.0).abs() < 1e-12);
        // A silent location enters no pair: three of the six pairs are left.
        let r = analyse_seed(&acts, &pos, 60, &patches, &[false, false, false, true]);
        assert_eq!(
            r.pairs.iter().filter(|p| p.normalised.is_finite()).count(),
            3
        );
        assert!(r.within[3].is_nan());
    }

    #[test]
    fn the_normalised_dissimilarity_sees_patterns_not_rates() {
        let a = [1.0, 2.0, 0.0, 4.0];
        let fifth: Vec<f64> = a.iter().map(|x| x / 5.0).collect();
        let keep = [true, true];
        // The same pattern at a fifth of the rate: D = 16/26 ≈ 0.62, D̂ = 0.
        let d = dissimilarity_kept(&a, &fifth, 2, &keep);
        assert!((d - (0.64 / 1.04)).abs() < 1e-12, "{d}");
        assert!(normalised_dissimilarity(&a, &fifth, 2, &keep).abs() < 1e-12);
        // Disjoint patterns: 1 either way; a silent one: undefined.
        let b = [0.0, 0.0, 3.0, 0.0];
        assert_eq!(normalised_dissimilarity(&a, &b, 2, &keep), 1.0);
        assert!(normalised_dissimilarity(&a, &[0.0; 4], 2, &keep).is_nan());
        // Leaving out neuron 1 (bins 2, 3) leaves a = (1, 2), b = (0, 0): b is silent there.
        let keep1 = without_patches(2, &[&[1]]);
        assert_eq!(keep1, vec![true, false]);
        assert!(normalised_dissimilarity(&a, &b, 2, &keep1).is_nan());
        assert!((dissimilarity_kept(&a, &b, 2, &keep1) - 1.0).abs() < 1e-12);
    }
}
