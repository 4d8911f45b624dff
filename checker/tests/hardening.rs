//! Hostile files: trajectory logs and golden files that are empty, huge, planted or misplaced.
//! Each test fails on the code before the hardening of issue 9.

mod common;

use common::*;
use sortie_checker::golden::{GoldenEntity, resolve_golden_path};
use sortie_checker::trajectory_file::{MAX_TRAJECTORY_ROWS, parse_csv, parse_plain_csv, read_any};
use sortie_checker::{CheckOptions, Golden, Outcome, check_flight, codes, write_golden_atomically};
use sortie_engine::plan::{Check, CheckKind};
use sortie_engine::trajectory::EntityKind;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sortie-harden-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn golden() -> Golden {
    Golden {
        format: sortie_checker::golden::GOLDEN_FORMAT.into(),
        mission: "m".into(),
        seed: 0,
        decimation_s: 20.0,
        entities: vec![GoldenEntity {
            entity: "hawk".into(),
            t_s: vec![0.0],
            x_m: vec![0.0],
            y_m: vec![0.0],
        }],
    }
}

#[test]
fn a_header_only_csv_is_a_clear_error() {
    let p = Path::new("hawk.csv");
    for text in ["t_s,x_m,y_m\n", "t,x,y\n"] {
        let e = parse_plain_csv(p, text, EntityKind::Vehicle).unwrap_err();
        assert!(e.message.contains("header but no samples"), "{e}");
        assert!(!e.io);
    }
    let full = format!(
        "{}\n",
        sortie_checker::trajectory_file::CSV_COLUMNS.join(",")
    );
    let e = parse_csv(p, &full, EntityKind::Vehicle).unwrap_err();
    assert!(e.message.contains("header but no samples"), "{e}");
}

#[test]
fn a_missing_trajectory_file_is_an_io_error() {
    let e = read_any(Path::new("/nonexistent/dir/hawk.csv"), EntityKind::Vehicle).unwrap_err();
    assert!(e.io, "{e}");
    assert!(e.message.contains("cannot read"), "{e}");
}

#[test]
fn too_many_rows_are_refused_not_loaded() {
    let mut text = String::from("t,x,y\n");
    for k in 0..=MAX_TRAJECTORY_ROWS {
        text.push_str(&format!("{k},0,0\n"));
    }
    let e = parse_plain_csv(Path::new("hawk.csv"), &text, EntityKind::Vehicle).unwrap_err();
    assert!(e.message.contains("more than 2000000 samples"), "{e}");
    assert_eq!(e.line, Some(MAX_TRAJECTORY_ROWS as u64 + 2), "{e}");
}

#[test]
fn a_byte_order_mark_is_accepted_in_a_log() {
    let d = scratch("bom");
    let p = d.join("hawk.csv");
    std::fs::write(&p, b"\xEF\xBB\xBFt,x,y\n0,0,0\n1,1,0\n").unwrap();
    let tr = read_any(&p, EntityKind::Vehicle).unwrap();
    assert_eq!(tr.samples.len(), 2);
    let _ = std::fs::remove_dir_all(&d);
}

/// A symlink planted under the temporary name blessing used (`.NAME.tmp-PID`) must not make it
/// write through to the link's target.
#[cfg(unix)]
#[test]
fn blessing_never_writes_through_a_planted_symlink() {
    let d = scratch("symlink");
    let victim = d.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    let target = d.join("demo.json");
    let planted = d.join(format!(".demo.json.tmp-{}", std::process::id()));
    std::os::unix::fs::symlink(&victim, &planted).unwrap();
    write_golden_atomically(&target, &golden()).unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert!(sortie_checker::read_golden(&target).is_ok());
    // The planted link is left alone, no other temporary file remains.
    let tmps: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert_eq!(tmps.len(), 1, "{tmps:?}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn golden_paths_outside_the_project_are_refused() {
    let d = scratch("contain");
    std::fs::write(d.join("Cargo.toml"), "").unwrap();
    let specs = d.join("specs");
    std::fs::create_dir_all(&specs).unwrap();
    let spec = specs.join("demo.mission");
    std::fs::write(&spec, "mission \"m\" {}").unwrap();
    // Inside: fine.
    assert!(resolve_golden_path(&specs, "../golden/demo.json", Some(&spec), false).is_ok());
    // Outside, absolute, the spec, another spec, a symlink: refused.
    let e = resolve_golden_path(&specs, "../../../../etc/passwd", Some(&spec), false).unwrap_err();
    assert!(e.contains("outside the spec's project"), "{e}");
    let e = resolve_golden_path(&specs, "/tmp/x.json", Some(&spec), false).unwrap_err();
    assert!(e.contains("--allow-outside"), "{e}");
    let e = resolve_golden_path(&specs, "demo.mission", Some(&spec), false).unwrap_err();
    assert!(e.contains(".mission"), "{e}");
    let e = resolve_golden_path(&specs, "other.mission", Some(&spec), false).unwrap_err();
    assert!(e.contains(".mission"), "{e}");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(d.join("Cargo.toml"), specs.join("link.json")).unwrap();
        let e = resolve_golden_path(&specs, "link.json", Some(&spec), false).unwrap_err();
        assert!(e.contains("symbolic link"), "{e}");
    }
    // `--allow-outside` lifts containment only.
    assert!(resolve_golden_path(&specs, "/tmp/x.json", Some(&spec), true).is_ok());
    assert!(resolve_golden_path(&specs, "demo.mission", Some(&spec), true).is_err());
    let _ = std::fs::remove_dir_all(&d);
}

