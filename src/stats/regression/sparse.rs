//! A design matrix without its zeros, column by column, in the order the elastic net sums a
//! column's dot products ([`super::batched`]), built either from a dense matrix or straight
//! from small integer codes (the read-out's bin means k/bin_steps), so that a design far wider
//! than tall never exists as a dense f64 matrix.
//!
//! Skipping a zero x_ik changes no bit of the coordinate descent (batched.rs explains why), and
//! the values are the dense design's values exactly: a code stands for `table[code]`, the same
//! f64 the dense design would hold. Coded, a non-zero takes 5 bytes (row, code) instead of 12.

use anyhow::{bail, Result};
use faer::{Mat, MatRef};
use rayon::prelude::*;

use super::coord_descent::{
    column, coordinate_descent, dot, ColumnSource, ElasticNetFit, ElasticNetOptions, Residual,
};

/// How the non-zero values are stored.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Values {
    /// The values themselves.
    Real(Vec<f64>),
    /// One byte per non-zero, standing for `table[code]`.
    Coded {
        codes: Vec<u8>,
        table: Box<[f64; 256]>,
    },
}

/// The non-zeros of X: for column k, `rows`/values `[segments[k][l]..segments[k][l + 1]]` are
/// the non-zeros of row class l (rows i < 4·⌊n/4⌋ with i mod 4 = l, increasing) for l = 0..4,
/// then (l = 4) those of the last n mod 4 rows. That is the order in which `dot` sums a dense
/// column, so sums over the non-zeros in this order are the dense sums, bit for bit.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseDesign {
    nrows: usize,
    pub(super) segments: Vec<[usize; 6]>,
    pub(super) rows: Vec<u32>,
    pub(super) values: Values,
    /// x_kᵀx_k of every column, equal to `dot` of the dense column.
    pub(super) xtx: Vec<f64>,
}

/// Appends the non-zeros of one dense column (as `is_zero` sees its entries) in segment order
/// and returns the segment bounds: [`write_column`] into room for the whole column, then the
/// unused room dropped.
fn push_column<T: Copy + Default>(
    col: &[T],
    is_zero: impl Fn(T) -> bool,
    rows: &mut Vec<u32>,
    stored: &mut Vec<T>,
) -> [usize; 6] {
    let start = rows.len();
    rows.resize(start + col.len(), 0);
    stored.resize(start + col.len(), T::default());
    let (seg, n) = write_column(col, is_zero, &mut rows[start..], &mut stored[start..]);
    rows.truncate(start + n);
    stored.truncate(start + n);
    seg.map(|e| start + e)
}

/// Writes the non-zeros of one dense column into `rows`/`stored` in segment order; returns
/// the segment bounds (relative to the slices) and how many were written.
fn write_column<T: Copy>(
    col: &[T],
    is_zero: impl Fn(T) -> bool,
    rows: &mut [u32],
    stored: &mut [T],
) -> ([usize; 6], usize) {
    let n = col.len();
    let body = n / 4 * 4;
    let mut seg = [0usize; 6];
    let mut at = 0;
    for (l, s) in seg.iter_mut().enumerate().take(5) {
        *s = at;
        let range = if l < 4 {
            (l..body).step_by(4)
        } else {
            (body..n).step_by(1)
        };
        for i in range {
            if !is_zero(col[i]) {
                rows[at] = i as u32;
                stored[at] = col[i];
                at += 1;
            }
        }
    }
    seg[5] = at;
    (seg, at)
}

/// x_kᵀx_k as `dot` sums the dense column: four row classes, then the tail (which
/// `Iterator::sum` starts at −0.0), combined as `(a0 + a1) + (a2 + a3) + tail`. The skipped
/// terms are +0.0 (0·0), which leave every partial sum as it was except a −0.0 tail, and a
/// −0.0 tail leaves the final sum as it was too. `seg` indexes `stored`.
fn squared_norm<T: Copy>(seg: &[usize; 6], stored: &[T], value: impl Fn(T) -> f64) -> f64 {
    let class = |l: usize| {
        stored[seg[l]..seg[l + 1]].iter().fold(0.0f64, |a, &s| {
            let v = value(s);
            a + v * v
        })
    };
    let tail: f64 = stored[seg[4]..seg[5]]
        .iter()
        .map(|&s| {
            let v = value(s);
            v * v
        })
        .sum();
    (class(0) + class(1)) + (class(2) + class(3)) + tail
}

