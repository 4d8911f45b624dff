//! Properties of the parser and the formatter.
//!
//! - `forall generated mission m. parse(format(m)) == m` (modulo spans), and `format` is
//!   idempotent on its own output;
//! - `forall spec s, comments c inserted on their own lines. format_source(s + c)` keeps every
//!   comment, in order;
//! - `forall bytes b. parse(b)` does not panic; `forall spec s, mutation μ. parse(μ(s))` does not
//!   panic, and when it parses, `format_source` round-trips it.
//!
//! Run longer with `PROPTEST_CASES=100000 cargo test -p sortie-dsl --test props`.

use proptest::prelude::*;
use proptest::strategy::Strategy;
use sortie_dsl::testing::generated_spec;
use sortie_dsl::{
    BinOp, Bound, Check, CmpOp, Dist, DistKind, Expr, Formula, Guidance, Ident, Item, Law, LawVar,
    Map, MapEntry, Mission, Number, Param, Phase, Predict, Property, Quantity, Rule, Selection,
    Span, Spanned, Target, TargetEntry, Team, TeamKind, Terrain, Threat, ThreatKind, Timed, Uav,
    UavEntry, Value, Window, Zone, ZoneShape, format, format_source, parse,
};

// ------------------------------------------------------------------------------------------------
// Generators (every tree respects the grammar; spans are all `Span::DUMMY`)
// ------------------------------------------------------------------------------------------------

const D: Span = Span::DUMMY;

fn id(s: &str) -> Ident {
    Spanned::new(s.to_string(), D)
}

fn unsigned_text() -> impl Strategy<Value = String> {
    prop_oneof![
        (0u32..100_000).prop_map(|n| n.to_string()),
        (0u32..1000, 1u32..100_000).prop_map(|(a, b)| format!("{a}.{b}")),
        Just("0.00002".to_string()),
        Just("1e-6".to_string()),
        Just("2.5E+3".to_string()),
    ]
}

fn signed_text() -> impl Strategy<Value = String> {
    (any::<bool>(), unsigned_text()).prop_map(|(neg, t)| if neg { format!("-{t}") } else { t })
}

fn unit() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "m", "km", "ft", "nmi", "s", "min", "h", "deg", "rad", "m/s", "km/h", "kt", "m/s^2",
        "/km^2", "/m^2", "deg/s", "/s", "m^2/s",
    ])
    .prop_map(str::to_string)
}

fn number(text: impl Strategy<Value = String>) -> impl Strategy<Value = Number> {
    text.prop_map(|text| Number { text, span: D })
}

fn quantity(text: impl Strategy<Value = String>) -> impl Strategy<Value = Quantity> {
    (number(text), unit()).prop_map(|(number, u)| Quantity {
        number,
        unit: id(&u),
        span: D,
    })
}

/// A value-context scalar: number or quantity, sign included in the text.
fn scalar() -> BoxedStrategy<Value> {
    let plain = prop_oneof![
        number(signed_text()).prop_map(Value::Number),
        quantity(signed_text()).prop_map(Value::Quantity)
    ];
    // Uncertain values (issue 11): any kind, one to four plain arguments (arity is the
    // compiler's business).
    let dist = (
        prop::sample::select(DistKind::ALL.to_vec()),
        prop::collection::vec(plain.clone(), 1..5),
    )
        .prop_map(|(k, args)| {
            Value::Dist(Dist {
                kind: Spanned::new(k, D),
                args,
                span: D,
            })
        });
    prop_oneof![4 => plain, 1 => dist].boxed()
}

fn name() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "hawk", "convoy", "kite", "a1", "x_2", "point-b", "t", "fr", "A2",
    ])
    .prop_map(str::to_string)
}

fn word() -> impl Strategy<Value = Value> {
    prop_oneof![
        name().prop_map(|n| Value::Ident(id(&n))),
        Just(Value::Ident(id("1d")))
    ]
}

fn string() -> impl Strategy<Value = Value> {
    "[a-z \"\\\\/.é]{0,12}".prop_map(|s| Value::Str(id(&s)))
}

fn tuple() -> BoxedStrategy<Value> {
    prop::collection::vec(scalar(), 1..4)
        .prop_map(|v| Value::Tuple(v, D))
        .boxed()
}

