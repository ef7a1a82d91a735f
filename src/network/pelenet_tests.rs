//! Checks the seed-2 networks against `tests/vectors/pelenet/check_values.json`.

use faer::Par;
use serde_json::Value;

use crate::network::pelenet::*;
use crate::network::spectral::eigenvalues_w255;
use crate::network::test_json::{f64_of, read_vectors};
use crate::network::types::{Block, Network};

fn check_values() -> Value {
    read_vectors("pelenet/check_values.json")
}

fn ints(v: &Value) -> Vec<i64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_i64().expect("integer"))
        .collect()
}

/// min, mean (sum / count in f64, as numpy does for integer degrees) and max.
fn summary(degrees: &[u64]) -> (u64, f64, u64) {
    let sum: u64 = degrees.iter().sum();
    let min = *degrees.iter().min().unwrap();
    let max = *degrees.iter().max().unwrap();
    (min, sum as f64 / degrees.len() as f64, max)
}

fn assert_summary(what: &str, degrees: &[u64], want: &Value) {
    let (min, mean, max) = summary(degrees);
    assert_eq!(min, want["min"].as_u64().unwrap(), "{what} min");
    assert_eq!(max, want["max"].as_u64().unwrap(), "{what} max");
    assert_eq!(mean, f64_of(&want["mean"]), "{what} mean");
}

fn label(b: Block) -> &'static str {
    match b {
        Block::EE => "E->E",
        Block::EI => "E->I",
        Block::IE => "I->E",
        Block::II => "I->I",
    }
}

/// Structural invariants plus every per-block number of `want["blocks"]`.
fn check_network(net: &Network, want: &Value) {
    let n = net.n_neurons();
    let edges: Vec<_> = net.edges().collect();
    assert!(
        edges
            .windows(2)
            .all(|w| (w[0].source, w[0].target) < (w[1].source, w[1].target)),
        "edges must be unique and sorted by (source, target)"
    );
    let self_conn = net.edges().filter(|e| e.source == e.target).count();
    assert_eq!(self_conn as u64, want["self_connections"].as_u64().unwrap());
    assert_eq!(net.n_edges() as u64, want["total_nnz"].as_u64().unwrap());
    for e in net.edges() {
        assert!((e.target as usize) < n);
    }

    let mut out_deg = vec![[0u64; 2]; n]; // [to E, to I] per source
    let mut in_deg = vec![[0u64; 2]; n]; // [from E, from I] per target
    for e in net.edges() {
        out_deg[e.source as usize][usize::from(!net.is_exc(e.target))] += 1;
        in_deg[e.target as usize][usize::from(!net.is_exc(e.source))] += 1;
    }
    let pop = |exc: bool| if exc { 0..net.n_exc } else { net.n_exc..n };
    for block in Block::ALL {
        let (src_exc, tgt_exc) = match block {
            Block::EE => (true, true),
            Block::EI => (true, false),
            Block::IE => (false, true),
            Block::II => (false, false),
        };
        let w = &want["blocks"][label(block)];
        let nnz = net.edges().filter(|&e| net.block_of(e) == block).count();
        assert_eq!(
            nnz as u64,
            w["nnz"].as_u64().unwrap(),
            "{} nnz",
            label(block)
        );
        let outs: Vec<u64> = pop(src_exc)
            .map(|s| out_deg[s][usize::from(!tgt_exc)])
            .collect();
        let ins: Vec<u64> = pop(tgt_exc)
            .map(|t| in_deg[t][usize::from(!src_exc)])
            .collect();
        assert_summary(
            &format!("{} out-degree", label(block)),
            &outs,
            &w["out_degree"],
        );
        assert_summary(
            &format!("{} in-degree", label(block)),
            &ins,
            &w["in_degree"],
        );
    }
}

#[test]
fn aniso_seed2_blocks_and_weights() {
    let cv = check_values();
    let want = &cv["networks"]["aniso_seed2"];
    let net = generate_anisotropic(&PelenetAnisoParams::paper()).unwrap();
    assert_eq!(
        (net.n_exc, net.n_inh, net.exc_side, net.inh_side),
        (3600, 900, 60, 30)
    );
    check_network(&net, want);
    for e in net.edges() {
        let key = label(net.block_of(e));
        assert_eq!(
            e.weight_mantissa as i64,
            want["weight_mantissa"][key].as_i64().unwrap()
        );
    }
}

