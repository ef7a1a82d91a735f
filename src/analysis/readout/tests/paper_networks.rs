//! The QR least-squares path against the SVD path on the paper's own designs: both networks of
//! `pipeline.toml` (the authors' seed-2 generator), the 25-trial protocol, the representation
//! task's 5000-row design, the seven trajectories of `data/trajectories`.
//!
//! Tolerance: for every target, max over all rows |ŷ_QR − ŷ_SVD| ≤ 1e-9 × the target's range.
//! NRMSE is RMSE / range, so this moves any NRMSE by at most 1e-9, three orders below the last
//! digit we report; it is ~1000× the differences measured on the full designs (1.5e-12 and
//! 3.2e-12, docs/benchmarks.md), so it does not depend on lucky rounding; and it is orders of
//! magnitude below the change a genuinely different fit makes (dropping one real feature,
//! checked below), so a wrong basis cannot pass.

use faer::Mat;

use super::super::features::{bin_means, design_matrix, Recording};
use super::super::lstsq::{fitted_values, svd_min_norm_predictions, LstsqPath};
use crate::config::{self, Loaded, Net};
use crate::network::generate;
use crate::sim::setup::simulate_protocol;

const TOLERANCE_OF_RANGE: f64 = 1e-9;

fn repo_config() -> Loaded {
    config::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline.toml"))
        .expect("pipeline.toml")
}

/// The representation design of `net` restricted to every `stride`-th E neuron, and the 21
/// tiled targets.
fn paper_design(cfg: &Loaded, net: Net, stride: usize) -> (Mat<f64>, Mat<f64>, Vec<f64>) {
    let c = &cfg.config;
    let network = generate(net, c.network.generator, &c.network, c.seeds.network(net)).unwrap();
    let out = simulate_protocol(c, net, &network).unwrap();
    let kept: Vec<(u16, u32, u32)> = out
        .exc_spikes
        .iter()
        .filter(|s| (s.2 as usize).is_multiple_of(stride))
        .map(|&(t, st, n)| (t, st, n / stride as u32))
        .collect();
    let rec = Recording {
        trials: c.protocol.trials as usize,
        steps: c.protocol.record_steps as usize,
        neurons: network.n_exc.div_ceil(stride),
    };
    let binned = bin_means(
        &kept,
        rec,
        c.readout.bin_steps as usize,
        c.readout.n_bins as usize,
    )
    .unwrap();
    let x = design_matrix(&binned, &(0..rec.trials).collect::<Vec<_>>());
    let targets: Vec<Vec<f64>> = crate::analysis::trajectories::load_configured(cfg)
        .unwrap()
        .into_iter()
        .flat_map(|t| t.xyz_m)
        .collect();
    let ranges = targets
        .iter()
        .map(|t| {
            t.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - t.iter().cloned().fold(f64::INFINITY, f64::min)
        })
        .collect();
    let nb = binned.n_bins;
    let y = Mat::from_fn(x.nrows(), targets.len(), |r, o| targets[o][r % nb]);
    (x, y, ranges)
}

/// max over targets of (max over rows |a − b|) / range.
fn worst_relative(a: &Mat<f64>, b: &Mat<f64>, ranges: &[f64]) -> f64 {
    (0..a.ncols())
        .map(|o| {
            (0..a.nrows())
                .map(|i| (a[(i, o)] - b[(i, o)]).abs())
                .fold(0.0, f64::max)
                / ranges[o]
        })
        .fold(0.0, f64::max)
}

fn compare(stride: usize) {
    let cfg = repo_config();
    let rcond = cfg.config.readout.lstsq_rcond;
    for net in Net::ALL {
        let (x, y, ranges) = paper_design(&cfg, net, stride);
        let fast = fitted_values(x.as_ref(), y.as_ref(), rcond).unwrap();
        assert_eq!(
            fast.path,
            LstsqPath::Qr,
            "{}: the certificate should hold: {:?}",
            net.as_str(),
            fast.certificate
        );
        let svd = svd_min_norm_predictions(x.as_ref(), y.as_ref(), x.as_ref(), rcond).unwrap();
        let worst = worst_relative(&fast.values, &svd, &ranges);
        eprintln!(
            "{} (E neurons with id % {stride} == 0): rank {}, {} dependent, max |QR − SVD| / range = {worst:.2e}",
            net.as_str(),
            fast.rank,
            fast.dependent_columns
        );
        assert!(worst <= TOLERANCE_OF_RANGE, "{}: {worst:e}", net.as_str());
        // The tolerance discriminates: without the last non-zero neuron the fit is a different
        // one, and the change is far above it.
        let last = (0..x.ncols())
            .rev()
            .find(|&j| (0..x.nrows()).any(|i| x[(i, j)] != 0.0))
            .unwrap();
        let fewer = x.as_ref().subcols(0, last).to_owned();
        let other = fitted_values(fewer.as_ref(), y.as_ref(), rcond).unwrap();
        let change = worst_relative(&other.values, &svd, &ranges);
        assert!(
            change > 1e3 * TOLERANCE_OF_RANGE,
            "{}: dropping a feature changed predictions by only {change:e}",
            net.as_str()
        );
    }
}

#[test]
fn qr_path_matches_the_svd_on_the_paper_networks_subsampled() {
    // Every 4th neuron: 5000 × 901 designs (the random network keeps exact dependencies),
    // small enough for the SVD in a few seconds.
    compare(4);
}
