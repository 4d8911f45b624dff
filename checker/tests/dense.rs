//! Differential test of the checker's continuous-time rule semantics against an independent
//! dense-time reference written here. The reference shares no code with `sortie_checker` (its
//! own interpolation, its own PTEM formula, its own window semantics) and no method with it:
//! the checker computes every sub-formula's robustness as an exact piecewise-linear signal
//! (Donzé–Ferrère–Maler sliding windows over its vertices); the reference evaluates the robust
//! semantics by exhaustion on a fine grid of instants.
//!
//! The reference, plainly:
//! * Grid: every multiple of `H` = 2⁻¹⁰ s (0.98 ms) up to the last sample, plus the analytic
//!   crossing times of the linear atoms (`x`, `y`, `speed` are linear between samples, so the
//!   instants where one of them is 0, or two are equal or opposite — where `and` / `or` / `not`
//!   switch operand — are roots of linear functions, computed in closed form). `H` is a dyadic:
//!   the samples (whole seconds) and every window end `τ + a` of a uniform `τ` are grid points.
//! * Atoms: evaluated at every grid time from the samples (linear interpolation, the
//!   Gaussians' density written out).
//! * `not` / `and` / `or` / `implies`: −, min, max, max(−·, ·) at every grid time.
//! * `always` / `eventually [a, b]` at τ: the min / max over *all* grid times in
//!   `[τ + a, τ + b]` where the body is defined (a window reaching past the flight covers its
//!   recorded part; no grid time → undefined). `φ until [a, b] ψ` at τ: the max over grid
//!   times `t'` in the window of `min(ψ(t'), min of φ over the grid times in [τ, t'])`,
//!   straight from the definition. Past-time operators are the same on the time-reversed grid.
//!   (The folds over index ranges go through [`Runs`], a table of folds over runs of 2^k
//!   elements, so that 10⁴ cases finish in minutes; it returns exactly what the plain loop
//!   returns, which `runs_fold_like_the_plain_loop` checks.)
//!
//! Tolerance (why the grid cannot miss anything that matters). Let `L` bound the rate of
//! change of every atom's robustness on the case's tracks (`lipschitz`); every sub-formula's
//! robustness is then `L`-Lipschitz in τ (min, max, sup and inf of `L`-Lipschitz functions). At
//! a grid time the reference is exact for atoms and Boolean operators, and each temporal
//! operator adds at most `L·H` (every instant of a window is within `H` of a grid time inside
//! it). So the reference's error at τ = 0 is at most `ε = L·H·d`, `d` the nesting depth of
//! temporal operators. A sign change of a signal that lasts less than a grid step has depth at
//! most `L·H`: it cannot flip a verdict the reference decides.
//!
//! Statements, over random formula trees (x / y / speed / dist to a point / dist between the
//! vehicles / ptem atoms; not, and, or, implies, always, eventually, until, historically, once,
//! since; random windows; depth ≤ 4) on random piecewise-linear tracks of two vehicles:
//! * the checker's certified interval `margin_bounds` (or its exact margin) lies within `ε` of
//!   the reference robustness ρ (plus 1e-9 relative for rounding);
//! * where `|ρ| > ε + width` the verdict is the reference's (pass / fail), and where ρ is
//!   undefined the checker says not evaluable;
//! * the first violation of a failing top-level `always [a, b]` lies inside its window, the
//!   body is violated there (within its `ε`), and not violated (by more than its `ε`) before.
//!
//! Run: `cargo test -p sortie-checker --test dense` (the CI count: at least 300 cases, more if
//! `PROPTEST_CASES` asks for more); the long run and its record:
//! `PROPTEST_CASES=10000 cargo test -p sortie-checker --test dense checker_agrees -- --nocapture`
//! (see `docs/properties.md`, "Dense-time rule semantics").

mod common;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use sortie_checker::{Outcome, Verdict, check_rule};
use sortie_engine::plan::*;
use sortie_engine::trajectory::{EntityKind, Trajectory};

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
    if s <= t[0] {
        return v[0];
    }
    for k in 0..t.len() - 1 {
        if s <= t[k + 1] {
            let w = (s - t[k]) / (t[k + 1] - t[k]);
            return v[k] + w * (v[k + 1] - v[k]);
        }
    }
    *v.last().unwrap()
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

