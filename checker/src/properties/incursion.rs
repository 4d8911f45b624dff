//! P0001: no restricted incursion, per vehicle, in continuous time.

use crate::codes;
use crate::geometry::segment_vs_zone;
use crate::render::fmt_num;
use crate::threat_bound::ThreatBounds;
use crate::track::Track;
use crate::verdict::{Outcome, Verdict, Witness};
use sortie_engine::plan::{Plan, SourceLoc, Window, per_m2_to_per_km2};

/// Check one vehicle's track. `tol` is the PTEM tolerance per m² (certified bound within it).
pub fn check_vehicle(plan: &Plan, track: &Track, loc: SourceLoc) -> Verdict {
    let name = format!("no_incursion({})", track.name);
    let mut v = Verdict::new(&name, "no_incursion", codes::NO_INCURSION, Some(loc));
    let fr = plan.map.fr_per_m2;
    let bounds = ThreatBounds::new(&plan.map);
    let tol = fr.abs() * crate::rules::PTEM_REL_TOL;
    let n = track.t.len();
    // PTEM part: worst margin and first reaching of fr.
    let mut worst = (f64::INFINITY, track.t[0], [track.x[0], track.y[0]]);
    let mut first: Option<f64> = None;
    let seg = |k: usize| {
        (
            [track.x[k], track.y[k]],
            [track.x[k + 1], track.y[k + 1]],
            track.t[k],
            track.t[k + 1],
        )
    };
    if !bounds.is_empty() {
        // Pass 1: the largest sampled value is attained, so only segments whose certified bound
        // exceeds it can hold the maximum (most segments are settled by one bound evaluation).
        let values: Vec<f64> = (0..n)
            .map(|k| bounds.value([track.x[k], track.y[k]], track.t[k]))
            .collect();
        let (mut k_best, mut f_best) = (0, f64::NEG_INFINITY);
        for (k, v) in values.iter().enumerate() {
            if *v > f_best {
                (k_best, f_best) = (k, *v);
            }
        }
        let mut t_best = track.t[k_best];
        let mut upper = f_best;
        for k in 0..n.saturating_sub(1) {
            let (p0, p1, t0, t1) = seg(k);
            let ub = bounds.segment_bound(p0, p1, t0, t1, t0, t1);
            if ub <= f_best + tol {
                upper = upper.max(ub.min(f_best + tol));
                continue;
            }
            let m = bounds.max_on_segment_above(p0, p1, t0, t1, f_best, tol, 200);
            if m.value > f_best {
                (f_best, t_best) = (m.value, m.t_s);
            }
            upper = upper.max(m.upper);
        }
        upper = upper.max(f_best);
        worst = (fr - upper, t_best, track.position(t_best));
        // Pass 2: the first instant at or above fr, in time order.
        if upper >= fr {
            for (k, &v_k) in values.iter().enumerate().take(n.saturating_sub(1)) {
                let (p0, p1, t0, t1) = seg(k);
                if v_k >= fr {
                    first = Some(t0);
                    break;
                }
                if bounds.segment_bound(p0, p1, t0, t1, t0, t1) >= fr
                    && let Some(t) =
                        bounds.first_reaching(p0, p1, t0, t1, fr, 1e-6 * (t1 - t0).max(1e-9))
                {
                    first = Some(t);
                    break;
                }
            }
            if first.is_none() && values[n - 1] >= fr {
                first = Some(track.t[n - 1]);
            }
            // Only the certified bound reached fr (within tol): report the worst instant.
            if first.is_none() {
                first = Some(t_best);
            }
        }
    }
    // Hard zones: exact entry per segment, inside each zone's active window.
    let mut zone_worst: Option<(f64, f64, String)> = None; // (clearance, t, zone)
    let mut zone_first: Option<(f64, String)> = None;
    for z in &plan.map.zones {
        for k in 0..n.saturating_sub(1).max(usize::from(n == 1)) {
            let (a, b, t0, t1) = if n == 1 {
                (
                    [track.x[0], track.y[0]],
                    [track.x[0], track.y[0]],
                    track.t[0],
                    track.t[0],
                )
            } else {
                seg(k)
            };
            let Some((c0, c1)) = clip(z.active, t0, t1) else {
                continue;
            };
            let (pa, pb) = (track.position(c0), track.position(c1));
            let (pa, pb) = if n == 1 { (a, b) } else { (pa, pb) };
            let c = segment_vs_zone(&z.shape, pa, pb);
            let t_at = c0 + c.at * (c1 - c0);
            if zone_worst.as_ref().is_none_or(|w| c.clearance_m < w.0) {
                zone_worst = Some((c.clearance_m, t_at, z.name.clone()));
            }
            if let Some(e) = c.entry {
                let te = c0 + e * (c1 - c0);
                if zone_first.as_ref().is_none_or(|f| te < f.0) {
                    zone_first = Some((te, z.name.clone()));
                }
            }
        }
    }
    let ptem_fail = worst.0 <= 0.0; // f < fr is strict
    let zone_fail = zone_first.is_some();
    let ptem_first = first;
    v.outcome = if ptem_fail || zone_fail {
        Outcome::Fail
    } else {
        Outcome::Pass
    };
    let firsts = [ptem_first, zone_first.as_ref().map(|z| z.0)];
    v.first_violation_s = firsts.iter().flatten().copied().reduce(f64::min);
    if zone_fail && (!ptem_fail || zone_first.as_ref().map(|z| z.0) <= ptem_first) {
        let (clear, t, zone) = zone_worst.clone().unwrap_or((0.0, 0.0, String::new()));
        v.margin = Some(clear);
        v.unit = "m".into();
        v.worst_s = Some(t);
        let (te, zname) = zone_first.clone().unwrap_or_default();
        v.witness = Some(Witness {
            vehicles: vec![track.name.clone()],
            t_s: Some(te),
            position_m: Some(track.position(te)),
            threat: Some(zname.clone()),
        });
        v.message = format!(
            "{} enters hard zone `{zname}` at t = {} s (deepest {} m inside, zone `{zone}`)",
            track.name,
            fmt_num(te),
            fmt_num(-clear)
        );
    } else if bounds.is_empty() {
        v.unit = "m".into();
        v.margin = zone_worst.as_ref().map(|z| z.0);
        v.worst_s = zone_worst.as_ref().map(|z| z.1);
        v.witness = Some(Witness {
            vehicles: vec![track.name.clone()],
            threat: zone_worst.as_ref().map(|z| z.2.clone()),
            ..Witness::default()
        });
        v.message = format!("{} stays outside every hard zone", track.name);
    } else {
        v.margin = Some(per_m2_to_per_km2(worst.0));
        v.unit = "/km^2".into();
        v.worst_s = Some(worst.1);
        let threat = bounds
            .dominant_term(worst.2, worst.1)
            .map(|(n, _)| n.to_string());
        let wt = if ptem_fail {
            ptem_first.unwrap_or(worst.1)
        } else {
            worst.1
        };
        v.witness = Some(Witness {
            vehicles: vec![track.name.clone()],
            t_s: Some(wt),
            position_m: Some(track.position(wt)),
            threat: threat.clone(),
        });
        let zone_note = zone_worst.as_ref().map_or(String::new(), |z| {
            format!("; nearest hard zone `{}` {} m away", z.2, fmt_num(z.0))
        });
        v.message = if ptem_fail {
            format!(
                "{} reaches the restricted level fr at t = {} s; worst {} /km^2 above fr at t = {} s (threat `{}`)",
                track.name,
                fmt_num(wt),
                fmt_num(-per_m2_to_per_km2(worst.0)),
                fmt_num(worst.1),
                threat.unwrap_or_default()
            )
        } else {
            format!(
                "{} stays below fr with margin {} /km^2{zone_note}",
                track.name,
                fmt_num(per_m2_to_per_km2(worst.0))
            )
        };
    }
    v
}

fn clip(active: Option<Window>, t0: f64, t1: f64) -> Option<(f64, f64)> {
    match active {
        None => Some((t0, t1)),
        Some(w) => {
            let (a, b) = (t0.max(w.start_s), t1.min(w.end_s));
            (a <= b).then_some((a, b))
        }
    }
}
