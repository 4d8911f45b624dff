//! The Probabilistic Threat Exposure Map, Eq. 3.10–3.38 ([Z] Ch. 3).
//!
//! A [`Ptem`] is built once from a [`plan::ThreatMap`] and evaluated at any point and time:
//! value (Eq. 3.10–3.12, per m²), analytic gradient (3.18–3.19), Hessian (3.29–3.31 in their
//! corrected form, reading Z-2), the minimizing angle (3.21), the region (3.13–3.15), the
//! minima over a closed disk (§3.6) and grid evaluation.
//!
//! For many evaluations at one instant, take a [`Snapshot`] ([`Ptem::snapshot`]): it resolves the
//! time laws (moving means, keyframed σ, activity windows) once. A snapshot may carry a *cutoff*
//! ([`Ptem::snapshot_with_cutoff`]): a Gaussian term is skipped at points where its value is
//! provably below `eps`, so the result is within `n_terms · eps` of the full sum (see
//! [`Snapshot::cutoff_bound`]). Guidance uses a cutoff far below any threshold it compares with.
//!
//! Units: positions in metres, densities per m² (multiply by 1e6 for the dissertation's km⁻²).
//! Rotated Gaussians (`rotation_rad`) use local axes `u = R(−θ)(r − µ)`; σx, σy are the
//! standard deviations along those axes.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Regions**: A3 is f ≥ fr, A1 is f ≤ fmax, A2 between; a map without fmax has no A1.
//! - **Hessian** (3.29–3.31): the analytically correct form (Z-2), checked against central
//!   differences; rotated terms are differentiated in their own axes and rotated back.
//! - **Disk minima** (§3.6): S_BM by 360-sample bracketing of f_θ plus bisection, S_LM by damped
//!   Newton from a 9 × 9 seed grid and the term means; S_min keeps every candidate within a
//!   relative 1e-9 of the least value. Uniform terms are constant in pieces: they add to values
//!   but not to derivatives.
//! - **3σ subset** (§8.1.3): [`LocalSubset`], error ≤ exp(−k²/2)·Σ peaks (stated on the type).
//! - **Guidance cutoff**: guidance snapshots skip a Gaussian where it is below
//!   1e-9·min(fmax, fr); the total error is ≤ n·that, far below any threshold compared with.

use crate::plan::{self, MeanLaw, SigmaLaw, ThreatKind};
use crate::trajectory::Region;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

mod collision;
pub use collision::CollisionField;

/// A term of the map, resolved at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TermAt {
    Gaussian(GaussAt),
    Uniform {
        x_min: f64,
        x_max: f64,
        y_min: f64,
        y_max: f64,
        density: f64,
    },
}

/// A Gaussian term at one time: mean, standard deviations along its own axes, rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussAt {
    pub mean: [f64; 2],
    pub sigma: [f64; 2],
    /// cos θ, sin θ of the rotation (1, 0 for axis-aligned terms).
    pub cos: f64,
    pub sin: f64,
    /// 1 / (2π σx σy): the peak density.
    pub peak: f64,
    /// Squared radius beyond which the term is below the snapshot's cutoff (∞: never skipped).
    pub cutoff_r2: f64,
}

