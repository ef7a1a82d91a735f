//! The time loop: NEST's `iaf_psc_alpha::update` over structure-of-arrays state, with min-delay blocks.
//!
//! Neurons are split into contiguous partitions, each owning its state and its ring buffers. A spike
//! emitted in step n reaches its targets no earlier than step n + D_min, so the partitions can run D_min
//! steps independently (NEST's min-delay slice) and only then exchange spikes. At the start of each
//! block every partition delivers the previous block's spikes — ordered by (step, source), then CSR
//! order — into its own buffers; external input rows are added when their step is read. The order of the
//! floating-point additions into any buffer cell is therefore the same for every partition count, and so
//! is every state variable: results are bit-identical for any number of threads.

use anyhow::{bail, ensure, Result};
use rayon::prelude::*;

use crate::sim::csr::prefetch_range;
use crate::simd::for_each_set_flag;

use super::network::{schedule_inputs, Channel, InputSpike, NestNetwork, ScheduledInput};
use super::params::IafPscAlphaParams;
use super::propagators::Propagators;

/// One run of a built network.
#[derive(Clone, Copy, Debug)]
pub struct RunSpec<'a> {
    pub params: IafPscAlphaParams,
    /// External spikes (spike_generator semantics, see [`InputSpike`]).
    pub inputs: &'a [InputSpike],
    /// Initial V_m per neuron in mV; `None` = E_L for all.
    pub v0_mv: Option<&'a [f64]>,
    /// Simulated time; must be a multiple of dt. Steps n = 0 .. t_ms/dt − 1 are run.
    pub t_ms: f64,
    /// Neurons whose V_m, I_syn_ex and I_syn_in are recorded after every step (NEST multimeter).
    pub record_neurons: &'a [u32],
}

/// A spike, stamped as NEST does: crossing in step n gives `step = n + 1`, `time_ms = (n + 1)·dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpikeRecord {
    pub step: i64,
    pub time_ms: f64,
    pub neuron: u32,
}

/// State after the step that ends at `time_ms = step·dt` (NEST multimeter convention).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateSample {
    pub step: i64,
    pub time_ms: f64,
    pub neuron: u32,
    pub v_mv: f64,
    pub i_syn_ex_pa: f64,
    pub i_syn_in_pa: f64,
}

#[derive(Clone, Debug, Default)]
pub struct NestOutput {
    /// Sorted by (time, neuron).
    pub spikes: Vec<SpikeRecord>,
    /// Sorted by (time, neuron).
    pub samples: Vec<StateSample>,
    pub n_steps: i64,
}

/// Simulates with one partition per rayon thread of the current pool (results do not depend on it).
pub fn simulate(net: &NestNetwork, run: &RunSpec) -> Result<NestOutput> {
    // The time loop runs on a pool thread: a caller outside the pool (the CLI's main thread) would
    // otherwise sleep and be woken once per min-delay block, hundreds of times per run.
    rayon::scope(|_| simulate_partitioned(net, run, rayon::current_num_threads()))
}

