//! The benchmark networks, shared by the benchmark examples (not a test fixture).
//!
//! 4500 neurons (3600 E, 900 I); every neuron has 180 E and 45 I targets drawn uniformly with
//! replacement (≈ 1.01 M synapses, multapses kept); V_m(0) ~ U(−70, −55) mV for NEST. The draws are
//! ChaCha8 from one seed, so every example (and the Parquet files `bench_network` writes for
//! `aniso simulate` and the peer simulators) sees the same network.

use rand::{RngExt, SeedableRng};

pub const N_E: u32 = 3600;
pub const N_I: u32 = 900;
pub const N: u32 = N_E + N_I;
const E_TARGETS: usize = 180;
const I_TARGETS: usize = 45;

/// Sources, targets (edge order: by source, then draw order) and V_m(0) per neuron in mV.
pub struct RandomNetwork {
    pub source: Vec<u32>,
    pub target: Vec<u32>,
    pub v0_mv: Vec<f64>,
}

impl RandomNetwork {
    pub fn draw(seed: u64) -> Self {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
        let m = N as usize * (E_TARGETS + I_TARGETS);
        let (mut source, mut target) = (Vec::with_capacity(m), Vec::with_capacity(m));
        for s in 0..N {
            for _ in 0..E_TARGETS {
                source.push(s);
                target.push(rng.random_range(0..N_E));
            }
            for _ in 0..I_TARGETS {
                source.push(s);
                target.push(rng.random_range(N_E..N));
            }
        }
        let v0_mv = (0..N).map(|_| rng.random_range(-70.0..-55.0)).collect();
        RandomNetwork {
            source,
            target,
            v0_mv,
        }
    }

    /// Whether edge `i` leaves an excitatory neuron.
    pub fn from_exc(&self, i: usize) -> bool {
        self.source[i] < N_E
    }
}
