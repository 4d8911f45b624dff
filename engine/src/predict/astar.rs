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
//! - **Certified skips** (issue 16): a ray is not walked voxel by voxel where its outcome is
//!   already known. [`Skips`] is a max/min pyramid over the columns (level l: aligned 2ˡ × 2ˡ
//!   blocks holding the highest 3 × 3 floor maximum and the lowest 3 × 3 floor minimum of their
//!   columns). From the ray's current voxel, the largest block around its column in which every
//!   voxel the ray would visit has the same pattern and every unit move is collision-free —
//!   (a) open air: block maximum below every layer the ray visits, layers within 1 ..= nz − 2;
//!   (b) a horizontal ray over a block of uniform floor f (minimum = maximum = f ≤ the layer):
//!   every voxel there has one pattern and all 3 × 3 neighbour columns are free at that layer —
//!   is crossed in one jump, stopping one voxel short of the goal's row/column/plane. The exact
//!   unit step then decides the stop, so every ray returns the same successor and step count
//!   as the step-by-step walk: the search (nodes, order, path, cost) is unchanged, only faster.
//!   `engine/tests/predict.rs` checks this against a step-by-step copy of the walk on random
//!   height fields. A vertical ray in open air is one subtraction.
//! - Determinism: a binary heap keyed by (f as ordered bits, node index); ties go to the lower
//!   index. g values strictly improve to update a node; closed nodes are not reopened.
//! - State: one 16-byte slot (voxel, parent, g with the closed flag in its sign bit) per voxel
//!   reached in an open-addressing table (`Nodes`; ≈ 1.6·10⁵ slots for the shipped case
//!   instead of 125 MB of per-voxel arrays over its 10⁷ voxels, whose page faults cost more
//!   than the search); the obstacle field is the column floors of [`TerrainGrid`].

use super::terrain::TerrainGrid;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// What the search knows of a reached voxel, in one 16-byte slot of [`Nodes`]: its index, its
/// parent and g. `g` is ≥ 0 (a sum of step lengths), so its sign bit is free and marks the node
/// closed (`-g`; `g.abs()` gives the bits back exactly).
#[derive(Clone, Copy)]
struct Slot {
    key: u32,
    parent: u32,
    g: f64,
}

/// The table of reached voxels (issue 16): open addressing with linear probing and Fibonacci
/// hashing of the `u32` voxel index, at most half full, one slot per voxel inline (one cache
/// line touched per look-up where `HashMap<u32, Node>` touched its control bytes and a 24-byte
/// bucket). Only the search's speed depends on it: it answers exactly what the map answered.
struct Nodes {
    slots: Vec<Slot>,
    bits: u32,
    len: usize,
    /// Grid width and height (for a key's coordinates when the table grows).
    nx: i64,
    ny: i64,
    /// Blocks of 4 × 4 × 4 voxels along x and y.
    bx: i64,
    by: i64,
}

const EMPTY: u32 = u32::MAX;

