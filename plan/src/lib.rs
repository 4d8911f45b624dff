//! # sortie-plan — the typed mission Plan
//!
//! The `Plan` is the contract between the compiler (which lowers `.mission` text to it) and the
//! engine (which flies it) and the checker (which judges the flight against its rules). It is
//! re-exported as `sortie_engine::plan`.
//!
//! What it is: plain data, every quantity in SI units (metres, seconds, radians, m/s, m/s², and
//! threat densities **per square metre**), names already resolved and validated, serde both ways.
//!
//! What it deliberately is not: it has no spans, no units, no parser, no numerics beyond evaluating
//! an [`Expr`] of time and the collision-avoidance σ of Eq. 8.9 (which the compiler validates and
//! the engine uses, so it lives with the data both read). A [`SourceLoc`] on rules and checks is an
//! opaque pointer back into the spec for reports; nothing downstream interprets it.
//!
//! It lives in its own small crate so that the compiler builds without the numeric stack
//! (nalgebra, parry, clarabel); the engine re-exports it as `engine::plan`.
//!
//! Tests: the unit tests at the bottom of this file; Plan snapshots for every spec live in
//! `compiler/tests/`.

use serde::{Deserialize, Serialize};

/// Version of the Plan's JSON form; bump when a field changes meaning.
pub const PLAN_FORMAT_VERSION: u32 = 1;

/// Densities are given per km² in specs and reports and stored per m² in the Plan.
pub const PER_KM2_IN_PER_M2: f64 = 1e-6;

/// Convert a density from per km² to per m² (SI).
pub fn per_km2_to_per_m2(v: f64) -> f64 {
    v * PER_KM2_IN_PER_M2
}

/// Convert a density from per m² (SI) to per km² (the dissertation's unit).
pub fn per_m2_to_per_km2(v: f64) -> f64 {
    v / PER_KM2_IN_PER_M2
}

/// A 2-D point or vector in the mission frame: x east, y north, metres.
pub type Vec2 = [f64; 2];

/// One compiled mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub format_version: u32,
    pub name: String,
    /// All noise derives from this seed; each entity draws from its own stream.
    pub seed: u64,
    pub area: Area,
    pub duration_s: f64,
    /// Guidance update period Ts.
    pub step_s: f64,
    /// Fine integration step of the vehicle and target dynamics (divides `step_s`).
    pub dynamics_step_s: f64,
    /// Estimation update period Te (measurements are taken at this rate).
    pub estimation_period_s: f64,
    pub map: ThreatMap,
    pub terrain: Option<Terrain>,
    pub targets: Vec<Target>,
    /// Non-cooperative traffic: flown like targets (same motion laws), never tracked; every
    /// vehicle that senses one avoids it, and `check well-clear` judges the encounters.
    #[serde(default)]
    pub intruders: Vec<Target>,
    pub vehicles: Vec<Vehicle>,
    pub teams: Vec<Team>,
    pub predictions: Vec<Prediction>,
    pub rules: Vec<Rule>,
    pub checks: Vec<Check>,
    /// `expect violation NAME …` / `expect pass …`: the outcome `sortie check` must see
    /// (none: every verdict must hold).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub expectations: Vec<Expectation>,
    /// Uncertain values and probabilistic rules (issue 11); empty for a deterministic mission.
    /// The other fields hold the nominal values (means, midpoints, first choices).
    #[serde(default, skip_serializing_if = "Uncertainty::is_empty")]
    pub uncertainty: Uncertainty,
}

/// An expected outcome (`expect violation clear at 150.5 s within 0.3 s`, `expect pass`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Expectation {
    /// A violation (true) or a pass (false) is expected.
    pub violation: bool,
    /// The verdict's name as reports print it; `None`: every verdict (`expect pass`).
    pub name: Option<String>,
    /// The first violation's expected time, with its tolerance (default 5 s).
    pub at_s: Option<f64>,
    pub within_s: f64,
    pub loc: SourceLoc,
}

/// What a Monte Carlo campaign needs: the distributions (each with the spec path it stands at)
/// and the rules decided over runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Uncertainty {
    pub values: Vec<UncertainValue>,
    /// The confidence of the Clopper–Pearson intervals (`confidence 0.99`; default 0.95).
    #[serde(default = "default_confidence")]
    pub confidence: f64,
    pub rules: Vec<ProbRule>,
}

fn default_confidence() -> f64 {
    0.95
}

impl Default for Uncertainty {
    fn default() -> Self {
        Uncertainty {
            values: Vec::new(),
            confidence: default_confidence(),
            rules: Vec::new(),
        }
    }
}

impl Uncertainty {
    pub fn is_empty(&self) -> bool {
        self.values.is_empty() && self.rules.is_empty() && self.confidence == 0.95
    }
}

/// One uncertain value: where it stands in the spec (`map.threat.radar.mean.x`), its
/// distribution in SI units, and the nominal value flown without `--runs`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UncertainValue {
    pub path: String,
    pub dist: Distribution,
    pub nominal: f64,
    pub loc: SourceLoc,
}

