//! Sliding-window minimum and maximum over a non-uniformly sampled signal in linear time
//! (Lemire's monotonic wedge, "Streaming maximum-minimum filter using no more than three
//! comparisons per element", 2006), generalised to windows given in time rather than samples.
//!
//! For every index `i`, the window is the set of indices `j` with `t_i + a <= t_j <= t_i + b`.
//! Both window ends only move forward as `i` grows, so each index enters and leaves the wedge
//! once: O(n) whatever the window length.
//!
//! **Layout (issue 16).** The wedge is a [`Ring`]: a flat power-of-two buffer of indices with a
//! head and a tail counter (no `Option`, no `VecDeque` bookkeeping), allocated once per call
//! ([`RING_START`] slots, doubled when a wedge outgrows it: no allocation per sample). The
//! attaining index is a plain `usize` per sample, [`NONE`] for an empty window (8 bytes a
//! sample instead of the 16 of an `Option<usize>`).
//!
//! The unbounded reductions ([`suffix_extremum`]) are the backward scan, in blocks: a block
//! none of whose samples changes the running extremum (one vector comparison, `pulp`, safe
//! code with runtime dispatch) is filled, the others scanned sample by sample.

use pulp::{Arch, Simd, WithSimd};

/// The index of an empty window (no sample attains its identity `±∞`).
pub const NONE: usize = usize::MAX;

/// Which extremum a wedge keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extremum {
    Min,
    Max,
}

impl Extremum {
    fn identity(self) -> f64 {
        match self {
            Extremum::Min => f64::INFINITY,
            Extremum::Max => f64::NEG_INFINITY,
        }
    }
}

/// A double-ended queue of indices in a flat power-of-two buffer: `head` and `tail` count pushes
/// and pops from the front and back, the slot of a count `k` is `k & mask`.
#[derive(Debug, Clone)]
pub struct Ring {
    buf: Vec<usize>,
    mask: usize,
    head: usize,
    tail: usize,
}

impl Ring {
    /// A ring that holds `cap` indices without growing.
    pub fn with_capacity(cap: usize) -> Self {
        let size = cap.max(2).next_power_of_two();
        Ring {
            buf: vec![0; size],
            mask: size - 1,
            head: 0,
            tail: 0,
        }
    }
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.head == self.tail
    }
    #[inline]
    pub fn len(&self) -> usize {
        self.tail - self.head
    }
    #[inline]
    pub fn front(&self) -> Option<usize> {
        (!self.is_empty()).then(|| self.buf[self.head & self.mask])
    }
    #[inline]
    pub fn back(&self) -> Option<usize> {
        (!self.is_empty()).then(|| self.buf[(self.tail - 1) & self.mask])
    }
    #[inline]
    pub fn pop_front(&mut self) {
        debug_assert!(!self.is_empty());
        self.head += 1;
    }
    #[inline]
    pub fn pop_back(&mut self) {
        debug_assert!(!self.is_empty());
        self.tail -= 1;
    }
    #[inline]
    pub fn push_back(&mut self, j: usize) {
        if self.len() == self.buf.len() {
            self.grow();
        }
        self.buf[self.tail & self.mask] = j;
        self.tail += 1;
    }
    #[cold]
    fn grow(&mut self) {
        let n = self.len();
        let mut buf = vec![0; 2 * self.buf.len()];
        for (k, slot) in buf.iter_mut().take(n).enumerate() {
            *slot = self.buf[(self.head + k) & self.mask];
        }
        self.buf = buf;
        self.mask = self.buf.len() - 1;
        self.head = 0;
        self.tail = n;
    }
}

/// The ring's first size: a window rarely holds more than this many wedge entries (a monotone
/// run); a longer one doubles the ring, so at most log₂ of its length allocations a call.
pub const RING_START: usize = 1024;

/// For each `i`: the extremum of `values[j]` over `t_j ∈ [t_i + a, t_i + b]`, and the index `j`
/// where it is attained (the earliest on ties). An empty window gives `+∞` (min) or `−∞` (max),
/// the identities of `always` and `eventually`, and index [`NONE`].
///
/// `times` must be non-decreasing and as long as `values`; `a <= b`.
pub fn sliding_extremum(
    times: &[f64],
    values: &[f64],
    a: f64,
    b: f64,
    which: Extremum,
) -> (Vec<f64>, Vec<usize>) {
    debug_assert_eq!(times.len(), values.len());
    match which {
        Extremum::Min => slide(times, values, a, b, |x, y| x < y, which.identity()),
        Extremum::Max => slide(times, values, a, b, |x, y| x > y, which.identity()),
    }
}

