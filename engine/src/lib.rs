//! # sortie-engine — flies a Plan
//!
//! The engine executes an [`plan::Plan`] (re-exported from `sortie-plan`): the PTEM threat map
//! ([`ptem`], Eq. 3.10–3.38), hard zones ([`zones`], parry2d-f64), the closed-loop vehicle model
//! ([`vehicle`], Eq. 4.1–4.10), targets ([`target`]), per-entity reproducible noise ([`noise`]),
//! target estimation and fusion ([`estimation`], Ch. 5), guidance strategies behind the
//! [`Strategy`] trait (TPS, SCH, SIM of Ch. 4 in [`tps`]; Ch. 6 point search in
//! [`point_search`]; Ch. 7 gradient search in [`gradient`], cones in [`angle`]; Ch. 9
//! virtual-target tracking and the rendezvous team in [`virtual_target`], the team hook in
//! [`team`]; [D] INDECT stand-off tracking in [`standoff`], CMOMMT observation in [`cmommt`],
//! sense-and-avoid sizing in [`saa`]), and the deterministic multi-rate loop
//! ([`sim`]) whose entry point is [`fly`], producing a [`Flight`].
//!
//! What it deliberately is not: it never parses text and never sees spans or units (everything is
//! SI, densities per m² inside, per km² in recorded samples and exposures); it does not judge
//! rules (the checker reads the [`Flight`]); it does not fly strategies it does not implement:
//! it returns [`EngineError::UnsupportedTeam`] (or another error), never a substitute.
//!
//! Tests: unit tests next to the code; property tests, determinism, the Ch. 4 reference case
//! (`tests/ch4.rs`, scenario in `tests/CH4_SCENARIO.md`) and the Ch. 5 estimation claims
//! (`tests/estimation.rs`), the Ch. 6/7 strategies on the Ch. 7 case-1 scenario
//! (`tests/point_search.rs`, `tests/gradient.rs`, fixtures in `tests/ch7/`), Ch. 9 virtual
//! targets and the §2.6 rendezvous (`tests/virtual_target.rs`, `tests/rendezvous.rs`, fixtures in
//! `tests/ch9/`) under `engine/tests/`. Property tests run longer with
//! `PROPTEST_CASES=10000 cargo test -p sortie-engine`. Benchmarks: `cargo bench -p sortie-engine`.
//!
//! ## Resolutions of ambiguities (as ALGORITHMS.md §3 does)
//! - **Regions**: A3 is f ≥ fr, A1 is f ≤ fmax, A2 between; a map without fmax has no A1.
//! - **Hessian** (3.29–3.31): the analytically correct form (Z-2), checked against central
//!   differences; rotated terms are differentiated in their own axes and rotated back.
//! - **Disk minima** (§3.6): S_BM by 360-sample bracketing of f_θ plus bisection, S_LM by damped
//!   Newton from a 9 × 9 seed grid and the term means; S_min keeps every candidate within a
//!   relative 1e-9 of the least value. Uniform terms are constant in pieces: they add to values
//!   but not to derivatives.
//! - **3σ subset** (§8.1.3): [`LocalSubset`], error ≤ exp(−k²/2)·Σ peaks (stated on the type).
//! - **Guidance cutoff**: guidance snapshots skip a Gaussian where it is below
//!   1e-9·min(fmax, fr); the total error is ≤ n·that, far below any threshold compared with.
//! - **Vehicle**: exact exponential discretisation of both lags; limits are applied to commands
//!   (ψmax = turn rate × Ts, speed range, acceleration range); the lags themselves are not
//!   rate-saturated (the source's model).
//! - **TPS stopping rules** apply per direction of the alternating numbering (see [`tps`]);
//!   Arc1 speed points displace the position by (V_c + V)Δt/2 at t + Δt (Z-5).
//! - **SCH/SIM** command the vehicle's initial speed; SCH evaluates the map at t, SIM at 0.
//! - **TPS re-checked against §1.2.3–1.2.4 and P.2** for the Ch. 4 claims (no change made): cases
//!   are classified 5 → 1; case 1 and case 2 with (ψ_ref, V_c) in A1 command (ψ_ref, V_c) without
//!   a search, so in A1 the speed never changes (the source's "this speed is maintained");
//!   elsewhere the first Arc1 point found in A1 ends the search (§4.1.2.2). Speed changes
//!   therefore happen only in A2, where f along the heading decides: farther (faster) when the
//!   threat is behind, nearer (slower) when it is ahead (`tests/ch4.rs`, single updates).
//! - **Ch. 4 scenario** (waypoints, threat A's speed and σ, static threats; Z-5): designed from
//!   the §4.2 narrative, each number justified in `tests/CH4_SCENARIO.md`, not tuned to results.
//!   Claims 5, 6 and 9 hold; the source's second speed-up (as B regrows) does not occur because
//!   our TPS leaves B in A1 (documented there).
//! - **Exposure** ∫ f dt, f in km⁻², t in s (Z-4), trapezoid at the dynamics step; the
//!   time-averaged variant divides by the end time.
//! - **Targets**: speed floored at 0, heading frozen while stopped (Z-8, Z-13).
//! - **Noise**: ChaCha8Rng seeded with the mission seed, stream = FNV-1a of the entity name;
//!   Box–Muller with libm.
//! - **Estimation**: see [`estimation`] (centred time bases, Z-7).
//! - **Target cue** ([resolution]; the dissertation's Ch. 7/8 runs begin with the UAV already
//!   tracking, and the source is silent on acquisition): at t = 0 every vehicle that tracks a
//!   target receives one cue of the target's true start state, time-stamped 0, as if handed
//!   off by the ground segment ([`TargetEstimator::cue`], applied uniformly by the loop, not
//!   sent over links). The §5.2 estimator takes it as its first window entry (σ of the
//!   vehicle's sensor) and, while it is the only entry, dead-reckons it with the start heading
//!   and speed (the target's laws at t = 0); the §5.1 estimator takes it as its first position
//!   (its heading is the unwrap reference and the pre-batch heading); truth ignores it.
//!   Measured: without it the §2.5 UAVs (4.1 km and 2.2 km away, sensors 2 km / 1.5 km) never
//!   acquire; with it every Ch. 6/7 flight changes from the first update on (guidance at t = 0
//!   now has an estimate, the window one more point): goldens re-blessed, the spec headers
//!   carry the new figures.
//! - **Collision terms** (§8.1.4): each vehicle's own PTEM copy adds a circular Gaussian (σ from
//!   Eq. 8.9, the smaller root, 1-D form as printed unless `form 2d`, Z-12; the term itself is
//!   the 2-D pdf of Eq. 3.10, so with the 1-D σ it reaches fr at ≈ 1.14 r_ca) per other active
//!   vehicle, its mean at that vehicle's position at the update (the source's "mean value always
//!   equal to the position of the other UAV", no link delay) and moving with its velocity at the
//!   update. ψ_min, V_SHR and State 9 see the terms at t (the source). Recorded PTEM values and
//!   exposure use the map without them.
//! - **Collision look-ahead (extension, measured necessary)**: as printed the Ch. 7 tracker's
//!   Factor 1 looks at three points n·Ts·V ahead (≈ 225 m at 25 m/s) on a snapshot at t, so the
//!   terms sit at the other vehicles' *current* positions: in `ch8-collision` (four UAVs, r_ca =
//!   250 m, closing at 50 m/s) east and south came within 60 m, and in `ch9-rendezvous` (r_ca =
//!   10 m, restricted radius ≈ 12.6 m, closing ≈ 40 m/s ≫ 2 r_ca/Ts) r1 and r2 within 7 m: a
//!   crossing between the look-ahead points is invisible. The two smallest changes that restore
//!   separation, both in Factor 1 only: (E1) the three look-ahead points are evaluated at the
//!   time the UAV reaches them, t + n·Ts (§3.3 time-variant PTEM; identical on static maps), so
//!   the collision terms are at the other vehicles' extrapolated positions; (E2) per look-ahead
//!   heading the largest single collision term along the straight path over [t, t + n·Ts] (the
//!   closest point of approach of the relative motion, [`Ptem::collision_peak_along`]) counts
//!   as f at that point when larger. With both, `ch8-collision` keeps ≥ 250 m and
//!   `ch9-rendezvous` ≥ 10 m (and still meets). Remaining limitation (measured, not patched):
//!   two UAVs abreast that each want to cross the other's path deadlock in State 7 (each pinned
//!   to the V_SHR edge towards the other, both at Vmin by 7.28) — west and south in
//!   `ch8-collision` fly off together and miss their goals; the rules have no symmetry breaking.
//! - **Cooperative tracking** ([`coop`], §1.6): every choice (formation e_f,j for N members,
//!   r_t = r̂_t(k+1), 3σ subset at each member's position, forward differences with Δr_p, radii
//!   used from the next update, LOS-distance speed error, positions via the team hook) is listed
//!   in the module docs, with the measured §4.6 claims (two hold, four do not; not tuned).
//!   Acquisition at the §2.5 start is the target cue (above).
//! - **Target prediction** (Ch. 6, Ch. 7; Z-9 i): strategies steer at the *estimate* the loop
//!   provides, never the truth; r̂_t(k+1) = r̂_t(k) + Ts V̂_t u(ψ̂_t). With the §5.1 estimator this
//!   is its own dead reckoning (5.14–5.15) over one period (Te = Ts); with §5.2 it is the linear
//!   term of the quadratic's extrapolation. [`Context`] needed nothing new.
//! - **Cones** ([`angle`]): closed arcs, intersections as unions of arcs (two arcs can meet in
//!   two pieces); "the boundary nearest to ψ" is by angular distance, ties to the clockwise
//!   (right-hand) boundary. Commands on the HC edge are inset by a relative 1e-12 so the loop's
//!   clamp does not flag rounding as "clamped".
//! - **Gradient search** ([`gradient`], §1.5, P.1):
//!   - Everything is evaluated on one guidance-cutoff snapshot of the map at t (P.1's f): ψ_min,
//!     V_SHR, the local-minimum test (7.32–7.35) and Factor 1's three look-ahead points (the
//!     Ch. 7 maps are static; TPS, built for time-variant maps, uses arrival times instead).
//!     Where ∇f is exactly 0 (every term cut off) ψ_min is undefined:
//!     V_SHR = V_HC (D_u f = 0 ≤ 0 everywhere) and ψ_current stands in for ψ_min.
//!   - ψ_LOS and ψ̇_LOS (7.2–7.3) point at r̂_t(k); D_p, V_PR, y_L1,2 and e(k) use r̂_t(k+1).
//!     K_D multiplies ψ̇_LOS in rad/s (K_D in s).
//!   - Table 7.1 is applied in order F1 → F2 → F3 → F4; F3 is asked only when F2 = NO and F4 only
//!     when F3 = YES (N/A recorded otherwise). Factor 1 "some f ≥ fr and V_SHR = ∅" is HIGH.
//!   - State 3/7 V_AHR is V_HC/V_SHR; State 4/8 ψ_temp is ψ_min (or ψ_min,avg) clamped to
//!     V_AHR = V_base ∩ V_PR; y_L2 from (A.6) along ψ_temp (real by construction, Z-9 g; the
//!     discriminant is floored at 0 against rounding); ψ_tg is the tangent closer to ψ_UAV.
//!   - α by the continuous ramp (Z-9 a). K_s, K_e as given (Z-10: e in metres, K_e·e/Ts in m/s).
//!   - No estimate yet (before the first measurement): Factor 1 only; State 9 if HIGH, otherwise
//!     the heading is held (within V_SHR when LOW) at the current speed, recorded "no-estimate".
//!   - HDC thresholds V_thres1 < V_thres2 (Z-10), as the Plan carries them.
//! - **Point search** ([`point_search`], §1.4, Fig. 6.8):
//!   - Arc 1 at V·Δt evaluated at t + Δt, arc 2 at 2V·Δt at t + 2Δt (Z-8 c); N_s headings over
//!     the closed HC cone including both edges (N_s ≥ 2), right edge first.
//!   - "In the proximity circle" is "some admissible arc-1 points inside it" (Z-8 d). Case 1
//!     compares the arc-1 points of the extreme headings (ψ_R when f_L ≥ f_R, Eq. 6.6).
//!   - The Searchable Heading Range's points are the arc points whose heading lies in HC ∩ HD;
//!     when the overlap falls between search points its boundary headings stand in.
//!   - Case 5: ψ_cl is the arc-1 point of the HC cone nearest r̂_t(k+1); the look-ahead is 5
//!     points at j·V·Δt, j = 2..6, each at t + jΔt; V_req = y_L1/Δt along ψ_cl (the chord
//!     midpoint over Δt if the UAV is already inside, the along-track distance if the ray
//!     misses). Look-ahead blocked: the HC edge on ψ_cl's side (ψ_LOS's if ψ_cl = ψ_UAV) at the
//!     current speed (Z-8 e).
//!   - Case 7 follows the text (nearest HC edge to the target heading), Eq. 6.18 for the 180°
//!     tie (Z-8 h). Every speed is clipped into [Vmin, Vmax] and the update's acceleration range.
//!   - No estimate yet: case 1 if high risk, else the remaining heading nearest the current one.
//! - **Virtual-target tracking** ([`virtual_target`], §1.7, [Z] §9.1):
//!   - The VT leaves the UAV's *initial* position at t = 0 at `cruise_mps` on the straight line,
//!     ψ_VT = atan2(y_g − y_0, x_g − x_0), and stops at the goal ([resolution] of §1.7).
//!   - The Ch. 7 tracker ([`GradientTracker`], Eq. 7.1–7.31) pursues the VT's true state (no
//!     estimator; the vehicle's `estimator` is ignored): LOS (7.2–7.3) at r_VT(k), D_p (7.5) at
//!     the exact r_VT(k+1) (so it stops at the goal too), V̂_t = the VT speed, 0 once stopped
//!     (HDC opens to 180°, §7.1.5). r_p is the block's `proximity`.
//!   - Recorded: the VT position in the target-estimate columns (via
//!     [`Strategy::virtual_target`]); decisions carry vt_x_m, vt_y_m, vt_heading_deg,
//!     vt_speed_mps, vt_arrived before the tracker's factors; `time_in_proximity_s` is the time
//!     inside r_p of the VT.
//!   - `finished()`: after the VT has reached the goal, the first dynamics step with the UAV
//!     within r_p of the goal; the vehicle then stops being flown.
//! - **Rendezvous** ([`virtual_target::RendezvousTeam`], §1.7, [Z] §9.2, Z-15):
//!   - The loop's one team hook is [`TeamBehaviour`] ([`team::build`]): a team builds its
//!     members' strategies with its context and is asked after every dynamics step whether its
//!     task is done. Members must fly `virtual-target` (otherwise `UnsupportedTeam`); a vehicle
//!     in two flyable teams is an invalid plan. Other team kinds stay refused.
//!   - Each member's VT is re-planned at t = k·T_u < T_rv (first at t = 0) from the UAV's current
//!     position: ψ_VT = atan2(y_g − y, x_g − x), V_VT = |r_g − r|/(T_rv − t), clipped at Vmax.
//!     The member's own cruise speed is unused; its r_p and gains are used. No re-plan at or
//!     after T_rv.
//!   - Below Vmin (Z-15: (8.5, 13) km needs 12.5 m/s < 20 m/s; (−9, −5) km needs 19.65 m/s):
//!     [`BelowVmin::Detour`] (default) — the VT flies at Vmin over two straight legs of total
//!     length Vmin·(T_rv − t), corner on the perpendicular bisector of r–r_g (isosceles), on the
//!     side where f (this member's map at t) is lower, left on a tie; so it still reaches the
//!     point at T_rv at a speed the UAV can fly. [`BelowVmin::Loiter`] (the straight line at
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
//!     ≈ 15 m): r1 and r2 came within 7 m; the Factor-1 collision look-ahead (above) keeps ≥ 10 m.
//!   - The tracker's State-4 equilibrium behind a VT it can match is the rear rim of D_p
//!     (K_e e/Ts ≈ 0.01 m/s), so members arrive ≈ r_p from the point: r_p must be well below
//!     the rendezvous proximity.
//! - **Stand-off tracking** ([`standoff`], [D] §3.2, ALGORITHMS.md §1.9.4, D-19–D-29):
//!   - The LVF (D-20) about the vehicle's *estimate* of the target (its estimator; no estimate
//!     yet: hold heading at v0, "no-estimate"; exactly over the target: hold heading).
//!     v0 = the vehicle's initial speed clipped into [Vmin, Vmax].
//!   - Target motion (D-22/D-23): course χ = atan2 of α·LVF + v_t with the largest root α ≥ 0
//!     (both roots can be positive when ‖v_t‖ > v0; the larger makes more relative progress);
//!     commanded speed v0, which by D-23 *is* the ground speed ‖α·LVF + v_t‖ (no wind in the
//!     Plan, W = 0). No root: D-7, full speed (Vmax) along the estimated target heading, state
//!     "saturated", factor standoff = cannot-keep-up.
//!   - Explanations: r_m, r_minus_R_m, alpha, beta (and theta_deg, theta_D_deg, v_phase_mps in
//!     a group).
//!   - The elliptical orbit (D-24–D-27, D-3: R = 1 inside, renormalised to v0, U = V for
//!     symmetric P_p) is [`standoff::lvf_elliptical`]/[`standoff::orbit_matrix`], tested but not
//!     flown: the Plan carries no n_σ or r_off.
//!   - Stand-off group ([`StandoffGroupTeam`], D-28/D-29): members must fly `standoff`; the team's
//!     target, radius and direction replace theirs. θ ∈ (0, 2π] is the angle about the member's
//!     own target estimate to the nearest member ahead in the orbit direction (positions from
//!     the team's sensing at the same tick), θ_D = 2π/n, k = `phase_gain` in s⁻¹;
//!     v = kR(θ − θ_D) + v0 is clipped into [Vmin, Vmax] and used as v0 of D-23 (the source's
//!     "still corrected for target motion"). The summary reports phase_error_mean_deg and
//!     phase_error_max_deg over the second half of the flight. With the spec's k = 0.5 s⁻¹
//!     (kR = 500 m/s per rad) the law is bang-bang between the speed limits until |θ − θ_D| <
//!     a few degrees; it still settles (measured in `tests/standoff.rs` and the spec header).
//! - **Team sensing**: the loop calls [`TeamBehaviour::sense`] before guidance at every
//!   dynamics tick with every vehicle's and target's true state; what a team may use is its own
//!   rule (documented on it). Team figures of merit go into [`Flight::teams`] ([`TeamSummary`]).
//! - **CMOMMT** ([`cmommt`], [D] §4.2, D-30–D-33): the team's sensing, picture, force profiles,
//!   w_lk, help and marking rules, exploration, threat filter and the exact bottleneck
//!   assignment are listed in the module docs; the metric A (D-31) is the team summary's `A`.
//!   A `cmommt` vehicle not listed by an observation team is an invalid plan; an assignment team
//!   with m < n robots is refused with an invalid-plan error naming the team (D-6).
//! - **Sense and avoid** ([`saa`], §1.9.1, D-1–D-8): pure functions in ft/s, g = 32.174 ft/s²,
//!   1 kt = 1.68781 ft/s; t iterates whole seconds (D-7); not part of any flight.

