//! [B] Brownian-bridge 4-D prediction ([B] §2–§4): property tests of the
//! pieces and the case study on a reduced grid (50 × 50 × 60 over the same 10 km × 10 km ×
//! 700 m and the spec's terrain). Run the property tests longer with
//! `PROPTEST_CASES=10000 cargo test -p sortie-engine --test predict`; the full-size case (the
//! spec's 200 × 200 × 250 grid) is `full_case_study`, `--ignored`, best in `--release`.

mod bb;

use bb::{bb_plan, bb_prediction, bb_terrain};
use proptest::prelude::*;
use sortie_engine::predict::altitude::altitude;
use sortie_engine::predict::spline::{Ends, Spline};
use sortie_engine::predict::terrain::TerrainGrid;
use sortie_engine::predict::timing::Timing;
use sortie_engine::predict::{self, GridSpec, PredictionOutput, astar, bridge, smooth};
use sortie_engine::{fly, predict as run_predict};

const REDUCED: [u32; 3] = [50, 50, 60];

fn reduced() -> PredictionOutput {
    let plan = bb_plan(REDUCED);
    run_predict(&plan, &plan.predictions[0]).expect("the reduced case predicts")
}

fn report(out: &PredictionOutput) {
    println!(
        "arrival {:.2} s (scheduled {} s), S_total {:.1} m (straight {:.1} m), 3-D length {:.1} m, A* expanded {} pushed {} jump points {} voxels {} cost {:.1} m, raised {}",
        out.arrival_s,
        out.scheduled_arrival_s,
        out.horizontal_length_m,
        out.straight_line_m,
        out.length_m,
        out.search.expanded,
        out.search.pushed,
        out.search.jump_points,
        out.search.voxels,
        out.search.cost_m,
        out.search.raised_points
    );
    for i in &out.instants {
        println!(
            "t {:>5} s mu ({:.1}, {:.1}, {:.1}) sigma {:.2} m cells {} mass_in_omega {:.9} window {:.9} z [{:.2}, {:.2}] samples {}",
            i.t_s,
            i.mu_m[0],
            i.mu_m[1],
            i.mu_m[2],
            i.sigma_m,
            i.cells.len(),
            i.mass_in_omega,
            i.window_mass,
            i.altitude.z_lower_m,
            i.altitude.z_upper_m,
            i.samples.len()
        );
    }
    for r in &out.rmse {
        println!(
            "RMSE n = {:>5}: {:.6} (multinomial expectation {:.6})",
            r.n, r.rmse, r.expected
        );
    }
}

#[test]
fn reduced_case_study() {
    let out = reduced();
    report(&out);
    // §2.8: S_total a little above the 10,630 m straight line; t_total = 7 + (S − 49)/14.
    assert!(out.horizontal_length_m >= out.straight_line_m - 1e-6);
    assert!(
        out.horizontal_length_m < 1.10 * out.straight_line_m,
        "{}",
        out.horizontal_length_m
    );
    let t = Timing {
        v_h: 14.0,
        a_h: 4.0,
        s_total: out.horizontal_length_m,
    };
    assert!((out.arrival_s - t.t_total()).abs() < 1e-9);
    assert!(
        out.arrival_s > 762.0 && out.arrival_s < 840.0,
        "arrival {}",
        out.arrival_s
    );
    // μ(t) passes through the endpoints (§4.9 claim 58).
    let (first, last) = (out.expected[0], *out.expected.last().unwrap());
    assert_eq!([first.x_m, first.y_m, first.z_m], [1000.0, 9000.0, 0.0]);
    assert!(
        (last.x_m - 9000.0).abs() < 1e-9
            && (last.y_m - 2000.0).abs() < 1e-9
            && last.z_m.abs() < 1e-9
    );
    assert_eq!(last.t_s, out.arrival_s);
    // Every per-instant pdf and altitude marginal sums to 1 (claim 59).
    assert_eq!(out.instants.len(), 6);
    for i in &out.instants {
        let s: f64 = i.cells.iter().map(|c| c.mass).sum();
        assert!((s - 1.0).abs() < 1e-12, "pdf at {} sums to {s}", i.t_s);
        let a: f64 = i.altitude.masses.iter().sum();
        assert!((a - 1.0).abs() < 1e-12);
        assert!(i.mass_in_omega > 0.0 && i.mass_in_omega <= i.window_mass + 1e-15);
        assert_eq!(i.samples.len(), 400);
        // Bridge σ ≤ sqrt(767/4) = 13.85 m with unit diffusion (B-3), largest mid-flight.
        assert!(i.sigma_m <= (out.arrival_s / 4.0).sqrt() + 1e-12);
    }
    // §2.8: the lens of two 510 m disks 840 m apart at cruise has half-width ≈ 289 m.
    let mid = &out.instants[2];
    let (a, b) = (mid.strs.a, mid.strs.b);
    assert_eq!((a.radius_m, b.radius_m), (510.0, 510.0));
    let d = (a.centre_m[0] - b.centre_m[0]).hypot(a.centre_m[1] - b.centre_m[1]);
    let half = (510f64.powi(2) - (d / 2.0).powi(2)).sqrt();
    println!(
        "lens at {} s: centres {d:.1} m apart, half-width {half:.1} m",
        mid.t_s
    );
    assert!(
        (d - 840.0).abs() < 25.0 && (half - 289.3).abs() < 20.0,
        "d {d} half {half}"
    );
}

