//! `aniso simulate` on user files, end to end: the reference vectors converted to the documented
//! Parquet inputs must come back as the reference outputs; bad inputs get clear errors.

use crate::common::*;

use std::path::Path;

use aniso::table::{read_parquet, write_parquet, Column, Table};

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (
        header,
        lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect(),
    )
}

fn column(path: &Path, name: &str) -> Vec<String> {
    let (h, rows) = csv(path);
    let i = h.iter().position(|c| c == name).unwrap();
    rows.into_iter().map(|r| r[i].clone()).collect()
}

fn u32s(v: &[String]) -> Vec<u32> {
    v.iter().map(|x| x.parse().unwrap()).collect()
}
fn f64s(v: &[String]) -> Vec<f64> {
    v.iter().map(|x| x.parse().unwrap()).collect()
}

fn write(path: &Path, t: Table) {
    write_parquet(path, &t, &[]).unwrap();
}

fn run(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_aniso"))
        .args(args)
        .output()
        .unwrap()
}

/// Writes the Loihi vector `case` as the CLI's input files in `dir`; returns the params path.
fn loihi_inputs(case: &str, dir: &Path) {
    let v = vectors_dir().join("loihi").join(case);
    let w = v.join("weights.csv");
    write(
        &dir.join("edges.parquet"),
        Table::new()
            .with("source", Column::U32(u32s(&column(&w, "pre"))))
            .with("target", Column::U32(u32s(&column(&w, "post"))))
            .with(
                "weight",
                Column::I32(
                    column(&w, "weight_mantissa")
                        .iter()
                        .map(|x| x.parse().unwrap())
                        .collect(),
                ),
            ),
    );
    // One row per generator spike and synapse: the form a user has (rows add).
    let (gen_step, gen) = (
        u32s(&column(&v.join("input_spikes.csv"), "step")),
        u32s(&column(&v.join("input_spikes.csv"), "generator")),
    );
    let iw = v.join("input_weights.csv");
    let (post, g, wm) = (
        u32s(&column(&iw, "post")),
        u32s(&column(&iw, "generator")),
        column(&iw, "weight_mantissa"),
    );
    let (mut s, mut n, mut wt) = (vec![], vec![], vec![]);
    for (k, &gg) in gen.iter().enumerate() {
        for j in 0..g.len() {
            if g[j] == gg {
                s.push(gen_step[k]);
                n.push(post[j]);
                wt.push(wm[j].parse::<i32>().unwrap());
            }
        }
    }
    write(
        &dir.join("input.parquet"),
        Table::new()
            .with("step", Column::U32(s))
            .with("neuron", Column::U32(n))
            .with("weight", Column::I32(wt)),
    );
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(v.join("params.json")).unwrap()).unwrap();
    std::fs::write(
        dir.join("params.toml"),
        format!(
            "decay_u_4096 = {}\ndecay_v_4096 = {}\nvth_mant = {}\nrefractory_delay = {}\n",
            p["D_u"], p["D_v"], p["threshold_mant"], p["refractory_delay"]
        ),
    )
    .unwrap();
}

