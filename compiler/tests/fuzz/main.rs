//! A stable-toolchain fuzz harness for the compiler's entry points: a deterministic mutator over
//! the corpus (`specs/`, `tests/ui/`, the regression corpus `tests/fuzz/regressions/`) and the
//! grammar's tokens, driven by `cargo test`.
//!
//! Every input goes through [`sortie_compiler::compile`] (parse, lower, validate, estimate the
//! work) under `catch_unwind`, and, when it compiles, through the canonical formatter and back
//! (`format` must give text that parses). What must hold for every input: no panic, and the
//! formatter round-trips. A failing input is written to `target/fuzz-found/` and named in the
//! failure; copy it into `tests/fuzz/regressions/` (one file per case) when fixing it, so it is
//! replayed forever after.
//!
//! `SORTIE_FUZZ_N` sets the number of mutants (default 3000, what CI runs); `SORTIE_FUZZ_SEED`
//! the first seed. The count run before landing and what it found are in `docs/reliability.md`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// SplitMix64: small, fast, deterministic (the harness must replay a seed exactly).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

/// Tokens of the grammar and values that have broken parsers before: keywords, units, extreme
/// numbers, brackets, comments, strings, a byte-order mark, multi-byte characters.
const TOKENS: &[&str] = &[
    "mission",
    "map",
    "threat",
    "zone",
    "uav",
    "target",
    "team",
    "predict",
    "terrain",
    "rule",
    "check",
    "always",
    "eventually",
    "until",
    "and",
    "or",
    "not",
    "implies",
    "gaussian",
    "uniform",
    "polygon",
    "circle",
    "guidance",
    "tps",
    "sch",
    "sim",
    "point-search",
    "gradient",
    "virtual-target",
    "standoff",
    "cmommt",
    "track",
    "proximity",
    "hdc",
    "waypoints",
    "within",
    "between",
    "start",
    "heading",
    "bearing",
    "speed",
    "accel",
    "turn rate",
    "duration",
    "step",
    "dynamics step",
    "area",
    "fr",
    "fmax",
    "sigma",
    "mean",
    "velocity",
    "active",
    "at",
    "cells",
    "samples",
    "output step",
    "diffusion",
    "band",
    "grid",
    "from",
    "to",
    "golden",
    "seed",
    "speed(t) =",
    "heading(t) =",
    "sqrt(",
    "ln(",
    "exp(",
    "tan(",
    "atan2(",
    "min(",
    "max(",
    "clamp(",
    "dist(",
    "ptem(",
    " t ",
    "km",
    "m",
    "s",
    "min",
    "h",
    "deg",
    "rad",
    "km/h",
    "m/s",
    "m/s^2",
    "deg/s",
    "/km^2",
    "m^2/s",
    "1e308",
    "1e-320",
    "1e400",
    "-0",
    "0",
    "NaN",
    "inf",
    "18446744073709551616",
    "4294967296",
    "0.000000001",
    "-1e9",
    "1e20",
    "(",
    ")",
    "{",
    "}",
    "[",
    "]",
    ",",
    "..",
    ":",
    "=",
    "<",
    "<=",
    ">",
    ">=",
    "+",
    "-",
    "*",
    "/",
    "^",
    "//",
    "/*",
    "*/",
    "\"",
    "\n",
    "\t",
    " ",
    "\u{feff}",
    "é",
    "→",
    "\u{0}",
    "((((((((((",
    "))))))))))",
];

fn mutate(rng: &mut Rng, src: &[u8], corpus: &[Vec<u8>]) -> Vec<u8> {
    let mut v = src.to_vec();
    for _ in 0..1 + rng.below(4) {
        let n = v.len();
        let at = rng.below(n + 1);
        match rng.below(9) {
            0 if n > 0 => v[rng.below(n)] ^= 1 << rng.below(8),
            1 if n > 0 => {
                let len = rng.below(16.min(n - at.min(n)) + 1);
                v.drain(at.min(n)..(at + len).min(n));
            }
            2 | 3 => {
                let t = TOKENS[rng.below(TOKENS.len())].as_bytes();
                v.splice(at..at, t.iter().copied());
            }
            4 if n > 0 => {
                // Duplicate a range (repetition stresses limits and duplicate checks).
                let a = rng.below(n);
                let b = (a + 1 + rng.below(64)).min(n);
                let piece = v[a..b].to_vec();
                v.splice(at..at, piece);
            }
            5 => {
                // Splice a range of another corpus file.
                let other = &corpus[rng.below(corpus.len())];
                if !other.is_empty() {
                    let a = rng.below(other.len());
                    let b = (a + 1 + rng.below(200)).min(other.len());
                    v.splice(at..at, other[a..b].iter().copied());
                }
            }
            6 => {
                // Replace a number with an extreme one.
                if let Some(p) = v.iter().skip(at).position(u8::is_ascii_digit) {
                    let p = at + p;
                    let e = v[p..]
                        .iter()
                        .position(|c| !(c.is_ascii_digit() || *c == b'.' || *c == b'e'))
                        .map_or(v.len(), |k| p + k);
                    let t = [
                        "1e308",
                        "1e-320",
                        "0",
                        "-5",
                        "1e9",
                        "0.0000001",
                        "7",
                        "100000",
                    ][rng.below(8)];
                    v.splice(p..e, t.bytes());
                }
            }
            7 if n > 0 => {
                let b = (at + rng.below(32)).min(n);
                v.truncate(b.max(at.min(n)));
            }
            _ => {
                let c = rng.next() as u8;
                v.insert(at, c);
            }
        }
    }
    v
}

