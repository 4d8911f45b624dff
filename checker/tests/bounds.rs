//! Property tests of the certified PTEM segment bound. Statements:
//! * forall map m, segment s, point p on s: f(p) <= upper(m, s) (the bound is sound);
//! * forall m, s: the value branch and bound reports is attained on s and ≤ its bound;
//! * forall m, s, p on s: lower(m, s) <= f(p) (the lower bound, for `ptem(u) > c` rules, is sound).
//!
//! Run longer with `PROPTEST_CASES=100000 cargo test -p sortie-checker --test bounds`.

use proptest::prelude::*;
use sortie_checker::threat_bound::ThreatBounds;
use sortie_engine::plan::*;

fn threat() -> impl Strategy<Value = Threat> {
    let gauss = (
        -2000.0..2000.0f64,
        -2000.0..2000.0f64,
        50.0..1500.0f64,
        50.0..1500.0f64,
        -3.2..3.2f64,
        prop_oneof![Just(None), (-20.0..20.0f64, -20.0..20.0f64).prop_map(Some)],
        prop_oneof![
            Just(None),
            (100.0..2000.0f64, 50.0..1500.0f64, 50.0..1500.0f64).prop_map(Some)
        ],
    )
        .prop_map(|(x, y, sx, sy, rot, vel, key)| {
            let mean = match vel {
                None => MeanLaw::Fixed { at_m: [x, y] },
                Some((vx, vy)) => MeanLaw::Velocity {
                    at_m: [x, y],
                    velocity_mps: [vx, vy],
                },
            };
            let sigma = match key {
                None => SigmaLaw::Fixed { sigma_m: [sx, sy] },
                Some((t, sx2, sy2)) => SigmaLaw::Keyframes {
                    keys: vec![
                        Keyframe {
                            t_s: 0.0,
                            value: [sx, sy],
                        },
                        Keyframe {
                            t_s: t,
                            value: [sx2, sy2],
                        },
                    ],
                },
            };
            ThreatKind::Gaussian {
                mean,
                sigma,
                rotation_rad: rot,
            }
        });
    let uniform = (
        -2000.0..2000.0f64,
        -2000.0..2000.0f64,
        10.0..3000.0f64,
        10.0..3000.0f64,
    )
        .prop_map(|(x, y, w, h)| ThreatKind::Uniform {
            x_min_m: x,
            x_max_m: x + w,
            y_min_m: y,
            y_max_m: y + h,
        });
    let active = prop_oneof![
        Just(None),
        (0.0..500.0f64, 0.0..500.0f64).prop_map(|(a, w)| Some(Window {
            start_s: a,
            end_s: a + w
        }))
    ];
    (prop_oneof![3 => gauss, 1 => uniform], active).prop_map(|(kind, active)| Threat {
        name: "t".into(),
        kind,
        active,
    })
}

fn map() -> impl Strategy<Value = ThreatMap> {
    proptest::collection::vec(threat(), 1..5).prop_map(|threats| ThreatMap {
        fmax_per_m2: None,
        fr_per_m2: 2.5e-8,
        threats,
        zones: vec![],
        collision: None,
    })
}

proptest! {
    #[test]
    fn the_segment_bound_dominates_every_point_of_the_segment(
        m in map(),
        (ax, ay, bx, by) in (-3000.0..3000.0f64, -3000.0..3000.0f64, -3000.0..3000.0f64, -3000.0..3000.0f64),
        (t0, dt) in (0.0..800.0f64, 0.1..60.0f64),
        ws in proptest::collection::vec(0.0..=1.0f64, 16),
    ) {
        let tb = ThreatBounds::new(&m);
        let t1 = t0 + dt;
        // tol = 0: the search only stops on its budget, so `upper` is the interval bound itself.
        let r = tb.max_on_segment([ax, ay], [bx, by], t0, t1, 0.0, 64);
        prop_assert!(r.upper >= r.value);
        prop_assert!(r.t_s >= t0 && r.t_s <= t1);
        for w in ws {
            let t = t0 + w * dt;
            let p = [ax + w * (bx - ax), ay + w * (by - ay)];
            let v = tb.value(p, t);
            prop_assert!(v <= r.upper * (1.0 + 1e-12) + 1e-300, "f = {v} above the bound {} at w = {w}", r.upper);
        }
        let at = r.t_s;
        let w = (at - t0) / (t1 - t0);
        let v = tb.value([ax + w * (bx - ax), ay + w * (by - ay)], at);
        prop_assert!((v - r.value).abs() <= 1e-9 * r.value.abs().max(1e-300));
    }
}

