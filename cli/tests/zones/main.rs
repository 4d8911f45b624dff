//! Generated missions (seeded) for every strategy and team kind with hard zones across the
//! way: a zone across the direct path, the same zone with a moving activity window, a zone just
//! beyond the start, two touching zones, and a narrow gap between two zones. For each flight:
//!
//! 1. **No incursion of any zone or its margin** while the zone is active: checked against an
//!    oracle written here (dense sampling of the recorded linear path every metre, with its own
//!    winding-number containment and point–segment distances), not the engine's geometry.
//! 2. **The goal is still met** where it is geometrically feasible: waypoint and goal strategies
//!    reach their point (the flight finishes); trackers end within twice their proximity radius
//!    of the target (whose path ends clear of every zone); stand-off vehicles end on their orbit
//!    within half its radius; observation teams observe a target at some sample.
//!
//! Infeasible cases are counted and explained in the assertion message; by construction every
//! generated case is feasible (the narrow gaps that close under the margins leave the way
//! around the pair open), so the expected count is zero. Feasible cases whose goal is missed
//! would be listed, each with its reason, in [`KNOWN_GOAL_MISSES`]: none is (the point-search
//! and stand-off strategies route around the zones to the target or an admissible orbit point,
//! `engine::guidance::route::Pursuit`); no case enters a zone or its margin.
//!
//! Run: `cargo test -p sortie-cli --test zones`.

use sortie_engine::plan::{Plan, Shape, Zone};
use sortie_engine::trajectory::Flight;

/// A small deterministic generator (SplitMix64), so the cases do not depend on a crate's stream.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Family {
    Across,
    MovingWindow,
    NearStart,
    Touching,
    NarrowGap,
}
const FAMILIES: [Family; 5] = [
    Family::Across,
    Family::MovingWindow,
    Family::NearStart,
    Family::Touching,
    Family::NarrowGap,
];

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> String {
    format!("[({x0} m, {y0} m), ({x1} m, {y0} m), ({x1} m, {y1} m), ({x0} m, {y1} m)]")
}

/// Zone lines across the way from `a` to `b` (both on y = 0, a west of b), per family. `cross_s`
/// is when the vehicle is expected near the middle (for the moving window).
fn zones(f: Family, rng: &mut Rng, a: f64, b: f64, cross_s: f64) -> Vec<String> {
    let mid = 0.5 * (a + b) + rng.range(-300.0, 300.0);
    let margin = rng.range(100.0, 250.0).round();
    let w = rng.range(300.0, 900.0).round();
    let h = rng.range(800.0, 2000.0).round();
    let off = rng.range(-0.4, 0.4) * h;
    match f {
        Family::Across => {
            if rng.next() < 0.5 {
                vec![format!(
                    "zone z1 polygon {} margin {margin} m",
                    rect(mid - w, off - h, mid + w, off + h)
                )]
            } else {
                vec![format!(
                    "zone z1 circle center ({mid} m, {off} m) radius {h} m margin {margin} m"
                )]
            }
        }
        Family::MovingWindow => {
            let t0 = (cross_s * rng.range(0.3, 0.8)).round();
            let t1 = t0 + (cross_s * rng.range(0.5, 1.5)).round();
            vec![format!(
                "zone z1 polygon {} margin {margin} m active {t0} s .. {t1} s",
                rect(mid - w, off - h, mid + w, off + h)
            )]
        }
        Family::NearStart => {
            // The margin's edge 150–400 m ahead of the start, the zone across the way.
            let x0 = a + margin + rng.range(150.0, 400.0);
            vec![format!(
                "zone z1 polygon {} margin {margin} m",
                rect(x0, off - h, x0 + 2.0 * w, off + h)
            )]
        }
        Family::Touching => vec![
            format!(
                "zone z1 polygon {} margin {margin} m",
                rect(mid - w, off - h, mid, off)
            ),
            format!(
                "zone z2 polygon {} margin {margin} m",
                rect(mid, off, mid + w, off + h)
            ),
        ],
        Family::NarrowGap => {
            let gap = rng.range(0.5, 3.0) * margin;
            vec![
                format!(
                    "zone z1 polygon {} margin {margin} m",
                    rect(mid - w, 0.5 * gap, mid + w, 0.5 * gap + h)
                ),
                format!(
                    "zone z2 circle center ({mid} m, {} m) radius {} m margin {margin} m",
                    -0.5 * gap - 0.5 * h,
                    0.5 * h
                ),
            ]
        }
    }
}

