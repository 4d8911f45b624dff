//! Probabilistic 4-D trajectory prediction by Brownian-bridge motion ([B] §2, Zhu et al. 2025).
//!
//! [`predict`] runs the two stages of [B] for one `predict` block of the Plan:
//! 1. **Planning**: the terrain B-(1) sampled on the voxel grid ([`terrain`]), the improved 3-D
//!    A* with the weighted heuristic B-(2)/(3) and jump expansion ([`astar`]), Laplacian
//!    smoothing with the altitude re-check ([`smooth`]), the accelerate/cruise/decelerate timing
//!    of §2.4 ([`timing`]) and clamped cubic splines through the timed points giving the expected
//!    trajectory μ(t) ([`spline`]).
//! 2. **Prediction** at every output instant: the reachable set Ω(t) with the ±30 s rule
//!    B-(4)–(8) ([`strs`]), the bridge distribution B-(9)–(13) truncated and renormalised on Ω(t)
//!    B-(14)–(17) on the grid cells ([`bridge`]), the truncated-normal altitude B-(18)–(22)
//!    ([`altitude`]), Monte Carlo samples and the RMSE-vs-n curve ([`monte_carlo`]).
//! 3. **Continuous sampled trajectories** (Fig. 10): whole paths drawn step by step from the
//!    bridge's Markov transition, each step truncated to Ω(t), the exact terrain rule and the
//!    v_max disk around the previous point ([`sample_path`]).
//!
//! Decisions are listed below ("Resolutions of ambiguities").
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Brownian-bridge prediction** ([B] §2; readings B-1–B-10):
//!   - Grid: node = cell centre, `x_i = x_min + (i + ½)Δx` (B-8); the terrain B-(1) without a
//!     ½ in the exponent (B-1, as [`plan::Terrain::elevation`](crate::plan::Terrain::elevation)) sampled once per column; the
//!     voxel bitmap is one floor layer per column (terrain is a height field).
//!   - Buffers (B-6): columns within `buffer` cells (Euclidean, index space) of the start and
//!     goal columns are navigable at every height in the A* and exempt from the STRS terrain
//!     rule; the A* start/goal voxels are the cells containing `from`/`to`, and the path's first
//!     and last points are replaced by the exact `from`/`to`.
//!   - A* (B-2): weights as given (B-2a), metres throughout (B-2c), edge cost = Euclidean jump
//!     length, no corner cutting; jumps stop at obstacles, the goal, the goal's row/column/plane
//!     and wherever the 3 × 3 × 3 obstacle pattern changes (B-2d, a superset of JPS forced
//!     neighbours); no pruning of directions; closed nodes are not reopened. Near-optimal only
//!     (B-2b); `tests/predict.rs` compares it with the plain A*.
//!   - Smoothing runs on the jump path expanded into unit voxel steps (on the few jump points,
//!     100 iterations would pull kilometre-long chords through terrain); the altitude re-check
//!     raises smoothed points to `Z(x, y) + H_clearance` (exact terrain) outside the buffers.
//!   - Timing (B-9): horizontal three-phase law on the cumulative horizontal distance,
//!     deceleration mirrored, triangular profile when `S_total < 2 d_acc`; [B] gives no vertical
//!     formulas or vertical cruise speed, so `vertical accel` is carried but unused and altitude
//!     follows the path points; knots less than 1 µs apart (vertical steps) are merged.
//!   - μ(t): clamped cubic splines with zero end slopes (start and end at rest), held outside
//!     [t_s, t_g]. The bridge's t_g is the timing's arrival `t_s + t_total`, not the spec's
//!     `to … at` time, which is reported beside it (`scheduled_arrival_s`).
//!   - Variance B-(12) times the `diffusion` coefficient (B-3); instants are the interior
//!     multiples of `output step` (σ = 0 at both ends: the positions are known).
//!   - Ω(t) (B-5, B-6): ±W disks clamped at the mission ends; the terrain rule is evaluated at
//!     the column centre; a cell belongs to Ω(t) when it meets both disks (testing its centre
//!     lost Ω(t) near arrival, where the B-(5) disk is smaller than half a cell). Cell masses are exact Φ
//!     differences over the ±(⌈6σ/Δ⌉ + 1)-cell window, then masked and renormalised (B-(15)); an
//!     empty Ω(t) gives an empty pdf, reported by the normalisation check (B-6).
//!   - Altitude: B-(18) with max(0, ·) as written, 64 bins, exact Φ differences, renormalised.
//!   - Monte Carlo: one ChaCha8 stream per prediction ("predict:" + name), instant k at word
//!     position k·2⁴⁰; cells drawn by the pdf, positions by the conditional Gaussian inside the
//!     cell, redrawn into both disks; altitude by the conditional quantile. RMSE over the window
//!     cells (B-10), 1600 draws per instant for the curve, `samples` kept in the output.