/// A distribution of an uncertain value (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Distribution {
    Normal {
        mean: f64,
        sd: f64,
    },
    Uniform {
        lo: f64,
        hi: f64,
    },
    TruncNormal {
        mean: f64,
        sd: f64,
        lo: f64,
        hi: f64,
    },
    Choice {
        values: Vec<f64>,
    },
}

/// A rule decided over Monte Carlo runs: the probability that `event` holds in a run is at
/// least `threshold` (`P(φ) <= p` is stored as `P(not φ) >= 1 − p`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbRule {
    pub name: String,
    pub event: ProbEvent,
    pub threshold: f64,
    /// The rule as written (for reports).
    pub text: String,
    pub loc: SourceLoc,
}

/// What a run must satisfy to count as a success.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum ProbEvent {
    /// The formula holds (`negate`: it does not).
    Formula { rule: Rule, negate: bool },
    /// The check passes.
    Check { check: Check },
    /// Rule `rule`'s robustness is ≥ `value` (`at_least`), or ≤ it: `quantile q of margin(r) >= v`
    /// is `P(margin ≥ v) ≥ 1 − q`, `<= v` is `P(margin ≤ v) ≥ q`.
    Margin {
        rule: String,
        value: f64,
        at_least: bool,
    },
}

/// The rectangular mission area.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Area {
    pub x_min_m: f64,
    pub x_max_m: f64,
    pub y_min_m: f64,
    pub y_max_m: f64,
}

impl Area {
    pub fn contains(&self, p: Vec2) -> bool {
        p[0] >= self.x_min_m && p[0] <= self.x_max_m && p[1] >= self.y_min_m && p[1] <= self.y_max_m
    }
}

/// A closed time interval `[start_s, end_s]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Window {
    pub start_s: f64,
    pub end_s: f64,
}

impl Window {
    pub fn contains(&self, t: f64) -> bool {
        t >= self.start_s && t <= self.end_s
    }
}

// ------------------------------------------------------------------------------------------------
// Threat map
// ------------------------------------------------------------------------------------------------

/// The Probabilistic Threat Exposure Map (Eq. 3.10–3.12) and the hard zones.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThreatMap {
    /// A1/A2 boundary (Eq. 3.13), per m². `None` where the spec does not use A1.
    pub fmax_per_m2: Option<f64>,
    /// A2/A3 boundary, the restricted level (Eq. 3.15), per m².
    pub fr_per_m2: f64,
    pub threats: Vec<Threat>,
    pub zones: Vec<Zone>,
    /// Collision avoidance between vehicles (§8.1.4): each vehicle adds a circular Gaussian per
    /// other vehicle to its own copy of the PTEM.
    pub collision: Option<CollisionAvoidance>,
}

/// One pdf term of the PTEM.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Threat {
    pub name: String,
    pub kind: ThreatKind,
    /// The term contributes only inside this window (always, when `None`).
    pub active: Option<Window>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ThreatKind {
    /// Eq. 3.10/3.12: bivariate Gaussian with standard deviations along its own axes, rotated
    /// counter-clockwise by `rotation_rad` from the x axis.
    Gaussian {
        mean: MeanLaw,
        sigma: SigmaLaw,
        rotation_rad: f64,
    },
    /// Eq. 3.11 (with the Z-1 fix): uniform density over the rectangle.
    Uniform {
        x_min_m: f64,
        x_max_m: f64,
        y_min_m: f64,
        y_max_m: f64,
    },
}

/// How the mean of a Gaussian moves (Eq. 3.12).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum MeanLaw {
    Fixed {
        at_m: Vec2,
    },
    /// `mean(t) = at_m + velocity_mps * t`.
    Velocity {
        at_m: Vec2,
        velocity_mps: Vec2,
    },
    /// Linear between keyframes, constant before the first and after the last.
    Keyframes {
        keys: Vec<Keyframe>,
    },
}

/// How the standard deviations of a Gaussian change (Eq. 3.12).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum SigmaLaw {
    Fixed {
        sigma_m: Vec2,
    },
    /// Linear between keyframes, constant before the first and after the last.
    Keyframes {
        keys: Vec<Keyframe>,
    },
}

/// A value of a 2-vector at a time; times strictly increase within a list.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Keyframe {
    pub t_s: f64,
    pub value: Vec2,
}

/// Piecewise-linear interpolation over keyframes, held constant outside their span.
pub fn interpolate_keyframes(keys: &[Keyframe], t: f64) -> Vec2 {
    match keys {
        [] => [0.0, 0.0],
        [only] => only.value,
        _ => {
            if t <= keys[0].t_s {
                return keys[0].value;
            }
            for pair in keys.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                if t <= b.t_s {
                    let w = (t - a.t_s) / (b.t_s - a.t_s);
                    return [
                        a.value[0] + w * (b.value[0] - a.value[0]),
                        a.value[1] + w * (b.value[1] - a.value[1]),
                    ];
                }
            }
            keys[keys.len() - 1].value
        }
    }
}

