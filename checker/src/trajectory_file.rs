//! Sortie's trajectory files (the format is documented on [`sortie_engine::trajectory`]): the full CSV, its JSON form, and
//! plain `t_s,x_m,y_m[,z_m]` (or `t,x,y[,z]`) logs, so recorded flights can be checked against a
//! spec's rules with `sortie check FILE --trajectories PATH...`.
//!
//! Writing prints every number with Rust's `{}` for `f64` (shortest round-trip), so reading a
//! file back gives the same bits. Reading never panics: a bad cell, unsorted or non-finite
//! samples, or a missing vehicle is a [`TrajectoryFileError`] naming the file and the row.

use sortie_engine::plan::Plan;
use sortie_engine::trajectory::{
    Decisions, EntityKind, Flight, Region, Sample, SampleRef, Trajectory,
};
use std::fmt;
use std::path::{Path, PathBuf};

/// The columns of the full trajectory CSV, in order. Later columns may be added after these.
pub const CSV_COLUMNS: [&str; 13] = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "heading_rad",
    "speed_mps",
    "heading_cmd_rad",
    "speed_cmd_mps",
    "ptem_per_km2",
    "region",
    "state",
    "target_est_x_m",
    "target_est_y_m",
];

/// A trajectory file that cannot be used, with where.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFileError {
    pub path: PathBuf,
    /// 1-based line in the file (the header is line 1), when the problem is in one row.
    pub line: Option<u64>,
    pub message: String,
    /// The file could not be read at all (missing, unreadable): an I/O failure (exit 3), not a
    /// content error (exit 2).
    pub io: bool,
}

/// Most bytes read from one trajectory file (256 MiB): reading stops past it.
pub const MAX_TRAJECTORY_BYTES: u64 = 256 << 20;
/// Most samples in one trajectory file (2·10⁶, ≈ 300 MB in memory).
pub const MAX_TRAJECTORY_ROWS: usize = 2_000_000;

impl fmt::Display for TrajectoryFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{l}: {}", self.path.display(), self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

impl std::error::Error for TrajectoryFileError {}

fn err(path: &Path, line: Option<u64>, message: impl Into<String>) -> TrajectoryFileError {
    TrajectoryFileError {
        path: path.to_path_buf(),
        line,
        message: message.into(),
        io: false,
    }
}

fn too_many_rows(path: &Path, line: u64) -> TrajectoryFileError {
    err(
        path,
        Some(line),
        format!(
            "more than {MAX_TRAJECTORY_ROWS} samples; decimate the log (the checker interpolates between samples)"
        ),
    )
}

fn no_rows(path: &Path) -> TrajectoryFileError {
    err(
        path,
        Some(1),
        "the file has a header but no samples; a trajectory needs at least one row",
    )
}

fn num(x: f64) -> String {
    format!("{x}")
}
fn opt_num(x: Option<f64>) -> String {
    x.map_or_else(String::new, num)
}

/// The full CSV text of a trajectory.
pub fn csv_string(tr: &Trajectory) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let _ = w.write_record(CSV_COLUMNS);
    for s in &tr.samples {
        let _ = w.write_record([
            num(s.t_s),
            num(s.x_m),
            num(s.y_m),
            opt_num(s.z_m),
            num(s.heading_rad),
            num(s.speed_mps),
            opt_num(s.heading_cmd_rad),
            opt_num(s.speed_cmd_mps),
            num(s.ptem_per_km2),
            s.region.as_str().to_string(),
            s.state.unwrap_or_default().to_string(),
            opt_num(s.target_est_x_m),
            opt_num(s.target_est_y_m),
        ]);
    }
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

/// Write the full CSV to `path`.
pub fn write_csv(path: &Path, tr: &Trajectory) -> std::io::Result<()> {
    std::fs::write(path, csv_string(tr))
}

/// Write the JSON form (the same fields per sample, plus the decisions) to `path`.
pub fn write_json(path: &Path, tr: &Trajectory) -> std::io::Result<()> {
    let mut s = serde_json::to_string_pretty(tr).map_err(std::io::Error::other)?;
    s.push('\n');
    std::fs::write(path, s)
}

