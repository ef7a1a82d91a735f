//! Shared look: the bundled font, colours and text sizes.

use std::sync::OnceLock;

use anyhow::{anyhow, Result};
use plotters::style::{FontStyle, IntoFont, RGBColor, TextStyle, BLACK};

use crate::config::Net;

static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The font family every figure uses.
pub const FONT: &str = "sans-serif";
pub const TITLE_PX: u32 = 26;
pub const LABEL_PX: u32 = 20;
pub const TICK_PX: u32 = 16;

/// The two networks, everywhere: anisotropic blue, random orange (colour-blind safe pair).
pub const ANISO: RGBColor = RGBColor(0, 114, 178);
pub const RANDOM: RGBColor = RGBColor(230, 159, 0);
pub const TARGET: RGBColor = RGBColor(40, 40, 40);
pub const GREY: RGBColor = RGBColor(150, 150, 150);
pub const GREEN: RGBColor = RGBColor(0, 158, 115);
pub const RED: RGBColor = RGBColor(213, 94, 0);

/// A network's colour in every figure.
pub fn colour(net: Net) -> RGBColor {
    match net {
        Net::Anisotropic => ANISO,
        Net::Random => RANDOM,
    }
}

/// Black text of `px` pixels in the bundled font.
pub fn font(px: u32) -> TextStyle<'static> {
    (FONT, px).into_font().color(&BLACK)
}

/// Registers the bundled DejaVu Sans for all styles (idempotent).
pub fn register_fonts() -> Result<()> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            plotters::style::register_font(FONT, style, DEJAVU_SANS)
                .map_err(|_| "bundled font is invalid".to_string())?;
        }
        Ok(())
    })
    .clone()
    .map_err(|e| anyhow!(e))
}
