//! The HTML safety report (`sortie check FILE --report OUT.html`, issue 14 item 1), checked
//! against oracles written apart from the report code:
//! * a real browser: Debian's headless Chromium loads the page with no console message, and a
//!   screenshot's map region is not blank (decoded with the `png` crate, pixels counted);
//! * the engine's pointwise PTEM value (`Ptem::value`, not the grid the contours are traced
//!   on): every fr contour vertex is where f = fr, by bisection along its lattice edge and, for
//!   the drawn SVG path, by the first-order distance |f − fr| / |∇f|;
//! * the JSON verdicts (`--format json`): every violation is marked at its witness time, and
//!   the violated lines of the spec are highlighted;
//! * byte identity across runs and thread counts, and between the HTML's inline figures and
//!   the Markdown report's SVG files.
//!
//! Chromium: the test fails when `chromium` is missing and `SORTIE_REQUIRE_CHROMIUM` or `CI` is
//! set (`scripts/test-all` sets the first and installs it); it skips with a message otherwise.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("report")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run `sortie check SPEC --report OUT` (plus `extra` args and env), returning stdout.
fn check(spec: &str, out: &Path, extra: &[&str], threads: Option<&str>) -> String {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sortie"));
    cmd.current_dir(root())
        .arg("check")
        .arg(spec)
        .arg("--report")
        .arg(out)
        .args(extra);
    if let Some(n) = threads {
        cmd.env("RAYON_NUM_THREADS", n);
    }
    let o = cmd.output().expect("run sortie");
    let code = o.status.code();
    assert!(
        code == Some(0) || code == Some(1),
        "sortie check {spec} exited {code:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

const CASE: &str = "specs/ch7-case1.mission";

/// The ch7-case1 report and JSON verdicts, made once per test process.
fn case1() -> &'static (String, serde_json::Value) {
    static C: OnceLock<(String, serde_json::Value)> = OnceLock::new();
    C.get_or_init(|| {
        let d = out_dir("case1");
        let json = check(CASE, &d.join("r.html"), &["--format", "json"], None);
        let html = std::fs::read_to_string(d.join("r.html")).unwrap();
        (html, serde_json::from_str(&json).unwrap())
    })
}

fn plan_of(spec: &str) -> sortie_engine::plan::Plan {
    let src = std::fs::read_to_string(root().join(spec)).unwrap();
    sortie_compiler::compile(&src)
        .plan
        .expect("the reference spec compiles")
}

/// The value of attribute `name` in an element's opening tag text.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    Some(&tag[i..i + tag[i..].find('"')?])
}

/// The opening tags (text from `<` to `>`) that contain `needle`.
fn tags_with<'a>(html: &'a str, needle: &str) -> Vec<&'a str> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = html[from..].find(needle) {
        let at = from + k;
        let start = html[..at].rfind('<').unwrap();
        let end = at + html[at..].find('>').unwrap();
        out.push(&html[start..=end]);
        from = end;
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Chromium

fn chromium() -> Option<PathBuf> {
    for name in ["chromium", "chromium-browser"] {
        if let Ok(o) = Command::new("sh")
            .arg("-c")
            .arg(format!("command -v {name}"))
            .output()
            && o.status.success()
        {
            let p = String::from_utf8_lossy(&o.stdout).trim().to_string();
            if !p.is_empty() {
                return Some(PathBuf::from(p));
            }
        }
    }
    None
}

/// Screenshot `page` (1200 px wide) and return (console lines of the log, PNG path).
fn screenshot(browser: &Path, page: &Path, png: &Path, height: u32) -> Vec<String> {
    let o = Command::new(browser)
        .args([
            "--headless",
            "--disable-gpu",
            "--no-sandbox",
            "--no-first-run",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--window-size=1200,{height}"))
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("file://{}", page.canonicalize().unwrap().display()))
        .output()
        .expect("run chromium");
    assert!(
        png.exists(),
        "chromium wrote no screenshot (exit {:?}): {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stderr)
        .lines()
        .filter(|l| l.contains(":CONSOLE") || l.contains("Uncaught"))
        .map(str::to_string)
        .collect()
}

fn decode(png_path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(png_path).unwrap(),
    ));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px = buf[..info.buffer_size()]
        .chunks(ch)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, px)
}

fn hex(c: &str) -> [u8; 3] {
    let v = u32::from_str_radix(c.trim_start_matches('#'), 16).unwrap();
    [(v >> 16) as u8, (v >> 8) as u8, v as u8]
}

