//! The [D] §3.2 stand-off group: members fly the LVF stand-off strategy
//! ([`crate::guidance::standoff`]) about the team's target with phase keeping (D-28/D-29); the
//! team senses every member's position at each tick and reports the phase error.

use std::sync::{Arc, Mutex};

use crate::error::EngineError;
use crate::guidance::Strategy;
use crate::guidance::standoff::{GroupShared, StandoffStrategy};
use crate::plan::{self, Plan, Vec2};
use crate::teams::{TeamBehaviour, TeamSummary};
use crate::vehicle::State;

/// [D] §3.2 stand-off group: members fly the LVF about the same target with phase keeping
/// (D-28/D-29). Members must fly `standoff` guidance; the team's radius, direction and target
/// replace the member's own.
#[derive(Debug)]
pub struct StandoffGroupTeam {
    name: String,
    members: Vec<usize>,
    names: Vec<String>,
    group: plan::StandoffGroup,
    shared: Arc<Mutex<GroupShared>>,
    /// From this time on, |θ − θ_D| is averaged into the summary (the second half of the run).
    settle_s: f64,
    err_sum: f64,
    err_max: f64,
    err_n: u64,
}

impl StandoffGroupTeam {
    pub fn new(
        plan: &Plan,
        team: &plan::Team,
        group: &plan::StandoffGroup,
    ) -> Result<Self, EngineError> {
        let mut members = Vec::with_capacity(team.members.len());
        for m in &team.members {
            let i = crate::teams::member_index(plan, &team.name, m)?;
            if !matches!(plan.vehicles[i].guidance, plan::Guidance::Standoff(_)) {
                return Err(EngineError::UnsupportedTeam {
                    team: team.name.clone(),
                    kind: format!("standoff-group with member `{m}` not flying standoff"),
                });
            }
            members.push(i);
        }
        let n = members.len();
        let shared = GroupShared {
            positions: members
                .iter()
                .map(|&i| plan.vehicles[i].start.at_m)
                .collect(),
            phase_error: vec![f64::NAN; n],
        };
        Ok(StandoffGroupTeam {
            name: team.name.clone(),
            members,
            names: team.members.clone(),
            group: group.clone(),
            shared: Arc::new(Mutex::new(shared)),
            settle_s: 0.5 * plan.duration_s,
            err_sum: 0.0,
            err_max: 0.0,
            err_n: 0,
        })
    }
}

impl TeamBehaviour for StandoffGroupTeam {
    fn name(&self) -> &str {
        &self.name
    }

    fn members(&self) -> &[usize] {
        &self.members
    }

    fn member_strategy(&self, v: &plan::Vehicle) -> Option<Result<Box<dyn Strategy>, EngineError>> {
        let slot = self.names.iter().position(|n| n == &v.name)?;
        Some(Ok(Box::new(StandoffStrategy::group_member(
            &self.group,
            Arc::clone(&self.shared),
            slot,
        ))))
    }

    fn sense(&mut self, t: f64, vehicles: &[State], _targets: &[State]) {
        let mut sh = self.shared.lock().expect("group state");
        for (slot, &i) in self.members.iter().enumerate() {
            sh.positions[slot] = vehicles[i].p;
        }
        if t >= self.settle_s {
            for e in sh.phase_error.iter().filter(|e| e.is_finite()) {
                self.err_sum += e.abs();
                self.err_max = self.err_max.max(e.abs());
                self.err_n += 1;
            }
        }
    }

    fn finished(&mut self, _t: f64, _positions: &[Vec2]) -> bool {
        false
    }

    fn summary(&self) -> Option<TeamSummary> {
        let mut s = TeamSummary::new(&self.name, "standoff-group");
        if self.err_n > 0 {
            s.metrics.insert(
                "phase_error_mean_deg".into(),
                (self.err_sum / self.err_n as f64).to_degrees(),
            );
            s.metrics
                .insert("phase_error_max_deg".into(), self.err_max.to_degrees());
        }
        s.metrics
            .insert("theta_D_deg".into(), 360.0 / self.members.len() as f64);
        Some(s)
    }
}
