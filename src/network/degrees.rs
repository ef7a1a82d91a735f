//! Per-block degree statistics, as the check values define them: out-degree = distinct targets of
//! each source of the block's source population, in-degree = distinct sources of each target of
//! its target population (neurons without any synapse in the block count as 0).

use super::{Block, Network};

#[derive(Clone, Debug, PartialEq)]
pub struct DegreeStats {
    pub min: u32,
    pub mean: f64,
    pub max: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct BlockDegrees {
    pub block: Block,
    pub nnz: u64,
    pub out_degree: DegreeStats,
    pub in_degree: DegreeStats,
}

fn stats(counts: &[u32]) -> DegreeStats {
    let sum: u64 = counts.iter().map(|&c| c as u64).sum();
    DegreeStats {
        min: counts.iter().copied().min().unwrap_or(0),
        mean: sum as f64 / counts.len().max(1) as f64,
        max: counts.iter().copied().max().unwrap_or(0),
    }
}

pub fn block_degrees(net: &Network) -> Vec<BlockDegrees> {
    let (ne, ni) = (net.n_exc, net.n_inh);
    Block::ALL
        .iter()
        .map(|&block| {
            let (src_off, n_src, tgt_off, n_tgt) = match block {
                Block::EE => (0, ne, 0, ne),
                Block::EI => (0, ne, ne, ni),
                Block::IE => (ne, ni, 0, ne),
                Block::II => (ne, ni, ne, ni),
            };
            let mut out = vec![0u32; n_src];
            let mut inn = vec![0u32; n_tgt];
            let mut nnz = 0u64;
            for e in net.edges().filter(|&e| net.block_of(e) == block) {
                out[e.source as usize - src_off] += 1;
                inn[e.target as usize - tgt_off] += 1;
                nnz += 1;
            }
            BlockDegrees {
                block,
                nnz,
                out_degree: stats(&out),
                in_degree: stats(&inn),
            }
        })
        .collect()
}
