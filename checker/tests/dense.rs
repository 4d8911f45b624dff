//! Differential test of the checker's continuous-time rule semantics against an independent
//! dense-time reference written here (it shares no code with `sortie_checker`: its own linear
//! interpolation, its own PTEM formula, its own window semantics).
//!
//! The reference evaluates every sub-formula on a fine grid — a uniform step of 1/32 s, every
//! sample time, and the analytic crossing times of every pair of atoms and of every atom with 0
//! on each linear piece, each also shifted by every window end of the formula — taking the
//! window semantics literally: `always [a, b] φ` at τ is the min over grid times in
//! `[τ + a, τ + b]` where φ is defined; a sub-formula is undefined where its window holds no
//! grid time. Its error is bounded by `depth · L · h` with `L` the signals' Lipschitz constant,
//! so cases whose reference robustness is within that bound of 0 are "undecided by the oracle"
//! (their margin is still compared); every other case must get the same verdict.
//!
//! Windows have positive length (point windows `[a, a]` are covered by the explicit tests
//! below): on a grid, a point window only finds its instant when `τ + a` is a grid time.
//!
//! Statements, over random formula trees (x / y / speed / dist to a point / dist between the
//! vehicles / ptem atoms; not, and, or, implies, always, eventually, until, historically, once,
//! since; random windows; depth ≤ 4) on random piecewise-linear tracks of two vehicles:
//! * verdict identical to the reference's (pass / fail / not evaluable) whenever it is decided;
//! * margin within the reference's error bound plus the checker's own certified width;
//! * the first violation of a failing `always [a, b]` lies inside its window, the body is
//!   violated there, and not clearly violated before it.
//!
//! Run: `cargo test -p sortie-checker --test dense` (256 cases, the CI count);
//! `PROPTEST_CASES=10000 cargo test -p sortie-checker --test dense checker_agrees` for the long
//! run. Record of long runs: a first 10,000-case run stopped at a point window (`[a, a]`, see
//! above); a second at a rule decided by a distance that the checker called inconclusive
//! because another of its atoms read a PTEM (fixed: the deciding atom's tolerance counts).

mod common;

use proptest::prelude::*;
use sortie_checker::{Outcome, Verdict, check_rule};
use sortie_engine::plan::*;
use sortie_engine::trajectory::{EntityKind, Trajectory};

const H: f64 = 1.0 / 32.0;
const T_END: f64 = 24.0;
/// Gaussian threats of the test map: (x, y, σ) in m.
const THREATS: [(f64, f64, f64); 2] = [(300.0, 200.0, 150.0), (-200.0, -100.0, 250.0)];

#[derive(Debug, Clone)]
struct Tracks {
    t: Vec<f64>,
    a: Vec<[f64; 2]>,
    b: Vec<[f64; 2]>,
    speed: Vec<f64>,
}

fn lerp_track(t: &[f64], p: &[[f64; 2]], s: f64) -> [f64; 2] {
    if s <= t[0] {
        return p[0];
    }
    for k in 0..t.len() - 1 {
        if s <= t[k + 1] {
            let w = (s - t[k]) / (t[k + 1] - t[k]);
            return [
                p[k][0] + w * (p[k + 1][0] - p[k][0]),
                p[k][1] + w * (p[k + 1][1] - p[k][1]),
            ];
        }
    }
    *p.last().unwrap()
}

fn lerp1(t: &[f64], v: &[f64], s: f64) -> f64 {
    let p: Vec<[f64; 2]> = v.iter().map(|x| [*x, 0.0]).collect();
    lerp_track(t, &p, s)[0]
}

/// The reference PTEM per km² (fixed circular Gaussians).
fn ref_ptem(p: [f64; 2]) -> f64 {
    THREATS
        .iter()
        .map(|&(x, y, s)| {
            let d2 = (p[0] - x).powi(2) + (p[1] - y).powi(2);
            (-d2 / (2.0 * s * s)).exp() / (2.0 * std::f64::consts::PI * s * s)
        })
        .sum::<f64>()
        * 1e6
}

