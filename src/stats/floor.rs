//! The smallest two-sided p-value a design can reach under the exact null distribution of a
//! rank test, whatever the data: a result that cannot be significant at a level below this
//! is a property of the sample sizes, not of the effect (docs/statistics.md §15).

use super::distributions::binom;

/// Wilcoxon signed-rank with `n_pairs` pairs: min(1, 2/2ⁿ), the two-sided exact p of n distinct
/// differences all of one sign (scipy: n = 3 gives 0.25). Zeros and ties only raise it (a zero
/// contributes no sign; tied ranks merge outcomes). scipy's `auto` is asymptotic above 50 pairs,
/// where the normal p can go lower. NaN for n = 0 (no test: scipy gives NaN for empty input).
pub fn min_p_wilcoxon(n_pairs: usize) -> f64 {
    if n_pairs == 0 {
        return f64::NAN;
    }
    // Beyond 1100 pairs 2/2ⁿ underflows to 0 anyway; the clamp keeps the exponent an i32.
    (2.0 / 2f64.powi(n_pairs.min(1100) as i32)).min(1.0)
}

/// Mann–Whitney U with samples of n1 and n2 values: min(1, 2/C(n1 + n2, n1)), the two-sided
/// exact p of completely separated samples (scipy: 3 vs 3 gives 0.1). scipy's `auto` uses the
/// exact distribution only when n1 ≤ 8 or n2 ≤ 8 and there are no ties; the
/// asymptotic p of larger designs can go lower. NaN when a sample is empty (scipy raises).
pub fn min_p_mannwhitney(n1: usize, n2: usize) -> f64 {
    if n1 == 0 || n2 == 0 {
        return f64::NAN;
    }
    (2.0 / binom((n1 + n2) as u64, n1 as u64)).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::{mannwhitney, wilcoxon::wilcoxon, Alternative};

    #[test]
    fn floors_are_the_p_of_complete_separation() {
        for n in 1..=20usize {
            let d: Vec<f64> = (1..=n).map(|i| i as f64).collect();
            let r = wilcoxon(&d, &vec![0.0; n], Alternative::TwoSided).unwrap();
            assert_eq!(r.pvalue, min_p_wilcoxon(n), "n = {n}");
        }
        assert_eq!(min_p_wilcoxon(3), 0.25);
        assert_eq!(min_p_wilcoxon(1), 1.0);
        assert!(min_p_wilcoxon(0).is_nan());
        for (n1, n2) in [(1, 1), (3, 3), (2, 7), (8, 8), (5, 12)] {
            let x: Vec<f64> = (0..n1).map(|i| i as f64).collect();
            let y: Vec<f64> = (0..n2).map(|i| 100.0 + i as f64).collect();
            let r = mannwhitney::mannwhitneyu(
                &x,
                &y,
                true,
                Alternative::TwoSided,
                mannwhitney::MwuMethod::Exact,
            )
            .unwrap();
            assert_eq!(r.pvalue, min_p_mannwhitney(n1, n2), "{n1} vs {n2}");
        }
        assert_eq!(min_p_mannwhitney(3, 3), 0.1);
        assert!(min_p_mannwhitney(0, 4).is_nan());
    }
}
