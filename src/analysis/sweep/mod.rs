//! A parameter sweep's numbers: which metrics it reports ([`METRICS`], each from a chain stage's
//! `numbers.parquet`), their summary per point (mean, SD, 95 % CI, tests against the default point
//! and the random control) and its section of SWEEPS.md, written by stated rules ([`RULES`]).
//! The `sweep[NAME]` stage (`crate::stages::sweep`) collects the chains and writes them.

mod markdown;
mod summary;

pub use markdown::{median_range, parse_sweeps_markdown, section, sig, sweeps_markdown, RULES};
pub use summary::{metric, metric_values, summarise_points, MetricRow, SummaryRow, METRICS};
