//! `figures/sweep_NAME.png/.svg`: one panel per metric — the anisotropic network's mean ± 95 % CI
//! against the axis with its seeds as dots, the random control as a shaded band (mean ± CI).
//! Silent points are drawn as silent: a cross of their own at the panel's foot, with no line or
//! band through them (a silent chain has no value of a measure; the silence rule of
//! `crate::analysis::activity`).

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::sweep::{median_range, metric, series, sig, MetricKind, SummaryRow, METRICS};
use crate::config::{Net, Sweep};
use crate::figures::canvas::figure_title;
use crate::figures::style::{colour, font, TICK_PX};
use crate::figures::{finite_range, plot_err, Figure};

pub struct SweepFigure {
    title: String,
    x_label: String,
    /// x position and tick label of every point.
    xs: Vec<(f64, String)>,
    /// x positions are log10 of the values (network size).
    log_x: bool,
    panels: Vec<Panel>,
}

/// (centre, low, high) of one point: mean and 95 % CI, or for p-values the median and range.
type Band = (f64, f64, f64);

struct Panel {
    label: String,
    /// Per network: per point its band, the seeds' values, and whether every seed is silent.
    series: Vec<(Net, Vec<Band>, Vec<Vec<f64>>, Vec<bool>)>,
}

impl SweepFigure {
    pub fn new(sweep: &Sweep, summary: &[SummaryRow]) -> SweepFigure {
        // The x axis is the one axis with more than one value (axes of one value, such as a
        // size rule, are fixed for the whole sweep and go into the title); with several paired
        // ones (zip), the first, the others named in the axis label; with a grid of several,
        // the points are numbered.
        let varying: Vec<usize> = (0..sweep.axes.len())
            .filter(|&a| sweep.axes[a].1.len() > 1)
            .collect();
        let axis = match varying[..] {
            [a] => Some(a),
            [] if sweep.axes.len() == 1 => Some(0),
            // (If its values repeat, as the corner rows of input locations do, number them.)
            [a, ..] if sweep.def.zip && distinct(&sweep.axes[a].1) => Some(a),
            _ => None,
        };
        let paired: Vec<String> = varying
            .iter()
            .filter(|&&a| Some(a) != axis && axis.is_some())
            .map(|&a| {
                let values: Vec<String> = sweep.axes[a]
                    .1
                    .iter()
                    .map(crate::config::sweeps::show)
                    .collect();
                format!("`{}` = {}", sweep.axes[a].0, values.join(", "))
            })
            .collect();
        let numeric = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64));
        let numeric_axis =
            axis.is_some_and(|a| sweep.axes[a].1.iter().all(|v| numeric(v).is_some()));
        // Network size: neurons (E and I) on a log scale, as the size studies ask.
        let size_axis = numeric_axis && axis.is_some_and(|a| sweep.axes[a].0 == "size.side");
        let neurons = |side: f64| side * side + (side / 2.0).floor().powi(2);
        let xs: Vec<(f64, String)> = sweep
            .points
            .iter()
            .map(|p| match axis {
                Some(a) => {
                    let v = &p.values[a].1;
                    if size_axis {
                        let side = numeric(v).unwrap_or(0.0);
                        (neurons(side).log10(), format!("{} ({side})", neurons(side)))
                    } else if numeric_axis {
                        (numeric(v).unwrap_or(0.0), crate::config::sweeps::show(v))
                    } else {
                        (p.index as f64, crate::config::sweeps::show(v))
                    }
                }
                None => (p.index as f64, format!("p{}", p.index)),
            })
            .collect();
        let x_label = match axis {
            Some(a) if size_axis => format!(
                "neurons, E + I (log scale; in brackets the E grid side, `{}`)",
                sweep.axes[a].0
            ),
            Some(a) if !paired.is_empty() => {
                format!("{} (paired with {})", sweep.axes[a].0, paired.join("; "))
            }
            Some(a) => sweep.axes[a].0.clone(),
            None => sweep
                .points
                .iter()
                .map(|p| format!("p{}: {}", p.index, p.label()))
                .collect::<Vec<_>>()
                .join("; "),
        };
        let fixed: Vec<String> = sweep
            .axes
            .iter()
            .filter(|(_, values)| values.len() == 1 && sweep.axes.len() > 1)
            .map(|(k, values)| format!("{k} = {}", crate::config::sweeps::show(&values[0])))
            .collect();
        // The drive of the E neurons, where a size rule changes it (silent points keep theirs):
        // the drive at which a network stops igniting, beside its silence.
        let varies = |name: &str| {
            let means = || {
                summary
                    .iter()
                    .filter(move |r| r.metric == name)
                    .map(|r| r.stats.mean)
            };
            let (lo, hi) = means().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
            hi - lo > 1e-6 * hi.abs()
        };
        let names = METRICS
            .iter()
            .filter(|m| match m.kind {
                MetricKind::Flag => false,
                MetricKind::Drive => PLOTTED_DRIVE.contains(&m.name) && varies(m.name),
                _ => true,
            })
            .filter(|m| summary.iter().any(|r| r.metric == m.name))
            .map(|m| m.name);
        let panels = names
            .filter_map(|name| {
                let m = metric(name)?;
                let tf = |v: f64| if m.log10 { v.log10() } else { v };
                let series: Vec<_> = Net::ALL
                    .into_iter()
                    .filter_map(|net| {
                        let per_point = series(summary, name, net);
                        if per_point.is_empty() {
                            return None;
                        }
                        let stats = per_point
                            .iter()
                            .map(|r| {
                                if m.log10 {
                                    // The CI of a log makes no sense for p-values; show the median's
                                    // log and the range of the seeds instead.
                                    let logs: Vec<f64> = r.values.iter().map(|&v| tf(v)).collect();
                                    median_range(&logs)
                                } else {
                                    (r.stats.mean, r.stats.ci95.0, r.stats.ci95.1)
                                }
                            })
                            .collect();
                        let dots = per_point
                            .iter()
                            .map(|r| r.values.iter().map(|&v| tf(v)).collect())
                            .collect();
                        // A measure at a point where every seed is silent has nothing to draw.
                        let silent = per_point
                            .iter()
                            .map(|r| {
                                m.kind == MetricKind::Measure
                                    && r.silent_seeds > 0
                                    && r.silent_seeds == r.seeds.len()
                            })
                            .collect();
                        Some((net, stats, dots, silent))
                    })
                    .collect();
                let conv = if summary
                    .iter()
                    .any(|r| r.metric == name && !r.convention.is_empty())
                {
                    " (mean-centred, as the paper)".to_string()
                } else {
                    String::new()
                };
                Some(Panel {
                    label: format!("{}{conv}", m.label),
                    series,
                })
            })
            .collect();
        let fixed = if fixed.is_empty() {
            String::new()
        } else {
            format!("; {}", fixed.join(", "))
        };
        SweepFigure {
            title: format!(
                "Sweep `{}`: {} seeds per point ({} generator){fixed}",
                sweep.name,
                sweep.def.seeds,
                sweep.def.generator.as_str()
            ),
            x_label,
            xs,
            log_x: size_axis,
            panels,
        }
    }
}

