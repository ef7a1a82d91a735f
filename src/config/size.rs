//! `[size]`: both networks at an E grid side S, and everything the model ties to the grid
//! (docs/model.md, "Network size"). The `[network.*]`, `[protocol.*]`, `[pooling]` and `[nest]`
//! values as written describe each network at the side its table states (S₀ = 60 for the paper);
//! with `size.side = S ≠ S₀` they are rewritten on load, so every stage sees, and every stage key
//! hashes, the network it simulates. At S = S₀ nothing changes, whatever the rule.
//!
//! With s = S / S₀:
//!
//! * grids: E S × S, I `inh_side · s`; the input patch (same size, 25 neurons) keeps the relative
//!   position of its corner; the pool windows grow to `window · s`, so there are still 72 pool
//!   neurons;
//! * `full_model` (Spreizer et al.'s network): connection probabilities fixed, so a neuron draws
//!   int(p · N) targets, ∝ N; every recurrent weight × draws(S₀) / draws(S) (for the random
//!   network × N₀ / N, its expected in-degree ratio), so that the summed input per draw-count stays
//!   the paper's; NEST's J likewise;
//! * `fixed_in_degree`: the anisotropic network draws the paper's 180 / 45 targets per source at
//!   every S, the random network's p is set for the paper's expected in-degree, weights unchanged;
//! * both: σ and the shift stay in grid units (Spreizer's σ is a cell count independent of the
//!   grid), the pool weight × 1/s² (a window holds s² × more E neurons), and Perlin cells per side
//!   fixed (`perlin = "cells_per_side"`, Spreizer's `size`) or their size in grid units
//!   (`"cell_size"`, κ ∝ S).
//!
//! Loihi weights are integer mantissas times 2^(6 + weight exponent): each scaled weight gets the
//! exponent closest to 0 at which every mantissa of its group (the reservoir's E and I weights, or
//! the pool weight, which has compartments of its own) is representable and within
//! [`MAX_ROUNDING_ERROR`] of the ideal value. A changed reservoir exponent changes the number of
//! input generators by the inverse power of two, so the input patch's drive stays exactly the
//! paper's.

use super::{
    AnisotropicNetwork, Config, Duplicates, Generator, InputScaling, KeyLocator, Net,
    PerlinScaling, ScaledWeights, SizeRule, SizeWeights,
};

/// The population pairs whose drive a size rule keeps or changes, as `drive.parquet`, its metrics
/// (`drive_<pair>_<column>`) and the tables name them, and as the tables show them.
pub const DRIVE_PAIRS: [(&str, &str); 5] = [
    ("EE", "E→E"),
    ("EI", "E→I"),
    ("IE", "I→E"),
    ("II", "I→I"),
    ("input_E", "input→E"),
];

/// The largest relative error allowed between a scaled weight and its integer mantissa.
pub const MAX_ROUNDING_ERROR: f64 = 0.02;
const MANT_MIN: i32 = -256;
const MANT_MAX: i32 = 255;
const EXP_MIN: i32 = -8;
const EXP_MAX: i32 = 7;

/// The mantissas of `ideal` (mantissas at exponent 0) at one common exponent: the exponent closest
/// to 0 (0, −1, 1, −2, 2, …) at which every one is representable, non-zero where the ideal is,
/// and within [`MAX_ROUNDING_ERROR`]; with the largest relative error. `allowed` filters
/// exponents (the input generators need a whole number at the reservoir's).
pub fn choose_exponent(
    ideal: &[f64],
    allowed: impl Fn(i32) -> bool,
) -> Option<(i32, Vec<i32>, f64)> {
    let order =
        (0..=EXP_MAX.max(-EXP_MIN)).flat_map(|k| if k == 0 { vec![0] } else { vec![-k, k] });
    for e in order.filter(|e| (EXP_MIN..=EXP_MAX).contains(e) && allowed(*e)) {
        let unit = 2f64.powi(e);
        let mut worst = 0.0f64;
        let mut mants = Vec::with_capacity(ideal.len());
        let mut ok = true;
        for &w in ideal {
            let m = (w / unit).round_ties_even();
            let err = if w == 0.0 {
                0.0
            } else {
                ((m * unit - w) / w).abs()
            };
            if !(MANT_MIN as f64..=MANT_MAX as f64).contains(&m)
                || (w != 0.0 && m == 0.0)
                || err >= MAX_ROUNDING_ERROR
            {
                ok = false;
                break;
            }
            worst = worst.max(err);
            mants.push(m as i32);
        }
        if ok {
            return Some((e, mants, worst));
        }
    }
    None
}

