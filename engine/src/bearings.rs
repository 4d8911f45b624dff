//! The INDECT bearing estimator ([D] D2.6 §3.1) as a vehicle's `estimator bearings`: bearings
//! (azimuths) to the target taken at one instant by this vehicle and by the team mates whose
//! links reach it are triangulated (D-9–D-13, [`crate::estimation::indect::triangulate`]), and
//! the fixes are smoothed by the constant-velocity Kalman filter (D-15–D-18,
//! [`crate::estimation::indect::CvKalman`]).
//!
//! Choices where the source is silent (written here because this is where they act):
//! - **Azimuth only, in the horizontal plane.** The engine flies ground targets; each bearing is
//!   the line through the vehicle's horizontal position along the measured azimuth, so the fix
//!   needs two non-parallel bearings of one instant ([D]: with one, a known target altitude would
//!   have to be assumed, which a horizontal bearing cannot use). An instant with fewer gives no
//!   fix; the filter predicts through it.
//! - **Weights.** A bearing's error at the target is perpendicular to it with σ = r·σ_θ (range
//!   r, bearing noise σ_θ). The fix is computed twice: with equal weights, then with
//!   w_i = 1/(r_i σ_θ)² at the first fix's ranges. With those weights Â (D-11) is the Fisher
//!   information of the fix, so the fix's covariance handed to the filter is R = Â⁻¹.
//! - **When an instant is fused.** Team mates' bearings arrive after their link delay, so the
//!   bearings of instant t are fused at the first estimate at or after t + `hold` (the longest
//!   link delay of the mission), in time order; a bearing arriving later than that is dropped.
//! - **Position reports** (a team mate with a position estimator sends positions) are fused as
//!   direct updates with R = σ²I at their instant.
//! - **Start.** The t = 0 cue (the target's true state, [`crate::sim`]) starts the filter at that
//!   position and velocity, with prior variances σ_cue² and (1 m/s)²; without a cue, the first
//!   fix starts it with zero velocity and a (30 m/s)² velocity prior.

use crate::estimation::indect::{Bearing, CvKalman, triangulate};
use crate::estimation::{Measurement, TargetEstimate, TargetEstimator};
use nalgebra::Matrix3;
use std::collections::BTreeMap;

/// One bearing to the target: taken at `t_s` from `from_m`, azimuth `azimuth_rad` (anticlockwise
/// from +x, the engine's heading convention), with noise σ `sigma_rad`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BearingMeasurement {
    pub t_s: f64,
    pub from_m: [f64; 2],
    pub azimuth_rad: f64,
    pub sigma_rad: f64,
}

/// Bearings and position reports of one instant, waiting to be fused.
#[derive(Debug, Default)]
struct Pending {
    bearings: Vec<BearingMeasurement>,
    positions: Vec<Measurement>,
}

/// `estimator bearings`: triangulation of the team's bearings and a CV Kalman filter.
#[derive(Debug)]
pub struct BearingEstimator {
    q: f64,
    hold_s: f64,
    /// Instants not fused yet, keyed by the time stamp's bits (non-negative times order as their
    /// bits do).
    pending: BTreeMap<u64, Pending>,
    filter: Option<CvKalman>,
    /// The time the filter's state is at.
    filter_t: f64,
    /// Everything up to this instant has been fused; older arrivals are dropped.
    fused_until: f64,
    /// Fixes made (for tests and explanations).
    pub fixes: u64,
}

impl BearingEstimator {
    pub fn new(q_m2ps3: f64, hold_s: f64) -> BearingEstimator {
        BearingEstimator {
            q: q_m2ps3,
            hold_s,
            pending: BTreeMap::new(),
            filter: None,
            filter_t: 0.0,
            fused_until: f64::NEG_INFINITY,
            fixes: 0,
        }
    }

    fn slot(&mut self, t_s: f64) -> Option<&mut Pending> {
        (t_s > self.fused_until && t_s >= 0.0)
            .then(|| self.pending.entry(t_s.to_bits()).or_default())
    }

    /// A bearing, this vehicle's own or a team mate's.
    pub fn measure_bearing(&mut self, b: BearingMeasurement) {
        if let Some(p) = self.slot(b.t_s) {
            p.bearings.push(b);
        }
    }

    fn advance(&mut self, t: f64) {
        if let Some(f) = self.filter.as_mut()
            && t > self.filter_t
        {
            f.predict(t - self.filter_t);
            self.filter_t = t;
        }
    }

