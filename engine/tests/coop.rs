//! Ch. 8 cooperative tracking (`teams/coop.rs`, [Z] §8.1) on the [Z] §8.2.2 case: one test per
//! claim of the source (reference claims 33–40, 42), each asserting the measured behaviour, the
//! spec headers' numbers re-measured, and the Ch. 8 section of `docs/fidelity.md`.
//!
//! The Plan is `specs/ch8-coop.mission` compiled to JSON (`tests/ch8/coop_plan.json`, written by
//! `sortie compile specs/ch8-coop.mission --emit plan`; `compiler/tests/specs` fails when it no
//! longer equals the spec's Plan): target law 8.10/8.11 with the 40 m/s cap, UAV-1 (8, −14) km,
//! UAV-2 (6, −12) km, 60°, 144 km/h, sensors 2 km / 1.5 km with σ 50 m / 100 m, link 4 km,
//! delay 1 step, initial radius 1.1 km, bounds 1.7 / 1.4 / 0.005 km, r_ca 0.25 km, the 19
//! designed Gaussians. Each flight varies only the team's mode, K_tc or `pdf subset` in Rust.
//!
//! TELR = member exposure / the target path's exposure over the same flight (`VehicleSummary`,
//! both ∫ f dt by the trapezoid at the dynamics step, as `sortie run --format json` reports it);
//! "total" is the pair's sum.
//!
//! Test time (dev profile, optimised dependencies, 2 shared cores): the eight 1100 s flights
//! are flown once per binary (`sweep`), in parallel threads.

#[path = "common/fidelity.rs"]
mod fidelity;
#[path = "common/specs.rs"]
mod specs;
#[path = "common/workers.rs"]
mod workers;

use std::sync::OnceLock;

use sortie_engine::plan::{CoopMode, Plan, TeamKind};
use sortie_engine::{Flight, fly};

fn base() -> Plan {
    serde_json::from_str(include_str!("ch8/coop_plan.json")).expect("plan JSON")
}

fn with(mode: CoopMode, k_tc: f64, subset: bool) -> Plan {
    let mut p = base();
    let TeamKind::CoopTracking(ct) = &mut p.teams[0].kind else {
        panic!("coop team")
    };
    ct.mode = mode;
    ct.k_tc = k_tc;
    ct.pdf_subset = subset;
    p
}

const NAMES: [&str; 2] = ["hawk", "kite"];
/// Initial radius (both), and each member's bounds (§8.2.2).
const R_INIT: f64 = 1100.0;
const R_MIN: f64 = 5.0;
const R_MAX: [f64; 2] = [1700.0, 1400.0];
/// r_ca (§8.2.2).
const R_CA: f64 = 250.0;
/// "Keeps the target": within 3 km over [300 s, end] (the specs' `both-keep` rule).
const KEEP_M: f64 = 3000.0;
/// Sensor ranges (§8.2.2): UAV-1 (hawk) 2 km, UAV-2 (kite) 1.5 km.
const SENSOR_M: [f64; 2] = [2000.0, 1500.0];
/// "Loses the target permanently by the end of the simulation" (§8.2.2), read as: the target is
/// beyond the member's own sensor range over at least the flight's last `LOST_S` (after it was
/// once inside it); a member that is in range at some instant of the last `LOST_S` keeps it.
const LOST_S: f64 = 100.0;

/// What one flight measured.
#[derive(Debug, Clone)]
struct Outcome {
    telr: [f64; 2],
    length_m: [f64; 2],
    /// Longest distance to the target over [300 s, end] per member.
    worst_dist_m: [f64; 2],
    /// Mean distance to the target over [300 s, end] per member.
    mean_dist_m: [f64; 2],
    /// First sample time after 300 s at which a member is farther than `KEEP_M`.
    lost_at_s: Option<f64>,
    /// Per member: the first and the last sample time with the target inside its own sensor
    /// range (`SENSOR_M`), and the flight's end.
    first_in_range_s: [Option<f64>; 2],
    last_in_range_s: [Option<f64>; 2],
    t_end_s: f64,
    /// Per member: the e-folding time of the distance to the target over [300 s, end] (least
    /// squares of ln d against t; `None` when d does not shrink).
    closing_tau_s: [Option<f64>; 2],
    /// Per member: share of its updates with its own radius below `R_INIT`, and the mean PTEM
    /// at its own waypoint r_min (`f_min_per_km2`), per km².
    below_init: [f64; 2],
    mean_f_min_per_km2: [f64; 2],
    /// Per member: the mean distance d_min from its waypoint r_min to the target (m).
    mean_d_min_m: [f64; 2],
    /// Per member, over [300 s, end]: the mean distance to the target's path flown so far (the
    /// polyline of its samples up to that instant) — "fly on the trajectory of the target".
    mean_track_dist_m: [f64; 2],
    /// Per member, over [300 s, end] and the samples in LOS pursuit (State 1): mean speed
    /// excess over the target, and the Ch. 7 speed law's equilibrium excess
    /// k_e·d / (k_s·t_s) (Eq. 7.28 with v_des = v_u) at the same samples, m/s.
    pursuit_excess_mps: [f64; 2],
    law_excess_mps: [f64; 2],
    /// The same at the LOS distance e to the waypoint r_min that the law is given (§8.1.5,
    /// the decision's `e_m`), and the member's estimate of the target speed minus the true
    /// speed, V̂_t − V_t, with V̂_t solved from the recorded command (7.28 in State 1, g = 2:
    /// v_des = v_u + g k_s (V̂_t − v_u) + g k_e e / t_s), m/s.
    law_e_excess_mps: [f64; 2],
    est_speed_excess_mps: [f64; 2],
    /// Each member's own radius at its last update, and its largest over the flight.
    final_radius_m: [f64; 2],
    max_radius_m: [f64; 2],
    /// Share of each member's updates with its own radius above `R_INIT`.
    above_init: [f64; 2],
    /// Whether a member's radius went above `R_INIT` and later back to it or below.
    enlarged_then_shrunk: [bool; 2],
    /// Closest approach of the pair on the recorded samples, and when.
    min_sep_m: f64,
    min_sep_at_s: f64,
    /// First sample time with the pair closer than r_ca.
    sep_violated_at_s: Option<f64>,
    /// The last sample time at which some member has the target inside its own sensor range.
    team_last_in_range_s: Option<f64>,
    /// Per member: the last sample time at which it has a measurement, its own or one relayed
    /// by the other member (the other has the target in its own range and the pair is within
    /// the 4 km link range; the one-update delay is not counted).
    relayed_last_s: [Option<f64>; 2],
    /// Per member: distance of its target estimate from the target at the flight's end (m).
    est_err_end_m: [f64; 2],
    /// Per member: largest distance to the target while the target crosses r3
    /// (`R3_CROSSING_S`), and the closest after it (m).
    lag_r3_m: [f64; 2],
    closest_after_r3_m: [f64; 2],
    /// Per member: exposure on the recorded samples (trapezoid, f in km⁻², t in s) over
    /// [`R3_CROSSING_S`.1, `CAP_S`) and [`CAP_S`, end], over the target path's exposure on the
    /// same samples over the whole flight (TELR units).
    telr_mid: [f64; 2],
    telr_late: [f64; 2],
}

/// [495 s, 650 s]: the target crosses the restricted region r3 (~495–615 s, the spec's map) and
/// the members detour around it.
const R3_CROSSING_S: (f64, f64) = (495.0, 650.0);
/// The target's speed law (8.10) reaches its 40 m/s cap at 900.05 s (the reference's derived
/// value): its acceleration jumps to 0 there.
const CAP_S: f64 = 900.0;
/// Link range (§8.2.2).
const LINK_M: f64 = 4000.0;

fn factor<'a>(d: sortie_engine::DecisionRef<'a>, k: &str) -> Option<std::borrow::Cow<'a, str>> {
    d.factors.get(k)
}

fn measure(f: &Flight) -> Outcome {
    let tgt = f.trajectory("convoy").unwrap();
    let mut o = Outcome {
        telr: [0.0; 2],
        length_m: [0.0; 2],
        worst_dist_m: [0.0; 2],
        mean_dist_m: [0.0; 2],
        lost_at_s: None,
        first_in_range_s: [None; 2],
        last_in_range_s: [None; 2],
        t_end_s: tgt.samples.last().unwrap().t_s,
        closing_tau_s: [None; 2],
        below_init: [0.0; 2],
        mean_f_min_per_km2: [0.0; 2],
        mean_d_min_m: [0.0; 2],
        mean_track_dist_m: [0.0; 2],
        pursuit_excess_mps: [0.0; 2],
        law_excess_mps: [0.0; 2],
        law_e_excess_mps: [0.0; 2],
        est_speed_excess_mps: [0.0; 2],
        final_radius_m: [0.0; 2],
        max_radius_m: [0.0; 2],
        above_init: [0.0; 2],
        enlarged_then_shrunk: [false; 2],
        min_sep_m: f64::INFINITY,
        min_sep_at_s: 0.0,
        sep_violated_at_s: None,
        team_last_in_range_s: None,
        relayed_last_s: [None; 2],
        est_err_end_m: [0.0; 2],
        lag_r3_m: [0.0; 2],
        closest_after_r3_m: [f64::INFINITY; 2],
        telr_mid: [0.0; 2],
        telr_late: [0.0; 2],
    };
    let trap = |tr: &sortie_engine::Trajectory, from: f64, to: f64| -> f64 {
        tr.samples
            .to_vec()
            .windows(2)
            .filter(|w| w[0].t_s >= from && w[0].t_s < to)
            .map(|w| 0.5 * (w[0].ptem_per_km2 + w[1].ptem_per_km2) * (w[1].t_s - w[0].t_s))
            .sum()
    };
    let tgt_exposure = trap(tgt, 0.0, f64::INFINITY);
    for (k, n) in NAMES.iter().enumerate() {
        let s = f.summaries.iter().find(|s| s.name == *n).unwrap();
        o.telr[k] = s.exposure / s.target_exposure.expect("tracks a target");
        o.length_m[k] = s.length_m;
        let tr = f.trajectory(n).unwrap();
        let (mut sum, mut cnt) = (0.0, 0.0);
        // ln d against t over [300 s, end], least squares.
        let (mut st, mut sl, mut stt, mut stl, mut sn) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (a, b) in tr.samples.iter().zip(&tgt.samples) {
            assert_eq!(a.t_s, b.t_s);
            let d = (a.x_m - b.x_m).hypot(a.y_m - b.y_m);
            if d <= SENSOR_M[k] {
                o.first_in_range_s[k].get_or_insert(a.t_s);
                o.last_in_range_s[k] = Some(a.t_s);
            }
            if a.t_s >= 300.0 {
                let l = d.ln();
                st += a.t_s;
                sl += l;
                stt += a.t_s * a.t_s;
                stl += a.t_s * l;
                sn += 1.0;
            }
            if a.t_s >= 300.0 {
                let d = (a.x_m - b.x_m).hypot(a.y_m - b.y_m);
                o.worst_dist_m[k] = o.worst_dist_m[k].max(d);
                sum += d;
                cnt += 1.0;
                if d > KEEP_M && o.lost_at_s.is_none_or(|t| a.t_s < t) {
                    o.lost_at_s = Some(a.t_s);
                }
            }
        }
        o.mean_dist_m[k] = sum / cnt;
        for (a, b) in tr.samples.iter().zip(&tgt.samples) {
            let d = (a.x_m - b.x_m).hypot(a.y_m - b.y_m);
            if a.t_s >= R3_CROSSING_S.0 && a.t_s <= R3_CROSSING_S.1 {
                o.lag_r3_m[k] = o.lag_r3_m[k].max(d);
            } else if a.t_s > R3_CROSSING_S.1 {
                o.closest_after_r3_m[k] = o.closest_after_r3_m[k].min(d);
            }
        }
        let last = tr.samples.last().unwrap();
        let tl = tgt.samples.last().unwrap();
        o.est_err_end_m[k] =
            (last.target_est_x_m.unwrap() - tl.x_m).hypot(last.target_est_y_m.unwrap() - tl.y_m);
        o.telr_mid[k] = trap(tr, R3_CROSSING_S.1, CAP_S) / tgt_exposure;
        o.telr_late[k] = trap(tr, CAP_S, f64::INFINITY) / tgt_exposure;
        let (mut tsum, mut tcnt, mut ex, mut law, mut ecnt) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut law_e, mut est_ex) = (0.0, 0.0);
        // The command in force at a sample: the last decision at or before it (positive times,
        // so the bits order as the numbers).
        let commands: std::collections::BTreeMap<u64, (f64, f64)> = tr
            .decisions
            .iter()
            .filter_map(|d| {
                let e: f64 = factor(d, "e_m")?.parse().ok()?;
                let v: f64 = factor(d, "V_des_mps")?.parse().ok()?;
                Some((d.t_s.to_bits(), (e, v)))
            })
            .collect();
        let plan = base();
        let gains = match &plan
            .vehicles
            .iter()
            .find(|v| v.name == *n)
            .unwrap()
            .guidance
        {
            sortie_engine::plan::Guidance::Gradient(g) => g.tracker.clone(),
            _ => panic!("gradient"),
        };
        for (i, (a, b)) in tr.samples.iter().zip(&tgt.samples).enumerate() {
            if a.t_s < 300.0 {
                continue;
            }
            let path = &tgt.samples.to_vec()[..=i];
            let dseg = path
                .windows(2)
                .map(|w| {
                    let (p, q) = ([w[0].x_m, w[0].y_m], [w[1].x_m, w[1].y_m]);
                    let v = [q[0] - p[0], q[1] - p[1]];
                    let vv = v[0] * v[0] + v[1] * v[1];
                    let u = if vv > 0.0 {
                        (((a.x_m - p[0]) * v[0] + (a.y_m - p[1]) * v[1]) / vv).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    (a.x_m - p[0] - u * v[0]).hypot(a.y_m - p[1] - u * v[1])
                })
                .fold(f64::INFINITY, f64::min);
            tsum += dseg;
            tcnt += 1.0;
            if a.state == Some("state-1") {
                let d = (a.x_m - b.x_m).hypot(a.y_m - b.y_m);
                let (_, &(e, v_des)) = commands.range(..=a.t_s.to_bits()).next_back().unwrap();
                let g = 2.0;
                ex += a.speed_mps - b.speed_mps;
                law += gains.k_e * d / (gains.k_s * plan.step_s);
                law_e += gains.k_e * e / (gains.k_s * plan.step_s);
                let v_hat = a.speed_mps
                    + (v_des - a.speed_mps - g * gains.k_e * e / plan.step_s) / (g * gains.k_s);
                est_ex += v_hat - b.speed_mps;
                ecnt += 1.0;
            }
        }
        o.mean_track_dist_m[k] = tsum / tcnt;
        o.pursuit_excess_mps[k] = ex / ecnt;
        o.law_excess_mps[k] = law / ecnt;
        o.law_e_excess_mps[k] = law_e / ecnt;
        o.est_speed_excess_mps[k] = est_ex / ecnt;
        let slope = (sn * stl - st * sl) / (sn * stt - st * st);
        o.closing_tau_s[k] = (slope < 0.0).then(|| -1.0 / slope);
        let f_min: Vec<f64> = tr
            .decisions
            .iter()
            .filter_map(|d| factor(d, "f_min_per_km2"))
            .map(|v| v.split(',').nth(k).unwrap().parse().unwrap())
            .collect();
        o.mean_f_min_per_km2[k] = f_min.iter().sum::<f64>() / f_min.len() as f64;
        let d_min: Vec<f64> = tr
            .decisions
            .iter()
            .filter_map(|d| factor(d, "d_min_m"))
            .map(|v| v.split(',').nth(k).unwrap().parse().unwrap())
            .collect();
        o.mean_d_min_m[k] = d_min.iter().sum::<f64>() / d_min.len() as f64;
        let radii: Vec<f64> = tr
            .decisions
            .iter()
            .filter_map(|d| factor(d, "r_p_m"))
            .map(|v| v.split(',').nth(k).unwrap().parse().unwrap())
            .collect();
        o.final_radius_m[k] = *radii.last().unwrap();
        o.max_radius_m[k] = radii.iter().copied().fold(0.0, f64::max);
        o.above_init[k] =
            radii.iter().filter(|&&r| r > R_INIT + 1e-6).count() as f64 / radii.len() as f64;
        o.below_init[k] =
            radii.iter().filter(|&&r| r < R_INIT - 1e-6).count() as f64 / radii.len() as f64;
        let first_above = radii.iter().position(|&r| r > R_INIT + 1e-6);
        o.enlarged_then_shrunk[k] =
            first_above.is_some_and(|i| radii[i..].iter().any(|&r| r <= R_INIT));
    }
    let h = f.trajectory("hawk").unwrap();
    let k = f.trajectory("kite").unwrap();
    for (a, b) in h.samples.iter().zip(&k.samples) {
        let d = (a.x_m - b.x_m).hypot(a.y_m - b.y_m);
        if d < o.min_sep_m {
            o.min_sep_m = d;
            o.min_sep_at_s = a.t_s;
        }
        if d < R_CA && o.sep_violated_at_s.is_none() {
            o.sep_violated_at_s = Some(a.t_s);
        }
    }
    for ((a, b), t) in h.samples.iter().zip(&k.samples).zip(&tgt.samples) {
        let own = [
            (a.x_m - t.x_m).hypot(a.y_m - t.y_m) <= SENSOR_M[0],
            (b.x_m - t.x_m).hypot(b.y_m - t.y_m) <= SENSOR_M[1],
        ];
        let linked = (a.x_m - b.x_m).hypot(a.y_m - b.y_m) <= LINK_M;
        if own[0] || own[1] {
            o.team_last_in_range_s = Some(t.t_s);
        }
        for m in 0..2 {
            if own[m] || (linked && own[1 - m]) {
                o.relayed_last_s[m] = Some(t.t_s);
            }
        }
    }
    o
}