impl Nodes {
    /// Sized for ≈ 2 reached voxels per column of the grid (the shipped case reaches 2.4:
    /// 9.8·10⁴ voxels over 4·10⁴ columns, in 2¹⁸ slots, without growing; a growth rehashes every
    /// slot, dividing each key into coordinates), 2¹² to 2¹⁸ slots.
    fn new(nx: i64, ny: i64) -> Nodes {
        let bits = ((4 * nx * ny).clamp(1 << 12, 1 << 18) as u64)
            .next_power_of_two()
            .ilog2();
        Nodes {
            slots: vec![Self::empty(); 1 << bits],
            bits,
            len: 0,
            nx,
            ny,
            bx: (nx + 3) >> 2,
            by: (ny + 3) >> 2,
        }
    }
    fn empty() -> Slot {
        Slot {
            key: EMPTY,
            parent: u32::MAX,
            g: f64::INFINITY,
        }
    }
    /// The home slot of voxel `c`: its 4 × 4 × 4 block hashed to a run of 64 slots, the voxel's
    /// place in the block within the run, so the ends of neighbouring rays (and of the rays of
    /// neighbouring nodes, popped one after the other) share cache lines.
    #[inline]
    fn home(&self, c: [i64; 3]) -> usize {
        let block = ((c[2] >> 2) * self.by + (c[1] >> 2)) * self.bx + (c[0] >> 2);
        let run =
            ((block as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - (self.bits - 6))) as usize;
        (run << 6) | ((c[0] & 3) | (c[1] & 3) << 2 | (c[2] & 3) << 4) as usize
    }
    /// The slot of voxel `key` (at `c`), if reached.
    #[inline]
    fn find(&self, key: u32, c: [i64; 3]) -> Option<usize> {
        let mask = self.slots.len() - 1;
        let mut h = self.home(c);
        loop {
            let k = self.slots[h].key;
            if k == key {
                return Some(h);
            }
            if k == EMPTY {
                return None;
            }
            h = (h + 1) & mask;
        }
    }
    /// The slot of voxel `key` (at `c`), inserted unreached (g = ∞, open) when absent.
    #[inline(always)]
    fn entry(&mut self, key: u32, c: [i64; 3]) -> usize {
        if 2 * (self.len + 1) > self.slots.len() {
            self.grow();
        }
        let mask = self.slots.len() - 1;
        let mut h = self.home(c);
        loop {
            let k = self.slots[h].key;
            if k == key {
                return h;
            }
            if k == EMPTY {
                self.slots[h].key = key;
                self.len += 1;
                return h;
            }
            h = (h + 1) & mask;
        }
    }
    #[cold]
    fn grow(&mut self) {
        let old = std::mem::replace(&mut self.slots, vec![Self::empty(); 2 << self.bits]);
        self.bits += 1;
        let mask = self.slots.len() - 1;
        for s in old.into_iter().filter(|s| s.key != EMPTY) {
            let n = s.key as i64;
            let c = [
                n % self.nx,
                (n / self.nx) % self.ny,
                n / (self.nx * self.ny),
            ];
            let mut h = self.home(c);
            while self.slots[h].key != EMPTY {
                h = (h + 1) & mask;
            }
            self.slots[h] = s;
        }
    }
}

/// The open list (issue 16): a min-queue of distinct `u128` keys in two tiers. Keys below
/// `bound` are in a binary heap, the others in an unsorted vector; every heap key is below every
/// vector key, so the heap's minimum is the queue's. When the heap runs empty the smallest
/// sixteenth of the vector (at least 512 keys) is selected in linear time and becomes the heap.
/// The search pushes ≈ 3 keys per pop and most are never popped: they are appended to the vector
/// and stay there, and the heap the pops sift through stays small (kilobytes, in cache) where one
/// heap of every key grew to megabytes. It pops exactly the keys in exactly the order one binary
/// heap would: the minimum every time (keys are distinct: a node's f changes when it is pushed
/// again, and the node index is part of the key).
struct Open {
    heap: BinaryHeap<Reverse<u128>>,
    rest: Vec<u128>,
    /// Every heap key is < `bound` ≤ every `rest` key.
    bound: u128,
}

impl Open {
    fn new() -> Open {
        Open {
            heap: BinaryHeap::new(),
            rest: Vec::new(),
            bound: 0,
        }
    }
    #[inline]
    fn push(&mut self, k: u128) {
        if k < self.bound {
            self.heap.push(Reverse(k));
        } else {
            self.rest.push(k);
        }
    }
    #[inline]
    fn pop(&mut self) -> Option<u128> {
        if self.heap.is_empty() {
            self.refill();
        }
        self.heap.pop().map(|Reverse(k)| k)
    }
    /// Move the smallest keys of `rest` into the (empty) heap.
    #[cold]
    fn refill(&mut self) {
        let n = self.rest.len();
        let take = (n / 16).max(512);
        if take >= n {
            // All of them; every later push at or above the largest goes to `rest`.
            self.bound = self.rest.iter().max().map_or(self.bound, |m| m + 1);
            self.heap.extend(self.rest.drain(..).map(Reverse));
        } else {
            // Keys are distinct: the `take` keys before the selected one are below it.
            self.rest.select_nth_unstable(take);
            self.bound = self.rest[take];
            self.heap.extend(self.rest.drain(..take).map(Reverse));
        }
    }
}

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

/// The column pyramid of the certified skips: level `l` holds, per aligned `2ˡ × 2ˡ` block of
/// columns, the highest `floor_max3` and the lowest 3 × 3 floor minimum of its columns (`nz`
/// for columns outside the grid, so a block that leaves the grid never certifies anything).
#[derive(Debug)]
pub struct Skips {
    /// `(width, height, mx, mn)` per level; level 0 is the columns themselves.
    levels: Vec<(i64, i64, Vec<u16>, Vec<u16>)>,
}

