//! Evaluating a spec's `rule`s over a flight, in continuous time.
//!
//! The grid a rule is judged on is the union of the sample times of the entities it mentions,
//! plus its window boundaries, plus the *critical times* between samples where a signal can be
//! worse than at both ends: the exact closest approach of every `dist(a, b)` / `dist(a, point)`
//! segment, and the certified PTEM maximum and/or minimum of every `ptem(u)` / `region(u)`
//! segment (branch and bound, [`crate::threat_bound`]), as the formula's polarity needs them
//! (`ptem_needs`). A comparison is evaluated on certified enclosures `[lo, hi]` of its signals
//! (interval arithmetic; exact where no PTEM is read): at a segment's maximum the PTEM's `hi` is
//! the certified upper bound, at its minimum `lo` is the certified lower bound, and the
//! comparison gives the lower end of its robustness at positive polarity, the upper end at
//! negative ([`crate::stl::evaluate_atoms`]). So a rule never "holds" on the strength of samples
//! that missed a peak or a dip between them, whichever way it is phrased.

use crate::codes;
use crate::stl::{self, unit_label};
use crate::threat_bound::ThreatBounds;
use crate::track::{Track, insert_times, merge_times};
use crate::verdict::{Outcome, Verdict, Witness};
use sortie_engine::plan::{BinOp, Formula, Func, Place, Plan, Rule, Signal};
use sortie_engine::trajectory::Flight;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// Absolute tolerance (per m²) of the certified PTEM maximum in `check no_incursion`, relative
/// to `fr`: reported margins are conservative by at most this much.
pub const PTEM_REL_TOL: f64 = 1e-6;

/// The same for `ptem(u)`/`region(u)` in rules, where every segment's interior maximum is
/// needed (not only the worst one), so the search is kept shorter: margins are conservative by
/// at most `1e-4 · fr` (2.5e-6 /km² for the dissertation's fr = 0.025 /km²).
pub const RULE_PTEM_REL_TOL: f64 = 1e-4;

fn walk_signals<'f>(f: &'f Formula, out: &mut Vec<&'f Signal>) {
    match f {
        Formula::Compare { lhs, rhs, .. } => {
            out.push(lhs);
            out.push(rhs);
        }
        Formula::Not(g) | Formula::Always { body: g, .. } | Formula::Eventually { body: g, .. } => {
            walk_signals(g, out)
        }
        Formula::And(a, b)
        | Formula::Or(a, b)
        | Formula::Implies(a, b)
        | Formula::Until { lhs: a, rhs: b, .. } => {
            walk_signals(a, out);
            walk_signals(b, out);
        }
    }
}

fn walk_windows(f: &Formula, out: &mut Vec<f64>) {
    match f {
        Formula::Compare { .. } => {}
        Formula::Not(g) => walk_windows(g, out),
        Formula::Always { body: g, window } | Formula::Eventually { body: g, window } => {
            if let Some(w) = window {
                out.extend([w.start_s, w.end_s]);
            }
            walk_windows(g, out);
        }
        Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) => {
            walk_windows(a, out);
            walk_windows(b, out);
        }
        Formula::Until { lhs, rhs, window } => {
            if let Some(w) = window {
                out.extend([w.start_s, w.end_s]);
            }
            walk_windows(lhs, out);
            walk_windows(rhs, out);
        }
    }
}

/// Entities a signal mentions, in order.
pub(crate) fn signal_entities<'s>(s: &'s Signal, out: &mut Vec<&'s str>) {
    match s {
        Signal::Const(_) | Signal::Time => {}
        Signal::Ptem(u)
        | Signal::Region(u)
        | Signal::Speed(u)
        | Signal::Heading(u)
        | Signal::Exposure(u)
        | Signal::X(u)
        | Signal::Y(u)
        | Signal::Alt(u) => out.push(u),
        Signal::Dist(a, p) => {
            out.push(a);
            if let Place::Entity(b) = p {
                out.push(b);
            }
        }
        Signal::Neg(a) => signal_entities(a, out),
        Signal::Bin(_, a, b) => {
            signal_entities(a, out);
            signal_entities(b, out);
        }
        Signal::Call(_, args) => args.iter().for_each(|a| signal_entities(a, out)),
    }
}

fn uses_ptem(s: &Signal, out: &mut Vec<String>) {
    match s {
        Signal::Ptem(u) | Signal::Region(u) | Signal::Exposure(u) => out.push(u.clone()),
        Signal::Neg(a) => uses_ptem(a, out),
        Signal::Bin(_, a, b) => {
            uses_ptem(a, out);
            uses_ptem(b, out);
        }
        Signal::Call(_, args) => args.iter().for_each(|a| uses_ptem(a, out)),
        _ => {}
    }
}

