//! Ch. 9 virtual-target tracking ([Z] §9.1–9.2) and the rendezvous team.
//!
//! **Trajectory planning (§9.1).** A virtual target (VT, [`VirtualTargetPath`]) leaves the
//! UAV's initial position at `t = 0` and moves at the cruise speed on the straight line to the
//! goal, heading ψ_VT = atan2(y_g − y_0, x_g − x_0) (the §0 atan2 convention); it stops at the
//! goal ([resolution] of §1.7). The Ch. 7 tracker ([`GradientTracker`], §1.5) pursues it with the
//! VT's *true* state — no estimator: ψ_LOS and ψ̇_LOS (7.2–7.3) point at r_VT(k), the disk D_p
//! (7.5) is centred on the exact r_VT(k+1) (which accounts for the stop), V̂_t is the VT's speed
//! (0 once it has stopped, so the HDC schedule of §7.1.5 opens V_HDC to 180° and 7.28 slows the
//! UAV). [`VirtualTargetStrategy::finished`]: the UAV is inside r_p of the *goal* after the VT
//! has arrived there.
//!
//! **Rendezvous (§9.2).** Every member flies the same strategy built with the team's
//! [`RendezvousPlan`]: at t = 0 and every T_u the VT is re-planned from the UAV's current
//! position, ψ_VT = atan2(y_g − y, x_g − x), V_VT = |r_g − r| / (T_rv − t) ([`required_speed`],
//! §1.7 [resolution]), clipped above at Vmax. Below Vmin the speed is *kept* (the VT must still
//! reach the goal at T_rv): the UAV, which cannot fly that slowly, loiters about the VT — the
//! HDC schedule widens V_HDC as V_VT falls towards V_thres1 and States 4/8 turn it along C_p
//! (Z-15). No re-plan at or after T_rv (the last plan has the VT at the goal). The cruise speed
//! of the vehicle's own `virtual-target` block is not used by a member. [`RendezvousTeam`](crate::teams::rendezvous::RendezvousTeam)
//! is the loop's team hook: at the first dynamics step with t ≥ T_rv it ends every member when all
//! are within the rendezvous proximity of the point (their summaries then say `finished`);
//! otherwise they fly on (loitering at the goal) and are not finished.
//!
//! Collision avoidance between members is the loop's (§8.1.4: each vehicle's PTEM copy carries a
//! Gaussian per other vehicle when the map has `collision`), seen by the tracker like any term.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Virtual-target tracking** ([Z] §9.1):
//!   - The VT leaves the UAV's *initial* position at t = 0 at `cruise_mps` on the straight line,
//!     ψ_VT = atan2(y_g − y_0, x_g − x_0), and stops at the goal ([resolution] of §1.7).
//!   - The Ch. 7 tracker ([`GradientTracker`](crate::GradientTracker), Eq. 7.1–7.31) pursues the VT's true state (no
//!     estimator; the vehicle's `estimator` is ignored): LOS (7.2–7.3) at r_VT(k), D_p (7.5) at
//!     the exact r_VT(k+1) (so it stops at the goal too), V̂_t = the VT speed, 0 once stopped
//!     (HDC opens to 180°, §7.1.5). r_p is the block's `proximity`.
//!   - Recorded: the VT position in the target-estimate columns (via
//!     [`Strategy::virtual_target`](crate::Strategy::virtual_target)); decisions carry vt_x_m, vt_y_m, vt_heading_deg,
//!     vt_speed_mps, vt_arrived before the tracker's factors; `time_in_proximity_s` is the time
//!     inside r_p of the VT.
//!   - `finished()`: after the VT has reached the goal, the first dynamics step with the UAV
//!     within r_p of the goal; the vehicle then stops being flown.

use crate::estimation::TargetEstimate;
use crate::guidance::gradient::{GradientTracker, TrackInput};
use crate::guidance::{Context, Strategy, Update, route};
use crate::plan::{self, Vec2};
use crate::trajectory::{Factor, FactorValue};
use crate::world::ptem::Ptem;

/// A straight-line virtual target: leaves `origin` at `t0` at `speed` towards `goal` and stops
/// there; optionally by way of corners `via` (the rendezvous detour, see [`detour_corner`], or
/// the route around hard zones, see [`VirtualTargetStrategy::route_around`]).
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualTargetPath {
    pub origin: Vec2,
    /// The corners between `origin` and `goal`, in order (empty: the straight line).
    pub via: Vec<Vec2>,
    pub goal: Vec2,
    pub t0: f64,
    pub speed: f64,
    /// Total length of the legs.
    pub length: f64,
}

fn dist(a: Vec2, b: Vec2) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// atan2(y_b − y_a, x_b − x_a); 0 when a = b.
fn bearing(a: Vec2, b: Vec2) -> f64 {
    if a == b {
        0.0
    } else {
        libm::atan2(b[1] - a[1], b[0] - a[0])
    }
}

