//! `sortie predict` over the real binary (issue 14, item 3) on `specs/bb-delivery.mission`: the
//! document's keys, and its values against checks written here from the equations of [B]
//! (not through the engine): the cell sums against the reported normalisation errors, the
//! bridge variance B-(12), the §2.4 timing law, the path's length recomputed from its points,
//! every cell against the two STRS disks B-(4)–(6), the files of `--out` against the document,
//! the Fig. 10 trajectories against v_max and their endpoints, and `sortie run --out` writing
//! the same files.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn sortie(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .expect("spawn sortie");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sortie-predict-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SPEC: &str = "specs/bb-delivery.mission";

/// One `sortie predict SPEC --format json --out DIR` for the whole binary.
fn predicted() -> &'static (Value, PathBuf) {
    static P: OnceLock<(Value, PathBuf)> = OnceLock::new();
    P.get_or_init(|| {
        let dir = scratch("out");
        let (code, out, err) = sortie(&[
            "predict",
            SPEC,
            "--format",
            "json",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        (serde_json::from_str(&out).expect("JSON on stdout"), dir)
    })
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn delivery() -> &'static Value {
    &predicted().0["predictions"][0]
}

#[test]
fn the_document_has_the_acceptance_keys() {
    let d = delivery();
    assert_eq!(d["name"], "delivery");
    for k in [
        "arrival_time_s",
        "max_normalisation_error",
        "mass_outside_reachable",
        "astar",
        "path",
        "instants",
        "rmse",
        "trajectories",
    ] {
        assert!(!d[k].is_null(), "no {k}");
    }
    assert!(f(&d["astar"]["nodes_expanded"]) > 0.0);
    assert!(f(&d["mass_outside_reachable"]["max"]) >= 0.0);
    assert_eq!(d["trajectories"].as_array().unwrap().len(), 20);
    assert_eq!(d["rmse"].as_array().unwrap().len(), 7);
}

/// The cell sums, recomputed here, are the reported errors; the maximum is the maximum.
#[test]
fn cell_sums_match_the_normalisation_errors() {
    let d = delivery();
    let mut worst: f64 = 0.0;
    for i in d["instants"].as_array().unwrap() {
        let sum: f64 = i["cells"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| f(&c["p"]))
            .sum();
        let z: f64 = i["altitude"]["masses"]
            .as_array()
            .unwrap()
            .iter()
            .map(f)
            .sum();
        assert!((f(&i["normalisation_error"]) - (sum - 1.0).abs()).abs() < 1e-12);
        assert!((f(&i["altitude_normalisation_error"]) - (z - 1.0).abs()).abs() < 1e-12);
        assert!((sum - 1.0).abs() < 1e-9, "t {}: {sum}", i["t_s"]);
        worst = worst.max((sum - 1.0).abs()).max((z - 1.0).abs());
    }
    assert_eq!(f(&d["max_normalisation_error"]), worst);
}

/// Every cell with mass meets both disks of the ±30 s rule (cell–disk distance written here);
/// the reported mass outside the reachable set is then 0 per instant and at most.
#[test]
fn every_cell_lies_in_both_strs_disks() {
    let d = delivery();
    let (dx, dy) = (f(&d["grid"]["dx_m"]), f(&d["grid"]["dy_m"]));
    for (i, per) in d["instants"].as_array().unwrap().iter().zip(
        d["mass_outside_reachable"]["per_instant"]
            .as_array()
            .unwrap(),
    ) {
        let mut outside = 0.0;
        for c in i["cells"].as_array().unwrap() {
            let (x0, y0) = (f(&c["x_m"]) - dx / 2.0, f(&c["y_m"]) - dy / 2.0);
            let meets = |disk: &Value| {
                let (cx, cy, r) = (
                    f(&disk["centre_m"][0]),
                    f(&disk["centre_m"][1]),
                    f(&disk["radius_m"]),
                );
                let ex = (x0 - cx).max(cx - (x0 + dx)).max(0.0);
                let ey = (y0 - cy).max(cy - (y0 + dy)).max(0.0);
                ex.hypot(ey) <= r
            };
            if !(meets(&i["strs"]["a"]) && meets(&i["strs"]["b"])) {
                outside += f(&c["p"]);
            }
        }
        assert_eq!(outside, 0.0, "t {}", i["t_s"]);
        assert_eq!(f(&per["mass"]), 0.0);
        assert_eq!(i["samples_outside_reachable"], 0);
    }
    assert_eq!(f(&d["mass_outside_reachable"]["max"]), 0.0);
}

/// B-(12) with the spec's unit diffusion, t_s = departure and t_g = the predicted arrival; the
/// §2.4 law t_total = 2 v/a + (S − v²/a)/v from the reported horizontal length; that length
/// recomputed from the path's points.
#[test]
fn variance_timing_and_length_follow_the_equations() {
    let d = delivery();
    let (ts, tg) = (f(&d["departure_s"]), f(&d["arrival_time_s"]));
    for i in d["instants"].as_array().unwrap() {
        let t = f(&i["t_s"]);
        let want = (t - ts) * (tg - t) / (tg - ts);
        assert!((f(&i["variance_m2"]) - want).abs() < 1e-9 * want.max(1.0));
    }
    let s = f(&d["horizontal_length_m"]);
    assert!((tg - ts - (2.0 * 3.5 + (s - 49.0) / 14.0)).abs() < 1e-9);
    let pts = d["path"].as_array().unwrap();
    let len: f64 = pts
        .windows(2)
        .map(|w| (f(&w[1]["x_m"]) - f(&w[0]["x_m"])).hypot(f(&w[1]["y_m"]) - f(&w[0]["y_m"])))
        .sum();
    assert!((len - s).abs() < 1e-6 * s, "{len} vs {s}");
    let straight = (9000.0f64 - 1000.0).hypot(2000.0 - 9000.0);
    assert!((f(&d["straight_line_m"]) - straight).abs() < 1e-9);
    assert!(s >= straight);
}

/// Fig. 10: 20 continuous trajectories from the start to the goal that respect v_max (17 m/s,
/// by finite differences of the exported points), none with a step outside its truncation set.
#[test]
fn sampled_trajectories_start_and_end_at_the_endpoints_within_vmax() {
    let d = delivery();
    let trs = d["trajectories"].as_array().unwrap();
    let mut distinct = std::collections::BTreeSet::new();
    for tr in trs {
        let p = tr.as_array().unwrap();
        let (a, b) = (&p[0], &p[p.len() - 1]);
        assert!((f(&a[1]) - 1000.0).abs() < 1e-6 && (f(&a[2]) - 9000.0).abs() < 1e-6);
        assert!((f(&b[1]) - 9000.0).abs() < 1e-6 && (f(&b[2]) - 2000.0).abs() < 1e-6);
        assert!((f(&b[0]) - f(&d["arrival_time_s"])).abs() < 1e-9);
        let vmax = p
            .windows(2)
            .map(|w| {
                (f(&w[1][1]) - f(&w[0][1])).hypot(f(&w[1][2]) - f(&w[0][2]))
                    / (f(&w[1][0]) - f(&w[0][0]))
            })
            .fold(0.0, f64::max);
        assert!(vmax <= 17.0, "trajectory speed {vmax} m/s");
        distinct.insert(format!("{}", p[p.len() / 2]));
    }
    assert_eq!(distinct.len(), 20, "the trajectories are not distinct");
    // Each drawn inside its truncation set at every step (engine/tests/predict.rs checks the
    // points against Ω(t) and the terrain independently).
    let tr = d["trajectory_truncation"].as_array().unwrap();
    assert_eq!(tr.len(), 20);
    assert!(tr.iter().all(|t| t["outside"] == 0), "{tr:?}");
}

fn csv(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The `--out` files carry the document's numbers: grids summing to 1 per instant, the RMSE
/// curve, the 20 trajectories, the manifest listing them.
#[test]
fn out_files_match_the_document() {
    let (doc, dir) = predicted();
    let d = &doc["predictions"][0];
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    for name in [
        "delivery.json",
        "delivery-path.csv",
        "delivery-instants.csv",
        "delivery-grids.csv",
        "delivery-altitude.csv",
        "delivery-samples.csv",
        "delivery-trajectories.csv",
        "delivery-rmse.csv",
    ] {
        assert!(
            manifest["files"]
                .as_array()
                .unwrap()
                .iter()
                .any(|v| v == name),
            "{name}"
        );
    }
    let file: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("delivery.json")).unwrap()).unwrap();
    assert_eq!(&file, d);
    let mut sums = std::collections::BTreeMap::<String, f64>::new();
    for r in csv(&dir.join("delivery-grids.csv")) {
        *sums.entry(r[0].clone()).or_default() += r[5].parse::<f64>().unwrap();
    }
    assert_eq!(sums.len(), d["instants"].as_array().unwrap().len());
    assert!(sums.values().all(|s| (s - 1.0).abs() < 1e-9), "{sums:?}");
    let rmse = csv(&dir.join("delivery-rmse.csv"));
    let r: Vec<f64> = rmse.iter().map(|r| r[1].parse().unwrap()).collect();
    assert_eq!(r.len(), 7);
    // The file is the document's curve; it falls like n^(-1/2) overall (25 → 1600: ×1/8), with
    // sampling noise over the spec's 6 instants (see docs/fidelity.md, claim 61).
    let doc_r: Vec<f64> = d["rmse"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| f(&x["rmse"]))
        .collect();
    assert_eq!(r, doc_r);
    assert!(r[6] < r[0] / 4.0, "RMSE not falling: {r:?}");
    let ids: std::collections::BTreeSet<String> = csv(&dir.join("delivery-trajectories.csv"))
        .into_iter()
        .map(|r| r[0].clone())
        .collect();
    assert_eq!(ids.len(), 20);
}

/// `--format csv` prints the per-instant table; `sortie run --out` writes the same prediction
/// files, with the same document.
#[test]
fn csv_stdout_and_run_out_write_the_same_files() {
    let (code, out, err) = sortie(&["predict", SPEC, "--format", "csv"]);
    assert_eq!(code, 0, "{err}");
    let mut lines = out.lines();
    assert!(lines.next().unwrap().starts_with("prediction,t_s,mean_x_m"));
    let rows = lines.count();
    assert_eq!(rows, delivery()["instants"].as_array().unwrap().len());
    let dir = scratch("run");
    let (code, _, err) = sortie(&["run", SPEC, "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let file: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("delivery.json")).unwrap()).unwrap();
    assert_eq!(&file, delivery());
    let manifest = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
    assert!(manifest.contains("delivery-grids.csv"), "{manifest}");
}

/// A spec without a `predict` block is refused with exit 2 and says why.
#[test]
fn a_spec_without_predictions_is_refused() {
    let (code, _, err) = sortie(&["predict", "specs/demo.mission"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no `predict` block"), "{err}");
}
