//! The read-out over several input locations of a locations study (`readout_locations`): run by
//! [`super::SweepStage`] after the dissimilarity study. For each network and seed, one read-out is
//! trained on the first K locations of each set (location k → trajectory k) and, as the
//! baseline, each of those locations alone; the science is
//! [`crate::analysis::readout::multi`], the tests [`crate::analysis::sweep::compare`]. This file
//! reads, tabulates, tests, draws and writes the SWEEPS.md paragraph and the study's FINDINGS.md
//! sentences by their stated rule. A fit with a silent location (the silence rule of
//! `crate::analysis::activity`, outside that location's input patch) enters no mean or test.
//!
//! | file | what |
//! |---|---|
//! | `locations_readout.parquet` | one row per (network, seed, set, K, read-out, location of the set): `network`, `seed: u64`, `set` (`far`, `adjacent`), `locations_k: u32`, `readout` (`reservoir`, `pool`), `position: u32` (k: trajectory k), `point: u32`, `trajectory: u32`, `nrmse: f64` (mean over x, y, z on the test trial), `nrmse_alone: f64` (the same location and trajectory fitted alone), `silent: bool` (this location is silent) |
//! | `locations_readout_summary.parquet` | one row per (network, set, K, read-out): `n`, `mean`, `sd`, `ci95_low`, `ci95_high` of the per-seed mean NRMSE over the seeds whose K locations are all active, `silent_seeds`, `alone_mean`; the families `vs_alone` (K ≥ 2) and `far_vs_adjacent` (far rows, K ≥ 2), both paired by seed: `F_test`, `F_p`, `F_q`, `F_min_p`, `F_effect`, `F_effect_ci95_low`, `F_effect_ci95_high` (empty test and NaN where a family does not apply) |
//! | `locations_readout_NAME.png/.svg` | NRMSE against K ([`crate::figures::locations_readout`]) |

use std::collections::BTreeMap;
use std::fmt::Write;

use anyhow::{Context, Result};
use rayon::prelude::*;

use super::locations::{member, seeds_of};
use super::{with_comparisons, ChainShape, LocationsReadout, SweepMember};
use crate::analysis::activity::activity;
use crate::analysis::readout::features::{bin_means, Binned, Recording};
use crate::analysis::readout::fit::Readout;
use crate::analysis::readout::multi::{choose_set, fit_locations, LocationSet, MultiFit};
use crate::analysis::readout::settings;
use crate::analysis::sweep::compare::{assign_q, Comparison, Verdict};
use crate::analysis::sweep::sig;
use crate::analysis::sweep::{cannot_decide, test_note};
use crate::config::{LocationLayout, Net, Sweep};
use crate::figures::locations_readout::{ReadoutCurve, ReadoutFigure, ReadoutPanel};
use crate::pipeline::Ctx;
use crate::stages::save_figure;
use crate::stages::spikes::spikes_from_table;
use crate::stages::trajectories::targets_from_table;
use crate::stats::summary::{summarise, Summary};
use crate::table::{Column, Table};

/// The comparison families of `locations_readout_summary.parquet`.
const FAMILIES: [&str; 2] = ["vs_alone", "far_vs_adjacent"];

/// One location of one fit.
struct Row {
    net: Net,
    seed: u64,
    set: LocationSet,
    k: usize,
    readout: Readout,
    position: usize,
    point: usize,
    trajectory: usize,
    nrmse: f64,
    alone: f64,
    silent: bool,
}

/// One (network, set, K, read-out) over seeds.
struct SummaryRow {
    net: Net,
    set: LocationSet,
    k: usize,
    readout: Readout,
    stats: Summary,
    silent_seeds: usize,
    alone_mean: f64,
    vs_alone: Option<Comparison>,
    far_vs_adjacent: Option<Comparison>,
}

impl SummaryRow {
    fn family(&self, i: usize) -> Option<&Comparison> {
        [&self.vs_alone, &self.far_vs_adjacent][i].as_ref()
    }
}

