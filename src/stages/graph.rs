//! Every stage instance the config defines: the base run, the seed ensemble, every sweep.
//!
//! The ensemble and the sweeps are *variants* of the base config (see [`crate::config::sweeps`]):
//! the same stage kinds, run with a few keys overridden. A variant's instance gets its own
//! [`StageId`], but its artifact is found by its key, which hashes only the config slice the stage
//! reads: so the random network of one seed is simulated once for all values of an anisotropic
//! axis, and a sweep point at the default values reuses the ensemble's artifacts.

use std::collections::BTreeMap;
use std::ops::{Deref, DerefMut};

use anyhow::Result;

use super::connectivity::ConnectivityStage;
use super::drive::{DriveInputs, DriveStage};
use super::ensemble::EnsembleStage;
use super::figures_static::FiguresStaticStage;
use super::kind;
use super::nest_comparison::NestComparisonStage;
use super::readout::ReadoutStage;
use super::readout_summary::ReadoutSummaryStage;
use super::report::ReportStage;
use super::spikes::SpikesStage;
use super::stability::StabilityStage;
use super::stability_summary::StabilitySummaryStage;
use super::sweep::{ChainShape, LocationsReadout, SweepMember, SweepStage};
use super::timings::TimingsStage;
use super::trajectories::TrajectoriesStage;
use crate::config::sweeps::{ensemble_seeds, location_layouts, seed_overrides};
use crate::config::{ChainStage, Loaded, Net, Study, Sweep};
use crate::pipeline::graph::{Graph, SweepPlan, SweepUnit};
use crate::pipeline::{Stage, StageId, StageKind, VariantName};
use crate::sim::setup::{input_neurons, pool_params};

/// Stage kinds that write `numbers.parquet`.
pub const REPORTING: [StageKind; 8] = [
    kind::CONNECTIVITY,
    kind::STABILITY,
    kind::STABILITY_SUMMARY,
    kind::READOUT,
    kind::READOUT_SUMMARY,
    kind::NEST_COMPARISON,
    kind::FIGURES_STATIC,
    kind::TIMINGS,
];

/// Every stage instance `cfg` defines, for the engine to plan and run.
pub fn build(cfg: &Loaded) -> Result<Graph> {
    Builder(Graph {
        stages: BTreeMap::new(),
        configs: BTreeMap::new(),
        all: Vec::new(),
        sweeps: Vec::new(),
    })
    .build(cfg)
}

/// The graph while it is being built.
struct Builder(Graph);

impl Deref for Builder {
    type Target = Graph;
    fn deref(&self) -> &Graph {
        &self.0
    }
}

impl DerefMut for Builder {
    fn deref_mut(&mut self) -> &mut Graph {
        &mut self.0
    }
}

impl Builder {
    fn build(mut self, cfg: &Loaded) -> Result<Graph> {
        let g = &mut self;
        g.configs.insert(VariantName::BASE, cfg.clone());
        g.add_chain(
            VariantName::BASE,
            &Net::ALL,
            &[ChainStage::Stability, ChainStage::Readout],
        )?;
        g.add(Box::new(StabilitySummaryStage {
            variant: VariantName::BASE,
        }));
        g.add(Box::new(ReadoutSummaryStage));
        g.add(Box::new(NestComparisonStage));
        g.add(Box::new(FiguresStaticStage));
        g.add(Box::new(TimingsStage));
        // The report shows every number but the wall-clock ones (TIMINGS.md has those).
        // And the drive of both networks (NUMBERS.csv's, not a row of REPORT.md).
        let sources: Vec<StageId> = g
            .stages
            .keys()
            .filter(|id| {
                (REPORTING.contains(&id.kind) && id.kind != kind::TIMINGS) || id.kind == kind::DRIVE
            })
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
            g.add_chain(v, &Net::ALL, &[ChainStage::Stability, ChainStage::Readout])?;
            g.add(Box::new(StabilitySummaryStage { variant: v }));
            members.extend(
                g.stages
                    .keys()
                    .filter(|id| id.variant == v && REPORTING.contains(&id.kind))
                    .map(|id| (seed, *id)),
            );
        }
        let ensemble = (!members.is_empty()).then(|| StageId::new(kind::ENSEMBLE));
        if ensemble.is_some() {
            g.add(Box::new(EnsembleStage { members }));
        }
        g.add(Box::new(ReportStage { sources, ensemble }));
        g.all = g.stages.keys().copied().collect();

        // A sweep whose points do not fit this config is left out (`Loaded::skipped_sweeps`).
        for sweep in cfg.source.sweeps.iter().filter(|s| s.invalid.is_empty()) {
            let plan = g.add_sweep(cfg, sweep)?;
            g.sweeps.push(plan);
        }
        Ok(self.0)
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

    /// connectivity (and its drive) → spikes → the requested analyses, for each network, in
    /// one variant.
    fn add_chain(
        &mut self,
        v: VariantName,
        nets: &[Net],
        upto: &[ChainStage],
    ) -> Result<Vec<StageId>> {
        let mut targets = Vec::new();
        let needs_trajectories = upto.contains(&ChainStage::Readout);
        if needs_trajectories {
            self.add(Box::new(TrajectoriesStage { variant: v }));
        }
        let mut references = self.drive_references(v)?;
        for &net in nets {
            self.add(Box::new(ConnectivityStage { net, variant: v }));
            self.add(Box::new(DriveStage {
                net,
                variant: v,
                reference: references[net as usize].take(),
            }));
            if upto.iter().any(|s| *s != ChainStage::Connectivity) {
                self.add(Box::new(SpikesStage { net, variant: v }));
            }
            if upto.contains(&ChainStage::Stability) {
                self.add(Box::new(StabilityStage { net, variant: v }));
            }
            if needs_trajectories {
                self.add(Box::new(ReadoutStage { net, variant: v }));
            }
            for &s in upto {
                targets.push(StageId::for_net(kind::of_chain(s), net).in_variant(v));
            }
        }
        Ok(targets)
    }

