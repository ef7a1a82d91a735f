//! Minimum-norm least squares on a count design with more columns than distinct rows (the
//! representation reservoir of networks larger than the paper's: 5000 rows, 14,401 to 230,401
//! columns), solved on the rows' side at a cost ∝ rows²·columns.
//!
//! **What numpy computes.** `lstsq(X, Y, rcond)` keeps the singular values s_i > rcond·s_max and
//! returns the minimum-norm β, whose fitted values X·β = U_r·U_rᵀ·Y are the projection of Y on
//! the span of the kept left singular vectors. With the rows grouped ([`super::counts`]: row g
//! once, weighted √c_g, target √c·ȳ_g), X̃ = W^½·X_d has the same XᵀX and Xᵀy, so the same
//! singular values, cutoff and β; the s_i² are the eigenvalues of X̃·X̃ᵀ.
//!
//! **The Gram.** M = b²·X_d·X_dᵀ = b²·1·1ᵀ + C·Cᵀ (b = bin_steps) is formed exactly from the
//! integer counts ([`super::gram`]).
//!
//! **Certificate** (all of it must hold, else the preconditioned certificate of item 4 is tried,
//! and the SVD fallback [`super::wide_svd`] runs when that fails too):
//! 1. A set of r "pivot" rows is well conditioned: λ_min(M_rr) > τ = 4·rcond²·b²·‖X‖²_F. The
//!    bound comes from a Cholesky of M_rr − c·I with c = τ + 2·γ_{r+1}·tr M_rr (Rump's
//!    verification of positive definiteness): if it succeeds, with computed factor L̃,
//!    L̃·L̃ᵀ = M_rr − c·I + ΔM with |ΔM| ≤ γ_{r+1}·|L̃||L̃ᵀ| (Higham Thm. 10.3; M is exact, the
//!    shifted diagonal is rounded once), so λ_min(M_rr) ≥ c − γ_{r+1}·‖L̃‖²_F − u·max|M_ii − c|,
//!    which must exceed τ. Every non-zero singular value of X̃ is then at least
//!    σ_min(X̃_r) ≥ (λ_min(M_rr)/b²)^½ > 2·rcond·‖X‖_F (the other rows of X̃ are combinations of
//!    the pivots, X̃ = [I; A]·X̃_r up to a permutation, and W ≥ I), and ‖X‖_F ≥ s_max: numpy
//!    keeps every non-zero singular value, with a factor 2 to spare for its own rounding.
//! 2. First all m rows are tried as pivots (an unpivoted Cholesky: full row rank). If that fails,
//!    a pivoted Cholesky of M (faer, largest remaining diagonal first, stopping below
//!    m·eps·max M_gg) picks the pivots, and each other row must be an exact rational combination
//!    of them: its coefficients L_rr⁻ᵀ·l_d, scaled by the smallest q ≤ [`MAX_DENOMINATOR`] that
//!    makes them integers to 1e-6, are rounded and q·x_d = Σ w_j·x_j is checked in integer
//!    arithmetic on every column, the intercept included. Then rank X = r exactly, and the
//!    m − r vectors v = q·e_d − Σ w_j·e_j span the left null space of X_d (W^-½·v that of X̃).
//! 3. If X has exactly zero singular values (rank < min(n, p): repeated or dependent rows),
//!    numpy computes them as rounding, at most about min(n, p)·eps·s_max for a backward-stable
//!    SVD; rcond ≥ 16·min(n, p)·eps puts that below its cutoff.
//! 4. When items 1–2 fail but item 3 holds, [`super::wide_cond`] tries to prove full row rank
//!    with σ_min(X̃) > 2·rcond·‖X‖_F (item 1's margin) without squaring X: a Cholesky of
//!    M + s·I preconditions A = b·X_dᵀ, and the bound comes from the product A·L⁻ᵀ, whose
//!    singular values are well resolved in f64 (its module docs). If it holds the path is
//!    `LstsqPath::CondRows`, whose fitted values are the group means as on `GramRows`; it
//!    resolves σ_min/‖X‖_F down to about m^½·γ_m ≈ 4e-11 at m = 5000, where the Gram resolves
//!    only about 1e-6.
//!
//! Then numpy's projection is the one on range(X̃) = (left null space)^⊥, computed here without
//! any factorisation of X: Ỹ − N·(NᵀN)⁻¹·Nᵀ·Ỹ with the exact null vectors N, and just Ỹ when
//! X has full row rank (the fitted value of each row is then its group's mean target, which is
//! what `LstsqPath::QrRows` returns too). The projection is computed from exact data, so it
//! differs from numpy's only by rounding: eps·κ(N)·‖Y‖ here against numpy's own
//! eps·κ(X)·‖Y‖, far below the 1e-12 of the target range the tests use.
//!
//! Why not an eigendecomposition of the Gram with the cutoff: the cutoff on the eigenvalues is
//! rcond²·s_max² = 1e-20·λ_max at the default rcond, while an f64 eigensolver resolves the
//! eigenvalues of M only to about m·eps·λ_max ≈ 1e-12·λ_max. Small eigenvalues (and the exact
//! zeros of dependent rows) are noise to it, so it cannot reproduce numpy's decision; the exact
//! null space and the Cholesky bound above can, whenever the non-zero singular values are above
//! about (m·eps)^½·‖X‖_F ≈ 1e-6·‖X‖_F; item 4 covers full row rank below that, and the SVD
//! fallback handles the rest.
//!
//! Cost: the Gram's m²·p/2 integer multiply-adds, one m³/3 Cholesky (two and a copy of M when
//! rows are dependent), O(m²) for the rest. When item 4 runs, four m³/3 steps and two streamed
//! p·m² products in [`super::wide_cond::LANES`] fixed parallel ranges: 9–15 s for the whole
//! fit at m = 5000, p ≈ 5,700–5,950 on two cores (the real side-120 designs in
//! docs/benchmarks.md, against 103–131 s for the SVD fallback). Everything is sequential, exact
//! or split into parts fixed by the design's shape (`wide_cond::factor_par`: faer splits a
//! factorisation over its outputs only), so the result does not depend on the thread count.

