//! Certified upper and lower bounds of the PTEM over a space-time box, and branch-and-bound
//! maximisation and minimisation of the PTEM along a linear segment of a flight — how the checker
//! sees what happens *between* samples.
//!
//! The bound of one Gaussian term (Eq. 3.10/3.12) over a box `X × Y × [t0, t1]`: the mean moves
//! inside its own box `M` over `[t0, t1]` (endpoints and any keyframes inside), the standard
//! deviations inside `[σ_lo, σ_hi]` per axis. The displacement `p − μ` lies in the interval box
//! `X×Y − M`; rotated into the term's axes by interval arithmetic it gives intervals `U`, `V`.
//! Then `f ≤ 1/(2π σx_lo σy_lo) · exp(−½ (min|U|²/σx_hi² + min|V|²/σy_hi²))`, each factor
//! maximised on its own — valid, and tight as the box shrinks to a point. A uniform term (Eq.
//! 3.11) bounds by `1/area` when the boxes meet. A term inactive over the whole interval is 0.
//!
//! The map's collision-avoidance terms are not part of `ptem(u)` (a vehicle's own copy, see
//! `plan::Signal::Ptem`) and are not bounded here.
//!
//! Point values come from the engine's `sortie_engine::world::ptem::Ptem` (the checker never
//! re-implements point evaluation of the map); only the box bound is the checker's own. On a
//! degenerate box the bound equals the density, which the unit tests check against `Ptem`.

use sortie_engine::plan::{MeanLaw, SigmaLaw, Threat, ThreatKind, ThreatMap, Window};
use sortie_engine::world::ptem::Ptem;
use std::collections::BinaryHeap;

/// A closed interval.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Iv {
    lo: f64,
    hi: f64,
}

impl Iv {
    fn new(a: f64, b: f64) -> Self {
        Iv {
            lo: a.min(b),
            hi: a.max(b),
        }
    }
    fn include(self, v: f64) -> Self {
        Iv {
            lo: self.lo.min(v),
            hi: self.hi.max(v),
        }
    }
    fn sub(self, o: Iv) -> Iv {
        Iv {
            lo: self.lo - o.hi,
            hi: self.hi - o.lo,
        }
    }
    fn scale(self, k: f64) -> Iv {
        Iv::new(self.lo * k, self.hi * k)
    }
    fn add(self, o: Iv) -> Iv {
        Iv {
            lo: self.lo + o.lo,
            hi: self.hi + o.hi,
        }
    }
    /// Largest |v| for v in the interval.
    fn max_abs(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }
    /// Smallest |v| for v in the interval.
    fn min_abs(self) -> f64 {
        if self.lo <= 0.0 && self.hi >= 0.0 {
            0.0
        } else {
            self.lo.abs().min(self.hi.abs())
        }
    }
}

/// The threat terms of a map, ready for bounding.
#[derive(Debug, Clone)]
pub struct ThreatBounds<'a> {
    threats: &'a [Threat],
    /// Each term's `rotation_rad.sin_cos()` (0 for a uniform term), computed once (issue 16:
    /// it was computed for every term of every leaf).
    rot: Vec<(f64, f64)>,
    ptem: Ptem,
}

/// The result of maximising the PTEM along one segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentMax {
    /// Time of the largest value found.
    pub t_s: f64,
    /// The largest point value found (per m²).
    pub value: f64,
    /// Certified upper bound of the PTEM over the whole segment (per m²): `value + tol` when the
    /// search converged, the largest open interval's bound when its budget ran out.
    pub upper: f64,
}

/// The result of minimising the PTEM along one segment (the mirror of [`SegmentMax`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentMin {
    /// Time of the smallest value found.
    pub t_s: f64,
    /// The smallest point value found (per m²).
    pub value: f64,
    /// Certified lower bound of the PTEM over the whole segment (per m², ≥ 0): `value − tol`
    /// when the search converged, the lowest open interval's bound when its budget ran out.
    pub lower: f64,
}

