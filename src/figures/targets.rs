//! The synthetic targets of a movement longer than 2 s, both ways of reaching it: stretched (the
//! same via-points, slower) and continued (more via-points at the 2-s targets' pace), one row per
//! target and one column per axis (`aniso trajectories plot`).

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::{font, GREY, LABEL_PX, TICK_PX};
use super::{finite_range, plot_err, Figure};

/// One target in both extensions: positions per axis (metres), sampled at `rate_hz`.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetPair {
    pub name: String,
    pub stretched_m: [Vec<f64>; 3],
    pub continued_m: [Vec<f64>; 3],
}

pub struct TargetsFigure {
    pub targets: Vec<TargetPair>,
    pub rate_hz: f64,
    /// Where the knot table ends (s): the continued targets equal the 2-s ones before it.
    pub table_end_s: f64,
    pub seed: u64,
}

const CONTINUED: RGBColor = super::style::ANISO;

impl Figure for TargetsFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (header, body) = root.split_vertically(40);
        let seconds =
            self.targets.first().map_or(0, |t| t.stretched_m[0].len()) as f64 / self.rate_hz;
        header
            .draw(&Text::new(
                format!(
                    "{seconds} s targets: stretched (grey: the 2-s via-points, slower) and continued \
                     (blue: more via-points at the 2-s pace, seed {}); dashed: {} s",
                    self.seed, self.table_end_s
                ),
                (10, 8),
                font(LABEL_PX),
            ))
            .map_err(plot_err)?;
        let rows = self.targets.len().max(1);
        let areas = body.split_evenly((rows, 3));
        for (k, t) in self.targets.iter().enumerate() {
            for d in 0..3 {
                let area = &areas[k * 3 + d];
                let (lo, hi) =
                    finite_range(t.stretched_m[d].iter().chain(&t.continued_m[d]).copied())
                        .unwrap_or((0.0, 1.0));
                let pad = ((hi - lo) * 0.08).max(1e-3);
                let mut chart = ChartBuilder::on(area)
                    .caption(format!("{} {}", t.name, ["x", "y", "z"][d]), font(TICK_PX))
                    .margin(4)
                    .x_label_area_size(24)
                    .y_label_area_size(56)
                    .build_cartesian_2d(0f64..seconds, (lo - pad)..(hi + pad))
                    .map_err(plot_err)?;
                chart
                    .configure_mesh()
                    .x_labels(5)
                    .y_labels(3)
                    .x_label_formatter(&|v| format!("{v:.0} s"))
                    .y_label_formatter(&|v| format!("{v:.2}"))
                    .label_style(font(TICK_PX - 4))
                    .light_line_style(WHITE)
                    .draw()
                    .map_err(plot_err)?;
                let pts = |v: &[f64]| -> Vec<(f64, f64)> {
                    v.iter()
                        .enumerate()
                        .map(|(i, &y)| (i as f64 / self.rate_hz, y))
                        .collect()
                };
                chart
                    .draw_series(LineSeries::new(
                        pts(&t.stretched_m[d]),
                        GREY.stroke_width(4),
                    ))
                    .map_err(plot_err)?;
                chart
                    .draw_series(LineSeries::new(
                        pts(&t.continued_m[d]),
                        CONTINUED.stroke_width(2),
                    ))
                    .map_err(plot_err)?;
                chart
                    .draw_series(DashedLineSeries::new(
                        [(self.table_end_s, lo - pad), (self.table_end_s, hi + pad)],
                        5,
                        4,
                        BLACK.stroke_width(1),
                    ))
                    .map_err(plot_err)?;
            }
        }
        Ok(())
    }
}
