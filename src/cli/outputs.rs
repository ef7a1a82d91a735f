//! The committed outputs assembled from current artifacts after a run: `NUMBERS.csv` (every
//! reported number on a line) and `SWEEPS.md` (one section per sweep).
//!
//! Both have parts — the paper's run (with its ensemble) and each sweep. A part whose artifacts
//! are current is written afresh; a part that is not (a sweep not run on this machine, the paper
//! run before `aniso all`) keeps what the existing file holds for it, so that running one command
//! never erases the committed results of another. Each SWEEPS.md section records the key of the
//! artifact it was made from; `tests/testsuite/fresh_outputs.rs` fails when that key is no longer current.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result};

use crate::analysis::findings::{findings_markdown, parse_findings_markdown, readme_summary};
use crate::analysis::sweep::{parse_sweeps_markdown, rules, sweeps_markdown, MetricKind, FAMILIES};
use crate::config::sweeps::show;
use crate::config::{Loaded, Sweep};
use crate::numbers::{Numbers, FILE as NUMBERS};
use crate::pipeline::cache::write_atomic;
use crate::pipeline::runner::Pipeline;
use crate::pipeline::StageId;
use crate::review::drive_table::{drive_table, with_drive_table};
use crate::review::numbers_file::{parse, to_csv, NumberLine};
use crate::stages::kind;
use crate::stages::sweep::{findings_from_json, COMPARISON_COLUMNS, FINDINGS};
use crate::table::{read_parquet, Table};
use crate::text::wrap;

/// The spread over seeds that every summary table carries (the ensemble's, a sweep's per point, a
/// locations study's); each table adds its own fields after it.
const SPREAD_FIELDS: [&str; 5] = ["n", "mean", "sd", "ci95_low", "ci95_high"];

fn read(dir: &Path, file: &str) -> Result<Table> {
    Ok(read_parquet(&dir.join(file))?.0)
}

/// A column as f64 (the counts are u32).
fn f64s(t: &Table, col: &str) -> Result<Vec<f64>> {
    match t.f64s(col) {
        Ok(v) => Ok(v),
        Err(_) => Ok(t.u32s(col)?.into_iter().map(f64::from).collect()),
    }
}

/// The paper run's lines: every number of every stage the report reads, with the paper's printed
/// value (and whether the paper or the notebook printed it) and REPORT.md's verdict where a row
/// shows it, and the ensemble's summary. `None` when the
/// report is not current.
fn paper_lines(p: &Pipeline) -> Result<Option<Vec<NumberLine>>> {
    let report = StageId::new(kind::REPORT);
    let inputs = p
        .graph
        .stages
        .get(&report)
        .context("internal: the graph has no report stage")?
        .inputs();
    let mut ids = vec![report];
    ids.extend(inputs.iter().copied());
    let current = p.current(&ids)?;
    if current.iter().any(Option::is_none) {
        return Ok(None);
    }
    let dirs: Vec<&Path> = current.iter().flatten().map(|(d, _)| d.as_path()).collect();
    // (instance, statistic, network, convention) → (printed, verdict) of REPORT.md's rows.
    let summary = read(dirs[0], "summary.parquet")?;
    let mut shown: BTreeMap<(String, String, String, String), (String, String)> = BTreeMap::new();
    let (artifact, statistic, network, convention, printed, source, verdict) = (
        summary.strs("artifact")?,
        summary.strs("statistic")?,
        summary.strs("network")?,
        summary.strs("convention")?,
        summary.strs("paper_printed")?,
        summary.strs("source")?,
        summary.strs("verdict")?,
    );
    for i in 0..artifact.len() {
        let instance = artifact[i]
            .strip_suffix(&format!(" {NUMBERS}"))
            .unwrap_or(&artifact[i])
            .to_string();
        // A number REPORT.md shows in several rows (the paper's and the notebook's printed value)
        // gets all of them, in the report's order.
        let e = shown
            .entry((
                instance,
                statistic[i].clone(),
                network[i].clone(),
                convention[i].clone(),
            ))
            .or_default();
        let sep = if e.0.is_empty() { "" } else { "; " };
        e.0.push_str(&format!("{sep}{} ({})", printed[i], source[i]));
        e.1.push_str(&format!("{sep}{}", verdict[i]));
    }
    let mut out = Vec::new();
    for (id, dir) in inputs.iter().zip(&dirs[1..]) {
        if id.kind == kind::ENSEMBLE {
            let t = read(dir, "ensemble_summary.parquet")?;
            let (s, n, c) = (
                t.strs("statistic")?,
                t.strs("network")?,
                t.strs("convention")?,
            );
            for field in SPREAD_FIELDS {
                for (i, v) in f64s(&t, field)?.into_iter().enumerate() {
                    out.push(NumberLine {
                        instance: id.to_string(),
                        point: String::new(),
                        statistic: format!("{}:{field}", s[i]),
                        network: n[i].clone(),
                        convention: c[i].clone(),
                        value: v,
                        paper: String::new(),
                        verdict: String::new(),
                    });
                }
            }
            continue;
        }
        if !dir.join(NUMBERS).exists() {
            continue;
        }
        for r in Numbers::from_table(&read(dir, NUMBERS)?)?.rows {
            let (paper, verdict) = shown
                .get(&(
                    id.to_string(),
                    r.statistic.clone(),
                    r.network.clone(),
                    r.convention.clone(),
                ))
                .cloned()
                .unwrap_or_default();
            out.push(NumberLine {
                instance: id.to_string(),
                point: String::new(),
                statistic: r.statistic,
                network: r.network,
                convention: r.convention,
                value: r.value,
                paper,
                verdict,
            });
        }
    }
    Ok(Some(out))
}

