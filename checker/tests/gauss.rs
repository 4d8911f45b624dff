//! Narrow-Gaussian near misses at every angle against the analytic maximum.
//!
//! One Gaussian term (σ from 10 m to 5 km, elliptical and rotated too), one straight segment
//! (10 m to 10 km) at every angle in steps of 7.5°, passing so that the density's maximum on the
//! segment is within ±0.1 % of `fr`. The analytic maximum along a straight segment: in the
//! term's whitened coordinates `z(s) = W (p(s) − μ)` is affine in `s`, so
//! `max f = A · exp(−½ min_s |z(s)|²)` with the minimising `s` in closed form (computed here,
//! independently of the checker). Statements:
//! * `rule always ptem(u) < fr`: verdict right, margin within 1e-4 · fr of `fr − max f`;
//! * `check no_incursion`: margin within 1e-6 · fr of the same.

mod common;

use sortie_checker::{Outcome, check_rule};
use sortie_engine::plan::*;
use sortie_engine::trajectory::{EntityKind, Trajectory};

struct Case {
    sigma: [f64; 2],
    rot: f64,
    len: f64,
    angle: f64,
    /// `max f / fr − 1`.
    excess: f64,
}

/// The analytic maximum of the term along the segment p0 → p1, per m².
fn analytic_max(mu: [f64; 2], sigma: [f64; 2], rot: f64, p0: [f64; 2], p1: [f64; 2]) -> f64 {
    let (s, c) = rot.sin_cos();
    let w = |d: [f64; 2]| {
        [
            (c * d[0] + s * d[1]) / sigma[0],
            (-s * d[0] + c * d[1]) / sigma[1],
        ]
    };
    let z0 = w([p0[0] - mu[0], p0[1] - mu[1]]);
    let dz = w([p1[0] - p0[0], p1[1] - p0[1]]);
    let dd = dz[0] * dz[0] + dz[1] * dz[1];
    let u = (-(z0[0] * dz[0] + z0[1] * dz[1]) / dd).clamp(0.0, 1.0);
    let z = [z0[0] + u * dz[0], z0[1] + u * dz[1]];
    (-(z[0] * z[0] + z[1] * z[1]) / 2.0).exp() / (2.0 * std::f64::consts::PI * sigma[0] * sigma[1])
}

fn run(case: &Case) -> Result<(), String> {
    let mu = [1234.0, -567.0];
    let peak = 1.0 / (2.0 * std::f64::consts::PI * case.sigma[0] * case.sigma[1]);
    // The segment's direction and its closest point: offset perpendicular (in world
    // coordinates) by a distance where the density is about half the peak; the foot of the
    // perpendicular at 37 % of the segment.
    let dir = [case.angle.cos(), case.angle.sin()];
    let nrm = [-dir[1], dir[0]];
    let off = 1.1774 * case.sigma[0].min(case.sigma[1]);
    let foot = [mu[0] + off * nrm[0], mu[1] + off * nrm[1]];
    let p0 = [
        foot[0] - 0.37 * case.len * dir[0],
        foot[1] - 0.37 * case.len * dir[1],
    ];
    let p1 = [
        foot[0] + 0.63 * case.len * dir[0],
        foot[1] + 0.63 * case.len * dir[1],
    ];
    let fmax = analytic_max(mu, case.sigma, case.rot, p0, p1);
    let fr = fmax / (1.0 + case.excess);
    let _ = peak;
    let mut plan = common::plan(
        vec![],
        vec![Threat {
            name: "g".into(),
            kind: ThreatKind::Gaussian {
                mean: MeanLaw::Fixed { at_m: mu },
                sigma: SigmaLaw::Fixed {
                    sigma_m: case.sigma,
                },
                rotation_rad: case.rot,
            },
            active: None,
        }],
    );
    plan.map.fr_per_m2 = fr;
    plan.map.fmax_per_m2 = None;
    let t_end = case.len / 50.0;
    let tr = Trajectory {
        entity: "u".into(),
        kind: EntityKind::Vehicle,
        samples: vec![common::sample(0.0, p0), common::sample(t_end, p1)].into(),
        decisions: Default::default(),
    };
    let want = (fr - fmax) * 1e6; // per km²
    // The rule.
    let rule = common::rule(
        "clear",
        Formula::Always {
            window: None,
            body: Box::new(Formula::Compare {
                lhs: Signal::Ptem("u".into()),
                op: CmpOp::Lt,
                rhs: Signal::Const(fr),
                unit: Unit::PerSquareMetre,
            }),
        },
        1,
    );
    let flight = common::flight(vec![tr.clone()]);
    let v = check_rule(&plan, &flight, &rule);
    let want_outcome = if want > 0.0 {
        Outcome::Pass
    } else {
        Outcome::Fail
    };
    if v.outcome != want_outcome {
        return Err(format!(
            "rule: {:?} (want {want_outcome:?}): {v:?}",
            v.outcome
        ));
    }
    let m = v.margin.ok_or("no margin")?;
    let tol = 1e-4 * fr * 1e6;
    if (m - want).abs() > tol {
        return Err(format!(
            "rule margin {m} vs analytic {want} /km² (off by {:.3e} fr, tolerance 1e-4 fr)",
            (m - want).abs() / (fr * 1e6)
        ));
    }
    // The property.
    let track = sortie_checker::track::Track::from_trajectory(&tr);
    let p = sortie_checker::properties::incursion::check_vehicle(&plan, &track, common::loc(2));
    let m = p.margin.ok_or("no property margin")?;
    let tol = 1e-6 * fr * 1e6;
    if (m - want).abs() > tol {
        return Err(format!(
            "no-incursion margin {m} vs analytic {want} /km² (off by {:.3e} fr, tolerance 1e-6 fr)",
            (m - want).abs() / (fr * 1e6)
        ));
    }
    Ok(())
}

#[test]
fn near_misses_of_narrow_gaussians_at_every_angle_are_within_tolerance() {
    let mut failures = Vec::new();
    let mut n = 0;
    for sigma in [10.0, 25.0, 100.0, 1000.0, 5000.0] {
        for (ratio, rot) in [(1.0, 0.0), (0.4, 0.7)] {
            for len in [10.0, 200.0, 1000.0, 10_000.0] {
                for k in 0..24 {
                    for excess in [-1e-3, 1e-3] {
                        let case = Case {
                            sigma: [sigma, sigma * ratio],
                            rot,
                            len,
                            angle: k as f64 * 7.5f64.to_radians(),
                            excess,
                        };
                        n += 1;
                        if let Err(e) = run(&case) {
                            failures.push(format!(
                                "σ {:?}, rot {rot}, len {len}, angle {:.1}°, excess {excess}: {e}",
                                case.sigma,
                                case.angle.to_degrees()
                            ));
                        }
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {n} cases off:\n{}",
        failures.len(),
        failures[..failures.len().min(20)].join("\n")
    );
}
