//! How REPORT.md names the artifact a number comes from, and where a reader finds that file.
//!
//! The one place the report turns a stage instance into a name or a path; the path itself is
//! built by the cache ([`Cache::artifact_dir`]), so the report follows any change of the layout.

use std::path::{Path, PathBuf};

use crate::config::Loaded;
use crate::pipeline::cache::Cache;
use crate::pipeline::StageId;

/// `stability[anisotropic] numbers.parquet`: the stage instance and the file.
pub fn name(id: &StageId, file: &str) -> String {
    format!("{id} {file}")
}

/// `data/cache/stability-anisotropic/<key>/numbers.parquet`: where the file of [`name`] lives,
/// with the key left as `<key>` (the current one is in [`latest_record`]'s file). `cache_dir` is
/// the cache directory as the config spells it, relative to the config file.
pub fn path(cache_dir: &Path, id: &StageId, file: &str) -> String {
    Cache::new(cache_dir.to_path_buf())
        .artifact_dir(id, "<key>")
        .join(file)
        .display()
        .to_string()
}

/// The cache directory as the config spells it: relative to the config file's directory
/// (`data/cache` by default), or absolute when `paths.data_dir` is.
pub fn cache_dir(cfg: &Loaded) -> PathBuf {
    let dir = cfg.cache_dir();
    match dir.strip_prefix(&cfg.base_dir) {
        Ok(rel) => rel.to_path_buf(),
        Err(_) => dir,
    }
}

/// The file that names the current key of instance `id` (`data/cache/.latest/<stage>/<variant>.json`).
pub fn latest_record(cache_dir: &Path, id: &StageId) -> String {
    Cache::new(cache_dir.to_path_buf())
        .latest_path(id)
        .display()
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Net;
    use crate::pipeline::StageKind;

    #[test]
    fn names_and_paths() {
        let id = StageId::for_net(StageKind::Stability, Net::Anisotropic);
        assert_eq!(
            name(&id, "numbers.parquet"),
            "stability[anisotropic] numbers.parquet"
        );
        assert_eq!(
            path(Path::new("data/cache"), &id, "numbers.parquet"),
            "data/cache/stability-anisotropic/<key>/numbers.parquet"
        );
    }
}
