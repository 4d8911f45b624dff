//! [Z] Ch. 7 gradient search (NEW) vs point search (OLD) on the shipped specs
//! (`specs/ch7-case1..3.mission`, read through `ch7::spec_plan`, one source of truth): Table
//! 7.3's TELR / LR / TIPR, one measurement per claim of the chapter (reference claims 23–32), the
//! §7.1.6 ablation (`minimum-averaging off`) for claim 31, the spec headers' numbers re-measured,
//! and the `ch7` section of `docs/fidelity.md`.
//!
//! TELR = UAV exposure / target exposure over the same flight (`VehicleSummary`, as
//! `sortie run --format json` reports them); LR = UAV length / target length; TIPR = time with
//! the true target within r_p / run time (the loop's proximity accumulator), as the spec headers
//! define them.

mod ch7;
#[path = "common/fidelity.rs"]
mod fidelity;
#[path = "common/workers.rs"]
mod workers;

use ch7::{CASES, spec_plan, spec_text};
use sortie_engine::plan::{Guidance, Plan};
use sortie_engine::trajectory::Trajectory;
use sortie_engine::vehicle::wrap_pi;
use sortie_engine::{Flight, Ptem, fly};
use std::sync::OnceLock;

fn plan(name: &str, averaging: bool) -> Plan {
    let mut p = spec_plan(name);
    p.rules.clear();
    p.checks.clear();
    p.expectations.clear();
    for v in &mut p.vehicles {
        if let Guidance::Gradient(g) = &mut v.guidance {
            g.local_minimum_averaging = averaging;
        }
    }
    p
}

struct Flights {
    /// The three cases as specified, and case 2 and 3 with the averaging off (ablation).
    cases: Vec<Flight>,
    ablated: Vec<Flight>,
}

/// The ablation is flown on every case.
fn flights() -> &'static Flights {
    static F: OnceLock<Flights> = OnceLock::new();
    F.get_or_init(|| {
        let jobs: Vec<(usize, bool)> = (0..3).flat_map(|i| [(i, true), (i, false)]).collect();
        let mut out: Vec<(usize, bool, Flight)> = std::thread::scope(|sc| {
            let hs: Vec<_> = jobs
                .iter()
                .map(|&(i, avg)| {
                    sc.spawn(move || (i, avg, fly(&plan(CASES[i], avg)).expect("flyable")))
                })
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        out.sort_by_key(|(i, avg, _)| (!*avg, *i));
        let mut cases = vec![];
        let mut ablated = vec![];
        for (_, avg, f) in out {
            if avg { cases.push(f) } else { ablated.push(f) }
        }
        Flights { cases, ablated }
    })
}

thread_local! {
    /// The noise seed [`flight`] serves inside [`at_seed`] (`None`: the specs' own flights).
    static SEED: std::cell::Cell<Option<u64>> = const { std::cell::Cell::new(None) };
}

/// Case `case` as specified, or inside [`at_seed`] the same spec at that noise seed.
fn flight(case: usize) -> &'static Flight {
    match SEED.get() {
        None => &flights().cases[case - 1],
        Some(s) => &seed_flights()[(s - NOISE_SEEDS.start()) as usize][case - 1],
    }
}

/// `f` evaluated with [`flight`] serving noise seed `seed`'s flights, so the rows' own rules
/// (every helper reads the flights through [`flight`]) judge that realization unchanged.
fn at_seed<T>(seed: u64, f: impl FnOnce() -> T) -> T {
    SEED.set(Some(seed));
    let r = f();
    SEED.set(None);
    r
}

#[derive(Debug, Clone, Copy)]
struct M {
    telr: f64,
    lr: f64,
    tipr: f64,
}

fn metrics(f: &Flight, who: &str) -> M {
    let m = ch7::metrics(f, who);
    M {
        telr: m.telr,
        lr: m.lr,
        tipr: m.tipr_distance,
    }
}

fn m(case: usize, who: &str) -> M {
    metrics(flight(case), who)
}

fn traj<'a>(f: &'a Flight, who: &str) -> &'a Trajectory {
    f.trajectory(who).unwrap()
}

/// A decision however many references deep (the tests filter and collect them).
trait AsDecision<'a> {
    fn decision(&self) -> sortie_engine::DecisionRef<'a>;
}
impl<'a> AsDecision<'a> for sortie_engine::DecisionRef<'a> {
    fn decision(&self) -> sortie_engine::DecisionRef<'a> {
        *self
    }
}
impl<'a, T: AsDecision<'a> + ?Sized> AsDecision<'a> for &T {
    fn decision(&self) -> sortie_engine::DecisionRef<'a> {
        (**self).decision()
    }
}

fn factor<'a>(d: impl AsDecision<'a>, k: &str) -> Option<std::borrow::Cow<'a, str>> {
    d.decision().factors.get(k)
}

/// Distance UAV–target per sample over [t0, t1].
fn distances(f: &Flight, who: &str, t0: f64, t1: f64) -> Vec<f64> {
    let u = traj(f, who);
    let t = traj(f, "convoy");
    u.samples
        .iter()
        .zip(&t.samples)
        .filter(|(a, _)| a.t_s >= t0 && a.t_s <= t1)
        .map(|(a, b)| (a.x_m - b.x_m).hypot(a.y_m - b.y_m))
        .collect()
}

fn share(v: &[f64], pred: impl Fn(f64) -> bool) -> f64 {
    v.iter().filter(|&&d| pred(d)).count() as f64 / v.len().max(1) as f64
}

/// Sign changes of the commanded turn (ψ_cmd(k) − ψ_cmd(k−1)) between consecutive updates over
/// [t0, t1], ignoring turns under 0.5°: the "low-amplitude, high-frequency oscillation" of
/// Fig. 7.12 counted.
fn reversals(f: &Flight, who: &str, windows: &[(f64, f64)]) -> usize {
    let d = &traj(f, who).decisions;
    let mut n = 0;
    for &(t0, t1) in windows {
        let w: Vec<sortie_engine::DecisionRef<'_>> =
            d.iter().filter(|x| x.t_s >= t0 && x.t_s <= t1).collect();
        let turns: Vec<f64> = w
            .windows(2)
            .map(|p| wrap_pi(p[1].heading_cmd_rad - p[0].heading_cmd_rad))
            .filter(|a| a.abs() > 0.5f64.to_radians())
            .collect();
        n += turns.windows(2).filter(|p| p[0] * p[1] < 0.0).count();
    }
    n
}

const OSC_WINDOWS: [(f64, f64); 2] = [(750.0, 1300.0), (1500.0, 1800.0)];

/// The record of the search that designed g9 (`tests/regressions/ch7_map_search.py`, test-only:
/// it flies `sortie run` on the three specs with the map replaced, and with the §7.1.6
/// averaging off, and scores every claim of the chapter with this file's rules).
const MAP_SEARCH: &str = "the map search of 2026-12-25 (tests/regressions/ch7_map_search.py, five hill-climbs with `sortie run`): 305 designs of the designed Gaussians (r4, claim 29's, kept), four climbs from the specs' map as it was and one from the g9 design, each flown six times (cases 1–3, the §7.1.6 averaging on and off) and scored on claims 23–32 at once with this file's rules; 131 kept the claims reproduced before (23, 27–30, 32) and the narrative (the case-1 target crosses three restricted regions, case 3's first stop outside A3); of these, 55 held claim 24 too (case-2 TELR N/O 0.86–0.99; the first found, g9 moved from (12, 10) km to (5.71, 7.15) km, σ (0.94, 0.74) km, was the specs' map until `ROBUST_SEARCH`), none claim 25 or 26: case 1's LR comparison held on none of the 131, case 2's TIPR comparison on none (on 18 designs that broke other claims: 17 where the new UAV lost the slow target, TIPR_N ≤ 0.38 and States 3/7 at 9–34 % of its updates, one with claim 27 lost), the new UAV's case-1 estimate ended within 500 m on one design (2.2 km from the target, claim 27 lost); claim 31's rule held on 8 of the 16 of the first climb, which scored it, all with claim 26's new UAV 8.5–8.7 km off at the end (3–5 reversals at 19–22 minima ahead with the averaging on, 10–12 at 31–36 off: at a third of the minima, no oscillation), and an oscillation at minima with the averaging off and not on (6 or more minima ahead, reversals at half of them or more off, a fifth or fewer on) on none of the 305";

/// The record of the search over the same Gaussians scored over noise seeds, which moved g9
/// and r2 (`tests/regressions/ch7_robust_search.py`, test-only): the first search scored every
/// design at the specs' seeds only, and claims it made hold there held at few other seeds.
const ROBUST_SEARCH: &str = "the map search of 2026-12-25 scored over noise seeds (tests/regressions/ch7_robust_search.py, R4=1, seed 1, a hill-climb of 400 steps from the specs' map of `MAP_SEARCH`): each design flown at the specs' seeds and at the noise seeds 101–106 (disjoint from the judging seeds 1–10; the three cases, both UAVs), with the claim rules of ch7_map_search.py; gate: claims 23, 28, 30 and 32 holding at the specs' seeds and at 4 or more of the 6, and the narrative (three restricted regions crossed in case 1, case 3's first stop free); scored on the same robustness of 27, 29 and 24. 390 designs flown (the start and 389 perturbations), 328 passed the gate; of these, 27 was robust on 270, 29 on 97 (both on 95), 24 on none. The best design held 27 at 6 of 6, 29 at 5 and 24 at none, with 15 of the 17 Gaussians moved; flown again on the same seeds with one or two of its moves alone, g9 alone held 27 at 3, r2 alone at 1, g9 and r2 together at 6 of 6 (29 at 1): the specs take only those two moves, g9 from (5.71, 7.15) km, σ (0.94, 0.74) km, to (2.61, −0.02) km, σ (0.71, 0.83) km, and r2 from (0.5, 1.5) km, σ (1.2, 1.0) km, to (0.1, 1.24) km, σ (1.18, 1.01) km, rotated −4.8°";

/// `p` with Gaussian `name` at `at_m` with σ `sigma_m` and rotation `rotation_deg`.
fn set_gaussian(p: &mut Plan, name: &str, at: [f64; 2], sigma: [f64; 2], rotation_deg: f64) {
    let g = p.map.threats.iter_mut().find(|t| t.name == name).unwrap();
    let sortie_engine::plan::ThreatKind::Gaussian {
        mean: sortie_engine::plan::MeanLaw::Fixed { at_m },
        sigma: sortie_engine::plan::SigmaLaw::Fixed { sigma_m },
        rotation_rad,
    } = &mut g.kind
    else {
        panic!("{name} is a fixed Gaussian")
    };
    *at_m = at;
    *sigma_m = sigma;
    *rotation_rad = rotation_deg.to_radians();
}

