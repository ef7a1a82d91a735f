//! Figures 5 A–C and S2 (docs/model.md §7): spike rasters of three trials with the population rate,
//! the pairwise trial differences, the PC1–PC2 trajectories, and E vs pool rasters.

use anyhow::Result;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::config::Net;
use crate::figures::raster::draw_density_raster;
use crate::figures::style::{colour, FONT, LABEL_PX, TICK_PX, TITLE_PX};
use crate::figures::{finite_range, plot_err, Figure};
use crate::table::Table;

/// Blank columns between concatenated trials, as the notebook's `concatenateSpikes` (#cell6).
const GAP_STEPS: u32 = 20;

/// What the figures need of one network.
pub struct NetSpikes {
    pub net: Net,
    pub n_exc: u32,
    pub n_pool: u32,
    pub exc: Vec<(u16, u32, u32)>,
    pub pool: Vec<(u16, u32, u32)>,
    pub rates: Table,
    pub summary: Table,
    pub pca: Table,
}

fn title(net: Net) -> &'static str {
    match net {
        Net::Anisotropic => "Anisotropic network",
        Net::Random => "Random network",
    }
}

/// Column of (trial, step) in the concatenated raster, or None outside the shown window.
fn concat_x(trials: &[u16], steps: u32, trial: u16, step: u32) -> Option<u32> {
    let k = trials.iter().position(|&t| t == trial)? as u32;
    (step < steps).then_some(k * (steps + GAP_STEPS) + step)
}

fn concat_width(trials: &[u16], steps: u32) -> u32 {
    (trials.len() as u32 * (steps + GAP_STEPS))
        .saturating_sub(GAP_STEPS)
        .max(1)
}

fn trial_label(trials: &[u16]) -> String {
    trials
        .iter()
        .map(|t| t.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Draws a polyline as separate two-point segments: plotters joins thick polylines with mitres,
/// which shoot far out of the chart at sharp turns of a noisy trajectory.
fn draw_segments<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: &[(f64, f64)],
    style: ShapeStyle,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .draw_series(
            points
                .windows(2)
                .map(|w| PathElement::new(vec![w[0], w[1]], style)),
        )
        .map_err(plot_err)?;
    Ok(())
}

/// One raster panel of the concatenated trials.
fn raster_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    spikes: &[(u16, u32, u32)],
    n_neurons: u32,
    (trials, steps): (&[u16], u32),
    color: RGBColor,
    x_desc: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let width = concat_width(trials, steps);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, TITLE_PX * 4 / 5))
        .margin(8)
        .x_label_area_size(if x_desc.is_empty() { 24 } else { 44 })
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..width as f64, 0f64..n_neurons as f64)
        .map_err(plot_err)?;
    let pts = spikes
        .iter()
        .filter_map(|&(t, s, n)| concat_x(trials, steps, t, s).map(|x| (x, n)));
    draw_density_raster(&mut chart, pts, width, n_neurons, color)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_desc)
        .y_desc("neuron")
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, LABEL_PX))
        .y_labels(5)
        .x_labels(8)
        .x_label_formatter(&|x| format!("{:.0}", x))
        .y_label_formatter(&|y| format!("{:.0}", y))
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// Fig. 5A: per network, the E raster of the shown trials and the population rate below.
pub struct Fig5Rasters<'a> {
    pub nets: &'a [NetSpikes],
    pub trials: &'a [u16],
    pub steps: u32,
}

impl Figure for Fig5Rasters<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let rows = root.split_evenly((self.nets.len(), 1));
        for (net, area) in self.nets.iter().zip(&rows) {
            let h = area.dim_in_pixel().1;
            let (top, bottom) = area.split_vertically(h * 64 / 100);
            let caption = format!(
                "{} — E spikes, trials {} (shade: share of neurons spiking)",
                title(net.net),
                trial_label(self.trials)
            );
            raster_panel(
                &top,
                &caption,
                &net.exc,
                net.n_exc,
                (self.trials, self.steps),
                colour(net.net),
                "",
            )?;
            rate_panel(&bottom, net, self.trials, self.steps)?;
        }
        Ok(())
    }
}

