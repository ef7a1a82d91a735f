//! What the read-out benchmarks share: the cpu clock and the config's targets.

use aniso::analysis::trajectories::load_trajectory;
use aniso::analysis::trajectories_stage::load_options;
use aniso::config::Loaded;

/// CPU seconds of this process so far (user + system, all threads), from /proc/self/stat
/// (10 ms ticks; 0 where /proc is missing).
pub fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which is in parentheses): utime and stime are 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|v| v.parse().unwrap_or(0.0))
        .collect();
    (f.get(11).copied().unwrap_or(0.0) + f.get(12).copied().unwrap_or(0.0)) / 100.0
}

/// The read-out's 21 target series (x, y, z of each configured trajectory), as the stage loads them.
pub fn readout_targets(cfg: &Loaded) -> anyhow::Result<Vec<Vec<f64>>> {
    let opts = load_options(cfg);
    Ok(cfg
        .config
        .readout
        .trajectories
        .iter()
        .map(|p| load_trajectory(&cfg.resolve(p), &opts))
        .collect::<anyhow::Result<Vec<_>>>()?
        .into_iter()
        .flat_map(|t| t.xyz_m)
        .collect())
}
