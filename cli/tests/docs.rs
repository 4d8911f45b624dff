//! Every example of the docs runs through the `sortie` binary and does what the text claims.
//!
//! Scanned: `README.md`, `dsl/GRAMMAR.md` and every `docs/*.md` (new pages are picked up
//! by themselves).
//!
//! # The convention
//!
//! A fenced block whose info string starts with `mission` is a mission example. The words after
//! it say what it claims:
//!
//! | word | claim |
//! |---|---|
//! | (none) or `expect=ok` | `sortie compile` accepts it: exit 0, no error and no warning |
//! | `expect=E0201` | `sortie compile` rejects it with that error code (exit 2) |
//! | `expect=W0601` | it compiles (exit 0) with that warning |
//! | `expect=pass` | `sortie check` flies it and every verdict holds (exit 0) |
//! | `expect=P0001` | `sortie check` flies it and a verdict with that code fails (exit 1) |
//! | `says="did you mean"` | the output (stdout and stderr) contains this text (repeatable; `+` is a space, for doc comments, where rustdoc would read a quoted info string as Rust) |
//! | `suggests=gradient` | the output says ``did you mean `gradient`?`` |
//! | `wrap=mission` (`map`, `uav`, `target`, `predict`) | the block is a fragment, put in [`BASE`] |
//! | `without=map,hawk` | with `wrap=`: leave these parts of [`BASE`] out |
//!
//! A block that starts with `mission "` is a whole file. Any other block is a fragment and must
//! say where it goes. [`BASE`] is a mission with settings (area ±40 km, 60 min, step 3 s), a map
//! (`fmax`, `fr`, `collision radius`, threat `sam`), a target `convoy` and two gradient trackers `hawk` and `kite`:
//! - `wrap=mission` adds the fragment to its items;
//! - `wrap=map` puts it inside the map block (replacing the base's `fmax`, `fr`, `collision` if
//!   it sets them);
//! - `wrap=uav` makes it the body of a new `uav scout { … }`, `wrap=target` of a new
//!   `target truck { … }`, `wrap=predict` of a new `predict delivery { … }`; each gets a default
//!   line ([`UAV`], [`TARGET`], [`PREDICT`]) for every required key the fragment does not set,
//!   so `speed 72 km .. 180 km/h` alone is a complete example of a UAV's speed limits.
//!
//! `without=` drops named parts of the base (`settings`, `map`, `threat`, `convoy`, `hawk`,
//! `kite`) so that a fragment can declare them itself. A fragment may not elide (`…`, `...`):
//! what it shows is what runs.
//!
//! Blocks with another info string (`text`, `sh`, `json`, …) are not missions. A block with no
//! info string fails the test (say what it is), and so does a `text` block whose first line is
//! `mission "…" {` (mark it `mission`) unless it is a schematic with `<placeholders>`.
//!
//! Shell blocks (`sh`, `bash`): every line that starts with `sortie ` is run by `sh -c` in a
//! scratch directory that links `specs/`, `tests/`, `golden/` and `docs/` of the checkout, with this
//! build's `sortie` first on `PATH`. It must exit 0, or `N` where its comment says `[exit N]`.
//! Continuation lines (`\`) are joined. Lines with placeholders (`FILE`, `DIR`, `…`, `$VAR`, a
//! `.mission` or `.csv` file that does not exist), synopses (`[-j 2]`) and lines that write into
//! the checkout (`--bless`) are not run; [`NOT_RUN`] lists the few others
//! and why.
//!
//! Pages another engineer's generators own without mission examples (`docs/benchmarks.md`,
//! `docs/fidelity.md`, `docs/tables.md`, `docs/falsify.md`) are scanned only for `mission`
//! blocks, not for unmarked ones.
//!
//! The tutorial's numbers (`docs/tutorial.md`) are recomputed here: see [`tutorial_numbers`].

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The mission fragments are put in. Each part is on its own line, tagged `[part]`, so that
/// `without=` can drop it (`[map:fr]`: the map's `fr`, dropped also when a `wrap=map` fragment
/// sets `fr` itself); `{map}` and `{mission}` mark where fragments go.
const BASE: &str = r#"mission "doc" {
  seed 1                                                          [settings]
  area x -40 km .. 40 km, y -40 km .. 40 km                       [settings]
  duration 60 min                                                 [settings]
  step 3 s                                                        [settings]
  map {                                                           [map]
    fmax 0.0001 /km^2                                             [map:fmax]
    fr 0.005 /km^2                                                [map:fr]
    collision radius 250 m                                        [map:collision]
    threat sam gaussian { mean (6 km, 6 km)  sigma (1 km, 1 km) } [threat]
    {map}
  }                                                               [map]
  target convoy {                                                 [convoy]
    start (3 km, -3 km)                                           [convoy]
    speed(t) = 10 m/s                                             [convoy]
    heading(t) = 90 deg                                           [convoy]
  }                                                               [convoy]
  uav hawk {                                                      [hawk]
    start (0 km, -5 km) heading 90 deg speed 40 m/s               [hawk]
    speed 20 m/s .. 50 m/s                                        [hawk]
    accel -2 m/s^2 .. 2 m/s^2                                     [hawk]
    turn rate 10 deg/s                                            [hawk]
    sensor range 3 km noise 10 m                                  [hawk]
    guidance gradient { track convoy  proximity 1.5 km  hdc 45 deg  gains ch7 } [hawk]
  }                                                               [hawk]
  uav kite {                                                      [kite]
    start (-3 km, -6 km) heading 90 deg speed 40 m/s              [kite]
    speed 20 m/s .. 50 m/s                                        [kite]
    accel -2 m/s^2 .. 2 m/s^2                                     [kite]
    turn rate 10 deg/s                                            [kite]
    sensor range 3 km noise 10 m                                  [kite]
    guidance gradient { track convoy  proximity 1.5 km  hdc 45 deg  gains ch7 } [kite]
  }                                                               [kite]
  {mission}
}
"#;

