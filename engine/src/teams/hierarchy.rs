//! The [D] §4.1 hierarchy: a team agent, sub-team leaders and vehicle agents.
//!
//! - **Team agent** (§4.1.1): tessellates the plane into regular hexagons ([`Tiling`]) whose
//!   diameter (twice the circumradius) is the communication range R, so every two points of a
//!   tile are within R of each other (the circle of diameter R is the ideal cell, the hexagon
//!   inscribed in it its best tiling approximation). A member belongs to the sub-team of the tile
//!   holding its start position. The team agent announces the tasks to the sub-team leaders and
//!   runs the auction ([`auction`]).
//! - **Sub-team leader** (§4.1.2): the lowest-ordered operational member of the sub-team
//!   (absolute ordering = the team's `members` order), so succession needs no consensus: when
//!   the leader is lost the next member in order leads ([`leader`]). The leader bids, reports
//!   the loss from giving up each vehicle ([`give_up_loss`]), and reschedules the unfinished
//!   tasks of a member that becomes non-operational.
//! - **Vehicle agent** (§4.1.3): flies its queue (the tasks it was given, in order, then its own
//!   waypoints) with its own waypoint guidance (`tps`, `sch` or `sim`,
//!   [`crate::guidance::tps`]), rebuilt on the new queue whenever the queue changes.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Auction**: a sequential single-item auction in task order. For each task every sub-team
//!   leader bids the marginal cost of its best operational member: the straight-line distance
//!   from the end of that member's current plan (its last task, or its position) to the task,
//!   i.e. the travel distance the task adds. The lowest bid wins (ties: lower sub-team, then lower
//!   member order) and the task is appended to that member's plan. This is the greedy
//!   marginal-cost assignment over all members; it is not optimal in general (the test measures
//!   its ratio to the brute-force optimum).
//! - **Spare UAVs** (members that won no task) stay with their sub-team as reserves; they bid in
//!   every rescheduling. A spare traded to another sub-team would lower none of its plans: at
//!   every task of the sequential auction the spare's bid was already in the running.
//! - **Give-up loss** (the sub-team's "potential decrease on mission performance" if it gave up a
//!   vehicle): the increase of the sub-team's planned travel distance when that member's tasks
//!   are re-auctioned among the others of the sub-team, in order; infinite when no other member
//!   remains. Reported in the decisions (`give-up loss`).
//! - **Loss and rescheduling**: a member `lost at t_L` stops being operational at the first tick
//!   t ≥ t_L and ends at the next dynamics step. Its unfinished tasks return to the pool; the
//!   sub-team leader (after succession) gives each, in order, to the operational member of the
//!   sub-team with the least marginal cost from its current plan end; if the sub-team has none,
//!   the task is re-auctioned to the other sub-teams as above. A task nobody can take is
//!   recorded as unassigned. A member whose queue is done ends and takes no more tasks.
//! - **Task done**: when its vehicle comes within the task's proximity (the waypoint rule).

use std::sync::{Arc, Mutex};

use crate::error::EngineError;
use crate::guidance::tps::{Mode, WaypointStrategy};
use crate::guidance::{Context, Strategy, Update};
use crate::plan::{self, Plan, Vec2};
use crate::teams::{TeamBehaviour, TeamSummary};
use crate::trajectory::{Factor, FactorValue, NumFmt};
use crate::vehicle::State;

const SQRT3: f64 = 1.732_050_807_568_877_2;

/// A pointy-top regular hexagon tessellation of the plane with circumradius `s`, one tile
/// centred on `origin`. Tiles are named by axial coordinates (q, r).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tiling {
    pub origin: Vec2,
    /// Circumradius = side; the tile's diameter is 2 s.
    pub s: f64,
}

impl Tiling {
    /// Tiles whose diameter is the communication range R (s = R / 2).
    pub fn for_range(origin: Vec2, comm_range_m: f64) -> Tiling {
        Tiling {
            origin,
            s: 0.5 * comm_range_m,
        }
    }