/// The reference's grid step, s: 2⁻¹⁰ s.
const H: f64 = 1.0 / 1024.0;
/// Grid times closer than this are one instant; window ends are matched to grid times within it.
const SAME: f64 = 1e-9;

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

/// The grid: every multiple of `H` up to the last sample, and the closed-form crossing times
/// of the linear atoms (each atom with 0, each pair equal and opposite) on every sample
/// interval.
fn ref_grid(tr: &Tracks, f: &Formula) -> Vec<f64> {
    let end = *tr.t.last().unwrap();
    let n = (end / H).round() as usize;
    let mut g: Vec<f64> = (0..=n).map(|k| k as f64 * H).collect();
    let mut atoms = Vec::new();
    atoms_of(f, &mut atoms);
    atoms.retain(|a| matches!(kind_of(a), AtomKind::Xa | AtomKind::Yb | AtomKind::Speed));
    for k in 0..tr.t.len() - 1 {
        let (t0, t1) = (tr.t[k], tr.t[k + 1]);
        let r: Vec<(f64, f64)> = atoms
            .iter()
            .map(|a| (ref_atom(tr, a, t0), ref_atom(tr, a, t1)))
            .collect();
        let mut lines = r.clone();
        for i in 0..r.len() {
            for j in i + 1..r.len() {
                lines.push((r[i].0 - r[j].0, r[i].1 - r[j].1));
                lines.push((r[i].0 + r[j].0, r[i].1 + r[j].1));
            }
        }
        for (d0, d1) in lines {
            if (d0 < 0.0 && d1 > 0.0) || (d0 > 0.0 && d1 < 0.0) {
                g.push(t0 + (t1 - t0) * d0 / (d0 - d1));
            }
        }
    }
    g.sort_by(f64::total_cmp);
    g.dedup_by(|a, b| (*a - *b).abs() < SAME);
    g
}

/// A signal on the grid: `None` where undefined (always an interval of the grid).
type Sig = Vec<Option<f64>>;

/// First and last index where `s` is defined.
fn domain(s: &Sig) -> Option<(usize, usize)> {
    let d0 = s.iter().position(Option::is_some)?;
    let d1 = s.iter().rposition(Option::is_some)?;
    assert!(
        s[d0..=d1].iter().all(Option::is_some),
        "domain not an interval"
    );
    Some((d0, d1))
}

/// Indices of the grid times in `[lo, hi]` (within `SAME`), if any.
fn grid_range(g: &[f64], lo: f64, hi: f64) -> Option<(usize, usize)> {
    let j0 = g.partition_point(|&s| s < lo - SAME);
    let j1 = g.partition_point(|&s| s <= hi + SAME);
    (j0 < j1).then(|| (j0, j1 - 1))
}

/// Exact folds of an associative operation over index ranges: level `k` holds the fold of
/// every run of `2^k` consecutive elements, and a range is the left-to-right fold of the
/// longest runs that fit. Same value as folding the range element by element.
struct Runs<T> {
    levels: Vec<Vec<T>>,
    op: fn(T, T) -> T,
}

impl<T: Copy> Runs<T> {
    fn new(base: Vec<T>, op: fn(T, T) -> T) -> Self {
        let mut levels = vec![base];
        let mut len = 1;
        loop {
            let prev = levels.last().unwrap();
            if prev.len() <= len {
                break;
            }
            let next = (0..prev.len() - len)
                .map(|i| op(prev[i], prev[i + len]))
                .collect();
            levels.push(next);
            len *= 2;
        }
        Runs { levels, op }
    }

    /// The fold of elements `l..=r` in order (`l <= r`).
    fn fold(&self, l: usize, r: usize) -> T {
        let mut acc: Option<T> = None;
        let mut i = l;
        while i <= r {
            let mut k = 0;
            while k + 1 < self.levels.len() && i + (2usize << k) <= r + 1 {
                k += 1;
            }
            let x = self.levels[k][i];
            acc = Some(match acc {
                None => x,
                Some(a) => (self.op)(a, x),
            });
            i += 1 << k;
        }
        acc.expect("empty range")
    }
}

fn values(s: &Sig) -> Vec<f64> {
    s.iter().map(|v| v.unwrap_or(f64::NAN)).collect()
}

