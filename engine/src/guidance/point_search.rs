//! Ch. 6 point-search target following ([Z] §6.1): the "old" algorithm of
//! Ch. 7's comparison.
//!
//! One update:
//! 1. Search arcs: N_s headings equally spaced over the HC cone [ψ_R, ψ_L] = [ψ_UAV ∓ ψmax],
//!    numbered from the right edge; arc 1 at radius V Δt (the "possible flying points",
//!    evaluated at t + Δt), arc 2 at 2 V Δt (the restricted-area search, at t + 2Δt; Z-8 c).
//! 2. HD cone (6.4) around the estimated target heading with the HDC of Eq. 6.3; the
//!    **Searchable** Heading Range = HC ∩ HD ([`searchable_heading_range`]; not Ch. 7's *safe*
//!    heading range, Z-11); the proximity cone of the headings whose ray enters the proximity
//!    circle (6.1) around the predicted target ([`proximity_cone`]).
//! 3. The decision tree of Fig. 6.8, cases 1–7, recorded as `case-N` with its factors:
//!    1 high risk → the sharpest turn to the lower-PTEM side at Vmin (6.6–6.7);
//!    2 low risk, remaining points in the circle → ψ_min-pr (6.8–6.9);
//!    3 low risk, none in the circle → ψ_cl (6.10–6.11);
//!    4 no risk, SHR points in the circle → ψ_min-pr over them (6.12–6.13);
//!    5 no risk, SHR meets the proximity cone → ψ_cl with the 5-point look-ahead and V_req
//!    (6.14–6.15);
//!    6 no risk, heading away → ψ_cl (6.16–6.17);
//!    7 HC and HD cones disjoint → the HC edge nearest the target heading, Eq. 6.18 at a 180° tie
//!    (6.18–6.19, Z-8 h).
//! 4. Speed: clip(V̂_t) (or V_req, Vmin, the current speed) into [Vmin, Vmax] and the
//!    acceleration range of the update (Eq. 4.1–4.10).
//!
//! The target position steered at is the prediction for the next computation,
//! r̂_t(k+1) = r̂_t(k) + Δt V̂_t u(ψ̂_t): with the §5.1 estimator this is exactly its own dead
//! reckoning (5.14–5.15) over one period; with any other estimator the loop's estimate is
//! extrapolated the same way.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Point search** ([Z] §6.1, Fig. 6.8):
//!   - Arc 1 at V·Δt evaluated at t + Δt, arc 2 at 2V·Δt at t + 2Δt (Z-8 c); N_s headings over
//!     the closed HC cone including both edges (N_s ≥ 2), right edge first.
//!   - "In the proximity circle" is "some admissible arc-1 points inside it" (Z-8 d). Case 1
//!     compares the arc-1 points of the extreme headings (ψ_R when f_L ≥ f_R, Eq. 6.6).
//!   - The Searchable Heading Range's points are the arc points whose heading lies in HC ∩ HD;
//!     when the overlap falls between search points its boundary headings stand in.
//!   - Case 5: ψ_cl is the arc-1 point of the HC cone nearest r̂_t(k+1); the look-ahead is 5
//!     points at j·V·Δt, j = 2..6, each at t + jΔt; V_req = y_L1/Δt along ψ_cl (the chord
//!     midpoint over Δt if the UAV is already inside, the along-track distance if the ray
//!     misses). Look-ahead blocked: the HC edge on ψ_cl's side (ψ_LOS's if ψ_cl = ψ_UAV) at the
//!     current speed (Z-8 e).
//!   - Case 7 follows the text (nearest HC edge to the target heading), Eq. 6.18 for the 180°
//!     tie (Z-8 h). Every speed is clipped into [Vmin, Vmax] and the update's acceleration range.
//!   - No estimate yet: case 1 if high risk, else the remaining heading nearest the current one.
//!   - Hard zones (not in the source): where the straight way to r̂_t(k+1) crosses a zone's
//!     margin, the tree steers for the next point of the route around the zones
//!     ([`crate::guidance::route::Pursuit::towards`]) as if the target were there, heading along
//!     the route; factors `detour_via_m`, `detour_length_m`. Unchanged where the way is clear.

