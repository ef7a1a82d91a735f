//! Bringing stage instances up to date, and `aniso status`, `clean`, `status --times`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};

use super::cache::{write_atomic, Cache, Latest, LockState};
use super::graph::Graph;
use super::manifest::{artifact_hash, hash_file, slice_diff, Manifest, MANIFEST_FILE};
use super::plan::{Job, Plan};
use super::progress::{Progress, LINE_WIDTH};
use super::scheduler::{execute, Attempt};
use super::{Ctx, Stage, StageId};
use crate::config::{Loaded, Net};
use crate::text::{fit, fit_items, group_digits};

/// Test hook: `ANISO_TEST_ABORT_IN_STAGE=<stage-dir>` aborts the process after that stage has
/// written its files but before it is committed — exactly what a kill at that moment leaves.
const ABORT_HOOK: &str = "ANISO_TEST_ABORT_IN_STAGE";
/// Test hook: `ANISO_TEST_STAGE_DELAY_MS=<ms>` makes every computed stage take at least that long,
/// so tests can kill or cancel a writer while it is computing.
const DELAY_HOOK: &str = "ANISO_TEST_STAGE_DELAY_MS";
/// Where the last run's timeline is kept (for `aniso status --times`).
const LAST_RUN: &str = ".last_run.json";

pub struct Pipeline<'a> {
    cfg: &'a Loaded,
    pub graph: Graph,
    cache: Cache,
    pub progress: Progress,
}

/// How a stage was brought up to date.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    Cached,
    Computed,
}

#[derive(Clone, Debug)]
pub struct StageReport {
    pub id: StageId,
    /// Every instance this artifact serves (variants with the same key).
    pub ids: Vec<StageId>,
    pub outcome: Outcome,
    pub seconds: f64,
    pub manifest: Manifest,
    /// Seconds since the start of the run when the stage started and ended.
    pub started_s: f64,
    pub ended_s: f64,
}

/// One line of `aniso status`.
pub struct StatusLine {
    pub id: StageId,
    pub state: &'static str,
    pub why: Vec<String>,
    pub manifest: Option<Manifest>,
}

impl<'a> Pipeline<'a> {
    /// The engine for `graph`, the instances `cfg` defines (built by `crate::stages::graph`).
    pub fn new(cfg: &'a Loaded, graph: Graph, quiet: bool) -> Self {
        Pipeline {
            cfg,
            graph,
            cache: Cache::new(cfg.cache_dir()),
            progress: Progress::new(quiet),
        }
    }

    /// What `aniso all` builds.
    pub fn all_ids(&self) -> Vec<StageId> {
        self.graph.all.clone()
    }

    fn stage(&self, id: &StageId) -> Result<&dyn Stage> {
        self.graph
            .stages
            .get(id)
            .map(|s| s.as_ref())
            .ok_or_else(|| anyhow!("internal: no stage {id}"))
    }

    fn cfg_of(&self, id: &StageId) -> &Loaded {
        &self.graph.configs[&id.variant_config()]
    }

    /// Resolves CLI names: `connectivity` (every base instance of the kind), `connectivity[random]`
    /// or `connectivity.random` (one network), `spikes[random, seed 1003]` (a variant), or
    /// `sweep[anisotropy]`.
    pub fn select(&self, names: &[String]) -> Result<Vec<StageId>> {
        let mut out = Vec::new();
        for name in names {
            let (kind, rest) = match name.split_once(['[', '.']) {
                Some((k, r)) => (k.trim(), r.trim_end_matches(']')),
                None => (name.trim(), ""),
            };
            let mut parts: Vec<String> = rest
                .split(',')
                .map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "))
                .filter(|p| !p.is_empty())
                .collect();
            let net = parts.first().and_then(|p| Net::parse(p));
            if net.is_some() {
                parts.remove(0);
            }
            let variant = parts.join(", ");
            let hits: Vec<StageId> = self
                .graph
                .stages
                .keys()
                .filter(|id| id.kind.as_str() == kind)
                .filter(|id| net.is_none() || id.net == net)
                .filter(|id| id.variant.as_str() == variant)
                .copied()
                .collect();
            if hits.is_empty() {
                let kinds: Vec<&str> = self
                    .graph
                    .stages
                    .keys()
                    .map(|i| i.kind.as_str())
                    .collect::<BTreeSet<_>>()
                    .into_iter()
                    .collect();
                bail!(
                    "unknown stage `{name}`; stages are: {} (optionally with [anisotropic] or [random], \
                     and a variant such as [random, seed 1003]; `aniso status --all` lists every instance)",
                    kinds.join(", ")
                );
            }
            out.extend(hits);
        }
        Ok(out)
    }

