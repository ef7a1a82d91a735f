//! Figure 6: the read-out. A — NRMSE (mean ± population SD over 7 trajectories × 3 dimensions)
//! of both tasks, both networks, both read-outs; B — x, y, z of one trajectory over time with
//! target, prediction and Savitzky–Golay-smoothed prediction; C — the same trajectory in 3-D,
//! target against the smoothed prediction.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::{self, font, LABEL_PX, TICK_PX};
use super::{plot_err, Figure};

/// One time series of a read-out output on the test trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub target: Vec<f64>,
    pub prediction: Vec<f64>,
    pub smoothed: Vec<f64>,
}

/// One bar of panel A.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// 0 representation, 1 generalisation.
    pub task: usize,
    /// 0 anisotropic, 1 random.
    pub network: usize,
    /// 0 reservoir, 1 pool.
    pub readout: usize,
    pub mean: f64,
    pub sd: f64,
}

pub struct Fig6 {
    pub bars: Vec<Bar>,
    /// e.g. "hide, generalisation task, anisotropic pool".
    pub example_label: String,
    /// x, y, z of the example.
    pub example: [Series; 3],
    pub example_nrmse: [f64; 3],
    /// Colour of the example's network.
    pub example_colour: RGBColor,
}

pub const TASKS: [&str; 2] = ["representation", "generalisation"];
pub const NETWORKS: [&str; 2] = ["anisotropic", "random"];
pub const READOUTS: [&str; 2] = ["reservoir", "pool"];
pub const NET_COLOURS: [RGBColor; 2] = [style::ANISO, style::RANDOM];

/// `c` mixed with white (pool bars are drawn light with a solid outline).
pub fn light(c: RGBColor) -> RGBColor {
    let mix = |v: u8| ((v as u16 + 2 * 255) / 3) as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    let pad = ((hi - lo) * 0.08).max(1e-6);
    (lo - pad, hi + pad)
}

/// Target (thick grey), prediction (thin, network colour) and smoothed prediction (dashed
/// black) of one output over time.
pub fn draw_series_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    s: &Series,
    colour: RGBColor,
    legend: bool,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let n = s.target.len() as f64;
    let (lo, hi) = bounds(
        s.target
            .iter()
            .chain(&s.prediction)
            .chain(&s.smoothed)
            .copied(),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(title, font(TICK_PX + 2))
        .margin(6)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(0f64..n, lo..hi)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("time step")
        .y_desc(y_label)
        .x_labels(6)
        .y_labels(4)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.3}"))
        .label_style(font(TICK_PX))
        .axis_desc_style(font(TICK_PX))
        .light_line_style(WHITE)
        .draw()
        .map_err(plot_err)?;
    let pts = |v: &[f64]| {
        v.iter()
            .enumerate()
            .map(|(i, &y)| (i as f64, y))
            .collect::<Vec<_>>()
    };
    chart
        .draw_series(LineSeries::new(pts(&s.target), style::GREY.stroke_width(5)))
        .map_err(plot_err)?
        .label("target")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], style::GREY.stroke_width(5)));
    chart
        .draw_series(LineSeries::new(pts(&s.prediction), colour.stroke_width(1)))
        .map_err(plot_err)?
        .label("prediction")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(1)));
    chart
        .draw_series(DashedLineSeries::new(
            pts(&s.smoothed),
            6,
            4,
            BLACK.stroke_width(2),
        ))
        .map_err(plot_err)?
        .label("smoothed prediction")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(style::GREY)
            .label_font(font(TICK_PX - 2))
            .draw()
            .map_err(plot_err)?;
    }
    Ok(())
}

