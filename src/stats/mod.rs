//! Statistics with the exact semantics of scipy 1.17 / statsmodels 0.15 / numpy 2.4
//! (see `docs/statistics.md`), plus the legacy conventions the paper used
//! (scipy < 1.7 Mann–Whitney, scipy < 1.3 KS) and the authors' own helpers (Fano, per-trial PCA).
//!
//! Every p-value is computed from a survival function directly, so tail values such as 1e-85
//! keep full relative precision.

pub mod cases;
pub mod distributions;
pub mod fano;
pub mod fdr;
pub mod floor;
pub mod ks;
pub mod kstwo;
pub mod levene;
pub(crate) mod linalg;
pub mod mannwhitney;
pub mod metrics;
pub mod pca;
pub mod regression;
pub mod savgol;
pub mod spearman;
pub(crate) mod student_t;
pub mod summary;
pub mod ttest;
pub mod wilcoxon;

use serde::Serialize;

/// Statistic and p-value of a hypothesis test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TestResult {
    pub statistic: f64,
    pub pvalue: f64,
}

/// Statistic, p-value and degrees of freedom (t-tests).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TestResultDf {
    pub statistic: f64,
    pub pvalue: f64,
    pub df: f64,
}

/// The alternative hypothesis, spelled as in scipy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Alternative {
    TwoSided,
    Less,
    Greater,
}

impl Alternative {
    /// Parses scipy's spelling (`"two-sided"`, `"less"`, `"greater"`).
    pub fn parse(s: &str) -> anyhow::Result<Self> {
        match s {
            "two-sided" => Ok(Self::TwoSided),
            "less" => Ok(Self::Less),
            "greater" => Ok(Self::Greater),
            other => anyhow::bail!(
                "unknown alternative {other:?}: expected \"two-sided\", \"less\" or \"greater\""
            ),
        }
    }
}

/// Rejects empty samples and NaN values (scipy raises for both in mannwhitneyu / ks_2samp).
pub(crate) fn check_sample(name: &str, x: &[f64]) -> anyhow::Result<()> {
    if x.is_empty() {
        anyhow::bail!("sample `{name}` is empty: at least one value is needed");
    }
    if let Some(i) = x.iter().position(|v| v.is_nan()) {
        anyhow::bail!("sample `{name}` contains NaN at index {i}: NaN values are not supported");
    }
    Ok(())
}

/// Arithmetic mean as `np.mean`: the pairwise [`numpy_sum`] over the length (NaN for an empty
/// slice, as numpy).
pub(crate) fn mean(x: &[f64]) -> f64 {
    numpy_sum(x) / x.len() as f64
}

/// Variance with `ddof` as numpy's `var`: two passes, the squared deviations from [`mean`] summed
/// pairwise. Like numpy the divisor is `max(len - ddof, 0)`, so `len <= ddof` gives NaN (0/0)
/// or +inf.
pub(crate) fn var(x: &[f64], ddof: usize) -> f64 {
    let m = mean(x);
    let squares: Vec<f64> = x.iter().map(|v| (v - m) * (v - m)).collect();
    let denom = (x.len() as f64 - ddof as f64).max(0.0);
    numpy_sum(&squares) / denom
}

/// `np.sum` of a contiguous float64 array: numpy's pairwise summation (blocks of at most 128
/// values summed with 8 interleaved accumulators, larger arrays split in halves rounded down to a
/// multiple of 8). The order of additions differs from a left-to-right sum, and so do the last
/// bits of the result.
pub fn numpy_sum(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        a.iter().fold(0.0, |s, &v| s + v)
    } else if n <= 128 {
        let mut r = [0.0f64; 8];
        r.copy_from_slice(&a[..8]);
        let full = n - n % 8;
        let mut i = 8;
        while i < full {
            for (j, acc) in r.iter_mut().enumerate() {
                *acc += a[i + j];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for &v in &a[full..] {
            res += v;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        numpy_sum(&a[..n2]) + numpy_sum(&a[n2..])
    }
}