fn check_samples<'a>(
    path: &Path,
    samples: impl IntoIterator<Item = SampleRef<'a>>,
    lines: &[u64],
) -> Result<(), TrajectoryFileError> {
    let mut prev: Option<f64> = None;
    for (k, s) in samples.into_iter().enumerate() {
        let line = lines.get(k).copied();
        for (name, v) in [("t_s", s.t_s), ("x_m", s.x_m), ("y_m", s.y_m)] {
            if !v.is_finite() {
                return Err(err(path, line, format!("`{name}` is not finite ({v})")));
            }
        }
        if let Some(z) = s.z_m
            && !z.is_finite()
        {
            return Err(err(path, line, format!("`z_m` is not finite ({z})")));
        }
        if let Some(p) = prev
            && s.t_s <= p
        {
            return Err(err(
                path,
                line,
                format!("times must increase strictly: {} s follows {p} s", s.t_s),
            ));
        }
        prev = Some(s.t_s);
    }
    Ok(())
}

fn parse_f(path: &Path, line: u64, col: &str, cell: &str) -> Result<f64, TrajectoryFileError> {
    cell.trim().parse::<f64>().map_err(|_| {
        err(
            path,
            Some(line),
            format!("column `{col}`: `{cell}` is not a number"),
        )
    })
}
fn parse_opt(
    path: &Path,
    line: u64,
    col: &str,
    cell: &str,
) -> Result<Option<f64>, TrajectoryFileError> {
    if cell.trim().is_empty() {
        Ok(None)
    } else {
        parse_f(path, line, col, cell).map(Some)
    }
}

fn entity_of(path: &Path) -> String {
    path.file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("")
        .to_string()
}

