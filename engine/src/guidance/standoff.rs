//! [D] §3.2 Lyapunov vector-field (LVF) stand-off tracking, after Frew (2007;
//! Eq. D-19–D-29), and the stand-off group with phase keeping.
//!
//! - [`lvf`] is the field (D-20) about the target; its magnitude is v0 everywhere and r = R is
//!   its stable limit cycle, β = +1 counter-clockwise.
//! - [`alpha_root`] solves the moving-target compensation (D-22/D-23): the ground velocity
//!   α·LVF + v_t has magnitude v0, so the UAV's velocity *relative to the target* lies along the
//!   field; the root taken is the largest α ≥ 0 (when ‖v_t‖ > v0 both roots can be positive,
//!   the larger makes more relative progress). No root ⇒ D-7: full speed along v_t.
//! - [`lvf_elliptical`] / [`orbit_matrix`] are the elliptical orbit (D-24–D-27, with the D-3
//!   resolutions: R = 1 inside the field, the result renormalised to v0). The Plan has no n_σ or
//!   r_off, so the strategy flies the circular orbit; the ellipse is a tested pure function.
//! - [`StandoffStrategy`] commands course χ = atan2(ẏ_a, ẋ_a) of α·LVF + v_t (D-21 with D-22)
//!   and speed v0 (by construction ‖α·LVF + v_t‖ = v0: the commanded speed is the ground speed
//!   that keeps the relative velocity on the field; there is no wind in the Plan, W = 0). The
//!   target is the vehicle's *estimate* (its estimator), never the truth.
//! - [`StandoffGroupTeam`](crate::teams::standoff_group::StandoffGroupTeam) adds phase keeping (D-28/D-29): v = k R (θ − θ_D) + v0, θ_D = 2π/n,
//!   θ ∈ (0, 2π] the angle about the member's target estimate to the next member ahead in the
//!   orbit direction, k in s⁻¹ (the Plan's `phase_gain`), v clipped into [Vmin, Vmax] and then
//!   used as the v0 of D-23 ("the resulting speed must still be corrected for target motion").
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Stand-off tracking** ([D] §3.2, D-19–D-29):
//!   - The LVF (D-20) about the vehicle's *estimate* of the target (its estimator; no estimate
//!     yet: hold heading at v0, "no-estimate"; exactly over the target: hold heading).
//!     v0 = the vehicle's initial speed clipped into [Vmin, Vmax].
//!   - Target motion (D-22/D-23): course χ = atan2 of α·LVF + v_t with the largest root α ≥ 0
//!     (both roots can be positive when ‖v_t‖ > v0; the larger makes more relative progress);
//!     commanded speed v0, which by D-23 *is* the ground speed ‖α·LVF + v_t‖ (no wind in the
//!     Plan, W = 0). No root: D-7, full speed (Vmax) along the estimated target heading, state
//!     "saturated", factor standoff = cannot-keep-up.
//!   - Explanations: r_m, r_minus_R_m, alpha, beta (and theta_deg, theta_D_deg, v_phase_mps in
//!     a group).
//!   - Hard zones (not in the source): where the orbit point nearest the vehicle is behind a
//!     zone or the orbit there crosses a zone's margin, the vehicle flies at v0 towards the next
//!     point of the route to an admissible orbit point, the first ahead in the orbit direction
//!     ([`crate::guidance::route::Pursuit::orbit`]), state "detour"; the field applies again as
//!     soon as the nearest orbit point is admissible and in sight.
//!   - The elliptical orbit (D-24–D-27, D-3: R = 1 inside, renormalised to v0, U = V for
//!     symmetric P_p) is [`lvf_elliptical`]/[`orbit_matrix`], tested but not
//!     flown: the Plan carries no n_σ or r_off.
//!   - Stand-off group ([`StandoffGroupTeam`](crate::teams::standoff_group::StandoffGroupTeam), D-28/D-29): members must fly `standoff`; the team's
//!     target, radius and direction replace theirs. θ ∈ (0, 2π] is the angle about the member's
//!     own target estimate to the nearest member ahead in the orbit direction (positions from
//!     the team's sensing at the same tick), θ_D = 2π/n, k = `phase_gain` in s⁻¹;
//!     v = kR(θ − θ_D) + v0 is clipped into [Vmin, Vmax] and used as v0 of D-23 (the source's
//!     "still corrected for target motion"). The summary reports phase_error_mean_deg and
//!     phase_error_max_deg over the second half of the flight. With the spec's k = 0.5 s⁻¹
//!     (kR = 500 m/s per rad) the law is bang-bang between the speed limits until |θ − θ_D| <
//!     a few degrees; it still settles (measured in `tests/standoff.rs` and the spec header).