    /// What the drive of `v`'s networks is compared with: the same variant with `[size]` as the
    /// paper's (the stated side, repeats collapsed, weights per draw, the input fixed), for each
    /// network a size rule rewrote; `None` for the others (each is its own reference).
    fn drive_references(&self, v: VariantName) -> Result<[Option<DriveInputs>; 2]> {
        let loaded = &self.configs[&v];
        let c = &loaded.config;
        let resized = [
            c.network.anisotropic.scaled_weights.is_some(),
            c.network.random.scaled_weights.is_some(),
        ];
        if !resized.contains(&true) {
            return Ok([None, None]);
        }
        let mut overrides: Vec<(String, toml::Value)> = loaded
            .overrides
            .iter()
            .filter(|(k, _)| !k.starts_with("size."))
            .cloned()
            .collect();
        for (k, value) in [
            ("size.side", toml::Value::Integer(0)),
            ("size.weights", toml::Value::String("per_draw".into())),
            ("size.duplicates", toml::Value::String("collapse".into())),
            ("size.input", toml::Value::String("fixed".into())),
        ] {
            overrides.push((k.to_string(), value));
        }
        let paper = loaded.variant(overrides)?;
        Ok(Net::ALL.map(|net| resized[net as usize].then(|| DriveInputs::of(&paper.config, net))))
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
                let mut targets = self.add_chain(v, &sweep.def.networks, &sweep.def.stages)?;
                // The drive of every chain is the sweep's too, so a shard computes it.
                targets.extend(
                    sweep
                        .def
                        .networks
                        .iter()
                        .map(|&net| StageId::for_net(kind::DRIVE, net).in_variant(v)),
                );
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
        // Every chain's drive, and its connectivity's numbers (the weights' rounding error).
        let drives: Vec<SweepMember> = units
            .iter()
            .flat_map(|u| {
                let v = VariantName::new(&format!("{} p{} seed {}", sweep.name, u.point, u.seed));
                sweep.def.networks.iter().flat_map(move |&net| {
                    [kind::DRIVE, kind::CONNECTIVITY].map(|k| SweepMember {
                        point: u.point,
                        seed: u.seed,
                        id: StageId::for_net(k, net).in_variant(v),
                    })
                })
            })
            .collect();
        // Every chain's spikes, when the chains run that far: the silence rule reads them, and so
        // does a locations study.
        let has_spikes = sweep
            .def
            .stages
            .iter()
            .any(|s| *s != ChainStage::Connectivity);
        let spikes: Vec<SweepMember> = if has_spikes {
            units
                .iter()
                .flat_map(|u: &SweepUnit| {
                    sweep.def.networks.iter().map(move |&net| SweepMember {
                        point: u.point,
                        seed: u.seed,
                        id: StageId::for_net(kind::SPIKES, net).in_variant(VariantName::new(
                            &format!("{} p{} seed {}", sweep.name, u.point, u.seed),
                        )),
                    })
                })
                .collect()
        } else {
            Vec::new()
        };
        // The E neurons and input patch of every (point, network), from the point's config (the
        // same for every seed).
        let mut shapes = Vec::new();
        if has_spikes {
            for u in units.iter().filter(|u| u.seed == units[0].seed) {
                let v = VariantName::new(&format!("{} p{} seed {}", sweep.name, u.point, u.seed));
                let point_config = &self.configs[&v].config;
                for &net in &sweep.def.networks {
                    shapes.push(ChainShape {
                        point: u.point,
                        net,
                        neurons: point_config.exc_side(net).pow(2),
                        input: input_neurons(point_config, net)?,
                    });
                }
            }
        }
        let (layouts, readout) = match sweep.def.study {
            Some(Study::Locations) => {
                let layouts = location_layouts(
                    &sweep.name,
                    &sweep.def,
                    &sweep.points,
                    &cfg.source.doc,
                    &cfg.source.locator,
                )
                .map_err(|p| anyhow::anyhow!("{}", p.join("\n")))?;
                // A read-out over locations needs the targets (one trajectories stage: no axis
                // of a locations study changes them) and each network's pool size.
                let readout = match (sweep.def.readout_locations.is_empty(), units.first()) {
                    (false, Some(u)) => {
                        let v = VariantName::new(&format!(
                            "{} p{} seed {}",
                            sweep.name, u.point, u.seed
                        ));
                        self.add(Box::new(TrajectoriesStage { variant: v }));
                        let point_config = &self.configs[&v].config;
                        Some(LocationsReadout {
                            trajectories: StageId::new(kind::TRAJECTORIES).in_variant(v),
                            pool_neurons: layouts
                                .iter()
                                .map(|l| pool_params(point_config, l.net).n_pool())
                                .collect(),
                        })
                    }
                    _ => None,
                };
                (layouts, readout)
            }
            None => (Vec::new(), None),
        };
        let stage = SweepStage {
            sweep: sweep.clone(),
            members,
            drives,
            spikes,
            shapes,
            layouts,
            readout,
        };
        let id = stage.id();
        self.add(Box::new(stage));
        Ok(SweepPlan {
            name: sweep.name.clone(),
            stage: id,
            units,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::REPORTING;

    #[test]
    fn the_report_may_cite_exactly_the_stages_that_write_reproducible_numbers() {
        let names: Vec<&str> = REPORTING
            .iter()
            .filter(|&&k| k != super::kind::TIMINGS)
            .map(|k| k.as_str())
            .collect();
        assert_eq!(names, crate::report::source::NUMBER_STAGES);
    }
}
