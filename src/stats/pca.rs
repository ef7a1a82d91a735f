//! Principal components (docs/statistics.md §7): the conventional SVD form with scikit-learn ≥ 1.5's sign
//! rule, and the authors' per-trial `utils.pca` (centre, `np.cov` with ddof 1, `eigh`, sort
//! descending, scores = centred data · eigenvectors).
//!
//! Rows are observations (time bins), columns are variables (neurons).

use faer::{Mat, MatRef};

/// How the arbitrary sign of each eigenvector is fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignRule {
    /// Flip so the loading of largest magnitude (first one on ties, as `np.argmax`) is positive:
    /// scikit-learn ≥ 1.5, and the convention of the test vectors.
    MaxAbsLoadingPositive,
    /// Keep the sign faer's decomposition returns. Like LAPACK's in the authors' `eigh`, it is
    /// arbitrary, and it does **not** reproduce LAPACK's choice.
    AsComputed,
}

impl SignRule {
    pub fn parse(s: &str) -> anyhow::Result<Self> {
        match s {
            "max_abs_loading_positive" => Ok(Self::MaxAbsLoadingPositive),
            "as_computed" => Ok(Self::AsComputed),
            other => anyhow::bail!(
                "unknown PCA sign rule {other:?}: expected \"max_abs_loading_positive\" or \"as_computed\""
            ),
        }
    }
}

/// First k principal components.
#[derive(Debug, Clone, PartialEq)]
pub struct PcaResult {
    /// `components[c]`: unit loading vector of component c (length p).
    pub components: Vec<Vec<f64>>,
    /// `scores[c][i]`: projection of centred observation i on component c.
    pub scores: Vec<Vec<f64>>,
    /// Eigenvalues of the ddof = 1 covariance, descending.
    pub explained_variance: Vec<f64>,
    /// explained_variance / total variance (trace of the covariance).
    pub explained_variance_ratio: Vec<f64>,
    /// Column means that were subtracted.
    pub mean: Vec<f64>,
}

fn centre(x: MatRef<'_, f64>) -> (Mat<f64>, Vec<f64>) {
    let (n, p) = (x.nrows(), x.ncols());
    let mean: Vec<f64> = (0..p)
        .map(|j| (0..n).map(|i| x[(i, j)]).sum::<f64>() / n as f64)
        .collect();
    (Mat::<f64>::from_fn(n, p, |i, j| x[(i, j)] - mean[j]), mean)
}

fn check(x: MatRef<'_, f64>, k: usize) -> anyhow::Result<()> {
    let (n, p) = (x.nrows(), x.ncols());
    if n < 2 {
        anyhow::bail!(
            "PCA needs at least 2 observations (rows) for a ddof = 1 covariance, got {n}"
        );
    }
    if k == 0 || k > n.min(p) {
        anyhow::bail!(
            "PCA: k = {k} components requested, expected 1 ..= min(rows, cols) = {}",
            n.min(p)
        );
    }
    if let Some((i, j)) = (0..n)
        .flat_map(|i| (0..p).map(move |j| (i, j)))
        .find(|&(i, j)| !x[(i, j)].is_finite())
    {
        anyhow::bail!("PCA: non-finite value at row {i}, column {j}");
    }
    Ok(())
}

/// Applies the sign rule, then builds scores = Xc·v and the variance ratios.
fn assemble(
    xc: &Mat<f64>,
    mean: Vec<f64>,
    mut components: Vec<Vec<f64>>,
    variances: Vec<f64>,
    sign: SignRule,
) -> PcaResult {
    let (n, p) = (xc.nrows(), xc.ncols());
    if sign == SignRule::MaxAbsLoadingPositive {
        for v in components.iter_mut() {
            let mut arg = 0;
            for j in 1..v.len() {
                if v[j].abs() > v[arg].abs() {
                    arg = j;
                }
            }
            if v[arg] < 0.0 {
                v.iter_mut().for_each(|e| *e = -*e);
            }
        }
    }
    let scores = components
        .iter()
        .map(|v| {
            (0..n)
                .map(|i| (0..p).map(|j| xc[(i, j)] * v[j]).sum())
                .collect()
        })
        .collect();
    // Total variance = trace of the covariance = Σ_j Σ_i Xc_ij² / (n − 1), from the data directly.
    let total: f64 = (0..p)
        .map(|j| (0..n).map(|i| xc[(i, j)] * xc[(i, j)]).sum::<f64>())
        .sum::<f64>()
        / (n as f64 - 1.0);
    let explained_variance_ratio = variances.iter().map(|v| v / total).collect();
    PcaResult {
        components,
        scores,
        explained_variance: variances,
        explained_variance_ratio,
        mean,
    }
}

