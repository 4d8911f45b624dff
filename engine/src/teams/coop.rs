//! Ch. 8 cooperative target tracking ([Z] §8.1): the `coop-tracking` team.
//!
//! Every member runs the same algorithm onboard (decentralised, §8.2.1): it keeps its own copy of
//! every member's disk radius (all start at the Plan's initial radii, which each UAV knows), and
//! at each guidance update, from its own (fused) target estimate:
//! 1. target point r_t = r̂_t(k+1) (the Ch. 7 disk centre, Eq. 7.5);
//! 2. disk centres on the formation line (Fig. 8.2, [resolution] §1.6.1):
//!    e_f,j = u(ψ̂_t − π/2 + θ + 2πj/N), c_j = r_t + (r_pj − a_j) e_f,j — for N = 2 exactly
//!    c_1 = r_t + (r_p1 − a1) e_f,
//!    c_2 = r_t − (r_p2 − a2) e_f with θ from the (right) normal to the target heading; `centred`
//!    (non-cooperative (i)) puts every centre on r_t;
//! 3. f_min,j, r_min,j: the minimum of the PTEM on disk j (§3.6 via `disk_minima`; values
//!    within 1e-9 relative or 1e-9 · min(fmax, fr) absolute of the least are one minimum, and
//!    ties go nearest the target), evaluated on the §8.1.3 subset of terms whose
//!    3σ circle contains member j's position ([`LocalSubset::snapshot_at`]); when r_t itself
//!    attains the minimum (e.g. no term there, §8.1.3) r_min = r_t, f_min = d_min = 0 up to the
//!    map; d_min,j = |r_min,j − r_t|;
//! 4. J_t = K_tc Σ f_min,j + α K_dc Σ d_min,j (8.1–8.2), f in per m², d in m;
//! 5. `cooperative` only: forward differences (8.3–8.4) with Δr_pj = `radius_step_m` (N + 1 cost
//!    evaluations, only disk j re-minimised for partial j), and if ‖∇J_t‖ > threshold the step
//!    (8.5–8.7): r_pj += Δr_p·(−∂_j J/‖∇J‖) (for N = 2 exactly Δr_p cos/sin ψ_Jtmin), clipped to
//!    [r_min,j, r_max,j]. The new radii are used from the next update (the current r_min,j(k)
//!    steers now);
//! 6. §8.1.5: the member's Ch. 7 tracker ([`GradientTracker`]) pursues a small disk
//!    (`small_disk_m`) centred on its own r_min,j (LOS and disk at r_min,j, target heading and
//!    speed from the estimate), and the speed law's position error (7.28) is the LOS distance
//!    |r_min,j − r_u| instead of e(k) (States 1–8; State 9 keeps 7.29).
//!
//! The other members' positions (needed for their 3σ subsets, §8.2.1) come from the team hook:
//! [`TeamBehaviour::finished`] sees every position after each dynamics step, i.e. the positions
//! are received without delay. The cost is evaluated on the member's own PTEM copy (with the
//! §8.1.4 collision terms). Cooperative estimation is the loop's: measurements are sent within
//! link range with the link delay and fused by (5.29) in the position estimator.
//! Recorded per update: coop_mode, r_p (every radius, m), disk_centre_m, r_min, f_min_per_km2, d_min_m, J_t,
//! grad_J, radii_updated, then the tracker's factors (state-N as in Ch. 7).
//!
//! §8.1.3 subset: chosen at each member's position ([`LocalSubset`]), never dropping the §8.1.4
//! collision terms (see there); `pdf_subset = false` (spec `pdf subset off`) minimises on the
//! whole map, the ablation of the subset. Every decision records each disk's centre
//! (`disk_centre_m`, "x;y" per member) and radius (`r_p_m`), so `sortie run --format json
//! --out DIR` shows them in the trajectory files' `decisions`.
//!
//! **Measured on the §2.5 case** by `tests/coop.rs`, which writes the Ch. 8 rows (33–42) of
//! `docs/fidelity.md` from the flights (a_j = 5 m, α re-derived by its rule, K_e = 0.0004, the
//! searched map of `specs/ch8-coop.mission`): the totals per K_tc, the non-cooperative modes,
//! the final radii and r_ca are there, not copied here (a copy went stale once). The algorithm
//! is not tuned; the map is searched (`MAP_SEARCH` in the test).
//!
//! **Every disk on this member's own map** (the literal reading of §8.1.4 and §8.2.1: each UAV
//! adds a pdf per other UAV to its PTEM, and computes J_t onboard): this member's copy holds a
//! collision term at each other member, so the other member's disk j is minimised with a bump
//! at UAV j itself (UAV j's own copy has it at this member instead). Only this member's copies
//! of the other radii are affected (its own disk is exact), through the normalised step of
//! (8.5)–(8.7). The alternative reading (disk j on member j's copy: that term moved to this
//! member) was measured and not adopted: total TELR K_tc 0 / 0.4 / 0.5 / 0.7 / 1 = 0.835 / 0.744
//! / 0.722 / 0.641 / 0.458, and the pair came within 27 m (K_tc 0.4, 987 s) and 246 m (K_tc 0.5,
//! 993 s): r_ca is then lost at the spec's K_tc.