fn range() -> BoxedStrategy<Value> {
    (scalar(), scalar())
        .prop_map(|(a, b)| Value::Range(Box::new(a), Box::new(b), D))
        .boxed()
}

fn timed() -> BoxedStrategy<Timed> {
    (prop_oneof![tuple(), scalar()], scalar())
        .prop_map(|(value, at)| Timed { value, at, span: D })
        .boxed()
}

fn sub(key: &'static str, v: BoxedStrategy<Value>) -> BoxedStrategy<Param> {
    v.prop_map(move |value| Param {
        key: id(key),
        value,
        span: D,
    })
    .boxed()
}

fn waypoint() -> BoxedStrategy<Value> {
    (
        tuple(),
        proptest::option::of(scalar()),
        proptest::option::of(range()),
    )
        .prop_map(|(head, within, between)| {
            let mut subs = vec![];
            if let Some(w) = within {
                subs.push(Param {
                    key: id("within"),
                    value: w,
                    span: D,
                });
            }
            if let Some(b) = between {
                subs.push(Param {
                    key: id("between"),
                    value: b,
                    span: D,
                });
            }
            if subs.is_empty() {
                head
            } else {
                Value::With(Box::new(head), subs, D)
            }
        })
        .boxed()
}

fn list() -> BoxedStrategy<Value> {
    let item = prop_oneof![
        timed().prop_map(|t| Value::Timed(vec![t], D)),
        waypoint(),
        range(),
        scalar(),
        string(),
        word(),
    ];
    prop::collection::vec(item, 0..5)
        .prop_map(|v| Value::List(v, D))
        .boxed()
}

/// A generic value (what `key value` accepts), `depth` bounding nested blocks.
fn value(depth: u32) -> BoxedStrategy<Value> {
    let leaf = prop_oneof![
        prop::collection::vec(timed(), 1..4).prop_map(|v| Value::Timed(v, D)),
        range(),
        scalar(),
        tuple(),
        list(),
        string(),
        word(),
    ];
    if depth == 0 {
        leaf.boxed()
    } else {
        prop_oneof![4 => leaf, 1 => prop::collection::vec(generic_param(depth - 1), 0..3).prop_map(|v| Value::Block(v, D))]
            .boxed()
    }
}

/// Generic keys that are not clause keywords, reserved words, or first words of two-word keys.
fn key() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "track",
        "proximity",
        "hdc",
        "mean",
        "sigma",
        "velocity",
        "members",
        "cruise",
        "goal",
        "mode",
        "vthres",
        "ks",
        "foo-bar",
        "turn rate",
        "heading points",
        "formation angle",
        "predictive range",
        "at",
    ])
    .prop_map(str::to_string)
}

fn generic_param(depth: u32) -> BoxedStrategy<Param> {
    (key(), value(depth))
        .prop_map(|(k, value)| Param {
            key: id(&k),
            value,
            span: D,
        })
        .boxed()
}

/// The fixed-shape clauses, with random values in their slots.
fn clause() -> BoxedStrategy<Param> {
    let params = |key: &'static str, subs: Vec<BoxedStrategy<Param>>| {
        subs.prop_map(move |s| Param {
            key: id(key),
            value: Value::Params(s, D),
            span: D,
        })
        .boxed()
    };
    prop_oneof![
        (tuple(), scalar(), scalar()).prop_map(|(p, h, s)| Param {
            key: id("start"),
            value: Value::With(
                Box::new(p),
                vec![
                    Param {
                        key: id("bearing"),
                        value: h,
                        span: D
                    },
                    Param {
                        key: id("speed"),
                        value: s,
                        span: D
                    }
                ],
                D
            ),
            span: D
        }),
        params(
            "response",
            vec![sub("heading", scalar()), sub("speed", scalar())]
        ),
        params(
            "sensor",
            vec![sub("range", scalar()), sub("noise", scalar())]
        ),
        params("link", vec![sub("range", scalar())]),
        scalar().prop_map(|w| Param {
            key: id("estimator"),
            value: Value::With(
                Box::new(Value::Ident(id("position"))),
                vec![Param {
                    key: id("window"),
                    value: w,
                    span: D
                }],
                D
            ),
            span: D
        }),
        params("kd", vec![sub("towards", scalar()), sub("away", scalar())]),
        params(
            "grid",
            vec![sub("x", range()), sub("y", range()), sub("z", range())]
        ),
    ]
    .boxed()
}

