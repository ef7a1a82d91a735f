//! Stage `sweep[NAME]`: every chain of one sweep in one long table, its summary per point, the
//! figure and the sweep's section of SWEEPS.md.
//!
//! | file | what |
//! |---|---|
//! | `sweep.parquet` | one row per (point, seed, network, metric, convention): `point: u32`, one column per axis (named by its dotted key), `seed: u64`, `network`, `metric`, `convention: str`, `value: f64` (as measured: silent chains keep their values here), `silent: bool` (the chain's state by the silence rule) |
//! | `sweep_summary.parquet` | one row per (point, network, metric, convention): `n`, `mean`, `sd`, 95 % CI over the seeds that enter, `silent_seeds`, `interpolating_seeds`, and per comparison family F (`vs_default`, `vs_random`, `vs_reservoir`, `trend`): `F_test`, `F_p`, `F_q`, `F_min_p`, `F_effect`, `F_effect_ci95_low`, `F_effect_ci95_high` |
//! | `sweep_NAME.png/.svg` | one panel per metric: mean ± 95 % CI against the axis, seeds as dots, the random control as a band, silent points marked |
//! | `section.md` | the sweep's section of SWEEPS.md: a table and one sentence per metric by a stated rule |
//! | `findings.json` | the sweep's blocks of FINDINGS.md, one per question it answers ([`crate::analysis::findings`]) |

mod locations;
mod locations_readout;

use anyhow::{Context, Result};
use locations::run_locations;
use locations_readout::run_locations_readout;
use serde_json::json;

use super::readout::lstsq_fits;
use super::spikes::spikes_from_table;
use super::stability::NUMBERS_WITHOUT_INPUT;
use super::{kind, save_figure};
use crate::analysis::activity::activity;
use crate::analysis::findings::{sweep_findings, Block, Studies};
use crate::analysis::sweep::compare::Comparison;
use crate::analysis::sweep::{
    activity_values, drive_values, interpolation_values, metric_values, section, summarise_points,
    DriveSource, MetricRow, SummaryRow, FAMILIES, SILENT,
};
use crate::config::{ChainStage, Loaded, LocationLayout, Net, Sweep};
use crate::figures::sweep::SweepFigure;
use crate::numbers::{Numbers, FILE as NUMBERS};
use crate::pipeline::{Ctx, Stage, StageId, VariantName};
use crate::table::{Column, Table};

/// One chain stage the sweep reads: which point and seed it belongs to.
#[derive(Clone, Debug)]
pub struct SweepMember {
    pub point: usize,
    pub seed: u64,
    pub id: StageId,
}

/// The sweep's part of FINDINGS.md: its blocks, one per question it answers.
pub const FINDINGS: &str = "findings.json";

/// Reads a sweep's `findings.json`.
pub fn findings_from_json(bytes: &[u8]) -> Result<Vec<Block>> {
    serde_json::from_slice(bytes).context("findings.json: not the blocks a sweep stage writes")
}

/// The E neurons of one network at one point, and which of them are the input patch's.
#[derive(Clone, Debug)]
pub struct ChainShape {
    pub point: usize,
    pub net: Net,
    pub neurons: u32,
    pub input: Vec<u32>,
}

pub struct SweepStage {
    pub sweep: Sweep,
    pub members: Vec<SweepMember>,
    /// The `drive` and `connectivity` stage of every (point, seed, network), whatever the
    /// chains' `stages`: the drive metrics of every point.
    pub drives: Vec<SweepMember>,
    /// The spikes stage of every (point, seed, network) when the chains run that far (for the
    /// silence rule, and the locations study); empty otherwise.
    pub spikes: Vec<SweepMember>,
    /// The E neurons and input patch of every (point, network) of `spikes`.
    pub shapes: Vec<ChainShape>,
    /// `study = "locations"`: where each point puts the input patch ([`locations`]).
    pub layouts: Vec<LocationLayout>,
    /// `readout_locations` of a locations study: what its read-out reads besides the spikes.
    pub readout: Option<LocationsReadout>,
}

/// The inputs of a read-out over several input locations ([`locations_readout`]).
#[derive(Clone, Debug)]
pub struct LocationsReadout {
    /// The stage of the target trajectories.
    pub trajectories: StageId,
    /// Pool neurons of each layout's network, in layout order.
    pub pool_neurons: Vec<u32>,
}

