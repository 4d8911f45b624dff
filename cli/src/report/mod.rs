//! The safety report of `sortie check FILE --report OUT.html` (and the figures of
//! `--report OUT.md`): a self-contained page — no script, no network, inline SVG written by hand
//! with fixed decimals, so the same spec and seed give the same bytes on any thread count.
//!
//! What each figure shows is documented in `docs/report.md`. The figures:
//! * [`map::figure`]: the threat map (heat map, fmax/fr contours, zones with margins, waypoints,
//!   tracks with time ticks, estimates, sensor/proximity circles, violations at their witness);
//!   small multiples at four instants when the map changes over the flight;
//! * [`plots::vehicle_figure`]: per vehicle, PTEM, exposure, heading, turn rate, speed, state;
//! * [`plots::separation_figure`]: separation per pair, distance to the tracked target;
//! * [`plots::prediction_figure`]: per `predict` block, heat maps and the RMSE-vs-n curve.

pub mod contour;
pub mod map;
pub mod plots;
pub mod svg;

use sortie_checker::{CheckedFile, Manifest, Verdict};
use sortie_engine::plan::Plan;
use sortie_engine::trajectory::Flight;
use std::collections::BTreeMap;
use std::fmt::Write;
use svg::{esc, num};

/// One checked file as the report draws it.
#[derive(Debug)]
pub struct Input<'a> {
    pub file: CheckedFile<'a>,
    pub source: &'a str,
    pub plan: Option<&'a Plan>,
    pub flight: Option<&'a Flight>,
}

/// One figure: a standalone SVG document.
#[derive(Debug)]
pub struct Figure {
    pub slug: String,
    pub title: String,
    pub svg: String,
}

/// The instants of the small multiples: start, thirds, end.
pub fn snapshot_instants(plan: &Plan) -> [f64; 4] {
    let t = plan.duration_s;
    [0.0, t / 3.0, 2.0 * t / 3.0, t]
}

/// The instants at which the main map draws sensor and proximity circles.
pub fn circle_instants(plan: &Plan) -> [f64; 3] {
    let t = plan.duration_s;
    [0.25 * t, 0.5 * t, 0.75 * t]
}

/// Every figure of file `k`, in page order.
pub fn figures(k: usize, input: &Input) -> Vec<Figure> {
    let Some(plan) = input.plan else {
        return Vec::new();
    };
    let report = input.file.report;
    let mut out = Vec::new();
    let id = |s: &str| format!("f{k}-{s}");
    out.push(Figure {
        slug: "map".into(),
        title: "Threat map at t = 0 s with the whole flight".into(),
        svg: map::figure(
            plan,
            input.flight,
            report,
            &map::MapSpec {
                id: &id("map"),
                t_s: 0.0,
                width_px: 640.0,
                full: true,
                circles_at: &circle_instants(plan),
            },
        ),
    });
    let instants = snapshot_instants(plan);
    if map::time_varying(plan, &instants) {
        for (n, &t) in instants.iter().enumerate() {
            out.push(Figure {
                slug: format!("map-t{n}"),
                title: format!("Threat map at t = {} s (tracks so far)", num(t)),
                svg: map::figure(
                    plan,
                    input.flight,
                    report,
                    &map::MapSpec {
                        id: &id(&format!("map-t{n}")),
                        t_s: t,
                        width_px: 300.0,
                        full: false,
                        circles_at: &[t],
                    },
                ),
            });
        }
    }
    if let Some(flight) = input.flight {
        for (v, veh) in plan.vehicles.iter().enumerate() {
            let slug = format!("vehicle-{}", slugify(&veh.name));
            if let Some(svg) = plots::vehicle_figure(plan, flight, report, v, &id(&slug)) {
                out.push(Figure {
                    slug,
                    title: format!("Vehicle {} over time", veh.name),
                    svg,
                });
            }
        }
        if let Some(svg) = plots::separation_figure(plan, flight, report, &id("separation")) {
            out.push(Figure {
                slug: "separation".into(),
                title: "Separation and tracking distance over time".into(),
                svg,
            });
        }
        for p in &flight.predictions {
            let slug = format!("prediction-{}", slugify(&p.name));
            out.push(Figure {
                svg: plots::prediction_figure(p, &id(&slug)),
                title: format!("Prediction {}", p.name),
                slug,
            });
        }
    }
    out
}

/// A name as a file-name and id fragment: ASCII alphanumerics, `-` and `_` kept, others `_`.
pub fn slugify(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn verdict_word(v: &Verdict) -> &'static str {
    if v.expected {
        "expected violation"
    } else {
        v.outcome.as_str()
    }
}

