//! Benchmark of the paper's heaviest fit: statsmodels-style elastic net (alpha = 0.001,
//! L1_wt = 0.05, 50 sweeps) on a 4800 × 3601 read-out design (24 trials × 200 bins; a leading
//! column of ones + 3600 neurons whose values are 10-step bin means of sparse binary spike
//! trains, rate ≈ 0.11, some neurons silent).
//!
//! cargo run --release --example bench_elastic_net -- [--out DIR] [--check-sweeps K] [--naive] [--lstsq]
//!
//! Writes DIR/X.f64 (row-major), DIR/y.f64, DIR/beta_50.f64 (50 sweeps) and DIR/beta_K.f64
//! (K sweeps) of the default (residual) form, and DIR/beta_gram_{50,K}.f64 of the Gram form, as
//! little-endian float64, plus DIR/updates.txt (coordinate updates performed in
//! 50 sweeps), for `tools/bench_elastic_net_statsmodels.py`. With `--naive`, also runs K sweeps of
//! the literal O(n·p)-per-coordinate form and reports the difference.

use aniso::stats::regression::{
    elastic_net_gram, elastic_net_naive, fit_regularized, gram_and_xty, lstsq_min_norm,
    ElasticNetOptions,
};
use faer::{Mat, Par};
use rand::{RngExt, SeedableRng};
use std::io::Write;
use std::time::Instant;

const TRIALS: usize = 24;
const BINS: usize = 200;
const STEPS: usize = 210;
const NEURONS: usize = 3600;
const SILENT_EVERY: usize = 40; // 90 neurons never spike: all-zero columns

fn design(seed: u64) -> (Mat<f64>, Vec<f64>) {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let n = TRIALS * BINS;
    let mut x = Mat::<f64>::zeros(n, NEURONS + 1);
    for i in 0..n {
        x[(i, 0)] = 1.0;
    }
    for j in 0..NEURONS {
        // Each neuron has a preferred phase within the trial and a gain; mean rate ≈ 0.11.
        let phase = rng.random::<f64>() * std::f64::consts::TAU;
        let gain = 0.5 + rng.random::<f64>();
        let silent = j % SILENT_EVERY == SILENT_EVERY - 1;
        for t in 0..TRIALS {
            let spikes: Vec<u8> = (0..STEPS)
                .map(|s| {
                    let rate = 0.11
                        * gain
                        * (1.0
                            + 0.9 * (phase + s as f64 * std::f64::consts::TAU / BINS as f64).sin());
                    u8::from(!silent && rng.random::<f64>() < rate)
                })
                .collect();
            for b in 0..BINS {
                let count: u32 = spikes[b..b + 10].iter().map(|&s| s as u32).sum();
                x[(t * BINS + b, j + 1)] = count as f64 / 10.0;
            }
        }
    }
    // A figure-eight-like target coordinate, the same in every trial.
    let y = (0..n)
        .map(|i| {
            let u = (i % BINS) as f64 / BINS as f64 * std::f64::consts::TAU;
            0.4 * u.sin() + 0.15 * (2.0 * u).sin() + 0.5
        })
        .collect();
    (x, y)
}

fn write_f64(path: &std::path::Path, values: impl Iterator<Item = f64>) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    for v in values {
        f.write_all(&v.to_le_bytes())?;
    }
    f.flush()
}