/// Runs the read-out; returns the paragraph for the sweep's SWEEPS.md section.
pub fn run_locations_readout(
    ctx: &mut Ctx,
    sweep: &Sweep,
    spikes: &[SweepMember],
    shapes: &[ChainShape],
    layouts: &[LocationLayout],
    plan: &LocationsReadout,
) -> Result<(String, Vec<String>)> {
    let c = ctx.config().clone();
    let floor = c.stats.silent_below_spikes_per_neuron_trial;
    let s = settings(&c);
    let targets = targets_from_table(&ctx.read(&plan.trajectories, "targets.parquet")?)?;
    let ks: Vec<usize> = sweep
        .def
        .readout_locations
        .iter()
        .map(|&k| k as usize)
        .collect();
    let k_max = *ks.last().context("internal: no K")?;
    let rec = |neurons: usize| Recording {
        trials: c.protocol.trials as usize,
        steps: c.protocol.record_steps as usize,
        neurons,
    };
    let (bin_steps, n_bins) = (c.readout.bin_steps as usize, c.readout.n_bins as usize);
    let mut rows = Vec::new();
    // Networks with no E spike at any location of the sets, in any seed.
    let mut silent: Vec<Net> = Vec::new();
    for (layout, &n_pool) in layouts.iter().zip(&plan.pool_neurons) {
        let mut any_spike = false;
        let net = layout.net;
        let reference = layout
            .reference
            .context("internal: a read-out over locations without a reference point")?;
        let sets: Vec<(LocationSet, Vec<usize>)> = LocationSet::ALL
            .iter()
            .map(|&set| {
                Ok((
                    set,
                    choose_set(set, &layout.corners, layout.side, reference, k_max)?,
                ))
            })
            .collect::<Result<_>>()?;
        // Every (point, trajectory) a set pairs, fitted alone; and every (set, K).
        let mut alone_jobs: Vec<(usize, usize)> = sets
            .iter()
            .flat_map(|(_, pts)| pts.iter().enumerate().map(|(k, &p)| (p, k)))
            .collect();
        alone_jobs.sort();
        alone_jobs.dedup();
        let mut needed: Vec<usize> = alone_jobs.iter().map(|j| j.0).collect();
        needed.sort();
        needed.dedup();
        let seeds = seeds_of(spikes, net);
        let fits_per_seed = alone_jobs.len() + sets.len() * ks.len();
        let bar = ctx.progress_bar(
            (seeds.len() * fits_per_seed) as u64,
            &format!("{} location read-outs", net.as_str()),
        );
        for &seed in &seeds {
            let mut exc: BTreeMap<usize, Binned> = BTreeMap::new();
            let mut pool: BTreeMap<usize, Binned> = BTreeMap::new();
            let mut silent: BTreeMap<usize, bool> = BTreeMap::new();
            for &point in &needed {
                let m = member(spikes, net, seed, point)?;
                let input = &shapes
                    .iter()
                    .find(|x| x.point == point && x.net == net)
                    .with_context(|| format!("internal: no input patch of point {point}"))?
                    .input;
                let sp = spikes_from_table(&ctx.read(&m.id, "spikes_exc.parquet")?)?;
                let a = activity(
                    &sp,
                    c.protocol.trials as usize,
                    (layout.side as usize).pow(2),
                    input,
                )
                .with_context(|| format!("{}: spikes_exc.parquet", m.id))?;
                silent.insert(point, a.is_silent(floor));
                for (file, neurons, into) in [
                    (
                        "spikes_exc.parquet",
                        (layout.side as usize).pow(2),
                        &mut exc,
                    ),
                    ("spikes_pool.parquet", n_pool as usize, &mut pool),
                ] {
                    let sp = spikes_from_table(&ctx.read(&m.id, file)?)?;
                    let b = bin_means(&sp, rec(neurons), bin_steps, n_bins)
                        .with_context(|| format!("{}: {file}", m.id))?;
                    into.insert(point, b);
                }
            }
            any_spike |= exc.values().any(|b| b.max_count() > 0);
            let fit = |points: &[usize]| -> Result<MultiFit> {
                let res: Vec<&Binned> = points.iter().map(|p| &exc[p]).collect();
                let poo: Vec<&Binned> = points.iter().map(|p| &pool[p]).collect();
                let trajectories: Vec<usize> = (0..points.len()).collect();
                let f = fit_locations(&res, &poo, &targets, &trajectories, &s);
                bar.inc(1);
                f
            };
            let alone: BTreeMap<(usize, usize), (f64, f64)> = alone_jobs
                .par_iter()
                .map(|&(point, traj)| {
                    let res = [&exc[&point]];
                    let poo = [&pool[&point]];
                    let f = fit_locations(&res, &poo, &targets, &[traj], &s)?;
                    bar.inc(1);
                    Ok(((point, traj), (f.reservoir[0], f.pool[0])))
                })
                .collect::<Result<_>>()
                .with_context(|| {
                    format!("{} network, seed {seed}: one location alone", net.as_str())
                })?;
            let jobs: Vec<(LocationSet, usize, &[usize])> = sets
                .iter()
                .flat_map(|(set, pts)| ks.iter().map(move |&k| (*set, k, &pts[..k])))
                .collect();
            let fits: Vec<MultiFit> = jobs
                .par_iter()
                .map(|(_, _, pts)| fit(pts))
                .collect::<Result<_>>()
                .with_context(|| {
                    format!(
                        "{} network, seed {seed}: a read-out over locations",
                        net.as_str()
                    )
                })?;
            for ((set, k, pts), f) in jobs.iter().zip(&fits) {
                for (readout, values) in
                    [(Readout::Reservoir, &f.reservoir), (Readout::Pool, &f.pool)]
                {
                    for (position, (&point, &nrmse)) in pts.iter().zip(values).enumerate() {
                        let a = alone[&(point, position)];
                        rows.push(Row {
                            net,
                            seed,
                            set: *set,
                            k: *k,
                            readout,
                            position,
                            point,
                            trajectory: position,
                            nrmse,
                            alone: if readout == Readout::Reservoir {
                                a.0
                            } else {
                                a.1
                            },
                            silent: silent[&point],
                        });
                    }
                }
            }
        }
        bar.finish_and_clear();
        if !any_spike {
            silent.push(net);
        }
    }
    let summary = summarise_rows(&rows, layouts, &ks);
    write_tables(ctx, &rows, &summary)?;
    let fig = figure(sweep, layouts, &summary, &silent);
    let size = (c.figures.width_px * 2, c.figures.height_px * 2);
    save_figure(
        ctx,
        &format!("locations_readout_{}", sweep.name),
        size,
        &fig,
    )?;
    let (text, sentences) = paragraph(sweep, layouts, &ks, &summary, &silent);
    Ok((text, sentences))
}

