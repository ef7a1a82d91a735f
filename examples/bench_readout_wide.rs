//! Benchmark of one read-out stage's fits (`fit_all`) at network sizes beyond the paper's, on
//! synthetic spike counts (no network simulation).
//!
//! cargo run --release --example bench_readout_wide -- [--side S] [--rate R] [--silent F]
//!     [--seed N] [--cells] [--threads T]
//!
//! The reservoir has S² E neurons (default S = 240: 57,600) and the pool 72; 25 trials of
//! 200 bins of 10 steps, as the paper's protocol. Every neuron fires independently with
//! probability R per step (default 0.05: about 40 % of the bins are non-zero, as in the paper's
//! networks), except a share F of silent neurons (default 0.2), from a ChaCha8 stream of seed N.
//! Prints the design shapes, the wall time of `fit_all` (the four cells in parallel, as the
//! stage runs them) and the peak RSS during it (VmHWM, reset before the fits), and with
//! `--cells` each cell alone (sequential, on the same pool) with its solver. `--dense` runs the
//! four cells on the dense path instead (what the read-out did before it had a wide path; it
//! needs tens of GB from S = 240 on), `--gram` times the integer Gram alone (the floor of the
//! wide least squares).

use std::path::Path;
use std::time::Instant;

use aniso::analysis::readout::features::Binned;
use aniso::analysis::readout::fit::{fit_all, fit_cell, fit_cell_on, Cell, Layout, Readout, Task};
use aniso::analysis::readout::settings;
use aniso::config;
use rand::{RngExt, SeedableRng};

#[path = "bench_support/readout.rs"]
#[allow(dead_code)] // the network helpers are for the other read-out benchmarks
mod readout_support;
use readout_support::{cpu_seconds, readout_targets, reset_peak, rss_gb};

/// Counts of `neurons` neurons over 25 trials (sliding 10-step windows of Bernoulli(rate)
/// trains), the first `silent` share of every 10 neurons silent.
fn synthetic(neurons: usize, rate: f64, silent: f64, seed: u64) -> anyhow::Result<Binned> {
    let (trials, nb, bs) = (25, 200, 10);
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let mut counts = vec![0u16; trials * neurons * nb];
    let mut train = vec![false; nb + bs - 1];
    let silent_per_10 = (silent * 10.0).round() as usize;
    for t in 0..trials {
        for n in 0..neurons {
            if n % 10 < silent_per_10 {
                continue;
            }
            for s in train.iter_mut() {
                *s = rng.random::<f64>() < rate;
            }
            let out = &mut counts[(t * neurons + n) * nb..(t * neurons + n + 1) * nb];
            let mut c: usize = train[..bs].iter().filter(|&&s| s).count();
            for (i, o) in out.iter_mut().enumerate() {
                if i > 0 {
                    c = c + usize::from(train[i + bs - 1]) - usize::from(train[i - 1]);
                }
                *o = c as u16;
            }
        }
    }
    Binned::from_counts(trials, neurons, nb, bs, counts)
}

