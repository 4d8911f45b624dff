//! The spatiotemporal reachable set Ω(t) ([B] §2.3, §3.2; §1.10.5), with the ±30 s rule.
//!
//! `R_final(t) = R_physical(t) ∩ R_geography(t)`, B-(8), where R_physical is the lens of the two
//! disks B-(6) and R_geography the terrain rule B-(7) `h(x, y) ≤ μ_z(t) − Δh`.
//! - ±W rule (B-5): the disks are centred on μ(t_a) and μ(t_b), `t_a = max(t_s, t − W)`,
//!   `t_b = min(t_g, t + W)`, radii `v_max (t − t_a)` and `v_max (t_b − t)` (B-(4)/(5)).
//! - The terrain rule is sampled on the grid: a point passes when the terrain at the centre of
//!   its column does (the same sampling the A* uses), or when its column lies in the take-off or
//!   landing buffer (B-6: with μ_z ≈ 0 the rule would exclude everything there).
//! - A grid cell belongs to Ω(t) when its centre does; a Monte Carlo sample when its exact
//!   position does.

use super::terrain::TerrainGrid;
use super::{Disk, Strs};

/// Ω(t) at one instant, bound to the grid it is sampled on.
#[derive(Debug, Clone, Copy)]
pub struct Omega<'a> {
    pub strs: &'a Strs,
    pub tg: &'a TerrainGrid,
}

impl Disk {
    /// Signed distance inside the disk (negative outside), m.
    pub fn margin(&self, p: [f64; 2]) -> f64 {
        self.radius_m - (p[0] - self.centre_m[0]).hypot(p[1] - self.centre_m[1])
    }
}

/// The STRS parameters at `t` from the expected trajectory `mu` (horizontal position).
pub fn strs_at(
    t: f64,
    t_s: f64,
    t_g: f64,
    window_s: f64,
    vmax: f64,
    margin_m: f64,
    mu: impl Fn(f64) -> [f64; 3],
) -> Strs {
    let t_a = t_s.max(t - window_s);
    let t_b = t_g.min(t + window_s);
    let (pa, pb) = (mu(t_a), mu(t_b));
    Strs {
        a: Disk {
            t_s: t_a,
            centre_m: [pa[0], pa[1]],
            radius_m: vmax * (t - t_a).max(0.0),
        },
        b: Disk {
            t_s: t_b,
            centre_m: [pb[0], pb[1]],
            radius_m: vmax * (t_b - t).max(0.0),
        },
        terrain_limit_m: mu(t)[2] - margin_m,
    }
}

impl Omega<'_> {
    /// The terrain rule B-(7) for column `(i, j)`, buffers exempt.
    #[inline]
    pub fn terrain_ok(&self, i: usize, j: usize) -> bool {
        let c = j * self.tg.grid.nx as usize + i;
        self.tg.in_buffer[c] || self.tg.elevation[c] <= self.strs.terrain_limit_m
    }
    /// Whether a point lies in Ω(t) (its column's terrain rule, exact disks).
    pub fn contains_point(&self, p: [f64; 2]) -> bool {
        let Some((i, j)) = self.tg.grid.cell_of_xy_checked(p[0], p[1]) else {
            return false;
        };
        self.strs.a.margin(p) >= 0.0 && self.strs.b.margin(p) >= 0.0 && self.terrain_ok(i, j)
    }
    /// Whether cell `(i, j)` belongs to Ω(t) (its centre does).
    pub fn contains_cell(&self, i: usize, j: usize) -> bool {
        let c = [self.tg.grid.cx(i), self.tg.grid.cy(j)];
        self.strs.a.margin(c) >= 0.0 && self.strs.b.margin(c) >= 0.0 && self.terrain_ok(i, j)
    }
}
