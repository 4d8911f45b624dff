//! A violation as a mission (issue 15): the spec with each distribution replaced by its drawn
//! value, formatted by the canonical formatter (`sortie fmt`), that fails deterministically
//! under plain `sortie check`.
//!
//! The values are written as [`Model::written_text`] writes them (the number in the unit of
//! the distribution's first argument, the shortest text that reads back to the same f64), so
//! the compiled counterexample is the Plan the search or the run flew, bit for bit. For a
//! Monte Carlo run, whose engine seed is its own ([`crate::draw::run_seed`]), the `seed`
//! setting is rewritten (or written) to that seed. `expect` lines are dropped (an expected
//! violation would not fail `sortie check`); the file's header comment is replaced by one
//! that says where the counterexample came from.

use sortie_dsl::{Item, Span};

use crate::draw::Drawn;
use crate::model::Model;

/// The spec's hash in headers, as `sortie check --format json` reports it
/// (`fnv1a64:` and 16 hex digits of FNV-1a 64 over the bytes).
pub fn spec_hash(src: &str) -> String {
    sortie_checker::spec_hash(src.as_bytes())
}

/// The counterexample of `model` at `draws`; `seed` rewrites the mission seed; `header` lines
/// become `// ` comments at the top. `Err` when the result does not format (a bug).
pub fn source(
    model: &Model,
    draws: &[Drawn],
    seed: Option<u64>,
    header: &[String],
) -> Result<String, String> {
    let src = &model.src;
    let ast = &model.ast;
    let mut edits: Vec<(Span, String)> = Vec::new();
    for (i, x) in draws.iter().enumerate() {
        edits.push((model.dist_span(i), model.written_text(i, *x)));
    }
    let mut seed_written = false;
    for item in &ast.items {
        match item {
            Item::Expect(e) => edits.push((e.span, String::new())),
            Item::Setting(p) if p.key.node == "seed" => {
                if let Some(s) = seed {
                    edits.push((p.value.span(), s.to_string()));
                }
                seed_written = true;
            }
            _ => {}
        }
    }
    // The file's header (comments before `mission`) is replaced by ours.
    let keyword = src[..ast.name.span.start as usize]
        .rfind("mission")
        .unwrap_or(0);
    edits.push((Span::new(0, keyword), String::new()));
    if let (Some(s), false) = (seed, seed_written) {
        let open = src[ast.name.span.end as usize..]
            .find('{')
            .map(|k| ast.name.span.end as usize + k + 1)
            .ok_or("no `{` after the mission name")?;
        edits.push((Span::new(open, open), format!("\n  seed {s}\n")));
    }
    edits.sort_by_key(|(s, _)| std::cmp::Reverse((s.start, s.end)));
    let mut text = src.clone();
    for (span, with) in edits {
        text.replace_range(span.range(), &with);
    }
    let mut head = String::new();
    for line in header {
        head.push_str("// ");
        head.push_str(line);
        head.push('\n');
    }
    let text = format!("{head}{text}");
    sortie_dsl::format_source(&text).map_err(|e| format!("{e:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: &str = r#"// a header that goes
// expect: pass
mission "m" {
  area x -10 km .. 10 km, y -10 km .. 10 km
  duration 60 s
  step 3 s
  map {
    fr 0.005 /km^2
    threat radar gaussian { mean (normal(3 km, 300 m), uniform(-9 km, -8 km))  sigma (1 km, 1 km) }
  }
  uav a {
    start (-9 km, 0 km) heading 0 deg speed choice(40 m/s, 50 m/s)
    speed 39 m/s .. 100 m/s
    accel -10 m/s^2 .. 10 m/s^2
    turn rate 8 deg/s
    estimator truth
    guidance sch { waypoints [(9 km, 0 km) within 500 m] }
  }
  rule clear: always ptem(a) < fr
  expect violation clear
}
"#;

    /// Oracle: the counterexample compiles to exactly the Plan lowered from the draws written
    /// into the spec by the model's own slow path (a different route: AST replacement), with
    /// the seed set, and carries no distribution and no `expect`.
    #[test]
    fn the_counterexample_is_the_drawn_plan() {
        let m = Model::new(SPEC).unwrap();
        let draws = vec![
            Drawn {
                value: 3123.456789,
                choice: None,
            },
            Drawn {
                value: -8765.4321,
                choice: None,
            },
            Drawn {
                value: 50.0,
                choice: Some(1),
            },
        ];
        let text = source(&m, &draws, Some(42), &["made by a test".into()]).unwrap();
        assert!(
            text.starts_with("// made by a test\nmission \"m\" {\n  seed 42\n"),
            "{text}"
        );
        assert!(
            !text.contains("expect") && !text.contains("normal("),
            "{text}"
        );
        assert!(text.contains("3.123456789 km") && text.contains("-8.7654321 km"));
        assert_eq!(sortie_dsl::format_source(&text).unwrap(), text);
        let plan = sortie_compiler::compile(&text).plan.unwrap();
        let mut want = m.with_draws(&draws).unwrap();
        want.seed = 42;
        want.uncertainty.rules.clear();
        want.expectations.clear();
        // Source locations point into different texts; everything else is the same.
        fn strip(v: &mut serde_json::Value) {
            match v {
                serde_json::Value::Object(o) => {
                    o.remove("loc");
                    o.values_mut().for_each(strip);
                }
                serde_json::Value::Array(xs) => xs.iter_mut().for_each(strip),
                _ => {}
            }
        }
        let (mut a, mut b) = (
            serde_json::to_value(&plan).unwrap(),
            serde_json::to_value(&want).unwrap(),
        );
        strip(&mut a);
        strip(&mut b);
        assert_eq!(a, b);
        assert_eq!(spec_hash(SPEC).len(), 24);
        assert_eq!(spec_hash("a"), "fnv1a64:af63dc4c8601ec8c");
    }
}
