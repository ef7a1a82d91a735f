//! The trial protocol of `docs/model.md` §4 (PeleNet `ReadoutExperiment`).
//!
//! Trial k occupies one block of `record_start_step + record_steps` (245) steps, s = 0..244:
//!
//! | s | what happens |
//! |---|---|
//! | 0–29 | **Reset window.** The SNIP `snips/reset.c` runs on each chip's x86 in the EMBEDDED_MGMT phase. Its guard `do_reset` fires on NxSDK timesteps t with t mod 245 ∈ {1..30}, and on t = 1. It writes U = V = 0 into `cx_state` for the first 20 compartments of each of the 128 cores. At the last reset step it also writes the functional state IDLE into `cx_meta_state`, which clears refractoriness. The parameters `neuronsPerCore`, the interval 245 and the 30 steps reach the SNIP at start-up through channels `initreset0/1` (`reset_init.c`). **Effective behaviour, verified:** during these 30 steps no neuron spikes and u, v and r end at 0. |
//! | 30 | Input step: the 24 input neurons get A += 2550. The reservoir has been silent until now. |
//! | 30–34 | "input + relaxation". Not stored (`condenseData`). |
//! | 35–244 | The **210 recorded steps**: condensed trial data, `probes.py:53-66`. |
//!
//! Here a reset step drops pending input, sets u = v = r = 0 and emits no spike
//! ([`LoihiSim::reset_step`]). The patch generators fire in step `input_step − 1`, so that with
//! one-step delivery their `gens_per_neuron · input_weight_mant` (10 · 255 = 2550) enters A at
//! `input_step`. Trial k omits the k-th combination (lexicographic, as `itertools.combinations`)
//! of `omitted_per_trial` patch neurons in row-major order: with one omission, patch neuron k.
//!
//! Because every block begins with a full reset, a trial does not depend on what ran before it on
//! the same simulator: trials run in parallel (rayon) and the output is identical for any thread
//! count.

use crate::sim::loihi::{
    CompartmentParams, LoihiNetwork, LoihiSim, NeuronParams, SynapseStore, WEIGHT_MANT_MAX,
    WEIGHT_MANT_MIN,
};
use crate::sim::pooling::{pool_edges, PoolParams};
use anyhow::{bail, ensure, Result};
use rayon::prelude::*;
use std::sync::Arc;

/// Timeline and input of the protocol; steps are block-relative (0 = first step of a trial).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProtocolParams {
    /// Number of trials (blocks).
    pub trials: u16,
    /// Steps 0..reset_steps of every block are reset steps.
    pub reset_steps: u32,
    /// Block step whose input sum contains the generator input.
    pub input_step: u32,
    /// First recorded block step; output step 0.
    pub record_start_step: u32,
    /// Recorded steps per trial; the block ends after the last one.
    pub record_steps: u32,
    /// Spike generators per patch neuron, all firing once per trial.
    pub gens_per_neuron: u32,
    /// Weight mantissa of each generator → patch-neuron synapse.
    pub input_weight_mant: i16,
    /// Top row of the square input patch on the E grid.
    pub patch_row: u32,
    /// Left column of the input patch.
    pub patch_col: u32,
    /// Side of the input patch, in E neurons.
    pub patch_size: u32,
    /// Patch neurons (or blocks) left without input in each trial.
    pub omitted_per_trial: u32,
    /// Side of the blocks a trial omits (1: single neurons). A scaled input (a size rule) makes
    /// each stated patch neuron a block of `omitted_block_side`² neurons, omitted together.
    pub omitted_block_side: u32,
}

impl ProtocolParams {
    /// `ReadoutExperiment` (anisotropic network): 25 trials of 245 steps, input at s = 30 into the
    /// 5×5 patch at rows 24–28 × cols 44–48, one neuron omitted per trial, s = 35..244 recorded.
    pub fn paper() -> Self {
        Self {
            trials: 25,
            reset_steps: 30,
            input_step: 30,
            record_start_step: 35,
            record_steps: 210,
            gens_per_neuron: 10,
            input_weight_mant: 255,
            patch_row: 24,
            patch_col: 44,
            patch_size: 5,
            omitted_per_trial: 1,
            omitted_block_side: 1,
        }
    }

    /// `ReadoutRandomExperiment`: the same protocol with the patch at rows 0–4 × cols 0–4.
    pub fn paper_random() -> Self {
        Self {
            patch_row: 0,
            patch_col: 0,
            ..Self::paper()
        }
    }