    fn fuse(&mut self, z: [f64; 2], r: Matrix3<f64>, t: f64, velocity_sd: f64) {
        match self.filter.as_mut() {
            Some(_) => {
                self.advance(t);
                if let Some(f) = self.filter.as_mut() {
                    f.update([z[0], z[1], 0.0], r);
                }
            }
            None => {
                let mut f = CvKalman::new([z[0], z[1], 0.0], 0.0, velocity_sd.powi(2), self.q);
                f.p.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
                self.filter = Some(f);
                self.filter_t = t;
            }
        }
    }

    /// Fuse every instant whose deliveries are all in by `t`.
    fn catch_up(&mut self, t: f64) {
        while let Some((&key, _)) = self.pending.first_key_value() {
            let ts = f64::from_bits(key);
            if ts + self.hold_s > t + 1e-9 {
                break;
            }
            let Some(p) = self.pending.remove(&key) else {
                break;
            };
            self.fused_until = ts;
            if let Some((z, r)) = fix(&p.bearings) {
                self.fixes += 1;
                self.fuse(z, r, ts, 30.0);
            }
            for m in p.positions {
                let r = Matrix3::identity() * m.sigma_m.powi(2);
                self.fuse(m.p, r, ts, 30.0);
            }
        }
    }
}

/// The fix of one instant's bearings and its covariance (see the module docs: two passes, the
/// second weighted by 1/(r σ_θ)²). `None` with fewer than two non-parallel bearings.
pub fn fix(bearings: &[BearingMeasurement]) -> Option<([f64; 2], Matrix3<f64>)> {
    if bearings.len() < 2 {
        return None;
    }
    let lines = |w: &dyn Fn(&BearingMeasurement) -> f64| -> Vec<Bearing> {
        bearings
            .iter()
            .map(|b| Bearing {
                position_m: [b.from_m[0], b.from_m[1], 0.0],
                direction: [b.azimuth_rad.cos(), b.azimuth_rad.sin(), 0.0],
                weight: w(b),
            })
            .collect()
    };
    let first = triangulate(&lines(&|_| 1.0))?;
    let weight = |b: &BearingMeasurement| {
        let r = (first[0] - b.from_m[0]).hypot(first[1] - b.from_m[1]);
        1.0 / (r.max(1.0) * b.sigma_rad).powi(2)
    };
    let weighted = lines(&weight);
    let q = triangulate(&weighted)?;
    // Â of D-11 with the inverse-variance weights: the information of the fix.
    let mut a = Matrix3::zeros();
    for br in &weighted {
        let d = nalgebra::Vector3::from(br.direction);
        a += br.weight * (Matrix3::identity() - d * d.transpose());
    }
    let mut r = a.try_inverse()?;
    // The vertical row is the horizontal bearings' artefact (z = 0 by construction): keep it
    // out of the horizontal filter.
    for i in 0..2 {
        r[(i, 2)] = 0.0;
        r[(2, i)] = 0.0;
    }
    r[(2, 2)] = 1.0;
    Some(([q[0], q[1]], r))
}

impl TargetEstimator for BearingEstimator {
    fn measure_own(&mut self, m: Measurement) {
        if let Some(p) = self.slot(m.t_s) {
            p.positions.push(m);
        }
    }

    fn measure_received(&mut self, m: Measurement) {
        self.measure_own(m);
    }

    fn measure_bearing(&mut self, b: BearingMeasurement) {
        BearingEstimator::measure_bearing(self, b);
    }

    fn estimate(&mut self, t: f64) -> Option<TargetEstimate> {
        self.catch_up(t);
        let f = self.filter.as_ref()?;
        let mut f = f.clone();
        if t > self.filter_t {
            f.predict(t - self.filter_t);
        }
        let (p, v) = (f.position(), f.velocity());
        Some(TargetEstimate {
            t_s: t,
            p: [p[0], p[1]],
            heading: v[1].atan2(v[0]),
            speed: v[0].hypot(v[1]),
        })
    }

    fn cue(&mut self, e: TargetEstimate, sigma_m: f64) {
        let mut f = CvKalman::new([e.p[0], e.p[1], 0.0], sigma_m.powi(2), 1.0, self.q);
        f.x[3] = e.speed * e.heading.cos();
        f.x[4] = e.speed * e.heading.sin();
        self.filter = Some(f);
        self.filter_t = e.t_s;
        self.fused_until = self.fused_until.max(e.t_s);
    }
}