impl GaussAt {
    #[inline]
    fn local(&self, p: [f64; 2]) -> (f64, f64) {
        let dx = p[0] - self.mean[0];
        let dy = p[1] - self.mean[1];
        (
            self.cos * dx + self.sin * dy,
            -self.sin * dx + self.cos * dy,
        )
    }
    #[inline]
    fn skipped(&self, p: [f64; 2]) -> bool {
        let dx = p[0] - self.mean[0];
        let dy = p[1] - self.mean[1];
        dx * dx + dy * dy > self.cutoff_r2
    }
    /// Value, Eq. 3.10 (with rotation).
    #[inline]
    pub fn value(&self, p: [f64; 2]) -> f64 {
        self.peak * libm::exp(-self.q(p))
    }
    /// q = ½ (u²/σx² + v²/σy²) at `p`, the exponent of [`GaussAt::value`] (`f = peak · e^(−q)`).
    #[inline]
    fn q(&self, p: [f64; 2]) -> f64 {
        let (u, v) = self.local(p);
        0.5 * (u * u / (self.sigma[0] * self.sigma[0]) + v * v / (self.sigma[1] * self.sigma[1]))
    }
    /// Value and gradient, Eq. 3.18–3.19 (rotated back to the x, y frame).
    #[inline]
    pub fn value_gradient(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        let (u, v) = self.local(p);
        let (sx2, sy2) = (self.sigma[0] * self.sigma[0], self.sigma[1] * self.sigma[1]);
        let f = self.peak * libm::exp(-0.5 * (u * u / sx2 + v * v / sy2));
        let fu = -u / sx2 * f;
        let fv = -v / sy2 * f;
        (
            f,
            [self.cos * fu - self.sin * fv, self.sin * fu + self.cos * fv],
        )
    }
    /// Hessian, Eq. 3.29–3.31 corrected (Z-2), rotated: H = R H_local Rᵀ.
    #[inline]
    pub fn hessian(&self, p: [f64; 2]) -> [[f64; 2]; 2] {
        let (u, v) = self.local(p);
        let (sx2, sy2) = (self.sigma[0] * self.sigma[0], self.sigma[1] * self.sigma[1]);
        let f = self.peak * libm::exp(-0.5 * (u * u / sx2 + v * v / sy2));
        // (3.29): f_xx = −f/σx² [1 − (x−µx)²/σx²]; (3.30) likewise; (3.31): f_xy = + (x−µx)(y−µy)/(σx²σy²) f.
        let huu = -f / sx2 * (1.0 - u * u / sx2);
        let hvv = -f / sy2 * (1.0 - v * v / sy2);
        let huv = u * v / (sx2 * sy2) * f;
        let (c, s) = (self.cos, self.sin);
        // R = [[c, −s], [s, c]]
        let hxx = c * c * huu - 2.0 * c * s * huv + s * s * hvv;
        let hyy = s * s * huu + 2.0 * c * s * huv + c * c * hvv;
        let hxy = c * s * huu + (c * c - s * s) * huv - c * s * hvv;
        [[hxx, hxy], [hxy, hyy]]
    }
    /// Largest standard deviation.
    pub fn sigma_max(&self) -> f64 {
        self.sigma[0].max(self.sigma[1])
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Term {
    kind: ThreatKind,
    active: Option<plan::Window>,
    /// sin θ, cos θ of a Gaussian's rotation, computed once (the same `sincos` every
    /// [`Term::at`] computed before; (0, 1) for axis-aligned terms).
    rotation: (f64, f64),
}

impl Term {
    /// A §8.1.4 collision-avoidance term: a circular Gaussian of σ `sigma_m`, always active
    /// ([`Ptem::push_circular`] and the shared [`CollisionField`] both build it here).
    fn circular(mean: MeanLaw, sigma_m: f64) -> Term {
        Term::new(
            ThreatKind::Gaussian {
                mean,
                sigma: SigmaLaw::Fixed {
                    sigma_m: [sigma_m, sigma_m],
                },
                rotation_rad: 0.0,
            },
            None,
        )
    }

    fn new(kind: ThreatKind, active: Option<plan::Window>) -> Term {
        let rotation = match &kind {
            ThreatKind::Gaussian { rotation_rad, .. } if *rotation_rad != 0.0 => {
                libm::sincos(*rotation_rad)
            }
            _ => (0.0, 1.0),
        };
        Term {
            kind,
            active,
            rotation,
        }
    }

    fn at(&self, t: f64) -> Option<TermAt> {
        if let Some(w) = self.active
            && !w.contains(t)
        {
            return None;
        }
        Some(match &self.kind {
            ThreatKind::Gaussian { mean, sigma, .. } => {
                let mean = match mean {
                    MeanLaw::Fixed { at_m } => *at_m,
                    m => m.at(t),
                };
                let sigma = match sigma {
                    SigmaLaw::Fixed { sigma_m } => *sigma_m,
                    s => s.at(t),
                };
                let (sin, cos) = self.rotation;
                TermAt::Gaussian(GaussAt {
                    mean,
                    sigma,
                    cos,
                    sin,
                    peak: 1.0 / (2.0 * PI * sigma[0] * sigma[1]),
                    cutoff_r2: f64::INFINITY,
                })
            }
            // Eq. 3.11 with the Z-1 fix: zero whenever the point is outside the rectangle.
            ThreatKind::Uniform {
                x_min_m,
                x_max_m,
                y_min_m,
                y_max_m,
            } => TermAt::Uniform {
                x_min: *x_min_m,
                x_max: *x_max_m,
                y_min: *y_min_m,
                y_max: *y_max_m,
                density: 1.0 / ((x_max_m - x_min_m) * (y_max_m - y_min_m)),
            },
        })
    }
}

/// The map: its terms with their time laws and the region thresholds.
#[derive(Debug, Clone, PartialEq)]
pub struct Ptem {
    terms: Vec<Term>,
    /// A1/A2 boundary per m² (Eq. 3.13); `None`: the spec has no A1.
    pub fmax: Option<f64>,
    /// A2/A3 boundary per m² (Eq. 3.15).
    pub fr: f64,
    /// Indices of the terms added by [`Ptem::push_circular`] (the §8.1.4 collision terms).
    collision: Vec<usize>,
    /// A shared field of collision terms ([`Ptem::set_collision_field`]), after every term of
    /// `terms`.
    field: Option<FieldRef>,
}

/// A vehicle's view of a [`CollisionField`]: every term but its own.
#[derive(Debug, Clone, PartialEq)]
struct FieldRef {
    field: Arc<CollisionField>,
    exclude: Option<u32>,
}

/// A [`FieldRef`] resolved at a snapshot's time, with the snapshot's cutoff.
#[derive(Debug, Clone, PartialEq)]
struct FieldAt {
    field: Arc<CollisionField>,
    exclude: Option<u32>,
    t: f64,
    /// The cutoff of every term of the field (one σ, so one value; ∞ without a cutoff).
    cutoff_r2: f64,
}

impl FieldAt {
    fn new(r: &FieldRef, t: f64) -> FieldAt {
        FieldAt {
            field: r.field.clone(),
            exclude: r.exclude,
            t,
            cutoff_r2: f64::INFINITY,
        }
    }

    /// Term `j` as the snapshot of the pushed terms would hold it.
    #[inline]
    fn gauss(&self, j: u32) -> GaussAt {
        let mut g = self.field.gauss_at(j, self.t);
        g.cutoff_r2 = self.cutoff_r2;
        g
    }

    /// Call `f` with every term that may be non-zero and not skipped at `p`, ascending.
    #[inline]
    fn each_near(&self, p: [f64; 2], mut f: impl FnMut(&GaussAt)) {
        if self.cutoff_r2 < 0.0 || self.field.is_empty() {
            return; // skipped everywhere (or nothing to evaluate)
        }
        let r = self.field.zero_reach().min(self.cutoff_r2.sqrt()) + self.field.drift(self.t);
        self.field.with_candidates(p, r, self.exclude, |js| {
            for &j in js {
                f(&self.gauss(j));
            }
        });
    }

    fn count(&self) -> usize {
        self.field.len() - usize::from(self.exclude.is_some())
    }

    /// Every term of the view, in order.
    fn all(&self) -> impl Iterator<Item = GaussAt> + '_ {
        (0..self.field.len() as u32)
            .filter(|&j| Some(j) != self.exclude)
            .map(|j| self.gauss(j))
    }
}

/// Where on a disk a minimum was found (§3.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MinimumKind {
    /// S_LM, Eq. 3.32.
    Interior,
    /// S_BM, Eq. 3.37.
    Boundary,
}

/// One candidate minimum on a disk.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiskMinimum {
    pub at: [f64; 2],
    pub value: f64,
    pub kind: MinimumKind,
}

