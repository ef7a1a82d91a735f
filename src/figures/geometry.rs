//! Geometry behind Figs. 1 and 2: the pool windows as drawable rectangles, the direction field's
//! counts, and the connection profile of one source drawn many times.

use anyhow::{ensure, Result};

use crate::config::{AnisotropicNetwork, Generator};
use crate::network::landscape::MOVES_ROW_COL;
use crate::network::pelenet::{move_table, shift_targets, Grid, Projection, TargetDrawer};
use crate::sim::pooling::PoolParams;

/// A rectangle of E grid cells: rows `row..row + rows`, cols `col..col + cols` (no wrap).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellRect {
    pub row: u32,
    pub col: u32,
    pub rows: u32,
    pub cols: u32,
}

/// One pool neuron's window, split at the torus seam into at most four rectangles.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PoolWindow {
    /// Pool neuron id: even = aligned grid, odd = grid offset by (−window/2, −window/2).
    pub id: u32,
    pub pieces: Vec<CellRect>,
    /// Top-left corner of the (unwrapped) window, may be negative for the offset grid.
    pub origin: (i64, i64),
}

/// Splits the interval `start..start + len` (start may be negative) on a ring of `side` cells
/// into at most two non-wrapping pieces (begin, length).
fn split_on_ring(start: i64, len: u32, side: u32) -> Vec<(u32, u32)> {
    let s = start.rem_euclid(side as i64) as u32;
    if s + len <= side {
        vec![(s, len)]
    } else {
        vec![(s, side - s), (0, s + len - side)]
    }
}

/// The 2·(side/window)² pool windows in id order, as in `sim::pooling::pool_edges`
/// (`docs/model.md` §5): k = 2(g·i + j) covers rows window·i.. × cols window·j.., k + 1 the
/// same window moved by (−window/2, −window/2) with torus wrap.
pub fn pool_windows(p: &PoolParams) -> Result<Vec<PoolWindow>> {
    p.validate()?;
    let (side, w, g) = (p.grid_side, p.window, p.windows_per_side());
    let mut out = Vec::with_capacity(p.n_pool() as usize);
    for i in 0..g {
        for j in 0..g {
            let k = 2 * (g * i + j);
            for (id, shift) in [(k, 0i64), (k + 1, -((w / 2) as i64))] {
                let (r0, c0) = ((w * i) as i64 + shift, (w * j) as i64 + shift);
                let mut pieces = Vec::new();
                for &(row, rows) in &split_on_ring(r0, w, side) {
                    for &(col, cols) in &split_on_ring(c0, w, side) {
                        pieces.push(CellRect {
                            row,
                            col,
                            rows,
                            cols,
                        });
                    }
                }
                out.push(PoolWindow {
                    id,
                    pieces,
                    origin: (r0, c0),
                });
            }
        }
    }
    Ok(out)
}

/// How many windows cover each E cell (row-major); the pooling layer needs exactly 2 everywhere.
pub fn coverage(windows: &[PoolWindow], side: u32) -> Vec<u32> {
    let mut c = vec![0u32; (side * side) as usize];
    for r in windows.iter().flat_map(|w| &w.pieces) {
        for row in r.row..r.row + r.rows {
            for col in r.col..r.col + r.cols {
                c[(row * side + col) as usize] += 1;
            }
        }
    }
    c
}

/// Counts of the E→E shift directions: index 0 = no shift (`None`), 1 + k = direction k.
pub fn direction_counts(direction: &[Option<u8>]) -> Result<[usize; 9]> {
    let mut counts = [0usize; 9];
    for d in direction {
        match d {
            None => counts[0] += 1,
            Some(k) if *k < 8 => counts[1 + *k as usize] += 1,
            Some(k) => anyhow::bail!("direction {k} is outside 0..8"),
        }
    }
    Ok(counts)
}

/// Short compass names of the directions k = 0..8 (rows grow downwards: S = +row).
pub const DIRECTION_NAMES: [&str; 8] = ["E", "SE", "S", "SW", "W", "NW", "N", "NE"];

/// Target displacements (Δrow, Δcol), on the torus in (−side/2, side/2], of `repeats` × ncon E→E
/// draws of one E source, without and with the shift along direction `k`.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    pub side: usize,
    pub source: (usize, usize),
    pub direction: u8,
    pub symmetric: Vec<(i32, i32)>,
    pub shifted: Vec<(i32, i32)>,
}