use anyhow::{Context, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt_pivoting::factor as piv_llt;
use faer::{Mat, MatMut, MatRef, Par};

use super::counts::CountRows;
use super::gram::{row_gram, Square};
use super::lstsq::LstsqPath;
use super::wide_cond::{
    condition_certificate, factor_par, lambda_min_lower_by, ConditionCertificate,
};
use super::wide_svd::svd_projection;

/// Largest denominator of a dependent row's coefficients the certificate tries.
pub const MAX_DENOMINATOR: i64 = 12;

/// What the wide path found out (also when the certificate failed and the fallback ran).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GramCertificate {
    pub rcond: f64,
    /// Pivot rows (the rank when the certificate holds).
    pub pivots: usize,
    /// Other distinct rows, and how many of them were verified to be exact combinations.
    pub dependent: usize,
    pub verified: usize,
    /// Lower bound of the smallest non-zero singular value of X (0 if none was found).
    pub sigma_min_lower: f64,
    /// ‖X‖_F ≥ s_max.
    pub frobenius: f64,
    /// Whether numpy's rounding of exactly zero singular values is certified below its cutoff
    /// (true when X has none).
    pub zeros_below_cutoff: bool,
}

impl GramCertificate {
    pub fn holds(&self) -> bool {
        self.verified == self.dependent
            && self.sigma_min_lower > 2.0 * self.rcond * self.frobenius
            && self.zeros_below_cutoff
    }
}

/// Fitted values of rows `first..first + count` of X and how they were computed.
#[derive(Debug, Clone)]
pub struct WideFitted {
    pub values: Mat<f64>,
    pub path: LstsqPath,
    pub rank: usize,
    pub distinct_rows: usize,
    pub certificate: GramCertificate,
    /// The preconditioned certificate ([`super::wide_cond`]), when the Gram certificate failed
    /// and numpy's exact zeros (item 3) are certified.
    pub condition: Option<ConditionCertificate>,
}

