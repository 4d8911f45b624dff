//! Renderers of reports: a terminal table, JSON (stable schema), JUnit XML, SARIF 2.1.0 and a
//! Markdown safety report. Every renderer takes the same slice of [`CheckedFile`]s, writes the
//! run [`Manifest`], and formats numbers with [`fmt_num`] (fixed rules, no locale), so outputs
//! are byte-stable for snapshots. JSON numbers are written shortest-round-trip instead.

use crate::verdict::{CheckedFile, Manifest, Outcome, Verdict, Witness};
use serde::Serialize;
use std::fmt::Write;

/// Human formatting of a number: 4 significant digits in fixed notation for magnitudes in
/// [1e-4, 1e9), trailing zeros trimmed; scientific (`1.234e-7`) outside; `inf`, `-inf`, `nan`.
pub fn fmt_num(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let e = x.abs().log10().floor() as i32;
    if (-4..9).contains(&e) {
        let decimals = (3 - e).clamp(0, 12) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" { "0".into() } else { s }
    } else {
        format!("{x:.3e}")
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), fmt_num)
}

fn witness_text(w: &Option<Witness>) -> String {
    let Some(w) = w else { return "-".into() };
    let mut s = w.vehicles.join("/");
    if let Some(p) = w.position_m {
        let _ = write!(s, " at ({}, {}) m", fmt_num(p[0]), fmt_num(p[1]));
    }
    // The witness instant is not always the worst one (a failing verdict's witness is its first
    // violation), so it carries its own time.
    if let Some(t) = w.t_s {
        let _ = write!(s, " @ {} s", fmt_num(t));
    }
    if let Some(th) = &w.threat {
        let _ = write!(s, " [{th}]");
    }
    if s.is_empty() { "-".into() } else { s }
}

fn line_col(v: &Verdict) -> String {
    v.loc
        .map_or_else(|| "-".into(), |l| format!("{}:{}", l.line, l.column))
}

fn verdict_word(v: &Verdict) -> &'static str {
    match v.outcome {
        Outcome::Pass => "PASS",
        Outcome::Fail => "FAIL",
        Outcome::Error => "ERROR",
        Outcome::Inconclusive => "INCONCLUSIVE",
        Outcome::NotEvaluable => "NOT EVALUABLE",
        Outcome::NotFinite => "NOT FINITE",
    }
}

/// JUnit knows failures and errors: a non-finite signal is a failure; an inconclusive or
/// not-evaluable rule an error.
fn junit_class(o: Outcome) -> Outcome {
    match o {
        Outcome::Pass => Outcome::Pass,
        Outcome::Fail | Outcome::NotFinite => Outcome::Fail,
        _ => Outcome::Error,
    }
}

fn margin_text(v: &Verdict) -> String {
    match (v.margin, &v.margin_unbounded) {
        (Some(m), _) if m.is_finite() => format!("{} {}", fmt_num(m), v.unit),
        (_, Some(w)) => format!("unbounded ({w})"),
        _ => "-".into(),
    }
}

/// A table for a terminal: one row per verdict, then the failure messages.
pub fn render_text(files: &[CheckedFile<'_>]) -> String {
    let mut out = String::new();
    for f in files {
        let r = f.report;
        let fails = r.failures().count();
        let _ = writeln!(
            out,
            "{} — mission `{}` (seed {}, {}, sortie {})",
            f.path,
            r.mission,
            r.seed,
            f.spec_hash,
            crate::SORTIE_VERSION
        );
        let header = [
            "verdict",
            "code",
            "name",
            "margin",
            "first violation",
            "worst",
            "witness",
            "at",
        ];
        let rows: Vec<[String; 8]> = r
            .verdicts
            .iter()
            .map(|v| {
                [
                    verdict_word(v).into(),
                    v.code.clone(),
                    v.name.clone(),
                    margin_text(v),
                    v.first_violation_s
                        .map_or("-".into(), |t| format!("{} s", fmt_num(t))),
                    v.worst_s
                        .map_or("-".into(), |t| format!("{} s", fmt_num(t))),
                    witness_text(&v.witness),
                    format!("{}:{}", f.path, line_col(v)),
                ]
            })
            .collect();
        let mut width = header.map(|h| h.chars().count());
        for row in &rows {
            for (k, c) in row.iter().enumerate() {
                width[k] = width[k].max(c.chars().count());
            }
        }
        let line = |cells: &[String]| {
            let mut s = String::from(" ");
            for (k, c) in cells.iter().enumerate() {
                let pad = width[k] - c.chars().count();
                s.push_str(c);
                if k + 1 < cells.len() {
                    s.push_str(&" ".repeat(pad + 2));
                }
            }
            s.trim_end().to_string()
        };
        let _ = writeln!(out, "{}", line(&header.map(String::from)));
        for row in &rows {
            let _ = writeln!(out, "{}", line(row));
        }
        for v in r.failures() {
            let _ = writeln!(
                out,
                "  {}[{}] {}: {}",
                verdict_word(v).to_lowercase(),
                v.code,
                line_col(v),
                v.message
            );
            for rel in &v.related {
                let at = rel.loc.map_or(String::new(), |l| {
                    format!(" ({}:{}:{})", f.path, l.line, l.column)
                });
                let _ = writeln!(out, "    = {}{at}", rel.message);
            }
        }
        let _ = writeln!(
            out,
            "{}: {} of {} hold",
            if fails == 0 { "ok" } else { "FAILED" },
            r.verdicts.len() - fails,
            r.verdicts.len()
        );
    }
    out
}

#[derive(Serialize)]
struct JsonOut<'a> {
    manifest: Manifest,
    missions: Vec<JsonMission<'a>>,
}

