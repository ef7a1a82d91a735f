//! REPORT.md is generated from the numbers: its numeric columns are pinned by a snapshot, every row
//! is computed and names the artifact its number is in, the published file equals the stage's
//! artifact, and the verdict counts in README.md and the committed REPORT.md are the ones the
//! report stage computes now.

use crate::common::*;

use std::collections::BTreeMap;
use std::path::Path;

use aniso::table::{read_parquet, Column, Table};

const COUNTS_START: &str = "<!-- verdict-counts:start -->";
const COUNTS_END: &str = "<!-- verdict-counts:end -->";

fn counts_block<'a>(text: &'a str, what: &str) -> &'a str {
    let start = text
        .find(COUNTS_START)
        .unwrap_or_else(|| panic!("{what} has no {COUNTS_START}"));
    let end = text
        .find(COUNTS_END)
        .unwrap_or_else(|| panic!("{what} has no {COUNTS_END}"));
    &text[start..end + COUNTS_END.len()]
}

/// Stage name as REPORT.md prints it (`stability[anisotropic]`) → its current artifact directory,
/// found through the manifests, not through any knowledge of the directory names.
/// Stage instance name (`stability[anisotropic]`, `readout[random, seed 1000]`) → its current
/// artifact directory, from the cache's `.latest/<stage-dir>/<variant>.json` records.
fn artifacts_by_stage_name(cache: &Path) -> BTreeMap<String, std::path::PathBuf> {
    let mut out = BTreeMap::new();
    for d in std::fs::read_dir(cache.join(".latest")).unwrap().flatten() {
        let dir = d.file_name().to_string_lossy().to_string();
        let (kind, net) = match dir.split_once('-') {
            Some((k, n)) => (k.to_string(), Some(n.to_string())),
            None => (dir.clone(), None),
        };
        for v in std::fs::read_dir(d.path()).unwrap().flatten() {
            let text = std::fs::read_to_string(v.path()).unwrap();
            let m: serde_json::Value = serde_json::from_str(&text).unwrap();
            let variant = v
                .file_name()
                .to_string_lossy()
                .trim_end_matches(".json")
                .replace('_', " ");
            let parts: Vec<String> = net
                .iter()
                .cloned()
                .chain((variant != "base").then_some(variant))
                .collect();
            let name = if parts.is_empty() {
                kind.clone()
            } else {
                format!("{kind}[{}]", parts.join(", "))
            };
            out.insert(name, cache.join(&dir).join(m["key"].as_str().unwrap()));
        }
    }
    out
}

fn value_in(numbers: &Table, statistic: &str, network: &str, convention: &str) -> Option<f64> {
    let (s, n, c) = (
        numbers.strs("statistic").unwrap(),
        numbers.strs("network").unwrap(),
        numbers.strs("convention").unwrap(),
    );
    let v = numbers.f64s("value").unwrap();
    (0..s.len())
        .find(|&i| s[i] == statistic && n[i] == network && c[i] == convention)
        .map(|i| v[i])
}

#[test]
fn report_rows_are_computed_and_pinned() {
    let ws = paper_run().copy();
    // The paper's values are compiled in: the report must not need the file beside the config,
    // so the report stage is computed again without it.
    std::fs::remove_file(ws.path().join("data/paper_values.toml")).unwrap();
    std::fs::remove_dir_all(ws.cache().join("report")).unwrap();
    let out = ws.aniso(&["all"]);
    assert_eq!(computed(&out), ["report"], "{}", stdout(&out));
    assert!(out.status.success(), "{}", stderr(&out));
    let dir = ws.artifact_dir("report");
    let (t, _) = read_parquet(&dir.join("summary.parquet")).unwrap();
    let report = std::fs::read_to_string(ws.path().join("REPORT.md")).unwrap();
    assert_eq!(
        report,
        std::fs::read_to_string(dir.join("REPORT.md")).unwrap(),
        "published REPORT.md differs from the artifact"
    );

    let quantity = t.strs("quantity").unwrap();
    let network = t.strs("network").unwrap();
    let source = t.strs("source").unwrap();
    let statistic = t.strs("statistic").unwrap();
    let convention = t.strs("convention").unwrap();
    let printed = t.strs("paper_printed").unwrap();
    let verdict = t.strs("verdict").unwrap();
    let artifact = t.strs("artifact").unwrap();
    let ensemble_note = t.strs("ensemble_note").unwrap();
    let ours = match t.column("ours").unwrap() {
        Column::OptF64(v) => v.clone(),
        _ => panic!("ours must be nullable double"),
    };
    let stages = artifacts_by_stage_name(&ws.cache());
    let mut rows = Vec::new();
    for i in 0..quantity.len() {
        let value = ours[i]
            .unwrap_or_else(|| panic!("row `{}` ({}) is not computed", quantity[i], network[i]));
        // Four significant digits: far above summation noise, enough to catch any real change.
        rows.push(format!(
            "{} | {} | {} | {} | paper {} | ours {:.3e} | {}",
            quantity[i], network[i], source[i], convention[i], printed[i], value, verdict[i]
        ));
        assert!(
            report.contains(&printed[i]),
            "REPORT.md lacks the printed value {}",
            printed[i]
        );
        // The named artifact exists and holds exactly our value.
        let (stage, file) = artifact[i]
            .split_once(' ')
            .unwrap_or_else(|| panic!("artifact `{}` is not `stage file`", artifact[i]));
        let art = stages
            .get(stage)
            .unwrap_or_else(|| panic!("row `{}`: no stage `{stage}` in the cache", quantity[i]));
        let (numbers, _) = read_parquet(&art.join(file)).unwrap();
        assert_eq!(
            value_in(&numbers, &statistic[i], &network[i], &convention[i]).map(f64::to_bits),
            Some(value.to_bits()),
            "row `{}`: {} does not hold our value",
            quantity[i],
            artifact[i]
        );
        assert!(
            report.contains(&format!("`{}`", artifact[i])),
            "REPORT.md does not name {}",
            artifact[i]
        );
        // Without an ensemble every row says why it has none; never "not yet computed".
        assert!(
            ensemble_note[i].starts_with("not ensembled: ")
                || ensemble_note[i] == "no ensemble (`ensemble.seeds = 0`)",
            "row `{}`: ensemble note `{}`",
            quantity[i],
            ensemble_note[i]
        );
    }
    let nest_rows: Vec<usize> = (0..artifact.len())
        .filter(|&i| artifact[i].starts_with("nest_comparison "))
        .collect();
    assert!(!nest_rows.is_empty());
    for &i in &nest_rows {
        assert!(ensemble_note[i].starts_with("not ensembled: "));
    }
    // "not yet computed" appears only where REPORT.md explains it, never in a row.
    for line in report.lines().filter(|l| l.contains(" numbers.parquet` |")) {
        assert!(!line.contains("not yet computed"), "{line}");
    }
    // The summary leads: it comes before the first section table.
    let summary_at = report.find("## Summary").expect("REPORT.md has no summary");
    assert!(summary_at < report.find("## Verdict rule").unwrap());

    // The verdict counts: README.md and the committed REPORT.md show what the stage computes now.
    let fresh = counts_block(&report, "the generated REPORT.md");
    for file in ["README.md", "REPORT.md"] {
        let text = std::fs::read_to_string(repo_root().join(file)).unwrap();
        assert_eq!(
            counts_block(&text, file),
            fresh,
            "the verdict counts in {file} are stale; the report stage now writes:\n{fresh}"
        );
    }

    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("report__report_rows", rows.join("\n"));
    });
}
