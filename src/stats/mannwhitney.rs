//! Mann–Whitney U: `scipy.stats.mannwhitneyu` (scipy 1.17, docs/statistics.md §2) and the pre-1.7 call
//! without `alternative` that produced the paper's numbers (§2b).

use super::{
    check_sample,
    distributions::{binom, norm_sf},
    Alternative, TestResult,
};

/// How the p-value is computed (`method=` in scipy).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MwuMethod {
    /// Asymptotic when both sizes are > 8 or the pooled data has any tie, exact otherwise
    /// (scipy's `_mwu_choose_method`).
    Auto,
    Exact,
    Asymptotic,
}

impl MwuMethod {
    pub fn parse(s: &str) -> anyhow::Result<Self> {
        match s {
            "auto" => Ok(Self::Auto),
            "exact" => Ok(Self::Exact),
            "asymptotic" => Ok(Self::Asymptotic),
            other => anyhow::bail!(
                "unknown Mann-Whitney method {other:?}: expected \"auto\", \"exact\" or \"asymptotic\""
            ),
        }
    }
}

/// Average (1-based) ranks of the pooled sample and the sizes of its tie groups.
pub(crate) fn average_ranks(pooled: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..pooled.len()).collect();
    order.sort_by(|&a, &b| pooled[a].total_cmp(&pooled[b]));
    let mut ranks = vec![0.0; pooled.len()];
    let mut ties = Vec::new();
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && pooled[order[end]] == pooled[order[start]] {
            end += 1;
        }
        // Positions start..end (0-based) share the mean of the 1-based ranks start+1 ..= end.
        let rank = (start + 1 + end) as f64 / 2.0;
        for &i in &order[start..end] {
            ranks[i] = rank;
        }
        ties.push(end - start);
        start = end;
    }
    (ranks, ties)
}

/// U1 (the U of x) and U2 = n1·n2 − U1, plus the tie-group sizes of the pooled data.
fn u_statistics(x: &[f64], y: &[f64]) -> (f64, f64, Vec<usize>) {
    let pooled: Vec<f64> = x.iter().chain(y).copied().collect();
    let (ranks, ties) = average_ranks(&pooled);
    let n1 = x.len() as f64;
    let n2 = y.len() as f64;
    let r1: f64 = ranks[..x.len()].iter().sum();
    let u1 = r1 - n1 * (n1 + 1.0) / 2.0;
    (u1, n1 * n2 - u1, ties)
}

/// Σ (t³ − t) over tie groups.
fn tie_term(ties: &[usize]) -> f64 {
    ties.iter().map(|&t| (t as f64).powi(3) - t as f64).sum()
}

/// Exact null distribution of U for sizes m, n: P(U = u) for u = 0..=m·n.
///
/// The counts are the coefficients of the Gaussian binomial [m+n choose m]_q, built as
/// Π_{i=1..m} (1 − q^{n+i}) / (1 − q^i); after step i the polynomial is [n+i choose i]_q, so
/// every intermediate coefficient is bounded by the final ones and float64 is exact while
/// the counts stay below 2^53 (scipy switches from uint64 to float64 at the same point).
pub fn mwu_null_pmf(m: usize, n: usize) -> Vec<f64> {
    let (m, n) = (m.min(n), m.max(n));
    let max_u = m * n;
    // Multiplying by (1 − q^{n+i}) first raises the degree to i·n + i, m above the final m·n.
    let mut poly = vec![0.0; max_u + m + 1];
    poly[0] = 1.0;
    let mut degree = 0;
    for i in 1..=m {
        let a = n + i;
        // Multiply by (1 − q^a): descending so poly[u − a] is still the old value.
        for u in (a..=degree + a).rev() {
            poly[u] -= poly[u - a];
        }
        degree += a;
        // Divide by (1 − q^i): g[u] = f[u] + g[u − i], ascending.
        for u in i..=degree {
            poly[u] += poly[u - i];
        }
        degree -= i;
    }
    let total = binom((m + n) as u64, m as u64);
    poly[..=max_u].iter().map(|c| c / total).collect()
}