impl MeanLaw {
    pub fn at(&self, t: f64) -> Vec2 {
        match self {
            MeanLaw::Fixed { at_m } => *at_m,
            MeanLaw::Velocity { at_m, velocity_mps } => {
                [at_m[0] + velocity_mps[0] * t, at_m[1] + velocity_mps[1] * t]
            }
            MeanLaw::Keyframes { keys } => interpolate_keyframes(keys, t),
        }
    }
}

impl SigmaLaw {
    pub fn at(&self, t: f64) -> Vec2 {
        match self {
            SigmaLaw::Fixed { sigma_m } => *sigma_m,
            SigmaLaw::Keyframes { keys } => interpolate_keyframes(keys, t),
        }
    }
}

/// A hard, geometry-exact restricted area (checked exactly, never smoothed into the PTEM).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Zone {
    pub name: String,
    pub shape: Shape,
    pub active: Option<Window>,
    /// The stand-off every strategy (except the map-blind SCH/SIM baselines) keeps from the zone:
    /// a point within this distance of the shape is as inadmissible as one inside it.
    #[serde(default = "default_zone_margin")]
    pub margin_m: f64,
}

/// The zone margin when a spec writes none: 250 m, the look-ahead margin the CMOMMT threat
/// filter has always kept and the Ch. 8 collision-avoidance radius r_ca = 0.25 km.
pub const DEFAULT_ZONE_MARGIN_M: f64 = 250.0;

fn default_zone_margin() -> f64 {
    DEFAULT_ZONE_MARGIN_M
}

/// The NMAC bubble of the sense-and-avoid sizing ([D] §2.2): 500 ft in metres.
pub const NMAC_M: f64 = 152.4;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Shape {
    /// A simple polygon, vertices in order (either orientation), at least 3.
    Polygon {
        vertices_m: Vec<Vec2>,
    },
    Circle {
        center_m: Vec2,
        radius_m: f64,
    },
}

/// Collision-avoidance terms (§8.1.4, Eq. 8.8–8.9).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CollisionAvoidance {
    /// r_ca: the radius at which the added term reaches fr.
    pub radius_m: f64,
    pub form: CollisionForm,
}

/// Which normalisation Eq. 8.8 uses (reading Z-12 of `docs/algorithms.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionForm {
    /// Eq. 8.8 as printed: fr = 1/(√(2π)σ)·exp(−r_ca²/2σ²), in km units (the source's).
    OneD,
    /// The 2-D-consistent variant: fr = 1/(2πσ²)·exp(−r_ca²/2σ²).
    TwoD,
}

/// The q = r²/2σ² beyond which a §8.1.4 collision term is taken as exactly 0: `libm::exp(−q)`
/// underflows to +0 below q ≈ 745.13, so beyond the reach σ·√(2·750) a term adds exactly +0.0.
/// The engine's collision grid (`engine/src/world/ptem/collision.rs`) and the compiler's work
/// estimate (`compiler/src/limits.rs`) both draw their reach from it.
pub const COLLISION_Q_ZERO: f64 = 750.0;

/// σ (metres) of the collision-avoidance Gaussian: the **smaller** root of Eq. 8.9 (or its 2-D
/// variant), solved in the source's km units. `None` when no root exists, i.e. r_ca is too large
/// for fr (Z-12: the left side's maximum is at σ = r_ca (1-D) or σ = r_ca/√2 (2-D)).
///
/// The term added to the map is always the 2-D circular Gaussian `1/(2πσ²)·exp(−r²/2σ²)`, so
/// with [`CollisionForm::TwoD`] it reaches exactly fr at r_ca.
pub fn collision_sigma_m(fr_per_m2: f64, radius_m: f64, form: CollisionForm) -> Option<f64> {
    let fr = per_m2_to_per_km2(fr_per_m2);
    let r = radius_m / 1000.0;
    if !(fr > 0.0 && r > 0.0) {
        return None;
    }
    // g(σ) = density at distance r of a term with std σ; we need g(σ) = fr on σ ∈ (0, σ_peak].
    let g = |s: f64| match form {
        CollisionForm::OneD => {
            (-(r * r) / (2.0 * s * s)).exp() / ((2.0 * std::f64::consts::PI).sqrt() * s)
        }
        CollisionForm::TwoD => {
            (-(r * r) / (2.0 * s * s)).exp() / (2.0 * std::f64::consts::PI * s * s)
        }
    };
    let s_peak = match form {
        CollisionForm::OneD => r,
        CollisionForm::TwoD => r / std::f64::consts::SQRT_2,
    };
    if g(s_peak) < fr {
        return None;
    }
    // g is increasing on (0, σ_peak]: bisection for the smaller root.
    let (mut lo, mut hi) = (s_peak * 1e-6, s_peak);
    if g(lo) >= fr {
        return Some(lo * 1000.0);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < fr {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi) * 1000.0)
}

// ------------------------------------------------------------------------------------------------
// Terrain and prediction
// ------------------------------------------------------------------------------------------------

