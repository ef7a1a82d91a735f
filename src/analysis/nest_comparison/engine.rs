//! `nest.engine`: which simulator computes the NEST side of the comparison.
//!
//! * `builtin` — our `iaf_psc_alpha` simulator ([`crate::sim::nest`]), in process.
//! * `nest-simulator` — NEST itself. Each run's network, input and parameters are written in the
//!   file format of `aniso simulate --backend nest` (docs/cli.md), and `tools/crosscheck/nest_simulate.py`
//!   (compiled into the binary) simulates them in a `nest.python` subprocess, single-threaded, with
//!   one `spike_generator` per input train. Its spikes come back in the builtin engine's form, so
//!   everything after the simulation is shared. The pulse-packet input is drawn on our side (seeded,
//!   as for the builtin engine): both engines see the same input spikes.
//!
//! The stage key holds the engine and, for `nest-simulator`, NEST's version (asked of `nest.python`
//! once per process), not the interpreter's path.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use anyhow::{anyhow, bail, ensure, Context, Result};

use crate::config::{Config, Loaded, NestEngine};
use crate::network::Network;
use crate::sim::nest::{IafPscAlphaParams, NestNetwork, RunSpec};
use crate::table::{read_parquet, write_parquet, Column, Table};

use super::runs::{builtin_spikes, nest_edges, nest_network};

/// The NEST driver, `tools/crosscheck/nest_simulate.py`.
const DRIVER: &str = include_str!("../../../tools/crosscheck/nest_simulate.py");

/// The engine of one stage run.
pub enum Engine {
    Builtin,
    NestSimulator(NestSimulator),
}

/// One network as the engine needs it: our delivery CSR, or its edges file for NEST.
pub enum EngineNetwork {
    Builtin(NestNetwork),
    File { edges: PathBuf, n_neurons: usize },
}

/// A network's edges file goes when the network does (the networks case writes one per run).
impl Drop for EngineNetwork {
    fn drop(&mut self) {
        if let EngineNetwork::File { edges, .. } = self {
            std::fs::remove_file(edges).ok();
        }
    }
}

/// NEST through `python`, with its files in `dir`.
pub struct NestSimulator {
    python: PathBuf,
    dir: PathBuf,
    dt_ms: f64,
}

impl Engine {
    /// The configured engine; `work_dir` holds the NEST engine's files (created here).
    pub fn new(cfg: &Loaded, work_dir: &Path) -> Result<Engine> {
        let c = &cfg.config;
        Ok(match c.nest.engine {
            NestEngine::Builtin => Engine::Builtin,
            NestEngine::NestSimulator => {
                let python = nest_python(cfg);
                nest_version(&python)?;
                std::fs::create_dir_all(work_dir)
                    .with_context(|| format!("cannot create {}", work_dir.display()))?;
                std::fs::write(work_dir.join("nest_simulate.py"), DRIVER)?;
                Engine::NestSimulator(NestSimulator {
                    python,
                    dir: work_dir.to_path_buf(),
                    dt_ms: c.nest.dt_ms,
                })
            }
        })
    }

    /// `network` in the engine's form; `name` names its edges file.
    pub fn network(&self, cfg: &Config, network: &Network, name: &str) -> Result<EngineNetwork> {
        match self {
            Engine::Builtin => Ok(EngineNetwork::Builtin(nest_network(cfg, network)?)),
            Engine::NestSimulator(sim) => {
                let edges = nest_edges(cfg, network);
                let path = sim.dir.join(format!("edges-{name}.parquet"));
                let t = Table::new()
                    .with(
                        "source",
                        Column::U32(edges.iter().map(|e| e.source).collect()),
                    )
                    .with(
                        "target",
                        Column::U32(edges.iter().map(|e| e.target).collect()),
                    )
                    .with(
                        "weight_pA",
                        Column::F64(edges.iter().map(|e| e.weight_pa).collect()),
                    )
                    .with(
                        "delay_ms",
                        Column::F64(edges.iter().map(|e| e.delay_ms).collect()),
                    );
                write_parquet(&path, &t, &[])?;
                Ok(EngineNetwork::File {
                    edges: path,
                    n_neurons: network.n_neurons(),
                })
            }
        }
    }

    /// Every spike of one run, (time_ms, neuron) sorted by time then neuron; `tag` names its files.
    /// Single-threaded: runs are the parallel unit.
    pub fn simulate(
        &self,
        net: &EngineNetwork,
        spec: &RunSpec,
        tag: &str,
    ) -> Result<Vec<(f64, u32)>> {
        match (self, net) {
            (Engine::Builtin, EngineNetwork::Builtin(n)) => builtin_spikes(n, spec),
            (Engine::NestSimulator(sim), EngineNetwork::File { edges, n_neurons }) => {
                sim.simulate(edges, *n_neurons, spec, tag)
            }
            _ => bail!("network prepared for another NEST engine"),
        }
    }
}

