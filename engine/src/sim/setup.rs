//! Phases 1 and 6 of the loop: set-up and validation, and finishing (the run's summaries).

use crate::error::EngineError;
use crate::estimation::{
    HeadingSpeedEstimator, Measurement, PositionEstimator, TargetEstimate, TargetEstimator,
    TruthEstimator,
};
use crate::guidance::guard::Guard;
use crate::guidance::{self, Strategy};
use crate::plan::{self, Estimator, Plan};
use crate::predict::PredictionOutput;
use crate::teams::{self, TeamBehaviour};
use crate::trajectory::{EntityKind, Flight, SampleRef, Trajectory, VehicleSummary};
use crate::vehicle::noise::Noise;
use crate::vehicle::{self, Command, State};
use crate::world::ptem::Ptem;
use crate::world::target::TargetSim;

/// One vehicle in flight.
#[derive(Debug)]
pub(super) struct VehicleRun<'a> {
    pub spec: &'a plan::Vehicle,
    pub strategy: Box<dyn Strategy>,
    pub estimator: Option<Box<dyn TargetEstimator>>,
    pub target_index: Option<usize>,
    pub noise: Noise,
    pub state: State,
    pub cmd: Command,
    pub last_state: Option<String>,
    pub estimate: Option<TargetEstimate>,
    pub traj: Trajectory,
    pub exposure: f64,
    pub target_exposure: f64,
    pub length: f64,
    pub in_proximity: f64,
    pub end_time: Option<f64>,
    /// The hard constraints its commands pass through (none for the SCH/SIM baselines).
    pub guard: Option<Guard>,
    /// The last base-map value asked for this vehicle ([`VehicleRun::base_value`]).
    pub f_memo: Option<(f64, [f64; 2], f64)>,
    /// Its own copy of the map, where the map has collision terms (`tick::own_map`).
    pub own_map: Option<Ptem>,
    /// Its lags' decay over one dynamics step ([`vehicle::lag_factors`]), once computed.
    pub lags: Option<(f64, f64)>,
}

impl VehicleRun<'_> {
    /// `base.value(p, t)`, remembered for the last (t, p) asked: the end of one dynamics step,
    /// the start of the next and the recording tick between them ask the same (t, p), so the
    /// map is evaluated once for the three (the same call: the same bits).
    pub fn base_value(&mut self, base: &Ptem, p: [f64; 2], t: f64) -> f64 {
        let same = |(t0, p0, _): &(f64, [f64; 2], f64)| {
            t0.to_bits() == t.to_bits()
                && p0[0].to_bits() == p[0].to_bits()
                && p0[1].to_bits() == p[1].to_bits()
        };
        match self.f_memo {
            Some(m) if same(&m) => m.2,
            _ => {
                let f = base.value(p, t);
                self.f_memo = Some((t, p, f));
                f
            }
        }
    }
}

/// The loop's state between phases.
#[derive(Debug)]
pub(super) struct Loop<'a> {
    pub plan: &'a Plan,
    /// Dynamics step h.
    pub h: f64,
    /// Dynamics steps per guidance step (Ts / h).
    pub n_sub: u64,
    /// Dynamics steps per estimation period (Te / h, at least 1).
    pub te_ticks: u64,
    /// Dynamics steps in the mission.
    pub total_ticks: u64,
    pub teams: Vec<Box<dyn TeamBehaviour>>,
    /// The map without collision terms (recorded values, exposure).
    pub base: Ptem,
    /// σ of the §8.1.4 collision terms, where the map has them.
    pub collision_sigma: Option<f64>,
    /// [`crate::FlyOptions::collision_brute_force`].
    pub collision_brute_force: bool,
    pub targets: Vec<TargetSim>,
    pub target_trajs: Vec<Trajectory>,
    pub runs: Vec<VehicleRun<'a>>,
    /// Link messages in flight: (delivery tick, receiver, measurement).
    pub inbox: Vec<(u64, usize, Measurement)>,
    /// Bearings in flight over links (`estimator bearings`), as `inbox`.
    pub bearing_inbox: Vec<(u64, usize, crate::bearings::BearingMeasurement)>,
    pub predictions: Vec<PredictionOutput>,
    /// Whether guidance updates are recorded as [`crate::Decision`]s
    /// ([`crate::FlyOptions::no_decisions`]).
    pub decisions: bool,
    /// The dynamics step's buffers, kept between steps: the active vehicles' indices, start
    /// and end positions, their base-map values at the end, and the exponents of
    /// [`Ptem::values_into`].
    pub step_index: Vec<usize>,
    pub step_starts: Vec<[f64; 2]>,
    pub step_points: Vec<[f64; 2]>,
    pub step_values: Vec<f64>,
    pub step_scratch: Vec<f64>,
}