/// The per-seed means of one (network, set, K, read-out), in seed order: (seed, K-location fit,
/// the same locations alone, whether a location of the set is silent). A seed with a silent
/// location has NaN means: silence is not a score.
fn seed_means(
    rows: &[Row],
    net: Net,
    set: LocationSet,
    k: usize,
    r: Readout,
) -> Vec<(u64, f64, f64, bool)> {
    let mut by_seed: BTreeMap<u64, (f64, f64, usize, bool)> = BTreeMap::new();
    for row in rows
        .iter()
        .filter(|x| x.net == net && x.set == set && x.k == k && x.readout == r)
    {
        let e = by_seed.entry(row.seed).or_insert((0.0, 0.0, 0, false));
        e.0 += row.nrmse;
        e.1 += row.alone;
        e.2 += 1;
        e.3 |= row.silent;
    }
    by_seed
        .into_iter()
        .map(|(seed, (a, b, n, silent))| {
            if silent {
                (seed, f64::NAN, f64::NAN, true)
            } else {
                (seed, a / n as f64, b / n as f64, false)
            }
        })
        .collect()
}

fn summarise_rows(rows: &[Row], layouts: &[LocationLayout], ks: &[usize]) -> Vec<SummaryRow> {
    let mut out = Vec::new();
    for l in layouts {
        for readout in Readout::ALL {
            for &k in ks {
                let far = seed_means(rows, l.net, LocationSet::Far, k, readout);
                let adjacent = seed_means(rows, l.net, LocationSet::Adjacent, k, readout);
                for set in LocationSet::ALL {
                    let means = match set {
                        LocationSet::Far => &far,
                        LocationSet::Adjacent => &adjacent,
                    };
                    let fit: Vec<f64> = means.iter().map(|m| m.1).collect();
                    let alone: Vec<f64> = means.iter().map(|m| m.2).collect();
                    let far_vs_adjacent = (k > 1 && set == LocationSet::Far).then(|| {
                        let pairs: Vec<(f64, f64)> = far
                            .iter()
                            .map(|f| {
                                let a = adjacent
                                    .iter()
                                    .find(|a| a.0 == f.0)
                                    .map_or(f64::NAN, |a| a.1);
                                (f.1, a)
                            })
                            .collect();
                        Comparison::paired(&pairs)
                    });
                    out.push(SummaryRow {
                        net: l.net,
                        set,
                        k,
                        readout,
                        stats: summarise(&fit),
                        silent_seeds: means.iter().filter(|m| m.3).count(),
                        alone_mean: summarise(&alone).mean,
                        vs_alone: (k > 1).then(|| {
                            Comparison::paired(
                                &fit.iter()
                                    .copied()
                                    .zip(alone.iter().copied())
                                    .collect::<Vec<_>>(),
                            )
                        }),
                        far_vs_adjacent,
                    });
                }
            }
        }
    }
    // q over the read-out study's comparisons: every network, read-out, set, K and family.
    let mut all: Vec<&mut Comparison> = out
        .iter_mut()
        .flat_map(|r| [r.vs_alone.as_mut(), r.far_vs_adjacent.as_mut()])
        .flatten()
        .collect();
    assign_q(&mut all);
    out
}

