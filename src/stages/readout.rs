//! Stage `readout[net]`: linear read-outs of the seven target trajectories from one network's
//! spikes (`crate::analysis::readout`).
//!
//! Inputs `spikes[net]` (`spikes_exc`, `spikes_pool`) and `trajectories` (`targets`). Outputs
//! `predictions.parquet`, `nrmse.parquet`, `fits.parquet` and `numbers.parquet` (see docs/artifacts.md's
//! schema table and [`ReadoutStage::run`] for the statistics).

use anyhow::{bail, Context, Result};
use serde_json::json;

use super::kind;
use super::spikes::spikes_from_table;
use super::trajectories::targets_from_table;
use crate::analysis::readout::features::{bin_means, Binned, Recording};
use crate::analysis::readout::fit::{fit_all, layout, outputs, Layout, Readout, Task};
use crate::analysis::readout::{network_numbers, settings, tables};
use crate::config::{Loaded, Net};
use crate::numbers;
use crate::pipeline::{Ctx, Stage, StageId, VariantName};
use crate::sim::setup::pool_params;

pub struct ReadoutStage {
    pub net: Net,
    pub variant: VariantName,
}

impl ReadoutStage {
    fn trajectories(&self) -> StageId {
        StageId::new(kind::TRAJECTORIES).in_variant(self.variant)
    }

    fn spikes(&self) -> StageId {
        StageId::for_net(kind::SPIKES, self.net).in_variant(self.variant)
    }

    fn binned(&self, ctx: &Ctx, file: &str, neurons: usize) -> Result<Binned> {
        let c = ctx.config();
        let spikes = spikes_from_table(&ctx.read(&self.spikes(), file)?)?;
        let rec = Recording {
            trials: c.protocol.trials as usize,
            steps: c.protocol.record_steps as usize,
            neurons,
        };
        bin_means(
            &spikes,
            rec,
            c.readout.bin_steps as usize,
            c.readout.n_bins as usize,
        )
        .with_context(|| format!("{} {file}", self.spikes()))
    }
}

impl Stage for ReadoutStage {
    fn id(&self) -> StageId {
        StageId::for_net(kind::READOUT, self.net).in_variant(self.variant)
    }
    fn expected_seconds(&self) -> f64 {
        4.0
    }
    fn version(&self) -> u32 {
        // 2: least squares on the reduced design (duplicate columns dropped, repeated rows
        // merged), which changes the last bits of some predictions.
        // 3: NRMSE means and SDs sum pairwise, as numpy does.
        3
    }
    fn inputs(&self) -> Vec<StageId> {
        vec![self.spikes(), self.trajectories()]
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let c = &cfg.config;
        let r = &c.readout;
        let mut slice = json!({
            "readout": {
                "bin_steps": r.bin_steps, "n_bins": r.n_bins, "test_trial": r.test_trial,
                "generalisation_train_trials": r.generalisation_train_trials,
                "reservoir_representation": r.reservoir_representation, "lstsq_rcond": r.lstsq_rcond,
                "elastic_net_alpha": r.elastic_net_alpha, "elastic_net_l1_wt": r.elastic_net_l1_wt,
                "elastic_net_maxiter": r.elastic_net_maxiter, "elastic_net_cnvrg_tol": r.elastic_net_cnvrg_tol,
                "elastic_net_zero_tol": r.elastic_net_zero_tol,
                "savgol_window": r.savgol_window, "savgol_polyorder": r.savgol_polyorder,
            },
            // The shape of the spike data: trials and steps recorded, E and pool neurons.
            "protocol": { "trials": c.protocol.trials, "record_steps": c.protocol.record_steps },
            "exc_side": c.exc_side(self.net),
            "pooling_window_grid_units": c.pooling.window_grid_units,
        });
        // Reservoir designs with more columns than rows are fitted from the counts
        // (`analysis::readout::fit_wide`, new in version 3's code): their key says so, so that
        // artifacts of the old dense fit at those sizes are recomputed, while the keys of the
        // paper's shape (whose artifacts are unchanged, byte for byte) stay what they were.
        // The preconditioned certificate (`wide_cond`, solver `cond_rows`) changed only the fits
        // that took the SVD fallback (`tsqr_svd`: 3 of the shipped sweeps' artifacts, recomputed
        // when it landed); every other wide fit is byte for byte what it was, so the entry stays
        // 1 and the side-120 and 240 sweeps keep their artifacts.
        let s = settings(c);
        let features = (c.exc_side(self.net) as usize).pow(2) + 1;
        let wide = Task::ALL.iter().any(|&task| {
            let rows = s.train_trials(task).len() * r.n_bins as usize;
            layout(rows, features, Readout::Reservoir) == Layout::Wide
        });
        if wide {
            slice["wide_fit"] = json!(1);
        }
        Ok(slice)
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let c = ctx.config();
        let n_exc = (c.exc_side(self.net) as usize).pow(2);
        let n_pool = pool_params(c, self.net).n_pool() as usize;
        let s = settings(c);
        let reservoir = self.binned(ctx, "spikes_exc.parquet", n_exc)?;
        let pool = self.binned(ctx, "spikes_pool.parquet", n_pool)?;
        let targets_table = ctx.read(&self.trajectories(), "targets.parquet")?;
        let targets = targets_from_table(&targets_table)?;
        let names = trajectory_names(&targets_table, targets.len())?;
        let outs = outputs(&targets);
        let bar = ctx.progress_bar(4, "fits");
        let cells = fit_all(&reservoir, &pool, &outs, &s, &|| bar.inc(1))?;
        bar.finish_and_clear();
        ctx.write(
            "predictions.parquet",
            &tables::predictions_table(&cells, &outs, &names),
        )?;
        ctx.write("nrmse.parquet", &tables::nrmse_table(&cells, &names))?;
        ctx.write("fits.parquet", &tables::fits_table(&cells))?;
        ctx.write(numbers::FILE, &network_numbers(self.net, &cells)?.table())?;
        // Short keys, so that a stage line of 100 columns shows whole notes (`status --verbose`
        // shows all; the solver of each fit is in fits.parquet).
        for cell in &cells {
            let readout = match cell.readout.as_str() {
                "reservoir" => "res",
                other => other,
            };
            let key = format!("NRMSE {} {readout}", &cell.task.as_str()[..3]);
            ctx.note(
                &key,
                format!("{:.4} ± {:.4}", cell.nrmse_mean, cell.nrmse_sd),
            );
        }
        Ok(())
    }
}

