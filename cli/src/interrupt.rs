//! SIGINT and SIGTERM while `sortie` writes files (`run --out`, `fmt`): the temporary files in
//! flight are removed, then the process exits with 128 + the signal number (130 for SIGINT,
//! 143 for SIGTERM, what a shell reports for a command killed by them).
//!
//! Decisions:
//! * The handler is [`signal_hook`]'s iterator on its own thread (safe API, no `unsafe` here):
//!   the signal is only recorded by the async-signal-safe part; the cleanup runs as ordinary
//!   code on that thread.
//! * Every temporary file is created, renamed and removed while holding [`IN_FLIGHT`]'s lock,
//!   and the handler removes the registered files and exits while holding it: a file is either
//!   registered (and removed on a signal) or not created yet / already renamed into place.
//!   There is no window in which a signal leaves a temporary file behind.
//! * `run --out` writes its manifest last (see [`crate::run::write_trajectories`]): an
//!   interrupted run leaves the trajectories it had finished, no temporary file and no
//!   manifest, so the directory is visibly incomplete.
//! * The handler is installed only by the commands that write files; elsewhere the signals keep
//!   their default action. A signal ignored when `sortie` started (SIGINT of a script's
//!   background job) stays ignored (`SigIgn` of `/proc/self/status`, no `unsafe` needed).

use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, Once};

/// Temporary files created and not yet renamed or removed.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn in_flight() -> MutexGuard<'static, Vec<PathBuf>> {
    IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner())
}

/// Catch SIGINT and SIGTERM for the rest of the process (idempotent). If the handler cannot be
/// installed the signals keep their default action (the manifest-last rule still holds).
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGINT, SIGTERM};
            // A signal the parent made us ignore (a script's background job starts with SIGINT
            // ignored) stays ignored: catching it would let a Ctrl-C meant for the foreground
            // stop this run.
            let wanted: Vec<i32> = [SIGINT, SIGTERM]
                .into_iter()
                .filter(|&s| !inherited_ignore(s))
                .collect();
            if wanted.is_empty() {
                return;
            }
            let Ok(mut signals) = signal_hook::iterator::Signals::new(wanted) else {
                return;
            };
            let spawned = std::thread::Builder::new()
                .name("sortie-signals".into())
                .spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        let files = in_flight();
                        for f in files.iter() {
                            let _ = std::fs::remove_file(f);
                        }
                        // Exit with the lock held: no new temporary file can be created.
                        std::process::exit(128 + sig);
                    }
                });
            drop(spawned);
        }
    });
}

/// Whether `signal` was ignored when this process started (Linux: `SigIgn` of
/// `/proc/self/status`, bit n − 1 for signal n; elsewhere assumed not).
#[cfg(unix)]
fn inherited_ignore(signal: i32) -> bool {
    let Ok(status) = std::fs::read_to_string("/proc/self/status") else {
        return false;
    };
    status
        .lines()
        .find_map(|l| l.strip_prefix("SigIgn:"))
        .and_then(|h| u64::from_str_radix(h.trim(), 16).ok())
        .is_some_and(|mask| signal >= 1 && mask & (1u64 << (signal - 1)) != 0)
}

/// Create `tmp` exclusively (`create_new`: an existing file or a planted symbolic link makes it
/// fail) and register it for removal on a signal.
pub fn create_temp(tmp: &Path) -> io::Result<File> {
    let mut files = in_flight();
    let f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp)?;
    files.push(tmp.to_path_buf());
    Ok(f)
}

/// Rename the registered `tmp` over `dest` and forget it.
pub fn commit_temp(tmp: &Path, dest: &Path) -> io::Result<()> {
    let mut files = in_flight();
    let r = std::fs::rename(tmp, dest);
    if r.is_ok() {
        files.retain(|f| f != tmp);
    }
    r
}

/// Remove the registered `tmp` (after a failure) and forget it.
pub fn discard_temp(tmp: &Path) {
    let mut files = in_flight();
    let _ = std::fs::remove_file(tmp);
    files.retain(|f| f != tmp);
}
