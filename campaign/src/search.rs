//! Derivative-free minimisation over the unit box `[0, 1]^d` (issue 15): the cross-entropy
//! method, CMA-ES and uniform random sampling, each a pure function of its seed.
//!
//! The objective is evaluated a population at a time (`eval` gets every point of one
//! iteration and returns their values in the same order), so the caller may fly them in
//! parallel; the search itself is sequential, so its result is the same bits for any number
//! of threads. NaN counts as +∞ (a point that could not be evaluated is never the best).
//!
//! * **CEM** (Rubinstein & Kroese, *The Cross-Entropy Method*, 2004): iteration 0 samples the
//!   box uniformly; each later one samples an axis-aligned normal clipped to the box, whose
//!   mean and standard deviation are refitted to the elite (the best `ρ = 40 %` of the
//!   iteration plus the best point so far) with smoothing `α = 0.7`.
//! * **CMA-ES** (Hansen, *The CMA Evolution Strategy: A Tutorial*, 2016, the default parameters
//!   of its Table 1 and the update of its Fig. 6): mean 0.5, `σ₀ = 0.3`; samples outside the
//!   box are reflected into it and the reflected point is used in the update; the covariance's
//!   eigendecomposition is the cyclic Jacobi method (exact for the small dimensions searched).
//! * **Random**: uniform samples, a population per iteration.
//!
//! DEPENDENCIES: CMA-ES is written here rather than taken from a crate. `cmaes` 0.2.2 would
//! bring a second nalgebra (0.33 beside the workspace's 0.35), rand 0.8, rand_chacha 0.3 and
//! statrs 0.18 (all older copies of crates the workspace pins) and plotters by default, draws
//! its default seed from OS entropy, and evaluates one point per call; `argmin` 0.11 has no
//! CMA-ES. The whole algorithm is ~150 lines below, tested against analytic minima.

// The covariance update and the Jacobi rotations index several vectors and matrices by the same
// subscripts, as the tutorial's equations do; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};

use crate::draw::unit;

/// The search method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    Cem,
    Cmaes,
    Random,
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Cem => "cem",
            Method::Cmaes => "cmaes",
            Method::Random => "random",
        }
    }

    /// The default population of one iteration in dimension `d`: 20 for CEM and random
    /// sampling; for CMA-ES Hansen's `4 + ⌊3 ln d⌋`, at least 8.
    pub fn default_population(self, d: usize) -> usize {
        match self {
            Method::Cem | Method::Random => 20,
            Method::Cmaes => (4 + (3.0 * (d.max(1) as f64).ln()).floor() as usize).max(8),
        }
    }
}

/// How long and how a search runs.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    pub method: Method,
    /// The most objective evaluations in all.
    pub budget: u64,
    /// Points per iteration.
    pub population: usize,
    pub seed: u64,
    /// Stop after the first iteration that found a value below 0.
    pub first: bool,
}

/// One iteration's summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Iteration {
    pub iteration: usize,
    /// Evaluations so far, this iteration's included.
    pub evaluations: u64,
    /// The lowest value so far.
    pub best: f64,
}

/// The result of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The best point (empty when nothing was evaluated) and its value (+∞ when none finite).
    pub best_x: Vec<f64>,
    pub best_f: f64,
    /// The iteration and the 0-based evaluation index of the best point.
    pub best_iteration: usize,
    pub best_evaluation: u64,
    pub evaluations: u64,
    pub curve: Vec<Iteration>,
}

fn key(f: f64) -> f64 {
    if f.is_nan() { f64::INFINITY } else { f }
}

struct Sampler {
    rng: ChaCha8Rng,
    normal: Normal,
}

impl Sampler {
    fn new(seed: u64) -> Sampler {
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        key[24..].copy_from_slice(b"sortieFS");
        Sampler {
            rng: ChaCha8Rng::from_seed(key),
            normal: Normal::new(0.0, 1.0).expect("standard normal"),
        }
    }

    fn uniform(&mut self) -> f64 {
        unit(&mut self.rng)
    }

    fn gauss(&mut self) -> f64 {
        self.normal.inverse_cdf(unit(&mut self.rng))
    }
}

/// Reflect `x` into [0, 1].
fn reflect(x: f64) -> f64 {
    if !x.is_finite() {
        return 0.5;
    }
    let m = x.rem_euclid(2.0);
    if m <= 1.0 { m } else { 2.0 - m }
}

