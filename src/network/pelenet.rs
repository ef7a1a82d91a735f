//! The authors' (PeleNet, branch `neurorobotics`) reservoir generators, reproduced draw for draw.
//!
//! Described in `docs/model.md` §1 (anisotropic network) and §2 (random control). With the
//! paper's parameters and seed 2 these regenerate the exact masks the paper ran on Loihi. The
//! quirks of the original (un-normalised Perlin index, fractional source row, id-space wraps,
//! draws with replacement collapsed to a 0/1 mask, RNG order) are kept on purpose; each is
//! commented where it happens.

use std::f64::consts::PI;

use anyhow::{bail, ensure, Result};
use rayon::prelude::*;

use crate::network::mt19937::{polar_value, Mt19937};
use crate::network::pnoise::pnoise2;
use crate::network::types::{Edge, Network, Synapses, SynapsesBuilder};

/// Parameters of `drawSparseAnisotropicMaskMatrix`.
#[derive(Clone, Debug, PartialEq)]
pub struct PelenetAnisoParams {
    /// `np.random.seed` value, set once before all draws.
    pub seed: u32,
    /// Side of the square E grid; N_E = side².
    pub exc_side: usize,
    /// Side of the square I grid; N_I = side².
    pub inh_side: usize,
    /// Draws per source = int(p_conn · N_target), with replacement.
    pub p_conn: f64,
    /// Draws per source onto E and I targets instead of int(p_conn · N_target) (a size rule that
    /// fixes the in-degree, `crate::config::size`); `None` for the authors' rule.
    pub draws_to_exc: Option<usize>,
    pub draws_to_inh: Option<usize>,
    /// σ of the radius for E targets, in E-grid units (used by E→E and I→E).
    pub sigma_exc_grid_units: f64,
    /// σ of the radius for I targets, in I-grid units (used by E→I and I→I).
    pub sigma_inh_grid_units: f64,
    /// Multiplier of the id offset of the E→E shift (`anisoShift`).
    pub shift: i64,
    /// Perlin scale κ: the grid spans [0, κ] and the noise repeats every κ.
    pub perlin_size: f64,
    /// Mantissa of every synapse from an E source.
    pub weight_exc_mant: i16,
    /// Mantissa of every synapse from an I source (negative: inhibitory).
    pub weight_inh_mant: i16,
    /// Mantissas per population pair (EE, EI, IE, II) instead of the two above (a size rule,
    /// `crate::config::size`); `None` for the authors' network.
    pub block_weight_mants: Option<[i16; 4]>,
    /// Repeated draws of a (source, target) pair become one synapse of weight mantissa × draws
    /// (NEST's multapses, summed) instead of one of the mantissa (the authors' 0/1 mask).
    pub sum_duplicates: bool,
}

impl PelenetAnisoParams {
    /// The mantissa of each population pair (EE, EI, IE, II).
    pub fn block_mants(&self) -> [i16; 4] {
        crate::config::pair_mantissas(
            self.weight_exc_mant,
            self.weight_inh_mant,
            self.block_weight_mants,
        )
    }
}

impl PelenetAnisoParams {
    /// The paper's `ReadoutExperiment` (docs/model.md §0 and §1).
    pub fn paper() -> Self {
        PelenetAnisoParams {
            seed: 2,
            exc_side: 60,
            inh_side: 30,
            p_conn: 0.05,
            draws_to_exc: None,
            draws_to_inh: None,
            sigma_exc_grid_units: 12.0,
            sigma_inh_grid_units: 9.0,
            shift: 1,
            perlin_size: 4.0,
            weight_exc_mant: 12,
            weight_inh_mant: -48,
            block_weight_mants: None,
            sum_duplicates: false,
        }
    }
}

/// Parameters of `drawSparseMaskMatrix(avoidSelf=True)` over all neurons.
#[derive(Clone, Debug, PartialEq)]
pub struct PelenetRandomParams {
    pub seed: u32,
    pub n_exc: usize,
    pub n_inh: usize,
    /// Bernoulli probability of each (target, source) entry off the diagonal.
    pub p_conn: f64,
    pub weight_exc_mant: i16,
    pub weight_inh_mant: i16,
    /// As [`PelenetAnisoParams::block_weight_mants`].
    pub block_weight_mants: Option<[i16; 4]>,
}

