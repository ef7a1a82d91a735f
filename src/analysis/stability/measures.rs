//! Trial-to-trial variability as the authors measured it (docs/model.md §7): Fano factor and CV of
//! the binary trains, and the pairwise differences of sliding-mean activity between trials.

use anyhow::Result;

use super::cube::SpikeCube;
use crate::stats::fano::fano_factor;
use crate::stats::levene::{levene, LeveneCenter};
use crate::stats::{mean, var, TestResult};

/// Fano factor and coefficient of variation of one trial: per neuron var(ddof 0)/mean and
/// std(ddof 0)/mean of its binary train over all recorded steps, neurons that never spiked left
/// out, averaged over neurons (`utils.fano`). For 0/1 trains FF = 1 − rate of the neuron.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialVariability {
    pub fano: f64,
    pub cv: f64,
    /// Neurons with at least one spike in the trial (the ones averaged over).
    pub active: usize,
}

pub fn trial_variability(cube: &SpikeCube, trial: usize) -> Result<TrialVariability> {
    let rows: Vec<Vec<f64>> = (0..cube.neurons)
        .map(|n| cube.train(trial, n).iter().map(|&v| v as f64).collect())
        .collect();
    let ff = fano_factor(&rows, 0)?;
    let cvs: Vec<f64> = rows
        .iter()
        .filter_map(|row| {
            let m = mean(row);
            (m != 0.0).then(|| var(row, 0).sqrt() / m)
        })
        .collect();
    Ok(TrialVariability {
        fano: ff.ff_mean,
        cv: mean(&cvs),
        active: cvs.len(),
    })
}

/// Mean and population SD (ddof 0) over trials, as the paper reports "0.84 ± 0.002".
pub fn mean_sd(values: &[f64]) -> (f64, f64) {
    (mean(values), var(values, 0).sqrt())
}

/// Spike counts in the forward window `t..min(t + window, steps)` for every t, stored as
/// `[trial][t][neuron]`. The sliding mean b(t) of the notebook is count / window length; the
/// length is the same for every neuron and trial at a given t, so it cancels in the difference
/// ratio below and the counts give it exactly.
pub struct WindowCounts {
    pub trials: usize,
    pub steps: usize,
    pub neurons: usize,
    counts: Vec<u16>,
    /// Σ over neurons of the counts, per (trial, t).
    totals: Vec<u64>,
}

impl WindowCounts {
    pub fn new(cube: &SpikeCube, window: usize) -> WindowCounts {
        let (trials, steps, neurons) = (cube.trials, cube.steps, cube.neurons);
        let mut counts = vec![0u16; trials * steps * neurons];
        for trial in 0..trials {
            for n in 0..neurons {
                let train = cube.train(trial, n);
                // Running window sum: add the step entering, drop the one leaving.
                let mut sum: u32 = train[..window.min(steps)].iter().map(|&v| v as u32).sum();
                for t in 0..steps {
                    counts[(trial * steps + t) * neurons + n] = sum as u16;
                    sum -= train[t] as u32;
                    if t + window < steps {
                        sum += train[t + window] as u32;
                    }
                }
            }
        }
        let totals = counts
            .chunks(neurons)
            .map(|c| c.iter().map(|&v| v as u64).sum())
            .collect();
        WindowCounts {
            trials,
            steps,
            neurons,
            counts,
            totals,
        }
    }

    fn at(&self, trial: usize, t: usize) -> &[u16] {
        let start = (trial * self.steps + t) * self.neurons;
        &self.counts[start..start + self.neurons]
    }

    /// The sliding mean b(t) of one neuron (for tests and plots): count / window length.
    pub fn sliding_mean(&self, trial: usize, t: usize, neuron: usize, window: usize) -> f64 {
        self.at(trial, t)[neuron] as f64 / window.min(self.steps - t) as f64
    }

    /// diff_ij(t) = Σₙ|b_i − b_j| / Σₙ(b_i + b_j): exact integer sums, one rounding.
    /// NaN when neither trial has a spike in the window (0/0, as numpy).
    pub fn difference(&self, i: usize, j: usize, t: usize) -> f64 {
        let abs: u64 = self
            .at(i, t)
            .iter()
            .zip(self.at(j, t))
            .map(|(&a, &b)| a.abs_diff(b) as u64)
            .sum();
        let total = self.totals[i * self.steps + t] + self.totals[j * self.steps + t];
        abs as f64 / total as f64
    }
}

/// All pairs i > j in the notebook's nesting (i = 1.., j = 0..i): 300 pairs for 25 trials.
pub fn trial_pairs(trials: usize) -> Vec<(usize, usize)> {
    (0..trials)
        .flat_map(|i| (0..i).map(move |j| (i, j)))
        .collect()
}

/// `d[pair][t]` for every pair of [`trial_pairs`] and every recorded step.
pub fn trial_differences(w: &WindowCounts) -> Vec<Vec<f64>> {
    trial_pairs(w.trials)
        .into_iter()
        .map(|(i, j)| (0..w.steps).map(|t| w.difference(i, j, t)).collect())
        .collect()
}

/// Mean and population SD over pairs at each step (Fig. 5B).
pub fn difference_summary(d: &[Vec<f64>]) -> Vec<(f64, f64)> {
    let steps = d.first().map_or(0, |r| r.len());
    (0..steps)
        .map(|t| mean_sd(&d.iter().map(|r| r[t]).collect::<Vec<_>>()))
        .collect()
}

/// Levene's test on the pair differences at the given steps: mean-centred (the notebook's
/// `center='mean'`) and median-centred (scipy's default).
pub fn levene_at(d: &[Vec<f64>], steps: &[usize], center: LeveneCenter) -> Result<TestResult> {
    let groups: Vec<Vec<f64>> = steps
        .iter()
        .map(|&t| d.iter().map(|r| r[t]).collect())
        .collect();
    levene(&groups, center)
}
