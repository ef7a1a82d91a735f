//! From target instances to *jobs*: every needed instance gets its key before anything runs, and
//! instances with the same key (the same stage, slice and inputs in different variants) become one
//! job. Jobs carry a priority for the scheduler: their own expected cost plus that of the longest
//! chain of jobs waiting on them, so long chains (spikes → read-out) start first.

use std::collections::{BTreeMap, HashMap};

use anyhow::{anyhow, bail, Context, Result};

use super::graph::Graph;
use super::manifest::stage_key;
use super::StageId;

pub struct Job {
    /// The instance that runs (the first of `ids`); the others share its artifact.
    pub id: StageId,
    pub ids: Vec<StageId>,
    pub key: String,
    pub version: u32,
    pub slice: serde_json::Value,
    /// The representative's declared inputs and the job computing each.
    pub inputs: Vec<(StageId, usize)>,
    pub priority: f64,
}

pub struct Plan {
    pub jobs: Vec<Job>,
    pub job_of: BTreeMap<StageId, usize>,
}

impl Plan {
    /// `targets` and everything they depend on, keyed and deduplicated.
    pub fn new(graph: &Graph, targets: &[StageId]) -> Result<Plan> {
        let order = topological(graph, targets)?;
        let mut keys: BTreeMap<StageId, String> = BTreeMap::new();
        let mut jobs: Vec<Job> = Vec::new();
        let mut job_of: BTreeMap<StageId, usize> = BTreeMap::new();
        let mut by_key: HashMap<(String, String), usize> = HashMap::new();
        for id in order {
            let stage = &graph.stages[&id];
            let cfg = &graph.configs[&id.variant_config()];
            let slice = stage
                .config_slice(cfg)
                .with_context(|| format!("stage {id}"))?;
            let inputs: Vec<StageId> = stage.inputs();
            let input_keys: Vec<(String, String)> = inputs
                .iter()
                .map(|u| (u.dir_name(), keys[u].clone()))
                .collect();
            let key = stage_key(&id.dir_name(), stage.version(), &slice, &input_keys);
            keys.insert(id, key.clone());
            let j = *by_key
                .entry((id.dir_name(), key.clone()))
                .or_insert_with(|| {
                    jobs.push(Job {
                        id,
                        ids: Vec::new(),
                        key,
                        version: stage.version(),
                        slice,
                        inputs: inputs.iter().map(|u| (*u, job_of[u])).collect(),
                        priority: 0.0,
                    });
                    jobs.len() - 1
                });
            jobs[j].ids.push(id);
            job_of.insert(id, j);
        }
        // Jobs are in topological order, so one backward pass gives every job its upward rank.
        let mut plan = Plan { jobs, job_of };
        let dependents = plan.dependents();
        for j in (0..plan.jobs.len()).rev() {
            let after = dependents[j]
                .iter()
                .map(|&d| plan.jobs[d].priority)
                .fold(0.0, f64::max);
            plan.jobs[j].priority = graph.stages[&plan.jobs[j].id].expected_seconds() + after;
        }
        Ok(plan)
    }

    /// Jobs that wait on `j`.
    pub fn dependents(&self) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new(); self.jobs.len()];
        for (j, job) in self.jobs.iter().enumerate() {
            let mut ups: Vec<usize> = job.inputs.iter().map(|&(_, u)| u).collect();
            ups.sort();
            ups.dedup();
            for u in ups {
                out[u].push(j);
            }
        }
        out
    }
}

/// Every instance `targets` need, inputs before the instances that read them.
fn topological(graph: &Graph, targets: &[StageId]) -> Result<Vec<StageId>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Open,
        Done,
    }
    let mut marks: BTreeMap<StageId, Mark> = BTreeMap::new();
    let mut order = Vec::new();
    // Iterative DFS (sweeps make deep and wide graphs); post-order gives inputs first.
    for &t in targets {
        let mut stack: Vec<(StageId, bool)> = vec![(t, false)];
        while let Some((id, expanded)) = stack.pop() {
            if expanded {
                marks.insert(id, Mark::Done);
                order.push(id);
                continue;
            }
            match marks.get(&id) {
                Some(Mark::Done) => continue,
                Some(Mark::Open) => bail!("internal: stage graph has a cycle at {id}"),
                None => {}
            }
            let stage = graph
                .stages
                .get(&id)
                .ok_or_else(|| anyhow!("internal: no stage {id}"))?;
            marks.insert(id, Mark::Open);
            stack.push((id, true));
            for up in stage.inputs().into_iter().rev() {
                match marks.get(&up) {
                    Some(Mark::Done) => {}
                    Some(Mark::Open) => bail!("internal: stage graph has a cycle at {up}"),
                    None => stack.push((up, false)),
                }
            }
        }
    }
    Ok(order)
}
