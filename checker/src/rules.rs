//! Evaluating a spec's `rule`s over a flight, in continuous time.
//!
//! The grid a rule is judged on is the union of the sample times of the entities it mentions,
//! plus its window boundaries, plus the *critical times* between samples where a signal can be
//! worse than at both ends: the exact closest approach of every `dist(a, b)` / `dist(a, point)`
//! segment, and the certified PTEM maximum of every `ptem(u)` / `region(u)` segment (branch and
//! bound, [`crate::threat_bound`]). At those PTEM points the signal takes the certified *upper
//! bound*, so a rule never "holds" on the strength of a sample that missed a peak.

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
        Formula::Not(g) | Formula::Always { body: g, .. } | Formula::Eventually { body: g, .. } => walk_signals(g, out),
        Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) | Formula::Until { lhs: a, rhs: b, .. } => {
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
        Signal::Ptem(u) | Signal::Region(u) | Signal::Speed(u) | Signal::Heading(u) | Signal::Exposure(u) | Signal::X(u) | Signal::Y(u) | Signal::Alt(u) => out.push(u),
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
    /// Certified PTEM upper bounds at inserted critical times, per vehicle, keyed by time bits.
    ptem_peaks: BTreeMap<String, BTreeMap<u64, f64>>,
}

/// x and y columns on a grid, borrowed when the grid is the track's own.
type Columns<'a> = (Cow<'a, [f64]>, Cow<'a, [f64]>);

fn key(t: f64) -> u64 {
    t.to_bits()
}

impl<'a> Context<'a> {
    fn track(&self, name: &str) -> Result<&'a Track, String> {
        self.tracks.get(name).copied().ok_or_else(|| format!("no trajectory for `{name}` in the flight"))
    }

    fn column(&self, name: &str, f: impl Fn(&sortie_engine::trajectory::Sample) -> f64) -> Result<Vec<f64>, String> {
        let tr = self.flight.trajectory(name).ok_or_else(|| format!("no trajectory for `{name}` in the flight"))?;
        Ok(tr.samples.iter().map(f).collect())
    }

    fn positions(&self, name: &str, grid: &[f64]) -> Result<Columns<'a>, String> {
        let tk = self.track(name)?;
        Ok((tk.resample_cow(&tk.x, grid), tk.resample_cow(&tk.y, grid)))
    }

    fn ptem(&self, name: &str, grid: &[f64]) -> Result<Vec<f64>, String> {
        let (x, y) = self.positions(name, grid)?;
        let peaks = self.ptem_peaks.get(name);
        Ok(grid
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let v = self.bounds.value([x[i], y[i]], t);
                match peaks.and_then(|p| p.get(&key(t))) {
                    Some(ub) => v.max(*ub),
                    None => v,
                }
            })
            .collect())
    }

    fn signal(&self, s: &Signal, grid: &[f64]) -> Result<Vec<f64>, String> {
        let n = grid.len();
        Ok(match s {
            Signal::Const(c) => vec![*c; n],
            Signal::Time => grid.to_vec(),
            Signal::Ptem(u) => self.ptem(u, grid)?,
            Signal::Region(u) => {
                self.ptem(u, grid)?.into_iter().map(|f| f64::from(self.bounds.classify(f).index())).collect()
            }
            Signal::Exposure(u) => {
                let f = self.ptem(u, grid)?;
                let mut acc = 0.0;
                let mut out = Vec::with_capacity(n);
                for i in 0..n {
                    if i > 0 {
                        acc += 0.5 * (f[i] + f[i - 1]) * (grid[i] - grid[i - 1]);
                    }
                    out.push(acc);
                }
                out
            }
            Signal::Dist(a, place) => {
                let (ax, ay) = self.positions(a, grid)?;
                match place {
                    Place::Entity(b) => {
                        let (bx, by) = self.positions(b, grid)?;
                        (0..n).map(|i| crate::geometry::norm(ax[i] - bx[i], ay[i] - by[i])).collect()
                    }
                    Place::Point(p) => (0..n).map(|i| crate::geometry::norm(ax[i] - p[0], ay[i] - p[1])).collect(),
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
                let tr = self.flight.trajectory(u).ok_or_else(|| format!("no trajectory for `{u}`"))?;
                let z: Option<Vec<f64>> = tr.samples.iter().map(|s| s.z_m).collect();
                let z = z.ok_or_else(|| format!("`{u}` has no altitude (a 2-D mission)"))?;
                tk.resample(&z, grid)
            }
            Signal::Neg(a) => self.signal(a, grid)?.into_iter().map(|v| -v).collect(),
            Signal::Bin(op, a, b) => {
                let (a, b) = (self.signal(a, grid)?, self.signal(b, grid)?);
                a.iter()
                    .zip(&b)
                    .map(|(a, b)| match op {
                        BinOp::Add => a + b,
                        BinOp::Sub => a - b,
                        BinOp::Mul => a * b,
                        BinOp::Div => a / b,
                        BinOp::Pow => a.powf(*b),
                    })
                    .collect()
            }
            Signal::Call(func, args) => {
                let vals: Vec<Vec<f64>> = args.iter().map(|a| self.signal(a, grid)).collect::<Result<_, _>>()?;
                if vals.len() != func.arity() {
                    return Err(format!("{func:?} takes {} argument(s)", func.arity()));
                }
                (0..n)
                    .map(|i| {
                        let v = |k: usize| vals[k][i];
                        match func {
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
                        }
                    })
                    .collect()
            }
        })
    }
}

