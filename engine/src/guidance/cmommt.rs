//! [D] §4.2 CMOMMT — cooperative multi-robot observation of multiple moving targets
//! ([D] §4.2.1–4.2.4, Eq. D-30–D-33): the observation team and its three behaviours.
//!
//! **Sensing and the team's picture** (resolutions; the source gives the setting only):
//! - b_ij(t) (D-30) is 1 when target j is within robot i's sensor range (true distance, the
//!   360° limited-range sensor); a vehicle without a sensor observes nothing.
//! - The metric A (D-31) is Σ_t Σ_j g(B(t), j) / T over every dynamics tick t > 0 (t = 1..T at
//!   the dynamics step); it is in [0, n] and reported as `A` in the team's summary with `n`.
//! - Robots broadcast their positions and what they see (the source's O(mn) one-way broadcast);
//!   the team therefore keeps one picture per target: an estimator of the first member's kind
//!   (`truth`, `heading-speed`, `position`), fed at estimation ticks by every member observing the
//!   target (the first in member order as own measurement, the others as received; noise from
//!   the member's sensor, stream `<team>/<member>`). The link range is not modelled (the source
//!   assumes the broadcast reaches the team).
//! - A target not observed now is predicted linearly from its last observed state:
//!   p̂(t) = p(t_last) + v(t_last)·(t − t_last). A target never observed is unknown.
//!
//! **A-CMOMMT** (Parker, D-32): F_l = Σ_k w_lk f_lk + Σ_{i≠l} g_li.
//! - f_lk = m(d)·u(p̂_k − p_l): m = 1 for d ≤ r_s (the sensing range), falling linearly to 0 at
//!   the predictive tracking range r_pred, 0 beyond (non-increasing, 0 at r_pred, D-5).
//! - w_lk = 1/4 when another robot is within its sensing range of target k (it observes k), else
//!   1 — the literal rule, applied symmetrically (D-5 leaves the value open).
//! - g_li = max(0, 1 − d_li / r_s)·u(p_l − p_i): repulsion within one sensing range.
//! - Course = direction of F_l. Speed: V_min while the robot observes a target that attracts it
//!   (loiter, the robots are faster than the targets), V_max when only pulled from afar.
//!
//! **B-CMOMMT** (Kolling & Carpin):
//! - Marking: each robot marks the targets in its sensing range; on conflicting marks the robot
//!   farther from the target unmarks it (ties: the earlier member keeps it), so a target is
//!   marked by its nearest observer. A robot may hold several marks. Only marked targets
//!   attract (f with w = 1); repulsion as in A.
//! - Help: a robot whose marked target is beyond 0.8 r_s ("about to lose it") posts a request.
//!   A request ends when the target is comfortably inside its marker's range again (≤ 0.8 r_s)
//!   or, while unmarked, when a responder has reached its predicted position within r_s/2
//!   without seeing it.
//! - Free robots (no marks) respond to the nearest request, flying at V_max to the intercept
//!   point of the predicted target (pure pursuit when no intercept exists); with no request they
//!   explore.
//!
//! **Exploration** (free robots, all behaviours): the area is tiled into square cells of side
//! r_s; each tick the cell under every member is stamped with t. A robot without a goal (or
//! whose goal cell was stamped since it chose it, or which is within half a cell of it) chooses
//! the cell with the oldest stamp (never visited first), ties by distance, then cell order,
//! excluding other members' goals and cells whose centre is within the threat filter's zone
//! margin (the zone's `margin`, default 250 m) of a hard zone active at the time of choice (a robot sent into a zone can
//! only be turned away by the filter, and an unvisitable cell stays the oldest for good), and
//! flies to its centre at its initial speed.
//!
//! **Hard zones and threats** (all behaviours; the source's robots know no threats): the
//! command heading goes through [`threat_filter`].
//!
//! **Assignment** (D-33): solved once at t = 0 on the true start positions (the supervisor's
//! picture, robots in communication proximity) by [`bottleneck_assignment`], exactly: bisection
//! over the sorted distinct d_ik with a maximum bipartite matching (Kuhn) as the feasibility
//! test. Infeasible when m < n (D-6): the team is refused with an engine error naming it. Each
//! assigned robot follows its target (f with m = 1 at any distance, plus repulsion); the others
//! explore.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **CMOMMT** ([D] §4.2, D-30–D-33): the team's sensing, picture, force profiles,
//!   w_lk, help and marking rules, exploration, threat filter and the exact bottleneck
//!   assignment are listed in the module docs; the metric A (D-31) is the team summary's `A`.
//!   A `cmommt` vehicle not listed by an observation team is an invalid plan; an assignment team
//!   with m < n robots is refused with an invalid-plan error naming the team (D-6).

