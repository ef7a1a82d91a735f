//! Runs the statistics cases of `tests/vectors/stats/cases.json` (schema in its README) and
//! compares outputs with the expected values by the README's rule. `aniso stats-cases` is a thin
//! wrapper over [`run_cases`].

use super::{
    fano, fdr, floor, ks, levene, mannwhitney, metrics, pca, regression, savgol, ttest, wilcoxon,
    Alternative,
};
use anyhow::{anyhow, bail, Context};
use faer::Mat;
use serde::Serialize;
use serde_json::{json, Map, Value};

/// One computed case: the same output keys as the case's `expected`.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    pub id: String,
    pub kind: String,
    pub outputs: Map<String, Value>,
}

/// A case whose kind this module does not know.
#[derive(Debug, Clone, Serialize)]
pub struct SkippedCase {
    pub id: String,
    pub kind: String,
    pub reason: String,
}

/// The results document: `{"meta", "results", "skipped"}`.
#[derive(Debug, Clone, Serialize)]
pub struct CasesReport {
    pub meta: Value,
    pub results: Vec<CaseResult>,
    pub skipped: Vec<SkippedCase>,
}

/// The kinds [`run_cases`] computes.
pub const KNOWN_KINDS: &[&str] = &[
    "levene",
    "mannwhitneyu",
    "mannwhitneyu_legacy",
    "ttest_ind",
    "ks_2samp",
    "ks_2samp_legacy",
    "savgol_filter",
    "elastic_net",
    "ols",
    "pca_pc1",
    "fano",
    "fano_trials",
    "error_metrics",
    "nrmse_summary",
    "wilcoxon",
    "ttest_rel",
    "welch_ci",
    "paired_ci",
    "fdr_bh",
    "min_p_wilcoxon",
    "min_p_mannwhitney",
];

/// Computes every case of a cases document. Unknown kinds are listed in `skipped`; a malformed
/// case (missing or mistyped input, wrong shape, bad parameter value) is an error that names
/// the case id and the field.
pub fn run_cases(cases: &Value) -> anyhow::Result<CasesReport> {
    let list = cases
        .get("cases")
        .and_then(Value::as_array)
        .ok_or_else(|| anyhow!("cases document: top-level \"cases\" must be an array"))?;
    let mut results = Vec::new();
    let mut skipped = Vec::new();
    for (index, case) in list.iter().enumerate() {
        let id = case
            .get("id")
            .and_then(Value::as_str)
            .ok_or_else(|| anyhow!("case #{index}: \"id\" must be a string"))?
            .to_string();
        let kind = case
            .get("kind")
            .and_then(Value::as_str)
            .ok_or_else(|| anyhow!("case {id}: \"kind\" must be a string"))?
            .to_string();
        if !KNOWN_KINDS.contains(&kind.as_str()) {
            skipped.push(SkippedCase {
                id,
                reason: format!("unknown kind {kind:?}"),
                kind,
            });
            continue;
        }
        let ctx = Case::new(&id, case)?;
        let outputs = compute(&ctx, &kind).with_context(|| format!("case {id} (kind {kind})"))?;
        results.push(CaseResult { id, kind, outputs });
    }
    let meta = json!({
        "schema_version": 1,
        "source_meta": cases.get("meta").cloned().unwrap_or(Value::Null),
        "n_results": results.len(),
        "n_skipped": skipped.len(),
    });
    Ok(CasesReport {
        meta,
        results,
        skipped,
    })
}

/// Accessors that turn schema violations into errors naming the case and the field.
struct Case<'a> {
    id: &'a str,
    params: Map<String, Value>,
    inputs: &'a Map<String, Value>,
}

