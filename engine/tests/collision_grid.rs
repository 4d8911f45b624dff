//! The shared §8.1.4 collision field (`world::ptem::CollisionField`, issue 16) against the
//! brute-force scan it replaced: every other vehicle's term pushed one by one
//! (`Ptem::push_circular`).
//!
//! - forall swarm s, vehicle i, point p, time t, grid cell size: the map with the field gives
//!   the bits of the map with the pushed terms (value, gradient, Hessian, snapshots with and
//!   without the guidance cutoff, the collision look-ahead peak, with and without a floor, disk
//!   minima, term values, the 3σ subset);
//! - forall such s, points ps, t: `Ptem::values_into(ps, t)` (the batch of the loop's exposure,
//!   its `exp` vectorised) gives each point's `Ptem::value(p, t)` bits, on both maps and on the
//!   base map;
//! - forall such s, p, t: every term that is not exactly 0 at (p, t) is among the grid's
//!   candidates (`CollisionField::terms_near`), which come in ascending term order — the
//!   summation order of the scan;
//! - every shipped spec with collision terms and more than one vehicle, and generated swarms,
//!   fly to the same bytes with the field and with the scan (`FlyOptions::collision_brute_force`),
//!   at one and at two threads.
//!
//! Points are drawn on the grid's cell boundaries and at the reach's edge as well as at random.
//! Run longer with `PROPTEST_CASES=10000 cargo test -p sortie-engine --test collision_grid`.

mod common;
#[path = "common/specs.rs"]
mod specs;
#[path = "common/swarm.rs"]
mod swarm;

use proptest::prelude::*;
use sortie_engine::plan::{MeanLaw, Plan, collision_sigma_m};
use sortie_engine::world::ptem::CollisionField;
use sortie_engine::{FlyOptions, Ptem, fly_with};
use specs::spec_plan;
use std::sync::Arc;
use swarm::swarm_plan;

/// A map with two threats near the swarm (so sums mix threat and collision terms) and fr of
/// Ch. 7/8.
fn base_map() -> sortie_engine::plan::ThreatMap {
    let mut m = common::ch4_map();
    m.threats.truncate(2);
    m.fr_per_m2 = 0.025e-6;
    m.fmax_per_m2 = Some(0.01e-6);
    m
}

fn bits2(a: [f64; 2]) -> [u64; 2] {
    [a[0].to_bits(), a[1].to_bits()]
}

fn bits22(h: [[f64; 2]; 2]) -> [u64; 4] {
    [
        h[0][0].to_bits(),
        h[0][1].to_bits(),
        h[1][0].to_bits(),
        h[1][1].to_bits(),
    ]
}

/// The two maps of vehicle `me`: the field's and the brute-force one.
fn maps(laws: &[MeanLaw], sigma: f64, t_b: f64, me: usize) -> (Ptem, Ptem, Arc<CollisionField>) {
    maps_with_cell(laws, sigma, t_b, me, f64::INFINITY)
}

/// [`maps`] with the grid's cells `cell` wide (the reach when larger).
fn maps_with_cell(
    laws: &[MeanLaw],
    sigma: f64,
    t_b: f64,
    me: usize,
    cell: f64,
) -> (Ptem, Ptem, Arc<CollisionField>) {
    let base = Ptem::new(&base_map());
    let field = Arc::new(CollisionField::with_cell(laws.to_vec(), sigma, t_b, cell));
    let mut with_field = base.clone();
    with_field.set_collision_field(field.clone(), Some(me));
    let mut brute = base;
    for (j, law) in laws.iter().enumerate() {
        if j != me {
            brute.push_circular(law.clone(), sigma);
        }
    }
    (with_field, brute, field)
}

/// Mean laws: positions, velocities (the loop's law: position at `t_b`, moving).
fn laws_of(pos: &[[f64; 2]], vel: &[[f64; 2]], t_b: f64) -> Vec<MeanLaw> {
    pos.iter()
        .zip(vel)
        .map(|(p, v)| MeanLaw::Velocity {
            at_m: [p[0] - v[0] * t_b, p[1] - v[1] * t_b],
            velocity_mps: *v,
        })
        .collect()
}

