//! Property tests. Run longer with `PROPTEST_CASES=10000 cargo test -p sortie-engine --test properties`.
//!
//! - forall map m, point p: analytic ∇f and Hessian match central differences.
//! - forall map m, disk D: the disk minimum is no worse than a dense brute-force search.
//! - forall map m, point p: |subset(p) − f(p)| ≤ the subset's stated bound.
//! - forall map m, point p: p lies in exactly one of A1, A2, A3.
//! - forall mission m, update k: |Δψ_k| ≤ ψmax, V_k ∈ [Vmin, Vmax], ΔV_k/Ts ∈ [amin, amax].
mod common;
use common::*;
use proptest::prelude::*;
use sortie_engine::plan::*;
use sortie_engine::{LocalSubset, Ptem, Region, fly, vehicle::wrap_pi};

fn arb_threat() -> impl Strategy<Value = Threat> {
    (
        -10.0..10.0f64,
        -10.0..10.0f64,
        0.5..3.0f64,
        0.5..3.0f64,
        -1.5..1.5f64,
    )
        .prop_map(|(x, y, sx, sy, rot)| Threat {
            name: "t".into(),
            kind: ThreatKind::Gaussian {
                mean: MeanLaw::Velocity {
                    at_m: [x * KM, y * KM],
                    velocity_mps: [1.0, -2.0],
                },
                sigma: SigmaLaw::Fixed {
                    sigma_m: [sx * KM, sy * KM],
                },
                rotation_rad: rot,
            },
            active: None,
        })
}

