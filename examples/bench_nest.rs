//! Benchmark of the NEST-equivalent simulator on the paper-sized network (not a test).
//!
//! The benchmark network of `bench_support/networks.rs` (4500 iaf_psc_alpha neurons, ≈ 1.01 M
//! synapses drawn uniformly), +40 pA from E and −160 pA from I sources, delay 1 ms, V_m(0) ~ U(−70,
//! −55) mV, constant I_e on every neuron, no external spikes; 500 ms at dt = 0.1 ms. The simulation
//! phase only: `aniso simulate` on the same network, whole process, is timed by `tools/bench.sh`.
//!
//! Run: `cargo run --release --example bench_nest -- [--ie PA] [--reps N] [--seed S] [--threads 1,2]`

use std::time::Instant;

use aniso::sim::nest::{simulate, Edge, IafPscAlphaParams, NestNetwork, NestOutput, RunSpec};
use anyhow::{bail, Result};

#[path = "bench_support/clock.rs"]
mod clock;
#[path = "bench_support/networks.rs"]
mod networks;
use networks::{RandomNetwork, N};

fn main() -> Result<()> {
    let mut i_e_pa = 380.0;
    let mut reps = 3usize;
    let mut seed = 1u64;
    let mut thread_counts = vec![1usize, 2];
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut val = || {
            it.next()
                .ok_or_else(|| anyhow::anyhow!("{a} needs a value"))
        };
        match a.as_str() {
            "--ie" => i_e_pa = val()?.parse()?,
            "--reps" => reps = val()?.parse()?,
            "--seed" => seed = val()?.parse()?,
            "--threads" => {
                thread_counts = val()?
                    .split(',')
                    .map(str::parse)
                    .collect::<Result<_, _>>()?
            }
            _ => bail!("unknown argument {a}; use --ie PA, --reps N, --seed S, --threads 1,2"),
        }
    }

    let network = RandomNetwork::draw(seed);
    let n = N;
    let edges: Vec<Edge> = (0..network.source.len())
        .map(|i| Edge {
            source: network.source[i],
            target: network.target[i],
            weight_pa: if network.from_exc(i) { 40.0 } else { -160.0 },
            delay_ms: 1.0,
        })
        .collect();
    let v0 = network.v0_mv;
    let params = IafPscAlphaParams {
        i_e_pa,
        ..IafPscAlphaParams::paper()
    };

    let t0 = Instant::now();
    let net = NestNetwork::build(n as usize, &edges, 0.1)?;
    let build_s = t0.elapsed().as_secs_f64();
    println!(
        "network: {n} neurons, {} synapses, CSR build {:.1} ms",
        net.n_edges(),
        build_s * 1e3
    );

    let spec = RunSpec {
        params,
        inputs: &[],
        v0_mv: Some(&v0),
        t_ms: 500.0,
        record_neurons: &[],
    };
    let mut reference: Option<NestOutput> = None;
    for &threads in &thread_counts {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let mut times = Vec::new();
        let mut cpu = Vec::new();
        for _ in 0..reps {
            let (t, c0) = (Instant::now(), clock::cpu_seconds());
            let out = pool.install(|| simulate(&net, &spec))?;
            times.push(t.elapsed().as_secs_f64());
            cpu.push(clock::cpu_seconds() - c0);
            match &reference {
                None => reference = Some(out),
                Some(r) => {
                    if r.spikes != out.spikes {
                        bail!("spikes differ between runs ({threads} threads)");
                    }
                }
            }
        }
        times.sort_by(f64::total_cmp);
        cpu.sort_by(f64::total_cmp);
        let spikes = reference.as_ref().map_or(0, |r| r.spikes.len());
        println!(
            "I_e {i_e_pa} pA, {threads} thread(s): {spikes} spikes ({:.1} Hz mean), wall min {:.1} ms, median {:.1} ms, \
             CPU (all threads) median {:.1} ms, over {reps} runs",
            spikes as f64 / n as f64 / 0.5,
            times[0] * 1e3,
            times[times.len() / 2] * 1e3,
            cpu.get(cpu.len() / 2).map_or(f64::NAN, |c| c * 1e3)
        );
    }
    println!("spike trains identical for all runs and thread counts {thread_counts:?}");
    Ok(())
}