pub mod altitude;
pub mod astar;
pub mod bridge;
pub mod monte_carlo;
pub mod report;
pub mod sample_path;
pub mod smooth;
pub mod spline;
pub mod strs;
pub mod terrain;
pub mod timing;

use crate::error::EngineError;
use crate::plan::{self, Plan};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use spline::{Ends, Spline};
use strs::Omega;
use terrain::TerrainGrid;
use timing::Timing;

/// The prediction grid: cells of `dx × dy × dz` from the minimum corner; node = cell centre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    pub x_min_m: f64,
    pub y_min_m: f64,
    pub z_min_m: f64,
    pub dx_m: f64,
    pub dy_m: f64,
    pub dz_m: f64,
    pub nx: u32,
    pub ny: u32,
    pub nz: u32,
}

impl GridSpec {
    /// From a `predict` block; `None` unless the extent and the cell counts are usable.
    pub fn of(p: &plan::Prediction) -> Option<GridSpec> {
        let [nx, ny, nz] = p.grid_cells;
        let a = &p.grid_area;
        let (w, h, d) = (
            a.x_max_m - a.x_min_m,
            a.y_max_m - a.y_min_m,
            p.grid_z_m[1] - p.grid_z_m[0],
        );
        let ok = nx > 0
            && ny > 0
            && nz > 0
            && nz < u16::MAX as u32
            && (nx as u64) * (ny as u64) * (nz as u64) < u32::MAX as u64;
        (ok && w > 0.0 && h > 0.0 && d > 0.0 && w.is_finite() && h.is_finite() && d.is_finite())
            .then(|| GridSpec {
                x_min_m: a.x_min_m,
                y_min_m: a.y_min_m,
                z_min_m: p.grid_z_m[0],
                dx_m: w / nx as f64,
                dy_m: h / ny as f64,
                dz_m: d / nz as f64,
                nx,
                ny,
                nz,
            })
    }
    pub fn cx(&self, i: usize) -> f64 {
        self.x_min_m + (i as f64 + 0.5) * self.dx_m
    }
    pub fn cy(&self, j: usize) -> f64 {
        self.y_min_m + (j as f64 + 0.5) * self.dy_m
    }
    pub fn cz(&self, k: usize) -> f64 {
        self.z_min_m + (k as f64 + 0.5) * self.dz_m
    }
    pub fn x_edge(&self, i: usize) -> f64 {
        self.x_min_m + i as f64 * self.dx_m
    }
    pub fn y_edge(&self, j: usize) -> f64 {
        self.y_min_m + j as f64 * self.dy_m
    }
    fn index(v: f64, min: f64, d: f64, n: u32) -> usize {
        (((v - min) / d).floor().max(0.0) as usize).min(n as usize - 1)
    }
    /// The cell containing `(x, y)`, clamped into the grid.
    pub fn cell_of_xy(&self, x: f64, y: f64) -> (usize, usize) {
        (
            Self::index(x, self.x_min_m, self.dx_m, self.nx),
            Self::index(y, self.y_min_m, self.dy_m, self.ny),
        )
    }
    /// The cell containing `(x, y)`, `None` outside the grid.
    pub fn cell_of_xy_checked(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let (fx, fy) = (
            (x - self.x_min_m) / self.dx_m,
            (y - self.y_min_m) / self.dy_m,
        );
        (fx >= 0.0 && fy >= 0.0 && fx < self.nx as f64 && fy < self.ny as f64)
            .then(|| self.cell_of_xy(x, y))
    }
    /// The layer containing `z`, clamped.
    pub fn layer_of(&self, z: f64) -> usize {
        Self::index(z, self.z_min_m, self.dz_m, self.nz)
    }
}

