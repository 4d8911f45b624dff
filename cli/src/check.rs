//! `sortie check FILE... [--format text|json|junit|sarif|markdown|html] [--bless]
//! [--trajectories PATH...] [--report FILE]`: compile → fly → check, for CI.
//!
//! Exit codes: 0 every rule and property holds in every file; 1 something is violated (or could
//! not be decided); 2 a spec, a trajectory file or the command line is wrong; 3 an I/O failure,
//! or a spec sortie cannot fly yet. The worst file decides.
//!
//! Decisions:
//! * `check golden "PATH"` resolves PATH relative to the spec file's directory, so a check
//!   gives the same answer from any working directory (`specs/x.mission` names
//!   `"../golden/x.json"`).
//! * With `--trajectories`, the given files are checked instead of flying (exactly one FILE);
//!   every vehicle of the spec needs one, named `<vehicle>.csv` / `.json`.
//! * A spec the engine cannot fly still gets its pre-flight verdicts (reachability of the time
//!   windows); the flight itself is reported as an `error` verdict, never as a pass.

use sortie_checker::{CheckOptions, CheckedFile, Report, Verdict};
use sortie_compiler::Exit;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// .mission files to check; `-` reads standard input.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// Output form on stdout.
    #[arg(long, value_enum, default_value_t = CheckFormat::Text)]
    pub format: CheckFormat,
    /// Write the golden files named by `check golden` from this run instead of comparing.
    #[arg(long)]
    pub bless: bool,
    /// Check these trajectory files (Sortie CSV/JSON or plain `t_s,x_m,y_m[,z_m]` CSV, one per
    /// vehicle, named after it) instead of flying. Takes exactly one FILE.
    #[arg(long, value_name = "PATH", num_args = 1..)]
    pub trajectories: Vec<PathBuf>,
    /// Also write the safety report to this file (atomically): self-contained HTML with the
    /// figures of `docs/report.md` when FILE ends in `.html`, otherwise Markdown with the
    /// figures written beside it as `<stem>-<k>-<figure>.svg` and linked.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Tolerance for `check golden` lines that state none, in metres.
    #[arg(long, value_name = "M", default_value_t = 1.0)]
    pub golden_tolerance: f64,
    /// Accept `check golden` paths outside the spec's project (absolute, or `..` past it).
    #[arg(long)]
    pub allow_outside: bool,
    /// Base URL of the docs directory for SARIF `helpUri`s (`{URL}diagnostics.md#e0601`,
    /// `{URL}properties.md#p0004`); default: the repository's `docs/` path. Also read from
    /// `SORTIE_DOCS_URL`.
    #[arg(long, value_name = "URL", env = "SORTIE_DOCS_URL",
          default_value = sortie_checker::codes::DEFAULT_DOCS_URL)]
    pub docs_url: String,
    /// Monte Carlo: fly this many runs of the spec's uncertain values (`N`), or as many as the
    /// probabilistic rules need to be decided (`auto`, up to `--max-runs`).
    #[arg(long, value_name = "N|auto")]
    pub runs: Option<String>,
    /// The most runs `--runs auto` flies.
    #[arg(long, value_name = "N", default_value_t = 10_000)]
    pub max_runs: u64,
    /// Threads for `--runs` (default: all cores). The report is the same for any count.
    #[arg(short = 'j', long = "jobs", value_name = "THREADS")]
    pub jobs: Option<usize>,
    /// With `--runs N`: fly only shard K of N and print a part for `sortie merge`.
    #[arg(long, value_name = "K/N", value_parser = crate::sweep::parse_shard)]
    pub shard: Option<sortie_campaign::shard::Shard>,
    /// With `--runs`: write the first run that broke a rule as a deterministic mission that
    /// fails `sortie check` (its draws and engine seed written in; `docs/falsify.md`).
    #[arg(long, value_name = "OUT.mission")]
    pub emit_counterexample: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CheckFormat {
    Text,
    Json,
    Junit,
    Sarif,
    Markdown,
    /// A self-contained HTML safety report with its figures (`docs/report.md`).
    Html,
}

/// One file's result: its name, source bytes and report.
#[derive(Debug)]
pub struct Checked {
    pub name: String,
    pub text: String,
    pub report: Report,
    /// The flight, when there was one (the HTML report draws the paths).
    pub flight: Option<sortie_engine::trajectory::Flight>,
    /// The compiled plan, when the spec compiled (the HTML report draws its map).
    pub plan: Option<sortie_engine::plan::Plan>,
}