/// Gaussian-peak terrain, [B] B-(1): `Z = Σ h·exp(−((x−x0)/xs)² − ((y−y0)/ys)²)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Terrain {
    pub peaks: Vec<Peak>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    pub height_m: f64,
    pub center_m: Vec2,
    pub extent_m: Vec2,
}

impl Terrain {
    /// Elevation at a point, B-(1).
    pub fn elevation(&self, p: Vec2) -> f64 {
        self.peaks
            .iter()
            .map(|k| {
                let dx = (p[0] - k.center_m[0]) / k.extent_m[0];
                let dy = (p[1] - k.center_m[1]) / k.extent_m[1];
                k.height_m * (-(dx * dx) - dy * dy).exp()
            })
            .sum()
    }
}

/// A Brownian-bridge 4-D prediction ([B] §2), flown as a planned path with a probability cloud.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    pub name: String,
    pub from_m: [f64; 3],
    pub from_t_s: f64,
    pub to_m: [f64; 3],
    pub to_t_s: f64,
    /// Horizontal cruise speed v_h.
    pub cruise_mps: f64,
    /// Horizontal acceleration a_h.
    pub accel_h_mps2: f64,
    /// Vertical acceleration a_v.
    pub accel_v_mps2: f64,
    /// v_max of the spatiotemporal reachable set, B-(4)/(5).
    pub vmax_mps: f64,
    /// A* terrain clearance H_clearance.
    pub clearance_m: f64,
    /// STRS terrain margin Δh, B-(7).
    pub margin_m: f64,
    /// Half-width of the ±30 s rule (§3.2).
    pub strs_window_s: f64,
    /// Grid extent and resolution (cells along x, y and layers along z).
    pub grid_area: Area,
    pub grid_z_m: [f64; 2],
    pub grid_cells: [u32; 3],
    /// Altitude band [μ_z − h1, μ_z + h2], B-(18).
    pub altitude_band_m: [f64; 2],
    /// Diffusion coefficient of the bridge variance, m²/s (1.0 is the source's unit diffusion, B-3).
    pub diffusion_m2ps: f64,
    /// A* heuristic weights (w1, w2, w3), B-(3).
    pub heuristic_weights: [f64; 3],
    pub smoothing_alpha: f64,
    pub smoothing_iterations: u32,
    /// Take-off / landing buffer radius in cells.
    pub buffer_cells: u32,
    /// Monte Carlo samples per instant.
    pub samples: u32,
    /// Time between predicted instants.
    pub output_step_s: f64,
}

// ------------------------------------------------------------------------------------------------
// Targets
// ------------------------------------------------------------------------------------------------

/// A (possibly adversarial) target that vehicles track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Target {
    pub name: String,
    pub start_m: Vec2,
    pub motion: TargetMotion,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum TargetMotion {
    /// Motion laws V(t), ψ(t), integrated from the start position. Phases apply from their
    /// `from_s` until the next phase's; the first starts at 0 s.
    Laws { phases: Vec<LawPhase> },
    /// Timed waypoints, linear between them, holding the last; the first is the start.
    Waypoints { points: Vec<TimedPoint> },
}

/// One piece of a piecewise motion law. `t` in the expressions is mission time (seconds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawPhase {
    pub from_s: f64,
    /// Speed in m/s.
    pub speed: Expr,
    /// Heading in rad (mathematical angle).
    pub heading: Expr,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimedPoint {
    pub t_s: f64,
    pub at_m: Vec2,
}

/// A real-valued expression of mission time `t`, constants already in SI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Expr {
    Const(f64),
    Time,
    Neg(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    Call(Func, Vec<Expr>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Atan2,
    Exp,
    Ln,
    Sqrt,
    Abs,
    Min,
    Max,
    /// clamp(x, lo, hi)
    Clamp,
}

impl BinOp {
    /// `a op b`.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            BinOp::Add => a + b,
            BinOp::Sub => a - b,
            BinOp::Mul => a * b,
            BinOp::Div => a / b,
            BinOp::Pow => a.powf(b),
        }
    }
}

impl Func {
    /// Apply to arguments; a missing argument reads as NaN (the compiler checks arity).
    pub fn apply(self, args: &[f64]) -> f64 {
        let v = |i: usize| args.get(i).copied().unwrap_or(f64::NAN);
        match self {
            Func::Sin => v(0).sin(),
            Func::Cos => v(0).cos(),
            Func::Tan => v(0).tan(),
            Func::Atan2 => v(0).atan2(v(1)),
            Func::Exp => v(0).exp(),
            Func::Ln => v(0).ln(),
            Func::Sqrt => v(0).sqrt(),
            Func::Abs => v(0).abs(),
            Func::Min => v(0).min(v(1)),
            Func::Max => v(0).max(v(1)),
            Func::Clamp => v(0).max(v(1)).min(v(2)),
        }
    }

    /// Number of arguments the function takes.
    pub fn arity(self) -> usize {
        match self {
            Func::Atan2 | Func::Min | Func::Max => 2,
            Func::Clamp => 3,
            _ => 1,
        }
    }
}

