//! Fig. 3 (docs/model.md §8): the anisotropic connectivity simulated on Loihi and in NEST, for 15
//! input locations of one network and for 15 networks at one location. The `nest_comparison`
//! stage (`crate::stages::nest_comparison`) writes the runs and their statistics as tables.
//!
//! * [`runs`] — which runs, and one run of both simulators
//! * [`engine`] — `nest.engine`: the NEST side in our simulator or in NEST itself
//! * [`binning`] — the authors' 1 ms binning of NEST spikes and the per-run statistics
//! * [`groups`] — the Fig. 3B group rates
//! * [`stats`] — summaries over runs, the KS test and the input analysis (numbers.parquet)
//! * [`tables`] — the tables of runs, rates, group rates and the KS test
//!
//! Runs are independent and run in parallel (rayon); each run is single-threaded and every
//! reduction happens after the runs are collected in plan order, so the artifacts are bit-identical
//! for any thread count.

pub mod binning;
pub mod engine;
pub mod groups;
pub mod runs;
pub mod stats;
pub mod tables;

use anyhow::{Context, Result};
use rayon::prelude::*;

use crate::config::{Config, Net};
use crate::network::{generate, Network};
use engine::Engine;
use runs::{plan, simulate_run_with, RunOutput, RunPlan};

/// Every run of the plan, in plan order, with the NEST side on `engine`. The network of
/// `seeds.network_anisotropic` is `paper` (the connectivity stage's), prepared for NEST once and
/// shared by its runs; the other networks are generated here.
pub fn run_all(
    cfg: &Config,
    paper: &Network,
    engine: &Engine,
    on_done: impl Fn() + Sync,
) -> Result<Vec<(RunPlan, RunOutput)>> {
    let paper_nest = engine.network(cfg, paper, "paper")?;
    plan(cfg)?
        .into_par_iter()
        .map(|p| {
            let tag = format!("{}-{}", p.case.as_str(), p.run);
            let out = if p.network_seed == cfg.seeds.network_anisotropic {
                simulate_run_with(cfg, paper, &p, |spec| {
                    engine.simulate(&paper_nest, spec, &tag)
                })
            } else {
                generate(
                    Net::Anisotropic,
                    cfg.network.generator,
                    &cfg.network,
                    p.network_seed,
                )
                .and_then(|net| {
                    let nest_net = engine.network(cfg, &net, &tag)?;
                    simulate_run_with(cfg, &net, &p, |spec| engine.simulate(&nest_net, spec, &tag))
                })
            }
            .with_context(|| format!("nest_comparison: {} run {}", p.case.as_str(), p.run))?;
            on_done();
            Ok((p, out))
        })
        .collect()
}
