//! Spike rasters as bitmaps: [`draw_raster`] marks every pixel that holds a spike;
//! [`draw_density_raster`] shades each pixel by the share of its cells that spike (for many
//! neurons per pixel row).

use anyhow::Result;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::plot_err;

/// Draws `spikes` (step, neuron) as black pixels filling the plotting area of `chart`, whose x
/// axis is `0..n_steps` and y axis `0..n_neurons` (neuron 0 at the bottom).
pub fn draw_raster<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    spikes: impl Iterator<Item = (u32, u32)>,
    n_steps: u32,
    n_neurons: u32,
    color: RGBColor,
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
    for (step, neuron) in spikes {
        if step >= n_steps || neuron >= n_neurons {
            continue;
        }
        let x = (step as u64 * w as u64 / n_steps as u64) as u32;
        let y = h - 1 - (neuron as u64 * h as u64 / n_neurons as u64) as u32;
        // Each spike covers its share of pixels, at least one.
        let x_end = (((step + 1) as u64 * w as u64 / n_steps as u64) as u32)
            .max(x + 1)
            .min(w);
        for xx in x..x_end {
            let i = ((y * w + xx) * 3) as usize;
            buf[i..i + 3].copy_from_slice(&[color.0, color.1, color.2]);
        }
    }
    let element = BitMapElement::with_owned_buffer((0.0, n_neurons as f64), (w, h), buf)
        .ok_or_else(|| anyhow::anyhow!("internal: raster buffer size"))?;
    chart.plotting_area().draw(&element).map_err(plot_err)?;
    Ok(())
}

/// Share of spiking neurons at which a raster pixel reaches the full network colour.
const FULL_SHADE_SHARE: f64 = 1.0 / 3.0;

/// A spike raster as a bitmap in which each pixel's shade is the share of the (step, neuron)
/// cells it covers that hold a spike, reaching full colour at `FULL_SHADE_SHARE`. With 3600
/// neurons on a few hundred pixel rows a black-if-any-spike raster is saturated everywhere;
/// the shade keeps the structure visible. A neuron (or step) wider than a pixel fills its rows.
pub fn draw_density_raster<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    spikes: impl Iterator<Item = (u32, u32)>,
    n_cols: u32,
    n_rows: u32,
    color: RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let (w, h) = (
        (xr.end - xr.start).max(1) as u64,
        (yr.end - yr.start).max(1) as u64,
    );
    // Cells per pixel along each axis (at least one: a wide cell gives each pixel one cell).
    let capacity = (n_cols as f64 / w as f64).max(1.0) * (n_rows as f64 / h as f64).max(1.0);
    let mut share = vec![0.0f64; (w * h) as usize];
    let span = |i: u64, n: u64, px: u64| {
        let start = i * px / n;
        start..((i + 1) * px / n).max(start + 1).min(px)
    };
    for (col, row) in spikes {
        if col >= n_cols || row >= n_rows {
            continue;
        }
        for x in span(col as u64, n_cols as u64, w) {
            // Row 0 at the bottom.
            for y in span((n_rows - 1 - row) as u64, n_rows as u64, h) {
                share[(y * w + x) as usize] += 1.0 / capacity;
            }
        }
    }
    let mut buf = Vec::with_capacity(share.len() * 3);
    for &s in &share {
        let a = (s / FULL_SHADE_SHARE).min(1.0);
        for c in [color.0, color.1, color.2] {
            buf.push((255.0 * (1.0 - a) + c as f64 * a).round() as u8);
        }
    }
    let element = BitMapElement::with_owned_buffer((0.0, n_rows as f64), (w as u32, h as u32), buf)
        .ok_or_else(|| anyhow::anyhow!("internal: raster buffer size"))?;
    chart.plotting_area().draw(&element).map_err(plot_err)?;
    Ok(())
}

/// Splits `area` into `n` equal horizontal panels.
pub fn columns<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    n: usize,
) -> Vec<DrawingArea<DB, Shift>> {
    area.split_evenly((1, n))
}