    pub fn centre(&self, (q, r): (i64, i64)) -> Vec2 {
        let (q, r) = (q as f64, r as f64);
        [
            self.origin[0] + self.s * SQRT3 * (q + 0.5 * r),
            self.origin[1] + self.s * 1.5 * r,
        ]
    }

    /// The six vertices, counter-clockwise from the one at −30°.
    pub fn vertices(&self, tile: (i64, i64)) -> [Vec2; 6] {
        let c = self.centre(tile);
        std::array::from_fn(|k| {
            let a = (60.0 * k as f64 - 30.0).to_radians();
            [c[0] + self.s * a.cos(), c[1] + self.s * a.sin()]
        })
    }

    /// The tile holding `p` (cube rounding of the fractional axial coordinates).
    pub fn tile_of(&self, p: Vec2) -> (i64, i64) {
        let x = p[0] - self.origin[0];
        let y = p[1] - self.origin[1];
        let qf = (SQRT3 / 3.0 * x - y / 3.0) / self.s;
        let rf = (2.0 / 3.0 * y) / self.s;
        let sf = -qf - rf;
        let (mut q, mut r, s) = (qf.round(), rf.round(), sf.round());
        let (dq, dr, ds) = ((q - qf).abs(), (r - rf).abs(), (s - sf).abs());
        if dq > dr && dq > ds {
            q = -r - s;
        } else if dr > ds {
            r = -q - s;
        }
        (q as i64, r as i64)
    }

    /// The tiles that may meet the rectangle `area`: every tile whose centre lies within one
    /// circumradius of it (a superset of the tiles meeting it), in (r, q) order.
    pub fn covering(&self, area: &plan::Area) -> Vec<(i64, i64)> {
        let (x0, x1) = (area.x_min_m, area.x_max_m);
        let (y0, y1) = (area.y_min_m, area.y_max_m);
        let r_lo = ((y0 - self.s - self.origin[1]) / (1.5 * self.s)).floor() as i64 - 1;
        let r_hi = ((y1 + self.s - self.origin[1]) / (1.5 * self.s)).ceil() as i64 + 1;
        let mut out = Vec::new();
        for r in r_lo..=r_hi {
            let off = 0.5 * r as f64;
            let q_lo = ((x0 - self.s - self.origin[0]) / (SQRT3 * self.s) - off).floor() as i64 - 1;
            let q_hi = ((x1 + self.s - self.origin[0]) / (SQRT3 * self.s) - off).ceil() as i64 + 1;
            for q in q_lo..=q_hi {
                let c = self.centre((q, r));
                let dx = (x0 - c[0]).max(0.0).max(c[0] - x1);
                let dy = (y0 - c[1]).max(0.0).max(c[1] - y1);
                if dx.hypot(dy) <= self.s {
                    out.push((q, r));
                }
            }
        }
        out
    }
}

fn dist(a: Vec2, b: Vec2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// One member as the auction sees it: where its plan ends and whether it can take tasks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bidder {
    pub sub_team: usize,
    pub end: Vec2,
    pub operational: bool,
}

/// The winner of one task among `bidders` (sequential single-item auction step): the
/// operational member with the least marginal distance to `task`, ties to the lower sub-team
/// then the lower member order; its bid. `None` when nobody is operational. `only` restricts the
/// bidders to one sub-team (a leader rescheduling within its own).
pub fn winner(bidders: &[Bidder], task: Vec2, only: Option<usize>) -> Option<(usize, f64)> {
    // Each leader's bid is its best member; the lowest bid wins.
    let mut best: Option<(usize, usize, f64)> = None; // (sub-team, member, bid)
    for (m, b) in bidders.iter().enumerate() {
        if !b.operational || only.is_some_and(|s| s != b.sub_team) {
            continue;
        }
        let c = dist(b.end, task);
        let better = match best {
            None => true,
            Some((s, bm, bc)) => c < bc || (c == bc && (b.sub_team, m) < (s, bm)),
        };
        if better {
            best = Some((b.sub_team, m, c));
        }
    }
    best.map(|(_, m, c)| (m, c))
}