impl<'a> Case<'a> {
    fn new(id: &'a str, case: &'a Value) -> anyhow::Result<Self> {
        let params = match case.get("params") {
            None | Some(Value::Null) => Map::new(),
            Some(Value::Object(m)) => m.clone(),
            Some(_) => bail!("case {id}: \"params\" must be an object"),
        };
        let inputs = case
            .get("inputs")
            .and_then(Value::as_object)
            .ok_or_else(|| anyhow!("case {id}: \"inputs\" must be an object"))?;
        Ok(Self { id, params, inputs })
    }

    fn input(&self, key: &str) -> anyhow::Result<&'a Value> {
        self.inputs
            .get(key)
            .ok_or_else(|| anyhow!("case {}: missing input \"inputs.{key}\"", self.id))
    }

    fn numbers(&self, field: &str, v: &Value) -> anyhow::Result<Vec<f64>> {
        let arr = v
            .as_array()
            .ok_or_else(|| anyhow!("case {}: {field} must be an array of numbers", self.id))?;
        arr.iter()
            .enumerate()
            .map(|(i, e)| {
                e.as_f64().ok_or_else(|| {
                    anyhow!("case {}: {field}[{i}] must be a number, got {e}", self.id)
                })
            })
            .collect()
    }

    fn vector(&self, key: &str) -> anyhow::Result<Vec<f64>> {
        self.numbers(&format!("inputs.{key}"), self.input(key)?)
    }

    /// An array of numbers in which `null` stands for NaN (JSON has no NaN): missing p-values.
    fn vector_with_nan(&self, key: &str) -> anyhow::Result<Vec<f64>> {
        let field = format!("inputs.{key}");
        let arr = self.input(key)?.as_array().ok_or_else(|| {
            anyhow!(
                "case {}: {field} must be an array of numbers or null",
                self.id
            )
        })?;
        arr.iter()
            .enumerate()
            .map(|(i, e)| match e {
                Value::Null => Ok(f64::NAN),
                _ => e.as_f64().ok_or_else(|| {
                    anyhow!(
                        "case {}: {field}[{i}] must be a number or null, got {e}",
                        self.id
                    )
                }),
            })
            .collect()
    }

    /// Two inputs that must be pairs (the same length).
    fn pairs(&self, a: &str, b: &str) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
        let (x, y) = (self.vector(a)?, self.vector(b)?);
        if x.len() != y.len() {
            bail!(
                "case {}: inputs.{b} has {} values, inputs.{a} {}: paired samples need equal lengths",
                self.id,
                y.len(),
                x.len()
            );
        }
        Ok((x, y))
    }

    fn usize_input(&self, key: &str) -> anyhow::Result<usize> {
        let v = self.input(key)?;
        v.as_u64().map(|u| u as usize).ok_or_else(|| {
            anyhow!(
                "case {}: inputs.{key} must be a non-negative integer, got {v}",
                self.id
            )
        })
    }

    /// A list of arrays (ragged allowed).
    fn vectors(&self, key: &str) -> anyhow::Result<Vec<Vec<f64>>> {
        let arr = self
            .input(key)?
            .as_array()
            .ok_or_else(|| anyhow!("case {}: inputs.{key} must be an array of arrays", self.id))?;
        arr.iter()
            .enumerate()
            .map(|(i, r)| self.numbers(&format!("inputs.{key}[{i}]"), r))
            .collect()
    }

    /// A rectangular matrix given as a list of rows.
    fn matrix(&self, key: &str) -> anyhow::Result<Mat<f64>> {
        let rows = self.vectors(key)?;
        let ncols = rows.first().map_or(0, Vec::len);
        if rows.is_empty() || ncols == 0 {
            bail!(
                "case {}: inputs.{key} must be a non-empty matrix (list of rows)",
                self.id
            );
        }
        if let Some(i) = rows.iter().position(|r| r.len() != ncols) {
            bail!(
                "case {}: inputs.{key} row {i} has {} columns, expected {ncols}",
                self.id,
                rows[i].len()
            );
        }
        Ok(Mat::<f64>::from_fn(rows.len(), ncols, |i, j| rows[i][j]))
    }

    fn param(&self, key: &str) -> Option<&Value> {
        self.params.get(key).filter(|v| !v.is_null())
    }

    fn str_param(&self, key: &str, default: &'a str) -> anyhow::Result<String> {
        match self.param(key) {
            None => Ok(default.to_string()),
            Some(Value::String(s)) => Ok(s.clone()),
            Some(v) => bail!("case {}: params.{key} must be a string, got {v}", self.id),
        }
    }

    fn bool_param(&self, key: &str, default: bool) -> anyhow::Result<bool> {
        match self.param(key) {
            None => Ok(default),
            Some(Value::Bool(b)) => Ok(*b),
            Some(v) => bail!(
                "case {}: params.{key} must be true or false, got {v}",
                self.id
            ),
        }
    }

    fn f64_param(&self, key: &str, default: Option<f64>) -> anyhow::Result<f64> {
        match self.param(key) {
            None => {
                default.ok_or_else(|| anyhow!("case {}: missing parameter params.{key}", self.id))
            }
            Some(v) => v
                .as_f64()
                .ok_or_else(|| anyhow!("case {}: params.{key} must be a number, got {v}", self.id)),
        }
    }

    fn usize_param(&self, key: &str, default: Option<usize>) -> anyhow::Result<usize> {
        match self.param(key) {
            None => {
                default.ok_or_else(|| anyhow!("case {}: missing parameter params.{key}", self.id))
            }
            Some(v) => v.as_u64().map(|u| u as usize).ok_or_else(|| {
                anyhow!(
                    "case {}: params.{key} must be a non-negative integer, got {v}",
                    self.id
                )
            }),
        }
    }

    /// Wraps a parse error of a parameter value with the case id and field.
    fn parsed<T>(&self, key: &str, r: anyhow::Result<T>) -> anyhow::Result<T> {
        r.map_err(|e| anyhow!("case {}: params.{key}: {e}", self.id))
    }

    fn alternative(&self) -> anyhow::Result<Alternative> {
        self.parsed(
            "alternative",
            Alternative::parse(&self.str_param("alternative", "two-sided")?),
        )
    }

    /// A parameter that must have one particular value (the only one implemented).
    fn require(&self, key: &str, allowed: Value) -> anyhow::Result<()> {
        let same = |v: &Value| match (v.as_f64(), allowed.as_f64()) {
            (Some(a), Some(b)) => a == b, // 0 and 0.0 are the same value
            _ => *v == allowed,
        };
        match self.param(key) {
            Some(v) if !same(v) => bail!(
                "case {}: params.{key} = {v} is not supported (only {allowed})",
                self.id
            ),
            _ => Ok(()),
        }
    }
}

