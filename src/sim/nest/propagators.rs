//! Exact one-step propagators of `iaf_psc_alpha` (docs/nest.md §6; Rotter & Diesmann 1999).
//!
//! Arithmetic follows NEST's own expression forms (`iaf_psc_alpha::pre_run_hook`,
//! `IAFPropagatorAlpha::evaluate`), which are the formulas of docs/nest.md §6 evaluated in a fixed order:
//! `exp(-h/tau_s)` for P11/P22, `exp(-h * (1/tau_s))` inside P31/P32, and
//! `inv_beta = (tau_m - tau_s)/(tau_s tau_m)` (= 1/tau_s − 1/tau_m).

use super::params::{IafPscAlphaParams, TimeGrid};

/// NEST's `IAFPropagator::NUMERICAL_STABILITY_FACTOR_`: the regular P31 is used only if
/// h > 1e-7 · tau_m² / |tau_m − tau_s|.
const NUMERICAL_STABILITY_FACTOR: f64 = 1e-7;

/// Propagators of one synapse channel (ex or in) for step h.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynapsePropagators {
    /// dI → dI: exp(−h/τs).
    pub p11: f64,
    /// dI → I: h·exp(−h/τs).
    pub p21: f64,
    /// I → I: exp(−h/τs).
    pub p22: f64,
    /// dI → V.
    pub p31: f64,
    /// I → V.
    pub p32: f64,
    /// Jump of dI per pA of arriving weight: e/τs (so that the current peaks at the weight).
    pub psc_jump_per_pa: f64,
    /// True if the τm ≈ τs fallback was used for P31 resp. P32.
    pub p31_singular: bool,
    pub p32_singular: bool,
}

impl SynapsePropagators {
    pub fn new(h_ms: f64, tau_syn_ms: f64, tau_m_ms: f64, c_m_pf: f64) -> Self {
        let p11 = (-h_ms / tau_syn_ms).exp();
        let (p31, p32, p31_singular, p32_singular) =
            alpha_p31_p32(h_ms, tau_syn_ms, tau_m_ms, c_m_pf);
        SynapsePropagators {
            p11,
            p21: h_ms * p11,
            p22: p11,
            p31,
            p32,
            psc_jump_per_pa: 1.0 * std::f64::consts::E / tau_syn_ms,
            p31_singular,
            p32_singular,
        }
    }
}

/// P31 and P32 as NEST computes them, with the two independent singular fallbacks:
/// P32 falls back to h/C·e^{−h/τm} if the regular value is not a positive normal number;
/// P31 falls back to h²/(2C)·e^{−h/τm} if h ≤ 1e-7 τm²/|τm − τs|.
fn alpha_p31_p32(h: f64, tau_s: f64, tau_m: f64, c_m: f64) -> (f64, f64, bool, bool) {
    let h_min_regular = NUMERICAL_STABILITY_FACTOR * tau_m * tau_m / (tau_m - tau_s).abs();
    let beta = tau_s * tau_m / (tau_m - tau_s);
    let gamma = beta / c_m;
    let inv_tau_syn = 1.0 / tau_s;
    let inv_tau_m = 1.0 / tau_m;
    let inv_c_m = 1.0 / c_m;
    let inv_beta = (tau_m - tau_s) / (tau_s * tau_m);

    let exp_h_tau_syn = (-h * inv_tau_syn).exp();
    let expm1_h_tau = (h * inv_beta).exp_m1();
    let p32_regular = gamma * exp_h_tau_syn * expm1_h_tau;
    let exp_h_tau_m = (-h * inv_tau_m).exp();
    let (p32, p32_singular) = if p32_regular.is_normal() && p32_regular > 0.0 {
        (p32_regular, false)
    } else {
        (h * inv_c_m * exp_h_tau_m, true)
    };
    let (p31, p31_singular) = if h > h_min_regular {
        (gamma * exp_h_tau_syn * (beta * expm1_h_tau - h), false)
    } else {
        (0.5 * h * h * inv_c_m * exp_h_tau_m, true)
    };
    (p31, p32, p31_singular, p32_singular)
}

/// Everything the per-step update needs, computed once per run (NEST's `Variables_`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Propagators {
    pub ex: SynapsePropagators,
    pub inh: SynapsePropagators,
    /// I_e/y0 → V: −(τm/C)·expm1(−h/τm).
    pub p30: f64,
    /// expm1(−h/τm); V is propagated as V + expm1_m·V (P33 = 1 + expm1_m, never formed).
    pub expm1_m: f64,
    /// t_ref in whole steps, NEST's `Time(Time::ms(t_ref)).get_steps()`.
    pub refractory_steps: u32,
    /// V_th − E_L, V_reset − E_L and V_min − E_L (−∞ if unset): NEST keeps V relative to E_L.
    pub theta_rel_mv: f64,
    pub v_reset_rel_mv: f64,
    pub v_min_rel_mv: f64,
}

