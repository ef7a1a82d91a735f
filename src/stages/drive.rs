//! Stage `drive[net]`: what each target neuron of one reservoir receives, recounted from its
//! connectivity artifact's `edges.parquet`, beside the same network at the stated side (the
//! paper's 60) under the paper's rule (docs/model.md, "Network size").
//!
//! | file | columns |
//! |---|---|
//! | `drive.parquet` | `pair: str` (EE/EI/IE/II/input_E), `targets: u64`, `mean_draws`, `mean_distinct_targets`, `mean_synapses`, `mean_summed_weight_per_target` (engine units: mantissa × 2^(6 + weight exponent) per target neuron), `relative_to_side_60` (`f64`) |
//! | `numbers.parquet` | `drive_<pair>_<column>` for every row and column (see [`crate::numbers`]) |
//!
//! `mean_draws` is the rule's (draws per source × sources / targets, or the random network's
//! expected in-degree): repeats collapse before the edges are written. The other columns are
//! counts of the edges. `relative_to_side_60` is the summed weight over the reference network's:
//! the same seed and keys with `[size]` at the stated side, repeats collapsed, weights per draw,
//! the input fixed (a config without a size rule is its own reference: 1).

use anyhow::{Context, Result};
use serde::Serialize;
use serde_json::json;

use super::connectivity::read_network;
use super::kind;
use crate::config::size::{draws, random_in_degrees};
use crate::config::{Config, Generator, Net, NetworkSection};
use crate::network::drive::{input_drive, recurrent_drive, PairDrive};
use crate::network::{generate, Network};
use crate::pipeline::{Ctx, Stage, StageId, VariantName};
use crate::table::{Column, Table};

pub const FILE: &str = "drive.parquet";

/// What the drive of a network depends on besides its edges.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DriveInputs {
    pub network: NetworkSection,
    pub weight_exp: i32,
    /// The I neurons' own weight exponent, if a size rule gives them one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inh_weight_exp: Option<i32>,
    pub generators: u32,
    pub input_weight_mant: i32,
    pub patch_size: u32,
}

impl DriveInputs {
    pub fn of(c: &Config, net: Net) -> Self {
        DriveInputs {
            network: c.network.clone(),
            weight_exp: c.loihi.get(net).weight_exp,
            inh_weight_exp: c.loihi.get(net).inh_weight_exp,
            generators: c.protocol.gens(net),
            input_weight_mant: c.protocol.input_weight_mant,
            patch_size: c.protocol.patch_size,
        }
    }

    /// What the stage key hashes: these inputs with only `net`'s own network parameters (the
    /// random network's drive does not depend on the anisotropic keys, nor the reverse).
    fn slice(&self, net: Net) -> Result<serde_json::Value> {
        let mut v = serde_json::to_value(self)?;
        let n = &self.network;
        v["network"] = match net {
            Net::Anisotropic => serde_json::to_value(&n.anisotropic)?,
            Net::Random => serde_json::to_value(&n.random)?,
        };
        Ok(v)
    }

    fn rows(&self, net: Net, network: &Network) -> Result<Vec<PairDrive>> {
        let (mants, draws) = match net {
            Net::Anisotropic => {
                let a = &self.network.anisotropic;
                let (ne, ni) = ((a.exc_side as f64).powi(2), (a.inh_side as f64).powi(2));
                let per_source = |n: f64| draws(a.p_conn, n as u64) as f64;
                let de = a.draws_to_exc.map_or(per_source(ne), f64::from);
                let di = a.draws_to_inh.map_or(per_source(ni), f64::from);
                (a.block_mants(), [de, ne * di / ni, ni * de / ne, di])
            }
            Net::Random => {
                let r = &self.network.random;
                let (ne, ni) = ((r.exc_side as u64).pow(2), (r.inh_side as u64).pow(2));
                (r.block_mants(), random_in_degrees(r.p_conn, ne, ni))
            }
        };
        let (e, i) = (
            self.weight_exp,
            self.inh_weight_exp.unwrap_or(self.weight_exp),
        );
        let mut rows = recurrent_drive(network, mants, draws, [e, i, e, i])?;
        rows.push(input_drive(
            (self.patch_size as u64).pow(2),
            self.generators,
            self.input_weight_mant,
            self.weight_exp,
        ));
        Ok(rows)
    }
}

pub struct DriveStage {
    pub net: Net,
    pub variant: VariantName,
    /// The network at the stated side under the paper's rule; `None` when this is it.
    pub reference: Option<DriveInputs>,
}