pub(super) fn invalid(message: impl Into<String>) -> EngineError {
    EngineError::InvalidPlan {
        message: message.into(),
    }
}

/// End a vehicle's flight at `t` with a final sample in state "finished".
pub(super) fn end_vehicle(r: &mut VehicleRun<'_>, base: &Ptem, t: f64) {
    r.end_time = Some(t);
    let p = r.state.p;
    let f = r.base_value(base, p, t);
    let pursued = r.estimate.or_else(|| r.strategy.virtual_target(t));
    r.traj.samples.push_ref(SampleRef {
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
        state: Some("finished"),
        target_est_x_m: pursued.map(|e| e.p[0]),
        target_est_y_m: pursued.map(|e| e.p[1]),
    });
}

/// The strategy vehicle `v` flies: its team's if it is a member of one (of at most one), else
/// its own ([`guidance::build`]).
fn strategy_of(
    teams: &[Box<dyn TeamBehaviour>],
    v: &plan::Vehicle,
) -> Result<Box<dyn Strategy>, EngineError> {
    let mut of_team = teams
        .iter()
        .filter_map(|tm| tm.member_strategy(v).map(|s| (tm.name(), s)));
    match (of_team.next(), of_team.next()) {
        (Some(_), Some((second, _))) => Err(invalid(format!(
            "vehicle `{}` is a member of more than one flyable team (also `{second}`)",
            v.name
        ))),
        (Some((_, s)), None) => s,
        (None, _) => guidance::build(v),
    }
}

/// A vehicle ready to fly: strategy, tracked target and estimator, start state.
fn vehicle_run<'a>(
    plan: &'a Plan,
    teams: &[Box<dyn TeamBehaviour>],
    v: &'a plan::Vehicle,
) -> Result<VehicleRun<'a>, EngineError> {
    let mut strategy = strategy_of(teams, v)?;
    // The map-blind Ch. 4 baselines keep no constraint (the compiler warns, W0601).
    let baseline = matches!(v.guidance, plan::Guidance::Sch(_) | plan::Guidance::Sim(_));
    if !baseline {
        strategy.route_around(&plan.map.zones, plan.area);
    }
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
                Estimator::Position { window } => Box::new(PositionEstimator::new(window as usize)),
                Estimator::Bearings { q_m2ps3, .. } => {
                    // Team mates' bearings of one instant are all in after the longest link
                    // delay of the mission (delays are counted in guidance steps).
                    let hold = plan
                        .vehicles
                        .iter()
                        .filter_map(|u| u.link)
                        .map(|l| l.delay_steps as f64 * plan.step_s)
                        .fold(0.0, f64::max);
                    Box::new(crate::bearings::BearingEstimator::new(q_m2ps3, hold))
                }
            }
        });
    let state = State {
        p: v.start.at_m,
        heading: vehicle::wrap_pi(v.start.heading_rad),
        speed: v.start.speed_mps,
    };
    Ok(VehicleRun {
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
        traj: Trajectory::new(v.name.clone(), EntityKind::Vehicle),
        exposure: 0.0,
        target_exposure: 0.0,
        length: 0.0,
        in_proximity: 0.0,
        end_time: None,
        guard: (!baseline).then(|| Guard::new(plan, v)),
        f_memo: None,
        own_map: None,
        lags: None,
    })
}

