//! Minimum-norm least squares with an rcond cutoff, for many right-hand sides at once.
//!
//! The representation task trains on every trial and tests on one of them, so its predictions
//! are *fitted values*: rows of X·β. For the minimum-norm solution with the cutoff,
//! X·β = U_r·U_rᵀ·y, the projection of y on the span of the kept left singular vectors. When
//! the SVD keeps exactly the singular values that are not zero up to rounding, that span is the
//! column space of X, and any backward-stable orthogonal basis of it gives the same projection.
//!
//! [`fitted_values`] finds such a basis with one unpivoted blocked Householder QR (level-3, about
//! 15× faster than faer's SVD on the paper's 5000 × 3600 designs; README "Benchmarks"). faer's QR
//! skips a column whose remaining norm is at rounding level (≤ 16·m·eps·‖x_j‖), so its
//! reflectors span the "pivot" columns X_r and the skipped columns X_d are dependent on them.
//! A certificate then shows that the SVD path would keep exactly rank(X_r) singular values, so
//! both project on the same space: with E = (I − P_r)·X_d (computed explicitly),
//! σ_min(X_r) ≥ 1/‖R_r⁻¹‖_F and max‖x_j‖ ≤ s_max ≤ ‖X‖_F, Weyl's inequality puts rank(X_r)
//! singular values of X at or above 1/‖R_r⁻¹‖_F − ‖E‖_F and the others at or below ‖E‖_F. The
//! QR path is taken when the first bound exceeds 2·rcond·‖X‖_F and the second is below
//! rcond·max‖x_j‖ / 2 (the factor 2 covers the rounding of the SVD's own singular values many
//! times over), and when X_r·w = Q_r·R_r·w holds to rounding for a fixed w (which confirms the
//! pivot columns recovered from faer's staircase).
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

/// Which computation produced the fitted values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LstsqPath {
    /// Certified Householder-QR projection.
    Qr,
    /// SVD (the certificate failed).
    Svd,
}

