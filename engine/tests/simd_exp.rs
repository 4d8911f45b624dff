//! The vectorised exp of `sortie_engine::simd` against two peers: `libm::exp` (bit for bit,
//! the algorithm it ports) and the platform's `f64::exp` (within 1 ulp), over the whole range
//! the PTEM uses, x ∈ [−746, 0] (the underflow region included: subnormal results from
//! x ≈ −708.4 down, 0 below −745.133), the thresholds of libm's case split bit by bit, and the
//! special values. Then the grid row kernels against the scalar formula written out here.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sortie_engine::simd::{
    GaussRow, Isa, add_rotated_gaussian_row, add_scaled_row, exp_slice, exp_slice_on,
    rotated_row_span,
};

/// Distance in units in the last place between two finite non-negative doubles.
fn ulps(a: f64, b: f64) -> u64 {
    a.to_bits().abs_diff(b.to_bits())
}

fn inputs() -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(745);
    let mut xs: Vec<f64> = (0..400_000)
        .map(|_| rng.random_range(-746.0..=0.0))
        .collect();
    // Dense near 0 (k = 0 and k = ±1 cases) and in the subnormal band.
    xs.extend((0..100_000).map(|_| -rng.random_range(0.0..2.0f64)));
    xs.extend((0..100_000).map(|_| rng.random_range(-745.2..-708.0f64)));
    xs.extend((0..50_000).map(|_| -(10f64).powf(rng.random_range(-320.0..0.0))));
    // libm's thresholds, 64 doubles either side of each.
    for t in [
        f64::from_bits(0x3fd6_2e43_0000_0000),
        f64::from_bits(0x3ff0_a2b2_0000_0000),
        f64::from_bits(0x3e30_0001_0000_0000),
        708.0,
        708.396_418_532_264_106_22,
        745.133_219_101_941_108_42,
        std::f64::consts::LN_2 * 0.5,
        std::f64::consts::LN_2 * 1.5,
    ] {
        for d in -64i64..=64 {
            xs.push(-f64::from_bits((t.to_bits() as i64).wrapping_add(d) as u64));
        }
    }
    // Every multiple of ln 2 / 2 (ties of k's rounding) and its neighbours.
    for k in 0..2200 {
        let t = -(k as f64) * std::f64::consts::LN_2 * 0.5;
        for d in -2i64..=2 {
            xs.push(f64::from_bits((t.to_bits() as i64).wrapping_add(d) as u64));
        }
    }
    xs.extend([
        0.0,
        -0.0,
        f64::NEG_INFINITY,
        -1e-320,
        -5e-324,
        -746.0,
        -1000.0,
        -1e300,
    ]);
    xs.retain(|x| *x <= 0.0);
    xs
}

#[test]
fn forall_x_in_minus_746_0_exp_is_libm_bit_for_bit_and_within_1_ulp_of_std() {
    let xs = inputs();
    let mut ys = xs.clone();
    exp_slice(&mut ys);
    let (mut worst, mut subnormal) = (0, 0);
    for (&x, &y) in xs.iter().zip(&ys) {
        assert_eq!(
            y.to_bits(),
            libm::exp(x).to_bits(),
            "exp({x:e}) = {y:e}, libm {:e}",
            libm::exp(x)
        );
        let u = ulps(y, x.exp());
        assert!(u <= 1, "exp({x:e}) = {y:e}, std {:e}: {u} ulps", x.exp());
        worst = worst.max(u);
        subnormal += usize::from(y > 0.0 && !y.is_normal());
    }
    // The sample reaches the subnormal results and the zeros.
    assert!(subnormal > 1000, "{subnormal}");
    assert!(ys.iter().filter(|&&y| y == 0.0).count() > 100);
    let _ = worst;
}

#[test]
fn forall_instruction_set_exp_is_libm_bit_for_bit() {
    let xs = inputs();
    let mut ran = 0;
    #[cfg(target_arch = "x86_64")]
    let isas = [Isa::Scalar, Isa::V3, Isa::V4];
    #[cfg(not(target_arch = "x86_64"))]
    let isas = [Isa::Scalar];
    for isa in isas {
        let mut ys = xs.clone();
        if !exp_slice_on(isa, &mut ys) {
            continue;
        }
        ran += 1;
        for (&x, &y) in xs.iter().zip(&ys) {
            assert_eq!(y.to_bits(), libm::exp(x).to_bits(), "{isa:?}: exp({x:e})");
        }
    }
    assert!(ran >= 1);
}

