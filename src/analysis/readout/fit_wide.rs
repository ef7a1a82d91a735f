//! One read-out cell on a design with more columns than rows (networks larger than the
//! paper's), computed from the counts without a dense f64 design: the elastic net on a coded
//! sparse design ([`super::sparse`]), least squares on the rows' side ([`super::wide`]). Every
//! elastic-net number is the dense path's, bit for bit; least squares differs from it only
//! where it is certified to (rounding of the same projection).

use anyhow::{Context, Result};
use faer::Mat;

use super::counts::CountRows;
use super::features::Binned;
use super::lstsq::fitted_values;
use super::sparse::{elastic_net_design, predict};
use super::wide::fitted_values_wide;
use crate::stats::regression::{fit_regularized_sparse_many, ElasticNetOptions};

/// A wide cell's test-trial predictions (one series per output) and what `fit::FitInfo` reports.
#[derive(Debug, Clone, Default)]
pub struct WideCell {
    pub predictions: Vec<Vec<f64>>,
    /// The least-squares path (`LstsqPath::as_str`); empty for the elastic net.
    pub solver: &'static str,
    pub rank: usize,
    pub zero_features: usize,
    pub sweeps_max: usize,
    pub converged: usize,
}

/// The elastic net fitted on `train`, predicting `test_trial`.
pub fn elastic_net_cell(
    binned: &Binned,
    train: &[usize],
    test_trial: usize,
    y: &Mat<f64>,
    opts: &ElasticNetOptions,
) -> Result<WideCell> {
    let mut info = WideCell::default();
    let design = elastic_net_design(binned, train)?;
    // Dense, the design would hold every column; the zero features are the silent neurons.
    info.zero_features = (0..binned.neurons)
        .filter(|&n| train.iter().all(|&t| binned.is_silent(t, n)))
        .count();
    let fits = fit_regularized_sparse_many(&design, y.as_ref(), opts)?;
    drop(design);
    info.sweeps_max = fits.iter().map(|f| f.sweeps).max().unwrap_or(0);
    info.converged = fits.iter().filter(|f| f.converged == Some(true)).count();
    let betas: Vec<&[f64]> = fits.iter().map(|f| f.params.as_slice()).collect();
    info.predictions = predict(binned, test_trial, &betas);
    Ok(info)
}

/// Least-squares fitted values of rows `row0..row0 + n_bins` (the test trial among the train
/// trials).
pub fn lstsq_cell(
    binned: &Binned,
    train: &[usize],
    row0: usize,
    y: &Mat<f64>,
    rcond: f64,
) -> Result<WideCell> {
    let mut info = WideCell::default();
    let nb = binned.n_bins;
    let rows = CountRows::new(binned, train);
    info.zero_features = rows.zero_columns();
    let values = if rows.kept.len() + 1 >= rows.distinct_rows() {
        let fit = fitted_values_wide(&rows, y.as_ref(), rcond, row0, nb)?;
        info.solver = fit.path.as_str();
        info.rank = fit.rank;
        fit.values
    } else {
        // Silent neurons leave fewer columns than distinct rows: the tall paths of
        // `lstsq::fitted_values` on the design without its zero columns, which they would drop
        // first anyway (so the result is theirs on the whole design, bit for bit).
        let x = Mat::<f64>::from_fn(rows.rows(), rows.kept.len() + 1, |i, c| {
            if c == 0 {
                1.0
            } else {
                binned.mean(binned.counts(train[i / nb], rows.kept[c - 1])[i % nb])
            }
        });
        let fit = fitted_values(x.as_ref(), y.as_ref(), rcond).context("least squares")?;
        info.solver = fit.path.as_str();
        info.rank = fit.rank;
        fit.values.as_ref().subrows(row0, nb).to_owned()
    };
    info.predictions = (0..y.ncols())
        .map(|o| (0..nb).map(|i| values[(i, o)]).collect())
        .collect();
    Ok(info)
}
