//! Vector kernels with runtime CPU-feature dispatch, in safe code: a vectorised `exp` that
//! returns exactly the bits of `libm::exp`, and the PTEM grid rows built on it.
//!
//! **Why `pulp`.** The workspace forbids `unsafe` and is built for baseline x86-64 (SSE2), while
//! the machines have AVX2/FMA and AVX-512. Of the candidates:
//! - `wide` gives safe vector types but picks the instruction set at compile time
//!   (`target-feature`): a baseline build runs SSE2 code only, so no runtime dispatch.
//! - `multiversion` dispatches at run time, but its macros expand to `unsafe` calls of
//!   `#[target_feature]` functions inside the calling crate, which `#![forbid(unsafe_code)]`
//!   rejects.
//! - `pulp` proves the CPU features once (`Arch::new()`, a cached `is_x86_feature_detected!`)
//!   and hands a zero-sized token to generic code (`WithSimd::with_simd<S: Simd>`): the kernel
//!   is written once over `S`'s safe lane operations and compiled per instruction set (AVX-512,
//!   AVX2+FMA, SSE2 scalar fallback), all `unsafe` inside the dependency. It is the only one of
//!   the three that gives both safety in this crate and dispatch.
//!
//! **Bit-exact exp.** [`exp_slice`] and the grid kernels run the FreeBSD/musl algorithm that
//! `libm::exp` implements (argument reduction `x = k ln2 + r` with `k` truncated as libm does,
//! the degree-5 Remez rational form, scaling by `2^k`), operation by operation: the same IEEE
//! additions, multiplications and the one correctly rounded division per lane, no fused
//! multiply-add. So every lane equals `libm::exp` bit for bit (its error is < 1 ulp), and the
//! PTEM values that reach outputs (the report's contours and heat map) are unchanged. The
//! subnormal band −745.13 ≤ x < −708.4 runs libm's two-step `scalbn` in the lanes too; lanes the
//! vector path does not cover (x > 0, NaN) are recomputed with `libm::exp`; x < −745.133… is 0,
//! as in libm. Tested against `libm::exp`
//! (bits) and the platform's `f64::exp` (≤ 1 ulp) over [−746, 0] in `engine/tests/simd_exp.rs`.

use pulp::{Arch, Simd, WithSimd};

const LN2HI: f64 = 6.931_471_803_691_238_164_90e-01;
const LN2LO: f64 = 1.908_214_929_270_587_700_02e-10;
// libm's literal, kept verbatim (it is the double nearest log2 e, the bits the port must use).
#[allow(clippy::approx_constant)]
const INVLN2: f64 = 1.442_695_040_888_963_387_00e+00;
const P1: f64 = 1.666_666_666_666_660_190_37e-01;
const P2: f64 = -2.777_777_777_701_559_338_42e-03;
const P3: f64 = 6.613_756_321_437_934_361_17e-05;
const P4: f64 = -1.653_390_220_546_525_153_90e-06;
const P5: f64 = 4.138_136_797_057_238_460_39e-08;
/// libm returns 0 below this.
const UNDERFLOW: f64 = -745.133_219_101_941_108_42;
/// The vector path covers [`FAST_MIN`, 0], the whole range where libm computes (below it libm
/// returns 0). For k ≥ −1022, `2^k` is normal and libm's `scalbn` is one multiplication; for
/// k < −1022 (x < −708.39…, a subnormal result) `scalbn` multiplies by 2⁻⁹⁶⁹ and then by
/// 2^(k + 969), both done here too (issue 16: these lanes ran `libm::exp` one by one before).
const FAST_MIN: f64 = UNDERFLOW;
/// libm's `scalbn` prescale below the normal exponents: 2⁻¹⁰²² · 2⁵³, and the exponent it adds.
const SUBNORMAL_PRESCALE: f64 = f64::from_bits(((-969i64 + 1023) as u64) << 52);
const SUBNORMAL_SHIFT: f64 = 969.0;
/// |x| thresholds of libm's high-word tests: `hx > 0x3fd62e42` (|x| > ln2/2),
/// `hx >= 0x3ff0a2b2` (|x| ≥ 1.5 ln2), `hx > 0x3e300000` (|x| > 2⁻²⁸).
const HALF_LN2: u64 = 0x3fd6_2e43_0000_0000;
const THREE_HALVES_LN2: u64 = 0x3ff0_a2b2_0000_0000;
const TINY: u64 = 0x3e30_0001_0000_0000;
/// 1.5 · 2⁵²: adding and subtracting it rounds |t| < 2⁵¹ to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// 2⁵²: the bits of `2⁵² + n` are those of 2⁵² plus `n`.
const TWO52: f64 = 4_503_599_627_370_496.0;

