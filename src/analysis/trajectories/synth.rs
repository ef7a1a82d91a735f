//! Synthetic stand-ins for the paper's seven Kuka trajectories (the recordings are not public, docs/model.md §9).
//!
//! Each coordinate (x, y, z separately) is a chain of minimum-jerk segments between *knots*
//! `(step, value_m)`, where `step` is a sample index (one step = 1 / `sample_rate_hz` = 10 ms). Between
//! knots `(a, p0)` and `(b, p1)`, with `τ = (i − a) / (b − a)`,
//!
//! ```text
//! p(i) = p0 + (p1 − p0) · s(τ),   s(τ) = 10τ³ − 15τ⁴ + 6τ⁵   (Flash & Hogan 1985)
//! ```
//!
//! so every segment starts and ends at rest (zero velocity and acceleration). Before the first knot and
//! after the last one the coordinate is held. A knot may lie outside 0..n_samples: like the authors' files,
//! of which only the *last* 200 rows are used, a stand-in may begin in the middle of a movement.
//!
//! Why per-axis knots rather than 3-D via-points: a minimum-jerk segment between two 3-D points is a
//! straight line, so 3-D via-points give a polyline with a stop at every corner. Letting each axis have its
//! own knot times gives curved paths (an arch is x moving once while z goes up and down) and still uses
//! nothing but rest-to-rest minimum-jerk segments.
//!
//! The knots are data, in `data/trajectories/via_points.toml`, compiled in with `include_str!` so the
//! generator needs no file at run time and cannot drift from the table; they were fitted to the paper's
//! pictures (data/trajectories/README.md says how). The table also records each picture's axis limits,
//! which the tests check.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use serde::Deserialize;

use super::{write_csv, Trajectory};
use crate::config::TrajectoryExtension;

/// The built-in knot table (`data/trajectories/via_points.toml`).
pub const VIA_POINTS_TOML: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/trajectories/via_points.toml"
));
const VIA_POINTS_SOURCE: &str = "data/trajectories/via_points.toml";

/// The whole knot table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViaPointTable {
    pub n_samples: usize,
    pub sample_rate_hz: f64,
    #[serde(rename = "trajectory")]
    pub trajectories: Vec<TrajectorySpec>,
}

/// One trajectory of the table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Position in the paper's index order (0 = hide … 6 = take_down); must equal the table position.
    pub index: usize,
    pub name: String,
    /// Axis limits of the paper's picture of this trajectory (metres); every sample must lie inside.
    pub plot_range_m: AxisRanges,
    /// Knots `[step, value_m]` of each axis, steps strictly increasing.
    pub x: Vec<Knot>,
    pub y: Vec<Knot>,
    pub z: Vec<Knot>,
}

/// `[lo, hi]` per axis, metres.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisRanges {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub z: [f64; 2],
}

impl AxisRanges {
    pub fn axis(&self, d: usize) -> [f64; 2] {
        [self.x, self.y, self.z][d]
    }
}

/// A knot: the coordinate is `value_m` at sample `step` and at rest there.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(from = "(i64, f64)")]
pub struct Knot {
    pub step: i64,
    pub value_m: f64,
}

impl From<(i64, f64)> for Knot {
    fn from((step, value_m): (i64, f64)) -> Self {
        Knot { step, value_m }
    }
}

impl TrajectorySpec {
    /// The knots of axis `d` (0 = x, 1 = y, 2 = z).
    pub fn knots(&self, d: usize) -> &[Knot] {
        [&self.x, &self.y, &self.z][d]
    }
}

/// Minimum-jerk blend `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` on `τ ∈ [0, 1]`: s(0) = 0, s(1) = 1 exactly, and
/// s', s'' vanish at both ends.
pub fn min_jerk_blend(tau: f64) -> f64 {
    tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
}

