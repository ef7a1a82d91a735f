//! Stage `spikes[net]`: the 25-trial protocol with the pooling layer on one reservoir.
//!
//! | file | columns |
//! |---|---|
//! | `spikes_exc.parquet` | `trial: u16`, `step: u32` (0..record_steps, block step − record_start_step), `neuron: u32` (E id) |
//! | `spikes_pool.parquet` | `trial`, `step`, `neuron` (pool neuron 0..72) |
//! | `rates.parquet` | `trial`, `step`, `population` (`E`/`pool`), `rate_per_step: f64` (spikes / population size) |

use anyhow::Result;
use serde_json::json;

use super::connectivity::read_network;
use super::kind;
use crate::config::{Loaded, Net};
use crate::pipeline::{Ctx, Stage, StageId, VariantName};
use crate::sim::setup::{pool_params, simulate_protocol};
use crate::table::{Column, Table};

pub struct SpikesStage {
    pub net: Net,
    pub variant: VariantName,
}

fn spike_table(spikes: &[(u16, u32, u32)]) -> Table {
    Table::new()
        .with("trial", Column::U16(spikes.iter().map(|s| s.0).collect()))
        .with("step", Column::U32(spikes.iter().map(|s| s.1).collect()))
        .with("neuron", Column::U32(spikes.iter().map(|s| s.2).collect()))
}

/// (trial, step, neuron) triples back from a spike table.
pub fn spikes_from_table(t: &Table) -> Result<Vec<(u16, u32, u32)>> {
    let trial = t.u32s("trial")?;
    let step = t.u32s("step")?;
    let neuron = t.u32s("neuron")?;
    Ok(trial
        .iter()
        .zip(&step)
        .zip(&neuron)
        .map(|((&a, &b), &c)| (a as u16, b, c))
        .collect())
}

impl SpikesStage {
    fn connectivity(&self) -> StageId {
        StageId::for_net(kind::CONNECTIVITY, self.net).in_variant(self.variant)
    }
}

impl Stage for SpikesStage {
    fn id(&self) -> StageId {
        StageId::for_net(kind::SPIKES, self.net).in_variant(self.variant)
    }
    fn expected_seconds(&self) -> f64 {
        0.7
    }
    fn version(&self) -> u32 {
        1
    }
    fn inputs(&self) -> Vec<StageId> {
        vec![self.connectivity()]
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let c = &cfg.config;
        let p = &c.protocol;
        let mut pooling = json!({ "window_grid_units": c.pooling.window_grid_units, "weight_mant": c.pooling.weight(self.net) });
        // Only a size rule gives the pool compartments an exponent of their own.
        if let Some(e) = pool_params(c, self.net).weight_exp {
            pooling["weight_exp"] = json!(e);
        }
        let mut slice = json!({
            "loihi": c.loihi.get(self.net),
            "protocol": {
                "trials": p.trials, "reset_steps": p.reset_steps, "input_step": p.input_step,
                "record_start_step": p.record_start_step, "record_steps": p.record_steps,
                "gens_per_neuron": p.gens_per_neuron, "input_weight_mant": p.input_weight_mant,
                "patch_size": p.patch_size, "omitted_per_trial": p.omitted_per_trial,
                "patch": p.patch(self.net),
            },
            "pooling": pooling,
        });
        // Only a scaled input (a size rule) omits blocks, so other keys stay what they were.
        if let Some(b) = p.omitted_block_side {
            slice["protocol"]["omitted_block_side"] = json!(b);
        }
        Ok(slice)
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let conn = self.connectivity();
        let network = read_network(ctx, &conn)?;
        let out = simulate_protocol(ctx.config(), self.net, &network)?;
        ctx.write("spikes_exc.parquet", &spike_table(&out.exc_spikes))?;
        ctx.write("spikes_pool.parquet", &spike_table(&out.pool_spikes))?;
        let mut rates = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (trial, r) in out.rates.iter().enumerate() {
            for (pop, series) in [("E", &r.exc), ("pool", &r.pool)] {
                for (step, &v) in series.iter().enumerate() {
                    rates.0.push(trial as u16);
                    rates.1.push(step as u32);
                    rates.2.push(pop.to_string());
                    rates.3.push(v);
                }
            }
        }
        ctx.write(
            "rates.parquet",
            &Table::new()
                .with("trial", Column::U16(rates.0))
                .with("step", Column::U32(rates.1))
                .with("population", Column::Str(rates.2))
                .with("rate_per_step", Column::F64(rates.3)),
        )?;
        let n = (out.rates.len() * out.rates.first().map_or(0, |r| r.exc.len())).max(1) as f64;
        let mean_e = out.rates.iter().flat_map(|r| r.exc.iter()).sum::<f64>() / n;
        let mean_p = out.rates.iter().flat_map(|r| r.pool.iter()).sum::<f64>() / n;
        ctx.note("E rate", format!("{mean_e:.4}"));
        ctx.note("pool rate", format!("{mean_p:.4}"));
        // `pooling.weight_scale` ≠ 1: the weight it chose and its rounding error.
        let c = ctx.config();
        let pool = match self.net {
            Net::Anisotropic => &c.pooling.anisotropic,
            Net::Random => &c.pooling.random,
        };
        let scaled = pool.scale_rounding_error.map(|err| {
            let p = pool_params(c, self.net);
            let exp = p
                .weight_exp
                .map_or(c.loihi.get(self.net).weight_exp, i32::from);
            format!("{} exp {exp}, err {:.2} %", p.weight_mant, err * 100.0)
        });
        if let Some(text) = scaled {
            ctx.note("pool weight", text);
        }
        Ok(())
    }
}