/// `exp(x)` on every lane with `FAST_MIN ≤ x ≤ 0`, bit for bit `libm::exp`; other lanes are
/// meaningless (see [`covered`]).
#[inline(always)]
fn exp_lanes<S: Simd>(s: S, x: S::f64s) -> S::f64s {
    let ax = s.abs_f64s(x);
    let ge = |t: u64| s.greater_than_or_equal_f64s(ax, s.splat_f64s(f64::from_bits(t)));
    let (big, mid, not_tiny) = (ge(THREE_HALVES_LN2), ge(HALF_LN2), ge(TINY));
    // k = (int)(INVLN2·x − 0.5) (truncation towards zero; x < 0): the nearest integer, then up
    // by one where it is below t.
    let t = s.add_f64s(s.mul_f64s(s.splat_f64s(INVLN2), x), s.splat_f64s(-0.5));
    let rn = s.sub_f64s(s.add_f64s(t, s.splat_f64s(ROUND)), s.splat_f64s(ROUND));
    let kt = s.select_f64s(
        s.less_than_f64s(rn, t),
        s.add_f64s(rn, s.splat_f64s(1.0)),
        rn,
    );
    let zero = s.splat_f64s(0.0);
    let k = s.select_f64s(big, kt, s.select_f64s(mid, s.splat_f64s(-1.0), zero));
    // hi = x − k·LN2HI, lo = k·LN2LO, r = hi − lo (k = 0: hi = x, lo = 0, exactly as libm).
    let hi = s.sub_f64s(x, s.mul_f64s(k, s.splat_f64s(LN2HI)));
    let lo = s.mul_f64s(k, s.splat_f64s(LN2LO));
    let r = s.sub_f64s(hi, lo);
    let xx = s.mul_f64s(r, r);
    let mut p = s.mul_f64s(xx, s.splat_f64s(P5));
    p = s.mul_f64s(xx, s.add_f64s(s.splat_f64s(P4), p));
    p = s.mul_f64s(xx, s.add_f64s(s.splat_f64s(P3), p));
    p = s.mul_f64s(xx, s.add_f64s(s.splat_f64s(P2), p));
    p = s.mul_f64s(xx, s.add_f64s(s.splat_f64s(P1), p));
    let c = s.sub_f64s(r, p);
    // y = 1 + (r·c/(2 − c) − lo + hi)
    let q = s.div_f64s(s.mul_f64s(r, c), s.sub_f64s(s.splat_f64s(2.0), c));
    let y = s.add_f64s(s.splat_f64s(1.0), s.add_f64s(s.sub_f64s(q, lo), hi));
    // libm's scalbn(y, k): for k < −1022 first y · 2⁻⁹⁶⁹ (exact) and k + 969; then y · 2^k.
    let sub = s.less_than_f64s(k, s.splat_f64s(-1022.0));
    let y = s.select_f64s(sub, s.mul_f64s(y, s.splat_f64s(SUBNORMAL_PRESCALE)), y);
    let k = s.select_f64s(sub, s.add_f64s(k, s.splat_f64s(SUBNORMAL_SHIFT)), k);
    // 2^k from the bits of 2⁵² + (k + 1023): (k + 1023) · 2⁵².
    let e = s.sub_u64s(
        s.transmute_u64s_f64s(s.add_f64s(k, s.splat_f64s(TWO52 + 1023.0))),
        s.splat_u64s(TWO52.to_bits()),
    );
    let scale = s.transmute_f64s_u64s(s.mul_u64s(e, s.splat_u64s(1 << 52)));
    let y = s.mul_f64s(y, scale);
    // |x| ≤ 2⁻²⁸: 1 + x.
    s.select_f64s(not_tiny, y, s.add_f64s(s.splat_f64s(1.0), x))
}

