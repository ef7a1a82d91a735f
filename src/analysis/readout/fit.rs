//! The read-out fits of one network (docs/model.md §6.2–6.4): two tasks × two read-outs, one linear
//! fit per output (trajectory × dimension), NRMSE on the test trial, and the reservoir-vs-pool
//! tests of the generalisation task.

use anyhow::{bail, Context, Result};
use faer::Mat;
use rayon::prelude::*;

use super::features::{design_matrix, Binned};
use super::fit_wide::{elastic_net_cell, lstsq_cell};
use super::lstsq::{apply, fitted_values};
use crate::config::ReservoirFit;
use crate::stats::metrics::{error_metrics, nrmse_summary};
use crate::stats::regression::{fit_regularized_many, lstsq_min_norm_many, ElasticNetOptions};
use crate::stats::savgol::savgol_filter;

/// Output dimensions of a trajectory, in target order.
pub const DIMS: [&str; 3] = ["x", "y", "z"];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Task {
    /// Train on every trial, test on `test_trial` (which is among them).
    Representation,
    /// Train on trials 0..generalisation_train_trials, test on `test_trial` (not among them).
    Generalisation,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Readout {
    /// Every E neuron of the reservoir.
    Reservoir,
    /// The 72 pool neurons.
    Pool,
}

impl Task {
    pub const ALL: [Task; 2] = [Task::Representation, Task::Generalisation];
    pub fn as_str(self) -> &'static str {
        match self {
            Task::Representation => "representation",
            Task::Generalisation => "generalisation",
        }
    }
}

impl Readout {
    pub const ALL: [Readout; 2] = [Readout::Reservoir, Readout::Pool];
    pub fn as_str(self) -> &'static str {
        match self {
            Readout::Reservoir => "reservoir",
            Readout::Pool => "pool",
        }
    }
}

/// The `[readout]` settings a fit needs.
#[derive(Debug, Clone)]
pub struct Settings {
    pub trials: usize,
    pub test_trial: usize,
    pub generalisation_train_trials: usize,
    pub reservoir_representation: ReservoirFit,
    pub lstsq_rcond: f64,
    pub elastic_net_alpha: f64,
    pub elastic_net_l1_wt: f64,
    pub elastic_net_maxiter: usize,
    pub elastic_net_cnvrg_tol: f64,
    pub elastic_net_zero_tol: f64,
    pub savgol_window: usize,
    pub savgol_polyorder: usize,
}

impl Settings {
    pub fn train_trials(&self, task: Task) -> Vec<usize> {
        match task {
            Task::Representation => (0..self.trials).collect(),
            Task::Generalisation => (0..self.generalisation_train_trials).collect(),
        }
    }

    /// The authors' choice (docs/model.md §6.2): elastic net only for the generalisation reservoir,
    /// unless `reservoir_representation = "elastic_net"` asks for it in representation too.
    pub fn uses_elastic_net(&self, task: Task, readout: Readout) -> bool {
        readout == Readout::Reservoir
            && (task == Task::Generalisation
                || self.reservoir_representation == ReservoirFit::ElasticNet)
    }

    pub fn elastic_net_options(&self, n_coefficients: usize) -> ElasticNetOptions {
        ElasticNetOptions {
            alpha: vec![self.elastic_net_alpha; n_coefficients],
            l1_wt: self.elastic_net_l1_wt,
            maxiter: self.elastic_net_maxiter,
            cnvrg_tol: self.elastic_net_cnvrg_tol,
            zero_tol: self.elastic_net_zero_tol,
        }
    }
}

/// How one (task, read-out) cell was fitted.
#[derive(Debug, Clone, PartialEq)]
pub struct FitInfo {
    /// `lstsq` or `elastic_net`.
    pub method: &'static str,
    /// `svd` (stats::regression::lstsq_min_norm), `qr` or `qr_rows` (certified projection, see
    /// [`super::lstsq`]), on wide designs `gram_rows`, `gram_null`, `cond_rows` or `tsqr_svd`
    /// ([`super::wide`]), or `coordinate_descent`.
    pub solver: &'static str,
    pub train_rows: usize,
    /// Design columns including the intercept.
    pub features: usize,
    pub zero_features: usize,
    /// Numerical rank of the design (least squares; 0 for elastic net).
    pub rank: usize,
    /// Largest number of sweeps over the outputs (elastic net; 0 for least squares).
    pub sweeps_max: usize,
    /// Outputs whose coordinate descent converged (elastic net; 0 for least squares).
    pub converged: usize,
}

