//! Bounded work: what a Plan will cost to fly and check, and the limits it must stay within.
//!
//! One mechanism serves every input: after lowering, [`estimate`] adds up the work (numeric
//! *samples*: integration steps, guidance candidate evaluations × map terms, rule evaluations,
//! prediction cells and draws) and the peak memory of the Plan, part by part. When a total passes
//! its [`Limits`], the compiler refuses with `E0501` (work) or `E0502` (memory) at the value
//! responsible for the largest part (the step, the dynamics step, a prediction's `cells`,
//! `samples` or `output step`, …), naming the estimate and the limit. What the compiler reads
//! itself is bounded too: a source longer than [`Limits::source_bytes`] is refused before it is
//! parsed (`E0503`), a polygon with more than [`MAX_POLYGON_VERTICES`] vertices (`E0504`, its
//! simplicity test is quadratic), and values below a resolution floor or above a ceiling
//! ([`floors`]) are `E0505`.
//!
//! The model is deliberately simple and conservative (an upper bound of the engine's work within
//! a small factor, not a prediction of run time); `docs/reliability.md` lists it with the
//! defaults. The defaults are sized for a 2-core machine with a few GiB to spare; `sortie`
//! overrides them with `--limit-memory` and `--limit-samples`.

use sortie_plan as plan;

/// Upper bounds on what one mission may cost. [`Limits::default`] is what `sortie` uses unless
/// told otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Peak memory of a flight and its predictions, bytes (default [`DEFAULT_MEMORY_BYTES`]).
    pub memory_bytes: u64,
    /// Work, in numeric samples (default [`DEFAULT_SAMPLES`]).
    pub samples: u64,
    /// Largest source file read, bytes (default [`DEFAULT_SOURCE_BYTES`]).
    pub source_bytes: u64,
}

/// 4 GiB.
pub const DEFAULT_MEMORY_BYTES: u64 = 4 << 30;
/// 2·10¹⁰ samples: the largest reference spec needs about 3·10⁸; on the 2-core calibration
/// machine 10⁹ samples of PTEM-dominated work took 9–18 s, so this is 3–6 minutes of flying
/// (docs/reliability.md, "Calibration").
pub const DEFAULT_SAMPLES: u64 = 20_000_000_000;
/// 8 MiB of `.mission` text (the reference specs are below 10 KiB).
pub const DEFAULT_SOURCE_BYTES: u64 = 8 << 20;
/// Most vertices of one polygon zone.
pub const MAX_POLYGON_VERTICES: usize = 4096;

impl Default for Limits {
    fn default() -> Self {
        Limits {
            memory_bytes: DEFAULT_MEMORY_BYTES,
            samples: DEFAULT_SAMPLES,
            source_bytes: DEFAULT_SOURCE_BYTES,
        }
    }
}

/// Resolution floors and ceilings: magnitudes outside them are refused (`E0505`) with the bound
/// stated. Floors sit far below any value a mission means and far above the subnormal range;
/// they keep a typo (`1e-320 km`) from turning into an infinite density or a hang.
pub mod floors {
    /// Every time step (`step`, `dynamics step`, `estimation period`, a prediction's
    /// `output step` and `window`): 1 ms.
    pub const TIME_STEP_S: f64 = 1e-3;
    /// A Gaussian threat's sigma: 1 mm.
    pub const SIGMA_M: f64 = 1e-3;
    /// `fr` and `fmax`: 10⁻¹² per km² (10⁻¹⁸ per m²).
    pub const DENSITY_PER_M2: f64 = 1e-18;
    /// A prediction's diffusion: 10⁻⁶ m²/s ..
    pub const DIFFUSION_MIN_M2PS: f64 = 1e-6;
    /// .. 10⁹ m²/s (σ of a 1000 s bridge ≈ 500 km).
    pub const DIFFUSION_MAX_M2PS: f64 = 1e9;
    /// Any angle (heading, bearing, rotation): |a| ≤ 10⁶ rad; beyond, one ulp is more than
    /// 10⁻¹⁰ rad and the direction is noise.
    pub const ANGLE_MAX_RAD: f64 = 1e6;
    /// Any length coordinate or extent (area, start, waypoint, grid): |x| ≤ 10⁹ m.
    pub const LENGTH_MAX_M: f64 = 1e9;
}

