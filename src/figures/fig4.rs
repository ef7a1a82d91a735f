//! Figure 4: the trial protocol (`docs/model.md` §4, §6.1). A, one trial block: reset, the
//! input step, the unrecorded relaxation and the recorded window; B, the read-out bins (forward
//! windows of `bin_steps` over the recorded steps); C, the session of 25 blocks, each omitting one
//! patch neuron.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::canvas::{arrow, bold, figure_title, label, panel, text};
use super::plot_err;
use super::style::{ANISO, FONT, GREY, LABEL_PX, RED, TICK_PX};
use super::Figure;
use crate::sim::protocol::ProtocolParams;

pub struct Fig4 {
    pub protocol: ProtocolParams,
    pub bin_steps: u32,
    pub n_bins: u32,
    /// Per trial, the omitted neurons as patch indices (row-major in the patch).
    pub omitted: Vec<Vec<u32>>,
}

const RESET: RGBColor = RGBColor(190, 190, 190);
const RELAX: RGBColor = RGBColor(250, 212, 150);
const RECORDED: RGBColor = RGBColor(160, 200, 232);

impl Figure for Fig4 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (_, h) = root.dim_in_pixel();
        figure_title(root, "Figure 4 — trial protocol")?;
        let body = root.margin(44, 0, 10, 30);
        let (a, rest) = body.split_vertically(h * 27 / 100);
        let (b, c) = rest.split_vertically(h * 36 / 100);
        self.draw_block(&a)?;
        self.draw_bins(&b)?;
        self.draw_session(&c)?;
        Ok(())
    }
}