/// §4.9 claim 61: the Monte Carlo RMSE falls with n, like n^(−1/2). With unit diffusion the
/// reduced grid's 200 m cells hold σ ≤ 14 m in one cell (RMSE ≈ 0), so this uses D = 400 m²/s
/// (σ ≤ 277 m, a 21 × 21-cell window).
#[test]
fn rmse_falls_like_inverse_sqrt_n() {
    let mut plan = bb_plan(REDUCED);
    plan.predictions[0].diffusion_m2ps = 400.0;
    let out = run_predict(&plan, &plan.predictions[0]).unwrap();
    for r in &out.rmse {
        println!(
            "D = 400: RMSE n = {:>5}: {:.6} (multinomial expectation {:.6})",
            r.n, r.rmse, r.expected
        );
    }
    let r = |n: u32| out.rmse.iter().find(|p| p.n == n).unwrap().rmse;
    for w in out.rmse.windows(2) {
        assert!(w[1].expected < w[0].expected);
    }
    assert!(r(400) < r(50), "RMSE(400) {} vs RMSE(50) {}", r(400), r(50));
    assert!(r(1600) < r(25));
    let ratio = r(25) / r(1600);
    assert!(
        ratio > 3.0 && ratio < 20.0,
        "RMSE(25)/RMSE(1600) = {ratio} (n^-1/2 gives 8)"
    );
}

#[test]
fn bridge_sigma_at_midpoint_is_13_85_m() {
    let s = bridge::sigma(383.5, 0.0, 767.0, 1.0);
    assert!(
        (s - (767.0f64 / 4.0).sqrt()).abs() < 1e-12 && (s - 13.85).abs() < 5e-3,
        "{s}"
    );
    assert_eq!(bridge::sigma(0.0, 0.0, 767.0, 1.0), 0.0);
    assert_eq!(bridge::sigma(767.0, 0.0, 767.0, 1.0), 0.0);
}

#[test]
fn timing_reproduces_the_straight_path() {
    let t = Timing {
        v_h: 14.0,
        a_h: 4.0,
        s_total: 10_630.0,
    };
    assert_eq!(t.t_acc(), 3.5);
    assert_eq!(t.d_acc(), 24.5);
    assert!((t.t_total() - (7.0 + (10_630.0 - 49.0) / 14.0)).abs() < 1e-12);
    assert!((t.t_total() - 762.785_714).abs() < 1e-5);
    // §2.8: 767 s ⇔ S_total = 14·760 + 49 = 10,689 m.
    assert!(
        (Timing {
            s_total: 10_689.0,
            ..t
        }
        .t_total()
            - 767.0)
            .abs()
            < 1e-12
    );
}

#[test]
fn altitude_matches_the_derived_values() {
    let a = altitude(100.0, 3.0, 10.0);
    assert!((a.sigma_m - 3.25).abs() < 1e-12);
    assert!((a.a + 0.923_077).abs() < 1e-5 && (a.b - 3.076_923).abs() < 1e-5);
    assert!((a.phi_mass - 0.82097).abs() < 5e-6, "{}", a.phi_mass);
    assert!((a.mean_m - 100.0 - 1.018).abs() < 5e-4, "{}", a.mean_m);
    let peak = 1.0 / (3.25 * (2.0 * std::f64::consts::PI).sqrt() * a.phi_mass);
    assert!((peak - 0.1495).abs() < 5e-5, "{peak}");
    let s: f64 = a.masses.iter().sum();
    assert!((s - 1.0).abs() < 1e-14);
}

