//! Benchmark of the representation-reservoir least-squares fit (5000 × 3601 design, 21 targets):
//! the certified QR path (`fitted_values`, what the stage runs) against the SVD path
//! (`svd_min_norm_predictions`, = stats::regression::lstsq_min_norm for many targets).
//!
//! cargo run --release --example bench_readout_lstsq [-- [--no-svd] NET[:SEED] ...]
//!
//! NET is `anisotropic` or `random` (default: both paper networks); `:SEED` selects the ensemble's
//! network of that seed (`ensemble.generator`). Runs the 25-trial protocol, bins the E spikes and fits the seven
//! trajectories of `data/trajectories` (x, y, z each). Prints wall and CPU times, the reductions,
//! the certificate and the largest prediction difference relative to each target's range.

use std::path::Path;
use std::time::Instant;

use aniso::analysis::readout::features::{bin_means, design_matrix, Recording};
use aniso::analysis::readout::lstsq::{fitted_values, svd_min_norm_predictions};
use aniso::config;
use aniso::sim::setup::simulate_protocol;
use faer::Mat;

#[path = "bench_support/readout.rs"]
#[allow(dead_code)] // the peak-RSS helpers are for the wide benchmarks
mod readout_support;
use readout_support::{cpu_seconds, network_of, readout_targets};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let with_svd = !args.iter().any(|a| a == "--no-svd");
    let mut nets: Vec<&str> = args
        .iter()
        .filter(|a| !a.starts_with("--"))
        .map(String::as_str)
        .collect();
    if nets.is_empty() {
        nets = vec!["anisotropic", "random"];
    }
    let cfg = config::load(Path::new("pipeline.toml"))?;
    let c = &cfg.config;
    let targets = readout_targets(&cfg)?;
    for spec in nets {
        let readout_support::Named {
            net,
            generator,
            seed,
            network,
        } = network_of(spec, c)?;
        let out = simulate_protocol(c, net, &network)?;
        let rec = Recording {
            trials: c.protocol.trials as usize,
            steps: c.protocol.record_steps as usize,
            neurons: network.n_exc,
        };
        let binned = bin_means(
            &out.exc_spikes,
            rec,
            c.readout.bin_steps as usize,
            c.readout.n_bins as usize,
        )?;
        let trials: Vec<usize> = (0..rec.trials).collect();
        let x = design_matrix(&binned, &trials);
        let nb = binned.n_bins;
        let y = Mat::<f64>::from_fn(x.nrows(), targets.len(), |r, o| targets[o][r % nb]);
        let rcond = c.readout.lstsq_rcond;
        let (t, c0) = (Instant::now(), cpu_seconds());
        let fast = fitted_values(x.as_ref(), y.as_ref(), rcond)?;
        let (qr_s, qr_cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - c0);
        println!(
            "{spec} ({generator:?} seed {seed}): design {} × {}, {} zero columns, {} duplicate columns, {} distinct rows",
            x.nrows(),
            x.ncols(),
            fast.zero_columns,
            fast.duplicate_columns,
            fast.distinct_rows
        );
        println!(
            "  fitted_values: {qr_s:.2} s (CPU {qr_cpu:.2} s), path {:?}, rank {}, dependent columns {}",
            fast.path, fast.rank, fast.dependent_columns
        );
        println!("  certificate: {:?}", fast.certificate);
        if !with_svd {
            continue;
        }
        let (t, c0) = (Instant::now(), cpu_seconds());
        let svd = svd_min_norm_predictions(x.as_ref(), y.as_ref(), x.as_ref(), rcond)?;
        println!(
            "  SVD path: {:.2} s (CPU {:.2} s)",
            t.elapsed().as_secs_f64(),
            cpu_seconds() - c0
        );
        let worst = (0..targets.len())
            .map(|o| {
                let range = targets[o].iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                    - targets[o].iter().cloned().fold(f64::INFINITY, f64::min);
                (0..x.nrows())
                    .map(|i| (fast.values[(i, o)] - svd[(i, o)]).abs())
                    .fold(0.0, f64::max)
                    / range
            })
            .fold(0.0, f64::max);
        println!("  max |fast − SVD| / target range over all rows and targets: {worst:.3e}");
    }
    Ok(())
}
