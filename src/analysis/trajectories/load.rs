//! Reading a user's own target trajectories (`[readout] trajectories = [...]`).
//!
//! Formats, chosen by the file extension:
//! * `.txt`, `.dat` — the authors' format, read as `np.loadtxt(path)` would: whitespace-separated numbers,
//!   at least 3 columns, x y z (metres) in columns 0–2, further columns ignored but they must be numbers too.
//!   `#` starts a comment that runs to the end of the line (anywhere on the line); lines that are blank
//!   after removing the comment are skipped. Every row must have the same number of columns.
//! * `.csv` — comma-separated with a header line (the first non-blank line). Columns `x_m, y_m, z_m`
//!   (or `x, y, z`; names compared case-insensitively, surrounding spaces and double quotes removed) are
//!   required, `t_s` (or `t`) is optional, other columns are ignored and not parsed. Data cells are
//!   trimmed and may be double-quoted (no embedded commas). Blank lines are skipped; there are no comments.
//! * Parquet — read by the caller, which passes the columns to [`from_columns`].
//!
//! All three share one validation ([`from_columns`] is the common end): x, y, z finite in every row,
//! `t_s` (if present) finite, strictly increasing and consistent with the sampling rate, enough rows.
//!
//! Rows and time. Without `sample_rate_hz` (or with it equal to the bin rate) one row is one bin, as in the
//! authors' code, and the **last `n_samples` rows** are the target. With a different `sample_rate_hz`
//! the recording is resampled to the bin rate by linear interpolation on a grid anchored at the *last*
//! row: with `N` rows, row `j` at time `j / sample_rate_hz`, output sample `k = 0..n` is taken at
//! `t_k = (N − 1) / sample_rate_hz − (n − 1 − k) / bin_rate_hz`, i.e. the grid of bin-spaced times that
//! ends on the last recorded sample, of which the last `n` are kept. No extrapolation: the recording must
//! span at least `(n − 1) / bin_rate_hz` seconds. When `t_s` is given it is checked against the uniform
//! grid `t_s[0] + j / rate` (rate = `sample_rate_hz`, or the bin rate without it) to within half a
//! sample period, so a 200 Hz file read as 100 Hz by mistake is an error rather than a silently
//! stretched target. The returned trajectory has `t_s[k] = k / bin_rate_hz`.
//!
//! Errors name the file (or source), the 1-based line (for files; `row` for columns) and what was expected.

use std::path::Path;

use anyhow::{bail, Context};

use super::{Trajectory, BIN_RATE_HZ, N_SAMPLES};

/// How to turn a recording into a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadOptions {
    /// Samples of the target (the read-out's bins), taken from the end of the recording.
    pub n_samples: usize,
    /// The read-out's bin rate (100 Hz = one bin per 10 ms).
    pub bin_rate_hz: f64,
    /// Sampling rate of the recording; `None` = one row per bin (the authors' files).
    pub sample_rate_hz: Option<f64>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            n_samples: N_SAMPLES,
            bin_rate_hz: BIN_RATE_HZ,
            sample_rate_hz: None,
        }
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// Where row `i` of the parsed columns came from, for error messages.
enum RowOrigin<'a> {
    /// 1-based file line of each row.
    Lines(&'a [usize]),
    /// Plain 1-based row numbers (columns handed over by a caller, e.g. from Parquet).
    Rows,
}

impl RowOrigin<'_> {
    fn at(&self, row: usize) -> String {
        match self {
            RowOrigin::Lines(lines) => format!("line {}", lines[row]),
            RowOrigin::Rows => format!("row {}", row + 1),
        }
    }

    fn span(&self, n_rows: usize) -> String {
        match self {
            RowOrigin::Lines(lines) if n_rows > 0 => {
                format!(" (lines {}–{})", lines[0], lines[n_rows - 1])
            }
            _ => String::new(),
        }
    }
}

