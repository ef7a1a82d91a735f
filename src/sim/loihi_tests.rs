//! Unit tests of the compartment step, the CSR and parameter validation (child of `loihi`).

use super::*;

fn one_neuron(params: CompartmentParams) -> LoihiSim {
    let store = SynapseStore::from_edges(1, &[]).unwrap();
    LoihiSim::new(Arc::new(
        LoihiNetwork::new(store, &NeuronParams::uniform(params)).unwrap(),
    ))
}

#[test]
fn decay_truncates_toward_zero() {
    // 4095·3716/4096 = 3715.09.. ; the negative value must round to −3715, not −3716.
    assert_eq!(decay_toward_zero(4095, 3716), 3715);
    assert_eq!(decay_toward_zero(-4095, 3716), -3715);
    assert_eq!(decay_toward_zero(-1, 4095), 0);
    assert_eq!(decay_toward_zero(-(1 << 23), 0), 0);
}

#[test]
fn wrap_is_24_bit_twos_complement() {
    assert_eq!(wrap_24((1 << 23) - 1), (1 << 23) - 1);
    assert_eq!(wrap_24(1 << 23), -(1 << 23));
    assert_eq!(wrap_24(-(1 << 23) - 1), (1 << 23) - 1);
}

#[test]
fn input_jump_applies_exponent_then_16_bit_range() {
    assert_eq!(input_jump(12, 0), 768);
    assert_eq!(input_jump(-48, 0), -3072);
    assert_eq!(input_jump(255, 2), 255 * 4 * 64);
    // Arithmetic shift of the sum: −3 >> 1 = −2 (toward −∞, as lava's np.right_shift).
    assert_eq!(input_jump(-3, -1), -2 * 64);
    assert_eq!(input_jump(32768, 0), -32768 * 64);
}

#[test]
fn validate_rejects_out_of_range_fields() {
    let ok = CompartmentParams::paper_aniso();
    ok.validate().unwrap();
    let bad = [
        CompartmentParams {
            decay_u_4096: 4097,
            ..ok
        },
        CompartmentParams {
            decay_v_4096: 5000,
            ..ok
        },
        CompartmentParams { vth_mant: -1, ..ok },
        CompartmentParams {
            vth_mant: 1 << 17,
            ..ok
        },
        CompartmentParams {
            refractory_delay: 0,
            ..ok
        },
        CompartmentParams {
            refractory_delay: 64,
            ..ok
        },
        CompartmentParams {
            bias_mant: 4096,
            ..ok
        },
        CompartmentParams {
            bias_mant: -4097,
            ..ok
        },
        CompartmentParams { bias_exp: 8, ..ok },
        CompartmentParams {
            weight_exp: 8,
            ..ok
        },
        CompartmentParams {
            weight_exp: -9,
            ..ok
        },
    ];
    for p in bad {
        let err = p.validate().unwrap_err().to_string();
        assert!(err.contains("outside"), "{err}");
    }
    for p in [
        CompartmentParams {
            decay_u_4096: 4096,
            decay_v_4096: 0,
            vth_mant: VTH_MANT_MAX,
            refractory_delay: 63,
            ..ok
        },
        CompartmentParams {
            bias_mant: -4096,
            bias_exp: 7,
            weight_exp: -8,
            ..ok
        },
    ] {
        p.validate().unwrap();
    }
}

