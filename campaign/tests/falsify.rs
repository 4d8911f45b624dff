//! Falsification against a failure region known in closed form (issue 15):
//! `tests/falsify/offset-radar.mission`, whose rule `clear` fails exactly when both radars'
//! y offsets put their summed density on the route above fr (the header derives it).

use sortie_campaign::falsify::{self, Config, FalsifyError};
use sortie_campaign::search::{Method, Options};
use sortie_campaign::{Model, counterexample};

fn spec() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/falsify/offset-radar.mission"
    ))
    .unwrap()
}

/// The closed form of the header: peak density A = 1/(2π σ²), σ = 1 km, in /km².
const A: f64 = 1.0 / (2.0 * std::f64::consts::PI);
const FR: f64 = 0.3176745;
/// The checker's PTEM tolerance (docs/properties.md): margins are certified to 1e-4 · fr.
const TOL: f64 = 1e-4 * FR;

// A radar alone never breaks the rule; the deepest violation is 20 × the tolerance.
const _: () = assert!(A < FR && 2.0 * A - FR > 20.0 * TOL);

fn analytic_robustness(y1_m: f64, y2_m: f64) -> f64 {
    let g = |y_m: f64| (-(y_m / 1000.0).powi(2) / 2.0).exp();
    FR - A * (g(y1_m) + g(y2_m))
}

fn config(method: Method, budget: u64, seed: u64) -> Config {
    Config {
        rule: Some("clear".into()),
        search: Options {
            method,
            budget,
            population: method.default_population(2),
            seed,
            first: false,
        },
        sigmas: 4.0,
    }
}

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
}

/// CEM and CMA-ES find the 89 m disk within 200 flights for (nearly) every seed; uniform
/// random sampling with the same budget finds it with probability 1 − (1 − 6.3e-5)^200 ≈ 0.013
/// per seed. Over 6 seeds: each search method ≥ 5, random ≤ 1, and the gap ≥ 4. Every
/// reported robustness is the closed form at the reported offsets (to the checker's
/// tolerance), so a reported violation is one by the closed form.
#[test]
fn cem_and_cmaes_find_the_disk_random_sampling_misses() {
    let m = Model::new(&spec()).unwrap();
    let p = pool(2);
    let mut found = std::collections::BTreeMap::new();
    for method in [Method::Cem, Method::Cmaes, Method::Random] {
        let mut hits = 0;
        for seed in 0..6 {
            let f =
                falsify::falsify(&m, &config(method, 200, seed), Some(&p), &mut |_| {}).unwrap();
            assert_eq!(f.flights, 200);
            let (y1, y2) = (f.values[0].value, f.values[1].value);
            let r = f.robustness.unwrap();
            let exact = analytic_robustness(y1, y2);
            assert!(
                (r - exact).abs() <= TOL,
                "{method:?} seed {seed}: ({y1}, {y2}) m, margin {r} vs {exact}"
            );
            if f.violated {
                hits += 1;
                assert!(
                    exact < TOL,
                    "{method:?} seed {seed}: violated at ({y1}, {y2}) m"
                );
                assert!(y1.hypot(y2) < 100.0, "({y1}, {y2})");
                assert_eq!(f.violated_rule.as_deref(), Some("clear"));
            }
        }
        found.insert(method.as_str(), hits);
    }
    eprintln!("violations found in 6 seeds, 200 flights each: {found:?}");
    let (cem, cma, rnd) = (found["cem"], found["cmaes"], found["random"]);
    assert!(cem >= 5 && cma >= 5 && rnd <= 1, "{found:?}");
    assert!(cem.min(cma) >= rnd + 4, "{found:?}");
}

/// Same bytes for 1 and 2 threads; the curve of best robustness never rises.
#[test]
fn the_result_is_the_same_for_any_thread_count() {
    let m = Model::new(&spec()).unwrap();
    let cfg = config(Method::Cem, 60, 3);
    let a = falsify::falsify(&m, &cfg, Some(&pool(1)), &mut |_| {}).unwrap();
    let b = falsify::falsify(&m, &cfg, Some(&pool(2)), &mut |_| {}).unwrap();
    assert_eq!(falsify::render_json(&a), falsify::render_json(&b));
    assert_eq!(falsify::render_svg(&a), falsify::render_svg(&b));
    assert_eq!(a.curve.len(), 3);
    assert!(a.curve.windows(2).all(|w| w[1].best <= w[0].best));
}

/// The counterexample compiles to a deterministic mission whose rule margin is exactly the
/// falsifier's robustness (the same Plan, bit for bit), and `--first` stops early.
#[test]
fn the_counterexample_fails_with_the_reported_margin() {
    let m = Model::new(&spec()).unwrap();
    let mut cfg = config(Method::Cmaes, 400, 1);
    cfg.search.first = true;
    let f = falsify::falsify(&m, &cfg, None, &mut |_| {}).unwrap();
    assert!(
        f.violated && f.evaluations < 400,
        "{}",
        falsify::render_text(&f, "x")
    );
    let text = counterexample::source(&m, &f.draws, None, &["test".into()]).unwrap();
    let plan = sortie_compiler::compile(&text).plan.unwrap();
    assert!(plan.uncertainty.values.is_empty());
    let flight = sortie_engine::fly(&plan).unwrap();
    let v = sortie_checker::check_rule(&plan, &flight, &plan.rules[0]);
    assert!(!v.holds());
    assert_eq!(v.margin, f.robustness);
}

#[test]
fn bad_input_is_refused_with_a_reason() {
    let m = Model::new(&spec()).unwrap();
    let mut cfg = config(Method::Cem, 10, 0);
    cfg.rule = Some("clearr".into());
    match falsify::falsify(&m, &cfg, None, &mut |_| {}) {
        Err(FalsifyError::UnknownRule { known, .. }) => assert_eq!(known, ["clear"]),
        other => panic!("{other:?}"),
    }
    let fixed = spec().replace("uniform(-10 km, 10 km)", "1 km");
    let m = Model::new(&fixed).unwrap();
    let e = falsify::falsify(&m, &config(Method::Cem, 10, 0), None, &mut |_| {}).unwrap_err();
    assert_eq!(e, FalsifyError::NoUncertainValues);
    assert!(e.to_string().contains("no uncertain values"));
}