/// `p2: network.anisotropic.shift_grid_units=2`.
fn point_label(sweep: &Sweep, point: usize) -> String {
    let values: Vec<String> = sweep.points[point]
        .values
        .iter()
        .map(|(k, v)| format!("{k}={}", show(v)))
        .collect();
    format!("p{point}: {}", values.join("; "))
}

/// The fields of a summary table that go into the numbers file: `always` ones on every row, and
/// every comparison family's `F_p`, `F_q`, … only where defined (a default point has none against
/// itself, the random network none against itself).
fn summary_fields(always: &[&str], families: &[&str]) -> Vec<(String, bool)> {
    always
        .iter()
        .map(|f| (f.to_string(), true))
        .chain(families.iter().flat_map(|f| {
            COMPARISON_COLUMNS
                .iter()
                .map(move |(c, _)| (format!("{f}_{c}"), false))
        }))
        .collect()
}

/// One line per row and field of a summary table; `key(i)` gives row i's (point, statistic,
/// network, convention), the statistic without its `:field`.
fn table_lines(
    t: &Table,
    instance: &StageId,
    fields: &[(String, bool)],
    key: impl Fn(usize) -> (String, String, String, String),
) -> Result<Vec<NumberLine>> {
    let mut out = Vec::new();
    for (field, always) in fields {
        for (i, v) in f64s(t, field)?.into_iter().enumerate() {
            if !always && v.is_nan() {
                continue;
            }
            let (point, statistic, network, convention) = key(i);
            out.push(NumberLine {
                instance: instance.to_string(),
                point,
                statistic: format!("{statistic}:{field}"),
                network,
                convention,
                value: v,
                paper: String::new(),
                verdict: String::new(),
            });
        }
    }
    Ok(out)
}

/// One sweep's lines from its `sweep_summary.parquet`, and a locations study's tables.
fn sweep_lines(sweep: &Sweep, id: &StageId, dir: &Path) -> Result<Vec<NumberLine>> {
    let t = read(dir, "sweep_summary.parquet")?;
    let points = t.u32s("point")?;
    let (network, metric, convention) =
        (t.strs("network")?, t.strs("metric")?, t.strs("convention")?);
    let mut out = table_lines(
        &t,
        id,
        &summary_fields(
            &[&SPREAD_FIELDS[..], &["silent_seeds", "interpolating_seeds"]].concat(),
            &FAMILIES,
        ),
        |i| {
            (
                point_label(sweep, points[i] as usize),
                metric[i].clone(),
                network[i].clone(),
                convention[i].clone(),
            )
        },
    )?;
    // The drive describes the rule and is never tested: its mean and SD over seeds suffice.
    out.retain(|l| {
        let (name, field) = l.statistic.split_once(':').unwrap_or((&l.statistic, ""));
        !is_drive(name) || field == "mean" || field == "sd"
    });
    // A locations study's numbers over seeds (not per point).
    if dir.join("locations_summary.parquet").exists() {
        let t = read(dir, "locations_summary.parquet")?;
        let (network, statistic) = (t.strs("network")?, t.strs("statistic")?);
        let fields = summary_fields(&SPREAD_FIELDS, &["vs_zero", "vs_random"]);
        out.extend(table_lines(&t, id, &fields, |i| {
            (
                String::new(),
                format!("locations_{}", statistic[i]),
                network[i].clone(),
                String::new(),
            )
        })?);
    }
    // Its read-out over several locations, per (set, K, read-out).
    if dir.join("locations_readout_summary.parquet").exists() {
        let t = read(dir, "locations_readout_summary.parquet")?;
        let (network, set, readout) = (t.strs("network")?, t.strs("set")?, t.strs("readout")?);
        let k = t.u32s("locations_k")?;
        let fields = summary_fields(
            &[&SPREAD_FIELDS[..], &["silent_seeds", "alone_mean"]].concat(),
            &["vs_alone", "far_vs_adjacent"],
        );
        out.extend(table_lines(&t, id, &fields, |i| {
            (
                String::new(),
                format!("locations_readout_{}_k{}_{}", set[i], k[i], readout[i]),
                network[i].clone(),
                String::new(),
            )
        })?);
    }
    Ok(out)
}

