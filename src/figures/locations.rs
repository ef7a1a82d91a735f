//! `figures/locations_NAME.png/.svg`: a locations study (docs/sweeps.md, "Input locations") —
//! per network, the rate-normalised dissimilarity D̂ of every pair of active input locations
//! (mean over seeds; silent locations enter no pair) against
//! their torus distance, the mean per distance bin, and two reference levels: the trial-to-trial
//! floor and the dissimilarity of one location in two different networks.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::sweep::sig;
use crate::config::Net;
use crate::figures::canvas::figure_title;
use crate::figures::style::{self, font, TICK_PX};
use crate::figures::{finite_range, plot_err, Figure};

/// One network's panel.
pub struct LocationsPanel {
    pub net: Net,
    /// (distance, mean dissimilarity over seeds) of every pair.
    pub pairs: Vec<(f64, f64)>,
    /// (bin centre, mean) of the distance bins.
    pub bins: Vec<(f64, f64)>,
    pub floor: f64,
    pub between_networks: f64,
    /// ρ over seeds: mean and 95 % CI, for the caption.
    pub rho: (f64, f64, f64),
}

pub struct LocationsFigure {
    pub title: String,
    pub panels: Vec<LocationsPanel>,
}

impl Figure for LocationsFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        figure_title(root, &self.title)?;
        let (_, h) = root.dim_in_pixel();
        let body = root.margin(48, 40, 10, 10);
        let cells = body.split_evenly((1, self.panels.len().max(1)));
        let (x_hi, y_hi) = self.panels.iter().fold((1.0f64, 0.1f64), |(x, y), p| {
            let (_, px) = finite_range(p.pairs.iter().map(|q| q.0)).unwrap_or((0.0, 1.0));
            let (_, py) = finite_range(
                p.pairs
                    .iter()
                    .map(|q| q.1)
                    .chain([p.floor, p.between_networks]),
            )
            .unwrap_or((0.0, 0.1));
            (x.max(px), y.max(py))
        });
        for (p, area) in self.panels.iter().zip(&cells) {
            let c = match p.net {
                Net::Anisotropic => style::ANISO,
                Net::Random => style::RANDOM,
            };
            let caption = if p.pairs.iter().all(|q| !q.1.is_finite()) {
                format!(
                    "{} network: silent at every location (nothing to compare)",
                    p.net.as_str()
                )
            } else {
                format!(
                    "{} network: Spearman ρ {} [{}, {}]",
                    p.net.as_str(),
                    sig(p.rho.0),
                    sig(p.rho.1),
                    sig(p.rho.2)
                )
            };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, font(TICK_PX + 2))
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..x_hi * 1.05, 0.0..y_hi * 1.1)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_desc("torus distance of the input patches (grid units)")
                .y_desc("rate-normalised dissimilarity, 1 − cos(A, B)")
                .y_label_formatter(&|v| sig(*v))
                .label_style(font(TICK_PX))
                .light_line_style(WHITE)
                .draw()
                .map_err(plot_err)?;
            chart
                .draw_series(
                    p.pairs
                        .iter()
                        .filter(|q| q.1.is_finite())
                        .map(|&(x, y)| Circle::new((x, y), 3, c.mix(0.5).filled())),
                )
                .map_err(plot_err)?;
            chart
                .draw_series(LineSeries::new(
                    p.bins.iter().copied().filter(|b| b.1.is_finite()),
                    c.stroke_width(3),
                ))
                .map_err(plot_err)?;
            for (level, colour) in [(p.floor, BLACK), (p.between_networks, style::RANDOM)] {
                if level.is_finite() {
                    chart
                        .draw_series(DashedLineSeries::new(
                            [(0.0, level), (x_hi * 1.05, level)],
                            6,
                            4,
                            colour.stroke_width(2),
                        ))
                        .map_err(plot_err)?;
                }
            }
        }
        root.draw_text(
            "● pairs of active locations (mean over seeds), line: mean per distance bin   ·   dashed: trial-to-trial floor (black), same location in another network (orange)",
            &font(TICK_PX),
            (10, h as i32 - 30),
        )
        .map_err(plot_err)?;
        Ok(())
    }
}
