//! statsmodels' elastic-net coordinate descent (`_coord_descent` with check_step=False, the
//! path `OLS.fit_regularized(method='elastic_net')` takes for L1_wt > 0), in three forms that
//! share the sweep loop and the one-dimensional update and differ only in how they obtain
//! x_kᵀ(y − X₋ₖβ₋ₖ):
//! * [`elastic_net_residual`] (the default): keeps the residual r = y − Xβ, updated after each
//!   change and recomputed from scratch at the start of every sweep; O(n) per coordinate.
//! * [`elastic_net_gram`]: covariance form with a precomputed XᵀX; O(p) per coordinate but
//!   less accurate (see its docs).
//! * [`elastic_net_naive`]: statsmodels' literal form, O(n·p) per coordinate (reference).

use super::check_shapes;
use faer::linalg::matmul::{matmul, triangular};
use faer::{Accum, Mat, MatRef, Par};

/// Options of `fit_regularized(method='elastic_net')`; `alpha` has one weight per coefficient
/// (statsmodels broadcasts a scalar the same way).
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticNetOptions {
    pub alpha: Vec<f64>,
    pub l1_wt: f64,
    pub maxiter: usize,
    pub cnvrg_tol: f64,
    pub zero_tol: f64,
}

impl ElasticNetOptions {
    /// statsmodels' OLS defaults: maxiter 50, cnvrg_tol 1e-10, zero_tol 1e-8; scalar alpha.
    pub fn statsmodels(alpha: f64, l1_wt: f64, n_coefficients: usize) -> Self {
        Self {
            alpha: vec![alpha; n_coefficients],
            l1_wt,
            maxiter: 50,
            cnvrg_tol: 1e-10,
            zero_tol: 1e-8,
        }
    }

    pub(crate) fn validate(&self, p: usize) -> anyhow::Result<()> {
        if self.alpha.len() != p {
            anyhow::bail!(
                "elastic net: alpha has {} entries but X has {p} columns",
                self.alpha.len()
            );
        }
        if let Some(a) = self.alpha.iter().find(|a| !a.is_finite() || **a < 0.0) {
            anyhow::bail!("elastic net: alpha must be finite and ≥ 0, got {a}");
        }
        if !(0.0..=1.0).contains(&self.l1_wt) {
            anyhow::bail!("elastic net: L1_wt must lie in [0, 1], got {}", self.l1_wt);
        }
        if self.maxiter == 0 {
            anyhow::bail!("elastic net: maxiter must be ≥ 1 (statsmodels needs one sweep)");
        }
        Ok(())
    }
}

/// Coefficients of a regularised fit. `converged` is `None` on the closed-form ridge path
/// (statsmodels has no such attribute there); `sweeps` and `coordinate_updates` (one-dimensional
/// updates performed, i.e. visits of non-frozen coordinates) are 0 on that path.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticNetFit {
    pub params: Vec<f64>,
    pub sweeps: usize,
    pub coordinate_updates: usize,
    pub converged: Option<bool>,
}

/// statsmodels' one-dimensional update (`_opt_1d` with check_step=False) for coordinate k at
/// its current value `x`, given xr = x_kᵀ(y − X₋ₖβ₋ₖ) and xtx = x_kᵀx_k. The quadratic model is
/// evaluated exactly as statsmodels does (gradient b and curvature c at the current point, then
/// x + h), so rounding follows the same path as the reference.
#[inline(always)]
pub(super) fn coordinate_update(
    x: f64,
    xr: f64,
    xtx: f64,
    nobs: f64,
    alpha: f64,
    l1_wt: f64,
) -> f64 {
    let l2 = alpha * (1.0 - l1_wt);
    let score = xr - xtx * x; // OLS score at scale 1
    let b = -score / nobs + l2 * x;
    let c = xtx / nobs + l2;
    let d = b - c * x;
    let l1 = alpha * l1_wt;
    if l1 > d.abs() {
        return 0.0;
    }
    if d >= 0.0 {
        x + (l1 - b) / c
    } else if d < 0.0 {
        x - (l1 + b) / c
    } else {
        f64::NAN
    }
}

