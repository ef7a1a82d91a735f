//! Benchmark of the representation-reservoir least-squares fit (5000 × 3601 design, 21 targets)
//! on the paper's networks: the certified QR projection (`fitted_values`, what the stage runs)
//! against the SVD path (`svd_min_norm_predictions`, = stats::regression::lstsq_min_norm).
//!
//! cargo run --release --example bench_readout_lstsq [-- anisotropic|random]
//!
//! Builds both networks from `pipeline.toml`, runs the 25-trial protocol, bins the E spikes and
//! fits the seven trajectories of `data/trajectories` (x, y, z each). Prints the times, the
//! certificate and the largest prediction difference relative to each target's range.

use std::path::Path;
use std::time::Instant;

use aniso::analysis::readout::features::{bin_means, design_matrix, Recording};
use aniso::analysis::readout::lstsq::{fitted_values, svd_min_norm_predictions};
use aniso::analysis::trajectories::load_trajectory;
use aniso::analysis::trajectories_stage::load_options;
use aniso::config::{self, Net};
use aniso::network::generate;
use aniso::sim::stage::simulate_protocol;
use faer::Mat;

fn main() -> anyhow::Result<()> {
    let only = std::env::args().nth(1);
    let cfg = config::load(Path::new("pipeline.toml"))?;
    let c = &cfg.config;
    let opts = load_options(&cfg);
    let targets: Vec<Vec<f64>> = c
        .readout
        .trajectories
        .iter()
        .map(|p| load_trajectory(&cfg.resolve(p), &opts))
        .collect::<anyhow::Result<Vec<_>>>()?
        .into_iter()
        .flat_map(|t| t.xyz_m)
        .collect();
    for net in Net::ALL {
        if only.as_deref().is_some_and(|o| o != net.as_str()) {
            continue;
        }
        let network = generate(net, c.network.generator, &c.network, c.seeds.network(net))?;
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
        let t = Instant::now();
        let fast = fitted_values(x.as_ref(), y.as_ref(), rcond)?;
        let qr_s = t.elapsed().as_secs_f64();
        println!(
            "{}: design {} × {}, {} zero columns",
            net.as_str(),
            x.nrows(),
            x.ncols(),
            fast.zero_columns
        );
        println!(
            "  QR path: {qr_s:.2} s, path {:?}, rank {}, dependent columns {}",
            fast.path, fast.rank, fast.dependent_columns
        );
        println!("  certificate: {:?}", fast.certificate);
        let t = Instant::now();
        let svd = svd_min_norm_predictions(x.as_ref(), y.as_ref(), x.as_ref(), rcond)?;
        println!("  SVD path: {:.2} s", t.elapsed().as_secs_f64());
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
        println!("  max |QR − SVD| / target range over all rows and targets: {worst:.3e}");
    }
    Ok(())
}
