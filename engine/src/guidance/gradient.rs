//! Ch. 7 gradient-search target tracking ([Z] §7.1, Table 7.1).
//!
//! One update, in the source's order:
//! 1. Cones (§7.1.1): V_HC = [ψ_UAV ∓ ψmax]; V_HDC = [ψ̂_t ∓ ψ_HDC(k)] with the HDC schedule of
//!    §7.1.5 ([`hdc_schedule`], thresholds per Z-10); V_PR from the intersections of the
//!    reachability circle C_r (7.6) with the proximity circle C_p (7.4) by the law of cosines
//!    ([`pr_cone`]); V_FPR = V_HC ∩ V_PR; V_SHR = V_HC ∩ [ψ_min ∓ π/2] (the *safe* heading range,
//!    where D_u f ≤ 0; Z-11), with ψ_min from Eq. 3.21 replaced by ψ_min,avg (7.35) when a local
//!    minimum lies ahead (7.32–7.33, [`local_minimum_ahead`]).
//! 2. Decision factors (§7.1.2): F1 risk of A_r from three look-ahead points (7.7–7.8,
//!    n = ceil(π/(2ψmax)), [`turn_updates`]); F2 feasibility of D_p(k+1) (7.9); F3 heading
//!    closeness (7.10); F4 heading towards D_p (7.11).
//! 3. State (Table 7.1, rule form 7.12, [`state_of`]), recorded as `state-N`.
//! 4. ψ_des and V_AHR per state (§7.1.3): pursuit ψ_LOS + K_D ψ̇_LOS (7.13, with 7.2–7.3) in
//!    States 1, 2, 5, 6; the target heading in 3, 7; the α-blend of the steepest descent and the
//!    C_p tangent at the forward exit point in 4, 8 (7.15–7.26, Appendix A local frame); the
//!    steepest descent in 9. ψ_cmd is ψ_des, or the boundary of V_AHR nearest to it.
//! 5. Speed (§7.1.4): V_des by 7.28 (K_s, K_e doubled in States 1 and 5) with the position error
//!    e(k) of 7.27 in the local frame along ψ_cmd, or 7.29 in State 9; clipped to
//!    [V_minconst, V_maxconst] (7.30–7.31).
//!
//! The pursued point is the target *estimate* (Z-9 i): ψ_LOS and ψ̇_LOS use r̂_t(k) and the
//! estimated velocity V̂_t u(ψ̂_t); the disk D_p(k) is centred on the predicted position
//! r̂_t(k+1) = r̂_t(k) + Ts V̂_t u(ψ̂_t). The building block is [`GradientTracker`], which takes
//! the disk centre and radius per update ([`TrackInput`]) so the cooperative (Ch. 8) strategy can
//! swap the disk and the virtual-target (Ch. 9) strategy can feed its own target.
//!
//! Resolutions of the source's gaps are listed below ("Resolutions of ambiguities").
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Collision look-ahead (extension, measured necessary)**: as printed the Ch. 7 tracker's
//!   Factor 1 looks at three points n·Ts·V ahead (≈ 225 m at 25 m/s) on a snapshot at t, so the
//!   terms sit at the other vehicles' *current* positions: in `ch8-collision` (four UAVs, r_ca =
//!   250 m, closing at 50 m/s) east and south came within 60 m, and in `ch9-rendezvous` (r_ca =
//!   10 m, restricted radius ≈ 12.6 m, closing ≈ 40 m/s ≫ 2 r_ca/Ts) r1 and r2 within 7 m: a
//!   crossing between the look-ahead points is invisible. The two smallest changes that restore
//!   separation, both in Factor 1 only: (E1) the three look-ahead points are evaluated at the
//!   time the UAV reaches them, t + n·Ts (§3.3 time-variant PTEM; identical on static maps), so
//!   the collision terms are at the other vehicles' extrapolated positions; (E2) per look-ahead
//!   heading the largest single collision term along the straight path over [t, t + n·Ts] (the
//!   closest point of approach of the relative motion, [`Ptem::collision_peak_along`](crate::Ptem::collision_peak_along)) counts
//!   as f at that point when larger. With both, `ch8-collision` keeps ≥ 250 m and
//!   `ch9-rendezvous` ≥ 10 m (and still meets). Remaining limitation (measured, not patched):
//!   two UAVs abreast that each want to cross the other's path deadlock in State 7 (each pinned
//!   to the V_SHR edge towards the other, both at Vmin by 7.28) — west and south in
//!   `ch8-collision` fly off together and miss their goals; the rules have no symmetry breaking.
//! - **Gradient search** ([Z] §7.1):
//!   - Everything is evaluated on one guidance-cutoff snapshot of the map at t (P.1's f): ψ_min,
//!     V_SHR, the local-minimum test (7.32–7.35) and Factor 1's three look-ahead points (the
//!     Ch. 7 maps are static; TPS, built for time-variant maps, uses arrival times instead).
//!     Where ∇f is exactly 0 (every term cut off) ψ_min is undefined:
//!     V_SHR = V_HC (D_u f = 0 ≤ 0 everywhere) and ψ_current stands in for ψ_min.
//!   - ψ_LOS and ψ̇_LOS (7.2–7.3) point at r̂_t(k); D_p, V_PR, y_L1,2 and e(k) use r̂_t(k+1).
//!     K_D multiplies ψ̇_LOS in rad/s (K_D in s).
//!   - Table 7.1 is applied in order F1 → F2 → F3 → F4; F3 is asked only when F2 = NO and F4 only
//!     when F3 = YES (N/A recorded otherwise). Factor 1 "some f ≥ fr and V_SHR = ∅" is HIGH.
//!   - State 3/7 V_AHR is V_HC/V_SHR; State 4/8 ψ_temp is ψ_min (or ψ_min,avg) clamped to
//!     V_AHR = V_base ∩ V_PR; y_L2 from (A.6) along ψ_temp (real by construction, Z-9 g; the
//!     discriminant is floored at 0 against rounding); ψ_tg is the tangent closer to ψ_UAV.
//!   - α by the continuous ramp (Z-9 a). K_s, K_e as given (Z-10: e in metres, K_e·e/Ts in m/s).
//!   - No estimate yet (before the first measurement): Factor 1 only; State 9 if HIGH, otherwise
//!     the heading is held (within V_SHR when LOW) at the current speed, recorded "no-estimate".
//!   - HDC thresholds V_thres1 < V_thres2 (Z-10), as the Plan carries them.

