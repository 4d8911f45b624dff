//! Property tests of the quantitative STL semantics. Statements:
//! * forall φ, trace: ρ(φ) > 0 ⇒ φ holds, ρ(φ) < 0 ⇒ φ fails (Boolean semantics);
//! * forall φ: ρ(not φ) = −ρ(φ); ρ(φ and ψ) = min; ρ(φ or ψ) = max;
//! * forall windowed always/eventually/until: equal to a brute-force evaluator.
//!
//! Run longer with `PROPTEST_CASES=100000 cargo test -p sortie-checker --test stl`.

use proptest::prelude::*;
use sortie_checker::stl::{self, Evaluated};
use sortie_engine::plan::{CmpOp, Formula, Signal, Unit, Window};

const SIGNALS: [&str; 3] = ["s0", "s1", "s2"];

fn atom() -> impl Strategy<Value = Formula> {
    (
        0..3usize,
        prop_oneof![
            Just(CmpOp::Lt),
            Just(CmpOp::Le),
            Just(CmpOp::Gt),
            Just(CmpOp::Ge)
        ],
        -1.0..1.0f64,
    )
        .prop_map(|(k, op, c)| Formula::Compare {
            lhs: Signal::X(SIGNALS[k].into()),
            op,
            rhs: Signal::Const(c),
            unit: Unit::Metre,
        })
}

fn window() -> impl Strategy<Value = Option<Window>> {
    prop_oneof![
        Just(None),
        (0.0..4.0f64, 0.0..6.0f64).prop_map(|(a, w)| Some(Window {
            start_s: a,
            end_s: a + w
        }))
    ]
}

fn formula() -> impl Strategy<Value = Formula> {
    atom().prop_recursive(4, 24, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|f| Formula::Not(Box::new(f))),
            (inner.clone(), inner.clone())
                .prop_map(|(a, b)| Formula::And(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Formula::Or(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone())
                .prop_map(|(a, b)| Formula::Implies(Box::new(a), Box::new(b))),
            (window(), inner.clone()).prop_map(|(window, f)| Formula::Always {
                window,
                body: Box::new(f)
            }),
            (window(), inner.clone()).prop_map(|(window, f)| Formula::Eventually {
                window,
                body: Box::new(f)
            }),
            (window(), inner.clone(), inner).prop_map(|(window, a, b)| Formula::Until {
                window,
                lhs: Box::new(a),
                rhs: Box::new(b)
            }),
        ]
    })
}

/// A trace: increasing times and three signals.
fn trace() -> impl Strategy<Value = (Vec<f64>, Vec<Vec<f64>>)> {
    (1..25usize).prop_flat_map(|n| {
        (
            proptest::collection::vec(0.1..2.0f64, n),
            proptest::collection::vec(proptest::collection::vec(-1.0..1.0f64, n), 3),
        )
            .prop_map(|(dts, sig)| {
                let mut t = 0.0;
                let times = dts
                    .iter()
                    .map(|dt| {
                        let now = t;
                        t += dt;
                        now
                    })
                    .collect();
                (times, sig)
            })
    })
}

fn eval(f: &Formula, times: &[f64], sig: &[Vec<f64>]) -> Evaluated {
    let mut signal = |s: &Signal| -> Result<Vec<f64>, String> {
        Ok(match s {
            Signal::X(name) => sig[SIGNALS.iter().position(|n| n == name).unwrap()].clone(),
            Signal::Const(c) => vec![*c; times.len()],
            _ => unreachable!(),
        })
    };
    stl::evaluate(f, times, &mut signal).unwrap()
}

fn atoms_preorder(f: &Formula, sig: &[Vec<f64>], out: &mut Vec<Vec<(f64, f64)>>) {
    match f {
        Formula::Compare {
            lhs: Signal::X(name),
            rhs: Signal::Const(c),
            ..
        } => {
            let k = SIGNALS.iter().position(|n| n == name).unwrap();
            out.push(sig[k].iter().map(|v| (*v, *c)).collect());
        }
        Formula::Compare { .. } => unreachable!(),
        Formula::Not(g)
        | Formula::Always { body: g, .. }
        | Formula::Eventually { body: g, .. }
        | Formula::Historically { body: g, .. }
        | Formula::Once { body: g, .. } => atoms_preorder(g, sig, out),
        Formula::And(a, b)
        | Formula::Or(a, b)
        | Formula::Implies(a, b)
        | Formula::Until { lhs: a, rhs: b, .. }
        | Formula::Since { lhs: a, rhs: b, .. } => {
            atoms_preorder(a, sig, out);
            atoms_preorder(b, sig, out);
        }
    }
}

