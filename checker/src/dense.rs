//! Exact continuous-time robust semantics of Sortie's rules over piecewise-linear signals — the
//! algorithm of Donzé, Ferrère and Maler ("Efficient robust monitoring for STL", CAV 2013):
//! the robustness of every sub-formula is itself a piecewise-linear signal, computed operator by
//! operator in time linear in the number of pieces.
//!
//! * A signal is a [`Pl`]: vertices `(t_i, v_i)` with non-decreasing times, linear in between.
//!   Two vertices at the same time are a jump (a held heading, a step envelope); the semantics is
//!   that of the signal's *closure* — an `always` over an interval sees both one-sided limits of
//!   a jump inside it.
//! * `not`: negation. `and` / `or` / `implies`: pointwise min / max over the union of both
//!   signals' vertices, plus every time where the two cross (they are linear in between, so the
//!   crossing is exact).
//! * `always [a, b]` / `eventually [a, b]` at τ: the min / max over `[τ + a, τ + b]`. Between the
//!   instants where a vertex enters or leaves the window (`t_k − b`, `t_k − a`), the set of
//!   vertices inside is constant (its extremum kept by a monotone wedge) and the values at the
//!   window's two ends are linear in τ: the result is the min / max of two lines and a
//!   constant, exact with its crossings. `historically` / `once` are the same with the window
//!   `[τ − b, τ − a]`.
//! * `φ until [a, b] ψ` = `always [0, a] φ and eventually [a, b] ψ and (φ until ψ)(τ + a)` (DFM
//!   2013, §4), the unbounded `until` by one backward pass over the pieces, exact on each piece
//!   (there `min(φ, ψ)` is concave, so its running supremum is known in closed form). `since`
//!   is `until` in reversed time.
//!
//! Domains. Every sub-formula is defined on an interval: an atom where its vehicles have flight
//! (the span of their samples), a windowed operator at those τ whose window meets its body's
//! domain (a window reaching past the end covers the recorded part). A rule whose formula is
//! not defined at the mission start is *not evaluable* (its window holds no flight) — the caller
//! decides what that means. Only the range a parent needs is computed (the top level needs one
//! instant), so `always`, `eventually [0, 800 s]` over a long flight cost one pass.
// `!(a <= b)` is meant where it is written: it is true when either side is NaN, which the
// monitor must treat as a failed comparison (an undefined signal never satisfies an ordering).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use sortie_engine::plan::{Formula, Window};
use std::sync::Arc;

/// A column of a signal (its vertex times or values): its own, or a shared column seen through
/// a range (the flight's sample times, which every atom on that grid reads; an atom's values,
/// which each evaluation of a rule reads again) — cloning a shared column costs nothing.
#[derive(Debug, Clone)]
pub enum Col {
    Own(Vec<f64>),
    Shared {
        all: Arc<Vec<f64>>,
        lo: usize,
        hi: usize,
    },
}

impl Default for Col {
    fn default() -> Self {
        Col::Own(Vec::new())
    }
}

impl std::ops::Deref for Col {
    type Target = [f64];
    #[inline]
    fn deref(&self) -> &[f64] {
        match self {
            Col::Own(v) => v,
            Col::Shared { all, lo, hi } => &all[*lo..*hi],
        }
    }
}

impl PartialEq for Col {
    fn eq(&self, o: &Col) -> bool {
        self.same(o)
    }
}

impl From<Vec<f64>> for Col {
    fn from(v: Vec<f64>) -> Self {
        Col::Own(v)
    }
}

impl From<Arc<Vec<f64>>> for Col {
    fn from(all: Arc<Vec<f64>>) -> Self {
        let hi = all.len();
        Col::Shared { all, lo: 0, hi }
    }
}

impl Col {
    /// `all[lo..hi]`, shared.
    pub fn range(all: &Arc<Vec<f64>>, lo: usize, hi: usize) -> Self {
        Col::Shared {
            all: all.clone(),
            lo,
            hi,
        }
    }
    /// The column to write to (a shared one is copied first).
    #[inline]
    pub fn make_mut(&mut self) -> &mut Vec<f64> {
        if let Col::Shared { .. } = self {
            *self = Col::Own(self.to_vec());
        }
        match self {
            Col::Own(v) => v,
            Col::Shared { .. } => unreachable!("made own above"),
        }
    }
    /// Append a value (only builders push).
    #[inline]
    pub fn push(&mut self, t: f64) {
        self.make_mut().push(t);
    }
    /// The same times (the same column and range: O(1); else compared).
    #[inline]
    pub fn same(&self, o: &Col) -> bool {
        let (a, b): (&[f64], &[f64]) = (self, o);
        (a.len() == b.len() && std::ptr::eq(a.as_ptr(), b.as_ptr())) || a == b
    }
    /// Make the column shareable (moves an own column behind an `Arc`, no copy).
    pub fn share(&mut self) {
        if let Col::Own(v) = self {
            let all = Arc::new(std::mem::take(v));
            *self = all.into();
        }
    }
    /// A sub-range `[i0, i1)`, shared when the column is.
    fn sub(&self, i0: usize, i1: usize) -> Col {
        match self {
            Col::Own(v) => Col::Own(v[i0..i1].to_vec()),
            Col::Shared { all, lo, .. } => Col::range(all, lo + i0, lo + i1),
        }
    }
}

/// A piecewise-linear signal (closure semantics at jumps; see the module doc).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pl {
    pub t: Col,
    pub v: Col,
}

impl Pl {
    pub fn with_capacity(n: usize) -> Self {
        Pl {
            t: Col::Own(Vec::with_capacity(n)),
            v: Col::Own(Vec::with_capacity(n)),
        }
    }
    /// A signal from its columns (of equal length).
    pub fn on(t: impl Into<Col>, v: impl Into<Col>) -> Self {
        let (t, v) = (t.into(), v.into());
        assert_eq!(t.len(), v.len(), "a signal's columns have equal lengths");
        Pl { t, v }
    }
    /// Make both columns shareable (no copy), so that clones cost nothing.
    pub fn share(&mut self) {
        self.t.share();
        self.v.share();
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// First and last time.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((*self.t.first()?, *self.t.last()?))
    }
    /// Append a vertex, dropping exact repeats.
    #[inline]
    pub fn push(&mut self, t: f64, v: f64) {
        if let (Some(&lt), Some(&lv)) = (self.t.last(), self.v.last())
            && lt == t
            && (lv == v || (lv.is_nan() && v.is_nan()))
        {
            return;
        }
        self.t.push(t);
        self.v.push(v);
    }
    /// Value just after `t` (the right limit; at the last vertex, its value). `None` outside.
    pub fn right(&self, t: f64) -> Option<f64> {
        let (a, b) = self.span()?;
        if t < a || t > b {
            return None;
        }
        let n = self.t.len();
        let k = self.t.partition_point(|&s| s <= t);
        if k >= n {
            return Some(self.v[n - 1]);
        }
        let i = k - 1;
        Some(lerp(self.t[i], self.v[i], self.t[k], self.v[k], t))
    }
    /// Value just before `t` (the left limit; at the first vertex, its value).
    pub fn left(&self, t: f64) -> Option<f64> {
        let (a, b) = self.span()?;
        if t < a || t > b {
            return None;
        }
        let k = self.t.partition_point(|&s| s < t);
        if k == 0 {
            return Some(self.v[0]);
        }
        let i = k - 1;
        Some(lerp(self.t[i], self.v[i], self.t[k], self.v[k], t))
    }
    /// Time reversal `t → −t`.
    pub fn reversed(&self) -> Pl {
        Pl {
            t: self.t.iter().rev().map(|t| -t).collect::<Vec<f64>>().into(),
            v: self.v.iter().rev().copied().collect::<Vec<f64>>().into(),
        }
    }
    /// The signal restricted to `[lo, hi]` (interpolated at the ends).
    pub fn clip(&self, lo: f64, hi: f64) -> Pl {
        let Some((a, b)) = self.span() else {
            return Pl::default();
        };
        let (lo, hi) = (lo.max(a), hi.min(b));
        if lo > hi {
            return Pl::default();
        }
        if lo <= a && hi >= b {
            return self.clone();
        }
        let mut out = Pl::default();
        out.push(lo, self.right(lo).unwrap_or(f64::NAN));
        let i0 = self.t.partition_point(|&s| s <= lo);
        let i1 = self.t.partition_point(|&s| s < hi);
        for i in i0..i1 {
            out.push(self.t[i], self.v[i]);
        }
        if hi > lo {
            out.push(hi, self.left(hi).unwrap_or(f64::NAN));
        }
        out
    }
    /// `g(t) = f(t + a)`.
    fn shifted(self, a: f64) -> Pl {
        Pl {
            t: self.t.iter().map(|t| t - a).collect::<Vec<f64>>().into(),
            v: self.v,
        }
    }
}