/// Which value of the spec a part of the estimate depends on most (the diagnostic points there).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Culprit {
    /// A mission setting: `"step"`, `"dynamics step"`, `"duration"`.
    Mission(&'static str),
    /// A setting of prediction `name`: `"cells"`, `"samples"`, `"output step"`.
    Prediction(String, &'static str),
    /// The rule at this index in the Plan.
    Rule(usize),
}

/// One part of an estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    pub what: String,
    pub samples: f64,
    pub bytes: f64,
    pub culprit: Culprit,
}

/// The work and memory a Plan needs, by part.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Estimate {
    pub parts: Vec<Part>,
}

impl Estimate {
    pub fn samples(&self) -> f64 {
        self.parts.iter().map(|p| p.samples).sum()
    }
    pub fn bytes(&self) -> f64 {
        self.parts.iter().map(|p| p.bytes).sum()
    }
}

/// Bytes kept per recorded vehicle sample: the sample, the guidance decision and its factors.
/// Calibrated (docs/reliability.md, "Calibration"): with row-form trajectories peak resident
/// memory above the program's own ≈ 6 MiB came to 0.7–1.8 KiB per vehicle sample (the most,
/// ch7-case2), and this was 4 KiB. Since trajectories are stored column-wise (issue 16: interned
/// states and factor names, 6.6× less at the median, 4.5× at the worst vehicle) the
/// `trajectories` case of `cli/tests/estimate.rs` measures ≈ 0.37 KiB per vehicle sample, which
/// put 4 KiB beyond the stated 8× over-estimate; 2 KiB kept every measured peak below the
/// estimate with the worst row-form figure's margin (1.8 KiB / 4.5 ≈ 0.4 KiB, ×5). With factor
/// values stored as numbers and the checker sharing the position columns (issue 16, 2026-12-25)
/// that case's peak fell to 9.1 MB against 73.9 MB estimated (8.1×, past the bound again), so it
/// is 1.5 KiB: 6.5× there, and ≈ 4× the worst vehicle of `cargo bench -p sortie-engine --bench
/// trajectory_memory` (4.35 MiB per 12,000 rows ≈ 0.37 KiB per row).
pub const BYTES_PER_VEHICLE_SAMPLE: f64 = 1536.0;
/// Bytes kept per recorded target sample (no decisions; the sample and its estimate columns).
pub const BYTES_PER_TARGET_SAMPLE: f64 = 256.0;
/// Bytes per prediction grid voxel during A* (g-score, parent, closed bit, terrain).
pub const BYTES_PER_VOXEL: f64 = 16.0;
/// Bytes per (x, y) cell of a prediction instant's pdf, kept for each instant.
pub const BYTES_PER_CELL: f64 = 24.0;
/// Draws per prediction instant at least (the largest n of the RMSE curve).
pub const MIN_DRAWS: f64 = 10_000.0;

/// Map-term evaluations of one disk minimisation (`Snapshot::disk_minima`: 360 boundary
/// samples with gradients, bisection at each sign change, descents from up to 81 interior
/// seeds), in candidate units. Calibrated (docs/reliability.md, "Calibration"): ch8-coop and
/// ch8-noncoop took 1,108 and 615 s per 10⁹ estimated samples while they were counted as 64
/// candidates per member, about 75× and 40× the TPS missions' 9–18 s; with 2N² and N²
/// minimisations per step for N members, that is 1,100–1,300 each.
pub const DISK_MINIMUM_CANDIDATES: f64 = 1200.0;
/// The Ch. 7 tracker's work per update (risk cone, local-minimum look-ahead, admissible
/// headings), in candidate units: calibrated on ch7-case1..3 and ch9-virtual-target, which took
/// 33–82 s per 10⁹ estimated samples at 64 (4–5× the TPS missions').
pub const TRACKER_CANDIDATES: f64 = 256.0;

