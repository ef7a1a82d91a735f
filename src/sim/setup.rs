//! From the config to the simulators' parameters: the compartment, the protocol and the pooling
//! layer of one network as `[loihi.*]`, `[protocol]` and `[pooling]` state them, and the protocol
//! run of one reservoir (what the `spikes` stage does, also used by benchmarks and figures).

use anyhow::Result;

use super::loihi::CompartmentParams;
use super::pooling::PoolParams;
use super::protocol::{run_protocol, Edges, ProtocolOutput, ProtocolParams, Reservoir};
use crate::config::{Config, LoihiNeuron, Net};
use crate::network::Network;

/// The config's compartment section as simulator parameters (ranges were validated on load).
pub fn compartment(n: &LoihiNeuron) -> CompartmentParams {
    CompartmentParams {
        decay_u_4096: n.decay_u_4096 as u16,
        decay_v_4096: n.decay_v_4096 as u16,
        vth_mant: n.vth_mant as i32,
        refractory_delay: n.refractory_delay_steps as u8,
        bias_mant: n.bias_mant as i32,
        bias_exp: n.bias_exp as u8,
        weight_exp: n.weight_exp as i8,
    }
}

pub fn protocol_params(cfg: &Config, net: Net) -> ProtocolParams {
    let p = &cfg.protocol;
    let pos = p.patch(net);
    ProtocolParams {
        trials: p.trials as u16,
        reset_steps: p.reset_steps,
        input_step: p.input_step,
        record_start_step: p.record_start_step,
        record_steps: p.record_steps,
        gens_per_neuron: p.gens(net),
        input_weight_mant: p.input_weight_mant as i16,
        patch_row: pos.patch_row,
        patch_col: pos.patch_col,
        patch_size: p.patch_size,
        omitted_per_trial: p.omitted_per_trial,
        omitted_block_side: p.omitted_block_side.unwrap_or(1),
    }
}

/// The E neurons of one network's input patch (driven by the generators): what the studies
/// leave out of every activity, stability and similarity measure.
pub fn input_neurons(cfg: &Config, net: Net) -> Result<Vec<u32>> {
    super::protocol::patch_neurons(&protocol_params(cfg, net), cfg.exc_side(net))
}

pub fn pool_params(cfg: &Config, net: Net) -> PoolParams {
    let reservoir_exp = cfg.loihi.get(net).weight_exp;
    let pool_exp = cfg.pooling.weight_exp(net, reservoir_exp);
    PoolParams {
        grid_side: cfg.exc_side(net),
        window: cfg.pooling.window_grid_units,
        weight_mant: cfg.pooling.weight(net) as i16,
        weight_exp: (pool_exp != reservoir_exp).then_some(pool_exp as i8),
    }
}

/// A network as the Loihi simulator takes it: its rows by source, borrowed (no copy), with the I
/// neurons' own weight exponent if a size rule gives them one.
pub fn reservoir_with(network: &Network, inh_weight_exp: Option<i32>) -> Reservoir<'_> {
    let s = network.synapses();
    Reservoir {
        edges: Edges::Rows {
            offsets: s.offsets(),
            targets: s.targets(),
            weights: s.weights(),
        },
        n_neurons: network.n_neurons() as u32,
        n_exc: network.n_exc as u32,
        inh_weight_exp: inh_weight_exp.map(|e| e as i8),
    }
}

/// Runs the protocol of `cfg` on `network` (what the `spikes` stage does, also used by benchmarks).
pub fn simulate_protocol(cfg: &Config, net: Net, network: &Network) -> Result<ProtocolOutput> {
    let loihi = cfg.loihi.get(net);
    run_protocol(
        &reservoir_with(network, loihi.inh_weight_exp),
        &compartment(loihi),
        Some(&pool_params(cfg, net)),
        &protocol_params(cfg, net),
    )
}