#[inline]
fn lerp(t0: f64, v0: f64, t1: f64, v1: f64, t: f64) -> f64 {
    if t1 <= t0 {
        return v1;
    }
    if t <= t0 {
        return v0;
    }
    if t >= t1 {
        return v1;
    }
    v0 + (v1 - v0) * ((t - t0) / (t1 - t0))
}

/// Crossing time of two lines given by their values at `u` and `w`, strictly inside.
#[inline]
fn crossing(u: f64, w: f64, d0: f64, d1: f64) -> Option<f64> {
    if (d0 < 0.0 && d1 > 0.0) || (d0 > 0.0 && d1 < 0.0) {
        let s = d0 / (d0 - d1);
        let t = u + (w - u) * s;
        (t > u && t < w).then_some(t)
    } else {
        None
    }
}

/// A line on `[u, w]` by its end values.
#[derive(Debug, Clone, Copy)]
struct Line {
    a: f64,
    b: f64,
}

impl Line {
    fn at(&self, u: f64, w: f64, t: f64) -> f64 {
        lerp(u, self.a, w, self.b, t)
    }
}

/// Emit `h` on `[u, w]` where `h` is a min/max combination of `lines` (PL with breakpoints
/// among their pairwise crossings): vertices at `u`, the crossings and `w`.
fn emit(out: &mut Pl, u: f64, w: f64, lines: &[Line], h: impl Fn(&dyn Fn(usize) -> f64) -> f64) {
    let mut cand = [0.0f64; 12];
    let mut nc = 0;
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            if let Some(t) = crossing(u, w, lines[i].a - lines[j].a, lines[i].b - lines[j].b)
                && nc < cand.len()
            {
                cand[nc] = t;
                nc += 1;
            }
        }
    }
    let cs = &mut cand[..nc];
    cs.sort_by(f64::total_cmp);
    let val = |t: f64| h(&|k: usize| lines[k].at(u, w, t));
    out.push(u, val(u));
    for &t in cs.iter() {
        out.push(t, val(t));
    }
    if w > u {
        out.push(w, val(w));
    }
}

/// Min or max.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ext {
    Min,
    Max,
}

impl Ext {
    #[inline]
    fn pick(self, a: f64, b: f64) -> f64 {
        // NaN-propagating (a NaN is reported, never skipped).
        if a.is_nan() || b.is_nan() {
            return f64::NAN;
        }
        match self {
            Ext::Min => a.min(b),
            Ext::Max => a.max(b),
        }
    }
    #[inline]
    fn better(self, a: f64, b: f64) -> bool {
        match self {
            Ext::Min => a < b,
            Ext::Max => a > b,
        }
    }
}

/// A cursor over a [`Pl`]'s segments of positive length.
struct Cursor<'a> {
    t: &'a [f64],
    v: &'a [f64],
    i: usize,
}

impl<'a> Cursor<'a> {
    fn new(p: &'a Pl) -> Self {
        Cursor {
            t: &p.t,
            v: &p.v,
            i: 0,
        }
    }
    /// Move to the segment `[t_i, t_{i+1}]`, `t_i <= u < t_{i+1}`.
    #[inline]
    fn seek(&mut self, u: f64) {
        let n = self.t.len();
        while self.i + 2 < n && self.t[self.i + 1] <= u {
            self.i += 1;
        }
        while self.i + 2 < n && self.t[self.i + 1] <= self.t[self.i] {
            self.i += 1;
        }
    }
    #[inline]
    fn next_break(&self) -> f64 {
        self.t[self.i + 1]
    }
    #[inline]
    fn at(&self, t: f64) -> f64 {
        let (i, ts, vs) = (self.i, self.t, self.v);
        lerp(ts[i], vs[i], ts[i + 1], vs[i + 1], t)
    }
}

/// An output signal built vertex by vertex that keeps sharing the time column of `base` (from
/// index `k0`) as long as its vertices are exactly `base`'s: a combination of atoms on one grid
/// writes only its value column, and copies the times once, at its first crossing.
struct Out<'a> {
    base: &'a Col,
    bs: &'a [f64],
    k0: usize,
    t: Option<Vec<f64>>,
    v: Vec<f64>,
    cap: usize,
}

impl<'a> Out<'a> {
    fn new(base: &'a Col, k0: usize, cap: usize) -> Self {
        Out {
            base,
            bs: base,
            k0,
            t: None,
            v: Vec::with_capacity(cap),
            cap,
        }
    }
    /// [`Pl::push`]: a vertex, exact repeats dropped.
    #[inline]
    fn push(&mut self, t: f64, v: f64) {
        if let Some(&lv) = self.v.last() {
            let lt = match &self.t {
                Some(ts) => ts[ts.len() - 1],
                None => self.bs[self.k0 + self.v.len() - 1],
            };
            if lt == t && (lv == v || (lv.is_nan() && v.is_nan())) {
                return;
            }
        }
        match &mut self.t {
            Some(ts) => ts.push(t),
            None => {
                let k = self.k0 + self.v.len();
                if !(k < self.bs.len() && self.bs[k] == t) {
                    let mut ts = Vec::with_capacity(self.cap.max(self.v.len() + 16));
                    ts.extend_from_slice(&self.bs[self.k0..k]);
                    ts.push(t);
                    self.t = Some(ts);
                }
            }
        }
        self.v.push(v);
    }
    fn finish(self) -> Pl {
        let t = match self.t {
            Some(ts) => Col::Own(ts),
            None => self.base.sub(self.k0, self.k0 + self.v.len()),
        };
        Pl {
            t,
            v: Col::Own(self.v),
        }
    }
}