#[derive(Debug, Clone, Copy)]
enum AtomKind {
    Xa,
    Yb,
    Speed,
    DistPoint,
    DistAb,
    Ptem,
}

fn atom_signal(k: AtomKind) -> (Signal, Unit) {
    match k {
        AtomKind::Xa => (Signal::X("a".into()), Unit::Metre),
        AtomKind::Yb => (Signal::Y("b".into()), Unit::Metre),
        AtomKind::Speed => (Signal::Speed("a".into()), Unit::MetrePerSecond),
        AtomKind::DistPoint => (
            Signal::Dist("a".into(), Place::Point([100.0, 50.0])),
            Unit::Metre,
        ),
        AtomKind::DistAb => (
            Signal::Dist("a".into(), Place::Entity("b".into())),
            Unit::Metre,
        ),
        AtomKind::Ptem => (Signal::Ptem("a".into()), Unit::PerSquareMetre),
    }
}

/// The reference value of an atom's signal (report units) at `s`.
fn ref_signal(tr: &Tracks, k: AtomKind, s: f64) -> f64 {
    let pa = lerp_track(&tr.t, &tr.a, s);
    let pb = lerp_track(&tr.t, &tr.b, s);
    match k {
        AtomKind::Xa => pa[0],
        AtomKind::Yb => pb[1],
        AtomKind::Speed => lerp1(&tr.t, &tr.speed, s),
        AtomKind::DistPoint => ((pa[0] - 100.0).powi(2) + (pa[1] - 50.0).powi(2)).sqrt(),
        AtomKind::DistAb => ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2)).sqrt(),
        AtomKind::Ptem => ref_ptem(pa),
    }
}

fn atom_strategy() -> impl Strategy<Value = Formula> {
    (
        0..6usize,
        prop_oneof![
            Just(CmpOp::Lt),
            Just(CmpOp::Le),
            Just(CmpOp::Gt),
            Just(CmpOp::Ge)
        ],
        0.0..1.0f64,
    )
        .prop_map(|(k, op, u)| {
            let kind = [
                AtomKind::Xa,
                AtomKind::Yb,
                AtomKind::Speed,
                AtomKind::DistPoint,
                AtomKind::DistAb,
                AtomKind::Ptem,
            ][k];
            let (lhs, unit) = atom_signal(kind);
            // Thresholds inside each signal's range, in SI.
            let c = match kind {
                AtomKind::Xa | AtomKind::Yb => -400.0 + 800.0 * u,
                AtomKind::Speed => 10.0 + 30.0 * u,
                AtomKind::DistPoint | AtomKind::DistAb => 50.0 + 600.0 * u,
                AtomKind::Ptem => (0.5 + 6.0 * u) * 1e-6,
            };
            Formula::Compare {
                lhs,
                op,
                rhs: Signal::Const(c),
                unit,
            }
        })
}

fn window() -> impl Strategy<Value = Option<Window>> {
    prop_oneof![
        1 => Just(None),
        4 => (0..10u32, 1..8u32).prop_map(|(a, w)| Some(Window {
            start_s: f64::from(a),
            end_s: f64::from(a + w),
        })),
    ]
}

fn formula() -> impl Strategy<Value = Formula> {
    atom_strategy().prop_recursive(4, 12, 2, |f| {
        let bx = Box::new;
        prop_oneof![
            f.clone().prop_map(move |a| Formula::Not(bx(a))),
            (f.clone(), f.clone()).prop_map(move |(a, b)| Formula::And(bx(a), bx(b))),
            (f.clone(), f.clone()).prop_map(move |(a, b)| Formula::Or(bx(a), bx(b))),
            (f.clone(), f.clone()).prop_map(move |(a, b)| Formula::Implies(bx(a), bx(b))),
            (window(), f.clone()).prop_map(move |(window, a)| Formula::Always {
                window,
                body: bx(a)
            }),
            (window(), f.clone()).prop_map(move |(window, a)| Formula::Eventually {
                window,
                body: bx(a)
            }),
            (window(), f.clone(), f.clone()).prop_map(move |(window, a, b)| Formula::Until {
                window,
                lhs: bx(a),
                rhs: bx(b)
            }),
            (window(), f.clone()).prop_map(move |(window, a)| Formula::Historically {
                window,
                body: bx(a)
            }),
            (window(), f.clone()).prop_map(move |(window, a)| Formula::Once {
                window,
                body: bx(a)
            }),
            (window(), f.clone(), f).prop_map(move |(window, a, b)| Formula::Since {
                window,
                lhs: bx(a),
                rhs: bx(b)
            }),
        ]
    })
}

