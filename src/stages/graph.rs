//! Every stage instance the config defines: the base run, the seed ensemble, every sweep.
//!
//! The ensemble and the sweeps are *variants* of the base config (see [`crate::config::sweeps`]):
//! the same stage kinds, run with a few keys overridden. A variant's instance gets its own
//! [`StageId`], but its artifact is found by its key, which hashes only the config slice the stage
//! reads: so the random network of one seed is simulated once for all values of an anisotropic
//! axis, and a sweep point at the default values reuses the ensemble's artifacts.

use std::collections::BTreeMap;

use anyhow::Result;

use super::{Stage, StageId, StageKind, VariantName};
use crate::analysis::nest_comparison::NestComparisonStage;
use crate::analysis::readout::ReadoutStage;
use crate::analysis::readout_summary::ReadoutSummaryStage;
use crate::analysis::stability::StabilityStage;
use crate::analysis::stability_summary::StabilitySummaryStage;
use crate::analysis::sweep::{SweepMember, SweepStage};
use crate::analysis::trajectories_stage::TrajectoriesStage;
use crate::config::sweeps::{ensemble_seeds, seed_overrides};
use crate::config::{ChainStage, Loaded, Net, Sweep};
use crate::figures::static_stage::FiguresStaticStage;
use crate::network::stage::ConnectivityStage;
use crate::report::ensemble::EnsembleStage;
use crate::report::stage::ReportStage;
use crate::sim::stage::SpikesStage;
use crate::sim::timing_stage::TimingsStage;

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

/// Stage kinds that write `numbers.parquet`.
pub const REPORTING: [StageKind; 8] = [
    StageKind::Connectivity,
    StageKind::Stability,
    StageKind::StabilitySummary,
    StageKind::Readout,
    StageKind::ReadoutSummary,
    StageKind::NestComparison,
    StageKind::FiguresStatic,
    StageKind::Timings,
];

impl Graph {
    pub fn new(cfg: &Loaded) -> Result<Graph> {
        let mut g = Graph {
            stages: BTreeMap::new(),
            configs: BTreeMap::new(),
            all: Vec::new(),
            sweeps: Vec::new(),
        };
        g.configs.insert(VariantName::BASE, cfg.clone());
        g.add_chain(
            VariantName::BASE,
            &Net::ALL,
            &[ChainStage::Stability, ChainStage::Readout],
        );
        g.add(Box::new(StabilitySummaryStage {
            variant: VariantName::BASE,
        }));
        g.add(Box::new(ReadoutSummaryStage));
        g.add(Box::new(NestComparisonStage));
        g.add(Box::new(FiguresStaticStage));
        g.add(Box::new(TimingsStage));
        let sources: Vec<StageId> = g
            .stages
            .keys()
            .filter(|id| REPORTING.contains(&id.kind))
            .copied()
            .collect();

        let generator = cfg.config.ensemble.generator;
        let mut members = Vec::new();
        for seed in ensemble_seeds(&cfg.config) {
            let v = g.variant(
                cfg,
                &format!("seed {seed}"),
                seed_overrides(generator, seed),
            )?;
            g.add_chain(v, &Net::ALL, &[ChainStage::Stability, ChainStage::Readout]);
            g.add(Box::new(StabilitySummaryStage { variant: v }));
            members.extend(
                g.stages
                    .keys()
                    .filter(|id| id.variant == v && REPORTING.contains(&id.kind))
                    .map(|id| (seed, *id)),
            );
        }
        let ensemble = (!members.is_empty()).then(|| StageId::new(StageKind::Ensemble));
        if ensemble.is_some() {
            g.add(Box::new(EnsembleStage { members }));
        }
        g.add(Box::new(ReportStage { sources, ensemble }));
        g.all = g.stages.keys().copied().collect();

        for sweep in &cfg.source.sweeps {
            let plan = g.add_sweep(cfg, sweep)?;
            g.sweeps.push(plan);
        }
        Ok(g)
    }

    fn add(&mut self, stage: Box<dyn Stage>) {
        self.stages.insert(stage.id(), stage);
    }

    fn variant(
        &mut self,
        base: &Loaded,
        name: &str,
        overrides: Vec<(String, toml::Value)>,
    ) -> Result<VariantName> {
        let v = VariantName::new(name);
        if let std::collections::btree_map::Entry::Vacant(e) = self.configs.entry(v) {
            e.insert(base.variant(overrides)?);
        }
        Ok(v)
    }

    /// connectivity → spikes → the requested analyses, for each network, in one variant.
    fn add_chain(&mut self, v: VariantName, nets: &[Net], upto: &[ChainStage]) -> Vec<StageId> {
        let mut targets = Vec::new();
        let needs_trajectories = upto.contains(&ChainStage::Readout);
        if needs_trajectories {
            self.add(Box::new(TrajectoriesStage { variant: v }));
        }
        for &net in nets {
            self.add(Box::new(ConnectivityStage { net, variant: v }));
            if upto.iter().any(|s| *s != ChainStage::Connectivity) {
                self.add(Box::new(SpikesStage { net, variant: v }));
            }
            if upto.contains(&ChainStage::Stability) {
                self.add(Box::new(StabilityStage { net, variant: v }));
            }
            if needs_trajectories {
                self.add(Box::new(ReadoutStage { net, variant: v }));
            }
            for s in upto {
                let kind = match s {
                    ChainStage::Connectivity => StageKind::Connectivity,
                    ChainStage::Spikes => StageKind::Spikes,
                    ChainStage::Stability => StageKind::Stability,
                    ChainStage::Readout => StageKind::Readout,
                };
                targets.push(StageId::for_net(kind, net).in_variant(v));
            }
        }
        targets
    }

    fn add_sweep(&mut self, cfg: &Loaded, sweep: &Sweep) -> Result<SweepPlan> {
        let mut units = Vec::new();
        let mut members = Vec::new();
        for seed in sweep.seeds(&cfg.config) {
            for point in &sweep.points {
                let mut overrides = point.values.clone();
                overrides.extend(seed_overrides(sweep.def.generator, seed));
                let name = format!("{} p{} seed {seed}", sweep.name, point.index);
                let v = self.variant(cfg, &name, overrides)?;
                let targets = self.add_chain(v, &sweep.def.networks, &sweep.def.stages);
                members.extend(
                    targets
                        .iter()
                        .filter(|id| REPORTING.contains(&id.kind))
                        .map(|id| SweepMember {
                            point: point.index,
                            seed,
                            id: *id,
                        }),
                );
                units.push(SweepUnit {
                    seed,
                    point: point.index,
                    targets,
                });
            }
        }
        let stage = SweepStage {
            sweep: sweep.clone(),
            members,
        };
        let id = stage.id();
        self.add(Box::new(stage));
        Ok(SweepPlan {
            name: sweep.name.clone(),
            stage: id,
            units,
        })
    }

    pub fn sweep(&self, name: &str) -> Option<&SweepPlan> {
        self.sweeps.iter().find(|s| s.name == name)
    }
}