fn write_tables(ctx: &mut Ctx, rows: &[Row], summary: &[SummaryRow]) -> Result<()> {
    let strs = |f: &dyn Fn(&Row) -> &'static str| {
        Column::Str(rows.iter().map(|r| f(r).to_string()).collect())
    };
    let u32s = |f: &dyn Fn(&Row) -> usize| Column::U32(rows.iter().map(|r| f(r) as u32).collect());
    let f64s = |f: &dyn Fn(&Row) -> f64| Column::F64(rows.iter().map(f).collect());
    ctx.write(
        "locations_readout.parquet",
        &Table::new()
            .with("network", strs(&|r| r.net.as_str()))
            .with("seed", Column::U64(rows.iter().map(|r| r.seed).collect()))
            .with("set", strs(&|r| r.set.as_str()))
            .with("locations_k", u32s(&|r| r.k))
            .with("readout", strs(&|r| r.readout.as_str()))
            .with("position", u32s(&|r| r.position))
            .with("point", u32s(&|r| r.point))
            .with("trajectory", u32s(&|r| r.trajectory))
            .with("nrmse", f64s(&|r| r.nrmse))
            .with("nrmse_alone", f64s(&|r| r.alone))
            .with(
                "silent",
                Column::Bool(rows.iter().map(|r| r.silent).collect()),
            ),
    )?;
    let strs = |f: &dyn Fn(&SummaryRow) -> &'static str| {
        Column::Str(summary.iter().map(|r| f(r).to_string()).collect())
    };
    let f64s = |f: &dyn Fn(&SummaryRow) -> f64| Column::F64(summary.iter().map(f).collect());
    let mut t = Table::new()
        .with("network", strs(&|r| r.net.as_str()))
        .with("set", strs(&|r| r.set.as_str()))
        .with(
            "locations_k",
            Column::U32(summary.iter().map(|r| r.k as u32).collect()),
        )
        .with("readout", strs(&|r| r.readout.as_str()))
        .with(
            "n",
            Column::U32(summary.iter().map(|r| r.stats.n as u32).collect()),
        )
        .with("mean", f64s(&|r| r.stats.mean))
        .with("sd", f64s(&|r| r.stats.sd))
        .with("ci95_low", f64s(&|r| r.stats.ci95.0))
        .with("ci95_high", f64s(&|r| r.stats.ci95.1))
        .with(
            "silent_seeds",
            Column::U32(summary.iter().map(|r| r.silent_seeds as u32).collect()),
        )
        .with("alone_mean", f64s(&|r| r.alone_mean));
    for (fi, family) in FAMILIES.iter().enumerate() {
        let cs: Vec<Option<&Comparison>> = summary.iter().map(|r| r.family(fi)).collect();
        t = with_comparisons(t, family, &cs);
    }
    ctx.write("locations_readout_summary.parquet", &t)
}

fn find(
    summary: &[SummaryRow],
    net: Net,
    set: LocationSet,
    k: usize,
    readout: Readout,
) -> Option<&SummaryRow> {
    summary
        .iter()
        .find(|r| r.net == net && r.set == set && r.k == k && r.readout == readout)
}

