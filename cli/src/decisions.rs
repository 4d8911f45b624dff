//! `sortie explain FILE --vehicle NAME [--at T | --from A --to B] [--format text|json]`: every
//! guidance decision of one vehicle, with the strategy's state (the dissertation's state numbers
//! for the Ch. 7 gradient search), the factors the rule read with their names from the source,
//! the rule that fired, the commanded heading and speed, and the admissible ranges of that
//! update (Eq. 4.1–4.10) they were clamped into.
//!
//! Decisions:
//! * The decisions are the engine's own record (`Trajectory::decisions`, the same list `sortie
//!   run --format json` writes), so `explain` explains the flight `check` judged: same spec, same
//!   seed, same bits. `--run-index K` explains run K of a Monte Carlo campaign.
//! * `--at T` selects the decision in force at T (the last one at or before T); `--from`/`--to`
//!   the decisions in [A, B]; neither, all of them. Times take a unit (`90 s`, `2 min`) or are
//!   seconds.
//! * The admissible ranges are recomputed from the vehicle's recorded speed at the decision's
//!   instant and the Plan's limits with the engine's own [`Limits::admissible`]: the heading
//!   cone ψ ∓ ψmax (ψmax = turn rate × step) and [V_lower, V_upper] of Eq. 4.9–4.10. A command
//!   the loop had to clamp carries the factor `clamped`.
//! * Every factor name a strategy records is in [`FACTORS`] with its meaning and the source's
//!   symbol and equation; `docs/explain.md` is generated from that table (`SORTIE_BLESS=1 cargo
//!   test -p sortie-cli --test explain`), and the test fails when a flight of a shipped spec
//!   records a factor the table does not explain.

use serde::Serialize;
use sortie_compiler::Exit;
use sortie_engine::plan::Plan;
use sortie_engine::trajectory::{Decision, DecisionRef, Decisions, Trajectory};
use sortie_engine::vehicle::Limits;

