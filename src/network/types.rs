//! The network every generator produces and every later stage consumes.
//!
//! Ids are global: E neurons are `0..n_exc` (row-major on an `exc_side`² torus grid),
//! I neurons are `n_exc..n_exc + n_inh` (row-major on an `inh_side`² grid).

/// Which populations an edge connects, source → target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Block {
    EE,
    EI,
    IE,
    II,
}

impl Block {
    pub const ALL: [Block; 4] = [Block::EE, Block::EI, Block::IE, Block::II];

    /// The label used in Parquet artifacts and reports.
    pub fn label(self) -> &'static str {
        match self {
            Block::EE => "EE",
            Block::EI => "EI",
            Block::IE => "IE",
            Block::II => "II",
        }
    }
}

/// One synapse: a presynaptic spike adds `weight_mantissa · 64` to the target's current u.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Edge {
    pub source: u32,
    pub target: u32,
    pub weight_mantissa: i16,
}

/// A generated reservoir. Its synapses are kept in compressed rows by source (6 bytes per
/// synapse: a `u32` target and an `i16` mantissa), so networks of 10⁸ synapses fit in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Network {
    pub n_exc: usize,
    pub n_inh: usize,
    /// Side of the square E grid (60 in the paper).
    pub exc_side: usize,
    /// Side of the square I grid (30 in the paper).
    pub inh_side: usize,
    /// Per E neuron: `Some(k)`, k in 0..8, the index into the id-offset move table
    /// `[+1, +side+1, +side, +side-1, -1, -side-1, -side, -side+1]`; `None` = no shift
    /// (the random network, or landscape index 0 in the authors' generator).
    pub direction: Vec<Option<u8>>,
    synapses: Synapses,
}

/// Synapses by source: the targets of source s are `targets[offsets[s]..offsets[s + 1]]`,
/// strictly increasing, with their mantissas in `weights` (unique (source, target) pairs sorted
/// by (source, target), the order every artifact lists them in).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Synapses {
    offsets: Vec<u64>,
    targets: Vec<u32>,
    weights: Vec<i16>,
}

/// Appends synapses source by source, in increasing (source, target) order.
#[derive(Debug, Default)]
pub struct SynapsesBuilder {
    s: Synapses,
    last: Option<(u32, u32)>,
}

impl SynapsesBuilder {
    pub fn new() -> Self {
        SynapsesBuilder {
            s: Synapses {
                offsets: vec![0],
                ..Synapses::default()
            },
            last: None,
        }
    }

    /// Appends one synapse; (source, target) must increase strictly (checked: the order is the
    /// contract every later stage relies on).
    pub fn push(&mut self, e: Edge) -> anyhow::Result<()> {
        if let Some(last) = self.last {
            anyhow::ensure!(
                (e.source, e.target) > last,
                "internal: synapse {} → {} after {} → {}: synapses must be unique and sorted by (source, target)",
                e.source,
                e.target,
                last.0,
                last.1
            );
        }
        self.last = Some((e.source, e.target));
        let s = &mut self.s;
        let end = s.targets.len() as u64;
        while s.offsets.len() < e.source as usize + 2 {
            s.offsets.push(end);
        }
        s.targets.push(e.target);
        s.weights.push(e.weight_mantissa);
        *s.offsets.last_mut().expect("offsets start with 0") += 1;
        Ok(())
    }

    /// The synapses of `n_neurons` sources (rows of sources without synapses are empty).
    pub fn finish(mut self, n_neurons: usize) -> anyhow::Result<Synapses> {
        let rows = self.s.offsets.len() - 1;
        anyhow::ensure!(
            rows <= n_neurons,
            "internal: synapses from source {} but only {n_neurons} neurons",
            rows - 1
        );
        let end = *self.s.offsets.last().expect("offsets start with 0");
        self.s.offsets.resize(n_neurons + 1, end);
        self.s.targets.shrink_to_fit();
        self.s.weights.shrink_to_fit();
        Ok(self.s)
    }
}

impl Synapses {
    /// From columns already in (source, target) order, e.g. as read from an artifact; `None`
    /// when they are not (the caller says what was wrong).
    pub fn from_sorted_columns(
        n_neurons: usize,
        sources: &[u32],
        targets: Vec<u32>,
        weights: Vec<i16>,
    ) -> anyhow::Result<Synapses> {
        anyhow::ensure!(
            sources.len() == targets.len() && targets.len() == weights.len(),
            "synapse columns of {}, {} and {} rows",
            sources.len(),
            targets.len(),
            weights.len()
        );
        let mut offsets = vec![0u64; n_neurons + 1];
        for (i, w) in sources.windows(2).enumerate() {
            anyhow::ensure!(
                w[0] < w[1] || (w[0] == w[1] && targets[i] < targets[i + 1]),
                "synapse rows {} and {} ({} → {}, {} → {}) are not unique and sorted by (source, target)",
                i,
                i + 1,
                w[0],
                targets[i],
                w[1],
                targets[i + 1]
            );
        }
        for &s in sources {
            anyhow::ensure!(
                (s as usize) < n_neurons,
                "synapse source {s} is not a neuron id (0..{n_neurons})"
            );
            offsets[s as usize + 1] += 1;
        }
        for i in 0..n_neurons {
            offsets[i + 1] += offsets[i];
        }
        Ok(Synapses {
            offsets,
            targets,
            weights,
        })
    }

