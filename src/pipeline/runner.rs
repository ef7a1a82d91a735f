//! Planning and running stages, and `aniso status`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;

use super::cache::{write_atomic, Cache};
use super::manifest::{artifact_hash, hash_file, slice_diff, stage_key, Manifest, MANIFEST_FILE};
use super::progress::Progress;
use super::{registry, Ctx, Stage, StageId};
use crate::config::Loaded;

/// Test hook: `ANISO_TEST_ABORT_IN_STAGE=<stage-dir>` aborts the process after that stage has
/// written its files but before it is committed — exactly what a kill at that moment leaves.
const ABORT_HOOK: &str = "ANISO_TEST_ABORT_IN_STAGE";

pub struct Pipeline<'a> {
    cfg: &'a Loaded,
    stages: Vec<Box<dyn Stage>>,
    cache: Cache,
    pub progress: Progress,
}

/// How a stage was brought up to date.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    Cached,
    Computed,
}

#[derive(Clone, Debug)]
pub struct StageReport {
    pub id: StageId,
    pub outcome: Outcome,
    pub seconds: f64,
    pub manifest: Manifest,
}

impl<'a> Pipeline<'a> {
    pub fn new(cfg: &'a Loaded, quiet: bool) -> Result<Self> {
        Ok(Pipeline {
            cfg,
            stages: registry::stages(cfg)?,
            cache: Cache::new(cfg.cache_dir()),
            progress: Progress::new(quiet),
        })
    }

    pub fn stage_ids(&self) -> Vec<StageId> {
        self.stages.iter().map(|s| s.id()).collect()
    }

    fn stage(&self, id: &StageId) -> Result<&dyn Stage> {
        self.stages
            .iter()
            .find(|s| s.id() == *id)
            .map(|s| s.as_ref())
            .ok_or_else(|| anyhow!("internal: no stage {id}"))
    }

    /// Resolves CLI names: `connectivity` (every instance of the kind), `connectivity[random]`
    /// or `connectivity.random` (one network).
    pub fn select(&self, names: &[String]) -> Result<Vec<StageId>> {
        let all = self.stage_ids();
        let mut out = Vec::new();
        for name in names {
            let norm = name.replace(['[', '.'], " ").replace(']', "");
            let mut parts = norm.split_whitespace();
            let kind = parts.next().unwrap_or("");
            let net = parts.next();
            let hits: Vec<StageId> = all
                .iter()
                .filter(|id| id.kind.as_str() == kind && id.seed.is_none())
                .filter(|id| net.is_none_or(|n| id.net.map(|x| x.as_str()) == Some(n)))
                .copied()
                .collect();
            if hits.is_empty() {
                let mut kinds: Vec<&str> = all.iter().map(|i| i.kind.as_str()).collect();
                kinds.dedup();
                bail!("unknown stage `{name}`; stages are: {} (optionally with [anisotropic] or [random])", kinds.join(", "));
            }
            out.extend(hits);
        }
        Ok(out)
    }

    /// `targets` and everything upstream of them, grouped into levels: every stage's inputs are
    /// in earlier levels, so the stages of one level can run in parallel.
    pub fn levels(&self, targets: &[StageId]) -> Result<Vec<Vec<StageId>>> {
        let mut needed = BTreeSet::new();
        let mut todo: Vec<StageId> = targets.to_vec();
        while let Some(id) = todo.pop() {
            if needed.insert(id) {
                todo.extend(self.stage(&id)?.inputs());
            }
        }
        let mut depth: BTreeMap<StageId, usize> = BTreeMap::new();
        fn depth_of(
            p: &Pipeline,
            id: StageId,
            memo: &mut BTreeMap<StageId, usize>,
            guard: usize,
        ) -> Result<usize> {
            if let Some(&d) = memo.get(&id) {
                return Ok(d);
            }
            if guard > 64 {
                bail!("internal: stage graph has a cycle at {id}");
            }
            let mut d = 0;
            for up in p.stage(&id)?.inputs() {
                d = d.max(depth_of(p, up, memo, guard + 1)? + 1);
            }
            memo.insert(id, d);
            Ok(d)
        }
        let mut levels: Vec<Vec<StageId>> = Vec::new();
        for id in &needed {
            let d = depth_of(self, *id, &mut depth, 0)?;
            if levels.len() <= d {
                levels.resize(d + 1, Vec::new());
            }
            levels[d].push(*id);
        }
        Ok(levels)
    }

