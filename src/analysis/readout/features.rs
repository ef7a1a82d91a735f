//! Read-out features (docs/model.md §6.1, the authors' `prepareDataset`): per trial, bin i is the
//! mean of each neuron's binary spike train over the recorded steps i..i+bin_steps−1 (a forward
//! window of *means*, so values are k/bin_steps), for i = 0..n_bins. Train matrices stack the
//! train trials (n_bins rows each) behind a leading intercept column of ones.

use anyhow::{bail, Result};
use faer::Mat;

/// Shape of the recorded spike data of one population.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Recording {
    pub trials: usize,
    /// Recorded steps per trial.
    pub steps: usize,
    pub neurons: usize,
}

/// Bin means of every (trial, neuron): `values[(trial · neurons + neuron) · n_bins + bin]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Binned {
    pub trials: usize,
    pub neurons: usize,
    pub n_bins: usize,
    values: Vec<f64>,
}

impl Binned {
    /// The bin series of one neuron in one trial.
    pub fn series(&self, trial: usize, neuron: usize) -> &[f64] {
        let start = (trial * self.neurons + neuron) * self.n_bins;
        &self.values[start..start + self.n_bins]
    }
}

/// Bins (trial, step, neuron) spike triples. A spike outside the recording (trial, step or
/// neuron out of range) or a repeated (trial, step, neuron) is an error: the input is a binary
/// train per neuron, and anything else means the spikes artifact does not belong to this config.
pub fn bin_means(
    spikes: &[(u16, u32, u32)],
    rec: Recording,
    bin_steps: usize,
    n_bins: usize,
) -> Result<Binned> {
    if bin_steps == 0 || n_bins == 0 {
        bail!("read-out binning: bin_steps ({bin_steps}) and n_bins ({n_bins}) must be at least 1");
    }
    if n_bins + bin_steps - 1 > rec.steps {
        bail!(
            "read-out binning: {n_bins} forward bins of {bin_steps} steps need {} recorded steps, the recording has {}",
            n_bins + bin_steps - 1,
            rec.steps
        );
    }
    let mut train = vec![false; rec.trials * rec.neurons * rec.steps];
    for &(trial, step, neuron) in spikes {
        let (trial, step, neuron) = (trial as usize, step as usize, neuron as usize);
        if trial >= rec.trials || step >= rec.steps || neuron >= rec.neurons {
            bail!(
                "spike (trial {trial}, step {step}, neuron {neuron}) is outside the recording of {} trials × {} steps × {} neurons",
                rec.trials,
                rec.steps,
                rec.neurons
            );
        }
        let slot = &mut train[(trial * rec.neurons + neuron) * rec.steps + step];
        if *slot {
            bail!("spike (trial {trial}, step {step}, neuron {neuron}) appears twice: spike trains must be binary");
        }
        *slot = true;
    }
    let mut values = Vec::with_capacity(rec.trials * rec.neurons * n_bins);
    for series in train.chunks_exact(rec.steps) {
        // Integer window counts, then one division: count/bin_steps is the correctly rounded
        // mean, exactly what numpy's mean of the 0/1 values gives.
        let mut count: usize = series[..bin_steps].iter().filter(|&&s| s).count();
        for i in 0..n_bins {
            if i > 0 {
                count = count + usize::from(series[i + bin_steps - 1]) - usize::from(series[i - 1]);
            }
            values.push(count as f64 / bin_steps as f64);
        }
    }
    Ok(Binned {
        trials: rec.trials,
        neurons: rec.neurons,
        n_bins,
        values,
    })
}

/// Design matrix of `trials` stacked in order: row t·n_bins + i holds bin i of trial
/// `trials[t]`; column 0 is the intercept (ones), column 1 + n is neuron n.
pub fn design_matrix(binned: &Binned, trials: &[usize]) -> Mat<f64> {
    let nb = binned.n_bins;
    let mut x = Mat::<f64>::zeros(trials.len() * nb, binned.neurons + 1);
    for r in 0..x.nrows() {
        x[(r, 0)] = 1.0;
    }
    for (t, &trial) in trials.iter().enumerate() {
        for n in 0..binned.neurons {
            for (i, &v) in binned.series(trial, n).iter().enumerate() {
                x[(t * nb + i, n + 1)] = v;
            }
        }
    }
    x
}

/// A target series repeated once per train trial (bin i of every trial is paired with sample i).
pub fn tile(target: &[f64], times: usize) -> Vec<f64> {
    target
        .iter()
        .copied()
        .cycle()
        .take(target.len() * times)
        .collect()
}