#[derive(Debug, PartialEq)]
struct Node {
    ub: f64,
    t0: f64,
    t1: f64,
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        // Highest bound first; earliest interval on ties (deterministic).
        self.ub
            .total_cmp(&o.ub)
            .then_with(|| o.t0.total_cmp(&self.t0))
    }
}

/// Position at time `s` on the segment from `(t0, p0)` to `(t1, p1)`, flown linearly.
fn position_on(p0: [f64; 2], p1: [f64; 2], t0: f64, t1: f64, s: f64) -> [f64; 2] {
    let w = if t1 > t0 { (s - t0) / (t1 - t0) } else { 0.0 };
    [p0[0] + w * (p1[0] - p0[0]), p0[1] + w * (p1[1] - p0[1])]
}

/// The x and y intervals swept by the segment over the sub-interval `[s0, s1]`.
fn segment_box(p0: [f64; 2], p1: [f64; 2], t0: f64, t1: f64, s0: f64, s1: f64) -> (Iv, Iv) {
    let (a, b) = (
        position_on(p0, p1, t0, t1, s0),
        position_on(p0, p1, t0, t1, s1),
    );
    (Iv::new(a[0], b[0]), Iv::new(a[1], b[1]))
}

fn window_meets(active: &Option<Window>, t0: f64, t1: f64) -> bool {
    active
        .as_ref()
        .is_none_or(|w| w.start_s <= t1 && w.end_s >= t0)
}

fn keyframes_box(keys: &[sortie_engine::plan::Keyframe], t0: f64, t1: f64, axis: usize) -> Iv {
    let at = |t| sortie_engine::plan::interpolate_keyframes(keys, t)[axis];
    let mut iv = Iv::new(at(t0), at(t1));
    for k in keys.iter().filter(|k| k.t_s > t0 && k.t_s < t1) {
        iv = iv.include(k.value[axis]);
    }
    iv
}

fn mean_box(m: &MeanLaw, t0: f64, t1: f64) -> [Iv; 2] {
    match m {
        MeanLaw::Fixed { at_m } => [Iv::new(at_m[0], at_m[0]), Iv::new(at_m[1], at_m[1])],
        MeanLaw::Velocity { .. } => {
            let (a, b) = (m.at(t0), m.at(t1));
            [Iv::new(a[0], b[0]), Iv::new(a[1], b[1])]
        }
        MeanLaw::Keyframes { keys } => [
            keyframes_box(keys, t0, t1, 0),
            keyframes_box(keys, t0, t1, 1),
        ],
    }
}

fn sigma_box(s: &SigmaLaw, t0: f64, t1: f64) -> [Iv; 2] {
    match s {
        SigmaLaw::Fixed { sigma_m } => [
            Iv::new(sigma_m[0], sigma_m[0]),
            Iv::new(sigma_m[1], sigma_m[1]),
        ],
        SigmaLaw::Keyframes { keys } => [
            keyframes_box(keys, t0, t1, 0),
            keyframes_box(keys, t0, t1, 1),
        ],
    }
}

/// Upper bound of one term over the box (`x`, `y` position intervals, `[t0, t1]`).
fn term_bound(th: &Threat, sc: (f64, f64), x: Iv, y: Iv, t0: f64, t1: f64) -> f64 {
    term_box(th, sc, x, y, t0, t1, true)
}

/// Lower bound of one term over the box: the mirror of [`term_bound`]. A term counts only when
/// active over the whole interval; a Gaussian takes each factor at its least,
/// `1/(2π σx_hi σy_hi) · exp(−½ (max|U|²/σx_lo² + max|V|²/σy_lo²))`; a uniform term gives
/// `1/area` only when the position box lies inside its (closed) rectangle.
fn term_lower(th: &Threat, sc: (f64, f64), x: Iv, y: Iv, t0: f64, t1: f64) -> f64 {
    term_box(th, sc, x, y, t0, t1, false)
}