fn num(v: f64) -> Value {
    // NaN / inf have no JSON form; serde_json writes them as null, which compare() rejects.
    json!(v)
}

fn outputs(pairs: Vec<(&str, Value)>) -> Map<String, Value> {
    pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

fn compute(c: &Case<'_>, kind: &str) -> anyhow::Result<Map<String, Value>> {
    let test = |r: super::TestResult| {
        outputs(vec![
            ("statistic", num(r.statistic)),
            ("pvalue", num(r.pvalue)),
        ])
    };
    Ok(match kind {
        "levene" => {
            let center = match c.str_param("center", "median")?.as_str() {
                "trimmed" => {
                    levene::LeveneCenter::Trimmed(c.f64_param("proportiontocut", Some(0.05))?)
                }
                s => c.parsed("center", levene::LeveneCenter::parse(s))?,
            };
            let samples = c.vectors("samples")?;
            test(levene::levene(&samples, center)?)
        }
        "mannwhitneyu" => {
            let method = c.parsed(
                "method",
                mannwhitney::MwuMethod::parse(&c.str_param("method", "auto")?),
            )?;
            let continuity = c.bool_param("use_continuity", true)?;
            test(mannwhitney::mannwhitneyu(
                &c.vector("x")?,
                &c.vector("y")?,
                continuity,
                c.alternative()?,
                method,
            )?)
        }
        "mannwhitneyu_legacy" => test(mannwhitney::mannwhitneyu_legacy(
            &c.vector("x")?,
            &c.vector("y")?,
        )?),
        "ttest_ind" => {
            let r = ttest::ttest_ind(
                &c.vector("x")?,
                &c.vector("y")?,
                c.bool_param("equal_var", true)?,
                c.alternative()?,
            );
            outputs(vec![
                ("statistic", num(r.statistic)),
                ("pvalue", num(r.pvalue)),
                ("df", num(r.df)),
            ])
        }
        "ks_2samp" => {
            let method = c.parsed(
                "method",
                ks::KsMethod::parse(&c.str_param("method", "auto")?),
            )?;
            let r = ks::ks_2samp(&c.vector("x")?, &c.vector("y")?, c.alternative()?, method)?;
            outputs(vec![
                ("statistic", num(r.statistic)),
                ("pvalue", num(r.pvalue)),
            ])
        }
        "ks_2samp_legacy" => test(ks::ks_2samp_legacy(&c.vector("x")?, &c.vector("y")?)?),
        "savgol_filter" => {
            c.require("mode", json!("interp"))?;
            c.require("deriv", json!(0))?;
            let w = c.usize_param("window_length", None)?;
            let p = c.usize_param("polyorder", None)?;
            outputs(vec![(
                "y",
                json!(savgol::savgol_filter(&c.vector("x")?, w, p)?),
            )])
        }
        "elastic_net" => {
            c.require("refit", json!(false))?;
            let x = c.matrix("X")?;
            let y = c.vector("y")?;
            let alpha = match c.param("alpha") {
                Some(Value::Array(_)) => {
                    c.numbers("params.alpha", c.param("alpha").unwrap_or(&Value::Null))?
                }
                _ => vec![c.f64_param("alpha", None)?; x.ncols()],
            };
            let opts = regression::ElasticNetOptions {
                alpha,
                l1_wt: c.f64_param("L1_wt", None)?,
                maxiter: c.usize_param("maxiter", Some(50))?,
                cnvrg_tol: c.f64_param("cnvrg_tol", Some(1e-10))?,
                zero_tol: c.f64_param("zero_tol", Some(1e-8))?,
            };
            outputs(vec![(
                "params",
                json!(regression::fit_regularized(x.as_ref(), &y, &opts)?.params),
            )])
        }
        "ols" => {
            let x = c.matrix("X")?;
            let y = c.vector("y")?;
            let params = if c.bool_param("add_constant", true)? {
                regression::ols_with_intercept(x.as_ref(), &y)?
            } else {
                regression::lstsq_min_norm(x.as_ref(), &y, Some(1e-15))?.params
            };
            outputs(vec![("params", json!(params))])
        }
        "pca_pc1" => {
            c.require("center", json!(true))?;
            c.require("scale", json!(false))?;
            let sign = c.parsed(
                "sign",
                pca::SignRule::parse(&c.str_param("sign", "max_abs_loading_positive")?),
            )?;
            let r = pca::pca(c.matrix("X")?.as_ref(), 1, sign)?;
            outputs(vec![
                ("scores", json!(r.scores[0])),
                ("loading", json!(r.components[0])),
                ("explained_variance", num(r.explained_variance[0])),
                (
                    "explained_variance_ratio",
                    num(r.explained_variance_ratio[0]),
                ),
            ])
        }
        "fano" => {
            c.require("skip_zero_mean", json!(true))?;
            let r = fano::fano_factor(&c.vectors("counts")?, c.usize_param("ddof", Some(0))?)?;
            outputs(vec![
                ("ff_per_row", json!(r.ff_per_row)),
                ("ff_mean", num(r.ff_mean)),
            ])
        }
        "fano_trials" => {
            c.require("skip_zero_mean", json!(true))?;
            let raw = c
                .input("spikes")?
                .as_array()
                .ok_or_else(|| anyhow!("case {}: inputs.spikes must be a 3-D array", c.id))?;
            let spikes = raw
                .iter()
                .enumerate()
                .map(|(t, trial)| {
                    let rows = trial.as_array().ok_or_else(|| {
                        anyhow!("case {}: inputs.spikes[{t}] must be an array of rows", c.id)
                    })?;
                    rows.iter()
                        .enumerate()
                        .map(|(n, r)| c.numbers(&format!("inputs.spikes[{t}][{n}]"), r))
                        .collect()
                })
                .collect::<anyhow::Result<Vec<Vec<Vec<f64>>>>>()?;
            let r = fano::fano_trials(&spikes, c.usize_param("ddof", Some(0))?)?;
            outputs(vec![
                ("ff_per_trial", json!(r.ff_per_trial)),
                ("ff_mean", num(r.ff_mean)),
                ("ff_sd", num(r.ff_sd)),
            ])
        }
        "error_metrics" => {
            let m = metrics::error_metrics(&c.vector("target")?, &c.vector("pred")?)?;
            match serde_json::to_value(m)? {
                Value::Object(map) => map,
                _ => unreachable!("a struct serialises to an object"),
            }
        }
        "nrmse_summary" => {
            c.require("normalisation", json!("range"))?;
            let r = metrics::nrmse_summary(
                &c.vectors("targets")?,
                &c.vectors("preds")?,
                c.usize_param("sd_ddof", Some(0))?,
            )?;
            outputs(vec![
                ("nrmse_range", json!(r.nrmse_range)),
                ("mean", num(r.mean)),
                ("sd", num(r.sd)),
            ])
        }
        "wilcoxon" => {
            c.require("zero_method", json!("wilcox"))?;
            c.require("correction", json!(false))?;
            c.require("method", json!("auto"))?;
            let r = wilcoxon::wilcoxon(&c.vector("x")?, &c.vector("y")?, c.alternative()?)?;
            outputs(vec![
                ("statistic", num(r.statistic)),
                ("pvalue", num(r.pvalue)),
                ("method", json!(r.method)),
            ])
        }
        "ttest_rel" => {
            let (x, y) = c.pairs("x", "y")?;
            let r = ttest::ttest_rel(&x, &y, c.alternative()?);
            outputs(vec![
                ("statistic", num(r.statistic)),
                ("pvalue", num(r.pvalue)),
                ("df", num(r.df)),
            ])
        }
        "welch_ci" | "paired_ci" => {
            let confidence = c.f64_param("confidence", Some(0.95))?;
            if !(0.0..=1.0).contains(&confidence) {
                bail!(
                    "case {}: params.confidence = {confidence} must lie in [0, 1]",
                    c.id
                );
            }
            let r = if kind == "welch_ci" {
                ttest::welch_difference(&c.vector("x")?, &c.vector("y")?, confidence)
            } else {
                let (x, y) = c.pairs("x", "y")?;
                ttest::paired_difference(&x, &y, confidence)
            };
            outputs(vec![
                ("estimate", num(r.estimate)),
                ("low", num(r.low)),
                ("high", num(r.high)),
                ("df", num(r.df)),
            ])
        }
        "fdr_bh" => {
            c.require("method", json!("bh"))?;
            let p = c.vector_with_nan("p")?;
            if let Some(i) = p
                .iter()
                .position(|v| !v.is_nan() && !(0.0..=1.0).contains(v))
            {
                bail!(
                    "case {}: inputs.p[{i}] = {} is not a p-value (must lie in [0, 1] or be null)",
                    c.id,
                    p[i]
                );
            }
            // NaN (null) entries come back as null.
            outputs(vec![("p_adjusted", json!(fdr::benjamini_hochberg(&p)))])
        }
        "min_p_wilcoxon" => outputs(vec![(
            "pvalue",
            num(floor::min_p_wilcoxon(c.usize_input("n_pairs")?)),
        )]),
        "min_p_mannwhitney" => outputs(vec![(
            "pvalue",
            num(floor::min_p_mannwhitney(
                c.usize_input("n1")?,
                c.usize_input("n2")?,
            )),
        )]),
        other => bail!("kind {other:?} is listed as known but has no implementation"),
    })
}

/// Relative error of one scalar, |a − e| / max(|e|, floor); a non-number `a` counts as infinite.
fn rel_err(a: &Value, e: f64, floor: f64) -> f64 {
    match a.as_f64() {
        Some(a) if a == e => 0.0,
        Some(a) => {
            let r = (a - e).abs() / e.abs().max(floor);
            if r.is_nan() {
                f64::INFINITY
            } else {
                r
            }
        }
        None => f64::INFINITY,
    }
}

/// Largest relative error over an array (recursing into nested arrays) with the array floor
/// 1e-14·max|e|; a `null` expected element must be matched by `null`; lengths must agree.
fn array_err(a: &Value, e: &[Value]) -> f64 {
    fn flat<'v>(v: &'v Value, out: &mut Vec<&'v Value>) {
        match v {
            Value::Array(items) => items.iter().for_each(|i| flat(i, out)),
            other => out.push(other),
        }
    }
    let Some(a_items) = a.as_array() else {
        return f64::INFINITY;
    };
    if a_items.len() != e.len() {
        return f64::INFINITY;
    }
    let mut ef = Vec::new();
    let mut af = Vec::new();
    e.iter().for_each(|v| flat(v, &mut ef));
    a_items.iter().for_each(|v| flat(v, &mut af));
    if ef.len() != af.len() {
        return f64::INFINITY;
    }
    let floor = 1e-14
        * ef.iter()
            .filter_map(|v| v.as_f64())
            .fold(0.0f64, |m, v| m.max(v.abs()));
    ef.iter().zip(&af).fold(0.0f64, |m, (e, a)| {
        let err = match (e.as_f64(), e.is_null()) {
            (_, true) => {
                if a.is_null() {
                    0.0
                } else {
                    f64::INFINITY
                }
            }
            (Some(ev), _) => rel_err(a, ev, floor),
            (None, _) => f64::INFINITY,
        };
        m.max(err)
    })
}

