//! REPORT.md is generated from the numbers: its numeric columns are pinned by a snapshot, every row
//! is computed, and the published file equals the stage's artifact.

mod common;
use common::*;

use aniso::table::read_parquet;

#[test]
fn report_rows_are_computed_and_pinned() {
    let ws = Workspace::new(&[]);
    let out = ws.aniso(&["all"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let dir = ws.artifact_dir("report");
    let (t, _) = read_parquet(&dir.join("summary.parquet")).unwrap();
    let report = std::fs::read_to_string(ws.path().join("REPORT.md")).unwrap();
    assert_eq!(
        report,
        std::fs::read_to_string(dir.join("REPORT.md")).unwrap(),
        "published REPORT.md differs from the artifact"
    );

    let quantity = t.strs("quantity").unwrap();
    let network = t.strs("network").unwrap();
    let source = t.strs("source").unwrap();
    let convention = t.strs("convention").unwrap();
    let printed = t.strs("paper_printed").unwrap();
    let verdict = t.strs("verdict").unwrap();
    let ours = match t.column("ours").unwrap() {
        aniso::table::Column::OptF64(v) => v.clone(),
        _ => panic!("ours must be nullable double"),
    };
    let mut rows = Vec::new();
    for i in 0..quantity.len() {
        let value = ours[i]
            .unwrap_or_else(|| panic!("row `{}` ({}) is not computed", quantity[i], network[i]));
        // Four significant digits: far above summation noise, enough to catch any real change.
        rows.push(format!(
            "{} | {} | {} | {} | paper {} | ours {:.3e} | {}",
            quantity[i], network[i], source[i], convention[i], printed[i], value, verdict[i]
        ));
        assert!(
            report.contains(&printed[i]),
            "REPORT.md lacks the printed value {}",
            printed[i]
        );
    }
    insta::with_settings!({ snapshot_path => "../snapshots" }, {
        insta::assert_snapshot!("report_rows", rows.join("\n"));
    });
}
