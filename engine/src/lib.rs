//! # sortie-engine — flies a Plan
//!
//! The engine executes an [`plan::Plan`] (re-exported from `sortie-plan`). Its folders follow
//! the flight:
//!
//! - [`world`]: the PTEM threat map ([`world::ptem`], [Z] Eq. 3.10–3.38), hard zones
//!   ([`world::zones`], parry2d-f64) and the targets' motion ([`world::target`]);
//! - [`vehicle`]: the closed-loop vehicle model and its limits ([Z] Eq. 4.1–4.10), per-entity
//!   reproducible noise ([`vehicle::noise`]) and sense-and-avoid sizing ([`vehicle::saa`]);
//! - [`estimation`]: target estimation and fusion ([Z] Ch. 5);
//! - [`guidance`]: the [`Strategy`] trait, its factory, and one file per strategy — TPS, SCH and
//!   SIM ([`guidance::tps`], [Z] Ch. 4), point search ([`guidance::point_search`], Ch. 6),
//!   gradient search ([`guidance::gradient`], Ch. 7) with its cones ([`guidance::angle`]),
//!   virtual-target tracking ([`guidance::virtual_target`], Ch. 9), stand-off tracking
//!   ([`guidance::standoff`], [D] §3.2) and CMOMMT observation ([`guidance::cmommt`], [D] §4.2);
//!   the hard constraints every strategy's command passes (zones with their margins, the area
//!   as a geofence, sensed intruders: [`guidance::guard`]) and the TPS route around the zones
//!   ([`guidance::route`]);
//! - [`teams`]: the [`TeamBehaviour`] hook and the cooperative-tracking ([`teams::coop`]),
//!   rendezvous ([`teams::rendezvous`]), stand-off group ([`teams::standoff_group`]) and
//!   [D] §4.1 hierarchy ([`teams::hierarchy`]) teams;
//!   the CMOMMT observation team ([`ObservationTeam`]) lives with its strategy in
//!   [`guidance::cmommt`], because the robots and the team share one picture of the targets;
//! - [`predict`]: the Brownian-bridge 4-D prediction ([B]);
//! - [`sim`]: the deterministic multi-rate loop, whose entry point is [`fly`], producing a
//!   [`Flight`] ([`trajectory`]).
//!
//! Sources and equation numbers: `docs/algorithms.md` maps each equation of [Z] (Zengin 2007),
//! [D] (INDECT D2.6) and [B] (Zhu et al. 2025) to the function implementing it, and defines the
//! labels of the readings (`Z-12`, `D-7`, `B-6`) cited below and in the code.
//!
//! What it deliberately is not: it never parses text and never sees spans or units (everything is
//! SI, densities per m² inside, per km² in recorded samples and exposures); it does not judge
//! rules (the checker reads the [`Flight`]); it does not fly strategies it does not implement:
//! it returns [`EngineError::UnsupportedTeam`] (or another error), never a substitute.
//!
//! Tests: unit tests next to the code; property tests, determinism, the Ch. 4 reference case
//! (`tests/ch4.rs`, scenario in `tests/CH4_SCENARIO.md`) and the Ch. 5 estimation claims
//! (`tests/estimation.rs`), the Ch. 6/7 strategies on the Ch. 7 case-1 scenario
//! (`tests/point_search.rs`, `tests/gradient.rs`, fixtures in `tests/ch7/`), Ch. 9 virtual
//! targets and the §9.2 rendezvous (`tests/virtual_target.rs`, `tests/rendezvous.rs`, fixtures in
//! `tests/ch9/`) under `engine/tests/`. Property tests run longer with
//! `PROPTEST_CASES=10000 cargo test -p sortie-engine`. Benchmarks: `cargo bench -p sortie-engine`.
//!
//! ## Resolutions of ambiguities
//!
//! Where a source is garbled, inconsistent or silent, the choice made is written next to the
//! code it governs; one line each here.
//!
//! - **Regions, Hessian, disk minima, 3σ subset, guidance cutoff**: [`world::ptem`].
//! - **Collision terms outside the 3σ subset** (§8.1.3 vs §8.1.4): [`world::ptem::LocalSubset`].
//! - **Vehicle** (exact discretisation of the lags, limits on commands): [`vehicle`].
//! - **TPS, SCH, SIM** (stopping rules, speed points, the Ch. 4 claims and scenario):
//!   [`guidance::tps`].
//! - **Exposure** ∫ f dt, f in km⁻², t in s (Z-4): [`sim`].
//! - **Targets** (speed floored at 0, heading frozen while stopped): [`world::target`].
//! - **Noise** (one ChaCha8 stream per entity): [`vehicle::noise`].
//! - **Estimation** (centred time bases, Z-7): [`estimation`].
//! - **Target cue** at t = 0 (acquisition, on which the sources are silent): [`sim`].
//! - **Collision terms** (§8.1.4) in each vehicle's map: [`sim`].
//! - **Collision look-ahead** (extension, measured necessary): [`guidance::gradient`].
//! - **Cooperative tracking** (§8.1): [`teams::coop`].
//! - **Target prediction** r̂_t(k+1) (Z-9 i): [`guidance`].
//! - **Cones** (closed arcs, unions, nearest boundary): [`guidance::angle`].
//! - **Gradient search** (§7.1, order of the factors, no estimate yet): [`guidance::gradient`].
//! - **Point search** (§6.1, cases, no estimate yet): [`guidance::point_search`].
//! - **Virtual-target tracking** (§9.1): [`guidance::virtual_target`].
//! - **Rendezvous** (§9.2, Z-15, detours below Vmin): [`teams::rendezvous`].
//! - **Stand-off tracking** and the stand-off group's phasing ([D] §3.2): [`guidance::standoff`].
//! - **Team sensing** (what a team may read at each tick): [`teams`].
//! - **CMOMMT** ([D] §4.2) and its observation team: [`guidance::cmommt`].
//! - **Hierarchy** ([D] §4.1: hexagon size, sub-teams by start tile, the auction and its bid,
//!   spares, give-up loss, losses and rescheduling): [`teams::hierarchy`].
//! - **Sense and avoid** ([D] §2.4): [`vehicle::saa`]; sensing intruders (range, ±110° field
//!   of regard) and avoiding them: [`guidance::guard`].
//! - **Hard zones, area, intruders as constraints** (look-ahead arcs, candidate order, escape;
//!   SCH/SIM exempt): [`guidance::guard`]; routing around zones (visibility graph, re-plans):
//!   [`guidance::route`].
//! - **Brownian-bridge prediction** ([B]): [`predict`]; the per-instant audit:
//!   [`predict::report`]; the Fig. 10 sampled trajectories (the bridge's Markov transition,
//!   truncated at each step): [`predict::sample_path`].
//! - **Bearing triangulation and the CV Kalman filter** ([D] §3.1, Q white-noise acceleration,
//!   D-5): [`estimation::indect`].

