//! Analyses of the simulated spikes.
//!
//! * [`trajectories`] — the seven target trajectories: synthetic stand-ins and loaders for recordings
//! * [`trajectories_stage`] — stage `trajectories`: the configured target files as one table
//! * [`stability`] — trial-to-trial stability of one network (Fano, trial differences, Levene, PCA)
//! * [`stability_summary`] — the between-network tests and Figs. 5, S2
//! * [`readout`] — stage `readout[net]`: linear read-outs of the trajectories, NRMSE, tests
//! * [`readout_summary`] — stage `readout_summary`: between-network tests, Figs. 6 and S1
//! * [`nest_comparison`] — the Loihi-vs-NEST comparison of Fig. 3 (stage `nest_comparison`)
//! * [`sweep`] — stage `sweep[NAME]`: a parameter sweep's table, summary, figure and SWEEPS.md section
pub mod nest_comparison;
pub mod readout;
pub mod readout_summary;
pub mod stability;
pub mod stability_summary;
pub mod sweep;
pub mod trajectories;
pub mod trajectories_stage;
