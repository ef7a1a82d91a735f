//! Benchmark of one `readout[net]` stage, cell by cell, on the networks the pipeline builds:
//! the paper's (`pipeline.toml`'s generator and seeds) or a seed-ensemble member
//! (`ensemble.generator`).
//!
//! cargo run --release --example bench_readout -- [--jobs N] [--reps R] NET[:SEED] ...
//!
//! NET is `anisotropic` or `random`; without `:SEED` the paper's network, with it the
//! ensemble's network of that seed (what `readout[NET, seed SEED]` fits). For each network it simulates the
//! 25-trial protocol, bins the spikes, prints the design's shape (zero columns, silent trials,
//! density) and the wall time of every (task, read-out) cell on a pool of N threads (default 1:
//! the CPU time), best of R runs (default 1).

use std::path::Path;
use std::time::Instant;

use aniso::analysis::readout::features::{bin_means, design_matrix, Binned, Recording};
use aniso::analysis::readout::fit::{fit_cell, Readout, Task};
use aniso::analysis::readout::settings;
use aniso::config;
use aniso::sim::setup::simulate_protocol;

fn binned(
    spikes: &[(u16, u32, u32)],
    rec: Recording,
    c: &config::Config,
) -> anyhow::Result<Binned> {
    bin_means(
        spikes,
        rec,
        c.readout.bin_steps as usize,
        c.readout.n_bins as usize,
    )
}

