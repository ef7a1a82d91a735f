//! `nest.engine = "nest-simulator"`: a reduced Fig. 3 comparison (2 locations, 2 networks, the
//! paper's 500 ms) with the NEST side in NEST 3.10 itself gives the same artifacts as the builtin
//! engine — every table equal, the figure byte for byte — under a stage key that records the engine
//! and NEST's version. A `nest.python` without NEST is a clear error.

use crate::common::*;
use crate::reference::{path_str, NEST};

const REDUCED: [(&str, &str); 2] = [("runs = ", "runs = 2"), ("ks_run = ", "ks_run = 1")];

fn manifest(ws: &Workspace) -> serde_json::Value {
    let text = std::fs::read_to_string(ws.artifact_dir("nest_comparison").join("manifest.json"));
    serde_json::from_str(&text.unwrap()).unwrap()
}

#[test]
fn nest_simulator_engine_gives_the_builtin_engines_artifacts() {
    let Some(py) = NEST.python() else { return };
    let python_line = format!("python = \"{}\"", path_str(&py));
    let builtin = Workspace::new(&REDUCED);
    let nest = Workspace::new(&REDUCED);
    nest.edit(&[
        ("engine = ", "engine = \"nest-simulator\""),
        ("python = ", &python_line),
    ]);
    for ws in [&builtin, &nest] {
        let out = ws.aniso(&["--jobs", "2", "run", "nest_comparison"]);
        assert!(out.status.success(), "{}", stderr(&out));
    }

    let (mb, mn) = (manifest(&builtin), manifest(&nest));
    assert_eq!(mb["config_slice"]["nest"]["engine"], "builtin");
    assert_eq!(mn["config_slice"]["nest"]["engine"], "nest-simulator");
    let version = mn["config_slice"]["nest"]["nest_version"].as_str().unwrap();
    assert!(version.starts_with("3.10"), "NEST {version}");
    assert!(mb["config_slice"]["nest"].get("python").is_none());
    assert_ne!(mb["key"], mn["key"], "the engine is part of the key");

    let (db, dn) = (
        builtin.artifact_dir("nest_comparison"),
        nest.artifact_dir("nest_comparison"),
    );
    let (fb, fn_) = (all_files(&db), all_files(&dn));
    assert_eq!(
        fb.keys().collect::<Vec<_>>(),
        fn_.keys().collect::<Vec<_>>(),
        "the same files"
    );
    let mut compared = 0;
    for (name, bytes) in &fb {
        if name == "manifest.json" {
            continue;
        }
        if name.ends_with(".parquet") {
            // The metadata records the config slice (and so the engine); the tables must be equal.
            let table = |d: &std::path::Path| aniso::table::read_parquet(&d.join(name)).unwrap().0;
            assert!(
                table(&db) == table(&dn),
                "{name} differs between the engines"
            );
        } else {
            assert!(bytes == &fn_[name], "{name} differs between the engines");
        }
        compared += 1;
    }
    assert!(compared >= 9, "compared only {compared} files");
    let ks = builtin.artifact("nest_comparison", "nest_spikes_ks_run.parquet");
    assert!(
        ks.n_rows() > 10_000,
        "{} NEST spikes: a silent run compares nothing",
        ks.n_rows()
    );
}

#[test]
fn nest_simulator_engine_without_nest_is_a_clear_error() {
    let ws = Workspace::new(&REDUCED);
    ws.edit(&[
        ("engine = ", "engine = \"nest-simulator\""),
        ("python = ", "python = \"no-such-dir/bin/python\""),
    ]);
    let out = ws.aniso(&["run", "nest_comparison"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("nest.python")
            && err.contains("no-such-dir/bin/python")
            && err.contains("tools/venv.sh nest"),
        "{err}"
    );
    ws.edit(&[("python = ", "python = \"\"")]);
    let err = stderr(&ws.aniso(&["status"]));
    assert!(err.contains("nest.python") && err.contains("line"), "{err}");
}