/// Minimise over `[0, 1]^dim`; `eval` gets one iteration's points and returns their values in
/// order; `progress` is told after every iteration.
pub fn minimise(
    dim: usize,
    opts: &Options,
    eval: &mut dyn FnMut(&[Vec<f64>]) -> Vec<f64>,
    progress: &mut dyn FnMut(&Iteration),
) -> Trace {
    let lambda = opts.population.max(2);
    let mut s = Sampler::new(opts.seed);
    let mut trace = Trace {
        best_x: Vec::new(),
        best_f: f64::INFINITY,
        best_iteration: 0,
        best_evaluation: 0,
        evaluations: 0,
        curve: Vec::new(),
    };
    let mut cem = Cem::new(dim);
    let mut cma = Cma::new(dim, lambda);
    let mut iteration = 0;
    while trace.evaluations < opts.budget {
        let n = lambda.min((opts.budget - trace.evaluations) as usize);
        let points: Vec<Vec<f64>> = match opts.method {
            Method::Random => (0..n)
                .map(|_| (0..dim).map(|_| s.uniform()).collect())
                .collect(),
            Method::Cem => (0..n).map(|_| cem.sample(iteration, &mut s)).collect(),
            Method::Cmaes => cma.sample(n, &mut s),
        };
        let fs = eval(&points);
        assert_eq!(fs.len(), points.len(), "one value per point");
        for (k, (x, &f)) in points.iter().zip(&fs).enumerate() {
            if key(f) < trace.best_f || trace.best_x.is_empty() {
                trace.best_f = key(f);
                trace.best_x = x.clone();
                trace.best_iteration = iteration;
                trace.best_evaluation = trace.evaluations + k as u64;
            }
        }
        trace.evaluations += n as u64;
        match opts.method {
            Method::Random => {}
            Method::Cem => cem.update(&points, &fs, &trace.best_x, trace.best_f),
            Method::Cmaes => cma.update(&points, &fs),
        }
        let it = Iteration {
            iteration,
            evaluations: trace.evaluations,
            best: trace.best_f,
        };
        trace.curve.push(it);
        progress(&it);
        iteration += 1;
        if opts.first && trace.best_f < 0.0 {
            break;
        }
    }
    trace
}

/// The cross-entropy method's sampling distribution: independent normals per axis.
struct Cem {
    mean: Vec<f64>,
    sd: Vec<f64>,
}

impl Cem {
    /// The elite fraction: 0.2 (the textbook's usual value) let the deviation collapse before
    /// the mean arrived in 1 of 12 seeds of the quadratic test; 0.4 in none.
    const RHO: f64 = 0.4;
    const ALPHA: f64 = 0.7;
    const SD_MIN: f64 = 1e-7;

    fn new(dim: usize) -> Cem {
        Cem {
            mean: vec![0.5; dim],
            sd: vec![0.3; dim],
        }
    }

    fn sample(&self, iteration: usize, s: &mut Sampler) -> Vec<f64> {
        (0..self.mean.len())
            .map(|i| {
                if iteration == 0 {
                    s.uniform()
                } else {
                    (self.mean[i] + self.sd[i] * s.gauss()).clamp(0.0, 1.0)
                }
            })
            .collect()
    }

    fn update(&mut self, xs: &[Vec<f64>], fs: &[f64], best: &[f64], best_f: f64) {
        let mut order: Vec<usize> = (0..xs.len()).collect();
        order.sort_by(|&a, &b| key(fs[a]).total_cmp(&key(fs[b])).then(a.cmp(&b)));
        let k = ((Self::RHO * xs.len() as f64).ceil() as usize).clamp(1, xs.len());
        let mut elite: Vec<&[f64]> = order[..k].iter().map(|&i| xs[i].as_slice()).collect();
        if best_f.is_finite() && !elite.contains(&best) {
            elite.push(best);
        }
        let n = elite.len() as f64;
        for d in 0..self.mean.len() {
            let m = elite.iter().map(|x| x[d]).sum::<f64>() / n;
            let v = elite.iter().map(|x| (x[d] - m).powi(2)).sum::<f64>() / n;
            self.mean[d] = Self::ALPHA * m + (1.0 - Self::ALPHA) * self.mean[d];
            self.sd[d] =
                (Self::ALPHA * v.sqrt() + (1.0 - Self::ALPHA) * self.sd[d]).max(Self::SD_MIN);
        }
    }
}

/// CMA-ES state (Hansen 2016, Table 1 and Fig. 6).
struct Cma {
    n: usize,
    mean: Vec<f64>,
    sigma: f64,
    c: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    d: Vec<f64>,
    pc: Vec<f64>,
    ps: Vec<f64>,
    generation: u64,
    weights: Vec<f64>,
    mu_eff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
}