#[test]
fn csr_from_columns_merges_like_a_map_over_many_chunks() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(3);
    let n = 500u32;
    let rows: Vec<(u32, u32, i16)> = (0..150_000)
        .map(|_| {
            (
                rng.random_range(0..n - 10),
                rng.random_range(0..60),
                rng.random_range(WEIGHT_MANT_MIN..=WEIGHT_MANT_MAX),
            )
        })
        .collect();
    let mut sums = std::collections::BTreeMap::new();
    for &(s, t, w) in &rows {
        *sums.entry((s, t)).or_insert(0i64) += w as i64;
    }
    let (src, tgt, w): (Vec<u32>, Vec<u32>, Vec<i16>) = (
        rows.iter().map(|r| r.0).collect(),
        rows.iter().map(|r| r.1).collect(),
        rows.iter().map(|r| r.2).collect(),
    );
    let store = SynapseStore::from_columns(n, &src, &tgt, &w).unwrap();
    let from_rows = SynapseStore::from_edges(n, &rows).unwrap();
    let wide = SynapseStore::build_keyed(n, rows.len(), |i| rows[i], false, true).unwrap();
    let mut seen = std::collections::BTreeMap::new();
    for s in 0..n {
        let (targets, weights) = store.row(s);
        assert!(targets.windows(2).all(|p| p[0] <= p[1]), "row {s} sorted");
        assert_eq!(from_rows.row(s), (targets, weights));
        assert_eq!(wide.row(s), (targets, weights));
        for (&t, &w) in targets.iter().zip(weights) {
            *seen.entry((s, t)).or_insert(0i64) += w as i64;
        }
    }
    sums.retain(|_, v| *v != 0);
    assert_eq!(seen, sums);
    assert!(SynapseStore::from_columns(n, &src, &tgt[1..], &w).is_err());
    let mut bad = w.clone();
    bad[140_000] = 300;
    bad[149_000] = -300;
    let err = SynapseStore::from_columns(n, &src, &tgt, &bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("row 140000"), "{err}");
}

#[test]
fn csr_adds_duplicates_and_rejects_bad_rows() {
    let store =
        SynapseStore::from_edges(3, &[(0, 2, 5), (0, 1, 7), (0, 2, 6), (2, 0, -256)]).unwrap();
    assert_eq!(store.row(0), (&[1u32, 2][..], &[7i16, 11][..]));
    assert_eq!(store.row(1), (&[][..], &[][..]));
    assert_eq!(store.row(2), (&[0u32][..], &[-256i16][..]));
    // 200 copies of 255 exceed i16 when merged; the total must still be exact.
    let many = vec![(0u32, 1u32, 255i16); 200];
    let store = SynapseStore::from_edges(2, &many).unwrap();
    assert_eq!(
        store.row(0).1.iter().map(|&w| w as i32).sum::<i32>(),
        200 * 255
    );
    let canceled = SynapseStore::from_edges(2, &[(0, 1, 5), (0, 1, -5)]).unwrap();
    assert_eq!(canceled.n_synapses(), 0);

    assert!(SynapseStore::from_edges(3, &[(3, 0, 1)])
        .unwrap_err()
        .to_string()
        .contains("source 3"));
    assert!(SynapseStore::from_edges(3, &[(0, 7, 1)])
        .unwrap_err()
        .to_string()
        .contains("target 7"));
    assert!(SynapseStore::from_edges(3, &[(0, 1, 256)])
        .unwrap_err()
        .to_string()
        .contains("256"));
    assert!(SynapseStore::from_edges(3, &[(0, 1, -257)])
        .unwrap_err()
        .to_string()
        .contains("-257"));
}

#[test]
fn threshold_is_strict_and_delivery_takes_one_step() {
    // D_u = D_v = 4096: u and v hold only this step's values, so v = 64·A exactly.
    let p = CompartmentParams {
        decay_u_4096: 4096,
        decay_v_4096: 4096,
        vth_mant: 10,
        refractory_delay: 1,
        bias_mant: 0,
        bias_exp: 0,
        weight_exp: 0,
    };
    let mut sim = one_neuron(p);
    sim.step(&[(0, 10)]).unwrap(); // fired now, integrated next step
    assert_eq!((sim.u()[0], sim.spikes().len()), (0, 0));
    sim.step(&[(0, 11)]).unwrap();
    assert_eq!((sim.u()[0], sim.v()[0], sim.spikes().len()), (640, 640, 0)); // v == threshold: no spike
    sim.step(&[]).unwrap();
    assert_eq!(
        (sim.u()[0], sim.v()[0], sim.spikes()),
        (704, 0, &[0u32][..])
    );
}

