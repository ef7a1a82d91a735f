//! The verdict rule of REPORT.md, applied to every row (stated in the report itself):
//!
//! 1. **exact** — our value, rounded to the precision the paper printed (its decimals, or its
//!    significant digits for a value printed in scientific notation), equals the printed value; for a
//!    printed range `a–b`, our value lies inside it.
//! 2. **within tolerance** — otherwise, |ours − paper| ≤ tol · |paper| (relative, `scale = "linear"`),
//!    or |log10 ours − log10 paper| ≤ tol (`scale = "log"`, for p-values).
//! 3. **same direction** — otherwise, the row names a reference value r (e.g. 0.05 for a p-value, or the
//!    other network's value for a contrast) and ours and the paper's lie on the same side of r.
//! 4. **differs** — anything else.

use anyhow::{bail, Result};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Exact,
    WithinTolerance,
    SameDirection,
    Differs,
}

impl Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Exact => "exact",
            Verdict::WithinTolerance => "within tolerance",
            Verdict::SameDirection => "same direction",
            Verdict::Differs => "differs",
        }
    }
}

/// A number as the paper printed it.
#[derive(Clone, Debug, PartialEq)]
pub enum Printed {
    /// `0.84` (2 decimals), `208.87`, `47`.
    Fixed { value: f64, decimals: u32 },
    /// `3.36e-75`: 3 significant digits.
    Scientific { value: f64, significant: u32 },
    /// `0.1–0.2` (or `0.1-0.2`): a stated range.
    Range { lo: f64, hi: f64 },
}

impl Printed {
    pub fn parse(text: &str) -> Result<Printed> {
        let t = text.trim();
        for sep in ['–', '-'] {
            if let Some((a, b)) = t.split_once(sep) {
                if !a.is_empty() && !a.ends_with(['e', 'E']) {
                    let (lo, hi) = (a.trim().parse::<f64>()?, b.trim().parse::<f64>()?);
                    if lo >= hi {
                        bail!("range `{t}` must be increasing");
                    }
                    return Ok(Printed::Range { lo, hi });
                }
            }
        }
        let value: f64 = t
            .parse()
            .map_err(|_| anyhow::anyhow!("`{t}` is not a number"))?;
        let lower = t.to_ascii_lowercase();
        if let Some((mant, _)) = lower.split_once('e') {
            let digits = mant
                .trim_start_matches('-')
                .chars()
                .filter(|c| c.is_ascii_digit())
                .collect::<String>();
            let significant = digits.trim_start_matches('0').len().max(1) as u32;
            Ok(Printed::Scientific { value, significant })
        } else {
            let decimals = t.split_once('.').map_or(0, |(_, d)| d.len() as u32);
            Ok(Printed::Fixed { value, decimals })
        }
    }

    /// The central value (the midpoint of a range).
    pub fn value(&self) -> f64 {
        match *self {
            Printed::Fixed { value, .. } | Printed::Scientific { value, .. } => value,
            Printed::Range { lo, hi } => 0.5 * (lo + hi),
        }
    }

    /// Does `ours` read as the printed value at the printed precision?
    pub fn matches(&self, ours: f64) -> bool {
        match *self {
            Printed::Fixed { value, decimals } => {
                let scale = 10f64.powi(decimals as i32);
                (ours * scale).round() == (value * scale).round()
            }
            Printed::Scientific { value, significant } => {
                if ours == 0.0 || value == 0.0 {
                    return ours == value;
                }
                let round_sig = |x: f64| {
                    let e = x.abs().log10().floor() as i32 - (significant as i32 - 1);
                    ((x / 10f64.powi(e)).round(), e)
                };
                round_sig(ours) == round_sig(value)
            }
            Printed::Range { lo, hi } => ours >= lo && ours <= hi,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// The rule above. `ours` must be finite for anything but `differs`.
pub fn verdict(
    paper: &Printed,
    ours: f64,
    tol: f64,
    scale: Scale,
    reference: Option<f64>,
) -> Verdict {
    if !ours.is_finite() {
        return Verdict::Differs;
    }
    if paper.matches(ours) {
        return Verdict::Exact;
    }
    let p = paper.value();
    let close = match scale {
        Scale::Linear => (ours - p).abs() <= tol * p.abs(),
        Scale::Log => ours > 0.0 && p > 0.0 && (ours.log10() - p.log10()).abs() <= tol,
    };
    if close && !matches!(paper, Printed::Range { .. }) {
        return Verdict::WithinTolerance;
    }
    match reference {
        Some(r) if (ours - r).signum() == (p - r).signum() && ours != r => Verdict::SameDirection,
        _ => Verdict::Differs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(paper: &str, ours: f64, tol: f64, scale: Scale, r: Option<f64>) -> Verdict {
        verdict(&Printed::parse(paper).unwrap(), ours, tol, scale, r)
    }

    #[test]
    fn parses_printed_precision() {
        assert_eq!(
            Printed::parse("0.84").unwrap(),
            Printed::Fixed {
                value: 0.84,
                decimals: 2
            }
        );
        assert_eq!(
            Printed::parse("47").unwrap(),
            Printed::Fixed {
                value: 47.0,
                decimals: 0
            }
        );
        assert_eq!(
            Printed::parse("3.36e-75").unwrap(),
            Printed::Scientific {
                value: 3.36e-75,
                significant: 3
            }
        );
        assert_eq!(
            Printed::parse("-4.2382").unwrap(),
            Printed::Fixed {
                value: -4.2382,
                decimals: 4
            }
        );
        assert_eq!(
            Printed::parse("0.1–0.2").unwrap(),
            Printed::Range { lo: 0.1, hi: 0.2 }
        );
        assert!(Printed::parse("abc").is_err());
    }

    #[test]
    fn the_rule_on_constructed_inputs() {
        // exact at the printed precision, including scientific notation
        assert_eq!(v("0.84", 0.8445, 0.1, Scale::Linear, None), Verdict::Exact);
        assert_eq!(
            v("3.36e-75", 3.3644e-75, 0.5, Scale::Log, None),
            Verdict::Exact
        );
        assert_eq!(
            v("208.87", 208.872757, 0.1, Scale::Linear, None),
            Verdict::Exact
        );
        assert_eq!(v("0.1–0.2", 0.11, 0.1, Scale::Linear, None), Verdict::Exact);
        // rounding boundary: 0.835 prints as 0.84 only if it rounds there
        assert_eq!(
            v("0.84", 0.8349, 0.001, Scale::Linear, None),
            Verdict::Differs
        );
        // within a relative tolerance, or within a factor on the log scale
        assert_eq!(
            v("0.80", 0.78, 0.05, Scale::Linear, None),
            Verdict::WithinTolerance
        );
        assert_eq!(
            v("4.27e-85", 6.7e-85, 0.5, Scale::Log, None),
            Verdict::WithinTolerance
        );
        // same side of the reference
        assert_eq!(
            v("1.56e-8", 3e-4, 0.5, Scale::Log, Some(0.05)),
            Verdict::SameDirection
        );
        assert_eq!(
            v("0.33", 0.5, 0.1, Scale::Linear, Some(0.02)),
            Verdict::SameDirection
        );
        // otherwise differs; a range never counts as "within tolerance"
        assert_eq!(
            v("1.56e-8", 0.2, 0.5, Scale::Log, Some(0.05)),
            Verdict::Differs
        );
        assert_eq!(
            v("0.1–0.2", 0.21, 0.5, Scale::Linear, None),
            Verdict::Differs
        );
        assert_eq!(
            v("0.84", f64::NAN, 1.0, Scale::Linear, Some(0.0)),
            Verdict::Differs
        );
    }
}