impl DriveStage {
    fn connectivity(&self) -> StageId {
        StageId::for_net(kind::CONNECTIVITY, self.net).in_variant(self.variant)
    }
}

impl Stage for DriveStage {
    fn id(&self) -> StageId {
        StageId::for_net(kind::DRIVE, self.net).in_variant(self.variant)
    }
    fn expected_seconds(&self) -> f64 {
        0.3
    }
    fn version(&self) -> u32 {
        // 2: the key hashes only the network's own parameters.
        2
    }
    fn inputs(&self) -> Vec<StageId> {
        vec![self.connectivity()]
    }
    fn config_slice(&self, cfg: &crate::config::Loaded) -> Result<serde_json::Value> {
        let c = &cfg.config;
        Ok(json!({
            "generator": c.network.generator,
            "seed": c.seeds.network(self.net),
            "drive": DriveInputs::of(c, self.net).slice(self.net)?,
            "reference": self.reference.as_ref().map(|r| r.slice(self.net)).transpose()?,
        }))
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let c = ctx.config();
        let (generator, seed) = (c.network.generator, c.seeds.network(self.net));
        let here = DriveInputs::of(c, self.net);
        let network = read_network(ctx, &self.connectivity())?;
        let rows = here
            .rows(self.net, &network)
            .with_context(|| format!("{}: edges.parquet", self.connectivity()))?;
        drop(network);
        let reference = match &self.reference {
            Some(r) => reference_rows(r, self.net, generator, seed)?,
            None => rows.clone(),
        };
        let relative: Vec<f64> = rows
            .iter()
            .zip(&reference)
            .map(|(a, b)| a.mean_summed_weight_per_target / b.mean_summed_weight_per_target)
            .collect();
        ctx.write(FILE, &drive_table(&rows, &relative))?;
        let mut numbers = crate::numbers::Numbers::new();
        for (r, rel) in rows.iter().zip(&relative) {
            for (column, v) in [
                ("mean_draws", r.mean_draws),
                ("mean_distinct_targets", r.mean_distinct_targets),
                ("mean_synapses", r.mean_synapses),
                (
                    "mean_summed_weight_per_target",
                    r.mean_summed_weight_per_target,
                ),
                ("relative_to_side_60", *rel),
            ] {
                numbers.push(&format!("drive_{}_{column}", r.pair), Some(self.net), "", v);
            }
        }
        ctx.write(crate::numbers::FILE, &numbers.table())?;
        let ee = relative.first().copied().unwrap_or(f64::NAN);
        ctx.note("summed EE input", format!("{ee:.3} × side 60's"));
        Ok(())
    }
}

fn reference_rows(
    r: &DriveInputs,
    net: Net,
    generator: Generator,
    seed: u64,
) -> Result<Vec<PairDrive>> {
    let network = generate(net, generator, &r.network, seed)
        .context("the reference network at the stated side")?;
    r.rows(net, &network)
}