/// Check one rule against a flight.
pub fn check_rule(plan: &Plan, flight: &Flight, rule: &Rule) -> Verdict {
    let mut tracks_cache = BTreeMap::new();
    check_rule_with(plan, flight, rule, &mut tracks_cache)
}

pub(crate) fn check_rule_with(plan: &Plan, flight: &Flight, rule: &Rule, cache: &mut BTreeMap<String, Track>) -> Verdict {
    let err = |m: String| Verdict::error(&rule.name, "rule", codes::RULE_UNEVALUABLE, Some(rule.loc), m);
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
            None => return err(format!("rule `{}` mentions `{n}`, which the flight does not contain", rule.name)),
        }
    }
    let cache: &BTreeMap<String, Track> = cache;
    let tracks: BTreeMap<String, &Track> = names.iter().map(|n| (n.to_string(), &cache[*n])).collect();
    let base = if tracks.is_empty() {
        match flight.trajectories.first() {
            Some(tr) => tr.samples.iter().map(|s| s.t_s).collect(),
            None => return err("the flight has no trajectories".into()),
        }
    } else {
        let lists: Vec<&[f64]> = tracks.values().map(|t| t.t.as_slice()).collect();
        merge_times(&lists)
    };
    let Some(&t0) = base.first() else { return err("the flight has no samples".into()) };
    let mut extra = Vec::new();
    let mut windows = Vec::new();
    walk_windows(&rule.formula, &mut windows);
    extra.extend(windows.iter().map(|w| t0 + w));

    // Critical times between samples.
    let bounds = ThreatBounds::new(&plan.map);
    let mut ptem_peaks: BTreeMap<String, BTreeMap<u64, f64>> = BTreeMap::new();
    let mut ds = Vec::new();
    let mut ps = Vec::new();
    for s in &signals {
        dists(s, &mut ds);
        uses_ptem(s, &mut ps);
    }
    ds.sort_by(|a, b| a.0.cmp(&b.0));
    ds.dedup();
    ps.sort();
    ps.dedup();
    let on_base = |name: &str| {
        let tk = tracks[name];
        (tk.resample_cow(&tk.x, &base), tk.resample_cow(&tk.y, &base))
    };
    for (a, place) in &ds {
        let (ax, ay) = on_base(a);
        let (bx, by): (Cow<'_, [f64]>, Cow<'_, [f64]>) = match place {
            Place::Entity(b) => on_base(b),
            Place::Point(p) => (Cow::Owned(vec![p[0]; base.len()]), Cow::Owned(vec![p[1]; base.len()])),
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
        for u in &ps {
            let tu = tracks[u.as_str()];
            let peaks = ptem_peaks.entry(u.clone()).or_default();
            for k in 0..base.len().saturating_sub(1) {
                let (s0, s1) = (base[k], base[k + 1]);
                let m = bounds.max_on_segment(tu.position(s0), tu.position(s1), s0, s1, tol, 200);
                if m.t_s > s0 && m.t_s < s1 {
                    extra.push(m.t_s);
                    peaks.insert(key(m.t_s), m.upper);
                } else if m.upper > m.value + tol {
                    // The search budget ran out before the bound met the best value (at an end):
                    // that end carries the certified bound, so "holds" stays honest.
                    let e = peaks.entry(key(m.t_s)).or_insert(m.upper);
                    *e = e.max(m.upper);
                }
            }
        }
    }
    let grid = insert_times(base, extra);
    let ctx = Context { flight, tracks, bounds, grid, ptem_peaks };
    let mut eval_signal = |s: &Signal| ctx.signal(s, &ctx.grid);
    let ev = match stl::evaluate(&rule.formula, &ctx.grid, &mut eval_signal) {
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
    v.outcome = if rho > 0.0 || (rho == 0.0 && stl::zero_holds(atom)) { Outcome::Pass } else { Outcome::Fail };
    v.margin = rho.is_finite().then_some(rho);
    v.worst_s = Some(times[ci]);
    let witness_at = |atom: &Formula, i: usize| {
        let mut w = Witness { t_s: Some(times[i]), ..Witness::default() };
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
                    w.threat = ctx.bounds.dominant_term(u.position(times[i]), times[i]).map(|(n, _)| n.to_string());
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
        v.witness = Some(witness_at(atom, ci)).filter(|_| v.witness.is_none()).or(v.witness.take());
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
            format!("rule `{}` holds with margin {} {}", rule.name, crate::render::fmt_num(rho), v.unit)
        } else {
            format!("rule `{}` holds vacuously (its window lies outside the flight)", rule.name)
        };
    }
    v
}

/// Robustness of one comparison atom at a single time (no history: not for `exposure`).
fn atom_at(ctx: &Context<'_>, atom: &Formula, t: f64) -> Option<f64> {
    let Formula::Compare { lhs, op, rhs, unit } = atom else { return None };
    let mut p = Vec::new();
    uses_ptem(lhs, &mut p);
    uses_ptem(rhs, &mut p);
    if contains_exposure(lhs) || contains_exposure(rhs) {
        return None;
    }
    let grid = [t];
    let (l, r) = (ctx.signal(lhs, &grid).ok()?[0], ctx.signal(rhs, &grid).ok()?[0]);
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