/// [`term_bound`] (`upper`) or [`term_lower`]: one walk over the term's laws, each factor taken
/// at its most or its least. `sc`: the term's `rotation_rad.sin_cos()` (computed once per map).
fn term_box(th: &Threat, sc: (f64, f64), x: Iv, y: Iv, t0: f64, t1: f64, upper: bool) -> f64 {
    let active = match &th.active {
        None => true,
        Some(_) if upper => window_meets(&th.active, t0, t1),
        Some(w) => w.start_s <= t0 && t1 <= w.end_s,
    };
    if !active {
        return 0.0;
    }
    match &th.kind {
        ThreatKind::Uniform {
            x_min_m,
            x_max_m,
            y_min_m,
            y_max_m,
        } => {
            let area = (x_max_m - x_min_m) * (y_max_m - y_min_m);
            let counts = if upper {
                // The boxes meet.
                x.hi >= *x_min_m && x.lo <= *x_max_m && y.hi >= *y_min_m && y.lo <= *y_max_m
            } else {
                // The position box lies inside.
                x.lo >= *x_min_m && x.hi <= *x_max_m && y.lo >= *y_min_m && y.hi <= *y_max_m
            };
            if counts && area > 0.0 {
                1.0 / area
            } else {
                0.0
            }
        }
        ThreatKind::Gaussian {
            mean,
            sigma,
            rotation_rad,
        } => {
            let [mx, my] = mean_box(mean, t0, t1);
            let [sx, sy] = sigma_box(sigma, t0, t1);
            if !(sx.lo > 0.0 && sy.lo > 0.0) {
                return if upper { f64::INFINITY } else { 0.0 };
            }
            if !(upper || sx.hi.is_finite() && sy.hi.is_finite()) {
                return 0.0;
            }
            let (dx, dy) = (x.sub(mx), y.sub(my));
            let (s, c) = sc;
            let (u, v) = if *rotation_rad == 0.0 {
                (dx, dy)
            } else {
                (dx.scale(c).add(dy.scale(s)), dx.scale(-s).add(dy.scale(c)))
            };
            let tau = 2.0 * std::f64::consts::PI;
            if upper {
                let (u2, v2) = (u.min_abs() / sx.hi, v.min_abs() / sy.hi);
                (-(u2 * u2 + v2 * v2) / 2.0).exp() / (tau * sx.lo * sy.lo)
            } else {
                let (u2, v2) = (u.max_abs() / sx.lo, v.max_abs() / sy.lo);
                // Rounding (libm's sincos in the engine, the interval sums here) can put the
                // point value a few ulps below this: shave a relative 1e-12 so the bound stays
                // below it.
                (-(u2 * u2 + v2 * v2) / 2.0).exp() / (tau * sx.hi * sy.hi) * (1.0 - 1e-12)
            }
        }
    }
}

