//! # sortie-compiler — from `.mission` text to a validated, SI-unit [`Plan`]
//!
//! What it is: the stage between the parser (`sortie-dsl`) and the engine. It resolves names
//! ("did you mean" hints by edit distance), checks dimensions through every expression
//! ([`units`]), validates every limit, window, polygon and strategy parameter, and lowers the
//! spanned AST to [`sortie_plan::Plan`] ([`lower_to_plan`]). Every mistake of a file is reported
//! in one run: each stage returns its output plus [`Diagnostic`]s, each with a stable [`Code`]
//! (`docs/diagnostics.md`, generated from [`codes`]); it is the only place diagnostics are rendered
//! ([`render`], [`render_to_stderr`]). The `sortie` command line is its own package
//! (`sortie-cli`, `cli/`), so this library depends only on the stages below it (plan, dsl).
//!
//! What it deliberately is not: it never simulates or checks rules (engine, checker); it knows
//! no grammar (the dsl); it does not invent values the spec must state.
//!
//! ## Library API
//!
//! - [`compile`]`(src) -> `[`Compiled`]` { plan, diagnostics }` — never panics; `plan` is `Some`
//!   exactly when no diagnostic is an error.
//! - [`render`]`(diagnostics, file_name, src) -> String` — rustc-style text, no colour.
//! - [`load_and_compile`]`(path)` — what every subcommand that needs a Plan calls: reads `path`
//!   (`-` is stdin), compiles, prints diagnostics to stderr, and gives the exit code on failure.
//!
//! ## Decisions where the spec is silent
//!
//! Required (a missing one is `E0106`): the mission's `area`, `duration`, `step`; the map's
//! `fr`; a UAV's `start` (position, heading, speed), `speed` limits, `accel` limits, `turn rate`
//! and `guidance`; a target's `start` and its motion; every strategy parameter that changes what
//! is flown (the tracked target, `proximity`, `hdc`, waypoints, orbit radius, …); the gains of
//! a gradient tracker (`vthres`, `alpha`, `ks`, `ke`, `kd` — Table 7.2 / §7.2 are one
//! experiment's values, not defaults).
//!
//! Documented defaults (tuning knobs only):
//!
//! | setting | default |
//! |---|---|
//! | `seed` | 0 |
//! | `dynamics step` | the largest step ≤ 0.1 s that divides `step` (`step / ceil(step / 0.1 s)`) |
//! | `estimation period` | `step` |
//! | `response` (heading, speed time constants) | 0.5 s, 0.01 s (Ch. 7) |
//! | `estimator` | `position window 50` (§5.2) when the strategy tracks a target, else `truth` |
//! | heading / speed search points (tps, sch, sim) | 11 / 5 |
//! | point-search `search points` | 30 (Ch. 7's N_s) |
//! | gaussian `rotation` | 0 rad |
//! | waypoint `within` | 100 m |
//! | collision `form` | `1d` (Eq. 8.8 as printed, `docs/algorithms.md` Z-12) |
//! | `check normalisation within` | 1e-6 |
//! | link `delay` | 1 step |
//!
//! A target's `start` may carry `heading`/`bearing` and `speed`: they are checked (units,
//! dimension) but the motion laws or waypoints decide the motion, so the Plan does not store
//! them. Two-word keys (`turn rate`, `dynamics step`, …) and the fixed clauses are the dsl's
//! (`dsl/GRAMMAR.md`); which keys a block accepts, and what they mean, is decided here.
//!
//! Conventions: `heading` is the mathematical angle from +x, counter-clockwise; `bearing`
//! (clockwise from north) is accepted wherever `heading` is, and converted as
//! `heading = 90° − bearing`. Densities are written per km² (or per m²) and stored per m². An
//! expression that is dimensionless where an angle is expected is read in radians (SI), but a
//! bare *literal* where an angle is expected is an error (`E0203`): write `60 deg`.
//!
//! ## Tests
//!
//! Unit tests next to the code; `tests/ui/` (one wrong spec per file, expected diagnostics
//! inline, snapshots of the rendered output); `tests/specs/` (Plan JSON snapshots of every
//! `specs/*.mission`); `tests/props/` (never panics on random input); `benches/compile.rs`. The
//! end-to-end tests through the `sortie` binary are the CLI package's (`cli/tests/`).

pub mod codes;
mod cx;
pub mod diagnostic;
mod domain;
mod expr;
pub mod frontend;
pub mod limits;
mod lower;
pub mod paths;
pub mod units;

