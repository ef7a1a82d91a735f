//! The runs of the comparison and one run of both simulators on the same connectivity.
//!
//! * **locations**: the network of `seeds.network_anisotropic`, `runs` input patches. Run 0 is the
//!   paper's patch (`protocol.anisotropic`), the others are top-left corners drawn uniformly from
//!   the positions where the patch fits on the grid (no wrap, as PeleNet's patch shift), all distinct.
//! * **networks**: the paper's patch, `runs` network seeds. Run 0 is `seeds.network_anisotropic`,
//!   the others are distinct 32-bit seeds (numpy's `RandomState` takes 32 bits).
//!
//! So run 0 is the same network and patch in both cases (only the NEST input timing differs). All
//! draws come from `seeds.nest_comparison` streams, one per purpose, and the NEST input train of
//! run r of a case from its own stream, so no draw depends on scheduling.
//!
//! **Loihi** (docs/model.md §8): one block of the protocol — `reset_steps` reset steps, the generator input
//! (`gens_per_neuron` × `input_weight_mant`) into every patch neuron (none omitted) at `input_step`,
//! `loihi_steps` steps stored from the input step — with the anisotropic compartment parameters.
//! **NEST**: `iaf_psc_alpha` with the `[nest]` parameters, weight `weight_exc_pA` / `weight_inh_pA`
//! by the source population, `delay_ms` everywhere; one `pulsepacket_generator` (`input_spikes`
//! spikes, `input_sdev_ms` around `input_time_ms`) connected to every patch neuron with
//! `input_weight_pA` and `delay_ms`. One generator sends the same train to all its targets (NEST
//! semantics), which is what a script connecting one generator to the input population gets.
//! `sim_time_ms` at `dt_ms` from V_m = E_L; E spikes recorded.

use anyhow::{ensure, Result};
use rand::RngExt;

use super::binning::{authors_bins, fixed_origin_bins, BinnedSeries, AUTHORS_CUT_MS};
use crate::config::Config;
use crate::network::Network;
use crate::sim::nest::{
    pulse_packet_inputs, simulate_partitioned, Edge, IafPscAlphaParams, NestNetwork, PacketSharing,
    PulsePacket, RunSpec,
};
use crate::sim::protocol::{patch_neurons, run_protocol, ProtocolParams};
use crate::sim::setup::{compartment, reservoir_with};

/// The two variations of Fig. 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Case {
    /// One network, `runs` input locations.
    Locations,
    /// One input location, `runs` networks.
    Networks,
}

