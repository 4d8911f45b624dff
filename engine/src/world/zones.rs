//! Hard, geometry-exact restricted zones (polygon, circle), checked with parry2d-f64.
//!
//! Zones are never smoothed into the PTEM: these tests are exact up to floating rounding. A point
//! on the boundary counts as inside. Polygons may be non-convex (simple, either orientation);
//! containment is the even-odd crossing test ([`PreparedPolygon`] for many queries against one
//! polygon, [`polygon_contains`] for one), distances and segment tests go through parry's
//! segment queries edge by edge.

use crate::plan::{Shape, Zone};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::PointQuery;
use parry2d_f64::query::details::distance_segment_segment;
use parry2d_f64::shape::Segment;

fn v(p: [f64; 2]) -> Vector {
    Vector::new(p[0], p[1])
}

fn edges(vertices: &[[f64; 2]]) -> impl Iterator<Item = Segment> + '_ {
    (0..vertices.len())
        .map(move |i| Segment::new(v(vertices[i]), v(vertices[(i + 1) % vertices.len()])))
}

/// Crossing-number contribution of edge `a → b` for a ray from `p` towards +x (the half-open
/// rule: an edge counts when `min(a.y, b.y) <= p.y < max(a.y, b.y)` and `p` lies strictly on the
/// ray's side of it, decided by the sign of the cross product `(p − a) × (b − a)`; no division).
/// The same arithmetic as parry2d's `point_in_poly2d`.
#[inline(always)]
fn crosses(ax: f64, ay: f64, dx: f64, dy: f64, by: f64, p: [f64; 2]) -> bool {
    let (ux, uy) = (p[0] - ax, p[1] - ay);
    let perp = ux * dy - uy * dx;
    match (uy >= 0.0, by > p[1]) {
        (true, true) => perp < 0.0,
        (false, false) => perp > 0.0,
        _ => false,
    }
}

/// Distance from `p` to segment `a–b`, exactly zero when `p` is on it (closest point by the
/// clamped projection of the relative motion, the checker's `closest_approach`).
#[inline]
fn segment_point_distance(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let r0 = [a[0] - p[0], a[1] - p[1]];
    let d = [(b[0] - p[0]) - r0[0], (b[1] - p[1]) - r0[1]];
    let dd = d[0] * d[0] + d[1] * d[1];
    let s = if dd > 0.0 {
        (-(r0[0] * d[0] + r0[1] * d[1]) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [r0[0] + s * d[0], r0[1] + s * d[1]];
    (q[0] * q[0] + q[1] * q[1]).sqrt()
}

/// Half-width of the slack added to an edge's bounding box before the on-edge test: a point
/// farther than this outside the box has a nonzero rounded distance to the edge (the rounding
/// of the distance arithmetic is a few ulps of the coordinates' and the edge's magnitude, far
/// below 1e−9 of the edge's extent plus 1e−12 of the coordinates).
#[inline]
fn slack(a: [f64; 2], b: [f64; 2]) -> f64 {
    1e-9 * ((b[0] - a[0]).abs() + (b[1] - a[1]).abs())
        + 1e-12 * (a[0].abs() + a[1].abs() + b[0].abs() + b[1].abs())
        + f64::MIN_POSITIVE
}

#[inline]
fn near_box(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    let e = slack(a, b);
    p[0] >= a[0].min(b[0]) - e
        && p[0] <= a[0].max(b[0]) + e
        && p[1] >= a[1].min(b[1]) - e
        && p[1] <= a[1].max(b[1]) + e
}

/// Point in (or on) a polygon given by its vertices, without allocating: the crossing number
/// over the edges, then, only for a point it finds outside, the exact on-edge test
/// (distance 0) on the edges whose slackened bounding box holds the point. See
/// [`PreparedPolygon`] for the convention; this is the same arithmetic, unprepared.
pub fn polygon_contains(vertices: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = vertices.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
        inside ^= crosses(a[0], a[1], b[0] - a[0], b[1] - a[1], b[1], p);
    }
    inside
        || (0..n).any(|i| {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            near_box(a, b, p) && on_edge(a, b, p)
        })
}

/// The on-edge test for a point already near the edge's box: the rounded cross product
/// `(p − a) × (b − a)` is 0 with `p` in the edge's closed box (exact whenever the arithmetic is,
/// e.g. small dyadic coordinates), or the rounded distance to the edge is 0 (the test the
/// checker used before; kept so no point that was inside becomes outside).
#[inline]
fn on_edge(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    let (ux, uy) = (p[0] - a[0], p[1] - a[1]);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    (ux * dy - uy * dx == 0.0
        && p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1]))
        || segment_point_distance(a, b, p) == 0.0
}

