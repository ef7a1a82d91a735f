//! Sweeps: one stage graph with variants, shards whose union is the local run, many writers on
//! one cache, a writer killed mid-stage, config errors, and the summary numbers (snapshot).

use crate::common::*;
use crate::reference;

use std::collections::BTreeMap;
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// One sequential run of the tiny sweep that every test compares with (computed once per
/// test binary), and what it printed.
fn reference() -> &'static (Workspace, std::process::Output) {
    static REF: OnceLock<(Workspace, std::process::Output)> = OnceLock::new();
    REF.get_or_init(|| {
        let dir = tempfile::Builder::new()
            .prefix("sweep-reference-")
            .tempdir_in(shared_runs_dir())
            .unwrap();
        let ws = Workspace::small_in(dir, &[]);
        let out = run_ok(&ws, &["sweep", "tiny"]);
        (ws, out)
    })
}

/// Whether any temporary directory exists in the cache (tolerates directories vanishing while
/// it looks, as they do under a running writer).
fn has_temp_dir(cache: &std::path::Path) -> bool {
    let Ok(stages) = std::fs::read_dir(cache) else {
        return false;
    };
    stages.flatten().any(|s| {
        std::fs::read_dir(s.path()).is_ok_and(|mut e| {
            e.any(|x| x.is_ok_and(|x| x.file_name().to_string_lossy().starts_with(".tmp-")))
        })
    })
}

/// Every artifact file of a cache (`<stage>/<key>/<file>` → bytes), manifests excluded (they
/// record compute times).
pub fn artifacts(ws: &Workspace) -> BTreeMap<String, Vec<u8>> {
    all_files(&ws.cache())
        .into_iter()
        .filter(|(k, _)| {
            let parts: Vec<&str> = k.split('/').collect();
            parts.len() == 3
                && !parts[0].starts_with('.')
                && !parts[1].starts_with('.')
                && parts[2] != "manifest.json"
        })
        .collect()
}

fn assert_same_artifacts(a: &Workspace, b: &Workspace) {
    let (fa, fb) = (artifacts(a), artifacts(b));
    assert_eq!(
        fa.keys().collect::<Vec<_>>(),
        fb.keys().collect::<Vec<_>>(),
        "the two caches hold different artifacts"
    );
    for (k, v) in &fa {
        assert!(&fb[k] == v, "{k} differs");
    }
}