/// P(U ≥ k) under the null, exactly as scipy's `_MWU.sf`: summed from the nearer end using the
/// symmetry of the distribution (1 − cdf(k) + pmf(k) when k is below the centre).
fn mwu_exact_sf(k: usize, m: usize, n: usize) -> f64 {
    let pmf = mwu_null_pmf(m, n);
    let mn = m * n;
    let cdf = |upto: usize| pmf[..=upto].iter().sum::<f64>();
    if k > mn {
        return 0.0;
    }
    let kc = mn - k;
    if k < kc {
        1.0 - cdf(k) + pmf[k]
    } else {
        cdf(kc)
    }
}

/// `scipy.stats.mannwhitneyu(x, y, use_continuity, alternative, method)`.
///
/// The statistic is always U1 (the U of x). The p-value uses U1 ('greater'), U2 ('less') or
/// max(U1, U2) with factor 2 ('two-sided'), clipped to [0, 1]. Exact: the U used is truncated
/// to an integer as scipy does (only matters when `Exact` is forced on tied data).
/// Asymptotic: tie-corrected normal approximation with `ndtr(-z)`; when every value is tied
/// σ = 0, so z = ±inf (p = 1 after clipping) or 0/0 = NaN without continuity — as scipy.
/// Errors: empty samples or NaN values (scipy raises too).
pub fn mannwhitneyu(
    x: &[f64],
    y: &[f64],
    use_continuity: bool,
    alternative: Alternative,
    method: MwuMethod,
) -> anyhow::Result<TestResult> {
    check_sample("x", x)?;
    check_sample("y", y)?;
    let (n1, n2) = (x.len(), y.len());
    let (u1, u2, ties) = u_statistics(x, y);
    let (u, factor) = match alternative {
        Alternative::Greater => (u1, 1.0),
        Alternative::Less => (u2, 1.0),
        Alternative::TwoSided => (u1.max(u2), 2.0),
    };
    let has_ties = ties.iter().any(|&t| t > 1);
    let method = match method {
        MwuMethod::Auto if (n1 > 8 && n2 > 8) || has_ties => MwuMethod::Asymptotic,
        MwuMethod::Auto => MwuMethod::Exact,
        m => m,
    };
    let p = match method {
        MwuMethod::Exact => mwu_exact_sf(u as usize, n1.min(n2), n1.max(n2)),
        _ => {
            let (n1f, n2f) = (n1 as f64, n2 as f64);
            let n = n1f + n2f;
            let mu = n1f * n2f / 2.0;
            let s = (n1f * n2f / 12.0 * ((n + 1.0) - tie_term(&ties) / (n * (n - 1.0)))).sqrt();
            let mut numerator = u - mu;
            if use_continuity {
                numerator -= 0.5;
            }
            norm_sf(numerator / s)
        }
    };
    Ok(TestResult {
        statistic: u1,
        pvalue: (p * factor).clamp(0.0, 1.0),
    })
}

/// The pre-1.7 default call `mannwhitneyu(x, y)` (alternative=None), the paper's convention:
/// statistic min(U1, U2); p = Φ(−|z|) (one-sided), z = (max(U1, U2) − n1n2/2 − 0.5)/σ with
/// σ = √(T·n1n2(N+1)/12), T = 1 − Σ(t³ − t)/(N³ − N). Always asymptotic.
/// Errors: empty samples, NaN values, and all values identical (old scipy raised
/// "All numbers are identical in mannwhitneyu").
pub fn mannwhitneyu_legacy(x: &[f64], y: &[f64]) -> anyhow::Result<TestResult> {
    check_sample("x", x)?;
    check_sample("y", y)?;
    let (u1, u2, ties) = u_statistics(x, y);
    let (n1, n2) = (x.len() as f64, y.len() as f64);
    let n = n1 + n2;
    let tie_correction = 1.0 - tie_term(&ties) / (n * n * n - n);
    if tie_correction == 0.0 {
        anyhow::bail!("all numbers are identical in mannwhitneyu (legacy): the test is undefined");
    }
    let sd = (tie_correction * n1 * n2 * (n + 1.0) / 12.0).sqrt();
    let z = (u1.max(u2) - (n1 * n2 / 2.0 + 0.5)) / sd;
    Ok(TestResult {
        statistic: u1.min(u2),
        pvalue: norm_sf(z.abs()),
    })
}