use std::f64::consts::PI;
use std::sync::{Arc, Mutex};

use nalgebra::{Matrix2, SymmetricEigen, Vector2};

use crate::guidance::route::Pursuit;
use crate::guidance::{Context, Strategy, Update};
use crate::plan::{self, OrbitDirection, Vec2};
use crate::trajectory::{Factor, FactorValue};
use crate::vehicle::{Command, wrap_2pi};

/// β of Eq. D-20: +1 counter-clockwise, −1 clockwise.
pub fn beta(direction: OrbitDirection) -> f64 {
    match direction {
        OrbitDirection::CounterClockwise => 1.0,
        OrbitDirection::Clockwise => -1.0,
    }
}

/// The Lyapunov vector field, Eq. D-20, at relative position `p` = [x − x_t, y − y_t] for
/// stand-off radius `radius`, direction `beta` (±1) and speed `v0`. At p = 0 the field is
/// undefined; `None` is returned.
pub fn lvf(p: Vec2, radius: f64, beta: f64, v0: f64) -> Option<Vec2> {
    let r = p[0].hypot(p[1]); // (D-19)
    if r <= 0.0 || !r.is_finite() {
        return None;
    }
    let (r2, rr2) = (r * r, radius * radius);
    let c = -v0 / (r * (r2 + rr2));
    Some([
        c * (p[0] * (r2 - rr2) + beta * p[1] * 2.0 * r * radius),
        c * (p[1] * (r2 - rr2) - beta * p[0] * 2.0 * r * radius),
    ])
}

/// The largest root α ≥ 0 of Eq. D-23, α²‖F‖² + 2α F·v_t + ‖v_t‖² − v0² = 0, for the field
/// `f`, the target velocity `v_t` (minus the wind, where there is one) and the UAV speed `v0`.
/// `None` when no such root exists (D-7: ‖v_t‖ > v0 and the target moves away along the field).
pub fn alpha_root(f: Vec2, v_t: Vec2, v0: f64) -> Option<f64> {
    let a = f[0] * f[0] + f[1] * f[1];
    if a <= 0.0 {
        return None;
    }
    let q = f[0] * v_t[0] + f[1] * v_t[1];
    let c = v_t[0] * v_t[0] + v_t[1] * v_t[1] - v0 * v0;
    let disc = q * q - a * c;
    if disc < 0.0 {
        return None;
    }
    let alpha = (-q + disc.sqrt()) / a;
    (alpha >= 0.0).then_some(alpha)
}

/// M of Eq. D-27 from the target's position covariance `p_p` (2×2, symmetric positive
/// semi-definite): n_σ sqrt(P_p) = U diag(σ1, σ2) Uᵀ (D-26 for symmetric P_p, D-3), then
/// M = U diag(σ1 + r_off, σ2 + r_off) Uᵀ.
pub fn orbit_matrix(p_p: Matrix2<f64>, n_sigma: f64, r_off: f64) -> Matrix2<f64> {
    let eig = SymmetricEigen::new(p_p);
    let u = eig.eigenvectors;
    let s = eig.eigenvalues.map(|l| n_sigma * l.max(0.0).sqrt() + r_off);
    u * Matrix2::from_diagonal(&s) * u.transpose()
}

