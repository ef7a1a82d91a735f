//! Figure S1: the x coordinate of one trajectory for every task × network × read-out, with
//! target, prediction and smoothed prediction (the panels of Fig. 6B for all eight cells).

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::fig6::{draw_series_panel, Series, NETWORKS, NET_COLOURS, READOUTS, TASKS};
use super::style::{FONT, LABEL_PX};
use super::{plot_err, Figure};

/// One panel: indices into fig6's TASKS / NETWORKS / READOUTS, the series and its NRMSE.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub task: usize,
    pub network: usize,
    pub readout: usize,
    pub x: Series,
    pub nrmse: f64,
}

pub struct FigS1 {
    /// Trajectory name, e.g. "hide".
    pub name: String,
    pub panels: Vec<Panel>,
}

impl Figure for FigS1 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (header, body) = root.split_vertically(34);
        let title = format!(
            "x of '{}' on the test trial: every task (columns), network and read-out (rows)",
            self.name
        );
        header
            .draw(&Text::new(
                title,
                (10, 6),
                (FONT, LABEL_PX).into_font().color(&BLACK),
            ))
            .map_err(plot_err)?;
        let areas = body.split_evenly((4, 2));
        for p in &self.panels {
            let row = p.network * 2 + p.readout;
            let area = &areas[row * 2 + p.task];
            let title = format!(
                "{} {}, {}: NRMSE {:.4}",
                NETWORKS[p.network], READOUTS[p.readout], TASKS[p.task], p.nrmse
            );
            draw_series_panel(
                area,
                &title,
                "x [m]",
                &p.x,
                NET_COLOURS[p.network],
                row == 0 && p.task == 1,
            )?;
        }
        Ok(())
    }
}