#[test]
fn chromium_renders_the_ch7_case1_report_without_console_messages_and_a_drawn_map() {
    let Some(browser) = chromium() else {
        let required = std::env::var_os("SORTIE_REQUIRE_CHROMIUM").is_some()
            || std::env::var_os("CI").is_some();
        assert!(
            !required,
            "chromium is not installed, but SORTIE_REQUIRE_CHROMIUM or CI is set: \
             `apt-get install chromium` (scripts/test-all does this)"
        );
        eprintln!("skipped: chromium is not installed (set SORTIE_REQUIRE_CHROMIUM to fail)");
        return;
    };
    let d = out_dir("chromium");
    // The detector first: a page that logs an error must show a console line, so an empty
    // list below means "no message", not "this chromium does not log".
    let bad = d.join("bad.html");
    std::fs::write(
        &bad,
        "<!DOCTYPE html><html><body><p>x</p><script>console.error('sortie-probe')</script></body></html>",
    )
    .unwrap();
    let probe = screenshot(&browser, &bad, &d.join("bad.png"), 200);
    assert!(
        probe.iter().any(|l| l.contains("sortie-probe")),
        "this chromium does not log console messages to stderr; the test cannot see errors"
    );

    let (html, _) = case1();
    let page = d.join("r.html");
    std::fs::write(&page, html).unwrap();
    let png = d.join("r.png");
    let console = screenshot(&browser, &page, &png, 2200);
    assert!(
        console.is_empty(),
        "the report logs to the console:\n{}",
        console.join("\n")
    );
    let (w, h, px) = decode(&png);
    // The map's frame is drawn in a colour used nowhere else, 2 px, crisp: its bounding box is
    // the map region.
    let frame = hex(sortie_cli::report::map::FRAME_COLOUR);
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for y in 0..h {
        for x in 0..w {
            if px[(y * w + x) as usize] == frame {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
    }
    assert!(
        x1 > x0 + 300 && y1 > y0 + 300,
        "the map frame is not on the screenshot (bounding box {x0},{y0}–{x1},{y1} of {w}×{h})"
    );
    // Inside: heat-map cells (exact palette colours: crisp rectangles) and track pixels.
    let heat: Vec<[u8; 3]> = sortie_cli::report::svg::HEAT
        .iter()
        .map(|c| hex(c))
        .collect();
    let (mut n_heat, mut n_other, mut n_total) = (0usize, 0usize, 0usize);
    let white = [255, 255, 255];
    for y in y0 + 3..y1 - 2 {
        for x in x0 + 3..x1 - 2 {
            let p = px[(y * w + x) as usize];
            n_total += 1;
            if heat.contains(&p) {
                n_heat += 1;
            } else if p != white && p != hex("#e4e4e4") {
                n_other += 1;
            }
        }
    }
    let heat_share = n_heat as f64 / n_total as f64;
    eprintln!(
        "map {}×{} px: heat-map pixels {:.1}%, other drawn pixels {:.1}%",
        x1 - x0,
        y1 - y0,
        100.0 * heat_share,
        100.0 * n_other as f64 / n_total as f64
    );
    // ch7-case1 has 17 threats over 30 km × 30 km with σ ≈ 1–2 km: f > fr/1000 covers a good
    // part of the area (the grid of the same map, counted below, gives the expected share).
    let plan = plan_of(CASE);
    let ptem = sortie_engine::Ptem::new(&plan.map);
    let g = ptem.grid(&plan.area, 100, 100, 0.0);
    let coloured = g.iter().filter(|&&f| f >= ptem.fr * 1e-3).count() as f64 / g.len() as f64;
    assert!(
        (heat_share - coloured).abs() < 0.15,
        "heat-map pixels cover {:.1}% of the map, the PTEM is ≥ fr/1000 on {:.1}% of its cells",
        100.0 * heat_share,
        100.0 * coloured
    );
    assert!(
        n_other as f64 / n_total as f64 > 0.005,
        "no tracks, contours or labels drawn in the map region"
    );
}

// ---------------------------------------------------------------------------------------------
// Content against independent computations

/// Bisection for f(p) = level on the segment a–b (f(a), f(b) on opposite sides).
fn bisect(f: impl Fn([f64; 2]) -> f64, a: [f64; 2], b: [f64; 2], level: f64) -> [f64; 2] {
    let (mut lo, mut hi) = (0.0, 1.0);
    let side = f(a) >= level;
    let at = |s: f64| [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if (f(at(m)) >= level) == side {
            lo = m
        } else {
            hi = m
        }
    }
    at(0.5 * (lo + hi))
}

#[test]
fn fr_contour_vertices_lie_where_the_engine_ptem_equals_fr() {
    let plan = plan_of(CASE);
    let ptem = sortie_engine::Ptem::new(&plan.map);
    let a = &plan.area;
    let n = sortie_cli::report::map::CONTOUR_CELLS;
    let (dx, dy) = (
        (a.x_max_m - a.x_min_m) / n as f64,
        (a.y_max_m - a.y_min_m) / n as f64,
    );
    let contours = sortie_cli::report::map::contours(&plan, 0.0);
    let (_, fr, lines) = contours.iter().find(|c| c.0 == "fr").unwrap();
    let vertices: Vec<[f64; 2]> = lines.iter().flatten().copied().collect();
    // Five restricted regions (r1…r5) are designed into this map, each a closed fr contour.
    assert!(
        lines.len() >= 5 && vertices.len() > 200,
        "{} lines",
        lines.len()
    );
    let f = |p: [f64; 2]| ptem.value(p, 0.0);
    let mut worst: f64 = 0.0;
    for v in &vertices {
        // The vertex is on a lattice edge between cell centres: on a column (vertical edge) or a
        // row (horizontal edge). The true crossing on that edge, by bisection on f.
        let ci = (v[0] - a.x_min_m) / dx - 0.5;
        let cj = (v[1] - a.y_min_m) / dy - 0.5;
        let (ea, eb) = if (ci - ci.round()).abs() < 1e-6 {
            let j = cj.floor();
            let x = a.x_min_m + (ci.round() + 0.5) * dx;
            (
                [x, a.y_min_m + (j + 0.5) * dy],
                [x, a.y_min_m + (j + 1.5) * dy],
            )
        } else {
            assert!((cj - cj.round()).abs() < 1e-6, "vertex {v:?} is on no edge");
            let i = ci.floor();
            let y = a.y_min_m + (cj.round() + 0.5) * dy;
            (
                [a.x_min_m + (i + 0.5) * dx, y],
                [a.x_min_m + (i + 1.5) * dx, y],
            )
        };
        assert!(
            (f(ea) >= *fr) != (f(eb) >= *fr),
            "the edge of vertex {v:?} does not straddle fr in the engine's pointwise value"
        );
        let root = bisect(f, ea, eb, *fr);
        let err = (root[0] - v[0]).hypot(root[1] - v[1]);
        // The linear interpolant L of f on the edge (length h) misses f by at most
        // e = h²/8 · max|f''| (the interpolation remainder), so its root is within
        // e / min|f'| of the true one. Both derivatives from the engine's value, sampled.
        let h = (eb[0] - ea[0]).hypot(eb[1] - ea[1]);
        let k = 64;
        let at = |s: f64| f([ea[0] + s * (eb[0] - ea[0]), ea[1] + s * (eb[1] - ea[1])]);
        let vals: Vec<f64> = (0..=k).map(|i| at(i as f64 / k as f64)).collect();
        let step = h / k as f64;
        let d2 = vals
            .windows(3)
            .map(|w| ((w[2] - 2.0 * w[1] + w[0]) / (step * step)).abs())
            .fold(0.0, f64::max);
        let d1 = vals
            .windows(2)
            .map(|w| ((w[1] - w[0]) / step).abs())
            .fold(f64::INFINITY, f64::min);
        let bound = h * h / 8.0 * d2 * 1.05 / d1 + 1e-6;
        assert!(
            err <= bound,
            "vertex {v:?}: {err} m from the true crossing, above the interpolation bound {bound} m"
        );
        worst = worst.max(err);
    }
    eprintln!(
        "{} fr vertices; largest distance to the true crossing {worst:.3} m (cell {dx} m)",
        vertices.len()
    );
    // And on the page, under a pixel (640 px for 30 km: 47 m a pixel).
    assert!(worst < 30e3 / 640.0, "largest vertex error {worst} m");
    // docs/report.md quotes this measurement: keep it true.
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/report.md"))
        .expect("docs/report.md");
    let quoted = format!("at most {:.0} m on {:.0} m cells", worst, dx);
    assert!(
        doc.contains(&quoted),
        "docs/report.md should say \"{quoted}\" (measured on ch7-case1)"
    );
}

#[test]
fn the_drawn_fr_contour_is_on_the_level_set_within_the_pixel_rounding() {
    let (html, _) = case1();
    let plan = plan_of(CASE);
    let ptem = sortie_engine::Ptem::new(&plan.map);
    let map_start = html.find("id=\"f0-map\"").expect("the map figure");
    let map = &html[map_start..];
    let group = tags_with(map, "class=\"contours\"")[0];
    let fr: Vec<f64> = attr(group, "data-frame")
        .unwrap()
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    let [left, top, width, height, x0, x1, y0, y1] = fr[..] else {
        panic!()
    };
    let path = tags_with(map, "data-level=\"fr\"")[0];
    let d = attr(path, "d").unwrap();
    let m_per_px = (x1 - x0) / width;
    let (_, _, lines) = sortie_cli::report::map::contours(&plan, 0.0)
        .into_iter()
        .find(|c| c.0 == "fr")
        .unwrap();
    let lib: Vec<[f64; 2]> = lines.into_iter().flatten().collect();
    let mut n = 0;
    let mut worst: f64 = 0.0;
    let mut worst_level: f64 = 0.0;
    for (k, cmd) in d.split(['M', 'L']).filter(|s| !s.is_empty()).enumerate() {
        let (px, py) = cmd.split_once(' ').unwrap();
        let (px, py): (f64, f64) = (px.parse().unwrap(), py.parse().unwrap());
        let p = [
            x0 + (px - left) / width * (x1 - x0),
            y1 - (py - top) / height * (y1 - y0),
        ];
        let q = lib[k];
        worst = worst.max((p[0] - q[0]).hypot(p[1] - q[1]));
        let (v, g) = (ptem.value(p, 0.0), ptem.gradient(p, 0.0));
        worst_level = worst_level.max((v - ptem.fr).abs() / g[0].hypot(g[1]));
        n += 1;
    }
    eprintln!(
        "{n} drawn fr vertices: largest offset from the contour {worst:.2} m; first-order distance to f = fr {worst_level:.2} m"
    );
    assert_eq!(n, lib.len(), "every contour vertex is drawn");
    // Rounding to 0.1 px moves a point by at most 0.05·√2 px.
    assert!(worst <= 0.0711 * m_per_px, "{worst} m");
    // The drawn line is on the level set to within a pixel.
    assert!(worst_level < m_per_px, "{worst_level} m");
}

#[test]
fn every_violation_is_marked_on_the_map_and_the_plots_at_its_witness_time() {
    let (html, json) = case1();
    let verdicts = json["missions"][0]["rules"]
        .as_array()
        .unwrap_or_else(|| panic!("verdicts in the JSON: {json}"));
    let failing: Vec<_> = verdicts.iter().filter(|v| v["verdict"] != "pass").collect();
    // ch7-case1 expects old-clear and no_incursion(old) to be violated at ~241 s.
    assert!(
        failing.len() >= 2,
        "the spec's expected violations: {failing:?}"
    );
    let marks = tags_with(html, "class=\"violation\"");
    for v in &failing {
        let name = v["name"].as_str().unwrap();
        let t = v["witness"]["t_s"]
            .as_f64()
            .or(v["first_violation_s"].as_f64())
            .unwrap_or_else(|| panic!("{name} has no witness time"));
        let m = marks
            .iter()
            .find(|m| attr(m, "data-verdict") == Some(&sortie_cli::report::svg::esc(name)))
            .unwrap_or_else(|| panic!("{name} is not marked on the map"));
        let mt: f64 = attr(m, "data-t").unwrap().parse().unwrap();
        assert!(
            (mt - t).abs() < 1e-3,
            "{name}: marked at {mt} s, witness {t} s"
        );
        if let Some(p) = v["witness"]["position_m"].as_array() {
            let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            let mx: f64 = attr(m, "data-x").unwrap().parse().unwrap();
            let my: f64 = attr(m, "data-y").unwrap().parse().unwrap();
            assert!(
                (mx - x).abs() < 0.06 && (my - y).abs() < 0.06,
                "{name} position"
            );
        }
        // And on the vehicle's time plots, as a vertical line at the same time.
        let lines = tags_with(html, "class=\"violation-time\"");
        assert!(
            lines.iter().any(|l| attr(l, "data-verdict")
                == Some(&sortie_cli::report::svg::esc(name))
                && (attr(l, "data-t").unwrap().parse::<f64>().unwrap() - t).abs() < 1e-3),
            "{name} has no time mark on the plots"
        );
        // Its row quotes the spec text of its line (the rule as written).
        let row = tags_with(html, "class=\"verdict\"")
            .into_iter()
            .find(|t| attr(t, "data-verdict") == Some(&sortie_cli::report::svg::esc(name)))
            .unwrap_or_else(|| panic!("{name} has no row"));
        let at = html.find(row).unwrap();
        let row_text = &html[at..at + html[at..].find("</tr>").unwrap()];
        if name == "old-clear" {
            assert!(
                row_text.contains("rule old-clear: always ptem(old) &lt; fr"),
                "{row_text}"
            );
        }
        // Its spec line is highlighted in the source listing.
        if let Some(line) = v["line"].as_u64() {
            assert!(
                html.contains(&format!("class=\"hl\" data-line=\"{line}\"")),
                "{name}: line {line} is not highlighted"
            );
        }
    }
    assert_eq!(
        marks.len(),
        failing.iter().filter(|v| v["witness"].is_object()).count(),
        "one map marker per violation with a witness"
    );
}

#[test]
fn the_page_is_self_contained_and_has_every_panel() {
    let (html, _) = case1();
    assert!(!html.contains("<script"), "no script");
    let without_ns = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(
        !without_ns.contains("http://") && !without_ns.contains("https://"),
        "no link outside the page"
    );
    for needle in [
        "data-level=\"fr\"",
        "class=\"zones\"",
        "class=\"track\" data-entity=\"new\"",
        "class=\"track\" data-entity=\"old\"",
        "class=\"track\" data-entity=\"convoy\"",
        "class=\"estimate\"",
        "class=\"start\"",
        "class=\"end\"",
        "class=\"sensor\"",
        "class=\"proximity\"",
        "id=\"f0-vehicle-new\"",
        "id=\"f0-vehicle-old\"",
        "id=\"f0-separation\"",
        "class=\"state-band\"",
        "cumulative exposure",
        "commanded",
        "Vmax",
        "spec hash",
        "class=\"src\"",
        "no <code>predict</code> block",
    ] {
        assert!(html.contains(needle), "the page lacks {needle}");
    }
}

#[test]
fn the_report_is_the_same_bytes_across_runs_and_thread_counts() {
    let d = out_dir("stable");
    check(CASE, &d.join("a.html"), &[], Some("1"));
    check(CASE, &d.join("b.html"), &[], Some("2"));
    let a = std::fs::read(d.join("a.html")).unwrap();
    let b = std::fs::read(d.join("b.html")).unwrap();
    assert!(a == b, "1 thread and 2 threads give different reports");
    let (html, _) = case1();
    assert!(a == html.as_bytes(), "two runs give different reports");
}

#[test]
fn the_markdown_report_links_svgs_written_beside_it() {
    let d = out_dir("markdown");
    check(CASE, &d.join("r.md"), &[], None);
    let md = std::fs::read_to_string(d.join("r.md")).unwrap();
    let (html, _) = case1();
    let links: Vec<&str> = md
        .match_indices("](")
        .filter_map(|(i, _)| {
            let rest = &md[i + 2..];
            let l = &rest[..rest.find(')')?];
            l.ends_with(".svg").then_some(l)
        })
        .collect();
    assert!(links.len() >= 4, "map, two vehicles, separation: {links:?}");
    for l in links {
        let svg = std::fs::read_to_string(d.join(l)).unwrap_or_else(|e| panic!("{l}: {e}"));
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert!(svg.ends_with("</svg>\n"));
        assert!(
            html.contains(&svg),
            "{l} is not the figure the HTML report shows"
        );
    }
}

#[test]
fn a_time_varying_map_gets_small_multiples_and_a_predicting_spec_its_prediction() {
    // demo.mission: a moving Gaussian (velocity 15 m/s), a hard zone, TPS waypoints.
    let d = out_dir("demo");
    check("specs/demo.mission", &d.join("r.html"), &[], None);
    let html = std::fs::read_to_string(d.join("r.html")).unwrap();
    for n in 0..4 {
        assert!(
            html.contains(&format!("id=\"f0-map-t{n}\"")),
            "small multiple {n}"
        );
    }
    assert!(html.contains("class=\"waypoint\""));
    assert!(html.contains("data-zone=\"tower\""));
    // The contour at the last instant is the first one moved by the threat's velocity: its
    // data-t differs and so does its path.
    let paths = tags_with(&html, "data-level=\"fr\"");
    assert!(paths.len() >= 5);
    assert_ne!(attr(paths[1], "d"), attr(paths[4], "d"));
}

#[test]
fn a_predicting_spec_gets_its_heat_maps_and_rmse_curve() {
    let d = out_dir("predict");
    check("specs/bb-delivery.mission", &d.join("r.html"), &[], None);
    let html = std::fs::read_to_string(d.join("r.html")).unwrap();
    assert!(
        html.contains("id=\"f0-prediction-delivery\""),
        "prediction figure"
    );
    // Three instants, each a heat map of its cells.
    assert_eq!(tags_with(&html, "class=\"pdf\"").len(), 3);
    assert!(html.contains("RMSE of the Monte Carlo histogram"));
    assert!(!html.contains("no <code>predict</code> block"));
}
