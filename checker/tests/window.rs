//! The sliding and unbounded window extrema (`sortie_checker::window`, issue 16's ring wedge)
//! against a brute-force oracle: for every sample, every sample of its window scanned in order,
//! the extremum and the earliest index attaining it. Values come from a small set of integers
//! (many ties) or from a continuous range; times are non-decreasing with repeated instants;
//! windows are zero-length, negative, longer than the signal, or unbounded.
//!
//! Run longer with `PROPTEST_CASES=100000 cargo test -p sortie-checker --test window`.

use proptest::prelude::*;
use sortie_checker::window::{Extremum, NONE, Ring, sliding_extremum, suffix_extremum};

fn brute(times: &[f64], values: &[f64], a: f64, b: f64, which: Extremum) -> (Vec<f64>, Vec<usize>) {
    let n = times.len();
    let (mut out, mut arg) = (Vec::new(), Vec::new());
    for i in 0..n {
        let mut best: Option<(f64, usize)> = None;
        for j in 0..n {
            if times[j] >= times[i] + a && times[j] <= times[i] + b {
                let v = values[j];
                let better = match (best, which) {
                    (None, _) => true,
                    (Some((bv, _)), Extremum::Min) => v < bv,
                    (Some((bv, _)), Extremum::Max) => v > bv,
                };
                if better {
                    best = Some((v, j));
                }
            }
        }
        match best {
            Some((v, j)) => {
                out.push(v);
                arg.push(j);
            }
            None => {
                out.push(match which {
                    Extremum::Min => f64::INFINITY,
                    Extremum::Max => f64::NEG_INFINITY,
                });
                arg.push(NONE);
            }
        }
    }
    (out, arg)
}

/// Non-decreasing times (steps of 0 allowed) and values, tied or continuous.
fn signal() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (0..60usize, any::<bool>()).prop_flat_map(|(n, ties)| {
        let values = if ties {
            proptest::collection::vec((0..4i32).prop_map(f64::from), n).boxed()
        } else {
            proptest::collection::vec(-1e3..1e3f64, n).boxed()
        };
        (
            proptest::collection::vec(prop_oneof![Just(0.0), Just(0.5), 0.0..2.0f64], n),
            values,
        )
            .prop_map(|(dts, v)| {
                let mut t = -3.0;
                let times = dts
                    .iter()
                    .map(|dt| {
                        t += dt;
                        t
                    })
                    .collect();
                (times, v)
            })
    })
}

fn window() -> impl Strategy<Value = (f64, f64)> {
    prop_oneof![
        // Zero-length windows, at and off the samples.
        (-3.0..3.0f64).prop_map(|a| (a, a)),
        Just((0.0, 0.0)),
        Just((0.5, 0.5)),
        // Ordinary and negative (past) windows.
        (-5.0..5.0f64, 0.0..6.0f64).prop_map(|(a, w)| (a, a + w)),
        // Longer than any signal here, and unbounded.
        (-1.0..1.0f64).prop_map(|a| (a, a + 1e4)),
        (-200.0..0.0f64).prop_map(|a| (a, f64::INFINITY)),
        Just((f64::NEG_INFINITY, f64::INFINITY)),
    ]
}

fn which() -> impl Strategy<Value = Extremum> {
    prop_oneof![Just(Extremum::Min), Just(Extremum::Max)]
}

proptest! {
    #[test]
    fn sliding_matches_brute_force((t, v) in signal(), (a, b) in window(), w in which()) {
        let (out, arg) = sliding_extremum(&t, &v, a, b, w);
        let (bo, ba) = brute(&t, &v, a, b, w);
        prop_assert_eq!(out.len(), t.len());
        for i in 0..t.len() {
            prop_assert_eq!(out[i].to_bits(), bo[i].to_bits(), "value at {}", i);
            prop_assert_eq!(arg[i], ba[i], "index at {}", i);
        }
    }

    #[test]
    fn suffix_matches_brute_force((t, v) in signal(), w in which()) {
        // The suffix of index i is the samples i.., whatever their times: strictly increasing
        // integer times make the brute force's window [t_i, ∞) exactly that.
        let idx: Vec<f64> = (0..t.len()).map(|k| k as f64).collect();
        let (out, arg) = suffix_extremum(&v, w);
        let (bo, ba) = brute(&idx, &v, 0.0, f64::INFINITY, w);
        for i in 0..t.len() {
            prop_assert_eq!(out[i].to_bits(), bo[i].to_bits(), "value at {}", i);
            prop_assert_eq!(arg[i], ba[i], "index at {}", i);
        }
    }

    /// The ring against a plain model of a deque (a `Vec` with a moving front), through growth.
    #[test]
    fn ring_is_a_deque(cap in 0..9usize, ops in proptest::collection::vec(0..4u8, 0..200)) {
        let mut ring = Ring::with_capacity(cap);
        let (mut model, mut front) = (Vec::new(), 0usize);
        let mut next = 0usize;
        for op in ops {
            match op {
                0 | 1 => {
                    ring.push_back(next);
                    model.push(next);
                    next += 1;
                }
                2 if model.len() > front => {
                    ring.pop_front();
                    front += 1;
                }
                3 if model.len() > front => {
                    ring.pop_back();
                    model.pop();
                }
                _ => {}
            }
            prop_assert_eq!(ring.len(), model.len() - front);
            prop_assert_eq!(ring.front(), model.get(front).copied().filter(|_| model.len() > front));
            prop_assert_eq!(ring.back(), model.last().copied().filter(|_| model.len() > front));
        }
    }
}

/// Large windows over a long, tied signal (the ring is sized by the widest window, so this
/// crosses the ring's wrap-around many times).
#[test]
fn long_signal_wraps_the_ring() {
    let n = 3000;
    let t: Vec<f64> = (0..n).map(|k| (k / 3) as f64 * 0.25).collect();
    let v: Vec<f64> = (0..n).map(|k| ((k * 7919) % 13) as f64).collect();
    for &(a, b) in &[(0.0, 10.0), (-4.0, 3.0), (2.0, 2.0), (0.0, 1e9)] {
        for w in [Extremum::Min, Extremum::Max] {
            let (out, arg) = sliding_extremum(&t, &v, a, b, w);
            let (bo, ba) = brute(&t, &v, a, b, w);
            assert_eq!(out, bo, "a = {a}, b = {b}");
            assert_eq!(arg, ba, "a = {a}, b = {b}");
        }
    }
    for w in [Extremum::Min, Extremum::Max] {
        let idx: Vec<f64> = (0..n).map(|k| k as f64).collect();
        let (out, arg) = suffix_extremum(&v, w);
        let (bo, ba) = brute(&idx, &v, 0.0, f64::INFINITY, w);
        assert_eq!(out, bo);
        assert_eq!(arg, ba);
    }
}