    /// Keys every needed instance and checks the inputs outside the cache (trajectory files, …)
    /// before anything runs.
    pub fn plan(&self, targets: &[StageId]) -> Result<Plan> {
        let plan = Plan::new(&self.graph, targets)?;
        for job in &plan.jobs {
            self.stage(&job.id)?
                .preflight(self.cfg_of(&job.id))
                .with_context(|| format!("stage {}", job.id))?;
        }
        Ok(plan)
    }

    /// Brings `targets` (and their inputs) up to date.
    pub fn run(&self, targets: &[StageId]) -> Result<Vec<StageReport>> {
        let plan = self.plan(targets)?;
        self.run_plan(&plan)
    }

    pub fn run_plan(&self, plan: &Plan) -> Result<Vec<StageReport>> {
        let start = Instant::now();
        let removed = self.cache.remove_orphans()?;
        if removed > 0 && !self.progress.quiet {
            self.progress.line(&format!(
                "removed {removed} leftover temporary director{} of killed runs",
                if removed == 1 { "y" } else { "ies" }
            ));
        }
        let done: Mutex<Vec<Option<(PathBuf, Manifest)>>> = Mutex::new(vec![None; plan.jobs.len()]);
        self.progress.start_run(plan.jobs.len() as u64);
        let workers = rayon::current_num_threads();
        let run_job = |j: usize| -> Result<Attempt<StageReport>> {
            let job = &plan.jobs[j];
            let inputs: BTreeMap<StageId, (PathBuf, Manifest)> = {
                let d = done.lock().expect("results");
                job.inputs
                    .iter()
                    .map(|(id, u)| (*id, d[*u].clone().expect("inputs are done")))
                    .collect()
            };
            let started_s = start.elapsed().as_secs_f64();
            let attempt = self
                .ensure(job, plan, inputs)
                .with_context(|| format!("stage {} failed", job.id))?;
            let Attempt::Done((outcome, seconds, manifest)) = attempt else {
                return Ok(Attempt::Busy);
            };
            let dir = self.cache.artifact_dir(&job.id, &job.key);
            done.lock().expect("results")[j] = Some((dir, manifest.clone()));
            let report = StageReport {
                id: job.id,
                ids: job.ids.clone(),
                outcome,
                seconds,
                manifest,
                started_s,
                ended_s: start.elapsed().as_secs_f64(),
            };
            self.progress.stage_finished(&job.id.to_string());
            self.progress.line(&summary_line(&report));
            Ok(Attempt::Done(report))
        };
        let started = |j: usize| self.progress.stage_started(&plan.jobs[j].id.to_string());
        let result = execute(plan, workers, &run_job, &started);
        self.progress.finish_run();
        let reports = result?;
        self.write_last_run(&reports, start.elapsed().as_secs_f64())?;
        Ok(reports)
    }

