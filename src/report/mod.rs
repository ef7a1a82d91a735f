//! REPORT.md: every number of the paper beside ours, with a verdict computed by a stated rule.
//!
//! * [`verdict`] — the rule and the parsing of printed values
pub mod ensemble;
pub mod verdict;
