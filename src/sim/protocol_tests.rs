//! Tests of the trial protocol (child module of `protocol`, so it can observe single trials).

use super::*;
use crate::sim::loihi::{simulate, DECAY_UNITY_4096};

/// splitmix64: a small deterministic generator for test networks.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u32) -> u32 {
        (self.next() % n as u64) as u32
    }
}

/// Uniform random E/I network, E weight `w_exc`, I weight `w_inh`, `fan_out` targets per source.
fn random_network(
    n_neurons: u32,
    n_exc: u32,
    fan_out: u32,
    w_exc: i16,
    w_inh: i16,
    seed: u64,
) -> Vec<(u32, u32, i16)> {
    let mut rng = SplitMix(seed);
    let mut edges = Vec::new();
    for s in 0..n_neurons {
        for _ in 0..fan_out {
            let t = rng.below(n_neurons);
            if t != s {
                edges.push((s, t, if s < n_exc { w_exc } else { w_inh }));
            }
        }
    }
    edges
}

/// A 10×10 E grid plus 25 I neurons, tuned (random-network parameters, strong E weights) so that
/// activity never dies out on its own: only the reset can silence it.
fn self_sustaining() -> (
    Vec<(u32, u32, i16)>,
    Reservoir<'static>,
    CompartmentParams,
    ProtocolParams,
) {
    let edges = random_network(125, 100, 30, 40, -20, 7);
    let params = CompartmentParams::paper_random();
    let protocol = ProtocolParams {
        trials: 3,
        ..ProtocolParams::paper_random()
    };
    (
        edges,
        Reservoir {
            edges: Edges::Triples(&[]),
            n_neurons: 125,
            n_exc: 100,
            inh_weight_exp: None,
        },
        params,
        protocol,
    )
}

#[test]
fn reset_window_silences_an_active_network_and_zeroes_state() {
    let (edges, r, params, protocol) = self_sustaining();
    let reservoir = Reservoir {
        edges: Edges::Triples(&edges),
        ..r
    };
    let pool = PoolParams {
        grid_side: 10,
        window: 10,
        weight_mant: 1,
        weight_exp: None,
    };
    let plan = TrialPlan::new(&reservoir, &params, Some(&pool), &protocol).unwrap();
    let mut sim = LoihiSim::new(plan.net.clone());
    let last = protocol.block_steps() - 1;
    for k in 0..3 {
        let mut active_before_reset = false;
        if k > 0 {
            // The previous trial must end active, or this test could not fail.
            active_before_reset =
                !sim.spikes().is_empty() && sim.pending_input().iter().any(|&a| a != 0);
            assert!(
                active_before_reset,
                "trial {}: the network died out before its end",
                k - 1
            );
        }
        let mut spikes_in_reset = 0;
        plan.run_trial(&mut sim, k, |s, sim| {
            if s < protocol.reset_steps {
                spikes_in_reset += sim.spikes().len();
            }
            if s + 1 == protocol.reset_steps {
                assert!(
                    sim.u().iter().chain(sim.v()).all(|&x| x == 0),
                    "trial {k}: u, v not zero at the end of the reset"
                );
                assert!(
                    sim.refractory().iter().all(|&r| r == 0),
                    "trial {k}: refractory counter not zero"
                );
                // Only the generator input, fired in the last reset step, is pending.
                let expected: Vec<i32> = (0..sim.pending_input().len() as u32)
                    .map(|n| {
                        plan.inputs[k]
                            .iter()
                            .filter(|g| g.0 == n)
                            .map(|g| g.1)
                            .sum()
                    })
                    .collect();
                assert_eq!(sim.pending_input(), &expected[..], "trial {k}");
            }
            if s == last {
                assert!(
                    !sim.spikes().is_empty(),
                    "trial {k}: silent at its last step"
                );
            }
        });
        assert_eq!(
            spikes_in_reset, 0,
            "trial {k} (previous trial active: {active_before_reset})"
        );
    }
}

#[test]
fn a_trial_equals_a_plain_simulation_of_its_input() {
    // With the reset, block k on any simulator = a fresh run with the generators fired at
    // input_step − 1, cut to the recorded window.
    let (edges, r, params, protocol) = self_sustaining();
    let reservoir = Reservoir {
        edges: Edges::Triples(&edges),
        ..r
    };
    let out = run_protocol(&reservoir, &params, None, &protocol).unwrap();
    let omitted = omitted_neurons(&protocol, 10).unwrap();
    for (k, omitted_k) in omitted.iter().enumerate() {
        let input: Vec<(u32, u32, i32)> = patch_neurons(&protocol, 10)
            .unwrap()
            .into_iter()
            .filter(|n| !omitted_k.contains(n))
            .map(|n| (protocol.input_step - 1, n, 2550))
            .collect();
        let plain = simulate(
            125,
            &edges,
            &NeuronParams::uniform(params),
            &input,
            protocol.block_steps(),
            false,
        )
        .unwrap();
        let expected: Vec<(u16, u32, u32)> = plain
            .spikes
            .iter()
            .filter(|&&(s, n)| s >= protocol.record_start_step && n < 100)
            .map(|&(s, n)| (k as u16, s - protocol.record_start_step, n))
            .collect();
        let got: Vec<_> = out
            .exc_spikes
            .iter()
            .copied()
            .filter(|t| t.0 == k as u16)
            .collect();
        assert!(!expected.is_empty());
        assert_eq!(got, expected, "trial {k}");
        let counts: Vec<f64> = (0..protocol.record_steps)
            .map(|t| expected.iter().filter(|e| e.1 == t).count() as f64 / 100.0)
            .collect();
        assert_eq!(out.rates[k].exc, counts, "trial {k} rates");
        assert!(out.rates[k].pool.is_empty());
    }
    assert_eq!(out.simulated_steps, 3 * 245);
}