const STYLE: &str = "body{font-family:'DejaVu Sans',Arial,sans-serif;margin:1.5em;color:#111;max-width:1100px}\
table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:left;vertical-align:top}\
.fail{color:#b00020;font-weight:bold}.pass{color:#006400}.expected{color:#8a5a00}\
figure{margin:1em 0}figcaption{font-size:0.9em;color:#333;max-width:760px}\
.multiples{display:flex;flex-wrap:wrap;gap:4px}\
pre.src{background:#fafafa;border:1px solid #ddd;padding:4px;font-size:12px;line-height:1.35}\
pre.src span{display:block}pre.src .hl{background:#ffd6d6}pre.src .ln{color:#888;display:inline-block;width:3.5em}\
pre.src .why{color:#b00020;font-weight:bold}";

/// The self-contained HTML report of every checked file.
pub fn html(inputs: &[Input]) -> String {
    let files: Vec<CheckedFile> = inputs.iter().map(|i| i.file.clone()).collect();
    let m = Manifest::of(&files);
    let mut s = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; img-src data:\">\n<title>Sortie safety report</title>\n",
    );
    let _ = writeln!(s, "<style>{STYLE}</style>\n</head>\n<body>");
    s.push_str("<h1>Sortie safety report</h1>\n");
    let _ = writeln!(
        s,
        "<p>Manifest: sortie {} — {} mission(s). The same spec (hash) and seed give the same report, byte for byte.</p>",
        esc(&m.sortie_version),
        files.len()
    );
    s.push_str("<table class=\"manifest\"><tr><th>file</th><th>mission</th><th>spec hash (of the file's bytes)</th><th>seed</th><th>sortie</th></tr>\n");
    for (e, i) in m.specs.iter().zip(inputs) {
        let _ = writeln!(
            s,
            "<tr><td><code>{}</code></td><td><code>{}</code></td><td><code>{}</code></td><td>{}</td><td>{}</td></tr>",
            esc(&e.file),
            esc(&i.file.report.mission),
            esc(&e.spec_hash),
            e.seed,
            esc(&m.sortie_version)
        );
    }
    s.push_str("</table>\n");
    for (k, input) in inputs.iter().enumerate() {
        file_section(&mut s, k, input);
    }
    s.push_str("</body>\n</html>\n");
    s
}