/// Exact bounds of one Gaussian term along the segment from `(t0, p0)` to `(t1, p1)` over the
/// sub-interval `[a, b]`, when the term is smooth there: a fixed or constant-velocity mean, fixed
/// standard deviations, active over the whole of `[a, b]`. The whitened displacement
/// `z(s) = Rᵀ(p(s) − μ(s)) ⊘ σ` is then affine in `s`, `q = |z|²` a convex quadratic, and the
/// term `A·exp(−q/2)` has its maximum where `q` is least (closed form), its minimum at an end,
/// and `|f''| = A e^{−q/2} |(z·ż)² − |ż|²| ≤ A e^{−q_min/2} max((z·ż)²_max, |ż|²)`.
/// Returns `(lower, upper, second-derivative bound)`, or `None` when the term is not smooth
/// on `[a, b]` (keyframed laws, an activity window starting or ending inside).
#[allow(clippy::too_many_arguments)]
fn term_leaf(
    th: &Threat,
    sc: (f64, f64),
    p0: [f64; 2],
    p1: [f64; 2],
    t0: f64,
    t1: f64,
    a: f64,
    b: f64,
) -> Option<(f64, f64, f64)> {
    if !window_meets(&th.active, a, b) {
        return Some((0.0, 0.0, 0.0));
    }
    if let Some(w) = &th.active
        && !(w.start_s <= a && b <= w.end_s)
    {
        return None;
    }
    let ThreatKind::Gaussian {
        mean,
        sigma: SigmaLaw::Fixed { sigma_m },
        ..
    } = &th.kind
    else {
        return None;
    };
    let (m0, vel) = match mean {
        MeanLaw::Fixed { at_m } => (*at_m, [0.0, 0.0]),
        MeanLaw::Velocity { at_m, velocity_mps } => (*at_m, *velocity_mps),
        MeanLaw::Keyframes { .. } => return None,
    };
    let (sx, sy) = (sigma_m[0], sigma_m[1]);
    if !(sx > 0.0 && sy > 0.0 && sx.is_finite() && sy.is_finite()) {
        return None;
    }
    let pa = position_on(p0, p1, t0, t1, a);
    let v = if t1 > t0 {
        [(p1[0] - p0[0]) / (t1 - t0), (p1[1] - p0[1]) / (t1 - t0)]
    } else {
        [0.0, 0.0]
    };
    let d = [pa[0] - (m0[0] + vel[0] * a), pa[1] - (m0[1] + vel[1] * a)];
    let dd = [v[0] - vel[0], v[1] - vel[1]];
    let (sn, cs) = sc;
    let rot = |x: [f64; 2]| [(cs * x[0] + sn * x[1]) / sx, (-sn * x[0] + cs * x[1]) / sy];
    let (z, dz) = (rot(d), rot(dd));
    let h = (b - a).max(0.0);
    let zz = z[0] * z[0] + z[1] * z[1];
    let zd = z[0] * dz[0] + z[1] * dz[1];
    let dd2 = dz[0] * dz[0] + dz[1] * dz[1];
    let q = |s: f64| zz + 2.0 * s * zd + s * s * dd2;
    let s_min = if dd2 > 0.0 {
        (-zd / dd2).clamp(0.0, h)
    } else {
        0.0
    };
    let qmin = q(s_min).max(0.0);
    let qmax = q(0.0).max(q(h));
    let peak = 1.0 / (2.0 * std::f64::consts::PI * sx * sy);
    let upper = peak * (-qmin / 2.0).exp() * (1.0 + 1e-12);
    let lower = peak * (-qmax / 2.0).exp() * (1.0 - 1e-12);
    let zd_max = zd.abs().max((zd + h * dd2).abs());
    let m2 = upper * (zd_max * zd_max).max(dd2) * (1.0 + 1e-9);
    Some((lower, upper, m2))
}

/// Certified bounds of the PTEM over a sub-interval of a segment: `(lower, upper, m2)`, `m2` a
/// bound of `|f''|` there (`∞` when some term is not smooth on it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeafBound {
    pub lower: f64,
    pub upper: f64,
    pub m2: f64,
    /// Point values at the ends of the sub-interval.
    pub fa: f64,
    pub fb: f64,
}

impl<'a> ThreatBounds<'a> {
    pub fn new(map: &'a ThreatMap) -> Self {
        let rot = map
            .threats
            .iter()
            .map(|th| match &th.kind {
                ThreatKind::Gaussian { rotation_rad, .. } => rotation_rad.sin_cos(),
                ThreatKind::Uniform { .. } => (0.0, 1.0),
            })
            .collect();
        ThreatBounds {
            threats: &map.threats,
            rot,
            ptem: Ptem::new(map),
        }
    }

    /// PTEM density at a point and time, per m² (without collision terms): `Ptem::value`.
    pub fn value(&self, p: [f64; 2], t: f64) -> f64 {
        self.ptem.value(p, t)
    }

    /// The checker's own bound on a degenerate box (for testing it against [`Self::value`]).
    pub fn point_bound(&self, p: [f64; 2], t: f64) -> f64 {
        self.point_box(p, t, true)
    }

