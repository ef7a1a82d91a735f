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
//! of 4 + 4 packed rows, by AVX-512 VNNI (`vpdpbusd`: 64 byte products summed into 16 i32
//! lanes per instruction), AVX2 (bytes widened to i16, `vpmaddwd`) or plain loops, picked at
//! run time. Counts above 255 (bins of more than 255 steps) take a plain i64 loop instead.

use anyhow::{bail, Result};
use faer::{MatMut, MatRef};
use rayon::prelude::*;

use super::counts::CountRows;

/// Kept columns per panel: a packed row is 2 KB, a 4 + 4-row tile reads 16 KB (L1), its 16
/// horizontal sums are amortised over 512 vector products, and a panel's dot products
/// (≤ 2048 · 255²) fit in i32.
const PANEL: usize = 2048;
/// Rows of the panel one pass over the output tiles reads (256 KB: L2).
const ROW_BLOCK: usize = 128;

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
/// included), every entry an exact integer: its lower triangle, which is what the Cholesky
/// reads (the entries above the diagonal hold b² or parts of sums). Errors if an entry could
/// reach 2⁵³.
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
    Ok(gram)
}

/// Adds C·Cᵀ (lower triangle) to `gram` panel by panel.
fn packed_products(rows: &CountRows<'_>, gram: &mut Square) {
    let m = rows.distinct_rows();
    let kernel = Kernel::detect(rows.binned.max_count() <= 127);
    let m4 = m.div_ceil(4) * 4;
    let k = rows.kept.len();
    // The panel starts on a cache line, so that no 64-byte load of a row straddles two (which
    // costs twice the L1 traffic).
    let mut storage = vec![0u8; m4 * PANEL + 64];
    let offset = storage.as_ptr().align_offset(64);
    let panel = &mut storage[offset..offset + m4 * PANEL];
    for c0 in (0..k).step_by(PANEL) {
        let width = PANEL.min(k - c0);
        if width < PANEL {
            panel.fill(0);
        }
        // Blocks of 64 panel rows in parallel; within one, column by column (reading the
        // counts of consecutive bins, writing 64 rows that stay in L2).
        panel
            .par_chunks_mut(64 * PANEL)
            .enumerate()
            .for_each(|(block, rows_out)| {
                let g0 = 64 * block;
                let g1 = (g0 + 64).min(m);
                if g0 >= g1 {
                    return;
                }
                let mut column = [0u16; 64];
                for c in 0..width {
                    rows.group_counts_in(c0 + c, g0, &mut column[..g1 - g0]);
                    for (g, &v) in column[..g1 - g0].iter().enumerate() {
                        rows_out[g * PANEL + c] = v as u8;
                    }
                }
            });
        add_panel_products(panel, m, kernel, gram);
    }
}