pub use codes::Code;
pub use diagnostic::{Diagnostic, Label, Severity, Span, line_column, render, render_to_stderr};
pub use limits::Limits;
pub use lower::{lower_to_plan, lower_to_plan_with};
pub use sortie_plan::Plan;

use std::process::ExitCode;

/// The output of [`compile`]: the Plan when there were no errors, and every diagnostic.
#[derive(Debug, Clone)]
pub struct Compiled {
    pub plan: Option<Plan>,
    pub diagnostics: Vec<Diagnostic>,
}

impl Compiled {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Compile `.mission` text under the default [`Limits`]. Never panics; every error of the file
/// is reported.
pub fn compile(src: &str) -> Compiled {
    compile_with(src, &Limits::default())
}

/// Compile `.mission` text under `limits`: a source longer than `limits.source_bytes` is refused
/// unparsed (`E0503`), a Plan whose estimated work or memory passes them is refused (`E0501`,
/// `E0502`).
pub fn compile_with(src: &str, limits: &Limits) -> Compiled {
    compile_keeping_tree(src, limits).0
}

/// [`compile_with`], also giving back the parsed tree (when the text parsed), so that a caller
/// about to exit can skip freeing it (`sortie compile`: a 10,000-threat tree is ≈ 200,000
/// allocations, ≈ 5 % of the process).
fn compile_keeping_tree(src: &str, limits: &Limits) -> (Compiled, Option<sortie_dsl::Mission>) {
    if src.len() as u64 > limits.source_bytes {
        let compiled = Compiled {
            plan: None,
            diagnostics: vec![source_too_large(src.len() as u64, limits.source_bytes)],
        };
        return (compiled, None);
    }
    // A leading byte-order mark reads as three spaces (same byte offsets, so spans still index
    // the caller's text).
    let unmarked;
    let src = match src.strip_prefix('\u{feff}') {
        Some(rest) => {
            unmarked = format!("   {rest}");
            unmarked.as_str()
        }
        None => src,
    };
    let ast = match frontend::parse(src) {
        Ok(ast) => ast,
        Err(diagnostics) => {
            let compiled = Compiled {
                plan: None,
                diagnostics,
            };
            return (compiled, None);
        }
    };
    let (plan, mut diagnostics) = lower_to_plan_with(&ast, src, limits);
    // It only ever replaces an error, so a clean mission skips the scan of the whole text.
    if diagnostics.iter().any(Diagnostic::is_error) {
        foreign_units(src, &mut diagnostics);
    }
    diagnostics.sort_by_key(|d| (d.span.start, d.span.end));
    let has_errors = diagnostics.iter().any(Diagnostic::is_error);
    let compiled = Compiled {
        plan: if has_errors { None } else { plan },
        diagnostics,
    };
    (compiled, Some(ast))
}

/// `radius 1.5 mi ccw` parses (`mi` read as the next setting) and lowers to "needs a unit" at
/// `1.5` and "unknown setting `mi`": where a diagnostic falls on a `NUMBER WORD` pair whose word
/// is a unit spelling the language does not have, the diagnostics on the pair are replaced by
/// one `E0201` at the word, with the unit to write (converted where it is not the same unit).
fn foreign_units(src: &str, diagnostics: &mut Vec<Diagnostic>) {
    for (word, message, hint) in sortie_dsl::foreign_unit_uses(src) {
        // The number ends where the whitespace before the word begins.
        let num_end = src[..word.start as usize].trim_end().len();
        let num_start = src[..num_end]
            .rfind(|c: char| c.is_whitespace() || "()[]{},".contains(c))
            .map_or(0, |i| i + 1);
        let on_pair = |d: &Diagnostic| {
            let (a, b) = (d.span.start, d.span.end);
            a < word.end as usize && b > num_start
        };
        if diagnostics.iter().any(|d| d.is_error() && on_pair(d)) {
            diagnostics.retain(|d| !on_pair(d));
            diagnostics
                .push(Diagnostic::error(Code::UnknownUnit, word.into(), message).with_hint(hint));
        }
    }
}

fn source_too_large(len: u64, limit: u64) -> Diagnostic {
    Diagnostic::error(
        Code::SourceTooLarge,
        Span::new(0, 0),
        format!(
            "the source is {} long, more than the limit of {}",
            limits::human_bytes(len as f64),
            limits::human_bytes(limit as f64)
        ),
    )
    .with_hint("a .mission file is written by hand; check the path")
}

/// Process exit codes of `sortie`, ordered by precedence (the worst of several files wins).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Exit {
    /// 0: everything holds.
    Ok = 0,
    /// 1: a rule is violated, or `fmt --check` would change a file.
    Violation = 1,
    /// 2: the spec or the command line is wrong.
    Spec = 2,
    /// 3: an I/O or internal failure.
    Io = 3,
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> ExitCode {
        ExitCode::from(e as u8)
    }
}

