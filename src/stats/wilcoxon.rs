//! Wilcoxon signed-rank test: `scipy.stats.wilcoxon(x, y, zero_method='wilcox', correction=False,
//! alternative, method='auto')` of scipy 1.17 (docs/statistics.md §12).
//!
//! scipy's `auto` picks one of three computations from the differences d = x − y:
//! * `"exact"`: no ties among |d| and no zero difference, n ≤ 50. The null distribution of
//!   r⁺ is the subset-sum distribution of the ranks 1..n, every subset with probability 2⁻ⁿ.
//! * `"permutation"`: ties or zeros and n ≤ 13. scipy runs `permutation_test` over all 2ⁿ sign
//!   flips of d; here the same distribution is counted by a subset-sum over twice the average
//!   ranks (integers), which gives the identical rational p = count / 2ⁿ.
//! * `"asymptotic"`: n > 50, or ties or zeros with 13 < n ≤ 50. Normal approximation with tie
//!   correction and without continuity correction.

use super::{check_sample, distributions::ndtr, mannwhitney::average_ranks, Alternative};
use anyhow::bail;
use serde::Serialize;

/// Statistic, p-value and the computation `auto` chose: `"exact"`, `"permutation"` or
/// `"asymptotic"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WilcoxonResult {
    /// min(r⁺, r⁻) for `TwoSided`, r⁺ (the rank sum of the positive differences) otherwise, as
    /// scipy reports it.
    pub statistic: f64,
    pub pvalue: f64,
    pub method: &'static str,
}

/// Above this many pairs `auto` is asymptotic whatever the data (scipy's `_wilcoxon_iv`).
const EXACT_MAX_N: usize = 50;
/// Up to this many pairs, data with ties or zeros get the permutation test: 2¹³ = 8192 sign
/// flips are fewer than `permutation_test`'s default 9999 resamples, so scipy enumerates them
/// all and the p-value is deterministic.
const PERMUTATION_MAX_N: usize = 13;

/// Number of subsets of `weights` with each sum: `counts[s]` = #{S : Σ_{i∈S} w_i = s}. Every
/// subset is one assignment of signs (i ∈ S ⇔ d_i > 0), so `counts / 2^len` is the null
/// distribution of the weighted positive-rank sum. The total is 2^len ≤ 2^50 here, exact in u64.
fn subset_sum_counts(weights: &[u64]) -> Vec<u64> {
    let total: u64 = weights.iter().sum();
    let mut counts = vec![0u64; total as usize + 1];
    counts[0] = 1;
    let mut reach = 0usize;
    for &w in weights {
        let w = w as usize;
        // Descending, so counts[s − w] is still the count without this element.
        for s in (w..=reach + w).rev() {
            counts[s] += counts[s - w];
        }
        reach += w;
    }
    counts
}

/// count / 2^n as f64: exact, because count < 2^53 and dividing by a power of two only
/// changes the exponent. scipy's exact and permutation p-values are these same rationals (its
/// float sums of dyadic probabilities with denominator 2^n ≤ 2^50 never round).
fn dyadic(count: u64, n: usize) -> f64 {
    count as f64 / 2f64.powi(n as i32)
}

