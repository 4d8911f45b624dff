//! Mutations the checker must catch, each a small hand-built Plan and Flight.
mod common;

use common::*;
use sortie_checker::*;
use sortie_engine::plan::*;

fn fr(p: &Plan) -> f64 {
    p.map.fr_per_m2
}

#[test]
fn a_uav_routed_through_a_restricted_gaussian_is_an_incursion_at_the_right_time() {
    // σ = 1 km peak density 1/(2π) /km² ≫ fr; the UAV flies straight through the mean at 20 m/s
    // from (−10 km, 0) starting at t = 0, so it is at the mean at t = 500 s.
    let mut p = plan(
        vec![vehicle("hawk", [-10_000.0, 0.0], 40.0, vec![])],
        vec![gaussian("sam", [0.0, 0.0], 1000.0)],
    );
    p.checks.push(Check {
        kind: CheckKind::NoIncursion {
            vehicles: Selection::All,
        },
        loc: loc(12),
    });
    p.rules.push(rule(
        "clear",
        Formula::Always {
            window: None,
            body: Box::new(Formula::Compare {
                lhs: Signal::Ptem("hawk".into()),
                op: CmpOp::Lt,
                rhs: Signal::Const(fr(&p)),
                unit: Unit::PerSquareMetre,
            }),
        },
        10,
    ));
    let f = flight(vec![straight(
        "hawk",
        [-10_000.0, 0.0],
        [10_000.0, 0.0],
        1000.0,
        3.0,
    )]);
    let report = check_flight(&p, &f, &CheckOptions::default());
    assert!(!report.all_hold());
    // f(r) = fr at r = σ √(−2 ln(2π σ² fr)); σ = 1 km, fr = 0.025/km² → r ≈ 2.2 km → t ≈ 390 s.
    let r = 1000.0 * (-2.0 * (2.0 * std::f64::consts::PI * 0.025_f64).ln()).sqrt();
    let t_enter = (10_000.0 - r) / 20.0;
    for v in &report.verdicts {
        assert_eq!(v.outcome, Outcome::Fail, "{v:?}");
        let margin = v.margin.unwrap();
        let peak = 1.0 / (2.0 * std::f64::consts::PI); // per km²
        assert!((margin - (0.025 - peak)).abs() < 1e-6, "{margin}");
        assert_eq!(v.unit, "/km^2");
        let first = v.first_violation_s.unwrap();
        assert!((first - t_enter).abs() < 0.01, "{first} vs {t_enter}");
        // The peak is flat: its time is only as certain as the certified value allows — for the
        // rule (tolerance 1e-4 fr, relative 1.6e-5 of the peak) within √(2·1.6e-5)·σ ≈ 6 m ≈ 0.3 s.
        assert!((v.worst_s.unwrap() - 500.0).abs() < 0.5, "{v:?}");
        assert_eq!(v.witness.as_ref().unwrap().threat.as_deref(), Some("sam"));
    }
    assert_eq!(report.verdicts[0].loc.unwrap().line, 10);
    assert_eq!(report.verdicts[1].code, "P0001");
}

