//! The on-disk cache: one directory per artifact, shared safely by many writers.
//!
//! ```text
//! data/cache/<stage-dir>/<key>/                    a committed artifact: files + manifest.json
//! data/cache/<stage-dir>/.tmp-<key>-<host>-<pid>-<n>/  an artifact being computed (never read)
//! data/cache/.locks/<stage-dir>-<key>.lock         held (flock) by the process computing that key
//! data/cache/.latest/<stage-dir>/<variant>.json    the key an instance had when last brought up to date
//! ```
//!
//! Content addressing makes many writers safe without a global lock (processes on several hosts
//! sharing one `data/cache`, e.g. a Slurm job array): a writer computes into a temporary directory
//! of its own, fsyncs it and renames it into place; when the final directory already exists,
//! another writer finished first and the copy is discarded (it would be identical). While a writer
//! computes a key it holds that key's lock, so others wait for it instead of duplicating the work,
//! and a temporary directory whose key lock is free belongs to a dead writer and may be removed.
//! Where the filesystem cannot lock, writers simply compute in parallel and the first one wins.
//! Readers only open renamed directories and verify them against their manifest.

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::{Context, Result};

use super::manifest::{Manifest, MANIFEST_FILE};
use super::StageId;

pub struct Cache {
    pub root: PathBuf,
}

/// The lock of one key, held while it is computed; released (and its file removed) on drop.
pub struct KeyLock {
    file: File,
    path: PathBuf,
}

impl Drop for KeyLock {
    fn drop(&mut self) {
        // Unlink while still holding the lock: a process that opened the old file re-checks the
        // path after locking (see `try_lock_key`), so it never trusts an unlinked lock.
        fs::remove_file(&self.path).ok();
        self.file.unlock().ok();
    }
}

/// Whether another process is computing a key.
pub enum LockState {
    Acquired(KeyLock),
    /// Another live process holds the key's lock.
    Busy,
    /// The filesystem cannot lock; proceed without (first writer wins).
    Unsupported,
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

    fn lock_path(&self, dir_name: &str, key: &str) -> PathBuf {
        self.root
            .join(".locks")
            .join(format!("{dir_name}-{key}.lock"))
    }

