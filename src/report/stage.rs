//! Stage `report`: REPORT.md and `summary.parquet` from the numbers of every analysis stage and
//! the table of the paper's values in `data/paper_values.toml`.

use std::collections::BTreeMap;

use anyhow::{Context, Result};
use serde_json::json;

use super::paper::{PaperValues, Row};
use super::render::render;
use super::verdict::{verdict, Verdict};
use crate::config::{Loaded, Net};
use crate::numbers::{Numbers, FILE as NUMBERS};
use crate::pipeline::manifest::hash_file;
use crate::pipeline::{Ctx, Stage, StageId, StageKind};
use crate::table::{Column, Table};

pub const PAPER_VALUES: &str = "data/paper_values.toml";

pub struct ReportStage {
    /// Every stage whose numbers the report may show (the paper's run, no ensemble members).
    pub sources: Vec<StageId>,
    /// The ensemble stage, when `[ensemble] seeds > 0`.
    pub ensemble: Option<StageId>,
}

/// One evaluated row of the report.
#[derive(Clone, Debug)]
pub struct Evaluated {
    pub row: Row,
    pub ours: Option<f64>,
    pub ensemble: Option<EnsembleCell>,
    pub verdict: Option<Verdict>,
}

#[derive(Clone, Debug)]
pub struct EnsembleCell {
    pub n: u32,
    pub mean: f64,
    pub sd: f64,
    pub ci95: (f64, f64),
    /// The finite per-seed values, sorted (p-value rows show their median and range).
    pub values: Vec<f64>,
}

impl Stage for ReportStage {
    fn id(&self) -> StageId {
        StageId::new(StageKind::Report)
    }
    fn version(&self) -> u32 {
        3
    }
    fn inputs(&self) -> Vec<StageId> {
        self.sources.iter().copied().chain(self.ensemble).collect()
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let path = cfg.resolve(PAPER_VALUES);
        let (hash, _) =
            hash_file(&path).with_context(|| format!("the report needs {}", path.display()))?;
        Ok(json!({
            "paper_values_blake3": hash,
            "report_path": cfg.config.paths.report_path,
            "figures_dir": cfg.config.paths.figures_dir,
            "ensemble_seeds": cfg.config.ensemble.seeds,
            "convention": cfg.config.stats.convention,
        }))
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let paper = PaperValues::load(&ctx.cfg.resolve(PAPER_VALUES))?;
        let mut numbers: BTreeMap<StageKind, Numbers> = BTreeMap::new();
        for id in &self.sources {
            if ctx.has_file(id, NUMBERS) {
                let n = Numbers::from_table(&ctx.read(id, NUMBERS)?)?;
                numbers.entry(id.kind).or_default().rows.extend(n.rows);
            }
        }
        let ensemble = match self.ensemble {
            Some(id) => Some((
                ctx.read(&id, "ensemble_summary.parquet")?,
                Numbers::from_table(&ctx.read(&id, "ensemble.parquet")?)?,
            )),
            None => None,
        };
        let rows: Vec<Evaluated> = paper
            .rows
            .iter()
            .map(|row| {
                let net = (!row.network.is_empty())
                    .then(|| Net::parse(&row.network))
                    .flatten();
                let ours = numbers
                    .get(&row.stage_kind())
                    .and_then(|n| n.get(&row.statistic, net, &row.convention));
                let ens = ensemble
                    .as_ref()
                    .and_then(|(t, per_seed)| ensemble_cell(t, per_seed, row).ok().flatten());
                let v = ours
                    .map(|x| verdict(&row.printed_value(), x, row.tol, row.scale(), row.reference));
                Evaluated {
                    row: row.clone(),
                    ours,
                    ensemble: ens,
                    verdict: v,
                }
            })
            .collect();
        let timings = numbers
            .get(&StageKind::Timings)
            .cloned()
            .unwrap_or_default();
        let per_seed = ensemble.map(|(_, n)| n);
        let md = render(&paper, &rows, &timings, ctx.config(), per_seed.as_ref());
        ctx.write_bytes("REPORT.md", md.as_bytes())?;
        let report_path = ctx.config().paths.report_path.clone();
        ctx.publish("REPORT.md", &report_path);
        ctx.write("summary.parquet", &summary_table(&rows))?;
        let computed = rows.iter().filter(|r| r.ours.is_some()).count();
        ctx.note("rows", format!("{computed} of {} computed", rows.len()));
        Ok(())
    }
}

fn ensemble_cell(t: &Table, per_seed: &Numbers, row: &Row) -> Result<Option<EnsembleCell>> {
    let (s, n, c) = (
        t.strs("statistic")?,
        t.strs("network")?,
        t.strs("convention")?,
    );
    let Some(i) = (0..s.len())
        .find(|&i| s[i] == row.statistic && n[i] == row.network && c[i] == row.convention)
    else {
        return Ok(None);
    };
    let f = |name: &str| -> Result<f64> {
        match t.column(name)? {
            Column::F64(v) => Ok(v[i]),
            _ => anyhow::bail!("ensemble_summary: `{name}` must be double"),
        }
    };
    let mut values: Vec<f64> = per_seed
        .rows
        .iter()
        .filter(|r| {
            r.statistic == row.statistic
                && r.network == row.network
                && r.convention == row.convention
        })
        .map(|r| r.value)
        .filter(|v| v.is_finite())
        .collect();
    values.sort_by(f64::total_cmp);
    Ok(Some(EnsembleCell {
        n: t.u32s("n")?[i],
        mean: f("mean")?,
        sd: f("sd")?,
        ci95: (f("ci95_low")?, f("ci95_high")?),
        values,
    }))
}

fn summary_table(rows: &[Evaluated]) -> Table {
    let opt = |f: &dyn Fn(&Evaluated) -> Option<f64>| Column::OptF64(rows.iter().map(f).collect());
    Table::new()
        .with(
            "section",
            Column::Str(rows.iter().map(|r| r.row.section.clone()).collect()),
        )
        .with(
            "quantity",
            Column::Str(rows.iter().map(|r| r.row.label.clone()).collect()),
        )
        .with(
            "network",
            Column::Str(rows.iter().map(|r| r.row.network.clone()).collect()),
        )
        .with(
            "source",
            Column::Str(rows.iter().map(|r| r.row.source.clone()).collect()),
        )
        .with(
            "statistic",
            Column::Str(rows.iter().map(|r| r.row.statistic.clone()).collect()),
        )
        .with(
            "convention",
            Column::Str(rows.iter().map(|r| r.row.convention.clone()).collect()),
        )
        .with(
            "paper_printed",
            Column::Str(rows.iter().map(|r| r.row.printed.clone()).collect()),
        )
        .with(
            "paper_value",
            Column::F64(rows.iter().map(|r| r.row.printed_value().value()).collect()),
        )
        .with("ours", opt(&|r| r.ours))
        .with(
            "ensemble_mean",
            opt(&|r| r.ensemble.as_ref().map(|e| e.mean)),
        )
        .with("ensemble_sd", opt(&|r| r.ensemble.as_ref().map(|e| e.sd)))
        .with(
            "ensemble_ci95_low",
            opt(&|r| r.ensemble.as_ref().map(|e| e.ci95.0)),
        )
        .with(
            "ensemble_ci95_high",
            opt(&|r| r.ensemble.as_ref().map(|e| e.ci95.1)),
        )
        .with(
            "verdict",
            Column::Str(
                rows.iter()
                    .map(|r| {
                        r.verdict
                            .map_or("not yet computed", |v| v.label())
                            .to_string()
                    })
                    .collect(),
            ),
        )
}
