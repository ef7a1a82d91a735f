//! One row of REPORT.md, evaluated: our value and the artifact it came from, the verdict, and the
//! seed ensemble's numbers for it — or why there are none.

use anyhow::{bail, Result};

use super::paper::Row;
use super::source::Source;
use super::verdict::{verdict, Scale, Verdict};
use crate::config::{Config, Net};
use crate::numbers::Numbers;
use crate::stats::summary::summarise;
use crate::table::{Column, Table};

/// Fewer seeds than this and the report gives no z for the row: an SD of two values says little.
pub const MIN_SEEDS_FOR_Z: usize = 3;

/// Marks a number the pipeline should produce and did not (reserved for exactly that).
pub const NOT_YET_COMPUTED: &str = "not yet computed";

#[derive(Clone, Debug)]
pub struct Evaluated {
    pub row: Row,
    /// Our value on the paper's networks (`None`: not yet computed).
    pub ours: Option<f64>,
    /// The stage instance whose `numbers.parquet` holds (or should hold) our value.
    pub from: Source,
    pub verdict: Option<Verdict>,
    pub ensemble: Ensemble,
}

/// The ensemble column of a row.
#[derive(Clone, Debug)]
pub enum Ensemble {
    Cell(EnsembleCell),
    /// The ensemble ran, but the number is undefined (NaN) on every seed.
    Undefined,
    /// The row's stage is not part of the seed ensemble, and this says why.
    NotEnsembled(String),
    /// `ensemble.seeds = 0`.
    Off,
    /// The ensemble ran and should hold the number but does not.
    Missing,
}

impl Ensemble {
    /// What REPORT.md and `summary.parquet` say where there are no ensemble numbers.
    pub fn note(&self) -> Option<String> {
        match self {
            Ensemble::Cell(_) => None,
            Ensemble::Undefined => Some("undefined on every seed (n = 0)".into()),
            Ensemble::NotEnsembled(why) => Some(why.clone()),
            Ensemble::Off => Some("no ensemble (`ensemble.seeds = 0`)".into()),
            Ensemble::Missing => Some(NOT_YET_COMPUTED.into()),
        }
    }

