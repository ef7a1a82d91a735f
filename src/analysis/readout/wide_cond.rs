//! The second certificate of the wide least squares ([`super::wide`]): full row rank with every
//! singular value above numpy's cutoff, proven from a preconditioned product instead of the
//! Gram's Cholesky, for designs too ill-conditioned for the Gram bound (σ_min/σ_max down to
//! about 1e-9 at m = 5000) but far from numpy's rcond = 1e-10. It runs when the Gram
//! certificate failed and before the SVD fallback [`super::wide_svd`], which runs when it fails
//! too.
//!
//! **Why not the Gram.** λ_min(M) = b²·σ_min(X_d)² is resolved by an f64 Cholesky of M only to
//! about γ_{m+1}·tr M ≈ 1e-12·tr M, i.e. σ_min/‖X‖_F ≳ 1e-6. Squaring is the problem; the
//! certificate below never squares the design, only a well-conditioned product of it.
//!
//! **Why not the QR's R.** One could take σ_min(X̃) ≥ σ_min(R̂) − ‖ΔA‖₂ from the streamed QR
//! X̃ᵀ + ΔA = Q·R̂, but Householder QR's a-priori bound (Higham, *Accuracy and Stability of
//! Numerical Algorithms*, 2nd ed., Thm. 19.4) is ‖Δa_j‖₂ ≤ γ̃_{pm}·‖a_j‖₂ with γ̃_k = c·k·u/(1 −
//! c·k·u) and an unspecified small constant c: at p ≈ 5700 columns and m = 5000 rows,
//! p·m·u ≈ 3e-9, so ‖ΔA‖₂ ≤ 3e-9·c·‖X‖_F, which reaches the real designs' σ_min ≈ 9e-9·σ_max
//! ≤ 9e-9·‖X‖_F for any c ≥ 3 (before the margin 2·rcond·‖X‖_F and one such term per step of
//! the streamed QR), and Higham gives no value of c (a larger one for the blocked QR faer runs,
//! §19.5): no explicit constant is both rigorous and small enough. The bound below is a
//! posteriori instead: it holds for *any* preconditioner, however it was computed, and uses
//! only the error bounds of matrix products and of one Cholesky.
//!
//! **The certificate.** Let A = b·X_dᵀ (p × m, integers, exact in f64), so AᵀA = M and
//! σ_min(X̃) ≥ σ_min(X_d) = σ_min(A)/b (X̃ = W^½·X_d, W ≥ I). u = eps/2, γ_k = k·u/(1 − k·u).
//! 1. Cholesky L·Lᵀ of M + s·I with s = 4·γ_{m+1}·tr M (the diagonal rounded once). By Higham
//!    Thm. 10.3, L·Lᵀ = M + s·I + D + ΔM with |D_ii| ≤ u·|(M + sI)_ii| and
//!    |ΔM| ≤ γ_{m+1}·|L|·|Lᵀ|, and M ⪰ 0 exactly, so
//!    σ_min(L)² ≥ ℓ² = s − 2u·max_i (M_ii + s) − γ_{m+1}·‖L‖²_F (≈ 3·γ_{m+1}·tr M).
//! 2. An approximate inverse N ≈ L⁻¹ (faer's triangular inverse) and Ê = fl(I − N·L). Higham
//!    eq. (3.13) (|fl(P·Q) − P·Q| ≤ γ_k·|P|·|Q| for inner products of length k, in any order,
//!    with or without FMA) gives ‖I − N·L‖_F ≤ e = (1 + 2u)·‖Ê‖_F + γ_m·‖N‖_F·‖L‖_F, and
//!    N = (N·L)·L⁻¹ gives ‖N‖₂ ≤ ζ = (1 + e)/ℓ.
//! 3. B̂ = fl(A·Nᵀ), streamed over the design's columns: A ≥ 0, so
//!    ‖B̂ − A·Nᵀ‖_F ≤ δ_B = γ_m·‖A‖_F·‖N‖_F (eq. 3.13 again, ‖A‖²_F = tr M exactly).
//! 4. Ĉ = fl(B̂ᵀ·B̂), summed in a fixed order over [`LANES`] fixed ranges of columns:
//!    ‖Ĉ − B̂ᵀ·B̂‖₂ ≤ γ_p·‖B̂‖²_F, and λ_min(Ĉ) ≥ λ_C by the shifted Cholesky of
//!    [`lambda_min_lower_by`] (Rump's verification, as item 1 of [`super::wide`]).
//! 5. Weyl's inequalities and σ_min(A·Nᵀ) ≤ σ_min(A)·‖N‖₂ (N is square) give
//!    σ_min(X̃) ≥ ((λ_C − γ_p·‖B̂‖²_F)^½ − δ_B) / (ζ·b),
//!    and the certificate holds when that exceeds 2·rcond·‖X‖_F, the Gram certificate's
//!    margin. Every computed bound is widened by a relative [`SLACK`] = 1e-6, more than the
//!    rounding of its own evaluation (sums of at most 10⁹ terms: γ_N < 1.2e-7); underflow is
//!    not a concern at these magnitudes.
//!
//! Why it resolves what the Gram cannot: B = A·L⁻ᵀ has singular values ≈ σ_i/(σ_i² + s)^½, so
//! λ_min(BᵀB) ≈ σ_min(A)²/s is compared with rounding terms of order γ_p·m and (γ_m·‖A‖_F·‖N‖_F)²
//! instead of γ_{m+1}·tr M: roughly, the bound resolves σ_min/‖X‖_F down to m^½·γ_m ≈ 4e-11 at
//! m = 5000, where the Gram resolves about 1e-6. On the two real side-120 designs it asks for
//! λ_min(Ĉ) ≥ 3.1e-8 against a rounding term γ_p·‖B̂‖²_F ≈ 3e-9 (numbers in docs/benchmarks.md).
//!
//! Cost: two m³/3 Cholesky factorisations, one m³/3 triangular inverse and one m³/3 triangular
//! product (in [`factor_par`]'s two fixed parts, bit for bit the sequential result), and the streamed products A·Nᵀ and B̂ᵀB̂, p·m² multiply-adds each,
//! in [`LANES`] independent ranges run in parallel. The ranges and the order of their sum are
//! fixed, so the result does not depend on the thread count.

