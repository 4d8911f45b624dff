//! Discrete-time quantitative semantics of Sortie's temporal rules (Signal Temporal Logic) at
//! the instants of a time grid — the semantics RTAMT's discrete-time monitors use. The checker
//! judges rules in continuous time ([`crate::dense`], [`crate::rules`]); this module is kept as
//! the cross-check at the sample instants and for the unit helpers below.
//! Past-time operators take their windows backwards: `historically [a, b] φ` at `t` is the min
//! over grid times in `[t − b, t − a]`, `once` the max, `φ since [a, b] ψ` the max over
//! `t' ∈ [t − b, t − a]` of `min(ρ(ψ)(t'), min over [t', t] of ρ(φ))`.
//!
//! * Atom `l < r` / `l <= r`: robustness `r − l`; `l > r` / `l >= r`: `l − r`, converted to the
//!   report unit of the comparison (densities per km², everything else SI).
//! * `not φ`: `−ρ(φ)`; `φ and ψ`: `min`; `φ or ψ`: `max`; `φ implies ψ`: `max(−ρ(φ), ρ(ψ))`.
//! * `always [a, b] φ` at `t`: `min` of `ρ(φ)` over grid times in `[t + a, t + b]`;
//!   `eventually`: `max`; an absent window runs to the end of the flight. A window that reaches
//!   past the last sample covers only the recorded part; an empty window gives `+∞` (always) or
//!   `−∞` (eventually).
//! * `φ until [a, b] ψ` at `t`: `max` over `t' ∈ [t + a, t + b]` of
//!   `min(ρ(ψ)(t'), min over t'' ∈ [t, t'] of ρ(φ)(t''))`.
//!
//! A rule is evaluated at the first grid time (mission start). Windowed `always`/`eventually` use
//! [`crate::window::sliding_extremum`] (linear time); `until` is O(n·w) with w the window length
//! in samples.
//!
//! Units: `and`/`or` take min/max of margins that may be in different units (as STL does); the
//! reported unit is the one of the atom that decided the result.

use crate::window::{Extremum, NONE, sliding_extremum, suffix_extremum};
use sortie_engine::plan::{CmpOp, Formula, Signal, Unit};

/// Robustness of every sub-formula at every grid time, kept for explaining the result.
#[derive(Debug, Clone)]
pub struct Evaluated {
    pub rho: Vec<f64>,
    /// For temporal operators: the index in the window that attained the value, [`NONE`] when
    /// the window is empty.
    pub arg: Vec<usize>,
    pub children: Vec<Evaluated>,
}

/// Scale that turns an SI margin into the report unit.
pub fn unit_scale(unit: Unit) -> f64 {
    match unit {
        Unit::PerSquareMetre | Unit::PerSquareMetreSecond => 1e6,
        _ => 1.0,
    }
}

/// Report spelling of a unit.
pub fn unit_label(unit: Unit) -> &'static str {
    match unit {
        Unit::Dimensionless => "1",
        Unit::Metre => "m",
        Unit::Second => "s",
        Unit::MetrePerSecond => "m/s",
        Unit::Radian => "rad",
        Unit::PerSquareMetre => "/km^2",
        Unit::PerSquareMetreSecond => "/km^2*s",
    }
}

/// Whether a sub-formula's robustness counts for (`Positive`) or against (`Negative`) the
/// robustness of the whole rule: `not` and the left side of `implies` flip it. A caller that can
/// only bound an atom (not evaluate it exactly) must give its *lower* bound at positive polarity
/// and its *upper* bound at negative polarity; the rule's robustness is then a lower bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Polarity {
    Positive,
    Negative,
}

impl Polarity {
    pub fn flip(self) -> Self {
        match self {
            Polarity::Positive => Polarity::Negative,
            Polarity::Negative => Polarity::Positive,
        }
    }
}

/// Evaluate `formula` at every time of `times`. `signal` returns a signal's values on the grid
/// (SI), or a message why it cannot (unknown entity, missing data).
pub fn evaluate(
    formula: &Formula,
    times: &[f64],
    signal: &mut dyn FnMut(&Signal) -> Result<Vec<f64>, String>,
) -> Result<Evaluated, String> {
    evaluate_atoms(formula, times, &mut |atom, _| {
        atom_robustness(atom, &mut *signal)
    })
}