/// Reads a trajectory file, choosing the format by extension (see the module documentation).
/// The trajectory's name is the file stem.
pub fn load_trajectory(path: &Path, opts: &LoadOptions) -> anyhow::Result<Trajectory> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("trajectory")
        .to_string();
    let source = path.display().to_string();
    match ext.as_str() {
        "txt" | "dat" => {
            let text = read_text(path)?;
            let cols = parse_whitespace(&text, &source, opts)?;
            finish(&name, &source, cols.t_s, cols.xyz, RowOrigin::Lines(&cols.lines), opts)
        }
        "csv" => {
            let text = read_text(path)?;
            let cols = parse_csv(&text, &source)?;
            finish(&name, &source, cols.t_s, cols.xyz, RowOrigin::Lines(&cols.lines), opts)
        }
        "parquet" => {
            let (t, _) = crate::table::read_parquet(path)?;
            let pick = |names: [&str; 2]| -> anyhow::Result<Vec<f64>> {
                let name = names.iter().find(|n| t.has(n)).ok_or_else(|| {
                    anyhow::anyhow!("{source}: missing column `{}` (or `{}`)", names[0], names[1])
                })?;
                t.finite_f64s(name).map_err(|e| anyhow::anyhow!("{source}: {e}"))
            };
            let t_s = if t.has("t_s") { Some(t.finite_f64s("t_s").map_err(|e| anyhow::anyhow!("{source}: {e}"))?) } else { None };
            from_columns(&name, &source, t_s, pick(["x_m", "x"])?, pick(["y_m", "y"])?, pick(["z_m", "z"])?, opts)
        }
        _ => bail!(
            "{source}: unsupported trajectory file extension '.{ext}'; expected .txt or .dat (whitespace-separated \
             x y z, the authors' format), .csv (header with x_m,y_m,z_m) or .parquet"
        ),
    }
}

/// Builds a trajectory from columns already read by the caller (the Parquet reader), with the same
/// validation, resampling and last-`n_samples` selection as the file loaders. `source_description`
/// (e.g. the file path) prefixes error messages, which give 1-based row numbers.
pub fn from_columns(
    name: &str,
    source_description: &str,
    t_s: Option<Vec<f64>>,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    opts: &LoadOptions,
) -> anyhow::Result<Trajectory> {
    let n = x.len();
    for (axis, len) in [("y", y.len()), ("z", z.len())]
        .into_iter()
        .chain(t_s.as_ref().map(|t| ("t_s", t.len())))
    {
        if len != n {
            bail!("{source_description}: column {axis} has {len} rows but x has {n}; expected equal lengths");
        }
    }
    finish(
        name,
        source_description,
        t_s,
        [x, y, z],
        RowOrigin::Rows,
        opts,
    )
}

fn check_options(opts: &LoadOptions, source: &str) -> anyhow::Result<()> {
    if opts.n_samples == 0 {
        bail!("{source}: n_samples = 0; expected at least 1 sample");
    }
    if !(opts.bin_rate_hz.is_finite() && opts.bin_rate_hz > 0.0) {
        bail!(
            "{source}: bin_rate_hz = {}; expected a positive number",
            opts.bin_rate_hz
        );
    }
    if let Some(rate) = opts.sample_rate_hz {
        if !(rate.is_finite() && rate > 0.0) {
            bail!("{source}: sample_rate_hz = {rate}; expected a positive number");
        }
    }
    Ok(())
}

/// The shared end of all loaders: validate, resample if asked, keep the last `n_samples`.
fn finish(
    name: &str,
    source: &str,
    t_s: Option<Vec<f64>>,
    xyz: [Vec<f64>; 3],
    origin: RowOrigin<'_>,
    opts: &LoadOptions,
) -> anyhow::Result<Trajectory> {
    check_options(opts, source)?;
    let n_rows = xyz[0].len();
    for (d, column) in xyz.iter().enumerate() {
        if let Some(i) = column.iter().position(|v| !v.is_finite()) {
            bail!(
                "{source}: {}: {} = {}; expected a finite number (metres)",
                origin.at(i),
                AXES[d],
                column[i]
            );
        }
    }
    let rate_hz = opts.sample_rate_hz.unwrap_or(opts.bin_rate_hz);
    if let Some(t) = &t_s {
        check_time_column(t, rate_hz, source, &origin)?;
    }
    let n = opts.n_samples;
    let resample = opts.sample_rate_hz.is_some_and(|r| r != opts.bin_rate_hz);
    let xyz_m = if resample {
        // Input rows per output bin, and the position (in input rows) of the first kept output sample;
        // a tiny negative position is rounding, not a missing row.
        let ratio = rate_hz / opts.bin_rate_hz;
        let first_u = (n_rows as f64 - 1.0) - (n - 1) as f64 * ratio;
        if n_rows == 0 || first_u < -1e-9 {
            let need = ((n - 1) as f64 * ratio - 1e-9).ceil() as usize + 1;
            bail!(
                "{source}: {n_rows} data rows{} at {rate_hz} Hz; expected at least {need} rows to cover {n} samples \
                 at {} Hz (the last {} s of the recording)",
                origin.span(n_rows),
                opts.bin_rate_hz,
                (n - 1) as f64 / opts.bin_rate_hz
            );
        }
        let xyz_ref = &xyz;
        let axis = |d: usize| -> Vec<f64> {
            (0..n)
                .map(|k| {
                    let u = ((n_rows as f64 - 1.0) - (n - 1 - k) as f64 * ratio).max(0.0);
                    interpolate(&xyz_ref[d], u)
                })
                .collect()
        };
        [axis(0), axis(1), axis(2)]
    } else {
        if n_rows < n {
            bail!(
                "{source}: {n_rows} data rows{}; expected at least {n} rows (the last {n} rows are the target, \
                 one row per {} ms bin)",
                origin.span(n_rows),
                1000.0 / opts.bin_rate_hz
            );
        }
        let [x, y, z] = xyz;
        [
            x[n_rows - n..].to_vec(),
            y[n_rows - n..].to_vec(),
            z[n_rows - n..].to_vec(),
        ]
    };
    let t_out = (0..n).map(|k| k as f64 / opts.bin_rate_hz).collect();
    Ok(Trajectory {
        name: name.to_string(),
        t_s: t_out,
        xyz_m,
    })
}