/// The sequential single-item auction of `tasks` (in order) among `bidders`: for each task the
/// index of the winning member (or `None`) and its bid. Bidders' plan ends move to the tasks won.
pub fn auction(bidders: &mut [Bidder], tasks: &[Vec2]) -> Vec<Option<(usize, f64)>> {
    tasks
        .iter()
        .map(|&t| {
            let w = winner(bidders, t, None);
            if let Some((m, _)) = w {
                bidders[m].end = t;
            }
            w
        })
        .collect()
}

/// The leader of sub-team `sub`: its lowest-ordered operational member.
pub fn leader(bidders: &[Bidder], sub: usize) -> Option<usize> {
    bidders
        .iter()
        .position(|b| b.operational && b.sub_team == sub)
}

/// Travel distance of a plan from `start` through `points` in order.
pub fn plan_length(start: Vec2, points: &[Vec2]) -> f64 {
    let mut at = start;
    let mut d = 0.0;
    for &p in points {
        d += dist(at, p);
        at = p;
    }
    d
}

/// The loss sub-team `sub` reports for giving up member `m`: the increase of the sub-team's
/// planned distance when `m`'s tasks are re-auctioned (in order) among the sub-team's other
/// operational members; `f64::INFINITY` when `m` has tasks and no other member remains.
pub fn give_up_loss(starts: &[Vec2], plans: &[Vec<Vec2>], bidders: &[Bidder], m: usize) -> f64 {
    let sub = bidders[m].sub_team;
    if plans[m].is_empty() {
        return 0.0;
    }
    let mut rest: Vec<Bidder> = bidders.to_vec();
    rest[m].operational = false;
    let mut added = 0.0;
    for &t in &plans[m] {
        match winner(&rest, t, Some(sub)) {
            Some((w, c)) => {
                added += c;
                rest[w].end = t;
            }
            None => return f64::INFINITY,
        }
    }
    added - plan_length(starts[m], &plans[m])
}

/// What the team and its member strategies share.
#[derive(Debug)]
struct Shared {
    /// Per member slot: the task indices still to do, in order.
    queue: Vec<Vec<usize>>,
    /// Per slot: bumped whenever the queue is changed by the team (not by the member's own
    /// progress), so the member rebuilds its guidance.
    version: Vec<u64>,
    lost: Vec<bool>,
    /// The member's strategy is finished (queue and own waypoints done).
    ended: Vec<bool>,
    /// Per task: (time done, slot) once done.
    done: Vec<Option<(f64, usize)>>,
    /// Per task: how it was assigned, for the decisions.
    how: Vec<String>,
    /// Per slot: the current leader's slot of its sub-team, and the give-up loss reported.
    leader: Vec<Option<usize>>,
    loss_m: Vec<f64>,
}

/// [D] §4.1 hierarchy team (module docs).
#[derive(Debug)]
pub struct HierarchyTeam {
    name: String,
    members: Vec<usize>,
    names: Vec<String>,
    h: plan::Hierarchy,
    tiling: Tiling,
    /// Per slot: sub-team index and its tile.
    sub_team: Vec<usize>,
    tiles: Vec<(i64, i64)>,
    /// Per slot: the loss time still to apply, if any.
    loss_at: Vec<Option<f64>>,
    /// Per slot: the tick time the loss was applied.
    lost_s: Vec<Option<f64>>,
    shared: Arc<Mutex<Shared>>,
    unassigned: usize,
    rescheduled: usize,
    leader_changes: usize,
}