/// `wrap=uav`: the fragment is the body of `uav scout { … }`, and each of these lines whose key
/// the fragment does not set is added.
const UAV: (&str, &[&str]) = (
    "uav scout",
    &[
        "start (-5 km, 5 km) heading 0 deg speed 40 m/s",
        "speed 20 m/s .. 50 m/s",
        "accel -2 m/s^2 .. 2 m/s^2",
        "turn rate 10 deg/s",
        "guidance tps { waypoints [(5 km, 10 km) within 500 m between 1 min .. 50 min] }",
    ],
);
/// `wrap=target`: the body of `target truck { … }`, with these defaults.
const TARGET: (&str, &[&str]) = (
    "target truck",
    &[
        "start (-3 km, 3 km)",
        "speed(t) = 10 m/s",
        "heading(t) = 0 deg",
    ],
);
/// `wrap=predict`: the body of `predict delivery { … }` (the `dsl/GRAMMAR.md` example).
const PREDICT: (&str, &[&str]) = (
    "predict delivery",
    &[
        "from (1000 m, 9000 m, 0 m) at 0 s",
        "to (9000 m, 2000 m, 0 m) at 767 s",
        "cruise 14 m/s",
        "accel 4 m/s^2",
        "vertical accel 4 m/s^2",
        "vmax 17 m/s",
        "clearance 4 m",
        "margin 3 m",
        "window 30 s",
        "grid x 0 m .. 10000 m, y 0 m .. 10000 m, z 0 m .. 700 m",
        "cells (200, 200, 250)",
        "band (3 m, 10 m)",
        "diffusion 1 m^2/s",
        "weights (0.1, 0.3, 0.6)",
        "smoothing alpha 0.5 iterations 50",
        "buffer 3",
        "samples 400",
        "output step 120 s",
    ],
);

/// The key a line sets: its first word, or first two for the two-word keys.
fn key(line: &str) -> String {
    let mut w = line.split_whitespace();
    let first = w.next().unwrap_or_default().to_string();
    let two = format!("{first} {}", w.next().unwrap_or_default());
    const TWO: &[&str] = &["turn rate", "vertical accel", "output step"];
    if TWO.contains(&two.as_str()) {
        two
    } else {
        first
    }
}

fn keys(fragment: &str) -> Vec<String> {
    fragment
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("//"))
        .map(key)
        .collect()
}

