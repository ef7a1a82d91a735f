//! Building blocks of the synapse CSRs (Loihi and NEST): edges grouped by source in parallel, and a
//! stable radix sort for the rows.
//!
//! Grouping is a counting sort: rows are counted per source in parallel chunks, then each worker
//! owns a range of sources (about the same number of edges each), scans every row and places the
//! rows of its sources, in input order. The result does not depend on the number of workers.
//!
//! A CSR build then sorts thousands of short rows (a few hundred synapses each) by target. A radix
//! sort on just the target bits does two passes of a counting sort per row, in cache, which is
//! several times faster than a comparison sort of the whole key; being stable, it keeps ties in
//! input order.

use rayon::prelude::*;

/// Rows per parallel work item of the column checks and the counting pass.
const CHUNK: usize = 1 << 16;

/// The bits a packed key needs for values up to `max_value` (0 for 0).
pub(crate) fn bits_for(max_value: u64) -> u32 {
    u64::BITS - max_value.leading_zeros()
}

/// Whether every id is below `n` (a vectorised maximum per chunk, chunks in parallel).
pub(crate) fn all_below(ids: &[u32], n: usize) -> bool {
    ids.par_chunks(CHUNK)
        .all(|c| c.iter().copied().max().is_none_or(|x| (x as usize) < n))
}

/// Whether every value is finite.
pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.par_chunks(CHUNK)
        .all(|c| c.iter().fold(true, |ok, x| ok & x.is_finite()))
}

/// Whether every value has the bits of the first.
pub(crate) fn all_same_bits(v: &[f64]) -> bool {
    let Some(first) = v.first().map(|x| x.to_bits()) else {
        return true;
    };
    v.par_chunks(CHUNK)
        .all(|c| c.iter().fold(true, |same, x| same & (x.to_bits() == first)))
}

/// Edge offsets by source (`offsets[s]..offsets[s + 1]`, length n + 1), counted in parallel row
/// chunks. Every `source(row)` must be below `n`. `observe` sees every row of a chunk with that
/// chunk's state (made by `new_state`); the states come back in row order, for per-source checks
/// in the same pass.
pub(crate) fn count_by_source<S: Send>(
    n: usize,
    m: usize,
    source: &(impl Fn(usize) -> u32 + Sync),
    new_state: impl Fn() -> S + Sync,
    observe: impl Fn(&mut S, usize, usize) + Sync,
) -> (Vec<usize>, Vec<S>) {
    let chunk = m.div_ceil(rayon::current_num_threads().max(1)).max(CHUNK);
    let parts: Vec<(Vec<u32>, S)> = (0..m.div_ceil(chunk))
        .into_par_iter()
        .map(|c| {
            let mut counts = vec![0u32; n];
            let mut state = new_state();
            for row in c * chunk..((c + 1) * chunk).min(m) {
                let s = source(row) as usize;
                counts[s] += 1;
                observe(&mut state, row, s);
            }
            (counts, state)
        })
        .collect();
    let mut offsets = vec![0usize; n + 1];
    for (counts, _) in &parts {
        for (o, &c) in offsets[1..].iter_mut().zip(counts) {
            *o += c as usize;
        }
    }
    for s in 0..n {
        offsets[s + 1] += offsets[s];
    }
    (offsets, parts.into_iter().map(|(_, s)| s).collect())
}

/// Source ranges `lo..hi` with about the same number of edges each, one per worker thread.
pub(crate) fn source_pieces(offsets: &[usize]) -> Vec<(usize, usize)> {
    let n = offsets.len() - 1;
    let m = offsets[n];
    let workers = rayon::current_num_threads().max(1);
    let mut pieces = Vec::with_capacity(workers);
    let mut lo = 0;
    for w in 1..=workers {
        let goal = m * w / workers;
        let hi = if w == workers {
            n
        } else {
            offsets.partition_point(|&o| o < goal).clamp(lo, n)
        };
        if hi > lo {
            pieces.push((lo, hi));
        }
        lo = hi;
    }
    pieces
}

/// Splits `v` into the consecutive slices of `pieces` (edge ranges `offsets[lo]..offsets[hi]`),
/// each `scale` elements per edge (0: empty slices).
pub(crate) fn split_by_pieces<'a, T>(
    mut v: &'a mut [T],
    offsets: &[usize],
    pieces: &[(usize, usize)],
    scale: usize,
) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(pieces.len());
    for &(lo, hi) in pieces {
        let (head, rest) = std::mem::take(&mut v).split_at_mut((offsets[hi] - offsets[lo]) * scale);
        out.push(head);
        v = rest;
    }
    out
}