impl HierarchyTeam {
    pub fn new(plan: &Plan, team: &plan::Team, h: &plan::Hierarchy) -> Result<Self, EngineError> {
        let mut members = Vec::with_capacity(team.members.len());
        for m in &team.members {
            let i = crate::teams::member_index(plan, &team.name, m)?;
            if !matches!(
                plan.vehicles[i].guidance,
                plan::Guidance::Tps(_) | plan::Guidance::Sch(_) | plan::Guidance::Sim(_)
            ) {
                return Err(EngineError::UnsupportedTeam {
                    team: team.name.clone(),
                    kind: format!("hierarchy with member `{m}` not flying tps, sch or sim"),
                });
            }
            members.push(i);
        }
        if !(h.comm_range_m.is_finite() && h.comm_range_m > 0.0) {
            return Err(EngineError::InvalidPlan {
                message: format!("team `{}`: communication range must be positive", team.name),
            });
        }
        let area = plan.area;
        let origin = [
            0.5 * (area.x_min_m + area.x_max_m),
            0.5 * (area.y_min_m + area.y_max_m),
        ];
        let tiling = Tiling::for_range(origin, h.comm_range_m);
        // Sub-teams: one per tile holding a member's start, numbered by their first member.
        let mut tiles: Vec<(i64, i64)> = Vec::new();
        let mut sub_team = Vec::with_capacity(members.len());
        for &i in &members {
            let tile = tiling.tile_of(plan.vehicles[i].start.at_m);
            let s = match tiles.iter().position(|&t| t == tile) {
                Some(s) => s,
                None => {
                    tiles.push(tile);
                    tiles.len() - 1
                }
            };
            sub_team.push(s);
        }
        let starts: Vec<Vec2> = members
            .iter()
            .map(|&i| plan.vehicles[i].start.at_m)
            .collect();
        // The members before the auction: the auction moves `end`, the give-up losses and the
        // leaders are judged on this fresh state.
        let fresh: Vec<Bidder> = starts
            .iter()
            .zip(&sub_team)
            .map(|(&p, &s)| Bidder {
                sub_team: s,
                end: p,
                operational: true,
            })
            .collect();
        let mut bidders = fresh.clone();
        let points: Vec<Vec2> = h.tasks.iter().map(|w| w.at_m).collect();
        let won = auction(&mut bidders, &points);
        let n = members.len();
        let mut queue = vec![Vec::new(); n];
        let mut how = Vec::with_capacity(points.len());
        for (k, w) in won.iter().enumerate() {
            match w {
                Some((m, bid)) => {
                    queue[*m].push(k);
                    how.push(format!(
                        "auction: sub-team s{} bid {:.0} m",
                        sub_team[*m] + 1,
                        bid
                    ));
                }
                None => how.push("unassigned".into()),
            }
        }
        let plans: Vec<Vec<Vec2>> = queue
            .iter()
            .map(|q| q.iter().map(|&k| points[k]).collect())
            .collect();
        let loss_m = (0..n)
            .map(|m| give_up_loss(&starts, &plans, &fresh, m))
            .collect();
        let leader_of = (0..n).map(|m| leader(&fresh, sub_team[m])).collect();
        let loss_at = team
            .members
            .iter()
            .map(|m| h.losses.iter().find(|l| &l.vehicle == m).map(|l| l.at_s))
            .collect();
        let unassigned = won.iter().filter(|w| w.is_none()).count();
        Ok(HierarchyTeam {
            name: team.name.clone(),
            members,
            names: team.members.clone(),
            h: h.clone(),
            tiling,
            sub_team,
            tiles,
            loss_at,
            lost_s: vec![None; n],
            shared: Arc::new(Mutex::new(Shared {
                queue,
                version: vec![0; n],
                lost: vec![false; n],
                ended: vec![false; n],
                done: vec![None; points.len()],
                how,
                leader: leader_of,
                loss_m,
            })),
            unassigned,
            rescheduled: 0,
            leader_changes: 0,
        })
    }