impl Expr {
    /// Evaluate at mission time `t` (seconds).
    pub fn eval(&self, t: f64) -> f64 {
        match self {
            Expr::Const(c) => *c,
            Expr::Time => t,
            Expr::Neg(e) => -e.eval(t),
            Expr::Bin(op, a, b) => op.apply(a.eval(t), b.eval(t)),
            Expr::Call(f, args) => {
                // At most three arguments (clamp); no allocation on this hot path.
                let mut vals = [f64::NAN; 3];
                for (v, e) in vals.iter_mut().zip(args) {
                    *v = e.eval(t);
                }
                f.apply(&vals[..args.len().min(3)])
            }
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Vehicles
// ------------------------------------------------------------------------------------------------

/// A UAV: its start, limits, closed-loop response, sensor, link, estimator and guidance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vehicle {
    pub name: String,
    pub start: StartState,
    pub limits: Limits,
    pub response: Response,
    pub sensor: Option<Sensor>,
    pub link: Option<Link>,
    pub estimator: Estimator,
    pub guidance: Guidance,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StartState {
    pub at_m: Vec2,
    /// Altitude, where the mission is 3-D.
    pub alt_m: Option<f64>,
    /// Mathematical angle from +x, counter-clockwise.
    pub heading_rad: f64,
    pub speed_mps: f64,
}

/// Dynamic constraints (§4.1.1). Invariants (validated): `speed_min < speed_max`,
/// `accel_min < 0 < accel_max`, `turn_rate > 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    pub speed_min_mps: f64,
    pub speed_max_mps: f64,
    pub accel_min_mps2: f64,
    pub accel_max_mps2: f64,
    pub turn_rate_radps: f64,
}

/// First-order closed-loop time constants (§0: τ_ψ ψ̇ = ψ_cmd − ψ, τ_V V̇ = V_cmd − V).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Response {
    pub heading_tau_s: f64,
    pub speed_tau_s: f64,
}

/// Range-limited position sensor with white Gaussian noise (Eq. 5.1–5.2, 6.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sensor {
    pub range_m: f64,
    pub noise_m: f64,
}

/// Communication link: measurements reach team mates within range after a delay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Link {
    pub range_m: f64,
    /// Delay in guidance update periods.
    pub delay_steps: u32,
}

/// The target estimator a vehicle runs (Ch. 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Estimator {
    /// The true target state (virtual targets, or tests).
    Truth,
    /// §5.1: heading/speed quadratic fit, batch over `batch` measurements then sequential.
    HeadingSpeed { batch: u32 },
    /// §5.2: sliding-window quadratic fit of position over `window` measurements.
    Position { window: u32 },
    /// [D] INDECT D2.6 §3.1: the sensor gives the bearing (azimuth) to the target with noise
    /// `noise_rad` (σ); the bearings taken at one instant by this vehicle and by the vehicles
    /// whose links reach it are triangulated (D-9–D-13) and the fixes smoothed by the
    /// constant-velocity Kalman filter (D-15–D-18) with white-noise acceleration of spectral
    /// density `q_m2ps3` (m²/s³; Q is not given by the source, D-5).
    Bearings { noise_rad: f64, q_m2ps3: f64 },
}

/// The guidance strategy a vehicle flies and its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "strategy", rename_all = "kebab-case")]
pub enum Guidance {
    /// Ch. 4 Trajectory Planning Strategy.
    Tps(Waypoints),
    /// Ch. 4 baseline: heading search on the current map snapshot, constant speed.
    Sch(Waypoints),
    /// Ch. 4 baseline: heading search on the initial map only, constant speed.
    Sim(Waypoints),
    /// Ch. 6 point-search target following.
    PointSearch(PointSearch),
    /// Ch. 7 gradient-search target tracking.
    Gradient(Gradient),
    /// Ch. 9 virtual-target tracking: the Ch. 7 tracker pursuing a straight-line virtual target.
    VirtualTarget(VirtualTarget),
    /// [D] §3.2 Lyapunov vector-field stand-off orbit.
    Standoff(Standoff),
    /// [D] §4.2 multi-target observation; the behaviour lives on the team.
    Cmommt(CmommtVehicle),
}

impl Guidance {
    /// Stable strategy name as written in specs.
    pub fn strategy_name(&self) -> &'static str {
        match self {
            Guidance::Tps(_) => "tps",
            Guidance::Sch(_) => "sch",
            Guidance::Sim(_) => "sim",
            Guidance::PointSearch(_) => "point-search",
            Guidance::Gradient(_) => "gradient",
            Guidance::VirtualTarget(_) => "virtual-target",
            Guidance::Standoff(_) => "standoff",
            Guidance::Cmommt(_) => "cmommt",
        }
    }
}

/// Waypoint-following parameters shared by TPS, SCH and SIM.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Waypoints {
    pub waypoints: Vec<Waypoint>,
    /// Number of heading search points on the HC-cone arc (odd keeps ψ_c on the arc).
    pub heading_points: u32,
    /// Number of speed search points over [V_lower, V_upper] (TPS only).
    pub speed_points: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Waypoint {
    pub at_m: Vec2,
    /// The waypoint counts as reached inside this distance.
    pub proximity_m: f64,
    /// Arrive between these times (a reachability obligation).
    pub window: Option<Window>,
    pub loc: Option<SourceLoc>,
}

