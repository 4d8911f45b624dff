//! Factor values are kept as numbers with the rule that prints them (issue 16,
//! `sortie_engine::FactorValue`); their text must be what the call sites wrote when factors were
//! text. Three checks, none of which reads the engine's renderer as its own oracle:
//!
//! - [`RULES`], read off the call sites before the change (`format!("{:.6}", f * 1e6)` for
//!   `f_per_km2`, `{:.4}` of degrees for `psi_hdc_deg`, …), names the rule of every factor;
//! - every shipped spec's flight: each recorded value has its factor's rule, prints (as text, and
//!   in the JSON) what that rule's literal `format!` spec prints for the stored number, and the
//!   text read back as a number is within half a unit of its last digit of the number;
//! - the trajectory files the text-factor writer wrote (`checker/tests/fixtures/*.json`): each
//!   factor's text has the shape of its rule (so the table is the old writer's, not this code's).
use sortie_engine::trajectory::{EntityKind, FactorValue, ListLayout, NumFmt};
use std::path::Path;

#[path = "common/specs.rs"]
mod specs;

/// How a factor's call site printed it before the change.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Rule {
    /// `{:.p}` of one number.
    Fixed(u8),
    /// `{:.p} m`.
    Metres(u8),
    /// `{:.pe}`.
    Exp(u8),
    /// `usize::to_string`.
    Int,
    /// `"{a}/{b}"`.
    Ratio,
    /// `"({:.0}, {:.0})"`.
    Point0,
    /// `{:.p}` joined by `,`.
    List(u8),
    /// `{:.pe}` joined by `,`.
    ExpList(u8),
    /// `"{:.3};{:.3}"` joined by `,`.
    Pairs3,
    /// `AngleSet::describe`: `"[{:.3}, {:.3}]"` of degrees joined by `" u "`, or a word.
    Arcs,
    /// One of a few words.
    Word(&'static [&'static str]),
    /// A name (a sub-team, a vehicle, a task).
    Name,
}

use Rule::*;

const YN: &[&str] = &["yes", "no"];
const YES_NO_NA: &[&str] = &["YES", "NO", "N/A"];

