//! Survival function of the exact one-sample two-sided Kolmogorov statistic D_n
//! (`scipy.stats.kstwo.sf(d, n)`), needed only by the forced-asymptotic two-sided `ks_2samp`.
//!
//! The region split follows scipy's `_kolmogn` (Simard & L'Ecuyer 2011), with exact methods
//! wherever scipy uses exact ones:
//! * closed forms of Ruben & Gambino for n·d ≤ 1 and n·d ≥ n − 1;
//! * d ≥ 1/2: P(D_n ≥ d) = 2·P(D_n⁺ ≥ d) exactly (the two one-sided events are disjoint), with
//!   the one-sided tail from the Birnbaum–Tingey sum (all terms positive, summed in log space);
//! * otherwise, where scipy computes an exact CDF (Durbin matrix / Pomeranz): the Durbin matrix
//!   method of Marsaglia, Tsang & Wang (2003), sf = 1 − cdf;
//! * where scipy uses "2·smirnov" as an approximation of the tail (n ≤ 140 and n·d² > 4, or
//!   n > 140 and n·d² ≥ 2.2), the same approximation.
//!
//! The Pelz–Good asymptotic series that scipy uses for n > 140 in the middle of the distribution
//! is not implemented: that region returns an error.

/// ln C(n, j) via lnΓ (statrs), accurate to ~eps·lnΓ(n).
fn ln_binom(n: u64, j: u64) -> f64 {
    use statrs::function::gamma::ln_gamma;
    ln_gamma(n as f64 + 1.0) - ln_gamma(j as f64 + 1.0) - ln_gamma((n - j) as f64 + 1.0)
}

/// One-sided P(D_n⁺ ≥ d) (`scipy.special.smirnov`), Birnbaum–Tingey:
/// d · Σ_{j=0}^{⌊n(1−d)⌋} C(n, j) (1 − d − j/n)^{n−j} (d + j/n)^{j−1}.
pub fn smirnov_sf(n: u64, d: f64) -> f64 {
    if d.is_nan() {
        return f64::NAN;
    }
    if d <= 0.0 {
        return 1.0;
    }
    if d >= 1.0 {
        return 0.0;
    }
    let nf = n as f64;
    let j_max = (nf * (1.0 - d)).floor() as u64;
    let mut sum = 0.0;
    for j in 0..=j_max.min(n) {
        let jf = j as f64;
        let base_low = 1.0 - d - jf / nf;
        // The last term can have base_low = 0 exactly; 0^(n−j) = 0 unless n = j.
        let low = if base_low <= 0.0 {
            if n == j {
                0.0
            } else {
                f64::NEG_INFINITY
            }
        } else {
            (nf - jf) * base_low.ln()
        };
        let log_term = ln_binom(n, j) + low + (jf - 1.0) * (d + jf / nf).ln();
        sum += log_term.exp();
    }
    (d * sum).clamp(0.0, 1.0)
}

/// Exact CDF P(D_n < d) by the Durbin matrix: write d = (k − h)/n with k = ⌈n·d⌉, 0 ≤ h < 1;
/// then P = n!/nⁿ · (Hⁿ)_{k,k} for the (2k−1)² matrix H of Durbin (1968). Powers are formed by
/// repeated squaring with a separate power-of-two exponent so nothing overflows.
pub fn kolmogorov_cdf_durbin(n: u64, d: f64) -> f64 {
    let nd = n as f64 * d;
    let k = nd.ceil() as usize;
    let h = k as f64 - nd;
    let m = 2 * k - 1;
    // H[i][j] = 1/(i−j+1)! for i − j + 1 ≥ 0, with the first column and last row corrected.
    let mut inv_fact = vec![1.0; m + 2];
    for i in 1..m + 2 {
        inv_fact[i] = inv_fact[i - 1] / i as f64;
    }
    let mut hm = vec![0.0; m * m];
    for i in 0..m {
        for j in 0..m {
            if i + 1 >= j {
                hm[i * m + j] = inv_fact[i + 1 - j];
            }
        }
    }
    for i in 0..m {
        hm[i * m] -= h.powi(i as i32 + 1) * inv_fact[i + 1];
        hm[(m - 1) * m + i] -= h.powi((m - i) as i32) * inv_fact[m - i];
    }
    if 2.0 * h - 1.0 > 0.0 {
        hm[(m - 1) * m] += (2.0 * h - 1.0).powi(m as i32) * inv_fact[m];
    }
    let matmul = |a: &[f64], b: &[f64]| {
        let mut c = vec![0.0; m * m];
        for i in 0..m {
            for l in 0..m {
                let a_il = a[i * m + l];
                if a_il != 0.0 {
                    for j in 0..m {
                        c[i * m + j] += a_il * b[l * m + j];
                    }
                }
            }
        }
        c
    };
    // Rescale so the entry of largest magnitude is in [1, 2); return the binary exponent taken out.
    let normalise = |a: &mut [f64]| -> i64 {
        let big = a.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        if big == 0.0 || !big.is_finite() {
            return 0;
        }
        let e = big.log2().floor() as i32;
        let scale = 2f64.powi(-e);
        a.iter_mut().for_each(|v| *v *= scale);
        e as i64
    };
    // Binary powering: result = Hⁿ · 2^exp.
    let mut result: Vec<f64> = (0..m * m)
        .map(|i| if i / m == i % m { 1.0 } else { 0.0 })
        .collect();
    let mut result_exp: i64 = 0;
    let mut base = hm;
    let mut base_exp: i64 = 0;
    let mut power = n;
    while power > 0 {
        if power & 1 == 1 {
            result = matmul(&result, &base);
            result_exp += base_exp + normalise(&mut result);
        }
        power >>= 1;
        if power > 0 {
            base = matmul(&base, &base);
            base_exp = 2 * base_exp + normalise(&mut base);
        }
    }
    // Multiply by n!/nⁿ = Π i/n, keeping the binary exponent apart.
    let mut s = result[(k - 1) * m + k - 1];
    let nf = n as f64;
    for i in 1..=n {
        s = s * i as f64 / nf;
        if s != 0.0 && s.abs() < 1e-140 {
            let e = s.abs().log2().floor() as i32;
            s *= 2f64.powi(-e);
            result_exp += e as i64;
        }
    }
    (s * 2f64.powi(result_exp.clamp(-2000, 2000) as i32)).clamp(0.0, 1.0)
}

