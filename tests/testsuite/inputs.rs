//! Inputs outside the cache are checked before the first stage runs, and a config in another
//! directory resolves its paths against its own directory (or takes absolute ones).

use crate::common::*;

fn no_stage_ran(ws: &Workspace, out: &std::process::Output) {
    assert!(
        !stdout(out).contains(" computed in "),
        "a stage ran before the input error:\n{}",
        stdout(out)
    );
    if !ws.cache().exists() {
        return;
    }
    let artifacts: Vec<String> = all_files(&ws.cache())
        .into_keys()
        .filter(|k| k.ends_with("manifest.json"))
        .collect();
    assert!(
        artifacts.is_empty(),
        "artifacts were written: {artifacts:?}"
    );
}

#[test]
fn a_missing_trajectory_file_stops_the_run_before_any_stage() {
    let ws = Workspace::small(&[(
        "  \"data/trajectories/3_unhide.csv\",",
        "  \"data/trajectories/3_unhide_missing.csv\",",
    )]);
    let out = ws.aniso(&["all"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("3_unhide_missing.csv") && err.contains("readout.trajectories"),
        "{err}"
    );
    no_stage_ran(&ws, &out);
}

#[test]
fn a_malformed_trajectory_file_stops_the_run_before_any_stage() {
    let ws = Workspace::small(&[("  \"data/trajectories/0_hide.csv\",", "  \"broken.csv\",")]);
    let good = std::fs::read_to_string(repo_root().join("data/trajectories/0_hide.csv")).unwrap();
    let mut lines: Vec<&str> = good.lines().collect();
    lines[5] = "0.05,0.4,not-a-number,0.1";
    std::fs::write(ws.path().join("broken.csv"), lines.join("\n")).unwrap();
    let out = ws.aniso(&["run", "readout"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("broken.csv") && err.contains("not-a-number"),
        "{err}"
    );
    no_stage_ran(&ws, &out);
}

#[test]
fn a_config_in_another_directory_runs_through_to_the_report() {
    // The config lives in one directory, the data (cache) in another given as an absolute path,
    // and the trajectories are absolute paths into the repository: nothing is looked up relative
    // to the working directory.
    let ws = Workspace::small(&[]);
    let data = tempfile::tempdir().unwrap();
    let traj = repo_root().join("data/trajectories");
    let mut text = std::fs::read_to_string(ws.config()).unwrap();
    text = text.replacen(
        "data_dir = \"data\"",
        &format!("data_dir = \"{}\"", data.path().display()),
        1,
    );
    text = text.replace("\"data/trajectories/", &format!("\"{}/", traj.display()));
    let elsewhere = tempfile::tempdir().unwrap();
    let config = elsewhere.path().join("my-config.toml");
    std::fs::write(&config, text).unwrap();
    let cwd = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_aniso"))
        .arg("--config")
        .arg(&config)
        .args(["--quiet", "run", "report"])
        .current_dir(cwd.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        elsewhere.path().join("REPORT.md").exists(),
        "REPORT.md goes next to the config"
    );
    assert!(data.path().join("cache").is_dir());
    assert!(
        std::fs::read_dir(cwd.path()).unwrap().next().is_none(),
        "nothing is written to the working directory"
    );
}
