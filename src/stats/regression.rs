//! Linear regression as the paper's read-out used it (docs/statistics.md §6, docs/model.md §6.2):
//! statsmodels `OLS(y, X).fit_regularized(method='elastic_net', alpha, L1_wt)` (coordinate
//! descent, or the SVD ridge when L1_wt = 0), `OLS.fit()` with an added intercept, and a
//! minimum-norm least-squares solve with an rcond cutoff.
//!
//! Matrices are faer column-major `MatRef`s with one row per observation.

use faer::{Mat, MatRef};

mod batched;
mod coord_descent;
mod sparse;
pub use batched::{elastic_net_residual_many, elastic_net_sparse_many, LANES as ELASTIC_NET_LANES};
pub use coord_descent::{
    elastic_net_gram, elastic_net_naive, elastic_net_residual, gram_and_xty, ElasticNetFit,
    ElasticNetOptions,
};
pub use sparse::{elastic_net_residual_sparse, SparseDesign};

fn check_shapes(x: MatRef<'_, f64>, y: &[f64]) -> anyhow::Result<()> {
    check_design_shape(x.nrows(), x.ncols(), y)
}

/// [`check_shapes`] for a design of `nrows` × `ncols` in any storage (dense or sparse).
fn check_design_shape(nrows: usize, ncols: usize, y: &[f64]) -> anyhow::Result<()> {
    if nrows != y.len() {
        anyhow::bail!(
            "regression: X has {nrows} rows but y has {} values",
            y.len()
        );
    }
    if nrows == 0 || ncols == 0 {
        anyhow::bail!("regression: X is empty ({nrows} × {ncols})");
    }
    Ok(())
}

/// `fit_regularized(method='elastic_net', alpha, L1_wt)` with statsmodels' semantics:
/// L1_wt = 0 → `_fit_ridge` (SVD); otherwise coordinate descent with statsmodels' order, update,
/// freeze and stopping rules ([`elastic_net_residual`]), which reproduces its iterates.
pub fn fit_regularized(
    x: MatRef<'_, f64>,
    y: &[f64],
    opts: &ElasticNetOptions,
) -> anyhow::Result<ElasticNetFit> {
    check_shapes(x, y)?;
    opts.validate(x.ncols())?;
    if opts.l1_wt == 0.0 {
        let params = ridge_svd(x, y, &opts.alpha)?;
        return Ok(ElasticNetFit {
            params,
            sweeps: 0,
            coordinate_updates: 0,
            converged: None,
        });
    }
    elastic_net_residual(x, y, opts)
}

/// [`fit_regularized`] for every column of `ys` (one target each), with the same results: the
/// coordinate-descent targets are fitted together ([`elastic_net_residual_many`]).
pub fn fit_regularized_many(
    x: MatRef<'_, f64>,
    ys: MatRef<'_, f64>,
    opts: &ElasticNetOptions,
) -> anyhow::Result<Vec<ElasticNetFit>> {
    if opts.l1_wt == 0.0 {
        return (0..ys.ncols())
            .map(|t| {
                let y: Vec<f64> = (0..ys.nrows()).map(|i| ys[(i, t)]).collect();
                fit_regularized(x, &y, opts)
            })
            .collect();
    }
    elastic_net_residual_many(x, ys, opts)
}

/// [`fit_regularized_many`] on a sparse design: the same results as on the dense design it
/// stands for. L1_wt = 0 is statsmodels' ridge, an SVD of the dense X, which is then built (the
/// one case that needs it).
pub fn fit_regularized_sparse_many(
    x: &SparseDesign,
    ys: MatRef<'_, f64>,
    opts: &ElasticNetOptions,
) -> anyhow::Result<Vec<ElasticNetFit>> {
    if opts.l1_wt == 0.0 {
        return fit_regularized_many(x.to_dense().as_ref(), ys, opts);
    }
    elastic_net_sparse_many(x, ys, opts)
}

