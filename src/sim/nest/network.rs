//! Network description (edges, external input rows), its validation, and the CSR used for delivery.

use anyhow::{ensure, Context, Result};
use rayon::prelude::*;

use crate::sim::csr::{
    all_below, all_finite, all_same_bits, bits_for, count_by_source, group_by_source,
    in_source_order, sort_by_bits, source_pieces, split_by_pieces, RadixKey,
};

use super::params::TimeGrid;

/// One static synapse. Duplicate (source, target) rows are multapses: each one delivers, so they add.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    pub source: u32,
    pub target: u32,
    /// Positive weights go to the excitatory channel (tau_syn_ex), all others to the inhibitory one,
    /// as NEST's `weight * multiplicity > 0 ? SYN_EX : SYN_IN`.
    pub weight_pa: f64,
    /// Must be a whole number ≥ 1 of dt steps.
    pub delay_ms: f64,
}

/// One external spike with NEST `spike_generator` semantics: a spike stamped `time_ms` over a
/// connection with `delay_ms` starts the alpha current at `time_ms + delay_ms`, i.e. it is added at the
/// end of step `time_ms/dt + delay_ms/dt − 1`. Rows for the same (neuron, time) add.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputSpike {
    pub time_ms: f64,
    pub neuron: u32,
    pub weight_pa: f64,
    pub delay_ms: f64,
}

/// Synapse channel of `iaf_psc_alpha`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Channel {
    Ex = 0,
    In = 1,
}

impl Channel {
    pub(crate) fn of_weight(weight_pa: f64) -> Channel {
        if weight_pa > 0.0 {
            Channel::Ex
        } else {
            Channel::In
        }
    }
}

/// A run of one source's edges that share delay and channel, targets ascending.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Segment {
    pub delay_steps: u32,
    pub channel: Channel,
    pub start: usize,
    pub end: usize,
    /// The common weight if all weights of the segment are bitwise equal (the usual case: one weight
    /// per source population), which lets delivery skip loading the weights.
    pub uniform_weight_pa: Option<f64>,
}

/// A validated network on a fixed dt grid, stored as CSR by source for spike delivery. Build once, then
/// simulate it with many inputs / initial conditions.
#[derive(Clone, Debug)]
pub struct NestNetwork {
    pub(crate) n_neurons: usize,
    pub(crate) grid: TimeGrid,
    /// `segments[seg_offsets[s]..seg_offsets[s+1]]` are source s's segments.
    pub(crate) seg_offsets: Vec<usize>,
    pub(crate) segments: Vec<Segment>,
    pub(crate) targets: Vec<u32>,
    /// Per-edge weights parallel to `targets`, read only for segments without a uniform weight;
    /// empty when every source has a single weight (then every segment is uniform).
    pub(crate) weights_pa: Vec<f64>,
    pub(crate) min_delay_steps: u32,
    pub(crate) max_delay_steps: u32,
}

/// Edges as parallel columns (the form `aniso simulate` reads from Parquet); row i is one [`Edge`].
#[derive(Clone, Copy, Debug)]
pub struct EdgeColumns<'a> {
    pub source: &'a [u32],
    pub target: &'a [u32],
    pub weight_pa: &'a [f64],
    pub delay_ms: &'a [f64],
}

/// Edges per parallel work item of the build.
const BUILD_CHUNK: usize = 1 << 15;

impl NestNetwork {
    /// Validates every edge (ids < n_neurons, finite weight, delay on the grid and ≥ one step) and builds
    /// the CSR. Within one source the edges are ordered by (delay, channel, target); ties keep the input
    /// order, so multapses keep their input order.
    pub fn build(n_neurons: usize, edges: &[Edge], dt_ms: f64) -> Result<Self> {
        build_csr(
            n_neurons,
            edges.len(),
            |i| edges[i],
            Known::default(),
            dt_ms,
        )
    }

