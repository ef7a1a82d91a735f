//! Bit-accurate Loihi-1 LIF compartment step (`docs/loihi.md` §2), event-driven over a CSR.
//!
//! Per step k, in this order, for every compartment:
//! 1. `A` = sum of the weight mantissas of the synapses whose source (neuron or generator) spiked
//!    in step k−1;
//! 2. `u = trunc0(u·(4096−D_u)/4096) + A·2^(6+wexp)`, wrapped to 24-bit two's complement;
//! 3. `v = trunc0(v·(4096−D_v)/4096) + u + bias`, clamped to ±(2²³−1);
//! 4. if the refractory counter r > 0: v = 0 and no spike;
//! 5. spike iff `v > vth_mant·64` (strict); then v = 0, r = R;
//! 6. r = max(r−1, 0);
//! 7. this step's spikes enter step 1 of step k+1.

use anyhow::{bail, ensure, Result};
use rayon::prelude::*;
use std::sync::Arc;

use crate::simd::for_each_set_flag;

use super::csr::{
    all_below, bits_for, count_by_source, group_by_source, offsets_if_in_source_order,
    prefetch_range, sort_by_bits, source_pieces, split_by_pieces, RadixKey,
};

/// Decays are counted in 1/4096; a decay of 4096 clears the variable every step.
pub const DECAY_UNITY_4096: u16 = 4096;
/// u and v are 24-bit signed on the chip; v saturates at ±(2²³−1).
pub const V_LIMIT: i32 = (1 << 23) - 1;
/// Synaptic weight mantissa range: 8 bits plus sign mode (mixed mode reaches −256).
pub const WEIGHT_MANT_MIN: i16 = -256;
pub const WEIGHT_MANT_MAX: i16 = 255;
/// vThMant is a 17-bit unsigned register.
pub const VTH_MANT_MAX: i32 = (1 << 17) - 1;
/// biasMant is 13-bit signed, biasExp 3-bit unsigned.
pub const BIAS_MANT_MIN: i32 = -(1 << 12);
pub const BIAS_MANT_MAX: i32 = (1 << 12) - 1;
pub const BIAS_EXP_MAX: u8 = 7;
/// refractoryDelay is a 6-bit field; 1 (the NxSDK default) means no hold after a spike.
pub const REFRACTORY_DELAY_MIN: u8 = 1;
pub const REFRACTORY_DELAY_MAX: u8 = 63;
/// The weight exponent is 4-bit signed.
pub const WEIGHT_EXP_MIN: i8 = -8;
pub const WEIGHT_EXP_MAX: i8 = 7;
/// Weights and threshold are shifted 6 bits left ("MSB alignment") to line up with u and v.
const MSB_ALIGN_SHIFT: u32 = 6;

/// One compartment prototype in NxSDK units (decays are the *effective* D in 1/4096, i.e. NxSDK
/// `compartmentCurrentDecay` / `compartmentVoltageDecay`; lava's `du` register is D_u − 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CompartmentParams {
    pub decay_u_4096: u16,
    pub decay_v_4096: u16,
    pub vth_mant: i32,
    pub refractory_delay: u8,
    pub bias_mant: i32,
    pub bias_exp: u8,
    pub weight_exp: i8,
}

impl CompartmentParams {
    /// Table S1 / `ReadoutExperiment`: D_u 380, D_v 400, vThMant 1000, refractoryDelay 2.
    pub fn paper_aniso() -> Self {
        Self {
            decay_u_4096: 380,
            decay_v_4096: 400,
            vth_mant: 1000,
            refractory_delay: 2,
            bias_mant: 0,
            bias_exp: 0,
            weight_exp: 0,
        }
    }

    /// `ReadoutRandomExperiment`: D_u 4096, D_v 100, vThMant 50, refractoryDelay 2.
    pub fn paper_random() -> Self {
        Self {
            decay_u_4096: 4096,
            decay_v_4096: 100,
            vth_mant: 50,
            refractory_delay: 2,
            bias_mant: 0,
            bias_exp: 0,
            weight_exp: 0,
        }
    }

