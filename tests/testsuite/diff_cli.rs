//! `aniso diff` end to end, in a git repository of its own: the numbers and figures a commit moves,
//! as text and as one Markdown table, `--fail-on`, and the errors for an unknown revision, a
//! revision without the file and a file of another schema.

use crate::common::*;

use std::process::Command;

fn git(ws: &Workspace, args: &[&str]) {
    let out = Command::new("git")
        .arg("-C")
        .arg(ws.path())
        .args([
            "-c",
            "user.name=t",
            "-c",
            "user.email=t@t",
            "-c",
            "commit.gpgsign=false",
        ])
        .args(args)
        .output()
        .expect("git");
    assert!(
        out.status.success(),
        "git {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

const HEADER: &str = "instance,point,statistic,network,convention,value,paper,verdict\n";

#[test]
fn diff_names_the_moved_number_its_verdict_and_the_figure() {
    let ws = Workspace::new(&[]);
    std::fs::create_dir_all(ws.path().join("figures")).unwrap();
    std::fs::write(ws.path().join("figures/fig5A.png"), b"old").unwrap();
    std::fs::write(ws.path().join("figures/fig6.png"), b"same").unwrap();
    let before = format!(
        "{HEADER}stability[anisotropic],,fano_mean,anisotropic,,0.8218,0.82 (paper),exact\n\
         stability[random],,fano_mean,random,,0.7677,0.77 (paper),exact\n\
         readout[random],,nrmse_mean_generalisation_pool,random,,NaN,,\n"
    );
    std::fs::write(ws.path().join("NUMBERS.csv"), &before).unwrap();
    git(&ws, &["init", "-q"]);
    git(&ws, &["add", "-A"]);
    git(&ws, &["commit", "-q", "-m", "before"]);

    // Unchanged: nothing to report, and --fail-on any passes.
    let out = ws.aniso(&["diff", "--fail-on", "any"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stdout(&out).starts_with("HEAD → working tree: 0 number(s) changed"),
        "{}",
        stdout(&out)
    );

    // One number moves (and its verdict), one figure is redrawn.
    let after = before.replace(
        "0.8218,0.82 (paper),exact",
        "0.8312,0.82 (paper),within tolerance",
    );
    std::fs::write(ws.path().join("NUMBERS.csv"), &after).unwrap();
    std::fs::write(ws.path().join("figures/fig5A.png"), b"new").unwrap();
    let out = ws.aniso(&["diff", "HEAD"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.starts_with("HEAD → working tree: 1 number(s) changed, 0 added, 0 removed; 1 verdict(s) changed; 1 figure file(s) differ"), "{text}");
    assert!(
        text.contains("0.8218")
            && text.contains("0.8312")
            && text.contains("exact → within tolerance"),
        "{text}"
    );
    assert!(
        !text.contains("stability[random]") && !text.contains("fig6"),
        "{text}"
    );

    let md = stdout(&ws.aniso(&["diff", "HEAD", "--md"]));
    let lines: Vec<&str> = md.lines().collect();
    assert_eq!(
        lines.len(),
        4,
        "one table: header, rule, the number, the figure:\n{md}"
    );
    assert!(
        lines.iter().all(|l| l.starts_with('|') && l.ends_with('|')),
        "{md}"
    );
    assert!(
        lines[2].contains("`stability[anisotropic]`")
            && lines[2].contains("| 0.8218 | 0.8312 | +1.144% | exact → within tolerance |"),
        "{md}"
    );
    assert!(lines[3].contains("`figures/fig5A.png`"), "{md}");

    // --fail-on: a verdict moved, so both conditions are met (exit status 1, not an error).
    assert_eq!(
        ws.aniso(&["diff", "--fail-on", "verdict"]).status.code(),
        Some(1)
    );
    assert_eq!(
        ws.aniso(&["diff", "--fail-on", "any"]).status.code(),
        Some(1)
    );
    // Within a tolerance the value no longer counts, the verdict still does.
    let out = stdout(&ws.aniso(&["diff", "--rtol", "0.05"]));
    assert!(out.contains("1 number(s) changed"), "{out}");

    // Two numbers files given as paths: figures are not compared.
    std::fs::write(ws.path().join("old.csv"), &before).unwrap();
    let out = stdout(&ws.aniso(&["diff", "old.csv", "NUMBERS.csv"]));
    assert!(out.contains("figures not compared"), "{out}");

    // Errors name what was wrong, with exit status 2.
    let out = ws.aniso(&["diff", "no-such-revision"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("`no-such-revision` is neither a numbers file nor a git revision"),
        "{}",
        stderr(&out)
    );
    std::fs::write(ws.path().join("other.csv"), "statistic,value\nx,1\n").unwrap();
    let out = ws.aniso(&["diff", "other.csv", "NUMBERS.csv"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("other.csv is not a numbers file: expected the header"),
        "{}",
        stderr(&out)
    );
    git(&ws, &["rm", "-q", "--cached", "NUMBERS.csv"]);
    git(&ws, &["commit", "-q", "-m", "without"]);
    let out = ws.aniso(&["diff", "HEAD"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("revision `HEAD` has no NUMBERS.csv"),
        "{}",
        stderr(&out)
    );
}