/// Ch. 6 parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointSearch {
    pub target: String,
    /// r_p, Eq. 6.1.
    pub proximity_m: f64,
    /// ψ*_HDC, Eq. 6.3.
    pub hdc_rad: f64,
    /// V_thres, Eq. 6.3.
    pub v_thres_mps: f64,
    /// N_s search points on the arc.
    pub search_points: u32,
}

/// Ch. 7 parameters (Table 7.2 and §7.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gradient {
    pub target: String,
    /// r_p, Eq. 7.5.
    pub proximity_m: f64,
    pub tracker: GradientParams,
    /// The §7.1.6 local-minimum averaging (7.32–7.35): `true`, the source's; `false` is the
    /// ablation of claim 31 (spec `minimum-averaging off`), ψ_min of Eq. 3.21 used as it is.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub local_minimum_averaging: bool,
}

/// The gains and schedules of the Ch. 7 tracker, shared with the virtual-target tracker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GradientParams {
    /// ψ*_HDC, §7.1.5.
    pub hdc_rad: f64,
    /// V_thres1 < V_thres2, §7.1.5 (Z-10).
    pub v_thres1_mps: f64,
    pub v_thres2_mps: f64,
    /// α_tg, α_temp of Eq. 7.24.
    pub alpha_tg: f64,
    pub alpha_temp: f64,
    /// K_s, K_e of Eq. 7.28 (doubled in States 1 and 5).
    pub k_s: f64,
    pub k_e: f64,
    /// K_D of Eq. 7.13 in States 1/5 (towards D_p) and 2/6 (not towards D_p).
    pub k_d_towards: f64,
    pub k_d_away: f64,
}

/// Ch. 9 virtual-target parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VirtualTarget {
    pub goal_m: Vec2,
    /// The VT moves at this speed (the UAV cruise speed) towards the goal, then stops.
    pub cruise_mps: f64,
    pub proximity_m: f64,
    pub tracker: GradientParams,
}

/// [D] §3.2 parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standoff {
    pub target: String,
    /// R, the stand-off radius (Eq. D-20).
    pub radius_m: f64,
    pub direction: OrbitDirection,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OrbitDirection {
    /// β = +1.
    CounterClockwise,
    /// β = −1.
    Clockwise,
}

/// A vehicle's own part of a CMOMMT team.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CmommtVehicle {
    /// The team this vehicle observes with.
    pub team: String,
}

// ------------------------------------------------------------------------------------------------
// Teams
// ------------------------------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Team {
    pub name: String,
    pub members: Vec<String>,
    pub kind: TeamKind,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum TeamKind {
    /// Ch. 8 cooperative tracking of one target by proximity-disk formation (Eq. 8.1–8.7).
    CoopTracking(CoopTracking),
    /// Ch. 9 rendezvous: every member at `at_m` at `time_s`.
    Rendezvous(Rendezvous),
    /// [D] §3.2 stand-off group with phase keeping (Eq. D-28–D-29).
    StandoffGroup(StandoffGroup),
    /// [D] §4.2 multi-target observation (CMOMMT).
    Observation(Observation),
    /// [D] §4.1 team / sub-team / vehicle hierarchy: hexagon tiles sized by the communication
    /// range, sub-team leaders by absolute ordering, tasks auctioned to sub-teams, failed tasks
    /// rescheduled.
    Hierarchy(Hierarchy),
}

/// [D] §4.1 hierarchy parameters (engine: `teams::hierarchy`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hierarchy {
    /// R, the maximum communication range: the hexagon tiles have diameter (2 × circumradius) R.
    pub comm_range_m: f64,
    /// The tasks: points to visit, each done when its vehicle comes within its proximity.
    pub tasks: Vec<Waypoint>,
    /// Members lost mid-mission (`lost at` on the UAV), in member order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub losses: Vec<Loss>,
}

