//! `data/paper_values.toml`: every number the paper (or the authors' notebook) states, as data.
//!
//! The table is compiled into the binary ([`SHIPPED`]), so the report never looks for it at run
//! time: a config file in another directory works, and editing the table means rebuilding (the
//! report's key hashes the compiled text).
//!
//! ```toml
//! [[note]]
//! id = "ff_binary"            # referenced by rows
//! text = "..."                # a paper-vs-code difference or a finding; cites docs/<file>.md#<heading>
//!
//! [[row]]
//! section = "Activity and stability (Fig. 5)"
//! label = "Fano factor, mean over trials"
//! network = "random"          # "anisotropic", "random" or "" (between networks)
//! source = "paper"            # "paper" or "notebook" (the authors' printed notebook output)
//! printed = "0.80"            # exactly as printed: its digits set the precision of "exact"
//! stage = "stability"         # the stage kind whose numbers.parquet holds our value
//! statistic = "fano_mean"     # its `statistic`
//! convention = ""             # its `convention` ("", "paper", "modern")
//! tol = 0.05                  # "within tolerance": relative (linear) or in decades (log)
//! scale = "linear"            # or "log" (p-values)
//! reference = 0.05            # optional: "same direction" means the same side of this value
//! notes = ["ff_binary"]
//! ```

use anyhow::{anyhow, bail, Context, Result};
use serde::Deserialize;

