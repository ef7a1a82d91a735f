//! `pipeline.toml` → a typed, validated [`Config`].
//!
//! Parsing (serde + toml) rejects unknown keys and wrong types with toml's own line/column;
//! [`validate`](Config::validate) then checks every range and cross-key constraint and names the
//! dotted key and its line (found by [`locate::KeyLocator`]). Nothing is written before a config
//! passed both.

mod locate;
mod sections;
mod validate;

pub use locate::KeyLocator;
pub use sections::*;

use std::path::{Path, PathBuf};

/// One reservoir of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Net {
    Anisotropic,
    Random,
}

impl Net {
    pub const ALL: [Net; 2] = [Net::Anisotropic, Net::Random];

    pub fn as_str(self) -> &'static str {
        match self {
            Net::Anisotropic => "anisotropic",
            Net::Random => "random",
        }
    }

    pub fn parse(s: &str) -> Option<Net> {
        Net::ALL.into_iter().find(|n| n.as_str() == s)
    }
}

/// A bad `pipeline.toml`: every message names the file, the key and (where known) the line.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read config {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: invalid configuration:\n{}", .problems.join("\n"))]
    Invalid {
        path: PathBuf,
        problems: Vec<String>,
    },
}

/// The whole configuration plus where it came from.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub config: Config,
    /// The config file as given.
    pub path: PathBuf,
    /// Directory relative paths are resolved against.
    pub base_dir: PathBuf,
}

impl Loaded {
    pub fn resolve(&self, p: &str) -> PathBuf {
        let p = Path::new(p);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base_dir.join(p)
        }
    }
    pub fn data_dir(&self) -> PathBuf {
        self.resolve(&self.config.paths.data_dir)
    }
    pub fn cache_dir(&self) -> PathBuf {
        self.data_dir().join("cache")
    }
    pub fn figures_dir(&self) -> PathBuf {
        self.resolve(&self.config.paths.figures_dir)
    }
}

/// Reads, parses and validates a config file.
pub fn load(path: &Path) -> Result<Loaded, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let config = parse_str(&text, path)?;
    let base_dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok(Loaded {
        config,
        path: path.to_path_buf(),
        base_dir,
    })
}

/// Parses and validates config text; `path` is only used in messages.
pub fn parse_str(text: &str, path: &Path) -> Result<Config, ConfigError> {
    let config: Config = toml::from_str(text).map_err(|e| ConfigError::Parse {
        path: path.to_path_buf(),
        message: format_toml_error(&e, text),
    })?;
    let locator = KeyLocator::new(text);
    let problems = config.validate(&locator);
    if problems.is_empty() {
        Ok(config)
    } else {
        Err(ConfigError::Invalid {
            path: path.to_path_buf(),
            problems,
        })
    }
}

/// toml's messages carry a span; turn it into "line N" up front so the key is easy to find.
fn format_toml_error(e: &toml::de::Error, text: &str) -> String {
    let msg = e.message().trim().to_string();
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            match KeyLocator::new(text).key_at(line) {
                Some(key) => format!("line {line}: `{key}`: {msg}"),
                None => format!("line {line}: {msg}"),
            }
        }
        None => msg,
    }
}
