//! Summaries of the runs, the Fig. 3B KS test and the input analysis, as `numbers.parquet` rows.
//!
//! Every statistic has network "" (the comparison uses the anisotropic network only). `<case>` is
//! `locations` or `networks`; `<sim>` is `loihi`, `nest` (the authors' binning) or
//! `nest_fixed_origin` (our fixed-origin binning, offered for comparison):
//!
//! | statistic | convention | meaning |
//! |---|---|---|
//! | `rate_mean_<case>_<sim>`, `rate_sd_…`, `rate_min_…`, `rate_max_…` | "" | per run the mean over E neurons and steps `rate_start_step`.. of the series, then mean / SD (ddof 0, numpy's default) / min / max over the runs |
//! | `fano_mean_<case>_<sim>`, `fano_sd_…` | "" | per run `utils.fano` over all steps, then mean / SD (ddof 0) |
//! | `runs_active_<case>_<sim>` | "" | runs with any spike in steps `rate_start_step`.. (the activity outlived the input) |
//! | `ks_D`, `ks_p` | paper, modern | KS of the normalised group rates of run `ks_run` of the networks case, Loihi vs NEST (authors' binning): paper = scipy < 1.3 asymptotic with Stephens' correction (unrounded D), modern = scipy's exact p (D on the lattice) |
//! | `ks_D_fixed_origin`, `ks_p_fixed_origin` | paper, modern | the same with the fixed-origin NEST binning |
//! | `nest_bins_min`, `nest_bins_max` | "" | bins of the authors' NEST series over all runs (capped at `loihi_steps`) |
//! | `nest_origin_ms_min`, `nest_origin_ms_max` | "" | start of that series = floor(first NEST spike) |
//! | `nest_input_peak_mV_paper_input` | "" | peak depolarisation of a resting neuron for the paper's input (500 spikes × 1 pA, `input_sdev_ms`), expected train |
//! | `nest_input_peak_mV_configured_input` | "" | the same for `input_spikes` × `input_weight_pA` |
//! | `nest_threshold_gap_mV` | "" | V_th − E_L, what the peak must reach |
//! | `nest_min_firing_weight_pA` | "" | smallest weight per packet spike (`input_spikes` spikes) at which a resting neuron fires, bisection to 1e-6 relative |
//! | `nest_input_weight_pA` | "" | the configured `input_weight_pA` |

use anyhow::Result;
use rayon::prelude::*;

use super::binning::BinnedSeries;
use super::groups::{group_means, normalised};
use super::runs::{nest_params, pulse_packet, Case, RunOutput, RunPlan};
use crate::config::Config;
use crate::numbers::Numbers;
use crate::sim::nest::{min_firing_weight_pa, packet_response, PacketRealisation, PulsePacket};
use crate::stats::ks::{ks_2samp, ks_2samp_legacy, KsMethod};
use crate::stats::summary::mean_population_sd;
use crate::stats::Alternative;

/// The paper's stated input (docs/nest.md §5): 500 spikes of 1 pA per input neuron.
pub const PAPER_INPUT_SPIKES: u32 = 500;
pub const PAPER_INPUT_WEIGHT_PA: f64 = 1.0;

/// The three series of a run: (simulator, binning, series); `simulator_label` names them in numbers.
pub fn series(out: &RunOutput) -> [(&'static str, &'static str, &BinnedSeries); 3] {
    [
        ("loihi", "step", &out.loihi),
        ("nest", "authors", &out.nest_authors),
        ("nest", "fixed_origin", &out.nest_fixed_origin),
    ]
}

pub fn simulator_label(simulator: &str, binning: &str) -> String {
    match binning {
        "fixed_origin" => format!("{simulator}_fixed_origin"),
        _ => simulator.to_string(),
    }
}

/// Statistics of one series of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesStats {
    pub case: Case,
    pub run: u32,
    pub simulator: &'static str,
    pub binning: &'static str,
    pub bins: usize,
    pub origin_ms: f64,
    pub mean_rate: f64,
    pub fano: f64,
    pub marks: usize,
}

