//! NEST `pulsepacket_generator` equivalent and the input-strength analysis of docs/nest.md §5.
//!
//! NEST semantics (models/pulsepacket_generator.cpp): for each pulse time t0 and each of `activity`
//! spikes, x = sdev·z + t0 with z ~ N(0, 1); x becomes a step via `Time(Time::ms(x)).get_steps()`
//! (round to a 1 µs tic, then round *up* to a whole step), spikes before the current time are dropped,
//! and all spikes of one step are sent as one event with multiplicity in that step k — so they are
//! stamped (k+1)·dt, one step later than a spike_generator spike at k·dt, and start the target's
//! current at (k+1)·dt + delay. Normal draws use `statrs::distribution::Normal` on the caller's RNG.

use anyhow::{bail, ensure, Result};
use rand::{Rng, RngExt};
use statrs::distribution::{ContinuousCDF, Normal};

use super::engine::{simulate_partitioned, RunSpec};
use super::network::{InputSpike, NestNetwork};
use super::params::{IafPscAlphaParams, TimeGrid, TICS_PER_MS};

/// One `pulsepacket_generator`: `activity` spikes per pulse, Gaussian timing with `sdev_ms` around each
/// of `pulse_times_ms`.
#[derive(Clone, Debug, PartialEq)]
pub struct PulsePacket {
    pub activity: u32,
    pub sdev_ms: f64,
    pub pulse_times_ms: Vec<f64>,
}

/// Whether targets share one generator's train (NEST: one generator connected to many neurons sends
/// the same spikes to all) or each target has its own generator (independent trains).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PacketSharing {
    SharedTrain,
    OwnGenerator,
}

impl PulsePacket {
    pub fn single(activity: u32, sdev_ms: f64, t0_ms: f64) -> Self {
        PulsePacket {
            activity,
            sdev_ms,
            pulse_times_ms: vec![t0_ms],
        }
    }

    pub fn validate(&self) -> Result<()> {
        ensure!(
            self.sdev_ms.is_finite() && self.sdev_ms >= 0.0,
            "pulse packet sdev must be finite and >= 0 ms, got {}",
            self.sdev_ms
        );
        if let Some(t) = self.pulse_times_ms.iter().find(|t| !t.is_finite()) {
            bail!("pulse time must be finite, got {t}");
        }
        Ok(())
    }

    /// Draws one train: (emission step k, multiplicity), k ascending. Pulses are processed in ascending
    /// time order and each spike consumes one normal draw (also when sdev = 0), as NEST does. Times that
    /// round to a negative tic are dropped (NEST drops spikes before the slice in which the pulse is
    /// drawn; that is t = 0 whenever t0 <= 10·sdev, otherwise a spike would have to lie > 10 sdev early).
    pub fn draw_steps<R: Rng + ?Sized>(&self, dt_ms: f64, rng: &mut R) -> Result<Vec<(i64, u32)>> {
        self.validate()?;
        let grid = TimeGrid::new(dt_ms)?;
        let normal = Normal::new(0.0, 1.0)?;
        let mut pulses = self.pulse_times_ms.clone();
        pulses.sort_by(f64::total_cmp);
        let mut steps = Vec::with_capacity(self.activity as usize * pulses.len());
        for &t0 in &pulses {
            for _ in 0..self.activity {
                let z: f64 = rng.sample(normal);
                let x = self.sdev_ms * z + t0;
                let tics = TimeGrid::nest_tics(x);
                if tics >= 0 {
                    steps.push(grid.nest_steps_from_tics(tics));
                }
            }
        }
        steps.sort_unstable();
        Ok(merge_runs(&steps))
    }

