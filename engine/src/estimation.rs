//! Target estimation ([Z] Ch. 5): second-order least squares, batch then sequential (§5.1), the
//! sliding-window position fit (§5.2), prediction while no measurement arrives, data fusion
//! (Eq. 5.29) and the fitting error (Eq. 5.32).
//!
//! Choices where the source is loose (readings Z-7, Z-8 (i) of `docs/algorithms.md`):
//! - Time bases are **centred and scaled**: `τ = (t − t_ref)/T`, the fits are identical
//!   mathematically and HᵀH stays well conditioned. §5.2 uses t_ref = the newest entry of the
//!   window and T = the window span; §5.1 fixes t_ref = the mean time of its batch and T = its
//!   span for the whole sequential phase.
//! - (5.4)/(5.14) use the actual time between measurements, not Δt; (5.15) uses y (not x).
//! - §5.1 heading measurements are unwrapped before fitting, and the estimate is wrapped after.
//! - (5.10): W = I, so W⁻¹ = 1 and P₁ = (HᵀH)⁻¹ from the batch.
//! - (5.32) is evaluated in the fit's own basis over the current window, on the (fused) entries.
//! - Fewer points than a quadratic needs: one point gives a constant fit, two a linear one.
//!
//! All matrices are fixed-size nalgebra `SMatrix` (platform-independent kernels).

use crate::vehicle::wrap_pi;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// A time-stamped position measurement of a target (Eq. 5.1–5.2, 5.26–5.27).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    pub t_s: f64,
    pub p: [f64; 2],
    /// Noise standard deviation σ of the sensor that took it (per axis).
    pub sigma_m: f64,
}

/// A vehicle's estimate of its target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetEstimate {
    pub t_s: f64,
    pub p: [f64; 2],
    pub heading: f64,
    pub speed: f64,
}

/// What the simulation loop needs from an estimator.
pub trait TargetEstimator: std::fmt::Debug + Send {
    /// A measurement taken by this vehicle's own sensor.
    fn measure_own(&mut self, m: Measurement);
    /// A measurement received over a link from a team mate (same time stamp convention).
    fn measure_received(&mut self, m: Measurement) {
        let _ = m;
    }
    /// A bearing to the target (own or a team mate's, [`crate::bearings`]); estimators that
    /// fit positions ignore it.
    fn measure_bearing(&mut self, b: crate::bearings::BearingMeasurement) {
        let _ = b;
    }
    /// The estimate at time t (prediction when no measurement arrived since).
    fn estimate(&mut self, t: f64) -> Option<TargetEstimate>;
    /// The t = 0 target cue ([`crate::sim`], "Target cue"): the target's true start state, as if
    /// handed off by the ground segment. By default one own measurement of the position
    /// (σ of the vehicle's sensor); estimators that need a velocity also use heading and speed.
    fn cue(&mut self, e: TargetEstimate, sigma_m: f64) {
        self.measure_own(Measurement {
            t_s: e.t_s,
            p: e.p,
            sigma_m,
        });
    }
}

/// Weighted-free quadratic least-squares fit of (τ, z) samples, τ the centred scaled time.
/// Returns [a, b, c] with z ≈ a + bτ + cτ²; the degree drops with fewer points.
fn quad_fit(taus: &[f64], zs: &[f64]) -> Vector3<f64> {
    let n = taus.len();
    let deg = n.saturating_sub(1).min(2);
    let mut hth = Matrix3::<f64>::zeros();
    let mut htz = Vector3::<f64>::zeros();
    for (&tau, &z) in taus.iter().zip(zs) {
        let h = Vector3::new(1.0, tau, tau * tau);
        hth += h * h.transpose();
        htz += h * z;
    }
    for d in (deg + 1)..3 {
        for j in 0..3 {
            hth[(d, j)] = 0.0;
            hth[(j, d)] = 0.0;
        }
        hth[(d, d)] = 1.0;
        htz[d] = 0.0;
    }
    hth.lu().solve(&htz).unwrap_or_else(Vector3::zeros)
}

/// A quadratic in centred time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadratic {
    pub t_ref: f64,
    pub scale: f64,
    pub coef: Vector3<f64>,
}

impl Quadratic {
    pub fn value(&self, t: f64) -> f64 {
        let tau = (t - self.t_ref) / self.scale;
        self.coef[0] + self.coef[1] * tau + self.coef[2] * tau * tau
    }
    pub fn derivative(&self, t: f64) -> f64 {
        let tau = (t - self.t_ref) / self.scale;
        (self.coef[1] + 2.0 * self.coef[2] * tau) / self.scale
    }
}

