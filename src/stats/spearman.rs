//! Spearman's rank correlation, as scipy's `spearmanr(x, y).statistic`: Pearson's correlation of
//! the average ranks (ties share the mean of their ranks).

use super::mannwhitney::average_ranks;

/// ρ of paired samples; NaN when fewer than two pairs, the lengths differ, a value is not finite,
/// or either sample is constant (scipy returns NaN there too).
pub fn spearman_rho(x: &[f64], y: &[f64]) -> f64 {
    if x.len() != y.len() || x.len() < 2 || x.iter().chain(y).any(|v| !v.is_finite()) {
        return f64::NAN;
    }
    let (rx, _) = average_ranks(x);
    let (ry, _) = average_ranks(y);
    pearson(&rx, &ry)
}

fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if sxx == 0.0 || syy == 0.0 {
        return f64::NAN;
    }
    (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_scipy_with_and_without_ties() {
        // scipy 1.17.1: spearmanr(x, y).statistic (2026-12-20).
        let x = [1.0, 2.0, 2.0, 3.5, 4.0, 7.0, 7.0, 7.0, 9.0, 0.5];
        let y = [0.3, 0.1, 0.4, 0.4, 0.9, 0.8, 1.2, 0.8, 2.0, 0.0];
        assert!((spearman_rho(&x, &y) - 0.9133520897645666).abs() < 1e-14);
        let x = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
        let y = [2.7, 1.8, 2.8, 1.8, 2.8, 4.5, 9.0, 4.5];
        assert!((spearman_rho(&x, &y) - 0.621997473274912).abs() < 1e-14);
    }

    #[test]
    fn monotone_is_one_and_degenerate_is_nan() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert!((spearman_rho(&x, &[1.0, 4.0, 9.0, 16.0]) - 1.0).abs() < 1e-15);
        assert!((spearman_rho(&x, &[4.0, 3.0, 2.0, 1.0]) + 1.0).abs() < 1e-15);
        assert!(spearman_rho(&x, &[1.0, 1.0, 1.0, 1.0]).is_nan());
        assert!(spearman_rho(&x[..1], &x[..1]).is_nan());
        assert!(spearman_rho(&x, &[1.0, f64::NAN, 2.0, 3.0]).is_nan());
    }
}
