//! Stage `ensemble`: the numbers of every ensemble seed's run in one table, and their summary.
//!
//! With `[ensemble] seeds = N`, the graph adds, for each seed s = ensemble_first + i, a config
//! variant (`ensemble.generator`, both network seeds = s) and its whole chain connectivity →
//! spikes → stability / readout for both networks, each cached under its own key. This stage
//! collects their `numbers.parquet`.
//!
//! * `ensemble.parquet`: `seed: u64`, `statistic`, `network`, `convention: str`, `value: f64`
//! * `ensemble_summary.parquet`: `statistic`, `network`, `convention`, `n: u32`, `mean`, `sd` (ddof 1),
//!   `ci95_low`, `ci95_high: f64` — the 95 % confidence interval of the ensemble mean,
//!   mean ± t(0.975, n−1)·sd/√n (NaN for n < 2); non-finite values are left out.

use std::collections::BTreeMap;

use anyhow::Result;
use serde_json::json;

use super::kind;
use crate::config::Loaded;
use crate::numbers::{Numbers, FILE as NUMBERS};
use crate::pipeline::{Ctx, Stage, StageId};
use crate::stats::summary::summarise;
use crate::table::{Column, Table};

pub struct EnsembleStage {
    /// Every per-seed stage that writes `numbers.parquet`, with its seed.
    pub members: Vec<(u64, StageId)>,
}

impl Stage for EnsembleStage {
    fn id(&self) -> StageId {
        StageId::new(kind::ENSEMBLE)
    }
    fn version(&self) -> u32 {
        1
    }
    fn inputs(&self) -> Vec<StageId> {
        self.members.iter().map(|(_, id)| *id).collect()
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let seeds: Vec<u64> = self.members.iter().map(|(s, _)| *s).collect();
        Ok(json!({ "seeds": seeds, "generator": cfg.config.ensemble.generator }))
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let mut rows = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut groups: BTreeMap<(String, String, String), Vec<f64>> = BTreeMap::new();
        for &(seed, id) in &self.members {
            for r in Numbers::from_table(&ctx.read(&id, NUMBERS)?)?.rows {
                groups
                    .entry((r.statistic.clone(), r.network.clone(), r.convention.clone()))
                    .or_default()
                    .push(r.value);
                rows.0.push(seed);
                rows.1.push(r.statistic);
                rows.2.push(r.network);
                rows.3.push(r.convention);
                rows.4.push(r.value);
            }
        }
        ctx.write(
            "ensemble.parquet",
            &Table::new()
                .with("seed", Column::U64(rows.0))
                .with("statistic", Column::Str(rows.1))
                .with("network", Column::Str(rows.2))
                .with("convention", Column::Str(rows.3))
                .with("value", Column::F64(rows.4)),
        )?;
        let mut s = (
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
        );
        for ((stat, net, conv), values) in &groups {
            let sm = summarise(values);
            s.0.push(stat.clone());
            s.1.push(net.clone());
            s.2.push(conv.clone());
            s.3.push(sm.n as u32);
            s.4.push(sm.mean);
            s.5.push(sm.sd);
            s.6.push(sm.ci95.0);
            s.7.push(sm.ci95.1);
        }
        ctx.write(
            "ensemble_summary.parquet",
            &Table::new()
                .with("statistic", Column::Str(s.0))
                .with("network", Column::Str(s.1))
                .with("convention", Column::Str(s.2))
                .with("n", Column::U32(s.3))
                .with("mean", Column::F64(s.4))
                .with("sd", Column::F64(s.5))
                .with("ci95_low", Column::F64(s.6))
                .with("ci95_high", Column::F64(s.7)),
        )?;
        ctx.note(
            "seeds",
            self.members
                .iter()
                .map(|(seed, _)| seed)
                .collect::<std::collections::BTreeSet<_>>()
                .len(),
        );
        Ok(())
    }
}
