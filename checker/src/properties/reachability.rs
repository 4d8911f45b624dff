//! P0004 (before flying) and P0005 (after flying): reachability of timed goals; P0010 (after
//! flying): every predicted position lies in the spatiotemporal reachable set
//! ([`check_predictions`], reachability (b) of `docs/properties.md`).
//!
//! Before flying, each vehicle's timed goals form a chain: start at `t = 0`, then its waypoints
//! in order (TPS/SCH/SIM), then any rendezvous it belongs to. With `vmax` the vehicle's top speed
//! and `d_i = max(0, |w_i − w_{i−1}| − r_{i−1} − r_i)` the least distance between the proximity
//! discs, the arrival times must satisfy `t_i − t_{i−1} ≥ d_i / vmax` and `a_i ≤ t_i ≤ b_i`.
//! For a vehicle that keeps out of the hard zones (every strategy but SCH/SIM), `d_i` is instead
//! a lower bound on the detour around the always-active zones ([`super::detour`]), so a window
//! that only the detour makes infeasible is reported before flying, with the zones named.
//! These are necessary conditions, so "infeasible" is a proof. The LP (clarabel: minimise Σ t_i
//! subject to those rows) decides; when infeasible, Bellman–Ford on the same difference
//! constraints finds a negative cycle: exactly the windows and legs that conflict, which the
//! diagnostic names. The margin is the least slack `b_i − e_i` of the earliest schedule
//! `e_i = max(a_i, e_{i−1} + d_i / vmax)`, in seconds.

use crate::codes;
use crate::geometry::closest_approach;
use crate::render::fmt_num;
use crate::track::Track;
use crate::verdict::{Outcome, Related, Verdict, Witness};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use sortie_engine::plan::{Guidance, Plan, SourceLoc, TeamKind, Vec2, Vehicle, Zone};
use sortie_engine::trajectory::Flight;

/// One timed goal of a vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// "waypoint 2" or "rendezvous `team`".
    pub label: String,
    pub at_m: Vec2,
    pub proximity_m: f64,
    pub start_s: f64,
    pub end_s: f64,
    pub loc: Option<SourceLoc>,
}

/// The timed goals of a vehicle, in flying order (waypoints without a window get `[0, ∞]`).
pub fn goals_of(plan: &Plan, v: &Vehicle) -> Vec<Goal> {
    let mut goals = Vec::new();
    if let Guidance::Tps(w) | Guidance::Sch(w) | Guidance::Sim(w) = &v.guidance {
        for (k, wp) in w.waypoints.iter().enumerate() {
            let (a, b) = wp
                .window
                .map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
            goals.push(Goal {
                label: format!("waypoint {}", k + 1),
                at_m: wp.at_m,
                proximity_m: wp.proximity_m,
                start_s: a,
                end_s: b,
                loc: wp.loc,
            });
        }
    }
    for team in &plan.teams {
        if let TeamKind::Rendezvous(rv) = &team.kind
            && team.members.contains(&v.name)
        {
            goals.push(Goal {
                label: format!("rendezvous `{}`", team.name),
                at_m: rv.at_m,
                proximity_m: rv.proximity_m,
                start_s: 0.0,
                end_s: rv.time_s,
                loc: rv.loc,
            });
        }
    }
    goals
}

/// A difference constraint `x_to − x_from ≤ w` with what it means.
#[derive(Debug, Clone)]
struct Edge {
    from: usize,
    to: usize,
    w: f64,
    what: Constraint,
}

#[derive(Debug, Clone, Copy)]
enum Constraint {
    /// Goal `i` must be reached by its window end.
    End(usize),
    /// Goal `i` must not be reached before its window start.
    Start(usize),
    /// Leg from goal `i − 1` (or the start) to goal `i`.
    Leg(usize),
}

/// The result of the feasibility analysis for one vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Feasibility {
    pub feasible: bool,
    /// Least slack of the earliest schedule, s (negative: infeasible by that much).
    pub margin_s: f64,
    /// Earliest arrival schedule.
    pub earliest_s: Vec<f64>,
    /// Indices of the goals whose windows conflict (from the negative cycle), in goal order.
    pub binding: Vec<usize>,
    /// Travel times of the legs in the conflict.
    pub legs: Vec<usize>,
    /// The LP's verdict agrees with the exact analysis.
    pub lp_agrees: bool,
    /// Goals whose window rows carry weight in clarabel's Farkas certificate (rows at ≥ 0.5 of
    /// the largest multiplier), when the LP found the system infeasible.
    pub farkas_goals: Vec<usize>,
}

