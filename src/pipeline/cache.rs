//! On-disk layout of the cache, atomic commits and the process lock.
//!
//! ```text
//! data/cache/.lock                          exclusive lock held by a running `aniso`
//! data/cache/<stage-dir>/<key>/             a committed artifact: files + manifest.json
//! data/cache/<stage-dir>/latest.json        copy of the last committed manifest (for `status`)
//! data/cache/<stage-dir>/.tmp-<key>-<pid>/  a stage being computed (never read)
//! ```

use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use super::manifest::{Manifest, MANIFEST_FILE};
use super::StageId;

const LATEST: &str = "latest.json";

pub struct Cache {
    pub root: PathBuf,
}

/// Held for the whole run; dropping it releases the lock.
pub struct CacheLock {
    _file: File,
}

impl Cache {
    pub fn new(root: PathBuf) -> Self {
        Cache { root }
    }

    pub fn stage_dir(&self, id: &StageId) -> PathBuf {
        self.root.join(id.dir_name())
    }

    pub fn artifact_dir(&self, id: &StageId, key: &str) -> PathBuf {
        self.stage_dir(id).join(key)
    }

    /// Takes the exclusive cache lock, waiting (with a message) while another process holds it.
    pub fn lock(&self, quiet: bool) -> Result<CacheLock> {
        fs::create_dir_all(&self.root)
            .with_context(|| format!("cannot create cache directory {}", self.root.display()))?;
        let p = self.root.join(".lock");
        let file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&p)
            .with_context(|| format!("cannot open lock file {}", p.display()))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => {
                if !quiet {
                    eprintln!(
                        "waiting for another aniso process using {} …",
                        self.root.display()
                    );
                }
                file.lock()
                    .with_context(|| format!("cannot lock {}", p.display()))?;
            }
            Err(fs::TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("cannot lock {}", p.display()));
            }
        }
        Ok(CacheLock { _file: file })
    }

    /// Removes leftovers of killed runs (temporary and trash directories). Call with the lock held.
    pub fn remove_orphans(&self) -> Result<()> {
        let Ok(stages) = fs::read_dir(&self.root) else {
            return Ok(());
        };
        for stage in stages.flatten() {
            if !stage.path().is_dir() {
                continue;
            }
            for entry in fs::read_dir(stage.path())?.flatten() {
                let name = entry.file_name().to_string_lossy().to_string();
                if name.starts_with(".tmp-") || name.starts_with(".trash-") {
                    fs::remove_dir_all(entry.path()).ok();
                }
            }
        }
        Ok(())
    }

    /// A fresh temporary directory for computing `id` under `key`.
    pub fn temp_dir(&self, id: &StageId, key: &str) -> Result<PathBuf> {
        let dir = self
            .stage_dir(id)
            .join(format!(".tmp-{key}-{}", std::process::id()));
        if dir.exists() {
            fs::remove_dir_all(&dir)?;
        }
        fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        Ok(dir)
    }

    /// Moves a completed temporary directory (manifest already inside) into place.
    pub fn commit(
        &self,
        id: &StageId,
        key: &str,
        tmp: &Path,
        manifest: &Manifest,
    ) -> Result<PathBuf> {
        let dest = self.artifact_dir(id, key);
        if dest.exists() {
            // A corrupted artifact under the same key: move it aside first so the rename below
            // is the only moment the directory changes.
            let trash = self
                .stage_dir(id)
                .join(format!(".trash-{key}-{}", std::process::id()));
            fs::rename(&dest, &trash)?;
            fs::remove_dir_all(&trash).ok();
        }
        fs::rename(tmp, &dest)
            .with_context(|| format!("cannot move {} to {}", tmp.display(), dest.display()))?;
        write_atomic(
            &self.stage_dir(id).join(LATEST),
            &serde_json::to_vec_pretty(manifest)?,
        )?;
        Ok(dest)
    }

    /// The last committed manifest of a stage, whatever its key.
    pub fn latest(&self, id: &StageId) -> Option<Manifest> {
        let text = fs::read_to_string(self.stage_dir(id).join(LATEST)).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// A committed artifact under `key`: `Ok(Some)` if present and verified, `Ok(None)` if absent,
    /// `Err(reason)` if present but failing verification.
    pub fn lookup(&self, id: &StageId, key: &str) -> Result<Option<Manifest>, String> {
        let dir = self.artifact_dir(id, key);
        if !dir.join(MANIFEST_FILE).exists() {
            return Ok(None);
        }
        let m = Manifest::read(&dir).map_err(|e| format!("{e:#}"))?;
        if m.key != key {
            return Err(format!(
                "{} records key {}, expected {key}",
                dir.display(),
                m.key
            ));
        }
        m.verify(&dir)?;
        Ok(Some(m))
    }
}

/// Writes `bytes` to `path` via a temporary sibling and a rename, so readers see old or new, never half.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    if let Some(parent) = path.parent() {
        fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} to {}", tmp.display(), path.display()))?;
    Ok(())
}