    /// A job's artifact: found in the cache, or computed and committed. `Busy` when another
    /// process is computing the same key.
    fn ensure(
        &self,
        job: &Job,
        plan: &Plan,
        inputs: BTreeMap<StageId, (PathBuf, Manifest)>,
    ) -> Result<Attempt<(Outcome, f64, Manifest)>> {
        let id = &job.id;
        let corrupted = match self.cache.lookup(id, &job.key) {
            Ok(Some(manifest)) => return self.cached(job, plan, manifest),
            Ok(None) => None,
            Err(reason) => Some(reason),
        };
        let lock = match self.cache.try_lock_key(&id.dir_name(), &job.key)? {
            LockState::Busy => return Ok(Attempt::Busy),
            LockState::Unsupported => None,
            LockState::Acquired(l) => Some(l),
        };
        // Another writer may have committed between our lookup and our lock.
        if corrupted.is_none() {
            if let Ok(Some(manifest)) = self.cache.lookup(id, &job.key) {
                return self.cached(job, plan, manifest);
            }
        }
        if let Some(reason) = corrupted {
            self.progress.warn(&format!(
                "{id}: cached artifact failed verification ({reason}); recomputing"
            ));
            self.cache.discard(id, &job.key);
        }
        if lock.is_some() {
            // We hold the key: any temporary directory of it belongs to a writer that died.
            self.cache.remove_temps_of(id, &job.key);
        }
        let stage = self.stage(id)?;
        let tmp = self.cache.temp_dir(id, &job.key)?;
        let start = Instant::now();
        let mut ctx = Ctx {
            id: *id,
            key: job.key.clone(),
            version: job.version,
            cfg: self.cfg_of(id),
            slice_json: serde_json::to_string(&job.slice)?,
            tmp_dir: tmp.clone(),
            inputs,
            files: Vec::new(),
            publications: Vec::new(),
            summary: BTreeMap::new(),
            progress: &self.progress,
        };
        if let Err(e) = stage.run(&mut ctx) {
            std::fs::remove_dir_all(&tmp).ok();
            return Err(e);
        }
        if let Some(ms) = std::env::var(DELAY_HOOK).ok().and_then(|v| v.parse().ok()) {
            std::thread::sleep(std::time::Duration::from_millis(ms));
        }
        if std::env::var(ABORT_HOOK).ok().as_deref() == Some(id.dir_name().as_str()) {
            std::process::abort();
        }
        let seconds = start.elapsed().as_secs_f64();
        ctx.files.sort_by(|a, b| a.name.cmp(&b.name));
        let manifest = Manifest {
            stage: id.dir_name(),
            key: job.key.clone(),
            version: job.version,
            config_slice: job.slice.clone(),
            inputs: job
                .inputs
                .iter()
                .map(|(u, j)| (u.dir_name(), plan.jobs[*j].key.clone()))
                .collect(),
            artifact_hash: artifact_hash(&ctx.files),
            files: ctx.files,
            publications: ctx.publications,
            compute_seconds: seconds,
            summary: ctx.summary,
        };
        write_atomic(
            &tmp.join(MANIFEST_FILE),
            &serde_json::to_vec_pretty(&manifest)?,
        )?;
        let dest = self.cache.commit(id, &job.key, &tmp)?;
        drop(lock);
        // If another writer won the commit, its manifest is the one on disk.
        let manifest = Manifest::read(&dest)?;
        self.after_up_to_date(job, plan, &manifest)?;
        Ok(Attempt::Done((Outcome::Computed, seconds, manifest)))
    }

    fn cached(
        &self,
        job: &Job,
        plan: &Plan,
        manifest: Manifest,
    ) -> Result<Attempt<(Outcome, f64, Manifest)>> {
        self.after_up_to_date(job, plan, &manifest)?;
        Ok(Attempt::Done((Outcome::Cached, 0.0, manifest)))
    }

    /// Publishes the artifact's files and remembers each instance's key for `status`.
    fn after_up_to_date(&self, job: &Job, plan: &Plan, m: &Manifest) -> Result<()> {
        self.publish(&job.id, m)?;
        for id in &job.ids {
            let stage = self.stage(id)?;
            let inputs = stage
                .inputs()
                .iter()
                .map(|u| (u.to_string(), plan.jobs[plan.job_of[u]].key.clone()))
                .collect();
            self.cache.record_latest(
                id,
                &Latest {
                    key: job.key.clone(),
                    version: job.version,
                    config_slice: job.slice.clone(),
                    inputs,
                },
            )?;
        }
        Ok(())
    }

    /// Copies published files (figures, REPORT.md) out of the cache when the copy is missing or
    /// differs. Only base-config instances publish: a variant's figures would overwrite them.
    fn publish(&self, id: &StageId, m: &Manifest) -> Result<()> {
        let dir = self.cache.artifact_dir(id, &m.key);
        for p in &m.publications {
            let entry = m
                .files
                .iter()
                .find(|f| f.name == p.file)
                .ok_or_else(|| anyhow!("internal: {id} publishes unknown file {}", p.file))?;
            let dest = self.cfg.resolve(&p.to);
            if dest.exists() && hash_file(&dest)?.0 == entry.blake3 {
                continue;
            }
            let bytes = std::fs::read(dir.join(&p.file))?;
            write_atomic(&dest, &bytes)?;
        }
        Ok(())
    }

