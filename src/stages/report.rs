//! Stage `report`: REPORT.md and `summary.parquet` from the numbers of every analysis stage and
//! the table of the paper's values (`data/paper_values.toml`, compiled in: see [`super::paper`]).

use anyhow::Result;
use serde_json::json;

use super::artifact;
use super::paper::{PaperValues, SHIPPED};
use super::render::render;
use super::rows::{evaluate, Evaluated};
use super::summary::summary_table;
use crate::config::Loaded;
use crate::numbers::{Numbers, FILE as NUMBERS};
use crate::pipeline::{Ctx, Stage, StageId, StageKind};

pub struct ReportStage {
    /// Every stage whose numbers the report may show (the paper's run, no ensemble members).
    pub sources: Vec<StageId>,
    /// The ensemble stage, when `[ensemble] seeds > 0`.
    pub ensemble: Option<StageId>,
}

impl Stage for ReportStage {
    fn id(&self) -> StageId {
        StageId::new(StageKind::Report)
    }
    fn version(&self) -> u32 {
        4
    }
    fn inputs(&self) -> Vec<StageId> {
        self.sources.iter().copied().chain(self.ensemble).collect()
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        Ok(json!({
            "paper_values_blake3": blake3::hash(SHIPPED.as_bytes()).to_hex().to_string(),
            "report_path": cfg.config.paths.report_path,
            "figures_dir": cfg.config.paths.figures_dir,
            // REPORT.md says where each artifact lives.
            "cache_dir": artifact::cache_dir(cfg),
            "ensemble_seeds": cfg.config.ensemble.seeds,
            "ensemble_first": cfg.config.seeds.ensemble_first,
            "convention": cfg.config.stats.convention,
            "generator": cfg.config.network.generator,
            "nest_runs": cfg.config.nest.runs,
            "trials": cfg.config.protocol.trials,
            "readout_bins": [cfg.config.readout.n_bins, cfg.config.readout.bin_steps],
        }))
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let paper = PaperValues::shipped()?;
        let mut sources: Vec<(StageId, Numbers)> = Vec::new();
        for id in &self.sources {
            let n = if ctx.has_file(id, NUMBERS) {
                Numbers::from_table(&ctx.read(id, NUMBERS)?)?
            } else {
                Numbers::new()
            };
            sources.push((*id, n));
        }
        let ensemble = match self.ensemble {
            Some(id) => Some((
                ctx.read(&id, "ensemble_summary.parquet")?,
                Numbers::from_table(&ctx.read(&id, "ensemble.parquet")?)?,
            )),
            None => None,
        };
        let ens = ensemble.as_ref().map(|(t, n)| (t, n));
        let rows: Vec<Evaluated> = paper
            .rows
            .iter()
            .map(|row| evaluate(row, &sources, ens, ctx.config()))
            .collect::<Result<_>>()?;
        let md = render(
            &paper,
            &rows,
            &sources,
            ens.map(|(_, n)| n),
            ctx.config(),
            &artifact::cache_dir(ctx.cfg),
        );
        ctx.write_bytes("REPORT.md", md.as_bytes())?;
        let report_path = ctx.config().paths.report_path.clone();
        ctx.publish("REPORT.md", &report_path);
        ctx.write("summary.parquet", &summary_table(&rows))?;
        let computed = rows.iter().filter(|r| r.ours.is_some()).count();
        ctx.note("rows", format!("{computed} of {} computed", rows.len()));
        Ok(())
    }
}
