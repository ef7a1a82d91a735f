//! Error metrics between a target series and a prediction (docs/model.md §6.3). The paper's NRMSE is
//! RMSE divided by the range of the target; the other normalisations are provided so that any
//! reading of "normalised MSE" can be computed.

use super::{mean, var};
use serde::Serialize;

/// All error measures of one prediction (e = pred − target).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorMetrics {
    /// mean(e²)
    pub mse: f64,
    /// √mse
    pub rmse: f64,
    /// rmse / (max − min of target): the paper's NRMSE
    pub nrmse_range: f64,
    /// rmse / std(target, ddof 0)
    pub nrmse_std: f64,
    /// rmse / mean(target)
    pub nrmse_mean: f64,
    /// mse / var(target, ddof 0)
    pub nmse_var: f64,
    /// Σe² / Σtarget²
    pub nmse_sumsq: f64,
}

/// Errors: different lengths or empty series. A constant target gives inf/NaN normalisations
/// (division by zero), as numpy would.
pub fn error_metrics(target: &[f64], pred: &[f64]) -> anyhow::Result<ErrorMetrics> {
    if target.len() != pred.len() {
        anyhow::bail!(
            "error metrics: target has {} values but pred has {}",
            target.len(),
            pred.len()
        );
    }
    if target.is_empty() {
        anyhow::bail!("error metrics: empty series");
    }
    let sq: Vec<f64> = target
        .iter()
        .zip(pred)
        .map(|(t, p)| (p - t) * (p - t))
        .collect();
    let mse = mean(&sq);
    let rmse = mse.sqrt();
    let max = target.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = target.iter().cloned().fold(f64::INFINITY, f64::min);
    let var_t = var(target, 0);
    Ok(ErrorMetrics {
        mse,
        rmse,
        nrmse_range: rmse / (max - min),
        nrmse_std: rmse / var_t.sqrt(),
        nrmse_mean: rmse / mean(target),
        nmse_var: mse / var_t,
        nmse_sumsq: sq.iter().sum::<f64>() / target.iter().map(|t| t * t).sum::<f64>(),
    })
}

/// The paper's "NRMSE mean ± SD" over several series (e.g. 7 trajectories × 3 dimensions).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NrmseSummary {
    pub nrmse_range: Vec<f64>,
    pub mean: f64,
    /// SD over series with the requested ddof (the paper: population SD, ddof 0).
    pub sd: f64,
}

pub fn nrmse_summary(
    targets: &[Vec<f64>],
    preds: &[Vec<f64>],
    sd_ddof: usize,
) -> anyhow::Result<NrmseSummary> {
    if targets.len() != preds.len() || targets.is_empty() {
        anyhow::bail!(
            "nrmse summary: need the same non-zero number of target and pred series, got {} and {}",
            targets.len(),
            preds.len()
        );
    }
    let nrmse_range = targets
        .iter()
        .zip(preds)
        .enumerate()
        .map(|(i, (t, p))| {
            error_metrics(t, p)
                .map(|m| m.nrmse_range)
                .map_err(|e| e.context(format!("series {i}")))
        })
        .collect::<anyhow::Result<Vec<f64>>>()?;
    Ok(NrmseSummary {
        mean: mean(&nrmse_range),
        sd: var(&nrmse_range, sd_ddof).sqrt(),
        nrmse_range,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_values() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let p = [1.0, 1.0, 1.0, 5.0]; // e² = 1, 0, 1, 4
        let m = error_metrics(&t, &p).unwrap();
        assert_eq!(m.mse, 1.5);
        assert_eq!(m.nrmse_range, 1.5f64.sqrt() / 3.0);
        assert_eq!(m.nmse_var, 1.5 / 1.25);
        assert_eq!(m.nmse_sumsq, 6.0 / 14.0);
        assert!(error_metrics(&t, &p[..3]).is_err());
        let s = nrmse_summary(&[t.to_vec(), t.to_vec()], &[p.to_vec(), t.to_vec()], 0).unwrap();
        assert_eq!(s.nrmse_range[1], 0.0);
        assert_eq!(s.sd, s.mean);
    }
}