#[path = "bench_support/readout.rs"]
#[allow(dead_code)] // the peak-RSS helpers are for the wide benchmarks
mod readout_support;
use readout_support::{cpu_seconds, network_of, readout_targets};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut jobs = 1usize;
    let mut reps = 1usize;
    let mut nets = Vec::new();
    let mut only: Option<String> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--jobs" => jobs = it.next().map(|s| s.parse()).transpose()?.unwrap_or(1),
            "--reps" => reps = it.next().map(|s| s.parse()).transpose()?.unwrap_or(1),
            "--certificate" | "--enet" => {}
            "--only" => only = it.next().cloned(),
            "--dump" => {
                it.next();
            }
            other => nets.push(other.to_string()),
        }
    }
    if nets.is_empty() {
        nets = vec!["anisotropic".into(), "random".into()];
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let cfg = config::load(Path::new("pipeline.toml"))?;
    let c = &cfg.config;
    let s = settings(c);
    let outputs = readout_targets(&cfg)?;
    for spec in &nets {
        let readout_support::Named {
            net,
            generator,
            seed,
            network,
        } = network_of(spec.as_str(), c)?;
        let out = simulate_protocol(c, net, &network)?;
        let rec = |neurons| Recording {
            trials: c.protocol.trials as usize,
            steps: c.protocol.record_steps as usize,
            neurons,
        };
        let t = Instant::now();
        let reservoir = binned(&out.exc_spikes, rec(network.n_exc), c)?;
        let n_pool = aniso::sim::setup::pool_params(c, net).n_pool() as usize;
        let pool_binned = binned(&out.pool_spikes, rec(n_pool), c)?;
        let bin_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let x = design_matrix(&reservoir, &(0..reservoir.trials).collect::<Vec<_>>());
        let design_s = t.elapsed().as_secs_f64();
        let (n, p) = x.shape();
        let zero_cols = (0..p).filter(|&j| (0..n).all(|i| x[(i, j)] == 0.0)).count();
        let silent_trials = (0..reservoir.trials)
            .filter(|&tr| (0..reservoir.neurons).all(|j| reservoir.is_silent(tr, j)))
            .count();
        let nonzero = (1..p)
            .map(|j| (0..n).filter(|&i| x[(i, j)] != 0.0).count())
            .sum::<usize>();
        println!(
            "{} ({:?} seed {seed}): design {n} × {p}, {zero_cols} zero columns, {silent_trials} silent trials, {:.1} % non-zero; binning {bin_s:.3} s, design {design_s:.3} s",
            net.as_str(),
            generator,
            100.0 * nonzero as f64 / (n * (p - 1)) as f64
        );
        if args.iter().any(|a| a == "--certificate") {
            let nb = reservoir.n_bins;
            let y = faer::Mat::<f64>::from_fn(n, outputs.len(), |r, o| outputs[o][r % nb]);
            let t = Instant::now();
            let fit = aniso::analysis::readout::lstsq::fitted_values(
                x.as_ref(),
                y.as_ref(),
                s.lstsq_rcond,
            )?;
            println!(
                "  fitted_values {:.3} s: {:?} rank {} dependent {} {:?}",
                t.elapsed().as_secs_f64(),
                fit.path,
                fit.rank,
                fit.dependent_columns,
                fit.certificate
            );
            continue;
        }
        if let Some(dir) = args
            .iter()
            .position(|a| a == "--dump")
            .map(|i| &args[i + 1])
        {
            use std::io::Write;
            let tag = spec.replace(':', "_");
            let mut f = std::io::BufWriter::new(std::fs::File::create(format!("{dir}/{tag}.f64"))?);
            for j in 0..p {
                for i in 0..n {
                    f.write_all(&x[(i, j)].to_le_bytes())?;
                }
            }
            continue;
        }
        if args.iter().any(|a| a == "--enet") {
            let xg = design_matrix(&reservoir, &(0..24).collect::<Vec<_>>());
            let ys = faer::Mat::<f64>::from_fn(xg.nrows(), 21, |r, o| outputs[o][r % 200]);
            let opts = aniso::stats::regression::ElasticNetOptions {
                alpha: vec![s.elastic_net_alpha; xg.ncols()],
                l1_wt: s.elastic_net_l1_wt,
                maxiter: s.elastic_net_maxiter,
                cnvrg_tol: s.elastic_net_cnvrg_tol,
                zero_tol: s.elastic_net_zero_tol,
            };
            let mut fits = Vec::new();
            for _ in 0..reps {
                let (t, c0) = (Instant::now(), cpu_seconds());
                fits = pool.install(|| {
                    aniso::stats::regression::fit_regularized_many(xg.as_ref(), ys.as_ref(), &opts)
                })?;
                println!(
                    "  batched elastic net, 21 targets: {:.3} s (CPU {:.2} s)",
                    t.elapsed().as_secs_f64(),
                    cpu_seconds() - c0
                );
                let (t, c0) = (Instant::now(), cpu_seconds());
                let single: Vec<_> = (0..21)
                    .map(|o| {
                        let y: Vec<f64> = (0..xg.nrows()).map(|r| ys[(r, o)]).collect();
                        aniso::stats::regression::fit_regularized(xg.as_ref(), &y, &opts).unwrap()
                    })
                    .collect();
                println!(
                    "  per-target elastic net, 21 targets: {:.3} s (CPU {:.2} s); identical: {}",
                    t.elapsed().as_secs_f64(),
                    cpu_seconds() - c0,
                    single == fits
                );
            }
            let sets: Vec<Vec<usize>> = fits
                .iter()
                .map(|f| {
                    (0..f.params.len())
                        .filter(|&k| f.params[k] != 0.0)
                        .collect()
                })
                .collect();
            let sum: usize = sets.iter().map(|s| s.len()).sum();
            std::fs::write(
                format!("/tmp/ro/sets_{}.json", spec.replace(':', "_")),
                serde_json::to_string(&sets)?,
            )?;
            println!(
                "  non-zero per target: {:?}",
                sets.iter().map(|s| s.len()).collect::<Vec<_>>()
            );
            for g in [0..8, 8..16, 16..21, 0..21] {
                let mut u: Vec<usize> = sets[g.clone()].iter().flatten().copied().collect();
                u.sort();
                u.dedup();
                println!(
                    "  union {g:?}: {} (sum {})",
                    u.len(),
                    sets[g.clone()].iter().map(|s| s.len()).sum::<usize>()
                );
            }
            println!(
                "  total {sum}; updates {:?}",
                fits.iter()
                    .map(|f| f.coordinate_updates)
                    .collect::<Vec<_>>()
            );
            continue;
        }
        let mut total = 0.0;
        let mut total_cpu = 0.0;
        for task in Task::ALL {
            for readout in Readout::ALL {
                let name = format!("{}-{}", task.as_str(), readout.as_str());
                if only.as_ref().is_some_and(|o| !name.starts_with(o.as_str())) {
                    continue;
                }
                let b = if readout == Readout::Reservoir {
                    &reservoir
                } else {
                    &pool_binned
                };
                let mut best = f64::INFINITY;
                let mut best_cpu = f64::INFINITY;
                let mut cell = None;
                for _ in 0..reps {
                    let (t, c0) = (Instant::now(), cpu_seconds());
                    cell = Some(pool.install(|| fit_cell(b, &outputs, task, readout, &s))?);
                    best = best.min(t.elapsed().as_secs_f64());
                    best_cpu = best_cpu.min(cpu_seconds() - c0);
                }
                total_cpu += best_cpu;
                let cell = cell.expect("reps ≥ 1");
                total += best;
                println!(
                    "  {:>14} {:>9}: {best:7.3} s (CPU {best_cpu:6.2} s)  {} {} rank {} sweeps {} converged {}  NRMSE {:.6e}",
                    task.as_str(),
                    readout.as_str(),
                    cell.info.method,
                    cell.info.solver,
                    cell.info.rank,
                    cell.info.sweeps_max,
                    cell.info.converged,
                    cell.nrmse_mean
                );
            }
        }
        println!("  total {total:.3} s (CPU {total_cpu:.2} s) on {jobs} thread(s)");
    }
    Ok(())
}

#[allow(dead_code)]
fn enet_stats(x: faer::MatRef<'_, f64>, y: &[f64], s: &aniso::analysis::readout::fit::Settings) {
    use aniso::stats::regression::{fit_regularized, ElasticNetOptions};
    let opts = ElasticNetOptions {
        alpha: vec![s.elastic_net_alpha; x.ncols()],
        l1_wt: s.elastic_net_l1_wt,
        maxiter: s.elastic_net_maxiter,
        cnvrg_tol: s.elastic_net_cnvrg_tol,
        zero_tol: s.elastic_net_zero_tol,
    };
    let t = Instant::now();
    let f = fit_regularized(x, y, &opts).unwrap();
    println!(
        "  one target: {:.3} s, updates {} of {} ({:.1} %), non-zero params {}",
        t.elapsed().as_secs_f64(),
        f.coordinate_updates,
        f.sweeps * x.ncols(),
        100.0 * f.coordinate_updates as f64 / (f.sweeps * x.ncols()) as f64,
        f.params.iter().filter(|b| **b != 0.0).count()
    );
}
