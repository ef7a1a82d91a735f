//! What the report knows of the stages it reads: plain names, no engine types. The `report` stage
//! (`crate::stages::report`) turns its input instances into [`Source`]s and tells the report where
//! a reader finds the files ([`Locations`]).

use crate::config::Net;

/// The stage kinds whose `numbers.parquet` a row of `data/paper_values.toml` may cite
/// (`stage = …`): every stage that reports numbers but `timings`, whose wall-clock numbers are in
/// TIMINGS.md, not in REPORT.md.
pub const NUMBER_STAGES: [&str; 7] = [
    "connectivity",
    "stability",
    "stability_summary",
    "readout",
    "readout_summary",
    "nest_comparison",
    "figures_static",
];

/// One stage instance of the paper's run whose numbers the report shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    /// The stage kind, e.g. `stability`.
    pub kind: String,
    pub net: Option<Net>,
    /// How REPORT.md names the instance, e.g. `stability[anisotropic]`.
    pub name: String,
}

impl Source {
    /// The paper run's instance of `kind` for `net`, named as the stage graph names it.
    pub fn new(kind: &str, net: Option<Net>) -> Source {
        let name = match net {
            Some(n) => format!("{kind}[{}]", n.as_str()),
            None => kind.to_string(),
        };
        Source {
            kind: kind.to_string(),
            net,
            name,
        }
    }

    /// `stability[anisotropic] numbers.parquet`: the instance and one of its files.
    pub fn file(&self, file: &str) -> String {
        format!("{} {file}", self.name)
    }
}

/// Where REPORT.md's reading guide points: one example numbers file, where it lives in the cache
/// (with its key left as `<key>`), the file naming its current key, and the ensemble's tables.
#[derive(Clone, Debug, PartialEq)]
pub struct Locations {
    /// `stability[anisotropic] numbers.parquet`.
    pub example: String,
    /// `data/cache/stability-anisotropic/<key>/numbers.parquet`.
    pub example_path: String,
    /// `data/cache/.latest/stability-anisotropic/base.json`.
    pub example_latest: String,
    /// `ensemble ensemble_summary.parquet`.
    pub ensemble_summary: String,
    /// `ensemble ensemble.parquet`.
    pub ensemble_per_seed: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_stage_graph() {
        let s = Source::new("stability", Some(Net::Anisotropic));
        assert_eq!(
            s.file("numbers.parquet"),
            "stability[anisotropic] numbers.parquet"
        );
        assert_eq!(Source::new("readout_summary", None).name, "readout_summary");
    }
}
