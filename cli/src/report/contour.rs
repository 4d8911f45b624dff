//! Marching squares: the level set `f = level` of a grid of samples, as polylines.
//!
//! The grid is [`sortie_engine::world::ptem::Ptem::grid`]'s: `nx × ny` cell centres, row-major,
//! row j at y = y_min + (j + ½)·dy. A contour vertex lies on the segment between two
//! neighbouring samples on opposite sides of the level, placed by linear interpolation of the two
//! values; so the true crossing is on the same segment, within the interpolation error (tested
//! against the engine's pointwise value by bisection in `cli/tests/report`). Saddle cells are
//! resolved by the mean of their four corners. Segments are chained through the grid edges they
//! share, so every polyline is in a fixed order: the same grid gives the same bytes.

use std::collections::BTreeMap;

/// The sample lattice of a grid.
#[derive(Debug, Clone, Copy)]
pub struct Lattice {
    pub x0: f64,
    pub y0: f64,
    pub dx: f64,
    pub dy: f64,
    pub nx: usize,
    pub ny: usize,
}

impl Lattice {
    /// The cell centres of `area` cut into `nx × ny` cells (the layout of `Ptem::grid`).
    pub fn of_area(area: &sortie_engine::plan::Area, nx: usize, ny: usize) -> Lattice {
        let dx = (area.x_max_m - area.x_min_m) / nx as f64;
        let dy = (area.y_max_m - area.y_min_m) / ny as f64;
        Lattice {
            x0: area.x_min_m + 0.5 * dx,
            y0: area.y_min_m + 0.5 * dy,
            dx,
            dy,
            nx,
            ny,
        }
    }
    fn node(&self, i: usize, j: usize) -> [f64; 2] {
        [self.x0 + i as f64 * self.dx, self.y0 + j as f64 * self.dy]
    }
}

/// An edge of the lattice: (i, j, horizontal) joins node (i, j) to (i+1, j) or (i, j+1).
type Edge = (usize, usize, bool);