use crate::estimation::TargetEstimate;
use crate::guidance::angle::{AngleInterval, AngleSet, clamp_turn};
use crate::guidance::gradient::{chord, predict};
use crate::guidance::route::Pursuit;
use crate::guidance::{Context, Strategy, Update};
use crate::plan;
use crate::trajectory::{Factor, FactorValue};
use crate::vehicle::{Command, Limits, wrap_pi};
use std::f64::consts::PI;

/// ψ_HDC of Eq. 6.3: ψ* at or above V_thres, linear to π as V_est → 0.
pub fn hdc_ch6(v_est: f64, psi_star: f64, v_thres: f64) -> f64 {
    if v_est >= v_thres || v_thres <= 0.0 {
        psi_star
    } else {
        (psi_star - PI) / v_thres * v_est.max(0.0) + PI
    }
}

/// The Searchable Heading Range of Ch. 6 (Z-11): HC cone ∩ HD cone.
pub fn searchable_heading_range(
    psi_uav: f64,
    psi_max: f64,
    psi_target: f64,
    psi_hdc: f64,
) -> AngleSet {
    AngleInterval::centered(psi_uav, psi_max)
        .to_set()
        .intersect_arc(AngleInterval::centered(psi_target, psi_hdc))
}

/// The proximity cone: headings from `r` whose ray enters the circle C(centre, r_p);
/// [ψ_LOS ∓ asin(r_p/d)] for d > r_p, every heading inside the circle.
pub fn proximity_cone(r: [f64; 2], centre: [f64; 2], r_p: f64) -> AngleSet {
    let (dx, dy) = (centre[0] - r[0], centre[1] - r[1]);
    let d = dx.hypot(dy);
    if d <= r_p {
        AngleSet::full()
    } else {
        AngleInterval::centered(libm::atan2(dy, dx), libm::asin(r_p / d)).to_set()
    }
}

/// One search heading and its two arc points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchPoint {
    pub heading: f64,
    /// Arc-1 point (V Δt) and its PTEM at t + Δt, per m².
    pub p1: [f64; 2],
    pub f1: f64,
    /// Arc-2 point (2 V Δt) and its PTEM at t + 2Δt.
    pub p2: [f64; 2],
    pub f2: f64,
}

/// The Ch. 6 strategy.
#[derive(Debug, Clone)]
pub struct PointSearchStrategy {
    target: String,
    proximity_m: f64,
    hdc_rad: f64,
    v_thres: f64,
    n_s: usize,
    /// The way around the hard zones to the target ([`Pursuit`]); `None` without zones.
    pursuit: Option<Pursuit>,
}

fn deg(a: f64) -> FactorValue<'static> {
    FactorValue::deg(a, 4)
}

impl PointSearchStrategy {
    pub fn new(p: &plan::PointSearch) -> PointSearchStrategy {
        PointSearchStrategy {
            target: p.target.clone(),
            proximity_m: p.proximity_m,
            hdc_rad: p.hdc_rad,
            v_thres: p.v_thres_mps,
            n_s: (p.search_points as usize).max(2),
            pursuit: None,
        }
    }