    /// [`NestNetwork::build`] on edges given as columns (no intermediate `Vec<Edge>`).
    pub fn from_columns(n_neurons: usize, edges: EdgeColumns, dt_ms: f64) -> Result<Self> {
        let m = edges.source.len();
        ensure!(
            edges.target.len() == m && edges.weight_pa.len() == m && edges.delay_ms.len() == m,
            "edge columns differ in length: source {m}, target {}, weight_pA {}, delay_ms {}",
            edges.target.len(),
            edges.weight_pa.len(),
            edges.delay_ms.len()
        );
        // Column-wise checks (vectorised, in parallel); rows are examined one by one only when one
        // fails, for the error message.
        let known = Known {
            ids_and_weights_valid: all_below(edges.source, n_neurons)
                && all_below(edges.target, n_neurons)
                && all_finite(edges.weight_pa),
            uniform_delay: all_same_bits(edges.delay_ms),
        };
        build_csr(
            n_neurons,
            m,
            |i| Edge {
                source: edges.source[i],
                target: edges.target[i],
                weight_pa: edges.weight_pa[i],
                delay_ms: edges.delay_ms[i],
            },
            known,
            dt_ms,
        )
    }

    pub fn n_neurons(&self) -> usize {
        self.n_neurons
    }

    pub fn n_edges(&self) -> usize {
        self.targets.len()
    }

    pub fn dt_ms(&self) -> f64 {
        self.grid.dt_ms
    }

    #[cfg(test)]
    pub(crate) fn source_segments(&self, source: u32) -> &[Segment] {
        let s = source as usize;
        &self.segments[self.seg_offsets[s]..self.seg_offsets[s + 1]]
    }
}

/// What the caller has already established about all edges.
#[derive(Clone, Copy, Debug, Default)]
struct Known {
    /// Every source and target is below n_neurons and every weight is finite.
    ids_and_weights_valid: bool,
    /// Every delay has the bits of row 0's.
    uniform_delay: bool,
}

/// Delay of every edge in steps.
enum Delays {
    Uniform(u32),
    PerEdge(Vec<u32>),
}

impl Delays {
    #[inline(always)]
    fn of(&self, row: usize) -> u32 {
        match self {
            Delays::Uniform(d) => *d,
            Delays::PerEdge(d) => d[row],
        }
    }
}

/// Checks one edge (ids and weight unless `known` says they are valid) and returns its delay in
/// steps. `memo` holds the last delay converted (bits, steps): edges usually share a few delays,
/// and the grid check is the costly part.
fn checked_delay_steps(
    row: usize,
    e: &Edge,
    n_neurons: usize,
    grid: &TimeGrid,
    known: Known,
    memo: &mut Option<(u64, u32)>,
) -> Result<u32> {
    if !known.ids_and_weights_valid {
        ensure!(
            (e.source as usize) < n_neurons && (e.target as usize) < n_neurons,
            "edge row {row}: source {} / target {} out of range (n_neurons = {n_neurons})",
            e.source,
            e.target
        );
        ensure!(
            e.weight_pa.is_finite(),
            "edge row {row}: weight_pA must be finite, got {}",
            e.weight_pa
        );
    }
    if let Some((bits, d)) = *memo {
        if bits == e.delay_ms.to_bits() {
            return Ok(d);
        }
    }
    let d = grid
        .steps_on_grid(e.delay_ms, "delay_ms")
        .with_context(|| format!("edge row {row}"))?;
    ensure!(
        d >= 1,
        "edge row {row}: delay {} ms is shorter than one step (dt = {} ms)",
        e.delay_ms,
        grid.dt_ms
    );
    ensure!(
        d <= 1_000_000,
        "edge row {row}: delay {} ms exceeds 10^6 steps",
        e.delay_ms
    );
    *memo = Some((e.delay_ms.to_bits(), d as u32));
    Ok(d as u32)
}

/// Bit widths of the per-source sort key (delay − min delay, channel, target, position of the edge
/// among its source's rows). The position makes every key unique, so an unstable sort of the keys
/// gives the stable order by (delay, channel, target).
#[derive(Clone, Copy, Debug)]
struct KeyLayout {
    pos_bits: u32,
    target_bits: u32,
    group_bits: u32,
}

