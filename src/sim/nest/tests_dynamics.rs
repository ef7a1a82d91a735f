//! Single-neuron dynamics against closed forms and docs/nest.md's NEST-verified numbers, delivery timing,
//! channel/multapse semantics, determinism across threads, and error handling.

use rand::{RngExt, SeedableRng};

use crate::sim::nest::*;

const E: f64 = std::f64::consts::E;

fn run(
    n: usize,
    edges: &[Edge],
    params: IafPscAlphaParams,
    inputs: &[InputSpike],
    t_ms: f64,
) -> NestOutput {
    let net = NestNetwork::build(n, edges, 0.1).unwrap();
    let record: Vec<u32> = (0..n as u32).collect();
    let spec = RunSpec {
        params,
        inputs,
        v0_mv: None,
        t_ms,
        record_neurons: &record,
    };
    simulate_partitioned(&net, &spec, 1).unwrap()
}

fn trace(out: &NestOutput, neuron: u32) -> Vec<StateSample> {
    out.samples
        .iter()
        .filter(|s| s.neuron == neuron)
        .copied()
        .collect()
}

fn input(time_ms: f64, neuron: u32, weight_pa: f64, delay_ms: f64) -> InputSpike {
    InputSpike {
        time_ms,
        neuron,
        weight_pa,
        delay_ms,
    }
}

#[test]
fn one_pa_alpha_psp_peaks_at_0_0221_mv_12_6_ms_after_onset_and_matches_closed_form() {
    let p = IafPscAlphaParams::paper();
    // Spike at 10.0 ms, delay 1 ms: the current starts at 11.0 ms.
    let out = run(1, &[], p, &[input(10.0, 0, 1.0, 1.0)], 80.0);
    let tr = trace(&out, 0);
    let peak = tr.iter().max_by(|a, b| a.v_mv.total_cmp(&b.v_mv)).unwrap();
    let peak_mv = peak.v_mv - p.e_l_mv;
    assert_eq!(format!("{peak_mv:.4}"), "0.0221");
    assert_eq!(
        peak.step - 110,
        126,
        "peak {:.1} ms after onset",
        (peak.step - 110) as f64 * 0.1
    );
    // Closed form for a w-pA alpha current starting at 0: V(u) = e w/(τs C) e^{−u/τm} (1 − e^{−au}(1+au))/a².
    let (ts, tm, c, w) = (5.0, 10.0, 250.0, 1.0);
    let a = 1.0 / ts - 1.0 / tm;
    for s in &tr {
        let u = (s.step - 110) as f64 * 0.1;
        let v_exact = if u <= 0.0 {
            0.0
        } else {
            E * w / (ts * c) * (-u / tm).exp() * (1.0 - (-a * u).exp() * (1.0 + a * u)) / (a * a)
        };
        assert!(
            (s.v_mv - p.e_l_mv - v_exact).abs() < 1e-13,
            "t = {}: {} vs {}",
            s.time_ms,
            s.v_mv - p.e_l_mv,
            v_exact
        );
    }
    eprintln!(
        "1 pA PSP: peak {peak_mv:.6} mV at {:.1} ms after onset",
        (peak.step - 110) as f64 * 0.1
    );
}

#[test]
fn input_current_starts_at_time_plus_delay_and_peaks_at_the_weight() {
    let out = run(
        1,
        &[],
        IafPscAlphaParams::paper(),
        &[input(10.0, 0, 1.0, 1.0)],
        40.0,
    );
    let tr = trace(&out, 0);
    let at = |t: f64| {
        tr.iter()
            .find(|s| s.step == (t * 10.0_f64).round() as i64)
            .unwrap()
            .i_syn_ex_pa
    };
    assert_eq!(at(11.0), 0.0);
    assert_eq!(format!("{:.4}", at(11.1)), "0.0533");
    let peak = tr
        .iter()
        .max_by(|a, b| a.i_syn_ex_pa.total_cmp(&b.i_syn_ex_pa))
        .unwrap();
    assert_eq!(peak.step, 160);
    assert_eq!(format!("{:.3}", peak.i_syn_ex_pa), "1.000");
    for s in &tr {
        let u = ((s.step - 110) as f64 * 0.1).max(0.0);
        let i_exact = u / 5.0 * (1.0 - u / 5.0).exp();
        assert!((s.i_syn_ex_pa - i_exact).abs() < 1e-14, "t = {}", s.time_ms);
        assert_eq!(s.i_syn_in_pa, 0.0);
    }
}

