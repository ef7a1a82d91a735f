//! Minimum-norm least squares with an rcond cutoff, for many right-hand sides at once.
//!
//! The representation task trains on every trial and tests on one of them, so its predictions
//! are *fitted values*: rows of X·β. For the minimum-norm solution with the cutoff,
//! X·β = U_r·U_rᵀ·y, the projection of y on the span of the kept left singular vectors. When
//! the SVD keeps exactly the singular values that are not zero up to rounding, that span is the
//! column space of X, and any backward-stable orthogonal basis of it gives the same projection.
//!
//! [`fitted_values`] first reduces X exactly ([`super::reduce`]: zero and repeated columns
//! dropped, repeated rows merged with weights), then finds such a basis with one unpivoted
//! blocked Householder QR (level-3, about 20× faster than faer's SVD on the paper's 5000 × 3600
//! designs; docs/benchmarks.md). faer's QR skips a column whose remaining norm is at rounding
//! level (≤ 16·m·eps·‖x_j‖), so its reflectors span the "pivot" columns X_r and the skipped
//! columns X_d are dependent on them. A certificate then shows that the SVD path would keep
//! exactly rank(X_r) singular values, so both project on the same space: with
//! E = (I − P_r)·X_d (its norm is at most that of the residuals of each skipped column on the
//! reflectors made before it, rounded up to a whole block: the last rows of Q_cᵀ·x_j),
//! σ_min(X_r) ≥ 1/‖R_r⁻¹‖_F and max‖x_j‖ ≤ s_max ≤ ‖X‖_F, Weyl's inequality puts rank(X_r)
//! singular values of X at or above 1/‖R_r⁻¹‖_F − ‖E‖_F and the others at or below ‖E‖_F. The
//! QR path is taken when the first bound exceeds 2·rcond·‖X‖_F and the second is below
//! rcond·max‖x_j‖ / 2 (the factor 2 covers the rounding of the SVD's own singular values many
//! times over), and when X_r·w = Q_r·R_r·w holds to rounding for a fixed w (which confirms the
//! pivot columns recovered from faer's staircase).
//!
//! When the reduced X has fewer rows than columns (many silent trials leave few distinct rows),
//! the rank is limited by the rows, and a QR of the columns would have to decide dependencies in
//! a nearly square basis, which is where rounding makes it unreliable. Then the *rows* are
//! factored (QR of Xᵀ): if none is dependent and 1/‖R⁻¹‖_F > 2·rcond·‖X‖_F, X has full row
//! rank with every singular value above the cutoff, the SVD keeps them all, the projection is the
//! identity on the distinct rows, and each fitted value is the mean target of its row's group.
//!
//! Otherwise — a singular value close to the cutoff, where the answer depends on exactly how the
//! SVD rounds — it falls back to the SVD path [`svd_min_norm_predictions`], which is
//! `stats::regression::lstsq_min_norm` for many right-hand sides. Everything runs with
//! `Par::Seq`, so results do not depend on the thread count.

use anyhow::{bail, Result};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::householder;
use faer::linalg::qr::no_pivoting::factor;
use faer::{Conj, Mat, MatRef, Par};

use super::reduce::Reduced;
use crate::stats::regression::lstsq_min_norm_many;

/// Which computation produced the fitted values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LstsqPath {
    /// Certified Householder-QR projection (QR of the columns).
    Qr,
    /// Certified full row rank (QR of the distinct rows): fitted values are group means.
    QrRows,
    /// SVD (the certificate failed).
    Svd,
    /// Wide design, certified full row rank from the exact integer Gram ([`super::wide`]):
    /// fitted values are group means.
    GramRows,
    /// Wide design, certified exact row dependencies and a well-conditioned rest: the
    /// projection off the exact null space.
    GramNull,
    /// Wide design whose Gram certificate failed, certified full row rank with every singular
    /// value above the cutoff by the preconditioned certificate ([`super::wide_cond`]): fitted
    /// values are group means.
    CondRows,
    /// Wide design whose certificates both failed: a streamed QR and the SVD of its R
    /// ([`super::wide_svd`]).
    TsqrSvd,
}