/// Every comparison of the module docs at one point and time.
#[track_caller]
fn check_point(a: &Ptem, b: &Ptem, field: &CollisionField, me: usize, p: [f64; 2], t: f64) {
    assert_eq!(
        a.value(p, t).to_bits(),
        b.value(p, t).to_bits(),
        "value at {p:?}, {t}"
    );
    assert_eq!(
        bits2(a.gradient(p, t)),
        bits2(b.gradient(p, t)),
        "gradient at {p:?}"
    );
    assert_eq!(
        bits22(a.hessian(p, t)),
        bits22(b.hessian(p, t)),
        "hessian at {p:?}"
    );
    let eps = 1e-9 * 0.01e-6;
    for (sa, sb) in [
        (a.snapshot(t), b.snapshot(t)),
        (
            a.snapshot_with_cutoff(t, eps),
            b.snapshot_with_cutoff(t, eps),
        ),
        // A cutoff so large that every collision term is below it everywhere.
        (
            a.snapshot_with_cutoff(t, 1.0),
            b.snapshot_with_cutoff(t, 1.0),
        ),
    ] {
        assert_eq!(
            sa.value(p).to_bits(),
            sb.value(p).to_bits(),
            "snapshot value at {p:?}"
        );
        let (fa, ga) = sa.value_gradient(p);
        let (fb, gb) = sb.value_gradient(p);
        assert_eq!((fa.to_bits(), bits2(ga)), (fb.to_bits(), bits2(gb)));
        assert_eq!(bits22(sa.hessian(p)), bits22(sb.hessian(p)));
        assert_eq!(sa.cutoff_bound().to_bits(), sb.cutoff_bound().to_bits());
        assert_eq!(sa.region(p), sb.region(p));
    }
    for v in [[0.0, 0.0], [25.0, -3.0], [-40.0, 31.0]] {
        for dt in [3.0, 9.0] {
            let peak = b.collision_peak_along(p, v, t, dt);
            assert_eq!(
                a.collision_peak_along(p, v, t, dt).to_bits(),
                peak.to_bits(),
                "peak along from {p:?} at {v:?}"
            );
            // With a floor (the look-ahead's map value ahead): the scan's `floor.max(peak)`,
            // for floors at, around and far below the peak, zero, subnormal and NaN.
            for floor in [
                0.0,
                -0.0,
                f64::NAN,
                1e-310,
                1e-295,
                1e-200,
                1e-30,
                1.0,
                peak,
                peak * (1.0 + 1e-15),
                peak * (1.0 - 1e-15),
                peak * 0.5,
                peak * 1e-9,
                b.value(p, t),
            ] {
                assert_eq!(
                    a.collision_peak_along_above(p, v, t, dt, floor).to_bits(),
                    floor.max(peak).to_bits(),
                    "peak along from {p:?} at {v:?} above {floor:e}"
                );
            }
        }
    }
    // The grid's candidates hold every term that is not exactly 0 here, ascending.
    let near = field.terms_near(p, t, Some(me));
    assert!(near.windows(2).all(|w| w[0] < w[1]), "ascending: {near:?}");
    let tv = b.term_values(p, t);
    let tva: Vec<u64> = a.term_values(p, t).iter().map(|v| v.to_bits()).collect();
    assert_eq!(tva, tv.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    let n_map = tv.len() - (field.len() - 1);
    for (k, v) in tv[n_map..].iter().enumerate() {
        let j = if k < me { k } else { k + 1 };
        if *v != 0.0 {
            assert!(
                near.contains(&j),
                "term {j} = {v:e} at {p:?} not a candidate"
            );
        }
    }
}

/// Positions, velocities, σ, build time, the vehicle, the points to check.
type Case = (Vec<[f64; 2]>, Vec<[f64; 2]>, f64, f64, usize, Vec<[f64; 2]>);

/// A swarm, its build time and the points to check.
fn arb_case() -> impl Strategy<Value = Case> {
    (2usize..40, 20.0..2000.0f64, 0.0..600.0f64).prop_flat_map(|(n, sigma, t_b)| {
        let reach = sigma * 1500f64.sqrt();
        (
            // Means: some on the lattice of the grid's cells (origin = the least mean, cell =
            // the reach; the first mean is pinned at (−6, −6) reaches, the least possible, so
            // the origin is there), the rest anywhere.
            prop::collection::vec(
                prop_oneof![
                    (-6i32..6, -6i32..6)
                        .prop_map(move |(i, j)| [i as f64 * reach, j as f64 * reach]),
                    (-6.0..6.0f64, -6.0..6.0f64).prop_map(move |(x, y)| [x * reach, y * reach]),
                ],
                n,
            )
            .prop_map(move |mut v| {
                v[0] = [-6.0 * reach, -6.0 * reach];
                v
            }),
            prop::collection::vec(
                (-50.0..50.0f64, -50.0..50.0f64).prop_map(|(x, y)| [x, y]),
                n,
            ),
            Just(sigma),
            Just(t_b),
            0..n,
            prop::collection::vec(
                prop_oneof![
                    (-8i32..8, -8i32..8)
                        .prop_map(move |(i, j)| [i as f64 * reach, j as f64 * reach]),
                    (-8.0..8.0f64, -8.0..8.0f64).prop_map(move |(x, y)| [x * reach, y * reach]),
                ],
                6,
            ),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// forall swarm, vehicle, point, time, cell size: field map bits == pushed-terms map bits.
    /// Cells of the reach (`CollisionField::new`), of a fraction of it down to 1/50 (the
    /// guidance cutoff radius of the loop's grid is ≈ 1/5), or of the cutoff radius of the
    /// guidance eps (`CollisionField::with_cutoff`, what the loop builds).
    #[test]
    fn field_map_has_the_bits_of_the_pushed_terms(
        (pos, vel, sigma, t_b, me, pts) in arb_case(),
        dts in prop::collection::vec(-20.0..20.0f64, 3),
        cell_frac in prop_oneof![Just(f64::INFINITY), 0.02..1.0f64, Just(-1.0)],
    ) {
        let laws = laws_of(&pos, &vel, t_b);
        let reach = sigma * 1500f64.sqrt();
        let (a, b, field) = if cell_frac < 0.0 {
            let (a, b, _) = maps(&laws, sigma, t_b, me);
            let eps = 1e-9 * 0.01e-6;
            let field = Arc::new(CollisionField::with_cutoff(laws.clone(), sigma, t_b, eps));
            let mut a = a;
            a.set_collision_field(field.clone(), Some(me));
            (a, b, field)
        } else {
            maps_with_cell(&laws, sigma, t_b, me, cell_frac * reach)
        };
        prop_assert_eq!(a.len(), b.len());
        let reach = field.zero_reach();
        let mut points = pts.clone();
        // At the reach's edge of another vehicle's mean (at the build time), on either side.
        for (j, m) in pos.iter().enumerate().take(4) {
            if j != me {
                for f in [1.0 - 1e-12, 1.0, 1.0 + 1e-12, 0.999, 1.001, 0.2] {
                    points.push([m[0] + reach * f, m[1]]);
                    points.push([m[0], m[1] - reach * f]);
                }
            }
        }
        for p in &points {
            for dt in std::iter::once(0.0).chain(dts.iter().copied()) {
                check_point(&a, &b, &field, me, *p, t_b + dt);
            }
        }
        // The batch of every point at once (the loop's exposure, its exp vectorised) has the
        // bits of each point's scalar value (`libm::exp`), on both maps and on the base map.
        let base = Ptem::new(&base_map());
        let (mut out, mut scratch) = (Vec::new(), Vec::new());
        for dt in std::iter::once(0.0).chain(dts.iter().copied()) {
            for m in [&a, &b, &base] {
                m.values_into(&points, t_b + dt, &mut out, &mut scratch);
                prop_assert_eq!(out.len(), points.len());
                for (p, f) in points.iter().zip(&out) {
                    prop_assert_eq!(f.to_bits(), m.value(*p, t_b + dt).to_bits());
                }
            }
        }
        // Disk minima (seeds at the means inside the disk): a disk around a vehicle.
        let c = pos[(me + 1) % pos.len()];
        for rd in [0.5 * sigma, 3.0 * sigma] {
            let ma = a.disk_minima(c, rd, t_b);
            let mb = b.disk_minima(c, rd, t_b);
            prop_assert_eq!(format!("{ma:?}"), format!("{mb:?}"));
        }
        // The §8.1.3 subset keeps the collision terms either way.
        let sa = sortie_engine::LocalSubset::new(&a, t_b, 3.0);
        let sb = sortie_engine::LocalSubset::new(&b, t_b, 3.0);
        for p in &points {
            prop_assert_eq!(sa.value(*p).to_bits(), sb.value(*p).to_bits());
            prop_assert_eq!(
                sa.snapshot_at(*p).value(*p).to_bits(),
                sb.snapshot_at(*p).value(*p).to_bits()
            );
        }
    }
}

/// The reach is where the term is exactly 0: just inside it is not yet (for these σ), and the
/// scan's term at the reach is 0 (the field drops only terms the scan adds as +0).
#[test]
fn reach_is_where_a_term_becomes_exactly_zero() {
    for sigma in [2.38, 76.5, 1000.0] {
        let laws = laws_of(&[[0.0, 0.0], [1e4, 1e4]], &[[0.0, 0.0], [0.0, 0.0]], 0.0);
        let (_, b, field) = maps(&laws, sigma, 0.0, 1);
        let reach = field.zero_reach();
        let tv = |p: [f64; 2]| b.term_values(p, 0.0)[2];
        assert_eq!(tv([reach, 0.0]), 0.0, "σ {sigma}: 0 at the reach");
        // exp(−q) underflows at q ≈ 745.13 (≈ 38.6 σ); at 38 σ the term is still a subnormal or
        // more.
        assert!(tv([38.0 * sigma, 0.0]) > 0.0, "σ {sigma}: not 0 at 38 σ");
        assert!(reach / sigma > 38.6 && reach / sigma < 38.8);
    }
}

fn flight_json(plan: &Plan, brute_force: bool) -> String {
    let f = fly_with(
        plan,
        &FlyOptions {
            collision_brute_force: brute_force,
            ..FlyOptions::default()
        },
    )
    .unwrap();
    serde_json::to_string(&f).unwrap()
}

/// Every shipped spec with collision terms and more than one vehicle: the same bytes.
#[test]
fn shipped_specs_fly_the_same_bytes_with_the_field() {
    let names = specs::spec_names();
    let mut flown = Vec::new();
    for name in &names {
        let plan = spec_plan(name);
        if plan.map.collision.is_none() || plan.vehicles.len() < 2 {
            continue;
        }
        assert_eq!(
            flight_json(&plan, false),
            flight_json(&plan, true),
            "specs/{name}.mission"
        );
        flown.push(name.clone());
    }
    // The specs this covers (so a renamed or collision-free spec is noticed).
    for must in [
        "ch8-collision",
        "ch8-coop",
        "ch8-four",
        "ch9-rendezvous",
        "indect-cmommt",
    ] {
        assert!(
            flown.iter().any(|n| n == must),
            "{must} not flown: {flown:?}"
        );
    }
}

/// Generated swarms, dense enough that vehicles meet (spacing 400 m, r_ca 250 m): the same
/// bytes with the field as with the scan, and the same at one and two threads.
#[test]
fn swarms_fly_the_same_bytes_with_the_field_at_any_thread_count() {
    for (n, spacing, duration) in [(2, 300.0, 120.0), (25, 400.0, 150.0), (49, 1500.0, 60.0)] {
        let plan = swarm_plan(n, spacing, duration);
        let col = plan.map.collision.as_ref().unwrap();
        let sigma = collision_sigma_m(plan.map.fr_per_m2, col.radius_m, col.form).unwrap();
        assert!(sigma > 50.0);
        let reference = flight_json(&plan, true);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let got = pool.install(|| flight_json(&plan, false));
            assert_eq!(got, reference, "{n} vehicles, {threads} threads");
        }
    }
}
