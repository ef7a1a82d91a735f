//! REPORT.md: every number of the paper beside ours, with a verdict computed by a stated rule.
//!
//! * [`paper`] — `data/paper_values.toml`, the paper's (and the notebook's) printed numbers as data
//! * [`verdict`] — the rule and the parsing of printed values
//! * [`ensemble`] — the seed-ensemble stage
//! * [`stage`], [`render`] — the `report` stage and its Markdown
pub mod ensemble;
pub mod paper;
pub mod render;
pub mod stage;
pub mod verdict;