impl PelenetRandomParams {
    /// The paper's `ReadoutRandomExperiment` (docs/model.md §2).
    pub fn paper() -> Self {
        PelenetRandomParams {
            seed: 2,
            n_exc: 3600,
            n_inh: 900,
            p_conn: 0.035,
            weight_exc_mant: 12,
            weight_inh_mant: -48,
            block_weight_mants: None,
        }
    }
}

/// The direction index L wraps onto these 8 id offsets: E, SE, S, SW, W, NW, N, NE.
pub fn move_table(exc_side: usize) -> [i64; 8] {
    let n = exc_side as i64;
    [1, n + 1, n, n - 1, -1, -n - 1, -n, -n + 1]
}

/// numpy `linspace(start, stop, num)` with the endpoint: `i·step + start`, last = `stop`.
pub fn linspace(start: f64, stop: f64, num: usize) -> Vec<f64> {
    if num == 1 {
        return vec![start];
    }
    let div = num.saturating_sub(1) as f64;
    let step = (stop - start) / div;
    let mut g: Vec<f64> = (0..num).map(|i| i as f64 * step + start).collect();
    if let Some(last) = g.last_mut() {
        *last = stop;
    }
    g
}

/// The raw direction index L (0..=10 for the paper) of every E neuron, id order.
///
/// `L[r·side + c] = round_half_even(7·(n − min n))` with `n = pnoise2(g[r], g[c])`; the row is the
/// first noise argument and, as in the original, there is no division by the range.
pub fn landscape_index(p: &PelenetAnisoParams) -> Vec<u8> {
    let side = p.exc_side;
    let g = linspace(0.0, p.perlin_size, side);
    let mut n = Vec::with_capacity(side * side);
    for &x in &g {
        for &y in &g {
            n.push(pnoise2(x, y, p.perlin_size, p.perlin_size, 0));
        }
    }
    let min = n.iter().copied().fold(f64::INFINITY, f64::min);
    // `as u8` saturates; the noise is bounded by about ±1, so L stays below 15.
    n.iter()
        .map(|&v| ((v - min) * 7.0).round_ties_even() as u8)
        .collect()
}

/// Python/numpy float `%`: the result has the sign of the divisor.
fn py_mod(a: f64, b: f64) -> f64 {
    let m = a % b;
    if m != 0.0 {
        if (b < 0.0) != (m < 0.0) {
            m + b
        } else {
            m
        }
    } else {
        0.0_f64.copysign(b)
    }
}

/// A square population grid: `rows` × `cols`, ids row-major.
#[derive(Clone, Copy)]
pub(crate) struct Grid {
    pub(crate) rows: usize,
    pub(crate) cols: usize,
}

/// One block's call of `lcrn_gauss_targets`: grids, draws per source and σ (target units).
#[derive(Clone, Copy)]
pub(crate) struct Projection {
    pub(crate) src: Grid,
    pub(crate) tgt: Grid,
    pub(crate) ncon: usize,
    pub(crate) sigma: f64,
}

/// The shared RNG stream plus a scratch buffer for the angles.
pub(crate) struct TargetDrawer {
    pub(crate) rng: Mt19937,
    phi: Vec<f64>,
}

impl TargetDrawer {
    pub(crate) fn new(seed: u32) -> Self {
        TargetDrawer {
            rng: Mt19937::new(seed),
            phi: Vec::new(),
        }
    }

    /// `lcrn_gauss_targets`: `ncon` target ids (with replacement) of source `s`, in draw order.
    pub(crate) fn draw(&mut self, proj: &Projection, s: usize, out: &mut Vec<i64>) {
        let mut raw = Vec::new();
        self.draw_raw(proj, &mut raw);
        targets_from_draws(proj, s, &raw, out);
    }

