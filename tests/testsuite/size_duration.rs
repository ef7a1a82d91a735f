//! Network size and movement length end to end on small networks: both size rules at side 30
//! (a quarter of the paper's neurons) run through the read-out with the authors' generator, the
//! 2-s default is what the keys' defaults give, a longer movement runs on the synthetic
//! stand-ins, and bad sizes and lengths stop the run before any stage with the key and line.

use crate::common::*;

fn number(ws: &Workspace, stage_dir: &str, statistic: &str) -> Option<f64> {
    let t = ws.artifact(stage_dir, "numbers.parquet");
    let s = t.strs("statistic").unwrap();
    let v = t.f64s("value").unwrap();
    s.iter().position(|x| x == statistic).map(|i| v[i])
}

#[test]
fn both_size_rules_run_a_quarter_sized_network_through_the_readout() {
    for (rule, draws_ee_max) in [("full_model", 45.0), ("fixed_in_degree", 180.0)] {
        let ws = Workspace::without_shipped_sweeps(&[
            ("side = 0 ", "side = 30 "),
            ("rule = \"full_model\"", &format!("rule = \"{rule}\"")),
        ]);
        let out = run_ok(
            &ws,
            &["run", "readout[anisotropic]", "stability[anisotropic]"],
        );
        let log = stdout(&out);
        assert!(log.contains("connectivity[anisotropic]"), "{log}");
        let neurons = ws.artifact("connectivity-anisotropic", "neurons.parquet");
        assert_eq!(neurons.n_rows(), 900 + 225, "{rule}");
        // Distinct E→E targets per E neuron: at most the draws (45 at p = 0.05, or the paper's 180).
        let ee = number(&ws, "connectivity-anisotropic", "out_degree_mean_EE").unwrap();
        assert!(
            ee > 0.5 * draws_ee_max && ee <= draws_ee_max,
            "{rule}: {ee}"
        );
        // The weights were scaled (full model) or kept, both exactly representable.
        assert_eq!(
            number(&ws, "connectivity-anisotropic", "weight_rounding_error_max"),
            Some(0.0),
            "{rule}"
        );
        // 72 pool neurons on the 30 × 30 grid (windows of 5).
        let pool = ws.artifact("spikes-anisotropic", "spikes_pool.parquet");
        assert!(pool.u32s("neuron").unwrap().iter().all(|&n| n < 72));
        let nrmse = number(&ws, "readout-anisotropic", "nrmse_mean_generalisation_pool").unwrap();
        assert!(nrmse.is_finite() && nrmse > 0.0, "{rule}: {nrmse}");
    }
}

#[test]
fn a_longer_movement_records_more_steps_and_reads_out_more_bins() {
    let ws = Workspace::small(&[
        ("movement_s = 2.0 ", "movement_s = 4.0 "),
        (
            "trajectories = [",
            "trajectories = \"synthetic\"\nold_trajectories = [",
        ),
    ]);
    // The edit above keeps the file list under another key; drop it again.
    let text = std::fs::read_to_string(ws.config()).unwrap();
    let mut out = String::new();
    let mut skipping = false;
    for line in text.lines() {
        if line.starts_with("old_trajectories = [") {
            skipping = true;
        }
        if !skipping {
            out.push_str(line);
            out.push('\n');
        }
        if skipping && line.starts_with(']') {
            skipping = false;
        }
    }
    ws.write_config(&out);
    run_ok(&ws, &["run", "readout[anisotropic]"]);
    let targets = ws.artifact("trajectories", "targets.parquet");
    assert_eq!(targets.n_rows(), 7 * 400);
    let spikes = ws.artifact("spikes-anisotropic", "spikes_exc.parquet");
    assert!(spikes.u32s("step").unwrap().iter().all(|&s| s < 410));
    assert!(spikes.u32s("step").unwrap().iter().any(|&s| s >= 210));
    let preds = ws.artifact("readout-anisotropic", "predictions.parquet");
    assert!(preds.n_rows() > 0);
}

#[test]
fn bad_sizes_and_lengths_are_named_before_any_stage() {
    for (edit, expect) in [
        (("side = 0 ", "side = 50 "), "`size.side`: 50"),
        (
            ("movement_s = 2.0 ", "movement_s = 1.234 "),
            "`protocol.movement_s`: 1.234 s is not a whole number",
        ),
    ] {
        let ws = Workspace::new(&[edit]);
        let out = ws.aniso(&["all"]);
        assert_eq!(out.status.code(), Some(2), "{expect}");
        assert!(stderr(&out).contains(expect), "{}", stderr(&out));
        assert!(stderr(&out).contains("line "), "{}", stderr(&out));
        assert!(!ws.cache().exists(), "nothing was computed");
    }
    // Trajectory files of 2 s for a 4-s movement: the preflight names the file and the key.
    let ws = Workspace::new(&[("movement_s = 2.0 ", "movement_s = 4.0 ")]);
    let out = ws.aniso(&["run", "readout[anisotropic]"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains("0_hide.csv") && err.contains("protocol.movement_s = 4 s needs 400 samples"),
        "{err}"
    );
    assert!(
        !ws.cache().join("connectivity-anisotropic").exists(),
        "nothing was computed: {err}"
    );
}

/// A size for one run needs no sweep edits: at side 480 the shipped pooling sweeps' points do not
/// fit (no mantissa for their pool weights), which only `aniso sweep pooling` reports; every other
/// command names them in one warning and goes on. Unknown keys stay errors for every command.
#[test]
fn a_sweep_that_does_not_fit_the_size_stops_only_itself() {
    let ws = Workspace::new(&[
        ("side = 0 ", "side = 480 "),
        ("rule = \"full_model\"", "rule = \"fixed_in_degree\""),
    ]);
    let out = ws.aniso(&["status"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("warning: sweep `pooling` is left out: its points do not fit this config"),
        "{err}"
    );
    let out = ws.aniso(&["sweep", "pooling"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("sweep `pooling` cannot run on this config") && err.contains("point 2"),
        "{err}"
    );
    assert!(!ws.cache().exists(), "nothing was computed: {err}");
    let out = ws.aniso(&["status", "--sweep", "pooling"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    // A wrong type in a sweep's axis is still an error for every command.
    let ws = Workspace::new(&[(
        "\"network.anisotropic.shift_grid_units\" = [0, 1, 2, 3]",
        "\"network.anisotropic.shift_grid_units\" = [0, \"one\"]",
    )]);
    let out = ws.aniso(&["status"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("sweeps.anisotropy"),
        "{}",
        stderr(&out)
    );
}