/// The least length of each leg: the straight line between the discs, or the detour around the
/// always-active zones a zone-obeying vehicle must fly ([`super::detour`]), with the zones that
/// lengthen it.
pub fn leg_lengths(start: Vec2, goals: &[Goal], zones: &[Zone]) -> Vec<(f64, Vec<usize>)> {
    let mut prev = (start, 0.0);
    goals
        .iter()
        .map(|g| {
            let l = super::detour::leg_lower_bound(zones, prev.0, prev.1, g.at_m, g.proximity_m);
            prev = (g.at_m, g.proximity_m);
            l
        })
        .collect()
}

fn edges(goals: &[Goal], legs: &[(f64, Vec<usize>)], vmax: f64) -> Vec<Edge> {
    let mut e = Vec::new();
    for (k, g) in goals.iter().enumerate() {
        let i = k + 1; // node 0 is the start, t = 0
        if g.end_s.is_finite() {
            e.push(Edge {
                from: 0,
                to: i,
                w: g.end_s,
                what: Constraint::End(k),
            });
        }
        e.push(Edge {
            from: i,
            to: 0,
            w: -g.start_s,
            what: Constraint::Start(k),
        });
        e.push(Edge {
            from: i,
            to: i - 1,
            w: -legs[k].0 / vmax,
            what: Constraint::Leg(k),
        });
    }
    e
}

/// Bellman–Ford from a virtual source: a negative cycle, as the edges on it.
fn negative_cycle(n: usize, edges: &[Edge]) -> Option<Vec<usize>> {
    let mut dist = vec![0.0f64; n];
    let mut pred: Vec<Option<usize>> = vec![None; n];
    let mut last = None;
    for _ in 0..n {
        last = None;
        for (k, e) in edges.iter().enumerate() {
            let cand = dist[e.from] + e.w;
            if cand < dist[e.to] - 1e-9 * (1.0 + cand.abs()) {
                dist[e.to] = cand;
                pred[e.to] = Some(k);
                last = Some(e.to);
            }
        }
        last?;
    }
    let mut v = last?;
    for _ in 0..n {
        v = edges[pred[v]?].from;
    }
    let mut cycle = Vec::new();
    let start = v;
    loop {
        let k = pred[v]?;
        cycle.push(k);
        v = edges[k].from;
        if v == start || cycle.len() > n {
            break;
        }
    }
    Some(cycle)
}

/// Solve the LP with clarabel: `Some(true)` feasible, `Some(false)` infeasible (with the rows
/// of the Farkas certificate `z` above half its maximum).
fn lp_feasible(n: usize, edges: &[Edge]) -> (Option<bool>, Vec<usize>) {
    if n == 0 {
        return (Some(true), Vec::new());
    }
    // Variables t_1..t_n (node 0 is the constant 0). Row: x_to − x_from ≤ w.
    let m = edges.len();
    let mut dense = vec![vec![0.0; n]; m];
    let mut b = vec![0.0; m];
    for (r, e) in edges.iter().enumerate() {
        if e.to > 0 {
            dense[r][e.to - 1] += 1.0;
        }
        if e.from > 0 {
            dense[r][e.from - 1] -= 1.0;
        }
        b[r] = e.w;
    }
    let a = CscMatrix::from(&dense);
    let p = CscMatrix::<f64>::zeros((n, n));
    let q = vec![1.0; n];
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(m)];
    let Ok(settings) = DefaultSettingsBuilder::default().verbose(false).build() else {
        return (None, Vec::new());
    };
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &a, &b, &cones, settings) else {
        return (None, Vec::new());
    };
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => (Some(true), Vec::new()),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            let z = &solver.solution.z;
            let zmax = z.iter().copied().fold(0.0, f64::max);
            let rows = (0..m)
                .filter(|&r| zmax > 0.0 && z[r] >= 0.5 * zmax)
                .collect();
            (Some(false), rows)
        }
        _ => (None, Vec::new()),
    }
}

/// Decide whether a chain of timed goals is feasible from `start` at `vmax`, in open air.
pub fn feasibility(start: Vec2, goals: &[Goal], vmax: f64) -> Feasibility {
    feasibility_around(start, goals, &[], vmax)
}

