//! Monte Carlo sampling of prob(x, y, z) = p(x, y | t)·p(z | t) (B-(22)) and the RMSE
//! convergence curve ([B] §4; §1.10.9, B-10).
//!
//! - Stream: `ChaCha8Rng::seed_from_u64(mission seed)`, `set_stream(FNV-1a("predict:" + name))`,
//!   and instant `k` starts at word position `k·2⁴⁰`, so instants are independent and can be
//!   computed in parallel with identical bits on any thread count. Only uniforms and libm's
//!   erfc are used, so the bits do not depend on the platform.
//! - Horizontal: a cell is drawn with the probability of the truncated, renormalised cell pdf
//!   (B-(15) on the grid), then the position inside it from the bridge Gaussian conditioned on
//!   the cell (per axis, by inverting the conditional cdf in closed form, Φ⁻¹ of the level
//!   between Φ(lo) and Φ(hi); bisection on Φ differences before issue 16). Where
//!   a cell straddles a disk boundary the position is redrawn until it lies in both disks (after
//!   64 tries: the cell's point nearest a disk's centre, or its centre, that lies in Ω(t)), so
//!   every sample lies in Ω(t) exactly (P0010 judges each). The cell counts are therefore exactly multinomial in the cell pdf.
//! - Altitude: the truncated normal B-(21) by the same conditional inversion on the band.
//! - RMSE (B-10): `RMSE_k(n) = sqrt((1/N_cells) Σ_c (p̂_n(c) − p*(c))²)` over the instant's ±6σ
//!   window cells, `p̂_n(c) = count_c / n` from the first n samples and p* the cell pdf; the
//!   curve reports `sqrt(mean_k RMSE_k(n)²)` over the instants and the multinomial expectation
//!   `sqrt(mean_k Σ_c p*(1 − p*)/(N_cells n))` (falls like n^(−1/2)).

use super::CellMass;
use super::bridge::{interval_mass, phi_cdf};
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

/// The conditional quantile of `N(mu, sigma²)` restricted to `[lo, hi]` at level `u ∈ [0, 1)`,
/// in closed form: with `A = (lo − mu)/σ`, `B = (hi − mu)/σ`, `z = Φ⁻¹(Φ(A) + u·(Φ(B) − Φ(A)))`
/// and `x = mu + σ·z`, clamped to `[lo, hi]`. Each side is computed in its small tail (upper
/// tails through the complement `Q = 1 − Φ`), so the level keeps its digits where Φ is near 1;
/// Φ⁻¹ is [`normal_quantile_lower`]. Where that is not finite (a level below the normal range,
/// ~1e-308) the bisection on Φ differences ([`conditional_quantile_bisection`]) answers.
/// Agreement with the bisection and with a dense cdf is tested in `engine/tests/predict.rs`.
pub fn conditional_quantile(lo: f64, hi: f64, mu: f64, sigma: f64, u: f64) -> f64 {
    Truncated::new(lo, hi, mu, sigma).quantile(u)
}

/// `N(mu, sigma²)` restricted to `[lo, hi]` with the four tail values of
/// [`conditional_quantile`] computed once: the draws of one instant invert the same few
/// intervals (the 7 columns and 7 rows of the window, the altitude band) 1600 times each, so
/// the erfc calls of the bounds are shared and each quantile costs one Φ⁻¹. Same operations in
/// the same order as computing everything per call: the bits are those of
/// [`conditional_quantile`] by construction.
#[derive(Debug, Clone, Copy)]
pub struct Truncated {
    lo: f64,
    hi: f64,
    mu: f64,
    sigma: f64,
    /// `None` when σ or the mass is not positive (the quantile is `mu` clamped).
    tails: Option<[f64; 4]>,
    a_pos: bool,
    b_neg: bool,
}