/// The mean synapses per target of each population pair (EE, EI, IE, II) of an anisotropic
/// network drawn by the authors' generator, repeats summed (`true`) or collapsed.
pub type InDegreeEstimate = fn(&AnisotropicNetwork, bool) -> [f64; 4];

static IN_DEGREE: std::sync::OnceLock<InDegreeEstimate> = std::sync::OnceLock::new();

/// Provides the estimate `size.weights = "per_target"` scales the anisotropic network's weights
/// by. It is the generator's (`network::in_degree::install`, which the `aniso` command calls):
/// the config layer sits below the science and cannot call it itself.
pub fn provide_in_degree_estimate(f: InDegreeEstimate) {
    let _ = IN_DEGREE.set(f);
}

/// The random network's expected in-degree per population pair (EE, EI, IE, II): Bernoulli(p)
/// per (target, source) pair, no autapses.
pub fn random_in_degrees(p: f64, n_exc: u64, n_inh: u64) -> [f64; 4] {
    let (ne, ni) = (n_exc as f64, n_inh as f64);
    [p * (ne - 1.0), p * ne, p * ni, p * (ni - 1.0)]
}

/// numpy-legacy `int(p · N)`: the authors' draws per source.
pub(crate) fn draws(p: f64, n: u64) -> u64 {
    (p * n as f64) as u64
}

impl Config {
    /// Rewrites the config for `[size] side` (see the module doc); problems name `size.*` and say
    /// what the side cannot hold.
    pub(super) fn apply_size(&mut self, loc: &KeyLocator) -> Vec<String> {
        let mut problems = Vec::new();
        let at = |key: &str| loc.describe(key);
        let drive_rules =
            self.size.weights == SizeWeights::PerTarget || self.size.duplicates == Duplicates::Sum;
        if drive_rules && self.network.generator == Generator::Native {
            problems.push(format!(
                "  {}: `{}` with `size.duplicates = \"{}\"` needs the pelenet generator (the native generator has no repeated draws and no weights per population pair)",
                at("size.weights"),
                self.size.weights.as_str(),
                self.size.duplicates.as_str()
            ));
            return problems;
        }
        // Shared by both networks: read before either is rewritten.
        let stated = Stated {
            window: self.pooling.window_grid_units,
            patch_size: self.protocol.patch_size,
        };
        for net in Net::ALL {
            let s0 = self.exc_side(net);
            let side = self.size.side_of(s0);
            // Summed repeats change only the anisotropic network (the random one has none).
            if !self.size.applies(s0) || (net == Net::Random && side == s0) {
                continue;
            }
            if let Err(msg) = self.resize(net, side, stated) {
                problems.push(format!(
                    "  {}: {side} (rule `{}`, weights `{}`, duplicates `{}`, input `{}`, {} network, stated at side {s0}): {msg}",
                    at("size.side"),
                    self.size.rule.as_str(),
                    self.size.weights.as_str(),
                    self.size.duplicates.as_str(),
                    self.size.input.as_str(),
                    net.as_str()
                ));
            }
        }
        problems
    }

