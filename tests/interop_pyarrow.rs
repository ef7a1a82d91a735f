//! Every Parquet artifact is readable by Python's pyarrow with exactly the columns and types the
//! docs/artifacts.md documents. Needs a Python with pyarrow: `$ANISO_PYTHON`, or the
//! repository's `.venv` (README: `python3 -m venv .venv && .venv/bin/pip install pyarrow`).

mod common;
use common::*;

fn python_with_pyarrow() -> String {
    let candidates: Vec<String> = std::env::var("ANISO_PYTHON")
        .into_iter()
        .chain(std::iter::once(
            repo_root().join(".venv/bin/python").display().to_string(),
        ))
        .collect();
    for py in &candidates {
        let ok = std::process::Command::new(py)
            .args(["-c", "import pyarrow"])
            .output()
            .map(|o| o.status.success());
        if ok.unwrap_or(false) {
            return py.clone();
        }
    }
    panic!(
        "no Python with pyarrow found (tried {candidates:?}); create one with \
         `python3 -m venv .venv && .venv/bin/pip install pyarrow` or set ANISO_PYTHON"
    );
}

#[test]
fn pyarrow_reads_every_artifact_as_documented() {
    let py = python_with_pyarrow();
    let ws = Workspace::new(&[]);
    let out = ws.aniso(&["all"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let check = std::process::Command::new(py)
        .arg(repo_root().join("tests/pyarrow_schema.py"))
        .arg(ws.cache())
        .arg(repo_root().join("docs/artifacts.md"))
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}\n{}",
        stdout(&check),
        stderr(&check)
    );
}
