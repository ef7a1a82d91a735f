//! # aniso — the Loihi trajectory paper, rebuilt without the chip
//!
//! One config file (`pipeline.toml`) drives a staged, content-addressed pipeline that rebuilds
//! every figure and statistic of Michaelis, Lehr & Tetzlaff (2020). Modules follow the data:
//!
//! * [`config`] — `pipeline.toml` → typed, validated [`config::Config`] (errors name key and line)
//! * [`network`] — the anisotropic and random reservoirs (native and the authors' exact generator)
//!   and the `connectivity` stage
//! * [`sim`] — the bit-accurate Loihi compartment, the 25-trial protocol, pooling, the NEST-style
//!   `iaf_psc_alpha` simulator, the `spikes` and `timings` stages, `aniso simulate`
//! * [`analysis`] — stability, read-outs, target trajectories, the NEST comparison and parameter
//!   sweeps, as stages
//! * [`stats`] — scipy/statsmodels-exact statistics and the paper's legacy conventions
//! * [`figures`] — every figure, PNG and SVG from the same code
//! * [`numbers`] — `numbers.parquet`, the reported numbers of a stage
//! * [`report`] — REPORT.md and the seed ensemble
//! * [`pipeline`] — the stage DAG: config variants, keys known before running, a ready-queue
//!   scheduler, verified Parquet artifacts in a cache many writers share, shards and Slurm scripts
//! * [`table`] — flat typed tables and their Parquet form
//! * [`rng`] — seeded ChaCha8 streams, one per purpose
//! * `simd` — hot loops compiled for AVX-512 / AVX2 / baseline, picked at run time (same bits)
//! * [`cli`] — the command line
//! * [`sweep_cli`] — `aniso sweep NAME`: locally, one shard, or as a Slurm job array; SWEEPS.md
//!
//! A stage is a pure function from its config slice and its inputs' artifacts to its own
//! artifacts; see [`pipeline::Stage`]. `cargo run --release -- all` builds everything.

// `cargo doc` fails on a doc link that does not resolve, rather than warning.
#![deny(rustdoc::broken_intra_doc_links, rustdoc::private_intra_doc_links)]

pub mod analysis;
pub mod cli;
pub mod config;
pub mod figures;
pub mod network;
pub mod numbers;
pub mod pipeline;
pub mod report;
pub mod rng;
pub mod sim;
mod simd;
pub mod stats;
pub mod sweep_cli;
pub mod table;