    /// The tiling the team agent uses.
    pub fn tiling(&self) -> Tiling {
        self.tiling
    }

    /// Member `slot` is lost at `t`: succession, then its unfinished tasks rescheduled.
    fn lose(&mut self, slot: usize, t: f64, vehicles: &[State]) {
        let mut sh = self.shared.lock().expect("hierarchy state");
        sh.lost[slot] = true;
        let n = self.members.len();
        let points: Vec<Vec2> = self.h.tasks.iter().map(|w| w.at_m).collect();
        // Where each member's plan ends now: its last queued task, else its position.
        let mut bidders: Vec<Bidder> = (0..n)
            .map(|m| Bidder {
                sub_team: self.sub_team[m],
                end: sh.queue[m]
                    .last()
                    .map_or(vehicles[self.members[m]].p, |&k| points[k]),
                operational: !sh.lost[m] && !sh.ended[m],
            })
            .collect();
        // Succession: the lowest-ordered operational member of each sub-team leads; a change to
        // a new leader is a succession (a sub-team left with no one has none).
        for m in 0..n {
            let l = leader(&bidders, self.sub_team[m]);
            if l != sh.leader[m] && l.is_some() && m == slot {
                self.leader_changes += 1;
            }
            sh.leader[m] = l;
        }
        let sub = self.sub_team[slot];
        let lead = leader(&bidders, sub);
        let pool = std::mem::take(&mut sh.queue[slot]);
        for k in pool {
            let within = winner(&bidders, points[k], Some(sub));
            let (w, how) = match within {
                Some((w, c)) => (
                    Some(w),
                    format!(
                        "rescheduled from {} at {:.0} s by leader {} (cost {:.0} m)",
                        self.names[slot],
                        t,
                        self.names[lead.unwrap_or(w)],
                        c
                    ),
                ),
                None => match winner(&bidders, points[k], None) {
                    Some((w, c)) => (
                        Some(w),
                        format!(
                            "re-auctioned from {} at {:.0} s: sub-team s{} bid {:.0} m",
                            self.names[slot],
                            t,
                            self.sub_team[w] + 1,
                            c
                        ),
                    ),
                    None => (
                        None,
                        format!("unassigned after the loss of {}", self.names[slot]),
                    ),
                },
            };
            sh.how[k] = how;
            match w {
                Some(w) => {
                    bidders[w].end = points[k];
                    sh.queue[w].push(k);
                    sh.version[w] += 1;
                    self.rescheduled += 1;
                }
                None => self.unassigned += 1,
            }
        }
        sh.version[slot] += 1;
    }
}

impl TeamBehaviour for HierarchyTeam {
    fn name(&self) -> &str {
        &self.name
    }

    fn members(&self) -> &[usize] {
        &self.members
    }

    fn member_strategy(&self, v: &plan::Vehicle) -> Option<Result<Box<dyn Strategy>, EngineError>> {
        let slot = self.names.iter().position(|n| n == &v.name)?;
        let (mode, w) = match &v.guidance {
            plan::Guidance::Tps(w) => (Mode::Tps, w),
            plan::Guidance::Sch(w) => (Mode::Sch, w),
            plan::Guidance::Sim(w) => (Mode::Sim, w),
            _ => return None,
        };
        let loss_m = self.shared.lock().expect("hierarchy state").loss_m[slot];
        let tile = self.tiles[self.sub_team[slot]];
        Some(
            Member::new(
                mode,
                w,
                self.h.tasks.clone(),
                Arc::clone(&self.shared),
                slot,
                self.names.clone(),
                format!("s{} tile ({}, {})", self.sub_team[slot] + 1, tile.0, tile.1),
                loss_m,
            )
            .map(|m| Box::new(m) as Box<dyn Strategy>),
        )
    }

