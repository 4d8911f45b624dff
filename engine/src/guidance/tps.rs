//! TPS, the Ch. 4 Trajectory Planning Strategy, and its baselines SCH and SIM (§1.2.5), as one
//! waypoint-following search parameterised by [`Mode`]. The order of one step follows [Z] §4.1.2.
//!
//! One update (Eq. 4.1–4.10, §4.1.2):
//! 1. ψ_t = bearing to the current waypoint; HC cone [ψ_c − ψmax, ψ_c + ψmax]; ψ_ref = ψ_t clamped
//!    to the cone.
//! 2. Headings: `heading_points` equally spaced over the cone, numbered from ψ_ref (ψ_ref itself
//!    first; from an edge the numbering sweeps to the other edge, from inside it alternates
//!    right, left, …). Speeds (TPS only): `speed_points` over [V_lower, V_upper] (4.8–4.10),
//!    numbered from V_c alternating up, down.
//! 3. Arc1 = f(r + V_c Δt u(ψ), t + Δt) and Arc2 = f(r + 2 V_c Δt u(ψ), t + 2Δt) for every heading.
//!    SCH evaluates both at time t (a snapshot of the current map); SIM at time 0.
//! 4. Case (most restrictive first, 5 → 1): 5 all Arc2 in A3; 4 some Arc2 in A3; 3 no Arc1 in
//!    A1; 2 Arc1 mixed A1/A2; 1 all Arc1 in A1.
//! 5. Case 1: (ψ_ref, V_c). Case 2: (ψ_ref, V_c) if that Arc1 point is in A1, else search.
//!    Case 4: headings whose Arc2 point is in A3 are eliminated. Case 5: only ψ_c ∓ ψmax.
//! 6. Search: for each heading, a speed search evaluating the Arc1 point of ψ, r + V_c Δt u(ψ),
//!    at the time the vehicle would reach it commanding V, t + τ(V) ([`arrival_time`]; Z-5,
//!    below). Any point in A1 ends the whole search and is commanded.
//!
//! ## Z-5: a speed point changes the arrival time, not the position
//!
//! The source does not give a formula for where or when a speed search point is evaluated. Its
//! text decides the reading ([Z] §4.1.2): *"the next position of the UAV can be varied by
//! changing the heading of the UAV and the time at which to reach the next position can be
//! varied by changing the speed of the UAV."* The rest of §4.1.2 agrees: the heading search
//! points (Arc1) are at the one distance V_c Δt from the vehicle (§4.1.2.2), Fig. 4.4 draws the
//! speed points as a third axis (V_lower … V_upper) above each Arc1 point, and §4.2 says SCH
//! "does not know or use the time variation of the map. Thus, it does not adjust the UAV
//! speed": the speed search exists for the map's time variation. So a speed point (ψ, V) is
//! evaluated at the Arc1 position of ψ, at the time it is reached commanding V. That time
//! follows §4.1.2.1's assumption, "the UAV maintains a constant acceleration in the next
//! simulation interval": a = (V − V_c)/Δt over the step, then V ([`arrival_time`]; Δt at V_c,
//! earlier when faster). On a static map every speed point of a heading has the same value and
//! the search keeps V_c. (Until 2026-12 the resolution displaced the position by
//! (V_c + V)Δt/2 at t + Δt; a slower point was then nearer the vehicle, so ahead of any threat
//! the search settled at Vmin even on a static map: `docs/fidelity.md`, claims 7, 8, 45.)
//!
//! **Resolutions**:
//! - The stopping rules "a local minimum along the speed direction" and "the heading loop stops
//!   when the current heading's minimum exceeds the previous heading's" are applied **per
//!   direction** of the alternating numbering: the up-speeds stop when they stop improving, the
//!   down-speeds likewise; the right-hand headings stop when they stop improving, the left-hand
//!   ones likewise. Read literally on the interleaved order, the rules would stop after the
//!   first step in whichever direction is tried second (a faster speed that is worse would
//!   forbid ever trying a slower one), which makes TPS's "slow down and wait" impossible.
//! - A3 tests use f ≥ fr throughout (elimination included), matching Eq. 3.15.
//! - SCH and SIM command the vehicle's initial speed throughout (§4.2).
//! - A waypoint is reached when the vehicle comes within its `proximity_m` (checked at every
//!   dynamics step); the vehicle is finished at the last one.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **TPS stopping rules** apply per direction of the alternating numbering (below);
//!   an Arc1 speed point is the heading's Arc1 position at its arrival time (Z-5, above).
//! - **SCH/SIM** command the vehicle's initial speed; SCH evaluates the map at t, SIM at 0.
//! - **TPS re-checked against [Z] §4.1.2** for the Ch. 4 claims (no change made): cases
//!   are classified 5 → 1; case 1 and case 2 with (ψ_ref, V_c) in A1 command (ψ_ref, V_c) without
//!   a search, so in A1 the speed never changes (the source's "this speed is maintained");
//!   elsewhere the first Arc1 point found in A1 ends the search (§4.1.2.2). Speed changes
//!   therefore happen only in A2, where the map's time variation at the Arc1 point decides:
//!   faster (arrive earlier) where f rises with time, slower where it falls, V_c where it is
//!   static (`tests/ch4.rs`, single updates).
//! - **Ch. 4 scenario** (waypoints, threat A's speed and σ, static threats; Z-5): designed from
//!   the §4.2 narrative, each number justified in `tests/CH4_SCENARIO.md`, not tuned to results.
//!   Claims 5, 6 and 9 hold; the source's second speed-up (as B regrows) does not occur because
//!   our TPS leaves B in A1 (documented there).