/// For rows already in source order (sources non-decreasing), the edge offsets by source as
/// [`count_by_source`] would count them, found by binary search; `None` otherwise. Every
/// `source(row)` must be below `n`.
pub(crate) fn offsets_if_in_source_order(
    n: usize,
    m: usize,
    source: &(impl Fn(usize) -> u32 + Sync),
) -> Option<Vec<usize>> {
    if !in_source_order(m, source) {
        return None;
    }
    let first_row_of = |s: usize| {
        let (mut lo, mut hi) = (0, m);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if (source(mid) as usize) < s {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    };
    Some((0..=n).map(first_row_of).collect())
}

/// Whether the rows are already grouped by source (sources non-decreasing), checked in parallel
/// chunks that overlap by one row.
pub(crate) fn in_source_order(m: usize, source: &(impl Fn(usize) -> u32 + Sync)) -> bool {
    (0..m.div_ceil(CHUNK)).into_par_iter().all(|c| {
        let (lo, hi) = (c * CHUNK, ((c + 1) * CHUNK + 1).min(m));
        (lo + 1..hi).all(|row| source(row - 1) <= source(row))
    })
}

/// The rows grouped by source: `keys[offsets[s]..offsets[s + 1]]` are `key(row, pos)` for source
/// s's rows in input order, `pos` counting them from 0. Each piece of `pieces` is filled by one
/// worker that scans all rows — unless the rows already come in source order (`in_order`, from
/// [`in_source_order`]: edge lists written source by source usually do), where row i simply goes
/// to place i.
pub(crate) fn group_by_source<K: Copy + Default + Send + Sync>(
    offsets: &[usize],
    pieces: &[(usize, usize)],
    in_order: bool,
    source: &(impl Fn(usize) -> u32 + Sync),
    key: &(impl Fn(usize, usize) -> K + Sync),
) -> Vec<K> {
    let m = offsets[offsets.len() - 1];
    debug_assert!(!in_order || in_source_order(m, source));
    if in_order {
        return (0..m)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|row| key(row, row - offsets[source(row) as usize]))
            .collect();
    }
    let mut keys = vec![K::default(); m];
    let slices = split_by_pieces(&mut keys, offsets, pieces, 1);
    slices
        .into_par_iter()
        .zip(pieces.par_iter())
        .for_each(|(out, &(lo, hi))| {
            let base = offsets[lo];
            let mut fill: Vec<usize> = offsets[lo..hi].iter().map(|&o| o - base).collect();
            for row in 0..m {
                let s = source(row) as usize;
                if (lo..hi).contains(&s) {
                    let at = fill[s - lo];
                    fill[s - lo] += 1;
                    out[at] = key(row, at + base - offsets[s]);
                }
            }
        });
    keys
}