    /// The sum of [`term_box`] over the map on a degenerate box.
    fn point_box(&self, p: [f64; 2], t: f64, upper: bool) -> f64 {
        let (x, y) = (Iv::new(p[0], p[0]), Iv::new(p[1], p[1]));
        self.threats
            .iter()
            .zip(&self.rot)
            .map(|(th, &sc)| term_box(th, sc, x, y, t, t, upper))
            .sum()
    }

    /// The term contributing most at a point and time, with its value (`Ptem::dominant_term`).
    pub fn dominant_term(&self, p: [f64; 2], t: f64) -> Option<(&'a str, f64)> {
        self.ptem
            .dominant_term(p, t)
            .and_then(|(i, v)| self.threats.get(i).map(|th| (th.name.as_str(), v)))
    }

    /// The map's region of a density value (engine's classification, Eq. 3.13–3.15).
    pub fn classify(&self, f: f64) -> sortie_engine::trajectory::Region {
        self.ptem.classify(f)
    }

    /// Certified upper bound of the PTEM over the segment from `(t0, p0)` to `(t1, p1)`, flown
    /// linearly, restricted to the sub-interval `[s0, s1] ⊆ [t0, t1]`.
    pub fn segment_bound(
        &self,
        p0: [f64; 2],
        p1: [f64; 2],
        t0: f64,
        t1: f64,
        s0: f64,
        s1: f64,
    ) -> f64 {
        self.leaf(p0, p1, t0, t1, s0, s1).upper
    }

    /// Bounds of the PTEM over `[s0, s1]` of the segment: per term the exact bounds of
    /// `term_leaf` where the term is smooth there, else the box bounds of `term_bound` /
    /// `term_lower`; `m2` is finite only when every term that varies is smooth.
    #[allow(clippy::too_many_arguments)]
    pub fn leaf(
        &self,
        p0: [f64; 2],
        p1: [f64; 2],
        t0: f64,
        t1: f64,
        s0: f64,
        s1: f64,
    ) -> LeafBound {
        let (x, y) = segment_box(p0, p1, t0, t1, s0, s1);
        let mut r = LeafBound {
            lower: 0.0,
            upper: 0.0,
            m2: 0.0,
            fa: self.value(position_on(p0, p1, t0, t1, s0), s0),
            fb: self.value(position_on(p0, p1, t0, t1, s1), s1),
        };
        for (th, &sc) in self.threats.iter().zip(&self.rot) {
            match term_leaf(th, sc, p0, p1, t0, t1, s0, s1) {
                Some((l, u, m)) => {
                    r.lower += l;
                    r.upper += u;
                    r.m2 += m;
                }
                None => {
                    let (l, u) = (
                        term_lower(th, sc, x, y, s0, s1),
                        term_bound(th, sc, x, y, s0, s1),
                    );
                    r.lower += l;
                    r.upper += u;
                    if u > l {
                        r.m2 = f64::INFINITY;
                    }
                }
            }
        }
        // Second order: |f − chord| ≤ m2·h²/8 on a C² piece.
        if r.m2.is_finite() {
            let e = r.m2 * (s1 - s0) * (s1 - s0) / 8.0;
            r.upper = r.upper.min(r.fa.max(r.fb) + e);
            r.lower = r.lower.max(r.fa.min(r.fb) - e).max(0.0);
        }
        r
    }

    /// Maximise the PTEM along a linear segment by branch and bound: stops when the certified
    /// bound is within `tol` (per m²) of the best value found, or after `max_splits` bisections
    /// (then `upper` is still a valid, looser, bound).
    pub fn max_on_segment(
        &self,
        p0: [f64; 2],
        p1: [f64; 2],
        t0: f64,
        t1: f64,
        tol: f64,
        max_splits: usize,
    ) -> SegmentMax {
        self.max_on_segment_above(p0, p1, t0, t1, f64::NEG_INFINITY, tol, max_splits)
    }