/// A polygon prepared for many point-in-polygon queries: a y-slab decomposition. The distinct
/// vertex ordinates `y_0 < … < y_{m−1}` cut the plane into `m + 1` horizontal slabs; per slab,
/// the edges that span it (their crossing-number terms, each with its start, direction and
/// orientation precomputed) and the few other edges whose slackened bounding box reaches into
/// it (for the on-edge test). A query finds its slab through a uniform index over the ordinates
/// (corrected by exact comparisons, so rounding of the index never misplaces a point), then
/// evaluates only that slab's edges: O(1 + k) for k edges per slab instead of O(n). On top, a
/// finer uniform grid of cells (64 per vertex ordinate, up to 16384) stores per cell that lies
/// inside one slab an abscissa interval per spanning edge, outside which the edge's term and
/// its near-edge filter are known: most queries are one cell lookup and two comparisons per
/// spanning edge, fixed-width (padded to 2, 4 or 8) so no loop exit depends on the data. Each
/// such cell is cut into 64 columns; a column that no interval meets, in a cell the on-edge
/// band cannot reach, stores its answer outright (one byte): most queries are then two index
/// computations and a load. A query in a cell that holds a vertex ordinate, or inside an
/// interval, takes the slab path. Queries never allocate.
///
/// **Convention.** The polygon is closed: a point on an edge or a vertex is inside. Interior
/// points are decided by the crossing number (even-odd rule; for a simple polygon of either
/// orientation, the same as the winding number; the half-open rule counts an edge when
/// `min(a.y, b.y) <= p.y < max(a.y, b.y)`). "On an edge" means the rounded cross product
/// `(p − a) × (b − a)` is 0 with the point in the edge's closed bounding box, or the rounded
/// distance to the edge is 0: every point exactly on an edge or a vertex when the arithmetic is
/// exact (small dyadic coordinates, as in `engine/tests/polygon.rs`), and no point more than a
/// few ulps off one. The results are those of [`polygon_contains`] bit for bit, point by point:
///
/// - *Crossings.* For `y_j <= p.y < y_{j+1}` an edge satisfies the half-open rule exactly when
///   it spans the slab (`min <= y_j` and `max >= y_{j+1}`; both ends are vertex ordinates), so
///   the slab's list holds exactly the edges whose term can be odd, and each term is the same
///   floating expression `(p.x − a.x)·d.y − (p.y − a.y)·d.x` with the same sign rule.
/// - *On-edge test, spanning edges.* Only run when `|perp| <= c0 + c1 (|p.x − a.x| + |p.y − a.y|)`
///   with `c1 = 1e−14 L`, `c0 = 1e−14 L² + 1e−150 L + 1e−300`, `L = |d.x| + |d.y|`. A point whose
///   rounded distance to the edge is 0 lies within `δ <= 2^−535 + 3.1 u (L + |p − a|₁)` of the
///   segment (`u = 2^−53`, from the rounding of the distance formula's five steps), so its exact
///   cross product is at most `δ L` and the rounded one at most `L (2^−534 + 3.1 u L + 6.2 u
///   |p − a|₁)`: the filter's constants are ≥ 14× that (and `perp == 0` always passes). Valid
///   while no product overflows: vertices beyond 1e100 in magnitude (or not finite) get the
///   flat loop over every edge instead.
/// - *Fast layer.* An interval is wider than the line's abscissae over the cell by a margin
///   that makes the rounded cross product's sign and the near filter's outcome certain outside
///   it ([`Slabs::build_cells`] derives it), so the cell gives the slab path's answer.
/// - *On-edge test, other edges.* An edge that does not span the slab lies wholly below
///   (`max <= y_j`) or above (`min >= y_{j+1}`) it; its slackened box can hold `p` only if `p.y`
///   is at most the largest box top of the edges below or at least the smallest box bottom of
///   those above (both precomputed per slab), and then their boxes are tested as before.
///
/// A polygon whose slabs would hold more than `32 n + 4096` edge entries in all (a comb or
/// spiral with very many edges per slab) also gets the flat loop, so memory stays O(n).
#[derive(Debug, Clone)]
pub struct PreparedPolygon {
    /// Per edge: start x, start y, direction x, direction y, end y (the flat loop).
    ax: Vec<f64>,
    ay: Vec<f64>,
    dx: Vec<f64>,
    dy: Vec<f64>,
    by: Vec<f64>,
    /// Per edge: the slackened bounding box `[x_min, x_max, y_min, y_max]`.
    boxes: Vec<[f64; 4]>,
    /// The polygon's bounding box, slackened by the largest edge slack.
    bbox: [f64; 4],
    vertices: Vec<[f64; 2]>,
    /// The slab decomposition (`None`: the flat loop, see the type's docs).
    slabs: Option<Slabs>,
}

/// Vertex coordinates up to this magnitude get the slab kernel (no product can overflow).
const SLAB_MAX_COORD: f64 = 1e100;
/// Relative constant of the near-edge filter (see [`PreparedPolygon`]).
const NEAR_REL: f64 = 1e-14;

