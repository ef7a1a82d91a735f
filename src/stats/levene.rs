//! `scipy.stats.levene(*samples, center=..., proportiontocut=0.05)` (docs/statistics.md §1).

use super::{distributions::f_sf, mean, TestResult};

/// Which location each group is centred on before taking absolute deviations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LeveneCenter {
    /// Group mean: the classic Levene test (the paper's call).
    Mean,
    /// Group median (numpy definition): Brown–Forsythe, scipy's default.
    Median,
    /// Trimmed mean cutting `int(proportion·n)` values from each end (scipy's `trim_mean`).
    Trimmed(f64),
}

impl LeveneCenter {
    /// Parses scipy's spelling; `"trimmed"` uses scipy's default proportion 0.05.
    pub fn parse(s: &str) -> anyhow::Result<Self> {
        match s {
            "mean" => Ok(Self::Mean),
            "median" => Ok(Self::Median),
            "trimmed" => Ok(Self::Trimmed(0.05)),
            other => anyhow::bail!(
                "unknown Levene center {other:?}: expected \"mean\", \"median\" or \"trimmed\""
            ),
        }
    }
}

/// numpy median: middle value, or the mean of the two middle values for even n.
pub(crate) fn median(x: &[f64]) -> f64 {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    }
}

/// scipy `trim_mean(x, proportion)`: sort, drop `int(proportion·n)` from each end, average.
pub(crate) fn trim_mean(x: &[f64], proportion: f64) -> anyhow::Result<f64> {
    if !(0.0..=0.5).contains(&proportion) {
        anyhow::bail!("trim proportion must lie in [0, 0.5], got {proportion}");
    }
    let n = x.len();
    let lowercut = (proportion * n as f64) as usize; // Python int(): truncation
                                                     // scipy raises only when the cuts overlap; cuts that meet leave an empty slice (mean NaN).
    if 2 * lowercut > n {
        anyhow::bail!("trim proportion {proportion} is too big for a sample of {n} values");
    }
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    Ok(mean(&s[lowercut..n - lowercut]))
}

/// Levene / Brown–Forsythe test for equal variances of `samples.len() ≥ 2` groups.
///
/// W = (N − k) Σ nᵢ(Z̄ᵢ − Z̄)² / ((k − 1) ΣΣ (Zᵢⱼ − Z̄ᵢ)²), Zᵢⱼ = |xᵢⱼ − cᵢ|, p = F(k−1, N−k) sf.
/// Like scipy, an empty group or a NaN gives NaN (statistic and p), zero spread in every group
/// gives W = 0/0 = NaN, and n = 1 groups are allowed (they only add to N).
/// Fewer than two groups is an error, as in scipy.
pub fn levene(samples: &[Vec<f64>], center: LeveneCenter) -> anyhow::Result<TestResult> {
    let k = samples.len();
    if k < 2 {
        anyhow::bail!("levene needs at least two samples, got {k}");
    }
    let nan = TestResult {
        statistic: f64::NAN,
        pvalue: f64::NAN,
    };
    if samples
        .iter()
        .any(|s| s.is_empty() || s.iter().any(|v| v.is_nan()))
    {
        return Ok(nan);
    }
    let centers: Vec<f64> = samples
        .iter()
        .map(|s| match center {
            LeveneCenter::Mean => Ok(mean(s)),
            LeveneCenter::Median => Ok(median(s)),
            LeveneCenter::Trimmed(p) => trim_mean(s, p),
        })
        .collect::<anyhow::Result<_>>()?;
    let z: Vec<Vec<f64>> = samples
        .iter()
        .zip(&centers)
        .map(|(s, c)| s.iter().map(|v| (v - c).abs()).collect())
        .collect();
    let z_bar_i: Vec<f64> = z.iter().map(|zi| mean(zi)).collect();
    let n_i: Vec<f64> = samples.iter().map(|s| s.len() as f64).collect();
    let n_tot: f64 = n_i.iter().sum();
    let z_bar = n_i.iter().zip(&z_bar_i).map(|(n, zb)| n * zb).sum::<f64>() / n_tot;
    let dfd = n_tot - k as f64;
    let dfn = k as f64 - 1.0;
    let numer = dfd
        * n_i
            .iter()
            .zip(&z_bar_i)
            .map(|(n, zb)| n * (zb - z_bar).powi(2))
            .sum::<f64>();
    let within: f64 = z
        .iter()
        .zip(&z_bar_i)
        .map(|(zi, zb)| zi.iter().map(|v| (v - zb).powi(2)).sum::<f64>())
        .sum();
    let w = numer / (dfn * within);
    Ok(TestResult {
        statistic: w,
        pvalue: f_sf(w, dfn, dfd),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_groups_equal_spread_gives_w_zero_and_p_one() {
        // Same absolute deviations in both groups → numerator exactly 0.
        let r = levene(
            &[vec![1.0, 2.0, 3.0], vec![11.0, 12.0, 13.0]],
            LeveneCenter::Mean,
        )
        .unwrap();
        assert_eq!(r.statistic, 0.0);
        assert_eq!(r.pvalue, 1.0);
    }

    #[test]
    fn zero_spread_everywhere_is_nan_like_scipy() {
        let r = levene(&[vec![1.0; 3], vec![2.0; 3]], LeveneCenter::Median).unwrap();
        assert!(r.statistic.is_nan() && r.pvalue.is_nan());
        let r = levene(&[vec![1.0], vec![2.0]], LeveneCenter::Mean).unwrap();
        assert!(r.statistic.is_nan() && r.pvalue.is_nan());
        assert!(levene(&[vec![1.0, 2.0]], LeveneCenter::Mean).is_err());
    }

    #[test]
    fn single_value_group_closed_form() {
        // Z = [1, 0, 1] and [0]: W = (2·(3/36 + 1/4)) / (2/3) = 1; F(1, 2) sf(1) = 1 − 1/√3.
        let r = levene(&[vec![1.0, 2.0, 3.0], vec![4.0]], LeveneCenter::Mean).unwrap();
        assert!((r.statistic - 1.0).abs() < 1e-15);
        assert!((r.pvalue - (1.0 - 1.0 / 3f64.sqrt())).abs() < 1e-14);
    }

    #[test]
    fn trimmed_center_matches_manual_trim() {
        // n = 20: int(0.05·20) = 1 value cut at each end.
        let x: Vec<f64> = (0..20).map(|i| (i * i) as f64).collect();
        let t = trim_mean(&x, 0.05).unwrap();
        assert_eq!(t, mean(&x[1..19]));
        // n = 19: int(0.95) = 0 → plain mean.
        assert_eq!(trim_mean(&x[..19], 0.05).unwrap(), mean(&x[..19]));
    }
}