use std::sync::{Arc, Mutex};

use crate::error::EngineError;
use crate::estimation::{
    HeadingSpeedEstimator, Measurement, PositionEstimator, TargetEstimate, TargetEstimator,
    TruthEstimator,
};
use crate::guidance::{Context, Strategy, Update};
use crate::plan::{self, Estimator, ObservationBehaviour, Plan, Vec2};
use crate::teams::{TeamBehaviour, TeamSummary};
use crate::trajectory::{Factor, FactorValue};
use crate::vehicle::noise::Noise;
use crate::vehicle::{Command, State};

/// w_lk when another robot observes target k (A-CMOMMT).
pub const W_LOW: f64 = 0.25;
/// A marked target beyond this fraction of the sensing range triggers a help request.
pub const HELP_FRACTION: f64 = 0.8;

/// The exact solution of Eq. D-33.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// The least achievable maximum robot–target distance D.
    pub d_max: f64,
    /// For each target k, the robot i with x_ik = 1.
    pub robot_of_target: Vec<usize>,
}

/// Kuhn's augmenting path from target k over edges d[i][k] ≤ thr.
fn augment(
    k: usize,
    d: &[Vec<f64>],
    thr: f64,
    seen: &mut [bool],
    robot_target: &mut [Option<usize>],
) -> bool {
    for i in 0..d.len() {
        if d[i][k] <= thr && !seen[i] {
            seen[i] = true;
            if robot_target[i].is_none_or(|k2| augment(k2, d, thr, seen, robot_target)) {
                robot_target[i] = Some(k);
                return true;
            }
        }
    }
    false
}

/// A matching covering every target with edges d ≤ thr, as robot → target.
fn matching(d: &[Vec<f64>], n: usize, thr: f64) -> Option<Vec<Option<usize>>> {
    let mut robot_target = vec![None; d.len()];
    for k in 0..n {
        let mut seen = vec![false; d.len()];
        if !augment(k, d, thr, &mut seen, &mut robot_target) {
            return None;
        }
    }
    Some(robot_target)
}