fn drive_table(rows: &[PairDrive], relative: &[f64]) -> Table {
    let col = |f: fn(&PairDrive) -> f64| Column::F64(rows.iter().map(f).collect());
    Table::new()
        .with(
            "pair",
            Column::Str(rows.iter().map(|r| r.pair.to_string()).collect()),
        )
        .with(
            "targets",
            Column::U64(rows.iter().map(|r| r.targets).collect()),
        )
        .with("mean_draws", col(|r| r.mean_draws))
        .with("mean_distinct_targets", col(|r| r.mean_distinct_targets))
        .with("mean_synapses", col(|r| r.mean_synapses))
        .with(
            "mean_summed_weight_per_target",
            col(|r| r.mean_summed_weight_per_target),
        )
        .with("relative_to_side_60", Column::F64(relative.to_vec()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{parse_str, Config};
    use std::path::Path;

    /// pipeline.toml without its sweeps (several do not fit other sides), with `edits`.
    fn config(edits: &[(&str, &str)]) -> Config {
        crate::network::in_degree::install();
        let mut text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipeline.toml")).unwrap();
        if let Some(i) = text.find("# Parameter sweeps:") {
            text.truncate(i);
        }
        for (from, to) in edits {
            assert!(text.contains(from), "{from}");
            text = text.replacen(from, to, 1);
        }
        parse_str(&text, Path::new("pipeline.toml")).unwrap()
    }

    fn drive_of(c: &Config, net: Net) -> Vec<PairDrive> {
        let seed = c.seeds.network(net);
        let network = generate(net, c.network.generator, &c.network, seed).unwrap();
        DriveInputs::of(c, net).rows(net, &network).unwrap()
    }

    fn rule(side: u32, weights: &str, duplicates: &str) -> Config {
        config(&[
            ("side = 0 ", &format!("side = {side} ")),
            (
                "weights = \"per_draw\"",
                &format!("weights = \"{weights}\""),
            ),
            (
                "duplicates = \"collapse\"",
                &format!("duplicates = \"{duplicates}\""),
            ),
        ])
    }

    /// Every recurrent pair's mean summed input per target within 2 % of `reference`'s.
    fn assert_within_2_percent(c: &Config, reference: &[PairDrive], net: Net, what: &str) {
        let here = drive_of(c, net);
        for (a, b) in here.iter().zip(reference).take(4) {
            let r = a.mean_summed_weight_per_target / b.mean_summed_weight_per_target;
            assert!(
                (r - 1.0).abs() < 0.02,
                "{what}, {} network, {}: {} against {} ({r:.4})",
                net.as_str(),
                a.pair,
                a.mean_summed_weight_per_target,
                b.mean_summed_weight_per_target
            );
        }
    }

    #[test]
    fn per_target_keeps_the_papers_summed_input_per_target() {
        for net in Net::ALL {
            let paper = drive_of(&config(&[]), net);
            for side in [30, 120] {
                let c = rule(side, "per_target", "collapse");
                if net == Net::Random && side == 30 {
                    // A Bernoulli in-degree of 7.9 (I→E at 1,125 neurons) varies by about 1 %
                    // between networks: the rule keeps the expected input, so check that.
                    let expected = |d: &[PairDrive]| -> Vec<f64> {
                        d.iter()
                            .map(|r| {
                                r.mean_summed_weight_per_target / r.mean_synapses * r.mean_draws
                            })
                            .collect()
                    };
                    let (here, there) = (expected(&drive_of(&c, net)), expected(&paper));
                    for b in 0..4 {
                        let r = here[b] / there[b];
                        assert!((r - 1.0).abs() < 0.02, "random at 30, pair {b}: {r}");
                    }
                    continue;
                }
                assert_within_2_percent(&c, &paper, net, &format!("per_target at {side}"));
            }
        }
    }

    #[test]
    fn summed_repeats_keep_side_60s_summed_input_under_sum() {
        let at_60 = drive_of(&rule(0, "per_draw", "sum"), Net::Anisotropic);
        // Each pair's weight follows its own draws: at 30 the I targets get int(0.05 · 225) = 11.
        for side in [30, 120] {
            let c = rule(side, "per_draw", "sum");
            assert_within_2_percent(&c, &at_60, Net::Anisotropic, &format!("sum at {side}"));
        }
        let d = drive_of(&rule(30, "per_draw", "sum"), Net::Anisotropic);
        assert_eq!((d[1].mean_draws, d[3].mean_draws), (44.0, 11.0));
        // Every draw onto another population is a synapse.
        assert_eq!((d[1].mean_synapses, d[2].mean_synapses), (44.0, 11.25));
    }

    /// The largest networks of the studies (side 240, 72,000 neurons): a few tens of seconds.
    #[test]
    fn both_drive_rules_hold_at_side_240() {
        let paper = drive_of(&config(&[]), Net::Anisotropic);
        let c = rule(240, "per_target", "collapse");
        // The I neurons need an exponent of their own (E→I 1.2167 has no mantissa within 2 % at
        // 2^-3, the finest the E neurons' input patch allows).
        assert_eq!(
            (
                c.loihi.anisotropic.weight_exp,
                c.loihi.anisotropic.inh_weight_exp
            ),
            (-3, Some(-5))
        );
        // EE 13 and IE −52 at 2^-3, EI 39 and II −156 at 2^-5 (docs/model.md §12.3).
        assert_eq!(c.network.anisotropic.block_mants(), [13, 39, -52, -156]);
        assert_within_2_percent(&c, &paper, Net::Anisotropic, "per_target at 240");
        let at_60 = drive_of(&rule(0, "per_draw", "sum"), Net::Anisotropic);
        let c = rule(240, "per_draw", "sum");
        assert_within_2_percent(&c, &at_60, Net::Anisotropic, "sum at 240");
    }
}
