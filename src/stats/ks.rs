//! Two-sample Kolmogorov–Smirnov: `scipy.stats.ks_2samp` (scipy 1.17, docs/statistics.md §4) and the
//! pre-1.3 asymptotic p-value with Stephens' correction that the paper's notebook printed (§4b).

use super::{
    check_sample,
    distributions::{binom, kolmogorov_sf},
    kstwo::kstwo_sf,
    Alternative, TestResult,
};

/// `method=` of `ks_2samp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KsMethod {
    /// Exact when max(n1, n2) ≤ 10000, otherwise asymptotic.
    Auto,
    Exact,
    Asymp,
}

impl KsMethod {
    pub fn parse(s: &str) -> anyhow::Result<Self> {
        match s {
            "auto" => Ok(Self::Auto),
            "exact" => Ok(Self::Exact),
            "asymp" => Ok(Self::Asymp),
            other => {
                anyhow::bail!(
                    "unknown KS method {other:?}: expected \"auto\", \"exact\" or \"asymp\""
                )
            }
        }
    }
}

/// Result of `ks_2samp`: D, p, the sign of the extreme ECDF difference (+1: F1 − F2 is largest
/// above, −1: below) and which p-value path ran (an exact attempt may fall back to asymptotic).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KsResult {
    pub statistic: f64,
    pub pvalue: f64,
    pub statistic_sign: i8,
    pub method_used: KsMethod,
}

/// Largest scipy allows for `auto` to try the exact distribution.
const MAX_AUTO_N: usize = 10_000;