/// Pointwise min/max of two signals over their common domain, exact with crossings.
pub fn combine(a: &Pl, b: &Pl, ext: Ext) -> Pl {
    combine_signed(a, 1.0, b, ext)
}

/// [`combine`] of `sa · a` (`sa` = ±1: `implies` negates its left operand) and `b`.
fn combine_signed(a: &Pl, sa: f64, b: &Pl, ext: Ext) -> Pl {
    let (Some((a0, a1)), Some((b0, b1))) = (a.span(), b.span()) else {
        return Pl::default();
    };
    let (s0, s1) = (a0.max(b0), a1.min(b1));
    if s0 > s1 {
        return Pl::default();
    }
    if s0 == s1 || a.len() < 2 || b.len() < 2 {
        let mut out = Pl::default();
        let (va, vb) = (a.right(s0), b.right(s0));
        if let (Some(x), Some(y)) = (va, vb) {
            out.push(s0, ext.pick(sa * x, y));
        }
        return out;
    }
    // The same vertex times (atoms on one grid): one pass, crossings inserted.
    if a.t.same(&b.t) {
        let (ta, va, vb, n) = (&a.t[..], &a.v[..], &b.v[..], a.len());
        let mut out = Out::new(&a.t, 0, n + 16);
        let (mut px, mut py) = (0.0, 0.0);
        for i in 0..n {
            let (x, y) = (sa * va[i], vb[i]);
            if i > 0
                && ta[i] > ta[i - 1]
                && let Some(tc) = crossing(ta[i - 1], ta[i], px - py, x - y)
            {
                out.push(tc, lerp(ta[i - 1], px, ta[i], x, tc));
            }
            out.push(ta[i], ext.pick(x, y));
            (px, py) = (x, y);
        }
        return out.finish();
    }
    if let Some(p) = merge_walk(a, sa, b, ext, s0, s1) {
        return p;
    }
    // Jumps (repeated times) on different grids: segment by segment.
    let mut out = Pl::with_capacity(a.len() + b.len());
    for [u, w, au, aw, bu, bw] in pieces(a, b) {
        let (au, aw) = (sa * au, sa * aw);
        out.push(u, ext.pick(au, bu));
        if let Some(tc) = crossing(u, w, au - bu, aw - bw) {
            out.push(tc, lerp(u, au, w, aw, tc));
        }
        out.push(w, ext.pick(aw, bw));
    }
    out
}

/// [`combine_signed`] on `[s0, s1]` (`s0 < s1`) of two signals on different grids without
/// jumps: one walk over the sorted union of their vertices (each value at the other's vertex
/// interpolated on its segment), crossings between consecutive vertices inserted. The same
/// vertices, values and crossings as the segment-by-segment walk. `None` when a repeated time
/// (a jump) is met.
fn merge_walk(a: &Pl, sa: f64, b: &Pl, ext: Ext, s0: f64, s1: f64) -> Option<Pl> {
    let (ta, va, tb, vb) = (&a.t[..], &a.v[..], &b.t[..], &b.v[..]);
    let (na, nb) = (ta.len(), tb.len());
    let mut i = ta.partition_point(|&s| s < s0);
    let mut j = tb.partition_point(|&s| s < s0);
    let ia_end = ta.partition_point(|&s| s <= s1);
    let jb_end = tb.partition_point(|&s| s <= s1);
    // Build on the grid with more vertices in the range (the likelier superset).
    let a_base = ia_end - i >= jb_end - j;
    let cap = (ia_end - i).max(jb_end - j) + 16;
    let mut out = if a_base {
        Out::new(&a.t, i, cap)
    } else {
        Out::new(&b.t, j, cap)
    };
    let (mut tp, mut xp, mut yp) = (f64::NAN, 0.0, 0.0);
    loop {
        let tn = match (i < ia_end, j < jb_end) {
            (true, true) => ta[i].min(tb[j]),
            (true, false) => ta[i],
            (false, true) => tb[j],
            (false, false) => break,
        };
        // a at tn: its vertex, or on its segment (ta[i-1] < tn < ta[i]).
        let x = if i < na && ta[i] == tn {
            if i + 1 < na && !(ta[i + 1] > ta[i]) {
                return None;
            }
            i += 1;
            sa * va[i - 1]
        } else {
            sa * lerp(ta[i - 1], va[i - 1], ta[i], va[i], tn)
        };
        let y = if j < nb && tb[j] == tn {
            if j + 1 < nb && !(tb[j + 1] > tb[j]) {
                return None;
            }
            j += 1;
            vb[j - 1]
        } else {
            lerp(tb[j - 1], vb[j - 1], tb[j], vb[j], tn)
        };
        if tp < tn
            && let Some(tc) = crossing(tp, tn, xp - yp, x - y)
        {
            out.push(tc, lerp(tp, xp, tn, x, tc));
        }
        out.push(tn, ext.pick(x, y));
        (tp, xp, yp) = (tn, x, y);
    }
    Some(out.finish())
}

pub fn negate(mut p: Pl) -> Pl {
    match &p.v {
        Col::Own(_) => {
            for v in p.v.make_mut() {
                *v = -*v;
            }
        }
        Col::Shared { .. } => p.v = Col::Own(p.v.iter().map(|v| -v).collect()),
    }
    p
}

#[inline]
fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() {
        return lo;
    }
    x.max(lo).min(hi)
}

/// The extremum of `f` over `[w1, w2]` (closure), `w1 <= w2` inside the domain, and the time
/// where it is attained.
pub fn extremum_on(f: &Pl, w1: f64, w2: f64, ext: Ext) -> Option<(f64, f64)> {
    let mut best = (f.right(w1)?, w1);
    let cand = |best: &mut (f64, f64), v: f64, t: f64| {
        if v.is_nan() {
            *best = (f64::NAN, t);
        } else if !best.0.is_nan() && ext.better(v, best.0) {
            *best = (v, t);
        }
    };
    let (ft, fv) = (&f.t[..], &f.v[..]);
    let i0 = ft.partition_point(|&s| s <= w1);
    let i1 = ft.partition_point(|&s| s < w2);
    for i in i0..i1 {
        cand(&mut best, fv[i], ft[i]);
    }
    if let Some(v) = f.left(w2) {
        cand(&mut best, v, w2);
    }
    if w1 == w2
        && let Some(v) = f.left(w1)
    {
        cand(&mut best, v, w1);
    }
    Some(best)
}

