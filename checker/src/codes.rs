//! Stable diagnostic codes of the checker, `P0xxx` (compile errors are `E0xxx`). Each code is
//! documented like a ruff rule; `docs/properties.md` is generated from these comments by the
//! test `properties_reference_is_current` (`SORTIE_BLESS=1 cargo test -p sortie-checker` rewrites it).

/// ## P0001 restricted-incursion (`check no_incursion`)
///
/// ### What it does
/// For every selected vehicle and every instant — between samples too — checks that the PTEM at
/// the vehicle is below the restricted level `fr` (A3, Eq. 3.15) and that the vehicle is outside
/// every active hard zone. Between samples the PTEM is bounded with a certified interval bound
/// refined by branch and bound; hard zones are tested exactly on each segment.
///
/// ### Why is this bad?
/// A3 is where the threat density says the vehicle is likely to be engaged; a hard zone is
/// airspace it must never enter. A flight sampled every few seconds can cross a narrow threat
/// between two samples and look clean.
///
/// ### Example
/// ```text
/// check no_incursion(all)      // hawk's path crosses `sam` at 1650 s
/// ```
///
/// ### Use instead
/// Give the guidance more heading points or a larger `hdc`, slow down near A2, or route around
/// the zone; the witness names the term that dominated and where.
pub const NO_INCURSION: &str = "P0001";

/// ## P0002 separation-lost (`check separation`)
///
/// ### What it does
/// Checks that every pair of selected vehicles stays at least `d` apart at all times, using the
/// exact closest approach on the linear segments between samples (default `d`: the map's
/// collision-avoidance radius). A uniform grid broad phase keeps 10,000 vehicles practical. The
/// margin is the true robustness, closest approach − `d`, with its time and pair, also when the
/// check passes by kilometres.
///
/// ### Why is this bad?
/// Two vehicles can be far apart at every sample and still pass through each other between
/// samples.
///
/// ### Example
/// ```text
/// check separation(all) >= 250 m   // hawk and kite cross at 412.5 s, 0 m apart
/// ```
///
/// ### Use instead
/// Enable collision avoidance (`collision radius …`) or deconflict the routes in time.
pub const SEPARATION: &str = "P0002";

/// ## P0003 not-well-clear (`check separation … well_clear`)
///
/// ### What it does
/// A DO-365-style well-clear test on each pair: not well clear when the horizontal distance is
/// below `dmod`, or when the pair converges with modified tau below `tau` and horizontal miss
/// distance below `hmd`. Evaluated in continuous time: on each segment between samples the
/// relative velocity is constant and the least margin is found exactly (the closest approach
/// for `dmod`, the root of a monotone cubic for the tau term), as is the first instant the pair
/// is not well clear.
///
/// ### Why is this bad?
/// Separation alone says nothing about two vehicles closing head-on at speed: well clear flags
/// the encounter before it becomes a loss of separation.
///
/// ### Example
/// ```text
/// check separation(all) >= 250 m well_clear dmod 1 km tau 35 s hmd 1 km
/// ```
///
/// ### Use instead
/// Make the guidance of one vehicle yield earlier, or separate the routes.
pub const WELL_CLEAR: &str = "P0003";

/// ## P0004 infeasible-window (`check reachability`, before flying)
///
/// ### What it does
/// Decides before flying whether the time windows on waypoints and rendezvous can be met at the
/// vehicle's maximum speed, as a linear program in the arrival times (clarabel), and names the
/// binding windows from a negative cycle of the difference constraints (Bellman–Ford).
///
/// ### Why is this bad?
/// No guidance can meet a window that physics rules out; flying it only wastes a run.
///
/// ### Example
/// ```text
/// waypoint (30 km, 0 km) arrive 0 s .. 100 s   // 30 km at 50 m/s needs at least 600 s
/// ```
///
/// ### Use instead
/// Widen or move the window, or raise the speed limit if the airframe allows it.
pub const INFEASIBLE_WINDOW: &str = "P0004";

/// ## P0005 goal-missed (`check reachability`, after flying)
///
/// ### What it does
/// Checks that each waypoint with a window is reached (within its proximity) inside the window,
/// and that each rendezvous member is within proximity of the rendezvous point at its time.
///
/// ### Why is this bad?
/// A feasible window that the flight still misses is a guidance or tuning defect.
///
/// ### Example
/// ```text
/// waypoint (5 km, 0 km) arrive 100 s .. 200 s   // reached at 260 s
/// ```
///
/// ### Use instead
/// Tune the speed search (TPS speed points) or the waypoint order.
pub const GOAL_MISSED: &str = "P0005";

