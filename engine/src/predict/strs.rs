//! The spatiotemporal reachable set Ω(t) ([B] §2.3, §3.2; §1.10.5), with the ±30 s rule.
//!
//! `R_final(t) = R_physical(t) ∩ R_geography(t)`, B-(8), where R_physical is the lens of the two
//! disks B-(6) and R_geography the terrain rule B-(7) `h(x, y) ≤ μ_z(t) − Δh`.
//! - ±W rule (B-5): the disks are centred on μ(t_a) and μ(t_b), `t_a = max(t_s, t − W)`,
//!   `t_b = min(t_g, t + W)`, radii `v_max (t − t_a)` and `v_max (t_b − t)` (B-(4)/(5)).
//! - The terrain rule is sampled on the grid: a point passes when the terrain at the centre of
//!   its column does (the same sampling the A* uses), or when its column lies in the take-off or
//!   landing buffer (B-6: with μ_z ≈ 0 the rule would exclude everything there).
//! - A grid cell belongs to Ω(t) when it meets both disks (and its column passes the terrain
//!   rule); a Monte Carlo sample when its exact position lies in Ω(t).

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
    /// Whether cell `(i, j)` belongs to Ω(t): it meets both disks (the least distance from each
    /// disk's centre to the cell's rectangle is within its radius) and its column passes the
    /// terrain rule. Testing the centre alone lost Ω(t) entirely near the endpoints, where the
    /// disk of B-(5) shrinks below half a cell: with 50 m cells the prediction had no mass at
    /// 795 s, one second before its arrival at 796 s.
    pub fn contains_cell(&self, i: usize, j: usize) -> bool {
        let g = &self.tg.grid;
        let (x0, y0) = (g.x_edge(i), g.y_edge(j));
        let (x1, y1) = (x0 + g.dx_m, y0 + g.dy_m);
        let meets = |d: &super::Disk| {
            let dx = (x0 - d.centre_m[0]).max(d.centre_m[0] - x1).max(0.0);
            let dy = (y0 - d.centre_m[1]).max(d.centre_m[1] - y1).max(0.0);
            dx.hypot(dy) <= d.radius_m
        };
        meets(&self.strs.a) && meets(&self.strs.b) && self.terrain_ok(i, j)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Disk, GridSpec, Strs};
    use super::*;

    /// `contains_cell` says a cell meets both disks; the oracle samples the cell on a 201 × 201
    /// lattice and asks whether some lattice point lies in each disk (a point within a disk's
    /// radius), so it can only miss a meeting narrower than the lattice step (0.25 m here).
    #[test]
    fn a_cell_belongs_when_it_meets_both_disks() {
        let grid = GridSpec {
            x_min_m: 0.0,
            y_min_m: 0.0,
            z_min_m: 0.0,
            dx_m: 50.0,
            dy_m: 50.0,
            dz_m: 10.0,
            nx: 8,
            ny: 8,
            nz: 1,
        };
        let tg = TerrainGrid {
            grid,
            elevation: vec![0.0; 64],
            floor: vec![0; 64],
            in_buffer: vec![false; 64],
            floor_max3: vec![0; 64],
        };
        let mut disagreements = 0;
        for (k, (ca, ra, cb, rb)) in [
            ([200.0, 200.0], 510.0, [200.0, 200.0], 17.0),
            ([100.0, 120.0], 80.0, [180.0, 150.0], 30.0),
            ([0.0, 0.0], 5.0, [10.0, 0.0], 500.0),
            ([213.0, 187.0], 3.0, [213.0, 187.0], 3.0),
        ]
        .into_iter()
        .enumerate()
        {
            let strs = Strs {
                a: Disk {
                    t_s: 0.0,
                    centre_m: ca,
                    radius_m: ra,
                },
                b: Disk {
                    t_s: 0.0,
                    centre_m: cb,
                    radius_m: rb,
                },
                terrain_limit_m: 1e9,
            };
            let om = Omega {
                strs: &strs,
                tg: &tg,
            };
            let mut any = false;
            for j in 0..8 {
                for i in 0..8 {
                    let meets = |c: [f64; 2], r: f64| {
                        (0..=200).any(|u| {
                            (0..=200).any(|v| {
                                let x = 50.0 * i as f64 + 0.25 * u as f64;
                                let y = 50.0 * j as f64 + 0.25 * v as f64;
                                (x - c[0]).hypot(y - c[1]) <= r
                            })
                        })
                    };
                    let want = meets(ca, ra) && meets(cb, rb);
                    any |= want;
                    if om.contains_cell(i, j) != want {
                        disagreements += 1;
                        eprintln!("case {k}: cell ({i}, {j}) says {}", om.contains_cell(i, j));
                    }
                }
            }
            assert!(any, "case {k} meets no cell");
        }
        assert_eq!(disagreements, 0);
    }
}
