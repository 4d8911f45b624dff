//! Syntax-error messages a person reads: snapshots (review with `cargo insta review`), plus the
//! never-panic guarantees on hostile input (deep nesting, long chains, huge numbers).

use sortie_dsl::parse;

/// Render the errors of `src` the way a reviewer wants to read them: position, message,
/// expected set, hint.
fn render(src: &str) -> String {
    let parsed = parse(src);
    assert!(parsed.ast.is_none(), "expected a syntax error in:\n{src}");
    let mut out = String::new();
    for e in &parsed.errors {
        let start = e.span.start as usize;
        let line = src[..start].matches('\n').count() + 1;
        let col = start - src[..start].rfind('\n').map_or(0, |i| i + 1) + 1;
        out.push_str(&format!("{line}:{col}: {}\n", e.message));
        if !e.expected.is_empty() {
            out.push_str(&format!("  expected: {}\n", e.expected.join(" | ")));
        }
        if let Some(h) = &e.hint {
            out.push_str(&format!("  hint: {h}\n"));
        }
    }
    out
}

fn wrap(body: &str) -> String {
    format!("mission \"m\" {{\n{body}\n}}\n")
}

#[test]
fn misspelled_unit() {
    insta::assert_snapshot!(render(&wrap(
        "  uav hawk {\n    speed 72 kmh .. 180 km/h\n  }"
    )));
}

#[test]
fn missing_closing_brace() {
    insta::assert_snapshot!(render(
        "mission \"m\" {\n  uav hawk {\n    turn rate 10 deg/s\n"
    ));
}

#[test]
fn equals_in_a_rule() {
    insta::assert_snapshot!(render(&wrap("  rule r: always ptem(hawk) = fr")));
}

#[test]
fn unknown_strategy() {
    insta::assert_snapshot!(render(&wrap("  uav hawk {\n    guidance tpz { }\n  }")));
}

#[test]
fn unknown_threat_kind() {
    insta::assert_snapshot!(render(&wrap(
        "  map {\n    threat a gausian { mean (0 km, 0 km) }\n  }"
    )));
}

#[test]
fn key_without_value() {
    insta::assert_snapshot!(render(&wrap("  seed")));
}

#[test]
fn unterminated_string() {
    insta::assert_snapshot!(render("mission \"m {\n  seed 7\n}\n"));
}

#[test]
fn misspelled_header() {
    insta::assert_snapshot!(render("mision \"m\" { }"));
}

#[test]
fn deep_brackets_are_an_error_not_a_crash() {
    let src = wrap(&format!(
        "  rule r: {}x(a){} < 1",
        "(".repeat(100_000),
        ")".repeat(100_000)
    ));
    insta::assert_snapshot!(render(&src));
}

#[test]
fn long_chains_do_not_overflow() {
    // Unary minus, `not`, and long sums are repetitions in the grammar; the tree depth is capped.
    let negs = wrap(&format!("  rule r: {}x(a) < 1", "-".repeat(200_000)));
    assert!(!parse(&negs).errors.is_empty());
    let nots = wrap(&format!("  rule r: {}x(a) < 1", "not ".repeat(50_000)));
    assert!(!parse(&nots).errors.is_empty());
    let sum = wrap(&format!("  rule r: x(a){} < 1", " + 1".repeat(50_000)));
    assert!(!parse(&sum).errors.is_empty());
    let ands = wrap(&format!(
        "  rule r: x(a) < 1{}",
        " and x(a) < 1".repeat(20_000)
    ));
    assert!(!parse(&ands).errors.is_empty());
    // Within the cap they parse.
    let ok = wrap(&format!("  rule r: {}x(a) < 1", "-".repeat(50)));
    assert!(parse(&ok).errors.is_empty(), "{:?}", parse(&ok).errors);
}

#[test]
fn huge_numbers_parse_as_text() {
    let src = wrap(&format!("  seed {}", "9".repeat(10_000)));
    let p = parse(&src);
    assert!(p.errors.is_empty());
    let m = p.ast.unwrap();
    let sortie_dsl::Item::Setting(s) = &m.items[0] else {
        panic!()
    };
    let sortie_dsl::Value::Number(n) = &s.value else {
        panic!()
    };
    assert_eq!(n.text.len(), 10_000);
    assert!(n.value().is_infinite());
}

#[test]
fn spans_are_byte_offsets() {
    // A multi-byte character before the item: spans count bytes, as pest does.
    let src = "// é\nmission \"m\" {\n  seed 7\n}\n";
    let m = parse(src).ast.unwrap();
    let sortie_dsl::Item::Setting(s) = &m.items[0] else {
        panic!()
    };
    assert_eq!(&src[s.span.range()], "seed 7");
    assert_eq!(&src[s.key.span.range()], "seed");
}