/// ## P0006 not-normalised (`check normalisation`)
///
/// ### What it does
/// Integrates every pdf term of the map numerically over the plane (Gauss–Legendre over ±10 σ
/// for Gaussians, at the term's keyframe times; exact area for uniform terms) and checks the
/// result is 1 within the stated tolerance. For every `predict` block it also checks, at every
/// predicted instant, that the truncated, renormalised horizontal pdf on the grid cells and the
/// discretised altitude marginal each sum to 1 within the tolerance, and reports the mass the
/// bridge distribution had in the reachable set before renormalisation.
///
/// ### Why is this bad?
/// A term that does not integrate to 1 silently changes the meaning of `fr` and `fmax`.
///
/// ### Example
/// ```text
/// threat t uniform { x 5 km .. 5 km, y 0 km .. 1 km }   // zero area
/// ```
///
/// ### Use instead
/// Give every term a positive extent. For a prediction whose reachable set carries no mass at
/// some instant, raise the A* clearance above the STRS margin or refine the grid.
pub const NORMALISATION: &str = "P0006";

/// ## P0007 golden-mismatch (`check golden`)
///
/// ### What it does
/// Compares the run with its blessed golden file by interpolating the run at the golden's
/// times, and reports the largest position deviation, when, and which vehicle.
///
/// ### Why is this bad?
/// A change that moves a blessed trajectory by more than the tolerance changed behaviour,
/// whether or not a rule caught it.
///
/// ### Example
/// ```text
/// check golden "golden/tps.json" within 1 m   // hawk 2.0 m off at 1200 s
/// ```
///
/// ### Use instead
/// If the change is intended, re-bless with `sortie check --bless` and review the diff.
pub const GOLDEN_MISMATCH: &str = "P0007";

/// ## P0008 golden-missing (`check golden`)
///
/// ### What it does
/// Reports a golden file that does not exist or cannot be read, or that names entities the run
/// does not contain.
///
/// ### Why is this bad?
/// Without the blessed file there is nothing to compare with; CI must not pass silently.
///
/// ### Example
/// ```text
/// check golden "golden/new.json" within 1 m   // file not yet blessed
/// ```
///
/// ### Use instead
/// Run `sortie check --bless` once and commit the file.
pub const GOLDEN_MISSING: &str = "P0008";

/// ## P0009 not-flown (`sortie check`, no flight)
///
/// ### What it does
/// Reports that the engine could not fly the spec — a guidance strategy it cannot fly yet, or a
/// plan it rejects at run time — so there is no flight to judge. The verdict is an `error`
/// (kind `flight`) carrying the engine's reason; the checks that need no flight (the
/// reachability LP, P0004) are still reported beside it.
///
/// ### Why is this bad?
/// None of the spec's rules and flight checks were evaluated, so nothing about them is known.
/// A missing flight must never read as "no violations": CI must not pass.
///
/// ### Example
/// ```text
/// guidance rendezvous { … }   // not flown: strategy `rendezvous` is not flyable yet
/// ```
///
/// ### Use instead
/// Use a strategy the engine flies, or judge recorded flight logs with
/// `sortie check --trajectories DIR/*.csv`.
pub const NOT_FLOWN: &str = "P0009";

/// ## P0010 prediction-unreachable (`check reachability`, predictions)
///
/// ### What it does
/// For every `predict` block, checks that every grid cell carrying probability at a predicted
/// instant t, and every Monte Carlo sample, lies in the spatiotemporal reachable set Ω(t) of
/// [B] B-(4)–(8): inside both disks of the ±30 s rule (radius `vmax` times the time to μ(t − 30 s)
/// and to μ(t + 30 s)) and over terrain no higher than the expected altitude minus the margin
/// Δh, with the take-off and landing buffers exempt from the terrain rule. Cells are judged at
/// their centres, samples at their positions; the terrain is evaluated from the spec. The margin
/// is the least distance inside the set's boundary in metres (negative outside), with the instant
/// and the position.
///
/// ### Why is this bad?
/// A predicted position outside Ω(t) is one the vehicle cannot physically reach by then, or one
/// inside the terrain: the distribution claims a presence the dynamics rule out.
///
/// ### Example
/// ```text
/// predict delivery { … vmax 17 m/s  window 30 s  margin 3 m … }   // a cell at 240 s over a ridge
/// ```
///
/// ### Use instead
/// Raise the A* clearance above the STRS margin, refine the grid, or lower the diffusion.
pub const PREDICTION_UNREACHABLE: &str = "P0010";