/// The fitted values X·β of numpy's `lstsq(X, ys, rcond)` for rows `first..first + count` of
/// the count design `rows` (module docs). `rows` must have at least as many kept columns
/// (intercept included) as distinct rows.
pub fn fitted_values_wide(
    rows: &CountRows<'_>,
    ys: MatRef<'_, f64>,
    rcond: f64,
    first: usize,
    count: usize,
) -> Result<WideFitted> {
    let m = rows.distinct_rows();
    let (n, p) = (rows.rows(), rows.columns());
    anyhow::ensure!(
        ys.nrows() == n && first + count <= n,
        "wide least squares: {} target rows and rows {first}..{} for a design of {n} rows",
        ys.nrows(),
        first + count
    );
    anyhow::ensure!(
        rows.kept.len() + 1 >= m,
        "internal: the wide path needs at least as many columns as distinct rows ({} < {m})",
        rows.kept.len() + 1
    );
    anyhow::ensure!(
        rcond.is_finite() && rcond >= 0.0,
        "least squares: rcond must be finite and ≥ 0, got {rcond}"
    );
    let b2 = (rows.binned.bin_steps as f64).powi(2);
    let gram = row_gram(rows)?;
    // ‖X‖²_F = Σ_g c_g·‖x_g‖² = Σ_g c_g·M_gg / b².
    let frobenius2 = (0..m)
        .map(|g| rows.group_size(g) as f64 * gram.data[g * m + g])
        .sum::<f64>()
        / b2;
    let frobenius = frobenius2.sqrt();
    let tau = 4.0 * rcond * rcond * b2 * frobenius2;
    let mut cert = GramCertificate {
        rcond,
        pivots: m,
        dependent: 0,
        verified: 0,
        sigma_min_lower: 0.0,
        frobenius,
        zeros_below_cutoff: m == n.min(p) || rcond >= 16.0 * n.min(p) as f64 * f64::EPSILON,
    };
    let all: Vec<usize> = (0..m).collect();
    let mut null = Vec::new();
    if let Some(lambda) = lambda_min_lower(&gram, &all, tau) {
        // Full row rank.
        cert.sigma_min_lower = (lambda / b2).sqrt();
    } else {
        let mut factor = gram.clone();
        let (pivots, perm) = pivoted_cholesky(factor.as_mut())?;
        cert.pivots = pivots;
        cert.dependent = m - pivots;
        if let Some(lambda) = lambda_min_lower(&gram, &perm[..pivots], tau) {
            cert.sigma_min_lower = (lambda / b2).sqrt();
            null = null_vectors(rows, factor.as_ref(), &perm, pivots)?;
            cert.verified = null.len();
        }
    }
    let condition = if !cert.holds() && cert.zeros_below_cutoff {
        Some(condition_certificate(rows, gram, 2.0 * rcond * frobenius)?)
    } else {
        drop(gram);
        None
    };
    let ytilde = rows.targets(ys);
    if let Some(cond) = condition.filter(|c| c.holds()) {
        // Full row rank with every singular value above the cutoff: the projection is the
        // identity on the distinct rows, as on the `GramRows` path.
        return Ok(WideFitted {
            values: rows.expand(ytilde.as_ref(), first, count),
            path: LstsqPath::CondRows,
            rank: m,
            distinct_rows: m,
            certificate: cert,
            condition: Some(cond),
        });
    }
    if !cert.holds() {
        let (grouped, rank) = svd_projection(rows, ytilde.as_ref(), rcond)
            .context("SVD fallback of the wide least squares")?;
        return Ok(WideFitted {
            values: rows.expand(grouped.as_ref(), first, count),
            path: LstsqPath::TsqrSvd,
            rank,
            distinct_rows: m,
            certificate: cert,
            condition,
        });
    }
    let (grouped, path) = if null.is_empty() {
        // Full row rank: the projection is the identity on the distinct rows.
        (ytilde, LstsqPath::GramRows)
    } else {
        (remove_null_space(rows, &null, ytilde)?, LstsqPath::GramNull)
    };
    Ok(WideFitted {
        values: rows.expand(grouped.as_ref(), first, count),
        path,
        rank: cert.pivots,
        distinct_rows: m,
        certificate: cert,
        condition,
    })
}

/// A lower bound of λ_min of the principal submatrix of M (lower triangle of `gram`) on rows
/// `rows`, if it exceeds `tau`: from a Cholesky of the submatrix − c·I (module docs, item 1).
/// None if the Cholesky fails or the bound does not exceed `tau`.
fn lambda_min_lower(gram: &Square, rows: &[usize], tau: f64) -> Option<f64> {
    let m = gram.m;
    let at = |i: usize, j: usize| {
        let (a, b) = (rows[i].max(rows[j]), rows[i].min(rows[j]));
        gram.data[b * m + a]
    };
    lambda_min_lower_by(rows.len(), at, tau)
}