    /// The verified current artifact of each of `ids` (its directory and key), or `None` where the
    /// current key has no artifact yet. Keys are computed, nothing is run.
    pub fn current(&self, ids: &[StageId]) -> Result<Vec<Option<(PathBuf, String)>>> {
        let plan = Plan::new(&self.graph, ids)?;
        ids.iter()
            .map(|id| {
                let job = &plan.jobs[plan.job_of[id]];
                match self.cache.lookup(id, &job.key) {
                    Ok(Some(_)) => Ok(Some((self.cache.artifact_dir(&job.id, &job.key), job.key.clone()))),
                    Ok(None) => Ok(None),
                    Err(reason) => bail!("{id}: the artifact failed verification ({reason}); `aniso run {id}` recomputes it"),
                }
            })
            .collect()
    }

    /// The path of a committed artifact file of instance `id` (for readers outside a stage).
    pub fn artifact_dir(&self, plan: &Plan, id: &StageId) -> PathBuf {
        let job = &plan.jobs[plan.job_of[id]];
        self.cache.artifact_dir(&job.id, &job.key)
    }

    /// One line per instance of `targets` (and their inputs): fresh / stale / missing, and why.
    pub fn status(&self, targets: &[StageId]) -> Result<Vec<StatusLine>> {
        let plan = Plan::new(&self.graph, targets)?;
        let mut out = Vec::new();
        for (id, &j) in &plan.job_of {
            let job = &plan.jobs[j];
            let line = match self.cache.lookup(id, &job.key) {
                Ok(Some(m)) => StatusLine {
                    id: *id,
                    state: "fresh",
                    why: vec![format!("key {}", &job.key[..12])],
                    manifest: Some(m),
                },
                Err(reason) => StatusLine {
                    id: *id,
                    state: "stale",
                    why: vec![format!("artifact failed verification: {reason}")],
                    manifest: None,
                },
                Ok(None) => match self.cache.latest(id) {
                    None => StatusLine {
                        id: *id,
                        state: "missing",
                        why: vec!["never computed".into()],
                        manifest: None,
                    },
                    Some(last) => {
                        let stage = self.stage(id)?;
                        let mut why: Vec<String> = slice_diff(&last.config_slice, &job.slice)
                            .into_iter()
                            .map(|d| format!("config {d}"))
                            .collect();
                        if last.version != stage.version() {
                            why.push(format!(
                                "code version {} → {}",
                                last.version,
                                stage.version()
                            ));
                        }
                        for u in stage.inputs() {
                            let now = &plan.jobs[plan.job_of[&u]].key;
                            if last.inputs.get(&u.to_string()) != Some(now) {
                                why.push(format!("input {u} changed"));
                            }
                        }
                        if why.is_empty() {
                            why.push("artifact for the current key is missing".into());
                        }
                        StatusLine {
                            id: *id,
                            state: "stale",
                            why,
                            manifest: None,
                        }
                    }
                },
            };
            out.push(line);
        }
        Ok(out)
    }

    /// Every instance the config defines: the base run, the ensemble and every sweep.
    pub fn every_id(&self) -> Vec<StageId> {
        self.graph.stages.keys().copied().collect()
    }

    /// Removes cached artifacts: all of them, or (`stale_only`) every artifact that is not the
    /// current one of some instance the config defines (sweeps included). Temporary directories
    /// of live writers — on any host — are never touched. Returns the artifact directories removed.
    pub fn clean(&self, stale_only: bool) -> Result<usize> {
        let keep: BTreeSet<PathBuf> = if stale_only {
            let plan = Plan::new(&self.graph, &self.every_id())?;
            plan.jobs
                .iter()
                .map(|j| self.cache.artifact_dir(&j.id, &j.key))
                .collect()
        } else {
            BTreeSet::new()
        };
        self.cache.remove_orphans()?;
        let removed = self.cache.remove_artifacts_except(&keep)?;
        if !stale_only {
            std::fs::remove_dir_all(self.cache.root.join(".latest")).ok();
        }
        Ok(removed)
    }

