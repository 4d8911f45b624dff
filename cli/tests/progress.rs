//! The progress bar (`cli/src/progress.rs`) through the real binary: nothing on stderr when it
//! is not a terminal, a bar on a pseudo-terminal, nothing there with `--quiet`.
//!
//! The pseudo-terminal is util-linux `script` (Debian's `bsdutils`, an essential package):
//! `script -qec CMD /dev/null` runs CMD with its stdin, stdout and stderr on a new pty and copies
//! what it writes to our stdout. `SORTIE_PROGRESS_DELAY_MS=0` lets the bar appear at once instead
//! of after a second, so a short sweep shows it.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sortie-progress-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The commands whose work is counted, with what their bar shows: a sweep (4 runs), a Monte
/// Carlo check (4 runs) and a check of two files.
fn commands(out: &Path) -> Vec<(Vec<String>, &'static str)> {
    let spec = |name: &str| root().join("specs").join(name).display().to_string();
    let o = out.join("sweep.csv").display().to_string();
    let owned = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    vec![
        (
            owned(&[
                "sweep",
                &spec("demo.mission"),
                "--set",
                "map.fr=0.004/km^2,0.005/km^2",
                "--seeds",
                "2",
                "-o",
                &o,
            ]),
            "/4 runs",
        ),
        (
            owned(&["check", &spec("demo-uncertain.mission"), "--runs", "4"]),
            "/4 runs",
        ),
        (
            owned(&["check", &spec("demo.mission"), &spec("ch4-tps.mission")]),
            "/2 files",
        ),
    ]
}

/// stderr is a pipe: the bar never draws, not even with no delay.
#[test]
fn no_bar_when_stderr_is_not_a_terminal() {
    let dir = scratch("pipe");
    for (args, shown) in commands(&dir) {
        let o = Command::new(env!("CARGO_BIN_EXE_sortie"))
            .args(&args)
            .env("SORTIE_PROGRESS_DELAY_MS", "0")
            .stdin(Stdio::null())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.code().is_some_and(|c| c <= 1), "{args:?}: {err}");
        assert!(
            !err.contains(shown) && !err.contains('\r') && !err.contains('\u{1b}'),
            "{args:?} wrote progress to a pipe: {err:?}"
        );
    }
}

/// Run `sortie args` on a pseudo-terminal; what the terminal showed.
fn on_pty(args: &[String]) -> String {
    let mut cmd = format!("'{}'", env!("CARGO_BIN_EXE_sortie"));
    for a in args {
        cmd.push_str(&format!(" '{a}'"));
    }
    // stdout to /dev/null so only stderr (the bar) reaches the terminal.
    cmd.push_str(" >/dev/null");
    let o = Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .env("SORTIE_PROGRESS_DELAY_MS", "0")
        .env("TERM", "xterm")
        .stdin(Stdio::null())
        .output()
        .expect("util-linux `script` (package bsdutils) makes the pseudo-terminal");
    assert!(
        o.status.success() || o.status.code() == Some(1),
        "script {cmd}: {:?} {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn a_bar_on_a_terminal_and_none_with_quiet() {
    let dir = scratch("pty");
    for (args, bar) in commands(&dir) {
        let shown = on_pty(&args);
        assert!(
            shown.contains(bar) && shown.contains('['),
            "{args:?}: no bar on the terminal: {shown:?}"
        );
        let mut quiet = args.clone();
        quiet.push("--quiet".into());
        let shown = on_pty(&quiet);
        assert!(
            !shown.contains(bar),
            "{quiet:?}: a bar despite --quiet: {shown:?}"
        );
    }
}
