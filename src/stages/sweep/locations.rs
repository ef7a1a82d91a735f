//! The locations study of a sweep (`study = "locations"`): run by [`super::SweepStage`]
//! after its metrics, on the E spikes of every (point, seed, network) — each point one input
//! location. The science is [`crate::analysis::locations`] (dissimilarities) and
//! [`crate::analysis::sweep::compare`] (tests); this file reads, tabulates, draws and writes the
//! SWEEPS.md paragraph and the study's FINDINGS.md sentences by their stated rule.
//!
//! | file | what |
//! |---|---|
//! | `locations_pairs.parquet` | one row per (network, seed, pair of locations): `network`, `seed: u64`, `location_a: u32`, `location_b: u32` (point indices), `distance_grid_units: f64`, `dissimilarity: f64`, `dissimilarity_normalised: f64` (both outside the two input patches; NaN if either location is silent) |
//! | `locations_seeds.parquet` | one row per (network, seed): `spearman_rho` (distance against the normalised D), `spearman_rho_unnormalised`, `floor_dissimilarity` (even vs odd trials, mean over active locations), `between_networks_dissimilarity` (the same location in this seed's and the next seed's network, mean over locations active in both), `silent_locations: u32` |
//! | `locations_summary.parquet` | one row per (network, statistic): `n`, `mean`, `sd`, `ci95_low`, `ci95_high` over seeds; for `spearman_rho`, the comparison families `vs_zero` (Wilcoxon signed-rank of ρ against 0) and `vs_random` (Mann–Whitney, anisotropic rows): `F_test`, `F_p`, `F_q`, `F_min_p`, `F_effect`, `F_effect_ci95_low`, `F_effect_ci95_high` |
//! | `locations_NAME.png/.svg` | dissimilarity against distance per network ([`crate::figures::locations`]) |

use std::fmt::Write;

use crate::stats::summary::mean_finite;
use anyhow::{Context, Result};

use super::{with_comparisons, ChainShape, SweepMember};
use crate::analysis::activity::activity;
use crate::analysis::locations::{
    analyse_seed, normalised_dissimilarity, without_patches, LocationActivity,
};
use crate::analysis::sweep::compare::{assign_q, Comparison, Verdict};
use crate::analysis::sweep::{cannot_decide, sig, test_note};
use crate::config::{LocationLayout, Net, Sweep};
use crate::figures::locations::{LocationsFigure, LocationsPanel};
use crate::pipeline::Ctx;
use crate::stages::save_figure;
use crate::stages::spikes::spikes_from_table;
use crate::stats::summary::{summarise, Summary};
use crate::table::{Column, Table};

/// The statistics summarised over seeds, in table order.
const STATISTICS: [&str; 5] = [
    "spearman_rho",
    "spearman_rho_unnormalised",
    "floor_dissimilarity",
    "between_networks_dissimilarity",
    "silent_locations",
];

/// The comparison families of `locations_summary.parquet`.
const FAMILIES: [&str; 2] = ["vs_zero", "vs_random"];

/// One network's numbers over seeds.
struct NetStudy {
    net: Net,
    seeds: Vec<u64>,
    rho: Vec<f64>,
    stats: Vec<Summary>,
    /// (bin centre, mean D̂) of the distance bins; the largest distance.
    bins: Vec<(f64, f64)>,
    max_distance: f64,
    pair_means: Vec<(f64, f64)>,
    silent: Vec<usize>,
    locations: usize,
    width: f64,
}