/// `p` with r2 and g9 where they were before [`ROBUST_SEARCH`] moved them: the map of
/// [`MAP_SEARCH`] (g9 designed beside the slow wander).
fn map_search_map(p: &mut Plan) {
    set_gaussian(p, "r2", [500.0, 1500.0], [1200.0, 1000.0], 0.0);
    set_gaussian(p, "g9", [5710.0, 7150.0], [940.0, 740.0], 0.0);
}

/// `p` on the map before both searches: r2 as in [`map_search_map`], g9 far from every track,
/// (12, 10) km, σ (1.5, 2) km.
fn map_before_searches(p: &mut Plan) {
    map_search_map(p);
    set_gaussian(p, "g9", [12_000.0, 10_000.0], [1500.0, 2000.0], 0.0);
}

/// Case 2 flown on a map `with` changes: (old, new) TELR, and the first instant the old UAV
/// reaches fr (s).
fn case_2_on(with: fn(&mut Plan)) -> (f64, f64, Option<f64>) {
    let mut p = plan("ch7-case2", true);
    with(&mut p);
    let fr = p.map.fr_per_m2 * 1e6;
    let f = fly(&p).expect("flyable");
    let first = traj(&f, "old")
        .samples
        .iter()
        .find(|s| s.ptem_per_km2 >= fr)
        .map(|s| s.t_s);
    (metrics(&f, "old").telr, metrics(&f, "new").telr, first)
}

/// Case 2 on the map before both searches ([`map_before_searches`]).
fn case_2_g9_far() -> (f64, f64, Option<f64>) {
    static F: OnceLock<(f64, f64, Option<f64>)> = OnceLock::new();
    *F.get_or_init(|| case_2_on(map_before_searches))
}

/// Case 2 on the map of [`MAP_SEARCH`] ([`map_search_map`]).
fn case_2_map_search() -> (f64, f64, Option<f64>) {
    static F: OnceLock<(f64, f64, Option<f64>)> = OnceLock::new();
    *F.get_or_init(|| case_2_on(map_search_map))
}

/// Claim 24's case 2 at the specs' seed on three maps: before the searches (g9 far from the
/// wander) the new TELR is more than 15 % below the old one (not close); on `MAP_SEARCH`'s map
/// (g9 beside the wander) within 15 %, as in the source, but at none of 10 other noise seeds;
/// on the specs' map (`ROBUST_SEARCH`'s g9 and r2, for claim 27) far below again. The case-2
/// map comments quote these numbers.
#[test]
fn case_2_closeness_measured() {
    let (o, n, first) = case_2_g9_far();
    let (o1, n1, _) = case_2_map_search();
    let (o2, n2) = (m(2, "old").telr, m(2, "new").telr);
    eprintln!(
        "case 2, g9 far: TELR O/N {o:.3}/{n:.3}, old at fr from {first:?} s; MAP_SEARCH's g9: {o1:.3}/{n1:.3}; the specs' map: {o2:.3}/{n2:.3}"
    );
    assert!(n / o < 0.85, "{o:.3} {n:.3}");
    assert!((n1 / o1 - 1.0).abs() <= 0.15);
    assert!(n2 / o2 < 0.85);
    let text = spec_text("ch7-case2");
    for quoted in [
        format!("{n:.3} against the old {o:.3}"),
        format!("at (5.71, 7.15) km {n1:.3} / {o1:.3}"),
        format!("here {n2:.3} / {o2:.3}"),
        format!(
            "reached r5's fr contour at {:.0} s",
            first.expect("the old UAV reaches fr")
        ),
    ] {
        assert!(
            text.contains(&quoted),
            "specs/ch7-case2.mission should say \"{quoted}\""
        );
    }
}

fn r2(x: f64) -> String {
    format!("{x:.2}")
}

fn table_row(case: usize) -> String {
    let (o, n) = (m(case, "old"), m(case, "new"));
    format!(
        "case {case}: TELR O/N {}/{}, LR {}/{}, TIPR {}/{}",
        r2(o.telr),
        r2(n.telr),
        r2(o.lr),
        r2(n.lr),
        r2(o.tipr),
        r2(n.tipr)
    )
}

/// The spec header's Table 7.3 lines, rendered from this run.
fn header_lines(case: usize) -> Vec<String> {
    const SRC: [[(f64, f64, f64); 2]; 3] = [
        [(0.34, 1.11, 0.40), (0.41, 1.06, 0.46)],
        [(0.15, 1.72, 0.82), (0.14, 1.70, 0.91)],
        [(0.21, 1.78, 0.68), (0.25, 1.90, 0.65)],
    ];
    ["new", "old"]
        .iter()
        .enumerate()
        .map(|(k, who)| {
            let x = m(case, who);
            let s = SRC[case - 1][k];
            format!(
                "//   {who:<6}   {:.3}  {:.3}  {:.3}   ({:.2}  {:.2}  {:.2})",
                x.telr, x.lr, x.tipr, s.0, s.1, s.2
            )
        })
        .collect()
}

#[test]
fn spec_headers_carry_the_measured_numbers() {
    let mut stale = vec![];
    for case in 1..=3 {
        let text = spec_text(CASES[case - 1]);
        for l in header_lines(case) {
            if !text.contains(l.as_str()) {
                stale.push(format!("{}: {l}", CASES[case - 1]));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "stale spec headers:\n{}",
        stale.join("\n")
    );
}

// ------------------------------------------------------------------------------ the claims

/// PTEM evaluations of one update, counted from what the update recorded: the gradient search
/// evaluates ∇f at r(k) and at r(k+1) (7.32–7.33) and f at three look-ahead points (7.7–7.8);
/// the point search evaluates both arcs at N_s headings (2 N_s), plus 5 look-ahead points in
/// Case 5 (its `look_ahead_clear` factor). The SHR boundary headings that stand in when no search
/// heading lies in the SHR (4 more points) are not counted (a lower bound for the point search).
/// A gradient costs about what a value does on a Gaussian sum (one exponential per threat), so
/// both counts are in threat-sum evaluations.
fn evaluations<'a>(d: impl AsDecision<'a> + Copy, n_s: usize) -> usize {
    if factor(d, "F1").is_some() {
        return 5;
    }
    let mut n = 2 * n_s;
    if factor(d, "look_ahead_clear").is_some() {
        n += 5;
    }
    n
}

fn work(case: usize, who: &str) -> (f64, f64, f64) {
    let d = &traj(flight(case), who).decisions;
    let w: Vec<f64> = d.iter().map(|x| evaluations(x, 30) as f64).collect();
    let mean = w.iter().sum::<f64>() / w.len() as f64;
    let lo = w.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = w.iter().copied().fold(0.0, f64::max);
    (mean, lo, hi)
}

/// Claim 23 counted: the gradient search does ≈ 1/12 of the point search's PTEM work per update,
/// uniformly across states; the point search's work varies with the case.
#[test]
fn gradient_update_is_about_ten_times_cheaper() {
    for case in 1..=3 {
        let (n, nlo, nhi) = work(case, "new");
        let (o, olo, ohi) = work(case, "old");
        eprintln!("case {case}: new {n:.1} ({nlo}–{nhi}), old {o:.1} ({olo}–{ohi})");
        assert_eq!(nlo, nhi, "uniform");
        assert!(olo < ohi, "varies by case");
        assert!((5.0..=20.0).contains(&(o / n)), "{}", o / n);
    }
}

fn claim_24() -> bool {
    let c = |i, w| m(i, w).telr;
    c(1, "new") < c(1, "old")
        && c(3, "new") < c(3, "old")
        && (c(2, "new") / c(2, "old") - 1.0).abs() <= 0.15
}

/// The other sensor-noise seeds (the mission seed; map and parameters the specs') the three
/// cases are flown again with. The map was searched at the specs' seeds (71–73, `MAP_SEARCH`),
/// so a claim that holds there may be that noise realization's: the rows of `SEED_IDS` are
/// "reproduced" only if their rule holds at the specs' seeds and at `SEEDS_NEEDED` or more of
/// these. Claims 26 and 31 (their own flights and designed maps) are judged at the specs' seeds.
const NOISE_SEEDS: std::ops::RangeInclusive<u64> = 1..=10;
/// Half of `NOISE_SEEDS`.
const SEEDS_NEEDED: usize = fidelity::half_of(&NOISE_SEEDS);

/// Per seed of `NOISE_SEEDS`, cases 1–3 (the averaging on, as specified).
fn seed_flights() -> &'static Vec<Vec<Flight>> {
    static S: OnceLock<Vec<Vec<Flight>>> = OnceLock::new();
    S.get_or_init(|| {
        let jobs: Vec<(u64, usize)> = NOISE_SEEDS
            .flat_map(|s| (0..3).map(move |i| (s, i)))
            .collect();
        let outs = workers::on_two_workers(&jobs, |&(seed, i)| {
            let mut p = plan(CASES[i], true);
            p.seed = seed;
            fly(&p).expect("flyable")
        });
        let mut outs = outs.into_iter();
        NOISE_SEEDS
            .map(|_| outs.by_ref().take(3).collect())
            .collect()
    })
}

/// The rows judged over the noise seeds, in the order of [`claims_now`].
const SEED_IDS: [&str; 8] = ["23", "24", "25", "27", "28", "29", "30", "32"];

/// The rules of the rows of [`SEED_IDS`] on the flights [`flight`] serves now.
fn claims_now() -> [bool; 8] {
    let (wn, _, _) = work(2, "new");
    let (wo, _, _) = work(2, "old");
    let (share37, hdc) = rare_states();
    let (bad, _, lag) = feasibility();
    [
        (5.0..=20.0).contains(&(wo / wn)),
        claim_24(),
        claim_25(),
        claim_27(),
        inside_share(3, "new", STOP1) > 0.8
            && inside_share(3, "old", STOP1) < inside_share(3, "new", STOP1),
        claim_29(&stop_2()),
        share37 < 0.05 && hdc > 135.0,
        bad == 0 && lag < 3.0,
    ]
}

/// For each row of [`SEED_IDS`], at how many of `NOISE_SEEDS` its rule holds.
fn seed_counts() -> [usize; 8] {
    let mut n = [0; 8];
    for seed in NOISE_SEEDS {
        for (k, ok) in at_seed(seed, claims_now).into_iter().enumerate() {
            n[k] += ok as usize;
        }
    }
    n
}

