//! Point in polygon: `zones::PreparedPolygon` (the y-slab kernel) and `zones::polygon_contains`
//! against a separately written brute force, the exact winding number in integer arithmetic (i128), on polygons
//! with small dyadic vertices where the kernel's floating arithmetic is exact too. The points
//! include every vertex, points on every edge (at quarter fractions), points a quarter-unit off
//! each edge, and a dense lattice over the bounding box. Convention under test: closed polygon,
//! a point on an edge or a vertex is inside. A second check against parry2d's
//! `point_in_poly2d` (a peer implementation) on random non-lattice points off the boundary.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sortie_engine::world::zones::{PreparedPolygon, polygon_contains};

/// Lattice unit: coordinates are multiples of 1/4, so `4 · x` is an integer.
const Q: f64 = 4.0;

fn to_int(p: [f64; 2]) -> [i128; 2] {
    let (x, y) = (p[0] * Q, p[1] * Q);
    assert!(
        x.fract() == 0.0 && y.fract() == 0.0,
        "off the lattice: {p:?}"
    );
    [x as i128, y as i128]
}

/// Twice the signed area of (a, b, p): > 0 when p is left of a → b.
fn is_left(a: [i128; 2], b: [i128; 2], p: [i128; 2]) -> i128 {
    (b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1])
}