impl Case {
    pub const ALL: [Case; 2] = [Case::Locations, Case::Networks];
    pub fn as_str(self) -> &'static str {
        match self {
            Case::Locations => "locations",
            Case::Networks => "networks",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunPlan {
    pub case: Case,
    pub run: u32,
    pub network_seed: u64,
    pub patch_row: u32,
    pub patch_col: u32,
}

/// Every run of both cases, locations first.
pub fn plan(cfg: &Config) -> Result<Vec<RunPlan>> {
    let n = &cfg.nest;
    let p = &cfg.protocol;
    let paper_patch = (p.anisotropic.patch_row, p.anisotropic.patch_col);
    let paper_seed = cfg.seeds.network_anisotropic;
    let side = cfg.network.anisotropic.exc_side;
    ensure!(
        p.patch_size <= side,
        "the {0}x{0} input patch does not fit on the {side}x{side} grid",
        p.patch_size
    );
    let positions = (side - p.patch_size + 1) as u64;
    ensure!(
        n.runs as u64 <= positions * positions,
        "nest.runs = {} distinct input locations do not fit on the grid ({} positions)",
        n.runs,
        positions * positions
    );
    let mut rng = crate::rng::stream(cfg.seeds.nest_comparison, "nest_comparison/locations", 0);
    let mut locations = vec![paper_patch];
    while locations.len() < n.runs as usize {
        let loc = (
            rng.random_range(0..positions) as u32,
            rng.random_range(0..positions) as u32,
        );
        if !locations.contains(&loc) {
            locations.push(loc);
        }
    }
    let mut rng = crate::rng::stream(
        cfg.seeds.nest_comparison,
        "nest_comparison/network_seeds",
        0,
    );
    let mut seeds = vec![paper_seed];
    while seeds.len() < n.runs as usize {
        let s = rng.random::<u32>() as u64;
        if !seeds.contains(&s) {
            seeds.push(s);
        }
    }
    let mut out = Vec::new();
    for (run, &(patch_row, patch_col)) in locations.iter().enumerate() {
        out.push(RunPlan {
            case: Case::Locations,
            run: run as u32,
            network_seed: paper_seed,
            patch_row,
            patch_col,
        });
    }
    for (run, &network_seed) in seeds.iter().enumerate() {
        let (patch_row, patch_col) = paper_patch;
        out.push(RunPlan {
            case: Case::Networks,
            run: run as u32,
            network_seed,
            patch_row,
            patch_col,
        });
    }
    Ok(out)
}

/// What one run produced. NEST series are truncated to `loihi_steps` bins.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// E neurons of the network (the population every rate is divided by).
    pub n_exc: usize,
    pub loihi: BinnedSeries,
    /// E spikes (time_ms, neuron) in recorder order.
    pub nest_spikes: Vec<(f64, u32)>,
    pub nest_authors: BinnedSeries,
    pub nest_fixed_origin: BinnedSeries,
}

/// The Loihi protocol of one comparison run (1 block, nothing omitted, stored from the input step).
pub fn loihi_protocol(cfg: &Config, plan: &RunPlan) -> ProtocolParams {
    let p = &cfg.protocol;
    ProtocolParams {
        trials: 1,
        reset_steps: p.reset_steps,
        input_step: p.input_step,
        record_start_step: p.input_step,
        record_steps: cfg.nest.loihi_steps,
        gens_per_neuron: p.gens_per_neuron,
        input_weight_mant: p.input_weight_mant as i16,
        patch_row: plan.patch_row,
        patch_col: plan.patch_col,
        patch_size: p.patch_size,
        omitted_per_trial: 0,
        omitted_block_side: 1,
    }
}

pub fn nest_params(cfg: &Config) -> IafPscAlphaParams {
    let n = &cfg.nest;
    IafPscAlphaParams {
        c_m_pf: n.C_m_pF,
        tau_m_ms: n.tau_m_ms,
        e_l_mv: n.E_L_mV,
        v_th_mv: n.V_th_mV,
        v_reset_mv: n.V_reset_mV,
        t_ref_ms: n.t_ref_ms,
        tau_syn_ex_ms: n.tau_syn_ex_ms,
        tau_syn_in_ms: n.tau_syn_in_ms,
        i_e_pa: n.I_e_pA,
        v_min_mv: None,
    }
}

pub fn pulse_packet(cfg: &Config) -> PulsePacket {
    PulsePacket::single(
        cfg.nest.input_spikes,
        cfg.nest.input_sdev_ms,
        cfg.nest.input_time_ms,
    )
}

/// NEST edges of `network` (the anisotropic reservoir): the weight is its population pair's J
/// (the source population's, unless a size rule sets the pairs apart) times the synapse's
/// mantissa over the pair's, which is 1 but for repeated draws summed into one synapse.
pub fn nest_edges(cfg: &Config, network: &Network) -> Vec<Edge> {
    let n = &cfg.nest;
    let a = &cfg.network.anisotropic;
    let j = crate::config::pair_mantissas(n.weight_exc_pA, n.weight_inh_pA, n.block_weights_pA);
    let m = a.block_mants();
    network
        .edges()
        .map(|e| {
            let b = network.block_of(e) as usize;
            let weight_pa = if e.weight_mantissa as i32 == m[b] {
                j[b]
            } else {
                j[b] * e.weight_mantissa as f64 / m[b] as f64
            };
            Edge {
                source: e.source,
                target: e.target,
                weight_pa,
                delay_ms: n.delay_ms,
            }
        })
        .collect()
}

/// `network` in NEST form (built once per network, shared by its runs).
pub fn nest_network(cfg: &Config, network: &Network) -> Result<NestNetwork> {
    NestNetwork::build(
        network.n_neurons(),
        &nest_edges(cfg, network),
        cfg.nest.dt_ms,
    )
}

/// Runs both simulators for `plan` on `network`, whose NEST form is `nest_net` (builtin NEST engine,
/// single-threaded; runs are the parallel unit).
pub fn simulate_run(
    cfg: &Config,
    network: &Network,
    nest_net: &NestNetwork,
    plan: &RunPlan,
) -> Result<RunOutput> {
    simulate_run_with(cfg, network, plan, |spec| builtin_spikes(nest_net, spec))
}

/// Every spike of our NEST simulator's run `spec` on `net`, (time_ms, neuron) in time order, one thread.
pub fn builtin_spikes(net: &NestNetwork, spec: &RunSpec) -> Result<Vec<(f64, u32)>> {
    Ok(simulate_partitioned(net, spec, 1)?
        .spikes
        .iter()
        .map(|s| (s.time_ms, s.neuron))
        .collect())
}

/// Runs both simulators for `plan` on `network`; `nest` simulates the NEST run it is given and
/// returns every spike, (time_ms, neuron) in time order (see [`super::engine`]).
pub fn simulate_run_with(
    cfg: &Config,
    network: &Network,
    plan: &RunPlan,
    nest: impl FnOnce(&RunSpec) -> Result<Vec<(f64, u32)>>,
) -> Result<RunOutput> {
    let n_exc = network.n_exc as u32;
    let steps = cfg.nest.loihi_steps as usize;

    let protocol = loihi_protocol(cfg, plan);
    let reservoir = reservoir_with(network, cfg.loihi.anisotropic.inh_weight_exp);
    let out = run_protocol(
        &reservoir,
        &compartment(&cfg.loihi.anisotropic),
        None,
        &protocol,
    )?;
    let loihi_spikes: Vec<(u32, u32)> = out.exc_spikes.iter().map(|&(_, s, n)| (s, n)).collect();
    let loihi = BinnedSeries::from_steps(&loihi_spikes, steps);

    let n = &cfg.nest;
    let patch = patch_neurons(&protocol, network.exc_side as u32)?;
    let mut rng = crate::rng::stream(
        cfg.seeds.nest_comparison,
        &format!("nest_comparison/input/{}", plan.case.as_str()),
        plan.run as u64,
    );
    let inputs = pulse_packet_inputs(
        &pulse_packet(cfg),
        &patch,
        n.input_weight_pA,
        n.delay_ms,
        n.dt_ms,
        PacketSharing::SharedTrain,
        &mut rng,
    )?;
    let spec = RunSpec {
        params: nest_params(cfg),
        inputs: &inputs,
        v0_mv: None,
        t_ms: n.sim_time_ms,
        record_neurons: &[],
    };
    let nest_spikes: Vec<(f64, u32)> = nest(&spec)?
        .into_iter()
        .filter(|&(_, neuron)| neuron < n_exc)
        .collect();
    let nest_authors = authors_bins(&nest_spikes, AUTHORS_CUT_MS).truncated(steps);
    let fixed_bins = ((n.sim_time_ms + 1e-9).floor() as usize).min(steps);
    let nest_fixed_origin = fixed_origin_bins(&nest_spikes, fixed_bins);
    Ok(RunOutput {
        n_exc: network.n_exc,
        loihi,
        nest_spikes,
        nest_authors,
        nest_fixed_origin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> Config {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline.toml");
        crate::config::load(&path).unwrap().config
    }

    #[test]
    fn plan_draws_distinct_locations_and_seeds_and_keeps_the_paper_run_first() {
        let mut cfg = config();
        cfg.nest.runs = 40;
        let plans = plan(&cfg).unwrap();
        assert_eq!(plans.len(), 80);
        let side = cfg.network.anisotropic.exc_side;
        let size = cfg.protocol.patch_size;
        let (loc, net): (Vec<&RunPlan>, Vec<&RunPlan>) =
            plans.iter().partition(|p| p.case == Case::Locations);
        let paper = (
            cfg.protocol.anisotropic.patch_row,
            cfg.protocol.anisotropic.patch_col,
        );
        assert_eq!((loc[0].patch_row, loc[0].patch_col), paper);
        assert!(net.iter().all(|p| (p.patch_row, p.patch_col) == paper));
        assert!(loc
            .iter()
            .all(|p| p.network_seed == cfg.seeds.network_anisotropic));
        assert_eq!(net[0].network_seed, cfg.seeds.network_anisotropic);
        assert!(loc
            .iter()
            .all(|p| p.patch_row + size <= side && p.patch_col + size <= side));
        let mut l: Vec<_> = loc.iter().map(|p| (p.patch_row, p.patch_col)).collect();
        let mut s: Vec<_> = net.iter().map(|p| p.network_seed).collect();
        l.sort_unstable();
        l.dedup();
        s.sort_unstable();
        s.dedup();
        assert_eq!((l.len(), s.len()), (40, 40));
        assert!(s.iter().all(|&x| x <= u32::MAX as u64));
        // Fewer runs are a prefix of more runs: the stream does not depend on the count.
        cfg.nest.runs = 15;
        assert_eq!(plan(&cfg).unwrap()[..15], plans[..15]);
        cfg.nest.runs = 53 * 53;
        cfg.protocol.patch_size = 9; // 52 x 52 positions < 53 x 53 runs
        assert!(plan(&cfg).is_err());
    }

    #[test]
    fn nest_weights_follow_the_source_population() {
        let cfg = config();
        let net = Network::from_edges(
            4,
            1,
            2,
            1,
            vec![None; 4],
            vec![
                crate::network::Edge {
                    source: 0,
                    target: 4,
                    weight_mantissa: 12,
                },
                crate::network::Edge {
                    source: 4,
                    target: 1,
                    weight_mantissa: -48,
                },
            ],
        )
        .unwrap();
        let e = nest_edges(&cfg, &net);
        assert_eq!(
            (e[0].weight_pa, e[1].weight_pa),
            (cfg.nest.weight_exc_pA, cfg.nest.weight_inh_pA)
        );
        assert!(e.iter().all(|x| x.delay_ms == cfg.nest.delay_ms));
    }
}