/// One spanning edge's crossing-number term in a slab.
#[derive(Debug, Clone, Copy)]
struct SpanEdge {
    ax: f64,
    ay: f64,
    dx: f64,
    dy: f64,
    /// −1 for an upward edge (its term is odd when `perp < 0`), +1 for a downward one
    /// (`perp > 0`): the term is `perp · sgn > 0`, multiplication by ±1 being exact.
    sgn: f64,
    /// The near-edge filter `|perp| <= c0 + c1 (|ux| + |uy|)`.
    c0: f64,
    c1: f64,
}

#[derive(Debug, Clone)]
struct Slabs {
    /// The distinct vertex ordinates, ascending (`m` of them). Slab `s` (0..=m) holds the
    /// ordinates `y` with exactly `s` of them `<= y`.
    ys: Vec<f64>,
    /// Slab `s`'s spanning edges are `span_edges[span[s]..span[s + 1]]` (edge index in
    /// `span_index`).
    span: Vec<u32>,
    span_edges: Vec<SpanEdge>,
    span_index: Vec<u32>,
    /// Slab `s`'s other edges whose slackened box meets it: `touch_edges[touch[s]..touch[s + 1]]`.
    touch: Vec<u32>,
    touch_edges: Vec<u32>,
    /// Per slab: the largest box top of its touching edges below it and the smallest box
    /// bottom of those above it (−∞ / +∞ when none).
    band: Vec<[f64; 2]>,
    /// Uniform index over `[ys[0], ys[m − 1]]`: cell `c` starts at `y0 + c / inv_h`, and the
    /// slabs met by cell `c` are searched from `grid[c]` to `grid[c + 1]`.
    y0: f64,
    inv_h: f64,
    grid: Vec<u32>,
    /// The fast layer: a finer uniform grid of cells over `[ys[0], ys[m − 1]]`. A cell wholly
    /// inside one slab (`iv != DIRTY`) holds, per spanning edge of its slab (in the slab's
    /// order), an abscissa interval `[xl, xr]`: over the cell's ordinates, a point with
    /// `p.x < xl` is left of the edge and one with `p.x > xr` right of it, with the rounded
    /// cross product sure to have that sign and to fail the near-edge filter (see
    /// [`Slabs::build_cells`]). Empty when the slabs alone are used.
    cells: Vec<Cell>,
    /// Per clean cell, `K` left ends then `K` right ends (`K` = `kpad` when the widest slab
    /// has at most 8 spanning edges, padded with empty intervals `[−∞, −∞]`; otherwise the
    /// cell's own slab count).
    intervals: Vec<f64>,
    kpad: usize,
    c_y0: f64,
    c_inv_h: f64,
    /// The answer grid: each clean cell cut into `XCELLS` columns at abscissae `xb`; per
    /// (cell, column) 2 = inside, 1 = outside (no interval of the cell meets the column and the
    /// band test fails over the cell, so every point there has that answer), 0 = see the cell.
    xb: Vec<f64>,
    x0: f64,
    inv_wx: f64,
    states: Vec<u8>,
}

/// Columns of the answer grid.
const XCELLS: usize = 64;

/// A cell of the fast layer: its closed ordinate range, its slab and the offset of its
/// intervals (`DIRTY`: a vertex ordinate falls in it, the slab path decides).
#[derive(Debug, Clone, Copy)]
struct Cell {
    y_lo: f64,
    y_hi: f64,
    slab: u32,
    iv: u32,
}

const DIRTY: u32 = u32::MAX;