use crate::guidance::angle::{AngleInterval, AngleSet, clamp_turn};
use crate::guidance::{Context, Strategy, Update};
use crate::plan::{self, GradientParams};
use crate::trajectory::{Factor, FactorValue};
use crate::vehicle::{Admissible, Command, Limits, wrap_pi};
use crate::world::ptem::Snapshot;
use std::f64::consts::{FRAC_PI_2, PI};

/// Factor 1, the risk of entering A_r (§7.1.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Risk {
    None,
    Low,
    High,
}

impl Risk {
    pub fn as_str(self) -> &'static str {
        match self {
            Risk::None => "NONE",
            Risk::Low => "LOW",
            Risk::High => "HIGH",
        }
    }
}

/// What the tracker pursues at one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackInput {
    /// Centre of the proximity disk D_p(k) (Eq. 7.5): r̂_t(k+1) in Ch. 7.
    pub centre: [f64; 2],
    /// Its radius r_p.
    pub radius: f64,
    /// The point the LOS of Eq. 7.1–7.3 points at: r̂_t(k) in Ch. 7.
    pub los_point: [f64; 2],
    /// ψ̂_t (V_HDC, States 3/7, the velocity in 7.3).
    pub heading: f64,
    /// V̂_t (HDC schedule, 7.28, the velocity in 7.3).
    pub speed: f64,
}

impl TrackInput {
    /// The Ch. 7 input from a target estimate: LOS to r̂_t(k), disk at r̂_t(k+1) = r̂_t(k) +
    /// Ts V̂_t u(ψ̂_t).
    pub fn from_estimate(
        p: [f64; 2],
        heading: f64,
        speed: f64,
        ts: f64,
        radius: f64,
    ) -> TrackInput {
        TrackInput {
            centre: predict(p, heading, speed, ts),
            radius,
            los_point: p,
            heading,
            speed,
        }
    }
}

/// r + V dt u(ψ).
pub fn predict(p: [f64; 2], heading: f64, speed: f64, dt: f64) -> [f64; 2] {
    let (s, c) = libm::sincos(heading);
    [p[0] + speed * dt * c, p[1] + speed * dt * s]
}

/// n = ceil(π / (2ψmax)), the number of updates for a 90° turn (Eq. 7.7–7.8), at least 1.
pub fn turn_updates(psi_max: f64) -> u32 {
    ((PI / (2.0 * psi_max)).ceil() as u32).max(1)
}

