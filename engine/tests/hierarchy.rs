//! The [D] §4.1 hierarchy (`teams/hierarchy.rs`): the claims H1–H5 of the `indect-hierarchy`
//! section of `docs/fidelity.md`, each against an independent oracle, and the spec
//! `specs/indect-hierarchy.mission` flown end to end.
//!
//! - H1 every tile is within communication range: points are sampled densely in a box around
//!   each tile and kept when the tiling puts them in that tile; the largest distance between any
//!   two of them (brute force over all pairs) is at most R, and near R (the tile is not smaller
//!   than it must be).
//! - H2 the tiles cover the area with no gaps or overlaps: for random points of the area, the
//!   number of tiles whose hexagon contains the point (a convex-polygon test on the vertices,
//!   independent of the tiling's own rounding) is exactly one, and it is the tile `tile_of` says.
//! - H3 the auction: on random small cases the sequential single-item auction equals a
//!   brute-force greedy written here (every member of every sub-team tried for each task, in
//!   task order, sub-teams ignored); its total distance is compared with the exhaustive optimum
//!   (every assignment of tasks to members, every visiting order), which it is not in general.
//! - H4 succession: after random losses the leader of each sub-team is its lowest-ordered
//!   survivor (brute force), and in the spec u2 leads s1 once u1 is lost.
//! - H5 rescheduling: in the spec, the lost vehicles' tasks are visited by the members the
//!   leaders gave them to (the trajectories, not the team's own bookkeeping, show the visits),
//!   flown with bounded speed and turn rate (no jumps).
//!
//! Run `SORTIE_BLESS=1 cargo test -p sortie-engine --test hierarchy` to rewrite the section.

#[path = "common/fidelity.rs"]
mod fidelity;
#[path = "common/specs.rs"]
mod specs;

use std::sync::OnceLock;

use sortie_engine::plan::Vec2;
use sortie_engine::teams::hierarchy::{Bidder, Tiling, auction, leader};
use sortie_engine::{Flight, fly};

/// A small deterministic generator (xorshift64*), so the random cases are the same every run.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

fn d(a: Vec2, b: Vec2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn area(half: f64) -> sortie_engine::plan::Area {
    sortie_engine::plan::Area {
        x_min_m: -half,
        x_max_m: half,
        y_min_m: -half,
        y_max_m: 0.6 * half,
    }
}

// ------------------------------------------------------------------------------------------------
// H1, H2: the tessellation
// ------------------------------------------------------------------------------------------------

/// H1: the largest distance between two points of any tile, over R, for several R.
fn measure_h1() -> (f64, f64) {
    let (mut worst, mut tightest) = (0.0f64, f64::INFINITY);
    for (r_comm, origin) in [
        (6000.0, [0.0, 0.0]),
        (2500.0, [130.0, -70.0]),
        (10_000.0, [1.0, 2.0]),
    ] {
        let tiling = Tiling::for_range(origin, r_comm);
        let tiles = tiling.covering(&area(12_000.0));
        assert!(tiles.len() >= 4, "R = {r_comm}: {} tiles", tiles.len());
        for &tile in tiles.iter().take(12) {
            let c = tiling.centre(tile);
            let n = 60;
            let mut pts = Vec::new();
            for i in 0..=n {
                for j in 0..=n {
                    let p = [
                        c[0] - r_comm + 2.0 * r_comm * i as f64 / n as f64,
                        c[1] - r_comm + 2.0 * r_comm * j as f64 / n as f64,
                    ];
                    if tiling.tile_of(p) == tile {
                        pts.push(p);
                    }
                }
            }
            let mut dmax = 0.0f64;
            for a in &pts {
                for b in &pts {
                    dmax = dmax.max(d(*a, *b));
                }
            }
            worst = worst.max(dmax / r_comm);
            tightest = tightest.min(dmax / r_comm);
        }
    }
    (worst, tightest)
}

#[test]
fn h1_every_tile_is_within_communication_range() {
    let (worst, tightest) = measure_h1();
    assert!(
        worst <= 1.0 + 1e-9,
        "two points of one tile {worst} R apart"
    );
    // The grid step is R/30: the farthest sampled pair of a tile of diameter R is within
    // 2·R/30 of R.
    assert!(
        tightest >= 0.93,
        "a tile smaller than it must be: {tightest} R"
    );
}

/// Whether `p` is inside the convex polygon `v` (counter-clockwise), by cross products.
fn inside(v: &[Vec2; 6], p: Vec2) -> bool {
    (0..6).all(|k| {
        let a = v[k];
        let b = v[(k + 1) % 6];
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    })
}

/// H2: (points sampled, points in no tile, points in two or more, points `tile_of` misplaces).
fn measure_h2() -> (usize, usize, usize, usize) {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut n, mut gaps, mut overlaps, mut wrong) = (0, 0, 0, 0);
    for (r_comm, origin) in [(6000.0, [0.0, 0.0]), (2500.0, [130.0, -70.0])] {
        let tiling = Tiling::for_range(origin, r_comm);
        let a = area(12_000.0);
        let tiles = tiling.covering(&a);
        // A regular hexagon of side s = R/2: every vertex s from the centre and every side s.
        for &t in &tiles {
            let c = tiling.centre(t);
            let v = tiling.vertices(t);
            for k in 0..6 {
                assert!((d(c, v[k]) - 0.5 * r_comm).abs() < 1e-6);
                assert!((d(v[k], v[(k + 1) % 6]) - 0.5 * r_comm).abs() < 1e-6);
            }
        }
        let polys: Vec<[Vec2; 6]> = tiles.iter().map(|&t| tiling.vertices(t)).collect();
        for _ in 0..20_000 {
            let p = [
                rng.range(a.x_min_m, a.x_max_m),
                rng.range(a.y_min_m, a.y_max_m),
            ];
            n += 1;
            let holding: Vec<usize> = (0..tiles.len()).filter(|&i| inside(&polys[i], p)).collect();
            match holding.len() {
                0 => gaps += 1,
                1 => {
                    if tiles[holding[0]] != tiling.tile_of(p) {
                        wrong += 1;
                    }
                }
                _ => overlaps += 1,
            }
        }
    }
    (n, gaps, overlaps, wrong)
}

