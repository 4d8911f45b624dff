//! Phases 4 and 5 of the loop: the dynamics step t → t + h (integration, exposure, path length,
//! proximity time, finished vehicles and teams), then measurements and link deliveries.

use super::setup::{Loop, end_vehicle};
use crate::EngineError;
use crate::bearings::BearingMeasurement;
use crate::estimation::Measurement;
use crate::plan::{self, Estimator};
use crate::vehicle;

impl Loop<'_> {
    /// Phase 4: integrate targets and active vehicles from `t` to `t1`; a vehicle whose strategy
    /// is finished ends at `t1`.
    ///
    /// A target or vehicle whose state stops being finite stops the flight with
    /// [`EngineError::NotFinite`], naming the law (targets) or the commanded values (vehicles):
    /// a NaN position would make every later distance and verdict meaningless.
    pub fn dynamics_step(&mut self, t: f64, t1: f64) -> Result<(), EngineError> {
        let h = self.h;
        let base = &self.base;
        let target_p0: Vec<[f64; 2]> = self.targets.iter().map(|g| g.state.p).collect();
        for tg in self.targets.iter_mut() {
            tg.step(t, h);
            if let Some(cause) = tg.fault(t, t1) {
                return Err(EngineError::NotFinite {
                    entity: tg.name.clone(),
                    t_s: t1,
                    cause,
                });
            }
        }
        let targets = &self.targets;
        // Two passes (issue 16): integrate every active vehicle, then take the base map at all
        // their end positions at once ([`Ptem::values_into`]: the same bits as one
        // `base_value` each, its `exp`s vectorised), then each vehicle's exposure, length,
        // proximity and strategy hooks in vehicle order as before. A vehicle's step reads
        // only its own state and the targets', so the split changes no value; an error is
        // still the first vehicle (in order) that stops being finite.
        self.step_index.clear();
        self.step_starts.clear();
        self.step_points.clear();
        for (i, r) in self.runs.iter_mut().enumerate() {
            if r.end_time.is_some() {
                continue;
            }
            let p0 = r.state.p;
            let k = *r
                .lags
                .get_or_insert_with(|| vehicle::lag_factors(&r.spec.response, h));
            vehicle::step_with(&mut r.state, r.cmd, &r.spec.response, h, k);
            if !(r.state.p.iter().all(|x| x.is_finite())
                && r.state.heading.is_finite()
                && r.state.speed.is_finite())
            {
                return Err(EngineError::NotFinite {
                    entity: r.spec.name.clone(),
                    t_s: t1,
                    cause: format!(
                        "guidance `{}` commanded heading {} rad, speed {} m/s",
                        r.strategy.name(),
                        r.cmd.heading,
                        r.cmd.speed
                    ),
                });
            }
            self.step_index.push(i);
            self.step_starts.push(p0);
            self.step_points.push(r.state.p);
        }
        base.values_into(
            &self.step_points,
            t1,
            &mut self.step_values,
            &mut self.step_scratch,
        );
        let ends = self.step_index.iter().zip(&self.step_starts);
        for ((&i, &p0), &f1) in ends.zip(&self.step_values) {
            let r = &mut self.runs[i];
            // The end of the last step or the recording tick: remembered, not evaluated.
            let f0 = plan::per_m2_to_per_km2(r.base_value(base, p0, t));
            let p1 = r.state.p;
            r.f_memo = Some((t1, p1, f1));
            let f1 = plan::per_m2_to_per_km2(f1);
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
                    None => r.strategy.virtual_target_position(t1),
                };
                if let Some(q) = q
                    && (p1[0] - q[0]).hypot(p1[1] - q[1]) <= rp
                {
                    r.in_proximity += h;
                }
            }
            r.strategy.observe(t1, p1);
            if r.strategy.finished() {
                end_vehicle(r, base, t1);
            }
        }
        Ok(())
    }

    /// Team hooks after the dynamics step: a team whose task is done ends its members at `t1`.
    pub fn end_finished_teams(&mut self, t1: f64) {
        if !self.teams.is_empty() {
            let positions: Vec<[f64; 2]> = self.runs.iter().map(|r| r.state.p).collect();
            for tm in self.teams.iter_mut() {
                if tm.finished(t1, &positions) {
                    for &i in tm.members() {
                        if self.runs[i].end_time.is_none() {
                            end_vehicle(&mut self.runs[i], &self.base, t1);
                        }
                    }
                }
            }
        }
    }

    /// Phase 5, at an estimation tick (`tick`, time `t1`): every active sensing vehicle within
    /// range of its target measures it (own estimator) and sends it over its link to the
    /// vehicles tracking the same target within link range, delivered `delay` later.
    pub fn measure(&mut self, tick: u64, t1: f64) {
        let n_sub = self.n_sub;
        let delay_ticks = |v: &plan::Vehicle| v.link.map_or(0, |l| l.delay_steps as u64 * n_sub);
        let mut sent: Vec<(u64, usize, Measurement)> = Vec::new();
        let mut bearings_sent: Vec<(u64, usize, BearingMeasurement)> = Vec::new();
        for i in 0..self.runs.len() {
            let r = &mut self.runs[i];
            let (Some(ti), Some(sensor)) = (r.target_index, r.spec.sensor) else {
                continue;
            };
            if r.end_time.is_some() || matches!(r.spec.estimator, Estimator::Truth) {
                continue;
            }
            let q = self.targets[ti].state.p;
            if (r.state.p[0] - q[0]).hypot(r.state.p[1] - q[1]) > sensor.range_m {
                continue;
            }
            let z = r.noise.normal_pair();
            // [D] §3.1 (`estimator bearings`): the azimuth to the target with Gaussian noise (one
            // normal of the pair, the other unused, so the noise stream stays one pair a tick);
            // otherwise the position with noise per axis.
            let bearing = match r.spec.estimator {
                Estimator::Bearings { noise_rad, .. } => Some(BearingMeasurement {
                    t_s: t1,
                    from_m: r.state.p,
                    azimuth_rad: (q[1] - r.state.p[1]).atan2(q[0] - r.state.p[0])
                        + noise_rad * z[0],
                    sigma_rad: noise_rad,
                }),
                _ => None,
            };
            let m = Measurement {
                t_s: t1,
                p: [q[0] + sensor.noise_m * z[0], q[1] + sensor.noise_m * z[1]],
                sigma_m: sensor.noise_m,
            };
            if let Some(e) = r.estimator.as_mut() {
                match bearing {
                    Some(b) => e.measure_bearing(b),
                    None => e.measure_own(m),
                }
            }
            if let Some(link) = r.spec.link {
                let from = r.state.p;
                let delay = delay_ticks(r.spec);
                for (j, other) in self.runs.iter().enumerate() {
                    if j != i
                        && other.target_index == Some(ti)
                        && (other.state.p[0] - from[0]).hypot(other.state.p[1] - from[1])
                            <= link.range_m
                    {
                        match bearing {
                            Some(b) => bearings_sent.push((tick + delay, j, b)),
                            None => sent.push((tick + delay, j, m)),
                        }
                    }
                }
            }
        }
        self.inbox.extend(sent);
        self.bearing_inbox.extend(bearings_sent);
    }

    /// Link deliveries due at `tick`, in the order they were sent.
    pub fn deliver(&mut self, tick: u64) {
        let mut k = 0;
        while k < self.inbox.len() {
            if self.inbox[k].0 <= tick {
                let (_, j, m) = self.inbox.remove(k);
                if let Some(e) = self.runs[j].estimator.as_mut() {
                    e.measure_received(m);
                }
            } else {
                k += 1;
            }
        }
        let mut k = 0;
        while k < self.bearing_inbox.len() {
            if self.bearing_inbox[k].0 <= tick {
                let (_, j, b) = self.bearing_inbox.remove(k);
                if let Some(e) = self.runs[j].estimator.as_mut() {
                    e.measure_bearing(b);
                }
            } else {
                k += 1;
            }
        }
    }
}