impl Ptem {
    /// Build the map from the Plan's threat map (hard zones live in [`crate::world::zones`]).
    pub fn new(map: &plan::ThreatMap) -> Ptem {
        Ptem {
            terms: map
                .threats
                .iter()
                .map(|th| Term::new(th.kind.clone(), th.active))
                .collect(),
            fmax: map.fmax_per_m2,
            fr: map.fr_per_m2,
            collision: Vec::new(),
            field: None,
        }
    }

    /// Take the §8.1.4 collision terms from a shared field: every term of `field` except the
    /// one at index `exclude` (the vehicle's own), after the map's terms, in field order. The
    /// map then gives the bits of [`Ptem::push_circular`] of the same terms in the same order, at
    /// any point and time, while an evaluation visits only the terms within reach (see
    /// [`CollisionField`]). Replaces a field set before.
    pub fn set_collision_field(&mut self, field: Arc<CollisionField>, exclude: Option<usize>) {
        self.field = Some(FieldRef {
            field,
            exclude: exclude.map(|j| j as u32),
        });
    }

    /// The largest value a single collision term (§8.1.4, added by [`Ptem::push_circular`])
    /// takes along the straight path `p0 + v·τ`, τ ∈ [0, dt], each point at its own time
    /// `t0 + τ`, per m² (0 without collision terms). The term's mean is taken linear over
    /// [t0, t0 + dt] (exact for the loop's velocity law), so the maximum is at the closest point
    /// of approach of the relative motion. This is the look-ahead extension recorded in the crate
    /// docs ("Collision terms"): it sees a crossing that happens between the look-ahead points.
    pub fn collision_peak_along(&self, p0: [f64; 2], v: [f64; 2], t0: f64, dt: f64) -> f64 {
        self.collision_peak_from(p0, v, t0, dt, 0.0)
    }

    /// `floor.max(self.collision_peak_along(p0, v, t0, dt))`, the same bits, cheaper when
    /// `floor` is positive: no term below it needs to be evaluated (what the look-ahead takes
    /// with the map's value ahead as the floor).
    pub fn collision_peak_along_above(
        &self,
        p0: [f64; 2],
        v: [f64; 2],
        t0: f64,
        dt: f64,
        floor: f64,
    ) -> f64 {
        if floor > 0.0 {
            // max(floor, max(0, f…)) = max(floor, f…) for a positive floor (no ±0, NaN ignored).
            self.collision_peak_from(p0, v, t0, dt, floor)
        } else {
            floor.max(self.collision_peak_along(p0, v, t0, dt))
        }
    }

    /// The largest of `best` and every collision term's peak along the path.
    fn collision_peak_from(&self, p0: [f64; 2], v: [f64; 2], t0: f64, dt: f64, best: f64) -> f64 {
        let mut best = best;
        for &i in &self.collision {
            if let Some(f) = peak_along(&self.terms[i], p0, v, t0, dt) {
                best = best.max(f);
            }
        }
        if let Some(fr) = &self.field {
            // The path stays within |v|·dt of p0, each mean within its drift over [t0, t0 + dt]
            // of where the grid has it; beyond the reach the term is 0 (and max(best, 0) = best).
            best = fr.field.peak_along(p0, v, t0, dt, fr.exclude, best);
        }
        best
    }

    /// Add a circular Gaussian term (used for collision-avoidance terms, §8.1.4). Its index is
    /// after the map's threats.
    pub fn push_circular(&mut self, mean: MeanLaw, sigma_m: f64) {
        self.collision.push(self.terms.len());
        self.terms.push(Term::circular(mean, sigma_m));
    }

    /// Remove every term [`Ptem::push_circular`] added, and the collision field: the map as
    /// [`Ptem::new`] built it.
    pub fn clear_circular(&mut self) {
        if let Some(&first) = self.collision.first() {
            self.terms.truncate(first);
        }
        self.collision.clear();
        self.field = None;
    }

