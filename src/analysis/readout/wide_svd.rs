//! The fallback of the wide least squares ([`super::wide`]) when both its certificates fail
//! (the Gram's and the preconditioned one of [`super::wide_cond`]: rank deficiency that is not
//! exact, or a singular value near or below numpy's cutoff): numpy's own algorithm in
//! substance, an SVD of the design, without ever holding the wide design.
//!
//! X̃ᵀ (columns × distinct rows, weighted as in [`super::counts`]) is reduced to an m × m R with
//! X̃ᵀ = Q·R by a streamed ("tall-skinny") QR: R is stacked on the next [`BLOCK_ROWS`]·m rows of
//! X̃ᵀ and the stack factored (faer's Householder QR, sequential), the new R being the first m
//! rows of Qᵀ·stack. When faer skipped a column as dependent (rank < m), Qᵀ·stack has rounding-
//! level entries below row m, which are dropped: a backward error of rounding size, like the
//! QR's own. Then X̃ = Rᵀ·Qᵀ, so X̃ has R's singular values and, as left singular vectors, R's
//! right ones V: the fitted values are V_r·V_rᵀ·Ỹ with numpy's cutoff s_i > rcond·s_max.
//!
//! Cost: about 2.7·m² flops per design column (≈ 1.5 min at m = 5000 and 57,601 columns on one
//! core), m³-scale for the SVD of R (together 103 s and 131 s on the two real side-120 designs,
//! m = 5000 and p ≈ 5,700–5,950, that the preconditioned certificate now takes instead;
//! docs/benchmarks.md); memory ≈ 2·(BLOCK_ROWS + 1)·m² f64. It runs only when neither
//! certificate can decide numpy's cutoff.

use anyhow::Result;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::householder;

use faer::{Conj, Mat, MatRef, Par};

use super::counts::CountRows;
use super::lstsq::Qr;
use crate::stats::linalg::thin_svd;

/// Design columns per step, in multiples of m.
const BLOCK_ROWS: usize = 2;

/// The projection of the grouped targets `ytilde` (m × T) on the kept left singular vectors of
/// X̃, and the number kept.
pub fn svd_projection(
    rows: &CountRows<'_>,
    ytilde: MatRef<'_, f64>,
    rcond: f64,
) -> Result<(Mat<f64>, usize)> {
    let m = rows.distinct_rows();
    let b = rows.binned.bin_steps as f64;
    let weight: Vec<f64> = (0..m).map(|g| (rows.group_size(g) as f64).sqrt()).collect();
    let columns = rows.kept.len() + 1;
    let block = BLOCK_ROWS * m;
    let mut r = Mat::<f64>::zeros(m, m);
    let mut counts = vec![0u16; m];
    for c0 in (0..columns).step_by(block) {
        let c1 = (c0 + block).min(columns);
        let mut stack = Mat::<f64>::zeros(m + c1 - c0, m);
        stack.as_mut().subrows_mut(0, m).copy_from(r.as_ref());
        for c in c0..c1 {
            let row = m + c - c0;
            if c == 0 {
                // The intercept.
                for g in 0..m {
                    stack[(row, g)] = weight[g];
                }
                continue;
            }
            rows.group_counts(c - 1, &mut counts);
            for g in 0..m {
                stack[(row, g)] = weight[g] * (f64::from(counts[g]) / b);
            }
        }
        r = reduce_stack(stack, m);
    }
    let (_, s, v) = thin_svd(r.as_ref())?;
    let cutoff = rcond * s.first().copied().unwrap_or(0.0);
    let rank = s.iter().filter(|&&sv| sv > cutoff).count();
    let mut out = Mat::<f64>::zeros(m, ytilde.ncols());
    for t in 0..ytilde.ncols() {
        for c in 0..rank {
            let coef: f64 = (0..m).map(|g| v[(g, c)] * ytilde[(g, t)]).sum();
            for g in 0..m {
                out[(g, t)] += v[(g, c)] * coef;
            }
        }
    }
    Ok((out, rank))
}

/// The first m rows of Qᵀ·stack for the Householder QR stack = Q·R (module docs).
fn reduce_stack(stack: Mat<f64>, m: usize) -> Mat<f64> {
    let original = stack.clone();
    let (rows, cols) = stack.shape();
    let Qr {
        factors: a,
        h,
        rank: k,
    } = Qr::new(stack);
    let bs = h.nrows();
    if k == cols {
        // No column skipped: R is the upper triangle.
        return Mat::from_fn(m, m, |i, j| if i <= j { a[(i, j)] } else { 0.0 });
    }
    let mut z = original;
    let req = householder::apply_block_householder_sequence_transpose_on_the_left_in_place_scratch::<
        f64,
    >(rows, bs, z.ncols());
    let mut mem = MemBuffer::new(StackReq::any_of(&[req]));
    householder::apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj(
        a.as_ref().subcols(0, k),
        h.as_ref().subcols(0, k),
        Conj::No,
        z.as_mut(),
        Par::Seq,
        MemStack::new(&mut mem),
    );
    z.as_ref().subrows(0, m).to_owned()
}