/// statsmodels `_fit_ridge(alpha)`: thin SVD X = U S Vᵀ; scalar α: β = V·diag(s/(s² + nα))·Uᵀy;
/// per-coefficient α: β = V·(n·VᵀAV + S²)⁻¹·S·Uᵀy. With α = 0 this is least squares with no
/// cutoff: an exactly zero singular value gives NaN, as in statsmodels.
pub fn ridge_svd(x: MatRef<'_, f64>, y: &[f64], alpha: &[f64]) -> anyhow::Result<Vec<f64>> {
    check_shapes(x, y)?;
    let (n, p) = (x.nrows(), x.ncols());
    if alpha.len() != p {
        anyhow::bail!(
            "ridge: alpha has {} entries but X has {p} columns",
            alpha.len()
        );
    }
    let (u, s, v) = super::linalg::thin_svd(x)?;
    let r = s.len();
    let q: Vec<f64> = (0..r)
        .map(|c| (0..n).map(|i| u[(i, c)] * y[i]).sum::<f64>() * s[c])
        .collect();
    let coef_in_v: Vec<f64> = if alpha.iter().all(|a| *a == alpha[0]) {
        (0..r)
            .map(|c| q[c] / (s[c] * s[c] + alpha[0] * n as f64))
            .collect()
    } else {
        let mut m = Mat::<f64>::from_fn(r, r, |a, b| {
            n as f64
                * (0..p)
                    .map(|j| v[(j, a)] * alpha[j] * v[(j, b)])
                    .sum::<f64>()
        });
        for c in 0..r {
            m[(c, c)] += s[c] * s[c];
        }
        let rhs = Mat::<f64>::from_fn(r, 1, |c, _| q[c]);
        // LU with partial pivoting as numpy.linalg.solve; sequential for determinism.
        let sol = solve_seq(m, rhs);
        (0..r).map(|c| sol[(c, 0)]).collect()
    };
    Ok((0..p)
        .map(|j| (0..r).map(|c| v[(j, c)] * coef_in_v[c]).sum())
        .collect())
}

/// Result of a minimum-norm least-squares solve.
#[derive(Debug, Clone, PartialEq)]
pub struct LstsqFit {
    pub params: Vec<f64>,
    /// Number of singular values kept (above rcond·s_max).
    pub rank: usize,
    /// Columns that were exactly zero (their coefficient is 0 in the minimum-norm solution).
    pub zero_columns: Vec<usize>,
}

/// Default relative cutoff: f64::EPSILON · max(n, p), numpy `lstsq(rcond=None)` / LAPACK gelsd.
pub fn default_rcond(n: usize, p: usize) -> f64 {
    f64::EPSILON * n.max(p) as f64
}

/// Minimum-norm least squares β = V·diag(1/s_i for s_i > rcond·s_max, else 0)·Uᵀy.
///
/// The read-out's design matrices have silent neurons (all-zero columns) and are often rank
/// deficient; statsmodels' α = 0 "ridge" then divides by (near) zero singular values and returns
/// NaN or huge null-space coefficients. This solve discards singular values below the cutoff,
/// which are at the level of the SVD's own rounding (≈ eps·max(n, p)·s_max, hence the default
/// [`default_rcond`]), so the fit is the stable one with the same predictions on the span of X.
/// Exactly zero columns are removed before the SVD (their minimum-norm coefficient is exactly 0)
/// and reported in `zero_columns`.
pub fn lstsq_min_norm(
    x: MatRef<'_, f64>,
    y: &[f64],
    rcond: Option<f64>,
) -> anyhow::Result<LstsqFit> {
    check_shapes(x, y)?;
    let ys = MatRef::from_column_major_slice(y, y.len(), 1);
    let mut fits = lstsq_min_norm_many(x, ys, rcond)?;
    Ok(fits.remove(0))
}