    /// One network at side `side`; `Err` says what does not fit.
    fn resize(&mut self, net: Net, side: u32, stated: Stated) -> Result<(), String> {
        let rule = self.size.rule;
        let s0 = self.exc_side(net);
        let s = side as f64 / s0 as f64;
        let w0 = stated.window;
        // The pool keeps its number of neurons: the windows grow with the side.
        let window = w0 as f64 * s;
        if window.fract() != 0.0 || window < 1.0 || !s0.is_multiple_of(w0.max(1)) {
            return Err(format!(
                "the pooling layer keeps its {} pool neurons ({} windows per side) only if the window {w0} · {side} / {s0} = {window} is a whole number",
                2 * (s0 / w0.max(1)).pow(2),
                s0 / w0.max(1)
            ));
        }
        let window = window as u32;
        let (inh0, n_exc0, n_inh0) = match net {
            Net::Anisotropic => {
                let a = &self.network.anisotropic;
                (
                    a.inh_side,
                    (a.exc_side as u64).pow(2),
                    (a.inh_side as u64).pow(2),
                )
            }
            Net::Random => {
                let r = &self.network.random;
                (
                    r.inh_side,
                    (r.exc_side as u64).pow(2),
                    (r.inh_side as u64).pow(2),
                )
            }
        };
        let inh = inh0 as f64 * s;
        if inh.fract() != 0.0 || inh < 1.0 {
            return Err(format!(
                "the I grid side inh_side · S / S₀ = {inh0} · {side} / {s0} = {inh} is not a whole number"
            ));
        }
        let inh = inh as u32;
        let (n_exc, n_inh) = ((side as u64).pow(2), (inh as u64).pow(2));
        if n_exc + n_inh > u32::MAX as u64 / 2 {
            return Err(format!("{} neurons do not fit the u32 ids", n_exc + n_inh));
        }

        // The input patch: the stated one, or (scaled) each stated neuron an s × s block; its
        // corner at the same relative position.
        let p0 = stated.patch_size;
        let block = match self.size.input {
            InputScaling::Scaled if side != s0 => {
                if !side.is_multiple_of(s0) {
                    return Err(format!(
                        "the scaled input makes each of the {p0} × {p0} patch neurons an s × s block, so s = {side} / {s0} must be a whole number ≥ 1"
                    ));
                }
                side / s0
            }
            _ => 1,
        };
        let patch_size = p0 * block;
        let ps = patch_size as f64;
        let place = |x0: u32| -> Result<u32, String> {
            let x = (x0 as f64 * s).round_ties_even();
            if x + ps > side as f64 {
                return Err(format!(
                    "the {patch_size} × {patch_size} input patch does not fit on the {side} × {side} grid"
                ));
            }
            Ok(x as u32)
        };
        let pos = self.protocol.patch(net).clone();
        let (row, col) = (place(pos.patch_row)?, place(pos.patch_col)?);

        // The network's structure at the new side, before its weights.
        let sum = self.size.duplicates == Duplicates::Sum && net == Net::Anisotropic;
        let stated_aniso = self.network.anisotropic.clone();
        let mut aniso = stated_aniso.clone();
        let mut p_random = self.network.random.p_conn;
        match net {
            Net::Anisotropic => {
                let a = &mut aniso;
                if rule == SizeRule::FixedInDegree {
                    a.draws_to_exc = Some(draws(a.p_conn, n_exc0) as u32);
                    a.draws_to_inh = Some(draws(a.p_conn, n_inh0) as u32);
                }
                if self.size.perlin == PerlinScaling::CellSize {
                    let k = a.perlin_cells_per_side as f64 * s;
                    if k.fract() != 0.0 {
                        return Err(format!(
                            "Perlin cells of the stated size need κ = {} · {side} / {s0} = {k} cells per side, not a whole number",
                            a.perlin_cells_per_side
                        ));
                    }
                    a.perlin_cells_per_side = k as u32;
                }
                a.exc_side = side;
                a.inh_side = inh;
                a.sum_duplicates = sum;
            }
            Net::Random => {
                if rule == SizeRule::FixedInDegree {
                    let (n0, n) = ((n_exc0 + n_inh0) as f64, (n_exc + n_inh) as f64);
                    p_random *= (n0 - 1.0) / (n - 1.0);
                }
            }
        }

        // Weight factors per population pair (EE, EI, IE, II).
        let stated_mants = match net {
            Net::Anisotropic => (stated_aniso.weight_exc_mant, stated_aniso.weight_inh_mant),
            Net::Random => {
                let r = &self.network.random;
                (r.weight_exc_mant, r.weight_inh_mant)
            }
        };
        let factors: [f64; 4] = match (self.size.weights, net) {
            // At the stated side with collapsed repeats the network is the paper's (whatever
            // the rule: `network::draws_tests`), so its synapses per target are the paper's.
            (SizeWeights::PerTarget, Net::Anisotropic) if side == s0 && !sum => [1.0; 4],
            (SizeWeights::PerTarget, Net::Anisotropic) => {
                let estimate = IN_DEGREE.get().ok_or(
                    "`size.weights = \"per_target\"` needs the generator's in-degree estimate, which this program did not provide (call `aniso::network::in_degree::install()` before loading a config; the `aniso` command does)",
                )?;
                // The paper's network (stated side, collapsed repeats) against this one.
                let (paper, here) = (estimate(&stated_aniso, false), estimate(&aniso, sum));
                std::array::from_fn(|b| paper[b] / here[b])
            }
            (SizeWeights::PerTarget, Net::Random) => {
                let paper = random_in_degrees(self.network.random.p_conn, n_exc0, n_inh0);
                let here = random_in_degrees(p_random, n_exc, n_inh);
                std::array::from_fn(|b| paper[b] / here[b])
            }
            (SizeWeights::PerDraw, Net::Anisotropic) => match rule {
                SizeRule::FixedInDegree => [1.0; 4],
                SizeRule::FullModel => {
                    let p = stated_aniso.p_conn;
                    let (de0, de) = (draws(p, n_exc0), draws(p, n_exc));
                    let (di0, di) = (draws(p, n_inh0), draws(p, n_inh));
                    if de == 0 || di == 0 {
                        return Err(format!(
                            "int(p_conn · N) = int({p} · {}) = 0 draws per source",
                            if de == 0 { n_exc } else { n_inh }
                        ));
                    }
                    let (fe, fi) = (de0 as f64 / de as f64, di0 as f64 / di as f64);
                    if sum {
                        // Every draw a synapse: each pair's weight × its own draws is the stated.
                        [fe, fi, fe, fi]
                    } else {
                        // Collapsed (the sweeps before the drive rules): the E draws' factor for
                        // every pair.
                        [fe; 4]
                    }
                }
            },
            (SizeWeights::PerDraw, Net::Random) => match rule {
                SizeRule::FixedInDegree => [1.0; 4],
                SizeRule::FullModel => [(n_exc0 + n_inh0) as f64 / (n_exc + n_inh) as f64; 4],
            },
        };
        let sign = super::pair_mantissas(stated_mants.0, stated_mants.1, None);
        let ideal: [f64; 4] = std::array::from_fn(|b| sign[b] as f64 * factors[b]);
        let per_pair = factors.iter().any(|&f| f != factors[0]);
        let wexp0 = self.loihi.get(net).weight_exp;
        let gens0 = self.protocol.gens_per_neuron;
        let input_mant = self.protocol.input_weight_mant.max(1) as f64;
        // A reservoir exponent e (relative to the stated one) needs gens0 · 2^-e generators, whose
        // summed mantissas must fit a compartment's 16-bit input sum.
        let gens_at = |e: i32| -> Option<u32> {
            let g = gens0 as f64 * 2f64.powi(-e);
            (g.fract() == 0.0 && g >= 1.0 && g * input_mant <= i16::MAX as f64).then_some(g as u32)
        };
        let on_chip = |e: i32| (EXP_MIN..=EXP_MAX).contains(&(wexp0 + e));
        let with_input = |e: i32| gens_at(e).is_some() && on_chip(e);
        // One exponent for the reservoir if one holds every pair; else the I neurons (which get
        // no input from the patch) take the exponent of their own inputs (EI, II).
        let split = || -> Option<(i32, Option<i32>, Vec<i32>, f64)> {
            let (e_e, m_e, err_e) = choose_exponent(&[ideal[0], ideal[2]], with_input)?;
            let (e_i, m_i, err_i) = choose_exponent(&[ideal[1], ideal[3]], on_chip)?;
            Some((
                e_e,
                Some(e_i),
                vec![m_e[0], m_i[0], m_e[1], m_i[1]],
                err_e.max(err_i),
            ))
        };
        let (e_res, e_inh, mants, err_res) = choose_exponent(&ideal, with_input)
            .map(|(e, m, err)| (e, None, m, err))
            .or_else(split)
            .ok_or_else(|| {
            format!(
                "the recurrent weights {} have no Loihi mantissas within {} % at a weight exponent where the input patch keeps its drive (gens_per_neuron · 2^-exp generators, their summed mantissas within the 16-bit input sum), not even with an exponent of the I neurons' own",
                if per_pair {
                    format!(
                        "{:.4} (EE), {:.4} (EI), {:.4} (IE) and {:.4} (II)",
                        ideal[0], ideal[1], ideal[2], ideal[3]
                    )
                } else {
                    format!("{:.4} (E) and {:.4} (I)", ideal[0], ideal[2])
                },
                MAX_ROUNDING_ERROR * 100.0
            )
        })?;
        let pool0 = self.pooling.weight(net);
        let ideal_pool = pool0 as f64 / (s * s);
        let (e_pool, pool_mant, err_pool) =
            choose_exponent(&[ideal_pool], |e| (EXP_MIN..=EXP_MAX).contains(&(wexp0 + e))).ok_or_else(|| {
                format!(
                    "the pool weight {ideal_pool:.4} has no Loihi mantissa within {} % at any weight exponent",
                    MAX_ROUNDING_ERROR * 100.0
                )
            })?;

        // Write the effective values.
        let scaled = ScaledWeights {
            ideal_exc: ideal[0],
            ideal_inh: ideal[2],
            ideal_pool,
            max_rounding_error: err_res.max(err_pool),
            ideal_blocks: per_pair.then_some(ideal),
        };
        let blocks = (mants[0] != mants[1] || mants[2] != mants[3])
            .then(|| [mants[0], mants[1], mants[2], mants[3]]);
        match net {
            Net::Anisotropic => {
                aniso.weight_exc_mant = mants[0];
                aniso.weight_inh_mant = mants[2];
                aniso.block_weight_mants = blocks;
                aniso.scaled_weights = Some(scaled);
                self.network.anisotropic = aniso;
                // NEST's J follows the same factors (today's rules: the full model's factor).
                let n = &mut self.nest;
                if per_pair {
                    let j = super::pair_mantissas(n.weight_exc_pA, n.weight_inh_pA, None);
                    n.block_weights_pA = Some(std::array::from_fn(|b| j[b] * factors[b]));
                }
                n.weight_exc_pA *= factors[0];
                n.weight_inh_pA *= factors[2];
                let g = n.group_grid_units as f64 * s;
                if g.fract() != 0.0 {
                    return Err(format!("the NEST comparison's groups of {} grid units do not scale to a whole number", n.group_grid_units));
                }
                n.group_grid_units = g as u32;
            }
            Net::Random => {
                let r = &mut self.network.random;
                r.p_conn = p_random;
                r.exc_side = side;
                r.inh_side = inh;
                r.weight_exc_mant = mants[0];
                r.weight_inh_mant = mants[2];
                r.block_weight_mants = blocks;
                r.scaled_weights = Some(scaled);
            }
        }
        let loihi = self.loihi.get_mut(net);
        loihi.weight_exp = wexp0 + e_res;
        loihi.inh_weight_exp = e_inh.filter(|&e| e != e_res).map(|e| wexp0 + e);
        self.protocol.patch_size = patch_size;
        self.protocol.omitted_block_side = (block > 1).then_some(block);
        let patch = self.protocol.patch_mut(net);
        patch.patch_row = row;
        patch.patch_col = col;
        if e_res != 0 {
            patch.gens_per_neuron = gens_at(e_res);
        }
        let pool = self.pooling.weight_mut(net);
        pool.weight_mant = pool_mant[0];
        if e_pool != e_res {
            pool.weight_exp = Some(wexp0 + e_pool);
        }
        self.pooling.window_grid_units = window;
        Ok(())
    }
}

