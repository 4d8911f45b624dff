//! Checker benchmarks (`cargo bench -p sortie-checker`); figures go to `docs/benchmarks.md`.
//!
//! * `stl/*`: discrete-time robustness (at the samples, RTAMT-style) of a rule over 1e6 samples
//!   of a precomputed signal (the monitor alone, what RTAMT's figures measure), beside two plain
//!   reference kernels of the same run (`stl/reference_plain_*`).
//! * `dense/*`: the exact continuous-time monitor the checker uses ([`sortie_checker::dense`])
//!   on the same piecewise-linear signals: `always`, `eventually [0, 800 s]`, a 3-atom combined
//!   rule (crossings inserted), and a nested `always eventually [0, 800 s]` (the sliding window
//!   over the whole signal). Target: ≥ 5e7 samples/s for the first three. `dense/reference_min_over_slice_1e6`
//!   (a plain min over the column) is the reference kernel of the same run.
//! * `rule/*`: the whole rule path on a 1e6-sample trajectory (columns extracted, closest-approach
//!   critical times inserted, signal built, evaluated).
//! * `separation/*`: all pairs of 10,000 vehicles over 1,000 time steps (target < 10 s, 2 cores).
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sortie_checker::{Positions, pairwise_separation, stl};
use sortie_engine::plan::*;
use sortie_engine::trajectory::{EntityKind, Flight, Region, Sample, Trajectory};
use std::hint::black_box;

// The allocator the `sortie` binary uses (cli/src/main.rs), so the monitors' fresh columns cost
// here what they cost in the product: glibc's malloc hands 8 MB blocks back to the kernel on
// free and page-faults them in again on the next run (≈ 40 % of the 3-atom rule, perf).
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

const N: usize = 1_000_000;

fn signal() -> (Vec<f64>, Vec<f64>) {
    let times: Vec<f64> = (0..N).map(|k| k as f64 * 0.1).collect();
    let d = times
        .iter()
        .map(|t| 1000.0 + 900.0 * (t / 50.0).sin() + 50.0 * (t / 7.0).cos())
        .collect();
    (times, d)
}

fn compare(op: CmpOp, c: f64) -> Formula {
    Formula::Compare {
        lhs: Signal::X("d".into()),
        op,
        rhs: Signal::Const(c),
        unit: Unit::Metre,
    }
}

fn bench_stl(c: &mut Criterion) {
    let (times, d) = signal();
    let always = Formula::Always {
        window: None,
        body: Box::new(compare(CmpOp::Ge, 250.0)),
    };
    let eventually = Formula::Eventually {
        window: Some(Window {
            start_s: 0.0,
            end_s: 800.0,
        }),
        body: Box::new(compare(CmpOp::Le, 100.0)),
    };
    let mut g = c.benchmark_group("stl");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(20);
    // Reference kernels of the same run (issue 16: the monitor is quoted as a ratio to them):
    // the same outputs written plainly, values only — the robustness column, then a backward
    // running min (always) or a `VecDeque` sliding max over the 8001 samples of 800 s at the
    // uniform 0.1 s step (eventually [0, 800 s]).
    g.bench_function("reference_plain_always_1e6", |b| {
        b.iter(|| {
            let rho: Vec<f64> = black_box(&d).iter().map(|v| v - 250.0).collect();
            let mut out = vec![0.0; N];
            let mut m = f64::INFINITY;
            for i in (0..N).rev() {
                m = m.min(rho[i]);
                out[i] = m;
            }
            black_box(out[0])
        })
    });
    g.bench_function("reference_plain_eventually_800s_1e6", |b| {
        b.iter(|| {
            let rho: Vec<f64> = black_box(&d).iter().map(|v| 100.0 - v).collect();
            let w = 8001;
            let mut out = Vec::with_capacity(N);
            let mut q = std::collections::VecDeque::new();
            let mut next = 0;
            for i in 0..N {
                while next < N && next < i + w {
                    while q.back().is_some_and(|&k: &usize| rho[k] < rho[next]) {
                        q.pop_back();
                    }
                    q.push_back(next);
                    next += 1;
                }
                while q.front().is_some_and(|&k| k < i) {
                    q.pop_front();
                }
                out.push(rho[q[0]]);
            }
            black_box(out[0])
        })
    });
    for (name, f) in [
        ("always_d_ge_250m_1e6", &always),
        ("eventually_0_800s_d_le_100m_1e6", &eventually),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sig = |s: &Signal| -> Result<Vec<f64>, String> {
                    Ok(match s {
                        Signal::X(_) => d.clone(),
                        Signal::Const(v) => vec![*v; N],
                        _ => unreachable!(),
                    })
                };
                black_box(stl::evaluate(f, &times, &mut sig).unwrap().rho[0])
            })
        });
    }
    g.finish();
}

