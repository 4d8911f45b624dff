//! P0002 separation and P0003 well clear, over many vehicles.
//!
//! Per time step (segment between two common sample times) a uniform-grid broad phase: each
//! vehicle's segment is binned by its midpoint in cells of side `range + max displacement` (∞
//! norm), so any pair that comes within `range` during the step lies in the same or an adjacent
//! cell; only those pairs get the exact closest approach (or the exact least well-clear margin
//! on the segment). When the least value seen is not provably the least of all pairs (nothing
//! comes within the range), the range widens and the pass repeats, so the reported margin is the
//! true robustness whether the check passes or fails. Steps run in parallel (rayon); results
//! are collected in step order and reduced sequentially, so the verdict is bit-identical for any
//! thread count.

use crate::geometry::{closest_approach, first_within};
use rayon::prelude::*;
use sortie_engine::plan::WellClear;

/// One pair at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairEvent {
    pub t_s: f64,
    pub i: usize,
    pub j: usize,
    /// Distance (separation) or the well-clear margin (metres) at `t_s`.
    pub value: f64,
}

/// What the pairwise pass found.
#[derive(Debug, Clone, PartialEq)]
pub struct PairwiseResult {
    /// The smallest distance (or margin) over all pairs and all steps, and when: exact, not
    /// only over the pairs within the broad-phase range. `None` only with fewer than two
    /// vehicles or no common times.
    pub worst: Option<PairEvent>,
    /// The earliest instant a pair violated, and which.
    pub first_violation: Option<PairEvent>,
    /// Number of (pair, step) combinations that violated.
    pub violating_steps: u64,
    /// The broad-phase range of the last pass (every pair within it was examined exactly).
    pub range_m: f64,
}

/// Positions of `n` vehicles at common times, step-major: `positions[k * n + i]`.
#[derive(Debug, Clone, Copy)]
pub struct Positions<'a> {
    pub n: usize,
    pub times: &'a [f64],
    pub positions: &'a [[f64; 2]],
}

/// Call `f(i, j)` for every pair (i < j in emitted order, deterministic) whose segments may come
/// within `range` during the step.
fn broad_phase(
    p0: &[[f64; 2]],
    p1: &[[f64; 2]],
    range: f64,
    cells: &mut Vec<(i64, i64, u32)>,
    mut f: impl FnMut(usize, usize),
) {
    let n = p0.len();
    let mut maxdisp: f64 = 0.0;
    for i in 0..n {
        maxdisp = maxdisp
            .max((p1[i][0] - p0[i][0]).abs())
            .max((p1[i][1] - p0[i][1]).abs());
    }
    let cell = (range + maxdisp).max(1e-9);
    cells.clear();
    for i in 0..n {
        let cx = 0.5 * (p0[i][0] + p1[i][0]);
        let cy = 0.5 * (p0[i][1] + p1[i][1]);
        cells.push((
            (cx / cell).floor() as i64,
            (cy / cell).floor() as i64,
            i as u32,
        ));
    }
    cells.sort_unstable();
    let find_run = |cells: &[(i64, i64, u32)], kx: i64, ky: i64| {
        let lo = cells.partition_point(|c| (c.0, c.1) < (kx, ky));
        let hi = lo + cells[lo..].partition_point(|c| (c.0, c.1) == (kx, ky));
        lo..hi
    };
    let mut start = 0;
    while start < cells.len() {
        let (kx, ky) = (cells[start].0, cells[start].1);
        let mut end = start;
        while end < cells.len() && (cells[end].0, cells[end].1) == (kx, ky) {
            end += 1;
        }
        for a in start..end {
            for b in a + 1..end {
                let (i, j) = (cells[a].2 as usize, cells[b].2 as usize);
                f(i.min(j), i.max(j));
            }
        }
        for (dx, dy) in [(0, 1), (1, -1), (1, 0), (1, 1)] {
            let other = find_run(cells, kx + dx, ky + dy);
            for a in start..end {
                for b in other.clone() {
                    let (i, j) = (cells[a].2 as usize, cells[b].2 as usize);
                    f(i.min(j), i.max(j));
                }
            }
        }
        start = end;
    }
}

