//! Range and consistency checks. Each problem is one line naming the key, its line and what was
//! expected; all problems are reported at once.

use std::fmt::Display;

use super::{
    Config, Generator, KeyLocator, LoihiNeuron, NestEngine, Net, Trajectories, TrajectoryExtension,
};

struct Checker<'a> {
    loc: &'a KeyLocator,
    problems: Vec<String>,
}

impl Checker<'_> {
    fn fail(&mut self, key: &str, msg: impl Display) {
        self.problems
            .push(format!("  {}: {msg}", self.loc.describe(key)));
    }

    fn require(&mut self, ok: bool, key: &str, msg: impl Display) {
        if !ok {
            self.fail(key, msg);
        }
    }

    fn range<T: PartialOrd + Display + Copy>(&mut self, key: &str, v: T, lo: T, hi: T, what: &str) {
        if !(v >= lo && v <= hi) {
            self.fail(key, format!("{v} is outside {lo}..={hi} ({what})"));
        }
    }

    fn positive(&mut self, key: &str, v: f64, what: &str) {
        if !(v.is_finite() && v > 0.0) {
            self.fail(key, format!("{v} must be a finite number > 0 ({what})"));
        }
    }

    fn finite(&mut self, key: &str, v: f64) {
        if !v.is_finite() {
            self.fail(key, format!("{v} must be a finite number"));
        }
    }
}

impl Config {
    /// Every problem with this config, as `line N: `key`: what is wrong` lines; empty when valid.
    pub fn validate(&self, loc: &KeyLocator) -> Vec<String> {
        let mut c = Checker {
            loc,
            problems: Vec::new(),
        };
        self.check_network(&mut c);
        for net in Net::ALL {
            check_loihi(
                &mut c,
                &format!("loihi.{}", net.as_str()),
                self.loihi.get(net),
            );
        }
        self.check_protocol(&mut c);
        self.check_pooling(&mut c);
        self.check_nest(&mut c);
        self.check_readout(&mut c);
        self.check_stats_figures(&mut c);
        c.range(
            "ensemble.seeds",
            self.ensemble.seeds,
            0,
            1000,
            "number of ensemble seeds",
        );
        self.check_seed_range(
            &mut c,
            "ensemble.seeds",
            self.ensemble.generator,
            self.ensemble.seeds,
        );
        for (name, sweep) in &self.sweeps {
            self.check_seed_range(
                &mut c,
                &format!("sweeps.{name}.seeds"),
                sweep.generator,
                sweep.seeds,
            );
        }
        c.problems
    }

    /// The authors' generator seeds numpy's RandomState, which takes 32-bit seeds.
    fn check_seed_range(&self, c: &mut Checker, key: &str, generator: Generator, seeds: u32) {
        let last = self.seeds.ensemble_first.saturating_add(seeds as u64);
        c.require(
            generator != Generator::Pelenet || seeds == 0 || last - 1 <= u32::MAX as u64,
            key,
            format!(
                "seeds.ensemble_first + {seeds} - 1 = {} exceeds 2^32 - 1, the largest seed of the `pelenet` generator",
                last - 1
            ),
        );
    }