    /// Checks every field against its Loihi-1 register range.
    pub fn validate(&self) -> Result<()> {
        ensure!(
            self.decay_u_4096 <= DECAY_UNITY_4096,
            "decay_u_4096 = {} is outside 0..=4096 (effective current decay in 1/4096)",
            self.decay_u_4096
        );
        ensure!(
            self.decay_v_4096 <= DECAY_UNITY_4096,
            "decay_v_4096 = {} is outside 0..=4096 (effective voltage decay in 1/4096)",
            self.decay_v_4096
        );
        ensure!(
            (0..=VTH_MANT_MAX).contains(&self.vth_mant),
            "vth_mant = {} is outside 0..={VTH_MANT_MAX} (17-bit unsigned threshold mantissa)",
            self.vth_mant
        );
        ensure!(
            (REFRACTORY_DELAY_MIN..=REFRACTORY_DELAY_MAX).contains(&self.refractory_delay),
            "refractory_delay = {} is outside {REFRACTORY_DELAY_MIN}..={REFRACTORY_DELAY_MAX} (NxSDK refractoryDelay; 1 = no hold)",
            self.refractory_delay
        );
        ensure!(
            (BIAS_MANT_MIN..=BIAS_MANT_MAX).contains(&self.bias_mant),
            "bias_mant = {} is outside {BIAS_MANT_MIN}..={BIAS_MANT_MAX} (13-bit signed)",
            self.bias_mant
        );
        ensure!(
            self.bias_exp <= BIAS_EXP_MAX,
            "bias_exp = {} is outside 0..={BIAS_EXP_MAX}",
            self.bias_exp
        );
        ensure!(
            (WEIGHT_EXP_MIN..=WEIGHT_EXP_MAX).contains(&self.weight_exp),
            "weight_exp = {} is outside {WEIGHT_EXP_MIN}..={WEIGHT_EXP_MAX} (4-bit signed)",
            self.weight_exp
        );
        Ok(())
    }

    /// The threshold v is compared with: `vth_mant · 2^6`.
    pub fn threshold_eff(&self) -> i32 {
        self.vth_mant << MSB_ALIGN_SHIFT
    }

    /// The bias added to v every step: `bias_mant · 2^bias_exp` (not MSB-aligned).
    pub fn bias_eff(&self) -> i32 {
        self.bias_mant << self.bias_exp
    }
}

/// Which compartment prototype each neuron uses.
#[derive(Clone, Debug, PartialEq)]
pub struct NeuronParams {
    table: Vec<CompartmentParams>,
    /// `None`: every neuron uses `table[0]`.
    index: Option<Vec<u16>>,
}

impl NeuronParams {
    /// All neurons share one prototype (the paper's case).
    pub fn uniform(params: CompartmentParams) -> Self {
        Self {
            table: vec![params],
            index: None,
        }
    }

    /// One prototype per neuron (`each[i]` for neuron i); identical prototypes are shared.
    pub fn per_neuron(each: &[CompartmentParams]) -> Result<Self> {
        ensure!(!each.is_empty(), "per-neuron parameters: the list is empty");
        let mut table: Vec<CompartmentParams> = Vec::new();
        let mut lookup = std::collections::HashMap::new();
        let mut index = Vec::with_capacity(each.len());
        for p in each {
            let id = *lookup.entry(*p).or_insert_with(|| {
                table.push(*p);
                table.len() - 1
            });
            ensure!(
                id <= u16::MAX as usize,
                "per-neuron parameters: more than 65536 distinct prototypes"
            );
            index.push(id as u16);
        }
        Ok(Self::indexed_unchecked(table, index))
    }

    /// An explicit prototype table and the table index of every neuron.
    pub fn indexed(table: Vec<CompartmentParams>, index: Vec<u16>) -> Result<Self> {
        ensure!(
            !table.is_empty(),
            "indexed parameters: the prototype table is empty"
        );
        if let Some((neuron, &i)) = index
            .iter()
            .enumerate()
            .find(|(_, &i)| i as usize >= table.len())
        {
            bail!("indexed parameters: neuron {neuron} uses prototype {i}, but the table has {} entries", table.len());
        }
        Ok(Self::indexed_unchecked(table, index))
    }

    fn indexed_unchecked(table: Vec<CompartmentParams>, index: Vec<u16>) -> Self {
        if table.len() == 1 {
            Self { table, index: None }
        } else {
            Self {
                table,
                index: Some(index),
            }
        }
    }

    /// The prototype of `neuron`.
    pub fn of(&self, neuron: usize) -> &CompartmentParams {
        match &self.index {
            None => &self.table[0],
            Some(index) => &self.table[index[neuron] as usize],
        }
    }
}

/// Recurrent synapses in CSR form by source: the targets of one source are contiguous and sorted,
/// with their weight mantissas in a parallel `i16` array.
#[derive(Clone, Debug)]
pub struct SynapseStore {
    n_neurons: u32,
    row_start: Vec<usize>,
    targets: Vec<u32>,
    weights: Vec<i16>,
}

impl SynapseStore {
    /// Builds the CSR from `(source, target, weight_mantissa)` rows. Repeated (source, target)
    /// pairs add up, like parallel synapses on the chip.
    pub fn from_edges(n_neurons: u32, edges: &[(u32, u32, i16)]) -> Result<Self> {
        Self::build(n_neurons, edges.len(), |i| edges[i], false)
    }