/// One (task, read-out) cell: per output o = 3·trajectory + dim, the test-trial prediction,
/// its Savitzky–Golay smoothing (for plots only) and its NRMSE.
#[derive(Debug, Clone)]
pub struct Cell {
    pub task: Task,
    pub readout: Readout,
    pub predictions: Vec<Vec<f64>>,
    pub smoothed: Vec<Vec<f64>>,
    pub nrmse: Vec<f64>,
    pub nrmse_mean: f64,
    /// Population SD (ddof 0) over the outputs, as the authors reported it.
    pub nrmse_sd: f64,
    pub info: FitInfo,
}

/// Target series of every output (o = 3·trajectory + dim), each n_bins long.
pub fn outputs(targets: &[[Vec<f64>; 3]]) -> Vec<Vec<f64>> {
    targets.iter().flat_map(|t| t.iter().cloned()).collect()
}

/// The targets tiled over `times` train trials, one column per output.
fn target_matrix(outputs: &[Vec<f64>], times: usize) -> Mat<f64> {
    let nb = outputs[0].len();
    Mat::from_fn(nb * times, outputs.len(), |r, o| outputs[o][r % nb])
}

/// Which design a cell is fitted on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// A dense f64 design (`features::design_matrix`): the paper's 4800/5000 × 3601 and the
    /// pool's 73 columns, fitted as they always have been.
    Dense,
    /// From the counts, without a dense design ([`super::fit_wide`]): a reservoir design with
    /// more columns than rows, whose dense copy would take gigabytes.
    Wide,
}

pub fn layout(rows: usize, features: usize, readout: Readout) -> Layout {
    if readout == Readout::Reservoir && features > rows {
        Layout::Wide
    } else {
        Layout::Dense
    }
}

/// Predictions of the test trial for every output, and the fit's description.
fn predict(
    binned: &Binned,
    outputs: &[Vec<f64>],
    task: Task,
    readout: Readout,
    s: &Settings,
    chosen: Layout,
) -> Result<(Vec<Vec<f64>>, FitInfo)> {
    let train = s.train_trials(task);
    if chosen == Layout::Wide {
        return predict_wide(binned, outputs, task, readout, s, &train);
    }
    let x = design_matrix(binned, &train);
    let x_test = design_matrix(binned, &[s.test_trial]);
    let y = target_matrix(outputs, train.len());
    let (n, p) = x.shape();
    let mut info = FitInfo {
        method: "lstsq",
        solver: "svd",
        train_rows: n,
        features: p,
        zero_features: 0,
        rank: 0,
        sweeps_max: 0,
        converged: 0,
    };
    info.zero_features = (0..p).filter(|&j| (0..n).all(|i| x[(i, j)] == 0.0)).count();
    let nb = binned.n_bins;
    if s.uses_elastic_net(task, readout) {
        info.method = "elastic_net";
        info.solver = "coordinate_descent";
        let opts = s.elastic_net_options(p);
        // All outputs in one batched run: each output's iterates are its own fit's, bit for bit.
        let fits = fit_regularized_many(x.as_ref(), y.as_ref(), &opts)?;
        info.sweeps_max = fits.iter().map(|f| f.sweeps).max().unwrap_or(0);
        info.converged = fits.iter().filter(|f| f.converged == Some(true)).count();
        return Ok((
            fits.iter()
                .map(|f| apply(x_test.as_ref(), &f.params))
                .collect(),
            info,
        ));
    }
    if readout == Readout::Reservoir {
        // Representation: the test trial is a train trial, so its predictions are fitted values.
        let row0 = train
            .iter()
            .position(|&t| t == s.test_trial)
            .context("internal: test trial not among the train trials")?
            * nb;
        let fit = fitted_values(x.as_ref(), y.as_ref(), s.lstsq_rcond)?;
        info.solver = fit.path.as_str();
        info.rank = fit.rank;
        let preds = (0..outputs.len())
            .map(|o| (0..nb).map(|i| fit.values[(row0 + i, o)]).collect())
            .collect();
        return Ok((preds, info));
    }
    // The pool: 73 columns, one SVD for all outputs (each output's β is its own fit's).
    let fits = lstsq_min_norm_many(x.as_ref(), y.as_ref(), Some(s.lstsq_rcond))?;
    info.rank = fits.first().map_or(0, |f| f.rank);
    Ok((
        fits.iter()
            .map(|f| apply(x_test.as_ref(), &f.params))
            .collect(),
        info,
    ))
}