#[test]
fn a_local_sweep_shares_stages_and_its_shards_add_up_to_it() {
    let (local, out) = reference();
    let done = computed(out);
    // The random network does not read the anisotropic shift: one chain per seed serves both
    // points, so each random stage line stands for two instances.
    for seed in [1000, 1001] {
        for stage in ["connectivity", "drive", "spikes", "stability", "readout"] {
            let line = format!("{stage}[random, tiny p0 seed {seed}] (+1)");
            assert!(done.contains(&line), "{line} not in {done:?}");
        }
    }
    assert_eq!(
        done.iter().filter(|l| l.contains("[random")).count(),
        10,
        "{done:?}"
    );
    assert!(done.contains(&"sweep[tiny]".to_string()));
    let sweeps_md = std::fs::read_to_string(local.path().join("SWEEPS.md")).unwrap();
    assert!(sweeps_md.contains("## `tiny`") && sweeps_md.contains("What it says"));
    assert!(
        sweeps_md.contains("Not computed yet for the current config: run `aniso sweep anisotropy`")
    );
    assert!(local.path().join("figures/sweep_tiny.png").exists());
    assert!(local.path().join("figures/sweep_tiny.svg").exists());

    let long = local.artifact("sweep-tiny", "sweep.parquet");
    // 2 points × 2 seeds × 2 networks, every chain reports metrics.
    let mut chains: Vec<(u32, u64, String)> = (0..long.n_rows())
        .map(|i| {
            (
                long.u32s("point").unwrap()[i],
                long.ints("seed").unwrap()[i] as u64,
                long.strs("network").unwrap()[i].clone(),
            )
        })
        .collect();
    chains.sort();
    chains.dedup();
    assert_eq!(chains.len(), 8);
    assert!(long.has("network.anisotropic.shift_grid_units"));

    // Every chain carries its drive, whatever the sweep's `stages`: the 25 numbers of one of
    // its network's drive.parquet files, exactly, and the weights' rounding error (0: no rule
    // rewrote the stated mantissas).
    let columns = [
        "mean_draws",
        "mean_distinct_targets",
        "mean_synapses",
        "mean_summed_weight_per_target",
        "relative_to_side_60",
    ];
    let (metric, value) = (long.strs("metric").unwrap(), long.f64s("value").unwrap());
    for net in ["anisotropic", "random"] {
        let mut artifacts = Vec::new();
        for dir in std::fs::read_dir(local.cache().join(format!("drive-{net}"))).unwrap() {
            let file = dir.unwrap().path().join("drive.parquet");
            let Ok((t, _)) = aniso::table::read_parquet(&file) else {
                continue;
            };
            let pairs = t.strs("pair").unwrap();
            let mut v = BTreeMap::new();
            for c in columns {
                for (p, x) in pairs.iter().zip(t.f64s(c).unwrap()) {
                    v.insert(format!("drive_{p}_{c}"), x.to_bits());
                }
            }
            artifacts.push(v);
        }
        let mut seen = Vec::new();
        for chain in chains.iter().filter(|c| c.2 == net) {
            let mut v = BTreeMap::new();
            let mut rounding = None;
            for i in 0..long.n_rows() {
                let here = (
                    long.u32s("point").unwrap()[i],
                    long.ints("seed").unwrap()[i] as u64,
                    long.strs("network").unwrap()[i].clone(),
                );
                if &here != chain {
                    continue;
                }
                if metric[i].starts_with("drive_") {
                    v.insert(metric[i].clone(), value[i].to_bits());
                } else if metric[i] == "weight_rounding_error_max" {
                    rounding = Some(value[i]);
                }
            }
            assert_eq!(v.len(), 25, "{chain:?}: {v:?}");
            assert_eq!(rounding, Some(0.0), "{chain:?}");
            assert!(
                artifacts.contains(&v),
                "{chain:?}: no drive.parquet has its drive"
            );
            seen.push(v);
        }
        seen.sort();
        seen.dedup();
        // The anisotropic network differs by shift and seed, the random one by seed only.
        assert_eq!(
            seen.len(),
            if net == "anisotropic" { 4 } else { 2 },
            "{net}"
        );
    }

    // Shards into a second cache, then the collect step: it computes only the sweep stage, and
    // the cache equals the local run's byte for byte.
    let sharded = Workspace::small(&[]);
    for shard in ["0/3", "1/3", "2/3"] {
        let out = run_ok(&sharded, &["sweep", "tiny", "--shard", shard]);
        assert!(
            stdout(&out).contains(&format!("shard {shard}: units")),
            "{}",
            stdout(&out)
        );
        assert!(!computed(&out).contains(&"sweep[tiny]".to_string()));
    }
    let collect = run_ok(&sharded, &["sweep", "tiny"]);
    assert_eq!(computed(&collect), vec!["sweep[tiny]".to_string()]);
    assert_same_artifacts(local, &sharded);

    // `status --sweep` sees every instance fresh; `run` accepts a variant instance.
    let status = stdout(&run_ok(&sharded, &["status", "--sweep", "tiny"]));
    assert!(status.lines().all(|l| l.contains(" fresh ")), "{status}");
    let again = run_ok(
        &sharded,
        &["run", "readout[anisotropic, tiny p1 seed 1001]"],
    );
    assert!(computed(&again).is_empty());
}