impl Skips {
    pub fn new(tg: &TerrainGrid) -> Skips {
        let (nx, ny, nz) = (tg.grid.nx as usize, tg.grid.ny as usize, tg.grid.nz as u16);
        // The 3 × 3 floor minimum over the in-grid neighbours. (A column by the grid's edge
        // has `floor_max3` = nz, so it is never uniform whatever this minimum is.)
        let mut mn0 = vec![nz; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let mut m = nz;
                for b in j.saturating_sub(1)..=(j + 1).min(ny - 1) {
                    for a in i.saturating_sub(1)..=(i + 1).min(nx - 1) {
                        m = m.min(tg.floor[b * nx + a]);
                    }
                }
                mn0[j * nx + i] = m;
            }
        }
        let mut levels = vec![(nx as i64, ny as i64, tg.floor_max3.clone(), mn0)];
        while {
            let (w, h, _, _) = levels[levels.len() - 1];
            w > 1 || h > 1
        } {
            let (w, h, mx, mn) = &levels[levels.len() - 1];
            let (w, h) = (*w as usize, *h as usize);
            let (w2, h2) = (w.div_ceil(2), h.div_ceil(2));
            let mut mx2 = vec![nz; w2 * h2];
            let mut mn2 = vec![nz; w2 * h2];
            for j in 0..h2 {
                for i in 0..w2 {
                    let (mut a, mut b) = (0u16, nz);
                    let mut outside = false;
                    for (ci, cj) in [
                        (2 * i, 2 * j),
                        (2 * i + 1, 2 * j),
                        (2 * i, 2 * j + 1),
                        (2 * i + 1, 2 * j + 1),
                    ] {
                        if ci < w && cj < h {
                            a = a.max(mx[cj * w + ci]);
                            b = b.min(mn[cj * w + ci]);
                        } else {
                            outside = true;
                        }
                    }
                    mx2[j * w2 + i] = if outside { nz } else { a };
                    mn2[j * w2 + i] = b;
                }
            }
            levels.push((w2 as i64, h2 as i64, mx2, mn2));
        }
        Skips { levels }
    }
}

