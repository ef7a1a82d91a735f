//! Figure 3: Loihi vs NEST on the same connectivity (docs/model.md §8).
//!
//! A — E rasters of run `ks_run` of the networks case (Loihi steps; NEST in the authors' 1 ms bins
//! from the first NEST spike). B — the normalised 10×10-group rates of that run as 6×6 maps, with
//! the KS test. C — the population rate of that run over time. D — per-run mean rate (steps
//! `rate_start_step`..) and Fano factor of every run, by case and simulator; bars = mean ± SD.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::raster::draw_raster;
use super::style::{ANISO, FONT, LABEL_PX, RED, TICK_PX};
use super::{finite_range, plot_err, Figure};
use crate::analysis::nest_comparison::runs::{Case, RunOutput, RunPlan};
use crate::analysis::nest_comparison::stats::Summary;
use crate::config::Config;

const LOIHI: RGBColor = ANISO;
const NEST: RGBColor = RED;

pub struct Fig3 {
    n_steps: u32,
    n_exc: u32,
    ks_run: u32,
    rate_start: u32,
    raster_loihi: Vec<(u32, u32)>,
    raster_nest: Vec<(u32, u32)>,
    nest_origin_ms: f64,
    shares_loihi: Vec<f64>,
    shares_nest: Vec<f64>,
    per_side: usize,
    group_grid: u32,
    ks_text: Vec<String>,
    rate_loihi: Vec<f64>,
    rate_nest: Vec<f64>,
    /// (case, is NEST, mean rate, Fano) of every run, authors' binning for NEST.
    runs: Vec<(Case, bool, f64, f64)>,
}

impl Fig3 {
    pub fn new(
        cfg: &Config,
        results: &[(RunPlan, RunOutput)],
        summary: &Summary,
        n_exc: usize,
    ) -> Result<Self> {
        let ks_run = cfg.nest.ks_run;
        let out = &results
            .iter()
            .find(|(p, _)| p.case == Case::Networks && p.run == ks_run)
            .ok_or_else(|| anyhow::anyhow!("internal: no KS run"))?
            .1;
        let shares = |sim: &str, binning: &str| {
            summary
                .groups
                .iter()
                .find(|g| g.0 == sim && g.1 == binning)
                .map(|g| g.3.clone())
                .unwrap_or_default()
        };
        let ks = |conv: &str| {
            summary
                .ks
                .iter()
                .find(|k| k.binning == "authors" && k.convention == conv)
        };
        let ks_text = match (ks("paper"), ks("modern")) {
            (Some(p), Some(m)) => vec![
                format!("KS test: D = {:.4}", p.statistic),
                format!("p = {:.4} (scipy < 1.3), {:.4} (exact)", p.pvalue, m.pvalue),
            ],
            _ => Vec::new(),
        };
        let runs = summary
            .per_series
            .iter()
            .filter(|s| s.binning != "fixed_origin")
            .map(|s| (s.case, s.simulator == "nest", s.mean_rate, s.fano))
            .collect();
        Ok(Fig3 {
            n_steps: cfg.nest.loihi_steps,
            n_exc: n_exc as u32,
            ks_run,
            rate_start: cfg.nest.rate_start_step,
            raster_loihi: out.loihi.marks.iter().map(|&(s, n)| (s, n)).collect(),
            raster_nest: out.nest_authors.marks.clone(),
            nest_origin_ms: out.nest_authors.origin_ms,
            shares_loihi: shares("loihi", "step"),
            shares_nest: shares("nest", "authors"),
            per_side: summary.groups_per_side,
            group_grid: cfg.nest.group_grid_units,
            ks_text,
            rate_loihi: out.loihi.rate_per_step(n_exc),
            rate_nest: out.nest_authors.rate_per_step(n_exc),
            runs,
        })
    }
}