#[test]
fn paths_that_cross_between_samples_violate_separation_at_the_cpa_time() {
    // hawk along +x, kite along +y, both through the origin at t = 412.5 s; sampled every 25 s
    // from t = 0, so at the samples (400 s, 425 s) they are ≥ 250·√2 m > 300 m apart.
    let v = 20.0;
    let hawk = straight(
        "hawk",
        [-412.5 * v, 0.0],
        [(1000.0 - 412.5) * v, 0.0],
        1000.0,
        25.0,
    );
    let kite = straight(
        "kite",
        [0.0, -412.5 * v],
        [0.0, (1000.0 - 412.5) * v],
        1000.0,
        25.0,
    );
    let min_at_samples = hawk
        .samples
        .iter()
        .zip(&kite.samples)
        .map(|(a, b)| (a.x_m - b.x_m).hypot(a.y_m - b.y_m))
        .fold(f64::INFINITY, f64::min);
    assert!(min_at_samples > 300.0, "{min_at_samples}");
    let mut p = plan(
        vec![
            vehicle("hawk", [0.0, 0.0], 40.0, vec![]),
            vehicle("kite", [0.0, 0.0], 40.0, vec![]),
        ],
        vec![],
    );
    p.checks.push(Check {
        kind: CheckKind::Separation {
            vehicles: Selection::All,
            min_m: Some(300.0),
            well_clear: None,
        },
        loc: loc(20),
    });
    p.rules.push(rule(
        "apart",
        Formula::Always {
            window: None,
            body: Box::new(Formula::Compare {
                lhs: Signal::Dist("hawk".into(), Place::Entity("kite".into())),
                op: CmpOp::Ge,
                rhs: Signal::Const(300.0),
                unit: Unit::Metre,
            }),
        },
        21,
    ));
    let report = check_flight(&p, &flight(vec![hawk, kite]), &CheckOptions::default());
    let sep = report
        .verdicts
        .iter()
        .find(|v| v.kind == "separation")
        .unwrap();
    assert_eq!(sep.outcome, Outcome::Fail);
    assert!((sep.worst_s.unwrap() - 412.5).abs() < 1e-9, "{sep:?}");
    assert!((sep.margin.unwrap() + 300.0).abs() < 1e-9);
    // Distance |r| = v √2 |t − 412.5| reaches 300 m at 412.5 − 300/(20 √2).
    let entry = 412.5 - 300.0 / (v * std::f64::consts::SQRT_2);
    assert!((sep.first_violation_s.unwrap() - entry).abs() < 1e-6);
    assert_eq!(sep.witness.as_ref().unwrap().vehicles, ["hawk", "kite"]);
    let rule_v = &report.verdicts[0];
    assert_eq!(rule_v.outcome, Outcome::Fail);
    assert!((rule_v.worst_s.unwrap() - 412.5).abs() < 1e-9);
    assert!((rule_v.margin.unwrap() + 300.0).abs() < 1e-6);
}

#[test]
fn a_narrow_ptem_spike_between_samples_is_caught_by_the_certified_check() {
    // σ = 5 m spike on the path halfway between two samples 60 m apart (3 s at 20 m/s): at the
    // samples it is 6 σ away (1e-10 /m² < fr), at its peak 6.4e-3 /m² ≫ fr.
    let spike = gaussian("spike", [1530.0, 0.0], 5.0);
    let mut p = plan(vec![vehicle("hawk", [0.0, 0.0], 40.0, vec![])], vec![spike]);
    p.checks.push(Check {
        kind: CheckKind::NoIncursion {
            vehicles: Selection::All,
        },
        loc: loc(5),
    });
    p.rules.push(rule(
        "clear",
        Formula::Always {
            window: None,
            body: Box::new(Formula::Compare {
                lhs: Signal::Ptem("hawk".into()),
                op: CmpOp::Lt,
                rhs: Signal::Const(fr(&p)),
                unit: Unit::PerSquareMetre,
            }),
        },
        4,
    ));
    let tr = straight("hawk", [0.0, 0.0], [3000.0, 0.0], 150.0, 3.0);
    // Plain sampling sees nothing: every sample is ≥ 30 m = 6 σ away, below fr.
    let tb = sortie_checker::threat_bound::ThreatBounds::new(&p.map);
    let sampled_max = tr
        .samples
        .iter()
        .map(|s| tb.value([s.x_m, s.y_m], s.t_s))
        .fold(0.0, f64::max);
    assert!(
        sampled_max < fr(&p),
        "sampling alone would already catch it: {sampled_max}"
    );
    let report = check_flight(&p, &flight(vec![tr]), &CheckOptions::default());
    for v in &report.verdicts {
        assert_eq!(v.outcome, Outcome::Fail, "{v:?}");
        assert!((v.worst_s.unwrap() - 76.5).abs() < 0.01, "{v:?}");
        let t = v.first_violation_s.unwrap();
        assert!(t > 75.0 && t < 76.5, "{t}");
    }
}