fn golden_plan(path: &str) -> sortie_engine::plan::Plan {
    let mut p = plan(vec![vehicle("hawk", [0.0, 0.0], 40.0, vec![])], vec![]);
    p.checks.push(Check {
        kind: CheckKind::Golden {
            path: path.into(),
            tolerance_m: 1.0,
        },
        loc: loc(5),
    });
    p
}

#[test]
fn check_flight_refuses_an_escaping_golden_even_when_blessing() {
    let d = scratch("escape");
    std::fs::write(d.join("Cargo.toml"), "").unwrap(); // the project root
    let p = golden_plan("../../../../../../../../tmp/sortie-escaped.json");
    let f = flight(vec![straight(
        "hawk",
        [0.0, 0.0],
        [1000.0, 0.0],
        100.0,
        1.0,
    )]);
    let r = check_flight(
        &p,
        &f,
        &CheckOptions {
            golden_dir: d.clone(),
            bless: true,
            default_golden_tolerance_m: 1.0,
            ..CheckOptions::default()
        },
    );
    let v = &r.verdicts[0];
    assert_eq!(v.outcome, Outcome::Error);
    assert_eq!(v.code, codes::GOLDEN_PATH_REFUSED);
    assert!(!Path::new("/tmp/sortie-escaped.json").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// A golden that cannot be written is an I/O failure of its own code (the CLI exits 3 on it),
/// not a missing golden.
#[test]
fn a_failed_golden_write_has_its_own_code() {
    let d = scratch("unwritable");
    std::fs::write(d.join("golden"), "a file where the directory should be").unwrap();
    let p = golden_plan("golden/demo.json");
    let f = flight(vec![straight(
        "hawk",
        [0.0, 0.0],
        [1000.0, 0.0],
        100.0,
        1.0,
    )]);
    let r = check_flight(
        &p,
        &f,
        &CheckOptions {
            golden_dir: d.clone(),
            bless: true,
            default_golden_tolerance_m: 1.0,
            ..CheckOptions::default()
        },
    );
    let v = &r.verdicts[0];
    assert_eq!(v.outcome, Outcome::Error);
    assert_eq!(v.code, codes::GOLDEN_WRITE_FAILED, "{v:?}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A small mutator over trajectory logs and golden JSON: parsing never panics.
#[test]
fn mutated_logs_and_goldens_never_panic() {
    let seeds = [
        "t,x,y\n0,0,0\n1,1,0\n2,2,1\n".to_string(),
        "t_s,x_m,y_m,z_m\n0,0,0,10\n1,1,0,10\n".to_string(),
        format!(
            "{}\n0,0,0,,0,1,,,0.001,A1,,,\n",
            sortie_checker::trajectory_file::CSV_COLUMNS.join(",")
        ),
        serde_json::to_string(&golden()).unwrap(),
    ];
    let bits: &[&str] = &[
        ",",
        "\n",
        "\"",
        "NaN",
        "inf",
        "-inf",
        "1e400",
        "1e-320",
        "-0",
        "A4",
        "\u{feff}",
        "é",
        "{",
        "}",
        "[",
        "]",
        ":",
        "null",
        "t_s",
        "x_m",
        ",,,,,,,,,,,,,,,,",
    ];
    let mut s: u64 = 7;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 33) as usize
    };
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut panics = Vec::new();
    for k in 0..20_000 {
        let base = &seeds[k % seeds.len()];
        let mut t: Vec<char> = base.chars().collect();
        for _ in 0..1 + next() % 4 {
            let at = next() % (t.len() + 1);
            match next() % 3 {
                0 if !t.is_empty() => {
                    t.remove(at.min(t.len() - 1));
                }
                _ => {
                    for (j, c) in bits[next() % bits.len()].chars().enumerate() {
                        t.insert(at + j, c);
                    }
                }
            }
        }
        let text: String = t.into_iter().collect();
        let r = std::panic::catch_unwind(|| {
            let p = Path::new("hawk.csv");
            let _ = parse_plain_csv(p, &text, EntityKind::Vehicle);
            let _ = parse_csv(p, &text, EntityKind::Vehicle);
            let _ = serde_json::from_str::<Golden>(&text);
        });
        if r.is_err() {
            panics.push(text);
        }
    }
    std::panic::set_hook(hook);
    assert!(panics.is_empty(), "{panics:?}");
}