#[test]
fn loihi_backend_reproduces_the_vectors_from_parquet_files() {
    for case in ["paper_params", "brian2loihi_paper_params_R2"] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        loihi_inputs(case, d);
        let (out, state) = (d.join("spikes.parquet"), d.join("state.parquet"));
        let o = run(&[
            "simulate",
            "--backend",
            "loihi",
            "--edges",
            d.join("edges.parquet").to_str().unwrap(),
            "--params",
            d.join("params.toml").to_str().unwrap(),
            "--input",
            d.join("input.parquet").to_str().unwrap(),
            "--neurons",
            "50",
            "--steps",
            "100",
            "--out",
            out.to_str().unwrap(),
            "--record-state",
            state.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{case}: {}", stderr(&o));
        let v = vectors_dir().join("loihi").join(case);
        let (t, _) = read_parquet(&out).unwrap();
        assert_eq!(
            t.u32s("step").unwrap(),
            u32s(&column(&v.join("spikes.csv"), "step")),
            "{case} spike steps"
        );
        assert_eq!(
            t.u32s("neuron").unwrap(),
            u32s(&column(&v.join("spikes.csv"), "neuron")),
            "{case} spike neurons"
        );
        let (st, _) = read_parquet(&state).unwrap();
        let tr = v.join("trace.csv");
        let ints = |c: &str| {
            column(&tr, c)
                .iter()
                .map(|x| x.parse::<i64>().unwrap())
                .collect::<Vec<_>>()
        };
        assert_eq!(st.ints("u").unwrap(), ints("u"), "{case} u trace");
        assert_eq!(st.ints("v").unwrap(), ints("v"), "{case} v trace");
    }
}

#[test]
fn nest_backend_reproduces_the_vectors_from_parquet_files() {
    for case in ["ref200_ie380", "ref200_w2", "ref200_paperinput"] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let v = vectors_dir().join("nest").join(case);
        let e = v.join("edges.csv");
        write(
            &d.join("edges.parquet"),
            Table::new()
                .with("source", Column::U32(u32s(&column(&e, "pre"))))
                .with("target", Column::U32(u32s(&column(&e, "post"))))
                .with("weight_pA", Column::F64(f64s(&column(&e, "weight_pA"))))
                .with("delay_ms", Column::F64(f64s(&column(&e, "delay_ms")))),
        );
        let i = v.join("input.csv");
        write(
            &d.join("input.parquet"),
            Table::new()
                .with("time_ms", Column::F64(f64s(&column(&i, "time_ms"))))
                .with("neuron", Column::U32(u32s(&column(&i, "neuron"))))
                .with("weight_pA", Column::F64(f64s(&column(&i, "weight_pA"))))
                .with("delay_ms", Column::F64(f64s(&column(&i, "delay_ms")))),
        );
        let v0 = v.join("v0.csv");
        write(
            &d.join("v0.parquet"),
            Table::new()
                .with("neuron", Column::U32(u32s(&column(&v0, "neuron"))))
                .with("v0_mV", Column::F64(f64s(&column(&v0, "v0_mV")))),
        );
        let p: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(v.join("params.json")).unwrap()).unwrap();
        let keys = [
            "C_m_pF",
            "tau_m_ms",
            "E_L_mV",
            "V_th_mV",
            "V_reset_mV",
            "t_ref_ms",
            "tau_syn_ex_ms",
            "tau_syn_in_ms",
            "I_e_pA",
        ];
        let params: String = keys
            .iter()
            .map(|k| format!("{} = {}\n", k.rsplit_once('_').unwrap().0, p[k]))
            .collect();
        std::fs::write(d.join("params.toml"), params).unwrap();
        let rec: Vec<String> = p["vm_neurons"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.to_string())
            .collect();
        let (out, vm) = (d.join("spikes.parquet"), d.join("vm.parquet"));
        let o = run(&[
            "simulate",
            "--backend",
            "nest",
            "--edges",
            d.join("edges.parquet").to_str().unwrap(),
            "--params",
            d.join("params.toml").to_str().unwrap(),
            "--input",
            d.join("input.parquet").to_str().unwrap(),
            "--v0",
            d.join("v0.parquet").to_str().unwrap(),
            "--neurons",
            "200",
            "--dt-ms",
            "0.1",
            "--t-ms",
            "500",
            "--out",
            out.to_str().unwrap(),
            "--record-vm",
            &rec.join(","),
            "--vm-out",
            vm.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{case}: {}", stderr(&o));
        let (t, _) = read_parquet(&out).unwrap();
        let steps: Vec<i64> = t
            .f64s("time_ms")
            .unwrap()
            .iter()
            .map(|x| (x / 0.1).round() as i64)
            .collect();
        let exp: Vec<i64> = f64s(&column(&v.join("spikes.csv"), "time_ms"))
            .iter()
            .map(|x| (x / 0.1).round() as i64)
            .collect();
        assert_eq!(steps, exp, "{case} spike times");
        assert_eq!(
            t.u32s("neuron").unwrap(),
            u32s(&column(&v.join("spikes.csv"), "neuron")),
            "{case} spike neurons"
        );
        let (vt, _) = read_parquet(&vm).unwrap();
        let expected_vm = f64s(&column(&v.join("vm.csv"), "v_mV"));
        let ours = vt.f64s("v_mV").unwrap();
        // The reference recorder stops 1 ms early (vectors README); compare the rows it has.
        assert!(ours.len() >= expected_vm.len());
        let max_err = expected_vm
            .iter()
            .zip(&ours)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(max_err <= 1e-9, "{case}: V_m differs by {max_err} mV");
    }
}

#[test]
fn bad_user_input_gets_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    loihi_inputs("paper_params", d);
    let args = |edges: &Path, params: &Path, neurons: &str| -> std::process::Output {
        run(&[
            "simulate",
            "--backend",
            "loihi",
            "--edges",
            edges.to_str().unwrap(),
            "--params",
            params.to_str().unwrap(),
            "--neurons",
            neurons,
            "--steps",
            "10",
            "--out",
            d.join("o.parquet").to_str().unwrap(),
        ])
    };
    let (edges, params) = (d.join("edges.parquet"), d.join("params.toml"));
    let o = args(&edges, &params, "20");
    assert!(
        !o.status.success()
            && stderr(&o).contains("is not below --neurons 20")
            && stderr(&o).contains("edges.parquet"),
        "{}",
        stderr(&o)
    );
    write(
        &d.join("heavy.parquet"),
        Table::new()
            .with("source", Column::U32(vec![0]))
            .with("target", Column::U32(vec![1]))
            .with("weight", Column::I32(vec![300])),
    );
    let o = args(&d.join("heavy.parquet"), &params, "50");
    assert!(
        !o.status.success() && stderr(&o).contains("300 is outside the 8-bit mantissa range"),
        "{}",
        stderr(&o)
    );
    std::fs::write(
        d.join("bad.toml"),
        "decay_u_4096 = 5000\ndecay_v_4096 = 400\nvth_mant = 1000\n",
    )
    .unwrap();
    let o = args(&edges, &d.join("bad.toml"), "50");
    assert!(
        !o.status.success() && stderr(&o).contains("bad.toml") && stderr(&o).contains("4096"),
        "{}",
        stderr(&o)
    );
    std::fs::write(
        d.join("typo.toml"),
        "decay_u_4096 = 380\ndecay_v_4096 = 400\nvth = 1000\n",
    )
    .unwrap();
    let o = args(&edges, &d.join("typo.toml"), "50");
    assert!(
        !o.status.success() && stderr(&o).contains("unknown field `vth`"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("o.parquet").exists(), "no output after an error");
    let o = args(&d.join("missing.parquet"), &params, "50");
    assert!(
        !o.status.success() && stderr(&o).contains("missing.parquet"),
        "{}",
        stderr(&o)
    );
}

/// The NEST backend names the file, column, row and `--neurons` for an id out of range, and the
/// file for a delay off the dt grid.
#[test]
fn nest_backend_names_bad_edges() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("params.toml"),
        "C_m = 250.0\ntau_m = 10.0\nE_L = -70.0\nV_th = -55.0\nV_reset = -70.0\nt_ref = 2.0\n\
         tau_syn_ex = 5.0\ntau_syn_in = 5.0\n",
    )
    .unwrap();
    let edges = |name: &str, target: u32, delay_ms: f64| {
        let path = d.join(name);
        write(
            &path,
            Table::new()
                .with("source", Column::U32(vec![0, 1, 2]))
                .with("target", Column::U32(vec![1, 2, target]))
                .with("weight_pA", Column::F64(vec![40.0; 3]))
                .with("delay_ms", Column::F64(vec![1.0, 1.0, delay_ms])),
        );
        path
    };
    let args = |edges: &Path| {
        run(&[
            "simulate",
            "--backend",
            "nest",
            "--edges",
            edges.to_str().unwrap(),
            "--params",
            d.join("params.toml").to_str().unwrap(),
            "--neurons",
            "5",
            "--t-ms",
            "1",
            "--out",
            d.join("o.parquet").to_str().unwrap(),
        ])
    };
    let o = args(&edges("far.parquet", 7, 1.0));
    assert!(
        !o.status.success()
            && stderr(&o)
                .contains("far.parquet: column `target` row 2: neuron 7 is not below --neurons 5"),
        "{}",
        stderr(&o)
    );
    let o = args(&edges("offgrid.parquet", 3, 1.05));
    assert!(
        !o.status.success() && stderr(&o).contains("offgrid.parquet"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("o.parquet").exists(), "no output after an error");
    let o = args(&edges("ok.parquet", 3, 1.0));
    assert!(o.status.success(), "{}", stderr(&o));
}