#[derive(Serialize)]
struct JsonMission<'a> {
    file: &'a str,
    mission: &'a str,
    spec_hash: &'a str,
    seed: u64,
    all_hold: bool,
    rules: Vec<JsonRule<'a>>,
}

#[derive(Serialize)]
struct JsonRule<'a> {
    name: &'a str,
    kind: &'a str,
    code: &'a str,
    verdict: &'static str,
    /// Absent (never `null`, never non-finite) when there is no finite margin.
    #[serde(skip_serializing_if = "Option::is_none")]
    margin: Option<f64>,
    /// Why the margin is absent when it is unbounded, in words.
    #[serde(skip_serializing_if = "Option::is_none")]
    margin_unbounded: Option<&'a str>,
    /// Certified interval of the robustness, its tolerance and the refinement budget (rules
    /// that are not exact).
    #[serde(skip_serializing_if = "Option::is_none")]
    margin_bounds: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tolerance: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    budget: Option<&'a str>,
    unit: &'a str,
    first_violation_s: Option<f64>,
    worst_s: Option<f64>,
    witness: &'a Option<Witness>,
    line: Option<u32>,
    column: Option<u32>,
    message: &'a str,
    related: Vec<JsonRelated<'a>>,
}

#[derive(Serialize)]
struct JsonRelated<'a> {
    message: &'a str,
    line: Option<u32>,
    column: Option<u32>,
}

/// JSON with the stable schema
/// `{"manifest": {...}, "missions": [{"file", "rules": [{"name", "kind", "verdict", "margin",
/// "unit", "first_violation_s", "worst_s", "witness", "line", "column", …}]}]}`.
pub fn render_json(files: &[CheckedFile<'_>]) -> String {
    let out = JsonOut {
        manifest: Manifest::of(files),
        missions: files
            .iter()
            .map(|f| JsonMission {
                file: f.path,
                mission: &f.report.mission,
                spec_hash: &f.spec_hash,
                seed: f.report.seed,
                all_hold: f.report.all_hold(),
                rules: f
                    .report
                    .verdicts
                    .iter()
                    .map(|v| JsonRule {
                        name: &v.name,
                        kind: &v.kind,
                        code: &v.code,
                        verdict: v.outcome.as_str(),
                        margin: v.margin.filter(|m| m.is_finite()),
                        margin_unbounded: v.margin_unbounded.as_deref(),
                        margin_bounds: v.margin_bounds,
                        tolerance: v.tolerance,
                        budget: v.budget.as_deref(),
                        unit: &v.unit,
                        first_violation_s: v.first_violation_s,
                        worst_s: v.worst_s,
                        witness: &v.witness,
                        line: v.loc.map(|l| l.line),
                        column: v.loc.map(|l| l.column),
                        message: &v.message,
                        related: v
                            .related
                            .iter()
                            .map(|r| JsonRelated {
                                message: &r.message,
                                line: r.loc.map(|l| l.line),
                                column: r.loc.map(|l| l.column),
                            })
                            .collect(),
                    })
                    .collect(),
            })
            .collect(),
    };
    let mut s =
        serde_json::to_string_pretty(&out).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    s.push('\n');
    s
}

fn xml(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => {}
            c => o.push(c),
        }
    }
    o
}