    /// The random part of [`Self::draw`], in the RNG's order: per draw its angle and the polar
    /// parts (r², x) of its radius's normal. All angles first (one `uniform` call), then all
    /// radii (one `randn` call), as the original.
    pub(crate) fn draw_raw(&mut self, proj: &Projection, raw: &mut Vec<Draw>) {
        let rng = &mut self.rng;
        self.phi.clear();
        self.phi
            .extend((0..proj.ncon).map(|_| rng.uniform(-PI, PI)));
        raw.clear();
        raw.extend(self.phi.iter().map(|&angle| {
            let (r2, x) = rng.standard_normal_parts();
            Draw { angle, r2, x }
        }));
    }
}

/// One draw of `lcrn_gauss_targets` before its arithmetic: the angle, and the radius's normal as
/// the polar method's (r², x) (see [`Mt19937::standard_normal_parts`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Draw {
    angle: f64,
    r2: f64,
    x: f64,
}

/// The target ids of source `s`'s draws (the deterministic part of [`TargetDrawer::draw`]: no RNG,
/// so sources can be computed in parallel with bit-identical results).
pub(crate) fn targets_from_draws(proj: &Projection, s: usize, raw: &[Draw], out: &mut Vec<i64>) {
    let (src, tgt) = (proj.src, proj.tgt);
    let grid_scale = tgt.rows as f64 / src.rows as f64;
    let x0 = (s % src.cols) as f64 * grid_scale;
    // Python 3 true division: the source row is fractional (row + col/cols), a py2→py3
    // artefact that the paper's run had.
    let y0 = (s as f64 / src.cols as f64) * grid_scale;
    out.clear();
    let n_target = (tgt.rows * tgt.cols) as f64;
    for d in raw {
        let mut radius = proj.sigma * polar_value(d.r2, d.x);
        // Pushed one grid unit away from the source (an exact 0 stays 0, as in the original).
        if radius > 0.0 {
            radius += 1.0;
        } else if radius < 0.0 {
            radius -= 1.0;
        }
        let tx = py_mod(radius * d.angle.cos() + x0, tgt.cols as f64);
        let ty = py_mod(radius * d.angle.sin() + y0, tgt.rows as f64);
        // round(tx) may equal `cols`: it spills into the next row (a wrap in id space).
        let id = tgt.cols as f64 * ty.round_ties_even() + tx.round_ties_even();
        out.push(py_mod(id, n_target) as i64);
    }
}

fn check_side(name: &str, side: usize) -> Result<()> {
    ensure!(
        (1..=30_000).contains(&side),
        "{name} = {side}: expected a grid side in 1..=30000 (ids must fit in u32)"
    );
    Ok(())
}

fn check_probability(name: &str, p: f64) -> Result<()> {
    ensure!(
        (0.0..=1.0).contains(&p),
        "{name} = {p}: expected a probability in [0, 1]"
    );
    Ok(())
}

fn validate_aniso(p: &PelenetAnisoParams) -> Result<()> {
    check_side("exc_side", p.exc_side)?;
    check_side("inh_side", p.inh_side)?;
    ensure!(
        p.exc_side >= 2,
        "exc_side = {}: the Perlin grid needs at least 2 points",
        p.exc_side
    );
    check_probability("p_conn", p.p_conn)?;
    for (name, s) in [
        ("sigma_exc_grid_units", p.sigma_exc_grid_units),
        ("sigma_inh_grid_units", p.sigma_inh_grid_units),
    ] {
        ensure!(
            s.is_finite() && s >= 0.0,
            "{name} = {s}: expected a finite σ ≥ 0"
        );
    }
    ensure!(
        p.perlin_size.is_finite() && p.perlin_size > 0.0 && p.perlin_size <= 256.0,
        "perlin_size = {}: expected 0 < κ ≤ 256 (the permutation table has 256 cells)",
        p.perlin_size
    );
    ensure!(
        p.shift.unsigned_abs() <= 1 << 20,
        "shift = {}: expected |shift| ≤ 2^20",
        p.shift
    );
    let n_all = p.exc_side * p.exc_side + p.inh_side * p.inh_side;
    ensure!(
        n_all <= u32::MAX as usize,
        "{n_all} neurons do not fit in u32 ids"
    );
    Ok(())
}