use anyhow::Result;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor as llt;
use faer::linalg::matmul::triangular::{matmul as tri_matmul, BlockStructure};
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;

use super::counts::CountRows;
use super::gram::Square;

/// Fixed ranges of design columns whose products run in parallel (not the thread count: the
/// sum over them has a fixed order).
pub const LANES: usize = 2;

/// The parallelism of the factorisations (Cholesky, triangular inverse and product) of both
/// certificates: two fixed parts whatever the pool's thread count. faer splits these over their
/// outputs only, so every entry is summed in the order of `Par::Seq`, bit for bit (tested below;
/// with a pool of one thread the parts run one after the other) — the results are those of the
/// sequential code, in about half the time on two cores.
pub(super) fn factor_par() -> Par {
    Par::rayon(LANES)
}
/// Design columns per streamed block within a lane.
const BLOCK: usize = 1024;
/// Relative widening of every computed bound (module docs, item 5).
pub const SLACK: f64 = 1e-6;
/// The certificate asks for σ_min(X̃) > (1 + MARGIN)·needed, so that the bound it proves is
/// above `needed` after its own widening by [`SLACK`].
const MARGIN: f64 = 1e-3;

const U: f64 = f64::EPSILON / 2.0;

/// γ_k = k·u/(1 − k·u) (Higham §3.1).
fn gamma(k: usize) -> f64 {
    let ku = k as f64 * U;
    ku / (1.0 - ku)
}

fn hi(x: f64) -> f64 {
    x * (1.0 + SLACK)
}

fn lo(x: f64) -> f64 {
    x * (1.0 - SLACK)
}