impl Slabs {
    fn build(vertices: &[[f64; 2]], boxes: &[[f64; 4]], bbox: [f64; 4]) -> Option<Slabs> {
        let n = vertices.len();
        if n == 0
            || vertices
                .iter()
                .any(|v| !(v[0].abs() <= SLAB_MAX_COORD && v[1].abs() <= SLAB_MAX_COORD))
        {
            return None;
        }
        let mut ys: Vec<f64> = vertices.iter().map(|v| v[1]).collect();
        ys.sort_by(f64::total_cmp);
        ys.dedup();
        let m = ys.len();
        let ends = |i: usize| (vertices[i], vertices[(i + 1) % n]);
        let y_range = |i: usize| {
            let (a, b) = ends(i);
            (a[1].min(b[1]), a[1].max(b[1]))
        };
        let spans = |i: usize, s: usize| {
            let (lo, hi) = y_range(i);
            s >= 1 && s < m && lo <= ys[s - 1] && hi >= ys[s]
        };
        let total: usize = (1..m)
            .map(|s| (0..n).filter(|&i| spans(i, s)).count())
            .sum();
        if total > 32 * n + 4096 {
            return None;
        }
        let mut sl = Slabs {
            ys: Vec::new(),
            span: Vec::with_capacity(m + 2),
            span_edges: Vec::with_capacity(total),
            span_index: Vec::with_capacity(total),
            touch: Vec::with_capacity(m + 2),
            touch_edges: Vec::new(),
            band: Vec::with_capacity(m + 1),
            y0: ys[0],
            inv_h: 0.0,
            grid: Vec::new(),
            cells: Vec::new(),
            intervals: Vec::new(),
            kpad: 0,
            c_y0: ys[0],
            c_inv_h: 0.0,
            xb: Vec::new(),
            x0: 0.0,
            inv_wx: 0.0,
            states: Vec::new(),
        };
        for s in 0..=m {
            sl.span.push(sl.span_edges.len() as u32);
            sl.touch.push(sl.touch_edges.len() as u32);
            let lo = if s == 0 { f64::NEG_INFINITY } else { ys[s - 1] };
            let hi = if s == m { f64::INFINITY } else { ys[s] };
            let mut band = [f64::NEG_INFINITY, f64::INFINITY];
            for (i, &bx) in boxes.iter().enumerate() {
                let (a, b) = ends(i);
                if spans(i, s) {
                    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                    let l = dx.abs() + dy.abs();
                    sl.span_edges.push(SpanEdge {
                        ax: a[0],
                        ay: a[1],
                        dx,
                        dy,
                        sgn: if dy > 0.0 { -1.0 } else { 1.0 },
                        c0: NEAR_REL * l * l + 1e-150 * l + 1e-300,
                        c1: NEAR_REL * l,
                    });
                    sl.span_index.push(i as u32);
                    continue;
                }
                if bx[3] >= lo && bx[2] <= hi {
                    sl.touch_edges.push(i as u32);
                    let (elo, ehi) = y_range(i);
                    if ehi <= lo {
                        band[0] = band[0].max(bx[3]);
                    } else {
                        // Not spanning and not below: wholly above (`elo >= hi`).
                        debug_assert!(elo >= hi);
                        band[1] = band[1].min(bx[2]);
                    }
                }
            }
            sl.band.push(band);
        }
        sl.span.push(sl.span_edges.len() as u32);
        sl.touch.push(sl.touch_edges.len() as u32);
        let cells = 4 * m;
        let h = (ys[m - 1] - ys[0]) / cells as f64;
        sl.inv_h = if h > 0.0 && h.is_finite() {
            1.0 / h
        } else {
            0.0
        };
        sl.grid = (0..=cells)
            .map(|c| {
                let yc = ys[0] + c as f64 * h;
                ys.partition_point(|&y| y <= yc) as u32
            })
            .collect();
        // The last cell ends past every ordinate.
        sl.grid[cells] = m as u32;
        sl.ys = ys;
        sl.build_cells(bbox, 64 * n + 4096);
        Some(sl)
    }

    /// The number of vertex ordinates `<= y`, by binary search.
    fn count_le(&self, y: f64) -> usize {
        self.ys.partition_point(|&v| v <= y)
    }

