//! The sweep's metrics and their summary per point: mean, SD, 95 % CI over seeds, and tests
//! against the default point and against the random network.

use std::collections::BTreeMap;

use crate::config::{ChainStage, Net};
use crate::numbers::Numbers;
use crate::stats::mannwhitney::{mannwhitneyu, mannwhitneyu_legacy, MwuMethod};
use crate::stats::summary::{summarise, Summary};
use crate::stats::ttest::ttest_ind;
use crate::stats::Alternative;

/// A metric of the sweep: its name, the stage that reports it and the statistic there.
pub struct Metric {
    pub name: &'static str,
    /// The chain stage whose `numbers.parquet` reports it.
    pub stage: ChainStage,
    pub statistic: &'static str,
    /// What the figure's axis says.
    pub label: &'static str,
    /// Plotted as log10 (p-values spanning many decades).
    pub log10: bool,
}

const fn m(
    name: &'static str,
    stage: ChainStage,
    statistic: &'static str,
    label: &'static str,
    log10: bool,
) -> Metric {
    Metric {
        name,
        stage,
        statistic,
        label,
        log10,
    }
}

/// Every metric a sweep reports, in display order.
pub const METRICS: [Metric; 16] = [
    m(
        "mean_E_rate",
        ChainStage::Stability,
        "mean_rate",
        "mean E rate (spikes/neuron/step)",
        false,
    ),
    m(
        "silent_trials",
        ChainStage::Stability,
        "silent_trials",
        "silent trials (of 25)",
        false,
    ),
    m(
        "fano_mean",
        ChainStage::Stability,
        "fano_mean",
        "Fano factor, mean over trials",
        false,
    ),
    m(
        "levene_W",
        ChainStage::Stability,
        "levene_W",
        "Levene W (trial differences)",
        false,
    ),
    m(
        "levene_p",
        ChainStage::Stability,
        "levene_p",
        "log10 Levene p",
        true,
    ),
    m(
        "trialdiff_sd_t150",
        ChainStage::Stability,
        "trialdiff_sd_t150",
        "SD of trial differences, t = 150",
        false,
    ),
    m(
        "pca_nmse",
        ChainStage::Stability,
        "pca_norm_mse_mean_per_trial",
        "PCA nMSE of PC1 (per trial)",
        false,
    ),
    m(
        "pca_sigma",
        ChainStage::Stability,
        "pca_pc1_sd_mean_per_trial",
        "PCA σ-bar: SD of PC1 over trials (per trial)",
        false,
    ),
    // The same on one basis for all trials: free of the per-trial eigenvector signs, which
    // dominate the per-trial numbers' spread over seeds.
    m(
        "pca_nmse_common",
        ChainStage::Stability,
        "pca_norm_mse_mean_common_basis",
        "PCA nMSE of PC1 (common basis)",
        false,
    ),
    m(
        "pca_sigma_common",
        ChainStage::Stability,
        "pca_pc1_sd_mean_common_basis",
        "PCA σ-bar: SD of PC1 over trials (common basis)",
        false,
    ),
    m(
        "nrmse_representation_reservoir",
        ChainStage::Readout,
        "nrmse_mean_representation_reservoir",
        "NRMSE representation, reservoir",
        false,
    ),
    m(
        "nrmse_representation_pool",
        ChainStage::Readout,
        "nrmse_mean_representation_pool",
        "NRMSE representation, pool",
        false,
    ),
    m(
        "nrmse_generalisation_reservoir",
        ChainStage::Readout,
        "nrmse_mean_generalisation_reservoir",
        "NRMSE generalisation, reservoir",
        false,
    ),
    m(
        "nrmse_generalisation_pool",
        ChainStage::Readout,
        "nrmse_mean_generalisation_pool",
        "NRMSE generalisation, pool",
        false,
    ),
    m(
        "synapses",
        ChainStage::Connectivity,
        "synapses",
        "synapses",
        false,
    ),
    m(
        "out_degree_EE",
        ChainStage::Connectivity,
        "out_degree_mean_EE",
        "distinct E→E targets per E neuron",
        false,
    ),
];

pub fn metric(name: &str) -> Option<&'static Metric> {
    METRICS.iter().find(|m| m.name == name)
}

/// One value of `sweep.parquet`.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricRow {
    pub point: usize,
    pub seed: u64,
    pub network: Net,
    pub metric: &'static str,
    pub convention: String,
    pub value: f64,
}

