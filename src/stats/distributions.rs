//! Survival functions used by the tests, each evaluated directly in the tail (never `1 − cdf`
//! where the tail is small), with scipy's conventions for NaN and infinite arguments.
//!
//! * F and Student t: the regularised incomplete beta of statrs (`beta_reg`), called with the
//!   tail argument computed without cancellation. Relative accuracy is about
//!   `eps · lnΓ(a + b)` (statrs forms the prefactor from lnΓ differences): ~5e-13 at the paper's
//!   Levene p = 3e-75, and still below 1e-10 for degrees of freedom up to ~1e5.
//! * Normal: `ndtr` exactly as cephes/xsf computes it, on cephes' own `erf`/`erfc` rational
//!   approximations (so tail p-values such as the paper's Mann–Whitney p = 5.274820743446428e-100
//!   agree with scipy to the last bit; a correctly rounded erfc differs there by ~15 ulp, because
//!   cephes forms exp(−x²) from the rounded x²). statrs' normal tail is only ~5e-11 relative.
//! * Kolmogorov limit distribution (`scipy.special.kolmogorov`): van Mulbregt's two series with
//!   the same cut-over (0.82) as xsf.

use statrs::function::beta::beta_reg;

/// Regularised incomplete beta I_x(a, b), NaN outside its domain instead of a panic.
fn beta_reg_or_nan(a: f64, b: f64, x: f64) -> f64 {
    if !(a > 0.0 && b > 0.0 && (0.0..=1.0).contains(&x)) || a.is_infinite() || b.is_infinite() {
        return f64::NAN;
    }
    beta_reg(a, b, x)
}

/// Survival function of the F distribution, `scipy.special.fdtrc(dfn, dfd, x)` = P(F > x).
/// NaN for NaN input or non-positive degrees of freedom (scipy gives NaN there too).
pub fn f_sf(x: f64, dfn: f64, dfd: f64) -> f64 {
    if x.is_nan() || dfn.is_nan() || dfd.is_nan() || dfn <= 0.0 || dfd <= 0.0 {
        return f64::NAN;
    }
    if x <= 0.0 {
        return 1.0;
    }
    if x.is_infinite() {
        return 0.0;
    }
    // P(F > x) = I_{dfd/(dfd + dfn·x)}(dfd/2, dfn/2); this argument has no cancellation for large x.
    beta_reg_or_nan(dfd / 2.0, dfn / 2.0, dfd / (dfd + dfn * x))
}

/// Survival function of Student's t with `df` degrees of freedom (non-integer allowed),
/// P(T > t) = `scipy.special.stdtr(df, -t)`.
pub fn t_sf(t: f64, df: f64) -> f64 {
    if t.is_nan() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    if t == f64::INFINITY {
        return 0.0;
    }
    if t == f64::NEG_INFINITY {
        return 1.0;
    }
    // Half the two-sided tail: P(|T| > |t|) = I_{df/(df+t²)}(df/2, 1/2).
    let tail = 0.5 * beta_reg_or_nan(df / 2.0, 0.5, df / (df + t * t));
    if t > 0.0 {
        tail
    } else {
        1.0 - tail
    }
}

/// Cumulative distribution function of Student's t, `scipy.special.stdtr(df, t)`.
pub fn t_cdf(t: f64, df: f64) -> f64 {
    t_sf(-t, df)
}

/// Standard normal CDF Φ(a), computed as cephes/xsf `ndtr` does: `0.5 + 0.5·erf(a/√2)` for
/// |a| < 1, otherwise `0.5·erfc(|a|/√2)` (reflected for a > 0). The lower tail therefore keeps
/// full relative precision down to ~1e-308.
pub fn ndtr(a: f64) -> f64 {
    if a.is_nan() {
        return f64::NAN;
    }
    let x = a * std::f64::consts::FRAC_1_SQRT_2;
    let z = x.abs();
    if z < std::f64::consts::FRAC_1_SQRT_2 {
        0.5 + 0.5 * cephes_erf(x)
    } else {
        let y = 0.5 * cephes_erfc(z);
        if x > 0.0 {
            1.0 - y
        } else {
            y
        }
    }
}

/// cephes `polevl`: c[0]·xᴺ + … + c[N], by Horner's rule.
fn polevl(x: f64, c: &[f64]) -> f64 {
    c[1..].iter().fold(c[0], |acc, &ci| acc * x + ci)
}

/// cephes `p1evl`: the same with an implied leading coefficient 1.
fn p1evl(x: f64, c: &[f64]) -> f64 {
    c[1..].iter().fold(x + c[0], |acc, &ci| acc * x + ci)
}