fn better(a: &PairEvent, b: &PairEvent) -> bool {
    (a.value, a.i, a.j).partial_cmp(&(b.value, b.i, b.j)) == Some(std::cmp::Ordering::Less)
}
fn earlier(a: &PairEvent, b: &PairEvent) -> bool {
    (a.t_s, a.i, a.j).partial_cmp(&(b.t_s, b.i, b.j)) == Some(std::cmp::Ordering::Less)
}

#[derive(Debug, Default)]
struct StepOut {
    worst: Option<PairEvent>,
    first: Option<PairEvent>,
    count: u64,
}

impl StepOut {
    fn offer(&mut self, ev: PairEvent, violation: Option<PairEvent>) {
        if self.worst.as_ref().is_none_or(|w| better(&ev, w)) {
            self.worst = Some(ev);
        }
        if let Some(v) = violation {
            self.count += 1;
            if self.first.as_ref().is_none_or(|f| earlier(&v, f)) {
                self.first = Some(v);
            }
        }
    }
}

fn reduce(steps: Vec<StepOut>, range_m: f64) -> PairwiseResult {
    let mut out = PairwiseResult {
        worst: None,
        first_violation: None,
        violating_steps: 0,
        range_m,
    };
    for s in steps {
        if let Some(w) = s.worst
            && out.worst.as_ref().is_none_or(|o| better(&w, o))
        {
            out.worst = Some(w);
        }
        if let Some(f) = s.first
            && out.first_violation.as_ref().is_none_or(|o| earlier(&f, o))
        {
            out.first_violation = Some(f);
        }
        out.violating_steps += s.count;
    }
    out
}

/// Pairwise separation: the exact minimum distance over every step of every pair, and the first
/// instant any pair is closer than `min_m`.
///
/// The broad phase only guarantees to see the pairs that come within its range, so the smallest
/// distance it saw is the true closest approach only when that distance is within the range.
/// Otherwise the pass is repeated with a wider range — the distance seen (any pair at that
/// distance is then seen), or ×4 when no pair was seen — until it is, or until the range spans
/// every position (then every pair is seen). The passes after the first only happen when nothing
/// comes within `min_m`, which is cheap: the cells hold few vehicles.
pub fn pairwise_separation(pos: Positions<'_>, min_m: f64) -> PairwiseResult {
    let cap = all_pairs_range(pos.positions);
    let mut range = if min_m.is_finite() {
        min_m.max(1.0)
    } else {
        1.0
    };
    loop {
        let r = separation_pass(pos, min_m, range);
        let exact = match &r.worst {
            Some(w) => w.value <= range,
            None => pos.n < 2 || pos.times.is_empty(),
        };
        if exact || range >= cap {
            return r;
        }
        range = match &r.worst {
            Some(w) if w.value.is_finite() => w.value,
            _ => range * 4.0,
        }
        .min(cap);
    }
}