/// Robustness of one comparison on the grid from its signals' values.
fn atom_robustness(
    atom: &Formula,
    signal: &mut dyn FnMut(&Signal) -> Result<Vec<f64>, String>,
) -> Result<Vec<f64>, String> {
    let Formula::Compare { lhs, op, rhs, unit } = atom else {
        return Err("not a comparison".into());
    };
    let k = unit_scale(*unit);
    // `sign · (l − r)`: `r − l` for `<`, `<=`; `l − r` for `>`, `>=`.
    let sign = if matches!(op, CmpOp::Lt | CmpOp::Le) {
        -k
    } else {
        k
    };
    Ok(match (lhs, rhs) {
        (_, Signal::Const(c)) => signal(lhs)?.into_iter().map(|l| (l - c) * sign).collect(),
        (Signal::Const(c), _) => signal(rhs)?.into_iter().map(|r| (c - r) * sign).collect(),
        _ => {
            let (l, r) = (signal(lhs)?, signal(rhs)?);
            l.iter().zip(&r).map(|(l, r)| (l - r) * sign).collect()
        }
    })
}

/// Robustness of one comparison on the grid, given its [`Polarity`] (see [`evaluate_atoms`]).
pub type AtomFn<'a> = dyn FnMut(&Formula, Polarity) -> Result<Vec<f64>, String> + 'a;

/// [`evaluate`] with the atoms' robustness supplied by the caller, who is told each atom's
/// [`Polarity`] (so it can return the bound that keeps the result conservative).
pub fn evaluate_atoms(
    formula: &Formula,
    times: &[f64],
    atom: &mut AtomFn<'_>,
) -> Result<Evaluated, String> {
    evaluate_at(formula, times, Polarity::Positive, atom)
}

fn evaluate_at(
    formula: &Formula,
    times: &[f64],
    pol: Polarity,
    atom: &mut AtomFn<'_>,
) -> Result<Evaluated, String> {
    let leaf = |rho: Vec<f64>, children: Vec<Evaluated>| Evaluated {
        arg: Vec::new(),
        rho,
        children,
    };
    Ok(match formula {
        Formula::Compare { .. } => leaf(atom(formula, pol)?, Vec::new()),
        Formula::Not(g) => {
            let c = evaluate_at(g, times, pol.flip(), atom)?;
            leaf(c.rho.iter().map(|v| -v).collect(), vec![c])
        }
        Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) => {
            let pa = if matches!(formula, Formula::Implies(..)) {
                pol.flip()
            } else {
                pol
            };
            let ca = evaluate_at(a, times, pa, atom)?;
            let cb = evaluate_at(b, times, pol, atom)?;
            let rho = match formula {
                Formula::And(..) => ca.rho.iter().zip(&cb.rho).map(|(x, y)| x.min(*y)).collect(),
                Formula::Or(..) => ca.rho.iter().zip(&cb.rho).map(|(x, y)| x.max(*y)).collect(),
                _ => ca
                    .rho
                    .iter()
                    .zip(&cb.rho)
                    .map(|(x, y)| (-x).max(*y))
                    .collect(),
            };
            leaf(rho, vec![ca, cb])
        }
        Formula::Always { window, body } | Formula::Eventually { window, body } => {
            let c = evaluate_at(body, times, pol, atom)?;
            let which = if matches!(formula, Formula::Always { .. }) {
                Extremum::Min
            } else {
                Extremum::Max
            };
            let (rho, arg) = match window {
                Some(w) => sliding_extremum(times, &c.rho, w.start_s, w.end_s, which),
                None => suffix_extremum(&c.rho, which),
            };
            Evaluated {
                rho,
                arg,
                children: vec![c],
            }
        }
        Formula::Until { window, lhs, rhs } => {
            let ca = evaluate_at(lhs, times, pol, atom)?;
            let cb = evaluate_at(rhs, times, pol, atom)?;
            let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            let (rho, arg) = until(times, &ca.rho, &cb.rho, a, b);
            Evaluated {
                rho,
                arg,
                children: vec![ca, cb],
            }
        }
        Formula::Historically { window, body } | Formula::Once { window, body } => {
            let c = evaluate_at(body, times, pol, atom)?;
            let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            let min = matches!(formula, Formula::Historically { .. });
            let n = times.len();
            let (mut rho, mut arg) = (Vec::with_capacity(n), Vec::with_capacity(n));
            for i in 0..n {
                let mut best = if min {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                };
                let mut bj = NONE;
                for j in (0..=i).rev() {
                    if times[j] < times[i] - b {
                        break;
                    }
                    if times[j] > times[i] - a {
                        continue;
                    }
                    let v = c.rho[j];
                    if bj == NONE || (min && v < best) || (!min && v > best) {
                        best = v;
                        bj = j;
                    }
                }
                rho.push(best);
                arg.push(bj);
            }
            Evaluated {
                rho,
                arg,
                children: vec![c],
            }
        }
        Formula::Since { window, lhs, rhs } => {
            let ca = evaluate_at(lhs, times, pol, atom)?;
            let cb = evaluate_at(rhs, times, pol, atom)?;
            let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            let n = times.len();
            let (mut rho, mut arg) = (Vec::with_capacity(n), Vec::with_capacity(n));
            for i in 0..n {
                let mut best = f64::NEG_INFINITY;
                let mut bj = NONE;
                let mut phi_min = f64::INFINITY;
                for j in (0..=i).rev() {
                    if times[j] < times[i] - b {
                        break;
                    }
                    phi_min = phi_min.min(ca.rho[j]);
                    if times[j] <= times[i] - a {
                        let v = cb.rho[j].min(phi_min);
                        if v > best {
                            best = v;
                            bj = j;
                        }
                    }
                }
                rho.push(best);
                arg.push(bj);
            }
            Evaluated {
                rho,
                arg,
                children: vec![ca, cb],
            }
        }
    })
}