/// `τ ↦ ext` of `f` over `[τ + a, τ + b]` ∩ dom f, for τ in `[lo, hi]` where that window is not
/// empty. `a <= b`; `a` may be `−∞` and `b` `+∞`.
pub fn sliding(f: &Pl, a: f64, b: f64, ext: Ext, lo: f64, hi: f64) -> Pl {
    let Some((l, h)) = f.span() else {
        return Pl::default();
    };
    // Defined where the window meets the body's domain.
    let lo = lo.max(l - b);
    let hi = hi.min(h - a);
    if !(lo <= hi) {
        return Pl::default();
    }
    if lo == hi || f.len() < 2 {
        let mut out = Pl::default();
        let (w1, w2) = (clamp(lo + a, l, h), clamp(lo + b, l, h));
        if let Some((v, _)) = extremum_on(f, w1, w2, ext) {
            out.push(lo, v);
        }
        if hi > lo
            && let Some((v, _)) = extremum_on(f, clamp(hi + a, l, h), clamp(hi + b, l, h), ext)
        {
            out.push(hi, v);
        }
        return out;
    }
    let n = f.len();
    let (ft, fv) = (&f.t[..], &f.v[..]);
    let mut out = Pl::with_capacity(n + 16);
    // The flat index ring of `crate::window` (issue 16).
    let mut wedge = crate::window::Ring::with_capacity(crate::window::RING_START);
    let mut next = 0usize; // first vertex not yet pushed into the wedge
    // Breakpoints in τ: t_k − a and t_k − b, merged; both lists are sorted.
    let (mut ia, mut ib) = (0usize, 0usize);
    let next_bp = |ia: &mut usize, ib: &mut usize, after: f64| -> f64 {
        while *ia < n && !(ft[*ia] - a > after) {
            *ia += 1;
        }
        while *ib < n && !(ft[*ib] - b > after) {
            *ib += 1;
        }
        let ta = if *ia < n && a.is_finite() {
            ft[*ia] - a
        } else {
            f64::INFINITY
        };
        let tb = if *ib < n && b.is_finite() {
            ft[*ib] - b
        } else {
            f64::INFINITY
        };
        ta.min(tb)
    };
    let mut c1 = Cursor::new(f);
    let mut c2 = Cursor::new(f);
    let mut u = lo;
    loop {
        let w = next_bp(&mut ia, &mut ib, u).min(hi);
        let m = 0.5 * (u + w);
        let (w1m, w2m) = (clamp(m + a, l, h), clamp(m + b, l, h));
        // Wedge: vertices strictly inside (w1m, w2m).
        while next < n && ft[next] < w2m {
            let v = fv[next];
            while let Some(back) = wedge.back() {
                if !ext.better(fv[back], v) {
                    wedge.pop_back();
                } else {
                    break;
                }
            }
            wedge.push_back(next);
            next += 1;
        }
        while let Some(front) = wedge.front() {
            if ft[front] <= w1m {
                wedge.pop_front();
            } else {
                break;
            }
        }
        c1.seek(w1m.min(h));
        c2.seek(w2m.min(h));
        // Window ends as lines in τ on [u, w] (one-sided values on the segment holding them).
        let e1 = |t: f64| c1.at(clamp(t + a, l, h));
        let e2 = |t: f64| c2.at(clamp(t + b, l, h));
        let l1 = Line { a: e1(u), b: e1(w) };
        let l2 = Line { a: e2(u), b: e2(w) };
        match wedge.front() {
            Some(j) => {
                let mv = fv[j];
                let l3 = Line { a: mv, b: mv };
                emit(&mut out, u, w, &[l1, l2, l3], |x| {
                    ext.pick(ext.pick(x(0), x(1)), x(2))
                });
            }
            None => emit(&mut out, u, w, &[l1, l2], |x| ext.pick(x(0), x(1))),
        }
        if w >= hi || w <= u {
            break;
        }
        u = w;
    }
    out
}

/// Elementary pieces of two signals on their common domain: `(u, w, φ(u+), φ(w−), ψ(u+), ψ(w−))`.
fn pieces(a: &Pl, b: &Pl) -> Vec<[f64; 6]> {
    let (Some((a0, a1)), Some((b0, b1))) = (a.span(), b.span()) else {
        return Vec::new();
    };
    let (s0, s1) = (a0.max(b0), a1.min(b1));
    if s0 > s1 {
        return Vec::new();
    }
    if s0 == s1 || a.len() < 2 || b.len() < 2 {
        let (x, y) = (
            a.right(s0).unwrap_or(f64::NAN),
            b.right(s0).unwrap_or(f64::NAN),
        );
        return vec![[s0, s0, x, x, y, y]];
    }
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut ca, mut cb) = (Cursor::new(a), Cursor::new(b));
    let mut u = s0;
    loop {
        ca.seek(u);
        cb.seek(u);
        let w = ca.next_break().min(cb.next_break()).min(s1);
        out.push([u, w, ca.at(u), ca.at(w), cb.at(u), cb.at(w)]);
        if w >= s1 || w <= u {
            break;
        }
        u = w;
    }
    out
}

/// Unbounded `φ until ψ` at every time of the common domain:
/// `sup_{t' ≥ t} min(ψ(t'), inf_{[t, t']} φ)`.
pub fn until_unbounded(phi: &Pl, psi: &Pl) -> Pl {
    let ps = pieces(phi, psi);
    let mut rev: Vec<(f64, f64)> = Vec::with_capacity(2 * ps.len() + 4);
    let mut u_next = f64::NEG_INFINITY; // U(w+) of the piece after the current one
    let mn = |x: f64, y: f64| Ext::Min.pick(x, y);
    let mx = |x: f64, y: f64| Ext::Max.pick(x, y);
    for &[u, w, fu, fw, gu, gw] in ps.iter().rev() {
        let c = mn(fw, u_next);
        if w <= u {
            let v = mn(fu, mx(mn(fu, gu), c));
            rev.push((u, v));
            u_next = v;
            continue;
        }
        let phi_l = Line { a: fu, b: fw };
        // g = min(φ, ψ): its breakpoint and its peak p.
        let tc = crossing(u, w, fu - gu, fw - gw);
        let g = |t: f64| mn(lerp(u, fu, w, fw, t), lerp(u, gu, w, gw, t));
        let mut p = u;
        let mut gp = g(u);
        for t in [tc.unwrap_or(u), w] {
            let v = g(t);
            if v > gp {
                p = t;
                gp = v;
            }
        }
        let mut cuts = vec![u];
        if let Some(t) = tc {
            cuts.push(t);
        }
        if p > u && !cuts.contains(&p) {
            cuts.push(p);
        }
        cuts.push(w);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let mut piece_out = Pl::default();
        for k in 0..cuts.len() - 1 {
            let (s, e) = (cuts[k], cuts[k + 1]);
            let fl = Line {
                a: phi_l.at(u, w, s),
                b: phi_l.at(u, w, e),
            };
            let sl = if e <= p {
                Line { a: gp, b: gp }
            } else {
                Line { a: g(s), b: g(e) }
            };
            let cl = Line { a: c, b: c };
            let lines = if c.is_finite() {
                vec![fl, sl, cl]
            } else {
                vec![fl, sl]
            };
            emit(&mut piece_out, s, e, &lines, |x| {
                if lines.len() == 3 {
                    mn(x(0), mx(x(1), x(2)))
                } else {
                    mn(x(0), x(1))
                }
            });
        }
        for i in (0..piece_out.len()).rev() {
            rev.push((piece_out.t[i], piece_out.v[i]));
        }
        u_next = piece_out.v[0];
    }
    let mut out = Pl::with_capacity(rev.len());
    // Before ψ's domain (φ defined earlier): U(τ) = min(inf over [τ, s0] of φ, U(s0)).
    if let (Some((p0, _)), Some(&(s0, u0))) = (phi.span(), rev.last())
        && p0 < s0
    {
        let pre = sliding(&phi.clip(p0, s0), 0.0, f64::INFINITY, Ext::Min, p0, s0);
        let c = Pl {
            t: vec![p0, s0].into(),
            v: vec![u0, u0].into(),
        };
        let m = combine(&pre, &c, Ext::Min);
        for i in 0..m.len() {
            out.push(m.t[i], m.v[i]);
        }
    }
    for &(t, v) in rev.iter().rev() {
        out.push(t, v);
    }
    out
}

