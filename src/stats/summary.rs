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

#[cfg(test)]
mod tests {
    use super::*;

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