/// A broad-phase range at which every pair lands in the same or adjacent cells (the extent of
/// all positions, with slack for rounding), or a huge range when positions are not finite.
fn all_pairs_range(positions: &[[f64; 2]]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in positions {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    if extent.is_finite() {
        extent * (1.0 + 1e-6) + 1.0
    } else {
        1e15
    }
}

fn separation_pass(pos: Positions<'_>, min_m: f64, range: f64) -> PairwiseResult {
    let n = pos.n;
    let steps = pos.times.len();
    let per_step = |k: usize, cells: &mut Vec<(i64, i64, u32)>| {
        let mut out = StepOut::default();
        let (k1, t0, t1) = if steps == 1 {
            (k, pos.times[k], pos.times[k])
        } else {
            (k + 1, pos.times[k], pos.times[k + 1])
        };
        let p0 = &pos.positions[k * n..(k + 1) * n];
        let p1 = &pos.positions[k1 * n..(k1 + 1) * n];
        broad_phase(p0, p1, range, cells, |i, j| {
            let r0 = [p0[i][0] - p0[j][0], p0[i][1] - p0[j][1]];
            let r1 = [p1[i][0] - p1[j][0], p1[i][1] - p1[j][1]];
            let (s, d) = closest_approach(r0, r1);
            let ev = PairEvent {
                t_s: t0 + s * (t1 - t0),
                i,
                j,
                value: d,
            };
            let viol = if d < min_m {
                let e = first_within(r0, r1, min_m * (1.0 - 1e-15)).unwrap_or(s);
                Some(PairEvent {
                    t_s: t0 + e * (t1 - t0),
                    i,
                    j,
                    value: d,
                })
            } else {
                None
            };
            out.offer(ev, viol);
        });
        out
    };
    let count = if steps == 1 {
        1
    } else {
        steps.saturating_sub(1)
    };
    let outs: Vec<StepOut> = if parallel(count, n) {
        (0..count)
            .into_par_iter()
            .map_init(Vec::new, |cells, k| per_step(k, cells))
            .collect()
    } else {
        let mut cells = Vec::new();
        (0..count).map(|k| per_step(k, &mut cells)).collect()
    };
    reduce(outs, range)
}

/// Whether `steps` steps of `n` entities are worth splitting over threads: a small flight's
/// pass costs less than waking the pool (a Monte Carlo run of two vehicles measured 0.4 ms
/// with the split against 0.07 ms without, at load 10). The steps' results are reduced in
/// order either way, so the result does not depend on it.
fn parallel(steps: usize, n: usize) -> bool {
    steps.saturating_mul(n) >= 20_000
}

/// Well-clear margin of a pair with relative position `r` and relative velocity `v` (metres):
/// negative when not well clear. Inside `dmod`: `|r| − dmod`. Converging with miss distance
/// `<= hmd`: the distance still to close before modified tau reaches `tau`,
/// `(tau_mod − tau) · |closing speed|` (negative once inside the tau threshold). Otherwise
/// `|r| − dmod`.
pub fn well_clear_margin(r: [f64; 2], v: [f64; 2], wc: &WellClear) -> f64 {
    let dist = r[0].hypot(r[1]);
    if dist < wc.dmod_m {
        return dist - wc.dmod_m;
    }
    let rv = r[0] * v[0] + r[1] * v[1];
    let vv = v[0] * v[0] + v[1] * v[1];
    if rv < 0.0 && vv > 0.0 {
        let tcpa = -rv / vv;
        let miss = [r[0] + v[0] * tcpa, r[1] + v[1] * tcpa];
        let hmd = miss[0].hypot(miss[1]);
        if hmd <= wc.hmd_m {
            let tau_mod = (wc.dmod_m * wc.dmod_m - dist * dist) / rv;
            let closing = -rv / dist;
            return ((tau_mod - wc.tau_s) * closing).min(dist - wc.dmod_m);
        }
    }
    dist - wc.dmod_m
}

/// The well-clear margin ([`well_clear_margin`]) along one segment of relative motion, from `r0`
/// to `r1` over `dt` seconds (constant relative velocity): its minimum, when (seconds after the
/// segment start), and the earliest instant it is negative, if it is.
///
/// Exact, not sampled: the margin is the smaller of `|r| − dmod` (least at the closest approach)
/// and, while converging outside `dmod` with miss distance `h <= hmd`, the tau term
/// `g(w) = (h² + V²w² − dmod² − τV²w) / √(h² + V²w²)` of the time `w` still to go to the closest
/// approach. `g'(w)` has the sign of `P(w) = V²w³ + (h² + dmod²)w − τh²`, which increases, so `g`
/// is least at the root of `P` clamped to the segment. The negative set is one interval of `w`:
/// `|w| < √(dmod² − h²)/V` (inside `dmod`) joined to the roots of `V²w² − τV²w + h² − dmod²`.
pub fn well_clear_on_segment(
    r0: [f64; 2],
    r1: [f64; 2],
    dt: f64,
    wc: &WellClear,
) -> WellClearSegment {
    let dmod = wc.dmod_m;
    let d = [r1[0] - r0[0], r1[1] - r0[1]];
    let point = |s: f64| {
        let w = if dt > 0.0 { s / dt } else { 0.0 };
        [r0[0] + w * d[0], r0[1] + w * d[1]]
    };
    let vv_d = d[0] * d[0] + d[1] * d[1];
    if dt.is_nan() || dt <= 0.0 || vv_d == 0.0 {
        let m = r0[0].hypot(r0[1]) - dmod;
        return WellClearSegment {
            min: m,
            at_s: 0.0,
            first_negative_s: (m < 0.0).then_some(0.0),
        };
    }
    let v = [d[0] / dt, d[1] / dt];
    let vv = v[0] * v[0] + v[1] * v[1];
    let speed = vv.sqrt();
    // Time of closest approach after the start, and the miss distance.
    let sc = -(r0[0] * v[0] + r0[1] * v[1]) / vv;
    let h = (r0[0] * v[1] - r0[1] * v[0]).abs() / speed;
    // |r| − dmod: least at the closest approach clamped to the segment.
    let s1 = sc.clamp(0.0, dt);
    let p1 = point(s1);
    let mut best = WellClearSegment {
        min: p1[0].hypot(p1[1]) - dmod,
        at_s: s1,
        first_negative_s: None,
    };
    let tau_applies = h <= wc.hmd_m;
    let w_in = if h < dmod {
        (dmod * dmod - h * h).sqrt() / speed
    } else {
        0.0
    };
    if tau_applies && sc > 0.0 {
        let (wa, wb) = ((sc - dt).max(w_in), sc);
        if wa <= wb {
            let p = |w: f64| vv * w * w * w + (h * h + dmod * dmod) * w - wc.tau_s * h * h;
            let w = if p(wa) >= 0.0 {
                wa
            } else if p(wb) <= 0.0 {
                wb
            } else {
                let (mut lo, mut hi) = (wa, wb);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if p(mid) < 0.0 { lo = mid } else { hi = mid }
                }
                0.5 * (lo + hi)
            };
            let dist = (h * h + vv * w * w).sqrt();
            if dist > 0.0 {
                let g = (h * h + vv * w * w - dmod * dmod - wc.tau_s * vv * w) / dist;
                if g < best.min {
                    best.min = g;
                    best.at_s = (sc - w).clamp(0.0, dt);
                }
            }
        }
    }
    if best.min < 0.0 {
        // The negative set in w (time to go): (lo, hi).
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        if h < dmod {
            (lo, hi) = (-w_in, w_in);
        }
        if tau_applies {
            let disc = wc.tau_s * wc.tau_s - 4.0 * (h * h - dmod * dmod) / vv;
            if disc > 0.0 {
                let (wm, wp) = (
                    0.5 * (wc.tau_s - disc.sqrt()),
                    0.5 * (wc.tau_s + disc.sqrt()),
                );
                if wp > wm.max(w_in).max(0.0) {
                    lo = lo.min(wm.max(0.0));
                    hi = hi.max(wp);
                }
            }
        }
        // The segment is w ∈ [sc − dt, sc]; the earliest instant is the largest w in both.
        best.first_negative_s = Some(if hi > sc - dt && lo < sc {
            (sc - hi.min(sc)).clamp(0.0, dt)
        } else {
            best.at_s
        });
    }
    best
}

