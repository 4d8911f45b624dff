//! Phases 2 and 3 of the loop: what happens at a tick before the dynamics step — team sensing,
//! truth estimates, and (at guidance and recording ticks) guidance and recording.

use super::setup::{Loop, VehicleRun};
use crate::estimation::{TargetEstimate, TruthEstimator};
use crate::guidance::Context;
use crate::plan::{self, Estimator, MeanLaw};
use crate::trajectory::{FactorValue, SampleRef};
use crate::vehicle::{Limits, State};
use crate::world::ptem::{CollisionField, Ptem};
use std::sync::Arc;

/// The §8.1.4 collision term of a vehicle in state `s` at `t`: a circular Gaussian whose mean is
/// its position at `t`, moving with its velocity then.
fn collision_law(s: &State, t: f64) -> MeanLaw {
    let (sn, cs) = libm::sincos(s.heading);
    let vel = [s.speed * cs, s.speed * sn];
    MeanLaw::Velocity {
        at_m: [s.p[0] - vel[0] * t, s.p[1] - vel[1] * t],
        velocity_mps: vel,
    }
}

/// Every active vehicle's collision term at `t` in one [`CollisionField`] (vehicle order), and
/// for each vehicle its own term's index in it (`None` for a vehicle no longer flown). The
/// grid's cells are the cutoff radius of the guidance snapshots of `base` (1e-9 · min(fmax, fr),
/// the strategies' cutoff), the query most made.
fn collision_field(
    positions: &[(State, bool)],
    sigma: f64,
    t: f64,
    base: &Ptem,
) -> (Arc<CollisionField>, Vec<Option<usize>>) {
    let mut laws = Vec::with_capacity(positions.len());
    let mut index = Vec::with_capacity(positions.len());
    for (s, active) in positions {
        if *active {
            index.push(Some(laws.len()));
            laws.push(collision_law(s, t));
        } else {
            index.push(None);
        }
    }
    let eps = 1e-9 * base.fmax.unwrap_or(base.fr).min(base.fr);
    (
        Arc::new(CollisionField::with_cutoff(laws, sigma, t, eps)),
        index,
    )
}

/// The brute-force reference of the shared field ([`crate::FlyOptions::collision_brute_force`]):
/// this vehicle's copy of the map at `t`, the base map plus one §8.1.4 collision term per other
/// active vehicle (`positions`: every vehicle's state and whether it is still flown) pushed one
/// by one, made in `own` (the vehicle's copy of the base map, kept between updates: only its
/// collision terms are replaced). What the loop did before the field: O(U) terms per vehicle.
fn own_map_brute_force<'m>(
    own: &'m mut Option<Ptem>,
    base: &Ptem,
    sigma: f64,
    positions: &[(State, bool)],
    i: usize,
    t: f64,
) -> &'m Ptem {
    let p = own.get_or_insert_with(|| base.clone());
    p.clear_circular();
    for (j, (s, active)) in positions.iter().enumerate() {
        if j != i && *active {
            p.push_circular(collision_law(s, t), sigma);
        }
    }
    p
}

/// This vehicle's copy of the map at `t`: the base map plus the shared field of every active
/// vehicle's collision term but its own (`own_index`), made in `own` (kept between updates:
/// only the field is replaced). The same bits as [`own_map_brute_force`] at every point and
/// time ([`CollisionField`]), with an evaluation visiting only the terms within reach.
fn own_map<'m>(
    own: &'m mut Option<Ptem>,
    base: &Ptem,
    field: &Arc<CollisionField>,
    own_index: Option<usize>,
) -> &'m Ptem {
    let p = own.get_or_insert_with(|| base.clone());
    p.set_collision_field(field.clone(), own_index);
    p
}

/// One guidance update of vehicle `r` on map `ptem`: the strategy's command, passed through the
/// vehicle's hard constraints ([`crate::guidance::guard`]: zones, area, the `intruders` it
/// senses) and clamped into the admissible ranges, becomes the vehicle's command and is recorded
/// as a [`Decision`](crate::Decision).
/// Without `record` (a flight nobody explains) neither the guard's factors nor the decision are
/// made; the command is the same.
fn guide(r: &mut VehicleRun<'_>, ptem: &Ptem, t: f64, ts: f64, intruders: &[State], record: bool) {
    let ctx = Context {
        t,
        ts,
        state: r.state,
        initial_speed: r.spec.start.speed_mps,
        limits: &r.spec.limits,
        ptem,
        target: r.estimate,
    };
    let mut up = r.strategy.update(&ctx);
    if let Some(g) = r.guard.as_mut() {
        g.sense(&r.state, intruders);
        let (cmd, why) = g.filter(t, ts, &r.state, up.command);
        if let Some(why) = why {
            if record {
                up.factors.push(("guard", why.into()));
                up.factors.push((
                    "guard_deflection_deg",
                    FactorValue::deg(crate::vehicle::wrap_pi(cmd.heading - up.command.heading), 1),
                ));
                if !g.sensed().is_empty() {
                    up.factors
                        .push(("intruders_sensed", FactorValue::count(g.sensed().len())));
                }
            }
            up.command = cmd;
        }
    }
    let adm = r.spec.limits.admissible(r.state.speed, ts);
    let cmd = adm.clamp(r.state.heading, up.command);
    r.cmd = cmd;
    if !record {
        r.last_state = Some(up.state);
        return;
    }
    let mut factors = up.factors;
    if cmd != up.command {
        factors.push(("clamped", "true".into()));
    }
    r.traj
        .decisions
        .push_update(t, &up.state, factors, cmd.heading, cmd.speed);
    r.last_state = Some(up.state);
}

