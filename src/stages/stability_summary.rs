//! Stage `stability_summary`: the between-network Mann–Whitney tests of the stability measures
//! and Figures 5 and S2 (docs/model.md §7).
//!
//! Every test is run as `x` = random network, `y` = anisotropic network, in both conventions:
//! `paper` = scipy < 1.7 called without `alternative` (U = min(U₁, U₂), one-sided asymptotic p;
//! what the paper printed), `modern` = scipy ≥ 1.7 defaults (U = U₁ of the random network,
//! two-sided, method auto).
//!
//! | file | columns |
//! |---|---|
//! | `mann_whitney.parquet` | `quantity: str`, `convention: str`, `U: f64`, `p: f64`, `n_random: u32`, `n_anisotropic: u32` |
//! | `numbers.parquet` | `mwu_U_<quantity>`, `mwu_p_<quantity>` (network empty), see [`crate::numbers`] |
//! | `fig5A`, `fig5B`, `fig5C`, `fig5C_common_basis`, `figS2` | PNG + SVG, published to `figures/` |

use anyhow::Result;
use serde_json::json;

use super::spikes::spikes_from_table;
use super::{kind, save_figure};
use crate::config::{Loaded, Net};
use crate::figures::fig5::{
    Fig5Rasters, Fig5TrialDifferences, FigPcaTrajectories, FigS2Rasters, NetSpikes,
};
use crate::numbers::{self, Numbers};
use crate::pipeline::{Ctx, Stage, StageId, VariantName};
use crate::sim::setup::pool_params;
use crate::stats::mannwhitney::mann_whitney_both;
use crate::table::Table;

/// The between-network tests; for the base config's run also Figs. 5 and S2.
/// Ensemble members compute the tests only (their figures would overwrite the paper's).
pub struct StabilitySummaryStage {
    pub variant: VariantName,
}

impl StabilitySummaryStage {
    fn stability(&self, net: Net) -> StageId {
        StageId::for_net(kind::STABILITY, net).in_variant(self.variant)
    }

    fn spikes(&self, net: Net) -> StageId {
        StageId::for_net(kind::SPIKES, net).in_variant(self.variant)
    }
}

/// Rows of `t` whose string column `col` equals `value`, as the f64 column `values`.
fn select(t: &Table, col: &str, value: &str, values: &str) -> Result<Vec<f64>> {
    let keys = t.strs(col)?;
    Ok(t.f64s(values)?
        .into_iter()
        .zip(keys)
        .filter(|(_, k)| *k == value)
        .map(|(v, _)| v)
        .collect())
}

/// The samples each test compares, per network: (quantity, values).
fn samples(ctx: &Ctx, s: StageId) -> Result<Vec<(String, Vec<f64>)>> {
    let mut out = vec![
        (
            "mean_trialdiff".to_string(),
            ctx.read(&s, "trial_difference_pairs.parquet")?
                .f64s("mean_difference")?,
        ),
        (
            "fano".to_string(),
            ctx.read(&s, "fano.parquet")?.f64s("fano_factor")?,
        ),
    ];
    let pairs = ctx.read(&s, "pca_pairs.parquet")?;
    let sds = ctx.read(&s, "pca_pc1_sd.parquet")?;
    for v in ["per_trial", "common_basis"] {
        out.push((
            format!("pca_norm_mse_{v}"),
            select(&pairs, "variant", v, "norm_mse")?,
        ));
        out.push((
            format!("pca_pc1_sd_{v}"),
            select(&sds, "variant", v, "pc1_sd")?,
        ));
    }
    Ok(out)
}

