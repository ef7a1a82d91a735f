//! `aniso simulate --backend loihi|nest`: either simulator on a network the user brings as Parquet.
//!
//! Every input is checked before simulating; errors name the file, the column and the row.
//! Outputs are written atomically (temporary name, then rename).

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, ensure, Context, Result};
use serde::Deserialize;

use crate::sim::loihi::{
    simulate_store, CompartmentParams, NeuronParams, SynapseStore, WEIGHT_MANT_MAX, WEIGHT_MANT_MIN,
};
use crate::sim::nest::{self, IafPscAlphaParams, InputSpike, NestNetwork, RunSpec};
use crate::table::{read_parquet, write_parquet, Column, Table};

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Loihi,
    Nest,
}

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// `loihi` (bit-accurate integer compartments) or `nest` (iaf_psc_alpha, exact integration).
    #[arg(long, value_enum)]
    pub backend: Backend,
    /// Synapses: loihi `source, target: u32, weight: i32` (mantissa; `weight_mantissa` also
    /// accepted); nest `source, target: u32, weight_pA, delay_ms: f64`. Duplicate rows add.
    #[arg(long)]
    pub edges: PathBuf,
    /// Neuron parameters (TOML; see docs/cli.md, `aniso simulate`).
    #[arg(long)]
    pub params: PathBuf,
    /// External spikes: loihi `step, neuron: u32, weight: i32`; nest `time_ms: f64, neuron: u32,
    /// weight_pA, delay_ms: f64`. Rows for the same spike time and neuron add.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Number of neurons (ids 0..N).
    #[arg(long)]
    pub neurons: u32,
    /// Loihi: number of steps.
    #[arg(long)]
    pub steps: Option<u32>,
    /// NEST: step in ms (default 0.1).
    #[arg(long, default_value_t = 0.1)]
    pub dt_ms: f64,
    /// NEST: simulated time in ms.
    #[arg(long)]
    pub t_ms: Option<f64>,
    /// NEST: initial membrane potentials `neuron: u32, v0_mV: f64` (default E_L for all).
    #[arg(long)]
    pub v0: Option<PathBuf>,
    /// Spikes out: loihi `step, neuron`; nest `time_ms, neuron`.
    #[arg(long)]
    pub out: PathBuf,
    /// Loihi: also write the state after every step, `step, neuron: u32, u, v: i32`.
    #[arg(long)]
    pub record_state: Option<PathBuf>,
    /// NEST: neurons whose V_m is recorded after every step (comma-separated ids).
    #[arg(long, value_delimiter = ',')]
    pub record_vm: Vec<u32>,
    /// NEST: where the V_m recording goes, `time_ms: f64, neuron: u32, v_mV: f64`.
    #[arg(long)]
    pub vm_out: Option<PathBuf>,
    /// Print the wall time of each phase (read, build, simulate, write) to stderr.
    #[arg(long)]
    pub timings: bool,
}

/// Wall time per phase, for `--timings` (the benchmark script reads it; nothing else depends on it).
struct Phases {
    enabled: bool,
    start: std::time::Instant,
    last: std::time::Instant,
}

impl Phases {
    fn new(enabled: bool) -> Self {
        let now = std::time::Instant::now();
        Phases {
            enabled,
            start: now,
            last: now,
        }
    }

    /// Ends the phase `name` (started at the previous mark).
    fn mark(&mut self, name: &str) {
        if self.enabled {
            let now = std::time::Instant::now();
            eprintln!(
                "timing {name}: {:.2} ms",
                (now - self.last).as_secs_f64() * 1e3
            );
            self.last = now;
        }
    }