#[test]
fn refractory_delay_holds_v_for_r_minus_1_steps() {
    // Constant drive far above threshold: the neuron fires as often as R allows.
    for r in [1u8, 2, 3, 5] {
        let p = CompartmentParams {
            decay_u_4096: 0,
            decay_v_4096: 4096,
            vth_mant: 1,
            refractory_delay: r,
            bias_mant: 0,
            bias_exp: 0,
            weight_exp: 0,
        };
        let mut sim = one_neuron(p);
        sim.step(&[(0, 100)]).unwrap();
        let mut spike_steps = Vec::new();
        for k in 1..=20u32 {
            sim.step(&[]).unwrap();
            assert_eq!(sim.u()[0], 6400, "u integrates through the hold");
            if !sim.spikes().is_empty() {
                spike_steps.push(k);
            } else {
                assert_eq!(sim.v()[0], 0, "R = {r}: v held at 0 at step {k}");
            }
        }
        let expected: Vec<u32> = (1..=20).step_by(r as usize).collect();
        assert_eq!(spike_steps, expected, "R = {r}");
    }
}

#[test]
fn v_clamps_at_24_bit_limits() {
    let p = CompartmentParams {
        decay_u_4096: 0,
        decay_v_4096: 0,
        vth_mant: VTH_MANT_MAX,
        refractory_delay: 1,
        bias_mant: 0,
        bias_exp: 0,
        weight_exp: 0,
    };
    let mut sim = one_neuron(p);
    sim.step(&[(0, -32768)]).unwrap();
    for _ in 0..10 {
        sim.step(&[]).unwrap();
    }
    assert_eq!(sim.u()[0], -32768 * 64);
    assert_eq!(sim.v()[0], -V_LIMIT);
}

#[test]
fn reset_drops_pending_and_keeps_new_external() {
    let mut sim = one_neuron(CompartmentParams::paper_aniso());
    sim.step(&[(0, 255)]).unwrap();
    sim.reset_step(&[(0, 3)]).unwrap();
    assert_eq!((sim.u()[0], sim.v()[0], sim.pending_input()[0]), (0, 0, 3));
    sim.step(&[]).unwrap();
    assert_eq!(sim.u()[0], 3 * 64);
    assert_eq!(sim.steps_done(), 3);
}

#[test]
fn external_and_param_errors_are_reported() {
    let mut sim = one_neuron(CompartmentParams::paper_aniso());
    assert!(sim
        .step(&[(1, 5)])
        .unwrap_err()
        .to_string()
        .contains("neuron 1"));
    assert!(sim
        .step(&[(0, 40000)])
        .unwrap_err()
        .to_string()
        .contains("40000"));
    let bad = CompartmentParams {
        refractory_delay: 0,
        ..CompartmentParams::paper_aniso()
    };
    let err = simulate(2, &[], &NeuronParams::uniform(bad), &[], 5, false)
        .unwrap_err()
        .to_string();
    assert!(err.contains("refractory_delay"), "{err}");
    let p = NeuronParams::uniform(CompartmentParams::paper_aniso());
    assert!(simulate(2, &[], &p, &[(5, 0, 1)], 5, false)
        .unwrap_err()
        .to_string()
        .contains("step 5"));
    assert!(simulate(2, &[], &p, &[(0, 2, 1)], 5, false)
        .unwrap_err()
        .to_string()
        .contains("neuron 2"));
    let short = NeuronParams::indexed(
        vec![
            CompartmentParams::paper_aniso(),
            CompartmentParams::paper_random(),
        ],
        vec![0],
    )
    .unwrap();
    assert!(simulate(2, &[], &short, &[], 5, false)
        .unwrap_err()
        .to_string()
        .contains("cover 1 neurons"));
    assert!(NeuronParams::indexed(vec![CompartmentParams::paper_aniso()], vec![0, 1]).is_err());
}