#[test]
fn a_waypoint_window_too_early_for_vmax_names_the_window() {
    let wp = |x: f64, window: Option<Window>, line| Waypoint {
        at_m: [x, 0.0],
        proximity_m: 100.0,
        window,
        loc: Some(loc(line)),
    };
    // Least distance between proximity discs: 9 900 m + 19 800 m at 50 m/s = 594 s; window closes at 300 s.
    let waypoints = vec![
        wp(10_000.0, None, 30),
        wp(
            30_000.0,
            Some(Window {
                start_s: 0.0,
                end_s: 300.0,
            }),
            31,
        ),
        wp(
            35_000.0,
            Some(Window {
                start_s: 0.0,
                end_s: 2000.0,
            }),
            32,
        ),
    ];
    let mut p = plan(vec![vehicle("hawk", [0.0, 0.0], 50.0, waypoints)], vec![]);
    p.checks.push(Check {
        kind: CheckKind::Reachability,
        loc: loc(40),
    });
    let vs = check_reachability_before_flight(&p);
    assert_eq!(vs.len(), 1);
    let v = &vs[0];
    assert_eq!((v.outcome, v.code.as_str()), (Outcome::Fail, "P0004"));
    assert!(v.message.contains("waypoint 2"), "{}", v.message);
    assert!(v.message.contains("594"), "{}", v.message);
    assert_eq!(
        v.related
            .iter()
            .filter_map(|r| r.loc)
            .map(|l| l.line)
            .collect::<Vec<_>>(),
        [31]
    );
    assert!((v.margin.unwrap() - (300.0 - 594.0)).abs() < 1e-9, "{v:?}");
    // Widening the window makes it feasible.
    let Guidance::Tps(w) = &mut p.vehicles[0].guidance else {
        unreachable!()
    };
    w.waypoints[1].window = Some(Window {
        start_s: 0.0,
        end_s: 700.0,
    });
    let vs = check_reachability_before_flight(&p);
    assert_eq!(vs[0].outcome, Outcome::Pass, "{:?}", vs[0]);
    assert!((vs[0].margin.unwrap() - 106.0).abs() < 1e-9);
}

#[test]
fn a_window_start_after_a_later_window_end_is_a_conflict_of_two_windows() {
    let wp = |x: f64, a: f64, b: f64, line| Waypoint {
        at_m: [x, 0.0],
        proximity_m: 0.0,
        window: Some(Window {
            start_s: a,
            end_s: b,
        }),
        loc: Some(loc(line)),
    };
    let p = {
        let mut p = plan(
            vec![vehicle(
                "hawk",
                [0.0, 0.0],
                50.0,
                vec![wp(1000.0, 500.0, 600.0, 7), wp(2000.0, 0.0, 510.0, 8)],
            )],
            vec![],
        );
        p.checks.push(Check {
            kind: CheckKind::Reachability,
            loc: loc(9),
        });
        p
    };
    let v = &check_reachability_before_flight(&p)[0];
    assert_eq!(v.outcome, Outcome::Fail);
    // clarabel's Farkas certificate names the same two windows as Bellman–Ford.
    let Guidance::Tps(w) = &p.vehicles[0].guidance else {
        unreachable!()
    };
    let goals = sortie_checker::properties::reachability::goals_of(&p, &p.vehicles[0]);
    assert_eq!(goals.len(), w.waypoints.len());
    let f = sortie_checker::properties::reachability::feasibility([0.0, 0.0], &goals, 50.0);
    assert!(!f.feasible && f.lp_agrees);
    assert_eq!(f.farkas_goals, f.binding, "{f:?}");
    let lines: Vec<u32> = v
        .related
        .iter()
        .filter_map(|r| r.loc)
        .map(|l| l.line)
        .collect();
    assert_eq!(lines, [7, 8], "{v:?}");
}

