//! Benchmark of the representation least squares (reservoir, `lstsq`) on a real spikes
//! artifact: the wide solver's path, its certificate and its cost on a recorded design.
//!
//! cargo run --release --example bench_readout_spikes -- PATH/spikes_exc.parquet
//!     [--neurons N] [--threads T] [--cell]
//!
//! Reads a `spikes_exc.parquet` of the spikes stage (default N = 14,400 E neurons, side 120),
//! bins it as the read-out stage does (the config's trials, recorded steps, bin_steps and
//! n_bins; pipeline.toml in the working directory), and fits the representation cell's least
//! squares on the counts with `wide::fitted_values_wide` against the configured trajectories
//! (`readout_targets`, the synthetic stand-ins by default). Prints the design, the solver path,
//! the certificates' numbers (the Gram's and, when it ran, the preconditioned one's), the wall and CPU time of the fit and its peak RSS (VmHWM, reset
//! before the fit). `--cell` also times the whole cell (`fit_cell`: the fit plus NRMSE),
//! `--parts` the integer Gram and the preconditioned certificate alone, `--svd` the SVD
//! fallback alone (`wide_svd::svd_projection`, what the fit took before the preconditioned
//! certificate).

use std::path::Path;
use std::time::Instant;

use aniso::analysis::readout::counts::CountRows;
use aniso::analysis::readout::features::{bin_means, Recording};
use aniso::analysis::readout::fit::{fit_cell, Readout, Task};
use aniso::analysis::readout::gram::row_gram;
use aniso::analysis::readout::settings;
use aniso::analysis::readout::wide::fitted_values_wide;
use aniso::analysis::readout::wide_cond::condition_certificate;
use aniso::analysis::readout::wide_svd::svd_projection;
use aniso::config;
use aniso::stages::spikes::spikes_from_table;
use faer::Mat;

#[path = "bench_support/readout.rs"]
#[allow(dead_code)] // the network helpers are for the other read-out benchmarks
mod readout_support;
use readout_support::{cpu_seconds, readout_targets, reset_peak, rss_gb};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let path = args
        .first()
        .filter(|a| !a.starts_with("--"))
        .ok_or_else(|| anyhow::anyhow!("usage: bench_readout_spikes PATH/spikes_exc.parquet"))?;
    let neurons: usize = value("--neurons").map_or(Ok(14_400), |v| v.parse())?;
    let threads: usize = value("--threads").map_or(Ok(2), |v| v.parse())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let cfg = config::load(Path::new("pipeline.toml"))?;
    let c = &cfg.config;
    let s = settings(c);
    let outputs = readout_targets(&cfg)?;

    let t = Instant::now();
    let (table, _) = aniso::table::read_parquet(Path::new(path))?;
    let spikes = spikes_from_table(&table)?;
    let rec = Recording {
        trials: c.protocol.trials as usize,
        steps: c.protocol.record_steps as usize,
        neurons,
    };
    let binned = bin_means(
        &spikes,
        rec,
        c.readout.bin_steps as usize,
        c.readout.n_bins as usize,
    )?;
    let train = s.train_trials(Task::Representation);
    let nb = binned.n_bins;
    let row0 = nb
        * train
            .iter()
            .position(|&t| t == s.test_trial)
            .ok_or_else(|| anyhow::anyhow!("test trial not among the train trials"))?;
    let y = Mat::from_fn(nb * train.len(), outputs.len(), |r, o| outputs[o][r % nb]);
    let rows = CountRows::new(&binned, &train);
    println!(
        "{path}: {} spikes, {neurons} neurons; design {} × {} ({} distinct rows, {} kept columns); read in {:.1} s",
        spikes.len(),
        rows.rows(),
        rows.columns(),
        rows.distinct_rows(),
        rows.kept.len() + 1,
        t.elapsed().as_secs_f64()
    );
    anyhow::ensure!(
        rows.kept.len() + 1 >= rows.distinct_rows(),
        "not a wide design: the dense paths fit it"
    );

    reset_peak();
    let (t, c0) = (Instant::now(), cpu_seconds());
    let fit = pool.install(|| fitted_values_wide(&rows, y.as_ref(), s.lstsq_rcond, row0, nb))?;
    let (wall, cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - c0);
    let (_, peak) = rss_gb();
    println!(
        "  lstsq on {threads} threads: {wall:.2} s (CPU {cpu:.1} s), peak RSS {peak:.2} GB; path {}, rank {}",
        fit.path.as_str(),
        fit.rank
    );
    let g = &fit.certificate;
    println!(
        "  Gram certificate: holds {}, pivots {}, dependent {} (verified {}), σ_min ≥ {:.4e}, ‖X‖_F {:.4e}, cutoff 2·rcond·‖X‖_F {:.4e}",
        g.holds(),
        g.pivots,
        g.dependent,
        g.verified,
        g.sigma_min_lower,
        g.frobenius,
        2.0 * g.rcond * g.frobenius
    );
    match &fit.condition {
        Some(k) => println!(
            "  preconditioned certificate: holds {}, needed σ_min > {:.4e}, certified σ_min ≥ {:.4e}; \
             shift {:.3e}, σ_min(L) ≥ {:.3e}, ‖I − N·L‖_F ≤ {:.3e}, ‖N‖₂ ≤ {:.3e}, δ_B ≤ {:.3e}, λ_min(Ĉ) ≥ {:.3e}",
            k.holds(),
            k.needed,
            k.sigma_min_lower,
            k.shift,
            k.l_sigma_lower,
            k.residual,
            k.n_norm_upper,
            k.product_error,
            k.lambda_lower
        ),
        None => println!("  preconditioned certificate: not run"),
    }
    if args.iter().any(|a| a == "--parts") {
        let t = Instant::now();
        let gram = pool.install(|| row_gram(&rows))?;
        let gram_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let k = pool.install(|| condition_certificate(&rows, gram, 2.0 * g.rcond * g.frobenius))?;
        println!(
            "  parts: integer Gram {gram_s:.2} s, preconditioned certificate {:.2} s (holds {})",
            t.elapsed().as_secs_f64(),
            k.holds()
        );
    }
    if args.iter().any(|a| a == "--svd") {
        reset_peak();
        let (t, c0) = (Instant::now(), cpu_seconds());
        let ytilde = rows.targets(y.as_ref());
        let (_, rank) = pool.install(|| svd_projection(&rows, ytilde.as_ref(), s.lstsq_rcond))?;
        let (_, peak) = rss_gb();
        println!(
            "  SVD fallback alone: {:.2} s (CPU {:.1} s), peak RSS {peak:.2} GB; rank {rank}",
            t.elapsed().as_secs_f64(),
            cpu_seconds() - c0
        );
    }
    if args.iter().any(|a| a == "--cell") {
        reset_peak();
        let (t, c0) = (Instant::now(), cpu_seconds());
        let cell = pool.install(|| {
            fit_cell(
                &binned,
                &outputs,
                Task::Representation,
                Readout::Reservoir,
                &s,
            )
        })?;
        let (_, peak) = rss_gb();
        println!(
            "  fit_cell (representation, reservoir): {:.2} s (CPU {:.1} s), peak RSS {peak:.2} GB; {} {} NRMSE {:.4e}",
            t.elapsed().as_secs_f64(),
            cpu_seconds() - c0,
            cell.info.method,
            cell.info.solver,
            cell.nrmse_mean
        );
    }
    Ok(())
}
