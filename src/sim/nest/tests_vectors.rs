//! Reproduces every case of `tests/vectors/nest/` (NEST 3.10 references): spikes exactly, V_m to
//! 1e-9 mV absolute on every recorded row.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::sim::nest::{
    simulate_partitioned, Edge, IafPscAlphaParams, InputSpike, NestNetwork, RunSpec,
};

fn vectors_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/nest")
}

/// Rows of a headed numeric CSV, checked against the expected header.
fn read_csv(path: &Path, header: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    assert_eq!(
        lines.next().map(str::trim),
        Some(header),
        "{}",
        path.display()
    );
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|x| x.trim().parse::<f64>().unwrap())
                .collect()
        })
        .collect()
}

fn params_from_json(j: &serde_json::Value) -> IafPscAlphaParams {
    let f = |k: &str| j[k].as_f64().unwrap_or_else(|| panic!("params.json: {k}"));
    IafPscAlphaParams {
        c_m_pf: f("C_m_pF"),
        tau_m_ms: f("tau_m_ms"),
        e_l_mv: f("E_L_mV"),
        v_th_mv: f("V_th_mV"),
        v_reset_mv: f("V_reset_mV"),
        t_ref_ms: f("t_ref_ms"),
        tau_syn_ex_ms: f("tau_syn_ex_ms"),
        tau_syn_in_ms: f("tau_syn_in_ms"),
        i_e_pa: f("I_e_pA"),
        v_min_mv: j["V_min_mV"].as_f64(),
    }
}

struct Case {
    name: String,
    params: IafPscAlphaParams,
    n: usize,
    dt_ms: f64,
    t_ms: f64,
    edges: Vec<Edge>,
    inputs: Vec<InputSpike>,
    v0: Vec<f64>,
    vm_neurons: Vec<u32>,
    spikes: Vec<(i64, u32)>,
    vm: Vec<(i64, u32, f64)>,
    n_spikes_json: usize,
}

fn load_case(dir: &Path) -> Case {
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("params.json")).unwrap()).unwrap();
    let dt_ms = j["dt_ms"].as_f64().unwrap();
    let n = j["n_neurons"].as_u64().unwrap() as usize;
    let step = |t: f64| (t / dt_ms).round() as i64;
    let edges = read_csv(&dir.join("edges.csv"), "pre,post,weight_pA,delay_ms")
        .iter()
        .map(|r| Edge {
            source: r[0] as u32,
            target: r[1] as u32,
            weight_pa: r[2],
            delay_ms: r[3],
        })
        .collect();
    let inputs = read_csv(&dir.join("input.csv"), "neuron,time_ms,weight_pA,delay_ms")
        .iter()
        .map(|r| InputSpike {
            neuron: r[0] as u32,
            time_ms: r[1],
            weight_pa: r[2],
            delay_ms: r[3],
        })
        .collect();
    let mut v0 = vec![f64::NAN; n];
    for r in read_csv(&dir.join("v0.csv"), "neuron,v0_mV") {
        v0[r[0] as usize] = r[1];
    }
    let spikes = read_csv(&dir.join("spikes.csv"), "time_ms,neuron")
        .iter()
        .map(|r| (step(r[0]), r[1] as u32))
        .collect();
    let vm = read_csv(&dir.join("vm.csv"), "time_ms,neuron,v_mV")
        .iter()
        .map(|r| (step(r[0]), r[1] as u32, r[2]))
        .collect();
    Case {
        name: dir.file_name().unwrap().to_string_lossy().into_owned(),
        params: params_from_json(&j),
        n,
        dt_ms,
        t_ms: j["sim_time_ms"].as_f64().unwrap(),
        edges,
        inputs,
        v0,
        vm_neurons: j["vm_neurons"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap() as u32)
            .collect(),
        spikes,
        vm,
        n_spikes_json: j["n_spikes"].as_u64().unwrap() as usize,
    }
}

fn all_cases() -> Vec<Case> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(vectors_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("params.json").exists())
        .collect();
    dirs.sort();
    assert!(
        dirs.len() >= 3,
        "expected the three ref200 cases, found {dirs:?}"
    );
    dirs.iter().map(|d| load_case(d)).collect()
}

fn check_case(case: &Case, n_partitions: usize) {
    let net = NestNetwork::build(case.n, &case.edges, case.dt_ms).unwrap();
    let spec = RunSpec {
        params: case.params,
        inputs: &case.inputs,
        v0_mv: Some(&case.v0),
        t_ms: case.t_ms,
        record_neurons: &case.vm_neurons,
    };
    let out = simulate_partitioned(&net, &spec, n_partitions).unwrap();
    let got: Vec<(i64, u32)> = out.spikes.iter().map(|s| (s.step, s.neuron)).collect();
    assert_eq!(
        case.spikes.len(),
        case.n_spikes_json,
        "{}: spikes.csv vs params.json",
        case.name
    );
    assert_eq!(got, case.spikes, "{}: spike lists differ", case.name);
    let sim: HashMap<(i64, u32), f64> = out
        .samples
        .iter()
        .map(|s| ((s.step, s.neuron), s.v_mv))
        .collect();
    let mut max_err: f64 = 0.0;
    for &(step, neuron, v_ref) in &case.vm {
        let v = sim[&(step, neuron)];
        let err = (v - v_ref).abs();
        assert!(
            err <= 1e-9,
            "{}: V_m of neuron {neuron} at step {step}: {v} vs NEST {v_ref}",
            case.name
        );
        max_err = max_err.max(err);
    }
    eprintln!(
        "{} ({n_partitions} partitions): {} spikes identical, {} V_m rows, max |dV| = {max_err:.3e} mV",
        case.name,
        got.len(),
        case.vm.len()
    );
}

#[test]
fn every_vector_case_reproduced_single_partition() {
    for case in all_cases() {
        check_case(&case, 1);
    }
}

#[test]
fn every_vector_case_reproduced_three_partitions() {
    for case in all_cases() {
        check_case(&case, 3);
    }
}