/// (name, meaning, source) of every factor a strategy records.
pub const FACTORS: &[(&str, &str, &str)] = &[
    // Ch. 4 TPS / SCH / SIM.
    (
        "waypoint",
        "index of the waypoint being flown to (0-based)",
        "[Z] §4.1",
    ),
    (
        "route_point_m",
        "the point of the route around the hard zones the vehicle aims at instead of the waypoint (x;y m)",
        "issue 13: visibility-graph route",
    ),
    (
        "psi_t_deg",
        "ψ_t, bearing from the vehicle to its aim point",
        "[Z] §4.1.2 step 1",
    ),
    (
        "psi_ref_deg",
        "ψ_ref, ψ_t clamped to the heading-change cone ψ_c ∓ ψmax",
        "[Z] §4.1.2 step 1",
    ),
    (
        "arc1_in_A1",
        "Arc1 points (one step ahead) in A1 (f ≤ fmax), of n headings",
        "[Z] §4.1.2, Eq. 3.13",
    ),
    (
        "arc2_in_A3",
        "Arc2 points (two steps ahead) in A3 (f ≥ fr), of n headings",
        "[Z] §4.1.2, Eq. 3.15",
    ),
    (
        "eliminated",
        "headings eliminated because their Arc2 point is in A3 (case 4)",
        "[Z] §4.1.2 step 5",
    ),
    (
        "f_per_km2",
        "PTEM value f at the commanded Arc1 point, per km²",
        "[Z] Eq. 3.12",
    ),
    (
        "reason",
        "which branch of the TPS rule gave the command",
        "[Z] §4.1.2 steps 5–6",
    ),
    (
        "evaluations",
        "PTEM evaluations this update spent",
        "[Z] §4.1.2",
    ),
    // Ch. 6 point search.
    (
        "risk",
        "risk of the restricted-area search on arc 2: high (all in A_r), low (some), none",
        "[Z] §6.1, Fig. 6.8",
    ),
    (
        "arc2_in_Ar",
        "arc-2 search points inside the restricted area A_r (f ≥ fr), of N_s",
        "[Z] §6.1",
    ),
    (
        "f_R_per_km2",
        "f at the rightmost arc-1 point ψ_R, per km² (case 1)",
        "[Z] Eq. 6.6",
    ),
    (
        "f_L_per_km2",
        "f at the leftmost arc-1 point ψ_L, per km² (case 1)",
        "[Z] Eq. 6.6",
    ),
    (
        "v_est_mps",
        "V̂_t, the estimated target speed",
        "[Z] Eq. 5.14–5.15",
    ),
    (
        "remaining",
        "arc-1 points left after the restricted ones are removed (low risk)",
        "[Z] §6.1 case 2–3",
    ),
    (
        "remaining_in_circle",
        "remaining arc-1 points inside the proximity circle",
        "[Z] Eq. 6.8",
    ),
    (
        "psi_hdc_deg",
        "ψ_HDC, the heading-difference constraint's half-width from the target speed",
        "[Z] Eq. 6.3 (point search), §7.1.5 Fig. 7.7 (gradient)",
    ),
    (
        "searchable_heading_range",
        "the Searchable Heading Range HC ∩ HD (arcs)",
        "[Z] Eq. 6.4",
    ),
    (
        "shr_in_circle",
        "SHR points inside the proximity circle (case 4)",
        "[Z] Eq. 6.12",
    ),
    (
        "proximity_cone",
        "headings whose ray enters the proximity circle (arcs)",
        "[Z] Eq. 6.1",
    ),
    (
        "psi_cl_deg",
        "ψ_cl, the heading of the search point closest to the predicted target",
        "[Z] Eq. 6.10",
    ),
    (
        "look_ahead_clear",
        "whether the 5 look-ahead points along ψ_cl stay out of A_r (case 5)",
        "[Z] Eq. 6.14",
    ),
    (
        "v_req_mps",
        "V_req, the speed that reaches the proximity circle along ψ_cl (case 5)",
        "[Z] Eq. 6.15, App. A",
    ),
    (
        "psi_cmd_deg",
        "the heading the rule commanded, before the loop's clamp",
        "[Z] Fig. 6.8",
    ),
    // Ch. 7 gradient search (and its use in Ch. 8 and Ch. 9).
    (
        "F1",
        "Factor 1, the risk ahead: NONE, LOW or HIGH from the three look-ahead points",
        "[Z] Eq. 7.7–7.8, Table 7.1",
    ),
    (
        "F2",
        "Factor 2: can the UAV fly into the proximity disk D_p this update (V_base ∩ V_PR ≠ ∅)",
        "[Z] Eq. 7.9",
    ),
    (
        "F3",
        "Factor 3: are the headings close (V_base ∩ V_HDC ≠ ∅)",
        "[Z] Eq. 7.10",
    ),
    (
        "F4",
        "Factor 4: is the UAV heading towards D_p (ψ_LOS ∈ V_base ∩ V_HDC)",
        "[Z] Eq. 7.11",
    ),
    (
        "f_ahead_per_km2",
        "f at the look-ahead points of the current, right and left headings, per km²",
        "[Z] Eq. 7.7–7.8",
    ),
    (
        "n",
        "n = ⌈π / (2ψmax)⌉, updates for a 90° turn, sets the look-ahead distance",
        "[Z] Eq. 7.7–7.8",
    ),
    (
        "psi_min_deg",
        "ψ_min, the steepest-descent heading of the PTEM (ψ_min,avg at a local minimum)",
        "[Z] Eq. 3.21, 7.35",
    ),
    (
        "local_min",
        "whether a local minimum lies ahead along ψ_min, so ψ_min,avg is used",
        "[Z] §7.1.6, Eq. 7.32–7.35",
    ),
    (
        "V_HC",
        "V_HC, the heading-change cone ψ ∓ ψmax",
        "[Z] §7.1.1",
    ),
    (
        "V_HDC",
        "V_HDC, the headings within ψ_HDC of the target heading",
        "[Z] §7.1.5",
    ),
    (
        "V_PR",
        "V_PR, the headings that reach D_p in one update",
        "[Z] §7.1.1, law of cosines",
    ),
    ("V_FPR", "V_FPR = V_HC ∩ V_PR", "[Z] §7.1.1"),
    (
        "V_SHR",
        "V_SHR, the safe heading range (headings whose look-ahead stays out of A_r)",
        "[Z] §7.1.2",
    ),
    (
        "psi_los_deg",
        "ψ_LOS, the line-of-sight angle to the target point",
        "[Z] Eq. 7.2",
    ),
    (
        "psi_los_rate_degps",
        "ψ̇_LOS, the line-of-sight rate",
        "[Z] Eq. 7.3",
    ),
    (
        "psi_temp_deg",
        "ψ_temp of the in-disk blend (states 4, 8)",
        "[Z] Eq. 7.16–7.22",
    ),
    (
        "psi_tg_deg",
        "ψ_tg, the target-heading term of the in-disk blend (states 4, 8)",
        "[Z] Eq. 7.23",
    ),
    (
        "y_L2_m",
        "y_L2, the far intersection of the heading axis with the disk (local frame)",
        "[Z] App. A, Eq. A.6",
    ),
    (
        "alpha_sch",
        "α_sch of the blend (the gradient tracker)",
        "[Z] Eq. 7.25",
    ),
    (
        "alpha",
        "gradient tracker: α of the blend ψ_des = α ψ_tg + (1−α) ψ_temp (Eq. 7.24, 7.26); stand-off: the scaling α ≥ 0 of the vector field (Eq. D-22)",
        "[Z] Eq. 7.24; [D] Eq. D-22",
    ),
    (
        "psi_des_deg",
        "ψ_des, the desired heading of the state",
        "[Z] §7.1.3, Eq. 7.13–7.26",
    ),
    (
        "V_AHR",
        "V_AHR, the admissible heading range of the state; ψ_cmd is ψ_des or its nearest boundary",
        "[Z] §7.1.3, Eq. 7.14–7.15",
    ),
    (
        "e_m",
        "e(k), the position error driving the speed law",
        "[Z] Eq. 7.27",
    ),
    (
        "V_des_mps",
        "V_des, the desired speed (Eq. 7.28 in states 1–8, 7.29 in state 9)",
        "[Z] Eq. 7.28–7.29",
    ),
    // Ch. 8 cooperative tracking.
    (
        "coop_mode",
        "cooperative, centred (non-cooperative i) or side-by-side (non-cooperative ii)",
        "[Z] §8.2.2",
    ),
    (
        "r_p_m",
        "every member's disk radius r_p,j, member order (m)",
        "[Z] §8.1.2",
    ),
    (
        "disk_centre_m",
        "every member's disk centre c_j on the formation line (x;y m)",
        "[Z] Fig. 8.2",
    ),
    (
        "r_min_m",
        "r_min,j, the PTEM minimum on each disk (x;y m)",
        "[Z] §8.1.3, §3.6",
    ),
    (
        "f_min_per_km2",
        "f_min,j, the PTEM value at r_min,j, per km²",
        "[Z] Eq. 8.1",
    ),
    ("d_min_m", "d_min,j = |r_min,j − r_t|", "[Z] Eq. 8.2"),
    (
        "J_t",
        "J_t = K_tc Σ f_min,j + α K_dc Σ d_min,j, the team cost",
        "[Z] Eq. 8.1–8.2",
    ),
    (
        "grad_J",
        "∇J_t by forward differences, one component per member",
        "[Z] Eq. 8.3–8.4",
    ),
    (
        "radii_updated",
        "whether ‖∇J_t‖ passed the threshold and the radii stepped",
        "[Z] Eq. 8.5–8.7",
    ),
    // Ch. 9 virtual target.
    ("vt_x_m", "the virtual target's position, x", "[Z] §9.1"),
    ("vt_y_m", "the virtual target's position, y", "[Z] §9.1"),
    ("vt_heading_deg", "the virtual target's heading", "[Z] §9.1"),
    (
        "vt_speed_mps",
        "V_VT, the virtual target's speed",
        "[Z] §9.1",
    ),
    (
        "vt_arrived",
        "whether the virtual target has reached the end of its path",
        "[Z] §9.1",
    ),
    (
        "vt_replanned",
        "whether this update re-planned the virtual target (rendezvous)",
        "[Z] §9.2",
    ),
    (
        "vt_required_mps",
        "the speed the re-plan needs to arrive on time",
        "[Z] §9.2",
    ),
    (
        "vt_speed_clip",
        "which speed limit the re-planned V_VT was clipped to (vmax, vmin, none)",
        "[Z] §9.2",
    ),
    // INDECT stand-off.
    ("r_m", "r, the distance from the target", "[D] §3.2"),
    (
        "r_minus_R_m",
        "r − R, the distance from the stand-off circle",
        "[D] Eq. D-20",
    ),
    ("beta", "β of the Lyapunov vector field", "[D] Eq. D-20"),
    (
        "theta_deg",
        "θ, the member's phase angle on the circle",
        "[D] Eq. D-28",
    ),
    (
        "theta_D_deg",
        "θ_D, the phase the group assigns the member",
        "[D] Eq. D-28",
    ),
    ("v_phase_mps", "the phase-keeping speed", "[D] Eq. D-29"),
    (
        "standoff",
        "cannot-keep-up: no α ≥ 0 exists, the UAV flies full speed along the target's velocity",
        "[D] Eq. D-7",
    ),
    // INDECT observation (CMOMMT).
    (
        "marks",
        "targets that attract the robot this update",
        "[D] §4.2, Parker's CMOMMT",
    ),
    (
        "assigned",
        "the target the supervisor assigned (A-CMOMMT)",
        "[D] §4.2",
    ),
    (
        "force",
        "magnitude of the attraction plus the repulsion from other robots",
        "[D] §4.2",
    ),
    (
        "observed",
        "targets observed by the team this update",
        "[D] §4.2, metric A",
    ),
    (
        "help",
        "the target whose help request the robot answers (B-CMOMMT)",
        "[D] §4.2",
    ),
    (
        "distance_m",
        "distance to the target of the answered help request",
        "[D] §4.2",
    ),
    ("goal_x_m", "the exploration goal, x", "[D] §4.2"),
    ("goal_y_m", "the exploration goal, y", "[D] §4.2"),
    (
        "threat_deflection_deg",
        "how far the threat filter turned the command away from a threat",
        "[D] §4.2",
    ),
    // INDECT hierarchy (team / sub-team / vehicle agents).
    (
        "sub-team",
        "the member's sub-team and its hexagon tile (axial q, r), by the tile of its start",
        "[D] §4.1.1",
    ),
    (
        "leader",
        "the sub-team's leader: its lowest-ordered operational member (succession by absolute ordering)",
        "[D] §4.1.2",
    ),
    (
        "give-up loss",
        "the increase of the sub-team's planned distance if it gave up this member (its tasks re-auctioned within the sub-team)",
        "[D] §4.1.2",
    ),
    (
        "task",
        "the task being flown to (t1 = the first of `tasks`)",
        "[D] §4.1.1",
    ),
    (
        "assignment",
        "how the task came to this member: the auction and the winning sub-team's bid (added travel distance), or the rescheduling after a loss",
        "[D] §4.1.1–4.1.2",
    ),
    // The loop (every strategy).
    (
        "guard",
        "the zone/intruder guard changed the command: keep-out (a zone's margin), avoid (an intruder), escape (leaving a zone)",
        "issue 13",
    ),
    (
        "guard_deflection_deg",
        "how far the guard turned the command",
        "issue 13",
    ),
    (
        "intruders_sensed",
        "intruders inside the vehicle's field of regard",
        "issue 13, well-clear",
    ),
    (
        "clamped",
        "the command was outside the admissible ranges of Eq. 4.1–4.10 and was clamped into them",
        "[Z] Eq. 4.1–4.10",
    ),
];

