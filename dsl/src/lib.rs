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
//! Guarantees: [`parse`] never panics (random bytes, truncated files, huge numbers, deep nesting:
//! brackets deeper than [`MAX_NESTING`] and trees deeper than [`MAX_TREE_DEPTH`] are syntax
//! errors). `parse(format(m)) == m` modulo spans, and `format` is idempotent.
//!
//! Speed: a `map` block with many threats/zones (the compiler benchmark's 10,000) is cut at entry
//! starts and its chunks parsed on rayon threads with the same grammar (`parse.rs` says why the
//! tree is the same); anything doubtful falls back to one parse of the whole file, so errors are
//! always that parse's. [`parse_sequential`] is the single parse, the reference `parse` is
//! tested against (`dsl/tests/props.rs`); the tree does not depend on the thread count.
//!
//! Public surface: [`parse`] → [`Parsed`] `{ ast: Option<Mission>, errors: Vec<SyntaxError> }`;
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
mod format;
mod parse;
#[doc(hidden)]
pub mod testing;

pub use ast::*;
pub use format::{FormatError, format, format_source};
pub use parse::{MAX_NESTING, MAX_TREE_DEPTH, UNITS};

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
/// (pest stops at the first syntax error, so today there is at most one.)
pub fn parse(src: &str) -> Parsed {
    parse::parse(src)
}

/// [`parse`] without the parallel path: one pest parse of the whole file. `parse` gives the same
/// result (tree, spans, comments, errors) for every input; this is the reference it is tested
/// against (`dsl/tests/parallel.rs`).
pub fn parse_sequential(src: &str) -> Parsed {
    parse::parse_sequential(src)
}

/// [`parse`] cutting every `map` block with at least `min_entries` threats/zones into chunks of
/// `per_chunk` entries (small values exercise the parallel path on small files), and whether the
/// parallel path made the tree (`false`: it fell back to the single parse). For tests.
#[doc(hidden)]
pub fn parse_chunked(src: &str, min_entries: usize, per_chunk: usize) -> (Parsed, bool) {
    parse::parse_with(
        src,
        Some(parse::Chunking {
            min_entries,
            per_chunk,
        }),
    )
}
