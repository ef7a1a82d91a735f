//! Stage `figures_static`: Figures 1 (architecture), 2 (connectivity, landscape, stream) and 4
//! (protocol) of the paper, from the anisotropic reservoir and the config.
//!
//! | file | what |
//! |---|---|
//! | `fig1.png/.svg` | architecture; `1.5·width_px × height_px` |
//! | `fig2.png/.svg` | A connection profile, B direction field, C stream; `1.5·width_px × 2·height_px` |
//! | `fig4.png/.svg` | trial protocol; `width_px × 1.25·height_px` |
//! | `stream_rates.parquet` | `bin: u32`, `neuron: u32` (E id), `rate_per_step: f64`: the Fig. 2C run, every bin and E neuron |
//! | `numbers.parquet` | `stream_rate_mean` (anisotropic): mean E rate of the stream run, spikes per neuron per step |
//!
//! The stream run (one trial of `stream_steps` recorded steps) takes about a second; the rest is
//! drawing.

use anyhow::{bail, Result};
use serde_json::json;

use super::connectivity::read_network;
use super::{kind, save_figure};
use crate::config::{Config, Generator, Loaded, Net};
use crate::figures::fig1::Fig1;
use crate::figures::fig2::Fig2;
use crate::figures::fig4::Fig4;
use crate::figures::geometry::{connection_profile, direction_counts, pool_windows};
use crate::figures::stream::{run_stream, StreamRun};
use crate::numbers::Numbers;
use crate::pipeline::{Ctx, Stage, StageId};
use crate::sim::protocol::omitted_neurons;
use crate::sim::setup::{pool_params, protocol_params};
use crate::table::{Column, Table};

pub struct FiguresStaticStage;

/// Draws per Fig. 2A panel: repeats × 180 targets ≈ 0.9 M, enough for a smooth difference map.
const PROFILE_REPEATS: usize = 5000;
/// Fig. 2A shows displacements within ±24 grid units (2 σ of the E→E distance).
const PROFILE_HALF: i32 = 24;
/// Fig. 2C shows this many consecutive windows from the first.
const SNAPSHOTS: usize = 12;

