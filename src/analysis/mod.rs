//! Analyses of the simulated spikes.
//!
//! * [`trajectories`] — the seven target trajectories: synthetic stand-ins and loaders for recordings
//! * [`stability`] — trial-to-trial stability of one network (Fano, trial differences, Levene, PCA)
//! * [`readout`] — linear read-outs of the trajectories, NRMSE, reservoir-vs-pool tests
//! * [`nest_comparison`] — the Loihi-vs-NEST comparison of Fig. 3
//! * [`sweep`] — a parameter sweep's metrics, their summary per point and its SWEEPS.md section
//! * [`findings`] — FINDINGS.md: what the studies answer, question by question, from the sweeps' numbers
//! * [`activity`] — did a network respond: activity outside the input patch, the studies' silence rule
//! * [`locations`] — how different the activity from two input locations is, against their distance
pub mod activity;
pub mod findings;
pub mod locations;
pub mod nest_comparison;
pub mod readout;
pub mod stability;
pub mod sweep;
pub mod trajectories;