/// The per-step work a team adds to member `vehicle`, in candidate units: a `coop-tracking`
/// member keeps every member's disk (Ch. 8 §8.2.1, decentralised), so it minimises the PTEM on
/// N disks each update, and on N more for the forward differences of Eq. 8.3–8.4 when the mode
/// is cooperative.
fn team_candidates(plan: &plan::Plan, vehicle: &str) -> f64 {
    plan.teams
        .iter()
        .filter(|t| t.members.iter().any(|m| m == vehicle))
        .map(|t| match &t.kind {
            plan::TeamKind::CoopTracking(c) => {
                let n = c.members.len() as f64;
                let disks = match c.mode {
                    plan::CoopMode::Cooperative => 2.0 * n,
                    _ => n,
                };
                disks * DISK_MINIMUM_CANDIDATES
            }
            _ => 0.0,
        })
        .sum()
}

// The q beyond which the engine takes a §8.1.4 collision term as exactly 0: its reach is
// σ·√(2·750) (one constant, shared with the engine's collision grid).
use plan::COLLISION_Q_ZERO;
/// How far a vehicle is assumed to stray from the hull of its start and waypoints (threat
/// detours, collision avoidance) when its collision corridor is drawn.
const COLLISION_STRAY_M: f64 = 1000.0;
/// Pairs of corridors compared at most while counting (≈ 0.1 s); a fleet whose corridors
/// overlap more than this is counted as all-pairs.
const COLLISION_PAIR_BUDGET: u64 = 50_000_000;

/// The §8.1.4 collision terms each vehicle's map evaluation visits, per vehicle (Plan order).
///
/// **Model.** The engine puts every vehicle's collision term in one uniform grid over the
/// means, cells of side R = σ·√(2·750) (beyond R a term is exactly 0), rebuilt at each update;
/// an evaluation at a point visits the terms in the cells of the square of half-width ≈ R around
/// it, so terms whose means are within ≈ 2R per axis (`engine/src/world/ptem/collision.rs`).
/// A vehicle flying waypoints (tps, sch, sim) or a virtual target to its goal stays near the
/// hull of its start and those points: its *corridor* is their bounding box widened by R +
/// [`COLLISION_STRAY_M`], so two vehicles can visit each other's term only if their corridors
/// meet. Any other guidance (tracking, stand-off, teams) may go anywhere: its corridor is the
/// whole plane. A vehicle is counted with every other whose corridor meets its own (at most
/// U − 1, the all-pairs count of the loop before the grid): near-linear in U for a fleet whose
/// members keep to their own part of the area, U − 1 each for one that converges. What the
/// model does not see: a vehicle straying more than [`COLLISION_STRAY_M`] from its hull.
fn collision_terms(plan: &plan::Plan) -> Vec<f64> {
    let n = plan.vehicles.len();
    let all = vec![(n as f64 - 1.0).max(0.0); n];
    let Some(c) = plan.map.collision else {
        return vec![0.0; n];
    };
    let Some(sigma) = plan::collision_sigma_m(plan.map.fr_per_m2, c.radius_m, c.form) else {
        return all;
    };
    let pad = sigma * (2.0 * COLLISION_Q_ZERO).sqrt() + COLLISION_STRAY_M;
    let inf = f64::INFINITY;
    let boxes: Vec<[f64; 4]> = plan
        .vehicles
        .iter()
        .map(|v| {
            let points: Vec<plan::Vec2> = match &v.guidance {
                plan::Guidance::Tps(w) | plan::Guidance::Sch(w) | plan::Guidance::Sim(w) => {
                    w.waypoints.iter().map(|p| p.at_m).collect()
                }
                plan::Guidance::VirtualTarget(t) => vec![t.goal_m],
                _ => return [-inf, inf, -inf, inf],
            };
            let mut b = [
                v.start.at_m[0],
                v.start.at_m[0],
                v.start.at_m[1],
                v.start.at_m[1],
            ];
            for p in points {
                b = [
                    b[0].min(p[0]),
                    b[1].max(p[0]),
                    b[2].min(p[1]),
                    b[3].max(p[1]),
                ];
            }
            let b = [b[0] - pad, b[1] + pad, b[2] - pad, b[3] + pad];
            // A NaN corridor meets every other.
            if b.iter().any(|x| x.is_nan()) {
                [-inf, inf, -inf, inf]
            } else {
                b
            }
        })
        .collect();
    // Sweep along x: corridors sorted by their left edge, each compared with those to its
    // right whose left edge is not past its right edge.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| boxes[i][0].total_cmp(&boxes[j][0]));
    let mut count = vec![0.0; n];
    let mut compared = 0u64;
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if boxes[j][0] > boxes[i][1] {
                break;
            }
            compared += 1;
            if compared > COLLISION_PAIR_BUDGET {
                return all;
            }
            if boxes[j][2] <= boxes[i][3] && boxes[i][2] <= boxes[j][3] {
                count[i] += 1.0;
                count[j] += 1.0;
            }
        }
    }
    count
}