impl LstsqPath {
    pub fn as_str(self) -> &'static str {
        match self {
            LstsqPath::Qr => "qr",
            LstsqPath::QrRows => "qr_rows",
            LstsqPath::Svd => "svd",
            LstsqPath::GramRows => "gram_rows",
            LstsqPath::GramNull => "gram_null",
            LstsqPath::CondRows => "cond_rows",
            LstsqPath::TsqrSvd => "tsqr_svd",
        }
    }
}

/// Fitted values and what the solve found out about X.
#[derive(Debug, Clone)]
pub struct Fitted {
    /// X·β, one column per right-hand side.
    pub values: Mat<f64>,
    pub path: LstsqPath,
    /// Columns of X that are exactly zero.
    pub zero_columns: usize,
    /// Non-zero columns equal to an earlier column (dropped before the factorization).
    pub duplicate_columns: usize,
    /// Distinct rows of X (repeated rows are merged before the factorization).
    pub distinct_rows: usize,
    /// Distinct columns found to lie in the span of the others (QR path only).
    pub dependent_columns: usize,
    /// Numerical rank (columns of X_r on the QR path, kept singular values on the SVD path).
    pub rank: usize,
    /// The QR path's certificate (also when it failed and the SVD ran).
    pub certificate: Option<Certificate>,
}

fn check(x: MatRef<'_, f64>, ys: MatRef<'_, f64>, rcond: f64) -> Result<()> {
    if x.nrows() != ys.nrows() {
        bail!(
            "least squares: X has {} rows but the targets have {}",
            x.nrows(),
            ys.nrows()
        );
    }
    if x.nrows() == 0 || x.ncols() == 0 {
        bail!("least squares: X is empty ({} × {})", x.nrows(), x.ncols());
    }
    if !(rcond.is_finite() && rcond >= 0.0) {
        bail!("least squares: rcond must be finite and ≥ 0, got {rcond}");
    }
    Ok(())
}

/// faer's unpivoted blocked Householder QR, kept in its compact form. faer *skips* a column
/// whose remaining norm is at most 16·(m − i)·eps·‖x_j‖ (i = reflectors so far): no reflector
/// is made for it, so the i-th reflector belongs to the i-th non-skipped ("pivot") column and
/// R is a staircase. The Householder vectors of reflector i are stored in column i.
pub(super) struct Qr {
    /// R in the upper part, the Householder vectors below the diagonal.
    pub(super) factors: Mat<f64>,
    /// Block Householder coefficients (block size × reflectors).
    pub(super) h: Mat<f64>,
    /// Number of reflectors.
    pub(super) rank: usize,
}

