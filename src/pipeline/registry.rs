//! Every stage instance the config asks for.

use anyhow::Result;

use super::{Stage, StageId, StageKind};
use crate::analysis::nest_comparison::NestComparisonStage;
use crate::analysis::readout::ReadoutStage;
use crate::analysis::readout_summary::ReadoutSummaryStage;
use crate::analysis::stability::StabilityStage;
use crate::analysis::stability_summary::StabilitySummaryStage;
use crate::analysis::trajectories_stage::TrajectoriesStage;
use crate::config::{Loaded, Net};
use crate::figures::static_stage::FiguresStaticStage;
use crate::network::stage::ConnectivityStage;
use crate::report::ensemble::EnsembleStage;
use crate::report::stage::ReportStage;
use crate::sim::stage::SpikesStage;
use crate::sim::timing_stage::TimingsStage;

/// The paper's run (`None`) and, with `[ensemble] seeds = N`, one run per native seed.
pub fn stages(cfg: &Loaded) -> Result<Vec<Box<dyn Stage>>> {
    let mut out: Vec<Box<dyn Stage>> = vec![Box::new(TrajectoriesStage)];
    let seeds: Vec<Option<u64>> = std::iter::once(None)
        .chain(
            (0..cfg.config.ensemble.seeds as u64)
                .map(|i| Some(cfg.config.seeds.ensemble_first + i)),
        )
        .collect();
    for &seed in &seeds {
        for net in Net::ALL {
            out.push(Box::new(ConnectivityStage {
                net,
                ensemble_seed: seed,
            }));
            out.push(Box::new(SpikesStage {
                net,
                ensemble_seed: seed,
            }));
            out.push(Box::new(StabilityStage {
                net,
                ensemble_seed: seed,
            }));
            out.push(Box::new(ReadoutStage {
                net,
                ensemble_seed: seed,
            }));
        }
        out.push(Box::new(StabilitySummaryStage {
            ensemble_seed: seed,
        }));
    }
    out.push(Box::new(ReadoutSummaryStage));
    out.push(Box::new(NestComparisonStage));
    out.push(Box::new(FiguresStaticStage));
    out.push(Box::new(TimingsStage));

    // Every per-seed stage that reports numbers feeds the ensemble; every paper-run stage the report.
    let members: Vec<StageId> = out
        .iter()
        .map(|s| s.id())
        .filter(|id| id.seed.is_some() && REPORTING.contains(&id.kind))
        .collect();
    let ensemble = (!members.is_empty()).then(|| StageId::new(StageKind::Ensemble));
    if ensemble.is_some() {
        out.push(Box::new(EnsembleStage { members }));
    }
    let sources: Vec<StageId> = out
        .iter()
        .map(|s| s.id())
        .filter(|id| id.seed.is_none() && REPORTING.contains(&id.kind))
        .collect();
    out.push(Box::new(ReportStage { sources, ensemble }));
    Ok(out)
}

/// Stage kinds that write `numbers.parquet`.
const REPORTING: [StageKind; 8] = [
    StageKind::Connectivity,
    StageKind::Stability,
    StageKind::StabilitySummary,
    StageKind::Readout,
    StageKind::ReadoutSummary,
    StageKind::NestComparison,
    StageKind::FiguresStatic,
    StageKind::Timings,
];