/// The uniform-parameter step gives the same state and spike flags on every instruction set this
/// CPU has, for states that spike, are refractory, saturate v and wrap u.
#[test]
fn uniform_step_kernels_agree_on_every_instruction_set_this_cpu_has() {
    let n = 1001;
    let mut x = 0x2545_F491_4F6C_DD1Du64;
    let mut next = |range: i64| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x % (2 * range as u64 + 1)) as i64 - range
    };
    let params = CompartmentParams {
        weight_exp: 2,
        bias_mant: 3,
        ..CompartmentParams::paper_aniso()
    };
    let c = StepConstants::new(&params);
    let start: (Vec<i32>, Vec<i32>, Vec<u8>, Vec<i32>) = (
        (0..n).map(|_| next(1 << 23) as i32).collect(),
        (0..n).map(|_| next(1 << 23) as i32).collect(),
        (0..n).map(|i| (i % 3) as u8).collect(),
        (0..n).map(|_| next(20000) as i32).collect(),
    );
    let run = |kernel: fn(UniformState<'_>, &StepConstants)| {
        let (mut u, mut v, mut refractory, mut pending) = start.clone();
        let mut fired = vec![0u8; n];
        let mut all_fired = Vec::new();
        for step in 0..20 {
            if step % 4 == 0 {
                pending.clone_from(&start.3);
            }
            let state = UniformState {
                u: &mut u,
                v: &mut v,
                refractory: &mut refractory,
                pending: &mut pending,
                fired: &mut fired,
            };
            kernel(state, &c);
            all_fired.extend_from_slice(&fired);
        }
        (u, v, refractory, all_fired)
    };
    let portable = run(step_uniform_portable);
    assert!(portable.3.contains(&1), "nothing spiked");
    assert_eq!(run(step_uniform), portable);
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked on the line above).
            assert_eq!(run(|s, c| unsafe { step_uniform_avx2(s, c) }), portable);
        }
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx512vl")
        {
            // SAFETY: the CPU supports these AVX-512 subsets (checked above).
            assert_eq!(run(|s, c| unsafe { step_uniform_avx512(s, c) }), portable);
        }
    }
}

/// Two prototypes in contiguous runs (a reservoir and a pool with its own weight exponent) step
/// with the uniform kernel run by run: the same spikes and states as the per-neuron loop.
#[test]
fn prototype_runs_step_like_the_per_neuron_loop() {
    let n = 300u32;
    let reservoir = CompartmentParams::paper_aniso();
    let pool = CompartmentParams {
        weight_exp: -2,
        ..reservoir
    };
    // Recurrent edges from a fixed pattern, and steady input into the first neurons.
    let edges: Vec<(u32, u32, i16)> = (0..n)
        .flat_map(|s| {
            (1..6).map(move |k| (s, (s * 7 + k * 13) % n, if s % 5 == 0 { -48 } else { 12 }))
        })
        .filter(|&(s, t, _)| s != t)
        .collect();
    let mut dedup = edges.clone();
    dedup.sort();
    dedup.dedup_by_key(|e| (e.0, e.1));
    // Input into the first reservoir neurons, and (four times as strong, for its exponent) into
    // some pool neurons.
    let external: Vec<(u32, u32, i32)> = (0..40)
        .flat_map(|step| {
            (0..25)
                .map(move |k| (step, k, 2550))
                .chain((240..250).map(move |k| (step, k, 10200)))
        })
        .collect();
    let split = 228usize;
    let runs = NeuronParams::indexed(
        vec![reservoir, pool],
        (0..n as usize).map(|i| (i >= split) as u16).collect(),
    )
    .unwrap();
    // The same dynamics with a third, identical prototype alternating in the pool: too many runs,
    // so the per-neuron loop.
    let per_neuron = NeuronParams::indexed(
        vec![reservoir, pool, pool],
        (0..n as usize)
            .map(|i| if i < split { 0 } else { 1 + (i % 2) as u16 })
            .collect(),
    )
    .unwrap();
    let a = simulate(n, &dedup, &runs, &external, 60, true).unwrap();
    let b = simulate(n, &dedup, &per_neuron, &external, 60, true).unwrap();
    assert!(!a.spikes.is_empty());
    assert!(
        a.spikes.iter().any(|&(_, i)| i as usize >= split),
        "the pool part spikes"
    );
    assert_eq!(a, b);
}
