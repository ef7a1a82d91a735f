//! Figures: every figure is drawn once per backend (PNG and SVG) from the same code.
//!
//! A figure implements [`Figure`]; [`render`] draws it as PNG and SVG (the stage that makes it
//! stores both as artifacts and publishes them to `figures/`). Text uses the bundled DejaVu
//! Sans (plotters' `ab_glyph` backend has no system fonts), so output does not depend on the
//! machine. Spike rasters are drawn as bitmaps ([`raster`]): exact pixels in the PNG, an embedded
//! PNG image in the SVG rather than hundreds of thousands of `<rect>` elements.

pub mod canvas;
pub mod fig1;
pub mod fig2;
pub mod fig3;
pub mod fig4;
pub mod fig5;
pub mod fig6;
pub mod fig_s1;
pub mod geometry;
pub mod locations;
pub mod locations_readout;
pub mod raster;
pub mod stream;
pub mod style;
pub mod sweep;
pub mod targets;

use std::path::Path;

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One figure, drawable on any plotters backend.
pub trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Draws `fig` at `size` pixels twice: as PNG into `png_path`, and as SVG, returned as text.
pub fn render(fig: &impl Figure, size: (u32, u32), png_path: &Path) -> Result<String> {
    style::register_fonts()?;
    {
        let root = BitMapBackend::new(png_path, size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        fig.draw(&root)?;
        root.present().map_err(plot_err)?;
    }
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        fig.draw(&root)?;
        root.present().map_err(plot_err)?;
    }
    Ok(text)
}

/// plotters' errors carry the backend's error type; turn them into anyhow errors.
pub fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// The smallest and largest finite value, for an axis range; `None` when there is none.
pub fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |r, v| match r {
            None => Some((v, v)),
            Some((lo, hi)) => Some((f64::min(lo, v), f64::max(hi, v))),
        })
}