/// The meaning and source of a factor, if the table has it.
pub fn factor(name: &str) -> Option<(&'static str, &'static str)> {
    FACTORS
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, m, s)| (*m, *s))
}

/// What a state label means, with its source.
/// The source's number of a state label: `state-N` (Table 7.1) or `case-N` (Fig. 6.8, §4.1.2).
fn state_number(state: &str) -> Option<u8> {
    state
        .strip_prefix("state-")
        .or_else(|| state.strip_prefix("case-"))
        .and_then(|s| s.parse().ok())
}

pub fn state_meaning(strategy: &str, state: &str) -> String {
    let n = state_number(state);
    match (strategy, state, n) {
        (_, "no-estimate", _) => "no target estimate yet: only the risk ahead (F1) is asked".into(),
        (_, "finished", _) => "the last waypoint is reached".into(),
        (_, s, Some(k)) if s.starts_with("state-") => match k {
            1 => "state 1 ([Z] Table 7.1): no risk, outside D_p, headings close, heading towards D_p",
            2 => "state 2 ([Z] Table 7.1): no risk, outside D_p, headings close, not heading towards D_p",
            3 => "state 3 ([Z] Table 7.1): no risk, outside D_p, headings not close",
            4 => "state 4 ([Z] Table 7.1): no risk, within reach of D_p (the state the strategy keeps)",
            5 => "state 5 ([Z] Table 7.1): low risk, as 1",
            6 => "state 6 ([Z] Table 7.1): low risk, as 2",
            7 => "state 7 ([Z] Table 7.1): low risk, as 3",
            8 => "state 8 ([Z] Table 7.1): low risk, as 4",
            9 => "state 9 ([Z] Table 7.1): high risk: slowest speed, sharpest turn away (Eq. 7.29)",
            _ => "unknown state",
        }
        .into(),
        ("point-search", _, Some(k)) => match k {
            1 => "case 1 ([Z] Fig. 6.8): high risk, sharpest turn to the lower-PTEM side at Vmin (Eq. 6.6–6.7)",
            2 => "case 2 ([Z] Fig. 6.8): low risk, remaining points in the circle, ψ_min-pr (Eq. 6.8–6.9)",
            3 => "case 3 ([Z] Fig. 6.8): low risk, none in the circle, ψ_cl (Eq. 6.10–6.11)",
            4 => "case 4 ([Z] Fig. 6.8): no risk, SHR points in the circle, ψ_min-pr over them (Eq. 6.12–6.13)",
            5 => "case 5 ([Z] Fig. 6.8): no risk, the SHR meets the proximity cone, ψ_cl with V_req (Eq. 6.14–6.15)",
            6 => "case 6 ([Z] Fig. 6.8): no risk, heading away, ψ_cl (Eq. 6.16–6.17)",
            7 => "case 7 ([Z] Fig. 6.8): HC and HD cones disjoint, the HC edge nearest the target heading (Eq. 6.18–6.19)",
            _ => "unknown case",
        }
        .into(),
        (_, _, Some(k)) => match k {
            1 => "case 1 ([Z] §4.1.2): every Arc1 point in A1: (ψ_ref, V_c)",
            2 => "case 2 ([Z] §4.1.2): Arc1 mixed A1/A2: (ψ_ref, V_c) if in A1, else the search",
            3 => "case 3 ([Z] §4.1.2): no Arc1 point in A1: the heading and speed search",
            4 => "case 4 ([Z] §4.1.2): some Arc2 points in A3: those headings eliminated, then the search",
            5 => "case 5 ([Z] §4.1.2): every Arc2 point in A3: only the sharpest turns ψ_c ∓ ψmax",
            _ => "unknown case",
        }
        .into(),
        (_, "orbit", _) => "on the stand-off vector field ([D] Eq. D-20–D-22)".into(),
        (_, "saturated", _) => "the vector field asks more than the vehicle can: full speed along the target's velocity ([D] Eq. D-7)".into(),
        (_, "over-target", _) => "exactly over the target, every direction leads out: heading held ([D] §3.2)".into(),
        (_, "explore", _) => "nothing attracts the robot: full speed to its exploration goal ([D] §4.2)".into(),
        (_, "b-help", _) => "answering the nearest help request ([D] §4.2, B-CMOMMT)".into(),
        (_, s, _) if s.ends_with("-track") => "tracking the targets that attract it ([D] §4.2)".into(),
        _ => String::new(),
    }
}