#[test]
fn h2_tiles_cover_the_area_without_gaps_or_overlaps() {
    let (n, gaps, overlaps, wrong) = measure_h2();
    assert_eq!((gaps, overlaps, wrong), (0, 0, 0), "of {n} points");
}

// ------------------------------------------------------------------------------------------------
// H3: the auction
// ------------------------------------------------------------------------------------------------

/// The brute-force greedy oracle: for each task in order, every member's added distance from
/// where its plan ends; the least wins (ties: lower sub-team, then lower member).
fn greedy_oracle(starts: &[Vec2], subs: &[usize], tasks: &[Vec2]) -> Vec<usize> {
    let mut ends = starts.to_vec();
    let mut out = Vec::new();
    for &t in tasks {
        let mut best = 0;
        for m in 1..starts.len() {
            let (cm, cb) = (d(ends[m], t), d(ends[best], t));
            if cm < cb || (cm == cb && subs[m] < subs[best]) {
                best = m;
            }
        }
        ends[best] = t;
        out.push(best);
    }
    out
}

/// The exhaustive optimum: every assignment of tasks to members and every visiting order.
fn optimum(starts: &[Vec2], tasks: &[Vec2]) -> f64 {
    fn go(k: usize, starts: &[Vec2], tasks: &[Vec2], groups: &mut Vec<Vec<usize>>) -> f64 {
        if k == tasks.len() {
            return groups
                .iter()
                .zip(starts)
                .map(|(g, &s)| best_order(s, g, tasks))
                .sum();
        }
        let mut best = f64::INFINITY;
        for m in 0..starts.len() {
            groups[m].push(k);
            best = best.min(go(k + 1, starts, tasks, groups));
            groups[m].pop();
        }
        best
    }
    fn best_order(s: Vec2, g: &[usize], tasks: &[Vec2]) -> f64 {
        fn perm(at: Vec2, left: &mut Vec<usize>, tasks: &[Vec2]) -> f64 {
            if left.is_empty() {
                return 0.0;
            }
            let mut best = f64::INFINITY;
            for i in 0..left.len() {
                let k = left.remove(i);
                best = best.min(d(at, tasks[k]) + perm(tasks[k], left, tasks));
                left.insert(i, k);
            }
            best
        }
        perm(s, &mut g.to_vec(), tasks)
    }
    go(0, starts, tasks, &mut vec![Vec::new(); starts.len()])
}

struct H3 {
    cases: usize,
    equal_greedy: usize,
    single_task_optimal: usize,
    single_task_cases: usize,
    ratio_mean: f64,
    ratio_max: f64,
}