    pub fn cell(&self) -> Option<&EnsembleCell> {
        match self {
            Ensemble::Cell(c) => Some(c),
            _ => None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct EnsembleCell {
    pub n: u32,
    pub mean: f64,
    pub sd: f64,
    pub ci95: (f64, f64),
    /// The finite per-seed values, sorted (p-value rows show their median and range).
    pub values: Vec<f64>,
    /// Where our value lies in the per-seed distribution: (ours − mean) / SD over the seeds, on
    /// log10 values for p-value rows; `None` with fewer than [`MIN_SEEDS_FOR_Z`] seeds or SD 0.
    pub z: Option<f64>,
    /// Seeds whose value is below ours.
    pub seeds_below: usize,
}

/// Why a stage kind's numbers are never in the seed ensemble; `None` for kinds that should be.
pub fn not_ensembled_reason(kind: &str, cfg: &Config) -> Option<String> {
    match kind {
        "nest_comparison" => Some(format!(
            "not ensembled: its {n} networks and {n} input locations are its own ensemble",
            n = cfg.nest.runs
        )),
        "figures_static" => Some("not ensembled: the illustration run of Fig. 2C".into()),
        _ => None,
    }
}

/// `sources`: every paper-run stage instance the report reads, with its numbers (empty when it
/// wrote none). `ensemble`: `ensemble_summary.parquet` and the per-seed numbers, when it ran.
pub fn evaluate(
    row: &Row,
    sources: &[(Source, Numbers)],
    ensemble: Option<(&Table, &Numbers)>,
    cfg: &Config,
) -> Result<Evaluated> {
    let kind = row.stage.as_str();
    let net = Net::parse(&row.network);
    let found = sources
        .iter()
        .filter(|(s, _)| s.kind == kind)
        .find_map(|(s, n)| {
            n.get(&row.statistic, net, &row.convention)
                .map(|v| (s.clone(), v))
        });
    let (from, ours) = match found {
        Some((id, v)) => (id, Some(v)),
        None => (expected_source(kind, net, sources), None),
    };
    let verdict =
        ours.map(|x| verdict(&row.printed_value(), x, row.tol, row.scale(), row.reference));
    let cell = match ensemble {
        Some((summary, per_seed)) => ensemble_cell(summary, per_seed, row, ours)?,
        None => None,
    };
    // Numbers the ensemble holds are shown even for a kind with a reason not to ensemble it.
    let ensemble = match (cell, not_ensembled_reason(kind, cfg), ensemble) {
        (Some(e), _, _) => e,
        (None, Some(why), _) => Ensemble::NotEnsembled(why),
        (None, None, None) => Ensemble::Off,
        (None, None, Some(_)) => Ensemble::Missing,
    };
    Ok(Evaluated {
        row: row.clone(),
        ours,
        from,
        verdict,
        ensemble,
    })
}

/// The instance a missing number should have come from: the row's network's, else the kind's one.
fn expected_source(kind: &str, net: Option<Net>, sources: &[(Source, Numbers)]) -> Source {
    let of_kind = || sources.iter().map(|(s, _)| s).filter(|s| s.kind == kind);
    of_kind()
        .find(|s| s.net == net)
        .or_else(|| of_kind().find(|s| s.net.is_none()))
        .or_else(|| of_kind().next())
        .cloned()
        .unwrap_or_else(|| Source::new(kind, net))
}

fn ensemble_cell(
    t: &Table,
    per_seed: &Numbers,
    row: &Row,
    ours: Option<f64>,
) -> Result<Option<Ensemble>> {
    let (s, n, c) = (
        t.strs("statistic")?,
        t.strs("network")?,
        t.strs("convention")?,
    );
    let Some(i) = (0..s.len())
        .find(|&i| s[i] == row.statistic && n[i] == row.network && c[i] == row.convention)
    else {
        return Ok(None);
    };
    let f = |name: &str| -> Result<f64> {
        match t.column(name)? {
            Column::F64(v) => Ok(v[i]),
            _ => bail!("ensemble_summary: `{name}` must be double"),
        }
    };
    let count = t.u32s("n")?[i];
    if count == 0 {
        return Ok(Some(Ensemble::Undefined));
    }
    let mut values = per_seed.values(&row.statistic, &row.network, &row.convention);
    values.retain(|v| v.is_finite());
    values.sort_by(f64::total_cmp);
    let (z, seeds_below) = match ours {
        Some(o) => (
            z_score(o, &values, row.scale()),
            values.iter().filter(|&&v| v < o).count(),
        ),
        None => (None, 0),
    };
    Ok(Some(Ensemble::Cell(EnsembleCell {
        n: count,
        mean: f("mean")?,
        sd: f("sd")?,
        ci95: (f("ci95_low")?, f("ci95_high")?),
        values,
        z,
        seeds_below,
    })))
}

/// (ours − mean) / SD over the seeds, on log10 values for p-value rows.
pub fn z_score(ours: f64, values: &[f64], scale: Scale) -> Option<f64> {
    let tf = |x: f64| match scale {
        Scale::Log => x.log10(),
        Scale::Linear => x,
    };
    let v: Vec<f64> = values
        .iter()
        .map(|&x| tf(x))
        .filter(|x| x.is_finite())
        .collect();
    let o = tf(ours);
    if v.len() < MIN_SEEDS_FOR_Z || !o.is_finite() {
        return None;
    }
    let s = summarise(&v);
    (s.sd > 0.0).then(|| (o - s.mean) / s.sd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_on_the_row_scale() {
        // mean 2, SD 1
        assert_eq!(z_score(4.0, &[1.0, 2.0, 3.0], Scale::Linear), Some(2.0));
        // log10: 1e-1, 1e-2, 1e-3 → −1, −2, −3 (mean −2, SD 1); 1e-5 → −5, z = −3
        let z = z_score(1e-5, &[1e-1, 1e-2, 1e-3], Scale::Log).unwrap();
        assert!((z + 3.0).abs() < 1e-12, "{z}");
        // too few seeds, or no spread
        assert_eq!(z_score(4.0, &[1.0, 2.0], Scale::Linear), None);
        assert_eq!(z_score(4.0, &[1.0, 1.0, 1.0], Scale::Linear), None);
    }
}