impl Qr {
    pub(super) fn new(mut a: Mat<f64>) -> Qr {
        let (n, k) = a.shape();
        let bs = factor::recommended_block_size::<f64>(n, k);
        let mut h = Mat::<f64>::zeros(bs, n.min(k));
        let mut mem = MemBuffer::new(factor::qr_in_place_scratch::<f64>(
            n,
            k,
            bs,
            Par::Seq,
            Default::default(),
        ));
        let info = factor::qr_in_place(
            a.as_mut(),
            h.as_mut(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        Qr {
            factors: a,
            h,
            rank: info.rank,
        }
    }

    /// Pivot columns, found by replaying faer's skip rule on the stored staircase: column j is
    /// the pivot of reflector i when |R_ij| exceeds the skip threshold (a skipped column's
    /// entry there is part of a residual below it). `None` when the replay does not find
    /// exactly `rank` pivots; the caller verifies the result independently as well.
    fn pivots(&self, col_norms: &[f64]) -> Option<Vec<usize>> {
        let (m, k) = self.factors.shape();
        let mut pivots = Vec::with_capacity(self.rank);
        for (j, norm) in col_norms.iter().enumerate().take(k) {
            let i = pivots.len();
            if i < self.rank
                && self.factors[(i, j)].abs() > 16.0 * (m - i) as f64 * f64::EPSILON * norm
            {
                pivots.push(j);
            }
        }
        (pivots.len() == self.rank).then_some(pivots)
    }

    /// ‖R_r⁻¹‖_F of the r × r upper-triangular R of the pivot columns. Without skipped
    /// columns R_r is the leading block of the factors (the triangular inverse reads only the
    /// upper triangle); otherwise its columns are gathered from the staircase.
    fn r_inverse_frobenius(&self, pivots: &[usize]) -> f64 {
        let r = pivots.len();
        if pivots.iter().enumerate().all(|(c, &p)| c == p) {
            return inverse_frobenius(self.factors.as_ref().subrows(0, r).subcols(0, r));
        }
        let gathered = Mat::from_fn(r, r, |t, c| {
            if t <= c {
                self.factors[(t, pivots[c])]
            } else {
                0.0
            }
        });
        inverse_frobenius(gathered.as_ref())
    }

    /// Q_r·R_r·w for coefficients `w` of the pivot columns.
    fn qr_times(&self, pivots: &[usize], w: &[f64]) -> Mat<f64> {
        let mut z = Mat::<f64>::zeros(self.factors.nrows(), 1);
        for (c, (&p, wc)) in pivots.iter().zip(w).enumerate() {
            for t in 0..=c {
                z[(t, 0)] += self.factors[(t, p)] * wc;
            }
        }
        self.apply_q(&mut z);
        z
    }

    /// Q_r·(first r rows of Z): applies the r reflectors to Z padded with zeros.
    fn apply_q(&self, z: &mut Mat<f64>) {
        let (n, r) = (self.factors.nrows(), self.rank);
        let bs = self.h.nrows();
        let mut mem = MemBuffer::new(
            householder::apply_block_householder_sequence_on_the_left_in_place_scratch::<f64>(
                n,
                bs,
                z.ncols(),
            ),
        );
        householder::apply_block_householder_sequence_on_the_left_in_place_with_conj(
            self.factors.as_ref().subcols(0, r),
            self.h.as_ref().subcols(0, r),
            Conj::No,
            z.as_mut(),
            Par::Seq,
            MemStack::new(&mut mem),
        );
    }

    /// Qᵀ·B for the full Q = H_1·…·H_r of the r reflectors.
    fn apply_qt(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        let mut z = b.to_owned();
        self.apply_qt_prefix(&mut z, self.rank);
        z
    }

    /// Z ← Q_cᵀ·Z for Q_c = H_1·…·H_c, the first c reflectors (c a multiple of the block size,
    /// or r, so that it ends on a block of the stored sequence).
    fn apply_qt_prefix(&self, z: &mut Mat<f64>, r: usize) {
        let n = self.factors.nrows();
        let bs = self.h.nrows();
        debug_assert!(r == self.rank || (r.is_multiple_of(bs) && r < self.rank));
        let req =
            householder::apply_block_householder_sequence_transpose_on_the_left_in_place_scratch::<
                f64,
            >(n, bs, z.ncols());
        let mut mem = MemBuffer::new(StackReq::any_of(&[req]));
        householder::apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj(
            self.factors.as_ref().subcols(0, r),
            self.h.as_ref().subcols(0, r),
            Conj::No,
            z.as_mut(),
            Par::Seq,
            MemStack::new(&mut mem),
        );
    }

    /// Q_r·Q_rᵀ·B: the projection on the span of the pivot columns.
    fn project(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        let mut z = self.apply_qt(b);
        for c in 0..z.ncols() {
            for i in self.rank..z.nrows() {
                z[(i, c)] = 0.0;
            }
        }
        self.apply_q(&mut z);
        z
    }

    /// An upper bound of Σ_j ‖(I − Q_r·Q_rᵀ)·x_j‖² for the `columns` x_j, column j taking only
    /// the first `reflectors[j]` reflectors (rounded up to a whole block): the first c columns
    /// of Q span a subspace of the r columns' span, so the residual on them, the norm of rows
    /// c.. of Q_cᵀ·x_j (Q is orthogonal), is at least the residual on all r. A column that faer
    /// skipped after i reflectors is in the span of the first i up to rounding, so this costs
    /// i instead of r reflectors per column.
    fn residual_squares_bound(&self, columns: &[Vec<f64>], reflectors: &[usize]) -> f64 {
        let bs = self.h.nrows();
        let prefix: Vec<usize> = reflectors
            .iter()
            .map(|i| (i.div_ceil(bs) * bs).min(self.rank))
            .collect();
        let mut order: Vec<usize> = (0..columns.len()).collect();
        order.sort_by_key(|&j| prefix[j]);
        let n = self.factors.nrows();
        let mut ss = 0.0;
        for group in order.chunk_by(|&a, &b| prefix[a] == prefix[b]) {
            let c = prefix[group[0]];
            let mut z = Mat::from_fn(n, group.len(), |i, g| columns[group[g]][i]);
            self.apply_qt_prefix(&mut z, c);
            let tail = frobenius(z.as_ref().subrows(c, z.nrows() - c));
            ss += tail * tail;
        }
        ss
    }
}

/// ‖R⁻¹‖_F of an upper-triangular R, from its triangular inverse (r³/3 flops; ∞ if R is
/// singular).
fn inverse_frobenius(r: MatRef<'_, f64>) -> f64 {
    let k = r.ncols();
    if (0..k).any(|j| r[(j, j)] == 0.0) {
        return f64::INFINITY;
    }
    let mut inv = Mat::<f64>::zeros(k, k);
    faer::linalg::triangular_inverse::invert_upper_triangular(inv.as_mut(), r, Par::Seq);
    frobenius(inv.as_ref())
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

fn frobenius(a: MatRef<'_, f64>) -> f64 {
    let mut ss = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            ss += a[(i, j)] * a[(i, j)];
        }
    }
    ss.sqrt()
}

/// X·β of the minimum-norm least-squares fit with cutoff rcond·s_max, for every column of `ys`
/// (see the module docs for the reductions, the QR paths, their certificates and the SVD
/// fallback).
pub fn fitted_values(x: MatRef<'_, f64>, ys: MatRef<'_, f64>, rcond: f64) -> Result<Fitted> {
    check(x, ys, rcond)?;
    let reduced = Reduced::of(x);
    let mut fitted = Fitted {
        values: Mat::zeros(x.nrows(), ys.ncols()),
        path: LstsqPath::Qr,
        zero_columns: reduced.zero_columns,
        duplicate_columns: reduced.duplicate_columns,
        distinct_rows: reduced.distinct_rows(),
        dependent_columns: 0,
        rank: 0,
        certificate: None,
    };
    if reduced.columns.is_empty() {
        return Ok(fitted);
    }
    let (rows, cols) = (reduced.distinct_rows(), reduced.columns.len());
    // ‖X‖_F and the largest column norm: the reductions leave both unchanged.
    let col_norms: Vec<f64> = (0..cols)
        .map(|c| norm(&reduced.design_column(x, c)))
        .collect();
    let bounds = Bounds {
        rcond,
        frobenius: norm(&col_norms),
        col_norm_max: col_norms.iter().copied().fold(0.0, f64::max),
    };
    if rows >= cols {
        let column = |c| reduced.design_column(x, c);
        let (qr, cert) = certify_qr(reduced.design(x), column, &bounds, Factored::Columns);
        if let Some(c) = cert.filter(Certificate::holds) {
            let grouped = qr.project(reduced.targets(ys).as_ref());
            fitted.values = reduced.expand(grouped.as_ref());
            fitted.dependent_columns = c.dependent;
            fitted.rank = qr.rank;
            fitted.certificate = Some(c);
            return Ok(fitted);
        }
        fitted.certificate = cert;
    } else {
        let row = |g| reduced.design_row(x, g);
        let design_t = reduced.design_transposed(x);
        let (qr, cert) = certify_qr(design_t, row, &bounds, Factored::Rows);
        if let Some(c) = cert.filter(Certificate::holds) {
            // Full row rank: the projection on the distinct rows is the identity.
            fitted.values = reduced.expand(reduced.targets(ys).as_ref());
            fitted.path = LstsqPath::QrRows;
            fitted.rank = qr.rank;
            fitted.certificate = Some(c);
            return Ok(fitted);
        }
        fitted.certificate = cert;
    }
    let (values, rank) = svd_min_norm(x, ys, x, rcond)?;
    fitted.values = values;
    fitted.path = LstsqPath::Svd;
    fitted.rank = rank;
    Ok(fitted)
}

/// What a certificate compares with: the cutoff and the two bounds on s_max, from X itself
/// (the reductions leave ‖X‖_F and the column norms unchanged).
struct Bounds {
    rcond: f64,
    frobenius: f64,
    col_norm_max: f64,
}

/// Which side of the reduced X the QR factored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factored {
    /// The columns (X = Q·R): the projection on the pivot columns.
    Columns,
    /// The rows (Xᵀ = Q·R): certifies full row rank.
    Rows,
}