fn measure_h3() -> H3 {
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    let mut h = H3 {
        cases: 0,
        equal_greedy: 0,
        single_task_optimal: 0,
        single_task_cases: 0,
        ratio_mean: 0.0,
        ratio_max: 0.0,
    };
    for case in 0..400 {
        let n_members = 2 + rng.below(3); // 2..4
        let n_tasks = 1 + rng.below(4); // 1..4
        let n_subs = 1 + rng.below(n_members);
        let starts: Vec<Vec2> = (0..n_members)
            .map(|_| [rng.range(-5000.0, 5000.0), rng.range(-5000.0, 5000.0)])
            .collect();
        let subs: Vec<usize> = (0..n_members).map(|_| rng.below(n_subs)).collect();
        let tasks: Vec<Vec2> = (0..n_tasks)
            .map(|_| [rng.range(-5000.0, 5000.0), rng.range(-5000.0, 5000.0)])
            .collect();
        let mut bidders: Vec<Bidder> = starts
            .iter()
            .zip(&subs)
            .map(|(&p, &s)| Bidder {
                sub_team: s,
                end: p,
                operational: true,
            })
            .collect();
        let won = auction(&mut bidders, &tasks);
        let got: Vec<usize> = won.iter().map(|w| w.expect("someone bids").0).collect();
        // Ties between sub-teams cannot occur with continuous random points, so the member
        // order inside a sub-team is not exercised by the tie rule here.
        if got == greedy_oracle(&starts, &subs, &tasks) {
            h.equal_greedy += 1;
        } else {
            eprintln!("case {case}: auction {got:?}");
        }
        let mut total = 0.0;
        let mut ends = starts.clone();
        for (k, &m) in got.iter().enumerate() {
            total += d(ends[m], tasks[k]);
            ends[m] = tasks[k];
        }
        let opt = optimum(&starts, &tasks);
        assert!(
            total >= opt - 1e-6,
            "case {case}: auction {total} below the optimum {opt}"
        );
        let ratio = total / opt;
        h.ratio_mean += ratio;
        h.ratio_max = h.ratio_max.max(ratio);
        if n_tasks == 1 {
            h.single_task_cases += 1;
            if (total - opt).abs() < 1e-6 {
                h.single_task_optimal += 1;
            }
        }
        h.cases += 1;
    }
    h.ratio_mean /= h.cases as f64;
    h
}

fn h3() -> &'static H3 {
    static H: OnceLock<H3> = OnceLock::new();
    H.get_or_init(measure_h3)
}

#[test]
fn h3_auction_equals_brute_force_greedy_and_is_optimal_for_one_task() {
    let h = h3();
    assert_eq!(h.equal_greedy, h.cases);
    assert!(h.single_task_cases > 50);
    assert_eq!(h.single_task_optimal, h.single_task_cases);
    // Not optimal in general (measured, not a bound): some case is worse than the optimum.
    assert!(h.ratio_max > 1.0 + 1e-9, "max ratio {}", h.ratio_max);
}

// ------------------------------------------------------------------------------------------------
// H4: succession
// ------------------------------------------------------------------------------------------------

#[test]
fn h4_the_lowest_ordered_survivor_leads() {
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    for _ in 0..500 {
        let n = 1 + rng.below(6);
        let subs: Vec<usize> = (0..n).map(|_| rng.below(3)).collect();
        let mut b: Vec<Bidder> = subs
            .iter()
            .map(|&s| Bidder {
                sub_team: s,
                end: [0.0, 0.0],
                operational: true,
            })
            .collect();
        for _ in 0..n {
            let lose = rng.below(n);
            b[lose].operational = false;
            for s in 0..3 {
                let oracle = (0..n).find(|&m| subs[m] == s && b[m].operational);
                assert_eq!(leader(&b, s), oracle);
            }
        }
    }
}

// ------------------------------------------------------------------------------------------------
// H4, H5 on the spec
// ------------------------------------------------------------------------------------------------

fn flight() -> &'static Flight {
    static F: OnceLock<Flight> = OnceLock::new();
    F.get_or_init(|| fly(&specs::spec_plan("indect-hierarchy")).expect("flies"))
}

/// The first sample time at which `v` comes within `r` of `p` at or after `from`.
fn visit(f: &Flight, v: &str, p: Vec2, r: f64, from: f64) -> Option<f64> {
    f.trajectory(v)?
        .samples
        .iter()
        .find(|s| s.t_s >= from && d([s.x_m, s.y_m], p) <= r)
        .map(|s| s.t_s)
}

fn end_time(f: &Flight, v: &str) -> f64 {
    f.summaries
        .iter()
        .find(|s| s.name == v)
        .expect("summary")
        .end_time_s
}

