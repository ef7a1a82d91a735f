//! Simulators and the `spikes` stage.
//!
//! * [`loihi`] — the bit-accurate Loihi-1 compartment step (`docs/loihi.md` §2) over a CSR
//!   synapse store, plus [`loihi::simulate`] for user networks
//! * [`pooling`] — the 72-neuron pooling layer's E→pool edges (`docs/model.md` §5)
//! * [`protocol`] — the 25-trial reset / input / record protocol (`docs/model.md` §4); trials
//!   run in parallel with bit-identical output for any thread count
//! * [`nest`] — NEST's grid-based exact integration of `iaf_psc_alpha` (the reference of Fig. 3)
//! * [`stage`] — the `spikes` stage: the protocol on each reservoir, as Parquet
//! * [`timing_stage`] — the `timings` stage: our wall time per trial beside the chip's
//! * [`simulate_cli`] — `aniso simulate`: either simulator on a network the user brings as Parquet

mod csr;
pub mod loihi;
pub mod nest;
pub mod pooling;
pub mod protocol;
pub mod simulate_cli;
pub mod stage;
pub mod timing_stage;

#[cfg(test)]
mod loihi_vectors;