    fn check_network(&self, c: &mut Checker) {
        let a = &self.network.anisotropic;
        let r = &self.network.random;
        for (p, exc, inh) in [
            ("network.anisotropic", a.exc_side, a.inh_side),
            ("network.random", r.exc_side, r.inh_side),
        ] {
            c.range(&format!("{p}.exc_side"), exc, 2, 1000, "side of the E grid");
            c.range(
                &format!("{p}.inh_side"),
                inh,
                1,
                exc.max(1),
                "side of the I grid, at most exc_side",
            );
        }
        c.require(
            a.p_conn > 0.0 && a.p_conn <= 1.0,
            "network.anisotropic.p_conn",
            format!("{} must be in (0, 1]", a.p_conn),
        );
        c.require(
            r.p_conn > 0.0 && r.p_conn < 1.0,
            "network.random.p_conn",
            format!("{} must be in (0, 1)", r.p_conn),
        );
        c.positive(
            "network.anisotropic.sigma_exc_grid_units",
            a.sigma_exc_grid_units,
            "a standard deviation",
        );
        c.positive(
            "network.anisotropic.sigma_inh_grid_units",
            a.sigma_inh_grid_units,
            "a standard deviation",
        );
        c.range(
            "network.anisotropic.shift_grid_units",
            a.shift_grid_units,
            0,
            a.exc_side,
            "grid steps",
        );
        c.range(
            "network.anisotropic.perlin_cells_per_side",
            a.perlin_cells_per_side,
            1,
            64,
            "Perlin cells",
        );
        for (p, we, wi) in [
            ("network.anisotropic", a.weight_exc_mant, a.weight_inh_mant),
            ("network.random", r.weight_exc_mant, r.weight_inh_mant),
        ] {
            c.range(
                &format!("{p}.weight_exc_mant"),
                we,
                0,
                255,
                "excitatory 8-bit weight mantissa",
            );
            c.range(
                &format!("{p}.weight_inh_mant"),
                wi,
                -256,
                0,
                "inhibitory 8-bit weight mantissa",
            );
        }
    }

    fn check_protocol(&self, c: &mut Checker) {
        let p = &self.protocol;
        // 64 leaves room for a scaled input up to side 480 (a 40 × 40 patch); whether the patch
        // fits the grid is checked per network below.
        c.range(
            "protocol.patch_size",
            p.patch_size,
            1,
            64,
            "side of the input patch",
        );
        // With a scaled input (`size.input = "scaled"`) a trial omits whole blocks of
        // block × block neurons, one per stated patch neuron.
        let block = p.omitted_block_side.unwrap_or(1).max(1);
        let n_patch = (p.patch_size / block).pow(2);
        let unit = if block > 1 {
            "patch blocks"
        } else {
            "patch neurons"
        };
        c.range(
            "protocol.omitted_per_trial",
            p.omitted_per_trial,
            0,
            n_patch.saturating_sub(1),
            &format!("{unit} left out"),
        );
        let combos = n_choose_k(n_patch as u64, p.omitted_per_trial as u64);
        c.require(
            p.trials >= 1 && (p.trials as u64) <= combos,
            "protocol.trials",
            format!(
                "{} must be in 1..={combos} (distinct ways to omit {} of {n_patch} {unit})",
                p.trials, p.omitted_per_trial
            ),
        );
        c.range(
            "protocol.gens_per_neuron",
            p.gens_per_neuron,
            1,
            64,
            "spike generators per patch neuron",
        );
        c.range(
            "protocol.input_weight_mant",
            p.input_weight_mant,
            0,
            255,
            "excitatory 8-bit weight mantissa",
        );
        c.require(
            p.reset_steps <= p.input_step,
            "protocol.input_step",
            format!(
                "{} must be >= reset_steps = {}",
                p.input_step, p.reset_steps
            ),
        );
        c.require(
            p.input_step < p.record_start_step,
            "protocol.record_start_step",
            format!(
                "{} must be > input_step = {}",
                p.record_start_step, p.input_step
            ),
        );
        c.range(
            "protocol.movement_s",
            p.record_steps,
            1,
            100_010,
            "recorded steps per trial (n_bins + bin_steps)",
        );
        for net in Net::ALL {
            let side = self.exc_side(net);
            let pos = p.patch(net);
            let key = format!("protocol.{}", net.as_str());
            c.require(
                pos.patch_row + p.patch_size <= side && pos.patch_col + p.patch_size <= side,
                &format!("{key}.patch_row"),
                format!(
                    "the {0}x{0} patch at ({1}, {2}) does not fit on the {side}x{side} E grid",
                    p.patch_size, pos.patch_row, pos.patch_col
                ),
            );
        }
    }