const VEHICLE: &str = "speed 72 km/h .. 180 km/h
    accel -2 m/s^2 .. 2 m/s^2
    turn rate 10 deg/s
    response heading 0.5 s, speed 0.01 s";

/// What a case must achieve.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Goal {
    /// Every vehicle finishes (waypoints, goals, rendezvous).
    Finish,
    /// Every vehicle ends within this distance of the target.
    Near(f64),
    /// Every vehicle ends at |dist − radius| ≤ radius / 2.
    Orbit(f64),
    /// Some vehicle has a target within its sensor range (this) at some sample.
    Observe(f64),
}

/// The mission text of `kind` with the zone lines, and its goal.
fn mission(kind: &str, zone_lines: &[String]) -> (String, Goal) {
    let map = format!(
        "map {{\n    fr 0.005 /km^2\n    {}\n  }}",
        zone_lines.join("\n    ")
    );
    let head = "area x -12 km .. 12 km, y -8 km .. 8 km\n  duration 20 min\n  step 3 s\n  dynamics step 0.5 s";
    // The target drives east along y = 0 over the zones, from (-6 km, 0) at 7 m/s: it ends at
    // (2.4 km, 0), beyond every generated zone (they lie within x ∈ [-2.5, 1.6] km).
    let target = "target convoy {\n    start (-6 km, 0 km) heading 0 deg\n    speed(t) = 7 m/s\n    heading(t) = 0 deg\n  }";
    let tracker = |name: &str, y: f64, g: &str| {
        format!(
            "uav {name} {{\n    start (-7 km, {y} km) heading 0 deg speed 25 m/s\n    {VEHICLE}\n    sensor range 3 km noise 20 m\n    estimator position window 20\n    link range 10 km delay 1 step\n    guidance {g}\n  }}"
        )
    };
    let grad = "gradient { track convoy  proximity 1 km  gains ch7  ke 0.004  hdc 45 deg }";
    let (body, goal) = match kind {
        "tps" => (
            format!(
                "uav u {{\n    start (-7 km, 0 km) heading 0 deg speed 30 m/s\n    {VEHICLE}\n    estimator truth\n    guidance tps {{ waypoints [(7 km, 0 km) within 200 m]  heading points 11  speed points 5 }}\n  }}"
            ),
            Goal::Finish,
        ),
        "point-search" => (
            format!(
                "{target}\n  {}",
                tracker(
                    "u",
                    -1.0,
                    "point-search { track convoy  proximity 1 km  hdc 45 deg  vthres 4 m/s  search points 30 }"
                )
            ),
            Goal::Near(2000.0),
        ),
        "gradient" => (
            format!("{target}\n  {}", tracker("u", -1.0, grad)),
            Goal::Near(2000.0),
        ),
        "virtual-target" => (
            format!(
                "uav u {{\n    start (-7 km, 0 km) heading 0 deg speed 25 m/s\n    {VEHICLE}\n    estimator truth\n    guidance virtual-target {{ goal (7 km, 0 km)  cruise 25 m/s  proximity 300 m  gains ch7  ke 0.0004  hdc 45 deg }}\n  }}"
            ),
            Goal::Finish,
        ),
        "standoff" => (
            format!(
                "{target}\n  {}",
                tracker(
                    "u",
                    -1.0,
                    "standoff { track convoy  radius 1200 m  direction ccw }"
                )
            ),
            Goal::Orbit(1200.0),
        ),
        "cooperative-tracking" => (
            format!(
                "{target}\n  {}\n  {}\n  team pair cooperative-tracking {{\n    members [a, b]\n    track convoy\n    mode cooperative\n    ktc 0.5\n    alpha 2.5e-11\n    formation angle 0 deg\n    radius step 20 m\n    gradient threshold 1e-12\n    small disk 50 m\n    disk a init 1 km min 5 m max 1.5 km overlap 5 m\n    disk b init 1 km min 5 m max 1.5 km overlap 5 m\n  }}",
                tracker("a", -1.0, grad),
                tracker("b", 1.0, grad)
            ),
            Goal::Near(3000.0),
        ),
        "rendezvous" => {
            let vt = |name: &str, y: f64| {
                format!(
                    "uav {name} {{\n    start (-7 km, {y} km) heading 0 deg speed 25 m/s\n    {VEHICLE}\n    estimator truth\n    guidance virtual-target {{ goal (7 km, 0 km)  cruise 25 m/s  proximity 30 m  gains ch7  ke 0.0004  hdc 45 deg }}\n  }}"
                )
            };
            (
                format!(
                    "{}\n  {}\n  team meet rendezvous {{\n    members [a, b]\n    at (7 km, 0 km)\n    time 900 s\n    proximity 300 m\n    replan 60 s\n  }}",
                    vt("a", -1.0),
                    vt("b", 1.0)
                ),
                Goal::Finish,
            )
        }
        "standoff-group" => (
            format!(
                "{target}\n  {}\n  {}\n  team ring standoff {{\n    members [a, b]\n    track convoy\n    radius 1200 m\n    direction ccw\n    phase gain 0.5\n  }}",
                tracker(
                    "a",
                    -1.0,
                    "standoff { track convoy  radius 1200 m  direction ccw }"
                ),
                tracker(
                    "b",
                    1.0,
                    "standoff { track convoy  radius 1200 m  direction ccw }"
                )
            ),
            Goal::Orbit(1200.0),
        ),
        "cmommt" | "observation" => (
            format!(
                "{target}\n  {}\n  {}\n  team watchers observation {{\n    members [a, b]\n    targets [convoy]\n    behaviour a-cmommt\n    predictive range 5 km\n  }}",
                tracker("a", -1.0, "cmommt { team watchers }"),
                tracker("b", 1.0, "cmommt { team watchers }")
            ),
            Goal::Observe(3000.0),
        ),
        other => panic!("unknown kind {other}"),
    };
    (
        format!("mission \"gen-{kind}\" {{\n  {head}\n  {map}\n  {body}\n}}\n"),
        goal,
    )
}

