//! What the read-out benchmarks share: the cpu clock (`clock.rs`), the config's targets and the
//! networks they name.

use aniso::config::{Config, Generator, Loaded, Net};
use aniso::network::{generate, Network};

#[path = "clock.rs"]
mod clock;
#[allow(unused_imports)]
pub use clock::{cpu_seconds, reset_peak, rss_gb};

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