// `!(x > 0.0)` is how the engine refuses NaN together with the values it excludes (a NaN
// compares false, so the negation takes the refusing branch); `partial_cmp` would spell the same
// thing at length.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub use sortie_plan as plan;

pub mod bearings;
pub mod error;
pub mod estimation;
pub mod guidance;
pub mod predict;
pub mod sim;
pub mod simd;
pub mod teams;
pub mod trajectory;
pub mod vehicle;
pub mod world;

pub use error::EngineError;
pub use estimation::{
    HeadingSpeedEstimator, Measurement, PositionEstimator, TargetEstimate, TargetEstimator,
};
pub use guidance::angle::{AngleInterval, AngleSet};
pub use guidance::cmommt::{Assignment, CmommtStrategy, ObservationTeam, bottleneck_assignment};
pub use guidance::gradient::{GradientSearch, GradientTracker, TrackInput};
pub use guidance::point_search::PointSearchStrategy;
pub use guidance::standoff::{
    StandoffStrategy, alpha_root, lvf, lvf_elliptical, orbit_matrix, phase_speed,
};
pub use guidance::virtual_target::{
    BelowVmin, RendezvousPlan, VirtualTargetPath, VirtualTargetStrategy, detour_corner,
    required_speed,
};
pub use guidance::{Context, Strategy, Update};
pub use predict::{PredictionOutput, predict};
pub use sim::{FlyOptions, fly, fly_with};
pub use teams::TeamBehaviour;
pub use teams::rendezvous::RendezvousTeam;
pub use teams::standoff_group::StandoffGroupTeam;
pub use trajectory::TeamSummary;
pub use trajectory::{
    Decision, DecisionRef, Decisions, EntityKind, Factor, FactorValue, Flight, NumFmt, Region,
    Sample, SampleRef, Samples, Trajectory, VehicleSummary,
};
pub use vehicle::{Command, State};
pub use world::ptem::{DiskMinimum, LocalSubset, MinimumKind, Ptem, Snapshot};
