//! Cross-check at the paper's size: our NEST simulator (`aniso simulate --backend nest`) and NEST 3.10
//! itself (`tools/crosscheck/nest_simulate.py`, single-threaded) on the same files must give the same
//! spikes, every one, and the same V_m traces to 1e-9 mV.
//!
//! The network is drawn here from a seed (`ANISO_CROSSCHECK_SEED` picks another): 4500
//! `iaf_psc_alpha` neurons (3600 E, 900 I), every neuron 180 E and 45 I targets drawn uniformly with
//! replacement (so about 1 M synapses, multapses included), weights drawn per synapse, delays of
//! 1.0 ms and three other multiples of dt, V_m(0) uniform between E_L and V_th, a constant I_e, and
//! spike-generator input with many spikes of one neuron in one step.

use std::collections::BTreeMap;
use std::path::Path;

use crate::reference::{path_str, run_aniso, run_python, seed, NEST};
use aniso::table::{read_parquet, write_parquet, Column, Table};
use rand::RngExt;

const N_EXC: u32 = 3600;
const N: u32 = 4500;
const DT_MS: f64 = 0.1;
const T_MS: f64 = 500.0;
const RECORD: [u32; 10] = [0, 1, 7, 500, 1800, 3599, 3600, 4000, 4321, 4499];

/// Grid time of step k, as NEST computes it (integer tics of 1 µs).
fn grid_ms(k: u32) -> f64 {
    (k as i64 * 100) as f64 / 1000.0
}

/// Writes edges, input, V_m(0) and parameters; returns the number of synapses and input rows.
fn write_network(dir: &Path, seed: u64) -> (usize, usize) {
    let mut rng = aniso::rng::stream(seed, "crosscheck/nest", 0);
    let (mut src, mut tgt, mut w, mut d) = (vec![], vec![], vec![], vec![]);
    let delays = [1.0, 0.5, 1.5, 2.3];
    for s in 0..N {
        let exc = s < N_EXC;
        for (lo, hi, k) in [(0, N_EXC, 180), (N_EXC, N, 45)] {
            for _ in 0..k {
                let t = loop {
                    let t = rng.random_range(lo..hi);
                    if t != s {
                        break t;
                    }
                };
                src.push(s);
                tgt.push(t);
                w.push(if exc {
                    rng.random_range(20.0..60.0)
                } else {
                    -rng.random_range(120.0..200.0)
                });
                // 70 % at 1.0 ms, 10 % at each of the others.
                let r: f64 = rng.random();
                d.push(
                    delays[if r < 0.7 {
                        0
                    } else {
                        1 + ((r - 0.7) / 0.1) as usize % 3
                    }],
                );
            }
        }
    }
    let n_edges = src.len();
    let edges = Table::new()
        .with("source", Column::U32(src))
        .with("target", Column::U32(tgt))
        .with("weight_pA", Column::F64(w))
        .with("delay_ms", Column::F64(d));
    write_parquet(&dir.join("edges.parquet"), &edges, &[]).unwrap();

    // Input: 25 neurons get a pulse of 500 spikes (sd 1 ms around 10 ms, so up to ~20 in one step,
    // written as one row per spike); 200 others get 40 spikes at uniform times, weight and delay of
    // their own.
    let normal = statrs::distribution::Normal::new(10.0, 1.0).unwrap();
    let (mut time, mut neuron, mut iw, mut id) = (vec![], vec![], vec![], vec![]);
    for n in 0..25u32 {
        for _ in 0..500 {
            let x: f64 = rng.sample(normal);
            time.push(grid_ms((x / DT_MS).round().max(1.0) as u32));
            neuron.push(n * 137 % N);
            iw.push(2.0);
            id.push(1.0);
        }
    }
    for _ in 0..200 {
        let n = rng.random_range(0..N);
        let (weight, delay) = (rng.random_range(5.0..30.0), delays[rng.random_range(0..4)]);
        for _ in 0..40 {
            time.push(grid_ms(rng.random_range(1..4900)));
            neuron.push(n);
            iw.push(weight);
            id.push(delay);
        }
    }
    let n_input = time.len();
    let input = Table::new()
        .with("time_ms", Column::F64(time))
        .with("neuron", Column::U32(neuron))
        .with("weight_pA", Column::F64(iw))
        .with("delay_ms", Column::F64(id));
    write_parquet(&dir.join("input.parquet"), &input, &[]).unwrap();

    let v0: Vec<f64> = (0..N).map(|_| rng.random_range(-70.0..-55.0)).collect();
    let v0 = Table::new()
        .with("neuron", Column::U32((0..N).collect()))
        .with("v0_mV", Column::F64(v0));
    write_parquet(&dir.join("v0.parquet"), &v0, &[]).unwrap();
    std::fs::write(
        dir.join("params.toml"),
        "C_m = 250.0\ntau_m = 10.0\nE_L = -70.0\nV_th = -55.0\nV_reset = -70.0\nt_ref = 2.0\n\
         tau_syn_ex = 5.0\ntau_syn_in = 5.0\nI_e = 380.0\n",
    )
    .unwrap();
    (n_edges, n_input)
}

