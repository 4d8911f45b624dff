//! P0006: every pdf term of the map integrates to 1 over the plane, and every distribution of
//! the flight's predictions sums to 1 ([`check_predictions`]).
//!
//! Gaussian terms: composite 8-point Gauss–Legendre over an axis-aligned box of ±10 σ_max around
//! the mean (the mass outside is below 1e-20), 24 × 24 panels, at t = 0 and at every keyframe time.
//! Uniform terms: the area must be positive and finite (then the integral is exactly 1).

use crate::codes;
use crate::render::fmt_num;
use crate::verdict::{Outcome, Verdict, Witness};
use sortie_engine::plan::{MeanLaw, Plan, SigmaLaw, SourceLoc, Threat, ThreatKind, ThreatMap};
use sortie_engine::trajectory::Flight;

const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
];

/// Numerical integral of one term over the plane at time `t`.
pub fn integrate_term(th: &Threat, t: f64) -> f64 {
    match &th.kind {
        ThreatKind::Uniform {
            x_min_m,
            x_max_m,
            y_min_m,
            y_max_m,
        } => {
            let area = (x_max_m - x_min_m) * (y_max_m - y_min_m);
            if area > 0.0 && area.is_finite() {
                area * (1.0 / area)
            } else {
                0.0
            }
        }
        ThreatKind::Gaussian { mean, sigma, .. } => {
            let mu = mean.at(t);
            let s = sigma.at(t);
            let half = 10.0 * s[0].max(s[1]);
            if !(s[0] > 0.0 && s[1] > 0.0 && half.is_finite()) {
                return f64::NAN;
            }
            // Evaluate the term alone, as the checker's bound does at a point.
            let map = ThreatMap {
                fmax_per_m2: None,
                fr_per_m2: 1.0,
                threats: vec![Threat {
                    active: None,
                    ..th.clone()
                }],
                zones: vec![],
                collision: None,
            };
            let tb = crate::threat_bound::ThreatBounds::new(&map);
            let panels = 24;
            let h = 2.0 * half / f64::from(panels);
            let mut total = 0.0;
            for py in 0..panels {
                let y0 = mu[1] - half + f64::from(py) * h;
                let mut row = 0.0;
                for px in 0..panels {
                    let x0 = mu[0] - half + f64::from(px) * h;
                    for (xi, wx) in GL8 {
                        let x = x0 + 0.5 * h * (xi + 1.0);
                        for (yi, wy) in GL8 {
                            let y = y0 + 0.5 * h * (yi + 1.0);
                            row += wx * wy * tb.value([x, y], t);
                        }
                    }
                }
                total += row;
            }
            total * 0.25 * h * h
        }
    }
}

fn check_times(th: &Threat) -> Vec<f64> {
    let mut ts = vec![0.0];
    if let ThreatKind::Gaussian { mean, sigma, .. } = &th.kind {
        if let MeanLaw::Keyframes { keys } = mean {
            ts.extend(keys.iter().map(|k| k.t_s));
        }
        if let SigmaLaw::Keyframes { keys } = sigma {
            ts.extend(keys.iter().map(|k| k.t_s));
        }
    }
    ts.sort_by(f64::total_cmp);
    ts.dedup();
    ts
}

pub fn check(plan: &Plan, tolerance: f64, loc: Option<SourceLoc>) -> Verdict {
    let mut v = Verdict::new("normalisation", "normalisation", codes::NORMALISATION, loc);
    let mut worst: Option<(f64, f64, &str)> = None; // (|I − 1|, t, term)
    for th in &plan.map.threats {
        for t in check_times(th) {
            let i = integrate_term(th, t);
            let err = if i.is_finite() {
                (i - 1.0).abs()
            } else {
                f64::INFINITY
            };
            if worst.is_none_or(|w| err > w.0) {
                worst = Some((err, t, &th.name));
            }
        }
    }
    let Some((err, t, name)) = worst else {
        v.message = "the map has no pdf terms".into();
        v.margin = Some(tolerance);
        v.unit = "1".into();
        return v;
    };
    v = v.with_margin(tolerance - err, "1");
    v.worst_s = Some(t);
    v.witness = Some(Witness {
        threat: Some(name.to_string()),
        t_s: Some(t),
        ..Witness::default()
    });
    v.message = if v.outcome == Outcome::Pass {
        format!(
            "every pdf term integrates to 1 within {} (worst `{name}`: {} off)",
            fmt_num(tolerance),
            fmt_num(err)
        )
    } else {
        v.first_violation_s = Some(t);
        format!(
            "term `{name}` integrates to 1 ± {} at t = {} s (tolerance {})",
            fmt_num(err),
            fmt_num(t),
            fmt_num(tolerance)
        )
    };
    v
}