    /// Expected number of spikes in each emission step k (the mean over draws of `draw_steps`), from the
    /// normal CDF over the x-interval that NEST maps to step k. Steps with mass < 1e-300 are omitted.
    pub fn expected_steps(&self, dt_ms: f64) -> Result<Vec<(i64, f64)>> {
        self.validate()?;
        let grid = TimeGrid::new(dt_ms)?;
        let mut out: Vec<(i64, f64)> = Vec::new();
        for &t0 in &self.pulse_times_ms {
            if self.sdev_ms == 0.0 {
                let tics = TimeGrid::nest_tics(t0);
                if tics >= 0 {
                    out.push((grid.nest_steps_from_tics(tics), self.activity as f64));
                }
                continue;
            }
            let normal = Normal::new(t0, self.sdev_ms)?;
            // Step k collects tics (k−1)·tps+1 ..= k·tps, i.e. x in [((k−1)·tps + 0.5)/1000, (k·tps + 0.5)/1000);
            // step 0 collects only tic 0, x in (−1.5/1000, 0.5/1000) (C++ truncation toward zero).
            let tps = grid.tics_per_step as f64;
            let upper = |k: i64| (k as f64 * tps + 0.5) / TICS_PER_MS;
            let lower = |k: i64| {
                if k == 0 {
                    -1.5 / TICS_PER_MS
                } else {
                    upper(k - 1)
                }
            };
            let reach = 12.0 * self.sdev_ms;
            let k_lo = (((t0 - reach) / dt_ms).floor() as i64).max(0);
            let k_hi = ((t0 + reach) / dt_ms).ceil() as i64 + 1;
            for k in k_lo..=k_hi.max(k_lo) {
                let mass = self.activity as f64 * (normal.cdf(upper(k)) - normal.cdf(lower(k)));
                if mass > 1e-300 {
                    out.push((k, mass));
                }
            }
        }
        out.sort_by_key(|&(k, _)| k);
        Ok(out)
    }
}

fn merge_runs(sorted_steps: &[i64]) -> Vec<(i64, u32)> {
    let mut out: Vec<(i64, u32)> = Vec::new();
    for &k in sorted_steps {
        match out.last_mut() {
            Some((last, m)) if *last == k => *m += 1,
            _ => out.push((k, 1)),
        }
    }
    out
}

/// Input rows for `targets` from pulse-packet generators, in spike_generator form: a step-k event of
/// multiplicity m becomes one row at time (k+1)·dt with weight `weight_pa · m` (NEST delivers
/// weight × multiplicity). With `OwnGenerator` the trains are drawn in the order of `targets`.
pub fn pulse_packet_inputs<R: Rng + ?Sized>(
    packet: &PulsePacket,
    targets: &[u32],
    weight_pa: f64,
    delay_ms: f64,
    dt_ms: f64,
    sharing: PacketSharing,
    rng: &mut R,
) -> Result<Vec<InputSpike>> {
    ensure!(
        weight_pa.is_finite(),
        "pulse packet weight must be finite, got {weight_pa}"
    );
    let grid = TimeGrid::new(dt_ms)?;
    let d = grid.steps_on_grid(delay_ms, "pulse packet delay_ms")?;
    ensure!(
        d >= 1,
        "pulse packet delay {delay_ms} ms is shorter than one step (dt = {dt_ms} ms)"
    );
    let mut rows = Vec::new();
    let push_train = |train: &[(i64, u32)], neuron: u32, rows: &mut Vec<InputSpike>| {
        rows.extend(train.iter().map(|&(k, m)| InputSpike {
            time_ms: grid.step_to_ms(k + 1),
            neuron,
            weight_pa: weight_pa * m as f64,
            delay_ms,
        }));
    };
    match sharing {
        PacketSharing::SharedTrain => {
            let train = packet.draw_steps(dt_ms, rng)?;
            for &t in targets {
                push_train(&train, t, &mut rows);
            }
        }
        PacketSharing::OwnGenerator => {
            for &t in targets {
                let train = packet.draw_steps(dt_ms, rng)?;
                push_train(&train, t, &mut rows);
            }
        }
    }
    rows.sort_by(|a, b| {
        a.time_ms
            .total_cmp(&b.time_ms)
            .then(a.neuron.cmp(&b.neuron))
    });
    Ok(rows)
}

/// Which input train `packet_response` feeds the neuron.
#[derive(Clone, Copy, Debug)]
pub enum PacketRealisation<'a> {
    /// The expected spike count per step (`PulsePacket::expected_steps`): deterministic, smooth.
    Expected,
    /// One drawn train (`PulsePacket::draw_steps`).
    Drawn(&'a [(i64, u32)]),
}

