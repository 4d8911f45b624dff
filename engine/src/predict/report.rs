//! What a prediction shows from outside ([B] §2.4, §4; issue 14 item 3): the per-instant audit
//! of the distribution (normalisation error, mass outside the reachable set) recomputed from the
//! output. The continuous sampled trajectories of [B] Fig. 10 are [`super::sample_path`]'s.
//!
//! - **Audit.** For every interior instant: `|Σ p_cell − 1|` and `|Σ p_z − 1|` (B-(16), B-(21)
//!   renormalised); the mass the output pdf puts on cells that are *not* in Ω(t), with Ω(t)
//!   rebuilt from the instant's STRS and the terrain sampled again on the grid (0 when the
//!   truncation B-(14)/(15) is right); the Monte Carlo samples outside Ω(t) (0 when the sampler
//!   respects it); and the share of the untruncated bridge B-(13) that Ω(t) cuts off,
//!   `1 − ∬_Ω p_orig` (what the truncation removed, B-3: "only the terrain mask can matter").

use super::PredictionOutput;
use super::strs::Omega;
use super::terrain::TerrainGrid;
use crate::plan::{self, Plan};
use serde::{Deserialize, Serialize};

/// The audit of one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InstantAudit {
    pub t_s: f64,
    /// `|Σ p_cell − 1|` of the horizontal pdf (1 when Ω(t) carries no mass).
    pub normalisation_error: f64,
    /// `|Σ p_z − 1|` of the altitude marginal.
    pub altitude_normalisation_error: f64,
    /// Mass of the output pdf on cells outside Ω(t) (Ω rebuilt from the STRS and the terrain).
    pub mass_outside_reachable: f64,
    /// Monte Carlo samples outside Ω(t).
    pub samples_outside_reachable: u32,
    /// `1 − ∬_Ω(t) p_orig`: the share of the untruncated bridge the truncation removed.
    pub bridge_mass_cut: f64,
}

/// The audit of every interior instant of `out`, the prediction of block `p` of `plan`.
pub fn audit(plan: &Plan, p: &plan::Prediction, out: &PredictionOutput) -> Vec<InstantAudit> {
    let tg = TerrainGrid::new(out.grid, plan.terrain.as_ref(), p);
    out.instants
        .iter()
        .map(|inst| {
            let omega = Omega {
                strs: &inst.strs,
                tg: &tg,
            };
            let h: f64 = inst.cells.iter().map(|c| c.mass).sum();
            let z: f64 = inst.altitude.masses.iter().sum();
            let err = |s: f64| if s.is_finite() { (s - 1.0).abs() } else { 1.0 };
            InstantAudit {
                t_s: inst.t_s,
                normalisation_error: err(h),
                altitude_normalisation_error: err(z),
                mass_outside_reachable: inst
                    .cells
                    .iter()
                    .filter(|c| !omega.contains_cell(c.i as usize, c.j as usize))
                    .map(|c| c.mass)
                    .sum(),
                samples_outside_reachable: inst
                    .samples
                    .iter()
                    .filter(|s| !omega.contains_point([s[0], s[1]]))
                    .count() as u32,
                bridge_mass_cut: (1.0 - inst.mass_in_omega).max(0.0),
            }
        })
        .collect()
}