/// `φ until [a, b] ψ` for τ in `[lo, hi]`; `b` may be `+∞`.
pub fn until(phi: &Pl, psi: &Pl, a: f64, b: f64, lo: f64, hi: f64) -> Pl {
    // Defined at the instants where φ is.
    let Some((pl, ph)) = phi.span() else {
        return Pl::default();
    };
    let (lo, hi) = (lo.max(pl), hi.min(ph));
    if lo > hi {
        return Pl::default();
    }
    let u = until_unbounded(phi, psi);
    let Some((ul, uh)) = u.span() else {
        return Pl::default();
    };
    // U(τ + a) for τ in [lo, hi].
    let shifted = u.clip(lo + a, hi + a).shifted(a);
    if a == 0.0 && b == f64::INFINITY {
        return shifted;
    }
    let _ = (ul, uh);
    let ev = sliding(psi, a, b, Ext::Max, lo, hi);
    let mut r = combine(&shifted, &ev, Ext::Min);
    if a > 0.0 {
        let al = sliding(phi, 0.0, a, Ext::Min, lo, hi);
        r = combine(&r, &al, Ext::Min);
    }
    r
}

fn bounds(w: &Option<Window>) -> (f64, f64) {
    w.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s))
}

/// Past-time window bounds `(−b, −a)` for `[τ − b, τ − a]`.
fn past_bounds(w: &Option<Window>) -> (f64, f64) {
    w.map_or((f64::NEG_INFINITY, 0.0), |w| (-w.end_s, -w.start_s))
}

/// The window offsets `(a, b)` (`[τ + a, τ + b]`) and the extremum of `always` / `eventually`
/// / `historically` / `once`.
fn window_op(formula: &Formula, window: &Option<Window>) -> (f64, f64, Ext) {
    let (a, b) = match formula {
        Formula::Always { .. } | Formula::Eventually { .. } => bounds(window),
        _ => past_bounds(window),
    };
    let ext = match formula {
        Formula::Always { .. } | Formula::Historically { .. } => Ext::Min,
        _ => Ext::Max,
    };
    (a, b, ext)
}

/// The robustness signal of a formula and of all its sub-formulas, as evaluated.
///
/// A Boolean node (`not`, `and`, `or`, `implies`) whose operands all lie on one time column
/// and whose parent needs only its extremum over a window at one instant (an `always` or
/// `eventually` at the rule's start) is left *unbuilt*: its `pl` is empty, the parent's value
/// comes from one fused pass over the operands ([`Node::extremum`]), and its signal is built
/// from its children only when something asks for it ([`Node::signal`]). The values are the
/// same: every vertex of the built signal (the samples and the crossings of its operands) is a
/// candidate of the fused pass.
#[derive(Debug, Clone, Default)]
pub struct Node {
    pub pl: Pl,
    pub children: Vec<Node>,
    lazy: Option<Op>,
    built: std::sync::OnceLock<Pl>,
}

/// The operator of an unbuilt Boolean node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    Neg,
    Min,
    Max,
    /// `max(−x, y)`.
    Implies,
}

impl Node {
    fn leaf(pl: Pl, children: Vec<Node>) -> Node {
        Node {
            pl,
            children,
            ..Node::default()
        }
    }
    /// The node's robustness signal (built from its children on first use if unbuilt).
    pub fn signal(&self) -> &Pl {
        let Some(op) = self.lazy else {
            return &self.pl;
        };
        self.built.get_or_init(|| build(op, &self.children))
    }
    /// The span of the node's signal (of an unbuilt node: its operands' common time column).
    pub fn span(&self) -> Option<(f64, f64)> {
        match self.lazy {
            None => self.pl.span(),
            Some(_) => self.children[0].span(),
        }
    }
    /// [`Pl::right`] of the node's signal (of an unbuilt node: the operator on its operands'
    /// right limits).
    pub fn right(&self, t: f64) -> Option<f64> {
        self.side(t, true)
    }
    /// [`Pl::left`] of the node's signal.
    pub fn left(&self, t: f64) -> Option<f64> {
        self.side(t, false)
    }
    fn side(&self, t: f64, right: bool) -> Option<f64> {
        let Some(op) = self.lazy else {
            return if right {
                self.pl.right(t)
            } else {
                self.pl.left(t)
            };
        };
        let c = &self.children;
        let x = c[0].side(t, right)?;
        if op == Op::Neg {
            return Some(-x);
        }
        let y = c[1].side(t, right)?;
        Some(match op {
            Op::Min => Ext::Min.pick(x, y),
            Op::Max => Ext::Max.pick(x, y),
            _ => Ext::Max.pick(-x, y),
        })
    }
    /// [`extremum_on`] of the node's signal over `[w1, w2]`.
    pub fn extremum(&self, w1: f64, w2: f64, ext: Ext) -> Option<(f64, f64)> {
        if self.lazy.is_some()
            && let Some(r) = fused_extremum(self, w1, w2, ext)
        {
            return r;
        }
        extremum_on(self.signal(), w1, w2, ext)
    }
}

/// The signal of an unbuilt node, built as [`evaluate`] builds a Boolean node's.
fn build(op: Op, c: &[Node]) -> Pl {
    match op {
        Op::Neg => negate(c[0].signal().clone()),
        Op::Min => combine(c[0].signal(), c[1].signal(), Ext::Min),
        Op::Max => combine(c[0].signal(), c[1].signal(), Ext::Max),
        Op::Implies => combine_signed(c[0].signal(), -1.0, c[1].signal(), Ext::Max),
    }
}

/// A step of an unbuilt Boolean tree in negation normal form, in postfix order: a leaf (its
/// index; its sign is kept with its column), or min / max of the two values on top.
#[derive(Debug, Clone, Copy)]
enum Step {
    Leaf(usize),
    Min,
    Max,
}

/// The most operands a fused pass takes (a larger tree is built, then scanned).
const FUSED_MAX: usize = 8;

/// Flatten an unbuilt tree into `prog` (negations pushed to the leaves: `−min = max(−·)`,
/// exact in floating point). `None` when a leaf is not on `grid` or the tree is too large.
fn flatten<'n>(
    n: &'n Node,
    neg: bool,
    prog: &mut Vec<Step>,
    leaves: &mut Vec<(&'n [f64], f64)>,
    grid: &mut Option<&'n Col>,
) -> Option<()> {
    let Some(op) = n.lazy else {
        let p = &n.pl;
        if p.len() < 2 || leaves.len() >= FUSED_MAX {
            return None;
        }
        match grid {
            Some(g) if !g.same(&p.t) => return None,
            Some(_) => {}
            None => *grid = Some(&p.t),
        }
        prog.push(Step::Leaf(leaves.len()));
        leaves.push((&p.v, if neg { -1.0 } else { 1.0 }));
        return Some(());
    };
    let c = &n.children;
    match op {
        Op::Neg => flatten(&c[0], !neg, prog, leaves, grid),
        Op::Min | Op::Max | Op::Implies => {
            flatten(&c[0], neg ^ (op == Op::Implies), prog, leaves, grid)?;
            flatten(&c[1], neg, prog, leaves, grid)?;
            // min under a negation is a max, and the other way round; implies is a max.
            let is_min = (op == Op::Min) != neg;
            prog.push(if is_min { Step::Min } else { Step::Max });
            Some(())
        }
    }
}

