//! What a change moved: the numbers of two numbers files compared line by line (by their key),
//! and the figure files that differ, as text or as one Markdown table for a pull request.

use std::collections::BTreeMap;
use std::fmt::Write;

use super::numbers_file::{format_value, LineKey, NumberLine};

/// When a value counts as changed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// Any change of the float64 (NaN and NaN are equal).
    Exact,
    /// |new − old| > rtol·|old|; a change between finite and non-finite always counts.
    Relative(f64),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Change {
    Changed { old: NumberLine, new: NumberLine },
    Added(NumberLine),
    Removed(NumberLine),
}

impl Change {
    fn line(&self) -> &NumberLine {
        match self {
            Change::Changed { new, .. } => new,
            Change::Added(l) | Change::Removed(l) => l,
        }
    }

    /// Whether REPORT.md's verdict differs (a line with a verdict added or removed counts).
    pub fn verdict_changed(&self) -> bool {
        match self {
            Change::Changed { old, new } => old.verdict != new.verdict,
            Change::Added(l) | Change::Removed(l) => !l.verdict.is_empty(),
        }
    }
}

/// Everything that differs between two revisions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diff {
    /// In key order.
    pub changes: Vec<Change>,
    /// Figure files (paths as in the repository) that differ; `None`: not compared.
    pub figures: Option<Vec<String>>,
}

fn value_changed(old: f64, new: f64, tol: Tolerance) -> bool {
    if old.is_nan() && new.is_nan() {
        return false;
    }
    match tol {
        Tolerance::Exact => old.to_bits() != new.to_bits(),
        Tolerance::Relative(rtol) => {
            if !(old.is_finite() && new.is_finite()) {
                return old.to_bits() != new.to_bits();
            }
            (new - old).abs() > rtol * old.abs()
        }
    }
}

/// The lines of `b` that differ from `a` beyond `tol` (or whose verdict or paper value differs),
/// and the lines only one of them has.
pub fn compare(a: &[NumberLine], b: &[NumberLine], tol: Tolerance) -> Vec<Change> {
    let index = |lines: &[NumberLine]| -> BTreeMap<LineKey, NumberLine> {
        lines.iter().map(|l| (l.key(), l.clone())).collect()
    };
    let (a, b) = (index(a), index(b));
    let mut out = Vec::new();
    for (k, old) in &a {
        match b.get(k) {
            None => out.push((k.clone(), Change::Removed(old.clone()))),
            Some(new) => {
                if value_changed(old.value, new.value, tol)
                    || old.verdict != new.verdict
                    || old.paper != new.paper
                {
                    out.push((
                        k.clone(),
                        Change::Changed {
                            old: old.clone(),
                            new: new.clone(),
                        },
                    ));
                }
            }
        }
    }
    for (k, new) in &b {
        if !a.contains_key(k) {
            out.push((k.clone(), Change::Added(new.clone())));
        }
    }
    out.sort_by(|x, y| x.0.cmp(&y.0));
    out.into_iter().map(|(_, c)| c).collect()
}

/// (new − old) / |old| as a percentage: three decimals, or three significant digits below 0.01 %.
fn relative(old: f64, new: f64) -> String {
    if !(old.is_finite() && new.is_finite()) || old == 0.0 {
        return "—".into();
    }
    let r = (new - old) / old.abs() * 100.0;
    if r.abs() >= 0.01 || r == 0.0 {
        format!("{r:+.3}%")
    } else {
        format!("{r:+.2e}%")
    }
}

fn verdict_text(c: &Change) -> String {
    match c {
        Change::Changed { old, new } if old.verdict != new.verdict => {
            format!("{} → {}", or_dash(&old.verdict), or_dash(&new.verdict))
        }
        Change::Changed { new, .. } => new.verdict.clone(),
        Change::Added(l) => format!("— → {}", or_dash(&l.verdict)),
        Change::Removed(l) => format!("{} → —", or_dash(&l.verdict)),
    }
}

fn or_dash(s: &str) -> &str {
    if s.is_empty() {
        "—"
    } else {
        s
    }
}

/// One row of the printed table: change, instance, point, statistic, network, convention, old,
/// new, relative change, verdict.
fn cells(c: &Change) -> [String; 10] {
    let l = c.line();
    let (kind, old, new, rel) = match c {
        Change::Changed { old, new } => (
            "changed",
            format_value(old.value),
            format_value(new.value),
            relative(old.value, new.value),
        ),
        Change::Added(l) => ("added", "—".into(), format_value(l.value), "—".into()),
        Change::Removed(l) => ("removed", format_value(l.value), "—".into(), "—".into()),
    };
    [
        kind.into(),
        l.instance.clone(),
        l.point.clone(),
        l.statistic.clone(),
        l.network.clone(),
        l.convention.clone(),
        old,
        new,
        rel,
        verdict_text(c),
    ]
}

const COLUMNS: [&str; 10] = [
    "change",
    "instance",
    "point",
    "statistic",
    "network",
    "convention",
    "old",
    "new",
    "relative change",
    "verdict",
];

impl Diff {
    pub fn is_empty(&self) -> bool {
        self.changes.is_empty() && self.figures.as_ref().is_none_or(|f| f.is_empty())
    }

    pub fn verdicts_changed(&self) -> bool {
        self.changes.iter().any(Change::verdict_changed)
    }