/// Position of one axis at a (possibly fractional) `step`. Integer steps at knots return the knot value
/// exactly: the first half of a segment is computed from its start and the second half from its end
/// (using `1 − s(τ) = s(1 − τ)`), so both ends and constant segments are free of rounding.
pub fn axis_position_m(knots: &[Knot], step: f64) -> f64 {
    let (first, last) = match (knots.first(), knots.last()) {
        (Some(f), Some(l)) => (f, l),
        _ => return f64::NAN, // unreachable for validated tables: every axis has a knot
    };
    if step <= first.step as f64 {
        return first.value_m;
    }
    if step >= last.step as f64 {
        return last.value_m;
    }
    // The segment [a, b] containing `step` (knots are few, a linear scan is clearest).
    let k = knots
        .windows(2)
        .position(|w| step <= w[1].step as f64)
        .unwrap_or(knots.len() - 2);
    let (a, b) = (knots[k], knots[k + 1]);
    let tau = (step - a.step as f64) / (b.step - a.step) as f64;
    if tau < 0.5 {
        a.value_m + (b.value_m - a.value_m) * min_jerk_blend(tau)
    } else {
        b.value_m + (a.value_m - b.value_m) * min_jerk_blend(1.0 - tau)
    }
}

/// Parses and validates a knot table; `source` names it in error messages.
pub fn parse_via_points(text: &str, source: &str) -> anyhow::Result<ViaPointTable> {
    let table: ViaPointTable =
        toml::from_str(text).with_context(|| format!("{source}: not a valid via-point table"))?;
    if table.n_samples < 2 {
        bail!(
            "{source}: n_samples = {}; expected at least 2",
            table.n_samples
        );
    }
    if !(table.sample_rate_hz.is_finite() && table.sample_rate_hz > 0.0) {
        bail!(
            "{source}: sample_rate_hz = {}; expected a positive number",
            table.sample_rate_hz
        );
    }
    let mut names = HashSet::new();
    for (k, spec) in table.trajectories.iter().enumerate() {
        let what = format!("{source}: trajectory {k} ('{}')", spec.name);
        if spec.index != k {
            bail!(
                "{what}: index = {}; expected {k} (the table lists trajectories in index order)",
                spec.index
            );
        }
        let name_ok = !spec.name.is_empty()
            && spec
                .name
                .bytes()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == b'_');
        if !name_ok {
            bail!("{what}: name must be non-empty lowercase letters, digits and '_' (it becomes a file name)");
        }
        if !names.insert(spec.name.as_str()) {
            bail!("{what}: duplicate name");
        }
        for (d, axis) in ["x", "y", "z"].iter().enumerate() {
            let [lo, hi] = spec.plot_range_m.axis(d);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                bail!("{what}: plot_range_m.{axis} = [{lo}, {hi}]; expected finite lo < hi");
            }
            let knots = spec.knots(d);
            if knots.is_empty() {
                bail!("{what}: axis {axis} has no knots; expected at least one [step, value_m]");
            }
            for (j, knot) in knots.iter().enumerate() {
                if !knot.value_m.is_finite() {
                    bail!(
                        "{what}: knot {j} of {axis} has value {}; expected a finite number",
                        knot.value_m
                    );
                }
                if j > 0 && knot.step <= knots[j - 1].step {
                    bail!(
                        "{what}: knot {j} of {axis} is at step {} after step {}; expected strictly increasing steps",
                        knot.step,
                        knots[j - 1].step
                    );
                }
            }
        }
    }
    Ok(table)
}

/// The built-in table.
pub fn builtin_via_points() -> anyhow::Result<ViaPointTable> {
    parse_via_points(VIA_POINTS_TOML, VIA_POINTS_SOURCE)
}

/// Samples one trajectory at steps `0..n_samples`, `t_s = i / sample_rate_hz`.
pub fn synthesize(spec: &TrajectorySpec, n_samples: usize, sample_rate_hz: f64) -> Trajectory {
    let knots = [0, 1, 2].map(|d| spec.knots(d));
    sample_knots(&spec.name, knots, n_samples, sample_rate_hz, 1.0)
}

/// A trajectory named `name` sampled from each axis's knots: sample i at `t_s = i / rate_hz`
/// and table step `i · step_per_sample` (1.0 gives exactly the integer step i).
fn sample_knots(
    name: &str,
    knots: [&[Knot]; 3],
    n_samples: usize,
    rate_hz: f64,
    step_per_sample: f64,
) -> Trajectory {
    let t_s = (0..n_samples).map(|i| i as f64 / rate_hz).collect();
    let axis = |d: usize| {
        (0..n_samples)
            .map(|i| axis_position_m(knots[d], i as f64 * step_per_sample))
            .collect()
    };
    Trajectory {
        name: name.to_string(),
        t_s,
        xyz_m: [axis(0), axis(1), axis(2)],
    }
}

