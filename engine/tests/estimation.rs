//! Ch. 5 estimation claims ([Z] §5.3–5.4), the [D] §3.1 estimators, grid determinism, and the
//! `ch5` and `indect` sections of `docs/fidelity.md` (the [D] stand-off, sense-and-avoid and
//! CMOMMT figures are measured in `indect/claims.rs` and asserted in `standoff.rs`/`cmommt.rs`).
mod indect;
use sortie_engine::estimation::{
    HeadingSpeedEstimator, Measurement, PositionEstimator, TargetEstimator,
};
use sortie_engine::vehicle::noise::Noise;
use sortie_engine::vehicle::wrap_pi;

/// The §5.3 target: continuous right turn, speed rising until 900 s.
fn truth(t: f64) -> ([f64; 2], f64, f64) {
    // ψ(t) = π/2 − t/400 (right turn), V(t) = 15 + 0.02·min(t, 900); integrate at 0.1 s.
    let mut p = [0.0, 0.0];
    let n = (t / 0.1).round() as usize;
    for i in 0..n {
        let tm = (i as f64 + 0.5) * 0.1;
        let psi = std::f64::consts::FRAC_PI_2 - tm / 400.0;
        let v = 15.0 + 0.02 * tm.min(900.0);
        p[0] += v * psi.cos() * 0.1;
        p[1] += v * psi.sin() * 0.1;
    }
    (
        p,
        std::f64::consts::FRAC_PI_2 - t / 400.0,
        15.0 + 0.02 * t.min(900.0),
    )
}

struct Run {
    heading_err: Vec<(f64, f64)>,
    pos_err_after_loss: f64,
}

fn fly(est: &mut dyn TargetEstimator, seed: u64) -> Run {
    let te = 3.0;
    let sigma = 20.0;
    let mut noise = Noise::new(seed, "target-1");
    let mut heading_err = vec![];
    let mut pos_err_after_loss = 0.0;
    let mut k = 1;
    while (k as f64) * te <= 800.0 {
        let t = k as f64 * te;
        let (p, psi, _) = truth(t);
        if t <= 700.0 {
            let z = noise.normal_pair();
            est.measure_own(Measurement {
                t_s: t,
                p: [p[0] + sigma * z[0], p[1] + sigma * z[1]],
                sigma_m: sigma,
            });
        }
        if let Some(e) = est.estimate(t) {
            heading_err.push((t, wrap_pi(e.heading - psi).abs()));
            if t >= 760.0 && pos_err_after_loss == 0.0 {
                pos_err_after_loss = (e.p[0] - p[0]).hypot(e.p[1] - p[1]);
            }
        }
        k += 1;
    }
    Run {
        heading_err,
        pos_err_after_loss,
    }
}

/// First time after which the heading error stays below `tol` until the loss at 700 s.
fn settle_time(r: &Run, tol: f64) -> f64 {
    let mut last_bad = 0.0;
    for &(t, e) in &r.heading_err {
        if t <= 700.0 && e > tol {
            last_bad = t;
        }
    }
    last_bad
}

/// Mean |V̂ − V| over 600–700 s (before the loss), m/s.
fn speed_error(est: &mut dyn TargetEstimator, seed: u64) -> f64 {
    let te = 3.0;
    let sigma = 20.0;
    let mut noise = Noise::new(seed, "target-1");
    let (mut sum, mut n) = (0.0, 0);
    let mut k = 1;
    while (k as f64) * te <= 700.0 {
        let t = k as f64 * te;
        let (p, _, v) = truth(t);
        let z = noise.normal_pair();
        est.measure_own(Measurement {
            t_s: t,
            p: [p[0] + sigma * z[0], p[1] + sigma * z[1]],
            sigma_m: sigma,
        });
        if t >= 600.0
            && let Some(e) = est.estimate(t)
        {
            sum += (e.speed - v).abs();
            n += 1;
        }
        k += 1;
    }
    sum / n as f64
}

/// Claim 11's figures on the §5.3 target (σ 20 m, Te 3 s, loss at 700 s), each against the
/// target's true law: (heading settle time to 5° old / new, s; position error at 760 s old /
/// new, m; mean speed error over 600–700 s old / new, m/s).
struct EstimatorMeasure {
    settle: [f64; 2],
    drift: [f64; 2],
    speed_err: [f64; 2],
}

fn measure_estimators(seed: u64) -> EstimatorMeasure {
    let tol = 5f64.to_radians();
    let (ro, rn) = (
        fly(&mut HeadingSpeedEstimator::new(10), seed),
        fly(&mut PositionEstimator::new(30), seed),
    );
    EstimatorMeasure {
        settle: [settle_time(&ro, tol), settle_time(&rn, tol)],
        drift: [ro.pos_err_after_loss, rn.pos_err_after_loss],
        speed_err: [
            speed_error(&mut HeadingSpeedEstimator::new(10), seed),
            speed_error(&mut PositionEstimator::new(30), seed),
        ],
    }
}

/// Claim 11 (§5.3, Fig. 5.1): the position-based estimator's heading settles first, its speed
/// error is smaller, and after the loss its prediction drifts less (oracle: the true law).
#[test]
fn position_estimator_converges_faster_and_drifts_less() {
    let m = measure_estimators(OWN_SEEDS[0]);
    println!(
        "settle old {} s new {} s; drift at 760 s old {:.1} m new {:.1} m; speed error old {:.2} new {:.2} m/s",
        m.settle[0], m.settle[1], m.drift[0], m.drift[1], m.speed_err[0], m.speed_err[1]
    );
    assert!(m.settle[1] < m.settle[0], "{:?}", m.settle);
    assert!(m.drift[1] < m.drift[0], "{:?}", m.drift);
    assert!(m.speed_err[1] < m.speed_err[0], "{:?}", m.speed_err);
}