/// Estimate the work and memory of flying and checking `plan` (all arithmetic in `f64`, so an
/// absurd plan gives a huge number, never an overflow).
pub fn estimate(plan: &plan::Plan) -> Estimate {
    let mut parts = Vec::new();
    let d = plan.duration_s.max(0.0);
    let steps = (d / plan.step_s).ceil() + 1.0;
    let ticks = (d / plan.dynamics_step_s).ceil() + 1.0;
    let nv = plan.vehicles.len() as f64;
    let nt = plan.targets.len() as f64;
    let vertices: usize = plan
        .map
        .zones
        .iter()
        .map(|z| match &z.shape {
            plan::Shape::Polygon { vertices_m } => vertices_m.len(),
            _ => 1,
        })
        .sum();
    // Map terms of every vehicle's evaluations: the shared ones, and its collision terms.
    let shared = 1.0 + plan.map.threats.len() as f64 + vertices as f64;
    let collision = collision_terms(plan);
    let per_vehicle: Vec<f64> = plan
        .vehicles
        .iter()
        .map(|v| {
            let own = match &v.guidance {
                plan::Guidance::Tps(w) | plan::Guidance::Sch(w) | plan::Guidance::Sim(w) => {
                    f64::from(w.heading_points) * f64::from(w.speed_points.max(1))
                }
                plan::Guidance::PointSearch(p) => f64::from(p.search_points),
                plan::Guidance::Gradient(_) | plan::Guidance::VirtualTarget(_) => {
                    TRACKER_CANDIDATES
                }
                _ => 64.0,
            };
            own + team_candidates(plan, &v.name)
        })
        .collect();
    let candidates: f64 = per_vehicle.iter().sum();
    // Σ over vehicles of (candidates + 1) × (shared + collision terms), and the mean term count.
    let evaluations: f64 = per_vehicle
        .iter()
        .zip(&collision)
        .map(|(c, k)| (c + 1.0) * (shared + k))
        .sum();
    let terms = if candidates + nv > 0.0 {
        evaluations / (candidates + nv)
    } else {
        shared
    };
    // Dynamics integration of every entity at every dynamics step.
    parts.push(Part {
        what: format!("{ticks} dynamics steps × {} vehicles and targets", nv + nt),
        samples: ticks * (nv + nt) * 8.0,
        bytes: 0.0,
        culprit: Culprit::Mission("dynamics step"),
    });
    // Guidance: every candidate of every vehicle against every map term, each step; and the
    // recorded trajectories.
    parts.push(Part {
        what: format!(
            "{steps} guidance steps × {candidates} candidates × {} map terms",
            (terms * 10.0).round() / 10.0
        ),
        samples: steps * evaluations,
        bytes: steps * (nv * BYTES_PER_VEHICLE_SAMPLE + nt * BYTES_PER_TARGET_SAMPLE),
        culprit: Culprit::Mission("step"),
    });
    // Rules and checks: each evaluated over every recorded sample (several terms each).
    for (i, _) in plan.rules.iter().enumerate() {
        parts.push(Part {
            what: "a rule over the flight".into(),
            samples: steps * 16.0,
            bytes: steps * 16.0,
            culprit: Culprit::Rule(i),
        });
    }
    parts.push(Part {
        what: "the checks over the flight".into(),
        samples: plan.checks.len() as f64 * steps * (nv * nv + terms),
        bytes: 0.0,
        culprit: Culprit::Mission("step"),
    });
    for p in &plan.predictions {
        let [nx, ny, nz] = p.grid_cells.map(f64::from);
        let voxels = nx * ny * nz;
        parts.push(Part {
            what: format!("prediction `{}`: A* over {voxels} voxels", p.name),
            samples: voxels * 27.0,
            bytes: voxels * BYTES_PER_VOXEL,
            culprit: Culprit::Prediction(p.name.clone(), "cells"),
        });
        let instants = ((p.to_t_s - p.from_t_s).max(0.0) / p.output_step_s).ceil() + 1.0;
        parts.push(Part {
            what: format!(
                "prediction `{}`: {instants} instants × {} cells",
                p.name,
                nx * ny
            ),
            samples: instants * nx * ny * 4.0,
            bytes: instants * nx * ny * BYTES_PER_CELL,
            culprit: Culprit::Prediction(p.name.clone(), "output step"),
        });
        let draws = f64::from(p.samples).max(MIN_DRAWS);
        parts.push(Part {
            what: format!(
                "prediction `{}`: {instants} instants × {draws} draws",
                p.name
            ),
            samples: instants * draws * 8.0,
            bytes: instants * f64::from(p.samples) * 24.0 + draws * 48.0,
            culprit: Culprit::Prediction(p.name.clone(), "samples"),
        });
    }
    Estimate { parts }
}

