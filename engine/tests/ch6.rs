//! [Z] Ch. 6 point search guidance on the shipped specs (`specs/ch6-case1..5.mission`): one
//! measurement per claim of the chapter (reference claims 13–22), the parametric Tables 6.1–6.3
//! as small sweeps on case 1 (a few points each, every other parameter the spec's), the spec
//! headers' numbers re-measured, and the `ch6` section of `docs/fidelity.md`.
//!
//! TEL is the exposure ∫ f dt (f in /km², t in s, Z-4) over the flight, as `VehicleSummary`
//! reports it; the target's is `target_exposure` over the same flight. "Lost" is the true
//! target farther than the sensor range r_s (no measurement, Eq. 6.2), on the recorded samples.
//!
//! Test time (dev profile, optimised dependencies): every flight is flown once per binary, the
//! case flights and the sweep points in parallel threads.

#[path = "common/fidelity.rs"]
mod fidelity;
#[path = "common/specs.rs"]
mod specs;

use sortie_engine::plan::{Estimator, Guidance, Plan, per_km2_to_per_m2};
use sortie_engine::{Flight, fly};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::sync::OnceLock;

const CASES: [&str; 5] = [
    "ch6-case1",
    "ch6-case2",
    "ch6-case3",
    "ch6-case4",
    "ch6-case5",
];

fn spec(name: &str) -> Plan {
    let mut p = specs::spec_plan(name);
    p.rules.clear();
    p.checks.clear();
    p.expectations.clear();
    p
}

/// A variant of case 1: one parameter of the point search or the map changed.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
enum Variant {
    Rp(f64),
    Hdc(f64),
    Fr(f64),
    /// Case `usize` flown with the estimation period T_e (not given for Ch. 6; the specs use
    /// [`SPEC_T_E`]): the evidence for claims 13, 15 and 16 ([`TE_SCAN`]).
    Te(f64, usize),
    /// Controls for claims 15 and 16: case `usize` flown with another estimator than the
    /// source's §5.1 (the true target state, or the §5.2 position fit of Ch. 7 with window 50),
    /// every other parameter the spec's.
    Est(Control, usize),
    /// Alternative map `ALT_MAPS[usize]` (g1a–g1d replaced), flown as case 1 with one
    /// parameter changed or as another case: the evidence that each table's trend is the
    /// designed map's, and what it costs there (claims 13–22).
    Alt(usize, AltOf),
    /// A flight of the specs' scenario with another sensor-noise seed (the mission seed; the map
    /// and every parameter the specs'): the evidence that a verdict is the algorithm's on this
    /// map, not one noise realization's ([`NOISE_SEEDS`]).
    Seed(u64, Job),
}

/// One flight of the chapter's verdicts: case `i`, or case 1 with one parameter changed.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
enum Job {
    Case(usize),
    Rp(f64),
    Hdc(f64),
    Fr(f64),
}

impl Job {
    fn spec_name(self) -> &'static str {
        match self {
            Job::Case(i) => CASES[i - 1],
            _ => "ch6-case1",
        }
    }
}

/// The other sensor-noise seeds every verdict of claims 13–22 is flown again with. The map was
/// searched at the specs' own seeds (61–65, [`TE_SEARCH`]), so a claim that holds there may be
/// that noise realization's: a row is "reproduced" only if its rule holds at the specs' seeds
/// and at [`SEEDS_NEEDED`] or more of these.
const NOISE_SEEDS: std::ops::RangeInclusive<u64> = 1..=20;
/// Half of [`NOISE_SEEDS`].
const SEEDS_NEEDED: usize = fidelity::half_of(&NOISE_SEEDS);

/// What a [`Variant::Alt`] flight changes besides the map.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
enum AltOf {
    Case(usize),
    /// Case `usize` with the estimation period `f64` (s) instead of [`ALT_T_E`].
    CaseAt(usize, f64),
    Rp(f64),
    Hdc(f64),
    Fr(f64),
}

/// Alternative designs of case 1's restricted region, flown on the map and T_e = 3 s of the
/// search of [`ALT_SEARCH`] ([`ALT_G3`], [`ALT_T_E`]): the g1a–g1c blocks of every spec
/// replaced by 2–3 rotated Gaussians (`(name, which of Tables 6.1, 6.2, 6.3 hold on it, its
/// threats)`), the map kept at the source's 17 threat sources by [`ALT_FILLER`].
/// `TABLE_6_3_MAP` is the best design that search found for Table 6.3: on it claims 13, 14, 17,
/// 19 and 22 hold, cases 3–5 keep their targets and Table 6.3 shows the source's trend and
/// saturation, but Tables 6.1 and 6.2 differ. `PREVIOUS_MAP` is the specs' map before
/// [`TE_SEARCH`], the design of that search on which Tables 6.1 and 6.2 hold with the other
/// claims (`alternative_maps_measured`); at 3 s claims 15 and 16 fail on it (row 15's cause).
const ALT_MAPS: [(&str, [bool; 3], &str); 2] = [
    (
        "TABLE_6_3_MAP",
        [false, false, true],
        "    threat g1a gaussian {
      mean (13.55 km, -18.79 km)
      sigma (4.9 km, 1.72 km)
      rotation 9.2 deg
    }
    threat g1b gaussian {
      mean (18.17 km, -15.93 km)
      sigma (3.52 km, 5.81 km)
      rotation 40.0 deg
    }
",
    ),
    (
        "PREVIOUS_MAP",
        [true, true, false],
        "    threat g1a gaussian {
      mean (12.74 km, -15.77 km)
      sigma (4.98 km, 2.44 km)
      rotation 0.2 deg
    }
    threat g1b gaussian {
      mean (9.51 km, -9.93 km)
      sigma (4.08 km, 3.17 km)
      rotation 6.8 deg
    }
    threat g1c gaussian {
      mean (13.92 km, -13.0 km)
      sigma (3.65 km, 5.95 km)
      rotation 49.8 deg
    }
",
    ),
];

/// The index of `PREVIOUS_MAP` in [`ALT_MAPS`].
const PREVIOUS: usize = 1;

/// Threats far (> 40 km) from every track, added after g17 so that an alternative map with
/// fewer than four g1 threats still has 17.
const ALT_FILLER: [&str; 2] = [
    "    threat g9 gaussian {
      mean (50 km, 45 km)
      sigma (4 km, 3 km)
    }
",
    "    threat g10 gaussian {
      mean (-30 km, 50 km)
      sigma (3 km, 4 km)
    }
",
];

/// The record of the search that designed the specs' g1a–g1c and g3 at T_e = [`SPEC_T_E`]
/// (`tests/regressions/ch6_map_search.py` with `TE=9`).
const TE_SEARCH: &str = "search of 2026-12-25 at T_e = 9 s (tests/regressions/ch6_map_search.py, TE=9): two hill-climbs over g1a–g1c and g3 (the map before it as the start, steps of scale 1, then 0.3 from the best), 7,591 designs flown (5,822 + 1,769, 23 flights each: the five cases and Tables 6.1–6.3 at the source's columns, r_p 10 km, ψ* π/3), scored on claims 13–20 and 22 by this file's rules; 555 held claims 15 and 16 together, 10 held every one of claims 14–20 and 22 (7 of them with cases 3–5 keeping their targets and case 4 within r_s); none held claim 13 (wherever case 1's target was lost once and regained, the loss ended at 321 s or later) and 11 Table 6.3's saturation at fr 0.01 (2 of them with claims 15 and 16, neither with Table 6.1 or 6.2); a third climb from the adopted design scoring Table 6.3 as a claim (SAT=1, 1,847 designs) found none on which it held with the others; a fourth (COHERENT=1, seed 1, from the adopted design, 3,318 designs) added moves of the whole case-1 region (g1a–g1c translated together along and across case 1's track, or stretched along and across it) and scored claim 13 first: none held it (2,119 designs lost the target once and regained it, the loss ending at 279 s at the earliest and, where it began by 210 s, at 297 s or later), 14 held every one of claims 14–20 and 22, none of them with Table 6.3's saturation; a fifth (COHERENT=1 SAT=1, seed 2, from the adopted design, 3,123 designs) with the same moves scored Table 6.3 first (its pairs at the script's columns 0.0028–0.02 and the saturation at 0.01): none held it (55 saturated with a pair broken, 2 held 7 of its 8 points), 10 held every one of claims 14–20 and 22, none of them saturating, and none claim 13 (a single regained loss ended at 273 s at the earliest, at 300 s or later where it began by 210 s)";

/// The record of the search that designed the specs' g1a–g1c with every design scored over
/// noise seeds (`tests/regressions/ch6_robust_search.py`), after [`TE_SEARCH`] and
/// [`G3_DESIGN`].
const ROBUST_SEARCH: &str = "search of 2026-12-25 over g1a–g1c scored over noise seeds (tests/regressions/ch6_robust_search.py, seed 1, a hill-climb of 300 steps from the design of `TE_SEARCH`, g3 that of `G3_DESIGN`): each design flown with ch6_map_search.py's evaluation (T_e 9 s: the five cases, Tables 6.1–6.3 at the source's columns, r_p 10 km, ψ* π/3) at the specs' seeds and at the noise seeds 101–106 (disjoint from this file's judging seeds 1–20); gate: claims 14, 16, 17, 19 and 22 holding at the specs' seeds and at 4 or more of the 6; scored on the same robustness of Tables 6.1 and 6.2 (claims 18, 20) and claim 13. 301 designs flown, 173 passed the gate; Table 6.1 was robust on 35 of them, Table 6.2 (with the loss above π/4) on none (at 2 of 6 seeds at most), claim 13 at no seed of any design; the specs take the first design with Table 6.1 and claim 22 at 6 of 6 (step 208)";

/// The record of the design of the specs' g3 (after [`TE_SEARCH`], which had searched g3 with
/// g1a–g1c at the specs' seeds: claim 16 then held at 1 of 20 other noise seeds).
const G3_DESIGN: &str = "g3 designed from the narrative on 2026-12-25: centred on case 4's stop (661 s, (−13.23, −11.31) km by laws 6.24–6.25) with σ large enough that its restricted region holds the whole proximity circle (r_p 5 km), so that no point of the circle is outside it and the UAV rides the fr contour (Fig. 6.8 Case 3); four circular σ (2.4, 2.6, 2.8, 3.0 km, A_r radius 5.0–5.8 km) and the previous g3 flown at the specs' seeds and at the noise seeds 101–108 (disjoint from this file's judging seeds 1–20; tests/regressions/ch6_g3_seeds.py, 9 runs a design): claim 16 held at 9 of 9 with each circular g3 (3 of 9 with the previous), claim 22 at 7 / 7 / 0 / 0 of 9 (5 with the previous), claim 15 at 0 of 9 with each (3 with the previous); σ 2.6 km kept cases 3–5 tracking to the end and case 4 within r_s at 9 of 9 (σ 2.4: 7 and 8)";