/// The rule that fired, in the source's rule form where it has one.
fn rule_of(strategy_state: &str, factors: &[(String, String)]) -> String {
    let get = |k: &str| {
        factors
            .iter()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.as_str())
    };
    if let Some(n) = strategy_state.strip_prefix("state-") {
        // Rule form (7.12): the factors asked, in order.
        let mut conds = vec![];
        for f in ["F1", "F2", "F3", "F4"] {
            match get(f) {
                Some(v) if v != "N/A" => conds.push(format!("{f} = {v}")),
                _ => {}
            }
        }
        return format!("IF {} THEN state = {n} ([Z] Eq. 7.12)", conds.join(" AND "));
    }
    if let Some(r) = get("reason") {
        return r.to_string();
    }
    if let Some(g) = get("guard") {
        return format!("guard: {g}");
    }
    String::new()
}

#[derive(Debug, Serialize)]
pub struct Explained {
    pub mission: String,
    pub vehicle: String,
    pub strategy: String,
    pub seed: u64,
    pub step_s: f64,
    pub limits: LimitsOut,
    /// How many of the listed decisions are in each state.
    pub states: Vec<(String, usize)>,
    pub decisions: Vec<DecisionOut>,
}

#[derive(Debug, Serialize)]
pub struct LimitsOut {
    pub speed_min_mps: f64,
    pub speed_max_mps: f64,
    pub accel_min_mps2: f64,
    pub accel_max_mps2: f64,
    pub turn_rate_degps: f64,
}