/// A source text and the name diagnostics quote for it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceFile {
    /// The path as given, or `<stdin>`.
    pub name: String,
    pub text: String,
    /// When the bytes were not valid UTF-8: the first invalid byte (then `text` is the bytes
    /// decoded lossily, identical to the file up to that byte, and the file is a bad spec).
    pub invalid_utf8: Option<InvalidUtf8>,
}

/// Where a file stops being UTF-8.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InvalidUtf8 {
    /// 1-based line and column (in characters) of the first invalid byte.
    pub line: usize,
    pub column: usize,
    /// Its byte offset in the text (after a dropped byte-order mark), and the byte.
    pub offset: usize,
    pub byte: u8,
    /// Its byte offset in the file (`offset` plus the 3 bytes of a dropped byte-order mark).
    pub file_offset: usize,
}

impl InvalidUtf8 {
    /// The first invalid byte of `bytes`, if any.
    pub fn find(bytes: &[u8]) -> Option<InvalidUtf8> {
        let e = std::str::from_utf8(bytes).err()?;
        let offset = e.valid_up_to();
        let prefix = std::str::from_utf8(&bytes[..offset]).unwrap_or("");
        let line = prefix.matches('\n').count() + 1;
        let column = prefix.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Some(InvalidUtf8 {
            line,
            column,
            offset,
            byte: bytes[offset],
            file_offset: offset,
        })
    }
}

impl SourceFile {
    /// Read a file, or standard input for `-`, at most the [`process_limits`]' source bytes
    /// (8 MiB unless set). The error message names the path.
    pub fn read(path: &str) -> Result<SourceFile, String> {
        SourceFile::read_limited(path, process_limits().source_bytes)
    }

    /// Read a file, or standard input for `-`, refusing more than `limit` bytes without reading
    /// past them (`/dev/zero` is refused after `limit + 1` bytes). A leading UTF-8 byte-order
    /// mark is dropped (editors on Windows write one).
    pub fn read_limited(path: &str, limit: u64) -> Result<SourceFile, String> {
        use std::io::Read;
        // A file's length sizes the buffer once (read_to_end would otherwise double it from
        // 8 KiB, touching about twice the text's size in fresh pages); at most the limit + 1.
        let (name, reader, size_hint): (String, Box<dyn Read>, u64) = if path == "-" {
            ("<stdin>".into(), Box::new(std::io::stdin()), 0)
        } else {
            match std::fs::File::open(path) {
                Ok(f) => {
                    let len = f.metadata().map_or(0, |m| m.len());
                    (path.into(), Box::new(f), len)
                }
                Err(e) => return Err(format!("cannot read {path}: {e}")),
            }
        };
        let mut bytes = Vec::with_capacity(size_hint.min(limit.saturating_add(1)) as usize + 1);
        if let Err(e) = reader.take(limit.saturating_add(1)).read_to_end(&mut bytes) {
            return Err(format!("cannot read {name}: {e}"));
        }
        if bytes.len() as u64 > limit {
            return Err(format!(
                "{name} is longer than the source limit of {} (E0503); a .mission file is \
                 written by hand, check the path",
                limits::human_bytes(limit as f64)
            ));
        }
        let bom = if bytes.starts_with(b"\xEF\xBB\xBF") {
            3
        } else {
            0
        };
        if bom > 0 {
            bytes.drain(..bom);
        }
        // Not UTF-8 is a bad spec (exit 2, with the first invalid byte's line, column and offset),
        // not an I/O failure: keep a lossy text so the diagnostic can underline it.
        match String::from_utf8(bytes) {
            Ok(text) => Ok(SourceFile {
                name,
                text,
                invalid_utf8: None,
            }),
            Err(e) => {
                let bytes = e.into_bytes();
                Ok(SourceFile {
                    name,
                    invalid_utf8: InvalidUtf8::find(&bytes).map(|u| InvalidUtf8 {
                        file_offset: u.offset + bom,
                        ..u
                    }),
                    text: String::from_utf8_lossy(&bytes).into_owned(),
                })
            }
        }
    }