/// `always` (min) / `eventually` (max) `[a, b]` at every grid time τ: the extremum of the body
/// over the grid times in `[τ + a, τ + b]` where it is defined.
fn ref_window(g: &[f64], body: &Sig, a: f64, b: f64, min: bool) -> Sig {
    let Some((d0, d1)) = domain(body) else {
        return vec![None; g.len()];
    };
    let runs = Runs::new(values(body), if min { f64::min } else { f64::max });
    g.iter()
        .map(|&tau| {
            let (j0, j1) = grid_range(g, tau + a, tau + b)?;
            let (j0, j1) = (j0.max(d0), j1.min(d1));
            (j0 <= j1).then(|| runs.fold(j0, j1))
        })
        .collect()
}

/// The until monoid: for a range `[l, r]`, `(min φ over it, max over t' in it of
/// min(ψ(t'), min φ over [l, t']))`. Concatenating `[l, m]` and `[m+1, r]`:
/// the second part's `t'` see the first part's φ too.
fn until_op(x: (f64, f64), y: (f64, f64)) -> (f64, f64) {
    (x.0.min(y.0), x.1.max(x.0.min(y.1)))
}

/// `φ until [a, b] ψ` at every grid time τ where φ is defined: the max over grid times `t'` in
/// `[τ + a, τ + b]` (ψ defined at `t'`, φ on all of `[τ, t']`) of
/// `min(ψ(t'), min of φ over the grid times in [τ, t'])`.
fn ref_until(g: &[f64], phi: &Sig, psi: &Sig, a: f64, b: f64) -> Sig {
    let (Some((p0, p1)), Some((q0, q1))) = (domain(phi), domain(psi)) else {
        return vec![None; g.len()];
    };
    let base = values(phi)
        .into_iter()
        .zip(values(psi))
        .map(|(x, y)| (x, y.min(x)))
        .collect();
    let runs = Runs::new(base, until_op);
    (0..g.len())
        .map(|i| {
            if !(p0..=p1).contains(&i) {
                return None;
            }
            let (j0, j1) = grid_range(g, g[i] + a, g[i] + b)?;
            let (j0, j1) = (j0.max(q0), j1.min(q1).min(p1));
            if j0 > j1 {
                return None;
            }
            let u = runs.fold(j0, j1).1;
            let before = if j0 > i {
                runs.fold(i, j0 - 1).0
            } else {
                f64::INFINITY
            };
            Some(before.min(u))
        })
        .collect()
}

fn rev_grid(g: &[f64]) -> Vec<f64> {
    g.iter().rev().map(|s| -s).collect()
}

fn rev(s: Sig) -> Sig {
    s.into_iter().rev().collect()
}

/// Robustness of `f` at every grid time.
fn reference(tr: &Tracks, f: &Formula, g: &[f64]) -> Sig {
    let bounds = |w: &Option<Window>| w.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
    match f {
        Formula::Compare { .. } => g.iter().map(|&s| Some(ref_atom(tr, f, s))).collect(),
        Formula::Not(x) => reference(tr, x, g)
            .into_iter()
            .map(|v| v.map(|v| -v))
            .collect(),
        Formula::And(x, y) | Formula::Or(x, y) | Formula::Implies(x, y) => {
            let (vx, vy) = (reference(tr, x, g), reference(tr, y, g));
            vx.into_iter()
                .zip(vy)
                .map(|(p, q)| {
                    let (p, q) = (p?, q?);
                    Some(match f {
                        Formula::And(..) => p.min(q),
                        Formula::Or(..) => p.max(q),
                        _ => (-p).max(q),
                    })
                })
                .collect()
        }
        Formula::Always { window, body } => {
            let (a, b) = bounds(window);
            ref_window(g, &reference(tr, body, g), a, b, true)
        }
        Formula::Eventually { window, body } => {
            let (a, b) = bounds(window);
            ref_window(g, &reference(tr, body, g), a, b, false)
        }
        Formula::Historically { window, body } | Formula::Once { window, body } => {
            // [τ − b, τ − a] is [τ' + a, τ' + b] in reversed time τ' = −τ.
            let (a, b) = bounds(window);
            let min = matches!(f, Formula::Historically { .. });
            let vb = rev(reference(tr, body, g));
            rev(ref_window(&rev_grid(g), &vb, a, b, min))
        }
        Formula::Until { window, lhs, rhs } => {
            let (a, b) = bounds(window);
            ref_until(g, &reference(tr, lhs, g), &reference(tr, rhs, g), a, b)
        }
        Formula::Since { window, lhs, rhs } => {
            let (a, b) = bounds(window);
            let (vx, vy) = (rev(reference(tr, lhs, g)), rev(reference(tr, rhs, g)));
            rev(ref_until(&rev_grid(g), &vx, &vy, a, b))
        }
    }
}

