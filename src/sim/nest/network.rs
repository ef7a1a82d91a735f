//! Network description (edges, external input rows), its validation, and the CSR used for delivery.

use anyhow::{ensure, Context, Result};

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
#[derive(Clone, Copy, Debug)]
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
    pub(crate) weights_pa: Vec<f64>,
    pub(crate) min_delay_steps: u32,
    pub(crate) max_delay_steps: u32,
}

impl NestNetwork {
    /// Validates every edge (ids < n_neurons, finite weight, delay on the grid and ≥ one step) and builds
    /// the CSR. Within one source the edges are ordered by (delay, channel, target); the sort is stable so
    /// multapses keep their input order.
    pub fn build(n_neurons: usize, edges: &[Edge], dt_ms: f64) -> Result<Self> {
        let grid = TimeGrid::new(dt_ms)?;
        ensure!(n_neurons >= 1, "the network needs at least one neuron");
        ensure!(
            n_neurons <= u32::MAX as usize,
            "at most 2^32 − 1 neurons, got {n_neurons}"
        );
        let mut delay_steps = Vec::with_capacity(edges.len());
        for (row, e) in edges.iter().enumerate() {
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
            let d = grid
                .steps_on_grid(e.delay_ms, "delay_ms")
                .with_context(|| format!("edge row {row}"))?;
            ensure!(
                d >= 1,
                "edge row {row}: delay {} ms is shorter than one step (dt = {dt_ms} ms)",
                e.delay_ms
            );
            ensure!(
                d <= 1_000_000,
                "edge row {row}: delay {} ms exceeds 10^6 steps",
                e.delay_ms
            );
            delay_steps.push(d as u32);
        }

        // Counting sort by source, then a stable per-source sort by (delay, channel, target).
        let mut edge_offsets = vec![0usize; n_neurons + 1];
        for e in edges {
            edge_offsets[e.source as usize + 1] += 1;
        }
        for s in 0..n_neurons {
            edge_offsets[s + 1] += edge_offsets[s];
        }
        let mut fill = edge_offsets.clone();
        let mut order = vec![0usize; edges.len()];
        for (row, e) in edges.iter().enumerate() {
            order[fill[e.source as usize]] = row;
            fill[e.source as usize] += 1;
        }
        let key = |row: usize| {
            (
                delay_steps[row],
                Channel::of_weight(edges[row].weight_pa),
                edges[row].target,
            )
        };
        let mut seg_offsets = Vec::with_capacity(n_neurons + 1);
        let mut segments = Vec::new();
        seg_offsets.push(0);
        for s in 0..n_neurons {
            let rows = &mut order[edge_offsets[s]..edge_offsets[s + 1]];
            rows.sort_by_key(|&r| key(r));
            let mut i = 0;
            while i < rows.len() {
                let (d, ch, _) = key(rows[i]);
                let mut j = i + 1;
                while j < rows.len() && key(rows[j]).0 == d && key(rows[j]).1 == ch {
                    j += 1;
                }
                let base = edge_offsets[s];
                let w0 = edges[rows[i]].weight_pa;
                let uniform = rows[i..j]
                    .iter()
                    .all(|&r| edges[r].weight_pa.to_bits() == w0.to_bits());
                segments.push(Segment {
                    delay_steps: d,
                    channel: ch,
                    start: base + i,
                    end: base + j,
                    uniform_weight_pa: uniform.then_some(w0),
                });
                i = j;
            }
            seg_offsets.push(segments.len());
        }
        let targets = order.iter().map(|&r| edges[r].target).collect();
        let weights_pa = order.iter().map(|&r| edges[r].weight_pa).collect();
        Ok(NestNetwork {
            n_neurons,
            grid,
            seg_offsets,
            segments,
            targets,
            weights_pa,
            min_delay_steps: delay_steps.iter().copied().min().unwrap_or(1),
            max_delay_steps: delay_steps.iter().copied().max().unwrap_or(1),
        })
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