/// The quantities of the QR path's certificate (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate {
    pub factored: Factored,
    pub rcond: f64,
    /// Columns of the factored matrix that faer skipped as dependent.
    pub dependent: usize,
    /// 1/‖R_r⁻¹‖_F ≤ σ_min of the pivot columns.
    pub sigma_min_lower: f64,
    /// ‖(I − P_r)·X_d‖_F of the skipped columns (0 when rows are factored: X has no more
    /// singular values than distinct rows).
    pub residual: f64,
    /// ‖X‖_F ≥ s_max.
    pub frobenius: f64,
    /// max_j ‖x_j‖ ≤ s_max.
    pub col_norm_max: f64,
    /// ‖A_r·w − Q_r·R_r·w‖ / (‖A‖_F·‖w‖) for a fixed w, A the factored matrix: confirms the
    /// pivot columns and R_r.
    pub factorisation_error: f64,
}

impl Certificate {
    /// Kept singular values well above the SVD's cutoff, the others well below, and the
    /// factorisation confirmed (an error of 1e-10 is ~10⁵ × Householder QR's rounding here,
    /// and 10⁻¹⁰ of what a wrong pivot would give). Factoring the rows certifies only full
    /// row rank, so no row may be dependent there.
    pub fn holds(&self) -> bool {
        self.sigma_min_lower - self.residual > 2.0 * self.rcond * self.frobenius
            && self.residual < 0.5 * self.rcond * self.col_norm_max
            && self.factorisation_error < 1e-10
            && (self.factored == Factored::Columns || self.dependent == 0)
    }
}

