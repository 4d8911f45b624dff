//! `docs/tables.md`: the source's parameter studies re-run with `sortie sweep` (issue 11) —
//! Tables 6.1–6.3 of [Z] §6.2.2 on `specs/ch6-case1.mission` and the K_tc study of [Z] §8.2.2
//! on `specs/ch8-coop.mission` — each beside the published values (restated in
//! `shared/reference/ALGORITHMS.md`), with the differences.
//!
//! The specs are read when the test runs and every measured number comes from the binary
//! (`sortie sweep … --format json`, `sortie run … --format json`), so a change to a scenario
//! only needs `SORTIE_BLESS=1 cargo test -p sortie-cli --test tables` to rewrite the page; without
//! it a page that no longer matches the flights fails. Oracle for the sweeps themselves: the
//! sweep point at the spec's own value equals a plain `sortie run` of the spec, bit for bit.
//!
//! Cost: 15 short Ch. 6 flights and 5 + 3 Ch. 8 flights, the sweeps in parallel.

use serde_json::Value;
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
const CH6: &str = "specs/ch6-case1.mission";
const CH8: &str = "specs/ch8-coop.mission";
const CH8_NONCOOP: &str = "specs/ch8-noncoop.mission";

fn sortie(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .unwrap();
    assert!(
        out.status.code() == Some(0),
        "sortie {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("sortie {args:?}: {e}"))
}

/// `sortie sweep FILE --set PATH=VALUES --format json`, one thread.
fn sweep(file: &str, path: &str, values: &[&str]) -> Value {
    let set = format!("{path}={}", values.join(","));
    sortie(&["sweep", file, "--set", &set, "--format", "json", "-j", "1"])
}

/// The mean of metric `name` at each point of a sweep (one seed: the run's value).
fn metric(sw: &Value, name: &str) -> Vec<f64> {
    sw["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            p["metrics"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m["name"] == name)
                .and_then(|m| m["mean"].as_f64())
                .unwrap_or_else(|| panic!("no metric `{name}`"))
        })
        .collect()
}

/// `sortie run FILE --format json`: per vehicle (name, exposure, length m, target exposure,
/// end time).
fn run(file: &str) -> Vec<(String, f64, f64, Option<f64>, f64)> {
    sortie(&["run", file, "--format", "json"])["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            (
                v["name"].as_str().unwrap().to_string(),
                v["exposure"].as_f64().unwrap(),
                v["length_m"].as_f64().unwrap(),
                v["target_exposure"].as_f64(),
                v["end_time_s"].as_f64().unwrap(),
            )
        })
        .collect()
}

fn row(label: &str, cells: impl IntoIterator<Item = String>) -> String {
    let cells: Vec<String> = cells.into_iter().collect();
    format!("| {label} | {} |\n", cells.join(" | "))
}

fn header(label: &str, cols: &[&str]) -> String {
    format!(
        "| {label} | {} |\n|---|{}\n",
        cols.join(" | "),
        "---|".repeat(cols.len())
    )
}

fn fixed(xs: &[f64], d: usize) -> Vec<String> {
    xs.iter().map(|x| format!("{x:.d$}")).collect()
}

/// "decreases", "increases", "constant" or "not monotone" (strictly, over the points in order).
fn trend(xs: &[f64]) -> &'static str {
    let w = || xs.windows(2);
    if w().all(|p| p[1] == p[0]) {
        "constant"
    } else if w().all(|p| p[1] <= p[0]) {
        "decreases"
    } else if w().all(|p| p[1] >= p[0]) {
        "increases"
    } else {
        "not monotone"
    }
}

/// One Ch. 6 table: the source's L_traj (km) and TEL per column beside the measured ones.
struct Ch6Table<'a> {
    title: &'a str,
    param: &'a str,
    cols: &'a [&'a str],
    source_l: &'a [f64],
    source_tel: &'a [f64],
    source_says: &'a str,
}

