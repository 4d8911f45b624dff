//! The guidance interface every strategy implements, and the factory from a Plan vehicle.
//!
//! A [`Strategy`] sees a read-only [`Context`] once per guidance period and returns an
//! [`Update`]: the command plus its explanation (decision state and the factors that chose it).
//! The loop calls [`Strategy::observe`] after every dynamics step (waypoint arrival, proximity
//! time), clamps every command into the admissible ranges (Eq. 4.1–4.10) and records it. A new
//! strategy (point search, gradient search, cooperative, virtual target, stand-off, CMOMMT)
//! implements this trait and adds one arm to [`build`]; the loop does not change.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Target prediction** ([Z] Ch. 6, Ch. 7; Z-9 i): strategies steer at the *estimate* the loop
//!   provides, never the truth; r̂_t(k+1) = r̂_t(k) + Ts V̂_t u(ψ̂_t). With the §5.1 estimator this
//!   is its own dead reckoning (5.14–5.15) over one period (Te = Ts); with §5.2 it is the linear
//!   term of the quadratic's extrapolation. [`Context`] needed nothing new.

//!
//! One file per strategy: TPS, SCH and SIM ([`tps`], Ch. 4), point search ([`point_search`],
//! Ch. 6), gradient search ([`gradient`], Ch. 7) with its heading cones ([`angle`]),
//! virtual-target tracking ([`virtual_target`], Ch. 9), stand-off tracking ([`standoff`]) and
//! CMOMMT observation ([`cmommt`]).

pub mod angle;
pub mod cmommt;
pub mod gradient;
pub mod guard;
pub mod point_search;
pub mod route;
pub mod standoff;
pub mod tps;
pub mod virtual_target;

use crate::error::EngineError;
use crate::estimation::TargetEstimate;
use crate::guidance::gradient::GradientSearch;
use crate::guidance::point_search::PointSearchStrategy;
use crate::guidance::standoff::StandoffStrategy;
use crate::guidance::tps::{Mode, WaypointStrategy};
use crate::guidance::virtual_target::VirtualTargetStrategy;
use crate::plan::{self, Guidance};
use crate::vehicle::{Command, State};
use crate::world::ptem::Ptem;

/// What a strategy may read at a guidance update.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// Mission time of the update.
    pub t: f64,
    /// Guidance period Ts.
    pub ts: f64,
    pub state: State,
    /// The vehicle's initial speed (SCH/SIM hold it).
    pub initial_speed: f64,
    pub limits: &'a plan::Limits,
    /// This vehicle's copy of the map (with collision terms, if any).
    pub ptem: &'a Ptem,
    /// The current estimate of the tracked target, if the strategy tracks one.
    pub target: Option<TargetEstimate>,
}

/// A command with its explanation.
#[derive(Debug, Clone, PartialEq)]
pub struct Update {
    pub command: Command,
    /// Decision state or case, e.g. "case-3".
    pub state: String,
    /// (factor, value) pairs in evaluation order, the values as numbers with the rule that
    /// prints them ([`crate::FactorValue`]; printed only when someone reads them).
    pub factors: Vec<crate::Factor>,
}

/// A guidance strategy.
pub trait Strategy: std::fmt::Debug + Send {
    /// The strategy name as written in specs.
    fn name(&self) -> &'static str;
    /// One guidance update.
    fn update(&mut self, ctx: &Context<'_>) -> Update;
    /// Called after every dynamics step with the new position.
    fn observe(&mut self, t: f64, p: [f64; 2]) {
        let _ = (t, p);
    }
    /// The task is done (e.g. the last waypoint reached); the vehicle stops being flown.
    fn finished(&self) -> bool {
        false
    }
    /// The vehicle was lost (a `lost at` member of a hierarchy team): it ended without doing
    /// its task, so its summary says `lost`, not `finished`.
    fn lost(&self) -> bool {
        false
    }
    /// The target this strategy tracks, whose estimate it needs.
    fn tracked_target(&self) -> Option<&str> {
        None
    }
    /// Radius of the proximity disk around the tracked target, where it has one.
    fn proximity_m(&self) -> Option<f64> {
        None
    }
    /// The virtual target this strategy pursues at `t`, where it makes up its own (Ch. 9): the
    /// loop records it in the target-estimate columns and times the proximity disk around it.
    fn virtual_target(&self, t: f64) -> Option<TargetEstimate> {
        let _ = t;
        None
    }
    /// The position of [`Strategy::virtual_target`] at `t` (the same bits), for the loop's
    /// proximity time at every dynamics step; a strategy may give it without the heading and
    /// speed.
    fn virtual_target_position(&self, t: f64) -> Option<[f64; 2]> {
        self.virtual_target(t).map(|e| e.p)
    }
    /// The hard zones and the area to plan around (waypoint strategies route around the zones,
    /// see [`route`]); called once before flight for every strategy except the map-blind
    /// SCH/SIM baselines. Every strategy's command also passes [`guard::Guard::filter`].
    fn route_around(&mut self, zones: &[plan::Zone], area: plan::Area) {
        let _ = (zones, area);
    }
    /// Whether [`Update::factors`] must be filled (default: yes). A flight whose decisions
    /// nobody reads (a Monte Carlo run, [`crate::FlyOptions::no_decisions`]) turns it off; a
    /// strategy may then leave the factors empty, and must command exactly the same.
    fn set_explain(&mut self, explain: bool) {
        let _ = explain;
    }
}

/// Build the strategy a vehicle flies alone (team members are built by their team, see
/// [`crate::teams`]); strategies not flyable yet are refused, never substituted. A `cmommt`
/// vehicle flies only as a member of its observation team.
pub fn build(v: &plan::Vehicle) -> Result<Box<dyn Strategy>, EngineError> {
    match &v.guidance {
        Guidance::Tps(w) => Ok(Box::new(WaypointStrategy::new(Mode::Tps, w)?)),
        Guidance::Sch(w) => Ok(Box::new(WaypointStrategy::new(Mode::Sch, w)?)),
        Guidance::Sim(w) => Ok(Box::new(WaypointStrategy::new(Mode::Sim, w)?)),
        Guidance::PointSearch(p) => Ok(Box::new(PointSearchStrategy::new(p))),
        Guidance::Gradient(g) => Ok(Box::new(GradientSearch::new(g))),
        Guidance::VirtualTarget(vt) => Ok(Box::new(VirtualTargetStrategy::new(v.start.at_m, vt))),
        Guidance::Standoff(s) => Ok(Box::new(StandoffStrategy::new(s))),
        Guidance::Cmommt(c) => Err(EngineError::InvalidPlan {
            message: format!(
                "vehicle `{}` flies cmommt with team `{}`, which is no observation team listing it",
                v.name, c.team
            ),
        }),
    }
}
