//! Did the network respond? The studies' activity measure and their silence rule.
//!
//! The input patch fires because the generators drive it, whatever the network does: a network
//! whose only spikes are the patch's has not ignited. So the studies measure activity on the E
//! neurons **outside the input patch**:
//!
//! * `spikes_per_neuron_trial`: their spikes in the recorded window, per neuron and trial (the
//!   paper's network: about 23);
//! * `active_fraction`: the fraction of them that spike at least once in any trial;
//! * **silent**: `spikes_per_neuron_trial` below the floor `stats.silent_below_spikes_per_neuron_trial`.
//!
//! A silent (point, seed, network) or input location is a state, not a value: its other metrics
//! enter no mean, test or trend of a study (docs/sweeps.md, "Silence").

use anyhow::{ensure, Result};

/// The activity of one network in one protocol run, outside its input patch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Activity {
    pub spikes_per_neuron_trial: f64,
    pub active_fraction: f64,
}

impl Activity {
    /// Whether the run counts as silent under the floor (an undefined rate, NaN, counts as silent).
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // the negation is what makes NaN silent
    pub fn is_silent(&self, floor: f64) -> bool {
        !(self.spikes_per_neuron_trial >= floor)
    }
}

/// The activity of (trial, step, neuron) spikes of `trials` trials on `neurons` E neurons, the
/// neurons in `input` left out. The spikes are those of binary trains, as the `spikes` stage
/// writes them: a (trial, step, neuron) at most once.
pub fn activity(
    spikes: &[(u16, u32, u32)],
    trials: usize,
    neurons: usize,
    input: &[u32],
) -> Result<Activity> {
    let mut excluded = vec![false; neurons];
    for &n in input {
        ensure!(
            (n as usize) < neurons,
            "input neuron {n} outside the {neurons} E neurons"
        );
        excluded[n as usize] = true;
    }
    let kept = excluded.iter().filter(|&&e| !e).count();
    ensure!(
        kept > 0 && trials > 0,
        "activity: no E neuron outside the input patch ({neurons} neurons, {} input) or no trial",
        input.len()
    );
    let mut fired = vec![false; neurons];
    let mut count = 0u64;
    for &(t, s, n) in spikes {
        let (tu, nu) = (t as usize, n as usize);
        ensure!(
            tu < trials && nu < neurons,
            "spike (trial {t}, step {s}, neuron {n}) outside {trials} trials × {neurons} neurons"
        );
        if excluded[nu] {
            continue;
        }
        count += 1;
        fired[nu] = true;
    }
    Ok(Activity {
        spikes_per_neuron_trial: count as f64 / (kept * trials) as f64,
        active_fraction: fired.iter().filter(|&&f| f).count() as f64 / kept as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn activity_leaves_the_input_out() {
        // 2 trials, 4 neurons; neuron 0 is the input and fires a lot.
        let spikes = [(0, 0, 0), (0, 1, 0), (1, 0, 0), (0, 3, 1), (1, 5, 2)];
        let a = activity(&spikes, 2, 4, &[0]).unwrap();
        // 2 spikes of neurons 1-3 over 3 neurons × 2 trials.
        assert_eq!(a.spikes_per_neuron_trial, 2.0 / 6.0);
        assert_eq!(a.active_fraction, 2.0 / 3.0);
        assert!(!a.is_silent(0.3));
        assert!(a.is_silent(0.5));
        let only_input = activity(&spikes[..3], 2, 4, &[0]).unwrap();
        assert_eq!(only_input.spikes_per_neuron_trial, 0.0);
        assert!(only_input.is_silent(1e-9));
        assert!(activity(&spikes, 2, 4, &[4]).is_err());
        assert!(activity(&[(2, 0, 1)], 2, 4, &[]).is_err());
    }
}