#[test]
fn a_golden_perturbed_by_two_metres_fails_naming_vehicle_and_time() {
    let dir = std::env::temp_dir().join(format!("sortie-checker-golden-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut p = plan(
        vec![
            vehicle("hawk", [0.0, 0.0], 40.0, vec![]),
            vehicle("kite", [0.0, 5000.0], 40.0, vec![]),
        ],
        vec![],
    );
    p.checks.push(Check {
        kind: CheckKind::Golden {
            path: "golden/hand.json".into(),
            tolerance_m: 1.0,
        },
        loc: loc(50),
    });
    let f = flight(vec![
        straight("hawk", [0.0, 0.0], [20_000.0, 0.0], 1000.0, 1.0),
        straight("kite", [0.0, 5000.0], [20_000.0, 5000.0], 1000.0, 1.0),
    ]);
    let opts = CheckOptions {
        golden_dir: dir.clone(),
        bless: false,
        default_golden_tolerance_m: 1.0,
        ..CheckOptions::default()
    };
    // Not blessed yet: an error, never a silent pass, and nothing written.
    let r = check_flight(&p, &f, &opts);
    assert_eq!(r.verdicts[0].outcome, Outcome::Error);
    assert!(!dir.join("golden/hand.json").exists());
    // Bless, then the same run matches exactly.
    let r = check_flight(
        &p,
        &f,
        &CheckOptions {
            bless: true,
            ..opts.clone()
        },
    );
    assert!(r.all_hold(), "{r:?}");
    let golden = read_golden(&dir.join("golden/hand.json")).unwrap();
    assert!(golden.entities[0].t_s.len() <= 1000 / 20 + 2, "decimated");
    let r = check_flight(&p, &f, &opts);
    assert!(r.all_hold());
    assert_eq!(r.verdicts[0].margin, Some(1.0));
    // Perturb kite by 2 m at one sample.
    let mut g2 = golden.clone();
    let k = g2.entities[1].t_s.iter().position(|t| *t == 600.0).unwrap();
    g2.entities[1].y_m[k] += 2.0;
    write_golden_atomically(&dir.join("golden/hand.json"), &g2).unwrap();
    let r = check_flight(&p, &f, &opts);
    let v = &r.verdicts[0];
    assert_eq!((v.outcome, v.code.as_str()), (Outcome::Fail, "P0007"));
    assert_eq!(v.witness.as_ref().unwrap().vehicles, ["kite"]);
    assert_eq!(v.worst_s, Some(600.0));
    assert!((v.margin.unwrap() + 1.0).abs() < 1e-9);
    assert!(
        v.message.contains("kite") && v.message.contains("600"),
        "{}",
        v.message
    );
    // No temp files left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.join("golden"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_path_through_a_hard_zone_between_samples_is_an_incursion() {
    let mut p = plan(vec![vehicle("hawk", [0.0, 0.0], 40.0, vec![])], vec![]);
    p.map.zones.push(Zone {
        name: "tower".into(),
        shape: Shape::Polygon {
            vertices_m: vec![[1010.0, -5.0], [1020.0, -5.0], [1020.0, 5.0], [1010.0, 5.0]],
        },
        active: None,
        margin_m: 0.0,
    });
    p.checks.push(Check {
        kind: CheckKind::NoIncursion {
            vehicles: Selection::All,
        },
        loc: loc(3),
    });
    let r = check_flight(
        &p,
        &flight(vec![straight(
            "hawk",
            [0.0, 0.0],
            [3000.0, 0.0],
            100.0,
            1.0,
        )]),
        &CheckOptions::default(),
    );
    let v = &r.verdicts[0];
    assert_eq!(v.outcome, Outcome::Fail, "{v:?}");
    assert!((v.first_violation_s.unwrap() - 1010.0 / 30.0).abs() < 1e-9);
    assert_eq!(v.witness.as_ref().unwrap().threat.as_deref(), Some("tower"));
}

#[test]
fn separation_is_deterministic_across_thread_counts_and_matches_brute_force() {
    // 300 vehicles on random-ish straight lines; brute force over all pairs as the reference.
    let n = 300;
    let steps = 20;
    let mut pos = vec![[0.0; 2]; n * steps];
    let times: Vec<f64> = (0..steps).map(|k| k as f64 * 5.0).collect();
    let mut s: u64 = 12345;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    for i in 0..n {
        let (x, y, vx, vy) = (
            rnd() * 5000.0,
            rnd() * 5000.0,
            rnd() * 60.0 - 30.0,
            rnd() * 60.0 - 30.0,
        );
        for k in 0..steps {
            pos[k * n + i] = [x + vx * times[k], y + vy * times[k]];
        }
    }
    let input = Positions {
        n,
        times: &times,
        positions: &pos,
    };
    let fast = pairwise_separation(input, 150.0);
    let mut best = f64::INFINITY;
    for k in 0..steps - 1 {
        for i in 0..n {
            for j in i + 1..n {
                let r0 = [
                    pos[k * n + i][0] - pos[k * n + j][0],
                    pos[k * n + i][1] - pos[k * n + j][1],
                ];
                let r1 = [
                    pos[(k + 1) * n + i][0] - pos[(k + 1) * n + j][0],
                    pos[(k + 1) * n + i][1] - pos[(k + 1) * n + j][1],
                ];
                best = best.min(sortie_checker::geometry::closest_approach(r0, r1).1);
            }
        }
    }
    assert_eq!(fast.worst.unwrap().value, best);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| pairwise_separation(input, 150.0));
    assert_eq!(one, fast);
}

