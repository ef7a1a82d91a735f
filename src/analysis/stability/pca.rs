//! PCA of the binned E activity (docs/model.md §7, Fig. 5C) and the two numbers the paper derives
//! from PC1: the normalised MSE between trials and the mean SD of PC1 across trials.
//!
//! Two variants, both labelled in every artifact:
//! * `per_trial` — the authors' `utils.pca` on each trial's own 21 × 3600 bin matrix (centre,
//!   ddof-1 covariance, eigh, top components), so each trial has its own basis. LAPACK's
//!   eigenvector sign is arbitrary and not portable; we fix it with the max-|loading|-positive
//!   rule (scikit-learn ≥ 1.5). The anisotropic numbers do not depend on the sign; the random
//!   network's do (docs/model.md §7, §11).
//! * `common_basis` — one PCA of all trials' bins stacked (25·21 × 3600), every trial projected
//!   on the same components: sign-stable, and a trajectory difference means a different path.

use anyhow::{bail, Result};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

use super::cube::SpikeCube;
use super::measures::{mean_sd, trial_pairs};
use crate::stats::pca::{pca_eigh_authors, SignRule};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PcaVariant {
    PerTrial,
    CommonBasis,
}

impl PcaVariant {
    pub const ALL: [PcaVariant; 2] = [PcaVariant::PerTrial, PcaVariant::CommonBasis];

    pub fn as_str(self) -> &'static str {
        match self {
            PcaVariant::PerTrial => "per_trial",
            PcaVariant::CommonBasis => "common_basis",
        }
    }
}

/// `scores[trial][component][bin]` of one variant.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialScores {
    pub variant: PcaVariant,
    pub scores: Vec<Vec<Vec<f64>>>,
}

/// Mean activity of each neuron in the non-overlapping bins `[b·w, (b+1)·w)` of one trial, as a
/// bins × neurons matrix; a last partial bin is dropped (210 steps / 10 = 21 bins).
pub fn binned_means(cube: &SpikeCube, trial: usize, bin_steps: usize) -> Mat<f64> {
    let bins = cube.steps / bin_steps;
    let mut m = Mat::<f64>::zeros(bins, cube.neurons);
    for n in 0..cube.neurons {
        let train = cube.train(trial, n);
        for b in 0..bins {
            let count: u32 = train[b * bin_steps..(b + 1) * bin_steps]
                .iter()
                .map(|&v| v as u32)
                .sum();
            m[(b, n)] = count as f64 / bin_steps as f64;
        }
    }
    m
}

/// PC scores of every trial for `variant`, `components` components each.
pub fn trial_scores(
    cube: &SpikeCube,
    bin_steps: usize,
    components: usize,
    variant: PcaVariant,
) -> Result<TrialScores> {
    let bins = cube.steps / bin_steps;
    if bins < 2 {
        bail!(
            "PCA needs at least 2 bins of {bin_steps} steps, but a trial has {} steps",
            cube.steps
        );
    }
    let binned: Vec<Mat<f64>> = (0..cube.trials)
        .map(|t| binned_means(cube, t, bin_steps))
        .collect();
    let scores = match variant {
        PcaVariant::PerTrial => binned
            .iter()
            .map(|x| {
                // A silent trial has no variance: every component's scores are exactly 0 (as
                // numpy's eigh of a zero covariance gives), and the 3600 × 3600 fallback
                // eigenproblem that a zero Gram eigenvalue would trigger is skipped.
                if is_constant(x) {
                    return Ok(vec![vec![0.0; x.nrows()]; components]);
                }
                Ok(
                    pca_eigh_authors(x.as_ref(), components, SignRule::MaxAbsLoadingPositive)?
                        .scores,
                )
            })
            .collect::<Result<Vec<_>>>()?,
        PcaVariant::CommonBasis => {
            let stacked = Mat::<f64>::from_fn(cube.trials * bins, cube.neurons, |r, n| {
                binned[r / bins][(r % bins, n)]
            });
            let all = pca_gram(stacked.as_ref(), components)?;
            (0..cube.trials)
                .map(|t| {
                    all.iter()
                        .map(|c| c[t * bins..(t + 1) * bins].to_vec())
                        .collect()
                })
                .collect()
        }
    };
    Ok(TrialScores { variant, scores })
}

/// Every column constant (e.g. a trial without spikes): zero variance in every direction.
fn is_constant(x: &Mat<f64>) -> bool {
    (0..x.ncols()).all(|j| (1..x.nrows()).all(|i| x[(i, j)] == x[(0, j)]))
}

