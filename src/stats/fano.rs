//! Fano factor as the authors computed it (`utils.fano`, docs/statistics.md §0 and §8, docs/model.md §7).

use super::{mean, var};
use serde::Serialize;

/// Per-row Fano factors and their mean.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FanoResult {
    /// var(row, ddof) / mean(row); `None` for a row whose mean is exactly 0 (skipped).
    pub ff_per_row: Vec<Option<f64>>,
    /// Mean over the rows that were not skipped (NaN when every row was skipped, like
    /// `np.mean` of an empty array).
    pub ff_mean: f64,
}

/// Fano factor of each row of `counts` (rows = neurons, columns = time bins):
/// `np.var(row, ddof) / np.mean(row)`, rows with mean 0 skipped, then the mean over rows.
/// The paper used ddof = 0. A row with a single column and ddof = 1 gives NaN (0/0), as numpy.
/// Errors: rows of different lengths or an empty row.
pub fn fano_factor(counts: &[Vec<f64>], ddof: usize) -> anyhow::Result<FanoResult> {
    if let Some(first) = counts.first() {
        if let Some(i) = counts
            .iter()
            .position(|r| r.len() != first.len() || r.is_empty())
        {
            anyhow::bail!(
                "fano: row {i} has {} values; every row needs the same non-zero length ({})",
                counts[i].len(),
                first.len()
            );
        }
    }
    let ff_per_row: Vec<Option<f64>> = counts
        .iter()
        .map(|row| {
            let m = mean(row);
            if m == 0.0 {
                None
            } else {
                Some(var(row, ddof) / m)
            }
        })
        .collect();
    let kept: Vec<f64> = ff_per_row.iter().flatten().copied().collect();
    Ok(FanoResult {
        ff_mean: mean(&kept),
        ff_per_row,
    })
}

/// The paper's "FF mean ± SD": per trial the [`fano_factor`] mean over neurons, then the mean
/// and the population SD (ddof 0) over trials.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FanoTrials {
    pub ff_per_trial: Vec<f64>,
    pub ff_mean: f64,
    pub ff_sd: f64,
}

/// `spikes[trial][neuron][step]`; see [`FanoTrials`].
pub fn fano_trials(spikes: &[Vec<Vec<f64>>], ddof: usize) -> anyhow::Result<FanoTrials> {
    if spikes.is_empty() {
        anyhow::bail!("fano_trials: no trials given");
    }
    let ff_per_trial = spikes
        .iter()
        .enumerate()
        .map(|(t, trial)| {
            fano_factor(trial, ddof)
                .map(|r| r.ff_mean)
                .map_err(|e| e.context(format!("trial {t}")))
        })
        .collect::<anyhow::Result<Vec<f64>>>()?;
    Ok(FanoTrials {
        ff_mean: mean(&ff_per_trial),
        ff_sd: var(&ff_per_trial, 0).sqrt(),
        ff_per_trial,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_train_has_ff_one_minus_rate() {
        // 0/1 train with rate r: var = r(1 − r), FF = 1 − r.
        let row: Vec<f64> = (0..200)
            .map(|i| if i % 8 == 0 { 1.0 } else { 0.0 })
            .collect();
        let r = fano_factor(&[row, vec![0.0; 200]], 0).unwrap();
        assert!((r.ff_per_row[0].unwrap() - (1.0 - 25.0 / 200.0)).abs() < 1e-15);
        assert_eq!(r.ff_per_row[1], None);
        assert_eq!(r.ff_mean, r.ff_per_row[0].unwrap());
        assert!(fano_factor(&[vec![0.0; 3]], 0).unwrap().ff_mean.is_nan());
        assert!(fano_factor(&[vec![1.0; 3], vec![1.0; 2]], 0).is_err());
    }
}