    /// Number of terms (map threats first, in Plan order; then the collision terms).
    pub fn len(&self) -> usize {
        self.terms.len()
            + self
                .field
                .as_ref()
                .map_or(0, |r| FieldAt::new(r, 0.0).count())
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether every term is differentiable (no uniform terms): Ch. 7/8 strategies need this.
    pub fn is_differentiable(&self) -> bool {
        self.terms
            .iter()
            .all(|t| matches!(t.kind, ThreatKind::Gaussian { .. }))
    }

    /// The terms resolved at time `t`, exact (no cutoff).
    pub fn snapshot(&self, t: f64) -> Snapshot {
        Snapshot {
            terms: self.terms.iter().filter_map(|k| k.at(t)).collect(),
            eps: 0.0,
            fmax: self.fmax,
            fr: self.fr,
            field: self.field.as_ref().map(|r| FieldAt::new(r, t)),
        }
    }

    /// The terms at time `t`, skipping a Gaussian wherever it is below `eps` (per m²). The result
    /// is within [`Snapshot::cutoff_bound`] = `n_gaussians · eps` below the exact sum.
    pub fn snapshot_with_cutoff(&self, t: f64, eps: f64) -> Snapshot {
        let mut s = self.snapshot(t);
        s.set_cutoff(eps);
        s
    }

    /// f(p, t) per m², Eq. 3.10–3.12.
    pub fn value(&self, p: [f64; 2], t: f64) -> f64 {
        let mut f = 0.0;
        for term in &self.terms {
            if let Some(k) = term.at(t) {
                f += term_value(&k, p);
            }
        }
        if let Some(r) = &self.field {
            FieldAt::new(r, t).each_near(p, |g| f += g.value(p));
        }
        f
    }

    /// [`Ptem::value`] at every point of `ps` at one time `t`, into `out` (resized to
    /// `ps.len()`), the same bits point by point: each term is resolved once for all points and
    /// a Gaussian's `exp` runs over all of them at once through [`crate::simd::exp_slice`]
    /// (`libm::exp` bit for bit), added to each point's sum in the scalar order (term by term,
    /// from +0). `scratch` holds the exponents. The loop's exposure of every vehicle at the end
    /// of a dynamics step (issue 16: the scalar `exp`s were ≈ 11 % of the 1000-vehicle swarm).
    pub fn values_into(&self, ps: &[[f64; 2]], t: f64, out: &mut Vec<f64>, scratch: &mut Vec<f64>) {
        out.clear();
        out.resize(ps.len(), 0.0);
        for term in &self.terms {
            match term.at(t) {
                None => {}
                Some(TermAt::Gaussian(g)) => {
                    scratch.clear();
                    scratch.extend(ps.iter().map(|&p| -g.q(p)));
                    crate::simd::exp_slice(scratch);
                    for (f, e) in out.iter_mut().zip(scratch.iter()) {
                        *f += g.peak * e;
                    }
                }
                Some(k) => {
                    for (f, &p) in out.iter_mut().zip(ps) {
                        *f += term_value(&k, p);
                    }
                }
            }
        }
        if let Some(r) = &self.field {
            let at = FieldAt::new(r, t);
            for (f, &p) in out.iter_mut().zip(ps) {
                at.each_near(p, |g| *f += g.value(p));
            }
        }
    }

    /// ∇f(p, t), Eq. 3.18–3.19 (uniform terms contribute 0).
    pub fn gradient(&self, p: [f64; 2], t: f64) -> [f64; 2] {
        let mut g = [0.0; 2];
        for term in &self.terms {
            if let Some(TermAt::Gaussian(k)) = term.at(t) {
                let (_, gi) = k.value_gradient(p);
                g[0] += gi[0];
                g[1] += gi[1];
            }
        }
        if let Some(r) = &self.field {
            FieldAt::new(r, t).each_near(p, |k| {
                let (_, gi) = k.value_gradient(p);
                g[0] += gi[0];
                g[1] += gi[1];
            });
        }
        g
    }

    /// Hessian [[f_xx, f_xy], [f_xy, f_yy]], Eq. 3.29–3.31 (Z-2 corrected).
    pub fn hessian(&self, p: [f64; 2], t: f64) -> [[f64; 2]; 2] {
        self.snapshot(t).hessian(p)
    }

    /// Minimizing angle ψ_min = atan2(−f_y, −f_x), Eq. 3.21; `None` where ∇f = 0.
    pub fn minimizing_angle(&self, p: [f64; 2], t: f64) -> Option<f64> {
        let g = self.gradient(p, t);
        if g[0] == 0.0 && g[1] == 0.0 {
            None
        } else {
            Some(libm::atan2(-g[1], -g[0]))
        }
    }

    /// Region of a point, Eq. 3.13–3.15.
    pub fn region(&self, p: [f64; 2], t: f64) -> Region {
        self.classify(self.value(p, t))
    }

    /// Region of a density value (per m²): A3 if f ≥ fr; A1 if f ≤ fmax; A2 otherwise. Without
    /// fmax there is no A1.
    pub fn classify(&self, f: f64) -> Region {
        classify(f, self.fmax, self.fr)
    }

    /// Every term's value at (p, t), indexed like `map.threats` (0 for inactive terms).
    pub fn term_values(&self, p: [f64; 2], t: f64) -> Vec<f64> {
        let mut out: Vec<f64> = self
            .terms
            .iter()
            .map(|term| term.at(t).map_or(0.0, |k| term_value(&k, p)))
            .collect();
        if let Some(r) = &self.field {
            out.extend(FieldAt::new(r, t).all().map(|g| g.value(p)));
        }
        out
    }

    /// The term contributing most at (p, t) and its value; `None` if every term is 0 there.
    pub fn dominant_term(&self, p: [f64; 2], t: f64) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (i, v) in self.term_values(p, t).into_iter().enumerate() {
            if v > 0.0 && best.is_none_or(|(_, b)| v > b) {
                best = Some((i, v));
            }
        }
        best
    }

    /// Minima of f(·, t) over the closed disk D(center, radius), §3.6: the full set S_min
    /// (Eq. 3.38) of interior local minima (3.32) and boundary minima (3.37) attaining the
    /// smallest value (within a relative tolerance of 1e-9), sorted by position.
    pub fn disk_minima(&self, center: [f64; 2], radius: f64, t: f64) -> Vec<DiskMinimum> {
        self.snapshot(t).disk_minima(center, radius)
    }

    /// The point of S_min nearest to `near` (the Ch. 8 tie-break).
    pub fn disk_minimum_nearest(
        &self,
        center: [f64; 2],
        radius: f64,
        t: f64,
        near: [f64; 2],
    ) -> DiskMinimum {
        let mins = self.disk_minima(center, radius, t);
        nearest(&mins, near)
    }

    /// Values over a grid: `nx × ny` cell centres of `area`, row-major (row j is
    /// y = y_min + (j + ½)·dy). Rows are computed in parallel; each cell is computed
    /// independently, so the result is bit-identical for any thread count. Axis-aligned
    /// Gaussians are evaluated separably (exp of the x and y parts once per column/row), which
    /// agrees with [`Ptem::value`] to a few ulps; rotated Gaussians run the vector kernel of
    /// [`crate::simd`] (runtime-dispatched AVX-512 / AVX2, `libm::exp` bit for bit), so each of
    /// their cells has the bits of [`GaussAt::value`].
    pub fn grid(&self, area: &plan::Area, nx: usize, ny: usize, t: f64) -> Vec<f64> {
        self.snapshot(t).grid(area, nx, ny)
    }
}

/// The largest value of one collision term along `p0 + v·τ`, τ ∈ [0, dt], each point at its
/// own time `t0 + τ` (see [`Ptem::collision_peak_along`]).
fn peak_along(term: &Term, p0: [f64; 2], v: [f64; 2], t0: f64, dt: f64) -> Option<f64> {
    let at = |t| match term.at(t) {
        Some(TermAt::Gaussian(g)) => Some(g),
        _ => None,
    };
    peak_along_by(at, p0, v, t0, dt)
}

