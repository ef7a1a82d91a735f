//! docs/model.md §12's table of the drive against the network's side, one row per size rule,
//! side and network, quoted from the size sweeps' lines of `NUMBERS.csv`
//! (`drive_<pair>_relative_to_side_60:mean`), so that the document says what the committed
//! numbers say. `aniso sweep` rewrites it between [`START`] and [`END`] in `paths.model_path`.

use std::collections::BTreeMap;
use std::fmt::Write;

use super::numbers_file::NumberLine;
use crate::config::size::DRIVE_PAIRS;

pub const START: &str = "<!-- drive-table:start -->";
pub const END: &str = "<!-- drive-table:end -->";

/// The axes that make a size rule, as the table's columns show them.
pub const RULE_KEYS: [(&str, &str); 6] = [
    ("size.rule", "rule"),
    ("size.perlin", "Perlin"),
    ("size.weights", "weights"),
    ("size.duplicates", "repeats"),
    ("size.input", "input"),
    ("network.anisotropic.shift_grid_units", "shift"),
];

/// `size.side=60; size.rule=full_model` → {size.side: 60, size.rule: full_model}.
fn axis_values(point: &str) -> BTreeMap<&str, &str> {
    let values = point.split_once(": ").map_or("", |(_, v)| v);
    values
        .split("; ")
        .filter_map(|kv| kv.split_once('='))
        .collect()
}

/// The table, from the lines of every size sweep (those whose points set `size.side`), in the
/// order the sweeps come in `lines`' instances as listed by `sweeps`; `defaults` gives a rule
/// key's value where a sweep does not set it (the base config's). A (rule, side, network) that
/// two sweeps share is shown once, from the first.
pub fn drive_table(
    lines: &[NumberLine],
    sweeps: &[String],
    defaults: &BTreeMap<&str, String>,
) -> String {
    // (rule values, side, network) → (sweep, pair → relative drive).
    type Row = (String, BTreeMap<&'static str, f64>);
    let mut rows: Vec<((Vec<String>, u32, String), Row)> = Vec::new();
    for sweep in sweeps {
        let instance = format!("sweep[{sweep}]");
        for l in lines.iter().filter(|l| l.instance == instance) {
            let values = axis_values(&l.point);
            let Some(side) = values.get("size.side").and_then(|s| s.parse::<u32>().ok()) else {
                continue;
            };
            let Some(pair) = DRIVE_PAIRS
                .iter()
                .map(|(p, _)| *p)
                .find(|p| l.statistic == format!("drive_{p}_relative_to_side_60:mean"))
            else {
                continue;
            };
            let rule: Vec<String> = RULE_KEYS
                .iter()
                .map(|(k, _)| {
                    values
                        .get(k)
                        .map(|v| v.to_string())
                        .or_else(|| defaults.get(k).cloned())
                        .unwrap_or_default()
                })
                .collect();
            let key = (rule, side, l.network.clone());
            match rows.iter_mut().find(|(k, _)| *k == key) {
                Some((_, (from, v))) if from == sweep => {
                    v.insert(pair, l.value);
                }
                Some(_) => {}
                None => rows.push((key, (sweep.clone(), BTreeMap::from([(pair, l.value)])))),
            }
        }
    }
    // Rules in the order their first sweep comes, then side, then network.
    let first: Vec<Vec<String>> = rows.iter().fold(Vec::new(), |mut acc, ((r, _, _), _)| {
        if !acc.contains(r) {
            acc.push(r.clone());
        }
        acc
    });
    rows.sort_by_key(|((r, side, net), _)| (first.iter().position(|x| x == r), *side, net.clone()));
    let mut out = String::new();
    let heads: Vec<&str> = RULE_KEYS.iter().map(|(_, h)| *h).collect();
    let pairs: Vec<&str> = DRIVE_PAIRS.iter().map(|(_, h)| *h).collect();
    let _ = writeln!(
        out,
        "| {} | side | network | {} | sweep |",
        heads.join(" | "),
        pairs.join(" | ")
    );
    let _ = writeln!(out, "|{}", "---|".repeat(heads.len() + pairs.len() + 3));
    for ((rule, side, net), (sweep, v)) in &rows {
        let cells: Vec<String> = DRIVE_PAIRS
            .iter()
            .map(|(p, _)| v.get(p).map_or("".into(), |x| format!("{x:.3}")))
            .collect();
        let _ = writeln!(
            out,
            "| {} | {side} | {net} | {} | `{sweep}` |",
            rule.join(" | "),
            cells.join(" | ")
        );
    }
    out
}

/// `doc` with the text between its markers replaced by `table`; `None` without the markers.
pub fn with_drive_table(doc: &str, table: &str) -> Option<String> {
    let start = doc.find(START)? + START.len();
    let end = start + doc[start..].find(END)?;
    Some(format!("{}\n{table}{}", &doc[..start], &doc[end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(instance: &str, point: &str, statistic: &str, network: &str, value: f64) -> NumberLine {
        NumberLine {
            instance: instance.into(),
            point: point.into(),
            statistic: statistic.into(),
            network: network.into(),
            convention: String::new(),
            value,
            paper: String::new(),
            verdict: String::new(),
        }
    }

    #[test]
    fn one_row_per_rule_side_and_network_from_the_first_sweep_that_has_it() {
        let p60 = "p0: size.side=60; size.rule=full_model";
        let p120 = "p1: size.side=120; size.rule=full_model";
        let lines = vec![
            line(
                "sweep[a]",
                p60,
                "drive_EE_relative_to_side_60:mean",
                "anisotropic",
                1.0,
            ),
            line(
                "sweep[a]",
                p120,
                "drive_EE_relative_to_side_60:mean",
                "anisotropic",
                0.775,
            ),
            line(
                "sweep[a]",
                p120,
                "drive_EE_relative_to_side_60:sd",
                "anisotropic",
                0.01,
            ),
            line(
                "sweep[a]",
                p120,
                "drive_input_E_relative_to_side_60:mean",
                "anisotropic",
                1.0,
            ),
            // The same rule and side in a later sweep: not shown again.
            line(
                "sweep[b]",
                p120,
                "drive_EE_relative_to_side_60:mean",
                "anisotropic",
                0.7,
            ),
            // Not a size sweep.
            line(
                "sweep[c]",
                "p0: protocol.omitted_per_trial=2",
                "drive_EE_relative_to_side_60:mean",
                "anisotropic",
                1.0,
            ),
        ];
        let defaults = BTreeMap::from([("size.weights", "per_draw".to_string())]);
        let t = drive_table(&lines, &["a".into(), "b".into(), "c".into()], &defaults);
        let body: Vec<&str> = t.lines().skip(2).collect();
        assert_eq!(body.len(), 2, "{t}");
        assert_eq!(
            body[1],
            "| full_model |  | per_draw |  |  |  | 120 | anisotropic | 0.775 |  |  |  | 1.000 | `a` |"
        );
        let doc = format!("a\n{START}\nold\n{END}\nb\n");
        assert_eq!(
            with_drive_table(&doc, "new\n").unwrap(),
            format!("a\n{START}\nnew\n{END}\nb\n")
        );
        assert!(with_drive_table("no markers", "x").is_none());
    }
}
