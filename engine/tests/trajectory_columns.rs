//! The column storage of a trajectory (issue 16) against the row form it replaced. Run longer with
//! `PROPTEST_CASES=10000 cargo test -p sortie-engine --test trajectory_columns`.
//!
//! - forall rows r (floats of any bits, optionals present or absent in runs, states from a small
//!   alphabet): the rows read back from `Samples` built from r are r, bit for bit, and its JSON
//!   is the JSON of `Vec<Sample>` r; the same for `Decisions` against `Vec<Decision>`.
//! - forall prefix n: `truncate(n)` leaves the first n rows.
//! - six shipped specs (TPS, point search, gradient, cooperative, virtual target, CMOMMT,
//!   standoff vehicles): each vehicle's recorded flight, counted from capacities and scaled to
//!   10 h at a 3 s step (12 000 rows and decisions), holds at most a third of its row form
//!   with exact capacities (a lower bound of what `Vec<Sample>` / `Vec<Decision>` held) and at
//!   most 5 MiB.
//! - every shipped spec: the median vehicle holds at most issue 16's 2 MiB per 10 h at 3 s (the
//!   per-vehicle figures are in `docs/benchmarks.md`, printed by `cargo bench -p sortie-engine
//!   --bench trajectory_memory`; the gradient-search family stays above it).
#[path = "common/memory.rs"]
mod memory;
#[path = "common/specs.rs"]
mod specs;

use memory::{mib_per_10h, row_form};
use proptest::prelude::*;
use sortie_engine::trajectory::{
    Decision, Decisions, EntityKind, FactorValue, ListLayout, NumFmt, Region, Sample, Samples,
};
use specs::spec_plan;

/// A float from a few families: ordinary values, repeats (constant runs), any bits (NaNs with
/// payloads, infinities, −0).
fn arb_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -1e6..1e6f64,
        2 => Just(7.5),
        1 => any::<u64>().prop_map(f64::from_bits),
        1 => Just(-0.0),
    ]
}

fn arb_opt() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![1 => Just(None), 2 => arb_f64().prop_map(Some)]
}

fn arb_state() -> impl Strategy<Value = Option<String>> {
    prop_oneof![
        Just(None),
        Just(Some("LOW".to_string())),
        Just(Some("HIGH-RIGHT".to_string())),
        Just(Some(String::new())),
        "[a-z é]{0,6}".prop_map(Some),
    ]
}

fn arb_sample() -> impl Strategy<Value = Sample> {
    (
        (
            arb_f64(),
            arb_f64(),
            arb_f64(),
            arb_opt(),
            arb_f64(),
            arb_f64(),
        ),
        (
            arb_opt(),
            arb_opt(),
            arb_f64(),
            0..3u8,
            arb_state(),
            arb_opt(),
            arb_opt(),
        ),
    )
        .prop_map(|((t, x, y, z, h, v), (hc, vc, f, r, st, ex, ey))| Sample {
            t_s: t,
            x_m: x,
            y_m: y,
            z_m: z,
            heading_rad: h,
            speed_mps: v,
            heading_cmd_rad: hc,
            speed_cmd_mps: vc,
            ptem_per_km2: f,
            region: [Region::A1, Region::A2, Region::A3][r as usize],
            state: st,
            target_est_x_m: ex,
            target_est_y_m: ey,
        })
}

/// Rows, sometimes in runs of one repeated row (what constant columns see).
fn arb_rows() -> impl Strategy<Value = Vec<Sample>> {
    prop::collection::vec((arb_sample(), 1..4usize), 0..40).prop_map(|runs| {
        runs.into_iter()
            .flat_map(|(s, n)| std::iter::repeat_n(s, n))
            .collect()
    })
}

fn arb_decision() -> impl Strategy<Value = Decision> {
    (
        arb_f64(),
        "[A-Z-]{0,8}",
        prop::collection::vec(("[a-z_]{0,6}", "[0-9.a-z]{0,7}"), 0..6),
        arb_f64(),
        arb_f64(),
    )
        .prop_map(|(t, state, factors, h, v)| Decision {
            t_s: t,
            state,
            factors,
            heading_cmd_rad: h,
            speed_cmd_mps: v,
        })
}

fn arb_rule() -> impl Strategy<Value = NumFmt> {
    prop_oneof![
        (0..=9u8).prop_map(NumFmt::Fixed),
        (0..=9u8).prop_map(NumFmt::Exp),
        (0..=9u8).prop_map(NumFmt::FixedMetres),
        // Past the stored rule ids: kept as its text.
        (10..=20u8).prop_map(NumFmt::Fixed),
    ]
}