/// J*(k) (Eq. 5.32) of UAV-1 alone and fused with UAV-2 (σ1, 2σ1; window 50; Te 3 s; 150
/// updates), on the (5.30)–(5.31) law (`quadratic` false) or on a target whose x(t) is a
/// quadratic, so that the fit has no model error (`quadratic` true).
fn fitting_errors(seed: u64, quadratic: bool) -> Vec<(f64, f64)> {
    let law_v = |t: f64| 1000.0 * (-(0.00015 * t).sin() + 0.099);
    let law_psi = |t: f64| 1.0 - t / 220.0 + (t / 615.0).powi(3) + 3.0 * (0.002 * t).sin();
    let s1 = 30.0;
    let (mut n1, mut n2) = (Noise::new(seed, "uav-1"), Noise::new(seed, "uav-2"));
    let mut alone = PositionEstimator::new(50);
    let mut fused = PositionEstimator::new(50);
    let mut p = [-5000.0, -20000.0];
    let mut t = 0.0;
    let mut out = Vec::new();
    for k in 1..=150 {
        let tk = k as f64 * 3.0;
        if quadratic {
            p = [-5000.0 + 40.0 * tk + 0.05 * tk * tk, -20000.0 + 30.0 * tk];
        } else {
            while t < tk - 1e-9 {
                let tm = t + 0.05;
                p[0] += law_v(tm) * law_psi(tm).cos() * 0.1;
                p[1] += law_v(tm) * law_psi(tm).sin() * 0.1;
                t += 0.1;
            }
        }
        let (a, b) = (n1.normal_pair(), n2.normal_pair());
        let m1 = Measurement {
            t_s: tk,
            p: [p[0] + s1 * a[0], p[1] + s1 * a[1]],
            sigma_m: s1,
        };
        let m2 = Measurement {
            t_s: tk,
            p: [p[0] + 2.0 * s1 * b[0], p[1] + 2.0 * s1 * b[1]],
            sigma_m: 2.0 * s1,
        };
        alone.measure_own(m1);
        fused.measure_own(m1);
        fused.measure_received(m2);
        out.push((alone.fitting_error(s1), fused.fitting_error(s1)));
    }
    out
}

struct FusionMeasure {
    /// §5.4 law, seed 11: mean J* alone / fused over the full-window updates (k ≥ 50).
    mean: [f64; 2],
    /// Share of the full-window updates with J* fused < J* alone; the same over every update
    /// from k = 4 (a quadratic fit of ≤ 3 points has no residual).
    share_full: f64,
    share_all: f64,
    /// J* alone at k = 10 and k = 50 (the window fills during the first 150 s).
    rise: [f64; 2],
    /// Largest J* on either curve.
    peak: f64,
    /// A quadratic target, 200 seeds: mean J* alone / fused at full windows, against the
    /// analytic E[J*] = n − 3 = 47 for own measurements (σ1²) and 0.8·47 = 37.6 fused (the
    /// fused variance σ1²·4σ1²/5σ1² = 0.8σ1²).
    quadratic_mean: [f64; 2],
}

fn measure_fusion(seed: u64) -> FusionMeasure {
    let j = fitting_errors(seed, false);
    let full: Vec<_> = j[49..].to_vec();
    let n = full.len() as f64;
    let mean = [
        full.iter().map(|x| x.0).sum::<f64>() / n,
        full.iter().map(|x| x.1).sum::<f64>() / n,
    ];
    let share = |v: &[(f64, f64)]| v.iter().filter(|x| x.1 < x.0).count() as f64 / v.len() as f64;
    FusionMeasure {
        mean,
        share_full: share(&full),
        share_all: share(&j[3..]),
        rise: [j[9].0, j[49].0],
        peak: j.iter().map(|x| x.0.max(x.1)).fold(0.0, f64::max),
        quadratic_mean: *quadratic_means(),
    }
}

/// Mean J* alone / fused at full windows on the quadratic target over 200 seeds (1000–1199):
/// the same for every [`measure_fusion`] seed, so computed once.
fn quadratic_means() -> &'static [f64; 2] {
    static Q: std::sync::OnceLock<[f64; 2]> = std::sync::OnceLock::new();
    Q.get_or_init(|| {
        let (mut qa, mut qf, mut qn) = (0.0, 0.0, 0.0);
        for seed in 0..200 {
            for x in &fitting_errors(1000 + seed, true)[49..] {
                qa += x.0;
                qf += x.1;
                qn += 1.0;
            }
        }
        [qa / qn, qf / qn]
    })
}

/// The seeds the two Ch. 5 rows were first measured at: the §5.3 target's noise
/// ([`measure_estimators`]) and the §5.4 law's ([`measure_fusion`]).
const OWN_SEEDS: [u64; 2] = [5, 11];
/// Other sensor-noise seeds the rows of claims 11 and 12 are measured again at (the target law,
/// σ, T_e and windows unchanged; disjoint from [`OWN_SEEDS`]). A row is "reproduced" only if its
/// rule holds at its own seed and at [`SEEDS_NEEDED`] or more of these.
const NOISE_SEEDS: std::ops::RangeInclusive<u64> = 21..=40;
/// Half of [`NOISE_SEEDS`].
const SEEDS_NEEDED: usize = fidelity::half_of(&NOISE_SEEDS);