    /// The fast layer, with at most `cap` intervals in all (the grid is coarsened until it
    /// fits; none at all below 8 cells).
    ///
    /// **Why an interval decides a spanning edge's term.** Write `P = u.x·d.y − u.y·d.x` for the
    /// exact cross product of `u = p − a` with the stored direction `d`; the kernel's rounded
    /// `perp` is within `3.01 u₅₃ |u|₁ L` of it (`L = |d|₁`, three roundings per product, one
    /// for the difference) and `P = (p.x − x(p.y)) d.y` for the line `x(y) = a.x + (y − a.y) d.x
    /// / d.y`. In the polygon's box `|u|₁ <= W` (its width plus height). So if `p.x` is more than
    /// `t = 1.01 (c0 + c1 W + 4e−16 W L) / |d.y|` from `x(p.y)`, the rounded `perp` has `P`'s
    /// sign and `|perp| > c0 + c1 |u|₁` (the near filter fails): the slab path would count this
    /// edge's term by the side alone and skip its on-edge test. The interval is the line's
    /// abscissae at the cell's two ordinates (the line is monotone in `y`), widened by `t` and
    /// by `1e−13` of the magnitudes involved for the rounding of that computation.
    fn build_cells(&mut self, bbox: [f64; 4], cap: usize) {
        let m = self.ys.len();
        let w = 1.01 * ((bbox[1] - bbox[0]) + (bbox[3] - bbox[2]));
        if m < 2 || !w.is_finite() {
            return;
        }
        let (y0, y1) = (self.ys[0], self.ys[m - 1]);
        let widest = (0..=m)
            .map(|s| (self.span[s + 1] - self.span[s]) as usize)
            .max()
            .unwrap_or(0);
        let kpad = match widest {
            0..=2 => 2,
            3..=4 => 4,
            5..=8 => 8,
            _ => 0,
        };
        let mut g = (64 * m).clamp(64, 1 << 14);
        while g >= 8 {
            let h = (y1 - y0) / g as f64;
            if !(h > 0.0 && h.is_finite()) {
                return;
            }
            let bounds = |c: usize| {
                let hi = if c + 1 == g {
                    y1
                } else {
                    y0 + (c + 1) as f64 * h
                };
                (y0 + c as f64 * h, hi)
            };
            let slab_of = |c: usize| {
                let (lo, hi) = bounds(c);
                let s = self.count_le(lo);
                (s == self.count_le(hi)).then_some(s)
            };
            let total: usize = (0..g)
                .filter_map(slab_of)
                .map(|s| match kpad {
                    0 => (self.span[s + 1] - self.span[s]) as usize,
                    k => k,
                })
                .sum();
            if total > cap {
                g /= 2;
                continue;
            }
            let mut cells = Vec::with_capacity(g);
            let mut intervals = Vec::with_capacity(total);
            for c in 0..g {
                let (lo, hi) = bounds(c);
                let Some(s) = slab_of(c) else {
                    cells.push(Cell {
                        y_lo: lo,
                        y_hi: hi,
                        slab: 0,
                        iv: DIRTY,
                    });
                    continue;
                };
                cells.push(Cell {
                    y_lo: lo,
                    y_hi: hi,
                    slab: s as u32,
                    iv: intervals.len() as u32,
                });
                let mut ends: Vec<[f64; 2]> = self
                    .spanning(s)
                    .iter()
                    .map(|e| {
                        let l = e.dx.abs() + e.dy.abs();
                        let t = 1.01 * (e.c0 + e.c1 * w + 4e-16 * w * l) / e.dy.abs();
                        let r = e.dx / e.dy;
                        let (x0, x1) = (e.ax + (lo - e.ay) * r, e.ax + (hi - e.ay) * r);
                        let rnd = 1e-13 * (e.ax.abs() + x0.abs() + x1.abs());
                        [x0.min(x1) - t - rnd, x0.max(x1) + t + rnd]
                    })
                    .collect();
                // Padding: `p.x < −∞` and `p.x <= −∞` are false for every real `p.x`.
                ends.resize(ends.len().max(kpad), [f64::NEG_INFINITY; 2]);
                intervals.extend(ends.iter().map(|e| e[0]));
                intervals.extend(ends.iter().map(|e| e[1]));
            }
            self.cells = cells;
            self.intervals = intervals;
            self.kpad = kpad;
            self.c_y0 = y0;
            self.c_inv_h = 1.0 / h;
            self.build_states(bbox);
            return;
        }
    }

    /// The answer grid over the clean cells (see `states`). Within a column `[x0, x1]` that no
    /// interval `[l, r]` of the cell meets (`l > x1` or `r < x0`), `p.x < l` is `x0 < l` for
    /// every `p.x` there, so the cell's parity is constant; with the band test false over the
    /// cell's ordinates too (`band[0] < y_lo`, `band[1] > y_hi`), that parity is the answer.
    fn build_states(&mut self, bbox: [f64; 4]) {
        let wx = (bbox[1] - bbox[0]) / XCELLS as f64;
        if !(wx > 0.0 && wx.is_finite()) {
            return;
        }
        let mut xb: Vec<f64> = (0..=XCELLS).map(|j| bbox[0] + j as f64 * wx).collect();
        xb[XCELLS] = bbox[1];
        let mut states = vec![0u8; self.cells.len() * XCELLS];
        for (c, cell) in self.cells.iter().enumerate() {
            if cell.iv == DIRTY {
                continue;
            }
            let s = cell.slab as usize;
            let band = self.band[s];
            if !(band[0] < cell.y_lo && band[1] > cell.y_hi) {
                continue;
            }
            let k = match self.kpad {
                0 => (self.span[s + 1] - self.span[s]) as usize,
                k => k,
            };
            let o = cell.iv as usize;
            let (xl, xr) = (&self.intervals[o..o + k], &self.intervals[o + k..o + 2 * k]);
            for j in 0..XCELLS {
                let (x0, x1) = (xb[j], xb[j + 1]);
                if xl.iter().zip(xr).any(|(&l, &r)| l <= x1 && r >= x0) {
                    continue;
                }
                let odd = xl.iter().filter(|&&l| x0 < l).count() % 2 == 1;
                states[c * XCELLS + j] = 1 + u8::from(odd);
            }
        }
        self.xb = xb;
        self.inv_wx = 1.0 / wx;
        self.x0 = bbox[0];
        self.states = states;
    }

    /// A cell's `K` intervals (fixed width: no data-dependent loop exit).
    #[inline(always)]
    fn scan<const K: usize>(&self, o: usize, x: f64) -> (bool, bool) {
        let ends = &self.intervals[o..o + 2 * K];
        scan_ends(&ends[..K], &ends[K..], x)
    }

