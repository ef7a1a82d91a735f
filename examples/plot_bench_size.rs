//! The growth plot of docs/benchmarks.md ("Network size"): `tools/bench_size.sh`'s CSV on log–log
//! axes, wall time per stage against the size it should grow with, and the fitted exponents.
//!
//!   cargo run --release --example plot_bench_size -- docs/bench/size.csv docs/bench/size.png
//!
//! Prints, per rule and stage, the least-squares slope of log(wall) against log(synapses)
//! (connectivity, spikes) or log(E neurons), which for the read-out is log(rows² × columns) up to
//! a constant (the rows are fixed by the protocol).

use std::collections::BTreeMap;

use anyhow::{bail, Context, Result};
use plotters::prelude::*;

struct Row {
    rule: String,
    network: String,
    neurons: f64,
    synapses: f64,
    stage: String,
    wall_s: f64,
    rss_mb: f64,
}

fn read(path: &str) -> Result<Vec<Row>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {path}"))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 9 {
            bail!(
                "{path}: line {}: expected 9 fields, found {}",
                i + 1,
                f.len()
            );
        }
        let num = |k: usize| -> Result<f64> {
            f[k].parse()
                .with_context(|| format!("{path}: line {}: field {} `{}`", i + 1, k + 1, f[k]))
        };
        // Stage names carry the network (`spikes[random]`); keep the kind.
        let stage = f[5].split('[').next().unwrap_or(f[5]).to_string();
        out.push(Row {
            rule: f[0].to_string(),
            network: f[2].to_string(),
            neurons: num(3)?,
            synapses: num(4)?,
            stage,
            wall_s: num(6)?,
            rss_mb: num(8)?,
        });
    }
    Ok(out)
}

/// Least-squares slope and intercept of y on x.
fn fit(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = points.iter().map(|&(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|&(x, y)| (x - mx) * (y - my)).sum();
    (sxx > 0.0).then(|| (sxy / sxx, my - sxy / sxx * mx))
}

/// What a stage's cost should grow with.
fn size_of(r: &Row) -> (f64, &'static str) {
    match r.stage.as_str() {
        "connectivity" | "spikes" => (r.synapses, "synapses"),
        // E neurons = design columns − 1; the rows are fixed (24 or 25 trials × 200 bins), so
        // for the read-out this is rows² × columns up to a constant.
        "readout" => (r.neurons * 0.8, "columns (rows fixed: ∝ rows² × columns)"),
        _ => (r.neurons * 0.8, "E neurons"),
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let (csv, png) = match &args[1..] {
        [a, b] => (a.as_str(), b.as_str()),
        _ => bail!("usage: plot_bench_size BENCH.csv OUT.png"),
    };
    let rows = read(csv)?;
    let stages = ["connectivity", "spikes", "stability", "readout", "chain"];
    // (rule, network, stage) → points (log10 size, log10 wall); stages under 0.05 s are timing
    // noise and left out of the fits.
    let mut groups: BTreeMap<(String, String, String), Vec<(f64, f64)>> = BTreeMap::new();
    for r in rows
        .iter()
        .filter(|r| stages.contains(&r.stage.as_str()) && r.wall_s > 0.05)
    {
        let (x, _) = size_of(r);
        groups
            .entry((r.rule.clone(), r.network.clone(), r.stage.clone()))
            .or_default()
            .push((x.log10(), r.wall_s.log10()));
    }
    println!("| rule | network | stage | grows with | exponent | sizes |");
    println!("|---|---|---|---|---|---|");
    for ((rule, net, stage), pts) in &groups {
        let what = size_of(rows.iter().find(|r| &r.stage == stage).expect("a row")).1;
        if let Some((slope, _)) = fit(pts) {
            println!(
                "| {rule} | {net} | {stage} | {what} | {slope:.2} | {} |",
                pts.len()
            );
        }
    }
    let peak = rows
        .iter()
        .filter(|r| r.stage == "chain")
        .map(|r| (r.rule.clone(), r.network.clone(), r.neurons, r.rss_mb));
    for (rule, net, n, mb) in peak {
        println!("peak RSS of the chain: {rule} {net} {n} neurons: {mb} MB");
    }

    aniso::figures::style::register_fonts()?;
    let font = aniso::figures::style::FONT;
    let root = BitMapBackend::new(png, (1400, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let halves = root.split_evenly((1, 2));
    for (area, rule) in halves.iter().zip(["full_model", "fixed_in_degree"]) {
        let mut all: Vec<(f64, f64)> = Vec::new();
        for r in rows
            .iter()
            .filter(|r| r.rule == rule && stages.contains(&r.stage.as_str()))
        {
            all.push((r.neurons, r.wall_s.max(0.01)));
        }
        if all.is_empty() {
            continue;
        }
        let (x0, x1) = all
            .iter()
            .fold((f64::MAX, 0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let (y0, y1) = all
            .iter()
            .fold((f64::MAX, 0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("{rule}: wall time per stage, one network"),
                (font, 22),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (x0 / 1.5..x1 * 1.5).log_scale(),
                (y0 / 1.5..y1 * 1.5).log_scale(),
            )?;
        chart
            .configure_mesh()
            .x_desc("neurons (E + I)")
            .x_label_formatter(&|v| aniso::text::group_digits(v.round() as u64))
            .y_label_formatter(&|v| format!("{v}"))
            .y_desc("wall s")
            .label_style((font, 14))
            .draw()?;
        for (k, stage) in stages.iter().enumerate() {
            let colour = Palette99::pick(k).to_rgba();
            for net in ["anisotropic", "random"] {
                let mut pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.rule == rule && r.stage == *stage && r.network == net)
                    .map(|r| (r.neurons, r.wall_s.max(0.01)))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let style = if net == "random" {
                    colour.stroke_width(1)
                } else {
                    colour.stroke_width(3)
                };
                let series = chart.draw_series(LineSeries::new(pts.clone(), style))?;
                if net == "anisotropic" {
                    series.label(*stage).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
                    });
                }
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font((font, 14))
            .draw()?;
    }
    root.present()?;
    println!("wrote {png} (thick lines: anisotropic, thin: random)");
    Ok(())
}
