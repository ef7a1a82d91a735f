//! `aniso sweep NAME`: a sweep run locally, one shard of it, or written (and submitted) as a Slurm
//! job array; afterwards SWEEPS.md holds a section for every sweep whose artifact is current.

use anyhow::Result;

use super::outputs::{write_findings_md, write_numbers_file, write_sweeps_md};
use crate::config::Loaded;
use crate::pipeline::runner::{closing_line, Outcome, Pipeline};
use crate::pipeline::shard::Shard;
use crate::pipeline::slurm::{self, SlurmOptions};
use crate::stages::graph;

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The sweep's name, as in `[sweeps.NAME]`.
    pub name: String,
    /// Compute only shard I of N of the sweep's chains (0-based; what a Slurm array task runs).
    /// Without it, every chain and then the sweep's summaries, figure and SWEEPS.md section.
    #[arg(long, value_name = "I/N", conflicts_with = "slurm")]
    pub shard: Option<String>,
    /// Write `sweep_NAME.sbatch` (a job array, one task per shard) and
    /// `sweep_NAME.collect.sbatch` (runs after it) next to the config, instead of running.
    #[arg(long)]
    pub slurm: bool,
    /// With `--slurm`: also submit both scripts with `sbatch` and print the job ids.
    #[arg(long, requires = "slurm")]
    pub submit: bool,
    /// With `--slurm`: array tasks (shards).
    #[arg(long, default_value_t = 8, requires = "slurm")]
    pub shards: usize,
    /// With `--slurm`: at most this many array tasks at once (`--array=0-(N-1)%M`).
    #[arg(long, value_name = "M", requires = "slurm")]
    pub max_running: Option<usize>,
    /// With `--slurm`: CPUs per array task (its `--jobs`); default: `--jobs`, else 2.
    #[arg(long, requires = "slurm")]
    pub cpus_per_task: Option<usize>,
    /// With `--slurm`: an extra `#SBATCH` option, e.g. `--sbatch-arg=--partition=short`
    /// (repeatable: partition, account, time, qos …).
    #[arg(
        long = "sbatch-arg",
        value_name = "ARG",
        allow_hyphen_values = true,
        requires = "slurm"
    )]
    pub sbatch_args: Vec<String>,
}

pub fn run(loaded: &Loaded, args: &SweepArgs, jobs: Option<usize>, quiet: bool) -> Result<()> {
    loaded.sweep(&args.name)?;
    let p = Pipeline::new(loaded, graph::build(loaded)?, quiet);
    let plan = p
        .graph
        .sweep(&args.name)
        .expect("every defined sweep is in the graph");
    if args.slurm {
        return write_slurm(loaded, args, jobs, plan.units.len(), quiet);
    }
    if let Some(spec) = &args.shard {
        let shard = Shard::parse(spec)?;
        let range = shard.range(plan.units.len());
        let targets: Vec<_> = plan.units[range.clone()]
            .iter()
            .flat_map(|u| u.targets.clone())
            .collect();
        if targets.is_empty() {
            p.progress.line(&format!(
                "shard {spec}: no chains (the sweep has {} (seed, point) units)",
                plan.units.len()
            ));
            return Ok(());
        }
        let reports = p.run(&targets)?;
        let computed = reports
            .iter()
            .filter(|r| r.outcome == Outcome::Computed)
            .count();
        p.progress.line(&format!(
            "shard {spec}: units {}..{} of {}, {computed} of {} stages computed",
            range.start,
            range.end,
            plan.units.len(),
            reports.len()
        ));
        return Ok(());
    }
    let stage = plan.stage;
    let reports = p.run(&[stage])?;
    p.progress.line(&closing_line(&reports));
    write_sweeps_md(&p, loaded)?;
    write_findings_md(&p, loaded)?;
    write_numbers_file(&p, loaded)?;
    Ok(())
}

fn write_slurm(
    loaded: &Loaded,
    args: &SweepArgs,
    jobs: Option<usize>,
    units: usize,
    quiet: bool,
) -> Result<()> {
    let opts = SlurmOptions {
        shards: args.shards,
        max_running: args.max_running,
        cpus_per_task: args.cpus_per_task.or(jobs).unwrap_or(2).max(1),
        sbatch_args: args.sbatch_args.clone(),
    };
    if args.shards > units && !quiet {
        eprintln!(
            "note: {} shards for {units} (seed, point) units: {} array tasks will have nothing to do",
            args.shards,
            args.shards - units
        );
    }
    let scripts = slurm::write_scripts(
        &loaded.base_dir,
        &args.name,
        &loaded.path,
        &loaded.data_dir().join("slurm"),
        &opts,
    )?;
    let say = |s: String| {
        if !quiet {
            println!("{s}");
        }
    };
    say(format!("wrote {}", scripts.array.display()));
    say(format!("wrote {}", scripts.collect.display()));
    if args.submit {
        let (array, collect) = slurm::submit(&scripts)?;
        // Always printed: a script driving aniso needs the ids.
        println!(
            "submitted array job {array} ({} tasks) and collect job {collect} (afterok:{array})",
            args.shards
        );
    } else {
        say(format!(
            "submit with:\n  array=$(sbatch --parsable {})\n  sbatch --dependency=afterok:${{array%%;*}} {}\nor run `aniso sweep {} --slurm --submit`",
            scripts.array.display(),
            scripts.collect.display(),
            args.name
        ));
    }
    Ok(())
}