/// The record of the search that found [`ALT_MAPS`] (`tests/regressions/ch6_map_search.py`,
/// test-only: it flies `sortie run` on every spec with the region replaced).
const ALT_SEARCH: &str = "this session's search, 2026-12-24: 3,221 designs flown in four hill-climbs (from the previous session's ridge and from 3-threat variants of it), each scored on claims 13, 14, 17, 19, 20's loss above π/4, 22 in every case, cases 3–5 not lost at the end, and the monotone pairs of Tables 6.1–6.3 at the source's full columns (19 flights a design; cases 1, 5 and 2 flown first as a gate); 632 passed the gate, 376 held all of claims 13, 14, 17, 19, 22 with cases 3–5 kept; of these, by the criteria of this file's rows, 130 held Tables 6.1 and 6.2 together, 41 Table 6.1 alone, 24 Table 6.2 alone, 3 Table 6.3 alone and none Table 6.3 with another table; on all 125 designs flown next to the specs' map, case 4's UAV drifts beyond r_s of the stopped target for a while (the previous session's ~1,000 designs did not score claim 22)";

/// Case 4's g3 and the estimation period of the map the alternative designs were searched on
/// (before [`TE_SEARCH`]): the alternatives are flown on that map.
const ALT_G3: &str = "    threat g3 gaussian {
      mean (-13 km, -11.5 km)
      sigma (2.5 km, 2.5 km)
    }
";
const ALT_T_E: f64 = 3.0;

/// `specs/NAME.mission` with its g1 threats (and filler) replaced by `ALT_MAPS[m]` (and
/// fillers), on the map the alternatives were searched on ([`ALT_G3`], [`ALT_T_E`]).
fn alt_plan(m: usize, name: &str) -> Plan {
    let mut text = specs::spec_text(name);
    let g3 = threat_block(&text, "g3").expect("g3");
    text.replace_range(g3, ALT_G3);
    // Drop the specs' g1 threats and filler, then put the alternative's in their place.
    for th in ["g1a", "g1b", "g1c", "g1d", "g9", "g10"] {
        if let Some(b) = threat_block(&text, th) {
            text.replace_range(b, if th == "g1a" { "@g1@" } else { "" });
        }
    }
    let g1 = ALT_MAPS[m].2;
    let mut text = text.replace("@g1@", g1);
    let n = g1.matches("gaussian {").count();
    let fill: String = ALT_FILLER[..4 - n].concat();
    let z = text.find("    zone nfz-north").expect("zones");
    text.insert_str(z, &fill);
    assert_eq!(text.matches("gaussian {").count(), 17);
    let mut p = sortie_compiler::compile(&text)
        .plan
        .expect("the alternative map compiles");
    p.rules.clear();
    p.checks.clear();
    p.expectations.clear();
    p.estimation_period_s = ALT_T_E;
    p
}

/// The byte range of threat `name`'s Gaussian block in a spec text, its closing line included.
fn threat_block(text: &str, name: &str) -> Option<std::ops::Range<usize>> {
    let a = text.find(&format!("    threat {name} gaussian {{"))?;
    let e = a + text[a..].find("    }\n").expect("end of block") + "    }\n".len();
    Some(a..e)
}

/// The estimator of a control flight ([`Variant::Est`]).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
enum Control {
    Truth,
    Position,
}

/// Sweep points: Table 6.1's r_p columns plus one beyond r_s (claim 19), Table 6.2's ψ* columns
/// plus one above π/4 (claim 20), Table 6.3 around its saturation point 0.01.
const RP_KM: [f64; 5] = [0.5, 3.0, 5.0, 8.0, 10.0];
const HDC: [f64; 5] = [PI / 3.0, PI / 6.0, PI / 12.0, PI / 18.0, PI / 36.0];
const FR: [f64; 3] = [0.005, 0.01, 0.02];
/// The specs' estimation period T_e. It is not given in Ch. 6 (§6.2.1: the estimation module's
/// update period "might be different" from the guidance's), and it is the one free parameter
/// of the (5.4) speed bias σ√π/T_e: the narrated Vmin flights of cases 3–5 need that bias
/// below Vmin = 50 m/s, i.e. T_e > σ√π/Vmin = 3.5 s. 9 s is the smallest multiple of the 3 s
/// step at which, on the map before [`TE_SEARCH`], case 3 kept its target (at 6 s it was lost
/// for good; `the_specs_estimation_period_is_the_first_step_multiple_keeping_case_3`); the map
/// was then searched at 9 s.
const SPEC_T_E: f64 = 9.0;
/// The other estimation periods the five cases are flown with (claims 13, 15, 16): 3 s is
/// Ch. 7's stated period (and the specs' before [`TE_SEARCH`]).
const TE_SCAN: [f64; 3] = [3.0, 6.0, 12.0];

/// The flights on each alternative map: cases 1–5, Table 6.1's r_p (and 10 km, claim 19),
/// Table 6.2's ψ* (and π/3), Table 6.3's fr.
const ALT_POINTS: [AltOf; 17] = [
    AltOf::Case(1),
    AltOf::Case(2),
    AltOf::Case(3),
    AltOf::Case(4),
    AltOf::Case(5),
    AltOf::Rp(0.5),
    AltOf::Rp(3.0),
    AltOf::Rp(5.0),
    AltOf::Rp(8.0),
    AltOf::Rp(10.0),
    AltOf::Hdc(PI / 3.0),
    AltOf::Hdc(PI / 6.0),
    AltOf::Hdc(PI / 12.0),
    AltOf::Hdc(PI / 36.0),
    AltOf::Fr(0.005),
    AltOf::Fr(0.01),
    AltOf::Fr(0.02),
];

fn variant_plan(v: Variant) -> Plan {
    if let Variant::Seed(seed, j) = v {
        let mut p = match j {
            Job::Case(i) => spec(CASES[i - 1]),
            Job::Rp(r) => variant_plan(Variant::Rp(r)),
            Job::Hdc(h) => variant_plan(Variant::Hdc(h)),
            Job::Fr(fr) => variant_plan(Variant::Fr(fr)),
        };
        p.seed = seed;
        return p;
    }
    if let Variant::Alt(m, r) = v {
        let mut p = match r {
            AltOf::Case(i) => return alt_plan(m, CASES[i - 1]),
            AltOf::CaseAt(i, te) => {
                let mut p = alt_plan(m, CASES[i - 1]);
                p.estimation_period_s = te;
                return p;
            }
            _ => alt_plan(m, "ch6-case1"),
        };
        match r {
            AltOf::Case(_) | AltOf::CaseAt(..) => unreachable!(),
            AltOf::Fr(fr) => p.map.fr_per_m2 = per_km2_to_per_m2(fr),
            AltOf::Rp(km) | AltOf::Hdc(km) => {
                let Guidance::PointSearch(g) = &mut p.vehicles[0].guidance else {
                    panic!("point search")
                };
                match r {
                    AltOf::Rp(_) => g.proximity_m = km * 1000.0,
                    _ => g.hdc_rad = km,
                }
            }
        }
        return p;
    }
    if let Variant::Te(te, case) = v {
        let mut p = spec(CASES[case - 1]);
        p.estimation_period_s = te;
        return p;
    }
    if let Variant::Est(c, case) = v {
        let mut p = spec(CASES[case - 1]);
        p.vehicles[0].estimator = match c {
            Control::Truth => Estimator::Truth,
            Control::Position => Estimator::Position { window: 50 },
        };
        return p;
    }
    let mut p = spec("ch6-case1");
    match v {
        Variant::Te(..) | Variant::Est(..) | Variant::Alt(..) | Variant::Seed(..) => {
            unreachable!()
        }
        Variant::Fr(fr) => p.map.fr_per_m2 = per_km2_to_per_m2(fr),
        Variant::Rp(_) | Variant::Hdc(_) => {
            let Guidance::PointSearch(g) = &mut p.vehicles[0].guidance else {
                panic!("point search")
            };
            match v {
                Variant::Rp(km) => g.proximity_m = km * 1000.0,
                Variant::Hdc(a) => g.hdc_rad = a,
                _ => unreachable!(),
            }
        }
    }
    p
}

/// What one flight measured.
#[derive(Debug, Clone)]
struct Out {
    tel: f64,
    target_tel: f64,
    length_km: f64,
    target_length_km: f64,
    /// Intervals with the true target beyond r_s, on the recorded samples.
    lost: Vec<(f64, f64)>,
    /// Whether the target is beyond r_s at the end of the flight.
    lost_at_end: bool,
    /// Over the first interval of `lost`: the path flown by the UAV and by the target (km).
    first_loss_path_km: (f64, f64),
    /// For each interval of `lost`: the target's largest f / fr in it (≥ 1: the target is in a
    /// restricted area while it is lost).
    lost_target_f: Vec<f64>,
    r_s: f64,
    r_p: f64,
    /// The largest f / fr on the UAV's samples and the time spent at f ≥ fr.
    max_f_over_fr: f64,
    a3_s: f64,
    /// Speed statistics over [from, end] with `from` the case's stop (or slow-down) time.
    at_vmin_share: f64,
    in_circle_share: f64,
    /// Updates commanding Vmax (± 1e-6) before the stop.
    vmax_cmds_before: usize,
    /// Distance to the target over [from, end]: largest and mean.
    worst_dist_m: f64,
    /// Over [from, end]: the share of samples with the UAV within 2 km of the fr contour of the
    /// threat the target stopped in (f between 0.5 fr and fr).
    near_contour_share: f64,
    /// Over [from, end]: the share of samples with the true target in a restricted area
    /// (f ≥ fr), and the UAV's share inside r_p over the other samples (target outside A_r).
    target_in_ar_share: f64,
    in_circle_share_target_free: f64,
    /// Updates whose command broke ψmax or [Vmin, Vmax].
    bad_cmds: usize,
    n_cmds: usize,
    /// Decision-tree cases used, with counts.
    cases: BTreeMap<String, usize>,
    /// Mean estimated target speed V̂_t over the updates in [from, end] (the `v_est_mps` factor).
    mean_v_est_after: f64,
    /// Time on the fr contour (samples with f ≥ 0.95 fr) and the exposure ∫ f dt gathered
    /// there (rectangle rule on the recorded samples, the same unit as `tel`).
    contour_s: f64,
    contour_tel: f64,
    /// Distance between the UAV's target estimate and the true target at the last sample.
    est_err_end_m: f64,
    /// The first update from 100 s on that takes Case 3 (low risk, no remaining point in the
    /// circle: riding the fr contour).
    first_case_3_s: Option<f64>,
}

/// When the narrated behaviour starts: case 3 slows to 108 km/h by 345 s; cases 4 and 5 stop at
/// ≈ 661 s (law 6.24).
fn from_s(name: &str) -> f64 {
    match name {
        "ch6-case3" => 345.0,
        "ch6-case4" | "ch6-case5" => 661.0,
        _ => 0.0,
    }
}

