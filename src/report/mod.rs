//! REPORT.md: every number of the paper beside ours, with a verdict computed by a stated rule.
//!
//! * [`paper`] — `data/paper_values.toml`, the paper's (and the notebook's) printed numbers as data,
//!   compiled in
//! * [`verdict`] — the rule and the parsing of printed values
//! * [`ensemble`] — the seed-ensemble stage
//! * [`rows`] — one evaluated row: our value, its artifact, its verdict, its ensemble cell
//! * [`findings`] — the summary at the top: verdict counts and findings, each by a stated rule
//! * [`artifact`] — how the report names an artifact and where a reader finds it
//! * [`stage`], [`render`], [`summary`] — the `report` stage, its Markdown and `summary.parquet`
pub mod artifact;
pub mod ensemble;
pub mod findings;
pub mod paper;
pub mod render;
pub mod rows;
pub mod stage;
pub mod summary;
pub mod verdict;