/// Eq. D-33 solved exactly: `d[i][k]` is the distance robot i ↔ target k (m rows of n). `None`
/// when infeasible (m < n, D-6). Bisection on the threshold over the sorted distinct distances,
/// feasibility by maximum bipartite matching.
pub fn bottleneck_assignment(d: &[Vec<f64>], n: usize) -> Option<Assignment> {
    let m = d.len();
    if m < n {
        return None;
    }
    if n == 0 {
        return Some(Assignment {
            d_max: 0.0,
            robot_of_target: vec![],
        });
    }
    let mut values: Vec<f64> = d.iter().flat_map(|row| row[..n].iter().copied()).collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let (mut lo, mut hi) = (0usize, values.len() - 1);
    matching(d, n, values[hi])?;
    while lo < hi {
        let mid = (lo + hi) / 2;
        if matching(d, n, values[mid]).is_some() {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let robot_target = matching(d, n, values[lo])?;
    let mut robot_of_target = vec![0; n];
    for (i, k) in robot_target.iter().enumerate() {
        if let Some(k) = k {
            robot_of_target[*k] = i;
        }
    }
    Some(Assignment {
        d_max: values[lo],
        robot_of_target,
    })
}

/// The metric A of Eq. D-31 from a sequence of observation matrices B(t) (m × n each).
pub fn metric_a(bs: &[Vec<Vec<bool>>], n: usize) -> f64 {
    if bs.is_empty() {
        return 0.0;
    }
    let seen: usize = bs
        .iter()
        .map(|b| (0..n).filter(|&j| b.iter().any(|row| row[j])).count())
        .sum();
    seen as f64 / bs.len() as f64
}

/// A-CMOMMT's attraction magnitude m(d) (D-32): 1 within the sensing range, linear to 0 at the
/// predictive range, 0 beyond.
pub fn attraction(d: f64, r_s: f64, r_pred: f64) -> f64 {
    if d <= r_s {
        1.0
    } else if d >= r_pred {
        0.0
    } else {
        (r_pred - d) / (r_pred - r_s)
    }
}

/// The robot repulsion magnitude (D-32's g_li): 1 at contact, linear to 0 at the sensing range.
pub fn repulsion(d: f64, r_s: f64) -> f64 {
    if r_s > 0.0 {
        (1.0 - d / r_s).max(0.0)
    } else {
        0.0
    }
}

fn dist(a: Vec2, b: Vec2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn unit(from: Vec2, to: Vec2) -> Vec2 {
    let d = dist(from, to);
    if d > 0.0 {
        [(to[0] - from[0]) / d, (to[1] - from[1]) / d]
    } else {
        [0.0, 0.0]
    }
}

/// The intercept point of a target at `p` with velocity `v` by a pursuer at `q` with speed `s`
/// (earliest τ ≥ 0 with |p + vτ − q| = sτ), or `p` when none exists.
pub fn intercept(q: Vec2, p: Vec2, v: Vec2, s: f64) -> Vec2 {
    let w = [p[0] - q[0], p[1] - q[1]];
    let a = v[0] * v[0] + v[1] * v[1] - s * s;
    let b = 2.0 * (w[0] * v[0] + w[1] * v[1]);
    let c = w[0] * w[0] + w[1] * w[1];
    let tau = if a.abs() < 1e-12 {
        if b < 0.0 { Some(-c / b) } else { None }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            None
        } else {
            let r1 = (-b - disc.sqrt()) / (2.0 * a);
            let r2 = (-b + disc.sqrt()) / (2.0 * a);
            [r1, r2]
                .into_iter()
                .filter(|t| *t >= 0.0)
                .min_by(f64::total_cmp)
        }
    };
    match tau {
        Some(t) => [p[0] + v[0] * t, p[1] + v[1] * t],
        None => p,
    }
}

#[derive(Debug)]
struct Member {
    range: f64,
    noise_m: f64,
    rng: Noise,
    p: Vec2,
    /// Exploration goal cell and the time it was chosen.
    goal: Option<(usize, f64)>,
}

#[derive(Debug)]
struct Track {
    est: Box<dyn TargetEstimator>,
    /// State at the last observation (position, velocity, time).
    last: Option<(Vec2, Vec2, f64)>,
    truth: State,
}

impl Track {
    /// The team's picture at t: the last observed state predicted linearly.
    fn picture(&self, t: f64) -> Option<(Vec2, Vec2)> {
        self.last
            .map(|(p, v, t0)| ([p[0] + v[0] * (t - t0), p[1] + v[1] * (t - t0)], v))
    }
}

#[derive(Debug)]
struct Grid {
    area: plan::Area,
    side: f64,
    nx: usize,
    ny: usize,
    stamp: Vec<f64>,
}

impl Grid {
    fn new(area: plan::Area, side: f64) -> Grid {
        let nx = (((area.x_max_m - area.x_min_m) / side).ceil() as usize).max(1);
        let ny = (((area.y_max_m - area.y_min_m) / side).ceil() as usize).max(1);
        Grid {
            area,
            side,
            nx,
            ny,
            stamp: vec![f64::NEG_INFINITY; nx * ny],
        }
    }
    fn cell(&self, p: Vec2) -> Option<usize> {
        let ix = ((p[0] - self.area.x_min_m) / self.side).floor();
        let iy = ((p[1] - self.area.y_min_m) / self.side).floor();
        (ix >= 0.0 && iy >= 0.0 && (ix as usize) < self.nx && (iy as usize) < self.ny)
            .then(|| iy as usize * self.nx + ix as usize)
    }
    fn centre(&self, c: usize) -> Vec2 {
        let (ix, iy) = (c % self.nx, c / self.nx);
        [
            (self.area.x_min_m + (ix as f64 + 0.5) * self.side).min(self.area.x_max_m),
            (self.area.y_min_m + (iy as f64 + 0.5) * self.side).min(self.area.y_max_m),
        ]
    }
}

#[derive(Debug)]
struct Shared {
    behaviour: ObservationBehaviour,
    r_pred: f64,
    /// Plan index of each watched target (team order).
    target_map: Vec<usize>,
    /// The members' estimator is `truth`: the picture is the true state while observed.
    truth_picture: bool,
    members: Vec<Member>,
    tracks: Vec<Track>,
    /// b_ij(t) of D-30 at the last sensing.
    b: Vec<Vec<bool>>,
    /// B-CMOMMT: the marking robot of each target.
    marks: Vec<Option<usize>>,
    /// B-CMOMMT: the requesting robot of each target's help request.
    requests: Vec<Option<usize>>,
    /// Assignment: the target of each robot.
    assigned: Vec<Option<usize>>,
    grid: Grid,
    /// The map's hard zones, kept clear by [`threat_filter`].
    zones: Vec<plan::Zone>,
    h: f64,
    te_ticks: u64,
    a_sum: f64,
    a_ticks: u64,
}

/// The observation team ([D] §4.2): builds its members' [`CmommtStrategy`]s and senses for them.
#[derive(Debug)]
pub struct ObservationTeam {
    name: String,
    members: Vec<usize>,
    names: Vec<String>,
    behaviour: ObservationBehaviour,
    n_targets: usize,
    d_max: Option<f64>,
    shared: Arc<Mutex<Shared>>,
}

fn behaviour_name(b: ObservationBehaviour) -> &'static str {
    match b {
        ObservationBehaviour::ACmommt => "a-cmommt",
        ObservationBehaviour::BCmommt => "b-cmommt",
        ObservationBehaviour::Assignment => "assignment",
    }
}

/// One track per observed target (Plan indices `targets`), each with an estimator of `kind`.
fn tracks_of(plan: &Plan, targets: &[usize], kind: Estimator) -> Vec<Track> {
    targets
        .iter()
        .map(|&ti| {
            let est: Box<dyn TargetEstimator> = match kind {
                Estimator::Truth => Box::new(TruthEstimator::default()),
                Estimator::HeadingSpeed { batch } => {
                    Box::new(HeadingSpeedEstimator::new(batch as usize))
                }
                Estimator::Position { window } => Box::new(PositionEstimator::new(window as usize)),
                // An observation team's sensors report positions: the CV Kalman filter of
                // [D] D-15–D-18 smooths them (no bearings to triangulate here).
                Estimator::Bearings { q_m2ps3, .. } => {
                    Box::new(crate::bearings::BearingEstimator::new(q_m2ps3, 0.0))
                }
            };
            let p = plan.targets[ti].start_m;
            Track {
                est,
                last: None,
                truth: State {
                    p,
                    heading: 0.0,
                    speed: 0.0,
                },
            }
        })
        .collect()
}

impl ObservationTeam {
    pub fn new(
        plan: &Plan,
        team: &plan::Team,
        obs: &plan::Observation,
    ) -> Result<Self, EngineError> {
        let invalid = |message: String| EngineError::InvalidPlan { message };
        let mut members = Vec::with_capacity(team.members.len());
        for m in &team.members {
            let i = crate::teams::member_index(plan, &team.name, m)?;
            if !matches!(plan.vehicles[i].guidance, plan::Guidance::Cmommt(_)) {
                return Err(EngineError::UnsupportedTeam {
                    team: team.name.clone(),
                    kind: format!("observation with member `{m}` not flying cmommt"),
                });
            }
            members.push(i);
        }
        let mut targets = Vec::with_capacity(obs.targets.len());
        for tn in &obs.targets {
            targets.push(
                plan.targets
                    .iter()
                    .position(|t| &t.name == tn)
                    .ok_or_else(|| {
                        invalid(format!("team `{}`: unknown target `{tn}`", team.name))
                    })?,
            );
        }
        let kind = members
            .first()
            .map_or(Estimator::Truth, |&i| plan.vehicles[i].estimator);
        let tracks = tracks_of(plan, &targets, kind);
        let ms: Vec<Member> = members
            .iter()
            .map(|&i| {
                let v = &plan.vehicles[i];
                Member {
                    range: v.sensor.map_or(0.0, |s| s.range_m),
                    noise_m: v.sensor.map_or(0.0, |s| s.noise_m),
                    rng: Noise::new(plan.seed, &format!("{}/{}", team.name, v.name)),
                    p: v.start.at_m,
                    goal: None,
                }
            })
            .collect();
        let side = ms
            .iter()
            .map(|m| m.range)
            .filter(|r| *r > 0.0)
            .min_by(f64::total_cmp)
            .unwrap_or(1000.0);
        let (m, n) = (ms.len(), targets.len());
        let mut assigned = vec![None; m];
        let mut d_max = None;
        if obs.behaviour == ObservationBehaviour::Assignment {
            let d: Vec<Vec<f64>> = ms
                .iter()
                .map(|mb| {
                    targets
                        .iter()
                        .map(|&ti| dist(mb.p, plan.targets[ti].start_m))
                        .collect()
                })
                .collect();
            let a = bottleneck_assignment(&d, n).ok_or_else(|| {
                invalid(format!(
                    "team `{}`: the bottleneck assignment (Eq. D-33) is infeasible: {m} robots for {n} targets (each target needs its own robot, m ≥ n; D-6)",
                    team.name
                ))
            })?;
            for (k, &i) in a.robot_of_target.iter().enumerate() {
                assigned[i] = Some(k);
            }
            d_max = Some(a.d_max);
        }
        let h = plan.dynamics_step_s;
        let shared = Shared {
            behaviour: obs.behaviour,
            r_pred: obs.predictive_range_m,
            target_map: targets,
            truth_picture: matches!(kind, Estimator::Truth),
            members: ms,
            tracks,
            b: vec![vec![false; n]; m],
            marks: vec![None; n],
            requests: vec![None; n],
            assigned,
            grid: Grid::new(plan.area, side),
            zones: plan.map.zones.clone(),
            h,
            te_ticks: ((plan.estimation_period_s / h).round() as u64).max(1),
            a_sum: 0.0,
            a_ticks: 0,
        };
        Ok(ObservationTeam {
            name: team.name.clone(),
            members,
            names: team.members.clone(),
            behaviour: obs.behaviour,
            n_targets: n,
            d_max,
            shared: Arc::new(Mutex::new(shared)),
        })
    }
}

impl TeamBehaviour for ObservationTeam {
    fn name(&self) -> &str {
        &self.name
    }

    fn members(&self) -> &[usize] {
        &self.members
    }

    fn member_strategy(&self, v: &plan::Vehicle) -> Option<Result<Box<dyn Strategy>, EngineError>> {
        let slot = self.names.iter().position(|n| n == &v.name)?;
        Some(Ok(Box::new(CmommtStrategy {
            shared: Arc::clone(&self.shared),
            slot,
        })))
    }

    fn sense(&mut self, t: f64, vehicles: &[State], targets: &[State]) {
        let mut sh = self.shared.lock().expect("team state");
        sh.sense(t, &self.members, vehicles, targets);
    }

    fn finished(&mut self, _t: f64, _positions: &[Vec2]) -> bool {
        false
    }

    fn summary(&self) -> Option<TeamSummary> {
        let sh = self.shared.lock().expect("team state");
        let mut s = TeamSummary::new(&self.name, "observation");
        let a = if sh.a_ticks > 0 {
            sh.a_sum / sh.a_ticks as f64
        } else {
            0.0
        };
        s.metrics.insert("A".into(), a);
        s.metrics.insert("n".into(), self.n_targets as f64);
        s.metrics.insert("m".into(), self.members.len() as f64);
        if let Some(d) = self.d_max {
            s.metrics.insert("assignment_D_m".into(), d);
        }
        s.metrics
            .insert(format!("behaviour_{}", behaviour_name(self.behaviour)), 1.0);
        Some(s)
    }
}

impl Shared {
    fn sense(&mut self, t: f64, members: &[usize], vehicles: &[State], targets: &[State]) {
        let n = self.tracks.len();
        for (slot, &i) in members.iter().enumerate() {
            self.members[slot].p = vehicles[i].p;
        }
        for k in 0..n {
            self.tracks[k].truth = targets[self.target_map[k]];
        }
        for (l, mb) in self.members.iter().enumerate() {
            for k in 0..n {
                self.b[l][k] = mb.range > 0.0 && dist(mb.p, self.tracks[k].truth.p) <= mb.range;
            }
        }
        let tick = (t / self.h).round() as u64;
        if tick > 0 {
            self.a_sum += (0..n).filter(|&k| self.b.iter().any(|row| row[k])).count() as f64;
            self.a_ticks += 1;
        }
        // Measurements at estimation ticks, fused on the team's picture.
        if tick.is_multiple_of(self.te_ticks) {
            for k in 0..n {
                let mut first = true;
                for l in 0..self.members.len() {
                    if !self.b[l][k] {
                        continue;
                    }
                    let q = self.tracks[k].truth.p;
                    let z = self.members[l].rng.normal_pair();
                    let s = self.members[l].noise_m;
                    let m = Measurement {
                        t_s: t,
                        p: [q[0] + s * z[0], q[1] + s * z[1]],
                        sigma_m: s,
                    };
                    let tr = &mut self.tracks[k];
                    if first {
                        tr.est.measure_own(m);
                    } else {
                        tr.est.measure_received(m);
                    }
                    first = false;
                }
            }
        }
        for k in 0..n {
            if !self.b.iter().any(|row| row[k]) {
                continue;
            }
            let est = if self.truth_picture {
                let st = self.tracks[k].truth;
                Some(TargetEstimate {
                    t_s: t,
                    p: st.p,
                    heading: st.heading,
                    speed: st.speed,
                })
            } else {
                self.tracks[k].est.estimate(t)
            };
            if let Some(e) = est {
                let (sn, cs) = libm::sincos(e.heading);
                self.tracks[k].last = Some((e.p, [e.speed * cs, e.speed * sn], t));
            }
        }
        // Exploration stamps.
        for l in 0..self.members.len() {
            if let Some(c) = self.grid.cell(self.members[l].p) {
                self.grid.stamp[c] = t;
            }
        }
        if self.behaviour == ObservationBehaviour::BCmommt {
            self.update_marks(t);
        }
    }
}

impl Shared {
    /// B-CMOMMT marking and help requests (see the module docs).
    fn update_marks(&mut self, t: f64) {
        let n = self.tracks.len();
        for k in 0..n {
            let q = self.tracks[k].truth.p;
            // The nearest observer keeps the mark; the farther ones unmark (ties: member order).
            let marker = (0..self.members.len())
                .filter(|&l| self.b[l][k])
                .min_by(|&a, &b| dist(self.members[a].p, q).total_cmp(&dist(self.members[b].p, q)));
            self.marks[k] = marker;
            match marker {
                Some(l) => {
                    let d = dist(self.members[l].p, q);
                    if d > HELP_FRACTION * self.members[l].range {
                        self.requests[k] = Some(l);
                    } else {
                        self.requests[k] = None;
                    }
                }
                None => {
                    // A lost target's request ends when a free robot reached its predicted
                    // position without seeing it.
                    if self.requests[k].is_some()
                        && let Some((p, _)) = self.tracks[k].picture(t)
                        && self.members.iter().any(|m| dist(m.p, p) <= 0.5 * m.range)
                    {
                        self.requests[k] = None;
                    }
                }
            }
        }
    }

    fn marks_of(&self, l: usize) -> Vec<usize> {
        (0..self.marks.len())
            .filter(|&k| self.marks[k] == Some(l))
            .collect()
    }

    /// Σ_{i≠l} g_li (D-32).
    fn repulsion_of(&self, l: usize) -> Vec2 {
        let p = self.members[l].p;
        let mut g = [0.0, 0.0];
        for (i, o) in self.members.iter().enumerate() {
            if i != l {
                let m = repulsion(dist(p, o.p), self.members[l].range);
                let u = unit(o.p, p);
                g[0] += m * u[0];
                g[1] += m * u[1];
            }
        }
        g
    }

    /// An exploration goal for member l at time t (see the module docs).
    fn explore_goal(&mut self, l: usize, t: f64) -> Vec2 {
        let p = self.members[l].p;
        let keep = self.members[l].goal.is_some_and(|(c, since)| {
            self.grid.stamp[c] < since && dist(p, self.grid.centre(c)) > 0.5 * self.grid.side
        });
        if !keep {
            let taken: Vec<usize> = self
                .members
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != l)
                .filter_map(|(_, m)| m.goal.map(|g| g.0))
                .collect();
            let near_zone = |c: usize| {
                let q = self.grid.centre(c);
                self.zones.iter().any(|z| {
                    crate::world::zones::is_active(z, t)
                        && crate::world::zones::signed_distance(&z.shape, q) < z.margin_m
                })
            };
            let best = (0..self.grid.stamp.len())
                .filter(|&c| !taken.contains(&c) && self.grid.cell(p) != Some(c) && !near_zone(c))
                .min_by(|&a, &b| {
                    self.grid.stamp[a]
                        .total_cmp(&self.grid.stamp[b])
                        .then(dist(p, self.grid.centre(a)).total_cmp(&dist(p, self.grid.centre(b))))
                });
            // The time of choice is just after the stamps of this tick.
            let now = self
                .grid
                .stamp
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max);
            self.members[l].goal = best.map(|c| (c, now + 1e-9));
        }
        self.members[l].goal.map_or(p, |(c, _)| self.grid.centre(c))
    }
}

