//! What a flight produces: per-entity [`Trajectory`]s with their samples and guidance decisions,
//! and per-vehicle [`VehicleSummary`]s. These are the engine's output form; the checker reads
//! them, the CLI writes them as CSV/JSON (one column per field of [`Sample`]).
//!
//! A trajectory is stored column-wise ([`Samples`], [`Decisions`]; issue 16): one `Vec<f64>` per
//! float field (a field that never changes, such as a 2-D vehicle's absent altitude, holds one
//! value), the state and the factor names as ids into a per-trajectory table, the factor values
//! as the numbers they are ([`FactorValue`]: an `f64` column and a rule id byte per value, the
//! text printed only when read). Rows are read by value ([`SampleRef`], [`DecisionRef`]); the position
//! columns as slices ([`Samples::ts`], [`Samples::xs`], [`Samples::ys`]). The serde form is the
//! row form it replaced, byte for byte (`tests/trajectory_columns.rs`).

use serde::{Deserialize, Serialize};

mod columns;
mod factor;
pub use columns::{
    DecisionRef, Decisions, DecisionsIter, FactorValues, Factors, FactorsIter, Interner, SampleRef,
    Samples, SamplesIter,
};
pub use factor::{Factor, FactorValue, ListLayout, NumFmt};

/// Region of the threat map at a point (Eq. 3.13–3.15).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Region {
    A1,
    A2,
    A3,
}

impl Region {
    /// Index 1, 2 or 3, the value of the `region(u)` signal.
    pub fn index(self) -> u8 {
        match self {
            Region::A1 => 1,
            Region::A2 => 2,
            Region::A3 => 3,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Region::A1 => "A1",
            Region::A2 => "A2",
            Region::A3 => "A3",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EntityKind {
    Vehicle,
    Target,
    /// Non-cooperative traffic (`intruder`), flown like a target.
    Intruder,
}

/// One recorded sample, owned (the row form: what [`Samples::push`] takes and
/// [`SampleRef::to_sample`] gives). Field order and meaning are the trajectory file's columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: Option<f64>,
    pub heading_rad: f64,
    pub speed_mps: f64,
    pub heading_cmd_rad: Option<f64>,
    pub speed_cmd_mps: Option<f64>,
    pub ptem_per_km2: f64,
    pub region: Region,
    /// Decision state or case of the guidance strategy at the last update.
    pub state: Option<String>,
    pub target_est_x_m: Option<f64>,
    pub target_est_y_m: Option<f64>,
}

/// One guidance update's explanation, owned: the state chosen, the factors that chose it, and the
/// command (its explanation). Stored in a [`Decisions`] table, read back as a [`DecisionRef`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    pub t_s: f64,
    pub state: String,
    /// (factor, value) pairs in the order the rule evaluated them, e.g. ("risk", "LOW").
    pub factors: Vec<(String, String)>,
    pub heading_cmd_rad: f64,
    pub speed_cmd_mps: f64,
}

/// Everything recorded for one entity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    pub entity: String,
    pub kind: EntityKind,
    pub samples: Samples,
    pub decisions: Decisions,
}

impl Trajectory {
    pub fn new(entity: impl Into<String>, kind: EntityKind) -> Trajectory {
        Trajectory {
            entity: entity.into(),
            kind,
            samples: Samples::new(),
            decisions: Decisions::new(),
        }
    }
    /// Bytes the samples and decisions hold on the heap, counted from capacities (what was asked
    /// of the allocator, without its per-chunk overhead); the entity name included.
    pub fn heap_bytes(&self) -> usize {
        self.entity.capacity() + self.samples.heap_bytes() + self.decisions.heap_bytes()
    }
    /// Give back the columns' spare capacity (the engine does at the end of a flight).
    pub fn shrink_to_fit(&mut self) {
        self.samples.shrink_to_fit();
        self.decisions.shrink_to_fit();
    }
}

/// Per-vehicle figures of merit ([Z] §4.2, §8.2: exposure, length, time in proximity).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleSummary {
    pub name: String,
    pub strategy: String,
    /// ∫ f(r(t), t) dt with f in km⁻² and t in s (Z-4).
    pub exposure: f64,
    /// The time-averaged variant, exposure / flight time (Ch. 8's TEL).
    pub exposure_mean: f64,
    pub length_m: f64,
    pub end_time_s: f64,
    /// Time inside the proximity disk, where the strategy has one.
    pub time_in_proximity_s: Option<f64>,
    /// Whether the vehicle finished its task (last waypoint reached, rendezvous made).
    pub finished: bool,
    /// The vehicle was lost mid-mission (then `finished` is false). Serialised only when true,
    /// so the JSON of every flight without losses is unchanged.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub lost: bool,
    /// ∫ f dt along the tracked target's path over the vehicle's flight (same units and
    /// trapezoid at h as `exposure`); TELR = exposure / target_exposure. None: no target.
    #[serde(default)]
    pub target_exposure: Option<f64>,
}

/// The result of flying a Plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flight {
    pub mission: String,
    pub seed: u64,
    /// Vehicles first (in Plan order), then targets (in Plan order).
    pub trajectories: Vec<Trajectory>,
    pub summaries: Vec<VehicleSummary>,
    /// One per `predict` block, in Plan order ([`crate::predict`]).
    #[serde(default)]
    pub predictions: Vec<crate::predict::PredictionOutput>,
    /// One per team that reports figures of merit, in Plan order (e.g. CMOMMT's metric A).
    #[serde(default)]
    pub teams: Vec<TeamSummary>,
}

/// Per-team figures of merit: (name, value) in a stable order, e.g. `A` (Eq. D-31, the
/// time-averaged number of targets observed) for an observation team.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamSummary {
    pub name: String,
    /// The team kind as written in specs.
    pub kind: String,
    pub metrics: std::collections::BTreeMap<String, f64>,
}

impl TeamSummary {
    pub fn new(name: &str, kind: &str) -> TeamSummary {
        TeamSummary {
            name: name.into(),
            kind: kind.into(),
            metrics: Default::default(),
        }
    }
}

impl Flight {
    pub fn trajectory(&self, entity: &str) -> Option<&Trajectory> {
        self.trajectories.iter().find(|t| t.entity == entity)
    }
}
