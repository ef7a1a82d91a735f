//! The stages: each reads its inputs' artifacts, calls the science and writes its own artifacts.
//!
//! This layer sits between the science (`network`, `sim`, `stats`, `analysis`, `figures`,
//! `report`: pure functions on plain data) and the engine (`pipeline`: keys, plans, the cache,
//! which knows the [`Stage`](crate::pipeline::Stage) trait and no stage kind). One file per stage
//! kind; [`graph`] says which instances a config defines. Where a new stage goes and what it may
//! know: docs/architecture.md.
//!
//! * [`connectivity`] — draws one reservoir (`neurons`, `edges`, `degrees`)
//! * [`drive`] — each population pair's input per target neuron, against the stated side's
//! * [`spikes`] — the 25-trial protocol with the pooling layer on one reservoir
//! * [`trajectories`] — the seven target trajectories, binned
//! * [`stability`] — the trial-to-trial measures of one network
//! * [`readout`] — the linear read-outs of one network
//! * [`stability_summary`], [`readout_summary`] — the between-network tests and Figs. 5, 6, S1, S2
//! * [`nest_comparison`] — Fig. 3: the same network in the NEST reference and on Loihi
//! * [`figures_static`] — Figs. 1, 2, 4 (geometry, landscape, stream run)
//! * [`timings`] — wall time per trial (the one non-reproducible artifact)
//! * [`ensemble`], [`report`] — the seed ensemble's numbers and REPORT.md
//! * [`sweep`] — one sweep's tables, figure and SWEEPS.md section (and its locations study)
//! * [`graph`] — every stage instance of a config: the base run, the ensemble, the sweeps
//! * [`kind`] — the stage kinds, their order and directory names

pub mod connectivity;
pub mod drive;
pub mod ensemble;
pub mod figures_static;
pub mod graph;
pub mod nest_comparison;
pub mod readout;
pub mod readout_summary;
pub mod report;
pub mod spikes;
pub mod stability;
pub mod stability_summary;
pub mod sweep;
pub mod timings;
pub mod trajectories;

use anyhow::Result;

use crate::figures::{render, Figure};
use crate::pipeline::Ctx;

/// The stage kinds, in the order their instances are listed (and their directory names).
pub mod kind {
    use crate::config::ChainStage;
    use crate::pipeline::StageKind;

    pub const CONNECTIVITY: StageKind = StageKind::new(0, "connectivity");
    /// Each pair's input per target neuron, recounted from the edges (docs/model.md §12).
    pub const DRIVE: StageKind = StageKind::new(1, "drive");
    pub const SPIKES: StageKind = StageKind::new(2, "spikes");
    pub const STABILITY: StageKind = StageKind::new(3, "stability");
    /// Between-network stability tests and Figs. 5, S2 (both networks).
    pub const STABILITY_SUMMARY: StageKind = StageKind::new(4, "stability_summary");
    pub const TRAJECTORIES: StageKind = StageKind::new(5, "trajectories");
    pub const READOUT: StageKind = StageKind::new(6, "readout");
    /// Read-out figures 6, S1 and cross-network read-out tests (both networks).
    pub const READOUT_SUMMARY: StageKind = StageKind::new(7, "readout_summary");
    pub const NEST_COMPARISON: StageKind = StageKind::new(8, "nest_comparison");
    pub const FIGURES_STATIC: StageKind = StageKind::new(9, "figures_static");
    /// Wall-clock time per trial (the one non-reproducible artifact).
    pub const TIMINGS: StageKind = StageKind::new(10, "timings");
    /// Numbers of every ensemble seed's run, and their summary.
    pub const ENSEMBLE: StageKind = StageKind::new(11, "ensemble");
    pub const REPORT: StageKind = StageKind::new(12, "report");
    /// One sweep's table, summary, figure and SWEEPS.md section (one instance per sweep).
    pub const SWEEP: StageKind = StageKind::family(13, "sweep");

    pub const ALL: [StageKind; 14] = [
        CONNECTIVITY,
        DRIVE,
        SPIKES,
        STABILITY,
        STABILITY_SUMMARY,
        TRAJECTORIES,
        READOUT,
        READOUT_SUMMARY,
        NEST_COMPARISON,
        FIGURES_STATIC,
        TIMINGS,
        ENSEMBLE,
        REPORT,
        SWEEP,
    ];

    /// The kind of a stage a sweep's chains run to (`[sweeps.NAME] stages`).
    pub fn of_chain(stage: ChainStage) -> StageKind {
        match stage {
            ChainStage::Connectivity => CONNECTIVITY,
            ChainStage::Spikes => SPIKES,
            ChainStage::Stability => STABILITY,
            ChainStage::Readout => READOUT,
        }
    }

    /// The chain stage of a kind, if it is one.
    pub fn chain_stage(kind: StageKind) -> Option<ChainStage> {
        [
            ChainStage::Connectivity,
            ChainStage::Spikes,
            ChainStage::Stability,
            ChainStage::Readout,
        ]
        .into_iter()
        .find(|&s| of_chain(s) == kind)
    }
}

/// Renders `fig` as `<stem>.png` and `<stem>.svg` of `size` pixels, records both as artifacts of
/// the running stage and publishes them under the configured figures directory.
pub fn save_figure(ctx: &mut Ctx, stem: &str, size: (u32, u32), fig: &impl Figure) -> Result<()> {
    let png = format!("{stem}.png");
    let svg_text = render(fig, size, &ctx.output_path(&png))?;
    ctx.record_written(&png)?;
    let svg = format!("{stem}.svg");
    ctx.write_bytes(&svg, svg_text.as_bytes())?;
    let dir = ctx
        .config()
        .paths
        .figures_dir
        .trim_end_matches('/')
        .to_string();
    ctx.publish(&png, &format!("{dir}/{png}"));
    ctx.publish(&svg, &format!("{dir}/{svg}"));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::kind;

    #[test]
    fn kinds_are_listed_in_their_order_with_distinct_names() {
        let mut sorted = kind::ALL;
        sorted.sort();
        assert_eq!(sorted, kind::ALL);
        let names: std::collections::BTreeSet<&str> =
            kind::ALL.iter().map(|k| k.as_str()).collect();
        assert_eq!(names.len(), kind::ALL.len());
        assert!(kind::ALL
            .iter()
            .filter(|k| k.collects_family())
            .eq([&kind::SWEEP]));
    }
}
