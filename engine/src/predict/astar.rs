//! Improved 3-D A* with the weighted heuristic and jump expansion ([B] §2.2, §1.10.2).
//!
//! - f(n) = g(n) + h(n), B-(2); h = w1·h1 + w2·h2 + w3·h3 (Euclidean, Manhattan, Chebyshev),
//!   B-(3), everything in metres (B-2c). With the case's anisotropic voxels the heuristic may
//!   overestimate by ≈ 1.5 % (B-2b), so the path is near-optimal, not optimal.
//! - 26-connectivity; edge cost = the Euclidean length of the jump in metres (§1.10.2
//!   resolution). A diagonal move may not cut a corner: every voxel of the unit cube it crosses
//!   (each sub-move of its non-zero components) must be navigable (B-2d "check each jump segment
//!   for collisions").
//! - **Jump expansion** with the B-2d semantics: from the popped node, in each of the 26
//!   directions, step through navigable voxels only and stop at (i) the last voxel before an
//!   obstacle or the grid edge, (ii) the goal, (iii) the goal's row/column/plane (a coordinate
//!   that is changing reaches the goal's value), or (iv) a voxel whose 3 × 3 × 3 obstacle pattern
//!   differs from the previous voxel's — a conservative superset of JPS's forced-neighbour
//!   points (it also stops where the local obstacle geometry merely changes). In open air (all
//!   26 neighbours free, tested with one lookup of the column's 3 × 3 floor maximum) a ray runs
//!   on without computing the pattern.
//! - Determinism: a binary heap keyed by (f as ordered bits, node index); ties go to the lower
//!   index. g values strictly improve to update a node; closed nodes are not reopened.
//! - State: `Vec<f64>` g, `Vec<u32>` parents and a closed bitmap over the voxels (≈ 125 MB for
//!   the 10⁷-voxel case grid); the obstacle field is the column floors of [`TerrainGrid`].

use super::terrain::TerrainGrid;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The 26 neighbour offsets, in a fixed order (z outermost).
pub const DIRS: [[i64; 3]; 26] = {
    let mut d = [[0i64; 3]; 26];
    let mut n = 0;
    let mut dz = -1;
    while dz <= 1 {
        let mut dy = -1;
        while dy <= 1 {
            let mut dx = -1;
            while dx <= 1 {
                if dx != 0 || dy != 0 || dz != 0 {
                    d[n] = [dx, dy, dz];
                    n += 1;
                }
                dx += 1;
            }
            dy += 1;
        }
        dz += 1;
    }
    d
};

/// What the search found.
#[derive(Debug, Clone, PartialEq)]
pub struct AStarPath {
    /// Every voxel of the path from start to goal (jumps expanded into unit steps).
    pub voxels: Vec<[u32; 3]>,
    /// Number of jump points (path nodes before expansion), start and goal included.
    pub jump_points: usize,
    /// Nodes popped and expanded.
    pub expanded: u64,
    /// Heap pushes.
    pub pushed: u64,
    /// g(goal), m.
    pub cost_m: f64,
}

struct Search<'a> {
    tg: &'a TerrainGrid,
    nx: i64,
    ny: i64,
    nz: i64,
    goal: [i64; 3],
    jump: bool,
}

impl Search<'_> {
    #[inline]
    fn inside(&self, c: [i64; 3]) -> bool {
        c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < self.nx && c[1] < self.ny && c[2] < self.nz
    }
    #[inline]
    fn free(&self, c: [i64; 3]) -> bool {
        self.inside(c) && self.tg.free(c[0] as usize, c[1] as usize, c[2] as usize)
    }
    /// All 26 neighbours of `c` navigable.
    #[inline]
    fn open_air(&self, c: [i64; 3]) -> bool {
        c[2] >= 1
            && c[2] + 1 < self.nz
            && (self.tg.floor_max3[(c[1] * self.nx + c[0]) as usize] as i64) < c[2]
    }
    /// The 3 × 3 × 3 obstacle pattern of `c` (0 exactly in open air): per column the number of
    /// blocked layers among k − 1, k, k + 1 from below (2 bits), plus the grid's top.
    fn pattern(&self, c: [i64; 3]) -> u32 {
        if self.open_air(c) {
            return 0;
        }
        let lowest = c[2] - 1;
        let mut pat = 0u32;
        let mut shift = 0;
        for dj in -1..=1 {
            for di in -1..=1 {
                let (a, b) = (c[0] + di, c[1] + dj);
                let floor = if a < 0 || b < 0 || a >= self.nx || b >= self.ny {
                    self.nz
                } else {
                    self.tg.floor[(b * self.nx + a) as usize] as i64
                };
                pat |= ((floor - lowest).clamp(0, 3) as u32) << shift;
                shift += 2;
            }
        }
        if c[2] + 1 >= self.nz {
            pat |= 1 << 18;
        }
        pat
    }
    /// A unit move `c → c + d` is collision-free: the target and every corner voxel it crosses.
    #[inline]
    fn move_ok(&self, c: [i64; 3], d: [i64; 3]) -> bool {
        let n = [c[0] + d[0], c[1] + d[1], c[2] + d[2]];
        if !self.inside(n) {
            return false;
        }
        if self.open_air(c) {
            return true;
        }
        if !self.free(n) {
            return false;
        }
        for mask in 1..7u8 {
            let sub = [
                if mask & 1 != 0 { d[0] } else { 0 },
                if mask & 2 != 0 { d[1] } else { 0 },
                if mask & 4 != 0 { d[2] } else { 0 },
            ];
            if sub == d || sub == [0, 0, 0] {
                continue;
            }
            if !self.free([c[0] + sub[0], c[1] + sub[1], c[2] + sub[2]]) {
                return false;
            }
        }
        true
    }
    /// Jump from `c` along `d`: the successor and the number of unit steps, if any.
    fn ray(&self, c: [i64; 3], d: [i64; 3]) -> Option<([i64; 3], u32)> {
        let mut cur = c;
        let mut steps = 0u32;
        let mut prev_pat = self.pattern(c);
        loop {
            if !self.move_ok(cur, d) {
                break;
            }
            cur = [cur[0] + d[0], cur[1] + d[1], cur[2] + d[2]];
            steps += 1;
            if !self.jump || cur == self.goal {
                break;
            }
            let g = self.goal;
            if (d[0] != 0 && cur[0] == g[0])
                || (d[1] != 0 && cur[1] == g[1])
                || (d[2] != 0 && cur[2] == g[2])
            {
                break;
            }
            let pat = self.pattern(cur);
            if pat != prev_pat {
                break;
            }
            prev_pat = pat;
        }
        (steps > 0).then_some((cur, steps))
    }
}