/// Tracks: samples every 1 or 2 s over [0, 24 s], steps of up to 60 m per second.
fn tracks() -> impl Strategy<Value = Tracks> {
    (
        prop::collection::vec(
            (
                1..3u32,
                (-60.0..60.0f64, -60.0..60.0f64),
                (-60.0..60.0f64, -60.0..60.0f64),
                10.0..40.0f64,
            ),
            24,
        ),
        (-400.0..400.0f64, -400.0..400.0f64),
        (-400.0..400.0f64, -400.0..400.0f64),
    )
        .prop_map(|(steps, a0, b0)| {
            let mut tr = Tracks {
                t: vec![0.0],
                a: vec![[a0.0, a0.1]],
                b: vec![[b0.0, b0.1]],
                speed: vec![20.0],
            };
            for (dt, da, db, sp) in steps {
                let t = *tr.t.last().unwrap() + f64::from(dt);
                if t > T_END {
                    break;
                }
                let dt = f64::from(dt);
                let (pa, pb) = (*tr.a.last().unwrap(), *tr.b.last().unwrap());
                tr.t.push(t);
                tr.a.push([pa[0] + da.0 * dt, pa[1] + da.1 * dt]);
                tr.b.push([pb[0] + db.0 * dt, pb[1] + db.1 * dt]);
                tr.speed.push(sp);
            }
            tr
        })
}

// ------------------------------------------------------------------------- the reference

fn windows_of(f: &Formula, out: &mut Vec<f64>) {
    match f {
        Formula::Compare { .. } => {}
        Formula::Not(g) => windows_of(g, out),
        Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) => {
            windows_of(a, out);
            windows_of(b, out);
        }
        Formula::Always { window, body }
        | Formula::Eventually { window, body }
        | Formula::Historically { window, body }
        | Formula::Once { window, body } => {
            if let Some(w) = window {
                out.extend([w.start_s, w.end_s]);
            }
            windows_of(body, out);
        }
        Formula::Until { window, lhs, rhs } | Formula::Since { window, lhs, rhs } => {
            if let Some(w) = window {
                out.extend([w.start_s, w.end_s]);
            }
            windows_of(lhs, out);
            windows_of(rhs, out);
        }
    }
}

fn atoms_of<'f>(f: &'f Formula, out: &mut Vec<&'f Formula>) {
    match f {
        Formula::Compare { .. } => out.push(f),
        Formula::Not(g)
        | Formula::Always { body: g, .. }
        | Formula::Eventually { body: g, .. }
        | Formula::Historically { body: g, .. }
        | Formula::Once { body: g, .. } => atoms_of(g, out),
        Formula::And(a, b)
        | Formula::Or(a, b)
        | Formula::Implies(a, b)
        | Formula::Until { lhs: a, rhs: b, .. }
        | Formula::Since { lhs: a, rhs: b, .. } => {
            atoms_of(a, out);
            atoms_of(b, out);
        }
    }
}

fn kind_of(atom: &Formula) -> AtomKind {
    let Formula::Compare { lhs, .. } = atom else {
        unreachable!()
    };
    match lhs {
        Signal::X(_) => AtomKind::Xa,
        Signal::Y(_) => AtomKind::Yb,
        Signal::Speed(_) => AtomKind::Speed,
        Signal::Dist(_, Place::Point(_)) => AtomKind::DistPoint,
        Signal::Dist(..) => AtomKind::DistAb,
        _ => AtomKind::Ptem,
    }
}

