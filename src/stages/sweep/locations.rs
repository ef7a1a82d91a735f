//! The locations study of a sweep (`study = "locations"`): run by [`super::SweepStage`]
//! after its metrics, on the E spikes of every (point, seed, network) — each point one input
//! location. The science is [`crate::analysis::locations`]; this file reads, tabulates, draws
//! and writes the SWEEPS.md paragraph by its stated rule.
//!
//! | file | what |
//! |---|---|
//! | `locations_pairs.parquet` | one row per (network, seed, pair of locations): `network`, `seed: u64`, `location_a: u32`, `location_b: u32` (point indices), `distance_grid_units: f64`, `dissimilarity: f64` (NaN if both silent) |
//! | `locations_seeds.parquet` | one row per (network, seed): `spearman_rho`, `floor_dissimilarity` (even vs odd trials, mean over locations), `between_networks_dissimilarity` (the same location in this seed's and the next seed's network, mean over locations) |
//! | `locations_summary.parquet` | one row per (network, statistic): `n`, `mean`, `sd`, `ci95_low`, `ci95_high` over seeds |
//! | `locations_NAME.png/.svg` | dissimilarity against distance per network ([`crate::figures::locations`]) |

use std::fmt::Write;

use anyhow::{Context, Result};

use super::SweepMember;
use crate::analysis::locations::{analyse_seed, dissimilarity, LocationActivity};
use crate::analysis::sweep::sig;
use crate::config::{LocationLayout, Net, Sweep};
use crate::figures::locations::{LocationsFigure, LocationsPanel};
use crate::pipeline::Ctx;
use crate::stages::save_figure;
use crate::stages::spikes::spikes_from_table;
use crate::stats::summary::{summarise, Summary};
use crate::table::{Column, Table};

/// The statistics summarised over seeds, in table order.
const STATISTICS: [&str; 3] = [
    "spearman_rho",
    "floor_dissimilarity",
    "between_networks_dissimilarity",
];

