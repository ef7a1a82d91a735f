//! The summary of a set of per-seed values: mean, SD (ddof 1) and the 95 % confidence interval
//! of the mean, mean ± t(0.975, n−1)·sd/√n; non-finite values are left out (REPORT.md's
//! ensemble column, the sweeps' per-point summaries).

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Mean, SD and 95 % CI of the finite values (`n` counts them; SD and CI are NaN for n < 2).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub ci95: (f64, f64),
}

pub fn summarise(values: &[f64]) -> Summary {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    let mean = if n > 0 {
        v.iter().sum::<f64>() / n as f64
    } else {
        f64::NAN
    };
    if n < 2 {
        return Summary {
            n,
            mean,
            sd: f64::NAN,
            ci95: (f64::NAN, f64::NAN),
        };
    }
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
        .expect("df > 0")
        .inverse_cdf(0.975);
    let half = t * sd / (n as f64).sqrt();
    Summary {
        n,
        mean,
        sd,
        ci95: (mean - half, mean + half),
    }
}

/// Median, minimum and maximum of the finite values (NaN when there are none).
pub fn median_range(values: &[f64]) -> (f64, f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let med = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    (med, v[0], v[n - 1])
}

/// The mean of the finite values, summed left to right (NaN when there are none).
pub fn mean_finite(v: &[f64]) -> f64 {
    let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if f.is_empty() {
        f64::NAN
    } else {
        f.iter().sum::<f64>() / f.len() as f64
    }
}

/// The mean and the population SD (ddof 0, numpy's `np.std` default), summed left to right.
pub fn mean_population_sd(x: &[f64]) -> (f64, f64) {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let sd = (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt();
    (m, sd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_ranges_and_means_of_the_finite_values() {
        assert_eq!(median_range(&[3.0, f64::NAN, 1.0, 2.0]), (2.0, 1.0, 3.0));
        assert_eq!(median_range(&[4.0, 1.0, 2.0, 3.0]), (2.5, 1.0, 4.0));
        assert!(median_range(&[f64::NAN]).0.is_nan());
        assert_eq!(mean_finite(&[1.0, f64::INFINITY, 2.0]), 1.5);
        assert!(mean_finite(&[]).is_nan());
        // np.mean([1, 2, 3, 4]) = 2.5, np.std(...) = 1.118033988749895.
        let (m, sd) = mean_population_sd(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        assert!((sd - 1.118033988749895).abs() < 1e-15);
    }

    #[test]
    fn summary_of_known_values() {
        let s = summarise(&[1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!(s.n, 3);
        assert_eq!(s.mean, 2.0);
        assert!((s.sd - 1.0).abs() < 1e-15);
        // t(0.975, 2) = 4.302652729911275 (tables); half width = t·1/√3.
        assert!((s.ci95.1 - (2.0 + 4.302652729911275 / 3f64.sqrt())).abs() < 1e-9);
        assert!(summarise(&[5.0]).sd.is_nan());
    }
}