/// The wedge of [`sliding_extremum`]; `better(x, y)`: x evicts y from the back of the wedge
/// (strict, so the earliest index stays on ties).
#[inline(always)]
fn slide(
    times: &[f64],
    values: &[f64],
    a: f64,
    b: f64,
    better: impl Fn(f64, f64) -> bool,
    identity: f64,
) -> (Vec<f64>, Vec<usize>) {
    let n = times.len().min(values.len());
    let (times, values) = (&times[..n], &values[..n]);
    let mut out = Vec::with_capacity(n);
    let mut arg = Vec::with_capacity(n);
    let mut wedge = Ring::with_capacity(RING_START);
    let mut next = 0usize; // first index not yet pushed
    for &ti in times {
        let lo = ti + a;
        let hi = ti + b;
        while next < n && times[next] <= hi {
            let v = values[next];
            while let Some(back) = wedge.back() {
                if better(v, values[back]) {
                    wedge.pop_back();
                } else {
                    break;
                }
            }
            wedge.push_back(next);
            next += 1;
        }
        while let Some(front) = wedge.front() {
            if times[front] < lo {
                wedge.pop_front();
            } else {
                break;
            }
        }
        match wedge.front() {
            Some(j) => {
                out.push(values[j]);
                arg.push(j);
            }
            None => {
                out.push(identity);
                arg.push(NONE);
            }
        }
    }
    (out, arg)
}

/// Suffix extremum (unbounded window `[t_i, end]`) with its index (the earliest on ties).
pub fn suffix_extremum(values: &[f64], which: Extremum) -> (Vec<f64>, Vec<usize>) {
    let n = values.len();
    let mut out = vec![0.0; n];
    let mut arg = vec![0usize; n];
    Arch::new().dispatch(Suffix {
        values,
        out: &mut out,
        arg: &mut arg,
        min: which == Extremum::Min,
    });
    (out, arg)
}

/// Samples per block of [`Suffix`] (a multiple of every lane count).
const BLOCK: usize = 64;

/// The backward scan from the state `(best, best_j)` over `values[lo..hi]`: a sample is taken
/// when `take(v, best)` (`<=` / `>=`, so the earliest index wins ties). The state after.
#[inline(always)]
fn scan(
    values: &[f64],
    out: &mut [f64],
    arg: &mut [usize],
    (lo, hi): (usize, usize),
    (mut best, mut best_j): (f64, usize),
    take: impl Fn(f64, f64) -> bool,
) -> (f64, usize) {
    for i in (lo..hi).rev() {
        let v = values[i];
        if take(v, best) {
            best = v;
            best_j = i;
        }
        out[i] = best;
        arg[i] = best_j;
    }
    (best, best_j)
}

/// [`suffix_extremum`]'s kernel. The plain backward scan (the last sample taken whatever it
/// is, then `v <= best` / `v >= best`), block by block from the end: a block where no sample
/// would be taken — one vector comparison of its samples with the running extremum, `pulp`'s
/// runtime dispatch to AVX-512 / AVX2 / SSE2 — is filled with the running value and index;
/// the others are scanned sample by sample. The comparison is the scan's own (`<=`, false for
/// a NaN on either side), so values and indices are the plain scan's bit for bit, NaN
/// included.
struct Suffix<'a> {
    values: &'a [f64],
    out: &'a mut [f64],
    arg: &'a mut [usize],
    min: bool,
}

impl WithSimd for Suffix<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, s: S) {
        let Suffix {
            values,
            out,
            arg,
            min,
        } = self;
        if min {
            suffix_blocks(
                s,
                values,
                out,
                arg,
                |v, b| v <= b,
                |v, b| s.less_than_or_equal_f64s(v, b),
            );
        } else {
            suffix_blocks(
                s,
                values,
                out,
                arg,
                |v, b| v >= b,
                |v, b| s.greater_than_or_equal_f64s(v, b),
            );
        }
    }
}

#[inline(always)]
fn suffix_blocks<S: Simd>(
    s: S,
    values: &[f64],
    out: &mut [f64],
    arg: &mut [usize],
    take: impl Fn(f64, f64) -> bool + Copy,
    take_lanes: impl Fn(S::f64s, S::f64s) -> S::m64s,
) {
    let n = values.len();
    let Some(&last) = values.last() else {
        return;
    };
    let whole = n / BLOCK * BLOCK;
    // The partial block at the end, then whole blocks backwards.
    let mut state = scan(values, out, arg, (whole, n), (last, n - 1), take);
    if whole == n {
        // No partial block: the last whole block starts the scan.
        state = scan(values, out, arg, (n - BLOCK, n), (last, n - 1), take);
    }
    let top = if whole == n { n - BLOCK } else { whole };
    for lo in (0..top).step_by(BLOCK).rev() {
        let hi = lo + BLOCK;
        let c = s.splat_f64s(state.0);
        let (lanes, tail) = S::as_simd_f64s(&values[lo..hi]);
        let mut any = s.less_than_f64s(c, c); // all false
        for &x in lanes {
            any = s.or_m64s(any, take_lanes(x, c));
        }
        let none =
            s.first_true_m64s(any) == S::F64_LANES && !tail.iter().any(|&v| take(v, state.0));
        if none {
            out[lo..hi].fill(state.0);
            arg[lo..hi].fill(state.1);
        } else {
            state = scan(values, out, arg, (lo, hi), state, take);
        }
    }
}
