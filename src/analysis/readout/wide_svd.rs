//! The fallback of the wide least squares ([`super::wide`]) when both its certificates fail
//! (the Gram's and the preconditioned one of [`super::wide_cond`]: rank deficiency that is not
//! exact, or a singular value near or below numpy's cutoff): numpy's own algorithm in
//! substance, an SVD of the design, without ever holding the wide design.
//!
//! X̃ᵀ (columns × distinct rows, weighted as in [`super::counts`]) is reduced to an m × m R with
//! X̃ᵀ = Q·R by a tall-skinny QR (TSQR): the design columns are split into leaves of at least
//! [`LEAF_ROWS`]·m rows of X̃ᵀ (one leaf when there are fewer than 2·LEAF_ROWS·m), each leaf is
//! factored (faer's Householder QR, sequential) to its R, and pairs of R's are stacked and
//! factored again up a binary tree whose shape depends only on the number of leaves; the two
//! halves of every node run in parallel (rayon join), so R is the same for any thread count.
//! Each R is the first m rows of Qᵀ·stack. When faer skipped a column as dependent (rank < m),
//! Qᵀ·stack has rounding-level entries below row m, which are dropped: a backward error of
//! rounding size, like the QR's own. Then X̃ = Rᵀ·Qᵀ, so X̃ has R's singular values and, as
//! left singular vectors, R's right ones V: the fitted values are V_r·V_rᵀ·Ỹ with numpy's cutoff
//! s_i > rcond·s_max.
//!
//! Cost: about 2·m² flops per design column in the leaves and 2·m³ per merge (≈ 1.5 min at
//! m = 5000 and 57,601 columns on one core, about half that on two), m³-scale for the SVD of R
//! (together 103 s and 131 s on the two real side-120 designs, m = 5000 and p ≈ 5,700–5,950,
//! one leaf each, which the preconditioned certificate now takes instead; docs/benchmarks.md);
//! memory ≈ 2·2·LEAF_ROWS·m² f64 per leaf factored at once. It runs only when neither
//! certificate can decide numpy's cutoff.

use anyhow::Result;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::householder;

use faer::{Conj, Mat, MatRef, Par};

use super::counts::CountRows;
use super::lstsq::Qr;
use crate::stats::linalg::thin_svd;

/// Design columns per leaf of the QR tree, at least, in multiples of m.
const LEAF_ROWS: usize = 2;

/// The projection of the grouped targets `ytilde` (m × T) on the kept left singular vectors of
/// X̃, and the number kept.
pub fn svd_projection(
    rows: &CountRows<'_>,
    ytilde: MatRef<'_, f64>,
    rcond: f64,
) -> Result<(Mat<f64>, usize)> {
    let m = rows.distinct_rows();
    let columns = rows.kept.len() + 1;
    // Leaves of at least LEAF_ROWS·m design columns (all of them when there are fewer than
    // 2·LEAF_ROWS·m), so every stack factored is tall.
    let leaves = (columns / (LEAF_ROWS * m)).max(1);
    let bounds: Vec<usize> = (0..=leaves).map(|i| i * columns / leaves).collect();
    let r = tree_r(rows, &bounds);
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

/// R of the design columns `bounds[0]..bounds[last]`: the leaves `bounds[i]..bounds[i + 1]`
/// factored alone, then pairs of R's stacked and factored up a binary tree whose shape depends
/// only on the number of leaves. The two halves are independent and run in parallel (rayon
/// join); each factorisation is sequential, so R does not depend on the thread count.
fn tree_r(rows: &CountRows<'_>, bounds: &[usize]) -> Mat<f64> {
    let m = rows.distinct_rows();
    if bounds.len() == 2 {
        return leaf_r(rows, bounds[0], bounds[1]);
    }
    let mid = (bounds.len() - 1) / 2;
    let (top, bottom) = rayon::join(
        || tree_r(rows, &bounds[..=mid]),
        || tree_r(rows, &bounds[mid..]),
    );
    let mut stack = Mat::<f64>::zeros(2 * m, m);
    stack.as_mut().subrows_mut(0, m).copy_from(top.as_ref());
    stack.as_mut().subrows_mut(m, m).copy_from(bottom.as_ref());
    drop((top, bottom));
    reduce_stack(stack, m)
}

/// R of the design columns `c0..c1` of X̃ᵀ (column 0 the intercept), at least m of them.
fn leaf_r(rows: &CountRows<'_>, c0: usize, c1: usize) -> Mat<f64> {
    let m = rows.distinct_rows();
    let b = rows.binned.bin_steps as f64;
    let weight: Vec<f64> = (0..m).map(|g| (rows.group_size(g) as f64).sqrt()).collect();
    let mut counts = vec![0u16; m];
    let mut stack = Mat::<f64>::zeros(c1 - c0, m);
    for c in c0..c1 {
        let row = c - c0;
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
    reduce_stack(stack, m)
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
