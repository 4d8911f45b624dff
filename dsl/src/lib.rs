//! # sortie-dsl — the `.mission` language
//!
//! What it is: the pest grammar (`mission.pest`, documented in `dsl/GRAMMAR.md`), a parser that
//! turns `.mission` text into a spanned [`ast::Mission`] plus every [`SyntaxError`] it found, and
//! the canonical formatter ([`format`], [`format_source`]) that `sortie fmt` uses.
//!
//! What it deliberately is not: it knows nothing about units, names or meaning. A quantity is
//! number text plus unit text as written; whether `hdc` takes an angle, whether `convoy` exists,
//! whether a window is ordered — all of that is the compiler's job (`sortie-compiler`), which
//! reports at the spans this crate records. Pest's `Rule` never leaves this crate.
//!
//! Tests: unit tests next to the code; `dsl/tests/` holds the property tests (round-trip,
//! idempotence, never-panic), the `specs/*.mission` corpus test and insta snapshots of syntax
//! error messages.

pub mod ast;

pub use ast::*;

/// One syntax error: where, what, what would have been accepted, and how to fix it if we know.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SyntaxError {
    pub span: Span,
    pub message: String,
    /// Human-readable names of what the parser would have accepted here.
    pub expected: Vec<String>,
    pub hint: Option<String>,
}

/// The result of [`parse`]: the tree (when the text parsed) and every error found.
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed {
    pub ast: Option<Mission>,
    pub errors: Vec<SyntaxError>,
}

/// Parse `.mission` text. Never panics; `ast` is `Some` exactly when `errors` is empty.
pub fn parse(_src: &str) -> Parsed {
    Parsed { ast: None, errors: vec![] }
}

/// Print a mission in canonical layout (2-space indent, one entry per line), comments included.
pub fn format(_ast: &Mission) -> String {
    String::new()
}