/// `scipy.stats.wilcoxon(x, y, zero_method='wilcox', correction=False, alternative,
/// method='auto')` on d = x − y (docs/statistics.md §12).
///
/// Zeros of d are dropped from the ranking (Wilcoxon's treatment) but still count in n for the
/// choice of method, and they send n ≤ 13 to the permutation test, as in scipy. Every difference
/// zero gives statistic 0 and p = 1 for n ≤ 13 (every sign flip gives r⁺ = 0), NaN for n > 13
/// (the asymptotic z is 0/0), as scipy.
///
/// Errors: `x` and `y` of different lengths (scipy would broadcast a length-1 sample), an empty
/// sample (scipy: NaN), NaN in either sample or in a difference (∞ − ∞; scipy propagates NaN),
/// and a single pair with a zero difference (scipy's permutation test refuses one observation).
pub fn wilcoxon(x: &[f64], y: &[f64], alternative: Alternative) -> anyhow::Result<WilcoxonResult> {
    if x.len() != y.len() {
        bail!(
            "samples `x` and `y` have different lengths ({} and {}): the signed-rank test needs pairs",
            x.len(),
            y.len()
        );
    }
    check_sample("x", x)?;
    check_sample("y", y)?;
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    if let Some(i) = d.iter().position(|v| v.is_nan()) {
        bail!("difference x[{i}] − y[{i}] = {} − {} is NaN", x[i], y[i]);
    }
    let n = d.len();
    let n_zero = d.iter().filter(|&&v| v == 0.0).count();
    if n == 1 && n_zero == 1 {
        bail!("a single pair with a zero difference: scipy's permutation test needs two or more pairs");
    }

    // Ranks of |d| over the non-zero differences only. scipy ranks all of d with the zeros set
    // to NaN: NaNs sort last, so the non-zero values get exactly these ranks, and each NaN is a
    // tie group of its own (t = 1), which adds nothing to Σ(t³ − t) and is not a tie.
    let nonzero: Vec<f64> = d.iter().copied().filter(|&v| v != 0.0).collect();
    let abs: Vec<f64> = nonzero.iter().map(|v| v.abs()).collect();
    let (ranks, ties) = average_ranks(&abs);
    // Half-integer ranks: these sums are exact in any order.
    let r_plus: f64 = nonzero
        .iter()
        .zip(&ranks)
        .filter(|(v, _)| **v > 0.0)
        .map(|(_, r)| r)
        .sum();
    let r_minus: f64 = nonzero
        .iter()
        .zip(&ranks)
        .filter(|(v, _)| **v < 0.0)
        .map(|(_, r)| r)
        .sum();
    let has_ties = ties.iter().any(|&t| t > 1);

    let (pvalue, method) = if n > EXACT_MAX_N || ((has_ties || n_zero > 0) && n > PERMUTATION_MAX_N)
    {
        (
            asymptotic_p(r_plus, nonzero.len(), &ties, alternative),
            "asymptotic",
        )
    } else if !has_ties && n_zero == 0 {
        (exact_p(r_plus, n, alternative), "exact")
    } else {
        (permutation_p(r_plus, &ranks, alternative), "permutation")
    };
    let statistic = match alternative {
        Alternative::TwoSided => r_plus.min(r_minus),
        _ => r_plus,
    };
    Ok(WilcoxonResult {
        statistic,
        pvalue,
        method,
    })
}

/// scipy's `WilcoxonDistribution` branch: P(R ≤ ⌈r⁺⌉) for `less`, P(R ≥ ⌊r⁺⌋) for `greater`,
/// twice the smaller (clipped to 1) for `two-sided`. Without ties r⁺ is an integer and the
/// rounding does nothing; scipy applies it to keep forced-exact tied data conservative.
fn exact_p(r_plus: f64, n: usize, alternative: Alternative) -> f64 {
    let weights: Vec<u64> = (1..=n as u64).collect();
    let counts = subset_sum_counts(&weights);
    let cdf = |k: f64| {
        let k = (k.max(-1.0) as i64 + 1).clamp(0, counts.len() as i64) as usize;
        dyadic(counts[..k].iter().sum(), n)
    };
    let sf = |k: f64| {
        let k = (k.max(0.0) as usize).min(counts.len());
        dyadic(counts[k..].iter().sum(), n)
    };
    match alternative {
        Alternative::Less => cdf(r_plus.ceil()),
        Alternative::Greater => sf(r_plus.floor()),
        Alternative::TwoSided => (2.0 * sf(r_plus.floor()).min(cdf(r_plus.ceil()))).min(1.0),
    }
}

/// scipy's `permutation_test` over all 2ⁿ sign flips (zeros included: flipping a zero changes
/// nothing, so it multiplies every count by 2 and cancels from the ratio). The statistic under a
/// flip is r⁺ of the flipped data; the ranks do not change, so doubled ranks (integers) make
/// every comparison exact. scipy compares with a relative slack of 100·eps·|r⁺|, far below the
/// lattice step 1/2, so it counts the same flips. p_less = P(R ≤ r⁺), p_greater = P(R ≥ r⁺),
/// two-sided 2·min clipped to 1.
fn permutation_p(r_plus: f64, ranks: &[f64], alternative: Alternative) -> f64 {
    let weights: Vec<u64> = ranks.iter().map(|r| (2.0 * r) as u64).collect();
    let counts = subset_sum_counts(&weights);
    let observed = (2.0 * r_plus) as usize;
    let m = weights.len();
    let less = dyadic(counts[..=observed].iter().sum(), m);
    let greater = dyadic(counts[observed..].iter().sum(), m);
    match alternative {
        Alternative::Less => less,
        Alternative::Greater => greater,
        Alternative::TwoSided => (2.0 * less.min(greater)).min(1.0),
    }
}

