//! `figures/locations_readout_NAME.png/.svg`: a locations study's read-out over several input
//! locations (docs/sweeps.md, "Several trajectories from several inputs") — per read-out and
//! network, the NRMSE against the number K of locations, mean ± 95 % CI over seeds for the far
//! and the adjacent set, each beside the same locations fitted alone (thin grey).

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::sweep::sig;
use crate::config::Net;
use crate::figures::canvas::figure_title;
use crate::figures::style::{self, font, TICK_PX};
use crate::figures::{finite_range, plot_err, Figure};

/// One set's curve: (K, mean, CI low, CI high) and (K, mean of the locations alone).
pub struct ReadoutCurve {
    pub label: &'static str,
    pub points: Vec<(f64, f64, f64, f64)>,
    pub alone: Vec<(f64, f64)>,
}

/// One (read-out, network) panel: the far curve first, then the adjacent one.
pub struct ReadoutPanel {
    pub net: Net,
    pub readout: &'static str,
    pub curves: Vec<ReadoutCurve>,
    /// No E spike at any location: the read-outs predict their targets' means.
    pub silent: bool,
}

pub struct ReadoutFigure {
    pub title: String,
    /// Panels per row (one per network).
    pub columns: usize,
    pub panels: Vec<ReadoutPanel>,
}

impl Figure for ReadoutFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        figure_title(root, &self.title)?;
        let (_, h) = root.dim_in_pixel();
        let body = root.margin(48, 40, 10, 10);
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1);
        let cells = body.split_evenly((rows, columns));
        let k_hi = self
            .panels
            .iter()
            .flat_map(|p| p.curves.iter().flat_map(|c| c.points.iter().map(|q| q.0)))
            .fold(1.0f64, f64::max);
        for (p, area) in self.panels.iter().zip(&cells) {
            let colour = match p.net {
                Net::Anisotropic => style::ANISO,
                Net::Random => style::RANDOM,
            };
            let values = p.curves.iter().flat_map(|c| {
                c.points
                    .iter()
                    .flat_map(|q| [q.1, q.2, q.3])
                    .chain(c.alone.iter().map(|a| a.1))
            });
            let (lo, hi) = finite_range(values).unwrap_or((0.0, 1.0));
            let pad = ((hi - lo) * 0.1).max(1e-3);
            let caption = if p
                .curves
                .iter()
                .all(|c| c.points.iter().all(|q| !q.1.is_finite()))
            {
                format!(
                    "{} network, {} read-out: no finite NRMSE",
                    p.net.as_str(),
                    p.readout
                )
            } else if p.silent {
                format!(
                    "{} network, {} read-out: silent at every location (predicts the targets' mean)",
                    p.net.as_str(),
                    p.readout
                )
            } else {
                format!("{} network, {} read-out", p.net.as_str(), p.readout)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, font(TICK_PX + 2))
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(70)
                .build_cartesian_2d(0.5..k_hi + 0.5, (lo - pad).max(0.0)..hi + pad)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_desc("input locations K (one trajectory each)")
                .y_desc("NRMSE (test trial)")
                .x_labels(k_hi as usize + 1)
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_label_formatter(&|v| sig(*v))
                .label_style(font(TICK_PX))
                .light_line_style(WHITE)
                .draw()
                .map_err(plot_err)?;
            for (i, c) in p.curves.iter().enumerate() {
                // A small offset in K keeps the two sets' error bars apart.
                let dx = if i == 0 { -0.06 } else { 0.06 };
                let finite: Vec<(f64, f64, f64, f64)> = c
                    .points
                    .iter()
                    .copied()
                    .filter(|q| q.1.is_finite())
                    .collect();
                let line: Vec<(f64, f64)> = finite.iter().map(|q| (q.0 + dx, q.1)).collect();
                let alone: Vec<(f64, f64)> = c
                    .alone
                    .iter()
                    .copied()
                    .filter(|a| a.1.is_finite())
                    .map(|a| (a.0 + dx, a.1))
                    .collect();
                if i == 0 {
                    chart
                        .draw_series(LineSeries::new(line.clone(), colour.stroke_width(3)))
                        .map_err(plot_err)?;
                    chart
                        .draw_series(LineSeries::new(alone, style::GREY.stroke_width(1)))
                        .map_err(plot_err)?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(
                            line.clone(),
                            8,
                            5,
                            colour.stroke_width(3),
                        ))
                        .map_err(plot_err)?;
                    chart
                        .draw_series(DashedLineSeries::new(
                            alone,
                            8,
                            5,
                            style::GREY.stroke_width(1),
                        ))
                        .map_err(plot_err)?;
                }
                chart
                    .draw_series(
                        finite
                            .iter()
                            .filter(|q| q.2.is_finite() && q.3.is_finite())
                            .map(|q| {
                                PathElement::new(
                                    vec![(q.0 + dx, q.2), (q.0 + dx, q.3)],
                                    colour.stroke_width(2),
                                )
                            }),
                    )
                    .map_err(plot_err)?;
                chart
                    .draw_series(
                        line.iter()
                            .map(|&(x, y)| Circle::new((x, y), 4, colour.filled())),
                    )
                    .map_err(plot_err)?;
            }
        }
        let sets: Vec<&str> = self
            .panels
            .first()
            .map(|p| p.curves.iter().map(|c| c.label).collect())
            .unwrap_or_default();
        root.draw_text(
            &format!(
                "solid: {} set, dashed: {} set (mean ± 95 % CI over seeds)   ·   grey: the same locations, each with a read-out of its own",
                sets.first().unwrap_or(&"first"),
                sets.get(1).unwrap_or(&"second")
            ),
            &font(TICK_PX),
            (10, h as i32 - 30),
        )
        .map_err(plot_err)?;
        Ok(())
    }
}