/// Nesting depth of temporal operators: each adds at most `L·H` to the reference's error.
fn temporal_depth(f: &Formula) -> usize {
    match f {
        Formula::Compare { .. } => 0,
        Formula::Not(g) => temporal_depth(g),
        Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) => {
            temporal_depth(a).max(temporal_depth(b))
        }
        Formula::Always { body: g, .. }
        | Formula::Eventually { body: g, .. }
        | Formula::Historically { body: g, .. }
        | Formula::Once { body: g, .. } => 1 + temporal_depth(g),
        Formula::Until { lhs: a, rhs: b, .. } | Formula::Since { lhs: a, rhs: b, .. } => {
            1 + temporal_depth(a).max(temporal_depth(b))
        }
    }
}

#[test]
fn runs_fold_like_the_plain_loop() {
    // Pseudo-random values (a fixed LCG), every range of a few lengths, min and the until
    // monoid (not commutative: order matters) against the element-by-element loop.
    let mut s: u64 = 12345;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for n in [1usize, 2, 3, 7, 64, 100] {
        let base: Vec<(f64, f64)> = (0..n).map(|_| (next(), next())).collect();
        let mins = Runs::new(base.iter().map(|p| p.0).collect(), f64::min);
        let until = Runs::new(base.iter().map(|&(x, y)| (x, y.min(x))).collect(), until_op);
        for l in 0..n {
            for r in l..n {
                let plain_min = base[l..=r]
                    .iter()
                    .map(|p| p.0)
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(mins.fold(l, r), plain_min);
                // max over t' of min(ψ(t'), min φ over [l, t']), written out.
                let mut best = f64::NEG_INFINITY;
                for t in l..=r {
                    let run = base[l..=t]
                        .iter()
                        .map(|p| p.0)
                        .fold(f64::INFINITY, f64::min);
                    best = best.max(base[t].1.min(run));
                }
                assert_eq!(until.fold(l, r).1, best, "{l}..={r} of {n}");
            }
        }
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
        decisions: Default::default(),
    };
    common::flight(vec![mk("a", &tr.a), mk("b", &tr.b)])
}

/// Lipschitz bound (per s, report units) of every atom's robustness on these tracks.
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

/// What the cases showed, for the record of a run.
#[derive(Debug, Default)]
struct Tally {
    cases: usize,
    /// |ρ| > ε + width: the verdict must be the reference's.
    decided: usize,
    /// |ρ| ≤ ε + width: margin compared, verdict not.
    undecided: usize,
    not_evaluable: usize,
    inconclusive: usize,
    /// Inconclusive with a PTEM interval wider than its tolerance (budget exhausted).
    inconclusive_ptem: usize,
    /// Largest distance from ρ to the checker's interval (0 inside), and that over ε.
    max_margin_error: f64,
    max_error_over_eps: f64,
    /// Largest ε of a case.
    max_eps: f64,
}

fn reads_ptem(f: &Formula) -> bool {
    let mut atoms = Vec::new();
    atoms_of(f, &mut atoms);
    atoms.iter().any(|a| matches!(kind_of(a), AtomKind::Ptem))
}