/// A packed sort key: the narrowest of u32, u64, u128 the fields fit in (a narrower key sorts
/// faster and touches less memory).
trait CsrKey: Copy + Ord + Send + Sync + Default + RadixKey {
    const BITS: u32;
    fn pack(l: &KeyLayout, delay_rel: u32, channel: Channel, target: u32, pos: usize) -> Self;
    /// (delay − min delay) · 2 + channel, target, position.
    fn unpack(self, l: &KeyLayout) -> (u64, u32, usize);
}

macro_rules! packed_key {
    ($t:ty) => {
        impl CsrKey for $t {
            const BITS: u32 = <$t>::BITS;
            #[inline(always)]
            fn pack(
                l: &KeyLayout,
                delay_rel: u32,
                channel: Channel,
                target: u32,
                pos: usize,
            ) -> Self {
                let group = ((delay_rel as $t) << 1) | channel as $t;
                (((group << l.target_bits) | target as $t) << l.pos_bits) | pos as $t
            }
            #[inline(always)]
            fn unpack(self, l: &KeyLayout) -> (u64, u32, usize) {
                let low = |bits: u32, x: $t| x & (((1 as $t) << bits) - 1);
                let rest = self >> l.pos_bits;
                (
                    (rest >> l.target_bits) as u64,
                    low(l.target_bits, rest) as u32,
                    low(l.pos_bits, self) as usize,
                )
            }
        }
    };
}
packed_key!(u32);
packed_key!(u64);
packed_key!(u128);

fn build_csr<F: Fn(usize) -> Edge + Sync>(
    n_neurons: usize,
    m: usize,
    edge: F,
    known: Known,
    dt_ms: f64,
) -> Result<NestNetwork> {
    build_csr_keyed(n_neurons, m, edge, known, dt_ms, false)
}