    fn sense(&mut self, t: f64, vehicles: &[State], _targets: &[State]) {
        for slot in 0..self.members.len() {
            let due = self.loss_at[slot].is_some_and(|at| t >= at);
            if due {
                self.loss_at[slot] = None;
                self.lost_s[slot] = Some(t);
                self.lose(slot, t, vehicles);
            }
        }
    }

    fn finished(&mut self, _t: f64, _positions: &[Vec2]) -> bool {
        false
    }

    fn summary(&self) -> Option<TeamSummary> {
        let sh = self.shared.lock().expect("hierarchy state");
        let mut s = TeamSummary::new(&self.name, "hierarchy");
        let m = &mut s.metrics;
        m.insert("comm_range_m".into(), self.h.comm_range_m);
        m.insert("tile_diameter_m".into(), 2.0 * self.tiling.s);
        m.insert("sub_teams".into(), self.tiles.len() as f64);
        m.insert("tasks".into(), self.h.tasks.len() as f64);
        m.insert(
            "tasks_done".into(),
            sh.done.iter().filter(|d| d.is_some()).count() as f64,
        );
        m.insert("tasks_unassigned".into(), self.unassigned as f64);
        m.insert("tasks_rescheduled".into(), self.rescheduled as f64);
        m.insert("leader_changes".into(), self.leader_changes as f64);
        for (slot, t) in self.lost_s.iter().enumerate() {
            if let Some(t) = t {
                m.insert(format!("lost_{}_s", self.names[slot]), *t);
            }
        }
        for (k, d) in sh.done.iter().enumerate() {
            if let Some((t, slot)) = d {
                m.insert(format!("task{}_done_s", k + 1), *t);
                m.insert(format!("task{}_member", k + 1), (*slot + 1) as f64);
            }
        }
        Some(s)
    }
}

/// A vehicle agent: its queue of tasks, then its own waypoints, flown with its own waypoint
/// guidance (rebuilt whenever the team changes the queue).
#[derive(Debug)]
struct Member {
    mode: Mode,
    own: plan::Waypoints,
    /// Own waypoints reached so far.
    own_next: usize,
    tasks: Vec<plan::Waypoint>,
    shared: Arc<Mutex<Shared>>,
    slot: usize,
    names: Vec<String>,
    sub_team: String,
    loss_m: f64,
    /// This member's queue as last built into `inner`, and the team's version of it.
    queue: Vec<usize>,
    version: u64,
    inner: Option<WaypointStrategy>,
    route: Option<(Vec<plan::Zone>, plan::Area)>,
    explain: bool,
    lost: bool,
    finished: bool,
}

impl Member {
    #[allow(clippy::too_many_arguments)]
    fn new(
        mode: Mode,
        own: &plan::Waypoints,
        tasks: Vec<plan::Waypoint>,
        shared: Arc<Mutex<Shared>>,
        slot: usize,
        names: Vec<String>,
        sub_team: String,
        loss_m: f64,
    ) -> Result<Member, EngineError> {
        let queue = shared.lock().expect("hierarchy state").queue[slot].clone();
        let mut m = Member {
            mode,
            own: own.clone(),
            own_next: 0,
            tasks,
            shared,
            slot,
            names,
            sub_team,
            loss_m,
            queue,
            version: 0,
            inner: None,
            route: None,
            explain: true,
            lost: false,
            finished: false,
        };
        m.rebuild()?;
        if m.finished {
            m.shared.lock().expect("hierarchy state").ended[slot] = true;
        }
        Ok(m)
    }

    fn rebuild(&mut self) -> Result<(), EngineError> {
        let mut wps: Vec<plan::Waypoint> =
            self.queue.iter().map(|&k| self.tasks[k].clone()).collect();
        wps.extend(self.own.waypoints[self.own_next..].iter().cloned());
        if wps.is_empty() {
            self.inner = None;
            self.finished = true;
            return Ok(());
        }
        let mut w = WaypointStrategy::new(
            self.mode,
            &plan::Waypoints {
                waypoints: wps,
                heading_points: self.own.heading_points,
                speed_points: self.own.speed_points,
            },
        )?;
        w.set_explain(self.explain);
        if let Some((z, a)) = &self.route {
            w.route_around(z, *a);
        }
        self.inner = Some(w);
        Ok(())
    }