/// The rows of [`SEED_IDS`] over other sensor-noise seeds, as measured (`MEASURED_ROBUST`: the
/// rows whose rule holds at half of them or more): the cost ratio (23), the old heading's
/// oscillation (27, on the map of [`ROBUST_SEARCH`]), the stopped-target loiter (28), the
/// rare States 3/7 (30) and feasibility (32) hold at most; Table 7.3's TELR comparison (24) at
/// none (case 2's old TELR is far above the new one's), the loiter outside A_r (29) at few.
/// A change that makes one robust (or breaks one) fails here.
#[test]
fn verdicts_over_noise_seeds_measured() {
    let n = seed_counts();
    eprintln!(
        "claims {SEED_IDS:?} at the specs' seeds {:?}, over the noise seeds {n:?}",
        claims_now()
    );
    for (k, id) in SEED_IDS.iter().enumerate() {
        assert_eq!(
            n[k] >= SEEDS_NEEDED,
            MEASURED_ROBUST.contains(id),
            "claim {id}: {} of 10",
            n[k]
        );
    }
}

/// The rows of [`SEED_IDS`] whose rule holds at `SEEDS_NEEDED` or more noise seeds, as measured.
const MEASURED_ROBUST: [&str; 5] = ["23", "27", "28", "30", "32"];

fn claim_25() -> bool {
    let (o1, n1, o2, n2, o3, n3) = (
        m(1, "old"),
        m(1, "new"),
        m(2, "old"),
        m(2, "new"),
        m(3, "old"),
        m(3, "new"),
    );
    o1.lr < n1.lr
        && o1.tipr > n1.tipr
        && o2.lr < n2.lr
        && o2.tipr > n2.tipr
        && n3.lr < o3.lr
        && n3.tipr > o3.tipr
}

/// Table 7.3 as measured (claims 24, 25).
#[test]
fn table_7_3_measured() {
    for case in 1..=3 {
        eprintln!("{}", table_row(case));
    }
    // New better in TELR in cases 1 and 3, as in the source; case 2 not close (the new one far
    // below the old one), on the map of ROBUST_SEARCH (it was close at the specs' seed with the
    // g9 of MAP_SEARCH, and at none of the other seeds: `case_2_closeness_measured`).
    assert!(m(1, "new").telr < m(1, "old").telr);
    assert!(m(3, "new").telr < m(3, "old").telr);
    assert!(m(2, "new").telr / m(2, "old").telr < 0.85);
    assert!(!claim_24());
    // Claim 25 differs (measured): case 1's LR and case 2's TIPR are reversed.
    assert!(m(1, "new").lr < m(1, "old").lr);
    assert!(m(2, "new").tipr > m(2, "old").tipr);
    assert!(!claim_25());
}

/// The final distance to the target and the largest estimate error over the last 100 s.
fn end_state(case: usize, who: &str) -> (f64, f64) {
    let f = flight(case);
    let u = traj(f, who);
    let t = traj(f, "convoy");
    let t_end = u.samples.last().unwrap().t_s;
    let mut err: f64 = 0.0;
    for (a, b) in u.samples.iter().zip(&t.samples) {
        if a.t_s >= t_end - 100.0
            && let (Some(x), Some(y)) = (a.target_est_x_m, a.target_est_y_m)
        {
            err = err.max((x - b.x_m).hypot(y - b.y_m));
        }
    }
    let (a, b) = (u.samples.last().unwrap(), t.samples.last().unwrap());
    ((a.x_m - b.x_m).hypot(a.y_m - b.y_m), err)
}

/// Claim 26 (case 1): the new algorithm keeps the target through r1, r2, r3; the old one does not
/// reacquire after the third.
#[test]
fn case_1_keeping_measured() {
    let (dn, en) = end_state(1, "new");
    let (d_o, eo) = end_state(1, "old");
    eprintln!("case 1 end: new {dn:.0} m (est err {en:.0}), old {d_o:.0} m (est err {eo:.0})");
    // Measured with the source's K_e = 0.0004: the new UAV ends about the sensor range behind
    // with a drifted estimate (claim 26 not reproduced; the cause in `case_1_falls_behind_after_r1`).
    assert!(en > 1000.0, "estimate error {en:.0} m");
    assert!(d_o > dn);
}

/// Claim 26's measured cause (case 1, K_e = 0.0004 as the source gives it): after r1 (States
/// 6/7 round it, ~230–290 s) the new UAV is more than the 2 km sensor range behind the target
/// for most of 300–900 s. In State 1 (7.28) with doubled gains gives V_des = V̂_t + 2 K_e e/Ts,
/// so the only closing speed is the position term, checked here against its analytic bound
/// 2 · 0.0004 · e / 3 s (< 1 m/s for e < 3.75 km), while the UAV could fly 50 m/s: the UAV
/// follows V̂_t and never closes a gap of kilometres.
#[test]
fn case_1_falls_behind_after_r1() {
    let rows = case_1_speed_terms();
    let w: Vec<_> = rows
        .iter()
        .filter(|r| r.0 >= 300.0 && r.0 <= 900.0)
        .collect();
    let far = w.iter().filter(|r| r.2 > SENSOR_RANGE_M).count() as f64 / w.len() as f64;
    let s1: Vec<_> = w.iter().filter(|r| r.1 == "state-1").collect();
    let ke_max = s1.iter().map(|r| r.8).fold(0.0, f64::max);
    let gap_v = s1.iter().map(|r| r.5 - r.3).sum::<f64>() / s1.len() as f64;
    eprintln!(
        "case 1, 300–900 s: beyond sensor range {far:.2}; State 1 at {} of {} updates, largest K_e term {ke_max:.2} m/s, mean V_UAV − V_t {gap_v:.2} m/s",
        s1.len(),
        w.len()
    );
    assert!(far > 0.9, "{far:.2}");
    assert!(s1.len() * 2 > w.len());
    for r in &s1 {
        assert!((r.8 - 2.0 * 0.0004 * r.6 / 3.0).abs() < 1e-3, "{r:?}");
    }
    assert!(ke_max < 1.0, "{ke_max:.2}");
    assert!(gap_v.abs() < 1.5, "{gap_v:.2}");
}

/// Claim 26 against Table 7.3's own case-1 LR (the K_e value checked against the source's
/// results): both UAV and target fly the whole 1000 s, so LR − 1 is the UAV's mean speed excess
/// over the target divided by the target's mean speed. In States 1–8 (7.28) has the fixed point
/// V_UAV = V̂_t + K_e e/(K_s Ts) whatever the doubling g (g multiplies both gains), so the
/// flown excess is the mean of K_e e/(K_s Ts) plus the estimate's speed error V̂_t − V_t.
struct LrBound {
    /// (LR − 1) · mean V_t, m/s (from the trajectories' lengths).
    flown_excess: f64,
    /// Mean over the updates of K_e e/(K_s Ts) (the law's fixed point), m/s.
    law_excess: f64,
    /// Mean V̂_t − V_t over the same updates, m/s.
    estimate_bias: f64,
    mean_e: f64,
    /// The mean e that Table 7.3's LR_N = 1.11 needs at the source's K_e, and at 10 K_e.
    source_e: f64,
    source_e_10ke: f64,
    lr: f64,
}

fn lr_bound() -> LrBound {
    let rows = case_1_speed_terms();
    let p = ch7::spec_params();
    let f = flight(1);
    let t = traj(f, "convoy");
    let length: f64 = t
        .samples
        .to_vec()
        .windows(2)
        .map(|w| (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m))
        .sum();
    let duration = t.samples.last().unwrap().t_s - t.samples.at(0).t_s;
    let mean_vt = length / duration;
    let lr = m(1, "new").lr;
    let n = rows.len() as f64;
    let mean_e = rows.iter().map(|r| r.6).sum::<f64>() / n;
    let law_excess = rows
        .iter()
        .map(|r| p.k_e * r.6 / (p.k_s * TS_S))
        .sum::<f64>()
        / n;
    let estimate_bias = rows.iter().map(|r| r.4 - r.3).sum::<f64>() / n;
    let source_excess = (1.11 - 1.0) * mean_vt;
    LrBound {
        flown_excess: (lr - 1.0) * mean_vt,
        law_excess,
        estimate_bias,
        mean_e,
        source_e: source_excess * p.k_s * TS_S / p.k_e,
        source_e_10ke: source_excess * p.k_s * TS_S / (10.0 * p.k_e),
        lr,
    }
}

fn lr_bound_text() -> String {
    let b = lr_bound();
    format!(
        "case 1's LR_N {:.3}: flown mean speed excess over the target {:.2} m/s = the law's fixed point K_e e/(K_s Ts) {:.2} m/s (mean e {:.0} m) + the estimate's speed error {:.2} m/s; Table 7.3's LR_N = 1.11 needs a 3.5 m/s excess, i.e. a mean e of {:.1} km at K_e = 0.0004 (more than five times the 2 km sensor range, while the source's UAV spends 40 % of the run in States 4/8, |e| ≤ r_p = 1.5 km) but {:.1} km at 0.004",
        b.lr,
        b.flown_excess,
        b.law_excess,
        b.mean_e,
        b.estimate_bias,
        b.source_e / 1e3,
        b.source_e_10ke / 1e3
    )
}

/// Claim 26's second measurement: the source's own Table 7.3 (case 1, LR_N = 1.11, TIPR_N =
/// 0.40) cannot come from (7.28) with K_e = 0.0004 as printed. The flown LR is checked against
/// the law's analytic fixed point (an identity between the trajectories' lengths and the
/// recorded position errors, which would fail if the speed law were implemented otherwise),
/// then the fixed point is inverted for the source's LR.
#[test]
fn case_1_length_ratio_needs_a_larger_position_term() {
    let b = lr_bound();
    eprintln!("{}", lr_bound_text());
    let predicted = b.law_excess + b.estimate_bias;
    assert!(
        (b.flown_excess - predicted).abs() < 0.3,
        "flown {:.2} m/s, fixed point {predicted:.2} m/s",
        b.flown_excess
    );
    assert!(b.law_excess < 1.0, "{:.2}", b.law_excess);
    // The source's LR needs a mean along-heading error far beyond the sensor range at K_e =
    // 0.0004, but within the proximity radius (1.5 km) at ten times it.
    assert!(b.source_e > 5.0 * SENSOR_RANGE_M, "{:.0}", b.source_e);
    assert!(b.source_e_10ke < 1500.0, "{:.0}", b.source_e_10ke);
}

/// Claim 27 (case 2): heading-command reversals during the source's oscillation windows.
#[test]
fn case_2_oscillation_measured() {
    let (o, n) = (
        reversals(flight(2), "old", &OSC_WINDOWS),
        reversals(flight(2), "new", &OSC_WINDOWS),
    );
    eprintln!("case 2 reversals: old {o}, new {n}");
    // Measured: the old algorithm reverses its commanded turn at least twice as often.
    assert!(o >= 2 * n.max(1), "old {o}, new {n}");
    assert!(claim_27());
}