impl MetricRow {
    pub fn sort_key(&self) -> (usize, u64, Net, usize, String) {
        let order = METRICS
            .iter()
            .position(|m| m.name == self.metric)
            .unwrap_or(usize::MAX);
        (
            self.point,
            self.seed,
            self.network,
            order,
            self.convention.clone(),
        )
    }
}

/// The sweep metrics among a chain stage's numbers.
pub fn metric_values(
    numbers: &Numbers,
    stage: ChainStage,
    point: usize,
    seed: u64,
) -> Vec<MetricRow> {
    let mut out = Vec::new();
    for m in METRICS.iter().filter(|m| m.stage == stage) {
        for r in numbers.rows.iter().filter(|r| r.statistic == m.statistic) {
            let Some(network) = Net::parse(&r.network) else {
                continue;
            };
            out.push(MetricRow {
                point,
                seed,
                network,
                metric: m.name,
                convention: r.convention.clone(),
                value: r.value,
            });
        }
    }
    out
}

/// p-values of one comparison; NaN where it does not apply or is undefined.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tests {
    /// Mann–Whitney, the paper's convention (scipy < 1.7: one-sided asymptotic p of min(U1, U2)).
    pub mwu_paper: f64,
    /// Mann–Whitney, modern scipy (two-sided, exact or asymptotic as scipy chooses).
    pub mwu_modern: f64,
    /// Welch's t-test, two-sided.
    pub welch: f64,
}

impl Tests {
    const NONE: Tests = Tests {
        mwu_paper: f64::NAN,
        mwu_modern: f64::NAN,
        welch: f64::NAN,
    };

    fn between(x: &[f64], y: &[f64]) -> Tests {
        let x: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
        let y: Vec<f64> = y.iter().copied().filter(|v| v.is_finite()).collect();
        if x.is_empty() || y.is_empty() {
            return Tests::NONE;
        }
        Tests {
            mwu_paper: mannwhitneyu_legacy(&x, &y).map_or(f64::NAN, |r| r.pvalue),
            mwu_modern: mannwhitneyu(&x, &y, true, Alternative::TwoSided, MwuMethod::Auto)
                .map_or(f64::NAN, |r| r.pvalue),
            welch: ttest_ind(&x, &y, false, Alternative::TwoSided).pvalue,
        }
    }

    /// The p-value of `convention` (`paper` or `modern`) for the sentence rules.
    pub fn mwu(&self, convention: &str) -> f64 {
        if convention == "paper" {
            self.mwu_paper
        } else {
            self.mwu_modern
        }
    }
}

/// One row of `sweep_summary.parquet`.
#[derive(Clone, Debug)]
pub struct SummaryRow {
    pub point: usize,
    pub network: Net,
    pub metric: &'static str,
    pub convention: String,
    pub stats: Summary,
    /// The per-seed values, in seed order (for the figure's dots).
    pub values: Vec<f64>,
    pub vs_default: Tests,
    pub vs_random: Tests,
    /// A pool read-out's NRMSE against the reservoir read-out's of the same task, point, network
    /// and seeds (does pooling help?); NONE for every other metric.
    pub vs_reservoir: Tests,
}

/// The reservoir metric a pool metric is compared with (`nrmse_…_pool` → `nrmse_…_reservoir`).
pub fn reservoir_counterpart(metric: &str) -> Option<&'static str> {
    let reservoir = metric.strip_suffix("_pool")?.to_string() + "_reservoir";
    METRICS.iter().find(|m| m.name == reservoir).map(|m| m.name)
}

