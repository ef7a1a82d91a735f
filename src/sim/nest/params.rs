//! `iaf_psc_alpha` parameters (NEST names and units) and NEST's time grid (1 µs tics).

use anyhow::{bail, ensure, Result};

/// Parameters of NEST's `iaf_psc_alpha`, in NEST's units. Field ↔ NEST name:
/// `c_m_pf` ↔ `C_m` (pF), `tau_m_ms` ↔ `tau_m` (ms), `e_l_mv` ↔ `E_L` (mV), `v_th_mv` ↔ `V_th` (mV),
/// `v_reset_mv` ↔ `V_reset` (mV), `t_ref_ms` ↔ `t_ref` (ms), `tau_syn_ex_ms` ↔ `tau_syn_ex` (ms),
/// `tau_syn_in_ms` ↔ `tau_syn_in` (ms), `i_e_pa` ↔ `I_e` (pA), `v_min_mv` ↔ `V_min` (mV; `None` = −∞,
/// NEST's default). NEST has no `g_L` for this model; `with_g_l_ns` sets `tau_m = C_m / g_L`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IafPscAlphaParams {
    pub c_m_pf: f64,
    pub tau_m_ms: f64,
    pub e_l_mv: f64,
    pub v_th_mv: f64,
    pub v_reset_mv: f64,
    pub t_ref_ms: f64,
    pub tau_syn_ex_ms: f64,
    pub tau_syn_in_ms: f64,
    pub i_e_pa: f64,
    pub v_min_mv: Option<f64>,
}

impl IafPscAlphaParams {
    /// NEST column of the paper's Table S1 (docs/nest.md §4): C_m 250 pF, g_L 25 nS (tau_m 10 ms),
    /// E_L −70, V_th −55, V_reset −70 mV, t_ref 2 ms, tau_syn_ex = tau_syn_in = 5 ms, I_e 0.
    pub fn paper() -> Self {
        let c_m_pf = 250.0;
        let g_l_ns = 25.0;
        IafPscAlphaParams {
            c_m_pf,
            tau_m_ms: c_m_pf / g_l_ns,
            e_l_mv: -70.0,
            v_th_mv: -55.0,
            v_reset_mv: -70.0,
            t_ref_ms: 2.0,
            tau_syn_ex_ms: 5.0,
            tau_syn_in_ms: 5.0,
            i_e_pa: 0.0,
            v_min_mv: None,
        }
    }

    /// Same parameters with the membrane time constant given as a leak conductance:
    /// `tau_m [ms] = C_m [pF] / g_L [nS]`.
    pub fn with_g_l_ns(mut self, g_l_ns: f64) -> Result<Self> {
        ensure!(
            g_l_ns.is_finite() && g_l_ns > 0.0,
            "g_L must be a finite conductance > 0 nS, got {g_l_ns}"
        );
        self.tau_m_ms = self.c_m_pf / g_l_ns;
        self.validate()?;
        Ok(self)
    }

    /// Leak conductance g_L = C_m / tau_m in nS.
    pub fn g_l_ns(&self) -> f64 {
        self.c_m_pf / self.tau_m_ms
    }

    /// The checks NEST's `iaf_psc_alpha::Parameters_::set` makes, plus finiteness.
    pub fn validate(&self) -> Result<()> {
        let named = [
            ("C_m", self.c_m_pf),
            ("tau_m", self.tau_m_ms),
            ("E_L", self.e_l_mv),
            ("V_th", self.v_th_mv),
            ("V_reset", self.v_reset_mv),
            ("t_ref", self.t_ref_ms),
            ("tau_syn_ex", self.tau_syn_ex_ms),
            ("tau_syn_in", self.tau_syn_in_ms),
            ("I_e", self.i_e_pa),
        ];
        for (name, value) in named {
            ensure!(
                value.is_finite(),
                "iaf_psc_alpha parameter {name} must be finite, got {value}"
            );
        }
        if let Some(v_min) = self.v_min_mv {
            ensure!(
                v_min.is_finite(),
                "V_min must be finite (or absent for −∞), got {v_min}"
            );
        }
        ensure!(self.c_m_pf > 0.0, "C_m must be > 0 pF, got {}", self.c_m_pf);
        ensure!(
            self.tau_m_ms > 0.0 && self.tau_syn_ex_ms > 0.0 && self.tau_syn_in_ms > 0.0,
            "all time constants must be > 0 ms, got tau_m {}, tau_syn_ex {}, tau_syn_in {}",
            self.tau_m_ms,
            self.tau_syn_ex_ms,
            self.tau_syn_in_ms
        );
        ensure!(
            self.t_ref_ms >= 0.0,
            "t_ref must be >= 0 ms, got {}",
            self.t_ref_ms
        );
        ensure!(
            self.v_reset_mv < self.v_th_mv,
            "V_reset ({} mV) must be smaller than V_th ({} mV)",
            self.v_reset_mv,
            self.v_th_mv
        );
        Ok(())
    }
}

/// NEST's default time base: 1000 tics per ms (a tic is 1 µs).
pub const TICS_PER_MS: f64 = 1000.0;