/// D+ = max(F1 − F2) and D− = clip(−min(F1 − F2), 0, 1) over the pooled values, with the
/// ECDFs computed as scipy does: count of values ≤ v (searchsorted right) divided by n — not
/// accumulated 1/n steps, so D is bit-identical to scipy's.
fn ecdf_extremes(x: &[f64], y: &[f64]) -> (f64, f64) {
    let mut xs = x.to_vec();
    let mut ys = y.to_vec();
    xs.sort_by(f64::total_cmp);
    ys.sort_by(f64::total_cmp);
    let (n1, n2) = (xs.len() as f64, ys.len() as f64);
    let mut max_diff = f64::NEG_INFINITY;
    let mut min_diff = f64::INFINITY;
    for &v in xs.iter().chain(&ys) {
        let f1 = xs.partition_point(|&e| e <= v) as f64 / n1;
        let f2 = ys.partition_point(|&e| e <= v) as f64 / n2;
        let d = f1 - f2;
        max_diff = max_diff.max(d);
        min_diff = min_diff.min(d);
    }
    (max_diff, (-min_diff).clamp(0.0, 1.0))
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Floor and ceiling of a/b for b > 0 (a may be negative).
fn floor_div(a: i64, b: i64) -> i64 {
    a.div_euclid(b)
}
fn ceil_div(a: i64, b: i64) -> i64 {
    -((-a).div_euclid(b))
}

/// P(D ≥ h/n) for n1 = n2 = n, two-sided: 2·A0(1 − A1(1 − A2(…))) by Horner from k = ⌊n/h⌋
/// down to 0, A_k = Π_{j<h} (n − kh − j)/(n + kh + j + 1) (the alternating reflection sum
/// with every term divided by C(2n, n), so there is no subtractive cancellation).
fn prob_outside_square(n: usize, h: usize) -> f64 {
    let (n, h) = (n as f64, h as f64);
    let mut p = 0.0;
    let mut k = (n / h).floor();
    while k >= 0.0 {
        let mut a_k = 1.0;
        let mut j = 0.0;
        while j < h {
            a_k = (n - k * h - j) * a_k / (n + k * h + j + 1.0);
            j += 1.0;
        }
        p = a_k * (1.0 - p);
        k -= 1.0;
    }
    2.0 * p
}

/// Two-sided P(D ≥ h/lcm) for n1 ≠ n2: Hodges' "inside" lattice-path recursion, carried as the
/// probability that a uniformly random path to (i, j) has already left the open band
/// |i/m − j/n| < h/lcm (Viehmann 2021), so no large binomials appear. Each column keeps only the
/// window of j inside the band; cells outside it have probability 1.
fn outer_prob_inside(m: usize, n: usize, g: usize, h: usize) -> f64 {
    let (m, n) = if m < n { (n, m) } else { (m, n) };
    let (mg, ng, h) = ((m / g) as i64, (n / g) as i64, h as i64);
    let n_i = n as i64;
    let mut lo: i64 = 0;
    let mut hi: i64 = ceil_div(h, mg).min(n_i + 1);
    let mut col = vec![0.0; (hi - lo) as usize];
    let mut next = Vec::with_capacity(n + 1);
    for i in 1..=m as i64 {
        let new_lo = (floor_div(ng * i - h, mg) + 1).max(0).min(n_i);
        let new_hi = ceil_div(ng * i + h, mg).min(n_i + 1);
        if new_hi <= new_lo {
            return 1.0;
        }
        next.clear();
        // Below the window the path has left the band (probability 1); at j = 0 nothing is below.
        let mut val = if new_lo == 0 { 0.0 } else { 1.0 };
        let fi = i as f64;
        for j in new_lo..new_hi {
            let left = if j >= lo && j < hi {
                col[(j - lo) as usize]
            } else {
                1.0
            };
            let fj = j as f64;
            // Paths into (i, j) come from (i−1, j) with weight i/(i+j) and from (i, j−1) with j/(i+j).
            val = (left * fi + val * fj) / (fi + fj);
            next.push(val);
        }
        std::mem::swap(&mut col, &mut next);
        lo = new_lo;
        hi = new_hi;
    }
    col[(n_i - lo) as usize]
}

/// Number of lattice paths from (0, 0) to (m, n) that touch m·y ≤ n·x − h·g (one-sided, Hodges'
/// treatment of Drion/Gnedenko/Korolyuk): first-passage counts B_j at the boundary points x_j,
/// then the number of completions from each. Float64 binomials; may overflow to inf.
fn count_paths_outside(m: usize, n: usize, g: usize, h: usize) -> f64 {
    let (m, n) = if m < n { (n, m) } else { (m, n) };
    let (mg, ng, hh) = ((m / g) as i64, (n / g) as i64, h as i64);
    let n_paths = n as i64 + floor_div(mg - hh, mg);
    if n_paths <= 0 {
        return binom((m + n) as u64, n as u64);
    }
    let lxj = n_paths as usize;
    // x_j: the first x at which the boundary is reached at height j.
    let xj: Vec<u64> = (0..lxj as i64)
        .map(|j| ((hh + mg * j + ng - 1) / ng) as u64)
        .collect();
    let mut b = vec![0.0; lxj];
    b[0] = 1.0;
    for j in 1..lxj {
        let mut bj = binom(xj[j] + j as u64, j as u64);
        for i in 0..j {
            bj -= binom(xj[j] - xj[i] + (j - i) as u64, (j - i) as u64) * b[i];
        }
        b[j] = bj;
    }
    let mut total = 0.0;
    for j in 0..lxj {
        let rest_x = (m as u64).saturating_sub(xj[j]);
        total += b[j] * binom(rest_x + (n - j) as u64, (n - j) as u64);
    }
    total
}

/// scipy's `_attempt_exact_2kssamp`: D is rounded to the lattice h/lcm(n1, n2) (and reported so);
/// `None` when the computation overflowed or left [0, 1], meaning "fall back to asymptotic".
fn exact_pvalue(n1: usize, n2: usize, d: f64, alternative: Alternative) -> (f64, Option<f64>) {
    let g = gcd(n1, n2);
    let lcm = (n1 / g) as f64 * n2 as f64;
    let h = (d * lcm).round_ties_even() as usize;
    let d = h as f64 / lcm;
    if h == 0 {
        return (d, Some(1.0));
    }
    let prob = match alternative {
        Alternative::TwoSided if n1 == n2 => prob_outside_square(n1, h),
        Alternative::TwoSided => outer_prob_inside(n1, n2, g, h),
        // One-sided, equal sizes: C(2n, n−h)/C(2n, n) as a product of h ratios.
        _ if n1 == n2 => (0..h)
            .map(|j| (n1 - j) as f64 / (n1 as f64 + j as f64 + 1.0))
            .product(),
        _ => {
            let paths = count_paths_outside(n1, n2, g, h);
            let all = binom((n1 + n2) as u64, n1 as u64);
            if !paths.is_finite() || paths > all || all.is_infinite() {
                return (d, None);
            }
            paths / all
        }
    };
    if prob.is_finite() && (0.0..=1.0).contains(&prob) {
        (d, Some(prob))
    } else {
        (d, None)
    }
}

/// Asymptotic p: two-sided `kstwo.sf(D, round(en))`, one-sided Hodges eq. 5.3;
/// en = m·n/(m + n) with m ≥ n.
fn asymptotic_pvalue(
    n1: usize,
    n2: usize,
    d: f64,
    alternative: Alternative,
) -> anyhow::Result<f64> {
    let (m, n) = (n1.max(n2) as f64, n1.min(n2) as f64);
    let en = m * n / (m + n);
    Ok(match alternative {
        Alternative::TwoSided => kstwo_sf(d, en.round_ties_even() as u64)?,
        _ => {
            let z = en.sqrt() * d;
            (-2.0 * z * z - 2.0 * z * (m + 2.0 * n) / (m * n * (m + n)).sqrt() / 3.0).exp()
        }
    })
}

/// `scipy.stats.ks_2samp(x, y, alternative, method)`.
///
/// two-sided D = max(D+, D−) (D− only when strictly larger), 'greater' D+, 'less' D−. The exact
/// path rounds D to a multiple of 1/lcm(n1, n2) and reports the rounded value; if it cannot be
/// evaluated in float64 it falls back to the asymptotic p (as scipy does, with a warning there).
/// Errors: empty samples, NaN values; the two-sided asymptotic path for round(en) > 140 outside
/// the regions `kstwo_sf` implements (see `kstwo.rs`).
pub fn ks_2samp(
    x: &[f64],
    y: &[f64],
    alternative: Alternative,
    method: KsMethod,
) -> anyhow::Result<KsResult> {
    check_sample("x", x)?;
    check_sample("y", y)?;
    let (n1, n2) = (x.len(), y.len());
    let (d_plus, d_minus) = ecdf_extremes(x, y);
    let (mut d, sign) = match alternative {
        Alternative::Less => (d_minus, -1),
        Alternative::TwoSided if d_minus > d_plus => (d_minus, -1),
        _ => (d_plus, 1),
    };
    let mut method_used = match method {
        KsMethod::Auto if n1.max(n2) <= MAX_AUTO_N => KsMethod::Exact,
        KsMethod::Auto => KsMethod::Asymp,
        // scipy switches a forced exact to asymptotic when lcm(n1, n2) would overflow int32.
        KsMethod::Exact
            if (n1 / gcd(n1, n2)) as f64 >= i32::MAX as f64 / (n2 / gcd(n1, n2)) as f64 =>
        {
            KsMethod::Asymp
        }
        m => m,
    };
    let mut pvalue = f64::NAN;
    if method_used == KsMethod::Exact {
        let (d_lattice, p) = exact_pvalue(n1, n2, d, alternative);
        d = d_lattice;
        match p {
            Some(p) => pvalue = p,
            None => method_used = KsMethod::Asymp,
        }
    }
    if method_used == KsMethod::Asymp {
        pvalue = asymptotic_pvalue(n1, n2, d, alternative)?;
    }
    Ok(KsResult {
        statistic: d,
        pvalue: pvalue.clamp(0.0, 1.0),
        statistic_sign: sign,
        method_used,
    })
}

/// The pre-1.3 `ks_2samp(x, y)` (two-sided only): D = max|F1 − F2| (not rounded),
/// p = Q_KS((√en + 0.12 + 0.11/√en)·D), en = n1n2/(n1 + n2), Q_KS = `special.kolmogorov`.
pub fn ks_2samp_legacy(x: &[f64], y: &[f64]) -> anyhow::Result<TestResult> {
    check_sample("x", x)?;
    check_sample("y", y)?;
    let (d_plus, d_minus) = ecdf_extremes(x, y);
    let d = d_plus.max(d_minus);
    let (n1, n2) = (x.len() as f64, y.len() as f64);
    let en = (n1 * n2 / (n1 + n2)).sqrt();
    Ok(TestResult {
        statistic: d,
        pvalue: kolmogorov_sf((en + 0.12 + 0.11 / en) * d),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over all C(m+n, m) interleavings: fraction with lattice D ≥ h/lcm.
    fn brute_force(m: usize, n: usize, h: usize, two_sided: bool) -> f64 {
        let lcm = m * n / gcd(m, n);
        let (mut hit, mut total) = (0u64, 0u64);
        for mask in 0u32..(1 << (m + n)) {
            if mask.count_ones() as usize != m {
                continue;
            }
            let (mut i, mut j, mut extreme) = (0i64, 0i64, 0i64);
            for pos in 0..(m + n) {
                if mask & (1 << pos) != 0 {
                    i += 1
                } else {
                    j += 1
                }
                // (i/m − j/n)·lcm as an integer
                let diff = i * (lcm / m) as i64 - j * (lcm / n) as i64;
                extreme = extreme.max(if two_sided { diff.abs() } else { diff });
            }
            total += 1;
            if extreme >= h as i64 {
                hit += 1;
            }
        }
        hit as f64 / total as f64
    }

    #[test]
    fn exact_recursions_match_enumeration() {
        for (m, n) in [(5, 5), (4, 7), (6, 9), (3, 8)] {
            let g = gcd(m, n);
            let lcm = m * n / g;
            for h in 1..=lcm {
                let two = if m == n {
                    prob_outside_square(m, h / (lcm / m))
                } else {
                    outer_prob_inside(m, n, g, h)
                };
                if m == n && h % (lcm / m) != 0 {
                    continue;
                }
                assert!(
                    (two - brute_force(m, n, h, true)).abs() < 1e-13,
                    "two-sided {m} {n} {h}"
                );
                if m != n {
                    let one = count_paths_outside(m, n, g, h) / binom((m + n) as u64, m as u64);
                    assert!(
                        (one - brute_force(m, n, h, false)).abs() < 1e-13,
                        "one-sided {m} {n} {h}"
                    );
                }
            }
        }
    }

    #[test]
    fn identical_samples_give_d_zero_p_one() {
        let x = [1.0, 2.0, 3.0];
        let r = ks_2samp(&x, &x, Alternative::Less, KsMethod::Auto).unwrap();
        assert_eq!((r.statistic, r.pvalue, r.statistic_sign), (0.0, 1.0, -1));
        let r = ks_2samp(&[1.0], &[2.0], Alternative::TwoSided, KsMethod::Auto).unwrap();
        assert_eq!((r.statistic, r.pvalue), (1.0, 1.0));
        assert!(ks_2samp(&[], &x, Alternative::TwoSided, KsMethod::Auto).is_err());
    }
}