impl Stage for SweepStage {
    fn id(&self) -> StageId {
        StageId::new(kind::SWEEP).in_variant(VariantName::new(&self.sweep.name))
    }
    fn version(&self) -> u32 {
        // 2: the common-basis PCA metrics (pca_nmse_common, pca_sigma_common); 3: SWEEPS.md
        // names points by the axes that vary; 4: the figure's x ticks are the points; 5: pool
        // read-outs against the reservoir read-out (`…_vs_reservoir`, rule 4); 6: two-sided
        // paired and unpaired tests with q-values, the silence rule, interpolating read-outs,
        // the stability measures without the input patch, FINDINGS.md's part; 7: the default point
        // of a size sweep (side 60), the seeds of every claim, identical samples outside the family;
        // 8: "1 point" in a sentence; 9: the drive of every chain (drive metrics, never tested).
        9
    }
    fn inputs(&self) -> Vec<StageId> {
        // A sweep whose `stages` hold the connectivity has it among the members too.
        let mut seen = std::collections::BTreeSet::new();
        self.members
            .iter()
            .chain(&self.drives)
            .chain(&self.spikes)
            .map(|m| m.id)
            .chain(self.readout.as_ref().map(|r| r.trajectories))
            .filter(|id| seen.insert(*id))
            .collect()
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let s = &self.sweep;
        let c = &cfg.config;
        let mut slice = json!({
            "name": s.name,
            "axes": s.axes.iter().map(|(k, v)| json!({"key": k, "values": v})).collect::<Vec<_>>(),
            "points": s.points.len(),
            "default_point": s.default_point,
            "seeds": s.seeds(c),
            "generator": s.def.generator,
            "networks": s.def.networks,
            "stages": s.def.stages,
            // The statistics of every study (analysis::sweep::compare) and the silence rule.
            "statistics": {
                "paired": "wilcoxon_two_sided_auto", "unpaired": "mannwhitneyu_two_sided_auto",
                "effect_ci": "paired_t_or_welch_95", "q": "benjamini_hochberg_per_sweep",
                "level": crate::analysis::sweep::compare::LEVEL,
            },
            "silent_below_spikes_per_neuron_trial": c.stats.silent_below_spikes_per_neuron_trial,
            "shapes": self.shapes.iter().map(|x| json!({
                "point": x.point, "network": x.net, "neurons": x.neurons, "input": x.input,
            })).collect::<Vec<_>>(),
            "trials": c.protocol.trials,
            "figures": { "width_px": c.figures.width_px, "height_px": c.figures.height_px },
            "figures_dir": c.paths.figures_dir,
        });
        // Only a study adds keys, so the other sweeps' keys stay what they were.
        if let Some(study) = s.def.study {
            slice["study"] = json!({
                "kind": study,
                // The dissimilarity measure (analysis::locations): ‖A − B‖² / (‖A‖² + ‖B‖²).
                "measure": "normalised_squared_distance",
                "layouts": self.layouts.iter().map(|l| json!({
                    "network": l.net, "side": l.side, "patch_size": l.patch_size, "corners": l.corners,
                })).collect::<Vec<_>>(),
                "bin_steps": c.stats.pca_bin_steps,
                "trials": c.protocol.trials,
                "record_steps": c.protocol.record_steps,
            });
            // Only a read-out over locations adds its keys, so studies without one keep theirs.
            if let Some(r) = &self.readout {
                let o = &c.readout;
                slice["study"]["readout"] = json!({
                    "locations": s.def.readout_locations,
                    "references": self.layouts.iter().map(|l| l.reference).collect::<Vec<_>>(),
                    "pool_neurons": r.pool_neurons,
                    "sets": ["far", "adjacent"],
                    "bin_steps": o.bin_steps, "n_bins": o.n_bins, "test_trial": o.test_trial,
                    "generalisation_train_trials": o.generalisation_train_trials,
                    "lstsq_rcond": o.lstsq_rcond,
                    "elastic_net_alpha": o.elastic_net_alpha, "elastic_net_l1_wt": o.elastic_net_l1_wt,
                    "elastic_net_maxiter": o.elastic_net_maxiter,
                    "elastic_net_cnvrg_tol": o.elastic_net_cnvrg_tol,
                    "elastic_net_zero_tol": o.elastic_net_zero_tol,
                });
            }
        }
        Ok(slice)
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let mut rows = Vec::new();
        for m in &self.members {
            let stage = kind::chain_stage(m.id.kind)
                .with_context(|| format!("internal: sweep member {} is not a chain stage", m.id))?;
            let net =
                m.id.net
                    .context("internal: a sweep member without a network")?;
            // The studies' stability measures leave the input patch out.
            let file = if stage == ChainStage::Stability {
                NUMBERS_WITHOUT_INPUT
            } else {
                NUMBERS
            };
            let numbers = Numbers::from_table(&ctx.read(&m.id, file)?)?;
            rows.extend(metric_values(&numbers, stage, m.point, m.seed));
            if stage == ChainStage::Readout {
                let fits = ctx.read(&m.id, "fits.parquet")?;
                let fits = lstsq_fits(&fits).with_context(|| format!("{}: fits.parquet", m.id))?;
                rows.extend(interpolation_values(&fits.as_fits(), m.point, m.seed, net));
            }
        }
        for m in &self.drives {
            let net = m.id.net.context("internal: a drive without a network")?;
            let numbers = Numbers::from_table(&ctx.read(&m.id, NUMBERS)?)?;
            let source = if m.id.kind == kind::CONNECTIVITY {
                DriveSource::Connectivity
            } else {
                DriveSource::Drive
            };
            rows.extend(drive_values(&numbers, source, m.point, m.seed, net));
        }
        let floor = ctx.config().stats.silent_below_spikes_per_neuron_trial;
        let trials = ctx.config().protocol.trials as usize;
        for m in &self.spikes {
            let net = m.id.net.context("internal: spikes without a network")?;
            let shape = self
                .shapes
                .iter()
                .find(|x| x.point == m.point && x.net == net)
                .with_context(|| format!("internal: no shape of {}", m.id))?;
            let spikes = spikes_from_table(&ctx.read(&m.id, "spikes_exc.parquet")?)?;
            let a = activity(&spikes, trials, shape.neurons as usize, &shape.input)
                .with_context(|| format!("{}: spikes_exc.parquet", m.id))?;
            rows.extend(activity_values(&a, floor, m.point, m.seed, net));
        }
        rows.sort_by_key(|r| r.sort_key());
        ctx.write("sweep.parquet", &self.long_table(&rows))?;
        let summary = summarise_points(&rows, self.sweep.default_point);
        ctx.write("sweep_summary.parquet", &self.summary_table(&summary))?;
        let fig = SweepFigure::new(&self.sweep, &summary);
        let f = &ctx.config().figures;
        let size = (f.width_px * 2, f.height_px * 2);
        save_figure(ctx, &format!("sweep_{}", self.sweep.name), size, &fig)?;
        let mut section = section(&self.sweep, &ctx.config().seeds, &summary);
        let mut studies = Studies::default();
        if self.sweep.def.study.is_some() {
            let (text, locations) =
                run_locations(ctx, &self.sweep, &self.spikes, &self.shapes, &self.layouts)?;
            section.push_str(&text);
            studies.locations = locations;
            if let Some(r) = &self.readout {
                let (text, readout) = run_locations_readout(
                    ctx,
                    &self.sweep,
                    &self.spikes,
                    &self.shapes,
                    &self.layouts,
                    r,
                )?;
                section.push_str(&text);
                studies.readout = readout;
            }
        }
        ctx.write_bytes("section.md", section.as_bytes())?;
        let blocks = sweep_findings(&self.sweep, &summary, &studies);
        ctx.write_bytes(FINDINGS, &serde_json::to_vec_pretty(&blocks)?)?;
        ctx.note("chains", self.chains());
        ctx.note("rows", rows.len());
        Ok(())
    }
}