use crate::error::EngineError;
use crate::guidance::route::Router;
use crate::guidance::{Context, Strategy, Update};
use crate::plan;
use crate::trajectory::{Factor, FactorValue, Region};
use crate::vehicle::{Command, Limits, wrap_pi};
use crate::world::ptem::{Ptem, Snapshot, classify};

/// Which of the three Ch. 4 strategies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Heading and speed search on the map at the predicted arrival times.
    Tps,
    /// Heading search on the current map snapshot, constant speed.
    Sch,
    /// Heading search on the initial map, constant speed.
    Sim,
}

/// The Ch. 4 waypoint follower.
#[derive(Debug, Clone)]
pub struct WaypointStrategy {
    mode: Mode,
    waypoints: Vec<plan::Waypoint>,
    next: usize,
    n_h: usize,
    n_v: usize,
    /// TPS only: the route around the hard zones ([`crate::guidance::route`]).
    router: Option<Router>,
    /// Whether updates carry their factors ([`Strategy::set_explain`]).
    explain: bool,
}

impl WaypointStrategy {
    pub fn new(mode: Mode, w: &plan::Waypoints) -> Result<WaypointStrategy, EngineError> {
        if w.waypoints.is_empty() {
            return Err(EngineError::InvalidPlan {
                message: "a waypoint strategy needs at least one waypoint".into(),
            });
        }
        Ok(WaypointStrategy {
            mode,
            waypoints: w.waypoints.clone(),
            next: 0,
            n_h: (w.heading_points as usize).max(3),
            n_v: (w.speed_points as usize).max(1),
            router: None,
            explain: true,
        })
    }

    /// Index of the waypoint being flown to.
    pub fn current_waypoint(&self) -> usize {
        self.next
    }
}

/// Heading numbering from ψ_ref over the discretised cone (§4.1.2.2, Fig. 4.3). Returns the
/// headings as offsets from ψ_c and, for each, its side: 0 = ψ_ref, −1 right, +1 left.
pub fn heading_order(d_ref: f64, psi_max: f64, n: usize) -> Vec<(f64, i8)> {
    let grid = |i: usize| -psi_max + 2.0 * psi_max * i as f64 / (n - 1) as f64;
    let tol = 1e-9 * psi_max.max(1e-9);
    // The grid points right of ψ_ref, nearest first (the grid walked backwards), and left of it.
    let right = (0..n).rev().map(grid).filter(|&g| g < d_ref - tol);
    let left = (0..n).map(grid).filter(|&g| g > d_ref + tol);
    let mut out = Vec::with_capacity(n + 1);
    out.push((d_ref, 0i8));
    interleave(&mut out, right.map(|g| (g, -1)), left.map(|g| (g, 1)));
    out
}