/// [`feasibility`] for a vehicle that keeps out of `zones` (their always-active ones lengthen
/// the legs they stand across, see [`super::detour`]).
pub fn feasibility_around(start: Vec2, goals: &[Goal], zones: &[Zone], vmax: f64) -> Feasibility {
    let legs = leg_lengths(start, goals, zones);
    feasibility_of(goals, &legs, vmax)
}

fn feasibility_of(goals: &[Goal], legs: &[(f64, Vec<usize>)], vmax: f64) -> Feasibility {
    let es = edges(goals, legs, vmax);
    let mut earliest = Vec::with_capacity(goals.len());
    let mut margin = f64::INFINITY;
    let mut t = 0.0f64;
    for e in es.iter().filter(|e| matches!(e.what, Constraint::Leg(_))) {
        let Constraint::Leg(k) = e.what else { continue };
        t = (t - e.w).max(goals[k].start_s);
        earliest.push(t);
        margin = margin.min(goals[k].end_s - t);
    }
    let cycle = negative_cycle(goals.len() + 1, &es);
    let feasible = cycle.is_none();
    let mut binding = Vec::new();
    let mut legs = Vec::new();
    for k in cycle.unwrap_or_default() {
        match es[k].what {
            Constraint::End(i) | Constraint::Start(i) => binding.push(i),
            Constraint::Leg(i) => legs.push(i),
        }
    }
    binding.sort_unstable();
    binding.dedup();
    legs.sort_unstable();
    let (lp, rows) = lp_feasible(goals.len(), &es);
    let mut farkas_goals: Vec<usize> = rows
        .iter()
        .filter_map(|&r| match es[r].what {
            Constraint::End(i) | Constraint::Start(i) => Some(i),
            Constraint::Leg(_) => None,
        })
        .collect();
    farkas_goals.sort_unstable();
    farkas_goals.dedup();
    Feasibility {
        feasible,
        margin_s: margin,
        earliest_s: earliest,
        binding,
        legs,
        lp_agrees: lp == Some(feasible),
        farkas_goals,
    }
}

/// P0004 for every vehicle with timed goals.
pub fn check_before_flight(plan: &Plan, loc: Option<SourceLoc>) -> Vec<Verdict> {
    let mut out = Vec::new();
    for v in &plan.vehicles {
        let goals = goals_of(plan, v);
        if goals
            .iter()
            .all(|g| !g.end_s.is_finite() && g.start_s <= 0.0)
        {
            continue;
        }
        let vmax = v.limits.speed_max_mps;
        // The map-blind baselines fly through zones; every other strategy keeps out of them.
        let zones: &[Zone] = match v.guidance {
            Guidance::Sch(_) | Guidance::Sim(_) => &[],
            _ => &plan.map.zones,
        };
        let legs = leg_lengths(v.start.at_m, &goals, zones);
        let f = feasibility_of(&goals, &legs, vmax);
        let mut vd = Verdict::new(
            &format!("reachability({})", v.name),
            "reachability",
            codes::INFEASIBLE_WINDOW,
            loc,
        );
        vd.margin = f.margin_s.is_finite().then_some(f.margin_s);
        vd.unit = "s".into();
        vd.outcome = if f.feasible {
            Outcome::Pass
        } else {
            Outcome::Fail
        };
        if !f.lp_agrees {
            vd.related.push(Related {
                message: "note: the clarabel LP did not confirm this result (numerical trouble)"
                    .into(),
                loc: None,
            });
        }
        if f.feasible {
            vd.message = format!(
                "{}'s time windows are feasible at {} m/s with {} s to spare",
                v.name,
                fmt_num(vmax),
                fmt_num(f.margin_s)
            );
        } else {
            let k = f
                .binding
                .iter()
                .copied()
                .find(|&k| goals[k].end_s.is_finite())
                .or(f.binding.first().copied())
                .unwrap_or(0);
            let g = &goals[k];
            let need = f.earliest_s.get(k).copied().unwrap_or(f64::NAN);
            vd.first_violation_s = Some(g.end_s);
            vd.worst_s = Some(g.end_s);
            vd.witness = Some(Witness {
                vehicles: vec![v.name.clone()],
                t_s: Some(g.end_s),
                position_m: Some(g.at_m),
                threat: None,
            });
            vd.message = format!(
                "{} cannot meet the window of {} [{} s, {} s]: the earliest arrival at {} m/s is {} s",
                v.name,
                g.label,
                fmt_num(g.start_s),
                fmt_num(g.end_s),
                fmt_num(vmax),
                fmt_num(need)
            );
            for &l in &f.legs {
                let (len, zs) = &legs[l];
                if zs.is_empty() {
                    continue;
                }
                let names: Vec<String> = zs
                    .iter()
                    .map(|&z| format!("`{}`", plan.map.zones[z].name))
                    .collect();
                let from = if l == 0 {
                    "the start".to_string()
                } else {
                    goals[l - 1].label.clone()
                };
                let open = super::detour::leg_lower_bound(
                    &[],
                    if l == 0 {
                        v.start.at_m
                    } else {
                        goals[l - 1].at_m
                    },
                    if l == 0 {
                        0.0
                    } else {
                        goals[l - 1].proximity_m
                    },
                    goals[l].at_m,
                    goals[l].proximity_m,
                )
                .0;
                vd.related.push(Related {
                    message: format!(
                        "the way from {from} to {} around zone{} {} is at least {} m ({} m in open air)",
                        goals[l].label,
                        if names.len() == 1 { "" } else { "s" },
                        names.join(", "),
                        fmt_num(*len),
                        fmt_num(open)
                    ),
                    loc: goals[l].loc,
                });
            }
            for &b in &f.binding {
                let gb = &goals[b];
                vd.related.push(Related {
                    message: format!(
                        "binding window: {} [{} s, {} s]",
                        gb.label,
                        fmt_num(gb.start_s),
                        fmt_num(gb.end_s)
                    ),
                    loc: gb.loc,
                });
            }
        }
        out.push(vd);
    }
    out
}