/// One point of a 4-D trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point4 {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

/// One STRS disk, B-(4)–(6) with the ±30 s rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Disk {
    /// The instant whose expected position is the centre (t − W or t + W, clamped).
    pub t_s: f64,
    pub centre_m: [f64; 2],
    pub radius_m: f64,
}

/// Ω(t)'s parameters at one instant: both disks and the terrain rule `h ≤ terrain_limit_m`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Strs {
    pub a: Disk,
    pub b: Disk,
    /// μ_z(t) − Δh, B-(7).
    pub terrain_limit_m: f64,
}

/// One grid cell's probability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CellMass {
    pub i: u32,
    pub j: u32,
    pub mass: f64,
}

/// The discretised altitude marginal, B-(18)–(21).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Altitude {
    pub z_lower_m: f64,
    pub z_upper_m: f64,
    pub sigma_m: f64,
    /// a_z, b_z of B-(20).
    pub a: f64,
    pub b: f64,
    /// Φ(b_z) − Φ(a_z).
    pub phi_mass: f64,
    /// Mean of the truncated normal.
    pub mean_m: f64,
    /// Bin width; bin k is `[z_lower + k·bin, z_lower + (k+1)·bin]`.
    pub bin_m: f64,
    /// Bin masses, summing to 1.
    pub masses: Vec<f64>,
}

/// The prediction at one output instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Instant {
    pub t_s: f64,
    /// μ(t), m.
    pub mu_m: [f64; 3],
    /// Bridge σ_xy(t), B-(12), m.
    pub sigma_m: f64,
    pub strs: Strs,
    /// Inclusive support window `[i0, j0, i1, j1]` (±(⌈6σ/Δ⌉ + 1) cells around μ's cell).
    pub window: [u32; 4],
    /// The truncated, renormalised pdf: the cells of Ω(t) in the window with positive mass.
    pub cells: Vec<CellMass>,
    /// ∬ p_orig over the window.
    pub window_mass: f64,
    /// ∬_{Ω(t)} p_orig: the mass before renormalisation.
    pub mass_in_omega: f64,
    pub altitude: Altitude,
    /// Monte Carlo samples (x, y, z), m: `samples` of them (none when Ω(t) carries no mass).
    pub samples: Vec<[f64; 3]>,
}

/// One point of the RMSE-vs-n curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RmsePoint {
    pub n: u32,
    pub rmse: f64,
    /// The multinomial expectation sqrt(Σ p(1 − p)/(N n)).
    pub expected: f64,
}

/// A* figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SearchStats {
    pub expanded: u64,
    pub pushed: u64,
    pub jump_points: u32,
    pub voxels: u32,
    /// g(goal), m.
    pub cost_m: f64,
    /// Smoothed points raised back to terrain + clearance.
    pub raised_points: u32,
}

/// Everything [`predict`] produces for one `predict` block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PredictionOutput {
    pub name: String,
    pub grid: GridSpec,
    /// Buffer radius, cells (columns within it around the start/goal columns are exempt).
    pub buffer_cells: u32,
    pub start_m: [f64; 3],
    pub goal_m: [f64; 3],
    pub departure_s: f64,
    /// Departure + t_total of the timing law: the predicted arrival, t_g of the bridge.
    pub arrival_s: f64,
    /// The `to … at` time of the spec, for comparison.
    pub scheduled_arrival_s: f64,
    /// S_total, the horizontal length of the smoothed path, m.
    pub horizontal_length_m: f64,
    /// 3-D length of the smoothed path, m.
    pub length_m: f64,
    /// Straight-line horizontal distance start → goal, m.
    pub straight_line_m: f64,
    pub search: SearchStats,
    /// The planned 4-D path: the smoothed, timed path points (the spline knots).
    pub path: Vec<Point4>,
    /// μ(t) every `output_step_s` from departure, and at arrival.
    pub expected: Vec<Point4>,
    /// The interior output instants (the endpoints are known: σ = 0 there).
    pub instants: Vec<Instant>,
    pub rmse: Vec<RmsePoint>,
}

