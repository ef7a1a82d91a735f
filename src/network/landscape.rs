//! The native Perlin landscape: a periodic field on the torus and its 8 shift directions.
//!
//! The `noise` crate's Perlin is not periodic, so we sample its 4-D noise on a flat torus
//! embedded in 4-D: grid point (r, c) ↦ (R cos θ_r, R sin θ_r, R cos θ_c, R sin θ_c) with
//! θ = 2π·index/side and R = cells/(2π), so each circle is `cells` lattice units long — about
//! `cells` Perlin cells across the torus, like the authors' κ = 4 — and the field wraps seamlessly.
//!
//! Direction mapping: `noise`'s output is clamped to ±1 and its amplitude scaling is known to be
//! off (noise-rs #243), so we never rely on its nominal range. The sampled field is min–max
//! normalised to m ∈ [0, 1] and mapped to k = min(⌊8m⌋, 7): eight equal-width bins over the
//! realised range. A saturated plateau simply becomes a region of one direction (0 or 7).

use noise::{NoiseFn, Perlin};

/// (Δrow, Δcol) of direction k, in the order of the authors' id-offset table
/// `[+1, +side+1, +side, +side-1, -1, -side-1, -side, -side+1]`: E, SE, S, SW, W, NW, N, NE.
pub const MOVES_ROW_COL: [(i64, i64); 8] = [
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
    (-1, 0),
    (-1, 1),
];

/// The raw periodic field, row-major over the `side`² E grid.
pub fn native_field(seed: u64, side: usize, cells: u32) -> Vec<f64> {
    let h = blake3::hash(format!("aniso native landscape {seed}").as_bytes());
    let perlin = Perlin::new(u32::from_le_bytes(
        h.as_bytes()[..4].try_into().expect("4 bytes"),
    ));
    let radius = cells as f64 / std::f64::consts::TAU;
    let angle = |i: usize| std::f64::consts::TAU * i as f64 / side as f64;
    let mut out = Vec::with_capacity(side * side);
    for r in 0..side {
        let (sr, cr) = angle(r).sin_cos();
        for c in 0..side {
            let (sc, cc) = angle(c).sin_cos();
            out.push(perlin.get([radius * cr, radius * sr, radius * cc, radius * sc]));
        }
    }
    out
}

/// Direction index 0..8 of every E neuron.
pub fn native_directions(seed: u64, side: usize, cells: u32) -> Vec<u8> {
    directions_from_field(&native_field(seed, side, cells))
}

pub fn directions_from_field(field: &[f64]) -> Vec<u8> {
    let lo = field.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = field.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = hi - lo;
    field
        .iter()
        .map(|&v| {
            if span > 0.0 {
                ((8.0 * (v - lo) / span).floor() as i64).clamp(0, 7) as u8
            } else {
                0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_is_smooth_varied_and_covers_all_directions() {
        let side = 60;
        let f = native_field(2, side, 4);
        let d = directions_from_field(&f);
        let mut counts = [0usize; 8];
        d.iter().for_each(|&k| counts[k as usize] += 1);
        assert!(
            counts.iter().all(|&c| c > 0),
            "every direction occurs: {counts:?}"
        );
        // Neighbours differ much less than random pairs: the field is smooth, also across the seam.
        let at = |r: usize, c: usize| f[(r % side) * side + (c % side)];
        let mut neigh = 0.0;
        let mut far = 0.0;
        for r in 0..side {
            for c in 0..side {
                neigh += (at(r, c) - at(r, c + 1)).abs() + (at(r, c) - at(r + 1, c)).abs();
                far += (at(r, c) - at(r + side / 2, c + side / 3)).abs() * 2.0;
            }
        }
        assert!(
            neigh < 0.3 * far,
            "neighbour differences {neigh} vs distant {far}"
        );
    }

    #[test]
    fn saturated_field_maps_to_extreme_bins() {
        let d = directions_from_field(&[-1.0, -1.0, 0.0, 1.0, 1.0]);
        assert_eq!(d, vec![0, 0, 4, 7, 7]);
    }
}
