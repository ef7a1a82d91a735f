//! # aniso — the Loihi trajectory paper, rebuilt without the chip
//!
//! One config file (`pipeline.toml`) drives a staged, content-addressed pipeline that rebuilds
//! every figure and statistic of Michaelis, Lehr & Tetzlaff (2020). The crate has three layers
//! (docs/architecture.md is the map; `tests/testsuite/layering.rs` keeps them apart):
//!
//! **The science** — pure functions on plain data; no stage, no cache, no artifact path:
//!
//! * [`config`] — `pipeline.toml` → typed, validated [`config::Config`] (errors name key and line)
//! * [`stats`] — scipy/statsmodels-exact statistics and the paper's legacy conventions
//! * [`network`] — the anisotropic and random reservoirs (native and the authors' exact generator)
//! * [`sim`] — the bit-accurate Loihi compartment, the 25-trial protocol, pooling, the NEST-style
//!   `iaf_psc_alpha` simulator
//! * [`analysis`] — stability, read-outs, target trajectories, the NEST comparison, sweep metrics
//! * [`figures`] — every figure, PNG and SVG from the same code
//! * [`report`] — REPORT.md's rows, verdicts, findings and Markdown
//!
//! **The stages** — pure functions of their config slice and their inputs' artifacts:
//!
//! * [`stages`] — one file per stage kind that reads its inputs' artifacts, calls the science and
//!   writes its own artifacts; [`stages::graph`] says which instances a config defines
//!
//! **The engine** — it knows the [`pipeline::Stage`] trait and no stage kind:
//!
//! * [`pipeline`] — keys known before running, a ready-queue scheduler, verified Parquet artifacts
//!   in a cache many writers share, shards and Slurm scripts
//!
//! **Beneath all three**, and **above them**:
//!
//! * [`table`] — flat typed tables and their Parquet form
//! * [`numbers`] — `numbers.parquet`, the reported numbers of a stage
//! * [`review`] — `NUMBERS.csv`, every reported number on a line, and what two of them disagree on
//! * [`rng`] — seeded ChaCha8 streams, one per purpose
//! * [`text`] — text that fits a width, by whole words and whole items
//! * `simd` — hot loops compiled for AVX-512 / AVX2 / baseline, picked at run time (same bits)
//! * [`cli`] — the command line: builds the graph with [`stages::graph::build`] and hands it to
//!   the engine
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
pub mod review;
pub mod rng;
pub mod sim;
mod simd;
pub mod stages;
pub mod stats;
pub mod table;
pub mod text;
