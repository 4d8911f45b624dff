//! Continuous sampled trajectories drawn from the Brownian bridge itself ([B] §4, Fig. 10).
//!
//! [B] §2.4 models the flight as a Brownian bridge: "a continuous-time stochastic process B(t),
//! which, under the conditions B(0) = B(1) = 0, follows the conditional probability distribution
//! of a Wiener process", with the planned 4-D trajectory as its mean and the variance B-(12).
//! Such a process is Markov, so a whole path is drawn exactly, step by step, from the law of the
//! next position given the current one and the pinned end. With the deviation
//! `d(t) = [x(t), y(t)] − μ(t)` (μ the planned trajectory, B-(9)–(11) as replaced in §2.4) and
//! the diffusion `D` of B-3, a step from `t_k` to `t_{k+1} = t_k + h` is
//!
//! ```text
//! d(t_{k+1}) | d(t_k) ~ N( d(t_k)·(t_g − t_{k+1})/(t_g − t_k),  D·h·(t_g − t_{k+1})/(t_g − t_k) · I )
//! ```
//!
//! (the Wiener increment conditioned on the end `d(t_g) = 0`); composed from `d(t_s) = 0` it
//! gives at every `t` the marginal `N(0, D (t − t_s)(t_g − t)/(t_g − t_s))` of B-(12), whatever
//! the step, and the bridge covariance `D (s − t_s)(t_g − t)/(t_g − t_s)` for `s ≤ t`.
//!
//! **Truncation, as B-(14)–(15) at each instant.** [B] truncates the bridge to the reachable set
//! Ω(t) (B-(8)) and renormalises; here the *transition* is truncated the same way: a proposed
//! step is drawn again (rejection, which is exactly "set to zero outside and renormalise")
//! unless the new point
//! - lies in Ω(t_{k+1}) as B-(6)–(8) define it at a point: inside the grid, inside both ±W
//!   disks of B-(4)–(6), and passing the terrain rule B-(7) at the point itself,
//!   `Z(x, y) ≤ μ_z(t) − Δh` with the exact terrain B-(1) (outside the take-off and landing
//!   buffers, B-6), so that with `h1 ≤ Δh` the altitude below keeps `z ≥ Z(x, y)`: "inside the
//!   reachable set and terrain clearance". The grid pdf samples the terrain at column centres
//!   ([`super::strs`]); a continuous path cannot follow that mask where the rule binds: on the
//!   case study's T3 hill the planned path runs 1 m above the rule's limit, and the rule at the
//!   column of μ(t) itself passes and fails every few seconds as μ_z changes, with the next
//!   passing column more than v_max·1 s away (measured with the column rule: 379 of the 15340
//!   points of 20 paths outside it, 423 fallbacks);
//! - is reachable from the previous sampled point at the maximum speed, `|p_{k+1} − p_k| ≤
//!   v_max·h`: the reachable set B-(4) with the sampled position as its start ([B] §4: the
//!   trajectories take "the maximum flight speed" into account).
//!
//! After [`TRIES`] rejected proposals the set lies deep in the proposal's tail, where the
//! truncated Gaussian concentrates at the set's point nearest the conditional mean: the step
//! takes that point (searched on rings, [`nearest_accepted`]); a step where no point within reach
//! passes keeps the conditional mean and is counted ([`SampledPath::outside`]). Where the truncation does not bite (mid-flight the lens is
//! ≈ 289 m wide and σ ≤ 14 m, §2.8) the marginal is the bridge's; `tests/predict.rs` checks the
//! empirical mean, variance and covariance of many paths against the formulas above.
//!
//! **Altitude.** [B] gives the altitude as the truncated normal B-(18)–(21) at each instant, not
//! as a process. A path's altitude is `z(t) = F_t⁻¹(Φ(w(t)))`: F_t the cdf of B-(21) at t and
//! `w(t) = b(t)/sd(b(t))` for a unit Brownian bridge `b` on `[t_s, t_g]` drawn like `d` (its own
//! stream), so `z(t)` has exactly the B-(21) marginal at every instant and is continuous inside
//! the flight (the copula of the bridge). `z(t_s)`, `z(t_g)` are the endpoints' μ_z.
//!
//! **Stream.** One ChaCha8 stream per prediction, `"predict-path:" + name`; path `j` starts at
//! word position `j·2⁴⁰`; normals by Box–Muller with libm, so the bits depend only on the seed
//! and the Plan, not on the platform or the thread count (paths are drawn in parallel and kept in
//! order).

