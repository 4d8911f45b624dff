//! P0011: every vehicle stays inside the mission area (with a margin), in continuous time.
//!
//! The distance inside the edge, `m(p) = min(x − x_min, x_max − x, y − y_min, y_max − y)`, is a
//! minimum of affine functions, hence concave along each linear segment between samples: its
//! least value on a segment is at an endpoint, so the sampled minimum is the exact minimum of
//! the flight. The first exit is solved exactly on its segment: each of the four terms is affine
//! in time, and the first instant any of them falls below the margin is the least of their
//! crossing times.

use crate::codes;
use crate::render::fmt_num;
use crate::track::Track;
use crate::verdict::{Outcome, Verdict, Witness};
use sortie_engine::plan::{Area, SourceLoc};

/// The four affine terms whose minimum is the distance inside the edge.
fn terms(a: &Area, p: [f64; 2]) -> [f64; 4] {
    [
        p[0] - a.x_min_m,
        a.x_max_m - p[0],
        p[1] - a.y_min_m,
        a.y_max_m - p[1],
    ]
}

/// Distance inside the area's edge (negative outside: minus the depth along the worst axis).
pub fn inside_distance(a: &Area, p: [f64; 2]) -> f64 {
    terms(a, p).into_iter().fold(f64::INFINITY, f64::min)
}

/// The first instant on the segment (p0 at t0, p1 at t1) where the distance inside falls below
/// `margin`, when p0 is at least `margin` inside and p1 is not.
fn first_below(a: &Area, margin: f64, p0: [f64; 2], p1: [f64; 2], t0: f64, t1: f64) -> f64 {
    let (u, w) = (terms(a, p0), terms(a, p1));
    let mut s = 1.0f64;
    for k in 0..4 {
        if w[k] < margin && u[k] >= margin {
            s = s.min((u[k] - margin) / (u[k] - w[k]));
        }
    }
    t0 + s.clamp(0.0, 1.0) * (t1 - t0)
}

/// Check one vehicle's track against the area. `default` marks the check `sortie check` adds
/// when the spec does not write one (the message says so).
pub fn check_vehicle(
    area: &Area,
    margin_m: f64,
    track: &Track,
    loc: Option<SourceLoc>,
    default: bool,
) -> Verdict {
    let name = format!("inside_area({})", track.name);
    let mut v = Verdict::new(&name, "inside_area", codes::AREA_EXIT, loc);
    v.unit = "m".into();
    let n = track.t.len();
    let p = |k: usize| [track.x[k], track.y[k]];
    let mut worst = (f64::INFINITY, 0usize);
    let mut first: Option<f64> = None;
    for k in 0..n {
        let d = inside_distance(area, p(k));
        if d < worst.0 {
            worst = (d, k);
        }
        if first.is_none() && d < margin_m {
            first = Some(if k == 0 {
                track.t[0]
            } else {
                first_below(area, margin_m, p(k - 1), p(k), track.t[k - 1], track.t[k])
            });
        }
    }
    let (d, k) = worst;
    v = v.with_margin(d - margin_m, "m");
    v.worst_s = Some(track.t[k]);
    v.witness = Some(Witness {
        vehicles: vec![track.name.clone()],
        t_s: Some(track.t[k]),
        position_m: Some(p(k)),
        threat: None,
    });
    let req = if margin_m > 0.0 {
        format!(" ({} m margin required)", fmt_num(margin_m))
    } else {
        String::new()
    };
    v.message = match first {
        Some(t) => {
            v.outcome = Outcome::Fail;
            v.first_violation_s = Some(t);
            let depth = if d < 0.0 {
                format!("{} m outside", fmt_num(-d))
            } else {
                format!("{} m inside the edge", fmt_num(d))
            };
            format!(
                "{} leaves the mission area{req} at t = {} s; deepest {depth} at t = {} s",
                track.name,
                fmt_num(t),
                fmt_num(track.t[k])
            )
        }
        None => format!(
            "{} stays inside the mission area{req}, at least {} m from its edge (t = {} s)",
            track.name,
            fmt_num(d),
            fmt_num(track.t[k])
        ),
    };
    if default {
        v.message
            .push_str(" [default check: `sortie check` adds inside-area when the spec has none]");
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(pts: &[(f64, f64, f64)]) -> Track {
        Track {
            name: "u".into(),
            t: std::sync::Arc::new(pts.iter().map(|p| p.0).collect()),
            x: std::sync::Arc::new(pts.iter().map(|p| p.1).collect()),
            y: std::sync::Arc::new(pts.iter().map(|p| p.2).collect()),
            hint: Default::default(),
        }
    }

    const A: Area = Area {
        x_min_m: -10_000.0,
        x_max_m: 10_000.0,
        y_min_m: -10_000.0,
        y_max_m: 10_000.0,
    };

    /// Oracle: dense sampling of the linear path (1 ms steps), written independently of the
    /// segment solution.
    fn dense_first_exit(tk: &Track, margin: f64) -> Option<f64> {
        let end = *tk.t.last().unwrap();
        let mut t = tk.t[0];
        while t <= end {
            let p = tk.position(t);
            let inside = p[0] - A.x_min_m >= margin
                && A.x_max_m - p[0] >= margin
                && p[1] - A.y_min_m >= margin
                && A.y_max_m - p[1] >= margin;
            if !inside {
                return Some(t);
            }
            t += 1e-3;
        }
        None
    }

    #[test]
    fn an_exit_between_samples_is_found_with_its_instant_and_depth() {
        // Crosses y = 10 km at t = 1.5 s, peaks 4.9 km outside at t = 10 s (the case).
        let tk = track(&[
            (0.0, 0.0, 7_000.0),
            (1.0, 0.0, 9_000.0),
            (2.0, 0.0, 11_000.0),
            (10.0, 100.0, 14_900.0),
            (20.0, 0.0, 5_000.0),
        ]);
        let v = check_vehicle(&A, 0.0, &tk, None, false);
        assert_eq!(v.outcome, Outcome::Fail);
        let want = dense_first_exit(&tk, 0.0).unwrap();
        assert!((v.first_violation_s.unwrap() - want).abs() < 2e-3, "{v:?}");
        assert!((v.margin.unwrap() + 4_900.0).abs() < 1e-9);
        assert_eq!(v.worst_s, Some(10.0));
        // With a margin the exit comes earlier (9.5 km at t = 1.25 s).
        let v = check_vehicle(&A, 500.0, &tk, None, false);
        let want = dense_first_exit(&tk, 500.0).unwrap();
        assert!((v.first_violation_s.unwrap() - want).abs() < 2e-3, "{v:?}");
    }

    #[test]
    fn a_path_inside_holds_with_its_least_distance() {
        let tk = track(&[
            (0.0, 0.0, 0.0),
            (5.0, 9_000.0, 0.0),
            (9.0, 9_000.0, -9_500.0),
        ]);
        let v = check_vehicle(&A, 100.0, &tk, None, true);
        assert_eq!(v.outcome, Outcome::Pass);
        assert!(dense_first_exit(&tk, 100.0).is_none());
        assert!((v.margin.unwrap() - 400.0).abs() < 1e-9);
        assert!(v.message.contains("default check"));
        // A diagonal segment between two points inside stays inside (concavity).
        let tk = track(&[(0.0, 9_999.0, 0.0), (1.0, 0.0, 9_999.0)]);
        assert_eq!(
            check_vehicle(&A, 0.0, &tk, None, false).outcome,
            Outcome::Pass
        );
        assert!(dense_first_exit(&tk, 0.0).is_none());
    }
}
