//! Benchmark: the full 25-trial protocol (6125 steps) on a paper-sized reservoir.
//!
//! `cargo run --release --example bench_protocol [-- REPEATS]`
//!
//! The network is built here (not the authors' generator): 3600 E on a 60×60 torus, 900 I on a
//! 30×30 torus, PeleNet's local draw (distance 1 + |N(0, σ)| at a uniform angle, with replacement,
//! duplicates collapsed): E→E 180 draws σ 12, E→I 45 σ 9, I→E 180 σ 12, I→I 45 σ 9 (σ in
//! target-grid units), no autapses. Each E neuron's E→E targets are moved one grid step along a
//! smoothly varying direction (a stand-in for the Perlin landscape), which is what keeps activity
//! travelling instead of dying out. Weights +12 / −48, the Table S1 neuron, the 72-neuron pool.

#[path = "bench_support/clock.rs"]
mod clock;

use aniso::sim::loihi::CompartmentParams;
use aniso::sim::pooling::PoolParams;
use aniso::sim::protocol::{run_protocol, Edges, ProtocolOutput, ProtocolParams, Reservoir};
use std::collections::BTreeSet;
use std::time::Instant;

/// splitmix64 (the benchmark needs no statistical quality, only reproducibility).
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.unit().max(f64::MIN_POSITIVE), self.unit());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// `draws` targets around grid point (row, col) given in target-grid units, on a side×side torus.
fn local_targets(
    rng: &mut SplitMix,
    row: f64,
    col: f64,
    side: u32,
    draws: u32,
    sigma: f64,
) -> Vec<u32> {
    (0..draws)
        .map(|_| {
            let phi = std::f64::consts::TAU * rng.unit();
            let rho = 1.0 + (sigma * rng.normal()).abs();
            let r = (row + rho * phi.sin()).round().rem_euclid(side as f64) as u32 % side;
            let c = (col + rho * phi.cos()).round().rem_euclid(side as f64) as u32 % side;
            r * side + c
        })
        .collect()
}

fn build_network(seed: u64) -> Vec<(u32, u32, i16)> {
    const E_SIDE: u32 = 60;
    const I_SIDE: u32 = 30;
    const N_EXC: u32 = E_SIDE * E_SIDE;
    let mut rng = SplitMix(seed);
    let mut edges = BTreeSet::new();
    for e in 0..N_EXC {
        let (r, c) = ((e / E_SIDE) as f64, (e % E_SIDE) as f64);
        // Direction field: smooth on the torus, one full turn or so across the grid.
        let angle = 2.0
            * ((r / 60.0 * std::f64::consts::TAU).sin()
                + (c / 60.0 * std::f64::consts::TAU).cos()
                + r / 30.0);
        let (dr, dc) = (angle.sin().round() as i64, angle.cos().round() as i64);
        for t in local_targets(&mut rng, r, c, E_SIDE, 180, 12.0) {
            let tr = ((t / E_SIDE) as i64 + dr).rem_euclid(60) as u32;
            let tc = ((t % E_SIDE) as i64 + dc).rem_euclid(60) as u32;
            let t = tr * E_SIDE + tc;
            if t != e {
                edges.insert((e, t, 12i16));
            }
        }
        for t in local_targets(&mut rng, r / 2.0, c / 2.0, I_SIDE, 45, 9.0) {
            edges.insert((e, N_EXC + t, 12));
        }
    }
    for i in 0..I_SIDE * I_SIDE {
        let (r, c) = ((i / I_SIDE) as f64, (i % I_SIDE) as f64);
        for t in local_targets(&mut rng, 2.0 * r, 2.0 * c, E_SIDE, 180, 12.0) {
            edges.insert((N_EXC + i, t, -48));
        }
        for t in local_targets(&mut rng, r, c, I_SIDE, 45, 9.0) {
            if t != i {
                edges.insert((N_EXC + i, N_EXC + t, -48));
            }
        }
    }
    edges.into_iter().collect()
}

/// Wall and CPU seconds of one full protocol run on `threads` threads.
fn run(threads: usize, reservoir: &Reservoir) -> (ProtocolOutput, f64, f64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let (start, cpu_start) = (Instant::now(), clock::cpu_seconds());
    let out = pool
        .install(|| {
            run_protocol(
                reservoir,
                &CompartmentParams::paper_aniso(),
                Some(&PoolParams::paper_aniso()),
                &ProtocolParams::paper(),
            )
        })
        .expect("protocol");
    (
        out,
        start.elapsed().as_secs_f64(),
        clock::cpu_seconds() - cpu_start,
    )
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("REPEATS must be a number"))
        .unwrap_or(5);
    let t0 = Instant::now();
    let edges = build_network(2);
    let reservoir = Reservoir {
        edges: Edges::Triples(&edges),
        n_neurons: 4500,
        n_exc: 3600,
        inh_weight_exp: None,
    };
    println!(
        "network: 4500 neurons + 72 pool, {} reservoir synapses (built in {:.2} s)",
        edges.len(),
        t0.elapsed().as_secs_f64()
    );

    let (reference, _, _) = run(1, &reservoir);
    let recorded = 25.0 * 210.0;
    let mean = |v: &mut dyn Iterator<Item = f64>| v.sum::<f64>() / recorded;
    println!(
        "activity: mean E rate {:.4}, mean pool rate {:.4} over the recorded steps; {} E spikes; {:.3e} synaptic events",
        mean(&mut reference.rates.iter().flat_map(|r| r.exc.iter().copied())),
        mean(&mut reference.rates.iter().flat_map(|r| r.pool.iter().copied())),
        reference.exc_spikes.len(),
        reference.synaptic_events as f64
    );
    let late: Vec<f64> = reference
        .rates
        .iter()
        .map(|r| r.exc[200..].iter().sum::<f64>() / 10.0)
        .collect();
    println!(
        "E rate in recorded steps 200..209, per trial: min {:.4}, max {:.4}",
        late.iter().cloned().fold(1.0, f64::min),
        late.iter().cloned().fold(0.0, f64::max)
    );

    for threads in [1usize, 2] {
        let mut walls = Vec::new();
        let mut cpus = Vec::new();
        for _ in 0..repeats {
            let (out, wall, cpu) = run(threads, &reservoir);
            assert!(
                out == reference,
                "{threads} threads: output differs from the 1-thread reference"
            );
            walls.push(wall);
            cpus.push(cpu);
        }
        walls.sort_by(f64::total_cmp);
        cpus.sort_by(f64::total_cmp);
        let median = walls[walls.len() / 2];
        println!(
            "{threads} thread(s): wall median {:.3} s (min {:.3}, max {:.3}), CPU median {:.2} s, for {} steps: {:.0} steps/s, {:.3e} synaptic events/s (median wall)",
            median,
            walls[0],
            walls[walls.len() - 1],
            cpus[cpus.len() / 2],
            reference.simulated_steps,
            reference.simulated_steps as f64 / median,
            reference.synaptic_events as f64 / median
        );
    }
}