use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::{Arc, Mutex};

use crate::error::EngineError;
use crate::guidance::gradient::{GradientTracker, TrackInput, predict};
use crate::guidance::{Context, Strategy, Update};
use crate::plan::{self, CoopMode, CoopTracking, Plan, Vec2};
use crate::teams::TeamBehaviour;
use crate::trajectory::{Factor, FactorValue, ListLayout, NumFmt};
use crate::vehicle::Command;
use crate::world::ptem::{LocalSubset, Ptem, Snapshot};

/// The 3σ of §8.1.3.
pub const SUBSET_K: f64 = 3.0;

/// One member's view of one disk at one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskEval {
    pub centre: Vec2,
    pub radius: f64,
    pub r_min: Vec2,
    /// per m²
    pub f_min: f64,
    pub d_min: f64,
}

/// The disk centres (step 2 of the module docs) for target point `r_t` and heading `psi_t`.
pub fn disk_centres(spec: &CoopTracking, radii: &[f64], r_t: Vec2, psi_t: f64) -> Vec<Vec2> {
    let n = radii.len() as f64;
    radii
        .iter()
        .zip(&spec.members)
        .enumerate()
        .map(|(j, (&r, m))| match spec.mode {
            CoopMode::Centred => r_t,
            CoopMode::Cooperative | CoopMode::SideBySide => {
                let a = psi_t - FRAC_PI_2 + spec.formation_angle_rad + 2.0 * PI * j as f64 / n;
                let (s, c) = libm::sincos(a);
                [
                    r_t[0] + (r - m.overlap_m) * c,
                    r_t[1] + (r - m.overlap_m) * s,
                ]
            }
        })
        .collect()
}

/// f_min, r_min, d_min of one disk on `snap` (step 3: the map the member's subset keeps).
pub fn evaluate_disk(snap: &Snapshot, centre: Vec2, radius: f64, r_t: Vec2) -> DiskEval {
    let f_t = snap.value(r_t);
    let d_t = (r_t[0] - centre[0]).hypot(r_t[1] - centre[1]);
    let mins = snap.disk_minima(centre, radius.max(0.0));
    // Values within `tie` of the smallest are one minimum (ties nearest the target, §8.1.3).
    let fmin = mins.iter().map(|m| m.value).fold(f64::INFINITY, f64::min);
    let tie = tie_eps(snap, fmin);
    let best = mins
        .iter()
        .copied()
        .filter(|m| m.value <= fmin + tie)
        .min_by(|a, b| {
            let da = (a.at[0] - r_t[0]).hypot(a.at[1] - r_t[1]);
            let db = (b.at[0] - r_t[0]).hypot(b.at[1] - r_t[1]);
            da.total_cmp(&db).then(a.value.total_cmp(&b.value))
        });
    match best {
        Some(m) if !(d_t <= radius && f_t <= fmin + tie) => DiskEval {
            centre,
            radius,
            r_min: m.at,
            f_min: m.value,
            d_min: (m.at[0] - r_t[0]).hypot(m.at[1] - r_t[1]),
        },
        _ => DiskEval {
            centre,
            radius,
            r_min: r_t,
            f_min: f_t,
            d_min: 0.0,
        },
    }
}