/// What [`well_clear_on_segment`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WellClearSegment {
    /// The least margin on the segment, m.
    pub min: f64,
    /// When, seconds after the segment start.
    pub at_s: f64,
    /// The earliest instant the margin is negative, seconds after the start.
    pub first_negative_s: Option<f64>,
}

/// Well clear on every segment of every pair: the exact least margin over the flight, and the
/// first instant a pair is not well clear.
///
/// The broad phase sees every pair that comes within its range `R`; a pair it does not see has a
/// margin of at least `lb(R) = min(R − dmod, R − dmod²/R − 2 v τ)` (`v` the largest vehicle
/// speed, so closing speeds are below `2v`). The first range, `max(dmod, hmd) + 2 v τ`, makes
/// `lb >= 0`, so no violation is missed; when the least margin seen is above `lb(R)`, the pass is
/// repeated with `R = margin + dmod + 2 v τ` (×4 when nothing was seen) until it is not, as for
/// [`pairwise_separation`].
pub fn pairwise_well_clear(pos: Positions<'_>, wc: &WellClear) -> PairwiseResult {
    let n = pos.n;
    let steps = pos.times.len();
    // The largest vehicle speed over the whole flight sets how far out tau can bite.
    let mut vmax: f64 = 0.0;
    for k in 0..steps.saturating_sub(1) {
        let dt = pos.times[k + 1] - pos.times[k];
        for i in 0..n {
            let (a, b) = (pos.positions[k * n + i], pos.positions[(k + 1) * n + i]);
            vmax = vmax.max((b[0] - a[0]).hypot(b[1] - a[1]) / dt);
        }
    }
    let reach = 2.0 * vmax * wc.tau_s.max(0.0);
    let lb = |r: f64| (r - wc.dmod_m).min(r - wc.dmod_m * wc.dmod_m / r - reach);
    let cap = all_pairs_range(pos.positions);
    let mut range = (wc.dmod_m.max(wc.hmd_m) + reach).max(1.0);
    if !range.is_finite() {
        range = cap;
    }
    loop {
        let r = well_clear_pass(pos, wc, range);
        let exact = match &r.worst {
            Some(w) => w.value <= lb(range),
            None => n < 2 || steps == 0,
        };
        if exact || range >= cap {
            return r;
        }
        range = match &r.worst {
            Some(w) if w.value.is_finite() => (w.value + wc.dmod_m + reach).max(range * 1.5),
            _ => range * 4.0,
        }
        .min(cap);
    }
}

