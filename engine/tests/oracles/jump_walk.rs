//! The oracle of the improved A*'s jump expansion (issue 16): the search as first written,
//! every ray walked voxel by voxel with the B-2d stops (`predict::astar`'s module doc), no skips.
//! `engine/tests/predict.rs` checks `astar::search` against it node for node; it shares only the
//! [`TerrainGrid`] (its `floor` and `floor_max3`) with the code under test.
#![allow(dead_code)]

use sortie_engine::predict::astar::{AStarPath, DIRS};
use sortie_engine::predict::terrain::TerrainGrid;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

struct Walk<'a> {
    tg: &'a TerrainGrid,
    n: [i64; 3],
    goal: [i64; 3],
    jump: bool,
}

impl Walk<'_> {
    fn inside(&self, c: [i64; 3]) -> bool {
        (0..3).all(|a| c[a] >= 0 && c[a] < self.n[a])
    }
    fn floor(&self, a: i64, b: i64) -> i64 {
        if a < 0 || b < 0 || a >= self.n[0] || b >= self.n[1] {
            self.n[2]
        } else {
            self.tg.floor[(b * self.n[0] + a) as usize] as i64
        }
    }
    fn free(&self, c: [i64; 3]) -> bool {
        self.inside(c) && c[2] >= self.floor(c[0], c[1])
    }
    /// All 26 neighbours inside the grid and navigable, by looking at each of them.
    fn open_air(&self, c: [i64; 3]) -> bool {
        DIRS.iter()
            .all(|d| self.free([c[0] + d[0], c[1] + d[1], c[2] + d[2]]))
    }
    fn pattern(&self, c: [i64; 3]) -> u32 {
        if self.open_air(c) {
            return 0;
        }
        let mut pat = 0u32;
        let mut shift = 0;
        for dj in -1..=1 {
            for di in -1..=1 {
                let f = self.floor(c[0] + di, c[1] + dj);
                pat |= ((f - (c[2] - 1)).clamp(0, 3) as u32) << shift;
                shift += 2;
            }
        }
        if c[2] + 1 >= self.n[2] {
            pat |= 1 << 18;
        }
        pat
    }
    fn move_ok(&self, c: [i64; 3], d: [i64; 3]) -> bool {
        let t = [c[0] + d[0], c[1] + d[1], c[2] + d[2]];
        if !self.free(t) {
            return false;
        }
        (1..7u8).all(|mask| {
            let sub: [i64; 3] = std::array::from_fn(|a| if mask >> a & 1 != 0 { d[a] } else { 0 });
            self.free([c[0] + sub[0], c[1] + sub[1], c[2] + sub[2]])
        })
    }
    fn ray(&self, c: [i64; 3], d: [i64; 3]) -> Option<([i64; 3], u32)> {
        let (mut cur, mut steps) = (c, 0u32);
        let pat0 = self.pattern(c);
        while self.move_ok(cur, d) {
            cur = [cur[0] + d[0], cur[1] + d[1], cur[2] + d[2]];
            steps += 1;
            let on_goal_plane = (0..3).any(|a| d[a] != 0 && cur[a] == self.goal[a]);
            if !self.jump || on_goal_plane || self.pattern(cur) != pat0 {
                break;
            }
        }
        (steps > 0).then_some((cur, steps))
    }
}

