//! Engine benchmarks (`cargo bench -p sortie-engine`); figures go to `docs/benchmarks.md`.
//!
//! - `ptem_grid_1000x1000x17/{1,all}_threads`: 1.7e7 Gaussian term evaluations per iteration.
//!   `separable_row_1_thread` beside `reference_plain_row_1_thread`: only the axis-aligned
//!   kernel (`row[i] += ey · ex[i]` over the 17 rows of 1000 × 1000 cells, exps precomputed),
//!   the vector kernel against the plain scalar loop.
//! - `ptem_grid_rotated_1000x1000x17/{1_thread, reference_scalar_libm_1_thread}`: the same map
//!   with every Gaussian rotated (θ = 0.3 + 0.2 k), so no term is separable: the vector kernel
//!   against the scalar per-cell loop it replaced (`GaussAt::value`'s formula, `libm::exp`),
//!   bit-identical results.
//! - `tps_update_17_threats`: one TPS guidance update.
//! - `tps_update_17_threats_{0,10,100}_zones`: the same update with the hard-zone constraints
//!   (route kept and checked, command through the guard); `route_plan_{10,100}_zones`: one
//!   visibility-graph route.
//! - `ch4_tps_mission`: the whole Ch. 4 TPS mission.
//! - `polygon_20/*`: 1e5 point-in-polygon queries against a 20-vertex non-convex polygon (about
//!   half the points outside): `reference_plain_crossing` (a bare crossing-number loop, no
//!   boundary test), `before_parry_alloc_boundary` (what `sortie-checker`'s `inside` did before:
//!   a `Vec` per query, parry's `point_in_poly2d`, boundary distance for every outside point),
//!   `polygon_contains` (allocation-free, unprepared), `prepared_contains` (`PreparedPolygon`,
//!   the y-slab kernel) and `before_prepared_flat_edges` (`PreparedPolygon::flat`, the prepared
//!   kernel before the slabs: every edge's term and box per query).
//! - `gradient_update_17_threats` vs `point_search_update_17_threats`: one Ch. 7 / Ch. 6 update
//!   (explanation included) on the 17-Gaussian Ch. 7 map, UAV at the edge of r1 tracking the
//!   case-1 target ([Z] §7.3: the gradient search is ≈ 10× cheaper).
//! - `swarm_collision/{grid,brute_force_reference}_{1,10,100,1000}_uavs`: a whole 10-minute
//!   flight of U Ch. 8 vehicles with §8.1.4 collision avoidance on a lattice 1.5 km apart
//!   (`tests/common/swarm.rs`: neighbours cross and meet head on; constant density, so a
//!   vehicle's reach holds the same number of others at every U). `grid` is the loop as it
//!   flies (the shared `CollisionField`), `brute_force_reference` the same flight with every
//!   other vehicle's term pushed into each vehicle's map (`FlyOptions::collision_brute_force`,
//!   the loop before issue 16; identical bytes). After the group it prints, from the per-call
//!   times recorded in this run, the medians, the least-squares slope of log time against log U
//!   (the growth exponent) of both paths and their ratio at 1000 (issue 16: ≤ 1.1 and ≤ 2 s).
use criterion::{Criterion, criterion_group, criterion_main};
use sortie_engine::guidance::guard::Guard;
use sortie_engine::guidance::route;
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
#[path = "../tests/oracles/jump_walk.rs"]
mod jump_walk;
#[path = "../tests/common/swarm.rs"]
mod swarm;

