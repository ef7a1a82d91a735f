//! Shared set-up for the integration tests: a private copy of `pipeline.toml` in a temporary
//! directory (so each test has its own cache), a way to run the `aniso` binary on it, and cold runs
//! of the paper shared by the tests of one process ([`paper_run`]).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

pub struct Workspace {
    pub dir: tempfile::TempDir,
}

pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn vectors_dir() -> PathBuf {
    repo_root().join("tests/vectors")
}

impl Workspace {
    /// A copy of the repository's `pipeline.toml`, edited by `edit` (pairs of exact line prefix →
    /// replacement line), with the inputs under `data/` linked in.
    ///
    /// The seed ensemble is switched off (`ensemble.seeds = 0`) so that tests of other parts do not
    /// pay for it; `tests/testsuite/ensemble.rs` turns it on.
    pub fn new(edit: &[(&str, &str)]) -> Workspace {
        Workspace::with_ensemble(0, edit)
    }

    /// [`Workspace::new`] without the shipped size, duration, pooling and locations sweeps: every
    /// sweep point is validated on load, and some of theirs do not fit a base config at another
    /// size (a pool window of 5 at side 30).
    pub fn without_shipped_sweeps(edit: &[(&str, &str)]) -> Workspace {
        let ws = Workspace::new(edit);
        let text = std::fs::read_to_string(ws.config()).unwrap();
        let i = text.find(SIZE_SWEEPS).expect("the shipped sweeps' marker");
        ws.write_config(&text[..i]);
        ws
    }

    pub fn with_ensemble(seeds: u32, edit: &[(&str, &str)]) -> Workspace {
        Workspace::with_ensemble_in(tempfile::tempdir().expect("temp dir"), seeds, edit)
    }

    fn with_ensemble_in(dir: tempfile::TempDir, seeds: u32, edit: &[(&str, &str)]) -> Workspace {
        let text =
            std::fs::read_to_string(repo_root().join("pipeline.toml")).expect("pipeline.toml");
        let ws = Workspace { dir };
        let seeds_line = format!("seeds = {seeds}");
        let text = edit_config(&text, &[("seeds = ", &seeds_line)]);
        ws.write_config(&edit_config(&text, edit));
        // The inputs under data/ (trajectories, the paper's values), but not the cache.
        std::fs::create_dir_all(ws.path().join("data")).unwrap();
        for entry in std::fs::read_dir(repo_root().join("data"))
            .unwrap()
            .flatten()
        {
            if entry.file_name() != "cache" {
                std::os::unix::fs::symlink(
                    entry.path(),
                    ws.path().join("data").join(entry.file_name()),
                )
                .unwrap();
            }
        }
        ws
    }

    /// A workspace with 30 × 30 E / 15 × 15 I networks (a quarter of the paper's, connection
    /// probabilities × 4 so that every neuron keeps the paper's number of inputs) and the small
    /// sweep `tiny` (shift 0 and 1 × 2 seeds × both networks): cheap enough to run a sweep many
    /// times in a test, with every stage of the real pipeline.
    pub fn small(edit: &[(&str, &str)]) -> Workspace {
        Workspace::small_in(tempfile::tempdir().expect("temp dir"), edit)
    }

    /// [`Workspace::small`] in a given (temporary) directory, e.g. one under the target dir for
    /// a workspace that lives as long as the test binary.
    pub fn small_in(dir: tempfile::TempDir, edit: &[(&str, &str)]) -> Workspace {
        let mut all: Vec<(&str, &str)> = vec![
            ("exc_side = 60", "exc_side = 30"),
            ("inh_side = 30", "inh_side = 15"),
            ("exc_side = 60", "exc_side = 30"),
            ("inh_side = 30", "inh_side = 15"),
            ("p_conn = 0.05", "p_conn = 0.2"),
            ("p_conn = 0.035", "p_conn = 0.14"),
            ("patch_row = 24", "patch_row = 12"),
            ("patch_col = 44", "patch_col = 20"),
        ];
        all.extend_from_slice(edit);
        let ws = Workspace::with_ensemble_in(dir, 0, &all);
        let text = std::fs::read_to_string(ws.config()).unwrap();
        // The size and duration sweeps scale the network the config states; from a 30 × 30 one
        // with four times the paper's p, their largest points have no valid weights, and every
        // sweep point is validated on load. A small workspace does not need them.
        let text = match text.find(SIZE_SWEEPS) {
            Some(i) => text[..i].to_string(),
            None => text,
        };
        ws.write_config(&format!("{text}{TINY_SWEEP}"));
        ws
    }

    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    pub fn config(&self) -> PathBuf {
        self.path().join("pipeline.toml")
    }

    pub fn write_config(&self, text: &str) {
        std::fs::write(self.config(), text).unwrap();
    }

    pub fn edit(&self, edit: &[(&str, &str)]) {
        let text = std::fs::read_to_string(self.config()).unwrap();
        self.write_config(&edit_config(&text, edit));
    }

    pub fn aniso(&self, args: &[&str]) -> Output {
        self.aniso_env(args, &[])
    }

    pub fn aniso_env(&self, args: &[&str], env: &[(&str, &str)]) -> Output {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_aniso"));
        cmd.arg("--config")
            .arg(self.config())
            .args(args)
            .current_dir(self.path());
        for (k, v) in env {
            cmd.env(k, v);
        }
        cmd.output().expect("run aniso")
    }

    pub fn cache(&self) -> PathBuf {
        self.path().join("data/cache")
    }