/// What both networks' resizes read as the file states it.
#[derive(Clone, Copy)]
struct Stated {
    window: u32,
    patch_size: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponents_closest_to_zero_that_hold_every_mantissa() {
        // Exact at exponent 0.
        assert_eq!(
            choose_exponent(&[3.0, -12.0], |_| true),
            Some((0, vec![3, -12], 0.0))
        );
        // 0.75 needs 2^-2: mantissa 3.
        assert_eq!(
            choose_exponent(&[0.75, -3.0], |_| true),
            Some((-2, vec![3, -12], 0.0))
        );
        // Too large at 0: 2^1.
        assert_eq!(
            choose_exponent(&[48.0, -768.0], |_| true),
            Some((2, vec![12, -192], 0.0))
        );
        // Within 2 %: 196.36 → 196 at exponent 0 (0.19 %).
        let (e, m, err) = choose_exponent(&[48.0, -48.0 * 45.0 / 11.0], |_| true).unwrap();
        assert_eq!((e, m.clone()), (0, vec![48, -196]));
        let ideal = 48.0 * 45.0 / 11.0;
        assert!((err - (ideal - 196.0) / ideal).abs() < 1e-12, "{err}");
        // 1/3 is within 2 % first at 2^-6 (21/64, 1.6 %; 11/32 is 3.1 % off).
        let (e, m, err) = choose_exponent(&[1.0 / 3.0], |_| true).unwrap();
        assert_eq!((e, m), (-6, vec![21]));
        assert!(err < MAX_ROUNDING_ERROR);
        // Nothing representable.
        assert_eq!(choose_exponent(&[1e-9], |_| true), None);
        // An exponent can be ruled out.
        assert_eq!(
            choose_exponent(&[0.75], |e| e != -2),
            Some((-3, vec![6], 0.0))
        );
    }
}