/// The figure files and their pixel sizes for `cfg` (multi-panel figures use multiples of the
/// configured size).
pub fn figure_sizes(cfg: &Config) -> [(&'static str, (u32, u32)); 3] {
    let (w, h) = (cfg.figures.width_px, cfg.figures.height_px);
    [
        ("fig1", (w * 3 / 2, h)),
        ("fig2", (w * 3 / 2, h * 2)),
        ("fig4", (w, h * 5 / 4)),
    ]
}

fn connectivity() -> StageId {
    StageId::for_net(kind::CONNECTIVITY, Net::Anisotropic)
}

impl Stage for FiguresStaticStage {
    fn id(&self) -> StageId {
        StageId::new(kind::FIGURES_STATIC)
    }
    fn expected_seconds(&self) -> f64 {
        0.5
    }
    fn version(&self) -> u32 {
        1
    }
    fn inputs(&self) -> Vec<StageId> {
        vec![connectivity()]
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let c = &cfg.config;
        let (f, p) = (&c.figures, &c.protocol);
        let mut slice = json!({
            "figures_dir": c.paths.figures_dir,
            "figures": {
                "width_px": f.width_px, "height_px": f.height_px,
                "stream_decay_u_4096": f.stream_decay_u_4096, "stream_decay_v_4096": f.stream_decay_v_4096,
                "stream_steps": f.stream_steps, "stream_bin_steps": f.stream_bin_steps,
            },
            // Fig. 2A redraws one source with the configured generator's own rule and seed.
            "network": { "generator": c.network.generator, "seed": c.seeds.network_anisotropic, "anisotropic": c.network.anisotropic },
            "loihi": c.loihi.anisotropic,
            "protocol": {
                "trials": p.trials, "reset_steps": p.reset_steps, "input_step": p.input_step,
                "record_start_step": p.record_start_step, "record_steps": p.record_steps,
                "gens_per_neuron": p.gens_per_neuron, "input_weight_mant": p.input_weight_mant,
                "patch_size": p.patch_size, "omitted_per_trial": p.omitted_per_trial, "patch": p.anisotropic,
            },
            "pooling": { "window_grid_units": c.pooling.window_grid_units, "weight_mant": { "anisotropic": c.pooling.anisotropic.weight_mant, "random": c.pooling.random.weight_mant } },
            "readout": { "bin_steps": c.readout.bin_steps, "n_bins": c.readout.n_bins },
        });
        // Only a scaled input (a size rule) omits blocks, so other keys stay what they were.
        if let Some(b) = p.omitted_block_side {
            slice["protocol"]["omitted_block_side"] = json!(b);
        }
        Ok(slice)
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let conn = connectivity();
        let network = read_network(ctx, &conn)?;
        let cfg = ctx.config().clone();
        let protocol = protocol_params(&cfg, Net::Anisotropic);
        let pool = pool_params(&cfg, Net::Anisotropic);
        let side = network.exc_side;
        let patch = (protocol.patch_row, protocol.patch_col, protocol.patch_size);

        let stream = run_stream(&cfg, &network)?;
        ctx.write("stream_rates.parquet", &stream_table(&stream))?;
        let mut numbers = Numbers::new();
        numbers.push(
            "stream_rate_mean",
            Some(Net::Anisotropic),
            "",
            stream.mean_rate_per_step,
        );
        ctx.write(crate::numbers::FILE, &numbers.table())?;
        ctx.note("stream rate", format!("{:.4}", stream.mean_rate_per_step));

        let sizes = figure_sizes(&cfg);
        let fig1 = Fig1 {
            exc_side: side as u32,
            inh_side: network.inh_side as u32,
            patch,
            gens_per_neuron: protocol.gens_per_neuron,
            input_weight_mant: protocol.input_weight_mant as i32,
            window: pool.window,
            pool_weight_mant: pool.weight_mant as i32,
            pool_weight_mant_random: cfg.pooling.random.weight_mant,
            windows: pool_windows(&pool)?,
        };
        save_figure(ctx, sizes[0].0, sizes[0].1, &fig1)?;

        let (source, k) = profile_source(&network.direction, side)?;
        let a = &cfg.network.anisotropic;
        let profile = connection_profile(
            cfg.network.generator,
            a,
            cfg.seeds.network_anisotropic,
            source,
            k,
            PROFILE_REPEATS,
        )?;
        let fig2 = Fig2 {
            profile,
            profile_half: PROFILE_HALF.min(side as i32 / 2 - 1),
            sigma: a.sigma_exc_grid_units,
            profile_note: match cfg.network.generator {
                Generator::Pelenet => format!(
                    "authors' generator: the source row is fractional (row + col/{side} = {:.2}, docs/model.md §1.3), which moves the cloud south; the shift acts in id space",
                    source.0 as f64 + source.1 as f64 / side as f64
                ),
                Generator::Native => "native generator: integer source row, shift on the 2-D torus".to_string(),
            },
            exc_side: side,
            direction_counts: direction_counts(&network.direction)?,
            direction: network.direction.clone(),
            patch,
            snapshot_bins: (0..stream.rate.len().min(SNAPSHOTS)).collect(),
            stream,
            stream_decays: (cfg.figures.stream_decay_u_4096, cfg.figures.stream_decay_v_4096),
            trial_note: stream_trial_note(&cfg, side)?,
        };
        save_figure(ctx, sizes[1].0, sizes[1].1, &fig2)?;

        let patch_ids = crate::sim::protocol::patch_neurons(&protocol, side as u32)?;
        let omitted = omitted_neurons(&protocol, side as u32)?
            .iter()
            .map(|o| {
                o.iter()
                    .filter_map(|n| patch_ids.iter().position(|p| p == n).map(|i| i as u32))
                    .collect()
            })
            .collect();
        let fig4 = Fig4 {
            protocol,
            bin_steps: cfg.readout.bin_steps,
            n_bins: cfg.readout.n_bins,
            omitted,
        };
        save_figure(ctx, sizes[2].0, sizes[2].1, &fig4)?;
        Ok(())
    }
}

/// "input: trial 0 of the protocol, patch neuron (24, 44) omitted".
fn stream_trial_note(cfg: &Config, side: usize) -> Result<String> {
    let omitted = omitted_neurons(&crate::figures::stream::stream_protocol(cfg), side as u32)?;
    let names: Vec<String> = omitted[0]
        .iter()
        .map(|&n| format!("({}, {})", n as usize / side, n as usize % side))
        .collect();
    Ok(format!(
        "input as in trial 0: patch neuron {} omitted",
        names.join(", ")
    ))
}

/// The E neuron whose profile Fig. 2A shows: the grid centre, or the next neuron in row-major
/// order that has a shift direction (in the authors' landscape some neurons have none).
fn profile_source(direction: &[Option<u8>], side: usize) -> Result<((usize, usize), u8)> {
    let start = (side / 2) * side + side / 2;
    for i in 0..direction.len() {
        let e = (start + i) % direction.len();
        if let Some(k) = direction[e] {
            return Ok(((e / side, e % side), k));
        }
    }
    bail!("figures: no E neuron has a shift direction (is connectivity[anisotropic] the random network?)")
}

fn stream_table(s: &StreamRun) -> Table {
    let n = s.rate.first().map_or(0, |r| r.len());
    Table::new()
        .with(
            "bin",
            Column::U32(
                s.rate
                    .iter()
                    .enumerate()
                    .flat_map(|(b, _)| std::iter::repeat_n(b as u32, n))
                    .collect(),
            ),
        )
        .with(
            "neuron",
            Column::U32(s.rate.iter().flat_map(|r| 0..r.len() as u32).collect()),
        )
        .with(
            "rate_per_step",
            Column::F64(s.rate.iter().flatten().copied().collect()),
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_source_skips_neurons_without_direction() {
        let mut d = vec![Some(3u8); 16];
        d[2 * 4 + 2] = None;
        assert_eq!(profile_source(&d, 4).unwrap(), ((2, 3), 3));
        assert!(profile_source(&[None; 4], 2).is_err());
    }
}