fn dists(s: &Signal, out: &mut Vec<(String, Place)>) {
    match s {
        Signal::Dist(a, p) => out.push((a.clone(), p.clone())),
        Signal::Neg(a) => dists(a, out),
        Signal::Bin(_, a, b) => {
            dists(a, out);
            dists(b, out);
        }
        Signal::Call(_, args) => args.iter().for_each(|a| dists(a, out)),
        _ => {}
    }
}

/// Everything a rule needs, resolved once.
struct Context<'a> {
    flight: &'a Flight,
    tracks: BTreeMap<String, &'a Track>,
    bounds: ThreatBounds<'a>,
    grid: Vec<f64>,
    /// Certified PTEM enclosures per vehicle ([`PtemBounds`]).
    ptem_bounds: BTreeMap<String, PtemBounds>,
}

/// What the checker knows about one vehicle's PTEM between samples.
#[derive(Debug, Default)]
struct PtemBounds {
    /// At inserted critical times (keyed by time bits): a certified lower bound (at a segment's
    /// minimum) and/or upper bound (at its maximum) of the PTEM over the whole segment.
    at: BTreeMap<u64, (f64, f64)>,
    /// Per base segment `(t0, t1, lower, upper)`: certified bounds over the whole segment, for
    /// atoms that are not monotone in this one PTEM ([`PtemMode::Segment`]).
    segments: Vec<(f64, f64, f64, f64)>,
}

/// How an atom sees a PTEM at a grid time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PtemMode {
    /// The atom is monotone in one vehicle's PTEM: its extremes on a segment are where the PTEM
    /// is extreme, so the point value, widened by the certified bound at the inserted minimum
    /// and maximum of each segment, is enough.
    Extremes,
    /// Anything else (`ptem(a) < ptem(b)`, `abs(ptem(u) − c)`): at every time strictly inside a
    /// segment the PTEM is the whole segment's certified range.
    Segment,
}

/// Direction of a signal in the PTEM values it reads: `+1` increasing, `−1` decreasing, `0`
/// independent, `None` neither (or not known).
fn ptem_direction(s: &Signal) -> Option<i8> {
    let comb = |a: i8, b: i8| match (a, b) {
        (0, d) | (d, 0) => Some(d),
        (a, b) if a == b => Some(a),
        _ => None,
    };
    let sign = |c: f64| {
        if c > 0.0 {
            Some(1)
        } else if c < 0.0 {
            Some(-1)
        } else if c == 0.0 {
            Some(0)
        } else {
            None
        }
    };
    match s {
        Signal::Const(_)
        | Signal::Time
        | Signal::Dist(..)
        | Signal::Speed(_)
        | Signal::Heading(_)
        | Signal::X(_)
        | Signal::Y(_)
        | Signal::Alt(_) => Some(0),
        Signal::Ptem(_) | Signal::Region(_) | Signal::Exposure(_) => Some(1),
        Signal::Neg(a) => ptem_direction(a).map(|d| -d),
        Signal::Bin(op, a, b) => {
            let (da, db) = (ptem_direction(a)?, ptem_direction(b)?);
            match op {
                BinOp::Add => comb(da, db),
                BinOp::Sub => comb(da, -db),
                _ if da == 0 && db == 0 => Some(0),
                BinOp::Mul | BinOp::Div => match (a.as_ref(), b.as_ref()) {
                    (_, Signal::Const(c)) if !(matches!(op, BinOp::Div) && *c == 0.0) => {
                        sign(*c).map(|k| da * k)
                    }
                    (Signal::Const(c), _) if matches!(op, BinOp::Mul) => sign(*c).map(|k| db * k),
                    _ => None,
                },
                BinOp::Pow => None,
            }
        }
        Signal::Call(f, args) => {
            let ds: Vec<i8> = args.iter().map(ptem_direction).collect::<Option<_>>()?;
            if ds.iter().all(|d| *d == 0) {
                return Some(0);
            }
            match f {
                Func::Exp | Func::Ln | Func::Sqrt | Func::Min | Func::Max | Func::Clamp => {
                    ds.into_iter().try_fold(0, comb)
                }
                _ => None,
            }
        }
    }
}

