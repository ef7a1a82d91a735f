//! The reference software of the cross-checks (NEST 3.10, brian2-loihi 0.5.2, scipy/statsmodels):
//! where its Python is, and running the drivers in `tools/crosscheck/`.
//!
//! A Python is `$ANISO_<NAME>_PYTHON` if set, else the virtual environment `tools/venv.sh <name>`
//! creates (`$ANISO_VENV_DIR` or the repository root). It counts only if it imports its packages.
//! Without one a cross-check is skipped with a message, except with `CI=true`, where it fails: CI must
//! never pass without having compared.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

pub struct Reference {
    /// What it is, for messages.
    pub what: &'static str,
    /// `tools/venv.sh` argument.
    pub venv_name: &'static str,
    pub env: &'static str,
    pub venv_dir: &'static str,
    pub imports: &'static str,
}

pub const NEST: Reference = Reference {
    what: "NEST 3.10",
    venv_name: "nest",
    env: "ANISO_NEST_PYTHON",
    venv_dir: ".venv-nest",
    imports: "import nest, numpy, pyarrow",
};

pub const BRIAN2LOIHI: Reference = Reference {
    what: "brian2-loihi 0.5.2",
    venv_name: "loihi",
    env: "ANISO_LOIHI_PYTHON",
    venv_dir: ".venv-brian2loihi",
    imports: "import brian2, brian2_loihi, numpy, pyarrow",
};

pub const STATS: Reference = Reference {
    what: "scipy/statsmodels",
    venv_name: "stats",
    env: "ANISO_STATS_PYTHON",
    venv_dir: ".venv-stats",
    imports: "import scipy, statsmodels, numpy, pyarrow",
};

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn script(name: &str) -> PathBuf {
    repo_root().join("tools/crosscheck").join(name)
}

fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

impl Reference {
    fn candidate(&self) -> PathBuf {
        if let Some(p) = std::env::var_os(self.env) {
            return PathBuf::from(p);
        }
        let dir = std::env::var_os("ANISO_VENV_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(repo_root);
        dir.join(self.venv_dir).join("bin/python")
    }

    /// The Python that imports this reference software; `None` (skip, with a message) when there
    /// is none, a panic when `CI=true`.
    pub fn python(&self) -> Option<PathBuf> {
        let py = self.candidate();
        let check = Command::new(&py)
            .args(["-c", self.imports])
            .env("PYNEST_QUIET", "1")
            .output();
        let why = match check {
            Ok(o) if o.status.success() => return Some(py),
            Ok(o) => format!(
                "`{}` fails: {}",
                self.imports,
                String::from_utf8_lossy(&o.stderr).trim()
            ),
            Err(e) => format!("cannot run it: {e}"),
        };
        let msg = format!(
            "{} cross-check: no usable Python at {} ({why}); create it with `tools/venv.sh {}` \
             or set {}",
            self.what,
            py.display(),
            self.venv_name,
            self.env
        );
        if in_ci() {
            panic!("{msg} (CI=true: a cross-check without its reference software fails)");
        }
        eprintln!("SKIPPED: {msg}");
        None
    }
}

/// Runs `python script args…`, panics with its output unless it succeeds; returns stdout.
pub fn run_python(python: &Path, script_name: &str, args: &[&str]) -> String {
    let out = Command::new(python)
        .arg(script(script_name))
        .args(args)
        .env("PYNEST_QUIET", "1")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python.display()));
    let (so, se) = (
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    );
    assert!(
        out.status.success(),
        "{script_name} {args:?} failed\n--- stdout\n{so}\n--- stderr\n{se}"
    );
    so
}

/// Runs the `aniso` binary, panics with its output unless it succeeds; returns stdout.
pub fn run_aniso(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_aniso"))
        .args(args)
        .output()
        .expect("run aniso");
    assert!(
        out.status.success(),
        "aniso {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// The cross-checks' seed: `$ANISO_CROSSCHECK_SEED` (to try other networks and cases), else `default`.
pub fn seed(default: u64) -> u64 {
    match std::env::var("ANISO_CROSSCHECK_SEED") {
        Ok(s) => s
            .parse()
            .unwrap_or_else(|_| panic!("ANISO_CROSSCHECK_SEED must be an integer, got {s:?}")),
        Err(_) => default,
    }
}

pub fn path_str(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}