pub fn run(args: CheckArgs) -> ExitCode {
    if !args.trajectories.is_empty() && args.files.len() != 1 {
        eprintln!("error: `--trajectories` takes exactly one FILE");
        return Exit::Spec.into();
    }
    if !(args.golden_tolerance > 0.0 && args.golden_tolerance.is_finite()) {
        eprintln!("error: `--golden-tolerance` must be a positive number of metres");
        return Exit::Spec.into();
    }
    if let Some(report) = &args.report {
        let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => a == b,
        };
        let inputs = args
            .files
            .iter()
            .map(PathBuf::from)
            .chain(args.trajectories.iter().cloned());
        for input in inputs {
            if same(report, &input) {
                eprintln!(
                    "error: `--report {}` is an input of this run; it would be overwritten",
                    report.display()
                );
                return Exit::Spec.into();
            }
        }
    }
    if let Some(runs) = &args.runs {
        return crate::montecarlo::check(&args, runs).into();
    }
    if args.emit_counterexample.is_some() {
        eprintln!(
            "error: `--emit-counterexample` needs `--runs N` (or use `sortie falsify FILE --emit-counterexample OUT`)"
        );
        return Exit::Spec.into();
    }
    let mut worst = Exit::Ok;
    let mut checked = Vec::new();
    let mut claimed: Vec<(PathBuf, String)> = Vec::new();
    // Several files: one bar over the files (each file's messages are printed with the bar
    // hidden); one file: a spinner while it flies.
    let files_bar = (args.files.len() > 1)
        .then(|| crate::progress::Progress::bar(args.files.len() as u64, "files"));
    for path in &args.files {
        if let Some(bar) = &files_bar {
            bar.set_message(path.clone());
        }
        let (exit, result) = check_one(path, &args, &mut claimed, files_bar.as_ref());
        worst = worst.max(exit);
        checked.extend(result);
        if let Some(bar) = &files_bar {
            bar.tick();
        }
    }
    drop(files_bar);
    let files: Vec<CheckedFile<'_>> = checked
        .iter()
        .map(|c| CheckedFile::from_source(&c.name, c.text.as_bytes(), &c.report))
        .collect();
    if let Some(path) = &args.report {
        worst = worst.max(crate::report::write(path, &checked, &files));
    }
    let out = render(args.format, &files, &checked, &args.docs_url);
    worst.max(super::print_stdout(&out)).into()
}