    /// Brings `targets` (and their inputs) up to date.
    pub fn run(&self, targets: &[StageId]) -> Result<Vec<StageReport>> {
        let _lock = self.cache.lock(self.progress.quiet)?;
        self.cache.remove_orphans()?;
        let done: Mutex<BTreeMap<StageId, (PathBuf, Manifest)>> = Mutex::new(BTreeMap::new());
        let mut reports = Vec::new();
        for level in self.levels(targets)? {
            let results: Vec<Result<StageReport>> = level
                .par_iter()
                .map(|id| {
                    let inputs = {
                        let d = done.lock().expect("lock");
                        self.stage(id)?
                            .inputs()
                            .iter()
                            .map(|u| (*u, d[u].clone()))
                            .collect()
                    };
                    let r = self
                        .ensure(id, inputs)
                        .with_context(|| format!("stage {id} failed"))?;
                    let dir = self.cache.artifact_dir(id, &r.manifest.key);
                    done.lock()
                        .expect("lock")
                        .insert(*id, (dir, r.manifest.clone()));
                    self.progress.line(&summary_line(&r));
                    Ok(r)
                })
                .collect();
            for r in results {
                reports.push(r?);
            }
        }
        Ok(reports)
    }

    fn key_of(
        &self,
        stage: &dyn Stage,
        inputs: &BTreeMap<StageId, (PathBuf, Manifest)>,
    ) -> Result<(serde_json::Value, BTreeMap<String, String>, String)> {
        let slice = stage.config_slice(self.cfg)?;
        let hashes: BTreeMap<String, String> = inputs
            .iter()
            .map(|(id, (_, m))| (id.to_string(), m.artifact_hash.clone()))
            .collect();
        let key = stage_key(&stage.id().to_string(), stage.version(), &slice, &hashes);
        Ok((slice, hashes, key))
    }