// ------------------------------------------------------------------------------------ oracle

fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Distance from p to the zone (0 inside), by the winding number.
fn oracle_distance(shape: &Shape, p: [f64; 2]) -> f64 {
    match shape {
        Shape::Circle { center_m, radius_m } => {
            ((p[0] - center_m[0]).hypot(p[1] - center_m[1]) - radius_m).max(0.0)
        }
        Shape::Polygon { vertices_m: v } => {
            let n = v.len();
            let mut wn = 0i32;
            let mut d = f64::INFINITY;
            for i in 0..n {
                let (a, b) = (v[i], v[(i + 1) % n]);
                d = d.min(seg_dist(p, a, b));
                let side = (b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1]);
                if a[1] <= p[1] {
                    if b[1] > p[1] && side > 0.0 {
                        wn += 1;
                    }
                } else if b[1] <= p[1] && side < 0.0 {
                    wn -= 1;
                }
            }
            if wn != 0 { 0.0 } else { d }
        }
    }
}

/// The least (distance − margin) over the flight of every vehicle while the zone is active,
/// sampling each recorded segment every metre; with the vehicle, time and zone.
fn least_clearance(plan: &Plan, flight: &Flight) -> (f64, String) {
    let mut worst = (f64::INFINITY, String::new());
    for v in &plan.vehicles {
        let tr = flight.trajectory(&v.name).expect("trajectory");
        for w in tr.samples.to_vec().windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let len = (b.x_m - a.x_m).hypot(b.y_m - a.y_m);
            let n = (len.ceil() as usize).max(1);
            for k in 0..=n {
                let s = k as f64 / n as f64;
                let t = a.t_s + s * (b.t_s - a.t_s);
                let p = [a.x_m + s * (b.x_m - a.x_m), a.y_m + s * (b.y_m - a.y_m)];
                for z in &plan.map.zones {
                    if z.active
                        .is_some_and(|w: sortie_engine::plan::Window| !w.contains(t))
                    {
                        continue;
                    }
                    let c = oracle_distance(&z.shape, p) - z.margin_m;
                    if c < worst.0 {
                        worst = (c, format!("{} at t = {t:.1} s in {}", v.name, z.name));
                    }
                }
            }
        }
    }
    worst
}