/// Linear interpolation of `v` at fractional row `u ∈ [0, len − 1]`; integer `u` returns the row exactly.
fn interpolate(v: &[f64], u: f64) -> f64 {
    let j = (u.floor() as usize).min(v.len() - 1);
    let w = u - j as f64;
    if w == 0.0 || j + 1 >= v.len() {
        v[j]
    } else {
        v[j] + w * (v[j + 1] - v[j])
    }
}

fn check_time_column(
    t: &[f64],
    rate_hz: f64,
    source: &str,
    origin: &RowOrigin<'_>,
) -> anyhow::Result<()> {
    for (i, &ti) in t.iter().enumerate() {
        if !ti.is_finite() {
            bail!(
                "{source}: {}: t_s = {ti}; expected a finite time in seconds",
                origin.at(i)
            );
        }
        if i > 0 && ti <= t[i - 1] {
            bail!(
                "{source}: {}: t_s = {ti} s is not after the previous row's {} s; expected strictly increasing times",
                origin.at(i),
                t[i - 1]
            );
        }
        // Half a sample period: beyond it the row would belong to a different sample slot.
        let expected = t[0] + i as f64 / rate_hz;
        if (ti - expected).abs() > 0.5 / rate_hz {
            bail!(
                "{source}: {}: t_s = {ti} s, but a uniform {rate_hz} Hz grid from t_s = {} s puts this row at {expected} s; \
                 set sample_rate_hz to the recording's rate (rows are resampled to the bin rate)",
                origin.at(i),
                t[0]
            );
        }
    }
    Ok(())
}

/// Reads a file as UTF-8 text (a leading byte-order mark is dropped).
fn read_text(path: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(path)
        .with_context(|| format!("cannot read trajectory file {}", path.display()))?;
    match String::from_utf8(bytes) {
        Ok(text) => Ok(text
            .strip_prefix('\u{feff}')
            .map(str::to_string)
            .unwrap_or(text)),
        Err(e) => {
            let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            bail!(
                "{}: line {line}: not UTF-8 text; expected a text file of numbers",
                path.display()
            )
        }
    }
}

/// Parsed columns with the 1-based file line of each row.
struct FileColumns {
    t_s: Option<Vec<f64>>,
    xyz: [Vec<f64>; 3],
    lines: Vec<usize>,
}

/// A cell as it appeared, shortened for messages.
fn shown(cell: &str) -> String {
    if cell.chars().count() > 24 {
        format!("\"{}…\"", cell.chars().take(24).collect::<String>())
    } else {
        format!("\"{cell}\"")
    }
}

fn parse_number(
    cell: &str,
    source: &str,
    line: usize,
    col: usize,
    what: &str,
) -> anyhow::Result<f64> {
    cell.parse::<f64>().map_err(|_| {
        let found = if cell.is_empty() { "an empty cell".to_string() } else { shown(cell) };
        anyhow::anyhow!("{source}: line {line}, column {col} ({what}): {found} is not a number; expected a decimal number such as 0.405")
    })
}

