//! One comparison of a study: two samples of per-seed values, the test that fits how they were
//! drawn, the effect with its 95 % CI, the smallest p the design can reach, and (filled in over
//! the whole study) the Benjamini–Hochberg q-value. A sentence claims a difference only when
//! [`Comparison::verdict`] says [`Verdict::Differs`].
//!
//! * **Paired** (the two samples share network and seed: a seed at two points, pool against
//!   reservoir on one network, K locations against the same locations alone): Wilcoxon's
//!   signed-rank test (scipy's `wilcoxon`, two-sided, `method="auto"`) on the pairs where both
//!   values are defined; the effect is the mean difference with the paired t interval
//!   (`ttest_rel(…).confidence_interval()`).
//! * **Unpaired** (different networks): Mann–Whitney U (scipy's `mannwhitneyu`, two-sided,
//!   `method="auto"`); the effect is the difference of the means with Welch's interval
//!   (`ttest_ind(…, equal_var=False).confidence_interval()`).
//! * Identical samples (every pair equal, or one constant value on both sides — the same chains,
//!   such as the random network at points that do not change it) give p = 1: no difference. They
//!   are not a test, so they do not count in the family the q-values correct for (their q is 1).
//! * **Decidability**: the smallest two-sided p the design can reach, exact, from the number of
//!   pairs (2 / 2ⁿ) or the two sizes (2 / C(n₁ + n₂, n₁)). When it is not below the level, the
//!   seeds cannot decide, whatever p an asymptotic approximation prints.

use crate::stats::fdr::benjamini_hochberg;
use crate::stats::floor::{min_p_mannwhitney, min_p_wilcoxon};
use crate::stats::mannwhitney::{mannwhitneyu, MwuMethod};
use crate::stats::ttest::{paired_difference, welch_difference};
use crate::stats::wilcoxon::wilcoxon;
use crate::stats::Alternative;

/// The level of every study's rule: a difference is claimed at q < `LEVEL`.
pub const LEVEL: f64 = 0.05;

/// Which test a comparison takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Test {
    /// Wilcoxon signed-rank, paired by seed.
    Wilcoxon,
    /// Mann–Whitney U, unpaired.
    MannWhitney,
}

impl Test {
    pub fn as_str(self) -> &'static str {
        match self {
            Test::Wilcoxon => "wilcoxon",
            Test::MannWhitney => "mannwhitney",
        }
    }

    /// How a sentence names it.
    pub fn label(self) -> &'static str {
        match self {
            Test::Wilcoxon => "Wilcoxon signed-rank, paired by seed",
            Test::MannWhitney => "Mann–Whitney",
        }
    }
}

/// What a comparison allows a sentence to say.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Nothing to compare: a side has no defined value (silent, interpolating or missing).
    NoData,
    /// The design's smallest reachable p is not below the level.
    CannotDecide,
    /// q ≥ the level.
    NoDifference,
    /// q < the level.
    Differs,
}

/// One comparison of `x` (this row's values) against `y` (the reference's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comparison {
    pub test: Test,
    /// Pairs used (paired), or the two sample sizes (unpaired: `n`, `n_other`).
    pub n: usize,
    pub n_other: usize,
    /// Two-sided p (NaN without data).
    pub p: f64,
    /// Benjamini–Hochberg q over the study's comparisons ([`assign_q`]); NaN until then.
    pub q: f64,
    /// The two samples are identical (p = 1, q = 1, outside the family).
    pub identical: bool,
    /// The smallest p the design can reach.
    pub min_p: f64,
    /// mean(x) − mean(y) (unpaired) or mean(x − y) (paired), with its 95 % CI.
    pub effect: f64,
    pub ci95: (f64, f64),
}

impl Comparison {
    fn empty(test: Test, n: usize, n_other: usize) -> Comparison {
        Comparison {
            test,
            n,
            n_other,
            p: f64::NAN,
            q: f64::NAN,
            identical: false,
            min_p: f64::NAN,
            effect: f64::NAN,
            ci95: (f64::NAN, f64::NAN),
        }
    }

    /// Paired by seed: `pairs` of (x, y) values of the same seed; pairs with a non-finite value
    /// are left out.
    pub fn paired(pairs: &[(f64, f64)]) -> Comparison {
        let (x, y): (Vec<f64>, Vec<f64>) = pairs
            .iter()
            .copied()
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .unzip();
        let n = x.len();
        if n == 0 {
            return Comparison::empty(Test::Wilcoxon, 0, 0);
        }
        let identical = x.iter().zip(&y).all(|(a, b)| a == b);
        let p = if identical {
            1.0
        } else {
            wilcoxon(&x, &y, Alternative::TwoSided).map_or(f64::NAN, |r| r.pvalue)
        };
        let d = paired_difference(&x, &y, 0.95);
        Comparison {
            p,
            identical,
            min_p: min_p_wilcoxon(n),
            effect: d.estimate,
            ci95: (d.low, d.high),
            ..Comparison::empty(Test::Wilcoxon, n, n)
        }
    }

