//! X·Xᵀ of a count design's distinct rows in exact integer arithmetic.
//!
//! With X = [1 | C/b] (b = bin_steps), row g·row h = 1 + (C·Cᵀ)_gh / b², so
//! M = b²·X·Xᵀ = b²·1·1ᵀ + C·Cᵀ is a matrix of integers. They are summed exactly (i32 within a
//! panel of columns, whose sums cannot overflow, then added into f64, which holds every integer
//! below 2⁵³ exactly), so M is exact whatever the order of the sums: the result does not depend
//! on the blocking, the instruction set or the thread count.
//!
//! The work is rows²·cols/2 multiply-adds of small integers. The counts of a panel of
//! [`PANEL`] kept columns are packed row-major as bytes; a 4 × 4 tile of M is 16 dot products
//! of 4 + 4 packed rows, widened to i16 and multiplied pairwise into i32 lanes (`pmaddwd`),
//! compiled for AVX-512BW and AVX2 and picked at run time. Counts above 255 (bins of more than
//! 255 steps) take a plain i64 loop instead.

use anyhow::{bail, Result};
use faer::{MatMut, MatRef};
use rayon::prelude::*;

use super::counts::CountRows;

/// Kept columns per panel: a packed row is 512 bytes, a 4 + 4-row tile reads 4 KB (L1), and a
/// panel's dot products (≤ 512 · 255² per lane) fit in i32.
const PANEL: usize = 512;
/// Rows of the panel one pass over the output tiles reads (128 KB at [`PANEL`] bytes: L2).
const ROW_BLOCK: usize = 256;
/// i32 lanes of one accumulator (a 512-bit register).
const LANES: usize = 16;

/// A symmetric m × m matrix, column-major without padding (so that strips of columns are
/// disjoint slices).
#[derive(Debug, Clone, PartialEq)]
pub struct Square {
    pub m: usize,
    pub data: Vec<f64>,
}

impl Square {
    pub fn as_ref(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.data, self.m, self.m)
    }

    pub fn as_mut(&mut self) -> MatMut<'_, f64> {
        MatMut::from_column_major_slice_mut(&mut self.data, self.m, self.m)
    }
}

/// M = b²·1·1ᵀ + C·Cᵀ over the distinct rows of `rows` (all kept columns, repeated ones
/// included), every entry an exact integer. Errors if an entry could reach 2⁵³.
pub fn row_gram(rows: &CountRows<'_>) -> Result<Square> {
    let m = rows.distinct_rows();
    let k = rows.kept.len();
    let b2 = (rows.binned.bin_steps as f64).powi(2);
    let max = f64::from(rows.binned.max_count());
    if b2 + max * max * k as f64 >= 2f64.powi(53) {
        bail!(
            "read-out Gram: {k} columns of counts up to {max} could exceed 2⁵³, beyond exact f64"
        );
    }
    let mut gram = Square {
        m,
        data: vec![b2; m * m],
    };
    if max <= 255.0 {
        packed_products(rows, &mut gram);
    } else {
        wide_count_products(rows, &mut gram);
    }
    // The tiles filled the upper triangle (and the diagonal tiles' lower parts): mirror it.
    for j in 0..m {
        for i in j + 1..m {
            gram.data[j * m + i] = gram.data[i * m + j];
        }
    }
    Ok(gram)
}

/// Adds C·Cᵀ (upper triangle at least) to `gram` panel by panel.
fn packed_products(rows: &CountRows<'_>, gram: &mut Square) {
    let m = rows.distinct_rows();
    let m4 = m.div_ceil(4) * 4;
    let k = rows.kept.len();
    let mut panel = vec![0u8; m4 * PANEL];
    let mut column = vec![0u16; m];
    for c0 in (0..k).step_by(PANEL) {
        let width = PANEL.min(k - c0);
        if width < PANEL {
            panel.fill(0);
        }
        for c in 0..width {
            rows.group_counts(c0 + c, &mut column);
            for (g, &v) in column.iter().enumerate() {
                panel[g * PANEL + c] = v as u8;
            }
        }
        add_panel_products(&panel, m, gram);
    }
}

/// gram[g, h] += Σ_c panel[g, c]·panel[h, c] for every tile on or above the diagonal. Row
/// blocks of the panel in turn; within one, the 4-column strips of the output in parallel
/// (each task writes only its own strip).
fn add_panel_products(panel: &[u8], m: usize, gram: &mut Square) {
    let m4 = m.div_ceil(4) * 4;
    let row = |r: usize| &panel[r * PANEL..(r + 1) * PANEL];
    let stride = m;
    let data = &mut gram.data;
    for a0 in (0..m4).step_by(ROW_BLOCK) {
        let a1 = (a0 + ROW_BLOCK).min(m4);
        data.par_chunks_mut(4 * stride)
            .enumerate()
            .skip(a0 / 4)
            .for_each(|(bq, strip)| {
                let b = 4 * bq;
                let b_rows = [row(b), row(b + 1), row(b + 2), row(b + 3)];
                for a in (a0..a1.min(b + 4)).step_by(4) {
                    let t = tile([row(a), row(a + 1), row(a + 2), row(a + 3)], b_rows);
                    for (s, t_col) in t.iter().enumerate() {
                        let Some(col) = strip.get_mut(s * stride..(s + 1) * stride) else {
                            continue;
                        };
                        for (r, &v) in t_col.iter().enumerate() {
                            if a + r < m {
                                col[a + r] += f64::from(v);
                            }
                        }
                    }
                }
            });
    }
}

