//! Seeded random streams: one independent ChaCha8 stream per (config seed, purpose, index).
//!
//! Deriving every stream from a hash of its purpose keeps results independent of the order in
//! which work is scheduled (and so of the thread count), and lets one purpose change without
//! disturbing the draws of another.

use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;

/// The stream for `purpose` (e.g. `"native/EE"`) and `index` (e.g. the source neuron).
pub fn stream(seed: u64, purpose: &str, index: u64) -> ChaCha8Rng {
    let mut h = blake3::Hasher::new();
    h.update(b"aniso rng v1\0");
    h.update(&seed.to_le_bytes());
    h.update(purpose.as_bytes());
    h.update(b"\0");
    h.update(&index.to_le_bytes());
    ChaCha8Rng::from_seed(*h.finalize().as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: u64 = stream(2, "x", 0).random();
        assert_eq!(a, stream(2, "x", 0).random::<u64>());
        assert_ne!(a, stream(2, "x", 1).random::<u64>());
        assert_ne!(a, stream(2, "y", 0).random::<u64>());
        assert_ne!(a, stream(3, "x", 0).random::<u64>());
    }
}