#[test]
fn refractory_window_holds_v_reset_for_exactly_2_ms() {
    let mut p = IafPscAlphaParams::paper();
    p.i_e_pa = 1000.0;
    let out = run(1, &[], p, &[], 60.0);
    assert!(out.spikes.len() >= 2);
    let tr = trace(&out, 0);
    let s = out.spikes[0].step;
    let v_at = |step: i64| tr[(step - 1) as usize].v_mv;
    assert_eq!(tr[(s - 1) as usize].step, s);
    // The row stamped t_s shows the reset; the 20 steps after it (t_s, t_s + 2.0] are held.
    for k in s..=s + 20 {
        assert_eq!(v_at(k), p.v_reset_mv, "step {k}");
    }
    assert!(v_at(s - 1) > p.v_reset_mv);
    assert!(
        v_at(s + 21) > p.v_reset_mv,
        "integration resumes in the step starting at t_s + 2.0 ms"
    );
    // Constant drive: the inter-spike interval is the same every time.
    let isi: Vec<i64> = out
        .spikes
        .windows(2)
        .map(|w| w[1].step - w[0].step)
        .collect();
    assert!(isi.iter().all(|&d| d == isi[0] && d > 20), "{isi:?}");
}

#[test]
fn recurrent_spike_acts_like_an_input_spike_with_the_same_stamp_and_delay() {
    let p = IafPscAlphaParams::paper();
    let edges = [Edge {
        source: 0,
        target: 1,
        weight_pa: 1.0,
        delay_ms: 1.0,
    }];
    let kick = input(10.0, 0, 1e6, 0.1);
    let first = run(3, &edges, p, &[kick], 40.0);
    assert!(first.spikes.iter().all(|s| s.neuron == 0) && first.spikes.len() >= 2);
    // Replay neuron 0's spikes as input rows to neuron 2, same stamps, weight and delay.
    let mut inputs = vec![kick];
    inputs.extend(first.spikes.iter().map(|s| input(s.time_ms, 2, 1.0, 1.0)));
    let second = run(3, &edges, p, &inputs, 40.0);
    let (via_edge, via_input) = (trace(&second, 1), trace(&second, 2));
    for (a, b) in via_edge.iter().zip(&via_input) {
        assert_eq!(a.i_syn_ex_pa.to_bits(), b.i_syn_ex_pa.to_bits());
        assert_eq!(a.v_mv.to_bits(), b.v_mv.to_bits());
    }
    let t_s = first.spikes[0];
    let onset = t_s.step + 10;
    assert_eq!(via_edge[(onset - 1) as usize].i_syn_ex_pa, 0.0);
    assert!(via_edge[onset as usize].i_syn_ex_pa > 0.0);
}

#[test]
fn multapses_add_and_the_sign_selects_the_channel() {
    let p = IafPscAlphaParams::paper();
    let kick = [input(5.0, 0, 1e6, 0.1)];
    let e = |w: f64| Edge {
        source: 0,
        target: 1,
        weight_pa: w,
        delay_ms: 1.0,
    };
    let double = run(2, &[e(40.0), e(40.0)], p, &kick, 30.0);
    let single = run(2, &[e(80.0)], p, &kick, 30.0);
    assert_eq!(trace(&double, 1), trace(&single, 1));
    let inh = run(2, &[e(-3.0)], p, &[kick[0], input(2.0, 1, -2.0, 1.0)], 30.0);
    let tr = trace(&inh, 1);
    assert!(tr.iter().all(|s| s.i_syn_ex_pa == 0.0));
    assert!(tr.iter().any(|s| s.i_syn_in_pa < -2.0) && tr.iter().all(|s| s.i_syn_in_pa <= 0.0));
}

