//! Stage `report`: REPORT.md and `summary.parquet` from the numbers of every analysis stage and
//! the table of the paper's values (`data/paper_values.toml`, compiled in: see
//! [`crate::report::paper`]). Here the stage instances become the report's plain [`Source`]s and
//! the cache layout becomes the paths REPORT.md prints.

use std::path::{Path, PathBuf};

use anyhow::Result;
use serde_json::json;

use super::kind;
use crate::config::{Loaded, Net};
use crate::numbers::{Numbers, FILE as NUMBERS};
use crate::pipeline::cache::Cache;
use crate::pipeline::{Ctx, Stage, StageId};
use crate::report::paper::{PaperValues, SHIPPED};
use crate::report::render::render;
use crate::report::rows::{evaluate, Evaluated};
use crate::report::source::{Locations, Source};
use crate::report::summary::summary_table;

pub struct ReportStage {
    /// Every stage whose numbers the report may show (the paper's run, no ensemble members).
    pub sources: Vec<StageId>,
    /// The ensemble stage, when `[ensemble] seeds > 0`.
    pub ensemble: Option<StageId>,
}

impl Stage for ReportStage {
    fn id(&self) -> StageId {
        StageId::new(kind::REPORT)
    }
    fn version(&self) -> u32 {
        // 5: the timings table moved to TIMINGS.md (timings stage); REPORT.md links to it.
        5
    }
    fn inputs(&self) -> Vec<StageId> {
        self.sources.iter().copied().chain(self.ensemble).collect()
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        Ok(json!({
            "paper_values_blake3": blake3::hash(SHIPPED.as_bytes()).to_hex().to_string(),
            "report_path": cfg.config.paths.report_path,
            "timings_path": cfg.config.paths.timings_path,
            "figures_dir": cfg.config.paths.figures_dir,
            // REPORT.md says where each artifact lives.
            "cache_dir": cache_dir(cfg),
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
        let mut sources: Vec<(Source, Numbers)> = Vec::new();
        for id in &self.sources {
            let n = if ctx.has_file(id, NUMBERS) {
                Numbers::from_table(&ctx.read(id, NUMBERS)?)?
            } else {
                Numbers::new()
            };
            sources.push((source(id), n));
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
            &locations(&cache_dir(ctx.cfg)),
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

/// The report's name for a paper-run instance.
fn source(id: &StageId) -> Source {
    Source {
        kind: id.kind.as_str().to_string(),
        net: id.net,
        name: id.to_string(),
    }
}

/// Where the reading guide points, in the cache as the config spells it.
fn locations(cache_dir: &Path) -> Locations {
    let cache = Cache::new(cache_dir.to_path_buf());
    let example = StageId::for_net(kind::STABILITY, Net::Anisotropic);
    let ensemble = source(&StageId::new(kind::ENSEMBLE));
    Locations {
        example: source(&example).file(NUMBERS),
        example_path: cache
            .artifact_dir(&example, "<key>")
            .join(NUMBERS)
            .display()
            .to_string(),
        example_latest: cache.latest_path(&example).display().to_string(),
        ensemble_summary: ensemble.file("ensemble_summary.parquet"),
        ensemble_per_seed: ensemble.file("ensemble.parquet"),
    }
}

/// The cache directory as the config spells it: relative to the config file's directory
/// (`data/cache` by default), or absolute when `paths.data_dir` is.
fn cache_dir(cfg: &Loaded) -> PathBuf {
    let dir = cfg.cache_dir();
    match dir.strip_prefix(&cfg.base_dir) {
        Ok(rel) => rel.to_path_buf(),
        Err(_) => dir,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_paths() {
        let at = locations(Path::new("data/cache"));
        assert_eq!(at.example, "stability[anisotropic] numbers.parquet");
        assert_eq!(
            at.example_path,
            "data/cache/stability-anisotropic/<key>/numbers.parquet"
        );
        assert_eq!(
            at.example_latest,
            "data/cache/.latest/stability-anisotropic/base.json"
        );
        assert_eq!(at.ensemble_summary, "ensemble ensemble_summary.parquet");
    }

    #[test]
    fn a_source_is_named_as_the_report_would_name_it() {
        // The report names a missing number's instance itself (`Source::new`): the same name.
        for k in crate::report::source::NUMBER_STAGES {
            let kind = kind::ALL.into_iter().find(|x| x.as_str() == k).unwrap();
            for net in [None, Some(Net::Anisotropic), Some(Net::Random)] {
                let id = StageId {
                    net,
                    ..StageId::new(kind)
                };
                assert_eq!(source(&id), Source::new(k, net));
            }
        }
    }
}