// Coefficients of cephes' erf/erfc (Moshier), as scipy's cephes and xsf use them.
#[allow(clippy::excessive_precision)] // the published digits, kept as printed
const ERFC_P: [f64; 9] = [
    2.46196981473530512524E-10,
    5.64189564831068821977E-1,
    7.46321056442269912687E0,
    4.86371970985681366614E1,
    1.96520832956077098242E2,
    5.26445194995477358631E2,
    9.34528527171957607540E2,
    1.02755188689515710272E3,
    5.57535335369399327526E2,
];
#[allow(clippy::excessive_precision)] // the published digits, kept as printed
const ERFC_Q: [f64; 8] = [
    1.32281951154744992508E1,
    8.67072140885989742329E1,
    3.54937778887819891062E2,
    9.75708501743205489753E2,
    1.82390916687909736289E3,
    2.24633760818710981792E3,
    1.65666309194161350182E3,
    5.57535340817727675546E2,
];
#[allow(clippy::excessive_precision)] // the published digits, kept as printed
const ERFC_R: [f64; 6] = [
    5.64189583547755073984E-1,
    1.27536670759978104416E0,
    5.01905042251180477414E0,
    6.16021097993053585195E0,
    7.40974269950448939160E0,
    2.97886665372100240670E0,
];
#[allow(clippy::excessive_precision)] // the published digits, kept as printed
const ERFC_S: [f64; 6] = [
    2.26052863220117276590E0,
    9.39603524938001434673E0,
    1.20489539808096656605E1,
    1.70814450747565897222E1,
    9.60896809063285878198E0,
    3.36907645100081516050E0,
];
#[allow(clippy::excessive_precision)] // the published digits, kept as printed
const ERF_T: [f64; 5] = [
    9.60497373987051638749E0,
    9.00260197203842689217E1,
    2.23200534594684319226E3,
    7.00332514112805075473E3,
    5.55923013010394962768E4,
];
#[allow(clippy::excessive_precision)] // the published digits, kept as printed
const ERF_U: [f64; 5] = [
    3.35617141647503099647E1,
    5.21357949780152679795E2,
    4.59432382970980127987E3,
    2.26290000613890934246E4,
    4.92673942608635921086E4,
];
/// cephes MAXLOG = ln(DBL_MAX).
#[allow(clippy::excessive_precision)] // the published digits, kept as printed
const MAXLOG: f64 = 7.09782712893383996843E2;

/// cephes `erfc`: 1 − erf for |a| < 1, else exp(−a²)·P(|a|)/Q(|a|) (two ranges, split at 8).
fn cephes_erfc(a: f64) -> f64 {
    if a.is_nan() {
        return f64::NAN;
    }
    let x = a.abs();
    if x < 1.0 {
        return 1.0 - cephes_erf(a);
    }
    let z = -a * a;
    let under = if a < 0.0 { 2.0 } else { 0.0 };
    if z < -MAXLOG {
        return under;
    }
    let z = z.exp();
    let (p, q) = if x < 8.0 {
        (polevl(x, &ERFC_P), p1evl(x, &ERFC_Q))
    } else {
        (polevl(x, &ERFC_R), p1evl(x, &ERFC_S))
    };
    let mut y = (z * p) / q;
    if a < 0.0 {
        y = 2.0 - y;
    }
    if y != 0.0 {
        y
    } else {
        under
    }
}

/// cephes `erf`: x·T(x²)/U(x²) for |x| ≤ 1, else 1 − erfc(x).
fn cephes_erf(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return -cephes_erf(-x);
    }
    if x > 1.0 {
        return 1.0 - cephes_erfc(x);
    }
    let z = x * x;
    x * polevl(z, &ERF_T) / p1evl(z, &ERF_U)
}

/// Standard normal survival function, `scipy.stats.norm.sf(z)` = `ndtr(-z)`.
pub fn norm_sf(z: f64) -> f64 {
    ndtr(-z)
}