fn param() -> BoxedStrategy<Param> {
    prop_oneof![3 => generic_param(1), 1 => clause()].boxed()
}

fn expr() -> BoxedStrategy<Expr> {
    let leaf = prop_oneof![
        number(unsigned_text()).prop_map(Expr::Number),
        quantity(unsigned_text()).prop_map(Expr::Quantity),
        name().prop_map(|n| Expr::Ident(id(&n))),
    ];
    leaf.prop_recursive(5, 40, 3, |inner| {
        let op = prop::sample::select(vec![
            BinOp::Add,
            BinOp::Sub,
            BinOp::Mul,
            BinOp::Div,
            BinOp::Pow,
        ]);
        let fname = prop::sample::select(vec!["sin", "min", "clamp", "dist", "ptem"]);
        prop_oneof![
            inner.clone().prop_map(|e| Expr::Neg(Box::new(e), D)),
            (op, inner.clone(), inner.clone()).prop_map(|(o, a, b)| Expr::Bin(
                o,
                Box::new(a),
                Box::new(b),
                D
            )),
            (fname, prop::collection::vec(inner.clone(), 0..3)).prop_map(|(f, a)| Expr::Call(
                id(f),
                a,
                D
            )),
            prop::collection::vec(inner, 2..3).prop_map(|v| Expr::Tuple(v, D)),
        ]
    })
    .boxed()
}

fn window() -> BoxedStrategy<Option<Window>> {
    proptest::option::of((scalar(), scalar()).prop_map(|(start, end)| Window {
        start,
        end,
        span: D,
    }))
    .boxed()
}

fn formula() -> BoxedStrategy<Formula> {
    let cmp = prop::sample::select(vec![CmpOp::Lt, CmpOp::Le, CmpOp::Gt, CmpOp::Ge]);
    let leaf = (expr(), cmp, expr()).prop_map(|(lhs, op, rhs)| Formula::Compare {
        lhs,
        op: Spanned::new(op, D),
        rhs,
        span: D,
    });
    leaf.prop_recursive(4, 24, 2, |f| {
        prop_oneof![
            f.clone().prop_map(|b| Formula::Not(Box::new(b), D)),
            (f.clone(), f.clone()).prop_map(|(a, b)| Formula::And(Box::new(a), Box::new(b), D)),
            (f.clone(), f.clone()).prop_map(|(a, b)| Formula::Or(Box::new(a), Box::new(b), D)),
            (f.clone(), f.clone()).prop_map(|(a, b)| Formula::Implies(Box::new(a), Box::new(b), D)),
            (window(), f.clone()).prop_map(|(window, b)| Formula::Always {
                window,
                body: Box::new(b),
                span: D
            }),
            (window(), f.clone()).prop_map(|(window, b)| Formula::Eventually {
                window,
                body: Box::new(b),
                span: D
            }),
            (f.clone(), window(), f.clone()).prop_map(|(a, window, b)| Formula::Until {
                lhs: Box::new(a),
                window,
                rhs: Box::new(b),
                span: D
            }),
            (window(), f.clone()).prop_map(|(window, b)| Formula::Historically {
                window,
                body: Box::new(b),
                span: D
            }),
            (window(), f.clone()).prop_map(|(window, b)| Formula::Once {
                window,
                body: Box::new(b),
                span: D
            }),
            (f.clone(), window(), f).prop_map(|(a, window, b)| Formula::Since {
                lhs: Box::new(a),
                window,
                rhs: Box::new(b),
                span: D
            }),
        ]
    })
    .boxed()
}

fn law() -> BoxedStrategy<Law> {
    (
        prop::sample::select(vec![LawVar::Speed, LawVar::Heading]),
        expr(),
    )
        .prop_map(|(v, e)| Law {
            var: Spanned::new(v, D),
            arg: id("t"),
            expr: e,
            span: D,
        })
        .boxed()
}