// ------------------------------------------------------------------------------------------------
// §5.2 position estimator with fusion
// ------------------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    t: f64,
    own: Option<([f64; 2], f64)>,
    other: Option<([f64; 2], f64)>,
}

impl Entry {
    /// Eq. 5.29: own only (case 1), optimal fusion (case 2), received only (case 3).
    fn fused(&self) -> [f64; 2] {
        match (self.own, self.other) {
            (Some((pi, si)), Some((pj, sj))) => {
                let (vi, vj) = (si * si, sj * sj);
                let (wi, wj) = (vj / (vi + vj), vi / (vi + vj));
                [wi * pi[0] + wj * pj[0], wi * pi[1] + wj * pj[1]]
            }
            (Some((p, _)), None) | (None, Some((p, _))) => p,
            (None, None) => [f64::NAN, f64::NAN],
        }
    }
}

/// §5.2: sliding-window quadratic fit of x(t) and y(t) over the last `n_sw` measurement
/// instants (Eq. 5.16–5.25), with fusion of received measurements (5.29).
#[derive(Debug, Clone)]
pub struct PositionEstimator {
    n_sw: usize,
    entries: VecDeque<Entry>,
    fit: Option<(Quadratic, Quadratic)>,
    /// The cue's (t, velocity): used while the cue is the window's only entry.
    cue_velocity: Option<(f64, [f64; 2])>,
}

impl PositionEstimator {
    pub fn new(window: usize) -> PositionEstimator {
        PositionEstimator {
            n_sw: window.max(1),
            entries: VecDeque::new(),
            fit: None,
            cue_velocity: None,
        }
    }

    fn insert(&mut self, t: f64, own: bool, p: [f64; 2], sigma: f64) {
        let pos = self
            .entries
            .iter()
            .position(|e| (e.t - t).abs() <= 1e-9 || e.t > t);
        let slot = match pos {
            Some(i) if (self.entries[i].t - t).abs() <= 1e-9 => i,
            Some(i) => {
                self.entries.insert(
                    i,
                    Entry {
                        t,
                        own: None,
                        other: None,
                    },
                );
                i
            }
            None => {
                self.entries.push_back(Entry {
                    t,
                    own: None,
                    other: None,
                });
                self.entries.len() - 1
            }
        };
        if own {
            self.entries[slot].own = Some((p, sigma));
        } else {
            self.entries[slot].other = Some((p, sigma));
        }
        while self.entries.len() > self.n_sw {
            self.entries.pop_front();
        }
        self.refit();
    }

    fn refit(&mut self) {
        let n = self.entries.len();
        if n == 0 {
            self.fit = None;
            return;
        }
        let t_ref = self.entries[n - 1].t;
        let scale = (t_ref - self.entries[0].t).max(1.0);
        let taus: Vec<f64> = self.entries.iter().map(|e| (e.t - t_ref) / scale).collect();
        let fused: Vec<[f64; 2]> = self.entries.iter().map(Entry::fused).collect();
        let xs: Vec<f64> = fused.iter().map(|p| p[0]).collect();
        let ys: Vec<f64> = fused.iter().map(|p| p[1]).collect();
        self.fit = Some((
            Quadratic {
                t_ref,
                scale,
                coef: quad_fit(&taus, &xs),
            }, // (5.18)
            Quadratic {
                t_ref,
                scale,
                coef: quad_fit(&taus, &ys),
            }, // (5.19)
        ));
    }

    /// Number of entries in the window.
    pub fn len(&self) -> usize {
        self.entries.len()
    }
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The fitting error J* of Eq. 5.32 over the current window, normalised by σ1².
    pub fn fitting_error(&self, sigma1: f64) -> f64 {
        let Some((fx, _)) = &self.fit else { return 0.0 };
        self.entries
            .iter()
            .map(|e| (e.fused()[0] - fx.value(e.t)).powi(2))
            .sum::<f64>()
            / (sigma1 * sigma1)
    }
}