fn on_segment(a: [i128; 2], b: [i128; 2], p: [i128; 2]) -> bool {
    is_left(a, b, p) == 0
        && p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// Brute force: on the boundary, or a nonzero winding number (Sunday's upward/downward rule).
fn oracle(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let v: Vec<[i128; 2]> = poly.iter().map(|&q| to_int(q)).collect();
    let p = to_int(p);
    let n = v.len();
    let mut wn = 0i64;
    for i in 0..n {
        let (a, b) = (v[i], v[(i + 1) % n]);
        if on_segment(a, b, p) {
            return true;
        }
        if a[1] <= p[1] {
            if b[1] > p[1] && is_left(a, b, p) > 0 {
                wn += 1;
            }
        } else if b[1] <= p[1] && is_left(a, b, p) < 0 {
            wn -= 1;
        }
    }
    wn != 0
}

/// Proper or touching intersection of two closed segments, exactly.
fn segments_meet(a: [i128; 2], b: [i128; 2], c: [i128; 2], d: [i128; 2]) -> bool {
    let (d1, d2) = (is_left(c, d, a).signum(), is_left(c, d, b).signum());
    let (d3, d4) = (is_left(a, b, c).signum(), is_left(a, b, d).signum());
    (d1 * d2 < 0 && d3 * d4 < 0)
        || on_segment(c, d, a)
        || on_segment(c, d, b)
        || on_segment(a, b, c)
        || on_segment(a, b, d)
}

/// Simple: non-adjacent edges never meet, adjacent ones only at their shared vertex.
fn is_simple(poly: &[[f64; 2]]) -> bool {
    let v: Vec<[i128; 2]> = poly.iter().map(|&q| to_int(q)).collect();
    let n = v.len();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b, c, d) = (v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]);
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                // Share one vertex; they must not overlap beyond it.
                let (shared, other_i, other_j) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                let _ = shared;
                if on_segment(c, d, other_i) || on_segment(a, b, other_j) {
                    return false;
                }
            } else if segments_meet(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

/// `n` lattice vertices at sorted random angles around `c`, each at the distance `radius` draws
/// (retried until the polygon is simple and no two vertices coincide).
fn around(
    rng: &mut ChaCha8Rng,
    n: usize,
    c: [f64; 2],
    mut radius: impl FnMut(&mut ChaCha8Rng) -> f64,
) -> Vec<[f64; 2]> {
    loop {
        let mut ang: Vec<f64> = (0..n)
            .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
            .collect();
        ang.sort_by(f64::total_cmp);
        let poly: Vec<[f64; 2]> = ang
            .iter()
            .map(|&a| {
                let rr = radius(rng);
                [
                    ((c[0] + rr * a.cos()) * Q).round() / Q,
                    ((c[1] + rr * a.sin()) * Q).round() / Q,
                ]
            })
            .collect();
        let mut dedup = poly.clone();
        dedup.dedup();
        if dedup.len() == n && poly[0] != poly[n - 1] && is_simple(&poly) {
            return poly;
        }
    }
}

/// A random star-shaped polygon with `n` lattice vertices around `c`.
fn star(rng: &mut ChaCha8Rng, n: usize, c: [f64; 2], r: f64) -> Vec<[f64; 2]> {
    around(rng, n, c, |rng| rng.random_range(0.2 * r..r))
}

fn fixed_polygons() -> Vec<Vec<[f64; 2]>> {
    vec![
        // L shape (clockwise and counter-clockwise).
        vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ],
        vec![
            [0.0, 2.0],
            [1.0, 2.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [2.0, 0.0],
            [0.0, 0.0],
        ],
        // A comb: horizontal edges at the query ordinates, vertices the ray passes through.
        vec![
            [0.0, 0.0],
            [8.0, 0.0],
            [8.0, 4.0],
            [7.0, 4.0],
            [7.0, 1.0],
            [6.0, 1.0],
            [6.0, 4.0],
            [5.0, 4.0],
            [5.0, 1.0],
            [4.0, 1.0],
            [4.0, 4.0],
            [0.0, 4.0],
        ],
        // A diamond with slanted edges of slope ±3/1 and a spike.
        vec![
            [0.0, -3.0],
            [1.0, 0.0],
            [0.0, 3.0],
            [-1.0, 0.0],
            [-0.25, -0.25],
            [-6.0, -0.25],
        ],
    ]
}

fn points_for(poly: &[[f64; 2]], rng: &mut ChaCha8Rng) -> Vec<[f64; 2]> {
    let n = poly.len();
    let mut pts: Vec<[f64; 2]> = poly.to_vec();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        for k in 1..4 {
            let s = f64::from(k) / 4.0;
            let m = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
            // On the edge only when the lattice holds it.
            if (m[0] * Q).fract() == 0.0 && (m[1] * Q).fract() == 0.0 {
                pts.push(m);
            }
            let m = [(m[0] * Q).round() / Q, (m[1] * Q).round() / Q];
            for (ox, oy) in [(0.25, 0.0), (-0.25, 0.0), (0.0, 0.25), (0.0, -0.25)] {
                pts.push([m[0] + ox, m[1] + oy]);
            }
        }
    }
    let (x0, x1) = poly
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| {
            (l.min(q[0]), h.max(q[0]))
        });
    let (y0, y1) = poly
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| {
            (l.min(q[1]), h.max(q[1]))
        });
    for _ in 0..4000 {
        pts.push([
            (rng.random_range(x0 - 1.0..x1 + 1.0) * Q).round() / Q,
            (rng.random_range(y0 - 1.0..y1 + 1.0) * Q).round() / Q,
        ]);
    }
    pts
}

#[track_caller]
fn check(poly: &[[f64; 2]], pts: &[[f64; 2]]) -> (usize, usize) {
    let prep = PreparedPolygon::new(poly);
    assert!(prep.is_slabbed());
    let mut counts = (0, 0);
    for &p in pts {
        let want = oracle(poly, p);
        assert_eq!(prep.contains(p), want, "prepared at {p:?} in {poly:?}");
        assert_eq!(
            polygon_contains(poly, p),
            want,
            "unprepared at {p:?} in {poly:?}"
        );
        if want {
            counts.0 += 1;
        } else {
            counts.1 += 1;
        }
    }
    counts
}

