//! `NUMBERS.csv`: every reported number, one per line, sorted — so that `git diff` of a change shows
//! the numbers it moved, line by line.
//!
//! | column | meaning |
//! |---|---|
//! | `instance` | the stage instance that reports it: `stability[anisotropic]`, `ensemble`, `sweep[anisotropy]` |
//! | `point` | a sweep's point and its axis values (`p2: network.anisotropic.shift_grid_units=2`); empty elsewhere |
//! | `statistic` | the statistic; for the ensemble and the sweeps `<statistic>:<field>` (`fano_mean:mean`, `:sd`, `:ci95_low`, `:ci95_high`, `:n`, the sweep's p-values) |
//! | `network` | `anisotropic`, `random`, or empty for a between-network number |
//! | `convention` | `paper`, `modern`, or empty where both agree |
//! | `value` | the float64, printed so that it parses back to the same bits (`NaN`, `inf` where so) |
//! | `paper` | the value the paper printed, where REPORT.md shows one, with its source: `0.80 (paper)`; several rows of one number are joined by `; ` |
//! | `verdict` | REPORT.md's verdict for each of those rows, in the same order |
//!
//! Wall-clock timings are not in it (TIMINGS.md has them).

use anyhow::{bail, Context, Result};

/// The header line, which also identifies the file's schema.
pub const HEADER: [&str; 8] = [
    "instance",
    "point",
    "statistic",
    "network",
    "convention",
    "value",
    "paper",
    "verdict",
];

/// One reported number.
#[derive(Clone, Debug, PartialEq)]
pub struct NumberLine {
    pub instance: String,
    pub point: String,
    pub statistic: String,
    pub network: String,
    pub convention: String,
    pub value: f64,
    pub paper: String,
    pub verdict: String,
}

/// What identifies a line: everything but the value, the paper's value and the verdict.
pub type LineKey = (String, String, String, String, String);

impl NumberLine {
    pub fn key(&self) -> LineKey {
        (
            self.instance.clone(),
            self.point.clone(),
            self.statistic.clone(),
            self.network.clone(),
            self.convention.clone(),
        )
    }

    /// A sweep's line (instance `sweep[NAME]`).
    pub fn is_sweep(&self) -> bool {
        self.instance.starts_with("sweep[")
    }
}

/// The shortest decimal that parses back to the same float64 (Rust's `{:?}`: `0.1`, `1e-85`,
/// `NaN`, `inf`).
pub fn format_value(v: f64) -> String {
    format!("{v:?}")
}

/// The file's text: the header and `lines` in the order given.
pub fn to_csv(lines: &[NumberLine]) -> Result<String> {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(HEADER)?;
    for l in lines {
        w.write_record([
            l.instance.as_str(),
            &l.point,
            &l.statistic,
            &l.network,
            &l.convention,
            &format_value(l.value),
            &l.paper,
            &l.verdict,
        ])?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// Parses a numbers file; errors name `origin`, the line and what was expected.
pub fn parse(text: &str, origin: &str) -> Result<Vec<NumberLine>> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let header = r
        .headers()
        .with_context(|| format!("{origin}: cannot read the header line"))?
        .clone();
    if header.iter().ne(HEADER) {
        bail!(
            "{origin} is not a numbers file: expected the header `{}`, found `{}`",
            HEADER.join(","),
            header.iter().collect::<Vec<_>>().join(",")
        );
    }
    let mut out = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.with_context(|| format!("{origin}: line {line}"))?;
        if rec.len() != HEADER.len() {
            bail!(
                "{origin}: line {line} has {} fields, expected {}",
                rec.len(),
                HEADER.len()
            );
        }
        let value: f64 = rec[5].parse().with_context(|| {
            format!("{origin}: line {line}: value `{}` is not a number", &rec[5])
        })?;
        out.push(NumberLine {
            instance: rec[0].to_string(),
            point: rec[1].to_string(),
            statistic: rec[2].to_string(),
            network: rec[3].to_string(),
            convention: rec[4].to_string(),
            value,
            paper: rec[6].to_string(),
            verdict: rec[7].to_string(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(instance: &str, statistic: &str, value: f64) -> NumberLine {
        NumberLine {
            instance: instance.into(),
            point: String::new(),
            statistic: statistic.into(),
            network: "anisotropic".into(),
            convention: String::new(),
            value,
            paper: "0.0284 ± 0.0114, n = 21".into(),
            verdict: "within tolerance".into(),
        }
    }

    #[test]
    fn values_round_trip_to_the_same_bits() {
        let values = [
            0.1,
            1.0 / 3.0,
            1e-85,
            -2.5e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            5e-324,
        ];
        let lines: Vec<NumberLine> = values.iter().map(|&v| line("a", "x", v)).collect();
        let text = to_csv(&lines).unwrap();
        let back = parse(&text, "test").unwrap();
        for (a, b) in lines.iter().zip(&back) {
            assert_eq!(a.value.to_bits(), b.value.to_bits(), "{}", a.value);
            assert_eq!(a.paper, b.paper);
        }
        assert!(
            text.starts_with("instance,point,statistic,network,convention,value,paper,verdict\n")
        );
        // A comma inside a field is quoted, and the file is one line per number.
        assert_eq!(text.lines().count(), values.len() + 1);
        assert!(text.contains("\"0.0284 ± 0.0114, n = 21\""));
    }

    #[test]
    fn another_schema_is_named() {
        let e = parse("statistic,value\nx,1\n", "old.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("old.csv is not a numbers file"), "{e}");
        assert!(e.contains("found `statistic,value`"), "{e}");
        let bad = format!("{}\na,,x,,,one,,\n", HEADER.join(","));
        let e = format!("{:#}", parse(&bad, "n.csv").unwrap_err());
        assert!(
            e.contains("n.csv: line 2: value `one` is not a number"),
            "{e}"
        );
    }
}