/// Every factor the engine records, with its rule(s) and the words it may take instead of a
/// number.
const RULES: &[(&str, &[Rule])] = &[
    // TPS / SCH / SIM (guidance/tps.rs)
    ("waypoint", &[Int]),
    ("route_point_m", &[Point0]),
    ("psi_t_deg", &[Fixed(6)]),
    ("psi_ref_deg", &[Fixed(6)]),
    ("arc1_in_A1", &[Ratio]),
    ("arc2_in_A3", &[Ratio]),
    ("eliminated", &[Int]),
    ("f_per_km2", &[Fixed(6)]),
    (
        "reason",
        &[Word(&[
            "all Arc1 in A1: head at the waypoint",
            "psi_ref in A1",
            "no admissible point: psi_ref",
            "search reached A1",
            "search minimum",
        ])],
    ),
    ("evaluations", &[Int]),
    // Gradient search (guidance/gradient.rs)
    ("F1", &[Word(&["NONE", "LOW", "HIGH"])]),
    ("F2", &[Word(YES_NO_NA)]),
    ("F3", &[Word(YES_NO_NA)]),
    ("F4", &[Word(YES_NO_NA)]),
    ("f_ahead_per_km2", &[List(6)]),
    ("n", &[Int]),
    ("psi_hdc_deg", &[Fixed(4)]),
    ("psi_min_deg", &[Fixed(4), Word(&["none"])]),
    ("local_min", &[Word(YN)]),
    ("V_HC", &[Arcs]),
    ("V_HDC", &[Arcs]),
    ("V_PR", &[Arcs]),
    ("V_FPR", &[Arcs]),
    ("V_SHR", &[Arcs]),
    ("V_AHR", &[Arcs]),
    ("psi_los_deg", &[Fixed(4)]),
    ("psi_los_rate_degps", &[Fixed(4)]),
    ("psi_temp_deg", &[Fixed(4)]),
    ("psi_tg_deg", &[Fixed(4)]),
    ("y_L2_m", &[Fixed(6)]),
    ("alpha_sch", &[Fixed(6)]),
    // The gradient search's α (7.24) at {:.6}; the stand-off field's α (D-22) at {:.3}.
    ("alpha", &[Fixed(6), Fixed(3), Word(&["undefined", "none"])]),
    ("psi_des_deg", &[Fixed(4)]),
    ("e_m", &[Fixed(6)]),
    ("V_des_mps", &[Fixed(6)]),
    // Point search (guidance/point_search.rs)
    ("risk", &[Word(&["high", "low", "none"])]),
    ("arc2_in_Ar", &[Ratio]),
    ("f_R_per_km2", &[Fixed(6)]),
    ("f_L_per_km2", &[Fixed(6)]),
    ("detour_via_m", &[Point0]),
    ("detour_length_m", &[Fixed(0)]),
    ("v_est_mps", &[Fixed(6)]),
    ("remaining", &[Int]),
    ("remaining_in_circle", &[Int]),
    ("psi_cmd_deg", &[Fixed(4)]),
    ("searchable_heading_range", &[Arcs]),
    ("shr_in_circle", &[Ratio]),
    ("proximity_cone", &[Arcs]),
    ("psi_cl_deg", &[Fixed(4)]),
    ("look_ahead_clear", &[Word(&["true", "false"])]),
    ("v_req_mps", &[Fixed(6)]),
    // CMOMMT (guidance/cmommt.rs)
    ("threat_deflection_deg", &[Fixed(3)]),
    ("marks", &[Int]),
    ("assigned", &[Int]),
    ("force", &[Fixed(3)]),
    ("observed", &[Int]),
    ("help", &[Int]),
    ("distance_m", &[Fixed(3)]),
    ("goal_x_m", &[Fixed(3)]),
    ("goal_y_m", &[Fixed(3)]),
    // Stand-off (guidance/standoff.rs)
    ("r_m", &[Fixed(3)]),
    ("r_minus_R_m", &[Fixed(3)]),
    ("beta", &[Fixed(3)]),
    ("theta_deg", &[Fixed(3)]),
    ("theta_D_deg", &[Fixed(3)]),
    ("v_phase_mps", &[Fixed(3)]),
    ("standoff", &[Word(&["cannot-keep-up"])]),
    // Virtual target (guidance/virtual_target.rs)
    ("vt_replanned", &[Word(&["yes"])]),
    ("vt_required_mps", &[Fixed(6)]),
    (
        "vt_speed_clip",
        &[Word(&["vmax", "below-vmin-detour", "below-vmin", "none"])],
    ),
    ("vt_x_m", &[Fixed(3)]),
    ("vt_y_m", &[Fixed(3)]),
    ("vt_heading_deg", &[Fixed(4)]),
    ("vt_speed_mps", &[Fixed(6)]),
    ("vt_arrived", &[Word(YN)]),
    // Cooperative tracking (teams/coop.rs)
    (
        "coop_mode",
        &[Word(&["cooperative", "centred", "side-by-side"])],
    ),
    ("r_p_m", &[List(6)]),
    ("disk_centre_m", &[Pairs3]),
    ("r_min_m", &[Pairs3]),
    ("f_min_per_km2", &[List(6)]),
    ("d_min_m", &[List(6)]),
    ("J_t", &[Exp(9)]),
    ("grad_J", &[ExpList(6)]),
    ("radii_updated", &[Word(YN)]),
    // Hierarchy members (teams/hierarchy.rs)
    ("sub-team", &[Name]),
    ("leader", &[Name]),
    ("give-up loss", &[Metres(0), Word(&["no other member"])]),
    ("task", &[Name]),
    ("assignment", &[Name]),
    // The loop (sim/tick.rs) and its guard (guidance/guard.rs)
    ("guard", &[Name]),
    ("guard_deflection_deg", &[Fixed(1)]),
    ("intruders_sensed", &[Int]),
    ("clamped", &[Word(&["true"])]),
];

fn rules(name: &str) -> &'static [Rule] {
    RULES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, r)| *r)
        .unwrap_or_else(|| panic!("factor `{name}` is not in RULES"))
}

/// `x` printed by the literal `format!` spec the call sites used for `{:.p}`.
fn fixed(x: f64, p: u8) -> String {
    match p {
        0 => format!("{x:.0}"),
        1 => format!("{x:.1}"),
        3 => format!("{x:.3}"),
        4 => format!("{x:.4}"),
        6 => format!("{x:.6}"),
        _ => panic!("no call site prints {{:.{p}}}"),
    }
}

fn exp(x: f64, p: u8) -> String {
    match p {
        6 => format!("{x:.6e}"),
        9 => format!("{x:.9e}"),
        _ => panic!("no call site prints {{:.{p}e}}"),
    }
}