/// Push one of `a`, then one of `b`, … until both are exhausted.
fn interleave(
    out: &mut Vec<(f64, i8)>,
    mut a: impl Iterator<Item = (f64, i8)>,
    mut b: impl Iterator<Item = (f64, i8)>,
) {
    loop {
        match (a.next(), b.next()) {
            (None, None) => break,
            (x, y) => out.extend(x.into_iter().chain(y)),
        }
    }
}

/// Speed numbering from V_c alternating up and down (Fig. 4.4); side 0 = V_c, +1 up, −1 down.
pub fn speed_order(vc: f64, v_lower: f64, v_upper: f64, n: usize) -> Vec<(f64, i8)> {
    let mut out = Vec::with_capacity(n + 1);
    out.push((vc, 0i8));
    if n <= 1 || v_upper <= v_lower {
        return out;
    }
    let grid = |i: usize| v_lower + (v_upper - v_lower) * i as f64 / (n - 1) as f64;
    let tol = 1e-9 * v_upper.abs().max(1.0);
    let up = (0..n).map(grid).filter(|&g| g > vc + tol);
    // Slower speeds, nearest first (the grid walked backwards).
    let down = (0..n).rev().map(grid).filter(|&g| g < vc - tol);
    interleave(&mut out, up.map(|g| (g, 1)), down.map(|g| (g, -1)));
    out
}

fn fmt_f(v: f64) -> FactorValue<'static> {
    FactorValue::fixed(v, 6)
}

enum SearchResult {
    /// A point in A1 was found (ψ offset, V, f).
    InA1(f64, f64, f64),
    Best(f64, f64, f64),
    Nothing,
}

impl WaypointStrategy {
    /// The heading × speed search (§4.1.2.2). `snaps[j]` is the map at the time the vehicle
    /// would reach an Arc1 point at speed point `speeds[j]` ([`arrival_time`]); every speed point
    /// of a heading is evaluated at the same Arc1 position r + V_c Δt u(ψ).
    fn search(
        &self,
        snaps: &[Option<Snapshot>],
        fmax: Option<f64>,
        r: [f64; 2],
        psi_c: f64,
        headings: &[(f64, i8)],
        speeds: &[(f64, i8)],
        vc: f64,
        ts: f64,
        evals: &mut usize,
    ) -> SearchResult {
        let in_a1 = |f: f64| fmax.is_some_and(|m| f <= m);
        let mut best: Option<(f64, f64, f64)> = None;
        // Per-side "previous heading minimum" and "side stopped" flags.
        let mut prev = [f64::INFINITY; 3];
        let mut stopped = [false; 3];
        for &(d, side) in headings {
            let si = (side + 1) as usize;
            if stopped[si] {
                continue;
            }
            let (s, c) = libm::sincos(psi_c + d);
            // Speed search.
            let mut best_h: Option<(f64, f64)> = None;
            let mut sprev = [f64::INFINITY; 3];
            let mut sstop = [false; 3];
            let p1 = [r[0] + vc * ts * c, r[1] + vc * ts * s];
            for (&(v, vside), snap) in speeds.iter().zip(snaps) {
                let vi = (vside + 1) as usize;
                let Some(snap) = snap else { continue };
                if sstop[vi] {
                    continue;
                }
                let f = snap.value(p1);
                *evals += 1;
                if in_a1(f) {
                    return SearchResult::InA1(d, v, f);
                }
                // The first direction compares with V_c (side 0), afterwards with its own previous.
                let reference = if sprev[vi].is_finite() {
                    sprev[vi]
                } else {
                    sprev[1]
                };
                if vside != 0 && f > reference {
                    sstop[vi] = true;
                    continue;
                }
                sprev[vi] = f;
                if best_h.is_none_or(|(bf, _)| f < bf) {
                    best_h = Some((f, v));
                }
            }
            let Some((fh, vh)) = best_h else { continue };
            if best.is_none_or(|(bf, _, _)| fh < bf) {
                best = Some((fh, d, vh));
            }
            let reference = if prev[si].is_finite() {
                prev[si]
            } else {
                prev[1]
            };
            if side != 0 && fh > reference {
                stopped[si] = true;
            }
            prev[si] = fh;
        }
        match best {
            Some((f, d, v)) => SearchResult::Best(d, v, f),
            None => SearchResult::Nothing,
        }
    }
}