/// The anisotropic E→E shift: `(t + offset) mod n_exc`, numpy's floor-mod on ids.
pub(crate) fn shift_targets(targets: &mut [i64], offset: i64, n_exc: usize) {
    for t in targets.iter_mut() {
        *t = (*t + offset).rem_euclid(n_exc as i64);
    }
}

/// Draws per source, Python's `int(p · N_target)` (truncation).
pub(crate) fn draws_per_source(p_conn: f64, n_target: usize) -> usize {
    (p_conn * n_target as f64) as usize
}

/// Sorts the targets of one source and appends them as edges with global target ids `offset + t`:
/// repeats collapse into one synapse of `mant` (the authors' 0/1 mask), or with `sum` into one
/// synapse of `mant` × repeats, which adds exactly what the repeated synapses would (the
/// simulators sum a target's input before they scale it).
fn push_targets(
    edges: &mut SynapsesBuilder,
    source: usize,
    targets: &mut [i64],
    offset: usize,
    mant: i16,
    sum: bool,
) -> Result<()> {
    targets.sort_unstable();
    let mut i = 0;
    while i < targets.len() {
        let t = targets[i];
        let repeats = targets[i..].iter().take_while(|&&x| x == t).count();
        i += repeats;
        let weight = if sum {
            i16::try_from(mant as i64 * repeats as i64).map_err(|_| {
                anyhow::anyhow!(
                    "source {source}: {repeats} draws of target {} × mantissa {mant} exceed the 16-bit weight of a summed synapse",
                    offset as i64 + t
                )
            })?
        } else {
            mant
        };
        edges.push(Edge {
            source: source as u32,
            target: (offset as i64 + t) as u32,
            weight_mantissa: weight,
        })?;
    }
    Ok(())
}

/// The four calls of `lcrn_gauss_targets` per source, EE, EI, IE, II: grids, draws per source
/// (int(p · N_target) or the size rule's) and σ in target-grid units.
pub(crate) fn projections(p: &PelenetAnisoParams) -> [Projection; 4] {
    let e_grid = Grid {
        rows: p.exc_side,
        cols: p.exc_side,
    };
    let i_grid = Grid {
        rows: p.inh_side,
        cols: p.inh_side,
    };
    let ncon_e = p
        .draws_to_exc
        .unwrap_or_else(|| draws_per_source(p.p_conn, p.exc_side * p.exc_side));
    let ncon_i = p
        .draws_to_inh
        .unwrap_or_else(|| draws_per_source(p.p_conn, p.inh_side * p.inh_side));
    let to_e = |src| Projection {
        src,
        tgt: e_grid,
        ncon: ncon_e,
        sigma: p.sigma_exc_grid_units,
    };
    let to_i = |src| Projection {
        src,
        tgt: i_grid,
        ncon: ncon_i,
        sigma: p.sigma_inh_grid_units,
    };
    [to_e(e_grid), to_i(e_grid), to_e(i_grid), to_i(i_grid)]
}

