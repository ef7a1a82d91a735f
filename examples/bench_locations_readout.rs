//! Benchmark of the read-out over several input locations (`analysis::readout::multi`) on real
//! spikes artifacts: one fit per K = 1..=n on the first K given locations, each timed (wall,
//! CPU) with its peak RSS.
//!
//! cargo run --release --example bench_locations_readout -- DIR... [--neurons N] [--pool P]
//!
//! Each DIR is a `spikes` artifact directory (`spikes_exc.parquet`, `spikes_pool.parquet`) of one
//! location; binned as the read-out stage does (pipeline.toml in the working directory; default
//! N = 3,600 E and P = 72 pool neurons, side 60). Location k is paired with trajectory k.

use std::path::Path;
use std::time::Instant;

use aniso::analysis::readout::features::{bin_means, Binned, Recording};
use aniso::analysis::readout::multi::fit_locations;
use aniso::analysis::readout::settings;
use aniso::config;
use aniso::stages::spikes::spikes_from_table;

#[path = "bench_support/readout.rs"]
#[allow(dead_code)] // the network helpers are for the other read-out benchmarks
mod readout_support;
use readout_support::{cpu_seconds, reset_peak, rss_gb};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let neurons: usize = value("--neurons").map_or(Ok(3600), |v| v.parse())?;
    let n_pool: usize = value("--pool").map_or(Ok(72), |v| v.parse())?;
    let dirs: Vec<&String> = args
        .iter()
        .enumerate()
        .filter(|(i, a)| !a.starts_with("--") && (*i == 0 || !args[i - 1].starts_with("--")))
        .map(|(_, a)| a)
        .collect();
    anyhow::ensure!(
        !dirs.is_empty(),
        "usage: bench_locations_readout DIR... [--neurons N] [--pool P]"
    );
    let cfg = config::load(Path::new("pipeline.toml"))?;
    let c = &cfg.config;
    let s = settings(c);
    let targets: Vec<[Vec<f64>; 3]> = aniso::analysis::trajectories::load_configured(&cfg)?
        .into_iter()
        .map(|t| t.xyz_m)
        .collect();
    let bin = |path: &Path, n: usize| -> anyhow::Result<Binned> {
        let (table, _) = aniso::table::read_parquet(path)?;
        let rec = Recording {
            trials: c.protocol.trials as usize,
            steps: c.protocol.record_steps as usize,
            neurons: n,
        };
        bin_means(
            &spikes_from_table(&table)?,
            rec,
            c.readout.bin_steps as usize,
            c.readout.n_bins as usize,
        )
    };
    let mut exc = Vec::new();
    let mut pool = Vec::new();
    for d in &dirs {
        exc.push(bin(&Path::new(d).join("spikes_exc.parquet"), neurons)?);
        pool.push(bin(&Path::new(d).join("spikes_pool.parquet"), n_pool)?);
    }
    println!("| K | rows | wall s | CPU s | peak RSS GB | reservoir NRMSE | pool NRMSE |");
    println!("|---|---|---|---|---|---|---|");
    for k in 1..=dirs.len().min(targets.len()) {
        let res: Vec<&Binned> = exc[..k].iter().collect();
        let poo: Vec<&Binned> = pool[..k].iter().collect();
        let traj: Vec<usize> = (0..k).collect();
        reset_peak();
        let (t, c0) = (Instant::now(), cpu_seconds());
        let f = fit_locations(&res, &poo, &targets, &traj, &s)?;
        let (wall, cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - c0);
        let (_, peak) = rss_gb();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        println!(
            "| {k} | {} | {wall:.2} | {cpu:.1} | {peak:.2} | {:.4} | {:.4} |",
            k * s.generalisation_train_trials * exc[0].n_bins,
            mean(&f.reservoir),
            mean(&f.pool)
        );
    }
    Ok(())
}
