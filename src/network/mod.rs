//! Reservoir networks: the shared [`Network`] type, the generators and the `connectivity` stage.
//!
//! * [`native`] — our generator on seeded ChaCha8 streams (seed ensembles)
//! * [`pelenet`] — the authors' exact generator (numpy-legacy MT19937 + float32 `pnoise2`)
//! * [`landscape`] — the native periodic Perlin field and its direction mapping
//! * [`degrees`] — per-block degree statistics
//! * [`stage`] — the `connectivity` stage and its Parquet artifacts

pub mod degrees;
pub mod landscape;
pub mod native;
pub mod stage;
mod types;

pub use types::*;

use anyhow::Result;

use crate::config::{Generator, Net, NetworkSection};

/// Draws the network `net` with the chosen generator.
pub fn generate(net: Net, generator: Generator, cfg: &NetworkSection, seed: u64) -> Result<Network> {
    match (generator, net) {
        (Generator::Native, Net::Anisotropic) => Ok(native::anisotropic(&cfg.anisotropic, seed)),
        (Generator::Native, Net::Random) => Ok(native::random(&cfg.random, seed)),
        (Generator::Pelenet, _) => anyhow::bail!(
            "generator \"pelenet\" is not available in this build yet; set `network.generator = \"native\"`"
        ),
    }
}
