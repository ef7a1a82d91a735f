//! Writes the benchmark network of `bench_support/networks.rs` as `aniso simulate` input files, for
//! `tools/bench.sh` (which times `aniso simulate` on them, whole process, next to NEST 3.10 and
//! brian2-loihi reading the same files). Not a test.
//!
//! `cargo run --release --example bench_network -- --out DIR [--seed S]`
//!
//! DIR/nest/: `edges.parquet` (+40 pA from E, −160 pA from I, delay 1 ms), `params.toml` (Table S1
//! NEST neuron with I_e 380 pA), `v0.parquet`, `input.parquet` (12,500 spikes: neurons 0..25, one
//! 200 pA spike every ms from 1 to 500 ms, delay 1 ms).
//! DIR/loihi/: `edges.parquet` (mantissa +LOIHI_W_E from E, LOIHI_W_I from I), `params.toml`,
//! `input.parquet` (neurons 0..25, one mantissa-255 spike in every step below 500) and
//! `input_1step.parquet` (only the step-0 rows, for a one-step run).
//! DIR/run.toml: the `--neurons`, `--t-ms`, `--steps` the files are meant for.

use std::path::{Path, PathBuf};

use aniso::table::{write_parquet, Column, Table};
use anyhow::{bail, Context, Result};

#[path = "bench_support/networks.rs"]
mod networks;
use networks::{RandomNetwork, N};

const INPUT_NEURONS: u32 = 25;
const T_MS: u32 = 500;
const LOIHI_STEPS: u32 = 500;
const LOIHI_W_E: i32 = 12;
const LOIHI_W_I: i32 = -48;
const LOIHI_PARAMS: &str =
    "decay_u_4096 = 380\ndecay_v_4096 = 400\nvth_mant = 1000\nrefractory_delay = 2\n";
const NEST_PARAMS: &str = "C_m = 250.0\ntau_m = 10.0\nE_L = -70.0\nV_th = -55.0\nV_reset = -70.0\n\
t_ref = 2.0\ntau_syn_ex = 5.0\ntau_syn_in = 5.0\nI_e = 380.0\n";

fn write(path: &Path, t: Table) -> Result<()> {
    write_parquet(path, &t, &[]).with_context(|| format!("writing {}", path.display()))
}

fn main() -> Result<()> {
    let (mut out, mut seed) = (None, 1u64);
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match (a.as_str(), it.next()) {
            ("--out", Some(v)) => out = Some(PathBuf::from(v)),
            ("--seed", Some(v)) => seed = v.parse()?,
            _ => bail!("usage: bench_network --out DIR [--seed S]"),
        }
    }
    let Some(out) = out else {
        bail!("usage: bench_network --out DIR [--seed S]")
    };
    let net = RandomNetwork::draw(seed);
    let m = net.source.len();
    let (nest_dir, loihi_dir) = (out.join("nest"), out.join("loihi"));
    std::fs::create_dir_all(&nest_dir)?;
    std::fs::create_dir_all(&loihi_dir)?;

    write(
        &nest_dir.join("edges.parquet"),
        Table::new()
            .with("source", Column::U32(net.source.clone()))
            .with("target", Column::U32(net.target.clone()))
            .with(
                "weight_pA",
                Column::F64(
                    (0..m)
                        .map(|i| if net.from_exc(i) { 40.0 } else { -160.0 })
                        .collect(),
                ),
            )
            .with("delay_ms", Column::F64(vec![1.0; m])),
    )?;
    std::fs::write(nest_dir.join("params.toml"), NEST_PARAMS)?;
    write(
        &nest_dir.join("v0.parquet"),
        Table::new()
            .with("neuron", Column::U32((0..N).collect()))
            .with("v0_mV", Column::F64(net.v0_mv.clone())),
    )?;
    let (mut time, mut neuron) = (Vec::new(), Vec::new());
    for t in 1..=T_MS {
        for i in 0..INPUT_NEURONS {
            time.push(t as f64);
            neuron.push(i);
        }
    }
    let k = time.len();
    write(
        &nest_dir.join("input.parquet"),
        Table::new()
            .with("time_ms", Column::F64(time))
            .with("neuron", Column::U32(neuron))
            .with("weight_pA", Column::F64(vec![200.0; k]))
            .with("delay_ms", Column::F64(vec![1.0; k])),
    )?;

    write(
        &loihi_dir.join("edges.parquet"),
        Table::new()
            .with("source", Column::U32(net.source.clone()))
            .with("target", Column::U32(net.target.clone()))
            .with(
                "weight",
                Column::I32(
                    (0..m)
                        .map(|i| {
                            if net.from_exc(i) {
                                LOIHI_W_E
                            } else {
                                LOIHI_W_I
                            }
                        })
                        .collect(),
                ),
            ),
    )?;
    std::fs::write(loihi_dir.join("params.toml"), LOIHI_PARAMS)?;
    for (name, steps) in [("input.parquet", LOIHI_STEPS), ("input_1step.parquet", 1)] {
        let (mut step, mut neuron) = (Vec::new(), Vec::new());
        for s in 0..steps {
            for i in 0..INPUT_NEURONS {
                step.push(s);
                neuron.push(i);
            }
        }
        let k = step.len();
        write(
            &loihi_dir.join(name),
            Table::new()
                .with("step", Column::U32(step))
                .with("neuron", Column::U32(neuron))
                .with("weight", Column::I32(vec![255; k])),
        )?;
    }
    std::fs::write(
        out.join("run.toml"),
        format!(
            "neurons = {N}\nt_ms = {T_MS}\nsteps = {LOIHI_STEPS}\nedges = {m}\nseed = {seed}\n"
        ),
    )?;
    println!(
        "{N} neurons, {m} synapses, seed {seed} → {}/{{nest,loihi}}",
        out.display()
    );
    Ok(())
}