/// `force_wide_keys` (tests): sort u128 keys even where u64 ones would do.
fn build_csr_keyed<F: Fn(usize) -> Edge + Sync>(
    n_neurons: usize,
    m: usize,
    edge: F,
    known: Known,
    dt_ms: f64,
    force_wide_keys: bool,
) -> Result<NestNetwork> {
    let grid = TimeGrid::new(dt_ms)?;
    ensure!(n_neurons >= 1, "the network needs at least one neuron");
    ensure!(
        n_neurons <= u32::MAX as usize,
        "at most 2^32 − 1 neurons, got {n_neurons}"
    );
    let (delays, min_delay, max_delay) = if m == 0 {
        (Delays::Uniform(1), 1, 1)
    } else if known.ids_and_weights_valid && known.uniform_delay {
        let d = checked_delay_steps(0, &edge(0), n_neurons, &grid, known, &mut None)?;
        (Delays::Uniform(d), d, d)
    } else {
        // Validation and delay conversion in parallel chunks; the error of the first bad row wins.
        let mut delay_steps = vec![0u32; m];
        let chunk_ranges: Vec<Result<(u32, u32)>> = delay_steps
            .par_chunks_mut(BUILD_CHUNK)
            .enumerate()
            .map(|(c, out)| {
                let mut memo = None;
                let (mut lo, mut hi) = (u32::MAX, 0);
                for (k, slot) in out.iter_mut().enumerate() {
                    let row = c * BUILD_CHUNK + k;
                    let d =
                        checked_delay_steps(row, &edge(row), n_neurons, &grid, known, &mut memo)?;
                    (lo, hi) = (lo.min(d), hi.max(d));
                    *slot = d;
                }
                Ok((lo, hi))
            })
            .collect();
        let (mut lo, mut hi) = (u32::MAX, 0);
        for r in chunk_ranges {
            let (a, b) = r?;
            (lo, hi) = (lo.min(a), hi.max(b));
        }
        (Delays::PerEdge(delay_steps), lo, hi)
    };
    // Edges per source and, in the same pass, whether each source's weights are all bitwise equal
    // (the usual case: one weight per source population). Then no per-edge weight is stored.
    const UNSEEN: u64 = u64::MAX; // a NaN: weights are finite here
    let (edge_offsets, chunk_weights) = count_by_source(
        n_neurons,
        m,
        &|row| edge(row).source,
        || (vec![UNSEEN; n_neurons], true),
        |(bits, same): &mut (Vec<u64>, bool), row, s| {
            let w = edge(row).weight_pa.to_bits();
            *same &= bits[s] == UNSEEN || bits[s] == w;
            bits[s] = w;
        },
    );
    let mut source_weight_bits = vec![UNSEEN; n_neurons];
    let mut weight_per_source = true;
    for (bits, same) in &chunk_weights {
        weight_per_source &= same;
        for (all, &b) in source_weight_bits.iter_mut().zip(bits) {
            weight_per_source &= *all == UNSEEN || b == UNSEEN || *all == b;
            if b != UNSEEN {
                *all = b;
            }
        }
    }
    drop(chunk_weights);
    let max_degree = (0..n_neurons)
        .map(|s| edge_offsets[s + 1] - edge_offsets[s])
        .max()
        .unwrap_or(0);
    let layout = KeyLayout {
        pos_bits: bits_for(max_degree as u64),
        target_bits: bits_for(n_neurons as u64 - 1),
        group_bits: bits_for((max_delay - min_delay) as u64) + 1,
    };
    let csr = Csr {
        n_neurons,
        edge_offsets: &edge_offsets,
        pieces: source_pieces(&edge_offsets),
        in_order: in_source_order(m, &|row| edge(row).source),
        delays: &delays,
        min_delay,
        layout,
        source_weight: weight_per_source.then(|| {
            source_weight_bits
                .iter()
                .map(|&b| f64::from_bits(b))
                .collect()
        }),
    };
    let bits = layout.pos_bits + layout.target_bits + layout.group_bits;
    let (seg_offsets, segments, targets, weights_pa) = if force_wide_keys {
        csr.sorted::<u128, _>(&edge)
    } else if bits <= u32::BITS {
        csr.sorted::<u32, _>(&edge)
    } else if bits <= u64::BITS {
        csr.sorted::<u64, _>(&edge)
    } else {
        csr.sorted::<u128, _>(&edge)
    };
    Ok(NestNetwork {
        n_neurons,
        grid,
        seg_offsets,
        segments,
        targets,
        weights_pa,
        min_delay_steps: min_delay,
        max_delay_steps: max_delay,
    })
}

/// What the sort of the edges by (source, delay, channel, target, input order) needs.
struct Csr<'a> {
    n_neurons: usize,
    /// Edge range of every source after the counting sort.
    edge_offsets: &'a [usize],
    /// Source ranges, one per worker.
    pieces: Vec<(usize, usize)>,
    /// The rows already come in source order (grouping is then a copy).
    in_order: bool,
    delays: &'a Delays,
    min_delay: u32,
    layout: KeyLayout,
    /// The weight of each source's edges, if every source's weights are bitwise equal.
    source_weight: Option<Vec<f64>>,
}

type CsrParts = (Vec<usize>, Vec<Segment>, Vec<u32>, Vec<f64>);

/// One parallel work item: sources lo..hi and their slices of the keys, targets and weights.
struct SortPiece<'a, K> {
    lo: usize,
    hi: usize,
    keys: &'a mut [K],
    targets: &'a mut [u32],
    weights: &'a mut [f64],
}