//! - **Brownian-bridge prediction** ([`predict`], [B], ALGORITHMS.md §1.10, §3.3):
//!   - Grid: node = cell centre, `x_i = x_min + (i + ½)Δx` (B-8); the terrain B-(1) without a
//!     ½ in the exponent (B-1, as [`plan::Terrain::elevation`]) sampled once per column; the
//!     voxel bitmap is one floor layer per column (terrain is a height field).
//!   - Buffers (B-6): columns within `buffer` cells (Euclidean, index space) of the start and
//!     goal columns are navigable at every height in the A* and exempt from the STRS terrain
//!     rule; the A* start/goal voxels are the cells containing `from`/`to`, and the path's first
//!     and last points are replaced by the exact `from`/`to`.
//!   - A* (B-2): weights as given (B-2a), metres throughout (B-2c), edge cost = Euclidean jump
//!     length, no corner cutting; jumps stop at obstacles, the goal, the goal's row/column/plane
//!     and wherever the 3 × 3 × 3 obstacle pattern changes (B-2d, a superset of JPS forced
//!     neighbours); no pruning of directions; closed nodes are not reopened. Near-optimal only
//!     (B-2b); `tests/predict.rs` compares it with the plain A*.
//!   - Smoothing runs on the jump path expanded into unit voxel steps (on the few jump points,
//!     100 iterations would pull kilometre-long chords through terrain); the altitude re-check
//!     raises smoothed points to `Z(x, y) + H_clearance` (exact terrain) outside the buffers.
//!   - Timing (B-9): horizontal three-phase law on the cumulative horizontal distance,
//!     deceleration mirrored, triangular profile when `S_total < 2 d_acc`; [B] gives no vertical
//!     formulas or vertical cruise speed, so `vertical accel` is carried but unused and altitude
//!     follows the path points; knots less than 1 µs apart (vertical steps) are merged.
//!   - μ(t): clamped cubic splines with zero end slopes (start and end at rest), held outside
//!     [t_s, t_g]. The bridge's t_g is the timing's arrival `t_s + t_total`, not the spec's
//!     `to … at` time, which is reported beside it (`scheduled_arrival_s`).
//!   - Variance B-(12) times the `diffusion` coefficient (B-3); instants are the interior
//!     multiples of `output step` (σ = 0 at both ends: the positions are known).
//!   - Ω(t) (B-5, B-6): ±W disks clamped at the mission ends; the terrain rule is evaluated at
//!     the column centre; a cell belongs to Ω(t) when its centre does. Cell masses are exact Φ
//!     differences over the ±(⌈6σ/Δ⌉ + 1)-cell window, then masked and renormalised (B-(15)); an
//!     empty Ω(t) gives an empty pdf, reported by the normalisation check (B-6).
//!   - Altitude: B-(18) with max(0, ·) as written, 64 bins, exact Φ differences, renormalised.
//!   - Monte Carlo: one ChaCha8 stream per prediction ("predict:" + name), instant k at word
//!     position k·2⁴⁰; cells drawn by the pdf, positions by the conditional Gaussian inside the
//!     cell, redrawn into both disks; altitude by the conditional quantile. RMSE over the window
//!     cells (B-10), 1600 draws per instant for the curve, `samples` kept in the output.
pub use sortie_plan as plan;