    /// [`Self::max_on_segment`] that only cares about values above `floor` (a level known to be
    /// attained elsewhere): intervals whose bound is `<= floor + tol` are pruned at once. The
    /// result's `upper` is then a bound of `max(segment maximum, floor)`.
    pub fn max_on_segment_above(
        &self,
        p0: [f64; 2],
        p1: [f64; 2],
        t0: f64,
        t1: f64,
        floor: f64,
        tol: f64,
        max_splits: usize,
    ) -> SegmentMax {
        let bound = |a, b| self.segment_bound(p0, p1, t0, t1, a, b);
        let (t_s, value, upper) =
            self.branch_and_bound(p0, p1, t0, t1, 1.0, bound, floor, tol, max_splits);
        SegmentMax { t_s, value, upper }
    }

    /// The checker's own lower bound on a degenerate box (for testing it against [`Self::value`]).
    pub fn point_lower(&self, p: [f64; 2], t: f64) -> f64 {
        self.point_box(p, t, false)
    }

    /// Certified lower bound of the PTEM over the segment from `(t0, p0)` to `(t1, p1)`, flown
    /// linearly, restricted to the sub-interval `[s0, s1] ⊆ [t0, t1]`.
    pub fn segment_lower(
        &self,
        p0: [f64; 2],
        p1: [f64; 2],
        t0: f64,
        t1: f64,
        s0: f64,
        s1: f64,
    ) -> f64 {
        self.leaf(p0, p1, t0, t1, s0, s1).lower
    }

    /// Minimise the PTEM along a linear segment by branch and bound (lowest bound first): stops
    /// when the certified lower bound is within `tol` (per m²) of the least value found, or after
    /// `max_splits` bisections (then `lower` is still a valid, looser, bound).
    pub fn min_on_segment(
        &self,
        p0: [f64; 2],
        p1: [f64; 2],
        t0: f64,
        t1: f64,
        tol: f64,
        max_splits: usize,
    ) -> SegmentMin {
        let bound = |a, b| -self.segment_lower(p0, p1, t0, t1, a, b);
        let (t_s, neg_value, neg_lower) = self.branch_and_bound(
            p0,
            p1,
            t0,
            t1,
            -1.0,
            bound,
            f64::NEG_INFINITY,
            tol,
            max_splits,
        );
        SegmentMin {
            t_s,
            value: -neg_value,
            lower: (-neg_lower).max(0.0),
        }
    }

    /// Branch and bound for the largest value of `sign · f` along the segment, `f` the PTEM:
    /// `bound(a, b)` is a certified upper bound of `sign · f` over the sub-interval `[a, b]`
    /// (intervals with the largest bound are split first, earliest on ties). Stops when the best
    /// open bound is within `tol` of `max(best, floor)` or after `max_splits` bisections.
    /// Returns (time, best value, certified bound of `max(segment maximum, floor)`), all in the
    /// `sign · f` scale. `max_on_segment*` use `sign = 1`, `min_on_segment` uses `sign = -1`.
    fn branch_and_bound(
        &self,
        p0: [f64; 2],
        p1: [f64; 2],
        t0: f64,
        t1: f64,
        sign: f64,
        bound: impl Fn(f64, f64) -> f64,
        floor: f64,
        tol: f64,
        max_splits: usize,
    ) -> (f64, f64, f64) {
        let g = |p: [f64; 2], t: f64| sign * self.value(p, t);
        let (g0, g1) = (g(p0, t0), g(p1, t1));
        let (mut best_t, mut best) = if g1 > g0 { (t1, g1) } else { (t0, g0) };
        if t1 <= t0 {
            return (best_t, best, best);
        }
        let mut heap = BinaryHeap::new();
        heap.push(Node {
            ub: bound(t0, t1),
            t0,
            t1,
        });
        let mut splits = 0;
        while let Some(top) = heap.peek() {
            if top.ub <= best.max(floor) + tol || splits >= max_splits {
                break;
            }
            let Some(node) = heap.pop() else { break };
            let m = 0.5 * (node.t0 + node.t1);
            let gm = g(position_on(p0, p1, t0, t1, m), m);
            if gm > best {
                best = gm;
                best_t = m;
            }
            splits += 1;
            for (a, b) in [(node.t0, m), (m, node.t1)] {
                let ub = bound(a, b);
                if ub > best.max(floor) + tol {
                    heap.push(Node { ub, t0: a, t1: b });
                }
            }
        }
        // Pruned intervals had bounds ≤ (best at the time) + tol ≤ best + tol; open ones their own.
        let open = heap.peek().map_or(f64::NEG_INFINITY, |n| n.ub);
        (best_t, best, open.max(best.max(floor) + tol).max(best))
    }

