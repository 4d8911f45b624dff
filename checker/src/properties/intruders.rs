//! P0012/P0013: vehicles stay well clear of the intruders, and a loss that the vehicle could not
//! have sensed in time is reported as an undetectable encounter.
//!
//! The well-clear margin of each (vehicle, intruder) pair is the exact one of P0003
//! ([`super::separation::pairwise_well_clear`]) over the pair's common sample grid. When it is
//! lost at `t_loss`, the encounter was **detectable** when at some sample `t ≤ t_loss − t_req`
//! the intruder was within the vehicle's sensor range and within ±110° of its heading (the
//! ASTM F2411 field of regard of [D] §2.2). `t_req` is the manoeuvre time of the sense-and-avoid
//! sizing (Eq. D-7: the first whole second at which the turn at the vehicle's turn-rate limit
//! opens the miss distance to `dmod`, at the vehicle's speed at that sample) plus one guidance
//! step (the reaction delay D-8 allows). This is evaluated here from the recorded samples and
//! the spec, independently of the engine's avoidance logic.

use super::{common_positions, selected};
use crate::codes;
use crate::render::fmt_num;
use crate::track::Track;
use crate::verdict::{Outcome, Verdict, Witness};
use sortie_engine::plan::{Plan, Selection, SourceLoc, Vehicle, WellClear};
use sortie_engine::trajectory::{Flight, Trajectory};
use sortie_engine::vehicle::saa;

/// Half-width of the field of regard in azimuth, ±110° ([D] §2.2, ASTM F2411-04).
pub const FIELD_OF_REGARD_RAD: f64 = 110.0 * std::f64::consts::PI / 180.0;

const FT: f64 = 0.3048;

/// Eq. D-7's manoeuvre time (whole seconds) for a vehicle at `speed` turning at `turn_rate` to
/// open `miss_m`; infinite when the turn never opens it within 10 minutes.
pub fn manoeuvre_time_s(speed_mps: f64, turn_rate_radps: f64, miss_m: f64) -> f64 {
    let v = (speed_mps / FT).max(1e-6);
    let bank = (turn_rate_radps * v / saa::G_FTPS2).atan();
    saa::manoeuvre_time_s(v, bank, miss_m / FT, 600).map_or(f64::INFINITY, f64::from)
}

/// Why an encounter could not be sensed in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Undetectable {
    /// The vehicle has no sensor.
    NoSensor,
    /// Within range early enough, but never inside the field of regard then (from behind).
    OutsideFieldOfRegard,
    /// Never within the sensor range early enough (too fast for the range).
    BeyondRange,
}

/// Whether vehicle `tr` (its samples carry headings) sensed the intruder in time before `t_loss`.
pub fn detectable(
    vehicle: &Vehicle,
    tr: &Trajectory,
    intruder: &Track,
    t_loss: f64,
    miss_m: f64,
    step_s: f64,
) -> Result<f64, Undetectable> {
    let Some(sensor) = vehicle.sensor else {
        return Err(Undetectable::NoSensor);
    };
    let mut in_range = false;
    for s in &tr.samples {
        let t_req = manoeuvre_time_s(s.speed_mps, vehicle.limits.turn_rate_radps, miss_m) + step_s;
        if s.t_s > t_loss - t_req {
            break;
        }
        let q = intruder.position(s.t_s);
        let (dx, dy) = (q[0] - s.x_m, q[1] - s.y_m);
        if dx.hypot(dy) > sensor.range_m {
            continue;
        }
        in_range = true;
        let off = sortie_engine::vehicle::wrap_pi(dy.atan2(dx) - s.heading_rad).abs();
        if off <= FIELD_OF_REGARD_RAD {
            return Ok(s.t_s);
        }
    }
    Err(if in_range {
        Undetectable::OutsideFieldOfRegard
    } else {
        Undetectable::BeyondRange
    })
}

/// P0012/P0013 for every selected vehicle against every intruder.
pub fn check(
    plan: &Plan,
    flight: &Flight,
    sel: &Selection,
    wc: &WellClear,
    loc: SourceLoc,
) -> Vec<Verdict> {
    let mut out = vec![];
    if plan.intruders.is_empty() {
        let mut v = Verdict::new(
            "well_clear",
            "well_clear",
            codes::INTRUDER_NOT_WELL_CLEAR,
            Some(loc),
        );
        v.message = "the mission has no intruder: nothing to keep clear of".into();
        return vec![v];
    }
    for name in selected(plan, sel) {
        for intr in &plan.intruders {
            let vname = format!("well_clear({name}, {})", intr.name);
            let (Some(tr), Some(ti), Some(veh)) = (
                flight.trajectory(&name).filter(|t| !t.samples.is_empty()),
                flight
                    .trajectory(&intr.name)
                    .filter(|t| !t.samples.is_empty()),
                plan.vehicle(&name),
            ) else {
                out.push(Verdict::error(
                    &vname,
                    "well_clear",
                    codes::INTRUDER_NOT_WELL_CLEAR,
                    Some(loc),
                    format!("no trajectory for `{name}` or `{}`", intr.name),
                ));
                continue;
            };
            let tracks = [Track::from_trajectory(tr), Track::from_trajectory(ti)];
            let (grid, pos) = common_positions(&tracks);
            let r = super::separation::pairwise_well_clear(
                super::separation::Positions {
                    n: 2,
                    times: &grid,
                    positions: &pos,
                },
                wc,
            );
            let mut v = Verdict::new(
                &vname,
                "well_clear",
                codes::INTRUDER_NOT_WELL_CLEAR,
                Some(loc),
            );
            v.unit = "m".into();
            let Some(w) = r.worst else {
                v.message = "no common sample times: nothing to compare".into();
                out.push(v);
                continue;
            };
            v = v.with_margin(w.value, "m");
            v.worst_s = Some(w.t_s);
            v.witness = Some(Witness {
                vehicles: vec![name.clone(), intr.name.clone()],
                t_s: Some(w.t_s),
                position_m: Some(tracks[0].position(w.t_s)),
                threat: None,
            });
            match r.first_violation {
                None => {
                    v.message = format!(
                        "{name} stays well clear of {} (least margin {} m at t = {} s)",
                        intr.name,
                        fmt_num(w.value),
                        fmt_num(w.t_s)
                    );
                }
                Some(f) => {
                    v.outcome = Outcome::Fail;
                    v.first_violation_s = Some(f.t_s);
                    match detectable(veh, tr, &tracks[1], f.t_s, wc.dmod_m, plan.step_s) {
                        Ok(t_seen) => {
                            v.message = format!(
                                "{name} and {} are not well clear from t = {} s although {name} could sense it from t = {} s",
                                intr.name,
                                fmt_num(f.t_s),
                                fmt_num(t_seen)
                            );
                        }
                        Err(why) => {
                            v.code = codes::UNDETECTABLE_ENCOUNTER.into();
                            let why = match why {
                                Undetectable::NoSensor => format!("{name} carries no sensor"),
                                Undetectable::OutsideFieldOfRegard => format!(
                                    "{} stayed outside {name}'s ±110° field of regard while in range (from behind)",
                                    intr.name
                                ),
                                Undetectable::BeyondRange => format!(
                                    "{} came within {name}'s sensor range too late to turn (Eq. D-7 manoeuvre time plus one step)",
                                    intr.name
                                ),
                            };
                            v.message = format!(
                                "undetectable encounter: {name} and {} are not well clear from t = {} s; {why}",
                                intr.name,
                                fmt_num(f.t_s)
                            );
                        }
                    }
                }
            }
            out.push(v);
        }
    }
    out
}