/// ψ_HDC(k), §7.1.5 (Fig. 7.7): ψ* above V_thres2, π at or below V_thres1, linear between.
pub fn hdc_schedule(v_t: f64, psi_star: f64, v_thres1: f64, v_thres2: f64) -> f64 {
    if v_t >= v_thres2 {
        psi_star
    } else if v_t <= v_thres1 {
        PI
    } else {
        PI + (psi_star - PI) * (v_t - v_thres1) / (v_thres2 - v_thres1)
    }
}

/// V_PR, the proximity-range cone (§7.1.1, law of cosines; Z-9 f): the headings whose point at
/// distance ρ = Ts V_UAV from `r_u` lies in the disk D(centre, r_p).
/// Full if d + ρ ≤ r_p (C_r ⊂ D_p); empty if d > ρ + r_p or d < ρ − r_p; otherwise
/// [ψ_c ∓ Δ] with cos Δ = (d² + ρ² − r_p²)/(2dρ).
pub fn pr_cone(r_u: [f64; 2], rho: f64, centre: [f64; 2], r_p: f64) -> AngleSet {
    let (dx, dy) = (centre[0] - r_u[0], centre[1] - r_u[1]);
    let d = dx.hypot(dy);
    if d + rho <= r_p {
        return AngleSet::full();
    }
    if d > rho + r_p || d < rho - r_p || d == 0.0 || rho == 0.0 {
        return AngleSet::empty();
    }
    let cos_delta = ((d * d + rho * rho - r_p * r_p) / (2.0 * d * rho)).clamp(-1.0, 1.0);
    AngleInterval::centered(libm::atan2(dy, dx), libm::acos(cos_delta)).to_set()
}

/// Appendix A (A.3–A.4): a vector `v` (from the UAV) in the local frame whose y_L axis lies
/// along ψ and whose x_L axis points to its right: (x_L, y_L).
pub fn to_local(v: [f64; 2], psi: f64) -> (f64, f64) {
    let (s, c) = libm::sincos(psi);
    (v[0] * s - v[1] * c, v[0] * c + v[1] * s)
}

/// (A.6): the intersections y_L1 ≤ y_L2 of the y_L axis along ψ from `r_u` with the circle
/// C(centre, r_p); `None` if the axis misses it (|x̂_t,L| > r_p).
pub fn chord(r_u: [f64; 2], psi: f64, centre: [f64; 2], r_p: f64) -> Option<(f64, f64)> {
    let (xl, yl) = to_local([centre[0] - r_u[0], centre[1] - r_u[1]], psi);
    let disc = r_p * r_p - xl * xl;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    Some((yl - s, yl + s))
}

/// α(k) of Eq. 7.24 (continuous middle branch, Z-9 a) from α_sch of 7.25.
pub fn alpha_blend(alpha_sch: f64, alpha_tg: f64, alpha_temp: f64) -> f64 {
    if alpha_sch <= alpha_tg {
        1.0
    } else if alpha_sch <= alpha_temp {
        (alpha_temp - alpha_sch) / (alpha_temp - alpha_tg)
    } else {
        0.0
    }
}

/// ψ̇_LOS, Eq. 7.3: LOS from `r_u` (velocity `v_u`) to `r_t` (velocity `v_t`).
pub fn los_rate(r_u: [f64; 2], v_u: [f64; 2], r_t: [f64; 2], v_t: [f64; 2]) -> f64 {
    let (dx, dy) = (r_t[0] - r_u[0], r_t[1] - r_u[1]);
    let (dvx, dvy) = (v_t[0] - v_u[0], v_t[1] - v_u[1]);
    let d2 = dx * dx + dy * dy;
    if d2 == 0.0 {
        0.0
    } else {
        (dvy * dx - dvx * dy) / d2
    }
}

/// Table 7.1 via the rule form 7.12. F2–F4 are ignored where the table says N/A.
pub fn state_of(f1: Risk, f2: bool, f3: bool, f4: bool) -> u8 {
    let base = match f1 {
        Risk::High => return 9,
        Risk::None => 0,
        Risk::Low => 4,
    };
    base + if f2 {
        4
    } else if !f3 {
        3
    } else if f4 {
        1
    } else {
        2
    }
}

