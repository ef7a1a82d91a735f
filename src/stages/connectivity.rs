//! Stage `connectivity[net]`: draws one reservoir and writes it as three tables.
//!
//! | file | columns |
//! |---|---|
//! | `neurons.parquet` | `neuron_id: u32`, `population: str` (E/I), `row: u32`, `col: u32`, `direction: u8?` |
//! | `edges.parquet` | `source: u32`, `target: u32`, `block: str` (EE/EI/IE/II), `weight_mantissa: i16` |
//! | `degrees.parquet` | `block`, `nnz: u64`, `{out,in}_degree_{min,max}: u32`, `{out,in}_degree_mean: f64` |
//! | `numbers.parquet` | `out_degree_mean_<block>`, `in_degree_mean_<block>`, `synapses` (see [`crate::numbers`]) |

use anyhow::{bail, Context, Result};
use serde_json::json;

use super::kind;
use crate::config::{Generator, Loaded, Net};
use crate::network::degrees::block_degrees;
use crate::network::{generate, Block, Network, Synapses};
use crate::pipeline::{Ctx, Stage, StageId, VariantName};
use crate::table::{read_parquet_columns, Column, Table};
use crate::text::group_digits;

pub struct ConnectivityStage {
    pub net: Net,
    /// The config variant (an ensemble seed or sweep point sets the generator and the seeds).
    pub variant: VariantName,
}

impl ConnectivityStage {
    fn generator_and_seed(&self, cfg: &Loaded) -> (Generator, u64) {
        (
            cfg.config.network.generator,
            cfg.config.seeds.network(self.net),
        )
    }
}

impl Stage for ConnectivityStage {
    fn id(&self) -> StageId {
        StageId::for_net(kind::CONNECTIVITY, self.net).in_variant(self.variant)
    }
    fn expected_seconds(&self) -> f64 {
        0.3
    }
    fn version(&self) -> u32 {
        2
    }
    fn inputs(&self) -> Vec<StageId> {
        vec![]
    }
    fn config_slice(&self, cfg: &Loaded) -> Result<serde_json::Value> {
        let (generator, seed) = self.generator_and_seed(cfg);
        let n = &cfg.config.network;
        let params = match self.net {
            Net::Anisotropic => serde_json::to_value(&n.anisotropic)?,
            Net::Random => serde_json::to_value(&n.random)?,
        };
        Ok(json!({ "generator": generator, "seed": seed, "network": params }))
    }
    fn run(&self, ctx: &mut Ctx) -> Result<()> {
        let (generator, seed) = self.generator_and_seed(ctx.cfg);
        let net = generate(self.net, generator, &ctx.config().network, seed)?;
        check_invariants(&net)?;
        ctx.write("neurons.parquet", &neurons_table(&net))?;
        let degrees = block_degrees(&net);
        let n_edges = net.n_edges();
        // The network is not needed after its edges table: the table takes its rows.
        ctx.write("edges.parquet", &edges_table(net))?;
        ctx.write("degrees.parquet", &degrees_table(&degrees))?;
        let mut numbers = crate::numbers::Numbers::new();
        for b in &degrees {
            numbers.push(
                &format!("out_degree_mean_{}", b.block.label()),
                Some(self.net),
                "",
                b.out_degree.mean,
            );
            numbers.push(
                &format!("in_degree_mean_{}", b.block.label()),
                Some(self.net),
                "",
                b.in_degree.mean,
            );
        }
        numbers.push("synapses", Some(self.net), "", n_edges as f64);
        // A size rule's weights (docs/model.md, "Network size"): their largest rounding error.
        let n = &ctx.config().network;
        let (scaled, mants) = match self.net {
            Net::Anisotropic => (
                &n.anisotropic.scaled_weights,
                (n.anisotropic.weight_exc_mant, n.anisotropic.weight_inh_mant),
            ),
            Net::Random => (
                &n.random.scaled_weights,
                (n.random.weight_exc_mant, n.random.weight_inh_mant),
            ),
        };
        if let Some(w) = scaled {
            numbers.push(
                "weight_rounding_error_max",
                Some(self.net),
                "",
                w.max_rounding_error,
            );
            let wexp = ctx.config().loihi.get(self.net).weight_exp;
            ctx.note(
                "weights",
                format!(
                    "E {} I {} exp {wexp}, err {:.2} %",
                    mants.0,
                    mants.1,
                    w.max_rounding_error * 100.0
                ),
            );
        }
        ctx.write(crate::numbers::FILE, &numbers.table())?;
        ctx.note("synapses", group_digits(n_edges as u64));
        Ok(())
    }
}

/// Guards the contract every later stage relies on (the rows are sorted and unique by
/// construction, `Synapses`): ids in range, no self-connection.
fn check_invariants(net: &Network) -> Result<()> {
    let n = net.n_neurons() as u32;
    if let Some(e) = net
        .edges()
        .find(|e| e.source >= n || e.target >= n || e.source == e.target)
    {
        bail!("internal: invalid edge {e:?} (self-connection or id out of range)");
    }
    Ok(())
}