#[test]
fn v_min_bounds_the_membrane_potential() {
    let mut p = IafPscAlphaParams::paper();
    p.v_min_mv = Some(-72.0);
    let out = run(1, &[], p, &[input(1.0, 0, -1000.0, 1.0)], 30.0);
    let tr = trace(&out, 0);
    assert!(tr.iter().all(|s| s.v_mv >= -72.0));
    assert!(tr.iter().any(|s| s.v_mv == -72.0));
    p.v_min_mv = None;
    assert!(
        trace(&run(1, &[], p, &[input(1.0, 0, -1000.0, 1.0)], 30.0), 0)
            .iter()
            .any(|s| s.v_mv < -73.0)
    );
}

/// An active random E–I network with mixed delays, simulated on pools of 1 and 2 threads and with
/// several partition counts: every spike and every recorded state bit must agree.
#[test]
fn identical_output_for_one_and_two_threads_and_any_partitioning() {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
    let (n, n_e) = (1000u32, 800u32);
    let mut edges = Vec::new();
    for s in 0..n {
        let w = if s < n_e { 40.0 } else { -160.0 };
        for _ in 0..40 {
            let t = rng.random_range(0..n);
            let delay_ms = [1.0, 1.5, 2.0][rng.random_range(0..3usize)];
            edges.push(Edge {
                source: s,
                target: t,
                weight_pa: w,
                delay_ms,
            });
        }
    }
    let v0: Vec<f64> = (0..n).map(|_| rng.random_range(-70.0..-55.0)).collect();
    let mut p = IafPscAlphaParams::paper();
    p.i_e_pa = 380.0;
    let inputs = [input(5.0, 3, 300.0, 1.0), input(5.0, 900, -20.0, 0.5)];
    let record = [0u32, 3, 499, 500, 999];
    let net = NestNetwork::build(n as usize, &edges, 0.1).unwrap();
    let spec = RunSpec {
        params: p,
        inputs: &inputs,
        v0_mv: Some(&v0),
        t_ms: 200.0,
        record_neurons: &record,
    };
    let in_pool = |threads: usize, parts: Option<usize>| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| match parts {
            None => simulate(&net, &spec).unwrap(),
            Some(k) => simulate_partitioned(&net, &spec, k).unwrap(),
        })
    };
    let bits = |o: &NestOutput| -> (Vec<(i64, u32)>, Vec<[u64; 3]>) {
        (
            o.spikes.iter().map(|s| (s.step, s.neuron)).collect(),
            o.samples
                .iter()
                .map(|s| {
                    [
                        s.v_mv.to_bits(),
                        s.i_syn_ex_pa.to_bits(),
                        s.i_syn_in_pa.to_bits(),
                    ]
                })
                .collect(),
        )
    };
    let one = in_pool(1, None);
    assert!(
        one.spikes.len() > 1000,
        "network should be active, got {} spikes",
        one.spikes.len()
    );
    assert_eq!(one.samples.len(), record.len() * 2000);
    let reference = bits(&one);
    assert_eq!(bits(&in_pool(2, None)), reference);
    for parts in [2, 5, 1000] {
        assert_eq!(
            bits(&in_pool(2, Some(parts))),
            reference,
            "{parts} partitions"
        );
    }
}