    /// Steps per trial block (245 for the paper).
    pub fn block_steps(&self) -> u32 {
        self.record_start_step + self.record_steps
    }

    /// Total generator input one patch neuron receives at `input_step` (2550 for the paper).
    pub fn input_per_neuron_mant(&self) -> i64 {
        self.gens_per_neuron as i64 * self.input_weight_mant as i64
    }

    /// Checks the timeline, input and patch against an E grid of side `grid_side`.
    pub fn validate(&self, grid_side: u32) -> Result<()> {
        ensure!(self.trials >= 1, "protocol: trials must be at least 1");
        ensure!(
            self.reset_steps >= 1,
            "protocol: reset_steps must be at least 1 (the reset is what makes trials independent)"
        );
        ensure!(
            self.input_step >= self.reset_steps,
            "protocol: input_step {} lies inside the reset window 0..{}, which would erase the input",
            self.input_step,
            self.reset_steps
        );
        ensure!(
            self.record_steps >= 1,
            "protocol: record_steps must be at least 1"
        );
        ensure!(
            (self.record_start_step as u64 + self.record_steps as u64) <= u32::MAX as u64,
            "protocol: record_start_step + record_steps overflows u32"
        );
        ensure!(
            self.input_step < self.block_steps(),
            "protocol: input_step {} is after the end of the block ({} steps)",
            self.input_step,
            self.block_steps()
        );
        ensure!(
            (WEIGHT_MANT_MIN..=WEIGHT_MANT_MAX).contains(&self.input_weight_mant),
            "protocol: input_weight_mant {} is outside {WEIGHT_MANT_MIN}..={WEIGHT_MANT_MAX}",
            self.input_weight_mant
        );
        ensure!(
            (i16::MIN as i64..=i16::MAX as i64).contains(&self.input_per_neuron_mant()),
            "protocol: gens_per_neuron · input_weight_mant = {} exceeds the 16-bit input sum of a compartment",
            self.input_per_neuron_mant()
        );
        ensure!(
            self.patch_size >= 1,
            "protocol: patch_size must be at least 1"
        );
        ensure!(
            self.patch_row as u64 + self.patch_size as u64 <= grid_side as u64
                && self.patch_col as u64 + self.patch_size as u64 <= grid_side as u64,
            "protocol: the {0}×{0} patch at row {1}, col {2} does not fit in the {3}×{3} E grid",
            self.patch_size,
            self.patch_row,
            self.patch_col,
            grid_side
        );
        Ok(())
    }
}

/// E ids of the input patch, row-major (PeleNet's order).
pub fn patch_neurons(protocol: &ProtocolParams, grid_side: u32) -> Result<Vec<u32>> {
    protocol.validate(grid_side)?;
    let rows = protocol.patch_row..protocol.patch_row + protocol.patch_size;
    Ok(rows
        .flat_map(|r| {
            (protocol.patch_col..protocol.patch_col + protocol.patch_size)
                .map(move |c| grid_side * r + c)
        })
        .collect())
}

/// For every trial, the E ids that receive no input: trial k takes the k-th lexicographic
/// combination of `omitted_per_trial` patch positions.
pub fn omitted_neurons(protocol: &ProtocolParams, grid_side: u32) -> Result<Vec<Vec<u32>>> {
    let patch = patch_neurons(protocol, grid_side)?;
    let b = protocol.omitted_block_side as usize;
    let side = protocol.patch_size as usize;
    ensure!(
        b >= 1 && side.is_multiple_of(b),
        "protocol: omitted blocks of side {b} do not tile the {side} × {side} patch"
    );
    // Position i of the (side / b)² blocks, row-major, is the b × b block at block row i / (side
    // / b), block column i % (side / b): with b = 1, patch neuron i.
    let per_row = side / b;
    let block_of = |i: usize| -> Vec<u32> {
        let (r0, c0) = ((i / per_row) * b, (i % per_row) * b);
        (r0..r0 + b)
            .flat_map(|r| (c0..c0 + b).map(move |c| (r, c)))
            .map(|(r, c)| patch[r * side + c])
            .collect()
    };
    let (n, m) = (per_row * per_row, protocol.omitted_per_trial as usize);
    ensure!(
        m <= n,
        "protocol: omitted_per_trial {m} exceeds the {n} patch positions"
    );
    let mut combination: Vec<usize> = (0..m).collect();
    let mut trials = Vec::with_capacity(protocol.trials as usize);
    for k in 0..protocol.trials as usize {
        if k > 0 {
            // Advance to the next combination: bump the rightmost position that can still move.
            let Some(i) = (0..m).rev().find(|&i| combination[i] < n - m + i) else {
                bail!("protocol: {} trials requested, but there are only {k} ways to omit {m} of {n} patch neurons", protocol.trials);
            };
            combination[i] += 1;
            for j in i + 1..m {
                combination[j] = combination[j - 1] + 1;
            }
        }
        trials.push(combination.iter().flat_map(|&i| block_of(i)).collect());
    }
    Ok(trials)
}

