//! The closed-loop vehicle model ([Z] §1.2.2, §4.1.1) and the admissible ranges (Eq. 4.1–4.10).
//!
//! Kinematics `ẋ = V cos ψ, ẏ = V sin ψ`, with two first-order lags `τ_ψ ψ̇ = ψ_cmd − ψ` and
//! `τ_V V̇ = V_cmd − V`. The lags are discretised exactly (`ψ ← ψ_cmd + (ψ − ψ_cmd)·e^{−h/τ}`), so
//! τ = 0.01 s is stable at any fine step h; the heading error is wrapped to (−π, π] first. The
//! position advances with the exact integral of the lagged speed along the mean heading of the
//! sub-step (second order in h).
//!
//! Limits are applied to *commands* ([`Limits::admissible`]): heading change per update ≤ ψmax
//! (= turn rate × Ts), speed in [Vmin, Vmax], and speed change per update within
//! [amin·Ts, amax·Ts] (Eq. 4.1–4.10). The dynamics themselves are the pure lags of the source.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Vehicle**: exact exponential discretisation of both lags; limits are applied to commands
//!   (ψmax = turn rate × Ts, speed range, acceleration range); the lags themselves are not
//!   rate-saturated (the source's model).

//!
//! Beside the model: per-entity reproducible noise ([`noise`], the sensors' measurement errors)
//! and sense-and-avoid sizing ([`saa`]).

pub mod noise;
pub mod saa;

use crate::plan;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// `v` limited to `[lo, hi]` without the panics of `f64::clamp` (which panics when `lo > hi` or
/// a bound is NaN): a NaN value or bound gives NaN, so it reaches the state and the loop's
/// finiteness check stops the flight with [`crate::EngineError::NotFinite`] naming the cause,
/// instead of a `min > max, or either was NaN` panic; `lo > hi` (a hand-built Plan whose
/// minimum passes its maximum) gives `hi`. For `lo <= hi` and non-NaN input it is exactly
/// `f64::clamp` (same bits, signed zeros included).
pub fn clamp_or_nan(v: f64, lo: f64, hi: f64) -> f64 {
    if v.is_nan() || lo.is_nan() || hi.is_nan() {
        f64::NAN
    } else if lo > hi || v > hi {
        hi
    } else if v < lo {
        lo
    } else {
        v
    }
}

/// Wrap an angle to (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let mut x = a % (2.0 * PI);
    if x <= -PI {
        x += 2.0 * PI;
    } else if x > PI {
        x -= 2.0 * PI;
    }
    x
}

/// Wrap an angle to [0, 2π).
pub fn wrap_2pi(a: f64) -> f64 {
    let x = a % (2.0 * PI);
    if x < 0.0 { x + 2.0 * PI } else { x }
}

/// Position, heading and speed of a vehicle (or target).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct State {
    pub p: [f64; 2],
    /// Mathematical angle, kept in (−π, π].
    pub heading: f64,
    pub speed: f64,
}

/// A heading and speed command.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Command {
    pub heading: f64,
    pub speed: f64,
}

/// The admissible ranges of one guidance update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Admissible {
    /// ψmax: the largest heading change per update.
    pub psi_max: f64,
    /// [V_lower, V_upper], Eq. 4.8–4.10.
    pub v_lower: f64,
    pub v_upper: f64,
    /// [a_lower, a_upper], Eq. 4.5–4.7.
    pub a_lower: f64,
    pub a_upper: f64,
}

/// Extension methods on the Plan's limits.
pub trait Limits {
    /// Eq. 4.1–4.10 for current speed `vc` and update period `dt`.
    fn admissible(&self, vc: f64, dt: f64) -> Admissible;
}

impl Limits for plan::Limits {
    fn admissible(&self, vc: f64, dt: f64) -> Admissible {
        let a_vmax = (self.speed_max_mps - vc) / dt; // (4.1)
        let a_vmin = (self.speed_min_mps - vc) / dt; // (4.2)
        let a_lower = a_vmin.max(self.accel_min_mps2); // (4.6)
        let a_upper = a_vmax.min(self.accel_max_mps2); // (4.7)
        // If vc is outside [Vmin, Vmax] the intersection (4.5) can be empty; then the acceleration
        // limit towards the range wins.
        let (a_lower, a_upper) = if a_lower <= a_upper {
            (a_lower, a_upper)
        } else if vc > self.speed_max_mps {
            (self.accel_min_mps2, self.accel_min_mps2)
        } else {
            (self.accel_max_mps2, self.accel_max_mps2)
        };
        Admissible {
            psi_max: self.turn_rate_radps * dt,
            v_lower: vc + a_lower * dt, // (4.9)
            v_upper: vc + a_upper * dt, // (4.10)
            a_lower,
            a_upper,
        }
    }
}

