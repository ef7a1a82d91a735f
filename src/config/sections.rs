//! The sections of `pipeline.toml`. Field names are the keys; `pipeline.toml` documents each one.
//! Every struct denies unknown fields, so a typo is an error rather than a silently ignored key.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::sweeps::{EnsembleSection, SweepSection};
use super::Net;

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub paths: Paths,
    pub seeds: Seeds,
    pub network: NetworkSection,
    pub size: SizeSection,
    pub loihi: PerNet<LoihiNeuron>,
    pub protocol: ProtocolSection,
    pub pooling: PoolingSection,
    pub nest: NestSection,
    pub readout: ReadoutSection,
    pub stats: StatsSection,
    pub figures: FiguresSection,
    pub ensemble: EnsembleSection,
    /// Parameter sweeps by name (`[sweeps.NAME]`); none by default.
    #[serde(default)]
    pub sweeps: BTreeMap<String, SweepSection>,
}

/// A section with one table per reservoir, e.g. `[loihi.anisotropic]` and `[loihi.random]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PerNet<T> {
    pub anisotropic: T,
    pub random: T,
}

impl<T> PerNet<T> {
    pub fn get(&self, net: Net) -> &T {
        match net {
            Net::Anisotropic => &self.anisotropic,
            Net::Random => &self.random,
        }
    }