proptest! {
    /// forall m, s, p on s: lower(m, s) <= f(p) <= upper(m, s) — the certified bounds bracket
    /// the true value, over the whole segment and over random sub-intervals of it; on a
    /// degenerate box the lower bound is the density itself (to rounding).
    #[test]
    fn the_certified_bounds_bracket_the_value_on_every_segment(
        m in map(),
        (ax, ay, bx, by) in (-3000.0..3000.0f64, -3000.0..3000.0f64, -3000.0..3000.0f64, -3000.0..3000.0f64),
        (t0, dt) in (0.0..800.0f64, 0.1..60.0f64),
        (c0, c1) in (0.0..=1.0f64, 0.0..=1.0f64),
        ws in proptest::collection::vec(0.0..=1.0f64, 16),
    ) {
        let tb = ThreatBounds::new(&m);
        let t1 = t0 + dt;
        let lo = tb.min_on_segment([ax, ay], [bx, by], t0, t1, 0.0, 64);
        let hi = tb.max_on_segment([ax, ay], [bx, by], t0, t1, 0.0, 64);
        prop_assert!(lo.lower <= lo.value && lo.lower >= 0.0, "{lo:?}");
        prop_assert!(lo.t_s >= t0 && lo.t_s <= t1);
        let (s0, s1) = (t0 + c0.min(c1) * dt, t0 + c0.max(c1) * dt);
        let (sub_lo, sub_hi) = (tb.segment_lower([ax, ay], [bx, by], t0, t1, s0, s1), tb.segment_bound([ax, ay], [bx, by], t0, t1, s0, s1));
        for w in ws {
            let t = t0 + w * dt;
            let p = [ax + w * (bx - ax), ay + w * (by - ay)];
            let v = tb.value(p, t);
            prop_assert!(lo.lower <= v * (1.0 + 1e-12) + 1e-300, "f = {v} below the lower bound {} at w = {w}", lo.lower);
            prop_assert!(v <= hi.upper * (1.0 + 1e-12) + 1e-300, "f = {v} above the upper bound {} at w = {w}", hi.upper);
            let pl = tb.point_lower(p, t);
            prop_assert!(pl <= v && pl >= v * (1.0 - 1e-9), "point lower {pl} vs f = {v}");
            // The same point inside the sub-interval, if it is.
            let ts = s0 + w * (s1 - s0);
            let ws_ = (ts - t0) / dt;
            let ps = [ax + ws_ * (bx - ax), ay + ws_ * (by - ay)];
            let vs = tb.value(ps, ts);
            prop_assert!(sub_lo <= vs * (1.0 + 1e-12) + 1e-300 && vs <= sub_hi * (1.0 + 1e-12) + 1e-300, "{sub_lo} <= {vs} <= {sub_hi}");
        }
        // The least value found is attained where it says (same arithmetic as the search, so a
        // uniform term's edge is on the same side).
        let w = (lo.t_s - t0) / (t1 - t0);
        let v = tb.value([ax + w * (bx - ax), ay + w * (by - ay)], lo.t_s);
        prop_assert!((v - lo.value).abs() <= 1e-9 * lo.value.abs().max(1e-300));
    }
}
