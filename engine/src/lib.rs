//! # sortie-engine — flies a Plan
//!
//! The engine executes an [`plan::Plan`] (re-exported from `sortie-plan`): the PTEM threat map
//! ([`ptem`], Eq. 3.10–3.38), hard zones ([`zones`], parry2d-f64), the closed-loop vehicle model
//! ([`vehicle`], Eq. 4.1–4.10), targets ([`target`]), per-entity reproducible noise ([`noise`]),
//! target estimation and fusion ([`estimation`], Ch. 5), guidance strategies behind the
//! [`Strategy`] trait (TPS, SCH, SIM of Ch. 4 in [`tps`]), and the deterministic multi-rate loop
//! ([`sim`]) whose entry point is [`fly`], producing a [`Flight`].
//!
//! What it deliberately is not: it never parses text and never sees spans or units (everything is
//! SI, densities per m² inside, per km² in recorded samples and exposures); it does not judge
//! rules (the checker reads the [`Flight`]); it does not fly strategies it does not implement:
//! point search, gradient search, virtual target, stand-off, CMOMMT and team behaviours return
//! [`EngineError::Unsupported`]/[`EngineError::UnsupportedTeam`], never a substitute.
//!
//! Tests: unit tests next to the code; property tests, determinism, the Ch. 4 reference case
//! (`tests/ch4.rs`, scenario in `tests/CH4_SCENARIO.md`) and the Ch. 5 estimation claims
//! (`tests/estimation.rs`) under `engine/tests/`. Property tests run longer with
//! `PROPTEST_CASES=10000 cargo test -p sortie-engine`. Benchmarks: `cargo bench -p sortie-engine`.
//!
//! ## Resolutions of ambiguities (as ALGORITHMS.md §3 does)
//! - **Regions**: A3 is f ≥ fr, A1 is f ≤ fmax, A2 between; a map without fmax has no A1.
//! - **Hessian** (3.29–3.31): the analytically correct form (Z-2), checked against central
//!   differences; rotated terms are differentiated in their own axes and rotated back.
//! - **Disk minima** (§3.6): S_BM by 360-sample bracketing of f_θ plus bisection, S_LM by damped
//!   Newton from a 9 × 9 seed grid and the term means; S_min keeps every candidate within a
//!   relative 1e-9 of the least value. Uniform terms are constant in pieces: they add to values
//!   but not to derivatives.
//! - **3σ subset** (§8.1.3): [`LocalSubset`], error ≤ exp(−k²/2)·Σ peaks (stated on the type).
//! - **Guidance cutoff**: guidance snapshots skip a Gaussian where it is below
//!   1e-9·min(fmax, fr); the total error is ≤ n·that, far below any threshold compared with.
//! - **Vehicle**: exact exponential discretisation of both lags; limits are applied to commands
//!   (ψmax = turn rate × Ts, speed range, acceleration range); the lags themselves are not
//!   rate-saturated (the source's model).
//! - **TPS stopping rules** apply per direction of the alternating numbering (see [`tps`]);
//!   Arc1 speed points displace the position by (V_c + V)Δt/2 at t + Δt (Z-5).
//! - **SCH/SIM** command the vehicle's initial speed; SCH evaluates the map at t, SIM at 0.
//! - **Exposure** ∫ f dt, f in km⁻², t in s (Z-4), trapezoid at the dynamics step; the
//!   time-averaged variant divides by the end time.
//! - **Targets**: speed floored at 0, heading frozen while stopped (Z-8, Z-13).
//! - **Noise**: ChaCha8Rng seeded with the mission seed, stream = FNV-1a of the entity name;
//!   Box–Muller with libm.
//! - **Estimation**: see [`estimation`] (centred time bases, Z-7).
//! - **Collision terms** (§8.1.4): each vehicle's own PTEM copy adds a circular Gaussian (σ from
//!   Eq. 8.9) per other active vehicle, moving with that vehicle's velocity at the update.
//!   Recorded PTEM values and exposure use the map without them.

pub use sortie_plan as plan;

pub mod angle;
pub mod error;
pub mod estimation;
pub mod gradient;
pub mod noise;
pub mod point_search;
pub mod ptem;
pub mod sim;
pub mod strategy;
pub mod target;
pub mod tps;
pub mod trajectory;
pub mod vehicle;
pub mod zones;

pub use error::EngineError;
pub use estimation::{HeadingSpeedEstimator, Measurement, PositionEstimator, TargetEstimate, TargetEstimator};
pub use ptem::{DiskMinimum, LocalSubset, MinimumKind, Ptem, Snapshot};
pub use sim::{FlyOptions, fly, fly_with};
pub use strategy::{Context, Strategy, Update};
pub use trajectory::{Decision, EntityKind, Flight, Region, Sample, Trajectory, VehicleSummary};
pub use vehicle::{Command, State};