/// Whether member `k` "keeps the target to the end": the target is inside its own sensor range
/// at some instant of the flight's last `LOST_S` (a member that never had it in range does not).
fn keeps(o: &Outcome, k: usize) -> bool {
    o.last_in_range_s[k].is_some_and(|t| t >= o.t_end_s - LOST_S)
}

/// The same with relayed measurements counted (`Outcome::relayed_last_s`): the source's
/// mechanism, "through communication, the other UAV, while flying in a distance to the target
/// …, is provided with target measurements" (§8.2.2).
fn keeps_relayed(o: &Outcome, k: usize) -> bool {
    o.relayed_last_s[k].is_some_and(|t| t >= o.t_end_s - LOST_S)
}

/// §8.1.3's "instantaneously and very rarely", measured at the instants themselves: along a
/// flight with the subset, at every update of each member, its own disk (centre and radius as
/// recorded) is minimised again on the member's own map (the base map plus the §8.1.4 term at
/// the other member's sampled position) twice — on the 3σ subset at the member's position and
/// on the whole map — and the two r_min compared.
#[derive(Debug, Clone)]
struct SubsetInstants {
    updates: usize,
    /// Updates where the two r_min are more than `small disk` apart.
    differ: usize,
    /// The longest run of consecutive differing updates of one member.
    longest_run: usize,
    /// Updates where the subset's waypoint is more exposed on the whole map than the whole
    /// map's own r_min by more than 1 % of fr.
    differ_f: usize,
    longest_run_f: usize,
    /// Largest distance between the recorded r_min and the re-evaluated subset r_min (m): the
    /// reconstruction's check.
    replay_err_m: f64,
    /// The disk's reach from the member (distance from the member to the disk's far edge,
    /// |c − r_u| + r_p), averaged over the updates where the waypoints differ by > 1 % of fr,
    /// and over all updates (m).
    reach_differ_m: f64,
    reach_all_m: f64,
}

fn subset_instants(p: &Plan, f: &Flight) -> SubsetInstants {
    use sortie_engine::plan::{MeanLaw, collision_sigma_m};
    use sortie_engine::teams::coop::evaluate_disk;
    use sortie_engine::{LocalSubset, Ptem};
    let TeamKind::CoopTracking(ct) = &p.teams[0].kind else {
        panic!("coop team")
    };
    let col = p.map.collision.as_ref().expect("collision radius");
    let sigma = collision_sigma_m(p.map.fr_per_m2, col.radius_m, col.form).unwrap();
    let pt = |s: &str| -> [f64; 2] {
        let (x, y) = s.split_once(';').unwrap();
        [x.parse().unwrap(), y.parse().unwrap()]
    };
    let mut out = SubsetInstants {
        updates: 0,
        differ: 0,
        longest_run: 0,
        differ_f: 0,
        longest_run_f: 0,
        replay_err_m: 0.0,
        reach_differ_m: 0.0,
        reach_all_m: 0.0,
    };
    for (k, n) in NAMES.iter().enumerate() {
        let me = f.trajectory(n).unwrap();
        let other = f.trajectory(NAMES[1 - k]).unwrap();
        let mut run = 0;
        let mut run_f = 0;
        for d in &me.decisions {
            let (Some(c), Some(r), Some(m)) = (
                factor(d, "disk_centre_m"),
                factor(d, "r_p_m"),
                factor(d, "r_min_m"),
            ) else {
                continue;
            };
            let c: Vec<[f64; 2]> = c.split(',').map(pt).collect();
            let r: Vec<f64> = r.split(',').map(|v| v.parse().unwrap()).collect();
            let recorded = pt(m.split(',').nth(k).unwrap());
            // r_t from the two centres: c_1 = r_t + (r_1 − a_1) e_f, c_2 = r_t − (r_2 − a_2) e_f.
            let a = ct.members[0].overlap_m;
            let (dx, dy) = (c[0][0] - c[1][0], c[0][1] - c[1][1]);
            let len = dx.hypot(dy);
            let r_t = if len > 1e-6 {
                [
                    c[0][0] - (r[0] - a) * dx / len,
                    c[0][1] - (r[0] - a) * dy / len,
                ]
            } else {
                c[0]
            };
            let pos = |tr: &sortie_engine::Trajectory| {
                let s = tr.samples.iter().find(|s| s.t_s == d.t_s).unwrap();
                [s.x_m, s.y_m]
            };
            let mut map = Ptem::new(&p.map);
            map.push_circular(MeanLaw::Fixed { at_m: pos(other) }, sigma);
            let whole = map.snapshot(d.t_s);
            let full = evaluate_disk(&whole, c[k], r[k], r_t).r_min;
            let sub = LocalSubset::new(&map, d.t_s, 3.0).snapshot_at(pos(me));
            let sub = evaluate_disk(&sub, c[k], r[k], r_t).r_min;
            out.replay_err_m = out
                .replay_err_m
                .max((sub[0] - recorded[0]).hypot(sub[1] - recorded[1]));
            out.updates += 1;
            let me_at = pos(me);
            let reach = (c[k][0] - me_at[0]).hypot(c[k][1] - me_at[1]) + r[k];
            out.reach_all_m += reach;
            if (sub[0] - full[0]).hypot(sub[1] - full[1]) > ct.small_disk_m {
                out.differ += 1;
                run += 1;
                out.longest_run = out.longest_run.max(run);
            } else {
                run = 0;
            }
            if whole.value(sub) - whole.value(full) > 0.01 * p.map.fr_per_m2 {
                out.differ_f += 1;
                out.reach_differ_m += reach;
                run_f += 1;
                out.longest_run_f = out.longest_run_f.max(run_f);
            } else {
                run_f = 0;
            }
        }
    }
    out.reach_all_m /= out.updates.max(1) as f64;
    out.reach_differ_m /= out.differ_f.max(1) as f64;
    out
}

fn total(o: &Outcome) -> f64 {
    o.telr[0] + o.telr[1]
}

/// The record of the search that chose the specs' map (`tests/regressions/ch8_map_search.py`,
/// test-only: it flies `sortie run` on the two specs with the Gaussians replaced, every flight of
/// this file's sweep but the `pdf subset off` one, and scores claims 33–40 with this file's
/// criteria).
const MAP_SEARCH: &str = "two searches of 2026-12-25 (tests/regressions/ch8_map_search.py, α re-derived by its rule on every design). The first (release `sortie` of main 4b77a06): 29 designs flown, up to 8 flights each behind gates (centred and side-by-side, then K_tc 0 and 0.5, then 0.25, 0.4, 0.7 and 1) — the map before it, 12 perpendicular shifts of the crossed regions r1, r3 and r6 (±0.8–1.8 km, alone or in pairs) and 16 hill-climb steps (1–3 Gaussians, mostly of the 9 within 6 km of the track, moved by N(0, 0.5–1 km), sigmas by about ±12 %, the larger sigma kept ≥ 1.2 km); 15 admissible (claims 35, 37 and 39 held, no member sample in A3, r_ca kept, the target through exactly three restricted regions), 2 of them adding claims 33 and 34 (that map: on it K_tc 0.25 no longer rose to 1.024). The tie fix of `teams::coop::evaluate_disk` then changed the flights (an all-but-empty disk steers at r_t, no longer at a point its underflowed tails picked): α's rule gave 4.4e-12 on that map (3.0e-12 before) and the total rose from K_tc 0.5 to 0.7 (0.756 → 0.766), so claim 34 was lost. The second search (the branch's release `sortie` with the fix, two hill-climb chains from that map, steps of scale 1 and 0.6; scored on 36, 38 in both readings — own sensor range and with relayed measurements — and 40, with 33, 34, 35, 37, 39 and the same gates required for admissibility): 100 designs flown (54 + 46, the start in each), 45 admissible, none holding 36, 38 (either reading) or 40; 24 failed claim 35 or A3, 16 claim 37, 39, A3 or r_ca, 4 the three crossings, 11 (the start in both chains among them) claim 33 or 34. Closest to 36: the totals at K_tc 0.4–0.7 stayed at least 0.045 above the lower non-cooperative total; closest to 38 in the own-range reading: at most 2 of the 6 cooperative flights with both members in range at the end (hawk's closest approach over the last 100 s up to 3.9–4.5 km in the others), and with centred disks hawk kept it in all 45; in the relayed reading every cooperative flight kept both in some designs, but no admissible design lost one member in either non-cooperative case (kite stays within the link). The specs' map until `ROBUST_SEARCH` (chain 1, step 10: r4, r5, r7 and g8 moved, r7 to the track's far end; α 4.2e-12) was the highest-scored admissible design whose total also falls at every step of docs/tables.md's K_tc grid (0, 0.25, 0.5, 0.75, 1), each admissible design flown once more at K_tc 0.75: the 13 scored higher all rose from 0.7 to 0.75 (chain 1's best, where K_tc 0.7 beat both non-cooperative cases by 0.001: 0.672 → 0.714). Claim 42 is not scored by the search (its verdict needs this file's per-update replay)";

