//! The sentences of SWEEPS.md and FINDINGS.md, each made by a rule printed with it
//! ([`rules`]): a trend only where the last point differs from the first, a difference only at
//! q < 0.05, "cannot decide" where the seeds cannot reach the level, silence named as silence.

use std::fmt::Write;

use super::compare::{Comparison, Verdict, LEVEL};
use super::summary::{metric, reservoir_counterpart, SummaryRow, SILENT};
use crate::config::{Net, Sweep};
pub use crate::stats::summary::median_range;

/// Three significant digits (scientific outside 1e-3 ..= 1e5).
pub fn sig(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else {
        let digits = (3 - 1 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}

/// The rules by which every sentence of a sweep section is made (printed at the top of
/// SWEEPS.md; `floor` is `stats.silent_below_spikes_per_neuron_trial`).
pub fn rules(floor: f64) -> String {
    format!(
        "Every sentence below is made by these rules from the sweep's `sweep_summary.parquet`:

1. **Silence** — a chain (point, seed, network) is *silent* when its E neurons outside the input \
patch fire fewer than {floor} spikes per neuron and trial (`stats.silent_below_spikes_per_neuron_trial`): \
only the input fired. Silence is a metric of its own (`silent`, with `spikes_per_neuron_trial` and \
`active_fraction`); a silent chain enters no mean, test or trend of the other metrics (connectivity \
excepted), and the tables count it. The neurons of the input patch are left out of every activity and \
stability measure here (the paper's own numbers, in REPORT.md, include them). A representation \
read-out whose least-squares design has full row rank, or at least as many firing columns as rows, \
*interpolates* its training trials: its NRMSE is 0 by construction, so it is left out in the same way \
and named.
2. **Tests** — always two-sided. Values that share network and seed are paired: Wilcoxon's \
signed-rank test over the seeds (a point against the default point, the last point against the \
first, a pool read-out against the reservoir's). The anisotropic against the random network is \
unpaired: Mann–Whitney U. Each effect is the difference of the means with its 95 % CI (paired t, or \
Welch). q-values by Benjamini–Hochberg over every comparison of the sweep (all metrics, points, \
networks and kinds of comparison together); a difference is claimed only at q < {LEVEL}. Where even \
the most extreme data could not reach p < {LEVEL} with the seeds at hand (the smallest exact \
two-sided p: 2/2ⁿ for n pairs, 2/C(n₁ + n₂, n₁) for two samples), the sentence says the seeds \
cannot decide. Identical samples (the same chains, or one constant value on both sides) give p = 1 \
and are no test: they do not count in the family.
3. **Trend** — the last point against the first: the metric *rises* or *falls* when they differ; \
otherwise *no clear change*, with the numbers.
4. **Against the default point** — the points that differ from the default point (the one at the \
base config's values, or else the one that builds the base config's networks: side 60 of a size \
sweep, where every size rule is the identity).
5. **Against the random network** — at how many points the anisotropic network differs from the \
random control, and in which direction.
6. **Pool against reservoir** — for a pool read-out's NRMSE, at how many points it differs from the \
reservoir read-out's of the same task, network and seeds, and in which direction: does pooling help?

Tables show mean ± SD over the seeds that enter (n), and how many seeds are silent or interpolate; \
p-value rows show the median and the range, and are compared on log10. Levene's test is the paper's, \
mean-centred; `sweep_summary.parquet` also holds the median-centred one (convention `modern`), \
tested alike."
    )
}

/// The convention a metric with two (Levene) is shown and worded in: the paper's mean-centred
/// test, a measure of the trials' spread like the paper's Fig. 5. (`stats.convention` governs
/// REPORT.md's paper rows only.)
pub const SHOWN_CONVENTION: &str = "paper";

/// Two numbers to as many significant digits (3 to 6) as it takes to tell them apart.
pub fn sig_distinct(a: f64, b: f64) -> (String, String) {
    let (sa, sb) = (sig(a), sig(b));
    if sa != sb || a == b || !a.is_finite() || !b.is_finite() {
        return (sa, sb);
    }
    for digits in 4..=6 {
        let f = |v: f64| format!("{v:.*e}", digits - 1);
        let (fa, fb) = (f(a), f(b));
        if fa != fb {
            return (fa, fb);
        }
    }
    (sa, sb)
}

/// `+0.036 [0.020, 0.051]`: an effect with its CI.
fn effect(c: &Comparison) -> String {
    let plus = if c.effect > 0.0 { "+" } else { "" };
    format!(
        "{plus}{} [{}, {}]",
        sig(c.effect),
        sig(c.ci95.0),
        sig(c.ci95.1)
    )
}

/// `Wilcoxon signed-rank, paired by seed, 10 seeds; q = 0.004`.
pub fn test_note(c: &Comparison) -> String {
    format!("{}, {}; q = {}", c.test.label(), c.seeds(), sig(c.q))
}

/// Why the seeds cannot decide: `the 3 seeds cannot decide (smallest reachable p 0.25)`.
pub fn cannot_decide(c: &Comparison) -> String {
    format!(
        "the {} cannot decide (smallest reachable p {})",
        c.seeds(),
        sig(c.min_p)
    )
}

/// Why a point has no values: silent or interpolating seeds, or none at all.
fn why_empty(r: &SummaryRow) -> String {
    let total = r.seeds.len();
    if r.silent_seeds > 0 && r.silent_seeds == total {
        format!("silent in all {total} seeds")
    } else if r.interpolating_seeds > 0 {
        format!(
            "the fit interpolates in {} of {total} seeds (its NRMSE is 0 by construction){}",
            r.interpolating_seeds,
            if r.silent_seeds > 0 {
                format!(", {} silent", r.silent_seeds)
            } else {
                String::new()
            }
        )
    } else if r.silent_seeds > 0 {
        format!("{} of {total} seeds silent", r.silent_seeds)
    } else {
        "no defined value".into()
    }
}

/// The centre a sentence quotes for a row: the mean, or the median of p-value metrics.
fn centre(r: &SummaryRow, log10: bool) -> f64 {
    if log10 {
        median_range(&r.values).0
    } else {
        r.stats.mean
    }
}

/// `rises from 0.0545 at shift=0 to 0.0902 at shift=3 (+0.036 [0.02, 0.05]; Wilcoxon …)`.
fn trend(sweep: &Sweep, rows: &[&SummaryRow], log10: bool) -> String {
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return "no values".into();
    };
    if rows.len() < 2 {
        return "one point only".into();
    }
    let at = |r: &SummaryRow| sweep.point_label(r.point);
    let (a, b) = sig_distinct(centre(first, log10), centre(last, log10));
    let Some(c) = last.trend else {
        return "no trend".into();
    };
    let what = if log10 { "median " } else { "" };
    // An end where any fit interpolates has no NRMSE to compare: the regime, not the network.
    if let Some(r) = [first, last]
        .into_iter()
        .find(|r| r.interpolating_seeds > 0)
    {
        return format!("no trend: at {} {}", at(r), why_empty(r));
    }
    if c.identical {
        return format!("the same at {} and {} ({what}{a})", at(first), at(last));
    }
    match c.verdict() {
        Verdict::NoData => {
            let empty = if first.stats.n == 0 { first } else { last };
            format!("no trend: at {} {}", at(empty), why_empty(empty))
        }
        Verdict::CannotDecide => format!(
            "{what}{a} at {} and {b} at {}: {}",
            at(first),
            at(last),
            cannot_decide(&c)
        ),
        Verdict::NoDifference => format!(
            "no clear change from {what}{a} at {} to {b} at {} ({}; p = {})",
            at(first),
            at(last),
            test_note(&c),
            sig(c.p)
        ),
        Verdict::Differs => format!(
            "{} from {what}{a} at {} to {b} at {} ({}{}; {})",
            if c.effect > 0.0 { "rises" } else { "falls" },
            at(first),
            at(last),
            effect(&c),
            if log10 { " in log10" } else { "" },
            test_note(&c)
        ),
    }
}

/// Which points differ, cannot be decided or were not compared, for one kind of comparison.
struct Tally<'a> {
    differs: Vec<(&'a SummaryRow, Comparison)>,
    undecidable: Vec<(&'a SummaryRow, Comparison)>,
    tested: usize,
    no_data: Vec<&'a SummaryRow>,
}

fn tally<'a>(
    rows: &[&'a SummaryRow],
    get: impl Fn(&SummaryRow) -> Option<Comparison>,
) -> Tally<'a> {
    let mut t = Tally {
        differs: vec![],
        undecidable: vec![],
        tested: 0,
        no_data: vec![],
    };
    for &r in rows {
        let Some(c) = get(r) else { continue };
        match c.verdict() {
            Verdict::NoData => t.no_data.push(r),
            Verdict::CannotDecide => {
                t.tested += 1;
                t.undecidable.push((r, c));
            }
            Verdict::NoDifference => t.tested += 1,
            Verdict::Differs => {
                t.tested += 1;
                t.differs.push((r, c));
            }
        }
    }
    t
}

/// `; at X the seeds cannot decide (…); not compared at Y: silent in all 10 seeds` (the
/// undecidable points only when `list_undecidable`).
fn tally_tail(
    sweep: &Sweep,
    t: &Tally<'_>,
    list_undecidable: bool,
    other_empty: impl Fn(&SummaryRow) -> String,
) -> String {
    let mut s = String::new();
    if list_undecidable && !t.undecidable.is_empty() {
        let _ = write!(
            s,
            "; at {} the seeds cannot decide (smallest reachable p {})",
            points(sweep, t.undecidable.iter().map(|x| x.0)),
            sig(t.undecidable[0].1.min_p)
        );
    }
    if !t.no_data.is_empty() {
        let why: Vec<String> = t
            .no_data
            .iter()
            .map(|r| format!("{}: {}", sweep.point_label(r.point), other_empty(r)))
            .collect();
        let _ = write!(s, "; not compared at {}", why.join(", "));
    }
    s
}

fn points<'a>(sweep: &Sweep, rows: impl Iterator<Item = &'a SummaryRow>) -> String {
    // A point of several axes contains commas itself.
    rows.map(|r| sweep.point_label(r.point))
        .collect::<Vec<_>>()
        .join(" and ")
}