/// faer's pivoted Cholesky of M in place (in [`factor_par`]'s fixed parts: the pivots must not
/// depend on the thread count, and do not): the rank it found and the permutation (`perm[i]` = the row of pivot i).
fn pivoted_cholesky(a: MatMut<'_, f64>) -> Result<(usize, Vec<usize>)> {
    let m = a.nrows();
    let mut perm = vec![0usize; m];
    let mut perm_inv = vec![0usize; m];
    let mut mem = MemBuffer::new(piv_llt::cholesky_in_place_scratch::<usize, f64>(
        m,
        factor_par(),
        Default::default(),
    ));
    let (info, _) = piv_llt::cholesky_in_place(
        a,
        &mut perm,
        &mut perm_inv,
        factor_par(),
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|e| anyhow::anyhow!("pivoted Cholesky of the row Gram: {e:?}"))?;
    Ok((info.rank, perm))
}

/// An exact integer dependency q·x_d = Σ_j w_j·x_j between distinct rows of X_d.
#[derive(Debug, Clone, PartialEq)]
struct Dependency {
    row: usize,
    q: i64,
    /// (row j, w_j ≠ 0).
    terms: Vec<(usize, i64)>,
}

/// The exact dependencies of the candidate rows `perm[pivots..]` on the pivots, from the
/// pivoted factor; fewer than there are candidates if one could not be verified (the
/// certificate then fails).
fn null_vectors(
    rows: &CountRows<'_>,
    factor: MatRef<'_, f64>,
    perm: &[usize],
    pivots: usize,
) -> Result<Vec<Dependency>> {
    let m = rows.distinct_rows();
    // M_rr·B = M_r,d with M_rr = L·Lᵀ and M_r,d = L·L_dᵀ: B = L⁻ᵀ·L_dᵀ.
    let l_rr = factor.submatrix(0, 0, pivots, pivots);
    let mut coef = factor
        .submatrix(pivots, 0, m - pivots, pivots)
        .transpose()
        .to_owned();
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l_rr.transpose(),
        coef.as_mut(),
        Par::Seq,
    );
    let mut deps = Vec::new();
    for d in 0..m - pivots {
        let column: Vec<f64> = (0..pivots).map(|j| coef[(j, d)]).collect();
        let Some((q, w)) = rationalise(&column) else {
            return Ok(deps);
        };
        deps.push(Dependency {
            row: perm[pivots + d],
            q,
            terms: w
                .iter()
                .enumerate()
                .filter(|(_, &v)| v != 0)
                .map(|(j, &v)| (perm[j], v))
                .collect(),
        });
    }
    Ok(if verify(rows, &deps) {
        deps
    } else {
        Vec::new()
    })
}

/// The smallest q ≤ [`MAX_DENOMINATOR`] for which q·coef is integral to 1e-6, and the rounded
/// q·coef (None if there is none, or an entry is too large for the exact check).
fn rationalise(coef: &[f64]) -> Option<(i64, Vec<i64>)> {
    (1..=MAX_DENOMINATOR).find_map(|q| {
        let scaled: Vec<f64> = coef.iter().map(|c| c * q as f64).collect();
        let integral = scaled
            .iter()
            .all(|s| s.abs() < 2f64.powi(31) && (s - s.round()).abs() <= 1e-6);
        integral.then(|| (q, scaled.iter().map(|s| s.round() as i64).collect()))
    })
}

/// Checks every dependency on every column of X_d in integer arithmetic: the intercept (q =
/// Σ w_j) and each kept neuron (q·C_dc = Σ w_j·C_jc). |w_j| < 2³¹ and counts < 2¹⁶ keep the sums
/// far from i64's range.
fn verify(rows: &CountRows<'_>, deps: &[Dependency]) -> bool {
    if deps
        .iter()
        .any(|d| d.terms.iter().map(|&(_, w)| w).sum::<i64>() != d.q)
    {
        return false;
    }
    let mut column = vec![0u16; rows.distinct_rows()];
    (0..rows.kept.len()).all(|c| {
        rows.group_counts(c, &mut column);
        deps.iter().all(|d| {
            let lhs = d.q * i64::from(column[d.row]);
            let rhs: i64 = d.terms.iter().map(|&(j, w)| w * i64::from(column[j])).sum();
            lhs == rhs
        })
    })
}

