//! REPORT.md: every number of the paper beside ours, with a verdict computed by a stated rule.
//!
//! * [`paper`] — `data/paper_values.toml`, the paper's (and the notebook's) printed numbers as data,
//!   compiled in
//! * [`verdict`] — the rule and the parsing of printed values
//! * [`source`] — the stage instances the report reads, as plain names, and where files live
//! * [`rows`] — one evaluated row: our value, its source, its verdict, its ensemble cell
//! * [`findings`] — the summary at the top: verdict counts and findings, each by a stated rule
//! * [`format`](mod@format) — how numbers and networks are printed
//! * [`render`], [`summary`] — the Markdown and `summary.parquet`
//!
//! The `report` and `ensemble` stages (`crate::stages`) read the numbers and call these.
pub mod findings;
pub mod format;
pub mod paper;
pub mod render;
pub mod rows;
pub mod source;
pub mod summary;
pub mod verdict;