impl Admissible {
    /// Clamp a command into the ranges (relative to the current heading `psi_c`).
    pub fn clamp(&self, psi_c: f64, cmd: Command) -> Command {
        let d = clamp_or_nan(wrap_pi(cmd.heading - psi_c), -self.psi_max, self.psi_max);
        Command {
            heading: wrap_pi(psi_c + d),
            speed: clamp_or_nan(cmd.speed, self.v_lower, self.v_upper),
        }
    }
}

/// One fine integration step of length `h` under command `cmd`, first-order lags with time
/// constants `tau` (exact exponential discretisation).
pub fn step(s: &mut State, cmd: Command, response: &plan::Response, h: f64) {
    step_with(s, cmd, response, h, lag_factors(response, h));
}

/// The lags' decay over one step of length `h`: (e^{−h/τψ}, e^{−h/τV}), 0 for a zero τ.
pub fn lag_factors(response: &plan::Response, h: f64) -> (f64, f64) {
    let k = |tau: f64| if tau > 0.0 { libm::exp(-h / tau) } else { 0.0 };
    (k(response.heading_tau_s), k(response.speed_tau_s))
}

/// [`step`] with its [`lag_factors`] computed once by the caller (the loop's `h` is fixed).
pub fn step_with(
    s: &mut State,
    cmd: Command,
    response: &plan::Response,
    h: f64,
    (k_psi, k_v): (f64, f64),
) {
    let e_psi = wrap_pi(cmd.heading - s.heading);
    let psi0 = s.heading;
    let psi1 = psi0 + e_psi * (1.0 - k_psi);
    let v0 = s.speed;
    let dv = cmd.speed - v0;
    // ∫_0^h V dt with V = V_cmd − dv·e^{−t/τ}: exact distance over the sub-step.
    let dist = if response.speed_tau_s > 0.0 {
        cmd.speed * h - dv * response.speed_tau_s * (1.0 - k_v)
    } else {
        cmd.speed * h
    };
    let v1 = cmd.speed - dv * k_v;
    let psi_mid = 0.5 * (psi0 + psi1);
    let (sn, cs) = libm::sincos(psi_mid);
    s.p = [s.p[0] + dist * cs, s.p[1] + dist * sn];
    s.heading = wrap_pi(psi1);
    s.speed = v1;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiny_speed_constant_is_stable_and_heading_wraps() {
        let r = plan::Response {
            heading_tau_s: 0.5,
            speed_tau_s: 0.01,
        };
        let mut s = State {
            p: [0.0, 0.0],
            heading: 3.0,
            speed: 50.0,
        };
        let cmd = Command {
            heading: -3.0,
            speed: 60.0,
        };
        for _ in 0..300 {
            step(&mut s, cmd, &r, 0.1);
        }
        assert!((s.speed - 60.0).abs() < 1e-9);
        // The short way round from 3.0 to −3.0 crosses π.
        assert!(wrap_pi(s.heading + 3.0).abs() < 1e-9);
    }

    #[test]
    fn admissible_ranges_follow_eq_4_1_to_4_10() {
        let l = plan::Limits {
            speed_min_mps: 39.0,
            speed_max_mps: 100.0,
            accel_min_mps2: -10.0,
            accel_max_mps2: 10.0,
            turn_rate_radps: 25f64.to_radians() / 3.0,
        };
        let a = l.admissible(50.0, 3.0);
        assert_eq!((a.a_lower, a.a_upper), ((39.0 - 50.0) / 3.0, 10.0));
        assert!((a.v_lower - 39.0).abs() < 1e-12 && (a.v_upper - 80.0).abs() < 1e-12);
        assert!((a.psi_max - 25f64.to_radians()).abs() < 1e-12);
    }
}