/// Response of one neuron to one pulse packet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PacketResponse {
    /// max V_m − V_rest over the run with the threshold removed (V_rest = E_L + I_e·tau_m/C_m).
    pub peak_depolarisation_mv: f64,
    pub peak_time_ms: f64,
    /// First spike stamp of the same input with the threshold in place, if any.
    pub first_spike_ms: Option<f64>,
}

/// Simulates one neuron starting at rest, driven by the packet through one connection of `weight_pa`
/// and `delay_ms`: once without threshold (for the peak) and once as is (does it fire?).
pub fn packet_response(
    params: &IafPscAlphaParams,
    packet: &PulsePacket,
    weight_pa: f64,
    delay_ms: f64,
    dt_ms: f64,
    realisation: PacketRealisation,
) -> Result<PacketResponse> {
    params.validate()?;
    let grid = TimeGrid::new(dt_ms)?;
    let counts: Vec<(i64, f64)> = match realisation {
        PacketRealisation::Expected => packet.expected_steps(dt_ms)?,
        PacketRealisation::Drawn(train) => train.iter().map(|&(k, m)| (k, m as f64)).collect(),
    };
    let inputs: Vec<InputSpike> = counts
        .iter()
        .map(|&(k, m)| InputSpike {
            time_ms: grid.step_to_ms(k + 1),
            neuron: 0,
            weight_pa: weight_pa * m,
            delay_ms,
        })
        .collect();
    let last_k = counts.last().map_or(0, |&(k, _)| k);
    let tail_ms = 20.0
        * params
            .tau_m_ms
            .max(params.tau_syn_ex_ms)
            .max(params.tau_syn_in_ms);
    let t_ms = grid.step_to_ms(
        last_k + 1 + grid.steps_on_grid(delay_ms, "delay_ms")? + (tail_ms / dt_ms).ceil() as i64,
    );
    let net = NestNetwork::build(1, &[], dt_ms)?;
    let v_rest = params.e_l_mv + params.i_e_pa * params.tau_m_ms / params.c_m_pf;
    let v0 = [v_rest];
    let mut spec = RunSpec {
        params: *params,
        inputs: &inputs,
        v0_mv: Some(&v0),
        t_ms,
        record_neurons: &[],
    };
    let fired = simulate_partitioned(&net, &spec, 1)?;
    spec.params.v_th_mv = f64::MAX;
    spec.record_neurons = &[0];
    let free = simulate_partitioned(&net, &spec, 1)?;
    let peak = free
        .samples
        .iter()
        .fold(None::<(f64, f64)>, |best, s| match best {
            Some((v, _)) if v >= s.v_mv => best,
            _ => Some((s.v_mv, s.time_ms)),
        })
        .unwrap_or((v_rest, 0.0));
    Ok(PacketResponse {
        peak_depolarisation_mv: peak.0 - v_rest,
        peak_time_ms: peak.1,
        first_spike_ms: fired.spikes.first().map(|s| s.time_ms),
    })
}

/// Smallest weight (pA) at which a neuron at rest fires in response to the packet, by bisection on
/// `packet_response(..).first_spike_ms.is_some()` until the bracket is narrower than `rel_tol`·weight.
/// Returns the upper end of the final bracket (a weight that fires).
pub fn min_firing_weight_pa(
    params: &IafPscAlphaParams,
    packet: &PulsePacket,
    delay_ms: f64,
    dt_ms: f64,
    realisation: PacketRealisation,
    rel_tol: f64,
) -> Result<f64> {
    ensure!(
        rel_tol > 0.0 && rel_tol < 1.0,
        "rel_tol must be in (0, 1), got {rel_tol}"
    );
    let fires = |w: f64| -> Result<bool> {
        Ok(
            packet_response(params, packet, w, delay_ms, dt_ms, realisation)?
                .first_spike_ms
                .is_some(),
        )
    };
    ensure!(
        !fires(0.0)?,
        "the neuron fires without the packet (I_e too large); no threshold weight"
    );
    let (mut lo, mut hi) = (0.0, 1.0);
    while !fires(hi)? {
        lo = hi;
        hi *= 2.0;
        ensure!(
            hi < 1e12,
            "the neuron does not fire even at {hi} pA per spike"
        );
    }
    while hi - lo > rel_tol * hi {
        let mid = 0.5 * (lo + hi);
        if fires(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(hi)
}
