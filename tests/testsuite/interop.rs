//! Every Parquet artifact of a small pipeline run (every stage, one ensemble seed) is read by
//! pyarrow, polars and DuckDB with exactly the columns and types docs/artifacts.md documents and
//! no nulls where it documents none (`tests/interop_check.py` says what is compared).
//!
//! Needs a Python with pyarrow, polars and duckdb: `$ANISO_PYTHON`, else the `.venv` that
//! `tools/venv.sh pyarrow` creates (in `$ANISO_VENV_DIR` when set, else in the repository). The
//! README's test command creates it. Without one the test fails (it never skips).

use crate::common::*;

const IMPORTS: &str = "import pyarrow, polars, duckdb";

/// Three input locations of the anisotropic network, one seed, with a read-out over two.
const LOCATIONS: &str = r#"
[sweeps.loc]
seeds = 1
networks = ["anisotropic"]
stages = ["stability"]
zip = true
study = "locations"
readout_locations = [1, 2]

[sweeps.loc.axes]
"protocol.anisotropic.patch_row" = [24, 24, 5]
"protocol.anisotropic.patch_col" = [44, 30, 5]
"#;

fn python_with_readers() -> String {
    let mut candidates: Vec<String> = std::env::var("ANISO_PYTHON").into_iter().collect();
    if let Ok(dir) = std::env::var("ANISO_VENV_DIR") {
        candidates.push(format!("{dir}/.venv/bin/python"));
    }
    candidates.push(repo_root().join(".venv/bin/python").display().to_string());
    for py in &candidates {
        let ok = std::process::Command::new(py)
            .args(["-c", IMPORTS])
            .output()
            .map(|o| o.status.success());
        if ok.unwrap_or(false) {
            return py.clone();
        }
    }
    panic!(
        "no Python with pyarrow, polars and duckdb found (tried {candidates:?}); create one with \
         `tools/venv.sh pyarrow` (it honours ANISO_VENV_DIR) or set ANISO_PYTHON"
    );
}

#[test]
fn pyarrow_polars_and_duckdb_read_every_artifact_as_documented() {
    let py = python_with_readers();
    // One ensemble seed, so that the ensemble's artifacts are read too, and a one-seed sweep
    // whose default point is that ensemble member (only the shift-0 chain is new).
    let ws = paper_run().copy();
    ws.edit(&[("seeds = ", "seeds = 1")]);
    let text = std::fs::read_to_string(ws.config()).unwrap();
    ws.write_config(&format!(
        "{text}{}",
        TINY_SWEEP.replace("seeds = 2", "seeds = 1")
    ));
    let out = ws.aniso(&["all"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = ws.aniso(&["sweep", "tiny"]);
    assert!(out.status.success(), "{}", stderr(&out));
    // A locations study writes tables of its own.
    let text = std::fs::read_to_string(ws.config()).unwrap();
    ws.write_config(&format!("{text}{LOCATIONS}"));
    let out = ws.aniso(&["sweep", "loc"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let check = std::process::Command::new(py)
        .arg(repo_root().join("tests/interop_check.py"))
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
    assert!(
        stdout(&check).contains("read by pyarrow, polars and DuckDB"),
        "{}",
        stdout(&check)
    );
}