/// Draws the E→E targets of E source `source` `repeats` times with the configured generator's own
/// target rule (its RNG seeded with `seed`), before duplicate collapse and self-removal, and
/// applies that generator's E→E shift along direction `k` to the same draws: `pelenet` shifts in
/// id space (`t + move[k] mod N`), `native` on the 2-D torus.
pub fn connection_profile(
    generator: Generator,
    p: &AnisotropicNetwork,
    seed: u64,
    source: (usize, usize),
    k: u8,
    repeats: usize,
) -> Result<Profile> {
    let side = p.exc_side as usize;
    ensure!(
        source.0 < side && source.1 < side && k < 8,
        "profile: source {source:?} or direction {k} out of range"
    );
    let n = side * side;
    let ncon = (p.p_conn * n as f64) as usize;
    let s = source.0 * side + source.1;
    let shift = p.shift_grid_units as i64;
    let (mut sym, mut shifted) = (
        Vec::with_capacity(ncon * repeats),
        Vec::with_capacity(ncon * repeats),
    );
    let torus = |d: i64| -> i32 {
        let m = d.rem_euclid(side as i64);
        (if m > side as i64 / 2 {
            m - side as i64
        } else {
            m
        }) as i32
    };
    let disp = |t: i64| {
        (
            torus(t / side as i64 - source.0 as i64),
            torus(t % side as i64 - source.1 as i64),
        )
    };
    match generator {
        Generator::Pelenet => {
            let seed = u32::try_from(seed)
                .map_err(|_| anyhow::anyhow!("profile: pelenet seed {seed} exceeds u32"))?;
            let grid = Grid {
                rows: side,
                cols: side,
            };
            let proj = Projection {
                src: grid,
                tgt: grid,
                ncon,
                sigma: p.sigma_exc_grid_units,
            };
            let mut drawer = TargetDrawer::new(seed);
            let offset = shift * move_table(side)[k as usize];
            let mut t = Vec::new();
            for _ in 0..repeats {
                drawer.draw(&proj, s, &mut t);
                sym.extend(t.iter().map(|&x| disp(x)));
                shift_targets(&mut t, offset, n);
                shifted.extend(t.iter().map(|&x| disp(x)));
            }
        }
        Generator::Native => {
            let (dr, dc) = MOVES_ROW_COL[k as usize];
            for rep in 0..repeats {
                let mut rng = crate::rng::stream(seed, "figures/profile", rep as u64);
                for (tr, tc) in crate::network::native::gauss_targets(
                    &mut rng,
                    source.0,
                    source.1,
                    side,
                    side,
                    ncon,
                    p.sigma_exc_grid_units,
                ) {
                    let t = (tr * side + tc) as i64;
                    sym.push(disp(t));
                    let (r2, c2) = (
                        (tr as i64 + dr * shift).rem_euclid(side as i64),
                        (tc as i64 + dc * shift).rem_euclid(side as i64),
                    );
                    shifted.push(disp(r2 * side as i64 + c2));
                }
            }
        }
    }
    Ok(Profile {
        side,
        source,
        direction: k,
        symmetric: sym,
        shifted,
    })
}

impl Profile {
    /// Mean displacement without and with the shift over the draw pairs whose unshifted
    /// displacement lies within ±`limit` on both axes. With `limit` ≤ side/2 − 1 − shift no pair
    /// crosses the ±side/2 seam of the displacement torus, so the means differ by the shift exactly
    /// (up to id-space spills of the `pelenet` shift, which only occur at the seam).
    pub fn paired_means(&self, limit: i32) -> ((f64, f64), (f64, f64)) {
        let keep = |&(a, _): &(&(i32, i32), &(i32, i32))| a.0.abs() <= limit && a.1.abs() <= limit;
        let pairs: Vec<((i32, i32), (i32, i32))> = self
            .symmetric
            .iter()
            .zip(&self.shifted)
            .filter(keep)
            .map(|(a, b)| (*a, *b))
            .collect();
        let sym: Vec<(i32, i32)> = pairs.iter().map(|p| p.0).collect();
        let sh: Vec<(i32, i32)> = pairs.iter().map(|p| p.1).collect();
        (mean_displacement(&sym), mean_displacement(&sh))
    }
}

/// Fraction of draws per displacement cell, over the square Δ ∈ −half..=half on both axes
/// (row-major, Δrow outer); draws outside the square are counted in the denominator only.
pub fn displacement_density(d: &[(i32, i32)], half: i32) -> Vec<f64> {
    let w = (2 * half + 1) as usize;
    let mut h = vec![0.0; w * w];
    for &(r, c) in d {
        if r.abs() <= half && c.abs() <= half {
            h[(r + half) as usize * w + (c + half) as usize] += 1.0;
        }
    }
    let n = d.len().max(1) as f64;
    h.iter_mut().for_each(|x| *x /= n);
    h
}

