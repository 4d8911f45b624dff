//! The built-in properties (`docs/properties.md`), one module each. Their codes
//! and ruff-style documentation live in [`crate::codes`].

pub mod area;
pub mod detour;
pub mod incursion;
pub mod intruders;
pub mod normalisation;
pub mod reachability;
pub mod separation;

use crate::codes;
use crate::render::fmt_num;
use crate::track::{Track, merge_times};
use crate::verdict::{Outcome, Verdict, Witness};
use separation::{PairwiseResult, Positions, pairwise_separation, pairwise_well_clear};
use sortie_engine::plan::{Plan, Selection, SourceLoc, WellClear};
use sortie_engine::trajectory::Flight;

/// Names of the selected vehicles, in Plan order (unknown names are reported by the caller).
pub(crate) fn selected(plan: &Plan, sel: &Selection) -> Vec<String> {
    match sel {
        Selection::All => plan.vehicles.iter().map(|v| v.name.clone()).collect(),
        Selection::Named { names } => names.clone(),
    }
}

/// Resample the named tracks onto their common grid, step-major.
pub(crate) fn common_positions(tracks: &[Track]) -> (Vec<f64>, Vec<[f64; 2]>) {
    let lists: Vec<&[f64]> = tracks.iter().map(|t| t.t.as_slice()).collect();
    let grid = merge_times(&lists);
    let n = tracks.len();
    let mut pos = vec![[0.0; 2]; grid.len() * n];
    for (i, tk) in tracks.iter().enumerate() {
        let xs = tk.resample(&tk.x, &grid);
        let ys = tk.resample(&tk.y, &grid);
        for k in 0..grid.len() {
            pos[k * n + i] = [xs[k], ys[k]];
        }
    }
    (grid, pos)
}

/// P0002 (and P0003 when `well_clear` is given) over a flight.
pub fn check_separation(
    plan: &Plan,
    flight: &Flight,
    sel: &Selection,
    min_m: Option<f64>,
    well_clear: Option<WellClear>,
    loc: SourceLoc,
) -> Vec<Verdict> {
    let names = selected(plan, sel);
    let mut tracks = Vec::new();
    for n in &names {
        match flight.trajectory(n) {
            Some(tr) if !tr.samples.is_empty() => tracks.push(Track::from_trajectory(tr)),
            _ => {
                return vec![Verdict::error(
                    "separation",
                    "separation",
                    codes::SEPARATION,
                    Some(loc),
                    format!("no trajectory for `{n}`"),
                )];
            }
        }
    }
    let Some(d) = min_m.or(plan.map.collision.map(|c| c.radius_m)) else {
        return vec![Verdict::error(
            "separation",
            "separation",
            codes::SEPARATION,
            Some(loc),
            "separation has no distance: give one (`>= 250 m`) or a collision-avoidance radius"
                .into(),
        )];
    };
    let (grid, pos) = common_positions(&tracks);
    let input = Positions {
        n: tracks.len(),
        times: &grid,
        positions: &pos,
    };
    let mut out = vec![separation_verdict(
        &names,
        &pairwise_separation(input, d),
        d,
        &tracks,
        loc,
    )];
    if let Some(wc) = well_clear {
        out.push(well_clear_verdict(
            &names,
            &pairwise_well_clear(input, &wc),
            &tracks,
            loc,
        ));
    }
    out
}

/// Build the P0002 verdict from a pairwise result (also used by benchmarks and the CLI).
pub fn separation_verdict(
    names: &[String],
    r: &PairwiseResult,
    d: f64,
    tracks: &[Track],
    loc: SourceLoc,
) -> Verdict {
    let mut v = Verdict::new("separation", "separation", codes::SEPARATION, Some(loc));
    v.unit = "m".into();
    match &r.worst {
        None => {
            // Only with fewer than two vehicles (or no common times): holds vacuously, no margin.
            v.message = if names.len() < 2 {
                "fewer than two vehicles: nothing to separate".into()
            } else {
                "no common sample times: nothing to compare".into()
            };
        }
        Some(w) => {
            v = v.with_margin(w.value - d, "m");
            if w.value < d {
                v.outcome = Outcome::Fail;
            }
            v.worst_s = Some(w.t_s);
            let pos = tracks.get(w.i).map(|t| t.position(w.t_s));
            v.witness = Some(Witness {
                vehicles: vec![names[w.i].clone(), names[w.j].clone()],
                t_s: Some(w.t_s),
                position_m: pos,
                threat: None,
            });
            if let Some(f) = &r.first_violation {
                v.first_violation_s = Some(f.t_s);
                v.message = format!(
                    "{} and {} come within {} m at t = {} s (closest {} m at t = {} s; {} m required)",
                    names[f.i],
                    names[f.j],
                    fmt_num(d),
                    fmt_num(f.t_s),
                    fmt_num(w.value),
                    fmt_num(w.t_s),
                    fmt_num(d)
                );
                if (f.i, f.j) != (w.i, w.j) {
                    v.message
                        .push_str(&format!("; closest pair {} and {}", names[w.i], names[w.j]));
                }
            } else {
                v.message = format!(
                    "closest approach {} m ({} and {} at t = {} s), {} m required",
                    fmt_num(w.value),
                    names[w.i],
                    names[w.j],
                    fmt_num(w.t_s),
                    fmt_num(d)
                );
            }
        }
    }
    v
}

fn well_clear_verdict(
    names: &[String],
    r: &PairwiseResult,
    tracks: &[Track],
    loc: SourceLoc,
) -> Verdict {
    let mut v = Verdict::new("well_clear", "separation", codes::WELL_CLEAR, Some(loc));
    v.unit = "m".into();
    match &r.worst {
        None => {
            v.message = if names.len() < 2 {
                "fewer than two vehicles: nothing to keep clear".into()
            } else {
                "no common sample times: nothing to compare".into()
            };
        }
        Some(w) => {
            v = v.with_margin(w.value, "m");
            v.worst_s = Some(w.t_s);
            let pos = tracks.get(w.i).map(|t| t.position(w.t_s));
            v.witness = Some(Witness {
                vehicles: vec![names[w.i].clone(), names[w.j].clone()],
                t_s: Some(w.t_s),
                position_m: pos,
                threat: None,
            });
            v.first_violation_s = r.first_violation.map(|f| f.t_s);
            v.message = match &r.first_violation {
                Some(f) => format!(
                    "{} and {} are not well clear from t = {} s",
                    names[f.i],
                    names[f.j],
                    fmt_num(f.t_s)
                ),
                None => format!(
                    "every pair stays well clear (least margin {} m)",
                    fmt_num(w.value)
                ),
            };
        }
    }
    v
}
