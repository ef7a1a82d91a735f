//! Invariants of the native generator on the paper's parameters (pipeline.toml).

use crate::common;

use aniso::config;
use aniso::network::degrees::block_degrees;
use aniso::network::landscape::MOVES_ROW_COL;
use aniso::network::{native, Block, Network};

fn paper_config() -> config::Config {
    config::load(&common::repo_root().join("pipeline.toml"))
        .unwrap()
        .config
}

fn aniso_net() -> Network {
    native::anisotropic(&paper_config().network.anisotropic, 2)
}

/// P(target cell = (dr, dc)) for one draw from a source at fractional offset (fy, fx) inside its
/// cell: distance 1 + |N(0, σ)| at a uniform angle, rounded to the grid, wrapped on `side`.
/// Midpoint quadrature over (|z|, φ); fine enough that its error is far below the test's tolerance.
fn cell_probabilities(fy: f64, fx: f64, sigma: f64, side: usize) -> Vec<f64> {
    let (nz, nphi) = (3000, 3000);
    let zmax = 8.0;
    let mut p = vec![0.0; side * side];
    let mut total = 0.0;
    for iz in 0..nz {
        let z = (iz as f64 + 0.5) * zmax / nz as f64;
        let w = (-0.5 * z * z).exp(); // half-normal density up to a constant
        let d = 1.0 + sigma * z;
        for ip in 0..nphi {
            let phi =
                -std::f64::consts::PI + (ip as f64 + 0.5) * std::f64::consts::TAU / nphi as f64;
            let r = (fy + d * phi.sin()).round() as i64;
            let c = (fx + d * phi.cos()).round() as i64;
            let cell =
                r.rem_euclid(side as i64) as usize * side + c.rem_euclid(side as i64) as usize;
            p[cell] += w;
            total += w;
        }
    }
    p.iter_mut().for_each(|x| *x /= total);
    p
}

/// Expected number of distinct targets of `ncon` draws, without the cell `excluded`.
fn expected_unique(p: &[f64], ncon: usize, excluded: Option<usize>) -> f64 {
    p.iter()
        .enumerate()
        .filter(|(i, _)| Some(*i) != excluded)
        .map(|(_, &q)| 1.0 - (1.0 - q).powi(ncon as i32))
        .sum()
}

fn out_degrees(net: &Network, block: Block) -> Vec<f64> {
    let (off, n) = if matches!(block, Block::EE | Block::EI) {
        (0, net.n_exc)
    } else {
        (net.n_exc, net.n_inh)
    };
    let mut d = vec![0.0; n];
    for e in net.edges().filter(|&e| net.block_of(e) == block) {
        d[e.source as usize - off] += 1.0;
    }
    d
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (
        m,
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt(),
    )
}

#[test]
fn no_autapses_and_draw_bounds() {
    let net = aniso_net();
    assert!(net.edges().all(|e| e.source != e.target));
    let d = block_degrees(&net);
    for b in &d {
        let bound = if matches!(b.block, Block::EE | Block::IE) {
            180
        } else {
            45
        };
        assert!(
            b.out_degree.max <= bound,
            "{:?}: out-degree {} > {bound}",
            b.block,
            b.out_degree.max
        );
    }
}

