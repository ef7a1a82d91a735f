//! `numbers.parquet`: the reported numbers of a stage, in one tidy table the report reads.
//!
//! Every analysis stage that computes a number the paper states (or that we report beside it)
//! writes it here, so REPORT.md is assembled from data, never typed by hand:
//!
//! | column | type | meaning |
//! |---|---|---|
//! | `statistic` | string | stable identifier, e.g. `fano_mean`, `levene_W_mean_centred` |
//! | `network` | string | `anisotropic`, `random`, or empty for a between-network number |
//! | `convention` | string | `paper` (the authors' old scipy), `modern` (current scipy), or empty where both agree |
//! | `value` | double | the number (NaN where it is undefined, e.g. a p-value of a degenerate test) |

use anyhow::Result;

use crate::config::Net;
use crate::table::{Column, Table};

pub const FILE: &str = "numbers.parquet";

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Numbers {
    pub rows: Vec<NumberRow>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct NumberRow {
    pub statistic: String,
    pub network: String,
    pub convention: String,
    pub value: f64,
}

impl Numbers {
    pub fn new() -> Self {
        Numbers::default()
    }

    /// Adds one number; `convention` is `"paper"`, `"modern"` or `""` (both agree).
    pub fn push(&mut self, statistic: &str, network: Option<Net>, convention: &str, value: f64) {
        self.rows.push(NumberRow {
            statistic: statistic.to_string(),
            network: network.map(|n| n.as_str().to_string()).unwrap_or_default(),
            convention: convention.to_string(),
            value,
        });
    }

    pub fn table(&self) -> Table {
        Table::new()
            .with(
                "statistic",
                Column::Str(self.rows.iter().map(|r| r.statistic.clone()).collect()),
            )
            .with(
                "network",
                Column::Str(self.rows.iter().map(|r| r.network.clone()).collect()),
            )
            .with(
                "convention",
                Column::Str(self.rows.iter().map(|r| r.convention.clone()).collect()),
            )
            .with(
                "value",
                Column::F64(self.rows.iter().map(|r| r.value).collect()),
            )
    }

    pub fn from_table(t: &Table) -> Result<Numbers> {
        let (s, n, c) = (
            t.strs("statistic")?,
            t.strs("network")?,
            t.strs("convention")?,
        );
        let v = match t.column("value")? {
            Column::F64(v) => v.clone(),
            _ => anyhow::bail!("numbers table: `value` must be double"),
        };
        Ok(Numbers {
            rows: (0..v.len())
                .map(|i| NumberRow {
                    statistic: s[i].clone(),
                    network: n[i].clone(),
                    convention: c[i].clone(),
                    value: v[i],
                })
                .collect(),
        })
    }

    /// Every value of `statistic` for the stored network name (`""` for none) and `convention`, in
    /// row order: one per seed in an ensemble's per-seed table.
    pub fn values(&self, statistic: &str, network: &str, convention: &str) -> Vec<f64> {
        self.rows
            .iter()
            .filter(|r| {
                r.statistic == statistic && r.network == network && r.convention == convention
            })
            .map(|r| r.value)
            .collect()
    }

    /// The value of `statistic` for `network` and `convention`, if present.
    pub fn get(&self, statistic: &str, network: Option<Net>, convention: &str) -> Option<f64> {
        let net = network.map(|n| n.as_str()).unwrap_or("");
        self.rows
            .iter()
            .find(|r| r.statistic == statistic && r.network == net && r.convention == convention)
            .map(|r| r.value)
    }
}