fn item() -> BoxedStrategy<Item> {
    let setting = prop_oneof![
        generic_param(0),
        (range(), range()).prop_map(|(x, y)| Param {
            key: id("area"),
            value: Value::Params(
                vec![
                    Param {
                        key: id("x"),
                        value: x,
                        span: D
                    },
                    Param {
                        key: id("y"),
                        value: y,
                        span: D
                    }
                ],
                D
            ),
            span: D
        }),
    ];
    let threat = (
        name(),
        prop::sample::select(vec![ThreatKind::Gaussian, ThreatKind::Uniform]),
        prop::collection::vec(param(), 0..4),
    )
        .prop_map(|(n, k, params)| {
            MapEntry::Threat(Threat {
                name: id(&n),
                kind: Spanned::new(k, D),
                params,
                span: D,
            })
        });
    let zone = prop_oneof![
        (name(), list(), proptest::option::of(range())).prop_map(|(n, l, a)| {
            let mut params = vec![Param {
                key: id("vertices"),
                value: l,
                span: D,
            }];
            params.extend(a.map(|a| Param {
                key: id("active"),
                value: a,
                span: D,
            }));
            MapEntry::Zone(Zone {
                name: id(&n),
                shape: Spanned::new(ZoneShape::Polygon, D),
                params,
                span: D,
            })
        }),
        (name(), tuple(), scalar()).prop_map(|(n, c, r)| MapEntry::Zone(Zone {
            name: id(&n),
            shape: Spanned::new(ZoneShape::Circle, D),
            params: vec![
                Param {
                    key: id("center"),
                    value: c,
                    span: D
                },
                Param {
                    key: id("radius"),
                    value: r,
                    span: D
                }
            ],
            span: D
        })),
    ];
    let map_entry = prop_oneof![generic_param(0).prop_map(MapEntry::Param), threat, zone];
    let target_entry = prop_oneof![
        param().prop_map(TargetEntry::Param),
        law().prop_map(TargetEntry::Law),
        (scalar(), prop::collection::vec(law(), 0..3)).prop_map(|(from, laws)| TargetEntry::Phase(
            Phase {
                from,
                laws,
                span: D
            }
        )),
    ];
    let strategy = prop::sample::select(sortie_dsl::Strategy::ALL.to_vec());
    let uav_entry = prop_oneof![
        3 => param().prop_map(UavEntry::Param),
        1 => (strategy, prop::collection::vec(param(), 0..4))
            .prop_map(|(s, params)| UavEntry::Guidance(Guidance { strategy: Spanned::new(s, D), params, span: D })),
    ];
    let selection = proptest::option::of(prop_oneof![
        Just(Selection::All(D)),
        prop::collection::vec(name().prop_map(|n| id(&n)), 0..3)
            .prop_map(|v| Selection::Named(v, D)),
    ]);
    let bound = proptest::option::of(
        (prop::sample::select(vec![CmpOp::Ge, CmpOp::Lt]), scalar()).prop_map(|(op, value)| {
            Bound {
                op: Spanned::new(op, D),
                value,
                span: D,
            }
        }),
    );
    let check = (
        prop::sample::select(Property::ALL.to_vec()),
        selection,
        bound,
        proptest::option::of(string()),
        proptest::option::of(scalar()),
    )
        .prop_map(|(p, selection, bound, path, within)| {
            Item::Check(Check {
                property: Spanned::new(p, D),
                selection,
                bound,
                path: path.map(|v| match v {
                    Value::Str(s) => s,
                    _ => unreachable!(),
                }),
                params: within
                    .map(|w| Param {
                        key: id("within"),
                        value: w,
                        span: D,
                    })
                    .into_iter()
                    .collect(),
                probability: None,
                span: D,
            })
        });
    prop_oneof![
        setting.prop_map(Item::Setting),
        prop::collection::vec(map_entry, 0..4)
            .prop_map(|entries| Item::Map(Map { entries, span: D })),
        (name(), prop::collection::vec(target_entry, 0..4)).prop_map(|(n, entries)| Item::Target(
            Target {
                name: id(&n),
                entries,
                span: D
            }
        )),
        (name(), prop::collection::vec(uav_entry, 0..5)).prop_map(|(n, entries)| Item::Uav(Uav {
            name: id(&n),
            entries,
            span: D
        })),
        (
            name(),
            prop::sample::select(TeamKind::ALL.to_vec()),
            prop::collection::vec(param(), 0..3)
        )
            .prop_map(|(n, k, params)| Item::Team(Team {
                name: id(&n),
                kind: Spanned::new(k, D),
                params,
                span: D
            })),
        prop::collection::vec(param(), 0..3)
            .prop_map(|params| Item::Terrain(Terrain { params, span: D })),
        (name(), prop::collection::vec(param(), 0..3)).prop_map(|(n, params)| Item::Predict(
            Predict {
                name: id(&n),
                params,
                span: D
            }
        )),
        (name(), formula(), any::<bool>()).prop_map(|(n, formula, v)| Item::Rule(Rule {
            name: id(&n),
            formula,
            vacuous_ok: v.then_some(D),
            span: D
        })),
        check,
    ]
    .boxed()
}