/// Simulates with `n_partitions` neuron partitions (clamped to 1..=n_neurons) processed in parallel on
/// the current rayon pool. Output is bit-identical for every `n_partitions` and thread count.
pub fn simulate_partitioned(
    net: &NestNetwork,
    run: &RunSpec,
    n_partitions: usize,
) -> Result<NestOutput> {
    let n = net.n_neurons;
    let grid = net.grid;
    run.params.validate()?;
    let n_steps = grid.steps_on_grid(run.t_ms, "t_ms")?;
    ensure!(n_steps >= 0, "t_ms must be >= 0, got {}", run.t_ms);
    if let Some(v0) = run.v0_mv {
        ensure!(
            v0.len() == n,
            "v0 has {} values, expected one per neuron ({n})",
            v0.len()
        );
        if let Some(i) = v0.iter().position(|v| !v.is_finite()) {
            bail!("v0 of neuron {i} must be finite, got {}", v0[i]);
        }
    }
    let mut record: Vec<u32> = run.record_neurons.to_vec();
    record.sort_unstable();
    record.dedup();
    if let Some(&bad) = record.iter().find(|&&id| id as usize >= n) {
        bail!("recorded neuron {bad} out of range (n_neurons = {n})");
    }
    let inputs = schedule_inputs(run.inputs, n, &grid, n_steps)?;
    let props = Propagators::new(&run.params, &grid);
    let ring_len = net.max_delay_steps as usize;
    ensure!(
        (ring_len as f64) * (n as f64) * 16.0 <= 8.0 * (1u64 << 30) as f64,
        "ring buffers for max delay {ring_len} steps × {n} neurons would exceed 8 GiB"
    );
    let block_len = if net.n_edges() == 0 {
        n_steps.max(1)
    } else {
        net.min_delay_steps as i64
    };

    let n_parts = n_partitions.clamp(1, n);
    let mut parts: Vec<Partition> = (0..n_parts)
        .map(|p| {
            let (lo, hi) = (p * n / n_parts, (p + 1) * n / n_parts);
            Partition::new(p, lo, hi, run, ring_len, &inputs, &record)
        })
        .collect();
    let ctx = StepContext::new(&run.params, &props, ring_len);
    // For each segment, where each partition's targets begin: splits[seg·(P+1) + p]. Segment targets
    // are sorted, so partition p's share is splits[.. + p] .. splits[.. + p + 1].
    let splits: Vec<u32> = if n_parts > 1 {
        let bounds: Vec<u32> = parts.iter().map(|p| p.lo).chain([n as u32]).collect();
        net.segments
            .iter()
            .flat_map(|seg| {
                let t = &net.targets[seg.start..seg.end];
                bounds
                    .iter()
                    .map(move |&b| t.partition_point(|&x| x < b) as u32)
            })
            .collect()
    } else {
        Vec::new()
    };
    let delivery = Delivery {
        net,
        splits: &splits,
        n_parts,
        ring_len,
    };

    let mut out = NestOutput {
        n_steps,
        ..Default::default()
    };
    let mut prev_block: Vec<(i64, u32)> = Vec::new();
    let mut from = 0;
    while from < n_steps {
        let to = (from + block_len).min(n_steps);
        let work = |part: &mut Partition| {
            part.deliver(&delivery, &prev_block);
            part.run_block(from, to, &ctx, net);
        };
        if n_parts == 1 {
            work(&mut parts[0]);
        } else {
            parts.par_iter_mut().for_each(work);
        }
        // (step, neuron) pairs are unique, so this order is unique whatever the partitioning.
        prev_block.clear();
        for part in &mut parts {
            prev_block.append(&mut part.block_spikes);
        }
        prev_block.sort_unstable();
        out.spikes
            .extend(prev_block.iter().map(|&(step, neuron)| SpikeRecord {
                step: step + 1,
                time_ms: grid.step_to_ms(step + 1),
                neuron,
            }));
        from = to;
    }
    for part in &mut parts {
        out.samples.append(&mut part.samples);
    }
    out.samples.sort_by_key(|s| (s.step, s.neuron));
    Ok(out)
}

/// Constants of the per-step update, shared by all partitions.
struct StepContext {
    props: Propagators,
    /// P30·(y0 + I_e) with y0 = 0 (no CurrentEvents here): the same bits NEST forms every step.
    i_e_drive_mv: f64,
    e_l_mv: f64,
    ring_len: usize,
}

impl StepContext {
    fn new(params: &IafPscAlphaParams, props: &Propagators, ring_len: usize) -> Self {
        let y0_pa = 0.0;
        StepContext {
            props: *props,
            i_e_drive_mv: props.p30 * (y0_pa + params.i_e_pa),
            e_l_mv: params.e_l_mv,
            ring_len,
        }
    }
}

/// State of neurons `lo..lo+n` (V relative to E_L, as in NEST) and their ring buffers
/// (`buf_*[slot·n + i]`, slot = step mod ring_len).
struct Partition {
    index: usize,
    lo: u32,
    n: usize,
    v_rel_mv: Vec<f64>,
    di_ex: Vec<f64>,
    i_ex_pa: Vec<f64>,
    di_in: Vec<f64>,
    i_in_pa: Vec<f64>,
    refractory_left: Vec<u32>,
    /// 1 where the neuron crossed threshold in the current step (kept out of the update loop so that
    /// loop has no data-dependent control flow).
    fired: Vec<u8>,
    buf_ex_pa: Vec<f64>,
    buf_in_pa: Vec<f64>,
    inputs: Vec<ScheduledInput>,
    next_input: usize,
    record_local: Vec<u32>,
    block_spikes: Vec<(i64, u32)>,
    samples: Vec<StateSample>,
}

