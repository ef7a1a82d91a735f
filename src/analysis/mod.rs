//! Analyses of the simulated spikes.
//!
//! * [`trajectories`] — the seven target trajectories: synthetic stand-ins and loaders for recordings
//! * [`nest_comparison`] — the Loihi-vs-NEST comparison of Fig. 3 (stage `nest_comparison`)
pub mod nest_comparison;
pub mod trajectories;
pub mod trajectories_stage;