fn ch6_section(t: &Ch6Table<'_>, l_km: &[f64], tel: &[f64]) -> String {
    let mut s = format!("## {}\n\n", t.title);
    s.push_str(&header(t.param, t.cols));
    s.push_str(&row("source L_traj (km)", fixed(t.source_l, 3)));
    s.push_str(&row("measured L_traj (km)", fixed(l_km, 3)));
    let dl: Vec<f64> = l_km.iter().zip(t.source_l).map(|(m, s)| m - s).collect();
    s.push_str(&row("measured − source (km)", fixed(&dl, 3)));
    s.push_str(&row("source TEL", fixed(t.source_tel, 4)));
    s.push_str(&row("measured TEL", fixed(tel, 4)));
    let r: Vec<f64> = tel.iter().zip(t.source_tel).map(|(m, s)| m / s).collect();
    s.push_str(&row("measured / source TEL", fixed(&r, 2)));
    s.push_str(&format!(
        "\nSource: {} Measured: L_traj {} ({:.3} → {:.3} km), TEL {} ({:.4} → {:.4}).\n\n",
        t.source_says,
        trend(l_km),
        l_km[0],
        l_km[l_km.len() - 1],
        trend(tel),
        tel[0],
        tel[tel.len() - 1]
    ));
    s
}