/// Render checked files in the chosen form.
pub fn render(
    format: CheckFormat,
    files: &[CheckedFile<'_>],
    checked: &[Checked],
    docs_url: &str,
) -> String {
    match format {
        CheckFormat::Text => sortie_checker::render_text(files),
        CheckFormat::Json => sortie_checker::render_json(files),
        CheckFormat::Junit => sortie_checker::render_junit(files),
        CheckFormat::Sarif => sortie_checker::render_sarif_with(files, docs_url),
        CheckFormat::Markdown => sortie_checker::render_markdown(files),
        CheckFormat::Html => crate::report::html(&crate::report::inputs(checked, files)),
    }
}

/// Compile, fly (or load) and check one file. The exit class and, when the spec compiled, its
/// report.
/// `claimed` holds the golden files earlier specs of this run named (resolved, with the spec):
/// a second spec naming one is an error, not a silent overwrite.
pub fn check_file(
    path: &str,
    args: &CheckArgs,
    claimed: &mut Vec<(PathBuf, String)>,
) -> (Exit, Option<Checked>) {
    check_one(path, args, claimed, None)
}

/// Run `f` (which writes to stderr) with the files bar hidden, if there is one.
fn hidden<R>(bar: Option<&crate::progress::Progress>, f: impl FnOnce() -> R) -> R {
    match bar {
        Some(b) => b.suspend(f),
        None => f(),
    }
}

/// [`check_file`] under the files bar `bar` of a run over several files (every message is
/// printed with the bar hidden), or with a spinner while it flies when there is no bar.
fn check_one(
    path: &str,
    args: &CheckArgs,
    claimed: &mut Vec<(PathBuf, String)>,
    bar: Option<&crate::progress::Progress>,
) -> (Exit, Option<Checked>) {
    let source = match sortie_compiler::SourceFile::read(path) {
        Ok(s) => s,
        Err(e) => {
            hidden(bar, || eprintln!("error: {e}"));
            return (Exit::Io, None);
        }
    };
    let compiled = sortie_compiler::compile_source(&source);
    if !compiled.diagnostics.is_empty() {
        hidden(bar, || {
            sortie_compiler::render_to_stderr(&compiled.diagnostics, &source.name, &source.text)
        });
    }
    let Some(plan) = compiled.plan else {
        // Every diagnostic becomes a verdict of kind `compile`, so that JSON, JUnit and SARIF
        // point CI annotations at the bad line instead of reporting nothing.
        let report = Report {
            mission: mission_name(&source.text),
            seed: 0,
            verdicts: compile_verdicts(&source.text, &compiled.diagnostics),
        };
        return (
            Exit::Spec,
            Some(Checked {
                name: source.name,
                text: source.text,
                report,
                flight: None,
                plan: None,
            }),
        );
    };
    hidden(bar, || crate::montecarlo::nominal_note(&source.name, &plan));
    let golden_dir = Path::new(path)
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let opts = CheckOptions {
        golden_dir: golden_dir.to_path_buf(),
        bless: args.bless,
        default_golden_tolerance_m: args.golden_tolerance,
        allow_outside: args.allow_outside,
        spec_path: (path != "-").then(|| PathBuf::from(path)),
    };
    for c in &plan.checks {
        if let sortie_engine::plan::CheckKind::Golden { path: g, .. } = &c.kind
            && let Ok(p) = sortie_checker::golden::resolve_golden_path(
                golden_dir,
                g,
                opts.spec_path.as_deref(),
                true,
            )
        {
            let key = std::path::absolute(&p).unwrap_or(p);
            if let Some((_, first)) = claimed.iter().find(|(q, _)| *q == key) {
                hidden(bar, || {
                    eprintln!(
                        "error: {}: `check golden \"{g}\"` names {}, which {first} names too; give each spec its own golden file",
                        source.name,
                        key.display()
                    )
                });
                return (Exit::Spec, None);
            }
            claimed.push((key, source.name.clone()));
        }
    }
    let flight = if args.trajectories.is_empty() {
        let spinner = bar
            .is_none()
            .then(|| crate::progress::Progress::spinner(format!("flying {}", source.name)));
        let flown = sortie_engine::fly(&plan);
        drop(spinner);
        match flown {
            Ok(f) => f,
            Err(e) => {
                let mut verdicts = sortie_checker::check_reachability_before_flight(&plan);
                verdicts.push(Verdict::not_flown(&e.to_string()));
                hidden(bar, || {
                    eprintln!(
                        "error: {}: cannot fly mission \"{}\": {e}",
                        source.name, plan.name
                    )
                });
                let report = Report {
                    mission: plan.name.clone(),
                    seed: plan.seed,
                    verdicts,
                };
                return (
                    Exit::Io,
                    Some(Checked {
                        name: source.name,
                        text: source.text,
                        report,
                        flight: None,
                        plan: Some(plan),
                    }),
                );
            }
        }
    } else {
        match sortie_checker::load_flight(&plan, &args.trajectories) {
            Ok(f) => f,
            Err(e) => {
                hidden(bar, || eprintln!("error: {e}"));
                // A file that cannot be read is an I/O failure, like a missing spec.
                return (if e.io { Exit::Io } else { Exit::Spec }, None);
            }
        }
    };
    let mut report = sortie_checker::check_flight(&plan, &flight, &opts);
    // `check inside-area` (margin 0 m) runs by default; its verdicts say so.
    sortie_checker::add_default_checks(&mut report, &plan, &flight);
    // The spec's `expect` lines, judged last (they see every other verdict).
    sortie_checker::apply_expectations(&mut report, &plan);
    let exit = if report
        .verdicts
        .iter()
        .any(|v| v.code == sortie_checker::codes::GOLDEN_WRITE_FAILED)
    {
        Exit::Io // a golden that could not be written is an I/O failure, not a violation
    } else if report.all_hold() {
        Exit::Ok
    } else {
        Exit::Violation
    };
    (
        exit,
        Some(Checked {
            name: source.name,
            text: source.text,
            report,
            flight: Some(flight),
            plan: Some(plan),
        }),
    )
}

/// The diagnostics of a spec that did not compile, as verdicts (see [`Verdict::compile`]).
pub fn compile_verdicts(src: &str, diagnostics: &[sortie_compiler::Diagnostic]) -> Vec<Verdict> {
    diagnostics
        .iter()
        .map(|d| {
            let mut related: Vec<sortie_checker::verdict::Related> = d
                .labels
                .iter()
                .filter(|l| l.span != d.span)
                .map(|l| sortie_checker::verdict::Related {
                    message: l.message.clone(),
                    loc: Some(sortie_compiler::source_loc(src, l.span)),
                })
                .collect();
            related.extend(d.hints.iter().map(|h| sortie_checker::verdict::Related {
                message: format!("help: {h}"),
                loc: None,
            }));
            Verdict::compile(
                d.code.as_str(),
                d.severity == sortie_compiler::Severity::Error,
                d.message.clone(),
                Some(sortie_compiler::source_loc(src, d.span)),
                related,
            )
        })
        .collect()
}

/// The mission's name as written (`mission "name"`), for a report of a file that did not
/// compile (a label only: the text after the first `mission "`); empty when there is none.
fn mission_name(src: &str) -> String {
    src.split_once("mission \"")
        .and_then(|(_, rest)| rest.split_once('"'))
        .map(|(name, _)| name.to_string())
        .unwrap_or_default()
}
