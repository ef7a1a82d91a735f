//! Drawing helpers shared by the static figures: text, arrows, grid-cell heat maps as bitmaps,
//! colour maps and colour bars.
//!
//! Grid charts use E-grid coordinates with x = column and y = row, **row 0 at the top** (the
//! authors' matrix orientation, in which direction "S" = +row points down).

use anyhow::{anyhow, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::plot_err;
use super::style::{FONT, LABEL_PX, TICK_PX};

pub type Grid2d = Cartesian2d<RangedCoordf64, RangedCoordf64>;

/// Text of `px` pixels, anchored at (h, v).
pub fn text(px: u32, color: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle {
        font: (FONT, px).into_font(),
        color: color.to_backend_color(),
        pos: Pos::new(h, v),
    }
}

pub fn bold(px: u32, color: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle {
        font: (FONT, px).into_font().style(FontStyle::Bold),
        color: color.to_backend_color(),
        pos: Pos::new(h, v),
    }
}

/// Writes `s` at pixel position `at` of `area`.
pub fn label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    at: (i32, i32),
    style: &TextStyle,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    area.draw_text(s, style, at).map_err(plot_err)
}

/// The figure's title, centred at the top of `root`.
pub fn figure_title<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = root.dim_in_pixel();
    label(
        root,
        title,
        (w as i32 / 2, 8),
        &bold(super::style::TITLE_PX, BLACK, HPos::Center, VPos::Top),
    )
}

/// A panel letter and title in the top-left corner of `area`; returns the area below it.
pub fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    letter: &str,
    title: &str,
) -> Result<DrawingArea<DB, Shift>>
where
    DB::ErrorType: 'static,
{
    label(
        area,
        letter,
        (8, 6),
        &bold(super::style::TITLE_PX + 4, BLACK, HPos::Left, VPos::Top),
    )?;
    label(
        area,
        title,
        (44, 10),
        &bold(LABEL_PX + 2, BLACK, HPos::Left, VPos::Top),
    )?;
    Ok(area.margin(44, 0, 0, 0))
}

/// A square-cell grid chart: x = column over `x.0..x.1`, y = row over `y.0..y.1` with `y.0` at the
/// top, the plotting area made square-celled by centring it in `area`.
pub fn grid_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: (f64, f64),
    y: (f64, f64),
    x_desc: &str,
    y_desc: &str,
    n_ticks: usize,
) -> Result<ChartContext<'a, DB, Grid2d>>
where
    DB::ErrorType: 'static,
{
    let (w, h) = area.dim_in_pixel();
    let (cols, rows) = (x.1 - x.0, y.1 - y.0);
    let (label_x, label_y) = (
        if y_desc.is_empty() { 34 } else { 64 },
        if x_desc.is_empty() { 30 } else { 56 },
    );
    // Plot size that keeps cells square inside the area.
    let avail_w = (w as f64 - label_x as f64 - 12.0).max(10.0);
    let avail_h = (h as f64 - label_y as f64 - 12.0).max(10.0);
    let scale = (avail_w / cols).min(avail_h / rows);
    let (pw, ph) = (cols * scale, rows * scale);
    let pad_x = ((w as f64 - pw - label_x as f64) / 2.0).max(0.0) as u32;
    let pad_y = ((h as f64 - ph - label_y as f64) / 2.0).max(0.0) as u32;
    let mut chart = ChartBuilder::on(area)
        .margin_left(pad_x)
        .margin_right(pad_x)
        .margin_top(pad_y)
        .margin_bottom(pad_y)
        .x_label_area_size(label_y as u32)
        .y_label_area_size(label_x as u32)
        .build_cartesian_2d(x.0..x.1, y.1..y.0)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(n_ticks)
        .y_labels(n_ticks)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, LABEL_PX))
        .draw()
        .map_err(plot_err)?;
    Ok(chart)
}

/// Fills the plotting area of a grid chart (`rows` × `cols` cells) with one colour per cell, as a
/// bitmap (exact pixels in the PNG, one embedded image in the SVG).
pub fn draw_cells<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Grid2d>,
    rows: usize,
    cols: usize,
    color_of: impl Fn(usize, usize) -> RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let (w, h) = (
        (xr.end - xr.start).max(1) as u32,
        (yr.end - yr.start).max(1) as u32,
    );
    let mut buf = vec![255u8; (w * h * 3) as usize];
    for py in 0..h {
        let row = (py as usize * rows / h as usize).min(rows - 1);
        for px in 0..w {
            let col = (px as usize * cols / w as usize).min(cols - 1);
            let c = color_of(row, col);
            let i = ((py * w + px) * 3) as usize;
            buf[i..i + 3].copy_from_slice(&[c.0, c.1, c.2]);
        }
    }
    let top_left = (chart.x_range().start, chart.y_range().end);
    let element = BitMapElement::with_owned_buffer(top_left, (w, h), buf)
        .ok_or_else(|| anyhow!("internal: cell bitmap size"))?;
    chart.plotting_area().draw(&element).map_err(plot_err)?;
    Ok(())
}

