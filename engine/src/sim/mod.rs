//! The deterministic multi-rate simulation loop.
//!
//! Rates: dynamics every `dynamics_step_s` (h), guidance every `step_s` (Ts, a whole number of
//! h), estimation every `estimation_period_s` (Te, rounded to a whole number of h), link
//! deliveries `delay_steps · Ts` after the measurement. Everything runs on integer tick counts
//! of h, in Plan order, single-threaded: the same Plan gives the same bits on any machine and
//! thread count (the only parallel code, PTEM grids, is row-independent).
//!
//! Per guidance update and vehicle: estimate → strategy update → clamp into the admissible
//! ranges → record a [`Sample`] and a [`Decision`]. Per dynamics step: integrate vehicles and
//! targets, accumulate exposure ∫ f dt (trapezoid at h, f in km⁻², Z-4) and path length, let the
//! strategy observe (waypoint arrival), accumulate time in the proximity disk, take
//! measurements at estimation ticks. A finished vehicle stops being flown and gets a final
//! sample at its finish time. The loop ends at `duration_s` or when every vehicle has finished.

use crate::error::EngineError;
use crate::estimation::{
    HeadingSpeedEstimator, Measurement, PositionEstimator, TargetEstimate, TargetEstimator,
    TruthEstimator,
};
use crate::guidance::{self, Context, Strategy};
use crate::plan::{self, Estimator, MeanLaw, Plan};
use crate::teams;
use crate::trajectory::{Decision, EntityKind, Flight, Sample, Trajectory, VehicleSummary};
use crate::vehicle::noise::Noise;
use crate::vehicle::{self, Command, Limits, State};
use crate::world::ptem::Ptem;
use crate::world::target::TargetSim;

/// Options of a flight.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlyOptions {
    /// Also record a sample at every dynamics step (default: every guidance step).
    pub record_dynamics_steps: bool,
}

/// Fly a Plan with default options.
pub fn fly(plan: &Plan) -> Result<Flight, EngineError> {
    fly_with(plan, &FlyOptions::default())
}

#[derive(Debug)]
struct VehicleRun<'a> {
    spec: &'a plan::Vehicle,
    strategy: Box<dyn Strategy>,
    estimator: Option<Box<dyn TargetEstimator>>,
    target_index: Option<usize>,
    noise: Noise,
    state: State,
    cmd: Command,
    last_state: Option<String>,
    estimate: Option<TargetEstimate>,
    traj: Trajectory,
    exposure: f64,
    target_exposure: f64,
    length: f64,
    in_proximity: f64,
    end_time: Option<f64>,
}

/// End a vehicle's flight at `t` with a final sample in state "finished".
fn finish(r: &mut VehicleRun<'_>, base: &Ptem, t: f64) {
    r.end_time = Some(t);
    let p = r.state.p;
    let f = base.value(p, t);
    let pursued = r.estimate.or_else(|| r.strategy.virtual_target(t));
    r.traj.samples.push(Sample {
        t_s: t,
        x_m: p[0],
        y_m: p[1],
        z_m: r.spec.start.alt_m,
        heading_rad: r.state.heading,
        speed_mps: r.state.speed,
        heading_cmd_rad: Some(r.cmd.heading),
        speed_cmd_mps: Some(r.cmd.speed),
        ptem_per_km2: plan::per_m2_to_per_km2(f),
        region: base.classify(f),
        state: Some("finished".into()),
        target_est_x_m: pursued.map(|e| e.p[0]),
        target_est_y_m: pursued.map(|e| e.p[1]),
    });
}

fn invalid(message: impl Into<String>) -> EngineError {
    EngineError::InvalidPlan {
        message: message.into(),
    }
}

