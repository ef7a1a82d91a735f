//! `aniso run connectivity` with the default config writes the authors' seed-2 networks: the
//! degrees artifact equals every per-block check value of tests/vectors/pelenet.

use crate::common::*;

#[test]
fn default_config_builds_the_seed2_networks() {
    let ws = paper_run().copy();
    let out = ws.aniso(&["run", "connectivity"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let checks: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(vectors_dir().join("pelenet/check_values.json")).unwrap(),
    )
    .unwrap();
    for (stage_dir, name) in [
        ("connectivity-anisotropic", "aniso_seed2"),
        ("connectivity-random", "random_seed2"),
    ] {
        let expected = &checks["networks"][name];
        let d = ws.artifact(stage_dir, "degrees.parquet");
        let blocks = d.strs("block").unwrap();
        let nnz = d.ints("nnz").unwrap();
        let mut total = 0;
        for (i, b) in blocks.iter().enumerate() {
            let label = format!("{}->{}", &b[..1], &b[1..]);
            let e = &expected["blocks"][&label];
            assert_eq!(nnz[i], e["nnz"].as_i64().unwrap(), "{name} {label} nnz");
            total += nnz[i];
            for dir in ["out", "in"] {
                let min = d.ints(&format!("{dir}_degree_min")).unwrap()[i];
                let max = d.ints(&format!("{dir}_degree_max")).unwrap()[i];
                let mean = d.f64s(&format!("{dir}_degree_mean")).unwrap()[i];
                let ed = &e[format!("{dir}_degree")];
                assert_eq!(min, ed["min"].as_i64().unwrap(), "{name} {label} {dir} min");
                assert_eq!(max, ed["max"].as_i64().unwrap(), "{name} {label} {dir} max");
                assert_eq!(
                    mean,
                    ed["mean"].as_f64().unwrap(),
                    "{name} {label} {dir} mean"
                );
            }
        }
        assert_eq!(
            total,
            expected["total_nnz"].as_i64().unwrap(),
            "{name} total"
        );
    }
    // The landscape's realised directions (null = Perlin index 0, no shift).
    let n = ws.artifact("connectivity-anisotropic", "neurons.parquet");
    let dirs = match n.column("direction").unwrap() {
        aniso::table::Column::OptU8(d) => d.clone(),
        _ => panic!("direction must be nullable u8"),
    };
    let counts = &checks["networks"]["aniso_seed2"]["landscape"]["direction_counts"];
    let none = dirs.iter().filter(|d| d.is_none()).count() - 900; // I neurons have no direction
    assert_eq!(none as i64, counts["none"].as_i64().unwrap());
    for k in 0..8u8 {
        let c = dirs.iter().filter(|d| **d == Some(k)).count() as i64;
        assert_eq!(
            c,
            counts[format!("k{k}")].as_i64().unwrap(),
            "direction k{k}"
        );
    }
}
