//! Seed ensembles: every seed's chain is cached under its own key, the summary has one row per
//! seed and statistic, and the report shows the ensemble column.

use crate::common::*;

#[test]
fn ensemble_members_are_cached_per_seed_and_summarised() {
    // The paper's run, then two ensemble seeds: their chains, the ensemble and the report.
    let ws = paper_run().copy();
    ws.edit(&[("seeds = ", "seeds = 2")]);
    let out = ws.aniso(&["all"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let first = computed(&out);
    for seed in [1000, 1001] {
        for stage in ["connectivity", "spikes", "stability", "readout"] {
            for net in ["anisotropic", "random"] {
                let name = format!("{stage}[{net}, seed {seed}]");
                assert!(first.contains(&name), "{name} not computed: {first:?}");
            }
        }
    }
    let e = ws.artifact("ensemble", "ensemble.parquet");
    let seeds: std::collections::BTreeSet<u32> = e.u32s("seed").unwrap().into_iter().collect();
    assert_eq!(seeds, [1000, 1001].into_iter().collect());
    // One row per seed and (statistic, network, convention).
    let stats = e.strs("statistic").unwrap();
    let nets = e.strs("network").unwrap();
    let convs = e.strs("convention").unwrap();
    let seed_col = e.u32s("seed").unwrap();
    let mut keys: Vec<(u32, &str, &str, &str)> = (0..stats.len())
        .map(|i| {
            (
                seed_col[i],
                stats[i].as_str(),
                nets[i].as_str(),
                convs[i].as_str(),
            )
        })
        .collect();
    let n = keys.len();
    keys.sort();
    keys.dedup();
    assert_eq!(
        keys.len(),
        n,
        "duplicate (seed, statistic, network, convention) rows"
    );
    assert!(
        stats.iter().any(|s| s == "fano_mean")
            && stats.iter().any(|s| s == "nrmse_mean_generalisation_pool")
    );

    // The summary's mean is the mean of the per-seed values.
    let s = ws.artifact("ensemble", "ensemble_summary.parquet");
    let (ss, sn, sc) = (
        s.strs("statistic").unwrap(),
        s.strs("network").unwrap(),
        s.strs("convention").unwrap(),
    );
    let means = s.f64s("mean").unwrap();
    let values = e.f64s("value").unwrap();
    let i = (0..ss.len())
        .find(|&i| ss[i] == "fano_mean" && sn[i] == "anisotropic" && sc[i].is_empty())
        .unwrap();
    let per_seed: Vec<f64> = (0..stats.len())
        .filter(|&j| stats[j] == "fano_mean" && nets[j] == "anisotropic")
        .map(|j| values[j])
        .collect();
    assert_eq!(per_seed.len(), 2);
    assert!((means[i] - (per_seed[0] + per_seed[1]) / 2.0).abs() < 1e-15);
    let report = std::fs::read_to_string(ws.path().join("REPORT.md")).unwrap();
    assert!(
        report.contains("on 2 networks of the `pelenet` generator (seeds 1000..1001)"),
        "report does not describe the ensemble"
    );
    assert!(
        report
            .lines()
            .any(|l| l.contains("Fano factor, mean over trials") && l.contains("(2) |")),
        "no ensemble cell with n = 2"
    );

    // One more seed: only its chain, the ensemble and the report are computed again.
    ws.edit(&[("seeds = ", "seeds = 3")]);
    let out = ws.aniso(&["all"]);
    assert!(out.status.success(), "{}", stderr(&out));
    for name in computed(&out) {
        assert!(
            name.contains("seed 1002") || name == "ensemble" || name == "report",
            "{name} was recomputed although only a seed was added"
        );
    }
}
