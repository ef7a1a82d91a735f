//! Cross-check of the statistics on inputs nobody picked: `tools/crosscheck/stats_cases.py` draws 200
//! random cases per family from a seed (`ANISO_CROSSCHECK_SEED` picks another) and computes their
//! expected values live with scipy / statsmodels; `aniso stats-cases` must meet every one within the
//! tolerance the open vectors use (1e-10 for tests, intervals, BH and Fano factors, 1e-9 for the
//! elastic net), by the vectors' comparison rule.

use std::collections::BTreeMap;

use crate::reference::{path_str, run_aniso, run_python, seed, STATS};
use serde_json::Value;

const PER_FAMILY: usize = 200;
/// The families the generator must deliver (a family that silently disappeared would test nothing).
const FAMILIES: [&str; 18] = [
    "ttest_student",
    "ttest_welch",
    "levene_mean",
    "levene_median",
    "mwu_modern_no_ties",
    "mwu_modern_ties",
    "mwu_legacy_no_ties",
    "mwu_legacy_ties",
    "ks_exact",
    "ks_legacy",
    "fano",
    "elastic_net",
    "wilcoxon_no_ties",
    "wilcoxon_ties_zeros",
    "ttest_rel",
    "welch_ci",
    "paired_ci",
    "fdr_bh",
];

fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn stats_cases_equal_scipy_and_statsmodels_on_random_cases() {
    let Some(py) = STATS.python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (cases_path, results_path) = (
        dir.path().join("cases.json"),
        dir.path().join("results.json"),
    );
    let seed = seed(1);
    let said = run_python(
        &py,
        "stats_cases.py",
        &[
            "--seed",
            &seed.to_string(),
            "--per-family",
            &PER_FAMILY.to_string(),
            "--out",
            path_str(&cases_path),
        ],
    );
    run_aniso(&[
        "stats-cases",
        path_str(&cases_path),
        "--out",
        path_str(&results_path),
    ]);
    let (cases, results) = (read_json(&cases_path), read_json(&results_path));
    assert_eq!(
        results["skipped"].as_array().unwrap().len(),
        0,
        "skipped cases"
    );
    let outputs: BTreeMap<&str, &Value> = results["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r["id"].as_str().unwrap(), &r["outputs"]))
        .collect();

    // family → (cases, worst relative error, failures)
    let mut families: BTreeMap<&str, (usize, f64, Vec<String>)> = BTreeMap::new();
    for case in cases["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let family = case["meta"]["family"].as_str().unwrap();
        let (err, pass) = aniso::stats::cases::compare(case, outputs[id]);
        let entry = families.entry(family).or_default();
        entry.0 += 1;
        entry.1 = entry.1.max(err);
        if !pass {
            entry.2.push(format!(
                "{id}: max relative error {err:e}, tol {}",
                case["tol"]
            ));
        }
    }
    let counts: Vec<(&str, usize)> = families.iter().map(|(f, e)| (*f, e.0)).collect();
    for f in FAMILIES {
        assert_eq!(
            families.get(f).map(|e| e.0),
            Some(PER_FAMILY),
            "family {f}: cases per family {counts:?}"
        );
    }
    let failures: Vec<&String> = families.values().flat_map(|e| &e.2).collect();
    for (f, (n, worst, _)) in &families {
        eprintln!("{f:20} {n} cases, max relative error {worst:.2e}");
    }
    assert!(
        failures.is_empty(),
        "seed {seed}: {} of {} cases outside their tolerance ({}):\n{}",
        failures.len(),
        outputs.len(),
        said.trim(),
        failures
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}