    /// The current artifact directory of a base-config stage (`.latest/` names its key).
    pub fn artifact_dir(&self, stage_dir: &str) -> PathBuf {
        let latest = self
            .cache()
            .join(".latest")
            .join(stage_dir)
            .join("base.json");
        let text = std::fs::read_to_string(&latest)
            .unwrap_or_else(|_| panic!("{} missing", latest.display()));
        let m: serde_json::Value = serde_json::from_str(&text).unwrap();
        self.cache()
            .join(stage_dir)
            .join(m["key"].as_str().unwrap())
    }

    /// A Parquet file of a stage's current artifact.
    pub fn artifact(&self, stage_dir: &str, file: &str) -> aniso::table::Table {
        aniso::table::read_parquet(&self.artifact_dir(stage_dir).join(file))
            .unwrap()
            .0
    }
}

/// Where `pipeline.toml`'s size and duration sweeps begin (a small workspace leaves them out).
pub const SIZE_SWEEPS: &str = "# Network size and movement length";

/// The sweep of [`Workspace::small`].
pub const TINY_SWEEP: &str = r#"
[sweeps.tiny]
seeds = 2
networks = ["anisotropic", "random"]
stages = ["stability", "readout"]

[sweeps.tiny.axes]
"network.anisotropic.shift_grid_units" = [0, 1]
"#;

/// Replaces each line starting with one of the prefixes by its replacement; panics if a prefix
/// matches no line (a test that edits nothing would test nothing).
pub fn edit_config(text: &str, edit: &[(&str, &str)]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for (prefix, repl) in edit {
        let i = lines
            .iter()
            .position(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no config line starts with {prefix:?}"));
        lines[i] = repl.to_string();
    }
    lines.join("\n") + "\n"
}

/// Runs `aniso args` and fails the test with its output unless it succeeds.
pub fn run_ok(ws: &Workspace, args: &[&str]) -> Output {
    let out = ws.aniso(args);
    assert!(
        out.status.success(),
        "aniso {args:?} failed:\n{}\n{}",
        stdout(&out),
        stderr(&out)
    );
    out
}

/// The instance names of the `computed in` lines of a run's output (names may contain spaces:
/// `readout[random, seed 1003]`; a shared artifact's line ends the name with ` (+k)`).
pub fn computed(out: &Output) -> Vec<String> {
    computed_in(&stdout(out))
}

/// [`computed`] of any text (a Slurm task's log).
pub fn computed_in(log: &str) -> Vec<String> {
    log.lines()
        .filter(|l| l.contains(" computed in "))
        .map(|l| l.split(" computed in ").next().unwrap().trim().to_string())
        .collect()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Every file under `dir`, relative path → bytes.
pub fn all_files(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    fn walk(base: &Path, d: &Path, out: &mut std::collections::BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                out.insert(
                    p.strip_prefix(base).unwrap().display().to_string(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    walk(dir, dir, &mut out);
    out
}

/// A cold run of the paper's configuration (`ensemble.seeds = 0`, as [`Workspace::new`]) made
/// once per test process and shared by every test that reads one: a test gets a copy of it
/// ([`ColdRun::copy`]), never the run itself, so no test sees what another one changed.
pub struct ColdRun {
    ws: Workspace,
    /// What the cold `aniso all` printed.
    pub out: Output,
}

/// The paper's run with two worker threads (`--jobs 2`, the default on a 2-core machine).
pub fn paper_run() -> &'static ColdRun {
    static RUN: OnceLock<ColdRun> = OnceLock::new();
    RUN.get_or_init(|| ColdRun::make("jobs-2", &["--jobs", "2", "all"]))
}

/// The paper's run with one worker thread, for the tests that compare the two bit for bit.
pub fn paper_run_one_thread() -> &'static ColdRun {
    static RUN: OnceLock<ColdRun> = OnceLock::new();
    RUN.get_or_init(|| ColdRun::make("jobs-1", &["--jobs", "1", "all"]))
}

impl ColdRun {
    fn make(name: &str, args: &[&str]) -> ColdRun {
        let ws = Workspace::with_ensemble_in(
            tempfile::Builder::new()
                .prefix(&format!("{name}-"))
                .tempdir_in(shared_runs_dir())
                .expect("shared run dir"),
            0,
            &[],
        );
        let out = run_ok(&ws, args);
        ColdRun { ws, out }
    }

    /// A private copy of the run (its config, inputs, cache and outputs), for one test to read
    /// and change.
    pub fn copy(&self) -> Workspace {
        let ws = Workspace {
            dir: tempfile::tempdir().expect("temp dir"),
        };
        copy_tree(self.ws.path(), ws.path());
        ws
    }
}

/// Where a workspace that lives as long as the test process goes (statics are never dropped):
/// `$CARGO_TARGET_TMPDIR/shared-runs/<pid>`; the first call removes those of ended processes.
pub fn shared_runs_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("shared-runs");
        std::fs::create_dir_all(&root).unwrap();
        for entry in std::fs::read_dir(&root).unwrap().flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            let ended = !Path::new("/proc").join(&name).exists();
            if ended && name.parse::<u32>().is_ok() {
                std::fs::remove_dir_all(entry.path()).ok();
            }
        }
        let dir = root.join(std::process::id().to_string());
        std::fs::create_dir_all(&dir).unwrap();
        dir
    })
    .clone()
}

/// Copies the tree `from` into the directory `to`, keeping symbolic links as links (the
/// workspace's inputs link to the repository's `data/`).
fn copy_tree(from: &Path, to: &Path) {
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        let kind = entry.file_type().unwrap();
        if kind.is_symlink() {
            std::os::unix::fs::symlink(std::fs::read_link(&src).unwrap(), &dst).unwrap();
        } else if kind.is_dir() {
            std::fs::create_dir_all(&dst).unwrap();
            copy_tree(&src, &dst);
        } else {
            std::fs::copy(&src, &dst).unwrap();
        }
    }
}