    fn write_last_run(&self, reports: &[StageReport], wall_s: f64) -> Result<()> {
        let stages: Vec<serde_json::Value> = reports
            .iter()
            .map(|r| {
                serde_json::json!({
                    "stage": r.id.to_string(), "instances": r.ids.len(), "outcome": r.outcome,
                    "seconds": r.seconds, "started_s": r.started_s, "ended_s": r.ended_s,
                    "key": r.manifest.key,
                })
            })
            .collect();
        let log = serde_json::json!({
            "wall_s": wall_s,
            "threads": rayon::current_num_threads(),
            "host": super::cache::host_name(),
            "stages": stages,
        });
        std::fs::create_dir_all(&self.cache.root)?;
        write_atomic(
            &self.cache.root.join(LAST_RUN),
            &serde_json::to_vec_pretty(&log)?,
        )
    }

    /// Where the last run's time went, per stage, longest first (from its log and manifests).
    pub fn times(&self) -> Result<Vec<String>> {
        let path = self.cache.root.join(LAST_RUN);
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "no run recorded in {} yet (`aniso all` writes it)",
                self.cache.root.display()
            )
        })?;
        let log: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("{} is not valid JSON", path.display()))?;
        let mut rows: Vec<(String, String, f64, f64)> = log["stages"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|s| {
                (
                    s["stage"].as_str().unwrap_or("?").to_string(),
                    s["outcome"].as_str().unwrap_or("?").to_string(),
                    s["seconds"].as_f64().unwrap_or(0.0),
                    s["started_s"].as_f64().unwrap_or(0.0),
                )
            })
            .collect();
        rows.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
        let total: f64 = rows.iter().map(|r| r.2).sum();
        let wall = log["wall_s"].as_f64().unwrap_or(f64::NAN);
        let mut out = vec![format!(
            "last run: {wall:.1} s wall on {} thread(s), {total:.1} s of stage time, {} stages",
            log["threads"].as_u64().unwrap_or(0),
            rows.len()
        )];
        out.push(format!(
            "{:<48} {:>9} {:>7} {:>9}",
            "stage", "seconds", "share", "start s"
        ));
        for (stage, outcome, secs, start) in rows {
            let share = if total > 0.0 {
                100.0 * secs / total
            } else {
                0.0
            };
            out.push(if outcome == "cached" {
                format!(
                    "{:<48} {:>9} {:>7} {start:>9.1}",
                    fit(&stage, 48),
                    "cached",
                    ""
                )
            } else {
                format!(
                    "{:<48} {secs:>9.2} {share:>6.1}% {start:>9.1}",
                    fit(&stage, 48)
                )
            });
        }
        Ok(out)
    }
}

/// The run's last line: how many stages were computed, or that everything was cached.
pub fn closing_line(reports: &[StageReport]) -> String {
    let computed = reports
        .iter()
        .filter(|r| r.outcome == Outcome::Computed)
        .count();
    if computed == 0 {
        format!("all {} stages cached, nothing to do", reports.len())
    } else {
        format!("{computed} of {} stages computed", reports.len())
    }
}

/// `spikes[random, seed 1003]   computed in 0.72 s   E rate 0.1453, pool rate 0.1960` — at most
/// [`LINE_WIDTH`] columns; the full detail is in the manifest and `aniso status --verbose`.
pub fn summary_line(r: &StageReport) -> String {
    let mut name = r.id.to_string();
    if r.ids.len() > 1 {
        name.push_str(&format!(" (+{})", r.ids.len() - 1));
    }
    let what = match r.outcome {
        Outcome::Cached => "cached".to_string(),
        Outcome::Computed => format!("computed in {:.2} s", r.seconds),
    };
    let notes: Vec<String> = r
        .manifest
        .summary
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    // Names of sweep instances are long; keep them whole and give the notes what is left: every
    // note that fits whole, the others counted (`aniso status --verbose` shows them all).
    let head = format!("{:<40} {:<19}", fit(&name, 60), what);
    fit_items(&head, &notes, LINE_WIDTH)
}

/// Every file of an artifact with its rows, and its notes (for `status --verbose`).
pub fn detail_lines(m: &Manifest) -> Vec<String> {
    let mut out: Vec<String> = m
        .files
        .iter()
        .map(|f| match f.rows {
            Some(n) => format!(
                "    {} — {} rows, {} bytes",
                f.name,
                group_digits(n),
                group_digits(f.bytes)
            ),
            None => format!("    {} — {} bytes", f.name, group_digits(f.bytes)),
        })
        .collect();
    out.extend(m.summary.iter().map(|(k, v)| format!("    {k}: {v}")));
    out.push(format!("    computed in {:.2} s", m.compute_seconds));
    out
}