    /// [`SynapseStore::from_edges`] on parallel columns (no intermediate row vector).
    pub fn from_columns(
        n_neurons: u32,
        source: &[u32],
        target: &[u32],
        weight_mantissa: &[i16],
    ) -> Result<Self> {
        ensure!(
            target.len() == source.len() && weight_mantissa.len() == source.len(),
            "synapse columns differ in length: source {}, target {}, weight {}",
            source.len(),
            target.len(),
            weight_mantissa.len()
        );
        // Column-wise checks (vectorised, in parallel); rows are examined one by one only when one
        // fails, for the error message.
        let below_n = |ids: &[u32]| all_below(ids, n_neurons as usize);
        let (lo, hi) = weight_mantissa
            .iter()
            .fold((0i16, 0i16), |(lo, hi), &w| (lo.min(w), hi.max(w)));
        let valid =
            below_n(source) && below_n(target) && lo >= WEIGHT_MANT_MIN && hi <= WEIGHT_MANT_MAX;
        Self::build(
            n_neurons,
            source.len(),
            |i| (source[i], target[i], weight_mantissa[i]),
            valid,
        )
    }

    /// Rows already by source with each row's targets increasing (no duplicates): checked, and
    /// stored as they are; what [`Self::from_edges`] would build from the same synapses (zero
    /// weights, which add nothing, are dropped as it drops them).
    pub fn from_sorted_rows(
        n_neurons: u32,
        mut row_start: Vec<usize>,
        mut targets: Vec<u32>,
        mut weights: Vec<i16>,
    ) -> Result<Self> {
        let n = n_neurons as usize;
        ensure!(
            row_start.len() == n + 1
                && row_start[0] == 0
                && row_start[n] == targets.len()
                && targets.len() == weights.len(),
            "internal: synapse rows do not cover {n} neurons"
        );
        for s in 0..n {
            let (a, b) = (row_start[s], row_start[s + 1]);
            ensure!(a <= b, "internal: synapse rows out of order at source {s}");
            let row = &targets[a..b];
            ensure!(
                row.windows(2).all(|p| p[0] < p[1]),
                "internal: the targets of source {s} are not unique and increasing"
            );
            if let Some(&t) = row.last() {
                ensure!(t < n_neurons, "synapse of source {s}: target {t} is not a neuron id (expected 0..{n_neurons})");
            }
        }
        // Any i16 weight: a row's entry may be merged synapses (repeated draws summed, a size
        // rule), as `from_edges` merges duplicates; their sum is exact either way, because a
        // compartment sums its input mantissas before it scales them.
        if weights.contains(&0) {
            let mut write = 0;
            let mut start = 0;
            for s in 0..n {
                let end = row_start[s + 1];
                for i in start..end {
                    if weights[i] != 0 {
                        targets[write] = targets[i];
                        weights[write] = weights[i];
                        write += 1;
                    }
                }
                start = end;
                row_start[s + 1] = write;
            }
            targets.truncate(write);
            weights.truncate(write);
        }
        Ok(Self {
            n_neurons,
            row_start,
            targets,
            weights,
        })
    }

    /// `valid`: the caller has checked every row.
    fn build<F: Fn(usize) -> (u32, u32, i16) + Sync>(
        n_neurons: u32,
        m: usize,
        edge: F,
        valid: bool,
    ) -> Result<Self> {
        Self::build_keyed(n_neurons, m, edge, valid, false)
    }

    /// `force_wide_keys` (tests): sort u64 keys even where u32 ones would do.
    fn build_keyed<F: Fn(usize) -> (u32, u32, i16) + Sync>(
        n_neurons: u32,
        m: usize,
        edge: F,
        valid: bool,
        force_wide_keys: bool,
    ) -> Result<Self> {
        const CHUNK: usize = 1 << 15;
        let n = n_neurons as usize;
        if !valid {
            // Row by row in parallel chunks; the error of the first bad row wins.
            let checks: Vec<Result<()>> = (0..m.div_ceil(CHUNK))
                .into_par_iter()
                .map(|c| {
                    for row in c * CHUNK..((c + 1) * CHUNK).min(m) {
                        let (source, target, weight) = edge(row);
                        ensure!(
                            source < n_neurons,
                            "synapse row {row}: source {source} is not a neuron id (expected 0..{n_neurons})"
                        );
                        ensure!(
                            target < n_neurons,
                            "synapse row {row}: target {target} is not a neuron id (expected 0..{n_neurons})"
                        );
                        ensure!(
                            (WEIGHT_MANT_MIN..=WEIGHT_MANT_MAX).contains(&weight),
                            "synapse row {row} ({source} -> {target}): weight mantissa {weight} is outside {WEIGHT_MANT_MIN}..={WEIGHT_MANT_MAX}"
                        );
                    }
                    Ok(())
                })
                .collect();
            checks.into_iter().collect::<Result<()>>()?;
        }
        let source = |row| edge(row).0;
        // Rows that come source by source need no grouping pass (see `merge_rows`).
        let (raw_start, in_order) = match offsets_if_in_source_order(n, m, &source) {
            Some(offsets) => (offsets, true),
            None => (count_by_source(n, m, &source, || (), |_, _, _| {}).0, false),
        };
        let target_bits = bits_for(u64::from(n_neurons.saturating_sub(1)));
        let (row_start, targets, weights) =
            if !force_wide_keys && target_bits + WEIGHT_KEY_BITS <= u32::BITS {
                merge_rows::<u32, _>(n, m, &raw_start, in_order, target_bits, &edge)
            } else {
                merge_rows::<u64, _>(n, m, &raw_start, in_order, target_bits, &edge)
            };
        Ok(Self {
            n_neurons,
            row_start,
            targets,
            weights,
        })
    }

