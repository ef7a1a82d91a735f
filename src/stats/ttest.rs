//! `scipy.stats.ttest_ind(a, b, equal_var, alternative)` (docs/statistics.md §3), the paired
//! `ttest_rel` and the confidence intervals of a difference of means that scipy's t-test results
//! give (`welch_difference`, `paired_difference`; §13).

use super::{
    distributions::{t_cdf, t_sf},
    mean, numpy_sum,
    student_t::t_ppf,
    var, Alternative, TestResultDf,
};
use serde::Serialize;

/// Two-sample t-test: Student (`equal_var = true`, df = n1 + n2 − 2) or Welch.
///
/// Follows scipy 1.17 in every edge case (no error is raised; NaN propagates):
/// * an empty sample → statistic, p and df all NaN;
/// * Student: a group of one value contributes 0 to the pooled variance (scipy's special case);
///   n1 = n2 = 1 gives df = 0 and NaN statistic / p;
/// * Welch: a group of one value has NaN variance → NaN statistic / p (df becomes 1);
///   df = 0/0 (both variances 0) is replaced by 1, as scipy does;
/// * zero pooled variance: t = ±inf (p = 0) when the means differ, NaN when they are equal.
pub fn ttest_ind(a: &[f64], b: &[f64], equal_var: bool, alternative: Alternative) -> TestResultDf {
    if a.is_empty() || b.is_empty() {
        return TestResultDf {
            statistic: f64::NAN,
            pvalue: f64::NAN,
            df: f64::NAN,
        };
    }
    let (n1, n2) = (a.len() as f64, b.len() as f64);
    let (mut v1, mut v2) = (var(a, 1), var(b, 1));
    let (df, denom) = if equal_var {
        // (n−1)·v is the sum of squares, which is 0 (not 0·NaN) for a single value.
        if a.len() == 1 {
            v1 = 0.0;
        }
        if b.len() == 1 {
            v2 = 0.0;
        }
        let df = n1 + n2 - 2.0;
        let pooled = ((n1 - 1.0) * v1 + (n2 - 1.0) * v2) / df;
        (df, (pooled * (1.0 / n1 + 1.0 / n2)).sqrt())
    } else {
        let (vn1, vn2) = (v1 / n1, v2 / n2);
        let df = (vn1 + vn2).powi(2) / (vn1.powi(2) / (n1 - 1.0) + vn2.powi(2) / (n2 - 1.0));
        (if df.is_nan() { 1.0 } else { df }, (vn1 + vn2).sqrt())
    };
    let t = (mean(a) - mean(b)) / denom;
    let pvalue = match alternative {
        Alternative::Less => t_cdf(t, df),
        Alternative::Greater => t_sf(t, df),
        Alternative::TwoSided => 2.0 * t_sf(t.abs(), df),
    };
    TestResultDf {
        statistic: t,
        pvalue,
        df,
    }
}

/// Variance as scipy's `_var`, which its t-tests use: the mean of the squared deviations times
/// n/(n − ddof). numpy's `var` ([`var`], used by [`ttest_ind`]) divides the sum by n − ddof
/// instead, which rounds differently in the last bits; the functions below follow scipy's form so
/// that their standard errors are scipy's own. One value with ddof 1 gives 0·inf = NaN, as scipy.
fn scipy_var(x: &[f64], ddof: usize) -> f64 {
    let n = x.len() as f64;
    let m = mean(x);
    let squares: Vec<f64> = x.iter().map(|v| (v - m) * (v - m)).collect();
    (numpy_sum(&squares) / n) * (n / (n - ddof as f64))
}

/// The p-value of a t statistic with `df` degrees of freedom, as scipy's `_get_pvalue` with its
/// symmetric Student t: each alternative a tail (two-sided 2·P(T > |t|)).
fn t_pvalue(t: f64, df: f64, alternative: Alternative) -> f64 {
    match alternative {
        Alternative::Less => t_cdf(t, df),
        Alternative::Greater => t_sf(t, df),
        Alternative::TwoSided => 2.0 * t_sf(t.abs(), df),
    }
}