/// [`peak_along`] of the term resolved at time t by `at`.
#[inline]
fn peak_along_by(
    at: impl Fn(f64) -> Option<GaussAt>,
    p0: [f64; 2],
    v: [f64; 2],
    t0: f64,
    dt: f64,
) -> Option<f64> {
    let (Some(a), Some(b)) = (at(t0), at(t0 + dt)) else {
        return None;
    };
    let d0 = [p0[0] - a.mean[0], p0[1] - a.mean[1]];
    let w = if dt > 0.0 {
        [
            v[0] - (b.mean[0] - a.mean[0]) / dt,
            v[1] - (b.mean[1] - a.mean[1]) / dt,
        ]
    } else {
        [0.0, 0.0]
    };
    let ww = w[0] * w[0] + w[1] * w[1];
    let tau = if ww > 0.0 {
        crate::vehicle::clamp_or_nan(-(d0[0] * w[0] + d0[1] * w[1]) / ww, 0.0, dt)
    } else {
        0.0
    };
    let q = [p0[0] + v[0] * tau, p0[1] + v[1] * tau];
    at(t0 + tau).map(|k| k.value(q))
}

#[inline]
fn term_value(k: &TermAt, p: [f64; 2]) -> f64 {
    match k {
        TermAt::Gaussian(g) => g.value(p),
        TermAt::Uniform {
            x_min,
            x_max,
            y_min,
            y_max,
            density,
        } => {
            if p[0] >= *x_min && p[0] <= *x_max && p[1] >= *y_min && p[1] <= *y_max {
                *density
            } else {
                0.0
            }
        }
    }
}

/// Region of a density value: A3 if f ≥ fr; A1 if f ≤ fmax; A2 otherwise (Eq. 3.13–3.15).
pub fn classify(f: f64, fmax: Option<f64>, fr: f64) -> Region {
    if f >= fr {
        Region::A3
    } else if fmax.is_some_and(|m| f <= m) {
        Region::A1
    } else {
        Region::A2
    }
}

fn nearest(mins: &[DiskMinimum], near: [f64; 2]) -> DiskMinimum {
    let d2 = |m: &DiskMinimum| (m.at[0] - near[0]).powi(2) + (m.at[1] - near[1]).powi(2);
    let mut best = mins[0];
    for m in &mins[1..] {
        if d2(m) < d2(&best) {
            best = *m;
        }
    }
    best
}

/// The map resolved at one instant (see the module docs for the cutoff).
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The terms resolved at the snapshot's time, map threats first (without the shared
    /// collision field's terms, which come after them and are resolved where evaluated).
    pub terms: Vec<TermAt>,
    eps: f64,
    pub fmax: Option<f64>,
    pub fr: f64,
    field: Option<FieldAt>,
}

/// The squared radius beyond which Gaussian `g` is below `eps` (−1: everywhere; ∞: `eps` = 0).
fn cutoff_r2(g: &GaussAt, eps: f64) -> f64 {
    // peak·exp(−d²/2σmax²) ≤ eps  ⇔  d² ≥ 2σmax² ln(peak/eps); beyond it the term,
    // whose Mahalanobis distance is at least d/σmax, is below eps.
    if eps > 0.0 && g.peak > eps {
        2.0 * g.sigma_max() * g.sigma_max() * (g.peak / eps).ln()
    } else if eps > 0.0 {
        -1.0 // the whole term is below eps: skip everywhere
    } else {
        f64::INFINITY
    }
}

impl Snapshot {
    fn set_cutoff(&mut self, eps: f64) {
        self.eps = eps;
        for term in &mut self.terms {
            if let TermAt::Gaussian(g) = term {
                g.cutoff_r2 = cutoff_r2(g, eps);
            }
        }
        if let Some(f) = &mut self.field
            && !f.field.is_empty()
        {
            f.cutoff_r2 = cutoff_r2(&f.field.gauss_at(0, f.t), eps);
        }
    }