/// P0005: were the goals reached inside their windows?
pub fn check_goals(
    plan: &Plan,
    tracks: &dyn Fn(&str) -> Option<Track>,
    loc: Option<SourceLoc>,
) -> Vec<Verdict> {
    let mut out = Vec::new();
    for v in &plan.vehicles {
        let goals: Vec<Goal> = goals_of(plan, v)
            .into_iter()
            .filter(|g| g.end_s.is_finite() || g.start_s > 0.0)
            .collect();
        if goals.is_empty() {
            continue;
        }
        let name = format!("goals({})", v.name);
        let Some(tk) = tracks(&v.name) else {
            out.push(Verdict::error(
                &name,
                "reachability",
                codes::GOAL_MISSED,
                loc,
                format!("no trajectory for `{}`", v.name),
            ));
            continue;
        };
        let mut worst: Option<(f64, f64, usize)> = None; // (margin, t, goal)
        for (k, g) in goals.iter().enumerate() {
            let (m, t) = best_approach(&tk, g);
            if worst.is_none_or(|w| m < w.0) {
                worst = Some((m, t, k));
            }
        }
        let Some((m, t, k)) = worst else { continue };
        let g = &goals[k];
        let mut vd =
            Verdict::new(&name, "reachability", codes::GOAL_MISSED, loc).with_margin(m, "m");
        vd.worst_s = Some(t);
        vd.witness = Some(Witness {
            vehicles: vec![v.name.clone()],
            t_s: Some(t),
            position_m: Some(tk.position(t)),
            threat: None,
        });
        if vd.outcome == Outcome::Fail {
            vd.first_violation_s = Some(g.end_s.min(tk.t[tk.t.len() - 1]));
            vd.related.push(Related {
                message: format!("the missed goal: {}", g.label),
                loc: g.loc,
            });
            vd.message = format!(
                "{} misses {} in [{} s, {} s]: closest {} m (proximity {} m) at t = {} s",
                v.name,
                g.label,
                fmt_num(g.start_s),
                fmt_num(g.end_s),
                fmt_num(g.proximity_m - m),
                fmt_num(g.proximity_m),
                fmt_num(t)
            );
        } else {
            vd.message = format!(
                "{} reaches every timed goal in its window (least margin {} m)",
                v.name,
                fmt_num(m)
            );
        }
        out.push(vd);
    }
    out
}

/// `proximity − closest distance` to the goal during its window (continuous), and when.
fn best_approach(tk: &Track, g: &Goal) -> (f64, f64) {
    let (a, b) = (g.start_s, g.end_s.min(tk.t[tk.t.len() - 1]).max(g.start_s));
    let mut times = vec![a];
    times.extend(tk.t.iter().copied().filter(|t| *t > a && *t < b));
    times.push(b);
    let mut best = (f64::INFINITY, a);
    for w in times.windows(2) {
        let (p0, p1) = (tk.position(w[0]), tk.position(w[1]));
        let (s, d) = closest_approach(
            [p0[0] - g.at_m[0], p0[1] - g.at_m[1]],
            [p1[0] - g.at_m[0], p1[1] - g.at_m[1]],
        );
        if d < best.0 {
            best = (d, w[0] + s * (w[1] - w[0]));
        }
    }
    if times.len() == 2 && a == b {
        let p = tk.position(a);
        best = ((p[0] - g.at_m[0]).hypot(p[1] - g.at_m[1]), a);
    }
    (g.proximity_m - best.0, best.1)
}