fn paired_differences(a: &[f64], b: &[f64]) -> Vec<f64> {
    assert_eq!(
        a.len(),
        b.len(),
        "paired samples must have equal lengths (got {} and {})",
        a.len(),
        b.len()
    );
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// Mean, standard error and degrees of freedom of the one-sample t-test of `d` against 0
/// (`scipy.stats.ttest_1samp(d, 0)`): mean(d), √(var(d)/n) with scipy's ddof-1 variance, n − 1.
fn one_sample(d: &[f64]) -> (f64, f64, f64) {
    let n = d.len() as f64;
    (mean(d), (scipy_var(d, 1) / n).sqrt(), n - 1.0)
}

/// Paired t-test, `scipy.stats.ttest_rel(a, b, alternative=...)`: the one-sample t-test of the
/// differences a − b against 0, t = mean(d)/√(var(d)/n), df = n − 1 (docs/statistics.md §13).
///
/// Edge cases as scipy (nothing is an error; NaN propagates): no pairs → statistic, p and df
/// NaN; one pair → df 0, t and p NaN; every difference equal → var 0, so t = ±inf with p = 0
/// (`TwoSided`) when the mean is non-zero and t = 0/0 = NaN when every difference is 0.
///
/// # Panics
/// When `a` and `b` have different lengths (not pairs; scipy raises, or broadcasts a single
/// value).
pub fn ttest_rel(a: &[f64], b: &[f64], alternative: Alternative) -> TestResultDf {
    let d = paired_differences(a, b);
    if d.is_empty() {
        return TestResultDf {
            statistic: f64::NAN,
            pvalue: f64::NAN,
            df: f64::NAN,
        };
    }
    let (m, se, df) = one_sample(&d);
    let t = m / se;
    TestResultDf {
        statistic: t,
        pvalue: t_pvalue(t, df, alternative),
        df,
    }
}

/// A difference of means with its two-sided confidence interval and the degrees of freedom of
/// the t quantile used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeanDifference {
    pub estimate: f64,
    pub low: f64,
    pub high: f64,
    pub df: f64,
}