/// The 4 × 4 dot products of rows `a` with rows `b` (t[s][r] = a_r·b_s), in i32 lanes: each
/// pair of adjacent bytes is widened and multiplied pairwise (the `pmaddwd` pattern).
#[inline(always)]
fn tile_generic(a: [&[u8]; 4], b: [&[u8]; 4]) -> [[i32; 4]; 4] {
    let mut acc = [[[0i32; LANES]; 4]; 4];
    for kk in (0..PANEL).step_by(2 * LANES) {
        let av: [&[u8]; 4] = std::array::from_fn(|r| &a[r][kk..kk + 2 * LANES]);
        let bv: [&[u8]; 4] = std::array::from_fn(|s| &b[s][kk..kk + 2 * LANES]);
        for s in 0..4 {
            for r in 0..4 {
                let acc = &mut acc[s][r];
                for l in 0..LANES {
                    let even = i32::from(av[r][2 * l] as i16) * i32::from(bv[s][2 * l] as i16);
                    let odd =
                        i32::from(av[r][2 * l + 1] as i16) * i32::from(bv[s][2 * l + 1] as i16);
                    acc[l] += even + odd;
                }
            }
        }
    }
    std::array::from_fn(|s| std::array::from_fn(|r| acc[s][r].iter().sum()))
}

crate::simd::simd_variants! {
    /// [`tile_generic`] for the widest instruction set this CPU has.
    fn tile(a: [&[u8]; 4], b: [&[u8]; 4]) -> [[i32; 4]; 4] = tile_generic;
    portable tile_portable, avx2 tile_avx2, avx512 tile_avx512 ["avx512f", "avx512bw"]
}

/// C·Cᵀ for counts above 255, in i64 (bins of more than 255 steps; not a hot path).
fn wide_count_products(rows: &CountRows<'_>, gram: &mut Square) {
    let m = rows.distinct_rows();
    let mut counts = vec![0u16; m];
    let mut columns: Vec<Vec<u16>> = Vec::new();
    for c0 in (0..rows.kept.len()).step_by(PANEL) {
        columns.clear();
        for c in c0..(c0 + PANEL).min(rows.kept.len()) {
            rows.group_counts(c, &mut counts);
            columns.push(counts.clone());
        }
        for h in 0..m {
            for g in 0..=h {
                let s: i64 = columns
                    .iter()
                    .map(|col| i64::from(col[g]) * i64::from(col[h]))
                    .sum();
                gram.data[h * m + g] += s as f64;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::counts::CountRows;
    use super::super::features::{design_matrix, Binned};
    use super::*;

    fn random_binned(
        trials: usize,
        neurons: usize,
        nb: usize,
        bin_steps: usize,
        seed: u64,
    ) -> Binned {
        let mut s = seed | 1;
        let counts = (0..trials * neurons * nb)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                let v = (s >> 20) as usize % (2 * bin_steps + 2);
                v.saturating_sub(bin_steps + 1) as u16
            })
            .collect();
        Binned::from_counts(trials, neurons, nb, bin_steps, counts).unwrap()
    }

    /// M against b²·X·Xᵀ of the dense design's distinct rows, summed exactly in i128: shapes
    /// that leave partial tiles and panels, counts up to 255 and above.
    #[test]
    fn the_gram_is_exact() {
        for (trials, neurons, nb, bin_steps) in
            [(3, 1100, 7, 10), (2, 600, 9, 255), (2, 70, 5, 300)]
        {
            let b = random_binned(trials, neurons, nb, bin_steps, 7 + neurons as u64);
            let t: Vec<usize> = (0..trials).collect();
            let rows = CountRows::new(&b, &t);
            let gram = row_gram(&rows).unwrap();
            let gram = gram.as_ref();
            let x = design_matrix(&b, &t);
            let m = rows.distinct_rows();
            let first: Vec<usize> = (0..m)
                .map(|g| (0..x.nrows()).find(|&i| rows.group_of(i) == g).unwrap())
                .collect();
            for g in 0..m {
                for h in 0..m {
                    let exact: i128 = (0..x.ncols())
                        .map(|j| {
                            let q = |i: usize| (x[(i, j)] * bin_steps as f64).round() as i128;
                            q(first[g]) * q(first[h])
                        })
                        .sum();
                    assert_eq!(
                        gram[(g, h)],
                        exact as f64,
                        "({g}, {h}) of {m}, bin_steps {bin_steps}"
                    );
                }
            }
        }
    }

    /// Every instruction set gives the same tile.
    #[test]
    fn tile_kernels_agree_on_every_instruction_set_this_cpu_has() {
        let rows: Vec<Vec<u8>> = (0..8)
            .map(|r| {
                (0..PANEL)
                    .map(|c| ((r * 31 + c * 17) % 256) as u8)
                    .collect()
            })
            .collect();
        let a = [&rows[0][..], &rows[1], &rows[2], &rows[3]];
        let b = [&rows[4][..], &rows[5], &rows[6], &rows[7]];
        let want: [[i32; 4]; 4] = std::array::from_fn(|s| {
            std::array::from_fn(|r| {
                a[r].iter()
                    .zip(b[s])
                    .map(|(&x, &y)| i32::from(x) * i32::from(y))
                    .sum()
            })
        });
        assert_eq!(tile_portable(a, b), want);
        assert_eq!(tile(a, b), want);
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked on the line above).
                assert_eq!(unsafe { tile_avx2(a, b) }, want);
            }
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512bw")
            {
                // SAFETY: the CPU supports AVX-512F and BW (checked on the lines above).
                assert_eq!(unsafe { tile_avx512(a, b) }, want);
            }
        }
    }
}