/// Both conventions of the Mann–Whitney test; NaN where a sample holds NaN (e.g. trial
/// differences of a silent network) or every value is tied, where the test is undefined.
pub fn mann_whitney_both(x: &[f64], y: &[f64]) -> [(&'static str, TestResult); 2] {
    let nan = TestResult {
        statistic: f64::NAN,
        pvalue: f64::NAN,
    };
    let defined = !x.is_empty() && !y.is_empty() && !x.iter().chain(y).any(|v| v.is_nan());
    let legacy = if defined {
        mannwhitneyu_legacy(x, y).unwrap_or(nan)
    } else {
        nan
    };
    let modern = if defined {
        mannwhitneyu(x, y, true, Alternative::TwoSided, MwuMethod::Auto).unwrap_or(nan)
    } else {
        nan
    };
    [("paper", legacy), ("modern", modern)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_pmf_matches_brute_force_enumeration() {
        // Enumerate all C(7, 3) placements of the 3 x-ranks among 7 positions.
        let (m, n) = (3usize, 4usize);
        let mut counts = vec![0.0; m * n + 1];
        for mask in 0u32..(1 << (m + n)) {
            if mask.count_ones() as usize != m {
                continue;
            }
            // U of x = number of (x, y) pairs with x above y.
            let mut u = 0;
            let mut ys_below = 0;
            for pos in 0..(m + n) {
                if mask & (1 << pos) != 0 {
                    u += ys_below;
                } else {
                    ys_below += 1;
                }
            }
            counts[u] += 1.0;
        }
        let pmf = mwu_null_pmf(m, n);
        for (u, c) in counts.iter().enumerate() {
            assert!((pmf[u] - c / 35.0).abs() < 1e-16, "u = {u}");
        }
    }

    #[test]
    fn ranks_average_ties() {
        let (r, t) = average_ranks(&[3.0, 1.0, 3.0, 2.0, 3.0]);
        assert_eq!(r, vec![4.0, 1.0, 4.0, 2.0, 4.0]);
        assert_eq!(t, vec![1, 1, 3]);
    }

    #[test]
    fn all_tied_edge_cases_follow_scipy() {
        let x = [1.0; 4];
        let y = [1.0; 5];
        // σ = 0: with continuity z = −inf → p = 2 → clipped to 1; without, 0/0 → NaN.
        let r = mannwhitneyu(&x, &y, true, Alternative::TwoSided, MwuMethod::Auto).unwrap();
        assert_eq!((r.statistic, r.pvalue), (10.0, 1.0));
        let r = mannwhitneyu(&x, &y, false, Alternative::TwoSided, MwuMethod::Auto).unwrap();
        assert!(r.pvalue.is_nan());
        assert!(mannwhitneyu_legacy(&x, &y).is_err());
        assert!(mannwhitneyu(&[], &y, true, Alternative::Less, MwuMethod::Auto).is_err());
    }

    #[test]
    fn n1_equals_one_exact() {
        // x above all 5 y: U1 = 5; P(U ≥ 5) = 1/6 for m = 1, n = 5.
        let r = mannwhitneyu(
            &[9.0],
            &[1.0, 2.0, 3.0, 4.0, 5.0],
            true,
            Alternative::Greater,
            MwuMethod::Auto,
        )
        .unwrap();
        assert_eq!(r.statistic, 5.0);
        assert!((r.pvalue - 1.0 / 6.0).abs() < 1e-16);
    }
}
