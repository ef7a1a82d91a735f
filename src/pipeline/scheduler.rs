//! Runs a [`Plan`]'s jobs on a fixed number of workers: a job starts as soon as its own inputs
//! are done (not when a whole depth level is), and an idle worker takes the ready job with the
//! highest priority. A job another process is computing is parked and retried, so a worker never
//! blocks on it while other work is ready.

use std::sync::{Condvar, Mutex};
use std::time::{Duration, Instant};

use anyhow::Result;

use super::plan::Plan;

/// What running one job gave.
pub enum Attempt<R> {
    Done(R),
    /// Another process holds the job's key; try again later.
    Busy,
}

#[derive(Clone, Copy, PartialEq)]
enum State {
    Blocked,
    Ready,
    Parked(Instant),
    Running,
    Done,
    Failed,
}

struct Shared<R> {
    state: Vec<State>,
    waiting_inputs: Vec<usize>,
    results: Vec<Option<R>>,
    error: Option<anyhow::Error>,
    finished: usize,
    parked_rounds: Vec<u32>,
}

/// Runs every job of `plan` with `workers` threads. `run` is called with a job index once all
/// its inputs are done; `started`/`finished` observe progress. Stops starting new jobs after the
/// first error and returns it once running jobs have ended.
pub fn execute<R: Send>(
    plan: &Plan,
    workers: usize,
    run: &(dyn Fn(usize) -> Result<Attempt<R>> + Sync),
    started: &(dyn Fn(usize) + Sync),
) -> Result<Vec<R>> {
    let n = plan.jobs.len();
    let dependents = plan.dependents();
    let mut waiting_inputs = vec![0; n];
    for (j, deps) in dependents.iter().enumerate() {
        let _ = j;
        for &d in deps {
            waiting_inputs[d] += 1;
        }
    }
    let state = waiting_inputs
        .iter()
        .map(|&w| if w == 0 { State::Ready } else { State::Blocked })
        .collect();
    let shared = Mutex::new(Shared {
        state,
        waiting_inputs,
        results: (0..n).map(|_| None).collect(),
        error: None,
        finished: 0,
        parked_rounds: vec![0; n],
    });
    let wake = Condvar::new();

    let worker = || loop {
        let job = {
            let mut s = shared.lock().expect("scheduler state");
            loop {
                if s.finished == n || (s.error.is_some() && !s.state.contains(&State::Running)) {
                    break None;
                }
                let now = Instant::now();
                let pick = (s.error.is_none())
                    .then(|| {
                        (0..n)
                            .filter(|&j| match s.state[j] {
                                State::Ready => true,
                                State::Parked(t) => t <= now,
                                _ => false,
                            })
                            .max_by(|&a, &b| {
                                plan.jobs[a]
                                    .priority
                                    .total_cmp(&plan.jobs[b].priority)
                                    .then(b.cmp(&a))
                            })
                    })
                    .flatten();
                if let Some(j) = pick {
                    s.state[j] = State::Running;
                    break Some(j);
                }
                let next_retry = s
                    .state
                    .iter()
                    .filter_map(|st| match st {
                        State::Parked(t) => Some(*t),
                        _ => None,
                    })
                    .min();
                s = match next_retry {
                    Some(t) => {
                        wake.wait_timeout(s, t.saturating_duration_since(now))
                            .expect("scheduler state")
                            .0
                    }
                    None => wake.wait(s).expect("scheduler state"),
                };
            }
        };
        let Some(j) = job else { break };
        started(j);
        let outcome = run(j);
        let mut s = shared.lock().expect("scheduler state");
        match outcome {
            Ok(Attempt::Done(r)) => {
                s.state[j] = State::Done;
                s.results[j] = Some(r);
                s.finished += 1;
                for &d in &dependents[j] {
                    s.waiting_inputs[d] -= 1;
                    if s.waiting_inputs[d] == 0 {
                        s.state[d] = State::Ready;
                    }
                }
            }
            Ok(Attempt::Busy) => {
                // Back off from 0.2 s to 2 s while the other process computes.
                s.parked_rounds[j] += 1;
                let wait = Duration::from_millis((200 * s.parked_rounds[j] as u64).min(2000));
                s.state[j] = State::Parked(Instant::now() + wait);
            }
            Err(e) => {
                s.state[j] = State::Failed;
                s.finished += 1;
                if s.error.is_none() {
                    s.error = Some(e);
                }
            }
        }
        wake.notify_all();
    };
    std::thread::scope(|scope| {
        for _ in 0..workers.max(1) {
            scope.spawn(worker);
        }
    });
    let s = shared.into_inner().expect("scheduler state");
    if let Some(e) = s.error {
        return Err(e);
    }
    Ok(s.results
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect())
}
