//! NEST spike times → 1 ms binary bins, and the per-run statistics of a binned series.
//!
//! **The authors' rule** (`nest-comparison-multiple.ipynb#cell4-5`, docs/model.md §8, §10 item 16):
//! 1. keep the spikes with time < 509 ms, and then drop the last of them as well (an off-by-one
//!    in their slicing; "last" = the last row of the time-ordered recorder output);
//! 2. for every integer ms t from floor(min time) to ceil(max time) − 1 of the kept spikes, mark
//!    neuron (GID − 1) in bin t − floor(min time) if it has a spike at t + 0.0, t + 0.1, …, t + 0.9
//!    (`np.isclose` on the 0.1 ms grid).
//!
//! So the series starts at the **first NEST spike**, not at a fixed time, and a spike whose time is
//! exactly ceil(max) (an integer) falls outside the last bin. On NEST's 0.1 ms grid the marks of bin
//! t are exactly the spike times in [t, t + 1) ms; we bin by that interval, in integer µs tics
//! (NEST's time base), so no float rounding can move a spike between bins. (On a grid finer than
//! 0.1 ms the authors' marks would miss spikes between the tenths; ours count them.)
//!
//! **Fixed-origin binning** (ours, labelled `fixed_origin`): bin k = [k, k + 1) ms from the start
//! of the NEST run, every spike counted.

use crate::stats::fano::fano_factor;

/// The authors' cut: spikes at or after 509 ms are dropped before binning.
pub const AUTHORS_CUT_MS: f64 = 509.0;

const TICS_PER_MS: i64 = 1000;

fn tics(time_ms: f64) -> i64 {
    (time_ms * TICS_PER_MS as f64).round() as i64
}

/// A binary spike series: `marks` are the (bin, neuron) pairs with at least one spike, sorted and
/// unique; bins are `0..n_bins`.
#[derive(Clone, Debug, PartialEq)]
pub struct BinnedSeries {
    pub n_bins: usize,
    /// Time (ms) of the start of bin 0 (the authors' rule: floor of the first kept spike).
    pub origin_ms: f64,
    pub marks: Vec<(u32, u32)>,
}

/// The authors' rule on `spikes` = (time_ms, neuron) in recorder order (time-ordered). Returns an
/// empty series (0 bins) when fewer than two spikes lie before the cut.
pub fn authors_bins(spikes: &[(f64, u32)], cut_ms: f64) -> BinnedSeries {
    let cut = tics(cut_ms);
    let mut kept: Vec<(i64, u32)> = spikes
        .iter()
        .map(|&(t, n)| (tics(t), n))
        .filter(|&(t, _)| t < cut)
        .collect();
    kept.pop();
    let (Some(first), Some(last)) = (
        kept.iter().map(|s| s.0).min(),
        kept.iter().map(|s| s.0).max(),
    ) else {
        return BinnedSeries {
            n_bins: 0,
            origin_ms: f64::NAN,
            marks: Vec::new(),
        };
    };
    let t_lo = first.div_euclid(TICS_PER_MS);
    let t_hi = -((-last).div_euclid(TICS_PER_MS)); // ceil(max), exclusive end of the bins
    let n_bins = (t_hi - t_lo).max(0) as usize;
    let mut marks: Vec<(u32, u32)> = kept
        .iter()
        .map(|&(t, n)| (t.div_euclid(TICS_PER_MS) - t_lo, n))
        .filter(|&(b, _)| (b as usize) < n_bins)
        .map(|(b, n)| (b as u32, n))
        .collect();
    marks.sort_unstable();
    marks.dedup();
    BinnedSeries {
        n_bins,
        origin_ms: t_lo as f64,
        marks,
    }
}

/// Bins [k, k + 1) ms for k = 0..n_bins, every spike counted once per (bin, neuron).
pub fn fixed_origin_bins(spikes: &[(f64, u32)], n_bins: usize) -> BinnedSeries {
    let mut marks: Vec<(u32, u32)> = spikes
        .iter()
        .map(|&(t, n)| (tics(t).div_euclid(TICS_PER_MS), n))
        .filter(|&(b, _)| b >= 0 && (b as usize) < n_bins)
        .map(|(b, n)| (b as u32, n))
        .collect();
    marks.sort_unstable();
    marks.dedup();
    BinnedSeries {
        n_bins,
        origin_ms: 0.0,
        marks,
    }
}

impl BinnedSeries {
    /// Loihi steps as a series: `spikes` = (step, neuron), steps `0..n_steps`.
    pub fn from_steps(spikes: &[(u32, u32)], n_steps: usize) -> BinnedSeries {
        let mut marks: Vec<(u32, u32)> = spikes
            .iter()
            .copied()
            .filter(|&(s, _)| (s as usize) < n_steps)
            .collect();
        marks.sort_unstable();
        marks.dedup();
        BinnedSeries {
            n_bins: n_steps,
            origin_ms: 0.0,
            marks,
        }
    }

    /// The first `n` bins (all if the series is shorter).
    pub fn truncated(mut self, n: usize) -> BinnedSeries {
        self.n_bins = self.n_bins.min(n);
        let n_bins = self.n_bins;
        self.marks.retain(|&(b, _)| (b as usize) < n_bins);
        self
    }

    /// Active neurons per bin / `n_neurons`.
    pub fn rate_per_step(&self, n_neurons: usize) -> Vec<f64> {
        let mut counts = vec![0u32; self.n_bins];
        for &(b, _) in &self.marks {
            counts[b as usize] += 1;
        }
        counts
            .iter()
            .map(|&c| c as f64 / n_neurons as f64)
            .collect()
    }