/// [`lstsq_min_norm`] for every column of `ys` (one target each) with one SVD of X. Each
/// target's coefficients are computed by the same loops as for a single target, so they are
/// the same, bit for bit ([`lstsq_min_norm`] is this function with one column).
pub fn lstsq_min_norm_many(
    x: MatRef<'_, f64>,
    ys: MatRef<'_, f64>,
    rcond: Option<f64>,
) -> anyhow::Result<Vec<LstsqFit>> {
    let (n, p) = (x.nrows(), x.ncols());
    if ys.nrows() != n {
        anyhow::bail!("lstsq: X has {n} rows but the targets have {}", ys.nrows());
    }
    if n == 0 || p == 0 {
        anyhow::bail!("regression: X is empty ({n} × {p})");
    }
    let rcond = rcond.unwrap_or_else(|| default_rcond(n, p));
    if rcond.is_nan() || rcond < 0.0 {
        anyhow::bail!("lstsq: rcond must be ≥ 0, got {rcond}");
    }
    let zero_columns: Vec<usize> = (0..p)
        .filter(|&j| (0..n).all(|i| x[(i, j)] == 0.0))
        .collect();
    let kept: Vec<usize> = (0..p).filter(|j| !zero_columns.contains(j)).collect();
    let fit = |params, rank| LstsqFit {
        params,
        rank,
        zero_columns: zero_columns.clone(),
    };
    if kept.is_empty() {
        return Ok((0..ys.ncols()).map(|_| fit(vec![0.0; p], 0)).collect());
    }
    let xk = Mat::<f64>::from_fn(n, kept.len(), |i, c| x[(i, kept[c])]);
    let (u, s, v) = super::linalg::thin_svd(xk.as_ref())?;
    let cutoff = rcond * s[0];
    let rank = s.iter().filter(|&&sv| sv > cutoff).count();
    Ok((0..ys.ncols())
        .map(|t| {
            let coef: Vec<f64> = (0..rank)
                .map(|c| (0..n).map(|i| u[(i, c)] * ys[(i, t)]).sum::<f64>() / s[c])
                .collect();
            let mut params = vec![0.0; p];
            for (col, &j) in kept.iter().enumerate() {
                params[j] = (0..rank).map(|c| v[(col, c)] * coef[c]).sum();
            }
            fit(params, rank)
        })
        .collect())
}

/// statsmodels `sm.add_constant(X, prepend=True, has_constant='skip')` + `OLS(y, X).fit()`:
/// a column of ones is prepended unless X already has a non-zero constant column; the
/// coefficients are pinv(X)·y with numpy's pinv cutoff 1e-15·s_max (statsmodels' default).
/// Returns p + 1 coefficients (intercept first), or p when a constant column was present.
pub fn ols_with_intercept(x: MatRef<'_, f64>, y: &[f64]) -> anyhow::Result<Vec<f64>> {
    check_shapes(x, y)?;
    let (n, p) = (x.nrows(), x.ncols());
    let has_constant = (0..p).any(|j| {
        let first = x[(0, j)];
        first != 0.0 && (0..n).all(|i| x[(i, j)] == first)
    });
    let design = if has_constant {
        x.to_owned()
    } else {
        Mat::<f64>::from_fn(n, p + 1, |i, j| if j == 0 { 1.0 } else { x[(i, j - 1)] })
    };
    Ok(lstsq_min_norm(design.as_ref(), y, Some(1e-15))?.params)
}

#[cfg(test)]
mod tests;

/// Solves M·X = B by LU with partial pivoting, sequentially (bit-identical for any thread count).
fn solve_seq(mut m: Mat<f64>, mut rhs: Mat<f64>) -> Mat<f64> {
    use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
    use faer::linalg::lu::partial_pivoting::{factor, solve};
    let n = m.nrows();
    let mut fwd = vec![0usize; n];
    let mut bwd = vec![0usize; n];
    let scratch = StackReq::any_of(&[
        factor::lu_in_place_scratch::<usize, f64>(n, n, faer::Par::Seq, Default::default()),
        solve::solve_in_place_scratch::<usize, f64>(n, rhs.ncols(), faer::Par::Seq),
    ]);
    let mut mem = MemBuffer::new(scratch);
    let (_, perm) = factor::lu_in_place(
        m.as_mut(),
        &mut fwd,
        &mut bwd,
        faer::Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    );
    solve::solve_in_place(
        m.as_ref(),
        m.as_ref(),
        perm.as_ref(),
        rhs.as_mut(),
        faer::Par::Seq,
        MemStack::new(&mut mem),
    );
    rhs
}