/// The search over sensor-noise seeds that chose today's map (claims 34, 35 and 37 had held at
/// the spec's seed only, each at 3 of `NOISE_SEEDS`).
const ROBUST_SEARCH: &str = "the search over sensor-noise seeds of 2026-12-25 (tests/regressions/ch8_robust_search.py, release `sortie` of main ed4b596, α re-derived by its rule on every design): each design flown at the spec's seed (8) and at the held-out seeds 101–106 (disjoint from the seeds 11–20 that judge the rows, so that the search does not select the realizations it is judged on), 8 flights per seed, with this file's rules of claims 33, 34, 35, 37 and 39 at each seed; a claim robust when it holds at the spec's seed and at 4 or more of the 6. On the map before it 34, 35 and 37 held at 1, 5 and 1 of the 6. Claim 37 failed where kite, 0.3 km from the target as it entered r1 (~150 s), was sent by State 9 towards ψ_min almost behind it, turned left (the V_AHR edge nearest ψ_min, §7.1.3) and rounded r1 on its far side in State 7, beyond 2.5 km of the target from ~205 s at (2, −10.6) km (seeds 101, 102 and 104–106) and never back in its 1.5 km range; hawk, 4.1 km behind from the start, could not make that up (claim 37's speed law). Two hill-climb chains that kept ch8_map_search.py's admissibility at the spec's seed as a gate (12 and 39 designs, the second from the first's best) never held 37 at more than 1 of 6. A third chain (58 designs, from the first chain's best; the spec's seed scored as one more seed, no longer a gate) found 10 designs that kept every flight clean at every seed (no member sample in A3, r_ca kept) with 33 and 39 robust; the specs' map (step 54) is the first of them on which 34, 35 and 37 are robust too (34: 6 of 6, 35: 6 of 6, 37: 5 of 6; 33: 6, 39: 5). It moved r1, r2, r3, r4, r6, r7, g8, g14 and g17: r1 is now 2.8 km beside the track, not crossed, and the target's third restricted region is g17, entered at ~1047 s and still inside it at the end (1100 s); α 3.3e-12";

/// The cooperative K_tc sweep (the source sweeps 0, 0.1, …, 1; six points here, including
/// docs/tables.md's 0.25, where the total exceeds 1; three above 0.3; 0.5 is the spec's).
const K_TC: [f64; 6] = [0.0, 0.25, 0.4, 0.5, 0.7, 1.0];
/// The spec's K_tc (`specs/ch8-coop.mission`).
const SPEC: usize = 3;
/// The factor on the spec's α of the second cooperative sweep (claims 36 and 39): α is not
/// given (Z-14) and is the one scale of (8.1)'s trade between exposure and distance.
const ALPHA_SCALE: f64 = 0.25;

struct Sweep {
    coop: Vec<Outcome>,
    /// The cooperative sweep again with α × [`ALPHA_SCALE`].
    scaled_alpha: Vec<Outcome>,
    centred: Outcome,
    side: Outcome,
    /// The spec's K_tc with the §8.1.3 subset switched off (`pdf subset off`).
    no_subset: Outcome,
    /// K_tc 0 with both members' estimator replaced by the true target state (claim 37's
    /// control: the speed law with an exact estimate).
    truth_k0: Outcome,
    /// The subset-on and -off flights' largest distance between the same member's positions.
    subset_divergence_m: f64,
    /// The spec's flight replayed at every update with and without the subset.
    instants: SubsetInstants,
    /// Centred and side-by-side with every member's link removed (no measurement sharing): the
    /// reading of the non-cooperative cases as "without any cooperation between them" (§8.2.2,
    /// §10.1 counts the cooperative estimation as a contribution of cooperation).
    no_link: [Outcome; 2],
}