/// JUnit XML: one `<testsuite>` per file, one `<testcase>` per rule or property.
pub fn render_junit(files: &[CheckedFile<'_>]) -> String {
    let m = Manifest::of(files);
    let count = |o: Outcome| {
        files
            .iter()
            .flat_map(|f| &f.report.verdicts)
            .filter(|v| junit_class(v.outcome) == o)
            .count()
    };
    let total: usize = files.iter().map(|f| f.report.verdicts.len()).sum();
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<testsuites name=\"sortie check\" tests=\"{total}\" failures=\"{}\" errors=\"{}\">",
        count(Outcome::Fail),
        count(Outcome::Error)
    );
    for f in files {
        let r = f.report;
        let fails = r
            .verdicts
            .iter()
            .filter(|v| junit_class(v.outcome) == Outcome::Fail)
            .count();
        let errs = r
            .verdicts
            .iter()
            .filter(|v| junit_class(v.outcome) == Outcome::Error)
            .count();
        let _ = writeln!(
            s,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{fails}\" errors=\"{errs}\">",
            xml(f.path),
            r.verdicts.len()
        );
        s.push_str("    <properties>\n");
        let _ = writeln!(
            s,
            "      <property name=\"sortie_version\" value=\"{}\"/>",
            xml(&m.sortie_version)
        );
        let _ = writeln!(
            s,
            "      <property name=\"spec_hash\" value=\"{}\"/>",
            xml(&f.spec_hash)
        );
        let _ = writeln!(s, "      <property name=\"seed\" value=\"{}\"/>", r.seed);
        s.push_str("    </properties>\n");
        for v in &r.verdicts {
            let _ = write!(
                s,
                "    <testcase name=\"{}\" classname=\"{}.{}\" file=\"{}\"",
                xml(&v.name),
                xml(&r.mission),
                xml(&v.kind),
                xml(f.path)
            );
            if let Some(l) = v.loc {
                let _ = write!(s, " line=\"{}\"", l.line);
            }
            let body = format!(
                "{}\nmargin: {}\nfirst violation: {}\nworst: {}\nwitness: {}\nat: {}:{}",
                v.message,
                margin_text(v),
                opt(v.first_violation_s),
                opt(v.worst_s),
                witness_text(&v.witness),
                f.path,
                line_col(v)
            );
            match v.outcome {
                Outcome::Pass => s.push_str("/>\n"),
                _ => {
                    let tag = if matches!(v.outcome, Outcome::Fail | Outcome::NotFinite) {
                        "failure"
                    } else {
                        "error"
                    };
                    let _ = writeln!(
                        s,
                        ">\n      <{tag} message=\"{}\" type=\"{}\">{}</{tag}>\n    </testcase>",
                        xml(&v.message),
                        xml(&v.code),
                        xml(&body)
                    );
                }
            }
        }
        s.push_str("  </testsuite>\n");
    }
    s.push_str("</testsuites>\n");
    s
}