    /// The same snapshot with the collision field's terms written out after the others (what
    /// the pushed terms give): for the evaluations that visit every term anyway.
    fn materialized(&self) -> std::borrow::Cow<'_, Snapshot> {
        match &self.field {
            None => std::borrow::Cow::Borrowed(self),
            Some(f) => {
                let mut terms = self.terms.clone();
                terms.extend(f.all().map(TermAt::Gaussian));
                std::borrow::Cow::Owned(Snapshot {
                    terms,
                    eps: self.eps,
                    fmax: self.fmax,
                    fr: self.fr,
                    field: None,
                })
            }
        }
    }

    /// Largest amount by which this snapshot's values can fall below the exact sum.
    pub fn cutoff_bound(&self) -> f64 {
        self.eps
            * (self
                .terms
                .iter()
                .filter(|t| matches!(t, TermAt::Gaussian(_)))
                .count()
                + self.field.as_ref().map_or(0, FieldAt::count)) as f64
    }

    /// f(p) per m².
    #[inline]
    pub fn value(&self, p: [f64; 2]) -> f64 {
        let mut f = 0.0;
        for k in &self.terms {
            match k {
                TermAt::Gaussian(g) => {
                    if !g.skipped(p) {
                        f += g.value(p);
                    }
                }
                u => f += term_value(u, p),
            }
        }
        if let Some(fa) = &self.field {
            fa.each_near(p, |g| {
                if !g.skipped(p) {
                    f += g.value(p);
                }
            });
        }
        f
    }

    /// f and ∇f.
    pub fn value_gradient(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        let mut f = 0.0;
        let mut grad = [0.0; 2];
        for k in &self.terms {
            match k {
                TermAt::Gaussian(g) => {
                    if !g.skipped(p) {
                        let (v, gi) = g.value_gradient(p);
                        f += v;
                        grad[0] += gi[0];
                        grad[1] += gi[1];
                    }
                }
                u => f += term_value(u, p),
            }
        }
        if let Some(fa) = &self.field {
            fa.each_near(p, |g| {
                if !g.skipped(p) {
                    let (v, gi) = g.value_gradient(p);
                    f += v;
                    grad[0] += gi[0];
                    grad[1] += gi[1];
                }
            });
        }
        (f, grad)
    }

    /// Hessian of the Gaussian part.
    pub fn hessian(&self, p: [f64; 2]) -> [[f64; 2]; 2] {
        let mut h = [[0.0; 2]; 2];
        let mut add = |g: &GaussAt| {
            if !g.skipped(p) {
                let hi = g.hessian(p);
                h[0][0] += hi[0][0];
                h[0][1] += hi[0][1];
                h[1][0] += hi[1][0];
                h[1][1] += hi[1][1];
            }
        };
        for k in &self.terms {
            if let TermAt::Gaussian(g) = k {
                add(g);
            }
        }
        if let Some(fa) = &self.field {
            fa.each_near(p, add);
        }
        h
    }

    pub fn region(&self, p: [f64; 2]) -> Region {
        classify(self.value(p), self.fmax, self.fr)
    }

    /// §3.6, see [`Ptem::disk_minima`].
    ///
    /// Boundary minima (S_BM, 3.37): f_θ = ∇f·(−r_d sin θ, r_d cos θ) sampled at 360 angles,
    /// sign changes from − to + bracketed and refined by bisection. Interior minima (S_LM,
    /// 3.32): damped Newton descent (gradient steps where the Hessian is not positive definite)
    /// from a 9 × 9 grid of seeds and from every term mean inside the disk, kept when they stay
    /// inside, the gradient vanishes and the Hessian is positive definite. Where f is flat to
    /// machine precision the best descended seed stands in (the minimum value is then exact to
    /// rounding anyway).
    pub fn disk_minima(&self, center: [f64; 2], radius: f64) -> Vec<DiskMinimum> {
        let mut cands: Vec<DiskMinimum> = Vec::new();
        let on_circle = |th: f64| [center[0] + radius * th.cos(), center[1] + radius * th.sin()];
        let f_theta = |th: f64| {
            let (_, g) = self.value_gradient(on_circle(th));
            -radius * th.sin() * g[0] + radius * th.cos() * g[1]
        };
        const NB: usize = 360;
        let ths: Vec<f64> = (0..NB).map(|i| 2.0 * PI * i as f64 / NB as f64).collect();
        let fts: Vec<f64> = ths.iter().map(|&th| f_theta(th)).collect();
        let mut any_boundary = false;
        for i in 0..NB {
            let (a, b) = (ths[i], if i + 1 == NB { 2.0 * PI } else { ths[i + 1] });
            let (fa, fb) = (fts[i], fts[(i + 1) % NB]);
            if fa < 0.0 && fb >= 0.0 {
                let (mut lo, mut hi) = (a, b);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if f_theta(mid) < 0.0 {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                let p = on_circle(0.5 * (lo + hi));
                cands.push(DiskMinimum {
                    at: p,
                    value: self.value(p),
                    kind: MinimumKind::Boundary,
                });
                any_boundary = true;
            }
        }
        if !any_boundary {
            // f_θ never changes sign: constant on the circle to sampling precision; take the best sample.
            let (mut bi, mut bv) = (0, f64::INFINITY);
            for (i, &th) in ths.iter().enumerate() {
                let v = self.value(on_circle(th));
                if v < bv {
                    bv = v;
                    bi = i;
                }
            }
            let p = on_circle(ths[bi]);
            cands.push(DiskMinimum {
                at: p,
                value: bv,
                kind: MinimumKind::Boundary,
            });
        }
        // Interior.
        let mut seeds: Vec<[f64; 2]> = Vec::new();
        const NS: usize = 9;
        for i in 0..NS {
            for j in 0..NS {
                let x = center[0] + radius * (2.0 * (i as f64 + 0.5) / NS as f64 - 1.0);
                let y = center[1] + radius * (2.0 * (j as f64 + 0.5) / NS as f64 - 1.0);
                if (x - center[0]).powi(2) + (y - center[1]).powi(2) < radius * radius {
                    seeds.push([x, y]);
                }
            }
        }
        let inside = |g: &GaussAt| {
            (g.mean[0] - center[0]).powi(2) + (g.mean[1] - center[1]).powi(2) < radius * radius
        };
        for k in &self.terms {
            if let TermAt::Gaussian(g) = k
                && inside(g)
            {
                seeds.push(g.mean);
            }
        }
        if let Some(fa) = &self.field {
            // Means inside the disk: within `radius` of its centre where the snapshot has them.
            let fd = &fa.field;
            fd.with_candidates(center, radius + fd.drift(fa.t), fa.exclude, |js| {
                for &j in js {
                    let g = fa.gauss(j);
                    if inside(&g) {
                        seeds.push(g.mean);
                    }
                }
            });
        }
        let mut best_seed: Option<DiskMinimum> = None;
        for s in seeds {
            if let Some((p, v, converged)) = self.descend(s, center, radius) {
                if converged {
                    let h = self.hessian(p);
                    let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
                    if det > 0.0 && h[0][0] > 0.0 {
                        cands.push(DiskMinimum {
                            at: p,
                            value: v,
                            kind: MinimumKind::Interior,
                        });
                        continue;
                    }
                }
                if best_seed.is_none_or(|b| v < b.value) {
                    best_seed = Some(DiskMinimum {
                        at: p,
                        value: v,
                        kind: MinimumKind::Interior,
                    });
                }
            }
        }
        let fmin = cands.iter().map(|c| c.value).fold(f64::INFINITY, f64::min);
        if let Some(b) = best_seed
            && b.value < fmin
        {
            // Flat or degenerate region: the descended point is better than any certified candidate.
            cands.push(b);
        }
        let fmin = cands.iter().map(|c| c.value).fold(f64::INFINITY, f64::min);
        let tol = 1e-9 * fmin.abs() + 1e-300;
        let mut out: Vec<DiskMinimum> = Vec::new();
        for c in cands.into_iter().filter(|c| c.value <= fmin + tol) {
            let dup = out
                .iter()
                .any(|o| (o.at[0] - c.at[0]).hypot(o.at[1] - c.at[1]) < 1e-6 * radius.max(1.0));
            if !dup {
                out.push(c);
            }
        }
        out.sort_by(|a, b| {
            a.at[0]
                .total_cmp(&b.at[0])
                .then(a.at[1].total_cmp(&b.at[1]))
        });
        out
    }

    /// Damped Newton / gradient descent inside the disk. Returns the final point, its value and
    /// whether it converged to a stationary point strictly inside.
    fn descend(
        &self,
        mut p: [f64; 2],
        center: [f64; 2],
        radius: f64,
    ) -> Option<([f64; 2], f64, bool)> {
        let (mut f, mut g) = self.value_gradient(p);
        let mut step = 0.1 * radius;
        for _ in 0..200 {
            let gn = g[0].hypot(g[1]);
            if gn == 0.0 {
                break;
            }
            let h = self.hessian(p);
            let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
            // Newton direction where H is positive definite, steepest descent otherwise.
            let mut d = if det > 0.0 && h[0][0] > 0.0 {
                [
                    -(h[1][1] * g[0] - h[0][1] * g[1]) / det,
                    -(-h[1][0] * g[0] + h[0][0] * g[1]) / det,
                ]
            } else {
                [-g[0] / gn * step, -g[1] / gn * step]
            };
            let dn = d[0].hypot(d[1]);
            if dn > radius {
                d = [d[0] / dn * radius, d[1] / dn * radius];
            }
            // Backtracking line search.
            let mut accepted = false;
            let mut scale = 1.0;
            for _ in 0..40 {
                let q = [p[0] + scale * d[0], p[1] + scale * d[1]];
                if (q[0] - center[0]).powi(2) + (q[1] - center[1]).powi(2) <= radius * radius {
                    let (fq, gq) = self.value_gradient(q);
                    if fq < f {
                        let moved = scale * dn;
                        p = q;
                        f = fq;
                        g = gq;
                        accepted = true;
                        step = (2.0 * moved).min(0.5 * radius);
                        break;
                    }
                }
                scale *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        let inside = (p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)
            < radius * radius * (1.0 - 1e-9);
        let h = self.hessian(p);
        let hn = h[0][0].abs() + h[1][1].abs() + h[0][1].abs();
        // Stationary: the Newton step left is tiny compared with the disk.
        let gn = g[0].hypot(g[1]);
        let converged = inside && hn > 0.0 && gn / hn < 1e-6 * radius;
        Some((p, f, converged))
    }

    /// Grid evaluation, see [`Ptem::grid`].
    pub fn grid(&self, area: &plan::Area, nx: usize, ny: usize) -> Vec<f64> {
        if self.field.is_some() {
            return self.materialized().grid(area, nx, ny);
        }
        let dx = (area.x_max_m - area.x_min_m) / nx as f64;
        let dy = (area.y_max_m - area.y_min_m) / ny as f64;
        let xs: Vec<f64> = (0..nx)
            .map(|i| area.x_min_m + (i as f64 + 0.5) * dx)
            .collect();
        // Per axis-aligned Gaussian, exp of the x part per column (computed once).
        let sep: Vec<(usize, Vec<f64>)> = self
            .terms
            .iter()
            .enumerate()
            .filter_map(|(k, term)| match term {
                TermAt::Gaussian(g) if g.sin == 0.0 && g.cos == 1.0 => {
                    let a = 0.5 / (g.sigma[0] * g.sigma[0]);
                    Some((
                        k,
                        xs.iter()
                            .map(|&x| libm::exp(-a * (x - g.mean[0]).powi(2)))
                            .collect(),
                    ))
                }
                _ => None,
            })
            .collect();
        let mut out = vec![0.0; nx * ny];
        out.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            let y = area.y_min_m + (j as f64 + 0.5) * dy;
            let mut s = 0;
            for (k, term) in self.terms.iter().enumerate() {
                if s < sep.len() && sep[s].0 == k {
                    let TermAt::Gaussian(g) = term else {
                        unreachable!()
                    };
                    let ey = g.peak
                        * libm::exp(-0.5 * (y - g.mean[1]).powi(2) / (g.sigma[1] * g.sigma[1]));
                    if ey != 0.0 {
                        crate::simd::add_scaled_row(row, &sep[s].1, ey);
                    }
                    s += 1;
                } else if let TermAt::Gaussian(g) = term {
                    // Rotated: the vector kernel, bit for bit `GaussAt::value` per cell, over
                    // the cells where the term is not exactly 0 (the others gain +0: skipped).
                    let gr = crate::simd::GaussRow {
                        mean: g.mean,
                        sigma: g.sigma,
                        cos: g.cos,
                        sin: g.sin,
                        peak: g.peak,
                    };
                    let (lo, hi) = crate::simd::rotated_row_span(&xs, y, &gr);
                    crate::simd::add_rotated_gaussian_row(&mut row[lo..hi], &xs[lo..hi], y, gr);
                } else {
                    for (cell, &x) in row.iter_mut().zip(&xs) {
                        *cell += term_value(term, [x, y]);
                    }
                }
            }
        });
        out
    }
}

