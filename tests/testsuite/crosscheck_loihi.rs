//! Cross-check at the paper's size: our Loihi simulator (`aniso simulate --backend loihi`) and the
//! paper authors' emulator brian2-loihi 0.5.2 (`tools/crosscheck/brian2loihi_simulate.py`, numpy
//! target) on the same files must give the same spikes, every one, and the same integer u and v.
//!
//! The network is drawn here from a seed (`ANISO_CROSSCHECK_SEED` picks another): 4500 compartments
//! with Table S1's parameters (D_u 380, D_v 400, vThMant 1000), every neuron 180 E and 45 I targets
//! drawn uniformly with replacement (about 1 M synapses, duplicates included), E mantissas 5..=17 and I
//! mantissas −60..=−30 drawn per synapse, and generator input: the paper's 10 generators × 255 into 50
//! neurons at step 0, plus excitatory and inhibitory generator spikes at random steps. It runs with
//! refractory delay 1 and 2.

use std::path::Path;

use crate::reference::{path_str, run_aniso, run_python, seed, BRIAN2LOIHI};
use aniso::table::{read_parquet, write_parquet, Column, Table};
use rand::RngExt;

const N_EXC: u32 = 3600;
const N: u32 = 4500;
const STEPS: u32 = 250;
const RECORD: [u32; 10] = [0, 3, 77, 950, 1800, 3599, 3600, 3999, 4200, 4499];

/// Writes edges and input; returns the number of synapses and input rows.
fn write_network(dir: &Path, seed: u64) -> (usize, usize) {
    let mut rng = aniso::rng::stream(seed, "crosscheck/loihi", 0);
    let (mut src, mut tgt, mut w) = (vec![], vec![], vec![]);
    for s in 0..N {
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
                w.push(if s < N_EXC {
                    rng.random_range(5..=17)
                } else {
                    rng.random_range(-60..=-30)
                });
            }
        }
    }
    let n_edges = src.len();
    let edges = Table::new()
        .with("source", Column::U32(src))
        .with("target", Column::U32(tgt))
        .with("weight", Column::I32(w));
    write_parquet(&dir.join("edges.parquet"), &edges, &[]).unwrap();

    let (mut step, mut neuron, mut iw) = (vec![], vec![], vec![]);
    for k in 0..50u32 {
        for _ in 0..10 {
            step.push(0);
            neuron.push(k * 71 % N);
            iw.push(255);
        }
    }
    for _ in 0..2000 {
        step.push(rng.random_range(0..STEPS));
        neuron.push(rng.random_range(0..N));
        iw.push(if rng.random_bool(0.7) {
            rng.random_range(1..=255)
        } else {
            rng.random_range(-255..=-1)
        });
    }
    let n_input = step.len();
    let input = Table::new()
        .with("step", Column::U32(step))
        .with("neuron", Column::U32(neuron))
        .with("weight", Column::I32(iw));
    write_parquet(&dir.join("input.parquet"), &input, &[]).unwrap();
    (n_edges, n_input)
}

fn spikes(path: &Path) -> Vec<(u32, u32)> {
    let t = read_parquet(path).unwrap().0;
    let mut s: Vec<(u32, u32)> = t
        .u32s("step")
        .unwrap()
        .into_iter()
        .zip(t.u32s("neuron").unwrap())
        .collect();
    s.sort_unstable();
    s
}

/// (step, neuron, u, v) of the recorded neurons, sorted.
fn state(path: &Path) -> Vec<(u32, u32, i64, i64)> {
    let t = read_parquet(path).unwrap().0;
    let (s, n, u, v) = (
        t.u32s("step").unwrap(),
        t.u32s("neuron").unwrap(),
        t.ints("u").unwrap(),
        t.ints("v").unwrap(),
    );
    let mut rows: Vec<_> = (0..s.len())
        .filter(|&i| RECORD.contains(&n[i]))
        .map(|i| (s[i], n[i], u[i], v[i]))
        .collect();
    rows.sort_unstable();
    rows
}

#[test]
fn loihi_backend_equals_brian2_loihi_on_a_4500_neuron_network() {
    let Some(py) = BRIAN2LOIHI.python() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seed = seed(1);
    let (n_edges, n_input) = write_network(d, seed);
    let f = |name: &str| path_str(&d.join(name)).to_string();
    let record = RECORD.map(|n| n.to_string()).join(",");
    let mut counts = Vec::new();
    for refractory in [1, 2] {
        let params = format!("params_R{refractory}.toml");
        std::fs::write(
            d.join(&params),
            format!(
                "decay_u_4096 = 380\ndecay_v_4096 = 400\nvth_mant = 1000\nrefractory_delay = {refractory}\n"
            ),
        )
        .unwrap();
        let args = |out: &str, st: &str| -> Vec<String> {
            vec![
                "--edges".into(),
                f("edges.parquet"),
                "--params".into(),
                f(&params),
                "--input".into(),
                f("input.parquet"),
                "--neurons".into(),
                N.to_string(),
                "--steps".into(),
                STEPS.to_string(),
                "--out".into(),
                f(out),
                "--record-state".into(),
                f(st),
            ]
        };
        let ours = [
            vec!["simulate".to_string(), "--backend".into(), "loihi".into()],
            args("ours.parquet", "ours_state.parquet"),
        ]
        .concat();
        run_aniso(&ours.iter().map(String::as_str).collect::<Vec<_>>());
        let theirs = [
            args("brian.parquet", "brian_state.parquet"),
            vec!["--record-neurons".into(), record.clone()],
        ]
        .concat();
        let said = run_python(
            &py,
            "brian2loihi_simulate.py",
            &theirs.iter().map(String::as_str).collect::<Vec<_>>(),
        );
        assert!(
            said.contains("brian2-loihi 0.5.2"),
            "not brian2-loihi 0.5.2: {said}"
        );

        let (a, b) = (
            spikes(&d.join("ours.parquet")),
            spikes(&d.join("brian.parquet")),
        );
        if let Some(i) = (0..a.len().min(b.len())).find(|&i| a[i] != b[i]) {
            panic!(
                "seed {seed}, R = {refractory}: first different spike at index {i}: ours {:?}, \
                 brian2-loihi {:?} ({} vs {} spikes)",
                a[i],
                b[i],
                a.len(),
                b.len()
            );
        }
        assert_eq!(
            a.len(),
            b.len(),
            "seed {seed}, R = {refractory}: spike counts"
        );
        assert!(
            a.len() > 50_000,
            "seed {seed}, R = {refractory}: only {} spikes: too quiet to be a test",
            a.len()
        );
        let (sa, sb) = (
            state(&d.join("ours_state.parquet")),
            state(&d.join("brian_state.parquet")),
        );
        assert_eq!(
            sb.len(),
            RECORD.len() * STEPS as usize,
            "brian2-loihi state rows"
        );
        if let Some(i) = (0..sa.len().min(sb.len())).find(|&i| sa[i] != sb[i]) {
            panic!(
                "seed {seed}, R = {refractory}: first different (step, neuron, u, v): ours {:?}, \
                 brian2-loihi {:?}",
                sa[i], sb[i]
            );
        }
        assert_eq!(sa.len(), sb.len(), "state rows");
        counts.push((refractory, a.len()));
    }
    eprintln!(
        "seed {seed}: {N} neurons, {n_edges} synapses, {n_input} input rows, {STEPS} steps: identical \
         spikes (R, count) {counts:?}; identical u, v of {} neurons",
        RECORD.len()
    );
}