/// Every spike of every block step of trial k on an edgeless 60×60 grid.
fn isolated_trial(
    neuron: CompartmentParams,
    protocol: &ProtocolParams,
    k: usize,
) -> Vec<(u32, u32)> {
    let reservoir = Reservoir {
        edges: Edges::Triples(&[]),
        n_neurons: 3600,
        n_exc: 3600,
        inh_weight_exp: None,
    };
    let plan = TrialPlan::new(&reservoir, &neuron, None, protocol).unwrap();
    let mut sim = LoihiSim::new(plan.net.clone());
    let mut all = Vec::new();
    plan.run_trial(&mut sim, k, |s, sim| {
        all.extend(sim.spikes().iter().map(|&n| (s, n)))
    });
    all
}

#[test]
fn input_neurons_burst_as_model_md_4_1_describes() {
    let protocol = ProtocolParams::paper();
    let p = CompartmentParams::paper_aniso();
    let spikes = isolated_trial(p, &protocol, 0);
    // Burst phase: after each spike v is held for one step and then equals u (v starts from 0),
    // so the neuron fires at s = 30, 32, … as long as u(s) > 64 000. u(30) = 64 · 2550.
    let mut u = 64 * 2550i64;
    let mut burst = Vec::new();
    for s in 30..60u32 {
        if (s - 30) % 2 == 0 {
            if u <= p.threshold_eff() as i64 {
                break;
            }
            burst.push(s);
        }
        u = u * (DECAY_UNITY_4096 - p.decay_u_4096) as i64 / 4096;
    }
    assert!(burst.len() >= 5, "{burst:?}");
    let patch = patch_neurons(&protocol, 60).unwrap();
    for &n in &patch[1..] {
        let times: Vec<u32> = spikes.iter().filter(|e| e.1 == n).map(|e| e.0).collect();
        assert_eq!(&times[..burst.len()], &burst[..], "neuron {n}");
        assert!(
            times.len() > burst.len(),
            "neuron {n}: decaying u keeps driving sparse spikes after the burst"
        );
    }
    // Only the 24 fed neurons ever spike, and nothing before the input step.
    assert!(spikes
        .iter()
        .all(|e| patch[1..].contains(&e.1) && e.0 >= protocol.input_step));

    // Random-network neurons (D_u = 4096: u holds one step's input) fire exactly once, at s = 30.
    let spikes = isolated_trial(
        CompartmentParams::paper_random(),
        &ProtocolParams::paper_random(),
        0,
    );
    let patch = patch_neurons(&ProtocolParams::paper_random(), 60).unwrap();
    let expected: Vec<(u32, u32)> = patch[1..].iter().map(|&n| (30, n)).collect();
    assert_eq!(spikes, expected);
}

#[test]
fn trial_k_omits_patch_neuron_k_in_row_major_order() {
    let protocol = ProtocolParams::paper();
    // docs/model.md §4.1: ids [1484..1488, 1544..1548, 1604..1608, 1664..1668, 1724..1728].
    let expected: Vec<u32> = [1484u32, 1544, 1604, 1664, 1724]
        .iter()
        .flat_map(|&start| start..start + 5)
        .collect();
    assert_eq!(patch_neurons(&protocol, 60).unwrap(), expected);
    let omitted = omitted_neurons(&protocol, 60).unwrap();
    assert_eq!(omitted.len(), 25);
    for (k, o) in omitted.iter().enumerate() {
        assert_eq!(o, &vec![expected[k]]);
    }
    // Through the simulation: at the input step exactly the 24 others spike.
    for k in [0usize, 7, 24] {
        let at_input: Vec<u32> = isolated_trial(CompartmentParams::paper_aniso(), &protocol, k)
            .iter()
            .filter(|e| e.0 == 30)
            .map(|e| e.1)
            .collect();
        let fed: Vec<u32> = expected
            .iter()
            .copied()
            .filter(|&n| n != expected[k])
            .collect();
        assert_eq!(at_input, fed, "trial {k}");
    }
    // Two omissions follow itertools.combinations: (0,1), (0,2), …, (0,24), (1,2), …
    let two = ProtocolParams {
        omitted_per_trial: 2,
        trials: 26,
        ..protocol
    };
    let omitted = omitted_neurons(&two, 60).unwrap();
    assert_eq!(omitted[0], vec![expected[0], expected[1]]);
    assert_eq!(omitted[23], vec![expected[0], expected[24]]);
    assert_eq!(omitted[24], vec![expected[1], expected[2]]);
    assert_eq!(omitted[25], vec![expected[1], expected[3]]);
    // A scaled patch (10 × 10 on a larger grid) omits the 2 × 2 block of stated neuron k.
    let blocks = ProtocolParams {
        patch_size: 10,
        omitted_block_side: 2,
        ..protocol
    };
    let omitted = omitted_neurons(&blocks, 120).unwrap();
    let (r0, c0) = (protocol.patch_row, protocol.patch_col);
    for (k, o) in omitted.iter().enumerate() {
        let (r, c) = (r0 + 2 * (k as u32 / 5), c0 + 2 * (k as u32 % 5));
        let block = vec![
            120 * r + c,
            120 * r + c + 1,
            120 * (r + 1) + c,
            120 * (r + 1) + c + 1,
        ];
        assert_eq!(o, &block, "trial {k}");
    }
    assert!(omitted_neurons(
        &ProtocolParams {
            omitted_block_side: 3,
            ..blocks
        },
        120
    )
    .is_err());
    let too_many = ProtocolParams {
        trials: 26,
        ..protocol
    };
    assert!(omitted_neurons(&too_many, 60)
        .unwrap_err()
        .to_string()
        .contains("only 25 ways"));
}