impl TargetEstimator for PositionEstimator {
    fn measure_own(&mut self, m: Measurement) {
        self.insert(m.t_s, true, m.p, m.sigma_m);
    }
    fn measure_received(&mut self, m: Measurement) {
        self.insert(m.t_s, false, m.p, m.sigma_m);
    }
    /// The cue is the window's first entry; until a second entry arrives the estimate is
    /// dead-reckoned from it with the cue's heading and speed (a one-point fit has no velocity).
    fn cue(&mut self, e: TargetEstimate, sigma_m: f64) {
        self.insert(e.t_s, true, e.p, sigma_m);
        let (s, c) = libm::sincos(e.heading);
        self.cue_velocity = Some((e.t_s, [e.speed * c, e.speed * s]));
    }
    /// Eq. 5.20–5.25 at t; with no new measurement the coefficients are kept and extrapolated.
    fn estimate(&mut self, t: f64) -> Option<TargetEstimate> {
        if let (Some((tc, v)), 1) = (self.cue_velocity, self.entries.len())
            && (self.entries[0].t - tc).abs() <= 1e-9
        {
            let p0 = self.entries[0].fused();
            let dt = t - tc;
            return Some(TargetEstimate {
                t_s: t,
                p: [p0[0] + v[0] * dt, p0[1] + v[1] * dt],
                heading: libm::atan2(v[1], v[0]),
                speed: v[0].hypot(v[1]),
            });
        }
        let (fx, fy) = self.fit.as_ref()?;
        let (vx, vy) = (fx.derivative(t), fy.derivative(t)); // (5.22)–(5.23)
        Some(TargetEstimate {
            t_s: t,
            p: [fx.value(t), fy.value(t)],
            heading: libm::atan2(vy, vx), // (5.25)
            speed: vx.hypot(vy),          // (5.24)
        })
    }
}

// ------------------------------------------------------------------------------------------------
// §5.1 heading/speed estimator
// ------------------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy)]
struct Rls {
    x: Vector3<f64>,
    p: Matrix3<f64>,
}

impl Rls {
    /// Eq. 5.9–5.11 with W⁻¹ = 1.
    fn update(&mut self, h: Vector3<f64>, z: f64) {
        let ph = self.p * h;
        let s = h.dot(&ph) + 1.0;
        let k = ph / s; // (5.10)
        self.x += k * (z - h.dot(&self.x)); // (5.9)
        self.p = (Matrix3::identity() - k * h.transpose()) * self.p; // (5.11)
    }
}

/// §5.1: heading and speed "measurements" from consecutive positions (5.3–5.4), a batch
/// quadratic fit over the first `np − 1` of them (5.7–5.8), then sequential least squares
/// (5.9–5.11); the position is dead-reckoned from the last measured (or estimated) position
/// (5.14–5.15).
#[derive(Debug, Clone)]
pub struct HeadingSpeedEstimator {
    np: usize,
    last_meas: Option<(f64, [f64; 2])>,
    batch: Vec<(f64, f64, f64)>,
    last_psi: Option<f64>,
    fit: Option<(f64, f64, Rls, Rls)>,
    /// Dead-reckoning anchor: last measured or estimated position and its time.
    anchor: Option<(f64, [f64; 2])>,
    /// Prediction step for dead reckoning (the measurement period, once known).
    te: f64,
}

impl HeadingSpeedEstimator {
    /// `batch` is np, the number of position measurements of the batch phase (≥ 4).
    pub fn new(batch: usize) -> HeadingSpeedEstimator {
        HeadingSpeedEstimator {
            np: batch.max(4),
            last_meas: None,
            batch: Vec::new(),
            last_psi: None,
            fit: None,
            anchor: None,
            te: 1.0,
        }
    }

    fn psi_v(&self, t: f64) -> Option<(f64, f64)> {
        let (t_ref, scale, rp, rv) = self.fit.as_ref()?;
        let tau = (t - t_ref) / scale;
        let h = Vector3::new(1.0, tau, tau * tau);
        Some((h.dot(&rp.x), h.dot(&rv.x).max(0.0))) // (5.12)–(5.13)
    }
}