/// How a form of the algorithm obtains x_kᵀ(y − X₋ₖβ₋ₖ) and keeps its own state current.
pub(super) trait PartialResidual {
    /// Called before every sweep with the current coefficients.
    fn sweep_start(&mut self, _beta: &[f64]) {}
    /// x_kᵀ(y − X β with β_k = 0).
    fn xr(&mut self, k: usize, beta: &[f64]) -> f64;
    /// β_k changed from `old` to `new`.
    fn changed(&mut self, _k: usize, _old: f64, _new: f64) {}
}

/// The sweep loop: visits k = 0..p in order (Gauss–Seidel), freezes a coefficient at 0 for good
/// once it falls below zero_tol in any sweep after the first, stops when the sup-norm change of
/// a sweep is below cnvrg_tol, and finally zeroes |β_k| < zero_tol — statsmodels' rules.
pub(super) fn coordinate_descent(
    p: usize,
    nobs: f64,
    xtx_diag: &[f64],
    opts: &ElasticNetOptions,
    form: &mut impl PartialResidual,
) -> ElasticNetFit {
    let mut beta = vec![0.0; p];
    let mut frozen = vec![false; p];
    let mut previous = vec![0.0; p];
    let mut converged = false;
    let mut sweeps = 0;
    let mut coordinate_updates = 0;
    for itr in 0..opts.maxiter {
        previous.copy_from_slice(&beta);
        form.sweep_start(&beta);
        for k in 0..p {
            if frozen[k] {
                continue;
            }
            coordinate_updates += 1;
            let old = beta[k];
            let xr = form.xr(k, &beta);
            let mut new = coordinate_update(old, xr, xtx_diag[k], nobs, opts.alpha[k], opts.l1_wt);
            if itr > 0 && new.abs() < opts.zero_tol {
                frozen[k] = true;
                new = 0.0;
            }
            beta[k] = new;
            if new != old {
                form.changed(k, old, new);
            }
        }
        sweeps = itr + 1;
        // numpy's max propagates NaN, and NaN < tol is false: a NaN never "converges".
        let change = beta.iter().zip(&previous).fold(0.0f64, |m, (a, b)| {
            let d = (a - b).abs();
            if d.is_nan() || m.is_nan() {
                f64::NAN
            } else {
                m.max(d)
            }
        });
        if change < opts.cnvrg_tol {
            converged = true;
            break;
        }
    }
    for b in beta.iter_mut() {
        if b.abs() < opts.zero_tol {
            *b = 0.0;
        }
    }
    ElasticNetFit {
        params: beta,
        sweeps,
        coordinate_updates,
        converged: Some(converged),
    }
}

pub(super) fn column(x: MatRef<'_, f64>, k: usize) -> &[f64] {
    x.col(k)
        .try_as_col_major()
        .expect("column-major input: columns are contiguous")
        .as_slice()
}

/// Where the residual form reads column k of X: a dense matrix's column itself, or a sparse
/// design's column written out with its zeros into `scratch` (the same values, so the same
/// arithmetic).
pub(super) trait ColumnSource {
    fn column_of<'a>(&'a self, k: usize, scratch: &'a mut [f64]) -> &'a [f64];
}

impl ColumnSource for MatRef<'_, f64> {
    #[inline(always)]
    fn column_of<'a>(&'a self, k: usize, _scratch: &'a mut [f64]) -> &'a [f64] {
        column(*self, k)
    }
}

pub(super) struct Residual<'a, X: ColumnSource> {
    x: &'a X,
    y: &'a [f64],
    r: Vec<f64>,
    /// Column buffer of a sparse X (empty for a dense one).
    scratch: Vec<f64>,
}

impl<'a, X: ColumnSource> Residual<'a, X> {
    /// The running residual of β = 0 (r = y); `scratch_rows` is the length of the column
    /// buffer a sparse X needs (0 for a dense one).
    pub(super) fn new(x: &'a X, y: &'a [f64], scratch_rows: usize) -> Self {
        Residual {
            x,
            y,
            r: y.to_vec(),
            scratch: vec![0.0; scratch_rows],
        }
    }
}