    fn rows(&self) -> Vec<[String; 10]> {
        let mut rows: Vec<[String; 10]> = self.changes.iter().map(cells).collect();
        for f in self.figures.iter().flatten() {
            let mut r: [String; 10] = Default::default();
            r[0] = "figure".into();
            r[1] = f.clone();
            rows.push(r);
        }
        rows
    }

    /// A plain-text report: a summary line and an aligned table.
    pub fn text(&self, from: &str, to: &str) -> String {
        let mut out = String::new();
        let count = |k: &str| self.changes.iter().filter(|c| cells(c)[0] == k).count();
        let figures = match &self.figures {
            Some(f) => format!("{} figure file(s) differ", f.len()),
            None => "figures not compared (numbers files given as paths)".into(),
        };
        let _ = writeln!(
            out,
            "{from} → {to}: {} number(s) changed, {} added, {} removed; {} verdict(s) changed; {figures}",
            count("changed"),
            count("added"),
            count("removed"),
            self.changes.iter().filter(|c| c.verdict_changed()).count(),
        );
        let rows = self.rows();
        if rows.is_empty() {
            return out;
        }
        let mut widths: Vec<usize> = COLUMNS.iter().map(|c| c.chars().count()).collect();
        for r in &rows {
            for (w, cell) in widths.iter_mut().zip(r) {
                *w = (*w).max(cell.chars().count());
            }
        }
        let line = |cells: Vec<&str>| -> String {
            let padded: Vec<String> = cells
                .iter()
                .zip(&widths)
                .map(|(c, &w)| format!("{c:<w$}"))
                .collect();
            padded.join("  ").trim_end().to_string()
        };
        let _ = writeln!(out, "\n{}", line(COLUMNS.to_vec()));
        for r in &rows {
            let _ = writeln!(out, "{}", line(r.iter().map(String::as_str).collect()));
        }
        out
    }

    /// One Markdown table (for a pull request), or one sentence when nothing differs.
    pub fn markdown(&self, from: &str, to: &str) -> String {
        let rows = self.rows();
        if rows.is_empty() {
            let figures = if self.figures.is_some() {
                " or figure"
            } else {
                ""
            };
            return format!("No reported number{figures} changed ({from} → {to}).\n");
        }
        let esc = |s: &str| s.replace('|', "\\|");
        let mut out = String::new();
        let _ = writeln!(out, "| {} |", COLUMNS.join(" | "));
        let _ = writeln!(out, "|{}", "---|".repeat(COLUMNS.len()));
        for r in &rows {
            let cells: Vec<String> = r
                .iter()
                .enumerate()
                .map(|(i, c)| match i {
                    1 | 3 if !c.is_empty() => format!("`{}`", esc(c)),
                    _ => esc(c),
                })
                .collect();
            let _ = writeln!(out, "| {} |", cells.join(" | "));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn l(statistic: &str, value: f64, verdict: &str) -> NumberLine {
        NumberLine {
            instance: "stability[anisotropic]".into(),
            point: String::new(),
            statistic: statistic.into(),
            network: "anisotropic".into(),
            convention: String::new(),
            value,
            paper: "0.8".into(),
            verdict: verdict.into(),
        }
    }

    #[test]
    fn changed_added_and_removed_lines_in_key_order() {
        let a = [l("a", 1.0, "exact"), l("b", 2.0, ""), l("c", f64::NAN, "")];
        let b = [
            l("a", 1.0 + 1e-15, "within tolerance"),
            l("c", f64::NAN, ""),
            l("d", 4.0, ""),
        ];
        let c = compare(&a, &b, Tolerance::Exact);
        assert_eq!(c.len(), 3);
        assert!(
            matches!(&c[0], Change::Changed { old, new } if old.statistic == "a" && new.value == 1.0 + 1e-15)
        );
        assert!(matches!(&c[1], Change::Removed(x) if x.statistic == "b"));
        assert!(matches!(&c[2], Change::Added(x) if x.statistic == "d"));
        assert!(c[0].verdict_changed());
        assert_eq!(verdict_text(&c[0]), "exact → within tolerance");
        // Within a relative tolerance the value no longer counts, but the verdict still does.
        let c = compare(&a, &b, Tolerance::Relative(1e-9));
        assert_eq!(c.len(), 3);
        let same_verdict = [l("a", 1.0 + 1e-15, "exact")];
        assert!(compare(&a[..1], &same_verdict, Tolerance::Relative(1e-9)).is_empty());
        assert_eq!(compare(&a[..1], &same_verdict, Tolerance::Exact).len(), 1);
    }

    #[test]
    fn markdown_is_one_table() {
        let d = Diff {
            changes: compare(
                &[l("a", 0.5, "exact")],
                &[l("a", 0.6, "differs")],
                Tolerance::Exact,
            ),
            figures: Some(vec!["figures/fig5A.png".into()]),
        };
        let md = d.markdown("HEAD", "working tree");
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 4, "{md}");
        assert!(
            lines.iter().all(|l| l.starts_with('|') && l.ends_with('|')),
            "{md}"
        );
        assert!(
            lines[2].contains("| 0.5 | 0.6 | +20.000% | exact → differs |"),
            "{md}"
        );
        assert!(
            lines[3].starts_with("| figure | `figures/fig5A.png` |"),
            "{md}"
        );
        assert!(Diff::default()
            .markdown("a", "b")
            .starts_with("No reported number changed"));
        let text = d.text("HEAD", "working tree");
        assert!(text.starts_with("HEAD → working tree: 1 number(s) changed, 0 added, 0 removed; 1 verdict(s) changed; 1 figure file(s) differ"), "{text}");
    }
}