/// `n` zones: one 400 m square 1.5 km ahead of the vehicle at `p` (heading west), the rest
/// alternating squares and circles on a 5 km grid off its track.
fn bench_zones(n: usize, p: [f64; 2]) -> Vec<Zone> {
    if n == 0 {
        return vec![];
    }
    let square = |c: [f64; 2], name: String| Zone {
        name,
        shape: Shape::Polygon {
            vertices_m: vec![
                [c[0] - 200.0, c[1] - 200.0],
                [c[0] + 200.0, c[1] - 200.0],
                [c[0] + 200.0, c[1] + 200.0],
                [c[0] - 200.0, c[1] + 200.0],
            ],
        },
        active: None,
        margin_m: 250.0,
    };
    let mut out = vec![square([p[0] - 1_500.0, p[1] + 100.0], "ahead".into())];
    let mut k = 0;
    while out.len() < n {
        let (i, j) = ((k % 10) as f64, (k / 10) as f64);
        let c = [p[0] - 25_000.0 + 5_000.0 * i, p[1] - 22_500.0 + 5_000.0 * j];
        out.push(if k % 2 == 0 {
            square(c, format!("z{k}"))
        } else {
            Zone {
                name: format!("z{k}"),
                shape: Shape::Circle {
                    center_m: c,
                    radius_m: 200.0,
                },
                active: None,
                margin_m: 250.0,
            }
        });
        k += 1;
    }
    out
}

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
    // The separable inner kernel alone: 17 terms × 1000 rows × 1000 cells.
    let ex: Vec<f64> = (0..1000)
        .map(|i| (-(i as f64 - 500.0).powi(2) / 2e4).exp())
        .collect();
    let ey: Vec<f64> = (0..17).map(|k| 1e-9 * (k + 1) as f64).collect();
    let mut row = vec![0.0; 1000];
    g.bench_function("separable_row_1_thread", |b| {
        b.iter(|| {
            for _ in 0..1000 {
                for &e in &ey {
                    sortie_engine::simd::add_scaled_row(&mut row, &ex, black_box(e));
                }
            }
            black_box(row[0])
        })
    });
    g.bench_function("reference_plain_row_1_thread", |b| {
        b.iter(|| {
            for _ in 0..1000 {
                for &e in &ey {
                    let e = black_box(e);
                    for (c, x) in row.iter_mut().zip(&ex) {
                        *c += e * x;
                    }
                }
            }
            black_box(row[0])
        })
    });
    g.finish();

    let mut rot = map17();
    for (k, t) in rot.threats.iter_mut().enumerate() {
        if let ThreatKind::Gaussian { rotation_rad, .. } = &mut t.kind {
            *rotation_rad = 0.3 + 0.2 * k as f64;
        }
    }
    let rptem = Ptem::new(&rot);
    let mut g = c.benchmark_group("ptem_grid_rotated_1000x1000x17");
    g.sample_size(10);
    g.throughput(criterion::Throughput::Elements(17_000_000));
    g.bench_function("1_thread", |b| {
        b.iter(|| one.install(|| black_box(rptem.grid(&area, 1000, 1000, 1900.0))))
    });
    let snap = rptem.snapshot(1900.0);
    g.bench_function("reference_scalar_libm_1_thread", |b| {
        b.iter(|| black_box(scalar_grid(&snap, &area, 1000, 1000)))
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
    // The zone constraints in a TPS update (issue: < 2x the plain update with 10 zones). The
    // same searching update as `tps_update_17_threats`, its vehicle's route planned once (the
    // steady state: route kept, next point checked and shortcut) and its command through the
    // guard; zones are 400 m squares and circles on a 2 km grid, one 1.5 km ahead of the vehicle
    // (so the guard and the route work every update), the rest spread over the area.
    for n_zones in [0usize, 10, 100] {
        let zones = bench_zones(n_zones, state.p);
        let area = Area {
            x_min_m: -60_000.0,
            x_max_m: 80_000.0,
            y_min_m: -60_000.0,
            y_max_m: 60_000.0,
        };
        let mut plan = common::ch4_plan("tps");
        plan.map.zones = zones.clone();
        let guard = Guard::new(&plan, &plan.vehicles[0]);
        let mut s0 = WaypointStrategy::new(Mode::Tps, &w).unwrap();
        s0.observe(0.0, [35_000.0, -14_000.0]);
        s0.route_around(&zones, area);
        let ctx = Context {
            t: 1450.0,
            ts: 3.0,
            state,
            initial_speed: 50.0,
            limits: &limits,
            ptem: &ptem,
            target: None,
        };
        let _ = s0.update(&ctx); // plans the route
        c.bench_function(&format!("tps_update_17_threats_{n_zones}_zones"), |b| {
            b.iter(|| {
                let mut s = s0.clone();
                let up = s.update(&ctx);
                black_box(guard.filter(1450.0, 3.0, &state, up.command))
            })
        });
        c.bench_function(&format!("route_plan_{n_zones}_zones"), |b| {
            let zs: Vec<&Zone> = zones.iter().collect();
            b.iter(|| {
                black_box(route::plan_route(
                    &zs,
                    &area,
                    state.p,
                    [-20_000.0, -14_000.0],
                ))
            })
        });
    }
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
/// - `predict/astar_walked_reference`: the reference kernel of `astar_200x200x250` in the same
///   run: the same search with every jump ray walked voxel by voxel and per-voxel arrays (the
///   search before issue 16, `tests/oracles/jump_walk.rs`; identical result).
/// - `predict/quantiles_4800` vs `predict/quantiles_4800_bisection_reference`: the 4800
///   conditional quantiles of one instant's 1600 draws (x, y in a 50 m cell at σ = 13.85 m,
///   z in the altitude band), closed form vs the 60-step bisection used before issue 16.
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
    g.bench_function("astar_walked_reference", |b| {
        b.iter(|| {
            let tg = TerrainGrid::new(GridSpec::of(p).unwrap(), plan.terrain.as_ref(), p);
            black_box(
                jump_walk::search(&tg, [20, 180, 0], [180, 40, 0], p.heuristic_weights, true)
                    .unwrap()
                    .cost_m,
            )
        })
    });
    use predict::monte_carlo::{conditional_quantile, conditional_quantile_bisection};
    // Levels and cells of 1600 draws: a fixed low-discrepancy sequence over [0, 1), cells of
    // the 7 × 7 window around the mean, the altitude band (−3 m, +10 m) at σ_z = 3.25 m.
    let cases: Vec<(f64, f64, f64, f64, f64)> = (0..4800)
        .map(|k| {
            let u = (k as f64 * 0.618_033_988_749_895).fract();
            match k % 3 {
                2 => (-3.0, 10.0, 0.0, 3.25, u),
                _ => {
                    let cell = ((k / 3) % 7) as f64 - 3.0;
                    (cell * 50.0 - 25.0, cell * 50.0 + 25.0, 7.0, 13.85, u)
                }
            }
        })
        .collect();
    g.bench_function("quantiles_4800", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(lo, hi, mu, s, u) in &cases {
                acc += conditional_quantile(lo, hi, mu, s, u);
            }
            black_box(acc)
        })
    });
    g.bench_function("quantiles_4800_bisection_reference", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(lo, hi, mu, s, u) in &cases {
                acc += conditional_quantile_bisection(lo, hi, mu, s, u);
            }
            black_box(acc)
        })
    });
    g.finish();
}