#[test]
fn out_degree_means_match_the_expected_number_of_distinct_draws() {
    let net = aniso_net();
    let p = paper_config().network.anisotropic;
    let (es, is) = (net.exc_side, net.inh_side);
    // E→E: integer source, self cell depends on the source's shift direction.
    let pe = cell_probabilities(0.0, 0.0, p.sigma_exc_grid_units, es);
    let mut expected_ee = 0.0;
    for dir in net.direction.iter() {
        let (dr, dc) = MOVES_ROW_COL[dir.unwrap() as usize];
        let s = p.shift_grid_units as i64;
        let self_cell = (-dr * s).rem_euclid(es as i64) as usize * es
            + (-dc * s).rem_euclid(es as i64) as usize;
        expected_ee += expected_unique(&pe, 180, Some(self_cell));
    }
    expected_ee /= net.n_exc as f64;
    // I→I: integer source on its own grid, self removed. I→E: source at 2× integer position.
    let pi = cell_probabilities(0.0, 0.0, p.sigma_inh_grid_units, is);
    let cases = [
        (Block::EE, expected_ee),
        (Block::II, expected_unique(&pi, 45, Some(0))),
        (Block::IE, expected_unique(&pe, 180, None)),
        // E→I: E sources sit at half-integer I-grid positions for odd rows/cols; the four
        // parity classes are equally frequent on the 60×60 grid.
        (
            Block::EI,
            [(0.0, 0.0), (0.0, 0.5), (0.5, 0.0), (0.5, 0.5)]
                .iter()
                .map(|&(fy, fx)| {
                    expected_unique(
                        &cell_probabilities(fy, fx, p.sigma_inh_grid_units, is),
                        45,
                        None,
                    )
                })
                .sum::<f64>()
                / 4.0,
        ),
    ];
    for (block, expected) in cases {
        let (m, sd) = mean_sd(&out_degrees(&net, block));
        let se = sd / (out_degrees(&net, block).len() as f64).sqrt();
        assert!(
            (m - expected).abs() < 5.0 * se + 0.02,
            "{block:?}: mean out-degree {m:.3} vs expected {expected:.3} (se {se:.3})"
        );
    }
}

#[test]
fn ee_shift_follows_each_sources_direction() {
    let net = aniso_net();
    let side = net.exc_side as i64;
    let wrap = |d: i64| (d + side / 2).rem_euclid(side) - side / 2; // minimal image
    let mut sum = [[0.0f64; 2]; 8];
    let mut n = [0usize; 8];
    for e in net.edges().filter(|&e| net.block_of(e) == Block::EE) {
        let k = net.direction[e.source as usize].unwrap() as usize;
        let (sr, sc) = ((e.source as i64) / side, (e.source as i64) % side);
        let (tr, tc) = ((e.target as i64) / side, (e.target as i64) % side);
        sum[k][0] += wrap(tr - sr) as f64;
        sum[k][1] += wrap(tc - sc) as f64;
        n[k] += 1;
    }
    for k in 0..8 {
        assert!(n[k] > 1000, "direction {k} has too few edges ({})", n[k]);
        let (mr, mc) = (sum[k][0] / n[k] as f64, sum[k][1] / n[k] as f64);
        let (dr, dc) = MOVES_ROW_COL[k];
        assert!(
            (mr - dr as f64).abs() < 0.2 && (mc - dc as f64).abs() < 0.2,
            "direction {k}: mean displacement ({mr:.3}, {mc:.3}), expected ({dr}, {dc})"
        );
    }
}

#[test]
fn random_network_in_degree_mean() {
    let cfg = paper_config();
    let net = native::random(&cfg.network.random, 2);
    let n = net.n_neurons();
    let mut indeg = vec![0.0; n];
    for e in net.edges() {
        indeg[e.target as usize] += 1.0;
    }
    let (m, _) = mean_sd(&indeg);
    let expected = cfg.network.random.p_conn * (n - 1) as f64;
    // SE of the mean of 4500 Bin(4499, 0.035) in-degrees is ≈ 0.18.
    assert!(
        (m - expected).abs() < 1.0,
        "in-degree mean {m:.3}, expected {expected:.3}"
    );
    assert!(net.edges().all(|e| e.source != e.target));
}

#[test]
fn same_seed_same_network_other_seed_other_network() {
    let cfg = paper_config();
    assert_eq!(
        native::anisotropic(&cfg.network.anisotropic, 5),
        native::anisotropic(&cfg.network.anisotropic, 5)
    );
    assert_ne!(
        native::anisotropic(&cfg.network.anisotropic, 5).synapses(),
        native::anisotropic(&cfg.network.anisotropic, 6).synapses()
    );
}
