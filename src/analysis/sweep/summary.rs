//! The sweep's metrics and their summary per point: mean, SD, 95 % CI over seeds, and the
//! comparisons of [`super::compare`] (against the default point, the random network, the
//! reservoir read-out, and the last point against the first), with q-values over the sweep.
//! Silent chains and interpolating read-outs are states, not values: they enter no mean or test
//! of a measure, and each row counts them.

use std::collections::BTreeMap;

use super::compare::{assign_q, Comparison};
use crate::config::size::DRIVE_PAIRS;
use crate::config::{ChainStage, Net};
use crate::numbers::Numbers;
use crate::stats::summary::{summarise, Summary};

/// What a metric describes, which decides what silence does to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MetricKind {
    /// A property of the network itself (its connectivity): defined whether it fires or not.
    Network,
    /// The activity of the silence rule (`crate::analysis::activity`): silence is what it shows.
    Activity,
    /// A measure of the activity (stability, read-out): left out where the chain is silent.
    Measure,
    /// A diagnostic per seed (a read-out that interpolates), summarised but never tested.
    Flag,
    /// The drive a size rule gives each neuron (`drive.parquet`, and the rounding of the rule's
    /// weights): it describes the rule, not a hypothesis, so it is summarised, defined whether the
    /// chain fires or not, and never tested (the q-values of a sweep stay those of its measures).
    Drive,
}

/// A metric of the sweep: its name, the stage that reports it and the statistic there.
pub struct Metric {
    pub name: &'static str,
    /// The chain stage whose numbers report it (for `Activity`, the spikes the sweep stage
    /// reads; for `Flag`, the read-out's `fits.parquet`).
    pub stage: ChainStage,
    pub statistic: &'static str,
    /// What the figure's axis says.
    pub label: &'static str,
    /// Plotted as log10 (p-values spanning many decades).
    pub log10: bool,
    pub kind: MetricKind,
}

const fn m(
    name: &'static str,
    stage: ChainStage,
    statistic: &'static str,
    label: &'static str,
    log10: bool,
    kind: MetricKind,
) -> Metric {
    Metric {
        name,
        stage,
        statistic,
        label,
        log10,
        kind,
    }
}

use MetricKind::{Activity, Drive, Flag, Measure, Network};

/// The metric that marks a (point, seed, network) silent (1) or active (0).
pub const SILENT: &str = "silent";

/// The columns of `drive.parquet` a sweep reports for every population pair (its stage writes
/// them as `drive_<pair>_<column>`), and what the figure's axis says of each.
pub const DRIVE_COLUMNS: [(&str, &str); 5] = [
    ("mean_draws", "draws per target"),
    ("mean_distinct_targets", "distinct targets per source"),
    ("mean_synapses", "synapses per target"),
    ("mean_summed_weight_per_target", "summed weight per target"),
    (
        "relative_to_side_60",
        "summed weight per target / side 60's",
    ),
];

/// `drive_<pair>_<column>`: the name of a drive metric (and of its statistic).
pub fn drive_metric(pair: &str, column: &str) -> String {
    format!("drive_{pair}_{column}")
}

/// The largest rounding error of a size rule's integer weights (the connectivity stage's
/// number; 0 where no rule rewrote the stated mantissas).
pub const WEIGHT_ROUNDING: &str = "weight_rounding_error_max";

/// Every metric a sweep reports: [`CORE_METRICS`], the drive of every pair, the weights'
/// rounding error.
pub static METRICS: std::sync::LazyLock<Vec<Metric>> = std::sync::LazyLock::new(|| {
    let mut v: Vec<Metric> = CORE_METRICS.into_iter().collect();
    // Every pair × column (built once: the names live as long as the program).
    for (pair, shown) in DRIVE_PAIRS {
        for (column, what) in DRIVE_COLUMNS {
            let name: &'static str = drive_metric(pair, column).leak();
            let label: &'static str = format!("{shown}: {what}").leak();
            v.push(m(name, ChainStage::Connectivity, name, label, false, Drive));
        }
    }
    v.push(m(
        WEIGHT_ROUNDING,
        ChainStage::Connectivity,
        WEIGHT_ROUNDING,
        "largest rounding error of the rule's weights",
        false,
        Drive,
    ));
    v
});

