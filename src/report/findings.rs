//! The summary at the top of REPORT.md: verdict counts per section and the findings a reader must
//! not miss, each generated from the numbers by the rule printed with it.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

use super::format::{fmt_like, network_label};
use super::rows::{EnsembleCell, Evaluated, MIN_SEEDS_FOR_Z, NOT_YET_COMPUTED};
use super::source::Source;
use super::verdict::{Scale, Verdict};
use crate::config::{Config, Net};
use crate::numbers::Numbers;

/// The verdict-count table sits between these markers; README.md carries a copy that
/// `tests/testsuite/report.rs` compares with a freshly generated report.
pub const COUNTS_START: &str = "<!-- verdict-counts:start -->";
pub const COUNTS_END: &str = "<!-- verdict-counts:end -->";

/// A seed-2 value further than this many ensemble SDs from the ensemble mean is flagged.
pub const Z_FLAG: f64 = 2.0;

const VERDICTS: [Verdict; 4] = [
    Verdict::Exact,
    Verdict::WithinTolerance,
    Verdict::SameDirection,
    Verdict::Differs,
];

/// Rows per section and verdict, in report order, with a total line; between the markers.
pub fn verdict_counts(rows: &[Evaluated]) -> String {
    let mut sections: Vec<&str> = Vec::new();
    for r in rows {
        if !sections.contains(&r.row.section.as_str()) {
            sections.push(&r.row.section);
        }
    }
    let mut md = format!("{COUNTS_START}\n");
    md.push_str("| section | rows | exact | within tolerance | same direction | differs | not yet computed |\n");
    md.push_str("|---|---|---|---|---|---|---|\n");
    let line = |name: &str, rs: &[&Evaluated]| {
        let count = |v: Option<Verdict>| rs.iter().filter(|r| r.verdict == v).count();
        let mut l = format!("| {name} | {} |", rs.len());
        for v in VERDICTS {
            let _ = write!(l, " {} |", count(Some(v)));
        }
        let _ = writeln!(l, " {} |", count(None));
        l
    };
    for s in &sections {
        let rs: Vec<&Evaluated> = rows.iter().filter(|r| r.row.section == *s).collect();
        md.push_str(&line(s, &rs));
    }
    md.push_str(&line("all", &rows.iter().collect::<Vec<_>>()));
    md.push_str(COUNTS_END);
    md.push('\n');
    md
}

/// The `## Summary` section.
pub fn summary(
    w: &mut String,
    rows: &[Evaluated],
    sources: &[(Source, Numbers)],
    per_seed: Option<&Numbers>,
    cfg: &Config,
) {
    let _ = writeln!(w, "## Summary\n");
    let _ = writeln!(
        w,
        "Verdicts per section (every row counts once: a number printed by both the paper and the \
         notebook, or shown in both statistical conventions, is two rows; the rule is under \
         [Verdict rule](#verdict-rule)):\n"
    );
    let _ = writeln!(w, "{}", verdict_counts(rows));
    let _ = writeln!(
        w,
        "Findings, each generated from the numbers by the rule in italics:\n"
    );
    let mut n = 0;
    let mut item = |w: &mut String, text: String| {
        n += 1;
        let _ = writeln!(w, "{n}. {text}\n");
    };
    item(w, hardware_printout(rows));
    item(w, differing_rows(rows));
    if let Some(t) = conventions(rows) {
        item(w, t);
    }
    if let Some(t) = seed_two_in_ensemble(rows, per_seed.is_some(), cfg.ensemble.generator) {
        item(w, t);
    }
    if let Some(t) = silent_trials(rows, per_seed, cfg) {
        item(w, t);
    }
    if let Some(t) = nest_input(sources, cfg.nest.runs) {
        item(w, t);
    }
}

/// Row label with its network and convention, as the findings cite rows.
fn cite(r: &Evaluated) -> String {
    let mut tags: Vec<&str> = Vec::new();
    if !r.row.network.is_empty() {
        tags.push(network_label(&r.row.network));
    }
    if !r.row.convention.is_empty() {
        tags.push(&r.row.convention);
    }
    if tags.is_empty() {
        r.row.label.clone()
    } else {
        format!("{} ({})", r.row.label, tags.join(", "))
    }
}