/// The numbers of the preconditioned certificate (module docs); zeros from the step where it
/// stopped on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConditionCertificate {
    /// What σ_min(X̃) must exceed: 2·rcond·‖X‖_F.
    pub needed: f64,
    /// The shift s of the Cholesky of M + s·I.
    pub shift: f64,
    /// ℓ ≤ σ_min(L) (item 1).
    pub l_sigma_lower: f64,
    /// e ≥ ‖I − N·L‖_F (item 2).
    pub residual: f64,
    /// ζ ≥ ‖N‖₂.
    pub n_norm_upper: f64,
    /// δ_B ≥ ‖fl(A·Nᵀ) − A·Nᵀ‖_F (item 3).
    pub product_error: f64,
    /// λ_C ≤ λ_min(fl(B̂ᵀB̂)) (item 4; 0 if the shifted Cholesky failed).
    pub lambda_lower: f64,
    /// The certified lower bound of σ_min(X̃) (0 if none).
    pub sigma_min_lower: f64,
}

impl ConditionCertificate {
    pub fn holds(&self) -> bool {
        self.sigma_min_lower > self.needed
    }
}

/// The preconditioned certificate of full row rank with σ_min(X̃) > `needed` for the count
/// design `rows` with exact row Gram `gram` (consumed: freed once factored).
pub fn condition_certificate(
    rows: &CountRows<'_>,
    gram: Square,
    needed: f64,
) -> Result<ConditionCertificate> {
    let m = gram.m;
    let b = rows.binned.bin_steps as f64;
    let mut cert = ConditionCertificate {
        needed,
        ..Default::default()
    };
    // 1. L·Lᵀ = M + s·I. M's entries are integers below 2⁵³, so tr M is exact.
    let trace: f64 = (0..m).map(|g| gram.data[g * m + g]).sum();
    let s = 4.0 * gamma(m + 1) * trace;
    cert.shift = s;
    let mut l = Mat::<f64>::from_fn(m, m, |i, j| if i >= j { gram.data[j * m + i] } else { 0.0 });
    drop(gram);
    let mut diag_max = 0.0f64;
    for i in 0..m {
        l[(i, i)] += s;
        diag_max = diag_max.max(l[(i, i)]);
    }
    let mut mem = MemBuffer::new(llt::cholesky_in_place_scratch::<f64>(
        m,
        factor_par(),
        Default::default(),
    ));
    if llt::cholesky_in_place(
        l.as_mut(),
        Default::default(),
        factor_par(),
        MemStack::new(&mut mem),
        Default::default(),
    )
    .is_err()
    {
        return Ok(cert);
    }
    drop(mem);
    let l_frob2 = hi(lower_squares(l.as_ref()));
    let ell2 = lo(s - hi(2.0 * U * diag_max + gamma(m + 1) * l_frob2));
    if ell2 <= 0.0 {
        return Ok(cert);
    }
    let ell = lo(ell2.sqrt());
    cert.l_sigma_lower = ell;

    // 2. N ≈ L⁻¹ and the residual of N·L.
    let mut n = Mat::<f64>::zeros(m, m);
    faer::linalg::triangular_inverse::invert_lower_triangular(n.as_mut(), l.as_ref(), factor_par());
    let n_frob = hi(lower_squares(n.as_ref()).sqrt());
    let residual = {
        let mut p = Mat::<f64>::zeros(m, m);
        tri_matmul(
            p.as_mut(),
            BlockStructure::TriangularLower,
            Accum::Replace,
            n.as_ref(),
            BlockStructure::TriangularLower,
            l.as_ref(),
            BlockStructure::TriangularLower,
            1.0,
            factor_par(),
        );
        let mut ss = 0.0;
        for j in 0..m {
            for i in j..m {
                let e = if i == j { 1.0 - p[(i, j)] } else { -p[(i, j)] };
                ss += e * e;
            }
        }
        hi(hi((1.0 + 2.0 * U) * ss.sqrt()) + hi(gamma(m) * n_frob * hi(l_frob2.sqrt())))
    };
    drop(l);
    cert.residual = residual;
    let zeta = hi((1.0 + residual) / ell);
    cert.n_norm_upper = zeta;

    // 3–4. B̂ = fl(A·Nᵀ) and Ĉ = fl(B̂ᵀB̂), streamed.
    let columns = rows.kept.len() + 1;
    let product_error = hi(gamma(m) * hi(trace.sqrt()) * n_frob);
    cert.product_error = product_error;
    let lanes: Vec<(Mat<f64>, f64)> = (0..LANES)
        .into_par_iter()
        .map(|lane| {
            lane_products(
                rows,
                n.as_ref(),
                lane * columns / LANES,
                (lane + 1) * columns / LANES,
                b,
            )
        })
        .collect();
    drop(n);
    let mut lanes = lanes.into_iter();
    let (mut c, mut b_frob2) = lanes.next().expect("LANES ≥ 1");
    for (other, ss) in lanes {
        for j in 0..m {
            for i in j..m {
                c[(i, j)] += other[(i, j)];
            }
        }
        b_frob2 += ss;
    }
    let c_error = hi(gamma(columns) * hi(b_frob2));

    // 5. The bound, if the shifted Cholesky of Ĉ certifies enough: it is asked for λ_C just
    // large enough that σ_min(X̃) > (1 + MARGIN)·needed (the rounding of the steps below is far
    // smaller than MARGIN, so the bound then exceeds `needed`).
    let target = needed * (1.0 + MARGIN);
    let tau = hi(hi(target * b * zeta + product_error).powi(2) + c_error);
    let Some(lambda) = lambda_min_lower_by(m, |i, j| c[(i.max(j), i.min(j))], tau) else {
        return Ok(cert);
    };
    cert.lambda_lower = lambda;
    let sigma_b = lo(lo(lambda - c_error).sqrt());
    cert.sigma_min_lower = lo(lo(sigma_b - product_error) / (zeta * b)).max(0.0);
    Ok(cert)
}