type Group = (usize, Net, &'static str, String);

/// Summary rows in (point, network, metric order, convention) order.
pub fn summarise_points(rows: &[MetricRow], default_point: Option<usize>) -> Vec<SummaryRow> {
    let mut groups: BTreeMap<(usize, Net, usize, String), Vec<f64>> = BTreeMap::new();
    let order = |name: &str| {
        METRICS
            .iter()
            .position(|m| m.name == name)
            .unwrap_or(usize::MAX)
    };
    for r in rows {
        groups
            .entry((r.point, r.network, order(r.metric), r.convention.clone()))
            .or_default()
            .push(r.value);
    }
    let lookup = |g: &Group| groups.get(&(g.0, g.1, order(g.2), g.3.clone()));
    groups
        .iter()
        .map(|((point, network, mi, convention), values)| {
            let metric = METRICS[*mi].name;
            let vs_default = match default_point {
                Some(d) if d != *point => lookup(&(d, *network, metric, convention.clone()))
                    .map_or(Tests::NONE, |base| Tests::between(values, base)),
                _ => Tests::NONE,
            };
            let vs_random = match network {
                Net::Anisotropic => lookup(&(*point, Net::Random, metric, convention.clone()))
                    .map_or(Tests::NONE, |r| Tests::between(values, r)),
                Net::Random => Tests::NONE,
            };
            let vs_reservoir = reservoir_counterpart(metric)
                .and_then(|r| lookup(&(*point, *network, r, convention.clone())))
                .map_or(Tests::NONE, |r| Tests::between(values, r));
            SummaryRow {
                point: *point,
                network: *network,
                metric,
                convention: convention.clone(),
                stats: summarise(values),
                values: values.clone(),
                vs_default,
                vs_random,
                vs_reservoir,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(point: usize, seed: u64, network: Net, value: f64) -> MetricRow {
        MetricRow {
            point,
            seed,
            network,
            metric: "pca_nmse",
            convention: String::new(),
            value,
        }
    }

    #[test]
    fn summary_tests_points_against_the_default_and_networks_against_each_other() {
        let mut rows = Vec::new();
        for s in 0..6u64 {
            rows.push(row(0, s, Net::Anisotropic, 1.0 + s as f64 * 0.01));
            rows.push(row(1, s, Net::Anisotropic, 2.0 + s as f64 * 0.01));
            rows.push(row(0, s, Net::Random, 5.0 + s as f64 * 0.01));
            rows.push(row(1, s, Net::Random, 5.0 + s as f64 * 0.01));
        }
        let s = summarise_points(&rows, Some(0));
        assert_eq!(s.len(), 4);
        let a1 = s
            .iter()
            .find(|r| r.point == 1 && r.network == Net::Anisotropic)
            .unwrap();
        assert_eq!(a1.stats.n, 6);
        assert!((a1.stats.mean - 2.025).abs() < 1e-12);
        // Complete separation of 6 vs 6: the exact two-sided p is 2/C(12, 6) = 2/924.
        assert!((a1.vs_default.mwu_modern - 2.0 / 924.0).abs() < 1e-12);
        assert!(a1.vs_random.welch < 1e-6);
        let a0 = s
            .iter()
            .find(|r| r.point == 0 && r.network == Net::Anisotropic)
            .unwrap();
        assert!(
            a0.vs_default.welch.is_nan(),
            "the default point is not tested against itself"
        );
        let r1 = s
            .iter()
            .find(|r| r.point == 1 && r.network == Net::Random)
            .unwrap();
        assert!(r1.vs_random.mwu_paper.is_nan());
        // The same values at both points: equal means, t = 0, p = 1.
        assert!((r1.vs_default.welch - 1.0).abs() < 1e-12);
        assert!(s.iter().all(|r| r.vs_reservoir.mwu_modern.is_nan()));
    }

    #[test]
    fn pool_read_outs_are_tested_against_the_reservoir_read_out() {
        assert_eq!(
            reservoir_counterpart("nrmse_generalisation_pool"),
            Some("nrmse_generalisation_reservoir")
        );
        assert_eq!(
            reservoir_counterpart("nrmse_generalisation_reservoir"),
            None
        );
        assert_eq!(reservoir_counterpart("pca_nmse"), None);
        let mut rows = Vec::new();
        for s in 0..5u64 {
            for (metric, value) in [
                ("nrmse_generalisation_pool", 0.1 + s as f64 * 0.01),
                ("nrmse_generalisation_reservoir", 0.2 + s as f64 * 0.01),
            ] {
                rows.push(MetricRow {
                    metric,
                    ..row(0, s, Net::Anisotropic, value)
                });
            }
        }
        let s = summarise_points(&rows, None);
        let pool = s
            .iter()
            .find(|r| r.metric == "nrmse_generalisation_pool")
            .unwrap();
        // Complete separation of 5 vs 5: scipy's exact two-sided p is 2/C(10, 5) = 2/252.
        assert!((pool.vs_reservoir.mwu_modern - 2.0 / 252.0).abs() < 1e-12);
        let reservoir = s
            .iter()
            .find(|r| r.metric == "nrmse_generalisation_reservoir")
            .unwrap();
        assert!(reservoir.vs_reservoir.mwu_modern.is_nan());
    }
}
