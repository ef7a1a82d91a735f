//! `summary.parquet`: every REPORT.md row as data (schema in docs/artifacts.md).

use super::rows::{Evaluated, NOT_YET_COMPUTED};
use crate::numbers::FILE as NUMBERS;
use crate::table::{Column, Table};

pub fn summary_table(rows: &[Evaluated]) -> Table {
    let strs = |f: &dyn Fn(&Evaluated) -> String| Column::Str(rows.iter().map(f).collect());
    let opt = |f: &dyn Fn(&Evaluated) -> Option<f64>| Column::OptF64(rows.iter().map(f).collect());
    let cell = |f: fn(&super::rows::EnsembleCell) -> f64| {
        Column::OptF64(rows.iter().map(|r| r.ensemble.cell().map(f)).collect())
    };
    Table::new()
        .with("section", strs(&|r| r.row.section.clone()))
        .with("quantity", strs(&|r| r.row.label.clone()))
        .with("network", strs(&|r| r.row.network.clone()))
        .with("source", strs(&|r| r.row.source.clone()))
        .with("statistic", strs(&|r| r.row.statistic.clone()))
        .with("convention", strs(&|r| r.row.convention.clone()))
        .with("artifact", strs(&|r| r.from.file(NUMBERS)))
        .with("paper_printed", strs(&|r| r.row.printed.clone()))
        .with(
            "paper_value",
            Column::F64(rows.iter().map(|r| r.row.printed_value().value()).collect()),
        )
        .with("ours", opt(&|r| r.ours))
        .with("ensemble_mean", cell(|e| e.mean))
        .with("ensemble_sd", cell(|e| e.sd))
        .with("ensemble_ci95_low", cell(|e| e.ci95.0))
        .with("ensemble_ci95_high", cell(|e| e.ci95.1))
        .with(
            "ensemble_n",
            Column::U32(
                rows.iter()
                    .map(|r| r.ensemble.cell().map_or(0, |e| e.n))
                    .collect(),
            ),
        )
        .with("ensemble_z", opt(&|r| r.ensemble.cell().and_then(|e| e.z)))
        .with(
            "ensemble_note",
            strs(&|r| r.ensemble.note().unwrap_or_default()),
        )
        .with(
            "verdict",
            strs(&|r| {
                r.verdict
                    .map_or(NOT_YET_COMPUTED, |v| v.label())
                    .to_string()
            }),
        )
}
