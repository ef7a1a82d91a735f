//! The Parquet tables of `nest_comparison` (columns documented in docs/artifacts.md).

use anyhow::Result;

use super::runs::{Case, RunOutput, RunPlan};
use super::stats::{series, Summary};
use crate::config::Config;
use crate::table::{Column, Table};

/// (file, table) for every table except `numbers.parquet`.
pub fn all(
    cfg: &Config,
    results: &[(RunPlan, RunOutput)],
    summary: &Summary,
) -> Result<Vec<(&'static str, Table)>> {
    let ks_out = &results
        .iter()
        .find(|(p, _)| p.case == Case::Networks && p.run == cfg.nest.ks_run)
        .ok_or_else(|| anyhow::anyhow!("internal: no KS run"))?
        .1;
    Ok(vec![
        ("runs.parquet", runs_table(results, summary)),
        ("rates.parquet", rates_table(results)),
        ("group_rates.parquet", group_table(summary)),
        ("ks.parquet", ks_table(summary)),
        ("spikes_ks_run.parquet", spikes_table(ks_out)),
        ("nest_spikes_ks_run.parquet", nest_spikes_table(ks_out)),
    ])
}

fn strs(v: impl Iterator<Item = &'static str>) -> Column {
    Column::Str(v.map(str::to_string).collect())
}

fn runs_table(results: &[(RunPlan, RunOutput)], summary: &Summary) -> Table {
    // summary.per_series is in (plan order × series order): three rows per run.
    let s = &summary.per_series;
    let plan_of = |i: usize| &results[i / 3].0;
    let idx = 0..s.len();
    Table::new()
        .with("case", strs(s.iter().map(|x| x.case.as_str())))
        .with("run", Column::U32(s.iter().map(|x| x.run).collect()))
        .with("simulator", strs(s.iter().map(|x| x.simulator)))
        .with("binning", strs(s.iter().map(|x| x.binning)))
        .with(
            "network_seed",
            Column::U64(idx.clone().map(|i| plan_of(i).network_seed).collect()),
        )
        .with(
            "patch_row",
            Column::U32(idx.clone().map(|i| plan_of(i).patch_row).collect()),
        )
        .with(
            "patch_col",
            Column::U32(idx.map(|i| plan_of(i).patch_col).collect()),
        )
        .with(
            "bins",
            Column::U32(s.iter().map(|x| x.bins as u32).collect()),
        )
        .with(
            "origin_ms",
            Column::F64(s.iter().map(|x| x.origin_ms).collect()),
        )
        .with(
            "mean_rate",
            Column::F64(s.iter().map(|x| x.mean_rate).collect()),
        )
        .with("fano", Column::F64(s.iter().map(|x| x.fano).collect()))
        .with(
            "marks",
            Column::U64(s.iter().map(|x| x.marks as u64).collect()),
        )
}

fn rates_table(results: &[(RunPlan, RunOutput)]) -> Table {
    let (mut case, mut run, mut sim, mut binning, mut step, mut rate) = (
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
    );
    for (p, out) in results {
        for (simulator, b, s) in series(out) {
            for (k, r) in s.rate_per_step(out.n_exc).into_iter().enumerate() {
                case.push(p.case.as_str());
                run.push(p.run);
                sim.push(simulator);
                binning.push(b);
                step.push(k as u32);
                rate.push(r);
            }
        }
    }
    Table::new()
        .with("case", strs(case.into_iter()))
        .with("run", Column::U32(run))
        .with("simulator", strs(sim.into_iter()))
        .with("binning", strs(binning.into_iter()))
        .with("step", Column::U32(step))
        .with("rate_per_step", Column::F64(rate))
}

fn group_table(summary: &Summary) -> Table {
    let per_side = summary.groups_per_side as u32;
    let mut t = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (simulator, binning, means, shares) in &summary.groups {
        for (g, (&m, &s)) in means.iter().zip(shares).enumerate() {
            t.0.push(*binning);
            t.1.push(*simulator);
            t.2.push(g as u32);
            t.3.push(m);
            t.4.push(s);
        }
    }
    Table::new()
        .with("binning", strs(t.0.into_iter()))
        .with("simulator", strs(t.1.into_iter()))
        .with(
            "group_row",
            Column::U32(t.2.iter().map(|g| g / per_side).collect()),
        )
        .with(
            "group_col",
            Column::U32(t.2.iter().map(|g| g % per_side).collect()),
        )
        .with("group", Column::U32(t.2))
        .with("rate_per_step", Column::F64(t.3))
        .with("share", Column::F64(t.4))
}

fn ks_table(summary: &Summary) -> Table {
    let k = &summary.ks;
    Table::new()
        .with("binning", strs(k.iter().map(|r| r.binning)))
        .with("convention", strs(k.iter().map(|r| r.convention)))
        .with("method", strs(k.iter().map(|r| r.method)))
        .with(
            "statistic_D",
            Column::F64(k.iter().map(|r| r.statistic).collect()),
        )
        .with("pvalue", Column::F64(k.iter().map(|r| r.pvalue).collect()))
        .with(
            "n_groups",
            Column::U32(k.iter().map(|r| r.n_groups as u32).collect()),
        )
}

fn spikes_table(out: &RunOutput) -> Table {
    let rows: Vec<(&str, u32, u32)> = out
        .loihi
        .marks
        .iter()
        .map(|&(s, n)| ("loihi", s, n))
        .chain(out.nest_authors.marks.iter().map(|&(s, n)| ("nest", s, n)))
        .collect();
    Table::new()
        .with("simulator", strs(rows.iter().map(|r| r.0)))
        .with("step", Column::U32(rows.iter().map(|r| r.1).collect()))
        .with("neuron", Column::U32(rows.iter().map(|r| r.2).collect()))
}

fn nest_spikes_table(out: &RunOutput) -> Table {
    Table::new()
        .with(
            "time_ms",
            Column::F64(out.nest_spikes.iter().map(|s| s.0).collect()),
        )
        .with(
            "neuron",
            Column::U32(out.nest_spikes.iter().map(|s| s.1).collect()),
        )
}