/// Whether `text` is a fixed-point number with exactly `p` decimals (or a non-finite one).
fn fixed_shape(text: &str, p: u8) -> bool {
    if matches!(text, "NaN" | "inf" | "-inf") {
        return true;
    }
    let t = text.strip_prefix('-').unwrap_or(text);
    match t.split_once('.') {
        None => p == 0 && !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()),
        Some((a, b)) => {
            p > 0
                && !a.is_empty()
                && a.bytes().all(|c| c.is_ascii_digit())
                && b.len() == p as usize
                && b.bytes().all(|c| c.is_ascii_digit())
        }
    }
}

fn exp_shape(text: &str, p: u8) -> bool {
    let Some((m, e)) = text.split_once('e') else {
        return false;
    };
    let e = e.strip_prefix('-').unwrap_or(e);
    let m = m.strip_prefix('-').unwrap_or(m);
    !e.is_empty()
        && e.bytes().all(|c| c.is_ascii_digit())
        && m.len() == 2 + p as usize
        && m.as_bytes()[0].is_ascii_digit()
        && fixed_shape(m, p)
}

/// Whether `text` has the shape of `rule` (text only: the check of the old writer's files).
fn has_shape(text: &str, rule: Rule) -> bool {
    let all = |sep: &str, f: &dyn Fn(&str) -> bool| text.split(sep).all(f);
    match rule {
        Fixed(p) => fixed_shape(text, p),
        Metres(p) => text.strip_suffix(" m").is_some_and(|t| fixed_shape(t, p)),
        Exp(p) => exp_shape(text, p),
        Int => !text.is_empty() && text.bytes().all(|b| b.is_ascii_digit()),
        Ratio => text
            .split_once('/')
            .is_some_and(|(a, b)| has_shape(a, Int) && has_shape(b, Int)),
        Point0 => text
            .strip_prefix('(')
            .and_then(|t| t.strip_suffix(')'))
            .and_then(|t| t.split_once(", "))
            .is_some_and(|(a, b)| fixed_shape(a, 0) && fixed_shape(b, 0)),
        List(p) => all(",", &|x| fixed_shape(x, p)),
        ExpList(p) => all(",", &|x| exp_shape(x, p)),
        Pairs3 => all(",", &|xy| {
            xy.split_once(';')
                .is_some_and(|(x, y)| fixed_shape(x, 3) && fixed_shape(y, 3))
        }),
        Arcs => {
            matches!(text, "empty" | "all")
                || all(" u ", &|arc| {
                    arc.strip_prefix('[')
                        .and_then(|t| t.strip_suffix(']'))
                        .and_then(|t| t.split_once(", "))
                        .is_some_and(|(a, b)| fixed_shape(a, 3) && fixed_shape(b, 3))
                })
        }
        Word(ws) => ws.contains(&text),
        Name => !text.is_empty(),
    }
}

/// The text `rule`'s literal spec prints for the stored value `v`, or why `v` is not stored by
/// that rule.
fn expected(v: &FactorValue<'_>, rule: Rule) -> Result<String, String> {
    let join = |xs: &[f64], sep: &str, f: &dyn Fn(f64) -> String| {
        xs.iter().map(|&x| f(x)).collect::<Vec<_>>().join(sep)
    };
    match (rule, v) {
        (Fixed(p), FactorValue::Num(x, NumFmt::Fixed(q))) if p == *q => Ok(fixed(*x, p)),
        (Metres(p), FactorValue::Num(x, NumFmt::FixedMetres(q))) if p == *q => {
            Ok(format!("{} m", fixed(*x, p)))
        }
        (Exp(p), FactorValue::Num(x, NumFmt::Exp(q))) if p == *q => Ok(exp(*x, p)),
        (Int, FactorValue::Int(n)) if *n >= 0 => Ok(format!("{n}")),
        (Ratio, FactorValue::Ratio(a, b)) => Ok(format!("{a}/{b}")),
        (Point0, FactorValue::Point([a, b], NumFmt::Fixed(0))) => {
            Ok(format!("({:.0}, {:.0})", a, b))
        }
        (List(p), FactorValue::List(ListLayout::Comma, NumFmt::Fixed(q), xs)) if p == *q => {
            Ok(join(xs, ",", &|x| fixed(x, p)))
        }
        (ExpList(p), FactorValue::List(ListLayout::Comma, NumFmt::Exp(q), xs)) if p == *q => {
            Ok(join(xs, ",", &|x| exp(x, p)))
        }
        (Pairs3, FactorValue::List(ListLayout::SemiPairs, NumFmt::Fixed(3), xs))
            if xs.len() % 2 == 0 =>
        {
            Ok(xs
                .chunks(2)
                .map(|p| format!("{:.3};{:.3}", p[0], p[1]))
                .collect::<Vec<_>>()
                .join(","))
        }
        (Arcs, FactorValue::List(ListLayout::Arcs, NumFmt::Fixed(3), xs))
            if !xs.is_empty() && xs.len() % 2 == 0 =>
        {
            Ok(xs
                .chunks(2)
                .map(|p| format!("[{:.3}, {:.3}]", p[0], p[1]))
                .collect::<Vec<_>>()
                .join(" u "))
        }
        (Arcs, FactorValue::Text(t)) if matches!(&**t, "empty" | "all") => Ok(t.to_string()),
        (Word(ws), FactorValue::Text(t)) if ws.contains(&&**t) => Ok(t.to_string()),
        (Name, FactorValue::Text(t)) => Ok(t.to_string()),
        _ => Err(format!("{v:?} is not stored by {rule:?}")),
    }
}