#[cfg(test)]
mod rule_tests {
    use crate::config::{parse_str, Config, Net, SizeRule};
    use std::path::Path;

    fn config(edits: &[(&str, &str)]) -> Result<Config, String> {
        let mut text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipeline.toml")).unwrap();
        // The shipped size, duration, pooling and locations sweeps are validated at every
        // point, and several of them do not fit a base config at another side (a pool window of
        // 5 at side 30): these tests are about the size rule, so they leave them out.
        if let Some(i) = text.find("# Network size and movement length") {
            text.truncate(i);
        }
        for (from, to) in edits {
            assert!(text.contains(from), "{from}");
            text = text.replacen(from, to, 1);
        }
        parse_str(&text, Path::new("pipeline.toml")).map_err(|e| e.to_string())
    }

    #[test]
    fn the_stated_side_changes_nothing_whatever_the_rule() {
        let base = config(&[]).unwrap();
        for rule in ["full_model", "fixed_in_degree"] {
            let c = config(&[
                ("side = 0 ", "side = 60 "),
                ("rule = \"full_model\"", &format!("rule = \"{rule}\"")),
            ])
            .unwrap();
            assert_eq!(
                Config {
                    size: base.size.clone(),
                    ..c
                },
                base,
                "{rule}"
            );
        }
    }

