//! `pipeline.toml` → a typed, validated [`Config`].
//!
//! Parsing (serde + toml) rejects unknown keys and wrong types with toml's own line/column;
//! [`validate`](Config::validate) then checks every range and cross-key constraint and names the
//! dotted key and its line (found by [`locate::KeyLocator`]). Nothing is written before a config
//! passed both.

mod locate;
mod pooling;
mod sections;
pub mod size;
pub mod sweeps;
mod validate;

pub use locate::KeyLocator;
pub use sections::*;
pub use sweeps::{ChainStage, EnsembleSection, LocationLayout, Study, Sweep, SweepSection};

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

    /// The sweep called `name`, or an error listing the defined ones, or what of its points does
    /// not fit this config.
    pub fn sweep(&self, name: &str) -> anyhow::Result<&Sweep> {
        let sweep = self.defined_sweep(name)?;
        if !sweep.invalid.is_empty() {
            anyhow::bail!(
                "{}: sweep `{name}` cannot run on this config:\n{}",
                self.path.display(),
                sweep.invalid.join("\n")
            );
        }
        Ok(sweep)
    }

    /// The sweeps whose points do not fit this config (left out of every command but the
    /// sweep's own, which reports why), but `except`.
    pub fn skipped_sweeps(&self, except: Option<&str>) -> Vec<&str> {
        self.source
            .sweeps
            .iter()
            .filter(|s| !s.invalid.is_empty() && Some(s.name.as_str()) != except)
            .map(|s| s.name.as_str())
            .collect()
    }

    fn defined_sweep(&self, name: &str) -> anyhow::Result<&Sweep> {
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
    let locator = KeyLocator::new(text);
    let invalid = |problems| ConfigError::Invalid {
        path: path.to_path_buf(),
        problems,
    };
    let derived = derived_keys(&doc, &locator);
    if !derived.is_empty() {
        return Err(invalid(derived));
    }
    let mut config: Config = toml::from_str(text).map_err(parse_error)?;
    let problems = config.finish(&locator);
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

/// Keys that are derived from others and must not be written (they were keys once).
pub(crate) fn derived_keys(doc: &toml::Table, loc: &KeyLocator) -> Vec<String> {
    let mut out = Vec::new();
    for (section, key, from) in [
        ("protocol", "record_steps", "protocol.movement_s"),
        ("readout", "n_bins", "protocol.movement_s"),
    ] {
        if doc
            .get(section)
            .and_then(|s| s.as_table())
            .is_some_and(|t| t.contains_key(key))
        {
            out.push(format!(
                "  {}: is derived from `{from}` (record_steps = n_bins + bin_steps, n_bins = movement_s · 1000 / bin_steps); remove it and set `{from}`",
                loc.describe(&format!("{section}.{key}"))
            ));
        }
    }
    out
}

impl Config {
    /// The checks and derivations after parsing, in order: the values derived from the movement
    /// length, every range and cross-key check of the values as written, the size rule, the pool
    /// weight scale, and the checks again on what they derived. Empty when the config is valid.
    pub(crate) fn finish(&mut self, loc: &KeyLocator) -> Vec<String> {
        let problems = self.derive_movement(loc);
        if !problems.is_empty() {
            return problems;
        }
        let problems = self.validate(loc);
        if !problems.is_empty() {
            return problems;
        }
        let problems = self.apply_size(loc);
        if !problems.is_empty() {
            return problems;
        }
        let problems = self.apply_pool_weight_scale(loc);
        if !problems.is_empty() {
            return problems;
        }
        self.validate(loc)
            .into_iter()
            .map(|p| format!("{p} (as `size.side = {}` derives it)", self.size.side))
            .collect()
    }

    /// `readout.n_bins` and `protocol.record_steps` from `protocol.movement_s`: one bin per robot
    /// sample of `readout.bin_steps` ms, and `bin_steps` more recorded steps than bins (2 s: 200
    /// bins, 210 steps).
    fn derive_movement(&mut self, loc: &KeyLocator) -> Vec<String> {
        let (m, b) = (self.protocol.movement_s, self.readout.bin_steps);
        let fail = |msg: String| vec![format!("  {}: {msg}", loc.describe("protocol.movement_s"))];
        if b == 0 || b > 1000 {
            return vec![format!(
                "  {}: {b} is outside 1..=1000 (steps per bin)",
                loc.describe("readout.bin_steps")
            )];
        }
        if !(m.is_finite() && m > 0.0 && m <= 100.0) {
            return fail(format!("{m} must be in (0, 100] seconds"));
        }
        let bins = m * 1000.0 / b as f64;
        if (bins - bins.round()).abs() > 1e-9 * bins.max(1.0) {
            return fail(format!(
                "{m} s is not a whole number of {b}-ms read-out bins ({bins} bins)"
            ));
        }
        self.readout.n_bins = bins.round() as u32;
        self.protocol.record_steps = self.readout.n_bins + b;
        Vec::new()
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
