//! What a prediction shows from outside ([B] §2.4, §4; issue 14 item 3): the per-instant audit
//! of the distribution (normalisation error, mass outside the reachable set) recomputed from the
//! output, and the continuous sampled trajectories of [B] Fig. 10.
//!
//! - **Audit.** For every interior instant: `|Σ p_cell − 1|` and `|Σ p_z − 1|` (B-(16), B-(21)
//!   renormalised); the mass the output pdf puts on cells that are *not* in Ω(t), with Ω(t)
//!   rebuilt from the instant's STRS and the terrain sampled again on the grid (0 when the
//!   truncation B-(14)/(15) is right); the Monte Carlo samples outside Ω(t) (0 when the sampler
//!   respects it); and the share of the untruncated bridge B-(13) that Ω(t) cuts off,
//!   `1 − ∬_Ω p_orig` (what the truncation removed, B-3: "only the terrain mask can matter").
//! - **Trajectories** (Fig. 10, §1.10.9: "sample positions at fixed time intervals, interpolate
//!   with 3-D splines"). Trajectory `j` is μ(t) plus the deviation of the `j`-th Monte Carlo
//!   sample from μ at each interior instant, the deviations (0 at departure and arrival, where
//!   the positions are known) joined by natural cubic splines per axis and evaluated every
//!   `step_s`. The deviations, not the positions, are interpolated, so a trajectory follows the
//!   planned path's bends between instants (interpolating the samples alone would cut the
//!   corners of μ between two instants 2 min apart).

use super::spline::{Ends, Spline};
use super::strs::Omega;
use super::terrain::TerrainGrid;
use super::{Point4, PredictionOutput};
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

/// `count` continuous sampled trajectories (Fig. 10), each evaluated every `step_s` from
/// departure to arrival (arrival included). Fewer when the instants hold fewer samples.
pub fn sampled_trajectories(out: &PredictionOutput, count: usize, step_s: f64) -> Vec<Vec<Point4>> {
    let Some(mean) = super::Mean::new(&out.path) else {
        return Vec::new();
    };
    let (t0, t1) = (out.departure_s, out.arrival_s);
    let n = out
        .instants
        .iter()
        .map(|i| i.samples.len())
        .min()
        .unwrap_or(0)
        .min(count);
    let mut times = vec![t0];
    times.extend(out.instants.iter().map(|i| i.t_s));
    times.push(t1);
    let mut grid = Vec::new();
    let mut k = 0u64;
    loop {
        let t = (t0 + k as f64 * step_s).min(t1);
        grid.push(t);
        if t >= t1 || !(step_s > 0.0) {
            break;
        }
        k += 1;
    }
    (0..n)
        .filter_map(|j| {
            let dev = |c: usize| -> Option<Spline> {
                let mut d = vec![0.0];
                d.extend(out.instants.iter().map(|i| i.samples[j][c] - i.mu_m[c]));
                d.push(0.0);
                Spline::new(&times, &d, Ends::Natural)
            };
            let (sx, sy, sz) = (dev(0)?, dev(1)?, dev(2)?);
            Some(
                grid.iter()
                    .map(|&t| {
                        let m = mean.at(t);
                        Point4 {
                            t_s: t,
                            x_m: m[0] + sx.eval(t),
                            y_m: m[1] + sy.eval(t),
                            z_m: m[2] + sz.eval(t),
                        }
                    })
                    .collect(),
            )
        })
        .collect()
}
