//! Bad configs are rejected with the key and its line, a non-zero exit code, and nothing written.

use crate::common::*;

/// Applies `edit`, runs `all`, and checks the error names each of `must_mention` and the line of
/// the first edited key.
fn rejected(edit: &[(&str, &str)], must_mention: &[&str]) {
    let text = std::fs::read_to_string(repo_root().join("pipeline.toml")).unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with(edit[0].0))
        .expect("edited line exists")
        + 1;
    let ws = Workspace::new(edit);
    let out = ws.aniso(&["all"]);
    let err = stderr(&out);
    assert!(!out.status.success(), "a bad config must fail");
    assert_eq!(out.status.code(), Some(2));
    assert!(
        err.contains(&format!("line {line}")),
        "error should give line {line}:\n{err}"
    );
    for m in must_mention {
        assert!(
            err.contains(m),
            "error message should mention {m:?}:\n{err}"
        );
    }
    assert!(
        !ws.path().join("data/cache").exists(),
        "nothing may be written for a bad config"
    );
}

#[test]
fn unknown_key_is_named_with_its_line() {
    rejected(
        &[("vth_mant = 50 ", "vth_mantissa = 50")],
        &["unknown field `vth_mantissa`", "loihi.random.vth_mantissa"],
    );
}

#[test]
fn unknown_section_is_rejected() {
    rejected(
        &[("[ensemble]", "[ensembles]")],
        &["unknown field `ensembles`"],
    );
}

#[test]
fn wrong_type_is_named() {
    rejected(
        &[("trials = 25", "trials = \"many\"")],
        &["`protocol.trials`", "invalid type"],
    );
}

#[test]
fn decay_outside_hardware_range() {
    rejected(
        &[("decay_u_4096 = 380", "decay_u_4096 = 5000")],
        &[
            "`loihi.anisotropic.decay_u_4096`",
            "5000 is outside 0..=4096",
        ],
    );
}

#[test]
fn weight_mantissa_outside_range() {
    rejected(
        &[("weight_inh_mant = -48 ", "weight_inh_mant = -300")],
        &[
            "`network.anisotropic.weight_inh_mant`",
            "-300 is outside -256..=0",
        ],
    );
}

#[test]
fn negative_sigma() {
    rejected(
        &[(
            "sigma_exc_grid_units = 12.0",
            "sigma_exc_grid_units = -12.0",
        )],
        &[
            "`network.anisotropic.sigma_exc_grid_units`",
            "must be a finite number > 0",
        ],
    );
}

#[test]
fn pool_window_must_divide_grid() {
    rejected(
        &[("window_grid_units = 10", "window_grid_units = 7")],
        &[
            "`pooling.window_grid_units`",
            "must divide the E grid side (60): the windows tile the grid",
        ],
    );
}

#[test]
fn pool_weight_scale_that_rounds_to_nothing_is_named() {
    rejected(
        &[("weight_scale = 1.0 ", "weight_scale = 0.0001 ")],
        &[
            "`pooling.weight_scale`",
            "random network's pool weight 1",
            "has no Loihi mantissa",
        ],
    );
}

#[test]
fn all_problems_are_reported_together() {
    rejected(
        &[
            ("decay_v_4096 = 400", "decay_v_4096 = 4097"),
            ("vth_mant = 1000", "vth_mant = -1"),
        ],
        &[
            "loihi.anisotropic.decay_v_4096",
            "loihi.anisotropic.vth_mant",
        ],
    );
}

#[test]
fn missing_key_is_named() {
    let ws = Workspace::new(&[]);
    let text = std::fs::read_to_string(ws.config()).unwrap();
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("movement_s"))
        .map(|l| format!("{l}\n"))
        .collect();
    ws.write_config(&text);
    let out = ws.aniso(&["status"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("missing field `movement_s`"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn missing_config_file_is_clear() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_aniso"))
        .args(["--config", "/nonexistent/pipeline.toml", "status"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("cannot read config /nonexistent/pipeline.toml"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_continued_movement_needs_the_synthetic_targets() {
    rejected(
        &[(
            "trajectories_extend = \"stretch\"",
            "trajectories_extend = \"continue\"",
        )],
        &[
            "`readout.trajectories_extend`",
            "readout.trajectories = \"synthetic\"",
        ],
    );
    rejected(
        &[(
            "trajectories_extend = \"stretch\"",
            "trajectories_extend = \"onwards\"",
        )],
        &["`readout.trajectories_extend`", "unknown variant `onwards`"],
    );
}