    /// The test above goes through `applies()`, which skips the stated side; this one calls the
    /// resize itself at s = 1, so a rule that rewrote something at the paper's side would show.
    /// Beyond the records a resize keeps nothing may move, and the records must be exact: the
    /// scaled weights the stated mantissas, the fixed draws the authors' int(p · N), which draws
    /// the same network as no fixed draws (`network::draws_tests`).
    #[test]
    fn resizing_to_the_stated_side_is_the_identity_whatever_the_rule() {
        // Summed repeats change the network at every side by design; every other choice must not.
        let rules = ["full_model", "fixed_in_degree"].into_iter().flat_map(|r| {
            ["per_draw", "per_target"]
                .into_iter()
                .flat_map(move |w| ["fixed", "scaled"].map(|i| (r, w, i)))
        });
        for (rule, weights, input) in rules {
            let base = config(&[
                ("rule = \"full_model\"", &format!("rule = \"{rule}\"")),
                (
                    "weights = \"per_draw\"",
                    &format!("weights = \"{weights}\""),
                ),
                ("input = \"fixed\"", &format!("input = \"{input}\"")),
            ])
            .unwrap();
            for net in Net::ALL {
                let mut c = base.clone();
                let s0 = c.exc_side(net);
                let stated = super::Stated {
                    window: c.pooling.window_grid_units,
                    patch_size: c.protocol.patch_size,
                };
                let what = format!("{rule}, {weights}, {input}, {} network", net.as_str());
                c.resize(net, s0, stated)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                // The records: the weights a resize scaled (the stated mantissas, exactly) and
                // the draws it fixed (the authors' int(p · N) at the stated side).
                let a = &mut c.network.anisotropic;
                let n_exc = (a.exc_side * a.exc_side) as u64;
                let n_inh = (a.inh_side * a.inh_side) as u64;
                for (d, n) in [
                    (a.draws_to_exc.take(), n_exc),
                    (a.draws_to_inh.take(), n_inh),
                ] {
                    if let Some(d) = d {
                        assert_eq!(d as u64, super::draws(a.p_conn, n), "{what}");
                    }
                }
                let r = &mut c.network.random;
                let (recorded, stated) = match net {
                    Net::Anisotropic => (
                        a.scaled_weights.take(),
                        (a.weight_exc_mant, a.weight_inh_mant),
                    ),
                    Net::Random => (
                        r.scaled_weights.take(),
                        (r.weight_exc_mant, r.weight_inh_mant),
                    ),
                };
                if let Some(w) = recorded {
                    let ideal = (w.ideal_exc, w.ideal_inh);
                    assert_eq!(ideal, (stated.0 as f64, stated.1 as f64), "{what}");
                    assert_eq!(w.max_rounding_error, 0.0, "{what}");
                }
                assert_eq!(c, base, "{what}");
            }
        }
    }

    #[test]
    fn full_model_at_120_is_spreizers_size_with_weights_per_draw() {
        let c = config(&[("side = 0 ", "side = 120 ")]).unwrap();
        let a = &c.network.anisotropic;
        assert_eq!((a.exc_side, a.inh_side, a.p_conn), (120, 60, 0.05));
        assert_eq!((a.draws_to_exc, a.draws_to_inh), (None, None));
        // 720 draws instead of 180: weights / 4, exactly representable at exponent 0.
        assert_eq!((a.weight_exc_mant, a.weight_inh_mant), (3, -12));
        assert_eq!(c.loihi.anisotropic.weight_exp, 0);
        assert_eq!(a.perlin_cells_per_side, 4);
        assert_eq!(a.scaled_weights.as_ref().unwrap().max_rounding_error, 0.0);
        // The random network: p fixed, weights × N0/N = 1/4; its pool weight 1/4 needs 2^-2.
        let r = &c.network.random;
        assert_eq!(
            (r.exc_side, r.p_conn, r.weight_exc_mant, r.weight_inh_mant),
            (120, 0.035, 3, -12)
        );
        assert_eq!(
            (
                c.pooling.random.weight_mant,
                c.pooling.weight_exp(crate::config::Net::Random, 0)
            ),
            (1, -2)
        );
        assert_eq!(
            (
                c.pooling.anisotropic.weight_mant,
                c.pooling.anisotropic.weight_exp
            ),
            (1, None)
        );
        // 72 pool neurons: windows of 20; the patch at twice its corner; NEST's J / 4.
        assert_eq!(c.pooling.window_grid_units, 20);
        assert_eq!(
            (
                c.protocol.anisotropic.patch_row,
                c.protocol.anisotropic.patch_col
            ),
            (48, 88)
        );
        assert_eq!(c.protocol.gens(crate::config::Net::Anisotropic), 10);
        assert_eq!((c.nest.weight_exc_pA, c.nest.group_grid_units), (10.0, 20));
    }