/// A member that stops being operational at `at_s` (ends at the first dynamics step after).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Loss {
    pub vehicle: String,
    pub at_s: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoopTracking {
    pub target: String,
    pub mode: CoopMode,
    /// K_tc of Eq. 8.1 (K_dc = 1 − K_tc).
    pub k_tc: f64,
    /// α of Eq. 8.1, putting f_min (per m²) and d_min (m) on one scale.
    pub alpha: f64,
    /// Formation-line angle θ from the normal to the target heading.
    pub formation_angle_rad: f64,
    /// Step Δr_p of Eq. 8.6–8.7 and the finite-difference increment of Eq. 8.3–8.4.
    pub radius_step_m: f64,
    /// ‖∇J_t‖ below which the radii are not updated.
    pub gradient_threshold: f64,
    /// Radius of the "very small disk" around r_min each member tracks (§8.1.5).
    pub small_disk_m: f64,
    /// The §8.1.3 efficiency rule: a disk is minimised on only the threat pdfs whose 3σ circle
    /// contains its UAV (`true`, the source's), or on the whole map (`false`, the ablation of
    /// claim 42; spec `pdf subset off`). The §8.1.4 collision terms are evaluated either way.
    #[serde(default = "yes")]
    pub pdf_subset: bool,
    pub members: Vec<CoopMember>,
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoopMode {
    /// Radii adapted by Eq. 8.3–8.7.
    Cooperative,
    /// Non-cooperative (i): fixed disks centred on the target.
    Centred,
    /// Non-cooperative (ii): fixed disks one on each side of the target.
    SideBySide,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoopMember {
    pub vehicle: String,
    pub radius_init_m: f64,
    pub radius_min_m: f64,
    pub radius_max_m: f64,
    /// a_j: how far past the target the disk reaches along the formation line (0 < a < 2 r_p).
    pub overlap_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rendezvous {
    pub at_m: Vec2,
    pub time_s: f64,
    /// Arrival counts inside this distance.
    pub proximity_m: f64,
    /// T_u: virtual targets are re-planned this often.
    pub replan_s: f64,
    pub loc: Option<SourceLoc>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StandoffGroup {
    pub target: String,
    pub radius_m: f64,
    pub direction: OrbitDirection,
    /// k of Eq. D-28.
    pub phase_gain: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    pub targets: Vec<String>,
    pub behaviour: ObservationBehaviour,
    /// Beyond this range an unseen target no longer attracts (A-CMOMMT).
    pub predictive_range_m: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservationBehaviour {
    /// Parker's local force control, Eq. D-32.
    ACmommt,
    /// Kolling & Carpin: help requests and target marking.
    BCmommt,
    /// The bottleneck assignment, Eq. D-33, fixed for the mission.
    Assignment,
}

// ------------------------------------------------------------------------------------------------
// Rules and checks
// ------------------------------------------------------------------------------------------------

/// Where in the `.mission` file a rule or check was written. Reports quote it; nothing
/// downstream of the compiler interprets it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SourceLoc {
    /// 1-based line and column of the first character.
    pub line: u32,
    pub column: u32,
    /// Byte range in the file.
    pub start: u32,
    pub end: u32,
}

/// A named bounded temporal rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rule {
    pub name: String,
    pub formula: Formula,
    pub loc: SourceLoc,
    /// `vacuous ok`: a rule whose window holds no flight of its vehicles passes (vacuously)
    /// instead of being reported as not evaluable.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub vacuous_ok: bool,
}

/// Bounded temporal formulas (STL). Windows are relative to the time the formula is evaluated
/// at; a top-level formula is evaluated at t = 0. `None` window means to the end of the flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Formula {
    Compare {
        lhs: Signal,
        op: CmpOp,
        rhs: Signal,
        unit: Unit,
    },
    Not(Box<Formula>),
    And(Box<Formula>, Box<Formula>),
    Or(Box<Formula>, Box<Formula>),
    Implies(Box<Formula>, Box<Formula>),
    Always {
        window: Option<Window>,
        body: Box<Formula>,
    },
    Eventually {
        window: Option<Window>,
        body: Box<Formula>,
    },
    Until {
        window: Option<Window>,
        lhs: Box<Formula>,
        rhs: Box<Formula>,
    },
    /// Past time: `historically [a, b] φ` holds at t when φ holds over `[t − b, t − a]`; no
    /// window means since the start of the flight.
    Historically {
        window: Option<Window>,
        body: Box<Formula>,
    },
    /// Past time: `once [a, b] φ` holds at t when φ holds somewhere in `[t − b, t − a]`.
    Once {
        window: Option<Window>,
        body: Box<Formula>,
    },
    /// Past time: `φ since [a, b] ψ` holds at t when ψ held at some t' ∈ `[t − b, t − a]` and φ
    /// has held over `[t', t]`.
    Since {
        window: Option<Window>,
        lhs: Box<Formula>,
        rhs: Box<Formula>,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
}

/// The unit in which a comparison's robustness margin is reported (SI, except densities, which
/// reports show per km²).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    Dimensionless,
    Metre,
    Second,
    MetrePerSecond,
    Radian,
    /// Densities, per m² in the Plan.
    PerSquareMetre,
    /// Exposure ∫ f dt: (per m²)·s in the Plan.
    PerSquareMetreSecond,
}

/// A real-valued signal expression over the flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Signal {
    Const(f64),
    /// Mission time t.
    Time,
    /// PTEM value at the vehicle, per m² (its own copy, without collision terms).
    Ptem(String),
    /// Region index 1, 2 or 3 (A1/A2/A3) of the vehicle's position.
    Region(String),
    /// Euclidean distance between two entities, or an entity and a point.
    Dist(String, Place),
    Speed(String),
    Heading(String),
    /// Accumulated exposure ∫ f dt up to t.
    Exposure(String),
    X(String),
    Y(String),
    Alt(String),
    Neg(Box<Signal>),
    Bin(BinOp, Box<Signal>, Box<Signal>),
    Call(Func, Vec<Signal>),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Place {
    Entity(String),
    Point(Vec2),
}

/// A built-in property check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    pub kind: CheckKind,
    pub loc: SourceLoc,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "property", rename_all = "snake_case")]