impl VirtualTargetPath {
    /// The straight line of §1.7: ψ_VT = atan2(y_g − y_0, x_g − x_0).
    pub fn new(origin: Vec2, goal: Vec2, t0: f64, speed: f64) -> VirtualTargetPath {
        Self::with_corners(origin, vec![], goal, t0, speed)
    }

    /// Two straight legs, `origin` → `via` → `goal`.
    pub fn with_corner(
        origin: Vec2,
        via: Vec2,
        goal: Vec2,
        t0: f64,
        speed: f64,
    ) -> VirtualTargetPath {
        Self::with_corners(origin, vec![via], goal, t0, speed)
    }

    /// Straight legs `origin` → `via[0]` → … → `goal`.
    pub fn with_corners(
        origin: Vec2,
        via: Vec<Vec2>,
        goal: Vec2,
        t0: f64,
        speed: f64,
    ) -> VirtualTargetPath {
        let mut length = 0.0;
        let mut p = origin;
        for &q in via.iter().chain(std::iter::once(&goal)) {
            length += dist(p, q);
            p = q;
        }
        VirtualTargetPath {
            origin,
            via,
            goal,
            t0,
            speed: speed.max(0.0),
            length,
        }
    }

    /// Distance travelled along the path by `t`: min(V (t − t0), L), never negative.
    pub fn travelled(&self, t: f64) -> f64 {
        (self.speed * (t - self.t0).max(0.0)).min(self.length)
    }

    /// (start of the leg, end of the leg, distance into it) at arc length `s`.
    fn leg(&self, s: f64) -> (Vec2, Vec2, f64) {
        let mut a = self.origin;
        let mut into = s;
        for &c in &self.via {
            let l = dist(a, c);
            if into < l {
                return (a, c, into);
            }
            into -= l;
            a = c;
        }
        (a, self.goal, into)
    }

    /// r_VT(t).
    pub fn position(&self, t: f64) -> Vec2 {
        let s = self.travelled(t);
        if s >= self.length {
            return self.goal;
        }
        let (a, b, u) = self.leg(s);
        let (sn, cs) = libm::sincos(bearing(a, b));
        [a[0] + u * cs, a[1] + u * sn]
    }

    /// ψ_VT(t): the bearing of the current leg (of the last leg once arrived).
    pub fn heading(&self, t: f64) -> f64 {
        let (a, b, _) = self.leg(self.travelled(t));
        bearing(a, b)
    }

    /// When the VT reaches the goal (∞ if it never moves and is not there).
    pub fn arrival_s(&self) -> f64 {
        if self.length == 0.0 {
            self.t0
        } else if self.speed > 0.0 {
            self.t0 + self.length / self.speed
        } else {
            f64::INFINITY
        }
    }

    pub fn arrived(&self, t: f64) -> bool {
        self.travelled(t) >= self.length
    }

    /// The VT's true speed at `t`: `speed` while moving, 0 once at the goal.
    pub fn speed_at(&self, t: f64) -> f64 {
        if self.arrived(t) { 0.0 } else { self.speed }
    }

    /// The true state at `t`, as a target estimate (recorded in the target-estimate columns).
    pub fn state(&self, t: f64) -> TargetEstimate {
        TargetEstimate {
            t_s: t,
            p: self.position(t),
            heading: self.heading(t),
            speed: self.speed_at(t),
        }
    }

    /// What the Ch. 7 tracker pursues: LOS to r_VT(k), disk D_p of radius `r_p` at the exact
    /// r_VT(k+1) = r_VT(t + Ts), the VT's heading and speed.
    pub fn track_input(&self, t: f64, ts: f64, r_p: f64) -> TrackInput {
        TrackInput {
            centre: self.position(t + ts),
            radius: r_p,
            los_point: self.position(t),
            heading: self.heading(t),
            speed: self.speed_at(t),
        }
    }
}

/// The corners of the two-leg detour of total length `l` from `p` to `g` (the isosceles
/// triangle over p–g: apex on the perpendicular bisector at height √((l/2)² − (d/2)²)), left
/// (counter-clockwise of p → g) first. `None` if l ≤ d.
pub fn detour_corner(p: Vec2, g: Vec2, l: f64) -> Option<[Vec2; 2]> {
    let d = dist(p, g);
    if !(l > d) || d == 0.0 {
        return None;
    }
    let h = ((0.5 * l).powi(2) - (0.5 * d).powi(2)).sqrt();
    let m = [0.5 * (p[0] + g[0]), 0.5 * (p[1] + g[1])];
    let n = [-(g[1] - p[1]) / d, (g[0] - p[0]) / d];
    Some([
        [m[0] + h * n[0], m[1] + h * n[1]],
        [m[0] - h * n[0], m[1] - h * n[1]],
    ])
}