use super::bridge::phi_cdf;
use super::monte_carlo::conditional_quantile;
use super::strs;
use super::terrain::TerrainGrid;
use super::{Mean, Point4, PredictionOutput};
use crate::plan::{self, Plan};
use crate::vehicle::noise::stream_id;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rayon::prelude::*;

/// Proposals per step before the fallback.
pub const TRIES: usize = 64;

/// One sampled trajectory with its truncation record.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledPath {
    /// From departure to arrival (both included) every `step_s`.
    pub points: Vec<Point4>,
    /// Proposals drawn again because they left the truncation set.
    pub rejected: u32,
    /// Steps that took the fallback (the accepted point nearest the conditional mean).
    pub fallbacks: u32,
    /// Steps where not even the fallback passed (the point is then the conditional mean).
    pub outside: u32,
}

struct Normals {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Normals {
    fn new(seed: u64, prediction: &str, path: usize) -> Normals {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream_id(&format!("predict-path:{prediction}")));
        rng.set_word_pos((path as u128) << 40);
        Normals { rng, spare: None }
    }
    /// Uniform in (0, 1].
    fn unit1(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// A standard normal (Box–Muller, both values used).
    fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let (u, v) = (self.unit1(), self.unit1());
        let r = libm::sqrt(-2.0 * libm::log(u));
        let a = 2.0 * std::f64::consts::PI * v;
        self.spare = Some(r * libm::sin(a));
        r * libm::cos(a)
    }
}

/// The bridge transition from `(t, d)` to `t1`: the conditional mean factor and variance per
/// unit diffusion (see the module doc).
pub fn transition(t: f64, t1: f64, t_g: f64) -> (f64, f64) {
    if t_g - t <= 0.0 {
        return (0.0, 0.0);
    }
    let f = ((t_g - t1) / (t_g - t)).max(0.0);
    (f, (t1 - t) * f)
}

/// The fallback of a step whose proposals all left the truncation set: the accepted point
/// nearest the conditional mean `c`, searched on rings of [`RING_M`] spacing and [`RING_POINTS`]
/// directions out to `r_max` (first ring, then first direction counter-clockwise from +x). Far
/// in its tail a Gaussian truncated to a set concentrates at the set's point nearest its mean
/// (within σ²/distance of it), so this is the truncated transition's limit, not an arbitrary
/// choice.
fn nearest_accepted(
    c: [f64; 2],
    r_max: f64,
    accept: &impl Fn([f64; 2]) -> bool,
) -> Option<[f64; 2]> {
    if accept(c) {
        return Some(c);
    }
    let rings = (r_max / RING_M).ceil().min(4096.0) as usize;
    for k in 1..=rings {
        let r = k as f64 * RING_M;
        for a in 0..RING_POINTS {
            let th = 2.0 * std::f64::consts::PI * a as f64 / RING_POINTS as f64;
            let q = [c[0] + r * libm::cos(th), c[1] + r * libm::sin(th)];
            if accept(q) {
                return Some(q);
            }
        }
    }
    None
}

/// Ring spacing of [`nearest_accepted`], m.
pub const RING_M: f64 = 0.25;
/// Directions per ring of [`nearest_accepted`].
pub const RING_POINTS: usize = 64;

/// The sampling instants: departure, every `step_s`, arrival.
fn instants(t_s: f64, t_g: f64, step_s: f64) -> Vec<f64> {
    let mut out = vec![t_s];
    if !(step_s > 0.0) || !(t_g > t_s) {
        out.push(t_g.max(t_s));
        return out;
    }
    let mut k = 1u64;
    loop {
        let t = t_s + k as f64 * step_s;
        if t >= t_g - 1e-9 {
            out.push(t_g);
            return out;
        }
        out.push(t);
        k += 1;
    }
}

/// `count` continuous trajectories of block `p` (its prediction `out`), every `step_s`.
pub fn sample_paths(
    plan: &Plan,
    p: &plan::Prediction,
    out: &PredictionOutput,
    count: usize,
    step_s: f64,
) -> Vec<SampledPath> {
    let Some(mean) = Mean::new(&out.path) else {
        return Vec::new();
    };
    let tg = TerrainGrid::new(out.grid, plan.terrain.as_ref(), p);
    (0..count)
        .into_par_iter()
        .map(|j| sample_one(plan, p, out, &mean, &tg, j, step_s))
        .collect()
}