impl Cma {
    fn new(n: usize, lambda: usize) -> Cma {
        let nf = n.max(1) as f64;
        let mu = (lambda / 2).max(1);
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let cs = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let cmu =
            (1.0 - c1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let damps = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let eye = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
        Cma {
            n,
            mean: vec![0.5; n],
            sigma: 0.3,
            c: (0..n)
                .map(|i| (0..n).map(|j| eye(i, j)).collect())
                .collect(),
            b: (0..n)
                .map(|i| (0..n).map(|j| eye(i, j)).collect())
                .collect(),
            d: vec![1.0; n],
            pc: vec![0.0; n],
            ps: vec![0.0; n],
            generation: 0,
            weights,
            mu_eff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
        }
    }

    fn sample(&self, count: usize, s: &mut Sampler) -> Vec<Vec<f64>> {
        (0..count)
            .map(|_| {
                let z: Vec<f64> = (0..self.n).map(|_| s.gauss()).collect();
                (0..self.n)
                    .map(|i| {
                        let y: f64 = (0..self.n).map(|j| self.b[i][j] * self.d[j] * z[j]).sum();
                        reflect(self.mean[i] + self.sigma * y)
                    })
                    .collect()
            })
            .collect()
    }

    fn update(&mut self, xs: &[Vec<f64>], fs: &[f64]) {
        let n = self.n;
        let mut order: Vec<usize> = (0..xs.len()).collect();
        order.sort_by(|&a, &b| key(fs[a]).total_cmp(&key(fs[b])).then(a.cmp(&b)));
        let mu = self.weights.len().min(xs.len());
        let wsum: f64 = self.weights[..mu].iter().sum();
        let w: Vec<f64> = self.weights[..mu].iter().map(|x| x / wsum).collect();
        let old = self.mean.clone();
        let ys: Vec<Vec<f64>> = order[..mu]
            .iter()
            .map(|&k| (0..n).map(|i| (xs[k][i] - old[i]) / self.sigma).collect())
            .collect();
        let yw: Vec<f64> = (0..n)
            .map(|i| (0..mu).map(|k| w[k] * ys[k][i]).sum())
            .collect();
        for i in 0..n {
            self.mean[i] = old[i] + self.sigma * yw[i];
        }
        // C^{-1/2} y_w = B D^{-1} Bᵀ y_w.
        let bt_y: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| self.b[i][j] * yw[i]).sum::<f64>() / self.d[j])
            .collect();
        let cinv_y: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| self.b[i][j] * bt_y[j]).sum())
            .collect();
        let a = (self.cs * (2.0 - self.cs) * self.mu_eff).sqrt();
        for i in 0..n {
            self.ps[i] = (1.0 - self.cs) * self.ps[i] + a * cinv_y[i];
        }
        self.generation += 1;
        let ps_norm = self.ps.iter().map(|x| x * x).sum::<f64>().sqrt();
        let h_sig = ps_norm
            / (1.0 - (1.0 - self.cs).powf(2.0 * self.generation as f64)).sqrt()
            / self.chi_n
            < 1.4 + 2.0 / (n as f64 + 1.0);
        let h = if h_sig { 1.0 } else { 0.0 };
        let ac = (self.cc * (2.0 - self.cc) * self.mu_eff).sqrt();
        for i in 0..n {
            self.pc[i] = (1.0 - self.cc) * self.pc[i] + h * ac * yw[i];
        }
        let keep = 1.0 - self.c1 - self.cmu;
        let dh = (1.0 - h) * self.cc * (2.0 - self.cc);
        for i in 0..n {
            for j in 0..n {
                let rank_mu: f64 = (0..mu).map(|k| w[k] * ys[k][i] * ys[k][j]).sum();
                self.c[i][j] = keep * self.c[i][j]
                    + self.c1 * (self.pc[i] * self.pc[j] + dh * self.c[i][j])
                    + self.cmu * rank_mu;
            }
        }
        self.sigma *= ((self.cs / self.damps) * (ps_norm / self.chi_n - 1.0)).exp();
        self.sigma = self.sigma.clamp(1e-12, 1.0);
        let (vals, vecs) = jacobi_eigen(&self.c);
        self.d = vals.iter().map(|v| v.max(1e-20).sqrt()).collect();
        self.b = vecs;
    }
}

