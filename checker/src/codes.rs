//! Stable diagnostic codes of the checker, `P0xxx` (compile errors are `E0xxx`). Each code is
//! documented like a ruff rule; `docs/properties.md` is generated from these comments by the
//! test `properties_reference_is_current` (`SORTIE_BLESS=1 cargo test -p sortie-checker` rewrites it).

/// ## P0001 restricted-incursion (`check no-incursion`)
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
/// ```mission wrap=mission expect=P0001
/// uav crosser {
///   start (6 km, 6.5 km) heading 0 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance tps { waypoints [(12 km, 6 km) within 500 m] }
/// }
/// check no-incursion([crosser])      // crosser starts 0.5 km from the centre of `sam`, inside its A3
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
/// ```mission wrap=mission expect=P0002
/// uav east {
///   start (-5 km, 20 km) heading 0 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance sch { waypoints [(5 km, 20 km)] }
/// }
/// uav west {
///   start (5 km, 20 km) heading 180 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance sch { waypoints [(-5 km, 20 km)] }
/// }
/// check separation([east, west]) >= 250 m   // head-on in one lane: 0 m apart at 125 s
/// ```
///
/// ### Use instead
/// Enable collision avoidance (`collision radius …`) or deconflict the routes in time.
pub const SEPARATION: &str = "P0002";

/// ## P0003 not-well-clear (`check separation … well-clear`)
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
/// ```mission wrap=mission expect=P0003
/// uav east {
///   start (-5 km, 20 km) heading 0 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance sch { waypoints [(5 km, 20 km)] }
/// }
/// uav west {
///   start (5 km, 20.4 km) heading 180 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance sch { waypoints [(-5 km, 20.4 km)] }
/// }
/// check separation([east, west]) >= 250 m well-clear dmod 1 km tau 35 s hmd 1 km   // 400 m apart: separated, not well clear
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
/// binding windows from a negative cycle of the difference constraints (Bellman–Ford). A leg is
/// the least distance between the goals' proximity discs; for a vehicle that keeps out of the
/// hard zones (every strategy but SCH/SIM) it is a lower bound on the detour around the zones
/// active for the whole flight (the shortest path around polygons inscribed in their margins),
/// and the zones that lengthen a conflicting leg are named. Both are necessary conditions, so
/// "infeasible" is a proof.
///
/// ### Why is this bad?
/// No guidance can meet a window that physics rules out; flying it only wastes a run.
///
/// ### Example
/// ```mission wrap=mission expect=P0004
/// uav courier {
///   start (-5 km, 5 km) heading 0 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance tps { waypoints [(30 km, 5 km) within 500 m between 0 s .. 100 s] }
/// }
/// check reachability   // 34.5 km at 50 m/s needs 690 s
/// ```
///
/// ### Use instead
/// Widen or move the window, move the zone's `margin` or give it an `active` window, or raise
/// the speed limit if the airframe allows it.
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
/// ```mission wrap=mission expect=P0005
/// uav courier {
///   start (-5 km, 5 km) heading 0 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance sch { waypoints [(-7 km, 5 km) within 100 m between 0 s .. 45 s] }
/// }
/// check reachability   // 1.9 km at 50 m/s is 38 s, but the turn back takes longer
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
/// The compiler already refuses a term without extent, before any check runs:
/// ```mission wrap=map expect=E0303
/// threat t uniform { x 5 km .. 5 km, y 0 km .. 1 km }   // zero area
/// ```
/// so on a compiled map this verdict fails only on a numeric defect; for a `predict` block, when
/// the reachable set holds no probability mass at some instant.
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
/// ```mission wrap=mission expect=P0008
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
/// Every strategy and team kind of the language flies, so this is a run-time refusal: an
/// entity whose state stops being finite in flight (a motion law the compiler could not bound),
/// reported with the entity and the time, and this verdict in place of the flight's.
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

