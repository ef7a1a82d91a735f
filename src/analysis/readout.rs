//! Linear read-outs of the seven target trajectories from one network's spikes, computed the way
//! the authors' code did (docs/model.md §6, §10 items 10–11). The `readout` stage
//! (`crate::stages::readout`) runs them on each network's spikes.
//!
//! * [`features`] — 10-step forward bin means, intercept column, stacked train trials
//! * [`reduce`] — exact reductions of a design: zero and repeated columns, repeated rows
//! * [`lstsq`] — minimum-norm least squares for many targets: certified QR projection, SVD fallback
//! * [`fit`] — tasks (representation, generalisation) × read-outs (reservoir, pool), NRMSE
//! * [`multi`] — one read-out for several input locations (location k → trajectory k)
//! * [`fit_wide`] — a cell whose design has more columns than rows, from the counts
//! * [`counts`] — the reductions of [`reduce`] on the counts, without a dense design
//! * [`gram`] — X·Xᵀ of the distinct rows in exact integer arithmetic (SIMD kernels)
//! * [`wide`] — minimum-norm least squares on the rows' side, certified against numpy's cutoff
//! * [`wide_cond`] — its second certificate, for ill-conditioned full row rank: a preconditioned
//!   product bound that never squares the design
//! * [`wide_svd`] — its fallback when both fail: a streamed QR and an SVD
//! * [`sparse`] — the elastic net's coded sparse design and test predictions from the counts
//! * [`tables`] — the tables of predictions, NRMSEs and fits

pub mod counts;
pub mod features;
pub mod fit;
pub mod fit_wide;
pub mod gram;
pub mod lstsq;
pub mod multi;
pub mod reduce;
pub mod sparse;
pub mod tables;
#[cfg(test)]
mod tests;
pub mod wide;
pub mod wide_cond;
pub mod wide_svd;

use anyhow::{Context, Result};

use self::fit::{Cell, Readout, Settings, Task};
use crate::config::{Config, Net};
use crate::numbers::Numbers;
use crate::stats::mannwhitney::{mannwhitneyu, mannwhitneyu_legacy, MwuMethod};
use crate::stats::ttest::ttest_ind;
use crate::stats::Alternative;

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