/// Runs the study; returns the paragraph for the sweep's SWEEPS.md section.
pub fn run_locations(
    ctx: &mut Ctx,
    sweep: &Sweep,
    spikes: &[SweepMember],
    layouts: &[LocationLayout],
) -> Result<String> {
    let c = ctx.config().clone();
    let bin_steps = c.stats.pca_bin_steps as usize;
    let (trials, steps) = (c.protocol.trials as usize, c.protocol.record_steps as usize);
    let mut pair_rows: Vec<PairRow> = Vec::new();
    let mut seed_rows: Vec<SeedRow> = Vec::new();
    let mut summary_rows: Vec<(Net, &str, Summary)> = Vec::new();
    let mut panels = Vec::new();
    let mut text = String::new();
    let _ = writeln!(
        text,
        "\n### Input locations: similar near, distinct far?\n\n{} locations (the points); D(A, B) = ‖A − B‖²_F / (‖A‖²_F + ‖B‖²_F) of the trial-averaged E activity (0 equal, 1 disjoint) in bins of {bin_steps} steps; floor: even against odd trials of one location; another network: the same location in the next seed's network. Rule: the hypothesis holds for a network when the 95 % CI over seeds of Spearman's ρ (distance against D, all pairs) lies above 0; locations count as distinct as another network's response from the first distance bin ({} grid units wide) whose mean D reaches that level. Data: `locations_pairs.parquet`, `locations_seeds.parquet`, `locations_summary.parquet`; figure `figures/locations_{}.png`.\n",
        sweep.points.len(),
        layouts.first().map_or(0, |l| l.patch_size),
        sweep.name
    );
    for layout in layouts {
        let net = layout.net;
        let seeds = seeds_of(spikes, net);
        let neurons = (layout.side as usize).pow(2);
        let n_loc = layout.corners.len();
        let mut alls: Vec<Vec<Vec<f64>>> = Vec::new();
        let mut rhos = Vec::new();
        let mut floors = Vec::new();
        // Pair (a, b) → D per seed.
        let mut pair_d: Vec<Vec<f64>> = Vec::new();
        let mut pair_dist: Vec<f64> = Vec::new();
        for (si, &seed) in seeds.iter().enumerate() {
            let mut acts = Vec::with_capacity(n_loc);
            for point in 0..n_loc {
                let m = member(spikes, net, seed, point)?;
                let s = spikes_from_table(&ctx.read(&m.id, "spikes_exc.parquet")?)?;
                acts.push(
                    LocationActivity::from_spikes(&s, trials, neurons, steps, bin_steps)
                        .with_context(|| format!("{}: spikes_exc.parquet", m.id))?,
                );
            }
            let r = analyse_seed(&acts, &layout.corners, layout.side);
            if si == 0 {
                pair_d = vec![Vec::new(); r.pairs.len()];
                pair_dist = r.pairs.iter().map(|p| p.distance).collect();
            }
            for (k, p) in r.pairs.iter().enumerate() {
                pair_d[k].push(p.dissimilarity);
                pair_rows.push(PairRow {
                    net,
                    seed,
                    a: p.a,
                    b: p.b,
                    distance: p.distance,
                    dissimilarity: p.dissimilarity,
                });
            }
            rhos.push(r.rho);
            floors.push(mean_finite(&r.within));
            alls.push(acts.into_iter().map(|a| a.all).collect());
        }
        let between: Vec<f64> = (0..seeds.len())
            .map(|i| {
                if seeds.len() < 2 {
                    return f64::NAN;
                }
                let j = (i + 1) % seeds.len();
                mean_finite(
                    &(0..n_loc)
                        .map(|p| dissimilarity(&alls[i][p], &alls[j][p]))
                        .collect::<Vec<_>>(),
                )
            })
            .collect();
        for (i, &seed) in seeds.iter().enumerate() {
            seed_rows.push(SeedRow {
                net,
                seed,
                rho: rhos[i],
                floor: floors[i],
                between: between[i],
            });
        }
        let stats: Vec<Summary> = [&rhos, &floors, &between]
            .iter()
            .map(|v| summarise(v))
            .collect();
        for (name, s) in STATISTICS.iter().zip(&stats) {
            summary_rows.push((net, name, s.clone()));
        }
        // Distance bins of one patch width.
        let width = layout.patch_size.max(1) as f64;
        let pair_means: Vec<(f64, f64)> = pair_dist
            .iter()
            .zip(&pair_d)
            .map(|(&d, v)| (d, mean_finite(v)))
            .collect();
        let n_bins = pair_dist.iter().fold(0.0f64, |m, &d| m.max(d)) / width;
        let bins: Vec<(f64, f64)> = (0..=n_bins.floor() as usize)
            .map(|k| {
                let (lo, hi) = (k as f64 * width, (k + 1) as f64 * width);
                let v: Vec<f64> = pair_means
                    .iter()
                    .filter(|(d, _)| *d >= lo && *d < hi)
                    .map(|(_, m)| *m)
                    .collect();
                ((lo + hi) / 2.0, mean_finite(&v))
            })
            .filter(|b| b.1.is_finite())
            .collect();
        let (rho, floor, other) = (&stats[0], &stats[1], &stats[2]);
        let holds = rho.ci95.0 > 0.0;
        let distinct = bins
            .iter()
            .find(|b| other.mean.is_finite() && b.1 >= other.mean)
            .map_or_else(
                || {
                    format!(
                        "at no distance up to {} grid units",
                        sig(pair_dist.iter().fold(0.0f64, |m, &d| m.max(d)))
                    )
                },
                |b| {
                    format!(
                        "from the bin {}–{} grid units on",
                        sig(b.0 - width / 2.0),
                        sig(b.0 + width / 2.0)
                    )
                },
            );
        if rho.n == 0 {
            let _ = writeln!(
                text,
                "- **{}** network: no seed has two locations with activity to compare (silent at every location): the hypothesis cannot be tested.",
                net.as_str()
            );
        } else {
            let _ = writeln!(
            text,
            "- **{}** network: Spearman ρ {} [{}, {}] over {} seeds — similar near, distinct far {}; D from {} (nearest bin) to {} (farthest bin); trial-to-trial floor {}, another network at the same location {}; locations are as distinct as another network's response {distinct}.",
            net.as_str(),
            sig(rho.mean),
            sig(rho.ci95.0),
            sig(rho.ci95.1),
            rho.n,
            if holds { "**holds**" } else { "does **not** hold" },
            bins.first().map_or("n/a".into(), |b| sig(b.1)),
            bins.last().map_or("n/a".into(), |b| sig(b.1)),
            sig(floor.mean),
            sig(other.mean),
        );
        }
        panels.push(LocationsPanel {
            net,
            pairs: pair_means,
            bins,
            floor: floor.mean,
            between_networks: other.mean,
            rho: (rho.mean, rho.ci95.0, rho.ci95.1),
        });
    }
    write_tables(ctx, &pair_rows, &seed_rows, &summary_rows)?;
    let fig = LocationsFigure {
        title: format!(
            "Sweep `{}`: dissimilarity of input locations against their distance ({} seeds)",
            sweep.name, sweep.def.seeds
        ),
        panels,
    };
    let size = (c.figures.width_px * 2, c.figures.height_px);
    save_figure(ctx, &format!("locations_{}", sweep.name), size, &fig)?;
    Ok(text)
}