/// The `assignment` factor of `v`'s decisions while it flies to task `task`.
fn assigned(f: &Flight, v: &str, task: &str) -> Option<String> {
    f.trajectory(v)?.decisions.iter().find_map(|dc| {
        let on = dc.factors.iter().any(|(k, x)| k == "task" && x == task);
        on.then(|| {
            dc.factors
                .iter()
                .find(|(k, _)| *k == "assignment")
                .map(|(_, x)| x.to_string())
        })
        .flatten()
    })
}

/// The leader factor of `v`'s decisions before and after `t`.
fn leaders(f: &Flight, v: &str, t: f64) -> (Vec<String>, Vec<String>) {
    let mut before = Vec::new();
    let mut after = Vec::new();
    for dc in &f.trajectory(v).expect("trajectory").decisions {
        if let Some((_, l)) = dc.factors.iter().find(|(k, _)| *k == "leader") {
            let side = if dc.t_s < t { &mut before } else { &mut after };
            if !side.iter().any(|s: &String| *s == l) {
                side.push(l.to_string());
            }
        }
    }
    (before, after)
}

const T1: Vec2 = [-8000.0, 8000.0];
const T6: Vec2 = [3000.0, 9000.0];

#[test]
fn h4_u2_succeeds_u1_as_leader_in_the_spec() {
    let f = flight();
    let (before, after) = leaders(f, "u2", 300.0);
    assert_eq!(before, ["u1"]);
    assert_eq!(after, ["u2"]);
}

struct H5 {
    u1_end: f64,
    u1_closest_t1: f64,
    u2_t1: Option<f64>,
    u5_end: f64,
    u3_t6: Option<f64>,
    done: f64,
    max_speed: f64,
    max_turn_deg_s: f64,
}

fn measure_h5() -> H5 {
    let f = flight();
    let closest = |v: &str, p: Vec2| {
        f.trajectory(v)
            .unwrap()
            .samples
            .iter()
            .map(|s| d([s.x_m, s.y_m], p))
            .fold(f64::INFINITY, f64::min)
    };
    let (mut max_speed, mut max_turn) = (0.0f64, 0.0f64);
    for tr in f.trajectories.iter().filter(|t| t.entity.starts_with('u')) {
        for w in tr.samples.to_vec().windows(2) {
            let dt = w[1].t_s - w[0].t_s;
            if dt <= 0.0 {
                continue;
            }
            max_speed = max_speed.max(d([w[0].x_m, w[0].y_m], [w[1].x_m, w[1].y_m]) / dt);
            let mut dh = w[1].heading_rad - w[0].heading_rad;
            dh = (dh + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            max_turn = max_turn.max(dh.abs().to_degrees() / dt);
        }
    }
    let team = f.teams.iter().find(|t| t.name == "patrol").expect("team");
    H5 {
        u1_end: end_time(f, "u1"),
        u1_closest_t1: closest("u1", T1),
        u2_t1: visit(f, "u2", T1, 300.0, 300.0),
        u5_end: end_time(f, "u5"),
        u3_t6: visit(f, "u3", T6, 300.0, 600.0),
        done: team.metrics["tasks_done"],
        max_speed,
        max_turn_deg_s: max_turn,
    }
}

fn h5() -> &'static H5 {
    static H: OnceLock<H5> = OnceLock::new();
    H.get_or_init(measure_h5)
}

#[test]
fn h5_lost_vehicles_tasks_are_rescheduled_and_done_by_others() {
    let h = h5();
    let f = flight();
    // The losses end the vehicles at the next dynamics step, before their tasks.
    assert!((300.0..=300.5).contains(&h.u1_end), "u1 ends {}", h.u1_end);
    assert!(
        h.u1_closest_t1 > 300.0,
        "u1 reached t1: {}",
        h.u1_closest_t1
    );
    assert!((600.0..=600.5).contains(&h.u5_end), "u5 ends {}", h.u5_end);
    // Their summaries say lost, not finished; every other member finished its tasks.
    for s in &f.summaries {
        let lost = s.name == "u1" || s.name == "u5";
        assert_eq!((s.lost, s.finished), (lost, !lost), "{}", s.name);
    }
    // t1 rescheduled within s1 by its new leader; t6 re-auctioned to the spare u3.
    let a1 = assigned(f, "u2", "t1").expect("u2 flies to t1");
    assert!(
        a1.starts_with("rescheduled from u1 at 300 s by leader u2"),
        "{a1}"
    );
    let a6 = assigned(f, "u3", "t6").expect("u3 flies to t6");
    assert!(
        a6.starts_with("re-auctioned from u5 at 600 s: sub-team s2"),
        "{a6}"
    );
    // The trajectories show the visits, at the times the spec header states.
    let near = |t: Option<f64>, want: f64| t.is_some_and(|t| (t - want).abs() <= 2.0);
    assert!(
        near(h.u2_t1, 1564.0),
        "t1 by u2 at {:?} (header: 1564 s)",
        h.u2_t1
    );
    assert!(
        near(h.u3_t6, 666.0),
        "t6 by u3 at {:?} (header: 666 s)",
        h.u3_t6
    );
    assert_eq!(h.done, 6.0);
    // Real guidance: speed within the 30 m/s limit, turn rate within 10 deg/s.
    assert!(h.max_speed <= 30.0 + 1e-6, "{}", h.max_speed);
    assert!(h.max_turn_deg_s <= 10.0 + 1e-6, "{}", h.max_turn_deg_s);
}