    /// The N_s search points of this update (right edge first).
    pub fn search_points(&self, ctx: &Context<'_>) -> Vec<SearchPoint> {
        let adm = ctx.limits.admissible(ctx.state.speed, ctx.ts);
        let (r, psi_u, v, dt) = (ctx.state.p, ctx.state.heading, ctx.state.speed, ctx.ts);
        let ptem = ctx.ptem;
        let eps = 1e-9 * ptem.fmax.unwrap_or(ptem.fr).min(ptem.fr);
        let s1 = ptem.snapshot_with_cutoff(ctx.t + dt, eps);
        let s2 = ptem.snapshot_with_cutoff(ctx.t + 2.0 * dt, eps);
        (0..self.n_s)
            .map(|i| {
                let heading = wrap_pi(
                    psi_u - adm.psi_max + 2.0 * adm.psi_max * i as f64 / (self.n_s - 1) as f64,
                );
                let p1 = predict(r, heading, v, dt);
                let p2 = predict(r, heading, v, 2.0 * dt);
                SearchPoint {
                    heading,
                    p1,
                    f1: s1.value(p1),
                    p2,
                    f2: s2.value(p2),
                }
            })
            .collect()
    }
}

impl Strategy for PointSearchStrategy {
    fn name(&self) -> &'static str {
        "point-search"
    }
    fn tracked_target(&self) -> Option<&str> {
        Some(&self.target)
    }
    fn proximity_m(&self) -> Option<f64> {
        Some(self.proximity_m)
    }

    fn route_around(&mut self, zones: &[plan::Zone], area: plan::Area) {
        self.pursuit = Pursuit::new(zones, area);
    }

    fn update(&mut self, ctx: &Context<'_>) -> Update {
        let adm = ctx.limits.admissible(ctx.state.speed, ctx.ts);
        let (psi_u, v_u, dt) = (ctx.state.heading, ctx.state.speed, ctx.ts);
        let fr = ctx.ptem.fr;
        let clip = |v: f64| crate::vehicle::clamp_or_nan(v, adm.v_lower, adm.v_upper);
        let pts = self.search_points(ctx);
        let (right, left) = (pts[0], pts[pts.len() - 1]);
        let n_risk = pts.iter().filter(|p| p.f2 >= fr).count();
        let mut factors: Vec<Factor> = Vec::with_capacity(16);
        let risk = if n_risk == pts.len() {
            "high"
        } else if n_risk > 0 {
            "low"
        } else {
            "none"
        };
        factors.push(("risk", risk.into()));
        factors.push(("arc2_in_Ar", FactorValue::ratio(n_risk, pts.len())));
        let done = |case: &str, heading: f64, speed: f64, factors: Vec<Factor>| {
            explained(case, heading, speed, factors, psi_u, adm.psi_max)
        };

        // Case 1 (6.6–6.7): all arc-2 points restricted: sharpest turn to the lower-PTEM side,
        // compared at the arc-1 extremes, at the slowest speed.
        if n_risk == pts.len() {
            let heading = if left.f1 >= right.f1 {
                right.heading
            } else {
                left.heading
            };
            factors.push(("f_R_per_km2", FactorValue::fixed(right.f1 * 1e6, 6)));
            factors.push(("f_L_per_km2", FactorValue::fixed(left.f1 * 1e6, 6)));
            return done("case-1", heading, clip(ctx.limits.speed_min_mps), factors);
        }
        let remaining: Vec<SearchPoint> = pts.iter().copied().filter(|p| p.f2 < fr).collect();

        let Some(est) = ctx.target else {
            // No estimate yet: keep the heading (or the nearest remaining one) and the speed.
            let heading = remaining
                .iter()
                .min_by(|a, b| {
                    wrap_pi(a.heading - psi_u)
                        .abs()
                        .total_cmp(&wrap_pi(b.heading - psi_u).abs())
                })
                .map_or(psi_u, |p| p.heading);
            return done("no-estimate", heading, clip(v_u), factors);
        };
        let mut c = predict(est.p, est.heading, est.speed, dt);
        let mut est = est;
        // Hard zones between the vehicle and r̂_t(k+1) (the target may drive over them): the
        // decision tree below steers for the next point of the route around them instead, as
        // if the target were there heading away along the route (so its HD cone and proximity
        // circle lead along it); the source's tree is unchanged when the way is clear.
        if let Some(pu) = self.pursuit.as_mut() {
            let r = ctx.state.p;
            let horizon = 2.0 * (c[0] - r[0]).hypot(c[1] - r[1]) / v_u.max(1.0);
            if let Some(d) = pu.towards(ctx.t, r, c, horizon, v_u * dt) {
                factors.push(("detour_via_m", FactorValue::point(d.via, 0)));
                factors.push(("detour_length_m", FactorValue::fixed(d.length_m, 0)));
                est.heading = libm::atan2(d.via[1] - r[1], d.via[0] - r[0]);
                c = d.via;
            }
        }
        let r_p = self.proximity_m;
        let v_est = clip(est.speed);
        factors.push(("v_est_mps", FactorValue::fixed(est.speed, 6)));

        if n_risk > 0 {
            let in_circle: Vec<SearchPoint> = remaining
                .iter()
                .copied()
                .filter(|p| dist(p, c) <= r_p)
                .collect();
            factors.push(("remaining", FactorValue::count(remaining.len())));
            factors.push(("remaining_in_circle", FactorValue::count(in_circle.len())));
            if let Some(p) = min_f(&in_circle) {
                return done("case-2", p.heading, v_est, factors); // (6.8)–(6.9)
            }
            let p = closest(&remaining, c).expect("low risk leaves a point");
            return done("case-3", p.heading, v_est, factors); // (6.10)–(6.11)
        }
        self.without_risk(ctx, &pts, est, c, factors)
    }
}

