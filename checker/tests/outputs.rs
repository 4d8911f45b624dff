//! Snapshots of every renderer for one small hand-built case (`cargo insta review` to accept),
//! and the generated property reference `docs/properties.md`.
mod common;

use common::*;
use sortie_checker::*;
use sortie_engine::plan::*;

fn case() -> (Plan, Report) {
    let (p, r, _) = case_with_flight();
    (p, r)
}

fn case_with_flight() -> (Plan, Report, sortie_engine::trajectory::Flight) {
    let wp = Waypoint {
        at_m: [30_000.0, 0.0],
        proximity_m: 100.0,
        window: Some(Window {
            start_s: 0.0,
            end_s: 300.0,
        }),
        loc: Some(loc(9)),
    };
    let mut p = plan(
        vec![
            vehicle("hawk", [0.0, 0.0], 50.0, vec![wp]),
            vehicle("kite", [0.0, 0.0], 40.0, vec![]),
        ],
        vec![gaussian("sam", [10_000.0, 0.0], 1000.0)],
    );
    p.name = "snapshot-case".into();
    let fr = p.map.fr_per_m2;
    p.rules.push(rule(
        "clear",
        Formula::Always {
            window: None,
            body: Box::new(cmp(
                Signal::Ptem("hawk".into()),
                CmpOp::Lt,
                fr,
                Unit::PerSquareMetre,
            )),
        },
        12,
    ));
    p.rules.push(rule(
        "arrive",
        Formula::Eventually {
            window: Some(Window {
                start_s: 0.0,
                end_s: 900.0,
            }),
            body: Box::new(cmp(
                Signal::Dist("kite".into(), Place::Point([0.0, 8000.0])),
                CmpOp::Le,
                1000.0,
                Unit::Metre,
            )),
        },
        13,
    ));
    p.checks.push(Check {
        kind: CheckKind::Separation {
            vehicles: Selection::All,
            min_m: Some(250.0),
            well_clear: None,
        },
        loc: loc(14),
    });
    p.checks.push(Check {
        kind: CheckKind::Reachability,
        loc: loc(15),
    });
    let f = flight(vec![
        straight("hawk", [0.0, 0.0], [20_000.0, 0.0], 500.0, 10.0),
        straight("kite", [0.0, 100.0], [0.0, 20_100.0], 500.0, 10.0),
    ]);
    let r = check_flight(&p, &f, &CheckOptions::default());
    (p, r, f)
}

fn files(r: &Report) -> Vec<CheckedFile<'_>> {
    vec![CheckedFile {
        path: "specs/snapshot-case.mission",
        spec_hash: "fnv1a64:0123456789abcdef".into(),
        report: r,
    }]
}

#[test]
fn text_table() {
    let (_, r) = case();
    insta::assert_snapshot!(render_text(&files(&r)));
}

#[test]
fn json_report() {
    let (_, r) = case();
    let s = render_json(&files(&r));
    let v: serde_json::Value = serde_json::from_str(&s).unwrap();
    assert_eq!(v["missions"][0]["rules"][0]["line"], 12);
    insta::assert_snapshot!(s);
}

#[test]
fn junit_report() {
    let (_, r) = case();
    insta::assert_snapshot!(render_junit(&files(&r)));
}

#[test]
fn sarif_report() {
    let (_, r) = case();
    let s = render_sarif(&files(&r));
    let v: serde_json::Value = serde_json::from_str(&s).unwrap();
    assert_eq!(v["version"], "2.1.0");
    insta::assert_snapshot!(s);
}

#[test]
fn markdown_report() {
    let (_, r) = case();
    insta::assert_snapshot!(render_markdown(&files(&r)));
}

#[test]
fn html_report_with_inline_svg() {
    let (_, r, f) = case_with_flight();
    let s = render_html(&files(&r), &[Some(&f)]);
    assert!(s.contains("<svg") && s.contains("<circle"));
    insta::assert_snapshot!(s);
}

#[test]
fn outputs_are_byte_stable() {
    let (_, a) = case();
    let (_, b) = case();
    assert_eq!(render_json(&files(&a)), render_json(&files(&b)));
    assert_eq!(render_markdown(&files(&a)), render_markdown(&files(&b)));
}

/// `docs/properties.md` is generated from the ruff-style doc comments in `src/codes.rs`.
/// `SORTIE_BLESS=1 cargo test -p sortie-checker --test outputs` rewrites it.
#[test]
fn properties_reference_is_current() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = String::from(
        "# Sortie property and rule diagnostics (P0xxx)\n\n<!-- Generated from checker/src/codes.rs by the test `properties_reference_is_current`; do not edit. -->\n\nCompile errors are `E0xxx`; the checker's verdicts use `P0xxx`. Every verdict in a report carries its code.\n",
    );
    for (code, doc) in sortie_checker::codes::documented() {
        assert!(
            doc.lines().next().is_some_and(|h| h.contains(code)),
            "doc heading of {code} must name it"
        );
        // An explicit anchor, so that `properties.md#p0004` (SARIF helpUri) lands here.
        out.push_str(&format!("\n<a id=\"{}\"></a>\n\n", code.to_lowercase()));
        out.push_str(&doc);
    }
    let path = root.join("../docs/properties.md");
    if std::env::var_os("SORTIE_BLESS").is_some() {
        std::fs::write(&path, &out).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == out,
        "docs/properties.md is stale: run SORTIE_BLESS=1 cargo test -p sortie-checker --test outputs"
    );
}