fn mission() -> impl Strategy<Value = Mission> {
    ("[a-z0-9 -]{0,10}", prop::collection::vec(item(), 0..8)).prop_map(|(n, items)| Mission {
        name: id(&n),
        items,
        comments: vec![],
        span: D,
    })
}

fn erased(mut m: Mission) -> Mission {
    m.erase_spans();
    m.comments.clear();
    m
}

fn specs() -> Vec<String> {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mission"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    out.sort();
    out
}

// ------------------------------------------------------------------------------------------------
// Properties
// ------------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// forall generated mission m. parse(format(m)) == m, and format is idempotent.
    #[test]
    fn format_then_parse_is_identity(m in mission()) {
        let text = format(&m);
        let parsed = parse(&text);
        prop_assert!(parsed.errors.is_empty(), "{:?}\n{text}", parsed.errors);
        let back = parsed.ast.unwrap();
        prop_assert_eq!(format(&back), text.clone());
        prop_assert_eq!(erased(back), erased(m), "{}", text);
    }

    /// forall bytes b. parse(b) does not panic, and errors carry in-bounds spans.
    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let src = String::from_utf8_lossy(&bytes);
        let p = parse(&src);
        for e in &p.errors {
            prop_assert!(e.span.start <= e.span.end && e.span.end as usize <= src.len());
            prop_assert!(src.is_char_boundary(e.span.start as usize));
        }
    }

    /// forall spec s, mutation μ. parse(μ(s)) does not panic; what parses, formats losslessly.
    #[test]
    fn mutated_specs_never_panic(
        which in any::<prop::sample::Index>(),
        at in any::<prop::sample::Index>(),
        len in 0usize..40,
        insert in prop::sample::select(vec!["", "(", ")", "{", "}", "[", "]", ",", "..", " km", "-", "^", "//", "/*", "*/", "\"", "at ", " and ", "\n", "é", "1e999 ", "rule r: ", "not "]),
    ) {
        let all = specs();
        let s = which.get(&all);
        let mut start = at.index(s.len().max(1)).min(s.len());
        while !s.is_char_boundary(start) { start -= 1; }
        let mut end = (start + len).min(s.len());
        while !s.is_char_boundary(end) { end -= 1; }
        let mutated = format!("{}{}{}", &s[..start], insert, &s[end..]);
        let p = parse(&mutated);
        if p.ast.is_some() {
            let out = format_source(&mutated);
            prop_assert!(out.is_ok(), "{:?}\n{}", out, mutated);
        }
    }

    /// forall spec s, own-line comments c. format_source keeps every comment, in order.
    #[test]
    fn comments_survive_formatting(
        which in any::<prop::sample::Index>(),
        spots in prop::collection::vec(any::<prop::sample::Index>(), 1..6),
    ) {
        let all = specs();
        let s = which.get(&all);
        let mut lines: Vec<String> = s.lines().map(str::to_string).collect();
        for (k, spot) in spots.iter().enumerate() {
            let i = spot.index(lines.len() + 1).min(lines.len());
            lines.insert(i, format!("// inserted {k}"));
        }
        let src = lines.join("\n") + "\n";
        let before: Vec<String> = parse(&src).ast.unwrap().comments.into_iter().map(|c| c.text).collect();
        let out = format_source(&src).unwrap();
        let after: Vec<String> = parse(&out).ast.unwrap().comments.into_iter().map(|c| c.text).collect();
        prop_assert_eq!(before, after);
        prop_assert_eq!(format_source(&out).unwrap(), out);
    }
}