    /// The diagnostic for a file that is not valid UTF-8 (a bad spec, exit 2): E0001 at the
    /// first invalid byte, with its line, column and byte offset.
    pub fn utf8_diagnostic(&self) -> Option<Diagnostic> {
        let u = self.invalid_utf8?;
        let end = self.text[u.offset..]
            .chars()
            .next()
            .map_or(u.offset, |c| u.offset + c.len_utf8());
        Some(
            Diagnostic::error(
                Code::Syntax,
                diagnostic::Span::new(u.offset, end),
                format!(
                    "{} is not valid UTF-8: byte 0x{:02x} at line {}, column {} (byte offset {})",
                    self.name, u.byte, u.line, u.column, u.file_offset
                ),
            )
            .with_hint("a .mission file must be UTF-8 text; re-save it as UTF-8"),
        )
    }
}

static PROCESS_LIMITS: std::sync::OnceLock<Limits> = std::sync::OnceLock::new();

/// Set the [`Limits`] [`compile_and_report`], [`load_and_compile`] and [`SourceFile::read`] use in
/// this process (`sortie --limit-memory/--limit-samples`); once, before the first compile. `false`
/// when they were already set.
pub fn set_process_limits(limits: Limits) -> bool {
    PROCESS_LIMITS.set(limits).is_ok()
}

/// The process-wide limits ([`set_process_limits`], else the defaults).
pub fn process_limits() -> Limits {
    PROCESS_LIMITS.get().copied().unwrap_or_default()
}

/// Compile a loaded file and print its diagnostics (warnings too) to stderr; `None` on errors.
/// Uses the [`process_limits`].
pub fn compile_and_report(source: &SourceFile) -> Option<Plan> {
    let compiled = compile_source(source);
    if !compiled.diagnostics.is_empty() {
        render_to_stderr(&compiled.diagnostics, &source.name, &source.text);
    }
    compiled.plan
}

/// Compile a read file under the process limits without printing: the Plan (when it compiles)
/// and every diagnostic, a file that is not UTF-8 included (E0001).
pub fn compile_source(source: &SourceFile) -> Compiled {
    compile_source_keeping_tree(source).0
}

/// [`compile_and_report`] for a process that exits soon after: the parsed tree is not freed
/// (`std::mem::forget`; the operating system takes the memory back at exit). Same Plan, same
/// diagnostics; `sortie compile` uses it.
pub fn compile_and_report_before_exit(source: &SourceFile) -> Option<Plan> {
    let (compiled, tree) = compile_source_keeping_tree(source);
    std::mem::forget(tree);
    if !compiled.diagnostics.is_empty() {
        render_to_stderr(&compiled.diagnostics, &source.name, &source.text);
    }
    compiled.plan
}

fn compile_source_keeping_tree(source: &SourceFile) -> (Compiled, Option<sortie_dsl::Mission>) {
    if let Some(d) = source.utf8_diagnostic() {
        let compiled = Compiled {
            plan: None,
            diagnostics: vec![d],
        };
        return (compiled, None);
    }
    compile_keeping_tree(&source.text, &process_limits())
}

/// Where a span is, as the Plan's reports locate things: 1-based line and column (characters)
/// of its start, and its byte range.
pub fn source_loc(src: &str, span: Span) -> sortie_plan::SourceLoc {
    let (line, column) = diagnostic::line_column(src, span.start);
    sortie_plan::SourceLoc {
        line: line as u32,
        column: column as u32,
        start: span.start as u32,
        end: span.end as u32,
    }
}

/// Read `path` (`-` for stdin), compile it and print its diagnostics to stderr. `Err` is the
/// exit code to return: 3 when the file cannot be read, 2 when it does not compile.
/// `sortie run` and `sortie check` start here.
pub fn load_and_compile(path: &str) -> Result<(SourceFile, Plan), ExitCode> {
    load_and_compile_exit(path).map_err(ExitCode::from)
}

/// [`load_and_compile`] for callers that combine exit codes (`Exit::max`): the same reading,
/// diagnostics and codes, as an [`Exit`].
pub fn load_and_compile_exit(path: &str) -> Result<(SourceFile, Plan), Exit> {
    let source = SourceFile::read(path).map_err(|e| {
        eprintln!("error: {e}");
        Exit::Io
    })?;
    match compile_and_report(&source) {
        Some(plan) => Ok((source, plan)),
        None => Err(Exit::Spec),
    }
}

