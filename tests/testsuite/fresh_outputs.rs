//! The committed outputs are what the code produces now: the paper is rebuilt from the repository's
//! own `pipeline.toml` in a temporary workspace, and REPORT.md, the paper's lines of NUMBERS.csv and
//! every paper figure must equal the committed files byte for byte. A sweep is too costly to rerun
//! here, so each committed SWEEPS.md section is checked by the key of the artifact it was made from
//! (recorded in the section): the code must still compute that key, i.e. no input, stage version
//! or config value of the sweep has changed since. FINDINGS.md's blocks are checked by the same
//! keys, and README.md's findings summary must be what FINDINGS.md gives. TIMINGS.md is wall-clock
//! and not checked.
//!
//! A failure names the file and the first differing line (or row), and says how to regenerate.

use crate::common::*;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use aniso::analysis::findings::{parse_findings_markdown, readme_summary};
use aniso::analysis::sweep::parse_sweeps_markdown;
use aniso::cli::outputs::with_findings_summary;
use aniso::pipeline::plan::Plan;
use aniso::review::numbers_file::{parse, NumberLine};

const REGENERATE: &str = "regenerate with `cargo run --release -- all` (and `-- trajectories plot` for figures/targets_continued.*) and commit the outputs";

/// The first line where `committed` and `fresh` differ, as a message.
fn first_difference(file: &str, committed: &str, fresh: &str) -> Option<String> {
    if committed == fresh {
        return None;
    }
    let (a, b): (Vec<&str>, Vec<&str>) = (committed.lines().collect(), fresh.lines().collect());
    let i = (0..a.len().max(b.len()))
        .find(|&i| a.get(i) != b.get(i))
        .unwrap_or(a.len());
    Some(format!(
        "{file} is stale at line {}:\n  committed: {}\n  the code now writes: {}\n{REGENERATE}",
        i + 1,
        a.get(i).unwrap_or(&"(end of file)"),
        b.get(i).unwrap_or(&"(end of file)")
    ))
}

fn row_name(l: &NumberLine) -> String {
    let point = if l.point.is_empty() {
        String::new()
    } else {
        format!(" {}", l.point)
    };
    format!(
        "{}{point} {} [{}{}{}]",
        l.instance,
        l.statistic,
        l.network,
        if l.convention.is_empty() { "" } else { ", " },
        l.convention
    )
}

/// The committed paper lines of NUMBERS.csv against the fresh ones, by row.
fn numbers_difference(committed: &[NumberLine], fresh: &[NumberLine]) -> Option<String> {
    let index = |ls: &[NumberLine]| -> BTreeMap<_, NumberLine> {
        ls.iter().map(|l| (l.key(), l.clone())).collect()
    };
    let (c, f) = (index(committed), index(fresh));
    for (k, new) in &f {
        match c.get(k) {
            None => return Some(format!("NUMBERS.csv lacks the row {} (the code now reports {:?}); {REGENERATE}", row_name(new), new.value)),
            Some(old) if old.value.to_bits() != new.value.to_bits() && !(old.value.is_nan() && new.value.is_nan()) => {
                return Some(format!(
                    "NUMBERS.csv is stale at the row {}: committed {:?}, the code now computes {:?}; {REGENERATE}",
                    row_name(new),
                    old.value,
                    new.value
                ))
            }
            Some(old) if old.verdict != new.verdict || old.paper != new.paper => {
                return Some(format!(
                    "NUMBERS.csv is stale at the row {}: verdict `{}` committed, `{}` now; {REGENERATE}",
                    row_name(new),
                    old.verdict,
                    new.verdict
                ))
            }
            _ => {}
        }
    }
    c.values().find(|l| !f.contains_key(&l.key())).map(|l| {
        format!(
            "NUMBERS.csv has the row {}, which the code no longer reports; {REGENERATE}",
            row_name(l)
        )
    })
}