impl<'a> Loop<'a> {
    /// Phase 1: validate the rates, build teams and vehicles, give the t = 0 target cue.
    pub fn set_up(plan: &'a Plan) -> Result<Loop<'a>, EngineError> {
        // Predictions are independent of the loop (they need no vehicle): computed first, so a
        // plan that cannot be predicted fails before flying.
        let predictions = plan
            .predictions
            .iter()
            .map(|p| crate::predict::predict(plan, p))
            .collect::<Result<Vec<_>, _>>()?;
        let h = plan.dynamics_step_s;
        if !(plan.step_s > 0.0
            && h > 0.0
            && plan.duration_s >= 0.0
            && plan.estimation_period_s > 0.0)
        {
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
        let teams = teams::build(plan)?;
        let base = Ptem::new(&plan.map);
        let collision_sigma = plan
            .map
            .collision
            .and_then(|c| plan::collision_sigma_m(plan.map.fr_per_m2, c.radius_m, c.form));
        // Intruders fly like targets, after them (target indices stay the Plan's).
        let targets: Vec<TargetSim> = plan
            .targets
            .iter()
            .chain(&plan.intruders)
            .map(TargetSim::new)
            .collect();
        let target_trajs: Vec<Trajectory> = plan
            .targets
            .iter()
            .map(|t| (t, EntityKind::Target))
            .chain(plan.intruders.iter().map(|t| (t, EntityKind::Intruder)))
            .map(|(t, kind)| Trajectory::new(t.name.clone(), kind))
            .collect();
        let mut runs: Vec<VehicleRun> = Vec::with_capacity(plan.vehicles.len());
        for v in &plan.vehicles {
            runs.push(vehicle_run(plan, &teams, v)?);
        }
        let mut run = Loop {
            plan,
            h,
            n_sub,
            te_ticks,
            total_ticks: (plan.duration_s / h).round() as u64,
            teams,
            base,
            collision_sigma,
            collision_brute_force: false,
            targets,
            target_trajs,
            runs,
            inbox: Vec::new(),
            bearing_inbox: Vec::new(),
            predictions,
            decisions: true,
            step_index: Vec::new(),
            step_starts: Vec::new(),
            step_points: Vec::new(),
            step_values: Vec::new(),
            step_scratch: Vec::new(),
        };
        run.cue_targets();
        Ok(run)
    }

    /// Target cue ([`crate::sim`], "Target cue"): at t = 0 every vehicle that tracks a target gets
    /// its true start state once, as if handed off by the ground segment.
    fn cue_targets(&mut self) {
        for r in self.runs.iter_mut() {
            if let (Some(ti), Some(est)) = (r.target_index, r.estimator.as_mut()) {
                let s = self.targets[ti].state;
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
    }

    /// Every vehicle has finished its task.
    pub fn all_finished(&self) -> bool {
        self.runs.iter().all(|r| r.end_time.is_some())
    }

    /// Phase 6: the summaries and the [`Flight`], the loop having stopped at `t_end`.
    pub fn finish(self, t_end: f64) -> Flight {
        let mut trajectories = Vec::with_capacity(self.runs.len() + self.target_trajs.len());
        let mut summaries = Vec::with_capacity(self.runs.len());
        for r in self.runs {
            let end = r.end_time.unwrap_or(t_end);
            summaries.push(VehicleSummary {
                name: r.spec.name.clone(),
                strategy: r.strategy.name().to_string(),
                exposure: r.exposure,
                exposure_mean: if end > 0.0 { r.exposure / end } else { 0.0 },
                length_m: r.length,
                end_time_s: end,
                time_in_proximity_s: r.strategy.proximity_m().map(|_| r.in_proximity),
                finished: r.end_time.is_some() && !r.strategy.lost(),
                lost: r.strategy.lost(),
                target_exposure: r.target_index.map(|_| r.target_exposure),
            });
            trajectories.push(r.traj);
        }
        trajectories.extend(self.target_trajs);
        // The columns grew by doubling: give the spare capacity back (issue 16's memory figure).
        for tr in &mut trajectories {
            tr.shrink_to_fit();
        }
        let teams = self.teams.iter().filter_map(|tm| tm.summary()).collect();
        Flight {
            mission: self.plan.name.clone(),
            seed: self.plan.seed,
            trajectories,
            summaries,
            predictions: self.predictions,
            teams,
        }
    }
}