/// Record vehicle `r`'s sample at `t`.
fn record_vehicle(r: &mut VehicleRun<'_>, base: &Ptem, t: f64) {
    let f = r.base_value(base, r.state.p, t);
    let pursued = r.estimate.or_else(|| r.strategy.virtual_target(t));
    r.traj.samples.push_ref(SampleRef {
        t_s: t,
        x_m: r.state.p[0],
        y_m: r.state.p[1],
        z_m: r.spec.start.alt_m,
        heading_rad: r.state.heading,
        speed_mps: r.state.speed,
        heading_cmd_rad: Some(r.cmd.heading),
        speed_cmd_mps: Some(r.cmd.speed),
        ptem_per_km2: plan::per_m2_to_per_km2(f),
        region: base.classify(f),
        state: r.last_state.as_deref(),
        target_est_x_m: pursued.map(|e| e.p[0]),
        target_est_y_m: pursued.map(|e| e.p[1]),
    });
}

impl Loop<'_> {
    /// Team sensing (see [`crate::teams`]): every vehicle's and target's state at `t`.
    pub fn sense_teams(&mut self, t: f64) {
        if !self.teams.is_empty() {
            let vs: Vec<State> = self.runs.iter().map(|r| r.state).collect();
            let ts: Vec<State> = self.targets.iter().map(|g| g.state).collect();
            for tm in self.teams.iter_mut() {
                tm.sense(t, &vs, &ts);
            }
        }
    }

    /// Truth estimates for vehicles that use them: the tracked target's true state at `t`.
    pub fn refresh_truth_estimates(&mut self, t: f64) {
        for r in self.runs.iter_mut() {
            if let (Some(ti), Some(est)) = (r.target_index, r.estimator.as_mut())
                && matches!(r.spec.estimator, Estimator::Truth)
            {
                let s = self.targets[ti].state;
                let mut te = TruthEstimator::default();
                te.set(TargetEstimate {
                    t_s: t,
                    p: s.p,
                    heading: s.heading,
                    speed: s.speed,
                });
                *est = Box::new(te);
            }
        }
    }

    /// Phase 3, at a guidance or recording tick `t`: every active vehicle's estimate, its
    /// guidance update when `guide_now` (a guidance tick before the end), and every vehicle's and
    /// target's sample.
    pub fn guide_and_record(&mut self, t: f64, guide_now: bool) {
        let brute_force = self.collision_brute_force;
        let intruders: Vec<State> = self.targets[self.plan.targets.len()..]
            .iter()
            .map(|g| g.state)
            .collect();
        let positions: Vec<(State, bool)> = self
            .runs
            .iter()
            .map(|r| (r.state, r.end_time.is_none()))
            .collect();
        let field = match self.collision_sigma {
            Some(sigma) if guide_now && positions.len() > 1 && !brute_force => {
                Some(collision_field(&positions, sigma, t, &self.base))
            }
            _ => None,
        };
        for (i, r) in self.runs.iter_mut().enumerate() {
            if r.end_time.is_some() {
                continue;
            }
            if let Some(est) = r.estimator.as_mut() {
                r.estimate = est.estimate(t);
            }
            if guide_now {
                let intruders = &intruders[..];
                match self.collision_sigma {
                    Some(sigma) if positions.len() > 1 => {
                        let mut own = r.own_map.take();
                        let map = match &field {
                            Some((f, index)) => own_map(&mut own, &self.base, f, index[i]),
                            None => {
                                own_map_brute_force(&mut own, &self.base, sigma, &positions, i, t)
                            }
                        };
                        guide(r, map, t, self.plan.step_s, intruders, self.decisions);
                        r.own_map = own;
                    }
                    _ => guide(
                        r,
                        &self.base,
                        t,
                        self.plan.step_s,
                        intruders,
                        self.decisions,
                    ),
                }
            }
            record_vehicle(r, &self.base, t);
        }
        for (ts, tr) in self.targets.iter().zip(self.target_trajs.iter_mut()) {
            let f = self.base.value(ts.state.p, t);
            tr.samples.push_ref(SampleRef {
                t_s: t,
                x_m: ts.state.p[0],
                y_m: ts.state.p[1],
                z_m: None,
                heading_rad: ts.state.heading,
                speed_mps: ts.state.speed,
                heading_cmd_rad: None,
                speed_cmd_mps: None,
                ptem_per_km2: plan::per_m2_to_per_km2(f),
                region: self.base.classify(f),
                state: None,
                target_est_x_m: None,
                target_est_y_m: None,
            });
        }
    }
}
