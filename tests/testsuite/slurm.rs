//! A sweep through a real Slurm (the one-node cluster of `tools/slurm-local.sh`): the job array
//! and its collect job give the local run's artifacts byte for byte, every array task runs, and
//! a cancelled task resubmitted alone recomputes only its own stages.
//!
//! Needs `sbatch`/`squeue`/`sinfo` and a running cluster (`.ci/run` starts one). Outside CI a
//! missing cluster skips the test with a message; with `CI=true` it fails.

use crate::common::*;

use std::process::Command;
use std::time::{Duration, Instant};

fn slurm_available() -> bool {
    let ok = Command::new("sinfo")
        .args(["-h", "-o", "%t"])
        .output()
        .is_ok_and(|o| {
            o.status.success()
                && String::from_utf8_lossy(&o.stdout)
                    .lines()
                    .any(|l| ["idle", "mix", "alloc"].contains(&l.trim()))
        });
    if !ok {
        let msg = "no Slurm cluster answers `sinfo` (start one with `tools/slurm-local.sh start`)";
        assert!(std::env::var("CI").as_deref() != Ok("true"), "{msg}");
        eprintln!("skipping: {msg}");
    }
    ok
}

fn sh(cmd: &str, args: &[&str]) -> String {
    let out = Command::new(cmd).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{cmd} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

/// `sbatch --parsable ARGS` → the job id.
fn sbatch(args: &[&str]) -> String {
    let mut all = vec!["--parsable"];
    all.extend_from_slice(args);
    sh("sbatch", &all).split(';').next().unwrap().to_string()
}

/// Waits until Slurm no longer lists any of `jobs` as pending or running.
fn wait_for(jobs: &[&str], limit: Duration) {
    let deadline = Instant::now() + limit;
    loop {
        let q = sh("squeue", &["-h", "-o", "%i %T", "-j", &jobs.join(",")]);
        if q.is_empty() {
            return;
        }
        assert!(Instant::now() < deadline, "Slurm jobs still queued: {q}");
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// The final state of a job the controller still knows (`scontrol show job`).
fn job_state(job: &str) -> String {
    let text = sh("scontrol", &["-o", "show", "job", job]);
    text.split_whitespace()
        .find_map(|w| w.strip_prefix("JobState="))
        .unwrap_or("?")
        .to_string()
}

fn log_of(ws: &Workspace, needle: &str) -> Vec<String> {
    let dir = ws.path().join("data/slurm");
    let mut logs: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains(needle))
        .map(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            (name, std::fs::read_to_string(e.path()).unwrap())
        })
        .collect();
    // By file name: `tiny_<array>_<task>.out`, so task order for up to 10 tasks.
    logs.sort();
    logs.into_iter().map(|(_, text)| text).collect()
}

fn sweep_files(ws: &Workspace) -> Vec<(String, Vec<u8>)> {
    let dir = ws.artifact_dir("sweep-tiny");
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name() != "manifest.json")
        .map(|e| {
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn a_sweep_through_slurm_equals_the_local_run() {
    if !slurm_available() {
        return;
    }
    let local = Workspace::small(&[]);
    run_ok(&local, &["sweep", "tiny"]);

    // The whole flow: array of 3 shards (at most 2 at once) and the collect job after it.
    let ws = Workspace::small(&[]);
    let out = run_ok(
        &ws,
        &[
            "--jobs",
            "1",
            "sweep",
            "tiny",
            "--slurm",
            "--submit",
            "--shards",
            "3",
            "--max-running",
            "2",
            "--cpus-per-task",
            "1",
        ],
    );
    let text = stdout(&out);
    let words: Vec<&str> = text.split_whitespace().collect();
    let id_after = |w: &str| words[words.iter().position(|x| *x == w).unwrap() + 2].to_string();
    let (array, collect) = (id_after("array"), id_after("collect"));
    let script = std::fs::read_to_string(ws.path().join("sweep_tiny.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0-2%2"), "{script}");
    assert!(
        script.contains("--shard \"$SLURM_ARRAY_TASK_ID/3\""),
        "{script}"
    );
    wait_for(&[&array, &collect], Duration::from_secs(600));
    assert_eq!(job_state(&collect), "COMPLETED", "collect job {collect}");
    let task_logs = log_of(&ws, &format!("tiny_{array}_"));
    assert_eq!(task_logs.len(), 3, "one log per array task");
    for (i, log) in task_logs.iter().enumerate() {
        assert!(
            log.contains(&format!("shard {i}/3: units")),
            "task {i} did not run:\n{log}"
        );
    }
    let collect_log = log_of(&ws, "tiny_collect_").join("\n");
    assert_eq!(
        computed_in(&collect_log),
        vec!["sweep[tiny]".to_string()],
        "{collect_log}"
    );
    assert_eq!(
        sweep_files(&ws),
        sweep_files(&local),
        "Slurm and local sweep artifacts differ"
    );

    // Cancel one task mid-run, resubmit it alone: it recomputes only its own stages.
    let ws = Workspace::small(&[]);
    run_ok(
        &ws,
        &[
            "--jobs",
            "1",
            "sweep",
            "tiny",
            "--slurm",
            "--shards",
            "2",
            "--cpus-per-task",
            "1",
        ],
    );
    let script = ws.path().join("sweep_tiny.sbatch");
    let script = script.to_str().unwrap();
    let array = sh(
        "sbatch",
        &[
            "--parsable",
            "--export=ALL,ANISO_TEST_STAGE_DELAY_MS=1500",
            script,
        ],
    );
    let array = array.split(';').next().unwrap().to_string();
    let task1 = format!("{array}_1");
    let deadline = Instant::now() + Duration::from_secs(120);
    while sh("squeue", &["-h", "-o", "%T", "-j", &task1]) != "RUNNING" {
        assert!(Instant::now() < deadline, "task 1 never started");
        std::thread::sleep(Duration::from_millis(200));
    }
    std::thread::sleep(Duration::from_secs(3));
    sh("scancel", &[&task1]);
    wait_for(&[&array], Duration::from_secs(600));
    assert_eq!(job_state(&format!("{array}_0")), "COMPLETED");
    assert_eq!(job_state(&task1), "CANCELLED");
    // What shard 0 computed is cached now; shard 1's stages are what the resubmission may compute.
    let shard0: Vec<String> = computed_in(&log_of(&ws, &format!("tiny_{array}_0")).join("\n"));
    let again = sbatch(&["--array=1", script]);
    wait_for(&[&again], Duration::from_secs(600));
    let log = log_of(&ws, &format!("tiny_{again}_1")).join("\n");
    let recomputed = computed_in(&log);
    assert!(log.contains("shard 1/2: units"), "{log}");
    assert!(
        !recomputed.is_empty(),
        "the cancelled task left work undone:\n{log}"
    );
    for name in &recomputed {
        assert!(
            !shard0.contains(name),
            "{name} was computed by shard 0 already, yet recomputed"
        );
        assert!(
            name.contains("seed 1001") || name.starts_with("trajectories"),
            "{name} is not one of shard 1's stages (seed 1001)"
        );
    }
    let collect = ws.path().join("sweep_tiny.collect.sbatch");
    let c = sbatch(&[collect.to_str().unwrap()]);
    wait_for(&[&c], Duration::from_secs(600));
    assert_eq!(sweep_files(&ws), sweep_files(&local));
}
