//! Spike rasters as bitmaps: one pixel column per time bin, one pixel row per neuron bin.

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

/// Splits `area` into `n` equal horizontal panels.
pub fn columns<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    n: usize,
) -> Vec<DrawingArea<DB, Shift>> {
    area.split_evenly((1, n))
}