fn claim_27() -> bool {
    let (o, n) = (
        reversals(flight(2), "old", &OSC_WINDOWS),
        reversals(flight(2), "new", &OSC_WINDOWS),
    );
    o >= 2 * n.max(1)
}

/// Case 3 first stop [660 s, 800 s] and second stop [1400 s, end].
const STOP1: (f64, f64) = (660.0, 800.0);
const STOP2: (f64, f64) = (1400.0, 1600.0);

fn r_p(case: usize) -> f64 {
    let p = spec_plan(CASES[case - 1]);
    match &p.vehicles[0].guidance {
        Guidance::Gradient(g) => g.proximity_m,
        Guidance::PointSearch(g) => g.proximity_m,
        _ => unreachable!(),
    }
}

fn inside_share(case: usize, who: &str, w: (f64, f64)) -> f64 {
    let rp = r_p(case);
    share(&distances(flight(case), who, w.0, w.1), |d| d <= rp + 1.0)
}

/// The share of the proximity disk around the stopped target (case 3, second stop) lying
/// outside A3, on a 41 × 41 grid.
fn disk_outside_a3_share() -> f64 {
    let p = spec_plan("ch7-case3");
    let ptem = Ptem::new(&p.map);
    let t = traj(flight(3), "convoy");
    let s = t.samples.last().unwrap();
    let rp = r_p(3);
    let (mut n, mut out) = (0.0, 0.0);
    for i in 0..41 {
        for j in 0..41 {
            let (dx, dy) = (
                -rp + 2.0 * rp * i as f64 / 40.0,
                -rp + 2.0 * rp * j as f64 / 40.0,
            );
            if dx.hypot(dy) <= rp {
                n += 1.0;
                if ptem.value([s.x_m + dx, s.y_m + dy], s.t_s) < p.map.fr_per_m2 {
                    out += 1.0;
                }
            }
        }
    }
    out / n
}

/// Claim 29 as measured on the designed r4 (case 3, second stop): the share of the proximity
/// disk outside A3, the shares of [1400 s, 1600 s] within r_p, and each UAV's end state
/// (distance to the target at 1600 s, largest estimate error over the last 100 s).
struct Stop2 {
    outside: f64,
    new_in: f64,
    old_in: f64,
    new_end: (f64, f64),
    old_end: (f64, f64),
}

fn stop_2() -> Stop2 {
    Stop2 {
        outside: disk_outside_a3_share(),
        new_in: inside_share(3, "new", STOP2),
        old_in: inside_share(3, "old", STOP2),
        new_end: end_state(3, "new"),
        old_end: end_state(3, "old"),
    }
}

/// The sensor range of the Ch. 7 UAVs (Table 7.2: SR 2 km in every case).
const SENSOR_RANGE_M: f64 = 2000.0;

fn claim_29(s: &Stop2) -> bool {
    s.outside > 0.0
        && s.outside < 0.5
        && s.new_in > 0.5
        && s.old_in < 0.5 * s.new_in
        && s.new_end.0 <= r_p(3) + 1.0
        && s.old_end.0 > SENSOR_RANGE_M
        && s.old_end.1 > 1000.0
}

#[test]
fn case_3_stops_measured() {
    let s = stop_2();
    eprintln!(
        "stop 1 inside r_p: new {:.2}, old {:.2}; stop 2: new {:.2}, old {:.2}; disk outside A3 {:.3}; end: new {:.0} m (est err {:.0}), old {:.0} m (est err {:.0})",
        inside_share(3, "new", STOP1),
        inside_share(3, "old", STOP1),
        s.new_in,
        s.old_in,
        s.outside,
        s.new_end.0,
        s.new_end.1,
        s.old_end.0,
        s.old_end.1
    );
    // The designed r4 (spec header): the second stop is inside A3 and 30 % of its proximity disk
    // lies outside (the "small part" of claim 29).
    let tgt = traj(flight(3), "convoy").samples.last().unwrap();
    let p = spec_plan("ch7-case3");
    let f_stop = Ptem::new(&p.map).value([tgt.x_m, tgt.y_m], tgt.t_s) / p.map.fr_per_m2;
    assert!((2.2..2.35).contains(&f_stop), "{f_stop:.2} fr");
    let r4 = p.map.threats.iter().find(|t| t.name == "r4").unwrap();
    let sortie_engine::plan::ThreatKind::Gaussian {
        mean: sortie_engine::plan::MeanLaw::Fixed { at_m },
        ..
    } = &r4.kind
    else {
        panic!("r4 is a fixed Gaussian")
    };
    let d = (at_m[0] - tgt.x_m).hypot(at_m[1] - tgt.y_m);
    assert!(
        (1400.0..1450.0).contains(&d),
        "stop {d:.0} m from r4's centre"
    );
    assert!((0.27..0.33).contains(&s.outside), "{:.3}", s.outside);
    // Claim 28 as measured: at the first stop the new UAV stays within r_p, the old one does not.
    assert!(inside_share(3, "new", STOP1) > 0.8);
    assert!(inside_share(3, "old", STOP1) < 0.6);
    // Claim 29: the old UAV rides r4's fr contour out of sensor range and its estimate drifts;
    // the new one loiters over the free part and ends within r_p.
    assert!(s.old_in < 0.1 && s.old_end.0 > SENSOR_RANGE_M);
    assert!(s.new_in > 0.7, "{:.2}", s.new_in);
    assert!(claim_29(&s));
}

/// Case 3 flown on the map as it was before r4, g9 and r2 were designed: r4 at (-0.2, 10.2) km,
/// 1.3 km from the second stop, 22 % of the proximity disk free, g9 at (12, 10) km, σ (1.5, 2)
/// km, and r2 at (0.5, 1.5) km ([`map_before_searches`]). What the new UAV does after the
/// stop, from its decisions. (g9 is 5 km from the case-3
/// track, yet moving it changes the flight after ~1100 s: the trace needs the map it was
/// measured on.)
struct SmallFreePart {
    /// Share of [1400 s, 1600 s] within r_p; the time of the last sample within r_p.
    inside: f64,
    left_at: f64,
    end_m: f64,
    /// Largest V_des after the stop (the speed command is clipped to Vmin below it).
    v_des_max: f64,
    /// After leaving: decisions where ψ_LOS lies outside the descent half-plane ψ_min ± 90°
    /// (every heading towards the target climbs the PTEM), where ψ_cmd ≠ ψ_des (clamped to
    /// V_AHR), and where F1 is not NONE; reversals of the commanded turn.
    n_after: usize,
    up_gradient: f64,
    clamped: f64,
    risk: f64,
    reversals: usize,
}

fn small_free_part() -> &'static SmallFreePart {
    static S: OnceLock<SmallFreePart> = OnceLock::new();
    S.get_or_init(|| {
        let mut p = plan("ch7-case3", true);
        let r4 = p.map.threats.iter_mut().find(|t| t.name == "r4").unwrap();
        let sortie_engine::plan::ThreatKind::Gaussian {
            mean: sortie_engine::plan::MeanLaw::Fixed { at_m },
            ..
        } = &mut r4.kind
        else {
            panic!("r4 is a fixed Gaussian")
        };
        *at_m = [-200.0, 10_200.0];
        // and g9 and r2 where they were then (the map before both searches)
        map_before_searches(&mut p);
        let f = fly(&p).expect("flyable");
        let rp = r_p(3);
        let u = traj(&f, "new");
        let t = traj(&f, "convoy");
        let d: Vec<(f64, f64)> = u
            .samples
            .iter()
            .zip(&t.samples)
            .map(|(a, b)| (a.t_s, (a.x_m - b.x_m).hypot(a.y_m - b.y_m)))
            .collect();
        let w: Vec<f64> = d
            .iter()
            .filter(|x| x.0 >= STOP2.0 && x.0 <= STOP2.1)
            .map(|x| x.1)
            .collect();
        let left_at = d
            .iter()
            .filter(|x| x.0 >= 1368.0 && x.1 <= rp + 1.0)
            .map(|x| x.0)
            .fold(0.0, f64::max);
        let after: Vec<sortie_engine::DecisionRef<'_>> =
            u.decisions.iter().filter(|x| x.t_s > left_at).collect();
        let deg = |x: &sortie_engine::DecisionRef<'_>, k: &str| {
            factor(x, k)
                .and_then(|v| v.parse::<f64>().ok())
                .map(f64::to_radians)
        };
        let n = after.len();
        let frac = |pred: &dyn Fn(&sortie_engine::DecisionRef<'_>) -> bool| {
            after.iter().filter(|x| pred(x)).count() as f64 / n as f64
        };
        let up_gradient = frac(&|x| match (deg(x, "psi_los_deg"), deg(x, "psi_min_deg")) {
            (Some(los), Some(min)) => wrap_pi(los - min).abs() > std::f64::consts::FRAC_PI_2,
            _ => false,
        });
        let clamped = frac(&|x| {
            deg(x, "psi_des_deg").is_some_and(|des| wrap_pi(des - x.heading_cmd_rad).abs() > 1e-4)
        });
        let risk = frac(&|x| factor(x, "F1").as_deref() != Some("NONE"));
        let v_des_max = u
            .decisions
            .iter()
            .filter(|x| x.t_s >= 1368.0)
            .filter_map(|x| factor(x, "V_des_mps").and_then(|v| v.parse::<f64>().ok()))
            .fold(f64::NEG_INFINITY, f64::max);
        SmallFreePart {
            inside: share(&w, |x| x <= rp + 1.0),
            left_at,
            end_m: d.last().unwrap().1,
            v_des_max,
            n_after: n,
            up_gradient,
            clamped,
            risk,
            reversals: reversals(&f, "new", &[(left_at, 1600.0)]),
        }
    })
}

fn small_free_part_text() -> String {
    let s = small_free_part();
    format!(
        "with r4 at (-0.2, 10.2) km (1.3 km, 22 % of the disk free), g9 at (12, 10) km and r2 at (0.5, 1.5) km (the map before the designs): within r_p {:.2} of 1400–1600 s, last inside at {:.0} s, {:.1} km off at 1600 s; after leaving ({} updates): ψ_LOS up-gradient (outside ψ_min ± 90°) at {:.0} %, ψ_cmd clamped to a V_AHR boundary at {:.0} %, F1 LOW/HIGH at {:.0} %, {} turn reversals; V_des ≤ {:.1} m/s < Vmin throughout the stop",
        s.inside,
        s.left_at,
        s.end_m / 1e3,
        s.n_after,
        s.up_gradient * 100.0,
        s.clamped * 100.0,
        s.risk * 100.0,
        s.reversals,
        s.v_des_max
    )
}