fn bench_dense(c: &mut Criterion) {
    use sortie_checker::dense::{self, Col, Pl};
    use std::sync::Arc;
    let (times, d) = signal();
    let e: Vec<f64> = times
        .iter()
        .map(|t| 1000.0 + 900.0 * (t / 37.0).cos())
        .collect();
    // The time column is shared by every atom, as the checker's atoms share a track's times.
    let times = Arc::new(times);
    let cmp = |s: &str, op: CmpOp, c: f64| Formula::Compare {
        lhs: Signal::X(s.into()),
        op,
        rhs: Signal::Const(c),
        unit: Unit::Metre,
    };
    let always = Formula::Always {
        window: None,
        body: Box::new(cmp("d", CmpOp::Ge, 250.0)),
    };
    let w800 = Some(Window {
        start_s: 0.0,
        end_s: 800.0,
    });
    let eventually = Formula::Eventually {
        window: w800,
        body: Box::new(cmp("d", CmpOp::Le, 100.0)),
    };
    let combined = Formula::Always {
        window: None,
        body: Box::new(Formula::Or(
            Box::new(cmp("d", CmpOp::Ge, 250.0)),
            Box::new(Formula::And(
                Box::new(cmp("d", CmpOp::Le, 2000.0)),
                Box::new(cmp("e", CmpOp::Ge, 300.0)),
            )),
        )),
    };
    let nested = Formula::Always {
        window: None,
        body: Box::new(Formula::Eventually {
            window: w800,
            body: Box::new(cmp("d", CmpOp::Le, 100.0)),
        }),
    };
    let mut g = c.benchmark_group("dense");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(20);
    // Reference kernel, measured in the same run (the machine is shared and noisy): the least
    // value of the 1e6-sample column, a plain loop over a slice. The monitors are quoted as a
    // ratio to it.
    g.bench_function("reference_min_over_slice_1e6", |b| {
        b.iter(|| black_box(black_box(&d).iter().fold(f64::INFINITY, |m, &v| m.min(v))))
    });
    // What the atom callback below costs alone: the atom's robustness as a `Pl` on the shared
    // time column (no copy) with a fresh value column (8 MB), as every monitor run builds it.
    g.bench_function("atom_column_1e6", |b| {
        b.iter(|| {
            let p = Pl::on(
                Col::from(black_box(&times).clone()),
                black_box(&d)
                    .iter()
                    .map(|v| v - 250.0)
                    .collect::<Vec<f64>>(),
            );
            black_box(p.v[N - 1])
        })
    });
    for (name, f) in [
        ("always_d_ge_250m_1e6", &always),
        ("eventually_0_800s_d_le_100m_1e6", &eventually),
        ("always_3_atoms_or_and_1e6", &combined),
        ("always_eventually_0_800s_1e6", &nested),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                // Atoms: the precomputed signal on the requested range, as robustness.
                let mut atom = |a: &Formula, _lower: bool, lo: f64, hi: f64| -> Result<Pl, ()> {
                    let Formula::Compare { lhs, op, rhs, .. } = a else {
                        return Err(());
                    };
                    let (Signal::X(s), Signal::Const(c)) = (lhs, rhs) else {
                        return Err(());
                    };
                    let col = if s == "d" { &d } else { &e };
                    let i0 = times.partition_point(|&t| t < lo);
                    let i1 = times.partition_point(|&t| t <= hi);
                    let sign = if matches!(op, CmpOp::Lt | CmpOp::Le) {
                        -1.0
                    } else {
                        1.0
                    };
                    Ok(Pl::on(
                        Col::range(&times, i0, i1),
                        col[i0..i1]
                            .iter()
                            .map(|v| sign * (v - c))
                            .collect::<Vec<f64>>(),
                    ))
                };
                let span = (times[0], times[N - 1]);
                let n = dense::evaluate(f, 0.0, 0.0, span, true, &mut atom).unwrap();
                black_box(n.pl.v[0])
            })
        });
    }
    g.finish();
}