/// SARIF 2.1.0: one result per verdict that does not hold, located at the rule's line and
/// column in the `.mission` file; binding windows and missed goals as related locations.
/// (`SourceLoc`'s byte range is not written: SARIF's `charOffset` counts characters.)
pub fn render_sarif(files: &[CheckedFile<'_>]) -> String {
    render_sarif_with(files, crate::codes::DEFAULT_DOCS_URL)
}

/// [`render_sarif`] with the rules' `helpUri`s under `docs_url` (the docs directory, ending in
/// `/`): `{docs_url}diagnostics.md#e0601`, `{docs_url}properties.md#p0004`. Compile
/// diagnostics of a spec that did not compile are results too (kind `compile`): errors at level
/// `error`, warnings at level `warning`.
pub fn render_sarif_with(files: &[CheckedFile<'_>], docs_url: &str) -> String {
    use serde_json::json;
    let mut codes: Vec<(&str, &str)> = files
        .iter()
        .flat_map(|f| &f.report.verdicts)
        .map(|v| (v.code.as_str(), v.kind.as_str()))
        .collect();
    codes.sort_unstable();
    codes.dedup_by(|a, b| a.0 == b.0);
    let rules: Vec<_> = codes
        .iter()
        .map(|(code, kind)| json!({"id": code, "name": kind, "helpUri": format!("{docs_url}{}", crate::codes::doc_page(code))}))
        .collect();
    let mut results = Vec::new();
    for f in files {
        let warnings = f
            .report
            .verdicts
            .iter()
            .filter(|v| v.kind == "compile" && v.holds());
        for v in f.report.failures().chain(warnings) {
            let region = |l: Option<sortie_engine::plan::SourceLoc>| {
                l.map_or_else(
                    || json!({"startLine": 1}),
                    |l| json!({"startLine": l.line, "startColumn": l.column}),
                )
            };
            let related: Vec<_> = v
                .related
                .iter()
                .enumerate()
                .map(|(k, r)| json!({"id": k, "message": {"text": r.message}, "physicalLocation": {"artifactLocation": {"uri": f.path}, "region": region(r.loc)}}))
                .collect();
            results.push(json!({
                "ruleId": v.code,
                "level": if v.holds() { "warning" } else { "error" },
                "message": {"text": format!("{}: {}", v.name, v.message)},
                "locations": [{"physicalLocation": {"artifactLocation": {"uri": f.path}, "region": region(v.loc)}}],
                "relatedLocations": related,
                "properties": sarif_properties(v),
            }));
        }
    }
    let doc = json!({
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": {"name": "sortie", "version": crate::SORTIE_VERSION, "rules": rules}},
            "results": results,
            "properties": {"manifest": Manifest::of(files)},
        }],
    });
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}

/// A SARIF result's properties: no `null`s, no non-finite numbers.
fn sarif_properties(v: &Verdict) -> serde_json::Value {
    let mut p = serde_json::Map::new();
    let mut put = |k: &str, x: Option<serde_json::Value>| {
        if let Some(x) = x {
            p.insert(k.into(), x);
        }
    };
    put(
        "margin",
        v.margin.filter(|m| m.is_finite()).map(|m| m.into()),
    );
    put(
        "margin_unbounded",
        v.margin_unbounded.clone().map(|m| m.into()),
    );
    put(
        "margin_bounds",
        v.margin_bounds.map(|b| serde_json::json!(b)),
    );
    put("tolerance", v.tolerance.map(|m| m.into()));
    put("budget", v.budget.clone().map(|m| m.into()));
    put("unit", Some(v.unit.clone().into()));
    put("first_violation_s", v.first_violation_s.map(|m| m.into()));
    put("worst_s", v.worst_s.map(|m| m.into()));
    put(
        "witness",
        v.witness
            .as_ref()
            .and_then(|w| serde_json::to_value(w).ok()),
    );
    serde_json::Value::Object(p)
}

/// Text for a Markdown table cell or line: `<`, `>` and `&` as entities (no raw HTML survives),
/// backslash, backtick and `|` backslash-escaped (no code span or cell break can start), line
/// breaks as spaces.
fn md(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '\n' | '\r' => out.push(' '),
            '\\' | '`' | '|' => {
                out.push('\\');
                out.push(c);
            }
            c => out.push(c),
        }
    }
    out
}

/// `s` as a Markdown code span: fenced with one backtick more than its longest run of backticks
/// (CommonMark §6.1, so a backtick in a mission name cannot close the span early and let the rest
/// be read as HTML), padded with spaces, `|` escaped for tables, line breaks as spaces.
fn md_code(s: &str) -> String {
    let longest = s.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat(longest + 1);
    let body: String = s
        .chars()
        .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
        .collect::<String>()
        .replace('|', "\\|");
    if longest == 0 && !body.starts_with(' ') && !body.ends_with(' ') && !body.is_empty() {
        format!("{fence}{body}{fence}")
    } else {
        format!("{fence} {body} {fence}")
    }
}