/// The §8.1.3 local subset: only terms whose k·σ circle (radius k·max(σx, σy), centred at µ)
/// contains the point, found through a uniform-grid spatial index over the circles. Built per
/// instant.
///
/// **Error bound.** An excluded Gaussian has Mahalanobis distance ≥ k at the point, so it
/// contributes at most `peak_i · exp(−k²/2)`; the subset value is below the full sum by at most
/// [`LocalSubset::error_bound`] = `exp(−k²/2) · Σ_i peak_i` (uniform terms are always exact).
/// For k = 3 that is 1.1% of the summed peaks.
///
/// **Collision terms are always evaluated** ([resolution] of §8.1.3 against §8.1.4): the
/// subset rests on "the circles of effectiveness are much larger than even the maximum size
/// proximity disks" (§8.2.2), true of the threats but not of a §8.1.4 term, whose σ is set so
/// that f = fr at r_ca — outside its own 3σ circle whenever 3σ < r_ca (fr = 0.025 /km²,
/// r_ca = 250 m: σ = 76.5 m, 3σ = 230 m). Filtering it would drop the restricted circle the term
/// exists to draw (measured on ch8-coop before this rule: 9 m separation at 881 s), so the
/// terms added by [`Ptem::push_circular`] are in the `always` list, exact, outside the bound,
/// and so are those of a shared [`CollisionField`] (evaluated after the listed terms, where they
/// are not exactly 0).
#[derive(Debug, Clone)]
pub struct LocalSubset {
    snapshot: Snapshot,
    k: f64,
    origin: [f64; 2],
    cell: f64,
    dims: [usize; 2],
    /// Per cell, the indices of the Gaussian terms whose circle meets the cell.
    bins: Vec<Vec<u32>>,
    /// Terms always evaluated (uniform terms, and circles outside the indexed extent).
    always: Vec<u32>,
    bound: f64,
}