/// Survival function of the Kolmogorov limit distribution, `scipy.special.kolmogorov(x)`
/// = P(K > x) = 2 Σ_{k≥1} (−1)^{k−1} exp(−2k²x²).
///
/// For x ≤ 0.82 (about the median) the CDF is summed with the theta-function form
/// √(2π)/x · Σ_{k≥1} exp(−(2k−1)²π²/(8x²)) and the complement is taken; above it the tail
/// series is summed directly. Whichever branch runs computes the smaller of tail and body, so
/// the complement costs no cancellation.
pub fn kolmogorov_sf(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    // Below π/√(8·746) every term of the theta series underflows: the CDF is 0.
    let underflow_x = std::f64::consts::PI / (8.0_f64 * 746.0).sqrt();
    if x <= underflow_x {
        return 1.0;
    }
    if x <= 0.82 {
        // u = exp(−π²/(8x²)); CDF = w·u·(1 + u⁸ + u²⁴ + u⁴⁸ + …), exponents (2k−1)² − 1.
        let w = (2.0 * std::f64::consts::PI).sqrt() / x;
        let u = (-std::f64::consts::PI * std::f64::consts::PI / (8.0 * x * x)).exp();
        let u8 = u.powi(8);
        // In powers of u⁸ the exponents are 0, 1, 3, 6, 10 (triangular numbers). Horner:
        // 1 + u⁸(1 + u¹⁶(1 + u²⁴(1 + u³²))). At x = 0.82, u⁸ ≈ 4e-7, so the next term (u¹²⁰) is far
        // below 1e-17.
        let mut s = 1.0;
        for step in [4, 3, 2, 1] {
            s = 1.0 + u8.powi(step) * s;
        }
        let cdf = (w * u * s).clamp(0.0, 1.0);
        (1.0 - cdf).clamp(0.0, 1.0)
    } else {
        // v = exp(−2x²); SF = 2(v − v⁴ + v⁹ − v¹⁶ + …) = 2v(1 − v³(1 − v⁵(1 − v⁷(1 − …)))).
        // At x > 0.82, v < 0.27: the first omitted term v³⁶ is < 1e-20 relative to v.
        let v = (-2.0 * x * x).exp();
        let mut p = 1.0;
        for odd in [9, 7, 5, 3] {
            p = 1.0 - v.powi(odd) * p;
        }
        (2.0 * v * p).clamp(0.0, 1.0)
    }
}

/// Binomial coefficient C(n, k) as f64 (product form, ≤ ~k ulps); +inf on overflow.
pub fn binom(n: u64, k: u64) -> f64 {
    if k > n {
        return 0.0;
    }
    let k = k.min(n - k);
    // Exact integer arithmetic while it fits (correctly rounded result), then floats.
    let mut exact: u128 = 1;
    for i in 1..=k {
        match exact.checked_mul((n - k + i) as u128) {
            Some(v) => exact = v / i as u128,
            None => {
                let mut r = exact as f64;
                for j in i..=k {
                    r = r * (n - k + j) as f64 / j as f64;
                }
                return r;
            }
        }
    }
    exact as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ndtr_symmetry_and_known_values() {
        // Φ(0) = 1/2 exactly; Φ(−a) + Φ(a) = 1.
        assert_eq!(ndtr(0.0), 0.5);
        for a in [0.3, 1.0, 1.7, 3.2] {
            assert!((ndtr(-a) + ndtr(a) - 1.0).abs() < 1e-16);
        }
        // Mills-ratio asymptotics at z = 30: Φ(−z) ≈ φ(z)/z·(1 − 1/z² + 3/z⁴ − 15/z⁶).
        let z: f64 = 30.0;
        let phi = (-z * z / 2.0).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let approx = phi / z * (1.0 - 1.0 / z.powi(2) + 3.0 / z.powi(4) - 15.0 / z.powi(6));
        assert!(((norm_sf(z) - approx) / approx).abs() < 1e-9);
    }

    #[test]
    fn kolmogorov_branches_agree_at_cutover() {
        // Both series are exact; evaluate the tail series explicitly on the low side of 0.82.
        for x in [0.6, 0.7, 0.8, 0.82, 0.83, 1.0] {
            let direct: f64 = (1..200)
                .map(|k| {
                    let k = k as f64;
                    2.0 * (if k as i64 % 2 == 1 { 1.0 } else { -1.0 })
                        * (-2.0 * k * k * x * x).exp()
                })
                .sum();
            assert!((kolmogorov_sf(x) - direct).abs() < 1e-15, "x = {x}");
        }
        assert_eq!(kolmogorov_sf(0.0), 1.0);
    }

    #[test]
    fn t_and_f_tails_relations() {
        // t² with df is F(1, df): P(|T| > t) = P(F > t²).
        for (t, df) in [(2.5, 7.0), (4.24, 40.0), (0.3, 22.02)] {
            let two_sided = 2.0 * t_sf(t, df);
            assert!(((two_sided - f_sf(t * t, 1.0, df)) / two_sided).abs() < 1e-13);
        }
        // df = 1 is Cauchy: P(T > t) = 1/2 − atan(t)/π.
        let t: f64 = 3.0;
        assert!((t_sf(t, 1.0) - (0.5 - t.atan() / std::f64::consts::PI)).abs() < 1e-15);
        assert!(f_sf(f64::NAN, 1.0, 2.0).is_nan());
        assert!(f_sf(1.0, 1.0, 0.0).is_nan());
    }

    #[test]
    fn binom_exact_and_large() {
        assert_eq!(binom(10, 3), 120.0);
        assert_eq!(binom(60, 30), 118264581564861424.0);
        let big = binom(1000, 500);
        // lnC(1000,500) = 689.4672... (Stirling with corrections); check the magnitude only.
        assert!((big.ln() - 689.467_2).abs() < 1e-3);
    }
}