    #[test]
    fn full_model_at_30_multiplies_the_weights() {
        let c = config(&[("side = 0 ", "side = 30 ")]).unwrap();
        let (a, r) = (&c.network.anisotropic, &c.network.random);
        assert_eq!(
            (a.exc_side, a.inh_side, a.weight_exc_mant, a.weight_inh_mant),
            (30, 15, 48, -192)
        );
        assert_eq!((r.weight_exc_mant, r.weight_inh_mant), (48, -192));
        assert_eq!(
            (
                c.pooling.anisotropic.weight_mant,
                c.pooling.random.weight_mant,
                c.pooling.window_grid_units
            ),
            (16, 4, 5)
        );
        assert_eq!(
            (
                c.protocol.anisotropic.patch_row,
                c.protocol.anisotropic.patch_col
            ),
            (12, 22)
        );
    }

    #[test]
    fn fixed_in_degree_at_480_gives_the_pool_its_own_exponents() {
        let c = config(&[
            ("side = 0 ", "side = 480 "),
            ("rule = \"full_model\"", "rule = \"fixed_in_degree\""),
        ])
        .unwrap();
        assert_eq!(
            (
                c.pooling.anisotropic.weight_mant,
                c.pooling.anisotropic.weight_exp
            ),
            (1, Some(-4))
        );
        assert_eq!(
            (c.pooling.random.weight_mant, c.pooling.random.weight_exp),
            (1, Some(-6))
        );
        assert_eq!(c.network.anisotropic.weight_exc_mant, 12);
    }

    #[test]
    fn full_model_at_240_moves_the_weight_exponent_and_keeps_the_input() {
        let c = config(&[("side = 0 ", "side = 240 ")]).unwrap();
        let a = &c.network.anisotropic;
        // 12 · 180/2880 = 0.75 = 3 · 2^-2; the input's 10 generators become 40 at 2^-2.
        assert_eq!(
            (
                a.weight_exc_mant,
                a.weight_inh_mant,
                c.loihi.anisotropic.weight_exp
            ),
            (3, -12, -2)
        );
        assert_eq!(c.protocol.gens(crate::config::Net::Anisotropic), 40);
        assert_eq!(c.protocol.gens_per_neuron, 10);
        // Pool: 4 / 16 = 0.25 = 1 · 2^-2, the reservoir's exponent.
        assert_eq!(
            (
                c.pooling.anisotropic.weight_mant,
                c.pooling.anisotropic.weight_exp
            ),
            (1, None)
        );
    }

    #[test]
    fn fixed_in_degree_keeps_the_draws_and_the_weights() {
        let c = config(&[
            ("side = 0 ", "side = 240 "),
            ("rule = \"full_model\"", "rule = \"fixed_in_degree\""),
            ("perlin = \"cells_per_side\"", "perlin = \"cell_size\""),
        ])
        .unwrap();
        assert_eq!(c.size.rule, SizeRule::FixedInDegree);
        let a = &c.network.anisotropic;
        assert_eq!((a.draws_to_exc, a.draws_to_inh), (Some(180), Some(45)));
        assert_eq!(
            (
                a.weight_exc_mant,
                a.weight_inh_mant,
                c.loihi.anisotropic.weight_exp
            ),
            (12, -48, 0)
        );
        assert_eq!(a.perlin_cells_per_side, 16);
        let r = &c.network.random;
        // Expected in-degree p·(N−1) stays the paper's.
        let (n0, n) = (4500.0f64, 72_000.0f64);
        assert!(
            (r.p_conn * (n - 1.0) - 0.035 * (n0 - 1.0)).abs() < 1e-9,
            "{}",
            r.p_conn
        );
        // The pool weight 4/16 = 1 · 2^-2 now needs an exponent of its own.
        assert_eq!(
            (
                c.pooling.anisotropic.weight_mant,
                c.pooling.anisotropic.weight_exp
            ),
            (1, Some(-2))
        );
        assert_eq!(c.pooling.window_grid_units, 40);
    }