/// `head { fragment + the defaults it does not override }`.
fn entity(head: &str, defaults: &[&str], fragment: &str) -> String {
    let set = keys(fragment);
    let mut out = format!("{head} {{\n{fragment}");
    for d in defaults {
        if !set.contains(&key(d)) {
            out.push_str(d);
            out.push('\n');
        }
    }
    out.push_str("}\n");
    out
}

/// `sortie` lines of shell blocks that are not run, with the reason.
const NOT_RUN: &[(&str, &str)] = &[
    (
        "sortie check specs/*.mission",
        "flies every spec (minutes); tests/check runs the same corpus",
    ),
    (
        "sortie check specs/ch7-case1.mission --report",
        "the HTML report of a 1-hour mission; tests/report renders and screenshots it",
    ),
    (
        "sortie explain specs/ch7-case1.mission",
        "flies a 1-hour mission; cli/tests/explain.rs runs it",
    ),
    (
        "sortie predict specs/bb-delivery.mission",
        "the full-resolution prediction; cli/tests/predict.rs runs it",
    ),
    (
        "sortie check specs/demo-uncertain.mission --runs auto",
        "hundreds of flights; cli/tests/montecarlo.rs runs --runs",
    ),
    (
        "sortie check specs/demo-uncertain.mission --runs 1000",
        "a thousand flights; cli/tests/montecarlo.rs runs --runs",
    ),
    (
        "sortie check specs/demo-uncertain.mission --runs 10000",
        "a shard of ten thousand flights; cli/tests/montecarlo.rs shards and merges",
    ),
    (
        "sortie merge sweep.csv part-*.json",
        "needs the parts of every machine (the example makes one); cli/tests/sweep.rs merges",
    ),
];

/// Pages whose generators belong to other work and hold no mission examples: only their
/// `mission` blocks (if any) are run.
const LENIENT: &[&str] = &[
    "docs/benchmarks.md",
    "docs/fidelity.md",
    "docs/tables.md",
    "docs/falsify.md",
];

#[derive(Debug, Clone)]
struct Block {
    file: String,
    line: usize,
    info: String,
    text: String,
}

/// The fenced blocks of a Markdown page (``` fences, any indentation).
fn blocks(file: &str, text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<(usize, String, String, usize)> = None; // line, info, text, indent
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        match &mut open {
            None => {
                if let Some(info) = trimmed.strip_prefix("```") {
                    open = Some((i + 1, info.trim().to_string(), String::new(), indent));
                }
            }
            Some((start, info, body, ind)) => {
                if trimmed.starts_with("```") && trimmed.trim_end() == "```" {
                    out.push(Block {
                        file: file.to_string(),
                        line: *start,
                        info: info.clone(),
                        text: std::mem::take(body),
                    });
                    open = None;
                } else {
                    body.push_str(line.get(*ind..).unwrap_or(line.trim_start()));
                    body.push('\n');
                }
            }
        }
    }
    assert!(open.is_none(), "{file}: a ``` fence is never closed");
    out
}

