//! `aniso sweep NAME --slurm`: the sweep as a Slurm job array plus a collect job.
//!
//! The cluster is a launcher, not a second code path: each array task runs
//! `aniso --config PATH sweep NAME --shard $SLURM_ARRAY_TASK_ID/N` against the same `data/` on a
//! shared filesystem, and the collect job, chained with `--dependency=afterok`, runs
//! `aniso sweep NAME`, which finds every chain cached and writes the summaries. The scripts are
//! written for the user to read and edit; `--submit` also hands them to `sbatch`.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

use super::cache::write_atomic;

/// What shapes the job array.
#[derive(Clone, Debug)]
pub struct SlurmOptions {
    pub shards: usize,
    /// At most this many array tasks at once (`--array=…%M`); `None`: no throttle.
    pub max_running: Option<usize>,
    pub cpus_per_task: usize,
    /// Extra `#SBATCH` options (partition, account, time, qos …), verbatim.
    pub sbatch_args: Vec<String>,
}

/// The two scripts of a sweep.
pub struct Scripts {
    pub array: PathBuf,
    pub collect: PathBuf,
}

fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Writes `sweep_NAME.sbatch` and `sweep_NAME.collect.sbatch` into `dir`.
pub fn write_scripts(
    dir: &Path,
    sweep: &str,
    config: &Path,
    log_dir: &Path,
    opts: &SlurmOptions,
) -> Result<Scripts> {
    if opts.shards == 0 {
        bail!("--shards must be at least 1");
    }
    let exe = std::env::current_exe().context("cannot find the aniso executable")?;
    let config = std::path::absolute(config)
        .with_context(|| format!("cannot resolve {}", config.display()))?;
    let log_dir = std::path::absolute(log_dir)?;
    std::fs::create_dir_all(&log_dir)
        .with_context(|| format!("cannot create {}", log_dir.display()))?;
    let (exe_q, cfg_q) = (
        quote(&exe.display().to_string()),
        quote(&config.display().to_string()),
    );
    let array_file = dir.join(format!("sweep_{sweep}.sbatch"));
    let collect_file = dir.join(format!("sweep_{sweep}.collect.sbatch"));
    let throttle = opts
        .max_running
        .map(|m| format!("%{m}"))
        .unwrap_or_default();
    let extra: String = opts
        .sbatch_args
        .iter()
        .map(|a| format!("#SBATCH {a}\n"))
        .collect();
    let n = opts.shards;
    let array = format!(
        r#"#!/bin/bash
# `aniso sweep {sweep}` as a Slurm job array: array task I computes shard I of {n} of the
# sweep's chains into the shared cache of {cfg}.
# Written by `aniso sweep {sweep} --slurm`; edit freely. Submit it with the collect job:
#   array=$(sbatch --parsable {af})
#   sbatch --dependency=afterok:${{array%%;*}} {cf}
# A failed or cancelled task is resubmitted alone and recomputes only what it lacks:
#   sbatch --array=3 {af}
#SBATCH --job-name=aniso-{sweep}
#SBATCH --array=0-{last}{throttle}
#SBATCH --cpus-per-task={cpus}
#SBATCH --output={logs}/{sweep}_%A_%a.out
{extra}set -euo pipefail
exec {exe_q} --config {cfg_q} sweep {sweep} --shard "$SLURM_ARRAY_TASK_ID/{n}" --jobs "${{SLURM_CPUS_PER_TASK:-1}}"
"#,
        cfg = config.display(),
        af = array_file.display(),
        cf = collect_file.display(),
        last = n - 1,
        cpus = opts.cpus_per_task,
        logs = log_dir.display(),
    );
    let collect = format!(
        r#"#!/bin/bash
# Collects `aniso sweep {sweep}` after its job array: every chain is cached by then, so this
# writes sweep.parquet, sweep_summary.parquet, the figure and SWEEPS.md.
# Written by `aniso sweep {sweep} --slurm`; submit with --dependency=afterok:<array job id>.
#SBATCH --job-name=aniso-{sweep}-collect
#SBATCH --cpus-per-task={cpus}
#SBATCH --output={logs}/{sweep}_collect_%j.out
{extra}set -euo pipefail
exec {exe_q} --config {cfg_q} sweep {sweep} --jobs "${{SLURM_CPUS_PER_TASK:-1}}"
"#,
        cpus = opts.cpus_per_task,
        logs = log_dir.display(),
    );
    write_atomic(&array_file, array.as_bytes())?;
    write_atomic(&collect_file, collect.as_bytes())?;
    Ok(Scripts {
        array: array_file,
        collect: collect_file,
    })
}

/// `sbatch --parsable [args] script` → the job id.
fn sbatch(args: &[String], script: &Path) -> Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .context("cannot run `sbatch` (is Slurm's client installed and on PATH?)")?;
    if !out.status.success() {
        bail!(
            "sbatch {} failed: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!(
            "sbatch printed no job id for {}: `{}`",
            script.display(),
            text.trim()
        );
    }
    Ok(id)
}

/// Submits the array, then the collect job after it. Returns (array id, collect id).
pub fn submit(scripts: &Scripts) -> Result<(String, String)> {
    let array = sbatch(&[], &scripts.array)?;
    let collect = sbatch(&[format!("--dependency=afterok:{array}")], &scripts.collect)?;
    Ok((array, collect))
}

#[cfg(test)]
mod tests {
    #[test]
    fn quotes_survive_the_shell() {
        assert_eq!(super::quote("/a b/it's"), r"'/a b/it'\''s'");
    }
}
