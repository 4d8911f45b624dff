//! A flight entity's samples as columns, with linear interpolation — the continuous-time model
//! the checker judges: positions move linearly between samples (what the engine's fine
//! integration step records), and hold before the first and after the last sample.

use sortie_engine::trajectory::Trajectory;
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct Track {
    pub name: String,
    /// Sample times, shared with the signals built on them (no copy per atom).
    pub t: Arc<Vec<f64>>,
    /// Positions, shared with the trajectory's own columns (no copy).
    pub x: Arc<Vec<f64>>,
    pub y: Arc<Vec<f64>>,
    /// The segment the last [`Self::position`] fell in: walks in time order (a rule's leaves)
    /// find the next one without a binary search. A hint only: the result does not depend on it.
    pub hint: Hint,
}

/// A segment index remembered between look-ups (atomic, so a `Track` stays `Sync`).
#[derive(Debug, Default)]
pub struct Hint(std::sync::atomic::AtomicUsize);

impl Clone for Hint {
    fn clone(&self) -> Self {
        Hint(std::sync::atomic::AtomicUsize::new(self.get()))
    }
}

impl Hint {
    fn get(&self) -> usize {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
    fn set(&self, k: usize) {
        self.0.store(k, std::sync::atomic::Ordering::Relaxed)
    }
}

impl Track {
    pub fn from_trajectory(tr: &Trajectory) -> Self {
        // The trajectory stores its position columns contiguously and shares them by reference
        // count: no copy, no pass over rows.
        let [t, x, y] = tr.samples.shared_txy();
        Track {
            name: tr.entity.clone(),
            t,
            x,
            y,
            hint: Hint::default(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Index `k` of the segment `[t_k, t_{k+1}]` containing `t` (clamped), and the weight.
    fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.t.len();
        if n < 2 || t <= self.t[0] {
            return (0, 0.0);
        }
        if t >= self.t[n - 1] {
            return (n - 2, 1.0);
        }
        // The last k with t_k <= t: the hinted segment or the next when they hold it (then it is
        // that k: t_{k+1} > t), else by bisection.
        let ts = self.t.as_slice();
        let h = self.hint.get();
        let k = if h + 1 < n && ts[h] <= t && t < ts[h + 1] {
            h
        } else if h + 2 < n && ts[h + 1] <= t && t < ts[h + 2] {
            h + 1
        } else {
            ts.partition_point(|&s| s <= t) - 1
        };
        let k = k.min(n - 2);
        self.hint.set(k);
        (k, (t - self.t[k]) / (self.t[k + 1] - self.t[k]))
    }

    /// Position at time `t` (linear between samples).
    pub fn position(&self, t: f64) -> [f64; 2] {
        if self.t.len() == 1 {
            return [self.x[0], self.y[0]];
        }
        let (k, w) = self.locate(t);
        [
            self.x[k] + w * (self.x[k + 1] - self.x[k]),
            self.y[k] + w * (self.y[k + 1] - self.y[k]),
        ]
    }

    /// [`Self::resample`] without a copy when the grid is the track's own times, or a range of
    /// that very column (a signal sharing it; [`crate::rules`] shares only strictly increasing
    /// times, where the value at `t[k]` is `col[k]`).
    pub fn resample_cow<'c>(&self, col: &'c [f64], grid: &[f64]) -> std::borrow::Cow<'c, [f64]> {
        let t = self.t.as_slice();
        let (base, g) = (t.as_ptr() as usize, grid.as_ptr() as usize);
        let w = std::mem::size_of::<f64>();
        if !grid.is_empty()
            && g >= base
            && g + std::mem::size_of_val(grid) <= base + std::mem::size_of_val(t)
        {
            let i = (g - base) / w;
            return std::borrow::Cow::Borrowed(&col[i..i + grid.len()]);
        }
        if grid.len() == t.len() && grid == t {
            std::borrow::Cow::Borrowed(col)
        } else {
            std::borrow::Cow::Owned(self.resample(col, grid))
        }
    }