fn note_links(notes: &BTreeSet<String>) -> String {
    if notes.is_empty() {
        return "no note".into();
    }
    notes
        .iter()
        .map(|n| format!("[{n}](#{n})"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Sections in report order.
fn sections(rows: &[Evaluated]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        if !out.contains(&r.row.section) {
            out.push(r.row.section.clone());
        }
    }
    out
}

fn hardware_printout(rows: &[Evaluated]) -> String {
    let printed: Vec<&Evaluated> = rows
        .iter()
        .filter(|r| r.row.source == "notebook" && r.row.convention != "modern")
        .collect();
    let is_exact = |r: &Evaluated| r.verdict == Some(Verdict::Exact);
    let mut per_section = Vec::new();
    let mut exceptions = Vec::new();
    for s in sections(rows) {
        let rs: Vec<&Evaluated> = printed
            .iter()
            .copied()
            .filter(|r| r.row.section == s)
            .collect();
        if rs.is_empty() {
            continue;
        }
        let exact = rs.iter().filter(|r| is_exact(r)).count();
        per_section.push(format!("{s}: {exact} of {}", rs.len()));
        if 2 * exact >= rs.len() {
            for r in rs.iter().filter(|r| !is_exact(r)) {
                let v = r.verdict.map_or(NOT_YET_COMPUTED, |v| v.label());
                let notes: BTreeSet<String> = r.row.notes.iter().cloned().collect();
                exceptions.push(format!("{} — {v}, {}", cite(r), note_links(&notes)));
            }
        }
    }
    let mut t = format!(
        "**The notebooks' printout.** {} of the {} numbers the authors' notebooks printed are reproduced \
         exactly at the printed precision — {}.",
        printed.iter().filter(|r| is_exact(r)).count(),
        printed.len(),
        per_section.join("; ")
    );
    if !exceptions.is_empty() {
        t.push_str(" Where at least half of a section is exact, the others are:");
        for e in &exceptions {
            let _ = write!(t, "\n   * {e}");
        }
        t.push_str("\n\n  ");
    }
    t.push_str(
        " *Rule: rows with source `notebook`, in the paper's convention where two exist, verdict \
         `exact`; exceptions listed for sections where at least half are exact.*",
    );
    t
}

fn differing_rows(rows: &[Evaluated]) -> String {
    let differs: Vec<&Evaluated> = rows
        .iter()
        .filter(|r| r.verdict == Some(Verdict::Differs))
        .collect();
    if differs.is_empty() {
        return "**No row differs.** *Rule: verdict `differs`.*".into();
    }
    // Rows that differ, grouped by the notes that explain them; a quantity printed by both the
    // paper and the notebook is cited once.
    let mut groups: BTreeMap<BTreeSet<String>, Vec<String>> = BTreeMap::new();
    for r in &differs {
        let notes: BTreeSet<String> = r.row.notes.iter().cloned().collect();
        let c = cite(r);
        let g = groups.entry(notes).or_default();
        if !g.contains(&c) {
            g.push(c);
        }
    }
    let mut t = format!(
        "**What differs, and why.** {} rows differ; by the notes attached to them:",
        differs.len()
    );
    for (notes, cites) in &groups {
        let _ = write!(t, "\n   * {}: {}", note_links(notes), cites.join("; "));
    }
    t.push_str("\n\n   *Rule: verdict `differs`, grouped by the rows' notes.*");
    t
}

fn rank(v: Option<Verdict>) -> usize {
    v.map_or(VERDICTS.len(), |v| {
        VERDICTS
            .iter()
            .position(|&x| x == v)
            .unwrap_or(VERDICTS.len())
    })
}

fn conventions(rows: &[Evaluated]) -> Option<String> {
    let key = |r: &Evaluated| {
        (
            r.row.section.clone(),
            r.row.label.clone(),
            r.row.network.clone(),
            r.row.source.clone(),
        )
    };
    let (mut paper_better, mut modern_better, mut same) = (0, 0, 0);
    let mut notes = BTreeSet::new();
    for p in rows.iter().filter(|r| r.row.convention == "paper") {
        let Some(m) = rows
            .iter()
            .find(|m| m.row.convention == "modern" && key(m) == key(p))
        else {
            continue;
        };
        match rank(p.verdict).cmp(&rank(m.verdict)) {
            std::cmp::Ordering::Less => paper_better += 1,
            std::cmp::Ordering::Greater => modern_better += 1,
            std::cmp::Ordering::Equal => same += 1,
        }
        notes.extend(p.row.notes.iter().chain(&m.row.notes).cloned());
    }
    let pairs = paper_better + modern_better + same;
    if pairs == 0 {
        return None;
    }
    let reading = if paper_better > modern_better {
        "the printed numbers follow the old conventions"
    } else if modern_better > paper_better {
        "the printed numbers follow the modern conventions"
    } else {
        "the verdicts do not single out a convention"
    };
    Some(format!(
        "**Old scipy conventions.** Of {pairs} numbers computed in both conventions, the paper's \
         (old scipy) convention gets the better verdict in {paper_better}, the modern one in \
         {modern_better}, both the same in {same}: {reading} ({}). *Rule: pairs of rows that differ \
         only in convention, verdicts ranked exact > within tolerance > same direction > differs.*",
        note_links(&notes)
    ))
}

/// The rows with ensemble numbers, one per statistic (a number printed by both the paper and the
/// notebook is one statistic).
fn distinct_cells(rows: &[Evaluated]) -> Vec<(&Evaluated, &EnsembleCell)> {
    let mut seen = BTreeSet::new();
    rows.iter()
        .filter_map(|r| r.ensemble.cell().map(|e| (r, e)))
        .filter(|(r, _)| {
            seen.insert((
                r.row.stage.clone(),
                r.row.statistic.clone(),
                r.row.network.clone(),
                r.row.convention.clone(),
            ))
        })
        .collect()
}

fn seed_two_in_ensemble(
    rows: &[Evaluated],
    ran: bool,
    cfg_generator: crate::config::Generator,
) -> Option<String> {
    if !ran {
        return None;
    }
    let mut with_z = Vec::new();
    let mut few_seeds = 0;
    for (r, e) in distinct_cells(rows) {
        if r.ours.is_none() {
            continue;
        }
        match e.z {
            Some(z) => with_z.push((r, e, z)),
            None if (e.n as usize) < MIN_SEEDS_FOR_Z => few_seeds += 1,
            None => {}
        }
    }
    let flagged: Vec<String> = with_z
        .iter()
        .filter(|(_, _, z)| z.abs() > Z_FLAG)
        .map(|(r, e, z)| {
            let p = r.row.printed_value();
            let position = match e.seeds_below {
                0 => format!("below all {} seeds", e.values.len()),
                k if k == e.values.len() => format!("above all {k} seeds"),
                k => format!("above {k} of {} seeds", e.values.len()),
            };
            let ours = r.ours.unwrap_or(f64::NAN);
            let spread = if r.row.scale() == Scale::Log {
                format!(
                    "ours {ours:.2e}, ensemble median {:.2e}",
                    e.values[e.values.len() / 2]
                )
            } else {
                format!(
                    "ours {}, ensemble {} ± {}",
                    fmt_like(&p, ours),
                    fmt_like(&p, e.mean),
                    fmt_like(&p, e.sd)
                )
            };
            format!("{}: {spread}, z = {z:+.1}, {position}", cite(r))
        })
        .collect();
    let mut t = format!(
        "**Seed 2 against the ensemble.** Of {} statistics with a z, {} lie within {Z_FLAG} SD \
         of the ensemble mean",
        with_z.len(),
        with_z.len() - flagged.len()
    );
    if few_seeds > 0 {
        let _ = write!(
            t,
            " ({few_seeds} more are defined on fewer than {MIN_SEEDS_FOR_Z} seeds and get no z)"
        );
    }
    if flagged.is_empty() {
        t.push('.');
    } else {
        t.push_str("; outside:");
        for f in &flagged {
            let _ = write!(t, "\n   * {f}");
        }
        t.push_str("\n\n  ");
    }
    let _ = write!(
        t,
        " *Rule: z = (ours − ensemble mean) / ensemble SD over the seeds (log10 values for p-values), \
         where at least {MIN_SEEDS_FOR_Z} seeds define the number; flagged when |z| > {Z_FLAG}. Ours \
         come from the authors' seed-2 networks, the ensemble from the `{}` generator with other \
         seeds, so a flag means the seed-2 network is atypical of that family there{}.*",
        cfg_generator.as_str(),
        if cfg_generator == crate::config::Generator::Pelenet {
            ""
        } else {
            ", or the two generators differ"
        }
    );
    Some(t)
}

fn silent_trials(rows: &[Evaluated], per_seed: Option<&Numbers>, cfg: &Config) -> Option<String> {
    let per_seed = per_seed?;
    let mut parts = Vec::new();
    for net in Net::ALL {
        let silent = per_seed.values("silent_trials", net.as_str(), "");
        let with = silent.iter().filter(|&&x| x > 0.0).count();
        if with > 0 {
            parts.push(format!(
                "{with} of {} {} networks of the ensemble ({:.0} of {} trials)",
                silent.len(),
                net.as_str(),
                silent.iter().sum::<f64>(),
                silent.len() * cfg.protocol.trials as usize
            ));
        }
    }
    if parts.is_empty() {
        return None;
    }
    let short = distinct_cells(rows)
        .iter()
        .filter(|(_, e)| (e.n as usize) < cfg.ensemble.seeds as usize)
        .count();
    Some(format!(
        "**Trials without activity.** The input ignited no activity in some trials of {}; their \
         statistics over trials are undefined there, so {short} statistics have an ensemble of fewer \
         than {} seeds ([table](#ensemble-trials-without-activity)). *Rule: `silent_trials` > 0 in a \
         seed's `stability` numbers; statistics whose ensemble n is below `ensemble.seeds`.*",
        parts.join(" and "),
        cfg.ensemble.seeds
    ))
}

fn nest_input(sources: &[(Source, Numbers)], runs: u32) -> Option<String> {
    let nest = sources
        .iter()
        .find(|(s, _)| s.kind == "nest_comparison")
        .map(|(_, n)| n)?;
    let get = |s: &str| nest.get(s, None, "");
    let peak = get("nest_input_peak_mV_paper_input")?;
    let gap = get("nest_threshold_gap_mV")?;
    let min_w = get("nest_min_firing_weight_pA");
    let w = get("nest_input_weight_pA");
    let active: Vec<String> = ["locations", "networks"]
        .iter()
        .filter_map(|case| {
            get(&format!("runs_active_{case}_nest"))
                .map(|a| format!("{a:.0} of {runs} {case} runs"))
        })
        .collect();
    let verdict = if peak < gap {
        "cannot start activity"
    } else {
        "can start activity"
    };
    let mut t = format!(
        "**The paper's NEST input {verdict}.** 500 spikes × 1 pA from rest peak at {peak:.2} mV \
         against {gap:.2} mV to threshold"
    );
    if let Some(m) = min_w {
        let _ = write!(t, "; a resting neuron fires from {m:.4} pA per spike");
    }
    if let Some(w) = w {
        let _ = write!(
            t,
            ". Our NEST runs use `nest.input_weight_pA` = {w} pA, with which {} stay active after the input",
            active.join(" and ")
        );
    }
    let _ = write!(
        t,
        " ([nest_input](#nest_input)). *Rule: `nest_input_peak_mV_paper_input` < \
         `nest_threshold_gap_mV` in `nest_comparison numbers.parquet`.*"
    );
    Some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::paper::PaperValues;
    use crate::report::rows::Ensemble;

    fn evaluated(section: &str, verdict: Option<Verdict>) -> Evaluated {
        let mut row = PaperValues::shipped().unwrap().rows[0].clone();
        row.section = section.into();
        Evaluated {
            row,
            ours: verdict.map(|_| 1.0),
            from: Source::new("connectivity", None),
            verdict,
            ensemble: Ensemble::Off,
        }
    }

    #[test]
    fn counts_per_section_and_total() {
        let rows = [
            evaluated("A", Some(Verdict::Exact)),
            evaluated("A", Some(Verdict::Differs)),
            evaluated("B", None),
        ];
        let t = verdict_counts(&rows);
        assert!(t.starts_with(COUNTS_START) && t.trim_end().ends_with(COUNTS_END));
        assert!(t.contains("| A | 2 | 1 | 0 | 0 | 1 | 0 |"), "{t}");
        assert!(t.contains("| B | 1 | 0 | 0 | 0 | 0 | 1 |"), "{t}");
        assert!(t.contains("| all | 3 | 1 | 0 | 0 | 1 | 1 |"), "{t}");
        assert!(t.contains(NOT_YET_COMPUTED));
    }
}
