//! Student's t tail and quantile to a few ulp, for the bounds of confidence intervals
//! (docs/statistics.md §13).
//!
//! A bound estimate + q·se that lies near 0 cancels: its relative error is that of q times
//! |q·se|/|bound|, so q must agree with scipy's `stdtrit` (accurate to ~1e-15) far better than
//! the p-value tail `distributions::t_sf` does (statrs' incomplete beta, ~1e-13 at 100 degrees
//! of freedom, where the continued fraction's first denominators cancel for x near 1). Here
//! P(T > t) = I_x(ν/2, 1/2)/2 with x = ν/(ν + t²) is evaluated with the continued fraction in
//! double-double arithmetic (no cancellation left), the prefactor x^a·y^b/B(a, b) from
//! ln Γ(a + 1/2) − ln Γ(a) by Stirling's series (no difference of large ln Γ values), and the
//! quantile by Newton steps on that tail.

use statrs::distribution::{Continuous, ContinuousCDF, StudentsT};

/// An unevaluated sum hi + lo with |lo| ≤ ulp(hi)/2: about 32 significant digits.
#[derive(Debug, Clone, Copy)]
struct Dd {
    hi: f64,
    lo: f64,
}

impl Dd {
    fn from(v: f64) -> Self {
        Dd { hi: v, lo: 0.0 }
    }

    /// hi + lo renormalised, assuming |hi| ≥ |lo|.
    fn quick(hi: f64, lo: f64) -> Self {
        let s = hi + lo;
        Dd {
            hi: s,
            lo: lo - (s - hi),
        }
    }

    /// The exact sum of two f64.
    fn sum(a: f64, b: f64) -> Self {
        let s = a + b;
        let bb = s - a;
        Dd {
            hi: s,
            lo: (a - (s - bb)) + (b - bb),
        }
    }

    /// The exact product of two f64 (one fused multiply-add gives the rounding error).
    fn prod(a: f64, b: f64) -> Self {
        let p = a * b;
        Dd {
            hi: p,
            lo: a.mul_add(b, -p),
        }
    }

    fn add(self, o: Dd) -> Dd {
        let s = Dd::sum(self.hi, o.hi);
        let t = Dd::sum(self.lo, o.lo);
        let s = Dd::quick(s.hi, s.lo + t.hi);
        Dd::quick(s.hi, s.lo + t.lo)
    }

    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    fn mul(self, o: Dd) -> Dd {
        let p = Dd::prod(self.hi, o.hi);
        Dd::quick(p.hi, p.lo + (self.hi * o.lo + self.lo * o.hi))
    }

    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.add(o.mul(Dd::from(q1)).neg());
        let q2 = r.hi / o.hi;
        let r = r.add(o.mul(Dd::from(q2)).neg());
        let q3 = r.hi / o.hi;
        Dd::quick(q1, q2).add(Dd::from(q3))
    }

    fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// ln(Γ(a + 1/2)/Γ(a)) for a > 0, to about 1 ulp: for a ≥ 15 Stirling's series of the
/// difference, a·ln(1 + 1/(2a)) + ln(a)/2 − 1/2 + S(a + 1/2) − S(a), whose terms are all small
/// (the ln Γ values themselves never appear); smaller a are first raised by the recurrence
/// Γ(a + 1/2)/Γ(a) = Γ(a + 3/2)/Γ(a + 1) · (a + 1/2)/a, its factors multiplied in double-double.
fn ln_gamma_ratio_half(a: f64) -> f64 {
    let mut a = a;
    let mut factor = Dd::from(1.0);
    while a < 15.0 {
        factor = factor.mul(Dd::from(a).div(Dd::sum(a, 0.5)));
        a += 1.0;
    }
    // Stirling's correction S(z) = ln Γ(z) − (z − 1/2)ln z + z − ln(2π)/2 to the z⁻¹¹ term:
    // the next term is below 1e-15 at z = 15 and cancels further in the difference.
    let s = |z: f64| {
        let z2 = z * z;
        (1.0 / 12.0
            - (1.0 / 360.0
                - (1.0 / 1260.0
                    - (1.0 / 1680.0 - (1.0 / 1188.0 - 691.0 / 360360.0 / z2) / z2) / z2)
                    / z2)
                / z2)
            / z
    };
    let stirling = a * (0.5 / a).ln_1p() + 0.5 * a.ln() - 0.5 + (s(a + 0.5) - s(a));
    stirling + factor.hi.ln() + factor.lo / factor.hi
}

