//! Piecewise accelerate / cruise / decelerate timing of the path ([B] §2.4, §1.10.4).
//!
//! `t_acc = v_h / a_h`, `d_acc = ½ a_h t_acc²`;
//! `t(s) = sqrt(2 s / a_h)` for `s ≤ d_acc`, `t_acc + (s − d_acc)/v_h` while cruising, and
//! `t_total − sqrt(2 (S_total − s)/a_h)` for `s ≥ S_total − d_acc` (B-9: the deceleration mirrors
//! the acceleration, "derive in reverse"); `t_total = 2 t_acc + (S_total − 2 d_acc)/v_h`.
//! When `S_total < 2 d_acc` (too short to reach cruise; [B] silent) the profile is triangular:
//! peak speed `sqrt(a_h S_total)`, `t_total = 2 sqrt(S_total / a_h)`.
//!
//! `s` is the cumulative *horizontal* distance (§1.10.4). [B] gives no vertical formulas and no
//! vertical cruise speed (B-9), so altitude follows the path's points at the times their
//! horizontal distance gives.

/// The timing law of one path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    pub v_h: f64,
    pub a_h: f64,
    pub s_total: f64,
}

impl Timing {
    pub fn t_acc(&self) -> f64 {
        self.v_h / self.a_h
    }
    pub fn d_acc(&self) -> f64 {
        0.5 * self.a_h * self.t_acc() * self.t_acc()
    }
    fn triangular(&self) -> bool {
        self.s_total < 2.0 * self.d_acc()
    }
    /// Flight time over the whole path.
    pub fn t_total(&self) -> f64 {
        if self.triangular() {
            2.0 * (self.s_total / self.a_h).sqrt()
        } else {
            2.0 * self.t_acc() + (self.s_total - 2.0 * self.d_acc()) / self.v_h
        }
    }
    /// Time at cumulative horizontal distance `s` (clamped to `[0, S_total]`).
    pub fn t_of_s(&self, s: f64) -> f64 {
        let s = crate::vehicle::clamp_or_nan(s, 0.0, self.s_total);
        let (d_acc, t_total) = if self.triangular() {
            (0.5 * self.s_total, self.t_total())
        } else {
            (self.d_acc(), self.t_total())
        };
        if s <= d_acc {
            (2.0 * s / self.a_h).sqrt()
        } else if s >= self.s_total - d_acc {
            t_total - (2.0 * (self.s_total - s) / self.a_h).sqrt()
        } else {
            self.t_acc() + (s - d_acc) / self.v_h
        }
    }
}