/// The file stem of each trajectory index, from `targets.parquet`.
fn trajectory_names(t: &crate::table::Table, n: usize) -> Result<Vec<String>> {
    let (k, name) = (t.u32s("trajectory")?, t.strs("name")?);
    let mut names = vec![String::new(); n];
    for (row, &traj) in k.iter().enumerate() {
        names[traj as usize] = name[row].clone();
    }
    if names.iter().any(String::is_empty) {
        bail!("targets table: a trajectory has no name");
    }
    Ok(names)
}

/// The least-squares fits of a `fits.parquet` (the elastic-net cells have no rank): what the
/// sweeps' interpolation flags read.
pub struct LstsqFits {
    /// (task, read-out, train rows, rank, firing columns).
    cells: Vec<(String, String, usize, usize, usize)>,
}

impl LstsqFits {
    pub fn as_fits(&self) -> Vec<crate::analysis::sweep::LstsqFit<'_>> {
        self.cells
            .iter()
            .map(
                |(task, readout, rows, rank, firing)| crate::analysis::sweep::LstsqFit {
                    task,
                    readout,
                    rows: *rows,
                    rank: *rank,
                    firing_columns: *firing,
                },
            )
            .collect()
    }
}

/// Reads the least-squares cells of a `fits.parquet` (see [`tables::fits_table`]).
pub fn lstsq_fits(t: &crate::table::Table) -> Result<LstsqFits> {
    let (task, readout, method) = (t.strs("task")?, t.strs("readout")?, t.strs("method")?);
    let (rows, rank) = (t.u32s("train_rows")?, t.u32s("rank")?);
    let (features, zero) = (t.u32s("features")?, t.u32s("zero_features")?);
    Ok(LstsqFits {
        cells: (0..task.len())
            .filter(|&i| method[i] == "lstsq")
            .map(|i| {
                (
                    task[i].clone(),
                    readout[i].clone(),
                    rows[i] as usize,
                    rank[i] as usize,
                    features[i].saturating_sub(zero[i]) as usize,
                )
            })
            .collect(),
    })
}