impl Stage for StabilitySummaryStage {
    fn id(&self) -> StageId {
        StageId::new(kind::STABILITY_SUMMARY).in_variant(self.variant)
    }
    fn expected_seconds(&self) -> f64 {
        0.5
    }
    fn version(&self) -> u32 {
        1
    }
    fn inputs(&self) -> Vec<StageId> {
        Net::ALL
            .into_iter()
            .flat_map(|n| [self.spikes(n), self.stability(n)])
            .collect()
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let c = &cfg.config;
        Ok(json!({
            "figures": {
                "width_px": c.figures.width_px, "height_px": c.figures.height_px,
                "raster_trials": c.figures.raster_trials, "raster_steps": c.figures.raster_steps,
            },
            "figures_dir": c.paths.figures_dir,
            // Only the base run draws Figs. 5 and S2 (a variant's figures would overwrite them).
            "draws_figures": self.variant.is_base(),
            "n_exc": Net::ALL.map(|n| (c.exc_side(n) as usize).pow(2)),
            "n_pool": Net::ALL.map(|n| pool_params(c, n).n_pool()),
        }))
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let (random, aniso) = (
            samples(ctx, self.stability(Net::Random))?,
            samples(ctx, self.stability(Net::Anisotropic))?,
        );
        let mut numbers = Numbers::new();
        let mut t = (vec![], vec![], vec![], vec![], vec![], vec![]);
        for ((quantity, x), (_, y)) in random.iter().zip(&aniso) {
            for (conv, r) in mann_whitney_both(x, y) {
                numbers.push(&format!("mwu_U_{quantity}"), None, conv, r.statistic);
                numbers.push(&format!("mwu_p_{quantity}"), None, conv, r.pvalue);
                t.0.push(quantity.clone());
                t.1.push(conv.to_string());
                t.2.push(r.statistic);
                t.3.push(r.pvalue);
                t.4.push(x.len() as u32);
                t.5.push(y.len() as u32);
            }
        }
        use crate::table::Column;
        ctx.write(
            "mann_whitney.parquet",
            &Table::new()
                .with("quantity", Column::Str(t.0))
                .with("convention", Column::Str(t.1))
                .with("U", Column::F64(t.2))
                .with("p", Column::F64(t.3))
                .with("n_random", Column::U32(t.4))
                .with("n_anisotropic", Column::U32(t.5)),
        )?;
        ctx.write(numbers::FILE, &numbers.table())?;
        let p = |q: &str| {
            numbers
                .get(&format!("mwu_p_{q}"), None, "paper")
                .unwrap_or(f64::NAN)
        };
        ctx.note("MWU p trial diff", format!("{:.3e}", p("mean_trialdiff")));
        ctx.note("MWU p FF", format!("{:.3e}", p("fano")));
        if !self.variant.is_base() {
            return Ok(());
        }
        self.draw_figures(ctx)
    }
}

impl StabilitySummaryStage {
    fn draw_figures(&self, ctx: &mut Ctx) -> Result<()> {
        let f = ctx.config().figures.clone();
        let size = (f.width_px, f.height_px);
        let trials: Vec<u16> = f.raster_trials.iter().map(|&t| t as u16).collect();
        let nets = Net::ALL
            .into_iter()
            .map(|net| {
                let sp = self.spikes(net);
                let st = self.stability(net);
                Ok(NetSpikes {
                    net,
                    n_exc: ctx.config().exc_side(net).pow(2),
                    n_pool: pool_params(ctx.config(), net).n_pool(),
                    exc: spikes_from_table(&ctx.read(&sp, "spikes_exc.parquet")?)?,
                    pool: spikes_from_table(&ctx.read(&sp, "spikes_pool.parquet")?)?,
                    rates: ctx.read(&sp, "rates.parquet")?,
                    summary: ctx.read(&st, "trial_difference_summary.parquet")?,
                    pca: ctx.read(&st, "pca.parquet")?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let rasters = Fig5Rasters {
            nets: &nets,
            trials: &trials,
            steps: f.raster_steps,
        };
        save_figure(ctx, "fig5A", size, &rasters)?;
        save_figure(
            ctx,
            "fig5B",
            size,
            &Fig5TrialDifferences {
                nets: &nets,
                max_step: 200,
            },
        )?;
        for (stem, variant) in [
            ("fig5C", "per_trial"),
            ("fig5C_common_basis", "common_basis"),
        ] {
            save_figure(
                ctx,
                stem,
                size,
                &FigPcaTrajectories {
                    nets: &nets,
                    variant,
                },
            )?;
        }
        save_figure(
            ctx,
            "figS2",
            size,
            &FigS2Rasters {
                nets: &nets,
                trials: &trials,
                steps: f.raster_steps,
            },
        )
    }
}