/// Factors `a` (the reduced X or its transpose; `column(j)` rebuilds its column j, which the
/// factorization overwrites) and computes the certificate (`None` if the pivots could not be
/// recovered).
fn certify_qr(
    a: Mat<f64>,
    column: impl Fn(usize) -> Vec<f64>,
    b: &Bounds,
    factored: Factored,
) -> (Qr, Option<Certificate>) {
    let (n, k) = a.shape();
    let col_norms: Vec<f64> = (0..k)
        .map(|j| frobenius(a.as_ref().subcols(j, 1)))
        .collect();
    let qr = Qr::new(a);
    let Some(pivots) = qr.pivots(&col_norms) else {
        return (qr, None);
    };
    let mut is_pivot = vec![false; k];
    for &p in &pivots {
        is_pivot[p] = true;
    }
    let dependent: Vec<usize> = (0..k).filter(|&j| !is_pivot[j]).collect();
    let residual = if dependent.is_empty() || factored == Factored::Rows {
        0.0
    } else {
        let columns: Vec<Vec<f64>> = dependent.iter().map(|&j| column(j)).collect();
        // Column j was skipped after the reflectors of the pivots before it.
        let before: Vec<usize> = dependent
            .iter()
            .map(|&j| pivots.partition_point(|&p| p < j))
            .collect();
        qr.residual_squares_bound(&columns, &before).sqrt()
    };
    // A fixed, non-special w (no zero entries, no symmetry).
    let w: Vec<f64> = (0..pivots.len())
        .map(|c| 1.0 + ((c * 7919) % 1000) as f64 / 1000.0)
        .collect();
    let w_norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut aw = vec![0.0; n];
    for (&p, wc) in pivots.iter().zip(&w) {
        for (v, a_ip) in aw.iter_mut().zip(column(p)) {
            *v += a_ip * wc;
        }
    }
    let qrw = qr.qr_times(&pivots, &w);
    let err = aw
        .iter()
        .enumerate()
        .map(|(i, v)| (v - qrw[(i, 0)]).powi(2))
        .sum::<f64>()
        .sqrt();
    let cert = Certificate {
        factored,
        rcond: b.rcond,
        dependent: dependent.len(),
        sigma_min_lower: 1.0 / qr.r_inverse_frobenius(&pivots),
        residual,
        frobenius: b.frobenius,
        col_norm_max: b.col_norm_max,
        factorisation_error: err / (b.frobenius * w_norm),
    };
    (qr, Some(cert))
}

/// `stats::regression::lstsq_min_norm` for every column of `ys` (one SVD,
/// [`lstsq_min_norm_many`]), evaluated at `x_test`: the reference the QR paths are tested
/// against, and their fallback.
pub fn svd_min_norm_predictions(
    x: MatRef<'_, f64>,
    ys: MatRef<'_, f64>,
    x_test: MatRef<'_, f64>,
    rcond: f64,
) -> Result<Mat<f64>> {
    Ok(svd_min_norm(x, ys, x_test, rcond)?.0)
}