fn well_clear_pass(pos: Positions<'_>, wc: &WellClear, range: f64) -> PairwiseResult {
    let n = pos.n;
    let steps = pos.times.len();
    let count = if steps == 1 {
        1
    } else {
        steps.saturating_sub(1)
    };
    let per_step = |cells: &mut Vec<(i64, i64, u32)>, k: usize| {
        let mut out = StepOut::default();
        let (k1, t0, t1) = if steps == 1 {
            (k, pos.times[k], pos.times[k])
        } else {
            (k + 1, pos.times[k], pos.times[k + 1])
        };
        let p0 = &pos.positions[k * n..(k + 1) * n];
        let p1 = &pos.positions[k1 * n..(k1 + 1) * n];
        broad_phase(p0, p1, range, cells, |i, j| {
            let r0 = [p0[i][0] - p0[j][0], p0[i][1] - p0[j][1]];
            let r1 = [p1[i][0] - p1[j][0], p1[i][1] - p1[j][1]];
            let seg = well_clear_on_segment(r0, r1, t1 - t0, wc);
            let ev = PairEvent {
                t_s: t0 + seg.at_s,
                i,
                j,
                value: seg.min,
            };
            out.offer(
                ev,
                seg.first_negative_s.map(|s| PairEvent {
                    t_s: t0 + s,
                    i,
                    j,
                    value: seg.min,
                }),
            );
        });
        out
    };
    let outs: Vec<StepOut> = if parallel(count, n) {
        (0..count)
            .into_par_iter()
            .map_init(Vec::new, per_step)
            .collect()
    } else {
        let mut cells = Vec::new();
        (0..count).map(|k| per_step(&mut cells, k)).collect()
    };
    reduce(outs, range)
}