#[test]
fn the_default_point_reuses_the_ensembles_artifacts() {
    let ws = Workspace::small(&[("seeds = 0", "seeds = 2")]);
    run_ok(&ws, &["run", "ensemble"]);
    let out = run_ok(&ws, &["sweep", "tiny"]);
    let done = computed(&out);
    // Only the shift-0 anisotropic chains, every chain's drive (the ensemble does not read it;
    // the random network's serves both shifts) and the sweep stage are new.
    assert!(
        done.iter().all(|l| l.contains("[anisotropic, tiny p0 seed")
            || l.starts_with("drive[")
            || l == "sweep[tiny]"),
        "{done:?}"
    );
    assert_eq!(done.len(), 2 * 4 + 2 * 3 + 1, "{done:?}");
}

#[test]
fn four_overlapping_writers_leave_the_sequential_result() {
    let sequential = &reference().0;
    let shared = Workspace::small(&[]);
    let spawn = |shard: &str| {
        Command::new(env!("CARGO_BIN_EXE_aniso"))
            .arg("--config")
            .arg(shared.config())
            .args(["--jobs", "1", "--quiet", "sweep", "tiny", "--shard", shard])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let writers: Vec<_> = ["0/2", "1/2", "0/3", "2/3"]
        .iter()
        .map(|s| spawn(s))
        .collect();
    for w in writers {
        let out = w.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let collect = run_ok(&shared, &["sweep", "tiny"]);
    assert_eq!(computed(&collect), vec!["sweep[tiny]".to_string()]);
    let status = stdout(&run_ok(&shared, &["status", "--sweep", "tiny"]));
    assert!(status.lines().all(|l| l.contains(" fresh ")), "{status}");
    assert_same_artifacts(sequential, &shared);
    // No leftovers: no temporary directories, no lock files.
    let leftovers: Vec<String> = all_files(&shared.cache())
        .into_keys()
        .filter(|k| k.contains("/.tmp-") || k.starts_with(".locks/"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_writer_killed_mid_stage_loses_nothing_another_writer_needs() {
    let sequential = &reference().0;
    let ws = Workspace::small(&[]);
    // The victim computes slowly (every stage lasts at least 2 s) and is killed while it holds
    // a stage's lock with a half-written temporary directory.
    let mut victim = Command::new(env!("CARGO_BIN_EXE_aniso"))
        .arg("--config")
        .arg(ws.config())
        .args(["--jobs", "1", "--quiet", "sweep", "tiny"])
        .env("ANISO_TEST_STAGE_DELAY_MS", "2000")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        if has_temp_dir(&ws.cache()) || Instant::now() > deadline {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    // A second writer starts while the victim holds its lock, and the victim dies (SIGKILL).
    let survivor = Command::new(env!("CARGO_BIN_EXE_aniso"))
        .arg("--config")
        .arg(ws.config())
        .args(["--jobs", "1", "sweep", "tiny"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    victim.kill().unwrap();
    victim.wait().unwrap();
    let out = survivor.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let status = stdout(&run_ok(&ws, &["status", "--sweep", "tiny"]));
    assert!(status.lines().all(|l| l.contains(" fresh ")), "{status}");
    assert_same_artifacts(sequential, &ws);
}

#[test]
fn sweep_config_errors_are_named_and_nothing_is_written() {
    let cases: [(&str, &str); 6] = [
        (
            "\"network.anisotropic.shift_grid_units\" = [0, 1]",
            "\"network.anisotropic.no_such_key\" = [0, 1]",
        ),
        (
            "\"network.anisotropic.shift_grid_units\" = [0, 1]",
            "\"network.anisotropic.shift_grid_units\" = [0, 999]",
        ),
        (
            "\"network.anisotropic.shift_grid_units\" = [0, 1]",
            "\"network.anisotropic.shift_grid_units\" = []",
        ),
        ("seeds = 2", "seeds = 0"),
        (
            "\"network.anisotropic.shift_grid_units\" = [0, 1]",
            "\"network.anisotropic.shift_grid_units\" = [1, 1]",
        ),
        (
            "\"network.anisotropic.shift_grid_units\" = [0, 1]",
            "\"network.anisotropic.shift_grid_units\" = [0.5, 1]",
        ),
    ];
    let expected = [
        "`network.anisotropic.no_such_key` is not a key of the config",
        "999 is outside 0..=30",
        "the axis has no values",
        "`sweeps.tiny.seeds`: 0 is outside 1..=1000",
        "duplicate point: points 0 and 1",
        "invalid type: floating point `0.5`, expected u32",
    ];
    for ((from, to), want) in cases.iter().zip(expected) {
        let ws = Workspace::small(&[]);
        let text = std::fs::read_to_string(ws.config()).unwrap();
        let at = text.find("[sweeps.tiny]").unwrap();
        let (head, tail) = text.split_at(at);
        ws.write_config(&format!("{head}{}", tail.replacen(from, to, 1)));
        let out = ws.aniso(&["sweep", "tiny"]);
        assert_eq!(out.status.code(), Some(2), "{to}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(
            err.contains(want) && err.contains("line "),
            "{to}: expected `{want}` with a line in:\n{err}"
        );
        assert!(!ws.cache().exists(), "{to}: something was written");
    }
}

#[test]
fn the_small_sweeps_summary_numbers() {
    let ws = &reference().0;
    let t = ws.artifact("sweep-tiny", "sweep_summary.parquet");
    let round = |v: f64| -> serde_json::Value {
        if v.is_finite() {
            serde_json::json!(format!("{v:.4e}"))
        } else {
            serde_json::Value::Null
        }
    };
    let cols = [
        "mean",
        "sd",
        "vs_default_p",
        "vs_random_p",
        "vs_random_q",
        "vs_random_effect",
        "trend_p",
    ];
    let rows: Vec<serde_json::Value> = (0..t.n_rows())
        .map(|i| {
            let mut r = serde_json::json!({
                "point": t.u32s("point").unwrap()[i],
                "network": t.strs("network").unwrap()[i],
                "metric": t.strs("metric").unwrap()[i],
                "convention": t.strs("convention").unwrap()[i],
                "n": t.u32s("n").unwrap()[i],
                "silent_seeds": t.u32s("silent_seeds").unwrap()[i],
                "vs_random_test": t.strs("vs_random_test").unwrap()[i],
            });
            for c in cols {
                r[c] = round(t.f64s(c).unwrap()[i]);
            }
            r
        })
        .collect();
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_json_snapshot!("sweep__tiny_sweep_summary", rows);
    });
}

/// Recomputes every comparison of a sweep's current artifact with scipy
/// (`tools/crosscheck/recheck_sweep.py`), which also checks that every claimed difference in its
/// section quotes q < 0.05.
fn recheck_with_scipy(ws: &Workspace, stage_dir: &str) -> String {
    let Some(py) = reference::STATS.python() else {
        return String::new();
    };
    let dir = ws.artifact_dir(stage_dir);
    reference::run_python(&py, "recheck_sweep.py", &[dir.to_str().unwrap()])
}

/// Six seeds of the small networks at two points, the second without input (input weight 1
/// cannot make a patch neuron fire): every chain there is silent.
const SILENT_SWEEP: &str = r#"
[sweeps.quiet]
seeds = 6
networks = ["anisotropic", "random"]
stages = ["connectivity", "stability", "readout"]

[sweeps.quiet.axes]
"protocol.input_weight_mant" = [255, 1]
"#;

#[test]
fn silence_is_a_state_and_every_claim_is_scipys_at_q_below_005() {
    let ws = Workspace::small(&[]);
    let text = std::fs::read_to_string(ws.config()).unwrap();
    ws.write_config(&format!("{text}{SILENT_SWEEP}"));
    run_ok(&ws, &["sweep", "quiet"]);
    let t = ws.artifact("sweep-quiet", "sweep_summary.parquet");
    let (point, net, metric) = (
        t.u32s("point").unwrap(),
        t.strs("network").unwrap(),
        t.strs("metric").unwrap(),
    );
    let (n, silent, mean) = (
        t.u32s("n").unwrap(),
        t.u32s("silent_seeds").unwrap(),
        t.f64s("mean").unwrap(),
    );
    let (default_test, default_q) = (
        t.strs("vs_default_test").unwrap(),
        t.f64s("vs_default_q").unwrap(),
    );
    let row = |p: u32, nw: &str, m: &str| {
        (0..t.n_rows())
            .find(|&i| point[i] == p && net[i] == nw && metric[i] == m)
            .unwrap_or_else(|| panic!("no row {p} {nw} {m}"))
    };
    for nw in ["anisotropic", "random"] {
        // Without input every seed is silent: a measure has no value there, and is not tested.
        let fano = row(1, nw, "fano_mean");
        assert_eq!((n[fano], silent[fano]), (0, 6), "{nw}");
        assert!(default_q[fano].is_nan());
        // Connectivity is the network's, silent or not.
        assert_eq!(n[row(1, nw, "synapses")], 6);
        // Silence itself is compared, paired by seed: 6 of 6 against 0 of 6, p = 2/2^6.
        let s = row(1, nw, "silent");
        assert_eq!(mean[s], 1.0);
        assert_eq!(default_test[s], "wilcoxon");
        assert_eq!(mean[row(0, nw, "silent")], 0.0);
    }
    let sweeps_md = std::fs::read_to_string(ws.path().join("SWEEPS.md")).unwrap();
    assert!(
        sweeps_md.contains("silent in 6 of 6 seeds at input_weight_mant=1"),
        "{sweeps_md}"
    );
    assert!(sweeps_md.contains("0 (6; 6 silent)") || sweeps_md.contains("n/a (0; 6 silent)"));
    let findings = std::fs::read_to_string(ws.path().join("FINDINGS.md")).unwrap();
    assert!(
        findings.contains("<!-- findings quiet ") && findings.contains("silent in 6 of 6 seeds"),
        "{findings}"
    );
    let said = recheck_with_scipy(&ws, "sweep-quiet");
    assert!(
        said.contains("comparisons equal scipy's") || said.is_empty(),
        "{said}"
    );
}

/// A locations study of four input locations on the small networks (2 seeds).
const LOCATIONS_SWEEP: &str = r#"
[sweeps.loc]
seeds = 2
networks = ["anisotropic", "random"]
stages = ["spikes"]
zip = true
study = "locations"

[sweeps.loc.axes]
"protocol.anisotropic.patch_row" = [12, 12, 12, 2]
"protocol.anisotropic.patch_col" = [20, 14, 4, 2]
"protocol.random.patch_row" = [12, 12, 12, 2]
"protocol.random.patch_col" = [20, 14, 4, 2]
"#;

#[test]
fn a_locations_study_measures_every_pair_and_names_bad_layouts() {
    let ws = Workspace::small(&[]);
    let text = std::fs::read_to_string(ws.config()).unwrap();
    ws.write_config(&format!("{text}{LOCATIONS_SWEEP}"));
    let out = run_ok(&ws, &["sweep", "loc"]);
    let pairs = ws.artifact("sweep-loc", "locations_pairs.parquet");
    // 2 networks × 2 seeds × C(4, 2) pairs.
    assert_eq!(pairs.n_rows(), 24);
    // The distance of locations 0 and 3 (the dissimilarity itself is unit-tested beside its
    // code, `analysis::locations`).
    let (a, b, d) = (
        pairs.u32s("location_a").unwrap(),
        pairs.u32s("location_b").unwrap(),
        pairs.f64s("distance_grid_units").unwrap(),
    );
    let nets = pairs.strs("network").unwrap();
    let k = (0..pairs.n_rows())
        .find(|&i| nets[i] == "anisotropic" && a[i] == 0 && b[i] == 3)
        .unwrap();
    // Corners (12, 20) and (2, 2) on the 30-torus: Δ = (10, 12).
    assert!((d[k] - (100.0f64 + 144.0).sqrt()).abs() < 1e-12);
    let summary = ws.artifact("sweep-loc", "locations_summary.parquet");
    // 2 networks × (ρ, ρ unnormalised, floor, between networks, silent locations).
    assert_eq!(summary.n_rows(), 10);
    let sweeps_md = std::fs::read_to_string(ws.path().join("SWEEPS.md")).unwrap();
    assert!(
        sweeps_md.contains("### Input locations: similar near, distinct far?")
            && sweeps_md.contains("Spearman ρ"),
        "{sweeps_md}"
    );
    assert!(ws.path().join("figures/locations_loc.png").exists());
    assert!(stdout(&out).contains("sweep[loc]"));
    let rows: Vec<serde_json::Value> = (0..summary.n_rows())
        .map(|i| {
            serde_json::json!({
                "network": summary.strs("network").unwrap()[i],
                "statistic": summary.strs("statistic").unwrap()[i],
                "n": summary.u32s("n").unwrap()[i],
                "mean": format!("{:.4e}", summary.f64s("mean").unwrap()[i]),
                "sd": format!("{:.4e}", summary.f64s("sd").unwrap()[i]),
            })
        })
        .collect();
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_json_snapshot!("sweep__small_locations_summary", rows);
    });

    // Bad layouts, each named before anything runs.
    let bad: [(&str, &str, &str); 3] = [
        (
            "\"protocol.random.patch_col\" = [20, 14, 4, 2]",
            "\"protocol.random.patch_col\" = [20, 17, 4, 2]",
            "random network's 5 × 5 input patches of points 0 (12, 20) and 1 (12, 17) overlap",
        ),
        (
            "\"protocol.anisotropic.patch_col\" = [20, 14, 4, 2]",
            "\"protocol.anisotropic.patch_col\" = [20, 20, 4, 2]",
            "points 0 and 1 put the anisotropic network's input patch at the same corner",
        ),
        (
            "\"protocol.anisotropic.patch_col\" = [20, 14, 4, 2]",
            "\"protocol.anisotropic.patch_col\" = [20, 14, 4, 28]",
            "does not fit",
        ),
    ];
    for (from, to, want) in bad {
        let ws = Workspace::small(&[]);
        let text = std::fs::read_to_string(ws.config()).unwrap();
        ws.write_config(&format!("{text}{}", LOCATIONS_SWEEP.replacen(from, to, 1)));
        let out = ws.aniso(&["sweep", "loc"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{to}: {err}");
        assert!(err.contains(want), "{to}: expected `{want}` in:\n{err}");
        assert!(!ws.cache().exists(), "{to}: something was written");
    }
}

#[test]
fn a_read_out_over_locations_fits_every_set_and_names_a_bad_k() {
    // The small study of four locations with one read-out over K = 1, 2 and 3 of them.
    let sweep = LOCATIONS_SWEEP.replace(
        "study = \"locations\"\n",
        "study = \"locations\"\nreadout_locations = [1, 2, 3]\n",
    );
    let ws = Workspace::small(&[]);
    let text = std::fs::read_to_string(ws.config()).unwrap();
    ws.write_config(&format!("{text}{sweep}"));
    run_ok(&ws, &["sweep", "loc"]);
    let rows = ws.artifact("sweep-loc", "locations_readout.parquet");
    // 2 networks × 2 seeds × 2 sets × (1 + 2 + 3) locations × 2 read-outs.
    assert_eq!(rows.n_rows(), 96);
    let (set, k, point, position) = (
        rows.strs("set").unwrap(),
        rows.u32s("locations_k").unwrap(),
        rows.u32s("point").unwrap(),
        rows.u32s("position").unwrap(),
    );
    let (nrmse, alone) = (
        rows.f64s("nrmse").unwrap(),
        rows.f64s("nrmse_alone").unwrap(),
    );
    for i in 0..rows.n_rows() {
        // Both sets start at the base config's patch (point 0), with trajectory 0.
        if position[i] == 0 {
            assert_eq!(point[i], 0);
        }
        // K = 1 is the location alone.
        if k[i] == 1 {
            assert!(nrmse[i] == alone[i] || (nrmse[i].is_nan() && alone[i].is_nan()));
        }
    }
    // Far from (12, 20) on the 30-torus: (2, 2) is √(100 + 144) away; then (12, 4), 14 from
    // point 0 and √104 from point 3, beats (12, 14), 6 from point 0. Adjacent: 6, 14, √244.
    let order = |s: &str| -> Vec<u32> {
        (0..rows.n_rows())
            .filter(|&i| set[i] == s && k[i] == 3 && rows.strs("readout").unwrap()[i] == "pool")
            .take(3)
            .map(|i| point[i])
            .collect()
    };
    assert_eq!(order("far"), vec![0, 3, 2]);
    assert_eq!(order("adjacent"), vec![0, 1, 2]);
    let summary = ws.artifact("sweep-loc", "locations_readout_summary.parquet");
    assert_eq!(summary.n_rows(), 24);
    let sweeps_md = std::fs::read_to_string(ws.path().join("SWEEPS.md")).unwrap();
    assert!(
        sweeps_md.contains("### Several trajectories from several inputs"),
        "{sweeps_md}"
    );
    assert!(ws.path().join("figures/locations_readout_loc.png").exists());
    let numbers = std::fs::read_to_string(ws.path().join("NUMBERS.csv")).unwrap();
    assert!(
        numbers.contains("locations_readout_far_k2_reservoir:mean"),
        "NUMBERS.csv has no read-out over locations"
    );
    let snapshot: Vec<serde_json::Value> = (0..summary.n_rows())
        .map(|i| {
            serde_json::json!({
                "network": summary.strs("network").unwrap()[i],
                "set": summary.strs("set").unwrap()[i],
                "k": summary.u32s("locations_k").unwrap()[i],
                "readout": summary.strs("readout").unwrap()[i],
                "n": summary.u32s("n").unwrap()[i],
                "mean": format!("{:.4e}", summary.f64s("mean").unwrap()[i]),
                "alone_mean": format!("{:.4e}", summary.f64s("alone_mean").unwrap()[i]),
            })
        })
        .collect();
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_json_snapshot!("sweep__small_locations_readout_summary", snapshot);
    });
    // Every p and q of the study and its read-out, recomputed with scipy from the per-seed
    // tables (2 seeds decide nothing, and the sentences must say so).
    recheck_with_scipy(&ws, "sweep-loc");
    assert!(
        sweeps_md.contains("cannot decide") && !sweeps_md.contains("**holds**"),
        "{sweeps_md}"
    );

    // Bad K, each named before anything runs.
    let bad: [(&str, &str); 3] = [
        ("readout_locations = [1, 5]", "K = 5 locations"),
        (
            "readout_locations = [2, 1]",
            "the numbers of locations must increase",
        ),
        ("readout_locations = [0]", "K = 0 locations"),
    ];
    for (to, want) in bad {
        let ws = Workspace::small(&[]);
        let text = std::fs::read_to_string(ws.config()).unwrap();
        ws.write_config(&format!(
            "{text}{}",
            sweep.replace("readout_locations = [1, 2, 3]", to)
        ));
        let out = ws.aniso(&["sweep", "loc"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{to}: {err}");
        assert!(err.contains(want), "{to}: expected `{want}` in:\n{err}");
        assert!(!ws.cache().exists(), "{to}: something was written");
    }
    // Without a locations study, and with a trajectory count below K.
    let ws = Workspace::small(&[]);
    let text = std::fs::read_to_string(ws.config()).unwrap();
    ws.write_config(&format!(
        "{text}{}",
        sweep.replace("study = \"locations\"\n", "")
    ));
    let out = ws.aniso(&["sweep", "loc"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("needs `study = \"locations\"`"),
        "{}",
        stderr(&out)
    );
}
