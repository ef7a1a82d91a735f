//! Figure 2: A, the E→E connection profile of one source with and without its Perlin shift; B,
//! the direction field of every E neuron with the input patch; C, the activity stream after the
//! patch input (mean rate per E neuron over non-overlapping windows).

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::canvas::{
    arrow, bold, cell_outline, colorbar, diverging, draw_cells, figure_title, grid_chart, label,
    panel, plot_rows, text, viridis,
};
use super::geometry::{displacement_density, Profile, DIRECTION_NAMES};
use super::plot_err;
use super::stream::StreamRun;
use super::style::{ANISO, FONT, GREY, LABEL_PX, TICK_PX};
use super::Figure;
use crate::network::landscape::MOVES_ROW_COL;

pub struct Fig2 {
    pub profile: Profile,
    /// Half-width of the displacement square shown in A, in grid units.
    pub profile_half: i32,
    /// σ of the E→E distance, for the caption.
    pub sigma: f64,
    /// A third caption line about the generator (e.g. the authors' fractional source row).
    pub profile_note: String,
    pub exc_side: usize,
    pub direction: Vec<Option<u8>>,
    /// none, k0..k7.
    pub direction_counts: [usize; 9],
    /// Top-left (row, col) and side of the input patch.
    pub patch: (u32, u32, u32),
    pub stream: StreamRun,
    /// Bins shown as snapshots.
    pub snapshot_bins: Vec<usize>,
    pub stream_decays: (u32, u32),
    /// Which patch input the stream run got, for the caption.
    pub trial_note: String,
}

/// Colour of direction k: eight hues around the colour wheel, so neighbouring directions have
/// neighbouring hues; `None` (no shift) is black.
pub fn direction_color(d: Option<u8>) -> RGBColor {
    match d {
        None => RGBColor(0, 0, 0),
        Some(k) => hsl_to_rgb(k as f64 / 8.0, 0.65, 0.62),
    }
}

fn hsl_to_rgb(h: f64, s: f64, l: f64) -> RGBColor {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = h.rem_euclid(1.0) * 6.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    let to = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    RGBColor(to(r), to(g), to(b))
}

impl Figure for Fig2 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (w, h) = root.dim_in_pixel();
        figure_title(
            root,
            "Figure 2 — anisotropic connectivity and the activity stream",
        )?;
        let body = root.margin(44, 0, 0, 0);
        let (top, bottom) = body.split_vertically(h * 50 / 100);
        let (a, b) = top.split_horizontally(w * 60 / 100);
        self.draw_profile(&a)?;
        self.draw_field(&b)?;
        self.draw_stream(&bottom)?;
        Ok(())
    }
}