impl Strategy for WaypointStrategy {
    fn name(&self) -> &'static str {
        match self.mode {
            Mode::Tps => "tps",
            Mode::Sch => "sch",
            Mode::Sim => "sim",
        }
    }

    fn finished(&self) -> bool {
        self.next >= self.waypoints.len()
    }

    fn set_explain(&mut self, explain: bool) {
        self.explain = explain;
    }

    fn route_around(&mut self, zones: &[plan::Zone], area: plan::Area) {
        if self.mode == Mode::Tps && !zones.is_empty() {
            self.router = Some(Router::new(zones, area));
        }
    }

    fn observe(&mut self, _t: f64, p: [f64; 2]) {
        while let Some(w) = self.waypoints.get(self.next) {
            if (p[0] - w.at_m[0]).hypot(p[1] - w.at_m[1]) <= w.proximity_m {
                self.next += 1;
            } else {
                break;
            }
        }
    }

    fn update(&mut self, ctx: &Context<'_>) -> Update {
        let Some(goal) = self.waypoints.get(self.next).map(|w| w.at_m) else {
            return Update {
                command: Command {
                    heading: ctx.state.heading,
                    speed: ctx.state.speed,
                },
                state: "finished".into(),
                factors: vec![],
            };
        };
        let r = ctx.state.p;
        // TPS steers for the next point of its route around the hard zones (the waypoint when
        // the straight leg is clear); SCH/SIM have no router.
        let waypoint = goal;
        let goal = match self.router.as_mut() {
            Some(rt) => rt.aim(ctx.t, r, self.next, goal, ctx.state.speed),
            None => goal,
        };
        let psi_c = ctx.state.heading;
        let ts = ctx.ts;
        // SCH/SIM hold the initial speed; TPS starts from the current speed.
        let vc = match self.mode {
            Mode::Tps => ctx.state.speed,
            Mode::Sch | Mode::Sim => ctx.initial_speed,
        };
        let adm = ctx.limits.admissible(vc, ts);
        let psi_max = adm.psi_max;
        let psi_t = libm::atan2(goal[1] - r[1], goal[0] - r[0]);
        let d_t = wrap_pi(psi_t - psi_c);
        let d_ref = crate::vehicle::clamp_or_nan(d_t, -psi_max, psi_max);
        let on_edge = d_t.abs() >= psi_max;
        let headings = search_headings(d_ref, psi_max, on_edge, self.n_h);
        let speeds = match self.mode {
            Mode::Tps => speed_order(vc, adm.v_lower, adm.v_upper, self.n_v),
            Mode::Sch | Mode::Sim => vec![(vc, 0)],
        };
        let (t1, t2) = match self.mode {
            Mode::Tps => (ctx.t + ts, ctx.t + 2.0 * ts),
            Mode::Sch => (ctx.t, ctx.t),
            Mode::Sim => (0.0, 0.0),
        };
        let ptem = ctx.ptem;
        let (snap1, arc1, arc2) = arcs(ptem, (t1, t2), r, psi_c, vc, ts, &headings);
        let mut evals = 2 * headings.len();
        let reg = |f: f64| classify(f, ptem.fmax, ptem.fr);
        let n = headings.len();
        let arc2_a3 = arc2.iter().filter(|&&f| reg(f) == Region::A3).count();
        let arc1_a1 = arc1.iter().filter(|&&f| reg(f) == Region::A1).count();
        let case = tps_case(arc1_a1, arc2_a3, n);
        let explain = self.explain;
        let mut factors = Vec::new();
        if explain {
            factors.push(("waypoint", FactorValue::count(self.next)));
            if goal != waypoint {
                factors.push(("route_point_m", FactorValue::point(goal, 0)));
            }
            factors.extend([
                ("psi_t_deg", fmt_f(psi_t.to_degrees())),
                ("psi_ref_deg", fmt_f((psi_c + d_ref).to_degrees())),
                ("arc1_in_A1", FactorValue::ratio(arc1_a1, n)),
                ("arc2_in_A3", FactorValue::ratio(arc2_a3, n)),
            ]);
        }
        let straight = Command {
            heading: wrap_pi(psi_c + d_ref),
            speed: vc,
        };
        let done = |cmd, state: &str, factors, reason, evals| {
            explained(cmd, state, explain.then_some(factors), reason, evals)
        };
        let state = ["case-1", "case-2", "case-3", "case-4", "case-5"][case as usize - 1];
        if case == 1 {
            return done(
                straight,
                state,
                factors,
                "all Arc1 in A1: head at the waypoint",
                evals,
            );
        }
        if case == 2 && reg(arc1[0]) == Region::A1 {
            return done(straight, state, factors, "psi_ref in A1", evals);
        }
        let alive: Vec<(f64, i8)> = if case == 5 {
            vec![(-psi_max, -1), (psi_max, 1)]
        } else {
            headings
                .iter()
                .zip(&arc2)
                .filter(|(_, f)| reg(**f) != Region::A3)
                .map(|(h, _)| *h)
                .collect()
        };
        if explain {
            factors.push(("eliminated", FactorValue::count(n - alive.len())));
        }
        // The map at each speed point's arrival time at the Arc1 points (TPS); SCH and SIM have
        // the one speed V_c and keep their map (t, 0).
        // A speed point that never arrives (v ≤ 0) has no map and is skipped.
        let snaps: Vec<Option<Snapshot>> = match self.mode {
            Mode::Tps => speeds
                .iter()
                .map(|&(v, _)| {
                    let tau = arrival_time(vc, v, ts);
                    if v == vc {
                        Some(snap1.clone())
                    } else if tau.is_finite() {
                        Some(ptem.snapshot_with_cutoff(ctx.t + tau, cutoff_eps(ptem)))
                    } else {
                        None
                    }
                })
                .collect(),
            Mode::Sch | Mode::Sim => vec![Some(snap1.clone())],
        };
        let (d, v, f, reason) = match self.search(
            &snaps, snap1.fmax, r, psi_c, &alive, &speeds, vc, ts, &mut evals,
        ) {
            SearchResult::InA1(d, v, f) => (d, v, f, "search reached A1"),
            SearchResult::Best(d, v, f) => (d, v, f, "search minimum"),
            SearchResult::Nothing => {
                return done(
                    straight,
                    state,
                    factors,
                    "no admissible point: psi_ref",
                    evals,
                );
            }
        };
        if explain {
            factors.push(("f_per_km2", fmt_f(f * 1e6)));
        }
        let cmd = Command {
            heading: wrap_pi(psi_c + d),
            speed: v,
        };
        done(cmd, state, factors, reason, evals)
    }
}