/// A Markdown safety report: manifest, a summary per mission, the verdict table and the
/// explanation of every verdict that does not hold.
pub fn render_markdown(files: &[CheckedFile<'_>]) -> String {
    let m = Manifest::of(files);
    let mut s = String::from("# Sortie safety report\n\n");
    let _ = writeln!(
        s,
        "sortie {} — {} mission(s)\n",
        m.sortie_version,
        files.len()
    );
    s.push_str("| file | spec hash | seed |\n|---|---|---|\n");
    for e in &m.specs {
        let _ = writeln!(
            s,
            "| {} | `{}` | {} |",
            md_code(&e.file),
            e.spec_hash,
            e.seed
        );
    }
    for f in files {
        let r = f.report;
        let fails = r.failures().count();
        let _ = writeln!(s, "\n## {} — {}\n", md_code(&r.mission), md(f.path));
        let _ = writeln!(
            s,
            "{}: {} of {} rules and properties hold.\n",
            if fails == 0 { "**PASS**" } else { "**FAIL**" },
            r.verdicts.len() - fails,
            r.verdicts.len()
        );
        s.push_str("| verdict | name | code | margin | first violation | worst | witness | line |\n|---|---|---|---|---|---|---|---|\n");
        for v in &r.verdicts {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                verdict_word(v),
                md_code(&v.name),
                v.code,
                md(&margin_text(v)),
                v.first_violation_s
                    .map_or("-".into(), |t| format!("{} s", fmt_num(t))),
                v.worst_s
                    .map_or("-".into(), |t| format!("{} s", fmt_num(t))),
                md(&witness_text(&v.witness)),
                line_col(v)
            );
        }
        if fails > 0 {
            s.push_str("\n### What went wrong\n\n");
            for v in r.failures() {
                let _ = writeln!(
                    s,
                    "- **{}** (`{}`, {}:{}): {}",
                    md(&v.name),
                    v.code,
                    md(f.path),
                    line_col(v),
                    md(&v.message)
                );
                for rel in &v.related {
                    let at = rel
                        .loc
                        .map_or(String::new(), |l| format!(" (line {})", l.line));
                    let _ = writeln!(s, "  - {}{at}", md(&rel.message));
                }
            }
        }
    }
    s
}

/// A self-contained HTML safety report: the Markdown report's content as HTML tables, plus a
/// small inline SVG of each mission's paths with the failing witnesses marked. `flights[k]` is
/// the flight of `files[k]` (pass `None` for no picture). Coordinates are printed with one
/// decimal (fixed), paths decimated to at most 400 points, so the bytes are stable.
pub fn render_html(
    files: &[CheckedFile<'_>],
    flights: &[Option<&sortie_engine::trajectory::Flight>],
) -> String {
    let m = Manifest::of(files);
    let mut s = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Sortie safety report</title>\n",
    );
    s.push_str("<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}.fail{color:#b00020;font-weight:bold}.pass{color:#006400}</style>\n</head>\n<body>\n");
    let _ = writeln!(
        s,
        "<h1>Sortie safety report</h1>\n<p>sortie {} — {} mission(s)</p>",
        xml(&m.sortie_version),
        files.len()
    );
    s.push_str("<table><tr><th>file</th><th>spec hash</th><th>seed</th></tr>\n");
    for e in &m.specs {
        let _ = writeln!(
            s,
            "<tr><td><code>{}</code></td><td><code>{}</code></td><td>{}</td></tr>",
            xml(&e.file),
            xml(&e.spec_hash),
            e.seed
        );
    }
    s.push_str("</table>\n");
    for (k, f) in files.iter().enumerate() {
        let r = f.report;
        let fails = r.failures().count();
        let _ = writeln!(
            s,
            "<h2><code>{}</code> — {}</h2>",
            xml(&r.mission),
            xml(f.path)
        );
        let _ = writeln!(
            s,
            "<p class=\"{}\">{}: {} of {} hold</p>",
            if fails == 0 { "pass" } else { "fail" },
            if fails == 0 { "PASS" } else { "FAIL" },
            r.verdicts.len() - fails,
            r.verdicts.len()
        );
        s.push_str("<table><tr><th>verdict</th><th>name</th><th>code</th><th>margin</th><th>first violation</th><th>worst</th><th>witness</th><th>line</th><th>message</th></tr>\n");
        for v in &r.verdicts {
            let _ = writeln!(
                s,
                "<tr><td class=\"{}\">{}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                if v.holds() { "pass" } else { "fail" },
                verdict_word(v),
                xml(&v.name),
                xml(&v.code),
                xml(&margin_text(v)),
                v.first_violation_s
                    .map_or("-".into(), |t| format!("{} s", fmt_num(t))),
                v.worst_s
                    .map_or("-".into(), |t| format!("{} s", fmt_num(t))),
                xml(&witness_text(&v.witness)),
                line_col(v),
                xml(&v.message)
            );
        }
        s.push_str("</table>\n");
        if let Some(Some(flight)) = flights.get(k) {
            s.push_str(&svg_paths(flight, r));
        }
    }
    s.push_str("</body>\n</html>\n");
    s
}