/// Runs the study; returns the paragraph for the sweep's SWEEPS.md section and its findings
/// (one sentence per network).
pub fn run_locations(
    ctx: &mut Ctx,
    sweep: &Sweep,
    spikes: &[SweepMember],
    shapes: &[ChainShape],
    layouts: &[LocationLayout],
) -> Result<(String, Vec<String>)> {
    let c = ctx.config().clone();
    let bin_steps = c.stats.pca_bin_steps as usize;
    let floor_rate = c.stats.silent_below_spikes_per_neuron_trial;
    let (trials, steps) = (c.protocol.trials as usize, c.protocol.record_steps as usize);
    let mut pair_rows: Vec<PairRow> = Vec::new();
    let mut seed_rows: Vec<SeedRow> = Vec::new();
    let mut studies: Vec<NetStudy> = Vec::new();
    for layout in layouts {
        let net = layout.net;
        let seeds = seeds_of(spikes, net);
        let neurons = (layout.side as usize).pow(2);
        let n_loc = layout.corners.len();
        let patches: Vec<Vec<u32>> = (0..n_loc)
            .map(|p| {
                shapes
                    .iter()
                    .find(|s| s.point == p && s.net == net)
                    .map(|s| s.input.clone())
                    .with_context(|| format!("internal: no input patch of point {p}"))
            })
            .collect::<Result<_>>()?;
        let mut alls: Vec<Vec<Option<Vec<f64>>>> = Vec::new();
        let (mut rhos, mut rhos_raw, mut floors, mut silent_counts) =
            (vec![], vec![], vec![], vec![]);
        // Pair (a, b) → D̂ per seed.
        let mut pair_d: Vec<Vec<f64>> = Vec::new();
        let mut pair_dist: Vec<f64> = Vec::new();
        let mut bins = 0;
        for (si, &seed) in seeds.iter().enumerate() {
            let mut acts = Vec::with_capacity(n_loc);
            let mut silent = Vec::with_capacity(n_loc);
            for (point, patch) in patches.iter().enumerate() {
                let m = member(spikes, net, seed, point)?;
                let s = spikes_from_table(&ctx.read(&m.id, "spikes_exc.parquet")?)?;
                let a = activity(&s, trials, neurons, patch)
                    .with_context(|| format!("{}: spikes_exc.parquet", m.id))?;
                silent.push(a.is_silent(floor_rate));
                acts.push(
                    LocationActivity::from_spikes(&s, trials, neurons, steps, bin_steps)
                        .with_context(|| format!("{}: spikes_exc.parquet", m.id))?,
                );
            }
            bins = acts[0].bins;
            let r = analyse_seed(&acts, &layout.corners, layout.side, &patches, &silent);
            if si == 0 {
                pair_d = vec![Vec::new(); r.pairs.len()];
                pair_dist = r.pairs.iter().map(|p| p.distance).collect();
            }
            for (k, p) in r.pairs.iter().enumerate() {
                pair_d[k].push(p.normalised);
                pair_rows.push(PairRow {
                    net,
                    seed,
                    a: p.a,
                    b: p.b,
                    distance: p.distance,
                    dissimilarity: p.dissimilarity,
                    normalised: p.normalised,
                });
            }
            rhos.push(r.rho);
            rhos_raw.push(r.rho_unnormalised);
            floors.push(mean_finite(&r.within));
            silent_counts.push(silent.iter().filter(|&&s| s).count());
            alls.push(
                acts.into_iter()
                    .zip(&silent)
                    .map(|(a, &s)| (!s).then_some(a.all))
                    .collect(),
            );
        }
        // The same location in two networks (consecutive seeds, cyclically), both active.
        let between: Vec<f64> = (0..seeds.len())
            .map(|i| {
                if seeds.len() < 2 {
                    return f64::NAN;
                }
                let j = (i + 1) % seeds.len();
                mean_finite(
                    &(0..n_loc)
                        .map(|p| match (&alls[i][p], &alls[j][p]) {
                            (Some(x), Some(y)) => normalised_dissimilarity(
                                x,
                                y,
                                bins,
                                &without_patches(neurons, &[&patches[p]]),
                            ),
                            _ => f64::NAN,
                        })
                        .collect::<Vec<_>>(),
                )
            })
            .collect();
        for (i, &seed) in seeds.iter().enumerate() {
            seed_rows.push(SeedRow {
                net,
                seed,
                rho: rhos[i],
                rho_raw: rhos_raw[i],
                floor: floors[i],
                between: between[i],
                silent: silent_counts[i],
            });
        }
        let silent_f: Vec<f64> = silent_counts.iter().map(|&k| k as f64).collect();
        let stats: Vec<Summary> = [&rhos, &rhos_raw, &floors, &between, &silent_f]
            .iter()
            .map(|v| summarise(v))
            .collect();
        // Distance bins of one patch width, over the pair means of D̂.
        let width = layout.patch_size.max(1) as f64;
        let pair_means: Vec<(f64, f64)> = pair_dist
            .iter()
            .zip(&pair_d)
            .map(|(&d, v)| (d, mean_finite(v)))
            .collect();
        let max_distance = pair_dist.iter().fold(0.0f64, |m, &d| m.max(d));
        let dist_bins: Vec<(f64, f64)> = (0..=(max_distance / width).floor() as usize)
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
        studies.push(NetStudy {
            net,
            seeds,
            rho: rhos,
            stats,
            bins: dist_bins,
            max_distance,
            pair_means,
            silent: silent_counts,
            locations: n_loc,
            width,
        });
    }
    // ρ against 0 per network, and the anisotropic network's against the random one's; q over
    // the study's comparisons.
    let mut vs_zero: Vec<Comparison> = studies
        .iter()
        .map(|s| Comparison::paired(&s.rho.iter().map(|&r| (r, 0.0)).collect::<Vec<_>>()))
        .collect();
    let mut vs_random: Vec<Option<Comparison>> = studies
        .iter()
        .map(|s| {
            let random = studies.iter().find(|o| o.net == Net::Random)?;
            (s.net == Net::Anisotropic).then(|| Comparison::unpaired(&s.rho, &random.rho))
        })
        .collect();
    {
        let mut all: Vec<&mut Comparison> = vs_zero.iter_mut().collect();
        all.extend(vs_random.iter_mut().flatten());
        assign_q(&mut all);
    }
    let mut text = String::new();
    let _ = writeln!(
        text,
        "\n### Input locations: similar near, distinct far?\n\n{} locations (the points); the trial-averaged E activity in bins of {bin_steps} steps, the neurons of both input patches left out; D̂(A, B) = 1 − cos(A, B), the dissimilarity of the patterns scaled to unit norm (0 equal, 1 disjoint; D = ‖A − B‖²_F / (‖A‖²_F + ‖B‖²_F), which also sees a change of rate, is in the pairs table). A location is silent by the silence rule (rule 1) and enters no pair. Floor: even against odd trials of one location; another network: the same location in the next seed's network. Rule: the hypothesis holds for a network when Spearman's ρ (distance against D̂ over the pairs of one seed) is above 0 over the seeds (Wilcoxon signed-rank against 0, two-sided, q < 0.05 over the study's comparisons; its 95 % CI beside it); locations count as distinct as another network's response from the first distance bin ({} grid units wide) whose mean D̂ reaches that level. Data: `locations_pairs.parquet`, `locations_seeds.parquet`, `locations_summary.parquet`; figure `figures/locations_{}.png`.\n",
        sweep.points.len(),
        layouts.first().map_or(0, |l| l.patch_size),
        sweep.name
    );
    let mut findings = Vec::new();
    let mut panels = Vec::new();
    for (i, s) in studies.iter().enumerate() {
        let sentence = network_sentence(s, &vs_zero[i], vs_random[i].as_ref());
        let _ = writeln!(text, "- {sentence}");
        findings.push(sentence);
        let (rho, floor, other) = (&s.stats[0], &s.stats[2], &s.stats[3]);
        panels.push(LocationsPanel {
            net: s.net,
            pairs: s.pair_means.clone(),
            bins: s.bins.clone(),
            floor: floor.mean,
            between_networks: other.mean,
            rho: (rho.mean, rho.ci95.0, rho.ci95.1),
        });
    }
    write_tables(ctx, &pair_rows, &seed_rows, &studies, &vs_zero, &vs_random)?;
    let fig = LocationsFigure {
        title: format!(
            "Sweep `{}`: rate-normalised dissimilarity of input locations against their distance ({} seeds)",
            sweep.name, sweep.def.seeds
        ),
        panels,
    };
    let size = (c.figures.width_px * 2, c.figures.height_px);
    save_figure(ctx, &format!("locations_{}", sweep.name), size, &fig)?;
    Ok((text, findings))
}