/// Split an info string into words; `key="a b"` keeps its quoted spaces.
fn words(info: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for c in info.chars() {
        match c {
            '"' => quoted = !quoted,
            c if c.is_whitespace() && !quoted => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            c => cur.push(c),
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

#[derive(Debug, Default)]
struct Claim {
    expect: String,
    says: Vec<String>,
    wrap: Option<String>,
    without: Vec<String>,
}

fn claim(b: &Block) -> Claim {
    let mut c = Claim {
        expect: "ok".into(),
        ..Claim::default()
    };
    for w in words(&b.info).into_iter().skip(1) {
        let (k, v) = w
            .split_once('=')
            .unwrap_or_else(|| panic!("{}:{}: `{w}` is not key=value", b.file, b.line));
        match k {
            "expect" => c.expect = v.to_string(),
            "says" => c.says.push(v.replace('+', " ")),
            "suggests" => c.says.push(format!("did you mean `{v}`?")),
            "wrap" => c.wrap = Some(v.to_string()),
            "without" => c.without = v.split(',').map(str::to_string).collect(),
            _ => panic!(
                "{}:{}: unknown word `{k}` in the info string",
                b.file, b.line
            ),
        }
    }
    c
}

/// The whole mission a block stands for.
fn assemble(b: &Block, c: &Claim) -> Result<String, String> {
    let text = b.text.as_str();
    if text.contains('…') || text.contains("...") {
        return Err("a mission block may not elide (`…`, `...`)".into());
    }
    let whole = text.trim_start().starts_with("mission \"");
    let wrap = match (&c.wrap, whole) {
        (None, true) => return Ok(text.to_string()),
        (Some(_), true) => return Err("a whole mission takes no `wrap=`".into()),
        (None, false) => {
            return Err(
                "a fragment says where it goes: `wrap=mission|map|uav|target|predict`".into(),
            );
        }
        (Some(w), false) => w.as_str(),
    };
    const PARTS: &[&str] = &["settings", "map", "threat", "convoy", "hawk", "kite"];
    for w in &c.without {
        if !PARTS.contains(&w.as_str()) {
            return Err(format!("`without={w}`: no such part"));
        }
    }
    let (map_fill, mission_fill) = match wrap {
        "mission" => (String::new(), text.to_string()),
        "map" => (text.to_string(), String::new()),
        "uav" => (String::new(), entity(UAV.0, UAV.1, text)),
        "target" => (String::new(), entity(TARGET.0, TARGET.1, text)),
        "predict" => (String::new(), entity(PREDICT.0, PREDICT.1, text)),
        w => return Err(format!("unknown wrapper `{w}`")),
    };
    if wrap == "map" && c.without.iter().any(|w| w == "map") {
        return Err("`wrap=map` without the map".into());
    }
    let map_keys = if wrap == "map" {
        keys(text)
    } else {
        Vec::new()
    };
    let without = |part: &str| c.without.iter().any(|w| w == part);
    let mut out = String::new();
    for line in BASE.lines() {
        let (body, tag) = match line.rfind('[') {
            Some(i) if line.ends_with(']') => (line[..i].trim_end(), &line[i + 1..line.len() - 1]),
            _ => (line, ""),
        };
        let part = tag.split(':').next().unwrap_or_default();
        if !part.is_empty() && (without(part) || (part == "threat" && without("map"))) {
            continue;
        }
        if part == "map" && tag.contains(':') && map_keys.contains(&tag[4..].to_string()) {
            continue;
        }
        match body.trim() {
            "{map}" => out.push_str(&map_fill),
            "{mission}" => out.push_str(&mission_fill),
            _ => {
                out.push_str(body);
                out.push('\n');
            }
        }
    }
    Ok(out)
}

fn sortie(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .output()
        .expect("spawn sortie")
}

fn text_of(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Run one mission block; `Err` says how the claim failed.
fn run_mission(b: &Block, scratch: &Path, n: usize) -> Result<(), String> {
    let c = claim(b);
    let mission = assemble(b, &c)?;
    let dir = scratch.join(format!("m{n}"));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("doc.mission");
    std::fs::write(&file, &mission).unwrap();
    let code = |o: &Output| o.status.code().unwrap_or(-1);
    let e = c.expect.as_str();
    let (out, ok) = if e == "ok" || e.starts_with('E') || e.starts_with('W') {
        let o = sortie(&["compile", "doc.mission"], &dir);
        let t = text_of(&o);
        let ok = match e {
            "ok" => code(&o) == 0 && !t.contains("error[") && !t.contains("warning["),
            _ if e.starts_with('E') => code(&o) == 2 && t.contains(&format!("error[{e}]")),
            _ => code(&o) == 0 && t.contains(&format!("warning[{e}]")) && !t.contains("error["),
        };
        (o, ok)
    } else if e == "pass" || e.starts_with('P') {
        let o = sortie(&["check", "doc.mission", "--format", "json"], &dir);
        let ok = if e == "pass" {
            code(&o) == 0
        } else {
            code(&o) == 1 && failed_codes(&o).iter().any(|x| x == e)
        };
        (o, ok)
    } else {
        return Err(format!("unknown claim `expect={e}`"));
    };
    let t = text_of(&out);
    let missing: Vec<&String> = c.says.iter().filter(|s| !t.contains(s.as_str())).collect();
    if !ok || !missing.is_empty() {
        return Err(format!(
            "claims expect={e}{}; exit {}:\n{t}\n--- the mission run:\n{mission}",
            if missing.is_empty() {
                String::new()
            } else {
                format!(", output lacks {missing:?}")
            },
            code(&out)
        ));
    }
    Ok(())
}

/// The codes of the verdicts that do not pass in a `sortie check --format json` output.
fn failed_codes(o: &Output) -> Vec<String> {
    let v: serde_json::Value = match serde_json::from_slice(&o.stdout) {
        Ok(v) => v,
        Err(_) => return Vec::new(),
    };
    let mut out = Vec::new();
    for m in v["missions"].as_array().into_iter().flatten() {
        for r in m["rules"].as_array().into_iter().flatten() {
            if r["verdict"].as_str() != Some("pass")
                && let Some(code) = r["code"].as_str()
            {
                out.push(code.to_string());
            }
        }
    }
    out
}

fn pages() -> Vec<String> {
    let mut v = vec!["README.md".to_string(), "dsl/GRAMMAR.md".to_string()];
    let mut docs: Vec<String> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .map(|p| format!("docs/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    docs.sort();
    v.extend(docs);
    v
}

/// Every mission block of every page does what it claims; no mission hides in an unmarked block.
#[test]
fn every_mission_example_does_what_the_text_says() {
    let scratch = tempdir("missions");
    let mut all = Vec::new();
    let mut failures = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(root().join(&page)).unwrap();
        for b in blocks(&page, &text) {
            let lang = words(&b.info).first().cloned().unwrap_or_default();
            if lang == "mission" {
                all.push(b);
            } else if LENIENT.contains(&page.as_str()) {
            } else if lang.is_empty() {
                failures.push(format!(
                    "{}:{}: a block with no info string; say what it is (```mission, ```sh, ```text)",
                    b.file, b.line
                ));
            } else if lang == "text"
                && b.text.trim_start().starts_with("mission \"")
                && !b.text.contains('<')
            {
                failures.push(format!(
                    "{}:{}: a mission in a block marked `{}`; mark it ```mission",
                    b.file, b.line, b.info
                ));
            }
        }
    }
    assert!(all.len() > 50, "only {} mission blocks found", all.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(b) = all.get(i) else { break };
                    if let Err(e) = run_mission(b, &scratch, i) {
                        results
                            .lock()
                            .unwrap()
                            .push(format!("{}:{}: {e}", b.file, b.line));
                    }
                }
            });
        }
    });
    failures.extend(results.into_inner().unwrap());
    failures.sort();
    assert!(
        failures.is_empty(),
        "{} of {} doc examples are not true:\n\n{}",
        failures.len(),
        all.len(),
        failures.join("\n\n")
    );
}