/// P0006 over the flight's Brownian-bridge predictions ([B] §2.4: the
/// truncated pdf and altitude marginal are normalised): at every predicted instant the truncated, renormalised horizontal pdf (B-(16)) and
/// the discretised altitude marginal (B-(21)) each sum to 1 within `tolerance`. An instant whose
/// Ω(t) carried no mass has an empty pdf and fails (B-6). The message reports the mass the
/// bridge Gaussian had in Ω(t) before renormalisation (B-(15)'s denominator).
pub fn check_predictions(
    plan: &Plan,
    flight: &Flight,
    tolerance: f64,
    loc: Option<SourceLoc>,
) -> Vec<Verdict> {
    let mut out = Vec::new();
    for p in &plan.predictions {
        let name = format!("normalisation({})", p.name);
        let Some(pred) = flight.predictions.iter().find(|q| q.name == p.name) else {
            out.push(Verdict::error(
                &name,
                "normalisation",
                codes::NORMALISATION,
                loc,
                format!(
                    "no prediction output for `{}` (recorded trajectories carry none)",
                    p.name
                ),
            ));
            continue;
        };
        let mut v = Verdict::new(&name, "normalisation", codes::NORMALISATION, loc);
        if pred.instants.is_empty() {
            v.message = format!(
                "prediction `{}` has no interior instants: nothing to normalise",
                p.name
            );
            v.margin = Some(tolerance);
            v.unit = "1".into();
            out.push(v);
            continue;
        }
        // (error, t, what, μ) of the worst sum; the least mass in Ω(t) and when.
        let mut worst: Option<(f64, f64, &str, [f64; 3])> = None;
        let mut first_bad: Option<f64> = None;
        let mut least_mass = (f64::INFINITY, 0.0);
        for inst in &pred.instants {
            let h: f64 = inst.cells.iter().map(|c| c.mass).sum();
            let z: f64 = inst.altitude.masses.iter().sum();
            for (sum, what) in [(h, "horizontal pdf"), (z, "altitude marginal")] {
                let err = if sum.is_finite() {
                    (sum - 1.0).abs()
                } else {
                    f64::INFINITY
                };
                if err > tolerance && first_bad.is_none() {
                    first_bad = Some(inst.t_s);
                }
                if worst.is_none_or(|w| err > w.0) {
                    worst = Some((err, inst.t_s, what, inst.mu_m));
                }
            }
            if inst.mass_in_omega < least_mass.0 {
                least_mass = (inst.mass_in_omega, inst.t_s);
            }
        }
        let Some((err, t, what, mu)) = worst else {
            continue;
        };
        v = v.with_margin(tolerance - err, "1");
        v.worst_s = Some(t);
        v.witness = Some(Witness {
            vehicles: vec![p.name.clone()],
            t_s: Some(t),
            position_m: Some([mu[0], mu[1]]),
            threat: None,
        });
        let masses: Vec<String> = pred
            .instants
            .iter()
            .map(|i| format!("{} s: {}", fmt_num(i.t_s), fmt_num(i.mass_in_omega)))
            .collect();
        if v.outcome == Outcome::Pass {
            v.message = format!(
                "prediction `{}`: the horizontal pdf and the altitude marginal sum to 1 within {} at all {} instants (worst {} off, {} at t = {} s); mass in Ω(t) before renormalisation {}",
                p.name,
                fmt_num(tolerance),
                pred.instants.len(),
                fmt_num(err),
                what,
                fmt_num(t),
                masses.join(", ")
            );
        } else {
            v.first_violation_s = first_bad;
            v.message = format!(
                "prediction `{}`: the {what} at t = {} s sums to 1 ± {} (tolerance {}){}; mass in Ω(t) before renormalisation {}",
                p.name,
                fmt_num(t),
                fmt_num(err),
                fmt_num(tolerance),
                if least_mass.0 == 0.0 {
                    format!(" — Ω({} s) carries no mass", fmt_num(least_mass.1))
                } else {
                    String::new()
                },
                masses.join(", ")
            );
        }
        out.push(v);
    }
    out
}