/// The metrics of the chain stages, in display order. The stability metrics are those of the E
/// neurons outside the input patch (`numbers_without_input.parquet`).
const CORE_METRICS: [Metric; 21] = [
    m(
        SILENT,
        ChainStage::Spikes,
        "silent",
        "silent (1) or active (0)",
        false,
        Activity,
    ),
    m(
        "spikes_per_neuron_trial",
        ChainStage::Spikes,
        "spikes_per_neuron_trial",
        "E spikes per neuron and trial, input patch left out",
        false,
        Activity,
    ),
    m(
        "active_fraction",
        ChainStage::Spikes,
        "active_fraction",
        "fraction of E neurons that spike, input patch left out",
        false,
        Activity,
    ),
    m(
        "mean_E_rate",
        ChainStage::Stability,
        "mean_rate",
        "mean E rate (spikes/neuron/step)",
        false,
        Measure,
    ),
    m(
        "silent_trials",
        ChainStage::Stability,
        "silent_trials",
        "silent trials (of 25)",
        false,
        Measure,
    ),
    m(
        "fano_mean",
        ChainStage::Stability,
        "fano_mean",
        "Fano factor, mean over trials",
        false,
        Measure,
    ),
    m(
        "levene_W",
        ChainStage::Stability,
        "levene_W",
        "Levene W (trial differences)",
        false,
        Measure,
    ),
    m(
        "levene_p",
        ChainStage::Stability,
        "levene_p",
        "log10 Levene p",
        true,
        Measure,
    ),
    m(
        "trialdiff_sd_t150",
        ChainStage::Stability,
        "trialdiff_sd_t150",
        "SD of trial differences, t = 150",
        false,
        Measure,
    ),
    m(
        "pca_nmse",
        ChainStage::Stability,
        "pca_norm_mse_mean_per_trial",
        "PCA nMSE of PC1 (per trial)",
        false,
        Measure,
    ),
    m(
        "pca_sigma",
        ChainStage::Stability,
        "pca_pc1_sd_mean_per_trial",
        "PCA σ-bar: SD of PC1 over trials (per trial)",
        false,
        Measure,
    ),
    // The same on one basis for all trials: free of the per-trial eigenvector signs, which
    // dominate the per-trial numbers' spread over seeds.
    m(
        "pca_nmse_common",
        ChainStage::Stability,
        "pca_norm_mse_mean_common_basis",
        "PCA nMSE of PC1 (common basis)",
        false,
        Measure,
    ),
    m(
        "pca_sigma_common",
        ChainStage::Stability,
        "pca_pc1_sd_mean_common_basis",
        "PCA σ-bar: SD of PC1 over trials (common basis)",
        false,
        Measure,
    ),
    m(
        "nrmse_representation_reservoir",
        ChainStage::Readout,
        "nrmse_mean_representation_reservoir",
        "NRMSE representation, reservoir",
        false,
        Measure,
    ),
    m(
        "nrmse_representation_pool",
        ChainStage::Readout,
        "nrmse_mean_representation_pool",
        "NRMSE representation, pool",
        false,
        Measure,
    ),
    m(
        "nrmse_generalisation_reservoir",
        ChainStage::Readout,
        "nrmse_mean_generalisation_reservoir",
        "NRMSE generalisation, reservoir",
        false,
        Measure,
    ),
    m(
        "nrmse_generalisation_pool",
        ChainStage::Readout,
        "nrmse_mean_generalisation_pool",
        "NRMSE generalisation, pool",
        false,
        Measure,
    ),
    // Representation read-outs (tested on a trial they were trained on) whose least-squares
    // design has full row rank or at least as many firing columns as rows: they reproduce the
    // training rows exactly, so their NRMSE is 0 by construction, not a property of the network.
    m(
        "interpolating_representation_reservoir",
        ChainStage::Readout,
        "",
        "representation fit interpolates, reservoir",
        false,
        Flag,
    ),
    m(
        "interpolating_representation_pool",
        ChainStage::Readout,
        "",
        "representation fit interpolates, pool",
        false,
        Flag,
    ),
    m(
        "synapses",
        ChainStage::Connectivity,
        "synapses",
        "synapses",
        false,
        Network,
    ),
    m(
        "out_degree_EE",
        ChainStage::Connectivity,
        "out_degree_mean_EE",
        "distinct E→E targets per E neuron",
        false,
        Network,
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
    let from_numbers = |m: &&Metric| matches!(m.kind, Measure | Network) && m.stage == stage;
    for m in METRICS.iter().filter(from_numbers) {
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

/// Which chain stage's numbers [`drive_values`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveSource {
    /// The `drive` stage: the `drive_<pair>_<column>` numbers.
    Drive,
    /// The `connectivity` stage: the weights' rounding error, which it reports only where a size
    /// rule rewrote the stated mantissas (they are exact otherwise: 0).
    Connectivity,
}

/// The drive metrics ([`MetricKind::Drive`]) among the numbers of a chain's `drive` or
/// `connectivity` stage, for `network`; a connectivity without a rounding error gets 0, so every
/// chain has every drive metric.
pub fn drive_values(
    numbers: &Numbers,
    source: DriveSource,
    point: usize,
    seed: u64,
    network: Net,
) -> Vec<MetricRow> {
    let mut out = Vec::new();
    for m in METRICS.iter().filter(|m| m.kind == Drive) {
        let value = numbers
            .rows
            .iter()
            .find(|r| r.statistic == m.statistic && Net::parse(&r.network) == Some(network))
            .map(|r| r.value);
        let value = match value {
            Some(v) => v,
            None if m.name == WEIGHT_ROUNDING && source == DriveSource::Connectivity => 0.0,
            None => continue,
        };
        out.push(MetricRow {
            point,
            seed,
            network,
            metric: m.name,
            convention: String::new(),
            value,
        });
    }
    out
}

/// The activity metrics of one chain ([`MetricKind::Activity`]), by the silence rule's floor.
pub fn activity_values(
    activity: &crate::analysis::activity::Activity,
    floor: f64,
    point: usize,
    seed: u64,
    network: Net,
) -> Vec<MetricRow> {
    let row = |metric, value| MetricRow {
        point,
        seed,
        network,
        metric,
        convention: String::new(),
        value,
    };
    vec![
        row(SILENT, f64::from(u8::from(activity.is_silent(floor)))),
        row("spikes_per_neuron_trial", activity.spikes_per_neuron_trial),
        row("active_fraction", activity.active_fraction),
    ]
}

/// One least-squares fit of a read-out stage (`fits.parquet`): task, read-out, train rows, rank
/// and the design's columns that are not all zero (silent neurons dropped; the intercept counts).
pub struct LstsqFit<'a> {
    pub task: &'a str,
    pub readout: &'a str,
    pub rows: usize,
    pub rank: usize,
    pub firing_columns: usize,
}

impl LstsqFit<'_> {
    /// Whether least squares reproduces the training rows: full row rank, or a wide design (at
    /// least as many firing columns as rows), where it fits every distinct row exactly — rows
    /// repeated across trials (a bin where nothing fires) lower the rank below the row count
    /// without changing that.
    pub fn interpolates(&self) -> bool {
        self.rows > 0 && (self.rank >= self.rows || self.firing_columns >= self.rows)
    }
}