impl Partition {
    fn new(
        index: usize,
        lo: usize,
        hi: usize,
        run: &RunSpec,
        ring_len: usize,
        inputs: &[ScheduledInput],
        record: &[u32],
    ) -> Self {
        let n = hi - lo;
        let e_l = run.params.e_l_mv;
        let v_rel_mv = match run.v0_mv {
            Some(v0) => v0[lo..hi].iter().map(|v| v - e_l).collect(),
            None => vec![0.0; n],
        };
        let in_range = |id: u32| (lo..hi).contains(&(id as usize));
        Partition {
            index,
            lo: lo as u32,
            n,
            v_rel_mv,
            di_ex: vec![0.0; n],
            i_ex_pa: vec![0.0; n],
            di_in: vec![0.0; n],
            i_in_pa: vec![0.0; n],
            refractory_left: vec![0; n],
            fired: vec![0; n],
            buf_ex_pa: vec![0.0; ring_len * n],
            buf_in_pa: vec![0.0; ring_len * n],
            inputs: inputs
                .iter()
                .filter(|x| in_range(x.neuron))
                .map(|x| ScheduledInput {
                    neuron: x.neuron - lo as u32,
                    ..*x
                })
                .collect(),
            next_input: 0,
            record_local: record
                .iter()
                .filter(|&&id| in_range(id))
                .map(|&id| id - lo as u32)
                .collect(),
            block_spikes: Vec::new(),
            samples: Vec::new(),
        }
    }

    /// Adds every spike of the previous block (sorted by step, then source) into the slot of
    /// step + delay of each target in this partition.
    fn deliver(&mut self, d: &Delivery, spikes: &[(i64, u32)]) {
        let (net, lo, n) = (d.net, self.lo, self.n);
        for (k, &(step, source)) in spikes.iter().enumerate() {
            // The targets (4 bytes per synapse, megabytes in all) are the loads that miss the
            // cache: ask for the next spike's while this one's are added.
            if let Some(&(_, next)) = spikes.get(k + 1) {
                for si in d.segments_of(next) {
                    prefetch_range(&net.targets[d.share(si, self.index)]);
                }
            }
            for si in d.segments_of(source) {
                let seg = &net.segments[si];
                let share = d.share(si, self.index);
                if share.is_empty() {
                    continue;
                }
                let slot = (step as usize + seg.delay_steps as usize) % d.ring_len;
                let buf = match seg.channel {
                    Channel::Ex => &mut self.buf_ex_pa,
                    Channel::In => &mut self.buf_in_pa,
                };
                let row = &mut buf[slot * n..(slot + 1) * n];
                let targets = &net.targets[share.clone()];
                match seg.uniform_weight_pa {
                    Some(w) => {
                        for &t in targets {
                            row[(t - lo) as usize] += w;
                        }
                    }
                    None => {
                        for (&t, &w) in targets.iter().zip(&net.weights_pa[share]) {
                            row[(t - lo) as usize] += w;
                        }
                    }
                }
            }
        }
    }

    fn run_block(&mut self, from: i64, to: i64, ctx: &StepContext, net: &NestNetwork) {
        for step in from..to {
            let slot = step as usize % ctx.ring_len;
            let row = slot * self.n..(slot + 1) * self.n;
            while let Some(x) = self.inputs.get(self.next_input).filter(|x| x.step == step) {
                let buf = match x.channel {
                    Channel::Ex => &mut self.buf_ex_pa,
                    Channel::In => &mut self.buf_in_pa,
                };
                buf[row.start + x.neuron as usize] += x.weight_pa;
                self.next_input += 1;
            }
            self.update_step(step, row, ctx);
            for &li in &self.record_local {
                let i = li as usize;
                self.samples.push(StateSample {
                    step: step + 1,
                    time_ms: net.grid.step_to_ms(step + 1),
                    neuron: self.lo + li,
                    v_mv: self.v_rel_mv[i] + ctx.e_l_mv,
                    i_syn_ex_pa: self.i_ex_pa[i],
                    i_syn_in_pa: self.i_in_pa[i],
                });
            }
        }
    }