#[test]
fn forall_lattice_point_p_contains_is_the_exact_winding_number_with_a_closed_boundary() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut polys = fixed_polygons();
    for &(n, r) in &[
        (3, 20.0),
        (5, 50.0),
        (20, 400.0),
        (20, 2000.0),
        (40, 1000.0),
    ] {
        for _ in 0..3 {
            let c = [
                rng.random_range(-500.0..500.0f64).round(),
                rng.random_range(-500.0..500.0f64).round(),
            ];
            polys.push(star(&mut rng, n, c, r));
        }
    }
    let (mut inside, mut outside, mut on) = (0, 0, 0);
    for poly in &polys {
        assert!(is_simple(poly), "{poly:?}");
        let pts = points_for(poly, &mut rng);
        let v: Vec<[i128; 2]> = poly.iter().map(|&q| to_int(q)).collect();
        on += pts
            .iter()
            .filter(|&&p| (0..v.len()).any(|i| on_segment(v[i], v[(i + 1) % v.len()], to_int(p))))
            .count();
        let (i, o) = check(poly, &pts);
        inside += i;
        outside += o;
    }
    // The sample exercises all three cases in numbers.
    assert!(
        inside > 5000 && outside > 5000 && on > 1000,
        "{inside} {outside} {on}"
    );
}

#[test]
fn forall_random_point_off_the_boundary_contains_matches_parry() {
    use parry2d_f64::math::Vector2;
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for _ in 0..20 {
        let c = [
            rng.random_range(-1e4..1e4f64),
            rng.random_range(-1e4..1e4f64),
        ];
        let poly = star(&mut rng, 20, [c[0].round(), c[1].round()], 3000.0);
        let prep = PreparedPolygon::new(&poly);
        let pv: Vec<Vector2> = poly.iter().map(|q| Vector2::new(q[0], q[1])).collect();
        for _ in 0..5000 {
            let p = [
                c[0] + rng.random_range(-3500.0..3500.0),
                c[1] + rng.random_range(-3500.0..3500.0),
            ];
            assert!(!prep.on_boundary(p));
            let peer = parry2d_f64::utils::point_in_poly2d(Vector2::new(p[0], p[1]), &pv);
            assert_eq!(prep.contains(p), peer, "{p:?}");
            assert_eq!(polygon_contains(&poly, p), peer, "{p:?}");
            assert_eq!(prep.crossing_parity(p), peer, "{p:?}");
        }
    }
}

/// A convex polygon: `n` lattice points at sorted angles on a circle (rounding to the lattice
/// can dent it).
fn convex(rng: &mut ChaCha8Rng, n: usize, c: [f64; 2], r: f64) -> Vec<[f64; 2]> {
    around(rng, n, c, |_| r)
}

/// A comb: a base bar and `k` teeth of random widths, gaps and heights (heights from a few
/// values, so many horizontal edges share an ordinate and many vertical edges span one slab).
fn comb(rng: &mut ChaCha8Rng, k: usize) -> Vec<[f64; 2]> {
    let heights = [2.0, 3.0, 3.5, 5.0, 5.25];
    let mut top = Vec::new();
    let mut x = 0.0;
    for _ in 0..k {
        let w = f64::from(rng.random_range(1..4u32)) * 0.25;
        let h = heights[rng.random_range(0..heights.len())];
        top.push([x, h]);
        top.push([x + w, h]);
        x += w;
        let gap = f64::from(rng.random_range(1..5u32)) * 0.25;
        top.push([x, 1.0]);
        top.push([x + gap, 1.0]);
        x += gap;
    }
    // Base left to right, up the right end, teeth from right to left (counter-clockwise).
    let mut poly = vec![[0.0, 0.0], [x, 0.0]];
    poly.extend(top.iter().rev());
    poly.dedup();
    poly
}