impl TargetEstimator for HeadingSpeedEstimator {
    fn measure_own(&mut self, m: Measurement) {
        if let Some((t0, p0)) = self.last_meas {
            let dt = m.t_s - t0;
            if dt > 0.0 {
                self.te = dt;
                let (dx, dy) = (m.p[0] - p0[0], m.p[1] - p0[1]);
                let raw = libm::atan2(dy, dx); // (5.3)
                // Unwrap against the previous heading measurement (Z-8(i)).
                let psi = match self.last_psi {
                    Some(prev) => prev + wrap_pi(raw - prev),
                    None => raw,
                };
                self.last_psi = Some(psi);
                let v = dx.hypot(dy) / dt; // (5.4), Z-7
                match &mut self.fit {
                    None => {
                        self.batch.push((m.t_s, psi, v));
                        if self.batch.len() >= self.np - 1 {
                            let n = self.batch.len() as f64;
                            let t_ref = self.batch.iter().map(|b| b.0).sum::<f64>() / n;
                            let scale =
                                (self.batch[self.batch.len() - 1].0 - self.batch[0].0).max(1.0);
                            let taus: Vec<f64> =
                                self.batch.iter().map(|b| (b.0 - t_ref) / scale).collect();
                            let psis: Vec<f64> = self.batch.iter().map(|b| b.1).collect();
                            let vs: Vec<f64> = self.batch.iter().map(|b| b.2).collect();
                            let mut hth = Matrix3::zeros();
                            for &tau in &taus {
                                let h = Vector3::new(1.0, tau, tau * tau);
                                hth += h * h.transpose();
                            }
                            let p = hth.try_inverse().unwrap_or_else(Matrix3::identity); // P₁ = (HᵀH)⁻¹
                            self.fit = Some((
                                t_ref,
                                scale,
                                Rls {
                                    x: quad_fit(&taus, &psis),
                                    p,
                                }, // (5.7)
                                Rls {
                                    x: quad_fit(&taus, &vs),
                                    p,
                                }, // (5.8)
                            ));
                        }
                    }
                    Some((t_ref, scale, rp, rv)) => {
                        let tau = (m.t_s - *t_ref) / *scale;
                        let h = Vector3::new(1.0, tau, tau * tau);
                        rp.update(h, psi);
                        rv.update(h, v);
                    }
                }
            }
        }
        self.last_meas = Some((m.t_s, m.p));
        self.anchor = Some((m.t_s, m.p));
    }

    /// The cue is the first position measurement (the §5.1 headings and speeds come from
    /// consecutive positions); its heading is the unwrap reference and the pre-batch heading.
    fn cue(&mut self, e: TargetEstimate, sigma_m: f64) {
        self.measure_own(Measurement {
            t_s: e.t_s,
            p: e.p,
            sigma_m,
        });
        if self.last_psi.is_none() {
            self.last_psi = Some(e.heading);
        }
    }

    fn estimate(&mut self, t: f64) -> Option<TargetEstimate> {
        let (mut ta, mut p) = self.anchor?;
        match self.psi_v(ta) {
            None => {
                // Before the batch completes: last measurement, last raw heading/speed.
                Some(TargetEstimate {
                    t_s: t,
                    p,
                    heading: wrap_pi(self.last_psi.unwrap_or(0.0)),
                    speed: 0.0,
                })
            }
            Some(_) => {
                // Dead reckoning (5.14)–(5.15) in steps of at most Te.
                while t - ta > 1e-9 {
                    let h = (t - ta).min(self.te);
                    let (psi, v) = self.psi_v(ta).unwrap_or((0.0, 0.0));
                    let (s, c) = libm::sincos(psi);
                    p = [p[0] + v * c * h, p[1] + v * s * h];
                    ta += h;
                }
                self.anchor = Some((ta.max(self.anchor.map_or(ta, |a| a.0)), p));
                let (psi, v) = self.psi_v(t).unwrap_or((0.0, 0.0));
                Some(TargetEstimate {
                    t_s: t,
                    p,
                    heading: wrap_pi(psi),
                    speed: v,
                })
            }
        }
    }
}

/// The true target state, for `Estimator::Truth`.
#[derive(Debug, Clone, Default)]
pub struct TruthEstimator {
    last: Option<TargetEstimate>,
}

impl TruthEstimator {
    pub fn set(&mut self, e: TargetEstimate) {
        self.last = Some(e);
    }
}

impl TargetEstimator for TruthEstimator {
    fn measure_own(&mut self, _m: Measurement) {}
    fn estimate(&mut self, _t: f64) -> Option<TargetEstimate> {
        self.last
    }
}

/// [D] INDECT D2.6 §3.1: multi-UAV bearing triangulation (after Bethke et al.) and the
/// constant-velocity Kalman filter that smooths the triangulated fixes.
///
/// Library pieces with their own analytic tests (`tests/estimation.rs`); a vehicle flies them
/// as `estimator bearings` ([`crate::bearings`], `tests/bearings.rs`).
///
/// - [`triangulate`]: q̂* = Â⁻¹ b̂ (D-9), Â = Σ w_i (I − d̂_i d̂_iᵀ) (D-11), b̂ = Σ w_i (I − d̂_i
///   d̂_iᵀ) x̂_i (D-13): the point minimising the weighted squared distances to the bearing lines.
///   Directions are normalised first; `None` when Â is singular (fewer than two non-parallel
///   bearings, §3.1: then a known target altitude must be assumed), i.e. when its smallest
///   eigenvalue is below 1e-9 of the total weight. O(n) in the number of UAVs.
/// - [`CvKalman`]: state [x, y, z, ẋ, ẏ, ż] (D-15), F = [I Δt·I; 0 I], H = [I 0] (D-18), the
///   standard discrete predict/update; Q is not given by [D] (D-5): the white-noise-acceleration
///   Q with spectral density `q` (m²/s³), Q = q [Δt³/3 I, Δt²/2 I; Δt²/2 I, Δt I].
pub mod indect {
    use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