#[test]
fn trajectory_files_round_trip_and_bad_rows_are_errors_with_the_row() {
    use std::path::Path;
    let mut tr = straight("hawk", [0.1, 1.0 / 3.0], [2000.7, -1e-300], 30.0, 3.0);
    let mut rows = tr.samples.to_vec();
    rows[2].state = Some("State 1, \"towards\"".into());
    rows[3].z_m = Some(120.5);
    tr.samples = rows.into();
    let text = sortie_checker::trajectory_file::csv_string(&tr);
    assert!(text.starts_with("t_s,x_m,y_m,z_m,heading_rad,speed_mps,heading_cmd_rad,speed_cmd_mps,ptem_per_km2,region,state,target_est_x_m,target_est_y_m\n"));
    let back =
        sortie_checker::trajectory_file::parse_csv(Path::new("hawk.csv"), &text, tr.kind).unwrap();
    assert_eq!(back, tr);
    let bad = text.replacen("\n6,", "\n2,", 1);
    let e = sortie_checker::trajectory_file::parse_csv(Path::new("out/hawk.csv"), &bad, tr.kind)
        .unwrap_err();
    assert_eq!(e.line, Some(4), "{e}");
    assert!(
        e.to_string()
            .starts_with("out/hawk.csv:4: times must increase"),
        "{e}"
    );
    let plain = "t,x,y\n0,0,0\n1,3,4\n2,NaN,4\n";
    let e = sortie_checker::trajectory_file::parse_plain_csv(Path::new("kite.csv"), plain, tr.kind)
        .unwrap_err();
    assert_eq!(e.line, Some(4));
    let plain = "t_s,x_m,y_m\n0,0,0\n1,3,4\n";
    let k = sortie_checker::trajectory_file::parse_plain_csv(Path::new("kite.csv"), plain, tr.kind)
        .unwrap();
    assert_eq!(
        (k.entity.as_str(), k.samples.at(0).speed_mps),
        ("kite", 5.0)
    );
    let e = sortie_checker::trajectory_file::parse_plain_csv(
        Path::new("kite.csv"),
        "time,x,y\n",
        tr.kind,
    )
    .unwrap_err();
    assert_eq!(e.line, Some(1));
    // A plan vehicle without a file is an error naming it.
    let p = plan(
        vec![
            vehicle("hawk", [0.0, 0.0], 40.0, vec![]),
            vehicle("kite", [0.0, 0.0], 40.0, vec![]),
        ],
        vec![],
    );
    let dir = std::env::temp_dir().join(format!("sortie-checker-traj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_csv(&dir.join("hawk.csv"), &tr).unwrap();
    let e = load_flight(&p, &[dir.join("hawk.csv")]).unwrap_err();
    assert!(e.message.contains("missing vehicle `kite`"), "{e}");
    write_json(&dir.join("kite.json"), &tr).unwrap();
    let f = load_flight(&p, &[dir.join("kite.json"), dir.join("hawk.csv")]).unwrap();
    assert_eq!(
        f.trajectories
            .iter()
            .map(|t| t.entity.as_str())
            .collect::<Vec<_>>(),
        ["hawk", "kite"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn normalisation_passes_for_gaussians_and_fails_for_a_degenerate_uniform() {
    let mut p = plan(vec![], vec![gaussian("g", [100.0, -50.0], 700.0)]);
    p.map.threats.push(Threat {
        name: "r".into(),
        kind: ThreatKind::Gaussian {
            mean: MeanLaw::Fixed { at_m: [0.0, 0.0] },
            sigma: SigmaLaw::Fixed {
                sigma_m: [300.0, 2000.0],
            },
            rotation_rad: 0.7,
        },
        active: None,
    });
    p.checks.push(Check {
        kind: CheckKind::Normalisation { tolerance: 1e-6 },
        loc: loc(2),
    });
    let r = check_flight(&p, &flight(vec![]), &CheckOptions::default());
    assert!(r.all_hold(), "{r:?}");
    p.map.threats.push(Threat {
        name: "flat".into(),
        kind: ThreatKind::Uniform {
            x_min_m: 5.0,
            x_max_m: 5.0,
            y_min_m: 0.0,
            y_max_m: 1.0,
        },
        active: None,
    });
    let r = check_flight(&p, &flight(vec![]), &CheckOptions::default());
    assert_eq!(
        r.verdicts[0].witness.as_ref().unwrap().threat.as_deref(),
        Some("flat")
    );
    assert!(!r.all_hold());
}

#[test]
fn well_clear_flags_a_head_on_encounter_before_separation_is_lost() {
    // Head-on at 2 × 40 m/s, 100 m lateral offset: closest 100 m at t = 500 s.
    let hawk = straight("hawk", [-20_000.0, 0.0], [20_000.0, 0.0], 1000.0, 5.0);
    let kite = straight("kite", [20_000.0, 100.0], [-20_000.0, 100.0], 1000.0, 5.0);
    let mut p = plan(
        vec![
            vehicle("hawk", [0.0, 0.0], 40.0, vec![]),
            vehicle("kite", [0.0, 0.0], 40.0, vec![]),
        ],
        vec![],
    );
    let wc = WellClear {
        dmod_m: 1000.0,
        tau_s: 35.0,
        hmd_m: 1000.0,
    };
    p.checks.push(Check {
        kind: CheckKind::Separation {
            vehicles: Selection::All,
            min_m: Some(50.0),
            well_clear: Some(wc),
        },
        loc: loc(3),
    });
    let r = check_flight(&p, &flight(vec![hawk, kite]), &CheckOptions::default());
    let sep = r.verdicts.iter().find(|v| v.code == "P0002").unwrap();
    let wcv = r.verdicts.iter().find(|v| v.code == "P0003").unwrap();
    assert_eq!(sep.outcome, Outcome::Pass, "{sep:?}");
    assert!((sep.margin.unwrap() - 50.0).abs() < 1e-9);
    assert_eq!(wcv.outcome, Outcome::Fail, "{wcv:?}");
    // Modified tau (dmod² − r²)/(r·v) reaches 35 s when r ≈ 80 m/s · 35 s / 2 + … ≈ 3.1 km out,
    // i.e. well before the dmod circle (1 km, at ≈ 487.5 s).
    let first = wcv.first_violation_s.unwrap();
    assert!(first < 487.5 && first > 440.0, "{first}");
}

#[test]
fn the_checker_judges_a_real_engine_flight() {
    let wp = Waypoint {
        at_m: [6000.0, 0.0],
        proximity_m: 200.0,
        window: Some(Window {
            start_s: 0.0,
            end_s: 400.0,
        }),
        loc: Some(loc(8)),
    };
    let mut p = plan(
        vec![vehicle("hawk", [0.0, 0.0], 40.0, vec![wp])],
        vec![gaussian("sam", [3000.0, 3000.0], 800.0)],
    );
    p.duration_s = 300.0;
    p.checks.push(Check {
        kind: CheckKind::NoIncursion {
            vehicles: Selection::All,
        },
        loc: loc(9),
    });
    p.checks.push(Check {
        kind: CheckKind::Reachability,
        loc: loc(10),
    });
    p.rules.push(rule(
        "arrive",
        Formula::Eventually {
            window: Some(Window {
                start_s: 0.0,
                end_s: 300.0,
            }),
            body: Box::new(cmp(
                Signal::Dist("hawk".into(), Place::Point([6000.0, 0.0])),
                CmpOp::Le,
                200.0,
                Unit::Metre,
            )),
        },
        11,
    ));
    let f = match sortie_engine::fly(&p) {
        Ok(f) => f,
        Err(e) => panic!("engine refused the hand-built plan: {e:?}"),
    };
    let r = check_flight(&p, &f, &CheckOptions::default());
    for v in &r.verdicts {
        assert_ne!(v.outcome, Outcome::Error, "{v:?}");
    }
    let text = render_text(&[CheckedFile {
        path: "hand.mission",
        spec_hash: "x".into(),
        report: &r,
    }]);
    assert!(text.contains("no_incursion(hawk)"), "{text}");
}

#[test]
fn always_ptem_above_a_floor_fails_in_the_gap_between_two_gaussians_between_samples() {
    // Five σ = 50 m Gaussians 300 m apart on the path; hawk is sampled at each peak (every 10 s
    // at 30 m/s), so every sample reads ≈ 6.4e-5 /m² > c = 1e-5 /m², but halfway between two
    // peaks (3 σ from each) the density is ≈ 1.4e-6 /m² < c.
    let threats = (0..5)
        .map(|k| gaussian(&format!("g{k}"), [300.0 * k as f64, 0.0], 50.0))
        .collect();
    let mut p = plan(vec![vehicle("hawk", [0.0, 0.0], 40.0, vec![])], threats);
    let c = 1e-5;
    let above = || {
        cmp(
            Signal::Ptem("hawk".into()),
            CmpOp::Gt,
            c,
            Unit::PerSquareMetre,
        )
    };
    let below = || {
        cmp(
            Signal::Ptem("hawk".into()),
            CmpOp::Lt,
            c,
            Unit::PerSquareMetre,
        )
    };
    p.rules.push(rule(
        "floor",
        Formula::Always {
            window: None,
            body: Box::new(above()),
        },
        3,
    ));
    // The same rule spelled with `not` (negative polarity: the lower bound is needed there too).
    p.rules.push(rule(
        "floor-not",
        Formula::Not(Box::new(Formula::Eventually {
            window: None,
            body: Box::new(below()),
        })),
        4,
    ));
    // And its dual, which holds in the gap: the minimum between samples makes it true.
    p.rules.push(rule(
        "dips",
        Formula::Eventually {
            window: Some(Window {
                start_s: 0.0,
                end_s: 10.0,
            }),
            body: Box::new(below()),
        },
        5,
    ));
    let tr = straight("hawk", [0.0, 0.0], [1200.0, 0.0], 40.0, 10.0);
    let tb = sortie_checker::threat_bound::ThreatBounds::new(&p.map);
    let sampled_min = tr
        .samples
        .iter()
        .map(|s| tb.value([s.x_m, s.y_m], s.t_s))
        .fold(f64::INFINITY, f64::min);
    assert!(
        sampled_min > c,
        "sampling alone would already catch it: {sampled_min}"
    );
    let gap = tb.value([150.0, 0.0], 5.0);
    assert!(gap < 0.2 * c, "{gap}");
    let report = check_flight(&p, &flight(vec![tr]), &CheckOptions::default());
    for v in &report.verdicts[..2] {
        assert_eq!(v.outcome, Outcome::Fail, "{v:?}");
        // The least density is mid-gap. The margin is conservative (the certified lower bound),
        // and close: a flat minimum between two terms converges slowly, so within the search
        // budget it is ≈ 4e-4 /km² below the exact 1.4e-6 − 1e-5 /m² (relative 4e-5 of c).
        let expected = (gap - c) * 1e6;
        let m = v.margin.unwrap();
        assert!(
            m <= expected + 1e-9 && m > expected - 1e-4 * c * 1e6,
            "{m} vs {expected}"
        );
        assert!((v.worst_s.unwrap() - 5.0).abs() < 0.05, "{v:?}");
        assert_eq!(v.unit, "/km^2");
    }
    let first = report.verdicts[0].first_violation_s.unwrap();
    assert!(first > 0.0 && first < 5.0, "{first}");
    let dips = &report.verdicts[2];
    assert_eq!(dips.outcome, Outcome::Pass, "{dips:?}");
    // `eventually … <` is decided at the minimum: the certified interval holds the exact value
    // there and is within the documented tolerance (1e-4 · fr).
    let exact = (c - gap) * 1e6;
    let [lo, hi] = dips.margin_bounds.unwrap();
    assert!(lo <= exact + 1e-12 && exact <= hi + 1e-12, "{dips:?}");
    assert!(
        (dips.margin.unwrap() - exact).abs() <= 1e-4 * 0.025,
        "{dips:?}"
    );
}

#[test]
fn an_unflown_spec_is_an_error_with_its_own_code() {
    let v = Verdict::not_flown("strategy `rendezvous` is not flyable yet");
    assert_eq!(
        (v.code.as_str(), v.kind.as_str(), v.outcome),
        (codes::NOT_FLOWN, "flight", Outcome::Error)
    );
    assert_eq!(v.code, "P0009");
    assert!(v.message.contains("not flyable"), "{}", v.message);
    let r = Report {
        mission: "m".into(),
        seed: 1,
        verdicts: vec![v],
    };
    assert!(!r.all_hold());
}
