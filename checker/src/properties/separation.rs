//! P0002 separation and P0003 well clear, over many vehicles.
//!
//! Per time step (segment between two common sample times) a uniform-grid broad phase: each
//! vehicle's segment is binned by its midpoint in cells of side `range + max displacement` (∞
//! norm), so any pair that comes within `range` during the step lies in the same or an adjacent
//! cell; only those pairs get the exact closest approach. Steps run in parallel (rayon); results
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
    /// The smallest distance (or margin) over all pairs the broad phase saw, and when.
    pub worst: Option<PairEvent>,
    /// The earliest instant a pair violated, and which.
    pub first_violation: Option<PairEvent>,
    /// Number of (pair, step) combinations that violated.
    pub violating_steps: u64,
    /// No pair came within this distance unless `worst` says otherwise (the broad-phase range).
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
fn broad_phase(p0: &[[f64; 2]], p1: &[[f64; 2]], range: f64, cells: &mut Vec<(i64, i64, u32)>, mut f: impl FnMut(usize, usize)) {
    let n = p0.len();
    let mut maxdisp: f64 = 0.0;
    for i in 0..n {
        maxdisp = maxdisp.max((p1[i][0] - p0[i][0]).abs()).max((p1[i][1] - p0[i][1]).abs());
    }
    let cell = (range + maxdisp).max(1e-9);
    cells.clear();
    for i in 0..n {
        let cx = 0.5 * (p0[i][0] + p1[i][0]);
        let cy = 0.5 * (p0[i][1] + p1[i][1]);
        cells.push(((cx / cell).floor() as i64, (cy / cell).floor() as i64, i as u32));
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
    let mut out = PairwiseResult { worst: None, first_violation: None, violating_steps: 0, range_m };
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

/// Pairwise separation: the exact minimum distance over every step of every pair within range,
/// and the first instant any pair is closer than `min_m`.
///
/// When no pair comes within `min_m`, the broad-phase range grows ×4 until some pair is seen, so
/// the reported closest approach (and margin) is exact, not a lower bound.
pub fn pairwise_separation(pos: Positions<'_>, min_m: f64) -> PairwiseResult {
    let mut range = min_m.max(1.0);
    loop {
        let r = separation_pass(pos, min_m, range);
        if r.worst.is_some() || pos.n < 2 || pos.times.is_empty() || range > 1e9 {
            return r;
        }
        range *= 4.0;
    }
}

fn separation_pass(pos: Positions<'_>, min_m: f64, range: f64) -> PairwiseResult {
    let n = pos.n;
    let steps = pos.times.len();
    let per_step = |k: usize, cells: &mut Vec<(i64, i64, u32)>| {
        let mut out = StepOut::default();
        let (k1, t0, t1) = if steps == 1 { (k, pos.times[k], pos.times[k]) } else { (k + 1, pos.times[k], pos.times[k + 1]) };
        let p0 = &pos.positions[k * n..(k + 1) * n];
        let p1 = &pos.positions[k1 * n..(k1 + 1) * n];
        broad_phase(p0, p1, range, cells, |i, j| {
            let r0 = [p0[i][0] - p0[j][0], p0[i][1] - p0[j][1]];
            let r1 = [p1[i][0] - p1[j][0], p1[i][1] - p1[j][1]];
            let (s, d) = closest_approach(r0, r1);
            let ev = PairEvent { t_s: t0 + s * (t1 - t0), i, j, value: d };
            let viol = if d < min_m {
                let e = first_within(r0, r1, min_m * (1.0 - 1e-15)).unwrap_or(s);
                Some(PairEvent { t_s: t0 + e * (t1 - t0), i, j, value: d })
            } else {
                None
            };
            out.offer(ev, viol);
        });
        out
    };
    let count = if steps == 1 { 1 } else { steps.saturating_sub(1) };
    let outs: Vec<StepOut> = (0..count).into_par_iter().map_init(Vec::new, |cells, k| per_step(k, cells)).collect();
    reduce(outs, range)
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

/// Well clear at every sample of every pair within range.
pub fn pairwise_well_clear(pos: Positions<'_>, wc: &WellClear) -> PairwiseResult {
    let n = pos.n;
    let steps = pos.times.len();
    if steps < 2 {
        return PairwiseResult { worst: None, first_violation: None, violating_steps: 0, range_m: wc.dmod_m };
    }
    // Relative speed bound over the whole flight sets how far out tau can bite.
    let mut vmax: f64 = 0.0;
    for k in 0..steps - 1 {
        let dt = pos.times[k + 1] - pos.times[k];
        for i in 0..n {
            let (a, b) = (pos.positions[k * n + i], pos.positions[(k + 1) * n + i]);
            vmax = vmax.max((b[0] - a[0]).hypot(b[1] - a[1]) / dt);
        }
    }
    let range = wc.dmod_m.max(wc.hmd_m) + 2.0 * vmax * wc.tau_s;
    let outs: Vec<StepOut> = (0..steps - 1)
        .into_par_iter()
        .map_init(Vec::new, |cells, k| {
            let mut out = StepOut::default();
            let (t0, t1) = (pos.times[k], pos.times[k + 1]);
            let p0 = &pos.positions[k * n..(k + 1) * n];
            let p1 = &pos.positions[(k + 1) * n..(k + 2) * n];
            broad_phase(p0, p1, range, cells, |i, j| {
                let r = [p0[i][0] - p0[j][0], p0[i][1] - p0[j][1]];
                let r1 = [p1[i][0] - p1[j][0], p1[i][1] - p1[j][1]];
                let v = [(r1[0] - r[0]) / (t1 - t0), (r1[1] - r[1]) / (t1 - t0)];
                let m = well_clear_margin(r, v, wc);
                let ev = PairEvent { t_s: t0, i, j, value: m };
                out.offer(ev, (m < 0.0).then_some(ev));
            });
            out
        })
        .collect();
    reduce(outs, range)
}