impl<X: ColumnSource> PartialResidual for Residual<'_, X> {
    fn sweep_start(&mut self, beta: &[f64]) {
        // Recompute r = y − Xβ from scratch (column by column in a fixed order, skipping zero
        // coefficients): bounds the drift of the running updates to one sweep.
        self.r.copy_from_slice(self.y);
        for (j, &b) in beta.iter().enumerate() {
            if b != 0.0 {
                for (ri, xi) in self
                    .r
                    .iter_mut()
                    .zip(self.x.column_of(j, &mut self.scratch))
                {
                    *ri -= xi * b;
                }
            }
        }
    }

    fn xr(&mut self, k: usize, beta: &[f64]) -> f64 {
        // x_kᵀ(r + x_k β_k) = x_kᵀ(y − X₋ₖβ₋ₖ), element by element like statsmodels' y − offset.
        let bk = beta[k];
        let xk = self.x.column_of(k, &mut self.scratch);
        let mut acc = [0.0f64; 4];
        let (xc, rc) = (xk.chunks_exact(4), self.r.chunks_exact(4));
        let tail: f64 = xc
            .remainder()
            .iter()
            .zip(rc.remainder())
            .map(|(x, r)| x * (r + x * bk))
            .sum();
        for (xs, rs) in xc.zip(rc) {
            for (l, a) in acc.iter_mut().enumerate() {
                *a += xs[l] * (rs[l] + xs[l] * bk);
            }
        }
        (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
    }

    fn changed(&mut self, k: usize, old: f64, new: f64) {
        let delta = new - old;
        for (ri, xi) in self
            .r
            .iter_mut()
            .zip(self.x.column_of(k, &mut self.scratch))
        {
            *ri -= xi * delta;
        }
    }
}

/// Elastic-net coordinate descent with a running residual: x_kᵀ(y − X₋ₖβ₋ₖ) = x_kᵀ(r + x_kβ_k)
/// with r = y − Xβ, updated by r −= x_k·Δβ_k after each change and recomputed exactly at the
/// start of every sweep. Its rounding error has the same structure as statsmodels' direct
/// partial residual (≈ eps·Σ|x_k||r|), O(n) per coordinate, and frozen coordinates cost
/// nothing. Sequential and deterministic (no threads involved).
pub fn elastic_net_residual(
    x: MatRef<'_, f64>,
    y: &[f64],
    opts: &ElasticNetOptions,
) -> anyhow::Result<ElasticNetFit> {
    check_shapes(x, y)?;
    opts.validate(x.ncols())?;
    // The sweeps read columns as slices: copy a view whose columns are not contiguous.
    let owned;
    let x = if x.row_stride() == 1 {
        x
    } else {
        owned = x.to_owned();
        owned.as_ref()
    };
    let diag: Vec<f64> = (0..x.ncols())
        .map(|k| dot(column(x, k), column(x, k)))
        .collect();
    let mut form = Residual {
        x: &x,
        y,
        r: y.to_vec(),
        scratch: Vec::new(),
    };
    Ok(coordinate_descent(
        x.ncols(),
        x.nrows() as f64,
        &diag,
        opts,
        &mut form,
    ))
}

struct Gram {
    gram: Mat<f64>,
    xty: Vec<f64>,
}

impl PartialResidual for Gram {
    fn xr(&mut self, k: usize, beta: &[f64]) -> f64 {
        let col = column(self.gram.as_ref(), k);
        // Skip j = k instead of subtracting G_kk·β_k afterwards.
        self.xty[k] - (dot(&col[..k], &beta[..k]) + dot(&col[k + 1..], &beta[k + 1..]))
    }
}

