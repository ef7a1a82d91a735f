//! Stage `nest_comparison` on the default config: shapes, invariants that tie its tables to each
//! other and to independent runs of the simulators, thread-count determinism, and snapshots of every
//! number it reports.

use crate::common::*;

use std::collections::BTreeMap;

use aniso::analysis::nest_comparison::runs::{nest_network, plan, simulate_run, Case};
use aniso::config::{Config, Net};
use aniso::network::Network;
use aniso::numbers::Numbers;
use aniso::sim::loihi::{simulate, NeuronParams};
use aniso::sim::protocol::patch_neurons;
use aniso::sim::setup::{compartment, simulate_protocol};
use aniso::stages::connectivity::network_from_tables;
use aniso::table::{read_parquet, Table};

fn stage_dir(ws: &Workspace, stage: &str) -> std::path::PathBuf {
    ws.artifact_dir(stage)
}

fn artifact(ws: &Workspace, stage: &str, file: &str) -> Table {
    read_parquet(&stage_dir(ws, stage).join(file)).unwrap().0
}

fn config(ws: &Workspace) -> Config {
    aniso::config::load(&ws.config()).unwrap().config
}

fn paper_network(ws: &Workspace) -> Network {
    let c = "connectivity-anisotropic";
    network_from_tables(
        &artifact(ws, c, "neurons.parquet"),
        artifact(ws, c, "edges.parquet"),
    )
    .unwrap()
}

/// rate_per_step of (case, run, simulator, binning) from rates.parquet, in step order.
fn rates(t: &Table, case: &str, run: u32, sim: &str, binning: &str) -> Vec<f64> {
    let (c, r, s, b) = (
        t.strs("case").unwrap(),
        t.u32s("run").unwrap(),
        t.strs("simulator").unwrap(),
        t.strs("binning").unwrap(),
    );
    let (step, v) = (t.u32s("step").unwrap(), t.f64s("rate_per_step").unwrap());
    let rows: Vec<usize> = (0..v.len())
        .filter(|&i| c[i] == case && r[i] == run && s[i] == sim && b[i] == binning)
        .collect();
    assert!(
        rows.iter().enumerate().all(|(k, &i)| step[i] as usize == k),
        "steps of {case} {run} {sim} are 0..n in order"
    );
    rows.iter().map(|&i| v[i]).collect()
}

/// 4 significant digits: far above the run-to-run noise of nothing (the stage is deterministic) and
/// below any change a reader would care about; NaN as a string (JSON has no NaN).
fn rounded(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(format!("{v:.3e}").parse::<f64>().unwrap())
    } else {
        serde_json::json!(v.to_string())
    }
}