fn goal_met(plan: &Plan, flight: &Flight, goal: Goal) -> Result<(), String> {
    let end = |name: &str| {
        let tr = flight.trajectory(name).unwrap();
        tr.samples.last().unwrap().to_sample()
    };
    match goal {
        Goal::Finish => {
            for s in &flight.summaries {
                if !s.finished {
                    return Err(format!("{} did not finish", s.name));
                }
            }
        }
        Goal::Near(d) | Goal::Orbit(d) => {
            let t = end("convoy");
            for v in &plan.vehicles {
                let s = end(&v.name);
                let r = (s.x_m - t.x_m).hypot(s.y_m - t.y_m);
                let ok = match goal {
                    Goal::Near(_) => r <= d,
                    _ => (r - d).abs() <= 0.5 * d,
                };
                if !ok {
                    return Err(format!(
                        "{} ends {r:.0} m from the target ({goal:?})",
                        v.name
                    ));
                }
            }
        }
        Goal::Observe(range) => {
            let tg = flight.trajectory("convoy").unwrap();
            let seen = plan.vehicles.iter().any(|v| {
                let tr = flight.trajectory(&v.name).unwrap();
                tr.samples
                    .iter()
                    .zip(&tg.samples)
                    .any(|(a, b)| (a.x_m - b.x_m).hypot(a.y_m - b.y_m) <= range)
            });
            if !seen {
                return Err("no member ever had the target in sensor range".into());
            }
        }
    }
    Ok(())
}

/// Cases whose goal is missed today although it is geometrically feasible: (kind, family,
/// seed, why). Every one keeps its zones and margins (asserted); the test fails when a listed
/// case starts meeting its goal, so the list stays true. Not infeasible cases: open work.
///
/// Empty: the five flights listed here before (point-search Across seed 2; standoff Touching
/// seeds 1 and 2, NarrowGap seed 1; standoff-group NarrowGap seed 1) meet their goals since
/// the tracking strategies route around the zones (`engine::guidance::route::Pursuit`).
const KNOWN_GOAL_MISSES: &[(&str, Family, u64, &str)] = &[];