/// One pair of locations in one network and seed (`locations_pairs.parquet`).
struct PairRow {
    net: Net,
    seed: u64,
    a: usize,
    b: usize,
    distance: f64,
    dissimilarity: f64,
}

/// One network and seed (`locations_seeds.parquet`).
struct SeedRow {
    net: Net,
    seed: u64,
    rho: f64,
    floor: f64,
    between: f64,
}

fn write_tables(
    ctx: &mut Ctx,
    pairs: &[PairRow],
    seeds: &[SeedRow],
    summary: &[(Net, &str, Summary)],
) -> Result<()> {
    let net = |n: Net| n.as_str().to_string();
    ctx.write(
        "locations_pairs.parquet",
        &Table::new()
            .with(
                "network",
                Column::Str(pairs.iter().map(|r| net(r.net)).collect()),
            )
            .with("seed", Column::U64(pairs.iter().map(|r| r.seed).collect()))
            .with(
                "location_a",
                Column::U32(pairs.iter().map(|r| r.a as u32).collect()),
            )
            .with(
                "location_b",
                Column::U32(pairs.iter().map(|r| r.b as u32).collect()),
            )
            .with(
                "distance_grid_units",
                Column::F64(pairs.iter().map(|r| r.distance).collect()),
            )
            .with(
                "dissimilarity",
                Column::F64(pairs.iter().map(|r| r.dissimilarity).collect()),
            ),
    )?;
    ctx.write(
        "locations_seeds.parquet",
        &Table::new()
            .with(
                "network",
                Column::Str(seeds.iter().map(|r| net(r.net)).collect()),
            )
            .with("seed", Column::U64(seeds.iter().map(|r| r.seed).collect()))
            .with(
                "spearman_rho",
                Column::F64(seeds.iter().map(|r| r.rho).collect()),
            )
            .with(
                "floor_dissimilarity",
                Column::F64(seeds.iter().map(|r| r.floor).collect()),
            )
            .with(
                "between_networks_dissimilarity",
                Column::F64(seeds.iter().map(|r| r.between).collect()),
            ),
    )?;
    let f64s = |f: &dyn Fn(&Summary) -> f64| Column::F64(summary.iter().map(|r| f(&r.2)).collect());
    ctx.write(
        "locations_summary.parquet",
        &Table::new()
            .with(
                "network",
                Column::Str(summary.iter().map(|r| net(r.0)).collect()),
            )
            .with(
                "statistic",
                Column::Str(summary.iter().map(|r| r.1.to_string()).collect()),
            )
            .with(
                "n",
                Column::U32(summary.iter().map(|r| r.2.n as u32).collect()),
            )
            .with("mean", f64s(&|s| s.mean))
            .with("sd", f64s(&|s| s.sd))
            .with("ci95_low", f64s(&|s| s.ci95.0))
            .with("ci95_high", f64s(&|s| s.ci95.1)),
    )
}

/// The seeds of one network's spikes stages, in order.
pub(super) fn seeds_of(spikes: &[SweepMember], net: Net) -> Vec<u64> {
    let mut seeds: Vec<u64> = spikes
        .iter()
        .filter(|m| m.id.net == Some(net))
        .map(|m| m.seed)
        .collect();
    seeds.sort();
    seeds.dedup();
    seeds
}

/// The spikes stage of one (network, seed, point).
pub(super) fn member(
    spikes: &[SweepMember],
    net: Net,
    seed: u64,
    point: usize,
) -> Result<&SweepMember> {
    spikes
        .iter()
        .find(|m| m.id.net == Some(net) && m.seed == seed && m.point == point)
        .with_context(|| format!("internal: no spikes of point {point}, seed {seed}"))
}

fn mean_finite(v: &[f64]) -> f64 {
    let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if f.is_empty() {
        f64::NAN
    } else {
        f.iter().sum::<f64>() / f.len() as f64
    }
}