    /// NEST `iaf_psc_alpha::update` for one step over the partition ([`update_neurons`]), then the
    /// step's spikes in neuron order.
    fn update_step(&mut self, step: i64, row: std::ops::Range<usize>, ctx: &StepContext) {
        let n = self.n;
        let state = NeuronState {
            v: &mut self.v_rel_mv[..n],
            di_ex: &mut self.di_ex[..n],
            i_ex: &mut self.i_ex_pa[..n],
            di_in: &mut self.di_in[..n],
            i_in: &mut self.i_in_pa[..n],
            refr: &mut self.refractory_left[..n],
            fired: &mut self.fired[..n],
            b_ex: &mut self.buf_ex_pa[row.clone()][..n],
            b_in: &mut self.buf_in_pa[row][..n],
        };
        update_neurons(state, ctx);
        let (lo, spikes) = (self.lo, &mut self.block_spikes);
        for_each_set_flag(&self.fired, |i| spikes.push((step, lo + i as u32)));
    }
}

/// One partition's neuron state and this step's ring-buffer rows, all of the same length.
struct NeuronState<'a> {
    v: &'a mut [f64],
    di_ex: &'a mut [f64],
    i_ex: &'a mut [f64],
    di_in: &'a mut [f64],
    i_in: &'a mut [f64],
    refr: &'a mut [u32],
    fired: &'a mut [u8],
    b_ex: &'a mut [f64],
    b_in: &'a mut [f64],
}

/// NEST `iaf_psc_alpha::update` for one step, term for term and in NEST's order. Written with
/// selects instead of branches (the candidate V is computed also while refractory and then
/// discarded), which changes no value but lets the compiler vectorise the loop.
#[inline(always)]
fn update_neurons_generic(s: NeuronState<'_>, ctx: &StepContext) {
    let p = &ctx.props;
    let (ex, inh) = (&p.ex, &p.inh);
    let (drive, v_min, theta, v_reset, refr_steps) = (
        ctx.i_e_drive_mv,
        p.v_min_rel_mv,
        p.theta_rel_mv,
        p.v_reset_rel_mv,
        p.refractory_steps,
    );
    let n = s.v.len();
    let (v, di_ex, i_ex, di_in, i_in) = (
        &mut s.v[..n],
        &mut s.di_ex[..n],
        &mut s.i_ex[..n],
        &mut s.di_in[..n],
        &mut s.i_in[..n],
    );
    let (refr, fired, b_ex, b_in) = (
        &mut s.refr[..n],
        &mut s.fired[..n],
        &mut s.b_ex[..n],
        &mut s.b_in[..n],
    );
    for i in 0..n {
        // 1. V from the currents at t_n, unless refractory (then only the counter runs down).
        let v_old = v[i];
        let y = drive
            + ex.p31 * di_ex[i]
            + ex.p32 * i_ex[i]
            + inh.p31 * di_in[i]
            + inh.p32 * i_in[i]
            + p.expm1_m * v_old
            + v_old;
        let y = if y < v_min { v_min } else { y };
        let r = refr[i];
        let v_new = if r == 0 { y } else { v_old };
        let r_new = if r == 0 { 0 } else { r - 1 };
        // 2./3. Currents, then this step's arrivals into dI.
        i_ex[i] = ex.p21 * di_ex[i] + ex.p22 * i_ex[i];
        di_ex[i] = di_ex[i] * ex.p11 + ex.psc_jump_per_pa * b_ex[i];
        i_in[i] = inh.p21 * di_in[i] + inh.p22 * i_in[i];
        di_in[i] = di_in[i] * inh.p11 + inh.psc_jump_per_pa * b_in[i];
        // 4. Threshold (>=), reset, refractory count.
        let fire = v_new >= theta;
        v[i] = if fire { v_reset } else { v_new };
        refr[i] = if fire { refr_steps } else { r_new };
        fired[i] = fire as u8;
        // 5. Clear the slot just consumed.
        b_ex[i] = 0.0;
        b_in[i] = 0.0;
    }
}