fn figure(
    sweep: &Sweep,
    layouts: &[LocationLayout],
    summary: &[SummaryRow],
    silent: &[Net],
) -> ReadoutFigure {
    let mut panels = Vec::new();
    for readout in Readout::ALL {
        for l in layouts {
            let curves = LocationSet::ALL
                .iter()
                .map(|&set| {
                    let pts: Vec<&SummaryRow> = summary
                        .iter()
                        .filter(|r| r.net == l.net && r.set == set && r.readout == readout)
                        .collect();
                    ReadoutCurve {
                        label: set.as_str(),
                        points: pts
                            .iter()
                            .map(|r| (r.k as f64, r.stats.mean, r.stats.ci95.0, r.stats.ci95.1))
                            .collect(),
                        alone: pts.iter().map(|r| (r.k as f64, r.alone_mean)).collect(),
                    }
                })
                .collect();
            panels.push(ReadoutPanel {
                net: l.net,
                readout: readout.as_str(),
                curves,
                silent: silent.contains(&l.net),
            });
        }
    }
    ReadoutFigure {
        title: format!(
            "Sweep `{}`: one read-out for K input locations (location k → trajectory k; {} seeds)",
            sweep.name, sweep.def.seeds
        ),
        columns: layouts.len(),
        panels,
    }
}

fn paragraph(
    sweep: &Sweep,
    layouts: &[LocationLayout],
    ks: &[usize],
    summary: &[SummaryRow],
    silent: &[Net],
) -> (String, Vec<String>) {
    let mut text = String::new();
    let _ = writeln!(
        text,
        "\n### Several trajectories from several inputs\n\nOne read-out trained on trials 0–23 of K locations, location k paired with trajectory k of the stand-ins, tested on trial 24 of each (the paper's generalisation read-outs: the reservoir's elastic net, the pool's least squares); NRMSE the mean over x, y, z and the K locations, then over seeds. Sets from the paper's patch: **far** (each next location the farthest from those chosen) and, as the control, **adjacent** (the nearest to the paper's patch). *Alone*: the same locations and trajectories, each with a read-out of its own. A seed whose set has a silent location (rule 1) enters no mean or test of that set. Rule: K locations cost accuracy when the K-location NRMSE differs from *alone* over the seeds; far and adjacent differ by the same rule at each K (both paired by seed: Wilcoxon signed-rank, two-sided; q < 0.05 by Benjamini–Hochberg over the read-out's comparisons; \"cannot decide\" where the seeds cannot reach p < 0.05). Data: `locations_readout.parquet`, `locations_readout_summary.parquet`; figure `figures/locations_readout_{}.png`.\n",
        sweep.name
    );
    let _ = writeln!(
        text,
        "| network | read-out | set | {} |\n|---|---|---|{}",
        ks.iter()
            .map(|k| format!("K = {k}"))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(ks.len())
    );
    for l in layouts {
        for readout in Readout::ALL {
            for set in LocationSet::ALL {
                let cells: Vec<String> = ks
                    .iter()
                    .map(|&k| {
                        find(summary, l.net, set, k, readout).map_or("n/a".into(), |r| {
                            let star = match r.vs_alone.map(|c| c.verdict()) {
                                Some(Verdict::Differs) => " *",
                                _ => "",
                            };
                            let mean = if r.stats.n == 0 {
                                "silent".to_string()
                            } else {
                                sig(r.stats.mean)
                            };
                            if k == 1 {
                                mean
                            } else {
                                format!("{mean} (alone {}){star}", sig(r.alone_mean))
                            }
                        })
                    })
                    .collect();
                let _ = writeln!(
                    text,
                    "| {} | {} | {} | {} |",
                    l.net.as_str(),
                    readout.as_str(),
                    set.as_str(),
                    cells.join(" | ")
                );
            }
        }
    }
    let _ = writeln!(text, "\n\\* differs from *alone* (q < 0.05).\n");
    let mut sentences = Vec::new();
    for l in layouts {
        if silent.contains(&l.net) {
            let s = format!(
                "**{}** network: silent at every location of the sets (no E spike in any seed): every read-out predicts the mean of its targets, nothing is learnt from the inputs, and nothing is tested.",
                l.net.as_str()
            );
            let _ = writeln!(text, "- {s}");
            sentences.push(s);
            continue;
        }
        for readout in Readout::ALL {
            let s = sentence(summary, l.net, readout, ks);
            let _ = writeln!(text, "- {s}");
            sentences.push(s);
        }
    }
    (text, sentences)
}

