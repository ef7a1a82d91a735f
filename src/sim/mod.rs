//! The simulators and the protocol they run.
//!
//! * [`loihi`] — the bit-accurate Loihi-1 compartment step (`docs/loihi.md` §2) over a CSR
//!   synapse store, plus [`loihi::simulate`] for user networks
//! * [`pooling`] — the 72-neuron pooling layer's E→pool edges (`docs/model.md` §5)
//! * [`protocol`] — the 25-trial reset / input / record protocol (`docs/model.md` §4); trials
//!   run in parallel with bit-identical output for any thread count
//! * [`setup`] — the config's compartment, protocol and pooling sections as simulator parameters
//! * [`nest`] — NEST's grid-based exact integration of `iaf_psc_alpha` (the reference of Fig. 3)

pub(crate) mod csr;
pub mod loihi;
pub mod nest;
pub mod pooling;
pub mod protocol;
pub mod setup;

#[cfg(test)]
mod loihi_vectors;