/// Robustness of an atom (report units) at `s`.
fn ref_atom(tr: &Tracks, atom: &Formula, s: f64) -> f64 {
    let Formula::Compare { op, rhs, .. } = atom else {
        unreachable!()
    };
    let Signal::Const(c) = rhs else {
        unreachable!()
    };
    let k = kind_of(atom);
    let scale = if matches!(k, AtomKind::Ptem) {
        1e6
    } else {
        1.0
    };
    let v = ref_signal(tr, k, s);
    let c = c * scale;
    match op {
        CmpOp::Lt | CmpOp::Le => c - v,
        _ => v - c,
    }
}

/// The reference's grid: uniform, samples, atom crossings (found by bisection on each
/// uniform cell where the sign of a difference changes), each shifted by every window end.
fn ref_grid(tr: &Tracks, f: &Formula) -> Vec<f64> {
    let mut atoms = Vec::new();
    atoms_of(f, &mut atoms);
    let mut ws = vec![0.0];
    windows_of(f, &mut ws);
    let n = (T_END / H).round() as usize;
    let mut g: Vec<f64> = (0..=n).map(|k| k as f64 * H).collect();
    g.extend(tr.t.iter().copied());
    let mut cross = Vec::new();
    let diffs = |s: f64| -> Vec<f64> {
        let v: Vec<f64> = atoms.iter().map(|a| ref_atom(tr, a, s)).collect();
        let mut d = v.clone();
        for i in 0..v.len() {
            for j in i + 1..v.len() {
                d.push(v[i] - v[j]);
                d.push(v[i] + v[j]);
            }
        }
        d
    };
    for k in 0..n {
        let (s0, s1) = (k as f64 * H, (k + 1) as f64 * H);
        let (d0, d1) = (diffs(s0), diffs(s1));
        for q in 0..d0.len() {
            if (d0[q] < 0.0) != (d1[q] < 0.0) {
                let (mut lo, mut hi) = (s0, s1);
                for _ in 0..50 {
                    let m = 0.5 * (lo + hi);
                    if (diffs(m)[q] < 0.0) == (d0[q] < 0.0) {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                cross.push(0.5 * (lo + hi));
            }
        }
    }
    for c in cross {
        for w in &ws {
            for s in [c - w, c + w] {
                if (0.0..=T_END).contains(&s) {
                    g.push(s);
                }
            }
        }
    }
    g.retain(|s| *s <= *tr.t.last().unwrap() + 1e-12);
    g.sort_by(f64::total_cmp);
    g.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    g
}

/// Robustness of `f` at every grid time; `None` where undefined.
fn reference(tr: &Tracks, f: &Formula, g: &[f64]) -> Vec<Option<f64>> {
    let n = g.len();
    let tol = 1e-9;
    let window_idx = |i: usize, lo: f64, hi: f64| -> (usize, usize) {
        let _ = i;
        let a = g.partition_point(|&s| s < lo - tol);
        let b = g.partition_point(|&s| s <= hi + tol);
        (a, b)
    };
    match f {
        Formula::Compare { .. } => g.iter().map(|&s| Some(ref_atom(tr, f, s))).collect(),
        Formula::Not(x) => reference(tr, x, g)
            .into_iter()
            .map(|v| v.map(|v| -v))
            .collect(),
        Formula::And(x, y) | Formula::Or(x, y) | Formula::Implies(x, y) => {
            let (vx, vy) = (reference(tr, x, g), reference(tr, y, g));
            (0..n)
                .map(|i| match (vx[i], vy[i]) {
                    (Some(a), Some(b)) => Some(match f {
                        Formula::And(..) => a.min(b),
                        Formula::Or(..) => a.max(b),
                        _ => (-a).max(b),
                    }),
                    _ => None,
                })
                .collect()
        }
        Formula::Always { window, body }
        | Formula::Eventually { window, body }
        | Formula::Historically { window, body }
        | Formula::Once { window, body } => {
            let vb = reference(tr, body, g);
            let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            let past = matches!(f, Formula::Historically { .. } | Formula::Once { .. });
            let min = matches!(f, Formula::Always { .. } | Formula::Historically { .. });
            (0..n)
                .map(|i| {
                    let (lo, hi) = if past {
                        (g[i] - b, g[i] - a)
                    } else {
                        (g[i] + a, g[i] + b)
                    };
                    let (j0, j1) = window_idx(i, lo, hi);
                    let vals = (j0..j1).filter_map(|j| vb[j]);
                    if min {
                        vals.reduce(f64::min)
                    } else {
                        vals.reduce(f64::max)
                    }
                })
                .collect()
        }
        Formula::Until { window, lhs, rhs } | Formula::Since { window, lhs, rhs } => {
            let (vx, vy) = (reference(tr, lhs, g), reference(tr, rhs, g));
            let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            let past = matches!(f, Formula::Since { .. });
            (0..n)
                .map(|i| {
                    let mut best: Option<f64> = None;
                    let mut run = f64::INFINITY;
                    let order: Vec<usize> = if past {
                        (0..=i).rev().collect()
                    } else {
                        (i..n).collect()
                    };
                    for j in order {
                        let d = (g[j] - g[i]).abs();
                        if d > b + tol {
                            break;
                        }
                        let Some(x) = vx[j] else { break };
                        run = run.min(x);
                        if d >= a - tol
                            && let Some(y) = vy[j]
                        {
                            let v = y.min(run);
                            best = Some(best.map_or(v, |b: f64| b.max(v)));
                        }
                    }
                    best
                })
                .collect()
        }
    }
}

fn depth(f: &Formula) -> usize {
    match f {
        Formula::Compare { .. } => 0,
        Formula::Not(g)
        | Formula::Always { body: g, .. }
        | Formula::Eventually { body: g, .. }
        | Formula::Historically { body: g, .. }
        | Formula::Once { body: g, .. } => 1 + depth(g),
        Formula::And(a, b)
        | Formula::Or(a, b)
        | Formula::Implies(a, b)
        | Formula::Until { lhs: a, rhs: b, .. }
        | Formula::Since { lhs: a, rhs: b, .. } => 1 + depth(a).max(depth(b)),
    }
}

// ------------------------------------------------------------------------- the checker side

fn plan() -> Plan {
    let mut p = common::plan(
        vec![],
        THREATS
            .iter()
            .enumerate()
            .map(|(i, &(x, y, s))| common::gaussian(&format!("g{i}"), [x, y], s))
            .collect(),
    );
    p.map.fmax_per_m2 = None;
    p
}

fn flight(tr: &Tracks) -> sortie_engine::trajectory::Flight {
    let mk = |name: &str, ps: &[[f64; 2]]| Trajectory {
        entity: name.into(),
        kind: EntityKind::Vehicle,
        samples: tr
            .t
            .iter()
            .zip(ps)
            .zip(&tr.speed)
            .map(|((&t, &p), &sp)| {
                let mut s = common::sample(t, p);
                s.speed_mps = sp;
                s
            })
            .collect(),
        decisions: vec![],
    };
    common::flight(vec![mk("a", &tr.a), mk("b", &tr.b)])
}

/// Lipschitz bound (per s, report units) of every atom on these tracks.
fn lipschitz(tr: &Tracks) -> f64 {
    let mut l: f64 = 1.0;
    for k in 0..tr.t.len() - 1 {
        let dt = tr.t[k + 1] - tr.t[k];
        let va = ((tr.a[k + 1][0] - tr.a[k][0]).hypot(tr.a[k + 1][1] - tr.a[k][1])) / dt;
        let vb = ((tr.b[k + 1][0] - tr.b[k][0]).hypot(tr.b[k + 1][1] - tr.b[k][1])) / dt;
        let dv = (tr.speed[k + 1] - tr.speed[k]).abs() / dt;
        l = l.max(va + vb).max(dv);
    }
    // ptem: |∇f| ≤ Σ peak · e^{-1/2} / σ, per km², times the speed.
    let grad: f64 = THREATS
        .iter()
        .map(|&(_, _, s)| 1e6 / (2.0 * std::f64::consts::PI * s * s) * (-0.5f64).exp() / s)
        .sum();
    l.max(grad * l)
}

#[derive(Debug, Default)]
struct Tally {
    cases: usize,
    decided: usize,
    not_evaluable: usize,
    inconclusive: usize,
}

/// Check one case; `Err` describes a disagreement.
fn one_case(f: &Formula, tr: &Tracks, tally: &mut Tally) -> Result<(), String> {
    let g = ref_grid(tr, f);
    let r = reference(tr, f, &g);
    let rule = common::rule("r", f.clone(), 1);
    let v: Verdict = check_rule(&plan(), &flight(tr), &rule);
    tally.cases += 1;
    let bound = (depth(f) as f64 + 1.0) * lipschitz(tr) * H;
    let Some(rho) = r[0] else {
        tally.not_evaluable += 1;
        return if v.outcome == Outcome::NotEvaluable {
            Ok(())
        } else {
            Err(format!("reference: not evaluable; checker: {v:?}"))
        };
    };
    if v.outcome == Outcome::NotEvaluable || v.outcome == Outcome::Error {
        return Err(format!("reference {rho}; checker: {v:?}"));
    }
    let m = v.margin.ok_or_else(|| format!("no margin: {v:?}"))?;
    let width = v.margin_bounds.map_or(0.0, |b| b[1] - b[0]);
    if (m - rho).abs() > bound + width + 1e-9 * rho.abs().max(1.0) {
        return Err(format!(
            "margin {m} vs reference {rho} (bound {bound}, width {width}): {v:?}"
        ));
    }
    if v.outcome == Outcome::Inconclusive {
        tally.inconclusive += 1;
    }
    if rho.abs() > bound + width {
        tally.decided += 1;
        let want = if rho > 0.0 {
            Outcome::Pass
        } else {
            Outcome::Fail
        };
        if v.outcome != want {
            return Err(format!("verdict {:?}, reference {rho}: {v:?}", v.outcome));
        }
        if want == Outcome::Fail
            && let Formula::Always { window, body } = f
        {
            let (a, b) = window.map_or((0.0, T_END), |w| (w.start_s, w.end_s));
            let tf = v
                .first_violation_s
                .ok_or_else(|| format!("no first violation: {v:?}"))?;
            let end = b.min(*tr.t.last().unwrap());
            if !(tf >= a - 1e-9 && tf <= end + 1e-9) {
                return Err(format!("first violation {tf} outside [{a}, {end}]: {v:?}"));
            }
            let rb = reference(tr, body, &g);
            for (i, s) in g.iter().enumerate() {
                if *s >= a
                    && *s < tf - H
                    && let Some(x) = rb[i]
                    && x < -bound
                {
                    return Err(format!(
                        "body clearly violated at {s} ({x}) before the first violation {tf}"
                    ));
                }
            }
            // At the first violation (or within one grid step after it) the body is violated.
            let near = g
                .iter()
                .enumerate()
                .filter(|(_, s)| (**s - tf).abs() <= H)
                .filter_map(|(i, _)| rb[i])
                .fold(f64::INFINITY, f64::min);
            if near > bound {
                return Err(format!(
                    "body not violated near the first violation {tf}: {near}"
                ));
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(256),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn checker_agrees_with_the_dense_time_reference(f in formula(), tr in tracks()) {
        let mut tally = Tally::default();
        if let Err(e) = one_case(&f, &tr, &mut tally) {
            prop_assert!(false, "{e}\nformula: {f:?}\ntracks: {tr:?}");
        }
    }
}

/// Tracks of the issue's shape: `a` goes 0 → 1000 m → 0 in x between three samples.
fn zigzag() -> Tracks {
    Tracks {
        t: vec![0.0, 10.0, 20.0],
        a: vec![[0.0, 0.0], [1000.0, 0.0], [0.0, 0.0]],
        b: vec![[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]],
        speed: vec![20.0, 20.0, 20.0],
    }
}

fn x_a(op: CmpOp, c: f64) -> Formula {
    Formula::Compare {
        lhs: Signal::X("a".into()),
        op,
        rhs: Signal::Const(c),
        unit: Unit::Metre,
    }
}

fn run(f: Formula, tr: &Tracks) -> Verdict {
    check_rule(&plan(), &flight(tr), &common::rule("r", f, 1))
}

#[test]
fn or_of_two_atoms_that_cross_between_samples_fails() {
    // always (x < 400 or x > 600): x passes through [400, 600] twice; worst margin −100 m at
    // x = 500 (t = 5 s).
    let f = Formula::Always {
        window: None,
        body: Box::new(Formula::Or(
            Box::new(x_a(CmpOp::Lt, 400.0)),
            Box::new(x_a(CmpOp::Gt, 600.0)),
        )),
    };
    let v = run(f, &zigzag());
    assert_eq!(v.outcome, Outcome::Fail, "{v:?}");
    assert!((v.margin.unwrap() + 100.0).abs() < 1e-9, "{v:?}");
    assert!((v.worst_s.unwrap() - 5.0).abs() < 1e-9, "{v:?}");
    // First violation: x crosses 400 m at t = 4 s.
    assert!((v.first_violation_s.unwrap() - 4.0).abs() < 1e-9, "{v:?}");
}

#[test]
fn and_of_two_atoms_is_satisfied_between_samples() {
    // eventually (x > 400 and x < 600): holds at t = 5 s with margin 100 m.
    let f = Formula::Eventually {
        window: None,
        body: Box::new(Formula::And(
            Box::new(x_a(CmpOp::Gt, 400.0)),
            Box::new(x_a(CmpOp::Lt, 600.0)),
        )),
    };
    let v = run(f, &zigzag());
    assert_eq!(v.outcome, Outcome::Pass, "{v:?}");
    assert!((v.margin.unwrap() - 100.0).abs() < 1e-9, "{v:?}");
}

#[test]
fn nested_windows_see_their_shifted_ends() {
    // x ≥ 900 m holds only on [9 s, 11 s] (2 s): eventually [0, 20 s] always [0, 4 s] x ≥ 900
    // fails. The best τ is 8 s: over [8, 12], min x = 800 m, margin −100 m.
    let f = Formula::Eventually {
        window: Some(Window {
            start_s: 0.0,
            end_s: 20.0,
        }),
        body: Box::new(Formula::Always {
            window: Some(Window {
                start_s: 0.0,
                end_s: 4.0,
            }),
            body: Box::new(x_a(CmpOp::Ge, 900.0)),
        }),
    };
    let v = run(f, &zigzag());
    assert_eq!(v.outcome, Outcome::Fail, "{v:?}");
    assert!((v.margin.unwrap() + 100.0).abs() < 1e-9, "{v:?}");
}

#[test]
fn first_violation_of_a_windowed_always_is_inside_its_window() {
    // x > 100 m is violated on [0, 1 s] and [19 s, 20 s]; the window [10 s, 20 s] sees only
    // the second: first violation at 19 s (not 0 s, not before the window).
    let f = Formula::Always {
        window: Some(Window {
            start_s: 10.0,
            end_s: 20.0,
        }),
        body: Box::new(x_a(CmpOp::Gt, 100.0)),
    };
    let v = run(f, &zigzag());
    assert_eq!(v.outcome, Outcome::Fail, "{v:?}");
    assert!((v.first_violation_s.unwrap() - 19.0).abs() < 1e-9, "{v:?}");
    // A violation already at the window's start is reported at the start.
    let f = Formula::Always {
        window: Some(Window {
            start_s: 15.0,
            end_s: 20.0,
        }),
        body: Box::new(x_a(CmpOp::Gt, 600.0)),
    };
    let v = run(f, &zigzag());
    assert!((v.first_violation_s.unwrap() - 15.0).abs() < 1e-9, "{v:?}");
}

#[test]
fn a_window_after_the_flight_is_not_evaluable_unless_vacuous_ok() {
    let f = Formula::Always {
        window: Some(Window {
            start_s: 30.0,
            end_s: 40.0,
        }),
        body: Box::new(x_a(CmpOp::Gt, 100.0)),
    };
    let v = run(f.clone(), &zigzag());
    assert_eq!(v.outcome, Outcome::NotEvaluable, "{v:?}");
    assert!(!v.holds());
    assert!(v.message.contains("20 s"), "{}", v.message);
    let mut rule = common::rule("r", f, 1);
    rule.vacuous_ok = true;
    let v = check_rule(&plan(), &flight(&zigzag()), &rule);
    assert_eq!(v.outcome, Outcome::Pass, "{v:?}");
    assert_eq!(v.margin, None);
    assert!(v.margin_unbounded.is_some());
}

#[test]
fn nan_in_a_signal_is_a_failure_of_its_own_kind() {
    // sqrt(x(a) / 1 m) < 10000 with x going negative: NaN, never a pass.
    let f = Formula::Always {
        window: None,
        body: Box::new(Formula::Compare {
            lhs: Signal::Call(Func::Sqrt, vec![Signal::X("a".into())]),
            op: CmpOp::Lt,
            rhs: Signal::Const(10000.0),
            unit: Unit::Dimensionless,
        }),
    };
    let mut tr = zigzag();
    tr.a[2] = [-500.0, 0.0];
    let v = run(f, &tr);
    assert_eq!(v.outcome, Outcome::NotFinite, "{v:?}");
    assert!(
        v.message.contains("not finite at t = 20 s"),
        "{}",
        v.message
    );
    // NaN in the flight's positions.
    let f = Formula::Always {
        window: None,
        body: Box::new(x_a(CmpOp::Lt, 10_000.0)),
    };
    let mut tr = zigzag();
    tr.a[2] = [f64::NAN, 0.0];
    let v = run(f, &tr);
    assert_eq!(v.outcome, Outcome::NotFinite, "{v:?}");
    assert!(v.message.contains("flight's state of `a`"), "{}", v.message);
    let report = sortie_checker::Report {
        mission: "m".into(),
        seed: 0,
        verdicts: vec![v],
    };
    let file = sortie_checker::CheckedFile::from_source("m.mission", b"", &report);
    for out in [
        sortie_checker::render_json(std::slice::from_ref(&file)),
        sortie_checker::render_sarif(std::slice::from_ref(&file)),
        sortie_checker::render_text(std::slice::from_ref(&file)),
    ] {
        assert!(
            !out.contains("NaN") && !out.contains("nan") && !out.contains("inf"),
            "{out}"
        );
        assert!(!out.contains("\"margin\": null"), "{out}");
    }
}

#[test]
fn past_time_operators_look_back() {
    // always (x > 900 implies once [0 s, 3 s] x < 850): while x > 900 (9 s..11 s) x was below
    // 850 within the last 3 s; the least margin is at 11.25 s on the way down, where
    // 900 − x(τ) = 25 m and 850 − x(τ − 3 s) = 25 m. With [0, 0.5 s] it fails (at 10 s:
    // margin −100 m).
    let f = |w: f64| Formula::Always {
        window: None,
        body: Box::new(Formula::Implies(
            Box::new(x_a(CmpOp::Gt, 900.0)),
            Box::new(Formula::Once {
                window: Some(Window {
                    start_s: 0.0,
                    end_s: w,
                }),
                body: Box::new(x_a(CmpOp::Lt, 850.0)),
            }),
        )),
    };
    let v = run(f(3.0), &zigzag());
    assert_eq!(v.outcome, Outcome::Pass, "{v:?}");
    assert!((v.margin.unwrap() - 25.0).abs() < 1e-9, "{v:?}");
    assert!((v.worst_s.unwrap() - 11.25).abs() < 1e-9, "{v:?}");
    let v = run(f(0.5), &zigzag());
    assert_eq!(v.outcome, Outcome::Fail, "{v:?}");
    assert!((v.margin.unwrap() + 100.0).abs() < 1e-9, "{v:?}");
    // x < 500 since x < 100: at 20 s (x = 0) x < 500 has held since 15 s; x < 100 held at 19 s.
    let g = Formula::Eventually {
        window: Some(Window {
            start_s: 20.0,
            end_s: 20.0,
        }),
        body: Box::new(Formula::Since {
            window: None,
            lhs: Box::new(x_a(CmpOp::Lt, 500.0)),
            rhs: Box::new(x_a(CmpOp::Lt, 100.0)),
        }),
    };
    let v = run(g, &zigzag());
    assert_eq!(v.outcome, Outcome::Pass, "{v:?}");
    assert!((v.margin.unwrap() - 100.0).abs() < 1e-9, "{v:?}");
}