    /// Tries to take the lock of `key` without waiting.
    pub fn try_lock_key(&self, dir_name: &str, key: &str) -> Result<LockState> {
        let path = self.lock_path(dir_name, key);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        for _ in 0..8 {
            let file = OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&path)
                .with_context(|| format!("cannot open lock file {}", path.display()))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => return Ok(LockState::Busy),
                Err(fs::TryLockError::Error(_)) => return Ok(LockState::Unsupported),
            }
            // The file may have been unlinked by its previous holder between our open and our
            // lock: then the lock is on a dead inode and means nothing; try again.
            if same_file(&file, &path) {
                return Ok(LockState::Acquired(KeyLock { file, path }));
            }
        }
        Ok(LockState::Busy)
    }

    /// The stage directories of the cache (name, path): every directory under the root except the
    /// dot-directories (`.locks`). None when the cache does not exist yet.
    fn stage_dirs(&self) -> Vec<(String, PathBuf)> {
        let Ok(entries) = fs::read_dir(&self.root) else {
            return Vec::new();
        };
        entries
            .flatten()
            .map(|e| (e.file_name().to_string_lossy().to_string(), e.path()))
            .filter(|(name, path)| path.is_dir() && !name.starts_with('.'))
            .collect()
    }

    /// Removes temporary directories of dead writers: those whose key nobody holds. Directories of
    /// live writers (their key lock is held) are left alone, on any host that shares the locks.
    pub fn remove_orphans(&self) -> Result<usize> {
        let mut removed = 0;
        for (dir_name, stage_path) in self.stage_dirs() {
            for entry in fs::read_dir(&stage_path)?.flatten() {
                let name = entry.file_name().to_string_lossy().to_string();
                let Some(key) = temp_key(&name) else { continue };
                match self.try_lock_key(&dir_name, key)? {
                    LockState::Busy | LockState::Unsupported => continue,
                    LockState::Acquired(_lock) => {
                        if fs::remove_dir_all(entry.path()).is_ok() {
                            removed += 1;
                        }
                    }
                }
            }
        }
        Ok(removed)
    }

    /// Removes every committed artifact directory not in `keep`, and stage directories left empty;
    /// temporary directories (a live writer's, on any host) stay. Returns how many artifacts went.
    pub fn remove_artifacts_except(&self, keep: &BTreeSet<PathBuf>) -> Result<usize> {
        let mut removed = 0;
        for (_, stage_path) in self.stage_dirs() {
            for entry in fs::read_dir(&stage_path)?.flatten() {
                let path = entry.path();
                let name = entry.file_name().to_string_lossy().to_string();
                if path.is_dir() && !name.starts_with(".tmp-") && !keep.contains(&path) {
                    fs::remove_dir_all(&path)
                        .with_context(|| format!("cannot remove {}", path.display()))?;
                    removed += 1;
                }
            }
            // An empty stage directory goes too (a live writer's temp directory keeps it).
            fs::remove_dir(&stage_path).ok();
        }
        Ok(removed)
    }

    /// Removes every temporary directory of `key`: call with the key's lock held, when any such
    /// directory is a leftover of a writer that died while computing it.
    pub fn remove_temps_of(&self, id: &StageId, key: &str) {
        let Ok(entries) = fs::read_dir(self.stage_dir(id)) else {
            return;
        };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if temp_key(&name) == Some(key) {
                fs::remove_dir_all(entry.path()).ok();
            }
        }
    }

    /// A fresh temporary directory for computing `id` under `key`, unique to this writer.
    pub fn temp_dir(&self, id: &StageId, key: &str) -> Result<PathBuf> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = self.stage_dir(id).join(format!(
            ".tmp-{key}-{}-{}-{n}",
            host_name(),
            std::process::id()
        ));
        fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        Ok(dir)
    }

    /// Moves a completed temporary directory (manifest inside) into place, durably. If another
    /// writer committed the same key first, its (identical) artifact is kept and ours discarded.
    pub fn commit(&self, id: &StageId, key: &str, tmp: &Path) -> Result<PathBuf> {
        let dest = self.artifact_dir(id, key);
        for entry in fs::read_dir(tmp)?.flatten() {
            File::open(entry.path())
                .and_then(|f| f.sync_all())
                .with_context(|| format!("cannot sync {}", entry.path().display()))?;
        }
        sync_dir(tmp)?;
        for _ in 0..3 {
            match fs::rename(tmp, &dest) {
                Ok(()) => {
                    sync_dir(&self.stage_dir(id))?;
                    return Ok(dest);
                }
                Err(_) if dest.exists() => {
                    if self.lookup(id, key).is_ok_and(|m| m.is_some()) {
                        fs::remove_dir_all(tmp).ok();
                        return Ok(dest);
                    }
                    // A corrupted artifact under the same key: move it aside so that the rename is
                    // the only moment the directory changes.
                    let trash = self.stage_dir(id).join(format!(
                        ".tmp-{key}-trash-{}-{}",
                        host_name(),
                        std::process::id()
                    ));
                    fs::rename(&dest, &trash).ok();
                    fs::remove_dir_all(&trash).ok();
                }
                Err(e) => {
                    return Err(e).with_context(|| {
                        format!("cannot move {} to {}", tmp.display(), dest.display())
                    })
                }
            }
        }
        anyhow::bail!(
            "cannot commit {}: the destination keeps changing",
            dest.display()
        )
    }

    /// Where `.latest/` keeps what instance `id` was when last brought up to date.
    pub fn latest_path(&self, id: &StageId) -> PathBuf {
        let variant = if id.variant.is_base() || id.kind.collects_family() {
            "base".to_string()
        } else {
            id.variant.as_str().replace(' ', "_")
        };
        self.root
            .join(".latest")
            .join(id.dir_name())
            .join(format!("{variant}.json"))
    }

    /// Records that `id` is now `manifest` (for `status` to explain what changed later).
    pub fn record_latest(&self, id: &StageId, record: &Latest) -> Result<()> {
        let path = self.latest_path(id);
        if self.latest(id).as_ref() == Some(record) {
            return Ok(());
        }
        write_atomic(&path, &serde_json::to_vec_pretty(record)?)
    }

    /// What `id` was when last brought up to date, whatever its key.
    pub fn latest(&self, id: &StageId) -> Option<Latest> {
        let text = fs::read_to_string(self.latest_path(id)).ok()?;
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

    /// Moves a corrupted artifact out of the way (call with its key lock held).
    pub fn discard(&self, id: &StageId, key: &str) {
        let dest = self.artifact_dir(id, key);
        let trash = self.stage_dir(id).join(format!(
            ".tmp-{key}-trash-{}-{}",
            host_name(),
            std::process::id()
        ));
        if fs::rename(&dest, &trash).is_ok() {
            fs::remove_dir_all(&trash).ok();
        }
    }
}