/// The lower triangle of Σ B̂_kᵀB̂_k and Σ ‖B̂_k‖²_F over the streamed blocks B̂_k = fl(A_k·Nᵀ) of
/// design columns `c0..c1` (column 0 the intercept, b; then the kept neurons' counts).
fn lane_products(
    rows: &CountRows<'_>,
    n: MatRef<'_, f64>,
    c0: usize,
    c1: usize,
    b: f64,
) -> (Mat<f64>, f64) {
    let m = n.nrows();
    let mut c = Mat::<f64>::zeros(m, m);
    let mut ss = 0.0;
    let mut counts = vec![0u16; m];
    let mut start = c0;
    while start < c1 {
        let end = (start + BLOCK).min(c1);
        let mut a = Mat::<f64>::zeros(end - start, m);
        for col in start..end {
            let r = col - start;
            if col == 0 {
                for g in 0..m {
                    a[(r, g)] = b;
                }
            } else {
                rows.group_counts(col - 1, &mut counts);
                for g in 0..m {
                    a[(r, g)] = f64::from(counts[g]);
                }
            }
        }
        let mut bk = Mat::<f64>::zeros(end - start, m);
        tri_matmul(
            bk.as_mut(),
            BlockStructure::Rectangular,
            Accum::Replace,
            a.as_ref(),
            BlockStructure::Rectangular,
            n.transpose(),
            BlockStructure::TriangularUpper,
            1.0,
            Par::Seq,
        );
        drop(a);
        tri_matmul(
            c.as_mut(),
            BlockStructure::TriangularLower,
            Accum::Add,
            bk.transpose(),
            BlockStructure::Rectangular,
            bk.as_ref(),
            BlockStructure::Rectangular,
            1.0,
            Par::Seq,
        );
        for j in 0..m {
            for i in 0..end - start {
                ss += bk[(i, j)] * bk[(i, j)];
            }
        }
        start = end;
    }
    (c, ss)
}

