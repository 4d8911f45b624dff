//! Target motion ([Z] Ch. 5–7 target laws, or timed waypoints).
//!
//! Laws: `speed(t)` and `heading(t)` are the compiled [`plan::Expr`]s of the phase in force;
//! the position integrates them with the midpoint rule at the dynamics step. Floors and holds
//! (readings Z-8, Z-13 of `docs/algorithms.md`) are resolved as: the speed is floored at 0 (caps and other floors
//! are written into the expressions with `min`/`max`/`clamp`), and **the heading is frozen while
//! the speed is 0** (a stopped target keeps the heading it stopped with).
//! Waypoints: linear between timed points, holding the last; heading is that of the current leg.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Targets**: speed floored at 0, heading frozen while stopped (Z-8, Z-13).

use crate::plan::{self, TargetMotion};
use crate::vehicle::{State, wrap_pi};

/// A target being flown.
#[derive(Debug, Clone)]
pub struct TargetSim {
    pub name: String,
    motion: TargetMotion,
    pub state: State,
}

fn phase_at(phases: &[plan::LawPhase], t: f64) -> Option<&plan::LawPhase> {
    phases
        .iter()
        .rev()
        .find(|p| p.from_s <= t)
        .or(phases.first())
}

impl TargetSim {
    pub fn new(target: &plan::Target) -> TargetSim {
        let mut s = TargetSim {
            name: target.name.clone(),
            motion: target.motion.clone(),
            state: State {
                p: target.start_m,
                heading: 0.0,
                speed: 0.0,
            },
        };
        let (h, v) = s.laws(0.0, 0.0);
        s.state.heading = h;
        s.state.speed = v;
        s
    }

    /// Heading and speed at t (the heading held at `prev_heading` while stopped).
    fn laws(&self, t: f64, prev_heading: f64) -> (f64, f64) {
        match &self.motion {
            TargetMotion::Laws { phases } => match phase_at(phases, t) {
                Some(ph) => {
                    // NaN stays NaN (`max` would read it as 0 and hide it): [`TargetSim::fault`]
                    // then stops the flight naming the law.
                    let raw = ph.speed.eval(t);
                    let v = if raw.is_nan() { raw } else { raw.max(0.0) };
                    let h = if v > 0.0 || v.is_nan() {
                        wrap_pi(ph.heading.eval(t))
                    } else {
                        prev_heading
                    };
                    (h, v)
                }
                None => (prev_heading, 0.0),
            },
            TargetMotion::Waypoints { points } => {
                for w in points.windows(2) {
                    if t < w[1].t_s && t >= w[0].t_s {
                        let dx = w[1].at_m[0] - w[0].at_m[0];
                        let dy = w[1].at_m[1] - w[0].at_m[1];
                        let dt = w[1].t_s - w[0].t_s;
                        let d = dx.hypot(dy);
                        if d == 0.0 {
                            return (prev_heading, 0.0);
                        }
                        return (libm::atan2(dy, dx), d / dt);
                    }
                }
                (prev_heading, 0.0)
            }
        }
    }

    fn waypoint_position(points: &[plan::TimedPoint], t: f64) -> [f64; 2] {
        if points.is_empty() {
            return [0.0, 0.0];
        }
        if t <= points[0].t_s {
            return points[0].at_m;
        }
        for w in points.windows(2) {
            if t <= w[1].t_s {
                let a = (t - w[0].t_s) / (w[1].t_s - w[0].t_s);
                return [
                    w[0].at_m[0] + a * (w[1].at_m[0] - w[0].at_m[0]),
                    w[0].at_m[1] + a * (w[1].at_m[1] - w[0].at_m[1]),
                ];
            }
        }
        points[points.len() - 1].at_m
    }

    /// Why the target's state is not finite after a step to `t` (its law evaluated raw at the
    /// step's times; `max(0)` would otherwise hide a NaN speed), or `None` when it is finite.
    pub fn fault(&self, t0: f64, t1: f64) -> Option<String> {
        let s = self.state;
        if s.p.iter().all(|x| x.is_finite()) && s.heading.is_finite() && s.speed.is_finite() {
            return None;
        }
        if let TargetMotion::Laws { phases } = &self.motion {
            for t in [t0, 0.5 * (t0 + t1), t1] {
                if let Some(ph) = phase_at(phases, t) {
                    let (v, h) = (ph.speed.eval(t), ph.heading.eval(t));
                    if !v.is_finite() {
                        return Some(format!("its speed law is {v} at t = {t} s"));
                    }
                    if !h.is_finite() {
                        return Some(format!("its heading law is {h} at t = {t} s"));
                    }
                }
            }
        }
        Some(format!(
            "position ({}, {}) m, heading {}, speed {} m/s",
            s.p[0], s.p[1], s.heading, s.speed
        ))
    }

    /// Advance from t to t + h.
    pub fn step(&mut self, t: f64, h: f64) {
        match &self.motion {
            TargetMotion::Waypoints { points } => {
                let p = Self::waypoint_position(points, t + h);
                let (hd, v) = self.laws(t + h, self.state.heading);
                self.state = State {
                    p,
                    heading: hd,
                    speed: v,
                };
            }
            TargetMotion::Laws { .. } => {
                let (hm, vm) = self.laws(t + 0.5 * h, self.state.heading);
                let (sn, cs) = libm::sincos(hm);
                self.state.p = [self.state.p[0] + vm * h * cs, self.state.p[1] + vm * h * sn];
                let (h1, v1) = self.laws(t + h, hm);
                self.state.heading = h1;
                self.state.speed = v1;
            }
        }
    }
}