/// What `.latest/` remembers of an instance: its key and what the key was made of.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Latest {
    pub key: String,
    pub version: u32,
    pub config_slice: serde_json::Value,
    /// Input instance → its key.
    pub inputs: std::collections::BTreeMap<String, String>,
}

/// The key of a temporary directory name `.tmp-<key>-…`.
fn temp_key(name: &str) -> Option<&str> {
    let rest = name.strip_prefix(".tmp-")?;
    rest.split('-').next().filter(|k| k.len() == 64)
}

fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
        _ => false,
    }
}

fn sync_dir(dir: &Path) -> Result<()> {
    File::open(dir)
        .and_then(|f| f.sync_all())
        .with_context(|| format!("cannot sync directory {}", dir.display()))
}

/// This host's name (temporary names must not collide across hosts sharing a filesystem).
pub fn host_name() -> String {
    static HOST: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    HOST.get_or_init(|| {
        let raw = fs::read_to_string("/proc/sys/kernel/hostname")
            .or_else(|_| fs::read_to_string("/etc/hostname"))
            .unwrap_or_else(|_| "host".into());
        let clean: String = raw
            .trim()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        if clean.is_empty() {
            "host".into()
        } else {
            clean
        }
    })
    .clone()
}

/// Writes `bytes` to `path` durably via a uniquely named temporary sibling and a rename, so
/// readers see the old or the new file, never half of one, even with writers on several hosts.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let file_name = path
        .file_name()
        .map(|f| f.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(
        ".{file_name}.tmp-{}-{}-{n}",
        host_name(),
        std::process::id()
    ));
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(parent) = parent {
        fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    let write = || -> std::io::Result<()> {
        use std::io::Write;
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    };
    write().with_context(|| format!("cannot write {}", tmp.display()))?;
    fs::rename(&tmp, path).with_context(|| {
        fs::remove_file(&tmp).ok();
        format!("cannot move {} to {}", tmp.display(), path.display())
    })?;
    if let Some(parent) = parent {
        sync_dir(parent).ok();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_key_lock_is_busy_for_others_and_free_after_drop() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(dir.path().to_path_buf());
        let key = "a".repeat(64);
        let held = match cache.try_lock_key("s", &key).unwrap() {
            LockState::Acquired(l) => l,
            _ => panic!("first lock must be acquired"),
        };
        // flock locks belong to the open file description: a second open in the same process
        // conflicts just like another process would.
        assert!(matches!(
            cache.try_lock_key("s", &key).unwrap(),
            LockState::Busy
        ));
        drop(held);
        assert!(matches!(
            cache.try_lock_key("s", &key).unwrap(),
            LockState::Acquired(_)
        ));
    }

    #[test]
    fn orphaned_temp_dirs_go_live_ones_stay() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(dir.path().to_path_buf());
        let (live, dead) = ("b".repeat(64), "c".repeat(64));
        let stage = dir.path().join("spikes-random");
        fs::create_dir_all(stage.join(format!(".tmp-{live}-h-1-0"))).unwrap();
        fs::create_dir_all(stage.join(format!(".tmp-{dead}-h-2-0"))).unwrap();
        let _held = match cache.try_lock_key("spikes-random", &live).unwrap() {
            LockState::Acquired(l) => l,
            _ => panic!(),
        };
        assert_eq!(cache.remove_orphans().unwrap(), 1);
        assert!(stage.join(format!(".tmp-{live}-h-1-0")).exists());
        assert!(!stage.join(format!(".tmp-{dead}-h-2-0")).exists());
    }

    #[test]
    fn write_atomic_replaces_whole_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub/x.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(fs::read_dir(dir.path().join("sub")).unwrap().count(), 1);
    }
}