#[test]
fn aniso_seed2_first_draws_of_source_0() {
    let cv = check_values();
    let want = &cv["networks"]["aniso_seed2"];
    let p = PelenetAnisoParams::paper();
    let e_grid = Grid { rows: 60, cols: 60 };
    let ncon = draws_per_source(p.p_conn, 3600);
    assert_eq!(ncon, 180);
    let ee = Projection {
        src: e_grid,
        tgt: e_grid,
        ncon,
        sigma: p.sigma_exc_grid_units,
    };
    let mut raw = Vec::new();
    TargetDrawer::new(p.seed).draw(&ee, 0, &mut raw);
    assert_eq!(raw.len(), 180);
    assert_eq!(raw[..10].to_vec(), ints(&want["ee_raw_draws_src0_first10"]));

    // Source 0 has L = 5: direction 5, id offset −61 (mod 3600).
    let landscape = landscape_index(&p);
    assert_eq!(landscape[0], 5);
    let offset = p.shift * move_table(60)[(landscape[0] % 8) as usize];
    assert_eq!(offset, -61);
    shift_targets(&mut raw, offset, 3600);
    assert_eq!(
        raw[..10].to_vec(),
        ints(&want["ee_src0_first10_after_shift"])
    );
}

#[test]
fn aniso_seed2_landscape() {
    let cv = check_values();
    let want = &cv["networks"]["aniso_seed2"]["landscape"];
    let p = PelenetAnisoParams::paper();
    let l = landscape_index(&p);
    assert_eq!(l.len(), 3600);
    let mut counts = vec![0i64; 11];
    for &v in &l {
        counts[v as usize] += 1; // panics (fails) if any L > 10
    }
    assert_eq!(counts, ints(&want["L_counts_0_to_10"]));
    assert_eq!(
        l.iter().map(|&v| v as i64).sum::<i64>(),
        want["L_sum"].as_i64().unwrap()
    );
    assert_eq!(
        move_table(60).to_vec(),
        ints(&want["move_table_id_offsets"])
    );

    let net = generate_anisotropic(&p).unwrap();
    let dc = &want["direction_counts"];
    let none = net.direction.iter().filter(|d| d.is_none()).count();
    assert_eq!(none as u64, dc["none"].as_u64().unwrap());
    for k in 0..8u8 {
        let c = net.direction.iter().filter(|&&d| d == Some(k)).count();
        assert_eq!(
            c as u64,
            dc[format!("k{k}").as_str()].as_u64().unwrap(),
            "direction k{k}"
        );
    }
    // The direction of each neuron is its L: None for 0, L mod 8 otherwise.
    for (d, &v) in net.direction.iter().zip(&l) {
        assert_eq!(*d, if v == 0 { None } else { Some(v % 8) });
    }
}

#[test]
fn random_seed2_blocks_and_weights() {
    let cv = check_values();
    let want = &cv["networks"]["random_seed2"];
    let net = generate_random(&PelenetRandomParams::paper()).unwrap();
    assert_eq!(
        (net.n_exc, net.n_inh, net.exc_side, net.inh_side),
        (3600, 900, 60, 30)
    );
    assert!(net.direction.iter().all(|d| d.is_none()) && net.direction.len() == 3600);
    check_network(&net, want);
    let mut ins = vec![0u64; 4500];
    let mut outs = vec![0u64; 4500];
    for e in net.edges() {
        ins[e.target as usize] += 1;
        outs[e.source as usize] += 1;
        let key = if net.is_exc(e.source) {
            "E sources"
        } else {
            "I sources"
        };
        assert_eq!(
            e.weight_mantissa as i64,
            want["weight_mantissa"][key].as_i64().unwrap()
        );
    }
    assert_summary("in-degree (all)", &ins, &want["in_degree_all"]);
    assert_summary("out-degree (all)", &outs, &want["out_degree_all"]);
}