/// Ỹ − N·(NᵀN)⁻¹·Nᵀ·Ỹ for the null vectors u = W^-½·(q·e_d − Σ w_j·e_j) of X̃ᵀ.
fn remove_null_space(
    rows: &CountRows<'_>,
    deps: &[Dependency],
    mut ytilde: Mat<f64>,
) -> Result<Mat<f64>> {
    let k = deps.len();
    let inv_sqrt = |g: usize| 1.0 / (rows.group_size(g) as f64).sqrt();
    // Sparse columns of N: (row, value).
    let columns: Vec<Vec<(usize, f64)>> = deps
        .iter()
        .map(|d| {
            let mut col = vec![(d.row, d.q as f64 * inv_sqrt(d.row))];
            col.extend(d.terms.iter().map(|&(j, w)| (j, -(w as f64) * inv_sqrt(j))));
            col
        })
        .collect();
    let m = rows.distinct_rows();
    let mut dense = vec![0.0; m];
    let mut ntn = Mat::<f64>::zeros(k, k);
    for (a, col_a) in columns.iter().enumerate() {
        for &(i, v) in col_a {
            dense[i] = v;
        }
        for (b, col_b) in columns.iter().enumerate() {
            ntn[(a, b)] = col_b.iter().map(|&(i, v)| dense[i] * v).sum();
        }
        for &(i, _) in col_a {
            dense[i] = 0.0;
        }
    }
    let mut rhs = Mat::<f64>::from_fn(k, ytilde.ncols(), |a, t| {
        columns[a].iter().map(|&(i, v)| v * ytilde[(i, t)]).sum()
    });
    cholesky_solve(&mut ntn, &mut rhs)?;
    for (a, col) in columns.iter().enumerate() {
        for t in 0..ytilde.ncols() {
            let z = rhs[(a, t)];
            for &(i, v) in col {
                ytilde[(i, t)] -= v * z;
            }
        }
    }
    Ok(ytilde)
}

/// Solves A·Z = B in place (B becomes Z) by a plain Cholesky of the small k × k A (in fixed
/// order: bit-identical for any thread count).
fn cholesky_solve(a: &mut Mat<f64>, b: &mut Mat<f64>) -> Result<()> {
    let k = a.nrows();
    for j in 0..k {
        let d = a[(j, j)] - (0..j).map(|c| a[(j, c)] * a[(j, c)]).sum::<f64>();
        anyhow::ensure!(
            d > 0.0,
            "internal: the Gram of the exact null vectors is not positive definite"
        );
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..k {
            let s = a[(i, j)] - (0..j).map(|c| a[(i, c)] * a[(j, c)]).sum::<f64>();
            a[(i, j)] = s / d;
        }
    }
    for t in 0..b.ncols() {
        for i in 0..k {
            let s = b[(i, t)] - (0..i).map(|c| a[(i, c)] * b[(c, t)]).sum::<f64>();
            b[(i, t)] = s / a[(i, i)];
        }
        for i in (0..k).rev() {
            let s = b[(i, t)] - (i + 1..k).map(|c| a[(c, i)] * b[(c, t)]).sum::<f64>();
            b[(i, t)] = s / a[(i, i)];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::linalg::eigh;

    #[test]
    fn rational_coefficients_are_recovered_and_others_refused() {
        assert_eq!(
            rationalise(&[0.5, -1.0, 2.0 + 1e-9]),
            Some((2, vec![1, -2, 4]))
        );
        assert_eq!(rationalise(&[1.0 / 3.0, 2.0 / 3.0]), Some((3, vec![1, 2])));
        assert_eq!(rationalise(&[0.123_456]), None);
        assert_eq!(rationalise(&[3e9]), None);
    }

    /// The shifted-Cholesky bound lies between τ and the true λ_min, and there is none when
    /// λ_min is below τ.
    #[test]
    fn the_lambda_bound_is_a_lower_bound_above_tau() {
        let m = 40;
        let mut data = vec![0.0; m * m];
        for j in 0..m {
            for i in 0..m {
                let k = (i * 7 + j * 7 + i * j) % 11;
                data[j * m + i] = if i == j { 60.0 } else { k as f64 - 5.0 };
            }
        }
        let gram = Square { m, data };
        let (values, _) = eigh(gram.as_ref()).unwrap();
        let lambda = values[0];
        assert!(lambda > 1.0, "{lambda}");
        let rows: Vec<usize> = (0..m).collect();
        let bound = lambda_min_lower(&gram, &rows, lambda / 2.0).unwrap();
        assert!(
            bound > lambda / 2.0 && bound <= lambda,
            "{bound} vs λ_min {lambda}"
        );
        assert_eq!(lambda_min_lower(&gram, &rows, lambda * 1.01), None);
        // A principal submatrix: interlacing puts its λ_min at or above the whole one's.
        assert!(lambda_min_lower(&gram, &rows[3..30], lambda / 2.0).is_some());
    }
}
