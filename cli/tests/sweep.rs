//! `sortie sweep`, `--shard K/N` and `sortie merge` through the binary (issue 11).

use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn sortie(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("sortie-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const DEMO: &str = "specs/demo.mission";
const FR: [&str; 2] = ["0.004 /km^2", "0.005 /km^2"];
const VMAX: [&str; 3] = ["80 m/s", "90 m/s", "100 m/s"];

fn sweep_2x3(extra: &[&str]) -> (i32, String, String) {
    let fr = format!("map.fr={}", FR.join(","));
    let vmax = format!("uav.alpha.speed.max={}", VMAX.join(","));
    let mut args = vec!["sweep", DEMO, "--set", &fr, "--set", &vmax, "--seeds", "4"];
    args.extend_from_slice(extra);
    sortie(&args)
}

/// Oracle: the 24 runs of a 2 × 3 × 4 sweep are the 24 specs a person would write by hand
/// (the spec's text edited, `sortie check` on each): the same verdicts and the same margins,
/// bit for bit.
#[test]
fn a_sweep_of_2x3_values_and_4_seeds_equals_the_24_single_runs() {
    // The demo without its golden comparison (a golden path resolves next to the spec, and
    // the edited specs live in a temporary directory).
    let dir = tmp("single");
    let src: String = std::fs::read_to_string(format!("{ROOT}/{DEMO}"))
        .unwrap()
        .lines()
        .filter(|l| !l.contains("check golden"))
        .map(|l| format!("{l}\n"))
        .collect();
    let base = dir.join("base.mission");
    std::fs::write(&base, &src).unwrap();
    let fr = format!("map.fr={}", FR.join(","));
    let vmax = format!("uav.alpha.speed.max={}", VMAX.join(","));
    let (code, out, err) = sortie(&[
        "sweep",
        base.to_str().unwrap(),
        "--set",
        &fr,
        "--set",
        &vmax,
        "--seeds",
        "4",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 24);
    assert_eq!(v["points"].as_array().unwrap().len(), 6);
    let mut checked = 0;
    for (i, fr) in FR.iter().enumerate() {
        for (j, vmax) in VMAX.iter().enumerate() {
            for k in 0..4u64 {
                let edited = src
                    .replacen("fr 0.005 /km^2", &format!("fr {fr}"), 1)
                    .replacen(
                        "speed 39 m/s .. 100 m/s",
                        &format!("speed 39 m/s .. {vmax}"),
                        1,
                    )
                    .replacen("seed 7", &format!("seed {}", 7 + k), 1);
                // The edits find their text (point (1, 2) seed 0 is the demo itself).
                assert!(src.contains("fr 0.005 /km^2") && src.contains("seed 7"));
                let file = dir.join(format!("p{i}{j}s{k}.mission"));
                std::fs::write(&file, &edited).unwrap();
                let (c, single, e) = sortie(&["check", file.to_str().unwrap(), "--format", "json"]);
                assert!(c == 0 || c == 1, "{e}");
                let s: serde_json::Value = serde_json::from_str(&single).unwrap();
                let verdicts = s["missions"][0]["rules"].as_array().unwrap();
                let r = &runs[(i * 3 + j) * 4 + k as usize];
                assert_eq!(r["run"], (i * 3 + j) * 4 + k as usize);
                assert_eq!(r["seed"], 7 + k);
                let rules = r["rules"].as_array().unwrap();
                assert_eq!(rules.len(), verdicts.len());
                for (a, b) in rules.iter().zip(verdicts) {
                    assert_eq!(a["name"], b["name"]);
                    assert_eq!(a["holds"].as_bool().unwrap(), b["verdict"] == "pass");
                    assert_eq!(
                        a["margin"].as_f64().map(f64::to_bits),
                        b["margin"].as_f64().map(f64::to_bits),
                        "run {} {}",
                        r["run"],
                        a["name"]
                    );
                }
                assert_eq!(r["pass"].as_bool().unwrap(), c == 0, "run {}", r["run"]);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 24);
    // The points summarise their 4 seeds.
    let p0 = &v["points"][0];
    assert_eq!(p0["runs"], 4);
    assert_eq!(p0["values"][0], FR[0]);
    assert_eq!(p0["values"][1], VMAX[0]);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_same_bytes_for_any_thread_count() {
    for format in ["table", "csv", "json"] {
        let (c1, one, _) = sweep_2x3(&["--format", format, "-j", "1"]);
        let (c2, two, _) = sweep_2x3(&["--format", format, "-j", "2"]);
        assert_eq!(c1, 0);
        assert_eq!(c2, 0);
        assert_eq!(one, two, "{format}");
    }
}

/// Shards 1/3, 2/3 and 3/3 merged are the bytes of the unsharded run, for a sweep and for a
/// Monte Carlo check (whose verdicts are recomputed from the merged counts); parts of
/// different sweeps, a missing shard and a bad `--shard` are refused with the reason.
#[test]
fn shards_merged_equal_the_unsharded_output_and_bad_parts_are_refused() {
    let dir = tmp("shards");
    let (_, whole, _) = sweep_2x3(&["--format", "csv"]);
    let mut parts = Vec::new();
    for k in 1..=3 {
        let part = dir.join(format!("part{k}.json"));
        let shard = format!("{k}/3");
        let (c, _, e) = sweep_2x3(&[
            "--format",
            "csv",
            "--shard",
            &shard,
            "-o",
            part.to_str().unwrap(),
        ]);
        assert_eq!(c, 0, "{e}");
        parts.push(part.to_str().unwrap().to_string());
    }
    let merged = dir.join("merged.csv");
    let mut args = vec!["merge", merged.to_str().unwrap()];
    // Any order.
    args.extend(parts.iter().rev().map(String::as_str));
    let (c, _, e) = sortie(&args);
    assert_eq!(c, 0, "{e}");
    assert_eq!(std::fs::read_to_string(&merged).unwrap(), whole);

    // A missing shard.
    let (c, _, e) = sortie(&["merge", merged.to_str().unwrap(), &parts[0], &parts[1]]);
    assert_eq!(c, 2);
    assert!(e.contains("missing shard 3/3"), "{e}");
    // A part of another sweep (other values).
    let other = dir.join("other.json");
    let (c, _, _) = sortie(&[
        "sweep",
        DEMO,
        "--set",
        "map.fr=0.004/km^2,0.006/km^2",
        "--set",
        "uav.alpha.speed.max=80m/s,90m/s,100m/s",
        "--seeds",
        "4",
        "--format",
        "csv",
        "--shard",
        "3/3",
        "-o",
        other.to_str().unwrap(),
    ]);
    assert_eq!(c, 0);
    let (c, _, e) = sortie(&[
        "merge",
        merged.to_str().unwrap(),
        &parts[0],
        &parts[1],
        other.to_str().unwrap(),
    ]);
    assert_eq!(c, 2);
    assert!(
        e.contains("not a part of the same campaign") && e.contains("--set values differ"),
        "{e}"
    );
    // `--shard 4/3`.
    let (c, _, e) = sweep_2x3(&["--shard", "4/3"]);
    assert_eq!(c, 2);
    assert!(e.contains("1 <= K <= N"), "{e}");

    // A Monte Carlo check.
    let spec = "specs/demo-uncertain.mission";
    let (cw, whole, _) = sortie(&["check", spec, "--runs", "30", "--format", "json"]);
    let mut mparts = Vec::new();
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let (c, part, e) = sortie(&[
            "check", spec, "--runs", "30", "--format", "json", "--shard", &shard,
        ]);
        assert_eq!(c, 0, "{e}");
        let p = dir.join(format!("mc{k}.json"));
        std::fs::write(&p, part).unwrap();
        mparts.push(p.to_str().unwrap().to_string());
    }
    let merged = dir.join("mc.json");
    let (cm, _, e) = sortie(&[
        "merge",
        merged.to_str().unwrap(),
        &mparts[2],
        &mparts[0],
        &mparts[1],
    ]);
    assert_eq!(cm, cw, "{e}");
    assert_eq!(std::fs::read_to_string(&merged).unwrap(), whole);
    // A sweep part and a Monte Carlo part do not merge.
    let (c, _, e) = sortie(&[
        "merge",
        merged.to_str().unwrap(),
        &mparts[0],
        &parts[1],
        &parts[2],
    ]);
    assert_eq!(c, 2);
    assert!(e.contains("a sweep, the other a Monte Carlo check"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn unknown_paths_and_wrong_dimensions_are_diagnostics_at_the_argument() {
    let (c, out, e) = sortie(&["sweep", DEMO, "--set", "map.threat.radr.sigma.x=1km,2km"]);
    assert_eq!(c, 2);
    assert!(out.is_empty());
    assert!(e.contains("E0704"), "{e}");
    assert!(
        e.contains("did you mean `map.threat.radar.sigma.x`?"),
        "{e}"
    );
    assert!(e.contains("command line"), "{e}");

    let (c, _, e) = sortie(&["sweep", DEMO, "--set", "map.fr=0.004/km^2,3 m"]);
    assert_eq!(c, 2);
    assert!(e.contains("E0202"), "{e}");
    assert!(
        e.contains("`3 m` is a length, but `map.fr` is a density"),
        "{e}"
    );

    let (c, _, e) = sortie(&[
        "sweep",
        DEMO,
        "--set",
        "map.fr=0.004/km^2",
        "--plot",
        "alpha.expsure",
    ]);
    assert_eq!(c, 2);
    assert!(e.contains("did you mean `alpha.exposure`?"), "{e}");

    // A tuple is not one number.
    let (c, _, e) = sortie(&["sweep", DEMO, "--set", "uav.alpha.start=1km"]);
    assert_eq!(c, 2);
    assert!(e.contains("not a single number"), "{e}");
}

/// `--plot`: an SVG with one polyline per value of the second parameter, the same bytes twice.
#[test]
fn plot_writes_an_svg() {
    let dir = tmp("plot");
    let svg = dir.join("p.svg");
    let (c, _, e) = sweep_2x3(&[
        "--plot",
        "alpha.exposure",
        "--plot-out",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{e}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"));
    // The first parameter (fr, 2 values) on x, one line per speed limit (3 values).
    assert_eq!(text.matches("<polyline").count(), 3);
    assert_eq!(text.matches("<circle").count(), 6);
    let _ = std::fs::remove_dir_all(dir);
}