impl SparseDesign {
    /// The non-zeros of a dense X (its columns need not be contiguous). Errors when X has more
    /// than 2³² rows.
    pub fn from_dense(x: MatRef<'_, f64>) -> Result<SparseDesign> {
        check_rows(x.nrows())?;
        let owned;
        let x = if x.row_stride() == 1 {
            x
        } else {
            owned = x.to_owned();
            owned.as_ref()
        };
        let mut segments = Vec::with_capacity(x.ncols());
        let (mut rows, mut values) = (Vec::new(), Vec::new());
        let mut xtx = Vec::with_capacity(x.ncols());
        for k in 0..x.ncols() {
            let col = column(x, k);
            segments.push(push_column(col, |v| v == 0.0, &mut rows, &mut values));
            xtx.push(dot(col, col));
        }
        Ok(SparseDesign {
            nrows: x.nrows(),
            segments,
            rows,
            values: Values::Real(values),
            xtx,
        })
    }

    /// The design whose column k is `table[code]` for the codes `fill(k, codes)` writes (all
    /// `nrows` of them, overwriting the buffer). A code whose value is 0.0 is a zero. Errors if
    /// the table has more than 256 entries or a non-finite one, or a code is outside it.
    ///
    /// Built in two passes over the columns, in parallel: count each column's non-zeros, then
    /// write every column into its own part of the exactly sized arrays (the result does not
    /// depend on the thread count).
    pub fn from_codes(
        nrows: usize,
        ncols: usize,
        table: &[f64],
        fill: impl Fn(usize, &mut [u8]) + Sync,
    ) -> Result<SparseDesign> {
        check_rows(nrows)?;
        if table.len() > 256 || table.iter().any(|v| !v.is_finite()) {
            bail!(
                "sparse design: the code table needs at most 256 finite values, got {} ({:?}…)",
                table.len(),
                &table[..table.len().min(4)]
            );
        }
        let mut full = Box::new([0.0f64; 256]);
        full[..table.len()].copy_from_slice(table);
        let zero: [bool; 256] = std::array::from_fn(|c| full[c] == 0.0);
        const CHUNK: usize = 256;
        let chunks = ncols.div_ceil(CHUNK);
        let columns = |c: usize| c * CHUNK..((c + 1) * CHUNK).min(ncols);
        // Pass 1: the non-zeros of every chunk of columns (or the first bad code).
        let nnz: Vec<Result<usize>> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let mut buf = vec![0u8; nrows];
                let mut count = 0;
                for k in columns(c) {
                    fill(k, &mut buf);
                    if let Some(&bad) = buf.iter().find(|&&v| usize::from(v) >= table.len()) {
                        bail!(
                            "sparse design: column {k} has code {bad}, the table has {} values",
                            table.len()
                        );
                    }
                    count += buf.iter().filter(|&&v| !zero[usize::from(v)]).count();
                }
                Ok(count)
            })
            .collect();
        let nnz: Vec<usize> = nnz.into_iter().collect::<Result<_>>()?;
        let total: usize = nnz.iter().sum();
        let (mut rows, mut codes) = (vec![0u32; total], vec![0u8; total]);
        // Pass 2: each chunk writes its columns into its own slices.
        let mut parts = Vec::with_capacity(chunks);
        let (mut rest_rows, mut rest_codes) = (&mut rows[..], &mut codes[..]);
        let mut start = 0;
        for &n in &nnz {
            let (r, rr) = rest_rows.split_at_mut(n);
            let (c, cr) = rest_codes.split_at_mut(n);
            parts.push((start, r, c));
            (rest_rows, rest_codes) = (rr, cr);
            start += n;
        }
        let built: Vec<(Vec<[usize; 6]>, Vec<f64>)> = parts
            .into_par_iter()
            .enumerate()
            .map(|(c, (start, rows, codes))| {
                let mut buf = vec![0u8; nrows];
                let (mut segments, mut xtx) = (Vec::new(), Vec::new());
                let mut at = 0;
                for k in columns(c) {
                    fill(k, &mut buf);
                    let (local, n) = write_column(
                        &buf,
                        |v| zero[usize::from(v)],
                        &mut rows[at..],
                        &mut codes[at..],
                    );
                    let sq = squared_norm(&local, &codes[at..at + n], |v| full[usize::from(v)]);
                    segments.push(local.map(|e| start + at + e));
                    xtx.push(sq);
                    at += n;
                }
                (segments, xtx)
            })
            .collect();
        let (mut segments, mut xtx) = (Vec::with_capacity(ncols), Vec::with_capacity(ncols));
        for (s, x) in built {
            segments.extend(s);
            xtx.extend(x);
        }
        Ok(SparseDesign {
            nrows,
            segments,
            rows,
            values: Values::Coded { codes, table: full },
            xtx,
        })
    }

    pub fn nrows(&self) -> usize {
        self.nrows
    }

    pub fn ncols(&self) -> usize {
        self.segments.len()
    }

    /// Stored non-zeros.
    pub fn nnz(&self) -> usize {
        self.rows.len()
    }

    /// Bytes held by the non-zeros and their index (what the sweeps stream).
    pub fn bytes(&self) -> usize {
        let per_value = match &self.values {
            Values::Real(_) => 8,
            Values::Coded { .. } => 1,
        };
        self.rows.len() * (4 + per_value) + self.segments.len() * 6 * 8
    }

    /// The value of non-zero number `e`.
    fn value(&self, e: usize) -> f64 {
        match &self.values {
            Values::Real(v) => v[e],
            Values::Coded { codes, table } => table[usize::from(codes[e])],
        }
    }

    /// Writes column k into `out` (length nrows), zeros included.
    pub fn densify_column(&self, k: usize, out: &mut [f64]) {
        out.fill(0.0);
        let seg = self.segments[k];
        for e in seg[0]..seg[5] {
            out[self.rows[e] as usize] = self.value(e);
        }
    }

    /// The dense matrix (for tests and for statsmodels' ridge, which is an SVD of X).
    pub fn to_dense(&self) -> Mat<f64> {
        let mut x = Mat::<f64>::zeros(self.nrows, self.ncols());
        let mut col = vec![0.0; self.nrows];
        for k in 0..self.ncols() {
            self.densify_column(k, &mut col);
            for (i, &v) in col.iter().enumerate() {
                x[(i, k)] = v;
            }
        }
        x
    }
}