/// Where the least margin of a prediction's reachability was found.
#[derive(Debug, Clone, Copy)]
struct PredWorst {
    margin: f64,
    t: f64,
    at: [f64; 2],
    what: &'static str,
}

/// P0010, reachability (b): every grid cell carrying predicted mass at instant t, and every Monte
/// Carlo sample, lies in the spatiotemporal reachable set Ω(t) ([B] §2.3 and §3.2, B-(4)–(8)):
/// inside both ±W disks (radii recomputed here from the Plan: `v_max (t − t_a)`, `v_max (t_b − t)`
/// with `t_a = max(t_s, t − W)`, `t_b = min(t_g, t + W)`; centres as the prediction states them,
/// μ(t_a) and μ(t_b)) and over terrain no higher than `μ_z(t) − Δh` (the terrain evaluated here
/// from the Plan at the centre of the point's grid column), except in the take-off/landing
/// buffers (B-6). A cell must meet both disks (judged at its point nearest each disk's centre:
/// the prediction gives mass to every cell that meets Ω(t), so a disk smaller than a cell near
/// the endpoints is not lost) and its column pass the terrain rule; samples are judged at their
/// exact positions. The margin
/// is the least signed distance inside the boundary, m: the disk margins horizontally, the
/// terrain rule vertically; negative outside.
pub fn check_predictions(plan: &Plan, flight: &Flight, loc: Option<SourceLoc>) -> Vec<Verdict> {
    let mut out = Vec::new();
    for p in &plan.predictions {
        let name = format!("reachability({})", p.name);
        let Some(pred) = flight.predictions.iter().find(|q| q.name == p.name) else {
            out.push(Verdict::error(
                &name,
                "reachability",
                codes::PREDICTION_UNREACHABLE,
                loc,
                format!(
                    "no prediction output for `{}` (recorded trajectories carry none)",
                    p.name
                ),
            ));
            continue;
        };
        let g = pred.grid;
        let col = |x: f64, y: f64| -> Option<(i64, i64)> {
            let (fx, fy) = ((x - g.x_min_m) / g.dx_m, (y - g.y_min_m) / g.dy_m);
            (fx >= 0.0 && fy >= 0.0 && fx < f64::from(g.nx) && fy < f64::from(g.ny))
                .then(|| (fx.floor() as i64, fy.floor() as i64))
        };
        let clamp_col = |x: f64, y: f64| {
            let cx = (((x - g.x_min_m) / g.dx_m).floor() as i64).clamp(0, i64::from(g.nx) - 1);
            let cy = (((y - g.y_min_m) / g.dy_m).floor() as i64).clamp(0, i64::from(g.ny) - 1);
            (cx, cy)
        };
        let buffers = [
            clamp_col(p.from_m[0], p.from_m[1]),
            clamp_col(p.to_m[0], p.to_m[1]),
        ];
        let r2 = i64::from(p.buffer_cells) * i64::from(p.buffer_cells);
        let in_buffer = |c: (i64, i64)| {
            buffers
                .iter()
                .any(|b| (c.0 - b.0).pow(2) + (c.1 - b.1).pow(2) <= r2)
        };
        let centre = |c: (i64, i64)| {
            [
                g.x_min_m + (c.0 as f64 + 0.5) * g.dx_m,
                g.y_min_m + (c.1 as f64 + 0.5) * g.dy_m,
            ]
        };
        let elevation = |q: [f64; 2]| plan.terrain.as_ref().map_or(0.0, |t| t.elevation(q));
        let (t_s, t_g) = (pred.departure_s, pred.arrival_s);
        let mut worst: Option<PredWorst> = None;
        let mut first_violation: Option<f64> = None;
        let (mut n_cells, mut n_samples) = (0usize, 0usize);
        for inst in &pred.instants {
            let t = inst.t_s;
            let (t_a, t_b) = (t_s.max(t - p.strs_window_s), t_g.min(t + p.strs_window_s));
            let (ra, rb) = (
                p.vmax_mps * (t - t_a).max(0.0),
                p.vmax_mps * (t_b - t).max(0.0),
            );
            let (ca, cb) = (inst.strs.a.centre_m, inst.strs.b.centre_m);
            let limit = inst.mu_m[2] - p.margin_m;
            // The least margin on column `c` with disk a judged at `qa` and disk b at `qb` (one
            // point for a sample; a cell's points nearest each centre), and which bound it is
            // (0: disk a, 1: disk b, 2: terrain).
            let judge =
                |qa: [f64; 2], qb: [f64; 2], c: Option<(i64, i64)>| -> (f64, &'static str, usize) {
                    let Some(c) = c else {
                        return (-1.0, "outside the prediction grid", 0);
                    };
                    let ma = ra - (qa[0] - ca[0]).hypot(qa[1] - ca[1]);
                    let mb = rb - (qb[0] - cb[0]).hypot(qb[1] - cb[1]);
                    let mt = if in_buffer(c) {
                        f64::INFINITY
                    } else {
                        limit - elevation(centre(c))
                    };
                    if ma <= mb && ma <= mt {
                        (ma, "the disk around μ(t − W)", 0)
                    } else if mb <= mt {
                        (mb, "the disk around μ(t + W)", 1)
                    } else {
                        (mt, "the terrain rule h ≤ μ_z − Δh", 2)
                    }
                };
            let mut consider = |m: f64, what: &'static str, q: [f64; 2]| {
                if m < 0.0 && first_violation.is_none() {
                    first_violation = Some(t);
                }
                if worst.is_none_or(|w| m < w.margin) {
                    worst = Some(PredWorst {
                        margin: m,
                        t,
                        at: q,
                        what,
                    });
                }
            };
            for c in inst.cells.iter().filter(|c| c.mass > 0.0) {
                n_cells += 1;
                let cc = (i64::from(c.i), i64::from(c.j));
                // A cell is judged by its nearest point to each disk's centre: it must meet
                // both disks (and its column pass the terrain rule).
                let (x0, y0) = (
                    g.x_min_m + cc.0 as f64 * g.dx_m,
                    g.y_min_m + cc.1 as f64 * g.dy_m,
                );
                let nearest =
                    |p: [f64; 2]| [p[0].clamp(x0, x0 + g.dx_m), p[1].clamp(y0, y0 + g.dy_m)];
                let (qa, qb) = (nearest(ca), nearest(cb));
                let (m, what, k) = judge(qa, qb, Some(cc));
                let q = [qa, qb, centre(cc)][k];
                consider(m, what, q);
            }
            for s in &inst.samples {
                n_samples += 1;
                let q = [s[0], s[1]];
                let (m, what, _) = judge(q, q, col(q[0], q[1]));
                consider(m, what, q);
            }
        }
        let mut v = Verdict::new(&name, "reachability", codes::PREDICTION_UNREACHABLE, loc);
        let Some(w) = worst else {
            v.message = format!(
                "prediction `{}` predicts no positions: nothing to check",
                p.name
            );
            out.push(v);
            continue;
        };
        v = v.with_margin(w.margin, "m");
        v.worst_s = Some(w.t);
        v.witness = Some(Witness {
            vehicles: vec![p.name.clone()],
            t_s: Some(w.t),
            position_m: Some(w.at),
            threat: None,
        });
        if v.outcome == Outcome::Pass {
            v.message = format!(
                "prediction `{}`: all {} cells with mass and {} Monte Carlo samples over {} instants lie in Ω(t) (least margin {} m, {} at t = {} s, ({}, {}) m); predicted arrival {} s (scheduled {} s)",
                p.name,
                n_cells,
                n_samples,
                pred.instants.len(),
                fmt_num(w.margin),
                w.what,
                fmt_num(w.t),
                fmt_num(w.at[0]),
                fmt_num(w.at[1]),
                fmt_num(pred.arrival_s),
                fmt_num(pred.scheduled_arrival_s)
            );
        } else {
            v.first_violation_s = first_violation;
            v.message = format!(
                "prediction `{}`: a predicted position leaves Ω(t) by {} m ({}) at t = {} s, ({}, {}) m",
                p.name,
                fmt_num(-w.margin),
                w.what,
                fmt_num(w.t),
                fmt_num(w.at[0]),
                fmt_num(w.at[1])
            );
        }
        out.push(v);
    }
    out
}
