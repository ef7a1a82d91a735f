//! The command line: `aniso all | run | status | clean | sweep | simulate | …`.
//!
//! * [`sweep`] — `aniso sweep NAME`: locally, one shard, or as a Slurm job array
//! * [`outputs`] — NUMBERS.csv and SWEEPS.md, assembled from the current artifacts
//! * [`diff`] — `aniso diff`: the numbers and figures two revisions disagree on
//! * [`simulate`] — `aniso simulate`: either simulator on a network the user brings as Parquet
//! * [`trajectories`] — `aniso trajectories`: the synthetic stand-ins as files, and the figure of
//!   a longer movement's targets
//!
//! The CLI builds the stage graph of the config ([`crate::stages::graph::build`]) and hands it to
//! the engine ([`Pipeline`]).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

pub mod diff;
pub mod outputs;
pub mod simulate;
pub mod sweep;
pub mod trajectories;

use crate::config;
use crate::pipeline::runner::{closing_line, Pipeline};
use crate::stages::graph;
use crate::text::fit;

#[derive(Parser, Debug)]
#[command(
    name = "aniso",
    version,
    about = "Rebuilds the figures and statistics of the Loihi trajectory paper (Michaelis, Lehr & Tetzlaff 2020) without the chip."
)]
pub struct Cli {
    /// The pipeline configuration.
    #[arg(long, global = true, default_value = "pipeline.toml")]
    pub config: PathBuf,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, global = true)]
    pub jobs: Option<usize>,
    /// Print only warnings and errors.
    #[arg(short, long, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Build every stage (the whole paper).
    All,
    /// Build the named stages and what they depend on, e.g. `run connectivity[random] spikes`.
    Run {
        #[arg(required = true)]
        stages: Vec<String>,
    },
    /// Show every stage as fresh, stale or missing, and why (the base run and the ensemble; a
    /// sweep's instances with `--sweep NAME`, every instance with `--all`).
    Status {
        /// The instances of this sweep (its chains and `sweep[NAME]`).
        #[arg(long, value_name = "NAME")]
        sweep: Option<String>,
        /// Every instance the config defines (base run, ensemble, all sweeps).
        #[arg(long, conflicts_with = "sweep")]
        all: bool,
        /// Also list each fresh artifact's files, rows and notes.
        #[arg(long, short)]
        verbose: bool,
        /// Where the last run's time went, per stage (from its log and manifests).
        #[arg(long)]
        times: bool,
    },
    /// Run a parameter sweep (`[sweeps.NAME]`): locally, one shard of it, or as a Slurm job array.
    Sweep(sweep::SweepArgs),
    /// Delete the cache (`--stale`: only artifacts the current config no longer uses).
    Clean {
        #[arg(long)]
        stale: bool,
    },
    /// Which reported numbers, verdicts and figures differ between two revisions (default: HEAD
    /// and the working tree) or two numbers files; `--md` for a pull request (docs/reviewing.md).
    Diff(diff::DiffArgs),
    /// Simulate a user-supplied network with the Loihi or the NEST backend (see docs/cli.md).
    Simulate(simulate::SimulateArgs),
    /// Compute every statistics case of a cases file (schema of tests/vectors/stats/cases.json)
    /// and write the results JSON; unknown kinds are reported and skipped.
    StatsCases {
        cases: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Target trajectories: `synth` writes the seven synthetic stand-ins, `plot` draws a longer
    /// movement's targets stretched and continued.
    Trajectories {
        #[command(subcommand)]
        action: TrajectoriesCommand,
    },
}

/// `--extend` of `aniso trajectories synth`.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum ExtendArg {
    Stretch,
    Continue,
}