/// Search from `start` to `goal` (voxel indices). `jump = false` gives the plain A* (unit
/// steps) for comparison (§4.9 claim 64). `None` when the goal is unreachable.
pub fn search(
    tg: &TerrainGrid,
    start: [u32; 3],
    goal: [u32; 3],
    weights: [f64; 3],
    jump: bool,
) -> Option<AStarPath> {
    let g = &tg.grid;
    let (nx, ny, nz) = (g.nx as i64, g.ny as i64, g.nz as i64);
    let s = Search {
        tg,
        nx,
        ny,
        nz,
        goal: goal.map(i64::from),
        jump,
    };
    let start_c = start.map(i64::from);
    if !s.free(start_c) || !s.free(s.goal) {
        return None;
    }
    let idx = |c: [i64; 3]| ((c[2] * ny + c[1]) * nx + c[0]) as usize;
    let coord = |n: usize| {
        let n = n as i64;
        [n % nx, (n / nx) % ny, n / (nx * ny)]
    };
    let (dxm, dym, dzm) = (g.dx_m, g.dy_m, g.dz_m);
    let step_len: Vec<f64> = DIRS
        .iter()
        .map(|d| {
            ((d[0] as f64 * dxm).powi(2)
                + (d[1] as f64 * dym).powi(2)
                + (d[2] as f64 * dzm).powi(2))
            .sqrt()
        })
        .collect();
    let [w1, w2, w3] = weights;
    let goal_c = s.goal;
    let h = |c: [i64; 3]| {
        let a = ((c[0] - goal_c[0]).abs() as f64) * dxm;
        let b = ((c[1] - goal_c[1]).abs() as f64) * dym;
        let e = ((c[2] - goal_c[2]).abs() as f64) * dzm;
        w1 * (a * a + b * b + e * e).sqrt() + w2 * (a + b + e) + w3 * a.max(b).max(e)
    };
    let n = (nx * ny * nz) as usize;
    let mut gs = vec![f64::INFINITY; n];
    let mut parent = vec![u32::MAX; n];
    let mut closed = vec![0u64; n.div_ceil(64)];
    let mut heap: BinaryHeap<Reverse<(u64, u32)>> = BinaryHeap::new();
    let si = idx(start_c);
    let gi = idx(goal_c);
    gs[si] = 0.0;
    heap.push(Reverse((h(start_c).to_bits(), si as u32)));
    let (mut expanded, mut pushed) = (0u64, 1u64);
    let mut found = false;
    while let Some(Reverse((_, ci))) = heap.pop() {
        let ci = ci as usize;
        if closed[ci / 64] >> (ci % 64) & 1 == 1 {
            continue;
        }
        closed[ci / 64] |= 1 << (ci % 64);
        if ci == gi {
            found = true;
            break;
        }
        expanded += 1;
        let c = coord(ci);
        let gc = gs[ci];
        for (k, d) in DIRS.iter().enumerate() {
            let Some((nc, steps)) = s.ray(c, *d) else {
                continue;
            };
            let ni = idx(nc);
            if closed[ni / 64] >> (ni % 64) & 1 == 1 {
                continue;
            }
            let ng = gc + steps as f64 * step_len[k];
            if ng < gs[ni] {
                gs[ni] = ng;
                parent[ni] = ci as u32;
                heap.push(Reverse(((ng + h(nc)).to_bits(), ni as u32)));
                pushed += 1;
            }
        }
    }
    if !found {
        return None;
    }
    let mut jumps = vec![gi];
    while *jumps.last()? != si {
        let p = parent[*jumps.last()?];
        if p == u32::MAX {
            return None;
        }
        jumps.push(p as usize);
    }
    jumps.reverse();
    let mut voxels = vec![coord(si).map(|v| v as u32)];
    for w in jumps.windows(2) {
        let (a, b) = (coord(w[0]), coord(w[1]));
        let delta = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let steps = delta.iter().map(|v| v.abs()).max().unwrap_or(0);
        let d = delta.map(i64::signum);
        for t in 1..=steps {
            voxels.push([
                (a[0] + t * d[0]) as u32,
                (a[1] + t * d[1]) as u32,
                (a[2] + t * d[2]) as u32,
            ]);
        }
    }
    Some(AStarPath {
        voxels,
        jump_points: jumps.len(),
        expanded,
        pushed,
        cost_m: gs[gi],
    })
}
