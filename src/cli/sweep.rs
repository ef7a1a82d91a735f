//! `aniso sweep NAME`: a sweep run locally, one shard of it, or written (and submitted) as a Slurm
//! job array; afterwards SWEEPS.md holds a section for every sweep whose artifact is current.

use anyhow::{Context, Result};

use crate::analysis::sweep::sweeps_markdown;
use crate::cli::{finish, SweepArgs};
use crate::config::Loaded;
use crate::pipeline::cache::write_atomic;
use crate::pipeline::plan::Plan;
use crate::pipeline::runner::{Outcome, Pipeline};
use crate::pipeline::shard::Shard;
use crate::pipeline::slurm::{self, SlurmOptions};

pub fn run(loaded: &Loaded, args: &SweepArgs, jobs: Option<usize>, quiet: bool) -> Result<()> {
    loaded.sweep(&args.name)?;
    let p = Pipeline::new(loaded, quiet)?;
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
    finish(&p, &reports);
    write_sweeps_md(&p, loaded)?;
    Ok(())
}

/// SWEEPS.md from every defined sweep whose current artifact exists (keys need no computing).
pub fn write_sweeps_md(p: &Pipeline, loaded: &Loaded) -> Result<()> {
    let mut sections = Vec::new();
    for s in &p.graph.sweeps {
        let plan = Plan::new(&p.graph, &[s.stage])?;
        let dir = p.artifact_dir(&plan, &s.stage);
        let section = std::fs::read_to_string(dir.join("section.md")).ok();
        sections.push((s.name.clone(), section));
    }
    let path = loaded.resolve(&loaded.config.paths.sweeps_path);
    write_atomic(&path, sweeps_markdown(&sections).as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    p.progress.line(&format!("wrote {}", path.display()));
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