/// Outline of cells `row..row + rows` × `col..col + cols` in grid coordinates.
pub fn cell_outline(
    row: f64,
    col: f64,
    rows: f64,
    cols: f64,
    style: ShapeStyle,
) -> PathElement<(f64, f64)> {
    PathElement::new(
        vec![
            (col, row),
            (col + cols, row),
            (col + cols, row + rows),
            (col, row + rows),
            (col, row),
        ],
        style,
    )
}

/// An arrow from `from` to `to` (any coordinate system) with a head of `head` length units.
pub fn arrow(
    from: (f64, f64),
    to: (f64, f64),
    head: f64,
    style: ShapeStyle,
) -> Vec<PathElement<(f64, f64)>> {
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let len = dx.hypot(dy).max(1e-12);
    let (ux, uy) = (dx / len, dy / len);
    let wing = |s: f64| {
        (
            to.0 - head * (ux * 0.9 - s * uy * 0.5),
            to.1 - head * (uy * 0.9 + s * ux * 0.5),
        )
    };
    vec![
        PathElement::new(vec![from, to], style),
        PathElement::new(vec![wing(1.0), to, wing(-1.0)], style),
    ]
}

/// Viridis, by linear interpolation between 9 of its published anchor colours; t in [0, 1].
pub fn viridis(t: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    interpolate(&ANCHORS, t)
}

/// Blue – white – red for signed values; t in [−1, 1].
pub fn diverging(t: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 5] = [
        (33, 102, 172),
        (146, 197, 222),
        (247, 247, 247),
        (244, 165, 130),
        (178, 24, 43),
    ];
    interpolate(&ANCHORS, (t + 1.0) / 2.0)
}

fn interpolate(anchors: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (anchors.len() - 1) as f64;
    let i = (x.floor() as usize).min(anchors.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (anchors[i], anchors[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A vertical colour bar for values lo..hi (`map` gets the value), 20 px wide at the left of
/// `area`, spanning the absolute pixel rows `span` (those of the map it belongs to), with ticks on
/// its right and `caption` (lines separated by `\n`) above it.
pub fn colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    span: (i32, i32),
    (lo, hi): (f64, f64),
    caption: &str,
    map: impl Fn(f64) -> RGBColor,
    fmt: &dyn Fn(f64) -> String,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let base = area.get_base_pixel();
    let (top, bottom) = (span.0 - base.1, span.1 - base.1);
    let (x0, x1) = (6, 26);
    let h = (bottom - top).max(1);
    let w = (x1 - x0) as usize;
    let mut buf = Vec::with_capacity(w * h as usize * 3);
    for py in 0..h {
        let c = map(hi - (hi - lo) * (py as f64 + 0.5) / h as f64);
        for _ in 0..w {
            buf.extend_from_slice(&[c.0, c.1, c.2]);
        }
    }
    let bar = BitMapElement::with_owned_buffer((x0, top), (w as u32, h as u32), buf)
        .ok_or_else(|| anyhow!("internal: colour bar size"))?;
    area.draw(&bar).map_err(plot_err)?;
    area.draw(&Rectangle::new(
        [(x0, top), (x1, bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(plot_err)?;
    let n = 4;
    for i in 0..=n {
        let v = lo + (hi - lo) * i as f64 / n as f64;
        let y = bottom - ((bottom - top) as f64 * i as f64 / n as f64).round() as i32;
        area.draw(&PathElement::new(
            vec![(x1, y), (x1 + 5, y)],
            BLACK.stroke_width(1),
        ))
        .map_err(plot_err)?;
        area.draw_text(
            &fmt(v),
            &text(TICK_PX, BLACK, HPos::Left, VPos::Center),
            (x1 + 8, y),
        )
        .map_err(plot_err)?;
    }
    let lines: Vec<&str> = caption.split('\n').collect();
    for (i, l) in lines.iter().enumerate() {
        let y = top - 8 - (lines.len() - 1 - i) as i32 * (TICK_PX as i32 + 2);
        area.draw_text(
            l,
            &text(TICK_PX, BLACK, HPos::Left, VPos::Bottom),
            (x0 - 4, y),
        )
        .map_err(plot_err)?;
    }
    Ok(())
}

/// The absolute pixel rows of a chart's plotting area (for a colour bar beside it).
pub fn plot_rows<DB: DrawingBackend>(chart: &ChartContext<'_, DB, Grid2d>) -> (i32, i32) {
    let (_, yr) = chart.plotting_area().get_pixel_range();
    (yr.start, yr.end)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_maps_hit_their_end_anchors_and_clamp() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(2.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(diverging(0.0), RGBColor(247, 247, 247));
        assert_eq!(diverging(-1.0), RGBColor(33, 102, 172));
    }
}