/// Fly a Plan.
pub fn fly_with(plan: &Plan, options: &FlyOptions) -> Result<Flight, EngineError> {
    // Predictions are independent of the loop (they need no vehicle): computed first, so a plan
    // that cannot be predicted fails before flying.
    let predictions = plan
        .predictions
        .iter()
        .map(|p| crate::predict::predict(plan, p))
        .collect::<Result<Vec<_>, _>>()?;
    let h = plan.dynamics_step_s;
    if !(plan.step_s > 0.0 && h > 0.0 && plan.duration_s >= 0.0 && plan.estimation_period_s > 0.0) {
        return Err(invalid(
            "step, dynamics step and estimation period must be positive",
        ));
    }
    let n_sub = (plan.step_s / h).round() as u64;
    if n_sub == 0 || ((n_sub as f64) * h - plan.step_s).abs() > 1e-9 * plan.step_s {
        return Err(invalid(format!(
            "dynamics step {h} s does not divide the guidance step {} s",
            plan.step_s
        )));
    }
    let te_ticks = ((plan.estimation_period_s / h).round() as u64).max(1);
    // Teams: the one hook (see [`crate::teams`]); kinds not flyable yet are refused there.
    let mut teams = teams::build(plan)?;
    let base = Ptem::new(&plan.map);
    let collision_sigma = plan
        .map
        .collision
        .and_then(|c| plan::collision_sigma_m(plan.map.fr_per_m2, c.radius_m, c.form));

    let mut targets: Vec<TargetSim> = plan.targets.iter().map(TargetSim::new).collect();
    let mut target_trajs: Vec<Trajectory> = plan
        .targets
        .iter()
        .map(|t| Trajectory {
            entity: t.name.clone(),
            kind: EntityKind::Target,
            samples: vec![],
            decisions: vec![],
        })
        .collect();

    let mut runs: Vec<VehicleRun> = Vec::with_capacity(plan.vehicles.len());
    for v in &plan.vehicles {
        let mut of_team = teams
            .iter()
            .filter_map(|tm| tm.member_strategy(v).map(|s| (tm.name(), s)));
        let strategy = match (of_team.next(), of_team.next()) {
            (Some(_), Some((second, _))) => {
                return Err(invalid(format!(
                    "vehicle `{}` is a member of more than one flyable team (also `{second}`)",
                    v.name
                )));
            }
            (Some((_, s)), None) => s?,
            (None, _) => guidance::build(v)?,
        };
        drop(of_team);
        let target_index = match strategy.tracked_target() {
            Some(name) => Some(
                plan.targets
                    .iter()
                    .position(|t| t.name == name)
                    .ok_or_else(|| invalid(format!("unknown target `{name}`")))?,
            ),
            None => None,
        };
        let estimator: Option<Box<dyn TargetEstimator>> =
            target_index.map(|_| -> Box<dyn TargetEstimator> {
                match v.estimator {
                    Estimator::Truth => Box::new(TruthEstimator::default()),
                    Estimator::HeadingSpeed { batch } => {
                        Box::new(HeadingSpeedEstimator::new(batch as usize))
                    }
                    Estimator::Position { window } => {
                        Box::new(PositionEstimator::new(window as usize))
                    }
                }
            });
        let state = State {
            p: v.start.at_m,
            heading: vehicle::wrap_pi(v.start.heading_rad),
            speed: v.start.speed_mps,
        };
        runs.push(VehicleRun {
            spec: v,
            strategy,
            estimator,
            target_index,
            noise: Noise::new(plan.seed, &v.name),
            state,
            cmd: Command {
                heading: state.heading,
                speed: state.speed,
            },
            last_state: None,
            estimate: None,
            traj: Trajectory {
                entity: v.name.clone(),
                kind: EntityKind::Vehicle,
                samples: vec![],
                decisions: vec![],
            },
            exposure: 0.0,
            target_exposure: 0.0,
            length: 0.0,
            in_proximity: 0.0,
            end_time: None,
        });
    }

    // Target cue (crate docs, "Target cue"): at t = 0 every vehicle that tracks a target gets
    // its true start state once, as if handed off by the ground segment.
    for r in runs.iter_mut() {
        if let (Some(ti), Some(est)) = (r.target_index, r.estimator.as_mut()) {
            let s = targets[ti].state;
            let sigma = r.spec.sensor.map_or(1.0, |s| s.noise_m);
            est.cue(
                TargetEstimate {
                    t_s: 0.0,
                    p: s.p,
                    heading: s.heading,
                    speed: s.speed,
                },
                sigma,
            );
        }
    }

    // Link messages in flight: (delivery tick, receiver, measurement).
    let mut inbox: Vec<(u64, usize, Measurement)> = Vec::new();
    let delay_ticks = |v: &plan::Vehicle| v.link.map_or(0, |l| l.delay_steps as u64 * n_sub);

    let total_ticks = (plan.duration_s / h).round() as u64;
    let mut tick: u64 = 0;
    loop {
        let t = tick as f64 * h;
        let guidance_tick = tick.is_multiple_of(n_sub);
        let all_done = runs.iter().all(|r| r.end_time.is_some());
        let at_end = tick >= total_ticks || all_done;

        // Team sensing (see [`crate::teams`]): every vehicle's and target's state at t.
        if !teams.is_empty() {
            let vs: Vec<State> = runs.iter().map(|r| r.state).collect();
            let ts: Vec<State> = targets.iter().map(|g| g.state).collect();
            for tm in teams.iter_mut() {
                tm.sense(t, &vs, &ts);
            }
        }

        // Truth estimates for vehicles that use them.
        for r in runs.iter_mut() {
            if let (Some(ti), Some(est)) = (r.target_index, r.estimator.as_mut())
                && matches!(r.spec.estimator, Estimator::Truth)
            {
                let s = targets[ti].state;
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

        if guidance_tick || at_end || options.record_dynamics_steps {
            // Guidance (only on guidance ticks) and recording.
            let positions: Vec<(State, bool)> = runs
                .iter()
                .map(|r| (r.state, r.end_time.is_none()))
                .collect();
            for (i, r) in runs.iter_mut().enumerate() {
                if r.end_time.is_some() {
                    continue;
                }
                if let Some(est) = r.estimator.as_mut() {
                    r.estimate = est.estimate(t);
                }
                let own_ptem;
                let ptem = match collision_sigma {
                    Some(sigma) if positions.len() > 1 => {
                        let mut p = base.clone();
                        for (j, (s, active)) in positions.iter().enumerate() {
                            if j != i && *active {
                                let (sn, cs) = libm::sincos(s.heading);
                                let vel = [s.speed * cs, s.speed * sn];
                                p.push_circular(
                                    MeanLaw::Velocity {
                                        at_m: [s.p[0] - vel[0] * t, s.p[1] - vel[1] * t],
                                        velocity_mps: vel,
                                    },
                                    sigma,
                                );
                            }
                        }
                        own_ptem = p;
                        &own_ptem
                    }
                    _ => &base,
                };
                if guidance_tick && !at_end {
                    let ctx = Context {
                        t,
                        ts: plan.step_s,
                        state: r.state,
                        initial_speed: r.spec.start.speed_mps,
                        limits: &r.spec.limits,
                        ptem,
                        target: r.estimate,
                    };
                    let up = r.strategy.update(&ctx);
                    let adm = r.spec.limits.admissible(r.state.speed, plan.step_s);
                    let cmd = adm.clamp(r.state.heading, up.command);
                    let mut factors = up.factors;
                    if cmd != up.command {
                        factors.push(("clamped".into(), "true".into()));
                    }
                    r.cmd = cmd;
                    r.last_state = Some(up.state.clone());
                    r.traj.decisions.push(Decision {
                        t_s: t,
                        state: up.state,
                        factors,
                        heading_cmd_rad: cmd.heading,
                        speed_cmd_mps: cmd.speed,
                    });
                }
                let f = base.value(r.state.p, t);
                let pursued = r.estimate.or_else(|| r.strategy.virtual_target(t));
                r.traj.samples.push(Sample {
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
                    state: r.last_state.clone(),
                    target_est_x_m: pursued.map(|e| e.p[0]),
                    target_est_y_m: pursued.map(|e| e.p[1]),
                });
            }
            for (ts, tr) in targets.iter().zip(target_trajs.iter_mut()) {
                let f = base.value(ts.state.p, t);
                tr.samples.push(Sample {
                    t_s: t,
                    x_m: ts.state.p[0],
                    y_m: ts.state.p[1],
                    z_m: None,
                    heading_rad: ts.state.heading,
                    speed_mps: ts.state.speed,
                    heading_cmd_rad: None,
                    speed_cmd_mps: None,
                    ptem_per_km2: plan::per_m2_to_per_km2(f),
                    region: base.classify(f),
                    state: None,
                    target_est_x_m: None,
                    target_est_y_m: None,
                });
            }
        }
        if at_end {
            break;
        }

        // Dynamics step t → t + h.
        let t1 = (tick + 1) as f64 * h;
        let target_p0: Vec<[f64; 2]> = targets.iter().map(|g| g.state.p).collect();
        for tg in targets.iter_mut() {
            tg.step(t, h);
        }
        for r in runs.iter_mut() {
            if r.end_time.is_some() {
                continue;
            }
            let p0 = r.state.p;
            let f0 = plan::per_m2_to_per_km2(base.value(p0, t));
            vehicle::step(&mut r.state, r.cmd, &r.spec.response, h);
            let p1 = r.state.p;
            let f1 = plan::per_m2_to_per_km2(base.value(p1, t1));
            r.exposure += 0.5 * (f0 + f1) * h;
            if let Some(ti) = r.target_index {
                let g0 = plan::per_m2_to_per_km2(base.value(target_p0[ti], t));
                let g1 = plan::per_m2_to_per_km2(base.value(targets[ti].state.p, t1));
                r.target_exposure += 0.5 * (g0 + g1) * h;
            }
            r.length += (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
            if let Some(rp) = r.strategy.proximity_m() {
                let q = match r.target_index {
                    Some(ti) => Some(targets[ti].state.p),
                    None => r.strategy.virtual_target(t1).map(|e| e.p),
                };
                if let Some(q) = q
                    && (p1[0] - q[0]).hypot(p1[1] - q[1]) <= rp
                {
                    r.in_proximity += h;
                }
            }
            r.strategy.observe(t1, p1);
            if r.strategy.finished() {
                finish(r, &base, t1);
            }
        }
        // Team hooks: a team whose task is done ends its members.
        if !teams.is_empty() {
            let positions: Vec<[f64; 2]> = runs.iter().map(|r| r.state.p).collect();
            for tm in teams.iter_mut() {
                if tm.finished(t1, &positions) {
                    for &i in tm.members() {
                        if runs[i].end_time.is_none() {
                            finish(&mut runs[i], &base, t1);
                        }
                    }
                }
            }
        }
        // Measurements at estimation ticks, and link deliveries.
        let next_tick = tick + 1;
        if next_tick.is_multiple_of(te_ticks) {
            let mut sent: Vec<(u64, usize, Measurement)> = Vec::new();
            for i in 0..runs.len() {
                let r = &mut runs[i];
                let (Some(ti), Some(sensor)) = (r.target_index, r.spec.sensor) else {
                    continue;
                };
                if r.end_time.is_some() || matches!(r.spec.estimator, Estimator::Truth) {
                    continue;
                }
                let q = targets[ti].state.p;
                if (r.state.p[0] - q[0]).hypot(r.state.p[1] - q[1]) > sensor.range_m {
                    continue;
                }
                let z = r.noise.normal_pair();
                let m = Measurement {
                    t_s: t1,
                    p: [q[0] + sensor.noise_m * z[0], q[1] + sensor.noise_m * z[1]],
                    sigma_m: sensor.noise_m,
                };
                if let Some(e) = r.estimator.as_mut() {
                    e.measure_own(m);
                }
                if let Some(link) = r.spec.link {
                    let from = r.state.p;
                    let delay = delay_ticks(r.spec);
                    for (j, other) in runs.iter().enumerate() {
                        if j != i
                            && other.target_index == Some(ti)
                            && (other.state.p[0] - from[0]).hypot(other.state.p[1] - from[1])
                                <= link.range_m
                        {
                            sent.push((next_tick + delay, j, m));
                        }
                    }
                }
            }
            inbox.extend(sent);
        }
        let mut k = 0;
        while k < inbox.len() {
            if inbox[k].0 <= next_tick {
                let (_, j, m) = inbox.remove(k);
                if let Some(e) = runs[j].estimator.as_mut() {
                    e.measure_received(m);
                }
            } else {
                k += 1;
            }
        }
        tick = next_tick;
    }

    let t_end = tick as f64 * h;
    let mut trajectories = Vec::with_capacity(runs.len() + target_trajs.len());
    let mut summaries = Vec::with_capacity(runs.len());
    for r in runs {
        let end = r.end_time.unwrap_or(t_end);
        summaries.push(VehicleSummary {
            name: r.spec.name.clone(),
            strategy: r.strategy.name().to_string(),
            exposure: r.exposure,
            exposure_mean: if end > 0.0 { r.exposure / end } else { 0.0 },
            length_m: r.length,
            end_time_s: end,
            time_in_proximity_s: r.strategy.proximity_m().map(|_| r.in_proximity),
            finished: r.end_time.is_some(),
            target_exposure: r.target_index.map(|_| r.target_exposure),
        });
        trajectories.push(r.traj);
    }
    trajectories.extend(target_trajs);
    let teams = teams.iter().filter_map(|tm| tm.summary()).collect();
    Ok(Flight {
        mission: plan.name.clone(),
        seed: plan.seed,
        trajectories,
        summaries,
        predictions,
        teams,
    })
}