/// Claim 11's rule: the §5.2 heading settles first, its speed error is smaller and its
/// prediction drifts less after the loss.
fn holds_11(e: &EstimatorMeasure) -> bool {
    e.settle[1] < e.settle[0] && e.drift[1] < e.drift[0] && e.speed_err[1] < e.speed_err[0]
}

/// Claim 12's rule: fused below alone at every full-window update, J* rising while the window
/// fills, and the quadratic target's means at the analytic n − 3 and 0.8 (n − 3) (within 3 %).
fn holds_12(f: &FusionMeasure) -> bool {
    f.share_full == 1.0
        && f.rise[1] > 2.0 * f.rise[0]
        && (f.quadratic_mean[0] - 47.0).abs() < 0.03 * 47.0
        && (f.quadratic_mean[1] - 37.6).abs() < 0.03 * 37.6
}

/// Over [`NOISE_SEEDS`] on the §5.4 law: the least and the median share of full-window updates
/// with the fused J* below the own one, and at how many seeds the fused mean is below.
fn fusion_over_seeds() -> (f64, f64, usize) {
    let f: Vec<FusionMeasure> = NOISE_SEEDS.map(measure_fusion).collect();
    let mut share: Vec<f64> = f.iter().map(|m| m.share_full).collect();
    share.sort_by(f64::total_cmp);
    let median = (share[share.len() / 2 - 1] + share[share.len() / 2]) / 2.0;
    let below = f.iter().filter(|m| m.mean[1] < m.mean[0]).count();
    (share[0], median, below)
}

/// At how many of [`NOISE_SEEDS`] claims 11 and 12 hold.
fn seed_counts() -> [usize; 2] {
    let mut n = [0; 2];
    for seed in NOISE_SEEDS {
        n[0] += holds_11(&measure_estimators(seed)) as usize;
        n[1] += holds_12(&measure_fusion(seed)) as usize;
    }
    n
}

/// Claims 11 and 12 over other noise seeds, as measured: 11 holds at most of them (of the five
/// seeds where it fails, four flip the single-instant drift at 760 s, one the speed error);
/// 12's "every full-window update" holds at fewer than half (the fused J* exceeds the own one
/// at a few updates of most realizations, though its mean is below at every seed). A change
/// that moves either across half fails here.
#[test]
fn verdicts_over_noise_seeds_measured() {
    let n = seed_counts();
    eprintln!("claims 11, 12 over 20 noise seeds {n:?}");
    assert!(holds_11(&measure_estimators(OWN_SEEDS[0])));
    assert!(holds_12(&measure_fusion(OWN_SEEDS[1])));
    assert!(n[0] >= SEEDS_NEEDED, "claim 11: {} of 20", n[0]);
    assert!(n[1] < SEEDS_NEEDED, "claim 12: {} of 20", n[1]);
    // The fused mean is below the own one at every seed: what fails is "at every update".
    assert_eq!(fusion_over_seeds().2, 20);
}

/// Claim 12 (§5.4, Fig. 5.2): with fusion the fitting error is smaller at every full-window
/// update, and it rises while the 50-sample window fills; on a quadratic target the means are
/// the analytic expectations n − 3 = 47 and 0.8 (n − 3) = 37.6 (within 3 %, 200 seeds).
#[test]
fn fusion_lowers_the_fitting_error() {
    let m = measure_fusion(OWN_SEEDS[1]);
    println!(
        "mean J* alone {:.1} fused {:.1}; share fused < alone {:.2} (full windows), {:.2} (all); rise {:?}; quadratic {:?}",
        m.mean[0], m.mean[1], m.share_full, m.share_all, m.rise, m.quadratic_mean
    );
    assert!(m.mean[1] < m.mean[0]);
    assert_eq!(m.share_full, 1.0);
    assert!(m.rise[1] > 2.0 * m.rise[0], "{:?}", m.rise);
    assert!(
        (m.quadratic_mean[0] - 47.0).abs() < 0.03 * 47.0,
        "{:?}",
        m.quadratic_mean
    );
    assert!(
        (m.quadratic_mean[1] - 37.6).abs() < 0.03 * 37.6,
        "{:?}",
        m.quadratic_mean
    );
}

#[test]
fn grid_is_identical_on_one_and_two_threads() {
    let mut map = sortie_engine::plan::ThreatMap {
        fmax_per_m2: None,
        fr_per_m2: 5e-9,
        threats: vec![],
        zones: vec![],
        collision: None,
    };
    for i in 0..5 {
        map.threats.push(sortie_engine::plan::Threat {
            name: format!("g{i}"),
            kind: sortie_engine::plan::ThreatKind::Gaussian {
                mean: sortie_engine::plan::MeanLaw::Fixed {
                    at_m: [i as f64 * 3000.0 - 6000.0, 1000.0],
                },
                sigma: sortie_engine::plan::SigmaLaw::Fixed {
                    sigma_m: [1500.0, 2000.0],
                },
                rotation_rad: if i == 2 { 0.4 } else { 0.0 },
            },
            active: None,
        });
    }
    let ptem = sortie_engine::Ptem::new(&map);
    let area = sortie_engine::plan::Area {
        x_min_m: -10_000.0,
        x_max_m: 10_000.0,
        y_min_m: -10_000.0,
        y_max_m: 10_000.0,
    };
    let grid = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| ptem.grid(&area, 200, 150, 0.0))
    };
    let (a, b) = (grid(1), grid(2));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    // Agrees with pointwise evaluation.
    let v = ptem.value(
        [
            -10_000.0 + 100.5 * 100.0,
            -10_000.0 + (20_000.0 / 150.0) * 70.5,
        ],
        0.0,
    );
    let g = a[70 * 200 + 100];
    assert!((v - g).abs() <= 1e-12 * v.abs(), "{v} {g}");
}