    fn check_pooling(&self, c: &mut Checker) {
        let w = self.pooling.window_grid_units;
        let sides: std::collections::BTreeSet<u32> =
            Net::ALL.iter().map(|&n| self.exc_side(n)).collect();
        c.require(
            w >= 1 && sides.iter().all(|s| s.is_multiple_of(w)),
            "pooling.window_grid_units",
            format!(
                "{w} must divide the E grid side ({}): the windows tile the grid",
                sides
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        );
        for net in Net::ALL {
            c.range(
                &format!("pooling.{}.weight_mant", net.as_str()),
                self.pooling.weight(net),
                0,
                255,
                "excitatory 8-bit weight mantissa",
            );
        }
    }

    fn check_nest(&self, c: &mut Checker) {
        let n = &self.nest;
        c.require(
            n.engine != NestEngine::NestSimulator || !n.python.trim().is_empty(),
            "nest.python",
            "engine = \"nest-simulator\" needs the path of a Python that imports NEST",
        );
        c.positive("nest.C_m_pF", n.C_m_pF, "capacitance");
        c.positive("nest.tau_m_ms", n.tau_m_ms, "membrane time constant");
        c.positive(
            "nest.tau_syn_ex_ms",
            n.tau_syn_ex_ms,
            "synaptic time constant",
        );
        c.positive(
            "nest.tau_syn_in_ms",
            n.tau_syn_in_ms,
            "synaptic time constant",
        );
        c.positive("nest.dt_ms", n.dt_ms, "time step");
        for (k, v) in [
            ("E_L_mV", n.E_L_mV),
            ("V_th_mV", n.V_th_mV),
            ("V_reset_mV", n.V_reset_mV),
            ("I_e_pA", n.I_e_pA),
            ("weight_exc_pA", n.weight_exc_pA),
            ("weight_inh_pA", n.weight_inh_pA),
            ("input_weight_pA", n.input_weight_pA),
            ("input_time_ms", n.input_time_ms),
        ] {
            c.finite(&format!("nest.{k}"), v);
        }
        c.require(
            n.V_reset_mV < n.V_th_mV,
            "nest.V_reset_mV",
            format!("{} must be below V_th_mV = {}", n.V_reset_mV, n.V_th_mV),
        );
        c.require(
            n.t_ref_ms >= 0.0 && n.t_ref_ms.is_finite(),
            "nest.t_ref_ms",
            format!("{} must be >= 0", n.t_ref_ms),
        );
        c.require(
            n.weight_exc_pA >= 0.0,
            "nest.weight_exc_pA",
            "an excitatory weight must be >= 0",
        );
        c.require(
            n.weight_inh_pA <= 0.0,
            "nest.weight_inh_pA",
            "an inhibitory weight must be <= 0",
        );
        if n.dt_ms > 0.0 {
            for (k, v) in [
                ("delay_ms", n.delay_ms),
                ("sim_time_ms", n.sim_time_ms),
                ("t_ref_ms", n.t_ref_ms),
            ] {
                let steps = v / n.dt_ms;
                c.require(
                    v >= 0.0 && (steps - steps.round()).abs() < 1e-9,
                    &format!("nest.{k}"),
                    format!("{v} must be a non-negative multiple of dt_ms = {}", n.dt_ms),
                );
            }
            c.require(
                n.delay_ms >= n.dt_ms,
                "nest.delay_ms",
                format!(
                    "{} must be at least one step (dt_ms = {})",
                    n.delay_ms, n.dt_ms
                ),
            );
        }
        c.range(
            "nest.input_spikes",
            n.input_spikes,
            1,
            1_000_000,
            "spikes per pulse packet",
        );
        c.require(
            n.input_sdev_ms >= 0.0 && n.input_sdev_ms.is_finite(),
            "nest.input_sdev_ms",
            "must be >= 0",
        );
        c.range("nest.loihi_steps", n.loihi_steps, 1, 1_000_000, "steps");
        c.range(
            "nest.rate_start_step",
            n.rate_start_step,
            0,
            n.loihi_steps.saturating_sub(1),
            "must be below loihi_steps",
        );
        c.range("nest.runs", n.runs, 1, 1000, "runs per comparison");
        c.range(
            "nest.ks_run",
            n.ks_run,
            0,
            n.runs.saturating_sub(1),
            "index of a run",
        );
        let side = self.network.anisotropic.exc_side;
        let g = n.group_grid_units;
        c.require(
            g >= 1 && side.is_multiple_of(g),
            "nest.group_grid_units",
            format!("{g} must divide the E grid side {side}"),
        );
    }

    fn check_readout(&self, c: &mut Checker) {
        let r = &self.readout;
        let p = &self.protocol;
        c.range(
            "readout.bin_steps",
            r.bin_steps,
            1,
            p.record_steps,
            "steps per bin, at most record_steps",
        );
        c.require(
            r.n_bins >= 1 && r.n_bins + r.bin_steps.max(1) - 1 <= p.record_steps,
            "protocol.movement_s",
            format!(
                "{} forward bins of {} steps need {} recorded steps, protocol.record_steps is {}",
                r.n_bins,
                r.bin_steps,
                r.n_bins + r.bin_steps.max(1) - 1,
                p.record_steps
            ),
        );
        match &r.trajectories {
            Trajectories::Files(f) => c.require(
                !f.is_empty(),
                "readout.trajectories",
                "at least one trajectory file is needed",
            ),
            Trajectories::Synthetic(s) => c.require(
                s == Trajectories::SYNTHETIC,
                "readout.trajectories",
                format!(
                    "`{s}`: expected a list of trajectory files or \"{}\" (the seven stand-ins generated for protocol.movement_s)",
                    Trajectories::SYNTHETIC
                ),
            ),
        }
        c.require(
            r.trajectories_extend == TrajectoryExtension::Stretch
                || r.trajectories.files().is_none(),
            "readout.trajectories_extend",
            "\"continue\" draws more knots for the synthetic stand-ins, but readout.trajectories lists files, which give the whole movement; set readout.trajectories = \"synthetic\" or readout.trajectories_extend = \"stretch\"",
        );
        c.positive(
            "readout.sample_rate_hz",
            r.sample_rate_hz,
            "sampling rate of the trajectory files",
        );
        c.range(
            "readout.test_trial",
            r.test_trial,
            0,
            p.trials.saturating_sub(1),
            "index of a trial",
        );
        c.require(
            r.generalisation_train_trials >= 1 && r.generalisation_train_trials <= r.test_trial,
            "readout.generalisation_train_trials",
            format!(
                "{} must be in 1..={} (train trials 0..n-1 must not include test_trial)",
                r.generalisation_train_trials, r.test_trial
            ),
        );
        c.require(
            r.lstsq_rcond > 0.0 && r.lstsq_rcond < 1.0,
            "readout.lstsq_rcond",
            format!("{} must be in (0, 1)", r.lstsq_rcond),
        );
        c.require(
            r.elastic_net_alpha >= 0.0 && r.elastic_net_alpha.is_finite(),
            "readout.elastic_net_alpha",
            "must be >= 0",
        );
        c.range(
            "readout.elastic_net_l1_wt",
            r.elastic_net_l1_wt,
            0.0,
            1.0,
            "L1 share of the penalty",
        );
        c.range(
            "readout.elastic_net_maxiter",
            r.elastic_net_maxiter,
            1,
            100_000,
            "coordinate-descent sweeps",
        );
        c.positive(
            "readout.elastic_net_cnvrg_tol",
            r.elastic_net_cnvrg_tol,
            "tolerance",
        );
        c.positive(
            "readout.elastic_net_zero_tol",
            r.elastic_net_zero_tol,
            "tolerance",
        );
        c.require(
            r.savgol_window % 2 == 1
                && r.savgol_window > r.savgol_polyorder
                && r.savgol_window <= r.n_bins,
            "readout.savgol_window",
            format!(
                "{} must be odd, larger than savgol_polyorder = {} and at most n_bins = {}",
                r.savgol_window, r.savgol_polyorder, r.n_bins
            ),
        );
    }

    fn check_stats_figures(&self, c: &mut Checker) {
        let s = &self.stats;
        let rec = self.protocol.record_steps;
        c.require(
            s.levene_steps.len() >= 2,
            "stats.levene_steps",
            "Levene needs at least 2 time points",
        );
        for &t in &s.levene_steps {
            c.require(
                t < rec,
                "stats.levene_steps",
                format!("step {t} is not below record_steps = {rec}"),
            );
        }
        c.range(
            "stats.trial_diff_window_steps",
            s.trial_diff_window_steps,
            1,
            rec,
            "steps",
        );
        c.range(
            "stats.pca_bin_steps",
            s.pca_bin_steps,
            1,
            (rec / 2).max(1),
            "steps per PCA bin (at least 2 bins)",
        );
        let bins = rec / s.pca_bin_steps.max(1);
        c.range(
            "stats.pca_components",
            s.pca_components,
            1,
            bins.max(1),
            "principal components",
        );
        c.require(
            s.silent_below_spikes_per_neuron_trial.is_finite()
                && s.silent_below_spikes_per_neuron_trial >= 0.0,
            "stats.silent_below_spikes_per_neuron_trial",
            format!(
                "{} is not a spike count: expected a finite number ≥ 0 (spikes per neuron and trial)",
                s.silent_below_spikes_per_neuron_trial
            ),
        );
        let f = &self.figures;
        c.range("figures.width_px", f.width_px, 200, 8000, "pixels");
        c.range("figures.height_px", f.height_px, 200, 8000, "pixels");
        for &t in &f.raster_trials {
            c.require(
                t < self.protocol.trials,
                "figures.raster_trials",
                format!(
                    "trial {t} does not exist (protocol.trials = {})",
                    self.protocol.trials
                ),
            );
        }
        c.range(
            "figures.raster_steps",
            f.raster_steps,
            1,
            rec,
            "steps, at most record_steps",
        );
        c.range(
            "figures.stream_decay_u_4096",
            f.stream_decay_u_4096,
            0,
            4096,
            "decay in 1/4096",
        );
        c.range(
            "figures.stream_decay_v_4096",
            f.stream_decay_v_4096,
            0,
            4096,
            "decay in 1/4096",
        );
        c.range(
            "figures.stream_bin_steps",
            f.stream_bin_steps,
            1,
            10_000,
            "steps",
        );
        c.range(
            "figures.stream_steps",
            f.stream_steps,
            f.stream_bin_steps,
            1_000_000,
            "steps, at least one bin",
        );
    }

    pub fn exc_side(&self, net: Net) -> u32 {
        match net {
            Net::Anisotropic => self.network.anisotropic.exc_side,
            Net::Random => self.network.random.exc_side,
        }
    }
}

fn check_loihi(c: &mut Checker, p: &str, n: &LoihiNeuron) {
    c.range(
        &format!("{p}.decay_u_4096"),
        n.decay_u_4096,
        0,
        4096,
        "decay in units of 1/4096",
    );
    c.range(
        &format!("{p}.decay_v_4096"),
        n.decay_v_4096,
        0,
        4096,
        "decay in units of 1/4096",
    );
    c.range(
        &format!("{p}.vth_mant"),
        n.vth_mant,
        0,
        (1 << 17) - 1,
        "17-bit threshold mantissa",
    );
    c.range(
        &format!("{p}.refractory_delay_steps"),
        n.refractory_delay_steps,
        1,
        63,
        "NxSDK refractoryDelay",
    );
    c.range(
        &format!("{p}.bias_mant"),
        n.bias_mant,
        -4096,
        4095,
        "13-bit signed bias mantissa",
    );
    c.range(&format!("{p}.bias_exp"), n.bias_exp, 0, 7, "bias exponent");
    c.range(
        &format!("{p}.weight_exp"),
        n.weight_exp,
        -8,
        7,
        "weight exponent",
    );
}

fn n_choose_k(n: u64, k: u64) -> u64 {
    let k = k.min(n - k.min(n));
    (0..k).fold(1u64, |acc, i| acc.saturating_mul(n - i) / (i + 1))
}