/// Local-minimum detection, Eq. 7.32–7.35, on a map snapshot: with u_min(k) the steepest
/// descent at r(k) and r(k+1) = r(k) + V Ts u_min(k), a minimum lies ahead when
/// D_umin(k) f(r(k)) · D_umin(k) f(r(k+1)) < 0 (7.33); then ψ_min,avg (7.35) is returned.
/// `None`: no minimum ahead (or ∇f vanishes at either point).
pub fn local_minimum_ahead(snap: &Snapshot, r: [f64; 2], grad: [f64; 2], step: f64) -> Option<f64> {
    let gn = grad[0].hypot(grad[1]);
    if gn == 0.0 {
        return None;
    }
    let u = [-grad[0] / gn, -grad[1] / gn]; // u_min(k), (3.22)
    let d0 = -gn; // (7.32) D_umin f(r(k)) = −‖∇f‖ ≤ 0, (3.24)
    let r1 = [r[0] + step * u[0], r[1] + step * u[1]];
    let (_, g1) = snap.value_gradient(r1);
    let d1 = g1[0] * u[0] + g1[1] * u[1];
    if d0 * d1 < 0.0 && (g1[0] != 0.0 || g1[1] != 0.0) {
        let psi0 = libm::atan2(u[1], u[0]);
        let psi1 = libm::atan2(-g1[1], -g1[0]);
        Some(libm::atan2(
            libm::sin(psi0) + libm::sin(psi1),
            libm::cos(psi0) + libm::cos(psi1),
        )) // (7.35)
    } else {
        None
    }
}

/// Everything one tracker update computed: the explanation of the command.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Table 7.1 state 1–9; 0 when there was no target estimate (only F1 asked).
    pub state: u8,
    pub psi_max: f64,
    pub n: u32,
    pub psi_hdc: f64,
    pub v_hc: AngleSet,
    pub v_hdc: AngleSet,
    pub v_pr: AngleSet,
    pub v_fpr: AngleSet,
    pub v_shr: AngleSet,
    /// ψ_min (3.21) or ψ_min,avg (7.35); `None` where ∇f = 0.
    pub psi_min: Option<f64>,
    /// Whether (7.33) found a local minimum ahead (ψ_min is then ψ_min,avg unless the averaging
    /// is switched off).
    pub local_minimum: bool,
    /// f at the three look-ahead points (7.7–7.8), per m²: current, right, left heading.
    pub f_ahead: [f64; 3],
    pub f1: Risk,
    pub f2: Option<bool>,
    pub f3: Option<bool>,
    pub f4: Option<bool>,
    pub psi_los: Option<f64>,
    pub psi_los_rate: Option<f64>,
    pub psi_des: f64,
    pub v_ahr: AngleSet,
    /// States 4/8: ψ_temp, ψ_tg, y_L2, α_sch, α.
    pub psi_temp: Option<f64>,
    pub psi_tg: Option<f64>,
    pub y_l2: Option<f64>,
    pub alpha_sch: Option<f64>,
    pub alpha: Option<f64>,
    /// Position error e(k), Eq. 7.27.
    pub e: Option<f64>,
    pub v_des: f64,
    pub v_minconst: f64,
    pub v_maxconst: f64,
    pub command: Command,
}

fn deg(a: f64) -> FactorValue<'static> {
    FactorValue::deg(a, 4)
}

fn num(v: f64) -> FactorValue<'static> {
    FactorValue::fixed(v, 6)
}

impl Analysis {
    /// The state label recorded in decisions: "state-N", or "no-estimate".
    pub fn label(&self) -> String {
        if self.state == 0 {
            "no-estimate".into()
        } else {
            format!("state-{}", self.state)
        }
    }

