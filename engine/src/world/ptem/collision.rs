//! The §8.1.4 collision terms of a whole fleet at one guidance update, shared by every
//! vehicle's map ([`Ptem::set_collision_field`](super::Ptem::set_collision_field)), with a
//! uniform grid over their means so a query visits only the terms that can contribute.
//!
//! **Exactness.** A query at a point returns a superset of the terms whose value there is not
//! exactly `+0.0` in `f64`, in ascending term order; every other term is skipped. A term
//! `peak · exp(−q)` with `q ≥ 745.14` is exactly 0 (`libm::exp` returns 0 below
//! −745.13321910194110842), and so are its gradient and Hessian contributions (±0, which leave a
//! running sum that starts at +0 unchanged: such a sum is never −0 under round-to-nearest). The
//! reach used is `σ·√(2·750)` (≈ 38.7 σ: q ≥ 750 there, far above the threshold whatever the
//! rounding of q), widened by the means' drift since the field was built (`v_max·|t − t_b|`)
//! and a slack of 1 m. A map with the field therefore gives the bits of the same map with the
//! terms pushed one by one ([`Ptem::push_circular`](super::Ptem::push_circular)), at every
//! point and time: the brute-force scan is the tests' oracle (`engine/tests/collision_grid.rs`).
//! Snapshots with a cutoff use the smaller of that reach and the cutoff radius (beyond it the
//! term is skipped in both).
//!
//! **Cells.** [`CollisionField::with_cutoff`] sizes the cells by the cutoff radius of the
//! guidance snapshots (≈ 569 m for the Ch. 8 σ of 76.5 m, against a reach of 2.96 km), so the
//! queries most made (guidance snapshots) visit a few small cells; a query of the whole reach
//! visits more of them. The cell size changes which cells are visited, never which terms can
//! contribute: the candidates are a superset of the non-zero terms for any cell size.
//!
//! **Resolution.** The loop's mean laws are linear (`MeanLaw::Velocity`, or fixed), so a term
//! at time t is resolved from its law's two vectors and one σ and peak shared by the field
//! (the same expressions as `Term::at`: the same bits), without matching on the law per
//! evaluation.
//!
//! **Look-ahead peak.** [`CollisionField::peak_along`] is the largest single term along a
//! straight path, a maximum rather than a sum: a term whose value is provably no larger than
//! the largest found so far cannot change it. Each candidate's closest approach is computed
//! from its law (a few multiplications), its value bounded above through a distance 1 m (plus
//! rounding) shorter, and only the terms whose bound reaches the current maximum are evaluated
//! exactly (the nearest first). The maximum is the same `f64` as the scan's.

use super::{GaussAt, Term, TermAt};
use crate::plan::{MeanLaw, ThreatKind};
use std::cell::RefCell;

thread_local! {
    /// The candidate list of the current query, reused between queries (taken out while in use,
    /// so a nested query just allocates its own).
    static SCRATCH: RefCell<Vec<u32>> = const { RefCell::new(Vec::new()) };
    /// The look-ahead peak's candidates with their bounds (likewise).
    static SCRATCH_Q: RefCell<Vec<(f64, u32)>> = const { RefCell::new(Vec::new()) };
}

/// The q beyond which a term is taken as exactly zero (exp(−q) underflows below q = 745.14).
const Q_ZERO: f64 = crate::plan::COLLISION_Q_ZERO;
/// Grid cells per axis at most (a sparse fleet gets larger cells, never a huge grid).
const MAX_DIM: usize = 2048;

/// A linear mean law: `MeanLaw::Velocity` (or `Fixed`, with `vel` 0), resolved as
/// `MeanLaw::at` resolves it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Lin {
    at: [f64; 2],
    vel: [f64; 2],
    fixed: bool,
}

impl Lin {
    /// `MeanLaw::at(t)`, the same expression.
    #[inline]
    fn mean(&self, t: f64) -> [f64; 2] {
        if self.fixed {
            self.at
        } else {
            [self.at[0] + self.vel[0] * t, self.at[1] + self.vel[1] * t]
        }
    }
}