/// `Wilcoxon signed-rank of the per-seed ρ against 0, 10 seeds; q = 0.002`.
fn against_zero(c: &Comparison) -> String {
    format!(
        "Wilcoxon signed-rank of the per-seed ρ against 0, {}; q = {}",
        c.seeds(),
        sig(c.q)
    )
}

/// One network's sentence by the study's rule.
fn network_sentence(s: &NetStudy, zero: &Comparison, random: Option<&Comparison>) -> String {
    let n = s.seeds.len();
    let silent_all = s.silent.iter().all(|&k| k == s.locations);
    let head = format!("**{}** network", s.net.as_str());
    if n > 0 && silent_all {
        return format!(
            "{head}: silent at every location in all {n} seeds (rule 1): nothing to compare, and the hypothesis cannot be tested."
        );
    }
    let (rho, floor, other) = (&s.stats[0], &s.stats[2], &s.stats[3]);
    let silent_note = {
        let total: usize = s.silent.iter().sum();
        if total == 0 {
            String::new()
        } else {
            format!(
                " ({total} of {} location runs silent, left out)",
                n * s.locations
            )
        }
    };
    let verdict = match zero.verdict() {
        Verdict::NoData => "cannot be tested (no seed has two active locations)".to_string(),
        Verdict::CannotDecide => format!("cannot be decided: {}", cannot_decide(zero)),
        Verdict::NoDifference => format!(
            "does **not** hold: ρ is not distinguishable from 0 ({}; p = {})",
            against_zero(zero),
            sig(zero.p)
        ),
        Verdict::Differs if zero.effect > 0.0 => {
            format!("**holds** ({})", against_zero(zero))
        }
        Verdict::Differs => format!(
            "does **not** hold: far locations are *more* similar ({})",
            against_zero(zero)
        ),
    };
    let distinct = s
        .bins
        .iter()
        .find(|b| other.mean.is_finite() && b.1 >= other.mean)
        .map_or_else(
            || format!("at no distance up to {} grid units", sig(s.max_distance)),
            |b| {
                format!(
                    "from the bin {}–{} grid units on",
                    sig(b.0 - s.width / 2.0),
                    sig(b.0 + s.width / 2.0)
                )
            },
        );
    let random_note = match random.map(|c| (c, c.verdict())) {
        Some((c, Verdict::Differs)) => format!(
            "; ρ differs from the random network's ({}{} [{}, {}]; {})",
            if c.effect > 0.0 { "+" } else { "" },
            sig(c.effect),
            sig(c.ci95.0),
            sig(c.ci95.1),
            test_note(c)
        ),
        Some((c, Verdict::CannotDecide)) => {
            format!("; against the random network's ρ {}", cannot_decide(c))
        }
        Some((c, Verdict::NoDifference)) => format!(
            "; ρ does not differ from the random network's ({})",
            test_note(c)
        ),
        _ => String::new(),
    };
    format!(
        "{head}: Spearman ρ {} [{}, {}] over {} seeds{silent_note} — similar near, distinct far {verdict}; D̂ from {} (nearest bin) to {} (farthest bin); trial-to-trial floor {}, another network at the same location {}; locations are as distinct as another network's response {distinct}{random_note}.",
        sig(rho.mean),
        sig(rho.ci95.0),
        sig(rho.ci95.1),
        rho.n,
        s.bins.first().map_or("n/a".into(), |b| sig(b.1)),
        s.bins.last().map_or("n/a".into(), |b| sig(b.1)),
        sig(floor.mean),
        sig(other.mean),
    )
}