/// Check one case; `Err` describes a disagreement.
fn one_case(f: &Formula, tr: &Tracks, tally: &mut Tally) -> Result<(), String> {
    let g = ref_grid(tr, f);
    let r = reference(tr, f, &g);
    let rule = common::rule("r", f.clone(), 1);
    let v: Verdict = check_rule(&plan(), &flight(tr), &rule);
    tally.cases += 1;
    let lip = lipschitz(tr);
    let eps = lip * H * temporal_depth(f) as f64;
    tally.max_eps = tally.max_eps.max(eps);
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
    let [lo, hi] = v.margin_bounds.unwrap_or([m, m]);
    let width = hi - lo;
    let err = (lo - rho).max(rho - hi).max(0.0);
    let slack = 1e-9 * rho.abs().max(1.0);
    tally.max_margin_error = tally.max_margin_error.max(err);
    if eps > 0.0 {
        tally.max_error_over_eps = tally.max_error_over_eps.max(err / eps);
    }
    if err > eps + slack {
        return Err(format!(
            "reference {rho} outside the checker's [{lo}, {hi}] by {err} (ε = {eps}): {v:?}"
        ));
    }
    if v.outcome == Outcome::Inconclusive {
        tally.inconclusive += 1;
        // Allowed where a PTEM atom's certified interval could not be narrowed to its
        // tolerance within the budget (the issue's acceptance: "within the documented
        // tolerance or reported inconclusive"); the interval was checked above to hold ρ.
        if reads_ptem(f) && width > v.tolerance.unwrap_or(0.0) {
            tally.inconclusive_ptem += 1;
            return Ok(());
        }
    }
    if rho.abs() <= eps + width + slack {
        tally.undecided += 1;
        return Ok(());
    }
    tally.decided += 1;
    let want = if rho > 0.0 {
        Outcome::Pass
    } else {
        Outcome::Fail
    };
    if v.outcome != want {
        return Err(format!(
            "verdict {:?}, reference {rho} (ε = {eps}): {v:?}",
            v.outcome
        ));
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
        let eb = lip * H * temporal_depth(body) as f64;
        let rb = reference(tr, body, &g);
        for (i, s) in g.iter().enumerate() {
            if *s >= a
                && *s < tf - 1e-9
                && let Some(x) = rb[i]
                && x < -eb - slack
            {
                return Err(format!(
                    "body violated at {s} ({x}, ε {eb}) before the first violation {tf}"
                ));
            }
        }
        // At the first violation the body is ≤ 0: within one grid step it is ≤ L·H (+ ε).
        let near = g
            .iter()
            .enumerate()
            .filter(|(_, s)| (**s - tf).abs() <= H)
            .filter_map(|(i, _)| rb[i])
            .fold(f64::INFINITY, f64::min);
        if near > eb + lip * H + slack {
            return Err(format!(
                "body not violated near the first violation {tf}: {near}"
            ));
        }
    }
    Ok(())
}

/// The CI count: at least this many cases whatever `PROPTEST_CASES` says (CI sets 64 for the
/// cheap property tests); more when it asks for more.
const MIN_CASES: u32 = 300;

