//! `aniso stats-cases` end to end: every open vector case within its own tolerance, unknown kinds
//! reported and skipped, malformed cases named.

use crate::common::*;

fn run(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_aniso"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn every_vector_case_passes_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results.json");
    let cases_path = vectors_dir().join("stats/cases.json");
    let o = run(&[
        "stats-cases",
        cases_path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cases: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cases_path).unwrap()).unwrap();
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let by_id: std::collections::BTreeMap<&str, &serde_json::Value> = results["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r["id"].as_str().unwrap(), &r["outputs"]))
        .collect();
    let mut failures = Vec::new();
    for case in cases["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let outputs = by_id
            .get(id)
            .unwrap_or_else(|| panic!("case {id} has no result"));
        let (err, pass) = aniso::stats::cases::compare(case, outputs);
        if !pass {
            failures.push(format!(
                "{id}: max relative error {err:e}, tol {}",
                case["tol"]
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn unknown_kind_is_skipped_and_malformed_case_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let cases = dir.path().join("cases.json");
    let out = dir.path().join("results.json");
    std::fs::write(&cases, r#"{"meta": {}, "cases": [
        {"id": "a", "kind": "levene", "params": {"center": "mean"}, "inputs": {"samples": [[1,2,3],[2,4,7]]}},
        {"id": "b", "kind": "fligner", "params": {}, "inputs": {}}]}"#).unwrap();
    let o = run(&[
        "stats-cases",
        cases.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("skipped case b (kind `fligner`)"),
        "{}",
        stderr(&o)
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(r["results"].as_array().unwrap().len(), 1);
    assert_eq!(r["skipped"][0]["id"], "b");

    std::fs::write(&cases, r#"{"meta": {}, "cases": [
        {"id": "bad1", "kind": "ttest_ind", "params": {"equal_var": true}, "inputs": {"x": [1, "two"], "y": [3, 4]}}]}"#).unwrap();
    let o = run(&[
        "stats-cases",
        cases.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("bad1") && stderr(&o).contains("inputs.x"),
        "{}",
        stderr(&o)
    );
}