fn measure(p: &Plan, f: &Flight, from: f64) -> Out {
    let v = &p.vehicles[0];
    let Guidance::PointSearch(g) = &v.guidance else {
        panic!("point search")
    };
    let r_s = v.sensor.as_ref().expect("sensor").range_m;
    let r_p = g.proximity_m;
    let fr = p.map.fr_per_m2 * 1e6;
    let tr = f.trajectory(&v.name).unwrap();
    let tg = f.trajectory(&p.targets[0].name).unwrap();
    let s = f.summaries.iter().find(|s| s.name == v.name).unwrap();
    let mut lost = vec![];
    let mut open: Option<f64> = None;
    let mut o = Out {
        tel: s.exposure,
        target_tel: s.target_exposure.expect("tracks"),
        length_km: s.length_m / 1e3,
        target_length_km: 0.0,
        lost: vec![],
        lost_at_end: false,
        first_loss_path_km: (0.0, 0.0),
        lost_target_f: vec![],
        r_s,
        r_p,
        max_f_over_fr: 0.0,
        a3_s: 0.0,
        at_vmin_share: 0.0,
        in_circle_share: 0.0,
        vmax_cmds_before: 0,
        worst_dist_m: 0.0,
        near_contour_share: 0.0,
        target_in_ar_share: 0.0,
        in_circle_share_target_free: 0.0,
        bad_cmds: 0,
        n_cmds: tr.decisions.len(),
        cases: BTreeMap::new(),
        mean_v_est_after: 0.0,
        contour_s: 0.0,
        contour_tel: 0.0,
        est_err_end_m: f64::NAN,
        first_case_3_s: None,
    };
    let (mut n_after, mut vmin, mut inside, mut near) = (0.0, 0.0, 0.0, 0.0);
    let (mut n_target_ar, mut n_free, mut inside_free) = (0.0, 0.0_f64, 0.0);
    let n = tr.samples.len();
    for (i, (a, b)) in tr.samples.iter().zip(&tg.samples).enumerate() {
        assert_eq!(a.t_s, b.t_s);
        if i > 0 {
            let q = &tg.samples.at(i - 1);
            o.target_length_km += (b.x_m - q.x_m).hypot(b.y_m - q.y_m) / 1e3;
        }
        let d = (a.x_m - b.x_m).hypot(a.y_m - b.y_m);
        let f_rel = a.ptem_per_km2 / fr;
        o.max_f_over_fr = o.max_f_over_fr.max(f_rel);
        if f_rel >= 1.0 && i + 1 < n {
            o.a3_s += tr.samples.at(i + 1).t_s - a.t_s;
        }
        if f_rel >= 0.95 && i + 1 < n {
            let dt = tr.samples.at(i + 1).t_s - a.t_s;
            o.contour_s += dt;
            o.contour_tel += a.ptem_per_km2 * dt;
        }
        match (d > r_s, open) {
            (true, None) => open = Some(a.t_s),
            (false, Some(t0)) => {
                lost.push((t0, a.t_s));
                open = None;
            }
            _ => {}
        }
        if a.t_s >= from {
            n_after += 1.0;
            if (a.speed_mps - v.limits.speed_min_mps).abs() < 0.5 {
                vmin += 1.0;
            }
            if d <= r_p {
                inside += 1.0;
            }
            if (0.5..=1.0).contains(&f_rel) {
                near += 1.0;
            }
            if b.ptem_per_km2 >= fr {
                n_target_ar += 1.0;
            } else {
                n_free += 1.0;
                inside_free += f64::from(u8::from(d <= r_p));
            }
            o.worst_dist_m = o.worst_dist_m.max(d);
        }
    }
    if let Some(t0) = open {
        lost.push((t0, tr.samples.at(n - 1).t_s));
        o.lost_at_end = true;
    }
    o.lost_target_f = lost
        .iter()
        .map(|&(a, b)| {
            tg.samples
                .iter()
                .filter(|s| s.t_s >= a && s.t_s <= b)
                .map(|s| s.ptem_per_km2 / fr)
                .fold(0.0, f64::max)
        })
        .collect();
    if let Some(&(t0, t1)) = lost.first() {
        for i in 1..n {
            let (a0, a1) = (tr.samples.at(i - 1), tr.samples.at(i));
            if a0.t_s >= t0 && a1.t_s <= t1 {
                let (b0, b1) = (tg.samples.at(i - 1), tg.samples.at(i));
                o.first_loss_path_km.0 += (a1.x_m - a0.x_m).hypot(a1.y_m - a0.y_m) / 1e3;
                o.first_loss_path_km.1 += (b1.x_m - b0.x_m).hypot(b1.y_m - b0.y_m) / 1e3;
            }
        }
    }
    o.lost = lost;
    if let (Some(a), Some(b)) = (tr.samples.last(), tg.samples.last())
        && let (Some(x), Some(y)) = (a.target_est_x_m, a.target_est_y_m)
    {
        o.est_err_end_m = (x - b.x_m).hypot(y - b.y_m);
    }
    o.at_vmin_share = vmin / n_after;
    o.in_circle_share = inside / n_after;
    o.near_contour_share = near / n_after;
    o.target_in_ar_share = n_target_ar / n_after;
    o.in_circle_share_target_free = inside_free / n_free.max(1.0);
    let psi_max = v.limits.turn_rate_radps * p.step_s;
    let v_est: Vec<f64> = tr
        .decisions
        .iter()
        .filter(|d| d.t_s >= from)
        .filter_map(|d| {
            d.factors
                .iter()
                .find(|(k, _)| *k == "v_est_mps")?
                .1
                .parse()
                .ok()
        })
        .collect();
    o.mean_v_est_after = v_est.iter().sum::<f64>() / v_est.len().max(1) as f64;
    o.first_case_3_s = tr
        .decisions
        .iter()
        .find(|d| d.t_s >= 100.0 && d.state == "case-3")
        .map(|d| d.t_s);
    for d in &tr.decisions {
        *o.cases.entry(d.state.to_string()).or_default() += 1;
        if d.t_s < from && (d.speed_cmd_mps - v.limits.speed_max_mps).abs() < 1e-6 {
            o.vmax_cmds_before += 1;
        }
        let before = tr
            .samples
            .iter()
            .rev()
            .find(|s| s.t_s <= d.t_s + 1e-9)
            .unwrap();
        let turn = sortie_engine::vehicle::wrap_pi(d.heading_cmd_rad - before.heading_rad).abs();
        if turn > psi_max + 1e-6
            || d.speed_cmd_mps < v.limits.speed_min_mps - 1e-9
            || d.speed_cmd_mps > v.limits.speed_max_mps + 1e-9
        {
            o.bad_cmds += 1;
        }
    }
    o
}

struct All {
    cases: Vec<Out>,
    sweep: Vec<(Variant, Out)>,
}

fn all() -> &'static All {
    static A: OnceLock<All> = OnceLock::new();
    A.get_or_init(|| {
        let mut jobs: Vec<(Option<Variant>, &str)> = CASES.iter().map(|c| (None, *c)).collect();
        for r in RP_KM {
            jobs.push((Some(Variant::Rp(r)), "ch6-case1"));
        }
        for h in HDC {
            jobs.push((Some(Variant::Hdc(h)), "ch6-case1"));
        }
        for fr in FR {
            jobs.push((Some(Variant::Fr(fr)), "ch6-case1"));
        }
        for te in TE_SCAN {
            for i in 1..=5 {
                jobs.push((Some(Variant::Te(te, i)), CASES[i - 1]));
            }
        }
        for i in 3..=5 {
            for c in [Control::Truth, Control::Position] {
                jobs.push((Some(Variant::Est(c, i)), CASES[i - 1]));
            }
        }
        for m in 0..ALT_MAPS.len() {
            for r in ALT_POINTS {
                let name = match r {
                    AltOf::Case(i) | AltOf::CaseAt(i, _) => CASES[i - 1],
                    _ => "ch6-case1",
                };
                jobs.push((Some(Variant::Alt(m, r)), name));
            }
        }
        for te in [6.0, SPEC_T_E] {
            jobs.push((Some(Variant::Alt(PREVIOUS, AltOf::CaseAt(3, te))), CASES[2]));
        }
        for seed in NOISE_SEEDS {
            for j in seed_jobs() {
                jobs.push((Some(Variant::Seed(seed, j)), j.spec_name()));
            }
        }
        let outs: Vec<(Option<Variant>, Out)> = std::thread::scope(|sc| {
            let hs: Vec<_> = jobs
                .iter()
                .map(|&(v, name)| {
                    sc.spawn(move || {
                        let p = match v {
                            None => spec(name),
                            Some(v) => variant_plan(v),
                        };
                        let f = fly(&p).expect("flyable");
                        (v, measure(&p, &f, from_s(name)))
                    })
                })
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let mut cases = vec![];
        let mut sweep = vec![];
        for (v, o) in outs {
            match v {
                None => cases.push(o),
                Some(v) => sweep.push((v, o)),
            }
        }
        All { cases, sweep }
    })
}

/// Case `i` of the five flown with estimation period `te`: the spec's flight at [`SPEC_T_E`].
fn case_at(te: f64, i: usize) -> &'static Out {
    if te == SPEC_T_E {
        case(i)
    } else {
        point(Variant::Te(te, i))
    }
}

/// Which of the case claims 13, 14, 15, 16 and 22 hold with estimation period `te`, by the
/// verdict rules of their rows.
fn case_claims_at(te: f64) -> [bool; 5] {
    let c = |i| case_at(te, i);
    [
        holds_13(c(1)),
        holds_14(c(2)),
        holds_15(c(3), c(5)),
        holds_16(c(4)),
        (1..=5).all(|i| holds_22(c(i))),
    ]
}