/// The rotated grid cell by cell as `Snapshot::grid` computed it before the vector kernel:
/// `GaussAt::value` (two divisions, `libm::exp`) per term and cell, one thread.
fn scalar_grid(
    snap: &sortie_engine::world::ptem::Snapshot,
    area: &Area,
    nx: usize,
    ny: usize,
) -> Vec<f64> {
    use sortie_engine::world::ptem::TermAt;
    let (dx, dy) = (
        (area.x_max_m - area.x_min_m) / nx as f64,
        (area.y_max_m - area.y_min_m) / ny as f64,
    );
    let mut out = vec![0.0; nx * ny];
    for (j, row) in out.chunks_mut(nx).enumerate() {
        let y = area.y_min_m + (j as f64 + 0.5) * dy;
        for t in &snap.terms {
            if let TermAt::Gaussian(g) = t {
                for (i, cell) in row.iter_mut().enumerate() {
                    let x = area.x_min_m + (i as f64 + 0.5) * dx;
                    *cell += g.value([x, y]);
                }
            }
        }
    }
    out
}

/// A 20-vertex star (alternating radii 1 km and 2.5 km) and 1e5 points spread over its box.
fn polygon20() -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let poly: Vec<[f64; 2]> = (0..20)
        .map(|i| {
            let a = std::f64::consts::TAU * f64::from(i) / 20.0;
            let r = if i % 2 == 0 { 2_500.0 } else { 1_000.0 };
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let mut s = 0x2545_f491_4f6c_dd1d_u64;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let pts = (0..100_000)
        .map(|_| [-2_000.0 + 4_000.0 * u(), -2_000.0 + 4_000.0 * u()])
        .collect();
    (poly, pts)
}

fn plain_crossing(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut c = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            c = !c;
        }
        j = i;
    }
    c
}

fn before_inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    use parry2d_f64::math::Vector2;
    let pv: Vec<Vector2> = poly.iter().map(|q| Vector2::new(q[0], q[1])).collect();
    let seg = |a: [f64; 2], b: [f64; 2]| {
        let r0 = [a[0] - p[0], a[1] - p[1]];
        let d = [b[0] - a[0], b[1] - a[1]];
        let dd = d[0] * d[0] + d[1] * d[1];
        let s = (-(r0[0] * d[0] + r0[1] * d[1]) / dd).clamp(0.0, 1.0);
        (r0[0] + s * d[0]).hypot(r0[1] + s * d[1])
    };
    parry2d_f64::utils::point_in_poly2d(Vector2::new(p[0], p[1]), &pv)
        || (0..poly.len())
            .map(|i| seg(poly[i], poly[(i + 1) % poly.len()]))
            .fold(f64::INFINITY, f64::min)
            == 0.0
}

fn count(pts: &[[f64; 2]], f: impl Fn([f64; 2]) -> bool) -> usize {
    pts.iter().filter(|&&p| f(black_box(p))).count()
}