/// How an atom reads PTEMs, and its direction in the one PTEM it reads (`±1`, the sign of
/// ∂ρ/∂ptem) when that is [`PtemMode::Extremes`]. `None`: the atom reads no PTEM.
fn atom_ptem_mode(atom: &Formula) -> Option<(PtemMode, String, i8)> {
    let Formula::Compare { lhs, op, rhs, .. } = atom else {
        return None;
    };
    let mut ps = Vec::new();
    uses_ptem(lhs, &mut ps);
    uses_ptem(rhs, &mut ps);
    ps.sort();
    ps.dedup();
    let first = ps.first()?.clone();
    let op_sign: i8 = if matches!(
        op,
        sortie_engine::plan::CmpOp::Lt | sortie_engine::plan::CmpOp::Le
    ) {
        -1
    } else {
        1
    };
    let dir = match (ptem_direction(lhs), ptem_direction(rhs)) {
        (Some(a), Some(b)) => match (a, -b) {
            (0, d) | (d, 0) => Some(d),
            (a, b) if a == b => Some(a),
            _ => None,
        },
        _ => None,
    };
    match dir {
        Some(d) if d != 0 && ps.len() == 1 => Some((PtemMode::Extremes, first, d * op_sign)),
        _ => Some((PtemMode::Segment, first, 0)),
    }
}

/// Which PTEM extremes each vehicle's segments need: `(maximum, minimum, whole-segment range)`.
/// An atom at positive polarity needs the extreme that makes its robustness least (the minimum
/// for `ptem(u) > c`, the maximum for `ptem(u) < c`), at negative polarity the other; under an
/// operator that takes a maximum over time (`eventually`, `until`, `always` under `not`) it also
/// needs the other one, so the margin is tight and not only safe.
fn ptem_needs(
    f: &Formula,
    pol: stl::Polarity,
    exists: bool,
    out: &mut BTreeMap<String, (bool, bool, bool)>,
) {
    use stl::Polarity::*;
    match f {
        Formula::Compare { .. } => {
            let Some((mode, u, d)) = atom_ptem_mode(f) else {
                return;
            };
            let e = out.entry(u).or_default();
            match mode {
                PtemMode::Segment => *e = (true, true, true),
                PtemMode::Extremes => {
                    let wants_min = (pol == Positive) == (d > 0);
                    e.0 |= !wants_min || exists;
                    e.1 |= wants_min || exists;
                }
            }
            // Every PTEM a `Segment` atom reads needs the whole-segment range.
            if mode == PtemMode::Segment
                && let Formula::Compare { lhs, rhs, .. } = f
            {
                let mut ps = Vec::new();
                uses_ptem(lhs, &mut ps);
                uses_ptem(rhs, &mut ps);
                for p in ps {
                    *out.entry(p).or_default() = (true, true, true);
                }
            }
        }
        Formula::Not(g) => ptem_needs(g, pol.flip(), exists, out),
        Formula::And(a, b) | Formula::Or(a, b) => {
            ptem_needs(a, pol, exists, out);
            ptem_needs(b, pol, exists, out);
        }
        Formula::Implies(a, b) => {
            ptem_needs(a, pol.flip(), exists, out);
            ptem_needs(b, pol, exists, out);
        }
        Formula::Always { body, .. } => ptem_needs(body, pol, exists || pol == Negative, out),
        Formula::Eventually { body, .. } => ptem_needs(body, pol, exists || pol == Positive, out),
        Formula::Until { lhs, rhs, .. } => {
            ptem_needs(lhs, pol, true, out);
            ptem_needs(rhs, pol, true, out);
        }
    }
}

