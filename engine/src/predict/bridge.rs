//! The Brownian-bridge horizontal distribution ([B] §2.4; §1.10.6–1.10.7) on the grid cells.
//!
//! - B-(9): `[x, y] ~ N(μ(t), σ²(t) I)`; the mean is the planned 4-D trajectory μ(t) (B-3,
//!   replacing the straight line of B-(10)/(11)).
//! - B-(12) with the diffusion coefficient of B-3: `σ²(t) = D (t − t_s)(t_g − t)/(t_g − t_s)`.
//! - B-(13) is integrated exactly over each cell with Φ differences (the separable Gaussian:
//!   `P(cell) = [Φ(b_x) − Φ(a_x)]·[Φ(b_y) − Φ(a_y)]`), before masking (§1.10.7's second option),
//!   Φ(x) = ½ erfc(−x/√2) with libm (DEPENDENCIES.md pitfall 6).
//! - B-(14)–(17): cells outside Ω(t) get 0; the rest are divided by the mass in Ω(t), so they
//!   sum to 1 (B-(16)). The mass in Ω(t) before renormalisation is reported. An Ω(t) without mass
//!   gives an empty pdf (B-6: reported as a normalisation failure, never a division by 0).
//! - Support: a window of ±(⌈6σ/Δ⌉ + 1) cells around the cell of μ(t) (clipped to the grid):
//!   outside it the mass is below 2·Φ(−6) ≈ 2e-9 per axis. For the case study σ ≤ 13.85 m and
//!   Δ = 50 m, so the window is 7 × 7 cells. Rows of large windows are computed in parallel and
//!   reduced in index order (DEPENDENCIES.md pitfall 3).

use super::strs::Omega;
use super::{CellMass, GridSpec};
use rayon::prelude::*;

/// Standard normal cdf, Φ(x) = ½ erfc(−x/√2).
#[inline]
pub fn phi_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x * std::f64::consts::FRAC_1_SQRT_2)
}

/// Standard normal density φ(x).
#[inline]
pub fn phi_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// P(lo ≤ X < hi) for X ~ N(mu, sigma²); sigma = 0 is the point mass at mu. Upper tails use the
/// complement so small masses keep their digits.
pub fn interval_mass(lo: f64, hi: f64, mu: f64, sigma: f64) -> f64 {
    if sigma <= 0.0 {
        return if lo <= mu && mu < hi { 1.0 } else { 0.0 };
    }
    let (a, b) = ((lo - mu) / sigma, (hi - mu) / sigma);
    if a > 0.0 {
        phi_cdf(-a) - phi_cdf(-b)
    } else {
        phi_cdf(b) - phi_cdf(a)
    }
}

/// The bridge standard deviation, B-(12) with diffusion `d` (m²/s).
pub fn sigma(t: f64, t_s: f64, t_g: f64, d: f64) -> f64 {
    if t_g <= t_s {
        return 0.0;
    }
    (d * ((t - t_s) * (t_g - t) / (t_g - t_s)).max(0.0)).sqrt()
}

/// The truncated, renormalised cell pdf at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct CellPdf {
    /// Inclusive window `[i0, j0, i1, j1]`.
    pub window: [u32; 4],
    /// Cells of Ω(t) with positive mass, row-major order, masses summing to 1.
    pub cells: Vec<CellMass>,
    /// ∬ p_orig over the window (≈ 1 unless the grid edge clips it).
    pub window_mass: f64,
    /// ∬_{Ω(t)} p_orig, the mass before renormalisation (B-(15)'s denominator).
    pub mass_in_omega: f64,
    /// Every window cell's p_orig mass, row-major, for the RMSE.
    pub window_orig: Vec<f64>,
}

/// Half-width of the support window in cells.
pub fn window_half(sigma: f64, cell: f64) -> i64 {
    // Saturating: a huge (or NaN) sigma is clipped by the grid below, never an overflow.
    let w = (6.0 * sigma / cell).ceil();
    if w.is_nan() {
        1
    } else {
        (w.min(1e15) as i64).saturating_add(1)
    }
}

/// B-(13)–(17) on the cells of the ±6σ window around `mu`.
pub fn cell_pdf(grid: &GridSpec, mu: [f64; 2], sigma: f64, omega: &Omega<'_>) -> CellPdf {
    let (ci, cj) = grid.cell_of_xy(mu[0], mu[1]);
    let (wi, wj) = (window_half(sigma, grid.dx_m), window_half(sigma, grid.dy_m));
    let i0 = (ci as i64).saturating_sub(wi).max(0) as usize;
    let i1 = (ci as i64).saturating_add(wi).min(grid.nx as i64 - 1) as usize;
    let j0 = (cj as i64).saturating_sub(wj).max(0) as usize;
    let j1 = (cj as i64).saturating_add(wj).min(grid.ny as i64 - 1) as usize;
    let px: Vec<f64> = (i0..=i1)
        .map(|i| interval_mass(grid.x_edge(i), grid.x_edge(i + 1), mu[0], sigma))
        .collect();
    let row = |j: usize| -> Vec<(f64, bool)> {
        let py = interval_mass(grid.y_edge(j), grid.y_edge(j + 1), mu[1], sigma);
        (i0..=i1)
            .map(|i| (px[i - i0] * py, omega.contains_cell(i, j)))
            .collect()
    };
    let rows: Vec<Vec<(f64, bool)>> = if j1 - j0 >= 64 {
        (j0..=j1).into_par_iter().map(row).collect()
    } else {
        (j0..=j1).map(row).collect()
    };
    let mut window_mass = 0.0;
    let mut mass_in_omega = 0.0;
    let mut window_orig = Vec::with_capacity(rows.len() * (i1 - i0 + 1));
    for r in &rows {
        for &(m, inside) in r {
            window_mass += m;
            if inside {
                mass_in_omega += m;
            }
            window_orig.push(m);
        }
    }
    let mut cells = Vec::new();
    if mass_in_omega > 0.0 {
        for (dj, r) in rows.iter().enumerate() {
            for (di, &(m, inside)) in r.iter().enumerate() {
                if inside && m > 0.0 {
                    cells.push(CellMass {
                        i: (i0 + di) as u32,
                        j: (j0 + dj) as u32,
                        mass: m / mass_in_omega,
                    });
                }
            }
        }
    }
    CellPdf {
        window: [i0 as u32, j0 as u32, i1 as u32, j1 as u32],
        cells,
        window_mass,
        mass_in_omega,
        window_orig,
    }
}