/// The Ch. 4 case of an update from how many of the `n` arc-1 points lie in A1 and arc-2 points
/// in A3: 5 every arc-2 point in A3, 4 some, 3 no arc-1 point in A1, 2 some, 1 all.
fn tps_case(arc1_a1: usize, arc2_a3: usize, n: usize) -> u8 {
    if arc2_a3 == n {
        5
    } else if arc2_a3 > 0 {
        4
    } else if arc1_a1 == 0 {
        3
    } else if arc1_a1 < n {
        2
    } else {
        1
    }
}

/// The cut-off below which a Gaussian term is skipped in the search's snapshots: 10⁻⁹ of the
/// smaller threshold, far below any difference the search compares.
fn cutoff_eps(ptem: &Ptem) -> f64 {
    1e-9 * ptem.fmax.unwrap_or(ptem.fr).min(ptem.fr)
}

/// The time after which a vehicle at speed `vc` reaches an Arc1 point (distance V_c Δt) when it
/// commands speed `v` (Z-5, arrival-time reading): constant acceleration a = (v − V_c)/Δt over
/// the step (the assumption of §4.1.2.1, Eq. 4.1–4.10), then constant `v`. Faster than V_c the
/// point is reached within the step, V_c τ + a τ²/2 = V_c Δt; slower, the step covers
/// (V_c + v)Δt/2 and the rest is flown at `v`. At `v` = V_c it is Δt; it falls as `v` grows.
/// A speed ≤ 0 never arrives (∞); at V_c = 0 the point is the vehicle's position (0).
pub fn arrival_time(vc: f64, v: f64, ts: f64) -> f64 {
    let d = vc * ts;
    if v == vc {
        ts
    } else if d <= 0.0 {
        0.0
    } else if v > vc {
        let a = (v - vc) / ts;
        // The root of a τ²/2 + V_c τ − d = 0 in the form without cancellation.
        2.0 * d / (vc + (vc * vc + 2.0 * a * d).sqrt())
    } else if v > 0.0 {
        ts + (d - 0.5 * (vc + v) * ts) / v
    } else {
        f64::INFINITY
    }
}