/// One sentence per metric and network by the rules of [`rules`] (`rows`: this metric and
/// network by point; `summary`: the whole sweep, for the rows compared with).
pub fn sentence(
    sweep: &Sweep,
    name: &str,
    net: Net,
    rows: &[&SummaryRow],
    summary: &[SummaryRow],
) -> Option<String> {
    let m = metric(name)?;
    let mut s = format!(
        "**{}** ({}): ",
        m.label.trim_start_matches("log10 "),
        net.as_str()
    );
    if name == SILENT {
        let silent: Vec<String> = rows
            .iter()
            .filter(|r| r.silent_seeds > 0)
            .map(|r| {
                format!(
                    "{} of {} seeds at {}",
                    r.silent_seeds,
                    r.seeds.len(),
                    sweep.point_label(r.point)
                )
            })
            .collect();
        if silent.is_empty() {
            s.push_str("active in every seed at every point.");
            return Some(s);
        } else {
            let _ = write!(s, "silent in {}; ", silent.join(", "));
        }
    }
    s.push_str(&trend(sweep, rows, m.log10));
    if let Some(d) = sweep.default_point {
        let t = tally(rows, |r| r.vs_default);
        let default = sweep.point_label(d);
        let all_undecided = t.tested > 0 && t.undecidable.len() == t.tested;
        if !t.differs.is_empty() {
            let list: Vec<String> = t
                .differs
                .iter()
                .map(|(r, c)| {
                    format!(
                        "{} ({}; q = {})",
                        sweep.point_label(r.point),
                        effect(c),
                        sig(c.q)
                    )
                })
                .collect();
            let _ = write!(
                s,
                "; differs from the default ({default}) at {} ({}, {})",
                list.join(" and "),
                t.differs[0].1.test.label(),
                t.differs[0].1.seeds()
            );
        } else if all_undecided {
            let _ = write!(
                s,
                "; against the default ({default}) {}",
                cannot_decide(&t.undecidable[0].1)
            );
        } else if t.tested > 0 {
            let _ = write!(s, "; no point differs from the default ({default})");
        }
        s.push_str(&tally_tail(sweep, &t, !all_undecided, why_empty));
    }
    if net == Net::Anisotropic {
        let random: Vec<&SummaryRow> = summary
            .iter()
            .filter(|r| {
                r.metric == name && r.network == Net::Random && r.convention == rows[0].convention
            })
            .collect();
        if !random.is_empty() {
            s.push_str(&against(
                sweep,
                rows,
                &random,
                |r| r.vs_random,
                "the random network",
            ));
        }
    }
    if let Some(counterpart) = reservoir_counterpart(name) {
        if rows.iter().any(|r| r.vs_reservoir.is_some()) {
            let reservoir: Vec<&SummaryRow> = summary
                .iter()
                .filter(|r| r.metric == counterpart && r.network == net)
                .collect();
            s.push_str(&against(
                sweep,
                rows,
                &reservoir,
                |r| r.vs_reservoir,
                "the reservoir read-out",
            ));
        }
    }
    s.push('.');
    Some(s)
}

