//! Monte Carlo sampling of prob(x, y, z) = p(x, y | t)·p(z | t) (B-(22)) and the RMSE
//! convergence curve ([B] §4; §1.10.9, B-10).
//!
//! - Stream: `ChaCha8Rng::seed_from_u64(mission seed)`, `set_stream(FNV-1a("predict:" + name))`,
//!   and instant `k` starts at word position `k·2⁴⁰`, so instants are independent and can be
//!   computed in parallel with identical bits on any thread count. Only uniforms and libm's
//!   erfc are used, so the bits do not depend on the platform.
//! - Horizontal: a cell is drawn with the probability of the truncated, renormalised cell pdf
//!   (B-(15) on the grid), then the position inside it from the bridge Gaussian conditioned on
//!   the cell (per axis, by inverting the conditional cdf with bisection on Φ differences). Where
//!   a cell straddles a disk boundary the position is redrawn until it lies in both disks (after
//!   64 tries: the cell's point nearest a disk's centre, or its centre, that lies in Ω(t)), so
//!   every sample lies in Ω(t) exactly (P0010 judges each). The cell counts are therefore exactly multinomial in the cell pdf.
//! - Altitude: the truncated normal B-(21) by the same conditional inversion on the band.
//! - RMSE (B-10): `RMSE_k(n) = sqrt((1/N_cells) Σ_c (p̂_n(c) − p*(c))²)` over the instant's ±6σ
//!   window cells, `p̂_n(c) = count_c / n` from the first n samples and p* the cell pdf; the
//!   curve reports `sqrt(mean_k RMSE_k(n)²)` over the instants and the multinomial expectation
//!   `sqrt(mean_k Σ_c p*(1 − p*)/(N_cells n))` (falls like n^(−1/2)).

use super::CellMass;
use super::bridge::interval_mass;
use super::strs::Omega;
use crate::vehicle::noise::stream_id;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// The n values of the RMSE curve.
pub const RMSE_N: [u32; 7] = [25, 50, 100, 200, 400, 800, 1600];

/// A per-instant sampler.
#[derive(Debug, Clone)]
pub struct Sampler {
    rng: ChaCha8Rng,
}

impl Sampler {
    pub fn new(seed: u64, prediction: &str, instant: usize) -> Sampler {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream_id(&format!("predict:{prediction}")));
        rng.set_word_pos((instant as u128) << 40);
        Sampler { rng }
    }
    /// Uniform in [0, 1).
    fn unit0(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The conditional quantile of `N(mu, sigma²)` restricted to `[lo, hi]` at level `u ∈ [0, 1)`.
pub fn conditional_quantile(lo: f64, hi: f64, mu: f64, sigma: f64, u: f64) -> f64 {
    let total = interval_mass(lo, hi, mu, sigma);
    if !(sigma > 0.0) || !(total > 0.0) {
        return crate::vehicle::clamp_or_nan(mu, lo, hi);
    }
    let target = u * total;
    let (mut a, mut b) = (lo, hi);
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if interval_mass(lo, m, mu, sigma) <= target {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Draw `n` samples (x, y, z) at one instant from the cell pdf `cells` (empty: none).
pub fn draw(
    s: &mut Sampler,
    n: usize,
    mu: [f64; 3],
    sigma: f64,
    cells: &[CellMass],
    omega: &Omega<'_>,
    band: (f64, f64, f64),
) -> Vec<[f64; 3]> {
    let (z_lo, z_hi, sigma_z) = band;
    if cells.is_empty() {
        return Vec::new();
    }
    let grid = &omega.tg.grid;
    let mut cdf = Vec::with_capacity(cells.len());
    let mut acc = 0.0;
    for c in cells {
        acc += c.mass;
        cdf.push(acc);
    }
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let u = s.unit0() * acc;
        let k = cdf.partition_point(|&c| c <= u).min(cells.len() - 1);
        let (i, j) = (cells[k].i as usize, cells[k].j as usize);
        // Fallback after 64 rejected draws: the first of the cell's points nearest each disk's
        // centre, and its centre, that lies in Ω(t) (the cell meets both disks, see
        // `Omega::contains_cell`; P0010 judges every sample exactly).
        let (x0, y0) = (grid.x_edge(i), grid.y_edge(j));
        // (The upper edges belong to the next cell: stay below them.)
        let near = |c: [f64; 2]| {
            [
                crate::vehicle::clamp_or_nan(c[0], x0, (x0 + grid.dx_m).next_down()),
                crate::vehicle::clamp_or_nan(c[1], y0, (y0 + grid.dy_m).next_down()),
            ]
        };
        let fallback = [
            near(omega.strs.b.centre_m),
            near(omega.strs.a.centre_m),
            [grid.cx(i), grid.cy(j)],
        ];
        let mut p = fallback
            .iter()
            .copied()
            .find(|q| omega.contains_point(*q))
            .unwrap_or(fallback[2]);
        for _ in 0..64 {
            let q = [
                conditional_quantile(grid.x_edge(i), grid.x_edge(i + 1), mu[0], sigma, s.unit0()),
                conditional_quantile(grid.y_edge(j), grid.y_edge(j + 1), mu[1], sigma, s.unit0()),
            ];
            if omega.contains_point(q) {
                p = q;
                break;
            }
        }
        let z = conditional_quantile(z_lo, z_hi, mu[2], sigma_z, s.unit0());
        out.push([p[0], p[1], z]);
    }
    out
}

/// Per-instant squared RMSE and its multinomial expectation for the first `n` samples, over the
/// window `[i0, j0, i1, j1]` whose cells have analytic masses `p_star` (row-major).
pub fn rmse2(
    samples: &[[f64; 3]],
    n: usize,
    window: [u32; 4],
    p_star: &[f64],
    cell_of: impl Fn(f64, f64) -> (usize, usize),
) -> (f64, f64) {
    let [i0, j0, i1, j1] = window.map(|v| v as usize);
    let w = i1 - i0 + 1;
    let cells = w * (j1 - j0 + 1);
    let mut counts = vec![0u32; cells];
    let mut outside = 0u32;
    let n = n.min(samples.len()).max(1);
    for p in &samples[..n.min(samples.len())] {
        let (i, j) = cell_of(p[0], p[1]);
        if (i0..=i1).contains(&i) && (j0..=j1).contains(&j) {
            counts[(j - j0) * w + (i - i0)] += 1;
        } else {
            outside += 1;
        }
    }
    let nf = n as f64;
    let mut sum = (outside as f64 / nf).powi(2);
    let mut expect = 0.0;
    for (c, &ps) in counts.iter().zip(p_star) {
        sum += (*c as f64 / nf - ps).powi(2);
        expect += ps * (1.0 - ps);
    }
    (sum / cells as f64, expect / (cells as f64 * nf))
}
