//! Stage `stability[net]`: how similar the 25 noisy trials of one network are (docs/model.md §7,
//! Fig. 5), computed the way the authors' notebook computed it.
//!
//! | file | columns |
//! |---|---|
//! | `fano.parquet` | `trial: u16`, `fano_factor: f64`, `cv: f64`, `active_neurons: u32` |
//! | `trial_differences.parquet` | `trial_i: u16`, `trial_j: u16` (i > j), `step: u32`, `difference: f64` |
//! | `trial_difference_pairs.parquet` | `trial_i`, `trial_j`, `mean_difference: f64` (mean over steps) |
//! | `trial_difference_summary.parquet` | `step: u32`, `mean: f64`, `sd: f64` (over the pairs) |
//! | `levene.parquet` | `convention: str`, `center: str`, `steps: str`, `W: f64`, `p: f64` |
//! | `pca.parquet` | `variant: str`, `trial: u16`, `bin: u32`, `component: u8` (1-based), `score: f64` |
//! | `pca_pairs.parquet` | `variant`, `trial_i`, `trial_j`, `norm_mse: f64` |
//! | `pca_pc1_sd.parquet` | `variant`, `bin: u32`, `pc1_sd: f64` (population SD over trials) |
//! | `numbers.parquet` | see [`crate::numbers`] |
//! | `numbers_without_input.parquet` | the same statistics over the E neurons outside the input patch (the studies' measures; the paper's numbers above include the patch) |

use anyhow::{Context, Result};
use serde_json::json;

use super::kind;
use super::spikes::spikes_from_table;
use crate::analysis::stability::cube::SpikeCube;
use crate::analysis::stability::{analyse, StabilityParams, StabilityResult};
use crate::config::{Loaded, Net};
use crate::numbers;
use crate::pipeline::{Ctx, Stage, StageId, VariantName};
use crate::sim::setup::input_neurons;
use crate::table::{Column, Table};

/// The file of the studies' stability measures (the E neurons outside the input patch).
pub const NUMBERS_WITHOUT_INPUT: &str = "numbers_without_input.parquet";

pub struct StabilityStage {
    pub net: Net,
    pub variant: VariantName,
}

impl StabilityStage {
    fn spikes(&self) -> StageId {
        StageId::for_net(kind::SPIKES, self.net).in_variant(self.variant)
    }
}

impl Stage for StabilityStage {
    fn id(&self) -> StageId {
        StageId::for_net(kind::STABILITY, self.net).in_variant(self.variant)
    }
    fn expected_seconds(&self) -> f64 {
        0.7
    }
    fn version(&self) -> u32 {
        // 4: per-trial PCA of rank < components takes null-space components (no p × p eigh).
        // 5: means and variances sum pairwise, as numpy does.
        // 6: `numbers_without_input.parquet`, the studies' measures without the input patch.
        6
    }
    fn inputs(&self) -> Vec<StageId> {
        vec![self.spikes()]
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let p = StabilityParams::from_config(cfg, self.net);
        Ok(json!({
            "protocol": { "trials": p.trials, "record_steps": p.record_steps },
            "n_exc": p.n_exc,
            "stats": {
                "levene_steps": p.levene_steps,
                "trial_diff_window_steps": p.trial_diff_window_steps,
                "pca_bin_steps": p.pca_bin_steps,
                "pca_components": p.pca_components,
            },
            // The studies' measures leave these neurons out (`numbers_without_input.parquet`).
            "input_neurons": input_neurons(&cfg.config, self.net)?,
        }))
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let p = StabilityParams::from_config(ctx.cfg, self.net);
        let spikes = spikes_from_table(&ctx.read(&self.spikes(), "spikes_exc.parquet")?)?;
        let cube = SpikeCube::from_spikes(&spikes, p.trials, p.n_exc, p.record_steps)
            .with_context(|| format!("{}: spikes_exc.parquet", self.spikes()))?;
        let r = analyse(&cube, &p)?;
        write_tables(ctx, &r)?;
        let numbers = r.numbers(self.net);
        ctx.write(numbers::FILE, &numbers.table())?;
        // The studies' measures: the same analysis without the input patch, whose neurons fire
        // because the generators drive them, not because the network does.
        let input = input_neurons(ctx.config(), self.net)?;
        let without = analyse(&cube.without_neurons(&input), &p)
            .context("the stability measures without the input neurons")?;
        ctx.write(NUMBERS_WITHOUT_INPUT, &without.numbers(self.net).table())?;
        let get = |s: &str, c: &str| numbers.get(s, Some(self.net), c).unwrap_or(f64::NAN);
        ctx.note(
            "FF",
            format!("{:.5} ± {:.5}", get("fano_mean", ""), get("fano_sd", "")),
        );
        ctx.note("Levene W", format!("{:.2}", get("levene_W", "paper")));
        ctx.note(
            "PCA nMSE",
            format!("{:.4}", get("pca_norm_mse_mean_per_trial", "")),
        );
        Ok(())
    }
}

