//! What the read-out benchmarks share: the cpu clock, the config's targets and the networks they
//! name.

use aniso::config::{Config, Generator, Loaded, Net};
use aniso::network::{generate, Network};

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

/// (current, peak) resident set in GB, from /proc/self/status.
pub fn rss_gb() -> (f64, f64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
            / 1e6
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// Resets the peak RSS to the current one (Linux ≥ 4.0).
pub fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// The read-out's 21 target series (x, y, z of each configured trajectory), as the stage loads them.
pub fn readout_targets(cfg: &Loaded) -> anyhow::Result<Vec<Vec<f64>>> {
    Ok(aniso::analysis::trajectories::load_configured(cfg)?
        .into_iter()
        .flat_map(|t| t.xyz_m)
        .collect())
}

/// A network a benchmark argument names, and how it was drawn.
pub struct Named {
    pub net: Net,
    pub generator: Generator,
    pub seed: u64,
    pub network: Network,
}

/// The network of a `NET[:SEED]` argument: without `:SEED` the paper's network (the config's
/// generator and seed), with it the ensemble member of that seed (`ensemble.generator`, what
/// `readout[NET, seed SEED]` fits).
pub fn network_of(spec: &str, c: &Config) -> anyhow::Result<Named> {
    let (name, seed) = match spec.split_once(':') {
        Some((n, s)) => (n, Some(s.parse::<u64>()?)),
        None => (spec, None),
    };
    let net = Net::ALL
        .into_iter()
        .find(|n| n.as_str() == name)
        .ok_or_else(|| anyhow::anyhow!("unknown network `{name}` (anisotropic or random)"))?;
    let (generator, seed) = match seed {
        Some(s) => (c.ensemble.generator, s),
        None => (c.network.generator, c.seeds.network(net)),
    };
    let network = generate(net, generator, &c.network, seed)?;
    Ok(Named {
        net,
        generator,
        seed,
        network,
    })
}