#[test]
fn checker_agrees_with_the_dense_time_reference() {
    let asked: u32 = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let cases = asked.max(MIN_CASES);
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let tally = std::cell::RefCell::new(Tally::default());
    let started = std::time::Instant::now();
    let result = runner.run(&(formula(), tracks()), |(f, tr)| {
        one_case(&f, &tr, &mut tally.borrow_mut())
            .map_err(|e| TestCaseError::fail(format!("{e}\nformula: {f:?}\ntracks: {tr:?}")))
    });
    let t = tally.into_inner();
    println!(
        "dense differential: {} cases in {:.1} s: {} decided (verdict identical), {} within ε of 0, \
         {} not evaluable, {} inconclusive ({} of them PTEM intervals wider than the tolerance); max margin error {:.3e} (max error/ε {:.3}, max ε {:.3e})",
        t.cases,
        started.elapsed().as_secs_f64(),
        t.decided,
        t.undecided,
        t.not_evaluable,
        t.inconclusive,
        t.inconclusive_ptem,
        t.max_margin_error,
        t.max_error_over_eps,
        t.max_eps
    );
    if let Err(e) = result {
        panic!("{e}");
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

/// Cases the long differential run found, kept: each must agree with the reference.
#[test]
fn found_by_the_long_run() {
    let x = |op, c| Formula::Compare {
        lhs: Signal::X("a".into()),
        op,
        rhs: Signal::Const(c),
        unit: Unit::Metre,
    };
    // A PTEM atom deciding through two `until`s (a max over τ of a min over [τ, τ + 1]): the
    // refinement split the PTEM at instants that were not where the `until`'s value is
    // attained (the window's ends and the operands' crossings were not candidates) and stalled
    // at an interval 1.8e-3 wide around 1.6 /km² (tolerance 2.5e-6). With those candidates it
    // narrows to 2.1e-4 and still stalls (it refines one end of the max–min's window, not
    // both): inconclusive, with an interval that holds the reference.
    let f = Formula::Until {
        window: None,
        lhs: Box::new(x(CmpOp::Lt, 173.71334933338517)),
        rhs: Box::new(Formula::Until {
            window: Some(Window {
                start_s: 1.0,
                end_s: 2.0,
            }),
            lhs: Box::new(Formula::Compare {
                lhs: Signal::Ptem("a".into()),
                op: CmpOp::Gt,
                rhs: Signal::Const(5e-7),
                unit: Unit::PerSquareMetre,
            }),
            rhs: Box::new(Formula::Compare {
                lhs: Signal::Y("b".into()),
                op: CmpOp::Gt,
                rhs: Signal::Const(-400.0),
                unit: Unit::Metre,
            }),
        }),
    };
    let xs = [
        (-20.666015899347155, 105.59640489979098),
        (-2.4022101369446567, 105.59640489979098),
        (-2.4022101369446567, 105.59640489979098),
        (-2.4022101369446567, 55.14639160436491),
        (-46.76754850883539, 75.7212567217681),
    ];
    let mut tr = Tracks {
        t: (0..=24).map(f64::from).collect(),
        a: xs.iter().map(|&(x, y)| [x, y]).collect(),
        b: vec![[0.0, 0.0]; 25],
        speed: vec![10.0; 25],
    };
    tr.speed[0] = 20.0;
    for k in 5..25 {
        let x = match k {
            5..=9 => -46.76754850883539,
            10 | 11 => -102.57070895597269,
            _ => -147.70345940731607,
        };
        tr.a.push([x, 75.7212567217681]);
    }
    let mut tally = Tally::default();
    one_case(&f, &tr, &mut tally).unwrap();
    let v = run(f, &tr);
    let [lo, hi] = v.margin_bounds.unwrap();
    assert!(lo > 1.59 && hi - lo < 2.5e-4, "{v:?}");
    assert!(
        matches!(v.outcome, Outcome::Pass | Outcome::Inconclusive),
        "{v:?}"
    );

    // A failing `always (since …)` whose body reads a distance an `always [0, 1 s]` away: the
    // first-violation refinement split the atoms only at the violation's instants, not where
    // the body's value is decided, and reported 14.40626 s while the body is violated (by more
    // than the reference's ε) at 14.40430 s.
    let f = Formula::Always {
        window: None,
        body: Box::new(Formula::Since {
            window: None,
            lhs: Box::new(Formula::Always {
                window: Some(Window {
                    start_s: 0.0,
                    end_s: 1.0,
                }),
                body: Box::new(Formula::Compare {
                    lhs: Signal::Dist("a".into(), Place::Point([100.0, 50.0])),
                    op: CmpOp::Gt,
                    rhs: Signal::Const(225.28206755946715),
                    unit: Unit::Metre,
                }),
            }),
            rhs: Box::new(x(CmpOp::Lt, 248.37922023516455)),
        }),
    };
    let tr = Tracks {
        t: vec![
            0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 9.0, 10.0, 11.0, 12.0, 13.0, 15.0, 16.0, 17.0,
            18.0, 19.0, 20.0, 21.0, 22.0, 23.0, 24.0,
        ],
        a: vec![
            [184.72865471242207, -360.83810103500144],
            [127.80800016096785, -360.83810103500144],
            [108.9502581066841, -360.83810103500144],
            [108.9502581066841, -315.129041294236],
            [108.9502581066841, -256.364102626118],
            [108.9502581066841, -256.364102626118],
            [108.9502581066841, -262.67442985581204],
            [108.9502581066841, -307.64323069343084],
            [108.9502581066841, -332.6163517864062],
            [108.9502581066841, -332.6163517864062],
            [108.9502581066841, -332.6163517864062],
            [108.9502581066841, -309.31140331331875],
            [108.9502581066841, -309.31140331331875],
            [108.9502581066841, -195.3526492435479],
            [161.73645953865707, -140.1748224457706],
            [161.73645953865707, -140.1748224457706],
            [161.73645953865707, -140.1748224457706],
            [161.73645953865707, -140.1748224457706],
            [161.73645953865707, -140.1748224457706],
            [161.73645953865707, -140.1748224457706],
            [161.73645953865707, -140.1748224457706],
            [161.73645953865707, -140.1748224457706],
            [161.73645953865707, -140.1748224457706],
        ],
        b: vec![
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
        ],
        speed: vec![
            20.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0,
            10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0,
        ],
    };
    one_case(&f, &tr, &mut Tally::default()).unwrap();
}