impl Propagators {
    pub fn new(params: &IafPscAlphaParams, grid: &TimeGrid) -> Self {
        let h = grid.dt_ms;
        let tau_m = params.tau_m_ms;
        let c_m = params.c_m_pf;
        let expm1_m = (-h / tau_m).exp_m1();
        let refr = grid
            .refractory_steps(params.t_ref_ms)
            .clamp(0, u32::MAX as i64) as u32;
        Propagators {
            ex: SynapsePropagators::new(h, params.tau_syn_ex_ms, tau_m, c_m),
            inh: SynapsePropagators::new(h, params.tau_syn_in_ms, tau_m, c_m),
            p30: -tau_m / c_m * (-h / tau_m).exp_m1(),
            expm1_m,
            refractory_steps: refr,
            theta_rel_mv: params.v_th_mv - params.e_l_mv,
            v_reset_rel_mv: params.v_reset_mv - params.e_l_mv,
            v_min_rel_mv: params
                .v_min_mv
                .map_or(f64::NEG_INFINITY, |v| v - params.e_l_mv),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel_err(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Closed forms written independently of NEST's expm1 forms, from the solution of the linear ODE:
    /// dI(0)=1, I(0)=0 gives I(t) = t e^{−t/τs}, so V(h) = (1/C) e^{−h/τm} ∫0^h s e^{−a s} ds,
    /// a = 1/τs − 1/τm; I(0)=1 gives V(h) = (1/C) e^{−h/τm} ∫0^h e^{−a s} ds.
    fn closed_form_p31_p32(h: f64, tau_s: f64, tau_m: f64, c: f64) -> (f64, f64) {
        let a = 1.0 / tau_s - 1.0 / tau_m;
        let em = (-h / tau_m).exp();
        let p31 = em * (1.0 - (-a * h).exp() * (1.0 + a * h)) / (a * a) / c;
        let p32 = em * (1.0 - (-a * h).exp()) / a / c;
        (p31, p32)
    }

    #[test]
    fn paper_propagators_match_closed_forms() {
        let p = Propagators::new(&IafPscAlphaParams::paper(), &TimeGrid::new(0.1).unwrap());
        let (h, ts, tm, c): (f64, f64, f64, f64) = (0.1, 5.0, 10.0, 250.0);
        let e_s = (-h / ts).exp();
        let e_m = (-h / tm).exp();
        assert_eq!(p.ex.p11, e_s);
        assert_eq!(p.ex.p22, e_s);
        assert_eq!(p.ex.p21, h * e_s);
        assert!(rel_err(p.p30, tm / c * (1.0 - e_m)) < 1e-13);
        assert!(rel_err(1.0 + p.expm1_m, e_m) < 1e-15);
        // The parenthesised forms of docs/nest.md §6 (beta = 10, gamma = 0.04 here).
        let beta = ts * tm / (tm - ts);
        assert_eq!(beta, 10.0);
        assert_eq!(beta / c, 0.04);
        assert!(rel_err(p.ex.p32, beta / c * (e_m - e_s)) < 1e-12);
        assert!(rel_err(p.ex.p31, beta / c * (beta * (e_m - e_s) - h * e_s)) < 1e-10);
        // And the ODE solution.
        let (p31, p32) = closed_form_p31_p32(h, ts, tm, c);
        assert!(rel_err(p.ex.p31, p31) < 1e-10, "{} vs {}", p.ex.p31, p31);
        assert!(rel_err(p.ex.p32, p32) < 1e-12);
        assert!(!p.ex.p31_singular && !p.ex.p32_singular);
        assert_eq!(p.ex, p.inh);
        assert_eq!(p.ex.psc_jump_per_pa, std::f64::consts::E / 5.0);
        assert_eq!(p.refractory_steps, 20);
        assert_eq!((p.theta_rel_mv, p.v_reset_rel_mv), (15.0, 0.0));
        assert_eq!(p.v_min_rel_mv, f64::NEG_INFINITY);
    }

    /// docs/nest.md writes exp(−h/τs) and inv_beta = 1/τs − 1/τm where NEST's code evaluates
    /// exp(−h·(1/τs)) and (τm − τs)/(τs τm); for the paper's constants both give the same bits.
    #[test]
    fn nest_md_literal_forms_give_the_same_bits_for_the_paper() {
        let (h, ts, tm, c): (f64, f64, f64, f64) = (0.1, 5.0, 10.0, 250.0);
        let s = SynapsePropagators::new(h, ts, tm, c);
        let (beta, inv_beta) = (ts * tm / (tm - ts), 1.0 / ts - 1.0 / tm);
        let gamma = beta / c;
        let e_s = (-h / ts).exp();
        let em1 = (h * inv_beta).exp_m1();
        assert_eq!(s.p32.to_bits(), (gamma * e_s * em1).to_bits());
        assert_eq!(s.p31.to_bits(), (gamma * e_s * (beta * em1 - h)).to_bits());
    }

    #[test]
    fn singular_fallbacks_when_tau_m_equals_tau_syn() {
        let (h, tau, c) = (0.1, 10.0, 250.0);
        let s = SynapsePropagators::new(h, tau, tau, c);
        assert!(s.p31_singular && s.p32_singular);
        let em = (-h / tau).exp();
        assert!(rel_err(s.p32, h / c * em) < 1e-15);
        assert!(rel_err(s.p31, h * h / (2.0 * c) * em) < 1e-15);
        // Just off the singularity NEST keeps the regular P32 but (h ≤ 1e-7 τm²/|Δτ|) the singular P31;
        // both must then be continuous with the regular closed forms.
        let near = SynapsePropagators::new(h, tau * (1.0 + 1e-6), tau, c);
        assert!(near.p31_singular && !near.p32_singular);
        assert!(rel_err(near.p31, s.p31) < 1e-6);
        assert!(rel_err(near.p32, s.p32) < 1e-6);
        // Far from it, the regular branch agrees with the ODE solution.
        let far = SynapsePropagators::new(h, 2.0, tau, c);
        let (p31, p32) = closed_form_p31_p32(h, 2.0, tau, c);
        assert!(!far.p31_singular && !far.p32_singular);
        assert!(rel_err(far.p31, p31) < 1e-10 && rel_err(far.p32, p32) < 1e-12);
    }
}