fn bad(p: &plan::Prediction, what: impl std::fmt::Display) -> EngineError {
    EngineError::InvalidPlan {
        message: format!("prediction `{}`: {what}", p.name),
    }
}

/// The expected trajectory μ(t): three clamped splines, held at the ends outside [t_s, t_g].
#[derive(Debug, Clone)]
pub struct Mean {
    sx: Spline,
    sy: Spline,
    sz: Spline,
    t0: f64,
    t1: f64,
}

impl Mean {
    pub fn new(path: &[Point4]) -> Option<Mean> {
        let t: Vec<f64> = path.iter().map(|p| p.t_s).collect();
        let col = |f: fn(&Point4) -> f64| path.iter().map(f).collect::<Vec<f64>>();
        let e = Ends::Clamped(0.0, 0.0);
        Some(Mean {
            sx: Spline::new(&t, &col(|p| p.x_m), e)?,
            sy: Spline::new(&t, &col(|p| p.y_m), e)?,
            sz: Spline::new(&t, &col(|p| p.z_m), e)?,
            t0: t[0],
            t1: t[t.len() - 1],
        })
    }
    pub fn at(&self, t: f64) -> [f64; 3] {
        let t = crate::vehicle::clamp_or_nan(t, self.t0, self.t1);
        [self.sx.eval(t), self.sy.eval(t), self.sz.eval(t)]
    }
}

/// The planning stage's result.
#[derive(Debug, Clone)]
pub struct Planned {
    pub tg: TerrainGrid,
    pub search: SearchStats,
    pub path: Vec<Point4>,
    pub timing: Timing,
    pub length_m: f64,
}