/// Asks the CPU to bring `data` into the cache, one request per 64-byte line. Delivery loops call
/// it for the next spike's synapse row while they add the current one's: the rows are the loads
/// that miss the cache. Only a hint: no value depends on it.
#[inline(always)]
pub(crate) fn prefetch_range<T>(data: &[T]) {
    #[cfg(target_arch = "x86_64")]
    {
        let per_line = (64 / std::mem::size_of::<T>().max(1)).max(1);
        for line in data.chunks(per_line) {
            // SAFETY: prefetching is only a hint; the address is inside `data`.
            unsafe {
                std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                    line.as_ptr() as *const i8
                )
            };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = data;
}

/// An unsigned key whose bits `shift..shift + width` can be extracted.
pub(crate) trait RadixKey: Copy + Default {
    fn digit(self, shift: u32, mask: u32) -> usize;
}

macro_rules! radix_key {
    ($($t:ty),*) => {$(
        impl RadixKey for $t {
            #[inline(always)]
            fn digit(self, shift: u32, mask: u32) -> usize {
                ((self >> shift) as u32 & mask) as usize
            }
        }
    )*};
}
radix_key!(u32, u64, u128);

/// Widest digit per pass (2^11 counters stay in L1).
const MAX_DIGIT_BITS: u32 = 11;

/// Sorts `keys` by bits `shift..shift + bits` (as an unsigned number), stably; `tmp` is scratch
/// space, grown as needed.
pub(crate) fn sort_by_bits<K: RadixKey>(keys: &mut [K], tmp: &mut Vec<K>, shift: u32, bits: u32) {
    if keys.len() < 2 || bits == 0 {
        return;
    }
    if tmp.len() < keys.len() {
        tmp.resize(keys.len(), K::default());
    }
    let passes = bits.div_ceil(MAX_DIGIT_BITS);
    let width = bits.div_ceil(passes);
    let mut counts = [0u32; (1 << MAX_DIGIT_BITS) + 1];
    let (mut lo, end) = (shift, shift + bits);
    let mut in_keys = true;
    while lo < end {
        let w = width.min(end - lo);
        let mask = (1u32 << w) - 1;
        let buckets = 1usize << w;
        let (src, dst): (&[K], &mut [K]) = if in_keys {
            (keys, &mut tmp[..keys.len()])
        } else {
            (&tmp[..keys.len()], keys)
        };
        counts[..=buckets].fill(0);
        for &k in src {
            counts[k.digit(lo, mask) + 1] += 1;
        }
        for b in 0..buckets {
            counts[b + 1] += counts[b];
        }
        for &k in src {
            let slot = &mut counts[k.digit(lo, mask)];
            dst[*slot as usize] = k;
            *slot += 1;
        }
        in_keys = !in_keys;
        lo += w;
    }
    if !in_keys {
        keys.copy_from_slice(&tmp[..keys.len()]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorts_by_the_field_and_keeps_ties_in_order() {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut tmp = Vec::new();
        for (len, bits) in [(0, 5), (1, 5), (300, 5), (1000, 13), (5000, 23), (777, 32)] {
            // Field in bits 7.. ; the low 7 bits number the input order within ties.
            let keys: Vec<u64> = (0..len)
                .map(|i| ((next() % (1u64 << bits)) << 7) | (i as u64 % 128))
                .collect();
            let mut expected = keys.clone();
            expected.sort_by_key(|k| k >> 7); // stable
            let mut got = keys.clone();
            sort_by_bits(&mut got, &mut tmp, 7, bits);
            assert_eq!(got, expected, "len {len}, bits {bits}");
            let mut narrow: Vec<u32> = keys.iter().map(|&k| k as u32).collect();
            if bits + 7 <= 32 {
                sort_by_bits(&mut narrow, &mut tmp_u32(), 7, bits);
                assert!(narrow.iter().zip(&expected).all(|(&a, &b)| a as u64 == b));
            }
        }
    }

    #[test]
    fn grouping_keeps_input_order_within_a_source_whether_or_not_rows_come_sorted() {
        let n = 7usize;
        for sorted in [false, true] {
            // Longer than a chunk, so the in-order check crosses chunk boundaries.
            let m = 3 * CHUNK + 5;
            let mut sources: Vec<u32> = (0..m).map(|i| ((i * 2654435761) % n) as u32).collect();
            if sorted {
                sources.sort();
            }
            let (offsets, _) = count_by_source(n, m, &|row| sources[row], || (), |_, _, _| {});
            if sorted {
                let found = offsets_if_in_source_order(n, m, &|row| sources[row]);
                assert_eq!(found.as_ref(), Some(&offsets));
            }
            let pieces = source_pieces(&offsets);
            let in_order = in_source_order(m, &|row| sources[row]);
            assert_eq!(in_order, sorted);
            let got = group_by_source(
                &offsets,
                &pieces,
                in_order,
                &|row| sources[row],
                &|row, pos| (row as u64) << 32 | pos as u64,
            );
            let mut expected = Vec::new();
            for s in 0..n as u32 {
                let rows = (0..m).filter(|&r| sources[r] == s);
                expected.extend(
                    rows.enumerate()
                        .map(|(pos, r)| (r as u64) << 32 | pos as u64),
                );
            }
            assert_eq!(got, expected, "sorted input: {sorted}");
        }
        // Sources with no rows (1, 3, 4, 6) get empty ranges.
        let sources: Vec<u32> = vec![0, 0, 2, 2, 2, 5];
        let counted = count_by_source(7, 6, &|row| sources[row], || (), |_, _, _| {}).0;
        assert_eq!(
            offsets_if_in_source_order(7, 6, &|row| sources[row]),
            Some(counted)
        );
        assert_eq!(
            offsets_if_in_source_order(7, 3, &|row| [1, 0, 2][row]),
            None
        );
        // One row out of order right after a chunk boundary is noticed.
        let mut sources = vec![1u32; CHUNK + 2];
        sources[CHUNK] = 0;
        assert!(!in_source_order(sources.len(), &|row| sources[row]));
        assert!(in_source_order(CHUNK + 2, &|_| 3));
    }

    fn tmp_u32() -> Vec<u32> {
        Vec::new()
    }
}
