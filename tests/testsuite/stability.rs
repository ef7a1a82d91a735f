//! The stability analysis on the default config (the authors' exact seed-2 networks) against the
//! hardware statistics the authors' notebook printed (`tests/vectors/pelenet/check_values.json`):
//! `exact` entries to every printed digit, `float` entries to 1e-12 relative of the full-precision
//! emulation; `no` entries (LAPACK eigenvector signs) are printed, not compared.

use crate::common::*;

use std::collections::BTreeMap;
use std::path::PathBuf;

use aniso::analysis::stability::cube::SpikeCube;
use aniso::analysis::stability::pca::binned_means;
use aniso::config::Net;
use aniso::numbers::Numbers;
use aniso::stages::spikes::spikes_from_table;
use aniso::stats::mannwhitney::mann_whitney_both;
use aniso::stats::pca::{pca, SignRule};
use aniso::table::{read_parquet, Table};
use faer::Mat;
use serde_json::Value;

fn stage_dir(ws: &Workspace, stage: &str) -> PathBuf {
    ws.artifact_dir(stage)
}

fn table(ws: &Workspace, stage: &str, file: &str) -> Table {
    read_parquet(&stage_dir(ws, stage).join(file)).unwrap().0
}

fn numbers(ws: &Workspace, stage: &str) -> Numbers {
    Numbers::from_table(&table(ws, stage, "numbers.parquet")).unwrap()
}

/// Significant digits of a printed number ("0.84454" → 5, "3.364e-75" → 4, "2579" → 4).
fn significant_digits(printed: &str) -> usize {
    let mantissa = printed
        .trim_start_matches('-')
        .split(['e', 'E'])
        .next()
        .unwrap()
        .replace('.', "");
    mantissa.trim_start_matches('0').len().max(1)
}

/// Ours equals the printed value to every printed digit; full-precision prints (≥ 15 digits)
/// must be the same f64.
fn assert_printed(label: &str, ours: f64, printed: &Value) {
    let text = printed.to_string();
    let value = printed.as_f64().unwrap();
    let digits = significant_digits(&text);
    if digits >= 15 {
        assert_eq!(ours, value, "{label}: ours {ours:e}, printed {text}");
    } else {
        let round = |v: f64| format!("{:.*e}", digits - 1, v);
        assert_eq!(
            round(ours),
            round(value),
            "{label}: ours {ours:e}, printed {text} ({digits} digits)"
        );
    }
}

/// check-value key → (our statistic, convention).
fn our_name(key: &str) -> (&'static str, &'static str) {
    match key {
        "trial0_active_E" => ("trial0_active_E", ""),
        "trial0_rate_entropy" => ("trial0_rate_entropy", ""),
        "fano_mean" => ("fano_mean", ""),
        "fano_sd" => ("fano_sd", ""),
        "cv_mean" => ("cv_mean", ""),
        "cv_sd" => ("cv_sd", ""),
        "levene_W" => ("levene_W", "paper"),
        "levene_p" => ("levene_p", "paper"),
        "trialdiff_sd_t150" => ("trialdiff_sd_t150", ""),
        "pca_norm_mse_mean" => ("pca_norm_mse_mean_per_trial", ""),
        "pca_pc1_sd_mean" => ("pca_pc1_sd_mean_per_trial", ""),
        other => panic!("check value {other} has no statistic in the stability stage"),
    }
}

/// The last number in a definition text ("… with the max-|loading|-positive sign rule it is 1.63…").
fn last_number(text: &str) -> f64 {
    text.split_whitespace()
        .rev()
        .find_map(|w| w.trim_end_matches(['.', ')']).parse::<f64>().ok())
        .unwrap()
}