// ------------------------------------------------ [D] §3.1: triangulation and the CV Kalman

mod indect_estimators {
    use nalgebra::Matrix3;
    use sortie_engine::estimation::indect::{Bearing, CvKalman, triangulate};

    /// A small deterministic generator (no engine code): uniform in [-1, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
        fn gauss(&mut self) -> f64 {
            // Sum of 12 uniforms on [0, 1) − 6: mean 0, variance 1.
            (0..12).map(|_| 0.5 * (self.next() + 1.0)).sum::<f64>() - 6.0
        }
    }

    fn toward(from: [f64; 3], to: [f64; 3], scale: f64) -> Bearing {
        Bearing {
            position_m: from,
            direction: [
                (to[0] - from[0]) * scale,
                (to[1] - from[1]) * scale,
                (to[2] - from[2]) * scale,
            ],
            weight: 1.0,
        }
    }

    /// Claim 49 (§3.1): noise-free bearings that meet at one point give that point exactly, from
    /// two UAVs up to many, whatever the weights and direction lengths.
    #[test]
    fn noise_free_bearings_meet_at_the_target() {
        let q = [1234.0, -567.0, 89.0];
        let mut g = Lcg(7);
        for n in 2..12 {
            let b: Vec<Bearing> = (0..n)
                .map(|_| {
                    let mut br = toward(
                        [g.next() * 5e3, g.next() * 5e3, 300.0 + g.next() * 200.0],
                        q,
                        0.1 + g.next().abs(),
                    );
                    br.weight = 0.5 + g.next().abs();
                    br
                })
                .collect();
            let p = triangulate(&b).expect("non-parallel bearings");
            for k in 0..3 {
                assert!((p[k] - q[k]).abs() < 1e-6, "n {n}: {p:?}");
            }
        }
    }

    /// Claim 49: fewer than two non-parallel bearings leave Â singular: no estimate.
    #[test]
    fn parallel_or_single_bearings_give_no_fix() {
        let q = [0.0, 0.0, 0.0];
        assert!(triangulate(&[toward([100.0, 0.0, 50.0], q, 1.0)]).is_none());
        // Two UAVs on the same line of sight: parallel bearings.
        let b = [
            toward([100.0, 0.0, 0.0], q, 1.0),
            toward([200.0, 0.0, 0.0], q, 1.0),
        ];
        assert!(triangulate(&b).is_none());
        assert!(triangulate(&[]).is_none());
    }

    /// Noisy bearings: the estimate is the least-squares point. Oracle: the cost
    /// Σ w ‖(I − d dᵀ)(q − x)‖², written here, is stationary at the estimate (central
    /// differences) and grows for every perturbation tried.
    #[test]
    fn noisy_bearings_give_the_least_squares_point() {
        let q = [500.0, 800.0, 0.0];
        let mut g = Lcg(11);
        let b: Vec<Bearing> = (0..5)
            .map(|_| {
                let mut br = toward([g.next() * 4e3, g.next() * 4e3, 400.0], q, 1.0);
                for c in 0..3 {
                    br.direction[c] += 20.0 * g.next();
                }
                br.weight = 1.0 + g.next().abs();
                br
            })
            .collect();
        let cost = |p: [f64; 3]| -> f64 {
            b.iter()
                .map(|br| {
                    let n = (br.direction.iter().map(|v| v * v).sum::<f64>()).sqrt();
                    let d = br.direction.map(|v| v / n);
                    let r = [
                        p[0] - br.position_m[0],
                        p[1] - br.position_m[1],
                        p[2] - br.position_m[2],
                    ];
                    let along = r[0] * d[0] + r[1] * d[1] + r[2] * d[2];
                    let perp = [
                        r[0] - along * d[0],
                        r[1] - along * d[1],
                        r[2] - along * d[2],
                    ];
                    br.weight * perp.iter().map(|v| v * v).sum::<f64>()
                })
                .sum()
        };
        let p = triangulate(&b).unwrap();
        let c0 = cost(p);
        for k in 0..3 {
            let h = 1e-3;
            let (mut a, mut z) = (p, p);
            a[k] += h;
            z[k] -= h;
            assert!(
                ((cost(a) - cost(z)) / (2.0 * h)).abs() < 1e-4 * (1.0 + c0),
                "gradient {k}"
            );
        }
        for _ in 0..200 {
            let d = [g.next() * 50.0, g.next() * 50.0, g.next() * 50.0];
            assert!(cost([p[0] + d[0], p[1] + d[1], p[2] + d[2]]) >= c0);
        }
    }

    /// The CV Kalman filter against an analytic solution: with no process noise (q = 0) and a
    /// diffuse prior it is the batch least-squares straight-line fit of the fixes, z_k = p + v t_k
    /// (normal equations solved here), evaluated at the last fix.
    #[test]
    fn kalman_without_process_noise_is_the_least_squares_line() {
        let mut g = Lcg(3);
        let (p0, v) = ([100.0, -50.0, 300.0], [12.0, 7.0, -1.0]);
        let dt = 2.0;
        let n = 40;
        let fixes: Vec<(f64, [f64; 3])> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                (t, [0, 1, 2].map(|c| p0[c] + v[c] * t + 30.0 * g.next()))
            })
            .collect();
        let mut kf = CvKalman::new(fixes[0].1, 1e12, 1e12, 0.0);
        let r = Matrix3::identity() * 900.0;
        kf.update(fixes[0].1, r);
        for w in fixes.windows(2) {
            kf.predict(w[1].0 - w[0].0);
            kf.update(w[1].1, r);
        }
        let t_last = fixes[n - 1].0;
        for c in 0..3 {
            // Least squares of z = a + b (t − t_last).
            let (mut s1, mut st, mut stt, mut sz, mut stz) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (t, z) in &fixes {
                let u = t - t_last;
                s1 += 1.0;
                st += u;
                stt += u * u;
                sz += z[c];
                stz += u * z[c];
            }
            let det = s1 * stt - st * st;
            let a = (stt * sz - st * stz) / det;
            let b = (s1 * stz - st * sz) / det;
            assert!(
                (kf.position()[c] - a).abs() < 1e-4,
                "axis {c}: {} vs {a}",
                kf.position()[c]
            );
            assert!(
                (kf.velocity()[c] - b).abs() < 1e-6,
                "axis {c}: {} vs {b}",
                kf.velocity()[c]
            );
        }
    }

    /// The bearings' noise seed of claim 50's row.
    pub const OWN_SEED: u64 = 5;

    /// Claim 50 (§3.1): the filter smooths the triangulated fixes. Three UAVs' noisy bearings to
    /// a target moving at constant velocity: the filtered positions' RMS error is below the raw
    /// fixes' over the second half of the track. The RMS errors (raw fixes, filtered) of that
    /// track, m, with bearing noise drawn from `seed`.
    pub fn smoothing_rms(seed: u64) -> (f64, f64) {
        let mut g = Lcg(seed);
        let uavs = [
            [-3000.0, -2000.0, 800.0],
            [3500.0, -1500.0, 900.0],
            [0.0, 4000.0, 700.0],
        ];
        let (p0, v) = ([0.0, 0.0, 0.0], [15.0, 5.0, 0.0]);
        let dt = 1.0;
        let mut kf: Option<CvKalman> = None;
        let (mut raw2, mut kf2, mut m) = (0.0, 0.0, 0);
        for k in 0..300 {
            let t = k as f64 * dt;
            let q = [p0[0] + v[0] * t, p0[1] + v[1] * t, p0[2] + v[2] * t];
            let b: Vec<Bearing> = uavs
                .iter()
                .map(|&x| {
                    let mut br = toward(x, q, 1.0);
                    let n = (br.direction.iter().map(|v| v * v).sum::<f64>()).sqrt();
                    for c in 0..3 {
                        br.direction[c] = br.direction[c] / n + 0.005 * g.gauss();
                    }
                    br
                })
                .collect();
            let z = triangulate(&b).unwrap();
            let r = Matrix3::identity() * 400.0;
            let f = kf.get_or_insert_with(|| CvKalman::new(z, 400.0, 400.0, 0.01));
            if k > 0 {
                f.predict(dt);
            }
            f.update(z, r);
            if k >= 150 {
                let e = |p: [f64; 3]| (0..3).map(|c| (p[c] - q[c]).powi(2)).sum::<f64>();
                raw2 += e(z);
                kf2 += e(f.position());
                m += 1;
            }
        }
        ((raw2 / m as f64).sqrt(), (kf2 / m as f64).sqrt())
    }

    #[test]
    fn kalman_smooths_triangulated_fixes() {
        let (raw, filt) = smoothing_rms(OWN_SEED);
        println!("RMS error: raw fixes {raw:.1} m, filtered {filt:.1} m");
        assert!(filt < 0.5 * raw, "raw {raw} filtered {filt}");
    }

    /// At how many of `seeds` claim 50's rule (filtered RMS below half the raw) holds.
    pub fn smoothing_seed_count(seeds: std::ops::RangeInclusive<u64>) -> usize {
        seeds
            .filter(|&s| {
                let (raw, filt) = smoothing_rms(s);
                filt < 0.5 * raw
            })
            .count()
    }

    /// Claim 50 over other bearing-noise seeds (`NOISE_SEEDS`), as measured: it holds at every
    /// one of them.
    #[test]
    fn kalman_smooths_over_noise_seeds() {
        assert_eq!(smoothing_seed_count(super::NOISE_SEEDS), 20);
    }
}