#[test]
fn output_is_identical_for_one_and_two_threads() {
    // 900 E + 225 I, uniform random, with the pool layer: active enough to exercise everything.
    let edges = random_network(1125, 900, 60, 12, -48, 11);
    let reservoir = Reservoir {
        edges: Edges::Triples(&edges),
        n_neurons: 1125,
        n_exc: 900,
        inh_weight_exp: None,
    };
    let params = CompartmentParams {
        vth_mant: 300,
        ..CompartmentParams::paper_aniso()
    };
    let protocol = ProtocolParams {
        trials: 6,
        patch_row: 10,
        patch_col: 20,
        ..ProtocolParams::paper()
    };
    let pool = PoolParams {
        grid_side: 30,
        window: 10,
        weight_mant: 4,
        weight_exp: None,
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_protocol(&reservoir, &params, Some(&pool), &protocol))
            .unwrap()
    };
    let one = run(1);
    let two = run(2);
    assert!(
        one.exc_spikes.len() > 1000 && !one.pool_spikes.is_empty(),
        "{} E / {} pool spikes",
        one.exc_spikes.len(),
        one.pool_spikes.len()
    );
    assert!(one == two, "1 vs 2 threads differ");
    // Sorted by trial, step, neuron, in the recorded window, with rates per recorded step.
    assert!(
        one.exc_spikes.windows(2).all(|w| w[0] < w[1])
            && one.pool_spikes.windows(2).all(|w| w[0] < w[1])
    );
    assert!(
        one.exc_spikes.iter().all(|e| e.1 < 210 && e.2 < 900)
            && one.pool_spikes.iter().all(|e| e.1 < 210 && e.2 < 18)
    );
    for (k, r) in one.rates.iter().enumerate() {
        assert_eq!((r.exc.len(), r.pool.len()), (210, 210));
        let pool_count = one
            .pool_spikes
            .iter()
            .filter(|e| e.0 == k as u16 && e.1 == 5)
            .count();
        assert_eq!(r.pool[5], pool_count as f64 / 18.0);
    }
}

#[test]
fn invalid_setups_are_rejected() {
    let reservoir = Reservoir {
        edges: Edges::Triples(&[]),
        n_neurons: 3600,
        n_exc: 3600,
        inh_weight_exp: None,
    };
    let p = CompartmentParams::paper_aniso();
    let err = |protocol: ProtocolParams| {
        run_protocol(&reservoir, &p, None, &protocol)
            .unwrap_err()
            .to_string()
    };
    let paper = ProtocolParams::paper();
    assert!(err(ProtocolParams {
        input_step: 29,
        ..paper
    })
    .contains("inside the reset window"));
    assert!(err(ProtocolParams {
        reset_steps: 0,
        input_step: 0,
        ..paper
    })
    .contains("reset_steps"));
    assert!(err(ProtocolParams {
        patch_row: 56,
        ..paper
    })
    .contains("does not fit"));
    assert!(err(ProtocolParams {
        gens_per_neuron: 200,
        ..paper
    })
    .contains("16-bit"));
    assert!(err(ProtocolParams {
        input_weight_mant: 256,
        ..paper
    })
    .contains("256"));
    assert!(err(ProtocolParams {
        input_step: 245,
        ..paper
    })
    .contains("after the end"));
    let not_square = Reservoir {
        edges: Edges::Triples(&[]),
        n_neurons: 3600,
        n_exc: 3500,
        inh_weight_exp: None,
    };
    assert!(run_protocol(&not_square, &p, None, &paper)
        .unwrap_err()
        .to_string()
        .contains("not a square"));
    let wrong_pool = PoolParams {
        grid_side: 30,
        ..PoolParams::paper_aniso()
    };
    assert!(run_protocol(&reservoir, &p, Some(&wrong_pool), &paper)
        .unwrap_err()
        .to_string()
        .contains("grid side"));
}
