//! The sweep's section of SWEEPS.md: what was swept, a table of every metric per point, and one
//! sentence per metric produced by the rules in [`RULES`].

use std::collections::BTreeMap;
use std::fmt::Write;

use super::summary::{metric, reservoir_counterpart, SummaryRow, METRICS};
use crate::config::{Convention, Net, Seeds, Sweep};

/// How every sentence of SWEEPS.md is made (printed at the top of the file).
pub const RULES: &str = "\
Every sentence below is made by the same rule from the sweep's `sweep_summary.parquet`:

1. **Trend** — the first and the last point of the sweep (in its order) are compared. The metric \
*rises* or *falls* when the two 95 % confidence intervals of the mean over seeds do not overlap; \
otherwise it shows *no clear change*. For p-values, which span decades, the medians are given and \
the ranges over seeds are compared instead of confidence intervals.
2. **Against the default point** — the points whose seeds differ from those of the default point \
(the one at the base config's values) by a two-sided Mann–Whitney test with p < 0.05 in the \
primary convention (`stats.convention`) are listed.
3. **Against the random network** — at how many points the anisotropic network differs from the \
random control of the same seeds (Mann–Whitney p < 0.05, primary convention), and in which \
direction (difference of the means).
4. **Pool against reservoir** — for a pool read-out's NRMSE, at how many points it differs from \
the reservoir read-out's of the same task, network and seeds (Mann–Whitney p < 0.05, primary \
convention), and in which direction: does pooling help?

Tables show mean ± SD over seeds (n = seeds with a defined value); p-value rows show the median \
and the range. A metric with two conventions (Levene) is shown in the primary one; \
`sweep_summary.parquet` holds both, and Welch's t-test besides.";

/// Three significant digits (scientific outside 1e-3 ..= 1e5).
pub fn sig(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else {
        let digits = (3 - 1 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}

/// Median, minimum and maximum of the finite values (NaN when there are none).
pub fn median_range(values: &[f64]) -> (f64, f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let med = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    (med, v[0], v[n - 1])
}

fn cell(r: &SummaryRow, pvalue_like: bool) -> String {
    if pvalue_like {
        let (m, lo, hi) = median_range(&r.values);
        format!("{} [{}, {}] ({})", sig(m), sig(lo), sig(hi), r.stats.n)
    } else {
        format!(
            "{} ± {} ({})",
            sig(r.stats.mean),
            sig(r.stats.sd),
            r.stats.n
        )
    }
}

/// The rows of one metric and network in the primary convention, by point.
fn series<'a>(
    summary: &'a [SummaryRow],
    name: &str,
    net: Net,
    convention: Convention,
) -> Vec<&'a SummaryRow> {
    let mut v: Vec<&SummaryRow> = summary
        .iter()
        .filter(|r| r.metric == name && r.network == net)
        .filter(|r| r.convention.is_empty() || r.convention == convention.as_str())
        .collect();
    v.sort_by_key(|r| r.point);
    v
}

/// One sentence per metric and network by the rules in [`RULES`].
fn sentence(
    sweep: &Sweep,
    name: &str,
    net: Net,
    rows: &[&SummaryRow],
    summary: &[SummaryRow],
    convention: Convention,
) -> Option<String> {
    let m = metric(name)?;
    let (first, last) = (rows.first()?, rows.last()?);
    let point = |p: usize| sweep.point_label(p);
    let conv = convention.as_str();
    let mut s = format!(
        "**{}** ({}): ",
        m.label.trim_start_matches("log10 "),
        net.as_str()
    );
    if rows.len() < 2 {
        s.push_str("one point only");
    } else {
        let (a, b) = if m.log10 {
            let (ma, la, ha) = median_range(&first.values);
            let (mb, lb, hb) = median_range(&last.values);
            ((ma, la, ha), (mb, lb, hb))
        } else {
            (
                (first.stats.mean, first.stats.ci95.0, first.stats.ci95.1),
                (last.stats.mean, last.stats.ci95.0, last.stats.ci95.1),
            )
        };
        let disjoint = a.2 < b.1 || b.2 < a.1;
        let what = if !(a.0.is_finite() && b.0.is_finite() && a.1.is_finite() && b.1.is_finite()) {
            "no clear change (too few defined values to compare)"
        } else if disjoint && b.0 > a.0 {
            "rises"
        } else if disjoint {
            "falls"
        } else {
            "no clear change"
        };
        let _ = write!(
            s,
            "{what} from {} at {} to {} at {}",
            sig(a.0),
            point(first.point),
            sig(b.0),
            point(last.point)
        );
    }
    if let Some(d) = sweep.default_point {
        let differ: Vec<String> = rows
            .iter()
            .filter(|r| r.point != d && r.vs_default.mwu(conv) < 0.05)
            .map(|r| point(r.point))
            .collect();
        if differ.is_empty() {
            let _ = write!(s, "; no point differs from the default ({})", point(d));
        } else {
            let _ = write!(
                s,
                "; differs from the default ({}) at {}",
                point(d),
                // A point of several axes contains commas itself.
                differ.join(" and ")
            );
        }
    }
    if net == Net::Anisotropic {
        let random = series(summary, name, Net::Random, convention);
        if !random.is_empty() {
            s.push_str(&differs_at(
                rows,
                &random,
                |r| r.vs_random.mwu(conv),
                "the random network",
            ));
        }
    }
    if let Some(counterpart) = reservoir_counterpart(name) {
        if rows.iter().any(|r| r.vs_reservoir.mwu(conv).is_finite()) {
            let reservoir = series(summary, counterpart, net, convention);
            s.push_str(&differs_at(
                rows,
                &reservoir,
                |r| r.vs_reservoir.mwu(conv),
                "the reservoir read-out",
            ));
        }
    }
    s.push('.');
    Some(s)
}

/// `; differs from OTHER at k of n points (b below, a above)`: of the points where `p` is
/// defined, those with p < 0.05, and how many of them have a lower mean than `other`'s row of
/// the same point (rules 3 and 4).
fn differs_at(
    rows: &[&SummaryRow],
    other: &[&SummaryRow],
    p: impl Fn(&SummaryRow) -> f64,
    what: &str,
) -> String {
    let tested: Vec<&&SummaryRow> = rows.iter().filter(|r| p(r).is_finite()).collect();
    let sig_rows: Vec<&&&SummaryRow> = tested.iter().filter(|r| p(r) < 0.05).collect();
    let below = sig_rows
        .iter()
        .filter(|r| {
            other
                .iter()
                .find(|q| q.point == r.point)
                .is_some_and(|q| r.stats.mean < q.stats.mean)
        })
        .count();
    format!(
        "; differs from {what} at {} of {} points ({} below, {} above)",
        sig_rows.len(),
        tested.len(),
        below,
        sig_rows.len() - below
    )
}

/// The section of one sweep.
pub fn section(
    sweep: &Sweep,
    seeds: &Seeds,
    summary: &[SummaryRow],
    convention: Convention,
) -> String {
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
    for m in &METRICS {
        for net in Net::ALL {
            let rows = series(summary, m.name, net, convention);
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
            if let Some(s) = sentence(sweep, m.name, net, &rows, summary, convention) {
                sentences.push(s);
            }
        }
    }
    let _ = writeln!(out, "\nWhat it says (rules at the top):\n");
    for s in sentences {
        let _ = writeln!(out, "- {s}");
    }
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
pub fn sweeps_markdown(sections: &[(String, Option<(String, String)>)]) -> String {
    let mut out = String::from(
        "# SWEEPS — families of networks\n\nGenerated by `aniso sweep NAME` from `pipeline.toml`; \
         do not edit by hand. Each section is one `[sweeps.NAME]` of the config.\n\n",
    );
    out.push_str(RULES);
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
        let text = sweeps_markdown(&sections);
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
        assert_eq!(sweeps_markdown(&again), text);
    }
}
