//! The command line: `aniso all | run | status | clean | …`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

use crate::config;
use crate::pipeline::runner::Pipeline;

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
    /// Show every stage as fresh, stale or missing, and why.
    Status,
    /// Delete the cache (`--stale`: only artifacts the current config no longer uses).
    Clean {
        #[arg(long)]
        stale: bool,
    },
    /// Simulate a user-supplied network with the Loihi or the NEST backend (see docs/cli.md).
    Simulate(crate::sim::simulate_cli::SimulateArgs),
    /// Compute every statistics case of a cases file (schema of tests/vectors/stats/cases.json)
    /// and write the results JSON; unknown kinds are reported and skipped.
    StatsCases {
        cases: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Target trajectories: `synth` writes the seven synthetic stand-ins.
    Trajectories {
        #[command(subcommand)]
        action: TrajectoriesCommand,
    },
}

#[derive(Subcommand, Debug)]
pub enum TrajectoriesCommand {
    /// Regenerate the seven synthetic trajectories (minimum-jerk segments through via-points).
    Synth {
        /// Output directory.
        #[arg(long, default_value = "data/trajectories")]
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
        return crate::sim::simulate_cli::run(args);
    }
    if let Command::Trajectories {
        action: TrajectoriesCommand::Synth { out },
    } = &cli.command
    {
        for p in crate::analysis::trajectories::write_synthetic_csvs(out)? {
            if !cli.quiet {
                println!("wrote {}", p.display());
            }
        }
        return Ok(());
    }
    let loaded = config::load(&cli.config)?;
    match cli.command {
        Command::All => {
            let p = Pipeline::new(&loaded, cli.quiet)?;
            let all = p.stage_ids();
            finish(&p, p.run(&all)?);
        }
        Command::Run { stages } => {
            let p = Pipeline::new(&loaded, cli.quiet)?;
            let ids = p.select(&stages)?;
            finish(&p, p.run(&ids)?);
        }
        Command::Status => {
            let p = Pipeline::new(&loaded, cli.quiet)?;
            for (id, state, why) in p.status()? {
                println!("{:<38} {:<8} {}", id.to_string(), state, why.join("; "));
            }
        }
        Command::Clean { stale } => {
            let p = Pipeline::new(&loaded, cli.quiet)?;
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

fn finish(p: &Pipeline, reports: Vec<crate::pipeline::runner::StageReport>) {
    use crate::pipeline::runner::Outcome;
    let computed = reports
        .iter()
        .filter(|r| r.outcome == Outcome::Computed)
        .count();
    let msg = if computed == 0 {
        format!("all {} stages cached, nothing to do", reports.len())
    } else {
        format!("{computed} of {} stages computed", reports.len())
    };
    p.progress.line(&msg);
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
