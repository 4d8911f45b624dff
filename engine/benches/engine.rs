//! Engine benchmarks (`cargo bench -p sortie-engine`); figures go to `docs/benchmarks.md`.
//!
//! - `ptem_grid_1000x1000x17/{1,all}_threads`: 1.7e7 Gaussian term evaluations per iteration.
//! - `tps_update_17_threats`: one TPS guidance update.
//! - `ch4_tps_mission`: the whole Ch. 4 TPS mission.
//! - `gradient_update_17_threats` vs `point_search_update_17_threats`: one Ch. 7 / Ch. 6 update
//!   (explanation included) on the 17-Gaussian Ch. 7 map, UAV at the edge of r1 tracking the
//!   case-1 target ([Z] §7.3: the gradient search is ≈ 10× cheaper).
use criterion::{Criterion, criterion_group, criterion_main};
use sortie_engine::guidance::tps::{Mode, WaypointStrategy};
use sortie_engine::guidance::{Context, Strategy as _};
use sortie_engine::plan::*;
use sortie_engine::{Ptem, State, fly};
use std::hint::black_box;

#[path = "../tests/bb/mod.rs"]
mod bb;
#[path = "../tests/ch7/mod.rs"]
mod ch7;
#[path = "../tests/common/mod.rs"]
mod common;

fn map17() -> ThreatMap {
    let mut m = common::ch4_map();
    let mut k = 0;
    while m.threats.len() < 17 {
        let x = -40.0 + 13.0 * (k % 7) as f64;
        let y = -35.0 + 17.0 * (k / 7) as f64;
        m.threats.push(common::gauss(
            &format!("X{k}"),
            [x, y],
            [1.5 + 0.1 * k as f64, 1.8],
        ));
        k += 1;
    }
    m
}

fn bench(c: &mut Criterion) {
    let map = map17();
    let ptem = Ptem::new(&map);
    let area = Area {
        x_min_m: -50_000.0,
        x_max_m: 50_000.0,
        y_min_m: -50_000.0,
        y_max_m: 50_000.0,
    };
    let mut g = c.benchmark_group("ptem_grid_1000x1000x17");
    g.sample_size(10);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("1_thread", |b| {
        b.iter(|| one.install(|| black_box(ptem.grid(&area, 1000, 1000, 1900.0))))
    });
    g.bench_function("all_threads", |b| {
        b.iter(|| black_box(ptem.grid(&area, 1000, 1000, 1900.0)))
    });
    g.finish();

    let w = common::ch4_waypoints();
    let limits = common::ch4_vehicle("u", Guidance::Tps(w.clone())).limits;
    // A vehicle on the edge of threat A's region at 1450 s (a searching update, case 2–4).
    let state = State {
        p: [1_000.0, -14_000.0],
        heading: std::f64::consts::PI,
        speed: 50.0,
    };
    c.bench_function("tps_update_17_threats", |b| {
        b.iter(|| {
            let mut s = WaypointStrategy::new(Mode::Tps, &w).unwrap();
            s.observe(0.0, [35_000.0, -14_000.0]);
            let ctx = Context {
                t: 1450.0,
                ts: 3.0,
                state,
                initial_speed: 50.0,
                limits: &limits,
                ptem: &ptem,
                target: None,
            };
            black_box(s.update(&ctx))
        })
    });
    {
        let ptem = Ptem::new(&ch7::ch7_map());
        let limits = ch7::ch7_limits();
        // Near 210 s of case 1: the UAV by r1, the target estimate 1.5 km ahead.
        let state = State {
            p: [6_330.0, -9_500.0],
            heading: 109f64.to_radians(),
            speed: 26.1,
        };
        let target = Some(sortie_engine::TargetEstimate {
            t_s: 210.0,
            p: [5_820.0, -8_090.0],
            heading: 105f64.to_radians(),
            speed: 26.2,
        });
        let ctx = Context {
            t: 210.0,
            ts: 3.0,
            state,
            initial_speed: 40.0,
            limits: &limits,
            ptem: &ptem,
            target,
        };
        let sortie_engine::plan::Guidance::Gradient(g) = ch7::gradient_guidance() else {
            unreachable!()
        };
        let mut gs = sortie_engine::guidance::gradient::GradientSearch::new(&g);
        c.bench_function("gradient_update_17_threats", |b| {
            b.iter(|| black_box(gs.update(black_box(&ctx))))
        });
        c.bench_function("gradient_analyse_17_threats", |b| {
            b.iter(|| black_box(gs.analyse(black_box(&ctx))))
        });
        let sortie_engine::plan::Guidance::PointSearch(p) = ch7::point_search_guidance() else {
            unreachable!()
        };
        let mut ps = sortie_engine::guidance::point_search::PointSearchStrategy::new(&p);
        c.bench_function("point_search_update_17_threats", |b| {
            b.iter(|| black_box(ps.update(black_box(&ctx))))
        });
    }
    let plan = common::ch4_plan("tps");
    let mut g = c.benchmark_group("mission");
    g.sample_size(10);
    g.bench_function("ch4_tps_mission", |b| {
        b.iter(|| black_box(fly(&plan).unwrap()))
    });
    g.finish();
}

/// [B] prediction on the spec's full 200 × 200 × 250 grid ([B] §3, Table 1):
/// - `predict/astar_200x200x250`: terrain sampling + the improved A* (jump expansion);
/// - `predict/bridge_pdf_one_instant`: one instant (Ω(t), the truncated cell pdf, the altitude
///   marginal, 1600 Monte Carlo draws) at 360 s;
/// - `predict/whole_prediction`: `predict` end to end (planning + 6 instants + RMSE curve).
fn bench_predict(c: &mut Criterion) {
    use sortie_engine::predict::{self, GridSpec, astar, terrain::TerrainGrid};
    let plan = bb::bb_plan([200, 200, 250]);
    let p = &plan.predictions[0];
    let mut g = c.benchmark_group("predict");
    g.sample_size(10);
    g.bench_function("astar_200x200x250", |b| {
        b.iter(|| {
            let tg = TerrainGrid::new(GridSpec::of(p).unwrap(), plan.terrain.as_ref(), p);
            black_box(
                astar::search(&tg, [20, 180, 0], [180, 40, 0], p.heuristic_weights, true)
                    .unwrap()
                    .cost_m,
            )
        })
    });
    let planned = predict::plan_path(&plan, p).unwrap();
    let mean = predict::Mean::new(&planned.path).unwrap();
    let t_g = planned.path[planned.path.len() - 1].t_s;
    g.bench_function("bridge_pdf_one_instant", |b| {
        b.iter(|| {
            black_box(predict::predict_instant(
                &plan,
                p,
                &planned.tg,
                &mean,
                0.0,
                t_g,
                360.0,
                2,
            ))
        })
    });
    g.bench_function("whole_prediction", |b| {
        b.iter(|| black_box(predict::predict(&plan, p).unwrap().arrival_s))
    });
    g.finish();
}

criterion_group!(benches, bench, bench_predict);
criterion_main!(benches);
