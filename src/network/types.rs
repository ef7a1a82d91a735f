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

/// A generated reservoir.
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
    /// Unique (source, target) pairs, sorted by (source, target).
    pub edges: Vec<Edge>,
}

impl Network {
    pub fn n_neurons(&self) -> usize {
        self.n_exc + self.n_inh
    }

    pub fn is_exc(&self, id: u32) -> bool {
        (id as usize) < self.n_exc
    }

    pub fn block_of(&self, e: &Edge) -> Block {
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