fn corpus_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in [
        root.join("../specs"),
        root.join("tests/ui"),
        root.join("tests/fuzz/regressions"),
    ] {
        let Ok(rd) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut files: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "mission"))
            .collect();
        files.sort();
        out.extend(files);
    }
    out
}

/// What must hold for one input (`Ok(compiled)`); `Err` describes the failure.
fn one(input: &[u8]) -> Result<bool, String> {
    let Ok(text) = std::str::from_utf8(input) else {
        return Ok(false); // `SourceFile::read` refuses non-UTF-8 before compiling.
    };
    let compiled = catch_unwind(AssertUnwindSafe(|| sortie_compiler::compile(text)))
        .map_err(|p| format!("compile panicked: {}", panic_text(&p)))?;
    // `compile` reads a leading byte-order mark as whitespace; the dsl is given the text after it.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let parsed = catch_unwind(AssertUnwindSafe(|| sortie_dsl::parse(text)))
        .map_err(|p| format!("parse panicked: {}", panic_text(&p)))?;
    let pest = catch_unwind(AssertUnwindSafe(|| sortie_dsl::parse_pest(text)))
        .map_err(|p| format!("parse_pest panicked: {}", panic_text(&p)))?;
    if parsed != pest {
        return Err("the hand-written reader and pest disagree".into());
    }
    if compiled.plan.is_some() {
        let ast = parsed.ast.ok_or("compiled but does not parse")?;
        let formatted = catch_unwind(AssertUnwindSafe(|| sortie_dsl::format(&ast)))
            .map_err(|p| format!("format panicked: {}", panic_text(&p)))?;
        let again = sortie_dsl::parse(&formatted);
        if again.ast.is_none() {
            return Err(format!(
                "the formatted text does not parse: {:?}\n--- formatted ---\n{formatted}",
                again.errors
            ));
        }
    }
    Ok(compiled.plan.is_some())
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "(non-string panic)".into())
}

fn save(input: &[u8], seed: u64) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fuzz-found");
    let _ = std::fs::create_dir_all(&dir);
    let p = dir.join(format!("case-{seed}.mission"));
    let _ = std::fs::write(&p, input);
    p
}

/// Every regression case (and every corpus file) still holds.
#[test]
fn the_corpus_and_the_regressions_hold() {
    let files = corpus_files();
    assert!(files.len() > 50, "corpus too small: {}", files.len());
    let regressions = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz/regressions");
    assert!(
        files.iter().any(|f| f.starts_with(&regressions)),
        "the regression corpus is empty"
    );
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        if let Err(e) = one(&bytes) {
            panic!("{}: {e}", f.display());
        }
    }
}

/// The mutator: `SORTIE_FUZZ_N` mutants (default 3000) from `SORTIE_FUZZ_SEED` (default 1).
#[test]
fn mutants_never_panic_and_format_round_trips() {
    let n: u64 = std::env::var("SORTIE_FUZZ_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    let seed0: u64 = std::env::var("SORTIE_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let corpus: Vec<Vec<u8>> = corpus_files()
        .iter()
        .map(|f| std::fs::read(f).unwrap())
        .collect();
    // Quiet the default hook: a panic is reported below, with its input.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut failures = Vec::new();
    let mut compiled = 0u64;
    let start = std::time::Instant::now();
    let mut slowest = (std::time::Duration::ZERO, 0u64);
    for k in 0..n {
        let seed = seed0.wrapping_add(k);
        let mut rng = Rng(seed);
        let base = &corpus[rng.below(corpus.len())];
        // Mutants of mutants reach further from the corpus.
        let mut input = mutate(&mut rng, base, &corpus);
        for _ in 0..rng.below(3) {
            input = mutate(&mut rng, &input, &corpus);
        }
        let t0 = std::time::Instant::now();
        let r = one(&input);
        let dt = t0.elapsed();
        if dt > slowest.0 {
            slowest = (dt, seed);
        }
        if r == Ok(true) {
            compiled += 1;
        }
        if let Err(e) = r {
            let p = save(&input, seed);
            failures.push(format!("seed {seed} ({}): {e}", p.display()));
            if failures.len() >= 10 {
                break;
            }
        }
    }
    std::panic::set_hook(hook);
    eprintln!(
        "fuzz: {n} mutants from seed {seed0}, {compiled} compiled, {} failures, {:.1} s, slowest {:?} (seed {})",
        failures.len(),
        start.elapsed().as_secs_f64(),
        slowest.0,
        slowest.1
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