/// The continued fraction of I_x(a, b) (Numerical Recipes' `betacf`, modified Lentz) in
/// double-double: I_x(a, b) = x^a·(1 − x)^b/(a·B(a, b)) · cf. It converges for every x < 1,
/// slowly above x = (a + 1)/(a + b + 2), where double precision would lose digits to the
/// cancelling denominators; in double-double it does not.
fn beta_cf(a: f64, b: f64, x: Dd) -> Dd {
    const TINY: f64 = 1e-300;
    let guard = |v: Dd| if v.hi.abs() < TINY { Dd::from(TINY) } else { v };
    let one = Dd::from(1.0);
    let (qab, qap, qam) = (Dd::sum(a, b), Dd::sum(a, 1.0), Dd::sum(a, -1.0));
    let mut c = one;
    let mut d = guard(one.add(qab.mul(x).div(qap).neg()));
    d = one.div(d);
    let mut h = d;
    for m in 1..20_000 {
        let mf = m as f64;
        let m2 = 2.0 * mf;
        // Even step: m(b − m)x / ((a − 1 + 2m)(a + 2m)).
        let aa = Dd::from(mf)
            .mul(Dd::sum(b, -mf))
            .mul(x)
            .div(qam.add(Dd::from(m2)).mul(Dd::sum(a, m2)));
        d = one.div(guard(one.add(aa.mul(d))));
        c = guard(one.add(aa.div(c)));
        h = h.mul(d).mul(c);
        // Odd step: −(a + m)(a + b + m)x / ((a + 2m)(a + 1 + 2m)).
        let aa = Dd::sum(a, mf)
            .mul(qab.add(Dd::from(mf)))
            .mul(x)
            .div(Dd::sum(a, m2).mul(qap.add(Dd::from(m2))))
            .neg();
        d = one.div(guard(one.add(aa.mul(d))));
        c = guard(one.add(aa.div(c)));
        let delta = d.mul(c);
        h = h.mul(delta);
        if (delta.hi - 1.0).abs() + delta.lo.abs() <= 1e-17 {
            break;
        }
    }
    h
}

/// P(T > t) for t ≥ 0 and ν > 0 degrees of freedom, to a few ulp.
fn t_sf_accurate(t: f64, nu: f64) -> f64 {
    let a = nu / 2.0;
    let t2 = Dd::prod(t, t);
    let denom = Dd::from(nu).add(t2);
    let x = Dd::from(nu).div(denom);
    let y = t2.div(denom);
    // ln x^a = −a·ln(1 + t²/ν), with t²/ν carried in double-double into ln1p.
    let z = t2.div(Dd::from(nu));
    let ln_x = -(z.hi.ln_1p() + z.lo / (1.0 + z.hi));
    let a_ln_x = Dd::prod(a, ln_x);
    let exponent = Dd::from(ln_gamma_ratio_half(a)).add(a_ln_x);
    // x^a·y^(1/2)/B(a, 1/2) = exp(ln Γ(a + 1/2) − ln Γ(a) + a ln x)·√y/√π.
    let sqrt_y = y.hi.sqrt() * (1.0 + y.lo / (2.0 * y.hi));
    let prefactor = exponent.hi.exp() * (1.0 + exponent.lo) * sqrt_y / std::f64::consts::PI.sqrt();
    if t >= 1.0 {
        // The tail itself from the fraction of I_x(a, 1/2), however slowly it converges.
        0.5 * prefactor * beta_cf(a, 0.5, x).to_f64() / a
    } else {
        // Near the centre I_x(a, 1/2) = 1 − I_y(1/2, a) converges fast, and the complement of
        // a value below ~0.6 costs less than one bit.
        let i_y = Dd::from(prefactor)
            .mul(beta_cf(0.5, a, y))
            .div(Dd::from(0.5));
        0.5 * Dd::from(1.0).add(i_y.neg()).to_f64()
    }
}

/// Quantile of Student's t, `scipy.special.stdtrit(df, p)`: ±∞ at p = 0 and 1, NaN for NaN
/// arguments, p outside [0, 1] or df ≤ 0.
///
/// statrs' `inverse_cdf` gives the start; Newton steps on ln P(T > x) with the accurate tail
/// above refine it until the step is below 4 ulp, so the quantile is as accurate as that tail
/// (the logarithm keeps the steps well-behaved far in the heavy tails of small df).
pub(crate) fn t_ppf(p: f64, df: f64) -> f64 {
    if p.is_nan() || df.is_nan() || df <= 0.0 || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        -t_upper_quantile(p, df)
    } else {
        // 1 − p is exact for p ≥ 1/2.
        t_upper_quantile(1.0 - p, df)
    }
}

