//! `aniso diff [FROM] [TO]`: which reported numbers, verdicts and figures differ between two
//! revisions (git revisions, the working tree, or numbers files given as paths).

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

use crate::config::Loaded;
use crate::review::diff::{compare, Diff, Tolerance};
use crate::review::numbers_file::{parse, NumberLine};

#[derive(clap::Args, Debug)]
pub struct DiffArgs {
    /// What to compare from: a git revision or a numbers file [default: HEAD].
    pub from: Option<String>,
    /// What to compare to: a git revision or a numbers file [default: the working tree].
    pub to: Option<String>,
    /// Count a value as changed only when |new − old| > RTOL·|old| (default: any change of the
    /// float64). Verdict changes always count.
    #[arg(long, value_name = "RTOL")]
    pub rtol: Option<f64>,
    /// Print one Markdown table (for a pull-request comment or a CI job summary).
    #[arg(long = "md")]
    pub markdown: bool,
    /// Exit with status 1 when something differs: `any` number or figure, or a `verdict`.
    #[arg(long, value_name = "CHANGE")]
    pub fail_on: Option<FailOn>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailOn {
    Any,
    Verdict,
}

/// One side of the comparison.
enum Side {
    WorkTree,
    Revision(String),
    File(PathBuf),
}

impl Side {
    fn name(&self) -> String {
        match self {
            Side::WorkTree => "working tree".into(),
            Side::Revision(r) => r.clone(),
            Side::File(p) => p.display().to_string(),
        }
    }
}

fn git(dir: &Path, args: &[&str]) -> Result<std::process::Output> {
    Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(args)
        .output()
        .context("aniso diff needs git to read revisions (is it installed and on PATH?)")
}

fn git_ok(dir: &Path, args: &[&str]) -> Result<String> {
    let out = git(dir, args)?;
    if !out.status.success() {
        bail!(
            "git {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&out.stdout).to_string())
}

/// A path as git names it at every revision: relative to the top of the work tree.
fn repo_path(top: &Path, path: &Path) -> Result<String> {
    let abs = std::fs::canonicalize(path.parent().unwrap_or(Path::new(".")))
        .unwrap_or_else(|_| path.parent().unwrap_or(Path::new(".")).to_path_buf())
        .join(path.file_name().unwrap_or_default());
    let rel = abs.strip_prefix(top).with_context(|| {
        format!(
            "{} is outside the git work tree {}",
            path.display(),
            top.display()
        )
    })?;
    Ok(rel.to_string_lossy().replace('\\', "/"))
}

fn side(spec: Option<&str>, default: Side, dir: &Path) -> Result<Side> {
    let Some(s) = spec else { return Ok(default) };
    let as_path = Path::new(s);
    if as_path.is_file() {
        return Ok(Side::File(as_path.to_path_buf()));
    }
    let out = git(
        dir,
        &[
            "rev-parse",
            "--verify",
            "--quiet",
            &format!("{s}^{{commit}}"),
        ],
    )?;
    if out.status.success() {
        Ok(Side::Revision(s.to_string()))
    } else {
        bail!(
            "`{s}` is neither a numbers file nor a git revision of the repository at {}",
            dir.display()
        )
    }
}

/// The numbers file of one side.
fn lines_of(side: &Side, numbers: &Path, top: Option<&Path>) -> Result<Vec<NumberLine>> {
    match side {
        Side::WorkTree => {
            let text = std::fs::read_to_string(numbers).with_context(|| {
                format!("cannot read {} (`aniso all` writes it)", numbers.display())
            })?;
            parse(&text, &numbers.display().to_string())
        }
        Side::File(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            parse(&text, &p.display().to_string())
        }
        Side::Revision(r) => {
            let top = top.context("internal: a revision without a work tree")?;
            let rel = repo_path(top, numbers)?;
            let out = git(top, &["show", &format!("{r}:{rel}")])?;
            if !out.status.success() {
                bail!(
                    "revision `{r}` has no {rel} ({}); it may predate the numbers file",
                    String::from_utf8_lossy(&out.stderr).trim()
                );
            }
            parse(&String::from_utf8_lossy(&out.stdout), &format!("{r}:{rel}"))
        }
    }
}

/// The figure files that differ between two sides that are both revisions or the work tree.
fn figures(from: &Side, to: &Side, figures_dir: &Path, top: &Path) -> Result<Option<Vec<String>>> {
    let rel = repo_path(top, figures_dir)?;
    let rel = if rel.is_empty() { ".".to_string() } else { rel };
    let mut args = vec!["diff", "--name-only"];
    let revs: Vec<String> = [from, to]
        .iter()
        .filter_map(|s| match s {
            Side::Revision(r) => Some(r.clone()),
            _ => None,
        })
        .collect();
    match (from, to) {
        (Side::File(_), _) | (_, Side::File(_)) => return Ok(None),
        (Side::WorkTree, Side::WorkTree) => return Ok(Some(Vec::new())),
        _ => {}
    }
    for r in &revs {
        args.push(r);
    }
    args.push("--");
    args.push(&rel);
    let mut files: Vec<String> = git_ok(top, &args)?.lines().map(String::from).collect();
    if matches!(from, Side::WorkTree) || matches!(to, Side::WorkTree) {
        let untracked = git_ok(
            top,
            &["ls-files", "--others", "--exclude-standard", "--", &rel],
        )?;
        files.extend(untracked.lines().map(String::from));
    }
    files.sort();
    files.dedup();
    Ok(Some(files))
}

/// Runs `aniso diff`; returns whether `--fail-on` is met (the caller exits with status 1).
pub fn run(loaded: &Loaded, args: &DiffArgs) -> Result<bool> {
    if let Some(r) = args.rtol {
        if !(r.is_finite() && r >= 0.0) {
            bail!("--rtol must be a finite number ≥ 0, got {r}");
        }
    }
    let dir = loaded.base_dir.clone();
    let from = side(args.from.as_deref(), Side::Revision("HEAD".into()), &dir)?;
    let to = side(args.to.as_deref(), Side::WorkTree, &dir)?;
    let needs_git = !matches!((&from, &to), (Side::File(_), Side::File(_)));
    let top = if needs_git {
        let t = git_ok(&dir, &["rev-parse", "--show-toplevel"])
            .with_context(|| format!("{} is not in a git work tree", dir.display()))?;
        Some(std::fs::canonicalize(t.trim()).unwrap_or_else(|_| PathBuf::from(t.trim())))
    } else {
        None
    };
    let numbers = loaded.resolve(&loaded.config.paths.numbers_path);
    let a = lines_of(&from, &numbers, top.as_deref())?;
    let b = lines_of(&to, &numbers, top.as_deref())?;
    let tol = args.rtol.map_or(Tolerance::Exact, Tolerance::Relative);
    let figs = match &top {
        Some(t) => figures(
            &from,
            &to,
            &loaded.resolve(&loaded.config.paths.figures_dir),
            t,
        )?,
        None => None,
    };
    let d = Diff {
        changes: compare(&a, &b, tol),
        figures: figs,
    };
    let (f, t) = (from.name(), to.name());
    if args.markdown {
        print!("{}", d.markdown(&f, &t));
    } else {
        print!("{}", d.text(&f, &t));
    }
    Ok(match args.fail_on {
        Some(FailOn::Any) => !d.is_empty(),
        Some(FailOn::Verdict) => d.verdicts_changed(),
        None => false,
    })
}