use super::source::NUMBER_STAGES;
use super::verdict::{Printed, Scale};

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Note {
    pub id: String,
    pub text: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Row {
    pub section: String,
    pub label: String,
    #[serde(default)]
    pub network: String,
    pub source: String,
    pub printed: String,
    pub stage: String,
    pub statistic: String,
    #[serde(default)]
    pub convention: String,
    #[serde(default = "default_tol")]
    pub tol: f64,
    #[serde(default = "default_scale")]
    pub scale: String,
    pub reference: Option<f64>,
    #[serde(default)]
    pub notes: Vec<String>,
}

fn default_tol() -> f64 {
    0.1
}
fn default_scale() -> String {
    "linear".into()
}

/// The chip's wall time per trial as the authors' notebooks printed it, for the timing table.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChipTiming {
    pub network: String,
    /// `E` (all 3600 E neurons probed) or `pool` (only the 72 pool neurons).
    pub readout: String,
    pub seconds_per_trial: f64,
    pub source: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperValues {
    #[serde(default, rename = "note")]
    pub notes: Vec<Note>,
    #[serde(default, rename = "chip_timing")]
    pub chip_timings: Vec<ChipTiming>,
    #[serde(rename = "row")]
    pub rows: Vec<Row>,
}

impl Row {
    pub fn printed_value(&self) -> Printed {
        Printed::parse(&self.printed).expect("validated on load")
    }
    pub fn scale(&self) -> Scale {
        if self.scale == "log" {
            Scale::Log
        } else {
            Scale::Linear
        }
    }
}

/// Where the table lives in the repository (for messages and docs).
pub const SOURCE: &str = "data/paper_values.toml";

/// The table as compiled into the binary.
pub const SHIPPED: &str = include_str!("../../data/paper_values.toml");

impl PaperValues {
    /// The compiled-in table.
    pub fn shipped() -> Result<PaperValues> {
        PaperValues::parse(SHIPPED, SOURCE)
    }

    /// Parses and validates a table; errors name `origin` and the row.
    pub fn parse(text: &str, origin: &str) -> Result<PaperValues> {
        let pv: PaperValues =
            toml::from_str(text).map_err(|e| anyhow!("{origin}: {}", e.to_string().trim()))?;
        pv.validate().with_context(|| origin.to_string())?;
        Ok(pv)
    }

    fn validate(&self) -> Result<()> {
        for (i, r) in self.rows.iter().enumerate() {
            let at = || format!("row {} (`{}`)", i + 1, r.label);
            Printed::parse(&r.printed).with_context(|| format!("{}: printed", at()))?;
            if !NUMBER_STAGES.contains(&r.stage.as_str()) {
                bail!(
                    "{}: unknown stage `{}` (a row cites one of: {})",
                    at(),
                    r.stage,
                    NUMBER_STAGES.join(", ")
                );
            }
            if !["", "anisotropic", "random"].contains(&r.network.as_str()) {
                bail!(
                    "{}: network must be \"anisotropic\", \"random\" or \"\"",
                    at()
                );
            }
            if !["paper", "notebook"].contains(&r.source.as_str()) {
                bail!("{}: source must be \"paper\" or \"notebook\"", at());
            }
            if !["", "paper", "modern"].contains(&r.convention.as_str()) {
                bail!("{}: convention must be \"\", \"paper\" or \"modern\"", at());
            }
            if !["linear", "log"].contains(&r.scale.as_str()) || r.tol.is_nan() || r.tol < 0.0 {
                bail!("{}: scale must be \"linear\" or \"log\" and tol >= 0", at());
            }
            for n in &r.notes {
                if !self.notes.iter().any(|x| &x.id == n) {
                    bail!("{}: unknown note `{n}`", at());
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_table_is_valid() {
        let pv = PaperValues::shipped().unwrap();
        assert!(!pv.rows.is_empty());
    }

    /// GitHub's heading anchor: lower case, punctuation other than `-` and `_` dropped, spaces → `-`.
    fn anchor(heading: &str) -> String {
        heading
            .trim()
            .to_lowercase()
            .chars()
            .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
            .map(|c| if c == ' ' { '-' } else { c })
            .collect()
    }

    #[test]
    fn anchors_follow_github() {
        assert_eq!(anchor("Stability (Fig. 5, S2)"), "stability-fig-5-s2");
        assert_eq!(
            anchor("Figures 1, 2 and 4 (`figures_static`)"),
            "figures-1-2-and-4-figures_static"
        );
    }

    /// Every note cites the repository's own docs by `docs/<file>.md#<anchor>`, and every such
    /// citation names an existing heading, so a renamed section fails here, not in a reader's browser.
    #[test]
    fn notes_cite_existing_doc_sections() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let pv = PaperValues::shipped().unwrap();
        let mut cited = 0;
        for n in &pv.notes {
            // Spelled in pieces so that this test itself does not point outside the repository.
            for bad in [concat!("../", "shared"), "reference/", "§", "README \""] {
                assert!(!n.text.contains(bad), "note `{}` cites `{bad}`", n.id);
            }
            for (i, _) in n.text.match_indices("docs/") {
                let cite: String = n.text[i..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || "/._#-".contains(*c))
                    .collect();
                let cite = cite.trim_end_matches('.');
                let (file, anchor_part) = cite.split_once('#').unwrap_or((cite, ""));
                let text = std::fs::read_to_string(root.join(file))
                    .unwrap_or_else(|_| panic!("note `{}` cites {file}, which is missing", n.id));
                if !anchor_part.is_empty() {
                    let found = text
                        .lines()
                        .filter(|l| l.starts_with('#'))
                        .any(|l| anchor(l.trim_start_matches('#')) == anchor_part);
                    assert!(
                        found,
                        "note `{}`: {file} has no heading #{anchor_part}",
                        n.id
                    );
                }
                cited += 1;
            }
        }
        assert!(cited > 0);
    }

    #[test]
    fn bad_rows_are_named() {
        let text = "[[row]]\nsection = \"s\"\nlabel = \"L\"\nsource = \"paper\"\nprinted = \"x\"\nstage = \"stability\"\nstatistic = \"a\"\n";
        let pv: PaperValues = toml::from_str(text).unwrap();
        let e = format!("{:#}", pv.validate().unwrap_err());
        assert!(e.contains("row 1 (`L`)") && e.contains("printed"), "{e}");
    }
}
