//! Hard constraints every strategy obeys: the active hard zones with their stand-off margins,
//! the mission area as a geofence, and the intruders the vehicle senses. The map-blind Ch. 4
//! baselines SCH and SIM are exempt (the compiler warns, W0601).
//!
//! **One filter behind every strategy.** A strategy proposes a command from its own logic (the
//! TPS cone search, the Ch. 6 search points, the Ch. 7 admissible heading range, the stand-off
//! vector field, a team's behaviour); the loop passes it through [`Guard::filter`] before the
//! admissible-range clamp of Eq. 4.1–4.10. The filter judges a candidate heading ψ by the path
//! the vehicle would fly over the look-ahead horizon `T`: a turn from its heading towards ψ at the
//! turn-rate limit (chords of at most 15°), then straight on, at the commanded speed. The horizon
//! is the time to turn about (π / turn rate) plus two guidance periods, so a vehicle always has
//! room to turn away before a margin. A candidate is **inadmissible** when that path
//! - comes within `margin` of a zone active at the time the path gets there (exact
//!   segment/shape distances through [`crate::world::zones`], parry underneath), or
//! - leaves the mission area within the first 2 Ts + 1/ω of it (room to react, then a turn
//!   radius to turn along the edge; the area is convex, so a chord is inside when its ends are).
//!
//! Among admissible candidates it also keeps the sensed intruders at least [`PROTECT_M`] away
//! (exact closest approach of the two straight-line motions on each chord, the intruder
//! extrapolated at its sensed velocity). Candidates are the proposed heading first, then 10°
//! steps alternating right before left (the rules-of-the-air turn to the right, and the order of
//! the CMOMMT threat filter this generalises) up to 180°. The first admissible candidate that
//! also clears the intruders is commanded; with none clearing the intruders, the admissible one
//! of the largest intruder clearance; with none admissible (the vehicle is already inside a
//! margin, or boxed in), the **escape heading**: straight out of the deepest violated margin
//! along the signed-distance gradient (the shortest way out), or towards the area's interior.
//! The filter's choice is recorded in the decision's factors (`guard`, `guard_deflection_deg`).
//!
//! **Sensing intruders** ([D] §2.2, the sizing of [`crate::vehicle::saa`]): an intruder is sensed at an
//! update when it is within the vehicle's sensor range and within ±110° azimuth of its heading
//! (ASTM F2411's field of regard); the sensor then gives its position and velocity. A vehicle
//! without a sensor senses no traffic. The avoidance starts as soon as a sensed intruder's
//! predicted closest approach over the horizon is below [`PROTECT_M`]: well beyond the Eq. D-8
//! detection range the INDECT sizing asks for when the sensor range allows it.
//!
//! Cost: zones are culled by a bounding circle against the disk the look-ahead can reach, so
//! an update far from every zone costs one distance per zone; a zone within reach is tested
//! exactly only on the chords that come within its bounding circle plus margin and buffer (a
//! chord beyond it adds a non-negative slack, which changes no decision); see
//! `docs/benchmarks.md`.

use crate::plan::{self, Zone};
use crate::vehicle::{Command, State, wrap_pi};
use crate::world::zones;

/// Half-width of the sense-and-avoid field of regard in azimuth ([D] §2.2: ±110°).
pub const FIELD_OF_REGARD_RAD: f64 = 110.0 * std::f64::consts::PI / 180.0;
/// Protection radius kept from a sensed intruder: twice the 500 ft NMAC bubble.
pub const PROTECT_M: f64 = 2.0 * plan::NMAC_M;
/// Candidate heading step.
const STEP_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// Largest turn per chord of the predicted arc.
const CHORD_RAD: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// A zone with its bounding circle (for culling).
#[derive(Debug, Clone)]
struct Obstacle {
    zone: Zone,
    centre: [f64; 2],
    /// Radius of the shape's bounding circle plus the margin.
    reach: f64,
}

/// Whether the zone is active at some time in [t0, t1].
fn active_during(z: &Zone, t0: f64, t1: f64) -> bool {
    z.active.is_none_or(|w| w.start_s <= t1 && w.end_s >= t0)
}

/// Distance from p to the segment [a, b].
fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let s = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - s * dx).hypot(p[1] - a[1] - s * dy)
}