#[test]
fn tables_of_ch6_and_ch8_are_regenerated_by_sweeps() {
    // The vehicle each spec flies (paths use the spec's own names).
    let nominal6 = run(CH6);
    let uav = nominal6[0].0.clone();
    let p_rp = format!("uav.{uav}.guidance.proximity");
    let p_hdc = format!("uav.{uav}.guidance.hdc");
    let rp = ["0.5km", "3km", "5km", "7.5km", "8km"];
    let hdc = ["45deg", "30deg", "15deg", "10deg", "5deg"];
    let fr = [
        "0.0028/km^2",
        "0.005/km^2",
        "0.0075/km^2",
        "0.01/km^2",
        "0.02/km^2",
    ];
    let ktc = ["0", "0.25", "0.5", "0.75", "1"];
    let noncoop_src = std::fs::read_to_string(format!("{ROOT}/{CH8_NONCOOP}")).unwrap();
    assert!(noncoop_src.contains("mode side-by-side"), "{CH8_NONCOOP}");
    let dir = std::env::temp_dir().join(format!("sortie-tables-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let centred = dir.join("ch8-noncoop-centred.mission");
    std::fs::write(
        &centred,
        noncoop_src.replace("mode side-by-side", "mode centred"),
    )
    .unwrap();
    let centred = centred.to_str().unwrap().to_string();
    let (s61, s62, s63, s8, coop, side, cent) = std::thread::scope(|sc| {
        let a = sc.spawn(|| sweep(CH6, &p_rp, &rp));
        let b = sc.spawn(|| sweep(CH6, &p_hdc, &hdc));
        let c = sc.spawn(|| sweep(CH6, "map.fr", &fr));
        let d = sc.spawn(|| sweep(CH8, "team.pair.ktc", &ktc));
        let e = sc.spawn(|| run(CH8));
        let f = sc.spawn(|| run(CH8_NONCOOP));
        let g = sc.spawn(|| run(&centred));
        (
            a.join().unwrap(),
            b.join().unwrap(),
            c.join().unwrap(),
            d.join().unwrap(),
            e.join().unwrap(),
            f.join().unwrap(),
            g.join().unwrap(),
        )
    });
    let _ = std::fs::remove_dir_all(&dir);

    // Oracle: a sweep point at the spec's own value (read from its Plan) is the spec flown as
    // written, bit for bit.
    let plan = sortie(&["compile", CH6, "--emit", "plan", "--format", "json"]);
    let plan = &plan["files"][0]["plan"];
    let g = &plan["vehicles"][0]["guidance"];
    let own = [
        g["proximity_m"].as_f64(),
        g["hdc_rad"].as_f64(),
        plan["map"]["fr_per_m2"].as_f64(),
    ];
    let si: [Vec<f64>; 3] = [
        vec![500.0, 3000.0, 5000.0, 7500.0, 8000.0],
        [45.0f64, 30.0, 15.0, 10.0, 5.0]
            .iter()
            .map(|d| d.to_radians())
            .collect(),
        [0.0028, 0.005, 0.0075, 0.01, 0.02]
            .iter()
            .map(|f| f * 1e-6)
            .collect(),
    ];
    let (_, e6, l6, _, _) = &nominal6[0];
    let mut oracles = 0;
    for ((sw, own), si) in [&s61, &s62, &s63].into_iter().zip(own).zip(&si) {
        let Some(col) = own.and_then(|o| si.iter().position(|x| (x - o).abs() <= 1e-9 * o.abs()))
        else {
            continue;
        };
        let (e, l) = (
            metric(sw, &format!("{uav}.exposure")),
            metric(sw, &format!("{uav}.length_m")),
        );
        assert_eq!((e[col], l[col]), (*e6, *l6), "{}", sw["sets"]);
        oracles += 1;
    }

    let mut doc = String::from(
        "# Parameter studies of the sources, re-run\n\n\
         Generated by `cli/tests/tables.rs` (`SORTIE_BLESS=1 cargo test -p sortie-cli --test \
         tables` rewrites it; CI fails when it no longer matches the flights): each study is a \
         `sortie sweep` of the shipped spec, the published values beside it (as restated in \
         `shared/reference/ALGORITHMS.md`). The specs' maps are designed (the sources do not \
         give theirs), so the absolute values are not expected to agree; the tables say how far \
         they are and whether the trends are the source's. `docs/fidelity.md` gives the causes.\n\n",
    );
    doc.push_str(&format!(
        "Ch. 6: `{CH6}`, vehicle `{uav}`; every parameter not swept as the spec writes it. \
         L_traj is the vehicle's path length; TEL is ∫ f dt along it (f in km⁻², t in s, \
         reading Z-4), as the spec header measures it.\n\n"
    ));
    let l = |sw: &Value| -> Vec<f64> {
        metric(sw, &format!("{uav}.length_m"))
            .iter()
            .map(|m| m / 1000.0)
            .collect()
    };
    let tel = |sw: &Value| metric(sw, &format!("{uav}.exposure"));
    doc.push_str(&ch6_section(
        &Ch6Table {
            title: "Table 6.1 — proximity radius r_p ([Z] §6.2.2; source: ψ*_HDC = π/4, fr = 0.0028)",
            param: "r_p (km)",
            cols: &["0.5", "3.0", "5.0", "7.5", "8.0"],
            source_l: &[91.177, 86.964, 85.702, 84.987, 84.721],
            source_tel: &[0.0755, 0.0459, 0.0340, 0.0307, 0.0291],
            source_says: "L_traj and TEL both decrease as r_p grows.",
        },
        &l(&s61),
        &tel(&s61),
    ));
    doc.push_str(&ch6_section(
        &Ch6Table {
            title: "Table 6.2 — ψ*_HDC ([Z] §6.2.2; source: r_p = 7.5 km, fr = 0.0028)",
            param: "ψ*_HDC",
            cols: &["π/4", "π/6", "π/12", "π/18", "π/36"],
            source_l: &[84.987, 81.906, 81.906, 81.906, 81.906],
            source_tel: &[0.0307, 0.0326, 0.0688, 0.0689, 0.0694],
            source_says: "TEL increases as ψ*_HDC shrinks (0.0307 → 0.0694); L_traj 84.987 km at π/4, 81.906 km below.",
        },
        &l(&s62),
        &tel(&s62),
    ));
    doc.push_str(&ch6_section(
        &Ch6Table {
            title: "Table 6.3 — restricted level fr ([Z] §6.2.2; source: r_p = 7.5 km, ψ*_HDC = π/4; its columns 0.1, 0.5 and 1.0 repeat 0.02's values and are not flown)",
            param: "fr (km⁻²)",
            cols: &["0.0028", "0.0050", "0.0075", "0.0100", "0.0200"],
            source_l: &[84.987, 83.834, 83.538, 83.217, 83.217],
            source_tel: &[0.0303, 0.0454, 0.0529, 0.0535, 0.0535],
            source_says: "TEL increases and L_traj decreases with fr, both saturating for fr ≥ 0.01.",
        },
        &l(&s63),
        &tel(&s63),
    ));

    // Ch. 8: TELR per UAV = its exposure / the target path's exposure over its flight (the
    // target flies its own law, so that denominator is the same at every K_tc when every flight
    // lasts as long as the spec's own).
    let names: Vec<String> = coop.iter().map(|v| v.0.clone()).collect();
    let telr_of = |vs: &[(String, f64, f64, Option<f64>, f64)]| -> Vec<f64> {
        vs.iter()
            .map(|v| v.1 / v.3.expect("a tracking vehicle has a target exposure"))
            .collect()
    };
    let mut per_uav: Vec<Vec<f64>> = Vec::new();
    for (name, _, _, target, end) in &coop {
        let ends = metric(&s8, &format!("{name}.end_time_s"));
        assert!(
            ends.iter().all(|e| e == end),
            "{name} ends at {ends:?}, the spec's flight at {end}: TELR's denominator would differ"
        );
        per_uav.push(
            metric(&s8, &format!("{name}.exposure"))
                .iter()
                .map(|e| e / target.unwrap())
                .collect(),
        );
    }
    // Oracle: the point at the spec's own K_tc is the spec flown as written.
    let plan8 = sortie(&["compile", CH8, "--emit", "plan", "--format", "json"]);
    let own_ktc = plan8["files"][0]["plan"]["teams"][0]["kind"]["k_tc"].as_f64();
    if let Some(col) = own_ktc.and_then(|k| ktc.iter().position(|x| x.parse::<f64>() == Ok(k))) {
        for (name, e, ..) in &coop {
            assert_eq!(metric(&s8, &format!("{name}.exposure"))[col], *e, "{name}");
        }
        oracles += 1;
    }
    let total: Vec<f64> = (0..ktc.len())
        .map(|i| per_uav.iter().map(|u| u[i]).sum())
        .collect();
    let sum = |v: &[f64]| v.iter().sum::<f64>();
    let (t_side, t_cent, t_coop) = (
        sum(&telr_of(&side)),
        sum(&telr_of(&cent)),
        sum(&telr_of(&coop)),
    );
    doc.push_str(&format!(
        "## K_tc study — cooperative tracking ([Z] §8.2.2)\n\n\
         `{CH8}` swept over `team.pair.ktc` (K_dc = 1 − K_tc; the source flies 0, 0.1, …, 1; here \
         0, 0.25, 0.5 (the spec's own), 0.75 and 1), vehicles {}. TELR = the UAV's exposure / the target path's exposure \
         over the same flight (`sortie run --format json`). Non-cooperative references: \
         `{CH8_NONCOOP}` as written (side by side) and with `mode centred`. The source's \
         figures are not in the extraction, only its statements: total TELR < 1 in all cases; \
         it decreases steadily as K_tc increases; cooperation with K_tc > 0.3 is below both \
         non-cooperative cases; centred is above side by side.\n\n",
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    doc.push_str(&header("K_tc", &ktc));
    for (n, u) in names.iter().zip(&per_uav) {
        doc.push_str(&row(&format!("{n} TELR"), fixed(u, 3)));
    }
    doc.push_str(&row("total TELR", fixed(&total, 3)));
    doc.push_str(&row(
        "below both non-cooperative",
        total
            .iter()
            .map(|t| if *t < t_side.min(t_cent) { "yes" } else { "no" }.to_string()),
    ));
    let above_03: Vec<bool> = ktc
        .iter()
        .zip(&total)
        .filter(|(k, _)| k.parse::<f64>().unwrap() > 0.3)
        .map(|(_, t)| *t < t_side.min(t_cent))
        .collect();
    doc.push_str(&format!(
        "\nNon-cooperative total TELR: side by side {t_side:.3}, centred {t_cent:.3}; the spec's \
         own K_tc: {t_coop:.3}.\n\n\
         | the source says | measured |\n|---|---|\n\
         | total TELR < 1 in all cases | {} (largest {:.3}) |\n\
         | total TELR decreases steadily as K_tc increases | {} |\n\
         | K_tc > 0.3 below both non-cooperative cases | {} of {} points |\n\
         | centred has a higher TELR than side by side | {} ({t_cent:.3} vs {t_side:.3}) |\n",
        if total.iter().all(|t| *t < 1.0) {
            "yes"
        } else {
            "no"
        },
        total.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        trend(&total),
        above_03.iter().filter(|b| **b).count(),
        above_03.len(),
        if t_cent > t_side { "yes" } else { "no" },
    ));

    assert!(
        oracles > 0,
        "no swept value is the spec's own: nothing checks the sweeps"
    );

    let path = format!("{ROOT}/docs/tables.md");
    if std::env::var_os("SORTIE_BLESS").is_some() {
        std::fs::write(&path, &doc).unwrap();
        return;
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == doc,
        "docs/tables.md does not match the sweeps (SORTIE_BLESS=1 cargo test -p sortie-cli \
         --test tables rewrites it); generated:\n{doc}"
    );
}