/// Every active vehicle's collision term at one update, indexed by a uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionField {
    /// One circular Gaussian per vehicle, in vehicle order (what `push_circular` would add).
    pub(super) terms: Vec<Term>,
    /// The terms' laws when every one is linear (then `gauss_at` reads them, not `terms`).
    lins: Option<Vec<Lin>>,
    /// σ of every term and the peak `Term::at` gives it.
    sigma: f64,
    peak: f64,
    /// Each term's mean at `t_b`, by its own law.
    means: Vec<[f64; 2]>,
    /// The time the grid was built at.
    t_b: f64,
    /// The largest speed of a mean (m/s).
    v_max: f64,
    /// σ·√(2·750): beyond it (plus drift and slack) a term is exactly 0.
    reach: f64,
    /// Whether the grid is usable (finite σ and means); otherwise every query returns every term.
    indexed: bool,
    origin: [f64; 2],
    cell: f64,
    dims: [usize; 2],
    /// Cell `c` holds `items[starts[c]..starts[c + 1]]`, ascending.
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl CollisionField {
    /// The field of circular Gaussians of σ `sigma_m` with these mean laws (in term order),
    /// indexed at time `t`, with cells of the reach.
    pub fn new(laws: Vec<MeanLaw>, sigma_m: f64, t: f64) -> CollisionField {
        CollisionField::with_cell(laws, sigma_m, t, f64::INFINITY)
    }

    /// [`CollisionField::new`] with cells of the radius beyond which a term is below `eps` (the
    /// cutoff of [`Ptem::snapshot_with_cutoff`](super::Ptem::snapshot_with_cutoff) with that
    /// `eps`), when smaller than the reach: what the guidance snapshots query.
    pub fn with_cutoff(laws: Vec<MeanLaw>, sigma_m: f64, t: f64, eps: f64) -> CollisionField {
        let g = Term::circular(MeanLaw::Fixed { at_m: [0.0; 2] }, sigma_m).at(0.0);
        let cell = match g {
            Some(TermAt::Gaussian(g)) => super::cutoff_r2(&g, eps).sqrt(),
            _ => f64::INFINITY,
        };
        CollisionField::with_cell(laws, sigma_m, t, cell)
    }

    /// [`CollisionField::new`] with cells of side `cell_m` when that is positive and smaller
    /// than the reach (never more than about 16 cells per term, nor 2048 per axis).
    pub fn with_cell(laws: Vec<MeanLaw>, sigma_m: f64, t: f64, cell_m: f64) -> CollisionField {
        let lins: Option<Vec<Lin>> = laws
            .iter()
            .map(|l| match l {
                MeanLaw::Velocity { at_m, velocity_mps } => Some(Lin {
                    at: *at_m,
                    vel: *velocity_mps,
                    fixed: false,
                }),
                MeanLaw::Fixed { at_m } => Some(Lin {
                    at: *at_m,
                    vel: [0.0; 2],
                    fixed: true,
                }),
                MeanLaw::Keyframes { .. } => None,
            })
            .collect();
        let terms: Vec<Term> = laws
            .into_iter()
            .map(|mean| Term::circular(mean, sigma_m))
            .collect();
        let mut v_max: f64 = 0.0;
        let means: Vec<[f64; 2]> = terms
            .iter()
            .map(|term| {
                if let ThreatKind::Gaussian {
                    mean: MeanLaw::Velocity { velocity_mps, .. },
                    ..
                } = &term.kind
                {
                    v_max = v_max.max(velocity_mps[0].hypot(velocity_mps[1]));
                }
                match term.at(t) {
                    Some(TermAt::Gaussian(g)) => g.mean,
                    _ => [f64::NAN; 2],
                }
            })
            .collect();
        let only_velocity = terms.iter().all(|term| {
            matches!(
                term.kind,
                ThreatKind::Gaussian {
                    mean: MeanLaw::Velocity { .. } | MeanLaw::Fixed { .. },
                    ..
                }
            )
        });
        let reach = sigma_m * (2.0 * Q_ZERO).sqrt();
        let peak = match terms.first().and_then(|term| term.at(t)) {
            Some(TermAt::Gaussian(g)) => g.peak,
            _ => f64::NAN,
        };
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for m in &means {
            for a in 0..2 {
                lo[a] = lo[a].min(m[a]);
                hi[a] = hi[a].max(m[a]);
            }
        }
        let finite = means.iter().all(|m| m[0].is_finite() && m[1].is_finite());
        let indexed = only_velocity
            && finite
            && !means.is_empty()
            && reach.is_finite()
            && reach > 0.0
            && v_max.is_finite();
        let mut field = CollisionField {
            terms,
            lins,
            sigma: sigma_m,
            peak,
            means,
            t_b: t,
            v_max,
            reach,
            indexed,
            origin: [0.0; 2],
            cell: 1.0,
            dims: [1, 1],
            starts: Vec::new(),
            items: Vec::new(),
        };
        if indexed {
            let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
            // At most ≈ 16 cells per term (a sparse fleet gets larger cells).
            let sparse =
                ((hi[0] - lo[0]) * (hi[1] - lo[1]) / (16.0 * field.means.len() as f64)).sqrt();
            let want = if cell_m > 0.0 {
                cell_m.min(reach)
            } else {
                reach
            };
            let cell = want.max(sparse).max(extent / MAX_DIM as f64);
            let dims = [
                (((hi[0] - lo[0]) / cell).floor() as usize + 1).min(MAX_DIM),
                (((hi[1] - lo[1]) / cell).floor() as usize + 1).min(MAX_DIM),
            ];
            field.origin = lo;
            field.cell = cell;
            field.dims = dims;
            let cells: Vec<usize> = field.means.iter().map(|m| field.cell_of(*m)).collect();
            let mut starts = vec![0u32; dims[0] * dims[1] + 1];
            for &c in &cells {
                starts[c + 1] += 1;
            }
            for c in 0..dims[0] * dims[1] {
                starts[c + 1] += starts[c];
            }
            let mut fill = starts.clone();
            let mut items = vec![0u32; cells.len()];
            for (j, &c) in cells.iter().enumerate() {
                items[fill[c] as usize] = j as u32;
                fill[c] += 1;
            }
            field.starts = starts;
            field.items = items;
        }
        field
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    fn cell_of(&self, m: [f64; 2]) -> usize {
        let cx =
            (((m[0] - self.origin[0]) / self.cell).floor().max(0.0) as usize).min(self.dims[0] - 1);
        let cy =
            (((m[1] - self.origin[1]) / self.cell).floor().max(0.0) as usize).min(self.dims[1] - 1);
        cy * self.dims[0] + cx
    }

    /// The reach beyond which a term is exactly 0 at any point (before drift and slack).
    pub fn zero_reach(&self) -> f64 {
        self.reach
    }

    /// The terms (other than `exclude`) an evaluation at `p` and time `t` visits, ascending: a
    /// superset of those that are not exactly 0 there.
    pub fn terms_near(&self, p: [f64; 2], t: f64, exclude: Option<usize>) -> Vec<usize> {
        let mut out = Vec::new();
        self.candidates(
            p,
            self.reach + self.drift(t),
            exclude.map(|j| j as u32),
            &mut out,
        );
        out.into_iter().map(|j| j as usize).collect()
    }

    /// How far a mean can have moved between the build time and `t`.
    pub(super) fn drift(&self, t: f64) -> f64 {
        self.v_max * (t - self.t_b).abs()
    }

    /// Term `j` at time `t`: the bits of the [`Term::at`] a pushed term runs (for a linear law,
    /// the same expressions without the match on the law).
    #[inline]
    pub(super) fn gauss_at(&self, j: u32, t: f64) -> GaussAt {
        if let Some(lins) = &self.lins {
            return GaussAt {
                mean: lins[j as usize].mean(t),
                sigma: [self.sigma, self.sigma],
                cos: 1.0,
                sin: 0.0,
                peak: self.peak,
                cutoff_r2: f64::INFINITY,
            };
        }
        match self.terms[j as usize].at(t) {
            Some(TermAt::Gaussian(g)) => g,
            _ => unreachable!("collision terms are always-active Gaussians"),
        }
    }

    /// The largest single term (other than `exclude`) along `p0 + v·τ`, τ ∈ [0, dt], each
    /// point at its own time `t0 + τ`, at least `floor`: `max(floor, max_j peak_j)` with
    /// `peak_j` as [`super::peak_along`] computes it, evaluating exactly only the terms whose
    /// bound can reach the maximum (module docs).
    pub(super) fn peak_along(
        &self,
        p0: [f64; 2],
        v: [f64; 2],
        t0: f64,
        dt: f64,
        exclude: Option<u32>,
        floor: f64,
    ) -> f64 {
        let exact = |j: u32| super::peak_along_by(|t| Some(self.gauss_at(j, t)), p0, v, t0, dt);
        let mut best = floor;
        // Beyond q ≥ 750 a term is exactly +0 (module docs); beyond q ≥ ln(peak/best) + 1e-6 it
        // is smaller than the maximum so far (for a normal maximum well above the subnormals,
        // where exp and the product round within an ulp; below it only the zero rule prunes).
        let q_of = |best: f64| {
            if (1e-290..f64::INFINITY).contains(&best) && self.peak.is_finite() {
                (self.peak / best).ln() + 1e-6
            } else {
                f64::INFINITY
            }
        };
        // A mean farther than `r` from p0 at the build time stays farther than `r0` from the path
        // over [t0, t0 + dt]: its term is +0 or below the floor there.
        let r0 = (self.sigma * (2.0 * q_of(best)).sqrt()).min(self.reach);
        let r = r0 + v[0].hypot(v[1]) * dt.abs() + self.drift(t0).max(self.drift(t0 + dt));
        let Some(lins) = self.lins.as_ref().filter(|_| dt >= 0.0 && self.sigma > 0.0) else {
            self.with_candidates(p0, r, exclude, |js| {
                for &j in js {
                    if let Some(f) = exact(j) {
                        best = best.max(f);
                    }
                }
            });
            return best;
        };
        // The q = d²/2σ² of each candidate at its closest approach through a distance 1 m (and
        // rounding) shorter: its value is at most peak·exp(−q_lo).
        let inv2s2 = 0.5 / (self.sigma * self.sigma);
        let scale = p0[0].abs() + p0[1].abs() + v[0].abs() + v[1].abs();
        let q_lo = |j: u32| -> f64 {
            let l = &lins[j as usize];
            let m0 = l.mean(t0);
            let d0 = [p0[0] - m0[0], p0[1] - m0[1]];
            let w = [v[0] - l.vel[0], v[1] - l.vel[1]];
            let ww = w[0] * w[0] + w[1] * w[1];
            let tau = if ww > 0.0 {
                (-(d0[0] * w[0] + d0[1] * w[1]) / ww).clamp(0.0, dt)
            } else {
                0.0
            };
            let d = [d0[0] + w[0] * tau, d0[1] + w[1] * tau];
            let slack = 1.0
                + 1e-9
                    * (scale
                        + (m0[0].abs() + m0[1].abs())
                        + (l.vel[0].abs() + l.vel[1].abs() + v[0].abs() + v[1].abs()) * dt);
            let d_lo = (d[0] * d[0] + d[1] * d[1]).sqrt() - slack;
            if d_lo > 0.0 {
                d_lo * d_lo * inv2s2
            } else {
                0.0
            }
        };
        let q_zero = Q_ZERO * (1.0 - 1e-9);
        SCRATCH_Q.with(|s| {
            let mut qs = std::mem::take(&mut *s.borrow_mut());
            qs.clear();
            self.with_candidates_unordered(p0, r, exclude, |js| {
                qs.extend(js.iter().map(|&j| (q_lo(j), j)));
            });
            // The nearest first, then the others against its value.
            if let Some(k) = (0..qs.len()).min_by(|&a, &b| qs[a].0.total_cmp(&qs[b].0)) {
                qs.swap(0, k);
            }
            let mut q_best = q_of(best);
            for &(q, j) in qs.iter() {
                // `!(q < …)`: a NaN bound is evaluated.
                if q >= q_zero || q >= q_best {
                    continue;
                }
                if let Some(f) = exact(j) {
                    let b = best.max(f);
                    if b.to_bits() != best.to_bits() {
                        best = b;
                        q_best = q_of(best);
                    }
                }
            }
            *s.borrow_mut() = qs;
        });
        best
    }

    /// `f` of [`CollisionField::candidates`] (in a reused buffer).
    #[inline]
    pub(super) fn with_candidates<R>(
        &self,
        p: [f64; 2],
        r: f64,
        exclude: Option<u32>,
        f: impl FnOnce(&[u32]) -> R,
    ) -> R {
        self.with_candidates_in(p, r, exclude, true, f)
    }

    /// [`CollisionField::with_candidates`] in no particular order (for a maximum).
    #[inline]
    fn with_candidates_unordered<R>(
        &self,
        p: [f64; 2],
        r: f64,
        exclude: Option<u32>,
        f: impl FnOnce(&[u32]) -> R,
    ) -> R {
        self.with_candidates_in(p, r, exclude, false, f)
    }

    /// `f` of [`CollisionField::candidates_in`] in the thread's reused buffer.
    #[inline]
    fn with_candidates_in<R>(
        &self,
        p: [f64; 2],
        r: f64,
        exclude: Option<u32>,
        ascending: bool,
        f: impl FnOnce(&[u32]) -> R,
    ) -> R {
        let mut buf = SCRATCH.with(|s| std::mem::take(&mut *s.borrow_mut()));
        self.candidates_in(p, r, exclude, &mut buf, ascending);
        let out = f(&buf);
        SCRATCH.with(|s| *s.borrow_mut() = buf);
        out
    }

    pub(super) fn candidates(&self, p: [f64; 2], r: f64, exclude: Option<u32>, out: &mut Vec<u32>) {
        self.candidates_in(p, r, exclude, out, true)
    }

    fn candidates_in(
        &self,
        p: [f64; 2],
        r: f64,
        exclude: Option<u32>,
        out: &mut Vec<u32>,
        ascending: bool,
    ) {
        out.clear();
        let r = r + 1.0 + 1e-9 * (p[0].abs() + p[1].abs() + r.abs());
        let range = |a: usize| -> Option<(usize, usize)> {
            let lo = ((p[a] - r - self.origin[a]) / self.cell).floor();
            let hi = ((p[a] + r - self.origin[a]) / self.cell).floor();
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return None;
            }
            let top = (self.dims[a] - 1) as f64;
            if hi < 0.0 || lo > top {
                return Some((1, 0)); // the square misses the grid: no cell
            }
            Some((lo.max(0.0) as usize, hi.min(top) as usize))
        };
        let finite = p[0].is_finite() && p[1].is_finite() && r.is_finite();
        let ranges = if self.indexed && finite {
            range(0).zip(range(1))
        } else {
            None
        };
        let Some(((c0, c1), (r0, r1))) = ranges else {
            out.extend((0..self.terms.len() as u32).filter(|&j| Some(j) != exclude));
            return;
        };
        if c0 > c1 || r0 > r1 {
            return;
        }
        for row in r0..=r1 {
            let base = row * self.dims[0];
            let (a, b) = (
                self.starts[base + c0] as usize,
                self.starts[base + c1 + 1] as usize,
            );
            out.extend(
                self.items[a..b]
                    .iter()
                    .copied()
                    .filter(|&j| Some(j) != exclude),
            );
        }
        if ascending && (r1 > r0 || c1 > c0) {
            // A row's cells are contiguous, but ascending only within each cell.
            out.sort_unstable();
        }
    }
}