impl SweepStage {
    fn chains(&self) -> usize {
        let mut c: Vec<(usize, u64, Option<Net>)> = self
            .members
            .iter()
            .map(|m| (m.point, m.seed, m.id.net))
            .collect();
        c.sort();
        c.dedup();
        c.len()
    }

    /// The axis columns of a table whose rows belong to `points`.
    fn axis_columns(&self, points: &[usize], mut t: Table) -> Table {
        for (a, (key, values)) in self.sweep.axes.iter().enumerate() {
            let at = |p: usize| &self.sweep.points[p].values[a].1;
            let col = if values.iter().all(|v| v.is_integer()) {
                Column::I64(
                    points
                        .iter()
                        .map(|&p| at(p).as_integer().unwrap_or(0))
                        .collect(),
                )
            } else if values.iter().all(|v| v.is_integer() || v.is_float()) {
                Column::F64(
                    points
                        .iter()
                        .map(|&p| {
                            let v = at(p);
                            v.as_float()
                                .or(v.as_integer().map(|i| i as f64))
                                .unwrap_or(f64::NAN)
                        })
                        .collect(),
                )
            } else {
                Column::Str(
                    points
                        .iter()
                        .map(|&p| crate::config::sweeps::show(at(p)))
                        .collect(),
                )
            };
            t = t.with(key, col);
        }
        t
    }

