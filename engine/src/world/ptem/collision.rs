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

use super::{GaussAt, Term, TermAt};
use crate::plan::{MeanLaw, ThreatKind};
use std::cell::RefCell;

thread_local! {
    /// The candidate list of the current query, reused between queries (taken out while in use,
    /// so a nested query just allocates its own).
    static SCRATCH: RefCell<Vec<u32>> = const { RefCell::new(Vec::new()) };
}

/// The q beyond which a term is taken as exactly zero (exp(−q) underflows below q = 745.14).
const Q_ZERO: f64 = crate::plan::COLLISION_Q_ZERO;
/// Grid cells per axis at most (a sparse fleet gets larger cells, never a huge grid).
const MAX_DIM: usize = 2048;

/// Every active vehicle's collision term at one update, indexed by a uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionField {
    /// One circular Gaussian per vehicle, in vehicle order (what `push_circular` would add).
    pub(super) terms: Vec<Term>,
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
    /// indexed at time `t`.
    pub fn new(laws: Vec<MeanLaw>, sigma_m: f64, t: f64) -> CollisionField {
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
            let cell = reach.max(extent / MAX_DIM as f64);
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

    /// Term `j` at time `t` (the same [`Term::at`] a pushed term runs).
    #[inline]
    pub(super) fn gauss_at(&self, j: u32, t: f64) -> GaussAt {
        match self.terms[j as usize].at(t) {
            Some(TermAt::Gaussian(g)) => g,
            _ => unreachable!("collision terms are always-active Gaussians"),
        }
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
        let mut buf = SCRATCH.with(|s| std::mem::take(&mut *s.borrow_mut()));
        self.candidates(p, r, exclude, &mut buf);
        let out = f(&buf);
        SCRATCH.with(|s| *s.borrow_mut() = buf);
        out
    }

    /// Into `out` (cleared first), ascending: every term except `exclude` whose mean at the build
    /// time lies within `r` (plus a slack of 1 m and rounding) of `p` — a superset of them: the
    /// cells of the square around the disk. A point that is not finite gets every term.
    pub(super) fn candidates(&self, p: [f64; 2], r: f64, exclude: Option<u32>, out: &mut Vec<u32>) {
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
        if r1 > r0 || c1 > c0 {
            // A row's cells are contiguous, but ascending only within each cell.
            out.sort_unstable();
        }
    }
}
