//! Wrap-around interval arithmetic on headings: the cones of Ch. 6 and Ch. 7 (V_HC, V_HDC,
//! V_PR, V_FPR, V_SHR, the Searchable Heading Range, the proximity cone).
//!
//! An [`AngleInterval`] is one closed arc of the circle, given by its start and its
//! counter-clockwise width (0 ≤ width ≤ 2π; width 2π is the whole circle). An [`AngleSet`] is a
//! finite union of closed arcs, which is what intersections of arcs are: two arcs whose widths
//! sum to more than 2π meet in two pieces. A set is stored as sorted, disjoint closed *linear*
//! intervals of [0, 2π]; an arc across 0 is split into [a, 2π] and [0, b], and the split point is
//! not a boundary ([`AngleSet::nearest`] never returns it unless the set is empty elsewhere).
//!
//! Properties (tested in `engine/tests/gradient.rs`): membership of an intersection is the
//! conjunction of memberships; [`AngleSet::nearest`] is a member, and no member is closer.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Cones** (this module): closed arcs, intersections as unions of arcs (two arcs can meet in
//!   two pieces); "the boundary nearest to ψ" is by angular distance, ties to the clockwise
//!   (right-hand) boundary. Commands on the HC edge are inset by a relative 1e-12 so the loop's
//!   clamp does not flag rounding as "clamped".

use crate::trajectory::{FactorValue, ListLayout, NumFmt};
use crate::vehicle::{wrap_2pi, wrap_pi};
use std::f64::consts::{PI, TAU};

/// `heading` limited to the HC cone [ψ_c ∓ ψmax], inset by a relative 1e-12 so that the loop's
/// own clamp (which recomputes the offset and may round it one ulp outward) leaves the command
/// unchanged: a command on the cone's edge is not reported as "clamped".
pub fn clamp_turn(psi_c: f64, heading: f64, psi_max: f64) -> f64 {
    let m = psi_max * (1.0 - 1e-12);
    wrap_pi(psi_c + crate::vehicle::clamp_or_nan(wrap_pi(heading - psi_c), -m, m))
}

/// A closed arc [start, start + width] (counter-clockwise), width in [0, 2π].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleInterval {
    /// Start angle, wrapped to [0, 2π).
    pub start: f64,
    /// Counter-clockwise width, in [0, 2π]; 2π is the full circle.
    pub width: f64,
}

impl AngleInterval {
    /// The whole circle (e.g. V_PR when the reachability circle lies inside D_p).
    pub const FULL: AngleInterval = AngleInterval {
        start: 0.0,
        width: TAU,
    };

    /// [lo, hi] counter-clockwise from `lo` to `hi`.
    pub fn from_to(lo: f64, hi: f64) -> AngleInterval {
        AngleInterval {
            start: wrap_2pi(lo),
            width: wrap_2pi(hi - lo),
        }
    }

    /// [centre − half, centre + half]; half ≥ π gives the full circle, half < 0 is treated as 0.
    pub fn centered(centre: f64, half: f64) -> AngleInterval {
        if half >= PI {
            AngleInterval::FULL
        } else {
            let half = half.max(0.0);
            AngleInterval {
                start: wrap_2pi(centre - half),
                width: 2.0 * half,
            }
        }
    }

    pub fn is_full(&self) -> bool {
        self.width >= TAU
    }

    /// The end angle start + width, wrapped to (−π, π].
    pub fn end(&self) -> f64 {
        wrap_pi(self.start + self.width)
    }

    /// Whether `a` lies on the arc (closed, with a tolerance of 1e-12 rad).
    pub fn contains(&self, a: f64) -> bool {
        self.is_full()
            || wrap_2pi(a - self.start) <= self.width + 1e-12
            || wrap_2pi(a - self.start) >= TAU - 1e-12
    }

    /// The arc as a set.
    pub fn to_set(self) -> AngleSet {
        AngleSet::from(self)
    }
}

/// A finite union of closed arcs (see the module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AngleSet {
    /// Sorted, disjoint closed intervals of [0, 2π].
    pieces: Vec<(f64, f64)>,
}

impl From<AngleInterval> for AngleSet {
    fn from(a: AngleInterval) -> AngleSet {
        if a.is_full() {
            return AngleSet {
                pieces: vec![(0.0, TAU)],
            };
        }
        let end = a.start + a.width;
        if end <= TAU {
            AngleSet {
                pieces: vec![(a.start, end)],
            }
        } else {
            AngleSet {
                pieces: vec![(0.0, end - TAU), (a.start, TAU)],
            }
        }
    }
}

impl AngleSet {
    /// The empty set.
    pub fn empty() -> AngleSet {
        AngleSet { pieces: Vec::new() }
    }

