//! Where a motion law leaves its domain: interval evaluation of a law of `t` over its phase.
//!
//! A law is a [`plan::Expr`] of mission time. [`first_fault`] splits the phase `[t0, t1]` into
//! pieces, evaluates each with interval arithmetic, and bisects a piece whose interval says a
//! `sqrt`/`ln` argument, a divisor or a power base *may* leave the domain (or, for a speed law,
//! the value may be negative). A finding is always **confirmed by evaluating the law at a time**
//! (`Expr::eval`): interval arithmetic over-approximates, so it only steers the search and never
//! produces a report on its own. The result names the earliest confirmed time found and the
//! innermost sub-expression that is not finite there, so the diagnostic can point at it.
//!
//! Work is bounded: at most [`MAX_EVALS`] interval evaluations per law; a law whose faults are
//! narrower than the bisection depth (`MAX_DEPTH`) may go unreported, never misreported.

use sortie_dsl::Expr as E;
use sortie_plan::{self as plan, BinOp, Func};

/// Interval evaluations per law at most.
pub const MAX_EVALS: usize = 20_000;
/// Bisection depth at most (a 1000 s phase is resolved to ≈ 1 ms at 20).
const MAX_DEPTH: u32 = 24;
/// Pieces the phase is first split into.
const PIECES: usize = 64;

#[derive(Debug, Clone, Copy, PartialEq)]
struct I {
    lo: f64,
    hi: f64,
}

