//! How similar the 25 noisy trials of one network are (docs/model.md §7, Fig. 5), computed the
//! way the authors' notebook computed it: Fano factors, pairwise trial differences, Levene's test
//! over trials, and the per-trial and common-basis PCA trajectories. The `stability` stage
//! (`crate::stages::stability`) writes them as tables.

pub mod cube;
pub mod measures;
pub mod pca;
#[cfg(test)]
mod tests;

use anyhow::{Context, Result};

use self::cube::{rate_summary, SpikeCube};
use self::measures::{
    difference_summary, levene_at, mean_sd, trial_differences, trial_pairs, trial_variability,
    WindowCounts,
};
use self::pca::{pair_mses, pc1_sd_per_bin, trial_scores, PcaVariant, TrialScores};
use crate::config::{Loaded, Net};
use crate::numbers::Numbers;
use crate::stats::levene::LeveneCenter;

/// The notebook's rate summary (active count, entropy) uses trial 0, recorded steps 0..199.
pub const RATE_SUMMARY_TRIAL: usize = 0;
pub const RATE_SUMMARY_STEPS: usize = 200;
/// The notebook printed the SD of the pair differences at this step.
pub const TRIAL_DIFF_SD_STEP: usize = 150;

/// What the stage reads from the config.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityParams {
    pub trials: usize,
    pub record_steps: usize,
    pub n_exc: usize,
    pub levene_steps: Vec<usize>,
    pub trial_diff_window_steps: usize,
    pub pca_bin_steps: usize,
    pub pca_components: usize,
}

impl StabilityParams {
    pub fn from_config(cfg: &Loaded, net: Net) -> StabilityParams {
        let c = &cfg.config;
        StabilityParams {
            trials: c.protocol.trials as usize,
            record_steps: c.protocol.record_steps as usize,
            n_exc: (c.exc_side(net) as usize).pow(2),
            levene_steps: c.stats.levene_steps.iter().map(|&t| t as usize).collect(),
            trial_diff_window_steps: c.stats.trial_diff_window_steps as usize,
            pca_bin_steps: c.stats.pca_bin_steps as usize,
            pca_components: c.stats.pca_components as usize,
        }
    }
}

/// Everything the stage computes for one network.
pub struct StabilityResult {
    /// Trials without any E spike in the recorded window.
    pub silent_trials: usize,
    pub mean_rate: f64,
    pub trial0_active: usize,
    pub trial0_entropy: f64,
    /// (fano, cv, active neurons) per trial.
    pub variability: Vec<measures::TrialVariability>,
    pub pairs: Vec<(usize, usize)>,
    /// `differences[pair][step]`.
    pub differences: Vec<Vec<f64>>,
    pub pair_means: Vec<f64>,
    /// (mean, sd) over pairs per step.
    pub summary: Vec<(f64, f64)>,
    /// (convention, center, result): mean-centred = paper, median-centred = modern.
    pub levene: Vec<(&'static str, &'static str, crate::stats::TestResult)>,
    pub pca: Vec<PcaOutcome>,
}

pub struct PcaOutcome {
    pub scores: TrialScores,
    pub pair_mses: Vec<f64>,
    pub pc1_sd: Vec<f64>,
}

/// The whole analysis of one network's spike cube.
pub fn analyse(cube: &SpikeCube, p: &StabilityParams) -> Result<StabilityResult> {
    let rs = rate_summary(cube, RATE_SUMMARY_TRIAL, RATE_SUMMARY_STEPS.min(cube.steps));
    let variability = (0..cube.trials)
        .map(|t| trial_variability(cube, t).with_context(|| format!("Fano factor of trial {t}")))
        .collect::<Result<Vec<_>>>()?;
    let windows = WindowCounts::new(cube, p.trial_diff_window_steps);
    let differences = trial_differences(&windows);
    // Twice the cube's size for a large network: gone before the PCA allocates its own.
    drop(windows);
    let pair_means = differences.iter().map(|d| mean_sd(d).0).collect();
    let levene = vec![
        (
            "paper",
            "mean",
            levene_at(&differences, &p.levene_steps, LeveneCenter::Mean)?,
        ),
        (
            "modern",
            "median",
            levene_at(&differences, &p.levene_steps, LeveneCenter::Median)?,
        ),
    ];
    let pca = PcaVariant::ALL
        .into_iter()
        .map(|v| {
            let scores = trial_scores(cube, p.pca_bin_steps, p.pca_components, v)
                .with_context(|| format!("PCA ({})", v.as_str()))?;
            Ok(PcaOutcome {
                pair_mses: pair_mses(&scores),
                pc1_sd: pc1_sd_per_bin(&scores),
                scores,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    // A trial without any E spike in its recorded window: the input did not ignite activity, and
    // the per-trial statistics of that trial are undefined (NaN).
    let silent_trials = (0..cube.trials)
        .filter(|&t| (0..cube.neurons).all(|n| cube.train(t, n).iter().all(|&x| x == 0)))
        .count();
    Ok(StabilityResult {
        silent_trials,
        mean_rate: cube.mean_rate(),
        trial0_active: rs.active,
        trial0_entropy: rs.entropy,
        variability,
        pairs: trial_pairs(cube.trials),
        summary: difference_summary(&differences),
        differences,
        pair_means,
        levene,
        pca,
    })
}

impl StabilityResult {
    /// The reported numbers of one network (names listed in the module of `numbers`).
    pub fn numbers(&self, net: Net) -> Numbers {
        let mut n = Numbers::new();
        let net = Some(net);
        n.push("mean_rate", net, "", self.mean_rate);
        n.push("silent_trials", net, "", self.silent_trials as f64);
        n.push("trial0_active_E", net, "", self.trial0_active as f64);
        n.push("trial0_rate_entropy", net, "", self.trial0_entropy);
        let (fm, fs) = mean_sd(&self.variability.iter().map(|v| v.fano).collect::<Vec<_>>());
        let (cm, cs) = mean_sd(&self.variability.iter().map(|v| v.cv).collect::<Vec<_>>());
        n.push("fano_mean", net, "", fm);
        n.push("fano_sd", net, "", fs);
        n.push("cv_mean", net, "", cm);
        n.push("cv_sd", net, "", cs);
        for (conv, _, r) in &self.levene {
            n.push("levene_W", net, conv, r.statistic);
            n.push("levene_p", net, conv, r.pvalue);
        }
        n.push("trialdiff_mean", net, "", mean_sd(&self.pair_means).0);
        let sd150 = self
            .summary
            .get(TRIAL_DIFF_SD_STEP)
            .map_or(f64::NAN, |s| s.1);
        n.push("trialdiff_sd_t150", net, "", sd150);
        for o in &self.pca {
            let v = o.scores.variant.as_str();
            n.push(
                &format!("pca_norm_mse_mean_{v}"),
                net,
                "",
                mean_sd(&o.pair_mses).0,
            );
            n.push(
                &format!("pca_pc1_sd_mean_{v}"),
                net,
                "",
                mean_sd(&o.pc1_sd).0,
            );
        }
        n
    }
}