/// Distance inside the area's edge (negative outside).
fn inside_distance(a: &plan::Area, p: [f64; 2]) -> f64 {
    (p[0] - a.x_min_m)
        .min(a.x_max_m - p[0])
        .min(p[1] - a.y_min_m)
        .min(a.y_max_m - p[1])
}

fn bounding(shape: &plan::Shape) -> ([f64; 2], f64) {
    match shape {
        plan::Shape::Circle { center_m, radius_m } => (*center_m, *radius_m),
        plan::Shape::Polygon { vertices_m } => {
            let n = vertices_m.len().max(1) as f64;
            let c = vertices_m
                .iter()
                .fold([0.0, 0.0], |a, v| [a[0] + v[0] / n, a[1] + v[1] / n]);
            let r = vertices_m
                .iter()
                .map(|v| (v[0] - c[0]).hypot(v[1] - c[1]))
                .fold(0.0, f64::max);
            (c, r)
        }
    }
}

/// What the vehicle's sensor gives of an intruder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    pub p: [f64; 2],
    pub v: [f64; 2],
}

/// The hard constraints of one vehicle.
#[derive(Debug, Clone)]
pub struct Guard {
    obstacles: Vec<Obstacle>,
    area: plan::Area,
    sensor: Option<plan::Sensor>,
    turn_rate: f64,
    /// Kept beyond every margin for what the look-ahead does not model (see [`Guard::new`]).
    buffer: f64,
    sensed: Vec<Sensed>,
}

/// The result of judging one candidate heading.
#[derive(Debug, Clone, Copy)]
struct Judged {
    /// Least distance beyond every zone margin and inside the area along the path (negative:
    /// inadmissible).
    slack: f64,
    /// Least distance to a sensed intruder minus [`PROTECT_M`] (∞ without any).
    clearance: f64,
}

impl Guard {
    /// The guard of vehicle `v` in `plan`.
    pub fn new(plan: &plan::Plan, v: &plan::Vehicle) -> Guard {
        Guard {
            obstacles: plan
                .map
                .zones
                .iter()
                .map(|z| {
                    let (centre, r) = bounding(&z.shape);
                    Obstacle {
                        zone: z.clone(),
                        centre,
                        reach: r + z.margin_m,
                    }
                })
                .collect(),
            area: plan.area,
            sensor: v.sensor,
            turn_rate: v.limits.turn_rate_radps.max(1e-6),
            // The look-ahead turns at once at the turn-rate limit; the vehicle lags its heading
            // command by τ_ψ: the distance flown in that time at the top speed (plus 5 m for the
            // chords) is kept beyond the margin. Measured on the generated missions of
            // `cli/tests/zones`: without it vehicles entered margins by up to 15 m.
            buffer: v.limits.speed_max_mps * v.response.heading_tau_s + 5.0,
            sensed: vec![],
        }
    }