/// Whether an unbuilt tree can be scanned by [`fused_extremum`].
fn fusable(n: &Node) -> bool {
    let (mut prog, mut leaves, mut grid) = (Vec::new(), Vec::new(), None);
    flatten(n, false, &mut prog, &mut leaves, &mut grid).is_some()
}

#[inline]
fn run(prog: &[Step], x: &[f64]) -> f64 {
    let mut st = [0.0f64; FUSED_MAX];
    let mut sp = 0usize;
    for s in prog {
        match *s {
            Step::Leaf(j) => {
                st[sp] = x[j];
                sp += 1;
            }
            Step::Min => {
                sp -= 1;
                st[sp - 1] = st[sp - 1].min(st[sp]);
            }
            Step::Max => {
                sp -= 1;
                st[sp - 1] = st[sp - 1].max(st[sp]);
            }
        }
    }
    st[0]
}

/// [`extremum_on`] of an unbuilt Boolean node's signal over `[w1, w2]` without building it:
/// one pass over the operands' common time column. The candidates are the right limit at
/// `w1`, every sample strictly inside, every crossing of two (signed) operands strictly inside
/// (the built signal's vertices are the samples and some of these crossings: on a sample
/// interval every operand is linear, so the signal is a min / max of lines and changes operand
/// only where two of them cross), and the left limit at `w2`; the signal's value at each is the
/// operator applied to the operands' values there. A superset of the built signal's vertices,
/// each evaluated on the signal: the same extremum, attained at the earliest such instant.
/// `None` (the caller builds the signal) when the tree is not on one column, or a value is not
/// finite (the built signal's NaN rules then apply).
fn fused_extremum(n: &Node, w1: f64, w2: f64, ext: Ext) -> Option<Option<(f64, f64)>> {
    let (mut prog, mut leaves, mut grid) = (Vec::new(), Vec::new(), None);
    flatten(n, false, &mut prog, &mut leaves, &mut grid)?;
    let t: &[f64] = grid?;
    let k = leaves.len();
    let nn = t.len();
    let (l, h) = (t[0], t[nn - 1]);
    if !(w1 >= l && w1 <= w2 && w2 <= h) {
        return None;
    }
    // One-sided values of every operand at an instant, as Pl::right / Pl::left compute them.
    let side = |s: f64, right: bool, x: &mut [f64; FUSED_MAX]| -> bool {
        let (i, kk) = if right {
            let kk = t.partition_point(|&u| u <= s);
            if kk >= nn {
                (nn - 1, None)
            } else {
                (kk - 1, Some(kk))
            }
        } else {
            let kk = t.partition_point(|&u| u < s);
            if kk == 0 {
                (0, None)
            } else {
                (kk - 1, Some(kk))
            }
        };
        let mut ok = true;
        for (j, (v, sg)) in leaves.iter().enumerate() {
            let y = match kk {
                Some(kk) => lerp(t[i], v[i], t[kk], v[kk], s),
                None => v[if right { nn - 1 } else { 0 }],
            };
            x[j] = sg * y;
            ok &= y.is_finite();
        }
        ok
    };
    let mut x = [0.0f64; FUSED_MAX];
    if !side(w1, true, &mut x) {
        return None;
    }
    let mut best = (run(&prog, &x), w1);
    let i0 = t.partition_point(|&s| s <= w1);
    let i1 = t.partition_point(|&s| s < w2);
    // Segments [t[i−1], t[i]] for i in i0 ..= i1 (i0 ≥ 1) meet (w1, w2); the crossings of
    // segment i come before the sample t[i], which is a candidate when i < i1.
    let last = i1.min(nn - 1);
    // Segment by segment (where two operands may cross, or a value is not finite).
    let exact = |from: usize, to: usize, best: &mut (f64, f64)| -> Option<()> {
        let (mut prev, mut cur) = ([0.0f64; FUSED_MAX], [0.0f64; FUSED_MAX]);
        for (j, (v, sg)) in leaves.iter().enumerate() {
            if !v[from - 1].is_finite() {
                return None;
            }
            prev[j] = sg * v[from - 1];
        }
        let mut cands = [(0.0f64, 0.0f64); FUSED_MAX * (FUSED_MAX - 1) / 2];
        for i in from..=to {
            for (j, (v, sg)) in leaves.iter().enumerate() {
                if !v[i].is_finite() {
                    return None;
                }
                cur[j] = sg * v[i];
            }
            let (ta, tb) = (t[i - 1], t[i]);
            let mut nc = 0;
            for p in 0..k {
                for q in p + 1..k {
                    if let Some(tc) = crossing(ta, tb, prev[p] - prev[q], cur[p] - cur[q])
                        && tc > w1
                        && tc < w2
                    {
                        let mut y = [0.0f64; FUSED_MAX];
                        for j in 0..k {
                            y[j] = lerp(ta, prev[j], tb, cur[j], tc);
                        }
                        cands[nc] = (tc, run(&prog, &y));
                        nc += 1;
                    }
                }
            }
            let cs = &mut cands[..nc];
            cs.sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(tc, v) in cs.iter() {
                if ext.better(v, best.0) {
                    *best = (v, tc);
                }
            }
            if i < i1 {
                let v = run(&prog, &cur);
                if ext.better(v, best.0) {
                    *best = (v, tb);
                }
            }
            prev = cur;
        }
        Some(())
    };
    // Chunks of samples: where no two operands change order and every value is finite (almost
    // everywhere), the candidates are the samples alone — the operator is applied column-wise
    // and the chunk's first extremum taken; elsewhere the chunk goes segment by segment.
    const CH: usize = 512;
    let mut st = vec![[0.0f64; CH + 1]; FUSED_MAX];
    let mut d = [0.0f64; CH + 1];
    let mut flip = [false; CH + 1];
    // The samples a0..a1 as candidates (no crossing on their segments): the operator applied
    // column-wise, then the first extremum.
    let mut plain = |a0: usize, a1: usize, best: &mut (f64, f64)| {
        let mut p0 = a0;
        while p0 < a1 {
            let p1 = (p0 + CH).min(a1);
            let len = p1 - p0;
            let mut sp = 0usize;
            for stp in &prog {
                match *stp {
                    Step::Leaf(j) => {
                        let (v, sg) = leaves[j];
                        for (o, y) in st[sp][..len].iter_mut().zip(&v[p0..p1]) {
                            *o = sg * y;
                        }
                        sp += 1;
                    }
                    Step::Min | Step::Max => {
                        sp -= 1;
                        let (lo_s, hi_s) = st.split_at_mut(sp);
                        let (acc, o) = (&mut lo_s[sp - 1][..len], &hi_s[0][..len]);
                        if matches!(stp, Step::Min) {
                            acc.iter_mut().zip(o).for_each(|(a, b)| *a = a.min(*b));
                        } else {
                            acc.iter_mut().zip(o).for_each(|(a, b)| *a = a.max(*b));
                        }
                    }
                }
            }
            let col = &st[0][..len];
            let e = match ext {
                Ext::Min => col.iter().fold(f64::INFINITY, |m, &y| m.min(y)),
                Ext::Max => col.iter().fold(f64::NEG_INFINITY, |m, &y| m.max(y)),
            };
            if ext.better(e, best.0)
                && let Some(j) = col.iter().position(|&y| y == e)
            {
                *best = (e, t[p0 + j]);
            }
            p0 = p1;
        }
    };
    let mut c0 = i0 - 1;
    while c0 < last {
        let c1 = (c0 + CH).min(last);
        let m = c1 - c0 + 1;
        let mut finite = true;
        for (v, _) in &leaves {
            finite &= v[c0..=c1]
                .iter()
                .fold(true, |ok, y| ok & (y.abs() < f64::INFINITY));
        }
        if !finite {
            exact(c0 + 1, c1, &mut best)?;
            c0 = c1;
            continue;
        }
        // flip[i]: two operands change order on the segment ending at sample c0 + i.
        flip[..m].fill(false);
        for p in 0..k {
            for q in p + 1..k {
                let ((vp, sp), (vq, sq)) = (leaves[p], leaves[q]);
                for ((dd, a), b) in d[..m].iter_mut().zip(&vp[c0..=c1]).zip(&vq[c0..=c1]) {
                    *dd = sp * a - sq * b;
                }
                for (f, w) in flip[1..m].iter_mut().zip(d[..m].windows(2)) {
                    *f |= ((w[0] < 0.0) & (w[1] > 0.0)) | ((w[0] > 0.0) & (w[1] < 0.0));
                }
            }
        }
        // Segments c0 + 1 ..= c1 in order: runs without a flip by samples, a flip exactly.
        let mut s = c0 + 1;
        while s <= c1 {
            let e = (s..=c1).find(|&i| flip[i - c0]).unwrap_or(c1 + 1);
            plain(s, e.min(i1).max(s), &mut best);
            if e > c1 {
                break;
            }
            exact(e, e, &mut best)?;
            s = e + 1;
        }
        c0 = c1;
    }
    if !side(w2, false, &mut x) {
        return None;
    }
    let v = run(&prog, &x);
    if ext.better(v, best.0) {
        best = (v, w2);
    }
    if w1 == w2 {
        // extremum_on's left limit at w1 (the same as at w2).
        if ext.better(v, best.0) {
            best = (v, w1);
        }
    }
    Some(Some(best))
}