fn bench_rule(c: &mut Criterion) {
    // One vehicle orbiting: dist to a point varies smoothly, CPA critical times get inserted.
    let samples: Vec<Sample> = (0..N)
        .map(|k| {
            let t = k as f64 * 0.1;
            Sample {
                t_s: t,
                x_m: 1000.0 * (t / 50.0).cos(),
                y_m: 1000.0 * (t / 50.0).sin(),
                z_m: None,
                heading_rad: 0.0,
                speed_mps: 20.0,
                heading_cmd_rad: None,
                speed_cmd_mps: None,
                ptem_per_km2: 0.0,
                region: Region::A1,
                state: None,
                target_est_x_m: None,
                target_est_y_m: None,
            }
        })
        .collect();
    let flight = Flight {
        mission: "bench".into(),
        seed: 0,
        trajectories: vec![Trajectory {
            entity: "hawk".into(),
            kind: EntityKind::Vehicle,
            samples: samples.into(),
            decisions: Default::default(),
        }],
        summaries: vec![],
        predictions: vec![],
        teams: vec![],
    };
    let plan: Plan = serde_json::from_value(serde_json::json!({
        "format_version": 1, "name": "bench", "seed": 0,
        "area": {"x_min_m": -1e5, "x_max_m": 1e5, "y_min_m": -1e5, "y_max_m": 1e5},
        "duration_s": 1e5, "step_s": 0.1, "dynamics_step_s": 0.1, "estimation_period_s": 1.0,
        "map": {"fmax_per_m2": null, "fr_per_m2": 2.5e-8, "threats": [], "zones": [], "collision": null},
        "terrain": null, "targets": [], "vehicles": [], "teams": [], "predictions": [], "rules": [], "checks": []
    }))
    .unwrap();
    let dist = Signal::Dist("hawk".into(), Place::Point([300.0, 0.0]));
    let rule = Rule {
        name: "far".into(),
        formula: Formula::Always {
            window: None,
            body: Box::new(Formula::Compare {
                lhs: dist,
                op: CmpOp::Ge,
                rhs: Signal::Const(250.0),
                unit: Unit::Metre,
            }),
        },
        loc: SourceLoc {
            line: 1,
            column: 1,
            start: 0,
            end: 1,
        },
        vacuous_ok: false,
    };
    let mut g = c.benchmark_group("rule");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(10);
    g.bench_function("always_dist_point_ge_250m_1e6_full_path", |b| {
        b.iter(|| black_box(sortie_checker::check_rule(&plan, &flight, &rule).margin))
    });
    g.finish();
}

fn bench_separation(c: &mut Criterion) {
    let (n, steps) = (10_000usize, 1_000usize);
    let times: Vec<f64> = (0..steps).map(|k| k as f64).collect();
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    // 10,000 vehicles in 100 km × 100 km, 20–40 m/s on straight lines.
    let mut pos = vec![[0.0; 2]; n * steps];
    for i in 0..n {
        let (x, y) = (rnd() * 100_000.0, rnd() * 100_000.0);
        let (sp, hd) = (20.0 + 20.0 * rnd(), rnd() * std::f64::consts::TAU);
        for k in 0..steps {
            pos[k * n + i] = [x + sp * hd.cos() * times[k], y + sp * hd.sin() * times[k]];
        }
    }
    let mut g = c.benchmark_group("separation");
    g.sample_size(10);
    g.bench_function("10k_vehicles_1000_steps_250m", |b| {
        b.iter(|| {
            black_box(
                pairwise_separation(
                    Positions {
                        n,
                        times: &times,
                        positions: &pos,
                    },
                    250.0,
                )
                .violating_steps,
            )
        })
    });
    g.finish();
}