pub mod error;
pub mod estimation;
pub mod guidance;
pub mod predict;
pub mod sim;
pub mod teams;
pub mod trajectory;
pub mod vehicle;
pub mod world;

pub use error::EngineError;
pub use estimation::{
    HeadingSpeedEstimator, Measurement, PositionEstimator, TargetEstimate, TargetEstimator,
};
pub use guidance::angle::{AngleInterval, AngleSet};
pub use guidance::cmommt::{Assignment, CmommtStrategy, ObservationTeam, bottleneck_assignment};
pub use guidance::gradient::{GradientSearch, GradientTracker, TrackInput};
pub use guidance::point_search::PointSearchStrategy;
pub use guidance::standoff::{
    StandoffGroupTeam, StandoffStrategy, alpha_root, lvf, lvf_elliptical, orbit_matrix, phase_speed,
};
pub use guidance::virtual_target::{
    BelowVmin, RendezvousPlan, RendezvousTeam, VirtualTargetPath, VirtualTargetStrategy,
    detour_corner, required_speed,
};
pub use guidance::{Context, Strategy, Update};
pub use predict::{PredictionOutput, predict};
pub use sim::{FlyOptions, fly, fly_with};
pub use teams::TeamBehaviour;
pub use trajectory::TeamSummary;
pub use trajectory::{Decision, EntityKind, Flight, Region, Sample, Trajectory, VehicleSummary};
pub use vehicle::{Command, State};
pub use world::ptem::{DiskMinimum, LocalSubset, MinimumKind, Ptem, Snapshot};