    /// From rows already built: `offsets` (n + 1 entries, from 0), the targets of each row
    /// increasing (the caller's construction guarantees it; debug builds check).
    pub fn from_offsets(offsets: Vec<u64>, targets: Vec<u32>, weights: Vec<i16>) -> Synapses {
        debug_assert_eq!(offsets.last().copied(), Some(targets.len() as u64));
        debug_assert!(offsets
            .windows(2)
            .all(|w| targets[w[0] as usize..w[1] as usize]
                .windows(2)
                .all(|t| t[0] < t[1])));
        Synapses {
            offsets,
            targets,
            weights,
        }
    }

    /// (offsets, targets, weights).
    pub fn into_parts(self) -> (Vec<u64>, Vec<u32>, Vec<i16>) {
        (self.offsets, self.targets, self.weights)
    }

    pub fn len(&self) -> usize {
        self.targets.len()
    }

    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// Row offsets: source s has synapses `offsets[s]..offsets[s + 1]`.
    pub fn offsets(&self) -> &[u64] {
        &self.offsets
    }

    pub fn targets(&self) -> &[u32] {
        &self.targets
    }

    pub fn weights(&self) -> &[i16] {
        &self.weights
    }

    /// Every synapse as an [`Edge`], in (source, target) order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Edge> + '_ {
        EdgeIter {
            s: self,
            source: 0,
            i: 0,
        }
    }

    /// The synapses `range` (positions in (source, target) order), e.g. one chunk of an artifact.
    pub fn chunk(&self, range: std::ops::Range<usize>) -> Vec<Edge> {
        let mut source = self.offsets.partition_point(|&o| o <= range.start as u64) - 1;
        range
            .map(|i| {
                while self.offsets[source + 1] <= i as u64 {
                    source += 1;
                }
                Edge {
                    source: source as u32,
                    target: self.targets[i],
                    weight_mantissa: self.weights[i],
                }
            })
            .collect()
    }
}

struct EdgeIter<'a> {
    s: &'a Synapses,
    source: usize,
    i: usize,
}

impl Iterator for EdgeIter<'_> {
    type Item = Edge;
    fn next(&mut self) -> Option<Edge> {
        if self.i >= self.s.targets.len() {
            return None;
        }
        while self.s.offsets[self.source + 1] <= self.i as u64 {
            self.source += 1;
        }
        let e = Edge {
            source: self.source as u32,
            target: self.s.targets[self.i],
            weight_mantissa: self.s.weights[self.i],
        };
        self.i += 1;
        Some(e)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.s.targets.len() - self.i;
        (n, Some(n))
    }
}

impl ExactSizeIterator for EdgeIter<'_> {}

impl Network {
    /// A network of `n_exc` E and `n_inh` I neurons on square grids with `synapses`.
    pub fn new(
        n_exc: usize,
        n_inh: usize,
        exc_side: usize,
        inh_side: usize,
        direction: Vec<Option<u8>>,
        synapses: Synapses,
    ) -> Network {
        Network {
            n_exc,
            n_inh,
            exc_side,
            inh_side,
            direction,
            synapses,
        }
    }

    /// From edges in (source, target) order, unique (what the generators check).
    pub fn from_edges(
        n_exc: usize,
        n_inh: usize,
        exc_side: usize,
        inh_side: usize,
        direction: Vec<Option<u8>>,
        edges: impl IntoIterator<Item = Edge>,
    ) -> anyhow::Result<Network> {
        let mut b = SynapsesBuilder::new();
        for e in edges {
            b.push(e)?;
        }
        Ok(Network::new(
            n_exc,
            n_inh,
            exc_side,
            inh_side,
            direction,
            b.finish(n_exc + n_inh)?,
        ))
    }

    /// Every synapse, in (source, target) order.
    pub fn edges(&self) -> impl ExactSizeIterator<Item = Edge> + '_ {
        self.synapses.iter()
    }

    pub fn n_edges(&self) -> usize {
        self.synapses.len()
    }

    pub fn synapses(&self) -> &Synapses {
        &self.synapses
    }

    /// The rows, giving up the network.
    pub fn into_synapses(self) -> Synapses {
        self.synapses
    }

    pub fn n_neurons(&self) -> usize {
        self.n_exc + self.n_inh
    }

    pub fn is_exc(&self, id: u32) -> bool {
        (id as usize) < self.n_exc
    }

    pub fn block_of(&self, e: Edge) -> Block {
        match (self.is_exc(e.source), self.is_exc(e.target)) {
            (true, true) => Block::EE,
            (true, false) => Block::EI,
            (false, true) => Block::IE,
            (false, false) => Block::II,
        }
    }

    /// Grid (row, col) of a neuron on its own population's grid.
    pub fn grid_pos(&self, id: u32) -> (usize, usize) {
        let id = id as usize;
        if id < self.n_exc {
            (id / self.exc_side, id % self.exc_side)
        } else {
            let i = id - self.n_exc;
            (i / self.inh_side, i % self.inh_side)
        }
    }
}