impl Fig4 {
    fn draw_block<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let p = &self.protocol;
        let block = p.block_steps() as f64;
        let area = panel(
            area,
            "A",
            &format!(
                "One trial block: {} steps (1 step = 1 ms of chip time)",
                p.block_steps()
            ),
        )?;
        let mut chart = ChartBuilder::on(&area)
            .margin(6)
            .x_label_area_size(50)
            .y_label_area_size(20)
            .build_cartesian_2d(0.0..block, 0.0..3.0)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_y_axis()
            .x_labels(10)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .x_desc("block step s")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()
            .map_err(plot_err)?;
        let (reset, input, rec) = (
            p.reset_steps as f64,
            p.input_step as f64,
            p.record_start_step as f64,
        );
        let segments = [
            (
                0.0,
                reset,
                RESET,
                format!("reset 0–{}", p.reset_steps - 1),
                "u = v = 0, no spikes",
            ),
            (reset, rec, RELAX, String::new(), ""),
            (
                rec,
                block,
                RECORDED,
                format!(
                    "recorded {}–{}: {} steps",
                    p.record_start_step,
                    p.block_steps() - 1,
                    p.record_steps
                ),
                "recorded step t = s − 35",
            ),
        ];
        for (x0, x1, c, _, _) in &segments {
            chart
                .draw_series([Rectangle::new([(*x0, 0.4), (*x1, 1.6)], c.filled())])
                .map_err(plot_err)?;
            chart
                .draw_series([Rectangle::new(
                    [(*x0, 0.4), (*x1, 1.6)],
                    BLACK.stroke_width(1),
                )])
                .map_err(plot_err)?;
        }
        for (x0, x1, _, l1, l2) in &segments {
            if !l1.is_empty() {
                let xm = (x0 + x1) / 2.0;
                chart
                    .draw_series([Text::new(
                        l1.clone(),
                        (xm, 1.15),
                        bold(TICK_PX, BLACK, HPos::Center, VPos::Center),
                    )])
                    .map_err(plot_err)?;
                chart
                    .draw_series([Text::new(
                        l2.to_string(),
                        (xm, 0.78),
                        text(TICK_PX - 2, BLACK, HPos::Center, VPos::Center),
                    )])
                    .map_err(plot_err)?;
            }
        }
        // The input step and the unrecorded relaxation, labelled above the bar.
        chart
            .draw_series([Rectangle::new(
                [(input, 0.4), (input + 1.0, 1.6)],
                RED.filled(),
            )])
            .map_err(plot_err)?;
        chart
            .draw_series(arrow(
                (input + 20.0, 2.55),
                (input + 0.5, 1.65),
                0.2,
                RED.stroke_width(2),
            ))
            .map_err(plot_err)?;
        chart
            .draw_series([Text::new(
                format!(
                    "s = {}: input, {} generators × weight {} into each of {} patch neurons",
                    p.input_step,
                    p.gens_per_neuron,
                    p.input_weight_mant,
                    p.patch_size * p.patch_size - p.omitted_per_trial
                ),
                (input + 21.0, 2.55),
                text(TICK_PX, RED, HPos::Left, VPos::Center),
            )])
            .map_err(plot_err)?;
        chart
            .draw_series([Text::new(
                format!(
                    "s = {}–{}: input + relaxation, not recorded",
                    p.input_step,
                    p.record_start_step - 1
                ),
                (input + 21.0, 2.05),
                text(TICK_PX, RGBColor(170, 100, 0), HPos::Left, VPos::Center),
            )])
            .map_err(plot_err)?;
        chart
            .draw_series(arrow(
                (input + 20.0, 2.05),
                ((input + rec) / 2.0, 1.65),
                0.2,
                RGBColor(170, 100, 0).stroke_width(2),
            ))
            .map_err(plot_err)?;
        Ok(())
    }

    fn draw_bins<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (rec, nb, bs) = (
            self.protocol.record_steps as f64,
            self.n_bins,
            self.bin_steps as f64,
        );
        let area = panel(
            area,
            "B",
            &format!("Read-out bins: bin i = mean over recorded steps i … i+{} (forward window), i = 0 … {}", self.bin_steps - 1, nb - 1),
        )?;
        let (plot, rest) = area.split_horizontally(area.dim_in_pixel().0 * 46 / 100);
        let (zoom, notes) = rest.split_horizontally(rest.dim_in_pixel().0 * 58 / 100);
        self.draw_bin_zoom(&zoom)?;
        let mut chart = ChartBuilder::on(&plot)
            .margin(6)
            .margin_right(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..rec, (nb as f64)..-1.0)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(8)
            .y_labels(5)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .x_desc("recorded step t")
            .y_desc("bin i")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()
            .map_err(plot_err)?;
        // Every bin as a segment [i, i + bin_steps): the staircase shows the stride-1 windows.
        let segs = (0..nb).map(|i| {
            let c = if i % 50 == 0 { RED } else { ANISO };
            PathElement::new(
                vec![(i as f64, i as f64), (i as f64 + bs, i as f64)],
                c.stroke_width(if i % 50 == 0 { 3 } else { 1 }),
            )
        });
        chart.draw_series(segs).map_err(plot_err)?;
        let last_used = (nb - 1) as f64 + bs;
        if last_used < rec {
            chart
                .draw_series([Rectangle::new(
                    [(last_used, nb as f64), (rec, -1.0)],
                    GREY.mix(0.35).filled(),
                )])
                .map_err(plot_err)?;
        }
        let lines = [
            format!("{nb} bins per trial, each"),
            format!("the mean of {} steps", self.bin_steps),
            "(0, 0.1, …, 1 per neuron)".to_string(),
            String::new(),
            "bin i ↔ target sample i:".to_string(),
            format!("{nb} samples of {bs:.0} ms"),
            format!("({:.1} s per trajectory)", nb as f64 * bs / 1000.0),
            String::new(),
            "red: bins 0, 50, 100, 150".to_string(),
            match (last_used as u32, self.protocol.record_steps - 1) {
                (a, b) if a == b => format!("grey: step {a} enters no bin"),
                (a, b) if a < b => format!("grey: steps {a}–{b} enter no bin"),
                _ => String::new(),
            },
        ];
        for (i, l) in lines.iter().enumerate() {
            label(
                &notes,
                l,
                (10, 20 + 24 * i as i32),
                &text(TICK_PX, BLACK, HPos::Left, VPos::Top),
            )?;
        }
        Ok(())
    }

    /// The first few bins at full resolution: every bin covers `bin_steps` steps, the next one
    /// starts one step later.
    fn draw_bin_zoom<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let bs = self.bin_steps as f64;
        let shown = 5u32.min(self.n_bins);
        let x_end = bs + shown as f64 + 1.0;
        label(
            area,
            &format!("zoom: bins 0–{}", shown - 1),
            (area.dim_in_pixel().0 as i32 / 2, 0),
            &text(TICK_PX, BLACK, HPos::Center, VPos::Top),
        )?;
        let mut chart = ChartBuilder::on(&area.margin(22, 0, 10, 10))
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..x_end, (shown as f64 - 0.4)..-0.6)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(x_end as usize / 2 + 1)
            .y_labels(shown as usize)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .x_desc("recorded step t")
            .y_desc("bin i")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()
            .map_err(plot_err)?;
        for i in 0..shown {
            let (x0, y) = (i as f64, i as f64);
            chart
                .draw_series([Rectangle::new(
                    [(x0, y - 0.3), (x0 + bs, y + 0.3)],
                    RECORDED.filled(),
                )])
                .map_err(plot_err)?;
            chart
                .draw_series([Rectangle::new(
                    [(x0, y - 0.3), (x0 + bs, y + 0.3)],
                    ANISO.stroke_width(1),
                )])
                .map_err(plot_err)?;
            // One tick per step inside the window.
            let ticks = (0..self.bin_steps).map(|t| {
                PathElement::new(
                    vec![
                        (x0 + t as f64 + 0.5, y - 0.12),
                        (x0 + t as f64 + 0.5, y + 0.12),
                    ],
                    ANISO.stroke_width(1),
                )
            });
            chart.draw_series(ticks).map_err(plot_err)?;
            chart
                .draw_series([Text::new(
                    format!("t {}–{}", i, i + self.bin_steps - 1),
                    (x0 + bs + 0.3, y),
                    text(TICK_PX - 2, BLACK, HPos::Left, VPos::Center),
                )])
                .map_err(plot_err)?;
        }
        Ok(())
    }

    fn draw_session<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let p = &self.protocol;
        let trials = p.trials as usize;
        let block = p.block_steps() as f64;
        let total = block * trials as f64;
        let area = panel(
            area,
            "C",
            &format!(
                "Session: {trials} blocks back to back ({} steps); trial k omits patch neuron k",
                p.block_steps() as usize * trials
            ),
        )?;
        let (strip, patches) = area.split_vertically(110);
        let mut chart = ChartBuilder::on(&strip)
            .margin(6)
            .x_label_area_size(50)
            .y_label_area_size(20)
            .build_cartesian_2d(0.0..total, 0.0..1.0)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_y_axis()
            .x_labels(8)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .x_desc("step of the session")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()
            .map_err(plot_err)?;
        for k in 0..trials {
            let x0 = k as f64 * block;
            let parts = [
                (0.0, p.reset_steps as f64, RESET),
                (p.reset_steps as f64, p.record_start_step as f64, RELAX),
                (p.record_start_step as f64, block, RECORDED),
            ];
            for (a, b, c) in parts {
                chart
                    .draw_series([Rectangle::new([(x0 + a, 0.1), (x0 + b, 0.9)], c.filled())])
                    .map_err(plot_err)?;
            }
            chart
                .draw_series([Rectangle::new(
                    [(x0, 0.1), (x0 + block, 0.9)],
                    BLACK.stroke_width(1),
                )])
                .map_err(plot_err)?;
        }
        // One mini patch per trial under its block; the omitted neurons are crossed out.
        // Pixel ranges are absolute; patch positions are relative to `patches`.
        let (strip_x, _) = chart.plotting_area().get_pixel_range();
        let base = -patches.get_base_pixel().0;
        let width = (strip_x.end - strip_x.start) as f64;
        let ps = p.patch_size as usize;
        let cell = ((width / trials as f64 * 0.8) / ps as f64)
            .floor()
            .clamp(2.0, 14.0) as i32;
        for (k, omitted) in self.omitted.iter().enumerate() {
            let cx = strip_x.start + base + (width * (k as f64 + 0.5) / trials as f64) as i32;
            let x0 = cx - cell * ps as i32 / 2;
            let y0 = 34;
            for i in 0..ps * ps {
                let (r, c) = ((i / ps) as i32, (i % ps) as i32);
                let (a, b) = (
                    (x0 + c * cell, y0 + r * cell),
                    (x0 + (c + 1) * cell - 1, y0 + (r + 1) * cell - 1),
                );
                let gone = omitted.contains(&(i as u32));
                patches
                    .draw(&Rectangle::new(
                        [a, b],
                        if gone {
                            WHITE.filled()
                        } else {
                            RED.mix(0.85).filled()
                        },
                    ))
                    .map_err(plot_err)?;
                if gone {
                    patches
                        .draw(&Rectangle::new([a, b], BLACK.stroke_width(1)))
                        .map_err(plot_err)?;
                }
            }
            label(
                &patches,
                &k.to_string(),
                (cx, y0 + cell * ps as i32 + 6),
                &text(TICK_PX - 2, BLACK, HPos::Center, VPos::Top),
            )?;
        }
        label(
            &patches,
            "trial",
            (strip_x.start + base - 10, 34 + cell * ps as i32 + 6),
            &text(TICK_PX - 2, BLACK, HPos::Right, VPos::Top),
        )?;
        let y = 34 + cell * ps as i32 + 36;
        label(
            &patches,
            &format!(
                "{ps}×{ps} input patch per trial (row-major, rows {}–{}, cols {}–{}): red = gets input, white = omitted (the paper's \"4 % noise\")",
                p.patch_row,
                p.patch_row + p.patch_size - 1,
                p.patch_col,
                p.patch_col + p.patch_size - 1
            ),
            (patches.dim_in_pixel().0 as i32 / 2, y),
            &text(TICK_PX, BLACK, HPos::Center, VPos::Top),
        )?;
        Ok(())
    }
}