    /// Interpolate a column on a sorted grid in one pass (O(n + m)).
    pub fn resample(&self, col: &[f64], grid: &[f64]) -> Vec<f64> {
        if grid.len() == self.t.len() && grid == self.t.as_slice() {
            return col.to_vec();
        }
        let n = self.t.len();
        let mut out = Vec::with_capacity(grid.len());
        if n == 1 {
            out.resize(grid.len(), col[0]);
            return out;
        }
        let mut k = 0usize;
        for &g in grid {
            while k + 2 < n && self.t[k + 1] <= g {
                k += 1;
            }
            let v = if g <= self.t[0] {
                col[0]
            } else if g >= self.t[n - 1] {
                col[n - 1]
            } else {
                let w = (g - self.t[k]) / (self.t[k + 1] - self.t[k]);
                col[k] + w * (col[k + 1] - col[k])
            };
            out.push(v);
        }
        out
    }

    /// Hold the previous sample's value (for angles, which do not interpolate linearly).
    pub fn hold(&self, col: &[f64], grid: &[f64]) -> Vec<f64> {
        grid.iter()
            .map(|&g| col[self.t.partition_point(|&s| s <= g).saturating_sub(1)])
            .collect()
    }
}

/// Sorted union of sorted time lists, exact duplicates removed.
pub fn merge_times(lists: &[&[f64]]) -> Vec<f64> {
    match lists {
        [] => Vec::new(),
        [one] => one.to_vec(),
        _ if lists.iter().all(|l| *l == lists[0]) => lists[0].to_vec(),
        _ => {
            let mut all: Vec<f64> = lists.iter().flat_map(|l| l.iter().copied()).collect();
            all.sort_by(f64::total_cmp);
            all.dedup();
            all
        }
    }
}

/// Merge a sorted grid with extra (unsorted) times, keeping only those inside the grid's span.
pub fn insert_times(grid: Vec<f64>, mut extra: Vec<f64>) -> Vec<f64> {
    if extra.is_empty() || grid.is_empty() {
        return grid;
    }
    let (lo, hi) = (grid[0], grid[grid.len() - 1]);
    extra.retain(|t| *t > lo && *t < hi);
    extra.sort_by(f64::total_cmp);
    let mut out = Vec::with_capacity(grid.len() + extra.len());
    let (mut i, mut j) = (0, 0);
    while i < grid.len() || j < extra.len() {
        let take_grid = j >= extra.len() || (i < grid.len() && grid[i] <= extra[j]);
        let v = if take_grid {
            i += 1;
            grid[i - 1]
        } else {
            j += 1;
            extra[j - 1]
        };
        if out.last() != Some(&v) {
            out.push(v);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use sortie_engine::trajectory::{EntityKind, Region, Sample};

    /// Issue 16: a track reads the trajectory's own position columns, not copies of them (the
    /// same buffers), and still sees every row.
    #[test]
    fn a_track_shares_the_trajectorys_columns() {
        let mut tr = Trajectory::new("u", EntityKind::Vehicle);
        for k in 0..100 {
            let k = k as f64;
            tr.samples.push(Sample {
                t_s: k,
                x_m: 2.0 * k,
                y_m: -k,
                z_m: None,
                heading_rad: 0.0,
                speed_mps: 1.0,
                heading_cmd_rad: None,
                speed_cmd_mps: None,
                ptem_per_km2: 0.0,
                region: Region::A1,
                state: None,
                target_est_x_m: None,
                target_est_y_m: None,
            });
        }
        let track = Track::from_trajectory(&tr);
        assert_eq!(track.t.as_ptr(), tr.samples.ts().as_ptr());
        assert_eq!(track.x.as_ptr(), tr.samples.xs().as_ptr());
        assert_eq!(track.y.as_ptr(), tr.samples.ys().as_ptr());
        assert_eq!(track.position(10.5), [21.0, -10.5]);
        // A later write to the trajectory copies its column first: the track keeps what it read.
        let mut tr2 = tr.clone();
        tr2.samples.truncate(10);
        assert_eq!(track.x.len(), 100);
        assert_eq!(tr.samples.xs().len(), 100);
        assert_eq!(tr2.samples.xs().len(), 10);
    }
}
