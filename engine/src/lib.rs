//! # sortie-engine — flies a Plan
//!
//! The engine executes an `engine::plan::Plan` (re-exported from `sortie-plan`): the PTEM threat
//! map, vehicles, targets, sensors, links, estimation, guidance strategies and the multi-rate
//! simulation loop, producing a [`trajectory::Flight`].
//!
//! It deliberately never parses text and never sees spans or units: everything is SI.
pub use sortie_plan as plan;

pub mod ptem;
pub mod trajectory;
pub mod zones;

pub use ptem::{DiskMinimum, LocalSubset, MinimumKind, Ptem, Snapshot};
pub use trajectory::{Decision, EntityKind, Flight, Region, Sample, Trajectory, VehicleSummary};