/// Normal approximation as `_wilcoxon_statistic`, in scipy's order of operations:
/// mn = c(c + 1)/4, se = √((c(c + 1)(2c + 1) − Σ(t³ − t)/2)/24) with c the number of non-zero
/// differences, z = (r⁺ − mn)/se; p = Φ(z), Φ(−z) or 2Φ(−|z|), each a tail. c = 0 gives
/// z = 0/0 and p NaN, as scipy.
fn asymptotic_p(r_plus: f64, count: usize, ties: &[usize], alternative: Alternative) -> f64 {
    let c = count as f64;
    let mn = c * (c + 1.0) * 0.25;
    let tie_correct: f64 = ties
        .iter()
        .map(|&t| {
            let t = t as f64;
            t * t * t - t
        })
        .sum();
    let se = ((c * (c + 1.0) * (2.0 * c + 1.0) - tie_correct / 2.0) / 24.0).sqrt();
    let z = (r_plus - mn) / se;
    match alternative {
        Alternative::Less => ndtr(z),
        Alternative::Greater => ndtr(-z),
        Alternative::TwoSided => 2.0 * ndtr(-z.abs()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(d: &[f64], alt: Alternative) -> WilcoxonResult {
        wilcoxon(d, &vec![0.0; d.len()], alt).unwrap()
    }

    #[test]
    fn subset_sums_are_the_signed_rank_distribution() {
        // Ranks 1, 2, 3: sums 0, 1, 2, 3 (1+2 and 3), 3, 4, 5, 6.
        assert_eq!(subset_sum_counts(&[1, 2, 3]), vec![1, 1, 1, 2, 1, 1, 1]);
        let counts = subset_sum_counts(&(1..=20).collect::<Vec<u64>>());
        assert_eq!(counts.iter().sum::<u64>(), 1 << 20);
        // Symmetric about n(n + 1)/4.
        assert!(counts.iter().eq(counts.iter().rev()));
    }

    #[test]
    fn complete_separation_reaches_two_over_two_to_the_n() {
        // scipy: wilcoxon on 1, 2, 3 gives statistic 0, p = 0.25.
        let r = w(&[1.0, 2.0, 3.0], Alternative::TwoSided);
        assert_eq!((r.statistic, r.pvalue, r.method), (0.0, 0.25, "exact"));
        let r = w(&[-1.0, -2.0, -3.0], Alternative::Less);
        assert_eq!((r.statistic, r.pvalue), (0.0, 0.125));
        // A zero among them: permutation over the three non-zero ones, scipy 0.25.
        let r = w(&[1.0, 2.0, 3.0, 0.0], Alternative::TwoSided);
        assert_eq!((r.pvalue, r.method), (0.25, "permutation"));
        // Ties: ranks 1, 2.5, 2.5, 4, all positive; scipy 0.125.
        let r = w(&[1.0, 2.0, 2.0, 3.0], Alternative::TwoSided);
        assert_eq!((r.pvalue, r.method), (0.125, "permutation"));
    }

    #[test]
    fn all_zero_differences_follow_scipy() {
        for n in [2, 13] {
            let r = w(&vec![0.0; n], Alternative::TwoSided);
            assert_eq!((r.statistic, r.pvalue, r.method), (0.0, 1.0, "permutation"));
        }
        for n in [14, 50, 51] {
            let r = w(&vec![0.0; n], Alternative::Greater);
            assert!(r.statistic == 0.0 && r.pvalue.is_nan() && r.method == "asymptotic");
        }
    }

    #[test]
    fn single_pair() {
        // scipy: n = 1, d = 1: two-sided p 1, greater 0.5, less 1; statistic min(1, 0) = 0.
        assert_eq!(w(&[1.0], Alternative::TwoSided).pvalue, 1.0);
        assert_eq!(w(&[1.0], Alternative::TwoSided).statistic, 0.0);
        assert_eq!(w(&[1.0], Alternative::Greater).pvalue, 0.5);
        assert_eq!(w(&[1.0], Alternative::Less).pvalue, 1.0);
        assert!(wilcoxon(&[2.0], &[2.0], Alternative::TwoSided).is_err());
    }

    #[test]
    fn method_boundaries() {
        let distinct: Vec<f64> = (1..=51)
            .map(|i| i as f64 * if i % 3 == 0 { -1.0 } else { 1.0 })
            .collect();
        assert_eq!(w(&distinct[..50], Alternative::TwoSided).method, "exact");
        assert_eq!(w(&distinct, Alternative::TwoSided).method, "asymptotic");
        let mut tied = distinct[..13].to_vec();
        tied[0] = 2.0;
        assert_eq!(w(&tied, Alternative::TwoSided).method, "permutation");
        tied.push(99.0);
        assert_eq!(w(&tied, Alternative::TwoSided).method, "asymptotic");
    }

    #[test]
    fn errors_are_named() {
        let e = |x: &[f64], y: &[f64]| {
            format!("{:#}", wilcoxon(x, y, Alternative::TwoSided).unwrap_err())
        };
        assert!(e(&[1.0, 2.0], &[1.0]).contains("different lengths"));
        assert!(e(&[], &[]).contains("empty"));
        assert!(e(&[1.0, f64::NAN], &[0.0, 0.0]).contains("NaN"));
        assert!(e(&[f64::INFINITY], &[f64::INFINITY]).contains("NaN"));
    }
}