    /// Mean over neurons and over bins `start..n_bins` (NaN if that range is empty) — the
    /// authors' `start = 100`.
    pub fn mean_rate(&self, n_neurons: usize, start: usize) -> f64 {
        let n = self.n_bins.saturating_sub(start);
        let count = self
            .marks
            .iter()
            .filter(|&&(b, _)| b as usize >= start)
            .count();
        count as f64 / (n * n_neurons) as f64
    }

    /// `utils.fano` over all bins: per neuron var/mean of its binary train (ddof 0), silent
    /// neurons skipped, mean over neurons (NaN for an empty or silent series).
    pub fn fano(&self, n_neurons: usize) -> f64 {
        if self.n_bins == 0 {
            return f64::NAN;
        }
        let mut rows = vec![vec![0.0; self.n_bins]; n_neurons];
        for &(b, n) in &self.marks {
            if (n as usize) < n_neurons {
                rows[n as usize][b as usize] = 1.0;
            }
        }
        fano_factor(&rows, 0).map_or(f64::NAN, |r| r.ff_mean)
    }

    /// Per-neuron mean over all bins (spikes per bin).
    pub fn neuron_rates(&self, n_neurons: usize) -> Vec<f64> {
        let mut counts = vec![0u32; n_neurons];
        for &(_, n) in &self.marks {
            if (n as usize) < n_neurons {
                counts[n as usize] += 1;
            }
        }
        counts
            .iter()
            .map(|&c| c as f64 / self.n_bins as f64)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn authors_rule_starts_at_the_first_spike_and_drops_the_last_one() {
        // Recorder order = time order. The 509 ms cut removes the last two rows; of the rest the
        // last (508.5 ms) is dropped too, so ceil(max) = ceil(507.9) = 508 ends the bins.
        let spikes = [
            (12.3, 4),
            (12.9, 7),
            (13.0, 4),
            (13.4, 4), // same neuron, same bin as 13.0: one mark
            (100.0, 1),
            (507.9, 2),
            (508.5, 3),
            (509.0, 5),
            (512.2, 6),
        ];
        let s = authors_bins(&spikes, AUTHORS_CUT_MS);
        assert_eq!(s.origin_ms, 12.0);
        assert_eq!(s.n_bins, 508 - 12);
        assert_eq!(s.marks, vec![(0, 4), (0, 7), (1, 4), (88, 1), (495, 2)]);
    }

    #[test]
    fn authors_rule_loses_a_spike_at_an_integer_maximum() {
        // Kept max = 40.0 exactly: bins run 20..39 and the 40.0 spike has no bin.
        let spikes = [(20.5, 0), (40.0, 1), (45.0, 2)];
        let s = authors_bins(&spikes, AUTHORS_CUT_MS);
        assert_eq!((s.origin_ms, s.n_bins), (20.0, 20));
        assert_eq!(s.marks, vec![(0, 0)]);
        // Float spike times such as 0.1·203 are binned by their tic, not by a rounded float.
        let s = authors_bins(
            &[
                (0.1 * 203.0, 0),
                (0.1 * 300.0, 1),
                (0.1 * 310.0, 2),
                (99.0, 3),
            ],
            AUTHORS_CUT_MS,
        );
        assert_eq!((s.origin_ms, s.n_bins), (20.0, 11));
        assert_eq!(s.marks, vec![(0, 0), (10, 1)]);
    }

    #[test]
    fn authors_rule_on_too_few_spikes_is_empty() {
        assert_eq!(authors_bins(&[], AUTHORS_CUT_MS).n_bins, 0);
        assert_eq!(authors_bins(&[(10.0, 1)], AUTHORS_CUT_MS).n_bins, 0);
        assert_eq!(
            authors_bins(&[(600.0, 1), (700.0, 2)], AUTHORS_CUT_MS).n_bins,
            0
        );
    }

    #[test]
    fn fixed_origin_counts_every_spike_in_range() {
        let s = fixed_origin_bins(&[(0.1, 0), (0.9, 0), (1.0, 1), (4.9, 2), (5.0, 3)], 5);
        assert_eq!(s.marks, vec![(0, 0), (1, 1), (4, 2)]);
    }

    #[test]
    fn series_statistics_on_a_constructed_train() {
        // 2 neurons, 10 bins: neuron 0 fires in bins 0, 2, 4, 6, 8; neuron 1 only in bin 9.
        let spikes: Vec<(u32, u32)> = (0..5)
            .map(|k| (2 * k, 0))
            .chain([(9, 1), (12, 1)])
            .collect();
        let s = BinnedSeries::from_steps(&spikes, 10);
        assert_eq!(
            s.rate_per_step(2),
            vec![0.5, 0.0, 0.5, 0.0, 0.5, 0.0, 0.5, 0.0, 0.5, 0.5]
        );
        assert_eq!(s.mean_rate(2, 5), 3.0 / 10.0);
        // Binary trains: FF = 1 − rate = (1 − 0.5 + 1 − 0.1) / 2.
        assert!((s.fano(2) - 0.7).abs() < 1e-15);
        assert_eq!(s.neuron_rates(2), vec![0.5, 0.1]);
        assert_eq!(s.truncated(3).marks, vec![(0, 0), (2, 0)]);
    }
}