fn tempdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sortie-docs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The `[exit N]` a shell line's comment claims (default 0).
fn claimed_exit(line: &str) -> i32 {
    line.find("[exit ")
        .and_then(|i| line[i + 6..].split(']').next())
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or(0)
}

/// Why a `sortie` line is not run, or `None` when it is.
fn skip_reason(cmd: &str) -> Option<String> {
    let code = cmd.split(" #").next().unwrap_or(cmd);
    if code.contains('…') || code.contains("FILE") || code.contains("DIR") || code.contains('$') {
        return Some("placeholder".into());
    }
    if code.contains(" [") {
        return Some("a synopsis (`[optional]` parts)".into());
    }
    if code.contains("--bless") {
        return Some("writes into the checkout".into());
    }
    for (prefix, why) in NOT_RUN {
        if code.starts_with(prefix) {
            return Some((*why).into());
        }
    }
    for arg in code.split_whitespace() {
        let is_file = [".mission", ".csv"].iter().any(|e| arg.ends_with(e)) && !arg.contains('*');
        let written = code.contains(&format!("-o {arg}")) || code.contains(&format!("merge {arg}"));
        if is_file && !written && !root().join(arg).exists() {
            return Some(format!("`{arg}` is a placeholder"));
        }
    }
    None
}

/// Every cheap `sortie` command of a shell block exits as its comment says.
#[test]
fn shell_examples_exit_as_documented() {
    let scratch = tempdir("sh");
    for d in ["specs", "tests", "golden", "docs"] {
        std::os::unix::fs::symlink(root().join(d), scratch.join(d)).unwrap();
    }
    let bin = Path::new(env!("CARGO_BIN_EXE_sortie")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    let mut failures = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(root().join(&page)).unwrap();
        for b in blocks(&page, &text) {
            let lang = words(&b.info).first().cloned().unwrap_or_default();
            if !["sh", "bash", "console"].contains(&lang.as_str()) {
                continue;
            }
            // Join `\` continuations: (first line number, command).
            let mut commands: Vec<(usize, String)> = Vec::new();
            let mut cont = false;
            for (k, line) in b.text.lines().enumerate() {
                let line = line.trim();
                match commands.last_mut() {
                    Some((_, c)) if cont => {
                        c.pop();
                        c.push(' ');
                        c.push_str(line);
                    }
                    _ => commands.push((k, line.trim_start_matches("$ ").to_string())),
                }
                cont = line.ends_with('\\');
            }
            for (k, line) in &commands {
                let line = line.as_str();
                if !line.starts_with("sortie ") {
                    continue;
                }
                if skip_reason(line).is_some() {
                    continue;
                }
                let o = Command::new("sh")
                    .arg("-c")
                    .arg(line)
                    .current_dir(&scratch)
                    .env("PATH", &path)
                    .env("NO_COLOR", "1")
                    .stdin(Stdio::null())
                    .output()
                    .unwrap();
                ran += 1;
                let want = claimed_exit(line);
                if o.status.code() != Some(want) {
                    failures.push(format!(
                        "{}:{}: `{line}` exits {:?}, the text says {want}:\n{}",
                        b.file,
                        b.line + 1 + *k,
                        o.status.code(),
                        text_of(&o)
                    ));
                }
            }
        }
    }
    assert!(ran >= 8, "only {ran} shell commands ran");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn the_base_mission_flies_and_holds() {
    let b = Block {
        file: "BASE".into(),
        line: 0,
        info: "mission wrap=mission expect=pass".into(),
        text: "rule clear: always ptem(hawk) < fr\n".into(),
    };
    run_mission(&b, &tempdir("base"), 0).unwrap();
}

/// The whole mission block of `docs/tutorial.md` (its only block that starts with `mission "`).
fn tutorial_mission() -> String {
    let text = std::fs::read_to_string(root().join("docs/tutorial.md")).unwrap();
    let whole: Vec<Block> = blocks("docs/tutorial.md", &text)
        .into_iter()
        .filter(|b| b.info.starts_with("mission") && b.text.starts_with("mission \""))
        .collect();
    assert_eq!(whole.len(), 1, "the tutorial has one whole mission");
    whole[0].text.clone()
}

/// The tutorial's file is its whole mission, byte for byte after the file's header comment, and
/// canonical (`sortie fmt --check`).
#[test]
fn tutorial_file_is_the_tutorial_mission() {
    let file = std::fs::read_to_string(root().join("docs/tutorial/first.mission")).unwrap();
    let body = &file[file.find("mission \"").unwrap()..];
    assert_eq!(body, tutorial_mission());
    let o = sortie(&["fmt", "--check", "docs/tutorial/first.mission"], &root());
    assert_eq!(o.status.code(), Some(0), "not canonical: {}", text_of(&o));
}

/// The tutorial's numbers: the peak 1/(2π σx σy) and the radii r = σ·sqrt(2 ln(peak/c)) of
/// the `fr` and `fmax` contours of `radar`, computed here from the mission's own values, must
/// be the ones printed, and the engine's PTEM must equal `fr` and `fmax` at those radii.
#[test]
fn tutorial_numbers() {
    let page = std::fs::read_to_string(root().join("docs/tutorial.md")).unwrap();
    let compiled = sortie_compiler::compile(&tutorial_mission());
    let plan = compiled.plan.expect("the tutorial mission compiles");
    let (sigma, mean) = (1000.0_f64, [0.0_f64, 0.0_f64]); // the text's radar: σ = 1 km at (0, 0)
    let ptem = sortie_engine::Ptem::new(&plan.map);
    assert_eq!(ptem.len(), 1, "one threat");
    let peak = 1.0 / (2.0 * std::f64::consts::PI * sigma * sigma); // per m²
    let at = |r: f64| ptem.value([mean[0] + r, mean[1]], 0.0);
    assert!(
        (at(0.0) - peak).abs() < 1e-12 * peak,
        "peak {} vs {peak}",
        at(0.0)
    );
    let fr = plan.map.fr_per_m2;
    let fmax = plan.map.fmax_per_m2.unwrap();
    let radius = |c: f64| sigma * (2.0 * (peak / c).ln()).sqrt();
    for (c, name) in [(fr, "fr"), (fmax, "fmax")] {
        let r = radius(c);
        assert!(
            (at(r) - c).abs() < 1e-9 * c,
            "{name}: PTEM at r = {r} m is {} per m², not {c}",
            at(r)
        );
        let printed = format!("**{:.2} km**", r / 1000.0);
        assert!(page.contains(&printed), "the tutorial lacks {printed}");
    }
    let printed = format!("peak = {:.3} /km²", peak * 1e6);
    assert!(page.contains(&printed), "the tutorial lacks `{printed}`");
    // The "no contour" example: σ = 3 km peaks below 0.05 /km².
    let peak3 = 1e6 / (2.0 * std::f64::consts::PI * 3000.0 * 3000.0);
    assert!(page.contains(&format!("the peak is {peak3:.4} /km²")));
    assert!(peak3 < 0.05);
    // "The straight line to the waypoint passes 0.25 km from the radar": start (-8, 0.5) km,
    // waypoint (8, 0) km.
    let (a, b) = ([-8000.0_f64, 500.0_f64], [8000.0_f64, 0.0_f64]);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let d = (dx * (a[1] - mean[1]) - dy * (a[0] - mean[0])).abs() / dx.hypot(dy);
    assert!(page.contains(&format!("passes {:.2} km from the radar", d / 1000.0)));
}

/// The CSV header the tutorial prints is the one `sortie run --out` writes.
#[test]
fn tutorial_csv_columns() {
    let page = std::fs::read_to_string(root().join("docs/tutorial.md")).unwrap();
    let dir = tempdir("csv");
    let o = sortie(
        &[
            "run",
            root().join("docs/tutorial/first.mission").to_str().unwrap(),
            "--out",
            "out",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text_of(&o));
    let csv = std::fs::read_to_string(dir.join("out/scout.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        page.contains(&format!("```text\n{header}\n```")),
        "the tutorial's column list is not `{header}`"
    );
    // "one row per guidance step" (step 3 s) and TPS states `case-1` … `case-5`, `finished` last.
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let col = |name: &str| header.split(',').position(|c| c == name).unwrap();
    let (t, state) = (col("t_s"), col("state"));
    for w in rows.windows(2) {
        let dt: f64 = w[1][t].parse::<f64>().unwrap() - w[0][t].parse::<f64>().unwrap();
        let last = w[1][state] == "finished";
        assert!(
            (dt - 3.0).abs() < 1e-9 || (last && dt > 0.0 && dt <= 3.0),
            "{w:?}"
        );
    }
    assert_eq!(rows.last().unwrap()[state], "finished");
    for r in &rows[..rows.len() - 1] {
        assert!(
            ["case-1", "case-2", "case-3", "case-4", "case-5"].contains(&r[state]),
            "state {:?}",
            r[state]
        );
    }
}

/// The defaults table of `dsl/GRAMMAR.md` for `seed` and `response`, against the Plan of a
/// mission that writes neither.
#[test]
fn grammar_defaults_are_the_compilers() {
    let page = std::fs::read_to_string(root().join("dsl/GRAMMAR.md")).unwrap();
    assert!(page.contains("| `seed` | 0 |"));
    assert!(page.contains("| `response` | `heading 0.5 s, speed 0.01 s` (Ch. 7) |"));
    let dir = tempdir("defaults");
    let mission = BASE
        .lines()
        .filter(|l| !l.trim_start().starts_with("seed"))
        .map(|l| match l.rfind('[') {
            Some(i) if l.ends_with(']') => l[..i].trim_end(),
            _ => l,
        })
        .filter(|l| !l.trim().starts_with('{'))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("d.mission"), mission).unwrap();
    let o = sortie(&["compile", "d.mission", "--emit", "plan"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", text_of(&o));
    let plan: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(plan["seed"], 0);
    for v in plan["vehicles"].as_array().unwrap() {
        assert_eq!(v["response"]["heading_tau_s"], 0.5);
        assert_eq!(v["response"]["speed_tau_s"], 0.01);
    }
}