/// estimate + (t quantiles of (1 − c)/2 and 1 − (1 − c)/2)·se, in scipy's order of operations
/// (`TtestResult.confidence_interval`: quantile·se + estimate). A confidence outside [0, 1] or
/// NaN gives NaN bounds (scipy raises); c = 1 gives ∓inf·se (scipy's stdtrit returns +inf at
/// p = 0, so scipy's interval is (inf, inf) there).
fn interval(estimate: f64, se: f64, df: f64, confidence: f64) -> MeanDifference {
    let (low, high) = if (0.0..=1.0).contains(&confidence) {
        let tail = (1.0 - confidence) / 2.0;
        (
            t_ppf(tail, df) * se + estimate,
            t_ppf(1.0 - tail, df) * se + estimate,
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    MeanDifference {
        estimate,
        low,
        high,
        df,
    }
}

/// Welch confidence interval of mean(a) − mean(b):
/// `scipy.stats.ttest_ind(a, b, equal_var=False).confidence_interval(confidence)`, with the
/// Welch–Satterthwaite df (not an integer) and se = √(v1/n1 + v2/n2) (docs/statistics.md §13).
///
/// As scipy: an empty sample → every field NaN; a sample of one value → NaN variance, so the
/// bounds are NaN and df becomes 1 (scipy's replacement of a NaN df); both variances 0 → se 0,
/// df 1 and the interval is the single point (estimate, estimate), e.g. (0, 0) for identical
/// constant samples. A confidence outside [0, 1] (or NaN) gives NaN bounds; scipy raises.
pub fn welch_difference(a: &[f64], b: &[f64], confidence: f64) -> MeanDifference {
    if a.is_empty() || b.is_empty() {
        return MeanDifference {
            estimate: f64::NAN,
            low: f64::NAN,
            high: f64::NAN,
            df: f64::NAN,
        };
    }
    let (n1, n2) = (a.len() as f64, b.len() as f64);
    let (vn1, vn2) = (scipy_var(a, 1) / n1, scipy_var(b, 1) / n2);
    let df = (vn1 + vn2).powi(2) / (vn1.powi(2) / (n1 - 1.0) + vn2.powi(2) / (n2 - 1.0));
    let df = if df.is_nan() { 1.0 } else { df };
    interval(mean(a) - mean(b), (vn1 + vn2).sqrt(), df, confidence)
}

/// Paired confidence interval of the mean difference mean(a − b):
/// `scipy.stats.ttest_rel(a, b).confidence_interval(confidence)`, df = n − 1 and
/// se = √(var(a − b)/n) (docs/statistics.md §13).
///
/// As scipy: no pairs → every field NaN; one pair → df 0 and NaN bounds (the estimate is the
/// difference); all differences equal → se 0 and the interval (d, d), e.g. (0, 0) for identical
/// samples. A confidence outside [0, 1] (or NaN) gives NaN bounds; scipy raises.
///
/// # Panics
/// When `a` and `b` have different lengths.
pub fn paired_difference(a: &[f64], b: &[f64], confidence: f64) -> MeanDifference {
    let d = paired_differences(a, b);
    if d.is_empty() {
        return MeanDifference {
            estimate: f64::NAN,
            low: f64::NAN,
            high: f64::NAN,
            df: f64::NAN,
        };
    }
    let (m, se, df) = one_sample(&d);
    interval(m, se, df, confidence)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_cases_follow_scipy() {
        let r = ttest_ind(&[1.0], &[2.0], true, Alternative::TwoSided);
        assert!(r.statistic.is_nan() && r.pvalue.is_nan() && r.df == 0.0);
        let r = ttest_ind(&[1.0, 1.0], &[2.0, 2.0], true, Alternative::TwoSided);
        assert_eq!((r.statistic, r.pvalue, r.df), (f64::NEG_INFINITY, 0.0, 2.0));
        let r = ttest_ind(&[1.0, 1.0], &[2.0, 2.0], false, Alternative::TwoSided);
        assert_eq!((r.statistic, r.pvalue, r.df), (f64::NEG_INFINITY, 0.0, 1.0));
        let r = ttest_ind(&[1.0, 1.0], &[1.0, 1.0], true, Alternative::TwoSided);
        assert!(r.statistic.is_nan() && r.pvalue.is_nan());
        // One value in a: pooled variance from b alone; t = (1 − 2.5)/sqrt(0.5·1.5) = −√3.
        let r = ttest_ind(&[1.0], &[2.0, 3.0], true, Alternative::TwoSided);
        assert!((r.statistic + 3f64.sqrt()).abs() < 1e-15 && r.df == 1.0);
        // df = 1 is Cauchy: two-sided p = 1 − 2·atan(√3)/π = 1/3.
        assert!((r.pvalue - 1.0 / 3.0).abs() < 1e-15);
        let r = ttest_ind(&[1.0], &[2.0, 3.0], false, Alternative::TwoSided);
        assert!(r.statistic.is_nan() && r.df == 1.0);
        assert!(ttest_ind(&[], &[1.0], true, Alternative::Less).df.is_nan());
    }

    #[test]
    fn paired_edge_cases_follow_scipy() {
        // scipy: one pair → df 0, NaN; identical → t NaN, CI (0, 0); constant shift 2 → t inf,
        // p 0, CI (2, 2).
        let r = ttest_rel(&[1.0], &[2.0], Alternative::TwoSided);
        assert!(r.statistic.is_nan() && r.pvalue.is_nan() && r.df == 0.0);
        let r = ttest_rel(&[1.0, 2.0], &[1.0, 2.0], Alternative::TwoSided);
        assert!(r.statistic.is_nan() && r.df == 1.0);
        let r = ttest_rel(&[3.0, 4.0], &[1.0, 2.0], Alternative::TwoSided);
        assert_eq!((r.statistic, r.pvalue), (f64::INFINITY, 0.0));
        assert!(ttest_rel(&[], &[], Alternative::Less).df.is_nan());
        let c = paired_difference(&[1.0, 2.0], &[1.0, 2.0], 0.95);
        assert_eq!((c.estimate, c.low, c.high, c.df), (0.0, 0.0, 0.0, 1.0));
        let c = paired_difference(&[3.0, 4.0], &[1.0, 2.0], 0.95);
        assert_eq!((c.low, c.high), (2.0, 2.0));
        let c = paired_difference(&[1.0], &[2.0], 0.95);
        assert!(c.estimate == -1.0 && c.low.is_nan() && c.high.is_nan() && c.df == 0.0);
        // d = 2, 3: mean 2.5, se 0.5, df 1: Cauchy quantile tan(0.475π) = 12.706204736174705
        // (scipy: (-3.853102368087347, 8.853102368087347)).
        let c = paired_difference(&[3.0, 5.0], &[1.0, 2.0], 0.95);
        assert!((c.low + 3.853102368087347).abs() < 1e-14, "{c:?}");
        assert!((c.high - 8.853102368087347).abs() < 1e-14, "{c:?}");
        assert!(paired_difference(&[1.0, 2.0], &[0.0, 0.0], 1.5)
            .low
            .is_nan());
    }

    #[test]
    fn welch_interval_edge_cases_follow_scipy() {
        let c = welch_difference(&[1.0], &[2.0, 3.0], 0.95);
        assert!(c.low.is_nan() && c.high.is_nan() && c.df == 1.0);
        let c = welch_difference(&[1.0, 1.0], &[1.0, 1.0], 0.95);
        assert_eq!((c.estimate, c.low, c.high, c.df), (0.0, 0.0, 0.0, 1.0));
        let c = welch_difference(&[1.0, 1.0], &[2.0, 2.0], 0.95);
        assert_eq!((c.low, c.high), (-1.0, -1.0));
        assert!(welch_difference(&[], &[1.0, 2.0], 0.95).df.is_nan());
        // scipy: (-15.272108889547312, 11.272108889547312), df 1.2195121951219512.
        let c = welch_difference(&[1.0, 2.0], &[2.0, 5.0], 0.95);
        assert!((c.df - 1.2195121951219512).abs() < 1e-15);
        assert!(
            ((c.low + 15.272108889547312) / 15.272108889547312).abs() < 1e-12,
            "{c:?}"
        );
        assert!(
            ((c.high - 11.272108889547312) / 11.272108889547312).abs() < 1e-12,
            "{c:?}"
        );
    }
}