/// The KS comparison of one NEST binning.
#[derive(Clone, Debug, PartialEq)]
pub struct KsRow {
    pub binning: &'static str,
    pub convention: &'static str,
    pub method: &'static str,
    pub statistic: f64,
    pub pvalue: f64,
    pub n_groups: usize,
}

/// Group rates of the KS run: (simulator, binning, mean rate per group, normalised shares).
pub type GroupRates = Vec<(&'static str, &'static str, Vec<f64>, Vec<f64>)>;

pub struct Summary {
    pub per_series: Vec<SeriesStats>,
    pub groups: GroupRates,
    pub ks: Vec<KsRow>,
    pub groups_per_side: usize,
    pub numbers: Numbers,
}

pub fn summarise(
    cfg: &Config,
    n_exc: usize,
    side: usize,
    results: &[(RunPlan, RunOutput)],
) -> Result<Summary> {
    let n = &cfg.nest;
    let start = n.rate_start_step as usize;
    // Per run in parallel (each series on its own), collected in plan order.
    let per_series: Vec<SeriesStats> = results
        .par_iter()
        .flat_map_iter(|(p, out)| {
            series(out).map(|(simulator, binning, s)| SeriesStats {
                case: p.case,
                run: p.run,
                simulator,
                binning,
                bins: s.n_bins,
                origin_ms: s.origin_ms,
                mean_rate: s.mean_rate(n_exc, start),
                fano: s.fano(n_exc),
                marks: s.marks.len(),
            })
        })
        .collect();
    let mut numbers = Numbers::new();
    for case in Case::ALL {
        for (simulator, binning) in [
            ("loihi", "step"),
            ("nest", "authors"),
            ("nest", "fixed_origin"),
        ] {
            let rows: Vec<&SeriesStats> = per_series
                .iter()
                .filter(|s| s.case == case && s.simulator == simulator && s.binning == binning)
                .collect();
            let rates: Vec<f64> = rows.iter().map(|s| s.mean_rate).collect();
            let fanos: Vec<f64> = rows.iter().map(|s| s.fano).collect();
            let name = |what: &str| {
                format!(
                    "{what}_{}_{}",
                    case.as_str(),
                    simulator_label(simulator, binning)
                )
            };
            let (m, sd) = mean_population_sd(&rates);
            numbers.push(&name("rate_mean"), None, "", m);
            numbers.push(&name("rate_sd"), None, "", sd);
            numbers.push(
                &name("rate_min"),
                None,
                "",
                rates.iter().copied().fold(f64::INFINITY, f64::min),
            );
            numbers.push(
                &name("rate_max"),
                None,
                "",
                rates.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            );
            let (m, sd) = mean_population_sd(&fanos);
            numbers.push(&name("fano_mean"), None, "", m);
            numbers.push(&name("fano_sd"), None, "", sd);
            numbers.push(
                &name("runs_active"),
                None,
                "",
                rates.iter().filter(|&&r| r > 0.0).count() as f64,
            );
        }
    }

    // Fig. 3B: per-neuron mean over all steps, group means, shares; Loihi vs each NEST binning.
    let (_, ks_out) = results
        .iter()
        .find(|(p, _)| p.case == Case::Networks && p.run == n.ks_run)
        .ok_or_else(|| anyhow::anyhow!("internal: no networks run {}", n.ks_run))?;
    let g = n.group_grid_units as usize;
    let mut groups: GroupRates = Vec::new();
    for (simulator, binning, s) in series(ks_out) {
        let means = group_means(&s.neuron_rates(n_exc), side, g)?;
        let shares = normalised(&means);
        groups.push((simulator, binning, means, shares));
    }
    let mut ks = Vec::new();
    for nest_binning in ["authors", "fixed_origin"] {
        let loihi = &groups[0].3;
        let nest = &groups
            .iter()
            .find(|x| x.1 == nest_binning)
            .expect("series() has both binnings")
            .3;
        let (legacy, modern) = if loihi.iter().chain(nest).any(|v| v.is_nan()) {
            ((f64::NAN, f64::NAN), (f64::NAN, f64::NAN, KsMethod::Exact))
        } else {
            let l = ks_2samp_legacy(loihi, nest)?;
            let m = ks_2samp(loihi, nest, Alternative::TwoSided, KsMethod::Exact)?;
            (
                (l.statistic, l.pvalue),
                (m.statistic, m.pvalue, m.method_used),
            )
        };
        let suffix = if nest_binning == "authors" {
            ""
        } else {
            "_fixed_origin"
        };
        numbers.push(&format!("ks_D{suffix}"), None, "paper", legacy.0);
        numbers.push(&format!("ks_p{suffix}"), None, "paper", legacy.1);
        numbers.push(&format!("ks_D{suffix}"), None, "modern", modern.0);
        numbers.push(&format!("ks_p{suffix}"), None, "modern", modern.1);
        let n_groups = loihi.len();
        ks.push(KsRow {
            binning: nest_binning,
            convention: "paper",
            method: "asymptotic_stephens",
            statistic: legacy.0,
            pvalue: legacy.1,
            n_groups,
        });
        let method = if modern.2 == KsMethod::Exact {
            "exact"
        } else {
            "asymptotic"
        };
        ks.push(KsRow {
            binning: nest_binning,
            convention: "modern",
            method,
            statistic: modern.0,
            pvalue: modern.1,
            n_groups,
        });
    }

    let authors: Vec<&SeriesStats> = per_series
        .iter()
        .filter(|s| s.binning == "authors")
        .collect();
    let bins: Vec<f64> = authors.iter().map(|s| s.bins as f64).collect();
    let origins: Vec<f64> = authors.iter().map(|s| s.origin_ms).collect();
    numbers.push(
        "nest_bins_min",
        None,
        "",
        bins.iter().copied().fold(f64::INFINITY, f64::min),
    );
    numbers.push(
        "nest_bins_max",
        None,
        "",
        bins.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    numbers.push(
        "nest_origin_ms_min",
        None,
        "",
        origins.iter().copied().fold(f64::INFINITY, f64::min),
    );
    numbers.push(
        "nest_origin_ms_max",
        None,
        "",
        origins.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    input_numbers(cfg, &mut numbers)?;
    Ok(Summary {
        per_series,
        groups,
        ks,
        groups_per_side: side / g,
        numbers,
    })
}

/// docs/nest.md §5: how strong must the packet be for a resting neuron to fire?
fn input_numbers(cfg: &Config, numbers: &mut Numbers) -> Result<()> {
    let n = &cfg.nest;
    let params = nest_params(cfg);
    let paper = PulsePacket::single(PAPER_INPUT_SPIKES, n.input_sdev_ms, n.input_time_ms);
    let expected = PacketRealisation::Expected;
    let peak = |packet: &PulsePacket, w: f64| -> Result<f64> {
        Ok(
            packet_response(&params, packet, w, n.delay_ms, n.dt_ms, expected)?
                .peak_depolarisation_mv,
        )
    };
    numbers.push(
        "nest_input_peak_mV_paper_input",
        None,
        "",
        peak(&paper, PAPER_INPUT_WEIGHT_PA)?,
    );
    numbers.push(
        "nest_input_peak_mV_configured_input",
        None,
        "",
        peak(&pulse_packet(cfg), n.input_weight_pA)?,
    );
    numbers.push("nest_threshold_gap_mV", None, "", n.V_th_mV - n.E_L_mV);
    numbers.push(
        "nest_min_firing_weight_pA",
        None,
        "",
        min_firing_weight_pa(
            &params,
            &pulse_packet(cfg),
            n.delay_ms,
            n.dt_ms,
            expected,
            1e-6,
        )?,
    );
    numbers.push("nest_input_weight_pA", None, "", n.input_weight_pA);
    Ok(())
}
