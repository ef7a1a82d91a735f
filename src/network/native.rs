//! Our own generator: the structure of the authors' networks (docs/model.md §1–2) without their
//! numerical quirks, on seeded ChaCha8 streams. Used for seed ensembles and for anyone who wants a
//! clean torus model.
//!
//! Differences from the authors' generator (`pelenet`), all deliberate:
//! * the source row is an integer (no Python-3 fractional row), and targets wrap on the 2-D torus
//!   (no id-space spill from column `side` into the next row);
//! * the E→E shift is a true 2-D torus move, and every E neuron is shifted (no "index 0 = none");
//! * the landscape is periodic 4-D Perlin noise sampled on a torus, mapped to 8 equal-width
//!   direction bins after min–max normalisation (see [`super::landscape`]).
//!
//! Kept from the authors: `int(p · N_target)` draws per source with replacement, distance
//! 1 + |N(0, σ)| at a uniform angle, σ in target-grid units, duplicates collapsed, no autapses in
//! E→E and I→I, and the random network's Bernoulli draw per (target, source) pair.

use rand::RngExt;
use rayon::prelude::*;
use statrs::distribution::Normal;

use super::landscape::{native_directions, MOVES_ROW_COL};
use super::types::{Edge, Network};
use crate::config::{AnisotropicNetwork, RandomNetwork};
use crate::rng::stream;

/// Targets of one source on a square target grid, as (row, col) after wrap.
#[allow(clippy::too_many_arguments)]
pub(crate) fn gauss_targets(
    rng: &mut impl rand::Rng,
    src_row: usize,
    src_col: usize,
    src_side: usize,
    tgt_side: usize,
    ncon: usize,
    sigma: f64,
) -> Vec<(usize, usize)> {
    let scale = tgt_side as f64 / src_side as f64;
    let (y0, x0) = (src_row as f64 * scale, src_col as f64 * scale);
    let normal = Normal::new(0.0, 1.0).expect("valid normal");
    (0..ncon)
        .map(|_| {
            let phi = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let dist = 1.0 + (sigma * rng.sample(normal)).abs();
            let row = (y0 + dist * phi.sin()).round() as i64;
            let col = (x0 + dist * phi.cos()).round() as i64;
            (
                row.rem_euclid(tgt_side as i64) as usize,
                col.rem_euclid(tgt_side as i64) as usize,
            )
        })
        .collect()
}

fn sorted_unique(mut v: Vec<u32>) -> Vec<u32> {
    v.sort_unstable();
    v.dedup();
    v
}

pub fn anisotropic(p: &AnisotropicNetwork, seed: u64) -> Network {
    let (es, is) = (p.exc_side as usize, p.inh_side as usize);
    let (n_exc, n_inh) = (es * es, is * is);
    let ncon_e = p
        .draws_to_exc
        .map_or((p.p_conn * n_exc as f64) as usize, |d| d as usize);
    let ncon_i = p
        .draws_to_inh
        .map_or((p.p_conn * n_inh as f64) as usize, |d| d as usize);
    let direction = native_directions(seed, es, p.perlin_cells_per_side);
    let shift = p.shift_grid_units as i64;

    let targets_of = |src: usize| -> Vec<Edge> {
        let is_exc = src < n_exc;
        let (side, local) = if is_exc { (es, src) } else { (is, src - n_exc) };
        let (r, c) = (local / side, local % side);
        let weight = if is_exc {
            p.weight_exc_mant
        } else {
            p.weight_inh_mant
        } as i16;
        let pop = if is_exc { "E" } else { "I" };
        let mut rng_e = stream(seed, &format!("native/{pop}E"), src as u64);
        let mut rng_i = stream(seed, &format!("native/{pop}I"), src as u64);
        let mut to_e: Vec<u32> =
            gauss_targets(&mut rng_e, r, c, side, es, ncon_e, p.sigma_exc_grid_units)
                .into_iter()
                .map(|(tr, tc)| {
                    let (mut tr, mut tc) = (tr as i64, tc as i64);
                    if is_exc {
                        let (dr, dc) = MOVES_ROW_COL[direction[src] as usize];
                        tr = (tr + dr * shift).rem_euclid(es as i64);
                        tc = (tc + dc * shift).rem_euclid(es as i64);
                    }
                    (tr as usize * es + tc as usize) as u32
                })
                .collect();
        let mut to_i: Vec<u32> =
            gauss_targets(&mut rng_i, r, c, side, is, ncon_i, p.sigma_inh_grid_units)
                .into_iter()
                .map(|(tr, tc)| (n_exc + tr * is + tc) as u32)
                .collect();
        // No autapses within E→E and I→I.
        to_e.retain(|&t| t as usize != src);
        to_i.retain(|&t| t as usize != src);
        let mut all = sorted_unique(to_e);
        all.extend(sorted_unique(to_i));
        all.into_iter()
            .map(|t| Edge {
                source: src as u32,
                target: t,
                weight_mantissa: weight,
            })
            .collect()
    };
    let edges: Vec<Edge> = (0..n_exc + n_inh)
        .into_par_iter()
        .flat_map_iter(targets_of)
        .collect();
    Network::from_edges(
        n_exc,
        n_inh,
        es,
        is,
        direction.into_iter().map(Some).collect(),
        edges,
    )
    .expect("native edges are unique and sorted by (source, target)")
}