/// The authors' whitespace-separated text, as `np.loadtxt` reads it.
fn parse_whitespace(text: &str, source: &str, opts: &LoadOptions) -> anyhow::Result<FileColumns> {
    let mut xyz: [Vec<f64>; 3] = Default::default();
    let mut lines = Vec::new();
    let mut n_cols: Option<(usize, usize)> = None; // (columns, line where that count was first seen)
    let mut n_lines = 0;
    for (idx, raw) in text.lines().enumerate() {
        let line = idx + 1;
        n_lines = line;
        let content = raw.split('#').next().unwrap_or("");
        let cells: Vec<&str> = content.split_whitespace().collect();
        if cells.is_empty() {
            continue;
        }
        match n_cols {
            None => {
                if cells.len() < 3 {
                    bail!(
                        "{source}: line {line}: {} column(s); expected at least 3 whitespace-separated numbers (x y z in metres)",
                        cells.len()
                    );
                }
                n_cols = Some((cells.len(), line));
            }
            Some((n, first_line)) if cells.len() != n => bail!(
                "{source}: line {line}: {} columns, but line {first_line} has {n}; expected the same number of \
                 columns on every row",
                cells.len()
            ),
            Some(_) => {}
        }
        for (c, cell) in cells.iter().enumerate() {
            let what = if c < 3 { AXES[c] } else { "extra column" };
            let v = parse_number(cell, source, line, c + 1, what).map_err(|e| {
                // np.loadtxt has no header either; the usual fix is to comment the header out.
                if lines.is_empty() {
                    anyhow::anyhow!("{e} (a header line must start with '#', which np.loadtxt reads as a comment)")
                } else {
                    e
                }
            })?;
            if c < 3 {
                xyz[c].push(v);
            }
        }
        lines.push(line);
    }
    if lines.is_empty() {
        bail!(
            "{source}: line {}: end of file before any data row (the file is empty or has only comments and blank \
             lines); expected at least {} rows of whitespace-separated numbers x y z",
            n_lines + 1,
            opts.n_samples
        );
    }
    Ok(FileColumns {
        t_s: None,
        xyz,
        lines,
    })
}

/// CSV with a header line.
fn parse_csv(text: &str, source: &str) -> anyhow::Result<FileColumns> {
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((header_line, header)) = rows.next() else {
        bail!(
            "{source}: line 1: end of file (the file is empty); expected a header line naming the columns \
             x_m,y_m,z_m (and optionally t_s)"
        );
    };
    let names: Vec<String> = header
        .split(',')
        .map(|c| c.trim().trim_matches('"').trim().to_ascii_lowercase())
        .collect();
    for (i, name) in names.iter().enumerate() {
        if !name.is_empty() && names[..i].contains(name) {
            bail!("{source}: line {header_line}: column \"{name}\" appears twice in the header; expected unique names");
        }
    }
    // Column index of a quantity that may be spelled two ways.
    let find = |long: &str, short: &str| -> anyhow::Result<Option<usize>> {
        let a = names.iter().position(|n| n == long);
        let b = names.iter().position(|n| n == short);
        match (a, b) {
            (Some(_), Some(_)) => bail!(
                "{source}: line {header_line}: both \"{long}\" and \"{short}\" columns; expected only one of them"
            ),
            (a, b) => Ok(a.or(b)),
        }
    };
    let t_col = find("t_s", "t")?;
    let mut xyz_cols = [0usize; 3];
    let mut missing = Vec::new();
    for (d, axis) in AXES.iter().enumerate() {
        match find(&format!("{axis}_m"), axis)? {
            Some(c) => xyz_cols[d] = c,
            None => missing.push(format!("{axis}_m")),
        }
    }
    if !missing.is_empty() {
        bail!(
            "{source}: line {header_line}: missing column(s) {} in header [{}]; expected columns x_m,y_m,z_m \
             (or x,y,z), optionally t_s",
            missing.join(", "),
            names.join(", ")
        );
    }
    let mut xyz: [Vec<f64>; 3] = Default::default();
    let mut t_s = t_col.map(|_| Vec::new());
    let mut lines = Vec::new();
    for (line, raw) in rows {
        let cells: Vec<&str> = raw
            .split(',')
            .map(|c| c.trim().trim_matches('"').trim())
            .collect();
        if cells.len() != names.len() {
            bail!(
                "{source}: line {line}: {} cells, but the header (line {header_line}) has {} columns; expected one \
                 cell per column",
                cells.len(),
                names.len()
            );
        }
        for d in 0..3 {
            let c = xyz_cols[d];
            xyz[d].push(parse_number(cells[c], source, line, c + 1, &names[c])?);
        }
        if let (Some(c), Some(t)) = (t_col, t_s.as_mut()) {
            t.push(parse_number(cells[c], source, line, c + 1, &names[c])?);
        }
        lines.push(line);
    }
    Ok(FileColumns { t_s, xyz, lines })
}

#[cfg(test)]
#[path = "load_tests.rs"]
mod tests;