/// Stage 1: grid, A*, smoothing, altitude re-check, timing (§2.1–2.2, §2.4 of [B]).
pub fn plan_path(plan: &Plan, p: &plan::Prediction) -> Result<Planned, EngineError> {
    let grid = GridSpec::of(p).ok_or_else(|| {
        bad(
            p,
            "the grid needs a positive extent and 1 ≤ cells with nx·ny·nz < 2³²",
        )
    })?;
    if !(p.cruise_mps > 0.0 && p.accel_h_mps2 > 0.0 && p.vmax_mps > 0.0 && p.output_step_s > 0.0) {
        return Err(bad(
            p,
            "cruise speed, acceleration, vmax and output step must be positive",
        ));
    }
    let inside = |q: [f64; 3]| {
        grid.cell_of_xy_checked(q[0], q[1]).is_some()
            && q[2] >= grid.z_min_m
            && q[2] <= grid.z_min_m + grid.nz as f64 * grid.dz_m
    };
    if !inside(p.from_m) || !inside(p.to_m) {
        return Err(bad(p, "`from` and `to` must lie inside the grid"));
    }
    let tg = TerrainGrid::new(grid, plan.terrain.as_ref(), p);
    let vox = |q: [f64; 3]| {
        let (i, j) = grid.cell_of_xy(q[0], q[1]);
        [i as u32, j as u32, grid.layer_of(q[2]) as u32]
    };
    let found = astar::search(&tg, vox(p.from_m), vox(p.to_m), p.heuristic_weights, true)
        .ok_or_else(|| bad(p, "no collision-free path from `from` to `to` on the grid"))?;
    // Voxel centres, with the exact endpoints in place of their voxels' centres.
    let mut pts: Vec<[f64; 3]> = found
        .voxels
        .iter()
        .map(|v| {
            [
                grid.cx(v[0] as usize),
                grid.cy(v[1] as usize),
                grid.cz(v[2] as usize),
            ]
        })
        .collect();
    if pts.len() == 1 {
        pts.push(pts[0]);
    }
    let last = pts.len() - 1;
    pts[0] = p.from_m;
    pts[last] = p.to_m;
    let mut pts = smooth::laplacian(&pts, p.smoothing_alpha, p.smoothing_iterations);
    let terrain = plan.terrain.as_ref();
    let raised = smooth::enforce_clearance(&mut pts, |x, y| {
        let (i, j) = grid.cell_of_xy(x, y);
        (!tg.in_buffer[j * grid.nx as usize + i])
            .then(|| terrain.map_or(0.0, |t| t.elevation([x, y])) + p.clearance_m)
    });
    // Timing by cumulative horizontal distance; knots closer than 1 µs in time (purely vertical
    // steps) are merged, keeping the later point (the exact goal stays last).
    let mut s_cum = Vec::with_capacity(pts.len());
    let (mut s, mut len3) = (0.0, 0.0);
    s_cum.push(0.0);
    for w in pts.windows(2) {
        let (dx, dy, dz) = (w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]);
        s += dx.hypot(dy);
        len3 += (dx * dx + dy * dy + dz * dz).sqrt();
        s_cum.push(s);
    }
    let timing = Timing {
        v_h: p.cruise_mps,
        a_h: p.accel_h_mps2,
        s_total: s,
    };
    let mut path: Vec<Point4> = Vec::with_capacity(pts.len());
    for (q, &sq) in pts.iter().zip(&s_cum) {
        let t = p.from_t_s + timing.t_of_s(sq);
        let pt = Point4 {
            t_s: t,
            x_m: q[0],
            y_m: q[1],
            z_m: q[2],
        };
        let n = path.len();
        if n > 0 && t - path[n - 1].t_s < 1e-6 {
            // A vertical step: the later point replaces the earlier (never the exact start).
            if n > 1 {
                path[n - 1] = Point4 {
                    t_s: path[n - 1].t_s.max(t),
                    ..pt
                };
            }
        } else {
            path.push(pt);
        }
    }
    if path.len() < 2 {
        return Err(bad(
            p,
            "`from` and `to` coincide horizontally: nothing to predict",
        ));
    }
    let search = SearchStats {
        expanded: found.expanded,
        pushed: found.pushed,
        jump_points: found.jump_points as u32,
        voxels: found.voxels.len() as u32,
        cost_m: found.cost_m,
        raised_points: raised as u32,
    };
    Ok(Planned {
        tg,
        search,
        path,
        timing,
        length_m: len3,
    })
}

/// One output instant (stage 2), `k` its index among the instants (the Monte Carlo stream
/// position).
pub fn predict_instant(
    plan: &Plan,
    p: &plan::Prediction,
    tg: &TerrainGrid,
    mean: &Mean,
    t_s: f64,
    t_g: f64,
    t: f64,
    k: usize,
) -> Instant {
    instant_with_draws(plan, p, tg, mean, t_s, t_g, t, k).0
}

/// [`predict_instant`] and every Monte Carlo draw (for the RMSE curve; the instant keeps the
/// first `samples`).
fn instant_with_draws(
    plan: &Plan,
    p: &plan::Prediction,
    tg: &TerrainGrid,
    mean: &Mean,
    t_s: f64,
    t_g: f64,
    t: f64,
    k: usize,
) -> (Instant, Vec<[f64; 3]>) {
    let mu = mean.at(t);
    let sigma = bridge::sigma(t, t_s, t_g, p.diffusion_m2ps);
    let strs = strs::strs_at(t, t_s, t_g, p.strs_window_s, p.vmax_mps, p.margin_m, |u| {
        mean.at(u)
    });
    let omega = Omega { strs: &strs, tg };
    let pdf = bridge::cell_pdf(&tg.grid, [mu[0], mu[1]], sigma, &omega);
    let altitude = altitude::altitude(mu[2], p.altitude_band_m[0], p.altitude_band_m[1]);
    let n_draw =
        (p.samples as usize).max(monte_carlo::RMSE_N[monte_carlo::RMSE_N.len() - 1] as usize);
    let mut sampler = monte_carlo::Sampler::new(plan.seed, &p.name, k);
    let mut samples = monte_carlo::draw(
        &mut sampler,
        n_draw,
        mu,
        sigma,
        &pdf.cells,
        &omega,
        (altitude.z_lower_m, altitude.z_upper_m, altitude.sigma_m),
    );
    // Keep every draw for the RMSE curve on the side; the output carries `samples` of them.
    let all = samples.clone();
    samples.truncate(p.samples as usize);
    let instant = Instant {
        t_s: t,
        mu_m: mu,
        sigma_m: sigma,
        strs,
        window: pdf.window,
        cells: pdf.cells,
        window_mass: pdf.window_mass,
        mass_in_omega: pdf.mass_in_omega,
        altitude,
        samples,
    };
    (instant, all)
}