pub fn neurons_table(net: &Network) -> Table {
    let n = net.n_neurons();
    let ids: Vec<u32> = (0..n as u32).collect();
    let (rows, cols): (Vec<u32>, Vec<u32>) = ids
        .iter()
        .map(|&i| {
            let (r, c) = net.grid_pos(i);
            (r as u32, c as u32)
        })
        .unzip();
    let population = ids
        .iter()
        .map(|&i| if net.is_exc(i) { "E" } else { "I" }.to_string())
        .collect();
    let mut direction = net.direction.clone();
    direction.resize(n, None);
    Table::new()
        .with("neuron_id", Column::U32(ids))
        .with("population", Column::Str(population))
        .with("row", Column::U32(rows))
        .with("col", Column::U32(cols))
        .with("direction", Column::OptU8(direction))
}

/// The edges as a table (taking the network's rows, no copy); the block column holds one byte
/// per synapse until it is written.
pub fn edges_table(net: Network) -> Table {
    let labels: Vec<&'static str> = Block::ALL.iter().map(|b| b.label()).collect();
    let code = |b: Block| Block::ALL.iter().position(|&x| x == b).expect("a block") as u8;
    let blocks: Vec<u8> = net.edges().map(|e| code(net.block_of(e))).collect();
    let n = net.n_neurons();
    let (offsets, targets, weights) = net.into_synapses().into_parts();
    let sources: Vec<u32> = (0..n)
        .flat_map(|s| std::iter::repeat_n(s as u32, (offsets[s + 1] - offsets[s]) as usize))
        .collect();
    drop(offsets);
    Table::new()
        .with("source", Column::U32(sources))
        .with("target", Column::U32(targets))
        .with(
            "block",
            Column::Labels {
                codes: blocks,
                labels,
            },
        )
        .with("weight_mantissa", Column::I16(weights))
}

fn degrees_table(d: &[crate::network::degrees::BlockDegrees]) -> Table {
    Table::new()
        .with(
            "block",
            Column::Str(d.iter().map(|b| b.block.label().to_string()).collect()),
        )
        .with("nnz", Column::U64(d.iter().map(|b| b.nnz).collect()))
        .with(
            "out_degree_min",
            Column::U32(d.iter().map(|b| b.out_degree.min).collect()),
        )
        .with(
            "out_degree_mean",
            Column::F64(d.iter().map(|b| b.out_degree.mean).collect()),
        )
        .with(
            "out_degree_max",
            Column::U32(d.iter().map(|b| b.out_degree.max).collect()),
        )
        .with(
            "in_degree_min",
            Column::U32(d.iter().map(|b| b.in_degree.min).collect()),
        )
        .with(
            "in_degree_mean",
            Column::F64(d.iter().map(|b| b.in_degree.mean).collect()),
        )
        .with(
            "in_degree_max",
            Column::U32(d.iter().map(|b| b.in_degree.max).collect()),
        )
}

/// The network of a connectivity artifact (what downstream stages read): the neurons table and
/// the synapse columns of the edges table (not its block labels), in the compact rows.
pub fn read_network(ctx: &Ctx, conn: &StageId) -> Result<Network> {
    let neurons = ctx.read(conn, "neurons.parquet")?;
    let path = ctx.input_path(conn, "edges.parquet")?;
    let edges = read_parquet_columns(&path, &["source", "target", "weight_mantissa"])
        .with_context(|| format!("{conn} edges.parquet"))?;
    network_from_tables(&neurons, edges).with_context(|| format!("{conn}"))
}

/// Rebuilds a [`Network`] from the neurons table and the edges' `source`, `target` and
/// `weight_mantissa` columns (consumed: the target and weight columns become the rows).
pub fn network_from_tables(neurons: &Table, mut edges: Table) -> Result<Network> {
    let pop = neurons.strs("population")?;
    let n_exc = pop.iter().filter(|p| *p == "E").count();
    let n_inh = pop.len() - n_exc;
    let side = |n: usize| (n as f64).sqrt().round() as usize;
    let (exc_side, inh_side) = (side(n_exc), side(n_inh));
    if exc_side * exc_side != n_exc || inh_side * inh_side != n_inh {
        bail!("neurons table: populations of {n_exc} E and {n_inh} I are not square grids");
    }
    let direction = match neurons.column("direction")? {
        Column::OptU8(d) => d[..n_exc].to_vec(),
        _ => bail!("neurons table: column `direction` must be nullable u8"),
    };
    let sources = match edges.take("source") {
        Some(Column::U32(s)) => s,
        _ => bail!("edges table: column `source` must be uint32"),
    };
    let targets = match edges.take("target") {
        Some(Column::U32(t)) => t,
        _ => bail!("edges table: column `target` must be uint32"),
    };
    let weights = match edges.take("weight_mantissa") {
        Some(Column::I16(w)) => w,
        _ => bail!("edges table: column `weight_mantissa` must be int16"),
    };
    let synapses = Synapses::from_sorted_columns(n_exc + n_inh, &sources, targets, weights)
        .context("edges table")?;
    drop(sources);
    Ok(Network::new(
        n_exc, n_inh, exc_side, inh_side, direction, synapses,
    ))
}