    /// One UAV's bearing: its position x̂_i, a direction d̂_i (any length > 0) and a weight w_i.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Bearing {
        pub position_m: [f64; 3],
        pub direction: [f64; 3],
        pub weight: f64,
    }

    /// D-9/D-11/D-13; `None` when Â is singular or a bearing is unusable.
    pub fn triangulate(bearings: &[Bearing]) -> Option<[f64; 3]> {
        let (mut a, mut b, mut wsum) = (Matrix3::zeros(), Vector3::zeros(), 0.0);
        for br in bearings {
            let d = Vector3::from(br.direction);
            let n = d.norm();
            if !(n > 0.0 && n.is_finite() && br.weight > 0.0 && br.weight.is_finite()) {
                return None;
            }
            let d = d / n;
            let proj = Matrix3::identity() - d * d.transpose();
            a += br.weight * proj;
            b += br.weight * (proj * Vector3::from(br.position_m));
            wsum += br.weight;
        }
        if wsum <= 0.0 {
            return None;
        }
        let eig = a.symmetric_eigen();
        if eig.eigenvalues.min() < 1e-9 * wsum {
            return None;
        }
        let q = a.try_inverse()? * b;
        q.iter().all(|v| v.is_finite()).then(|| [q[0], q[1], q[2]])
    }

    /// The constant-velocity Kalman filter of D-15–D-18.
    #[derive(Debug, Clone, PartialEq)]
    pub struct CvKalman {
        pub x: SVector<f64, 6>,
        pub p: SMatrix<f64, 6, 6>,
        /// White-noise-acceleration spectral density, m²/s³ (resolution of D-5).
        pub q: f64,
    }

    impl CvKalman {
        /// Start at position `z0` with zero velocity; `p0_pos`/`p0_vel` the prior variances.
        pub fn new(z0: [f64; 3], p0_pos: f64, p0_vel: f64, q: f64) -> CvKalman {
            let mut x = SVector::<f64, 6>::zeros();
            x.fixed_rows_mut::<3>(0).copy_from(&Vector3::from(z0));
            let mut p = SMatrix::<f64, 6, 6>::zeros();
            for i in 0..3 {
                p[(i, i)] = p0_pos;
                p[(i + 3, i + 3)] = p0_vel;
            }
            CvKalman { x, p, q }
        }
        /// x⁻ = F x, P⁻ = F P Fᵀ + Q.
        pub fn predict(&mut self, dt: f64) {
            let mut f = SMatrix::<f64, 6, 6>::identity();
            let mut qm = SMatrix::<f64, 6, 6>::zeros();
            for i in 0..3 {
                f[(i, i + 3)] = dt;
                qm[(i, i)] = self.q * dt.powi(3) / 3.0;
                qm[(i, i + 3)] = self.q * dt * dt / 2.0;
                qm[(i + 3, i)] = self.q * dt * dt / 2.0;
                qm[(i + 3, i + 3)] = self.q * dt;
            }
            self.x = f * self.x;
            self.p = f * self.p * f.transpose() + qm;
        }
        /// K = P⁻Hᵀ(H P⁻ Hᵀ + R)⁻¹, x = x⁻ + K(z − H x⁻), P = (I − K H) P⁻ (R = the fix's
        /// covariance). `false` (nothing changed) when the innovation covariance is singular.
        pub fn update(&mut self, z: [f64; 3], r: Matrix3<f64>) -> bool {
            let mut h = SMatrix::<f64, 3, 6>::zeros();
            for i in 0..3 {
                h[(i, i)] = 1.0;
            }
            let s = h * self.p * h.transpose() + r;
            let Some(si) = s.try_inverse() else {
                return false;
            };
            let k = self.p * h.transpose() * si;
            let innov = Vector3::from(z) - h * self.x;
            self.x += k * innov;
            self.p = (SMatrix::<f64, 6, 6>::identity() - k * h) * self.p;
            self.p = 0.5 * (self.p + self.p.transpose());
            true
        }
        pub fn position(&self) -> [f64; 3] {
            [self.x[0], self.x[1], self.x[2]]
        }
        pub fn velocity(&self) -> [f64; 3] {
            [self.x[3], self.x[4], self.x[5]]
        }
    }
}