// ------------------------------------------------------------------------------------------------
// The hand-written reader equals pest
// ------------------------------------------------------------------------------------------------
//
// `parse` reads the text with the hand-written recursive-descent reader and falls back to pest
// when it does not vouch for a tree (`descent.rs` says how it mirrors the grammar). The
// contract: for every input, the same `Parsed` as `parse_pest` — tree with spans, comments, and
// errors. And the reader must actually be used: it makes the tree of every valid file of the
// corpus and of every generated mission.

/// Every `.mission` file of the repository's corpora: specs, compiler UI tests, violations.
fn corpus() -> Vec<String> {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = vec![];
    for dir in ["specs", "compiler/tests/ui", "tests/violations"] {
        let Ok(rd) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        let mut files: Vec<_> = rd
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "mission"))
            .collect();
        files.sort();
        out.extend(files.iter().map(|p| std::fs::read_to_string(p).unwrap()));
    }
    out
}

/// Whether the text may hold an uncertain value or a probabilistic rule (issue 11), which the
/// hand-written reader leaves to pest: a distribution word or `P` before `(`, or the words
/// `quantile` / `probability`.
fn defers(src: &str) -> bool {
    let b = src.as_bytes();
    let word = |at: usize| at == 0 || !(b[at - 1].is_ascii_alphanumeric() || b[at - 1] == b'_');
    ["normal", "truncnormal", "uniform", "choice", "P"]
        .iter()
        .any(|w| {
            src.match_indices(w).any(|(at, _)| {
                word(at)
                    && src[at + w.len()..]
                        .trim_start_matches([' ', '\t'])
                        .starts_with('(')
            })
        })
        || src.contains("quantile")
        || src.contains("probability")
}

/// `parse` equals `parse_pest`; returns whether the hand-written reader made the tree.
#[track_caller]
fn same_as_pest(src: &str) -> Result<bool, TestCaseError> {
    let reference = sortie_dsl::parse_pest(src);
    let (parsed, used) = sortie_dsl::parse_traced(src);
    prop_assert_eq!(&parsed, &reference, "{}", src);
    Ok(used)
}

/// Text meant to land between tokens, on entry boundaries and inside entries.
const MAP_INSERTS: &[&str] = &[
    "",
    "\n",
    "\n  threat ",
    "\n  zone ",
    "\nthreat",
    " threat",
    "zone",
    ",",
    ",\n",
    "}",
    "{",
    "\n}",
    "//",
    "// c\n",
    "/*",
    "*/",
    "/* c */",
    "\"",
    "\\\"",
    "..",
    " at 1 s",
    " km",
    "(",
    ")",
    "[",
    "]",
    "\n  fmax\n",
    "\n  estimator\n",
    "\n  disk\n",
    " active 0 s .. 1 s",
    " form 1d",
    "\n  collision radius 1 m\n",
    "\r\n",
    "\t",
    "é",
    "map {",
    " map ",
];