impl Figure for Fig3 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (w, h) = root.dim_in_pixel();
        let (top, bottom) = root.split_vertically(h / 2);
        let (a, b) = top.split_horizontally(w * 2 / 3);
        let a = a.split_evenly((1, 2));
        self.raster(
            &a[0],
            &format!("A  Loihi, networks run {}", self.ks_run),
            &self.raster_loihi,
            "step after input",
            LOIHI,
        )?;
        let nest_title = format!("NEST, 1 ms bins from {:.0} ms", self.nest_origin_ms);
        self.raster(
            &a[1],
            &nest_title,
            &self.raster_nest,
            "bin after first spike",
            NEST,
        )?;
        self.group_maps(&b)?;
        let (c, d) = bottom.split_horizontally(w / 2);
        self.rate_course(&c)?;
        let d = d.split_evenly((1, 2));
        self.run_points(
            &d[0],
            "D  mean rate (runs)",
            "spikes / neuron / step",
            |r| r.2,
        )?;
        self.run_points(&d[1], "Fano factor (runs)", "Fano factor", |r| r.3)?;
        Ok(())
    }
}

fn viridis(t: f64) -> RGBColor {
    const ANCHORS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl Fig3 {
    fn raster<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        title: &str,
        spikes: &[(u32, u32)],
        x_desc: &str,
        color: RGBColor,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let mut chart = ChartBuilder::on(area)
            .caption(title, (FONT, LABEL_PX))
            .margin(8)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..self.n_steps as f64, 0f64..self.n_exc as f64)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_desc)
            .y_desc("E neuron")
            .x_labels(6)
            .y_labels(5)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, TICK_PX + 2))
            .draw()
            .map_err(plot_err)?;
        draw_raster(
            &mut chart,
            spikes.iter().copied(),
            self.n_steps,
            self.n_exc,
            color,
        )
    }

    fn group_maps<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (_, h) = area.dim_in_pixel();
        let titled = area
            .titled("B  group rates (share of total)", (FONT, LABEL_PX))
            .map_err(plot_err)?;
        let (maps, legend) = titled.split_vertically(h * 3 / 5);
        let maps = maps.split_evenly((1, 2));
        let vmax = self
            .shares_loihi
            .iter()
            .chain(&self.shares_nest)
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let n = self.per_side as f64;
        for (k, (name, shares)) in [("Loihi", &self.shares_loihi), ("NEST", &self.shares_nest)]
            .into_iter()
            .enumerate()
        {
            let mut chart = ChartBuilder::on(&maps[k])
                .caption(name, (FONT, TICK_PX + 2))
                .margin(6)
                .x_label_area_size(20)
                .y_label_area_size(24)
                .build_cartesian_2d(0f64..n, 0f64..n)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(0)
                .y_labels(0)
                .x_desc("col")
                .y_desc("row")
                .axis_desc_style((FONT, TICK_PX))
                .draw()
                .map_err(plot_err)?;
            chart
                .draw_series(shares.iter().enumerate().map(|(g, &v)| {
                    let (r, c) = ((g / self.per_side) as f64, (g % self.per_side) as f64);
                    // Group row 0 (grid rows 0..9) at the top, as the grid is usually drawn.
                    Rectangle::new(
                        [(c, n - r), (c + 1.0, n - r - 1.0)],
                        viridis(v / vmax).filled(),
                    )
                }))
                .map_err(plot_err)?;
        }
        let font = (FONT, TICK_PX).into_font();
        let (lw, _) = legend.dim_in_pixel();
        let (x0, x1) = (20i32, lw as i32 - 20);
        for x in x0..x1 {
            let t = (x - x0) as f64 / (x1 - x0) as f64;
            legend
                .draw(&Rectangle::new([(x, 8), (x + 1, 24)], viridis(t).filled()))
                .map_err(plot_err)?;
        }
        legend
            .draw(&Text::new("0", (x0, 28), font.clone()))
            .map_err(plot_err)?;
        let max_label = format!("{vmax:.4}");
        legend
            .draw(&Text::new(max_label, (x1 - 48, 28), font.clone()))
            .map_err(plot_err)?;
        legend
            .draw(&Text::new(
                "share of the summed group rate",
                (x0 + 60, 28),
                font.clone(),
            ))
            .map_err(plot_err)?;
        for (k, line) in self.ks_text.iter().enumerate() {
            legend
                .draw(&Text::new(
                    line.clone(),
                    (x0, 56 + 22 * k as i32),
                    font.clone(),
                ))
                .map_err(plot_err)?;
        }
        let caption = format!(
            "{} groups of {g} x {g} E neurons, each map sums to 1",
            self.shares_loihi.len(),
            g = self.group_grid
        );
        legend
            .draw(&Text::new(
                caption,
                (x0, 56 + 22 * self.ks_text.len() as i32),
                font,
            ))
            .map_err(plot_err)?;
        Ok(())
    }

    fn rate_course<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let ymax = self
            .rate_loihi
            .iter()
            .chain(&self.rate_nest)
            .copied()
            .fold(0.0, f64::max)
            .max(1e-3)
            * 1.1;
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("C  population rate, networks run {}", self.ks_run),
                (FONT, LABEL_PX),
            )
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..self.n_steps as f64, 0f64..ymax)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_desc("step / 1 ms bin")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc("spikes / neuron / step")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, TICK_PX + 2))
            .draw()
            .map_err(plot_err)?;
        let start = self.rate_start as f64;
        chart
            .draw_series(DashedLineSeries::new(
                [(start, 0.0), (start, ymax)],
                6,
                4,
                BLACK.mix(0.5).stroke_width(1),
            ))
            .map_err(plot_err)?;
        chart
            .draw_series([Text::new(
                "mean-rate window →",
                (start + 4.0, ymax * 0.97),
                (FONT, TICK_PX).into_font(),
            )])
            .map_err(plot_err)?;
        for (name, series, color) in [
            ("Loihi", &self.rate_loihi, LOIHI),
            ("NEST", &self.rate_nest, NEST),
        ] {
            chart
                .draw_series(LineSeries::new(
                    series.iter().enumerate().map(|(k, &r)| (k as f64, r)),
                    color.stroke_width(1),
                ))
                .map_err(plot_err)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, TICK_PX))
            .draw()
            .map_err(plot_err)?;
        Ok(())
    }

    fn run_points<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        title: &str,
        y_desc: &str,
        value: impl Fn(&(Case, bool, f64, f64)) -> f64,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (lo, hi) = finite_range(self.runs.iter().map(&value)).unwrap_or((0.0, 1.0));
        let pad = ((hi - lo) * 0.15).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .caption(title, (FONT, LABEL_PX))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.7f64..4.7, (lo - pad)..(hi + pad))
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE)
            .x_labels(0)
            .y_desc(y_desc)
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, TICK_PX + 2))
            .draw()
            .map_err(plot_err)?;
        for (case, base) in [(Case::Locations, 0.0), (Case::Networks, 3.0)] {
            for (nest, color) in [(false, LOIHI), (true, NEST)] {
                let x = base + if nest { 1.0 } else { 0.0 };
                let v: Vec<f64> = self
                    .runs
                    .iter()
                    .filter(|r| r.0 == case && r.1 == nest)
                    .map(&value)
                    .collect();
                // Deterministic spread of the points so that equal values stay visible.
                chart
                    .draw_series(v.iter().enumerate().map(|(i, &y)| {
                        let dx = (i as f64 / v.len().max(1) as f64 - 0.5) * 0.4;
                        Circle::new((x + dx, y), 3, color.mix(0.7).filled())
                    }))
                    .map_err(plot_err)?;
                let m = v.iter().sum::<f64>() / v.len() as f64;
                let sd = (v.iter().map(|y| (y - m) * (y - m)).sum::<f64>() / v.len() as f64).sqrt();
                if m.is_finite() {
                    // Mean (tick) ± SD (whisker) beside the points.
                    let xb = x + 0.35;
                    let lines = [
                        vec![(xb, m - sd), (xb, m + sd)],
                        vec![(xb - 0.08, m - sd), (xb + 0.08, m - sd)],
                        vec![(xb - 0.08, m + sd), (xb + 0.08, m + sd)],
                        vec![(xb - 0.15, m), (xb + 0.15, m)],
                    ];
                    chart
                        .draw_series(
                            lines
                                .into_iter()
                                .map(|l| PathElement::new(l, BLACK.stroke_width(2))),
                        )
                        .map_err(plot_err)?;
                }
            }
            let label_y = hi + pad * 0.45;
            chart
                .draw_series([Text::new(
                    case.as_str(),
                    (base - 0.3, label_y),
                    (FONT, TICK_PX).into_font(),
                )])
                .map_err(plot_err)?;
        }
        Ok(())
    }
}