/// Lanes [`exp_lanes`] computes (or that are 0): `FAST_MIN ≤ x ≤ 0`, or `x < UNDERFLOW`.
#[inline(always)]
fn covered<S: Simd>(s: S, x: S::f64s) -> (S::m64s, S::m64s) {
    let fast = s.and_m64s(
        s.greater_than_or_equal_f64s(x, s.splat_f64s(FAST_MIN)),
        s.less_than_or_equal_f64s(x, s.splat_f64s(0.0)),
    );
    (fast, s.less_than_f64s(x, s.splat_f64s(UNDERFLOW)))
}

/// `exp` of a vector of exponents, bit for bit `libm::exp` on every lane.
#[inline(always)]
fn exp_exact<S: Simd>(s: S, x: S::f64s) -> S::f64s {
    let (fast, under) = covered(s, x);
    let y = s.select_f64s(fast, exp_lanes(s, x), s.splat_f64s(0.0));
    if s.first_true_m64s(s.not_m64s(s.or_m64s(fast, under))) == S::F64_LANES {
        return y;
    }
    let mut out = y;
    let xs: &[f64] = bytemuck::cast_slice(std::slice::from_ref(&x));
    let ys: &mut [f64] = bytemuck::cast_slice_mut(std::slice::from_mut(&mut out));
    for (yi, &xi) in ys.iter_mut().zip(xs) {
        if !((FAST_MIN..=0.0).contains(&xi) || xi < UNDERFLOW) {
            *yi = libm::exp(xi);
        }
    }
    out
}

struct ExpSlice<'a>(&'a mut [f64]);

impl WithSimd for ExpSlice<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, s: S) {
        let (head, tail) = S::as_mut_simd_f64s(self.0);
        for v in head {
            *v = exp_exact(s, *v);
        }
        for v in tail {
            *v = libm::exp(*v);
        }
    }
}

/// Replace every `x` by `exp(x)`, bit for bit `libm::exp`, on the widest vector unit the CPU
/// has.
pub fn exp_slice(xs: &mut [f64]) {
    Arch::new().dispatch(ExpSlice(xs));
}

/// One rotated Gaussian term added to a grid row: `row[i] += peak · exp(−q)` with
/// `q = ½ (u²/σx² + v²/σy²)`, `(u, v)` the cell `(xs[i], y)` in the term's own axes — the
/// operations of `GaussAt::value`, in its order, so each cell gets the same bits.
#[derive(Debug, Clone, Copy)]
pub struct GaussRow {
    pub mean: [f64; 2],
    pub sigma: [f64; 2],
    pub cos: f64,
    pub sin: f64,
    pub peak: f64,
}

struct RotatedRow<'a> {
    row: &'a mut [f64],
    xs: &'a [f64],
    y: f64,
    g: GaussRow,
}

#[inline(always)]
fn gauss_scalar(g: &GaussRow, x: f64, dy: f64) -> f64 {
    g.peak * libm::exp(-gauss_q(g, x, dy))
}