/// A lower bound of λ_min of the symmetric r × r matrix whose lower triangle `at(i, j)` (i ≥ j)
/// returns, if it exceeds `tau`: from a Cholesky of it − c·I with c = τ + 2·γ_{r+1}·tr
/// (Rump's verification of positive definiteness; item 1 of [`super::wide`]). None if the
/// Cholesky fails or the bound does not exceed `tau`.
pub(super) fn lambda_min_lower_by(
    r: usize,
    at: impl Fn(usize, usize) -> f64,
    tau: f64,
) -> Option<f64> {
    let u = f64::EPSILON / 2.0;
    let gamma = (r + 1) as f64 * u / (1.0 - (r + 1) as f64 * u);
    let trace: f64 = (0..r).map(|i| at(i, i)).sum();
    let c = tau + 2.0 * gamma * trace;
    let mut a = Mat::<f64>::from_fn(r, r, |i, j| if i >= j { at(i, j) } else { 0.0 });
    let mut shifted_max = 0.0f64;
    for i in 0..r {
        a[(i, i)] -= c;
        shifted_max = shifted_max.max(a[(i, i)].abs());
    }
    let mut mem = MemBuffer::new(llt::cholesky_in_place_scratch::<f64>(
        r,
        factor_par(),
        Default::default(),
    ));
    llt::cholesky_in_place(
        a.as_mut(),
        Default::default(),
        factor_par(),
        MemStack::new(&mut mem),
        Default::default(),
    )
    .ok()?;
    let lambda = c - gamma * lower_squares(a.as_ref()) - u * shifted_max;
    (lambda > tau).then_some(lambda)
}

/// Σ of the squares of the lower triangle (diagonal included).
pub(super) fn lower_squares(l: MatRef<'_, f64>) -> f64 {
    let mut ss = 0.0;
    for j in 0..l.ncols() {
        for i in j..l.nrows() {
            ss += l[(i, j)] * l[(i, j)];
        }
    }
    ss
}

#[cfg(test)]
mod factor_par_tests {
    use super::*;

    /// The claim of [`factor_par`]: faer's Cholesky, triangular inverse and triangular product in
    /// two fixed parts give the sequential bits, in pools of 1, 2 and 3 threads.
    #[test]
    fn factorisations_in_two_parts_are_the_sequential_ones_bit_for_bit() {
        let n = 700;
        let mut s = 7u64;
        let b = Mat::<f64>::from_fn(n, n + 20, |_, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 40) % 11) as f64
        });
        let full = &b * b.transpose();
        let a = Mat::from_fn(n, n, |i, j| if i >= j { full[(i, j)] } else { 0.0 });
        let run = |par: Par| -> Vec<u64> {
            let mut l = a.clone();
            let mut mem = MemBuffer::new(llt::cholesky_in_place_scratch::<f64>(
                n,
                par,
                Default::default(),
            ));
            llt::cholesky_in_place(
                l.as_mut(),
                Default::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .unwrap();
            let mut inv = Mat::<f64>::zeros(n, n);
            faer::linalg::triangular_inverse::invert_lower_triangular(
                inv.as_mut(),
                l.as_ref(),
                par,
            );
            let mut p = Mat::<f64>::zeros(n, n);
            tri_matmul(
                p.as_mut(),
                BlockStructure::TriangularLower,
                Accum::Replace,
                inv.as_ref(),
                BlockStructure::TriangularLower,
                l.as_ref(),
                BlockStructure::TriangularLower,
                1.0,
                par,
            );
            (0..n)
                .flat_map(|j| (j..n).flat_map(move |i| [i, j]))
                .collect::<Vec<_>>()
                .chunks(2)
                .flat_map(|ij| {
                    let (i, j) = (ij[0], ij[1]);
                    [
                        l[(i, j)].to_bits(),
                        inv[(i, j)].to_bits(),
                        p[(i, j)].to_bits(),
                    ]
                })
                .collect()
        };
        let sequential = run(Par::Seq);
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            assert!(
                pool.install(|| run(factor_par())) == sequential,
                "{threads} threads"
            );
        }
    }
}
