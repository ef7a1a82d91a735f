//! Stage `readout[net]`: linear read-outs of the seven target trajectories from one network's
//! spikes, computed the way the authors' code did (docs/model.md §6, §10 items 10–11).
//!
//! * [`features`] — 10-step forward bin means, intercept column, stacked train trials
//! * [`reduce`] — exact reductions of a design: zero and repeated columns, repeated rows
//! * [`lstsq`] — minimum-norm least squares for many targets: certified QR projection, SVD fallback
//! * [`fit`] — tasks (representation, generalisation) × read-outs (reservoir, pool), NRMSE
//! * [`tables`] — the Parquet tables
//!
//! Inputs `spikes[net]` (`spikes_exc`, `spikes_pool`) and `trajectories` (`targets`). Outputs
//! `predictions.parquet`, `nrmse.parquet`, `fits.parquet` and `numbers.parquet` (see docs/artifacts.md's
//! schema table and [`ReadoutStage::run`] for the statistics).

pub mod features;
pub mod fit;
pub mod lstsq;
pub mod reduce;
pub mod tables;
#[cfg(test)]
mod tests;

use anyhow::{bail, Context, Result};
use serde_json::json;

use self::features::{bin_means, Binned, Recording};
use self::fit::{fit_all, outputs, Cell, Readout, Settings, Task};
use crate::analysis::trajectories_stage::targets_from_table;
use crate::config::{Config, Loaded, Net};
use crate::numbers::{self, Numbers};
use crate::pipeline::{Ctx, Stage, StageId, StageKind, VariantName};
use crate::sim::stage::{pool_params, spikes_from_table};
use crate::stats::mannwhitney::{mannwhitneyu, mannwhitneyu_legacy, MwuMethod};
use crate::stats::ttest::ttest_ind;
use crate::stats::Alternative;

pub struct ReadoutStage {
    pub net: Net,
    pub variant: VariantName,
}

pub fn settings(cfg: &Config) -> Settings {
    let r = &cfg.readout;
    Settings {
        trials: cfg.protocol.trials as usize,
        test_trial: r.test_trial as usize,
        generalisation_train_trials: r.generalisation_train_trials as usize,
        reservoir_representation: r.reservoir_representation,
        lstsq_rcond: r.lstsq_rcond,
        elastic_net_alpha: r.elastic_net_alpha,
        elastic_net_l1_wt: r.elastic_net_l1_wt,
        elastic_net_maxiter: r.elastic_net_maxiter as usize,
        elastic_net_cnvrg_tol: r.elastic_net_cnvrg_tol,
        elastic_net_zero_tol: r.elastic_net_zero_tol,
        savgol_window: r.savgol_window as usize,
        savgol_polyorder: r.savgol_polyorder as usize,
    }
}

/// Reservoir-vs-pool tests on the generalisation NRMSEs (n = 21 vs 21), docs/model.md §6.4: the paper
/// reports the Student t-test for the random network and the Mann–Whitney U for the
/// anisotropic one; both are emitted for both networks. Mann–Whitney in the paper's convention
/// (old scipy without `alternative`: U = min(U1, U2), one-sided p) and the modern one (U of the
/// reservoir sample, two-sided p).
pub fn reservoir_vs_pool(
    numbers: &mut Numbers,
    net: Net,
    reservoir: &[f64],
    pool: &[f64],
) -> Result<()> {
    let name = |s: &str| format!("{s}_generalisation_reservoir_vs_pool");
    let t = ttest_ind(reservoir, pool, true, Alternative::TwoSided);
    numbers.push(&name("ttest_t"), Some(net), "", t.statistic);
    numbers.push(&name("ttest_p"), Some(net), "", t.pvalue);
    let legacy = mannwhitneyu_legacy(reservoir, pool)?;
    let modern = mannwhitneyu(
        reservoir,
        pool,
        true,
        Alternative::TwoSided,
        MwuMethod::Auto,
    )?;
    for (conv, r) in [("paper", legacy), ("modern", modern)] {
        numbers.push(&name("mwu_U"), Some(net), conv, r.statistic);
        numbers.push(&name("mwu_p"), Some(net), conv, r.pvalue);
    }
    Ok(())
}

/// Every number of one network: NRMSE mean ± SD per cell and the reservoir-vs-pool tests.
pub fn network_numbers(net: Net, cells: &[Cell]) -> Result<Numbers> {
    let mut numbers = Numbers::new();
    for c in cells {
        let cell = format!("{}_{}", c.task.as_str(), c.readout.as_str());
        numbers.push(&format!("nrmse_mean_{cell}"), Some(net), "", c.nrmse_mean);
        numbers.push(&format!("nrmse_sd_{cell}"), Some(net), "", c.nrmse_sd);
    }
    let find = |r: Readout| {
        cells
            .iter()
            .find(|c| c.task == Task::Generalisation && c.readout == r)
            .context("internal: missing generalisation cell")
    };
    reservoir_vs_pool(
        &mut numbers,
        net,
        &find(Readout::Reservoir)?.nrmse,
        &find(Readout::Pool)?.nrmse,
    )?;
    Ok(numbers)
}

impl ReadoutStage {
    fn trajectories(&self) -> StageId {
        StageId::new(StageKind::Trajectories).in_variant(self.variant)
    }

    fn spikes(&self) -> StageId {
        StageId::for_net(StageKind::Spikes, self.net).in_variant(self.variant)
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
        StageId::for_net(StageKind::Readout, self.net).in_variant(self.variant)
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
        Ok(json!({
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
        }))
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
        for cell in &cells {
            let key = format!("{} {}", cell.task.as_str(), cell.readout.as_str());
            ctx.note(
                &key,
                format!(
                    "{:.4} ± {:.4} ({})",
                    cell.nrmse_mean, cell.nrmse_sd, cell.info.solver
                ),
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