struct Search<'a> {
    tg: &'a TerrainGrid,
    skips: Skips,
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
        // The corner voxels: c plus each proper, non-empty sub-move of d (at most 6).
        for mask in 1..7u8 {
            let sub = [
                if mask & 1 != 0 { d[0] } else { 0 },
                if mask & 2 != 0 { d[1] } else { 0 },
                if mask & 4 != 0 { d[2] } else { 0 },
            ];
            // Skip the empty sub-move and d itself (a mask covering all its non-zero parts).
            let nonzero = (d[0] != 0) as u8 | ((d[1] != 0) as u8) << 1 | ((d[2] != 0) as u8) << 2;
            if mask & nonzero == 0 || mask & nonzero == nonzero {
                continue;
            }
            if !self.free([c[0] + sub[0], c[1] + sub[1], c[2] + sub[2]]) {
                return false;
            }
        }
        true
    }
    /// How many unit steps from `cur` along `d` are known to continue the ray whose voxels all
    /// have pattern `pat` (`cur`'s): every move collision-free, every voxel reached of pattern
    /// `pat`, none on the goal's row/column/plane. 0 when nothing is certified.
    fn certified(&self, cur: [i64; 3], d: [i64; 3], pat: u32) -> i64 {
        let z = cur[2];
        // Steps before the goal's row/column/plane: the step that reaches it is taken exactly.
        let mut cap = i64::MAX;
        for a in 0..3 {
            let gap = (self.goal[a] - cur[a]) * d[a];
            if gap > 0 {
                cap = cap.min(gap - 1);
            }
        }
        // Layers the ray may visit while it stays open air (below nz − 1, at least 1, above
        // the block maximum `mx`).
        let open_cap = |mx: i64| match d[2] {
            1 if mx <= z => (self.nz - 2) - z,
            0 if mx < z => i64::MAX,
            -1 => z - (mx + 1).max(1),
            _ => 0,
        };
        if d[0] == 0 && d[1] == 0 {
            if pat != 0 {
                return 0;
            }
            let (_, _, mx, _) = &self.skips.levels[0];
            let mx = mx[(cur[1] * self.nx + cur[0]) as usize] as i64;
            return open_cap(mx).min(cap).max(0);
        }
        if pat != 0 && d[2] != 0 {
            return 0;
        }
        let mut best = 0;
        for (l, (w, _, mx, mn)) in self.skips.levels.iter().enumerate().skip(1) {
            let (bi, bj) = (cur[0] >> l, cur[1] >> l);
            let k = (bj * w + bi) as usize;
            let (mx, mn) = (mx[k] as i64, mn[k] as i64);
            let t = if pat == 0 {
                open_cap(mx)
            } else if mn == mx && mx <= z {
                i64::MAX
            } else {
                0
            };
            if t <= 0 {
                break;
            }
            // Unit steps that stay inside the block.
            let inside = |c: i64, dc: i64, b: i64| match dc {
                1 => ((b + 1) << l) - 1 - c,
                -1 => c - (b << l),
                _ => i64::MAX,
            };
            let in_block = inside(cur[0], d[0], bi).min(inside(cur[1], d[1], bj));
            best = best.max(t.min(in_block));
            if best >= cap {
                break;
            }
        }
        best.min(cap)
    }
    /// The jump from an open-air voxel `c` (pattern 0) along `d`, without walking it: the ray
    /// stops at the first voxel `c + t·d` (t ≥ 1) that is not open air or lies on the goal's
    /// row/column/plane. Every voxel before it is open air, so no move is blocked on the way
    /// (an open-air voxel has all 26 neighbours navigable, its column is not by the grid's edge
    /// and its layer is within 1 ..= nz − 2) and every pattern on the way is 0: this is exactly
    /// where the step-by-step walk stops, with the same step count (issue 16). The open-air test
    /// of the voxels the ray visits is one read of `floor_max3` per column (`floor_max3 < layer`),
    /// the layer bound and the goal's planes are closed forms; a ray that moves horizontally meets
    /// a column by the grid's edge (`floor_max3` = nz) before it could leave the grid.
    fn open_ray(&self, c: [i64; 3], d: [i64; 3]) -> ([i64; 3], u32) {
        let z = c[2];
        // The first step onto a goal plane (the goal itself included).
        let mut t = i64::MAX;
        for a in 0..3 {
            let gap = (self.goal[a] - c[a]) * d[a];
            if gap > 0 {
                t = t.min(gap);
            }
        }
        // The first step out of layers 1 ..= nz − 2.
        match d[2] {
            1 => t = t.min(self.nz - 1 - z),
            -1 => t = t.min(z),
            _ => {}
        }
        let fm3 = &self.tg.floor_max3;
        let col = c[1] * self.nx + c[0];
        if d[0] == 0 && d[1] == 0 {
            // Straight down: the column is open air while its `floor_max3` < z − t (straight
            // up it stays open air to the layer bound).
            if d[2] < 0 {
                t = t.min(z - fm3[col as usize] as i64);
            }
        } else {
            let stride = d[1] * self.nx + d[0];
            let (mut k, mut layer) = (col, z);
            for s in 1..t {
                k += stride;
                layer += d[2];
                if fm3[k as usize] as i64 >= layer {
                    t = s;
                    break;
                }
            }
        }
        (
            [c[0] + t * d[0], c[1] + t * d[1], c[2] + t * d[2]],
            t as u32,
        )
    }
    /// Jump from `c` (of pattern `pat_c`) along `d`: the successor and the number of unit
    /// steps, if any.
    fn ray(&self, c: [i64; 3], pat_c: u32, d: [i64; 3]) -> Option<([i64; 3], u32)> {
        if self.jump && pat_c == 0 {
            return Some(self.open_ray(c, d));
        }
        let mut cur = c;
        let mut steps = 0u32;
        let mut prev_pat = pat_c;
        loop {
            if self.jump {
                let t = self.certified(cur, d, prev_pat);
                if t > 0 {
                    cur = [cur[0] + t * d[0], cur[1] + t * d[1], cur[2] + t * d[2]];
                    steps += t as u32;
                }
            }
            if !self.move_ok(cur, d) {
                break;
            }
            cur = [cur[0] + d[0], cur[1] + d[1], cur[2] + d[2]];
            steps += 1;
            let g = self.goal;
            // (Component by component: `cur == g` on the arrays compiled to one 16-byte load
            // of the three 8-byte stores just made, a store-forwarding stall on every step.)
            if !self.jump || (cur[0] == g[0] && cur[1] == g[1] && cur[2] == g[2]) {
                break;
            }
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
        skips: Skips::new(tg),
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
    let mut nodes = Nodes::new(nx, ny);
    // (f as ordered bits, node index) packed into one u128 (f in the high 64 bits): the same
    // order as the tuple, compared in two instructions instead of a branch per field.
    let key = |f: f64, n: u32| (f.to_bits() as u128) << 32 | n as u128;
    let mut heap = Open::new();
    let si = idx(start_c) as u32;
    let gi = idx(goal_c) as u32;
    let e = nodes.entry(si, start_c);
    nodes.slots[e].g = 0.0;
    heap.push(key(h(start_c), si));
    let (mut expanded, mut pushed) = (0u64, 1u64);
    let mut found = false;
    // The rays of one expansion are cast first and their ends looked up after, in the same
    // order: the rays do not read the table, so nothing changes but that the look-ups (cache
    // misses in a table of megabytes) run back to back and overlap.
    let mut ends: Vec<(u32, f64, [i64; 3])> = Vec::with_capacity(DIRS.len());
    while let Some(top) = heap.pop() {
        let ci = top as u32;
        let c = coord(ci as usize);
        let Some(e) = nodes.find(ci, c) else {
            continue;
        };
        let node = &mut nodes.slots[e];
        if node.g.is_sign_negative() {
            continue;
        }
        let gc = node.g;
        node.g = -gc;
        if ci == gi {
            found = true;
            break;
        }
        expanded += 1;
        let pat_c = s.pattern(c);
        ends.clear();
        for (k, d) in DIRS.iter().enumerate() {
            let Some((nc, steps)) = s.ray(c, pat_c, *d) else {
                continue;
            };
            ends.push((idx(nc) as u32, gc + steps as f64 * step_len[k], nc));
        }
        for &(ni, ng, nc) in &ends {
            let e = nodes.entry(ni, nc);
            let entry = &mut nodes.slots[e];
            // Closed (sign bit set): never reopened.
            if !entry.g.is_sign_negative() && ng < entry.g {
                entry.g = ng;
                entry.parent = ci;
                heap.push(key(ng + h(nc), ni));
                pushed += 1;
            }
        }
    }
    if !found {
        return None;
    }
    let slot = |n: u32| nodes.find(n, coord(n as usize)).map(|e| nodes.slots[e]);
    let mut jumps = vec![gi];
    while *jumps.last()? != si {
        let p = slot(*jumps.last()?)?.parent;
        if p == u32::MAX {
            return None;
        }
        jumps.push(p);
    }
    jumps.reverse();
    let mut voxels = vec![coord(si as usize).map(|v| v as u32)];
    for w in jumps.windows(2) {
        let (a, b) = (coord(w[0] as usize), coord(w[1] as usize));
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
    let cost_m = slot(gi)?.g.abs();
    Some(AStarPath {
        voxels,
        jump_points: jumps.len(),
        expanded,
        pushed,
        cost_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// forall sequences of pushes of distinct keys and pops: `Open` pops what one binary
        /// heap of every key (`std`'s, the oracle) pops, in the same order, and is empty when
        /// it is. Up to 6000 operations with bursts of pushes whose f grows with time plus noise
        /// (as the search's do), so the queue holds thousands of keys, refills both by selection
        /// (more than 512 keys aside) and by taking all, and keys below the heap's bound (a
        /// small f pushed late, as the weighted heuristic allows) occur.
        #[test]
        fn open_pops_what_a_binary_heap_pops(ops in prop::collection::vec((any::<bool>(), 0u8..4, 0u64..1 << 14), 1..6000), drift in 0u64..64) {
            let mut open = Open::new();
            let mut oracle = BinaryHeap::new();
            for (n, (pop, burst, f)) in ops.into_iter().enumerate() {
                if pop && burst == 0 {
                    prop_assert_eq!(open.pop(), oracle.pop().map(|Reverse(k)| k));
                } else {
                    // Distinct keys: the operation's number in the low bits, as the node index.
                    for b in 0..=burst as u64 {
                        let f = drift * n as u64 + f + 7 * b;
                        let k = (f as u128) << 32 | (4 * n as u128 + b as u128);
                        open.push(k);
                        oracle.push(Reverse(k));
                    }
                }
            }
            while let Some(Reverse(k)) = oracle.pop() {
                prop_assert_eq!(open.pop(), Some(k));
            }
            prop_assert_eq!(open.pop(), None);
        }
    }
}