#[derive(Debug, Serialize)]
pub struct FactorOut {
    pub name: String,
    pub value: String,
    pub meaning: String,
    pub source: String,
}

#[derive(Debug, Serialize)]
pub struct DecisionOut {
    pub t_s: f64,
    pub state: String,
    /// The dissertation's state number (Table 7.1) or case number (Fig. 6.8, §4.1.2).
    pub state_number: Option<u8>,
    pub state_meaning: String,
    pub rule: String,
    pub factors: Vec<FactorOut>,
    /// The vehicle's heading and speed when it decided.
    pub heading_deg: f64,
    pub speed_mps: f64,
    pub heading_cmd_deg: f64,
    pub speed_cmd_mps: f64,
    /// The admissible ranges of this update (Eq. 4.1–4.10): [ψ − ψmax, ψ + ψmax] (deg, not
    /// wrapped) and [V_lower, V_upper].
    pub admissible_heading_deg: [f64; 2],
    pub admissible_speed_mps: [f64; 2],
    pub clamped: bool,
}

/// Which decisions to list.
#[derive(Debug, Clone, Copy)]
pub enum Select {
    All,
    At(f64),
    Between(f64, f64),
}

/// The selected decisions, owned (a handful per explanation).
fn pick(ds: &Decisions, sel: Select) -> Vec<Decision> {
    let owned = |d: DecisionRef<'_>| d.to_decision();
    match sel {
        Select::All => ds.iter().map(owned).collect(),
        Select::At(t) => ds
            .iter()
            .rev()
            .find(|d| d.t_s <= t)
            .map(owned)
            .into_iter()
            .collect(),
        Select::Between(a, b) => ds
            .iter()
            .filter(|d| d.t_s >= a && d.t_s <= b)
            .map(owned)
            .collect(),
    }
}