impl LocalSubset {
    /// Index `ptem` at time `t` with circles of k·σmax.
    pub fn new(ptem: &Ptem, t: f64, k: f64) -> LocalSubset {
        let snapshot = ptem.snapshot(t);
        // Snapshot indices of the §8.1.4 collision terms (the snapshot keeps the active terms in
        // order; collision terms are always active).
        let mut exempt = Vec::new();
        let mut k_snap = 0usize;
        for (i, term) in ptem.terms.iter().enumerate() {
            if term.at(t).is_some() {
                if ptem.collision.contains(&i) {
                    exempt.push(k_snap);
                }
                k_snap += 1;
            }
        }
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut rmax: f64 = 0.0;
        let mut bound = 0.0;
        for (i, term) in snapshot.terms.iter().enumerate() {
            if exempt.contains(&i) {
                continue;
            }
            if let TermAt::Gaussian(g) = term {
                let r = k * g.sigma_max();
                rmax = rmax.max(r);
                for a in 0..2 {
                    lo[a] = lo[a].min(g.mean[a] - r);
                    hi[a] = hi[a].max(g.mean[a] + r);
                }
                bound += g.peak;
            }
        }
        bound *= libm::exp(-0.5 * k * k);
        let cell = if rmax > 0.0 { rmax } else { 1.0 };
        let dims = if lo[0].is_finite() {
            [
                (((hi[0] - lo[0]) / cell).ceil() as usize).clamp(1, 4096),
                (((hi[1] - lo[1]) / cell).ceil() as usize).clamp(1, 4096),
            ]
        } else {
            [1, 1]
        };
        let origin = if lo[0].is_finite() { lo } else { [0.0, 0.0] };
        let mut bins = vec![Vec::new(); dims[0] * dims[1]];
        let mut always = Vec::new();
        for (i, term) in snapshot.terms.iter().enumerate() {
            match term {
                _ if exempt.contains(&i) => always.push(i as u32),
                TermAt::Gaussian(g) => {
                    let r = k * g.sigma_max();
                    let c0 = ((g.mean[0] - r - origin[0]) / cell).floor().max(0.0) as usize;
                    let c1 =
                        (((g.mean[0] + r - origin[0]) / cell).floor() as usize).min(dims[0] - 1);
                    let r0 = ((g.mean[1] - r - origin[1]) / cell).floor().max(0.0) as usize;
                    let r1 =
                        (((g.mean[1] + r - origin[1]) / cell).floor() as usize).min(dims[1] - 1);
                    for row in r0..=r1 {
                        for col in c0..=c1 {
                            bins[row * dims[0] + col].push(i as u32);
                        }
                    }
                }
                TermAt::Uniform { .. } => always.push(i as u32),
            }
        }
        LocalSubset {
            snapshot,
            k,
            origin,
            cell,
            dims,
            bins,
            always,
            bound,
        }
    }

    /// Largest amount by which [`LocalSubset::value`] falls below the full sum.
    pub fn error_bound(&self) -> f64 {
        self.bound
    }

    /// Indices (into the snapshot's active terms) of the terms whose k·σ circle contains p.
    /// The terms of a shared collision field ([`Ptem::set_collision_field`]) are not listed:
    /// they are always evaluated, after these ([`LocalSubset::snapshot_at`], [`LocalSubset::value`]).
    pub fn terms_at(&self, p: [f64; 2]) -> Vec<usize> {
        let mut out: Vec<usize> = self.always.iter().map(|&i| i as usize).collect();
        let cx = ((p[0] - self.origin[0]) / self.cell).floor();
        let cy = ((p[1] - self.origin[1]) / self.cell).floor();
        if cx >= 0.0 && cy >= 0.0 && (cx as usize) < self.dims[0] && (cy as usize) < self.dims[1] {
            for &i in &self.bins[cy as usize * self.dims[0] + cx as usize] {
                if let TermAt::Gaussian(g) = &self.snapshot.terms[i as usize] {
                    let r = self.k * g.sigma_max();
                    if (p[0] - g.mean[0]).powi(2) + (p[1] - g.mean[1]).powi(2) <= r * r {
                        out.push(i as usize);
                    }
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// The snapshot of only the terms whose k·σ circle contains `p` (exact, no cutoff): what
    /// the Ch. 8 cost evaluates a member's disk on (§8.1.3, the subset chosen at the UAV).
    pub fn snapshot_at(&self, p: [f64; 2]) -> Snapshot {
        let terms = self
            .terms_at(p)
            .into_iter()
            .map(|i| self.snapshot.terms[i])
            .collect();
        Snapshot {
            terms,
            eps: 0.0,
            fmax: self.snapshot.fmax,
            fr: self.snapshot.fr,
            field: self.snapshot.field.clone(),
        }
    }

    /// The subset sum at p.
    pub fn value(&self, p: [f64; 2]) -> f64 {
        let mut f: f64 = self
            .terms_at(p)
            .into_iter()
            .map(|i| term_value(&self.snapshot.terms[i], p))
            .sum();
        if let Some(fa) = &self.snapshot.field
            && fa.count() > 0
        {
            // `sum` starts at −0.0; the scan's first collision term (≥ +0) makes an empty or
            // all-zero sum +0.0, so this does too (and changes no other value).
            f += 0.0;
            fa.each_near(p, |g| f += g.value(p));
        }
        f
    }
}