/// All trajectories of a validated table, in index order.
pub fn synthesize_table(table: &ViaPointTable) -> Vec<Trajectory> {
    table
        .trajectories
        .iter()
        .map(|s| synthesize(s, table.n_samples, table.sample_rate_hz))
        .collect()
}

/// The seven stand-ins (hide, move_up, put_on_top, unhide, move_down, pick_and_place, take_down),
/// 200 samples at 100 Hz each, from the built-in table.
pub fn synthesize_all() -> Vec<Trajectory> {
    // The built-in table is compiled in and checked by `builtin_table_is_valid`, so failing here is a
    // build defect, not bad user input.
    let table = builtin_via_points().expect("built-in via-point table is invalid");
    synthesize_table(&table)
}

/// The seven stand-ins as movements of `n_samples` samples at `rate_hz`: the same knots, their
/// times stretched from the table's 2 s to `n_samples / rate_hz` (a 4-s movement passes the same
/// via-points as the 2-s one, at half the speed). With the table's own length and rate this is
/// exactly [`synthesize_all`].
pub fn synthesize_stretched(n_samples: usize, rate_hz: f64) -> Vec<Trajectory> {
    let table = builtin_via_points().expect("built-in via-point table is invalid");
    let stretch = (n_samples as f64 / rate_hz) / (table.n_samples as f64 / table.sample_rate_hz);
    // Knot steps are samples of the table's rate; sample i here sits at table step
    // i · (table rate / rate) / stretch (exactly i for the table's own length and rate).
    let per_sample = (table.sample_rate_hz / rate_hz) / stretch;
    table
        .trajectories
        .iter()
        .map(|spec| {
            let knots = [0, 1, 2].map(|d| spec.knots(d));
            sample_knots(&spec.name, knots, n_samples, rate_hz, per_sample)
        })
        .collect()
}

/// The seven stand-ins as movements of `n_samples` samples at `rate_hz` *of the same
/// complexity*: the table's 2 s unchanged, then each axis goes on through more knots at the
/// table's own pace (`readout.trajectories_extend = "continue"`), so that a longer movement has
/// more via-points at the 2-s targets' density and speed, not the same via-points slower.
///
/// How the knots are drawn, per trajectory and axis, from `rng::stream(seed,
/// "trajectories/continue", 3 · index + axis)`: the axis's segments in the table (consecutive
/// knots: duration in steps, distance in metres) are its repertoire. From its last knot (or from
/// the table's last sample, where the axis rests there), each new segment is one of them drawn
/// uniformly, with the same duration and distance, so the same speed; its direction is drawn up
/// or down with equal odds, except where that would leave the picture's box (`plot_range_m`),
/// which reflects it (and, where both directions would, it goes towards the box's centre and
/// stops at its edge). An axis with one knot stays where it is. Up to the table's length this is
/// exactly [`synthesize_all`] (at the table's rate), whatever the seed.
pub fn synthesize_continued(n_samples: usize, rate_hz: f64, seed: u64) -> Vec<Trajectory> {
    let table = builtin_via_points().expect("built-in via-point table is invalid");
    // Sample i sits at table step i · (table rate / rate), as in [`synthesize_stretched`] with no
    // stretch.
    let per_sample = table.sample_rate_hz / rate_hz;
    let end_step = (n_samples.max(1) - 1) as f64 * per_sample;
    let table_last = table.n_samples as i64 - 1;
    table
        .trajectories
        .iter()
        .map(|spec| {
            let knots = [0, 1, 2].map(|d| {
                let mut rng = crate::rng::stream(
                    seed,
                    "trajectories/continue",
                    3 * spec.index as u64 + d as u64,
                );
                let box_m = spec.plot_range_m.axis(d);
                continued_knots(spec.knots(d), box_m, table_last, end_step, &mut rng)
            });
            let knots = [0, 1, 2].map(|d| knots[d].as_slice());
            sample_knots(&spec.name, knots, n_samples, rate_hz, per_sample)
        })
        .collect()
}