    pub fn n_neurons(&self) -> u32 {
        self.n_neurons
    }

    /// Number of stored (merged, non-zero) synapses.
    pub fn n_synapses(&self) -> usize {
        self.targets.len()
    }

    /// Targets (ascending) and weight mantissas of `source`'s outgoing synapses.
    pub fn row(&self, source: u32) -> (&[u32], &[i16]) {
        let s = source as usize;
        let range = self.row_start[s]..self.row_start[s + 1];
        (&self.targets[range.clone()], &self.weights[range])
    }
}

/// Bits for a weight mantissa in a sort key (−256..=255 offset by 256).
const WEIGHT_KEY_BITS: u32 = 9;

/// A synapse packed as `target << 9 | (weight + 256)`: sorting a row's keys by target puts its
/// duplicates side by side (their order does not matter: the sum is exact). u32 when the target
/// fits.
trait SynapseKey: Copy + Ord + Send + Sync + Default {
    fn pack(target: u32, weight: i16) -> Self;
    fn target(self) -> u32;
    fn weight(self) -> i16;
}

macro_rules! synapse_key {
    ($t:ty) => {
        impl SynapseKey for $t {
            #[inline(always)]
            fn pack(target: u32, weight: i16) -> Self {
                ((target as $t) << WEIGHT_KEY_BITS) | (weight as i32 - WEIGHT_MANT_MIN as i32) as $t
            }
            #[inline(always)]
            fn target(self) -> u32 {
                (self >> WEIGHT_KEY_BITS) as u32
            }
            #[inline(always)]
            fn weight(self) -> i16 {
                (self & ((1 << WEIGHT_KEY_BITS) - 1)) as i16 + WEIGHT_MANT_MIN
            }
        }
    };
}
synapse_key!(u32);
synapse_key!(u64);

/// Grouping by source into keys, then each row sorted and merged (one entry per target with the
/// summed weight, zero sums dropped, a sum beyond i16 kept as several entries so the total stays
/// exact). Each worker's piece of rows is merged where its raw rows were (a merged row is never
/// longer), then the pieces are moved together. Rows `in_order` (by source) are row s's input rows
/// already: their keys are made row by row in a worker's scratch, with no grouped copy of all keys.
fn merge_rows<K: SynapseKey + RadixKey, F: Fn(usize) -> (u32, u32, i16) + Sync>(
    n: usize,
    m: usize,
    raw_start: &[usize],
    in_order: bool,
    target_bits: u32,
    edge: &F,
) -> (Vec<usize>, Vec<u32>, Vec<i16>) {
    let pieces = source_pieces(raw_start);
    let key = |row: usize| {
        let (_, target, weight) = edge(row);
        K::pack(target, weight)
    };
    let mut raw = if in_order {
        Vec::new()
    } else {
        group_by_source(raw_start, &pieces, false, &|row| edge(row).0, &|row, _| {
            key(row)
        })
    };
    let mut targets = vec![0u32; m];
    let mut weights = vec![0i16; m];
    let work: Vec<_> = split_by_pieces(&mut raw, raw_start, &pieces, (!in_order) as usize)
        .into_iter()
        .zip(split_by_pieces(&mut targets, raw_start, &pieces, 1))
        .zip(split_by_pieces(&mut weights, raw_start, &pieces, 1))
        .zip(&pieces)
        .collect();
    let merged_len: Vec<Vec<usize>> = work
        .into_par_iter()
        .map(|(((keys, targets), weights), &(lo, hi))| {
            let base = raw_start[lo];
            let mut write = 0;
            let (mut scratch, mut row_keys) = (Vec::new(), Vec::new());
            (lo..hi)
                .map(|s| {
                    let rows = raw_start[s]..raw_start[s + 1];
                    let row: &mut [K] = if in_order {
                        row_keys.clear();
                        row_keys.extend(rows.map(key));
                        &mut row_keys
                    } else {
                        &mut keys[rows.start - base..rows.end - base]
                    };
                    sort_by_bits(row, &mut scratch, WEIGHT_KEY_BITS, target_bits);
                    let before = write;
                    let mut read = 0;
                    while read < row.len() {
                        let target = row[read].target();
                        let mut sum = 0i64;
                        while read < row.len() && row[read].target() == target {
                            sum += row[read].weight() as i64;
                            read += 1;
                        }
                        // A target's k keys (|weight| ≤ 256 each) give at most
                        // ⌈256·k / 32767⌉ ≤ k entries: the piece never overflows.
                        while sum != 0 {
                            let part = sum.clamp(i16::MIN as i64, i16::MAX as i64);
                            targets[write] = target;
                            weights[write] = part as i16;
                            write += 1;
                            sum -= part;
                        }
                    }
                    write - before
                })
                .collect()
        })
        .collect();
    // Move each piece's merged rows down to their final place (never to the right).
    let mut row_start = Vec::with_capacity(n + 1);
    row_start.push(0);
    for (&(lo, _), lens) in pieces.iter().zip(&merged_len) {
        let (from, to) = (raw_start[lo], *row_start.last().unwrap_or(&0));
        let len: usize = lens.iter().sum();
        targets.copy_within(from..from + len, to);
        weights.copy_within(from..from + len, to);
        for l in lens {
            row_start.push(row_start.last().copied().unwrap_or(0) + l);
        }
    }
    // Sources after the last piece (none: the pieces cover every source).
    debug_assert_eq!(row_start.len(), n + 1);
    let total = row_start[n];
    targets.truncate(total);
    weights.truncate(total);
    (row_start, targets, weights)
}