/// `φ U[a,b] ψ` on a grid, O(n·w).
fn until(times: &[f64], phi: &[f64], psi: &[f64], a: f64, b: f64) -> (Vec<f64>, Vec<usize>) {
    let n = times.len();
    let mut rho = Vec::with_capacity(n);
    let mut arg = Vec::with_capacity(n);
    for i in 0..n {
        let mut best = f64::NEG_INFINITY;
        let mut best_j = NONE;
        let mut phi_min = f64::INFINITY;
        for j in i..n {
            if times[j] > times[i] + b {
                break;
            }
            phi_min = phi_min.min(phi[j]);
            if times[j] >= times[i] + a {
                let v = psi[j].min(phi_min);
                if v > best {
                    best = v;
                    best_j = j;
                }
            }
        }
        rho.push(best);
        arg.push(best_j);
    }
    (rho, arg)
}

/// The atom (comparison) and grid index that decided the robustness of `formula` at index `i`.
pub fn critical<'f>(formula: &'f Formula, ev: &Evaluated, i: usize) -> (&'f Formula, usize) {
    match formula {
        Formula::Compare { .. } => (formula, i),
        Formula::Not(g) => critical(g, &ev.children[0], i),
        Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) => {
            let (ra, rb) = (ev.children[0].rho[i], ev.children[1].rho[i]);
            let take_a = match formula {
                Formula::And(..) => ra <= rb,
                Formula::Or(..) => ra >= rb,
                _ => -ra >= rb,
            };
            if take_a {
                critical(a, &ev.children[0], i)
            } else {
                critical(b, &ev.children[1], i)
            }
        }
        Formula::Always { body, .. }
        | Formula::Eventually { body, .. }
        | Formula::Historically { body, .. }
        | Formula::Once { body, .. } => match ev.arg[i] {
            NONE => (formula, i),
            j => critical(body, &ev.children[0], j),
        },
        Formula::Since { lhs, rhs, .. } | Formula::Until { lhs, rhs, .. } => match ev.arg[i] {
            NONE => (formula, i),
            j => {
                let (phi, psi) = (&ev.children[0], &ev.children[1]);
                // φ's least value between the two instants (`since` looks back from i).
                let (lo, hi) = if matches!(formula, Formula::Since { .. }) {
                    (j, i)
                } else {
                    (i, j)
                };
                let (k, phi_min) =
                    (lo..=hi)
                        .map(|k| (k, phi.rho[k]))
                        .fold(
                            (lo, f64::INFINITY),
                            |acc, x| if x.1 < acc.1 { x } else { acc },
                        );
                if psi.rho[j] <= phi_min {
                    critical(rhs, psi, j)
                } else {
                    critical(lhs, phi, k)
                }
            }
        },
    }
}

