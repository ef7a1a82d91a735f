//! Stage `trajectories`: the configured target files, or the synthetic stand-ins for the
//! movement length (`readout.trajectories = "synthetic"`), as one table.
//!
//! The files are outside the cache, so the config slice carries each file's blake3: editing a
//! trajectory file invalidates the stage (and every read-out) just like editing a parameter. The
//! synthetic stand-ins are a function of the compiled-in knot table (its blake3 is in the slice),
//! the number of bins and, for a continued movement, `readout.trajectories_extend` and its seed.
//!
//! `targets.parquet`: `trajectory: u32` (index in `readout.trajectories`), `name: str` (file stem),
//! `sample: u32` (0..n_bins), `t_s: f64`, `x_m`, `y_m`, `z_m: f64`.

use anyhow::{Context, Result};
use serde_json::json;

use super::kind;
use crate::analysis::trajectories::synth::VIA_POINTS_TOML;
use crate::analysis::trajectories::{load_configured, Trajectory};
use crate::config::{Loaded, TrajectoryExtension};
use crate::pipeline::manifest::hash_file;
use crate::pipeline::{Ctx, Stage, StageId, VariantName};
use crate::table::{Column, Table};

pub struct TrajectoriesStage {
    pub variant: VariantName,
}

impl Stage for TrajectoriesStage {
    fn id(&self) -> StageId {
        StageId::new(kind::TRAJECTORIES).in_variant(self.variant)
    }
    fn version(&self) -> u32 {
        1
    }
    fn inputs(&self) -> Vec<StageId> {
        vec![]
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let r = &cfg.config.readout;
        let Some(paths) = r.trajectories.files() else {
            let mut synthetic = json!({
                "via_points_blake3": blake3::hash(VIA_POINTS_TOML.as_bytes()).to_hex().to_string(),
            });
            // Only a continued movement names its extension and seed: the stretched stand-ins
            // keep the keys they had before the key existed.
            if r.trajectories_extend == TrajectoryExtension::Continue {
                synthetic["extend"] = json!(r.trajectories_extend.as_str());
                synthetic["seed"] = json!(cfg.config.seeds.trajectories_continue);
            }
            return Ok(
                json!({ "synthetic": synthetic, "n_bins": r.n_bins, "bin_steps": r.bin_steps }),
            );
        };
        let files = paths
            .iter()
            .map(|p| {
                let (hash, _) = hash_file(&cfg.resolve(p)).with_context(|| {
                    format!("trajectory file `{p}` (key `readout.trajectories`)")
                })?;
                Ok(json!({ "path": p, "blake3": hash }))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(
            json!({ "files": files, "n_bins": r.n_bins, "bin_steps": r.bin_steps, "sample_rate_hz": r.sample_rate_hz }),
        )
    }
    fn preflight(&self, cfg: &Loaded) -> Result<()> {
        load_configured(cfg).map(|_| ())
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let trajs = load_configured(ctx.cfg)?;
        ctx.write("targets.parquet", &targets_table(&trajs))?;
        ctx.note("trajectories", trajs.len());
        Ok(())
    }
}

pub fn targets_table(trajs: &[Trajectory]) -> Table {
    let mut t = (
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        [Vec::new(), Vec::new(), Vec::new()],
    );
    for (k, traj) in trajs.iter().enumerate() {
        for i in 0..traj.len() {
            t.0.push(k as u32);
            t.1.push(traj.name.clone());
            t.2.push(i as u32);
            t.3.push(traj.t_s[i]);
            for d in 0..3 {
                t.4[d].push(traj.xyz_m[d][i]);
            }
        }
    }
    let [x, y, z] = t.4;
    Table::new()
        .with("trajectory", Column::U32(t.0))
        .with("name", Column::Str(t.1))
        .with("sample", Column::U32(t.2))
        .with("t_s", Column::F64(t.3))
        .with("x_m", Column::F64(x))
        .with("y_m", Column::F64(y))
        .with("z_m", Column::F64(z))
}

/// `targets[k][d][i]` from the table (what the read-out stage consumes).
pub fn targets_from_table(t: &Table) -> Result<Vec<[Vec<f64>; 3]>> {
    let k = t.u32s("trajectory")?;
    let (x, y, z) = (t.f64s("x_m")?, t.f64s("y_m")?, t.f64s("z_m")?);
    let n = k.iter().max().map_or(0, |&m| m as usize + 1);
    let mut out: Vec<[Vec<f64>; 3]> = (0..n)
        .map(|_| [Vec::new(), Vec::new(), Vec::new()])
        .collect();
    for (row, &traj) in k.iter().enumerate() {
        out[traj as usize][0].push(x[row]);
        out[traj as usize][1].push(y[row]);
        out[traj as usize][2].push(z[row]);
    }
    Ok(out)
}
