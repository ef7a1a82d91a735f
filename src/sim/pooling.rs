//! The pooling layer of `docs/model.md` §5 (PeleNet `network/output.py`): two interleaved
//! grids of square windows over the E grid, each window summed by one pool compartment.
//!
//! With T[r, c] = side·r + c and i, j = 0..side/window, k = 2·(grid·i + j):
//! - pool neuron k (even) receives rows window·i .. +window × cols window·j .. +window;
//! - pool neuron k+1 (odd) receives the same window moved by (−⌊window/2⌋, −⌊window/2⌋),
//!   torus-wrapped (an odd window, which only a size rule makes, moves by the smaller half).
//!
//! So every E neuron feeds exactly two pool neurons, and for the paper (side 60, window 10) there are
//! 2·36 = 72 pool neurons.

use crate::sim::loihi::{WEIGHT_MANT_MAX, WEIGHT_MANT_MIN};
use anyhow::{ensure, Result};

/// Geometry and weight of the pooling layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PoolParams {
    /// Side of the square E grid (E id = side·row + col).
    pub grid_side: u32,
    /// Side of one pooling window, in E neurons (`partitioningClusterSize`).
    pub window: u32,
    /// E→pool weight mantissa (`outputWeightValue`).
    pub weight_mant: i16,
    /// Weight exponent of the pool compartments, where it differs from the reservoir's (a size
    /// rule that scales the pool weight, `crate::config::size`); `None`: the reservoir's.
    pub weight_exp: Option<i8>,
}

impl PoolParams {
    /// Anisotropic network: 60×60 grid, 10×10 windows, weight 4 (256 per E spike in u).
    pub fn paper_aniso() -> Self {
        Self {
            grid_side: 60,
            window: 10,
            weight_mant: 4,
            weight_exp: None,
        }
    }

    /// Random network: the same windows with weight 1.
    pub fn paper_random() -> Self {
        Self {
            grid_side: 60,
            window: 10,
            weight_mant: 1,
            weight_exp: None,
        }
    }

    pub fn validate(&self) -> Result<()> {
        ensure!(
            self.grid_side > 0 && self.window > 0,
            "pool layer: grid side {} and window {} must both be positive",
            self.grid_side,
            self.window
        );
        ensure!(
            self.grid_side.is_multiple_of(self.window),
            "pool layer: window {} does not divide the E grid side {} (the windows must tile the grid)",
            self.window,
            self.grid_side
        );
        ensure!(
            (WEIGHT_MANT_MIN..=WEIGHT_MANT_MAX).contains(&self.weight_mant),
            "pool layer: weight mantissa {} is outside {WEIGHT_MANT_MIN}..={WEIGHT_MANT_MAX}",
            self.weight_mant
        );
        ensure!(
            (self.grid_side as u64).pow(2) <= u32::MAX as u64,
            "pool layer: grid side {} gives more E neurons than u32 ids can address",
            self.grid_side
        );
        Ok(())
    }

    /// Windows per grid row (6 for the paper).
    pub fn windows_per_side(&self) -> u32 {
        self.grid_side / self.window
    }

    /// Number of pool neurons: two interleaved grids of windows (72 for the paper).
    pub fn n_pool(&self) -> u32 {
        2 * self.windows_per_side().pow(2)
    }
}