/// The analytic p* of an instant on its window cells, row-major.
fn window_p_star(inst: &Instant) -> Vec<f64> {
    let [i0, j0, i1, j1] = inst.window.map(|v| v as usize);
    let w = i1 - i0 + 1;
    let mut v = vec![0.0; w * (j1 - j0 + 1)];
    for c in &inst.cells {
        v[(c.j as usize - j0) * w + (c.i as usize - i0)] = c.mass;
    }
    v
}

/// Predict one `predict` block of the Plan ([B] §2–§4).
pub fn predict(plan: &Plan, p: &plan::Prediction) -> Result<PredictionOutput, EngineError> {
    let planned = plan_path(plan, p)?;
    let path = planned.path;
    let mean = Mean::new(&path).ok_or_else(|| bad(p, "the timed path cannot be interpolated"))?;
    let t_s = p.from_t_s;
    let t_g = path[path.len() - 1].t_s;
    let grid = planned.tg.grid;
    // Interior instants t_s + kΔ < t_g (σ = 0 at the endpoints: the positions are known).
    let mut times = Vec::new();
    let mut k = 1u64;
    loop {
        let t = t_s + k as f64 * p.output_step_s;
        if t >= t_g - 1e-9 {
            break;
        }
        times.push(t);
        k += 1;
    }
    let tg = &planned.tg;
    let results: Vec<(Instant, Vec<(f64, f64)>)> = times
        .par_iter()
        .enumerate()
        .map(|(k, &t)| {
            let (inst, all) = instant_with_draws(plan, p, tg, &mean, t_s, t_g, t, k);
            let p_star = window_p_star(&inst);
            let curve = monte_carlo::RMSE_N
                .iter()
                .map(|&n| {
                    monte_carlo::rmse2(&all, n as usize, inst.window, &p_star, |x, y| {
                        grid.cell_of_xy(x, y)
                    })
                })
                .collect();
            (inst, curve)
        })
        .collect();
    let mut instants = Vec::with_capacity(results.len());
    let mut sums = vec![(0.0, 0.0); monte_carlo::RMSE_N.len()];
    for (inst, curve) in results {
        for (acc, c) in sums.iter_mut().zip(&curve) {
            acc.0 += c.0;
            acc.1 += c.1;
        }
        instants.push(inst);
    }
    let m = instants.len().max(1) as f64;
    let rmse = monte_carlo::RMSE_N
        .iter()
        .zip(&sums)
        .map(|(&n, s)| RmsePoint {
            n,
            rmse: (s.0 / m).sqrt(),
            expected: (s.1 / m).sqrt(),
        })
        .collect();
    let mut expected = Vec::new();
    let mut k = 0u64;
    loop {
        let t = (t_s + k as f64 * p.output_step_s).min(t_g);
        let q = mean.at(t);
        expected.push(Point4 {
            t_s: t,
            x_m: q[0],
            y_m: q[1],
            z_m: q[2],
        });
        if t >= t_g {
            break;
        }
        k += 1;
    }
    Ok(PredictionOutput {
        name: p.name.clone(),
        grid,
        buffer_cells: p.buffer_cells,
        start_m: p.from_m,
        goal_m: p.to_m,
        departure_s: t_s,
        arrival_s: t_g,
        scheduled_arrival_s: p.to_t_s,
        horizontal_length_m: planned.timing.s_total,
        length_m: planned.length_m,
        straight_line_m: (p.to_m[0] - p.from_m[0]).hypot(p.to_m[1] - p.from_m[1]),
        search: planned.search,
        path,
        expected,
        instants,
        rmse,
    })
}
