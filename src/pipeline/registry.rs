//! Every stage instance the config asks for.

use anyhow::Result;

use super::Stage;
use crate::config::{Loaded, Net};
use crate::analysis::readout::ReadoutStage;
use crate::analysis::readout_summary::ReadoutSummaryStage;
use crate::analysis::trajectories_stage::TrajectoriesStage;
use crate::network::stage::ConnectivityStage;
use crate::sim::stage::SpikesStage;

pub fn stages(cfg: &Loaded) -> Result<Vec<Box<dyn Stage>>> {
    let mut out: Vec<Box<dyn Stage>> = Vec::new();
    let seeds: Vec<Option<u64>> = std::iter::once(None)
        .chain((0..cfg.config.ensemble.seeds as u64).map(|i| Some(cfg.config.seeds.ensemble_first + i)))
        .collect();
    for &seed in &seeds {
        for net in Net::ALL {
            out.push(Box::new(ConnectivityStage { net, ensemble_seed: seed }));
            out.push(Box::new(SpikesStage { net, ensemble_seed: seed }));
            out.push(Box::new(ReadoutStage { net, ensemble_seed: seed }));
        }
    }
    out.push(Box::new(TrajectoriesStage));
    out.push(Box::new(ReadoutSummaryStage));
    Ok(out)
}