/// The search of `astar::search`, with walked rays.
pub fn search(
    tg: &TerrainGrid,
    start: [u32; 3],
    goal: [u32; 3],
    weights: [f64; 3],
    jump: bool,
) -> Option<AStarPath> {
    let g = &tg.grid;
    let n = [g.nx as i64, g.ny as i64, g.nz as i64];
    let w = Walk {
        tg,
        n,
        goal: goal.map(i64::from),
        jump,
    };
    let start = start.map(i64::from);
    if !w.free(start) || !w.free(w.goal) {
        return None;
    }
    let idx = |c: [i64; 3]| ((c[2] * n[1] + c[1]) * n[0] + c[0]) as usize;
    let coord = |i: usize| {
        let i = i as i64;
        [i % n[0], (i / n[0]) % n[1], i / (n[0] * n[1])]
    };
    let len = |d: [i64; 3]| {
        ((d[0] as f64 * g.dx_m).powi(2)
            + (d[1] as f64 * g.dy_m).powi(2)
            + (d[2] as f64 * g.dz_m).powi(2))
        .sqrt()
    };
    let h = |c: [i64; 3]| {
        let a = ((c[0] - w.goal[0]).abs() as f64) * g.dx_m;
        let b = ((c[1] - w.goal[1]).abs() as f64) * g.dy_m;
        let e = ((c[2] - w.goal[2]).abs() as f64) * g.dz_m;
        weights[0] * (a * a + b * b + e * e).sqrt()
            + weights[1] * (a + b + e)
            + weights[2] * a.max(b).max(e)
    };
    let total = (n[0] * n[1] * n[2]) as usize;
    let mut gs = vec![f64::INFINITY; total];
    let mut parent = vec![usize::MAX; total];
    let mut closed = vec![false; total];
    let mut heap = BinaryHeap::new();
    let (si, gi) = (idx(start), idx(w.goal));
    gs[si] = 0.0;
    heap.push(Reverse((h(start).to_bits(), si)));
    let (mut expanded, mut pushed) = (0u64, 1u64);
    let mut found = false;
    while let Some(Reverse((_, ci))) = heap.pop() {
        if closed[ci] {
            continue;
        }
        closed[ci] = true;
        if ci == gi {
            found = true;
            break;
        }
        expanded += 1;
        let c = coord(ci);
        for d in DIRS {
            let Some((nc, steps)) = w.ray(c, d) else {
                continue;
            };
            let ni = idx(nc);
            let ng = gs[ci] + steps as f64 * len(d);
            if !closed[ni] && ng < gs[ni] {
                gs[ni] = ng;
                parent[ni] = ci;
                heap.push(Reverse(((ng + h(nc)).to_bits(), ni)));
                pushed += 1;
            }
        }
    }
    if !found {
        return None;
    }
    let mut jumps = vec![gi];
    while jumps[jumps.len() - 1] != si {
        jumps.push(parent[jumps[jumps.len() - 1]]);
    }
    jumps.reverse();
    let mut voxels = vec![start.map(|v| v as u32)];
    for p in jumps.windows(2) {
        let (a, b) = (coord(p[0]), coord(p[1]));
        let steps = (0..3).map(|k| (b[k] - a[k]).abs()).max().unwrap_or(0);
        for t in 1..=steps {
            voxels.push(std::array::from_fn(|k| {
                (a[k] + t * (b[k] - a[k]).signum()) as u32
            }));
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

/// Dijkstra over unit moves (the same collision rule, no heuristic): the optimal path cost, m.
pub fn dijkstra_cost(tg: &TerrainGrid, start: [u32; 3], goal: [u32; 3]) -> Option<f64> {
    let g = &tg.grid;
    let n = [g.nx as i64, g.ny as i64, g.nz as i64];
    let w = Walk {
        tg,
        n,
        goal: goal.map(i64::from),
        jump: false,
    };
    let start = start.map(i64::from);
    if !w.free(start) || !w.free(w.goal) {
        return None;
    }
    let idx = |c: [i64; 3]| ((c[2] * n[1] + c[1]) * n[0] + c[0]) as usize;
    let total = (n[0] * n[1] * n[2]) as usize;
    let mut dist = vec![f64::INFINITY; total];
    let mut heap = BinaryHeap::new();
    dist[idx(start)] = 0.0;
    heap.push(Reverse((0f64.to_bits(), start)));
    while let Some(Reverse((bits, c))) = heap.pop() {
        let dc = f64::from_bits(bits);
        if dc > dist[idx(c)] {
            continue;
        }
        if c == w.goal {
            return Some(dc);
        }
        for d in DIRS {
            if w.move_ok(c, d) {
                let t = [c[0] + d[0], c[1] + d[1], c[2] + d[2]];
                let l = ((d[0] as f64 * g.dx_m).powi(2)
                    + (d[1] as f64 * g.dy_m).powi(2)
                    + (d[2] as f64 * g.dz_m).powi(2))
                .sqrt();
                if dc + l < dist[idx(t)] {
                    dist[idx(t)] = dc + l;
                    heap.push(Reverse(((dc + l).to_bits(), t)));
                }
            }
        }
    }
    None
}