/// A reservoir: E ids 0..n_exc form the square E grid (row-major); ids n_exc..n_neurons are the
/// other (inhibitory) neurons.
#[derive(Clone, Copy, Debug)]
pub struct Reservoir<'a> {
    pub edges: Edges<'a>,
    pub n_neurons: u32,
    pub n_exc: u32,
    /// The weight exponent of the non-E neurons when a size rule gives them one of their own
    /// (their inputs' mantissas need a finer unit than the E neurons', whose input patch bounds
    /// theirs); `None`: the neuron's.
    pub inh_weight_exp: Option<i8>,
}

/// A reservoir's synapses: a list of triples (small networks, tests), or rows by source already
/// unique and sorted by target (a generated network: no copy and no sorting pass).
#[derive(Clone, Copy, Debug)]
pub enum Edges<'a> {
    /// `(source, target, weight_mantissa)`, any order.
    Triples(&'a [(u32, u32, i16)]),
    /// Source s has the synapses `offsets[s]..offsets[s + 1]`, targets increasing.
    Rows {
        offsets: &'a [u64],
        targets: &'a [u32],
        weights: &'a [i16],
    },
}

/// The reservoir's rows with each E source's pool synapses appended (pool ids are above every
/// reservoir id, so rows stay sorted), as one store: one copy, no sorting pass.
fn merged_rows(
    n_total: u32,
    offsets: &[u64],
    targets: &[u32],
    weights: &[i16],
    mut pool: Vec<(u32, u32, i16)>,
) -> Result<SynapseStore> {
    let n_res = offsets.len().saturating_sub(1);
    ensure!(
        n_res <= n_total as usize && offsets.last().copied() == Some(targets.len() as u64),
        "internal: reservoir rows do not match their synapses"
    );
    pool.sort_unstable();
    let mut row_start = Vec::with_capacity(n_total as usize + 1);
    let mut t = Vec::with_capacity(targets.len() + pool.len());
    let mut w = Vec::with_capacity(targets.len() + pool.len());
    let mut next = pool.iter().peekable();
    row_start.push(0usize);
    for s in 0..n_total as usize {
        if s < n_res {
            let r = offsets[s] as usize..offsets[s + 1] as usize;
            t.extend_from_slice(&targets[r.clone()]);
            w.extend_from_slice(&weights[r]);
        }
        while let Some(&&(src, tgt, wt)) = next.peek() {
            if src as usize != s {
                break;
            }
            t.push(tgt);
            w.push(wt);
            next.next();
        }
        row_start.push(t.len());
    }
    ensure!(
        next.peek().is_none(),
        "internal: a pool synapse has a source beyond the neurons"
    );
    SynapseStore::from_sorted_rows(n_total, row_start, t, w)
}

/// Population rates of one trial, per recorded step.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialRates {
    /// E spikes in the step / n_exc.
    pub exc: Vec<f64>,
    /// Pool spikes in the step / number of pool neurons (empty without a pool).
    pub pool: Vec<f64>,
}

/// Everything recorded over the protocol.
#[derive(Clone, Debug, PartialEq)]
pub struct ProtocolOutput {
    /// (trial, recorded step 0..record_steps, E neuron), sorted.
    pub exc_spikes: Vec<(u16, u32, u32)>,
    /// (trial, recorded step, pool neuron 0..n_pool), sorted.
    pub pool_spikes: Vec<(u16, u32, u32)>,
    /// One entry per trial.
    pub rates: Vec<TrialRates>,
    /// Steps simulated over all trials (reset steps included).
    pub simulated_steps: u64,
    /// Synapse activations over all trials.
    pub synaptic_events: u64,
}

