//! Ch. 5 estimation claims ([Z] §5.3–5.4), and grid determinism.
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

fn fly(est: &mut dyn TargetEstimator) -> Run {
    let te = 3.0;
    let sigma = 20.0;
    let mut noise = Noise::new(5, "target-1");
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

#[test]
fn position_estimator_converges_faster_and_drifts_less() {
    let mut old = HeadingSpeedEstimator::new(10);
    let mut new = PositionEstimator::new(30);
    let (ro, rn) = (fly(&mut old), fly(&mut new));
    let tol = 5f64.to_radians();
    let (so, sn) = (settle_time(&ro, tol), settle_time(&rn, tol));
    println!(
        "settle old {so} s new {sn} s; drift at 760 s old {:.1} m new {:.1} m",
        ro.pos_err_after_loss, rn.pos_err_after_loss
    );
    assert!(sn < so, "new {sn} s vs old {so} s");
    assert!(rn.pos_err_after_loss < ro.pos_err_after_loss);
}

#[test]
fn fusion_lowers_the_fitting_error() {
    // §5.4: σ1² and 4σ1², window 50, Te = 3 s, 450 s, the (5.30)–(5.31) law.
    let law_v = |t: f64| 1000.0 * (-(0.00015 * t).sin() + 0.099);
    let law_psi = |t: f64| 1.0 - t / 220.0 + (t / 615.0).powi(3) + 3.0 * (0.002 * t).sin();
    let s1 = 30.0;
    let (mut n1, mut n2) = (Noise::new(11, "uav-1"), Noise::new(11, "uav-2"));
    let mut alone = PositionEstimator::new(50);
    let mut fused = PositionEstimator::new(50);
    let mut p = [-5000.0, -20000.0];
    let mut t = 0.0;
    let (mut j_alone, mut j_fused) = (0.0, 0.0);
    let mut count = 0;
    for k in 1..=150 {
        let tk = k as f64 * 3.0;
        while t < tk - 1e-9 {
            let tm = t + 0.05;
            p[0] += law_v(tm) * law_psi(tm).cos() * 0.1;
            p[1] += law_v(tm) * law_psi(tm).sin() * 0.1;
            t += 0.1;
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
        if k >= 50 {
            j_alone += alone.fitting_error(s1);
            j_fused += fused.fitting_error(s1);
            count += 1;
        }
    }
    println!(
        "mean J* alone {:.1} fused {:.1}",
        j_alone / count as f64,
        j_fused / count as f64
    );
    assert!(j_fused < j_alone);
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

    /// Claim 50 (§3.1): the filter smooths the triangulated fixes. Three UAVs' noisy bearings to
    /// a target moving at constant velocity: the filtered positions' RMS error is below the raw
    /// fixes' over the second half of the track.
    /// The RMS errors (raw fixes, filtered) of that track, m.
    pub fn smoothing_rms() -> (f64, f64) {
        let mut g = Lcg(5);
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
        let (raw, filt) = smoothing_rms();
        println!("RMS error: raw fixes {raw:.1} m, filtered {filt:.1} m");
        assert!(filt < 0.5 * raw, "raw {raw} filtered {filt}");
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

#[test]
fn fidelity_rows_of_indect() {
    use fidelity::Claim;
    let (a, b) = (course_change(2.0), course_change(5.0));
    let (raw, filt) = indect_estimators::smoothing_rms();
    let rows = vec![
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
    ];
    fidelity::check_section(
        "indect",
        "[D] INDECT D2.6 — estimators and stand-off (§3.1, §3.2)",
        &rows,
    );
}