// ------------------------------------------- [D] Fig. 2 and the INDECT rows of docs/fidelity.md

#[path = "common/fidelity.rs"]
mod fidelity;

/// Fig. 2 of [D] §3.2: the course change between the LVF guidance vectors at t and t − Δt
/// while the target (R = 5, at the origin) moves north by `shift` units, over a 41 × 41 grid of
/// UAV positions on [−20, 20]²; (mean change within r ≤ R, mean change for r ≥ 3R, mean over
/// the grid, share of points per 30° bin).
fn course_change(shift: f64) -> (f64, f64, f64, [f64; 6]) {
    use sortie_engine::guidance::standoff::lvf;
    let (mut near, mut nn, mut far, mut nf, mut all, mut na) = (0.0, 0, 0.0, 0, 0.0, 0);
    let mut bins = [0.0; 6];
    for i in -20..=20 {
        for j in -20..=20 {
            let p = [i as f64, j as f64];
            let (Some(a), Some(b)) = (
                lvf([p[0], p[1]], 5.0, 1.0, 1.0),
                lvf([p[0], p[1] - shift], 5.0, 1.0, 1.0),
            ) else {
                continue;
            };
            let d = (a[0] * b[1] - a[1] * b[0])
                .atan2(a[0] * b[0] + a[1] * b[1])
                .abs()
                .to_degrees();
            let r = p[0].hypot(p[1] - shift / 2.0);
            if r <= 5.0 {
                near += d;
                nn += 1;
            }
            if r >= 15.0 {
                far += d;
                nf += 1;
            }
            all += d;
            na += 1;
            bins[((d / 30.0) as usize).min(5)] += 1.0;
        }
    }
    let n = na as f64;
    (
        near / nn as f64,
        far / nf as f64,
        all / n,
        bins.map(|b| b / n),
    )
}

