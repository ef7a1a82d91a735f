//! `noise.pnoise2` on the grid the authors' generator samples it at, checked against
//! `tests/vectors/pelenet/pnoise2.json` (a test of [`super::pnoise`] through
//! [`super::pelenet`]'s grid, kept apart so that `pnoise` does not import `pelenet`).

use crate::network::pelenet::{landscape_index, linspace, PelenetAnisoParams};
use crate::network::pnoise::{noise2, pnoise2};
use crate::network::test_json::{f64_of, read_vectors};
use serde_json::Value;

fn vectors() -> Value {
    read_vectors("pelenet/pnoise2.json")
}

fn bits(v: &Value, key: &str) -> u32 {
    let s = v[key].as_str().unwrap_or_else(|| panic!("{key} missing"));
    u32::from_str_radix(s.trim_start_matches("0x"), 16).expect("hex bit pattern")
}

fn check_record(rec: &Value, grid: &[f64]) {
    let r = rec["r"].as_u64().unwrap() as usize;
    let c = rec["c"].as_u64().unwrap() as usize;
    // Our grid reproduces the f64 arguments and their f32 roundings.
    assert_eq!(grid[r], f64_of(&rec["x"]), "g[{r}]");
    assert_eq!(grid[c], f64_of(&rec["y"]), "g[{c}]");
    assert_eq!((grid[r] as f32).to_bits(), bits(rec, "x_f32_bits"));
    assert_eq!((grid[c] as f32).to_bits(), bits(rec, "y_f32_bits"));
    let v = noise2(grid[r] as f32, grid[c] as f32, 4.0, 4.0, 0);
    assert_eq!(
        v.to_bits(),
        bits(rec, "value_f32_bits"),
        "pnoise2 at ({r}, {c})"
    );
    assert_eq!(
        pnoise2(grid[r], grid[c], 4.0, 4.0, 0),
        f64_of(&rec["value"])
    );
}

#[test]
fn sample_points_bit_exact() {
    let v = vectors();
    let grid = linspace(0.0, 4.0, 60);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 10);
    let landscape = landscape_index(&PelenetAnisoParams::paper());
    for rec in points {
        check_record(rec, &grid);
        let (r, c) = (
            rec["r"].as_u64().unwrap() as usize,
            rec["c"].as_u64().unwrap() as usize,
        );
        assert_eq!(
            landscape[r * 60 + c] as u64,
            rec["L"].as_u64().unwrap(),
            "L at ({r}, {c})"
        );
    }
}

#[test]
fn grid_extremes_and_positions() {
    let v = vectors();
    let grid = linspace(0.0, 4.0, 60);
    check_record(&v["grid_min"], &grid);
    check_record(&v["grid_max"], &grid);
    let mut values = Vec::new();
    for r in 0..60 {
        for c in 0..60 {
            values.push((pnoise2(grid[r], grid[c], 4.0, 4.0, 0), r, c));
        }
    }
    let min = values.iter().map(|t| t.0).fold(f64::INFINITY, f64::min);
    let max = values.iter().map(|t| t.0).fold(f64::NEG_INFINITY, f64::max);
    let at = |m: f64| {
        values
            .iter()
            .filter(|t| t.0 == m)
            .map(|t| (t.1, t.2))
            .collect::<Vec<_>>()
    };
    let pos = |key: &str| {
        let rec = &v[key];
        vec![(
            rec["r"].as_u64().unwrap() as usize,
            rec["c"].as_u64().unwrap() as usize,
        )]
    };
    assert_eq!(min, f64_of(&v["grid_min"]["value"]));
    assert_eq!(max, f64_of(&v["grid_max"]["value"]));
    // Each extreme is attained at exactly one grid point.
    assert_eq!(at(min), pos("grid_min"));
    assert_eq!(at(max), pos("grid_max"));
}

#[test]
fn seam_rows_and_columns_repeat() {
    let grid = linspace(0.0, 4.0, 60);
    for k in 0..60 {
        let n = |r: usize, c: usize| pnoise2(grid[r], grid[c], 4.0, 4.0, 0);
        assert_eq!(n(0, k).to_bits(), n(59, k).to_bits());
        assert_eq!(n(k, 0).to_bits(), n(k, 59).to_bits());
    }
}