    /// The factors in evaluation order (the explain capability).
    pub fn factors(&self) -> Vec<Factor> {
        let mut f: Vec<Factor> = Vec::with_capacity(24);
        let yn = |b: Option<bool>| -> FactorValue<'static> {
            b.map_or("N/A", |b| if b { "YES" } else { "NO" }).into()
        };
        f.push(("F1", self.f1.as_str().into()));
        f.push(("F2", yn(self.f2)));
        f.push(("F3", yn(self.f3)));
        f.push(("F4", yn(self.f4)));
        f.push((
            "f_ahead_per_km2",
            FactorValue::list(self.f_ahead.iter().map(|x| x * 1e6).collect(), 6),
        ));
        f.push(("n", FactorValue::Int(i64::from(self.n))));
        f.push(("psi_hdc_deg", deg(self.psi_hdc)));
        f.push(("psi_min_deg", self.psi_min.map_or("none".into(), deg)));
        f.push((
            "local_min",
            if self.local_minimum { "yes" } else { "no" }.into(),
        ));
        f.push(("V_HC", self.v_hc.describe_value()));
        f.push(("V_HDC", self.v_hdc.describe_value()));
        f.push(("V_PR", self.v_pr.describe_value()));
        f.push(("V_FPR", self.v_fpr.describe_value()));
        f.push(("V_SHR", self.v_shr.describe_value()));
        if let Some(a) = self.psi_los {
            f.push(("psi_los_deg", deg(a)));
        }
        if let Some(a) = self.psi_los_rate {
            f.push(("psi_los_rate_degps", deg(a)));
        }
        if let Some(a) = self.psi_temp {
            f.push(("psi_temp_deg", deg(a)));
        }
        if let Some(a) = self.psi_tg {
            f.push(("psi_tg_deg", deg(a)));
        }
        if let Some(a) = self.y_l2 {
            f.push(("y_L2_m", num(a)));
        }
        if let Some(a) = self.alpha_sch {
            f.push(("alpha_sch", num(a)));
        }
        if let Some(a) = self.alpha {
            f.push(("alpha", num(a)));
        }
        f.push(("psi_des_deg", deg(self.psi_des)));
        f.push(("V_AHR", self.v_ahr.describe_value()));
        if let Some(e) = self.e {
            f.push(("e_m", num(e)));
        }
        f.push(("V_des_mps", num(self.v_des)));
        f
    }

    pub fn to_update(&self) -> Update {
        self.to_update_explained(true)
    }

    /// [`Self::to_update`] with the factors only when `explain` ([`Strategy::set_explain`]):
    /// formatting them is most of an update's cost when nobody reads them. Same command and
    /// state either way.
    pub fn to_update_explained(&self, explain: bool) -> Update {
        Update {
            command: self.command,
            state: self.label(),
            factors: if explain { self.factors() } else { Vec::new() },
        }
    }
}

/// The Ch. 7 tracker: the gains and schedules, applied to any proximity disk.
#[derive(Debug, Clone, PartialEq)]
pub struct GradientTracker {
    pub params: GradientParams,
    /// §7.1.6 local-minimum averaging on (the source's) or off (the claim-31 ablation).
    pub local_minimum_averaging: bool,
}

impl GradientTracker {
    pub fn new(params: GradientParams) -> GradientTracker {
        GradientTracker {
            params,
            local_minimum_averaging: true,
        }
    }

    /// The same tracker with the §7.1.6 averaging switched on or off (`minimum-averaging`).
    pub fn with_local_minimum_averaging(mut self, on: bool) -> GradientTracker {
        self.local_minimum_averaging = on;
        self
    }

    /// One update (the order of [Z] §7.1: Factor 1, Factors 2–4 and the state, the desired
    /// heading, the desired speed) for the UAV in `ctx` pursuing `input`; without an input (no
    /// target estimate yet) only Factor 1 is asked: State 9 when HIGH, otherwise the current
    /// heading is held (within V_SHR when LOW) and the state is "no-estimate".
    pub fn analyse(&self, ctx: &Context<'_>, input: Option<&TrackInput>) -> Analysis {
        let p = &self.params;
        let (r_u, psi_u, v_u, ts) = (ctx.state.p, ctx.state.heading, ctx.state.speed, ctx.ts);
        let adm = ctx.limits.admissible(v_u, ts);
        let (mut a, v_base) = risk_of(ctx, &adm, self.local_minimum_averaging);
        let Some(inp) = input else {
            return no_estimate(a, ctx, &adm);
        };
        let (psi_los, psi_los_rate) = self.decide_state(&mut a, &v_base, inp, ctx);
        self.desired_heading(&mut a, &v_base, inp, ctx, psi_los, psi_los_rate);
        let state = a.state;
        let heading = a
            .v_ahr
            .nearest(a.psi_des)
            .or_else(|| a.v_hc.nearest(a.psi_des))
            .unwrap_or(psi_u);

        // Speed, §7.1.4.
        a.v_des = if state == 9 {
            v_u + ctx.limits.accel_min_mps2 * ts // (7.29)
        } else {
            let (sc, cc) = libm::sincos(heading);
            let e = (inp.centre[0] - r_u[0]) * cc + (inp.centre[1] - r_u[1]) * sc; // (7.27) via (A.6)
            a.e = Some(e);
            let g = if state == 1 || state == 5 { 2.0 } else { 1.0 };
            v_u + g * p.k_s * (inp.speed - v_u) + g * p.k_e * e / ts // (7.28)
        };
        a.command = Command {
            heading: clamp_turn(psi_u, heading, a.psi_max),
            speed: crate::vehicle::clamp_or_nan(a.v_des, adm.v_lower, adm.v_upper),
        }; // (7.30)–(7.31)
        a
    }