/// An x-monotone polygon whose upper chain zigzags (a horizontal line crosses it up to `k`
/// times: many edges per slab), ordinates from a small set so that horizontal edges and
/// repeated vertex ordinates occur, vertical edges where both chains share an abscissa.
fn zigzag(rng: &mut ChaCha8Rng, k: usize) -> Vec<[f64; 2]> {
    let mut xs: Vec<f64> = (0..k)
        .map(|_| f64::from(rng.random_range(0..200u32)) * 0.25)
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.len() < 2 {
        xs.push(xs[0] + 0.25);
    }
    let up: Vec<[f64; 2]> = xs
        .iter()
        .map(|&x| [x, f64::from(rng.random_range(1..12u32)) * 0.5])
        .collect();
    let lo: Vec<[f64; 2]> = xs
        .iter()
        .map(|&x| [x, -f64::from(rng.random_range(0..6u32)) * 0.5])
        .collect();
    let mut poly = lo;
    poly.extend(up.iter().rev());
    // Collinear runs are fine; drop exact repeats.
    poly.dedup();
    poly
}

/// Extra points for the slab kernel's edge cases: every lattice point on each edge (up to 16
/// per edge, evenly spread), and points on the horizontal lines through each vertex (slab
/// boundaries) at random abscissae and a quarter either side of the vertex.
fn boundary_points(poly: &[[f64; 2]], rng: &mut ChaCha8Rng) -> Vec<[f64; 2]> {
    let n = poly.len();
    let mut pts = Vec::new();
    let (x0, x1) = poly
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| {
            (l.min(q[0]), h.max(q[0]))
        });
    for i in 0..n {
        let (a, b) = (to_int(poly[i]), to_int(poly[(i + 1) % n]));
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let g = gcd(dx.unsigned_abs(), dy.unsigned_abs()).max(1) as i128;
        let step = (g / 16).max(1);
        let mut k = 0;
        while k <= g {
            pts.push([
                (a[0] + k * dx / g) as f64 / Q,
                (a[1] + k * dy / g) as f64 / Q,
            ]);
            k += step;
        }
        let v = poly[i];
        for ox in [-0.25, 0.25] {
            pts.push([v[0] + ox, v[1]]);
        }
        for _ in 0..8 {
            pts.push([(rng.random_range(x0 - 1.0..x1 + 1.0) * Q).round() / Q, v[1]]);
        }
    }
    pts
}

fn gcd(a: u128, b: u128) -> u128 {
    if b == 0 { a } else { gcd(b, a % b) }
}

use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Random simple polygons of four families (convex, star, comb, zigzag), either
    /// orientation, against the exact integer winding number on lattice points: every vertex,
    /// every lattice point on the edges, points on the slab boundaries and a dense random set.
    #[test]
    fn forall_random_simple_polygon_the_slab_kernel_is_the_exact_winding_number(
        family in 0..4usize,
        size in 3..48usize,
        reverse in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let c = [
            f64::from(rng.random_range(-400..400i32)),
            f64::from(rng.random_range(-400..400i32)),
        ];
        let mut poly = match family {
            0 => convex(&mut rng, size, c, 8.0 * size as f64),
            1 => star(&mut rng, size, c, 10.0 * size as f64),
            2 => comb(&mut rng, size / 3 + 1),
            _ => zigzag(&mut rng, size + 2),
        };
        if reverse {
            poly.reverse();
        }
        prop_assert!(is_simple(&poly), "{poly:?}");
        let prep = PreparedPolygon::new(&poly);
        prop_assert!(prep.is_slabbed());
        let mut pts = points_for(&poly, &mut rng);
        pts.extend(boundary_points(&poly, &mut rng));
        for &p in &pts {
            let want = oracle(&poly, p);
            prop_assert_eq!(prep.contains(p), want, "{:?} in {:?}", p, poly);
        }
    }
}