#[test]
fn special_and_positive_inputs_fall_back_to_libm() {
    let xs = vec![
        f64::NAN,
        0.5,
        1.0,
        700.0,
        709.9,
        f64::INFINITY,
        -0.0,
        3.0,
        -3.0,
        1e-300,
    ];
    let mut ys = xs.clone();
    exp_slice(&mut ys);
    for (&x, &y) in xs.iter().zip(&ys) {
        let want = libm::exp(x);
        assert!(
            y.to_bits() == want.to_bits() || (y.is_nan() && want.is_nan()),
            "{x} {y} {want}"
        );
    }
}

fn gauss(g: &GaussRow, x: f64, y: f64) -> f64 {
    // Eq. 3.10 with rotation, written out: (u, v) = Rᵀ (p − µ).
    let (dx, dy) = (x - g.mean[0], y - g.mean[1]);
    let u = g.cos * dx + g.sin * dy;
    let v = -g.sin * dx + g.cos * dy;
    g.peak
        * libm::exp(-0.5 * (u * u / (g.sigma[0] * g.sigma[0]) + v * v / (g.sigma[1] * g.sigma[1])))
}

#[test]
fn forall_row_rotated_gaussian_row_is_the_scalar_sum_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for n in [0, 1, 3, 7, 8, 9, 31, 1000] {
        let xs: Vec<f64> = (0..n).map(|i| -5_000.0 + 10.0 * i as f64).collect();
        for _ in 0..20 {
            let th: f64 = rng.random_range(0.0..6.3);
            let g = GaussRow {
                mean: [rng.random_range(-3e3..3e3), rng.random_range(-3e3..3e3)],
                sigma: [rng.random_range(50.0..3e3), rng.random_range(50.0..3e3)],
                cos: th.cos(),
                sin: th.sin(),
                peak: rng.random_range(1e-8..1e-5),
            };
            let y = rng.random_range(-5e3..5e3);
            let base: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..1e-6)).collect();
            let mut row = base.clone();
            add_rotated_gaussian_row(&mut row, &xs, y, g);
            for i in 0..n {
                let want = base[i] + gauss(&g, xs[i], y);
                assert_eq!(row[i].to_bits(), want.to_bits(), "cell {i} of {n}");
            }
            let ex: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..1.0)).collect();
            let ey = rng.random_range(0.0..1e-6);
            let mut row2 = base.clone();
            add_scaled_row(&mut row2, &ex, ey);
            for i in 0..n {
                assert_eq!(row2[i].to_bits(), (base[i] + ey * ex[i]).to_bits());
            }
        }
    }
}

/// forall term, row: every cell outside `rotated_row_span` gets exactly +0.0 from the term by the
/// formula written out here (so the grid may skip it without changing a bit), including rows
/// that cross the subnormal band; and the span does skip cells (far rows and far cells).
#[test]
fn forall_row_cells_outside_the_rotated_span_gain_exactly_zero() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let (mut skipped, mut cells, mut band) = (0usize, 0usize, 0usize);
    for n in [1, 9, 1000] {
        let xs: Vec<f64> = (0..n).map(|i| -50_000.0 + 100.0 * i as f64).collect();
        for _ in 0..300 {
            let th: f64 = rng.random_range(0.0..6.3);
            let g = GaussRow {
                mean: [rng.random_range(-5e4..5e4), rng.random_range(-5e4..5e4)],
                sigma: [rng.random_range(50.0..3e3), rng.random_range(50.0..3e3)],
                cos: th.cos(),
                sin: th.sin(),
                peak: rng.random_range(1e-8..1e-5),
            };
            let y = rng.random_range(-5e4..5e4);
            let (lo, hi) = rotated_row_span(&xs, y, &g);
            assert!(lo <= hi && hi <= n);
            for (i, &x) in xs.iter().enumerate() {
                let f = gauss(&g, x, y);
                if f > 0.0 && f < f64::MIN_POSITIVE {
                    band += 1;
                }
                if i < lo || i >= hi {
                    assert_eq!(f.to_bits(), 0.0f64.to_bits(), "cell {i} outside {lo}..{hi}");
                    skipped += 1;
                }
                cells += 1;
            }
            // The kernel over the span equals the scalar sum over the whole row.
            let mut row = vec![0.0; n];
            add_rotated_gaussian_row(&mut row[lo..hi], &xs[lo..hi], y, g);
            for i in 0..n {
                assert_eq!(row[i].to_bits(), (0.0 + gauss(&g, xs[i], y)).to_bits());
            }
        }
    }
    assert!(skipped * 4 > cells, "{skipped} of {cells} skipped");
    assert!(band > 0, "no subnormal cell drawn");
}