/// The anisotropic (Perlin-landscape) reservoir of docs/model.md §1, in the original RNG order:
/// for every E source E→E then E→I, then for every I source I→E then I→I.
pub fn generate_anisotropic(p: &PelenetAnisoParams) -> Result<Network> {
    validate_aniso(p)?;
    let n_exc = p.exc_side * p.exc_side;
    let n_inh = p.inh_side * p.inh_side;
    let landscape = landscape_index(p);
    let moves = move_table(p.exc_side);
    let direction: Vec<Option<u8>> = landscape
        .iter()
        .map(|&l| if l == 0 { None } else { Some(l % 8) })
        .collect();

    let [ee, ei, ie, ii] = projections(p);

    // The RNG stream is sequential, the arithmetic of each source's draws is not: sources are
    // drawn in order a batch at a time, and each batch's targets are computed in parallel while
    // the next batch is drawn. Rows are appended in source order, so the result is the
    // sequential loop's, bit for bit, whatever the thread count.
    let mut drawer = TargetDrawer::new(p.seed);
    // Grown as the unique targets come (draws collapse, so reserving the draws would overshoot).
    let mut edges = SynapsesBuilder::new();
    let n = n_exc + n_inh;
    // For source s: its two projections and the mantissa of its synapses.
    let [m_ee, m_ei, m_ie, m_ii] = p.block_mants();
    let plan = |s: usize| -> [(&Projection, usize, usize, i16); 2] {
        if s < n_exc {
            [(&ee, s, 0, m_ee), (&ei, s, n_exc, m_ei)]
        } else {
            let i = s - n_exc;
            [(&ie, i, 0, m_ie), (&ii, i, n_exc, m_ii)]
        }
    };
    let draw_batch =
        |drawer: &mut TargetDrawer, range: std::ops::Range<usize>| -> Vec<[Vec<Draw>; 2]> {
            range
                .map(|s| {
                    plan(s).map(|(proj, _, _, _)| {
                        let mut raw = Vec::new();
                        drawer.draw_raw(proj, &mut raw);
                        raw
                    })
                })
                .collect()
        };
    let rows_of = |start: usize, raws: &[[Vec<Draw>; 2]]| -> Vec<[Vec<i64>; 2]> {
        raws.par_iter()
            .enumerate()
            .map(|(k, raw)| {
                let s = start + k;
                let [(p0, i0, _, _), (p1, i1, _, _)] = plan(s);
                let mut a = Vec::new();
                targets_from_draws(p0, i0, &raw[0], &mut a);
                let mut b = Vec::new();
                targets_from_draws(p1, i1, &raw[1], &mut b);
                if s < n_exc {
                    // L = 0 means "no shift" in the original (`if landscape[idx] != 0`); the shift
                    // is in id space, so a column-edge target moves into the neighbouring row.
                    if let Some(k) = direction[s] {
                        shift_targets(&mut a, p.shift * moves[k as usize], n_exc);
                    }
                    a.retain(|&t| t != s as i64);
                } else {
                    let i = s - n_exc;
                    b.retain(|&t| t != i as i64);
                }
                [a, b]
            })
            .collect()
    };
    const BATCH: usize = 256;
    let mut start = 0;
    let mut raws = draw_batch(&mut drawer, 0..BATCH.min(n));
    while start < n {
        let next = (start + BATCH).min(n);
        let (rows, next_raws) = rayon::join(
            || rows_of(start, &raws),
            || draw_batch(&mut drawer, next..(next + BATCH).min(n)),
        );
        for (k, mut pair) in rows.into_iter().enumerate() {
            let s = start + k;
            let [(_, _, off0, mant0), (_, _, off1, mant1)] = plan(s);
            let sum = p.sum_duplicates;
            push_targets(&mut edges, s, &mut pair[0], off0, mant0, sum)?;
            push_targets(&mut edges, s, &mut pair[1], off1, mant1, sum)?;
        }
        raws = next_raws;
        start = next;
    }

    Ok(Network::new(
        n_exc,
        n_inh,
        p.exc_side,
        p.inh_side,
        direction,
        edges.finish(n_exc + n_inh)?,
    ))
}

/// Side of a square grid holding `n` neurons, if `n` is a perfect square.
fn square_side(n: usize) -> Option<usize> {
    let s = (n as f64).sqrt().round() as usize;
    (s * s == n).then_some(s)
}