#[test]
fn plain_astar_expands_more_than_jump_astar() {
    let plan = bb_plan(REDUCED);
    let p = &plan.predictions[0];
    let g = GridSpec::of(p).unwrap();
    let tg = TerrainGrid::new(g, plan.terrain.as_ref(), p);
    let s = [20, 45, 0];
    let e = [45, 10, 0];
    let jump = astar::search(&tg, s, e, p.heuristic_weights, true).unwrap();
    let plain = astar::search(&tg, s, e, p.heuristic_weights, false).unwrap();
    println!(
        "jump: expanded {} cost {:.1}; plain: expanded {} cost {:.1}",
        jump.expanded, jump.cost_m, plain.expanded, plain.cost_m
    );
    assert!(jump.expanded < plain.expanded);
    // Near-optimal (B-2b): within a few per cent of the plain search.
    assert!(jump.cost_m <= 1.05 * plain.cost_m);
}

#[test]
fn predictions_are_deterministic_across_runs_and_threads() {
    let plan = bb_plan(REDUCED);
    let bytes = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| serde_json::to_vec(&fly(&plan).unwrap()).unwrap())
    };
    let one = bytes(1);
    assert_eq!(one, bytes(1));
    assert_eq!(one, bytes(2));
}

#[test]
fn a_plan_with_predictions_and_no_vehicles_flies() {
    let plan = bb_plan(REDUCED);
    let f = fly(&plan).unwrap();
    assert!(f.trajectories.is_empty());
    assert_eq!(f.predictions.len(), 1);
    assert_eq!(f.predictions[0].name, "delivery");
}

#[test]
#[ignore = "full 200 × 200 × 250 grid; run with --release -- --ignored --nocapture"]
fn full_case_study() {
    let plan = bb_plan([200, 200, 250]);
    let t0 = std::time::Instant::now();
    let out = run_predict(&plan, &plan.predictions[0]).unwrap();
    println!("full case: {:.2} s", t0.elapsed().as_secs_f64());
    report(&out);
}

fn is_c2_at_knots(s: &Spline, t: &[f64]) -> bool {
    (1..t.len() - 1).all(|i| {
        let (l, r) = (s.eval3_piece(i - 1, t[i]), s.eval3_piece(i, t[i]));
        (0..3).all(|k| (l[k] - r[k]).abs() <= 1e-9 * (1.0 + l[k].abs().max(r[k].abs())) * 1e3)
    })
}

fn knots() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (3usize..20)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(0.1f64..10.0, n - 1),
                prop::collection::vec(-100.0f64..100.0, n),
            )
        })
        .prop_map(|(h, y)| {
            let mut t = vec![0.0];
            for d in h {
                t.push(t[t.len() - 1] + d);
            }
            (t, y)
        })
}