/// A one-line description of a Plan (`sortie compile` without `--emit`, and `sortie`).
pub fn summary(plan: &Plan) -> String {
    let n = |k: usize, one: &str, many: &str| format!("{k} {}", if k == 1 { one } else { many });
    format!(
        "mission \"{}\": {}, {}, {}, {}, {}, {}, {} over {} s (step {} s)",
        plan.name,
        n(plan.vehicles.len(), "UAV", "UAVs"),
        n(plan.targets.len(), "target", "targets"),
        n(plan.map.threats.len(), "threat", "threats"),
        n(plan.map.zones.len(), "zone", "zones"),
        n(plan.teams.len(), "team", "teams"),
        n(plan.rules.len(), "rule", "rules"),
        n(plan.checks.len(), "check", "checks"),
        plan.duration_s,
        plan.step_s,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Write `bytes` to a fresh file and read it back as a [`SourceFile`].
    fn read_bytes(name: &str, bytes: &[u8]) -> SourceFile {
        let path = std::env::temp_dir().join(format!("sortie-{}-{name}", std::process::id()));
        std::fs::write(&path, bytes).unwrap();
        let s = SourceFile::read(path.to_str().unwrap()).unwrap();
        std::fs::remove_file(&path).unwrap();
        s
    }

    #[test]
    fn invalid_utf8_is_located_at_its_first_bad_byte() {
        // "ab\ncdä" then 0xFF: line 2, column 4 (c, d, ä, the byte), byte offset 7 (ä is two
        // bytes); a later bad byte does not count.
        let u = InvalidUtf8::find(b"ab\ncd\xc3\xa4\xffx\xfe").unwrap();
        assert_eq!((u.line, u.column, u.offset, u.byte), (2, 4, 7, 0xff));
        // A sequence cut short by the end of the file: its lead byte.
        let u = InvalidUtf8::find(b"ab\xe2\x82").unwrap();
        assert_eq!((u.line, u.column, u.offset, u.byte), (1, 3, 2, 0xe2));
        // A Latin-1 é followed by ASCII.
        let u = InvalidUtf8::find(b"mission \"caf\xe9\" {").unwrap();
        assert_eq!((u.line, u.column, u.offset, u.byte), (1, 13, 12, 0xe9));
        assert_eq!(InvalidUtf8::find("mission \"café\"".as_bytes()), None);
    }

    #[test]
    fn a_file_that_is_not_utf8_is_a_bad_spec_with_line_column_and_offset() {
        let s = read_bytes("latin1.mission", b"mission \"x\" {\n  area\xa0x\n}\n");
        let u = s.invalid_utf8.unwrap();
        assert_eq!((u.line, u.column, u.offset, u.file_offset), (2, 7, 20, 20));
        let d = s.utf8_diagnostic().unwrap();
        assert_eq!(d.code, Code::Syntax);
        assert_eq!(d.span.start, 20);
        let text = diagnostic::render(&[d], &s.name, &s.text);
        assert!(text.contains("error[E0001]"), "{text}");
        assert!(
            text.contains("byte 0xa0 at line 2, column 7 (byte offset 20)"),
            "{text}"
        );
        assert!(text.contains(":2:7"), "{text}");
        assert!(text.contains("re-save it as UTF-8"), "{text}");
        // compile_and_report refuses it (the CLI then exits 2).
        assert!(compile_and_report(&s).is_none());
        // After a byte-order mark the file offset counts the mark's 3 bytes; line and column
        // do not.
        let s = read_bytes("bom.mission", b"\xEF\xBB\xBFab\xff");
        let u = s.invalid_utf8.unwrap();
        assert_eq!((u.line, u.column, u.offset, u.file_offset), (1, 3, 2, 5));
        let text = diagnostic::render(&[s.utf8_diagnostic().unwrap()], &s.name, &s.text);
        assert!(text.contains("(byte offset 5)"), "{text}");
        // Valid UTF-8 with a byte-order mark is fine.
        let s = read_bytes("ok.mission", "\u{feff}mission \"é\"".as_bytes());
        assert_eq!(s.invalid_utf8, None);
        assert_eq!(s.text, "mission \"é\"");
    }
}