/// Claim 52 (Fig. 2): the course change is largest near the target, and larger for a 5-unit
/// than for a 2-unit target move.
#[test]
fn course_change_is_largest_near_the_target_and_grows_with_the_move() {
    let (a, b) = (course_change(2.0), course_change(5.0));
    println!("shift 2: {a:?}\nshift 5: {b:?}");
    assert!(a.0 > 4.0 * a.1 && b.0 > 4.0 * b.1);
    assert!(b.2 > a.2 && b.0 > a.0);
}

/// The `ch5` and `indect` sections, written one after the other by one test: two tests blessing
/// the same file in parallel threads would race (each reads, replaces its section, writes).
#[test]
fn fidelity_rows_of_ch5_and_indect() {
    fidelity_rows_of_ch5();
    fidelity_rows_of_indect();
}

fn fidelity_rows_of_ch5() {
    use fidelity::Claim;
    let e = measure_estimators(OWN_SEEDS[0]);
    let f = measure_fusion(OWN_SEEDS[1]);
    let rows = vec![
        Claim {
            id: "11",
            source: "[Z] §5.3, Fig. 5.1",
            source_figure: "the position-based estimator (§5.2) converges faster in heading than the heading/speed one (§5.1); the old one's speed never converges; after the loss the new prediction drifts less",
            measured: format!(
                "target turning right, speed rising to 900 s, σ 20 m, Te 3 s, lost at 700 s (against the true law): heading within 5° from {:.0} s (§5.1, np 10) / {:.0} s (§5.2, window 30); mean speed error 600–700 s {:.2} / {:.2} m/s; position error at 760 s {:.0} / {:.0} m",
                e.settle[0], e.settle[1], e.speed_err[0], e.speed_err[1], e.drift[0], e.drift[1]
            ),
            reproduced: holds_11(&e),
            cause: "",
            test: "estimation::position_estimator_converges_faster_and_drifts_less",
        },
        Claim {
            id: "12",
            source: "[Z] §5.4, Fig. 5.2 ★",
            source_figure: "fitting error J* with fusion (σ1², 4σ1²) consistently smaller than UAV-1 alone; it rises during the first 150 s while the 50-sample window fills (≈ 60 at most)",
            measured: format!(
                "(5.30)–(5.31) law, σ1 30 m: mean J* at full windows alone {:.1}, fused {:.1}; fused below alone at {:.0} % of the full-window updates ({:.0} % from k = 4); J* alone {:.1} at 30 s, {:.1} at 150 s; largest {:.1}; quadratic target, 200 seeds: {:.1} / {:.1} (analytic n − 3 = 47 / 0.8·47 = 37.6)",
                f.mean[0],
                f.mean[1],
                100.0 * f.share_full,
                100.0 * f.share_all,
                f.rise[0],
                f.rise[1],
                f.peak,
                f.quadratic_mean[0],
                f.quadratic_mean[1]
            ) + &{
                let (least, median, below) = fusion_over_seeds();
                format!(
                    "; the law at the noise seeds {}–{}: fused below alone at {:.0}–100 % of the full-window updates (median {:.0} %), mean J* fused below alone at {below} of 20",
                    NOISE_SEEDS.start(),
                    NOISE_SEEDS.end(),
                    100.0 * least,
                    100.0 * median
                )
            },
            reproduced: holds_12(&f),
            cause: "",
            test: "estimation::fusion_lowers_the_fitting_error",
        },
    ];
    let rows = fidelity::judge_over_seeds(
        rows,
        &fidelity::SeedScan {
            ids: &["11", "12"],
            counts: &seed_counts(),
            seeds: NOISE_SEEDS,
            own: "the rows' own seeds 5 and 11",
            flights: "the same runs",
            fixed: "target law",
            search: None,
            test: "estimation::verdicts_over_noise_seeds_measured",
        },
    );
    fidelity::check_section(
        "ch5",
        "[Z] Ch. 5 — estimators and data fusion (library: `HeadingSpeedEstimator`, `PositionEstimator`)",
        &rows,
    );
}