/// The drive metrics a sweep's figure shows (where they vary): the E neurons' recurrent and
/// input drive relative to side 60.
const PLOTTED_DRIVE: [&str; 2] = [
    "drive_EE_relative_to_side_60",
    "drive_input_E_relative_to_side_60",
];

/// Whether no value of an axis repeats.
fn distinct(values: &[toml::Value]) -> bool {
    values
        .iter()
        .enumerate()
        .all(|(i, v)| values[..i].iter().all(|w| w != v))
}

impl Figure for SweepFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        figure_title(root, &self.title)?;
        let (w, h) = root.dim_in_pixel();
        let body = root.margin(48, 40, 10, 10);
        let n = self.panels.len().max(1);
        let cols = (n as f64).sqrt().ceil() as usize;
        let rows = n.div_ceil(cols);
        let cells = body.split_evenly((rows, cols));
        for (panel, area) in self.panels.iter().zip(&cells) {
            self.draw_panel(panel, area)?;
        }
        let legend = format!(
            "x: {}   ·   ● seeds, line: mean ± 95 % CI (p-values: median and range of seeds)   ·   × every seed silent   ·   anisotropic (blue), random control (orange band)",
            self.x_label
        );
        root.draw_text(
            &crate::text::fit(&legend, (w as usize / 9).max(40)),
            &font(TICK_PX),
            (10, h as i32 - 30),
        )
        .map_err(plot_err)?;
        Ok(())
    }
}

/// A linear f64 axis whose ticks are the sweep's points (plotters' `with_key_points` has no
/// value formatter for f64 ranges, so the mesh could not label it).
struct PointAxis {
    inner: plotters::coord::types::RangedCoordf64,
    points: Vec<f64>,
}

impl Ranged for PointAxis {
    type ValueType = f64;
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, _: Hint) -> Vec<f64> {
        self.points.clone()
    }
}