/// PCA by thin SVD of the centred data: v_c = c-th right singular vector,
/// explained variance s_c²/(n − 1). Matches scikit-learn `PCA(svd_solver='full')` with
/// `SignRule::MaxAbsLoadingPositive`.
pub fn pca(x: MatRef<'_, f64>, k: usize, sign: SignRule) -> anyhow::Result<PcaResult> {
    check(x, k)?;
    let (xc, mean) = centre(x);
    let (_, s, v) = super::linalg::thin_svd(xc.as_ref())?;
    let components = (0..k)
        .map(|c| (0..xc.ncols()).map(|j| v[(j, c)]).collect())
        .collect();
    let variances = (0..k)
        .map(|c| s[c] * s[c] / (xc.nrows() as f64 - 1.0))
        .collect();
    Ok(assemble(&xc, mean, components, variances, sign))
}

/// The authors' `utils.pca`: eigen-decomposition of C = XcᵀXc/(n − 1), eigenvalues sorted
/// descending, scores = Xc·eigenvectors.
///
/// For wide data (p > n, e.g. 21 bins × 3600 neurons) the p × p eigenproblem is replaced by the
/// n × n one of XcXcᵀ/(n − 1), which has the same non-zero eigenvalues, with v = Xcᵀu/√((n−1)λ):
/// mathematically the same components at a fraction of the cost. If a requested eigenvalue is
/// numerically zero the full p × p problem is solved instead.
pub fn pca_eigh_authors(x: MatRef<'_, f64>, k: usize, sign: SignRule) -> anyhow::Result<PcaResult> {
    check(x, k)?;
    let (xc, mean) = centre(x);
    let (n, p) = (xc.nrows(), xc.ncols());
    let dof = n as f64 - 1.0;
    let eig = |m: Mat<f64>| -> anyhow::Result<(Vec<f64>, Mat<f64>)> {
        let (s, u) = super::linalg::eigh(m.as_ref())?;
        // Ascending eigenvalues, like eigh; reverse to descending.
        let order: Vec<usize> = (0..s.len()).rev().collect();
        let vals = order.iter().map(|&c| s[c]).collect();
        let vecs = Mat::<f64>::from_fn(m.nrows(), order.len(), |i, c| u[(i, order[c])]);
        Ok((vals, vecs))
    };
    if p > n {
        let gram = Mat::<f64>::from_fn(n, n, |a, b| {
            (0..p).map(|j| xc[(a, j)] * xc[(b, j)]).sum::<f64>() / dof
        });
        let (vals, u) = eig(gram)?;
        let zero = f64::EPSILON * n as f64 * vals[0].abs();
        if vals[0] > zero {
            // Components of a non-zero eigenvalue come from the Gram problem. Those of a
            // numerically zero one (data of rank < k, e.g. a trial with a handful of spikes) are
            // any unit vectors orthogonal to the data's row space, which the non-zero
            // components span: numpy's p × p eigh returns some such vectors, with scores and
            // variance at rounding level. We take the first standard basis vectors that survive
            // Gram–Schmidt against the components before them (deterministic), instead of the
            // p × p eigenproblem, whose solver need not converge on a massively degenerate
            // spectrum.
            let mut components: Vec<Vec<f64>> = Vec::with_capacity(k);
            let mut variances = Vec::with_capacity(k);
            for c in 0..k {
                if vals[c] > zero {
                    let norm = (dof * vals[c]).sqrt();
                    components.push(
                        (0..p)
                            .map(|j| (0..n).map(|i| xc[(i, j)] * u[(i, c)]).sum::<f64>() / norm)
                            .collect(),
                    );
                    variances.push(vals[c]);
                } else {
                    components.push(null_space_vector(&components, p)?);
                    variances.push(0.0);
                }
            }
            return Ok(assemble(&xc, mean, components, variances, sign));
        }
    }
    let cov = Mat::<f64>::from_fn(p, p, |a, b| {
        (0..n).map(|i| xc[(i, a)] * xc[(i, b)]).sum::<f64>() / dof
    });
    let (vals, v) = eig(cov)?;
    let components = (0..k)
        .map(|c| (0..p).map(|j| v[(j, c)]).collect())
        .collect();
    Ok(assemble(&xc, mean, components, vals[..k].to_vec(), sign))
}