pub enum CheckKind {
    /// f(r(t), t) < fr and outside every active hard zone, for every t.
    NoIncursion { vehicles: Selection },
    /// Pairwise distance ≥ `min_m` at all t (default: the collision-avoidance radius).
    Separation {
        vehicles: Selection,
        min_m: Option<f64>,
        well_clear: Option<WellClear>,
    },
    /// Waypoint and rendezvous windows feasible under the speed limits; goals reached in time.
    Reachability,
    /// Every pdf this mission produces integrates to 1 within `tolerance`.
    Normalisation { tolerance: f64 },
    /// Agreement with a blessed golden file, path relative to the spec's directory.
    Golden { path: String, tolerance_m: f64 },
    /// Every selected vehicle stays inside the mission area, at least `margin_m` from its edge.
    InsideArea { vehicles: Selection, margin_m: f64 },
    /// Every selected vehicle stays well clear of every intruder; a loss the vehicle could not
    /// have sensed in time (outside its sensor's range or field of regard) is reported as an
    /// undetectable encounter.
    WellClear {
        vehicles: Selection,
        well_clear: WellClear,
    },
}

impl WellClear {
    /// The thresholds of `check well-clear` when a spec gives none: the 500 ft NMAC bubble of
    /// the sense-and-avoid sizing as DMOD and HMD, no time criterion.
    pub const INTRUDER_DEFAULT: WellClear = WellClear {
        dmod_m: NMAC_M,
        tau_s: 0.0,
        hmd_m: NMAC_M,
    };
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Selection {
    All,
    Named { names: Vec<String> },
}

/// DO-365-style well-clear thresholds: a pair is not well clear when its horizontal distance is
/// below `dmod_m`, or when it converges with time to closest approach below `tau_s` and miss
/// distance below `hmd_m`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WellClear {
    pub dmod_m: f64,
    pub tau_s: f64,
    pub hmd_m: f64,
}

impl Plan {
    pub fn vehicle(&self, name: &str) -> Option<&Vehicle> {
        self.vehicles.iter().find(|v| v.name == name)
    }
    pub fn target(&self, name: &str) -> Option<&Target> {
        self.targets.iter().find(|v| v.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keyframes_hold_outside_and_interpolate_inside() {
        let keys = [
            Keyframe {
                t_s: 1800.0,
                value: [1900.0, 1800.0],
            },
            Keyframe {
                t_s: 2000.0,
                value: [900.0, 800.0],
            },
            Keyframe {
                t_s: 2200.0,
                value: [1900.0, 1800.0],
            },
        ];
        assert_eq!(interpolate_keyframes(&keys, 0.0), [1900.0, 1800.0]);
        assert_eq!(interpolate_keyframes(&keys, 1900.0), [1400.0, 1300.0]);
        assert_eq!(interpolate_keyframes(&keys, 2000.0), [900.0, 800.0]);
        assert_eq!(interpolate_keyframes(&keys, 5000.0), [1900.0, 1800.0]);
    }

    #[test]
    fn collision_sigma_matches_the_derived_values() {
        // Derived from [Z] §8.1.4, Eq. 8.9: fr = 0.025 /km², r_ca = 0.25 km → σ ≈ 0.0765 km (1-D), 0.0654 km (2-D).
        let fr = per_km2_to_per_m2(0.025);
        let s1 = collision_sigma_m(fr, 250.0, CollisionForm::OneD).unwrap();
        let s2 = collision_sigma_m(fr, 250.0, CollisionForm::TwoD).unwrap();
        assert!((s1 - 76.5).abs() < 0.5, "{s1}");
        assert!((s2 - 65.4).abs() < 0.5, "{s2}");
        let s3 = collision_sigma_m(fr, 10.0, CollisionForm::OneD).unwrap();
        assert!((s3 - 2.38).abs() < 0.02, "{s3}");
        // r_ca too large for fr: no root.
        assert!(collision_sigma_m(fr, 20_000.0, CollisionForm::OneD).is_none());
    }

    #[test]
    fn expr_evaluates_the_ch7_case1_law() {
        // V_t = 1000 (sin(0.00002 t) + 0.022), capped at 40 m/s.
        let law = Expr::Call(
            Func::Min,
            vec![
                Expr::Bin(
                    BinOp::Mul,
                    Box::new(Expr::Const(1000.0)),
                    Box::new(Expr::Bin(
                        BinOp::Add,
                        Box::new(Expr::Call(
                            Func::Sin,
                            vec![Expr::Bin(
                                BinOp::Mul,
                                Box::new(Expr::Const(0.00002)),
                                Box::new(Expr::Time),
                            )],
                        )),
                        Box::new(Expr::Const(0.022)),
                    )),
                ),
                Expr::Const(40.0),
            ],
        );
        assert!((law.eval(0.0) - 22.0).abs() < 1e-12);
        assert_eq!(law.eval(1000.0), 40.0);
    }
}
