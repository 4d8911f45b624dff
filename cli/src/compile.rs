//! `sortie compile FILE… [--emit plan] [--format text|json]`.
//!
//! With `--format json` the diagnostics are data on stdout (nothing on stderr), one entry per
//! file: `{"files": [{"file", "compiled", "summary"?, "plan"?, "diagnostics": [{"code",
//! "severity", "message", "line", "column", "end_line", "end_column", "start", "end", "labels":
//! [{"message", "line", "column"}], "hints": [..]}]}]}`, so an editor or a CI step reads them
//! without parsing the human rendering. Lines and columns are 1-based, columns in characters;
//! `start`/`end` are byte offsets.
//!
//! `--emit plan` is the Plan's JSON; a spec with uncertain values also gets, in each
//! `uncertainty.values[i]`, its `patch`: the Plan fields a Monte Carlo run writes that value
//! into (`locations`, JSON pointers into this same document, each `a·q + b` of the value `q` the
//! compiler reads) and the `verified_range` of `q` the compiler was probed to accept
//! (`campaign/src/patch.rs`), or `lowered_again` with the reason when runs are compiled again
//! instead.

use sortie_compiler::{Exit, SourceFile};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct CompileArgs {
    /// .mission files to compile; `-` reads standard input.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// What to print on success: a one-line `summary` per file, the `plan` as pretty JSON
    /// (one file only), or `nothing`.
    #[arg(long, value_enum, default_value_t = Emit::Summary)]
    pub emit: Emit,
    /// `text` prints diagnostics to stderr as annotated source; `json` prints every file's
    /// diagnostics (and summary or plan) as JSON on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Text,
    Json,
}

/// The Plan as JSON, with each uncertain value's patch (see the module docs).
fn plan_json(src: &str, plan: &sortie_engine::plan::Plan) -> serde_json::Value {
    let mut j = serde_json::to_value(plan).unwrap_or_default();
    if plan.uncertainty.values.is_empty() {
        return j;
    }
    let patches: Vec<serde_json::Value> = match sortie_campaign::Model::new(src) {
        Err(_) => return j,
        Ok(m) => match &m.instances {
            sortie_campaign::patch::Instances::Patch(p) => p
                .slots
                .iter()
                .map(|s| {
                    serde_json::json!({
                        "locations": s.locations.iter().map(|l| serde_json::json!({
                            "pointer": l.pointer, "a": l.a, "b": l.b,
                        })).collect::<Vec<_>>(),
                        "verified_range": [s.lo, s.hi],
                    })
                })
                .collect(),
            sortie_campaign::patch::Instances::Lower { reason } => {
                vec![serde_json::json!({ "lowered_again": reason }); plan.uncertainty.values.len()]
            }
        },
    };
    if let Some(values) = j["uncertainty"]["values"].as_array_mut() {
        for (v, p) in values.iter_mut().zip(patches) {
            v["patch"] = p;
        }
    }
    j
}

/// One diagnostic as data.
pub fn diagnostic_json(src: &str, d: &sortie_compiler::Diagnostic) -> serde_json::Value {
    let at = sortie_compiler::source_loc(src, d.span);
    let (end_line, end_column) = sortie_compiler::line_column(src, d.span.end);
    serde_json::json!({
        "code": d.code.as_str(),
        "severity": match d.severity {
            sortie_compiler::Severity::Error => "error",
            sortie_compiler::Severity::Warning => "warning",
        },
        "message": d.message,
        "line": at.line,
        "column": at.column,
        "end_line": end_line,
        "end_column": end_column,
        "start": d.span.start,
        "end": d.span.end,
        "labels": d.labels.iter().map(|l| {
            let at = sortie_compiler::source_loc(src, l.span);
            serde_json::json!({"message": l.message, "line": at.line, "column": at.column})
        }).collect::<Vec<_>>(),
        "hints": d.hints,
    })
}

fn run_json(args: &CompileArgs) -> ExitCode {
    let mut worst = Exit::Ok;
    let mut files = Vec::new();
    for path in &args.files {
        let source = match SourceFile::read(path) {
            Ok(s) => s,
            Err(e) => {
                worst = worst.max(Exit::Io);
                files.push(serde_json::json!({"file": path, "compiled": false, "io_error": e.to_string(), "diagnostics": []}));
                continue;
            }
        };
        let compiled = sortie_compiler::compile_source(&source);
        let mut entry = serde_json::json!({
            "file": source.name,
            "compiled": compiled.plan.is_some(),
            "diagnostics": compiled.diagnostics.iter().map(|d| diagnostic_json(&source.text, d)).collect::<Vec<_>>(),
        });
        match &compiled.plan {
            None => worst = worst.max(Exit::Spec),
            Some(plan) => match args.emit {
                Emit::Summary => entry["summary"] = sortie_compiler::summary(plan).into(),
                Emit::Plan => entry["plan"] = plan_json(&source.text, plan),
                Emit::Nothing => {}
            },
        }
        files.push(entry);
    }
    let mut out =
        serde_json::to_string_pretty(&serde_json::json!({ "files": files })).unwrap_or_default();
    out.push('\n');
    worst.max(super::print_stdout(&out)).into()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Emit {
    Summary,
    Plan,
    Nothing,
}

pub fn run(args: CompileArgs) -> ExitCode {
    if args.emit == Emit::Plan && args.files.len() != 1 {
        eprintln!("error: `--emit plan` takes exactly one FILE");
        return Exit::Spec.into();
    }
    if args.format == Format::Json {
        return run_json(&args);
    }
    let mut worst = Exit::Ok;
    let mut stdout = String::new();
    for (i, path) in args.files.iter().enumerate() {
        let source = match SourceFile::read(path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                worst = worst.max(Exit::Io);
                continue;
            }
        };
        // The last file's tree and Plan are not freed: the process exits after printing (freeing
        // a 10,000-threat mission's ≈ 200,000 allocations is ≈ 5 % of `sortie compile`). Earlier
        // files are freed, so many inputs never add up to more than one mission's memory.
        let last = i + 1 == args.files.len();
        let compiled = if last {
            sortie_compiler::compile_and_report_before_exit(&source)
        } else {
            sortie_compiler::compile_and_report(&source)
        };
        let Some(plan) = compiled else {
            worst = worst.max(Exit::Spec);
            continue;
        };
        match args.emit {
            Emit::Summary => stdout.push_str(&format!(
                "{}: {}\n",
                source.name,
                sortie_compiler::summary(&plan)
            )),
            Emit::Plan => match serde_json::to_string_pretty(&plan_json(&source.text, &plan)) {
                Ok(json) => {
                    stdout.push_str(&json);
                    stdout.push('\n');
                }
                Err(e) => {
                    eprintln!("error: internal: cannot serialise the plan: {e}");
                    worst = worst.max(Exit::Io);
                }
            },
            Emit::Nothing => {}
        }
        if last {
            std::mem::forget(plan);
        }
    }
    worst.max(super::print_stdout(&stdout)).into()
}
