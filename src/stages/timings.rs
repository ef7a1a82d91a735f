//! Stage `timings`: our wall time per trial beside the chip's (REPORT.md's timing table).
//!
//! **The one artifact that is not bit-reproducible:** it holds wall-clock measurements, which depend
//! on the machine and its load. Everything else in the cache is a pure function of the config.
//! Nothing downstream uses these numbers for anything but the report's timing table.
//!
//! One trial = its 245-step block (30 reset steps, input, 210 recorded steps) on one thread, the
//! network already built (the chip's figures also exclude compiling the network). Our simulator
//! always integrates every compartment; it records E and pool spikes in the same pass, so "E
//! read-out" and "pool read-out" cost the same here — the chip's difference is USB probe traffic.
//!
//! `timings.parquet`: `network: str`, `trial: u16`, `repeat: u16`, `wall_s: f64`, `exc_spikes`,
//! `pool_spikes: u32`. `numbers.parquet`: `trial_wall_s_median` and `realtime_factor` per network
//! (robot time of the 200 read-out bins, 2 s at 100 Hz, over the median wall time). `TIMINGS.md`
//! (published to `paths.timings_path`): these beside the chip's per-trial times; REPORT.md links to
//! it and stays bit-reproducible.

use std::time::Instant;

use anyhow::Result;
use serde_json::json;

use super::connectivity::read_network;
use super::kind;
use crate::config::{Loaded, Net};
use crate::numbers::Numbers;
use crate::pipeline::{Ctx, Stage, StageId};
use crate::report::paper::{PaperValues, SHIPPED};
use crate::report::render::timings_markdown;
use crate::sim::protocol::PreparedProtocol;
use crate::sim::setup::{compartment, pool_params, protocol_params, reservoir_with};
use crate::table::{Column, Table};

const REPEATS: u16 = 3;

pub struct TimingsStage;

impl Stage for TimingsStage {
    fn id(&self) -> StageId {
        StageId::new(kind::TIMINGS)
    }
    fn expected_seconds(&self) -> f64 {
        3.0
    }
    fn version(&self) -> u32 {
        // 2: publishes TIMINGS.md (the table REPORT.md had).
        2
    }
    fn inputs(&self) -> Vec<StageId> {
        Net::ALL
            .iter()
            .map(|&n| StageId::for_net(kind::CONNECTIVITY, n))
            .collect()
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let c = &cfg.config;
        Ok(
            json!({ "loihi": c.loihi, "protocol": c.protocol, "pooling": c.pooling, "readout_bins": c.readout.n_bins, "bin_steps": c.readout.bin_steps, "repeats": REPEATS, "timings_path": c.paths.timings_path, "paper_values_blake3": blake3::hash(SHIPPED.as_bytes()).to_hex().to_string() }),
        )
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let cfg = ctx.config().clone();
        let mut rows = (
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
        );
        let mut numbers = Numbers::new();
        let robot_s = cfg.readout.n_bins as f64 * cfg.readout.bin_steps as f64 / 1000.0;
        let bar = ctx.progress_bar(
            (Net::ALL.len() * cfg.protocol.trials as usize * REPEATS as usize) as u64,
            "timing trials",
        );
        for net in Net::ALL {
            let conn = StageId::for_net(kind::CONNECTIVITY, net);
            let network = read_network(ctx, &conn)?;
            let reservoir = reservoir_with(&network, cfg.loihi.get(net).inh_weight_exp);
            let mut prepared = PreparedProtocol::new(
                &reservoir,
                &compartment(cfg.loihi.get(net)),
                Some(&pool_params(&cfg, net)),
                &protocol_params(&cfg, net),
            )?;
            let mut walls = Vec::new();
            for repeat in 0..REPEATS {
                for trial in 0..cfg.protocol.trials as usize {
                    let t = Instant::now();
                    let (e, p) = prepared.run_trial(trial);
                    let wall = t.elapsed().as_secs_f64();
                    walls.push(wall);
                    rows.0.push(net.as_str().to_string());
                    rows.1.push(trial as u16);
                    rows.2.push(repeat);
                    rows.3.push(wall);
                    rows.4.push(e as u32);
                    rows.5.push(p as u32);
                    bar.inc(1);
                }
            }
            walls.sort_by(f64::total_cmp);
            let median = walls[walls.len() / 2];
            numbers.push("trial_wall_s_median", Some(net), "", median);
            numbers.push("realtime_factor", Some(net), "", robot_s / median);
        }
        bar.finish_and_clear();
        ctx.write(
            "timings.parquet",
            &Table::new()
                .with("network", Column::Str(rows.0))
                .with("trial", Column::U16(rows.1))
                .with("repeat", Column::U16(rows.2))
                .with("wall_s", Column::F64(rows.3))
                .with("exc_spikes", Column::U32(rows.4))
                .with("pool_spikes", Column::U32(rows.5)),
        )?;
        ctx.write(crate::numbers::FILE, &numbers.table())?;
        let md = timings_markdown(&PaperValues::shipped()?, &numbers, &cfg);
        ctx.write_bytes("TIMINGS.md", md.as_bytes())?;
        ctx.publish("TIMINGS.md", &cfg.paths.timings_path);
        Ok(())
    }
}