#[test]
fn bad_run_inputs_give_errors() {
    let p = IafPscAlphaParams::paper();
    let net = NestNetwork::build(2, &[], 0.1).unwrap();
    let ok = RunSpec {
        params: p,
        inputs: &[],
        v0_mv: None,
        t_ms: 10.0,
        record_neurons: &[],
    };
    assert!(simulate(&net, &ok).is_ok());
    let v0 = [-70.0];
    let v0_nan = [-70.0, f64::NAN];
    let bad_input = [input(1.0, 5, 1.0, 1.0)];
    let cases = [
        (RunSpec { t_ms: 10.05, ..ok }, "t_ms"),
        (
            RunSpec {
                t_ms: f64::INFINITY,
                ..ok
            },
            "t_ms",
        ),
        (
            RunSpec {
                v0_mv: Some(&v0),
                ..ok
            },
            "v0",
        ),
        (
            RunSpec {
                v0_mv: Some(&v0_nan),
                ..ok
            },
            "v0",
        ),
        (
            RunSpec {
                record_neurons: &[2],
                ..ok
            },
            "recorded neuron",
        ),
        (
            RunSpec {
                inputs: &bad_input,
                ..ok
            },
            "out of range",
        ),
        (
            RunSpec {
                params: IafPscAlphaParams { c_m_pf: -1.0, ..p },
                ..ok
            },
            "C_m",
        ),
    ];
    for (spec, msg) in cases {
        let err = format!("{:#}", simulate(&net, &spec).unwrap_err());
        assert!(err.contains(msg), "expected '{msg}' in '{err}'");
    }
    assert!(NestNetwork::build(0, &[], 0.1).is_err());
    assert!(NestNetwork::build(1, &[], 0.0).is_err());
}

#[test]
fn pulse_packet_with_zero_sdev_is_stamped_one_step_late() {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(1);
    let packet = PulsePacket::single(500, 0.0, 10.0);
    assert_eq!(packet.draw_steps(0.1, &mut rng).unwrap(), vec![(100, 500)]);
    let rows = pulse_packet_inputs(
        &packet,
        &[0],
        1.0,
        1.0,
        0.1,
        PacketSharing::SharedTrain,
        &mut rng,
    )
    .unwrap();
    assert_eq!(rows, vec![input(10.1, 0, 500.0, 1.0)]);
    let tr = trace(&run(1, &[], IafPscAlphaParams::paper(), &rows, 20.0), 0);
    assert_eq!(tr[110].step, 111);
    assert_eq!(tr[110].i_syn_ex_pa, 0.0, "I_syn_ex at 11.1 ms");
    assert!(tr[111].i_syn_ex_pa > 0.0, "onset at 11.1 ms");
}