fn check_rows(n: usize) -> Result<()> {
    if n > u32::MAX as usize {
        bail!("elastic net: more than 2³² rows");
    }
    Ok(())
}

/// A sparse design's column written out with its zeros, so the residual form does the dense
/// arithmetic.
impl ColumnSource for SparseDesign {
    fn column_of<'a>(&'a self, k: usize, scratch: &'a mut [f64]) -> &'a [f64] {
        self.densify_column(k, scratch);
        scratch
    }
}

/// [`elastic_net_residual`] on a sparse design: the same iterates, bit for bit (each column is
/// written out with its zeros before it is used, and x_kᵀx_k is the dense dot's). O(n) per
/// coordinate like the dense form; the batched path falls back to it for targets that meet a
/// non-finite value.
pub fn elastic_net_residual_sparse(
    x: &SparseDesign,
    y: &[f64],
    opts: &ElasticNetOptions,
) -> anyhow::Result<ElasticNetFit> {
    super::check_design_shape(x.nrows(), x.ncols(), y)?;
    opts.validate(x.ncols())?;
    let mut form = Residual::new(x, y, x.nrows());
    Ok(coordinate_descent(
        x.ncols(),
        x.nrows() as f64,
        &x.xtx,
        opts,
        &mut form,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A coded design and the dense one it stands for hold the same non-zeros in the same order
    /// and the same x_kᵀx_k, bit for bit — also with a tail of rows after the 4-row classes, an
    /// all-zero column and a column without a zero.
    #[test]
    fn a_coded_design_is_the_dense_design_without_its_zeros() {
        // 600 columns: three chunks of the parallel build.
        let (n, p) = (203, 600);
        let code = |i: usize, k: usize| -> u8 {
            match k {
                0 | 300 => 0,
                1 => 1 + (i % 10) as u8,
                _ => ((i * 7 + k * 13 + i * k) % 23).saturating_sub(12) as u8,
            }
        };
        let table: Vec<f64> = (0..=10).map(|c| c as f64 / 10.0).collect();
        let coded = SparseDesign::from_codes(n, p, &table, |k, buf| {
            for (i, b) in buf.iter_mut().enumerate() {
                *b = code(i, k);
            }
        })
        .unwrap();
        let dense = Mat::from_fn(n, p, |i, k| table[usize::from(code(i, k))]);
        let real = SparseDesign::from_dense(dense.as_ref()).unwrap();
        assert_eq!(
            (coded.segments.clone(), coded.rows.clone()),
            (real.segments.clone(), real.rows.clone())
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&coded.xtx), bits(&real.xtx));
        assert_eq!(coded.to_dense(), dense);
        assert!(
            coded.segments[0][5] == coded.segments[0][0],
            "column 0 is all zero"
        );
        assert!(coded.bytes() < real.bytes() / 2);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let sequential = one.install(|| {
            SparseDesign::from_codes(n, p, &table, |k, buf| {
                for (i, b) in buf.iter_mut().enumerate() {
                    *b = code(i, k);
                }
            })
        });
        assert_eq!(sequential.unwrap(), coded);
        let e = SparseDesign::from_codes(n, 1, &table, |_, buf| buf.fill(11)).unwrap_err();
        assert!(e.to_string().contains("code 11"), "{e}");
        assert!(SparseDesign::from_codes(n, 1, &[f64::NAN], |_, _| {}).is_err());
    }
}
