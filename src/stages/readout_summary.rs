//! Stage `readout_summary`: the between-network read-out tests and Figures 6 and S1, from the
//! `readout[anisotropic]` and `readout[random]` artifacts.
//!
//! Numbers (`numbers.parquet`, network empty): for every task × read-out cell, Student's t-test
//! of the random network's 21 NRMSEs against the anisotropic network's
//! (`ttest_t_<task>_<readout>_random_vs_anisotropic`, `ttest_p_…`), as the authors' notebook
//! printed them (docs/model.md §6.4; not in the paper).
//!
//! Figures: `fig6` (A: NRMSE bars; B, C: trajectory 0 — `hide` — in the generalisation task on
//! the anisotropic pool, the example the paper shows) and `figS1` (x of trajectory 0 in all
//! eight cells).

use anyhow::{bail, Context, Result};
use serde_json::json;

use super::kind;
use crate::analysis::readout::fit::{Readout, Task};
use crate::analysis::readout::tables::{nrmse_of, predictions_from_table, PredictionRow};
use crate::config::{Loaded, Net};
use crate::figures::fig6::{Bar, Fig6, Series, NET_COLOURS};
use crate::figures::fig_s1::{FigS1, Panel};
use crate::numbers::{self, Numbers};
use crate::pipeline::{Ctx, Stage, StageId};
use crate::stats::ttest::ttest_ind;
use crate::stats::Alternative;

pub struct ReadoutSummaryStage;

/// The example of Fig. 6B/C and S1: the first trajectory (`hide`), and for Fig. 6B/C the
/// generalisation task on the anisotropic pool.
const EXAMPLE_TRAJECTORY: u32 = 0;
const EXAMPLE_NET: Net = Net::Anisotropic;
const EXAMPLE_TASK: Task = Task::Generalisation;
const EXAMPLE_READOUT: Readout = Readout::Pool;

fn readout_id(net: Net) -> StageId {
    StageId::for_net(kind::READOUT, net)
}

fn net_index(net: Net) -> usize {
    Net::ALL
        .iter()
        .position(|&n| n == net)
        .expect("a network of Net::ALL")
}

/// The x, y, z series of one (task, read-out, trajectory) of a network's predictions.
fn series(
    rows: &[PredictionRow],
    task: Task,
    readout: Readout,
    trajectory: u32,
) -> Result<[Series; 3]> {
    let pick = |dim: &str| {
        let mut sel: Vec<&PredictionRow> = rows
            .iter()
            .filter(|r| {
                r.task == task.as_str()
                    && r.readout == readout.as_str()
                    && r.trajectory == trajectory
                    && r.dim == dim
            })
            .collect();
        sel.sort_by_key(|r| r.bin);
        if sel.is_empty() {
            bail!(
                "predictions have no rows for {} / {} / trajectory {trajectory} / {dim}",
                task.as_str(),
                readout.as_str()
            );
        }
        Ok(Series {
            target: sel.iter().map(|r| r.target_m).collect(),
            prediction: sel.iter().map(|r| r.prediction_m).collect(),
            smoothed: sel.iter().map(|r| r.smoothed_m).collect(),
        })
    };
    Ok([pick("x")?, pick("y")?, pick("z")?])
}

impl Stage for ReadoutSummaryStage {
    fn id(&self) -> StageId {
        StageId::new(kind::READOUT_SUMMARY)
    }
    fn version(&self) -> u32 {
        1
    }
    fn inputs(&self) -> Vec<StageId> {
        Net::ALL.into_iter().map(readout_id).collect()
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let c = &cfg.config;
        Ok(json!({
            "figures": { "width_px": c.figures.width_px, "height_px": c.figures.height_px },
            "paths": { "figures_dir": c.paths.figures_dir },
        }))
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let mut nrmse = Vec::new();
        let mut predictions = Vec::new();
        for net in Net::ALL {
            nrmse.push(ctx.read(&readout_id(net), "nrmse.parquet")?);
            predictions.push(predictions_from_table(
                &ctx.read(&readout_id(net), "predictions.parquet")?,
            )?);
        }
        let mut numbers = Numbers::new();
        let mut bars = Vec::new();
        let mut panels = Vec::new();
        for (ti, task) in Task::ALL.into_iter().enumerate() {
            for (ri, readout) in Readout::ALL.into_iter().enumerate() {
                let per_net: Vec<Vec<f64>> = nrmse
                    .iter()
                    .map(|t| nrmse_of(t, task.as_str(), readout.as_str()))
                    .collect::<Result<_>>()?;
                let cell = format!("{}_{}", task.as_str(), readout.as_str());
                let t = ttest_ind(
                    &per_net[net_index(Net::Random)],
                    &per_net[net_index(Net::Anisotropic)],
                    true,
                    Alternative::TwoSided,
                );
                numbers.push(
                    &format!("ttest_t_{cell}_random_vs_anisotropic"),
                    None,
                    "",
                    t.statistic,
                );
                numbers.push(
                    &format!("ttest_p_{cell}_random_vs_anisotropic"),
                    None,
                    "",
                    t.pvalue,
                );
                for (ni, values) in per_net.iter().enumerate() {
                    let n = values.len() as f64;
                    let mean = values.iter().sum::<f64>() / n;
                    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
                    bars.push(Bar {
                        task: ti,
                        network: ni,
                        readout: ri,
                        mean,
                        sd,
                    });
                    let [x, _, _] = series(&predictions[ni], task, readout, EXAMPLE_TRAJECTORY)?;
                    let nrmse_x = values[EXAMPLE_TRAJECTORY as usize * 3];
                    panels.push(Panel {
                        task: ti,
                        network: ni,
                        readout: ri,
                        x,
                        nrmse: nrmse_x,
                    });
                }
            }
        }
        ctx.write(numbers::FILE, &numbers.table())?;

        let ex = net_index(EXAMPLE_NET);
        let name = predictions[ex]
            .iter()
            .find(|r| r.trajectory == EXAMPLE_TRAJECTORY)
            .map(|r| {
                r.name
                    .trim_start_matches(|c: char| c.is_ascii_digit() || c == '_')
                    .to_string()
            })
            .context("predictions have no example trajectory")?;
        let example_nrmse = nrmse_of(&nrmse[ex], EXAMPLE_TASK.as_str(), EXAMPLE_READOUT.as_str())?;
        let base = EXAMPLE_TRAJECTORY as usize * 3;
        let fig6 = Fig6 {
            bars,
            example_label: format!(
                "'{name}', {} task, {} {}",
                EXAMPLE_TASK.as_str(),
                EXAMPLE_NET.as_str(),
                EXAMPLE_READOUT.as_str()
            ),
            example: series(
                &predictions[ex],
                EXAMPLE_TASK,
                EXAMPLE_READOUT,
                EXAMPLE_TRAJECTORY,
            )?,
            example_nrmse: [
                example_nrmse[base],
                example_nrmse[base + 1],
                example_nrmse[base + 2],
            ],
            example_colour: NET_COLOURS[ex],
        };
        let size = (
            ctx.config().figures.width_px,
            ctx.config().figures.height_px,
        );
        super::save_figure(ctx, "fig6", size, &fig6)?;
        super::save_figure(ctx, "figS1", size, &FigS1 { name, panels })?;
        Ok(())
    }
}
