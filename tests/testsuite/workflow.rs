//! The workflow a forge runs (`.github/workflows/ci.yml`) is valid YAML, runs `.ci/run`, and on a
//! pull request puts `aniso diff --md` of the base branch into the job summary.

use crate::common;

use yaml_rust2::YamlLoader;

#[test]
fn the_workflow_parses_and_runs_the_ci_script_and_the_diff() {
    let path = common::repo_root().join(".github/workflows/ci.yml");
    let text = std::fs::read_to_string(&path).expect(".github/workflows/ci.yml");
    let docs = YamlLoader::load_from_str(&text).expect("the workflow is valid YAML");
    assert_eq!(docs.len(), 1, "one YAML document");
    let doc = &docs[0];
    let jobs = doc["jobs"].as_hash().expect("`jobs` is a mapping");
    assert!(!jobs.is_empty());
    let mut runs = Vec::new();
    for job in jobs.values() {
        for step in job["steps"].as_vec().expect("every job has `steps`") {
            if let Some(r) = step["run"].as_str() {
                runs.push((r.to_string(), step["if"].as_str().map(String::from)));
            }
        }
    }
    assert!(
        runs.iter()
            .any(|(r, cond)| r.trim() == "bash .ci/run" && cond.is_none()),
        "a step runs `bash .ci/run` unconditionally: {runs:?}"
    );
    let diff = runs
        .iter()
        .find(|(r, _)| r.contains("-- diff --md"))
        .expect("a step runs `aniso diff --md`");
    assert!(
        diff.0.contains("GITHUB_STEP_SUMMARY"),
        "the diff goes to the job summary"
    );
    assert_eq!(
        diff.1.as_deref(),
        Some("github.event_name == 'pull_request'")
    );
    // Triggered on pushes and pull requests.
    let on = &doc["on"];
    assert!(
        !on["push"].is_badvalue() && !on["pull_request"].is_badvalue(),
        "{on:?}"
    );
}