/// Per-prototype constants of the step, precomputed once.
#[derive(Clone, Copy, Debug)]
struct StepConstants {
    keep_u_4096: i64,
    keep_v_4096: i64,
    threshold_eff: i32,
    bias_eff: i32,
    refractory_delay: u8,
    weight_exp: i8,
}

impl StepConstants {
    fn new(p: &CompartmentParams) -> Self {
        Self {
            keep_u_4096: (DECAY_UNITY_4096 - p.decay_u_4096) as i64,
            keep_v_4096: (DECAY_UNITY_4096 - p.decay_v_4096) as i64,
            threshold_eff: p.threshold_eff(),
            bias_eff: p.bias_eff(),
            refractory_delay: p.refractory_delay,
            weight_exp: p.weight_exp,
        }
    }
}

/// `sign(x)·floor(|x|·keep/4096)`: Rust's integer division truncates toward zero, which is the
/// chip's shift on the magnitude (lava: `sign(x) * (|x·keep| >> 12)`).
#[inline(always)]
fn decay_toward_zero(x: i32, keep_4096: i64) -> i32 {
    ((x as i64 * keep_4096) / DECAY_UNITY_4096 as i64) as i32
}

/// The u increment for an input sum A: lava applies the weight exponent to the summed mantissas
/// (arithmetic shift), carries the result as int16 (nengo-loihi: the same ±32768 range), then
/// MSB-aligns it by 6 bits.
#[inline(always)]
fn input_jump(input_sum: i32, weight_exp: i8) -> i32 {
    let scaled = if weight_exp >= 0 {
        input_sum.wrapping_shl(weight_exp as u32)
    } else {
        input_sum >> (-weight_exp) as u32
    };
    ((scaled as i16) as i32) << MSB_ALIGN_SHIFT
}

/// Sign-extends the low 24 bits: two's-complement wrap of u.
#[inline(always)]
fn wrap_24(x: i32) -> i32 {
    (x << 8) >> 8
}

/// Steps 2–6 for one compartment; returns whether it spiked.
#[inline(always)]
fn step_compartment(
    u: &mut i32,
    v: &mut i32,
    r: &mut u8,
    input_sum: i32,
    c: &StepConstants,
) -> bool {
    let u_new = wrap_24(
        decay_toward_zero(*u, c.keep_u_4096).wrapping_add(input_jump(input_sum, c.weight_exp)),
    );
    *u = u_new;
    // |decayed v| < 2^23, |u| <= 2^23, |bias| < 2^19: no i32 overflow before the clamp.
    let v_new =
        (decay_toward_zero(*v, c.keep_v_4096) + u_new + c.bias_eff).clamp(-V_LIMIT, V_LIMIT);
    // Branch-free selects: spikes are too irregular for the branch predictor.
    let held = *r > 0;
    let fired = !held & (v_new > c.threshold_eff);
    *v = if held | fired { 0 } else { v_new };
    // Not held means r == 0, so the saturating count-down (step 6) leaves it at 0.
    *r = if fired {
        c.refractory_delay - 1
    } else {
        r.saturating_sub(1)
    };
    fired
}

