//! Progress bars for long stages and the one summary line every stage prints.

use std::time::Duration;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

pub struct Progress {
    pub quiet: bool,
    multi: MultiProgress,
}

impl Progress {
    pub fn new(quiet: bool) -> Self {
        let multi = if quiet {
            MultiProgress::with_draw_target(ProgressDrawTarget::hidden())
        } else {
            // indicatif draws nothing when stderr is not a terminal, so logs stay clean in CI.
            MultiProgress::with_draw_target(ProgressDrawTarget::stderr())
        };
        Progress { quiet, multi }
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
