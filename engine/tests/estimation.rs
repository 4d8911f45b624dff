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