/// The measured text of the T_e scan (rows 15 and 16).
fn te_scan_text() -> String {
    TE_SCAN
        .iter()
        .map(|&te| {
            let c = |i| case_at(te, i);
            let h = case_claims_at(te);
            let held: Vec<&str> = ["13", "14", "15", "16", "22"]
                .iter()
                .zip(h)
                .filter(|(_, ok)| *ok)
                .map(|(id, _)| *id)
                .collect();
            format!(
                "T_e {te} s: holding {} of 13, 14, 15, 16, 22 (case 1 lost {}; case 3 at Vmin {:.0} %, inside r_p {:.0} %, lost at the end: {}; case 5 {:.0} %, {:.0} %; case 4 at Vmin {:.0} %, near the contour {:.0} %; case 5 TEL {} vs the target's {})",
                if held.is_empty() { "none".to_string() } else { held.join(", ") },
                spans(c(1)),
                c(3).at_vmin_share * 100.0,
                c(3).in_circle_share * 100.0,
                c(3).lost_at_end,
                c(5).at_vmin_share * 100.0,
                c(5).in_circle_share * 100.0,
                c(4).at_vmin_share * 100.0,
                c(4).near_contour_share * 100.0,
                r4(c(5).tel),
                r4(c(5).target_tel)
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn control(c: Control, i: usize) -> &'static Out {
    point(Variant::Est(c, i))
}

fn case(i: usize) -> &'static Out {
    &all().cases[i - 1]
}

fn point(v: Variant) -> &'static Out {
    &all()
        .sweep
        .iter()
        .find(|(w, _)| *w == v)
        .expect("sweep point")
        .1
}

fn spans(o: &Out) -> String {
    if o.lost.is_empty() {
        return "never".into();
    }
    o.lost
        .iter()
        .map(|(a, b)| format!("{a:.0}–{b:.0} s"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn r4(x: f64) -> String {
    format!("{x:.4}")
}

/// The PTEM of the plan's map at `r` (m), in /km², written here from Eq. 3.10/3.12 (a sum of
/// bivariate normal pdfs, σ along the threat's own axes rotated by its angle), not through the
/// engine; the Ch. 6 map has fixed Gaussians only.
fn ptem_km2(p: &Plan, r: [f64; 2]) -> f64 {
    use sortie_engine::plan::{MeanLaw, SigmaLaw, ThreatKind};
    p.map
        .threats
        .iter()
        .map(|th| match &th.kind {
            ThreatKind::Gaussian {
                mean: MeanLaw::Fixed { at_m },
                sigma: SigmaLaw::Fixed { sigma_m },
                rotation_rad,
            } => {
                let (dx, dy) = ((r[0] - at_m[0]) / 1e3, (r[1] - at_m[1]) / 1e3);
                let (s, c) = rotation_rad.sin_cos();
                let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
                let (sx, sy) = (sigma_m[0] / 1e3, sigma_m[1] / 1e3);
                (-0.5 * ((u / sx).powi(2) + (v / sy).powi(2))).exp() / (2.0 * PI * sx * sy)
            }
            k => panic!("the Ch. 6 map has fixed Gaussians only: {k:?}"),
        })
        .sum()
}

/// Table 6.3's saturation point on this map, by brute force: the lowest f inside the
/// proximity circle (radius r_p about the true target, a 200 m grid over the disk) at each
/// recorded target sample of case 1, and the largest of these over the flight, with its time.
/// A UAV that keeps within r_p must meet at least this f at that time, so fr binds (and TEL
/// cannot saturate) for every fr below it.
fn saturation_threshold() -> (f64, f64) {
    static S: OnceLock<(f64, f64)> = OnceLock::new();
    *S.get_or_init(|| {
        let p = spec("ch6-case1");
        let f = fly(&p).expect("flyable");
        let Guidance::PointSearch(g) = &p.vehicles[0].guidance else {
            panic!("point search")
        };
        let r_p = g.proximity_m;
        let tg = f.trajectory(&p.targets[0].name).unwrap();
        let h = 200.0;
        let n = (r_p / h) as i64;
        let mut best = (0.0, 0.0);
        for s in &tg.samples {
            let mut lo = f64::INFINITY;
            for i in -n..=n {
                for j in -n..=n {
                    let (dx, dy) = (i as f64 * h, j as f64 * h);
                    if dx.hypot(dy) <= r_p {
                        lo = lo.min(ptem_km2(&p, [s.x_m + dx, s.y_m + dy]));
                    }
                }
            }
            if lo > best.0 {
                best = (lo, s.t_s);
            }
        }
        best
    })
}

// ------------------------------------------------------------------------------ the claims

/// Claim 13 (case 1): the target is lost while it crosses a restricted area (source 180–240 s)
/// and regained by following the prediction. The verdict's rule: one loss, starting and ending
/// within 30 s of the source's, with the target in A3 during it.
/// Measured at T_e = 9 s: one loss while the target is in A3, regained and kept to the end, but
/// it ends about 130 s late: the UAV rides the region's contour (a longer path than the
/// target's across it) at about the target's own speed, and no design of [`TE_SEARCH`] held
/// the window (a loss begun by 210 s ended at 297 s or later; the 321 s of the assertion is the
/// first two climbs' earliest end). At T_e = 3 s on the map searched then the loss ended in the
/// window.
#[test]
fn case_1_lost_crossing_the_restricted_area_and_regained() {
    let o = case(1);
    let (a, b) = o.first_loss_path_km;
    let (t0, t1) = o.lost[0];
    eprintln!(
        "case 1: lost {}; loss path UAV {a:.2} km, target {b:.2} km over {:.0} s; {:?}",
        spans(o),
        t1 - t0,
        o.cases
    );
    assert!(!case_1_reproduced(), "lost {}", spans(o));
    assert!(o.lost.len() == 1 && !o.lost_at_end && o.lost_target_f[0] >= 1.0);
    assert!(t0 > 240.0 && t1 > 321.0, "lost {}", spans(o));
    assert!(a > b, "{a} vs {b}");
    // The (5.4) mean at the target's speed over the loss: about 1 m/s above it at 9 s, about 10
    // at 3 s; at 3 s this map's loss also ends outside the window.
    let v = loss_speed();
    assert!(speed_measurement_mean(v, SPEC_T_E) - v < 2.0);
    assert!(speed_measurement_mean(v, 3.0) - v > 8.0);
    assert!(!holds_13(case_at(3.0, 1)), "{}", spans(case_at(3.0, 1)));
}

/// The target's mean speed over case 1's loss (m/s).
fn loss_speed() -> f64 {
    let o = case(1);
    o.first_loss_path_km.1 * 1e3 / (o.lost[0].1 - o.lost[0].0)
}

fn case_1_reproduced() -> bool {
    holds_13(case(1))
}

fn holds_13(o: &Out) -> bool {
    o.lost.len() == 1
        && !o.lost_at_end
        && (150.0..=210.0).contains(&o.lost[0].0)
        && (210.0..=270.0).contains(&o.lost[0].1)
        && o.lost_target_f[0] >= 1.0
}

/// Claim 14 (case 2): lost permanently while the UAV avoids a larger threat region. Reproduced:
/// the loss starts while the target is in A3 and lasts to the end of the flight.
#[test]
fn case_2_lost_for_good() {
    let o = case(2);
    eprintln!("case 2: lost {} (at end {})", spans(o), o.lost_at_end);
    assert!(case_2_reproduced(), "lost {}", spans(o));
    assert!(o.max_f_over_fr < 1.05);
}

fn case_2_reproduced() -> bool {
    holds_14(case(2))
}

fn holds_14(o: &Out) -> bool {
    o.lost_at_end && o.lost_target_f.last().is_some_and(|&f| f >= 1.0)
}

/// Claim 15 (cases 3 and 5): slower target → the UAV at Vmin inside the proximity circle. At
/// the specs' T_e = 9 s ([`SPEC_T_E`]) both fly at Vmin; case 3 is not inside r_p most of its
/// slow phase, its target crossing the g3 designed for claim 16 ([`G3_DESIGN`]; the true
/// state does no better), and case 5 is inside ≥ 80 % at some noise seeds only (row 15). At
/// 3 s (Ch. 7's period) the same specs fly above Vmin: the §5.1 speed estimate is the mean of
/// the (5.4) measurement, above Vmin there (the cause,
/// `speed_measurement_bias_of_a_stopped_target`).
#[test]
fn slow_target_loiter_measured() {
    for te in [SPEC_T_E, 3.0] {
        for i in [3, 5] {
            let o = case_at(te, i);
            eprintln!(
                "T_e {te} s, case {i}: Vmin share {:.2}, in circle {:.2}, V̂_t {:.1} (mean of (5.4) at 30 / 0 m/s {:.1} / {:.1})",
                o.at_vmin_share,
                o.in_circle_share,
                o.mean_v_est_after,
                speed_measurement_mean(30.0, te),
                speed_measurement_mean(0.0, te)
            );
        }
    }
    assert!(!holds_15(case(3), case(5)));
    // The Vmin half holds in both cases; case 3's target is in g3's restricted region over
    // half of its slow phase and the UAV, kept outside A_r, is inside r_p less than the rule's
    // 80 %, with the true state too (the map, not the estimator), and also while the target is
    // outside A_r.
    for i in [3, 5] {
        assert!(case(i).at_vmin_share > 0.9, "case {i}");
    }
    let (c3, t3) = (case(3), control(Control::Truth, 3));
    assert!(c3.target_in_ar_share > 0.5, "{}", c3.target_in_ar_share);
    assert!(c3.in_circle_share < 0.8 && t3.in_circle_share < 0.8);
    assert!(c3.in_circle_share_target_free < 0.8);
    for i in [3, 5] {
        assert!(case(i).mean_v_est_after < 0.8 * 50.0, "case {i}");
        // At 3 s: not at Vmin, V̂_t above it.
        let o = case_at(3.0, i);
        assert!(o.at_vmin_share < 0.1, "case {i}");
        assert!(
            o.mean_v_est_after > 55.0,
            "case {i}: V̂ {}",
            o.mean_v_est_after
        );
    }
    // At 3 s V̂_t is the analytic mean of the (5.4) measurement (oracle: the Rice mean,
    // integrated here): within 10 % for the 30 m/s target of case 3 (measured 8 % below it),
    // within 12 % for the stopped target of case 5 (the fit over the whole history still
    // carries part of the slow-down).
    let (b3, b0) = (
        speed_measurement_mean(30.0, 3.0),
        speed_measurement_mean(0.0, 3.0),
    );
    assert!((case_at(3.0, 3).mean_v_est_after - b3).abs() < 0.1 * b3);
    assert!((case_at(3.0, 5).mean_v_est_after - b0).abs() < 0.12 * b0);
    // Claim 15 at none of the other periods scanned (3, 6 and 12 s); claim 16 at 6 and 12 s
    // (above Vmin at 3 s).
    for te in TE_SCAN {
        let h = case_claims_at(te);
        assert!(!h[2], "T_e {te}: {h:?}");
        assert_eq!(h[3], te > 3.0, "T_e {te}: {h:?}");
    }
    // Controls: the same cases with an unbiased speed estimate, every other parameter the
    // spec's. With the true target state both fly at Vmin, and case 5 (no region near) stays
    // inside the circle.
    for i in [3, 5] {
        assert!(control(Control::Truth, i).at_vmin_share > 0.9, "case {i}");
    }
    assert!(control(Control::Truth, 5).in_circle_share > 0.8);
}

fn holds_15(case_3: &Out, case_5: &Out) -> bool {
    [case_3, case_5]
        .iter()
        .all(|o| o.at_vmin_share > 0.8 && o.in_circle_share > 0.8)
}

fn holds_16(o: &Out) -> bool {
    o.at_vmin_share > 0.8 && o.near_contour_share > 0.5
}

fn holds_22(o: &Out) -> bool {
    o.tel < 0.5 * o.target_tel
}

/// E|Δr̃|/T_e of the (5.4) speed measurement for a target moving at `v` (m/s) between two
/// measurements T_e = `te` s apart, each with σ = 100 m per axis: Δr̃ = (v T_e + X, Y) with X, Y
/// independent N(0, 2σ²) (the Rice mean), by a midpoint rule over ±7 standard deviations.
fn speed_measurement_mean(v: f64, te: f64) -> f64 {
    let sigma = 100.0;
    let s = 2f64.sqrt() * sigma;
    let n = 700;
    let h = 14.0 * s / n as f64;
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..n {
        let x = -7.0 * s + (i as f64 + 0.5) * h;
        for j in 0..n {
            let y = -7.0 * s + (j as f64 + 0.5) * h;
            let w = (-(x * x + y * y) / (2.0 * s * s)).exp();
            num += w * (v * te + x).hypot(y);
            den += w;
        }
    }
    num / den / te
}

/// The cause of claims 15–16 on its own: the mean of the (5.4) speed measurement of a stopped
/// target is σ√π/T_e (the mean of a Rayleigh variable of scale √2 σ, over T_e), checked by a
/// Monte Carlo of (5.4) written here from the equation, not through the estimator; and the
/// quadratic least-squares fit (5.8) that the source applies to those samples keeps that mean.
#[test]
fn speed_measurement_bias_of_a_stopped_target() {
    let (sigma, te) = (100.0, 3.0);
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = || {
        // splitmix64
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut gauss = || {
        // Box–Muller
        let (u, v) = (uniform().max(1e-300), uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    };
    let n = 20_000;
    let mut sum = 0.0;
    for _ in 0..n {
        // (5.4) on two consecutive noisy measurements of a target that does not move.
        let (dx, dy) = (sigma * (gauss() - gauss()), sigma * (gauss() - gauss()));
        sum += dx.hypot(dy) / te;
    }
    let mean = sum / n as f64;
    let analytic = sigma * PI.sqrt() / te;
    assert!(
        (mean - analytic).abs() < 0.02 * analytic,
        "{mean} vs {analytic}"
    );
    assert!(analytic > 50.0, "above Vmin = 50 m/s at T_e = 3 s");
    assert!(sigma * PI.sqrt() / 6.0 < 50.0, "below Vmin at T_e = 6 s");

    // The source's filter keeps the bias: the least-squares quadratic (5.8) of the (5.4) samples
    // is linear in them, so its value at the last sample has their mean. Monte Carlo of 400
    // stopped-target runs of 60 samples each, the fit solved here from its normal equations.
    let (runs, np) = (400, 60);
    let mut end_sum = 0.0;
    for _ in 0..runs {
        let pos: Vec<(f64, f64)> = (0..=np)
            .map(|_| (sigma * gauss(), sigma * gauss()))
            .collect();
        // Centred, scaled time (the same fit as absolute kT_e, better conditioned).
        let tau = |k: usize| (k as f64 - np as f64 / 2.0) / np as f64;
        let (mut a, mut b) = ([[0.0; 3]; 3], [0.0; 3]);
        for k in 1..=np {
            let v = (pos[k].0 - pos[k - 1].0).hypot(pos[k].1 - pos[k - 1].1) / te; // (5.4)
            let h = [1.0, tau(k), tau(k) * tau(k)];
            for ((row, bi), hi) in a.iter_mut().zip(b.iter_mut()).zip(h) {
                *bi += hi * v;
                for (aij, hj) in row.iter_mut().zip(h) {
                    *aij += hi * hj;
                }
            }
        }
        let c = solve3(a, b);
        let t = tau(np);
        end_sum += c[0] + c[1] * t + c[2] * t * t; // (5.13) at the last sample
    }
    let end_mean = end_sum / runs as f64;
    assert!(
        (end_mean - analytic).abs() < 0.05 * analytic,
        "fitted {end_mean} vs {analytic}"
    );
}

/// Gaussian elimination with partial pivoting for a 3×3 system.
#[allow(clippy::needless_range_loop)] // the elimination reads best with the textbook's indices
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for c in 0..3 {
        let p = (c..3)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let m = a[r][c] / a[c][c];
            for k in c..3 {
                a[r][k] -= m * a[c][k];
            }
            b[r] -= m * b[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        x[r] = (b[r] - (r + 1..3).map(|k| a[r][k] * x[k]).sum::<f64>()) / a[r][r];
    }
    x
}

/// Claim 17: every command within ψmax and [Vmin, Vmax]; fr violations short and small.
#[test]
fn commands_respect_the_constraints() {
    for i in 1..=5 {
        let o = case(i);
        assert_eq!(o.bad_cmds, 0, "case {i}");
        assert!(
            o.max_f_over_fr < 1.05,
            "case {i}: {:.3} fr",
            o.max_f_over_fr
        );
    }
}

/// Claim 22: the UAV's exposure is much less than the target's (below half of it, every case).
#[test]
fn uav_exposure_below_the_target_s() {
    for i in 1..=5 {
        let o = case(i);
        assert!(holds_22(o), "case {i}: {} vs {}", o.tel, o.target_tel);
    }
}

fn table_6_1() -> Vec<(f64, &'static Out)> {
    table_6_1_at(None)
}

fn table_6_2() -> Vec<(f64, &'static Out)> {
    table_6_2_at(None)
}

fn table_6_3() -> Vec<(f64, &'static Out)> {
    table_6_3_at(None)
}

/// The flight `j` at noise seed `seed` (`None`: the specs' own seeds).
fn at(seed: Option<u64>, j: Job) -> &'static Out {
    match (seed, j) {
        (Some(s), _) => point(Variant::Seed(s, j)),
        (None, Job::Case(i)) => case(i),
        (None, Job::Rp(r)) => point(Variant::Rp(r)),
        (None, Job::Hdc(h)) => point(Variant::Hdc(h)),
        (None, Job::Fr(fr)) => point(Variant::Fr(fr)),
    }
}

fn table_6_1_at(seed: Option<u64>) -> Vec<(f64, &'static Out)> {
    let mut v: Vec<(f64, &Out)> = RP_KM[..4]
        .iter()
        .map(|&r| (r, at(seed, Job::Rp(r))))
        .collect();
    v.insert(3, (7.5, at(seed, Job::Case(1))));
    v
}

fn table_6_2_at(seed: Option<u64>) -> Vec<(f64, &'static Out)> {
    let mut v: Vec<(f64, &Out)> = vec![(PI / 4.0, at(seed, Job::Case(1)))];
    for h in &HDC[1..] {
        v.push((*h, at(seed, Job::Hdc(*h))));
    }
    v
}

fn table_6_3_at(seed: Option<u64>) -> Vec<(f64, &'static Out)> {
    let mut v: Vec<(f64, &Out)> = vec![(0.0028, at(seed, Job::Case(1)))];
    for fr in FR {
        v.push((fr, at(seed, Job::Fr(fr))));
    }
    v
}

/// Every flight a verdict of claims 13–22 needs: the five cases, Tables 6.1–6.3's columns,
/// r_p 10 km (claim 19) and ψ* π/3 (claim 20).
fn seed_jobs() -> Vec<Job> {
    let mut v: Vec<Job> = (1..=5).map(Job::Case).collect();
    v.extend(RP_KM.iter().map(|&r| Job::Rp(r)));
    v.extend(HDC.iter().map(|&h| Job::Hdc(h)));
    v.extend(FR.iter().map(|&fr| Job::Fr(fr)));
    v
}

/// Claims 13–22 in order.
const CLAIM_IDS: [&str; 10] = ["13", "14", "15", "16", "17", "18", "19", "20", "21", "22"];

/// Which of claims 13–22 hold at noise seed `seed` (`None`: the specs' own), by the rows' rules.
fn claims_at_seed(seed: Option<u64>) -> [bool; 10] {
    let c = |i| at(seed, Job::Case(i));
    [
        holds_13(c(1)),
        holds_14(c(2)),
        holds_15(c(3), c(5)),
        holds_16(c(4)),
        (1..=5).all(|i| c(i).bad_cmds == 0 && c(i).max_f_over_fr < 1.05),
        holds_18(&table_6_1_at(seed)),
        !at(seed, Job::Rp(10.0)).lost.is_empty(),
        holds_20(&table_6_2_at(seed), at(seed, Job::Hdc(PI / 3.0))),
        holds_21(&table_6_3_at(seed)),
        (1..=5).all(|i| holds_22(c(i))),
    ]
}

/// At how many of [`NOISE_SEEDS`] case 5 alone meets claim 15's rule.
fn case_5_seed_count() -> usize {
    NOISE_SEEDS
        .filter(|&seed| {
            let o = at(Some(seed), Job::Case(5));
            o.at_vmin_share > 0.8 && o.in_circle_share > 0.8
        })
        .count()
}

/// For each of claims 13–22, at how many of [`NOISE_SEEDS`] its rule holds.
fn seed_counts() -> [usize; 10] {
    let mut n = [0; 10];
    for seed in NOISE_SEEDS {
        for (k, ok) in claims_at_seed(Some(seed)).into_iter().enumerate() {
            n[k] += ok as usize;
        }
    }
    n
}

/// Claims 13–22 over other sensor-noise seeds ([`NOISE_SEEDS`]), as measured: the claims that
/// the losses (14, 19), the constraints (17), case 4's circling (16, on the g3 of
/// [`G3_DESIGN`]), Table 6.1 (18, on the g1a–g1c of [`ROBUST_SEARCH`]) and the exposure ratio
/// (22) hold at most or all; Table 6.2 (20) at none, nor at the specs' seeds; 13, 15 and 21 at
/// few or none. A change that makes one of them robust (or breaks one) fails here.
#[test]
fn verdicts_over_noise_seeds_measured() {
    let n = seed_counts();
    let spec = claims_at_seed(None);
    eprintln!("claims 13–22 at the specs' seeds {spec:?}, over 20 noise seeds {n:?}");
    for (k, id) in CLAIM_IDS.iter().enumerate() {
        let expect_robust = matches!(*id, "14" | "16" | "17" | "18" | "19" | "22");
        assert_eq!(
            n[k] >= SEEDS_NEEDED,
            expect_robust,
            "claim {id}: {} of 20",
            n[k]
        );
    }
    for id in ["16", "18"] {
        let k = CLAIM_IDS.iter().position(|&c| c == id).unwrap();
        assert!(spec[k], "claim {id} at the specs' seeds");
    }
}

fn decreasing(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] < w[0])
}

fn increasing(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] > w[0])
}

fn table(v: &[(f64, &Out)], key: impl Fn(f64) -> String) -> String {
    v.iter()
        .map(|(k, o)| {
            format!(
                "{}: TEL {} L {:.2} km lost {}",
                key(*k),
                r4(o.tel),
                o.length_km,
                spans(o)
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Per table column: the time on the fr contour (f ≥ 0.95 fr), the TEL gathered there and the
/// TEL gathered elsewhere.
fn contour(v: &[(f64, &Out)], key: impl Fn(f64) -> String) -> String {
    let cols = v
        .iter()
        .map(|(k, o)| {
            format!(
                "{}: {:.0} s, {} / {}",
                key(*k),
                o.contour_s,
                r4(o.contour_tel),
                r4(o.tel - o.contour_tel)
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let end = v
        .iter()
        .filter(|(_, o)| o.lost_at_end)
        .map(|(k, o)| format!("{} {:.1} km", key(*k), o.est_err_end_m / 1e3))
        .collect::<Vec<_>>();
    let end = if end.is_empty() {
        String::new()
    } else {
        format!(
            "; estimate error at the end (lost for good): {}",
            end.join(", ")
        )
    };
    format!("on the fr contour (time, TEL there / elsewhere): {cols}{end}")
}

fn pi_frac(a: f64) -> String {
    format!("π/{:.0}", PI / a)
}

/// Table 6.1 (claim 18) at the specs' seed: TEL and length both decrease as r_p grows from 0.5
/// to 8 km, and no column loses the target for good (the source's flights are 85–91 km long).
/// At most other noise seeds too, on the g1a–g1c of [`ROBUST_SEARCH`]
/// (`verdicts_over_noise_seeds_measured`, row 18).
#[test]
fn table_6_1_measured() {
    let (m, ok) = claim_18();
    eprintln!("{m}");
    assert!(ok, "{m}");
    assert!(table_6_1().iter().all(|x| !x.1.lost_at_end), "{m}");
}

/// Claim 18's criterion on a Table 6.1 (r_p ascending): TEL and L both decreasing.
fn holds_18(t: &[(f64, &Out)]) -> bool {
    let tel: Vec<f64> = t.iter().map(|x| x.1.tel).collect();
    let len: Vec<f64> = t.iter().map(|x| x.1.length_km).collect();
    decreasing(&tel) && decreasing(&len)
}

/// Claim 20's criterion on a Table 6.2 (ψ* descending from π/4) and the flight above π/4: TEL
/// increasing, L within 5 % ("nearly unchanged"), the target lost for good above π/4.
fn holds_20(t: &[(f64, &Out)], above: &Out) -> bool {
    let tel: Vec<f64> = t.iter().map(|x| x.1.tel).collect();
    let len: Vec<f64> = t.iter().map(|x| x.1.length_km).collect();
    increasing(&tel) && len.iter().all(|&l| (l - len[0]).abs() < 0.05 * len[0]) && above.lost_at_end
}

/// Claim 21's criterion on a Table 6.3 (fr 0.0028, 0.005, 0.01, 0.02): TEL increasing and L
/// decreasing up to 0.01, the 0.01 and 0.02 flights alike (saturated).
fn holds_21(t: &[(f64, &Out)]) -> bool {
    let tel: Vec<f64> = t.iter().map(|x| x.1.tel).collect();
    let len: Vec<f64> = t.iter().map(|x| x.1.length_km).collect();
    let sat = (tel[2] - tel[3]).abs() <= 1e-3 * tel[2] && (len[2] - len[3]).abs() < 0.01;
    increasing(&tel[..3]) && decreasing(&len[..3]) && sat
}

fn claim_18() -> (String, bool) {
    let t = table_6_1();
    (table(&t, |r| format!("r_p {r} km")), holds_18(&t))
}

fn claim_20() -> (String, bool) {
    let t = table_6_2();
    let above = point(Variant::Hdc(PI / 3.0));
    (
        format!(
            "{}; ψ* = π/3: lost {}{}",
            table(&t, pi_frac),
            spans(above),
            if above.lost_at_end {
                " (at the end)"
            } else {
                ""
            }
        ),
        holds_20(&t, above),
    )
}

fn claim_21() -> (String, bool) {
    let t = table_6_3();
    (
        format!(
            "{}; largest f on the fr = 0.02 flight {:.2} fr",
            table(&t, |fr| format!("fr {fr}")),
            t[3].1.max_f_over_fr
        ),
        holds_21(&t),
    )
}

/// Table 6.2 (claim 20) as measured: the length stays within 5 % and no column loses the target
/// for good, but TEL does not rise as ψ* shrinks from π/4 to π/36 (it moves by a few per cent,
/// up and down) and the π/3 flight regains the target (row 20).
#[test]
fn table_6_2_measured() {
    let (m, ok) = claim_20();
    eprintln!("{m}");
    assert!(!ok, "{m}");
    let t = table_6_2();
    let tel: Vec<f64> = t.iter().map(|x| x.1.tel).collect();
    let len: Vec<f64> = t.iter().map(|x| x.1.length_km).collect();
    assert!(t.iter().all(|x| !x.1.lost_at_end), "{m}");
    assert!(
        len.iter().all(|&l| (l - len[0]).abs() < 0.05 * len[0]),
        "{m}"
    );
    assert!(!increasing(&tel), "{m}");
    assert!(!at(None, Job::Hdc(PI / 3.0)).lost_at_end, "{m}");
}

/// Table 6.3 as measured: TEL increases and L decreases with fr up to 0.01, as in the source,
/// but the 0.01 and 0.02 flights are not alike (within 2 % of each other, not the same flight):
/// the 0.01 flight still rides its contour, the unconstrained one (fr 0.02) never does.
#[test]
fn table_6_3_measured() {
    let (m, ok) = claim_21();
    eprintln!("{m}");
    assert!(!ok);
    let t = table_6_3();
    let tel: Vec<f64> = t.iter().map(|x| x.1.tel).collect();
    let len: Vec<f64> = t.iter().map(|x| x.1.length_km).collect();
    assert!(
        increasing(&tel[..3]) && decreasing(&len[..3]),
        "{tel:?} {len:?}"
    );
    assert!((tel[3] / tel[2] - 1.0).abs() < 0.02, "{tel:?}");
    assert!((tel[3] - tel[2]).abs() > 1e-3 * tel[2], "{tel:?}");
    assert!(t[2].1.contour_s > 0.0 && t[3].1.contour_s == 0.0);
}

fn alt(m: usize, r: AltOf) -> &'static Out {
    point(Variant::Alt(m, r))
}

/// Tables 6.1, 6.2 and 6.3 on `ALT_MAPS[m]`, columns as the source's (7.5 km, π/4 and 0.0028
/// are case 1's flight on that map).
fn alt_tables(m: usize) -> [Vec<(f64, &'static Out)>; 3] {
    let c1 = alt(m, AltOf::Case(1));
    let mut t1: Vec<(f64, &Out)> = [0.5, 3.0, 5.0, 8.0]
        .iter()
        .map(|&r| (r, alt(m, AltOf::Rp(r))))
        .collect();
    t1.insert(3, (7.5, c1));
    let mut t2 = vec![(PI / 4.0, c1)];
    t2.extend([PI / 6.0, PI / 12.0, PI / 36.0].map(|h| (h, alt(m, AltOf::Hdc(h)))));
    let mut t3 = vec![(0.0028, c1)];
    t3.extend([0.005, 0.01, 0.02].map(|fr| (fr, alt(m, AltOf::Fr(fr)))));
    [t1, t2, t3]
}

/// Claims 13, 14, 17, 19 and 22 on `ALT_MAPS[m]`, with cases 3–5 keeping their targets (not
/// lost at the end): the criteria the specs' tests hold the specs' map to.
fn alt_other_claims(m: usize) -> bool {
    let c = |i| alt(m, AltOf::Case(i));
    let c1 = c(1);
    let ok13 = c1.lost.len() == 1
        && !c1.lost_at_end
        && (150.0..=210.0).contains(&c1.lost[0].0)
        && (210.0..=270.0).contains(&c1.lost[0].1)
        && c1.lost_target_f[0] >= 1.0;
    let ok14 = c(2).lost_at_end && c(2).lost_target_f.last().is_some_and(|&f| f >= 1.0);
    let ok17 = (1..=5).all(|i| c(i).bad_cmds == 0 && c(i).max_f_over_fr < 1.05);
    let ok19 = !alt(m, AltOf::Rp(10.0)).lost.is_empty();
    let ok22 = (1..=5).all(|i| c(i).tel < 0.5 * c(i).target_tel);
    let kept = (3..=5).all(|i| !c(i).lost_at_end);
    ok13 && ok14 && ok17 && ok19 && ok22 && kept
}

/// Which of claims 18, 20, 21 hold on `ALT_MAPS[m]`, by the criteria of the specs' rows.
fn alt_table_claims(m: usize) -> [bool; 3] {
    let [t1, t2, t3] = alt_tables(m);
    [
        holds_18(&t1),
        holds_20(&t2, alt(m, AltOf::Hdc(PI / 3.0))),
        holds_21(&t3),
    ]
}

/// The alternative maps' measurement, for the rows of claims 18, 20 and 21: each map's flights
/// of table `table_no`, and which claims hold there.
fn alt_measured(table_no: usize) -> String {
    let maps = (0..ALT_MAPS.len())
        .map(|m| {
            let t = &alt_tables(m)[table_no];
            let cols = match table_no {
                0 => table(t, |r| format!("r_p {r} km")),
                1 => format!(
                    "{}; ψ* = π/3: lost {}",
                    table(t, pi_frac),
                    spans(alt(m, AltOf::Hdc(PI / 3.0)))
                ),
                _ => table(t, |fr| format!("fr {fr}")),
            };
            let holds = alt_table_claims(m);
            let c5 = alt(m, AltOf::Case(5));
            format!(
                "`{}`: {cols} (there claims 13, 14, 17, 19, 22 {}, case 5 TEL {} vs the target's {}; Tables 6.1/6.2/6.3 {}/{}/{})",
                ALT_MAPS[m].0,
                if alt_other_claims(m) {
                    "hold"
                } else {
                    "do not all hold"
                },
                r4(c5.tel),
                r4(c5.target_tel),
                yes_no(holds[0]),
                yes_no(holds[1]),
                yes_no(holds[2])
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    format!(
        "on the alternative designs of the case-1 region (ch6.rs `ALT_MAPS`, {ALT_SEARCH}): {maps}"
    )
}

fn yes_no(b: bool) -> &'static str {
    if b { "hold" } else { "differ" }
}

/// The alternative maps (`ALT_MAPS`): on each, claims 13, 14, 17, 19 and 22 hold and cases
/// 3–5 keep their targets, and the tables it was recorded with hold (the search's outcome,
/// `ALT_SEARCH`: no design held all three).
#[test]
fn alternative_maps_measured() {
    for i in 0..3 {
        eprintln!("{}", alt_measured(i));
    }
    for (m, &(name, want, ..)) in ALT_MAPS.iter().enumerate() {
        assert!(alt_other_claims(m), "{name}");
        assert_eq!(alt_table_claims(m), want, "{name}");
        // No column of a table that holds loses the target for good (the source's flights
        // are all 82–91 km long).
        for (t, _) in alt_tables(m).iter().zip(want).filter(|x| x.1) {
            assert!(t.iter().all(|x| !x.1.lost_at_end), "{name}");
        }
    }
}

/// Why the specs' T_e is 9 s ([`SPEC_T_E`]): the narrated Vmin flights need the (5.4) bias
/// σ√π/T_e below Vmin, T_e > 3.5 s, and on the map before the search (`PREVIOUS_MAP`) case 3
/// loses its target for good at 6 s, the first multiple of the 3 s step above that, and keeps
/// it at 9 s.
#[test]
fn the_specs_estimation_period_is_the_first_step_multiple_keeping_case_3() {
    for name in CASES {
        assert_eq!(spec(name).estimation_period_s, SPEC_T_E, "{name}");
    }
    let least = 100.0 * PI.sqrt() / 50.0;
    assert!(least > 3.0 && least < 6.0, "{least}");
    assert_eq!(ALT_MAPS[PREVIOUS].0, "PREVIOUS_MAP");
    let at6 = alt(PREVIOUS, AltOf::CaseAt(3, 6.0));
    let at9 = alt(PREVIOUS, AltOf::CaseAt(3, SPEC_T_E));
    eprintln!(
        "previous map, case 3: lost {} at 6 s, {} at 9 s",
        spans(at6),
        spans(at9)
    );
    assert!(at6.lost_at_end && !at9.lost_at_end);
}

/// Claim 19: r_p > r_s makes losing the target likely.
#[test]
fn proximity_beyond_the_sensor_range_measured() {
    let o = point(Variant::Rp(10.0));
    eprintln!("r_p 10 km > r_s 9 km: lost {}", spans(o));
    assert!(o.r_p > o.r_s);
    assert!(!o.lost.is_empty(), "never lost with r_p > r_s");
}

#[test]
fn fidelity_rows_of_ch6() {
    let c = |i| case(i);
    let (m18, ok18) = claim_18();
    let (m20, ok20) = claim_20();
    let (m21, ok21) = claim_21();
    let rp10 = point(Variant::Rp(10.0));
    let rows = vec![
        fidelity::Claim {
            id: "13",
            source: "[Z] §6.2.2 case 1",
            source_figure: "the target is lost while it crosses a restricted area (180–240 s) and regained by following the prediction",
            measured: format!(
                "lost {}, the target at up to {:.1} fr meanwhile; regained and kept to the end; over the loss the UAV flew {:.2} km, the target {:.2} km; mean of the (5.4) speed at the target's {:.0} m/s over the loss: +{:.1} m/s at T_e 9 s, +{:.1} m/s at 3 s; at T_e 3 s this map's case 1 is lost {}",
                spans(c(1)),
                c(1).lost_target_f.first().copied().unwrap_or(0.0),
                c(1).first_loss_path_km.0,
                c(1).first_loss_path_km.1,
                loss_speed(),
                speed_measurement_mean(loss_speed(), SPEC_T_E) - loss_speed(),
                speed_measurement_mean(loss_speed(), 3.0) - loss_speed(),
                spans(case_at(3.0, 1))
            ),
            reproduced: case_1_reproduced(),
            cause: "one loss while the target is in A3, regained and kept to the end, but it begins and ends later than the source's 180–240 s (measured above). Over it the UAV rides the region's fr contour (Case 3), a longer path than the target's across the region (measured above), at about the target's speed: with T_e = 9 s (the specs' period, designed for claims 15 and 16, row 15) the §5.1 speed estimate is nearly unbiased, while at 3 s the (5.4) mean is about 10 m/s above the target's speed (measured above) and the UAV, matching V̂_t, flew that much faster, which on the map searched at 3 s (`PREVIOUS_MAP`, row 21) ended the loss within the window. No design of the T_e = 9 s searches (ch6.rs `TE_SEARCH`, 15,879 designs, the last two with moves of the whole region, one of them scoring claim 13 first) held the window: a loss that began by 210 s ended at 297 s or later, and none ended before 273 s; at 3 s this map's loss also ends outside the window (measured above). The specs take the design of the search over noise seeds (ch6.rs `ROBUST_SEARCH`), on which claims 14, 16–19 and 22 hold at most seeds, and on which no design held claim 13 at any seed (on `PREVIOUS_MAP` at 3 s claims 13, 14, 17–20 and 22 hold at its seed, measured in rows 18, 20 and 21, and 15 and 16 cannot: row 15)",
            test: "ch6::case_1_lost_crossing_the_restricted_area_and_regained",
        },
        fidelity::Claim {
            id: "14",
            source: "[Z] §6.2.2 case 2",
            source_figure: "the target is lost permanently while the UAV avoids a larger threat region; the prediction diverges",
            measured: format!(
                "lost {} (to the end: {}), the target at up to {:.1} fr meanwhile",
                spans(c(2)),
                c(2).lost_at_end,
                c(2).lost_target_f.last().copied().unwrap_or(0.0)
            ),
            reproduced: case_2_reproduced(),
            cause: "",
            test: "ch6::case_2_lost_for_good",
        },
        fidelity::Claim {
            id: "15",
            source: "[Z] §6.2.2 cases 3, 5",
            source_figure: "a target slower than Vmin: the UAV flies at Vmin and loiters inside the proximity circle",
            measured: format!(
                "T_e 9 s (not given in Ch. 6; designed: the narrated Vmin needs the (5.4) bias σ√π/T_e below Vmin, T_e > 3.5 s): case 3 (from 345 s): at Vmin {:.0} %, inside r_p {:.0} %, mean V̂_t {:.1} m/s (true 30; mean of (5.4) {:.1}); case 5 (stopped, from 661 s): at Vmin {:.0} %, inside r_p {:.0} %, mean V̂_t {:.1} m/s (true 0; mean of (5.4) {:.1}). Controls, same specs: true state: case 3 at Vmin {:.0} %, inside {:.0} %; case 5 {:.0} %, {:.0} %; §5.2 position fit (window 50): case 3 {:.0} %, {:.0} %; case 5 {:.0} %, {:.0} %. The five cases with other estimation periods: {}. The map: ch6.rs `TE_SEARCH`, {TE_SEARCH}",
                c(3).at_vmin_share * 100.0,
                c(3).in_circle_share * 100.0,
                c(3).mean_v_est_after,
                speed_measurement_mean(30.0, SPEC_T_E),
                c(5).at_vmin_share * 100.0,
                c(5).in_circle_share * 100.0,
                c(5).mean_v_est_after,
                speed_measurement_mean(0.0, SPEC_T_E),
                control(Control::Truth, 3).at_vmin_share * 100.0,
                control(Control::Truth, 3).in_circle_share * 100.0,
                control(Control::Truth, 5).at_vmin_share * 100.0,
                control(Control::Truth, 5).in_circle_share * 100.0,
                control(Control::Position, 3).at_vmin_share * 100.0,
                control(Control::Position, 3).in_circle_share * 100.0,
                control(Control::Position, 5).at_vmin_share * 100.0,
                control(Control::Position, 5).in_circle_share * 100.0,
                te_scan_text()
            ) + &format!(
                ". Case 3's target in g3's restricted region over {:.0} % of its slow phase; the UAV inside r_p over {:.0} % of the rest; case 5 alone holds the rule at {} of 20 noise seeds. g3: ch6.rs `G3_DESIGN`, {G3_DESIGN}. g1a–g1c: ch6.rs `ROBUST_SEARCH`",
                c(3).target_in_ar_share * 100.0,
                c(3).in_circle_share_target_free * 100.0,
                case_5_seed_count()
            ),
            reproduced: holds_15(c(3), c(5)),
            cause: Box::leak(format!("the Vmin half holds (cases 3 and 5 at Vmin, measured above: T_e 9 s puts the (5.4) bias below Vmin), the loiter inside r_p does not. Case 3: its slow-phase target crosses g3's restricted region (share above), the region designed for claim 16, which must hold case 4's whole proximity circle: the given tracks (6.22)–(6.25) pass 0.58 km from case 4's stop at 600 s, so any such region lies across case 3's track then, and the UAV, kept out of A_r, rides its fr contour outside r_p (the true-state control too); over the rest of the slow phase (the target outside A_r) the UAV is inside r_p {:.0} % of the time (above), also below the rule's 80 %, so the crossing is not the only cause. Case 5, far from every region, meets the rule alone at the noise seeds counted above: its share inside r_p varies with the noise. The previous g3 (`TE_SEARCH`, 2.6 km south of the stop) let claims 15 and 16 hold together at the specs' seeds but 15 at 3 and 16 at 1 of 20 other seeds: a region that makes case 4 circle lies across case 3's slow-phase track", 100.0 * c(3).in_circle_share_target_free).into_boxed_str()),
            test: "ch6::slow_target_loiter_measured",
        },
        fidelity::Claim {
            id: "16",
            source: "[Z] §6.2.2 case 4",
            source_figure: "the target stops inside a restricted region: the UAV circles the restricted area along its boundary at Vmin",
            measured: format!(
                "after 661 s: at Vmin {:.0} %, within [0.5, 1] fr {:.0} %, farthest {:.1} km, mean V̂_t {:.1} m/s (true 0; mean of (5.4) {:.1}). Controls, same spec: true state: at Vmin {:.0} %, within [0.5, 1] fr {:.0} %; §5.2 position fit: {:.0} %, {:.0} %; §5.1 with T_e = 6 s: {:.0} %, {:.0} %",
                c(4).at_vmin_share * 100.0,
                c(4).near_contour_share * 100.0,
                c(4).worst_dist_m / 1e3,
                c(4).mean_v_est_after,
                speed_measurement_mean(0.0, SPEC_T_E),
                control(Control::Truth, 4).at_vmin_share * 100.0,
                control(Control::Truth, 4).near_contour_share * 100.0,
                control(Control::Position, 4).at_vmin_share * 100.0,
                control(Control::Position, 4).near_contour_share * 100.0,
                case_at(6.0, 4).at_vmin_share * 100.0,
                case_at(6.0, 4).near_contour_share * 100.0
            ) + "; g3 designed for it (ch6.rs `G3_DESIGN`: centred on the stop, its restricted region holding the proximity circle)",
            reproduced: holds_16(c(4)),
            cause: "",
            test: "ch6::case_4_circles_measured",
        },
        fidelity::Claim {
            id: "17",
            source: "[Z] §6.2.2",
            source_figure: "the commands respect the constraints; short violations of fr are possible",
            measured: (1..=5)
                .map(|i| {
                    format!(
                        "case {i}: {} of {} commands outside, max {:.3} fr, {:.0} s at ≥ fr",
                        c(i).bad_cmds,
                        c(i).n_cmds,
                        c(i).max_f_over_fr,
                        c(i).a3_s
                    )
                })
                .collect::<Vec<_>>()
                .join("; "),
            reproduced: (1..=5).all(|i| c(i).bad_cmds == 0 && c(i).max_f_over_fr < 1.05),
            cause: "",
            test: "ch6::commands_respect_the_constraints",
        },
        fidelity::Claim {
            id: "18",
            source: "Table 6.1 ★",
            source_figure: "r_p 0.5 → 8 km: TEL 0.0755 → 0.0291, L 91.18 → 84.72 km, both decreasing",
            measured: format!(
                "{m18}; {}; the map's g1a–g1c: ch6.rs `ROBUST_SEARCH`, {ROBUST_SEARCH}",
                contour(&table_6_1(), |r| format!("{r} km"))
            ),
            reproduced: ok18,
            cause: "",
            test: "ch6::table_6_1_measured",
        },
        fidelity::Claim {
            id: "19",
            source: "[Z] §6.2.2",
            source_figure: "r_p > r_s makes losing the target likely",
            measured: format!("r_p 10 km > r_s 9 km: lost {}", spans(rp10)),
            reproduced: !rp10.lost.is_empty(),
            cause: "",
            test: "ch6::proximity_beyond_the_sensor_range_measured",
        },
        fidelity::Claim {
            id: "20",
            source: "Table 6.2 ★",
            source_figure: "ψ*_HDC π/4 → π/36: TEL 0.0307 → 0.0694 (length nearly unchanged); above π/4 the target is lost permanently",
            measured: format!("{m20}; {}", contour(&table_6_2(), pi_frac)),
            reproduced: ok20,
            cause: {
                let tel: Vec<f64> = table_6_2().iter().map(|x| x.1.tel).collect();
                let (lo, hi) = tel.iter().fold((f64::INFINITY, 0.0_f64), |(a, b), &x| (a.min(x), b.max(x)));
                Box::leak(format!(
                    "at the specs' seed TEL does not rise as ψ* shrinks: over π/4–π/36 it stays within {:.1} % of its least value, up and down (measured above), and the π/3 flight {} the target: on this map ψ*_HDC moves TEL less than the sensor noise does (held at 1 of 20 other seeds on the design before, at none on this one). Of the 173 designs of ch6.rs `ROBUST_SEARCH` that kept claims 14, 16, 17, 19 and 22 robust, none held this row at more than 2 of 6 seeds",
                    100.0 * (hi / lo - 1.0),
                    if at(None, Job::Hdc(PI / 3.0)).lost_at_end { "loses for good" } else { "regains" }
                ).into_boxed_str())
            },
            test: "ch6::table_6_2_measured",
        },
        fidelity::Claim {
            id: "21",
            source: "Table 6.3 ★",
            source_figure: "fr 0.0028 → 0.01: TEL 0.0303 → 0.0535 increasing, L 84.99 → 83.22 km decreasing, both saturating for fr ≥ 0.01",
            measured: format!(
                "{m21}; {}; the proximity circle's lowest f, largest over the flight (brute force): {:.4} /km² at {:.0} s; {}",
                contour(&table_6_3(), |fr| format!("fr {fr}")),
                saturation_threshold().0,
                saturation_threshold().1,
                alt_measured(2)
            ),
            reproduced: ok21,
            cause: Box::leak(format!("TEL increases and L decreases with fr up to 0.01, as in the source, but the 0.01 and 0.02 flights are not alike (TEL {:.4} and {:.4}, L {:.2} and {:.2} km): the 0.01 flight still rides its fr contour for {:.0} s (measured above), so fr = 0.01 still binds there, though the unconstrained flight (fr 0.02) meets f only up to {:.2} × 0.02 = {:.4} /km²: once the 0.01 flight has turned at its contour the two fly different paths (the same noise realization) near the target, whose track crosses the designed region at up to {:.1} fr (row 13). The source's saturation needs no flight at fr 0.01 to touch its contour. Of all 15,879 designs of the T_e = 9 s searches (ch6.rs `TE_SEARCH`, the last with moves of the whole region and Table 6.3 scored first), 11 met this row's rule (the four columns above, saturated at 0.01), and every one of them lost claim 15 (case 3 inside r_p only 61–79 % of its slow phase), 10 of them claim 20's loss above π/4 too: on this map the saturation and the Vmin loiter have not been had together. On an alternative design searched at T_e = 3 s (`TABLE_6_3_MAP`, flown on that search's map and period, measured above) the source's table holds, L included, with claims 13, 14, 17, 19 and 22 holding and cases 3–5 keeping their targets, but Tables 6.1 and 6.2 differ there, and at 3 s the (5.4) bias costs claims 15 and 16 (row 15). The source flies its five cases on one map of 17 threats (§6.2.2), so the specs use the design on which the most of the chapter's claims hold together (ch6.rs `ROBUST_SEARCH`)", table_6_3()[2].1.tel, table_6_3()[3].1.tel, table_6_3()[2].1.length_km, table_6_3()[3].1.length_km, table_6_3()[2].1.contour_s, table_6_3()[3].1.max_f_over_fr, table_6_3()[3].1.max_f_over_fr * 0.02, case(1).lost_target_f[0]).into_boxed_str()),
            test: "ch6::table_6_3_measured",
        },
        fidelity::Claim {
            id: "22",
            source: "[Z] §6.2.2",
            source_figure: "UAV exposure always much less than the target's (target TEL 0.1273)",
            measured: (1..=5)
                .map(|i| format!("case {i}: {} vs {}", r4(c(i).tel), r4(c(i).target_tel)))
                .collect::<Vec<_>>()
                .join("; "),
            reproduced: (1..=5).all(|i| holds_22(c(i))),
            cause: "",
            test: "ch6::uav_exposure_below_the_target_s",
        },
    ];
    // Every verdict of the chapter is flown again at other sensor-noise seeds.
    let rows = fidelity::judge_over_seeds(
        rows,
        &fidelity::SeedScan {
            ids: &CLAIM_IDS,
            counts: &seed_counts(),
            seeds: NOISE_SEEDS,
            own: "the specs' own seeds",
            flights: "the same flights",
            fixed: "map",
            search: Some("ch6.rs `TE_SEARCH`"),
            test: "ch6::verdicts_over_noise_seeds_measured",
        },
    );
    fidelity::check_section(
        "ch6",
        "[Z] Ch. 6 — point search (specs/ch6-case1..5.mission; Tables 6.1–6.3 swept on case 1)",
        &rows,
    );
}

/// Claim 16 (case 4): the target stops inside a restricted region and the UAV circles its
/// boundary at Vmin. Holds at T_e = 9 s at the specs' seed and at the other noise seeds
/// (`verdicts_over_noise_seeds_measured`, row 16), on the g3 of [`G3_DESIGN`]; at 3 s the
/// (5.4) bias keeps it above Vmin.
#[test]
fn case_4_circles_measured() {
    let o = case(4);
    let t3 = case_at(3.0, 4);
    eprintln!(
        "case 4: Vmin {:.2}, near contour {:.2}, worst {:.0} m, lost {}, V̂_t {:.1}; at 3 s: Vmin {:.2}, near {:.2}, V̂_t {:.1}",
        o.at_vmin_share,
        o.near_contour_share,
        o.worst_dist_m,
        spans(o),
        o.mean_v_est_after,
        t3.at_vmin_share,
        t3.near_contour_share,
        t3.mean_v_est_after
    );
    // At T_e = 9 s it circles g3's boundary at Vmin, within sensor range of the stopped target.
    assert!(holds_16(o));
    assert!(o.worst_dist_m < o.r_s && o.lost.is_empty());
    // At 3 s the (5.4) bias keeps it above Vmin: V̂_t within 12 % of the measurement's mean
    // (as in case 5).
    let b0 = speed_measurement_mean(0.0, 3.0);
    assert!(t3.at_vmin_share < 0.1);
    assert!((t3.mean_v_est_after - b0).abs() < 0.12 * b0);
    // Control with the true state: it circles g3's boundary at Vmin, as the source says.
    let k = control(Control::Truth, 4);
    assert!(
        k.at_vmin_share > 0.9 && k.near_contour_share > 0.8,
        "{:?}",
        (k.at_vmin_share, k.near_contour_share)
    );
    assert!(k.lost.is_empty());
    // The designed g3 (`G3_DESIGN`): centred on the stop, its restricted region holds the whole
    // proximity circle. Checked on g3 alone, written out (a circular Gaussian; the other
    // threats only add to f): at the stop's offset from its centre plus r_p, g3 is still at or
    // above fr, and the stop (the target's last sample) is within 0.1 km of the centre.
    let p = spec("ch6-case4");
    let f = fly(&p).expect("flyable");
    let stop = f.trajectory("convoy").unwrap().samples.last().unwrap();
    let g3 = p.map.threats.iter().find(|t| t.name == "g3").expect("g3");
    let sortie_engine::plan::ThreatKind::Gaussian {
        mean: sortie_engine::plan::MeanLaw::Fixed { at_m },
        sigma: sortie_engine::plan::SigmaLaw::Fixed { sigma_m },
        ..
    } = &g3.kind
    else {
        panic!("g3 is a fixed Gaussian")
    };
    assert_eq!(sigma_m[0], sigma_m[1]);
    let offset = (stop.x_m - at_m[0]).hypot(stop.y_m - at_m[1]);
    let r = offset + o.r_p;
    let s2 = sigma_m[0] * sigma_m[0];
    let f_edge = (-r * r / (2.0 * s2)).exp() / (2.0 * PI * s2);
    assert!(offset < 100.0, "{offset}");
    assert!(f_edge >= p.map.fr_per_m2, "{f_edge} {}", p.map.fr_per_m2);
}

// ---------------------------------------------------------------------- the spec headers

/// The measured line of each spec header, rendered from this run: a stale header fails here.
fn header_line(i: usize) -> String {
    let o = case(i);
    format!(
        "// measured: TEL {} (target {}), L {:.2} km (target {:.2} km), lost {}, max {:.3} fr, Vmin {:.0} % and inside r_p {:.0} % from {:.0} s",
        r4(o.tel),
        r4(o.target_tel),
        o.length_km,
        o.target_length_km,
        spans(o),
        o.max_f_over_fr,
        o.at_vmin_share * 100.0,
        o.in_circle_share * 100.0,
        from_s(CASES[i - 1])
    )
}

#[test]
fn spec_headers_carry_the_measured_numbers() {
    let mut stale = vec![];
    for i in 1..=5 {
        let l = header_line(i);
        if !specs::spec_text(CASES[i - 1]).contains(l.as_str()) {
            stale.push(format!("{}: {l}", CASES[i - 1]));
        }
    }
    assert!(
        stale.is_empty(),
        "stale spec headers:\n{}",
        stale.join("\n")
    );
}
