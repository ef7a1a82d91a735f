//! Stable LSD radix sort of packed integer keys by a bit field, for the rows of the synapse CSRs.
//!
//! A CSR build sorts thousands of short rows (a few hundred synapses each) by target. A radix sort
//! on just the target bits does two passes of a counting sort per row, in cache, which is several
//! times faster than a comparison sort of the whole key; being stable, it keeps ties in input order.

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

    fn tmp_u32() -> Vec<u32> {
        Vec::new()
    }
}