impl Fig2 {
    fn draw_profile<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let p = &self.profile;
        let k = p.direction as usize;
        let area = panel(
            area,
            "A",
            &format!(
                "E→E connection profile of E neuron ({}, {}): {} draws, without and with its shift",
                p.source.0,
                p.source.1,
                group(p.symmetric.len())
            ),
        )?;
        let (maps, caption) = area.split_vertically(area.dim_in_pixel().1 - 72);
        let half = self.profile_half;
        let w = (2 * half + 1) as usize;
        let sym = displacement_density(&p.symmetric, half);
        let sh = displacement_density(&p.shifted, half);
        let diff: Vec<f64> = sh.iter().zip(&sym).map(|(a, b)| a - b).collect();
        let max = sym
            .iter()
            .chain(&sh)
            .copied()
            .fold(0.0, f64::max)
            .max(1e-12)
            * 100.0;
        let dmax = diff.iter().map(|d| d.abs()).fold(0.0, f64::max).max(1e-12) * 100.0;
        // Square-root colour scales: the profile falls off steeply away from the source.
        let seq = move |v: f64| viridis((v / max).max(0.0).sqrt());
        let div = move |v: f64| diverging((v / dmax).signum() * (v / dmax).abs().sqrt());
        let limit = p.side as i32 / 2 - 2;
        let (mean_sym, mean_sh) = p.paired_means(limit);
        let hf = half as f64;
        let titles = [
            format!(
                "symmetric: mean Δ = ({:+.2}, {:+.2})",
                mean_sym.0, mean_sym.1
            ),
            format!(
                "shifted {}: mean Δ = ({:+.2}, {:+.2})",
                DIRECTION_NAMES[k], mean_sh.0, mean_sh.1
            ),
            "shifted − symmetric".to_string(),
        ];
        let panels = maps.split_evenly((2, 2));
        for (i, sub) in panels.iter().take(3).enumerate() {
            let (map_area, bar) = sub.split_horizontally(sub.dim_in_pixel().0 - 84);
            label(
                &map_area,
                &titles[i],
                (map_area.dim_in_pixel().0 as i32 / 2 + 30, 4),
                &text(TICK_PX, BLACK, HPos::Center, VPos::Top),
            )?;
            let map_area = map_area.margin(30, 0, 0, 0);
            let y_desc = "Δ row (grid units)";
            let ext = (-hf - 0.5, hf + 0.5);
            let mut chart = grid_chart(&map_area, ext, ext, "Δ column (grid units)", y_desc, 5)?;
            let values: &[f64] = match i {
                0 => &sym,
                1 => &sh,
                _ => &diff,
            };
            if i < 2 {
                draw_cells(&mut chart, w, w, |r, c| seq(values[r * w + c] * 100.0))?;
            } else {
                draw_cells(&mut chart, w, w, |r, c| div(values[r * w + c] * 100.0))?;
            }
            // Chart coordinates are (Δcol, Δrow); mark the source (Δ = 0) and the shift direction.
            let at = |d: (f64, f64)| (d.1, d.0);
            let cross = |c: (f64, f64), color: RGBColor| {
                [
                    PathElement::new(
                        vec![(c.0 - 1.5, c.1), (c.0 + 1.5, c.1)],
                        color.stroke_width(2),
                    ),
                    PathElement::new(
                        vec![(c.0, c.1 - 1.5), (c.0, c.1 + 1.5)],
                        color.stroke_width(2),
                    ),
                ]
            };
            let mark = if i < 2 { WHITE } else { BLACK };
            if i > 0 {
                let (dr, dc) = MOVES_ROW_COL[k];
                let from = at((-(dr as f64) * 14.0, -(dc as f64) * 14.0));
                let to = at((-(dr as f64) * 5.0, -(dc as f64) * 5.0));
                chart
                    .draw_series(arrow(from, to, 2.0, mark.stroke_width(2)))
                    .map_err(plot_err)?;
            }
            chart
                .draw_series(cross(at((0.0, 0.0)), mark))
                .map_err(plot_err)?;
            let span = plot_rows(&chart);
            if i < 2 {
                colorbar(&bar, span, (0.0, max), "% of draws\nper cell", seq, &|v| {
                    format!("{v:.2}")
                })?;
            } else {
                colorbar(
                    &bar,
                    span,
                    (-dmax, dmax),
                    "difference\n(% points)",
                    div,
                    &|v| format!("{v:+.2}"),
                )?;
            }
        }
        self.draw_marginal(&panels[3])?;
        let lines = [
            format!("Δ = target − source on the torus (Δ row > 0 = south); cross: the source; arrow: the shift direction {} (one grid step)", DIRECTION_NAMES[k]),
            format!("each draw: distance 1 + |N(0, σ)|, σ = {}, uniform angle; means over draws with |Δ| ≤ {limit}; square-root colour scales", self.sigma),
            self.profile_note.clone(),
        ];
        for (i, l) in lines.iter().enumerate() {
            label(
                &caption,
                l,
                (caption.dim_in_pixel().0 as i32 / 2, 4 + 22 * i as i32),
                &text(TICK_PX, BLACK, HPos::Center, VPos::Top),
            )?;
        }
        Ok(())
    }

    /// The draws projected on the shift axis: the whole profile moves by one step.
    fn draw_marginal<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let p = &self.profile;
        let k = p.direction as usize;
        let (dr, dc) = MOVES_ROW_COL[k];
        let norm = ((dr * dr + dc * dc) as f64).sqrt();
        let half = p.side as i32 / 2;
        // m = d·Δ is an integer; the distance along the unit direction is m / |d|.
        let hist = |d: &[(i32, i32)]| -> Vec<(f64, f64)> {
            let span = (2 * half) as usize * 2 + 1;
            let mut h = vec![0.0; span];
            for &(r, c) in d {
                let m = dr as i32 * r + dc as i32 * c;
                h[(m + 2 * half) as usize] += 1.0;
            }
            let n = d.len().max(1) as f64;
            h.iter()
                .enumerate()
                .filter(|(_, &v)| v > 0.0)
                .map(|(i, &v)| ((i as i32 - 2 * half) as f64 / norm, v / n * 100.0))
                .collect()
        };
        let (hs, hh) = (hist(&p.symmetric), hist(&p.shifted));
        let ymax = hs.iter().chain(&hh).map(|v| v.1).fold(0.0, f64::max) * 1.1;
        let xr = self.profile_half as f64;
        label(
            area,
            &format!("draws along the shift axis ({})", DIRECTION_NAMES[k]),
            (area.dim_in_pixel().0 as i32 / 2, 4),
            &text(TICK_PX, BLACK, HPos::Center, VPos::Top),
        )?;
        let mut chart = ChartBuilder::on(&area.margin(30, 10, 10, 20))
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(-xr..xr, 0.0..ymax)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(7)
            .y_labels(5)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.1}"))
            .x_desc(format!(
                "distance along {} (grid units)",
                DIRECTION_NAMES[k]
            ))
            .y_desc("% of draws")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()
            .map_err(plot_err)?;
        let limit = p.side as i32 / 2 - 2;
        let (ms, mh) = p.paired_means(limit);
        let along = |m: (f64, f64)| (dr as f64 * m.0 + dc as f64 * m.1) / norm;
        for (h, m, color, name) in [
            (&hs, along(ms), GREY, "symmetric"),
            (&hh, along(mh), ANISO, "shifted"),
        ] {
            let pts: Vec<(f64, f64)> = h.iter().copied().filter(|v| v.0.abs() <= xr).collect();
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(plot_err)?
                .label(format!(
                    "{name}: mean {:+.2}",
                    if m.abs() < 0.005 { 0.0 } else { m }
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart
                .draw_series([PathElement::new(
                    vec![(m, 0.0), (m, ymax)],
                    color.stroke_width(1),
                )])
                .map_err(plot_err)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT, TICK_PX))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()
            .map_err(plot_err)?;
        Ok(())
    }

    fn draw_field<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let side = self.exc_side;
        let area = panel(
            area,
            "B",
            &format!("Perlin direction field of all {} E neurons", side * side),
        )?;
        let (map_area, legend) = area.split_horizontally(area.dim_in_pixel().0 - 190);
        let n = side as f64;
        let mut chart = grid_chart(
            &map_area,
            (0.0, n),
            (0.0, n),
            "column (E grid units)",
            "row (E grid units)",
            7,
        )?;
        let dir = &self.direction;
        draw_cells(&mut chart, side, side, |r, c| {
            direction_color(dir[r * side + c])
        })?;
        // Arrows on every second neuron in both axes (every neuron's colour is shown).
        let arrows = (0..side)
            .step_by(2)
            .flat_map(|r| (0..side).step_by(2).map(move |c| (r, c)))
            .filter_map(|(r, c)| {
                dir[r * side + c].map(|k| {
                    let (dr, dc) = MOVES_ROW_COL[k as usize];
                    let len = (dr as f64).hypot(dc as f64);
                    let (cx, cy) = (c as f64 + 1.0, r as f64 + 1.0);
                    let (ux, uy) = (dc as f64 / len * 0.8, dr as f64 / len * 0.8);
                    arrow(
                        (cx - ux, cy - uy),
                        (cx + ux, cy + uy),
                        0.6,
                        BLACK.mix(0.75).stroke_width(1),
                    )
                })
            });
        for a in arrows {
            chart.draw_series(a).map_err(plot_err)?;
        }
        let (pr, pc, ps) = (
            self.patch.0 as f64,
            self.patch.1 as f64,
            self.patch.2 as f64,
        );
        chart
            .draw_series([cell_outline(pr, pc, ps, ps, WHITE.stroke_width(4))])
            .map_err(plot_err)?;
        chart
            .draw_series([cell_outline(pr, pc, ps, ps, BLACK.stroke_width(2))])
            .map_err(plot_err)?;
        // Legend: one swatch per direction with its count, then "no shift".
        let y0 = 40;
        label(
            &legend,
            "direction (count)",
            (10, y0 - 30),
            &bold(TICK_PX, BLACK, HPos::Left, VPos::Top),
        )?;
        let entries = DIRECTION_NAMES
            .iter()
            .enumerate()
            .map(|(k, n)| (Some(k as u8), *n, self.direction_counts[1 + k]));
        for (k, (d, name, count)) in entries
            .chain([(None, "no shift", self.direction_counts[0])])
            .enumerate()
        {
            let y = y0 + 32 * k as i32;
            legend
                .draw(&Rectangle::new(
                    [(10, y), (36, y + 24)],
                    direction_color(d).filled(),
                ))
                .map_err(plot_err)?;
            if let Some(k) = d {
                let (dr, dc) = MOVES_ROW_COL[k as usize];
                let len = (dr as f64).hypot(dc as f64);
                let (ux, uy) = (dc as f64 / len * 10.0, dr as f64 / len * 10.0);
                let (x0, y0, x1, y1) = (
                    23.0 - ux,
                    y as f64 + 12.0 - uy,
                    23.0 + ux,
                    y as f64 + 12.0 + uy,
                );
                let (hx, hy) = (ux * 0.5, uy * 0.5);
                let p = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
                legend
                    .draw(&PathElement::new(
                        vec![p(x0, y0), p(x1, y1)],
                        BLACK.stroke_width(2),
                    ))
                    .map_err(plot_err)?;
                legend
                    .draw(&PathElement::new(
                        vec![
                            p(x1 - hx - hy, y1 - hy + hx),
                            p(x1, y1),
                            p(x1 - hx + hy, y1 - hy - hx),
                        ],
                        BLACK.stroke_width(2),
                    ))
                    .map_err(plot_err)?;
            }
            label(
                &legend,
                &format!("{name} ({count})"),
                (44, y + 12),
                &text(TICK_PX, BLACK, HPos::Left, VPos::Center),
            )?;
        }
        let y = y0 + 32 * 9 + 16;
        let notes = [
            "rows grow downwards:",
            "S = +row, E = +column",
            "outlined: input patch",
            "arrows: every 2nd",
            "neuron per axis",
        ];
        for (i, l) in notes.iter().enumerate() {
            label(
                &legend,
                l,
                (10, y + 22 * i as i32),
                &text(TICK_PX - 2, BLACK, HPos::Left, VPos::Top),
            )?;
        }
        Ok(())
    }

    fn draw_stream<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let s = &self.stream;
        let area = panel(
            area,
            "C",
            &format!(
                "Activity stream: one trial with δu = {}, δv = {} (/4096); mean rate per E neuron in {}-step windows",
                self.stream_decays.0, self.stream_decays.1, s.bin_steps
            ),
        )?;
        let (h_total, w_total) = (area.dim_in_pixel().1, area.dim_in_pixel().0);
        let (maps, trace) = area.split_vertically(h_total * 70 / 100);
        let (maps, bar) = maps.split_horizontally(w_total - 110);
        let n_snap = self.snapshot_bins.len();
        let cols = n_snap.div_ceil(2).max(1);
        let cells = maps.split_evenly((2, cols));
        let (mut bar_top, mut bar_bottom) = (i32::MAX, i32::MIN);
        let vmax = self
            .snapshot_bins
            .iter()
            .flat_map(|&b| s.rate[b].iter())
            .copied()
            .fold(0.0, f64::max)
            .max(1e-12);
        let side = s.exc_side;
        let n = side as f64;
        for (i, &b) in self.snapshot_bins.iter().enumerate() {
            let cell = &cells[i];
            let (t0, t1) = (b as u32 * s.bin_steps, (b as u32 + 1) * s.bin_steps);
            label(
                cell,
                &format!("steps {t0}–{}", t1 - 1),
                (cell.dim_in_pixel().0 as i32 / 2 + 10, 0),
                &text(TICK_PX, BLACK, HPos::Center, VPos::Top),
            )?;
            let cell = cell.margin(20, 0, 0, 0);
            let (x_desc, y_desc) = (
                if i >= cols { "column" } else { "" },
                if i % cols == 0 { "row" } else { "" },
            );
            let mut chart = grid_chart(&cell, (0.0, n), (0.0, n), x_desc, y_desc, 4)?;
            let rate = &s.rate[b];
            draw_cells(&mut chart, side, side, |r, c| {
                viridis(rate[r * side + c] / vmax)
            })?;
            let (t, b) = plot_rows(&chart);
            (bar_top, bar_bottom) = (bar_top.min(t), bar_bottom.max(b));
            let (pr, pc, ps) = (
                self.patch.0 as f64,
                self.patch.1 as f64,
                self.patch.2 as f64,
            );
            chart
                .draw_series([cell_outline(pr, pc, ps, ps, WHITE.stroke_width(2))])
                .map_err(plot_err)?;
        }
        colorbar(
            &bar,
            (bar_top, bar_bottom),
            (0.0, vmax),
            "rate\n(spikes/step)",
            move |v| viridis(v / vmax),
            &|v| format!("{v:.2}"),
        )?;
        // Population rate of every window, with the shown ones marked.
        let means = s.bin_means();
        let ymax = means.iter().copied().fold(0.0, f64::max).max(1e-6) * 1.4;
        let t_end = (means.len() as u32 * s.bin_steps) as f64;
        let mut chart = ChartBuilder::on(&trace.margin(8, 4, 10, 120))
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..t_end, 0.0..ymax)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(11)
            .y_labels(5)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.2}"))
            .x_desc("recorded step (1 step = 1 ms of chip time); shaded: the windows shown above")
            .y_desc("E rate (spikes/step)")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()
            .map_err(plot_err)?;
        let bs = s.bin_steps as f64;
        for &b in &self.snapshot_bins {
            let x0 = b as f64 * bs;
            chart
                .draw_series([Rectangle::new(
                    [(x0, 0.0), (x0 + bs, ymax)],
                    RGBColor(230, 230, 230).filled(),
                )])
                .map_err(plot_err)?;
        }
        let steps = means
            .iter()
            .enumerate()
            .flat_map(|(b, &m)| [(b as f64 * bs, m), ((b + 1) as f64 * bs, m)]);
        chart
            .draw_series(LineSeries::new(steps, ANISO.stroke_width(2)))
            .map_err(plot_err)?;
        chart
            .draw_series([Text::new(
                format!(
                    "{}; population rate per window, mean over all {} steps: {:.4} spikes/step",
                    self.trial_note, s.steps, s.mean_rate_per_step
                ),
                (t_end * 0.99, ymax * 0.97),
                text(TICK_PX, BLACK, HPos::Right, VPos::Top),
            )])
            .map_err(plot_err)?;
        Ok(())
    }
}

/// 900000 → "900,000".
fn group(n: usize) -> String {
    crate::text::group_digits(n as u64)
}