/// `scipy.stats.kstwo.sf(d, n)` = P(D_n ≥ d) for the two-sided one-sample statistic.
pub fn kstwo_sf(d: f64, n: u64) -> anyhow::Result<f64> {
    if n == 0 {
        anyhow::bail!("kstwo needs n ≥ 1");
    }
    if d.is_nan() {
        return Ok(f64::NAN);
    }
    let nf = n as f64;
    if d >= 1.0 {
        return Ok(0.0);
    }
    if d <= 0.0 {
        return Ok(1.0);
    }
    let t = nf * d;
    if t <= 1.0 {
        if t <= 0.5 {
            return Ok(1.0);
        }
        // Ruben–Gambino: P(D_n < d) = n!/nⁿ (2t − 1)ⁿ for 1/(2n) ≤ d ≤ 1/n.
        let cdf = if n <= 140 {
            (1..=n)
                .map(|i| i as f64 / nf * (2.0 * t - 1.0))
                .product::<f64>()
        } else {
            use statrs::function::gamma::ln_gamma;
            (ln_gamma(nf + 1.0) - nf * nf.ln() + nf * (2.0 * t - 1.0).ln()).exp()
        };
        return Ok((1.0 - cdf).clamp(0.0, 1.0));
    }
    if t >= nf - 1.0 {
        return Ok((2.0 * (1.0 - d).powf(nf)).clamp(0.0, 1.0));
    }
    if d >= 0.5 {
        return Ok((2.0 * smirnov_sf(n, d)).clamp(0.0, 1.0));
    }
    let nxsq = t * d;
    if n <= 140 {
        if nxsq <= 4.0 {
            return Ok((1.0 - kolmogorov_cdf_durbin(n, d)).clamp(0.0, 1.0));
        }
        return Ok((2.0 * smirnov_sf(n, d)).clamp(0.0, 1.0));
    }
    if nxsq >= 370.0 {
        return Ok(0.0);
    }
    if nxsq >= 2.2 {
        return Ok((2.0 * smirnov_sf(n, d)).clamp(0.0, 1.0));
    }
    if n <= 100_000 && nf * d.powf(1.5) <= 1.4 {
        return Ok((1.0 - kolmogorov_cdf_durbin(n, d)).clamp(0.0, 1.0));
    }
    anyhow::bail!(
        "kstwo.sf(d = {d}, n = {n}) falls in the Pelz–Good region of scipy (n > 140, n·d² < 2.2, \
         n·d^1.5 > 1.4), which is not implemented"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durbin_matches_closed_forms_and_smirnov() {
        // Ruben–Gambino closed form at the lower end, t = n·d ∈ (1/2, 1].
        let (n, d) = (7u64, 0.12);
        let closed: f64 = (1..=n)
            .map(|i| i as f64 / 7.0 * (2.0 * 7.0 * d - 1.0))
            .product();
        assert!((kolmogorov_cdf_durbin(n, d) - closed).abs() < 1e-14);
        // Upper end: P(D_n ≥ d) = 2(1 − d)ⁿ for n·d ≥ n − 1.
        let (n, d) = (6u64, 0.9);
        assert!((1.0 - kolmogorov_cdf_durbin(n, d) - 2.0 * 0.1f64.powi(6)).abs() < 1e-14);
        // For d ≥ 1/2 the two-sided tail is exactly twice the one-sided one. (1 − cdf is only
        // accurate in absolute terms, which is why kstwo_sf uses the one-sided sum there.)
        for (n, d) in [(10u64, 0.55), (25, 0.6), (40, 0.5)] {
            let durbin = 1.0 - kolmogorov_cdf_durbin(n, d);
            let twice = 2.0 * smirnov_sf(n, d);
            assert!(
                (durbin - twice).abs() < 1e-14,
                "n = {n}, d = {d}: {durbin:e} vs {twice:e}"
            );
        }
    }

    #[test]
    fn smirnov_one_observation() {
        // n = 1: D⁺ = 1 − U, so P(D⁺ ≥ d) = 1 − d.
        for d in [0.1, 0.5, 0.9] {
            assert!((smirnov_sf(1, d) - (1.0 - d)).abs() < 1e-15);
        }
    }
}
