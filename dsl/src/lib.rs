//! # sortie-dsl — the `.mission` language
//!
//! What it is: the pest grammar (`mission.pest`, documented in `dsl/GRAMMAR.md`), a parser that
//! turns `.mission` text into a spanned [`ast::Mission`] plus every [`SyntaxError`] it found, and
//! the canonical formatter ([`format()`], [`format_source`]) that `sortie fmt` uses.
//!
//! What it deliberately is not: it knows nothing about units, names or meaning. A quantity is
//! number text plus unit text as written; whether `hdc` takes an angle, whether `convoy` exists,
//! whether a window is ordered — all of that is the compiler's job (`sortie-compiler`), which
//! reports at the spans this crate records. Pest's `Rule` never leaves this crate.
//!
//! Guarantees: [`parse()`] never panics (random bytes, truncated files, huge numbers, deep nesting:
//! brackets deeper than [`MAX_NESTING`] and trees deeper than [`MAX_TREE_DEPTH`] are syntax
//! errors). `parse(format(m)) == m` modulo spans, and `format` is idempotent.
//!
//! Speed: [`parse()`] reads the text with a hand-written recursive-descent parser (`descent.rs`)
//! that mirrors the grammar rule for rule and gives a tree only where pest would give the same
//! one, spans included; anything else — every syntax error — is parsed by pest, whose result is
//! the answer. So pest's grammar stays the definition of the language and the source of every
//! error message. [`parse_pest`] is the pest path alone, the reference `parse` is tested against
//! (`dsl/tests/props.rs`).
//!
//! Public surface: [`parse()`] → [`Parsed`] `{ ast: Option<Mission>, errors: Vec<SyntaxError> }`;
//! [`format()`] (tree → canonical text, comments included); [`format_source`] (text → canonical
//! text, refusing with [`FormatError`] rather than lose a comment or change the tree); the AST
//! types re-exported from [`ast`]; [`Mission::erase_spans`] to compare trees modulo layout.
//!
//! Decisions a reader of the AST needs (details in `dsl/GRAMMAR.md`):
//! - blocks hold generic [`Param`]s `key value`; two-word keys (`turn rate`) have one space;
//! - clauses produce [`Value::With`] (head + sub-params: `start`, `estimator`, `peak`, `disk`,
//!   waypoints) or [`Value::Params`] (sub-params only: `area`, `grid`, `response`, `sensor`,
//!   `link`, `collision`, `kd`, `smoothing`, `well-clear`); a clause with a head and no
//!   sub-params is just its head value;
//! - a polygon zone's list is the param `vertices`; a circle's are `center` and `radius`;
//! - `v at t` is [`Value::Timed`] with one or more keys, always (even a single one);
//! - prefix temporal operators bind tightly: `always φ and ψ` is `(always φ) and ψ`.
//!
//! Tests: unit tests next to the code; `dsl/tests/` holds the property tests (round-trip,
//! idempotence, never-panic; run longer with `PROPTEST_CASES=100000 cargo test -p sortie-dsl`),
//! the `specs/*.mission` corpus test and insta snapshots of syntax-error messages.

pub mod ast;
mod descent;
mod format;
mod parse;
#[doc(hidden)]
pub mod testing;
mod tree;

pub use ast::*;
pub use format::{FormatError, format, format_source};
pub use parse::{MAX_NESTING, MAX_TREE_DEPTH, UNITS, foreign_unit_uses};

/// One syntax error: where, what, what would have been accepted, and how to fix it if we know.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SyntaxError {
    pub span: Span,
    pub message: String,
    /// Human-readable names of what the parser would have accepted here.
    pub expected: Vec<String>,
    pub hint: Option<String>,
    /// A second place the reader needs to see, with its label (e.g. the `{` that is never
    /// closed when the file ends early).
    pub related: Option<(Span, String)>,
}

/// The result of [`parse()`]: the tree (when the text parsed) and every error found.
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed {
    pub ast: Option<Mission>,
    pub errors: Vec<SyntaxError>,
}

/// Parse `.mission` text. Never panics; `ast` is `Some` exactly when `errors` is empty.
/// (pest stops at the first syntax error, so today there is at most one.)
pub fn parse(src: &str) -> Parsed {
    parse::parse(src)
}

/// [`parse()`] with pest alone (no hand-written reader): the reference `parse` must equal for every
/// input (tree, spans, comments, errors).
#[doc(hidden)]
pub fn parse_pest(src: &str) -> Parsed {
    parse::parse_pest(src)
}

/// [`parse()`], and whether the hand-written reader made the tree (`false`: pest did, or the text
/// has errors). For tests.
#[doc(hidden)]
pub fn parse_traced(src: &str) -> (Parsed, bool) {
    parse::parse_with(src, true)
}