/// A member of an observation team: its command is computed from the team's shared picture
/// (see the module docs for the three behaviours).
#[derive(Debug)]
pub struct CmommtStrategy {
    shared: Arc<Mutex<Shared>>,
    slot: usize,
}

impl Strategy for CmommtStrategy {
    fn name(&self) -> &'static str {
        "cmommt"
    }

    fn update(&mut self, ctx: &Context<'_>) -> Update {
        let mut up = self.behaviour_update(ctx);
        let zones = self.shared.lock().expect("team state").zones.clone();
        let (heading, deflected) = threat_filter(ctx, &zones, up.command.heading, up.command.speed);
        if deflected {
            up.factors.push((
                "threat_deflection_deg",
                fmt(crate::vehicle::wrap_pi(heading - up.command.heading).to_degrees()),
            ));
            up.command.heading = heading;
        }
        up
    }
}

/// Look-ahead distances of the threat filter, m.
pub const THREAT_LOOKAHEAD_M: [f64; 4] = [250.0, 500.0, 750.0, 1000.0];
/// A look-ahead point is unsafe at f ≥ this fraction of fr.
pub const THREAT_MARGIN: f64 = 0.8;

/// The heading nearest `desired` (10° steps, right before left) whose look-ahead points (at the
/// times the speed reaches them) stay below 0.8 fr of this vehicle's map (collision terms
/// included) and whose look-ahead segment keeps each active hard zone's margin (default 250 m). With none:
/// among the headings that keep the zone margin, the one of the least worst map value; when
/// every heading breaks the margin (the vehicle is already within a zone's margin, or inside
/// one), the escape heading, whose look-ahead points stay farthest from the zones (largest
/// least signed distance). `true` when deflected.
pub fn threat_filter(
    ctx: &Context<'_>,
    zones: &[plan::Zone],
    desired: f64,
    speed: f64,
) -> (f64, bool) {
    let fr = ctx.ptem.fr;
    let p = ctx.state.p;
    let active: Vec<&plan::Zone> = zones
        .iter()
        .filter(|z| crate::world::zones::is_active(z, ctx.t))
        .collect();
    let ahead = |psi: f64, d: f64| {
        let (sn, cs) = libm::sincos(psi);
        [p[0] + d * cs, p[1] + d * sn]
    };
    // Some(worst map value) when the heading keeps the zone margin, None when it does not.
    let worst = |psi: f64| {
        let end = ahead(psi, THREAT_LOOKAHEAD_M[THREAT_LOOKAHEAD_M.len() - 1]);
        if active
            .iter()
            .any(|z| crate::world::zones::segment_distance(&z.shape, p, end) < z.margin_m)
        {
            return None;
        }
        Some(
            THREAT_LOOKAHEAD_M
                .iter()
                .map(|&d| ctx.ptem.value(ahead(psi, d), ctx.t + d / speed.max(1.0)))
                .fold(0.0, f64::max),
        )
    };
    let clearance = |psi: f64| {
        THREAT_LOOKAHEAD_M
            .iter()
            .flat_map(|&d| {
                let q = ahead(psi, d);
                active
                    .iter()
                    .map(move |z| crate::world::zones::signed_distance(&z.shape, q))
            })
            .fold(f64::INFINITY, f64::min)
    };
    let mut kept: Option<(f64, f64)> = None;
    let mut escape: Option<(f64, f64)> = None;
    let steps = std::iter::once(0)
        .chain((1..18).flat_map(|k| [-k, k]))
        .chain(std::iter::once(18));
    for (j, step) in steps.enumerate() {
        let psi = crate::vehicle::wrap_pi(desired + (step as f64) * 10f64.to_radians());
        match worst(psi) {
            Some(w) if w < THREAT_MARGIN * fr => return (psi, j > 0),
            Some(w) => {
                if kept.is_none_or(|(b, _)| w < b) {
                    kept = Some((w, psi));
                }
            }
            None => {
                let c = clearance(psi);
                if escape.is_none_or(|(b, _)| c > b) {
                    escape = Some((c, psi));
                }
            }
        }
    }
    let psi = kept.or(escape).map_or(desired, |(_, psi)| psi);
    (psi, psi != desired)
}