fn rate_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    net: &NetSpikes,
    trials: &[u16],
    steps: u32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (trial, step, pop, rate) = (
        net.rates.u32s("trial")?,
        net.rates.u32s("step")?,
        net.rates.strs("population")?,
        net.rates.f64s("rate_per_step")?,
    );
    let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new(); trials.len()];
    for i in 0..rate.len() {
        if pop[i] != "E" {
            continue;
        }
        if let (Some(k), Some(x)) = (
            trials.iter().position(|&t| t as u32 == trial[i]),
            concat_x(trials, steps, trial[i] as u16, step[i]),
        ) {
            segments[k].push((x as f64, rate[i]));
        }
    }
    let top = segments
        .iter()
        .flatten()
        .map(|p| p.1)
        .fold(0.0f64, f64::max)
        .max(0.05)
        * 1.1;
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..concat_width(trials, steps) as f64, 0f64..top)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc(format!(
            "time step (trials {} concatenated, {GAP_STEPS}-step gaps)",
            trial_label(trials)
        ))
        .y_desc("rate (spikes/step)")
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, LABEL_PX))
        .y_labels(4)
        .x_labels(8)
        .x_label_formatter(&|x| format!("{:.0}", x))
        .draw()
        .map_err(plot_err)?;
    for seg in segments {
        draw_segments(&mut chart, &seg, colour(net.net).stroke_width(2))?;
    }
    Ok(())
}

/// Fig. 5B: mean ± SD over the 300 trial pairs of the trial difference, both networks.
pub struct Fig5TrialDifferences<'a> {
    pub nets: &'a [NetSpikes],
    pub max_step: u32,
}

impl Figure for Fig5TrialDifferences<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let mut series = Vec::new();
        for net in self.nets {
            let (step, mean, sd) = (
                net.summary.u32s("step")?,
                net.summary.f64s("mean")?,
                net.summary.f64s("sd")?,
            );
            let rows: Vec<(f64, f64, f64)> = (0..step.len())
                .filter(|&i| step[i] <= self.max_step && mean[i].is_finite())
                .map(|i| (step[i] as f64, mean[i], sd[i]))
                .collect();
            series.push((net.net, rows));
        }
        let x_max = series
            .iter()
            .flat_map(|s| s.1.iter().map(|r| r.0))
            .fold(1.0f64, f64::max);
        let y_max = series
            .iter()
            .flat_map(|s| s.1.iter().map(|r| r.1 + r.2))
            .fold(0.5f64, f64::max);
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Differences between trials (mean ± SD over trial pairs)",
                (FONT, TITLE_PX),
            )
            .margin(20)
            .x_label_area_size(56)
            .y_label_area_size(80)
            .build_cartesian_2d(0f64..x_max, 0f64..y_max)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("time step")
            .y_desc("difference between trials, Σ|b_i − b_j| / Σ(b_i + b_j)")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .light_line_style(WHITE)
            .x_label_formatter(&|x| format!("{:.0}", x))
            .y_label_formatter(&|y| format!("{:.2}", y))
            .draw()
            .map_err(plot_err)?;
        for (net, rows) in &series {
            let c = colour(*net);
            let band: Vec<(f64, f64)> = rows
                .iter()
                .map(|r| (r.0, r.1 + r.2))
                .chain(rows.iter().rev().map(|r| (r.0, (r.1 - r.2).max(0.0))))
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(band, c.mix(0.3).filled())))
                .map_err(plot_err)?;
            chart
                .draw_series(LineSeries::new(
                    rows.iter().map(|r| (r.0, r.1)),
                    c.stroke_width(3),
                ))
                .map_err(plot_err)?
                .label(title(*net))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FONT, LABEL_PX))
            .draw()
            .map_err(plot_err)?;
        Ok(())
    }
}

/// Fig. 5C: PC1–PC2 trajectories of every trial (one panel per network) for one PCA variant.
pub struct FigPcaTrajectories<'a> {
    pub nets: &'a [NetSpikes],
    pub variant: &'a str,
}

/// `[trial] -> (pc1 series, pc2 series or empty)` of one variant.
fn trajectories(pca: &Table, variant: &str) -> Result<Vec<(Vec<f64>, Vec<f64>)>> {
    let (v, trial, bin, comp, score) = (
        pca.strs("variant")?,
        pca.u32s("trial")?,
        pca.u32s("bin")?,
        pca.u32s("component")?,
        pca.f64s("score")?,
    );
    let mut out: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    for i in 0..score.len() {
        if v[i] != variant || comp[i] > 2 {
            continue;
        }
        let t = trial[i] as usize;
        if out.len() <= t {
            out.resize(t + 1, (Vec::new(), Vec::new()));
        }
        let series = if comp[i] == 1 {
            &mut out[t].0
        } else {
            &mut out[t].1
        };
        if series.len() <= bin[i] as usize {
            series.resize(bin[i] as usize + 1, f64::NAN);
        }
        series[bin[i] as usize] = score[i];
    }
    Ok(out)
}