    fn total(&self) {
        if self.enabled {
            eprintln!(
                "timing total (after argument parsing): {:.2} ms",
                self.start.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}

/// Loihi parameter file; names as in `pipeline.toml`'s `[loihi.*]` (refractory without `_steps`).
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct LoihiParamsFile {
    decay_u_4096: u32,
    decay_v_4096: u32,
    vth_mant: i64,
    #[serde(default = "one")]
    refractory_delay: u32,
    #[serde(default)]
    bias_mant: i64,
    #[serde(default)]
    bias_exp: u32,
    #[serde(default)]
    weight_exp: i32,
}

fn one() -> u32 {
    1
}

/// NEST parameter file with NEST's names (units: pF, ms, mV, nS, pA); the unit-suffixed names of
/// the reference vectors (`C_m_pF`, …) are accepted too.
#[allow(non_snake_case)]
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct NestParamsFile {
    #[serde(alias = "C_m_pF")]
    C_m: f64,
    #[serde(alias = "tau_m_ms")]
    tau_m: Option<f64>,
    #[serde(alias = "g_L_nS")]
    g_L: Option<f64>,
    #[serde(alias = "E_L_mV")]
    E_L: f64,
    #[serde(alias = "V_th_mV")]
    V_th: f64,
    #[serde(alias = "V_reset_mV")]
    V_reset: f64,
    #[serde(alias = "t_ref_ms")]
    t_ref: f64,
    #[serde(alias = "tau_syn_ex_ms")]
    tau_syn_ex: f64,
    #[serde(alias = "tau_syn_in_ms")]
    tau_syn_in: f64,
    #[serde(default, alias = "I_e_pA")]
    I_e: f64,
    #[serde(default, alias = "V_min_mV")]
    V_min: Option<f64>,
}

fn read_toml<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    toml::from_str(&text).map_err(|e| anyhow!("{}: {}", path.display(), e.to_string().trim()))
}

fn table(path: &Path) -> Result<Table> {
    Ok(read_parquet(path)?.0)
}

/// A column of a user file, with the file named in the error.
fn col<T>(path: &Path, r: Result<T>) -> Result<T> {
    r.map_err(|e| anyhow!("{}: {e}", path.display()))
}

fn check_ids(path: &Path, name: &str, ids: &[u32], n: u32) -> Result<()> {
    // Vectorised and parallel; the row is looked up only when there is a bad one.
    if !crate::sim::csr::all_below(ids, n as usize) {
        let row = ids.iter().position(|&i| i >= n).unwrap_or(0);
        bail!(
            "{}: column `{name}` row {row}: neuron {} is not below --neurons {n}",
            path.display(),
            ids[row]
        );
    }
    Ok(())
}

/// The error of a network build from the edge file: the builders check every id themselves
/// (vectorised, once); when that fails, the CLI's wording — the column and `--neurons` — is looked
/// up, and any other problem is reported with the file's name.
fn edge_error(
    path: &Path,
    source: &[u32],
    target: &[u32],
    n: u32,
    e: anyhow::Error,
) -> anyhow::Error {
    check_ids(path, "source", source, n)
        .and_then(|()| check_ids(path, "target", target, n))
        .err()
        .unwrap_or_else(|| anyhow!("{}: {e}", path.display()))
}

fn write_out(path: &Path, t: &Table, command: &str) -> Result<()> {
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    write_parquet(
        &tmp,
        t,
        &[("aniso.command".to_string(), command.to_string())],
    )?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} to {}", tmp.display(), path.display()))
}

pub fn run(a: &SimulateArgs) -> Result<()> {
    match a.backend {
        Backend::Loihi => run_loihi(a),
        Backend::Nest => run_nest(a),
    }
}

fn run_loihi(a: &SimulateArgs) -> Result<()> {
    let mut phases = Phases::new(a.timings);
    let steps = a
        .steps
        .ok_or_else(|| anyhow!("--backend loihi needs --steps"))?;
    ensure!(
        a.t_ms.is_none() && a.v0.is_none() && a.record_vm.is_empty(),
        "--t-ms, --v0 and --record-vm are NEST options; Loihi uses --steps and --record-state"
    );
    let p: LoihiParamsFile = read_toml(&a.params)?;
    let mut params = CompartmentParams {
        decay_u_4096: 0,
        decay_v_4096: 0,
        vth_mant: 0,
        refractory_delay: 1,
        bias_mant: 0,
        bias_exp: 0,
        weight_exp: 0,
    };
    // Out-of-type values become out-of-range ones, which validate() names.
    params.decay_u_4096 = p.decay_u_4096.min(u16::MAX as u32) as u16;
    params.decay_v_4096 = p.decay_v_4096.min(u16::MAX as u32) as u16;
    params.vth_mant = p.vth_mant.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
    params.refractory_delay = p.refractory_delay.min(u8::MAX as u32) as u8;
    params.bias_mant = p.bias_mant.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
    params.bias_exp = p.bias_exp.min(u8::MAX as u32) as u8;
    params.weight_exp = p.weight_exp.clamp(i8::MIN as i32, i8::MAX as i32) as i8;
    params
        .validate()
        .map_err(|e| anyhow!("{}: {e}", a.params.display()))?;

    phases.mark("params");
    let e = table(&a.edges)?;
    phases.mark("read edges");
    let (src, tgt) = (
        col(&a.edges, e.u32s_ref("source"))?,
        col(&a.edges, e.u32s_ref("target"))?,
    );
    let wname = if e.has("weight") {
        "weight"
    } else {
        "weight_mantissa"
    };
    let w = col(
        &a.edges,
        e.i16s_in(
            wname,
            WEIGHT_MANT_MIN..=WEIGHT_MANT_MAX,
            "the 8-bit mantissa range",
        ),
    )?;
    let store = SynapseStore::from_columns(a.neurons, &src, &tgt, &w)
        .map_err(|e| edge_error(&a.edges, &src, &tgt, a.neurons, e))?;
    drop((src, tgt, w));
    drop(e);
    phases.mark("build synapses");
    let mut external = Vec::new();
    if let Some(path) = &a.input {
        let t = table(path)?;
        let (step, neuron, w) = (
            col(path, t.u32s("step"))?,
            col(path, t.u32s("neuron"))?,
            col(path, t.ints("weight"))?,
        );
        check_ids(path, "neuron", &neuron, a.neurons)?;
        for row in 0..step.len() {
            ensure!(
                step[row] < steps,
                "{}: column `step` row {row}: {} is not below --steps {steps}",
                path.display(),
                step[row]
            );
            ensure!(
                (WEIGHT_MANT_MIN as i64..=WEIGHT_MANT_MAX as i64).contains(&w[row]),
                "{}: column `weight` row {row}: {} is outside the 8-bit mantissa range (one row = one generator spike)",
                path.display(),
                w[row]
            );
            external.push((step[row], neuron[row], w[row] as i32));
        }
        // Several generator spikes into one neuron in one step add (as on the chip).
        external.sort_by_key(|&(s, n, _)| (s, n));
        external.dedup_by(|b, a| {
            if (a.0, a.1) == (b.0, b.1) {
                a.2 += b.2;
                true
            } else {
                false
            }
        });
    }
    phases.mark("input");
    let out = simulate_store(
        store,
        &NeuronParams::uniform(params),
        &external,
        steps,
        a.record_state.is_some(),
    )?;
    let spikes = Table::new()
        .with(
            "step",
            Column::U32(out.spikes.iter().map(|s| s.0).collect()),
        )
        .with(
            "neuron",
            Column::U32(out.spikes.iter().map(|s| s.1).collect()),
        );
    phases.mark("simulate");
    write_out(&a.out, &spikes, "simulate --backend loihi")?;
    phases.mark("write spikes");
    if let (Some(path), Some(states)) = (&a.record_state, &out.states) {
        let t = Table::new()
            .with("step", Column::U32(states.iter().map(|s| s.0).collect()))
            .with("neuron", Column::U32(states.iter().map(|s| s.1).collect()))
            .with("u", Column::I32(states.iter().map(|s| s.2).collect()))
            .with("v", Column::I32(states.iter().map(|s| s.3).collect()));
        write_out(path, &t, "simulate --backend loihi")?;
    }
    println!(
        "{} spikes of {} neurons in {steps} steps → {}",
        out.spikes.len(),
        a.neurons,
        a.out.display()
    );
    phases.total();
    Ok(())
}

fn run_nest(a: &SimulateArgs) -> Result<()> {
    let mut phases = Phases::new(a.timings);
    let t_ms = a
        .t_ms
        .ok_or_else(|| anyhow!("--backend nest needs --t-ms"))?;
    ensure!(
        a.steps.is_none() && a.record_state.is_none(),
        "--steps and --record-state are Loihi options; NEST uses --t-ms and --record-vm"
    );
    ensure!(
        a.record_vm.is_empty() == a.vm_out.is_none(),
        "--record-vm and --vm-out go together"
    );
    let p: NestParamsFile = read_toml(&a.params)?;
    let tau_m = match (p.tau_m, p.g_L) {
        (Some(t), None) => t,
        (None, Some(g)) => p.C_m / g,
        _ => bail!(
            "{}: give exactly one of `tau_m` (ms) and `g_L` (nS)",
            a.params.display()
        ),
    };
    let params = IafPscAlphaParams {
        c_m_pf: p.C_m,
        tau_m_ms: tau_m,
        e_l_mv: p.E_L,
        v_th_mv: p.V_th,
        v_reset_mv: p.V_reset,
        t_ref_ms: p.t_ref,
        tau_syn_ex_ms: p.tau_syn_ex,
        tau_syn_in_ms: p.tau_syn_in,
        i_e_pa: p.I_e,
        v_min_mv: p.V_min,
    };
    params
        .validate()
        .map_err(|e| anyhow!("{}: {e}", a.params.display()))?;

    phases.mark("params");
    let e = table(&a.edges)?;
    phases.mark("read edges");
    let (src, tgt) = (
        col(&a.edges, e.u32s_ref("source"))?,
        col(&a.edges, e.u32s_ref("target"))?,
    );
    let (w, d) = (
        col(&a.edges, e.finite_f64s_ref("weight_pA"))?,
        col(&a.edges, e.finite_f64s_ref("delay_ms"))?,
    );
    let edges = nest::EdgeColumns {
        source: &src,
        target: &tgt,
        weight_pa: &w,
        delay_ms: &d,
    };
    let net = NestNetwork::from_columns(a.neurons as usize, edges, a.dt_ms)
        .map_err(|e| edge_error(&a.edges, &src, &tgt, a.neurons, e))?;
    drop((src, tgt, w, d));
    drop(e);
    phases.mark("build network");
    let mut inputs = Vec::new();
    if let Some(path) = &a.input {
        let t = table(path)?;
        let (time, neuron) = (
            col(path, t.finite_f64s("time_ms"))?,
            col(path, t.u32s("neuron"))?,
        );
        let (w, d) = (
            col(path, t.finite_f64s("weight_pA"))?,
            col(path, t.finite_f64s("delay_ms"))?,
        );
        check_ids(path, "neuron", &neuron, a.neurons)?;
        inputs = (0..time.len())
            .map(|i| InputSpike {
                time_ms: time[i],
                neuron: neuron[i],
                weight_pa: w[i],
                delay_ms: d[i],
            })
            .collect();
    }
    let v0 = match &a.v0 {
        None => None,
        Some(path) => {
            let t = table(path)?;
            let (n, v) = (
                col(path, t.u32s("neuron"))?,
                col(path, t.finite_f64s("v0_mV"))?,
            );
            check_ids(path, "neuron", &n, a.neurons)?;
            let mut v0 = vec![params.e_l_mv; a.neurons as usize];
            for (i, &id) in n.iter().enumerate() {
                v0[id as usize] = v[i];
            }
            Some(v0)
        }
    };
    phases.mark("input, v0");
    let record: Vec<u32> = a.record_vm.clone();
    check_ids(Path::new("--record-vm"), "ids", &record, a.neurons)?;
    let spec = RunSpec {
        params,
        inputs: &inputs,
        v0_mv: v0.as_deref(),
        t_ms,
        record_neurons: &record,
    };
    let out = nest::simulate(&net, &spec).map_err(|e| anyhow!("{e:#}"))?;
    phases.mark("simulate");
    let spikes = Table::new()
        .with(
            "time_ms",
            Column::F64(out.spikes.iter().map(|s| s.time_ms).collect()),
        )
        .with(
            "neuron",
            Column::U32(out.spikes.iter().map(|s| s.neuron).collect()),
        );
    write_out(&a.out, &spikes, "simulate --backend nest")?;
    phases.mark("write spikes");
    if let Some(path) = &a.vm_out {
        let t = Table::new()
            .with(
                "time_ms",
                Column::F64(out.samples.iter().map(|s| s.time_ms).collect()),
            )
            .with(
                "neuron",
                Column::U32(out.samples.iter().map(|s| s.neuron).collect()),
            )
            .with(
                "v_mV",
                Column::F64(out.samples.iter().map(|s| s.v_mv).collect()),
            );
        write_out(path, &t, "simulate --backend nest")?;
    }
    println!(
        "{} spikes of {} neurons in {t_ms} ms → {}",
        out.spikes.len(),
        a.neurons,
        a.out.display()
    );
    phases.total();
    Ok(())
}
