//! Analyses of the simulated spikes.
//!
//! * [`trajectories`] — the seven target trajectories: synthetic stand-ins and loaders for recordings
//! * [`readout`] — stage `readout[net]`: linear read-outs of the trajectories, NRMSE, tests
//! * [`readout_summary`] — stage `readout_summary`: between-network tests, Figs. 6 and S1
pub mod trajectories;
pub mod trajectories_stage;
pub mod readout;
pub mod readout_summary;