/// How far above the smallest value f counts as the minimum: 1e-9 relative, and absolutely the
/// guidance snapshots' cutoff 1e-9 · min(fmax, fr) (below it every strategy takes a term as 0).
/// Without the absolute part a disk the 3σ subset leaves empty but for a far §8.1.4 term (f
/// 0 to 1e-258 per m² over the whole disk) chose its r_min by the bits of underflowed tails:
/// the θ = 0 point of the circle or the first seed, hundreds of m from r_t, instead of r_t.
/// At α·K_dc ~ 1e-12 per m the tie is worth less than 1e-4 m of the distance term.
fn tie_eps(snap: &Snapshot, fmin: f64) -> f64 {
    let cutoff = 1e-9 * snap.fmax.unwrap_or(snap.fr).min(snap.fr);
    (1e-9 * fmin.abs()).max(cutoff)
}

/// J_t of Eq. 8.1 from its disks.
pub fn cost(spec: &CoopTracking, disks: &[DiskEval]) -> f64 {
    let k_dc = 1.0 - spec.k_tc;
    disks
        .iter()
        .map(|d| spec.k_tc * d.f_min + spec.alpha * k_dc * d.d_min)
        .sum()
}

/// The outcome of one cooperative step for one member.
#[derive(Debug, Clone, PartialEq)]
pub struct CoopStep {
    pub disks: Vec<DiskEval>,
    pub j_t: f64,
    pub gradient: Vec<f64>,
    pub updated: bool,
    /// Radii for the next update.
    pub next_radii: Vec<f64>,
}

/// Steps 2–5 of the module docs on `ptem` at `t` for all members (positions in member order).
pub fn cooperative_step(
    spec: &CoopTracking,
    ptem: &Ptem,
    t: f64,
    radii: &[f64],
    positions: &[Vec2],
    r_t: Vec2,
    psi_t: f64,
) -> CoopStep {
    // §8.1.3: disk j is minimised on the terms whose 3σ circle holds UAV j (collision terms
    // always, see `LocalSubset`), or on the whole map when the spec switches the subset off.
    let snaps: Vec<Snapshot> = if spec.pdf_subset {
        let subset = LocalSubset::new(ptem, t, SUBSET_K);
        positions.iter().map(|&p| subset.snapshot_at(p)).collect()
    } else {
        vec![ptem.snapshot(t); radii.len()]
    };
    let centres = disk_centres(spec, radii, r_t, psi_t);
    let disks: Vec<DiskEval> = (0..radii.len())
        .map(|j| evaluate_disk(&snaps[j], centres[j], radii[j], r_t))
        .collect();
    let j_t = cost(spec, &disks);
    let mut next_radii = radii.to_vec();
    let mut gradient = vec![0.0; radii.len()];
    let mut updated = false;
    if spec.mode == CoopMode::Cooperative && spec.radius_step_m > 0.0 {
        let dr = spec.radius_step_m;
        let k_dc = 1.0 - spec.k_tc;
        for j in 0..radii.len() {
            let mut rj = radii.to_vec();
            rj[j] += dr;
            let cj = disk_centres(spec, &rj, r_t, psi_t)[j];
            let dj = evaluate_disk(&snaps[j], cj, rj[j], r_t);
            let term = |d: &DiskEval| spec.k_tc * d.f_min + spec.alpha * k_dc * d.d_min;
            let j_plus = j_t - term(&disks[j]) + term(&dj);
            gradient[j] = (j_plus - j_t) / dr; // (8.3)–(8.4)
        }
        let norm = gradient.iter().map(|g| g * g).sum::<f64>().sqrt();
        if norm > spec.gradient_threshold && norm > 0.0 {
            updated = true;
            for (j, m) in spec.members.iter().enumerate() {
                // (8.5)–(8.7): the unit steepest-descent direction times Δr_p.
                next_radii[j] = crate::vehicle::clamp_or_nan(
                    radii[j] - dr * gradient[j] / norm,
                    m.radius_min_m,
                    m.radius_max_m,
                );
            }
        }
    }
    CoopStep {
        disks,
        j_t,
        gradient,
        updated,
        next_radii,
    }
}

