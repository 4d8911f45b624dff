//! A flight entity's samples as columns, with linear interpolation — the continuous-time model
//! the checker judges: positions move linearly between samples (what the engine's fine
//! integration step records), and hold before the first and after the last sample.

use sortie_engine::trajectory::Trajectory;

#[derive(Debug, Clone)]
pub struct Track {
    pub name: String,
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

impl Track {
    pub fn from_trajectory(tr: &Trajectory) -> Self {
        let n = tr.samples.len();
        let mut tk = Track {
            name: tr.entity.clone(),
            t: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            y: Vec::with_capacity(n),
        };
        for s in &tr.samples {
            tk.t.push(s.t_s);
            tk.x.push(s.x_m);
            tk.y.push(s.y_m);
        }
        tk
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
        let k = self.t.partition_point(|&s| s <= t) - 1;
        let k = k.min(n - 2);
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

    /// [`Self::resample`] without a copy when the grid is the track's own times.
    pub fn resample_cow<'c>(&self, col: &'c [f64], grid: &[f64]) -> std::borrow::Cow<'c, [f64]> {
        if grid.len() == self.t.len()
            && (std::ptr::eq(grid, self.t.as_slice()) || grid == self.t.as_slice())
        {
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