fn svg_paths(flight: &sortie_engine::trajectory::Flight, r: &crate::verdict::Report) -> String {
    let pts = flight
        .trajectories
        .iter()
        .flat_map(|t| t.samples.iter().map(|p| [p.x_m, p.y_m]));
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    if !x0.is_finite() {
        return String::new();
    }
    let span = (x1 - x0).max(y1 - y0).max(1.0);
    let pad = 0.05 * span;
    let (w, h) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    let scale = 480.0 / w.max(h);
    // SVG y grows downwards: flip.
    let map = |p: [f64; 2]| ((p[0] - x0 + pad) * scale, (y1 + pad - p[1]) * scale);
    let colours = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    ];
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.1}\" height=\"{:.1}\" viewBox=\"0 0 {:.1} {:.1}\">\n",
        w * scale,
        h * scale,
        w * scale,
        h * scale
    );
    for (k, tr) in flight.trajectories.iter().enumerate() {
        let n = tr.samples.len();
        let stride = n.div_ceil(400).max(1);
        let mut d = String::new();
        for (i, p) in tr
            .samples
            .iter()
            .enumerate()
            .filter(|(i, _)| i % stride == 0 || *i + 1 == n)
        {
            let (x, y) = map([p.x_m, p.y_m]);
            let _ = write!(d, "{}{x:.1},{y:.1}", if i == 0 { "" } else { " " });
        }
        let dash = if tr.kind == sortie_engine::trajectory::EntityKind::Target {
            " stroke-dasharray=\"4 3\""
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"{dash} points=\"{d}\"><title>{}</title></polyline>",
            colours[k % colours.len()],
            xml(&tr.entity)
        );
    }
    for v in r.failures() {
        if let Some(p) = v.witness.as_ref().and_then(|w| w.position_m) {
            let (x, y) = map(p);
            let _ = writeln!(
                s,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"5\" fill=\"none\" stroke=\"#b00020\" stroke-width=\"2\"><title>{}</title></circle>",
                xml(&v.name)
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    /// The oracle: CommonMark's code-span rule written out (a run of n backticks opens a span that
    /// the next run of exactly n closes), returning the text outside code spans. Backslash-escaped
    /// characters are dropped with their backslash.
    fn outside_code_spans(s: &str) -> String {
        let b = s.as_bytes();
        let (mut i, mut out) = (0, String::new());
        while i < b.len() {
            if b[i] == b'\\' && i + 1 < b.len() {
                i += 2;
                continue;
            }
            if b[i] == b'`' {
                let n = b[i..].iter().take_while(|&&c| c == b'`').count();
                let mut j = i + n;
                let mut closed = None;
                while j < b.len() {
                    if b[j] == b'`' {
                        let m = b[j..].iter().take_while(|&&c| c == b'`').count();
                        if m == n {
                            closed = Some(j + m);
                            break;
                        }
                        j += m;
                    } else {
                        j += 1;
                    }
                }
                match closed {
                    Some(end) => i = end,
                    None => i += n,
                }
                continue;
            }
            out.push(b[i] as char);
            i += 1;
        }
        out
    }

    #[test]
    fn a_backtick_in_a_name_cannot_open_raw_html() {
        for name in [
            "x` <img src=x onerror=alert(1)> `y",
            "``<script>alert(1)</script>``",
            "a|b\n<b>",
            "`",
        ] {
            for cell in [super::md_code(name), super::md(name)] {
                let outside = outside_code_spans(&cell);
                assert!(
                    !outside.contains('<'),
                    "{name:?} -> {cell:?} leaves {outside:?}"
                );
                assert!(
                    !outside.contains('|'),
                    "{name:?} -> {cell:?} breaks the table"
                );
            }
        }
    }

    use super::fmt_num;
    #[test]
    fn numbers_format_with_four_significant_digits() {
        assert_eq!(fmt_num(412.5), "412.5");
        assert_eq!(fmt_num(-0.0042), "-0.0042");
        assert_eq!(fmt_num(1234.5678), "1235");
        assert_eq!(fmt_num(2.0), "2");
        assert_eq!(fmt_num(1e-7), "1.000e-7");
        assert_eq!(fmt_num(-1e-20), "-1.000e-20");
    }
}