fn bench_incursion(c: &mut Criterion) {
    // A 3000 s mission sampled every 0.1 s (30,001 samples) past 17 Gaussian threats, some
    // moving, some close to the path: the certified per-segment bound + branch and bound.
    let threats: Vec<serde_json::Value> = (0..17)
        .map(|k| {
            let x = -40_000.0 + 5000.0 * k as f64;
            let y = if k % 3 == 0 { 1500.0 } else { -4000.0 - 300.0 * k as f64 };
            serde_json::json!({"name": format!("t{k}"), "kind": {"type": "gaussian",
                "mean": {"type": "velocity", "at_m": [x, y], "velocity_mps": [0.0, if k % 2 == 0 { 2.0 } else { -1.0 }]},
                "sigma": {"type": "fixed", "sigma_m": [1900.0, 1800.0]}, "rotation_rad": 0.1 * k as f64}, "active": null})
        })
        .collect();
    let map: ThreatMap = serde_json::from_value(serde_json::json!({"fmax_per_m2": 1e-10, "fr_per_m2": 2.5e-8, "threats": threats, "zones": [], "collision": null})).unwrap();
    let samples: Vec<Sample> = (0..=30_000)
        .map(|k| {
            let t = k as f64 * 0.1;
            Sample {
                t_s: t,
                x_m: -40_000.0 + 26.0 * t,
                y_m: 3000.0 * (t / 400.0).sin(),
                z_m: None,
                heading_rad: 0.0,
                speed_mps: 26.0,
                heading_cmd_rad: None,
                speed_cmd_mps: None,
                ptem_per_km2: 0.0,
                region: Region::A1,
                state: None,
                target_est_x_m: None,
                target_est_y_m: None,
            }
        })
        .collect();
    let tr = Trajectory {
        entity: "hawk".into(),
        kind: EntityKind::Vehicle,
        samples: samples.into(),
        decisions: Default::default(),
    };
    let track = sortie_checker::track::Track::from_trajectory(&tr);
    let mut plan: Plan = serde_json::from_value(serde_json::json!({
        "format_version": 1, "name": "bench", "seed": 0,
        "area": {"x_min_m": -1e5, "x_max_m": 1e5, "y_min_m": -1e5, "y_max_m": 1e5},
        "duration_s": 3000.0, "step_s": 0.1, "dynamics_step_s": 0.1, "estimation_period_s": 1.0,
        "map": {"fmax_per_m2": null, "fr_per_m2": 2.5e-8, "threats": [], "zones": [], "collision": null},
        "terrain": null, "targets": [], "vehicles": [], "teams": [], "predictions": [], "rules": [], "checks": []
    }))
    .unwrap();
    plan.map = map;
    let loc = SourceLoc {
        line: 1,
        column: 1,
        start: 0,
        end: 1,
    };
    let mut g = c.benchmark_group("incursion");
    g.throughput(Throughput::Elements(30_001));
    g.sample_size(10);
    g.bench_function("30k_samples_17_threats_certified", |b| {
        b.iter(|| {
            black_box(
                sortie_checker::properties::incursion::check_vehicle(&plan, &track, loc).margin,
            )
        })
    });
    let flight = Flight {
        mission: "bench".into(),
        seed: 0,
        trajectories: vec![tr.clone()],
        summaries: vec![],
        predictions: vec![],
        teams: vec![],
    };
    let rule = Rule {
        name: "clear".into(),
        formula: Formula::Always {
            window: None,
            body: Box::new(Formula::Compare {
                lhs: Signal::Ptem("hawk".into()),
                op: CmpOp::Lt,
                rhs: Signal::Const(2.5e-8),
                unit: Unit::PerSquareMetre,
            }),
        },
        loc,
        vacuous_ok: false,
    };
    g.bench_function("rule_always_ptem_lt_fr_30k_samples_17_threats", |b| {
        b.iter(|| black_box(sortie_checker::check_rule(&plan, &flight, &rule).margin))
    });
    g.finish();
}

criterion_group!(
    benches,
    bench_stl,
    bench_dense,
    bench_rule,
    bench_separation,
    bench_incursion
);
criterion_main!(benches);