/// V_VT = |r_g − r| / (T_rv − t) (§1.7 [resolution]); `None` at or after T_rv.
pub fn required_speed(p: Vec2, goal: Vec2, t: f64, t_rv: f64) -> Option<f64> {
    let left = t_rv - t;
    (left > 0.0).then(|| (goal[0] - p[0]).hypot(goal[1] - p[1]) / left)
}

/// The team context a rendezvous member's strategy is built with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RendezvousPlan {
    pub at_m: Vec2,
    /// T_rv.
    pub time_s: f64,
    /// T_u.
    pub replan_s: f64,
    /// Vmax of the member: V_VT is clipped to it.
    pub speed_max_mps: f64,
    /// Vmin of the member.
    pub speed_min_mps: f64,
    /// What a V_VT below Vmin does.
    pub below_vmin: BelowVmin,
}

/// What a rendezvous member's VT does when the required speed is below Vmin (Z-15).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BelowVmin {
    /// Keep the straight line at V_VT < Vmin; the UAV loiters about the VT.
    Loiter,
    /// Fly two straight legs of total length Vmin·(T_rv − t) at Vmin, corner on the side of the
    /// line with the lower f (left on a tie), so the UAV can follow at a speed it can fly.
    #[default]
    Detour,
}

/// The Ch. 9 strategy: the Ch. 7 tracker pursuing a straight-line virtual target, alone
/// (trajectory planning) or re-planned for a rendezvous.
#[derive(Debug, Clone)]
pub struct VirtualTargetStrategy {
    goal: Vec2,
    proximity_m: f64,
    tracker: GradientTracker,
    path: VirtualTargetPath,
    rendezvous: Option<RendezvousPlan>,
    /// Index of the next re-plan (at k·T_u).
    next_replan: u64,
    finished: bool,
    /// The hard zones and the area the VT's path is routed around (see [`Self::route_around`]).
    zones: Option<(std::sync::Arc<[plan::Zone]>, plan::Area)>,
    /// Whether updates carry their factors ([`Strategy::set_explain`]).
    explain: bool,
}

impl VirtualTargetStrategy {
    /// Trajectory planning: the VT leaves `start` at t = 0 at the cruise speed.
    pub fn new(start: Vec2, vt: &plan::VirtualTarget) -> VirtualTargetStrategy {
        VirtualTargetStrategy {
            goal: vt.goal_m,
            proximity_m: vt.proximity_m,
            tracker: GradientTracker::new(vt.tracker.clone()),
            path: VirtualTargetPath::new(start, vt.goal_m, 0.0, vt.cruise_mps),
            rendezvous: None,
            next_replan: 0,
            finished: false,
            zones: None,
            explain: true,
        }
    }

    /// The corners of the shortest route from `from` to `to` around the zones that matter for
    /// a leg starting at `t` at `speed` ([`route::plan_route`]); empty when the straight line
    /// is clear, there are no zones, or no route exists (the guard then keeps the vehicle out).
    fn corners(&self, from: Vec2, to: Vec2, t: f64, speed: f64) -> Vec<Vec2> {
        let Some((zs, area)) = &self.zones else {
            return vec![];
        };
        let ids = route::considered(zs, from, to, t, speed);
        let z: Vec<&plan::Zone> = ids.iter().map(|&i| &zs[i]).collect();
        match route::plan_route(&z, area, from, to) {
            Some(mut r) => {
                r.points.pop(); // the last point is `to`
                r.points
            }
            None => vec![],
        }
    }

    /// A rendezvous member: the goal is the rendezvous point, the VT is planned at t = 0 and
    /// every T_u by [`required_speed`]; the tracker gains and r_p are the vehicle's own.
    pub fn rendezvous(
        start: Vec2,
        vt: &plan::VirtualTarget,
        rv: RendezvousPlan,
    ) -> VirtualTargetStrategy {
        let mut s = VirtualTargetStrategy::new(start, vt);
        s.goal = rv.at_m;
        s.rendezvous = Some(rv);
        s.replan(start, 0.0, None); // re-done at the first update, with the map
        s.next_replan = 0;
        s
    }

    pub fn path(&self) -> &VirtualTargetPath {
        &self.path
    }

    pub fn tracker(&self) -> &GradientTracker {
        &self.tracker
    }