/// Layout between tokens: what a relayout puts in place of a line break.
const LAYOUTS: &[&str] = &[
    " ",
    ", ",
    ",\n",
    "\n\n",
    "\n// c\n",
    " // c\n",
    " /* c */\n",
    "\n/* c\n */ ",
    "\n/* c */ ",
    "\t\n",
    " \r\n",
    "\t",
    "  ",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// forall generated mission m. parse(format(m)) == parse_pest(format(m)), spans included,
    /// and the hand-written reader made it.
    #[test]
    fn descent_equals_pest_on_generated_missions(m in mission()) {
        let text = format(&m);
        let used = same_as_pest(&text)?;
        prop_assert!(used || defers(&text), "the reader gave up on a valid mission:\n{}", text);
    }

    /// forall corpus file s, mutations μ. parse(μ(s)) == parse_pest(μ(s)): trees with spans
    /// and comments, and errors (message, span, expected, hint).
    #[test]
    fn descent_equals_pest_on_mutations(
        which in any::<prop::sample::Index>(),
        edits in prop::collection::vec(
            (any::<prop::sample::Index>(), 0usize..12, prop::sample::select(MAP_INSERTS)),
            1..4,
        ),
    ) {
        let all = corpus();
        let mut s = which.get(&all).clone();
        for (at, len, insert) in edits {
            let mut start = at.index(s.len().max(1)).min(s.len());
            while !s.is_char_boundary(start) { start -= 1; }
            let mut end = (start + len).min(s.len());
            while !s.is_char_boundary(end) { end -= 1; }
            s = format!("{}{}{}", &s[..start], insert, &s[end..]);
        }
        same_as_pest(&s)?;
    }

    /// forall corpus file s, relayout λ (line breaks replaced by spaces, commas, comments, blank
    /// lines). parse(λ(s)) == parse_pest(λ(s)). Mostly valid files, so the reader makes the
    /// tree with trivia in odd places (which is where pest's spans are subtle).
    #[test]
    fn descent_equals_pest_on_relayouts(
        which in any::<prop::sample::Index>(),
        edits in prop::collection::vec(
            (any::<prop::sample::Index>(), prop::sample::select(LAYOUTS)),
            1..8,
        ),
    ) {
        let all = corpus();
        let mut s = which.get(&all).clone();
        for (at, layout) in edits {
            let breaks: Vec<usize> = s.match_indices('\n').map(|(i, _)| i).collect();
            if breaks.is_empty() {
                break;
            }
            let i = *at.get(&breaks);
            s = format!("{}{}{}", &s[..i], layout, &s[i + 1..]);
        }
        same_as_pest(&s)?;
    }

    /// forall bytes b. parse(b) == parse_pest(b).
    #[test]
    fn descent_equals_pest_on_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let src = format!("mission \"m\" {{ {} }}", String::from_utf8_lossy(&bytes));
        same_as_pest(&src)?;
    }
}

