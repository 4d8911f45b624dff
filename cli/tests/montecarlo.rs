//! `sortie check --runs` and `sortie run --run-index` through the binary (issue 11).

use std::process::Command;

fn sortie(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const SPEC: &str = "specs/demo-uncertain.mission";

#[test]
fn monte_carlo_report_is_the_same_for_any_thread_count_and_names_a_replayable_run() {
    let (c1, one, _) = sortie(&["check", SPEC, "--runs", "30", "-j", "1", "--format", "json"]);
    let (c2, two, _) = sortie(&["check", SPEC, "--runs", "30", "-j", "2", "--format", "json"]);
    assert_eq!(one, two);
    assert_eq!(c1, c2);
    // 30 of 30 cannot show P >= 0.99 at 95 %: upper... lower end 0.025^(1/30) = 0.8844.
    assert_eq!(c1, 1, "{one}");
    let v: serde_json::Value = serde_json::from_str(&one).unwrap();
    assert_eq!(v["runs"], 30);
    let k = v["rules"][0]["worst_run"].as_u64().unwrap();
    assert!(v["rules"][0]["decision"] == "inconclusive" || v["rules"][0]["decision"] == "fail");
    // The named run replays: the same bytes twice, and not the nominal flight or another run.
    let ks = k.to_string();
    let (r1, a, _) = sortie(&["run", SPEC, "--run-index", &ks, "--format", "json"]);
    let (_, b, _) = sortie(&["run", SPEC, "--run-index", &ks, "--format", "json"]);
    assert_eq!(r1, 0);
    assert_eq!(a, b);
    let other = (k + 1).to_string();
    let (_, c, _) = sortie(&["run", SPEC, "--run-index", &other, "--format", "json"]);
    assert_ne!(a, c);
    let (_, nominal, note) = sortie(&["run", SPEC, "--format", "json"]);
    assert_ne!(a, nominal);
    assert!(
        note.contains("3 uncertain values flown at their nominal values"),
        "{note}"
    );
}

#[test]
fn bad_run_counts_are_refused() {
    for bad in ["0", "many", "-3"] {
        let (code, _, err) = sortie(&["check", SPEC, "--runs", bad]);
        assert_eq!(code, 2, "--runs {bad}: {err}");
    }
    let (code, _, err) = sortie(&["check", SPEC, "--runs", "5", "-j", "0"]);
    assert_eq!(code, 2, "{err}");
}