/// The random control of docs/model.md §2: for each target row i, a Bernoulli(p) vector of length
/// N − 1 from legacy `choice([0, 1])`, with a 0 inserted at the diagonal.
pub fn generate_random(p: &PelenetRandomParams) -> Result<Network> {
    check_probability("p_conn", p.p_conn)?;
    let n = p.n_exc + p.n_inh;
    ensure!(n >= 1, "n_exc + n_inh = 0: expected at least one neuron");
    ensure!(
        n <= 1 << 20,
        "{n} neurons: the dense row draw is meant for at most 2^20 neurons"
    );
    let (Some(exc_side), Some(inh_side)) = (square_side(p.n_exc), square_side(p.n_inh)) else {
        bail!(
            "n_exc = {}, n_inh = {}: expected perfect squares (the Network type places both \
             populations on square grids)",
            p.n_exc,
            p.n_inh
        );
    };

    let mut rng = Mt19937::new(p.seed);
    // The draw is per target row, the output is by source. Keep the sources of each target row
    // (4 bytes a synapse), then count and fill the rows by source: iterating the targets in
    // order leaves every source's targets increasing.
    let mut row_start: Vec<u64> = Vec::with_capacity(n + 1);
    row_start.push(0);
    let mut row_sources: Vec<u32> = Vec::new();
    let mut out_degree = vec![0u64; n];
    let mut ones = Vec::new();
    for target in 0..n {
        ones.clear();
        rng.choice01_ones(p.p_conn, n - 1, &mut ones)?;
        for &j in &ones {
            // np.insert(row, target, 0): entries at j ≥ target move one column right.
            let source = if (j as usize) < target {
                j as usize
            } else {
                j as usize + 1
            };
            row_sources.push(source as u32);
            out_degree[source] += 1;
        }
        row_start.push(row_sources.len() as u64);
    }
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0u64);
    for d in &out_degree {
        offsets.push(offsets.last().expect("starts with 0") + d);
    }
    drop(out_degree);
    let mut fill: Vec<u64> = offsets[..n].to_vec();
    let mut targets = vec![0u32; row_sources.len()];
    for target in 0..n {
        for &source in &row_sources[row_start[target] as usize..row_start[target + 1] as usize] {
            let slot = &mut fill[source as usize];
            targets[*slot as usize] = target as u32;
            *slot += 1;
        }
    }
    drop((row_sources, row_start, fill));
    let weights = match p.block_weight_mants {
        None => (0..n)
            .flat_map(|s| {
                let w = if s < p.n_exc {
                    p.weight_exc_mant
                } else {
                    p.weight_inh_mant
                };
                std::iter::repeat_n(w, (offsets[s + 1] - offsets[s]) as usize)
            })
            .collect(),
        Some([ee, ei, ie, ii]) => (0..n)
            .flat_map(|s| {
                let (to_e, to_i) = if s < p.n_exc { (ee, ei) } else { (ie, ii) };
                let row = &targets[offsets[s] as usize..offsets[s + 1] as usize];
                row.iter()
                    .map(move |&t| if (t as usize) < p.n_exc { to_e } else { to_i })
            })
            .collect(),
    };
    Ok(Network::new(
        p.n_exc,
        p.n_inh,
        exc_side,
        inh_side,
        vec![None; p.n_exc],
        Synapses::from_offsets(offsets, targets, weights),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn py_mod_takes_the_sign_of_the_divisor() {
        assert_eq!(py_mod(7.5, 60.0), 7.5);
        assert_eq!(py_mod(-0.5, 60.0), 59.5);
        assert_eq!(py_mod(61.0, 60.0), 1.0);
        assert_eq!(py_mod(0.5, -60.0), -59.5);
        assert!(py_mod(-0.0, 60.0).is_sign_positive());
        assert!(py_mod(120.0, -60.0).is_sign_negative());
        // A tiny negative wraps to exactly the divisor (then round() spills into the next row).
        assert_eq!(py_mod(-1e-20, 60.0), 60.0);
    }

    #[test]
    fn shift_wraps_in_id_space() {
        let mut t = vec![59, 0, 3599];
        shift_targets(&mut t, 1, 3600);
        assert_eq!(t, vec![60, 1, 0]);
        shift_targets(&mut t, -61, 3600);
        assert_eq!(t, vec![3599, 3540, 3539]);
    }

    #[test]
    fn draws_per_source_truncates_like_python_int() {
        assert_eq!(draws_per_source(0.05, 3600), 180);
        assert_eq!(draws_per_source(0.05, 900), 45);
        assert_eq!(draws_per_source(0.035, 100), 3);
    }
}