/// How far (in steps) a time may sit off the dt grid and still count as on it: 1e-6 of a step absorbs
/// decimal round-off such as 6.6 / 0.1 = 65.99999999999999 but nothing physically meaningful.
pub const GRID_TOLERANCE_STEPS: f64 = 1e-6;

/// The simulation grid: dt, expressed (as NEST requires) as a whole number of tics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    pub dt_ms: f64,
    pub tics_per_step: i64,
}

impl TimeGrid {
    pub fn new(dt_ms: f64) -> Result<Self> {
        ensure!(
            dt_ms.is_finite() && dt_ms > 0.0,
            "dt must be a finite time > 0 ms, got {dt_ms}"
        );
        let tics = dt_ms * TICS_PER_MS;
        let tics_per_step = tics.round();
        ensure!(
            tics_per_step >= 1.0 && (tics - tics_per_step).abs() <= 1e-9 * tics_per_step.max(1.0),
            "dt = {dt_ms} ms is not a whole number of NEST tics (1 tic = 0.001 ms)"
        );
        Ok(TimeGrid {
            dt_ms,
            tics_per_step: tics_per_step as i64,
        })
    }

    /// `x_ms / dt` as an exact integer number of steps, or an error naming `what` if `x_ms` is not finite
    /// or not on the grid.
    pub fn steps_on_grid(&self, x_ms: f64, what: &str) -> Result<i64> {
        ensure!(x_ms.is_finite(), "{what} must be finite, got {x_ms}");
        let k = x_ms / self.dt_ms;
        let r = k.round();
        if (k - r).abs() > GRID_TOLERANCE_STEPS || r.abs() > 1e15 {
            bail!(
                "{what} = {x_ms} ms is not a multiple of dt = {} ms",
                self.dt_ms
            );
        }
        Ok(r as i64)
    }

    /// NEST `Time(Time::ms(x))`: tics = x·1000 + 0.5 truncated toward zero (C++ `static_cast`).
    pub fn nest_tics(x_ms: f64) -> i64 {
        (x_ms * TICS_PER_MS + 0.5) as i64
    }

    /// NEST `Time::get_steps()` for a non-negative tic count: rounds up to the next whole step.
    pub fn nest_steps_from_tics(&self, tics: i64) -> i64 {
        (tics + self.tics_per_step - 1).div_euclid(self.tics_per_step)
    }

    /// Time in ms of a grid point `step·dt`, via tics so that on-grid decimals print cleanly
    /// (step 76 at dt 0.1 gives 7.6, not 7.6000000000000005).
    pub fn step_to_ms(&self, step: i64) -> f64 {
        (step * self.tics_per_step) as f64 / TICS_PER_MS
    }

    /// NEST's refractory count `Time(Time::ms(t_ref)).get_steps()`.
    pub fn refractory_steps(&self, t_ref_ms: f64) -> i64 {
        self.nest_steps_from_tics(Self::nest_tics(t_ref_ms))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_params_are_valid_and_tau_m_is_c_over_g() {
        let p = IafPscAlphaParams::paper();
        p.validate().unwrap();
        assert_eq!(p.tau_m_ms, 10.0);
        assert_eq!(p.g_l_ns(), 25.0);
        let q = p.with_g_l_ns(50.0).unwrap();
        assert_eq!(q.tau_m_ms, 5.0);
        assert!(p.with_g_l_ns(0.0).is_err());
    }

    #[test]
    fn invalid_params_are_rejected_with_a_message() {
        let mut p = IafPscAlphaParams::paper();
        p.v_reset_mv = -50.0;
        assert!(p.validate().unwrap_err().to_string().contains("V_reset"));
        let mut p = IafPscAlphaParams::paper();
        p.c_m_pf = f64::NAN;
        assert!(p.validate().is_err());
        let mut p = IafPscAlphaParams::paper();
        p.t_ref_ms = -1.0;
        assert!(p.validate().is_err());
        let mut p = IafPscAlphaParams::paper();
        p.tau_syn_in_ms = 0.0;
        assert!(p.validate().is_err());
    }

    #[test]
    fn grid_conversions_follow_nest() {
        let g = TimeGrid::new(0.1).unwrap();
        assert_eq!(g.tics_per_step, 100);
        assert_eq!(g.refractory_steps(2.0), 20);
        assert_eq!(g.steps_on_grid(6.6, "t").unwrap(), 66);
        assert!(g.steps_on_grid(6.65, "t").is_err());
        assert!(g.steps_on_grid(f64::NAN, "t").is_err());
        // 10.0004 ms rounds to tic 10000 → step 100; 10.0006 ms to tic 10001 → rounded up to step 101.
        assert_eq!(g.nest_steps_from_tics(TimeGrid::nest_tics(10.0004)), 100);
        assert_eq!(g.nest_steps_from_tics(TimeGrid::nest_tics(10.0006)), 101);
        assert_eq!(g.step_to_ms(76), 7.6);
        assert!(TimeGrid::new(0.00015).is_err());
        assert!(TimeGrid::new(0.0).is_err());
    }
}
