//! The deterministic multi-rate simulation loop.
//!
//! Rates: dynamics every `dynamics_step_s` (h), guidance every `step_s` (Ts, a whole number of
//! h), estimation every `estimation_period_s` (Te, rounded to a whole number of h), link
//! deliveries `delay_steps · Ts` after the measurement. Everything runs on integer tick counts
//! of h, in Plan order, single-threaded: the same Plan gives the same bits on any machine and
//! thread count (the only parallel code, PTEM grids, is row-independent).
//!
//! [`fly_with`] is the whole order of one tick, in phases (each a method of the loop's state):
//!
//! 1. set-up and validation, once ([`setup`]: predictions, rates, teams, strategies,
//!    estimators, the t = 0 target cue);
//! 2. team sensing and truth estimates ([`tick`]);
//! 3. per guidance tick (or recording tick): estimate → strategy update → clamp into the
//!    admissible ranges → record a [`Sample`](crate::Sample) and a [`Decision`](crate::Decision)
//!    ([`tick`]);
//! 4. per dynamics step: integrate vehicles and targets, accumulate exposure ∫ f dt (trapezoid at
//!    h, f in km⁻², Z-4) and path length, let the strategy observe (waypoint arrival),
//!    accumulate time in the proximity disk, end finished vehicles and teams ([`step`]);
//! 5. per estimation tick: measurements and link sends, then link deliveries ([`step`]);
//! 6. finishing: summaries and the [`Flight`] ([`setup`]).
//!
//! A finished vehicle stops being flown and gets a final sample at its finish time. The loop
//! ends at `duration_s` or when every vehicle has finished.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Exposure** ∫ f dt, f in km⁻², t in s (Z-4), trapezoid at the dynamics step; the
//!   time-averaged variant divides by the end time.
//! - **Target cue** ([resolution]; the dissertation's Ch. 7/8 runs begin with the UAV already
//!   tracking, and the source is silent on acquisition): at t = 0 every vehicle that tracks a
//!   target receives one cue of the target's true start state, time-stamped 0, as if handed
//!   off by the ground segment ([`TargetEstimator::cue`](crate::TargetEstimator::cue), applied uniformly by the loop, not
//!   sent over links). The §5.2 estimator takes it as its first window entry (σ of the
//!   vehicle's sensor) and, while it is the only entry, dead-reckons it with the start heading
//!   and speed (the target's laws at t = 0); the §5.1 estimator takes it as its first position
//!   (its heading is the unwrap reference and the pre-batch heading); truth ignores it.
//!   Measured: without it the [Z] §8.2.2 UAVs (4.1 km and 2.2 km away, sensors 2 km / 1.5 km) never
//!   acquire; with it every Ch. 6/7 flight changes from the first update on (guidance at t = 0
//!   now has an estimate, the window one more point): goldens re-blessed, the spec headers
//!   carry the new figures.
//! - **Collision terms** (§8.1.4): each vehicle's own PTEM copy adds a circular Gaussian (σ from
//!   Eq. 8.9, the smaller root, 1-D form as printed unless `form 2d`, Z-12; the term itself is
//!   the 2-D pdf of Eq. 3.10, so with the 1-D σ it reaches fr at ≈ 1.14 r_ca) per other active
//!   vehicle, its mean at that vehicle's position at the update (the source's "mean value always
//!   equal to the position of the other UAV", no link delay) and moving with its velocity at the
//!   update. ψ_min, V_SHR and State 9 see the terms at t (the source). Recorded PTEM values and
//!   exposure use the map without them. The terms of all vehicles are built once per update in
//!   one shared [`CollisionField`](crate::world::ptem::CollisionField) (a uniform grid over
//!   their means); each vehicle's map takes every term but its own from it, and an evaluation
//!   visits only the terms within ≈ 38.7 σ (plus drift), beyond which a term is exactly +0 in
//!   `f64`: the same bits as pushing all U − 1 terms into each map, near-linear instead of
//!   O(U²) per update (issue 16; `FlyOptions::collision_brute_force` keeps the scan as the
//!   tests' and benchmark's reference).

mod setup;
mod step;
mod tick;

use crate::error::EngineError;
use crate::plan::Plan;
use crate::trajectory::Flight;

use setup::Loop;

/// Options of a flight.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlyOptions {
    /// Also record a sample at every dynamics step (default: every guidance step).
    pub record_dynamics_steps: bool,
    /// Record no [`Decision`](crate::Decision)s and ask the strategies for no factors
    /// ([`crate::Strategy::set_explain`]): for flights only checked, never explained (a Monte
    /// Carlo run). The samples, summaries and every command are the same bits either way.
    pub no_decisions: bool,
    /// Give each vehicle's map its §8.1.4 collision terms one by one (every other vehicle's,
    /// O(U) per vehicle and update) instead of the shared [`CollisionField`](crate::world::ptem::CollisionField),
    /// which visits only the terms within reach. The same bits either way: this is the
    /// reference the tests compare the field with and the benchmark measures it against.
    pub collision_brute_force: bool,
}

/// Fly a Plan with default options.
pub fn fly(plan: &Plan) -> Result<Flight, EngineError> {
    fly_with(plan, &FlyOptions::default())
}

/// Fly a Plan.
pub fn fly_with(plan: &Plan, options: &FlyOptions) -> Result<Flight, EngineError> {
    let mut run = Loop::set_up(plan)?;
    run.collision_brute_force = options.collision_brute_force;
    if options.no_decisions {
        run.decisions = false;
        for r in run.runs.iter_mut() {
            r.strategy.set_explain(false);
        }
    }
    // Every vehicle's columns sized for the rows the flight will record (samples at guidance
    // ticks, or at every dynamics step, plus the last; decisions at guidance ticks), so they
    // are not regrown and copied on the way (issue 16: regrowing was ≈ 6 % of the
    // 1000-vehicle swarm). Capacity only; the finish shrinks what a vehicle that ended early
    // did not use.
    let rows = |ticks: u64| ticks.saturating_add(2).min(1 << 16) as usize;
    let updates = rows(run.total_ticks / run.n_sub.max(1));
    let samples = match options.record_dynamics_steps {
        true => rows(run.total_ticks),
        false => updates,
    };
    for r in run.runs.iter_mut() {
        r.traj.samples.reserve(samples);
        if run.decisions {
            r.traj.decisions.reserve(updates);
        }
    }
    let mut tick: u64 = 0;
    loop {
        let t = tick as f64 * run.h;
        let guidance_tick = tick.is_multiple_of(run.n_sub);
        let at_end = tick >= run.total_ticks || run.all_finished();
        run.sense_teams(t);
        run.refresh_truth_estimates(t);
        if guidance_tick || at_end || options.record_dynamics_steps {
            run.guide_and_record(t, guidance_tick && !at_end);
        }
        if at_end {
            break;
        }
        let next_tick = tick + 1;
        let t1 = next_tick as f64 * run.h;
        run.dynamics_step(t, t1)?;
        run.end_finished_teams(t1);
        if next_tick.is_multiple_of(run.te_ticks) {
            run.measure(next_tick, t1);
        }
        run.deliver(next_tick);
        tick = next_tick;
    }
    let t_end = tick as f64 * run.h;
    Ok(run.finish(t_end))
}