/// The README's comparison rule for one case: relative error per value with floor 1e-300 for
/// scalars and 1e-14·max|e| inside arrays; `null` (a skipped Fano row) must be matched by
/// `null`. Returns the largest error over every expected key and whether it is ≤ the case's
/// `tol` (1e-10 when absent). A missing key or a shape mismatch gives (inf, false).
pub fn compare(expected_case: &Value, outputs: &Value) -> (f64, bool) {
    let tol = expected_case
        .get("tol")
        .and_then(Value::as_f64)
        .unwrap_or(1e-10);
    let Some(expected) = expected_case.get("expected").and_then(Value::as_object) else {
        return (f64::INFINITY, false);
    };
    let mut worst = 0.0f64;
    for (key, e) in expected {
        let Some(a) = outputs.get(key) else {
            return (f64::INFINITY, false);
        };
        let err = match e {
            Value::Array(items) => array_err(a, items),
            Value::Number(_) => rel_err(a, e.as_f64().unwrap_or(f64::NAN), 1e-300),
            Value::Null => {
                if a.is_null() {
                    0.0
                } else {
                    f64::INFINITY
                }
            }
            other => {
                if a == other {
                    0.0
                } else {
                    f64::INFINITY
                }
            }
        };
        worst = worst.max(err);
    }
    (worst, worst <= tol)
}

#[cfg(test)]
mod tests;