/// `; differs from OTHER at k of n points (b below, a above)`, with the points the seeds cannot
/// decide and those not compared (rules 5 and 6).
fn against(
    sweep: &Sweep,
    rows: &[&SummaryRow],
    other: &[&SummaryRow],
    get: impl Fn(&SummaryRow) -> Option<Comparison>,
    what: &str,
) -> String {
    let t = tally(rows, get);
    if t.tested == 0 && t.no_data.is_empty() {
        return String::new();
    }
    let below = t.differs.iter().filter(|(_, c)| c.effect < 0.0).count();
    let mut s = if t.tested > 0 && t.undecidable.len() == t.tested {
        format!("; against {what} {}", cannot_decide(&t.undecidable[0].1))
    } else if t.tested > 0 && t.differs.is_empty() {
        let decided = t.tested - t.undecidable.len();
        if decided == 1 {
            format!("; no difference from {what} at the one point compared")
        } else {
            format!("; no difference from {what} at any of {decided} points")
        }
    } else if t.tested > 0 {
        let q_max = t.differs.iter().map(|(_, c)| c.q).fold(f64::NAN, f64::max);
        let mut seeds: Vec<String> = t.differs.iter().map(|(_, c)| c.seeds()).collect();
        seeds.dedup();
        let test = t
            .differs
            .first()
            .map(|(_, c)| {
                format!(
                    "; {}, {}; q ≤ {}",
                    c.test.label(),
                    seeds.join(" or "),
                    sig(q_max)
                )
            })
            .unwrap_or_default();
        format!(
            "; differs from {what} at {} of {} ({below} below, {} above{test})",
            t.differs.len(),
            if t.tested == 1 {
                "1 point".to_string()
            } else {
                format!("{} points", t.tested)
            },
            t.differs.len() - below
        )
    } else {
        String::new()
    };
    let other_empty = |r: &SummaryRow| {
        let mine = r.stats.n == 0;
        let theirs = other.iter().find(|o| o.point == r.point);
        match (mine, theirs) {
            (true, _) => why_empty(r),
            (false, Some(o)) => format!("{what} {}", why_empty(o)),
            (false, None) => format!("no value of {what}"),
        }
    };
    let all_undecided = t.tested > 0 && t.undecidable.len() == t.tested;
    s.push_str(&tally_tail(sweep, &t, !all_undecided, other_empty));
    s
}