/// The explanation of `vehicle`'s decisions in `traj` (a trajectory of a flight of `plan`).
pub fn explain(plan: &Plan, traj: &Trajectory, sel: Select) -> Result<Explained, String> {
    let v = plan
        .vehicles
        .iter()
        .find(|v| v.name == traj.entity)
        .ok_or_else(|| format!("`{}` is not a vehicle of the plan", traj.entity))?;
    let strategy = v.guidance.strategy_name().to_string();
    let lim = v.limits;
    let mut out = vec![];
    let mut counts: Vec<(String, usize)> = vec![];
    for d in pick(&traj.decisions, sel) {
        // The vehicle's state when it decided: the sample at the decision's instant (samples
        // are recorded at every guidance step), else the last one before it.
        let s = traj
            .samples
            .iter()
            .rev()
            .find(|s| s.t_s <= d.t_s + 1e-9)
            .or(traj.samples.first())
            .ok_or("the trajectory has no samples")?;
        let adm = lim.admissible(s.speed_mps, plan.step_s);
        let psi = s.heading_rad.to_degrees();
        let factors = d
            .factors
            .iter()
            .map(|(n, val)| {
                let (m, src) = factor(n).unwrap_or(("(not in the glossary)", ""));
                FactorOut {
                    name: n.clone(),
                    value: val.clone(),
                    meaning: m.to_string(),
                    source: src.to_string(),
                }
            })
            .collect();
        let number = state_number(&d.state);
        match counts.iter_mut().find(|(s, _)| *s == d.state) {
            Some((_, n)) => *n += 1,
            None => counts.push((d.state.clone(), 1)),
        }
        out.push(DecisionOut {
            t_s: d.t_s,
            state: d.state.clone(),
            state_number: number,
            state_meaning: state_meaning(&strategy, &d.state),
            rule: rule_of(&d.state, &d.factors),
            factors,
            heading_deg: psi,
            speed_mps: s.speed_mps,
            heading_cmd_deg: d.heading_cmd_rad.to_degrees(),
            speed_cmd_mps: d.speed_cmd_mps,
            admissible_heading_deg: [
                psi - adm.psi_max.to_degrees(),
                psi + adm.psi_max.to_degrees(),
            ],
            admissible_speed_mps: [adm.v_lower, adm.v_upper],
            clamped: d.factors.iter().any(|(n, _)| n == "clamped"),
        });
    }
    counts.sort();
    Ok(Explained {
        mission: plan.name.clone(),
        vehicle: traj.entity.clone(),
        strategy,
        seed: plan.seed,
        step_s: plan.step_s,
        limits: LimitsOut {
            speed_min_mps: lim.speed_min_mps,
            speed_max_mps: lim.speed_max_mps,
            accel_min_mps2: lim.accel_min_mps2,
            accel_max_mps2: lim.accel_max_mps2,
            turn_rate_degps: lim.turn_rate_radps.to_degrees(),
        },
        states: counts,
        decisions: out,
    })
}