/// ## P0020 golden-write-failed (`check golden`, `--bless`)
///
/// ### What it does
/// Reports that blessing could not write the golden file: the directory is not writable, the
/// disk is full, or the path is refused (see P0021). The temporary file is removed; the old
/// golden, if any, is left as it was. `sortie check` exits 3 (I/O), not 1.
///
/// ### Why is this bad?
/// The run was meant to record a new reference and did not; CI must not read that as a failed
/// rule, nor as a pass.
///
/// ### Example
/// ```text
/// check golden "golden/demo.json" within 1 m   // golden/ is read-only
/// ```
///
/// ### Use instead
/// Make the directory writable, or point the check at a writable path inside the project.
pub const GOLDEN_WRITE_FAILED: &str = "P0020";

/// ## P0021 golden-path-refused (`check golden`)
///
/// ### What it does
/// Refuses a golden path that resolves outside the spec's project (an absolute path, or `..`
/// past the project root: the nearest directory above the spec holding `.git`, `Cargo.toml` or
/// `sortie.toml`, else the spec directory's parent), that names a `.mission` file or the spec
/// itself, that is a symbolic link, or that another spec of the same run also names. `sortie
/// check --allow-outside` lifts the containment rule (never the others).
///
/// ### Why is this bad?
/// `--bless` writes to that path: a spec from elsewhere (or a typo) must not make it overwrite
/// the spec, another spec, or a file outside the project.
///
/// ### Example
/// ```mission wrap=mission expect=P0021
/// check golden "../../../etc/passwd" within 1 m
/// ```
///
/// ### Use instead
/// ```text
/// check golden "../golden/demo.json" within 1 m
/// ```
pub const GOLDEN_PATH_REFUSED: &str = "P0021";
/// ## P0011 area-exit (`check inside-area`, run by `sortie check` by default)
///
/// ### What it does
/// For every selected vehicle, checks that it stays inside the rectangular mission area, at
/// least `margin` from its edge, at every instant. Between samples the path is linear and the
/// distance to the edge is concave along it, so the samples give the exact least margin and the
/// first exit is solved exactly on its segment. The margin is the least distance inside the
/// edge minus the required margin (negative: the depth of the exit), with its instant.
///
/// ### Why is this bad?
/// The mission area is the airspace the operation was cleared for: every strategy treats it as
/// a geofence, and a vehicle outside it is flying where nothing in the spec says it may.
///
/// ### Example
/// ```mission wrap=mission expect=P0011
/// uav stray {
///   start (39.95 km, 0 km) heading 90 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance tps { waypoints [(30 km, 10 km) within 500 m] }
/// }
/// check inside-area(all) margin 100 m   // stray starts 50 m from the edge
/// ```
///
/// ### Use instead
/// Enlarge the area, move the waypoints or threats that push the vehicle out, or lower the
/// margin. `sortie check` runs this check with margin 0 m when the spec does not write it.
pub const AREA_EXIT: &str = "P0011";

/// ## P0012 intruder-not-well-clear (`check well-clear`)
///
/// ### What it does
/// For every selected vehicle and every `intruder`, checks the DO-365-style well-clear
/// thresholds (`dmod`, `tau`, `hmd`; default 500 ft, 0 s, 500 ft: the NMAC bubble of the
/// sense-and-avoid sizing) over the whole flight, in continuous time between samples, as
/// P0003 does between vehicles. Reported when the loss of well-clear was detectable in time:
/// the vehicle's sensor had the intruder within its range and ±110° of the heading at some
/// sample at least the manoeuvre time of Eq. D-7 (the turn that opens the miss distance to
/// `dmod` at the vehicle's speed and turn rate) plus one guidance step before the loss.
///
/// ### Why is this bad?
/// The vehicle saw the traffic early enough to turn away and still came too close: the
/// avoidance failed.
///
/// ### Example
/// ```text
/// check well-clear(all)   // hawk and cessna are not well clear from t = 312 s
/// ```
///
/// ### Use instead
/// Fly faster-turning vehicles, widen the sensor range, or change the route.
pub const INTRUDER_NOT_WELL_CLEAR: &str = "P0012";

