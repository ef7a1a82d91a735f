//! The mean synapses per target neuron of the authors' anisotropic draws, per population pair,
//! without drawing the network: what `size.weights = "per_target"` (crate::config::size) scales
//! the weights by, so that the summed input per target stays the paper's at every side.
//!
//! A source's draws land on fewer distinct targets the more draws share a footprint of fixed σ,
//! so the distinct in-degree is not a closed form of the draw count. It is estimated here with
//! the generator's own arithmetic ([`TargetDrawer`], [`targets_from_draws`], the E→E shift, the
//! autapses removed) on [`SAMPLE`] evenly spaced sources of each pair, each on an MT19937 stream of
//! its own (seeded by its sample index: the estimate is a function of the parameters only, not of
//! a network's seed, and does not depend on the thread count). The mean synapses per target is
//! the sample's mean per source × N_source / N_target. Its sampling error is far below the 2 %
//! the rule allows (the tests in `config::size` compare it with whole networks).

use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

use rayon::prelude::*;

use super::pelenet::{
    landscape_index, move_table, projections, shift_targets, targets_from_draws,
    PelenetAnisoParams, TargetDrawer,
};

/// Gives the config's size rule this estimate (`crate::config::size::provide_in_degree_estimate`):
/// call it before loading a config with `size.weights = "per_target"`.
pub fn install() {
    crate::config::size::provide_in_degree_estimate(of_config);
}

/// [`mean_synapses_per_target`] of the `[network.anisotropic]` values `a`.
pub fn of_config(a: &crate::config::AnisotropicNetwork, sum_duplicates: bool) -> [f64; 4] {
    mean_synapses_per_target(&super::pelenet_anisotropic(a, 0), sum_duplicates)
}

/// Sources per population pair.
pub const SAMPLE: usize = 512;

/// Mean synapses per target neuron of the pairs EE, EI, IE, II: distinct sources when repeated
/// draws collapse into one connection, every draw (autapses removed) when they are summed.
pub fn mean_synapses_per_target(p: &PelenetAnisoParams, sum_duplicates: bool) -> [f64; 4] {
    // Config loads of a sweep ask for the same few networks many times.
    static MEMO: OnceLock<Mutex<HashMap<String, [f64; 4]>>> = OnceLock::new();
    let key = format!("{p:?} {sum_duplicates}");
    let memo = MEMO.get_or_init(Default::default);
    if let Some(v) = memo.lock().map(|m| m.get(&key).copied()).ok().flatten() {
        return v;
    }
    let v = estimate(p, sum_duplicates);
    if let Ok(mut m) = memo.lock() {
        m.insert(key, v);
    }
    v
}

fn estimate(p: &PelenetAnisoParams, sum_duplicates: bool) -> [f64; 4] {
    let (n_exc, n_inh) = (p.exc_side * p.exc_side, p.inh_side * p.inh_side);
    let landscape = landscape_index(p);
    let moves = move_table(p.exc_side);
    let [ee, ei, ie, ii] = projections(p);
    // (projection, E→E shift, autapses possible, sources, targets)
    let pairs = [
        (ee, true, true, n_exc, n_exc),
        (ei, false, false, n_exc, n_inh),
        (ie, false, false, n_inh, n_exc),
        (ii, false, true, n_inh, n_inh),
    ];
    pairs.map(|(pr, shifted, autapses, n_src, n_tgt)| {
        let k = SAMPLE.min(n_src);
        let total: usize = (0..k)
            .into_par_iter()
            .map(|j| {
                let s = j * n_src / k;
                let mut drawer = TargetDrawer::new(j as u32);
                let mut raw = Vec::new();
                drawer.draw_raw(&pr, &mut raw);
                let mut t = Vec::new();
                targets_from_draws(&pr, s, &raw, &mut t);
                if shifted {
                    let l = landscape[s];
                    if l != 0 {
                        shift_targets(&mut t, p.shift * moves[(l % 8) as usize], n_exc);
                    }
                }
                if autapses {
                    t.retain(|&x| x != s as i64);
                }
                if !sum_duplicates {
                    t.sort_unstable();
                    t.dedup();
                }
                t.len()
            })
            .sum();
        total as f64 / k as f64 * n_src as f64 / n_tgt as f64
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimate against the paper's whole network (seed 2): within 0.5 % for every pair,
    /// collapsed; summed, the draws less the autapses.
    #[test]
    fn the_estimate_matches_the_papers_network() {
        let p = PelenetAnisoParams::paper();
        let net = super::super::pelenet::generate_anisotropic(&p).unwrap();
        let mut count = [0usize; 4];
        for e in net.edges() {
            count[net.block_of(e) as usize] += 1;
        }
        let targets = [3600.0, 900.0, 3600.0, 900.0];
        let est = mean_synapses_per_target(&p, false);
        for b in 0..4 {
            let whole = count[b] as f64 / targets[b];
            assert!(
                (est[b] / whole - 1.0).abs() < 0.005,
                "pair {b}: estimate {} against {whole}",
                est[b]
            );
        }
        let summed = mean_synapses_per_target(&p, true);
        // E→I and I→E cannot hit the source itself: every draw is a synapse.
        // 3600 E sources × 45 draws onto 900 I targets; 900 × 180 onto 3600 E.
        assert_eq!((summed[1], summed[2]), (180.0, 45.0));
        assert!(summed[0] < 180.0 && summed[0] > 170.0, "{}", summed[0]);
        assert!(summed[3] < 180.0 && summed[3] > 40.0, "{}", summed[3]);
    }
}