/// One pair of locations in one network and seed (`locations_pairs.parquet`).
struct PairRow {
    net: Net,
    seed: u64,
    a: usize,
    b: usize,
    distance: f64,
    dissimilarity: f64,
    normalised: f64,
}

/// One network and seed (`locations_seeds.parquet`).
struct SeedRow {
    net: Net,
    seed: u64,
    rho: f64,
    rho_raw: f64,
    floor: f64,
    between: f64,
    silent: usize,
}

fn write_tables(
    ctx: &mut Ctx,
    pairs: &[PairRow],
    seeds: &[SeedRow],
    studies: &[NetStudy],
    vs_zero: &[Comparison],
    vs_random: &[Option<Comparison>],
) -> Result<()> {
    let net = |n: Net| n.as_str().to_string();
    let pf = |f: &dyn Fn(&PairRow) -> f64| Column::F64(pairs.iter().map(f).collect());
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
            .with("distance_grid_units", pf(&|r| r.distance))
            .with("dissimilarity", pf(&|r| r.dissimilarity))
            .with("dissimilarity_normalised", pf(&|r| r.normalised)),
    )?;
    let sf = |f: &dyn Fn(&SeedRow) -> f64| Column::F64(seeds.iter().map(f).collect());
    ctx.write(
        "locations_seeds.parquet",
        &Table::new()
            .with(
                "network",
                Column::Str(seeds.iter().map(|r| net(r.net)).collect()),
            )
            .with("seed", Column::U64(seeds.iter().map(|r| r.seed).collect()))
            .with("spearman_rho", sf(&|r| r.rho))
            .with("spearman_rho_unnormalised", sf(&|r| r.rho_raw))
            .with("floor_dissimilarity", sf(&|r| r.floor))
            .with("between_networks_dissimilarity", sf(&|r| r.between))
            .with(
                "silent_locations",
                Column::U32(seeds.iter().map(|r| r.silent as u32).collect()),
            ),
    )?;
    // One row per (network, statistic); the comparisons on the ρ rows.
    let mut rows: Vec<(Net, &str, &Summary, [Option<Comparison>; 2])> = Vec::new();
    for (i, s) in studies.iter().enumerate() {
        for (k, name) in STATISTICS.iter().enumerate() {
            let families = if k == 0 {
                [Some(vs_zero[i]), vs_random[i]]
            } else {
                [None, None]
            };
            rows.push((s.net, name, &s.stats[k], families));
        }
    }
    let f64s = |f: &dyn Fn(&Summary) -> f64| Column::F64(rows.iter().map(|r| f(r.2)).collect());
    let mut t = Table::new()
        .with(
            "network",
            Column::Str(rows.iter().map(|r| net(r.0)).collect()),
        )
        .with(
            "statistic",
            Column::Str(rows.iter().map(|r| r.1.to_string()).collect()),
        )
        .with(
            "n",
            Column::U32(rows.iter().map(|r| r.2.n as u32).collect()),
        )
        .with("mean", f64s(&|s| s.mean))
        .with("sd", f64s(&|s| s.sd))
        .with("ci95_low", f64s(&|s| s.ci95.0))
        .with("ci95_high", f64s(&|s| s.ci95.1));
    for (fi, family) in FAMILIES.iter().enumerate() {
        let cs: Vec<Option<&Comparison>> = rows.iter().map(|r| r.3[fi].as_ref()).collect();
        t = with_comparisons(t, family, &cs);
    }
    ctx.write("locations_summary.parquet", &t)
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