/// Parse full-CSV text (`path` only names the source in errors; the entity is its file stem).
pub fn parse_csv(
    path: &Path,
    text: &str,
    kind: EntityKind,
) -> Result<Trajectory, TrajectoryFileError> {
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(false)
        .from_reader(text.as_bytes());
    let headers = rd
        .headers()
        .map_err(|e| err(path, Some(1), e.to_string()))?
        .clone();
    for (k, col) in CSV_COLUMNS.iter().enumerate() {
        if headers.get(k) != Some(col) {
            return Err(err(
                path,
                Some(1),
                format!(
                    "column {} must be `{col}`, found `{}`",
                    k + 1,
                    headers.get(k).unwrap_or("")
                ),
            ));
        }
    }
    let mut samples = Vec::new();
    let mut lines = Vec::new();
    for rec in rd.records() {
        let rec = rec.map_err(|e| err(path, e.position().map(|p| p.line()), e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line());
        if samples.len() >= MAX_TRAJECTORY_ROWS {
            return Err(too_many_rows(path, line));
        }
        let c = |k: usize| rec.get(k).unwrap_or("");
        let region = match c(9).trim() {
            "A1" => Region::A1,
            "A2" => Region::A2,
            "A3" => Region::A3,
            other => {
                return Err(err(
                    path,
                    Some(line),
                    format!("column `region`: `{other}` is not A1, A2 or A3"),
                ));
            }
        };
        samples.push(Sample {
            t_s: parse_f(path, line, "t_s", c(0))?,
            x_m: parse_f(path, line, "x_m", c(1))?,
            y_m: parse_f(path, line, "y_m", c(2))?,
            z_m: parse_opt(path, line, "z_m", c(3))?,
            heading_rad: parse_f(path, line, "heading_rad", c(4))?,
            speed_mps: parse_f(path, line, "speed_mps", c(5))?,
            heading_cmd_rad: parse_opt(path, line, "heading_cmd_rad", c(6))?,
            speed_cmd_mps: parse_opt(path, line, "speed_cmd_mps", c(7))?,
            ptem_per_km2: parse_f(path, line, "ptem_per_km2", c(8))?,
            region,
            state: Some(c(10).to_string()).filter(|s| !s.is_empty()),
            target_est_x_m: parse_opt(path, line, "target_est_x_m", c(11))?,
            target_est_y_m: parse_opt(path, line, "target_est_y_m", c(12))?,
        });
        lines.push(line);
    }
    if samples.is_empty() {
        return Err(no_rows(path));
    }
    check_samples(path, samples.iter().map(Sample::view), &lines)?;
    Ok(Trajectory {
        entity: entity_of(path),
        kind,
        samples: samples.into(),
        decisions: Decisions::new(),
    })
}

/// Read a whole file, at most [`MAX_TRAJECTORY_BYTES`] (a 3 GB log is refused after 256 MiB, not
/// loaded). A file that cannot be opened is an I/O error (`io: true`).
fn read_text(path: &Path) -> Result<String, TrajectoryFileError> {
    use std::io::Read;
    let io = |e: std::io::Error| TrajectoryFileError {
        io: true,
        ..err(path, None, format!("cannot read: {e}"))
    };
    let f = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    f.take(MAX_TRAJECTORY_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_TRAJECTORY_BYTES {
        return Err(err(
            path,
            None,
            format!(
                "longer than {} MiB; decimate the log (the checker interpolates between samples)",
                MAX_TRAJECTORY_BYTES >> 20
            ),
        ));
    }
    let bytes = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
        Some(rest) => rest.to_vec(),
        None => bytes,
    };
    String::from_utf8(bytes).map_err(|e| {
        err(
            path,
            None,
            format!("not valid UTF-8 (at byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

/// Read a full trajectory CSV.
pub fn read_csv(path: &Path, kind: EntityKind) -> Result<Trajectory, TrajectoryFileError> {
    parse_csv(path, &read_text(path)?, kind)
}

/// Read the JSON form.
pub fn read_json(path: &Path) -> Result<Trajectory, TrajectoryFileError> {
    let text = read_text(path)?;
    let tr: Trajectory =
        serde_json::from_str(&text).map_err(|e| err(path, Some(e.line() as u64), e.to_string()))?;
    check_samples(path, &tr.samples, &[])?;
    Ok(tr)
}

/// Parse a plain `t_s,x_m,y_m[,z_m]` (or `t,x,y[,z]`) log. Heading and speed are taken from the
/// segment to the next sample (the last sample repeats the previous); PTEM and region are not
/// recorded (`NaN`, `A1`) — the checker computes them from the spec's map.
pub fn parse_plain_csv(
    path: &Path,
    text: &str,
    kind: EntityKind,
) -> Result<Trajectory, TrajectoryFileError> {
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = rd
        .headers()
        .map_err(|e| err(path, Some(1), e.to_string()))?
        .clone();
    let h: Vec<&str> = headers.iter().collect();
    let has_z = match h.as_slice() {
        ["t_s", "x_m", "y_m"] | ["t", "x", "y"] => false,
        ["t_s", "x_m", "y_m", "z_m"] | ["t", "x", "y", "z"] => true,
        _ => {
            return Err(err(
                path,
                Some(1),
                format!(
                    "expected header `t_s,x_m,y_m[,z_m]` or `t,x,y[,z]`, found `{}`",
                    h.join(",")
                ),
            ));
        }
    };
    let mut samples = Vec::new();
    let mut lines = Vec::new();
    for rec in rd.records() {
        let rec = rec.map_err(|e| err(path, e.position().map(|p| p.line()), e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line());
        if samples.len() >= MAX_TRAJECTORY_ROWS {
            return Err(too_many_rows(path, line));
        }
        let want = if has_z { 4 } else { 3 };
        if rec.len() != want {
            return Err(err(
                path,
                Some(line),
                format!("expected {want} cells, found {}", rec.len()),
            ));
        }
        let c = |k: usize| rec.get(k).unwrap_or("");
        samples.push(Sample {
            t_s: parse_f(path, line, h[0], c(0))?,
            x_m: parse_f(path, line, h[1], c(1))?,
            y_m: parse_f(path, line, h[2], c(2))?,
            z_m: if has_z {
                Some(parse_f(path, line, h[3], c(3))?)
            } else {
                None
            },
            heading_rad: 0.0,
            speed_mps: 0.0,
            heading_cmd_rad: None,
            speed_cmd_mps: None,
            ptem_per_km2: f64::NAN,
            region: Region::A1,
            state: None,
            target_est_x_m: None,
            target_est_y_m: None,
        });
        lines.push(line);
    }
    if samples.is_empty() {
        return Err(no_rows(path));
    }
    check_samples(path, samples.iter().map(Sample::view), &lines)?;
    let n = samples.len();
    for k in 0..n {
        let (a, b) = if k + 1 < n {
            (k, k + 1)
        } else if n >= 2 {
            (n - 2, n - 1)
        } else {
            continue;
        };
        let (dx, dy, dt) = (
            samples[b].x_m - samples[a].x_m,
            samples[b].y_m - samples[a].y_m,
            samples[b].t_s - samples[a].t_s,
        );
        samples[k].heading_rad = dy.atan2(dx);
        samples[k].speed_mps = dx.hypot(dy) / dt;
    }
    Ok(Trajectory {
        entity: entity_of(path),
        kind,
        samples: samples.into(),
        decisions: Decisions::new(),
    })
}

/// Read a plain log.
pub fn read_plain_csv(path: &Path, kind: EntityKind) -> Result<Trajectory, TrajectoryFileError> {
    parse_plain_csv(path, &read_text(path)?, kind)
}

/// Read any trajectory file: `.json` is the JSON form; a CSV whose header starts with the full
/// columns is the full form; otherwise a plain log. The entity is the file stem.
pub fn read_any(path: &Path, kind: EntityKind) -> Result<Trajectory, TrajectoryFileError> {
    if path.extension().is_some_and(|e| e == "json") {
        let mut tr = read_json(path)?;
        tr.kind = kind;
        return Ok(tr);
    }
    let text = read_text(path)?;
    if text.starts_with("t_s,x_m,y_m,z_m,heading_rad") {
        parse_csv(path, &text, kind)
    } else {
        parse_plain_csv(path, &text, kind)
    }
}

/// Assemble a [`Flight`] for `plan` from recorded files (one per entity, named `<entity>.csv`
/// or `<entity>.json`). Every vehicle of the plan must have a file; targets are optional; a file
/// for an entity the plan does not know is an error.
pub fn load_flight(plan: &Plan, paths: &[PathBuf]) -> Result<Flight, TrajectoryFileError> {
    let mut found: Vec<Trajectory> = Vec::new();
    for p in paths {
        let name = entity_of(p);
        let kind = if plan.vehicle(&name).is_some() {
            EntityKind::Vehicle
        } else if plan.target(&name).is_some() {
            EntityKind::Target
        } else if plan.intruders.iter().any(|t| t.name == name) {
            EntityKind::Intruder
        } else {
            return Err(err(
                p,
                None,
                format!(
                    "`{name}` is neither a vehicle nor a target of mission `{}`",
                    plan.name
                ),
            ));
        };
        if found.iter().any(|t| t.entity == name) {
            return Err(err(p, None, format!("a second trajectory for `{name}`")));
        }
        let mut tr = read_any(p, kind)?;
        tr.entity = name;
        found.push(tr);
    }
    let mut trajectories = Vec::new();
    for v in &plan.vehicles {
        match found.iter().position(|t| t.entity == v.name) {
            Some(k) => trajectories.push(found.swap_remove(k)),
            None => {
                let dir = paths
                    .first()
                    .and_then(|p| p.parent())
                    .unwrap_or(Path::new("."));
                return Err(err(
                    &dir.join(format!("{}.csv", v.name)),
                    None,
                    format!("missing vehicle `{}`: no trajectory file for it", v.name),
                ));
            }
        }
    }
    for t in &plan.targets {
        if let Some(k) = found.iter().position(|tr| tr.entity == t.name) {
            trajectories.push(found.swap_remove(k));
        }
    }
    Ok(Flight {
        mission: plan.name.clone(),
        seed: plan.seed,
        trajectories,
        summaries: Vec::new(),
        predictions: Vec::new(),
        teams: Vec::new(),
    })
}