impl Truncated {
    pub fn new(lo: f64, hi: f64, mu: f64, sigma: f64) -> Truncated {
        let mut t = Truncated {
            lo,
            hi,
            mu,
            sigma,
            tails: None,
            a_pos: false,
            b_neg: false,
        };
        if !(sigma > 0.0) {
            return t;
        }
        let (a, b) = ((lo - mu) / sigma, (hi - mu) / sigma);
        let (pa, pb) = (phi_cdf(a), phi_cdf(b));
        let (qa, qb) = (phi_cdf(-a), phi_cdf(-b));
        // `interval_mass`, from the same four values.
        let total = if a > 0.0 { qa - qb } else { pb - pa };
        if total > 0.0 {
            t.tails = Some([pa, pb, qa, qb]);
            t.a_pos = a > 0.0;
            t.b_neg = b < 0.0;
        }
        t
    }
    /// The conditional quantile at level `u ∈ [0, 1)` ([`conditional_quantile`]).
    pub fn quantile(&self, u: f64) -> f64 {
        let (lo, hi, mu, sigma) = (self.lo, self.hi, self.mu, self.sigma);
        let Some([pa, pb, qa, qb]) = self.tails else {
            return crate::vehicle::clamp_or_nan(mu, lo, hi);
        };
        // The level p = Φ(z) and its complement q = 1 − p, each from the side where it is small.
        let z = if self.a_pos {
            // Upper tail: q = Q(A) − u·(Q(A) − Q(B)).
            -normal_quantile_lower(qa - u * (qa - qb))
        } else if self.b_neg {
            normal_quantile_lower(pa + u * (pb - pa))
        } else {
            // Straddles 0: p from below, or q from above, whichever is at most ½.
            let p = pa + u * (pb - pa);
            if p <= 0.5 {
                normal_quantile_lower(p)
            } else {
                -normal_quantile_lower(qb + (1.0 - u) * (pb - pa))
            }
        };
        let x = mu + sigma * z;
        if x.is_finite() {
            crate::vehicle::clamp_or_nan(x, lo, hi)
        } else {
            conditional_quantile_bisection(lo, hi, mu, sigma, u)
        }
    }
}

/// Φ⁻¹(p) for `p ∈ (0, ½]` (so the result is ≤ 0): Acklam's rational approximation (relative
/// error ≤ 1.15e-9) refined by one Halley step on `Φ(x) − p` with libm's erfc and exp, which
/// brings it to a few ulps. libm only, so the bits do not depend on the platform. NaN outside
/// `(0, ½]`.
pub fn normal_quantile_lower(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383577518672690e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    if !(p > 0.0 && p <= 0.5) {
        return f64::NAN;
    }
    let x = if p < 0.02425 {
        let q = libm::sqrt(-2.0 * libm::log(p));
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    // Halley: u = (Φ(x) − p)/φ(x), x ← x − u/(1 + x·u/2).
    let e = phi_cdf(x) - p;
    let u = e * libm::sqrt(2.0 * std::f64::consts::PI) * libm::exp(0.5 * x * x);
    x - u / (1.0 + 0.5 * x * u)
}

/// The same quantile by 60 bisections on Φ differences (the method before issue 16; ≈ 2·60
/// erfc calls per draw): the fallback of [`conditional_quantile`] outside the normal range.
pub fn conditional_quantile_bisection(lo: f64, hi: f64, mu: f64, sigma: f64, u: f64) -> f64 {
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
    // The conditional laws of the columns and rows the cells span, and of the band: built once
    // (the bits are those of `conditional_quantile` per call, see `Truncated`).
    let (i_min, i_max) = cells
        .iter()
        .fold((u32::MAX, 0), |(a, b), c| (a.min(c.i), b.max(c.i)));
    let (j_min, j_max) = cells
        .iter()
        .fold((u32::MAX, 0), |(a, b), c| (a.min(c.j), b.max(c.j)));
    let cols: Vec<Truncated> = (i_min..=i_max)
        .map(|i| {
            let i = i as usize;
            Truncated::new(grid.x_edge(i), grid.x_edge(i + 1), mu[0], sigma)
        })
        .collect();
    let rows: Vec<Truncated> = (j_min..=j_max)
        .map(|j| {
            let j = j as usize;
            Truncated::new(grid.y_edge(j), grid.y_edge(j + 1), mu[1], sigma)
        })
        .collect();
    let band = Truncated::new(z_lo, z_hi, mu[2], sigma_z);
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let u = s.unit0() * acc;
        let k = cdf.partition_point(|&c| c <= u).min(cells.len() - 1);
        let (i, j) = (cells[k].i as usize, cells[k].j as usize);
        let (col, row) = (
            &cols[cells[k].i as usize - i_min as usize],
            &rows[cells[k].j as usize - j_min as usize],
        );
        let mut p = None;
        for _ in 0..64 {
            let q = [col.quantile(s.unit0()), row.quantile(s.unit0())];
            if omega.contains_point(q) {
                p = Some(q);
                break;
            }
        }
        // Fallback after 64 rejected draws: the first of the cell's points nearest each disk's
        // centre, and its centre, that lies in Ω(t) (the cell meets both disks, see
        // `Omega::contains_cell`; P0010 judges every sample exactly).
        let p = p.unwrap_or_else(|| {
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
            fallback
                .iter()
                .copied()
                .find(|q| omega.contains_point(*q))
                .unwrap_or(fallback[2])
        });
        let z = band.quantile(s.unit0());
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
