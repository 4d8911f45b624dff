//! # sortie-campaign — beyond one run (issue 11)
//!
//! Uncertain values (`normal(3 km, 200 m)`, …) are carried by the Plan with their spec paths
//! ([`sortie_plan::Uncertainty`]); this crate draws them ([`draw`]: a pure function of mission
//! seed, run index and path), makes each run's Plan ([`model::Model::instantiate`]), flies and
//! checks the runs in process in parallel ([`mc`]), and decides the probabilistic rules with
//! exact Clopper–Pearson intervals ([`stats`]), for a fixed number of runs or sequentially
//! (`--runs auto`).
//!
//! Falsification (issue 15): [`search`] minimises over the unit box (CEM, CMA-ES, random),
//! [`falsify`] searches a spec's uncertain values for the lowest robustness of a rule,
//! [`counterexample`] writes a violation as a deterministic mission, and [`shrink`] reduces a
//! failing mission while the rule still fails.
//!
//! Determinism: every run is a function of (spec, run index); runs are flown in parallel but
//! their outcomes are kept in run order, so every report is the same bytes for any thread count.

pub mod counterexample;
pub mod draw;
pub mod falsify;
pub mod mc;
pub mod model;
pub mod patch;
pub mod search;
pub mod shard;
pub mod shrink;
pub mod stats;
pub mod sweep;

pub use mc::{Campaign, CampaignError, Runs};
pub use model::Model;