/// Runs the protocol on the reservoir plus (optionally) the pooling layer, all compartments with
/// `neuron` parameters. Trials run on the current rayon pool.
pub fn run_protocol(
    reservoir: &Reservoir,
    neuron: &CompartmentParams,
    pool: Option<&PoolParams>,
    protocol: &ProtocolParams,
) -> Result<ProtocolOutput> {
    let plan = TrialPlan::new(reservoir, neuron, pool, protocol)?;
    let trials: Vec<TrialRecord> = (0..protocol.trials as usize)
        .into_par_iter()
        .map_init(
            || LoihiSim::new(plan.net.clone()),
            |sim, k| plan.run_trial(sim, k, |_, _| {}),
        )
        .collect();
    let mut out = ProtocolOutput {
        exc_spikes: Vec::new(),
        pool_spikes: Vec::new(),
        rates: Vec::new(),
        simulated_steps: 0,
        synaptic_events: 0,
    };
    for (k, t) in trials.into_iter().enumerate() {
        out.exc_spikes
            .extend(t.exc.iter().map(|&(s, n)| (k as u16, s, n)));
        out.pool_spikes
            .extend(t.pool.iter().map(|&(s, n)| (k as u16, s, n)));
        out.rates.push(t.rates);
        out.simulated_steps += t.simulated_steps;
        out.synaptic_events += t.synaptic_events;
    }
    Ok(out)
}

/// The protocol bound to one network, for running single trials one at a time (the `timings`
/// stage measures the wall time of one trial without the network set-up).
pub struct PreparedProtocol {
    plan: TrialPlan,
    sim: LoihiSim,
}

impl PreparedProtocol {
    pub fn new(
        reservoir: &Reservoir,
        neuron: &CompartmentParams,
        pool: Option<&PoolParams>,
        protocol: &ProtocolParams,
    ) -> Result<Self> {
        let plan = TrialPlan::new(reservoir, neuron, pool, protocol)?;
        let sim = LoihiSim::new(plan.net.clone());
        Ok(PreparedProtocol { plan, sim })
    }

    /// Runs trial `k` (its full block, reset included); returns the number of E and pool spikes
    /// recorded in its window.
    pub fn run_trial(&mut self, k: usize) -> (usize, usize) {
        let t = self.plan.run_trial(&mut self.sim, k, |_, _| {});
        (t.exc.len(), t.pool.len())
    }
}

/// What one trial recorded; steps are recorded-window indices.
struct TrialRecord {
    exc: Vec<(u32, u32)>,
    pool: Vec<(u32, u32)>,
    rates: TrialRates,
    simulated_steps: u64,
    synaptic_events: u64,
}

/// The validated protocol bound to one network.
struct TrialPlan {
    net: Arc<LoihiNetwork>,
    protocol: ProtocolParams,
    n_exc: u32,
    /// Pool neuron p has simulator id `pool_base + p`.
    pool_base: u32,
    n_pool: u32,
    /// Generator input (neuron, mantissa) per trial.
    inputs: Vec<Vec<(u32, i32)>>,
}