/// A human-readable count: `3.6e12`, `4.0 GiB`.
pub fn human_count(x: f64) -> String {
    if x < 1e6 {
        format!("{x:.0}")
    } else {
        format!("{x:.1e}")
    }
}

/// Bytes as `512 MiB`, `4.0 GiB`, `1.2e9 GiB`.
pub fn human_bytes(x: f64) -> String {
    const GIB: f64 = (1u64 << 30) as f64;
    const MIB: f64 = (1u64 << 20) as f64;
    if x >= 1e6 * GIB {
        format!("{:.1e} GiB", x / GIB)
    } else if x >= GIB {
        format!("{:.1} GiB", x / GIB)
    } else if x >= MIB {
        format!("{:.0} MiB", x / MIB)
    } else {
        format!("{x:.0} B")
    }
}

/// Parse a size as given on the command line: `4G`, `512M`, `1024K`, `2GiB`, `1000000`.
pub fn parse_size(s: &str) -> Option<u64> {
    let t = s.trim();
    let lower = t.to_ascii_lowercase();
    let lower = lower
        .strip_suffix("ib")
        .or_else(|| lower.strip_suffix('b'))
        .unwrap_or(&lower);
    let (num, mul) = match lower.chars().last()? {
        'k' => (&lower[..lower.len() - 1], 1u64 << 10),
        'm' => (&lower[..lower.len() - 1], 1 << 20),
        'g' => (&lower[..lower.len() - 1], 1 << 30),
        't' => (&lower[..lower.len() - 1], 1 << 40),
        _ => (lower, 1),
    };
    let v: f64 = num.trim().parse().ok()?;
    let bytes = v * mul as f64;
    (v.is_finite() && v >= 0.0 && bytes < u64::MAX as f64).then_some(bytes as u64)
}

/// Parse a count: `1e9`, `2000000000`, `2_000_000`.
pub fn parse_count(s: &str) -> Option<u64> {
    let t: String = s.trim().chars().filter(|c| *c != '_').collect();
    let v: f64 = t.parse().ok()?;
    (v.is_finite() && v >= 0.0 && v < u64::MAX as f64).then_some(v as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_counts_parse() {
        assert_eq!(parse_size("4G"), Some(4 << 30));
        assert_eq!(parse_size("512MiB"), Some(512 << 20));
        assert_eq!(parse_size("1000"), Some(1000));
        assert_eq!(parse_size("-1G"), None);
        assert_eq!(parse_size("lots"), None);
        assert_eq!(parse_count("1e9"), Some(1_000_000_000));
        assert_eq!(parse_count("2_000"), Some(2000));
        assert_eq!(parse_count("nan"), None);
    }
}