/// The interpolation flags ([`MetricKind::Flag`]) of one chain's read-out fits: 1 where the
/// fit interpolates ([`LstsqFit::interpolates`]).
pub fn interpolation_values(
    fits: &[LstsqFit<'_>],
    point: usize,
    seed: u64,
    network: Net,
) -> Vec<MetricRow> {
    METRICS
        .iter()
        .filter(|m| m.kind == Flag)
        .filter_map(|m| {
            let f = fits
                .iter()
                .find(|f| m.name == format!("interpolating_{}_{}", f.task, f.readout).as_str())?;
            Some(MetricRow {
                point,
                seed,
                network,
                metric: m.name,
                convention: String::new(),
                value: f64::from(u8::from(f.interpolates())),
            })
        })
        .collect()
}

/// The flag that says whether a read-out metric's fit interpolates (`nrmse_T_R` →
/// `interpolating_T_R`).
pub fn interpolation_flag(metric: &str) -> Option<&'static str> {
    let flag = format!("interpolating_{}", metric.strip_prefix("nrmse_")?);
    METRICS.iter().find(|m| m.name == flag).map(|m| m.name)
}

/// One row of `sweep_summary.parquet`: a metric of one network at one point over seeds, and its
/// comparisons (`None` where a comparison does not apply).
#[derive(Clone, Debug)]
pub struct SummaryRow {
    pub point: usize,
    pub network: Net,
    pub metric: &'static str,
    pub convention: String,
    /// Over the seeds whose value enters the study (silent chains and interpolating fits left
    /// out of a measure).
    pub stats: Summary,
    /// The seeds of this point and network, in order, and their values (NaN where left out).
    pub seeds: Vec<u64>,
    pub values: Vec<f64>,
    /// Seeds whose chain is silent, and (read-out metrics) whose fit interpolates.
    pub silent_seeds: usize,
    pub interpolating_seeds: usize,
    /// Against the default point (paired by seed).
    pub vs_default: Option<Comparison>,
    /// The anisotropic network against the random one at the same point (unpaired).
    pub vs_random: Option<Comparison>,
    /// A pool read-out's NRMSE against the reservoir read-out's of the same task, point,
    /// network and seed (paired): does pooling help?
    pub vs_reservoir: Option<Comparison>,
    /// On the last point's row: the last point against the first (paired by seed).
    pub trend: Option<Comparison>,
}