impl LstsqPath {
    pub fn as_str(self) -> &'static str {
        match self {
            LstsqPath::Qr => "qr",
            LstsqPath::Svd => "svd",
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
    /// Non-zero columns found to lie in the span of the others (QR path only).
    pub dependent_columns: usize,
    /// Numerical rank (columns of X_r on the QR path, kept singular values on the SVD path).
    pub rank: usize,
    /// The QR path's certificate (also when it failed and the SVD ran).
    pub certificate: Option<Certificate>,
}

fn nonzero_columns(x: MatRef<'_, f64>) -> Vec<usize> {
    (0..x.ncols())
        .filter(|&j| (0..x.nrows()).any(|i| x[(i, j)] != 0.0))
        .collect()
}

fn select_columns(x: MatRef<'_, f64>, cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(x.nrows(), cols.len(), |i, c| x[(i, cols[c])])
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
struct Qr {
    /// R in the upper part, the Householder vectors below the diagonal.
    factors: Mat<f64>,
    /// Block Householder coefficients.
    h: Mat<f64>,
    /// Number of reflectors.
    rank: usize,
}

impl Qr {
    fn new(mut a: Mat<f64>) -> Qr {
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

    /// The r × r upper-triangular R of the pivot columns.
    fn r_of_pivots(&self, pivots: &[usize]) -> Mat<f64> {
        let r = pivots.len();
        Mat::from_fn(r, r, |t, c| {
            if t <= c {
                self.factors[(t, pivots[c])]
            } else {
                0.0
            }
        })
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

    /// Q_r·Q_rᵀ·B: the projection on the span of the pivot columns.
    fn project(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        let (n, r) = (self.factors.nrows(), self.rank);
        let bs = self.h.nrows();
        let mut z = b.to_owned();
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
        for c in 0..z.ncols() {
            for i in r..n {
                z[(i, c)] = 0.0;
            }
        }
        self.apply_q(&mut z);
        z
    }
}

/// ‖R⁻¹‖_F of an upper-triangular R, by a triangular solve against the identity (∞ if R is
/// singular).
fn inverse_frobenius(r: MatRef<'_, f64>) -> f64 {
    let k = r.ncols();
    if (0..k).any(|j| r[(j, j)] == 0.0) {
        return f64::INFINITY;
    }
    let mut inv = Mat::<f64>::identity(k, k);
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(r, inv.as_mut(), Par::Seq);
    frobenius(inv.as_ref())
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
/// (see the module docs for the QR path, its certificate and the SVD fallback).
pub fn fitted_values(x: MatRef<'_, f64>, ys: MatRef<'_, f64>, rcond: f64) -> Result<Fitted> {
    check(x, ys, rcond)?;
    let kept = nonzero_columns(x);
    let zero_columns = x.ncols() - kept.len();
    if kept.is_empty() {
        return Ok(Fitted {
            values: Mat::zeros(x.nrows(), ys.ncols()),
            path: LstsqPath::Qr,
            zero_columns,
            dependent_columns: 0,
            rank: 0,
            certificate: None,
        });
    }
    let xk = select_columns(x, &kept);
    let mut certificate = None;
    if xk.nrows() >= xk.ncols() {
        let (qr, cert) = certify_qr(xk.as_ref(), rcond);
        if let Some(c) = cert {
            if c.holds() {
                let values = qr.project(ys);
                return Ok(Fitted {
                    values,
                    path: LstsqPath::Qr,
                    zero_columns,
                    dependent_columns: c.dependent,
                    rank: qr.rank,
                    certificate: Some(c),
                });
            }
            certificate = Some(c);
        }
    }
    let (values, rank) = svd_min_norm(x, ys, x, rcond)?;
    Ok(Fitted {
        values,
        path: LstsqPath::Svd,
        zero_columns,
        dependent_columns: 0,
        rank,
        certificate,
    })
}

/// The quantities of the QR path's certificate (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate {
    pub rcond: f64,
    /// Columns faer skipped as dependent.
    pub dependent: usize,
    /// 1/‖R_r⁻¹‖_F ≤ σ_min of the pivot columns.
    pub sigma_min_lower: f64,
    /// ‖(I − P_r)·X_d‖_F of the skipped columns.
    pub residual: f64,
    /// ‖X‖_F ≥ s_max.
    pub frobenius: f64,
    /// max_j ‖x_j‖ ≤ s_max.
    pub col_norm_max: f64,
    /// ‖X_r·w − Q_r·R_r·w‖ / (‖X‖_F·‖w‖) for a fixed w: confirms the pivot columns and R_r.
    pub factorisation_error: f64,
}

impl Certificate {
    /// Kept singular values well above the SVD's cutoff, the others well below, and the
    /// factorisation confirmed (an error of 1e-10 is ~10⁵ × Householder QR's rounding here,
    /// and 10⁻¹⁰ of what a wrong pivot would give).
    pub fn holds(&self) -> bool {
        self.sigma_min_lower - self.residual > 2.0 * self.rcond * self.frobenius
            && self.residual < 0.5 * self.rcond * self.col_norm_max
            && self.factorisation_error < 1e-10
    }
}

/// Factors the non-zero columns and computes the certificate (`None` if the pivots could not
/// be recovered).
fn certify_qr(xk: MatRef<'_, f64>, rcond: f64) -> (Qr, Option<Certificate>) {
    let col_norms: Vec<f64> = (0..xk.ncols())
        .map(|j| frobenius(xk.subcols(j, 1)))
        .collect();
    let qr = Qr::new(xk.to_owned());
    let Some(pivots) = qr.pivots(&col_norms) else {
        return (qr, None);
    };
    let mut is_pivot = vec![false; xk.ncols()];
    for &p in &pivots {
        is_pivot[p] = true;
    }
    let dependent: Vec<usize> = (0..xk.ncols()).filter(|&j| !is_pivot[j]).collect();
    let residual = if dependent.is_empty() {
        0.0
    } else {
        let xd = select_columns(xk, &dependent);
        let p = qr.project(xd.as_ref());
        frobenius((&xd - &p).as_ref())
    };
    let r = qr.r_of_pivots(&pivots);
    let frob = frobenius(xk);
    // A fixed, non-special w (no zero entries, no symmetry).
    let w: Vec<f64> = (0..pivots.len())
        .map(|c| 1.0 + ((c * 7919) % 1000) as f64 / 1000.0)
        .collect();
    let w_norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut qrw = Mat::<f64>::zeros(xk.nrows(), 1);
    for t in 0..pivots.len() {
        qrw[(t, 0)] = (t..pivots.len()).map(|c| r[(t, c)] * w[c]).sum();
    }
    qr.apply_q(&mut qrw);
    let err = (0..xk.nrows())
        .map(|i| {
            let xw: f64 = pivots.iter().zip(&w).map(|(&p, wc)| xk[(i, p)] * wc).sum();
            (xw - qrw[(i, 0)]).powi(2)
        })
        .sum::<f64>()
        .sqrt();
    let cert = Certificate {
        rcond,
        dependent: dependent.len(),
        sigma_min_lower: 1.0 / inverse_frobenius(r.as_ref()),
        residual,
        frobenius: frob,
        col_norm_max: col_norms.iter().copied().fold(0.0, f64::max),
        factorisation_error: err / (frob * w_norm),
    };
    (qr, Some(cert))
}

/// `stats::regression::lstsq_min_norm` for every column of `ys` with one SVD, evaluated at
/// `x_test`: zero columns of X removed, thin SVD, singular values ≤ rcond·s_max cut,
/// β = V·diag(1/s)·Uᵀy, predictions X_test·β (loops in the same order as `lstsq_min_norm`, so
/// β is bit-identical to it). The reference the QR path is tested against.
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
    let n = x.nrows();
    let kept = nonzero_columns(x);
    let mut out = Mat::<f64>::zeros(x_test.nrows(), ys.ncols());
    if kept.is_empty() {
        return Ok((out, 0));
    }
    let (u, s, v) = crate::stats::linalg::thin_svd(select_columns(x, &kept).as_ref())?;
    let cutoff = rcond * s[0];
    let rank = s.iter().filter(|&&sv| sv > cutoff).count();
    for d in 0..ys.ncols() {
        let coef: Vec<f64> = (0..rank)
            .map(|c| (0..n).map(|i| u[(i, c)] * ys[(i, d)]).sum::<f64>() / s[c])
            .collect();
        let beta: Vec<f64> = (0..kept.len())
            .map(|col| (0..rank).map(|c| v[(col, c)] * coef[c]).sum())
            .collect();
        for i in 0..x_test.nrows() {
            out[(i, d)] = kept
                .iter()
                .zip(&beta)
                .map(|(&j, b)| x_test[(i, j)] * b)
                .sum();
        }
    }
    Ok((out, rank))
}