/// No output change on points the lattice oracle cannot reach: non-dyadic polygons (the
/// benchmark's star, a rotated comb, far from the origin) and points rounded onto or a few ulps
/// off each edge (`a + t (b − a)` for random `t`, so the rounded distance or cross product is 0
/// for some and not others), vertices, and points near them. The reference is
/// [`polygon_contains`], the unprepared flat kernel the slabs replace (`PreparedPolygon`'s
/// documented contract is to answer as it does bit for bit); the parity alone is checked
/// against `PreparedPolygon::flat`.
#[test]
fn forall_near_boundary_float_point_the_slab_kernel_answers_as_the_flat_kernel() {
    let mut rng = ChaCha8Rng::seed_from_u64(1616);
    let mut polys: Vec<Vec<[f64; 2]>> = Vec::new();
    for &(off, scale) in &[(0.0, 1.0), (3.7e5, 1.0), (-1.2e6, 0.01), (0.0, 1e-6)] {
        polys.push(
            (0..20)
                .map(|i| {
                    let a = std::f64::consts::TAU * f64::from(i) / 20.0;
                    let r = if i % 2 == 0 { 2_500.0 } else { 1_000.0 } * scale;
                    [off + r * a.cos(), off + r * a.sin()]
                })
                .collect(),
        );
        let (s, co) = (0.3f64.sin(), 0.3f64.cos());
        polys.push(
            comb(&mut rng, 12)
                .iter()
                .map(|q| {
                    let (x, y) = (q[0] * 100.0 * scale, q[1] * 100.0 * scale);
                    [off + co * x - s * y, off + s * x + co * y]
                })
                .collect(),
        );
        // Unrotated too: exactly horizontal edges with non-dyadic ordinates.
        polys.push(
            comb(&mut rng, 12)
                .iter()
                .map(|q| [off + q[0] * 0.1 * scale, off + q[1] * 0.1 * scale])
                .collect(),
        );
    }
    let (mut on, mut total) = (0usize, 0usize);
    for poly in &polys {
        let prep = PreparedPolygon::new(poly);
        let flat = PreparedPolygon::flat(poly);
        assert!(prep.is_slabbed());
        let n = poly.len();
        let mut pts: Vec<[f64; 2]> = poly.clone();
        for i in 0..n {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            for _ in 0..200 {
                let t: f64 = rng.random_range(0.0..1.0);
                let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                pts.push(p);
                let k = rng.random_range(1..4) as f64;
                let (ex, ey) = (f64::EPSILON * p[0].abs(), f64::EPSILON * p[1].abs());
                pts.push([p[0] + k * ex, p[1]]);
                pts.push([p[0], p[1] - k * ey]);
                pts.push([p[0] - k * ex, p[1] + k * ey]);
            }
            for d in [1e-9, 1e-12, 1e-15] {
                let v = poly[i];
                let e = d * (v[0].abs() + v[1].abs() + 1.0);
                pts.extend([
                    [v[0] + e, v[1]],
                    [v[0] - e, v[1]],
                    [v[0], v[1] + e],
                    [v[0], v[1] - e],
                ]);
            }
        }
        for &p in &pts {
            let want = polygon_contains(poly, p);
            assert_eq!(prep.contains(p), want, "{p:?} in {poly:?}");
            assert_eq!(prep.crossing_parity(p), flat.crossing_parity(p), "{p:?}");
            if want && !flat.crossing_parity(p) {
                on += 1;
            }
            total += 1;
        }
    }
    // The sample reaches the on-edge test (inside only by it) in numbers.
    assert!(on > 2000 && total > 100_000, "{on} of {total}");
}

/// The fallback: vertices beyond 1e100 (or a non-finite one) get the flat loop, same answers.
#[test]
fn huge_or_non_finite_vertices_take_the_flat_loop() {
    let big: Vec<[f64; 2]> = fixed_polygons()[2]
        .iter()
        .map(|q| [q[0] * 1e120, q[1] * 1e120])
        .collect();
    let prep = PreparedPolygon::new(&big);
    assert!(!prep.is_slabbed());
    for p in [
        [0.5e120, 0.5e120],
        [4.5e120, 2.0e120],
        [4.5e120, 1.0e120],
        [9e120, 1.0e120],
    ] {
        assert_eq!(prep.contains(p), polygon_contains(&big, p), "{p:?}");
    }
    assert!(prep.contains([0.5e120, 0.5e120]) && !prep.contains([4.5e120, 2.0e120]));
    let nan = vec![[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]];
    assert!(!PreparedPolygon::new(&nan).is_slabbed());
}