/// Tokens of the language (and near misses: hyphenated keywords, glued units, stray signs) for
/// the token-soup property below.
const TOKENS: &[&str] = &[
    "map",
    "target",
    "uav",
    "team",
    "terrain",
    "predict",
    "rule",
    "check",
    "threat",
    "zone",
    "guidance",
    "mission",
    "area",
    "x",
    "y",
    "z",
    "gaussian",
    "uniform",
    "polygon",
    "circle",
    "center",
    "radius",
    "active",
    "start",
    "alt",
    "heading",
    "bearing",
    "speed",
    "response",
    "sensor",
    "range",
    "noise",
    "link",
    "delay",
    "step",
    "steps",
    "estimator",
    "window",
    "batch",
    "collision",
    "form",
    "grid",
    "peak",
    "height",
    "extent",
    "disk",
    "init",
    "min",
    "max",
    "overlap",
    "pdf",
    "subset",
    "kd",
    "towards",
    "away",
    "smoothing",
    "alpha",
    "iterations",
    "well-clear",
    "within",
    "between",
    "dmod",
    "tau",
    "hmd",
    "turn",
    "rate",
    "turnrate",
    "dynamics",
    "sensor-x",
    "start-up",
    "map-x",
    "team-a",
    "tps",
    "point-search",
    "cooperative-tracking",
    "separation",
    "no-incursion",
    "golden",
    "all",
    "from",
    "at",
    "and",
    "or",
    "not",
    "implies",
    "until",
    "always",
    "eventually",
    "t",
    "fr",
    "ptem",
    "sin",
    "1d",
    "2d",
    "0",
    "7",
    "-3",
    "1.5",
    "2e3",
    "1e-6",
    "-",
    "+",
    "*",
    "/",
    "^",
    "72 km/h",
    "2 m/s^2",
    "3 s",
    "1 km",
    "5 min",
    "10 deg",
    "1 step",
    "/km^2",
    "km",
    "m",
    "kmh",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    "..",
    ":",
    "=",
    "<",
    "<=",
    ">",
    ">=",
    "\"s\"",
    "\"a\\\"b\"",
    "// c\n",
    "/* c */",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 4096, ..ProptestConfig::default() })]

    /// forall token sequence w, context c. parse(c(w)) == parse_pest(c(w)). Most soups are
    /// errors (both sides then give pest's error); the point is the few the reader accepts.
    #[test]
    fn descent_equals_pest_on_token_soup(
        context in prop::sample::select(vec![
            "mission \"m\" { # }", "mission \"m\" { uav u { # } }",
            "mission \"m\" { map { # } }", "mission \"m\" { rule r: # }",
            "mission \"m\" { target c { # } }", "mission \"m\" { check # }",
            "mission \"m\" { uav u { guidance tps { # } } }", "mission \"m\" { uav u { speed # } }",
        ]),
        tokens in prop::collection::vec(
            (prop::sample::select(TOKENS), prop::sample::select(vec![" ", " ", "", "\n", ", "])),
            0..24,
        ),
    ) {
        let soup: String = tokens.iter().flat_map(|(t, sep)| [*t, *sep]).collect();
        same_as_pest(&context.replace('#', &soup))?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// forall deep shape σ, size n around the depth limit. parse == parse_pest: the reader gives
    /// up on every tree the builder refuses (`MAX_TREE_DEPTH`), and where it does not give up it
    /// makes the same tree.
    #[test]
    fn descent_equals_pest_near_the_depth_limit(
        shape in 0usize..8,
        n in 1usize..140,
        in_rule in any::<bool>(),
    ) {
        let e = match shape {
            0 => vec!["t"; n].join(" + "),
            1 => vec!["t"; n].join(" * "),
            2 => format!("{}t", "- ".repeat(n)),
            3 => vec!["t"; n].join(" ^ "),
            4 => format!("{}t{}", "(".repeat(n.min(60)), ")".repeat(n.min(60))),
            5 => format!("{}t{}", "sin(".repeat(n.min(60)), ")".repeat(n.min(60))),
            6 => format!("{}t{}", "(t, ".repeat(n.min(60)), ")".repeat(n.min(60))),
            _ => format!("{}t{}", "-(".repeat(n.min(30)), ")".repeat(n.min(30))),
        };
        let f = match (in_rule, shape % 4) {
            (false, _) => format!("mission \"m\" {{ target c {{ speed(t) = {e} }} }}"),
            (true, 0) => format!("mission \"m\" {{ rule r: {} }}", vec![format!("{e} < 1"); 1 + n / 40].join(" and ")),
            (true, 1) => format!("mission \"m\" {{ rule r: {}a < {e} }}", "not ".repeat(n)),
            (true, 2) => format!("mission \"m\" {{ rule r: {}", vec!["a < 1"; n].join(" until ")) + " }",
            (true, _) => format!("mission \"m\" {{ rule r: {}a < 1{} }}", "(".repeat(n.min(60)), ")".repeat(n.min(60))),
        };
        same_as_pest(&f)?;
    }
}

/// forall corpus file s. parse(s) == parse_pest(s), and the hand-written reader made the tree
/// exactly when the file parses — except files with `expect` lines, which the reader leaves to
/// pest (it does not read expectations yet; they are a few lines at the end of a spec).
#[test]
fn descent_is_used_and_equal_on_the_corpus() {
    let all = corpus();
    assert!(all.len() > 50, "corpus found");
    let mut valid = 0;
    for s in &all {
        let used = same_as_pest(s).unwrap();
        let parses = sortie_dsl::parse_pest(s).ast.is_some();
        let expects = s.lines().any(|l| l.trim_start().starts_with("expect "));
        assert_eq!(
            used,
            parses && !defers(s) && !expects,
            "the reader gave up on a valid file:\n{s}"
        );
        valid += usize::from(parses);
    }
    assert!(valid > 40, "{valid} valid files");
}

/// The benchmark's 10,000-threat spec: the hand-written reader makes pest's tree; a syntax
/// error deep inside it gives pest's error.
#[test]
fn descent_on_the_benchmark_spec() {
    let src = generated_spec(10_000, 100);
    assert!(same_as_pest(&src).unwrap(), "the reader made the tree");
    let broken = src.replacen(
        "threat t5000 gaussian { mean",
        "threat t5000 gaussian { mean ;",
        1,
    );
    assert!(!same_as_pest(&broken).unwrap());
    assert!(!parse(&broken).errors.is_empty());
}