fn sweep() -> &'static Sweep {
    static S: OnceLock<Sweep> = OnceLock::new();
    S.get_or_init(|| {
        let mut plans: Vec<Plan> = K_TC
            .iter()
            .map(|&k| with(CoopMode::Cooperative, k, true))
            .collect();
        plans.push(with(CoopMode::Centred, K_TC[SPEC], true));
        plans.push(with(CoopMode::SideBySide, K_TC[SPEC], true));
        plans.push(with(CoopMode::Cooperative, K_TC[SPEC], false));
        let mut truth = with(CoopMode::Cooperative, K_TC[0], true);
        for v in &mut truth.vehicles {
            v.estimator = sortie_engine::plan::Estimator::Truth;
        }
        plans.push(truth);
        for m in [CoopMode::Centred, CoopMode::SideBySide] {
            let mut p = with(m, K_TC[SPEC], true);
            for v in &mut p.vehicles {
                v.link = None;
            }
            plans.push(p);
        }
        for &k in &K_TC {
            let mut p = with(CoopMode::Cooperative, k, true);
            let TeamKind::CoopTracking(ct) = &mut p.teams[0].kind else {
                panic!("coop team")
            };
            ct.alpha *= ALPHA_SCALE;
            plans.push(p);
        }
        let flights: Vec<Flight> = std::thread::scope(|s| {
            let hs: Vec<_> = plans
                .iter()
                .map(|p| s.spawn(move || fly(p).expect("flies")))
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let outs: Vec<Outcome> = flights.iter().map(measure).collect();
        let label = |i: usize| match i {
            0..6 => format!("cooperative K_tc {}", K_TC[i]),
            6 => "centred".into(),
            7 => "side-by-side".into(),
            8 => format!("cooperative K_tc {} pdf subset off", K_TC[SPEC]),
            9 => format!("cooperative K_tc {} truth estimates", K_TC[0]),
            10 => "centred, no link".into(),
            11 => "side-by-side, no link".into(),
            _ => format!("cooperative K_tc {}, alpha x {ALPHA_SCALE}", K_TC[i - 12]),
        };
        for (i, o) in outs.iter().enumerate() {
            eprintln!("{}: total TELR {:.4} {o:?}", label(i), total(o));
        }
        let mut div: f64 = 0.0;
        for n in NAMES {
            let a = flights[SPEC].trajectory(n).unwrap();
            let b = flights[8].trajectory(n).unwrap();
            for (p, q) in a.samples.iter().zip(&b.samples) {
                div = div.max((p.x_m - q.x_m).hypot(p.y_m - q.y_m));
            }
        }
        let instants = subset_instants(&plans[SPEC], &flights[SPEC]);
        eprintln!("subset instants: {instants:?}");
        Sweep {
            instants,
            coop: outs[0..6].to_vec(),
            scaled_alpha: outs[12..18].to_vec(),
            no_link: [outs[10].clone(), outs[11].clone()],
            centred: outs[6].clone(),
            side: outs[7].clone(),
            no_subset: outs[8].clone(),
            truth_k0: outs[9].clone(),
            subset_divergence_m: div,
        }
    })
}

fn totals(s: &Sweep) -> String {
    totals_of(&s.coop)
}

fn totals_of(sweep: &[Outcome]) -> String {
    K_TC.iter()
        .zip(sweep)
        .map(|(k, o)| format!("{k}: {:.3}", total(o)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Claim 39's rule: a radius goes above 1.1 km and back, each above it on under half of its
/// updates.
fn holds_39(o: &Outcome) -> bool {
    o.enlarged_then_shrunk.iter().any(|&b| b) && o.above_init.iter().all(|&a| a < 0.5)
}

/// Claims 33–40, the rows that the sweep's flights decide.
const SEED_IDS: [&str; 8] = ["33", "34", "35", "36", "37", "38", "39", "40"];

/// Claims 33–40 by their rows' rules on one set of flights: the cooperative sweep over `K_TC`,
/// centred and side-by-side.
fn claims_of(coop: &[Outcome], centred: &Outcome, side: &Outcome) -> [bool; 8] {
    let k0 = &coop[0];
    let c = &coop[SPEC];
    let one_keeps = |o: &Outcome| (0..2).filter(|&m| keeps(o, m)).count() == 1;
    [
        coop.iter().chain([centred, side]).all(|o| total(o) < 1.0),
        coop.windows(2).all(|w| total(&w[0]) > total(&w[1])),
        total(centred) > total(side),
        K_TC.iter()
            .zip(coop)
            .all(|(k, o)| *k <= 0.3 || (total(o) < total(centred) && total(o) < total(side))),
        k0.final_radius_m.iter().all(|&r| r <= R_MIN + 1e-6)
            && k0.mean_track_dist_m.iter().all(|&d| d < 2.0 * R_CA)
            && k0.sep_violated_at_s.is_none(),
        coop.iter().all(|o| (0..2).all(|m| keeps(o, m))) && one_keeps(centred) && one_keeps(side),
        holds_39(c),
        [centred, side]
            .iter()
            .all(|n| len(c) < len(n) && total(c) < total(n)),
    ]
}

/// The other sensor-noise seeds (the mission seed; the map and every parameter the spec's) the
/// flights of claims 33–40 are flown again with. The map was searched at the spec's seed
/// (`MAP_SEARCH`), so a claim that holds there may be that noise realization's: a row is
/// "reproduced" only if its rule holds at the spec's seed and at `SEEDS_NEEDED` or more of
/// these. Ten seeds (80 flights) keep the test within CI's budget; they start above the spec's
/// own seed (8).
const NOISE_SEEDS: std::ops::RangeInclusive<u64> = 11..=20;
/// Half of `NOISE_SEEDS`.
const SEEDS_NEEDED: usize = fidelity::half_of(&NOISE_SEEDS);

/// Per seed of `NOISE_SEEDS`, claims 33–40 by their rows' rules.
fn seed_claims() -> &'static Vec<[bool; 8]> {
    static C: OnceLock<Vec<[bool; 8]>> = OnceLock::new();
    C.get_or_init(|| {
        let mut plans: Vec<Plan> = vec![];
        for seed in NOISE_SEEDS {
            for &k in &K_TC {
                plans.push(with(CoopMode::Cooperative, k, true));
            }
            plans.push(with(CoopMode::Centred, K_TC[SPEC], true));
            plans.push(with(CoopMode::SideBySide, K_TC[SPEC], true));
            for p in plans.iter_mut().rev().take(K_TC.len() + 2) {
                p.seed = seed;
            }
        }
        let outs = workers::on_two_workers(&plans, |p| measure(&fly(p).expect("flies")));
        outs.chunks(K_TC.len() + 2)
            .map(|f| claims_of(&f[..K_TC.len()], &f[K_TC.len()], &f[K_TC.len() + 1]))
            .collect()
    })
}

/// For each of claims 33–40, at how many of `NOISE_SEEDS` its rule holds.
fn seed_counts() -> [usize; 8] {
    let mut n = [0; 8];
    for c in seed_claims() {
        for (k, ok) in c.iter().enumerate() {
            n[k] += *ok as usize;
        }
    }
    n
}

/// Claims 33–40 over other sensor-noise seeds, as measured on the map of `ROBUST_SEARCH`:
/// claims 33 (every total below 1), 35 (centred above side-by-side), 37 (K_dc = 1 on the track,
/// apart) and 39 (the disks grow only temporarily) hold at every one of them, 34 (the total falls
/// at every K_tc step) at half; 36, 38 and 40 at none (`MEASURED_ROBUST`). A change that makes
/// one of them robust (or breaks one) fails here.
#[test]
fn verdicts_over_noise_seeds_measured() {
    let n = seed_counts();
    let s = sweep();
    let spec = claims_of(&s.coop, &s.centred, &s.side);
    eprintln!("claims 33–40 at the spec's seed {spec:?}, over the noise seeds {n:?}");
    for (k, id) in SEED_IDS.iter().enumerate() {
        assert_eq!(
            n[k] >= SEEDS_NEEDED,
            MEASURED_ROBUST.contains(id),
            "claim {id}: {} of {}",
            n[k],
            NOISE_SEEDS.clone().count()
        );
    }
}

/// The claims of `SEED_IDS` whose rule holds at `SEEDS_NEEDED` or more noise seeds, as measured.
const MEASURED_ROBUST: [&str; 5] = ["33", "34", "35", "37", "39"];

// ------------------------------------------------------------------------------------ claims
//
// Measured (α = 3.3e-12, a_j = 5 m, K_e = 0.0004; numbers printed with `--nocapture`): total
// TELR cooperative K_tc 0 / 0.25 / 0.4 / 0.5 / 0.7 / 1 = 0.772 / 0.714 / 0.639 / 0.616 / 0.556 /
// 0.500; centred 0.607, side-by-side 0.559; without the 3σ subset (K_tc 0.5) 0.697.

/// The pair's total TELR per K_tc of `K_TC`, and of centred and side-by-side, to 3 decimals:
/// the one table the spec headers and `docs/fidelity.md` are checked against.
const MEASURED_TOTAL: [f64; 6] = [0.772, 0.714, 0.639, 0.616, 0.556, 0.500];
const MEASURED_CENTRED: f64 = 0.607;
const MEASURED_SIDE: f64 = 0.559;

fn r3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// The measured totals are the table's (a stale table fails here, and with it the headers).
#[test]
fn measured_totals_are_the_tables() {
    let s = sweep();
    for (i, o) in s.coop.iter().enumerate() {
        if MEASURED_TOTAL[i] > 0.0 {
            assert_eq!(r3(total(o)), MEASURED_TOTAL[i], "K_tc {}", K_TC[i]);
        }
    }
    assert_eq!(r3(total(&s.centred)), MEASURED_CENTRED);
    assert_eq!(r3(total(&s.side)), MEASURED_SIDE);
}

/// K_tc values at which the pair was measured closer than r_ca (the §8.1.4 terms act through
/// the Ch. 7 restricted-area rules, which keep out of an A3 region reactively, not with a
/// guarantee): a K_tc listed here must still violate, any other must keep r_ca.
const SEPARATION_BELOW_R_CA: [f64; 0] = [];

/// Claim 37 (and bug (a) of the 3σ subset): the §8.1.4 collision terms keep the pair r_ca
/// apart with K_dc = 1, and at the spec's K_tc. Before the collision terms were exempted from
/// the §8.1.3 subset, K_tc 0.5 came within 9 m at 881 s.
#[test]
fn collision_radius_is_kept_when_cooperating() {
    for (k, o) in K_TC.iter().zip(&sweep().coop) {
        if SEPARATION_BELOW_R_CA.contains(k) {
            assert!(
                o.min_sep_m < R_CA && o.min_sep_m > 0.5 * R_CA,
                "K_tc {k}: {o:?}"
            );
        } else {
            assert!(
                o.sep_violated_at_s.is_none(),
                "K_tc {k}: {:.0} m at {} s",
                o.min_sep_m,
                o.min_sep_at_s
            );
        }
    }
}

/// Claim 37: K_dc = 1 (K_tc = 0) drives both radii to the minimum (5 m), and "the UAVs fly on
/// the trajectory of the target": over [300 s, end] both fly within 2 r_ca of the target's path
/// on average — both reproduced. Measured beside it: they fly it behind the target, trailing by
/// more than 2 r_ca on average (hawk 2.4 km, kite 0.8 km). The bound is 2 r_ca, not the 1 km of
/// an earlier map, for a measured reason: kite's gap over [300 s, end] is what the r3 detour
/// leaves (its largest distance while the target crosses r3: 917 m at K_tc 0 here, 2099 m on
/// that map, where r3 was crossed nearer its mean; mean gap 827 m against 1121 m).
/// The cause of the trailing, measured: in LOS pursuit (State 1) each closes in only at the
/// speed excess the Ch. 7 speed law (7.28) allows, whose fixed point (v_des = v_u) is v_u − V̂_t
/// = k_e·e / (k_s·t_s) (oracle: the law written out here; with the source's k_e 0.0004, k_s 0.5,
/// t_s 3 s, 0.27 m/s per km of gap), plus what the member's estimate V̂_t of the target's speed
/// exceeds the true V_t: with the §5.2 estimator that is +0.65 / +0.58 m/s on average (V̂_t
/// solved from the recorded command; not the noise's magnitude bias: V̂_t − V_t has a spread of
/// 1.3 m/s, which would bias |v̂| by only ~0.03 m/s). That bias is why the flown excess was only
/// "within 5×" of the law at the true gap d (kite 4×: at its 0.66 km State-1 gap the law gives
/// 0.18 m/s; the ratio is about 1 + bias / law, so it grows as the gap shrinks — 2.7× at 1.1 km
/// on the earlier map). The control, the same flight with the truth estimator: V̂_t − V_t is 0
/// to 1e-8 m/s (the reconstruction checked), and kite, without the bias, trails by 3.5 km. The
/// bound now: the flown excess lies within `LAG_MPS` below the law's fixed point at e plus the
/// estimate's speed excess, in both flights (e − d ≈ +0.1 km: the waypoint is the predicted
/// target point). At the flown excess the mean gap would take longer than the rest of the
/// flight (800 s) to close.
/// How far the flown speed excess may fall below the law's fixed point (claim 37): the speed
/// reaches each command one update late while the command rises with the accelerating target
/// (0.06 m/s per update until 900 s) and with the gap, and the turn limits clip a few commands;
/// measured 0.07–0.08 m/s with the spec's estimator, 0.17–0.29 m/s with the truth estimator.
const LAG_MPS: f64 = 0.4;

#[test]
fn k_dc_one_drives_both_radii_to_the_minimum() {
    let o = &sweep().coop[0];
    assert!(
        o.final_radius_m.iter().all(|&r| r <= R_MIN + 1e-6),
        "{:?}",
        o.final_radius_m
    );
    assert!(
        o.mean_dist_m.iter().all(|&d| d > 2.0 * R_CA),
        "{:?}",
        o.mean_dist_m
    );
    assert!(
        o.mean_track_dist_m.iter().all(|&d| d < 2.0 * R_CA),
        "{:?}",
        o.mean_track_dist_m
    );
    let truth = &sweep().truth_k0;
    for (k, name) in NAMES.iter().enumerate() {
        for (what, f) in [("spec's estimator", o), ("truth estimator", truth)] {
            // The law's fixed point at e with the estimate's speed, less what the speed lags.
            let fixed_point = f.law_e_excess_mps[k] + f.est_speed_excess_mps[k];
            let flown = f.pursuit_excess_mps[k];
            assert!(
                flown <= fixed_point + 0.01 && flown >= fixed_point - LAG_MPS,
                "{name} ({what}): flown {flown} estimate's speed excess {} law at d {} at e {}",
                f.est_speed_excess_mps[k],
                f.law_excess_mps[k],
                f.law_e_excess_mps[k]
            );
        }
        // The estimate's speed excess is the spec flight's extra closing; exact estimates have
        // none (the reconstruction of V̂_t from the command checked).
        assert!(o.est_speed_excess_mps[k] > 0.3, "{o:?}");
        assert!(truth.est_speed_excess_mps[k].abs() < 0.01, "{truth:?}");
        assert!(
            o.mean_dist_m[k] / o.pursuit_excess_mps[k] > o.t_end_s - 300.0,
            "{name}: gap {} m at {} m/s",
            o.mean_dist_m[k],
            o.pursuit_excess_mps[k]
        );
    }
    // A smaller K_dc pursues from farther (§8.2.2): K_tc = 1 is farther from the path.
    let far = &sweep().coop[5];
    assert!((0..2).all(|k| far.mean_track_dist_m[k] > o.mean_track_dist_m[k]));
}

/// The cases whose pair total TELR is 1 or more: cooperative K_tc values, then "centred",
/// "side-by-side".
fn at_or_above_one(s: &Sweep) -> Vec<String> {
    let mut v: Vec<String> = K_TC
        .iter()
        .zip(&s.coop)
        .filter(|(_, o)| total(o) >= 1.0)
        .map(|(k, _)| format!("K_tc {k}"))
        .collect();
    for (name, o) in [("centred", &s.centred), ("side-by-side", &s.side)] {
        if total(o) >= 1.0 {
            v.push(name.into());
        }
    }
    v
}

/// Claim 33: the pair's total TELR is below 1 in every case (every K_tc of the sweep, centred
/// and side-by-side). On the previous map K_tc 0.25 was at 1.024: kite, detoured around r3,
/// never measured the target again (`MAP_SEARCH`).
#[test]
fn total_telr_below_one() {
    let s = sweep();
    assert!(at_or_above_one(s).is_empty(), "{}", totals(s));
}

/// The steps of the K_tc sweep at which the cooperative total TELR rises (K_tc before, after).
fn rises(s: &Sweep) -> Vec<(f64, f64)> {
    K_TC.windows(2)
        .zip(s.coop.windows(2))
        .filter(|(_, w)| total(&w[1]) >= total(&w[0]))
        .map(|(k, _)| (k[0], k[1]))
        .collect()
}

/// Claim 34: the cooperative total TELR decreases as K_tc increases, at every step of the sweep.
/// On the previous map it rose at (0, 0.25) and (0.4, 0.5) (`MAP_SEARCH`).
#[test]
fn telr_decreases_with_k_tc() {
    let s = sweep();
    assert!(rises(s).is_empty(), "{}", totals(s));
}

/// The smallest K_tc of the sweep whose cooperative total beats both non-cooperative cases.
fn crossover(s: &Sweep) -> Option<f64> {
    K_TC.iter()
        .zip(&s.coop)
        .find(|(_, o)| total(o) < total(&s.centred) && total(o) < total(&s.side))
        .map(|(k, _)| *k)
}

/// The smallest K_tc of the sweep whose cooperative total beats both non-cooperative cases, as
/// measured on the designed map.
const MEASURED_CROSSOVER: Option<f64> = Some(0.7);

/// Claim 36: with K_tc > 0.3 the cooperative total TELR is below both non-cooperative cases.
/// Measured (`MEASURED_CROSSOVER`): only K_tc 0.7 and 1 are below both; at 0.4 and 0.5 hawk's
/// disk stays below the fixed 1.1 km on nearly every update, nearer the target's exposure
/// (docs/fidelity.md, row 36).
#[test]
fn cooperative_beats_both_non_cooperative_modes_measured() {
    let s = sweep();
    assert_eq!(crossover(s), MEASURED_CROSSOVER, "{}", totals(s));
}

/// Claim 35: centred disks (i) have a higher total TELR than side-by-side disks (ii).
#[test]
fn centred_above_side_by_side() {
    let s = sweep();
    assert!(
        total(&s.centred) > total(&s.side),
        "{} vs {}",
        total(&s.centred),
        total(&s.side)
    );
}

/// Per flight (cooperative K_tc of `K_TC`, then centred, side-by-side), whether hawk and kite
/// keep the target to the end (`keeps`), as measured.
const MEASURED_KEEPS: [[bool; 2]; 8] = [
    [false, true],
    [false, true],
    [false, true],
    [false, true],
    [false, true],
    [false, true],
    [true, true],
    [false, false],
];

/// Claim 38, in the source's wording: in every cooperative case both UAVs keep the target to
/// the end; in both non-cooperative cases one "loses the target permanently by the end of the
/// simulation" because "the target goes beyond the sensor ranges" — here: a member keeps it
/// when the target is inside its own sensor range (2 km / 1.5 km) at some instant of the last
/// `LOST_S` (`keeps`). Measured (`MEASURED_KEEPS`): kite keeps it in every cooperative flight
/// and with centred disks, and loses it with side-by-side disks; hawk, 4.1 km from the target at
/// the start, never has it in range in a cooperative flight and keeps it with centred disks (so
/// no non-cooperative case has exactly one member keeping it: centred both, side-by-side
/// neither): with K_e = 0.0004 the Ch. 7 speed law (7.28) closes a gap at 2 K_e d / t_s
/// (0.27 m/s per km), so the start's gap is rarely made up.
#[test]
fn keeping_the_target_measured() {
    let s = sweep();
    let flights: Vec<&Outcome> = s.coop.iter().chain([&s.centred, &s.side]).collect();
    for (i, o) in flights.iter().enumerate() {
        let k = [keeps(o, 0), keeps(o, 1)];
        assert_eq!(k, MEASURED_KEEPS[i], "flight {i}: {:?}", o.last_in_range_s);
    }
}

/// Per flight (cooperative K_tc of `K_TC`, then centred, side-by-side), whether hawk and kite
/// keep the target to the end with relayed measurements counted (`keeps_relayed`), as measured.
const MEASURED_KEEPS_RELAYED: [[bool; 2]; 8] = [
    [true, true],
    [true, true],
    [true, true],
    [true, true],
    [false, true],
    [false, true],
    [true, true],
    [false, false],
];

/// Claim 38 read with the source's mechanism (relayed measurements count, `keeps_relayed`):
/// measured (`MEASURED_KEEPS_RELAYED`), both members keep the target in the cooperative flights
/// with K_tc up to 0.5 and with centred disks; at K_tc 0.7 and 1 hawk is beyond the 4 km link of
/// kite over the last `LOST_S`, and with side-by-side disks both lose it (kite's own range is
/// the pair's last measurement, at 483 s).
#[test]
fn keeping_the_target_with_relayed_measurements_measured() {
    let s = sweep();
    let flights: Vec<&Outcome> = s.coop.iter().chain([&s.centred, &s.side]).collect();
    for (i, o) in flights.iter().enumerate() {
        let k = [keeps_relayed(o, 0), keeps_relayed(o, 1)];
        assert_eq!(
            k, MEASURED_KEEPS_RELAYED[i],
            "flight {i}: {:?}",
            o.relayed_last_s
        );
    }
}

/// Claim 38 with the non-cooperative cases read as "without any cooperation between them"
/// (§8.2.2), no measurement sharing either (§10.1: "another contribution to the success of the
/// cooperation strategy is by the cooperative estimation scheme"; Fig. 8.18 compares UAV-2's
/// estimates at K_tc 0 and non-cooperating): the specs keep the link in both non-cooperative
/// cases, and this reading is measured, not adopted. Without the link, in both non-cooperative
/// cases hawk never has the target in its own range (it starts 4.1 km away and, on the t = 0
/// cue's dead reckoning, follows V̂_t with the law's 0.27 m/s per km of gap, claim 37); kite
/// keeps it to the end with centred disks and loses it at 483 s with side-by-side disks, as with
/// the link. So "one loses the target" holds with centred disks — but from the start, not "by
/// the end of the simulation" after following it as the source's non-cooperating UAVs do ("not
/// until late stages of the pursuit", Ch. 10) — and with side-by-side disks both lose it; the
/// centred total falls below side-by-side's (claim 35 would fail: hawk's exposure is then that
/// of a UAV lost on a dead-reckoned track).
#[test]
fn non_cooperative_cases_without_the_link_measured() {
    let s = sweep();
    for (o, kite_keeps) in s.no_link.iter().zip([true, false]) {
        assert_eq!(o.last_in_range_s[0], None, "hawk {:?}", o.first_in_range_s);
        assert_eq!(keeps(o, 1), kite_keeps, "kite {:?}", o.last_in_range_s);
        // …and by the end hawk is beyond the 4 km link range of kite too (`relayed_last_s` is
        // geometric): a link would not reach it there either.
        assert!(!keeps_relayed(o, 0), "hawk relayed {:?}", o.relayed_last_s);
    }
    assert!(
        total(&s.no_link[0]) < total(&s.no_link[1]),
        "{:?}",
        s.no_link.each_ref().map(total)
    );
}

/// Claims 33 and 34 on this map: the target crosses the restricted region r3 (one of the three the
/// source narrates, §8.2.2) and the Ch. 7 rules detour the members around it, but in every
/// cooperative flight some member has the target inside its own sensor range within the last
/// `LOST_S` of the flight, and kite's fused estimate ends within its 1.5 km range of the target
/// (either member's largest error at the end: docs/fidelity.md, row 33). On an earlier map
/// (`MAP_SEARCH`) kite, detoured 3.3 km behind at K_tc 0.25,
/// never measured it again after 525 s; the estimate, extrapolated, departed once the target
/// reached its 40 m/s cap, and the pair's total rose to 1.024. Oracles: the sensor ranges and the
/// target's true track (distances on the samples).
#[test]
fn every_cooperative_flight_measures_the_target_after_r3() {
    let s = sweep();
    for (k, o) in K_TC.iter().zip(&s.coop) {
        assert!(
            o.team_last_in_range_s
                .is_some_and(|t| t >= o.t_end_s - LOST_S),
            "K_tc {k}: {:?}",
            o.team_last_in_range_s
        );
        assert!(
            o.est_err_end_m[1] < SENSOR_M[1],
            "K_tc {k}: {:?}",
            o.est_err_end_m
        );
    }
}

/// Claim 39: cooperation enlarges the disks above their initial radius only temporarily.
/// Measured at the spec's K_tc (docs/fidelity.md, row 39): kite's disk grows above 1.1 km and
/// shrinks back, above it on a small share of its updates.
#[test]
fn disks_grow_only_temporarily() {
    let o = &sweep().coop[SPEC];
    assert!(holds_39(o));
    assert!(
        (0..2).any(|k| o.enlarged_then_shrunk[k]),
        "max {:?}, share above {:?}",
        o.max_radius_m,
        o.above_init
    );
    assert!(o.above_init.iter().all(|&a| a < 0.5), "{:?}", o.above_init);
}

/// Claims 36 and 39 against α (not given, Z-14): with α × [`ALPHA_SCALE`] the disks are held
/// large from K_tc 0.5 (claim 39's rule fails there), and on this map that buys no crossover: the
/// totals at K_tc 0.4–0.7 are above those with the rule's α and above the lower non-cooperative
/// total. On the map before (`MAP_SEARCH`) the quarter α brought every K_tc from 0.5 below both
/// non-cooperative cases. The rule's α is kept.
#[test]
fn a_quarter_alpha_holds_the_disks_large_measured() {
    let s = sweep();
    let q = &s.scaled_alpha;
    let best_nc = total(&s.centred).min(total(&s.side));
    eprintln!(
        "alpha x {ALPHA_SCALE}: {}; non-cooperative {best_nc:.4}",
        totals_of(q)
    );
    // K_tc 0.4, 0.5 and 0.7.
    for ((k, a), o) in K_TC.iter().zip(q).zip(&s.coop).skip(2).take(3) {
        assert!(
            total(a) > total(o) && total(a) > best_nc,
            "K_tc {k}: {} against {}",
            totals_of(q),
            totals(s)
        );
    }
    assert!(!holds_39(&q[SPEC]), "{:?}", q[SPEC].above_init);
    assert!(holds_39(&s.coop[SPEC]));
}

/// Claim 40 (§10.1): cooperation gives a shorter total length and a lower total exposure than
/// no cooperation. Measured at the spec's K_tc: shorter than both, but more exposed than both.
#[test]
fn cooperation_more_exposed_measured() {
    let s = sweep();
    let c = &s.coop[SPEC];
    for n in [&s.centred, &s.side] {
        assert!(total(c) > total(n), "{} vs {}", total(c), total(n));
    }
    for n in [&s.centred, &s.side] {
        assert!(len(c) < len(n), "{} vs {}", len(c), len(n));
    }
}

/// The first–last instants with the target inside each member's own sensor range, "hawk / kite".
fn last_in_range(o: &Outcome) -> String {
    let span = |k: usize| match (o.first_in_range_s[k], o.last_in_range_s[k]) {
        (Some(a), Some(b)) => format!("{a:.0}–{b:.0} s"),
        _ => "never".to_string(),
    };
    format!("{} / {}", span(0), span(1))
}

/// Row 38's account of the non-cooperative cases without the link.
fn no_link_text(s: &Sweep) -> String {
    let [c, d] = &s.no_link;
    format!(
        "Non-cooperative without the link (no measurement sharing): centred {}, total TELR {:.3}; side-by-side {}, total {:.3}; α by the spec's rule on that side-by-side flight {:.1e}",
        last_in_range(c),
        total(c),
        last_in_range(d),
        total(d),
        alpha_rule(d).2
    )
}

fn len(o: &Outcome) -> f64 {
    o.length_m[0] + o.length_m[1]
}

/// Claim 42 (the ablation `pdf subset off`): restricting the disks to the 3σ subset changes the
/// result "only instantaneously and very rarely". Measured at the instants themselves
/// (`subset_instants`: every update of the spec's flight re-minimised with and without the
/// subset, the replay checked against the recorded r_min): the subset's waypoint is more exposed
/// than the whole map's by more than 1 % of fr at more than 10 % of the updates, in runs of more
/// than 10 consecutive updates; and the flights with and without it part by more than 500 m
/// (844 m on this map, 4.3 km on the one before) and end with totals more than 0.005 apart (how
/// far depends on the map: 0.808 / 0.802, 0.888 / 0.781 and 0.724 / 0.796 on earlier ones,
/// 0.616 / 0.697 on this one). The replay agrees with the
/// recorded r_min to the cm (checked below at 1 m; with the fix, on the map before this one, the
/// worst over every sweep flight was 9 mm).
/// Traced: before the tie fix in `teams::coop::evaluate_disk` it parted by 39 m at one update
/// (kite, 657 s, on the map before this one), where kite's 3σ subset held only the §8.1.4 term
/// at hawk, 2.8 km off, so f was 0 to 5e-324 per m² over the whole disk and r_min fell on
/// whichever point the underflowed tails' bits made least (the engine's shared collision field
/// and the replay's pushed term differ in those bits): the engine ranked minima by exact value
/// although `disk_minima` had returned them as ties, and took r_t only when f(r_t) was not above
/// f_min by even that. Disks with f_min < 1e-300 per m² were 95 of kite's 367 updates at the
/// spec's K_tc (173 at K_tc 1); at 65 of the 95 f(r_t) was not exactly 0 and kite steered at a
/// point up to the disk's far edge instead of at r_t. Now values within 1e-9 · min(fmax, fr) of
/// the least are one minimum, ties go nearest r_t, and such a disk gives r_t (the module's rule,
/// §8.1.3); `an_empty_disk_steers_at_the_target_point` checks it.
#[test]
fn pdf_subset_changes_the_result_measured() {
    let s = sweep();
    let i = &s.instants;
    assert!(i.replay_err_m < 1.0, "{i:?}");
    assert!(i.differ_f as f64 > 0.1 * i.updates as f64, "{i:?}");
    assert!(i.longest_run_f > 10, "{i:?}");
    let a = total(&s.coop[SPEC]);
    let b = total(&s.no_subset);
    assert!((a - b).abs() > 0.005, "{a} vs {b}");
    assert!(s.subset_divergence_m > 500.0, "{}", s.subset_divergence_m);
    // The premise the source gives for the rarity ("the circles of effectiveness are much
    // larger than even the maximum size proximity disks") fails on the designed map.
    assert_eq!(small_circles(&base()), 0);
}

/// The designed map's Gaussians whose 3σ circle radius is smaller than the reach of the largest
/// cooperative disk from the target (2 r_max − a_j = 3395 m for hawk).
fn small_circles(p: &Plan) -> usize {
    use sortie_engine::plan::{SigmaLaw, ThreatKind};
    let reach = 2.0 * R_MAX[0] - 5.0;
    p.map
        .threats
        .iter()
        .filter(|t| match &t.kind {
            ThreatKind::Gaussian {
                sigma: SigmaLaw::Fixed { sigma_m },
                ..
            } => 3.0 * sigma_m[0].max(sigma_m[1]) < reach,
            _ => false,
        })
        .count()
}

/// Radii always inside their bounds, for every K_tc.
#[test]
fn radii_stay_in_their_bounds() {
    for o in &sweep().coop {
        for (k, r_max) in R_MAX.iter().enumerate() {
            assert!(o.final_radius_m[k] >= R_MIN - 1e-9 && o.max_radius_m[k] <= r_max + 1e-9);
        }
    }
}

/// The designed α (§8.1.1: "a normalisation factor … to ensure that the distance term and threat
/// exposure term assume values in the same order", not given) is the spec's rule applied to this
/// map: the mean f_min over the mean d_min of the fixed-disk side-by-side flight (both members'
/// waypoints, every update), to two significant figures. A redesigned map that leaves α stale
/// fails here.
fn alpha_of_the_fixed_disk_flight(s: &Sweep) -> (f64, f64, f64) {
    alpha_rule(&s.side)
}

/// The spec's rule for α on a fixed-disk (side-by-side) flight: the members' mean f_min (per
/// m²) over their mean d_min (m), and the ratio.
fn alpha_rule(side: &Outcome) -> (f64, f64, f64) {
    let f = 0.5 * (side.mean_f_min_per_km2[0] + side.mean_f_min_per_km2[1]) * 1e-6;
    let d = 0.5 * (side.mean_d_min_m[0] + side.mean_d_min_m[1]);
    (f, d, f / d)
}

#[test]
fn alpha_is_the_fixed_disk_flights_ratio() {
    let (f, d, a) = alpha_of_the_fixed_disk_flight(sweep());
    let TeamKind::CoopTracking(ct) = &base().teams[0].kind else {
        panic!("coop team")
    };
    assert_eq!(
        format!("{a:.1e}"),
        format!("{:.1e}", ct.alpha),
        "{f:e} / {d} m"
    );
}

#[test]
fn coop_flight_is_deterministic() {
    let mut p = with(CoopMode::Cooperative, 0.5, true);
    p.duration_s = 300.0;
    assert_eq!(fly(&p).unwrap(), fly(&p).unwrap());
}

/// The decisions carry every disk's centre and radius (`disk_centre_m`, `r_p_m`), and the
/// member's own r_min lies in its own disk.
#[test]
fn decisions_expose_disk_centres_and_radii() {
    let mut p = with(CoopMode::Cooperative, 0.5, true);
    p.duration_s = 120.0;
    let f = fly(&p).unwrap();
    for (k, n) in NAMES.iter().enumerate() {
        let mut seen = 0;
        for d in &f.trajectory(n).unwrap().decisions {
            let (Some(c), Some(r), Some(m)) = (
                factor(d, "disk_centre_m"),
                factor(d, "r_p_m"),
                factor(d, "r_min_m"),
            ) else {
                continue;
            };
            let pt = |s: &str| -> [f64; 2] {
                let (x, y) = s.split_once(';').unwrap();
                [x.parse().unwrap(), y.parse().unwrap()]
            };
            let c = pt(c.split(',').nth(k).unwrap());
            let m = pt(m.split(',').nth(k).unwrap());
            let r: f64 = r.split(',').nth(k).unwrap().parse().unwrap();
            assert!((c[0] - m[0]).hypot(c[1] - m[1]) <= r + 0.01);
            seen += 1;
        }
        assert!(seen > 10);
    }
}

// --------------------------------------------------------------------- headers and fidelity

fn spec_text(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../specs/{name}"));
    std::fs::read_to_string(p).expect("spec")
}

/// Every number of the ch8 spec headers, rendered from this run: a stale header fails here.
#[test]
fn spec_headers_carry_the_measured_numbers() {
    let s = sweep();
    let c = &s.coop[SPEC];
    let k0 = &s.coop[0];
    let telr = |o: &Outcome| {
        format!(
            "hawk {:.3} + kite {:.3} = {:.3}",
            o.telr[0],
            o.telr[1],
            total(o)
        )
    };
    let when = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("{t:.0} s"));
    let table: [(&str, Vec<String>); 2] = [
        (
            "ch8-coop.mission",
            vec![
                telr(c),
                format!(
                    "closest approach {:.0} m at {:.0} s",
                    c.min_sep_m, c.min_sep_at_s
                ),
                format!(
                    "largest radii {:.0} m / {:.0} m, final {:.0} m / {:.0} m",
                    c.max_radius_m[0], c.max_radius_m[1], c.final_radius_m[0], c.final_radius_m[1]
                ),
                format!(
                    "centred {:.3}, side-by-side {:.3}",
                    total(&s.centred),
                    total(&s.side)
                ),
                {
                    let below: Vec<String> = K_TC
                        .iter()
                        .zip(&s.coop)
                        .filter(|(_, o)| total(o) < total(&s.centred) && total(o) < total(&s.side))
                        .map(|(k, o)| format!("{k} ({:.3})", total(o)))
                        .collect();
                    format!(
                        "cooperation beats both only at K_tc {}",
                        below.join(" and ")
                    )
                },
                match c.lost_at_s {
                    Some(t) => format!("beyond 3 km from {t:.0} s"),
                    None => "both stay within 3 km of it over [300 s, 1100 s]".to_string(),
                },
                format!(
                    "hawk last {}, kite last {}",
                    when(c.last_in_range_s[0]),
                    when(c.last_in_range_s[1])
                ),
                format!(
                    "trail the target by {:.0} / {:.0} m",
                    k0.mean_dist_m[0], k0.mean_dist_m[1]
                ),
                format!(
                    "flown {:.2} / {:.2} m/s, the law's {:.2} / {:.2} m/s",
                    k0.pursuit_excess_mps[0],
                    k0.pursuit_excess_mps[1],
                    k0.law_excess_mps[0],
                    k0.law_excess_mps[1]
                ),
                format!(
                    "fr at {} of {} updates (runs of up to {})",
                    s.instants.differ_f, s.instants.updates, s.instants.longest_run_f
                ),
                format!(
                    "{} of the {} designed Gaussians",
                    small_circles(&base()),
                    base().map.threats.len()
                ),
                format!(
                    "reaches {:.0} m from its member at those updates ({:.0} m at all)",
                    s.instants.reach_differ_m, s.instants.reach_all_m
                ),
                format!("TELR {:.3} without the subset", total(&s.no_subset)),
                {
                    let (f, d, a) = alpha_of_the_fixed_disk_flight(s);
                    format!("fixed-disk flight (ch8-noncoop), {f:.2e} per m^2 / {d:.0} m = {a:.1e}")
                },
            ],
        ),
        (
            "ch8-noncoop.mission",
            vec![
                telr(&s.side),
                format!("total TELR {:.3}, higher than (ii)", total(&s.centred)),
                format!(
                    "(ii): hawk last {}, kite last {}",
                    when(s.side.last_in_range_s[0]),
                    when(s.side.last_in_range_s[1])
                ),
                format!(
                    "(i): hawk last {}, kite last {}",
                    when(s.centred.last_in_range_s[0]),
                    when(s.centred.last_in_range_s[1])
                ),
                format!("beyond 3 km from {}", when(s.side.lost_at_s)),
            ],
        ),
    ];
    let mut missing = Vec::new();
    for (file, lines) in &table {
        let text = spec_text(file).replace("\n// ", " ");
        for l in lines {
            if !text.contains(l.as_str()) {
                missing.push(format!("{file}: header lacks {l:?}"));
            }
        }
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}

// ------------------------------------------------------------------------------------------------
// Claim 41 (§8.1.4, Fig. 8.4): four UAVs converging on a region keep r_ca
// ------------------------------------------------------------------------------------------------

const FOUR: [&str; 4] = ["east-bound", "north-bound", "west-bound", "south-bound"];

/// `specs/ch8-four.mission`, flown once per binary, and the same Plan without the §8.1.4
/// collision terms (the control).
fn four() -> &'static (Plan, Flight, Flight) {
    static F: OnceLock<(Plan, Flight, Flight)> = OnceLock::new();
    F.get_or_init(|| {
        let p = specs::spec_plan("ch8-four");
        let mut q = p.clone();
        q.map.collision = None;
        let (f, g) = std::thread::scope(|s| {
            let a = s.spawn(|| fly(&p).expect("ch8-four flies"));
            let b = s.spawn(|| fly(&q).expect("ch8-four without collision terms flies"));
            (a.join().unwrap(), b.join().unwrap())
        });
        (p, f, g)
    })
}

/// The closest approach of any two of `names` in continuous time (the oracle, written here):
/// consecutive samples joined by straight segments, each pair's relative motion on a segment
/// minimised exactly (the quadratic's vertex clamped to the segment). (distance m, time s, pair).
fn closest_approach(f: &Flight, names: &[&str]) -> (f64, f64, String) {
    let tr: Vec<_> = names.iter().map(|n| f.trajectory(n).unwrap()).collect();
    let mut best = (f64::INFINITY, 0.0, String::new());
    for a in 0..tr.len() {
        for b in a + 1..tr.len() {
            let (sa, sb) = (tr[a].samples.to_vec(), tr[b].samples.to_vec());
            assert_eq!(sa.len(), sb.len());
            for k in 0..sa.len() - 1 {
                assert_eq!(sa[k].t_s, sb[k].t_s);
                let d0 = [sa[k].x_m - sb[k].x_m, sa[k].y_m - sb[k].y_m];
                let d1 = [sa[k + 1].x_m - sb[k + 1].x_m, sa[k + 1].y_m - sb[k + 1].y_m];
                let w = [d1[0] - d0[0], d1[1] - d0[1]];
                let ww = w[0] * w[0] + w[1] * w[1];
                let u = if ww > 0.0 {
                    (-(d0[0] * w[0] + d0[1] * w[1]) / ww).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let d = (d0[0] + u * w[0]).hypot(d0[1] + u * w[1]);
                if d < best.0 {
                    let t = sa[k].t_s + u * (sa[k + 1].t_s - sa[k].t_s);
                    best = (d, t, format!("{}–{}", names[a], names[b]));
                }
            }
        }
    }
    best
}

#[derive(Debug)]
struct FourMeasure {
    r_ca: f64,
    min_sep: (f64, f64, String),
    /// The closest approach with the collision terms removed (`collision` off, the control).
    min_sep_without: (f64, f64, String),
    /// The first sample at which all four are within 2.5 km of the target, and the largest
    /// pairwise distance then (they converge on one region).
    together_at_s: Option<f64>,
    spread_then_m: f64,
    /// The farthest start from the target's start, km.
    start_dist_km: f64,
}

fn measure_four() -> FourMeasure {
    let (p, f, control) = four();
    measure_four_of(p, f, control)
}

/// Claim 41's figures of one flight of `p` and its control (`p` without the collision terms).
fn measure_four_of(p: &Plan, f: &Flight, control: &Flight) -> FourMeasure {
    let r_ca = p.map.collision.as_ref().expect("collision radius").radius_m;
    let min_sep = closest_approach(f, &FOUR);
    let min_sep_without = closest_approach(control, &FOUR);
    let tr: Vec<_> = FOUR.iter().map(|n| f.trajectory(n).unwrap()).collect();
    let tg = f.trajectory("convoy").unwrap();
    let mut together_at_s = None;
    let mut spread_then_m = 0.0_f64;
    for k in 0..tg.samples.len() {
        let g = &tg.samples.at(k);
        if tr
            .iter()
            .all(|t| (t.samples.at(k).x_m - g.x_m).hypot(t.samples.at(k).y_m - g.y_m) <= 2500.0)
        {
            together_at_s = Some(g.t_s);
            for a in 0..4 {
                for b in a + 1..4 {
                    let (s, q) = (&tr[a].samples.at(k), &tr[b].samples.at(k));
                    spread_then_m = spread_then_m.max((s.x_m - q.x_m).hypot(s.y_m - q.y_m));
                }
            }
            break;
        }
    }
    let start_dist_km = p
        .vehicles
        .iter()
        .map(|v| {
            let t = p.targets[0].start_m;
            (v.start.at_m[0] - t[0]).hypot(v.start.at_m[1] - t[1]) / 1000.0
        })
        .fold(0.0, f64::max);
    FourMeasure {
        r_ca,
        min_sep,
        min_sep_without,
        together_at_s,
        spread_then_m,
        start_dist_km,
    }
}

/// Claim 41's rule: the four converge on the region, never come inside r_ca, and the control
/// does.
fn holds_41(m: &FourMeasure) -> bool {
    m.together_at_s.is_some() && m.min_sep.0 >= m.r_ca && m.min_sep_without.0 < m.r_ca
}

/// Claim 41's figures at each of `NOISE_SEEDS`: `ch8-four` and its control flown with each seed
/// (the sensor noise of the four members; starts, disks and parameters the spec's).
fn four_over_seeds() -> &'static Vec<FourMeasure> {
    static N: OnceLock<Vec<FourMeasure>> = OnceLock::new();
    N.get_or_init(|| {
        let mut plans = vec![];
        for seed in NOISE_SEEDS {
            let mut p = specs::spec_plan("ch8-four");
            p.seed = seed;
            let mut q = p.clone();
            q.map.collision = None;
            plans.push(p);
            plans.push(q);
        }
        let flights = workers::on_two_workers(&plans, |p| fly(p).expect("ch8-four flies"));
        plans
            .chunks(2)
            .zip(flights.chunks(2))
            .map(|(p, f)| measure_four_of(&p[0], &f[0], &f[1]))
            .collect()
    })
}

/// At how many of `NOISE_SEEDS` claim 41's rule holds.
fn four_seed_count() -> usize {
    four_over_seeds().iter().filter(|m| holds_41(m)).count()
}

/// Claim 41 over other sensor-noise seeds, as measured: it holds at most of them; at every one
/// the closest approach stays at or above r_ca and the control's comes inside it (where the
/// rule fails, the four are not all within 2.5 km of the target at one instant).
#[test]
fn four_keep_the_collision_radius_over_noise_seeds() {
    let n = four_seed_count();
    eprintln!("claim 41 over the noise seeds: {n} of 10");
    assert!(n >= SEEDS_NEEDED, "claim 41: {n} of 10");
    for m in four_over_seeds() {
        assert!(m.min_sep.0 >= m.r_ca, "{:?}", m.min_sep);
        assert!(m.min_sep_without.0 < m.r_ca, "{:?}", m.min_sep_without);
    }
}

/// Claim 41: the four members of `specs/ch8-four.mission`, starting 6 km out on four sides and
/// each given the disk on the far side, converge on the target region together (all within
/// 2.5 km of it at one instant) and never come closer than r_ca = 250 m (continuous-time
/// closest approach between the samples; `sortie check` proves the same with `separation`),
/// while the same Plan without the collision terms comes inside r_ca (the control).
#[test]
fn four_converging_uavs_keep_the_collision_radius() {
    let m = measure_four();
    println!(
        "closest {:.0} m at {:.0} s ({}); without the terms {:.0} m at {:.0} s ({}); together at {:?} s, spread {:.0} m",
        m.min_sep.0,
        m.min_sep.1,
        m.min_sep.2,
        m.min_sep_without.0,
        m.min_sep_without.1,
        m.min_sep_without.2,
        m.together_at_s,
        m.spread_then_m
    );
    assert_eq!(m.r_ca, 250.0);
    assert!(m.together_at_s.is_some(), "the four never converge");
    assert!(m.min_sep.0 >= m.r_ca, "{:?}", m.min_sep);
    // The control: without the terms the crossing paths come inside r_ca.
    assert!(m.min_sep_without.0 < m.r_ca, "{:?}", m.min_sep_without);
}

/// The ch8-four header's numbers, rendered from this run.
#[test]
fn ch8_four_header_carries_the_measured_numbers() {
    let m = measure_four();
    let text = spec_text("ch8-four.mission");
    let lines = [
        format!(
            "the target at {:.0} s;",
            m.together_at_s.expect("the four converge")
        ),
        format!(
            "closest approach {:.0} m (east-bound and west-bound at {:.0} s)",
            m.min_sep.0, m.min_sep.1
        ),
        format!(
            "brings that pair within {:.0} m at {:.0} s",
            m.min_sep_without.0, m.min_sep_without.1
        ),
    ];
    let missing: Vec<&String> = lines
        .iter()
        .filter(|l| !text.contains(l.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "ch8-four.mission: header lacks {missing:?} ({m:?})"
    );
    assert_eq!(m.min_sep.2, "east-bound–west-bound");
    assert_eq!(m.min_sep_without.2, "east-bound–west-bound");
}

/// The Ch. 8 rows of `docs/fidelity.md` (reference claims 33–40, 42), each verdict computed
/// from this run. `SORTIE_BLESS=1` rewrites the section.
#[test]
fn fidelity_rows_of_ch8() {
    use fidelity::Claim;
    let s = sweep();
    let c = &s.coop[SPEC];
    let k0 = &s.coop[0];
    let spec = claims_of(&s.coop, &s.centred, &s.side);
    let rule = |id: &str| spec[SEED_IDS.iter().position(|&c| c == id).expect("claim id")];
    let cross = crossover(s);
    let pct = |a: f64| format!("{:.0} %", 100.0 * a);
    let f4 = measure_four();
    let when = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("{t:.0} s"));
    let per_flight =
        |f: &dyn Fn(&Outcome) -> String| s.coop.iter().map(f).collect::<Vec<_>>().join(" / ");
    // The r3 crossing in every cooperative flight (K_tc order).
    let r3_text = format!(
        "while the target crosses r3 (the members detour around it) kite's largest distance to \
         the target is {} m, its closest afterwards {} m; the last instant some member has the \
         target in its own range {}; the fused estimates' error at the end at most {:.0} m",
        per_flight(&|o| format!("{:.0}", o.lag_r3_m[1])),
        per_flight(&|o| format!("{:.0}", o.closest_after_r3_m[1])),
        per_flight(&|o| when(o.team_last_in_range_s)),
        s.coop
            .iter()
            .flat_map(|o| o.est_err_end_m)
            .fold(0.0, f64::max)
    );
    let rises_text = rises(s)
        .iter()
        .map(|&(a, b)| {
            let i = K_TC.iter().position(|&k| k == a).unwrap();
            let (p, q) = (&s.coop[i], &s.coop[i + 1]);
            format!(
                "({a}, {b}): hawk {:.3} → {:.3}, kite {:.3} → {:.3}; over [900 s, end] the pair {:.3} → \
                 {:.3}, over [650 s, 900 s) {:.3} → {:.3} (3 s samples); mean f_min at the waypoints \
                 (hawk / kite, per km²) {:.4} / {:.4} → {:.4} / {:.4}, mean distance to the target {:.0} / \
                 {:.0} → {:.0} / {:.0} m",
                p.telr[0],
                q.telr[0],
                p.telr[1],
                q.telr[1],
                p.telr_late[0] + p.telr_late[1],
                q.telr_late[0] + q.telr_late[1],
                p.telr_mid[0] + p.telr_mid[1],
                q.telr_mid[0] + q.telr_mid[1],
                p.mean_f_min_per_km2[0],
                p.mean_f_min_per_km2[1],
                q.mean_f_min_per_km2[0],
                q.mean_f_min_per_km2[1],
                p.mean_dist_m[0],
                p.mean_dist_m[1],
                q.mean_dist_m[0],
                q.mean_dist_m[1]
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let keep_list = |f: &dyn Fn(&Outcome, usize) -> bool| {
        let yn = |o: &Outcome| {
            format!(
                "{} / {}",
                if f(o, 0) { "kept" } else { "lost" },
                if f(o, 1) { "kept" } else { "lost" }
            )
        };
        format!(
            "{}; centred {}; side-by-side {}",
            K_TC.iter()
                .zip(&s.coop)
                .map(|(k, o)| format!("K_tc {k}: {}", yn(o)))
                .collect::<Vec<_>>()
                .join(", "),
            yn(&s.centred),
            yn(&s.side)
        )
    };
    let rows = vec![
        Claim {
            id: "33",
            source: "[Z] §8.2.2",
            source_figure: "total TELR < 1 in every case",
            measured: format!(
                "cooperative K_tc 0 … 1: {}; centred {:.3}; side-by-side {:.3}; at or above 1: {:?}; per member (hawk / kite) K_tc 0: {:.3} / {:.3}, K_tc 0.25: {:.3} / {:.3}; {r3_text}",
                totals(s),
                total(&s.centred),
                total(&s.side),
                at_or_above_one(s),
                s.coop[0].telr[0],
                s.coop[0].telr[1],
                s.coop[1].telr[0],
                s.coop[1].telr[1]
            ),
            reproduced: rule("33"),
            cause: format!(
                "at or above 1: {:?} (measured column); the cause on this map was not isolated",
                at_or_above_one(s)
            )
            .leak(),
            test: "coop::total_telr_below_one, coop::every_cooperative_flight_measures_the_target_after_r3",
        },
        Claim {
            id: "34",
            source: "[Z] §8.2.2",
            source_figure: "cooperative total TELR decreases as K_tc increases",
            measured: format!(
                "{}; rises at K_tc steps {:?}; per member (hawk / kite): {}",
                totals(s),
                rises(s),
                K_TC.iter()
                    .zip(&s.coop)
                    .map(|(k, o)| format!("{k}: {:.3} / {:.3}", o.telr[0], o.telr[1]))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            reproduced: rule("34"),
            cause: format!(
                "the total falls from K_tc 0 to 1 overall, but not at every step: {rises_text}. \
                 Read: at the rise the waypoints are no more exposed (mean f_min) while the flown \
                 exposure grows, so the rise is gathered between the waypoints, on the way to disks \
                 that reach farther from the target (K_dc smaller); beyond that it was not isolated"
            )
            .leak(),
            test: "coop::telr_decreases_with_k_tc",
        },
        Claim {
            id: "35",
            source: "[Z] §8.2.2",
            source_figure: "centred disks (i) have a higher TELR than side-by-side (ii)",
            measured: format!(
                "centred {:.3}, side-by-side {:.3}",
                total(&s.centred),
                total(&s.side)
            ),
            reproduced: rule("35"),
            cause: "",
            test: "coop::centred_above_side_by_side",
        },
        Claim {
            id: "36",
            source: "[Z] §8.2.2",
            source_figure: "with K_tc > 0.3 the cooperative total TELR is below both non-cooperative cases",
            measured: format!(
                "{}; centred {:.3}, side-by-side {:.3}; first K_tc beating both: {:?}; updates with the own radius below 1.1 km at K_tc 0.4 / 0.5 / 0.7: hawk {} / {} / {}, kite {} / {} / {}; mean f_min at the waypoints (hawk / kite, per km²) K_tc 0.5 {:.4} / {:.4}, side-by-side {:.4} / {:.4}, centred {:.4} / {:.4}; the sweep with α × {}: {}, at K_tc {} each radius above 1.1 km on {} / {} of the updates, back below: {:?}",
                totals(s),
                total(&s.centred),
                total(&s.side),
                cross,
                pct(s.coop[2].below_init[0]),
                pct(s.coop[3].below_init[0]),
                pct(s.coop[4].below_init[0]),
                pct(s.coop[2].below_init[1]),
                pct(s.coop[3].below_init[1]),
                pct(s.coop[4].below_init[1]),
                c.mean_f_min_per_km2[0],
                c.mean_f_min_per_km2[1],
                s.side.mean_f_min_per_km2[0],
                s.side.mean_f_min_per_km2[1],
                s.centred.mean_f_min_per_km2[0],
                s.centred.mean_f_min_per_km2[1],
                ALPHA_SCALE,
                totals_of(&s.scaled_alpha),
                K_TC[SPEC],
                pct(s.scaled_alpha[SPEC].above_init[0]),
                pct(s.scaled_alpha[SPEC].above_init[1]),
                s.scaled_alpha[SPEC].enlarged_then_shrunk
            ),
            reproduced: rule("36"),
            cause: format!(
                "{}. Units checked: f in per m², d in m, α = \
                 mean f_min / mean d_min of the fixed-disk flight, so α·d_min and f_min are of one order \
                 (α's e-12 is the m⁻³ unit, not a mismatch); the step (8.5)–(8.7) uses only the \
                 gradient's direction. Mechanism, measured: with a_j fixed the disks of one member are \
                 nested (all pass a_j beyond the target), so a disk under 1.1 km can never have a lower \
                 f_min than the fixed side-by-side disk on the same state; the distance term keeps \
                 hawk's radius under 1.1 km on nearly every update for K_tc ≤ 0.7, and its waypoints are \
                 more exposed than side-by-side's (measured column). Where the crossover falls depends \
                 on α and the 19 Gaussians, not given (Z-14). α is the one scale of the trade: with a \
                 quarter of the rule's value the disks are held large from K_tc 0.5 (never back below \
                 1.1 km, measured column: claim 39's 'only temporarily' fails), and on this map that \
                 lowers no total at K_tc 0.4–0.7 (measured column; on the map before, `MAP_SEARCH`, it \
                 brought every K_tc from 0.5 below both non-cooperative cases), so the rule's α is kept \
                 (`a_quarter_alpha_holds_the_disks_large_measured`). The map searches (coop.rs \
                 `MAP_SEARCH`, {MAP_SEARCH}; then `ROBUST_SEARCH`, {ROBUST_SEARCH})",
                match cross {
                    Some(k) => format!("the first K_tc of the sweep below both is {k}"),
                    None => format!(
                        "no K_tc of the sweep is below side-by-side ({:.3}); below centred ({:.3}): K_tc {:?}",
                        total(&s.side),
                        total(&s.centred),
                        K_TC.iter()
                            .zip(&s.coop)
                            .filter(|(_, o)| total(o) < total(&s.centred))
                            .map(|(k, _)| *k)
                            .collect::<Vec<_>>()
                    ),
                }
            )
            .leak(),
            test: "coop::cooperative_beats_both_non_cooperative_modes_measured, coop::a_quarter_alpha_holds_the_disks_large_measured",
        },
        Claim {
            id: "37",
            source: "[Z] §8.2.2",
            source_figure: "K_dc = 1: radii shrink to the minimum (0.005 km), the UAVs fly the target track, r_ca = 0.25 km keeps them apart",
            measured: format!(
                "final radii {:.0} / {:.0} m; closest approach {:.0} m; over [300 s, end] mean distance to the target {:.0} / {:.0} m, to the target's path {:.0} / {:.0} m (K_tc 1: {:.0} / {:.0} m); speed excess over the target in LOS pursuit {:.1} / {:.1} m/s, the Ch. 7 speed law's fixed point k_e·d/(k_s·t_s) {:.1} / {:.1} m/s, of which the members' estimate of the target's speed exceeds the truth by {:.1} / {:.1} m/s (with the truth estimator: flown {:.1} / {:.1} m/s, law {:.1} / {:.1} m/s, mean distance {:.0} / {:.0} m)",
                k0.final_radius_m[0],
                k0.final_radius_m[1],
                k0.min_sep_m,
                k0.mean_dist_m[0],
                k0.mean_dist_m[1],
                k0.mean_track_dist_m[0],
                k0.mean_track_dist_m[1],
                s.coop[5].mean_track_dist_m[0],
                s.coop[5].mean_track_dist_m[1],
                k0.pursuit_excess_mps[0],
                k0.pursuit_excess_mps[1],
                k0.law_excess_mps[0],
                k0.law_excess_mps[1],
                k0.est_speed_excess_mps[0],
                k0.est_speed_excess_mps[1],
                s.truth_k0.pursuit_excess_mps[0],
                s.truth_k0.pursuit_excess_mps[1],
                s.truth_k0.law_excess_mps[0],
                s.truth_k0.law_excess_mps[1],
                s.truth_k0.mean_dist_m[0],
                s.truth_k0.mean_dist_m[1]
            ),
            reproduced: rule("37"),
            cause: "",
            test: "coop::k_dc_one_drives_both_radii_to_the_minimum, coop::collision_radius_is_kept_when_cooperating",
        },
        Claim {
            id: "38",
            source: "[Z] §8.2.2",
            source_figure: "cooperating, both UAVs track to the end; non-cooperating, one loses the target",
            measured: format!(
                "first–last instant with the target inside the member's own sensor range (hawk 2 km / kite 1.5 km), flight end 1100 s, kept = in range within the last {LOST_S:.0} s: cooperative {}; centred {}; side-by-side {}. With relayed measurements counted (the other member has it in range, the pair within the 4 km link; hawk / kite): {}. {}",
                K_TC.iter()
                    .zip(&s.coop)
                    .map(|(k, o)| format!("K_tc {k}: {}", last_in_range(o)))
                    .collect::<Vec<_>>()
                    .join(", "),
                last_in_range(&s.centred),
                last_in_range(&s.side),
                keep_list(&keeps_relayed),
                no_link_text(s)
            ),
            reproduced: rule("38"),
            cause: {
                let who = |f: &dyn Fn(&Outcome, usize) -> bool, m: usize| {
                    let k: Vec<f64> = K_TC
                        .iter()
                        .zip(&s.coop)
                        .filter(|(_, o)| f(o, m))
                        .map(|(k, _)| *k)
                        .collect();
                    format!(
                        "cooperative K_tc {k:?}, centred {}, side-by-side {}",
                        if f(&s.centred, m) { "kept" } else { "lost" },
                        if f(&s.side, m) { "kept" } else { "lost" }
                    )
                };
                format!(
                    "own sensor range: kite keeps the target to the end in {}; hawk in {}. Hawk starts \
                     4.1 km from the target at the source's own start ((8, −14) km against (4, −13) km, \
                     §8.2.2, so not a designed element), and with the source's K_e the Ch. 7 speed law \
                     closes 0.27 m/s per km of gap (claim 37), so hawk rarely comes within its own 2 km. \
                     Read with the source's mechanism (\"through communication, the other UAV, while \
                     flying in a distance to the target …, is provided with target measurements\"): \
                     hawk keeps it in {}, kite in {} (the source: both in every cooperative case, one \
                     lost in each non-cooperative one). The non-cooperative cases without the link \
                     (measured column; `non_cooperative_cases_without_the_link_measured`): hawk never \
                     acquires the target, so with centred disks one is lost, but from the start rather \
                     than after following it, and with side-by-side disks both are (kite, as with the \
                     link); centred falls below side-by-side (claim 35 would fail); the \
                     specs keep the link, on which the source's non-cooperating UAVs follow the target \
                     until late (\"not until late stages of the pursuit\", Ch. 10)",
                    who(&keeps, 1),
                    who(&keeps, 0),
                    who(&keeps_relayed, 0),
                    who(&keeps_relayed, 1)
                )
            }
            .leak(),
            test: "coop::keeping_the_target_measured, coop::keeping_the_target_with_relayed_measurements_measured, coop::non_cooperative_cases_without_the_link_measured",
        },
        Claim {
            id: "39",
            source: "[Z] §8.2.2",
            source_figure: "cooperation enlarges the disks only temporarily",
            measured: format!(
                "K_tc {}: largest radii {:.0} / {:.0} m, share of updates above 1.1 km {:.0} % / {:.0} %, back below: {:?}",
                K_TC[SPEC],
                c.max_radius_m[0],
                c.max_radius_m[1],
                100.0 * c.above_init[0],
                100.0 * c.above_init[1],
                c.enlarged_then_shrunk
            ),
            reproduced: rule("39"),
            cause: "",
            test: "coop::disks_grow_only_temporarily",
        },
        Claim {
            id: "40",
            source: "[Z] §10.1",
            source_figure: "cooperation gives both a shorter total length and a lower total exposure",
            measured: format!(
                "K_tc {}: length {:.1} km, TELR {:.3}; centred {:.1} km, {:.3}; side-by-side {:.1} km, {:.3}",
                K_TC[SPEC],
                len(c) / 1000.0,
                total(c),
                len(&s.centred) / 1000.0,
                total(&s.centred),
                len(&s.side) / 1000.0,
                total(&s.side)
            ),
            reproduced: rule("40"),
            cause: {
                let cmp = |n: &Outcome, what: &str| {
                    format!(
                        "{} exposed and {} than {what}",
                        if total(c) < total(n) { "less" } else { "more" },
                        if len(c) < len(n) { "shorter" } else { "longer" }
                    )
                };
                format!(
                    "{}, {} (measured column); more exposed for the measured reason of claim 36 (hawk's \
                     radius under 1.1 km on nearly every update, nested disks)",
                    cmp(&s.centred, "centred"),
                    cmp(&s.side, "side-by-side")
                )
            }
            .leak(),
            test: "coop::cooperation_more_exposed_measured",
        },
        Claim {
            id: "41",
            source: "[Z] §8.1.4, Fig. 8.4",
            source_figure: "four UAVs converging on a region keep ≥ r_ca separation",
            measured: format!(
                "specs/ch8-four.mission (designed: four members of one team from {:.0} km out on four sides, each given the far disk): all four within 2.5 km of the target at {} s (largest pair distance then {:.0} m); closest approach {:.0} m ({} at {:.0} s), r_ca {:.0} m; the same Plan without the collision terms (control): {:.0} m ({} at {:.0} s)",
                f4.start_dist_km,
                f4.together_at_s
                    .map_or("never".to_string(), |t| format!("{t:.0}")),
                f4.spread_then_m,
                f4.min_sep.0,
                f4.min_sep.2,
                f4.min_sep.1,
                f4.r_ca,
                f4.min_sep_without.0,
                f4.min_sep_without.2,
                f4.min_sep_without.1
            ),
            reproduced: holds_41(&f4),
            cause: "",
            test: "coop::four_converging_uavs_keep_the_collision_radius",
        },
        Claim {
            id: "42",
            source: "[Z] §8.1.3",
            source_figure: "the 3σ subset changes the results only instantaneously and very rarely",
            measured: format!(
                "K_tc {}: at {} of {} updates the subset's waypoint is more exposed than the whole map's by > 1 % of fr (longest run {} updates; r_min differs by > 50 m at {}); total TELR {:.3} with the subset, {:.3} without (`pdf subset off`), the flights part by up to {:.1} km; Gaussians whose 3σ circle is smaller than hawk's largest disk reach from the target (3.4 km): {} of {}; the disk's reach from its own member (|c − r_u| + r_p) at those updates {:.0} m, at all updates {:.0} m",
                K_TC[SPEC],
                s.instants.differ_f,
                s.instants.updates,
                s.instants.longest_run_f,
                s.instants.differ,
                total(c),
                total(&s.no_subset),
                s.subset_divergence_m / 1000.0,
                small_circles(&base()),
                base().map.threats.len(),
                s.instants.reach_differ_m,
                s.instants.reach_all_m
            ),
            reproduced: (s.instants.differ_f as f64) < 0.05 * s.instants.updates as f64
                && s.instants.longest_run_f <= 2,
            cause: "the map is redesigned so that every 3σ circle (≥ 3.6 km) is larger than the largest \
                    disk's reach from the target (3.4 km), but the subset is chosen at the UAV (as §8.2.2 \
                    says) and the disk reaches about 2.4–2.8 km from the UAV (measured column), so a threat \
                    just outside the UAV's 3σ circle can lie within 1 km of the disk's far edge: the \
                    source's rarity needs circles 'much larger than even the maximum size proximity disks'. \
                    On this map that cannot be had together with the narrated restricted regions: with fr \
                    0.025 /km² a Gaussian has a restricted region only if its σ < 2.52 km (peak \
                    1/(2πσ²) ≥ fr), so its 3σ circle is under 7.6 km, about 2.6 disk reaches",
            test: "coop::pdf_subset_changes_the_result_measured",
        },
    ];
    // The verdicts of claims 33–40 are flown again at other sensor-noise seeds: a row holds only
    // if its rule holds at the spec's seed and at most of those (`NOISE_SEEDS`).
    let rows = fidelity::judge_over_seeds(
        rows,
        &fidelity::SeedScan {
            ids: &SEED_IDS,
            counts: &seed_counts(),
            seeds: NOISE_SEEDS,
            own: "the spec's seed",
            flights: "the same flights",
            fixed: "map",
            // `ROBUST_SEARCH` scored its designs at other seeds too (101–106), so the sentence
            // "searched at the spec's seed" no longer describes today's map.
            search: None,
            test: "coop::verdicts_over_noise_seeds_measured",
        },
    );
    // Claim 41's own spec (ch8-four, seed 41) flown again at the same seeds.
    let rows = fidelity::judge_over_seeds(
        rows,
        &fidelity::SeedScan {
            ids: &["41"],
            counts: &[four_seed_count()],
            seeds: NOISE_SEEDS,
            own: "ch8-four's seed",
            flights: "ch8-four and its control flown",
            fixed: "starts, disks",
            search: None,
            test: "coop::four_keep_the_collision_radius_over_noise_seeds",
        },
    );
    fidelity::check_section(
        "ch8",
        "[Z] Ch. 8 — cooperative tracking (specs/ch8-coop.mission, ch8-noncoop.mission, ch8-four.mission)",
        &rows,
    );
}

/// Bug (a): the §8.1.3 subset keeps every §8.1.4 collision term (whose restricted circle r_ca
/// lies outside its own 3σ circle) and still drops a threat whose 3σ circle misses the point.
/// Oracle: the full map's sum (`Ptem::value`), term by term.
#[test]
fn subset_keeps_collision_terms_and_drops_far_threats() {
    use sortie_engine::plan::{CollisionForm, MeanLaw, collision_sigma_m};
    use sortie_engine::{LocalSubset, Ptem};
    let p = base();
    let fr = p.map.fr_per_m2;
    let sigma = collision_sigma_m(fr, R_CA, CollisionForm::OneD).unwrap();
    assert!(3.0 * sigma < R_CA, "σ {sigma}");
    let mut m = Ptem::new(&p.map);
    let far = [60_000.0, 60_000.0];
    m.push_circular(MeanLaw::Fixed { at_m: far }, sigma);
    let sub = LocalSubset::new(&m, 0.0, 3.0);
    for d in [0.0, 0.5 * R_CA, 0.9 * R_CA, R_CA, 1.5 * R_CA] {
        let q = [far[0] + d, far[1]];
        let full = m.value(q, 0.0);
        assert!(full > 0.0);
        assert_eq!(sub.value(q), full, "at {d} m");
    }
    // The map's own threats: 3.5 σ from r1's mean (σ 1.2 km) only r1 is near, and it is dropped.
    let base_map = Ptem::new(&p.map);
    let sub = LocalSubset::new(&base_map, 0.0, 3.0);
    let q = [1500.0 + 3.5 * 1200.0, -8500.0];
    assert!(sub.value(q) < base_map.value(q, 0.0));
}

/// The tie rule of `evaluate_disk` (§8.1.3: "ties nearest the target"; an empty disk gives r_t),
/// on the situation that made the replay part (kite at 657 s,
/// `pdf_subset_changes_the_result_measured`): the 3σ subset at a member far from every threat
/// keeps only a §8.1.4 term 2.8 km off, so f is below 1e-300 per m² over the whole disk
/// (oracle: the Gaussian written out, peak·exp(−d²/2σ²) at the disk's nearest point to the
/// term), and r_min must be r_t with d_min = 0 wherever r_t sits in the disk — before the fix it
/// was a boundary point picked by the tails' last bits.
#[test]
fn an_empty_disk_steers_at_the_target_point() {
    use sortie_engine::plan::{CollisionForm, MeanLaw, collision_sigma_m};
    use sortie_engine::teams::coop::evaluate_disk;
    use sortie_engine::{LocalSubset, Ptem};
    let p = base();
    let fr = p.map.fr_per_m2;
    let sigma = collision_sigma_m(fr, R_CA, CollisionForm::OneD).unwrap();
    let far = [60_000.0, 60_000.0];
    let mut m = Ptem::new(&p.map);
    let term = [far[0] - 2800.0, far[1]];
    m.push_circular(MeanLaw::Fixed { at_m: term }, sigma);
    let sub = LocalSubset::new(&m, 0.0, 3.0).snapshot_at(far);
    let radius = 526.0;
    let centre = [far[0] + 600.0, far[1]];
    let nearest = 2800.0 + 600.0 - radius;
    let peak = 1.0 / (2.0 * std::f64::consts::PI * sigma * sigma);
    assert!(peak * (-nearest * nearest / (2.0 * sigma * sigma)).exp() < 1e-300);
    for off in [[-521.0, 0.0], [0.0, 300.0], [-200.0, -250.0]] {
        let r_t = [centre[0] + off[0], centre[1] + off[1]];
        let e = evaluate_disk(&sub, centre, radius, r_t);
        assert_eq!((e.r_min, e.d_min), (r_t, 0.0), "r_t {r_t:?}: {e:?}");
    }
}
