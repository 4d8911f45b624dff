//! Property tests: the compiler never panics.
//!
//! - forall bytes b. compile(b) returns, and every diagnostic renders with `file:line:column`;
//! - forall spec s, mutation m. compile(m(s)) compiles, or reports errors with `line:column`.
//!
//! Run longer with `PROPTEST_CASES=100000 cargo test -p sortie-compiler --test props`.

use proptest::prelude::*;
use std::path::Path;

fn specs() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mission"))
        .collect();
    v.sort();
    v.into_iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect()
}

/// Compile and check the output is well-formed: a Plan and no error, or errors that render
/// with a line and column.
#[track_caller]
fn check(src: &str) {
    let compiled = sortie_compiler::compile(src);
    assert_eq!(compiled.plan.is_some(), !compiled.has_errors());
    if compiled.has_errors() {
        let text = sortie_compiler::render(&compiled.diagnostics, "p.mission", src);
        let has_loc = text.lines().any(|l| {
            l.trim_start()
                .strip_prefix("--> p.mission:")
                .is_some_and(|rest| {
                    let mut it = rest.split(':');
                    matches!(
                        (
                            it.next().map(str::parse::<u32>),
                            it.next().map(str::parse::<u32>)
                        ),
                        (Some(Ok(_)), Some(Ok(_)))
                    )
                })
        });
        assert!(has_loc, "no line:column in\n{text}");
        for d in &compiled.diagnostics {
            assert!(d.code.as_str().starts_with('E'));
        }
    }
}

/// Tokens that make mutations likely to stay near the grammar.
const TOKENS: &[&str] = &[
    "{", "}", "(", ")", "[", "]", ",", "..", " ", "\n", "-", "0", "1e400", "km", "m/s", "/km^2",
    "deg", "s", "t", "at", "x", "speed", "heading", "hawk", "convoy", "always", "<", ">=", "^",
    "*", "/", "sin(", "\"", "//",
];

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Insert(usize, usize),
    Duplicate(usize, usize),
    Digit(usize, u8),
}

fn apply(src: &str, muts: &[Mutation]) -> String {
    let mut b: Vec<u8> = src.as_bytes().to_vec();
    for m in muts {
        if b.is_empty() {
            break;
        }
        let at = |i: usize| i % b.len();
        match *m {
            Mutation::Delete(i, n) => {
                let s = at(i);
                let e = (s + n % 40).min(b.len());
                b.drain(s..e);
            }
            Mutation::Insert(i, t) => {
                let s = at(i);
                let tok = TOKENS[t % TOKENS.len()].as_bytes();
                b.splice(s..s, tok.iter().copied());
            }
            Mutation::Duplicate(i, n) => {
                let s = at(i);
                let e = (s + n % 200).min(b.len());
                let piece = b[s..e].to_vec();
                b.splice(e..e, piece);
            }
            Mutation::Digit(i, d) => {
                let s = at(i);
                if b[s].is_ascii_digit() {
                    b[s] = b'0' + d % 10;
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<usize>()).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, t)| Mutation::Insert(i, t)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, n)| Mutation::Duplicate(i, n)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, d)| Mutation::Digit(i, d)),
    ]
}

proptest! {
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn mutated_specs_never_panic(which in any::<usize>(), muts in proptest::collection::vec(mutation(), 1..6)) {
        let all = specs();
        let src = &all[which % all.len()];
        check(&apply(src, &muts));
    }
}

#[test]
fn the_specs_themselves_compile() {
    for s in specs() {
        check(&s);
        assert!(sortie_compiler::compile(&s).plan.is_some());
    }
}