/// The paper's "normalised MSE" of two PC1 series: mean over bins of (a − b)² divided by the
/// joint range max − min of both series (MSE/range, not range², docs/model.md §10 item 14).
pub fn normalised_mse(a: &[f64], b: &[f64]) -> f64 {
    let mse = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64;
    let (lo, hi) = a
        .iter()
        .chain(b)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    mse / (hi - lo)
}

/// [`normalised_mse`] of PC1 for every pair i > j of [`trial_pairs`].
pub fn pair_mses(s: &TrialScores) -> Vec<f64> {
    trial_pairs(s.scores.len())
        .into_iter()
        .map(|(i, j)| normalised_mse(&s.scores[i][0], &s.scores[j][0]))
        .collect()
}

/// Population SD (np.std) over trials of PC1 in each bin (the 21 values behind σ̄).
pub fn pc1_sd_per_bin(s: &TrialScores) -> Vec<f64> {
    let bins = s.scores.first().map_or(0, |t| t[0].len());
    (0..bins)
        .map(|b| mean_sd(&s.scores.iter().map(|t| t[0][b]).collect::<Vec<_>>()).1)
        .collect()
}

/// PCA scores `[component][row]` of wide data (rows ≪ columns) through the rows × rows Gram
/// matrix XcXcᵀ/(n − 1), whose non-zero eigenvalues are those of the covariance, with loadings
/// v = Xcᵀu/√((n − 1)λ) and the max-|loading|-positive sign. The same components as
/// [`pca_eigh_authors`], but the products go through faer's blocked matmul (sequential, so
/// bit-identical for any thread count): 525 × 3600 takes a fraction of a second instead of the
/// half-minute of element-wise dot products over a column-major matrix.
pub fn pca_gram(x: MatRef<'_, f64>, k: usize) -> Result<Vec<Vec<f64>>> {
    let (n, p) = (x.nrows(), x.ncols());
    if n < 2 || k == 0 || k >= n.min(p + 1) {
        bail!(
            "PCA of a {n} × {p} matrix: {k} components requested, expected 1 ..= {}",
            n.min(p + 1).saturating_sub(1)
        );
    }
    let mut xc = x.to_owned();
    for j in 0..p {
        let m = (0..n).map(|i| xc[(i, j)]).sum::<f64>() / n as f64;
        for i in 0..n {
            xc[(i, j)] -= m;
        }
    }
    let dof = n as f64 - 1.0;
    let mut gram = Mat::<f64>::zeros(n, n);
    matmul(
        gram.as_mut(),
        Accum::Replace,
        xc.as_ref(),
        xc.transpose(),
        1.0 / dof,
        Par::Seq,
    );
    let (vals, u) = crate::stats::linalg::eigh(gram.as_ref())?;
    // eigh sorts ascending: the top components are the last columns. A component without
    // variance (activity of rank < k, e.g. a network that falls silent) has no direction: its
    // scores are NaN, so every number built on it is NaN rather than an arbitrary eigenvector's.
    let top: Vec<usize> = (0..k).map(|c| n - 1 - c).collect();
    let defined: Vec<bool> = top
        .iter()
        .map(|&t| vals[t] > f64::EPSILON * n as f64 * vals[n - 1].abs() && vals[t] > 0.0)
        .collect();
    let u_top = Mat::<f64>::from_fn(n, k, |i, c| {
        if defined[c] {
            u[(i, top[c])] / (dof * vals[top[c]]).sqrt()
        } else {
            0.0
        }
    });
    let mut v = Mat::<f64>::zeros(p, k);
    matmul(
        v.as_mut(),
        Accum::Replace,
        xc.transpose(),
        u_top.as_ref(),
        1.0,
        Par::Seq,
    );
    for c in 0..k {
        let mut arg = 0;
        for j in 1..p {
            if v[(j, c)].abs() > v[(arg, c)].abs() {
                arg = j;
            }
        }
        if v[(arg, c)] < 0.0 {
            for j in 0..p {
                v[(j, c)] = -v[(j, c)];
            }
        }
    }
    let mut scores = Mat::<f64>::zeros(n, k);
    matmul(
        scores.as_mut(),
        Accum::Replace,
        xc.as_ref(),
        v.as_ref(),
        1.0,
        Par::Seq,
    );
    Ok((0..k)
        .map(|c| {
            (0..n)
                .map(|i| if defined[c] { scores[(i, c)] } else { f64::NAN })
                .collect()
        })
        .collect())
}