/// The shared positions every member receives (Plan order, updated by the team hook).
type Positions = Arc<Mutex<Vec<Vec2>>>;

/// One member's strategy.
#[derive(Debug)]
pub struct CoopMemberStrategy {
    spec: CoopTracking,
    /// This member's index in `spec.members`.
    me: usize,
    /// Plan indices of the members (member order).
    plan_index: Vec<usize>,
    positions: Positions,
    tracker: GradientTracker,
    /// This member's copy of every radius.
    radii: Vec<f64>,
}

impl CoopMemberStrategy {
    /// Its current copy of the radii.
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }
}

/// `{:.6}` of each `x · scale`, joined by `,`.
fn list(v: &[f64], scale: f64) -> FactorValue<'static> {
    FactorValue::list(v.iter().map(|x| x * scale).collect(), 6)
}

/// `{:.3};{:.3}` of each point, joined by `,`.
fn points(v: impl Iterator<Item = Vec2>) -> FactorValue<'static> {
    let xy: Vec<f64> = v.flat_map(|p| [p[0], p[1]]).collect();
    FactorValue::List(ListLayout::SemiPairs, NumFmt::Fixed(3), xy.into())
}

impl Strategy for CoopMemberStrategy {
    fn name(&self) -> &'static str {
        "coop-tracking"
    }

    fn update(&mut self, ctx: &Context<'_>) -> Update {
        let mode = match self.spec.mode {
            CoopMode::Cooperative => "cooperative",
            CoopMode::Centred => "centred",
            CoopMode::SideBySide => "side-by-side",
        };
        let Some(est) = ctx.target else {
            let mut up = self.tracker.analyse(ctx, None).to_update();
            up.factors.insert(0, ("coop_mode", mode.into()));
            return up;
        };
        let positions: Vec<Vec2> = {
            let all = self.positions.lock().expect("positions");
            self.plan_index.iter().map(|&i| all[i]).collect()
        };
        let mut positions = positions;
        positions[self.me] = ctx.state.p;
        let r_t = predict(est.p, est.heading, est.speed, ctx.ts);
        let step = cooperative_step(
            &self.spec,
            ctx.ptem,
            ctx.t,
            &self.radii,
            &positions,
            r_t,
            est.heading,
        );
        let mine = step.disks[self.me];
        let input = TrackInput {
            centre: mine.r_min,
            radius: self.spec.small_disk_m,
            los_point: mine.r_min,
            heading: est.heading,
            speed: est.speed,
        };
        let mut a = self.tracker.analyse(ctx, Some(&input));
        if a.state != 9 && a.state != 0 {
            // §8.1.5: the position error is the LOS distance to r_min (instead of 7.27).
            let p = &self.tracker.params;
            let v_u = ctx.state.speed;
            let e = (mine.r_min[0] - ctx.state.p[0]).hypot(mine.r_min[1] - ctx.state.p[1]);
            let g = if a.state == 1 || a.state == 5 {
                2.0
            } else {
                1.0
            };
            a.e = Some(e);
            a.v_des = v_u + g * p.k_s * (est.speed - v_u) + g * p.k_e * e / ctx.ts;
            a.command = Command {
                heading: a.command.heading,
                speed: crate::vehicle::clamp_or_nan(a.v_des, a.v_minconst, a.v_maxconst),
            };
        }
        let mut up = a.to_update();
        let f_min: Vec<f64> = step.disks.iter().map(|d| d.f_min).collect();
        let d_min: Vec<f64> = step.disks.iter().map(|d| d.d_min).collect();
        let mut f: Vec<Factor> = vec![
            ("coop_mode", mode.into()),
            ("r_p_m", list(&self.radii, 1.0)),
            ("disk_centre_m", points(step.disks.iter().map(|d| d.centre))),
            ("r_min_m", points(step.disks.iter().map(|d| d.r_min))),
            ("f_min_per_km2", list(&f_min, 1e6)),
            ("d_min_m", list(&d_min, 1.0)),
            ("J_t", FactorValue::exp(step.j_t, 9)),
            (
                "grad_J",
                FactorValue::List(
                    ListLayout::Comma,
                    NumFmt::Exp(6),
                    step.gradient.to_vec().into(),
                ),
            ),
            (
                "radii_updated",
                if step.updated { "yes" } else { "no" }.into(),
            ),
        ];
        f.append(&mut up.factors);
        up.factors = f;
        self.radii = step.next_radii;
        up
    }

    fn tracked_target(&self) -> Option<&str> {
        Some(&self.spec.target)
    }

    /// The member's current cooperative radius: the loop times "within r_p of the target".
    fn proximity_m(&self) -> Option<f64> {
        Some(self.radii[self.me])
    }
}