    #[test]
    fn sides_that_cannot_hold_the_model_are_named() {
        let e = config(&[("side = 0 ", "side = 50 ")]).unwrap_err();
        assert!(
            e.contains("`size.side`: 50")
                && e.contains(
                    "72 pool neurons (6 windows per side) only if the window 10 · 50 / 60"
                ),
            "{e}"
        );
        let e = config(&[
            ("side = 0 ", "side = 18 "),
            ("rule = \"full_model\"", "rule = \"fixed_in_degree\""),
            ("perlin = \"cells_per_side\"", "perlin = \"cell_size\""),
        ])
        .unwrap_err();
        assert!(e.contains("κ = 4 · 18 / 60 = 1.2"), "{e}");
        let e = config(&[("side = 0 ", "side = 6 ")]).unwrap_err();
        assert!(e.contains("input patch does not fit"), "{e}");
        // 480 under the full model: the weights need 2^-4, where the input would need 160
        // generators, beyond the 16-bit input sum.
        let e = config(&[("side = 0 ", "side = 480 ")]).unwrap_err();
        assert!(
            e.contains("recurrent weights 0.1875 (E) and -0.7500 (I)"),
            "{e}"
        );
    }

    #[test]
    fn a_scaled_input_makes_each_patch_neuron_a_block() {
        let c = config(&[
            ("side = 0 ", "side = 120 "),
            ("input = \"fixed\"", "input = \"scaled\""),
        ])
        .unwrap();
        let p = &c.protocol;
        assert_eq!(
            (p.patch_size, p.omitted_block_side, p.omitted_per_trial),
            (10, Some(2), 1)
        );
        assert_eq!((p.anisotropic.patch_row, p.anisotropic.patch_col), (48, 88));
        // Half a neuron per stated neuron does not exist.
        let e = config(&[
            ("side = 0 ", "side = 30 "),
            ("input = \"fixed\"", "input = \"scaled\""),
        ])
        .unwrap_err();
        assert!(e.contains("s = 30 / 60 must be a whole number"), "{e}");
    }

    #[test]
    fn summed_repeats_change_only_the_anisotropic_network_at_the_stated_side() {
        let base = config(&[]).unwrap();
        let c = config(&[("duplicates = \"collapse\"", "duplicates = \"sum\"")]).unwrap();
        let a = &c.network.anisotropic;
        assert!(a.sum_duplicates);
        // Weight × draws as stated: the stated mantissas, no rounding.
        assert_eq!(
            (a.weight_exc_mant, a.weight_inh_mant, a.block_weight_mants),
            (12, -48, None)
        );
        assert_eq!(a.scaled_weights.as_ref().unwrap().max_rounding_error, 0.0);
        assert_eq!(c.network.random, base.network.random);
        assert_eq!(c.protocol, base.protocol);
        // The native generator has no repeats to sum.
        let e = config(&[
            ("duplicates = \"collapse\"", "duplicates = \"sum\""),
            (
                "generator = \"pelenet\"              #",
                "generator = \"native\" #",
            ),
        ])
        .unwrap_err();
        assert!(e.contains("needs the pelenet generator"), "{e}");
    }

    #[test]
    fn summed_repeats_give_each_pair_the_factor_of_its_own_draws() {
        // Side 30: 45 draws onto E (180 · 45/45 = ×4), 11 onto I (45/11 = ×4.09).
        let c = config(&[
            ("side = 0 ", "side = 30 "),
            ("duplicates = \"collapse\"", "duplicates = \"sum\""),
        ])
        .unwrap();
        let a = &c.network.anisotropic;
        assert_eq!(a.block_weight_mants, Some([48, 49, -192, -196]));
        let w = a.scaled_weights.as_ref().unwrap();
        assert_eq!(w.ideal_blocks.unwrap()[1], 12.0 * 45.0 / 11.0);
        // NEST's J follows each pair.
        let j = c.nest.block_weights_pA.unwrap();
        assert_eq!((j[0], j[1]), (160.0, 40.0 * 45.0 / 11.0));
    }

    #[test]
    fn the_movement_length_sets_the_bins_and_the_recorded_steps() {
        let c = config(&[]).unwrap();
        assert_eq!((c.readout.n_bins, c.protocol.record_steps), (200, 210));
        let c = config(&[("movement_s = 2.0 ", "movement_s = 8.0 ")]).unwrap();
        assert_eq!((c.readout.n_bins, c.protocol.record_steps), (800, 810));
        let e = config(&[("movement_s = 2.0 ", "movement_s = 2.005 ")]).unwrap_err();
        assert!(
            e.contains("`protocol.movement_s`")
                && e.contains("not a whole number of 10-ms read-out bins"),
            "{e}"
        );
        let e = config(&[(
            "movement_s = 2.0 ",
            "movement_s = 2.0\nrecord_steps = 210\n",
        )])
        .unwrap_err();
        assert!(
            e.contains("`protocol.record_steps`: is derived from `protocol.movement_s`"),
            "{e}"
        );
    }
}