#[derive(Subcommand, Debug)]
pub enum TrajectoriesCommand {
    /// Regenerate the seven synthetic trajectories (minimum-jerk segments through via-points).
    Synth {
        /// Output directory.
        #[arg(long, default_value = "data/trajectories")]
        out: PathBuf,
        /// Movement length (default: the table's 2 s, the committed files).
        #[arg(long)]
        seconds: Option<f64>,
        /// Beyond 2 s: `stretch` the same via-points over the movement (slower), or `continue`
        /// with more via-points at the 2-s targets' pace (`readout.trajectories_extend`).
        #[arg(long, value_enum, default_value = "stretch")]
        extend: ExtendArg,
        /// Seed of the via-points `continue` draws (pipeline.toml's `seeds.trajectories_continue`).
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Draw the seven targets of a longer movement, stretched and continued, side by side.
    Plot {
        /// Movement length.
        #[arg(long, default_value_t = 8.0)]
        seconds: f64,
        /// Seed of the via-points `continue` draws (pipeline.toml's `seeds.trajectories_continue`).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The PNG to write (an SVG beside it).
        #[arg(long, default_value = "figures/targets_continued.png")]
        out: PathBuf,
    },
}

pub fn main_with(cli: Cli) -> Result<()> {
    if let Some(n) = cli.jobs {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global()
            .context("cannot configure the thread pool")?;
    }
    if let Command::StatsCases { cases, out } = &cli.command {
        return stats_cases(cases, out, cli.quiet);
    }
    if let Command::Simulate(args) = &cli.command {
        return simulate::run(args);
    }
    if let Command::Trajectories {
        action:
            TrajectoriesCommand::Synth {
                out,
                seconds,
                extend,
                seed,
            },
    } = &cli.command
    {
        let extend = match extend {
            ExtendArg::Stretch => config::TrajectoryExtension::Stretch,
            ExtendArg::Continue => config::TrajectoryExtension::Continue,
        };
        for p in crate::analysis::trajectories::write_synthetic_csvs(out, *seconds, extend, *seed)?
        {
            if !cli.quiet {
                println!("wrote {}", p.display());
            }
        }
        return Ok(());
    }
    if let Command::Trajectories {
        action: TrajectoriesCommand::Plot { seconds, seed, out },
    } = &cli.command
    {
        trajectories::plot_extended_targets(*seconds, *seed, out)?;
        if !cli.quiet {
            println!("wrote {}", out.display());
        }
        return Ok(());
    }
    crate::network::in_degree::install();
    let loaded = config::load(&cli.config)?;
    // The sweep a command runs or shows reports its own problems; the others are named once.
    let own_sweep = match &cli.command {
        Command::Sweep(args) => Some(args.name.as_str()),
        Command::Status { sweep, .. } => sweep.as_deref(),
        _ => None,
    };
    if !cli.quiet {
        for name in loaded.skipped_sweeps(own_sweep) {
            eprintln!("warning: sweep `{name}` is left out: its points do not fit this config");
            eprintln!("         (`aniso sweep {name}` says why)");
        }
    }
    match cli.command {
        Command::All => {
            let p = Pipeline::new(&loaded, graph::build(&loaded)?, cli.quiet);
            let all = p.all_ids();
            p.progress.line(&closing_line(&p.run(&all)?));
            outputs::write_numbers_file(&p, &loaded)?;
            outputs::write_findings_md(&p, &loaded)?;
        }
        Command::Run { stages } => {
            let p = Pipeline::new(&loaded, graph::build(&loaded)?, cli.quiet);
            let ids = p.select(&stages)?;
            p.progress.line(&closing_line(&p.run(&ids)?));
        }
        Command::Status {
            sweep,
            all,
            verbose,
            times,
        } => {
            let p = Pipeline::new(&loaded, graph::build(&loaded)?, cli.quiet);
            if times {
                for line in p.times()? {
                    println!("{line}");
                }
                return Ok(());
            }
            let ids = match (&sweep, all) {
                (Some(name), _) => sweep_plan(&p, &loaded, name)?.0,
                (None, true) => p.every_id(),
                (None, false) => p.all_ids(),
            };
            for l in p.status(&ids)? {
                println!(
                    "{:<44} {:<8} {}",
                    fit(&l.id.to_string(), 44),
                    l.state,
                    l.why.join("; ")
                );
                if let (true, Some(m)) = (verbose, &l.manifest) {
                    for d in crate::pipeline::runner::detail_lines(m) {
                        println!("{d}");
                    }
                }
            }
        }
        Command::Sweep(args) => sweep::run(&loaded, &args, cli.jobs, cli.quiet)?,
        Command::Diff(args) => {
            if diff::run(&loaded, &args)? {
                std::process::exit(1);
            }
        }
        Command::Clean { stale } => {
            let p = Pipeline::new(&loaded, graph::build(&loaded)?, cli.quiet);
            let removed = p.clean(stale)?;
            if !cli.quiet {
                println!(
                    "removed {removed} cached artifact(s) from {}",
                    loaded.cache_dir().display()
                );
            }
        }
        Command::Trajectories { .. } | Command::Simulate(_) | Command::StatsCases { .. } => {
            unreachable!("handled above")
        }
    }
    Ok(())
}

/// Every instance of a sweep (its chains and its stage), and the sweep stage's id.
fn sweep_plan(
    p: &Pipeline,
    loaded: &config::Loaded,
    name: &str,
) -> Result<(Vec<crate::pipeline::StageId>, crate::pipeline::StageId)> {
    loaded.sweep(name)?;
    let plan = p
        .graph
        .sweep(name)
        .expect("every defined sweep is in the graph");
    let mut ids: Vec<_> = plan.units.iter().flat_map(|u| u.targets.clone()).collect();
    ids.push(plan.stage);
    Ok((ids, plan.stage))
}

fn stats_cases(cases: &std::path::Path, out: &std::path::Path, quiet: bool) -> Result<()> {
    let text = std::fs::read_to_string(cases)
        .with_context(|| format!("cannot read {}", cases.display()))?;
    let doc: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not valid JSON", cases.display()))?;
    let report =
        crate::stats::cases::run_cases(&doc).with_context(|| format!("{}", cases.display()))?;
    for s in &report.skipped {
        eprintln!("skipped case {} (kind `{}`): {}", s.id, s.kind, s.reason);
    }
    crate::pipeline::cache::write_atomic(out, serde_json::to_string_pretty(&report)?.as_bytes())?;
    if !quiet {
        println!(
            "{} results, {} skipped → {}",
            report.results.len(),
            report.skipped.len(),
            out.display()
        );
    }
    Ok(())
}