fn arb_value() -> impl Strategy<Value = FactorValue<'static>> {
    let layout = prop_oneof![
        Just(ListLayout::Comma),
        Just(ListLayout::SemiPairs),
        Just(ListLayout::Arcs)
    ];
    prop_oneof![
        (arb_f64(), arb_rule()).prop_map(|(x, r)| FactorValue::Num(x, r)),
        (arb_f64(), arb_f64(), arb_rule()).prop_map(|(a, b, r)| FactorValue::Point([a, b], r)),
        (layout, arb_rule(), prop::collection::vec(arb_f64(), 0..7))
            .prop_map(|(l, r, v)| FactorValue::List(l, r, v.into())),
        any::<i64>().prop_map(FactorValue::Int),
        (any::<u64>(), any::<u64>()).prop_map(|(a, b)| FactorValue::Ratio(a, b)),
        prop_oneof![Just("YES"), Just("N/A"), Just("")].prop_map(FactorValue::from),
        "[a-z é;,]{0,300}".prop_map(FactorValue::from),
    ]
}

/// Bits of every float, so NaNs compare.
fn bits(o: Option<f64>) -> Option<u64> {
    o.map(f64::to_bits)
}

fn same_sample(a: &Sample, b: &Sample) -> bool {
    a.t_s.to_bits() == b.t_s.to_bits()
        && a.x_m.to_bits() == b.x_m.to_bits()
        && a.y_m.to_bits() == b.y_m.to_bits()
        && bits(a.z_m) == bits(b.z_m)
        && a.heading_rad.to_bits() == b.heading_rad.to_bits()
        && a.speed_mps.to_bits() == b.speed_mps.to_bits()
        && bits(a.heading_cmd_rad) == bits(b.heading_cmd_rad)
        && bits(a.speed_cmd_mps) == bits(b.speed_cmd_mps)
        && a.ptem_per_km2.to_bits() == b.ptem_per_km2.to_bits()
        && a.region == b.region
        && a.state == b.state
        && bits(a.target_est_x_m) == bits(b.target_est_x_m)
        && bits(a.target_est_y_m) == bits(b.target_est_y_m)
}

