//! Stage `nest_comparison` (Fig. 3, docs/model.md §8): the anisotropic connectivity simulated on Loihi
//! and in NEST, for 15 input locations of one network and for 15 networks at one location.
//!
//! | file | columns |
//! |---|---|
//! | `runs.parquet` | `case`, `run`, `simulator`, `binning`, `network_seed`, `patch_row`, `patch_col`, `bins`, `origin_ms`, `mean_rate`, `fano`, `marks` |
//! | `rates.parquet` | `case`, `run`, `simulator`, `binning`, `step`, `rate_per_step` |
//! | `group_rates.parquet` | `binning`, `simulator`, `group`, `group_row`, `group_col`, `rate_per_step`, `share` (KS run) |
//! | `ks.parquet` | `binning`, `convention`, `method`, `statistic_D`, `pvalue`, `n_groups` |
//! | `spikes_ks_run.parquet` | `simulator`, `step`, `neuron` (Loihi steps; NEST in the authors' bins) |
//! | `nest_spikes_ks_run.parquet` | `time_ms`, `neuron` (the raw NEST E spikes of the KS run) |
//! | `numbers.parquet` | see [`crate::numbers`]; the statistics are listed in [`stats`] |
//!
//! The runs and their statistics are `crate::analysis::nest_comparison`.

use anyhow::{Context, Result};
use serde_json::json;

use super::connectivity::read_network;
use super::{kind, save_figure};
use crate::analysis::nest_comparison::engine::{self, Engine};
use crate::analysis::nest_comparison::{run_all, stats, tables};
use crate::config::{Loaded, NestEngine, Net};
use crate::figures::fig3::Fig3;
use crate::pipeline::{Ctx, Stage, StageId};

pub struct NestComparisonStage;

fn connectivity() -> StageId {
    StageId::for_net(kind::CONNECTIVITY, Net::Anisotropic)
}

impl Stage for NestComparisonStage {
    fn id(&self) -> StageId {
        StageId::new(kind::NEST_COMPARISON)
    }
    fn expected_seconds(&self) -> f64 {
        8.0
    }
    fn version(&self) -> u32 {
        1
    }
    fn inputs(&self) -> Vec<StageId> {
        vec![connectivity()]
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let c = &cfg.config;
        let p = &c.protocol;
        // The engine and NEST's version are part of the key; the interpreter's path is not.
        let mut nest = serde_json::to_value(&c.nest)?;
        let fields = nest
            .as_object_mut()
            .expect("a struct serialises to an object");
        fields.remove("python");
        if c.nest.engine == NestEngine::NestSimulator {
            let version = engine::nest_version(&engine::nest_python(cfg))?;
            fields.insert("nest_version".into(), json!(version));
        }
        Ok(json!({
            "nest": nest,
            "seeds": { "nest_comparison": c.seeds.nest_comparison, "network_anisotropic": c.seeds.network_anisotropic },
            "network": { "generator": c.network.generator, "anisotropic": c.network.anisotropic },
            "loihi": c.loihi.anisotropic,
            "protocol": {
                "reset_steps": p.reset_steps, "input_step": p.input_step, "gens_per_neuron": p.gens_per_neuron,
                "input_weight_mant": p.input_weight_mant, "patch_size": p.patch_size, "patch": p.anisotropic,
            },
            "figures": { "width_px": c.figures.width_px, "height_px": c.figures.height_px },
        }))
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let conn = connectivity();
        let paper = read_network(ctx, &conn)?;
        let cfg = ctx.config().clone();
        let n_runs = 2 * cfg.nest.runs as u64;
        // The NEST engine's files live beside the artifacts while the stage runs, never in them.
        let work_dir = ctx.tmp_dir().join("nest-simulator");
        let engine = Engine::new(ctx.cfg, &work_dir)?;
        let bar = ctx.progress_bar(n_runs, "runs");
        let results = run_all(&cfg, &paper, &engine, || bar.inc(1));
        bar.finish_and_clear();
        if work_dir.exists() {
            std::fs::remove_dir_all(&work_dir)
                .with_context(|| format!("cannot remove {}", work_dir.display()))?;
        }
        let results = results?;
        if cfg.nest.engine == NestEngine::NestSimulator {
            let version = engine::nest_version(&engine::nest_python(ctx.cfg))?;
            ctx.note("NEST", version);
        }

        let summary = stats::summarise(&cfg, paper.n_exc, paper.exc_side, &results)?;
        for (file, table) in tables::all(&cfg, &results, &summary)? {
            ctx.write(file, &table)?;
        }
        ctx.write(crate::numbers::FILE, &summary.numbers.table())?;
        let fig = Fig3::new(&cfg, &results, &summary, paper.n_exc)?;
        save_figure(
            ctx,
            "fig3",
            (cfg.figures.width_px, cfg.figures.height_px),
            &fig,
        )?;
        for (key, stat) in [
            ("L rate", "rate_mean_locations_loihi"),
            ("N rate", "rate_mean_locations_nest"),
        ] {
            if let Some(v) = summary.numbers.get(stat, None, "") {
                ctx.note(key, format!("{v:.4}"));
            }
        }
        if let Some(p) = summary.numbers.get("ks_p", None, "paper") {
            ctx.note("KS p", format!("{p:.4}"));
        }
        Ok(())
    }
}