/// The first grid index at which a top-level `always` rule is violated (its body negative), and
/// the atom there; for other rules, the critical index when the rule fails.
pub fn first_violation<'f>(
    formula: &'f Formula,
    ev: &Evaluated,
    times: &[f64],
) -> Option<(&'f Formula, usize)> {
    if ev.rho.first().is_none_or(|r| *r >= 0.0) {
        return None;
    }
    if let Formula::Always { window, body } = formula {
        let (lo, hi) = window.map_or((f64::NEG_INFINITY, f64::INFINITY), |w| {
            (times[0] + w.start_s, times[0] + w.end_s)
        });
        let body_ev = &ev.children[0];
        if let Some(j) =
            (0..times.len()).find(|&j| times[j] >= lo && times[j] <= hi && body_ev.rho[j] < 0.0)
        {
            return Some(critical(body, body_ev, j));
        }
    }
    Some(critical(formula, ev, 0))
}

/// Whether a margin of exactly zero at this atom still holds (`<=`, `>=`).
pub fn zero_holds(atom: &Formula) -> bool {
    matches!(
        atom,
        Formula::Compare {
            op: CmpOp::Le | CmpOp::Ge,
            ..
        }
    )
}

/// Boolean semantics, for testing the quantitative one: `true` when the formula holds at index
/// `i`, over pre-evaluated atom values (`atoms[k][j]` = lhs − rhs of the k-th atom in pre-order).
pub fn boolean(formula: &Formula, times: &[f64], atoms: &[Vec<(f64, f64)>], i: usize) -> bool {
    let mut k = 0;
    boolean_at(formula, times, atoms, &mut k, i)
}

fn boolean_at(
    f: &Formula,
    times: &[f64],
    atoms: &[Vec<(f64, f64)>],
    k: &mut usize,
    i: usize,
) -> bool {
    // Each call consumes the atoms of `f` exactly once (so the counter stays in pre-order).
    let start = *k;
    let n_atoms = count_atoms(f);
    *k += n_atoms;
    let eval = |g: &Formula, off: usize, j: usize| {
        let mut kk = off;
        boolean_at(g, times, atoms, &mut kk, j)
    };
    match f {
        Formula::Compare { op, .. } => {
            let (l, r) = atoms[start][i];
            match op {
                CmpOp::Lt => l < r,
                CmpOp::Le => l <= r,
                CmpOp::Gt => l > r,
                CmpOp::Ge => l >= r,
            }
        }
        Formula::Not(g) => !eval(g, start, i),
        Formula::And(a, b) => eval(a, start, i) && eval(b, start + count_atoms(a), i),
        Formula::Or(a, b) => eval(a, start, i) || eval(b, start + count_atoms(a), i),
        Formula::Implies(a, b) => !eval(a, start, i) || eval(b, start + count_atoms(a), i),
        Formula::Always { window, body } | Formula::Eventually { window, body } => {
            let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            let mut js =
                (0..times.len()).filter(|&j| times[j] >= times[i] + a && times[j] <= times[i] + b);
            if matches!(f, Formula::Always { .. }) {
                js.all(|j| eval(body, start, j))
            } else {
                js.any(|j| eval(body, start, j))
            }
        }
        Formula::Until { window, lhs, rhs } => {
            let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            let off_b = start + count_atoms(lhs);
            (i..times.len())
                .filter(|&j| times[j] >= times[i] + a && times[j] <= times[i] + b)
                .any(|j| eval(rhs, off_b, j) && (i..=j).all(|m| eval(lhs, start, m)))
        }
        Formula::Historically { window, body } | Formula::Once { window, body } => {
            let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            let mut js = (0..=i).filter(|&j| times[j] >= times[i] - b && times[j] <= times[i] - a);
            if matches!(f, Formula::Historically { .. }) {
                js.all(|j| eval(body, start, j))
            } else {
                js.any(|j| eval(body, start, j))
            }
        }
        Formula::Since { window, lhs, rhs } => {
            let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            let off_b = start + count_atoms(lhs);
            (0..=i)
                .filter(|&j| times[j] >= times[i] - b && times[j] <= times[i] - a)
                .any(|j| eval(rhs, off_b, j) && (j..=i).all(|m| eval(lhs, start, m)))
        }
    }
}

/// Number of comparison atoms in a formula.
pub fn count_atoms(f: &Formula) -> usize {
    match f {
        Formula::Compare { .. } => 1,
        Formula::Not(g)
        | Formula::Always { body: g, .. }
        | Formula::Eventually { body: g, .. }
        | Formula::Historically { body: g, .. }
        | Formula::Once { body: g, .. } => count_atoms(g),
        Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) => {
            count_atoms(a) + count_atoms(b)
        }
        Formula::Until { lhs, rhs, .. } | Formula::Since { lhs, rhs, .. } => {
            count_atoms(lhs) + count_atoms(rhs)
        }
    }
}
