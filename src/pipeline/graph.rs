//! What the engine is handed: every stage instance of one config, the config each variant runs
//! with, and which instances `aniso all` and each sweep build. The stage layer builds it
//! (`crate::stages::graph`); the engine plans and runs it without knowing what the stages do.

use std::collections::BTreeMap;

use super::{Stage, StageId, VariantName};
use crate::config::Loaded;

/// The whole stage graph of one config.
pub struct Graph {
    pub stages: BTreeMap<StageId, Box<dyn Stage>>,
    /// The config each variant runs with (`VariantName::BASE` is the file as written).
    pub configs: BTreeMap<VariantName, Loaded>,
    /// What `aniso all` builds: the base run, the ensemble and the report.
    pub all: Vec<StageId>,
    pub sweeps: Vec<SweepPlan>,
}

/// One sweep: its collecting stage and its chains, grouped into shardable units.
pub struct SweepPlan {
    pub name: String,
    pub stage: StageId,
    /// One unit per (seed, point): the chain stages of every network, seed-major so that the
    /// chains sharing a seed (and often its random network) sit next to each other.
    pub units: Vec<SweepUnit>,
}

pub struct SweepUnit {
    pub seed: u64,
    pub point: usize,
    pub targets: Vec<StageId>,
}

impl Graph {
    pub fn sweep(&self, name: &str) -> Option<&SweepPlan> {
        self.sweeps.iter().find(|s| s.name == name)
    }
}