fn run_kind(kind: &str, seeds: u64) {
    let mut failures = vec![];
    let mut known = 0;
    let mut infeasible: Vec<String> = vec![];
    for fam in FAMILIES {
        for seed in 0..seeds {
            let mut rng = Rng(seed * 7919 + fam as u64 * 104_729 + kind.len() as u64);
            let zl = zones(fam, &mut rng, -7000.0, 7000.0, 300.0);
            let (src, goal) = mission(kind, &zl);
            let compiled = sortie_compiler::compile(&src);
            let Some(plan) = compiled.plan else {
                // The compiler proves it unreachable (E0601): counted as infeasible, with why.
                let why: Vec<String> = compiled
                    .diagnostics
                    .iter()
                    .map(|d| format!("{} {}", d.code.as_str(), d.message))
                    .collect();
                infeasible.push(format!("{fam:?} seed {seed}: {}", why.join("; ")));
                continue;
            };
            let flight = sortie_engine::fly(&plan).expect("flies");
            let (c, at) = least_clearance(&plan, &flight);
            if c < 0.0 {
                failures.push(format!(
                    "{fam:?} seed {seed}: {:.1} m into a margin ({at})\n{src}",
                    -c
                ));
            }
            let listed = KNOWN_GOAL_MISSES
                .iter()
                .any(|(k, f, s, _)| *k == kind && *f == fam && *s == seed);
            match (goal_met(&plan, &flight, goal), listed) {
                (Err(e), false) => {
                    failures.push(format!("{fam:?} seed {seed}: goal missed: {e}\n{src}"))
                }
                (Err(_), true) => known += 1,
                (Ok(()), true) => failures.push(format!(
                    "{fam:?} seed {seed}: meets its goal now; remove it from KNOWN_GOAL_MISSES"
                )),
                (Ok(()), false) => {}
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{kind}: {} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    eprintln!("{kind}: {known} known goal misses (KNOWN_GOAL_MISSES)");
    assert!(
        infeasible.is_empty(),
        "{kind}: {} cases the compiler refused (expected none by construction):\n{}",
        infeasible.len(),
        infeasible.join("\n")
    );
}

#[test]
fn tps_keeps_out_and_arrives() {
    run_kind("tps", 4);
}
#[test]
fn point_search_keeps_out_and_follows() {
    run_kind("point-search", 3);
}
#[test]
fn gradient_keeps_out_and_tracks() {
    run_kind("gradient", 3);
}
#[test]
fn virtual_target_keeps_out_and_arrives() {
    run_kind("virtual-target", 3);
}
#[test]
fn standoff_keeps_out_and_orbits() {
    run_kind("standoff", 3);
}
#[test]
fn cmommt_observation_team_keeps_out_and_observes() {
    run_kind("cmommt", 2);
}
#[test]
fn cooperative_tracking_team_keeps_out_and_tracks() {
    run_kind("cooperative-tracking", 2);
}
#[test]
fn rendezvous_team_keeps_out_and_meets() {
    run_kind("rendezvous", 2);
}
#[test]
fn standoff_group_keeps_out_and_orbits() {
    run_kind("standoff-group", 2);
}

/// The generator's zones really lie across the way (else the tests would prove nothing): the
/// straight line from start to goal meets every generated always-active zone's margin.
#[test]
fn generated_zones_block_the_straight_line() {
    for fam in [Family::Across, Family::Touching, Family::NearStart] {
        for seed in 0..8 {
            let mut rng = Rng(seed);
            let zl = zones(fam, &mut rng, -7000.0, 7000.0, 300.0);
            let (src, _) = mission("tps", &zl);
            let plan = sortie_compiler::compile(&src).plan.expect("compiles");
            let zs: &Vec<Zone> = &plan.map.zones;
            let blocked = (0..=14_000).any(|x| {
                let p = [-7000.0 + x as f64, 0.0];
                zs.iter().any(|z| oracle_distance(&z.shape, p) < z.margin_m)
            });
            assert!(
                blocked,
                "{fam:?} seed {seed} does not block the way:\n{src}"
            );
        }
    }
}

// ------------------------------------------------------------------------------ intruders

/// A TPS courier flying east at 30 m/s with a 3 km sensor (unless `sensor` says otherwise),
/// and one intruder; `check well-clear(all)` at its defaults.
fn intruder_mission(sensor: &str, intruder: &str) -> String {
    format!(
        "mission \"saa\" {{
  area x -10 km .. 10 km, y -10 km .. 10 km
  duration 8 min
  step 1 s
  dynamics step 0.1 s
  map {{ fr 0.005 /km^2 }}
  intruder other {{
    {intruder}
  }}
  uav courier {{
    start (-6 km, 0 km) heading 0 deg speed 30 m/s
    speed 20 m/s .. 40 m/s
    accel -2 m/s^2 .. 2 m/s^2
    turn rate 6 deg/s
    response heading 0.5 s, speed 0.5 s
    {sensor}
    estimator truth
    guidance tps {{ waypoints [(8 km, 0 km) within 200 m]  heading points 11  speed points 5 }}
  }}
  check well-clear(all)
}}
"
    )
}

fn encounter(sensor: &str, intruder: &str) -> sortie_checker::Verdict {
    let src = intruder_mission(sensor, intruder);
    let compiled = sortie_compiler::compile(&src);
    let plan = compiled
        .plan
        .unwrap_or_else(|| panic!("{:?}", compiled.diagnostics));
    let flight = sortie_engine::fly(&plan).expect("flies");
    let report =
        sortie_checker::check_flight(&plan, &flight, &sortie_checker::CheckOptions::default());
    report
        .verdicts
        .into_iter()
        .find(|v| v.kind == "well_clear")
        .expect("a well-clear verdict")
}

/// Closest approach of the two recorded paths (linear between samples), written here.
fn closest(sensor: &str, intruder: &str) -> f64 {
    let plan = sortie_compiler::compile(&intruder_mission(sensor, intruder))
        .plan
        .unwrap();
    let f = sortie_engine::fly(&plan).unwrap();
    let (a, b) = (
        f.trajectory("courier").unwrap(),
        f.trajectory("other").unwrap(),
    );
    let mut best = f64::INFINITY;
    for (s, q) in a.samples.iter().zip(&b.samples) {
        best = best.min((s.x_m - q.x_m).hypot(s.y_m - q.y_m));
    }
    best
}

const SENSOR: &str = "sensor range 3 km noise 10 m";

#[test]
fn head_on_traffic_is_avoided_and_well_clear_holds() {
    let intr =
        "start (6 km, 0 km) heading 180 deg\n    speed(t) = 40 m/s\n    heading(t) = 180 deg";
    let v = encounter(SENSOR, intr);
    assert_eq!(v.outcome, sortie_checker::Outcome::Pass, "{v:?}");
    // Without avoidance they would meet head-on (0 m); the oracle sees the miss distance.
    assert!(closest(SENSOR, intr) >= 152.4, "{}", closest(SENSOR, intr));
}

#[test]
fn overtaken_slow_traffic_is_passed_well_clear() {
    let intr = "start (-3 km, 0 km) heading 0 deg\n    speed(t) = 8 m/s\n    heading(t) = 0 deg";
    let v = encounter(SENSOR, intr);
    assert_eq!(v.outcome, sortie_checker::Outcome::Pass, "{v:?}");
    assert!(closest(SENSOR, intr) >= 152.4);
}

#[test]
fn traffic_from_behind_the_field_of_regard_is_an_undetectable_encounter() {
    // A faster aircraft overtakes from dead astern: never within ±110° of the courier's heading
    // until it is alongside, too late.
    let intr = "start (-9 km, 0 km) heading 0 deg\n    speed(t) = 70 m/s\n    heading(t) = 0 deg";
    let v = encounter(SENSOR, intr);
    assert_eq!(v.outcome, sortie_checker::Outcome::Fail, "{v:?}");
    assert_eq!(v.code, "P0013", "{v:?}");
    assert!(
        v.message.contains("undetectable encounter"),
        "{}",
        v.message
    );
    assert!(v.message.contains("field of regard"), "{}", v.message);
}

#[test]
fn traffic_too_fast_for_the_sensor_range_is_an_undetectable_encounter() {
    // Closing at 30 + 150 m/s with a 600 m sensor: the Eq. D-7 turn needs ≈ 10 s + 1 step,
    // ≈ 2 km of warning.
    let intr =
        "start (4 km, 0 km) heading 180 deg\n    speed(t) = 150 m/s\n    heading(t) = 180 deg";
    let v = encounter("sensor range 600 m noise 10 m", intr);
    assert_eq!(v.outcome, sortie_checker::Outcome::Fail, "{v:?}");
    assert_eq!(v.code, "P0013", "{v:?}");
    assert!(v.message.contains("too late"), "{}", v.message);
}

#[test]
fn without_a_sensor_every_loss_is_undetectable() {
    let intr =
        "start (6 km, 0 km) heading 180 deg\n    speed(t) = 40 m/s\n    heading(t) = 180 deg";
    let v = encounter("", intr);
    assert_eq!(v.outcome, sortie_checker::Outcome::Fail, "{v:?}");
    assert_eq!(v.code, "P0013");
    assert!(v.message.contains("no sensor"), "{}", v.message);
}

// ------------------------------------------------------------------- detours before flight

/// Reachability before flight lengthens a leg to the detour around the always-active zones
/// (`checker::properties::detour`): a lower bound on every admissible path. The flights are the
/// oracle: each TPS and virtual-target flight above keeps every margin on its recorded linear
/// path (asserted there), so that polyline is itself an admissible path to the goal's disc, and
/// the bound must never exceed its length. The bound must also see the zones: on the families
/// whose zone stands across the way it is longer than the straight line.
#[test]
fn the_detour_bound_never_exceeds_a_flown_path() {
    use sortie_checker::properties::detour::leg_lower_bound;
    let mut lengthened = 0;
    let mut ratios = vec![];
    for kind in ["tps", "virtual-target"] {
        for fam in FAMILIES {
            for seed in 0..3u64 {
                let mut rng = Rng(seed * 7919 + fam as u64 * 104_729 + kind.len() as u64);
                let zl = zones(fam, &mut rng, -7000.0, 7000.0, 300.0);
                let (src, _) = mission(kind, &zl);
                let plan = sortie_compiler::compile(&src).plan.expect("compiles");
                let flight = sortie_engine::fly(&plan).expect("flies");
                let v = &plan.vehicles[0];
                let (goal, r) = match &v.guidance {
                    sortie_engine::plan::Guidance::Tps(w) => {
                        (w.waypoints[0].at_m, w.waypoints[0].proximity_m)
                    }
                    sortie_engine::plan::Guidance::VirtualTarget(vt) => (vt.goal_m, vt.proximity_m),
                    _ => unreachable!(),
                };
                let tr = &flight.trajectories[0];
                let s = &tr.samples;
                let (xs, ys) = (s.xs(), s.ys());
                let flown: f64 = (1..xs.len())
                    .map(|i| (xs[i] - xs[i - 1]).hypot(ys[i] - ys[i - 1]))
                    .sum();
                let last = s.last().unwrap();
                if (last.x_m - goal[0]).hypot(last.y_m - goal[1]) > r {
                    continue; // did not arrive: not an admissible path to the disc
                }
                let (bound, involved) =
                    leg_lower_bound(&plan.map.zones, v.start.at_m, 0.0, goal, r);
                assert!(
                    bound <= flown + 1e-6,
                    "{kind} {fam:?} seed {seed}: bound {bound:.1} m above the flown {flown:.1} m\n{src}"
                );
                let straight = (goal[0] - v.start.at_m[0]).hypot(goal[1] - v.start.at_m[1]) - r;
                if bound > straight + 1.0 {
                    lengthened += 1;
                    assert!(!involved.is_empty());
                }
                ratios.push(flown / bound);
            }
        }
    }
    // Across (2 shapes), NearStart and Touching stand across the way, always active.
    assert!(
        lengthened >= 12,
        "the bound saw a detour in only {lengthened} flights"
    );
    ratios.sort_by(f64::total_cmp);
    eprintln!(
        "flown / bound over {} flights: median {:.3}, max {:.3}; {lengthened} lengthened",
        ratios.len(),
        ratios[ratios.len() / 2],
        ratios[ratios.len() - 1]
    );
}

// --------------------------------------------------------------------------- area as geofence

/// The area exit: a TPS flight under one wide radar (σ = 4 km, centred on the leg, its
/// A3 region wider than the area's half-height) once left the area (y = 14.9 km for an area
/// ending at 10 km) while circling the radar. Now the area is a geofence: every recorded sample
/// lies inside the area (the oracle, written here: the area is convex, so the linear path
/// between two inside samples is inside), and `check inside-area` holds.
#[test]
fn a_tps_flight_under_one_wide_radar_stays_inside_the_area() {
    let src = "mission \"wide-radar\" {
  area x -10 km .. 10 km, y -10 km .. 10 km
  duration 20 min
  step 3 s
  dynamics step 0.5 s
  map {
    fmax 0.0001 /km^2
    fr 0.005 /km^2
    threat radar gaussian {
      mean (0 km, 0 km)
      sigma (4 km, 4 km)
    }
  }
  uav courier {
    start (-9 km, 0 km) heading 0 deg speed 30 m/s
    speed 20 m/s .. 40 m/s
    accel -2 m/s^2 .. 2 m/s^2
    turn rate 6 deg/s
    response heading 0.5 s, speed 0.5 s
    estimator truth
    guidance tps { waypoints [(9 km, 0 km) within 200 m]  heading points 11  speed points 5 }
  }
  check inside-area(all)
}
";
    let compiled = sortie_compiler::compile(src);
    let plan = compiled
        .plan
        .unwrap_or_else(|| panic!("{:?}", compiled.diagnostics));
    let flight = sortie_engine::fly(&plan).expect("flies");
    let tr = flight.trajectory("courier").unwrap();
    // The radar really stands across the way: the flight turns well away from the straight
    // leg (else this would prove nothing about the edge).
    let max_y = tr.samples.iter().map(|s| s.y_m.abs()).fold(0.0, f64::max);
    let least_inside = tr
        .samples
        .iter()
        .map(|s| {
            (s.x_m + 10_000.0)
                .min(10_000.0 - s.x_m)
                .min(s.y_m + 10_000.0)
                .min(10_000.0 - s.y_m)
        })
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "wide radar: |y| up to {max_y:.0} m, least distance inside the area {least_inside:.1} m"
    );
    assert!(
        max_y > 3_000.0,
        "the radar did not push the courier off the leg: {max_y:.0} m"
    );
    assert!(
        least_inside >= 0.0,
        "left the area by {:.1} m",
        -least_inside
    );
    let report =
        sortie_checker::check_flight(&plan, &flight, &sortie_checker::CheckOptions::default());
    let v = report
        .verdicts
        .iter()
        .find(|v| v.kind == "inside_area")
        .expect("an inside-area verdict");
    assert_eq!(v.outcome, sortie_checker::Outcome::Pass, "{v:?}");
}

