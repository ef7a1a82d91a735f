//! Target trajectories of the read-out (docs/model.md §9, §6.1): seven 3-D robot-arm paths, each 200 samples
//! at 100 Hz, one sample per 10 ms bin, stacked into the (7, 3, 200) target array.
//!
//! The authors' Kuka recordings are not public, so [`synth`] builds deterministic minimum-jerk stand-ins
//! from the knot table `data/trajectories/via_points.toml`; [`load`] reads a user's own recordings (the
//! authors' whitespace text, CSV with a header, and a column hook for the Parquet reader).

pub mod load;
pub mod synth;

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

pub use load::{from_columns, load_trajectory, LoadOptions};
pub use synth::{
    synthesize_all, synthesize_continued, synthesize_extended, synthesize_stretched,
    write_synthetic_csvs,
};

/// Samples per trajectory = bins of the read-out (docs/model.md §6.1).
pub const N_SAMPLES: usize = 200;
/// Bin rate of the read-out: one bin = 10 simulation steps of 1 ms = 10 ms.
pub const BIN_RATE_HZ: f64 = 100.0;
/// The paper's seven tasks in the index order of the authors' notebook (docs/model.md §9).
pub const TRAJECTORY_NAMES: [&str; 7] = [
    "hide",
    "move_up",
    "put_on_top",
    "unhide",
    "move_down",
    "pick_and_place",
    "take_down",
];
/// Header of the trajectory CSV files.
pub const CSV_HEADER: &str = "t_s,x_m,y_m,z_m";

/// One target trajectory: `t_s[i]` is the time of sample `i` (seconds), `xyz_m[d][i]` its x, y or z
/// coordinate (metres). All four vectors have the same length.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub name: String,
    pub t_s: Vec<f64>,
    pub xyz_m: [Vec<f64>; 3],
}

impl Trajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    fn check_lengths(&self) -> anyhow::Result<()> {
        let n = self.t_s.len();
        for (d, axis) in ["x", "y", "z"].iter().enumerate() {
            if self.xyz_m[d].len() != n {
                bail!(
                    "trajectory '{}': {} has {} samples but t_s has {}; all columns must have the same length",
                    self.name,
                    axis,
                    self.xyz_m[d].len(),
                    n
                );
            }
        }
        Ok(())
    }
}

/// Writes `traj` as CSV (`t_s,x_m,y_m,z_m`, one row per sample). Numbers are written with `{}`, which for
/// `f64` is the shortest text that parses back to the same bits, so the file round-trips exactly. The file
/// is written to `<path>.tmp` and then renamed over `path`, so a reader never sees a half-written file.
pub fn write_csv(traj: &Trajectory, path: &Path) -> anyhow::Result<()> {
    traj.check_lengths()?;
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create directory {}", parent.display()))?;
    }
    let tmp = tmp_path(path);
    let write = || -> anyhow::Result<()> {
        let file = std::fs::File::create(&tmp)?;
        let mut out = std::io::BufWriter::new(file);
        writeln!(out, "{CSV_HEADER}")?;
        for i in 0..traj.len() {
            writeln!(
                out,
                "{},{},{},{}",
                traj.t_s[i], traj.xyz_m[0][i], traj.xyz_m[1][i], traj.xyz_m[2][i]
            )?;
        }
        let file = out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        Ok(())
    };
    write().with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))?;
    Ok(())
}

/// `<path>.tmp` (the extension is appended, not replaced, so `a.csv` and `a.txt` never share a temp file).
fn tmp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

/// The read-out target array, shape (trajectories, 3, samples): `out[k][d][i]` = coordinate `d` of
/// sample `i` of trajectory `k`. Errors unless all trajectories have the same, non-zero length.
pub fn targets_matrix(trajs: &[Trajectory]) -> anyhow::Result<Vec<[Vec<f64>; 3]>> {
    let Some(first) = trajs.first() else {
        bail!("no trajectories given; expected at least one target trajectory");
    };
    let n = first.len();
    for traj in trajs {
        traj.check_lengths()?;
        if traj.len() != n || n == 0 {
            bail!(
                "trajectory '{}' has {} samples but '{}' has {}; all targets must have the same non-zero length",
                traj.name,
                traj.len(),
                first.name,
                n
            );
        }
    }
    Ok(trajs.iter().map(|t| t.xyz_m.clone()).collect())
}

/// One read-out bin stands for `bin_steps` Loihi steps of 1 ms (the robot's 10 ms samples).
pub fn bin_rate_hz(cfg: &crate::config::Loaded) -> f64 {
    1000.0 / cfg.config.readout.bin_steps as f64
}

pub fn load_options(cfg: &crate::config::Loaded) -> LoadOptions {
    LoadOptions {
        n_samples: cfg.config.readout.n_bins as usize,
        bin_rate_hz: bin_rate_hz(cfg),
        sample_rate_hz: Some(cfg.config.readout.sample_rate_hz),
    }
}

/// Every file of `readout.trajectories`, resolved against the config's directory, or the
/// synthetic stand-ins extended to the movement's bins as `readout.trajectories_extend` says.
pub fn load_configured(cfg: &crate::config::Loaded) -> anyhow::Result<Vec<Trajectory>> {
    let r = &cfg.config.readout;
    let Some(paths) = r.trajectories.files() else {
        return Ok(synthesize_extended(
            r.n_bins as usize,
            bin_rate_hz(cfg),
            r.trajectories_extend,
            cfg.config.seeds.trajectories_continue,
        ));
    };
    let opts = load_options(cfg);
    paths
        .iter()
        .map(|p| {
            load_trajectory(&cfg.resolve(p), &opts).with_context(|| {
                format!(
                    "trajectory file `{p}` (key `readout.trajectories`; protocol.movement_s = {} s needs {} samples of {} ms)",
                    cfg.config.protocol.movement_s, r.n_bins, r.bin_steps
                )
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(name: &str, n: usize) -> Trajectory {
        let t_s: Vec<f64> = (0..n).map(|i| i as f64 / BIN_RATE_HZ).collect();
        let f = |c: f64| t_s.iter().map(|t| c + t * t).collect::<Vec<_>>();
        Trajectory {
            name: name.into(),
            xyz_m: [f(0.1), f(-0.2), f(0.3)],
            t_s,
        }
    }

    #[test]
    fn targets_matrix_has_shape_and_order() {
        let trajs = vec![small("a", 5), small("b", 5)];
        let m = targets_matrix(&trajs).unwrap();
        assert_eq!(m.len(), 2);
        for (row, traj) in m.iter().zip(&trajs) {
            assert_eq!(row, &traj.xyz_m);
        }
    }

    #[test]
    fn targets_matrix_rejects_mixed_lengths_and_empty_input() {
        let err = targets_matrix(&[small("a", 5), small("b", 4)])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("'b' has 4 samples") && err.contains("'a' has 5"),
            "{err}"
        );
        assert!(targets_matrix(&[]).is_err());
        let mut ragged = small("r", 5);
        ragged.xyz_m[2].pop();
        assert!(targets_matrix(&[ragged])
            .unwrap_err()
            .to_string()
            .contains("z has 4 samples"));
    }

    #[test]
    fn write_csv_replaces_atomically_and_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("t.csv");
        write_csv(&small("t", 3), &path).unwrap();
        write_csv(&small("t", 4), &path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.lines().next(), Some(CSV_HEADER));
        assert_eq!(text.lines().count(), 5);
        assert!(!tmp_path(&path).exists());
    }
}