fn svd_min_norm(
    x: MatRef<'_, f64>,
    ys: MatRef<'_, f64>,
    x_test: MatRef<'_, f64>,
    rcond: f64,
) -> Result<(Mat<f64>, usize)> {
    check(x, ys, rcond)?;
    if x_test.ncols() != x.ncols() {
        bail!(
            "least squares: X_test has {} columns but X has {}",
            x_test.ncols(),
            x.ncols()
        );
    }
    let fits = lstsq_min_norm_many(x, ys, Some(rcond))?;
    let mut out = Mat::<f64>::zeros(x_test.nrows(), ys.ncols());
    for (t, fit) in fits.iter().enumerate() {
        for (i, v) in apply(x_test, &fit.params).into_iter().enumerate() {
            out[(i, t)] = v;
        }
    }
    Ok((out, fits.first().map_or(0, |f| f.rank)))
}

/// X·β, row by row, summing over the columns in order.
pub fn apply(x: MatRef<'_, f64>, beta: &[f64]) -> Vec<f64> {
    (0..x.nrows())
        .map(|i| beta.iter().enumerate().map(|(j, b)| x[(i, j)] * b).sum())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The residual bound on a prefix of the reflectors is the residual on the span of the first
    /// pivot columns (checked against an SVD least-squares fit on those columns), and a
    /// dependent column's bound, from the reflectors before it only, is at rounding level.
    #[test]
    fn residual_bound_on_a_prefix_is_the_residual_on_the_first_pivot_columns() {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(3);
        let (n, p) = (600, 300);
        let mut x = Mat::<f64>::from_fn(n, p, |_, _| f64::from(rng.random_range(0u8..=10)) / 10.0);
        for i in 0..n {
            x[(i, 150)] = x[(i, 3)] + x[(i, 100)];
            x[(i, 290)] = 0.5 * x[(i, 7)] - x[(i, 200)];
        }
        let norms: Vec<f64> = (0..p)
            .map(|j| frobenius(x.as_ref().subcols(j, 1)))
            .collect();
        let qr = Qr::new(x.clone());
        let bs = qr.h.nrows();
        assert!(
            bs < 100 && qr.rank == p - 2,
            "block size {bs}, rank {}",
            qr.rank
        );
        let pivots = qr.pivots(&norms).expect("pivots recovered");
        assert!(!pivots.contains(&150) && !pivots.contains(&290));

        let b = Mat::<f64>::from_fn(n, 3, |_, _| rng.random::<f64>() - 0.5);
        let b_columns: Vec<Vec<f64>> = (0..3)
            .map(|t| (0..n).map(|i| b[(i, t)]).collect())
            .collect();
        for c in [bs, 3 * bs, qr.rank] {
            let first = Mat::from_fn(n, c, |i, k| x[(i, pivots[k])]);
            let fit =
                svd_min_norm_predictions(first.as_ref(), b.as_ref(), first.as_ref(), 0.0).unwrap();
            let expected: f64 = (0..3)
                .map(|t| {
                    (0..n)
                        .map(|i| (b[(i, t)] - fit[(i, t)]).powi(2))
                        .sum::<f64>()
                })
                .sum();
            let bound = qr.residual_squares_bound(&b_columns, &[c, c, c]);
            assert!(
                (bound - expected).abs() <= 1e-10 * expected,
                "{c} reflectors: {bound} vs {expected}"
            );
        }
        // Mixed prefixes are summed group by group; the full-rank prefix is the full residual.
        let full = qr.residual_squares_bound(&b_columns, &[qr.rank; 3]);
        let mixed = qr.residual_squares_bound(&b_columns, &[1, qr.rank, 2 * bs + 1]);
        assert!(mixed > full);

        let dependent: Vec<Vec<f64>> = [150, 290]
            .iter()
            .map(|&j| (0..n).map(|i| x[(i, j)]).collect())
            .collect();
        let before: Vec<usize> = [150, 290]
            .iter()
            .map(|&j| pivots.partition_point(|&q| q < j))
            .collect();
        let bound = qr.residual_squares_bound(&dependent, &before).sqrt();
        assert!(bound < 1e-12 * norms[150].max(norms[290]), "{bound}");
    }
}