impl CmommtStrategy {
    fn behaviour_update(&mut self, ctx: &Context<'_>) -> Update {
        let mut sh = self.shared.lock().expect("team state");
        let l = self.slot;
        let t = ctx.t;
        let p = ctx.state.p;
        sh.members[l].p = p;
        let (vmin, vmax) = (ctx.limits.speed_min_mps, ctx.limits.speed_max_mps);
        let r_s = sh.members[l].range;
        let n = sh.tracks.len();
        let observes = |sh: &Shared, k: usize| sh.b[l][k];
        let mut factors: Vec<Factor> = Vec::new();
        // The attraction set: (target, weight, magnitude profile).
        let mut force = [0.0, 0.0];
        let mut attracted = false;
        let mut loiter = false;
        let mut add = |k: usize, w: f64, m: f64, q: Vec2, sh: &Shared| {
            if w * m > 0.0 {
                let u = unit(p, q);
                force[0] += w * m * u[0];
                force[1] += w * m * u[1];
                attracted = true;
                loiter |= observes(sh, k);
            }
        };
        let behaviour = sh.behaviour;
        let state: &str = match behaviour {
            ObservationBehaviour::ACmommt => {
                for k in 0..n {
                    let Some((q, _)) = sh.tracks[k].picture(t) else {
                        continue;
                    };
                    let m = attraction(dist(p, q), r_s, sh.r_pred);
                    let shared_by_other = (0..sh.members.len()).any(|i| i != l && sh.b[i][k]);
                    let w = if shared_by_other { W_LOW } else { 1.0 };
                    add(k, w, m, q, &sh);
                }
                "a-cmommt"
            }
            ObservationBehaviour::BCmommt => {
                let marks = sh.marks_of(l);
                for &k in &marks {
                    if let Some((q, _)) = sh.tracks[k].picture(t) {
                        add(k, 1.0, 1.0, q, &sh);
                    }
                }
                factors.push(("marks", FactorValue::count(marks.len())));
                if marks.is_empty() {
                    "b-free"
                } else {
                    "b-follow"
                }
            }
            ObservationBehaviour::Assignment => {
                if let Some(k) = sh.assigned[l]
                    && let Some((q, _)) = sh.tracks[k]
                        .picture(t)
                        .or(Some((sh.tracks[k].truth.p, [0.0, 0.0])))
                {
                    // Before the first observation the supervisor's t = 0 position stands in.
                    add(k, 1.0, 1.0, q, &sh);
                    factors.push(("assigned", FactorValue::count(k)));
                }
                "assigned"
            }
        };
        let requests: Vec<usize> = (0..n)
            .filter(|&k| sh.requests[k].is_some_and(|r| r != l))
            .collect();
        if attracted {
            let g = sh.repulsion_of(l);
            let f = [force[0] + g[0], force[1] + g[1]];
            let speed = if loiter { vmin } else { vmax };
            factors.push(("force", fmt(f[0].hypot(f[1]))));
            factors.push((
                "observed",
                FactorValue::count((0..n).filter(|&k| observes(&sh, k)).count()),
            ));
            let heading = if f[0] == 0.0 && f[1] == 0.0 {
                ctx.state.heading
            } else {
                libm::atan2(f[1], f[0])
            };
            return Update {
                command: Command { heading, speed },
                state: format!("{state}-track"),
                factors,
            };
        }
        if behaviour == ObservationBehaviour::BCmommt && !requests.is_empty() {
            // A free robot answers the nearest help request and intercepts the target.
            let best = requests
                .iter()
                .filter_map(|&k| sh.tracks[k].picture(t).map(|pv| (k, pv)))
                .min_by(|a, b| dist(p, a.1.0).total_cmp(&dist(p, b.1.0)));
            if let Some((k, (q, v))) = best {
                let aim = intercept(p, q, v, vmax);
                factors.push(("help", FactorValue::count(k)));
                factors.push(("distance_m", fmt(dist(p, q))));
                return Update {
                    command: Command {
                        heading: libm::atan2(aim[1] - p[1], aim[0] - p[0]),
                        speed: vmax,
                    },
                    state: "b-help".into(),
                    factors,
                };
            }
        }
        explore(&mut sh, l, ctx, factors)
    }
}

/// Nothing attracts robot `l` and no help is answered: it flies at full speed towards its
/// exploration goal.
fn explore(sh: &mut Shared, l: usize, ctx: &Context<'_>, mut factors: Vec<Factor>) -> Update {
    let (t, p) = (ctx.t, ctx.state.p);
    let goal = sh.explore_goal(l, t);
    let cruise = ctx.limits.speed_max_mps;
    factors.push(("goal_x_m", fmt(goal[0])));
    factors.push(("goal_y_m", fmt(goal[1])));
    let heading = if goal == p {
        ctx.state.heading
    } else {
        libm::atan2(goal[1] - p[1], goal[0] - p[0])
    };
    Update {
        command: Command {
            heading,
            speed: cruise,
        },
        state: "explore".into(),
        factors,
    }
}

fn fmt(x: f64) -> FactorValue<'static> {
    FactorValue::fixed(x, 3)
}