    /// Pull the team's changes (a loss, a rescheduled task).
    fn sync(&mut self) {
        let (lost, version, queue) = {
            let sh = self.shared.lock().expect("hierarchy state");
            (
                sh.lost[self.slot],
                sh.version[self.slot],
                sh.queue[self.slot].clone(),
            )
        };
        self.lost = lost;
        if version != self.version {
            self.version = version;
            self.queue = queue;
            // A queue of valid waypoints cannot fail to build.
            let _ = self.rebuild();
        }
    }
}

impl Strategy for Member {
    fn name(&self) -> &'static str {
        "hierarchy"
    }

    fn update(&mut self, ctx: &Context<'_>) -> Update {
        self.sync();
        let hold = Update {
            command: crate::vehicle::Command {
                heading: ctx.state.heading,
                speed: ctx.state.speed,
            },
            state: if self.lost { "lost" } else { "finished" }.into(),
            factors: vec![],
        };
        if self.lost {
            return hold;
        }
        let Some(inner) = self.inner.as_mut() else {
            return hold;
        };
        let mut u = inner.update(ctx);
        if !self.explain {
            return u;
        }
        let sh = self.shared.lock().expect("hierarchy state");
        let mut f: Vec<Factor> = vec![
            ("sub-team", self.sub_team.clone().into()),
            (
                "leader",
                sh.leader[self.slot].map_or("none".into(), |l| self.names[l].clone().into()),
            ),
            (
                "give-up loss",
                if self.loss_m.is_finite() {
                    FactorValue::Num(self.loss_m, NumFmt::FixedMetres(0))
                } else {
                    "no other member".into()
                },
            ),
        ];
        match self.queue.first() {
            Some(&k) => {
                u.state = format!("task t{}", k + 1);
                f.push(("task", format!("t{}", k + 1).into()));
                f.push(("assignment", sh.how[k].clone().into()));
            }
            None => u.state = "own waypoints".into(),
        }
        f.append(&mut u.factors);
        u.factors = f;
        u
    }

    fn observe(&mut self, t: f64, p: [f64; 2]) {
        self.sync();
        if self.lost || self.finished {
            return;
        }
        let mut popped = false;
        while let Some(&k) = self.queue.first() {
            let w = &self.tasks[k];
            if dist(p, w.at_m) > w.proximity_m {
                break;
            }
            self.queue.remove(0);
            popped = true;
            let mut sh = self.shared.lock().expect("hierarchy state");
            sh.queue[self.slot].retain(|&j| j != k);
            if sh.done[k].is_none() {
                sh.done[k] = Some((t, self.slot));
            }
        }
        if self.queue.is_empty() {
            while let Some(w) = self.own.waypoints.get(self.own_next) {
                if dist(p, w.at_m) > w.proximity_m {
                    break;
                }
                self.own_next += 1;
                popped = true;
            }
        }
        if popped {
            let _ = self.rebuild();
        }
        if self.finished {
            self.shared.lock().expect("hierarchy state").ended[self.slot] = true;
        }
    }

    fn finished(&self) -> bool {
        self.lost || self.finished
    }

    fn lost(&self) -> bool {
        self.lost
    }

    fn route_around(&mut self, zones: &[plan::Zone], area: plan::Area) {
        self.route = Some((zones.to_vec(), area));
        if let Some(w) = self.inner.as_mut() {
            w.route_around(zones, area);
        }
    }

    fn set_explain(&mut self, explain: bool) {
        self.explain = explain;
        if let Some(w) = self.inner.as_mut() {
            w.set_explain(explain);
        }
    }
}
