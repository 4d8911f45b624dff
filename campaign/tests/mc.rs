//! Monte Carlo end to end, in process: draws, instances, replay, determinism across threads.

use sortie_campaign::{Model, Runs, mc};

fn demo_uncertain() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/demo-uncertain.mission"
    ))
    .unwrap()
}

fn radar_mean(p: &sortie_plan::Plan) -> [f64; 2] {
    match &p.map.threats[0].kind {
        sortie_plan::ThreatKind::Gaussian { mean, .. } => mean.at(0.0),
        other => panic!("not a gaussian: {other:?}"),
    }
}

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
}

#[test]
fn the_plan_carries_the_distributions_with_their_paths() {
    let m = Model::new(&demo_uncertain()).unwrap();
    let paths: Vec<&str> = m
        .plan
        .uncertainty
        .values
        .iter()
        .map(|u| u.path.as_str())
        .collect();
    assert_eq!(
        paths,
        [
            "map.threat.radar.mean.x",
            "map.threat.radar.mean.y",
            "map.threat.radar.velocity.y"
        ]
    );
    // Nominal values: the means and the midpoint, in SI.
    let nominal: Vec<f64> = m
        .plan
        .uncertainty
        .values
        .iter()
        .map(|u| u.nominal)
        .collect();
    assert_eq!(nominal, [3000.0, -9000.0, 15.0]);
    assert_eq!(radar_mean(&m.plan), [3000.0, -9000.0]);
    assert_eq!(m.plan.uncertainty.rules.len(), 3);
}

/// Adding an uncertain value elsewhere leaves the other values' draws unchanged (they are a
/// function of seed, run and path only), and the instances carry them.
#[test]
fn adding_a_distribution_elsewhere_leaves_the_other_draws_unchanged() {
    let a = Model::new(&demo_uncertain()).unwrap();
    let src_b = demo_uncertain().replace("mean (5 km, 7 km)", "mean (normal(5 km, 100 m), 7 km)");
    let b = Model::new(&src_b).unwrap();
    assert_eq!(b.plan.uncertainty.values.len(), 4);
    for run in 0..50 {
        let da = a.draws(run);
        let db = b.draws(run);
        let by_path = |m: &Model, d: &[sortie_campaign::draw::Drawn], p: &str| {
            let i = m
                .plan
                .uncertainty
                .values
                .iter()
                .position(|u| u.path == p)
                .unwrap();
            d[i].value
        };
        for p in [
            "map.threat.radar.mean.x",
            "map.threat.radar.mean.y",
            "map.threat.radar.velocity.y",
        ] {
            assert_eq!(
                by_path(&a, &da, p).to_bits(),
                by_path(&b, &db, p).to_bits(),
                "{p}"
            );
        }
        // The instance flies the draw (written in km, read back: equal to 1 ulp of km).
        let plan = a.instantiate(run).unwrap();
        let mean = radar_mean(&plan);
        assert!((mean[0] - da[0].value).abs() <= 1e-9 * da[0].value.abs());
        assert!((mean[1] - da[1].value).abs() <= 1e-9 * da[1].value.abs());
        assert!(plan.uncertainty.values.is_empty());
    }
    // Different runs draw different values.
    assert_ne!(a.draws(0)[0], a.draws(1)[0]);
}

/// The report is the same bytes with 1 and 2 threads, and the worst run it names replays to
/// the same margin when flown again on its own.
#[test]
fn same_bytes_for_any_thread_count_and_the_worst_run_replays() {
    let m = Model::new(&demo_uncertain()).unwrap();
    let one = mc::run(&m, Runs::Fixed(24), Some(&pool(1))).unwrap();
    let two = mc::run(&m, Runs::Fixed(24), Some(&pool(2))).unwrap();
    assert_eq!(mc::render_json(&one), mc::render_json(&two));
    assert_eq!(one.runs, 24);
    let r = &one.rules[0];
    let k = r.worst_run.unwrap();
    let replay = mc::fly_run(&m, k).unwrap();
    assert_eq!(replay.seed, r.worst_seed.unwrap());
    assert_eq!(replay.score[0].to_bits(), r.worst_margin.unwrap().to_bits());
    // The worst margin is the smallest of all runs (none fails here, or a failing one is worst).
    let all = mc::fly_runs(&m, 0..24, None).unwrap();
    let min = all
        .iter()
        .filter(|o| o.success[0] == replay.success[0])
        .map(|o| o.score[0])
        .fold(f64::INFINITY, f64::min);
    assert_eq!(min.to_bits(), replay.score[0].to_bits());
}

/// A probabilistic rule the demo cannot meet: a tight separation requirement of 5 km between
/// vehicles that fly 4 km apart fails in every run, so the interval's upper end drops below the
/// threshold and the verdict is FAIL; with a threshold of 0 it passes (P ≥ 0 always holds).
#[test]
fn verdicts_follow_the_interval() {
    let src = demo_uncertain().replace(
        "check separation(all) >= 250 m with probability >= 0.99",
        "check separation(all) >= 5 km with probability >= 0.5",
    );
    let m = Model::new(&src).unwrap();
    let c = mc::run(&m, Runs::Fixed(20), None).unwrap();
    let sep = c
        .rules
        .iter()
        .find(|r| r.name.starts_with("check"))
        .unwrap();
    assert_eq!(sep.successes, 0);
    assert_eq!(sep.decision, sortie_campaign::stats::Decision::Fail);
    // 0 of 20 at 95 %: upper end 1 − 0.025^(1/20) = 0.16843.
    assert!(
        (sep.interval[1] - 0.168_43).abs() < 1e-5,
        "{:?}",
        sep.interval
    );
}