fn arb_map() -> impl Strategy<Value = ThreatMap> {
    prop::collection::vec(arb_threat(), 1..8).prop_map(|threats| ThreatMap {
        fmax_per_m2: Some(per_km2_to_per_m2(0.0001)),
        fr_per_m2: per_km2_to_per_m2(0.005),
        threats,
        zones: vec![],
        collision: None,
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn gradient_and_hessian_match_central_differences(map in arb_map(), x in -12.0..12.0f64, y in -12.0..12.0f64, t in 0.0..500.0f64) {
        let m = Ptem::new(&map);
        let p = [x * KM, y * KM];
        let h = 1.0;
        let g = m.gradient(p, t);
        let hs = m.hessian(p, t);
        let fx = (m.value([p[0] + h, p[1]], t) - m.value([p[0] - h, p[1]], t)) / (2.0 * h);
        let fy = (m.value([p[0], p[1] + h], t) - m.value([p[0], p[1] - h], t)) / (2.0 * h);
        let scale_g = g[0].abs().max(g[1].abs()).max(1e-14);
        prop_assert!((g[0] - fx).abs() <= 1e-5 * scale_g + 1e-18, "fx {} vs {}", g[0], fx);
        prop_assert!((g[1] - fy).abs() <= 1e-5 * scale_g + 1e-18, "fy {} vs {}", g[1], fy);
        let gx = |q: [f64; 2]| m.gradient(q, t);
        let hxx = (gx([p[0] + h, p[1]])[0] - gx([p[0] - h, p[1]])[0]) / (2.0 * h);
        let hyy = (gx([p[0], p[1] + h])[1] - gx([p[0], p[1] - h])[1]) / (2.0 * h);
        let hxy = (gx([p[0], p[1] + h])[0] - gx([p[0], p[1] - h])[0]) / (2.0 * h);
        let scale_h = hs[0][0].abs().max(hs[1][1].abs()).max(hs[0][1].abs()).max(1e-20);
        prop_assert!((hs[0][0] - hxx).abs() <= 1e-5 * scale_h + 1e-21);
        prop_assert!((hs[1][1] - hyy).abs() <= 1e-5 * scale_h + 1e-21);
        prop_assert!((hs[0][1] - hxy).abs() <= 1e-5 * scale_h + 1e-21);
        prop_assert_eq!(hs[0][1], hs[1][0]);
    }

    #[test]
    fn disk_minimum_is_no_worse_than_brute_force(map in arb_map(), cx in -8.0..8.0f64, cy in -8.0..8.0f64, r in 0.5..5.0f64) {
        let m = Ptem::new(&map);
        let c = [cx * KM, cy * KM];
        let rd = r * KM;
        let mins = m.disk_minima(c, rd, 0.0);
        prop_assert!(!mins.is_empty());
        let best = mins[0].value;
        let n = 120;
        let mut brute = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=n {
                let q = [c[0] + rd * (2.0 * i as f64 / n as f64 - 1.0), c[1] + rd * (2.0 * j as f64 / n as f64 - 1.0)];
                if (q[0] - c[0]).hypot(q[1] - c[1]) <= rd {
                    brute = brute.min(m.value(q, 0.0));
                }
            }
        }
        for k in 0..720 {
            let th = k as f64 * std::f64::consts::PI / 360.0;
            brute = brute.min(m.value([c[0] + rd * th.cos(), c[1] + rd * th.sin()], 0.0));
        }
        prop_assert!(best <= brute * (1.0 + 1e-6) + 1e-16, "disk {} vs brute {}", best, brute);
        for mn in &mins {
            prop_assert!((mn.at[0] - c[0]).hypot(mn.at[1] - c[1]) <= rd * (1.0 + 1e-9));
        }
        // The tie-break returns a member of S_min.
        let near = m.disk_minimum_nearest(c, rd, 0.0, c);
        prop_assert!(mins.contains(&near));
    }

    #[test]
    fn three_sigma_subset_is_within_its_bound(map in arb_map(), x in -15.0..15.0f64, y in -15.0..15.0f64) {
        let m = Ptem::new(&map);
        let sub = LocalSubset::new(&m, 10.0, 3.0);
        let p = [x * KM, y * KM];
        let full = m.value(p, 10.0);
        let part = sub.value(p);
        prop_assert!(part <= full * (1.0 + 1e-12) + 1e-300);
        prop_assert!(full - part <= sub.error_bound() * (1.0 + 1e-12));
    }

    #[test]
    fn regions_partition_the_plane(map in arb_map(), x in -15.0..15.0f64, y in -15.0..15.0f64) {
        let m = Ptem::new(&map);
        let p = [x * KM, y * KM];
        let f = m.value(p, 0.0);
        let r = m.region(p, 0.0);
        let in1 = f <= m.fmax.unwrap();
        let in3 = f >= m.fr;
        let in2 = !in1 && !in3;
        prop_assert_eq!([in1, in2, in3].iter().filter(|b| **b).count(), 1);
        prop_assert_eq!(r, if in1 { Region::A1 } else if in3 { Region::A3 } else { Region::A2 });
    }
}

fn arb_mission() -> impl Strategy<Value = Plan> {
    (
        arb_map(),
        prop::collection::vec((-15.0..15.0f64, -15.0..15.0f64), 1..3),
        20.0..40.0f64,
        1.0..5.0f64,
        5.0..30.0f64,
        0..3usize,
    )
        .prop_map(|(map, wps, vmin, amax, psi_deg, which)| {
            let w = Waypoints {
                waypoints: wps
                    .iter()
                    .map(|&(x, y)| Waypoint {
                        at_m: [x * KM, y * KM],
                        proximity_m: 500.0,
                        window: None,
                        loc: None,
                    })
                    .collect(),
                heading_points: 11,
                speed_points: 7,
            };
            let g = match which {
                0 => Guidance::Tps(w),
                1 => Guidance::Sch(w),
                _ => Guidance::Sim(w),
            };
            let mut v = ch4_vehicle("u", g);
            v.start.at_m = [-18.0 * KM, -18.0 * KM];
            v.start.speed_mps = vmin + 5.0;
            v.limits = Limits {
                speed_min_mps: vmin,
                speed_max_mps: vmin + 40.0,
                accel_min_mps2: -amax,
                accel_max_mps2: amax,
                turn_rate_radps: psi_deg.to_radians() / 3.0,
            };
            let mut p = base_plan("random", map, vec![v]);
            p.duration_s = 600.0;
            p.dynamics_step_s = 0.5;
            p
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn every_guidance_update_respects_the_limits(plan in arb_mission()) {
        let f = fly(&plan).unwrap();
        let v = &plan.vehicles[0];
        let l = v.limits;
        let ts = plan.step_s;
        let samples = &f.trajectories[0].samples;
        for d in &f.trajectories[0].decisions {
            let s = samples.iter().find(|s| s.t_s == d.t_s).unwrap();
            let dpsi = wrap_pi(d.heading_cmd_rad - s.heading_rad).abs();
            prop_assert!(dpsi <= l.turn_rate_radps * ts + 1e-9, "turn {} at {}", dpsi, d.t_s);
            prop_assert!(d.speed_cmd_mps >= l.speed_min_mps - 1e-9 && d.speed_cmd_mps <= l.speed_max_mps + 1e-9);
            let a = (d.speed_cmd_mps - s.speed_mps) / ts;
            prop_assert!(a >= l.accel_min_mps2 - 1e-9 && a <= l.accel_max_mps2 + 1e-9, "accel {}", a);
        }
    }
}
