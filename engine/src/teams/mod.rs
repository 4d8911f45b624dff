//! Team behaviours: the loop's one hook for teams.
//!
//! A [`TeamBehaviour`] may build its members' strategies with the team's context (a rendezvous
//! member's virtual target is re-planned for the team's point and time) and is consulted after
//! every dynamics step; when it reports its task done, the loop ends every member as finished.
//! [`build`] turns the Plan's teams into behaviours (every kind is flyable; a team's own checks
//! may still refuse with [`EngineError::UnsupportedTeam`]). Before guidance at every dynamics tick
//! (t = 0 included) a team may [`TeamBehaviour::sense`] every vehicle's and target's true state
//! (stand-off phasing, CMOMMT sensing); its [`TeamBehaviour::summary`] goes into
//! [`crate::Flight::teams`].
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Team sensing**: the loop calls [`TeamBehaviour::sense`] before guidance at every
//!   dynamics tick with every vehicle's and target's true state; what a team may use is its own
//!   rule (documented on it). Team figures of merit go into [`Flight::teams`](crate::Flight::teams) ([`TeamSummary`]).

pub mod coop;
pub mod hierarchy;
pub mod rendezvous;
pub mod standoff_group;

use crate::error::EngineError;
use crate::guidance::Strategy;
use crate::guidance::cmommt::ObservationTeam;
use crate::plan::{self, Plan, TeamKind, Vec2};
use crate::teams::coop::CoopTrackingTeam;
use crate::teams::hierarchy::HierarchyTeam;
use crate::teams::rendezvous::RendezvousTeam;
use crate::teams::standoff_group::StandoffGroupTeam;
pub use crate::trajectory::TeamSummary;
use crate::vehicle::State;

/// What the loop asks of a team.
pub trait TeamBehaviour: std::fmt::Debug + Send {
    fn name(&self) -> &str;
    /// Indices into `plan.vehicles` of the members.
    fn members(&self) -> &[usize];
    /// The strategy vehicle `v` flies as a member (`None`: not a member, build it alone).
    fn member_strategy(&self, v: &plan::Vehicle) -> Option<Result<Box<dyn Strategy>, EngineError>>;
    /// After the dynamics step to `t`, with every vehicle's position (Plan order): `true` ends
    /// every member at `t` as finished.
    fn finished(&mut self, t: f64, positions: &[Vec2]) -> bool;
    /// Before guidance at tick time `t` (also t = 0 and the final tick): every vehicle's and
    /// every target's true state (Plan order). What the team may use of it is its own rule.
    fn sense(&mut self, t: f64, vehicles: &[State], targets: &[State]) {
        let _ = (t, vehicles, targets);
    }
    /// The team's figures of merit for the run summary.
    fn summary(&self) -> Option<TeamSummary> {
        None
    }
}

/// The stable name of a team kind, as written in specs.
/// The index in `plan.vehicles` of team `team`'s member `member`; an invalid plan naming both
/// when there is no such vehicle (every team kind resolves its members with this).
pub fn member_index(plan: &Plan, team: &str, member: &str) -> Result<usize, EngineError> {
    plan.vehicles
        .iter()
        .position(|v| v.name == member)
        .ok_or_else(|| EngineError::InvalidPlan {
            message: format!("team `{team}`: unknown member `{member}`"),
        })
}

pub fn kind_name(kind: &TeamKind) -> &'static str {
    match kind {
        TeamKind::CoopTracking(_) => "coop-tracking",
        TeamKind::Rendezvous(_) => "rendezvous",
        TeamKind::StandoffGroup(_) => "standoff-group",
        TeamKind::Observation(_) => "observation",
        TeamKind::Hierarchy(_) => "hierarchy",
    }
}

/// The Plan's teams as behaviours; kinds not flyable yet are refused, never substituted.
pub fn build(plan: &Plan) -> Result<Vec<Box<dyn TeamBehaviour>>, EngineError> {
    let mut teams: Vec<Box<dyn TeamBehaviour>> = Vec::with_capacity(plan.teams.len());
    for team in &plan.teams {
        match &team.kind {
            TeamKind::Rendezvous(rv) => teams.push(Box::new(RendezvousTeam::new(plan, team, rv)?)),
            TeamKind::StandoffGroup(g) => {
                teams.push(Box::new(StandoffGroupTeam::new(plan, team, g)?))
            }
            TeamKind::Observation(o) => teams.push(Box::new(ObservationTeam::new(plan, team, o)?)),
            TeamKind::CoopTracking(c) => {
                teams.push(Box::new(CoopTrackingTeam::new(plan, team, c)?))
            }
            TeamKind::Hierarchy(h) => teams.push(Box::new(HierarchyTeam::new(plan, team, h)?)),
        }
    }
    Ok(teams)
}
