//! `scipy.stats.ttest_ind(a, b, equal_var, alternative)` (docs/statistics.md §3).

use super::{
    distributions::{t_cdf, t_sf},
    mean, var, Alternative, TestResultDf,
};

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
}