fn same_decision(a: &Decision, b: &Decision) -> bool {
    a.t_s.to_bits() == b.t_s.to_bits()
        && a.state == b.state
        && a.factors == b.factors
        && a.heading_cmd_rad.to_bits() == b.heading_cmd_rad.to_bits()
        && a.speed_cmd_mps.to_bits() == b.speed_cmd_mps.to_bits()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn samples_read_back_bit_for_bit(rows in arb_rows()) {
        let cols: Samples = rows.iter().cloned().collect();
        prop_assert_eq!(cols.len(), rows.len());
        let back = cols.to_vec();
        for (k, (a, b)) in rows.iter().zip(&back).enumerate() {
            prop_assert!(same_sample(a, b), "row {k}: {a:?} read back as {b:?}");
        }
        // Random access and both iteration ends agree with the rows.
        for (k, s) in rows.iter().enumerate() {
            prop_assert!(same_sample(s, &cols.at(k).to_sample()));
        }
        let rev: Vec<Sample> = cols.iter().rev().map(|s| s.to_sample()).collect();
        for (a, b) in rows.iter().rev().zip(&rev) {
            prop_assert!(same_sample(a, b));
        }
        let xs: Vec<u64> = rows.iter().map(|s| s.x_m.to_bits()).collect();
        prop_assert_eq!(cols.xs().iter().map(|x| x.to_bits()).collect::<Vec<_>>(), xs);
        // The serde form is the row form's (serde_json writes non-finite floats as null).
        prop_assert_eq!(serde_json::to_string(&cols).unwrap(), serde_json::to_string(&rows).unwrap());
    }

    /// forall rows r, reservations k, j: rows pushed after `reserve(k)`, with a `reserve(j)`
    /// in the middle (while a column may be constant), read back as r.
    #[test]
    fn reserved_samples_read_back_bit_for_bit(rows in arb_rows(), k in 0..50usize, j in 0..50usize) {
        let mut cols = Samples::new();
        cols.reserve(k);
        for (i, s) in rows.iter().enumerate() {
            if i == rows.len() / 2 {
                cols.reserve(j);
            }
            cols.push(s.clone());
        }
        for (a, b) in rows.iter().zip(&cols.to_vec()) {
            prop_assert!(same_sample(a, b), "{a:?} read back as {b:?}");
        }
        prop_assert_eq!(cols.len(), rows.len());
    }

    #[test]
    fn truncate_keeps_a_prefix(rows in arb_rows(), cut in 0..130usize) {
        let mut cols: Samples = rows.iter().cloned().collect();
        let n = cut.min(rows.len());
        cols.truncate(n);
        prop_assert_eq!(cols.len(), n);
        for (a, b) in rows[..n].iter().zip(&cols.to_vec()) {
            prop_assert!(same_sample(a, b));
        }
        // Pushing after a truncation continues from the prefix.
        for s in &rows {
            cols.push(s.clone());
        }
        let back = cols.to_vec();
        for (a, b) in rows[..n].iter().chain(&rows).zip(&back) {
            prop_assert!(same_sample(a, b));
        }
    }

    #[test]
    fn decisions_read_back_exactly(ds in prop::collection::vec(arb_decision(), 0..30)) {
        let cols: Decisions = ds.iter().cloned().collect();
        prop_assert_eq!(cols.len(), ds.len());
        for (k, (a, b)) in ds.iter().zip(&cols.to_vec()).enumerate() {
            prop_assert!(same_decision(a, b), "decision {k}: {a:?} read back as {b:?}");
        }
        for (k, d) in ds.iter().enumerate() {
            let r = cols.at(k);
            prop_assert_eq!(r.factors.len(), d.factors.len());
            for (j, (n, v)) in d.factors.iter().enumerate() {
                let (rn, rv) = r.factors.at(j);
                prop_assert_eq!((rn, rv.as_ref()), (n.as_str(), v.as_str()));
            }
        }
        prop_assert_eq!(serde_json::to_string_pretty(&cols).unwrap(), serde_json::to_string_pretty(&ds).unwrap());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// forall factor values vs. decisions pushed with them: each reads back as the value pushed
    /// (its rule kept and its text std's formatting of the number pushed; scientific numbers bit
    /// for bit; a rule past the stored ids as its text), and the JSON is the row form of their
    /// text.
    #[test]
    fn numeric_factors_read_back_exactly(
        ds in prop::collection::vec(prop::collection::vec(arb_value(), 0..8), 0..20)
    ) {
        const NAMES: [&str; 8] = ["a", "b", "c", "d", "e", "f", "g", "h"];
        let mut cols = Decisions::new();
        for (i, vs) in ds.iter().enumerate() {
            cols.push_values(i as f64, "s", NAMES.iter().copied().zip(vs.iter().cloned()), 0.0, 1.0);
        }
        let mut rows = vec![];
        for (i, vs) in ds.iter().enumerate() {
            let d = cols.at(i);
            prop_assert_eq!(d.factors.len(), vs.len());
            for ((n, got), (want_n, want)) in d.factors.values().zip(NAMES.iter().zip(vs)) {
                prop_assert_eq!(n, *want_n);
                prop_assert_eq!(got.to_string(), want.to_string());
                let past = matches!(
                    want,
                    FactorValue::Num(_, NumFmt::Fixed(p) | NumFmt::Exp(p) | NumFmt::FixedMetres(p))
                        | FactorValue::Point(_, NumFmt::Fixed(p) | NumFmt::Exp(p) | NumFmt::FixedMetres(p))
                        | FactorValue::List(_, NumFmt::Fixed(p) | NumFmt::Exp(p) | NumFmt::FixedMetres(p), _)
                        if *p > 9
                );
                // Scientific notation keeps the bits; fixed point the printed digits (the text,
                // compared above with std's formatting of the number pushed).
                let bits = |r: &NumFmt, x: &[f64], y: &[f64]| {
                    !matches!(r, NumFmt::Exp(_))
                        || x.iter().map(|v| v.to_bits()).eq(y.iter().map(|v| v.to_bits()))
                };
                match (want, &got) {
                    (_, FactorValue::Text(t)) if past => prop_assert_eq!(t.as_ref(), want.to_string()),
                    (FactorValue::Num(x, r), FactorValue::Num(y, q)) => {
                        prop_assert!(r == q && bits(r, &[*x], &[*y]))
                    }
                    (FactorValue::Point(x, r), FactorValue::Point(y, q)) => {
                        prop_assert!(r == q && bits(r, x, y))
                    }
                    (FactorValue::List(l, r, x), FactorValue::List(m, q, y)) => {
                        prop_assert!(l == m && r == q && bits(r, x, y))
                    }
                    _ => prop_assert_eq!(&got, want),
                }
            }
            rows.push(Decision {
                t_s: i as f64,
                state: "s".into(),
                factors: NAMES.iter().zip(vs).map(|(n, v)| (n.to_string(), v.to_string())).collect(),
                heading_cmd_rad: 0.0,
                speed_cmd_mps: 1.0,
            });
        }
        prop_assert_eq!(serde_json::to_string(&cols).unwrap(), serde_json::to_string(&rows).unwrap());
        prop_assert!(cols == rows.into_iter().collect::<Decisions>());
    }
}

#[test]
fn recorded_flights_hold_a_third_of_the_row_form() {
    for name in [
        "ch4-tps",
        "ch7-case1",
        "ch8-coop",
        "ch9-virtual-target",
        "indect-cmommt",
        "indect-standoff",
    ] {
        let f = sortie_engine::fly(&spec_plan(name)).unwrap();
        for tr in f
            .trajectories
            .iter()
            .filter(|t| t.kind == EntityKind::Vehicle)
        {
            let rows = tr.samples.len();
            let now = mib_per_10h(tr.heap_bytes(), rows);
            let before = mib_per_10h(row_form(tr).0, rows);
            eprintln!(
                "{name} {}: {now:.3} MiB per 10 h (row form ≥ {before:.3})",
                tr.entity
            );
            assert!(now <= 5.0, "{name} {}: {now:.3} MiB per 10 h", tr.entity);
            assert!(
                before >= 3.0 * now,
                "{name} {}: {before:.3} vs {now:.3}",
                tr.entity
            );
        }
    }
}

#[test]
fn the_median_vehicle_holds_at_most_2_mib_per_10_h() {
    let names = specs::spec_names();
    let mut per_10h = vec![];
    for name in &names {
        let Ok(f) = sortie_engine::fly(&spec_plan(name)) else {
            continue;
        };
        for tr in f
            .trajectories
            .iter()
            .filter(|t| t.kind == EntityKind::Vehicle && !t.samples.is_empty())
        {
            per_10h.push(mib_per_10h(tr.heap_bytes(), tr.samples.len()));
        }
    }
    per_10h.sort_by(f64::total_cmp);
    let n = per_10h.len();
    assert!(n >= 40, "{n} vehicles");
    let median = per_10h[n / 2];
    let met = per_10h.iter().filter(|&&m| m <= 2.0).count();
    eprintln!("median {median:.3} MiB per 10 h, {met} of {n} vehicles at most 2 MiB");
    assert!(median <= 2.0, "median {median:.3} MiB per 10 h");
}

/// Static name lists a strategy alternates between: a prefix of another, two names swapped,
/// one name replaced, and (built in the test) the first list's names at other addresses.
const LISTS: [&[&str]; 4] = [
    &["a", "b", "c", "d", "e", "f"],
    &["a", "b", "c", "d", "e"],
    &["b", "a", "c", "d", "e", "f"],
    &["a", "x", "c", "d", "e", "f"],
];
/// Words, two of them also names (one name table holds both).
const WORDS: [&str; 5] = ["YES", "NO", "N/A", "a", "b"];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// forall update sequences u (name lists alternating, words changing place by place, owned
    /// text, numbers): `push_update` stores what `push_values` stores, and each decision reads
    /// back as the update pushed (state, names, values' text), JSON included. The oracle is
    /// the list of updates itself.
    #[test]
    fn push_update_stores_the_updates(
        ups in prop::collection::vec(
            (0..5usize, prop::collection::vec(0..6usize, 6), 0..3usize, arb_f64()),
            0..40,
        ),
        reserve in 0..50usize,
    ) {
        // The first list again, its names at other addresses (same bytes).
        let moved: Vec<&'static str> =
            LISTS[0].iter().map(|n| &*Box::leak(n.to_string().into_boxed_str())).collect();
        let states = ["S1", "S2", ""];
        let update = |&(l, ref w, st, x): &(usize, Vec<usize>, usize, f64)| {
            let names: &[&'static str] = if l == 4 { &moved } else { LISTS[l] };
            let factors: Vec<(&'static str, FactorValue<'static>)> = names
                .iter()
                .zip(w)
                .enumerate()
                .map(|(j, (&n, &c))| {
                    let v = match (j % 3, c) {
                        (1, _) => FactorValue::fixed(x, 3),
                        (_, 5) => FactorValue::Text(format!("own{j}").into()),
                        (_, c) => FactorValue::Text(WORDS[c].into()),
                    };
                    (n, v)
                })
                .collect();
            (states[st], factors)
        };
        let (mut got, mut want) = (Decisions::new(), Decisions::new());
        got.reserve(reserve);
        for (i, u) in ups.iter().enumerate() {
            let (state, factors) = update(u);
            want.push_values(i as f64, state, factors.clone(), 0.5, 1.5);
            got.push_update(i as f64, state, factors, 0.5, 1.5);
        }
        prop_assert_eq!(got.len(), ups.len());
        for (i, u) in ups.iter().enumerate() {
            let (state, factors) = update(u);
            let (g, w) = (got.at(i), want.at(i));
            prop_assert_eq!(g.state, state);
            prop_assert_eq!(g, w);
            let read: Vec<(String, String)> =
                g.factors.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
            let pushed: Vec<(String, String)> =
                factors.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
            prop_assert_eq!(read, pushed);
        }
        prop_assert_eq!(serde_json::to_string(&got).unwrap(), serde_json::to_string(&want).unwrap());
    }
}