/// [`predict`] on a wide design, from the counts.
fn predict_wide(
    binned: &Binned,
    outputs: &[Vec<f64>],
    task: Task,
    readout: Readout,
    s: &Settings,
    train: &[usize],
) -> Result<(Vec<Vec<f64>>, FitInfo)> {
    let (n, p) = (train.len() * binned.n_bins, binned.neurons + 1);
    let y = target_matrix(outputs, train.len());
    let (method, cell) = if s.uses_elastic_net(task, readout) {
        let opts = s.elastic_net_options(p);
        let cell = elastic_net_cell(binned, train, s.test_trial, &y, &opts)?;
        ("elastic_net", cell)
    } else {
        // Representation: the test trial is a train trial, so its predictions are fitted values.
        let row0 = train
            .iter()
            .position(|&t| t == s.test_trial)
            .context("internal: test trial not among the train trials")?
            * binned.n_bins;
        ("lstsq", lstsq_cell(binned, train, row0, &y, s.lstsq_rcond)?)
    };
    let info = FitInfo {
        method,
        solver: if method == "elastic_net" {
            "coordinate_descent"
        } else {
            cell.solver
        },
        train_rows: n,
        features: p,
        zero_features: cell.zero_features,
        rank: cell.rank,
        sweeps_max: cell.sweeps_max,
        converged: cell.converged,
    };
    Ok((cell.predictions, info))
}

/// Fits one cell and scores it on the test trial.
pub fn fit_cell(
    binned: &Binned,
    outputs: &[Vec<f64>],
    task: Task,
    readout: Readout,
    s: &Settings,
) -> Result<Cell> {
    let rows = s.train_trials(task).len() * binned.n_bins;
    let chosen = layout(rows, binned.neurons + 1, readout);
    fit_cell_on(binned, outputs, task, readout, s, chosen)
}

/// [`fit_cell`] on the given layout, whatever the design's shape: the dense path on a wide
/// design is what the read-out did before it had a wide path (for benchmarks and tests; it
/// holds the dense design, gigabytes for the largest networks).
pub fn fit_cell_on(
    binned: &Binned,
    outputs: &[Vec<f64>],
    task: Task,
    readout: Readout,
    s: &Settings,
    chosen: Layout,
) -> Result<Cell> {
    if outputs.is_empty() || outputs.iter().any(|o| o.len() != binned.n_bins) {
        bail!(
            "read-out: every target needs {} samples (one per bin)",
            binned.n_bins
        );
    }
    if s.test_trial >= binned.trials || s.train_trials(task).iter().any(|&t| t >= binned.trials) {
        bail!(
            "read-out: trials of the {} task are outside the {} recorded trials",
            task.as_str(),
            binned.trials
        );
    }
    let (predictions, info) = predict(binned, outputs, task, readout, s, chosen)
        .with_context(|| format!("{} task, {} read-out", task.as_str(), readout.as_str()))?;
    let summary = nrmse_summary(outputs, &predictions, 0)?;
    let smoothed = predictions
        .iter()
        .map(|p| savgol_filter(p, s.savgol_window, s.savgol_polyorder))
        .collect::<Result<_>>()?;
    Ok(Cell {
        task,
        readout,
        predictions,
        smoothed,
        nrmse: summary.nrmse_range,
        nrmse_mean: summary.mean,
        nrmse_sd: summary.sd,
        info,
    })
}

/// All four cells of one network, in the order (representation, reservoir), (representation,
/// pool), (generalisation, reservoir), (generalisation, pool). The cells are independent and
/// deterministic, so they run in parallel.
/// Fits the four (task, read-out) cells in parallel; `done` is called after each (progress).
pub fn fit_all(
    reservoir: &Binned,
    pool: &Binned,
    outputs: &[Vec<f64>],
    s: &Settings,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<Cell>> {
    let cells: Vec<(Task, Readout)> = Task::ALL
        .iter()
        .flat_map(|&t| Readout::ALL.map(|r| (t, r)))
        .collect();
    cells
        .into_par_iter()
        .map(|(t, r)| {
            let cell = fit_cell(
                if r == Readout::Reservoir {
                    reservoir
                } else {
                    pool
                },
                outputs,
                t,
                r,
                s,
            );
            done();
            cell
        })
        .collect()
}

/// NRMSE of one output against its target (exposed for tests and figures).
pub fn nrmse(target: &[f64], prediction: &[f64]) -> Result<f64> {
    Ok(error_metrics(target, prediction)?.nrmse_range)
}