/// The `coop-tracking` team.
#[derive(Debug)]
pub struct CoopTrackingTeam {
    name: String,
    spec: CoopTracking,
    members: Vec<usize>,
    positions: Positions,
}

impl CoopTrackingTeam {
    pub fn new(
        plan: &Plan,
        team: &plan::Team,
        spec: &CoopTracking,
    ) -> Result<CoopTrackingTeam, EngineError> {
        let invalid = |m: String| EngineError::InvalidPlan {
            message: format!("team `{}`: {m}", team.name),
        };
        if spec.members.is_empty() {
            return Err(invalid("no members".into()));
        }
        let mut members = Vec::with_capacity(spec.members.len());
        for m in &spec.members {
            let i = crate::teams::member_index(plan, &team.name, &m.vehicle)?;
            if !matches!(plan.vehicles[i].guidance, plan::Guidance::Gradient(_)) {
                return Err(EngineError::UnsupportedTeam {
                    team: team.name.clone(),
                    kind: "coop-tracking (members must fly gradient)".into(),
                });
            }
            if !(m.radius_min_m <= m.radius_init_m && m.radius_init_m <= m.radius_max_m) {
                return Err(invalid(format!(
                    "`{}`: initial radius outside [min, max]",
                    m.vehicle
                )));
            }
            members.push(i);
        }
        let positions = Arc::new(Mutex::new(
            plan.vehicles.iter().map(|v| v.start.at_m).collect(),
        ));
        Ok(CoopTrackingTeam {
            name: team.name.clone(),
            spec: spec.clone(),
            members,
            positions,
        })
    }
}

impl TeamBehaviour for CoopTrackingTeam {
    fn name(&self) -> &str {
        &self.name
    }

    fn members(&self) -> &[usize] {
        &self.members
    }

    fn member_strategy(&self, v: &plan::Vehicle) -> Option<Result<Box<dyn Strategy>, EngineError>> {
        let me = self.spec.members.iter().position(|m| m.vehicle == v.name)?;
        let plan::Guidance::Gradient(g) = &v.guidance else {
            return None;
        };
        Some(Ok(Box::new(CoopMemberStrategy {
            spec: self.spec.clone(),
            me,
            plan_index: self.members.clone(),
            positions: Arc::clone(&self.positions),
            tracker: GradientTracker::new(g.tracker.clone())
                .with_local_minimum_averaging(g.local_minimum_averaging),
            radii: self.spec.members.iter().map(|m| m.radius_init_m).collect(),
        })))
    }

    fn finished(&mut self, _t: f64, positions: &[Vec2]) -> bool {
        let mut p = self.positions.lock().expect("positions");
        p.clear();
        p.extend_from_slice(positions);
        false
    }
}