/// ## P0013 undetectable-encounter (`check well-clear`)
///
/// ### What it does
/// A loss of well-clear with an intruder that the vehicle could not have sensed in time: at no
/// sample up to the manoeuvre time (Eq. D-7, plus one guidance step) before the loss was the
/// intruder both within the sensor's range and within ±110° of the vehicle's heading (it came
/// from behind the field of regard, or closed faster than the range allows, or the vehicle
/// carries no sensor). The verdict fails like P0012 and says which of these it was.
///
/// ### Why is this bad?
/// Well-clear was lost; no avoidance logic could have prevented it with this sensor. The
/// sensor or the operating area is wrong for this traffic, not the guidance.
///
/// ### Example
/// ```mission wrap=mission expect=P0013
/// uav east {
///   start (-5 km, 20 km) heading 0 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance tps { waypoints [(5 km, 20 km) within 500 m] }
/// }
/// intruder jet {
///   start (5 km, 20 km) heading 180 deg
///   speed(t) = 60 m/s
///   heading(t) = 180 deg
/// }
/// check well-clear([east])   // east carries no sensor: the encounter is undetectable
/// ```
///
/// ### Use instead
/// A sensor with a wider field of regard or a longer range, or keep the traffic out by
/// procedure (a separate altitude block or a time window).
pub const UNDETECTABLE_ENCOUNTER: &str = "P0013";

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
/// agree to 1e-6 s, the certain one reported when the budget ends first); the witness is at the
/// worst instant. When the budget ends before an interval reaches its tolerance, the interval
/// as reached is reported: a rule decided by a `ptem` atom is then inconclusive (P0102), any
/// other is decided if its interval excludes 0 and its message says the interval is wider than
/// the tolerance.
///
/// How this is tested. `checker/tests/dense.rs` compares with a reference written separately
/// and by another method: the robust semantics evaluated by exhaustion on a 2⁻¹⁰ s grid plus
/// the closed-form crossing times of the linear atoms, windows as the extremum over every grid
/// time inside them, `until` from its definition; its error is at most ε = L · 2⁻¹⁰ s · d (L
/// the atoms' rate bound on the case, d the nesting depth of temporal operators; ε ≤ 0.56 in
/// the margin's unit on the generated cases). On random formula trees (every operator, depth
/// ≤ 4, `x`/`y`/`speed`/`dist`/`ptem` atoms, random windows) over random piecewise-linear
/// tracks of two vehicles it asserts: the certified interval holds the reference within ε;
/// the verdict is the reference's wherever |ρ| > ε + width; the first violation of a failing
/// `always [a, b]` is inside the window, the body violated there and not before (within ε).
/// Long run (`PROPTEST_CASES=10000 PROPTEST_RNG_SEED=20261213 cargo test -p sortie-checker
/// --test dense checker_agrees -- --nocapture`, 747 s): 10,000 cases, 0 disagreements; 6,117
/// decided with the reference's verdict, 70 within ε of 0, 3,807 not evaluable on both sides,
/// 6 inconclusive (PTEM intervals the budget left wider than the tolerance: the refinement
/// follows one end of a max–min window such as `x < c until (ptem > f until [1 s, 2 s] …)`);
/// largest distance from the reference to the checker's interval 3.0e-2 (0.15 ε). CI runs 300
/// cases. So the tests show margins right to within ε and verdicts right outside ε; the
/// tolerances of the table are below what this reference resolves, and are tested for `ptem`
/// on straight segments against the analytic maximum of narrow Gaussians
/// (`checker/tests/gauss.rs`: within 1e-4 · fr). At the sample instants `checker/tests/rtamt.rs`
/// compares with RTAMT 0.4.10's discrete-time monitor on 400 generated rules: Sortie's
/// sample-instant semantics (`stl`) equals RTAMT's to 1e-9 (RTAMT's discrete `until`/`since`
/// are strict, φ on [t, t'); Sortie's `φ until ψ` is RTAMT's `φ until (ψ and φ)`), and the
/// dense margin is ≤ the discrete one for `always`/`historically`/`and` over Boolean
/// combinations of atoms, ≥ for `eventually`/`once`/`or`, equal when every such combination is
/// a conjunction (resp. disjunction) of atoms.
///
/// ### Why is this bad?
/// The spec's author said this must hold.
///
/// ### Example
/// ```mission wrap=mission expect=P0100
/// uav crosser {
///   start (6 km, 6.5 km) heading 0 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance tps { waypoints [(12 km, 6 km) within 500 m] }
/// }
/// rule clear: always ptem(crosser) < fr   // negative margin: crosser starts inside the A3 of `sam`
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
/// ```mission wrap=mission expect=P0103
/// uav alpha {
///   start (0 km, 10 km) heading 0 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance tps { waypoints [(5 km, 10 km) within 500 m] }
/// }
/// rule late: always [50 min, 60 min] ptem(alpha) > 1 /km^2   // alpha lands long before 50 min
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
/// ```mission wrap=mission expect=P0104
/// uav alpha {
///   start (-10 km, 10 km) heading 0 deg speed 40 m/s
///   speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
///   guidance tps { waypoints [(5 km, 10 km) within 500 m] }
/// }
/// rule r: always sqrt(x(alpha) / 1 m) < 10000   // x(alpha) < 0 from 0 s: NaN
/// ```
///
/// ### Use instead
/// Keep the expression inside its domain (`sqrt(abs(…))`, `max(…, 0)`), or fix the law that
/// made the state non-finite.
pub const RULE_NOT_FINITE: &str = "P0104";