    /// Re-plan from `p` at `t` (rendezvous only); returns (V_required, V_VT).
    fn replan(&mut self, p: Vec2, t: f64, ptem: Option<&Ptem>) -> Option<(f64, f64)> {
        let rv = self.rendezvous?;
        let mut v_req = required_speed(p, rv.at_m, t, rv.time_s)?;
        let via = self.corners(p, rv.at_m, t, rv.speed_max_mps);
        if !via.is_empty() {
            // Around the zones the VT must cover the route's length by T_rv.
            let routed = VirtualTargetPath::with_corners(p, via.clone(), rv.at_m, t, 1.0);
            v_req = routed.length / (rv.time_s - t);
        }
        let v = v_req.min(rv.speed_max_mps);
        self.path = VirtualTargetPath::with_corners(p, via, rv.at_m, t, v);
        if v < rv.speed_min_mps
            && self.path.via.is_empty()
            && rv.below_vmin == BelowVmin::Detour
            && let Some([left, right]) =
                detour_corner(p, rv.at_m, rv.speed_min_mps * (rv.time_s - t))
        {
            let f = |c: Vec2| ptem.map_or(0.0, |m| m.value(c, t));
            let via = if f(right) < f(left) { right } else { left };
            self.path = VirtualTargetPath::with_corner(p, via, rv.at_m, t, rv.speed_min_mps);
            return Some((v_req, rv.speed_min_mps));
        }
        Some((v_req, v))
    }
}

impl Strategy for VirtualTargetStrategy {
    fn name(&self) -> &'static str {
        "virtual-target"
    }

    fn update(&mut self, ctx: &Context<'_>) -> Update {
        let mut extra: Vec<Factor> = Vec::new();
        if let Some(rv) = self.rendezvous {
            let due = self.next_replan as f64 * rv.replan_s;
            if ctx.t >= due - 1e-9 * due.max(1.0) {
                self.next_replan = (ctx.t / rv.replan_s + 1e-9).floor() as u64 + 1;
                if let Some((v_req, _)) = self.replan(ctx.state.p, ctx.t, Some(ctx.ptem))
                    && self.explain
                {
                    extra.push(("vt_replanned", "yes".into()));
                    extra.push(("vt_required_mps", FactorValue::fixed(v_req, 6)));
                    let clip = if v_req > rv.speed_max_mps {
                        "vmax"
                    } else if v_req < rv.speed_min_mps {
                        if !self.path.via.is_empty() {
                            "below-vmin-detour"
                        } else {
                            "below-vmin"
                        }
                    } else {
                        "none"
                    };
                    extra.push(("vt_speed_clip", clip.into()));
                }
            }
        }
        let input = self.path.track_input(ctx.t, ctx.ts, self.proximity_m);
        let a = self.tracker.analyse(ctx, Some(&input));
        let mut up = a.to_update_explained(self.explain);
        if !self.explain {
            return up;
        }
        let vt = self.path.state(ctx.t);
        let mut f: Vec<Factor> = vec![
            ("vt_x_m", FactorValue::fixed(vt.p[0], 3)),
            ("vt_y_m", FactorValue::fixed(vt.p[1], 3)),
            ("vt_heading_deg", FactorValue::deg(vt.heading, 4)),
            ("vt_speed_mps", FactorValue::fixed(vt.speed, 6)),
            (
                "vt_arrived",
                if self.path.arrived(ctx.t) {
                    "yes"
                } else {
                    "no"
                }
                .into(),
            ),
        ];
        f.extend(extra);
        f.extend(up.factors);
        up.factors = f;
        up
    }

    fn observe(&mut self, t: f64, p: [f64; 2]) {
        if self.rendezvous.is_none()
            && self.path.arrived(t)
            && (p[0] - self.goal[0]).hypot(p[1] - self.goal[1]) <= self.proximity_m
        {
            self.finished = true;
        }
    }

    fn finished(&self) -> bool {
        self.finished
    }

    fn set_explain(&mut self, explain: bool) {
        self.explain = explain;
    }

    fn proximity_m(&self) -> Option<f64> {
        Some(self.proximity_m)
    }

    fn virtual_target(&self, t: f64) -> Option<TargetEstimate> {
        Some(self.path.state(t))
    }

    fn virtual_target_position(&self, t: f64) -> Option<[f64; 2]> {
        Some(self.path.position(t))
    }

    /// Virtual-target re-planning around the hard zones: the VT's straight line (§9.1) becomes
    /// the shortest route around the zones that matter for the leg ([`route`]), flown at the
    /// same cruise speed, so the tracker pursues a target that never enters a margin; a
    /// rendezvous re-plan routes the same way and sets V_VT from the route's length (the
    /// source's |r_g − r| / (T_rv − t) is the length of the straight route). Without zones in
    /// the way the path is the source's straight line, bit for bit.
    fn route_around(&mut self, zones: &[plan::Zone], area: plan::Area) {
        if zones.is_empty() {
            return;
        }
        self.zones = Some((zones.into(), area));
        if self.rendezvous.is_none() {
            let p = &self.path;
            let via = self.corners(p.origin, p.goal, p.t0, p.speed);
            self.path = VirtualTargetPath::with_corners(p.origin, via, p.goal, p.t0, p.speed);
        }
    }
}