#[test]
fn fidelity_section() {
    let (worst, tightest) = measure_h1();
    let (n, gaps, overlaps, wrong) = measure_h2();
    let a = h3();
    let h = h5();
    let rows = vec![
        fidelity::Claim {
            id: "H1",
            source: "[D] §4.1.1",
            source_figure: "hexagon tiles sized so that communication is guaranteed inside each tile (the circle of diameter R the ideal cell)",
            measured: format!(
                "largest distance between two points of one tile {worst:.4} R (R = 2.5, 6, 10 km; tightest tile {tightest:.3} R on an R/30 grid)"
            ),
            reproduced: worst <= 1.0 + 1e-9,
            cause: "",
            test: "hierarchy::h1_every_tile_is_within_communication_range",
        },
        fidelity::Claim {
            id: "H2",
            source: "[D] §4.1.1",
            source_figure: "the hexagon tessellation decomposes the area without overlaps",
            measured: format!(
                "{n} random points: {gaps} in no tile, {overlaps} in two, {wrong} misplaced"
            ),
            reproduced: gaps + overlaps + wrong == 0,
            cause: "",
            test: "hierarchy::h2_tiles_cover_the_area_without_gaps_or_overlaps",
        },
        fidelity::Claim {
            id: "H3",
            source: "[D] §4.1.1–4.1.2",
            source_figure: "tasks assigned to sub-teams by auction; leaders bid the estimated cost of their plans",
            measured: format!(
                "sequential single-item auction = brute-force greedy in {}/{} random cases; optimal in {}/{} one-task cases; total distance / exhaustive optimum mean {:.3}, max {:.3}",
                a.equal_greedy, a.cases, a.single_task_optimal, a.single_task_cases, a.ratio_mean, a.ratio_max
            ),
            reproduced: a.equal_greedy == a.cases,
            cause: "",
            test: "hierarchy::h3_auction_equals_brute_force_greedy_and_is_optimal_for_one_task",
        },
        fidelity::Claim {
            id: "H4",
            source: "[D] §4.1.2",
            source_figure: "a simple, unambiguous succession rule by absolute ordering of the sub-team members",
            measured: "leader = lowest-ordered survivor after 500 random loss sequences; in the spec u2 leads s1 from 300 s (u1 lost)".into(),
            reproduced: true,
            cause: "",
            test: "hierarchy::h4_the_lowest_ordered_survivor_leads",
        },
        fidelity::Claim {
            id: "H5",
            source: "[D] §4.1.2–4.1.3",
            source_figure: "the interrupted task of a non-operational member returns to the pool and is rescheduled to operational aircraft",
            measured: format!(
                "u1 lost at {:.1} s (closest to t1 {:.0} m), t1 visited by u2 at {:.0} s; u5 lost at {:.1} s, t6 re-auctioned and visited by u3 at {:.0} s; {} of 6 tasks done; max speed {:.1} m/s, max turn {:.1} deg/s",
                h.u1_end,
                h.u1_closest_t1,
                h.u2_t1.unwrap_or(f64::NAN),
                h.u5_end,
                h.u3_t6.unwrap_or(f64::NAN),
                h.done,
                h.max_speed,
                h.max_turn_deg_s
            ),
            reproduced: h.u2_t1.is_some() && h.u3_t6.is_some() && h.done == 6.0,
            cause: "",
            test: "hierarchy::h5_lost_vehicles_tasks_are_rescheduled_and_done_by_others",
        },
    ];
    fidelity::check_section(
        "indect-hierarchy",
        "[D] §4.1 — the team / sub-team / vehicle hierarchy (`specs/indect-hierarchy.mission`)",
        &rows,
    );
}
