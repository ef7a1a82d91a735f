//! `aniso trajectories`: the synthetic stand-ins written as files, and the figure of a longer
//! movement's targets in both extensions.

use std::path::Path;

use anyhow::{Context, Result};

use crate::analysis::trajectories::synth::{
    builtin_rate_and_samples, movement_samples, synthesize_extended,
};
use crate::config::TrajectoryExtension;
use crate::figures::render;
use crate::figures::targets::{TargetPair, TargetsFigure};
use crate::pipeline::cache::write_atomic;

/// Draws the seven targets of a `seconds`-long movement, stretched and continued (with `seed`),
/// to `png` and the SVG beside it.
pub fn plot_extended_targets(seconds: f64, seed: u64, png: &Path) -> Result<()> {
    let (n, rate) = movement_samples(seconds)?;
    let (_, table_samples) = builtin_rate_and_samples();
    let stretched = synthesize_extended(n, rate, TrajectoryExtension::Stretch, seed);
    let continued = synthesize_extended(n, rate, TrajectoryExtension::Continue, seed);
    let targets = stretched
        .into_iter()
        .zip(continued)
        .map(|(s, c)| TargetPair {
            name: s.name,
            stretched_m: s.xyz_m,
            continued_m: c.xyz_m,
        })
        .collect();
    let fig = TargetsFigure {
        targets,
        rate_hz: rate,
        table_end_s: table_samples as f64 / rate,
        seed,
    };
    if let Some(dir) = png.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    // Drawn beside the target, then renamed over it: a killed run leaves the old figure.
    // (The backend takes the format from the extension, so the temporary name ends in .png.)
    let stem = png
        .file_stem()
        .map_or("figure".into(), |s| s.to_string_lossy().to_string());
    let tmp = png.with_file_name(format!(".{stem}.tmp.png"));
    let svg = render(&fig, (1200, 1400), &tmp)?;
    std::fs::rename(&tmp, png).with_context(|| format!("cannot write {}", png.display()))?;
    write_atomic(&png.with_extension("svg"), svg.as_bytes())?;
    Ok(())
}