impl Csr<'_> {
    fn sorted<K: CsrKey, F: Fn(usize) -> Edge + Sync>(&self, edge: &F) -> CsrParts {
        debug_assert!(
            self.layout.pos_bits + self.layout.target_bits + self.layout.group_bits <= K::BITS
        );
        let (off, l, pieces) = (self.edge_offsets, &self.layout, &self.pieces[..]);
        let m = off[self.n_neurons];
        let source = |row| edge(row).source;
        // Grouped by source in input order; the key carries the edge's position among its
        // source's rows, `by_source` its weight (only needed without a weight per source).
        let mut keys = group_by_source(off, pieces, self.in_order, &source, &|row, pos| {
            let e = edge(row);
            K::pack(
                l,
                self.delays.of(row) - self.min_delay,
                Channel::of_weight(e.weight_pa),
                e.target,
                pos,
            )
        });
        let per_edge_weights = self.source_weight.is_none();
        let by_source = if per_edge_weights {
            group_by_source(off, pieces, self.in_order, &source, &|row, _| {
                edge(row).weight_pa
            })
        } else {
            Vec::new()
        };
        let mut targets = vec![0u32; m];
        // Without a weight per source, `weights_pa` is the per-edge weight in CSR order; with one,
        // every segment is uniform and delivery never reads it, so it stays empty.
        let mut weights_pa = vec![0.0f64; if per_edge_weights { m } else { 0 }];
        let work: Vec<SortPiece<K>> = split_by_pieces(&mut keys, off, pieces, 1)
            .into_iter()
            .zip(split_by_pieces(&mut targets, off, pieces, 1))
            .zip(split_by_pieces(
                &mut weights_pa,
                off,
                pieces,
                per_edge_weights as usize,
            ))
            .zip(pieces)
            .map(|(((keys, targets), weights), &(lo, hi))| SortPiece {
                lo,
                hi,
                keys,
                targets,
                weights,
            })
            .collect();
        let per_piece: Vec<(Vec<usize>, Vec<Segment>)> = work
            .into_par_iter()
            .map(|piece| self.sort_piece(piece, &by_source))
            .collect();
        let mut seg_offsets = Vec::with_capacity(self.n_neurons + 1);
        seg_offsets.push(0);
        let mut segments = Vec::new();
        for (counts, segs) in per_piece {
            for c in counts {
                seg_offsets.push(seg_offsets.last().copied().unwrap_or(0) + c);
            }
            segments.extend(segs);
        }
        (seg_offsets, segments, targets, weights_pa)
    }

    /// Sorts the keys of sources lo..hi, writes their targets (and weights), and returns the
    /// number of segments per source and the segments.
    fn sort_piece<K: CsrKey>(
        &self,
        p: SortPiece<'_, K>,
        by_source: &[f64],
    ) -> (Vec<usize>, Vec<Segment>) {
        let (off, l) = (self.edge_offsets, &self.layout);
        let base = off[p.lo];
        let mut scratch = Vec::new();
        let mut counts = Vec::with_capacity(p.hi - p.lo);
        let mut segments = Vec::new();
        for s in p.lo..p.hi {
            let (a, b) = (off[s] - base, off[s + 1] - base);
            let keys = &mut p.keys[a..b];
            // Stable by (delay, channel, target): the position bits below keep input order.
            sort_by_bits(keys, &mut scratch, l.pos_bits, l.target_bits + l.group_bits);
            let n_before = segments.len();
            let mut last_group = None;
            for (j, key) in keys.iter().enumerate() {
                let (group, target, pos) = key.unpack(l);
                p.targets[a + j] = target;
                if !p.weights.is_empty() {
                    p.weights[a + j] = by_source[off[s] + pos];
                }
                if last_group != Some(group) {
                    last_group = Some(group);
                    segments.push(Segment {
                        delay_steps: (group >> 1) as u32 + self.min_delay,
                        channel: if group & 1 == 0 {
                            Channel::Ex
                        } else {
                            Channel::In
                        },
                        start: base + a + j,
                        end: 0,
                        uniform_weight_pa: None,
                    });
                }
            }
            // Segment ends and uniform weights, now that the weights are in place.
            let n_seg = segments.len() - n_before;
            for k in n_before..segments.len() {
                let end = if k + 1 < segments.len() {
                    segments[k + 1].start
                } else {
                    off[s + 1]
                };
                let seg = &mut segments[k];
                seg.end = end;
                seg.uniform_weight_pa = match &self.source_weight {
                    Some(w) => Some(w[s]),
                    None => {
                        let w = &p.weights[seg.start - base..end - base];
                        w.iter()
                            .all(|x| x.to_bits() == w[0].to_bits())
                            .then_some(w[0])
                    }
                };
            }
            counts.push(n_seg);
        }
        (counts, segments)
    }
}