/// Mean displacement (Δrow, Δcol) of a set of draws.
pub fn mean_displacement(d: &[(i32, i32)]) -> (f64, f64) {
    let n = d.len().max(1) as f64;
    let (r, c) = d
        .iter()
        .fold((0.0, 0.0), |(a, b), &(r, c)| (a + r as f64, b + c as f64));
    (r / n, c / n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::pelenet::{landscape_index, PelenetAnisoParams};
    use crate::sim::pooling::pool_edges;
    use std::collections::BTreeSet;

    #[test]
    fn pool_windows_tile_every_e_neuron_exactly_twice_and_match_the_pool_edges() {
        let p = PoolParams::paper_aniso();
        let windows = pool_windows(&p).unwrap();
        assert_eq!(windows.len(), 72);
        assert!(coverage(&windows, 60).iter().all(|&c| c == 2));
        // Each window's cells are exactly the inputs the simulator wires to that pool neuron.
        let edges = pool_edges(&p, 0).unwrap();
        for w in &windows {
            let drawn: BTreeSet<u32> = w
                .pieces
                .iter()
                .flat_map(|r| {
                    (r.row..r.row + r.rows)
                        .flat_map(move |row| (r.col..r.col + r.cols).map(move |c| row * 60 + c))
                })
                .collect();
            let wired: BTreeSet<u32> = edges.iter().filter(|e| e.1 == w.id).map(|e| e.0).collect();
            assert_eq!(drawn, wired, "pool {}", w.id);
            assert_eq!(drawn.len(), 100);
        }
        // docs/model.md §5: pool 1 wraps into all four corners, pool 13 across the left/right seam.
        assert_eq!(windows[1].pieces.len(), 4);
        assert_eq!(windows[13].pieces.len(), 2);
        assert_eq!(
            windows[0].pieces,
            vec![CellRect {
                row: 0,
                col: 0,
                rows: 10,
                cols: 10
            }]
        );
    }

    #[test]
    fn ring_split_wraps_negative_and_overhanging_starts() {
        assert_eq!(split_on_ring(-5, 10, 60), vec![(55, 5), (0, 5)]);
        assert_eq!(split_on_ring(50, 10, 60), vec![(50, 10)]);
        assert_eq!(split_on_ring(55, 10, 60), vec![(55, 5), (0, 5)]);
    }

    #[test]
    fn direction_counts_of_the_seed2_landscape_equal_the_check_values() {
        let l = landscape_index(&PelenetAnisoParams::paper());
        let dirs: Vec<Option<u8>> = l
            .iter()
            .map(|&l| if l == 0 { None } else { Some(l % 8) })
            .collect();
        let counts = direction_counts(&dirs).unwrap();
        // Integer counts only, so plain serde_json parses them exactly.
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/vectors/pelenet/check_values.json"
        );
        let cv: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let want = &cv["networks"]["aniso_seed2"]["landscape"]["direction_counts"];
        assert_eq!(counts[0] as i64, want["none"].as_i64().unwrap());
        for k in 0..8 {
            assert_eq!(
                counts[1 + k] as i64,
                want[format!("k{k}")].as_i64().unwrap(),
                "k{k}"
            );
        }
        assert!(direction_counts(&[Some(8)]).is_err());
    }

    #[test]
    fn shift_moves_the_mean_displacement_by_one_step_along_the_direction() {
        let net = AnisotropicNetwork {
            exc_side: 60,
            inh_side: 30,
            p_conn: 0.05,
            sigma_exc_grid_units: 12.0,
            sigma_inh_grid_units: 9.0,
            shift_grid_units: 1,
            perlin_cells_per_side: 4,
            weight_exc_mant: 12,
            weight_inh_mant: -48,
            draws_to_exc: None,
            draws_to_inh: None,
            block_weight_mants: None,
            sum_duplicates: false,
            scaled_weights: None,
        };
        for generator in [Generator::Pelenet, Generator::Native] {
            for k in [1u8, 4] {
                let p = connection_profile(generator, &net, 2, (30, 30), k, 200).unwrap();
                assert_eq!(p.symmetric.len(), 200 * 180);
                let (a, b) = p.paired_means(28);
                let (dr, dc) = MOVES_ROW_COL[k as usize];
                // Same draws, no pair crosses the seam: the means differ by exactly one move.
                assert!(
                    (b.0 - a.0 - dr as f64).abs() < 1e-9 && (b.1 - a.1 - dc as f64).abs() < 1e-9,
                    "{generator:?} k{k}: {a:?} -> {b:?}"
                );
                // The cloud is centred on the source: |mean| is well below one grid unit
                // (pelenet: +c/60 rows from the fractional source row, here +0.5).
                assert!(a.0.abs() < 0.7 && a.1.abs() < 0.2, "{generator:?}: {a:?}");
            }
        }
    }

    #[test]
    fn density_sums_to_the_share_inside_the_square() {
        let h = displacement_density(&[(0, 0), (1, -1), (5, 0)], 2);
        assert_eq!(h.len(), 25);
        assert_eq!(h[2 * 5 + 2], 1.0 / 3.0);
        assert_eq!(h[3 * 5 + 1], 1.0 / 3.0);
        assert!((h.iter().sum::<f64>() - 2.0 / 3.0).abs() < 1e-15);
    }
}