#[test]
fn committed_report_numbers_and_figures_are_what_the_code_produces() {
    let root = repo_root();
    let config: toml::Value =
        toml::from_str(&std::fs::read_to_string(root.join("pipeline.toml")).unwrap()).unwrap();
    let seeds = config["ensemble"]["seeds"].as_integer().unwrap() as u32;
    let ws = paper_run().copy();
    ws.edit(&[("seeds = ", &format!("seeds = {seeds}"))]);
    run_ok(&ws, &["all"]);
    // The one committed figure no stage draws: the targets of a longer movement.
    run_ok(&ws, &["trajectories", "plot"]);
    let mut problems = Vec::new();

    let read = |dir: &Path, f: &str| {
        std::fs::read_to_string(dir.join(f))
            .unwrap_or_else(|_| panic!("{f} is missing in {}", dir.display()))
    };
    problems.extend(first_difference(
        "REPORT.md",
        &read(&root, "REPORT.md"),
        &read(ws.path(), "REPORT.md"),
    ));

    let committed = parse(&read(&root, "NUMBERS.csv"), "NUMBERS.csv").unwrap();
    let fresh = parse(&read(ws.path(), "NUMBERS.csv"), "the fresh NUMBERS.csv").unwrap();
    assert!(
        fresh.iter().all(|l| !l.is_sweep()),
        "a fresh workspace has no sweep"
    );
    let (committed_sweeps, committed_paper): (Vec<NumberLine>, Vec<NumberLine>) =
        committed.into_iter().partition(NumberLine::is_sweep);
    problems.extend(numbers_difference(&committed_paper, &fresh));

    // Every figure the paper run publishes equals the committed file; every other committed
    // figure is a sweep's.
    let fresh_figures = all_files(&ws.path().join("figures"));
    let committed_figures = all_files(&root.join("figures"));
    for (name, bytes) in &fresh_figures {
        match committed_figures.get(name) {
            None => problems.push(format!(
                "figures/{name} is produced but not committed; {REGENERATE}"
            )),
            Some(c) if c != bytes => problems.push(format!(
                "figures/{name} differs from what the code draws; {REGENERATE}"
            )),
            _ => {}
        }
    }

    // Sweeps: by the key each committed section records. The size rules' estimate is the
    // generator's, provided as the `aniso` command provides it.
    aniso::network::in_degree::install();
    let loaded = aniso::config::load(&root.join("pipeline.toml")).unwrap();
    let graph = aniso::stages::graph::build(&loaded).unwrap();
    let sections = parse_sweeps_markdown(&read(&root, "SWEEPS.md"));
    for (name, (key, text)) in &sections {
        let Some(plan) = graph.sweep(name) else {
            problems.push(format!("SWEEPS.md has a section for `{name}`, which pipeline.toml no longer defines; rerun any `aniso sweep NAME`"));
            continue;
        };
        let jobs = Plan::new(&graph, &[plan.stage]).unwrap();
        let now = &jobs.jobs[jobs.job_of[&plan.stage]].key;
        if now != key {
            problems.push(format!(
                "SWEEPS.md's `{name}` section was made from sweep[{name}] key {}…, but the code now computes key {}…: \
                 an input, a stage version or a config value of the sweep changed. Rerun `cargo run --release -- sweep {name}` \
                 and commit SWEEPS.md, NUMBERS.csv and figures/sweep_{name}.*",
                &key[..12],
                &now[..12]
            ));
        }
        for ext in ["png", "svg"] {
            if !committed_figures.contains_key(&format!("sweep_{name}.{ext}")) {
                problems.push(format!(
                    "figures/sweep_{name}.{ext} is not committed, but SWEEPS.md has the section"
                ));
            }
            // A locations study draws its own figures too (its section says so).
            for stem in ["locations", "locations_readout"] {
                let study = format!("{stem}_{name}.{ext}");
                let has_study = text.contains(&format!("figure `figures/{stem}_{name}.png`"));
                if has_study && !committed_figures.contains_key(&study) {
                    problems.push(format!(
                        "figures/{study} is not committed, but SWEEPS.md's `{name}` section has its study"
                    ));
                }
            }
        }
    }
    // FINDINGS.md: every block made from the artifact its sweep's SWEEPS.md section was, and the
    // README's summary what FINDINGS.md gives.
    let findings_text = read(&root, "FINDINGS.md");
    let findings = parse_findings_markdown(&findings_text);
    for (name, (key, _)) in &findings {
        match sections.get(name) {
            Some((section_key, _)) if section_key == key => {}
            Some((section_key, _)) => problems.push(format!(
                "FINDINGS.md's `{name}` blocks were made from key {}…, SWEEPS.md's section from {}…: \
                 rerun `cargo run --release -- sweep {name}` and commit both",
                &key[..12.min(key.len())],
                &section_key[..12.min(section_key.len())]
            )),
            None => problems.push(format!(
                "FINDINGS.md has blocks of `{name}`, which SWEEPS.md has no section of"
            )),
        }
    }
    for name in sections.keys().filter(|n| !findings.contains_key(*n)) {
        problems.push(format!(
            "SWEEPS.md has a section of `{name}` but FINDINGS.md no block: rerun `cargo run --release -- sweep {name}`"
        ));
    }
    let readme = read(&root, "README.md");
    // The README is a front page: what it is, the two commands, the verdicts, the generated
    // findings, the gallery and pointers.
    let readme_lines = readme.lines().count();
    if readme_lines > 150 {
        problems.push(format!(
            "README.md has {readme_lines} lines; a front page has at most 150 (move detail to docs/)"
        ));
    }
    match with_findings_summary(&readme, &readme_summary(&findings_text)) {
        None => problems.push(
            "README.md has no findings summary between <!-- findings:start --> and <!-- findings:end -->".into(),
        ),
        Some(fresh) if fresh != readme => problems.extend(first_difference(
            "README.md (its findings summary, made from FINDINGS.md)",
            &readme,
            &fresh,
        )),
        _ => {}
    }
    // docs/model.md's drive table: what the committed NUMBERS.csv says.
    let model = read(&root, "docs/model.md");
    let table = aniso::cli::outputs::model_drive_table(&loaded, &committed_sweeps);
    match aniso::review::drive_table::with_drive_table(&model, &table) {
        None => problems.push(
            "docs/model.md has no drive table between <!-- drive-table:start --> and <!-- drive-table:end -->".into(),
        ),
        Some(fresh) if fresh != model => problems.extend(first_difference(
            "docs/model.md (its drive table, quoted from NUMBERS.csv; `aniso sweep NAME` rewrites it)",
            &model,
            &fresh,
        )),
        _ => {}
    }
    let with_lines: BTreeSet<String> = committed_sweeps
        .iter()
        .map(|l| l.instance.clone())
        .collect();
    let with_sections: BTreeSet<String> = sections.keys().map(|n| format!("sweep[{n}]")).collect();
    if with_lines != with_sections {
        problems.push(format!(
            "NUMBERS.csv has lines of {with_lines:?} but SWEEPS.md has sections of {with_sections:?}: both are written by `aniso sweep NAME`"
        ));
    }
    for name in committed_figures.keys().filter(|n| !n.starts_with('.')) {
        let is_sweep = name
            .strip_prefix("sweep_")
            .or_else(|| name.strip_prefix("locations_readout_"))
            .or_else(|| name.strip_prefix("locations_"))
            .and_then(|n| n.rsplit_once('.'))
            .is_some_and(|(n, _)| sections.contains_key(n));
        if !fresh_figures.contains_key(name) && !is_sweep {
            problems.push(format!("figures/{name} is committed, but no stage of the paper run, no committed sweep and not `aniso trajectories plot` draws it"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n\n"));
}

#[test]
fn a_moved_number_is_named_by_its_row() {
    let line = |v: f64| NumberLine {
        instance: "stability[anisotropic]".into(),
        point: String::new(),
        statistic: "fano_mean".into(),
        network: "anisotropic".into(),
        convention: String::new(),
        value: v,
        paper: "0.82 (paper)".into(),
        verdict: "exact".into(),
    };
    let msg = numbers_difference(&[line(0.8218)], &[line(0.8219)]).unwrap();
    assert!(msg.starts_with("NUMBERS.csv is stale at the row stability[anisotropic] fano_mean [anisotropic]: committed 0.8218, the code now computes 0.8219"), "{msg}");
    assert!(numbers_difference(&[line(f64::NAN)], &[line(f64::NAN)]).is_none());
    let msg = first_difference("REPORT.md", "a\nb\nc\n", "a\nB\nc\n").unwrap();
    assert!(
        msg.starts_with("REPORT.md is stale at line 2:\n  committed: b\n  the code now writes: B"),
        "{msg}"
    );
}