/// The immutable part of a simulation: synapses and validated neuron parameters.
#[derive(Clone, Debug)]
pub struct LoihiNetwork {
    synapses: SynapseStore,
    constants: Vec<StepConstants>,
    prototype_of: Option<Vec<u16>>,
    /// The same as contiguous runs `(start, end, prototype)` when there are few (a reservoir and
    /// its pool layer): each run steps with the vectorised uniform kernel.
    runs: Option<Vec<(usize, usize, u16)>>,
}

/// Most runs of one prototype for which stepping run by run beats the per-neuron loop.
const MAX_UNIFORM_RUNS: usize = 8;

/// The runs of equal prototypes of `index`, if there are at most [`MAX_UNIFORM_RUNS`].
fn prototype_runs(index: &[u16]) -> Option<Vec<(usize, usize, u16)>> {
    let mut runs: Vec<(usize, usize, u16)> = Vec::new();
    for (i, &p) in index.iter().enumerate() {
        match runs.last_mut() {
            Some(r) if r.2 == p => r.1 = i + 1,
            _ => {
                if runs.len() == MAX_UNIFORM_RUNS {
                    return None;
                }
                runs.push((i, i + 1, p));
            }
        }
    }
    Some(runs)
}

impl LoihiNetwork {
    /// Validates every prototype and that the parameter index covers every neuron.
    pub fn new(synapses: SynapseStore, params: &NeuronParams) -> Result<Self> {
        for (i, p) in params.table.iter().enumerate() {
            if let Err(e) = p.validate() {
                bail!("compartment prototype {i}: {e}");
            }
        }
        if let Some(index) = &params.index {
            ensure!(
                index.len() == synapses.n_neurons as usize,
                "per-neuron parameters cover {} neurons, the network has {}",
                index.len(),
                synapses.n_neurons
            );
        }
        let constants = params.table.iter().map(StepConstants::new).collect();
        Ok(Self {
            synapses,
            constants,
            runs: params.index.as_deref().and_then(prototype_runs),
            prototype_of: params.index.clone(),
        })
    }

    pub fn n_neurons(&self) -> u32 {
        self.synapses.n_neurons
    }

    pub fn synapses(&self) -> &SynapseStore {
        &self.synapses
    }
}

/// Mutable state of one simulation run over a shared [`LoihiNetwork`].
#[derive(Clone, Debug)]
pub struct LoihiSim {
    net: Arc<LoihiNetwork>,
    u: Vec<i32>,
    v: Vec<i32>,
    refractory: Vec<u8>,
    /// Input sum (mantissas) waiting to enter the next step.
    pending_input: Vec<i32>,
    /// Ids of this step's spikes in `spike_buf[..n_spikes]` (one slot per neuron, never reallocated).
    spike_buf: Vec<u32>,
    /// 1 where the compartment spiked in this step (uniform parameters: the update loop writes
    /// flags, which keeps it free of data-dependent stores and so vectorisable).
    fired: Vec<u8>,
    n_spikes: usize,
    steps_done: u64,
    synaptic_events: u64,
}

impl LoihiSim {
    /// A fresh run: u = v = r = 0, nothing pending.
    pub fn new(net: Arc<LoihiNetwork>) -> Self {
        let n = net.n_neurons() as usize;
        Self {
            net,
            u: vec![0; n],
            v: vec![0; n],
            refractory: vec![0; n],
            pending_input: vec![0; n],
            spike_buf: vec![0; n],
            fired: vec![0; n],
            n_spikes: 0,
            steps_done: 0,
            synaptic_events: 0,
        }
    }

    /// One time step. `external` holds the (neuron, weight mantissa) generator spikes fired in this
    /// step; like any spike they enter the input sum of the *next* step.
    pub fn step(&mut self, external: &[(u32, i32)]) -> Result<()> {
        self.check_external(external)?;
        self.step_unchecked(external);
        Ok(())
    }

    /// One step of a reset window: pending input is dropped, u = v = r = 0, no neuron can spike.
    /// Generator spikes fired in this step (`external`) still reach the next step.
    pub fn reset_step(&mut self, external: &[(u32, i32)]) -> Result<()> {
        self.check_external(external)?;
        self.reset_step_unchecked(external);
        Ok(())
    }

    /// u = v = r = 0 and pending input dropped (no step is counted).
    pub fn reset_state(&mut self) {
        self.u.fill(0);
        self.v.fill(0);
        self.refractory.fill(0);
        self.pending_input.fill(0);
        self.n_spikes = 0;
    }

    /// Neurons that spiked in the last step, ascending.
    pub fn spikes(&self) -> &[u32] {
        &self.spike_buf[..self.n_spikes]
    }

