//! The read-out's Parquet tables (columns documented in docs/artifacts.md's schema table) and their
//! readers for the summary stage.

use anyhow::{bail, Result};

use super::fit::{Cell, DIMS};
use crate::table::{Column, Table};

/// `predictions.parquet`: one row per (task, read-out, trajectory, dim, bin) of the test trial.
pub fn predictions_table(cells: &[Cell], targets: &[Vec<f64>], names: &[String]) -> Table {
    let mut t = Rows::default();
    let mut pred = Vec::new();
    let mut smooth = Vec::new();
    let mut target = Vec::new();
    let mut bin = Vec::new();
    for c in cells {
        for (o, series) in c.predictions.iter().enumerate() {
            for (i, &p) in series.iter().enumerate() {
                t.push(c, o, names);
                bin.push(i as u32);
                target.push(targets[o][i]);
                pred.push(p);
                smooth.push(c.smoothed[o][i]);
            }
        }
    }
    t.into_table()
        .with("bin", Column::U32(bin))
        .with("target_m", Column::F64(target))
        .with("prediction_m", Column::F64(pred))
        .with("smoothed_m", Column::F64(smooth))
}

/// `nrmse.parquet`: one row per (task, read-out, trajectory, dim).
pub fn nrmse_table(cells: &[Cell], names: &[String]) -> Table {
    let mut t = Rows::default();
    let mut v = Vec::new();
    for c in cells {
        for (o, &e) in c.nrmse.iter().enumerate() {
            t.push(c, o, names);
            v.push(e);
        }
    }
    t.into_table().with("nrmse", Column::F64(v))
}

/// `fits.parquet`: how each (task, read-out) cell was fitted.
pub fn fits_table(cells: &[Cell]) -> Table {
    let s = |f: &dyn Fn(&Cell) -> String| Column::Str(cells.iter().map(f).collect());
    let u = |f: &dyn Fn(&Cell) -> usize| Column::U32(cells.iter().map(|c| f(c) as u32).collect());
    Table::new()
        .with("task", s(&|c| c.task.as_str().into()))
        .with("readout", s(&|c| c.readout.as_str().into()))
        .with("method", s(&|c| c.info.method.into()))
        .with("solver", s(&|c| c.info.solver.into()))
        .with("train_rows", u(&|c| c.info.train_rows))
        .with("features", u(&|c| c.info.features))
        .with("zero_features", u(&|c| c.info.zero_features))
        .with("rank", u(&|c| c.info.rank))
        .with("sweeps_max", u(&|c| c.info.sweeps_max))
        .with("converged_outputs", u(&|c| c.info.converged))
}

/// The key columns shared by the per-output tables.
#[derive(Default)]
struct Rows {
    task: Vec<String>,
    readout: Vec<String>,
    trajectory: Vec<u32>,
    name: Vec<String>,
    dim: Vec<String>,
}

impl Rows {
    fn push(&mut self, c: &Cell, output: usize, names: &[String]) {
        self.task.push(c.task.as_str().into());
        self.readout.push(c.readout.as_str().into());
        self.trajectory.push((output / 3) as u32);
        self.name.push(names[output / 3].clone());
        self.dim.push(DIMS[output % 3].into());
    }

    fn into_table(self) -> Table {
        Table::new()
            .with("task", Column::Str(self.task))
            .with("readout", Column::Str(self.readout))
            .with("trajectory", Column::U32(self.trajectory))
            .with("name", Column::Str(self.name))
            .with("dim", Column::Str(self.dim))
    }
}

/// One row of `predictions.parquet`, as the figures read it.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictionRow {
    pub task: String,
    pub readout: String,
    pub trajectory: u32,
    pub name: String,
    pub dim: String,
    pub bin: u32,
    pub target_m: f64,
    pub prediction_m: f64,
    pub smoothed_m: f64,
}

pub fn predictions_from_table(t: &Table) -> Result<Vec<PredictionRow>> {
    let (task, readout, name, dim) = (
        t.strs("task")?,
        t.strs("readout")?,
        t.strs("name")?,
        t.strs("dim")?,
    );
    let (traj, bin) = (t.u32s("trajectory")?, t.u32s("bin")?);
    let (target, pred, smooth) = (
        t.f64s("target_m")?,
        t.f64s("prediction_m")?,
        t.f64s("smoothed_m")?,
    );
    Ok((0..t.n_rows())
        .map(|i| PredictionRow {
            task: task[i].clone(),
            readout: readout[i].clone(),
            trajectory: traj[i],
            name: name[i].clone(),
            dim: dim[i].clone(),
            bin: bin[i],
            target_m: target[i],
            prediction_m: pred[i],
            smoothed_m: smooth[i],
        })
        .collect())
}

/// The NRMSE values of one (task, read-out) cell, in output order.
pub fn nrmse_of(t: &Table, task: &str, readout: &str) -> Result<Vec<f64>> {
    let (tk, rd, v) = (t.strs("task")?, t.strs("readout")?, t.f64s("nrmse")?);
    let out: Vec<f64> = (0..t.n_rows())
        .filter(|&i| tk[i] == task && rd[i] == readout)
        .map(|i| v[i])
        .collect();
    if out.is_empty() {
        bail!("nrmse table has no rows for task {task}, read-out {readout}");
    }
    Ok(out)
}