/// The map snapshot at `t1` and the PTEM at the arc-1 (V·Ts, at `t1`) and arc-2 (2V·Ts, at `t2`)
/// points of every heading offset in `headings` about `psi_c`.
fn arcs(
    ptem: &Ptem,
    (t1, t2): (f64, f64),
    r: [f64; 2],
    psi_c: f64,
    vc: f64,
    ts: f64,
    headings: &[(f64, i8)],
) -> (Snapshot, Vec<f64>, Vec<f64>) {
    let eps = cutoff_eps(ptem);
    let snap1 = ptem.snapshot_with_cutoff(t1, eps);
    let snap2 = if t2 == t1 {
        snap1.clone()
    } else {
        ptem.snapshot_with_cutoff(t2, eps)
    };
    let mut arc1 = Vec::with_capacity(headings.len());
    let mut arc2 = Vec::with_capacity(headings.len());
    for &(d, _) in headings {
        let (s, c) = libm::sincos(psi_c + d);
        arc1.push(snap1.value([r[0] + vc * ts * c, r[1] + vc * ts * s]));
        arc2.push(snap2.value([r[0] + 2.0 * vc * ts * c, r[1] + 2.0 * vc * ts * s]));
    }
    (snap1, arc1, arc2)
}

/// The heading search points in search order (§4.1.2.2): [`heading_order`] about ψ_ref, or,
/// from an edge of the cone (`on_edge`), ψ_ref first and then the sweep towards the other edge.
fn search_headings(d_ref: f64, psi_max: f64, on_edge: bool, n_h: usize) -> Vec<(f64, i8)> {
    let mut headings = heading_order(d_ref, psi_max, n_h);
    if on_edge {
        // From an edge the numbering sweeps towards the other edge.
        let sweep_side = if d_ref > 0.0 { -1 } else { 1 };
        let mut swept: Vec<(f64, i8)> = headings
            .iter()
            .skip(1)
            .map(|&(d, _)| (d, sweep_side))
            .collect();
        swept.sort_by(|a, b| (a.0 - d_ref).abs().total_cmp(&(b.0 - d_ref).abs()));
        headings.truncate(1);
        headings.extend(swept);
    }
    headings
}

/// A TPS command with its explanation: the reason and the number of map evaluations (no
/// factors at all when `factors` is `None`: the strategy was told not to explain).
fn explained(
    cmd: Command,
    state: &str,
    factors: Option<Vec<Factor>>,
    reason: &'static str,
    evals: usize,
) -> Update {
    let factors = match factors {
        Some(mut factors) => {
            factors.push(("reason", reason.into()));
            factors.push(("evaluations", FactorValue::count(evals)));
            factors
        }
        None => Vec::new(),
    };
    Update {
        command: cmd,
        state: state.to_string(),
        factors,
    }
}

#[cfg(test)]
mod tests {
    use super::arrival_time;

    /// The arrival time against a brute-force march of the motion it models (speed ramping
    /// linearly from V_c to V over Δt, then V): the first instant the distance reaches V_c Δt.
    #[test]
    fn arrival_time_matches_a_marched_constant_acceleration_motion() {
        let (vc, ts) = (50.0, 3.0);
        for v in [20.0, 39.0, 44.0, 50.0, 56.0, 80.0, 100.0] {
            let h = 1e-5;
            let (mut t, mut x) = (0.0f64, 0.0f64);
            let speed = |t: f64| if t < ts { vc + (v - vc) * t / ts } else { v };
            while x < vc * ts {
                // Trapezoid step: exact for the piecewise-linear speed away from t = Δt.
                x += 0.5 * (speed(t) + speed(t + h)) * h;
                t += h;
            }
            let tau = arrival_time(vc, v, ts);
            assert!((tau - t).abs() < 2e-5, "v {v}: {tau} vs marched {t}");
        }
        assert_eq!(arrival_time(vc, vc, ts), ts);
        assert!(arrival_time(vc, 100.0, ts) < ts && arrival_time(vc, 39.0, ts) > ts);
        assert_eq!(arrival_time(vc, 0.0, ts), f64::INFINITY);
        assert_eq!(arrival_time(0.0, 10.0, ts), 0.0);
    }
}