impl SweepFigure {
    fn draw_panel<DB: DrawingBackend>(&self, p: &Panel, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let xs: Vec<f64> = self.xs.iter().map(|x| x.0).collect();
        let (x0, x1) = finite_range(xs.iter().copied()).unwrap_or((0.0, 0.0));
        let pad = if self.log_x {
            ((x1 - x0) * 0.1).max(0.05)
        } else {
            ((x1 - x0) * 0.1).max(0.5)
        };
        let all: Vec<f64> = p
            .series
            .iter()
            .flat_map(|(_, s, d, _)| {
                s.iter()
                    .flat_map(|t| [t.0, t.1, t.2])
                    .chain(d.iter().flatten().copied())
            })
            .collect();
        let (lo, hi) = finite_range(all).unwrap_or((0.0, 1.0));
        let ypad = ((hi - lo) * 0.08).max(1e-9 + hi.abs() * 1e-3);
        let mut chart = ChartBuilder::on(area)
            .caption(&p.label, font(TICK_PX + 2))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(70)
            // Ticks at the points themselves: on a log axis (sizes) the points are not the
            // round numbers the mesh would pick, so it would label none of them.
            .build_cartesian_2d(
                PointAxis {
                    inner: ((x0 - pad)..(x1 + pad)).into(),
                    points: xs.clone(),
                },
                (lo - ypad)..(hi + ypad),
            )
            .map_err(plot_err)?;
        let ticks = self.xs.clone();
        chart
            .configure_mesh()
            .x_label_formatter(&|v| {
                ticks
                    .iter()
                    .find(|t| (t.0 - v).abs() < 1e-9)
                    .map(|t| t.1.clone())
                    .unwrap_or_default()
            })
            .y_labels(5)
            .y_label_formatter(&|v| sig(*v))
            .label_style(font(TICK_PX))
            .light_line_style(WHITE)
            .draw()
            .map_err(plot_err)?;
        // Random first, as a band underneath.
        for (net, stats, dots, silent) in p.series.iter().rev() {
            let c = colour(*net);
            // Silent points: a cross at the foot of the panel, the band and line stop there.
            let foot = lo - ypad * 0.5;
            for (&x, _) in xs.iter().zip(silent).filter(|(_, &s)| s) {
                chart
                    .draw_series(std::iter::once(Cross::new((x, foot), 6, c.stroke_width(3))))
                    .map_err(plot_err)?;
            }
            // Runs of consecutive points with a value: no line or band crosses a point without.
            let mut runs: Vec<Vec<(f64, (f64, f64, f64))>> = vec![vec![]];
            for (&x, &st) in xs.iter().zip(stats) {
                if st.0.is_finite() {
                    runs.last_mut().expect("a run").push((x, st));
                } else if !runs.last().expect("a run").is_empty() {
                    runs.push(vec![]);
                }
            }
            for pts in runs.iter().filter(|r| !r.is_empty()) {
                if *net == Net::Random {
                    let mut poly: Vec<(f64, f64)> = pts
                        .iter()
                        .filter(|(_, s)| s.1.is_finite())
                        .map(|(x, s)| (*x, s.1))
                        .collect();
                    poly.extend(
                        pts.iter()
                            .rev()
                            .filter(|(_, s)| s.2.is_finite())
                            .map(|(x, s)| (*x, s.2)),
                    );
                    if poly.len() >= 2 {
                        chart
                            .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.25).filled())))
                            .map_err(plot_err)?;
                    }
                } else {
                    for (x, s) in pts {
                        if s.1.is_finite() && s.2.is_finite() {
                            chart
                                .draw_series(std::iter::once(PathElement::new(
                                    vec![(*x, s.1), (*x, s.2)],
                                    c.stroke_width(2),
                                )))
                                .map_err(plot_err)?;
                        }
                    }
                }
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().map(|(x, s)| (*x, s.0)),
                        c.stroke_width(2),
                    ))
                    .map_err(plot_err)?;
            }
            let jitter = if self.log_x {
                (x1 - x0).max(0.1) * 0.015
            } else {
                (x1 - x0).max(1.0) * 0.015
            };
            for (x, seeds) in xs.iter().zip(dots) {
                let k = seeds.len().max(1) as f64;
                chart
                    .draw_series(seeds.iter().enumerate().filter(|(_, v)| v.is_finite()).map(
                        |(i, &v)| {
                            let dx = (i as f64 - (k - 1.0) / 2.0) / k * 2.0 * jitter;
                            Circle::new((x + dx, v), 3, c.mix(0.6).filled())
                        },
                    ))
                    .map_err(plot_err)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_plotted_drive_metrics_exist() {
        for name in super::PLOTTED_DRIVE {
            let m = crate::analysis::sweep::metric(name).unwrap_or_else(|| panic!("{name}"));
            assert_eq!(m.kind, super::MetricKind::Drive);
        }
    }
}