#[test]
fn generators_are_deterministic() {
    let a = generate_anisotropic(&PelenetAnisoParams::paper()).unwrap();
    assert_eq!(
        a,
        generate_anisotropic(&PelenetAnisoParams::paper()).unwrap()
    );
    let r = generate_random(&PelenetRandomParams::paper()).unwrap();
    assert_eq!(r, generate_random(&PelenetRandomParams::paper()).unwrap());
}

#[test]
fn bad_parameters_are_errors() {
    let mut p = PelenetAnisoParams::paper();
    p.p_conn = 1.5;
    assert!(generate_anisotropic(&p).is_err());
    let mut p = PelenetAnisoParams::paper();
    p.exc_side = 0;
    assert!(generate_anisotropic(&p).is_err());
    let mut p = PelenetAnisoParams::paper();
    p.sigma_inh_grid_units = f64::NAN;
    assert!(generate_anisotropic(&p).is_err());
    let mut p = PelenetAnisoParams::paper();
    p.perlin_size = 0.0;
    assert!(generate_anisotropic(&p).is_err());
    let mut r = PelenetRandomParams::paper();
    r.n_inh = 899;
    assert!(generate_random(&r).is_err());
    let mut r = PelenetRandomParams::paper();
    r.p_conn = -0.1;
    assert!(generate_random(&r).is_err());
}

#[test]
fn linspace_matches_numpy_formula() {
    let g = linspace(0.0, 4.0, 60);
    assert_eq!(g.len(), 60);
    for (i, &v) in g.iter().enumerate().take(59) {
        assert_eq!(v, i as f64 * (4.0 / 59.0));
    }
    assert_eq!(g[59], 4.0);
    assert_eq!(linspace(1.0, 2.0, 1), vec![1.0]);
    assert!(linspace(1.0, 2.0, 0).is_empty());
}

/// Whether λ and its conjugate are in `eig`, to `tol` in each component.
fn has_conjugate_pair(eig: &[(f64, f64)], re: f64, im: f64, tol: f64) -> bool {
    let has = |im: f64| {
        eig.iter()
            .any(|&(a, b)| (a - re).abs() <= tol && (b - im).abs() <= tol)
    };
    has(im) && has(-im)
}

/// Returns (our spectral radius, the check value), after checking that the check value's
/// eigenvalue pair is in our spectrum to 1e-6.
fn radius_and_check(key: &str, net: &Network) -> (f64, f64) {
    let cv = check_values();
    let want = &cv["networks"][key]["spectral_radius"];
    let value = f64_of(&want["value"]);
    let pair = &want["eigenvalue_re_abs_im"];
    let (re, im) = (f64_of(&pair[0]), f64_of(&pair[1]));
    let eig = eigenvalues_w255(net, Par::Seq).unwrap();
    assert_eq!(eig.len(), 4500);
    assert!(
        has_conjugate_pair(&eig, re, im, 1e-6),
        "{key}: {re} ± {im}i is not an eigenvalue"
    );
    let r = eig.iter().map(|&(a, b)| a.hypot(b)).fold(0.0, f64::max);
    (r, value)
}

#[test]
fn aniso_seed2_spectral_radius() {
    let net = generate_anisotropic(&PelenetAnisoParams::paper()).unwrap();
    let (r, value) = radius_and_check("aniso_seed2", &net);
    assert!(
        (r - value).abs() <= 1e-6,
        "spectral radius {r}, expected {value}"
    );
}

/// The authors' ARPACK k=1 value (1.18674, printed 1.187) is an eigenvalue of our matrix but not
/// the largest |λ|: the dense spectrum has two pairs above it (see spectral.rs and docs/model.md §1.3).
#[test]
fn random_seed2_spectral_radius() {
    let net = generate_random(&PelenetRandomParams::paper()).unwrap();
    let (r, value) = radius_and_check("random_seed2", &net);
    assert!(
        r > value + 1e-3,
        "expected the dense radius {r} to exceed ARPACK's {value}"
    );
}