/// An atom's robustness on `[lo, hi]`: `lower` asks for a certified lower bound (else an upper
/// bound); exact atoms return the same signal for both.
pub type AtomPl<'a, E> = dyn FnMut(&Formula, bool, f64, f64) -> Result<Pl, E> + 'a;

/// Evaluate `formula` on `[lo, hi]` ∩ `span` (possibly empty), `span` the flight's: no
/// sub-formula is evaluated at an instant outside the flight. `lower`: the side of the bound
/// wanted at the root (atoms under `not` / left of `implies` are asked for the other side).
pub fn evaluate<E>(
    formula: &Formula,
    lo: f64,
    hi: f64,
    span: (f64, f64),
    lower: bool,
    atom: &mut AtomPl<'_, E>,
) -> Result<Node, E> {
    let (lo, hi) = (lo.max(span.0), hi.min(span.1));
    if lo > hi {
        return Ok(Node::default());
    }
    let leaf = Node::leaf;
    Ok(match formula {
        Formula::Compare { .. } => leaf(atom(formula, lower, lo, hi)?, Vec::new()),
        Formula::Not(g) => {
            let mut c = evaluate(g, lo, hi, span, !lower, atom)?;
            c.pl.share();
            leaf(negate(c.pl.clone()), vec![c])
        }
        Formula::And(x, y) | Formula::Or(x, y) => {
            let (cx, cy) = (
                evaluate(x, lo, hi, span, lower, atom)?,
                evaluate(y, lo, hi, span, lower, atom)?,
            );
            let ext = if matches!(formula, Formula::And(..)) {
                Ext::Min
            } else {
                Ext::Max
            };
            leaf(combine(&cx.pl, &cy.pl, ext), vec![cx, cy])
        }
        Formula::Implies(x, y) => {
            let (cx, cy) = (
                evaluate(x, lo, hi, span, !lower, atom)?,
                evaluate(y, lo, hi, span, lower, atom)?,
            );
            leaf(combine_signed(&cx.pl, -1.0, &cy.pl, Ext::Max), vec![cx, cy])
        }
        Formula::Always { window, body }
        | Formula::Eventually { window, body }
        | Formula::Historically { window, body }
        | Formula::Once { window, body } => {
            let (a, b, ext) = window_op(formula, window);
            if lo == hi && boolean(body) {
                // One instant: only the body's extremum over one window is needed.
                let c = evaluate_unbuilt(body, lo + a, hi + b, span, lower, atom)?;
                return Ok(leaf(window_at(&c, a, b, ext, lo), vec![c]));
            }
            let c = evaluate(body, lo + a, hi + b, span, lower, atom)?;
            leaf(sliding(&c.pl, a, b, ext, lo, hi), vec![c])
        }
        Formula::Until { window, lhs, rhs } => {
            let (a, b) = bounds(window);
            let cx = evaluate(lhs, lo, hi + b, span, lower, atom)?;
            let cy = evaluate(rhs, lo + a, hi + b, span, lower, atom)?;
            let pl = until(&cx.pl, &cy.pl, a, b, lo, hi);
            leaf(pl, vec![cx, cy])
        }
        Formula::Since { window, lhs, rhs } => {
            let (a, b) = bounds(window);
            let cx = evaluate(lhs, lo - b, hi, span, lower, atom)?;
            let cy = evaluate(rhs, lo - b, hi - a, span, lower, atom)?;
            let pl = until(&cx.pl.reversed(), &cy.pl.reversed(), a, b, -hi, -lo).reversed();
            leaf(pl, vec![cx, cy])
        }
    })
}

fn boolean(f: &Formula) -> bool {
    matches!(
        f,
        Formula::Not(_) | Formula::And(..) | Formula::Or(..) | Formula::Implies(..)
    )
}

/// [`evaluate`] of a Boolean formula whose parent needs only its extremum over one window:
/// the Boolean nodes are left unbuilt when all their operands lie on one time column (see
/// [`Node`]), else built as [`evaluate`] builds them. The atoms are asked for in the same order.
fn evaluate_unbuilt<E>(
    formula: &Formula,
    lo: f64,
    hi: f64,
    span: (f64, f64),
    lower: bool,
    atom: &mut AtomPl<'_, E>,
) -> Result<Node, E> {
    let mut n = unbuilt(formula, lo, hi, span, lower, atom)?;
    if n.lazy.is_some() && !fusable(&n) {
        settle(&mut n);
    }
    Ok(n)
}