    /// u after the last step (24-bit signed values).
    pub fn u(&self) -> &[i32] {
        &self.u
    }

    /// v after the last step: 0 on a spike and during a refractory hold.
    pub fn v(&self) -> &[i32] {
        &self.v
    }

    /// Remaining refractory count after the last step.
    pub fn refractory(&self) -> &[u8] {
        &self.refractory
    }

    /// Input sum (mantissas) already queued for the next step.
    pub fn pending_input(&self) -> &[i32] {
        &self.pending_input
    }

    pub fn network(&self) -> &Arc<LoihiNetwork> {
        &self.net
    }

    /// Steps simulated so far (reset steps included).
    pub fn steps_done(&self) -> u64 {
        self.steps_done
    }

    /// Synapse activations delivered so far (one per stored synapse of each spiking neuron).
    pub fn synaptic_events(&self) -> u64 {
        self.synaptic_events
    }

    fn check_external(&self, external: &[(u32, i32)]) -> Result<()> {
        let n = self.net.n_neurons();
        for &(neuron, weight) in external {
            ensure!(
                neuron < n,
                "external spike for neuron {neuron}: not a neuron id (expected 0..{n})"
            );
            ensure!(
                (i16::MIN as i32..=i16::MAX as i32).contains(&weight),
                "external spike for neuron {neuron}: weight mantissa {weight} is outside the 16-bit input-sum range -32768..=32767"
            );
        }
        Ok(())
    }

    /// [`Self::step`] for input whose ids are known to be in range.
    pub(crate) fn step_unchecked(&mut self, external: &[(u32, i32)]) {
        let net = &*self.net;
        let buf = &mut self.spike_buf[..];
        let mut n_spikes = 0;
        match (&net.prototype_of, &net.runs) {
            (Some(_), Some(runs)) => {
                for &(start, end, p) in runs {
                    let state = UniformState {
                        u: &mut self.u[start..end],
                        v: &mut self.v[start..end],
                        refractory: &mut self.refractory[start..end],
                        pending: &mut self.pending_input[start..end],
                        fired: &mut self.fired[start..end],
                    };
                    step_uniform(state, &net.constants[p as usize]);
                }
                for_each_set_flag(&self.fired, |i| {
                    buf[n_spikes] = i as u32;
                    n_spikes += 1;
                });
            }
            (None, _) => {
                let state = UniformState {
                    u: &mut self.u,
                    v: &mut self.v,
                    refractory: &mut self.refractory,
                    pending: &mut self.pending_input,
                    fired: &mut self.fired,
                };
                step_uniform(state, &net.constants[0]);
                for_each_set_flag(&self.fired, |i| {
                    buf[n_spikes] = i as u32;
                    n_spikes += 1;
                });
            }
            (Some(index), None) => {
                let state = self
                    .u
                    .iter_mut()
                    .zip(self.v.iter_mut())
                    .zip(self.refractory.iter_mut())
                    .zip(self.pending_input.iter_mut());
                // Every id is written, and the count advances only on a spike: no branch per
                // neuron.
                for (i, ((((u, v), r), a), &p)) in state.zip(index.iter()).enumerate() {
                    let fired =
                        step_compartment(u, v, r, std::mem::take(a), &net.constants[p as usize]);
                    buf[n_spikes] = i as u32;
                    n_spikes += fired as usize;
                }
            }
        }
        self.n_spikes = n_spikes;
        self.deliver(external);
    }

    pub(crate) fn reset_step_unchecked(&mut self, external: &[(u32, i32)]) {
        self.reset_state();
        self.deliver(external);
    }

    /// Queues this step's spikes (recurrent and external) for the next step.
    fn deliver(&mut self, external: &[(u32, i32)]) {
        let syn = &self.net.synapses;
        let pending = &mut self.pending_input[..];
        let mut events = 0u64;
        let spikes = &self.spike_buf[..self.n_spikes];
        for (k, &s) in spikes.iter().enumerate() {
            if let Some(&next) = spikes.get(k + 1) {
                let row = syn.row_start[next as usize]..syn.row_start[next as usize + 1];
                prefetch_range(&syn.targets[row.clone()]);
                prefetch_range(&syn.weights[row]);
            }
            let range = syn.row_start[s as usize]..syn.row_start[s as usize + 1];
            events += range.len() as u64;
            for (&t, &w) in syn.targets[range.clone()].iter().zip(&syn.weights[range]) {
                debug_assert!((t as usize) < pending.len());
                // SAFETY: `SynapseStore::from_edges` rejects targets >= n_neurons, the store is
                // immutable afterwards, and `pending_input` has n_neurons entries for the whole
                // life of the simulator. This is the hot loop (~1e9 iterations per protocol).
                let slot = unsafe { pending.get_unchecked_mut(t as usize) };
                // Wrapping: the chip keeps the sum modulo 2^16 anyway (see `input_jump`).
                *slot = slot.wrapping_add(w as i32);
            }
        }
        for &(neuron, weight) in external {
            let slot = &mut pending[neuron as usize];
            *slot = slot.wrapping_add(weight);
        }
        self.synaptic_events += events;
        self.steps_done += 1;
    }
}

