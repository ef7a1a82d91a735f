//! The recorded E spikes of one network as a dense binary cube, and the rate numbers the
//! notebook printed from it (mean rate, trial-0 active count and rate entropy).

use crate::stats::numpy_sum;
use anyhow::{bail, Result};

/// Binary spike trains `x[trial][neuron][step]` (1 = spike in that recorded step).
#[derive(Clone, Debug, PartialEq)]
pub struct SpikeCube {
    pub trials: usize,
    pub neurons: usize,
    pub steps: usize,
    data: Vec<u8>,
}

impl SpikeCube {
    /// Builds the cube from (trial, step, neuron) triples; a triple outside the cube is an error
    /// naming it (the spike artifact and the config disagree). Repeated triples stay one spike:
    /// a train is binary, as on the chip.
    pub fn from_spikes(
        spikes: &[(u16, u32, u32)],
        trials: usize,
        neurons: usize,
        steps: usize,
    ) -> Result<Self> {
        let mut data = vec![0u8; trials * neurons * steps];
        for &(trial, step, neuron) in spikes {
            let (t, s, n) = (trial as usize, step as usize, neuron as usize);
            if t >= trials || s >= steps || n >= neurons {
                bail!(
                    "spike (trial {trial}, step {step}, neuron {neuron}) lies outside {trials} trials × {steps} \
                     recorded steps × {neurons} neurons"
                );
            }
            data[(t * neurons + n) * steps + s] = 1;
        }
        Ok(SpikeCube {
            trials,
            neurons,
            steps,
            data,
        })
    }

    /// The same trials without the neurons in `excluded` (the input patch, which the studies
    /// leave out: its neurons are driven by the generators, not by the network); the others keep
    /// their order, renumbered from 0. Ids outside the cube are ignored.
    pub fn without_neurons(&self, excluded: &[u32]) -> SpikeCube {
        let mut drop = vec![false; self.neurons];
        for &n in excluded {
            if let Some(d) = drop.get_mut(n as usize) {
                *d = true;
            }
        }
        let kept: Vec<usize> = (0..self.neurons).filter(|&n| !drop[n]).collect();
        let mut data = Vec::with_capacity(self.trials * kept.len() * self.steps);
        for t in 0..self.trials {
            for &n in &kept {
                data.extend_from_slice(self.train(t, n));
            }
        }
        SpikeCube {
            trials: self.trials,
            neurons: kept.len(),
            steps: self.steps,
            data,
        }
    }

    /// The binary train of one neuron in one trial (length `steps`).
    pub fn train(&self, trial: usize, neuron: usize) -> &[u8] {
        let start = (trial * self.neurons + neuron) * self.steps;
        &self.data[start..start + self.steps]
    }

    /// Spikes in the whole cube.
    pub fn total_spikes(&self) -> u64 {
        self.data.iter().map(|&v| v as u64).sum()
    }

    /// Mean rate in spikes per neuron and step over every trial and recorded step (docs/model.md §7:
    /// aniso 0.110, rand 0.145).
    pub fn mean_rate(&self) -> f64 {
        self.total_spikes() as f64 / self.data.len() as f64
    }

    /// Spike counts of each neuron of `trial` over steps `0..steps`.
    pub fn counts(&self, trial: usize, steps: usize) -> Vec<u32> {
        (0..self.neurons)
            .map(|n| {
                self.train(trial, n)[..steps]
                    .iter()
                    .map(|&v| v as u32)
                    .sum()
            })
            .collect()
    }
}

/// The notebook's rate summary of one trial's first steps: how many E neurons spiked, and the
/// entropy of their mean rates (`scipy.stats.entropy`, natural log, of the per-neuron mean
/// rates of the active neurons, which scipy normalises to sum 1).
#[derive(Clone, Debug, PartialEq)]
pub struct RateSummary {
    pub active: usize,
    pub entropy: f64,
}

/// [`RateSummary`] of `trial` over its first `steps` recorded steps. The sums follow numpy's
/// pairwise summation ([`numpy_sum`]) so that the entropy equals the notebook's print to the
/// last bit; zero rates are left out before normalising, as the notebook did.
pub fn rate_summary(cube: &SpikeCube, trial: usize, steps: usize) -> RateSummary {
    let rates: Vec<f64> = cube
        .counts(trial, steps)
        .into_iter()
        .filter(|&k| k > 0)
        .map(|k| k as f64 / steps as f64)
        .collect();
    let total = numpy_sum(&rates);
    let entr: Vec<f64> = rates
        .iter()
        .map(|&r| {
            let p = r / total;
            -p * p.ln()
        })
        .collect();
    RateSummary {
        active: rates.len(),
        entropy: numpy_sum(&entr),
    }
}