fn max_rel(a: &[f64], e: &[f64]) -> f64 {
    let floor = 1e-14 * e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(e)
        .map(|(a, e)| (a - e).abs() / e.abs().max(floor))
        .fold(0.0, f64::max)
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let out = std::path::PathBuf::from(arg("--out").unwrap_or_else(|| "/tmp/bench_enet".into()));
    let check_sweeps: usize = arg("--check-sweeps")
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(2);
    std::fs::create_dir_all(&out)?;

    let t0 = Instant::now();
    let (x, y) = design(20201);
    println!(
        "data: {} × {} generated in {:.2} s",
        x.nrows(),
        x.ncols(),
        t0.elapsed().as_secs_f64()
    );
    let zero_cols = (0..x.ncols())
        .filter(|&j| (0..x.nrows()).all(|i| x[(i, j)] == 0.0))
        .count();
    let mean_rate: f64 = (1..x.ncols())
        .map(|j| (0..x.nrows()).map(|i| x[(i, j)]).sum::<f64>())
        .sum::<f64>()
        / (x.nrows() * (x.ncols() - 1)) as f64;
    println!("all-zero columns: {zero_cols}; mean bin value (rate): {mean_rate:.4}");
    write_f64(
        &out.join("X.f64"),
        (0..x.nrows())
            .flat_map(|i| (0..x.ncols()).map(move |j| (i, j)))
            .map(|(i, j)| x[(i, j)]),
    )?;
    write_f64(&out.join("y.f64"), y.iter().copied())?;

    let opts = ElasticNetOptions::statsmodels(0.001, 0.05, x.ncols());
    let mut times = Vec::new();
    let mut fit = None;
    for _ in 0..3 {
        let t = Instant::now();
        fit = Some(fit_regularized(x.as_ref(), &y, &opts)?);
        times.push(t.elapsed().as_secs_f64());
    }
    let fit = fit.expect("ran three times");
    times.sort_by(f64::total_cmp);
    println!(
        "elastic net, residual form (default), 50 sweeps: best {:.3} s, median {:.3} s; sweeps {}, converged {:?}",
        times[0], times[1], fit.sweeps, fit.converged
    );
    println!(
        "non-zero coefficients: {}; coordinate updates: {}",
        fit.params.iter().filter(|b| **b != 0.0).count(),
        fit.coordinate_updates
    );
    write_f64(&out.join("beta_50.f64"), fit.params.iter().copied())?;
    std::fs::write(
        out.join("updates.txt"),
        format!("{}\n", fit.coordinate_updates),
    )?;

    let t = Instant::now();
    let _ = gram_and_xty(x.as_ref(), &y, Par::rayon(0));
    let gram_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let gram = elastic_net_gram(x.as_ref(), &y, &opts, Par::rayon(0))?;
    println!(
        "elastic net, Gram form, 50 sweeps: {:.3} s (of which XᵀX {gram_s:.3} s); max rel diff vs residual form {:.3e}",
        t.elapsed().as_secs_f64(),
        max_rel(&gram.params, &fit.params)
    );
    write_f64(&out.join("beta_gram_50.f64"), gram.params.iter().copied())?;

    let mut o = opts.clone();
    o.maxiter = check_sweeps;
    let short = fit_regularized(x.as_ref(), &y, &o)?;
    write_f64(
        &out.join(format!("beta_{check_sweeps}.f64")),
        short.params.iter().copied(),
    )?;
    let short_gram = elastic_net_gram(x.as_ref(), &y, &o, Par::rayon(0))?;
    write_f64(
        &out.join(format!("beta_gram_{check_sweeps}.f64")),
        short_gram.params.iter().copied(),
    )?;
    println!(
        "{check_sweeps}-sweep fit: {} coordinate updates",
        short.coordinate_updates
    );

    if args.iter().any(|a| a == "--naive") {
        let t = Instant::now();
        let naive = elastic_net_naive(x.as_ref(), &y, &o)?;
        let naive_s = t.elapsed().as_secs_f64();
        write_f64(
            &out.join(format!("beta_naive_{check_sweeps}.f64")),
            naive.params.iter().copied(),
        )?;
        println!(
            "naive partial-residual form, {check_sweeps} sweeps: {naive_s:.1} s; max rel diff: residual form {:.3e}, Gram form {:.3e}",
            max_rel(&short.params, &naive.params),
            max_rel(&short_gram.params, &naive.params)
        );
    }
    if args.iter().any(|a| a == "--lstsq") {
        // The α = 0 read-out on the same design: minimum-norm least squares (sequential SVD).
        let t = Instant::now();
        let ls = lstsq_min_norm(x.as_ref(), &y, None)?;
        println!(
            "lstsq_min_norm {} × {}: {:.1} s, rank {}, zero columns {}",
            x.nrows(),
            x.ncols(),
            t.elapsed().as_secs_f64(),
            ls.rank,
            ls.zero_columns.len()
        );
    }
    Ok(())
}