/// The state arrays of a network whose compartments share one parameter set.
struct UniformState<'a> {
    u: &'a mut [i32],
    v: &'a mut [i32],
    refractory: &'a mut [u8],
    pending: &'a mut [i32],
    fired: &'a mut [u8],
}

/// Steps 2–6 for every compartment (flags in `fired`; the pending input is consumed).
#[inline(always)]
fn step_uniform_generic(s: UniformState<'_>, c: &StepConstants) {
    let n = s.u.len();
    let (u, v, r, a, fired) = (
        &mut s.u[..n],
        &mut s.v[..n],
        &mut s.refractory[..n],
        &mut s.pending[..n],
        &mut s.fired[..n],
    );
    for i in 0..n {
        fired[i] = step_compartment(
            &mut u[i],
            &mut v[i],
            &mut r[i],
            std::mem::take(&mut a[i]),
            c,
        ) as u8;
    }
}

crate::simd::simd_variants! {
    /// [`step_uniform_generic`] for the widest instruction set this CPU has (integers: every
    /// instruction set gives the same values).
    fn step_uniform(s: UniformState<'_>, c: &StepConstants) = step_uniform_generic;
    portable step_uniform_portable, avx2 step_uniform_avx2,
    avx512 step_uniform_avx512 ["avx512f", "avx512bw", "avx512dq", "avx512vl"]
}

/// Result of [`simulate`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SimulationOutput {
    /// (step, neuron), sorted by step then neuron.
    pub spikes: Vec<(u32, u32)>,
    /// (step, neuron, u, v) after every step, sorted by step then neuron, if requested.
    pub states: Option<Vec<(u32, u32, i32, i32)>>,
}

/// Runs `steps` steps from rest. `external` rows are `(step, neuron, weight_mantissa)` generator
/// spikes fired at `step` (entering the input sum at step + 1); rows for one (step, neuron) add.
pub fn simulate(
    n_neurons: u32,
    synapses: &[(u32, u32, i16)],
    params: &NeuronParams,
    external: &[(u32, u32, i32)],
    steps: u32,
    record_state: bool,
) -> Result<SimulationOutput> {
    let store = SynapseStore::from_edges(n_neurons, synapses)?;
    simulate_store(store, params, external, steps, record_state)
}

/// [`simulate`] on synapses already in CSR form.
pub fn simulate_store(
    store: SynapseStore,
    params: &NeuronParams,
    external: &[(u32, u32, i32)],
    steps: u32,
    record_state: bool,
) -> Result<SimulationOutput> {
    let n_neurons = store.n_neurons();
    let mut sim = LoihiSim::new(Arc::new(LoihiNetwork::new(store, params)?));
    for (row, &(step, neuron, weight)) in external.iter().enumerate() {
        ensure!(
            step < steps,
            "input row {row}: step {step} is outside the run (0..{steps})"
        );
        ensure!(
            neuron < n_neurons,
            "input row {row}: neuron {neuron} is not a neuron id (expected 0..{n_neurons})"
        );
        ensure!(
            (i16::MIN as i32..=i16::MAX as i32).contains(&weight),
            "input row {row}: weight mantissa {weight} is outside the 16-bit input-sum range -32768..=32767"
        );
    }
    let mut by_step: Vec<(u32, u32, i32)> = external.to_vec();
    by_step.sort_by_key(|&(step, _, _)| step);
    let mut external_now: Vec<(u32, i32)> = Vec::new();
    let mut next_row = 0;
    let mut spikes = Vec::new();
    let mut states = record_state.then(|| Vec::with_capacity(steps as usize * n_neurons as usize));
    for step in 0..steps {
        external_now.clear();
        while next_row < by_step.len() && by_step[next_row].0 == step {
            external_now.push((by_step[next_row].1, by_step[next_row].2));
            next_row += 1;
        }
        sim.step_unchecked(&external_now);
        spikes.extend(sim.spikes().iter().map(|&n| (step, n)));
        if let Some(states) = states.as_mut() {
            states.extend(
                sim.u()
                    .iter()
                    .zip(sim.v())
                    .enumerate()
                    .map(|(n, (&u, &v))| (step, n as u32, u, v)),
            );
        }
    }
    Ok(SimulationOutput { spikes, states })
}

#[cfg(test)]
#[path = "loihi_tests.rs"]
mod tests;