fn file_section(s: &mut String, k: usize, input: &Input) {
    let r = input.file.report;
    let fails = r.failures().count();
    let _ = writeln!(
        s,
        "<h2 id=\"f{k}\"><code>{}</code> — {}</h2>",
        esc(&r.mission),
        esc(input.file.path)
    );
    let _ = writeln!(
        s,
        "<p class=\"{}\">{}: {} of {} rules and properties hold{}.</p>",
        if fails == 0 { "pass" } else { "fail" },
        if fails == 0 { "PASS" } else { "FAIL" },
        r.verdicts.iter().filter(|v| v.holds()).count(),
        r.verdicts.len(),
        match r.verdicts.iter().filter(|v| v.expected).count() {
            0 => String::new(),
            n => format!("; {n} violation(s) are expected by the spec (`expect violation`)"),
        }
    );
    if let Some(plan) = input.plan {
        let vehicles: Vec<_> = plan
            .vehicles
            .iter()
            .map(|v| {
                format!(
                    "{} ({}, {}–{} m/s, turn {} deg/s{})",
                    v.name,
                    v.guidance.strategy_name(),
                    num(v.limits.speed_min_mps),
                    num(v.limits.speed_max_mps),
                    num(v.limits.turn_rate_radps.to_degrees()),
                    v.sensor
                        .as_ref()
                        .map_or(String::new(), |x| format!(", sensor {} m", num(x.range_m)))
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "<p>Area {}–{} km × {}–{} km, duration {} s, step {} s, fr {} /km²{}. Vehicles: {}. Targets: {}.</p>",
            num(plan.area.x_min_m / 1e3),
            num(plan.area.x_max_m / 1e3),
            num(plan.area.y_min_m / 1e3),
            num(plan.area.y_max_m / 1e3),
            num(plan.duration_s),
            num(plan.step_s),
            num(plan.map.fr_per_m2 * 1e6),
            plan.map
                .fmax_per_m2
                .map_or(String::new(), |m| format!(", fmax {} /km²", num(m * 1e6))),
            esc(&vehicles.join("; ")),
            esc(&plan
                .targets
                .iter()
                .map(|t| t.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")),
        );
    }
    s.push_str("<table class=\"verdicts\"><tr><th>verdict</th><th>name</th><th>code</th><th>margin</th><th>first violation</th><th>worst</th><th>witness</th><th>line</th><th>spec text</th><th>message</th></tr>\n");
    let src_lines: Vec<&str> = input.source.lines().collect();
    for v in &r.verdicts {
        let class = if v.holds() {
            "pass"
        } else if v.expected {
            "expected"
        } else {
            "fail"
        };
        let witness = v.witness.as_ref().map_or("-".to_string(), |w| {
            let mut t = w.vehicles.join(", ");
            if let Some(ts) = w.t_s {
                let _ = write!(t, " at {} s", num(ts));
            }
            if let Some(p) = w.position_m {
                let _ = write!(t, " ({} km, {} km)", num(p[0] / 1e3), num(p[1] / 1e3));
            }
            if let Some(th) = &w.threat {
                let _ = write!(t, ", {th}");
            }
            t
        });
        let line = v.loc.map_or("-".to_string(), |l| {
            format!("<a href=\"#f{k}-L{}\">{}:{}</a>", l.line, l.line, l.column)
        });
        // The rule or check as written, so the table reads without the spec open.
        let text = v
            .loc
            .and_then(|l| src_lines.get((l.line as usize).wrapping_sub(1)))
            .map_or(String::new(), |t| t.trim().to_string());
        let _ = writeln!(
            s,
            "<tr class=\"verdict\" data-verdict=\"{}\" data-outcome=\"{}\"><td class=\"{class}\">{}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{line}</td><td><code>{}</code></td><td>{}</td></tr>",
            esc(&v.name),
            v.outcome.as_str(),
            verdict_word(v),
            esc(&v.name),
            esc(&v.code),
            esc(&v
                .margin
                .map_or("-".into(), |x| format!("{} {}", num(x), v.unit))),
            v.first_violation_s
                .map_or("-".into(), |t| format!("{} s", num(t))),
            v.worst_s.map_or("-".into(), |t| format!("{} s", num(t))),
            esc(&witness),
            esc(&text),
            esc(&v.message)
        );
    }
    s.push_str("</table>\n");
    let figs = figures(k, input);
    let mut multiples = Vec::new();
    for f in &figs {
        if f.slug.starts_with("map-t") {
            multiples.push(f);
            continue;
        }
        if !multiples.is_empty() {
            flush_multiples(s, &mut multiples);
        }
        let _ = writeln!(
            s,
            "<figure id=\"f{k}-fig-{}\">\n{}<figcaption>{}</figcaption>\n</figure>",
            f.slug,
            f.svg,
            caption(&f.slug, &f.title, input)
        );
    }
    if !multiples.is_empty() {
        flush_multiples(s, &mut multiples);
    }
    if input.plan.is_some() && input.flight.is_some() {
        let has_pred = input.flight.is_some_and(|f| !f.predictions.is_empty());
        if !has_pred {
            s.push_str("<p>This mission has no <code>predict</code> block: no prediction heat maps or RMSE-vs-n curve.</p>\n");
        }
    }
    source_listing(s, k, input);
}

fn flush_multiples(s: &mut String, figs: &mut Vec<&Figure>) {
    s.push_str("<figure class=\"small-multiples\"><div class=\"multiples\">\n");
    for f in figs.iter() {
        s.push_str(&f.svg);
    }
    s.push_str("</div><figcaption>The threat map changes over the flight: the map, its contours and each entity's track so far at four instants (start, thirds, end), with sensor and proximity circles at that instant.</figcaption></figure>\n");
    figs.clear();
}

fn caption(slug: &str, title: &str, input: &Input) -> String {
    let text = match slug {
        "map" => {
            let c = input
                .plan
                .map(|p| {
                    circle_instants(p)
                        .iter()
                        .map(|t| format!("{} s", num(*t)))
                        .collect::<Vec<_>>()
                        .join(", ")
                })
                .unwrap_or_default();
            format!(
                "{title}. Heat map: the threat density f on a {}-cell grid (log bins relative to fr); contours by marching squares on a {}-cell grid of the engine's PTEM. Sensor and proximity circles at t = {c}. Hover an element for its values.",
                map::HEAT_CELLS,
                map::CONTOUR_CELLS
            )
        }
        s if s.starts_with("vehicle-") => format!(
            "{title}: threat density at the vehicle with the fr/fmax thresholds, cumulative exposure, commanded vs actual heading, turn rate with its limit, commanded vs actual speed with its limits, and the guidance state band."
        ),
        "separation" => format!(
            "{title}: distance between each pair of vehicles with the spec's separation limit (when a check sets one), and each tracking vehicle's distance to its target with its proximity radius."
        ),
        _ => title.to_string(),
    };
    esc(&text)
}

/// The spec source with numbered lines; the lines of verdicts that do not hold (and their
/// related lines) highlighted, with the verdict names.
fn source_listing(s: &mut String, k: usize, input: &Input) {
    let mut why: BTreeMap<u32, Vec<String>> = BTreeMap::new();
    for v in input.file.report.verdicts.iter().filter(|v| !v.holds()) {
        if let Some(l) = v.loc {
            why.entry(l.line).or_default().push(v.name.clone());
        }
        for rel in &v.related {
            if let Some(l) = rel.loc {
                why.entry(l.line)
                    .or_default()
                    .push(format!("{} (related)", v.name));
            }
        }
    }
    let _ = writeln!(
        s,
        "<h3>Spec source</h3>\n<p>Highlighted: the lines of rules and checks that do not hold ({} line(s)).</p>\n<pre class=\"src\">",
        why.len()
    );
    for (n, line) in input.source.lines().enumerate() {
        let n = n as u32 + 1;
        match why.get(&n) {
            Some(names) => {
                let _ = writeln!(
                    s,
                    "<span id=\"f{k}-L{n}\" class=\"hl\" data-line=\"{n}\"><span class=\"ln\">{n}</span>{}  <span class=\"why\">◀ {}</span></span>",
                    esc(line),
                    esc(&names.join(", "))
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "<span id=\"f{k}-L{n}\"><span class=\"ln\">{n}</span>{}</span>",
                    esc(line)
                );
            }
        }
    }
    s.push_str("</pre>\n");
}

/// The Markdown report with a Figures section linking `files` (name, SVG) written beside it:
/// `<stem>-<file index>-<figure>.svg`.
pub fn markdown(inputs: &[Input], stem: &str) -> (String, Vec<(String, String)>) {
    let files: Vec<CheckedFile> = inputs.iter().map(|i| i.file.clone()).collect();
    let mut md = sortie_checker::render_markdown(&files);
    let mut out = Vec::new();
    for (k, input) in inputs.iter().enumerate() {
        let figs = figures(k, input);
        if figs.is_empty() {
            continue;
        }
        let _ = writeln!(
            md,
            "\n### Figures — {}\n",
            input.file.report.mission.replace(['[', ']'], "")
        );
        for f in figs {
            let name = format!("{stem}-{k}-{}.svg", f.slug);
            let _ = writeln!(md, "![{}]({name})\n", f.title.replace(['[', ']'], ""));
            out.push((name, f.svg));
        }
    }
    (md, out)
}

/// The report's inputs from the checked files (`files[k]` is `checked[k]`'s rendering form).
pub fn inputs<'a>(
    checked: &'a [crate::check::Checked],
    files: &[CheckedFile<'a>],
) -> Vec<Input<'a>> {
    checked
        .iter()
        .zip(files)
        .map(|(c, f)| Input {
            file: f.clone(),
            source: &c.text,
            plan: c.plan.as_ref(),
            flight: c.flight.as_ref(),
        })
        .collect()
}

/// Write `--report PATH`: HTML when it ends in `.html`, otherwise Markdown with its figures
/// beside it. Every file is written atomically; a failure is reported and gives exit 3.
pub fn write(
    path: &std::path::Path,
    checked: &[crate::check::Checked],
    files: &[CheckedFile<'_>],
) -> sortie_compiler::Exit {
    let inputs = inputs(checked, files);
    let is_html = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("html") || e.eq_ignore_ascii_case("htm"));
    let mut writes: Vec<(std::path::PathBuf, String)> = Vec::new();
    if is_html {
        writes.push((path.to_path_buf(), html(&inputs)));
    } else {
        let stem = path
            .file_stem()
            .map_or("report".into(), |s| s.to_string_lossy().into_owned());
        let (md, figs) = markdown(&inputs, &slugify(&stem));
        let dir = path.parent().unwrap_or(std::path::Path::new(""));
        for (name, svg) in figs {
            writes.push((dir.join(name), svg));
        }
        writes.push((path.to_path_buf(), md));
    }
    let mut exit = sortie_compiler::Exit::Ok;
    for (p, text) in writes {
        if let Err(e) = crate::fmt::write_atomically(&p, text.as_bytes()) {
            eprintln!("error: cannot write {}: {e}", p.display());
            exit = exit.max(sortie_compiler::Exit::Io);
        }
    }
    exit
}
