//! The one diagnostic type of the compiler, and its renderer.
//!
//! Stages build [`Diagnostic`]s (with [`error!`](crate::error) or
//! [`bail!`](crate::bail)) and return them next to their output; only the CLI turns them into
//! text, through [`render`] (plain, for tests and pipes) or [`render_to_stderr`] (coloured on a
//! terminal). Both go through codespan-reporting, so the look is rustc's: `error[E0202]: …`,
//! `--> file:line:column`, the source line and an underline.

use crate::codes::Code;
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;

/// A byte range `start..end` into the source text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Span {
        Span {
            start,
            end: end.max(start),
        }
    }
    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

impl From<sortie_dsl::Span> for Span {
    fn from(s: sortie_dsl::Span) -> Span {
        Span::new(s.start as usize, s.end as usize)
    }
}

impl From<std::ops::Range<usize>> for Span {
    fn from(r: std::ops::Range<usize>) -> Span {
        Span::new(r.start, r.end)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Error,
    Warning,
}

/// A secondary span with its own message ("first declared here").
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

/// One problem in a `.mission` file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub code: Code,
    /// Where the problem is; the primary underline.
    pub span: Span,
    /// The headline ("expected speed, found length").
    pub message: String,
    /// Further spans; a label whose span equals `span` becomes the text under the primary
    /// underline.
    pub labels: Vec<Label>,
    /// `help:` lines.
    pub hints: Vec<String>,
}

impl Diagnostic {
    pub fn error(code: Code, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code,
            span,
            message: message.into(),
            labels: vec![],
            hints: vec![],
        }
    }
    pub fn warning(code: Code, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, span, message)
        }
    }
    pub fn with_label(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.labels.push(Label {
            span,
            message: message.into(),
        });
        self
    }
    pub fn with_hint(mut self, hint: impl Into<String>) -> Diagnostic {
        self.hints.push(hint.into());
        self
    }
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// Build a [`Diagnostic`] error: `error!(code, span, "fmt", args…; hint: "fmt", args…)`.
#[macro_export]
macro_rules! error {
    ($code:expr, $span:expr, $($msg:expr),+ ; hint: $($hint:expr),+ $(,)?) => {
        $crate::Diagnostic::error($code, $span, format!($($msg),+)).with_hint(format!($($hint),+))
    };
    ($code:expr, $span:expr, $($msg:expr),+ $(,)?) => {
        $crate::Diagnostic::error($code, $span, format!($($msg),+))
    };
}

