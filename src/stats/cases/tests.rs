use super::*;

fn load_cases() -> Value {
    load_vectors("cases.json")
}

fn load_vectors(name: &str) -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/vectors/stats")
        .join(name);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name} is not valid JSON: {e}"))
}

/// Every case of `paired_fdr.json` (Wilcoxon, paired t, the two intervals, BH, the p floors)
/// within its `tol` by the README's rule, and every Wilcoxon case computed by the method scipy's
/// `auto` chose (`meta.method_used`, which the generator confirmed against scipy).
#[test]
fn paired_fdr_vectors_pass_within_their_tolerance() {
    let doc = load_vectors("paired_fdr.json");
    let report = run_cases(&doc).expect("all cases are well formed");
    assert!(report.skipped.is_empty(), "skipped: {:?}", report.skipped);
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(report.results.len(), cases.len());
    let mut failures = Vec::new();
    let mut kinds = std::collections::BTreeMap::<&str, usize>::new();
    let mut methods = std::collections::BTreeMap::<String, usize>::new();
    for (case, result) in cases.iter().zip(&report.results) {
        assert_eq!(case["id"], result.id.as_str());
        *kinds.entry(case["kind"].as_str().unwrap()).or_default() += 1;
        let outputs = Value::Object(result.outputs.clone());
        let (err, pass) = compare(case, &outputs);
        if !pass {
            failures.push(format!("{}: max relative error {err:e}", result.id));
        }
        if let Some(want) = case["meta"].get("method_used") {
            *methods
                .entry(want.as_str().unwrap().to_string())
                .or_default() += 1;
            if outputs["method"] != *want {
                failures.push(format!(
                    "{}: method {} where scipy used {want}",
                    result.id, outputs["method"]
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    for kind in [
        "wilcoxon",
        "ttest_rel",
        "welch_ci",
        "paired_ci",
        "fdr_bh",
        "min_p_wilcoxon",
        "min_p_mannwhitney",
    ] {
        assert!(
            kinds.get(kind).is_some_and(|&n| n >= 9),
            "{kind}: {kinds:?}"
        );
    }
    for method in ["exact", "permutation", "asymptotic"] {
        assert!(methods.get(method).is_some_and(|&n| n >= 10), "{methods:?}");
    }
}

/// Every case of the open vector set, through the same entry point as `aniso stats-cases`,
/// each within its own `tol`. Optional cases included: none may be skipped.
#[test]
fn every_vector_case_passes_within_its_tolerance() {
    let doc = load_cases();
    let report = run_cases(&doc).expect("all cases are well formed");
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(report.results.len() + report.skipped.len(), cases.len());
    let mut table = Vec::new();
    let mut failed = 0;
    for result in &report.results {
        let case = cases
            .iter()
            .find(|c| c["id"] == result.id.as_str())
            .unwrap();
        let (err, pass) = compare(case, &Value::Object(result.outputs.clone()));
        table.push(format!(
            "{:<48} {:>10.3e}  tol {:.0e}  {}",
            result.id,
            err,
            case["tol"].as_f64().unwrap_or(1e-10),
            if pass { "ok" } else { "FAIL" }
        ));
        if !pass {
            failed += 1;
        }
    }
    for s in &report.skipped {
        table.push(format!("{:<48} skipped: {}", s.id, s.reason));
    }
    let table = table.join("\n");
    println!("{table}");
    assert!(
        report.skipped.is_empty() && failed == 0,
        "{failed} failed, {} skipped:\n{table}",
        report.skipped.len()
    );
}

#[test]
fn unknown_kind_is_skipped_and_reported() {
    let doc = json!({"meta": {}, "cases": [
        {"id": "a", "kind": "shapiro", "params": {}, "inputs": {"x": [1.0]}, "expected": {}, "tol": 1e-10},
        {"id": "b", "kind": "error_metrics", "inputs": {"target": [0.0, 2.0], "pred": [1.0, 2.0]}, "expected": {}}
    ]});
    let r = run_cases(&doc).unwrap();
    assert_eq!(r.skipped.len(), 1);
    assert_eq!(
        (r.skipped[0].id.as_str(), r.skipped[0].kind.as_str()),
        ("a", "shapiro")
    );
    assert_eq!(r.results[0].outputs["mse"], json!(0.5));
    let text = serde_json::to_value(&r).unwrap();
    assert!(text["meta"].is_object() && text["results"].is_array() && text["skipped"].is_array());
}

#[test]
fn malformed_cases_are_errors_naming_id_and_field() {
    let bad = [
        (
            json!({"id": "m1", "kind": "mannwhitneyu", "inputs": {"x": [1.0, 2.0]}}),
            "inputs.y",
        ),
        (
            json!({"id": "m2", "kind": "ttest_ind", "inputs": {"x": [1.0, "a"], "y": [1.0]}}),
            "inputs.x[1]",
        ),
        (
            json!({"id": "m3", "kind": "ols", "inputs": {"X": [[1.0, 2.0], [3.0]], "y": [1.0, 2.0]}}),
            "inputs.X row 1",
        ),
        (
            json!({"id": "m4", "kind": "ks_2samp", "params": {"alternative": "sideways"}, "inputs": {"x": [1.0], "y": [2.0]}}),
            "params.alternative",
        ),
        (
            json!({"id": "m5", "kind": "savgol_filter", "params": {"window_length": 5, "polyorder": 1, "mode": "mirror"}, "inputs": {"x": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]}}),
            "params.mode",
        ),
        (
            json!({"id": "m6", "kind": "elastic_net", "params": {"alpha": 0.1}, "inputs": {"X": [[1.0]], "y": [1.0]}}),
            "params.L1_wt",
        ),
        (
            json!({"id": "m7", "kind": "levene", "params": {"center": "mode"}, "inputs": {"samples": [[1.0], [2.0]]}}),
            "params.center",
        ),
        (
            json!({"id": "m8", "kind": "ttest_rel", "inputs": {"x": [1.0, 2.0], "y": [1.0]}}),
            "inputs.y",
        ),
        (
            json!({"id": "m9", "kind": "fdr_bh", "inputs": {"p": [0.1, 1.5]}}),
            "inputs.p[1]",
        ),
        (
            json!({"id": "m10", "kind": "wilcoxon", "params": {"correction": true}, "inputs": {"x": [1.0], "y": [0.0]}}),
            "params.correction",
        ),
        (
            json!({"id": "m11", "kind": "welch_ci", "params": {"confidence": 1.2}, "inputs": {"x": [1.0, 2.0], "y": [0.0, 3.0]}}),
            "params.confidence",
        ),
    ];
    for (case, field) in bad {
        let doc = json!({"meta": {}, "cases": [case.clone()]});
        let err = format!(
            "{:#}",
            run_cases(&doc).expect_err("malformed case must be an error")
        );
        let id = case["id"].as_str().unwrap();
        assert!(
            err.contains(id) && err.contains(field),
            "error for {id} should name {field}: {err}"
        );
    }
}

#[test]
fn compare_applies_floors_and_null_rule() {
    let case = json!({"expected": {"p": 1e-80, "v": [1.0, 0.0, null]}, "tol": 1e-10});
    // 1e-80 is compared relatively (floor 1e-300), the array zero absolutely (floor 1e-14).
    assert!(
        compare(
            &case,
            &json!({"p": 1.00000000001e-80, "v": [1.0, 1e-26, null]})
        )
        .1
    );
    assert!(!compare(&case, &json!({"p": 1.001e-80, "v": [1.0, 0.0, null]})).1);
    assert!(!compare(&case, &json!({"p": 1e-80, "v": [1.0, 1e-13, null]})).1);
    assert!(!compare(&case, &json!({"p": 1e-80, "v": [1.0, 0.0, 0.5]})).1);
    assert!(!compare(&case, &json!({"p": 1e-80, "v": [1.0, 0.0]})).1);
    assert!(!compare(&case, &json!({"v": [1.0, 0.0, null]})).1);
}