fn bench_polygon(c: &mut Criterion) {
    use sortie_engine::world::zones::{PreparedPolygon, polygon_contains};
    let (poly, pts) = polygon20();
    let prep = PreparedPolygon::new(&poly);
    let mut g = c.benchmark_group("polygon_20");
    g.throughput(criterion::Throughput::Elements(pts.len() as u64));
    g.bench_function("reference_plain_crossing", |b| {
        b.iter(|| black_box(count(&pts, |p| plain_crossing(&poly, p))))
    });
    g.bench_function("before_parry_alloc_boundary", |b| {
        b.iter(|| black_box(count(&pts, |p| before_inside(&poly, p))))
    });
    g.bench_function("polygon_contains", |b| {
        b.iter(|| black_box(count(&pts, |p| polygon_contains(&poly, p))))
    });
    g.bench_function("prepared_contains", |b| {
        b.iter(|| black_box(count(&pts, |p| prep.contains(p))))
    });
    let flat = PreparedPolygon::flat(&poly);
    assert!(prep.is_slabbed() && !flat.is_slabbed());
    g.bench_function("before_prepared_flat_edges", |b| {
        b.iter(|| black_box(count(&pts, |p| flat.contains(p))))
    });
    g.finish();
}

/// Issue 16's scaling benchmark: see the crate docs of this file (`swarm_collision/*`).
fn bench_swarm(c: &mut Criterion) {
    use std::time::{Duration, Instant};
    const SIZES: [usize; 4] = [1, 10, 100, 1000];
    let mut g = c.benchmark_group("swarm_collision");
    g.sample_size(10);
    g.sampling_mode(criterion::SamplingMode::Flat);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(5));
    // Per-call seconds, per path and size, of every call in this run (warm-up included).
    let mut times: Vec<Vec<Vec<f64>>> = vec![vec![Vec::new(); SIZES.len()]; 2];
    for (k, &n) in SIZES.iter().enumerate() {
        let plan = swarm::swarm_plan(n, 1_500.0, 600.0);
        for (path, brute) in [(0usize, false), (1, true)] {
            let options = sortie_engine::FlyOptions {
                collision_brute_force: brute,
                ..Default::default()
            };
            let name = if brute {
                "brute_force_reference"
            } else {
                "grid"
            };
            let rec = &mut times[path][k];
            g.bench_function(format!("{name}_{n}_uavs"), |b| {
                b.iter_custom(|iters| {
                    let start = Instant::now();
                    for _ in 0..iters {
                        black_box(sortie_engine::fly_with(&plan, &options).unwrap());
                    }
                    let el = start.elapsed();
                    rec.push(el.as_secs_f64() / iters as f64);
                    el
                })
            });
        }
    }
    g.finish();
    if times.iter().flatten().any(Vec::is_empty) {
        println!("swarm_collision: not every size measured (a filter): no growth exponent");
        return;
    }
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        }
    };
    let slope = |t: &[f64]| {
        let xs: Vec<f64> = SIZES.iter().map(|&n| (n as f64).ln()).collect();
        let ys: Vec<f64> = t.iter().map(|t| t.ln()).collect();
        let (mx, my) = (
            xs.iter().sum::<f64>() / xs.len() as f64,
            ys.iter().sum::<f64>() / ys.len() as f64,
        );
        let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
        sxy / sxx
    };
    let med: Vec<Vec<f64>> = times
        .iter()
        .map(|p| p.iter().map(|v| median(v)).collect())
        .collect();
    for (path, name) in [(0, "grid"), (1, "brute_force_reference")] {
        let row: Vec<String> = SIZES
            .iter()
            .zip(&med[path])
            .map(|(n, t)| format!("{n}: {t:.4} s"))
            .collect();
        println!(
            "swarm_collision/{name}: medians {}; growth exponent (slope of ln t on ln U, 1..1000) {:.3}",
            row.join(", "),
            slope(&med[path])
        );
    }
    println!(
        "swarm_collision: at 1000 UAVs grid {:.3} s, brute force {:.3} s: ratio {:.3} (speed-up {:.1}x); slope 100 -> 1000: grid {:.3}, brute force {:.3}",
        med[0][3],
        med[1][3],
        med[0][3] / med[1][3],
        med[1][3] / med[0][3],
        (med[0][3] / med[0][2]).ln() / 10f64.ln(),
        (med[1][3] / med[1][2]).ln() / 10f64.ln(),
    );
}

criterion_group!(benches, bench, bench_predict, bench_polygon, bench_swarm);
criterion_main!(benches);