/// An external input row after validation: added to `channel` of `neuron` in step `step`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ScheduledInput {
    pub step: i64,
    pub neuron: u32,
    pub channel: Channel,
    pub weight_pa: f64,
}

/// Validates input rows and converts them to the step in which they are added (spike_generator rule);
/// sorted by (step, neuron), stable, so rows that add keep their order. Rows landing at or after
/// `n_steps` can never act and are dropped.
pub(crate) fn schedule_inputs(
    inputs: &[InputSpike],
    n_neurons: usize,
    grid: &TimeGrid,
    n_steps: i64,
) -> Result<Vec<ScheduledInput>> {
    let mut out = Vec::with_capacity(inputs.len());
    for (row, x) in inputs.iter().enumerate() {
        ensure!(
            (x.neuron as usize) < n_neurons,
            "input row {row}: neuron {} out of range (n_neurons = {n_neurons})",
            x.neuron
        );
        ensure!(
            x.weight_pa.is_finite(),
            "input row {row}: weight_pA must be finite, got {}",
            x.weight_pa
        );
        let k = grid
            .steps_on_grid(x.time_ms, "time_ms")
            .with_context(|| format!("input row {row}"))?;
        // NEST's spike_generator refuses t = 0 ("spike time cannot be set to 0") and skips the past.
        ensure!(
            k >= 1,
            "input row {row}: time {} ms must be > 0 (spike_generator semantics)",
            x.time_ms
        );
        let d = grid
            .steps_on_grid(x.delay_ms, "delay_ms")
            .with_context(|| format!("input row {row}"))?;
        ensure!(
            d >= 1,
            "input row {row}: delay {} ms is shorter than one step (dt = {} ms)",
            x.delay_ms,
            grid.dt_ms
        );
        let step = k + d - 1;
        if step < n_steps {
            out.push(ScheduledInput {
                step,
                neuron: x.neuron,
                channel: Channel::of_weight(x.weight_pa),
                weight_pa: x.weight_pa,
            });
        }
    }
    out.sort_by_key(|s| (s.step, s.neuron));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(source: u32, target: u32, weight_pa: f64, delay_ms: f64) -> Edge {
        Edge {
            source,
            target,
            weight_pa,
            delay_ms,
        }
    }

    #[test]
    fn csr_groups_by_delay_and_channel_and_keeps_multapses() {
        let edges = [
            edge(1, 3, 40.0, 1.0),
            edge(1, 0, -160.0, 1.0),
            edge(1, 2, 40.0, 0.5),
            edge(1, 3, 40.0, 1.0),
        ];
        let net = NestNetwork::build(4, &edges, 0.1).unwrap();
        assert_eq!(net.n_edges(), 4);
        let segs = net.source_segments(1);
        let shape: Vec<_> = segs
            .iter()
            .map(|s| (s.delay_steps, s.channel, s.end - s.start))
            .collect();
        assert_eq!(
            shape,
            vec![
                (5, Channel::Ex, 1),
                (10, Channel::Ex, 2),
                (10, Channel::In, 1)
            ]
        );
        assert_eq!(&net.targets[segs[1].start..segs[1].end], &[3, 3]);
        assert_eq!(segs[1].uniform_weight_pa, Some(40.0));
        let mixed =
            NestNetwork::build(2, &[edge(0, 1, 40.0, 1.0), edge(0, 0, 41.0, 1.0)], 0.1).unwrap();
        assert_eq!(mixed.source_segments(0)[0].uniform_weight_pa, None);
        assert!(net.source_segments(0).is_empty());
        assert_eq!((net.min_delay_steps, net.max_delay_steps), (5, 10));
    }

    /// The CSR by the definition: a stable sort of each source's rows by (delay, channel, target).
    fn reference_csr(n: usize, edges: &[Edge]) -> (Vec<usize>, Vec<Segment>, Vec<u32>, Vec<f64>) {
        let grid = TimeGrid::new(0.1).unwrap();
        let d = |e: &Edge| grid.steps_on_grid(e.delay_ms, "d").unwrap() as u32;
        let key = |e: &Edge| (d(e), Channel::of_weight(e.weight_pa), e.target);
        let (mut seg_offsets, mut segments, mut targets, mut weights) =
            (vec![0], vec![], vec![], vec![]);
        for s in 0..n as u32 {
            let mut rows: Vec<&Edge> = edges.iter().filter(|e| e.source == s).collect();
            rows.sort_by_key(|e| key(e));
            let mut i = 0;
            while i < rows.len() {
                let mut j = i;
                while j < rows.len()
                    && key(rows[j]).0 == key(rows[i]).0
                    && key(rows[j]).1 == key(rows[i]).1
                {
                    j += 1;
                }
                let w0 = rows[i].weight_pa;
                segments.push(Segment {
                    delay_steps: key(rows[i]).0,
                    channel: key(rows[i]).1,
                    start: targets.len() + i,
                    end: targets.len() + j,
                    uniform_weight_pa: rows[i..j]
                        .iter()
                        .all(|e| e.weight_pa.to_bits() == w0.to_bits())
                        .then_some(w0),
                });
                i = j;
            }
            targets.extend(rows.iter().map(|e| e.target));
            weights.extend(rows.iter().map(|e| e.weight_pa));
            seg_offsets.push(segments.len());
        }
        (seg_offsets, segments, targets, weights)
    }

    /// Checks `build` (and `build_csr_keyed` with u128 keys) against [`reference_csr`].
    fn assert_csr_matches_reference(n: usize, edges: &[Edge]) {
        let (seg_offsets, segments, targets, weights) = reference_csr(n, edges);
        let bits = |w: &[f64]| w.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for wide in [false, true] {
            let net =
                build_csr_keyed(n, edges.len(), |i| edges[i], Known::default(), 0.1, wide).unwrap();
            assert_eq!(net.seg_offsets, seg_offsets, "wide keys: {wide}");
            assert_eq!(net.segments, segments, "wide keys: {wide}");
            assert_eq!(net.targets, targets, "wide keys: {wide}");
            if segments.iter().all(|s| s.uniform_weight_pa.is_some()) && net.weights_pa.is_empty() {
                continue; // one weight per source: no per-edge weights are kept
            }
            assert_eq!(bits(&net.weights_pa), bits(&weights), "wide keys: {wide}");
        }
        let cols = EdgeColumns {
            source: &edges.iter().map(|e| e.source).collect::<Vec<_>>(),
            target: &edges.iter().map(|e| e.target).collect::<Vec<_>>(),
            weight_pa: &edges.iter().map(|e| e.weight_pa).collect::<Vec<_>>(),
            delay_ms: &edges.iter().map(|e| e.delay_ms).collect::<Vec<_>>(),
        };
        let from_cols = NestNetwork::from_columns(n, cols, 0.1).unwrap();
        assert_eq!(from_cols.seg_offsets, seg_offsets);
        assert_eq!(from_cols.segments, segments);
        assert_eq!(from_cols.targets, targets);
        let short = EdgeColumns {
            delay_ms: &[1.0],
            ..cols
        };
        assert!(NestNetwork::from_columns(n, short, 0.1).is_err());
    }

    #[test]
    fn csr_equals_the_stable_sort_for_every_key_width() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
        let n = 300;
        // Enough edges for several parallel chunks; multapses with different weights, five delays,
        // both channels within one source, and sources without edges.
        let mixed: Vec<Edge> = (0..120_000)
            .map(|_| {
                edge(
                    rng.random_range(0..n as u32 - 20),
                    rng.random_range(0..40),
                    [40.0, -160.0, 12.5, -1.0][rng.random_range(0..4)],
                    [0.1, 0.2, 0.5, 1.0, 2.5][rng.random_range(0..5)],
                )
            })
            .collect();
        assert_csr_matches_reference(n, &mixed);
        let net = NestNetwork::build(n, &mixed, 0.1).unwrap();
        assert_eq!((net.min_delay_steps, net.max_delay_steps), (1, 25));
        // Delays up to 10^6 steps need 21 key bits for (delay, channel): u64 keys.
        let mut long = mixed.clone();
        for e in long.iter_mut().step_by(97) {
            e.delay_ms = 99_999.9;
        }
        assert_csr_matches_reference(n, &long);
        // One weight per source, one delay: the layout of the benchmark networks.
        let per_source: Vec<Edge> = mixed
            .iter()
            .map(|e| {
                edge(
                    e.source,
                    e.target,
                    if e.source % 3 == 0 { -160.0 } else { 40.0 },
                    1.0,
                )
            })
            .collect();
        assert_csr_matches_reference(n, &per_source);
        let net = NestNetwork::build(n, &per_source, 0.1).unwrap();
        assert!(net.weights_pa.is_empty());
        assert_eq!((net.min_delay_steps, net.max_delay_steps), (10, 10));
    }

    #[test]
    fn the_first_bad_row_is_reported() {
        let mut edges = vec![edge(0, 1, 1.0, 1.0); 200_000];
        edges[150_000].delay_ms = 0.05;
        edges[190_000].target = 9;
        let err = format!("{:#}", NestNetwork::build(4, &edges, 0.1).unwrap_err());
        assert!(
            err.contains("edge row 150000") && err.contains("not a multiple"),
            "{err}"
        );
        assert!(NestNetwork::build(4, &[], 0.1).unwrap().n_edges() == 0);
    }

    #[test]
    fn bad_edges_give_errors() {
        let cases = [
            (edge(0, 4, 1.0, 1.0), "out of range"),
            (edge(0, 1, f64::INFINITY, 1.0), "finite"),
            (edge(0, 1, 1.0, 0.05), "not a multiple"),
            (edge(0, 1, 1.0, 0.0), "shorter than one step"),
            (edge(0, 1, 1.0, f64::NAN), "finite"),
        ];
        for (e, msg) in cases {
            let err = format!("{:#}", NestNetwork::build(4, &[e], 0.1).unwrap_err());
            assert!(err.contains(msg), "{err}");
        }
    }

    #[test]
    fn inputs_follow_spike_generator_rule() {
        let grid = TimeGrid::new(0.1).unwrap();
        let rows = [
            InputSpike {
                time_ms: 10.0,
                neuron: 1,
                weight_pa: 1.0,
                delay_ms: 1.0,
            },
            InputSpike {
                time_ms: 0.1,
                neuron: 0,
                weight_pa: -2.0,
                delay_ms: 0.1,
            },
            InputSpike {
                time_ms: 499.9,
                neuron: 0,
                weight_pa: 1.0,
                delay_ms: 1.0,
            },
        ];
        let s = schedule_inputs(&rows, 2, &grid, 5000).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].step, s[0].neuron, s[0].channel), (1, 0, Channel::In));
        assert_eq!(
            (s[1].step, s[1].neuron, s[1].channel),
            (109, 1, Channel::Ex)
        );
        let bad = [
            InputSpike {
                time_ms: 0.0,
                neuron: 0,
                weight_pa: 1.0,
                delay_ms: 1.0,
            },
            InputSpike {
                time_ms: 1.05,
                neuron: 0,
                weight_pa: 1.0,
                delay_ms: 1.0,
            },
            InputSpike {
                time_ms: 1.0,
                neuron: 2,
                weight_pa: 1.0,
                delay_ms: 1.0,
            },
            InputSpike {
                time_ms: 1.0,
                neuron: 0,
                weight_pa: 1.0,
                delay_ms: 0.0,
            },
            InputSpike {
                time_ms: 1.0,
                neuron: 0,
                weight_pa: f64::NAN,
                delay_ms: 1.0,
            },
        ];
        for b in bad {
            assert!(schedule_inputs(&[b], 2, &grid, 5000).is_err(), "{b:?}");
        }
    }
}
