//! The stage DAG: content-addressed, verified, atomic, locked.
//!
//! A [`Stage`] declares its upstream stages and the slice of the config it reads. Its key is
//! blake3(stage name ‖ code version ‖ canonical JSON of the slice ‖ the artifact hashes of its
//! inputs) — so, like cargo's fingerprints, a stage reruns exactly when something it reads
//! changed. Artifacts live in `data/cache/<stage-dir>/<key>/` with a `manifest.json` listing every
//! file's blake3, size and row count; a file that fails verification is reported and recomputed,
//! never read. A stage writes into a temporary directory that is renamed into place only after
//! the manifest is written, and one exclusive lock file serialises processes sharing a cache.
//!
//! * [`manifest`] — the manifest and hashing helpers
//! * [`cache`] — directories, verification, atomic commit, the lock
//! * [`ctx`] — what a running stage sees: its config, its inputs' tables, its output writer
//! * [`runner`] — planning, running (independent stages in parallel) and `status`
//! * [`progress`] — progress bars and the one summary line per stage
//! * [`registry`] — every stage instance the config asks for

pub mod cache;
pub mod ctx;
pub mod manifest;
pub mod progress;
pub mod registry;
pub mod runner;

use std::fmt;

use anyhow::Result;

use crate::config::{Loaded, Net};
pub use ctx::Ctx;

/// What a stage computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StageKind {
    Connectivity,
    Spikes,
    Stability,
    /// Between-network stability tests and Figs. 5, S2 (both networks).
    StabilitySummary,
    Trajectories,
    Readout,
    /// Read-out figures 6, S1 and cross-network read-out tests (both networks).
    ReadoutSummary,
    NestComparison,
    FiguresStatic,
    /// Wall-clock time per trial (the one non-reproducible artifact).
    Timings,
    /// Numbers of every native-seed run, and their summary.
    Ensemble,
    Report,
}

impl StageKind {
    pub const ALL: [StageKind; 12] = [
        StageKind::Connectivity,
        StageKind::Spikes,
        StageKind::Stability,
        StageKind::StabilitySummary,
        StageKind::Trajectories,
        StageKind::Readout,
        StageKind::ReadoutSummary,
        StageKind::NestComparison,
        StageKind::FiguresStatic,
        StageKind::Timings,
        StageKind::Ensemble,
        StageKind::Report,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            StageKind::Connectivity => "connectivity",
            StageKind::Spikes => "spikes",
            StageKind::Stability => "stability",
            StageKind::StabilitySummary => "stability_summary",
            StageKind::Trajectories => "trajectories",
            StageKind::Readout => "readout",
            StageKind::ReadoutSummary => "readout_summary",
            StageKind::NestComparison => "nest_comparison",
            StageKind::FiguresStatic => "figures_static",
            StageKind::Timings => "timings",
            StageKind::Ensemble => "ensemble",
            StageKind::Report => "report",
        }
    }
}

/// One stage instance: a kind, optionally for one network and one ensemble seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StageId {
    pub kind: StageKind,
    pub net: Option<Net>,
    /// `Some(seed)` for a seed-ensemble member (native generator); `None` for the paper's run.
    pub seed: Option<u64>,
}

impl StageId {
    pub fn new(kind: StageKind) -> Self {
        StageId {
            kind,
            net: None,
            seed: None,
        }
    }
    pub fn for_net(kind: StageKind, net: Net) -> Self {
        StageId {
            kind,
            net: Some(net),
            seed: None,
        }
    }
    pub fn with_seed(self, seed: Option<u64>) -> Self {
        StageId { seed, ..self }
    }

    /// Directory name under `data/cache/`, e.g. `connectivity-anisotropic` or
    /// `spikes-random-seed1003`.
    pub fn dir_name(&self) -> String {
        let mut s = self.kind.as_str().to_string();
        if let Some(n) = self.net {
            s.push('-');
            s.push_str(n.as_str());
        }
        if let Some(seed) = self.seed {
            s.push_str(&format!("-seed{seed}"));
        }
        s
    }
}

impl fmt::Display for StageId {
    /// `connectivity[anisotropic]`, `spikes[random, seed 1003]`, `report`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.kind.as_str())?;
        match (self.net, self.seed) {
            (None, None) => Ok(()),
            (Some(n), None) => write!(f, "[{}]", n.as_str()),
            (None, Some(s)) => write!(f, "[seed {s}]"),
            (Some(n), Some(s)) => write!(f, "[{}, seed {s}]", n.as_str()),
        }
    }
}

/// The contract every stage fulfils. A stage is a pure function of its config slice and its
/// inputs' artifacts: it reads inputs and writes outputs only through [`Ctx`].
pub trait Stage: Send + Sync {
    fn id(&self) -> StageId;
    /// Bump when the stage's output changes for the same inputs.
    fn version(&self) -> u32;
    fn inputs(&self) -> Vec<StageId>;
    /// Only what the stage reads, as JSON (object keys are sorted when hashed).
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value>;
    fn run(&self, ctx: &mut Ctx) -> Result<()>;
}