/// The polylines of `values == level` (values row-major on `lat`), in metres. Closed loops end
/// on their first point.
pub fn contour(values: &[f64], lat: &Lattice, level: f64) -> Vec<Vec<[f64; 2]>> {
    let (nx, ny) = (lat.nx, lat.ny);
    if nx < 2 || ny < 2 || values.len() != nx * ny || !level.is_finite() {
        return Vec::new();
    }
    let v = |i: usize, j: usize| values[j * nx + i];
    let above = |i: usize, j: usize| v(i, j) >= level;
    let point = |e: Edge| -> [f64; 2] {
        let (i, j, h) = e;
        let (i2, j2) = if h { (i + 1, j) } else { (i, j + 1) };
        let (a, b) = (v(i, j), v(i2, j2));
        let s = if b != a {
            ((level - a) / (b - a)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let (p, q) = (lat.node(i, j), lat.node(i2, j2));
        [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])]
    };
    let mut segs: Vec<(Edge, Edge)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            // Corners counter-clockwise from bottom-left: (i,j) (i+1,j) (i+1,j+1) (i,j+1).
            let c = [
                above(i, j),
                above(i + 1, j),
                above(i + 1, j + 1),
                above(i, j + 1),
            ];
            let bottom: Edge = (i, j, true);
            let right: Edge = (i + 1, j, false);
            let top: Edge = (i, j + 1, true);
            let left: Edge = (i, j, false);
            let code = c
                .iter()
                .enumerate()
                .fold(0u8, |acc, (k, &b)| acc | ((b as u8) << k));
            match code {
                0 | 15 => {}
                1 | 14 => segs.push((left, bottom)),
                2 | 13 => segs.push((bottom, right)),
                3 | 12 => segs.push((left, right)),
                4 | 11 => segs.push((right, top)),
                6 | 9 => segs.push((bottom, top)),
                7 | 8 => segs.push((left, top)),
                5 | 10 => {
                    let mean = 0.25 * (v(i, j) + v(i + 1, j) + v(i + 1, j + 1) + v(i, j + 1));
                    let centre_above = mean >= level;
                    // code 5: bottom-left and top-right above.
                    if (code == 5) == centre_above {
                        // The above corners are joined through the centre.
                        segs.push((left, top));
                        segs.push((bottom, right));
                    } else {
                        segs.push((left, bottom));
                        segs.push((right, top));
                    }
                }
                _ => unreachable!(),
            }
        }
    }
    // Chain segments through shared edges (each edge is in at most two segments).
    let mut by_edge: BTreeMap<Edge, Vec<usize>> = BTreeMap::new();
    for (k, (a, b)) in segs.iter().enumerate() {
        by_edge.entry(*a).or_default().push(k);
        by_edge.entry(*b).or_default().push(k);
    }
    let mut used = vec![false; segs.len()];
    let mut lines = Vec::new();
    let other = |k: usize, e: Edge| if segs[k].0 == e { segs[k].1 } else { segs[k].0 };
    let next = |e: Edge, used: &[bool]| by_edge[&e].iter().copied().find(|&k| !used[k]);
    // Open chains first (start at an edge with one segment), then the loops.
    let mut starts: Vec<(Edge, usize)> = by_edge
        .iter()
        .filter(|(_, ks)| ks.len() == 1)
        .map(|(e, ks)| (*e, ks[0]))
        .collect();
    starts.extend(segs.iter().enumerate().map(|(k, s)| (s.0, k)));
    for (start, k0) in starts {
        if used[k0] {
            continue;
        }
        let mut edges = vec![start];
        let mut k = k0;
        loop {
            used[k] = true;
            let e = other(k, *edges.last().unwrap());
            edges.push(e);
            match next(e, &used) {
                Some(k2) => k = k2,
                None => break,
            }
        }
        lines.push(edges.into_iter().map(point).collect());
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cone f = r has the circle r = level as its contour: every vertex is on an edge whose
    /// linear interpolation of r is exact to within the cone's curvature across one cell.
    #[test]
    fn the_contour_of_a_cone_is_a_closed_circle() {
        let lat = Lattice {
            x0: -10.0,
            y0: -10.0,
            dx: 0.5,
            dy: 0.5,
            nx: 41,
            ny: 41,
        };
        let mut vals = Vec::new();
        for j in 0..41 {
            for i in 0..41 {
                let p = lat.node(i, j);
                vals.push(p[0].hypot(p[1]));
            }
        }
        let lines = contour(&vals, &lat, 6.3);
        assert_eq!(lines.len(), 1, "one closed loop");
        let l = &lines[0];
        assert_eq!(l.first(), l.last(), "closed");
        for p in l {
            // The chord error of interpolating r along a 0.5-long edge at radius 6.3:
            // at most 0.5²/(8·6.3) = 0.005.
            assert!((p[0].hypot(p[1]) - 6.3).abs() < 0.005, "{p:?}");
        }
        // Every lattice edge the circle crosses appears once: count crossings directly.
        let mut crossings = 0;
        for j in 0..41 {
            for i in 0..41 {
                let a = vals[j * 41 + i] >= 6.3;
                if i + 1 < 41 && a != (vals[j * 41 + i + 1] >= 6.3) {
                    crossings += 1;
                }
                if j + 1 < 41 && a != (vals[(j + 1) * 41 + i] >= 6.3) {
                    crossings += 1;
                }
            }
        }
        assert_eq!(l.len() - 1, crossings);
    }

    #[test]
    fn an_open_contour_ends_on_the_grid_border() {
        let lat = Lattice {
            x0: 0.0,
            y0: 0.0,
            dx: 1.0,
            dy: 1.0,
            nx: 5,
            ny: 4,
        };
        let vals: Vec<f64> = (0..20).map(|k| (k % 5) as f64).collect(); // f = x
        let lines = contour(&vals, &lat, 2.5);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].len(), 4);
        assert!(lines[0].iter().all(|p| (p[0] - 2.5).abs() < 1e-12));
    }
}