/// The elliptical field, Eq. D-24: M · LVF(M⁻¹ p) with R = 1 inside (D-3), renormalised to v0
/// (D-3). Its limit cycle is the ellipse {M u : ‖u‖ = 1}.
pub fn lvf_elliptical(p: Vec2, m: Matrix2<f64>, beta: f64, v0: f64) -> Option<Vec2> {
    let q = m.try_inverse()? * Vector2::new(p[0], p[1]);
    let f = lvf([q[0], q[1]], 1.0, beta, 1.0)?;
    let g = m * Vector2::new(f[0], f[1]);
    let n = g.norm();
    (n > 0.0).then(|| [v0 * g[0] / n, v0 * g[1] / n])
}

/// The phase-keeping speed of Eq. D-28, v = k R (θ − θ_D) + v0 (unclipped).
pub fn phase_speed(k: f64, radius: f64, theta: f64, theta_d: f64, v0: f64) -> f64 {
    k * radius * (theta - theta_d) + v0
}

/// θ of Eq. D-28: the angle (0, 2π] about `centre` from `own` to the nearest of `others` ahead in
/// the orbit direction `beta`. `None` without others.
pub fn angle_to_next_ahead(centre: Vec2, own: Vec2, others: &[Vec2], beta: f64) -> Option<f64> {
    let phi = |p: Vec2| libm::atan2(p[1] - centre[1], p[0] - centre[0]);
    let phi0 = phi(own);
    others
        .iter()
        .map(|&q| {
            let d = wrap_2pi(beta * (phi(q) - phi0));
            if d <= 0.0 { 2.0 * PI } else { d }
        })
        .min_by(f64::total_cmp)
}

/// The group part of a member's guidance (D-28/D-29).
#[derive(Debug)]
pub(crate) struct Phasing {
    shared: Arc<Mutex<GroupShared>>,
    /// This member's index in the group (team member order).
    slot: usize,
    k: f64,
}

/// What the members of a stand-off group share (the team writes positions, members their phase
/// errors).
#[derive(Debug, Default)]
pub(crate) struct GroupShared {
    /// Members' positions at the last sensing (team member order).
    pub positions: Vec<Vec2>,
    /// Each member's θ − θ_D at its last update (NaN before).
    pub phase_error: Vec<f64>,
}

/// LVF stand-off guidance (D-19–D-23), alone or as a member of a
/// [`StandoffGroupTeam`](crate::teams::standoff_group::StandoffGroupTeam).
#[derive(Debug)]
pub struct StandoffStrategy {
    target: String,
    radius: f64,
    beta: f64,
    phasing: Option<Phasing>,
    /// The way around the hard zones to an admissible part of the orbit ([`Pursuit::orbit`]);
    /// `None` without zones.
    pursuit: Option<Pursuit>,
}

impl StandoffStrategy {
    pub fn new(s: &plan::Standoff) -> StandoffStrategy {
        StandoffStrategy {
            target: s.target.clone(),
            radius: s.radius_m,
            beta: beta(s.direction),
            phasing: None,
            pursuit: None,
        }
    }

    /// A member of a stand-off group: the group's target, radius and direction, phase keeping
    /// with gain `g.phase_gain` as member `slot` of `shared`.
    pub(crate) fn group_member(
        g: &plan::StandoffGroup,
        shared: Arc<Mutex<GroupShared>>,
        slot: usize,
    ) -> StandoffStrategy {
        StandoffStrategy {
            target: g.target.clone(),
            radius: g.radius_m,
            beta: beta(g.direction),
            phasing: Some(Phasing {
                shared,
                slot,
                k: g.phase_gain,
            }),
            pursuit: None,
        }
    }
}

fn fmt(x: f64) -> FactorValue<'static> {
    FactorValue::fixed(x, 3)
}

