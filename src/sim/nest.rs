//! NEST-equivalent simulator of `iaf_psc_alpha` networks (grid-based exact integration, docs/nest.md §6)
//! and NEST's input generators (docs/nest.md §5).
//!
//! Use: [`NestNetwork::build`] validates the edges and builds the delivery CSR once; [`simulate`] runs
//! it for given parameters, external input rows, initial V_m and duration. [`PulsePacket`] and
//! [`pulse_packet_inputs`] produce NEST `pulsepacket_generator` input; [`packet_response`] and
//! [`min_firing_weight_pa`] answer how strong that input must be to make a resting neuron fire.

mod engine;
mod network;
mod params;
mod propagators;
mod pulsepacket;

#[cfg(test)]
mod tests_dynamics;
#[cfg(test)]
mod tests_vectors;

pub use engine::{simulate, simulate_partitioned, NestOutput, RunSpec, SpikeRecord, StateSample};
pub use network::{Edge, EdgeColumns, InputSpike, NestNetwork};
pub use params::{IafPscAlphaParams, TimeGrid, GRID_TOLERANCE_STEPS, TICS_PER_MS};
pub use propagators::{Propagators, SynapsePropagators};
pub use pulsepacket::{
    min_firing_weight_pa, packet_response, pulse_packet_inputs, PacketRealisation, PacketResponse,
    PacketSharing, PulsePacket,
};