/// The comparison families of a summary row, in column order.
pub const FAMILIES: [&str; 4] = ["vs_default", "vs_random", "vs_reservoir", "trend"];

impl SummaryRow {
    /// The comparison of a family of [`FAMILIES`].
    pub fn family(&self, name: &str) -> Option<&Comparison> {
        match name {
            "vs_default" => self.vs_default.as_ref(),
            "vs_random" => self.vs_random.as_ref(),
            "vs_reservoir" => self.vs_reservoir.as_ref(),
            "trend" => self.trend.as_ref(),
            _ => None,
        }
    }

    fn families_mut(&mut self) -> impl Iterator<Item = &mut Comparison> {
        [
            self.vs_default.as_mut(),
            self.vs_random.as_mut(),
            self.vs_reservoir.as_mut(),
            self.trend.as_mut(),
        ]
        .into_iter()
        .flatten()
    }

    /// The value of `seed`, if this row has it.
    fn value_of(&self, seed: u64) -> f64 {
        self.seeds
            .iter()
            .position(|&s| s == seed)
            .map_or(f64::NAN, |i| self.values[i])
    }
}

/// The reservoir metric a pool metric is compared with (`nrmse_…_pool` → `nrmse_…_reservoir`).
pub fn reservoir_counterpart(metric: &str) -> Option<&'static str> {
    let reservoir = metric.strip_suffix("_pool")?.to_string() + "_reservoir";
    METRICS.iter().find(|m| m.name == reservoir).map(|m| m.name)
}

/// The values a comparison sees: p-value metrics (spanning decades) on log10.
fn compared(metric_name: &str, v: f64) -> f64 {
    if metric(metric_name).is_some_and(|m| m.log10) {
        v.log10()
    } else {
        v
    }
}

/// Pairs of two rows' values by seed (the seeds of `a`), as compared.
fn pairs(a: &SummaryRow, b: &SummaryRow) -> Vec<(f64, f64)> {
    a.seeds
        .iter()
        .zip(&a.values)
        .map(|(&s, &v)| (compared(a.metric, v), compared(b.metric, b.value_of(s))))
        .collect()
}

/// A row's values, as compared.
fn compared_values(r: &SummaryRow) -> Vec<f64> {
    r.values.iter().map(|&v| compared(r.metric, v)).collect()
}