/// Elastic-net coordinate descent in covariance form: with G = XᵀX and Xᵀy precomputed,
/// x_kᵀ(y − X₋ₖβ₋ₖ) = (Xᵀy)_k − Σ_{j≠k} G_kj β_j, an O(p) dot per coordinate. Same order, freeze
/// and stopping rules and update as statsmodels, but the subtraction cancels terms of size
/// |Xᵀy|, so its absolute error in x_kᵀr is ≈ eps·|x_kᵀy| rather than eps·Σ|x_k||r|: on the
/// paper-sized problem that is ~1e-14·max|β| — coefficients sitting just above the
/// soft threshold then differ from statsmodels by up to 1e-7 relative (docs/statistics.md §6b), which is
/// why [`elastic_net_residual`] is the default. `par` only parallelises the Gram product, whose
/// result does not depend on it.
pub fn elastic_net_gram(
    x: MatRef<'_, f64>,
    y: &[f64],
    opts: &ElasticNetOptions,
    par: Par,
) -> anyhow::Result<ElasticNetFit> {
    check_shapes(x, y)?;
    opts.validate(x.ncols())?;
    let (gram, xty) = gram_and_xty(x, y, par);
    let diag: Vec<f64> = (0..x.ncols()).map(|k| gram[(k, k)]).collect();
    let mut form = Gram { gram, xty };
    Ok(coordinate_descent(
        x.ncols(),
        x.nrows() as f64,
        &diag,
        opts,
        &mut form,
    ))
}

struct Naive<'a> {
    x: MatRef<'a, f64>,
    y: &'a [f64],
    beta0: Mat<f64>,
    offset: Mat<f64>,
}

impl PartialResidual for Naive<'_> {
    fn xr(&mut self, k: usize, beta: &[f64]) -> f64 {
        for (j, &b) in beta.iter().enumerate() {
            self.beta0[(j, 0)] = if j == k { 0.0 } else { b };
        }
        matmul(
            self.offset.as_mut(),
            Accum::Replace,
            self.x,
            self.beta0.as_ref(),
            1.0,
            Par::Seq,
        );
        (0..self.x.nrows())
            .map(|i| self.x[(i, k)] * (self.y[i] - self.offset[(i, 0)]))
            .sum()
    }
}

/// The literal statsmodels algorithm: for every coordinate, offset = X·β with β_k = 0, then
/// x_kᵀ(y − offset). O(n·p) per coordinate — a reference for tests and benchmarks.
pub fn elastic_net_naive(
    x: MatRef<'_, f64>,
    y: &[f64],
    opts: &ElasticNetOptions,
) -> anyhow::Result<ElasticNetFit> {
    check_shapes(x, y)?;
    opts.validate(x.ncols())?;
    let (n, p) = (x.nrows(), x.ncols());
    let diag: Vec<f64> = (0..p)
        .map(|k| (0..n).map(|i| x[(i, k)] * x[(i, k)]).sum())
        .collect();
    let mut form = Naive {
        x,
        y,
        beta0: Mat::zeros(p, 1),
        offset: Mat::zeros(n, 1),
    };
    Ok(coordinate_descent(p, n as f64, &diag, opts, &mut form))
}

/// Dot product with a fixed 4-way split, so the summation order (and the result) never depends
/// on threads or on where the slices start.
#[inline]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ac
        .remainder()
        .iter()
        .zip(bc.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (xs, ys) in ac.zip(bc) {
        for (l, a) in acc.iter_mut().enumerate() {
            *a += xs[l] * ys[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Gram matrix XᵀX (full, symmetric) and Xᵀy. The lower triangle is one faer rank-k update;
/// faer's blocking depends only on the shapes, so the result is identical for any `par`.
pub fn gram_and_xty(x: MatRef<'_, f64>, y: &[f64], par: Par) -> (Mat<f64>, Vec<f64>) {
    let p = x.ncols();
    let mut gram = Mat::<f64>::zeros(p, p);
    triangular::matmul(
        gram.as_mut(),
        triangular::BlockStructure::TriangularLower,
        Accum::Replace,
        x.transpose(),
        triangular::BlockStructure::Rectangular,
        x,
        triangular::BlockStructure::Rectangular,
        1.0,
        par,
    );
    for j in 0..p {
        for i in 0..j {
            gram[(i, j)] = gram[(j, i)];
        }
    }
    let yv = MatRef::from_column_major_slice(y, y.len(), 1);
    let mut xty = Mat::<f64>::zeros(p, 1);
    matmul(xty.as_mut(), Accum::Replace, x.transpose(), yv, 1.0, par);
    (gram, (0..p).map(|k| xty[(k, 0)]).collect())
}