/// One axis's knots followed by drawn segments until `end_step` is reached (see
/// [`synthesize_continued`]).
pub fn continued_knots(
    knots: &[Knot],
    box_m: [f64; 2],
    table_last_step: i64,
    end_step: f64,
    rng: &mut rand::rngs::ChaCha8Rng,
) -> Vec<Knot> {
    use rand::RngExt;
    let segments: Vec<(i64, f64)> = knots
        .windows(2)
        .map(|w| (w[1].step - w[0].step, (w[1].value_m - w[0].value_m).abs()))
        .collect();
    let mut out = knots.to_vec();
    let Some(&last) = knots.last() else {
        return out;
    };
    if segments.is_empty() {
        return out;
    }
    // An axis at rest before the table's end starts its next segment at the end, so that the
    // table's samples are untouched.
    let (mut step, mut value) = (last.step.max(table_last_step), last.value_m);
    if step > last.step {
        out.push(Knot {
            step,
            value_m: value,
        });
    }
    let [lo, hi] = box_m;
    while (step as f64) < end_step {
        let (duration, distance) = segments[rng.random_range(0..segments.len())];
        let up_fits = value + distance <= hi;
        let down_fits = value - distance >= lo;
        let up = match (up_fits, down_fits) {
            (true, true) => rng.random_bool(0.5),
            (true, false) => true,
            (false, true) => false,
            (false, false) => value < 0.5 * (lo + hi),
        };
        value = if up {
            (value + distance).min(hi.max(value))
        } else {
            (value - distance).max(lo.min(value))
        };
        step += duration;
        out.push(Knot {
            step,
            value_m: value,
        });
    }
    out
}

/// The built-in table's sampling rate and length (100 Hz, 200 samples: 2 s).
pub fn builtin_rate_and_samples() -> (f64, usize) {
    let table = builtin_via_points().expect("built-in via-point table is invalid");
    (table.sample_rate_hz, table.n_samples)
}

/// The samples of a movement of `seconds` at the built-in table's rate, and the rate: the
/// `--seconds` of `aniso trajectories`, which must be a whole number of samples in (0, 100] s.
pub fn movement_samples(seconds: f64) -> anyhow::Result<(usize, f64)> {
    let (rate, _) = builtin_rate_and_samples();
    let n = seconds * rate;
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 100.0)
        || (n - n.round()).abs() > 1e-9 * n
    {
        bail!("--seconds {seconds}: expected a duration in (0, 100] s that is a whole number of {rate}-Hz samples");
    }
    Ok((n.round() as usize, rate))
}

/// File name of trajectory `index`: `<index>_<name>.csv`.
pub fn csv_file_name(index: usize, name: &str) -> String {
    format!("{index}_{name}.csv")
}

/// The stand-ins as movements of `n_samples` at `rate_hz`, stretched or continued.
pub fn synthesize_extended(
    n_samples: usize,
    rate_hz: f64,
    extend: TrajectoryExtension,
    seed: u64,
) -> Vec<Trajectory> {
    match extend {
        TrajectoryExtension::Stretch => synthesize_stretched(n_samples, rate_hz),
        TrajectoryExtension::Continue => synthesize_continued(n_samples, rate_hz, seed),
    }
}

/// Writes the seven stand-ins, as movements of `seconds` (`None`: the table's 2 s) reached as
/// `extend` says (with `seed` for `continue`), to `dir/<index>_<name>.csv` (the `aniso
/// trajectories synth` action) and returns the paths written.
pub fn write_synthetic_csvs(
    dir: &Path,
    seconds: Option<f64>,
    extend: TrajectoryExtension,
    seed: u64,
) -> anyhow::Result<Vec<PathBuf>> {
    let trajs = match seconds {
        None => synthesize_all(),
        Some(s) => {
            let (n, rate) = movement_samples(s)?;
            synthesize_extended(n, rate, extend, seed)
        }
    };
    let mut paths = Vec::new();
    for (index, traj) in trajs.iter().enumerate() {
        let path = dir.join(csv_file_name(index, &traj.name));
        write_csv(traj, &path)?;
        paths.push(path);
    }
    Ok(paths)
}

#[cfg(test)]
#[path = "synth_tests.rs"]
mod tests;
