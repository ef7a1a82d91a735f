//! Reservoir networks: the shared [`Network`] type and the generators (the `connectivity` stage,
//! `crate::stages::connectivity`, writes them as tables).
//!
//! * [`native`] — our generator on seeded ChaCha8 streams (seed ensembles)
//! * [`pelenet`] — the authors' exact generator on [`mt19937`] (numpy-legacy) and [`pnoise`]
//!   (float32 `noise.pnoise2`)
//! * [`spectral`] — the spectral radius of W/255, a check value
//! * [`landscape`] — the native periodic Perlin field and its direction mapping
//! * [`degrees`] — per-block degree statistics
//! * [`drive`] — each population pair's input per target neuron (the `drive` stage)
//! * [`in_degree`] — the mean synapses per target of the authors' draws, estimated (`size.weights`)

pub mod degrees;
pub mod drive;
pub mod in_degree;
pub mod landscape;
pub mod mt19937;
pub mod native;
pub mod pelenet;
pub mod pnoise;
pub mod spectral;
mod types;

#[cfg(test)]
mod pelenet_tests;
#[cfg(test)]
mod pnoise_tests;
#[cfg(test)]
mod test_json;

pub use types::*;

use anyhow::Result;

use crate::config::{Generator, Net, NetworkSection};

/// Draws the network `net` with the chosen generator.
pub fn generate(
    net: Net,
    generator: Generator,
    cfg: &NetworkSection,
    seed: u64,
) -> Result<Network> {
    let (a, r) = (&cfg.anisotropic, &cfg.random);
    if generator == Generator::Native
        && (a.sum_duplicates || a.block_weight_mants.is_some() || r.block_weight_mants.is_some())
    {
        anyhow::bail!(
            "the native generator has no summed repeats or weights per population pair (size.duplicates = \"sum\", size.weights = \"per_target\"); use the pelenet generator"
        );
    }
    match (generator, net) {
        (Generator::Native, Net::Anisotropic) => Ok(native::anisotropic(&cfg.anisotropic, seed)),
        (Generator::Native, Net::Random) => Ok(native::random(&cfg.random, seed)),
        (Generator::Pelenet, Net::Anisotropic) => {
            pelenet::generate_anisotropic(&pelenet_anisotropic(&cfg.anisotropic, numpy_seed(seed)?))
        }
        (Generator::Pelenet, Net::Random) => {
            let r = &cfg.random;
            pelenet::generate_random(&pelenet::PelenetRandomParams {
                seed: numpy_seed(seed)?,
                n_exc: (r.exc_side * r.exc_side) as usize,
                n_inh: (r.inh_side * r.inh_side) as usize,
                p_conn: r.p_conn,
                weight_exc_mant: r.weight_exc_mant as i16,
                weight_inh_mant: r.weight_inh_mant as i16,
                block_weight_mants: r.block_weight_mants.map(|m| m.map(|x| x as i16)),
            })
        }
    }
}

/// The authors' generator's parameters for the `[network.anisotropic]` values `a`.
pub fn pelenet_anisotropic(
    a: &crate::config::AnisotropicNetwork,
    seed: u32,
) -> pelenet::PelenetAnisoParams {
    pelenet::PelenetAnisoParams {
        seed,
        exc_side: a.exc_side as usize,
        inh_side: a.inh_side as usize,
        p_conn: a.p_conn,
        draws_to_exc: a.draws_to_exc.map(|d| d as usize),
        draws_to_inh: a.draws_to_inh.map(|d| d as usize),
        sigma_exc_grid_units: a.sigma_exc_grid_units,
        sigma_inh_grid_units: a.sigma_inh_grid_units,
        shift: a.shift_grid_units as i64,
        perlin_size: a.perlin_cells_per_side as f64,
        weight_exc_mant: a.weight_exc_mant as i16,
        weight_inh_mant: a.weight_inh_mant as i16,
        block_weight_mants: a.block_weight_mants.map(|m| m.map(|x| x as i16)),
        sum_duplicates: a.sum_duplicates,
    }
}

/// numpy's `RandomState(seed)` takes a 32-bit integer seed.
fn numpy_seed(seed: u64) -> Result<u32> {
    u32::try_from(seed).map_err(|_| {
        anyhow::anyhow!(
            "the pelenet generator needs a seed below 2^32 (numpy RandomState), got {seed}"
        )
    })
}

#[cfg(test)]
mod draws_tests {
    use super::*;
    use std::path::Path;

    /// A resize to the stated side records `draws_to_exc/inh = int(p · N)` (the identity test in
    /// `config::size`); stated, those draws must draw exactly the network the paper's config
    /// (no fixed draws) does, with either generator.
    #[test]
    fn stating_the_authors_draws_draws_the_same_network() {
        let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/pipeline.toml"));
        let paper = crate::config::load(path).unwrap().config.network;
        let a = &paper.anisotropic;
        assert_eq!((a.draws_to_exc, a.draws_to_inh), (None, None));
        let mut stated = paper.clone();
        let draws = |side: u32| {
            let n = u64::from(side * side);
            Some(u32::try_from(crate::config::size::draws(a.p_conn, n)).unwrap())
        };
        stated.anisotropic.draws_to_exc = draws(a.exc_side);
        stated.anisotropic.draws_to_inh = draws(a.inh_side);
        for generator in [Generator::Pelenet, Generator::Native] {
            let drawn =
                |cfg: &NetworkSection| generate(Net::Anisotropic, generator, cfg, 3).unwrap();
            assert!(drawn(&stated) == drawn(&paper), "{generator:?}");
        }
    }
}