#[test]
fn pulse_packet_sharing_drop_before_zero_and_expected_counts() {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(2);
    let packet = PulsePacket::single(500, 1.0, 10.0);
    let rows_of = |rows: &[InputSpike], n: u32| -> Vec<(u64, u64)> {
        rows.iter()
            .filter(|r| r.neuron == n)
            .map(|r| (r.time_ms.to_bits(), r.weight_pa.to_bits()))
            .collect()
    };
    let shared = pulse_packet_inputs(
        &packet,
        &[0, 1],
        2.0,
        1.0,
        0.1,
        PacketSharing::SharedTrain,
        &mut rng,
    )
    .unwrap();
    assert_eq!(rows_of(&shared, 0), rows_of(&shared, 1));
    assert_eq!(
        shared.iter().map(|r| r.weight_pa).sum::<f64>(),
        2.0 * 2.0 * 500.0
    );
    let own = pulse_packet_inputs(
        &packet,
        &[0, 1],
        2.0,
        1.0,
        0.1,
        PacketSharing::OwnGenerator,
        &mut rng,
    )
    .unwrap();
    assert_ne!(rows_of(&own, 0), rows_of(&own, 1));

    let expected = packet.expected_steps(0.1).unwrap();
    assert!((expected.iter().map(|e| e.1).sum::<f64>() - 500.0).abs() < 1e-9);
    // Mean over many drawn trains vs the expected count per step, within 5 standard errors.
    let draws = 400;
    let mut mean = std::collections::HashMap::<i64, f64>::new();
    for _ in 0..draws {
        for (k, m) in packet.draw_steps(0.1, &mut rng).unwrap() {
            *mean.entry(k).or_default() += m as f64 / draws as f64;
        }
    }
    for &(k, e) in expected.iter().filter(|e| e.1 > 1.0) {
        let se = (e / draws as f64).sqrt();
        let m = mean.get(&k).copied().unwrap_or(0.0);
        assert!(
            (m - e).abs() < 5.0 * se,
            "step {k}: mean {m} vs expected {e}"
        );
    }

    // A pulse at t0 = 0: spikes that round to negative tics are dropped (NEST's "before now").
    let at_zero = PulsePacket::single(500, 1.0, 0.0);
    let kept: u32 = at_zero
        .draw_steps(0.1, &mut rng)
        .unwrap()
        .iter()
        .map(|&(k, m)| {
            assert!(k >= 0);
            m
        })
        .sum();
    let kept_expected: f64 = at_zero
        .expected_steps(0.1)
        .unwrap()
        .iter()
        .map(|e| e.1)
        .sum();
    let normal = statrs::distribution::Normal::new(0.0, 1.0).unwrap();
    use statrs::distribution::ContinuousCDF;
    assert!((kept_expected - 500.0 * (1.0 - normal.cdf(-0.0015))).abs() < 1e-9);
    assert!(
        (kept as f64 - kept_expected).abs() < 5.0 * (500.0f64 * 0.25).sqrt(),
        "{kept}"
    );
}

/// docs/nest.md §5: 500 × 1 pA with sd 1 ms peak at ≈ 11.0 mV from rest, below the 15 mV to threshold; the
/// threshold weight is then ≈ 15/11 pA. Uses the expected (smooth) input, so it is deterministic.
#[test]
fn paper_input_is_subthreshold_and_threshold_weight_follows_linearity() {
    let p = IafPscAlphaParams::paper();
    let packet = PulsePacket::single(500, 1.0, 10.0);
    let r = packet_response(&p, &packet, 1.0, 1.0, 0.1, PacketRealisation::Expected).unwrap();
    assert_eq!(format!("{:.1}", r.peak_depolarisation_mv), "11.0");
    assert!(r.first_spike_ms.is_none());
    let w = min_firing_weight_pa(&p, &packet, 1.0, 0.1, PacketRealisation::Expected, 1e-9).unwrap();
    let linear = (p.v_th_mv - p.e_l_mv) / r.peak_depolarisation_mv;
    assert!(
        (w - linear).abs() < 1e-6 * linear,
        "bisection {w} vs 15 mV / peak {linear}"
    );
    let fired = packet_response(&p, &packet, w, 1.0, 0.1, PacketRealisation::Expected).unwrap();
    assert!(fired.first_spike_ms.is_some());
    eprintln!(
        "expected input: peak {:.4} mV at {:.1} ms; threshold weight {w:.4} pA",
        r.peak_depolarisation_mv, r.peak_time_ms
    );
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(2020);
    for seed_run in 0..5 {
        let train = packet.draw_steps(0.1, &mut rng).unwrap();
        let d =
            packet_response(&p, &packet, 1.0, 1.0, 0.1, PacketRealisation::Drawn(&train)).unwrap();
        let wd = min_firing_weight_pa(
            &p,
            &packet,
            1.0,
            0.1,
            PacketRealisation::Drawn(&train),
            1e-6,
        )
        .unwrap();
        assert!((wd * d.peak_depolarisation_mv - 15.0).abs() < 1e-4 * 15.0);
        eprintln!(
            "draw {seed_run}: peak {:.4} mV, threshold weight {wd:.4} pA",
            d.peak_depolarisation_mv
        );
    }
}