#[test]
fn stability_statistics_equal_the_hardware_prints() {
    let ws = paper_run().copy();
    let out = ws.aniso(&["--jobs", "2", "run", "stability_summary"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let checks: Value = serde_json::from_str(
        &std::fs::read_to_string(vectors_dir().join("pelenet/check_values.json"))
            .expect("check_values.json"),
    )
    .unwrap();
    let hw = &checks["hardware_statistics"];
    let mut not_compared = Vec::new();
    let mut compared = 0;
    for (key, net) in [("aniso", Net::Anisotropic), ("random", Net::Random)] {
        let ours = numbers(&ws, &format!("stability-{}", net.as_str()));
        for (stat, entry) in hw[key].as_object().unwrap() {
            let (name, conv) = our_name(stat);
            let value = ours
                .get(name, Some(net), conv)
                .unwrap_or_else(|| panic!("{name} missing for {key}"));
            let label = format!("{key}.{stat}");
            let rep = entry["reproducible"].as_str().unwrap();
            if rep.starts_with("exact") {
                let printed = if entry["printed"].is_null() {
                    &entry["emulation"]
                } else {
                    &entry["printed"]
                };
                assert_printed(&label, value, printed);
                compared += 1;
            } else if rep == "float" {
                let emu = entry["emulation"].as_f64().unwrap();
                assert!(
                    (value - emu).abs() <= 1e-12 * emu.abs(),
                    "{label}: ours {value:e}, emulation {emu:e}"
                );
                compared += 1;
            } else {
                assert_eq!(rep, "no", "{label}: unknown reproducibility {rep}");
                not_compared.push(format!(
                    "{label}: ours {value} (printed {}, LAPACK-sign emulation {})",
                    entry["printed"], entry["emulation"]
                ));
                // The check values also give the number under our sign rule (max |loading| positive).
                let sign_rule = last_number(entry["definition"].as_str().unwrap());
                assert!(
                    (value - sign_rule).abs() <= 1e-10 * sign_rule,
                    "{label}: ours {value}, sign-rule value {sign_rule}"
                );
            }
        }
    }
    let summary = numbers(&ws, "stability_summary");
    for (key, quantity) in [
        ("mwu_mean_trialdiff", "mean_trialdiff"),
        ("mwu_fano", "fano"),
        ("mwu_pca_norm_mse", "pca_norm_mse_per_trial"),
    ] {
        let entry = &hw["random_vs_aniso"][key];
        let u = summary
            .get(&format!("mwu_U_{quantity}"), None, "paper")
            .unwrap();
        let p = summary
            .get(&format!("mwu_p_{quantity}"), None, "paper")
            .unwrap();
        if entry["reproducible"] == "exact" {
            assert_printed(&format!("{key}.U"), u, &entry["printed"]["U"]);
            assert_printed(&format!("{key}.p"), p, &entry["printed"]["p"]);
            compared += 2;
        } else {
            not_compared.push(format!(
                "{key}: ours U = {u}, p = {p:e} (printed {})",
                entry["printed"]
            ));
        }
    }
    assert_eq!(
        compared, 24,
        "every exact and float check value is compared"
    );
    eprintln!(
        "not compared (eigenvector signs):\n  {}",
        not_compared.join("\n  ")
    );

    // Modern scipy is two-sided with U of the random network: twice the legacy p, U or n1n2 − U.
    let mw = table(&ws, "stability_summary", "mann_whitney.parquet");
    let (q, c, u, p) = (
        mw.strs("quantity").unwrap(),
        mw.strs("convention").unwrap(),
        mw.f64s("U").unwrap(),
        mw.f64s("p").unwrap(),
    );
    let (n1, n2) = (
        mw.u32s("n_random").unwrap(),
        mw.u32s("n_anisotropic").unwrap(),
    );
    for i in (0..q.len()).filter(|&i| c[i] == "paper") {
        let m = (0..q.len())
            .find(|&k| q[k] == q[i] && c[k] == "modern")
            .unwrap();
        assert!(
            (p[m] - 2.0 * p[i]).abs() <= 1e-12 * p[m],
            "{}: modern p {} vs 2 × {}",
            q[i],
            p[m],
            p[i]
        );
        assert!(
            u[m] == u[i] || u[m] == (n1[i] * n2[i]) as f64 - u[i],
            "{}",
            q[i]
        );
    }

    pca_scores_equal_the_thin_svd(&ws);
    snapshot_every_number(&ws);
    same_artifacts_with_one_thread(&ws);
}

/// The artifact's PC scores (Gram routes) against a thin SVD of the same binned data, on real
/// spikes: per-trial for two trials, and the common basis over all trials.
fn pca_scores_equal_the_thin_svd(ws: &Workspace) {
    let spikes = spikes_from_table(&table(ws, "spikes-anisotropic", "spikes_exc.parquet")).unwrap();
    let cube = SpikeCube::from_spikes(&spikes, 25, 3600, 210).unwrap();
    let pca_t = table(ws, "stability-anisotropic", "pca.parquet");
    let (variant, trial, bin, comp, score) = (
        pca_t.strs("variant").unwrap(),
        pca_t.u32s("trial").unwrap(),
        pca_t.u32s("bin").unwrap(),
        pca_t.u32s("component").unwrap(),
        pca_t.f64s("score").unwrap(),
    );
    let stored = |v: &str, t: u32, c: u32, b: u32| {
        let i = (0..score.len())
            .find(|&i| variant[i] == v && trial[i] == t && comp[i] == c && bin[i] == b)
            .unwrap();
        score[i]
    };
    for t in [0usize, 24] {
        let svd = pca(
            binned_means(&cube, t, 10).as_ref(),
            2,
            SignRule::MaxAbsLoadingPositive,
        )
        .unwrap();
        for c in 0..2 {
            for b in 0..21 {
                let s = stored("per_trial", t as u32, c as u32 + 1, b as u32);
                assert!(
                    (s - svd.scores[c][b]).abs() < 1e-9,
                    "per_trial trial {t} PC{} bin {b}",
                    c + 1
                );
            }
        }
    }
    let binned: Vec<Mat<f64>> = (0..25).map(|t| binned_means(&cube, t, 10)).collect();
    let stacked = Mat::<f64>::from_fn(25 * 21, 3600, |r, n| binned[r / 21][(r % 21, n)]);
    let svd = pca(stacked.as_ref(), 2, SignRule::MaxAbsLoadingPositive).unwrap();
    for r in 0..25 * 21 {
        for c in 0..2 {
            let s = stored(
                "common_basis",
                (r / 21) as u32,
                c as u32 + 1,
                (r % 21) as u32,
            );
            assert!(
                (s - svd.scores[c][r]).abs() < 1e-9,
                "common_basis row {r} PC{}",
                c + 1
            );
        }
    }
}

/// Every reported number, to 10 significant digits (summation-order noise is ~1e-14), except the
/// PCA statistics: their scores come from an eigensolver and are checked against the SVD route to
/// 1e-9 only, so they are pinned to 6 digits.
fn snapshot_every_number(ws: &Workspace) {
    let mut all = BTreeMap::new();
    for stage in [
        "stability-anisotropic",
        "stability-random",
        "stability_summary",
    ] {
        for r in numbers(ws, stage).rows {
            let key = [
                r.statistic.as_str(),
                r.network.as_str(),
                r.convention.as_str(),
            ]
            .iter()
            .filter(|s| !s.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join(" | ");
            assert!(
                all.insert(
                    key.clone(),
                    if r.statistic.starts_with("pca_") {
                        format!("{:.5e}", r.value)
                    } else {
                        format!("{:.9e}", r.value)
                    }
                )
                .is_none(),
                "duplicate number {key}"
            );
        }
    }
    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_json_snapshot!("stability__stability_numbers", all);
    });
}

/// Same config with one worker thread: bit-identical stability artifacts and figures.
fn same_artifacts_with_one_thread(ws: &Workspace) {
    let other = paper_run_one_thread().copy();
    let out = other.aniso(&["--jobs", "1", "run", "stability_summary"]);
    assert!(out.status.success(), "{}", stderr(&out));
    for stage in [
        "stability-anisotropic",
        "stability-random",
        "stability_summary",
    ] {
        let (a, b) = (
            all_files(&stage_dir(ws, stage)),
            all_files(&stage_dir(&other, stage)),
        );
        assert_eq!(
            a.keys().collect::<Vec<_>>(),
            b.keys().collect::<Vec<_>>(),
            "{stage}"
        );
        // The manifest records compute times; every artifact it lists must be identical.
        for (name, bytes) in a.iter().filter(|(n, _)| n.as_str() != "manifest.json") {
            assert!(
                bytes == &b[name],
                "{stage}/{name} differs between --jobs 2 and --jobs 1"
            );
        }
    }
}

#[test]
fn mann_whitney_is_nan_where_undefined() {
    for (x, y) in [(vec![1.0, f64::NAN], vec![2.0, 3.0]), (vec![], vec![1.0])] {
        for (conv, r) in mann_whitney_both(&x, &y) {
            assert!(
                r.statistic.is_nan() && r.pvalue.is_nan(),
                "{conv} {x:?} {y:?}: {r:?}"
            );
        }
    }
    // All values tied: old scipy raised, so the paper convention is undefined; modern scipy
    // returns U = n1·n2/2 and p = 1.
    let [(_, legacy), (_, modern)] = mann_whitney_both(&[1.0, 1.0], &[1.0, 1.0]);
    assert!(legacy.statistic.is_nan() && legacy.pvalue.is_nan());
    assert_eq!((modern.statistic, modern.pvalue), (2.0, 1.0));
    let [(_, legacy), (_, modern)] = mann_whitney_both(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]);
    assert_eq!(legacy.statistic, 0.0);
    // Exact two-sided p for complete separation of 3 vs 3: 2 / C(6, 3) = 0.1.
    assert!((modern.pvalue - 0.1).abs() < 1e-15);
}
