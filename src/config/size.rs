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

use super::{Config, KeyLocator, Net, PerlinScaling, ScaledWeights, SizeRule};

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

/// numpy-legacy `int(p · N)`: the authors' draws per source.
pub(crate) fn draws(p: f64, n: u64) -> u64 {
    (p * n as f64) as u64
}

impl Config {
    /// Rewrites the config for `[size] side` (see the module doc); problems name `size.*` and say
    /// what the side cannot hold.
    pub(super) fn apply_size(&mut self, loc: &KeyLocator) -> Vec<String> {
        let mut problems = Vec::new();
        let side = self.size.side;
        let at = |key: &str| loc.describe(key);
        let mut fail = |msg: String| problems.push(format!("  {}: {msg}", at("size.side")));
        // Shared by both networks: read before either is rewritten.
        let window0 = self.pooling.window_grid_units;
        for net in Net::ALL {
            let s0 = self.exc_side(net);
            if !self.size.applies(s0) {
                continue;
            }
            if let Err(msg) = self.resize(net, side, window0) {
                fail(format!(
                    "{side} (rule `{}`, {} network, stated at side {s0}): {msg}",
                    self.size.rule.as_str(),
                    net.as_str()
                ));
            }
        }
        problems
    }

    /// One network at side `side`; `Err` says what does not fit.
    fn resize(&mut self, net: Net, side: u32, w0: u32) -> Result<(), String> {
        let rule = self.size.rule;
        let s0 = self.exc_side(net);
        let s = side as f64 / s0 as f64;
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

        // The input patch: same size, its corner at the same relative position.
        let ps = self.protocol.patch_size as f64;
        let place = |x0: u32| -> Result<u32, String> {
            let x = (x0 as f64 * s).round_ties_even();
            if x + ps > side as f64 {
                return Err(format!(
                    "the {0} × {0} input patch does not fit on the {side} × {side} grid",
                    self.protocol.patch_size
                ));
            }
            Ok(x as u32)
        };
        let pos = self.protocol.patch(net).clone();
        let (row, col) = (place(pos.patch_row)?, place(pos.patch_col)?);

        // Weight factors.
        let (factor, stated) = match (net, rule) {
            (Net::Anisotropic, SizeRule::FullModel) => {
                let p = self.network.anisotropic.p_conn;
                let (d0, d) = (draws(p, n_exc0), draws(p, n_exc));
                if d == 0 {
                    return Err(format!(
                        "int(p_conn · N_E) = int({p} · {n_exc}) = 0 draws per source"
                    ));
                }
                let a = &self.network.anisotropic;
                (d0 as f64 / d as f64, (a.weight_exc_mant, a.weight_inh_mant))
            }
            (Net::Random, SizeRule::FullModel) => {
                let r = &self.network.random;
                (
                    (n_exc0 + n_inh0) as f64 / (n_exc + n_inh) as f64,
                    (r.weight_exc_mant, r.weight_inh_mant),
                )
            }
            (Net::Anisotropic, SizeRule::FixedInDegree) => {
                let a = &self.network.anisotropic;
                (1.0, (a.weight_exc_mant, a.weight_inh_mant))
            }
            (Net::Random, SizeRule::FixedInDegree) => {
                let r = &self.network.random;
                (1.0, (r.weight_exc_mant, r.weight_inh_mant))
            }
        };
        let wexp0 = self.loihi.get(net).weight_exp;
        let ideal = [stated.0 as f64 * factor, stated.1 as f64 * factor];
        let gens0 = self.protocol.gens_per_neuron;
        let input_mant = self.protocol.input_weight_mant.max(1) as f64;
        // A reservoir exponent e (relative to the stated one) needs gens0 · 2^-e generators, whose
        // summed mantissas must fit a compartment's 16-bit input sum.
        let gens_at = |e: i32| -> Option<u32> {
            let g = gens0 as f64 * 2f64.powi(-e);
            (g.fract() == 0.0 && g >= 1.0 && g * input_mant <= i16::MAX as f64).then_some(g as u32)
        };
        let (e_res, mants, err_res) = choose_exponent(&ideal, |e| {
            gens_at(e).is_some() && (EXP_MIN..=EXP_MAX).contains(&(wexp0 + e))
        })
        .ok_or_else(|| {
            format!(
                "the recurrent weights {:.4} (E) and {:.4} (I) have no Loihi mantissas within {} % at a weight exponent where the input patch keeps its drive (gens_per_neuron · 2^-exp generators, their summed mantissas within the 16-bit input sum)",
                ideal[0],
                ideal[1],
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
            ideal_inh: ideal[1],
            ideal_pool,
            max_rounding_error: err_res.max(err_pool),
        };
        match net {
            Net::Anisotropic => {
                let a = &mut self.network.anisotropic;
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
                a.weight_exc_mant = mants[0];
                a.weight_inh_mant = mants[1];
                a.scaled_weights = Some(scaled);
                if rule == SizeRule::FullModel {
                    self.nest.weight_exc_pA *= factor;
                    self.nest.weight_inh_pA *= factor;
                }
                let g = self.nest.group_grid_units as f64 * s;
                if g.fract() != 0.0 {
                    return Err(format!("the NEST comparison's groups of {} grid units do not scale to a whole number", self.nest.group_grid_units));
                }
                self.nest.group_grid_units = g as u32;
            }
            Net::Random => {
                let r = &mut self.network.random;
                if rule == SizeRule::FixedInDegree {
                    let (n0, n) = ((n_exc0 + n_inh0) as f64, (n_exc + n_inh) as f64);
                    r.p_conn *= (n0 - 1.0) / (n - 1.0);
                }
                r.exc_side = side;
                r.inh_side = inh;
                r.weight_exc_mant = mants[0];
                r.weight_inh_mant = mants[1];
                r.scaled_weights = Some(scaled);
            }
        }
        self.loihi.get_mut(net).weight_exp = wexp0 + e_res;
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
        for rule in ["full_model", "fixed_in_degree"] {
            let base = config(&[("rule = \"full_model\"", &format!("rule = \"{rule}\""))]).unwrap();
            for net in Net::ALL {
                let mut c = base.clone();
                let s0 = c.exc_side(net);
                let window0 = c.pooling.window_grid_units;
                let what = format!("{rule}, {} network", net.as_str());
                c.resize(net, s0, window0)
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
