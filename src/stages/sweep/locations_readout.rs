//! The read-out over several input locations of a locations study (`readout_locations`): run by
//! [`super::SweepStage`] after the dissimilarity study. For each network and seed, one read-out is
//! trained on the first K locations of each set (location k → trajectory k) and, as the
//! baseline, each of those locations alone; the science is
//! [`crate::analysis::readout::multi`]. This file reads, tabulates, tests, draws and writes the
//! SWEEPS.md paragraph by its stated rule.
//!
//! | file | what |
//! |---|---|
//! | `locations_readout.parquet` | one row per (network, seed, set, K, read-out, location of the set): `network`, `seed: u64`, `set` (`far`, `adjacent`), `locations_k: u32`, `readout` (`reservoir`, `pool`), `position: u32` (k: trajectory k), `point: u32`, `trajectory: u32`, `nrmse: f64` (mean over x, y, z on the test trial), `nrmse_alone: f64` (the same location and trajectory fitted alone) |
//! | `locations_readout_summary.parquet` | one row per (network, set, K, read-out): `n`, `mean`, `sd`, `ci95_low`, `ci95_high` of the per-seed mean NRMSE, `alone_mean`, `mwu_p_vs_alone` (two-sided Mann–Whitney over seeds, NaN at K = 1), `mwu_p_far_vs_adjacent` (far rows, K ≥ 2; NaN otherwise) |
//! | `locations_readout_NAME.png/.svg` | NRMSE against K ([`crate::figures::locations_readout`]) |

use std::collections::BTreeMap;
use std::fmt::Write;

use anyhow::{Context, Result};
use rayon::prelude::*;

use super::locations::{member, seeds_of};
use super::{LocationsReadout, SweepMember};
use crate::analysis::readout::features::{bin_means, Binned, Recording};
use crate::analysis::readout::fit::Readout;
use crate::analysis::readout::multi::{choose_set, fit_locations, LocationSet, MultiFit};
use crate::analysis::readout::settings;
use crate::analysis::sweep::sig;
use crate::config::{LocationLayout, Net, Sweep};
use crate::figures::locations_readout::{ReadoutCurve, ReadoutFigure, ReadoutPanel};
use crate::pipeline::Ctx;
use crate::stages::save_figure;
use crate::stages::spikes::spikes_from_table;
use crate::stages::trajectories::targets_from_table;
use crate::stats::distributions::binom;
use crate::stats::mannwhitney::{mannwhitneyu, MwuMethod};
use crate::stats::summary::{summarise, Summary};
use crate::stats::Alternative;
use crate::table::{Column, Table};

/// Significance level of the paragraph's rule.
const ALPHA: f64 = 0.05;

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
}

/// One (network, set, K, read-out) over seeds.
struct SummaryRow {
    net: Net,
    set: LocationSet,
    k: usize,
    readout: Readout,
    stats: Summary,
    alone_mean: f64,
    p_vs_alone: f64,
    p_far_vs_adjacent: f64,
}

