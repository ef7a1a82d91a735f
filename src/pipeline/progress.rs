//! What a run shows: one line per stage within 100 columns, progress bars for long stages, and
//! (on a terminal) a status line with the stages running right now.

use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Width of a summary line: one line per stage on an ordinary terminal.
pub const LINE_WIDTH: usize = 100;

pub struct Progress {
    pub quiet: bool,
    multi: MultiProgress,
    overall: Mutex<Option<ProgressBar>>,
    running: Mutex<Vec<(String, Instant)>>,
}

impl Progress {
    pub fn new(quiet: bool) -> Self {
        let multi = if quiet {
            MultiProgress::with_draw_target(ProgressDrawTarget::hidden())
        } else {
            // indicatif draws nothing when stderr is not a terminal, so logs stay clean in CI.
            MultiProgress::with_draw_target(ProgressDrawTarget::stderr())
        };
        Progress {
            quiet,
            multi,
            overall: Mutex::new(None),
            running: Mutex::new(Vec::new()),
        }
    }

    pub fn bar(&self, len: u64, label: &str) -> ProgressBar {
        let pb = self.multi.add(ProgressBar::new(len));
        pb.set_style(
            ProgressStyle::with_template("{prefix:.bold} [{bar:30}] {pos}/{len} {msg} ({elapsed})")
                .expect("valid template")
                .progress_chars("=> "),
        );
        pb.set_prefix(label.to_string());
        pb.enable_steady_tick(Duration::from_millis(200));
        pb
    }

    /// Starts the run's status line: stages done of `total`, and what is running.
    pub fn start_run(&self, total: u64) {
        let pb = self.multi.add(ProgressBar::new(total));
        pb.set_style(
            ProgressStyle::with_template("[{elapsed_precise}] {pos}/{len} stages · {wide_msg}")
                .expect("valid template"),
        );
        pb.enable_steady_tick(Duration::from_millis(500));
        *self.overall.lock().expect("progress") = Some(pb);
    }

    pub fn stage_started(&self, name: &str) {
        let mut r = self.running.lock().expect("progress");
        r.push((name.to_string(), Instant::now()));
        self.show_running(&r);
    }

    pub fn stage_finished(&self, name: &str) {
        let mut r = self.running.lock().expect("progress");
        if let Some(i) = r.iter().position(|(n, _)| n == name) {
            r.remove(i);
        }
        self.show_running(&r);
        if let Some(pb) = self.overall.lock().expect("progress").as_ref() {
            pb.inc(1);
        }
    }

    fn show_running(&self, running: &[(String, Instant)]) {
        if let Some(pb) = self.overall.lock().expect("progress").as_ref() {
            let names: Vec<String> = running
                .iter()
                .map(|(n, t)| format!("{n} {}s", t.elapsed().as_secs()))
                .collect();
            pb.set_message(format!("running: {}", names.join(", ")));
        }
    }

    pub fn finish_run(&self) {
        if let Some(pb) = self.overall.lock().expect("progress").take() {
            pb.finish_and_clear();
        }
    }

    /// A line on stdout (unless `--quiet`) that does not tear the progress bars.
    pub fn line(&self, text: &str) {
        if !self.quiet {
            self.multi.suspend(|| println!("{text}"));
        }
    }

    /// A warning on stderr, shown even with `--quiet`.
    pub fn warn(&self, text: &str) {
        self.multi.suspend(|| eprintln!("warning: {text}"));
    }
}