    /// Whether there is anything to keep clear of.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty() && self.sensed.is_empty()
    }

    /// The look-ahead horizon at guidance period `ts`.
    pub fn horizon_s(&self, ts: f64) -> f64 {
        std::f64::consts::PI / self.turn_rate + 2.0 * ts
    }

    /// Sense the intruders (true states) from `own` at `t`: keeps those within the sensor's
    /// range and field of regard.
    pub fn sense(&mut self, own: &State, intruders: &[State]) {
        self.sensed.clear();
        let Some(sensor) = self.sensor else { return };
        for s in intruders {
            let (dx, dy) = (s.p[0] - own.p[0], s.p[1] - own.p[1]);
            if dx.hypot(dy) > sensor.range_m {
                continue;
            }
            if wrap_pi(dy.atan2(dx) - own.heading).abs() > FIELD_OF_REGARD_RAD {
                continue;
            }
            let (sn, cs) = libm::sincos(s.heading);
            self.sensed.push(Sensed {
                p: s.p,
                v: [s.speed * cs, s.speed * sn],
            });
        }
    }

    /// The intruders sensed at the last [`Guard::sense`].
    pub fn sensed(&self) -> &[Sensed] {
        &self.sensed
    }

    /// The predicted path for heading `psi`: (time offset, point) at the chord ends.
    fn path(&self, st: &State, psi: f64, speed: f64, horizon: f64, out: &mut Vec<(f64, [f64; 2])>) {
        out.clear();
        out.push((0.0, st.p));
        let v = speed.max(1e-3);
        let turn = wrap_pi(psi - st.heading);
        let t_turn = (turn.abs() / self.turn_rate).min(horizon);
        let n = ((turn.abs() / CHORD_RAD).ceil() as usize).max(usize::from(t_turn > 0.0));
        let (mut p, mut h, mut t) = (st.p, st.heading, 0.0);
        if n > 0 {
            let dt = t_turn / n as f64;
            let dh = turn.signum() * self.turn_rate * dt;
            for _ in 0..n {
                // Chord of the arc: along the mean heading, of the chord's length.
                let chord = if dh == 0.0 {
                    v * dt
                } else {
                    2.0 * (v / self.turn_rate) * (0.5 * dh.abs()).sin()
                };
                let (sn, cs) = libm::sincos(h + 0.5 * dh);
                p = [p[0] + chord * cs, p[1] + chord * sn];
                h += dh;
                t += dt;
                out.push((t, p));
            }
        }
        if t < horizon {
            let (sn, cs) = libm::sincos(h);
            let l = v * (horizon - t);
            out.push((horizon, [p[0] + l * cs, p[1] + l * sn]));
        }
    }

    fn judge(&self, t: f64, ts: f64, path: &[(f64, [f64; 2])], near: &[&Obstacle]) -> Judged {
        // Slack: least distance beyond the zone margins, and inside the area's edge.
        // The area is judged over the first 2 Ts + 1/ω of the path (room to react, then a turn
        // radius ahead: a quarter turn keeps the vehicle inside), so that a waypoint near the
        // edge stays reachable; the zones over the whole horizon.
        let area_horizon = 2.0 * ts + 1.0 / self.turn_rate;
        let mut slack = f64::INFINITY;
        for w in path.windows(2) {
            let ((ta, a), (tb, b)) = (w[0], w[1]);
            slack = slack.min(inside_distance(&self.area, a));
            if tb > area_horizon {
                let u = ((area_horizon - ta) / (tb - ta)).clamp(0.0, 1.0);
                let q = [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])];
                slack = slack.min(inside_distance(&self.area, q));
                break;
            }
            slack = slack.min(inside_distance(&self.area, b));
        }
        for (k, w) in path.windows(2).enumerate() {
            let ((ta, a), (tb, b)) = (w[0], w[1]);
            for o in near {
                // Prefilter: the bounding circle's distance is a lower bound on the shape's; a
                // chord that keeps it beyond the margin and buffer adds a non-negative slack,
                // which changes no decision (only a negative slack and its value count).
                if point_segment(o.centre, a, b) - o.reach - self.buffer >= 0.0 {
                    continue;
                }
                if active_during(&o.zone, t + ta, t + tb) {
                    // The first chord is judged at its end: the start is common to every
                    // candidate, so a vehicle already inside the buffer prefers the headings
                    // that take it out.
                    let d = if k == 0 {
                        zones::distance(&o.zone.shape, b)
                    } else {
                        zones::segment_distance(&o.zone.shape, a, b)
                    };
                    slack = slack.min(d - o.zone.margin_m - self.buffer);
                }
            }
        }
        let mut clearance = f64::INFINITY;
        for s in &self.sensed {
            for w in path.windows(2) {
                let ((ta, a), (tb, b)) = (w[0], w[1]);
                let qa = [s.p[0] + s.v[0] * ta, s.p[1] + s.v[1] * ta];
                let qb = [s.p[0] + s.v[0] * tb, s.p[1] + s.v[1] * tb];
                let r0 = [a[0] - qa[0], a[1] - qa[1]];
                let dr = [b[0] - qb[0] - r0[0], b[1] - qb[1] - r0[1]];
                let dd = dr[0] * dr[0] + dr[1] * dr[1];
                let u = if dd > 0.0 {
                    (-(r0[0] * dr[0] + r0[1] * dr[1]) / dd).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let d = (r0[0] + u * dr[0]).hypot(r0[1] + u * dr[1]);
                clearance = clearance.min(d - PROTECT_M);
            }
        }
        Judged { slack, clearance }
    }

    /// The escape heading: out of the deepest violated zone margin along the signed-distance
    /// gradient, else towards the area's centre.
    fn escape(&self, t: f64, p: [f64; 2]) -> Option<f64> {
        let mut worst: Option<(f64, f64)> = None;
        for o in &self.obstacles {
            if !zones::is_active(&o.zone, t) {
                continue;
            }
            let sd = zones::signed_distance(&o.zone.shape, p);
            let depth = o.zone.margin_m - sd;
            if depth <= 0.0 || worst.is_some_and(|(d, _)| d >= depth) {
                continue;
            }
            // Gradient of the signed distance by central differences (1 m).
            let e = 1.0;
            let gx = zones::signed_distance(&o.zone.shape, [p[0] + e, p[1]])
                - zones::signed_distance(&o.zone.shape, [p[0] - e, p[1]]);
            let gy = zones::signed_distance(&o.zone.shape, [p[0], p[1] + e])
                - zones::signed_distance(&o.zone.shape, [p[0], p[1] - e]);
            if gx != 0.0 || gy != 0.0 {
                worst = Some((depth, gy.atan2(gx)));
            }
        }
        worst.map(|w| w.1).or_else(|| {
            (!self.area.contains(p)).then(|| {
                let c = [
                    0.5 * (self.area.x_min_m + self.area.x_max_m),
                    0.5 * (self.area.y_min_m + self.area.y_max_m),
                ];
                (c[1] - p[1]).atan2(c[0] - p[0])
            })
        })
    }

    /// Filter a strategy's command (see the module docs). Returns the command to clamp and fly,
    /// and the guard's reason when it changed the heading.
    pub fn filter(
        &self,
        t: f64,
        ts: f64,
        st: &State,
        cmd: Command,
    ) -> (Command, Option<&'static str>) {
        let horizon = self.horizon_s(ts);
        let reach = cmd.speed.max(st.speed).max(1e-3) * horizon;
        let near: Vec<&Obstacle> = self
            .obstacles
            .iter()
            .filter(|o| (o.centre[0] - st.p[0]).hypot(o.centre[1] - st.p[1]) <= o.reach + reach)
            .collect();
        let area_near = {
            let a = &self.area;
            st.p[0] - a.x_min_m < reach
                || a.x_max_m - st.p[0] < reach
                || st.p[1] - a.y_min_m < reach
                || a.y_max_m - st.p[1] < reach
        };
        if near.is_empty() && !area_near && self.sensed.is_empty() {
            return (cmd, None);
        }
        let mut path = Vec::with_capacity(16);
        // Best admissible by intruder clearance; best inadmissible by slack.
        let mut best: Option<(f64, f64)> = None;
        let mut least_bad: Option<(f64, f64)> = None;
        for k in 0..36i32 {
            // 0, −1, +1, −2, +2, …, −18: right before left, 180° once.
            let step = if k % 2 == 1 { -(k + 1) / 2 } else { k / 2 };
            let psi = wrap_pi(cmd.heading + step as f64 * STEP_RAD);
            self.path(st, psi, cmd.speed, horizon, &mut path);
            let j = self.judge(t, ts, &path, &near);
            if j.slack < 0.0 {
                if least_bad.is_none_or(|(s, _)| j.slack > s) {
                    least_bad = Some((j.slack, psi));
                }
                continue;
            }
            if j.clearance >= 0.0 {
                let why = match (k, self.sensed.is_empty()) {
                    (0, _) => None,
                    (_, true) => Some("keep-out"),
                    (_, false) => Some("avoid"),
                };
                return (
                    Command {
                        heading: psi,
                        ..cmd
                    },
                    why,
                );
            }
            if best.is_none_or(|(c, _)| j.clearance > c) {
                best = Some((j.clearance, psi));
            }
        }
        if let Some((_, psi)) = best {
            return (
                Command {
                    heading: psi,
                    ..cmd
                },
                Some("avoid"),
            );
        }
        // Nothing admissible: inside a margin (or outside the area) leave by the shortest way;
        // boxed in by the look-ahead only, take the heading of the largest slack.
        match self.escape(t, st.p).or(least_bad.map(|b| b.1)) {
            Some(psi) => (
                Command {
                    heading: psi,
                    ..cmd
                },
                Some("escape"),
            ),
            None => (cmd, None),
        }
    }
}