/// Eigenvalues and eigenvectors (columns) of a symmetric matrix, cyclic Jacobi rotations.
pub fn jacobi_eigen(m: &[Vec<f64>]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = m.len();
    let mut a: Vec<Vec<f64>> = m.to_vec();
    // Symmetrise (the update keeps C symmetric up to rounding).
    for i in 0..n {
        for j in 0..i {
            let s = 0.5 * (a[i][j] + a[j][i]);
            a[i][j] = s;
            a[j][i] = s;
        }
    }
    let mut v: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        let diag: f64 = (0..n).map(|i| a[i][i] * a[i][i]).sum();
        if off <= 1e-30 * diag.max(1e-300) {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k][p], v[k][q]);
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..n).map(|i| a[i][i]).collect(), v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(method: Method, dim: usize, budget: u64, seed: u64, f: &dyn Fn(&[f64]) -> f64) -> Trace {
        let opts = Options {
            method,
            budget,
            population: method.default_population(dim),
            seed,
            first: false,
        };
        minimise(
            dim,
            &opts,
            &mut |xs| xs.iter().map(|x| f(x)).collect(),
            &mut |_| {},
        )
    }

    /// Oracle: a quadratic with its minimum at a known interior point `c` (value 0 there): CEM
    /// and CMA-ES land within 1e-3 of it for every seed tried; random sampling with the same
    /// budget stays orders of magnitude further away (its expected nearest distance in 3-D
    /// with 600 points is ~0.05).
    #[test]
    fn cem_and_cmaes_find_the_minimum_of_a_quadratic() {
        let c = [0.31, 0.77, 0.52];
        let f = |x: &[f64]| {
            x.iter()
                .zip(c)
                .enumerate()
                .map(|(i, (a, b))| (i as f64 + 1.0) * (a - b).powi(2))
                .sum::<f64>()
        };
        for seed in 0..5 {
            for method in [Method::Cem, Method::Cmaes] {
                let t = run(method, 3, 600, seed, &f);
                let dist = t
                    .best_x
                    .iter()
                    .zip(c)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    dist < 1e-3,
                    "{method:?} seed {seed}: {:?} ({dist})",
                    t.best_x
                );
                assert_eq!(t.evaluations, 600);
            }
            let r = run(Method::Random, 3, 600, seed, &f);
            assert!(r.best_f > 1e-5, "random seed {seed}: {}", r.best_f);
        }
    }

    /// CMA-ES adapts its covariance: a rotated, ill-conditioned quadratic (condition 1e4)
    /// whose minimum is at (0.6, 0.4).
    #[test]
    fn cmaes_solves_a_rotated_ill_conditioned_quadratic() {
        let f = |x: &[f64]| {
            let (u, v) = (x[0] - 0.6, x[1] - 0.4);
            let (a, b) = ((u + v) / 2f64.sqrt(), (u - v) / 2f64.sqrt());
            1e4 * a * a + b * b
        };
        let t = run(Method::Cmaes, 2, 800, 3, &f);
        assert!(
            (t.best_x[0] - 0.6).abs() < 1e-3 && (t.best_x[1] - 0.4).abs() < 1e-3,
            "{:?}",
            t.best_x
        );
    }

    /// A minimum on the boundary (x = 0): the clipped/reflected samples reach it.
    #[test]
    fn a_minimum_on_the_boundary_is_reached() {
        let f = |x: &[f64]| x[0] + (x[1] - 0.5).powi(2);
        for method in [Method::Cem, Method::Cmaes] {
            let t = run(method, 2, 600, 1, &f);
            assert!(t.best_f < 1e-3, "{method:?}: {:?} {}", t.best_x, t.best_f);
        }
    }

    #[test]
    fn same_seed_same_trace_and_first_stops_early() {
        let g = |x: &[f64]| (x[0] - 0.37).powi(2);
        let a = run(Method::Cem, 1, 200, 9, &g);
        assert_eq!(a, run(Method::Cem, 1, 200, 9, &g));
        assert_ne!(a.best_x, run(Method::Cem, 1, 200, 10, &g).best_x);
        let f = |x: &[f64]| 0.9 - x[0];
        let opts = Options {
            method: Method::Random,
            budget: 1000,
            population: 10,
            seed: 1,
            first: true,
        };
        let t = minimise(
            1,
            &opts,
            &mut |xs| xs.iter().map(|x| f(x)).collect(),
            &mut |_| {},
        );
        // P(no point above 0.9 in 10) = 0.9^10: the first iteration finds one for this seed or
        // a later one does; either way the search stops at the first such iteration.
        let first_neg = t.curve.iter().position(|i| i.best < 0.0).unwrap();
        assert_eq!(first_neg + 1, t.curve.len());
        assert!(t.evaluations < 1000);
        // The best-so-far curve never rises.
        assert!(a.curve.windows(2).all(|w| w[1].best <= w[0].best));
    }

    #[test]
    fn jacobi_diagonalises() {
        let m = vec![
            vec![4.0, 1.0, 0.5],
            vec![1.0, 3.0, 0.2],
            vec![0.5, 0.2, 1.0],
        ];
        let (vals, vecs) = jacobi_eigen(&m);
        for k in 0..3 {
            for i in 0..3 {
                let mv: f64 = (0..3).map(|j| m[i][j] * vecs[j][k]).sum();
                assert!((mv - vals[k] * vecs[i][k]).abs() < 1e-12);
            }
        }
        // Trace and determinant (closed forms) are kept.
        assert!((vals.iter().sum::<f64>() - 8.0).abs() < 1e-12);
        let det = 4.0 * (3.0 - 0.04) - 1.0 * (1.0 - 0.1) + 0.5 * (0.2 - 1.5);
        assert!((vals.iter().product::<f64>() - det).abs() < 1e-10);
    }
}