/// ## P0120 expectation (`expect violation NAME`, `expect pass [NAME]`)
///
/// ### What it does
/// Compares the outcome with the spec's expectations. `expect violation NAME` holds when the
/// verdict of that name (a rule's name, or a property as reports print it, e.g.
/// `no_incursion(hawk)`; `-` and `_` are the same) fails, and with `at T [within TOL]` when its
/// first violation lies within TOL (default 5 s) of T; the violation it expects is then marked
/// `expected` (XFAIL in the text table) and does not fail the file. `expect pass NAME` holds
/// when that verdict holds (contradicting an `expect violation` of it fails); `expect pass` when
/// every verdict not expected to fail holds (the
/// violation lines are judged first, whatever the order). A name that matches no verdict is a
/// failed expectation naming the verdicts there are; `expect violation` without a name fails
/// too (it would excuse every failure, a new one included).
///
/// ### Why is this bad?
/// A spec that demonstrates a violation (a source's failure case, a mutation for the checker)
/// must fail in exactly the way it says, and a spec that says it holds must hold: a comment
/// cannot make CI red when the outcome changes, an `expect` line does.
///
/// ### Example
/// ```mission wrap=mission expect=P0120 says=but+it+is+pass
/// rule clear: always ptem(hawk) < fr
/// expect violation clear at 150.5 s within 0.3 s   // but `clear` held
/// ```
///
/// ### Use instead
/// Update the expectation to the measured outcome only after finding why it changed.
pub const EXPECTATION: &str = "P0120";

/// Every code of this file with the doc comment above its constant, in file order: the single
/// reading behind `sortie explain P0004` and the generated `docs/properties.md`.
pub fn documented() -> Vec<(&'static str, String)> {
    let src = include_str!("codes.rs");
    let mut out = Vec::new();
    let mut block: Vec<&str> = Vec::new();
    for line in src.lines() {
        if let Some(doc) = line.strip_prefix("///") {
            block.push(doc.strip_prefix(' ').unwrap_or(doc));
        } else {
            if line.starts_with("pub const") {
                let code = line.split('"').nth(1).unwrap_or("");
                let mut doc = block.join("\n");
                doc.push('\n');
                out.push((code, doc));
            }
            block.clear();
        }
    }
    out
}

/// The documentation of a property code (`P0004`), as `docs/properties.md` shows it
/// (`sortie explain P0004`). `None` for an unknown code.
pub fn explain(code: &str) -> Option<String> {
    documented()
        .into_iter()
        .find(|(c, _)| c.eq_ignore_ascii_case(code))
        .map(|(_, doc)| doc)
}

/// The documentation page of a code, relative to the docs directory, with its anchor:
/// `diagnostics.md#e0601` for compile codes, `properties.md#p0004` for property codes.
pub fn doc_page(code: &str) -> String {
    let page = if code.starts_with('P') {
        "properties.md"
    } else {
        "diagnostics.md"
    };
    format!("{page}#{}", code.to_lowercase())
}

/// Where the docs live by default (the SARIF `helpUri` base): the repository's `docs/` path.
pub static DEFAULT_DOCS_URL: &str = concat!(env!("CARGO_PKG_REPOSITORY"), "/blob/main/docs/");