    /// The key columns both tables start with: `point`, the axes, `seed` (long table only),
    /// `network`, `metric`, `convention`.
    fn key_columns(&self, keys: &[RowKey<'_>]) -> Table {
        let points: Vec<usize> = keys.iter().map(|k| k.point).collect();
        let t = Table::new().with(
            "point",
            Column::U32(points.iter().map(|&p| p as u32).collect()),
        );
        let mut t = self.axis_columns(&points, t);
        if keys.iter().all(|k| k.seed.is_some()) {
            t = t.with(
                "seed",
                Column::U64(keys.iter().filter_map(|k| k.seed).collect()),
            );
        }
        let strs = |f: &dyn for<'k> Fn(&'k RowKey<'_>) -> &'k str| {
            Column::Str(keys.iter().map(|k| f(k).to_string()).collect())
        };
        t.with("network", strs(&|k| k.network.as_str()))
            .with("metric", strs(&|k| k.metric))
            .with("convention", strs(&|k| k.convention))
    }

    fn long_table(&self, rows: &[MetricRow]) -> Table {
        let keys: Vec<_> = rows
            .iter()
            .map(|r| RowKey {
                point: r.point,
                seed: Some(r.seed),
                network: r.network,
                metric: r.metric,
                convention: &r.convention,
            })
            .collect();
        let silent: std::collections::BTreeSet<(usize, u64, Net)> = rows
            .iter()
            .filter(|r| r.metric == SILENT && r.value == 1.0)
            .map(|r| (r.point, r.seed, r.network))
            .collect();
        self.key_columns(&keys)
            .with("value", Column::F64(rows.iter().map(|r| r.value).collect()))
            .with(
                "silent",
                Column::Bool(
                    rows.iter()
                        .map(|r| silent.contains(&(r.point, r.seed, r.network)))
                        .collect(),
                ),
            )
    }

    fn summary_table(&self, rows: &[SummaryRow]) -> Table {
        let keys: Vec<_> = rows
            .iter()
            .map(|r| RowKey {
                point: r.point,
                seed: None,
                network: r.network,
                metric: r.metric,
                convention: &r.convention,
            })
            .collect();
        let f = |g: &dyn Fn(&SummaryRow) -> f64| Column::F64(rows.iter().map(g).collect());
        let u = |g: &dyn Fn(&SummaryRow) -> usize| {
            Column::U32(rows.iter().map(|r| g(r) as u32).collect())
        };
        let mut t = self
            .key_columns(&keys)
            .with("n", u(&|r| r.stats.n))
            .with("mean", f(&|r| r.stats.mean))
            .with("sd", f(&|r| r.stats.sd))
            .with("ci95_low", f(&|r| r.stats.ci95.0))
            .with("ci95_high", f(&|r| r.stats.ci95.1))
            .with("silent_seeds", u(&|r| r.silent_seeds))
            .with("interpolating_seeds", u(&|r| r.interpolating_seeds));
        for family in FAMILIES {
            let cs: Vec<Option<&Comparison>> = rows.iter().map(|r| r.family(family)).collect();
            t = with_comparisons(t, family, &cs);
        }
        t
    }
}

/// The numeric columns of a comparison family after its `F_test`: each column's suffix and value.
pub(crate) const COMPARISON_COLUMNS: [(&str, fn(&Comparison) -> f64); 6] = [
    ("p", |c| c.p),
    ("q", |c| c.q),
    ("min_p", |c| c.min_p),
    ("effect", |c| c.effect),
    ("effect_ci95_low", |c| c.ci95.0),
    ("effect_ci95_high", |c| c.ci95.1),
];

/// `t` with the seven columns of one comparison family (`F_test`, then [`COMPARISON_COLUMNS`]),
/// `cs` per row (`None`: the family does not apply there: an empty test and NaN).
fn with_comparisons(mut t: Table, family: &str, cs: &[Option<&Comparison>]) -> Table {
    t = t.with(
        &format!("{family}_test"),
        Column::Str(
            cs.iter()
                .map(|c| c.map_or("", |c| c.test.as_str()).to_string())
                .collect(),
        ),
    );
    for (suffix, value) in COMPARISON_COLUMNS {
        let column = cs.iter().map(|c| c.map_or(f64::NAN, value)).collect();
        t = t.with(&format!("{family}_{suffix}"), Column::F64(column));
    }
    t
}

/// What identifies a row of the long and the summary table (`seed` is `None` in the summary).
struct RowKey<'a> {
    point: usize,
    seed: Option<u64>,
    network: Net,
    metric: &'a str,
    convention: &'a str,
}