fn fidelity_rows_of_indect() {
    use fidelity::Claim;
    let (a, b) = (course_change(2.0), course_change(5.0));
    let (raw, filt) = indect_estimators::smoothing_rms(indect_estimators::OWN_SEED);
    let saa = indect::claims::measure_saa();
    let lv = indect::claims::measure_lvf();
    let ph = indect::claims::measure_phase();
    let el = indect::claims::measure_ellipse();
    let cm = indect::claims::measure_cmommt();
    let bip = indect::claims::measure_bip();
    let saa_rows = saa
        .rows
        .iter()
        .map(|(kt, a, i, l)| format!("{kt:.0} KTAS {a} / {i} / {l} s"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut rows = vec![
        Claim {
            id: "48",
            source: "[D] §2.4 ★",
            source_figure: "at 18° bank, 500 ft of displacement is reached at t = 10 s independently of the airspeed (above ≈ 70 KTAS); detection range (V_UAV + V_traffic)·t",
            measured: format!(
                "first whole second with d ≥ 500 ft, by D-6 / by the engine's vehicle turning at its rate limit g tan 18° / V (update 0.1 s, heading lag 0.01 s) / with the INDECT specs' 0.5 s heading lag and 1 s update: {saa_rows}; engine d(t) within {:.1} % of D-6 over 5–10 s (70–250 KTAS)",
                100.0 * saa.rel_dev
            ),
            reproduced: saa
                .rows
                .iter()
                .all(|&(kt, a, i, _)| i == a && (kt < 70.0 || a == 10)),
            cause: "",
            test: "standoff::the_engine_turn_reaches_500_ft_at_10_s_whatever_the_airspeed, standoff::sense_and_avoid_reproduces_the_derived_table",
        },
        Claim {
            id: "49",
            source: "[D] §3.1",
            source_figure: "triangulation needs ≥ 2 non-parallel bearings, is O(n), exact for noise-free bearings meeting at one point",
            measured: "2–11 UAVs, random weights and direction lengths: fix within 1e-6 m of the target; parallel, single or no bearings: no fix; noisy bearings: the least-squares point (stationary cost)".to_string(),
            reproduced: true,
            cause: "",
            test: "estimation::indect_estimators::noise_free_bearings_meet_at_the_target, estimation::indect_estimators::parallel_or_single_bearings_give_no_fix",
        },
        Claim {
            id: "50",
            source: "[D] §3.1",
            source_figure: "the constant-velocity Kalman filter smooths the triangulated fixes",
            measured: format!("3 UAVs, bearing noise 0.005, target at 15.8 m/s: RMS error {raw:.1} m raw, {filt:.1} m filtered (second half of 300 s); with q = 0 the filter equals the batch least-squares line"),
            reproduced: filt < 0.5 * raw,
            cause: "",
            test: "estimation::indect_estimators::kalman_smooths_triangulated_fixes, estimation::indect_estimators::kalman_without_process_noise_is_the_least_squares_line",
        },
        Claim {
            id: "52",
            source: "[D] §3.2, Fig. 2",
            source_figure: "a target moving between samples changes the course most near the target; 5 units of motion give larger changes than 2",
            measured: format!(
                "R = 5, 41 × 41 grid: mean course change within R {:.1}° / {:.1}°, beyond 3R {:.1}° / {:.1}°, over the grid {:.1}° / {:.1}° (moves of 2 / 5 units); share below 30°: {:.0} % / {:.0} %",
                a.0, b.0, a.1, b.1, a.2, b.2, 100.0 * a.3[0], 100.0 * b.3[0]
            ),
            reproduced: a.0 > 4.0 * a.1 && b.0 > 4.0 * b.1 && b.2 > a.2,
            cause: "",
            test: "estimation::course_change_is_largest_near_the_target_and_grows_with_the_move",
        },
        Claim {
            id: "51",
            source: "[D] §3.2, Fig. 1",
            source_figure: "an LVF trajectory from any start converges to the circle r = R; the field's magnitude is v0; β = ±1 selects the direction",
            measured: format!(
                "R = 5, v0 = 1: ‖LVF‖ = v0 to {:.1e} on the Fig. 1 grid; {} starts (r0 0.25–50, both β): r(t) follows the derived radial law ṙ = −v0 (r² − R²)/(r² + R²) to {:.1e}, |r − R|/R at t = 150 ≤ {:.1e}, {} of {} circulating with β; engine flights (R 1 km, 25 m/s, 10°/s): {} starts inside and outside, |r − R| ≤ {:.1} % of R after 450 s, {} of {} with β",
                lv.magnitude_dev,
                lv.starts,
                lv.law_dev,
                lv.final_dev,
                lv.circulation_ok,
                lv.starts,
                lv.flights,
                100.0 * lv.flight_dev,
                lv.flight_circulation_ok,
                lv.flights
            ),
            reproduced: lv.final_dev < 1e-3
                && lv.circulation_ok == lv.starts
                && lv.flight_dev < 0.05
                && lv.flight_circulation_ok == lv.flights,
            cause: "",
            test: "standoff::lvf_trajectories_converge_to_the_circle_from_any_start",
        },
        Claim {
            id: "53",
            source: "[D] §3.2, D-28/D-29",
            source_figure: "the speed law v = kR(θ − θ_D) + v0 drives the UAVs to equal spacing θ_D = 2π/n (180° for two)",
            measured: format!(
                "engine flights, k = 0.01 s⁻¹, R 1 km: two members from 60° apart end within {:.2}° of 180°, three from 0/40/100° within {:.2}° of 120° (last 300 s of 1500 s); two-member decay rate of |θ − π| in the unclipped regime {:.4} s⁻¹, the law's 2k = {:.4} s⁻¹ (θ̇ = −2k(θ − π) on the circle)",
                ph.final_err2_deg, ph.final_err3_deg, ph.rate2, ph.rate2_law
            ),
            reproduced: ph.final_err2_deg < 2.0
                && ph.final_err3_deg < 3.0
                && (ph.rate2 - ph.rate2_law).abs() < 0.15 * ph.rate2_law,
            cause: "",
            test: "standoff::phase_keeping_reaches_equal_spacing_at_the_laws_rate, standoff::two_phased_uavs_settle_half_an_orbit_apart",
        },
        Claim {
            id: "54",
            source: "[D] §3.2, D-24–D-27",
            source_figure: "uncertainty stretches the orbit to the ellipse of semi-axes σ_i + r_off",
            measured: format!(
                "library field `lvf_elliptical` (not flown: the Plan carries no n_σ or r_off), correlated P_p, n_σ 2, r_off 300 m, {} starts: semi-axes {:.1} / {:.1} m (n_σ sqrt(λ_i) + r_off, written out) against the orbit's {:.1} / {:.1} m; largest |(u/a)² + (v/b)² − 1| on the last lap {:.1e}",
                el.starts, el.axes[0], el.axes[1], el.orbit_axes[0], el.orbit_axes[1], el.ellipse_dev
            ),
            reproduced: el.ellipse_dev < 1e-3
                && (0..2).all(|i| (el.orbit_axes[i] - el.axes[i]).abs() < 1e-3 * el.axes[i]),
            cause: "",
            test: "standoff::uncertainty_stretches_the_orbit_to_the_sigma_plus_r_off_ellipse, standoff::elliptical_field_circulates_on_the_ellipse",
        },
        Claim {
            id: "55",
            source: "[D] §4.2, D-31",
            source_figure: "A is in [0, n]; a team that observes every target all the time scores n",
            measured: format!(
                "§4.2.3 case (n = 2, 2 km sensors, 1200 s): A-CMOMMT {:.3}, B-CMOMMT {:.3}, assignment {:.3}, each within {:.3} of the share counted from the flown trajectories; with 50 km sensors {:.3} / {:.3} / {:.3}; `metric_a` against D-31 on {} random B(t): largest deviation {:.1e}",
                cm.a[0], cm.a[1], cm.a[2], cm.a_vs_samples, cm.a_full[0], cm.a_full[1], cm.a_full[2], cm.random_cases, cm.random_dev
            ),
            reproduced: cm.a.iter().all(|a| (0.0..=2.0).contains(a))
                && cm.a_full == [2.0, 2.0, 2.0]
                && cm.random_dev == 0.0,
            cause: "",
            test: "cmommt::metric_a_is_n_when_every_target_is_always_observed",
        },
        Claim {
            id: "56",
            source: "[D] §4.2.3",
            source_figure: "B-CMOMMT beats A-CMOMMT when one robot is pulled by two targets moving apart while a free robot idles",
            measured: format!(
                "r1 between t1, t2 moving apart at 8 m/s, r2 free 21 km away: A = {:.3} (A-CMOMMT) vs {:.3} (B-CMOMMT); B's free robot answered a help request, A's never: {}",
                cm.a[0], cm.a[1], cm.help_answered
            ),
            reproduced: cm.a[1] > cm.a[0] + 0.2 && cm.help_answered,
            cause: "",
            test: "cmommt::b_cmommt_fixes_the_robot_between_two_targets, cmommt::metric_a_is_n_when_every_target_is_always_observed",
        },
        Claim {
            id: "57",
            source: "[D] §4.2.4, D-33",
            source_figure: "the BIP assigns each target exactly one robot and each robot at most one target, minimising the maximum robot–target distance",
            measured: format!(
                "{} random cases with n ≤ m ≤ 6: {} where D differs from brute force over every injective map or a constraint breaks; {} of {} cases with m < n refused as infeasible",
                bip.cases, bip.wrong, bip.infeasible_refused, bip.infeasible_cases
            ),
            reproduced: bip.wrong == 0 && bip.infeasible_refused == bip.infeasible_cases,
            cause: "",
            test: "cmommt::bip_equals_brute_force_on_small_cases, cmommt::bottleneck_assignment_equals_brute_force",
        },
    ];
    rows.sort_by_key(|r| r.id.parse::<u32>().unwrap());
    // Claim 50 is the one INDECT row measured on noise drawn at one seed: run again at others.
    let rows = fidelity::judge_over_seeds(
        rows,
        &fidelity::SeedScan {
            ids: &["50"],
            counts: &[indect_estimators::smoothing_seed_count(NOISE_SEEDS)],
            seeds: NOISE_SEEDS,
            own: "the row's own seed 5",
            flights: "the same run",
            fixed: "geometry",
            search: None,
            test: "estimation::indect_estimators::kalman_smooths_over_noise_seeds",
        },
    );
    fidelity::check_section(
        "indect",
        "[D] INDECT D2.6 — sense and avoid, estimators, stand-off, CMOMMT (§2.4, §3.1, §3.2, §4.2)",
        &rows,
    );
}