fn padded_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let Some((lo, hi)) = finite_range(values) else {
        return -1.0..1.0;
    };
    let pad = ((hi - lo) * 0.06).max(1e-6);
    lo - pad..hi + pad
}

/// Decimals that keep about six ticks over `r` distinct.
fn tick_digits(r: &std::ops::Range<f64>) -> usize {
    (1.0 - (r.end - r.start).log10().floor()).clamp(0.0, 6.0) as usize
}

impl Figure for FigPcaTrajectories<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let label = if self.variant == "per_trial" {
            "PCA of each trial"
        } else {
            "one PCA of all trials"
        };
        let (head, body) = root.split_vertically(44);
        head.draw(&Text::new(
            format!("PC1–PC2 trajectories of all trials ({label}, 10-step bins)"),
            (20, 10),
            (FONT, TITLE_PX).into_font(),
        ))
        .map_err(plot_err)?;
        let panels = body.split_evenly((1, self.nets.len()));
        for (net, area) in self.nets.iter().zip(&panels) {
            let traj = trajectories(&net.pca, self.variant)?;
            let one_component = traj.iter().all(|t| t.1.is_empty());
            // With a single component the trajectory is PC1 over the bins.
            let xy: Vec<Vec<(f64, f64)>> = traj
                .iter()
                .map(|(pc1, pc2)| {
                    if one_component {
                        pc1.iter()
                            .enumerate()
                            .map(|(b, &v)| (b as f64, v))
                            .collect()
                    } else {
                        pc1.iter().copied().zip(pc2.iter().copied()).collect()
                    }
                })
                .collect();
            let xr = padded_range(xy.iter().flatten().map(|p| p.0));
            let yr = padded_range(xy.iter().flatten().map(|p| p.1));
            let (xd_digits, yd_digits) = (tick_digits(&xr), tick_digits(&yr));
            let mut chart = ChartBuilder::on(area)
                .caption(title(net.net), (FONT, LABEL_PX + 2))
                .margin(16)
                .x_label_area_size(50)
                .y_label_area_size(70)
                .build_cartesian_2d(xr, yr)
                .map_err(plot_err)?;
            let (xd, yd) = if one_component {
                ("bin", "PC1 (spikes/step)")
            } else {
                ("PC1 (spikes/step)", "PC2 (spikes/step)")
            };
            chart
                .configure_mesh()
                .x_desc(xd)
                .y_desc(yd)
                .label_style((FONT, TICK_PX))
                .axis_desc_style((FONT, LABEL_PX))
                .light_line_style(WHITE)
                .x_labels(6)
                .y_labels(6)
                .x_label_formatter(&|x| format!("{:.*}", xd_digits, x))
                .y_label_formatter(&|y| format!("{:.*}", yd_digits, y))
                .draw()
                .map_err(plot_err)?;
            let c = colour(net.net);
            for line in &xy {
                draw_segments(&mut chart, line, c.mix(0.55).stroke_width(2))?;
                // Start of each trajectory marked, so the direction of time is visible.
                if let Some(&p) = line.first() {
                    chart
                        .draw_series(std::iter::once(Circle::new(p, 4, BLACK.filled())))
                        .map_err(plot_err)?;
                }
            }
        }
        Ok(())
    }
}

/// Fig. S2: E rasters next to pool rasters of the same trials, both networks.
pub struct FigS2Rasters<'a> {
    pub nets: &'a [NetSpikes],
    pub trials: &'a [u16],
    pub steps: u32,
}

impl Figure for FigS2Rasters<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let rows = root.split_evenly((self.nets.len(), 1));
        let x_desc = format!(
            "time step (trials {} concatenated)",
            trial_label(self.trials)
        );
        for (net, area) in self.nets.iter().zip(&rows) {
            let (left, right) = area.split_horizontally(area.dim_in_pixel().0 / 2);
            let c = colour(net.net);
            raster_panel(
                &left,
                &format!("{} — E neurons", title(net.net)),
                &net.exc,
                net.n_exc,
                (self.trials, self.steps),
                c,
                &x_desc,
            )?;
            raster_panel(
                &right,
                &format!("{} — pool neurons", title(net.net)),
                &net.pool,
                net.n_pool,
                (self.trials, self.steps),
                c,
                &x_desc,
            )?;
        }
        Ok(())
    }
}
