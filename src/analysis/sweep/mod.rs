//! A parameter sweep's numbers: which metrics it reports ([`METRICS`], each from a chain stage's
//! numbers, the chain's spikes or its read-out fits), their summary per point (mean, SD, 95 % CI,
//! and the comparisons of [`compare`] with q-values over the sweep) and its section of SWEEPS.md,
//! written by stated rules ([`rules`]). The `sweep[NAME]` stage (`crate::stages::sweep`)
//! collects the chains and writes them.

pub mod compare;
mod drive;
mod markdown;
mod sentences;
mod summary;

pub use drive::{drive_section, silent_drive_sentence};
pub use markdown::{parse_sweeps_markdown, section, series, sweeps_markdown};
pub use sentences::{
    cannot_decide, median_range, rules, sentence, sig, sig_distinct, test_note, SHOWN_CONVENTION,
};
pub use summary::summarise_points;
pub use summary::{
    activity_values, drive_values, interpolation_flag, interpolation_values, metric, metric_values,
    DriveSource, LstsqFit, Metric, MetricKind, MetricRow, SummaryRow, FAMILIES, METRICS, SILENT,
    WEIGHT_ROUNDING,
};