/// Return early with an error: `bail!(code, span, "fmt", args…; hint: "…")` is
/// `return Err(error!(…))`.
///
/// ```
/// use sortie_compiler::{Code, Diagnostic, Span, bail};
///
/// fn step(seconds: f64, span: Span) -> Result<f64, Diagnostic> {
///     if seconds <= 0.0 {
///         bail!(Code::NotPositive, span, "the step must be positive, found {seconds} s"; hint: "write e.g. `step 3 s`");
///     }
///     Ok(seconds)
/// }
///
/// let d = step(0.0, Span::new(5, 8)).unwrap_err();
/// assert_eq!(d.code.as_str(), "E0305");
/// assert_eq!(d.hints, ["write e.g. `step 3 s`"]);
/// ```
#[macro_export]
macro_rules! bail {
    ($($t:tt)*) => {
        return Err($crate::error!($($t)*))
    };
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_column(src: &str, offset: usize) -> (usize, usize) {
    let offset = clamp_to_char_boundary(src, offset);
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

pub(crate) fn clamp_to_char_boundary(src: &str, mut i: usize) -> usize {
    i = i.min(src.len());
    while !src.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn to_codespan(d: &Diagnostic, src: &str) -> cs::Diagnostic<()> {
    let fix = |s: Span| {
        let a = clamp_to_char_boundary(src, s.start);
        let b = clamp_to_char_boundary(src, s.end).max(a);
        a..b
    };
    let primary_text = d
        .labels
        .iter()
        .find(|l| l.span == d.span)
        .map(|l| l.message.clone())
        .unwrap_or_default();
    let mut labels = vec![cs::Label::primary((), fix(d.span)).with_message(primary_text)];
    labels.extend(
        d.labels
            .iter()
            .filter(|l| l.span != d.span)
            .map(|l| cs::Label::secondary((), fix(l.span)).with_message(&l.message)),
    );
    let base = match d.severity {
        Severity::Error => cs::Diagnostic::error(),
        Severity::Warning => cs::Diagnostic::warning(),
    };
    base.with_code(d.code.as_str())
        .with_message(&d.message)
        .with_labels(labels)
        .with_notes(d.hints.iter().map(|h| format!("help: {h}")).collect())
}

/// ASCII drawing (`-->`, `|`, `^`) as rustc prints it; stable in snapshots and any terminal.
fn config() -> term::Config {
    term::Config {
        chars: term::Chars::ascii(),
        ..term::Config::default()
    }
}

/// Source lines longer than this are not quoted whole: a diagnostic on a 21 MB line must not
/// print 42 MB (the line and its underline).
pub const MAX_QUOTED_LINE: usize = 400;

/// The line around `offset`: its byte range.
fn line_range(src: &str, offset: usize) -> (usize, usize) {
    let offset = clamp_to_char_boundary(src, offset);
    let start = src[..offset].rfind('\n').map_or(0, |i| i + 1);
    let end = src[offset..].find('\n').map_or(src.len(), |i| offset + i);
    (start, end)
}

fn touches_long_line(d: &Diagnostic, src: &str) -> bool {
    std::iter::once(d.span)
        .chain(d.labels.iter().map(|l| l.span))
        .any(|s| {
            let (a, b) = line_range(src, s.start);
            b - a > MAX_QUOTED_LINE || s.end.saturating_sub(s.start) > MAX_QUOTED_LINE
        })
}

/// The bounded form of a diagnostic on a long line: the headline, the location, at most
/// 60 characters either side of the primary span (marked `…` where cut), and the hints.
fn render_excerpt(d: &Diagnostic, file_name: &str, src: &str) -> String {
    let (l, c) = line_column(src, d.span.start);
    let (ls, le) = line_range(src, d.span.start);
    let at = clamp_to_char_boundary(src, d.span.start);
    let from = clamp_to_char_boundary(src, at.saturating_sub(60).max(ls));
    let to = clamp_to_char_boundary(src, (at + 60).min(le));
    let sev = if d.is_error() { "error" } else { "warning" };
    let before = &src[from..at];
    let mut out = format!(
        "{sev}[{}]: {}\n  --> {file_name}:{l}:{c}\n   | {}{}{}\n   | {}{}^ (line of {} bytes, shortened)\n",
        d.code,
        d.message,
        if from > ls { "…" } else { "" },
        &src[from..to],
        if to < le { "…" } else { "" },
        if from > ls { " " } else { "" },
        " ".repeat(before.chars().count()),
        le - ls
    );
    for h in &d.hints {
        out.push_str(&format!("   = help: {h}\n"));
    }
    out.push('\n');
    out
}

/// Render diagnostics as plain text (no colour), rustc-style, in the order given.
pub fn render(diagnostics: &[Diagnostic], file_name: &str, src: &str) -> String {
    let file = SimpleFile::new(file_name, src);
    let config = config();
    let mut out = String::new();
    for d in diagnostics {
        if touches_long_line(d, src) {
            out.push_str(&render_excerpt(d, file_name, src));
            continue;
        }
        if term::emit_to_string(&mut out, &config, &file, &to_codespan(d, src)).is_err() {
            // The renderer can only fail on spans outside the file; fall back to a plain line.
            let (l, c) = line_column(src, d.span.start);
            out.push_str(&format!(
                "error[{}]: {}\n  --> {file_name}:{l}:{c}\n",
                d.code, d.message
            ));
        }
    }
    out
}

/// Render to stderr, coloured when stderr is a terminal (and `NO_COLOR` is unset).
pub fn render_to_stderr(diagnostics: &[Diagnostic], file_name: &str, src: &str) {
    use std::io::IsTerminal;
    use term::termcolor::{ColorChoice, StandardStream};
    let colour = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    if !colour {
        eprint!("{}", render(diagnostics, file_name, src));
        return;
    }
    let file = SimpleFile::new(file_name, src);
    let config = config();
    let mut stream = StandardStream::stderr(ColorChoice::Always);
    for d in diagnostics {
        if touches_long_line(d, src) {
            eprint!("{}", render_excerpt(d, file_name, src));
            continue;
        }
        let _ = term::emit_to_write_style(&mut stream, &config, &file, &to_codespan(d, src));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_rustc_style_with_line_and_column() {
        let src = "mission \"m\" {\n  speed 72 km .. 180 km/h\n}\n";
        let at = src.find("72 km").unwrap();
        let span = Span::new(at, at + 5);
        let d = error!(Code::DimensionMismatch, span, "expected speed, found length"; hint: "write {}", "72 km/h")
            .with_label(span, "this is a length");
        let text = render(&[d], "x.mission", src);
        assert!(
            text.contains("error[E0202]: expected speed, found length"),
            "{text}"
        );
        assert!(text.contains("x.mission:2:9"), "{text}");
        assert!(text.contains("^^^^^ this is a length"), "{text}");
        assert!(text.contains("help: write 72 km/h"), "{text}");
    }

    /// A diagnostic on a 2 MB line prints a bounded excerpt, not the line and its underline.
    #[test]
    fn long_lines_are_shortened() {
        let mut src = String::from("mission \"m\" { ");
        src.push_str(&"x ".repeat(1_000_000));
        src.push_str("}\n");
        let at = 500_000;
        let d = Diagnostic::error(Code::Syntax, Span::new(at, src.len() - 2), "stray token")
            .with_hint("remove it");
        let text = render(&[d], "f.mission", &src);
        assert!(text.len() < 1000, "{} bytes", text.len());
        assert!(text.contains("error[E0001]: stray token"), "{text}");
        assert!(text.contains("f.mission:1:500001"), "{text}");
        assert!(text.contains("help: remove it"), "{text}");
        assert!(text.contains("shortened"), "{text}");
    }

    #[test]
    fn out_of_range_spans_do_not_panic() {
        let d = Diagnostic::error(Code::Syntax, Span::new(100, 200), "x");
        let _ = render(&[d], "f", "é");
        assert_eq!(line_column("a\nbé c", 5), (2, 3));
        let cx = crate::cx::Cx::new("a\nbé c\n");
        for off in 0..9 {
            assert_eq!(cx.line_column(off), line_column("a\nbé c\n", off), "{off}");
        }
    }
}
