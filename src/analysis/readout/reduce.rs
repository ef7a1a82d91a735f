//! Exact reductions of a least-squares design that leave the minimum-norm fitted values X·β
//! unchanged, applied before the factorization in [`super::lstsq`]:
//!
//! * **zero columns** and **copies of an earlier column** add nothing to the column space, so the
//!   projection on it is the same without them;
//! * **repeated rows** (a silent trial is 200 rows that are all zero but the intercept) are merged:
//!   a group of c equal rows x_g with targets y_i contributes Σ(y_i − x_g·β)² =
//!   c·(ȳ_g − x_g·β)² + const, so the rows √c·x_g with targets √c·ȳ_g give the same minimisers,
//!   the same XᵀX (hence the same singular values and rcond cutoff) and the same Xᵀy (hence the
//!   same minimum-norm β). Each row's fitted value is its group's.
//!
//! A group of one row is scaled by √1 = 1 and its target is y itself, so a design without
//! repeated rows reaches the factorization exactly as it was.

use faer::{Mat, MatRef};
use std::borrow::Cow;
use std::collections::HashMap;

/// The distinct non-zero columns and the groups of equal rows of a design.
#[derive(Debug, Clone)]
pub struct Reduced {
    /// Non-zero columns of X that are not a copy of an earlier column, in order.
    pub columns: Vec<usize>,
    pub zero_columns: usize,
    /// Non-zero columns equal to an earlier one.
    pub duplicate_columns: usize,
    /// The group of every row of X; groups are numbered in order of their first row.
    row_group: Vec<usize>,
    /// First row of every group.
    group_first: Vec<usize>,
    /// Rows in every group.
    group_size: Vec<usize>,
}

/// A 64-bit multiply–xorshift hash step (exactness never depends on it: equal hashes are
/// confirmed by comparing the values).
fn mix(h: u64, v: f64) -> u64 {
    // +0.0 turns −0.0 into +0.0, so values that compare equal hash equal.
    let x = (h ^ (v + 0.0).to_bits()).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x ^ (x >> 29)
}

/// Column j of X as a slice (copied if X's columns are not contiguous).
fn column(x: MatRef<'_, f64>, j: usize) -> Cow<'_, [f64]> {
    match x.col(j).try_as_col_major() {
        Some(c) => Cow::Borrowed(c.as_slice()),
        None => Cow::Owned((0..x.nrows()).map(|i| x[(i, j)]).collect()),
    }
}

impl Reduced {
    pub fn of(x: MatRef<'_, f64>) -> Reduced {
        let (n, p) = x.shape();
        let mut columns = Vec::new();
        let mut zero_columns = 0;
        let mut by_hash: HashMap<u64, Vec<usize>> = HashMap::new();
        for j in 0..p {
            let col = column(x, j);
            if col.iter().all(|&v| v == 0.0) {
                zero_columns += 1;
                continue;
            }
            let seen = by_hash
                .entry(col.iter().fold(0, |h, &v| mix(h, v)))
                .or_default();
            if seen.iter().any(|&k| *column(x, k) == *col) {
                continue;
            }
            seen.push(j);
            columns.push(j);
        }
        let duplicate_columns = p - zero_columns - columns.len();

        // Rows: hash over the kept columns, group by hash, then confirm column by column; a row
        // that differs from its group's first row after all becomes a group of its own.
        let mut hashes = vec![0u64; n];
        for &j in &columns {
            for (h, &v) in hashes.iter_mut().zip(column(x, j).iter()) {
                *h = mix(*h, v);
            }
        }
        let mut first_of_hash: HashMap<u64, usize> = HashMap::new();
        let mut candidate: Vec<usize> = (0..n)
            .map(|i| *first_of_hash.entry(hashes[i]).or_insert(i))
            .collect();
        let mut repeated: Vec<usize> = (0..n).filter(|&i| candidate[i] != i).collect();
        for &j in &columns {
            let col = column(x, j);
            repeated.retain(|&i| {
                let same = col[i] == col[candidate[i]];
                if !same {
                    candidate[i] = i;
                }
                same
            });
        }
        let mut row_group = vec![0usize; n];
        let (mut group_first, mut group_size) = (Vec::new(), Vec::new());
        let mut group_of_first: HashMap<usize, usize> = HashMap::new();
        for i in 0..n {
            let g = *group_of_first.entry(candidate[i]).or_insert_with(|| {
                group_first.push(candidate[i]);
                group_size.push(0);
                group_first.len() - 1
            });
            row_group[i] = g;
            group_size[g] += 1;
        }
        Reduced {
            columns,
            zero_columns,
            duplicate_columns,
            row_group,
            group_first,
            group_size,
        }
    }

    pub fn distinct_rows(&self) -> usize {
        self.group_first.len()
    }

    /// Row g: √(rows in g) · (the first row of g, kept columns).
    pub fn design(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        let mut out = Mat::<f64>::zeros(self.distinct_rows(), self.columns.len());
        for c in 0..self.columns.len() {
            let dst = out
                .as_mut()
                .col_mut(c)
                .try_as_col_major_mut()
                .expect("owned matrices are column-major")
                .as_slice_mut();
            dst.copy_from_slice(&self.design_column(x, c));
        }
        out
    }

    /// The transpose of [`Reduced::design`] (row g of the design is column g).
    pub fn design_transposed(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        let mut out = Mat::<f64>::zeros(self.columns.len(), self.distinct_rows());
        for c in 0..self.columns.len() {
            for (g, v) in self.design_column(x, c).into_iter().enumerate() {
                out[(c, g)] = v;
            }
        }
        out
    }

    /// Column c of [`Reduced::design`].
    pub fn design_column(&self, x: MatRef<'_, f64>, c: usize) -> Vec<f64> {
        let col = column(x, self.columns[c]);
        if self.distinct_rows() == self.row_group.len() {
            return col.into_owned();
        }
        self.group_first
            .iter()
            .zip(&self.group_size)
            .map(|(&i, &size)| (size as f64).sqrt() * col[i])
            .collect()
    }

    /// Row g of [`Reduced::design`].
    pub fn design_row(&self, x: MatRef<'_, f64>, g: usize) -> Vec<f64> {
        let (scale, i) = ((self.group_size[g] as f64).sqrt(), self.group_first[g]);
        self.columns.iter().map(|&j| scale * x[(i, j)]).collect()
    }

    /// Row g: (Σ of the targets of the rows in g) / √(rows in g), i.e. √c·ȳ_g.
    pub fn targets(&self, ys: MatRef<'_, f64>) -> Mat<f64> {
        let mut sums = Mat::<f64>::zeros(self.distinct_rows(), ys.ncols());
        for t in 0..ys.ncols() {
            for (i, &g) in self.row_group.iter().enumerate() {
                sums[(g, t)] += ys[(i, t)];
            }
        }
        for t in 0..ys.ncols() {
            for (g, &c) in self.group_size.iter().enumerate() {
                sums[(g, t)] /= (c as f64).sqrt();
            }
        }
        sums
    }

    /// Fitted values of every row of X from those of the groups (value / √(rows in g)).
    pub fn expand(&self, grouped: MatRef<'_, f64>) -> Mat<f64> {
        Mat::from_fn(self.row_group.len(), grouped.ncols(), |i, t| {
            let g = self.row_group[i];
            grouped[(g, t)] / (self.group_size[g] as f64).sqrt()
        })
    }
}