impl Strategy for StandoffStrategy {
    fn name(&self) -> &'static str {
        "standoff"
    }

    fn tracked_target(&self) -> Option<&str> {
        Some(&self.target)
    }

    fn route_around(&mut self, zones: &[plan::Zone], area: plan::Area) {
        self.pursuit = Pursuit::new(zones, area);
    }

    fn update(&mut self, ctx: &Context<'_>) -> Update {
        let lim = ctx.limits;
        let v_nominal =
            crate::vehicle::clamp_or_nan(ctx.initial_speed, lim.speed_min_mps, lim.speed_max_mps);
        let Some(est) = ctx.target else {
            return Update {
                command: Command {
                    heading: ctx.state.heading,
                    speed: v_nominal,
                },
                state: "no-estimate".into(),
                factors: vec![],
            };
        };
        let p = [ctx.state.p[0] - est.p[0], ctx.state.p[1] - est.p[1]];
        let r = p[0].hypot(p[1]);
        let mut factors: Vec<Factor> = vec![
            ("r_m", fmt(r)),
            ("r_minus_R_m", fmt(r - self.radius)),
            ("beta", fmt(self.beta)),
        ];
        // Phase keeping (D-28/D-29).
        let mut v0 = v_nominal;
        if let Some(ph) = &self.phasing {
            let mut sh = ph.shared.lock().expect("group state");
            let n = sh.positions.len();
            let others: Vec<Vec2> = sh
                .positions
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != ph.slot)
                .map(|(_, q)| *q)
                .collect();
            if let Some(theta) = angle_to_next_ahead(est.p, ctx.state.p, &others, self.beta) {
                let theta_d = 2.0 * PI / n as f64; // (D-29)
                let v = phase_speed(ph.k, self.radius, theta, theta_d, v_nominal); // (D-28)
                v0 = crate::vehicle::clamp_or_nan(v, lim.speed_min_mps, lim.speed_max_mps);
                sh.phase_error[ph.slot] = theta - theta_d;
                factors.push(("theta_deg", fmt(theta.to_degrees())));
                factors.push(("theta_D_deg", fmt(theta_d.to_degrees())));
                factors.push(("v_phase_mps", fmt(v)));
            }
        }
        // Hard zones: where the orbit point nearest the vehicle is out of sight behind a zone,
        // or the orbit there crosses a zone's margin, fly the route to an admissible orbit
        // point (ahead in the orbit direction) at v0; the field (D-20–D-23) applies otherwise.
        if let Some(pu) = self.pursuit.as_mut() {
            let horizon = 2.0 * (r + self.radius) / v0.max(1.0);
            if let Some(d) = pu.orbit(ctx.t, ctx.state.p, est.p, self.radius, self.beta, horizon) {
                factors.push(("detour_via_m", FactorValue::point(d.via, 0)));
                factors.push(("detour_length_m", FactorValue::fixed(d.length_m, 0)));
                let q = ctx.state.p;
                return Update {
                    command: Command {
                        heading: libm::atan2(d.via[1] - q[1], d.via[0] - q[0]),
                        speed: v0,
                    },
                    state: "detour".into(),
                    factors,
                };
            }
        }
        let Some(field) = lvf(p, self.radius, self.beta, v0) else {
            // Exactly over the target: every direction leads out; hold the heading.
            factors.push(("alpha", "undefined".into()));
            return Update {
                command: Command {
                    heading: ctx.state.heading,
                    speed: v0,
                },
                state: "over-target".into(),
                factors,
            };
        };
        let (sn, cs) = libm::sincos(est.heading);
        let v_t = [est.speed * cs, est.speed * sn];
        match alpha_root(field, v_t, v0) {
            Some(alpha) => {
                let va = [alpha * field[0] + v_t[0], alpha * field[1] + v_t[1]]; // (D-22)
                factors.insert(2, ("alpha", fmt(alpha)));
                Update {
                    command: Command {
                        heading: libm::atan2(va[1], va[0]),
                        speed: v0,
                    }, // (D-21)
                    state: "orbit".into(),
                    factors,
                }
            }
            None => {
                // D-7: no α ≥ 0; full speed along v_t, stand-off cannot be maintained.
                factors.insert(2, ("alpha", "none".into()));
                factors.push(("standoff", "cannot-keep-up".into()));
                Update {
                    command: Command {
                        heading: est.heading,
                        speed: lim.speed_max_mps,
                    },
                    state: "saturated".into(),
                    factors,
                }
            }
        }
    }
}
