//! Simulators.
//!
//! * [`nest`] — NEST's grid-based exact integration of `iaf_psc_alpha` (the reference of Fig. 3)
pub mod nest;