/// `K = 2 (worse: 0.14 vs 0.045; +0.09 [0.07, 0.11]; Wilcoxon …; q = …)`.
fn difference(r: &SummaryRow, c: &Comparison, other: f64, better_if_lower: bool) -> String {
    let dir = if (c.effect < 0.0) == better_if_lower {
        "better"
    } else {
        "worse"
    };
    format!(
        "K = {} ({dir}: {} vs {}; {}{} [{}, {}]; {})",
        r.k,
        sig(r.stats.mean),
        sig(other),
        if c.effect > 0.0 { "+" } else { "" },
        sig(c.effect),
        sig(c.ci95.0),
        sig(c.ci95.1),
        test_note(c)
    )
}

/// What the K ≥ 2 comparisons of one kind say: the differing K, or why none is claimed.
fn verdicts(rows: &[(&SummaryRow, Comparison, f64)]) -> String {
    let differs: Vec<String> = rows
        .iter()
        .filter(|(_, c, _)| c.verdict() == Verdict::Differs)
        .map(|(r, c, other)| difference(r, c, *other, true))
        .collect();
    if !differs.is_empty() {
        let mut s = format!("differs at {}", differs.join(", "));
        let undecided: Vec<String> = rows
            .iter()
            .filter(|(_, c, _)| c.verdict() == Verdict::CannotDecide)
            .map(|(r, _, _)| format!("K = {}", r.k))
            .collect();
        if !undecided.is_empty() {
            let _ = write!(s, " (the seeds cannot decide at {})", undecided.join(", "));
        }
        return s;
    }
    let tested: Vec<&Comparison> = rows
        .iter()
        .map(|x| &x.1)
        .filter(|c| c.verdict() != Verdict::NoData)
        .collect();
    if tested.is_empty() {
        "nothing to compare (silent)".into()
    } else if tested.iter().all(|c| c.verdict() == Verdict::CannotDecide) {
        format!("no difference claimed: {}", cannot_decide(tested[0]))
    } else {
        let q_min = tested.iter().map(|c| c.q).fold(f64::NAN, f64::min);
        format!("no difference at any K (smallest q {})", sig(q_min))
    }
}

/// One network's and read-out's finding by the rule.
fn sentence(summary: &[SummaryRow], net: Net, readout: Readout, ks: &[usize]) -> String {
    let head = format!(
        "**{}** network, {} read-out:",
        net.as_str(),
        readout.as_str()
    );
    let multi: Vec<usize> = ks.iter().copied().filter(|&k| k > 1).collect();
    if multi.is_empty() {
        return format!("{head} K = 1 only: nothing to compare.");
    }
    let rows = |set| {
        multi
            .iter()
            .filter_map(move |&k| find(summary, net, set, k, readout))
    };
    if rows(LocationSet::Far)
        .chain(rows(LocationSet::Adjacent))
        .all(|r| r.stats.n == 0)
    {
        return format!("{head} no finite NRMSE (silent at the locations).");
    }
    let costs = |set| -> String {
        let v: Vec<(&SummaryRow, Comparison, f64)> = rows(set)
            .filter_map(|r| r.vs_alone.map(|c| (r, c, r.alone_mean)))
            .collect();
        verdicts(&v)
    };
    let far_adj: Vec<(&SummaryRow, Comparison, f64)> = rows(LocationSet::Far)
        .filter_map(|r| {
            let adj = find(summary, net, LocationSet::Adjacent, r.k, readout)?;
            r.far_vs_adjacent.map(|c| (r, c, adj.stats.mean))
        })
        .collect();
    let silent_note = {
        let s: usize = rows(LocationSet::Far)
            .chain(rows(LocationSet::Adjacent))
            .map(|r| r.silent_seeds)
            .sum();
        if s == 0 {
            String::new()
        } else {
            format!(" ({s} seed-sets with a silent location left out)")
        }
    };
    format!(
        "{head}{silent_note} far locations against alone — {}; adjacent against alone — {}; far against adjacent — {}.",
        costs(LocationSet::Far),
        costs(LocationSet::Adjacent),
        verdicts(&far_adj)
    )
}
