//! `pipeline.toml` → a typed, validated [`Config`].
//!
//! Parsing (serde + toml) rejects unknown keys and wrong types with toml's own line/column;
//! [`validate`](Config::validate) then checks every range and cross-key constraint and names the
//! dotted key and its line (found by [`locate::KeyLocator`]). Nothing is written before a config
//! passed both.

mod locate;
mod sections;
pub mod sweeps;
mod validate;

pub use locate::KeyLocator;
pub use sections::*;
pub use sweeps::{ChainStage, EnsembleSection, Sweep, SweepSection};

use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One reservoir of the paper.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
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
    #[error("cannot read config {path}")]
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
///
/// A *variant* (an ensemble seed, a sweep point) is a `Loaded` whose `config` is the base config
/// with `overrides` applied; every variant shares the base's [`Source`].
#[derive(Clone, Debug)]
pub struct Loaded {
    pub config: Config,
    /// The config file as given.
    pub path: PathBuf,
    /// Directory relative paths are resolved against.
    pub base_dir: PathBuf,
    /// The parsed file, for building variants and naming lines.
    pub source: Arc<Source>,
    /// Dotted key → value that make this variant; empty for the base config.
    pub overrides: Vec<(String, toml::Value)>,
}

/// The config file as parsed: its TOML document, where each key stands, and its sweeps.
#[derive(Debug)]
pub struct Source {
    pub doc: toml::Table,
    pub locator: KeyLocator,
    pub sweeps: Vec<Sweep>,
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

    /// The sweep called `name`, or an error listing the defined ones.
    pub fn sweep(&self, name: &str) -> anyhow::Result<&Sweep> {
        self.source
            .sweeps
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = self.source.sweeps.iter().map(|s| s.name.as_str()).collect();
                anyhow::anyhow!(
                    "{}: no sweep `{name}` ([sweeps.{name}]); defined: {}",
                    self.path.display(),
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                )
            })
    }

    /// This config with `overrides` applied on top of the base file (a variant).
    pub fn variant(&self, overrides: Vec<(String, toml::Value)>) -> anyhow::Result<Loaded> {
        let config = sweeps::apply_overrides(&self.source.doc, &overrides, &self.source.locator)
            .map_err(|p| {
                anyhow::anyhow!(
                    "{}: the variant {} is invalid: {}",
                    self.path.display(),
                    overrides
                        .iter()
                        .map(|(k, v)| format!("{k} = {v}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    p.join("; ")
                )
            })?;
        Ok(Loaded {
            config,
            overrides,
            ..self.clone()
        })
    }
}

/// Reads, parses and validates a config file (sweeps and their points included).
pub fn load(path: &Path) -> Result<Loaded, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let (config, source) = parse_source(&text, path)?;
    let base_dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok(Loaded {
        config,
        path: path.to_path_buf(),
        base_dir,
        source: Arc::new(source),
        overrides: Vec::new(),
    })
}

/// Parses and validates config text; `path` is only used in messages.
pub fn parse_str(text: &str, path: &Path) -> Result<Config, ConfigError> {
    parse_source(text, path).map(|(c, _)| c)
}

fn parse_source(text: &str, path: &Path) -> Result<(Config, Source), ConfigError> {
    let parse_error = |e: toml::de::Error| ConfigError::Parse {
        path: path.to_path_buf(),
        message: format_toml_error(&e, text),
    };
    let doc: toml::Table = toml::from_str(text).map_err(parse_error)?;
    let config: Config = toml::from_str(text).map_err(parse_error)?;
    let locator = KeyLocator::new(text);
    let invalid = |problems| ConfigError::Invalid {
        path: path.to_path_buf(),
        problems,
    };
    let problems = config.validate(&locator);
    if !problems.is_empty() {
        return Err(invalid(problems));
    }
    let sweeps = sweeps::build_sweeps(&config, &doc, &locator).map_err(invalid)?;
    Ok((
        config,
        Source {
            doc,
            locator,
            sweeps,
        },
    ))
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