/// Brute-force quantitative semantics straight from the definitions.
fn brute(f: &Formula, times: &[f64], sig: &[Vec<f64>], i: usize) -> f64 {
    let win = |w: &Option<Window>| w.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
    let in_win =
        |j: usize, (a, b): (f64, f64)| times[j] >= times[i] + a && times[j] <= times[i] + b;
    match f {
        Formula::Compare {
            lhs: Signal::X(name),
            op,
            rhs: Signal::Const(c),
            ..
        } => {
            let v = sig[SIGNALS.iter().position(|n| n == name).unwrap()][i];
            match op {
                CmpOp::Lt | CmpOp::Le => c - v,
                _ => v - c,
            }
        }
        Formula::Compare { .. } => unreachable!(),
        Formula::Not(g) => -brute(g, times, sig, i),
        Formula::And(a, b) => brute(a, times, sig, i).min(brute(b, times, sig, i)),
        Formula::Or(a, b) => brute(a, times, sig, i).max(brute(b, times, sig, i)),
        Formula::Implies(a, b) => (-brute(a, times, sig, i)).max(brute(b, times, sig, i)),
        Formula::Always { window, body } => (0..times.len())
            .filter(|&j| in_win(j, win(window)))
            .map(|j| brute(body, times, sig, j))
            .fold(f64::INFINITY, f64::min),
        Formula::Eventually { window, body } => (0..times.len())
            .filter(|&j| in_win(j, win(window)))
            .map(|j| brute(body, times, sig, j))
            .fold(f64::NEG_INFINITY, f64::max),
        Formula::Until { window, lhs, rhs } => (i..times.len())
            .filter(|&j| in_win(j, win(window)))
            .map(|j| {
                brute(rhs, times, sig, j).min(
                    (i..=j)
                        .map(|m| brute(lhs, times, sig, m))
                        .fold(f64::INFINITY, f64::min),
                )
            })
            .fold(f64::NEG_INFINITY, f64::max),
        Formula::Historically { window, body } | Formula::Once { window, body } => {
            let (a, b) = win(window);
            let vals = (0..=i)
                .filter(|&j| times[j] >= times[i] - b && times[j] <= times[i] - a)
                .map(|j| brute(body, times, sig, j));
            if matches!(f, Formula::Historically { .. }) {
                vals.fold(f64::INFINITY, f64::min)
            } else {
                vals.fold(f64::NEG_INFINITY, f64::max)
            }
        }
        Formula::Since { window, lhs, rhs } => {
            let (a, b) = win(window);
            (0..=i)
                .filter(|&j| times[j] >= times[i] - b && times[j] <= times[i] - a)
                .map(|j| {
                    brute(rhs, times, sig, j).min(
                        (j..=i)
                            .map(|m| brute(lhs, times, sig, m))
                            .fold(f64::INFINITY, f64::min),
                    )
                })
                .fold(f64::NEG_INFINITY, f64::max)
        }
    }
}

proptest! {
    #[test]
    fn robustness_sign_agrees_with_the_boolean_verdict(f in formula(), (times, sig) in trace()) {
        let ev = eval(&f, &times, &sig);
        let mut atoms = Vec::new();
        atoms_preorder(&f, &sig, &mut atoms);
        for i in 0..times.len() {
            let b = stl::boolean(&f, &times, &atoms, i);
            let r = ev.rho[i];
            if r > 0.0 { prop_assert!(b, "ρ = {r} > 0 but fails at {i}"); }
            if r < 0.0 { prop_assert!(!b, "ρ = {r} < 0 but holds at {i}"); }
        }
    }

    #[test]
    fn not_negates_and_and_or_are_min_and_max(a in formula(), b in formula(), (times, sig) in trace()) {
        let (ra, rb) = (eval(&a, &times, &sig).rho, eval(&b, &times, &sig).rho);
        let not = eval(&Formula::Not(Box::new(a.clone())), &times, &sig).rho;
        let and = eval(&Formula::And(Box::new(a.clone()), Box::new(b.clone())), &times, &sig).rho;
        let or = eval(&Formula::Or(Box::new(a), Box::new(b)), &times, &sig).rho;
        for i in 0..times.len() {
            prop_assert_eq!(not[i], -ra[i]);
            prop_assert_eq!(and[i], ra[i].min(rb[i]));
            prop_assert_eq!(or[i], ra[i].max(rb[i]));
        }
    }

    #[test]
    fn every_operator_matches_the_brute_force_evaluator(f in formula(), (times, sig) in trace()) {
        let ev = eval(&f, &times, &sig);
        for i in 0..times.len() {
            prop_assert_eq!(ev.rho[i], brute(&f, &times, &sig, i), "at {}", i);
        }
    }

    #[test]
    fn the_critical_atom_carries_the_robustness(f in formula(), (times, sig) in trace()) {
        let ev = eval(&f, &times, &sig);
        let r = ev.rho[0];
        prop_assume!(r.is_finite());
        let (atom, j) = stl::critical(&f, &ev, 0);
        let atom_rho = brute(atom, &times, &sig, j);
        prop_assert_eq!(atom_rho.abs(), r.abs());
    }
}
