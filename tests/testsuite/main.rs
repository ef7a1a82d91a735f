//! The integration tests, as one test binary (cargo's own `tests/testsuite` layout): one link of
//! arrow, parquet, faer and plotters instead of one per file, and one process in which the tests
//! that read a cold run of the paper share it (`common::paper_run`).
//!
//! Each module was a test file of its own; `cargo test --release -- sweep::` runs one of them.

mod common;
mod reference;

mod config_doc;
mod config_errors;
mod connectivity_native;
mod connectivity_pelenet;
mod crate_docs;
mod crosscheck_loihi;
mod crosscheck_nest;
mod crosscheck_stats;
mod diff_cli;
mod docs_links;
mod ensemble;
mod figures_all;
mod figures_static;
mod fresh_outputs;
mod inputs;
mod interop;
mod layering;
mod nest_comparison;
mod nest_engine;
mod pipeline_dag;
mod readout;
mod report;
mod simulate_cli;
mod size_duration;
mod slurm;
mod spikes_pelenet;
mod stability;
mod stats_cases_cli;
mod sweep;
mod trajectory_files;
mod workflow;