    /// The cones V_HDC, V_PR, V_FPR, the LOS (7.2–7.3), Factors 2–4 (7.9–7.11) and the state of
    /// Table 7.1; returns ψ_LOS and ψ̇_LOS.
    fn decide_state(
        &self,
        a: &mut Analysis,
        v_base: &AngleSet,
        inp: &TrackInput,
        ctx: &Context<'_>,
    ) -> (f64, f64) {
        let p = &self.params;
        let (r_u, psi_u, v_u, ts) = (ctx.state.p, ctx.state.heading, ctx.state.speed, ctx.ts);
        a.psi_hdc = hdc_schedule(inp.speed, p.hdc_rad, p.v_thres1_mps, p.v_thres2_mps);
        a.v_hdc = AngleInterval::centered(inp.heading, a.psi_hdc).to_set();
        a.v_pr = pr_cone(r_u, ts * v_u, inp.centre, inp.radius);
        a.v_fpr = a.v_hc.intersect(&a.v_pr);
        let psi_los = libm::atan2(inp.los_point[1] - r_u[1], inp.los_point[0] - r_u[0]); // (7.2)
        let (su, cu) = libm::sincos(psi_u);
        let (st, ct) = libm::sincos(inp.heading);
        let psi_los_rate = los_rate(
            r_u,
            [v_u * cu, v_u * su],
            inp.los_point,
            [inp.speed * ct, inp.speed * st],
        ); // (7.3)
        a.psi_los = Some(psi_los);
        a.psi_los_rate = Some(psi_los_rate);

        let f1 = a.f1;
        let state = if f1 == Risk::High {
            9
        } else {
            let base_pr = v_base.intersect(&a.v_pr);
            let f2 = !base_pr.is_empty(); // (7.9)
            a.f2 = Some(f2);
            if f2 {
                state_of(f1, true, false, false)
            } else {
                let base_hdc = v_base.intersect(&a.v_hdc);
                let f3 = !base_hdc.is_empty(); // (7.10)
                a.f3 = Some(f3);
                if f3 {
                    let f4 = base_hdc.contains(psi_los); // (7.11)
                    a.f4 = Some(f4);
                    state_of(f1, false, true, f4)
                } else {
                    state_of(f1, false, false, false)
                }
            }
        };
        a.state = state;
        (psi_los, psi_los_rate)
    }

    /// ψ_des and V_AHR of the state (§7.1.3, 7.13–7.26).
    fn desired_heading(
        &self,
        a: &mut Analysis,
        v_base: &AngleSet,
        inp: &TrackInput,
        ctx: &Context<'_>,
        psi_los: f64,
        psi_los_rate: f64,
    ) {
        let p = &self.params;
        let (r_u, psi_u) = (ctx.state.p, ctx.state.heading);
        let steepest = a.psi_min.unwrap_or(psi_u);
        let state = a.state;
        match state {
            1 | 2 | 5 | 6 => {
                let k_d = if state == 1 || state == 5 {
                    p.k_d_towards
                } else {
                    p.k_d_away
                };
                a.psi_des = psi_los + k_d * psi_los_rate; // (7.13)
                a.v_ahr = v_base.intersect(&a.v_hdc); // (7.14)
            }
            3 | 7 => {
                a.psi_des = inp.heading;
                a.v_ahr = v_base.clone();
            }
            4 | 8 => {
                a.v_ahr = v_base.intersect(&a.v_pr); // (7.15)
                let psi_temp = a.v_ahr.nearest(steepest).unwrap_or(psi_u);
                // (A.3)–(A.6) along ψ_temp; ψ_temp ∈ V_PR so the axis meets C_p (Z-9 g).
                let (xl, yl) = to_local([inp.centre[0] - r_u[0], inp.centre[1] - r_u[1]], psi_temp);
                let y_l2 = yl + (inp.radius * inp.radius - xl * xl).max(0.0).sqrt();
                // (7.16)–(7.20): radial vector to the exit point and the two tangents.
                let (stp, ctp) = libm::sincos(psi_temp);
                let radial = libm::atan2(
                    r_u[1] - inp.centre[1] + y_l2 * stp,
                    r_u[0] - inp.centre[0] + y_l2 * ctp,
                );
                let (tg1, tg2) = (wrap_pi(radial - FRAC_PI_2), wrap_pi(radial + FRAC_PI_2));
                let psi_tg = if wrap_pi(tg1 - psi_u).abs() <= wrap_pi(tg2 - psi_u).abs() {
                    tg1
                } else {
                    tg2
                };
                let alpha_sch = y_l2 / (2.0 * inp.radius); // (7.25)
                let alpha = alpha_blend(alpha_sch, p.alpha_tg, p.alpha_temp); // (7.24)
                let (stg, ctg) = libm::sincos(psi_tg);
                a.psi_des = libm::atan2(
                    (1.0 - alpha) * stp + alpha * stg,
                    (1.0 - alpha) * ctp + alpha * ctg,
                ); // (7.26)
                a.psi_temp = Some(psi_temp);
                a.psi_tg = Some(psi_tg);
                a.y_l2 = Some(y_l2);
                a.alpha_sch = Some(alpha_sch);
                a.alpha = Some(alpha);
            }
            _ => {
                a.psi_des = steepest;
                a.v_ahr = a.v_hc.clone();
            }
        }
    }
}