/// The integer Gram of the representation design's distinct rows, alone, on 1 and on all
/// threads of `pool`: rows²·cols/2 multiply-adds at the rate it runs at, the floor of the wide
/// least squares.
fn gram_floor(reservoir: &Binned, pool: &rayon::ThreadPool) -> anyhow::Result<()> {
    use aniso::analysis::readout::counts::CountRows;
    use aniso::analysis::readout::gram::row_gram;
    let trials: Vec<usize> = (0..reservoir.trials).collect();
    let t = Instant::now();
    let rows = CountRows::new(reservoir, &trials);
    let reduce_s = t.elapsed().as_secs_f64();
    let (m, k) = (rows.distinct_rows() as f64, rows.kept.len() as f64);
    let macs = m * (m + 1.0) / 2.0 * k;
    println!(
        "  reductions on the counts: {reduce_s:.2} s; {m} distinct rows, {k} kept columns: {macs:.3e} multiply-adds"
    );
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    for (name, p) in [("1 thread", &one), ("the pool", pool)] {
        let t = Instant::now();
        let gram = p.install(|| row_gram(&rows))?;
        let s = t.elapsed().as_secs_f64();
        println!(
            "  integer Gram on {name}: {s:.2} s, {:.1} G multiply-adds/s (M_00 = {})",
            macs / s / 1e9,
            gram.data[0]
        );
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let side: usize = value("--side").map_or(Ok(240), |v| v.parse())?;
    let rate: f64 = value("--rate").map_or(Ok(0.05), |v| v.parse())?;
    let silent: f64 = value("--silent").map_or(Ok(0.2), |v| v.parse())?;
    let seed: u64 = value("--seed").map_or(Ok(1), |v| v.parse())?;
    let threads: usize = value("--threads").map_or(Ok(2), |v| v.parse())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let cfg = config::load(Path::new("pipeline.toml"))?;
    let s = settings(&cfg.config);
    let outputs = readout_targets(&cfg)?;

    let t = Instant::now();
    let reservoir = synthetic(side * side, rate, silent, seed)?;
    let pool_counts = synthetic(72, rate, 0.0, seed + 1)?;
    let nonzero = (0..reservoir.trials)
        .flat_map(|tr| (0..reservoir.neurons).map(move |n| (tr, n)))
        .map(|(tr, n)| reservoir.counts(tr, n).iter().filter(|&&c| c != 0).count())
        .sum::<usize>();
    let (rss, _) = rss_gb();
    println!(
        "side {side}: {} E neurons, rate {rate}/step, {:.0} % silent, {:.1} % of the bins non-zero; \
         design 5000 × {} (representation), 4800 × {} (generalisation); counts built in {:.1} s, RSS {rss:.2} GB",
        reservoir.neurons,
        100.0 * silent,
        100.0 * nonzero as f64 / (reservoir.trials * reservoir.neurons * reservoir.n_bins) as f64,
        reservoir.neurons + 1,
        reservoir.neurons + 1,
        t.elapsed().as_secs_f64()
    );

    if args.iter().any(|a| a == "--gram") {
        return gram_floor(&reservoir, &pool);
    }
    reset_peak();
    let (t, c0) = (Instant::now(), cpu_seconds());
    let dense = args.iter().any(|a| a == "--dense");
    let cells: Vec<Cell> = if dense {
        // fit_all's four cells in parallel, each on the dense path.
        use rayon::prelude::*;
        let all: Vec<(Task, Readout)> = Task::ALL
            .iter()
            .flat_map(|&t| Readout::ALL.map(|r| (t, r)))
            .collect();
        pool.install(|| {
            all.into_par_iter()
                .map(|(t, r)| {
                    let b = if r == Readout::Reservoir {
                        &reservoir
                    } else {
                        &pool_counts
                    };
                    fit_cell_on(b, &outputs, t, r, &s, Layout::Dense)
                })
                .collect::<anyhow::Result<_>>()
        })?
    } else {
        pool.install(|| fit_all(&reservoir, &pool_counts, &outputs, &s, &|| {}))?
    };
    let (wall, cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - c0);
    let (_, peak) = rss_gb();
    println!("  fit_all on {threads} threads: {wall:.2} s (CPU {cpu:.1} s), peak RSS {peak:.2} GB");
    for c in &cells {
        println!(
            "    {:>14} {:>9}: {} {} rank {} sweeps {} converged {} NRMSE {:.4e}",
            c.task.as_str(),
            c.readout.as_str(),
            c.info.method,
            c.info.solver,
            c.info.rank,
            c.info.sweeps_max,
            c.info.converged,
            c.nrmse_mean
        );
    }
    if args.iter().any(|a| a == "--cells") {
        for task in Task::ALL {
            for readout in Readout::ALL {
                let b = if readout == Readout::Reservoir {
                    &reservoir
                } else {
                    &pool_counts
                };
                reset_peak();
                let (t, c0) = (Instant::now(), cpu_seconds());
                let cell = pool.install(|| fit_cell(b, &outputs, task, readout, &s))?;
                let (_, peak) = rss_gb();
                println!(
                    "  {:>14} {:>9} alone: {:7.2} s (CPU {:6.1} s), peak RSS {peak:.2} GB  {} {}",
                    task.as_str(),
                    readout.as_str(),
                    t.elapsed().as_secs_f64(),
                    cpu_seconds() - c0,
                    cell.info.method,
                    cell.info.solver
                );
            }
        }
    }
    Ok(())
}