/// Why the previous r4 (22 % of the disk free) lost the stopped target, traced: the new UAV
/// loiters in the free part, leaves it at its end, and, with the target behind it and inside
/// A3, every pursuit heading climbs the PTEM, the pursuit command (7.13) is clamped to V_AHR
/// boundaries (the source's nearest-boundary rule) whose side alternates, and the UAV follows
/// the fr contour away. The speed is Vmin throughout (V_des < Vmin at every update after the
/// stop, so no K_e could change it): not the speed law.
#[test]
fn case_3_small_free_part_traced() {
    let s = small_free_part();
    eprintln!("{}", small_free_part_text());
    assert!(s.inside < 0.5, "{:.2}", s.inside);
    assert!(s.end_m > r_p(3) + 1.0);
    assert!(s.left_at < 1550.0, "{:.0}", s.left_at);
    assert!(s.v_des_max < 20.0, "{:.2}", s.v_des_max);
    assert!(s.n_after >= 20);
    assert!(s.up_gradient > 0.9, "{:.2}", s.up_gradient);
    assert!(s.clamped > 0.9, "{:.2}", s.clamped);
    assert!(s.reversals >= 5, "{}", s.reversals);
}

/// State 3 and 7 shares of the new algorithm's updates, and ψ_HDC at the case-3 stops.
fn rare_states() -> (f64, f64) {
    let (mut n37, mut n) = (0.0, 0.0);
    for case in 1..=3 {
        for d in &traj(flight(case), "new").decisions {
            n += 1.0;
            if d.state == "state-3" || d.state == "state-7" {
                n37 += 1.0;
            }
        }
    }
    let hdc_stop: Vec<f64> = traj(flight(3), "new")
        .decisions
        .iter()
        .filter(|d| d.t_s >= STOP1.0 && d.t_s <= STOP1.1)
        .filter_map(|d| factor(d, "psi_hdc_deg")?.parse().ok())
        .collect();
    (
        n37 / n,
        hdc_stop.iter().sum::<f64>() / hdc_stop.len().max(1) as f64,
    )
}

#[test]
fn state_3_is_rare_and_the_hdc_relaxes() {
    let (share37, hdc) = rare_states();
    eprintln!(
        "states 3/7 {:.3}, mean ψ_HDC at the first stop {hdc:.1}°",
        share37
    );
    assert!(share37 < 0.05);
    assert!(hdc > 135.0);
}

/// Claim 31: updates with a local minimum ahead (7.33), and the command reversals at and right
/// after them, with the §7.1.6 averaging on (the specs) and off (`minimum-averaging off`).
fn local_minima(f: &Flight) -> (usize, usize) {
    let d = &traj(f, "new").decisions;
    let mut n_lm = 0;
    let mut rev = 0;
    for k in 1..d.len().saturating_sub(1) {
        if factor(d.at(k), "local_min").as_deref() == Some("yes") {
            n_lm += 1;
            let a = wrap_pi(d.at(k).heading_cmd_rad - d.at(k - 1).heading_cmd_rad);
            let b = wrap_pi(d.at(k + 1).heading_cmd_rad - d.at(k).heading_cmd_rad);
            if a * b < 0.0 && a.abs() > 0.5f64.to_radians() && b.abs() > 0.5f64.to_radians() {
                rev += 1;
            }
        }
    }
    (n_lm, rev)
}

fn claim_31() -> (String, bool) {
    let mut s = vec![];
    let (mut on, mut off) = ((0, 0), (0, 0));
    for case in 1..=3 {
        let (lm, r_on) = local_minima(&flights().cases[case - 1]);
        let (lm_off, r_off) = local_minima(&flights().ablated[case - 1]);
        on = (on.0 + lm, on.1 + r_on);
        off = (off.0 + lm_off, off.1 + r_off);
        s.push(format!(
            "case {case}: minimum ahead at {lm} / {lm_off} updates (averaging on / off), command reversals there {r_on} / {r_off}"
        ));
    }
    let rate = |x: (usize, usize)| x.1 as f64 / x.0.max(1) as f64;
    s.push(format!(
        "reversal share at those updates {:.2} on, {:.2} off",
        rate(on),
        rate(off)
    ));
    // Reproduced when there is an oscillation for the averaging to remove and it removes it:
    // with the averaging off, 6 or more updates with a minimum ahead and command reversals at
    // half of them or more; with it on, reversals at a fifth of them or fewer. (A relative rule,
    // "off a quarter more frequent than on", passed on a few reversals either way, i.e. on
    // fluctuations: the Ch. 7 map search scored this one, tests/regressions/ch7_map_search.py.)
    let oscillation_removed = off.0 >= 6 && rate(off) >= 0.5 && rate(on) <= 0.2;
    (s.join("; "), oscillation_removed)
}

#[test]
fn local_minimum_averaging_ablation_measured() {
    let (s, ok) = claim_31();
    eprintln!("{s}");
    // The ablation changes the flights only where a minimum lies ahead.
    for case in 1..=3 {
        let (lm, _) = local_minima(&flights().cases[case - 1]);
        let same = serde_json::to_string(&flights().cases[case - 1]).unwrap()
            == serde_json::to_string(&flights().ablated[case - 1]).unwrap();
        assert_eq!(same, lm == 0, "case {case}");
    }
    // Measured: no oscillation at minima for the averaging to remove (the rule in claim_31).
    assert!(!ok, "{s}");
}

/// The guidance period of the Ch. 7 specs (`step 3 s`, Table 7.2's 3 s updates).
const TS_S: f64 = 3.0;