fn unbuilt<E>(
    formula: &Formula,
    lo: f64,
    hi: f64,
    span: (f64, f64),
    lower: bool,
    atom: &mut AtomPl<'_, E>,
) -> Result<Node, E> {
    let (l, h) = (lo.max(span.0), hi.min(span.1));
    if l > h {
        return Ok(Node::default());
    }
    let (op, children) = match formula {
        Formula::Not(g) => (Op::Neg, vec![unbuilt(g, lo, hi, span, !lower, atom)?]),
        Formula::And(x, y) | Formula::Or(x, y) => {
            let cx = unbuilt(x, lo, hi, span, lower, atom)?;
            let cy = unbuilt(y, lo, hi, span, lower, atom)?;
            let op = if matches!(formula, Formula::And(..)) {
                Op::Min
            } else {
                Op::Max
            };
            (op, vec![cx, cy])
        }
        Formula::Implies(x, y) => {
            let cx = unbuilt(x, lo, hi, span, !lower, atom)?;
            let cy = unbuilt(y, lo, hi, span, lower, atom)?;
            (Op::Implies, vec![cx, cy])
        }
        _ => return evaluate(formula, lo, hi, span, lower, atom),
    };
    Ok(Node {
        pl: Pl::default(),
        children,
        lazy: Some(op),
        built: std::sync::OnceLock::new(),
    })
}

/// Build every unbuilt node of a tree (children first), as [`evaluate`] would have.
fn settle(n: &mut Node) {
    let Some(op) = n.lazy else {
        return;
    };
    for c in &mut n.children {
        settle(c);
    }
    n.pl = build(op, &n.children);
    n.lazy = None;
    n.built = std::sync::OnceLock::new();
}

/// [`sliding`] at the one instant `lo` (`lo == hi`) of a node's signal: its extremum over
/// `[lo + a, lo + b]` ∩ its domain.
fn window_at(c: &Node, a: f64, b: f64, ext: Ext, lo: f64) -> Pl {
    if c.lazy.is_none() {
        return sliding(&c.pl, a, b, ext, lo, lo);
    }
    let Some((l, h)) = c.span() else {
        return Pl::default();
    };
    if !(lo.max(l - b) <= lo.min(h - a)) {
        return Pl::default();
    }
    let mut out = Pl::default();
    let (w1, w2) = (clamp(lo + a, l, h), clamp(lo + b, l, h));
    if let Some((v, _)) = c.extremum(w1, w2, ext) {
        out.push(lo, v);
    }
    out
}

/// The atom and instant that decided the value of `formula` at `t` (descending through the
/// operators: the operand that gave the min/max, the instant in the window that attained it).
pub fn critical<'f>(formula: &'f Formula, node: &Node, t: f64) -> (&'f Formula, f64) {
    let at = |n: &Node, t: f64| n.right(t).or_else(|| n.left(t));
    match formula {
        Formula::Compare { .. } => (formula, t),
        Formula::Not(g) => critical(g, &node.children[0], t),
        Formula::And(x, y) | Formula::Or(x, y) | Formula::Implies(x, y) => {
            let (cx, cy) = (&node.children[0], &node.children[1]);
            let (Some(vx), Some(vy)) = (at(cx, t), at(cy, t)) else {
                return (formula, t);
            };
            let take_x = match formula {
                Formula::And(..) => vx <= vy,
                Formula::Or(..) => vx >= vy,
                _ => -vx >= vy,
            };
            if take_x {
                critical(x, cx, t)
            } else {
                critical(y, cy, t)
            }
        }
        Formula::Always { window, body }
        | Formula::Eventually { window, body }
        | Formula::Historically { window, body }
        | Formula::Once { window, body } => {
            let (a, b, ext) = window_op(formula, window);
            let c = &node.children[0];
            let Some((l, h)) = c.span() else {
                return (formula, t);
            };
            let (w1, w2) = (clamp(t + a, l, h), clamp(t + b, l, h));
            match c.extremum(w1, w2, ext) {
                Some((_, ts)) => critical(body, c, ts),
                None => (formula, t),
            }
        }
        Formula::Until { window, lhs, rhs } | Formula::Since { window, lhs, rhs } => {
            let (a, b) = bounds(window);
            let (cx, cy) = (&node.children[0], &node.children[1]);
            let past = matches!(formula, Formula::Since { .. });
            // Candidate instants, walked away from t: the vertices of both, the window's ends,
            // and on every piece between two of those the crossings of ψ, φ and the running
            // inf of φ. There `min(ψ, inf φ)` is the min of three lines (concave), so its sup
            // over the piece is at an end or one of those crossings: the walk finds the exact
            // instant (the PTEM refinement splits there; a vertex-only walk made it split
            // beside the instant that decides and stall).
            let reach = |s: f64| if past { t - s } else { t + s };
            let mut ts: Vec<f64> = cx.pl.t.iter().chain(cy.pl.t.iter()).copied().collect();
            ts.push(t);
            for w in [a, b] {
                if w.is_finite() {
                    ts.push(reach(w));
                }
            }
            ts.retain(|&s| {
                if past {
                    s <= t && s >= t - b
                } else {
                    s >= t && s <= t + b
                }
            });
            ts.sort_by(f64::total_cmp);
            ts.dedup();
            if past {
                ts.reverse();
            }
            let mut extra = Vec::new();
            let mut run0 = f64::INFINITY;
            for w in ts.windows(2) {
                let (s0, s1) = (w[0], w[1]);
                if let Some(v) = at(cx, s0) {
                    run0 = run0.min(v);
                }
                // One-sided values on the piece (s0, s1), oriented from s0 to s1.
                let (fx0, fx1) = if past {
                    (cx.pl.left(s0), cx.pl.right(s1))
                } else {
                    (cx.pl.right(s0), cx.pl.left(s1))
                };
                let (gy0, gy1) = if past {
                    (cy.pl.left(s0), cy.pl.right(s1))
                } else {
                    (cy.pl.right(s0), cy.pl.left(s1))
                };
                let (Some(f0), Some(f1), Some(g0), Some(g1)) = (fx0, fx1, gy0, gy1) else {
                    continue;
                };
                let (lo_s, hi_s) = if s0 < s1 { (s0, s1) } else { (s1, s0) };
                for (d0, d1) in [
                    (g0 - f0, g1 - f1),
                    (g0 - run0, g1 - run0),
                    (f0 - run0, f1 - run0),
                ] {
                    if (d0 < 0.0 && d1 > 0.0) || (d0 > 0.0 && d1 < 0.0) {
                        let s = s0 + (s1 - s0) * (d0 / (d0 - d1));
                        if s > lo_s && s < hi_s {
                            extra.push(s);
                        }
                    }
                }
            }
            ts.extend(extra);
            ts.sort_by(f64::total_cmp);
            ts.dedup();
            if past {
                ts.reverse();
            }
            let mut run = (f64::INFINITY, t);
            let mut best: Option<(f64, f64, (f64, f64))> = None;
            for &s in &ts {
                if let Some(v) = at(cx, s)
                    && v < run.0
                {
                    run = (v, s);
                }
                let inwin = if past { s <= t - a } else { s >= t + a };
                if let (true, Some(g)) = (inwin, at(cy, s)) {
                    let v = g.min(run.0);
                    if best.is_none_or(|b| v > b.0) {
                        best = Some((v, s, run));
                    }
                }
            }
            match best {
                Some((_, s, run)) => {
                    if at(cy, s).is_some_and(|g| g <= run.0) {
                        critical(rhs, cy, s)
                    } else {
                        critical(lhs, cx, run.1)
                    }
                }
                None => (formula, t),
            }
        }
    }
}
