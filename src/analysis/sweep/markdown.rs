//! The sweep's section of SWEEPS.md: what was swept, a table of every metric per point, and one
//! sentence per metric produced by the rules of [`super::sentences::rules`].

use std::collections::BTreeMap;
use std::fmt::Write;

use super::drive::drive_section;
use super::sentences::{median_range, sentence, sig, SHOWN_CONVENTION};
use super::summary::{metric, Metric, MetricKind, SummaryRow, METRICS, SILENT};
use crate::config::{Net, Seeds, Sweep};

fn cell(r: &SummaryRow, pvalue_like: bool) -> String {
    let total = r.seeds.len();
    if r.metric == SILENT {
        let silent = r.values.iter().filter(|&&v| v == 1.0).count();
        return format!("{silent} of {total} silent");
    }
    let mut out = if r.stats.n == 0 {
        "n/a".to_string()
    } else if pvalue_like {
        let (m, lo, hi) = median_range(&r.values);
        format!("{} [{}, {}]", sig(m), sig(lo), sig(hi))
    } else if r.stats.n == 1 {
        sig(r.stats.mean)
    } else {
        format!("{} ± {}", sig(r.stats.mean), sig(r.stats.sd))
    };
    let mut notes = vec![r.stats.n.to_string()];
    if r.silent_seeds > 0 && metric(r.metric).is_some_and(|m| m.kind == MetricKind::Measure) {
        notes.push(format!("{} silent", r.silent_seeds));
    }
    if r.interpolating_seeds > 0 {
        notes.push(format!("{} interpolate", r.interpolating_seeds));
    }
    let _ = write!(out, " ({})", notes.join("; "));
    out
}

/// The rows of one metric and network in the shown convention, by point.
pub fn series<'a>(summary: &'a [SummaryRow], name: &str, net: Net) -> Vec<&'a SummaryRow> {
    let mut v: Vec<&SummaryRow> = summary
        .iter()
        .filter(|r| r.metric == name && r.network == net)
        .filter(|r| r.convention.is_empty() || r.convention == SHOWN_CONVENTION)
        .collect();
    v.sort_by_key(|r| r.point);
    v
}