#[test]
fn nest_comparison_on_the_default_config() {
    let ws = paper_run().copy();
    let out = ws.aniso(&["--jobs", "2", "run", "nest_comparison"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let cfg = config(&ws);
    let (runs_n, steps) = (cfg.nest.runs as usize, cfg.nest.loihi_steps as usize);
    let stage = "nest_comparison";

    // Shapes: three series (Loihi, NEST authors', NEST fixed-origin) per run and case.
    let runs = artifact(&ws, stage, "runs.parquet");
    assert_eq!(runs.n_rows(), 2 * runs_n * 3);
    let bins = runs.u32s("bins").unwrap();
    let rate_table = artifact(&ws, stage, "rates.parquet");
    assert_eq!(
        rate_table.n_rows(),
        bins.iter().map(|&b| b as usize).sum::<usize>()
    );
    let sims = runs.strs("simulator").unwrap();
    let binning = runs.strs("binning").unwrap();
    for i in 0..runs.n_rows() {
        match (sims[i].as_str(), binning[i].as_str()) {
            ("loihi", "step") | ("nest", "fixed_origin") => assert_eq!(bins[i] as usize, steps),
            ("nest", "authors") => assert!(bins[i] as usize <= steps && bins[i] > 0),
            other => panic!("unexpected series {other:?}"),
        }
    }
    let groups = artifact(&ws, stage, "group_rates.parquet");
    assert_eq!(groups.n_rows(), 3 * 36);
    assert_eq!(artifact(&ws, stage, "ks.parquet").n_rows(), 4);
    for f in ["fig3.png", "fig3.svg"] {
        assert!(ws.path().join("figures").join(f).exists(), "{f} published");
    }

    // Every mean rate is the mean of its rate series over steps rate_start_step.., and the runs
    // table's mean rates and Fano factors agree with closed forms on the KS run's spikes.
    let (case, run) = (runs.strs("case").unwrap(), runs.u32s("run").unwrap());
    let (mean_rate, fano) = (runs.f64s("mean_rate").unwrap(), runs.f64s("fano").unwrap());
    let start = cfg.nest.rate_start_step as usize;
    for i in 0..runs.n_rows() {
        let r = rates(&rate_table, &case[i], run[i], &sims[i], &binning[i]);
        let m = r[start..].iter().sum::<f64>() / (r.len() - start) as f64;
        assert!(
            (m - mean_rate[i]).abs() < 1e-12,
            "row {i}: {m} vs {}",
            mean_rate[i]
        );
    }
    let spikes = artifact(&ws, stage, "spikes_ks_run.parquet");
    let (ss, sn) = (
        spikes.strs("simulator").unwrap(),
        spikes.u32s("neuron").unwrap(),
    );
    let ks_row = |sim: &str, b: &str| {
        (0..runs.n_rows())
            .find(|&i| {
                case[i] == "networks"
                    && run[i] == cfg.nest.ks_run
                    && sims[i] == sim
                    && binning[i] == b
            })
            .unwrap()
    };
    for (sim, b) in [("loihi", "step"), ("nest", "authors")] {
        let i = ks_row(sim, b);
        let mut counts = vec![0u32; 3600];
        for k in (0..ss.len()).filter(|&k| ss[k] == sim) {
            counts[sn[k] as usize] += 1;
        }
        // Binary trains: per-neuron FF = 1 − rate; the mean is over the active neurons.
        let active: Vec<f64> = counts
            .iter()
            .filter(|&&c| c > 0)
            .map(|&c| 1.0 - c as f64 / bins[i] as f64)
            .collect();
        let ff = active.iter().sum::<f64>() / active.len() as f64;
        assert!((ff - fano[i]).abs() < 1e-9, "{sim}: FF {ff} vs {}", fano[i]);
        // Equal-sized groups: the mean of the group means is the population mean over all bins.
        let (gs, gb, gr) = (
            groups.strs("simulator").unwrap(),
            groups.strs("binning").unwrap(),
            groups.f64s("rate_per_step").unwrap(),
        );
        let share = groups.f64s("share").unwrap();
        let g: Vec<usize> = (0..gs.len())
            .filter(|&k| gs[k] == sim && gb[k] == b)
            .collect();
        let total = counts.iter().sum::<u32>() as f64 / (3600.0 * bins[i] as f64);
        let mean_groups = g.iter().map(|&k| gr[k]).sum::<f64>() / g.len() as f64;
        assert!((mean_groups - total).abs() < 1e-12);
        assert!((g.iter().map(|&k| share[k]).sum::<f64>() - 1.0).abs() < 1e-12);
    }

    // Loihi run 0 of the locations case = the `spikes`-style protocol (with the pooling layer) on
    // that patch = the plain simulator from rest with the generator input fired at step 0.
    let network = paper_network(&ws);
    let loihi_loc0 = rates(&rate_table, "locations", 0, "loihi", "step");
    assert_eq!(
        loihi_loc0,
        rates(&rate_table, "networks", 0, "loihi", "step"),
        "run 0 is the same network and patch in both cases"
    );
    let mut protocol_cfg = cfg.clone();
    protocol_cfg.protocol.trials = 1;
    protocol_cfg.protocol.omitted_per_trial = 0;
    protocol_cfg.protocol.record_start_step = cfg.protocol.input_step;
    protocol_cfg.protocol.record_steps = cfg.nest.loihi_steps;
    let protocol = simulate_protocol(&protocol_cfg, Net::Anisotropic, &network).unwrap();
    assert_eq!(protocol.rates[0].exc, loihi_loc0);
    let p0 = plan(&cfg).unwrap()[0];
    let pp = aniso::analysis::nest_comparison::runs::loihi_protocol(&cfg, &p0);
    let input: Vec<(u32, u32, i32)> = patch_neurons(&pp, 60)
        .unwrap()
        .iter()
        .map(|&n| (0, n, 10 * 255))
        .collect();
    let edges: Vec<(u32, u32, i16)> = network
        .edges()
        .map(|e| (e.source, e.target, e.weight_mantissa))
        .collect();
    let params = NeuronParams::uniform(compartment(&cfg.loihi.anisotropic));
    let plain = simulate(4500, &edges, &params, &input, steps as u32 + 1, false).unwrap();
    let mut counts = vec![0.0; steps];
    for &(s, n) in &plain.spikes {
        if n < 3600 {
            counts[s as usize - 1] += 1.0 / 3600.0;
        }
    }
    assert!(
        plain.spikes.iter().all(|&(s, _)| s >= 1),
        "nothing fires before the input arrives"
    );
    assert!(counts
        .iter()
        .zip(&loihi_loc0)
        .all(|(a, b)| (a - b).abs() < 1e-12));

    // The raw NEST spikes of the KS run lie on the dt grid inside the run, and the authors' series
    // starts at floor(first spike).
    let raw = artifact(&ws, stage, "nest_spikes_ks_run.parquet");
    let times = raw.f64s("time_ms").unwrap();
    assert!(times.iter().all(|&t| t > 0.0
        && t <= cfg.nest.sim_time_ms
        && ((t * 10.0).round() - t * 10.0).abs() < 1e-9));
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    let origin = runs.f64s("origin_ms").unwrap()[ks_row("nest", "authors")];
    assert_eq!(origin, times[0].floor());

    // The input analysis: the paper's 500 × 1 pA stays below threshold, the default goes above.
    let numbers = Numbers::from_table(&artifact(&ws, stage, "numbers.parquet")).unwrap();
    let get = |s: &str, conv: &str| {
        numbers
            .get(s, None, conv)
            .unwrap_or_else(|| panic!("{s} [{conv}] missing"))
    };
    assert!(get("nest_input_peak_mV_paper_input", "") < get("nest_threshold_gap_mV", ""));
    assert!(get("nest_input_peak_mV_configured_input", "") > get("nest_threshold_gap_mV", ""));
    assert!(
        get("nest_min_firing_weight_pA", "") > 1.0
            && get("nest_min_firing_weight_pA", "") < cfg.nest.input_weight_pA
    );
    for c in ["locations", "networks"] {
        for sim in ["loihi", "nest"] {
            assert_eq!(
                get(&format!("runs_active_{c}_{sim}"), ""),
                runs_n as f64,
                "{c} {sim}: every run active"
            );
        }
    }
    // D of 36 vs 36 values is a multiple of 1/36.
    let d = get("ks_D", "paper") * 36.0;
    assert!((d - d.round()).abs() < 1e-9);

    let snapshot: BTreeMap<String, serde_json::Value> = numbers
        .rows
        .iter()
        .map(|r| {
            let key = if r.convention.is_empty() {
                r.statistic.clone()
            } else {
                format!("{} [{}]", r.statistic, r.convention)
            };
            (key, rounded(r.value))
        })
        .collect();
    assert_eq!(
        snapshot.len(),
        numbers.rows.len(),
        "statistic names are unique"
    );
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_json_snapshot!("nest_comparison__nest_comparison_numbers", snapshot);
    });

    // Same artifacts with one worker thread.
    let ws1 = paper_run_one_thread().copy();
    let out = ws1.aniso(&["--jobs", "1", "run", "nest_comparison"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (a, b) = (
        all_files(&stage_dir(&ws, stage)),
        all_files(&stage_dir(&ws1, stage)),
    );
    let parquet: Vec<&String> = a.keys().filter(|k| k.ends_with(".parquet")).collect();
    assert_eq!(parquet.len(), 7);
    for f in parquet {
        assert!(a[f] == b[f], "{f} differs between 1 and 2 threads");
    }
}

#[test]
fn nest_is_silent_with_the_papers_input_and_active_with_the_default() {
    let path = repo_root().join("pipeline.toml");
    let mut cfg = aniso::config::load(&path).unwrap().config;
    let network = aniso::network::generate(
        Net::Anisotropic,
        cfg.network.generator,
        &cfg.network,
        cfg.seeds.network_anisotropic,
    )
    .unwrap();
    let nest_net = nest_network(&cfg, &network).unwrap();
    let p0 = plan(&cfg).unwrap()[0];
    assert_eq!(p0.case, Case::Locations);
    let active = simulate_run(&cfg, &network, &nest_net, &p0).unwrap();
    assert!(
        active
            .nest_authors
            .mean_rate(3600, cfg.nest.rate_start_step as usize)
            > 0.01
    );
    cfg.nest.input_weight_pA = 1.0;
    let silent = simulate_run(&cfg, &network, &nest_net, &p0).unwrap();
    assert!(
        silent.nest_spikes.is_empty(),
        "{} NEST spikes with 500 x 1 pA",
        silent.nest_spikes.len()
    );
    // Loihi does not see the NEST input weight.
    assert_eq!(silent.loihi, active.loihi);
}