    pub fn get_mut(&mut self, net: Net) -> &mut T {
        match net {
            Net::Anisotropic => &mut self.anisotropic,
            Net::Random => &mut self.random,
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Paths {
    pub data_dir: String,
    pub figures_dir: String,
    pub report_path: String,
    pub sweeps_path: String,
    pub numbers_path: String,
    pub timings_path: String,
    /// What the studies answer, question by question (written with SWEEPS.md).
    pub findings_path: String,
    /// The README whose findings summary block (between `<!-- findings:start -->` and
    /// `<!-- findings:end -->`) is rewritten with FINDINGS.md; left alone without the markers.
    pub readme_path: String,
    /// The model document whose drive table (between `<!-- drive-table:start -->` and
    /// `<!-- drive-table:end -->`) is rewritten from NUMBERS.csv's size sweeps; left alone
    /// without the markers.
    pub model_path: String,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Seeds {
    pub network_anisotropic: u64,
    pub network_random: u64,
    pub nest_comparison: u64,
    pub ensemble_first: u64,
    /// Seeds the knots that `readout.trajectories_extend = "continue"` appends.
    pub trajectories_continue: u64,
}

impl Seeds {
    pub fn network(&self, net: Net) -> u64 {
        match net {
            Net::Anisotropic => self.network_anisotropic,
            Net::Random => self.network_random,
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Generator {
    Pelenet,
    Native,
}

impl Generator {
    /// The spelling in `pipeline.toml`.
    pub fn as_str(self) -> &'static str {
        match self {
            Generator::Pelenet => "pelenet",
            Generator::Native => "native",
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NetworkSection {
    pub generator: Generator,
    pub anisotropic: AnisotropicNetwork,
    pub random: RandomNetwork,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AnisotropicNetwork {
    pub exc_side: u32,
    pub inh_side: u32,
    pub p_conn: f64,
    pub sigma_exc_grid_units: f64,
    pub sigma_inh_grid_units: f64,
    pub shift_grid_units: u32,
    pub perlin_cells_per_side: u32,
    pub weight_exc_mant: i32,
    pub weight_inh_mant: i32,
    /// Draws per source onto E / I targets when a size rule fixes them (`[size] rule =
    /// "fixed_in_degree"`); `None`: int(p_conn · N_target), the authors' rule. Set only by the size
    /// rule, never read from the file, and absent from the stage keys when `None`.
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub draws_to_exc: Option<u32>,
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub draws_to_inh: Option<u32>,
    /// Mantissas per population pair (EE, EI, IE, II) when a size rule sets them apart
    /// (`size.weights = "per_target"`); `None`: `weight_exc_mant` from E, `weight_inh_mant` from I.
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub block_weight_mants: Option<[i32; 4]>,
    /// Repeated draws of a pair are one synapse of the summed weight (`size.duplicates = "sum"`).
    #[serde(skip_deserializing, skip_serializing_if = "is_false", default)]
    pub sum_duplicates: bool,
    /// What the size rule did to the weights (`None` at the sides the file states).
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub scaled_weights: Option<ScaledWeights>,
}

/// The mantissa of each population pair (EE, EI, IE, II): the pairs' own, or E's from E and I's
/// from I.
pub fn pair_mantissas<T: Copy>(exc: T, inh: T, pairs: Option<[T; 4]>) -> [T; 4] {
    pairs.unwrap_or([exc, exc, inh, inh])
}

impl AnisotropicNetwork {
    /// The mantissa of each population pair (EE, EI, IE, II).
    pub fn block_mants(&self) -> [i32; 4] {
        pair_mantissas(
            self.weight_exc_mant,
            self.weight_inh_mant,
            self.block_weight_mants,
        )
    }
}

impl RandomNetwork {
    /// The mantissa of each population pair (EE, EI, IE, II).
    pub fn block_mants(&self) -> [i32; 4] {
        pair_mantissas(
            self.weight_exc_mant,
            self.weight_inh_mant,
            self.block_weight_mants,
        )
    }
}

fn is_false(b: &bool) -> bool {
    !*b
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RandomNetwork {
    pub exc_side: u32,
    pub inh_side: u32,
    pub p_conn: f64,
    pub weight_exc_mant: i32,
    pub weight_inh_mant: i32,
    /// As [`AnisotropicNetwork::block_weight_mants`].
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub block_weight_mants: Option<[i32; 4]>,
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub scaled_weights: Option<ScaledWeights>,
}

/// The weights a size rule chose for one network: the ideal (real) mantissas at weight exponent
/// 0, and the largest relative rounding error of the integer mantissas at the chosen exponents
/// (docs/model.md, "Network size").
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct ScaledWeights {
    pub ideal_exc: f64,
    pub ideal_inh: f64,
    pub ideal_pool: f64,
    pub max_rounding_error: f64,
    /// The ideal mantissas per population pair (EE, EI, IE, II) under `size.weights =
    /// "per_target"`.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub ideal_blocks: Option<[f64; 4]>,
}

/// `[size]`: network size as one axis (docs/model.md, "Network size").
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SizeSection {
    /// E grid side S of both networks; 0: the sides `[network.*]` state (the paper's 60).
    pub side: u32,
    pub rule: SizeRule,
    pub perlin: PerlinScaling,
    pub weights: SizeWeights,
    pub duplicates: Duplicates,
    pub input: InputScaling,
}

impl SizeSection {
    /// Whether the size rule changes anything: a side other than the one the file states, or
    /// repeated draws kept as synapses (`duplicates = "sum"`, which changes the network at
    /// every side).
    pub fn applies(&self, stated_side: u32) -> bool {
        (self.side != 0 && self.side != stated_side) || self.duplicates == Duplicates::Sum
    }

    /// The side a network stated at `stated_side` is built at.
    pub fn side_of(&self, stated_side: u32) -> u32 {
        if self.side == 0 {
            stated_side
        } else {
            self.side
        }
    }
}

/// How the recurrent weights follow the side (docs/model.md, "Network size").
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SizeWeights {
    /// Weight × draws per source as at the stated side (the rule's own factor).
    PerDraw,
    /// Each population pair's weight × its mean synapses per target (distinct sources under
    /// `duplicates = "collapse"`) as in the paper's network: the summed input per target kept.
    PerTarget,
}

impl SizeWeights {
    pub fn as_str(self) -> &'static str {
        match self {
            SizeWeights::PerDraw => "per_draw",
            SizeWeights::PerTarget => "per_target",
        }
    }
}

impl Duplicates {
    pub fn as_str(self) -> &'static str {
        match self {
            Duplicates::Collapse => "collapse",
            Duplicates::Sum => "sum",
        }
    }
}

impl InputScaling {
    pub fn as_str(self) -> &'static str {
        match self {
            InputScaling::Fixed => "fixed",
            InputScaling::Scaled => "scaled",
        }
    }
}

/// What repeated draws of one (source, target) pair become.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Duplicates {
    /// One binary connection (the authors' 0/1 mask).
    Collapse,
    /// Every draw a synapse (NEST's `allow_multapses`, Spreizer et al.'s script): their weights add.
    Sum,
}

/// Whether the input patch follows the side.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum InputScaling {
    /// The stated patch (5 × 5) at every side.
    Fixed,
    /// Patch side × s, each stated patch neuron an s × s block (omitted together).
    Scaled,
}

/// How a network follows its side S.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SizeRule {
    /// As Spreizer et al.'s network: connection probability fixed (draws ∝ N), weights ∝ 1/draws.
    FullModel,
    /// Draws (and the random network's expected in-degree) fixed, weights unchanged.
    FixedInDegree,
}

impl SizeRule {
    pub fn as_str(self) -> &'static str {
        match self {
            SizeRule::FullModel => "full_model",
            SizeRule::FixedInDegree => "fixed_in_degree",
        }
    }
}

/// What of the Perlin landscape stays fixed as the side grows.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PerlinScaling {
    /// Perlin cells per side (κ) fixed: Spreizer's `size`, a count per side.
    CellsPerSide,
    /// Perlin cells keep their size in grid units (κ ∝ S).
    CellSize,
}

impl PerlinScaling {
    pub fn as_str(self) -> &'static str {
        match self {
            PerlinScaling::CellsPerSide => "cells_per_side",
            PerlinScaling::CellSize => "cell_size",
        }
    }
}

/// Loihi compartment parameters (NxSDK conventions, docs/loihi.md §2).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LoihiNeuron {
    pub decay_u_4096: u32,
    pub decay_v_4096: u32,
    pub vth_mant: i64,
    pub refractory_delay_steps: u32,
    pub bias_mant: i64,
    pub bias_exp: u32,
    pub weight_exp: i32,
    /// The I neurons' weight exponent when a size rule needs one of their own (`None`:
    /// `weight_exp`). Set only by the size rule.
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub inh_weight_exp: Option<i32>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PatchPosition {
    pub patch_row: u32,
    pub patch_col: u32,
    /// Spike generators per patch neuron when a size rule changed the weight exponent (so that the
    /// input stays the same); `None`: `protocol.gens_per_neuron`. Set only by the size rule.
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub gens_per_neuron: Option<u32>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProtocolSection {
    pub trials: u32,
    pub reset_steps: u32,
    pub input_step: u32,
    pub record_start_step: u32,
    /// Seconds of robot movement per trial; `record_steps` and `readout.n_bins` follow from it.
    pub movement_s: f64,
    /// Recorded steps per trial: `readout.n_bins + readout.bin_steps` (210 for 2 s), derived from
    /// `movement_s` on load.
    #[serde(skip_deserializing, default)]
    pub record_steps: u32,
    pub gens_per_neuron: u32,
    pub input_weight_mant: i32,
    pub patch_size: u32,
    pub omitted_per_trial: u32,
    /// With `size.input = "scaled"` at s > 1: each stated patch neuron is an s × s block of the
    /// patch, and a trial omits whole blocks (`None`: single neurons). Set only by the size rule.
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub omitted_block_side: Option<u32>,
    pub anisotropic: PatchPosition,
    pub random: PatchPosition,
}

impl ProtocolSection {
    pub fn patch(&self, net: Net) -> &PatchPosition {
        match net {
            Net::Anisotropic => &self.anisotropic,
            Net::Random => &self.random,
        }
    }

    pub fn patch_mut(&mut self, net: Net) -> &mut PatchPosition {
        match net {
            Net::Anisotropic => &mut self.anisotropic,
            Net::Random => &mut self.random,
        }
    }

    /// Spike generators per patch neuron of `net`'s input.
    pub fn gens(&self, net: Net) -> u32 {
        self.patch(net)
            .gens_per_neuron
            .unwrap_or(self.gens_per_neuron)
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoolWeight {
    pub weight_mant: i32,
    /// Weight exponent of the pool compartments when a size rule needs one of their own; `None`:
    /// the network's `[loihi.*] weight_exp`. Set only by the size rule.
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub weight_exp: Option<i32>,
    /// The largest relative rounding error of the mantissa when `pooling.weight_scale` ≠ 1 set
    /// it (`None` otherwise). Set on load, never read from the file.
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub scale_rounding_error: Option<f64>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoolingSection {
    pub window_grid_units: u32,
    /// Factor on both networks' E→pool weights (after a size rule's), rounded to a Loihi
    /// mantissa and exponent of the pool's own (`config::pooling`); 1: the weights as stated.
    #[serde(default = "unit_scale")]
    pub weight_scale: f64,
    pub anisotropic: PoolWeight,
    pub random: PoolWeight,
}

fn unit_scale() -> f64 {
    1.0
}

impl PoolingSection {
    pub fn weight(&self, net: Net) -> i32 {
        match net {
            Net::Anisotropic => self.anisotropic.weight_mant,
            Net::Random => self.random.weight_mant,
        }
    }

    pub fn weight_mut(&mut self, net: Net) -> &mut PoolWeight {
        match net {
            Net::Anisotropic => &mut self.anisotropic,
            Net::Random => &mut self.random,
        }
    }

    /// The weight exponent of `net`'s pool compartments, given the reservoir's.
    pub fn weight_exp(&self, net: Net, reservoir_exp: i32) -> i32 {
        match net {
            Net::Anisotropic => self.anisotropic.weight_exp,
            Net::Random => self.random.weight_exp,
        }
        .unwrap_or(reservoir_exp)
    }
}

/// Which simulator computes the NEST side of the Fig. 3 comparison.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum NestEngine {
    /// Our `iaf_psc_alpha` simulator (`crate::sim::nest`).
    Builtin,
    /// NEST itself, run through `nest.python` on the same inputs.
    NestSimulator,
}

impl NestEngine {
    /// The spelling in `pipeline.toml`.
    pub fn as_str(self) -> &'static str {
        match self {
            NestEngine::Builtin => "builtin",
            NestEngine::NestSimulator => "nest-simulator",
        }
    }
}

/// NEST iaf_psc_alpha and the Fig. 3 comparison; NEST's own parameter names.
#[allow(non_snake_case)]
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NestSection {
    pub engine: NestEngine,
    /// The Python that imports NEST (for `engine = "nest-simulator"`); relative to the config file.
    pub python: String,
    pub C_m_pF: f64,
    pub tau_m_ms: f64,
    pub E_L_mV: f64,
    pub V_th_mV: f64,
    pub V_reset_mV: f64,
    pub t_ref_ms: f64,
    pub tau_syn_ex_ms: f64,
    pub tau_syn_in_ms: f64,
    pub I_e_pA: f64,
    pub dt_ms: f64,
    pub delay_ms: f64,
    pub sim_time_ms: f64,
    pub weight_exc_pA: f64,
    pub weight_inh_pA: f64,
    /// J per population pair (EE, EI, IE, II) when a size rule sets them apart (`size.weights =
    /// "per_target"`); `None`: `weight_exc_pA` from E, `weight_inh_pA` from I. Set only by the
    /// size rule.
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none", default)]
    pub block_weights_pA: Option<[f64; 4]>,
    pub input_spikes: u32,
    pub input_sdev_ms: f64,
    pub input_time_ms: f64,
    pub input_weight_pA: f64,
    pub loihi_steps: u32,
    pub rate_start_step: u32,
    pub runs: u32,
    pub ks_run: u32,
    pub group_grid_units: u32,
}

/// Where the target trajectories come from.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum Trajectories {
    /// Seven files in the paper's index order (CSV or Parquet).
    Files(Vec<String>),
    /// `"synthetic"`: the seven stand-ins generated for `protocol.movement_s` (no files).
    Synthetic(String),
}

impl Trajectories {
    pub const SYNTHETIC: &'static str = "synthetic";

    /// The files, or `None` for the synthetic stand-ins.
    pub fn files(&self) -> Option<&[String]> {
        match self {
            Trajectories::Files(f) => Some(f),
            Trajectories::Synthetic(_) => None,
        }
    }

    /// How many targets there are: the files, or the seven stand-ins.
    pub fn count(&self) -> usize {
        self.files().map_or(7, <[String]>::len)
    }
}

/// How a synthetic stand-in reaches a movement longer than the knot table's 2 s.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TrajectoryExtension {
    /// The same knots, their times stretched: the same path, slower.
    Stretch,
    /// The table's 2 s, then more knots at the table's pace (drawn with
    /// `seeds.trajectories_continue`): the same speed and via-point density, a longer path.
    Continue,
}

impl TrajectoryExtension {
    /// The spelling in `pipeline.toml`.
    pub fn as_str(self) -> &'static str {
        match self {
            TrajectoryExtension::Stretch => "stretch",
            TrajectoryExtension::Continue => "continue",
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ReservoirFit {
    Lstsq,
    ElasticNet,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReadoutSection {
    pub bin_steps: u32,
    /// Bins per trial, one per robot sample: `protocol.movement_s · 1000 / bin_steps` (200 for
    /// 2 s), derived on load.
    #[serde(skip_deserializing, default)]
    pub n_bins: u32,
    pub trajectories: Trajectories,
    /// How the synthetic stand-ins reach a movement longer than their table's 2 s.
    pub trajectories_extend: TrajectoryExtension,
    pub sample_rate_hz: f64,
    pub test_trial: u32,
    pub generalisation_train_trials: u32,
    pub reservoir_representation: ReservoirFit,
    pub lstsq_rcond: f64,
    pub elastic_net_alpha: f64,
    pub elastic_net_l1_wt: f64,
    pub elastic_net_maxiter: u32,
    pub elastic_net_cnvrg_tol: f64,
    pub elastic_net_zero_tol: f64,
    pub savgol_window: u32,
    pub savgol_polyorder: u32,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Convention {
    Paper,
    Modern,
}

impl Convention {
    /// The spelling in `pipeline.toml` and in the `convention` column of `numbers.parquet`.
    pub fn as_str(self) -> &'static str {
        match self {
            Convention::Paper => "paper",
            Convention::Modern => "modern",
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StatsSection {
    pub convention: Convention,
    pub levene_steps: Vec<u32>,
    pub trial_diff_window_steps: u32,
    pub pca_bin_steps: u32,
    pub pca_components: u32,
    /// The studies' silence rule: a chain or input location whose E neurons outside the input
    /// patch fire fewer spikes per neuron and trial than this is silent
    /// (`crate::analysis::activity`).
    pub silent_below_spikes_per_neuron_trial: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FiguresSection {
    pub width_px: u32,
    pub height_px: u32,
    pub raster_trials: Vec<u32>,
    pub raster_steps: u32,
    pub stream_decay_u_4096: u32,
    pub stream_decay_v_4096: u32,
    pub stream_steps: u32,
    pub stream_bin_steps: u32,
}