/// Claim 31, why: at every update of the new UAV (cases 1–3, averaging on) where (7.33) held,
/// the angle between u_min(k) at the flown position and u_min(k+1) at r(k) + V Ts u_min(k)
/// (7.32), recomputed on the spec's PTEM from the flown position and speed. Near 180° the two
/// unit vectors that (7.35) adds nearly cancel and ψ_min,avg is set by their small residual.
fn minimum_angles_deg() -> Vec<f64> {
    let mut out = vec![];
    for case in 1..=3 {
        let f = flight(case);
        let ptem = Ptem::new(&spec_plan(CASES[case - 1]).map);
        let u = traj(f, "new");
        for d in &u.decisions {
            if factor(d, "local_min").as_deref() != Some("yes") {
                continue;
            }
            let Some(s) = u.samples.iter().find(|s| (s.t_s - d.t_s).abs() < 1e-6) else {
                continue;
            };
            let snap = ptem.snapshot(d.t_s);
            let (_, g0) = snap.value_gradient([s.x_m, s.y_m]);
            let n0 = g0[0].hypot(g0[1]);
            let u0 = [-g0[0] / n0, -g0[1] / n0];
            let step = s.speed_mps * TS_S;
            let (_, g1) = snap.value_gradient([s.x_m + step * u0[0], s.y_m + step * u0[1]]);
            let n1 = g1[0].hypot(g1[1]);
            let cos = -(u0[0] * g1[0] + u0[1] * g1[1]) / n1;
            out.push(cos.clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

#[test]
fn descent_directions_at_the_detected_minima_are_nearly_opposite() {
    let a = minimum_angles_deg();
    eprintln!("angles between u_min(k) and u_min(k+1) where (7.33) held: {a:.0?}");
    // (7.33) holding means D_umin(k) f changes sign over one step, so the angle exceeds 90°.
    assert!(!a.is_empty() && a.iter().all(|&x| x > 90.0), "{a:?}");
}

/// (7.35) at a point minimum met head-on, analytic: four equal Gaussians at (±2, ±2) km have
/// their local minimum at the origin by symmetry; a UAV at (−50 m, 0) descends along +x, and one
/// step of 120 m later the descent is along −x. The two unit vectors cancel, and ψ_min,avg is
/// decided by rounding: a 1e-9 m offset across the axis flips it between −90° and +90°.
#[test]
fn minimum_averaging_is_ill_conditioned_at_a_point_minimum() {
    use sortie_engine::guidance::gradient::local_minimum_ahead;
    use sortie_engine::plan::{MeanLaw, SigmaLaw, Threat, ThreatKind, ThreatMap};
    let g = |x: f64, y: f64| Threat {
        name: "t".into(),
        kind: ThreatKind::Gaussian {
            mean: MeanLaw::Fixed { at_m: [x, y] },
            sigma: SigmaLaw::Fixed {
                sigma_m: [800.0, 800.0],
            },
            rotation_rad: 0.0,
        },
        active: None,
    };
    let ptem = Ptem::new(&ThreatMap {
        fmax_per_m2: None,
        fr_per_m2: 0.025e-6,
        threats: vec![
            g(2000.0, 2000.0),
            g(2000.0, -2000.0),
            g(-2000.0, 2000.0),
            g(-2000.0, -2000.0),
        ],
        zones: vec![],
        collision: None,
    });
    let snap = ptem.snapshot(0.0);
    let avg = |y: f64| {
        let r = [-50.0, y];
        let (_, grad) = snap.value_gradient(r);
        // u_min(k) is along +x (to within 1e-9 rad)
        assert!(libm::atan2(-grad[1], -grad[0]).abs() < 1e-6);
        local_minimum_ahead(&snap, r, grad, 120.0).expect("(7.33): the minimum lies ahead")
    };
    let (a, b) = (avg(0.0), avg(1e-9));
    eprintln!(
        "ψ_min,avg at y = 0: {:.1}°, at y = 1e-9 m: {:.1}°",
        a.to_degrees(),
        b.to_degrees()
    );
    assert!((a.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-3);
    assert!((b.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-3);
    assert!(a * b < 0.0, "a {a} b {b}");
}

/// Claim 32: every command feasible, and the first-order responses follow them: the heading at
/// the end of every update within 10 % of ψmax (3°) of its command (a full ψmax turn at the
/// 10°/s rate limit ends ≈ 1.8° short through the 0.5 s lag).
fn feasibility() -> (usize, usize, f64) {
    let (mut bad, mut n, mut lag) = (0, 0, 0.0f64);
    for case in 1..=3 {
        let p = spec_plan(CASES[case - 1]);
        for who in ["new", "old"] {
            let l = &p.vehicles.iter().find(|v| v.name == who).unwrap().limits;
            let psi_max = l.turn_rate_radps * p.step_s;
            let tr = traj(flight(case), who);
            for (k, d) in tr.decisions.iter().enumerate() {
                n += 1;
                let before = tr
                    .samples
                    .iter()
                    .rev()
                    .find(|s| s.t_s <= d.t_s + 1e-9)
                    .unwrap();
                if wrap_pi(d.heading_cmd_rad - before.heading_rad).abs() > psi_max + 1e-6
                    || d.speed_cmd_mps < l.speed_min_mps - 1e-9
                    || d.speed_cmd_mps > l.speed_max_mps + 1e-9
                {
                    bad += 1;
                }
                if let Some(next) = tr.decisions.get(k + 1)
                    && let Some(at) = tr.samples.iter().rev().find(|s| s.t_s <= next.t_s + 1e-9)
                {
                    lag = lag.max(
                        wrap_pi(at.heading_rad - d.heading_cmd_rad)
                            .abs()
                            .to_degrees(),
                    );
                }
            }
        }
    }
    (bad, n, lag)
}

#[test]
fn commands_feasible_and_followed() {
    let (bad, n, lag) = feasibility();
    eprintln!("{bad} of {n} commands infeasible; largest heading lag at an update's end {lag:.2}°");
    assert_eq!(bad, 0);
    assert!(lag < 3.0);
}

#[test]
fn fidelity_rows_of_ch7() {
    let (wn, _, _) = work(2, "new");
    let (wo, wolo, wohi) = work(2, "old");
    let (dn, en) = end_state(1, "new");
    let (d_o, eo) = end_state(1, "old");
    let (share37, hdc) = rare_states();
    let (m31, ok31) = claim_31();
    let (bad, n_cmd, lag) = feasibility();
    let s2 = stop_2();
    let ang = minimum_angles_deg();
    let spec = claims_now();
    let rule = |id: &str| spec[SEED_IDS.iter().position(|&c| c == id).expect("claim id")];
    let rows = vec![
        fidelity::Claim {
            id: "23",
            source: "[Z] §7.2, §7.3 ★",
            source_figure: "gradient search ≈ 10× cheaper (ACT 0.036 s vs 0.36 s; 0.05 vs 0.4 MIPS), uniform across states; the point search's time varies by state",
            measured: format!(
                "case 2, PTEM threat-sum evaluations per update (counted, not timed): new {wn:.1} (every update), old {wo:.1} ({wolo}–{wohi}), ratio {:.1}",
                wo / wn
            ),
            reproduced: rule("23"),
            cause: "",
            test: "ch7_cases::gradient_update_is_about_ten_times_cheaper",
        },
        fidelity::Claim {
            id: "24",
            source: "Table 7.3 ★",
            source_figure: "TELR new < old in cases 1 and 3 (0.34 vs 0.41; 0.21 vs 0.25), close in case 2 (0.15 vs 0.14)",
            measured: format!(
                "{}; case 2 at the specs' seed on the maps before: with g9 far, at (12, 10) km: TELR O/N {}/{}, not close; with g9 designed beside the slow wander at (5.71, 7.15) km ({MAP_SEARCH}): {}/{}, close (at none of the noise seeds 1–10); the specs' map: {ROBUST_SEARCH}",
                (1..=3).map(table_row).collect::<Vec<_>>().join("; "),
                r2(case_2_g9_far().0),
                r2(case_2_g9_far().1),
                r2(case_2_map_search().0),
                r2(case_2_map_search().1)
            ),
            reproduced: rule("24"),
            cause: "cases 1 and 3 hold (new below old); case 2 is not close: the new UAV's TELR is far below the old one's. The case-2 closeness held at the specs' seed on the map of `MAP_SEARCH`, which had designed g9 for it, and at none of 10 other noise seeds there (the old TELR 0.47–2.2 against 0.33 at the spec's seed): what had held was that noise realization's. The specs' map moves g9 and r2 for claim 27 (`ROBUST_SEARCH`, whose scoring over seeds found no design on which case 2 was close at most seeds)",
            test: "ch7_cases::table_7_3_measured, ch7_cases::case_2_closeness_measured",
        },
        fidelity::Claim {
            id: "25",
            source: "Table 7.3 ★",
            source_figure: "old better in LR and TIPR in cases 1 and 2; new better in both in case 3 (LR 1.78 vs 1.90; TIPR 0.68 vs 0.65)",
            measured: (1..=3).map(table_row).collect::<Vec<_>>().join("; "),
            reproduced: rule("25"),
            cause: Box::leak(format!("four of the six comparisons hold (case 3's LR nearly tied); case 1's LR is reversed (the new UAV, kilometres behind after r1 with K_e = 0.0004, flies no proximity orbit, row 26; the source's LR_N = 1.11 itself needs a mean position error of ~13 km at that K_e, row 26); case 2's TIPR is reversed: {}. The old point search (Ch. 6, no tangent flight on C_p) is farther from the 10 m/s target on average and outside r_p for longer; the new one's tangent blend (7.23–7.26) keeps it inside, as §7.2's narrative of the new algorithm says. Why the source's old algorithm stays within r_p 91 % of the time is not established (the Ch. 6 point search is outside this work). Not a matter of the designed map either: on none of the designs of row 24's map search that kept the claims reproduced today did case 1's LR or case 2's TIPR comparison hold (case 2's held only where the new UAV lost the slow target, with States 3/7 above 5 %)", case2_wander_text()).into_boxed_str()),
            test: "ch7_cases::table_7_3_measured, ch7_cases::case_2_wander_measured",
        },
        fidelity::Claim {
            id: "26",
            source: "[Z] §7.2 case 1",
            source_figure: "the new algorithm keeps the target through all three restricted regions; the old one cannot reacquire it after the third",
            measured: format!(
                "at 1000 s: new {:.1} km from the target (estimate error {:.0} m over the last 100 s), old {:.1} km ({:.0} m)",
                dn / 1e3,
                en,
                d_o / 1e3,
                eo
            ),
            reproduced: dn < 2000.0 && en < 500.0 && d_o > 2000.0,
            cause: Box::leak(format!("not with the source's K_e = 0.0004 (Eq. 7.28 makes K_e dimensionless, e/Ts is a speed, so the value does not depend on units): after r1 (States 6/7 round it, ~230–290 s) the new UAV is beyond the 2 km sensor range for most of 300–900 s; in State 1, (7.28) with doubled gains is V_des = V̂_t + 2 K_e e/Ts, whose position term is below 1 m/s at the measured 2.7–3 km error, so the UAV follows V̂_t (within ~1 m/s of the true speed) and never closes the gap (`ch7_cases::case_1_falls_behind_after_r1`). Implementation re-checked against §7.1.4's text: e (7.27) is the mean of the two intersections of the y_L axis along ψ_cmd with C_p, i.e. the along-heading distance to the predicted target r̂_t(k+1) (Fig. 7.6), in metres with Ts = 3 s and speeds in m/s; positive when the disk is ahead; both gains doubled in States 1 and 5 only; no deviation found. The printed K_e is inconsistent with the source's own Table 7.3 (`ch7_cases::case_1_length_ratio_needs_a_larger_position_term`): {}. The narrative (the target out of sensor range only during r2 and r3) and LR_N fit K_e ≈ 0.004 (with it the claim held), not the printed 0.0004, which is kept (a given parameter). Row 24's map search (r1–r3 and the other designed Gaussians moved) found no design on which the new UAV's case-1 estimate ends within 500 m", lr_bound_text()).into_boxed_str()),
            test: "ch7_cases::case_1_keeping_measured, ch7_cases::case_1_length_ratio_needs_a_larger_position_term",
        },
        fidelity::Claim {
            id: "27",
            source: "[Z] §7.2 case 2, Fig. 7.12",
            source_figure: "the old algorithm's heading oscillates (low amplitude, high frequency) in 750–1300 s and 1500–1800 s; the new one does not",
            measured: format!(
                "commanded-turn reversals (> 0.5°) in those windows: old {}, new {}; the map: g9 and r2 moved for this claim (ch7_cases.rs `ROBUST_SEARCH`, chosen on the noise seeds 101–106)",
                reversals(flight(2), "old", &OSC_WINDOWS),
                reversals(flight(2), "new", &OSC_WINDOWS)
            ),
            reproduced: rule("27"),
            cause: "",
            test: "ch7_cases::case_2_oscillation_measured",
        },
        fidelity::Claim {
            id: "28",
            source: "[Z] §7.2 case 3",
            source_figure: "target stopped in a free region: the new algorithm loiters inside the proximity circle, the old one cannot stay inside",
            measured: format!(
                "first stop (660–800 s), share of samples within r_p: new {:.2}, old {:.2}",
                inside_share(3, "new", STOP1),
                inside_share(3, "old", STOP1)
            ),
            reproduced: rule("28"),
            cause: "",
            test: "ch7_cases::case_3_stops_measured",
        },
        fidelity::Claim {
            id: "29",
            source: "[Z] §7.2 case 3",
            source_figure: "target stopped in a restricted area: the new algorithm loiters over the part of the proximity circle outside it; the old one circles the area and loses the target",
            measured: format!(
                "second stop (designed r4, 1.42 km north-east of the stop): share of the 1 km disk outside A3 {:.2}; within r_p (1400–1600 s): new {:.2}, old {:.2}; at 1600 s: new {:.1} km from the target (estimate error {:.0} m over the last 100 s), old {:.1} km ({:.0} m). Trace, {}",
                s2.outside,
                s2.new_in,
                s2.old_in,
                s2.new_end.0 / 1e3,
                s2.new_end.1,
                s2.old_end.0 / 1e3,
                s2.old_end.1,
                small_free_part_text()
            ),
            reproduced: rule("29"),
            cause: "the new UAV leaves the free part of the disk and follows r4's fr contour away (see the measured column's trace of the previous r4)",
            test: "ch7_cases::case_3_stops_measured, ch7_cases::case_3_small_free_part_traced",
        },
        fidelity::Claim {
            id: "30",
            source: "[Z] §7.1.2, §7.2",
            source_figure: "State 3 (and 7) rare because of the HDC; the HDC relaxes towards 180° as the target slows",
            measured: format!(
                "states 3/7 in {:.1} % of the new algorithm's updates (cases 1–3); mean ψ_HDC at the case-3 first stop {hdc:.1}°",
                share37 * 100.0
            ),
            reproduced: rule("30"),
            cause: "",
            test: "ch7_cases::state_3_is_rare_and_the_hdc_relaxes",
        },
        fidelity::Claim {
            id: "31",
            source: "[Z] §7.1.6",
            source_figure: "local-minimum averaging removes the oscillation of the command at local minima",
            measured: format!(
                "spec maps: {m31}; angle between u_min(k) and u_min(k+1) (7.32) at those updates (averaging on) {:.0}–{:.0}°, median {:.0}°; {}",
                ang[0],
                ang[ang.len() - 1],
                ang[ang.len() / 2],
                designed_minima_text()
            ),
            reproduced: ok31,
            cause: "no oscillation for the averaging to remove, on or off. (7.32)–(7.35) re-checked against §7.1.6 and implemented as written: (7.33) compares the directional derivatives along u_min(k) at r(k) and at r(k+1) = r(k) + V Ts u_min(k) (a minimum along the descent line within one step), (7.35) adds the unit vectors of ψ_min(k) and ψ_min(k+1) (u_min(k+1) the descent at r(k+1)) and replaces ψ_min for that update only. On the spec maps (7.33) holds at few updates and switching it off (`minimum-averaging off`) does not make reversals there more frequent. Where the narrated situation is made to occur (designed maps, ψ_min commanded in State 9 from inside A3, or in State 4 with α = 0 tracking a target stopped on a free minimum): at a point minimum the UAV cannot stop (Vmin 20 m/s) and turns at most ψmax = 30° per update (Table 7.2's 10°/s × 3 s, with the heading lag), so ψ_min's ≈ 180° flip past the minimum only saturates V_HC on the same side and the UAV loops through the minimum turning one way, averaging or not; in a valley the rate-limited descent meets the floor asymptotically and (7.33) never holds. Where (7.35) acts, the two unit vectors are nearly opposite (angles above), so ψ_min,avg is ill-conditioned (a point minimum met head-on: ±90° by rounding, `ch7_cases::minimum_averaging_is_ill_conditioned_at_a_point_minimum`). The source's oscillation needs a heading that can follow ψ_min's flips within one update, which its own limits do not allow",
            test: "ch7_cases::local_minimum_averaging_ablation_measured, ch7_cases::local_minimum_averaging_in_designed_minima_measured",
        },
        fidelity::Claim {
            id: "32",
            source: "[Z] §10.1",
            source_figure: "the commands are always feasible and the first-order responses follow them closely",
            measured: format!(
                "{bad} of {n_cmd} commands infeasible (cases 1–3, both algorithms); largest heading lag at an update's end {lag:.2}°"
            ),
            reproduced: rule("32"),
            cause: "",
            test: "ch7_cases::commands_feasible_and_followed",
        },
    ];
    // The rows of `SEED_IDS` are flown again at other sensor-noise seeds (`NOISE_SEEDS`).
    let rows = fidelity::judge_over_seeds(
        rows,
        &fidelity::SeedScan {
            ids: &SEED_IDS,
            counts: &seed_counts(),
            seeds: NOISE_SEEDS,
            own: "the specs' seeds",
            flights: "the three cases flown",
            fixed: "map",
            search: Some("`MAP_SEARCH`"),
            test: "ch7_cases::verdicts_over_noise_seeds_measured",
        },
    );
    fidelity::check_section(
        "ch7",
        "[Z] Ch. 7 — gradient search vs point search (specs/ch7-case1..3.mission)",
        &rows,
    );
}

/// The Ch. 7 gradient gains of the specs are §7.2's as the source prints them, K_e = 0.0004
/// included (Eq. 7.28 makes K_e dimensionless: e/Ts is already a speed), in all three specs.
#[test]
fn ch7_spec_gains_are_the_source_s() {
    for name in CASES {
        let p = spec_plan(name);
        let v = p.vehicles.iter().find(|v| v.name == "new").unwrap();
        let Guidance::Gradient(g) = &v.guidance else {
            panic!("gradient")
        };
        assert_eq!(g.tracker, ch7::ch7_params(), "{name}");
        assert!(spec_text(name).contains("K_e = 0.0004 as the source gives it"));
        assert!(
            g.local_minimum_averaging,
            "the specs fly the source's §7.1.6 averaging"
        );
    }
}

/// One map in all three Ch. 7 specs (their headers say so).
#[test]
fn the_three_ch7_specs_share_one_map() {
    let m1 = spec_plan(CASES[0]).map;
    for name in &CASES[1..] {
        assert_eq!(spec_plan(name).map, m1, "{name}");
    }
}

/// The claim-31 ablation from outside: `minimum-averaging off` in a spec's gradient guidance
/// reaches the Plan (and only that vehicle's), the default is the source's averaging, and a bad
/// value is an `unknown keyword` diagnostic at the value with the choices as hint.
#[test]
fn minimum_averaging_option_compiles_into_the_plan() {
    let text = spec_text("ch7-case1");
    let key = "      kd towards 10 away 60\n";
    assert_eq!(text.matches(key).count(), 1);
    let with = |v: &str| text.replace(key, &format!("{key}      minimum-averaging {v}\n"));
    let flag = |src: &str| {
        let p = sortie_compiler::compile(src).plan.expect("compiles");
        match &p
            .vehicles
            .iter()
            .find(|v| v.name == "new")
            .unwrap()
            .guidance
        {
            Guidance::Gradient(g) => g.local_minimum_averaging,
            _ => unreachable!(),
        }
    };
    assert!(flag(&text));
    assert!(flag(&with("on")));
    assert!(!flag(&with("off")));
    let bad = with("sometimes");
    let out = sortie_compiler::compile(&bad);
    assert!(out.plan.is_none());
    let d = out
        .diagnostics
        .iter()
        .find(|d| d.message.contains("minimum-averaging"))
        .expect("a diagnostic on the value");
    assert_eq!(&bad[d.span.start..d.span.end], "sometimes");
    assert!(
        d.hints.iter().any(|h| h.contains("on, off")),
        "{:?}",
        d.hints
    );
}

/// Claim 31 on the narrated situation (§7.1.6: "if the strategy keeps commanding ψ_min through
/// such a local minimum, the commanded heading may show an unnecessary oscillation"). ψ_min is
/// commanded as such in State 9 (ψ_des = ψ_min, V_HC). Designed, test-only (the source gives no
/// map for it, Z-14): the `ch7-case3` Plan's new UAV (Table 7.2 limits, Ts 3 s, averaging on or
/// off) starts at (−0.3, −0.5) km heading north at 144 km/h inside a restricted region, all
/// three look-ahead points in A3 (State 9); the target waits 5 km west. Two maps:
/// - valley: two Gaussians at (0, ±1.5 km), σ (1.5, 0.8) km; their floor y = 0 is a minimum
///   across (0.046 /km² at the origin, above fr up to |x| = 1.65 km), descending along ±x;
/// - bowl: four Gaussians at (±1, ±1) km, σ 0.8 km; a point minimum at the origin (0.21 /km²,
///   in A3, below the four saddles), which the UAV cannot leave by steepest descent.
fn valley_plan(averaging: bool, bowl: bool) -> Plan {
    use sortie_engine::plan::{
        MeanLaw, SigmaLaw, TargetMotion, Threat, ThreatKind, ThreatMap, TimedPoint,
    };
    let mut p = plan("ch7-case3", averaging);
    p.vehicles.retain(|v| v.name == "new");
    p.duration_s = VALLEY_T_S;
    let g = |name: &str, y: f64| Threat {
        name: name.into(),
        kind: ThreatKind::Gaussian {
            mean: MeanLaw::Fixed { at_m: [0.0, y] },
            sigma: SigmaLaw::Fixed {
                sigma_m: [1500.0, 800.0],
            },
            rotation_rad: 0.0,
        },
        active: None,
    };
    let gb = |name: &str, x: f64, y: f64| Threat {
        name: name.into(),
        kind: ThreatKind::Gaussian {
            mean: MeanLaw::Fixed { at_m: [x, y] },
            sigma: SigmaLaw::Fixed {
                sigma_m: [800.0, 800.0],
            },
            rotation_rad: 0.0,
        },
        active: None,
    };
    p.map = ThreatMap {
        fmax_per_m2: None,
        fr_per_m2: 0.025e-6,
        threats: if bowl {
            vec![
                gb("ne", 1000.0, 1000.0),
                gb("nw", -1000.0, 1000.0),
                gb("sw", -1000.0, -1000.0),
                gb("se", 1000.0, -1000.0),
            ]
        } else {
            vec![g("north", 1500.0), g("south", -1500.0)]
        },
        zones: vec![],
        collision: None,
    };
    let t = &mut p.targets[0];
    t.start_m = [-5000.0, 0.0];
    t.motion = TargetMotion::Waypoints {
        points: vec![TimedPoint {
            t_s: 0.0,
            at_m: [-5000.0, 0.0],
        }],
    };
    let v = &mut p.vehicles[0];
    v.start.at_m = [-300.0, -500.0];
    v.start.heading_rad = std::f64::consts::FRAC_PI_2;
    p
}

const VALLEY_T_S: f64 = 600.0;

#[derive(Debug)]
struct Valley {
    /// updates in State 9 (ψ_min commanded)
    state9: usize,
    /// of them, with (7.33) holding
    minima: usize,
    /// sign changes of Δψ_cmd (> 0.5°) between successive State-9 updates
    reversals: usize,
    /// first sample with f < fr (left the restricted region), s
    exit_s: Option<f64>,
    /// ∫ f dt up to the exit, km⁻² s
    exposure: f64,
    /// mean distance from the origin (the bowl's minimum) over the State-9 updates, m
    mean_r: f64,
}

fn valley(averaging: bool, bowl: bool) -> Valley {
    let p = valley_plan(averaging, bowl);
    let ptem = Ptem::new(&p.map);
    let f = fly(&p).expect("flyable");
    let u = traj(&f, "new");
    let d9: Vec<sortie_engine::DecisionRef<'_>> = u
        .decisions
        .iter()
        .take_while(|d| d.state == "state-9")
        .collect();
    let minima = d9
        .iter()
        .filter(|x| factor(x, "local_min").as_deref() == Some("yes"))
        .count();
    let turns: Vec<f64> = d9
        .windows(2)
        .map(|w| wrap_pi(w[1].heading_cmd_rad - w[0].heading_cmd_rad))
        .filter(|a| a.abs() > 0.5f64.to_radians())
        .collect();
    let reversals = turns.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    let fr = p.map.fr_per_m2;
    let mut exit_s = None;
    let mut exposure = 0.0;
    let mut prev_t = 0.0;
    for s in &u.samples {
        let v = ptem.snapshot(s.t_s).value([s.x_m, s.y_m]);
        if v < fr {
            exit_s = Some(s.t_s);
            break;
        }
        exposure += v * 1e6 * (s.t_s - prev_t);
        prev_t = s.t_s;
    }
    let rs: Vec<f64> = u
        .samples
        .iter()
        .filter(|s| d9.iter().any(|d| (d.t_s - s.t_s).abs() < 1e-6))
        .map(|s| s.x_m.hypot(s.y_m))
        .collect();
    let mean_r = rs.iter().sum::<f64>() / rs.len().max(1) as f64;
    Valley {
        mean_r,
        state9: d9.len(),
        minima,
        reversals,
        exit_s,
        exposure,
    }
}

/// The four designed flights: (valley on, valley off, bowl on, bowl off).
fn designed_minima() -> &'static [Valley; 4] {
    static V: OnceLock<[Valley; 4]> = OnceLock::new();
    V.get_or_init(|| {
        std::thread::scope(|sc| {
            let h: Vec<_> = [(true, false), (false, false), (true, true), (false, true)]
                .into_iter()
                .map(|(a, b)| sc.spawn(move || valley(a, b)))
                .collect();
            let mut it = h.into_iter().map(|h| h.join().unwrap());
            [(); 4].map(|_| it.next().unwrap())
        })
    })
}

fn designed_minima_text() -> String {
    let [von, voff, bon, boff] = designed_minima();
    let [fon, foff] = free_bowls();
    format!(
        "designed, the UAV starting in A3 in State 9 (ψ_min commanded): valley (two Gaussians, floor a minimum across): (7.33) at {} / {} of {} State-9 updates (on / off), Δψ_cmd reversals {} / {}, left A3 at {} / {} s; bowl (four Gaussians, point minimum in A3): (7.33) at {} / {} of {} updates, reversals {} / {}, mean distance from the minimum {:.0} / {:.0} m, exposure over {:.0} s {:.1} / {:.1}; free bowl (the stopped target on its minimum, State 4, ψ_min commanded at {} / {} of {} updates): (7.33) at {} / {} updates, reversals {} / {}",
        von.minima,
        voff.minima,
        von.state9,
        von.reversals,
        voff.reversals,
        von.exit_s.map_or("-".into(), |t| format!("{t:.0}")),
        voff.exit_s.map_or("-".into(), |t| format!("{t:.0}")),
        bon.minima,
        boff.minima,
        bon.state9,
        bon.reversals,
        boff.reversals,
        bon.mean_r,
        boff.mean_r,
        VALLEY_T_S,
        bon.exposure,
        boff.exposure,
        fon.3,
        foff.3,
        fon.1,
        fon.0,
        foff.0,
        fon.2,
        foff.2
    )
}

/// Claim 31 measured where the narrated situation occurs (the designed valley and bowl above):
/// in the bowls the UAV passes through the minimum every loop and (7.33) fires there, but the
/// commanded heading does not oscillate with the averaging off either: ψ_min flips by ≈ 180°
/// as the UAV passes the minimum, which the ψmax = 30° per update limit (10°/s × 3 s, Table 7.2)
/// turns into a sustained turn in one direction, a loop through the minimum; the averaging only
/// turns it one update earlier, and the loops differ little. In the valley the descent
/// meets the floor asymptotically and (7.33) never holds.
#[test]
fn local_minimum_averaging_in_designed_minima_measured() {
    let [von, voff, bon, boff] = designed_minima();
    eprintln!("{}", designed_minima_text());
    // The valley: the floor is reached without (7.33) and without oscillation, on and off.
    assert_eq!((von.minima, voff.minima), (0, 0), "{von:?} {voff:?}");
    assert!(
        von.reversals <= 3 && voff.reversals <= 3,
        "{von:?} {voff:?}"
    );
    assert!(von.exit_s.is_some() && voff.exit_s.is_some());
    // The bowl: the narrated situation occurs (a minimum ahead at more than one update in
    // ten, on and off), and in neither the command oscillates (reversals at under 5 % of the
    // State-9 updates, against one per update for an oscillation), off no more than on.
    for v in [bon, boff] {
        assert!(v.state9 >= 150 && v.minima * 10 > v.state9, "{v:?}");
        assert!(v.reversals * 20 < v.state9, "{v:?}");
    }
    assert!(boff.reversals <= bon.reversals, "{bon:?} {boff:?}");
    // The free bowl, tracking: the same, in State 4 with ψ_min commanded.
    for (lm, n, rev, a0) in *free_bowls() {
        assert!(a0 * 10 > n * 9 && lm * 10 > n, "{lm} {n} {rev} {a0}");
        assert!(rev * 20 < n, "{lm} {n} {rev} {a0}");
    }
    // The averaging changes the loops little: the same exposure to within 1 %.
    assert!(
        (bon.exposure / boff.exposure - 1.0).abs() < 0.01,
        "{bon:?} {boff:?}"
    );
}

/// Claims 24–25, case 2 over the slow wander (600 s to the end, the target at 10 m/s): the
/// target's and each UAV's mean PTEM (/km²), the target's share of that time with f below
/// 0.001 /km² (4 % of fr), and each UAV's mean distance to the target and share within r_p.
struct Wander {
    target_f: f64,
    target_low: f64,
    /// (mean f, mean distance m, share within r_p) for old, new
    uav: [(f64, f64, f64); 2],
}

fn case2_wander() -> Wander {
    let f = flight(2);
    let ptem = Ptem::new(&spec_plan(CASES[1]).map);
    let t = traj(f, "convoy");
    let rp = r_p(2);
    let at = |s: &sortie_engine::SampleRef<'_>| ptem.snapshot(s.t_s).value([s.x_m, s.y_m]) * 1e6;
    let ts: Vec<_> = t.samples.iter().filter(|s| s.t_s >= 600.0).collect();
    let tf: Vec<f64> = ts.iter().map(&at).collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let uav = ["old", "new"].map(|who| {
        let u = traj(f, who);
        let us: Vec<_> = u.samples.iter().filter(|s| s.t_s >= 600.0).collect();
        let uf: Vec<f64> = us.iter().map(&at).collect();
        let d: Vec<f64> = us
            .iter()
            .zip(&ts)
            .map(|(a, b)| (a.x_m - b.x_m).hypot(a.y_m - b.y_m))
            .collect();
        (mean(&uf), mean(&d), share(&d, |x| x <= rp))
    });
    Wander {
        target_f: mean(&tf),
        target_low: share(&tf, |x| x < 0.001),
        uav,
    }
}

fn case2_wander_text() -> String {
    let w = case2_wander();
    format!(
        "case 2 from 600 s (target at 10 m/s): target mean f {:.4} /km², below 0.001 /km² {:.0} % of the time; old / new mean f {:.4} / {:.4}, mean distance {:.0} / {:.0} m, within r_p {:.2} / {:.2}",
        w.target_f,
        w.target_low * 100.0,
        w.uav[0].0,
        w.uav[1].0,
        w.uav[0].1,
        w.uav[1].1,
        w.uav[0].2,
        w.uav[1].2
    )
}

/// Claims 24–25, case 2 measured (Table 7.3): over the slow wander the target itself is in
/// nearly threat-free PTEM half of the time; both UAVs are less exposed than the target, the
/// new one several times less; the old UAV is farther from the target on average (it falls
/// kilometres behind late in the wander) and outside r_p for longer.
#[test]
fn case_2_wander_measured() {
    let w = case2_wander();
    eprintln!("{}", case2_wander_text());
    assert!(w.target_low > 0.3, "{}", case2_wander_text());
    for (f, _, _) in w.uav {
        assert!(f < w.target_f, "{}", case2_wander_text());
    }
    // old, new: the new one less exposed, nearer and inside r_p for longer.
    assert!(w.uav[1].0 < 0.5 * w.uav[0].0, "{}", case2_wander_text());
    assert!(w.uav[0].1 > 2.0 * w.uav[1].1, "{}", case2_wander_text());
    assert!(w.uav[0].2 + 0.1 < w.uav[1].2, "{}", case2_wander_text());
}

/// The bowl scaled by 1.6 (Gaussians at (±1.6, ±1.6) km): its minimum at the origin is free
/// (0.018 /km², below fr; the saddles 0.067), and the target stands on it, so the UAV tracks in
/// State 4 inside D_p (r_p 1 km), deep enough for α = 0, i.e. commanding ψ_min (7.23–7.26).
fn free_bowl_plan(averaging: bool) -> Plan {
    use sortie_engine::plan::{TargetMotion, TimedPoint};
    let mut p = valley_plan(averaging, true);
    for t in &mut p.map.threats {
        if let sortie_engine::plan::ThreatKind::Gaussian {
            mean: sortie_engine::plan::MeanLaw::Fixed { at_m },
            ..
        } = &mut t.kind
        {
            at_m[0] *= 1.6;
            at_m[1] *= 1.6;
        }
    }
    let t = &mut p.targets[0];
    t.start_m = [0.0, 0.0];
    t.motion = TargetMotion::Waypoints {
        points: vec![TimedPoint {
            t_s: 0.0,
            at_m: [0.0, 0.0],
        }],
    };
    p
}

/// The free bowl flight: ((7.33) updates, updates, Δψ_cmd reversals, updates in State 4 with
/// α = 0, i.e. commanding ψ_temp = ψ_min).
fn free_bowl(averaging: bool) -> (usize, usize, usize, usize) {
    let f = fly(&free_bowl_plan(averaging)).expect("flyable");
    let d = &traj(&f, "new").decisions;
    let lm = d
        .iter()
        .filter(|x| factor(x, "local_min").as_deref() == Some("yes"))
        .count();
    let a0 = d
        .iter()
        .filter(|x| x.state == "state-4" && factor(x, "alpha").as_deref() == Some("0.000000"))
        .count();
    let rev = reversals(&f, "new", &[(0.0, f64::INFINITY)]);
    (lm, d.len(), rev, a0)
}

fn free_bowls() -> &'static [(usize, usize, usize, usize); 2] {
    static V: OnceLock<[(usize, usize, usize, usize); 2]> = OnceLock::new();
    V.get_or_init(|| [free_bowl(true), free_bowl(false)])
}

/// One update of [`case_1_speed_terms`]: (t, state, distance to the true target, true target
/// speed, V̂_t, V_UAV, e, K_s term, K_e term).
type SpeedTerms = (f64, String, f64, f64, f64, f64, f64, f64, f64);

/// Case 1's new UAV per update: the terms of (7.28) and the state, against the true target.
fn case_1_speed_terms() -> Vec<SpeedTerms> {
    let f = flight(1);
    let u = traj(f, "new");
    let t = traj(f, "convoy");
    let p = ch7::spec_params();
    let mut out = vec![];
    for d in &u.decisions {
        let Some(e) = factor(d, "e_m").and_then(|s| s.parse::<f64>().ok()) else {
            continue;
        };
        let v_des: f64 = factor(d, "V_des_mps").unwrap().parse().unwrap();
        let i = u
            .samples
            .iter()
            .position(|s| s.t_s >= d.t_s - 1e-6)
            .unwrap();
        let (su, st) = (&u.samples.at(i), &t.samples.at(i));
        let g = if d.state == "state-1" || d.state == "state-5" {
            2.0
        } else {
            1.0
        };
        let v_u = su.speed_mps;
        let ke_term = g * p.k_e * e / 3.0;
        let ks_term = v_des - v_u - ke_term;
        let v_hat = v_u + ks_term / (g * p.k_s);
        let dist = (su.x_m - st.x_m).hypot(su.y_m - st.y_m);
        out.push((
            d.t_s,
            d.state.to_string(),
            dist,
            st.speed_mps,
            v_hat,
            v_u,
            e,
            ks_term,
            ke_term,
        ));
    }
    out
}
