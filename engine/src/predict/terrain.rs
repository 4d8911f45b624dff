//! The prediction grid and the terrain sampled on it (B-(1), §2.1 of [B]).
//!
//! Cells: `nx × ny × nz` boxes over the grid extent; node `(i, j, k)` is the centre of cell
//! `(i, j, k)`, `x_i = x_min + (i + ½)·dx` (B-8: "approximately 50 m" spacing read as cell
//! centres, 10 000 / 200 = 50 m). The terrain is sampled once per column at the column centre,
//! and the whole obstacle field is stored as one *floor* per column: the lowest navigable layer
//! `k_min(i, j) = min { k : z_k ≥ Z(x_i, y_j) + H_clearance }` (§1.10.2). Because terrain is a
//! height field, this column floor is an exact, compact encoding of the voxel bitmap (40 000
//! `u16`s instead of 10⁷ bits for the case grid). Inside the take-off/landing buffers the floor
//! is 0 (§1.10.2: "take-off and landing are allowed").

use super::GridSpec;
use crate::plan::{Prediction, Terrain};
use rayon::prelude::*;

/// Column floors and elevations of one prediction grid.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainGrid {
    pub grid: GridSpec,
    /// Terrain elevation at each column centre, row-major (`j * nx + i`), m.
    pub elevation: Vec<f64>,
    /// Lowest navigable layer per column (buffers included: 0 there); `nz` = fully blocked.
    pub floor: Vec<u16>,
    /// Whether the column lies in the start or goal buffer.
    pub in_buffer: Vec<bool>,
    /// For each column, the highest floor over its 3 × 3 neighbourhood (`nz` where the
    /// neighbourhood leaves the grid): a node `(i, j, k)` with `k − 1 ≥ this` and `k + 1 < nz`
    /// has all 26 neighbours navigable ("open air", the jump's fast path).
    pub floor_max3: Vec<u16>,
}

impl TerrainGrid {
    /// Sample the terrain (flat ground when the plan has none) on the prediction's grid. Rows in
    /// parallel; every value is computed independently, so the result does not depend on the
    /// thread count.
    pub fn new(grid: GridSpec, terrain: Option<&Terrain>, p: &Prediction) -> TerrainGrid {
        let (nx, ny, nz) = (grid.nx as usize, grid.ny as usize, grid.nz as usize);
        let rows: Vec<Vec<f64>> = (0..ny)
            .into_par_iter()
            .map(|j| {
                (0..nx)
                    .map(|i| terrain.map_or(0.0, |t| t.elevation([grid.cx(i), grid.cy(j)])))
                    .collect()
            })
            .collect();
        let elevation: Vec<f64> = rows.concat();
        let s = grid.cell_of_xy(p.from_m[0], p.from_m[1]);
        let g = grid.cell_of_xy(p.to_m[0], p.to_m[1]);
        let r2 = (p.buffer_cells as i64) * (p.buffer_cells as i64);
        let mut floor = vec![0u16; nx * ny];
        let mut in_buffer = vec![false; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let c = j * nx + i;
                let near = |q: (usize, usize)| {
                    let (di, dj) = (i as i64 - q.0 as i64, j as i64 - q.1 as i64);
                    di * di + dj * dj <= r2
                };
                in_buffer[c] = near(s) || near(g);
                floor[c] = if in_buffer[c] {
                    0
                } else {
                    floor_of(&grid, elevation[c] + p.clearance_m, nz)
                };
            }
        }
        let mut floor_max3 = vec![0u16; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let mut m = 0u16;
                for dj in -1i64..=1 {
                    for di in -1i64..=1 {
                        let (a, b) = (i as i64 + di, j as i64 + dj);
                        m = if a < 0 || b < 0 || a >= nx as i64 || b >= ny as i64 {
                            nz as u16
                        } else {
                            m.max(floor[b as usize * nx + a as usize])
                        };
                        if m == nz as u16 {
                            break;
                        }
                    }
                }
                floor_max3[j * nx + i] = m;
            }
        }
        TerrainGrid {
            grid,
            elevation,
            floor,
            in_buffer,
            floor_max3,
        }
    }

    /// Whether node `(i, j, k)` is navigable (§1.10.2: `z_k ≥ Z + H_clearance`, or a buffer).
    #[inline]
    pub fn free(&self, i: usize, j: usize, k: usize) -> bool {
        k >= self.floor[j * self.grid.nx as usize + i] as usize
    }
}

/// `min { k : z_k ≥ h }`, clamped to `[0, nz]`.
fn floor_of(grid: &GridSpec, h: f64, nz: usize) -> u16 {
    let k = ((h - grid.z_min_m) / grid.dz_m - 0.5).ceil();
    if k <= 0.0 {
        0
    } else if k >= nz as f64 {
        nz as u16
    } else {
        let mut k = k as usize;
        // Guard the rounding of the division: the definition is on z_k itself.
        while k > 0 && grid.cz(k - 1) >= h {
            k -= 1;
        }
        while k < nz && grid.cz(k) < h {
            k += 1;
        }
        k as u16
    }
}
