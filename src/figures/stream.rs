//! The Fig. 2C "stream" run: PeleNet's `Stream` experiment (`docs/model.md` §0 and §10 item
//! 15) on the anisotropic reservoir.
//!
//! One trial of the protocol (reset, the patch input of trial 0, i.e. patch neuron 0 omitted) with
//! `stream_steps` recorded steps, every compartment as in `[loihi.anisotropic]` except the two
//! decays, which come from `[figures] stream_decay_{u,v}_4096` (δu = δv = 500, not the Table S1
//! decays). The activity is then summarised per E neuron over non-overlapping `stream_bin_steps`
//! windows, the snapshots of Fig. 2C.

use anyhow::{ensure, Result};

use crate::config::{Config, Net};
use crate::network::Network;
use crate::sim::protocol::{run_protocol, ProtocolParams};
use crate::sim::setup::{compartment, protocol_params, reservoir_with};

/// The E activity of the stream run, binned.
#[derive(Clone, Debug, PartialEq)]
pub struct StreamRun {
    pub exc_side: usize,
    pub bin_steps: u32,
    /// `rate[b][e]`: spikes of E neuron e in bin b / bin_steps (spikes per step).
    pub rate: Vec<Vec<f64>>,
    /// E spikes per step over all recorded steps / (n_exc · steps): the stream's mean rate.
    pub mean_rate_per_step: f64,
    /// Recorded steps (`stream_steps`).
    pub steps: u32,
}

/// The protocol of the stream run: one trial (trial 0 of the read-out protocol) recording `steps`.
pub fn stream_protocol(cfg: &Config) -> ProtocolParams {
    ProtocolParams {
        trials: 1,
        record_steps: cfg.figures.stream_steps,
        ..protocol_params(cfg, Net::Anisotropic)
    }
}

/// Runs the stream experiment of `cfg` on `network` (the anisotropic reservoir).
pub fn run_stream(cfg: &Config, network: &Network) -> Result<StreamRun> {
    let f = &cfg.figures;
    let mut neuron = compartment(cfg.loihi.get(Net::Anisotropic));
    neuron.decay_u_4096 = f.stream_decay_u_4096 as u16;
    neuron.decay_v_4096 = f.stream_decay_v_4096 as u16;
    let reservoir = reservoir_with(network, cfg.loihi.anisotropic.inh_weight_exp);
    // The stream figure shows the reservoir only; the pool does not project back, so leaving it out
    // does not change the E spikes.
    let out = run_protocol(&reservoir, &neuron, None, &stream_protocol(cfg))?;
    let spikes: Vec<(u32, u32)> = out
        .exc_spikes
        .iter()
        .map(|&(_, step, n)| (step, n))
        .collect();
    bin_rates(
        &spikes,
        network.n_exc,
        network.exc_side,
        f.stream_steps,
        f.stream_bin_steps,
    )
}

/// Bins (step, E neuron) spikes into non-overlapping windows of `bin_steps`; a last partial window
/// is dropped (with the config's 2000 / 50 there is none).
pub fn bin_rates(
    spikes: &[(u32, u32)],
    n_exc: usize,
    exc_side: usize,
    steps: u32,
    bin_steps: u32,
) -> Result<StreamRun> {
    ensure!(
        bin_steps >= 1 && steps >= bin_steps,
        "stream: {steps} steps hold no complete bin of {bin_steps} steps"
    );
    let n_bins = (steps / bin_steps) as usize;
    let mut rate = vec![vec![0.0; n_exc]; n_bins];
    let mut total = 0u64;
    for &(step, n) in spikes {
        ensure!(
            (n as usize) < n_exc && step < steps,
            "stream: spike ({step}, {n}) outside {steps} steps x {n_exc} E neurons"
        );
        total += 1;
        let b = (step / bin_steps) as usize;
        if b < n_bins {
            rate[b][n as usize] += 1.0;
        }
    }
    rate.iter_mut()
        .flatten()
        .for_each(|r| *r /= bin_steps as f64);
    Ok(StreamRun {
        exc_side,
        bin_steps,
        rate,
        mean_rate_per_step: total as f64 / (n_exc as f64 * steps as f64),
        steps,
    })
}

impl StreamRun {
    /// Mean E rate (spikes per neuron per step) of every bin.
    pub fn bin_means(&self) -> Vec<f64> {
        self.rate
            .iter()
            .map(|r| r.iter().sum::<f64>() / r.len() as f64)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_count_spikes_per_step_and_mean_covers_all_steps() {
        // 2×2 grid, 6 steps, bins of 3: neuron 1 spikes at 0 and 2, neuron 3 at 4.
        let run = bin_rates(&[(0, 1), (2, 1), (4, 3)], 4, 2, 6, 3).unwrap();
        assert_eq!(
            run.rate,
            vec![
                vec![0.0, 2.0 / 3.0, 0.0, 0.0],
                vec![0.0, 0.0, 0.0, 1.0 / 3.0]
            ]
        );
        assert_eq!(run.mean_rate_per_step, 3.0 / 24.0);
        assert_eq!(run.bin_means(), vec![2.0 / 12.0, 1.0 / 12.0]);
    }

    #[test]
    fn partial_last_bin_is_dropped_but_counted_in_the_mean() {
        let run = bin_rates(&[(0, 0), (6, 0)], 1, 1, 7, 3).unwrap();
        assert_eq!(run.rate.len(), 2);
        assert_eq!(run.mean_rate_per_step, 2.0 / 7.0);
        assert!(bin_rates(&[(7, 0)], 1, 1, 7, 3).is_err());
        assert!(bin_rates(&[], 1, 1, 2, 3).is_err());
    }
}