/// The part of an update that needs no target: ψ_min (3.21) with local-minimum averaging
/// (7.32–7.35), V_HC, V_SHR and Factor 1 (7.7–7.8). Returns the analysis so far (state 0, the
/// command holding heading and speed) and V_base (V_SHR when Factor 1 is LOW, else V_HC).
fn risk_of(ctx: &Context<'_>, adm: &Admissible, averaging: bool) -> (Analysis, AngleSet) {
    let r_u = ctx.state.p;
    let psi_u = ctx.state.heading;
    let v_u = ctx.state.speed;
    let ts = ctx.ts;
    let psi_max = adm.psi_max;
    let n = turn_updates(psi_max);
    let ptem = ctx.ptem;
    let fr = ptem.fr;
    let eps = 1e-9 * ptem.fmax.unwrap_or(fr).min(fr);
    let snap = ptem.snapshot_with_cutoff(ctx.t, eps);

    // ψ_min (3.21) and local-minimum averaging (7.32–7.35).
    let (_, grad) = snap.value_gradient(r_u);
    let mut psi_min = if grad[0] == 0.0 && grad[1] == 0.0 {
        None
    } else {
        Some(libm::atan2(-grad[1], -grad[0]))
    };
    // `local_minimum` records that (7.33) holds; ψ_min,avg replaces ψ_min only with the
    // averaging on (off: the claim-31 ablation, which still reports where minima lie ahead).
    let mut local_minimum = false;
    if psi_min.is_some()
        && let Some(avg) = local_minimum_ahead(&snap, r_u, grad, v_u * ts)
    {
        if averaging {
            psi_min = Some(avg);
        }
        local_minimum = true;
    }

    let v_hc = AngleInterval::centered(psi_u, psi_max).to_set();
    // D_u f ≤ 0 ⇔ |ψ − ψ_min| ≤ π/2; where ∇f = 0 every heading qualifies.
    let v_shr = match psi_min {
        Some(m) => v_hc.intersect_arc(AngleInterval::centered(m, FRAC_PI_2)),
        None => v_hc.clone(),
    };

    // Factor 1 (7.7–7.8): the three points the UAV reaches after n updates, evaluated at the
    // time it reaches them, t + n Ts (§3.3 time-variant PTEM; on a static map this is the
    // snapshot at t). The §8.1.4 collision terms move with the other vehicles, so this sees
    // them where they will be, not where they are ([`crate::sim`], "Collision terms").
    let t_ahead = ctx.t + n as f64 * ts;
    let snap_ahead = ptem.snapshot_with_cutoff(t_ahead, eps);
    // Along each look-ahead path the largest collision term (closest point of approach to
    // the other vehicle's extrapolated path) counts too: max(end point, CPA peak).
    let mut f_ahead = [0.0; 3];
    for (i, d) in [0.0, -psi_max, psi_max].into_iter().enumerate() {
        let q = predict(r_u, psi_u + d, v_u, n as f64 * ts);
        let (sd, cd) = libm::sincos(psi_u + d);
        // f ahead, or the largest collision term along the way when larger (the same bits as
        // `value.max(collision_peak_along)`; the value as the floor skips the terms below it).
        let v = [v_u * cd, v_u * sd];
        f_ahead[i] =
            ptem.collision_peak_along_above(r_u, v, ctx.t, n as f64 * ts, snap_ahead.value(q));
    }
    let n_a3 = f_ahead.iter().filter(|&&f| f >= fr).count();
    let f1 = if n_a3 == 3 || (n_a3 > 0 && v_shr.is_empty()) {
        Risk::High
    } else if n_a3 == 0 {
        Risk::None
    } else {
        Risk::Low
    };
    let v_base = if f1 == Risk::Low {
        v_shr.clone()
    } else {
        v_hc.clone()
    };

    let a = Analysis {
        state: 0,
        psi_max,
        n,
        psi_hdc: PI,
        v_hc,
        v_hdc: AngleSet::full(),
        v_pr: AngleSet::empty(),
        v_fpr: AngleSet::empty(),
        v_shr,
        psi_min,
        local_minimum,
        f_ahead,
        f1,
        f2: None,
        f3: None,
        f4: None,
        psi_los: None,
        psi_los_rate: None,
        psi_des: psi_u,
        v_ahr: v_base.clone(),
        psi_temp: None,
        psi_tg: None,
        y_l2: None,
        alpha_sch: None,
        alpha: None,
        e: None,
        v_des: v_u,
        v_minconst: adm.v_lower,
        v_maxconst: adm.v_upper,
        command: Command {
            heading: psi_u,
            speed: v_u,
        },
    };
    (a, v_base)
}

