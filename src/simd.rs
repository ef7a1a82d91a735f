//! Run-time choice of the instruction set for the hot loops, without `target-cpu=native`.
//!
//! The binary is built for plain x86-64 (SSE2), so a loop the compiler vectorises gets two f64
//! lanes. [`simd_variants!`] compiles one `#[inline(always)]` generic body three times — as is,
//! with AVX2 and with the given AVX-512 subsets — and defines a function that picks the widest the
//! CPU has. Rust never contracts a·b + c into an FMA and the vectoriser reorders no floating-point
//! sum, so the three give the same bits; each user has a unit test that runs every variant the CPU
//! has and compares them.

/// `simd_variants!(fn name(args) -> ret = generic; portable p, avx2 a2, avx512 a5 ["f", ...]);`
/// defines `p`, `a2` and `a5` (the generic body compiled for the baseline, AVX2 and the listed
/// AVX-512 subsets) and `name`, which calls the widest of them this CPU supports. The features are
/// token trees, not `literal`s, so that `is_x86_feature_detected!` still sees string literals.
macro_rules! simd_variants {
    (
        $(#[$doc:meta])*
        fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? = $generic:ident;
        portable $portable:ident, avx2 $avx2:ident, avx512 $avx512:ident [$($feature:tt),+]
    ) => {
        fn $portable($($arg: $ty),*) $(-> $ret)? {
            $generic($($arg),*)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx2($($arg: $ty),*) $(-> $ret)? {
            $generic($($arg),*)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature($(enable = $feature),+)]
        fn $avx512($($arg: $ty),*) $(-> $ret)? {
            $generic($($arg),*)
        }

        $(#[$doc])*
        fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                if $(std::arch::is_x86_feature_detected!($feature))&&+ {
                    // SAFETY: the CPU supports these AVX-512 subsets (checked on the line above).
                    return unsafe { $avx512($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2 (checked on the line above).
                    return unsafe { $avx2($($arg),*) };
                }
            }
            $portable($($arg),*)
        }
    };
}

pub(crate) use simd_variants;

/// Calls `set(i)` for every i with `flags[i] != 0`, in increasing order, testing eight flags per
/// step (at biological rates most words are zero). The simulators' update loops write flags
/// instead of pushing ids, which keeps them free of data-dependent stores, so they vectorise.
#[inline(always)]
pub(crate) fn for_each_set_flag(flags: &[u8], mut set: impl FnMut(usize)) {
    for (word_index, word) in flags.chunks(8).enumerate() {
        let mut bytes = [0u8; 8];
        bytes[..word.len()].copy_from_slice(word);
        let mut bits = u64::from_le_bytes(bytes);
        while bits != 0 {
            let j = bits.trailing_zeros() as usize / 8;
            set(word_index * 8 + j);
            bits &= !(0xffu64 << (8 * j));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_flags_come_in_order_across_words_and_a_short_tail() {
        let mut flags = vec![0u8; 21];
        for i in [0, 7, 8, 9, 15, 16, 20] {
            flags[i] = 1;
        }
        let mut seen = Vec::new();
        for_each_set_flag(&flags, |i| seen.push(i));
        assert_eq!(seen, [0, 7, 8, 9, 15, 16, 20]);
        for_each_set_flag(&[0; 13], |_| panic!("no flag is set"));
    }
}