/// The text form: one block per decision.
pub fn text(e: &Explained) -> String {
    let mut s = format!(
        "{} — vehicle `{}` ({}), seed {}, step {} s; limits: speed {:.3} .. {:.3} m/s, accel {:.3} .. {:.3} m/s², turn rate {:.3} deg/s\n",
        e.mission,
        e.vehicle,
        e.strategy,
        e.seed,
        e.step_s,
        e.limits.speed_min_mps,
        e.limits.speed_max_mps,
        e.limits.accel_min_mps2,
        e.limits.accel_max_mps2,
        e.limits.turn_rate_degps
    );
    let states: Vec<String> = e.states.iter().map(|(k, n)| format!("{k} ×{n}")).collect();
    s.push_str(&format!(
        "{} decisions; states: {}\n",
        e.decisions.len(),
        states.join(", ")
    ));
    for d in &e.decisions {
        s.push_str(&format!("\nt = {} s  {}", d.t_s, d.state));
        if !d.state_meaning.is_empty() {
            s.push_str(&format!(" — {}", d.state_meaning));
        }
        s.push('\n');
        if !d.rule.is_empty() {
            s.push_str(&format!("  rule: {}\n", d.rule));
        }
        s.push_str(&format!(
            "  command: heading {:.3} deg in [{:.3}, {:.3}], speed {:.3} m/s in [{:.3}, {:.3}]{}  (was heading {:.3} deg, speed {:.3} m/s)\n",
            d.heading_cmd_deg,
            d.admissible_heading_deg[0],
            d.admissible_heading_deg[1],
            d.speed_cmd_mps,
            d.admissible_speed_mps[0],
            d.admissible_speed_mps[1],
            if d.clamped { ", clamped" } else { "" },
            d.heading_deg,
            d.speed_mps
        ));
        let w = d.factors.iter().map(|f| f.name.len()).max().unwrap_or(0);
        for f in &d.factors {
            s.push_str(&format!(
                "  {:w$}  {:<24}  {}{}\n",
                f.name,
                f.value,
                f.meaning,
                if f.source.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", f.source)
                }
            ));
        }
    }
    s
}