/// Runs the read-out; returns the paragraph for the sweep's SWEEPS.md section.
pub fn run_locations_readout(
    ctx: &mut Ctx,
    sweep: &Sweep,
    spikes: &[SweepMember],
    layouts: &[LocationLayout],
    plan: &LocationsReadout,
) -> Result<String> {
    let c = ctx.config().clone();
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
            for &point in &needed {
                let m = member(spikes, net, seed, point)?;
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
    let seeds = sweep.def.seeds as usize;
    Ok(paragraph(sweep, layouts, &ks, &summary, &silent, seeds))
}

/// The per-seed means of one (network, set, K, read-out): (K-location fit, alone).
fn seed_means(
    rows: &[Row],
    net: Net,
    set: LocationSet,
    k: usize,
    r: Readout,
) -> (Vec<f64>, Vec<f64>) {
    let mut by_seed: BTreeMap<u64, (f64, f64, usize)> = BTreeMap::new();
    for row in rows
        .iter()
        .filter(|x| x.net == net && x.set == set && x.k == k && x.readout == r)
    {
        let e = by_seed.entry(row.seed).or_insert((0.0, 0.0, 0));
        e.0 += row.nrmse;
        e.1 += row.alone;
        e.2 += 1;
    }
    by_seed
        .values()
        .map(|&(a, b, n)| (a / n as f64, b / n as f64))
        .unzip()
}

fn mwu_p(x: &[f64], y: &[f64]) -> f64 {
    let (x, y): (Vec<f64>, Vec<f64>) = (
        x.iter().copied().filter(|v| v.is_finite()).collect(),
        y.iter().copied().filter(|v| v.is_finite()).collect(),
    );
    mannwhitneyu(&x, &y, true, Alternative::TwoSided, MwuMethod::Auto)
        .map_or(f64::NAN, |t| t.pvalue)
}

fn summarise_rows(rows: &[Row], layouts: &[LocationLayout], ks: &[usize]) -> Vec<SummaryRow> {
    let mut out = Vec::new();
    for l in layouts {
        for readout in Readout::ALL {
            for &k in ks {
                let far = seed_means(rows, l.net, LocationSet::Far, k, readout);
                let adjacent = seed_means(rows, l.net, LocationSet::Adjacent, k, readout);
                for set in LocationSet::ALL {
                    let (fit, alone) = match set {
                        LocationSet::Far => &far,
                        LocationSet::Adjacent => &adjacent,
                    };
                    out.push(SummaryRow {
                        net: l.net,
                        set,
                        k,
                        readout,
                        stats: summarise(fit),
                        alone_mean: summarise(alone).mean,
                        p_vs_alone: if k == 1 { f64::NAN } else { mwu_p(fit, alone) },
                        p_far_vs_adjacent: if k == 1 || set != LocationSet::Far {
                            f64::NAN
                        } else {
                            mwu_p(&far.0, &adjacent.0)
                        },
                    });
                }
            }
        }
    }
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
            .with("nrmse_alone", f64s(&|r| r.alone)),
    )?;
    let strs = |f: &dyn Fn(&SummaryRow) -> &'static str| {
        Column::Str(summary.iter().map(|r| f(r).to_string()).collect())
    };
    let f64s = |f: &dyn Fn(&SummaryRow) -> f64| Column::F64(summary.iter().map(f).collect());
    ctx.write(
        "locations_readout_summary.parquet",
        &Table::new()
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
            .with("alone_mean", f64s(&|r| r.alone_mean))
            .with("mwu_p_vs_alone", f64s(&|r| r.p_vs_alone))
            .with("mwu_p_far_vs_adjacent", f64s(&|r| r.p_far_vs_adjacent)),
    )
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
    seeds: usize,
) -> String {
    let mut text = String::new();
    let _ = writeln!(
        text,
        "\n### Several trajectories from several inputs\n\nOne read-out trained on trials 0–23 of K locations, location k paired with trajectory k of the stand-ins, tested on trial 24 of each (the paper's generalisation read-outs: the reservoir's elastic net, the pool's least squares); NRMSE the mean over x, y, z and the K locations, then over seeds. Sets from the paper's patch: **far** (each next location the farthest from those chosen) and, as the control, **adjacent** (the nearest to the paper's patch). *Alone*: the same locations and trajectories, each with a read-out of its own. Rule: K locations cost accuracy when the K-location NRMSE differs from *alone* over seeds (Mann–Whitney, two-sided, p < {ALPHA}); far and adjacent differ by the same test. Data: `locations_readout.parquet`, `locations_readout_summary.parquet`; figure `figures/locations_readout_{}.png`.\n",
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
                            let star = if r.p_vs_alone < ALPHA { " *" } else { "" };
                            if k == 1 {
                                sig(r.stats.mean)
                            } else {
                                format!("{} (alone {}){star}", sig(r.stats.mean), sig(r.alone_mean))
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
    let _ = writeln!(text, "\n\\* differs from *alone* (p < {ALPHA}).\n");
    // With few seeds the exact two-sided test cannot reach the level at all: 2 / C(2n, n).
    let smallest_p = 2.0 / binom(2 * seeds as u64, seeds as u64);
    for l in layouts {
        if silent.contains(&l.net) {
            let _ = writeln!(
                text,
                "- **{}** network: silent at every location of the sets (no E spike in any seed): every read-out predicts the mean of its targets, so its NRMSE is that of a constant, and nothing is learnt from the inputs.",
                l.net.as_str()
            );
            continue;
        }
        for readout in Readout::ALL {
            let _ = writeln!(
                text,
                "- {}",
                sentence(summary, l.net, readout, ks, smallest_p)
            );
        }
    }
    text
}

/// One network's and read-out's finding by the rule.
fn sentence(
    summary: &[SummaryRow],
    net: Net,
    readout: Readout,
    ks: &[usize],
    smallest_p: f64,
) -> String {
    // What "no difference" means when the test cannot reach the level with these seeds.
    let none = || {
        if smallest_p >= ALPHA {
            format!(
                "no difference found, which the rule cannot decide with these seeds (the smallest exact two-sided p is {})",
                sig(smallest_p)
            )
        } else {
            "no difference at any K".to_string()
        }
    };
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
        let worse: Vec<String> = rows(set)
            .filter(|r| r.p_vs_alone < ALPHA)
            .map(|r| {
                let dir = if r.stats.mean > r.alone_mean {
                    "worse"
                } else {
                    "better"
                };
                format!(
                    "K = {} ({dir}: {} vs {}, p = {})",
                    r.k,
                    sig(r.stats.mean),
                    sig(r.alone_mean),
                    sig(r.p_vs_alone)
                )
            })
            .collect();
        if worse.is_empty() {
            none()
        } else {
            format!("differs from separate read-outs at {}", worse.join(", "))
        }
    };
    let far_adj: Vec<String> = rows(LocationSet::Far)
        .filter(|r| r.p_far_vs_adjacent < ALPHA)
        .filter_map(|r| {
            let adj = find(summary, net, LocationSet::Adjacent, r.k, readout)?;
            let dir = if r.stats.mean < adj.stats.mean {
                "better"
            } else {
                "worse"
            };
            Some(format!(
                "K = {} ({dir}: {} vs {})",
                r.k,
                sig(r.stats.mean),
                sig(adj.stats.mean)
            ))
        })
        .collect();
    format!(
        "{head} far locations — {}; adjacent — {}; far against adjacent: {}.",
        costs(LocationSet::Far),
        costs(LocationSet::Adjacent),
        if far_adj.is_empty() {
            none()
        } else {
            format!("differs at {}", far_adj.join(", "))
        }
    )
}