/// Sorted (step, neuron) of a spikes file.
fn spikes(path: &Path) -> Vec<(i64, u32)> {
    let t = read_parquet(path).unwrap().0;
    let mut s: Vec<(i64, u32)> = t
        .f64s("time_ms")
        .unwrap()
        .iter()
        .zip(t.u32s("neuron").unwrap())
        .map(|(&t, n)| ((t / DT_MS).round() as i64, n))
        .collect();
    s.sort_unstable();
    s
}

/// (step, neuron) → V_m of a V_m file.
fn vm(path: &Path) -> BTreeMap<(i64, u32), f64> {
    let t = read_parquet(path).unwrap().0;
    let (time, n, v) = (
        t.f64s("time_ms").unwrap(),
        t.u32s("neuron").unwrap(),
        t.f64s("v_mV").unwrap(),
    );
    (0..v.len())
        .map(|i| (((time[i] / DT_MS).round() as i64, n[i]), v[i]))
        .collect()
}

#[test]
fn nest_backend_equals_nest_3_10_on_a_4500_neuron_network() {
    let Some(py) = NEST.python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seed = seed(1);
    let (n_edges, n_input) = write_network(d, seed);
    let record = RECORD.map(|n| n.to_string()).join(",");
    let f = |name: &str| path_str(&d.join(name)).to_string();
    let common = [
        "--edges".to_string(),
        f("edges.parquet"),
        "--params".into(),
        f("params.toml"),
        "--input".into(),
        f("input.parquet"),
        "--v0".into(),
        f("v0.parquet"),
        "--neurons".into(),
        N.to_string(),
        "--t-ms".into(),
        T_MS.to_string(),
        "--dt-ms".into(),
        DT_MS.to_string(),
        "--record-vm".into(),
        record,
    ];
    let with = |out: &str, vm_out: &str| -> Vec<String> {
        let mut a = common.to_vec();
        a.extend(["--out".into(), f(out), "--vm-out".into(), f(vm_out)]);
        a
    };
    let ours_args = [
        vec!["simulate".into(), "--backend".into(), "nest".into()],
        with("ours.parquet", "ours_vm.parquet"),
    ]
    .concat();
    run_aniso(&ours_args.iter().map(String::as_str).collect::<Vec<_>>());
    let nest_args = with("nest.parquet", "nest_vm.parquet");
    let said = run_python(
        &py,
        "nest_simulate.py",
        &nest_args.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    assert!(said.contains("NEST 3.10."), "not NEST 3.10: {said}");

    let (ours, nest) = (
        spikes(&d.join("ours.parquet")),
        spikes(&d.join("nest.parquet")),
    );
    if let Some(i) = (0..ours.len().min(nest.len())).find(|&i| ours[i] != nest[i]) {
        panic!(
            "seed {seed}: first different spike at index {i}: ours {:?}, NEST {:?} ({} vs {} spikes)",
            ours[i],
            nest[i],
            ours.len(),
            nest.len()
        );
    }
    assert_eq!(ours.len(), nest.len(), "seed {seed}: spike counts");
    assert!(
        ours.len() > 100_000,
        "seed {seed}: only {} spikes: too quiet to be a test",
        ours.len()
    );

    // NEST delivers multimeter samples up to t − min_delay (0.5 ms here); ours cover every step.
    let (ours_vm, nest_vm) = (
        vm(&d.join("ours_vm.parquet")),
        vm(&d.join("nest_vm.parquet")),
    );
    let steps = (T_MS / DT_MS).round() as usize;
    assert!(
        nest_vm.len() >= RECORD.len() * (steps - 5),
        "NEST gave {} samples",
        nest_vm.len()
    );
    let mut worst = 0.0f64;
    for (key, v) in &nest_vm {
        let o = ours_vm
            .get(key)
            .unwrap_or_else(|| panic!("no V_m of ours at {key:?}"));
        worst = worst.max((o - v).abs());
    }
    assert!(
        worst <= 1e-9,
        "seed {seed}: V_m differs by up to {worst:e} mV"
    );
    eprintln!(
        "seed {seed}: {N} neurons, {n_edges} synapses, {n_input} input rows: {} identical spikes; \
         V_m of {} neurons, {} samples, max |difference| {worst:e} mV",
        ours.len(),
        RECORD.len(),
        nest_vm.len()
    );
}