/// gram[g, h] += Σ_c panel[g, c]·panel[h, c] for every tile on or below the diagonal. Row
/// blocks of the panel in turn (so that a block stays in L2); within one, the 4-column strips
/// of the output in parallel (each task writes only its own strip).
fn add_panel_products(panel: &[u8], m: usize, kernel: Kernel, gram: &mut Square) {
    let m4 = m.div_ceil(4) * 4;
    let row = |r: usize| &panel[r * PANEL..(r + 1) * PANEL];
    let stride = m;
    let data = &mut gram.data;
    for a0 in (0..m4).step_by(ROW_BLOCK) {
        let a1 = (a0 + ROW_BLOCK).min(m4);
        data.par_chunks_mut(4 * stride)
            .enumerate()
            .take(a1 / 4)
            .for_each(|(bq, strip)| {
                let b = 4 * bq;
                let b_rows = [row(b), row(b + 1), row(b + 2), row(b + 3)];
                for a in (a0.max(b)..a1).step_by(4) {
                    let t = kernel.tile([row(a), row(a + 1), row(a + 2), row(a + 3)], b_rows);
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

/// The tile kernel this CPU runs: AVX-512 VNNI (`vpdpbusd`, 64 byte products per instruction;
/// its second operand is signed, so only when every count is ≤ 127), AVX2 (bytes widened to i16,
/// `vpmaddwd`) or plain loops. All sum exactly in i32, so all agree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kernel {
    Vnni,
    Avx2,
    Portable,
}

impl Kernel {
    fn detect(small: bool) -> Kernel {
        #[cfg(target_arch = "x86_64")]
        {
            if small
                && std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512bw")
                && std::arch::is_x86_feature_detected!("avx512vnni")
            {
                return Kernel::Vnni;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Kernel::Avx2;
            }
        }
        let _ = small;
        Kernel::Portable
    }

    /// The 4 × 4 dot products of byte rows `a` with byte rows `b` (t[s][r] = a_r·b_s, every row
    /// [`PANEL`] long).
    #[inline]
    fn tile(self, a: [&[u8]; 4], b: [&[u8]; 4]) -> [[i32; 4]; 4] {
        assert!(a.iter().chain(&b).all(|r| r.len() == PANEL));
        match self {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `detect` saw the features (and counts ≤ 127); every row is PANEL long.
            Kernel::Vnni => unsafe { tile_vnni(a, b) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `detect` saw AVX2; every row is PANEL long.
            Kernel::Avx2 => unsafe { tile_avx2(a, b) },
            _ => tile_portable(a, b),
        }
    }
}

fn tile_portable(a: [&[u8]; 4], b: [&[u8]; 4]) -> [[i32; 4]; 4] {
    let mut t = [[0i32; 4]; 4];
    for (s, row) in t.iter_mut().enumerate() {
        for (r, v) in row.iter_mut().enumerate() {
            *v = a[r]
                .iter()
                .zip(b[s])
                .map(|(&x, &y)| i32::from(x) * i32::from(y))
                .sum();
        }
    }
    t
}

/// # Safety
/// The CPU must have AVX-512F, BW and VNNI, every row must be [`PANEL`] bytes long, and every
/// byte of `b` at most 127.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512bw,avx512vnni")]
unsafe fn tile_vnni(a: [&[u8]; 4], b: [&[u8]; 4]) -> [[i32; 4]; 4] {
    use std::arch::x86_64::*;
    let z = _mm512_setzero_si512();
    // One accumulator per output, as separate locals: with an array LLVM kept one in memory.
    let (mut c00, mut c01, mut c02, mut c03) = (z, z, z, z);
    let (mut c10, mut c11, mut c12, mut c13) = (z, z, z, z);
    let (mut c20, mut c21, mut c22, mut c23) = (z, z, z, z);
    let (mut c30, mut c31, mut c32, mut c33) = (z, z, z, z);
    let mut kk = 0;
    while kk < PANEL {
        // SAFETY: kk + 64 ≤ PANEL = every row's length.
        let load = |row: &[u8]| unsafe { _mm512_loadu_si512(row.as_ptr().add(kk).cast()) };
        let (a0, a1, a2, a3) = (load(a[0]), load(a[1]), load(a[2]), load(a[3]));
        let bv = load(b[0]);
        c00 = _mm512_dpbusd_epi32(c00, a0, bv);
        c01 = _mm512_dpbusd_epi32(c01, a1, bv);
        c02 = _mm512_dpbusd_epi32(c02, a2, bv);
        c03 = _mm512_dpbusd_epi32(c03, a3, bv);
        let bv = load(b[1]);
        c10 = _mm512_dpbusd_epi32(c10, a0, bv);
        c11 = _mm512_dpbusd_epi32(c11, a1, bv);
        c12 = _mm512_dpbusd_epi32(c12, a2, bv);
        c13 = _mm512_dpbusd_epi32(c13, a3, bv);
        let bv = load(b[2]);
        c20 = _mm512_dpbusd_epi32(c20, a0, bv);
        c21 = _mm512_dpbusd_epi32(c21, a1, bv);
        c22 = _mm512_dpbusd_epi32(c22, a2, bv);
        c23 = _mm512_dpbusd_epi32(c23, a3, bv);
        let bv = load(b[3]);
        c30 = _mm512_dpbusd_epi32(c30, a0, bv);
        c31 = _mm512_dpbusd_epi32(c31, a1, bv);
        c32 = _mm512_dpbusd_epi32(c32, a2, bv);
        c33 = _mm512_dpbusd_epi32(c33, a3, bv);
        kk += 64;
    }
    let sum = |v| _mm512_reduce_add_epi32(v);
    [
        [sum(c00), sum(c01), sum(c02), sum(c03)],
        [sum(c10), sum(c11), sum(c12), sum(c13)],
        [sum(c20), sum(c21), sum(c22), sum(c23)],
        [sum(c30), sum(c31), sum(c32), sum(c33)],
    ]
}

/// # Safety
/// The CPU must have AVX2 and every row must be [`PANEL`] bytes long.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn tile_avx2(a: [&[u8]; 4], b: [&[u8]; 4]) -> [[i32; 4]; 4] {
    use std::arch::x86_64::*;
    let mut t = [[0i32; 4]; 4];
    // Two 4 × 2 halves: 8 accumulators and 6 operands fit the 16 registers.
    for half in 0..2 {
        let mut acc = [[_mm256_setzero_si256(); 2]; 4];
        let mut kk = 0;
        while kk < PANEL {
            let mut av = [_mm256_setzero_si256(); 4];
            for (r, v) in av.iter_mut().enumerate() {
                // SAFETY: kk + 16 ≤ PANEL = the row's length.
                *v = _mm256_cvtepu8_epi16(unsafe { _mm_loadu_si128(a[r].as_ptr().add(kk).cast()) });
            }
            for h in 0..2 {
                // SAFETY: as above.
                let bv = _mm256_cvtepu8_epi16(unsafe {
                    _mm_loadu_si128(b[2 * half + h].as_ptr().add(kk).cast())
                });
                for r in 0..4 {
                    acc[r][h] = _mm256_add_epi32(acc[r][h], _mm256_madd_epi16(av[r], bv));
                }
            }
            kk += 16;
        }
        for r in 0..4 {
            for h in 0..2 {
                let mut lanes = [0i32; 8];
                // SAFETY: `lanes` is 32 bytes.
                unsafe { _mm256_storeu_si256(lanes.as_mut_ptr().cast(), acc[r][h]) };
                t[2 * half + h][r] = lanes.iter().sum();
            }
        }
    }
    t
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
            for g in h..m {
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

    /// M's lower triangle against b²·X·Xᵀ of the dense design's distinct rows, summed exactly
    /// in i128: shapes that leave partial tiles and panels, counts up to 255 and above.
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
            for h in 0..m {
                for g in h..m {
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

    /// Every kernel this CPU has gives the exact tile, for counts up to 127 and up to 255.
    #[test]
    fn tile_kernels_agree_on_every_instruction_set_this_cpu_has() {
        for modulus in [128usize, 256] {
            let rows: Vec<Vec<u8>> = (0..8)
                .map(|r| {
                    (0..PANEL)
                        .map(|c| ((r * 31 + c * 17) % modulus) as u8)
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
            let small = modulus == 128;
            assert_eq!(tile_portable(a, b), want);
            assert_eq!(Kernel::detect(small).tile(a, b), want);
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2 (checked on the line above).
                    assert_eq!(unsafe { tile_avx2(a, b) }, want);
                }
                if small
                    && std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512bw")
                    && std::arch::is_x86_feature_detected!("avx512vnni")
                {
                    // SAFETY: the CPU has the features (checked above), the bytes are ≤ 127.
                    assert_eq!(unsafe { tile_vnni(a, b) }, want);
                }
            }
        }
    }
}