/// No target estimate yet: Factor 1 only. State 9 (steepest descent at the slowest speed, 7.29)
/// when HIGH, otherwise the current heading (within V_SHR when LOW) at the current speed.
fn no_estimate(mut a: Analysis, ctx: &Context<'_>, adm: &Admissible) -> Analysis {
    let (psi_u, v_u, ts) = (ctx.state.heading, ctx.state.speed, ctx.ts);
    if a.f1 == Risk::High {
        a.state = 9;
        a.psi_des = a.psi_min.unwrap_or(psi_u);
        a.v_ahr = a.v_hc.clone();
        a.v_des = v_u + ctx.limits.accel_min_mps2 * ts; // (7.29)
    } else {
        a.psi_des = psi_u;
        a.v_des = v_u;
    }
    let heading = a.v_ahr.nearest(a.psi_des).unwrap_or(psi_u);
    a.command = Command {
        heading: clamp_turn(psi_u, heading, a.psi_max),
        speed: crate::vehicle::clamp_or_nan(a.v_des, adm.v_lower, adm.v_upper),
    };
    a
}

/// The Ch. 7 strategy: a [`GradientTracker`] on the estimated target's proximity disk.
#[derive(Debug, Clone)]
pub struct GradientSearch {
    target: String,
    proximity_m: f64,
    tracker: GradientTracker,
    /// Whether updates carry their factors ([`Strategy::set_explain`]).
    explain: bool,
}

impl GradientSearch {
    pub fn new(g: &plan::Gradient) -> GradientSearch {
        GradientSearch {
            target: g.target.clone(),
            proximity_m: g.proximity_m,
            tracker: GradientTracker::new(g.tracker.clone())
                .with_local_minimum_averaging(g.local_minimum_averaging),
            explain: true,
        }
    }

    pub fn tracker(&self) -> &GradientTracker {
        &self.tracker
    }

    /// The analysis of one update (what [`Strategy::update`] explains).
    pub fn analyse(&self, ctx: &Context<'_>) -> Analysis {
        let input = ctx
            .target
            .map(|e| TrackInput::from_estimate(e.p, e.heading, e.speed, ctx.ts, self.proximity_m));
        self.tracker.analyse(ctx, input.as_ref())
    }
}

impl Strategy for GradientSearch {
    fn name(&self) -> &'static str {
        "gradient"
    }
    fn update(&mut self, ctx: &Context<'_>) -> Update {
        self.analyse(ctx).to_update_explained(self.explain)
    }
    fn tracked_target(&self) -> Option<&str> {
        Some(&self.target)
    }
    fn set_explain(&mut self, explain: bool) {
        self.explain = explain;
    }
    fn proximity_m(&self) -> Option<f64> {
        Some(self.proximity_m)
    }
}