impl WithSimd for RotatedRow<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, s: S) {
        let g = self.g;
        let dy = self.y - g.mean[1];
        let n = self.row.len().min(self.xs.len());
        let (row, xs) = (&mut self.row[..n], &self.xs[..n]);
        let (rh, rt) = S::as_mut_simd_f64s(row);
        let (xh, xt) = S::as_simd_f64s(xs);
        let (mx, c, sn, nsn) = (
            s.splat_f64s(g.mean[0]),
            s.splat_f64s(g.cos),
            s.splat_f64s(g.sin),
            s.splat_f64s(-g.sin),
        );
        let (sdy, sx2, sy2) = (
            s.splat_f64s(dy),
            s.splat_f64s(g.sigma[0] * g.sigma[0]),
            s.splat_f64s(g.sigma[1] * g.sigma[1]),
        );
        let (cdy, sndy) = (s.mul_f64s(c, sdy), s.mul_f64s(sn, sdy));
        let (half, peak) = (s.splat_f64s(0.5), s.splat_f64s(g.peak));
        for (cell, &x) in rh.iter_mut().zip(xh) {
            let dx = s.sub_f64s(x, mx);
            let u = s.add_f64s(s.mul_f64s(c, dx), sndy);
            let v = s.add_f64s(s.mul_f64s(nsn, dx), cdy);
            let q = s.mul_f64s(
                half,
                s.add_f64s(
                    s.div_f64s(s.mul_f64s(u, u), sx2),
                    s.div_f64s(s.mul_f64s(v, v), sy2),
                ),
            );
            let f = s.mul_f64s(peak, exp_exact(s, s.neg_f64s(q)));
            *cell = s.add_f64s(*cell, f);
        }
        for (cell, &x) in rt.iter_mut().zip(xt) {
            *cell += gauss_scalar(&g, x, dy);
        }
    }
}

/// q of [`GaussRow`] at `(x, y)`, with `dy = y − mean_y`: the operations of the kernel.
#[inline(always)]
fn gauss_q(g: &GaussRow, x: f64, dy: f64) -> f64 {
    let dx = x - g.mean[0];
    let u = g.cos * dx + g.sin * dy;
    let v = -g.sin * dx + g.cos * dy;
    0.5 * (u * u / (g.sigma[0] * g.sigma[0]) + v * v / (g.sigma[1] * g.sigma[1]))
}

/// Where [`SPAN_Q`] is checked: far above the q at which `exp(−q)` is exactly 0 (745.14).
const SPAN_Q: f64 = 760.0;
/// The q the span is drawn at (wider than [`SPAN_Q`], so the checks below pass).
const SPAN_DRAW_Q: f64 = 800.0;

/// The cells `lo..hi` of a row at height `y` (cell centres `xs`, ascending) outside which the
/// term adds exactly `+0.0` to every cell: `exp(−q)` is 0 for q > 745.14 (libm and
/// [`exp_slice`]), `peak · 0 = +0` for a finite peak ≥ 0, and a cell that starts at `+0.0` and
/// only gains such terms is never `−0.0`, so adding `+0` leaves its bits. Along a row q is a
/// convex quadratic in x with its least value at the vertex `x*`; the span is drawn around
/// the vertex at q = 800 and accepted only if the kernel's own q is ≥ 760 at the cells just
/// outside it and `x*` lies between them (then q only grows further out, and the kernel's q,
/// within a few ulps of the true one, stays far above 745.14). Anything else (a row whose
/// least q is < 760 but the checks fail, non-finite inputs) gives the whole row. Row-constant
/// work only: the kernel's per-cell operations, and so every cell's bits, are unchanged.
pub fn rotated_row_span(xs: &[f64], y: f64, g: &GaussRow) -> (usize, usize) {
    let n = xs.len();
    let all = (0, n);
    let (a, b) = (g.sigma[0] * g.sigma[0], g.sigma[1] * g.sigma[1]);
    let dy = y - g.mean[1];
    let finite = [a, b, dy, g.cos, g.sin, g.peak, g.mean[0]]
        .iter()
        .all(|v| v.is_finite());
    if n == 0 || !finite || !(g.peak >= 0.0 && a > 0.0 && b > 0.0) {
        return all;
    }
    // q(dx) = A dx² + B dx + C along the row (dx = x − mean_x).
    let qa = 0.5 * (g.cos * g.cos / a + g.sin * g.sin / b);
    let qb = dy * g.cos * g.sin * (1.0 / a - 1.0 / b);
    let vertex = g.mean[0] - qb / (2.0 * qa);
    let q_min = gauss_q(g, vertex, dy);
    if !(qa > 0.0 && vertex.is_finite() && q_min.is_finite()) {
        return all;
    }
    if q_min >= SPAN_Q {
        return (0, 0); // every cell's q is above the vertex's
    }
    let h = ((SPAN_DRAW_Q - q_min) / qa).sqrt();
    let (lo_x, hi_x) = (vertex - h, vertex + h);
    let lo = xs.partition_point(|&x| x < lo_x);
    let hi = xs.partition_point(|&x| x <= hi_x);
    // The cell just left of the span (if any) must be left of the vertex with q ≥ SPAN_Q, the
    // one just right of it right of the vertex with q ≥ SPAN_Q.
    let left_ok = lo == 0 || (xs[lo - 1] < vertex && gauss_q(g, xs[lo - 1], dy) >= SPAN_Q);
    let right_ok = hi == n || (xs[hi] > vertex && gauss_q(g, xs[hi], dy) >= SPAN_Q);
    let sorted = xs.first() <= xs.last();
    if left_ok && right_ok && sorted && lo <= hi {
        (lo, hi)
    } else {
        all
    }
}