/// A unit vector orthogonal to `basis` (orthonormal vectors of length p): the first standard basis
/// vector e_j whose component outside their span keeps at least half its length (two passes of
/// Gram–Schmidt), normalised.
fn null_space_vector(basis: &[Vec<f64>], p: usize) -> anyhow::Result<Vec<f64>> {
    for j in 0..p {
        let mut v = vec![0.0; p];
        v[j] = 1.0;
        for _ in 0..2 {
            for b in basis {
                let d: f64 = b.iter().zip(&v).map(|(x, y)| x * y).sum();
                v.iter_mut().zip(b).for_each(|(e, x)| *e -= d * x);
            }
        }
        let norm = v.iter().map(|e| e * e).sum::<f64>().sqrt();
        if norm >= 0.5 {
            v.iter_mut().for_each(|e| *e /= norm);
            return Ok(v);
        }
    }
    anyhow::bail!(
        "PCA: no direction orthogonal to {} components in {p} dimensions",
        basis.len()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(n: usize, p: usize) -> Mat<f64> {
        // Deterministic, with a dominant direction plus structured "noise".
        Mat::<f64>::from_fn(n, p, |i, j| {
            let t = i as f64 / n as f64;
            (1.0 + j as f64 * 0.1) * (6.0 * t).sin() + 0.3 * ((i * 31 + j * 17) % 13) as f64 / 13.0
        })
    }

    /// Wide data of rank 1 (one bin differs from the rest, as in a trial with a few spikes): the
    /// first component is the SVD's, the others are unit vectors orthogonal to it and to each other
    /// with zero variance and rounding-level scores, without the p × p eigenproblem.
    #[test]
    fn rank_deficient_wide_data_gets_null_space_components() {
        let (n, p) = (21, 400);
        let x = Mat::<f64>::from_fn(n, p, |i, j| {
            if i == 7 && j % 3 == 0 {
                0.1 * (1 + j % 5) as f64
            } else {
                0.0
            }
        });
        let a = pca(x.as_ref(), 3, SignRule::MaxAbsLoadingPositive).unwrap();
        let b = pca_eigh_authors(x.as_ref(), 3, SignRule::MaxAbsLoadingPositive).unwrap();
        assert!((a.explained_variance[0] - b.explained_variance[0]).abs() < 1e-12);
        for j in 0..p {
            assert!((a.components[0][j] - b.components[0][j]).abs() < 1e-12);
        }
        for i in 0..n {
            assert!((a.scores[0][i] - b.scores[0][i]).abs() < 1e-12);
        }
        for c in 1..3 {
            assert_eq!(b.explained_variance[c], 0.0);
            assert!(
                b.scores[c].iter().all(|s| s.abs() < 1e-14),
                "{:?}",
                b.scores[c]
            );
        }
        for c in 0..3 {
            for d in 0..3 {
                let dot: f64 = (0..p)
                    .map(|j| b.components[c][j] * b.components[d][j])
                    .sum();
                let want = if c == d { 1.0 } else { 0.0 };
                assert!((dot - want).abs() < 1e-13, "components {c}, {d}: {dot}");
            }
        }
    }

    #[test]
    fn svd_and_eigh_variants_agree_tall_and_wide() {
        for (n, p) in [(60, 8), (21, 50)] {
            let x = data(n, p);
            let a = pca(x.as_ref(), 2, SignRule::MaxAbsLoadingPositive).unwrap();
            let b = pca_eigh_authors(x.as_ref(), 2, SignRule::MaxAbsLoadingPositive).unwrap();
            for c in 0..2 {
                assert!(
                    (a.explained_variance[c] - b.explained_variance[c]).abs()
                        < 1e-12 * a.explained_variance[0]
                );
                for j in 0..p {
                    assert!(
                        (a.components[c][j] - b.components[c][j]).abs() < 1e-9,
                        "{n}x{p} c{c} j{j}"
                    );
                }
                for i in 0..n {
                    assert!((a.scores[c][i] - b.scores[c][i]).abs() < 1e-9);
                }
            }
            // Loadings are unit vectors and the sign rule holds.
            let v = &a.components[0];
            assert!((v.iter().map(|e| e * e).sum::<f64>() - 1.0).abs() < 1e-13);
            let big = v
                .iter()
                .cloned()
                .fold(0.0f64, |m, e| if e.abs() > m.abs() { e } else { m });
            assert!(big > 0.0);
        }
    }

    #[test]
    fn explained_variance_is_the_score_variance() {
        let x = data(40, 5);
        let r = pca(x.as_ref(), 1, SignRule::AsComputed).unwrap();
        let s = &r.scores[0];
        let m = s.iter().sum::<f64>() / 40.0;
        let var = s.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 39.0;
        assert!((var - r.explained_variance[0]).abs() < 1e-12 * var);
        assert!(pca(x.as_ref(), 0, SignRule::AsComputed).is_err());
        assert!(pca(x.as_ref().subrows(0, 1), 1, SignRule::AsComputed).is_err());
    }
}