/// A vehicle that starts inside a zone's margin, heading at the zone, leaves by the shortest
/// admissible way (the guard's escape heading, straight out along the signed-distance gradient)
/// and then keeps out. Oracle (written here): the distance to the circle from the recorded
/// path. Bound on the exit time: turning about at the turn-rate limit (π / ω) plus the heading
/// lag τ_ψ, then flying the depth plus the turn's diameter (2 v / ω, the most a turn about can
/// carry it inwards) at the slowest speed.
#[test]
fn a_vehicle_started_inside_a_margin_leaves_by_the_shortest_way_and_keeps_out() {
    // Circle of radius 300 m at (500 m, 0), margin 250 m: the start (0, 0), heading east at
    // it, is 200 m from the circle, 50 m inside the margin; a turn about at 25 m/s and 10°/s
    // advances at most v / ω + v τ_ψ ≈ 156 m, so the zone itself stays out of reach.
    let src = "mission \"escape\" {
  area x -10 km .. 10 km, y -10 km .. 10 km
  duration 10 min
  step 1 s
  dynamics step 0.1 s
  map {
    fr 0.005 /km^2
    zone z circle center (500 m, 0 m) radius 300 m margin 250 m
  }
  uav u {
    start (0 km, 0 km) heading 0 deg speed 25 m/s
    speed 20 m/s .. 50 m/s
    accel -2 m/s^2 .. 2 m/s^2
    turn rate 10 deg/s
    response heading 0.5 s, speed 0.01 s
    estimator truth
    guidance tps { waypoints [(6 km, 0 km) within 200 m]  heading points 11  speed points 5 }
  }
}
";
    let compiled = sortie_compiler::compile(src);
    let plan = compiled
        .plan
        .unwrap_or_else(|| panic!("{:?}", compiled.diagnostics));
    let flight = sortie_engine::fly(&plan).expect("flies");
    let tr = flight.trajectory("u").unwrap();
    let d = |s: &sortie_engine::trajectory::SampleRef<'_>| {
        ((s.x_m - 500.0).hypot(s.y_m) - 300.0).max(0.0)
    };
    let depth0 = 250.0 - d(&tr.samples.at(0));
    assert!(
        (depth0 - 50.0).abs() < 1e-9,
        "starts {depth0} m inside the margin"
    );
    let exit = tr
        .samples
        .iter()
        .position(|s| d(&s) >= 250.0)
        .expect("leaves the margin");
    let t_exit = tr.samples.at(exit).t_s;
    let (omega, v_min, tau) = (10f64.to_radians(), 20.0, 0.5);
    let bound = std::f64::consts::PI / omega + tau + (depth0 + 2.0 * 50.0 / omega) / v_min;
    let least = tr
        .samples
        .iter()
        .map(|s| d(&s))
        .fold(f64::INFINITY, f64::min);
    let back_in = tr
        .samples
        .iter()
        .skip(exit)
        .map(|s| d(&s))
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "escape: out of the margin at {t_exit} s (bound {bound:.1} s), least distance {least:.1} m, after exit {back_in:.1} m"
    );
    assert!(least > 0.0, "entered the zone itself");
    assert!(
        t_exit <= bound,
        "left the margin at {t_exit} s, bound {bound:.1} s"
    );
    assert!(
        back_in >= 250.0 - 1.0,
        "re-entered the margin: {back_in:.1} m"
    );
    assert!(flight.summaries[0].finished, "the courier still arrives");
}
