//! The stage DAG: content-addressed, verified, atomic, shared by many writers.
//!
//! A [`Stage`] declares its upstream stages and the slice of the config it reads. Its key is
//! blake3(stage directory ‖ code version ‖ canonical JSON of the slice ‖ its inputs' keys) — so,
//! like cargo's fingerprints, a stage reruns exactly when something it reads changed, and like a
//! Nix derivation the key is known before anything runs. Instances are (kind, network, variant):
//! the ensemble's seeds and a sweep's points are variants of the config, and instances of
//! different variants with equal keys share one artifact. Artifacts live in
//! `data/cache/<stage-dir>/<key>/` with a `manifest.json` listing every file's blake3, size and
//! row count; a file that fails verification is reported and recomputed, never read. A stage
//! writes into a temporary directory that is fsynced and renamed into place; writers on several
//! hosts may share one cache (first writer wins, see [`cache`]).
//!
//! * [`graph`] — what the engine is handed: the instances of one config, their variants' configs
//! * [`plan`] — keys and jobs (instances with equal keys run once) before anything runs
//! * [`scheduler`] — a ready queue: a job starts as soon as its own inputs are done
//! * [`runner`] — running a plan, `status`, `clean`, `status --times`
//! * [`cache`] — directories, verification, key locks, atomic and durable commits
//! * [`manifest`] — the manifest and hashing helpers
//! * [`ctx`] — what a running stage sees: its config, its inputs' tables, its output writer
//! * [`shard`] — a deterministic partition of a sweep's chains (`--shard I/N`)
//! * [`slurm`] — the sbatch scripts of a sweep, and submitting them
//! * [`progress`] — progress bars, the running-stages line and the one line per stage

pub mod cache;
pub mod ctx;
pub mod graph;
pub mod manifest;
pub mod plan;
pub mod progress;
pub mod runner;
pub mod scheduler;
pub mod shard;
pub mod slurm;

use std::fmt;

use anyhow::Result;

use crate::config::{Loaded, Net};
pub use ctx::Ctx;
pub use graph::Graph;

/// What a stage instance computes. The stage layer names the kinds (`crate::stages::kind`); the
/// engine orders, files and prints instances by their kind but knows none of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StageKind {
    /// Where instances of the kind sort (a graph lists, plans and reports them in this order).
    order: u8,
    name: &'static str,
    /// One instance per named family of variants (a sweep): it runs with the base config, and its
    /// variant name says which family it collects (also in its directory name).
    collects_family: bool,
}

impl StageKind {
    /// A kind whose instances run with their variant's config; `name` is its directory name.
    pub const fn new(order: u8, name: &'static str) -> Self {
        StageKind {
            order,
            name,
            collects_family: false,
        }
    }

    /// A kind with one instance per named family of variants (see [`StageKind::collects_family`]).
    pub const fn family(order: u8, name: &'static str) -> Self {
        StageKind {
            order,
            name,
            collects_family: true,
        }
    }

    pub fn as_str(self) -> &'static str {
        self.name
    }

    /// Whether an instance's variant names the family it collects rather than its config.
    pub fn collects_family(self) -> bool {
        self.collects_family
    }
}

/// Which config a stage instance runs with: the base config (`""`) or a variant of it, named like
/// `seed 1003` (an ensemble member) or `anisotropy p2 seed 1003` (a sweep point). For the `sweep`
/// kind it is the sweep's name. Names are interned, so ids stay `Copy`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VariantName(&'static str);

impl VariantName {
    pub const BASE: VariantName = VariantName("");

    pub fn new(name: &str) -> VariantName {
        static NAMES: std::sync::Mutex<std::collections::BTreeSet<&'static str>> =
            std::sync::Mutex::new(std::collections::BTreeSet::new());
        let mut names = NAMES.lock().expect("variant names");
        if let Some(n) = names.get(name) {
            return VariantName(n);
        }
        let leaked: &'static str = Box::leak(name.to_string().into_boxed_str());
        names.insert(leaked);
        VariantName(leaked)
    }

    pub fn is_base(self) -> bool {
        self.0.is_empty()
    }

    pub fn as_str(self) -> &'static str {
        self.0
    }
}

/// One stage instance: a kind, optionally for one network, in one variant of the config.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StageId {
    pub kind: StageKind,
    pub net: Option<Net>,
    pub variant: VariantName,
}

impl StageId {
    pub fn new(kind: StageKind) -> Self {
        StageId {
            kind,
            net: None,
            variant: VariantName::BASE,
        }
    }
    pub fn for_net(kind: StageKind, net: Net) -> Self {
        StageId {
            kind,
            net: Some(net),
            variant: VariantName::BASE,
        }
    }
    pub fn in_variant(self, variant: VariantName) -> Self {
        StageId { variant, ..self }
    }

    /// The config variant the instance runs with (an instance that collects a family, such as a
    /// sweep's own stage, runs with the base config; its `variant` field names the family).
    pub fn variant_config(&self) -> VariantName {
        if self.kind.collects_family() {
            VariantName::BASE
        } else {
            self.variant
        }
    }

    /// Directory name under `data/cache/`, e.g. `connectivity-anisotropic` or `sweep-anisotropy`
    /// (a family's name is part of its collecting kind's directory).
    /// Variants share their kind's directory: an artifact is found by its key, so variants whose
    /// config slices agree share one artifact.
    pub fn dir_name(&self) -> String {
        let mut s = self.kind.as_str().to_string();
        if let Some(n) = self.net {
            s.push('-');
            s.push_str(n.as_str());
        }
        if self.kind.collects_family() {
            s.push('-');
            s.push_str(self.variant.as_str());
        }
        s
    }
}

impl fmt::Display for StageId {
    /// `connectivity[anisotropic]`, `spikes[random, seed 1003]`, `sweep[anisotropy]`, `report`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.kind.as_str())?;
        let parts: Vec<&str> = self
            .net
            .map(|n| n.as_str())
            .into_iter()
            .chain((!self.variant.is_base()).then_some(self.variant.as_str()))
            .collect();
        if parts.is_empty() {
            Ok(())
        } else {
            write!(f, "[{}]", parts.join(", "))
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
    /// Rough seconds on 2 cores, to start long chains first: enough to order work, not to
    /// predict it.
    fn expected_seconds(&self) -> f64 {
        0.1
    }
    /// Checks the stage's own input files (outside the cache) before anything runs; the pipeline
    /// calls it for every planned instance, so a missing or malformed file stops the run first.
    fn preflight(&self, _cfg: &Loaded) -> Result<()> {
        Ok(())
    }
}