    fn ensure(
        &self,
        id: &StageId,
        inputs: BTreeMap<StageId, (PathBuf, Manifest)>,
    ) -> Result<StageReport> {
        let stage = self.stage(id)?;
        let (slice, hashes, key) = self.key_of(stage, &inputs)?;
        match self.cache.lookup(id, &key) {
            Ok(Some(manifest)) => {
                self.publish(id, &manifest)?;
                return Ok(StageReport {
                    id: *id,
                    outcome: Outcome::Cached,
                    seconds: 0.0,
                    manifest,
                });
            }
            Ok(None) => {}
            Err(reason) => self.progress.warn(&format!(
                "{id}: cached artifact failed verification ({reason}); recomputing"
            )),
        }
        let tmp = self.cache.temp_dir(id, &key)?;
        let start = Instant::now();
        let mut ctx = Ctx {
            id: *id,
            key: key.clone(),
            version: stage.version(),
            cfg: self.cfg,
            slice_json: serde_json::to_string(&slice)?,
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
        if std::env::var(ABORT_HOOK).ok().as_deref() == Some(id.dir_name().as_str()) {
            std::process::abort();
        }
        let seconds = start.elapsed().as_secs_f64();
        ctx.files.sort_by(|a, b| a.name.cmp(&b.name));
        let manifest = Manifest {
            stage: id.to_string(),
            key: key.clone(),
            version: stage.version(),
            config_slice: slice,
            inputs: hashes,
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
        self.cache.commit(id, &key, &tmp, &manifest)?;
        self.publish(id, &manifest)?;
        Ok(StageReport {
            id: *id,
            outcome: Outcome::Computed,
            seconds,
            manifest,
        })
    }

    /// Copies published files (figures, REPORT.md) out of the cache when the copy is missing or differs.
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

    /// One line per stage: fresh / stale / missing, and why.
    pub fn status(&self) -> Result<Vec<(StageId, String, Vec<String>)>> {
        let mut fresh: BTreeMap<StageId, (PathBuf, Manifest)> = BTreeMap::new();
        let mut out = Vec::new();
        for level in self.levels(&self.stage_ids())? {
            for id in level {
                let stage = self.stage(&id)?;
                let ups = stage.inputs();
                let not_fresh: Vec<String> = ups
                    .iter()
                    .filter(|u| !fresh.contains_key(u))
                    .map(|u| u.to_string())
                    .collect();
                if !not_fresh.is_empty() {
                    let why = vec![format!("input not fresh: {}", not_fresh.join(", "))];
                    let state = if self.cache.latest(&id).is_some() {
                        "stale"
                    } else {
                        "missing"
                    };
                    out.push((id, state.to_string(), why));
                    continue;
                }
                let inputs: BTreeMap<StageId, (PathBuf, Manifest)> =
                    ups.iter().map(|u| (*u, fresh[u].clone())).collect();
                let (slice, hashes, key) = self.key_of(stage, &inputs)?;
                match self.cache.lookup(&id, &key) {
                    Ok(Some(m)) => {
                        fresh.insert(id, (self.cache.artifact_dir(&id, &key), m));
                        out.push((id, "fresh".into(), vec![format!("key {}", &key[..12])]));
                    }
                    Err(reason) => out.push((
                        id,
                        "stale".into(),
                        vec![format!("artifact failed verification: {reason}")],
                    )),
                    Ok(None) => match self.cache.latest(&id) {
                        None => out.push((id, "missing".into(), vec!["never computed".into()])),
                        Some(last) => {
                            let mut why: Vec<String> = slice_diff(&last.config_slice, &slice)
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
                            for (name, h) in &hashes {
                                if last.inputs.get(name) != Some(h) {
                                    why.push(format!("input {name} changed"));
                                }
                            }
                            if why.is_empty() {
                                why.push("artifact for the current key is missing".into());
                            }
                            out.push((id, "stale".into(), why));
                        }
                    },
                }
            }
        }
        Ok(out)
    }
}

fn summary_line(r: &StageReport) -> String {
    let what = match r.outcome {
        Outcome::Cached => "cached".to_string(),
        Outcome::Computed => format!("computed in {:.2} s", r.seconds),
    };
    let files: Vec<String> = r
        .manifest
        .files
        .iter()
        .filter_map(|f| {
            f.rows
                .map(|n| format!("{} {} rows", f.name, group_digits(n)))
        })
        .collect();
    let notes: Vec<String> = r
        .manifest
        .summary
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    let mut detail = files;
    detail.extend(notes);
    format!(
        "{:<38} {:<20} {}",
        r.id.to_string(),
        what,
        detail.join(", ")
    )
}

pub fn group_digits(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

impl Pipeline<'_> {
    /// Removes cached artifacts: all of them, or (`stale_only`) every artifact that is not the
    /// current, verified one of its stage. Returns how many artifact directories were removed.
    pub fn clean(&self, stale_only: bool) -> Result<usize> {
        let keep: BTreeSet<PathBuf> = if stale_only {
            self.status()?
                .into_iter()
                .filter(|(_, state, _)| state == "fresh")
                .filter_map(|(id, _, _)| {
                    self.cache
                        .latest(&id)
                        .map(|m| self.cache.artifact_dir(&id, &m.key))
                })
                .collect()
        } else {
            BTreeSet::new()
        };
        let _lock = self.cache.lock(self.progress.quiet)?;
        let mut removed = 0;
        let Ok(stages) = std::fs::read_dir(&self.cache.root) else {
            return Ok(0);
        };
        for stage in stages.flatten().filter(|e| e.path().is_dir()) {
            for entry in std::fs::read_dir(stage.path())?.flatten() {
                let path = entry.path();
                if path.is_dir() && !keep.contains(&path) {
                    std::fs::remove_dir_all(&path)
                        .with_context(|| format!("cannot remove {}", path.display()))?;
                    removed += 1;
                }
            }
            if !stale_only {
                std::fs::remove_dir_all(stage.path()).ok();
            }
        }
        Ok(removed)
    }
}
