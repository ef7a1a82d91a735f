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

/// Bin means of every (trial, neuron), kept as spike counts: bin i of neuron n in trial t is
/// `counts[(t · neurons + n) · n_bins + i] / bin_steps`.
#[derive(Debug, Clone, PartialEq)]
pub struct Binned {
    pub trials: usize,
    pub neurons: usize,
    pub n_bins: usize,
    pub bin_steps: usize,
    counts: Vec<u16>,
}

impl Binned {
    /// Bin counts given directly, `counts[(t · neurons + n) · n_bins + i]` (for synthetic data
    /// and tests). Errors if the length does not match or a count exceeds `bin_steps`.
    pub fn from_counts(
        trials: usize,
        neurons: usize,
        n_bins: usize,
        bin_steps: usize,
        counts: Vec<u16>,
    ) -> Result<Binned> {
        if bin_steps == 0 || n_bins == 0 || bin_steps > usize::from(u16::MAX) {
            bail!("read-out binning: bin_steps ({bin_steps}) must be in 1..=65535 and n_bins ({n_bins}) at least 1");
        }
        if counts.len() != trials * neurons * n_bins {
            bail!(
                "read-out binning: {} counts for {trials} trials × {neurons} neurons × {n_bins} bins",
                counts.len()
            );
        }
        if let Some(c) = counts.iter().find(|&&c| usize::from(c) > bin_steps) {
            bail!("read-out binning: a count of {c} spikes in a bin of {bin_steps} steps");
        }
        Ok(Binned {
            trials,
            neurons,
            n_bins,
            bin_steps,
            counts,
        })
    }

    /// The bin counts of one neuron in one trial.
    pub fn counts(&self, trial: usize, neuron: usize) -> &[u16] {
        let start = (trial * self.neurons + neuron) * self.n_bins;
        &self.counts[start..start + self.n_bins]
    }

    /// Every count, `(t · neurons + n) · n_bins + i` for bin i of neuron n in trial t.
    pub fn all_counts(&self) -> &[u16] {
        &self.counts
    }

    /// The largest count of any bin.
    pub fn max_count(&self) -> u16 {
        self.counts.iter().copied().max().unwrap_or(0)
    }

    /// The bin series of one neuron in one trial.
    pub fn series(&self, trial: usize, neuron: usize) -> Vec<f64> {
        self.counts(trial, neuron)
            .iter()
            .map(|&c| self.mean(c))
            .collect()
    }

    /// Whether the neuron spikes in none of the bins of the trial.
    pub fn is_silent(&self, trial: usize, neuron: usize) -> bool {
        self.counts(trial, neuron).iter().all(|&c| c == 0)
    }

    /// count/bin_steps: the correctly rounded mean, exactly what numpy's mean of the 0/1 values
    /// gives (and what every design entry of this neuron and bin is).
    pub fn mean(&self, count: u16) -> f64 {
        f64::from(count) / self.bin_steps as f64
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
    if bin_steps > usize::from(u16::MAX) {
        bail!(
            "read-out binning: bin_steps ({bin_steps}) must be at most {}",
            u16::MAX
        );
    }
    if n_bins + bin_steps - 1 > rec.steps {
        bail!(
            "read-out binning: {n_bins} forward bins of {bin_steps} steps need {} recorded steps, the recording has {}",
            n_bins + bin_steps - 1,
            rec.steps
        );
    }
    // The spikes by trial (a stable counting sort of their indices), so that the binary trains
    // of one trial at a time are in memory, not those of all of them.
    if spikes.len() > u32::MAX as usize {
        bail!("read-out binning: more than 2³² spikes");
    }
    let mut start = vec![0usize; rec.trials + 1];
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
        start[trial + 1] += 1;
    }
    for t in 0..rec.trials {
        start[t + 1] += start[t];
    }
    let mut order = vec![0u32; spikes.len()];
    let mut next = start.clone();
    for (k, &(trial, _, _)) in spikes.iter().enumerate() {
        order[next[trial as usize]] = k as u32;
        next[trial as usize] += 1;
    }
    let mut counts = Vec::with_capacity(rec.trials * rec.neurons * n_bins);
    let mut train = vec![false; rec.neurons * rec.steps];
    for t in 0..rec.trials {
        train.fill(false);
        for &k in &order[start[t]..start[t + 1]] {
            let (trial, step, neuron) = spikes[k as usize];
            let slot = &mut train[neuron as usize * rec.steps + step as usize];
            if *slot {
                bail!("spike (trial {trial}, step {step}, neuron {neuron}) appears twice: spike trains must be binary");
            }
            *slot = true;
        }
        for series in train.chunks_exact(rec.steps) {
            // A sliding window count, updated by the step that enters and the one that leaves.
            let mut count: usize = series[..bin_steps].iter().filter(|&&s| s).count();
            for i in 0..n_bins {
                if i > 0 {
                    count =
                        count + usize::from(series[i + bin_steps - 1]) - usize::from(series[i - 1]);
                }
                counts.push(count as u16);
            }
        }
    }
    Ok(Binned {
        trials: rec.trials,
        neurons: rec.neurons,
        n_bins,
        bin_steps,
        counts,
    })
}

/// Design matrix of `trials` stacked in order: row t·n_bins + i holds bin i of trial
/// `trials[t]`; column 0 is the intercept (ones), column 1 + n is neuron n.
pub fn design_matrix(binned: &Binned, trials: &[usize]) -> Mat<f64> {
    let nb = binned.n_bins;
    let mut x = Mat::<f64>::zeros(trials.len() * nb, binned.neurons + 1);
    for c in 0..=binned.neurons {
        let col = x
            .as_mut()
            .col_mut(c)
            .try_as_col_major_mut()
            .expect("owned matrices are column-major")
            .as_slice_mut();
        if c == 0 {
            col.fill(1.0);
            continue;
        }
        for (t, &trial) in trials.iter().enumerate() {
            for (v, &count) in col[t * nb..(t + 1) * nb]
                .iter_mut()
                .zip(binned.counts(trial, c - 1))
            {
                *v = binned.mean(count);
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