/// The text read back as a number is within half a unit of its last digit of `x`.
fn reads_back(text: &str, x: f64, p: u8) -> bool {
    if !x.is_finite() {
        return text == format!("{x}");
    }
    let back: f64 = text.parse().expect("a number");
    (back - x).abs() <= 0.5 * 10f64.powi(-i32::from(p)) * (1.0 + 1e-9) + x.abs() * 1e-15
}

#[test]
fn every_recorded_value_prints_as_its_call_site_did() {
    let names = specs::spec_names();
    assert!(names.len() >= 20, "{} specs", names.len());
    let (mut values, mut numbers) = (0usize, 0usize);
    let mut seen: Vec<String> = vec![];
    for spec in &names {
        let Ok(flight) = sortie_engine::fly(&specs::spec_plan(spec)) else {
            continue;
        };
        for tr in flight
            .trajectories
            .iter()
            .filter(|t| t.kind == EntityKind::Vehicle)
        {
            for d in &tr.decisions {
                let texts: Vec<(&str, String)> =
                    d.factors.iter().map(|(k, v)| (k, v.into_owned())).collect();
                // The JSON of the decision's factors: the text as its string.
                let json: Vec<(String, String)> =
                    serde_json::from_value(serde_json::to_value(d.factors).unwrap()).unwrap();
                assert_eq!(json.len(), texts.len());
                for (k, ((name, v), (jn, jv))) in d.factors.values().zip(&json).enumerate() {
                    let at = format!("{spec} {} t={} {name}", tr.entity, d.t_s);
                    let text = &texts[k].1;
                    let got = rules(name)
                        .iter()
                        .find_map(|&r| expected(&v, r).ok().map(|want| (r, want)));
                    let Some((rule, want)) = got else {
                        panic!("{at}: {v:?} is stored by none of {:?}", rules(name));
                    };
                    assert_eq!(text, &want, "{at}: text");
                    assert_eq!((jn.as_str(), jv), (name, &want), "{at}: JSON");
                    assert!(has_shape(text, rule), "{at}: `{text}` is no {rule:?}");
                    if let (FactorValue::Num(x, _), Fixed(p) | Metres(p) | Exp(p)) = (&v, rule) {
                        let t = text.strip_suffix(" m").unwrap_or(text);
                        assert!(reads_back(t, *x, p), "{at}: `{text}` is not {x}");
                        numbers += 1;
                    }
                    if !seen.iter().any(|s| s == name) {
                        seen.push(name.to_string());
                    }
                    values += 1;
                }
            }
        }
    }
    // Most of what is recorded is numbers, and most of the table occurs in the shipped specs.
    assert!(
        values > 100_000 && numbers > values / 3,
        "{values} values, {numbers} numbers"
    );
    assert!(seen.len() >= 60, "{} factors seen: {seen:?}", seen.len());
}

#[test]
fn the_text_factor_writers_files_have_the_rules_shapes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../checker/tests/fixtures");
    let mut n = 0;
    for stem in ["ch7-case1-new", "ch8-coop-hawk", "indect-standoff-s1"] {
        let text = std::fs::read_to_string(dir.join(format!("{stem}.json"))).unwrap();
        let j: serde_json::Value = serde_json::from_str(&text).unwrap();
        for d in j["decisions"].as_array().unwrap() {
            for f in d["factors"].as_array().unwrap() {
                let (name, v) = (f[0].as_str().unwrap(), f[1].as_str().unwrap());
                assert!(
                    rules(name).iter().any(|&r| has_shape(v, r)),
                    "{stem}: {name} = `{v}` has none of the shapes {:?}",
                    rules(name)
                );
                n += 1;
            }
        }
    }
    assert!(n > 200, "{n} factors");
}