proptest! {
    /// forall knots (t, y), ends e. spline(t_i) = y_i and it is C² at interior knots.
    #[test]
    fn spline_interpolates_and_is_c2((t, y) in knots(), s0 in -5.0f64..5.0, s1 in -5.0f64..5.0, natural in any::<bool>()) {
        let ends = if natural { Ends::Natural } else { Ends::Clamped(s0, s1) };
        let s = Spline::new(&t, &y, ends).unwrap();
        for (ti, yi) in t.iter().zip(&y) {
            prop_assert!((s.eval(*ti) - yi).abs() < 1e-9 * (1.0 + yi.abs()));
        }
        prop_assert!(is_c2_at_knots(&s, &t));
        match ends {
            Ends::Natural => {
                prop_assert!(s.eval3(t[0])[2].abs() < 1e-8);
                prop_assert!(s.eval3(t[t.len() - 1])[2].abs() < 1e-8);
            }
            Ends::Clamped(a, b) => {
                prop_assert!((s.eval3(t[0])[1] - a).abs() < 1e-8);
                prop_assert!((s.eval3(t[t.len() - 1])[1] - b).abs() < 1e-8);
            }
        }
    }

    /// forall v_h, a_h, S. t(s) is monotone, t(0) = 0 and t(S_total) = t_total.
    #[test]
    fn timing_is_monotone_and_ends_at_t_total(v in 1.0f64..40.0, a in 0.5f64..10.0, s_total in 1.0f64..20_000.0, fr in prop::collection::vec(0.0f64..1.0, 2..50)) {
        let t = Timing { v_h: v, a_h: a, s_total };
        prop_assert_eq!(t.t_of_s(0.0), 0.0);
        prop_assert!((t.t_of_s(s_total) - t.t_total()).abs() < 1e-9 * t.t_total());
        let mut s: Vec<f64> = fr.iter().map(|f| f * s_total).collect();
        s.sort_by(f64::total_cmp);
        for w in s.windows(2) {
            prop_assert!(t.t_of_s(w[1]) >= t.t_of_s(w[0]));
        }
    }

    /// forall μ_z, h1, h2. the discretised truncated normal sums to 1.
    #[test]
    fn altitude_marginal_sums_to_one(mu in 0.0f64..700.0, h1 in 0.5f64..20.0, h2 in 0.5f64..20.0) {
        let a = altitude(mu, h1, h2);
        let s: f64 = a.masses.iter().sum();
        prop_assert!((s - 1.0).abs() < 1e-12);
        prop_assert!(a.mean_m >= a.z_lower_m && a.mean_m <= a.z_upper_m);
    }

    /// forall path, α, iterations. smoothing keeps both endpoints.
    #[test]
    fn smoothing_keeps_endpoints(pts in prop::collection::vec((-1e4f64..1e4, -1e4f64..1e4, 0.0f64..700.0), 2..60), alpha in 0.0f64..0.5, it in 0u32..200) {
        let path: Vec<[f64; 3]> = pts.iter().map(|p| [p.0, p.1, p.2]).collect();
        let s = smooth::laplacian(&path, alpha, it);
        prop_assert_eq!(s.len(), path.len());
        prop_assert_eq!(s[0], path[0]);
        prop_assert_eq!(s[s.len() - 1], path[path.len() - 1]);
    }

    /// forall instant t of the reduced case and diffusion D. the truncated pdf sums to 1.
    #[test]
    fn each_instant_pdf_sums_to_one(t in 1.0f64..760.0, d in 0.1f64..50.0) {
        let out = reduced_cached();
        let mean = predict::Mean::new(&out.0.path).unwrap();
        let mut p = bb_prediction(REDUCED);
        p.diffusion_m2ps = d;
        let plan = bb_plan(REDUCED);
        let inst = predict::predict_instant(&plan, &p, &out.1, &mean, 0.0, out.0.arrival_s, t.min(out.0.arrival_s - 1.0), 0);
        let s: f64 = inst.cells.iter().map(|c| c.mass).sum();
        prop_assert!(inst.mass_in_omega == 0.0 || (s - 1.0).abs() < 1e-12, "sum {} mass {}", s, inst.mass_in_omega);
    }

    /// forall start/goal columns. the A* path never enters terrain + clearance outside the
    /// buffers, and after smoothing + the altitude re-check neither do the path points.
    #[test]
    fn astar_path_stays_clear_of_terrain(si in 0u32..50, sj in 0u32..50, gi in 0u32..50, gj in 0u32..50) {
        let mut p = bb_prediction([50, 50, 60]);
        let g = GridSpec::of(&p).unwrap();
        p.from_m = [g.cx(si as usize), g.cy(sj as usize), 0.0];
        p.to_m = [g.cx(gi as usize), g.cy(gj as usize), 0.0];
        prop_assume!((si, sj) != (gi, gj));
        let terrain = bb_terrain();
        let tg = TerrainGrid::new(g, Some(&terrain), &p);
        let found = astar::search(&tg, [si, sj, 0], [gi, gj, 0], p.heuristic_weights, true);
        if let Some(f) = found {
            for v in &f.voxels {
                let c = v[1] as usize * 50 + v[0] as usize;
                let clear = g.cz(v[2] as usize) >= tg.elevation[c] + p.clearance_m;
                prop_assert!(tg.in_buffer[c] || clear, "voxel {:?} inside terrain + clearance", v);
            }
            for w in f.voxels.windows(2) {
                prop_assert!((0..3).all(|k| (w[1][k] as i64 - w[0][k] as i64).abs() <= 1));
            }
            let mut plan = bb_plan([50, 50, 60]);
            plan.predictions[0] = p.clone();
            let planned = predict::plan_path(&plan, &plan.predictions[0]).unwrap();
            for q in &planned.path[1..planned.path.len() - 1] {
                let (i, j) = g.cell_of_xy(q.x_m, q.y_m);
                if !tg.in_buffer[j * 50 + i] {
                    prop_assert!(q.z_m >= terrain.elevation([q.x_m, q.y_m]) + p.clearance_m - 1e-9);
                }
            }
        }
    }
}

fn reduced_cached() -> &'static (PredictionOutput, TerrainGrid) {
    static CELL: std::sync::OnceLock<(PredictionOutput, TerrainGrid)> = std::sync::OnceLock::new();
    CELL.get_or_init(|| {
        let plan = bb_plan(REDUCED);
        let p = &plan.predictions[0];
        let tg = TerrainGrid::new(GridSpec::of(p).unwrap(), plan.terrain.as_ref(), p);
        (reduced(), tg)
    })
}