/// `docs/explain.md`, generated from [`FACTORS`].
pub fn doc() -> String {
    let mut s = String::from(
        "# `sortie explain`: why guidance did what it did\n\n\
<!-- Generated from cli/src/decisions.rs (FACTORS). Do not edit by hand: run\n     \
SORTIE_BLESS=1 cargo test -p sortie-cli --test explain -->\n\n\
`sortie explain FILE --vehicle NAME [--at T | --from A --to B] [--format text|json]` flies the\n\
spec (same seed, same bits as `sortie check`; `--run-index K` for run K of a Monte Carlo\n\
campaign) and lists each guidance decision of the vehicle: its time, the strategy's state (the\n\
dissertation's state numbers 1–9 of Table 7.1 for the gradient search, cases 1–7 of Fig. 6.8 for\n\
point search, cases 1–5 of §4.1.2 for TPS), the rule that fired (for the gradient search in the\n\
rule form of Eq. 7.12), every factor the rule read with its value, and the commanded heading\n\
and speed with the admissible ranges of that update (Eq. 4.1–4.10: the heading cone ψ ∓ ψmax,\n\
ψmax = turn rate × step, and [V_lower, V_upper]). `--at T` gives the decision in force at T,\n\
`--from`/`--to` the decisions in a window; times take a unit (`90s`, `\"90 s\"`, `2min`).\n\n\
`sortie explain CODE` still prints the documentation of a diagnostic (`E0202`) or property\n\
(`P0004`) code.\n\n\
```sh\n\
sortie explain specs/ch7-case1.mission --vehicle new --at 600s\n\
sortie explain specs/ch7-case1.mission --vehicle new --format json\n\
```\n\n\
JSON: `mission`, `vehicle`, `strategy`, `seed`, `step_s`, `limits`, `states` (count per state\n\
label), and `decisions`, each with `t_s`, `state`, `state_number`, `state_meaning`, `rule`,\n\
`factors` (`name`, `value`, `meaning`, `source`), `heading_deg`, `speed_mps` (the vehicle when\n\
it decided), `heading_cmd_deg`, `speed_cmd_mps`, `admissible_heading_deg`,\n\
`admissible_speed_mps` and `clamped`. Headings are in degrees from +x, counter-clockwise (the\n\
engine's convention; `bearing` in a spec is a compass bearing).\n\n\
## Factors\n\n\
Sources: [Z] the 2007 dissertation (chapter, equation), [D] the INDECT deliverable.\n\n\
| factor | meaning | source |\n|---|---|---|\n",
    );
    for (n, m, src) in FACTORS {
        s.push_str(&format!(
            "| `{n}` | {} | {} |\n",
            m.replace('|', "\\|"),
            src.replace('|', "\\|")
        ));
    }
    s
}

/// A time on the command line: seconds, or a number with `s`, `min` or `h`.
pub fn parse_time(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (num, scale) = if let Some(n) = t.strip_suffix("min") {
        (n, 60.0)
    } else if let Some(n) = t.strip_suffix('h') {
        (n, 3600.0)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else {
        (t, 1.0)
    };
    match num.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v * scale),
        _ => Err(format!(
            "`{s}` is not a time (write e.g. `90`, `90 s`, `2 min`)"
        )),
    }
}

/// The exit code for a wrong vehicle name: the names the spec has.
pub fn unknown_vehicle(plan: &Plan, name: &str) -> Exit {
    let names: Vec<&str> = plan.vehicles.iter().map(|v| v.name.as_str()).collect();
    eprintln!(
        "error: `{name}` is not a vehicle of mission \"{}\"; its vehicles: {}",
        plan.name,
        if names.is_empty() {
            "none".to_string()
        } else {
            names.join(", ")
        }
    );
    Exit::Spec
}
