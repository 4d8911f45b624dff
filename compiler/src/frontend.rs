//! The seam to `sortie-dsl`: parsing and formatting, with syntax errors as [`Diagnostic`]s.

use crate::{Code, Diagnostic};
use sortie_dsl::{Mission, SyntaxError};

fn syntax_diagnostic(e: &SyntaxError) -> Diagnostic {
    // A unit the language lacks (`144 kmh`) is an unknown unit wherever the parser noticed it.
    // A word where a strategy, team kind or threat kind belongs (`guidance gradiant`) is an
    // unknown keyword, as for an unknown setting or function.
    let code = if e.message.contains("is not a unit (after") {
        Code::UnknownUnit
    } else if ["a guidance strategy", "a team kind", "a threat kind"]
        .iter()
        .any(|k| e.message.starts_with(&format!("expected {k} ")))
        && !e.message.ends_with("found end of file")
    {
        Code::UnknownKeyword
    } else {
        Code::Syntax
    };
    let mut d = Diagnostic::error(code, e.span.into(), e.message.clone());
    // The label lists what was expected, unless the message already says so ("unexpected `;`"
    // does not).
    let says_expected = e
        .message
        .split(|c: char| !c.is_alphanumeric())
        .any(|w| w == "expected");
    if !e.expected.is_empty() && !says_expected {
        d = d.with_label(e.span.into(), format!("expected {}", join_or(&e.expected)));
    }
    if let Some((span, label)) = &e.related {
        d = d.with_label((*span).into(), label.clone());
    }
    if let Some(h) = &e.hint {
        d = d.with_hint(h.clone());
    }
    d
}

fn join_or(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {}", init.join(", "), last),
    }
}

/// Parse; `Err` carries every syntax error.
pub fn parse(src: &str) -> Result<Mission, Vec<Diagnostic>> {
    let parsed = sortie_dsl::parse(src);
    match parsed.ast {
        Some(ast) if parsed.errors.is_empty() => Ok(ast),
        _ => {
            let mut diags: Vec<Diagnostic> = parsed.errors.iter().map(syntax_diagnostic).collect();
            if diags.is_empty() {
                diags.push(Diagnostic::error(
                    Code::Syntax,
                    crate::Span::new(0, 0),
                    "the file could not be parsed",
                ));
            }
            Err(diags)
        }
    }
}

/// Why [`format`] gave no output.
#[derive(Debug, Clone, PartialEq)]
pub enum FormatFailure {
    /// The text does not parse (a spec error: exit 2).
    Syntax(Vec<Diagnostic>),
    /// The formatter could not preserve the file (a bug: exit 3).
    Internal(String),
}

/// The canonical form of `src` (checked by the dsl to parse back to the same mission with the
/// same comments), or why there is none; the text is then left as it is.
pub fn format(src: &str) -> Result<String, FormatFailure> {
    match sortie_dsl::format_source(src) {
        Ok(out) => Ok(out),
        Err(sortie_dsl::FormatError::Syntax(errors)) => {
            let mut diags: Vec<Diagnostic> = errors.iter().map(syntax_diagnostic).collect();
            if diags.is_empty() {
                diags.push(Diagnostic::error(
                    Code::Syntax,
                    crate::Span::new(0, 0),
                    "the file could not be parsed",
                ));
            }
            Err(FormatFailure::Syntax(diags))
        }
        Err(e) => Err(FormatFailure::Internal(e.to_string())),
    }
}