impl NestSimulator {
    fn simulate(
        &self,
        edges: &Path,
        n: usize,
        spec: &RunSpec,
        tag: &str,
    ) -> Result<Vec<(f64, u32)>> {
        ensure!(
            spec.v0_mv.is_none() && spec.record_neurons.is_empty(),
            "the NEST engine starts every neuron at E_L and records spikes only"
        );
        let file = |what: &str, ext: &str| self.dir.join(format!("{what}-{tag}.{ext}"));
        let (params, input, out) = (
            file("params", "toml"),
            file("input", "parquet"),
            file("spikes", "parquet"),
        );
        std::fs::write(&params, params_toml(&spec.params))?;
        let rows = spec.inputs;
        let t = Table::new()
            .with(
                "time_ms",
                Column::F64(rows.iter().map(|r| r.time_ms).collect()),
            )
            .with(
                "neuron",
                Column::U32(rows.iter().map(|r| r.neuron).collect()),
            )
            .with(
                "weight_pA",
                Column::F64(rows.iter().map(|r| r.weight_pa).collect()),
            )
            .with(
                "delay_ms",
                Column::F64(rows.iter().map(|r| r.delay_ms).collect()),
            );
        write_parquet(&input, &t, &[])?;
        let path = |p: &Path| p.display().to_string();
        let o = Command::new(&self.python)
            .arg(self.dir.join("nest_simulate.py"))
            .args(["--edges", &path(edges), "--params", &path(&params)])
            .args(["--input", &path(&input), "--out", &path(&out)])
            .args([
                "--neurons",
                &n.to_string(),
                "--t-ms",
                &spec.t_ms.to_string(),
            ])
            .args(["--dt-ms", &self.dt_ms.to_string()])
            .env("PYNEST_QUIET", "1")
            .output()
            .with_context(|| format!("cannot run {}", self.python.display()))?;
        if !o.status.success() {
            bail!(
                "NEST ({}) failed on run {tag}:\n{}",
                self.python.display(),
                String::from_utf8_lossy(&o.stderr).trim()
            );
        }
        let t = read_parquet(&out)?.0;
        let spikes = t
            .f64s("time_ms")?
            .into_iter()
            .zip(t.u32s("neuron")?)
            .collect();
        for f in [&params, &input, &out] {
            std::fs::remove_file(f).ok();
        }
        Ok(spikes)
    }
}

/// The parameter file of the driver (NEST's names; `{:?}` prints the shortest exact decimal).
fn params_toml(p: &IafPscAlphaParams) -> String {
    let mut s = format!(
        "C_m = {:?}\ntau_m = {:?}\nE_L = {:?}\nV_th = {:?}\nV_reset = {:?}\nt_ref = {:?}\n\
         tau_syn_ex = {:?}\ntau_syn_in = {:?}\nI_e = {:?}\n",
        p.c_m_pf,
        p.tau_m_ms,
        p.e_l_mv,
        p.v_th_mv,
        p.v_reset_mv,
        p.t_ref_ms,
        p.tau_syn_ex_ms,
        p.tau_syn_in_ms,
        p.i_e_pa
    );
    if let Some(v) = p.v_min_mv {
        s.push_str(&format!("V_min = {v:?}\n"));
    }
    s
}

/// `nest.python`, resolved against the config file's directory.
pub fn nest_python(cfg: &Loaded) -> PathBuf {
    cfg.resolve(&cfg.config.nest.python)
}

/// NEST's version as `python` reports it (asked once per interpreter and process). The error says
/// how to get a working `nest.python`.
pub fn nest_version(python: &Path) -> Result<String> {
    static VERSIONS: Mutex<BTreeMap<PathBuf, String>> = Mutex::new(BTreeMap::new());
    if let Some(v) = VERSIONS.lock().expect("lock").get(python) {
        return Ok(v.clone());
    }
    let hint = "create it with `tools/venv.sh nest` and set nest.python to the path it prints, \
                or set nest.engine = \"builtin\"";
    let o = Command::new(python)
        .args(["-c", "import nest; print(nest.__version__)"])
        .env("PYNEST_QUIET", "1")
        .output()
        .map_err(|e| {
            anyhow!(
                "nest.engine = \"nest-simulator\": cannot run nest.python = {} ({e}); {hint}",
                python.display()
            )
        })?;
    let version = String::from_utf8_lossy(&o.stdout)
        .lines()
        .last()
        .unwrap_or("")
        .trim()
        .to_string();
    if !o.status.success() || version.is_empty() {
        bail!(
            "nest.engine = \"nest-simulator\": nest.python = {} cannot import NEST: {}; {hint}",
            python.display(),
            String::from_utf8_lossy(&o.stderr).trim()
        );
    }
    VERSIONS
        .lock()
        .expect("lock")
        .insert(python.to_path_buf(), version.clone());
    Ok(version)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_file_carries_every_value_exactly() {
        let p = IafPscAlphaParams {
            c_m_pf: 250.0,
            tau_m_ms: 10.0 / 3.0,
            e_l_mv: -70.0,
            v_th_mv: -55.1,
            v_reset_mv: -70.0,
            t_ref_ms: 2.0,
            tau_syn_ex_ms: 0.1 + 0.2,
            tau_syn_in_ms: 5.0,
            i_e_pa: 380.0,
            v_min_mv: Some(-90.0),
        };
        let t: toml::Table = toml::from_str(&params_toml(&p)).unwrap();
        let get = |k: &str| t[k].as_float().unwrap();
        assert_eq!(get("tau_m").to_bits(), p.tau_m_ms.to_bits());
        assert_eq!(get("tau_syn_ex").to_bits(), p.tau_syn_ex_ms.to_bits());
        assert_eq!(get("V_th"), -55.1);
        assert_eq!(get("V_min"), -90.0);
        assert_eq!(t.len(), 10);
    }

    #[test]
    fn a_python_without_nest_is_named_with_the_way_out() {
        let err = nest_version(Path::new("/no/such/python"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("nest.python = /no/such/python"), "{err}");
        assert!(
            err.contains("tools/venv.sh nest") && err.contains("builtin"),
            "{err}"
        );
    }
}
