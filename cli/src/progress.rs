//! Progress on stderr for work that can take more than a second: an indicatif bar over counted
//! work (the runs of `sortie sweep` and `check --runs`, the files of `sortie check A B …`) or a
//! spinner with the elapsed time over one long job (a flight, a `predict` block).
//!
//! A bar is drawn only when stderr is a terminal and `--quiet` was not given; otherwise nothing
//! at all is written (pipes, CI logs and redirected stderr stay byte-for-byte what they were).
//! It appears only once the work has run for [`DELAY`] (so quick commands never flash one) and
//! is cleared when the work ends, before the command prints its results.
//!
//! Use:
//!
//! ```text
//! let progress = crate::progress::Progress::bar(runs.len() as u64, "runs");
//! runs.par_iter().for_each(|r| { fly(r); progress.tick(); });   // Sync: tick from any thread
//! progress.finish();                                             // or let it drop
//! let spin = crate::progress::Progress::spinner(format!("flying {}", plan.name));
//! ```
//!
//! Anything printed to stderr while a bar is shown must go through [`Progress::suspend`], which
//! hides the bar, runs the closure and redraws it (`check.rs` does this for each file's
//! diagnostics); a spinner is dropped before the job's own error messages are printed.
//!
//! Tests: `cli/tests/progress.rs` (silent through a pipe, drawn on a pseudo-terminal made by
//! util-linux `script`, silenced by `--quiet`).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How long work runs before its bar appears. `SORTIE_PROGRESS_DELAY_MS` overrides it (the
/// pseudo-terminal test sets 0 so that a short sweep shows its bar).
pub const DELAY: Duration = Duration::from_millis(1000);

static QUIET: AtomicBool = AtomicBool::new(false);

/// `--quiet`: no progress output for the rest of the process.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether a bar would be drawn now: stderr is a terminal and `--quiet` was not given.
pub fn enabled() -> bool {
    !QUIET.load(Ordering::Relaxed) && std::io::stderr().is_terminal()
}

fn delay() -> Duration {
    std::env::var("SORTIE_PROGRESS_DELAY_MS")
        .ok()
        .and_then(|s| s.parse().ok())
        .map(Duration::from_millis)
        .unwrap_or(DELAY)
}

/// A bar or spinner on stderr (or nothing; see the module docs). Clears itself on drop.
#[derive(Debug)]
pub struct Progress {
    bar: ProgressBar,
    /// Set when the work ends; the thread that reveals the bar after [`DELAY`] then does nothing.
    done: Arc<Mutex<bool>>,
}

impl Progress {
    /// A bar over `total` units of work named `unit` (`runs`, `files`), with count, rate and ETA.
    /// Work of one unit or less gets no bar.
    pub fn bar(total: u64, unit: &str) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        let template = format!(
            "{{spinner}} [{{bar:30}}] {{pos}}/{{len}} {unit} {{msg}} ({{elapsed}}, ETA {{eta}})"
        );
        if let Ok(style) = ProgressStyle::with_template(&template) {
            bar.set_style(style.progress_chars("#>-"));
        }
        Progress::start(bar, total > 1, false)
    }

    /// `Progress::bar(total, "runs")`, the bar `sortie sweep` had before this module.
    pub fn new(total: u64) -> Progress {
        Progress::bar(total, "runs")
    }

    /// A spinner with `message` and the elapsed time, for one job with no count (a flight).
    pub fn spinner(message: impl Into<String>) -> Progress {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
            bar.set_style(style);
        }
        bar.set_message(message.into());
        Progress::start(bar, true, true)
    }

    fn start(bar: ProgressBar, wanted: bool, steady: bool) -> Progress {
        let done = Arc::new(Mutex::new(false));
        if wanted && enabled() {
            let (bar, done) = (bar.clone(), done.clone());
            // Detached: it sleeps at most DELAY and never keeps the process alive.
            std::thread::spawn(move || {
                std::thread::sleep(delay());
                let done = done.lock().unwrap_or_else(|e| e.into_inner());
                if !*done {
                    bar.set_draw_target(ProgressDrawTarget::stderr());
                    if steady {
                        bar.enable_steady_tick(Duration::from_millis(120));
                    } else {
                        bar.tick();
                    }
                }
            });
        }
        Progress { bar, done }
    }

    /// One unit done (safe from any thread).
    pub fn tick(&self) {
        self.bar.inc(1);
    }

    /// The text after the count (e.g. the file being checked).
    pub fn set_message(&self, message: impl Into<String>) {
        self.bar.set_message(message.into());
    }

    /// Hide the bar while `f` writes to stderr, then redraw it.
    pub fn suspend<R>(&self, f: impl FnOnce() -> R) -> R {
        self.bar.suspend(f)
    }

    /// The work is over: clear the bar (also done on drop).
    pub fn finish(self) {}
}

impl Drop for Progress {
    fn drop(&mut self) {
        let mut done = self.done.lock().unwrap_or_else(|e| e.into_inner());
        *done = true;
        self.bar.finish_and_clear();
    }
}