/// ## P0100 rule-violated (`rule`)
///
/// ### What it does
/// Evaluates a temporal rule with quantitative robustness in the signal's own unit and fails
/// when the robustness is negative (or zero for a strict comparison). The semantics is exact in
/// continuous time over the flight's interpolation (positions, speed and altitude linear between
/// samples, heading held): every sub-formula's robustness is a piecewise-linear signal
/// (Donzé–Ferrère–Maler 2013), `and`/`or`/`implies`/`until`/`since` are taken on the combined
/// signal with the exact instants where operands cross, and nested windows with their shifted
/// ends `τ + a`, `τ + b`. What is exact and to what tolerance:
///
/// | atom | margin |
/// |---|---|
/// | affine in `x`, `y`, `speed`, `alt`, `heading`, `t` | exact (no tolerance) |
/// | `dist` to a point or a vehicle, alone under `always`/`eventually` | exact (closest approaches are vertices) |
/// | `dist` combined with other atoms | certified interval, refined to 1e-6 m |
/// | `ptem(u)` | certified interval, refined to 1e-4 · fr |
/// | other expressions (`region`, `exposure`, products, functions) | certified interval, refined to 1e-6 in the margin's unit |
///
/// Certified intervals come from envelopes of each atom on every piece (chords, tangents and
/// closest approaches of the convex distance; exact per-term bounds and a second-derivative
/// bound for the PTEM; interval arithmetic otherwise), split by branch and bound until the
/// atom's extremes and then the rule's value are within the tolerance, within a budget of
/// 200,000 splits per atom and 200 passes. The verdict carries the interval
/// (`margin_bounds`), the `tolerance` and the `budget` in JSON and SARIF. The margin reported is
/// the interval's lower end (conservative: a pass holds by at least that much). The first
/// violation of `always [a, b] φ` is the first instant the body goes below 0, inside the window
/// (exact for exact atoms; else refined until the possible and the certain first violation
/// agree to 1e-6 s); the witness is at the worst instant.
///
/// ### Why is this bad?
/// The spec's author said this must hold.
///
/// ### Example
/// ```text
/// rule clear: always ptem(hawk) < fr   // margin −0.004 /km^2 at 1650 s
/// ```
///
/// ### Use instead
/// Read the witness (vehicle, time, position, dominant threat) and fix the guidance or the spec.
pub const RULE_VIOLATED: &str = "P0100";

/// ## P0101 rule-unevaluable (`rule`)
///
/// ### What it does
/// Reports a rule that cannot be evaluated on this flight: it mentions an entity the flight (or
/// the recorded trajectory files) lacks, or a signal the data cannot provide (altitude in 2-D).
///
/// ### Why is this bad?
/// A rule that cannot be evaluated proves nothing; it counts as not holding.
///
/// ### Example
/// ```text
/// rule r: always dist(hawk, kite) >= 250 m   // no trajectory for `kite`
/// ```
///
/// ### Use instead
/// Pass the missing trajectory file, or fix the name.
pub const RULE_UNEVALUABLE: &str = "P0101";

/// ## P0102 rule-inconclusive (`rule`)
///
/// ### What it does
/// Reports a rule whose certified robustness interval could not be narrowed to its documented
/// tolerance within the refinement budget, or whose interval (within tolerance) contains 0, so
/// neither a pass nor a failure can be claimed. The message gives the interval.
///
/// ### Why is this bad?
/// A verification tool must not report a loose bound as if it were exact; an inconclusive rule
/// counts as not holding (exit 1).
///
/// ### Example
/// ```text
/// rule r: always ptem(hawk) < fr   // robustness in [-1e-7, 2e-6] /km^2
/// ```
///
/// ### Use instead
/// Give the rule a margin larger than its tolerance, or sample the flight more finely.
pub const RULE_INCONCLUSIVE: &str = "P0102";

/// ## P0103 rule-not-evaluable (`rule`)
///
/// ### What it does
/// Reports a rule whose window holds no flight of the vehicles it mentions (for example
/// `always [380 s, 400 s] …` when the vehicle finished at 350 s), with that reason. Nested
/// windows are judged only at the instants whose windows meet the flight; a window reaching
/// past the end covers the recorded part.
///
/// ### Why is this bad?
/// Such a rule holds only vacuously; that proves nothing and counts as not holding (exit 1).
///
/// ### Example
/// ```text
/// rule late: always [380 s, 400 s] ptem(alpha) > 1 /km^2   // alpha flew until 350 s
/// ```
///
/// ### Use instead
/// Fix the window, or write `vacuous ok` after the formula when a vacuous pass is meant:
/// `rule late: always [380 s, 400 s] ptem(alpha) > 1 /km^2 vacuous ok`.
pub const RULE_NOT_EVALUABLE: &str = "P0103";

/// ## P0104 rule-signal-not-finite (`rule`)
///
/// ### What it does
/// Reports a rule that reads a NaN or infinite value (the flight's state, or an expression
/// outside its domain such as `sqrt` of a negative number), with the first such time and why.
///
/// ### Why is this bad?
/// A comparison with NaN is neither true nor false; min and max that skip NaN would turn it
/// into a pass. A non-finite signal is a failure of its own kind, never a pass.
///
/// ### Example
/// ```text
/// rule r: always sqrt(x(alpha) / 1 m) < 10000   // x(alpha) < 0 from 0 s: NaN
/// ```
///
/// ### Use instead
/// Keep the expression inside its domain (`sqrt(abs(…))`, `max(…, 0)`), or fix the law that
/// made the state non-finite.
pub const RULE_NOT_FINITE: &str = "P0104";
