//! The stage DAG: caching, exact invalidation, verification, atomicity, determinism.

use crate::common::*;

#[test]
fn second_run_recomputes_nothing_and_status_is_fresh() {
    let (run, ws) = (paper_run(), paper_run().copy());
    assert!(!computed(&run.out).is_empty());
    // The committed outputs beside it, as in the repository: a warm run then keeps every sweep's
    // committed lines and says so (the longest lines a warm run prints).
    for file in ["NUMBERS.csv", "SWEEPS.md", "FINDINGS.md"] {
        std::fs::copy(repo_root().join(file), ws.path().join(file)).unwrap();
    }
    let second = run_ok(&ws, &["all"]);
    let printed = format!("{}{}", stdout(&second), stderr(&second));
    assert!(printed.contains("kept the committed lines of"), "{printed}");
    for line in printed.lines() {
        assert!(
            line.chars().count() <= 100,
            "a warm run's line is wider than 100 columns ({}): {line}",
            line.chars().count()
        );
    }
    assert_eq!(
        computed(&second),
        Vec::<String>::new(),
        "{}",
        stdout(&second)
    );
    assert!(stdout(&second).contains("stages cached, nothing to do"));
    let status = run_ok(&ws, &["status"]);
    for line in stdout(&status).lines() {
        assert!(
            line.split_whitespace().nth(1) == Some("fresh"),
            "not fresh: {line}"
        );
    }
}

#[test]
fn changing_one_parameter_recomputes_exactly_its_downstream() {
    let ws = Workspace::new(&[]);
    run_ok(&ws, &["run", "connectivity"]);
    ws.edit(&[("p_conn = 0.035", "p_conn = 0.030")]);
    let status = stdout(&run_ok(&ws, &["status"]));
    let random_line = status
        .lines()
        .find(|l| l.starts_with("connectivity[random]"))
        .unwrap();
    assert!(
        random_line.contains("stale") && random_line.contains("network.p_conn: 0.035 → 0.03"),
        "{status}"
    );
    assert!(
        status
            .lines()
            .any(|l| l.starts_with("connectivity[anisotropic]") && l.contains("fresh")),
        "{status}"
    );
    let again = run_ok(&ws, &["run", "connectivity"]);
    assert_eq!(computed(&again), vec!["connectivity[random]".to_string()]);
}

#[test]
fn truncated_or_edited_artifact_is_detected_and_rebuilt() {
    let ws = Workspace::new(&[]);
    run_ok(&ws, &["run", "connectivity[anisotropic]"]);
    let stage_dir = ws.cache().join("connectivity-anisotropic");
    let key_dir = std::fs::read_dir(&stage_dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.is_dir())
        .unwrap();
    let edges = key_dir.join("edges.parquet");
    let original = std::fs::read(&edges).unwrap();

    std::fs::write(&edges, &original[..original.len() / 2]).unwrap();
    let out = run_ok(&ws, &["run", "connectivity[anisotropic]"]);
    assert!(
        stderr(&out).contains("failed verification") && stderr(&out).contains("truncated"),
        "{}",
        stderr(&out)
    );
    assert_eq!(
        computed(&out),
        vec!["connectivity[anisotropic]".to_string()]
    );
    assert_eq!(
        std::fs::read(&edges).unwrap(),
        original,
        "rebuilt artifact equals the original"
    );

    let mut edited = original.clone();
    let mid = edited.len() / 2;
    edited[mid] ^= 0xff;
    std::fs::write(&edges, &edited).unwrap();
    let out = run_ok(&ws, &["run", "connectivity[anisotropic]"]);
    assert!(
        stderr(&out).contains("does not match its recorded blake3 hash"),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read(&edges).unwrap(), original);
}

#[test]
fn a_run_killed_mid_stage_leaves_nothing_that_is_read_later() {
    let ws = Workspace::new(&[]);
    let out = ws.aniso_env(
        &["run", "connectivity[random]"],
        &[("ANISO_TEST_ABORT_IN_STAGE", "connectivity-random")],
    );
    assert!(!out.status.success(), "the abort hook must kill the run");
    let stage_dir = ws.cache().join("connectivity-random");
    let entries: Vec<String> = std::fs::read_dir(&stage_dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    assert!(
        entries.iter().all(|n| n.starts_with(".tmp-")),
        "only a temporary directory may exist: {entries:?}"
    );
    let status = stdout(&run_ok(&ws, &["status"]));
    assert!(
        status
            .lines()
            .any(|l| l.starts_with("connectivity[random]") && l.contains("missing")),
        "{status}"
    );
    let out = run_ok(&ws, &["run", "connectivity[random]"]);
    assert_eq!(computed(&out), vec!["connectivity[random]".to_string()]);
    let entries: Vec<String> = std::fs::read_dir(&stage_dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    assert!(
        !entries.iter().any(|n| n.starts_with(".tmp-")),
        "orphaned temporary directory is cleaned: {entries:?}"
    );
}

#[test]
fn same_config_gives_identical_bytes_for_one_and_two_threads() {
    let (a, b) = (paper_run_one_thread().copy(), paper_run().copy());
    let (fa, fb) = (all_files(&a.cache()), all_files(&b.cache()));
    // `timings` holds wall-clock measurements and `report` prints them: the two documented
    // exceptions to bit-reproducibility (docs/design.md, "Determinism"). Everything else must be identical.
    let parquet: Vec<&String> = fa
        .keys()
        .filter(|k| {
            k.ends_with(".parquet") && !k.starts_with("timings/") && !k.starts_with("report/")
        })
        .collect();
    assert!(!parquet.is_empty());
    for k in parquet {
        assert_eq!(fa.get(k), fb.get(k), "{k} differs between 1 and 2 threads");
    }
}

#[test]
fn two_processes_on_one_cache_do_not_corrupt_it() {
    let ws = Workspace::new(&[]);
    let spawn = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_aniso"))
            .arg("--config")
            .arg(ws.config())
            .args(["--quiet", "run", "connectivity"])
            .spawn()
            .unwrap()
    };
    let (mut p1, mut p2) = (spawn(), spawn());
    assert!(p1.wait().unwrap().success() && p2.wait().unwrap().success());
    let status = stdout(&run_ok(&ws, &["status"]));
    assert!(
        status
            .lines()
            .filter(|l| l.starts_with("connectivity"))
            .all(|l| l.contains("fresh")),
        "{status}"
    );
    let again = run_ok(&ws, &["run", "connectivity"]);
    assert!(computed(&again).is_empty());
}

#[test]
fn unknown_stage_name_lists_the_stages() {
    let ws = Workspace::new(&[]);
    let out = ws.aniso(&["run", "conectivity"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("unknown stage `conectivity`")
            && stderr(&out).contains("connectivity"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn clean_removes_the_cache() {
    let ws = Workspace::new(&[]);
    run_ok(&ws, &["run", "connectivity"]);
    let out = run_ok(&ws, &["clean"]);
    assert!(
        stdout(&out).contains("removed 2 cached artifact(s)"),
        "{}",
        stdout(&out)
    );
    let status = stdout(&run_ok(&ws, &["status"]));
    assert!(status.lines().all(|l| l.contains("missing")), "{status}");
}