impl Fig6 {
    fn draw_bars<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let pos = |b: &Bar| (b.task * 5 + b.network * 2 + b.readout) as f64 + 0.5;
        let top = self.bars.iter().map(|b| b.mean + b.sd).fold(0.0, f64::max) * 1.18;
        let mut chart = ChartBuilder::on(area)
            .caption(
                "A   NRMSE on the test trial (mean ± SD over 21 outputs)",
                font(LABEL_PX),
            )
            .margin(8)
            .x_label_area_size(58)
            .y_label_area_size(64)
            .build_cartesian_2d(-0.3f64..9.3, 0f64..top)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("NRMSE")
            .y_labels(6)
            .label_style(font(TICK_PX))
            .axis_desc_style(font(LABEL_PX))
            .light_line_style(WHITE)
            .draw()
            .map_err(plot_err)?;
        for b in &self.bars {
            let (x, c) = (pos(b), NET_COLOURS[b.network]);
            let fill = if b.readout == 0 { c } else { light(c) };
            chart
                .draw_series([Rectangle::new(
                    [(x - 0.42, 0.0), (x + 0.42, b.mean)],
                    fill.filled(),
                )])
                .map_err(plot_err)?;
            chart
                .draw_series([Rectangle::new(
                    [(x - 0.42, 0.0), (x + 0.42, b.mean)],
                    c.stroke_width(2),
                )])
                .map_err(plot_err)?;
            let (lo, hi) = ((b.mean - b.sd).max(0.0), b.mean + b.sd);
            let whisker = BLACK.stroke_width(2);
            chart
                .draw_series([PathElement::new([(x, lo), (x, hi)], whisker)])
                .map_err(plot_err)?;
            for y in [lo, hi] {
                chart
                    .draw_series([PathElement::new([(x - 0.15, y), (x + 0.15, y)], whisker)])
                    .map_err(plot_err)?;
            }
            let label = if b.mean < 0.01 {
                format!("{:.4}", b.mean)
            } else {
                format!("{:.3}", b.mean)
            };
            let (px, py) = chart.backend_coord(&(x, hi));
            root.draw(&Text::new(label, (px - 18, py - 18), font(TICK_PX - 4)))
                .map_err(plot_err)?;
        }
        // Group labels under the axis: the network under each pair, the task under each group.
        for (task, task_name) in TASKS.iter().enumerate() {
            for (net, short) in ["aniso.", "random"].iter().enumerate() {
                let (px, py) = chart.backend_coord(&((task * 5 + net * 2) as f64 + 1.0, 0.0));
                root.draw(&Text::new(*short, (px - 22, py + 6), font(TICK_PX)))
                    .map_err(plot_err)?;
            }
            let (px, py) = chart.backend_coord(&((task * 5) as f64 + 2.0, 0.0));
            root.draw(&Text::new(*task_name, (px - 62, py + 28), font(LABEL_PX)))
                .map_err(plot_err)?;
        }
        // Legend: read-out by fill, network by colour.
        let (lx, ly) = chart.backend_coord(&(-0.1, top));
        for (i, (net, ro)) in [(0, 0), (0, 1), (1, 0), (1, 1)].into_iter().enumerate() {
            let (x, y) = (lx + 8, ly + 8 + 22 * i as i32);
            let c = NET_COLOURS[net];
            let fill = if ro == 0 { c } else { light(c) };
            root.draw(&Rectangle::new([(x, y), (x + 18, y + 14)], fill.filled()))
                .map_err(plot_err)?;
            root.draw(&Rectangle::new(
                [(x, y), (x + 18, y + 14)],
                c.stroke_width(2),
            ))
            .map_err(plot_err)?;
            let text = format!("{} {}", NETWORKS[net], READOUTS[ro]);
            root.draw(&Text::new(text, (x + 24, y - 1), font(TICK_PX - 2)))
                .map_err(plot_err)?;
        }
        Ok(())
    }

    fn draw_3d<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let [x, y, z] = &self.example;
        let range = |s: &Series| {
            let (lo, hi) = bounds(s.target.iter().chain(&s.smoothed).copied());
            lo..hi
        };
        let (rx, ry, rz) = (range(x), range(y), range(z));
        // The front x axis ends where the depth (y) axis ends: leave the last x tick unlabelled.
        let x_last = rx.end - 0.15 * (rx.end - rx.start);
        let x_ticks = move |v: &f64| {
            if *v > x_last {
                String::new()
            } else {
                format!("{v:.2}")
            }
        };
        let mut chart = ChartBuilder::on(area)
            .caption(
                "C   3-D path: target and smoothed prediction",
                font(LABEL_PX),
            )
            .margin(12)
            .build_cartesian_3d(rx.clone(), rz.clone(), ry.clone())
            .map_err(plot_err)?;
        chart.with_projection(|mut p| {
            p.yaw = 0.65;
            p.pitch = 0.35;
            p.scale = 0.78;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .label_style(font(TICK_PX - 4))
            .x_labels(4)
            .y_labels(4)
            .z_labels(4)
            .x_formatter(&x_ticks)
            .y_formatter(&|v| format!("{v:.2}"))
            .z_formatter(&|v| format!("{v:.3}"))
            .light_grid_style(RGBColor(235, 235, 235))
            .bold_grid_style(RGBColor(210, 210, 210))
            .draw()
            .map_err(plot_err)?;
        // Plot axes: horizontal x, vertical z (up, as the robot's), depth y.
        let path = |i: usize, pick: fn(&Series) -> &Vec<f64>| (pick(x)[i], pick(z)[i], pick(y)[i]);
        let n = x.target.len();
        chart
            .draw_series(LineSeries::new(
                (0..n).map(|i| path(i, |s| &s.target)),
                style::GREY.stroke_width(5),
            ))
            .map_err(plot_err)?
            .label("target")
            .legend(|(a, b)| PathElement::new([(a, b), (a + 20, b)], style::GREY.stroke_width(5)));
        let colour = self.example_colour;
        chart
            .draw_series(LineSeries::new(
                (0..n).map(|i| path(i, |s| &s.smoothed)),
                colour.stroke_width(2),
            ))
            .map_err(plot_err)?
            .label("smoothed prediction")
            .legend(move |(a, b)| PathElement::new([(a, b), (a + 20, b)], colour.stroke_width(2)));
        chart
            .draw_series([Circle::new(path(0, |s| &s.target), 5, BLACK.filled())])
            .map_err(plot_err)?
            .label("start")
            .legend(|(a, b)| Circle::new((a + 10, b), 4, BLACK.filled()));
        // Axis names beside the tick labels (plotters' 3-D axes have no titles): x along the
        // front edge, y along the right-hand depth edge, z above the front vertical edge.
        let mid = |r: &std::ops::Range<f64>| (r.start + r.end) / 2.0;
        let beyond = |r: &std::ops::Range<f64>, f: f64| r.end + f * (r.end - r.start);
        let names = [
            ("x [m]", (mid(&rx), rz.start, beyond(&ry, 0.35))),
            ("y [m]", (beyond(&rx, 0.3), rz.start, mid(&ry))),
            (
                "z [m]",
                (rx.start - 0.42 * (rx.end - rx.start), mid(&rz), ry.end),
            ),
        ];
        for (name, at) in names {
            chart
                .draw_series([Text::new(name, at, font(TICK_PX))])
                .map_err(plot_err)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(style::GREY)
            .label_font(font(TICK_PX - 2))
            .draw()
            .map_err(plot_err)?;
        Ok(())
    }
}

impl Figure for Fig6 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (w, h) = root.dim_in_pixel();
        let (left, right) = root.split_horizontally(w * 47 / 100);
        let (a, c) = left.split_vertically(h / 2);
        self.draw_bars(root, &a)?;
        self.draw_3d(&c)?;
        let (header, panels) = right.split_vertically(34);
        header
            .draw(&Text::new(
                format!("B   {}", self.example_label),
                (10, 6),
                font(LABEL_PX),
            ))
            .map_err(plot_err)?;
        for (d, area) in panels.split_evenly((3, 1)).iter().enumerate() {
            let dim = ["x", "y", "z"][d];
            let title = format!("{dim}: NRMSE {:.4}", self.example_nrmse[d]);
            draw_series_panel(
                area,
                &title,
                &format!("{dim} [m]"),
                &self.example[d],
                self.example_colour,
                d == 0,
            )?;
        }
        Ok(())
    }
}
