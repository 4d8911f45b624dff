//! Uncertain values and probabilistic rules (issue 11): they parse (with pest: the descent
//! reader defers), format canonically and round-trip.

use sortie_dsl::{DistKind, Item, ProbBody, Value, format_source, parse};

const SRC: &str = r#"mission "m" {
  confidence 0.99

  map {
    fr 0.005 /km^2
    threat radar gaussian {
      mean (normal(3 km, 300 m), truncnormal(-9 km, 200 m, -10 km, -8 km))
      velocity (0 m/s, uniform(12 m/s, 18 m/s))
      sigma choice(1 km, 2 km, 3 km) .. 4 km
    }
  }

  rule clear: always ptem(a) < fr
  rule safe: P(always ptem(a) < fr) >= 0.99
  rule q: quantile 0.05 of margin(clear) >= 0.001 /km^2

  check separation(all) >= 250 m with probability >= 0.999
}
"#;

#[test]
fn distributions_and_probabilistic_rules_parse() {
    let p = parse(SRC);
    assert!(p.errors.is_empty(), "{:?}", p.errors);
    let m = p.ast.unwrap();
    let mut kinds = Vec::new();
    for i in &m.items {
        if let Item::Map(map) = i {
            for e in &map.entries {
                if let sortie_dsl::MapEntry::Threat(t) = e {
                    for prm in &t.params {
                        collect(&prm.value, &mut kinds);
                    }
                }
            }
        }
    }
    assert_eq!(
        kinds,
        [
            DistKind::Normal,
            DistKind::TruncNormal,
            DistKind::Uniform,
            DistKind::Choice
        ]
    );
    let probs: Vec<&ProbBody> = m
        .items
        .iter()
        .filter_map(|i| match i {
            Item::ProbRule(r) => Some(&r.body),
            _ => None,
        })
        .collect();
    assert!(matches!(probs[0], ProbBody::P { threshold, .. } if threshold.text == "0.99"));
    assert!(
        matches!(probs[1], ProbBody::Quantile { q, rule, .. } if q.text == "0.05" && rule.node == "clear")
    );
    let check = m.items.iter().find_map(|i| match i {
        Item::Check(c) => Some(c),
        _ => None,
    });
    assert_eq!(
        check.unwrap().probability.as_ref().unwrap().threshold.text,
        "0.999"
    );
}

fn collect(v: &Value, out: &mut Vec<DistKind>) {
    match v {
        Value::Dist(d) => out.push(d.kind.node),
        Value::Tuple(xs, _) => xs.iter().for_each(|x| collect(x, out)),
        Value::Range(a, b, _) => {
            collect(a, out);
            collect(b, out);
        }
        _ => {}
    }
}

#[test]
fn the_canonical_form_is_a_fixed_point() {
    let once = format_source(SRC).unwrap();
    assert_eq!(once, SRC, "the source is written canonically");
    let messy = SRC
        .replace("normal(3 km, 300 m)", "normal( 3 km ,300 m )")
        .replace("P(always", "P( always");
    assert_eq!(format_source(&messy).unwrap(), SRC);
}

#[test]
fn words_that_look_like_distributions_are_still_names() {
    // `uniform` as a threat kind, `normal` as a name: not distributions (no parenthesis).
    let src = "mission \"m\" {\n  map {\n    threat depot uniform {\n      x -6 km .. -4 km\n    }\n  }\n  estimator normal\n}\n";
    let p = parse(src);
    assert!(p.errors.is_empty(), "{:?}", p.errors);
}
