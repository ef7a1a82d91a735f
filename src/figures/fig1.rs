//! Figure 1: the architecture. A: the E grid (60 × 60) and the coarser I grid (30 × 30) on one
//! torus, with the input patch; B: the two interleaved 6 × 6 grids of 10 × 10 pool windows (even
//! ids aligned, odd ids moved by (−5, −5) with torus wrap); C: the 72 pool neurons and the linear
//! read-out of x, y, z.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::canvas::{
    arrow, bold, cell_outline, draw_cells, figure_title, grid_chart, label, panel, text,
};
use super::geometry::PoolWindow;
use super::plot_err;
use super::style::{ANISO, GREY, LABEL_PX, RANDOM, RED, TICK_PX};
use super::Figure;

pub struct Fig1 {
    pub exc_side: u32,
    pub inh_side: u32,
    /// Top-left (row, col) and side of the input patch.
    pub patch: (u32, u32, u32),
    pub gens_per_neuron: u32,
    pub input_weight_mant: i32,
    pub window: u32,
    pub pool_weight_mant: i32,
    pub pool_weight_mant_random: i32,
    pub windows: Vec<PoolWindow>,
}

const E_FILL: RGBColor = RGBColor(214, 230, 244);
const E_LINE: RGBColor = RGBColor(245, 249, 253);
const I_DOT: RGBColor = RGBColor(140, 20, 40);
const EVEN_FILL: RGBColor = RGBColor(160, 200, 232);
const ODD_FILL: RGBColor = RGBColor(250, 212, 150);
const ODD_TEXT: RGBColor = RGBColor(170, 100, 0);

impl Figure for Fig1 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = root.dim_in_pixel();
        figure_title(root, "Figure 1 — network architecture")?;
        let body = root.margin(44, 0, 0, 0);
        let (left, rest) = body.split_horizontally(w * 35 / 100);
        let (middle, right) = rest.split_horizontally(w * 35 / 100);
        self.draw_grids(&left)?;
        self.draw_pools(&middle)?;
        self.draw_readout(&right)?;
        Ok(())
    }
}

