//! Sliding-window minimum and maximum over a non-uniformly sampled signal in linear time
//! (Lemire's monotonic wedge, "Streaming maximum-minimum filter using no more than three
//! comparisons per element", 2006), generalised to windows given in time rather than samples.
//!
//! For every index `i`, the window is the set of indices `j` with `t_i + a <= t_j <= t_i + b`.
//! Both window ends only move forward as `i` grows, so each index enters and leaves the wedge
//! once: O(n) whatever the window length.

use std::collections::VecDeque;

/// Which extremum a wedge keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extremum {
    Min,
    Max,
}

/// For each `i`: the extremum of `values[j]` over `t_j ∈ [t_i + a, t_i + b]`, and the index `j`
/// where it is attained (the earliest on ties). An empty window gives `+∞` (min) or `−∞` (max),
/// the identities of `always` and `eventually`, and index `None`.
///
/// `times` must be non-decreasing and as long as `values`; `a <= b`.
pub fn sliding_extremum(
    times: &[f64],
    values: &[f64],
    a: f64,
    b: f64,
    which: Extremum,
) -> (Vec<f64>, Vec<Option<usize>>) {
    debug_assert_eq!(times.len(), values.len());
    let n = times.len();
    let mut out = Vec::with_capacity(n);
    let mut arg = Vec::with_capacity(n);
    let mut wedge: VecDeque<usize> = VecDeque::new();
    let mut next = 0usize; // first index not yet pushed
    // `better(x, y)`: x should evict y from the back of the wedge (keeps the earliest on ties).
    let better = |x: f64, y: f64| match which {
        Extremum::Min => x < y,
        Extremum::Max => x > y,
    };
    let identity = match which {
        Extremum::Min => f64::INFINITY,
        Extremum::Max => f64::NEG_INFINITY,
    };
    for i in 0..n {
        let lo = times[i] + a;
        let hi = times[i] + b;
        while next < n && times[next] <= hi {
            let v = values[next];
            while let Some(&back) = wedge.back() {
                if better(v, values[back]) {
                    wedge.pop_back();
                } else {
                    break;
                }
            }
            wedge.push_back(next);
            next += 1;
        }
        while let Some(&front) = wedge.front() {
            if times[front] < lo {
                wedge.pop_front();
            } else {
                break;
            }
        }
        match wedge.front() {
            Some(&j) => {
                out.push(values[j]);
                arg.push(Some(j));
            }
            None => {
                out.push(identity);
                arg.push(None);
            }
        }
    }
    (out, arg)
}

/// Suffix extremum (unbounded window `[t_i, end]`) with its index.
pub fn suffix_extremum(values: &[f64], which: Extremum) -> (Vec<f64>, Vec<Option<usize>>) {
    let n = values.len();
    let mut out = vec![0.0; n];
    let mut arg = vec![None; n];
    let mut best = match which {
        Extremum::Min => f64::INFINITY,
        Extremum::Max => f64::NEG_INFINITY,
    };
    let mut best_j: Option<usize> = None;
    for i in (0..n).rev() {
        let v = values[i];
        // `<=`/`>=` so that the earliest index wins ties.
        let take = match which {
            Extremum::Min => v <= best,
            Extremum::Max => v >= best,
        };
        if take || best_j.is_none() {
            best = v;
            best_j = Some(i);
        }
        out[i] = best;
        arg[i] = best_j;
    }
    (out, arg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force_on_an_irregular_grid() {
        let t = [0.0, 0.5, 2.0, 2.1, 3.0, 7.0, 7.5];
        let v = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0];
        let (m, _) = sliding_extremum(&t, &v, 0.5, 2.5, Extremum::Min);
        for i in 0..t.len() {
            let bf = (0..t.len())
                .filter(|&j| t[j] >= t[i] + 0.5 && t[j] <= t[i] + 2.5)
                .map(|j| v[j])
                .fold(f64::INFINITY, f64::min);
            assert_eq!(m[i], bf, "i = {i}");
        }
    }
}