fn is_drive(metric_name: &str) -> bool {
    crate::analysis::sweep::metric(metric_name).is_some_and(|m| m.kind == MetricKind::Drive)
}

/// The point index of a sweep line (`p12: …` → 12), so that points sort in their order.
fn point_index(point: &str) -> usize {
    point
        .strip_prefix('p')
        .and_then(|s| s.split(':').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

/// Writes `paths.numbers_path` from every current part, keeping the existing lines of the parts
/// that are not current.
pub fn write_numbers_file(p: &Pipeline, loaded: &Loaded) -> Result<()> {
    let path = loaded.resolve(&loaded.config.paths.numbers_path);
    let existing = match std::fs::read_to_string(&path) {
        Ok(text) => match parse(&text, &path.display().to_string()) {
            Ok(lines) => lines,
            Err(e) => {
                p.progress.warn(&format!(
                    "{e:#}; it is rebuilt from the current artifacts only"
                ));
                Vec::new()
            }
        },
        Err(_) => Vec::new(),
    };
    let mut paper_kept = false;
    let mut sweeps_kept: Vec<String> = Vec::new();
    let mut lines = match paper_lines(p)? {
        Some(l) => l,
        None => {
            paper_kept = true;
            existing.iter().filter(|l| !l.is_sweep()).cloned().collect()
        }
    };
    for plan in &p.graph.sweeps {
        let sweep = loaded.sweep(&plan.name)?;
        match &p.current(&[plan.stage])?[0] {
            Some((dir, _)) => lines.extend(sweep_lines(sweep, &plan.stage, dir)?),
            None => {
                let name = plan.stage.to_string();
                let old: Vec<NumberLine> = existing
                    .iter()
                    .filter(|l| l.instance == name)
                    .cloned()
                    .collect();
                if !old.is_empty() {
                    sweeps_kept.push(plan.name.clone());
                }
                lines.extend(old);
            }
        }
    }
    lines.sort_by(|a, b| {
        (
            &a.instance,
            point_index(&a.point),
            &a.statistic,
            &a.network,
            &a.convention,
        )
            .cmp(&(
                &b.instance,
                point_index(&b.point),
                &b.statistic,
                &b.network,
                &b.convention,
            ))
    });
    write_atomic(&path, to_csv(&lines)?.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    p.progress.line(&format!(
        "wrote {} ({} numbers)",
        path.display(),
        lines.len()
    ));
    // What was kept, in lines of at most 100 columns, every name whole.
    let mut kept = Vec::new();
    if paper_kept {
        kept.push("the paper run's (not current: `aniso all` recomputes them)".to_string());
    }
    if !sweeps_kept.is_empty() {
        kept.push(format!(
            "the sweeps' not current here (`aniso sweep NAME` recomputes one): {}",
            sweeps_kept.join(", ")
        ));
    }
    for k in kept {
        for line in wrap(&format!("  kept the committed lines of {k}"), 100, "    ") {
            p.progress.line(&line);
        }
    }
    write_model_drive_table(p, loaded, &lines)
}

/// `paths.model_path`'s drive table, quoted from the numbers just written (if it has the markers).
fn write_model_drive_table(p: &Pipeline, loaded: &Loaded, lines: &[NumberLine]) -> Result<()> {
    let path = loaded.resolve(&loaded.config.paths.model_path);
    let Ok(old) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let table = model_drive_table(loaded, lines);
    if let Some(new) = with_drive_table(&old, &table) {
        if new != old {
            write_atomic(&path, new.as_bytes())
                .with_context(|| format!("cannot write {}", path.display()))?;
            p.progress
                .line(&format!("wrote the drive table of {}", path.display()));
        }
    }
    Ok(())
}

/// The drive table of `paths.model_path` from `lines`: the config's sweeps in their order, a
/// key a sweep does not set at the base config's value.
pub fn model_drive_table(loaded: &Loaded, lines: &[NumberLine]) -> String {
    let c = &loaded.config;
    let defaults: BTreeMap<&str, String> = [
        ("size.rule", c.size.rule.as_str().to_string()),
        ("size.perlin", c.size.perlin.as_str().to_string()),
        ("size.weights", c.size.weights.as_str().to_string()),
        ("size.duplicates", c.size.duplicates.as_str().to_string()),
        ("size.input", c.size.input.as_str().to_string()),
        (
            "network.anisotropic.shift_grid_units",
            c.network.anisotropic.shift_grid_units.to_string(),
        ),
    ]
    .into_iter()
    .collect();
    let sweeps: Vec<String> = loaded
        .source
        .sweeps
        .iter()
        .map(|s| s.name.clone())
        .collect();
    drive_table(lines, &sweeps, &defaults)
}

/// SWEEPS.md: the section of every defined sweep whose artifact is current, the existing section
/// of one that is not, or a line saying it has not been computed.
pub fn write_sweeps_md(p: &Pipeline, loaded: &Loaded) -> Result<()> {
    let path = loaded.resolve(&loaded.config.paths.sweeps_path);
    let existing = std::fs::read_to_string(&path)
        .map(|t| parse_sweeps_markdown(&t))
        .unwrap_or_default();
    let mut sections = Vec::new();
    for s in &p.graph.sweeps {
        let section = match &p.current(&[s.stage])?[0] {
            Some((dir, key)) => Some((
                key.clone(),
                std::fs::read_to_string(dir.join("section.md"))
                    .with_context(|| format!("{}: section.md", s.stage))?,
            )),
            None => existing.get(&s.name).cloned(),
        };
        sections.push((s.name.clone(), section));
    }
    let rules = rules(loaded.config.stats.silent_below_spikes_per_neuron_trial);
    write_atomic(&path, sweeps_markdown(&rules, &sections).as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    p.progress.line(&format!("wrote {}", path.display()));
    Ok(())
}

/// FINDINGS.md: the blocks of every defined sweep whose artifact is current, the existing blocks
/// of one that is not; then README.md's summary block (between its `findings:start` and
/// `findings:end` markers), if the README beside the config has them.
pub fn write_findings_md(p: &Pipeline, loaded: &Loaded) -> Result<()> {
    let path = loaded.resolve(&loaded.config.paths.findings_path);
    let existing = std::fs::read_to_string(&path)
        .map(|t| parse_findings_markdown(&t))
        .unwrap_or_default();
    let mut parts = Vec::new();
    for s in &p.graph.sweeps {
        let part = match &p.current(&[s.stage])?[0] {
            Some((dir, key)) => {
                let bytes = std::fs::read(dir.join(FINDINGS))
                    .with_context(|| format!("{}: {FINDINGS}", s.stage))?;
                let blocks = findings_from_json(&bytes)
                    .with_context(|| format!("{}: {FINDINGS}", s.stage))?;
                Some((key.clone(), blocks))
            }
            None => existing.get(&s.name).cloned(),
        };
        parts.push((s.name.clone(), part));
    }
    let text = findings_markdown(&parts);
    write_atomic(&path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    p.progress.line(&format!("wrote {}", path.display()));
    let readme = loaded.resolve(&loaded.config.paths.readme_path);
    if let Ok(old) = std::fs::read_to_string(&readme) {
        if let Some(new) = with_findings_summary(&old, &readme_summary(&text)) {
            if new != old {
                write_atomic(&readme, new.as_bytes())
                    .with_context(|| format!("cannot write {}", readme.display()))?;
                p.progress.line(&format!(
                    "wrote the findings summary of {}",
                    readme.display()
                ));
            }
        }
    }
    Ok(())
}

/// The README's findings block markers.
pub const SUMMARY_START: &str = "<!-- findings:start -->";
pub const SUMMARY_END: &str = "<!-- findings:end -->";

/// `readme` with the text between its findings markers replaced by `summary`; `None` when it has
/// no such markers.
pub fn with_findings_summary(readme: &str, summary: &str) -> Option<String> {
    let start = readme.find(SUMMARY_START)? + SUMMARY_START.len();
    let end = start + readme[start..].find(SUMMARY_END)?;
    Some(format!("{}\n{summary}{}", &readme[..start], &readme[end..]))
}