/// The update's command, the heading clamped to ψmax about `psi_u`, with its explanation.
fn explained(
    case: &str,
    heading: f64,
    speed: f64,
    mut factors: Vec<Factor>,
    psi_u: f64,
    psi_max: f64,
) -> Update {
    factors.push(("psi_cmd_deg", deg(heading)));
    Update {
        command: Command {
            heading: clamp_turn(psi_u, heading, psi_max),
            speed,
        },
        state: case.into(),
        factors,
    }
}

/// Distance of a search point's arc-1 point from `c`.
fn dist(p: &SearchPoint, c: [f64; 2]) -> f64 {
    (p.p1[0] - c[0]).hypot(p.p1[1] - c[1])
}

/// The point of least arc-1 PTEM.
fn min_f(v: &[SearchPoint]) -> Option<SearchPoint> {
    v.iter().copied().min_by(|a, b| a.f1.total_cmp(&b.f1))
}

/// The point whose arc-1 point is nearest `c`.
fn closest(v: &[SearchPoint], c: [f64; 2]) -> Option<SearchPoint> {
    v.iter()
        .copied()
        .min_by(|a, b| dist(a, c).total_cmp(&dist(b, c)))
}

impl PointSearchStrategy {
    /// Cases 4–7, no arc-2 point restricted: the Searchable Heading Range, the proximity
    /// circle around `c` = r̂_t(k+1) and the look-ahead along ψ_cl.
    fn without_risk(
        &self,
        ctx: &Context<'_>,
        pts: &[SearchPoint],
        est: TargetEstimate,
        c: [f64; 2],
        mut factors: Vec<Factor>,
    ) -> Update {
        let adm = ctx.limits.admissible(ctx.state.speed, ctx.ts);
        let (r, psi_u, v_u, dt) = (ctx.state.p, ctx.state.heading, ctx.state.speed, ctx.ts);
        let fr = ctx.ptem.fr;
        let clip = |v: f64| crate::vehicle::clamp_or_nan(v, adm.v_lower, adm.v_upper);
        let (right, left) = (pts[0], pts[pts.len() - 1]);
        let done = |case: &str, heading: f64, speed: f64, factors: Vec<Factor>| {
            explained(case, heading, speed, factors, psi_u, adm.psi_max)
        };
        let r_p = self.proximity_m;
        let v_est = clip(est.speed);
        let psi_hdc = hdc_ch6(est.speed, self.hdc_rad, self.v_thres);
        let shr = searchable_heading_range(psi_u, adm.psi_max, est.heading, psi_hdc);
        factors.push(("psi_hdc_deg", deg(psi_hdc)));
        factors.push(("searchable_heading_range", shr.describe_value()));
        if shr.is_empty() {
            // Case 7: the HC edge nearest the target heading; at a 180° tie, Eq. 6.18.
            let (dr, dl) = (
                wrap_pi(right.heading - est.heading).abs(),
                wrap_pi(left.heading - est.heading).abs(),
            );
            let heading = if (dr - dl).abs() <= 1e-9 {
                if left.f1 >= right.f1 {
                    right.heading
                } else {
                    left.heading
                }
            } else if dr < dl {
                right.heading
            } else {
                left.heading
            };
            return done("case-7", heading, v_est, factors);
        }
        let mut shr_pts: Vec<SearchPoint> = pts
            .iter()
            .copied()
            .filter(|p| shr.contains(p.heading))
            .collect();
        if shr_pts.is_empty() {
            // The overlap falls between search points: its boundary headings stand in.
            let ptem = ctx.ptem;
            for (a, b) in shr.arcs() {
                for h in [a, b] {
                    let p1 = predict(r, h, v_u, dt);
                    let p2 = predict(r, h, v_u, 2.0 * dt);
                    shr_pts.push(SearchPoint {
                        heading: h,
                        p1,
                        f1: ptem.value(p1, ctx.t + dt),
                        p2,
                        f2: ptem.value(p2, ctx.t + 2.0 * dt),
                    });
                }
            }
        }
        let shr_in: Vec<SearchPoint> = shr_pts
            .iter()
            .copied()
            .filter(|p| dist(p, c) <= r_p)
            .collect();
        factors.push((
            "shr_in_circle",
            FactorValue::ratio(shr_in.len(), shr_pts.len()),
        ));
        if let Some(p) = min_f(&shr_in) {
            return done("case-4", p.heading, v_est, factors); // (6.12)–(6.13)
        }
        let pc = proximity_cone(r, c, r_p);
        let overlap = !shr.intersect(&pc).is_empty();
        factors.push(("proximity_cone", pc.describe_value()));
        let cl = closest(pts, c).expect("N_s ≥ 2");
        factors.push(("psi_cl_deg", deg(cl.heading)));
        if overlap {
            // Case 5 (6.14–6.15): 5 more points along ψ_cl, spaced V Δt.
            let ptem = ctx.ptem;
            let clear = (2..=6).all(|j| {
                ptem.value(
                    predict(r, cl.heading, v_u, j as f64 * dt),
                    ctx.t + j as f64 * dt,
                ) < fr
            });
            factors.push((
                "look_ahead_clear",
                if clear { "true" } else { "false" }.into(),
            ));
            if clear {
                let v_req = match chord(r, cl.heading, c, r_p) {
                    Some((y1, _)) if y1 > 0.0 => y1 / dt,
                    Some((y1, y2)) => (0.5 * (y1 + y2)).max(0.0) / dt,
                    None => {
                        let (_, yl) = crate::guidance::gradient::to_local(
                            [c[0] - r[0], c[1] - r[1]],
                            cl.heading,
                        );
                        yl.max(0.0) / dt
                    }
                };
                factors.push(("v_req_mps", FactorValue::fixed(v_req, 6)));
                return done("case-5", cl.heading, clip(v_req), factors);
            }
            // Not clear: the sharpest turn towards the target, holding the current speed.
            let side = {
                let d = wrap_pi(cl.heading - psi_u);
                if d != 0.0 {
                    d
                } else {
                    wrap_pi(libm::atan2(c[1] - r[1], c[0] - r[0]) - psi_u)
                }
            };
            let heading = if side < 0.0 {
                right.heading
            } else {
                left.heading
            };
            return done("case-5", heading, clip(v_u), factors);
        }
        done("case-6", cl.heading, v_est, factors) // (6.16)–(6.17)
    }
}