impl Fig1 {
    fn draw_grids<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (es, is) = (self.exc_side, self.inh_side);
        let area = panel(
            area,
            "A",
            &format!("Reservoir on a torus: {es}×{es} E, {is}×{is} I"),
        )?;
        let (grid_area, notes) = area.split_vertically(area.dim_in_pixel().1 - 96);
        let n = es as f64;
        let mut chart = grid_chart(
            &grid_area,
            (0.0, n),
            (0.0, n),
            "column (E grid units)",
            "row (E grid units)",
            7,
        )?;
        // E cells: light squares separated by thin lines.
        let (xr, _) = chart.plotting_area().get_pixel_range();
        let px_per_cell = (xr.end - xr.start) as f64 / n;
        draw_cells(&mut chart, es as usize, es as usize, |_, _| E_FILL)?;
        if px_per_cell >= 5.0 {
            let lines = (1..es).map(|k| k as f64).flat_map(|k| {
                [
                    PathElement::new(vec![(k, 0.0), (k, n)], E_LINE.stroke_width(1)),
                    PathElement::new(vec![(0.0, k), (n, k)], E_LINE.stroke_width(1)),
                ]
            });
            chart.draw_series(lines).map_err(plot_err)?;
        }
        // I neuron (r, c) sits on E cell (r·es/is, c·es/is) of the same torus (docs/model.md §1.1).
        let scale = es as f64 / is as f64;
        let dots = (0..is)
            .flat_map(|r| (0..is).map(move |c| (r, c)))
            .map(|(r, c)| {
                Circle::new(
                    (c as f64 * scale + 0.5, r as f64 * scale + 0.5),
                    (px_per_cell * 0.28).max(1.5) as i32,
                    I_DOT.filled(),
                )
            });
        chart.draw_series(dots).map_err(plot_err)?;
        let (pr, pc, ps) = (
            self.patch.0 as f64,
            self.patch.1 as f64,
            self.patch.2 as f64,
        );
        chart
            .draw_series([Rectangle::new(
                [(pc, pr), (pc + ps, pr + ps)],
                RED.mix(0.85).filled(),
            )])
            .map_err(plot_err)?;
        chart
            .draw_series([cell_outline(pr, pc, ps, ps, BLACK.stroke_width(2))])
            .map_err(plot_err)?;
        // Call-out of the patch, and the torus wrap along both axes.
        let label_at = (pc - 2.0, pr - 9.0);
        chart
            .draw_series(arrow(
                label_at,
                (pc + 0.5, pr - 0.3),
                1.6,
                BLACK.stroke_width(2),
            ))
            .map_err(plot_err)?;
        chart
            .draw_series([Rectangle::new(
                [
                    (label_at.0 - 29.0, label_at.1 - 3.4),
                    (label_at.0 + 3.0, label_at.1 - 0.2),
                ],
                WHITE.mix(0.9).filled(),
            )])
            .map_err(plot_err)?;
        chart
            .draw_series([Text::new(
                format!(
                    "input patch {ps:.0}×{ps:.0}: rows {}–{}, cols {}–{}",
                    self.patch.0,
                    self.patch.0 + self.patch.2 - 1,
                    self.patch.1,
                    self.patch.1 + self.patch.2 - 1
                ),
                (label_at.0 + 2.0, label_at.1 - 0.8),
                bold(TICK_PX, BLACK, HPos::Right, VPos::Bottom),
            )])
            .map_err(plot_err)?;
        let x = 70;
        let row = |i: i32| 8 + 26 * i;
        notes
            .draw(&Rectangle::new(
                [(x, row(0)), (x + 16, row(0) + 16)],
                E_FILL.filled(),
            ))
            .map_err(plot_err)?;
        notes
            .draw(&Rectangle::new(
                [(x, row(0)), (x + 16, row(0) + 16)],
                GREY.stroke_width(1),
            ))
            .map_err(plot_err)?;
        label(
            &notes,
            &format!("E neuron (id = {es}·row + col)"),
            (x + 24, row(0) + 8),
            &text(TICK_PX, BLACK, HPos::Left, VPos::Center),
        )?;
        notes
            .draw(&Circle::new((x + 268, row(0) + 8), 4, I_DOT.filled()))
            .map_err(plot_err)?;
        label(
            &notes,
            "I neuron (E rows and cols 0, 2, 4, …)",
            (x + 280, row(0) + 8),
            &text(TICK_PX, BLACK, HPos::Left, VPos::Center),
        )?;
        notes
            .draw(&Rectangle::new(
                [(x, row(1)), (x + 16, row(1) + 16)],
                RED.mix(0.85).filled(),
            ))
            .map_err(plot_err)?;
        label(
            &notes,
            &format!(
                "input patch: {} spike generators per neuron, weight {} each",
                self.gens_per_neuron, self.input_weight_mant
            ),
            (x + 24, row(1) + 8),
            &text(TICK_PX, BLACK, HPos::Left, VPos::Center),
        )?;
        label(
            &notes,
            "edges wrap: row 59 neighbours row 0, column 59 column 0",
            (x + 24, row(2) + 8),
            &text(TICK_PX, BLACK, HPos::Left, VPos::Center),
        )?;
        Ok(())
    }

    fn draw_pools<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let g = self.exc_side / self.window;
        let area = panel(
            area,
            "B",
            &format!(
                "Pooling: 2 interleaved {g}×{g} grids of {0}×{0} windows",
                self.window
            ),
        )?;
        let (grid_area, notes) = area.split_vertically(area.dim_in_pixel().1 - 96);
        let n = self.exc_side as f64;
        let mut chart = grid_chart(
            &grid_area,
            (0.0, n),
            (0.0, n),
            "column (E grid units)",
            "row (E grid units)",
            7,
        )?;
        draw_cells(
            &mut chart,
            self.exc_side as usize,
            self.exc_side as usize,
            |_, _| WHITE,
        )?;
        // Highlight a few windows, half transparent so that overlaps show: aligned 0 and 30, offset
        // 1 (wraps into all four corners) and 13 (wraps across the left/right seam).
        for w in &self.windows {
            let fill = match w.id {
                0 | 30 => Some(EVEN_FILL),
                1 | 13 => Some(ODD_FILL),
                _ => None,
            };
            if let Some(fill) = fill {
                let rects = w.pieces.iter().map(|p| {
                    let (r, c) = (p.row as f64, p.col as f64);
                    Rectangle::new(
                        [(c, r), (c + p.cols as f64, r + p.rows as f64)],
                        fill.mix(0.7).filled(),
                    )
                });
                chart.draw_series(rects).map_err(plot_err)?;
            }
        }
        // The window borders of each grid: every window edge lies on one of these lines (the
        // offset grid's edges are the aligned grid's lines moved by −window/2, wrapped).
        let mut lines_even = std::collections::BTreeSet::new();
        let mut lines_odd = std::collections::BTreeSet::new();
        for w in &self.windows {
            let set = if w.id.is_multiple_of(2) {
                &mut lines_even
            } else {
                &mut lines_odd
            };
            set.insert(w.origin.0.rem_euclid(n as i64));
            set.insert(w.origin.1.rem_euclid(n as i64));
        }
        for (set, even) in [(&lines_even, true), (&lines_odd, false)] {
            for &v in set.iter() {
                let v = v as f64;
                for pts in [vec![(v, 0.0), (v, n)], vec![(0.0, v), (n, v)]] {
                    if even {
                        chart
                            .draw_series([PathElement::new(pts, ANISO.stroke_width(2))])
                            .map_err(plot_err)?;
                    } else {
                        chart
                            .draw_series([DashedPathElement::new(
                                pts,
                                7,
                                5,
                                RANDOM.stroke_width(2),
                            )])
                            .map_err(plot_err)?;
                    }
                }
            }
        }
        chart
            .draw_series([cell_outline(0.0, 0.0, n, n, ANISO.stroke_width(2))])
            .map_err(plot_err)?;
        // Ids: even ones at their window centres, odd ones at their (unwrapped) centres, which are
        // the corners of the aligned grid; those on the seam are named in the notes instead.
        let wf = self.window as f64;
        for w in &self.windows {
            let (r, c) = (w.origin.0 as f64 + wf / 2.0, w.origin.1 as f64 + wf / 2.0);
            let even = w.id.is_multiple_of(2);
            let color = if even { ANISO } else { ODD_TEXT };
            if !even && (r < 1.0 || c < 1.0) {
                continue;
            }
            let half_w = if w.id >= 10 { 1.7 } else { 1.0 };
            chart
                .draw_series([Rectangle::new(
                    [(c - half_w, r - 1.2), (c + half_w, r + 1.2)],
                    WHITE.filled(),
                )])
                .map_err(plot_err)?;
            chart
                .draw_series([Text::new(
                    w.id.to_string(),
                    (c, r),
                    bold(TICK_PX - 2, color, HPos::Center, VPos::Center),
                )])
                .map_err(plot_err)?;
        }
        let s = (notes.dim_in_pixel().0 as i32 / 2, 6);
        let h = self.window / 2;
        let lines: [(String, RGBColor); 3] = [
            (format!("solid: even ids 0, 2, …, aligned windows (0: rows 0–{0}, cols 0–{0})", self.window - 1), ANISO),
            (format!("dashed: odd ids 1, 3, …, moved by (−{h}, −{h}) with wrap; shaded: 1 (corners), 13"), ODD_TEXT),
            ("every E neuron feeds exactly 2 pool neurons (one even, one odd)".to_string(), BLACK),
        ];
        for (i, (l, c)) in lines.iter().enumerate() {
            label(
                &notes,
                l,
                (s.0, s.1 + 26 * i as i32),
                &text(TICK_PX, *c, HPos::Center, VPos::Top),
            )?;
        }
        Ok(())
    }

    fn draw_readout<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let n_pool = self.windows.len();
        let area = panel(
            area,
            "C",
            &format!("{n_pool} pool neurons and the linear read-out"),
        )?;
        let (w, h) = area.dim_in_pixel();
        let (w, h) = (w as f64, h as f64);
        let g = (self.exc_side / self.window) as usize;
        // Two g × g blocks of pool neurons (even / odd), stacked, then the three outputs.
        let cell = ((h - 190.0) / (2.0 * g as f64 + 1.5)).min(w * 0.36 / g as f64);
        let x0 = 60.0;
        let y_even = 70.0;
        let y_odd = y_even + cell * (g as f64 + 1.5);
        let pos = |id: usize| -> (f64, f64) {
            let k = id / 2;
            let (i, j) = (k / g, k % g);
            let y0 = if id.is_multiple_of(2) { y_even } else { y_odd };
            (x0 + (j as f64 + 0.5) * cell, y0 + (i as f64 + 0.5) * cell)
        };
        let out_x = w - 70.0;
        let mid = (y_even + y_odd + g as f64 * cell) / 2.0;
        let outs: Vec<(f64, f64, &str)> = ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(k, s)| (out_x, mid + (k as f64 - 1.0) * cell * 3.2, *s))
            .collect();
        let px = |p: (f64, f64)| (p.0 as i32, p.1 as i32);
        // Read-out weights: every pool neuron to every output (drawn first, under the neurons).
        for id in 0..n_pool {
            for o in &outs {
                area.draw(&PathElement::new(
                    vec![px(pos(id)), px((o.0, o.1))],
                    GREY.mix(0.25).stroke_width(1),
                ))
                .map_err(plot_err)?;
            }
        }
        let r = (cell * 0.36).max(2.0) as i32;
        for id in 0..n_pool {
            let c = if id.is_multiple_of(2) { ANISO } else { RANDOM };
            area.draw(&Circle::new(px(pos(id)), r, c.filled()))
                .map_err(plot_err)?;
        }
        let block_label = |y: f64, s: &str, c: RGBColor| -> Result<()> {
            label(
                &area,
                s,
                (x0 as i32, (y - 8.0) as i32),
                &bold(TICK_PX, c, HPos::Left, VPos::Bottom),
            )
        };
        block_label(
            y_even,
            &format!(
                "even ids 0, 2, …, {}: aligned windows, laid out as in B",
                2 * g * g - 2
            ),
            ANISO,
        )?;
        block_label(
            y_odd,
            &format!("odd ids 1, 3, …, {}: offset windows", 2 * g * g - 1),
            ODD_TEXT,
        )?;
        let x_mid = (x0 + g as f64 * cell + out_x) / 2.0;
        label(
            &area,
            "read-out weights",
            (x_mid as i32 + 20, (outs[0].1 - 3.0 * cell) as i32),
            &text(TICK_PX, GREY, HPos::Center, VPos::Bottom),
        )?;
        for o in &outs {
            area.draw(&Circle::new(px((o.0, o.1)), 22, WHITE.filled()))
                .map_err(plot_err)?;
            area.draw(&Circle::new(px((o.0, o.1)), 22, BLACK.stroke_width(2)))
                .map_err(plot_err)?;
            label(
                &area,
                o.2,
                px((o.0, o.1)),
                &bold(LABEL_PX + 2, BLACK, HPos::Center, VPos::Center),
            )?;
        }
        let ww = self.window * self.window;
        let notes = [
            format!("pool neuron k sums its {ww} E neurons of window k"),
            format!(
                "E→pool weight mantissa {} (anisotropic; random network: {})",
                self.pool_weight_mant, self.pool_weight_mant_random
            ),
            "read-out: linear regression of x, y, z (m) on the binned".to_string(),
            "pool rates (or on all E rates), one fit per coordinate".to_string(),
        ];
        let y_notes = h - 110.0;
        for (i, l) in notes.iter().enumerate() {
            label(
                &area,
                l,
                (20, (y_notes + 24.0 * i as f64) as i32),
                &text(TICK_PX, BLACK, HPos::Left, VPos::Top),
            )?;
        }
        label(
            &area,
            "end effector",
            ((out_x) as i32, (outs[2].1 + 34.0) as i32),
            &text(TICK_PX, BLACK, HPos::Center, VPos::Top),
        )?;
        Ok(())
    }
}