fn pair_columns(pairs: &[(usize, usize)], repeat: usize) -> (Column, Column) {
    let i = pairs
        .iter()
        .flat_map(|p| std::iter::repeat_n(p.0 as u16, repeat))
        .collect();
    let j = pairs
        .iter()
        .flat_map(|p| std::iter::repeat_n(p.1 as u16, repeat))
        .collect();
    (Column::U16(i), Column::U16(j))
}

fn write_tables(ctx: &mut Ctx, r: &StabilityResult) -> Result<()> {
    let trials = r.variability.len();
    ctx.write(
        "fano.parquet",
        &Table::new()
            .with("trial", Column::U16((0..trials as u16).collect()))
            .with(
                "fano_factor",
                Column::F64(r.variability.iter().map(|v| v.fano).collect()),
            )
            .with(
                "cv",
                Column::F64(r.variability.iter().map(|v| v.cv).collect()),
            )
            .with(
                "active_neurons",
                Column::U32(r.variability.iter().map(|v| v.active as u32).collect()),
            ),
    )?;
    let steps = r.summary.len();
    let (i, j) = pair_columns(&r.pairs, steps);
    ctx.write(
        "trial_differences.parquet",
        &Table::new()
            .with("trial_i", i)
            .with("trial_j", j)
            .with(
                "step",
                Column::U32(r.pairs.iter().flat_map(|_| 0..steps as u32).collect()),
            )
            .with("difference", Column::F64(r.differences.concat())),
    )?;
    let (i, j) = pair_columns(&r.pairs, 1);
    ctx.write(
        "trial_difference_pairs.parquet",
        &Table::new()
            .with("trial_i", i)
            .with("trial_j", j)
            .with("mean_difference", Column::F64(r.pair_means.clone())),
    )?;
    ctx.write(
        "trial_difference_summary.parquet",
        &Table::new()
            .with("step", Column::U32((0..steps as u32).collect()))
            .with("mean", Column::F64(r.summary.iter().map(|s| s.0).collect()))
            .with("sd", Column::F64(r.summary.iter().map(|s| s.1).collect())),
    )?;
    let steps_label = ctx
        .config()
        .stats
        .levene_steps
        .iter()
        .map(|t| t.to_string())
        .collect::<Vec<_>>()
        .join(",");
    ctx.write(
        "levene.parquet",
        &Table::new()
            .with(
                "convention",
                Column::Str(r.levene.iter().map(|l| l.0.to_string()).collect()),
            )
            .with(
                "center",
                Column::Str(r.levene.iter().map(|l| l.1.to_string()).collect()),
            )
            .with("steps", Column::Str(vec![steps_label; r.levene.len()]))
            .with(
                "W",
                Column::F64(r.levene.iter().map(|l| l.2.statistic).collect()),
            )
            .with(
                "p",
                Column::F64(r.levene.iter().map(|l| l.2.pvalue).collect()),
            ),
    )?;
    write_pca_tables(ctx, r)
}

fn write_pca_tables(ctx: &mut Ctx, r: &StabilityResult) -> Result<()> {
    let (mut variant, mut trial, mut bin, mut comp, mut score) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut pv, mut pi, mut pj, mut mse) = (vec![], vec![], vec![], vec![]);
    let (mut sv, mut sb, mut sd) = (vec![], vec![], vec![]);
    for o in &r.pca {
        let name = o.scores.variant.as_str().to_string();
        for (t, per_trial) in o.scores.scores.iter().enumerate() {
            for (c, series) in per_trial.iter().enumerate() {
                for (b, &s) in series.iter().enumerate() {
                    variant.push(name.clone());
                    trial.push(t as u16);
                    bin.push(b as u32);
                    comp.push(c as u8 + 1);
                    score.push(s);
                }
            }
        }
        for (&(i, j), &m) in r.pairs.iter().zip(&o.pair_mses) {
            pv.push(name.clone());
            pi.push(i as u16);
            pj.push(j as u16);
            mse.push(m);
        }
        for (b, &s) in o.pc1_sd.iter().enumerate() {
            sv.push(name.clone());
            sb.push(b as u32);
            sd.push(s);
        }
    }
    ctx.write(
        "pca.parquet",
        &Table::new()
            .with("variant", Column::Str(variant))
            .with("trial", Column::U16(trial))
            .with("bin", Column::U32(bin))
            .with("component", Column::U8(comp))
            .with("score", Column::F64(score)),
    )?;
    ctx.write(
        "pca_pairs.parquet",
        &Table::new()
            .with("variant", Column::Str(pv))
            .with("trial_i", Column::U16(pi))
            .with("trial_j", Column::U16(pj))
            .with("norm_mse", Column::F64(mse)),
    )?;
    ctx.write(
        "pca_pc1_sd.parquet",
        &Table::new()
            .with("variant", Column::Str(sv))
            .with("bin", Column::U32(sb))
            .with("pc1_sd", Column::F64(sd)),
    )
}
