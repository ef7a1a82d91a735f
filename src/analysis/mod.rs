//! Analyses of the simulated spikes.
//!
//! * [`trajectories`] — the seven target trajectories: synthetic stand-ins and loaders for recordings
pub mod trajectories;
pub mod trajectories_stage;
pub mod readout;