/// Interval arithmetic on `[lo, hi]` enclosures.
fn iv_bin(op: BinOp, a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    if a.0 == a.1 && b.0 == b.1 {
        let v = match op {
            BinOp::Add => a.0 + b.0,
            BinOp::Sub => a.0 - b.0,
            BinOp::Mul => a.0 * b.0,
            BinOp::Div => a.0 / b.0,
            BinOp::Pow => a.0.powf(b.0),
        };
        return (v, v);
    }
    let corners = |f: &dyn Fn(f64, f64) -> f64| {
        let c = [f(a.0, b.0), f(a.0, b.1), f(a.1, b.0), f(a.1, b.1)];
        if c.iter().any(|v| v.is_nan()) {
            return (f64::NEG_INFINITY, f64::INFINITY);
        }
        (
            c.iter().copied().fold(f64::INFINITY, f64::min),
            c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    match op {
        BinOp::Add => (a.0 + b.0, a.1 + b.1),
        BinOp::Sub => (a.0 - b.1, a.1 - b.0),
        BinOp::Mul => corners(&|x, y| x * y),
        BinOp::Div if b.0 > 0.0 || b.1 < 0.0 => corners(&|x, y| x / y),
        // x^y = exp(y ln x) is bilinear in (y, ln x) for x > 0: extremes at the corners.
        BinOp::Pow if a.0 > 0.0 => corners(&|x, y| x.powf(y)),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

fn iv_call(func: Func, a: &[(f64, f64)]) -> (f64, f64) {
    if a.iter().all(|v| v.0 == v.1) {
        let v = |k: usize| a[k].0;
        let x = match func {
            Func::Sin => v(0).sin(),
            Func::Cos => v(0).cos(),
            Func::Tan => v(0).tan(),
            Func::Atan2 => v(0).atan2(v(1)),
            Func::Exp => v(0).exp(),
            Func::Ln => v(0).ln(),
            Func::Sqrt => v(0).sqrt(),
            Func::Abs => v(0).abs(),
            Func::Min => v(0).min(v(1)),
            Func::Max => v(0).max(v(1)),
            Func::Clamp => v(0).max(v(1)).min(v(2)),
        };
        return (x, x);
    }
    match func {
        Func::Exp => (a[0].0.exp(), a[0].1.exp()),
        Func::Ln => (a[0].0.ln(), a[0].1.ln()),
        Func::Sqrt => (a[0].0.sqrt(), a[0].1.sqrt()),
        Func::Abs if a[0].0 >= 0.0 => a[0],
        Func::Abs if a[0].1 <= 0.0 => (-a[0].1, -a[0].0),
        Func::Abs => (0.0, (-a[0].0).max(a[0].1)),
        Func::Min => (a[0].0.min(a[1].0), a[0].1.min(a[1].1)),
        Func::Max => (a[0].0.max(a[1].0), a[0].1.max(a[1].1)),
        Func::Clamp => (
            a[0].0.max(a[1].0).min(a[2].0),
            a[0].1.max(a[1].1).min(a[2].1),
        ),
        Func::Sin | Func::Cos => (-1.0, 1.0),
        Func::Atan2 => (-std::f64::consts::PI, std::f64::consts::PI),
        Func::Tan => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

/// x and y columns on a grid, borrowed when the grid is the track's own.
type Columns<'a> = (Cow<'a, [f64]>, Cow<'a, [f64]>);

fn key(t: f64) -> u64 {
    t.to_bits()
}

impl<'a> Context<'a> {
    fn track(&self, name: &str) -> Result<&'a Track, String> {
        self.tracks
            .get(name)
            .copied()
            .ok_or_else(|| format!("no trajectory for `{name}` in the flight"))
    }

    fn column(
        &self,
        name: &str,
        f: impl Fn(&sortie_engine::trajectory::Sample) -> f64,
    ) -> Result<Vec<f64>, String> {
        let tr = self
            .flight
            .trajectory(name)
            .ok_or_else(|| format!("no trajectory for `{name}` in the flight"))?;
        Ok(tr.samples.iter().map(f).collect())
    }

    fn positions(&self, name: &str, grid: &[f64]) -> Result<Columns<'a>, String> {
        let tk = self.track(name)?;
        Ok((tk.resample_cow(&tk.x, grid), tk.resample_cow(&tk.y, grid)))
    }

    /// Point values of a vehicle's PTEM on the grid (exact, no bounds).
    fn ptem(&self, name: &str, grid: &[f64]) -> Result<Vec<f64>, String> {
        let (x, y) = self.positions(name, grid)?;
        Ok(grid
            .iter()
            .enumerate()
            .map(|(i, &t)| self.bounds.value([x[i], y[i]], t))
            .collect())
    }

    /// Certified enclosures `(lo, hi)` of a vehicle's PTEM on the grid, as `mode` needs them.
    fn ptem_iv(
        &self,
        name: &str,
        grid: &[f64],
        mode: PtemMode,
    ) -> Result<(Vec<f64>, Vec<f64>), String> {
        let v = self.ptem(name, grid)?;
        let (mut lo, mut hi) = (v.clone(), v);
        let Some(b) = self.ptem_bounds.get(name) else {
            return Ok((lo, hi));
        };
        match mode {
            PtemMode::Extremes => {
                for (i, t) in grid.iter().enumerate() {
                    if let Some((l, u)) = b.at.get(&key(*t)) {
                        lo[i] = lo[i].min(*l);
                        hi[i] = hi[i].max(*u);
                    }
                }
            }
            PtemMode::Segment => {
                for (i, &t) in grid.iter().enumerate() {
                    if let Some((l, u)) = b.at.get(&key(t)) {
                        lo[i] = lo[i].min(*l);
                        hi[i] = hi[i].max(*u);
                    }
                    let k = b.segments.partition_point(|s| s.1 <= t);
                    if let Some(&(t0, t1, l, u)) = b.segments.get(k)
                        && t > t0
                        && t < t1
                    {
                        lo[i] = lo[i].min(l);
                        hi[i] = hi[i].max(u);
                    }
                }
            }
        }
        Ok((lo, hi))
    }

    /// Certified enclosures `(lo, hi)` of a signal on the grid: exact (`lo == hi`) unless it
    /// reads a PTEM, then by interval arithmetic over [`Self::ptem_iv`].
    fn signal_iv(
        &self,
        s: &Signal,
        grid: &[f64],
        mode: PtemMode,
    ) -> Result<(Vec<f64>, Vec<f64>), String> {
        if ptem_direction(s) == Some(0) {
            let v = self.signal(s, grid)?;
            return Ok((v.clone(), v));
        }
        let n = grid.len();
        Ok(match s {
            Signal::Ptem(u) => self.ptem_iv(u, grid, mode)?,
            Signal::Region(u) => {
                let (lo, hi) = self.ptem_iv(u, grid, mode)?;
                let c = |f: f64| f64::from(self.bounds.classify(f).index());
                (
                    lo.into_iter().map(c).collect(),
                    hi.into_iter().map(c).collect(),
                )
            }
            Signal::Exposure(u) => {
                let (lo, hi) = self.ptem_iv(u, grid, mode)?;
                (trapezoid(&lo, grid), trapezoid(&hi, grid))
            }
            Signal::Neg(a) => {
                let (lo, hi) = self.signal_iv(a, grid, mode)?;
                (
                    hi.into_iter().map(|v| -v).collect(),
                    lo.into_iter().map(|v| -v).collect(),
                )
            }
            Signal::Bin(op, a, b) => {
                let (a, b) = (
                    self.signal_iv(a, grid, mode)?,
                    self.signal_iv(b, grid, mode)?,
                );
                (0..n)
                    .map(|i| iv_bin(*op, (a.0[i], a.1[i]), (b.0[i], b.1[i])))
                    .unzip()
            }
            Signal::Call(func, args) => {
                let vals: Vec<(Vec<f64>, Vec<f64>)> = args
                    .iter()
                    .map(|a| self.signal_iv(a, grid, mode))
                    .collect::<Result<_, _>>()?;
                if vals.len() != func.arity() {
                    return Err(format!("{func:?} takes {} argument(s)", func.arity()));
                }
                (0..n)
                    .map(|i| {
                        let a: Vec<(f64, f64)> = vals.iter().map(|v| (v.0[i], v.1[i])).collect();
                        iv_call(*func, &a)
                    })
                    .unzip()
            }
            _ => {
                let v = self.signal(s, grid)?;
                (v.clone(), v)
            }
        })
    }

    /// Robustness of a comparison on the grid, bounded the way its polarity needs: a certified
    /// lower bound at positive polarity, an upper bound at negative (exact where no PTEM is read).
    fn atom_rho(
        &self,
        atom: &Formula,
        pol: stl::Polarity,
        grid: &[f64],
    ) -> Result<Vec<f64>, String> {
        let Some((mode, _, _)) = atom_ptem_mode(atom) else {
            let mut sig = |s: &Signal| self.signal(s, grid);
            return stl::evaluate(atom, grid, &mut sig).map(|e| e.rho);
        };
        let Formula::Compare { lhs, op, rhs, unit } = atom else {
            return Err("not a comparison".into());
        };
        let k = stl::unit_scale(*unit);
        let (l, r) = (
            self.signal_iv(lhs, grid, mode)?,
            self.signal_iv(rhs, grid, mode)?,
        );
        let less = matches!(
            op,
            sortie_engine::plan::CmpOp::Lt | sortie_engine::plan::CmpOp::Le
        );
        Ok((0..grid.len())
            .map(|i| match (pol, less) {
                // ρ = r − l (`<`) or l − r (`>`), its lower or upper end.
                (stl::Polarity::Positive, true) => (r.0[i] - l.1[i]) * k,
                (stl::Polarity::Positive, false) => (l.0[i] - r.1[i]) * k,
                (stl::Polarity::Negative, true) => (r.1[i] - l.0[i]) * k,
                (stl::Polarity::Negative, false) => (l.1[i] - r.0[i]) * k,
            })
            .collect())
    }

    fn signal(&self, s: &Signal, grid: &[f64]) -> Result<Vec<f64>, String> {
        let n = grid.len();
        Ok(match s {
            Signal::Const(c) => vec![*c; n],
            Signal::Time => grid.to_vec(),
            Signal::Ptem(u) => self.ptem(u, grid)?,
            Signal::Region(u) => self
                .ptem(u, grid)?
                .into_iter()
                .map(|f| f64::from(self.bounds.classify(f).index()))
                .collect(),
            Signal::Exposure(u) => trapezoid(&self.ptem(u, grid)?, grid),
            Signal::Dist(a, place) => {
                let (ax, ay) = self.positions(a, grid)?;
                match place {
                    Place::Entity(b) => {
                        let (bx, by) = self.positions(b, grid)?;
                        (0..n)
                            .map(|i| crate::geometry::norm(ax[i] - bx[i], ay[i] - by[i]))
                            .collect()
                    }
                    Place::Point(p) => (0..n)
                        .map(|i| crate::geometry::norm(ax[i] - p[0], ay[i] - p[1]))
                        .collect(),
                }
            }
            Signal::Speed(u) => {
                let tk = self.track(u)?;
                tk.resample(&self.column(u, |s| s.speed_mps)?, grid)
            }
            Signal::Heading(u) => {
                let tk = self.track(u)?;
                tk.hold(&self.column(u, |s| s.heading_rad)?, grid)
            }
            Signal::X(u) => self.positions(u, grid)?.0.into_owned(),
            Signal::Y(u) => self.positions(u, grid)?.1.into_owned(),
            Signal::Alt(u) => {
                let tk = self.track(u)?;
                let tr = self
                    .flight
                    .trajectory(u)
                    .ok_or_else(|| format!("no trajectory for `{u}`"))?;
                let z: Option<Vec<f64>> = tr.samples.iter().map(|s| s.z_m).collect();
                let z = z.ok_or_else(|| format!("`{u}` has no altitude (a 2-D mission)"))?;
                tk.resample(&z, grid)
            }
            Signal::Neg(a) => self.signal(a, grid)?.into_iter().map(|v| -v).collect(),
            Signal::Bin(op, a, b) => {
                let (a, b) = (self.signal(a, grid)?, self.signal(b, grid)?);
                a.iter().zip(&b).map(|(a, b)| op.apply(*a, *b)).collect()
            }
            Signal::Call(func, args) => {
                let vals: Vec<Vec<f64>> = args
                    .iter()
                    .map(|a| self.signal(a, grid))
                    .collect::<Result<_, _>>()?;
                if vals.len() != func.arity() {
                    return Err(format!("{func:?} takes {} argument(s)", func.arity()));
                }
                (0..n)
                    .map(|i| {
                        let mut row = [f64::NAN; 3];
                        for (r, v) in row.iter_mut().zip(&vals) {
                            *r = v[i];
                        }
                        func.apply(&row[..vals.len().min(3)])
                    })
                    .collect()
            }
        })
    }
}

/// The running trapezoid integral of `f` over the grid (the `exposure` signal).
fn trapezoid(f: &[f64], grid: &[f64]) -> Vec<f64> {
    let mut acc = 0.0;
    let mut out = Vec::with_capacity(f.len());
    for i in 0..f.len() {
        if i > 0 {
            acc += 0.5 * (f[i] + f[i - 1]) * (grid[i] - grid[i - 1]);
        }
        out.push(acc);
    }
    out
}

/// Check one rule against a flight.
pub fn check_rule(plan: &Plan, flight: &Flight, rule: &Rule) -> Verdict {
    let mut tracks_cache = BTreeMap::new();
    check_rule_with(plan, flight, rule, &mut tracks_cache)
}

pub(crate) fn check_rule_with(
    plan: &Plan,
    flight: &Flight,
    rule: &Rule,
    cache: &mut BTreeMap<String, Track>,
) -> Verdict {
    let err = |m: String| {
        Verdict::error(
            &rule.name,
            "rule",
            codes::RULE_UNEVALUABLE,
            Some(rule.loc),
            m,
        )
    };
    let mut signals = Vec::new();
    walk_signals(&rule.formula, &mut signals);
    let mut names = Vec::new();
    for s in &signals {
        signal_entities(s, &mut names);
    }
    names.sort_unstable();
    names.dedup();
    for n in &names {
        if cache.contains_key(*n) {
            continue;
        }
        match flight.trajectory(n) {
            Some(tr) if !tr.samples.is_empty() => {
                cache.insert(n.to_string(), Track::from_trajectory(tr));
            }
            Some(_) => return err(format!("`{n}` has no samples in the flight")),
            None => {
                return err(format!(
                    "rule `{}` mentions `{n}`, which the flight does not contain",
                    rule.name
                ));
            }
        }
    }
    let cache: &BTreeMap<String, Track> = cache;
    let tracks: BTreeMap<String, &Track> =
        names.iter().map(|n| (n.to_string(), &cache[*n])).collect();
    let base = if tracks.is_empty() {
        match flight.trajectories.first() {
            Some(tr) => tr.samples.iter().map(|s| s.t_s).collect(),
            None => return err("the flight has no trajectories".into()),
        }
    } else {
        let lists: Vec<&[f64]> = tracks.values().map(|t| t.t.as_slice()).collect();
        merge_times(&lists)
    };
    let Some(&t0) = base.first() else {
        return err("the flight has no samples".into());
    };
    let mut extra = Vec::new();
    let mut windows = Vec::new();
    walk_windows(&rule.formula, &mut windows);
    extra.extend(windows.iter().map(|w| t0 + w));

    // Critical times between samples.
    let bounds = ThreatBounds::new(&plan.map);
    let mut ptem_bounds: BTreeMap<String, PtemBounds> = BTreeMap::new();
    let mut ds = Vec::new();
    for s in &signals {
        dists(s, &mut ds);
    }
    ds.sort_by(|a, b| a.0.cmp(&b.0));
    ds.dedup();
    let on_base = |name: &str| {
        let tk = tracks[name];
        (tk.resample_cow(&tk.x, &base), tk.resample_cow(&tk.y, &base))
    };
    for (a, place) in &ds {
        let (ax, ay) = on_base(a);
        let (bx, by): (Cow<'_, [f64]>, Cow<'_, [f64]>) = match place {
            Place::Entity(b) => on_base(b),
            Place::Point(p) => (
                Cow::Owned(vec![p[0]; base.len()]),
                Cow::Owned(vec![p[1]; base.len()]),
            ),
        };
        for k in 0..base.len().saturating_sub(1) {
            let r0 = [ax[k] - bx[k], ay[k] - by[k]];
            let r1 = [ax[k + 1] - bx[k + 1], ay[k + 1] - by[k + 1]];
            let (s, _) = crate::geometry::closest_approach(r0, r1);
            if s > 0.0 && s < 1.0 {
                extra.push(base[k] + s * (base[k + 1] - base[k]));
            }
        }
    }
    if !bounds.is_empty() {
        let tol = plan.map.fr_per_m2.abs().max(f64::MIN_POSITIVE) * RULE_PTEM_REL_TOL;
        let mut needs = BTreeMap::new();
        ptem_needs(&rule.formula, stl::Polarity::Positive, false, &mut needs);
        for (u, (want_max, want_min, whole)) in &needs {
            let Some(tu) = tracks.get(u.as_str()) else {
                continue;
            };
            let pb = ptem_bounds.entry(u.clone()).or_default();
            let mut widen = |t: f64, lo: f64, hi: f64| {
                let e = pb.at.entry(key(t)).or_insert((lo, hi));
                *e = (e.0.min(lo), e.1.max(hi));
            };
            let mut segments = Vec::new();
            for k in 0..base.len().saturating_sub(1) {
                let (s0, s1) = (base[k], base[k + 1]);
                let (p0, p1) = (tu.position(s0), tu.position(s1));
                let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::INFINITY);
                if *want_max {
                    let m = bounds.max_on_segment(p0, p1, s0, s1, tol, 200);
                    upper = m.upper;
                    if m.t_s > s0 && m.t_s < s1 {
                        extra.push(m.t_s);
                        widen(m.t_s, f64::INFINITY, m.upper);
                    } else if m.upper > m.value + tol {
                        // The search budget ran out before the bound met the best value (at an
                        // end): that end carries the certified bound, so "holds" stays honest.
                        widen(m.t_s, f64::INFINITY, m.upper);
                    }
                }
                if *want_min {
                    let m = bounds.min_on_segment(p0, p1, s0, s1, tol, 200);
                    lower = m.lower;
                    if m.t_s > s0 && m.t_s < s1 {
                        extra.push(m.t_s);
                        widen(m.t_s, m.lower, f64::NEG_INFINITY);
                    } else if m.lower < m.value - tol {
                        widen(m.t_s, m.lower, f64::NEG_INFINITY);
                    }
                }
                if *whole {
                    // Every segment gets an interior time carrying its whole certified range.
                    extra.push(0.5 * (s0 + s1));
                    segments.push((s0, s1, lower, upper));
                }
            }
            pb.segments = segments;
        }
    }
    let grid = insert_times(base, extra);
    let ctx = Context {
        flight,
        tracks,
        bounds,
        grid,
        ptem_bounds,
    };
    let mut eval_atom = |atom: &Formula, pol: stl::Polarity| ctx.atom_rho(atom, pol, &ctx.grid);
    let ev = match stl::evaluate_atoms(&rule.formula, &ctx.grid, &mut eval_atom) {
        Ok(ev) => ev,
        Err(m) => return err(m),
    };
    verdict_from(rule, &ctx, &ev)
}

fn verdict_from(rule: &Rule, ctx: &Context<'_>, ev: &stl::Evaluated) -> Verdict {
    let times = &ctx.grid;
    let rho = ev.rho[0];
    let (atom, ci) = stl::critical(&rule.formula, ev, 0);
    let mut v = Verdict::new(&rule.name, "rule", codes::RULE_VIOLATED, Some(rule.loc));
    if let Formula::Compare { unit, .. } = atom {
        v.unit = unit_label(*unit).to_string();
    }
    v.outcome = if rho > 0.0 || (rho == 0.0 && stl::zero_holds(atom)) {
        Outcome::Pass
    } else {
        Outcome::Fail
    };
    v.margin = rho.is_finite().then_some(rho);
    v.worst_s = Some(times[ci]);
    let witness_at = |atom: &Formula, i: usize| {
        let mut w = Witness {
            t_s: Some(times[i]),
            ..Witness::default()
        };
        if let Formula::Compare { lhs, rhs, .. } = atom {
            let mut ents = Vec::new();
            signal_entities(lhs, &mut ents);
            signal_entities(rhs, &mut ents);
            let mut seen = Vec::new();
            for e in ents {
                if !seen.contains(&e) {
                    seen.push(e);
                }
            }
            w.vehicles = seen.iter().map(|s| s.to_string()).collect();
            if let Some(first) = seen.first().and_then(|e| ctx.tracks.get(*e).copied()) {
                let p = first.position(times[i]);
                w.position_m = Some(p);
                let mut ps = Vec::new();
                uses_ptem(lhs, &mut ps);
                uses_ptem(rhs, &mut ps);
                if let Some(u) = ps.first().and_then(|u| ctx.tracks.get(u).copied()) {
                    w.threat = ctx
                        .bounds
                        .dominant_term(u.position(times[i]), times[i])
                        .map(|(n, _)| n.to_string());
                }
            }
        }
        w
    };
    if v.outcome == Outcome::Fail {
        if let Some((fatom, fi)) = stl::first_violation(&rule.formula, ev, times) {
            let tf = refine_crossing(ctx, fatom, times, fi);
            v.first_violation_s = Some(tf);
            let mut w = witness_at(fatom, fi);
            if let Some(first) = w.vehicles.first().and_then(|e| ctx.tracks.get(e).copied()) {
                w.position_m = Some(first.position(tf));
            }
            w.t_s = Some(tf);
            v.witness = Some(w);
        }
        v.witness = Some(witness_at(atom, ci))
            .filter(|_| v.witness.is_none())
            .or(v.witness.take());
        v.message = format!(
            "rule `{}` is violated: margin {} {} at t = {} s",
            rule.name,
            crate::render::fmt_num(rho),
            v.unit,
            crate::render::fmt_num(times[ci])
        );
    } else {
        v.witness = Some(witness_at(atom, ci));
        v.message = if rho.is_finite() {
            format!(
                "rule `{}` holds with margin {} {}",
                rule.name,
                crate::render::fmt_num(rho),
                v.unit
            )
        } else {
            format!(
                "rule `{}` holds vacuously (its window lies outside the flight)",
                rule.name
            )
        };
    }
    v
}

/// Robustness of one comparison atom at a single time (no history: not for `exposure`).
fn atom_at(ctx: &Context<'_>, atom: &Formula, t: f64) -> Option<f64> {
    let Formula::Compare { lhs, op, rhs, unit } = atom else {
        return None;
    };
    let mut p = Vec::new();
    uses_ptem(lhs, &mut p);
    uses_ptem(rhs, &mut p);
    if contains_exposure(lhs) || contains_exposure(rhs) {
        return None;
    }
    let grid = [t];
    let (l, r) = (
        ctx.signal(lhs, &grid).ok()?[0],
        ctx.signal(rhs, &grid).ok()?[0],
    );
    let k = stl::unit_scale(*unit);
    Some(match op {
        sortie_engine::plan::CmpOp::Lt | sortie_engine::plan::CmpOp::Le => (r - l) * k,
        _ => (l - r) * k,
    })
}

fn contains_exposure(s: &Signal) -> bool {
    match s {
        Signal::Exposure(_) => true,
        Signal::Neg(a) => contains_exposure(a),
        Signal::Bin(_, a, b) => contains_exposure(a) || contains_exposure(b),
        Signal::Call(_, args) => args.iter().any(contains_exposure),
        _ => false,
    }
}

/// The first violation lies between the previous grid time (atom still holding) and this one:
/// bisect the atom there so the reported time is the crossing, not the next sample.
fn refine_crossing(ctx: &Context<'_>, atom: &Formula, times: &[f64], i: usize) -> f64 {
    if i == 0 {
        return times[0];
    }
    let (mut lo, mut hi) = (times[i - 1], times[i]);
    match (atom_at(ctx, atom, lo), atom_at(ctx, atom, hi)) {
        (Some(a), Some(b)) if a >= 0.0 && b < 0.0 => {}
        _ => return times[i],
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        match atom_at(ctx, atom, mid) {
            Some(r) if r < 0.0 => hi = mid,
            Some(_) => lo = mid,
            None => break,
        }
    }
    hi
}