impl TrialPlan {
    fn new(
        reservoir: &Reservoir,
        neuron: &CompartmentParams,
        pool: Option<&PoolParams>,
        protocol: &ProtocolParams,
    ) -> Result<Self> {
        let n_exc = reservoir.n_exc;
        ensure!(
            n_exc <= reservoir.n_neurons,
            "reservoir: n_exc {n_exc} exceeds n_neurons {}",
            reservoir.n_neurons
        );
        let side = n_exc.isqrt();
        ensure!(
            side >= 1 && side * side == n_exc,
            "reservoir: n_exc {n_exc} is not a square, so E ids 0..n_exc cannot form a square grid"
        );
        let (pool_syn, n_pool) = match pool {
            Some(p) => {
                ensure!(
                    p.grid_side == side,
                    "pool layer: grid side {} differs from the E grid side {side}",
                    p.grid_side
                );
                (pool_edges(p, reservoir.n_neurons)?, p.n_pool())
            }
            None => (Vec::new(), 0),
        };
        let n_total = reservoir
            .n_neurons
            .checked_add(n_pool)
            .ok_or_else(|| anyhow::anyhow!("reservoir + pool neurons overflow u32 ids"))?;
        let store = match reservoir.edges {
            Edges::Triples(edges) => {
                let mut all = edges.to_vec();
                all.extend(pool_syn);
                SynapseStore::from_edges(n_total, &all)?
            }
            Edges::Rows {
                offsets,
                targets,
                weights,
            } => merged_rows(n_total, offsets, targets, weights, pool_syn)?,
        };
        // Pool compartments with a weight exponent of their own (a size rule) are a second
        // prototype; the reservoir and the pool are contiguous runs, stepped by the uniform kernel.
        // So are I neurons with an exponent of their own.
        let with_exp = |e: i8| CompartmentParams {
            weight_exp: e,
            ..*neuron
        };
        let pool_exp = pool
            .and_then(|p| p.weight_exp)
            .filter(|&e| e != neuron.weight_exp);
        let inh_exp = reservoir.inh_weight_exp.filter(|&e| e != neuron.weight_exp);
        let params = if pool_exp.is_none() && inh_exp.is_none() {
            NeuronParams::uniform(*neuron)
        } else {
            let mut prototypes = vec![*neuron];
            let mut index = vec![0u16; n_total as usize];
            for (exp, range) in [
                (
                    inh_exp,
                    reservoir.n_exc as usize..reservoir.n_neurons as usize,
                ),
                (pool_exp, reservoir.n_neurons as usize..n_total as usize),
            ] {
                if let Some(e) = exp {
                    prototypes.push(with_exp(e));
                    index[range].fill(prototypes.len() as u16 - 1);
                }
            }
            NeuronParams::indexed(prototypes, index)?
        };
        let net = Arc::new(LoihiNetwork::new(store, &params)?);
        let patch = patch_neurons(protocol, side)?;
        let per_neuron = protocol.input_per_neuron_mant() as i32;
        let inputs = omitted_neurons(protocol, side)?
            .iter()
            .map(|omitted| {
                patch
                    .iter()
                    .filter(|n| !omitted.contains(n))
                    .map(|&n| (n, per_neuron))
                    .collect()
            })
            .collect();
        Ok(Self {
            net,
            protocol: *protocol,
            n_exc,
            pool_base: reservoir.n_neurons,
            n_pool,
            inputs,
        })
    }

    /// Runs block k on `sim`, whatever state it is in; `observe(s, sim)` sees the state after
    /// every block step s.
    fn run_trial(
        &self,
        sim: &mut LoihiSim,
        k: usize,
        mut observe: impl FnMut(u32, &LoihiSim),
    ) -> TrialRecord {
        let p = &self.protocol;
        let (steps_before, events_before) = (sim.steps_done(), sim.synaptic_events());
        let mut exc = Vec::new();
        let mut pool = Vec::new();
        let mut rates = TrialRates {
            exc: Vec::with_capacity(p.record_steps as usize),
            pool: Vec::new(),
        };
        if self.n_pool > 0 {
            rates.pool.reserve(p.record_steps as usize);
        }
        for s in 0..p.block_steps() {
            // Fired in s, integrated in s + 1 = input_step.
            let generators: &[(u32, i32)] = if s + 1 == p.input_step {
                &self.inputs[k]
            } else {
                &[]
            };
            if s < p.reset_steps {
                sim.reset_step_unchecked(generators);
            } else {
                sim.step_unchecked(generators);
            }
            observe(s, sim);
            if s >= p.record_start_step {
                let t = s - p.record_start_step;
                let spikes = sim.spikes();
                // Ids are ascending: E first, then the other reservoir neurons, then the pool.
                let n_e = spikes.partition_point(|&n| n < self.n_exc);
                let first_pool = spikes.partition_point(|&n| n < self.pool_base);
                exc.extend(spikes[..n_e].iter().map(|&n| (t, n)));
                pool.extend(
                    spikes[first_pool..]
                        .iter()
                        .map(|&n| (t, n - self.pool_base)),
                );
                rates.exc.push(n_e as f64 / self.n_exc as f64);
                if self.n_pool > 0 {
                    rates
                        .pool
                        .push((spikes.len() - first_pool) as f64 / self.n_pool as f64);
                }
            }
        }
        TrialRecord {
            exc,
            pool,
            rates,
            simulated_steps: sim.steps_done() - steps_before,
            synaptic_events: sim.synaptic_events() - events_before,
        }
    }
}

#[cfg(test)]
#[path = "protocol_tests.rs"]
mod tests;