    /// The fast layer's answer for a point in the polygon's box, or `None` (a dirty cell, a
    /// point outside the cell the rounded index picked, or within an interval: the slab path).
    #[inline(always)]
    fn fast(&self, pp: &PreparedPolygon, p: [f64; 2]) -> Option<bool> {
        if self.cells.is_empty() {
            return None;
        }
        // `p` is in the polygon's box, so the products are finite (a saturating cast, then a
        // clamp on integers; the exact bounds are checked after).
        let last = self.cells.len() as i32 - 1;
        let c = (((p[1] - self.c_y0) * self.c_inv_h) as i32).clamp(0, last) as usize;
        let cell = self.cells[c];
        if !((cell.iv != DIRTY) & (p[1] >= cell.y_lo) & (p[1] <= cell.y_hi)) {
            return None;
        }
        if !self.states.is_empty() {
            let j = (((p[0] - self.x0) * self.inv_wx) as i32).clamp(0, XCELLS as i32 - 1) as usize;
            if (p[0] >= self.xb[j]) & (p[0] <= self.xb[j + 1]) {
                let st = self.states[c * XCELLS + j];
                if st != 0 {
                    return Some(st == 2);
                }
            }
        }
        let s = cell.slab as usize;
        let o = cell.iv as usize;
        let (odd, amb) = match self.kpad {
            2 => self.scan::<2>(o, p[0]),
            4 => self.scan::<4>(o, p[0]),
            8 => self.scan::<8>(o, p[0]),
            _ => {
                let k = (self.span[s + 1] - self.span[s]) as usize;
                scan_ends(
                    &self.intervals[o..o + k],
                    &self.intervals[o + k..o + 2 * k],
                    p[0],
                )
            }
        };
        if amb {
            return None;
        }
        // Usually far from both slab ends: the band test fails and `odd` is the answer.
        let band = self.band[s];
        if p[1] <= band[0] || p[1] >= band[1] {
            Some(odd || pp.on_touching_edge(self, s, p))
        } else {
            Some(odd)
        }
    }

    /// The slab of ordinate `y`: the number of vertex ordinates `<= y` (0 for NaN).
    #[inline(always)]
    fn slab(&self, y: f64) -> usize {
        let last = (self.grid.len() - 2) as f64;
        let c = ((y - self.y0) * self.inv_h).max(0.0).min(last) as usize;
        let (lo, hi) = (self.grid[c] as usize, self.grid[c + 1] as usize);
        let mut s = lo + self.ys[lo..hi].partition_point(|&v| v <= y);
        // Rounding of the cell index can only move the point by a cell: exact corrections.
        while s < self.ys.len() && self.ys[s] <= y {
            s += 1;
        }
        while s > 0 && self.ys[s - 1] > y {
            s -= 1;
        }
        s
    }

    #[inline(always)]
    fn spanning(&self, s: usize) -> &[SpanEdge] {
        &self.span_edges[self.span[s] as usize..self.span[s + 1] as usize]
    }

    #[inline]
    fn parity(&self, p: [f64; 2]) -> bool {
        let mut odd = false;
        for e in self.spanning(self.slab(p[1])) {
            let perp = (p[0] - e.ax) * e.dy - (p[1] - e.ay) * e.dx;
            odd ^= perp * e.sgn > 0.0;
        }
        odd
    }
}

/// Over one cell's intervals: the parity of the edges `x` is left of, and whether `x` falls in
/// one (then the slab path decides).
#[inline(always)]
fn scan_ends(xl: &[f64], xr: &[f64], x: f64) -> (bool, bool) {
    let (mut odd, mut amb) = (false, false);
    for (&l, &r) in xl.iter().zip(xr) {
        let left = x < l;
        odd ^= left;
        amb |= !left & (x <= r);
    }
    (odd, amb)
}

impl PreparedPolygon {
    pub fn new(vertices: &[[f64; 2]]) -> PreparedPolygon {
        let n = vertices.len();
        let mut pp = PreparedPolygon {
            ax: Vec::with_capacity(n),
            ay: Vec::with_capacity(n),
            dx: Vec::with_capacity(n),
            dy: Vec::with_capacity(n),
            by: Vec::with_capacity(n),
            boxes: Vec::with_capacity(n),
            bbox: [
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ],
            vertices: vertices.to_vec(),
            slabs: None,
        };
        for i in 0..n {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            pp.ax.push(a[0]);
            pp.ay.push(a[1]);
            pp.dx.push(b[0] - a[0]);
            pp.dy.push(b[1] - a[1]);
            pp.by.push(b[1]);
            let e = slack(a, b);
            let bx = [
                a[0].min(b[0]) - e,
                a[0].max(b[0]) + e,
                a[1].min(b[1]) - e,
                a[1].max(b[1]) + e,
            ];
            pp.boxes.push(bx);
            pp.bbox = [
                pp.bbox[0].min(bx[0]),
                pp.bbox[1].max(bx[1]),
                pp.bbox[2].min(bx[2]),
                pp.bbox[3].max(bx[3]),
            ];
        }
        pp.slabs = Slabs::build(vertices, &pp.boxes, pp.bbox);
        pp
    }