/// The E→pool synapses `(E id, first_pool_id + pool index, weight_mant)`, grouped by pool neuron.
pub fn pool_edges(params: &PoolParams, first_pool_id: u32) -> Result<Vec<(u32, u32, i16)>> {
    params.validate()?;
    let (side, window) = (params.grid_side, params.window);
    let grid = params.windows_per_side();
    ensure!(
        first_pool_id as u64 + params.n_pool() as u64 <= u32::MAX as u64 + 1,
        "pool layer: pool ids starting at {first_pool_id} overflow u32"
    );
    let half = window / 2;
    let mut edges = Vec::with_capacity(2 * (side as usize).pow(2));
    for i in 0..grid {
        for j in 0..grid {
            let k = 2 * (grid * i + j);
            // Even: aligned window. Odd: moved by −half along both axes; adding side − half
            // before the modulo is the torus wrap without negative numbers.
            for (pool, shift) in [(k, 0), (k + 1, side - half)] {
                for dr in 0..window {
                    let row = (window * i + dr + shift) % side;
                    for dc in 0..window {
                        let col = (window * j + dc + shift) % side;
                        edges.push((side * row + col, first_pool_id + pool, params.weight_mant));
                    }
                }
            }
        }
    }
    Ok(edges)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn inputs_of(edges: &[(u32, u32, i16)], pool: u32) -> BTreeSet<(u32, u32)> {
        edges
            .iter()
            .filter(|e| e.1 == pool)
            .map(|e| (e.0 / 60, e.0 % 60))
            .collect()
    }

    fn rect(
        rows: impl Iterator<Item = u32> + Clone,
        cols: impl Iterator<Item = u32> + Clone,
    ) -> BTreeSet<(u32, u32)> {
        rows.flat_map(|r| cols.clone().map(move |c| (r, c)))
            .collect()
    }

    #[test]
    fn paper_layer_has_72_neurons_of_100_inputs_and_every_e_feeds_two() {
        let p = PoolParams::paper_aniso();
        assert_eq!(p.n_pool(), 72);
        let edges = pool_edges(&p, 0).unwrap();
        let mut per_pool = vec![0u32; 72];
        let mut per_e = vec![Vec::new(); 3600];
        for &(e, pool, w) in &edges {
            assert_eq!(w, 4);
            per_pool[pool as usize] += 1;
            per_e[e as usize].push(pool);
        }
        assert!(per_pool.iter().all(|&n| n == 100), "{per_pool:?}");
        for (e, pools) in per_e.iter().enumerate() {
            assert_eq!(pools.len(), 2, "E neuron {e} feeds {pools:?}");
            // One aligned (even) and one offset (odd) window.
            assert_eq!(
                pools.iter().filter(|&&k| k % 2 == 0).count(),
                1,
                "E neuron {e} feeds {pools:?}"
            );
        }
        // No window receives the same E neuron twice.
        let distinct: BTreeSet<_> = edges.iter().map(|e| (e.0, e.1)).collect();
        assert_eq!(distinct.len(), edges.len());
    }

    #[test]
    fn spec_examples_hold() {
        let edges = pool_edges(&PoolParams::paper_random(), 0).unwrap();
        assert!(edges.iter().all(|e| e.2 == 1));
        assert_eq!(inputs_of(&edges, 0), rect(0..10, 0..10));
        // docs/model.md §5: pool 1 gets rows {55..59, 0..4} × cols {55..59, 0..4}.
        assert_eq!(
            inputs_of(&edges, 1),
            rect((55..60).chain(0..5), (55..60).chain(0..5))
        );
        // pool 13 gets rows 5–14 × cols {55..59, 0..4}.
        assert_eq!(inputs_of(&edges, 13), rect(5..15, (55..60).chain(0..5)));
        // k = 2(6i + j) with i = 2, j = 3: rows 20..29 × cols 30..39.
        assert_eq!(inputs_of(&edges, 30), rect(20..30, 30..40));
    }

    #[test]
    fn pool_ids_start_after_the_reservoir() {
        let edges = pool_edges(&PoolParams::paper_aniso(), 4500).unwrap();
        let ids: BTreeSet<u32> = edges.iter().map(|e| e.1).collect();
        assert_eq!(ids, (4500..4572).collect());
    }

    #[test]
    fn bad_geometry_is_rejected() {
        let err = |p: PoolParams| pool_edges(&p, 0).unwrap_err().to_string();
        assert!(err(PoolParams {
            window: 7,
            ..PoolParams::paper_aniso()
        })
        .contains("does not divide"));
        // An odd window (a size rule at side 30 needs 5): the offset grid moves by ⌊window/2⌋.
        let odd = pool_edges(
            &PoolParams {
                grid_side: 45,
                window: 9,
                weight_mant: 4,
                weight_exp: None,
            },
            0,
        )
        .unwrap();
        assert_eq!(odd.len(), 2 * 45 * 45);
        let mut per_source = vec![0; 45 * 45];
        for e in &odd {
            per_source[e.0 as usize] += 1;
        }
        assert!(per_source.iter().all(|&n| n == 2));
        assert!(err(PoolParams {
            window: 0,
            ..PoolParams::paper_aniso()
        })
        .contains("positive"));
        assert!(err(PoolParams {
            weight_mant: 300,
            ..PoolParams::paper_aniso()
        })
        .contains("300"));
        assert_eq!(
            pool_edges(
                &PoolParams {
                    grid_side: 12,
                    window: 4,
                    weight_mant: 2,
                    weight_exp: None,
                },
                0
            )
            .unwrap()
            .len(),
            2 * 144
        );
    }
}
