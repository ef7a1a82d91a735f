//! `pooling.weight_scale`: one factor on both networks' E→pool weights, for studies of the
//! pooling layout (docs/model.md §5, "Pooling layout"). A pool neuron sums a window × window
//! block of E neurons, so a window twice as wide gives it four times the drive at the same
//! weight; `weight_scale = (10 / window)²` keeps the summed drive of the paper's 10 × 10 windows.
//!
//! The scaled weight is an ideal (real) mantissa at the reservoir's weight exponent; it gets the
//! pool compartments' own exponent closest to the reservoir's at which its integer mantissa is
//! within [`MAX_ROUNDING_ERROR`](super::size::MAX_ROUNDING_ERROR) — the rule the size rule uses
//! (`super::size::choose_exponent`). It applies after the size rule, to the weight the rule
//! derived. At 1 nothing changes: the paper's run is untouched.

use super::size::{choose_exponent, MAX_ROUNDING_ERROR};
use super::{Config, KeyLocator, Net};

/// Loihi's range of weight exponents.
const EXP_RANGE: std::ops::RangeInclusive<i32> = -8..=7;

impl Config {
    /// Rewrites both pool weights for `pooling.weight_scale`; problems name the key.
    pub(super) fn apply_pool_weight_scale(&mut self, loc: &KeyLocator) -> Vec<String> {
        let scale = self.pooling.weight_scale;
        let at = || loc.describe("pooling.weight_scale");
        if !(scale.is_finite() && scale > 0.0 && scale <= 256.0) {
            return vec![format!(
                "  {}: {scale} must be a factor in (0, 256] on the E→pool weights",
                at()
            )];
        }
        if scale == 1.0 {
            return Vec::new();
        }
        let mut problems = Vec::new();
        for net in Net::ALL {
            let reservoir_exp = self.loihi.get(net).weight_exp;
            let pool_exp = self.pooling.weight_exp(net, reservoir_exp);
            let stated = self.pooling.weight(net);
            // The weight in mantissa units at the reservoir's exponent.
            let ideal = f64::from(stated) * 2f64.powi(pool_exp - reservoir_exp) * scale;
            match choose_exponent(&[ideal], |e| EXP_RANGE.contains(&(reservoir_exp + e))) {
                Some((e, mants, err)) => {
                    let pool = self.pooling.weight_mut(net);
                    pool.weight_mant = mants[0];
                    pool.weight_exp = (e != 0).then_some(reservoir_exp + e);
                    pool.scale_rounding_error = Some(err);
                }
                None => problems.push(format!(
                    "  {}: {scale} × the {} network's pool weight {stated} (exponent {pool_exp}) = {ideal:.4} at exponent {reservoir_exp} has no Loihi mantissa (−256..=255, non-zero) within {} % at any weight exponent in −8..=7",
                    at(),
                    net.as_str(),
                    MAX_ROUNDING_ERROR * 100.0
                )),
            }
        }
        problems
    }
}

#[cfg(test)]
mod tests {
    use crate::config::{parse_str, Config};
    use std::path::Path;

    /// pipeline.toml with `pooling.weight_scale` set to `value` (TOML syntax); `""`: as shipped.
    fn with(value: &str) -> Result<Config, String> {
        let mut text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipeline.toml")).unwrap();
        let shipped = "weight_scale = 1.0 ";
        assert!(text.contains(shipped));
        if !value.is_empty() {
            text = text.replacen(shipped, &format!("weight_scale = {value} "), 1);
        }
        parse_str(&text, Path::new("pipeline.toml")).map_err(|e| e.to_string())
    }

    #[test]
    fn unit_scale_leaves_the_paper_alone() {
        let c = with("").unwrap();
        assert_eq!(c.pooling.weight_scale, 1.0);
        assert_eq!(c.pooling.anisotropic.weight_mant, 4);
        assert_eq!(c.pooling.anisotropic.weight_exp, None);
        assert_eq!(c.pooling.anisotropic.scale_rounding_error, None);
    }

    #[test]
    fn exact_factors_stay_at_the_reservoir_exponent() {
        let c = with("4.0").unwrap();
        assert_eq!(c.pooling.anisotropic.weight_mant, 16);
        assert_eq!(c.pooling.random.weight_mant, 4);
        assert_eq!(c.pooling.anisotropic.weight_exp, None);
        assert_eq!(c.pooling.anisotropic.scale_rounding_error, Some(0.0));
    }

    #[test]
    fn fractional_factors_get_an_exponent_of_their_own() {
        // Random: 1 · 0.25 needs exponent −2 (mantissa 1); anisotropic 4 · 0.25 = 1 does not.
        let c = with("0.25").unwrap();
        let res = c.loihi.random.weight_exp;
        assert_eq!(
            (c.pooling.random.weight_mant, c.pooling.random.weight_exp),
            (1, Some(res - 2))
        );
        assert_eq!(
            (
                c.pooling.anisotropic.weight_mant,
                c.pooling.anisotropic.weight_exp
            ),
            (1, None)
        );
        // (10 / 15)²: 4 · 4/9 = 1.777… → 57 · 2^−5 = 1.78125 (0.2 %).
        let c = with("0.4444444444444444").unwrap();
        let a = &c.pooling.anisotropic;
        let err = a.scale_rounding_error.unwrap();
        let exp =
            a.weight_exp.unwrap_or(c.loihi.anisotropic.weight_exp) - c.loihi.anisotropic.weight_exp;
        let got = f64::from(a.weight_mant) * 2f64.powi(exp);
        assert!(((got - 16.0 / 9.0) / (16.0 / 9.0)).abs() <= err + 1e-15 && err < 0.02);
    }

    #[test]
    fn bad_factors_are_named_errors() {
        for bad in ["0.0", "-1.0", "1000.0", "nan"] {
            let e = with(bad).unwrap_err();
            assert!(e.contains("pooling.weight_scale"), "{bad}: {e}");
        }
        // 1e-4 × 1 rounds to 0 at every exponent.
        let e = with("0.0001").unwrap_err();
        assert!(
            e.contains("pooling.weight_scale") && e.contains("random"),
            "{e}"
        );
    }
}