/// `row[i] += peak · exp(−½ (u²/σx² + v²/σy²))` at `(xs[i], y)`; bit for bit the scalar
/// `GaussAt::value` summed cell by cell.
pub fn add_rotated_gaussian_row(row: &mut [f64], xs: &[f64], y: f64, g: GaussRow) {
    Arch::new().dispatch(RotatedRow { row, xs, y, g });
}

struct ScaledRow<'a> {
    row: &'a mut [f64],
    ex: &'a [f64],
    ey: f64,
}

impl WithSimd for ScaledRow<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, s: S) {
        let n = self.row.len().min(self.ex.len());
        let (rh, rt) = S::as_mut_simd_f64s(&mut self.row[..n]);
        let (eh, et) = S::as_simd_f64s(&self.ex[..n]);
        let ey = s.splat_f64s(self.ey);
        for (cell, &e) in rh.iter_mut().zip(eh) {
            *cell = s.add_f64s(*cell, s.mul_f64s(ey, e));
        }
        for (cell, &e) in rt.iter_mut().zip(et) {
            *cell += self.ey * e;
        }
    }
}

/// `row[i] += ey · ex[i]` (a separable Gaussian's row: one multiplication and one addition
/// per cell, no fused multiply-add, so the bits of the scalar loop).
pub fn add_scaled_row(row: &mut [f64], ex: &[f64], ey: f64) {
    Arch::new().dispatch(ScaledRow { row, ex, ey });
}

/// The instruction sets the kernels are compiled for; [`exp_slice_on`] runs one of them (tests
/// check each against `libm::exp`, whatever [`exp_slice`] would pick on this CPU).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// No vector unit: pulp's scalar fallback.
    Scalar,
    /// AVX2 + FMA (x86-64-v3).
    #[cfg(target_arch = "x86_64")]
    V3,
    /// AVX-512 (x86-64-v4).
    #[cfg(target_arch = "x86_64")]
    V4,
}

/// [`exp_slice`] on one instruction set; `false` (nothing done) when the CPU lacks it.
pub fn exp_slice_on(isa: Isa, xs: &mut [f64]) -> bool {
    match isa {
        Isa::Scalar => {
            Simd::vectorize(pulp::Scalar::new(), ExpSlice(xs));
            true
        }
        #[cfg(target_arch = "x86_64")]
        Isa::V3 => pulp::x86::V3::try_new()
            .map(|s| Simd::vectorize(s, ExpSlice(xs)))
            .is_some(),
        #[cfg(target_arch = "x86_64")]
        Isa::V4 => pulp::x86::V4::try_new()
            .map(|s| Simd::vectorize(s, ExpSlice(xs)))
            .is_some(),
    }
}