/// Summary rows in (point, network, metric order, convention) order, with every comparison and
/// the q-values over all of them (one family per sweep).
pub fn summarise_points(rows: &[MetricRow], default_point: Option<usize>) -> Vec<SummaryRow> {
    let order = |name: &str| {
        METRICS
            .iter()
            .position(|m| m.name == name)
            .unwrap_or(usize::MAX)
    };
    // Which chains are silent, and which fits interpolate.
    let flagged = |metric: &str| -> BTreeMap<(usize, u64, Net), bool> {
        rows.iter()
            .filter(|r| r.metric == metric)
            .map(|r| ((r.point, r.seed, r.network), r.value == 1.0))
            .collect()
    };
    let silent = flagged(SILENT);
    let interpolating: BTreeMap<&str, BTreeMap<(usize, u64, Net), bool>> = METRICS
        .iter()
        .filter(|m| m.kind == Flag)
        .map(|m| (m.name, flagged(m.name)))
        .collect();
    type Key = (usize, Net, usize, String);
    let mut groups: BTreeMap<Key, Vec<(u64, f64, bool, bool)>> = BTreeMap::new();
    for r in rows {
        let Some(m) = metric(r.metric) else { continue };
        let chain = (r.point, r.seed, r.network);
        let is_silent = silent.get(&chain).copied().unwrap_or(false);
        let interpolates = interpolation_flag(r.metric)
            .and_then(|f| interpolating[f].get(&chain).copied())
            .unwrap_or(false);
        let left_out = m.kind == Measure && (is_silent || interpolates);
        groups
            .entry((r.point, r.network, order(r.metric), r.convention.clone()))
            .or_default()
            .push((
                r.seed,
                if left_out { f64::NAN } else { r.value },
                is_silent,
                interpolates,
            ));
    }
    let mut out: Vec<SummaryRow> = groups
        .iter()
        .map(|((point, network, mi, convention), v)| {
            let mut v = v.clone();
            v.sort_by_key(|x| x.0);
            let values: Vec<f64> = v.iter().map(|x| x.1).collect();
            SummaryRow {
                point: *point,
                network: *network,
                metric: METRICS[*mi].name,
                convention: convention.clone(),
                stats: summarise(&values),
                seeds: v.iter().map(|x| x.0).collect(),
                values,
                silent_seeds: v.iter().filter(|x| x.2).count(),
                interpolating_seeds: v.iter().filter(|x| x.3).count(),
                vs_default: None,
                vs_random: None,
                vs_reservoir: None,
                trend: None,
            }
        })
        .collect();
    let index: BTreeMap<Key, usize> = out
        .iter()
        .enumerate()
        .map(|(i, r)| {
            (
                (r.point, r.network, order(r.metric), r.convention.clone()),
                i,
            )
        })
        .collect();
    let find = |point: usize, net: Net, metric: &str, conv: &str| {
        index
            .get(&(point, net, order(metric), conv.to_string()))
            .copied()
    };
    let (first, last) = (
        out.iter().map(|r| r.point).min(),
        out.iter().map(|r| r.point).max(),
    );
    for i in 0..out.len() {
        let r = &out[i];
        if metric(r.metric).is_some_and(|m| matches!(m.kind, Flag | Drive)) {
            continue;
        }
        let (point, net, name, conv) = (r.point, r.network, r.metric, r.convention.as_str());
        let vs_default = match default_point {
            Some(d) if d != point => {
                find(d, net, name, conv).map(|j| Comparison::paired(&pairs(r, &out[j])))
            }
            _ => None,
        };
        let vs_random = match net {
            Net::Anisotropic => find(point, Net::Random, name, conv)
                .map(|j| Comparison::unpaired(&compared_values(r), &compared_values(&out[j]))),
            Net::Random => None,
        };
        let vs_reservoir = reservoir_counterpart(name)
            .and_then(|c| find(point, net, c, conv))
            .map(|j| Comparison::paired(&pairs(r, &out[j])));
        let trend = match (first, last) {
            (Some(f), Some(l)) if l == point && f != l => {
                find(f, net, name, conv).map(|j| Comparison::paired(&pairs(r, &out[j])))
            }
            _ => None,
        };
        let r = &mut out[i];
        r.vs_default = vs_default;
        r.vs_random = vs_random;
        r.vs_reservoir = vs_reservoir;
        r.trend = trend;
    }
    let mut all: Vec<&mut Comparison> = out.iter_mut().flat_map(|r| r.families_mut()).collect();
    assign_q(&mut all);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::sweep::compare::{Test, Verdict};

    fn row(point: usize, seed: u64, network: Net, metric: &'static str, value: f64) -> MetricRow {
        MetricRow {
            point,
            seed,
            network,
            metric,
            convention: String::new(),
            value,
        }
    }

    fn find<'a>(s: &'a [SummaryRow], point: usize, net: Net, metric: &str) -> &'a SummaryRow {
        s.iter()
            .find(|r| r.point == point && r.network == net && r.metric == metric)
            .unwrap()
    }

    #[test]
    fn points_are_paired_by_seed_and_networks_are_not() {
        let mut rows = Vec::new();
        for s in 0..6u64 {
            let noise = [0.3, -0.2, 0.1, 0.0, -0.1, 0.25][s as usize];
            rows.push(row(0, s, Net::Anisotropic, "pca_nmse", 1.0 + noise));
            // Every seed 0.01 above its own value at point 0: a paired test finds it at once,
            // though the spread over seeds hides it from an unpaired one.
            rows.push(row(
                1,
                s,
                Net::Anisotropic,
                "pca_nmse",
                1.01 + noise + s as f64 * 1e-3,
            ));
            rows.push(row(0, s, Net::Random, "pca_nmse", 5.0 + s as f64 * 0.01));
            rows.push(row(1, s, Net::Random, "pca_nmse", 5.0 + s as f64 * 0.01));
        }
        let s = summarise_points(&rows, Some(0));
        assert_eq!(s.len(), 4);
        let a1 = find(&s, 1, Net::Anisotropic, "pca_nmse");
        assert_eq!(a1.stats.n, 6);
        let d = a1.vs_default.unwrap();
        assert_eq!((d.test, d.n), (Test::Wilcoxon, 6));
        // Six positive differences, all distinct: the exact two-sided p is 2/2^6.
        assert!((d.p - 2.0 / 64.0).abs() < 1e-15);
        assert!(d.effect > 0.01 && d.effect < 0.02);
        // The same pair is the trend (point 1 is the last, point 0 the first).
        assert_eq!(a1.trend.unwrap().p, d.p);
        let r = a1.vs_random.unwrap();
        assert_eq!((r.test, r.n, r.n_other), (Test::MannWhitney, 6, 6));
        // Complete separation of 6 vs 6: 2/C(12, 6).
        assert!((r.p - 2.0 / 924.0).abs() < 1e-15);
        assert!(r.effect < -3.0);
        let a0 = find(&s, 0, Net::Anisotropic, "pca_nmse");
        assert!(
            a0.vs_default.is_none(),
            "the default point is not tested against itself"
        );
        assert!(a0.trend.is_none(), "only the last point carries the trend");
        let r1 = find(&s, 1, Net::Random, "pca_nmse");
        assert!(r1.vs_random.is_none());
        // The same values at both points: no difference.
        assert_eq!(r1.vs_default.unwrap().p, 1.0);
        assert!(s.iter().all(|r| r.vs_reservoir.is_none()));
        // q over the family of 6 tested comparisons (2 vs_default, 2 vs_random, 2 trends).
        let ps: Vec<f64> = s
            .iter()
            .flat_map(|r| FAMILIES.iter().filter_map(|f| r.family(f)).map(|c| c.p))
            .collect();
        assert_eq!(ps.len(), 6);
        // The random network's two identical points are no test: outside the family, q = 1.
        let ps: Vec<f64> = s
            .iter()
            .flat_map(|r| FAMILIES.iter().filter_map(|f| r.family(f)))
            .map(|c| if c.identical { f64::NAN } else { c.p })
            .collect();
        let q: Vec<f64> = crate::stats::fdr::benjamini_hochberg(&ps)
            .into_iter()
            .map(|q| if q.is_nan() { 1.0 } else { q })
            .collect();
        let qs: Vec<f64> = s
            .iter()
            .flat_map(|r| FAMILIES.iter().filter_map(|f| r.family(f)).map(|c| c.q))
            .collect();
        assert_eq!(q, qs);
    }

    #[test]
    fn silent_chains_and_interpolating_fits_enter_no_measure() {
        let mut rows = Vec::new();
        for s in 0..4u64 {
            // The random network is silent at point 1 in every seed, at point 0 in seed 0.
            for (point, silent) in [(0, s == 0), (1, true)] {
                rows.push(row(
                    point,
                    s,
                    Net::Random,
                    SILENT,
                    f64::from(u8::from(silent)),
                ));
                rows.push(row(
                    point,
                    s,
                    Net::Random,
                    "fano_mean",
                    0.5 + s as f64 * 0.01,
                ));
                rows.push(row(point, s, Net::Random, "synapses", 100.0));
            }
            rows.push(row(0, s, Net::Anisotropic, SILENT, 0.0));
            rows.push(row(0, s, Net::Anisotropic, "fano_mean", 0.9));
            // The anisotropic representation fit interpolates in seeds 2 and 3.
            rows.push(row(
                0,
                s,
                Net::Anisotropic,
                "nrmse_representation_reservoir",
                1e-14,
            ));
            rows.push(row(
                0,
                s,
                Net::Anisotropic,
                "interpolating_representation_reservoir",
                f64::from(u8::from(s >= 2)),
            ));
        }
        let s = summarise_points(&rows, Some(0));
        let r0 = find(&s, 0, Net::Random, "fano_mean");
        assert_eq!((r0.stats.n, r0.silent_seeds), (3, 1));
        assert!(r0.values[0].is_nan());
        let r1 = find(&s, 1, Net::Random, "fano_mean");
        assert_eq!((r1.stats.n, r1.silent_seeds), (0, 4));
        assert_eq!(r1.vs_default.unwrap().verdict(), Verdict::NoData);
        // Connectivity is the network's, silent or not; silence itself is compared.
        assert_eq!(find(&s, 1, Net::Random, "synapses").stats.n, 4);
        let silence = find(&s, 1, Net::Random, SILENT);
        assert_eq!((silence.stats.n, silence.stats.mean), (4, 1.0));
        assert!(silence.vs_default.unwrap().tested());
        let res = find(&s, 0, Net::Anisotropic, "nrmse_representation_reservoir");
        assert_eq!((res.stats.n, res.interpolating_seeds), (2, 2));
        let flag = find(
            &s,
            0,
            Net::Anisotropic,
            "interpolating_representation_reservoir",
        );
        assert!(flag.vs_random.is_none() && flag.trend.is_none());
    }

    #[test]
    fn pool_read_outs_are_tested_against_the_reservoir_read_out_of_the_same_seed() {
        assert_eq!(
            reservoir_counterpart("nrmse_generalisation_pool"),
            Some("nrmse_generalisation_reservoir")
        );
        assert_eq!(
            reservoir_counterpart("nrmse_generalisation_reservoir"),
            None
        );
        assert_eq!(reservoir_counterpart("pca_nmse"), None);
        assert_eq!(
            interpolation_flag("nrmse_representation_pool"),
            Some("interpolating_representation_pool")
        );
        assert_eq!(interpolation_flag("nrmse_generalisation_reservoir"), None);
        let mut rows = Vec::new();
        for s in 0..5u64 {
            rows.push(row(
                0,
                s,
                Net::Anisotropic,
                "nrmse_generalisation_pool",
                0.1 + s as f64 * 0.01,
            ));
            rows.push(row(
                0,
                s,
                Net::Anisotropic,
                "nrmse_generalisation_reservoir",
                0.2 + s as f64 * 0.011,
            ));
        }
        let s = summarise_points(&rows, None);
        let pool = find(&s, 0, Net::Anisotropic, "nrmse_generalisation_pool");
        let c = pool.vs_reservoir.unwrap();
        // Five negative paired differences: 2/2^5 = 0.0625, the smallest p five pairs can give,
        // so five seeds cannot decide at 0.05.
        assert_eq!(c.test, Test::Wilcoxon);
        assert!((c.p - 2.0 / 32.0).abs() < 1e-15);
        assert_eq!(c.verdict(), Verdict::CannotDecide);
        let reservoir = find(&s, 0, Net::Anisotropic, "nrmse_generalisation_reservoir");
        assert!(reservoir.vs_reservoir.is_none());
    }

    #[test]
    fn interpolation_flags_say_where_least_squares_reproduces_the_rows() {
        let fit = |readout, rank, firing_columns| LstsqFit {
            task: "representation",
            readout,
            rows: 5000,
            rank,
            firing_columns,
        };
        let fits = [fit("reservoir", 5000, 9000), fit("pool", 73, 73)];
        let v = interpolation_values(&fits, 2, 7, Net::Random);
        assert_eq!(v.len(), 2);
        assert_eq!(
            (v[0].metric, v[0].value),
            ("interpolating_representation_reservoir", 1.0)
        );
        assert_eq!(
            (v[1].metric, v[1].value),
            ("interpolating_representation_pool", 0.0)
        );
        // Wide, but repeated rows keep the rank below the rows: it still interpolates.
        assert!(fit("reservoir", 4709, 9055).interpolates());
        // The paper's shape: fewer firing columns than rows.
        assert!(!fit("reservoir", 2762, 2763).interpolates());
    }

    #[test]
    fn the_drive_is_summarised_but_never_tested_and_leaves_the_q_values_alone() {
        let mut rows = Vec::new();
        for seed in 0..6u64 {
            for (point, shift) in [(0, 0.0), (1, 0.05)] {
                let noise = seed as f64 * 1e-3;
                rows.push(row(
                    point,
                    seed,
                    Net::Anisotropic,
                    "pca_nmse",
                    1.0 + shift + noise,
                ));
                rows.push(row(point, seed, Net::Random, "pca_nmse", 2.0 + noise));
            }
        }
        let without = summarise_points(&rows, Some(0));
        // The drive differs between points and networks in every seed: a test would find it.
        for seed in 0..6u64 {
            for point in [0, 1] {
                for (net, base) in [(Net::Anisotropic, 1.0), (Net::Random, 3.0)] {
                    let v = base + point as f64 + seed as f64 * 1e-3;
                    rows.push(row(point, seed, net, "drive_EE_relative_to_side_60", v));
                    rows.push(row(point, seed, net, WEIGHT_ROUNDING, 0.0));
                }
            }
        }
        let with = summarise_points(&rows, Some(0));
        let drive = find(&with, 1, Net::Anisotropic, "drive_EE_relative_to_side_60");
        assert_eq!(drive.stats.n, 6);
        assert!((drive.stats.mean - (2.0 + 2.5e-3)).abs() < 1e-12);
        for r in with
            .iter()
            .filter(|r| metric(r.metric).unwrap().kind == Drive)
        {
            assert!(
                r.vs_default.is_none() && r.vs_random.is_none() && r.trend.is_none(),
                "{} is tested",
                r.metric
            );
        }
        // The other metrics' comparisons, q-values included, are those without the drive.
        for r in &without {
            let w = find(&with, r.point, r.network, r.metric);
            for family in FAMILIES {
                assert_eq!(
                    r.family(family).map(|c| (c.p, c.q)),
                    w.family(family).map(|c| (c.p, c.q)),
                    "{} {family}",
                    r.metric
                );
            }
        }
    }

    #[test]
    fn every_drive_column_of_every_pair_is_a_metric_read_from_the_drive_numbers() {
        let mut numbers = Numbers::new();
        for (pair, _) in DRIVE_PAIRS {
            for column in [
                "mean_draws",
                "mean_distinct_targets",
                "mean_synapses",
                "mean_summed_weight_per_target",
                "relative_to_side_60",
            ] {
                numbers.push(
                    &format!("drive_{pair}_{column}"),
                    Some(Net::Random),
                    "",
                    2.0,
                );
                assert_eq!(
                    metric(&format!("drive_{pair}_{column}")).map(|m| m.kind),
                    Some(Drive)
                );
            }
        }
        let v = drive_values(&numbers, DriveSource::Drive, 1, 9, Net::Random);
        assert_eq!(v.len(), 25);
        assert!(v
            .iter()
            .all(|r| r.value == 2.0 && r.point == 1 && r.seed == 9));
        // Not this network's numbers: nothing.
        assert!(drive_values(&numbers, DriveSource::Drive, 1, 9, Net::Anisotropic).is_empty());
        // A connectivity without a rule's rounding error reports the stated mantissas' (0).
        let mut connectivity = Numbers::new();
        connectivity.push("synapses", Some(Net::Random), "", 100.0);
        let v = drive_values(&connectivity, DriveSource::Connectivity, 0, 0, Net::Random);
        assert_eq!(
            (v.len(), v[0].metric, v[0].value),
            (1, WEIGHT_ROUNDING, 0.0)
        );
        // The drive stage's numbers never stand in for it.
        assert!(drive_values(&connectivity, DriveSource::Drive, 0, 0, Net::Random).is_empty());
        connectivity.push(WEIGHT_ROUNDING, Some(Net::Random), "", 0.0125);
        let v = drive_values(&connectivity, DriveSource::Connectivity, 0, 0, Net::Random);
        assert_eq!((v.len(), v[0].value), (1, 0.0125));
    }
}