    /// The earliest time in `[t0, t1]` at which the PTEM along the segment reaches `level`
    /// (to within `dt`), if it does: depth-first, left half first, pruned by the certified bound.
    pub fn first_reaching(
        &self,
        p0: [f64; 2],
        p1: [f64; 2],
        t0: f64,
        t1: f64,
        level: f64,
        dt: f64,
    ) -> Option<f64> {
        let at = |s: f64| position_on(p0, p1, t0, t1, s);
        if self.value(p0, t0) >= level {
            return Some(t0);
        }
        let mut stack = vec![(t0, t1)];
        let mut budget = 10_000;
        while let Some((a, b)) = stack.pop() {
            budget -= 1;
            if budget == 0 || self.segment_bound(p0, p1, t0, t1, a, b) < level {
                continue;
            }
            if self.value(at(a), a) >= level {
                return Some(a);
            }
            if b - a <= dt {
                if self.value(at(b), b) >= level {
                    return Some(b);
                }
                continue;
            }
            let m = 0.5 * (a + b);
            stack.push((m, b));
            stack.push((a, m));
        }
        None
    }

    /// Whether the map has any terms at all.
    pub fn is_empty(&self) -> bool {
        self.threats.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sortie_engine::plan::*;

    fn spike_map() -> ThreatMap {
        ThreatMap {
            fmax_per_m2: None,
            fr_per_m2: per_km2_to_per_m2(0.025),
            threats: vec![Threat {
                name: "spike".into(),
                kind: ThreatKind::Gaussian {
                    mean: MeanLaw::Fixed { at_m: [500.0, 3.0] },
                    sigma: SigmaLaw::Fixed {
                        sigma_m: [5.0, 5.0],
                    },
                    rotation_rad: 0.3,
                },
                active: None,
            }],
            zones: vec![],
            collision: None,
        }
    }

    #[test]
    fn bound_dominates_values_and_branch_and_bound_finds_the_peak() {
        let map = spike_map();
        let tb = ThreatBounds::new(&map);
        let m = tb.max_on_segment([0.0, 0.0], [1000.0, 0.0], 0.0, 10.0, 1e-12, 10_000);
        assert!((m.t_s - 5.0).abs() < 0.01, "{m:?}");
        assert!(m.upper >= m.value);
        // Analytic peak along y = 0 for the rotated term is below the point peak at the mean.
        let peak = 1.0 / (2.0 * std::f64::consts::PI * 25.0);
        assert!(m.value < peak && m.value > 0.5 * peak, "{m:?}");
        for t in [0.0, 3.3, 5.0] {
            for p in [[500.0, 3.0], [497.0, 1.0], [0.0, 0.0]] {
                let (a, b) = (tb.value(p, t), tb.point_bound(p, t));
                assert!((a - b).abs() <= 1e-12 * a.abs().max(1e-300), "{a} {b}");
            }
        }
        let first = tb
            .first_reaching([0.0, 0.0], [1000.0, 0.0], 0.0, 10.0, 0.5 * m.value, 1e-6)
            .unwrap();
        assert!(first < m.t_s && first > 4.9);
    }
}
