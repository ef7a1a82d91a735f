//! The drive of a sweep's networks (docs/model.md, "Network size"): the part of its SWEEPS.md
//! section that says what each target neuron receives at every point (the `drive_*` metrics,
//! mean over seeds), and, where a network is silent, the drive it is silent at.

use std::fmt::Write;

use super::sentences::sig;
use super::summary::{drive_metric as metric, SummaryRow, SILENT, WEIGHT_ROUNDING};
use crate::config::size::DRIVE_PAIRS;
use crate::config::{Net, Sweep};

/// The mean over seeds of one metric of one network at one point (NaN where the sweep has none).
fn mean(summary: &[SummaryRow], point: usize, net: Net, metric: &str) -> f64 {
    summary
        .iter()
        .find(|r| r.point == point && r.network == net && r.metric == metric)
        .map_or(f64::NAN, |r| r.stats.mean)
}

/// `×0.461`: a drive relative to side 60's.
fn times(v: f64) -> String {
    format!("×{}", sig(v))
}

/// The networks of the sweep that have drive rows.
fn networks(summary: &[SummaryRow]) -> Vec<Net> {
    Net::ALL
        .into_iter()
        .filter(|&n| {
            summary
                .iter()
                .any(|r| r.network == n && r.metric == metric("EE", "relative_to_side_60"))
        })
        .collect()
}

/// The drive table and its sentences, appended to the sweep's section; empty when the sweep has
/// no drive rows.
pub fn drive_section(sweep: &Sweep, summary: &[SummaryRow]) -> String {
    let nets = networks(summary);
    if nets.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "\nThe drive (stage `drive` of every chain, `drive.parquet`; mean over seeds): each \
         target's summed input in engine units (mantissa × 2^(6 + weight exponent)) and, in \
         brackets, relative to the same seed's network at side 60 under the paper's rule; the \
         synapses per target; the largest rounding error of the rule's integer weights. Every \
         drive metric of every chain is in `sweep.parquet` (`drive_<pair>_<column>`); none is \
         tested.\n\n",
    );
    let header: Vec<String> = sweep
        .points
        .iter()
        .map(|p| format!("p{}: {}", p.index, sweep.point_label(p.index)))
        .collect();
    let _ = writeln!(out, "| drive | network | {} |", header.join(" | "));
    let _ = writeln!(out, "|---|---|{}", "---|".repeat(header.len()));
    for &net in &nets {
        let row = |label: String, cell: &dyn Fn(usize) -> String| {
            let cells: Vec<String> = sweep.points.iter().map(|p| cell(p.index)).collect();
            format!("| {label} | {} | {} |\n", net.as_str(), cells.join(" | "))
        };
        for (pair, shown) in DRIVE_PAIRS {
            out.push_str(&row(format!("{shown} summed input per target"), &|p| {
                let abs = mean(
                    summary,
                    p,
                    net,
                    &metric(pair, "mean_summed_weight_per_target"),
                );
                let rel = mean(summary, p, net, &metric(pair, "relative_to_side_60"));
                format!("{} ({})", sig(abs), times(rel))
            }));
            out.push_str(&row(format!("{shown} synapses per target"), &|p| {
                sig(mean(summary, p, net, &metric(pair, "mean_synapses")))
            }));
        }
        out.push_str(&row("weights' largest rounding error".into(), &|p| {
            sig(mean(summary, p, net, WEIGHT_ROUNDING))
        }));
    }
    out.push_str("\nThe drive:\n\n");
    for &net in &nets {
        let _ = writeln!(out, "- {}", drive_sentence(sweep, summary, net));
        if let Some(s) = silent_drive_sentence(sweep, summary, net) {
            let _ = writeln!(out, "- {s}");
        }
    }
    out
}

/// What each target receives, relative to side 60, at the first and the last point.
fn drive_sentence(sweep: &Sweep, summary: &[SummaryRow], net: Net) -> String {
    let (first, last) = (0, sweep.points.len() - 1);
    let pairs: Vec<String> = DRIVE_PAIRS
        .iter()
        .map(|(pair, shown)| {
            let rel = |p| times(mean(summary, p, net, &metric(pair, "relative_to_side_60")));
            if first == last {
                format!("{shown} {}", rel(first))
            } else {
                format!("{shown} {} → {}", rel(first), rel(last))
            }
        })
        .collect();
    let at = if first == last {
        sweep.point_label(first)
    } else {
        format!(
            "from {} to {}",
            sweep.point_label(first),
            sweep.point_label(last)
        )
    };
    format!(
        "**Drive** ({}): each target's summed input relative to side 60's, {at}: {}.",
        net.as_str(),
        pairs.join(", ")
    )
}

/// The E neurons' drive at every point where the network is silent in some seed, and at the
/// points where it fires in every seed; `None` where it is never silent.
pub fn silent_drive_sentence(sweep: &Sweep, summary: &[SummaryRow], net: Net) -> Option<String> {
    let silence: Vec<&SummaryRow> = summary
        .iter()
        .filter(|r| r.network == net && r.metric == SILENT)
        .collect();
    if !silence.iter().any(|r| r.silent_seeds > 0) {
        return None;
    }
    // The E targets' inputs: what decides whether the sheet ignites.
    let to_e = [("EE", "E→E"), ("IE", "I→E"), ("input_E", "input→E")];
    let drive_at = |p: usize| {
        let rel: Vec<String> = to_e
            .iter()
            .map(|(pair, shown)| {
                let r = mean(summary, p, net, &metric(pair, "relative_to_side_60"));
                format!("{} ({shown})", times(r))
            })
            .collect();
        let synapses: Vec<String> = to_e
            .iter()
            .map(|(pair, _)| sig(mean(summary, p, net, &metric(pair, "mean_synapses"))))
            .collect();
        format!(
            "{} of side 60's, from {} synapses",
            rel.join(", "),
            synapses.join(", ")
        )
    };
    let mut parts: Vec<String> = Vec::new();
    for r in silence.iter().filter(|r| r.silent_seeds > 0) {
        parts.push(format!(
            "silent in {} of {} seeds at {}, where each E neuron's summed input is {}",
            r.silent_seeds,
            r.seeds.len(),
            sweep.point_label(r.point),
            drive_at(r.point)
        ));
    }
    let active: Vec<String> = silence
        .iter()
        .filter(|r| r.silent_seeds == 0)
        .map(|r| format!("at {}: {}", sweep.point_label(r.point), drive_at(r.point)))
        .collect();
    let mut s = format!(
        "**Drive where silent** ({}): {}",
        net.as_str(),
        parts.join("; ")
    );
    if active.is_empty() {
        s.push_str("; at no point does it fire in every seed.");
    } else {
        let _ = write!(s, "; it fires in every seed {}.", active.join("; "));
    }
    Some(s)
}