    /// The whole circle.
    pub fn full() -> AngleSet {
        AngleInterval::FULL.to_set()
    }

    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty()
    }

    pub fn is_full(&self) -> bool {
        self.pieces.len() == 1 && self.pieces[0] == (0.0, TAU)
    }

    /// The intersection of two sets (closed: sets that touch in one angle meet there).
    pub fn intersect(&self, other: &AngleSet) -> AngleSet {
        let mut out = Vec::with_capacity(self.pieces.len() + other.pieces.len());
        let (mut i, mut j) = (0, 0);
        while i < self.pieces.len() && j < other.pieces.len() {
            let (a0, a1) = self.pieces[i];
            let (b0, b1) = other.pieces[j];
            let lo = a0.max(b0);
            let hi = a1.min(b1);
            if lo <= hi {
                out.push((lo, hi));
            }
            if a1 < b1 { i += 1 } else { j += 1 }
        }
        AngleSet { pieces: out }
    }

    /// The intersection with one arc.
    pub fn intersect_arc(&self, arc: AngleInterval) -> AngleSet {
        self.intersect(&arc.to_set())
    }

    /// Whether `a` is in the set (tolerance 1e-12 rad).
    pub fn contains(&self, a: f64) -> bool {
        let w = wrap_2pi(a);
        self.pieces.iter().any(|&(lo, hi)| {
            (w >= lo - 1e-12 && w <= hi + 1e-12)
                || (w + TAU >= lo - 1e-12 && w + TAU <= hi + 1e-12)
                || (w - TAU >= lo - 1e-12 && w - TAU <= hi + 1e-12)
        })
    }

    /// The member nearest to `a` along the circle, wrapped to (−π, π]: `a` itself if it is a
    /// member, otherwise the nearest boundary ("the boundary of V_AHR nearest to ψ_des",
    /// §7.1.3). Ties go to the boundary met first clockwise from `a` (the right-hand one).
    /// `None` for the empty set.
    pub fn nearest(&self, a: f64) -> Option<f64> {
        if self.pieces.is_empty() {
            return None;
        }
        if self.contains(a) {
            return Some(wrap_pi(a));
        }
        let mut best: Option<(f64, f64)> = None;
        for &(lo, hi) in &self.pieces {
            for e in [lo, hi] {
                let d = wrap_pi(e - a).abs();
                // Right-hand (clockwise, negative offset) wins ties.
                let better = match best {
                    None => true,
                    Some((bd, be)) => {
                        d < bd - 1e-15
                            || ((d - bd).abs() <= 1e-15 && wrap_pi(e - a) < wrap_pi(be - a))
                    }
                };
                if better {
                    best = Some((d, e));
                }
            }
        }
        best.map(|(_, e)| wrap_pi(e))
    }

    /// The arcs of the set, each as (start, end) wrapped to (−π, π], pieces split at 0 merged
    /// back into one arc. For explanations.
    pub fn arcs(&self) -> Vec<(f64, f64)> {
        if self.is_full() {
            return vec![(-PI, PI)];
        }
        let mut p = self.pieces.clone();
        if p.len() >= 2 && p[0].0 == 0.0 && p[p.len() - 1].1 == TAU {
            let last = p.pop().unwrap();
            p[0].0 = last.0;
        }
        p.into_iter()
            .map(|(lo, hi)| (wrap_pi(lo), wrap_pi(hi)))
            .collect()
    }

    /// Human-readable form in degrees, e.g. "[30.000, 90.000]" or "empty" or "all".
    pub fn describe(&self) -> String {
        self.describe_value().to_string()
    }

    /// [`Self::describe`] as a factor value: the arcs' ends in degrees, `{:.3}` each, `[a, b]`
    /// joined by ` u ` (or the word "empty" / "all").
    pub fn describe_value(&self) -> FactorValue<'static> {
        if self.is_empty() {
            return "empty".into();
        }
        if self.is_full() {
            return "all".into();
        }
        let ends: Vec<f64> = self
            .arcs()
            .iter()
            .flat_map(|(a, b)| [a.to_degrees(), b.to_degrees()])
            .collect();
        FactorValue::List(ListLayout::Arcs, NumFmt::Fixed(3), ends.into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arcs_across_zero_split_and_merge() {
        let a = AngleInterval::centered(0.0, 0.5).to_set();
        assert!(a.contains(0.0) && a.contains(0.49) && a.contains(-0.49) && !a.contains(0.6));
        assert_eq!(a.arcs().len(), 1);
        let b = AngleInterval::centered(PI, 0.5).to_set();
        assert!(a.intersect(&b).is_empty());
        assert!(b.contains(PI) && b.contains(-PI + 0.3));
    }

    #[test]
    fn two_piece_intersection() {
        // Two arcs of 300° each, offset by 180°: they meet in two pieces.
        let a = AngleInterval::centered(0.0, 150f64.to_radians()).to_set();
        let b = AngleInterval::centered(PI, 150f64.to_radians()).to_set();
        let c = a.intersect(&b);
        assert_eq!(c.arcs().len(), 2);
        assert!(
            c.contains(PI / 2.0) && c.contains(-PI / 2.0) && !c.contains(0.0) && !c.contains(PI)
        );
    }

    #[test]
    fn nearest_boundary() {
        let a = AngleInterval::centered(0.0, 0.5).to_set();
        assert!((a.nearest(1.0).unwrap() - 0.5).abs() < 1e-12);
        assert!((a.nearest(-1.0).unwrap() + 0.5).abs() < 1e-12);
        assert!((a.nearest(0.2).unwrap() - 0.2).abs() < 1e-12);
        // Across ±π the nearest boundary of an arc around π.
        let b = AngleInterval::centered(PI, 0.5).to_set();
        assert!((b.nearest(0.0 + 2.0).unwrap() - (PI - 0.5)).abs() < 1e-12);
        assert!(AngleSet::empty().nearest(0.0).is_none());
    }
}