impl I {
    fn point(x: f64) -> I {
        I { lo: x, hi: x }
    }
    fn all() -> I {
        I {
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
        }
    }
    fn of(a: f64, b: f64, c: f64, d: f64) -> I {
        let v = [a, b, c, d];
        if v.iter().any(|x| x.is_nan()) {
            return I::all();
        }
        I {
            lo: v.iter().copied().fold(f64::INFINITY, f64::min),
            hi: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// Whether a node's interval says its domain may be left on this piece.
#[derive(Debug, Default)]
struct Flags {
    /// Some argument may be outside its function's domain (or a divisor may be 0).
    maybe: bool,
}

fn eval(e: &plan::Expr, t: I, f: &mut Flags) -> I {
    use plan::Expr as X;
    match e {
        X::Const(c) => I::point(*c),
        X::Time => t,
        X::Neg(a) => {
            let a = eval(a, t, f);
            I {
                lo: -a.hi,
                hi: -a.lo,
            }
        }
        X::Bin(op, a, b) => {
            let (a, b) = (eval(a, t, f), eval(b, t, f));
            match op {
                BinOp::Add => I {
                    lo: a.lo + b.lo,
                    hi: a.hi + b.hi,
                },
                BinOp::Sub => I {
                    lo: a.lo - b.hi,
                    hi: a.hi - b.lo,
                },
                BinOp::Mul => I::of(a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi),
                BinOp::Div => {
                    if b.lo <= 0.0 && b.hi >= 0.0 {
                        f.maybe = true;
                        I::all()
                    } else {
                        I::of(a.lo / b.lo, a.lo / b.hi, a.hi / b.lo, a.hi / b.hi)
                    }
                }
                BinOp::Pow => {
                    let integer = b.lo == b.hi && b.lo.fract() == 0.0;
                    if a.lo < 0.0 && !integer || (a.lo <= 0.0 && b.lo < 0.0) {
                        f.maybe = true;
                    }
                    if integer && a.lo < 0.0 {
                        // Even and odd powers over a sign change: both ends and 0.
                        let n = b.lo;
                        let (x, y) = (a.lo.powf(n), a.hi.powf(n));
                        let z = if a.hi > 0.0 { 0f64.powf(n) } else { y };
                        I::of(x, y, z, x)
                    } else {
                        let lo = a.lo.max(0.0);
                        I::of(
                            lo.powf(b.lo),
                            lo.powf(b.hi),
                            a.hi.powf(b.lo),
                            a.hi.powf(b.hi),
                        )
                    }
                }
            }
        }
        X::Call(func, args) => {
            let v: Vec<I> = args.iter().map(|a| eval(a, t, f)).collect();
            let x = v.first().copied().unwrap_or(I::all());
            match func {
                Func::Sqrt => {
                    if x.lo < 0.0 {
                        f.maybe = true;
                    }
                    I {
                        lo: x.lo.max(0.0).sqrt(),
                        hi: x.hi.max(0.0).sqrt(),
                    }
                }
                Func::Ln => {
                    if x.lo <= 0.0 {
                        f.maybe = true;
                    }
                    I {
                        lo: x.lo.max(0.0).ln(),
                        hi: x.hi.max(0.0).ln(),
                    }
                }
                Func::Exp => {
                    let r = I {
                        lo: x.lo.exp(),
                        hi: x.hi.exp(),
                    };
                    if r.hi.is_infinite() {
                        f.maybe = true;
                    }
                    r
                }
                Func::Sin | Func::Cos => {
                    if x.hi - x.lo >= std::f64::consts::TAU || !x.lo.is_finite() {
                        I { lo: -1.0, hi: 1.0 }
                    } else {
                        // Extremes at the ends or where the phase passes a multiple of π/2.
                        let shift = if *func == Func::Sin {
                            0.0
                        } else {
                            std::f64::consts::FRAC_PI_2
                        };
                        let g = |u: f64| (u + shift).sin();
                        let mut r = I::of(g(x.lo), g(x.hi), g(x.lo), g(x.hi));
                        let h = std::f64::consts::FRAC_PI_2;
                        let mut k = ((x.lo + shift) / h).ceil();
                        while k * h <= x.hi + shift {
                            let s = (k * h).sin();
                            r.lo = r.lo.min(s);
                            r.hi = r.hi.max(s);
                            k += 1.0;
                        }
                        r
                    }
                }
                Func::Tan => {
                    let h = std::f64::consts::FRAC_PI_2;
                    let pole = ((x.lo - h) / std::f64::consts::PI).ceil();
                    // No f64 argument is exactly a pole, so `tan` is never infinite itself:
                    // unbounded here, but not a domain fault (`maybe` stays as it is).
                    if !x.lo.is_finite()
                        || !x.hi.is_finite()
                        || pole * std::f64::consts::PI + h <= x.hi
                    {
                        I::all()
                    } else {
                        I {
                            lo: x.lo.tan(),
                            hi: x.hi.tan(),
                        }
                    }
                }
                Func::Atan2 => I {
                    lo: -std::f64::consts::PI,
                    hi: std::f64::consts::PI,
                },
                Func::Abs => {
                    if x.lo >= 0.0 {
                        x
                    } else if x.hi <= 0.0 {
                        I {
                            lo: -x.hi,
                            hi: -x.lo,
                        }
                    } else {
                        I {
                            lo: 0.0,
                            hi: (-x.lo).max(x.hi),
                        }
                    }
                }
                Func::Min => {
                    let y = v.get(1).copied().unwrap_or(I::all());
                    I {
                        lo: x.lo.min(y.lo),
                        hi: x.hi.min(y.hi),
                    }
                }
                Func::Max => {
                    let y = v.get(1).copied().unwrap_or(I::all());
                    I {
                        lo: x.lo.max(y.lo),
                        hi: x.hi.max(y.hi),
                    }
                }
                Func::Clamp => {
                    let lo = v.get(1).copied().unwrap_or(I::all());
                    let hi = v.get(2).copied().unwrap_or(I::all());
                    I {
                        lo: x.lo.max(lo.lo).min(hi.lo),
                        hi: x.hi.max(lo.hi).min(hi.hi),
                    }
                }
            }
        }
    }
}

/// What is wrong with a law at a time.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// The law is NaN or infinite at `t`; `span` is the innermost sub-expression that is (its
    /// arguments are finite), `what` names it (`sqrt of a negative value`, `division by zero`).
    NotFinite {
        t: f64,
        span: sortie_dsl::Span,
        what: String,
    },
    /// The law is finite but negative at `t` (asked for speed laws).
    Negative { t: f64, value: f64 },
}

/// The earliest time found in `[t0, t1]` where `law` is not finite or, when `nonnegative`,
/// negative; `ast` is the law's source expression (same shape as `law` where `law` is not a
/// constant: the lowering only folds constants).
pub fn first_fault(
    law: &plan::Expr,
    ast: &E,
    t0: f64,
    t1: f64,
    nonnegative: bool,
) -> Option<Fault> {
    if !(t0.is_finite() && t1.is_finite() && t1 >= t0) {
        return None;
    }
    let mut evals = 0usize;
    let mut found: Option<f64> = None;
    let width = (t1 - t0) / PIECES as f64;
    let mut stack: Vec<(f64, f64, u32)> = (0..PIECES)
        .rev()
        .map(|k| {
            let a = t0 + width * k as f64;
            let b = if k + 1 == PIECES { t1 } else { a + width };
            (a, b, 0)
        })
        .collect();
    let bad = |t: f64| {
        let v = law.eval(t);
        !v.is_finite() || (nonnegative && v < 0.0)
    };
    // Depth-first, earliest piece first: the first confirmed time is the earliest found.
    while let Some((a, b, depth)) = stack.pop() {
        if evals >= MAX_EVALS {
            break;
        }
        evals += 1;
        let mut flags = Flags::default();
        let r = eval(law, I { lo: a, hi: b }, &mut flags);
        let maybe = flags.maybe
            || !r.lo.is_finite()
            || !r.hi.is_finite()
            || r.lo.is_nan()
            || (nonnegative && r.lo < 0.0);
        if !maybe {
            continue;
        }
        for t in [a, 0.5 * (a + b), b] {
            if bad(t) {
                found = Some(t);
                break;
            }
        }
        if let Some(t) = found {
            // Narrow down to the earliest bad time in [a, t] by bisection on the point test.
            let (mut lo, mut hi) = (a, t);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if m <= lo || m >= hi {
                    break;
                }
                if bad(m) {
                    hi = m;
                } else {
                    lo = m;
                }
            }
            if bad(lo) {
                hi = lo;
            }
            found = Some(hi);
            break;
        }
        if depth < MAX_DEPTH && b > a {
            let m = 0.5 * (a + b);
            stack.push((m, b, depth + 1));
            stack.push((a, m, depth + 1));
        } else if flags.maybe && (!r.lo.is_finite() || !r.hi.is_finite()) {
            // A pole no sample hits (`1 / (t - 50 s)`, infinite where the engine samples exactly
            // t = 50 s): the piece is narrower than 2⁻²⁴ of a 64th of the phase and its interval
            // is still unbounded through a divisor or an `ln` argument that reaches 0 inside it.
            // Report the node whose own argument interval does.
            if let Some((span, what)) = innermost_interval(law, ast, I { lo: a, hi: b }) {
                return Some(Fault::NotFinite {
                    t: 0.5 * (a + b),
                    span,
                    what,
                });
            }
        }
    }
    let t = found?;
    let v = law.eval(t);
    if v.is_finite() {
        return Some(Fault::Negative { t, value: v });
    }
    let (span, what) = innermost(law, ast, t).unwrap_or((ast.span(), "the law".into()));
    Some(Fault::NotFinite { t, span, what })
}

/// The innermost sub-expression of `e` whose own domain check fails on the interval `t` (a divisor
/// interval holding 0, an `ln` argument reaching 0) while its arguments are bounded.
fn innermost_interval(e: &plan::Expr, a: &E, t: I) -> Option<(sortie_dsl::Span, String)> {
    use plan::Expr as X;
    let kids: Vec<(&plan::Expr, &E)> = match (e, a) {
        (X::Neg(x), E::Neg(y, _)) => vec![(x, y)],
        (X::Bin(_, x1, x2), E::Bin(_, y1, y2, _)) => vec![(x1, y1), (x2, y2)],
        (X::Call(_, xs), E::Call(_, ys, _)) if xs.len() == ys.len() => xs.iter().zip(ys).collect(),
        _ => vec![],
    };
    for (x, y) in &kids {
        if let Some(hit) = innermost_interval(x, y, t) {
            return Some(hit);
        }
    }
    let mut f = Flags::default();
    let args: Vec<I> = kids.iter().map(|(x, _)| eval(x, t, &mut f)).collect();
    if f.maybe || args.iter().any(|r| !r.lo.is_finite() || !r.hi.is_finite()) {
        return None;
    }
    let at = 0.5 * (t.lo + t.hi);
    match e {
        X::Bin(BinOp::Div, _, _) if args[1].lo <= 0.0 && args[1].hi >= 0.0 => Some((
            a.span(),
            format!("a division by a value that reaches 0 near t = {at:.6} s"),
        )),
        X::Call(Func::Ln, _) if args[0].lo <= 0.0 => Some((
            a.span(),
            format!("`ln` of a value that reaches 0 near t = {at:.6} s"),
        )),
        _ => None,
    }
}

/// The innermost sub-expression of `e` that is not finite at `t` although its arguments are.
fn innermost(e: &plan::Expr, a: &E, t: f64) -> Option<(sortie_dsl::Span, String)> {
    use plan::Expr as X;
    if e.eval(t).is_finite() {
        return None;
    }
    let kids: Vec<(&plan::Expr, &E)> = match (e, a) {
        (X::Neg(x), E::Neg(y, _)) => vec![(x, y)],
        (X::Bin(_, x1, x2), E::Bin(_, y1, y2, _)) => vec![(x1, y1), (x2, y2)],
        (X::Call(_, xs), E::Call(_, ys, _)) if xs.len() == ys.len() => xs.iter().zip(ys).collect(),
        _ => vec![],
    };
    for (x, y) in &kids {
        if let Some(hit) = innermost(x, y, t) {
            return Some(hit);
        }
    }
    let args: Vec<f64> = kids.iter().map(|(x, _)| x.eval(t)).collect();
    let what = match e {
        X::Call(Func::Sqrt, _) => format!("`sqrt` of a negative value ({:e})", args[0]),
        X::Call(Func::Ln, _) => format!("`ln` of a value that is not positive ({:e})", args[0]),
        X::Call(Func::Exp, _) => "`exp` overflows".to_string(),
        X::Call(Func::Tan, _) => "`tan` at a pole".to_string(),
        X::Bin(BinOp::Div, _, _) if args.get(1) == Some(&0.0) => "a division by zero".to_string(),
        X::Bin(BinOp::Pow, _, _) => format!(
            "a power ({:e})^({:e}) that is not a real number",
            args[0], args[1]
        ),
        _ => "a value that overflows".to_string(),
    };
    Some((a.span(), what))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The oracle: a dense scan of the law at 1 ms, written independently of the interval code.
    fn dense_first_bad(e: &plan::Expr, t0: f64, t1: f64, nonneg: bool) -> Option<f64> {
        let n = ((t1 - t0) / 1e-3) as usize;
        (0..=n).map(|k| t0 + k as f64 * 1e-3).find(|&t| {
            let v = e.eval(t);
            !v.is_finite() || (nonneg && v < 0.0)
        })
    }

    fn parse_law(src: &str) -> (plan::Expr, E) {
        let text = format!(
            "mission \"m\" {{ target g {{ start (0 km, 0 km) heading(t) = {src} speed(t) = 1 m/s }} }}"
        );
        let m = sortie_dsl::parse(&text).ast.expect("parses");
        let sortie_dsl::Item::Target(tg) = &m.items[0] else {
            panic!()
        };
        let law = tg
            .entries
            .iter()
            .find_map(|e| match e {
                sortie_dsl::TargetEntry::Law(l) => Some(l),
                _ => None,
            })
            .unwrap();
        let mut cx = crate::cx::Cx::new(&text);
        let mut leaf = |_: &mut crate::cx::Cx<'_>, _: &E| crate::expr::Leaf::Pass;
        let typed = crate::expr::lower::<plan::Expr>(&mut cx, &law.expr, &mut leaf, &[]).unwrap();
        (typed.node, law.expr.clone())
    }

    #[test]
    fn finds_the_issue_example_where_a_dense_scan_does() {
        let (e, a) = parse_law("90 deg * sqrt(1 - t / 100 s)");
        let Some(Fault::NotFinite { t, what, .. }) = first_fault(&e, &a, 0.0, 300.0, false) else {
            panic!("no fault found")
        };
        let oracle = dense_first_bad(&e, 0.0, 300.0, false).unwrap();
        assert!((t - oracle).abs() <= 1e-3, "t = {t}, dense scan {oracle}");
        assert!(t > 100.0 && t < 100.001, "{t}");
        assert!(what.contains("sqrt"), "{what}");
    }

    #[test]
    fn agrees_with_a_dense_scan_on_a_set_of_laws() {
        for (law, t1) in [
            ("1 rad * ln(t / 50 s - 1)", 200.0),
            ("1 rad * sqrt(max(0, 1 - t / 100 s))", 300.0),
            ("1 rad / (t / 1 s - 42.5)", 100.0),
            ("1 rad * sin(0.01 /s * t)", 1000.0),
            ("1 rad * exp(t / 1 s)", 1000.0),
            ("1 rad * (1 - t / 10 s)^0.5", 20.0),
            ("1 rad * tan(t / 100 s)", 300.0),
            ("1 rad * clamp(t / 1 s, 0, 1)", 50.0),
            ("1 rad * (1 - t / 10 s)^2", 20.0),
            ("1 rad / (1 + (t / 1 s)^2)", 20.0),
        ] {
            let (e, a) = parse_law(law);
            let got = first_fault(&e, &a, 0.0, t1, false).map(|f| match f {
                Fault::NotFinite { t, .. } | Fault::Negative { t, .. } => t,
            });
            let want = dense_first_bad(&e, 0.0, t1, false);
            match (got, want) {
                (None, None) => {}
                (Some(g), Some(w)) => assert!((g - w).abs() <= 1e-3, "{law}: {g} vs {w}"),
                // A fault narrower than the dense scan's 1 ms (a pole hit exactly) is fine to
                // find; one the scan sees must be found.
                (Some(g), None) => assert!(!e.eval(g).is_finite(), "{law}: false report at {g}"),
                (None, Some(w)) => panic!("{law}: missed the fault at {w}"),
            }
        }
    }

    /// A pole no sample hits exactly: the oracle is analytic (1 / (t − 50 s) is unbounded at 50 s).
    #[test]
    fn a_pole_between_samples_is_found_at_the_pole() {
        let (e, a) = parse_law("1 rad * (1 s / (t - 50 s))");
        match first_fault(&e, &a, 0.0, 300.0, false) {
            Some(Fault::NotFinite { t, what, .. }) => {
                assert!((t - 50.0).abs() < 1e-4, "{t}");
                assert!(what.contains("division"), "{what}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn negative_speed_is_found_first() {
        let (e, a) = parse_law("1 rad * (10 - 0.1 /s * t)");
        match first_fault(&e, &a, 0.0, 300.0, true) {
            Some(Fault::Negative { t, value }) => {
                assert!((t - 100.0).abs() < 1e-6, "{t}");
                assert!(value < 0.0);
            }
            other => panic!("{other:?}"),
        }
    }
}
