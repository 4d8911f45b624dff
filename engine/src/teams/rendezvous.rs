//! The [Z] §9.2 rendezvous team: every member flies virtual-target tracking re-planned for the
//! team's point and time ([`VirtualTargetStrategy::rendezvous`], the re-planning rules in
//! [`crate::guidance::virtual_target`]); at the first dynamics step with t ≥ T_rv the team ends
//! every member when all are within the rendezvous proximity of the point.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Rendezvous** ([Z] §9.2, Z-15):
//!   - The loop's one team hook is [`TeamBehaviour`](crate::TeamBehaviour) ([`crate::teams::build`]): a team builds its
//!     members' strategies with its context and is asked after every dynamics step whether its
//!     task is done. Members must fly `virtual-target` (otherwise `UnsupportedTeam`); a vehicle
//!     in two flyable teams is an invalid plan. Other team kinds stay refused.
//!   - Each member's VT is re-planned at t = k·T_u < T_rv (first at t = 0) from the UAV's current
//!     position: ψ_VT = atan2(y_g − y, x_g − x), V_VT = |r_g − r|/(T_rv − t), clipped at Vmax.
//!     The member's own cruise speed is unused; its r_p and gains are used. No re-plan at or
//!     after T_rv.
//!   - Below Vmin (Z-15: (8.5, 13) km needs 12.5 m/s < 20 m/s; (−9, −5) km needs 19.65 m/s):
//!     [`BelowVmin::Detour`](crate::BelowVmin::Detour) (default) — the VT flies at Vmin over two straight legs of total
//!     length Vmin·(T_rv − t), corner on the perpendicular bisector of r–r_g (isosceles), on the
//!     side where f (this member's map at t) is lower, left on a tie; so it still reaches the
//!     point at T_rv at a speed the UAV can fly. [`BelowVmin::Loiter`](crate::BelowVmin::Loiter) (the straight line at
//!     V_VT < Vmin) was measured and rejected: loitering about the VT needs r_p above the
//!     minimum turn radius Vmin/turn rate = 115 m, so with r_p ≤ 100 m the UAV weaves hundreds of
//!     metres from it (r1 346.8 m / 228.8 m from the point at T_rv for r_p = 100 / 50 m).
//!     Decisions record vt_replanned, vt_required_mps and vt_speed_clip (none, vmax,
//!     below-vmin, below-vmin-detour).
//!   - Arrival: at the first dynamics step with t ≥ T_rv the team measures every member's
//!     distance to the point; if all are within the rendezvous proximity, every member ends
//!     there (summary `finished`, final sample "finished"); otherwise they fly on about the
//!     point (their VTs sit at it) and are not finished.
//!   - Collision avoidance is the loop's existing §8.1.4 terms (`map.collision`), nothing
//!     rendezvous-specific. Measured: with r_ca = 10 m (σ ≈ 2.4 m) they are practically
//!     invisible to the tracker as printed (Factor 1 looks ≈ 180 m ahead; ∇f vanishes beyond
//!     ≈ 15 m): r1 and r2 came within 7 m; the Factor-1 collision look-ahead (in [`crate::sim`]) keeps ≥ 10 m.
//!   - The tracker's State-4 equilibrium behind a VT it can match is the rear rim of D_p
//!     (K_e e/Ts ≈ 0.01 m/s), so members arrive ≈ r_p from the point: r_p must be well below
//!     the rendezvous proximity.

use crate::error::EngineError;
use crate::guidance::Strategy;
use crate::guidance::virtual_target::{BelowVmin, RendezvousPlan, VirtualTargetStrategy};
use crate::plan::{self, Vec2};
use crate::teams::TeamBehaviour;

/// The Ch. 9 rendezvous team (see the module docs).
#[derive(Debug, Clone)]
pub struct RendezvousTeam {
    name: String,
    members: Vec<usize>,
    names: Vec<String>,
    rv: plan::Rendezvous,
    checked: bool,
    /// Each member's distance to the point at the first step with t ≥ T_rv.
    pub arrival_distances_m: Vec<f64>,
}

impl RendezvousTeam {
    pub fn new(
        plan: &plan::Plan,
        team: &plan::Team,
        rv: &plan::Rendezvous,
    ) -> Result<RendezvousTeam, EngineError> {
        let mut members = Vec::with_capacity(team.members.len());
        for m in &team.members {
            let i = crate::teams::member_index(plan, &team.name, m)?;
            if !matches!(plan.vehicles[i].guidance, plan::Guidance::VirtualTarget(_)) {
                return Err(EngineError::UnsupportedTeam {
                    team: team.name.clone(),
                    kind: format!(
                        "rendezvous with a `{}` member (members fly virtual-target)",
                        plan.vehicles[i].guidance.strategy_name()
                    ),
                });
            }
            members.push(i);
        }
        if !(rv.replan_s > 0.0 && rv.time_s > 0.0 && rv.proximity_m > 0.0) {
            return Err(EngineError::InvalidPlan {
                message: format!(
                    "team `{}`: rendezvous time, replan period and proximity must be positive",
                    team.name
                ),
            });
        }
        Ok(RendezvousTeam {
            name: team.name.clone(),
            members,
            names: team.members.clone(),
            rv: rv.clone(),
            checked: false,
            arrival_distances_m: vec![],
        })
    }
}

impl TeamBehaviour for RendezvousTeam {
    fn name(&self) -> &str {
        &self.name
    }

    fn members(&self) -> &[usize] {
        &self.members
    }

    fn member_strategy(&self, v: &plan::Vehicle) -> Option<Result<Box<dyn Strategy>, EngineError>> {
        let plan::Guidance::VirtualTarget(vt) = &v.guidance else {
            return None;
        };
        if !self.names.contains(&v.name) {
            return None;
        }
        let rv = RendezvousPlan {
            at_m: self.rv.at_m,
            time_s: self.rv.time_s,
            replan_s: self.rv.replan_s,
            speed_max_mps: v.limits.speed_max_mps,
            speed_min_mps: v.limits.speed_min_mps,
            below_vmin: BelowVmin::default(),
        };
        Some(Ok(Box::new(VirtualTargetStrategy::rendezvous(
            v.start.at_m,
            vt,
            rv,
        ))))
    }

    fn finished(&mut self, t: f64, positions: &[Vec2]) -> bool {
        if self.checked || t < self.rv.time_s - 1e-9 * self.rv.time_s {
            return false;
        }
        self.checked = true;
        let g = self.rv.at_m;
        self.arrival_distances_m = self
            .members
            .iter()
            .map(|&i| (positions[i][0] - g[0]).hypot(positions[i][1] - g[1]))
            .collect();
        self.arrival_distances_m
            .iter()
            .all(|&d| d <= self.rv.proximity_m)
    }
}
