//! The 50-neuron reference cases of `vectors/loihi/` (lava-nc and brian2-loihi), compared exactly.

use crate::sim::loihi::{simulate, CompartmentParams, NeuronParams, SimulationOutput};
use std::path::{Path, PathBuf};

const CASES: [&str; 4] = [
    "paper_params",
    "bias_mixed",
    "brian2loihi_paper_params_R1",
    "brian2loihi_paper_params_R2",
];

fn case_dir(case: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/vectors/loihi")
        .join(case)
}

/// Integer CSV rows after the header line.
fn read_csv(path: &Path, columns: usize) -> Vec<Vec<i64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let row: Vec<i64> = l
                .split(',')
                .map(|f| {
                    f.trim()
                        .parse()
                        .unwrap_or_else(|e| panic!("{}: {l:?}: {e}", path.display()))
                })
                .collect();
            assert_eq!(row.len(), columns, "{}: {l:?}", path.display());
            row
        })
        .collect()
}

struct Case {
    json: serde_json::Value,
    n_neurons: u32,
    n_steps: u32,
    params: NeuronParams,
    edges: Vec<(u32, u32, i16)>,
}

fn load(case: &str) -> Case {
    let dir = case_dir(case);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("params.json")).unwrap()).unwrap();
    let int = |key: &str| {
        json[key]
            .as_i64()
            .unwrap_or_else(|| panic!("{case}: params.json lacks {key}"))
    };
    let n_neurons = int("n_neurons") as u32;
    let per_neuron = |key: &str| -> Vec<i64> {
        let v: Vec<i64> = json[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_i64().unwrap())
            .collect();
        assert_eq!(v.len(), n_neurons as usize, "{case}: {key}");
        v
    };
    let (bias_mant, bias_exp) = (per_neuron("bias_mant"), per_neuron("bias_exp"));
    assert_eq!(
        (int("u_init"), int("v_init"), int("num_delay_bits")),
        (0, 0, 0),
        "{case}: the run must start at rest without delays"
    );
    let each: Vec<CompartmentParams> = (0..n_neurons as usize)
        .map(|i| CompartmentParams {
            decay_u_4096: int("D_u") as u16,
            decay_v_4096: int("D_v") as u16,
            vth_mant: int("threshold_mant") as i32,
            refractory_delay: int("refractory_delay") as u8,
            bias_mant: bias_mant[i] as i32,
            bias_exp: bias_exp[i] as u8,
            weight_exp: int("weight_exp") as i8,
        })
        .collect();
    assert_eq!(each[0].threshold_eff() as i64, int("threshold_eff"));
    // weights.csv is post,pre,weight_mantissa; our edges are (source = pre, target = post).
    let edges: Vec<(u32, u32, i16)> = read_csv(&dir.join("weights.csv"), 3)
        .iter()
        .map(|r| (r[1] as u32, r[0] as u32, r[2] as i16))
        .collect();
    assert_eq!(edges.len() as i64, int("n_recurrent_synapses"));
    Case {
        n_neurons,
        n_steps: int("n_steps") as u32,
        params: NeuronParams::per_neuron(&each).unwrap(),
        edges,
        json,
    }
}

/// `input.csv`: (step, neuron, total mantissa of the generators that fired at `step`).
fn expanded_input(case: &str) -> Vec<(u32, u32, i32)> {
    read_csv(&case_dir(case).join("input.csv"), 3)
        .iter()
        .map(|r| (r[0] as u32, r[1] as u32, r[2] as i32))
        .collect()
}

/// The generator form: one row per generator synapse of every generator spike, so rows for the
/// same (step, neuron) must add up inside `simulate`.
fn generator_input(case: &str) -> Vec<(u32, u32, i32)> {
    let dir = case_dir(case);
    let synapses = read_csv(&dir.join("input_weights.csv"), 3); // post, generator, weight
    let mut rows = Vec::new();
    for fired in read_csv(&dir.join("input_spikes.csv"), 2) {
        for s in synapses.iter().filter(|s| s[1] == fired[1]) {
            rows.push((fired[0] as u32, s[0] as u32, s[2] as i32));
        }
    }
    rows
}

fn check_against_reference(case: &str, out: &SimulationOutput, json: &serde_json::Value) {
    let dir = case_dir(case);
    let expected_spikes: Vec<(u32, u32)> = read_csv(&dir.join("spikes.csv"), 2)
        .iter()
        .map(|r| (r[0] as u32, r[1] as u32))
        .collect();
    assert_eq!(
        expected_spikes.len() as i64,
        json["n_spikes"].as_i64().unwrap(),
        "{case}: spikes.csv vs params.json"
    );
    let first_diff = out
        .spikes
        .iter()
        .zip(&expected_spikes)
        .position(|(a, b)| a != b);
    assert!(
        out.spikes == expected_spikes,
        "{case}: {} spikes vs {} expected; first difference at row {first_diff:?}",
        out.spikes.len(),
        expected_spikes.len()
    );
    let expected_trace: Vec<(u32, u32, i32, i32)> = read_csv(&dir.join("trace.csv"), 4)
        .iter()
        .map(|r| (r[0] as u32, r[1] as u32, r[2] as i32, r[3] as i32))
        .collect();
    let states = out.states.as_ref().unwrap();
    assert_eq!(states.len(), expected_trace.len(), "{case}: trace length");
    if let Some(i) = states.iter().zip(&expected_trace).position(|(a, b)| a != b) {
        panic!(
            "{case}: trace row {i}: got {:?}, expected {:?}",
            states[i], expected_trace[i]
        );
    }
}

#[test]
fn every_loihi_vector_is_reproduced_exactly() {
    for case in CASES {
        let c = load(case);
        for (form, input) in [
            ("input.csv", expanded_input(case)),
            ("generator files", generator_input(case)),
        ] {
            let out = simulate(c.n_neurons, &c.edges, &c.params, &input, c.n_steps, true)
                .unwrap_or_else(|e| panic!("{case}: {e:#}"));
            check_against_reference(case, &out, &c.json);
            eprintln!(
                "{case} ({form}): {} spikes and {} trace rows match",
                out.spikes.len(),
                out.states.as_ref().unwrap().len()
            );
        }
    }
}
