//! What a running stage sees. Inputs are read only from verified upstream artifacts; outputs go
//! into the stage's temporary directory with provenance metadata in every Parquet file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use indicatif::ProgressBar;

use super::manifest::{FileEntry, Manifest, Publication};
use super::progress::Progress;
use super::StageId;
use crate::config::{Config, Loaded};
use crate::table::{read_parquet, write_parquet, Table};

pub struct Ctx<'a> {
    pub id: StageId,
    pub key: String,
    pub version: u32,
    pub cfg: &'a Loaded,
    pub(super) slice_json: String,
    pub(super) tmp_dir: PathBuf,
    pub(super) inputs: BTreeMap<StageId, (PathBuf, Manifest)>,
    pub(super) files: Vec<FileEntry>,
    pub(super) publications: Vec<Publication>,
    pub(super) summary: BTreeMap<String, String>,
    pub(super) progress: &'a Progress,
}

impl<'a> Ctx<'a> {
    pub fn config(&self) -> &Config {
        &self.cfg.config
    }

    /// Reads `file` (a Parquet table) of upstream stage `input`, which must be declared in
    /// [`Stage::inputs`](super::Stage::inputs).
    pub fn read(&self, input: &StageId, file: &str) -> Result<Table> {
        let path = self.input_path(input, file)?;
        let (t, _) = read_parquet(&path)?;
        Ok(t)
    }

    /// Whether upstream stage `input` produced `file`.
    pub fn has_file(&self, input: &StageId, file: &str) -> bool {
        self.inputs
            .get(input)
            .is_some_and(|(_, m)| m.files.iter().any(|f| f.name == file))
    }

    /// The path of a verified upstream file (for non-Parquet inputs such as a PNG).
    pub fn input_path(&self, input: &StageId, file: &str) -> Result<PathBuf> {
        let (dir, m) = self.inputs.get(input).ok_or_else(|| {
            anyhow!(
                "internal: stage {} read {input}, which it did not declare as an input",
                self.id
            )
        })?;
        if !m.files.iter().any(|f| f.name == file) {
            bail!("internal: {input} has no file {file}");
        }
        Ok(dir.join(file))
    }

    /// Writes a table as `file` (Parquet) with `aniso.*` provenance metadata.
    pub fn write(&mut self, file: &str, table: &Table) -> Result<()> {
        let meta = vec![
            // The stage directory, not the instance name: variants sharing a key share the bytes.
            ("aniso.stage".to_string(), self.id.dir_name()),
            ("aniso.key".to_string(), self.key.clone()),
            ("aniso.version".to_string(), self.version.to_string()),
            ("aniso.config".to_string(), self.slice_json.clone()),
            (
                "aniso.crate_version".to_string(),
                env!("CARGO_PKG_VERSION").to_string(),
            ),
        ];
        let path = self.tmp_dir.join(file);
        write_parquet(&path, table, &meta)
            .with_context(|| format!("stage {}: writing {file}", self.id))?;
        self.record(file, Some(table.n_rows() as u64))
    }

    /// Writes raw bytes (a figure, a Markdown report) as `file`.
    pub fn write_bytes(&mut self, file: &str, bytes: &[u8]) -> Result<()> {
        let path = self.tmp_dir.join(file);
        std::fs::write(&path, bytes).with_context(|| format!("cannot write {}", path.display()))?;
        self.record(file, None)
    }

    /// A path inside the temporary directory for a writer that wants a path (e.g. a plotting
    /// backend); call [`Ctx::record_written`] afterwards.
    pub fn output_path(&self, file: &str) -> PathBuf {
        self.tmp_dir.join(file)
    }

    pub fn record_written(&mut self, file: &str) -> Result<()> {
        if !self.tmp_dir.join(file).exists() {
            bail!(
                "internal: stage {} recorded {file} but did not write it",
                self.id
            );
        }
        self.record(file, None)
    }

    fn record(&mut self, file: &str, rows: Option<u64>) -> Result<()> {
        let (blake3, bytes) = super::manifest::hash_file(&self.tmp_dir.join(file))?;
        self.files.retain(|f| f.name != file);
        self.files.push(FileEntry {
            name: file.to_string(),
            blake3,
            bytes,
            rows,
        });
        Ok(())
    }

    /// Also copy `file` to `to` (relative to the config directory) whenever this stage is up to date.
    pub fn publish(&mut self, file: &str, to: &str) {
        self.publications.push(Publication {
            file: file.to_string(),
            to: to.to_string(),
        });
    }

    /// A number worth printing in the stage's summary line (and kept in the manifest).
    pub fn note(&mut self, key: &str, value: impl ToString) {
        self.summary.insert(key.to_string(), value.to_string());
    }

    /// A progress bar for `len` units of work, hidden with `--quiet` or without a terminal.
    pub fn progress_bar(&self, len: u64, what: &str) -> ProgressBar {
        self.progress.bar(len, &format!("{} {what}", self.id))
    }

    pub fn tmp_dir(&self) -> &Path {
        &self.tmp_dir
    }
}