    /// The same polygon without the slab decomposition: the flat loop over every edge (the
    /// prepared kernel before the slabs; kept for the benchmark's same-run before/after and for
    /// the fallback the type's docs describe).
    pub fn flat(vertices: &[[f64; 2]]) -> PreparedPolygon {
        let mut pp = PreparedPolygon::new(vertices);
        pp.slabs = None;
        pp
    }

    /// The vertices it was built from.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// Whether the slab kernel is in use (`false`: the flat loop over every edge, for
    /// coordinates beyond 1e100, non-finite vertices or too many edges per slab).
    pub fn is_slabbed(&self) -> bool {
        self.slabs.is_some()
    }

    /// Strictly by the crossing number (no boundary test): whether `p` is inside by the
    /// even-odd rule. Points on the boundary may fall either way.
    #[inline]
    pub fn crossing_parity(&self, p: [f64; 2]) -> bool {
        match &self.slabs {
            Some(sl) => sl.parity(p),
            None => self.flat_parity(p),
        }
    }

    /// The crossing number over every edge (the flat loop).
    #[inline]
    fn flat_parity(&self, p: [f64; 2]) -> bool {
        let mut odd = false;
        for i in 0..self.ax.len() {
            odd ^= crosses(
                self.ax[i], self.ay[i], self.dx[i], self.dy[i], self.by[i], p,
            );
        }
        odd
    }

