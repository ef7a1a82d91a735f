//! The drive of a reservoir: per population pair, what a target neuron receives (the `drive`
//! stage, `crate::stages::drive`; docs/model.md, "Network size").
//!
//! Every number is a mean per target neuron of the pair's target population, so that the rows of
//! two sizes compare directly: the draws the rule makes (before repeats collapse and autapses are
//! dropped), the distinct sources (rows of `edges.parquet`), the chip synapses (a summed synapse
//! of k draws counts k: its mantissa is k × the pair's), and the summed weight in engine units
//! (the Loihi current increment: mantissa × 2^(6 + weight exponent)).

use anyhow::{ensure, Result};

use super::{Block, Network};

/// One population pair's drive per target neuron.
#[derive(Clone, Debug, PartialEq)]
pub struct PairDrive {
    /// `EE`, `EI`, `IE`, `II`, or `input_E` (the generators onto the patch neurons).
    pub pair: &'static str,
    /// Target neurons of the pair.
    pub targets: u64,
    pub mean_draws: f64,
    pub mean_distinct_targets: f64,
    pub mean_synapses: f64,
    pub mean_summed_weight_per_target: f64,
}

/// The recurrent pairs' drive of `net`: `block_mants` are the pairs' mantissas (a synapse's
/// mantissa over its pair's is its number of draws), `draws_per_target` the rule's draws per
/// target neuron of each pair, `weight_exps` the weight exponent of each pair's target neurons.
pub fn recurrent_drive(
    net: &Network,
    block_mants: [i32; 4],
    draws_per_target: [f64; 4],
    weight_exps: [i32; 4],
) -> Result<Vec<PairDrive>> {
    let mut rows = [0u64; 4];
    let mut synapses = [0i64; 4];
    let mut mantissas = [0i64; 4];
    for e in net.edges() {
        let b = net.block_of(e) as usize;
        let m = block_mants[b] as i64;
        let w = e.weight_mantissa as i64;
        ensure!(
            m != 0 && w % m == 0 && w / m >= 1,
            "synapse {} → {}: mantissa {w} is not a whole number of draws of its pair's mantissa {m}",
            e.source,
            e.target
        );
        rows[b] += 1;
        synapses[b] += w / m;
        mantissas[b] += w;
    }
    let (n_exc, n_inh) = (net.n_exc as u64, net.n_inh as u64);
    Ok(Block::ALL
        .iter()
        .map(|&block| {
            let b = block as usize;
            let targets = match block {
                Block::EE | Block::IE => n_exc,
                Block::EI | Block::II => n_inh,
            };
            let per = |x: f64| x / targets.max(1) as f64;
            PairDrive {
                pair: block.label(),
                targets,
                mean_draws: draws_per_target[b],
                mean_distinct_targets: per(rows[b] as f64),
                mean_synapses: per(synapses[b] as f64),
                mean_summed_weight_per_target: per(
                    mantissas[b] as f64 * 2f64.powi(6 + weight_exps[b])
                ),
            }
        })
        .collect())
}

/// The input patch's drive: `patch_neurons` targets, each with `generators` generators of
/// mantissa `weight_mant` (one synapse each) at the network's weight exponent.
pub fn input_drive(
    patch_neurons: u64,
    generators: u32,
    weight_mant: i32,
    weight_exp: i32,
) -> PairDrive {
    let g = generators as f64;
    PairDrive {
        pair: "input_E",
        targets: patch_neurons,
        mean_draws: g,
        mean_distinct_targets: g,
        mean_synapses: g,
        mean_summed_weight_per_target: g * weight_mant as f64 * 2f64.powi(6 + weight_exp),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Edge;

    #[test]
    fn summed_synapses_count_their_draws() {
        // 2 E, 1 I: E0 → E1 twice (mantissa 24 = 2 × 12), E0 → I, I → E0.
        let edge = |source, target, weight_mantissa| Edge {
            source,
            target,
            weight_mantissa,
        };
        let net = Network::from_edges(
            4,
            1,
            2,
            1,
            vec![None; 4],
            vec![edge(0, 1, 24), edge(0, 4, 12), edge(4, 0, -48)],
        )
        .unwrap();
        let d = recurrent_drive(&net, [12, 12, -48, -48], [1.0; 4], [0; 4]).unwrap();
        assert_eq!(
            (d[0].mean_distinct_targets, d[0].mean_synapses),
            (0.25, 0.5)
        );
        assert_eq!(d[0].mean_summed_weight_per_target, 24.0 * 64.0 / 4.0);
        assert_eq!((d[1].targets, d[1].mean_synapses), (1, 1.0));
        assert_eq!(d[2].mean_summed_weight_per_target, -48.0 * 64.0 / 4.0);
        assert!(recurrent_drive(&net, [10, 12, -48, -48], [1.0; 4], [0; 4]).is_err());
        let i = input_drive(25, 40, 255, -2);
        assert_eq!(i.mean_summed_weight_per_target, 40.0 * 255.0 * 16.0);
    }
}