/// The x > 0 with P(T > x) = q, for 0 ≤ q < 1/2 (+inf at q = 0).
fn t_upper_quantile(q: f64, df: f64) -> f64 {
    if q == 0.0 {
        return f64::INFINITY;
    }
    let Ok(dist) = StudentsT::new(0.0, 1.0, df) else {
        return f64::NAN;
    };
    let mut x = -dist.inverse_cdf(q);
    if !(x.is_finite() && x > 0.0) {
        x = 1.0;
    }
    let ln_q = q.ln();
    for _ in 0..100 {
        let sf = t_sf_accurate(x, df);
        let step = (sf.ln() - ln_q) * sf / dist.pdf(x);
        // A step that would leave x > 0 is replaced by halving x (statrs' start is within a few
        // digits, so this only guards against a bad start).
        let next = if x + step > 0.0 { x + step } else { x / 2.0 };
        if !next.is_finite() {
            break;
        }
        let done = (next - x).abs() <= 4.0 * f64::EPSILON * x;
        x = next;
        if done {
            break;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_ratio_is_exact_for_integers() {
        // Γ(n + 1/2)/Γ(n) = (2n)!·√π/(4ⁿ·n!·(n − 1)!): n = 1 gives √π/2, n = 2 gives 3√π/4,
        // and for large a the ratio is √a(1 − 1/(8a) + 1/(128a²) + O(a⁻³)).
        let sqrt_pi = std::f64::consts::PI.sqrt();
        assert!((ln_gamma_ratio_half(1.0) - (sqrt_pi / 2.0).ln()).abs() < 4e-16);
        assert!((ln_gamma_ratio_half(2.0) - (0.75 * sqrt_pi).ln()).abs() < 4e-16);
        assert!((ln_gamma_ratio_half(0.5) - (1.0 / sqrt_pi).ln()).abs() < 4e-16);
        let a: f64 = 1e6;
        let approx = 0.5 * a.ln() + (-1.0 / (8.0 * a) + 1.0 / (128.0 * a * a)).ln_1p();
        assert!((ln_gamma_ratio_half(a) - approx).abs() < 1e-15);
    }

    #[test]
    fn tails_match_closed_forms() {
        // ν = 1 (Cauchy): P(T > t) = atan(1/t)/π; ν = 2: (1 − t/√(2 + t²))/2, written without
        // cancellation as 1/(√(2 + t²)(√(2 + t²) + t)). Far in the tail the rounding of the
        // exponent ln x^a (about −18 at t = 1e4) sets the error: ~10 ulp.
        for t in [0.01f64, 0.4, 0.999, 1.0, 1.7, 3.0, 40.0, 1e4] {
            let cauchy = (1.0 / t).atan() / std::f64::consts::PI;
            let r = (2.0 + t * t).sqrt();
            let nu2 = 1.0 / (r * (r + t));
            assert!(
                ((t_sf_accurate(t, 1.0) - cauchy) / cauchy).abs() < 3e-15,
                "t = {t}"
            );
            assert!(
                ((t_sf_accurate(t, 2.0) - nu2) / nu2).abs() < 3e-15,
                "t = {t}"
            );
        }
    }

    #[test]
    fn quantiles_match_scipy() {
        // df = 1: the p-quantile is −1/tan(πp) (well conditioned in the lower tail).
        for p in [1e-12, 0.001, 0.025, 0.3, 0.7, 0.975] {
            let exact = -1.0 / (std::f64::consts::PI * p).tan();
            assert!(((t_ppf(p, 1.0) - exact) / exact).abs() < 1e-14, "p = {p}");
        }
        // df = 2: (2p − 1)/√(2p(1 − p)).
        for p in [1e-9f64, 0.025, 0.2, 0.9] {
            let exact = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
            assert!(((t_ppf(p, 2.0) - exact) / exact).abs() < 1e-14, "p = {p}");
        }
        // scipy.special.stdtrit(df, 0.025) and (df, 0.995).
        for (df, lo, hi) in [
            (3.5, -2.9400886379827296, 5.085702223091256),
            (29.0, -2.045229642132704, 2.756385903670605),
            (1e3, -1.9623390808264085, 2.580754698065951),
            (1e5, -1.95998770753461, 2.575878469908375),
        ] {
            let (a, b) = (t_ppf(0.025, df), t_ppf(0.995, df));
            assert!(((a - lo) / lo).abs() < 3e-15, "df {df}: {a} vs {lo}");
            assert!(((b - hi) / hi).abs() < 3e-15, "df {df}: {b} vs {hi}");
        }
        assert_eq!(t_ppf(0.0, 3.0), f64::NEG_INFINITY);
        assert_eq!(t_ppf(1.0, 3.0), f64::INFINITY);
        assert!(t_ppf(0.5, 0.0).is_nan() && t_ppf(1.5, 3.0).is_nan());
    }
}