/// Trajectory `j` (its own stream position).
pub fn sample_one(
    plan: &Plan,
    p: &plan::Prediction,
    out: &PredictionOutput,
    mean: &Mean,
    tg: &TerrainGrid,
    j: usize,
    step_s: f64,
) -> SampledPath {
    let (t_s, t_g) = (out.departure_s, out.arrival_s);
    let times = instants(t_s, t_g, step_s);
    let terrain = plan.terrain.as_ref();
    let mut rng = Normals::new(plan.seed, &p.name, j);
    let d_coef = p.diffusion_m2ps.max(0.0);
    let (mut d, mut b) = ([0.0f64; 2], 0.0f64);
    let m0 = mean.at(t_s);
    let mut prev = [m0[0], m0[1]];
    let mut path = SampledPath {
        points: Vec::with_capacity(times.len()),
        rejected: 0,
        fallbacks: 0,
        outside: 0,
    };
    path.points.push(Point4 {
        t_s,
        x_m: m0[0],
        y_m: m0[1],
        z_m: m0[2],
    });
    for w in times.windows(2) {
        let (t, t1) = (w[0], w[1]);
        let h = t1 - t;
        let mu = mean.at(t1);
        let (f, v) = transition(t, t1, t_g);
        let sd = (d_coef * v).sqrt();
        let strs = strs::strs_at(t1, t_s, t_g, p.strs_window_s, p.vmax_mps, p.margin_m, |u| {
            mean.at(u)
        });
        let reach = p.vmax_mps * h;
        let accept = |q: [f64; 2]| {
            let Some((i, jj)) = tg.grid.cell_of_xy_checked(q[0], q[1]) else {
                return false;
            };
            if strs.a.margin(q) < 0.0
                || strs.b.margin(q) < 0.0
                || (q[0] - prev[0]).hypot(q[1] - prev[1]) > reach
            {
                return false;
            }
            tg.in_buffer[jj * tg.grid.nx as usize + i]
                || terrain.map_or(0.0, |t| t.elevation(q)) <= mu[2] - p.margin_m
        };
        let cond = [f * d[0], f * d[1]];
        let mut next = None;
        if t1 >= t_g {
            // The pinned end: the goal (inside the last disk by construction).
            next = Some([mu[0], mu[1]]);
        } else {
            for _ in 0..TRIES {
                let q = [
                    mu[0] + cond[0] + sd * rng.normal(),
                    mu[1] + cond[1] + sd * rng.normal(),
                ];
                if accept(q) {
                    next = Some(q);
                    break;
                }
                path.rejected += 1;
            }
        }
        let q = next.unwrap_or_else(|| {
            path.fallbacks += 1;
            let c = [mu[0] + cond[0], mu[1] + cond[1]];
            nearest_accepted(c, reach + (c[0] - prev[0]).hypot(c[1] - prev[1]), &accept)
                .unwrap_or_else(|| {
                    path.outside += 1;
                    c
                })
        });
        d = [q[0] - mu[0], q[1] - mu[1]];
        prev = q;
        // Altitude: the unit latent bridge b, mapped through B-(21)'s quantile.
        let (fb, vb) = transition(t, t1, t_g);
        b = fb * b + vb.sqrt() * rng.normal();
        let z = if t1 >= t_g {
            mu[2]
        } else {
            let s = ((t1 - t_s) * (t_g - t1) / (t_g - t_s)).sqrt();
            let a = super::altitude::altitude(mu[2], p.altitude_band_m[0], p.altitude_band_m[1]);
            let u = phi_cdf(b / s).clamp(0.0, 1.0 - f64::EPSILON);
            conditional_quantile(a.z_lower_m, a.z_upper_m, mu[2], a.sigma_m, u)
        };
        path.points.push(Point4 {
            t_s: t1,
            x_m: q[0],
            y_m: q[1],
            z_m: z,
        });
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The transition composed over two steps equals the one-step transition (the bridge is
    /// Markov): factors multiply, and the variance of d(t2) given d(t0) adds up.
    #[test]
    fn two_steps_compose_to_one() {
        let (t0, t1, t2, tg) = (10.0, 47.0, 300.0, 767.0);
        let (f01, v01) = transition(t0, t1, tg);
        let (f12, v12) = transition(t1, t2, tg);
        let (f02, v02) = transition(t0, t2, tg);
        assert!((f01 * f12 - f02).abs() < 1e-14);
        assert!((f12 * f12 * v01 + v12 - v02).abs() < 1e-10);
        // From the start the variance is B-(12)'s (t − t_s)(t_g − t)/(t_g − t_s).
        let (_, v) = transition(0.0, 300.0, tg);
        assert!((v - 300.0 * 467.0 / 767.0).abs() < 1e-10);
        assert_eq!(transition(700.0, 767.0, tg), (0.0, 0.0));
    }
}