crate::simd::simd_variants! {
    /// [`update_neurons_generic`] for the widest instruction set this CPU has (the loop has no
    /// reduction, so every one gives the same bits; the cross-check against NEST runs on whichever
    /// this machine picks).
    fn update_neurons(s: NeuronState<'_>, ctx: &StepContext) = update_neurons_generic;
    portable update_neurons_portable, avx2 update_neurons_avx2, avx512 update_neurons_avx512 ["avx512f"]
}

/// What delivery needs besides the partition itself.
struct Delivery<'a> {
    net: &'a NestNetwork,
    splits: &'a [u32],
    n_parts: usize,
    ring_len: usize,
}

impl Delivery<'_> {
    /// Indices of `source`'s segments in `net.segments`.
    #[inline(always)]
    fn segments_of(&self, source: u32) -> std::ops::Range<usize> {
        let s = source as usize;
        self.net.seg_offsets[s]..self.net.seg_offsets[s + 1]
    }

    /// The edges of segment `si` whose targets lie in partition `part`.
    #[inline(always)]
    fn share(&self, si: usize, part: usize) -> std::ops::Range<usize> {
        let seg = &self.net.segments[si];
        if self.n_parts == 1 {
            seg.start..seg.end
        } else {
            let k = si * (self.n_parts + 1) + part;
            seg.start + self.splits[k] as usize..seg.start + self.splits[k + 1] as usize
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::nest::params::TimeGrid;

    /// Every instruction set the dispatcher may pick gives the portable loop's bits, including
    /// neurons that are refractory, clamped at V_min, at threshold and far from it.
    #[test]
    fn update_kernels_agree_bit_for_bit_on_every_instruction_set_this_cpu_has() {
        let params = IafPscAlphaParams {
            i_e_pa: 376.0,
            v_min_mv: Some(-80.0),
            ..IafPscAlphaParams::paper()
        };
        let grid = TimeGrid::new(0.1).unwrap();
        let ctx = StepContext::new(&params, &Propagators::new(&params, &grid), 1);
        let n = 1003; // not a multiple of any vector width
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let mut uniform = |lo: f64, hi: f64| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            lo + (hi - lo) * (x >> 11) as f64 / (1u64 << 53) as f64
        };
        type Arrays = (Vec<Vec<f64>>, Vec<u32>, Vec<u8>);
        let start: Arrays = (
            vec![
                (0..n).map(|_| uniform(-12.0, 16.0)).collect(), // V − E_L around θ = 15 mV
                (0..n).map(|_| uniform(-50.0, 50.0)).collect(),
                (0..n).map(|_| uniform(-200.0, 200.0)).collect(),
                (0..n).map(|_| uniform(-50.0, 50.0)).collect(),
                (0..n).map(|_| uniform(-200.0, 200.0)).collect(),
                (0..n).map(|_| uniform(-300.0, 300.0)).collect(),
                (0..n).map(|_| uniform(-300.0, 300.0)).collect(),
            ],
            (0..n)
                .map(|i| (i % 5) as u32 * (i % 3 == 0) as u32)
                .collect(),
            vec![0; n],
        );
        let run = |kernel: fn(NeuronState<'_>, &StepContext)| {
            let (mut f, mut refr, mut fired) = start.clone();
            for _ in 0..40 {
                let [v, di_ex, i_ex, di_in, i_in, b_ex, b_in] = &mut f[..] else {
                    unreachable!()
                };
                let state = NeuronState {
                    v,
                    di_ex,
                    i_ex,
                    di_in,
                    i_in,
                    refr: &mut refr,
                    fired: &mut fired,
                    b_ex,
                    b_in,
                };
                kernel(state, &ctx);
            }
            let bits: Vec<u64> = f.iter().flatten().map(|v| v.to_bits()).collect();
            (bits, refr, fired)
        };
        let portable = run(update_neurons_portable);
        assert!(portable.1.iter().any(|&r| r > 0), "no neuron refractory");
        assert_eq!(run(update_neurons), portable);
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked on the line above).
                assert_eq!(run(|s, c| unsafe { update_neurons_avx2(s, c) }), portable);
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU supports AVX-512F (checked on the line above).
                assert_eq!(run(|s, c| unsafe { update_neurons_avx512(s, c) }), portable);
            }
        }
    }
}