pub fn random(p: &RandomNetwork, seed: u64) -> Network {
    let (es, is) = (p.exc_side as usize, p.inh_side as usize);
    let (n_exc, n_inh) = (es * es, is * is);
    let n = n_exc + n_inh;
    // One stream per target row, as the authors drew one Bernoulli vector per target.
    let mut edges: Vec<Edge> = (0..n)
        .into_par_iter()
        .flat_map_iter(|tgt| {
            let mut rng = stream(seed, "native/random", tgt as u64);
            (0..n)
                .filter(move |&src| src != tgt && rng.random::<f64>() < p.p_conn)
                .map(move |src| Edge {
                    source: src as u32,
                    target: tgt as u32,
                    weight_mantissa: if src < n_exc {
                        p.weight_exc_mant
                    } else {
                        p.weight_inh_mant
                    } as i16,
                })
        })
        .collect();
    edges.par_sort_unstable_by_key(|e| (e.source, e.target));
    Network::from_edges(n_exc, n_inh, es, is, vec![None; n_exc], edges)
        .expect("native edges are unique and sorted by (source, target)")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// P(1 + |N(0, σ)| ≤ r).
    fn shifted_half_normal_cdf(r: f64, sigma: f64) -> f64 {
        if r <= 1.0 {
            0.0
        } else {
            libm::erf((r - 1.0) / (sigma * std::f64::consts::SQRT_2))
        }
    }

    #[test]
    fn target_distance_follows_one_plus_half_normal() {
        let (side, sigma, n) = (60usize, 12.0, 200_000usize);
        let mut rng = stream(9, "test/distances", 0);
        let draws = gauss_targets(&mut rng, 0, 0, side, side, n, sigma);
        let wrap = |d: usize| {
            if d > side / 2 {
                d as f64 - side as f64
            } else {
                d as f64
            }
        };
        let dist: Vec<f64> = draws.iter().map(|&(r, c)| wrap(r).hypot(wrap(c))).collect();
        // Rounding moves a target by at most √2/2; the torus folds back draws beyond side/2.
        let slack = std::f64::consts::FRAC_1_SQRT_2;
        let folded = 1.0 - shifted_half_normal_cdf(side as f64 / 2.0 - slack, sigma);
        for r in [2.0, 4.0, 7.0, 10.0, 15.0, 20.0] {
            let emp = dist.iter().filter(|&&d| d <= r).count() as f64 / n as f64;
            let se = (emp * (1.0 - emp) / n as f64).sqrt().max(1e-4);
            let lo = shifted_half_normal_cdf(r - slack, sigma) - 4.0 * se;
            let hi = shifted_half_normal_cdf(r + slack, sigma) + folded + 4.0 * se;
            assert!(
                emp >= lo && emp <= hi,
                "P(dist <= {r}) = {emp:.4}, expected in [{lo:.4}, {hi:.4}]"
            );
        }
        // The push-away keeps continuous distances >= 1: the source cell itself is rare
        // (only reachable through rounding of distances in [1, 1.5)).
        let at_source = draws.iter().filter(|&&(r, c)| r == 0 && c == 0).count() as f64 / n as f64;
        assert!(at_source < shifted_half_normal_cdf(1.0 + slack, sigma));
    }
}