/// The section of one sweep.
pub fn section(sweep: &Sweep, seeds: &Seeds, summary: &[SummaryRow]) -> String {
    let mut out = String::new();
    let axes: Vec<String> = sweep
        .axes
        .iter()
        .map(|(k, v)| {
            format!(
                "`{k}` = {}",
                v.iter()
                    .map(crate::config::sweeps::show)
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    let first = seeds.ensemble_first;
    let _ = writeln!(out, "## `{}`\n", sweep.name);
    let _ = writeln!(
        out,
        "{}{}; {} seeds per point ({}–{}, `{}` generator, the same seed for both networks); \
         networks: {}; chains up to {}. Default point: {}. Figure: `figures/sweep_{}.png`. \
         Data: stage `sweep[{}]`, files `sweep.parquet` and `sweep_summary.parquet`.\n",
        axes.join(if sweep.def.zip {
            " paired with "
        } else {
            " × "
        }),
        if sweep.def.zip { " (zipped)" } else { "" },
        sweep.def.seeds,
        first,
        first + sweep.def.seeds as u64 - 1,
        sweep.def.generator.as_str(),
        sweep
            .def
            .networks
            .iter()
            .map(|n| n.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        sweep
            .def
            .stages
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        sweep
            .default_point
            .map(|d| format!("p{d} ({})", sweep.point_label(d)))
            .unwrap_or_else(|| "none (no point has the base config's values)".into()),
        sweep.name,
        sweep.name,
    );
    let header: Vec<String> = sweep
        .points
        .iter()
        .map(|p| {
            let d = if Some(p.index) == sweep.default_point {
                " (default)"
            } else {
                ""
            };
            format!("p{}: {}{d}", p.index, sweep.point_label(p.index))
        })
        .collect();
    let _ = writeln!(out, "| metric | network | {} |", header.join(" | "));
    let _ = writeln!(out, "|---|---|{}", "---|".repeat(header.len()));
    let mut sentences = Vec::new();
    // The drive metrics have a table of their own (below).
    let shown = |m: &&Metric| !matches!(m.kind, MetricKind::Flag | MetricKind::Drive);
    for m in METRICS.iter().filter(shown) {
        for net in Net::ALL {
            let rows = series(summary, m.name, net);
            if rows.is_empty() {
                continue;
            }
            let cells: Vec<String> = sweep
                .points
                .iter()
                .map(|p| {
                    rows.iter()
                        .find(|r| r.point == p.index)
                        .map(|r| cell(r, m.log10))
                        .unwrap_or_default()
                })
                .collect();
            let label = m.label.trim_start_matches("log10 ");
            let _ = writeln!(
                out,
                "| {label} | {} | {} |",
                net.as_str(),
                cells.join(" | ")
            );
            if let Some(s) = sentence(sweep, m.name, net, &rows, summary) {
                sentences.push(s);
            }
        }
    }
    let _ = writeln!(out, "\nWhat it says (rules at the top):\n");
    for s in sentences {
        let _ = writeln!(out, "- {s}");
    }
    out.push_str(&drive_section(sweep, summary));
    out
}

/// The line before each computed section: the sweep and the key of the artifact it was made from
/// (so that a stale committed section can be told from a current one without recomputing it).
const MARKER: &str = "<!-- sweep ";

fn marker(name: &str, key: &str) -> String {
    format!("{MARKER}{name} key {key} -->")
}

/// The whole SWEEPS.md from each defined sweep's section with its artifact's key (`None`: not
/// computed yet).
pub fn sweeps_markdown(rules: &str, sections: &[(String, Option<(String, String)>)]) -> String {
    let mut out = String::from(
        "# SWEEPS — families of networks\n\nGenerated by `aniso sweep NAME` from `pipeline.toml`; \
         do not edit by hand. Each section is one `[sweeps.NAME]` of the config; what the studies \
         answer, question by question, is in FINDINGS.md.\n\n",
    );
    out.push_str(rules);
    out.push_str("\n\n");
    for (name, section) in sections {
        match section {
            Some((key, s)) => {
                let _ = writeln!(out, "{}", marker(name, key));
                out.push_str(s);
            }
            None => {
                let _ = writeln!(
                    out,
                    "## `{name}`\n\nNot computed yet for the current config: run `aniso sweep {name}`."
                );
            }
        }
        out.push('\n');
    }
    out
}

/// The computed sections of a SWEEPS.md that [`sweeps_markdown`] wrote: sweep → (key, section).
pub fn parse_sweeps_markdown(text: &str) -> BTreeMap<String, (String, String)> {
    let mut out = BTreeMap::new();
    let mut starts: Vec<(usize, usize, String, String)> = Vec::new();
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        if let Some(rest) = line.trim_end().strip_prefix(MARKER) {
            let parts: Vec<&str> = rest.trim_end_matches("-->").split_whitespace().collect();
            if let [name, "key", key] = parts[..] {
                starts.push((at, at + line.len(), name.to_string(), key.to_string()));
            }
        }
        at += line.len();
    }
    for (i, (_, body, name, key)) in starts.iter().enumerate() {
        // A section runs to the next marker, or to the next not-computed placeholder, or to the end.
        let end = starts.get(i + 1).map_or(text.len(), |s| s.0);
        let mut section = &text[*body..end];
        let mut from = 0;
        while let Some(j) = section[from..].find("\n## `").map(|j| from + j + 1) {
            if section[j..]
                .lines()
                .nth(2)
                .is_some_and(|l| l.starts_with("Not computed yet"))
            {
                section = &section[..j];
                break;
            }
            from = j;
        }
        let section = section.strip_suffix('\n').unwrap_or(section);
        out.insert(name.clone(), (key.clone(), section.to_string()));
    }
    out
}

#[cfg(test)]
mod sweeps_file_tests {
    use super::*;

    #[test]
    fn sections_are_read_back_with_their_keys() {
        let sections = vec![
            (
                "a".to_string(),
                Some(("k1".to_string(), "## `a`\n\ntable a\n".to_string())),
            ),
            ("b".to_string(), None),
            (
                "c".to_string(),
                Some((
                    "k3".to_string(),
                    "## `c`\n\ntable c\n\n## `c` inner\n".to_string(),
                )),
            ),
        ];
        let text = sweeps_markdown("rules", &sections);
        let back = parse_sweeps_markdown(&text);
        assert_eq!(back.len(), 2);
        assert_eq!(
            back["a"],
            ("k1".to_string(), "## `a`\n\ntable a\n".to_string())
        );
        assert_eq!(
            back["c"],
            (
                "k3".to_string(),
                "## `c`\n\ntable c\n\n## `c` inner\n".to_string()
            )
        );
        // Written again from what was read, the file is the same.
        let again: Vec<(String, Option<(String, String)>)> = ["a", "b", "c"]
            .iter()
            .map(|n| (n.to_string(), back.get(*n).cloned()))
            .collect();
        assert_eq!(sweeps_markdown("rules", &again), text);
    }
}