    /// Point in or on the polygon (the convention on the type).
    #[inline]
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let bb = &self.bbox;
        if !((p[0] >= bb[0]) & (p[0] <= bb[1]) & (p[1] >= bb[2]) & (p[1] <= bb[3])) {
            return false;
        }
        let Some(sl) = &self.slabs else {
            return self.flat_parity(p) || self.on_boundary(p);
        };
        if let Some(inside) = sl.fast(self, p) {
            return inside;
        }
        self.slab_contains(sl, p)
    }

    /// The slab path: every spanning edge's term and near filter, then the on-edge tests.
    #[inline(never)]
    fn slab_contains(&self, sl: &Slabs, p: [f64; 2]) -> bool {
        let s = sl.slab(p[1]);
        let es = sl.spanning(s);
        let (mut odd, mut near) = (false, false);
        for e in es {
            let (ux, uy) = (p[0] - e.ax, p[1] - e.ay);
            let perp = ux * e.dy - uy * e.dx;
            odd ^= perp * e.sgn > 0.0;
            near |= perp.abs() <= e.c0 + e.c1 * (ux.abs() + uy.abs());
        }
        if odd {
            return true;
        }
        if near && self.on_spanning_edge(sl, s, p) {
            return true;
        }
        self.on_touching_edge(sl, s, p)
    }

    /// The on-edge test on slab `s`'s other edges whose box can hold `p` (the band first).
    #[inline(never)]
    fn on_touching_edge(&self, sl: &Slabs, s: usize, p: [f64; 2]) -> bool {
        let band = sl.band[s];
        (p[1] <= band[0] || p[1] >= band[1])
            && sl.touch_edges[sl.touch[s] as usize..sl.touch[s + 1] as usize]
                .iter()
                .any(|&i| self.on_edge_i(i as usize, p))
    }

    /// The on-edge test on slab `s`'s spanning edges that pass the near filter.
    #[cold]
    fn on_spanning_edge(&self, sl: &Slabs, s: usize, p: [f64; 2]) -> bool {
        let idx = &sl.span_index[sl.span[s] as usize..sl.span[s + 1] as usize];
        sl.spanning(s).iter().zip(idx).any(|(e, &i)| {
            let (ux, uy) = (p[0] - e.ax, p[1] - e.ay);
            let perp = ux * e.dy - uy * e.dx;
            perp.abs() <= e.c0 + e.c1 * (ux.abs() + uy.abs()) && self.on_edge_i(i as usize, p)
        })
    }

    /// Edge `i`'s slackened box holds `p` and `p` is on the edge.
    #[inline]
    fn on_edge_i(&self, i: usize, p: [f64; 2]) -> bool {
        let bx = &self.boxes[i];
        let n = self.vertices.len();
        p[0] >= bx[0]
            && p[0] <= bx[1]
            && p[1] >= bx[2]
            && p[1] <= bx[3]
            && on_edge(self.vertices[i], self.vertices[(i + 1) % n], p)
    }

    /// Whether `p` is on an edge or a vertex (the convention's on-edge test, every edge).
    pub fn on_boundary(&self, p: [f64; 2]) -> bool {
        (0..self.boxes.len()).any(|i| self.on_edge_i(i, p))
    }

    /// Distance from `p` to the boundary (every edge; only where a margin is asked for).
    pub fn boundary_distance(&self, p: [f64; 2]) -> f64 {
        let n = self.vertices.len();
        (0..n)
            .map(|i| segment_point_distance(self.vertices[i], self.vertices[(i + 1) % n], p))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Whether the zone applies at time t.
pub fn is_active(zone: &Zone, t: f64) -> bool {
    zone.active.is_none_or(|w| w.contains(t))
}

/// Point in (or on the boundary of) the shape.
pub fn contains(shape: &Shape, p: [f64; 2]) -> bool {
    match shape {
        Shape::Polygon { vertices_m } => polygon_contains(vertices_m, p),
        Shape::Circle { center_m, radius_m } => {
            (p[0] - center_m[0]).hypot(p[1] - center_m[1]) <= *radius_m
        }
    }
}

/// Distance from p to the shape (0 inside or on the boundary).
pub fn distance(shape: &Shape, p: [f64; 2]) -> f64 {
    match shape {
        Shape::Polygon { vertices_m } => {
            if polygon_contains(vertices_m, p) {
                0.0
            } else {
                edges(vertices_m)
                    .map(|e| e.distance_to_local_point(v(p), true))
                    .fold(f64::INFINITY, f64::min)
            }
        }
        Shape::Circle { center_m, radius_m } => {
            ((p[0] - center_m[0]).hypot(p[1] - center_m[1]) - radius_m).max(0.0)
        }
    }
}

/// Signed distance: positive outside (distance to the shape), negative inside (minus the distance
/// to the boundary). A robustness margin for "stay outside".
pub fn signed_distance(shape: &Shape, p: [f64; 2]) -> f64 {
    match shape {
        Shape::Polygon { vertices_m } => {
            let d = edges(vertices_m)
                .map(|e| e.distance_to_local_point(v(p), true))
                .fold(f64::INFINITY, f64::min);
            if polygon_contains(vertices_m, p) {
                -d
            } else {
                d
            }
        }
        Shape::Circle { center_m, radius_m } => {
            (p[0] - center_m[0]).hypot(p[1] - center_m[1]) - radius_m
        }
    }
}

/// Smallest distance between the segment [a, b] and the shape (0 if they meet).
pub fn segment_distance(shape: &Shape, a: [f64; 2], b: [f64; 2]) -> f64 {
    let seg = Segment::new(v(a), v(b));
    match shape {
        Shape::Polygon { vertices_m } => {
            if polygon_contains(vertices_m, a) || polygon_contains(vertices_m, b) {
                return 0.0;
            }
            edges(vertices_m)
                .map(|e| distance_segment_segment(&Pose::IDENTITY, &seg, &e))
                .fold(f64::INFINITY, f64::min)
        }
        Shape::Circle { center_m, radius_m } => {
            (seg.distance_to_local_point(v(*center_m), true) - radius_m).max(0.0)
        }
    }
}

/// Whether the segment [a, b] touches the shape.
pub fn segment_intersects(shape: &Shape, a: [f64; 2], b: [f64; 2]) -> bool {
    segment_distance(shape, a, b) == 0.0
}

/// Point in an active zone.
pub fn point_in_zone(zone: &Zone, p: [f64; 2], t: f64) -> bool {
    is_active(zone, t) && contains(&zone.shape, p)
}

/// Segment meets an active zone.
pub fn segment_intersects_zone(zone: &Zone, a: [f64; 2], b: [f64; 2], t: f64) -> bool {
    is_active(zone, t) && segment_intersects(&zone.shape, a, b)
}

/// Distance to the zone's shape (regardless of activity).
pub fn distance_to_zone(zone: &Zone, p: [f64; 2]) -> f64 {
    distance(&zone.shape, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonconvex_polygon_and_circle() {
        // An L shape.
        let l = Shape::Polygon {
            vertices_m: vec![
                [0.0, 0.0],
                [2.0, 0.0],
                [2.0, 1.0],
                [1.0, 1.0],
                [1.0, 2.0],
                [0.0, 2.0],
            ],
        };
        assert!(contains(&l, [0.5, 0.5]));
        assert!(contains(&l, [0.5, 1.5]));
        assert!(!contains(&l, [1.5, 1.5]));
        assert!(contains(&l, [2.0, 0.5])); // boundary
        assert!((distance(&l, [1.5, 1.5]) - 0.5).abs() < 1e-12);
        assert!((signed_distance(&l, [0.5, 0.5]) + 0.5).abs() < 1e-12);
        assert!(segment_intersects(&l, [1.5, 1.5], [1.5, 0.5]));
        assert!(!segment_intersects(&l, [1.5, 1.5], [3.0, 1.5]));
        // Crossing through without an endpoint inside.
        assert!(segment_intersects(&l, [-1.0, 0.5], [3.0, 0.5]));
        let c = Shape::Circle {
            center_m: [0.0, 0.0],
            radius_m: 1.0,
        };
        assert!(segment_intersects(&c, [-2.0, 0.5], [2.0, 0.5]));
        assert!((segment_distance(&c, [-2.0, 2.0], [2.0, 2.0]) - 1.0).abs() < 1e-12);
    }
}
