//! `manifest.json`: what a committed artifact directory holds, and how its key was made.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

pub const MANIFEST_FILE: &str = "manifest.json";

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct FileEntry {
    pub name: String,
    pub blake3: String,
    pub bytes: u64,
    /// Rows of a Parquet table; `None` for other files (PNG, SVG, Markdown).
    pub rows: Option<u64>,
}

/// A file the stage also copies outside the cache (a figure, REPORT.md), relative to the config
/// directory.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Publication {
    pub file: String,
    pub to: String,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    pub stage: String,
    pub key: String,
    pub version: u32,
    pub config_slice: serde_json::Value,
    /// The upstream artifacts, in the order the stage declares them: (stage directory, key).
    pub inputs: Vec<(String, String)>,
    pub files: Vec<FileEntry>,
    pub publications: Vec<Publication>,
    /// blake3 over the (name, blake3) list: what downstream keys depend on.
    pub artifact_hash: String,
    pub compute_seconds: f64,
    /// Extra summary numbers a stage reports (e.g. spike counts), for the summary line.
    pub summary: BTreeMap<String, String>,
}

/// The stage key: everything the output depends on, hashed — the stage's directory (kind and
/// network, never the variant's name), its code version, its config slice and its inputs' keys in
/// declared order. Like a Nix derivation it is known before anything runs, so equal instances of
/// different variants are recognised (and computed once) up front.
pub fn stage_key(
    stage: &str,
    version: u32,
    slice: &serde_json::Value,
    inputs: &[(String, String)],
) -> String {
    let mut h = blake3::Hasher::new();
    h.update(b"aniso stage key v2\n");
    h.update(stage.as_bytes());
    h.update(format!("\nversion {version}\n").as_bytes());
    // serde_json's Map is a BTreeMap (no preserve_order feature), so this is canonical:
    // sorted keys, shortest round-trip floats, no whitespace.
    h.update(
        serde_json::to_string(slice)
            .expect("JSON value serialises")
            .as_bytes(),
    );
    for (name, key) in inputs {
        h.update(format!("\ninput {name}={key}").as_bytes());
    }
    h.finalize().to_hex().to_string()
}

pub fn artifact_hash(files: &[FileEntry]) -> String {
    let mut h = blake3::Hasher::new();
    for f in files {
        h.update(f.name.as_bytes());
        h.update(b"=");
        h.update(f.blake3.as_bytes());
        h.update(b"\n");
    }
    h.finalize().to_hex().to_string()
}

/// blake3 and size of a file, streamed.
pub fn hash_file(path: &Path) -> Result<(String, u64)> {
    let mut f =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let mut h = blake3::Hasher::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut total = 0u64;
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        total += n as u64;
        h.update(&buf[..n]);
    }
    Ok((h.finalize().to_hex().to_string(), total))
}

impl Manifest {
    pub fn read(dir: &Path) -> Result<Manifest> {
        let p = dir.join(MANIFEST_FILE);
        let text =
            std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?;
        serde_json::from_str(&text)
            .with_context(|| format!("{} is not a valid manifest", p.display()))
    }

    /// Checks every listed file against its recorded size and hash. `Err` says which file and why.
    pub fn verify(&self, dir: &Path) -> Result<(), String> {
        for f in &self.files {
            let p = dir.join(&f.name);
            let meta = std::fs::metadata(&p).map_err(|_| format!("{} is missing", p.display()))?;
            if meta.len() != f.bytes {
                return Err(format!(
                    "{} has {} bytes, the manifest recorded {} (truncated or edited)",
                    p.display(),
                    meta.len(),
                    f.bytes
                ));
            }
            let (hash, _) = hash_file(&p).map_err(|e| e.to_string())?;
            if hash != f.blake3 {
                return Err(format!(
                    "{} does not match its recorded blake3 hash (edited or corrupted)",
                    p.display()
                ));
            }
        }
        if artifact_hash(&self.files) != self.artifact_hash {
            return Err(format!(
                "{}/{MANIFEST_FILE} is inconsistent (artifact hash)",
                dir.display()
            ));
        }
        Ok(())
    }
}

/// Flattens a JSON object into `a.b.c = value` pairs, for "which key changed" reports.
pub fn flatten(v: &serde_json::Value, prefix: &str, out: &mut BTreeMap<String, String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(x, &p, out);
            }
        }
        other => {
            out.insert(prefix.to_string(), other.to_string());
        }
    }
}

/// The keys whose values differ between two slices, as `key: old → new`.
pub fn slice_diff(old: &serde_json::Value, new: &serde_json::Value) -> Vec<String> {
    let (mut a, mut b) = (BTreeMap::new(), BTreeMap::new());
    flatten(old, "", &mut a);
    flatten(new, "", &mut b);
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| {
            let show = |m: &BTreeMap<String, String>| {
                m.get(k).cloned().unwrap_or_else(|| "(absent)".into())
            };
            format!("{k}: {} → {}", show(&a), show(&b))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn key_is_canonical_and_sensitive() {
        let inputs = Vec::new();
        let a = stage_key("s", 1, &json!({"b": 1, "a": 0.1}), &inputs);
        let b = stage_key(
            "s",
            1,
            &serde_json::from_str(r#"{"a":0.1,"b":1}"#).unwrap(),
            &inputs,
        );
        assert_eq!(a, b, "key order must not matter");
        assert_ne!(a, stage_key("s", 2, &json!({"b": 1, "a": 0.1}), &inputs));
        assert_ne!(a, stage_key("s", 1, &json!({"b": 2, "a": 0.1}), &inputs));
        let up = vec![("u".to_string(), "h".to_string())];
        assert_ne!(a, stage_key("s", 1, &json!({"b": 1, "a": 0.1}), &up));
    }

    #[test]
    fn diff_names_changed_keys() {
        let d = slice_diff(
            &json!({"n": {"p": 0.05, "s": 2}}),
            &json!({"n": {"p": 0.04, "s": 2}}),
        );
        assert_eq!(d, vec!["n.p: 0.05 → 0.04".to_string()]);
    }
}