    /// Unpaired: the finite values of `x` against those of `y`.
    pub fn unpaired(x: &[f64], y: &[f64]) -> Comparison {
        let x: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
        let y: Vec<f64> = y.iter().copied().filter(|v| v.is_finite()).collect();
        if x.is_empty() || y.is_empty() {
            return Comparison::empty(Test::MannWhitney, x.len(), y.len());
        }
        let first = x[0];
        let identical = x.iter().chain(&y).all(|&v| v == first);
        let p = if identical {
            1.0
        } else {
            mannwhitneyu(&x, &y, true, Alternative::TwoSided, MwuMethod::Auto)
                .map_or(f64::NAN, |r| r.pvalue)
        };
        let d = welch_difference(&x, &y, 0.95);
        Comparison {
            p,
            identical,
            min_p: min_p_mannwhitney(x.len(), y.len()),
            effect: d.estimate,
            ci95: (d.low, d.high),
            ..Comparison::empty(Test::MannWhitney, x.len(), y.len())
        }
    }

    /// Whether the comparison was made (it has a p-value).
    pub fn tested(&self) -> bool {
        self.p.is_finite()
    }

    #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN smallest p cannot decide either
    pub fn verdict(&self) -> Verdict {
        if !self.tested() {
            Verdict::NoData
        } else if self.identical {
            Verdict::NoDifference
        } else if !(self.min_p < LEVEL) {
            Verdict::CannotDecide
        } else if self.q < LEVEL {
            Verdict::Differs
        } else {
            Verdict::NoDifference
        }
    }

    /// The seeds behind it, as a sentence says them: "10 seeds", "3 vs 10 seeds".
    pub fn seeds(&self) -> String {
        let seeds = |n: usize| {
            if n == 1 {
                "1 seed".to_string()
            } else {
                format!("{n} seeds")
            }
        };
        match self.test {
            Test::Wilcoxon => seeds(self.n),
            Test::MannWhitney if self.n == self.n_other => format!("{} each", seeds(self.n)),
            Test::MannWhitney => format!("{} vs {}", self.n, seeds(self.n_other)),
        }
    }
}

/// Fills in the q-values of every tested comparison in `all` (one study's family: all its
/// metrics, points, networks and comparison kinds together), by Benjamini–Hochberg; identical
/// samples are no test and get q = 1 without counting.
pub fn assign_q(all: &mut [&mut Comparison]) {
    let p: Vec<f64> = all
        .iter()
        .map(|c| if c.identical { f64::NAN } else { c.p })
        .collect();
    for (c, q) in all.iter_mut().zip(benjamini_hochberg(&p)) {
        c.q = if c.identical { 1.0 } else { q };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paired_and_unpaired_comparisons_say_what_the_design_allows() {
        // 10 pairs, all x above y by different amounts: the exact two-sided p is 2/2^10.
        let pairs: Vec<(f64, f64)> = (0..10).map(|i| (1.0 + i as f64 * 0.1, 0.5)).collect();
        let mut c = Comparison::paired(&pairs);
        assert_eq!(c.test, Test::Wilcoxon);
        assert_eq!(c.n, 10);
        assert!((c.p - 2.0 / 1024.0).abs() < 1e-15);
        assert!((c.min_p - 2.0 / 1024.0).abs() < 1e-15);
        assert!((c.effect - 0.95).abs() < 1e-12);
        assert!(c.ci95.0 < 0.95 && c.ci95.1 > 0.95);
        c.q = c.p;
        assert_eq!(c.verdict(), Verdict::Differs);
        // Three pairs can never reach 0.05 (2/8), however far apart.
        let mut three = Comparison::paired(&pairs[..3]);
        three.q = three.p;
        assert_eq!(three.verdict(), Verdict::CannotDecide);
        // 3 vs 3 unpaired: 2/C(6,3) = 0.1, also undecidable; ties make scipy's p asymptotic
        // and smaller than that floor, which must not count.
        let mut u = Comparison::unpaired(&[1.0, 1.0, 1.0], &[2.0, 2.0, 2.0]);
        assert!(u.p < 0.1 && (u.min_p - 0.1).abs() < 1e-15);
        u.q = u.p;
        assert_eq!(u.verdict(), Verdict::CannotDecide);
        // Identical samples: no difference, p = 1.
        let same = Comparison::paired(&[(0.3, 0.3), (0.4, 0.4), (0.5, 0.5)]);
        assert_eq!(same.p, 1.0);
        let constant = Comparison::unpaired(&[0.5; 10], &[0.5; 10]);
        assert_eq!(constant.p, 1.0);
        // Pairs with an undefined side drop out; none left: no data.
        let drop = Comparison::paired(&[(f64::NAN, 1.0), (2.0, f64::NAN)]);
        assert_eq!((drop.n, drop.verdict()), (0, Verdict::NoData));
        assert_eq!(
            Comparison::unpaired(&[f64::NAN], &[1.0]).verdict(),
            Verdict::NoData
        );
    }

    #[test]
    fn q_values_are_assigned_over_the_family() {
        let mut a = Comparison::paired(&(0..10).map(|i| (i as f64, -1.0)).collect::<Vec<_>>());
        let mut b = Comparison::unpaired(&[1.0, 2.0, 3.0], &[1.5, 2.5, 3.5]);
        let mut none = Comparison::unpaired(&[], &[1.0]);
        let mut same = Comparison::paired(&[(1.0, 1.0), (2.0, 2.0)]);
        assign_q(&mut [&mut a, &mut b, &mut none, &mut same]);
        // Two tested: the smaller p gets q = p · 2 / 1, the larger q = p; identical samples and
        // an empty side do not count.
        assert!((a.q - a.p * 2.0).abs() < 1e-15);
        assert!((b.q - b.p).abs() < 1e-15 || b.q == 1.0);
        assert!(none.q.is_nan());
        assert_eq!((same.p, same.q), (1.0, 1.0));
    }
}
