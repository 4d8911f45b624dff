//! Golden trajectories: small blessed JSON files a run is compared with (P0007/P0008).
//!
//! Format (`sortie-golden/1`), columnar so it stays small and diffs well:
//! ```json
//! {"format":"sortie-golden/1","mission":"tps","seed":7,"decimation_s":20.0,
//!  "entities":[{"entity":"hawk","t_s":[0.0,20.0,…],"x_m":[…],"y_m":[…]}]}
//! ```
//! Decimation keeps the first and last sample and one sample every `decimation_s` in between.
//! Numbers are written shortest-round-trip (serde_json's `float_roundtrip`), so reading a golden
//! back gives the very same bits. Comparison interpolates the *run* at the golden's times.
//! Blessing writes a temporary file in the same directory and renames it over the target, so a
//! reader never sees a half-written golden.

use crate::codes;
use crate::render::fmt_num;
use crate::track::Track;
use crate::verdict::{Outcome, Verdict, Witness};
use serde::{Deserialize, Serialize};
use sortie_engine::trajectory::Flight;
use std::io::Write;
use std::path::Path;

pub const GOLDEN_FORMAT: &str = "sortie-golden/1";
/// Default decimation period of blessed files.
pub const DEFAULT_DECIMATION_S: f64 = 20.0;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Golden {
    pub format: String,
    pub mission: String,
    pub seed: u64,
    pub decimation_s: f64,
    pub entities: Vec<GoldenEntity>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoldenEntity {
    pub entity: String,
    pub t_s: Vec<f64>,
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
}

/// The golden form of a flight: every trajectory decimated to one sample per `decimation_s`
/// (plus first and last).
pub fn golden_from_flight(flight: &Flight, decimation_s: f64) -> Golden {
    let entities = flight
        .trajectories
        .iter()
        .map(|tr| {
            let mut e = GoldenEntity {
                entity: tr.entity.clone(),
                t_s: vec![],
                x_m: vec![],
                y_m: vec![],
            };
            let n = tr.samples.len();
            let mut last: Option<f64> = None;
            for (k, s) in tr.samples.iter().enumerate() {
                if k == 0 || k + 1 == n || last.is_none_or(|l| s.t_s - l >= decimation_s) {
                    e.t_s.push(s.t_s);
                    e.x_m.push(s.x_m);
                    e.y_m.push(s.y_m);
                    last = Some(s.t_s);
                }
            }
            e
        })
        .collect();
    Golden {
        format: GOLDEN_FORMAT.into(),
        mission: flight.mission.clone(),
        seed: flight.seed,
        decimation_s,
        entities,
    }
}

/// Create a fresh temporary file beside `path`, exclusively (`create_new`: `O_CREAT|O_EXCL`,
/// which never follows a symbolic link planted under the name: it fails and the next name is
/// tried). Returns the open file and its name.
pub fn create_temp_beside(path: &Path) -> std::io::Result<(std::fs::File, std::path::PathBuf)> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file_name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("golden.json");
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let mut last = None;
    for _ in 0..64 {
        let k = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(
            ".{file_name}.tmp-{}-{nanos:08x}-{k}",
            std::process::id()
        ));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => return Ok((f, tmp)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| std::io::Error::other("no temporary file name left")))
}

/// Write `text` to `path` atomically: an exclusive temporary file beside it
/// ([`create_temp_beside`]), written, synced, then renamed over `path` (a rename replaces a
/// symbolic link at `path` itself, never its target). The temporary file is removed on failure.
pub fn write_atomically(path: &Path, text: &[u8]) -> std::io::Result<()> {
    let (mut f, tmp) = create_temp_beside(path)?;
    let result = (|| {
        f.write_all(text)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The project a spec belongs to: the nearest directory at or above the spec's directory holding
/// `.git`, `Cargo.toml` or `sortie.toml`; else the spec directory's parent (so `../golden/` next
/// to `specs/` is inside).
pub fn project_root(spec_dir: &Path) -> std::path::PathBuf {
    let abs = std::path::absolute(spec_dir).unwrap_or_else(|_| spec_dir.to_path_buf());
    let abs = normalise(&abs);
    for d in abs.ancestors() {
        if [".git", "Cargo.toml", "sortie.toml"]
            .iter()
            .any(|m| d.join(m).exists())
        {
            return d.to_path_buf();
        }
    }
    abs.parent().map_or(abs.clone(), Path::to_path_buf)
}

/// `..` and `.` removed lexically (the file may not exist yet).
fn normalise(p: &Path) -> std::path::PathBuf {
    use std::path::Component;
    let mut out = std::path::PathBuf::new();
    for c in p.components() {
        match c {
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// Resolve the path a `check golden` names, relative to the spec's directory, and refuse what
/// `--bless` must never write to (P0021): outside the project unless `allow_outside`, a
/// `.mission` file, the spec itself, a symbolic link.
pub fn resolve_golden_path(
    spec_dir: &Path,
    written: &str,
    spec: Option<&Path>,
    allow_outside: bool,
) -> Result<std::path::PathBuf, String> {
    let w = Path::new(written);
    let joined = spec_dir.join(w);
    let abs = normalise(&std::path::absolute(&joined).unwrap_or_else(|_| joined.clone()));
    if !allow_outside {
        let root = project_root(spec_dir);
        if w.is_absolute() || !abs.starts_with(&root) {
            return Err(format!(
                "`{written}` resolves to {}, outside the spec's project {}; golden files live \
                 inside the project (pass `--allow-outside` if this is meant)",
                abs.display(),
                root.display()
            ));
        }
    }
    if abs.extension().is_some_and(|e| e == "mission") {
        return Err(format!(
            "`{written}` names a .mission file; a golden file is JSON"
        ));
    }
    if let Some(spec) = spec {
        let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        };
        if same(&abs, spec) {
            return Err(format!("`{written}` is the spec itself"));
        }
    }
    if std::fs::symlink_metadata(&abs).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(format!(
            "`{written}` is a symbolic link; name the file it points to"
        ));
    }
    Ok(joined)
}

/// Write `golden` to `path` atomically ([`write_atomically`]). Creates the directory if needed.
pub fn write_golden_atomically(path: &Path, golden: &Golden) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let mut text = serde_json::to_string_pretty(golden).map_err(std::io::Error::other)?;
    text.push('\n');
    write_atomically(path, text.as_bytes())
}

/// Most bytes of a golden file read (64 MiB; blessed files are decimated and far smaller).
pub const MAX_GOLDEN_BYTES: u64 = 64 << 20;

pub fn read_golden(path: &Path) -> Result<Golden, String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_GOLDEN_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if bytes.len() as u64 > MAX_GOLDEN_BYTES {
        return Err(format!(
            "{} is longer than {} MiB; a golden file is decimated and small",
            path.display(),
            MAX_GOLDEN_BYTES >> 20
        ));
    }
    let text =
        String::from_utf8(bytes).map_err(|_| format!("{} is not valid UTF-8", path.display()))?;
    let g: Golden = serde_json::from_str(&text)
        .map_err(|e| format!("{} is not a golden file: {e}", path.display()))?;
    if g.format != GOLDEN_FORMAT {
        return Err(format!(
            "{} has format `{}`, expected `{GOLDEN_FORMAT}`",
            path.display(),
            g.format
        ));
    }
    for e in &g.entities {
        if e.t_s.len() != e.x_m.len() || e.t_s.len() != e.y_m.len() {
            return Err(format!(
                "{}: entity `{}` has columns of different lengths",
                path.display(),
                e.entity
            ));
        }
    }
    Ok(g)
}

/// The largest deviation found by [`compare_golden`].
#[derive(Debug, Clone, PartialEq)]
pub struct GoldenDeviation {
    pub entity: String,
    pub t_s: f64,
    pub deviation_m: f64,
    /// The run's position at that time.
    pub position_m: [f64; 2],
}

/// Compare a run with a golden: the largest position deviation over all golden samples (run
/// interpolated at the golden's times). Errors name entities missing on either side, and golden
/// times outside the run.
pub fn compare_golden(golden: &Golden, flight: &Flight) -> Result<Option<GoldenDeviation>, String> {
    let mut worst: Option<GoldenDeviation> = None;
    for tr in &flight.trajectories {
        if !golden.entities.iter().any(|e| e.entity == tr.entity) {
            return Err(format!(
                "the run has `{}`, which the golden file does not",
                tr.entity
            ));
        }
    }
    for e in &golden.entities {
        let tr = flight
            .trajectory(&e.entity)
            .ok_or_else(|| format!("the golden file has `{}`, which the run does not", e.entity))?;
        if tr.samples.is_empty() {
            return Err(format!("`{}` has no samples in the run", e.entity));
        }
        let tk = Track::from_trajectory(tr);
        let (t_first, t_last) = (tk.t[0], tk.t[tk.t.len() - 1]);
        for k in 0..e.t_s.len() {
            let t = e.t_s[k];
            if t < t_first - 1e-9 || t > t_last + 1e-9 {
                return Err(format!(
                    "`{}`: the golden has a sample at {} s, outside the run's [{} s, {} s]",
                    e.entity,
                    fmt_num(t),
                    fmt_num(t_first),
                    fmt_num(t_last)
                ));
            }
            let p = tk.position(t);
            let d = (p[0] - e.x_m[k]).hypot(p[1] - e.y_m[k]);
            if worst.as_ref().is_none_or(|w| d > w.deviation_m) {
                worst = Some(GoldenDeviation {
                    entity: e.entity.clone(),
                    t_s: t,
                    deviation_m: d,
                    position_m: p,
                });
            }
        }
    }
    Ok(worst)
}

/// The verdict of one `check golden`: compare, or bless when asked.
pub fn check_golden(
    flight: &Flight,
    path: &Path,
    shown: &str,
    tolerance_m: f64,
    bless: bool,
    loc: Option<sortie_engine::plan::SourceLoc>,
) -> Verdict {
    let name = format!("golden({shown})");
    if bless {
        let g = golden_from_flight(flight, DEFAULT_DECIMATION_S);
        return match write_golden_atomically(path, &g) {
            Ok(()) => {
                let mut v = Verdict::new(&name, "golden", codes::GOLDEN_MISMATCH, loc)
                    .with_margin(tolerance_m, "m");
                let n: usize = g.entities.iter().map(|e| e.t_s.len()).sum();
                v.message = format!(
                    "blessed {shown} ({} entities, {n} samples)",
                    g.entities.len()
                );
                v
            }
            Err(e) => Verdict::error(
                &name,
                "golden",
                codes::GOLDEN_WRITE_FAILED,
                loc,
                format!("cannot write {shown}: {e}"),
            ),
        };
    }
    let g = match read_golden(path) {
        Ok(g) => g,
        Err(e) => {
            let hint = if path.exists() {
                String::new()
            } else {
                " (bless it with `sortie check --bless`)".into()
            };
            return Verdict::error(
                &name,
                "golden",
                codes::GOLDEN_MISSING,
                loc,
                format!("{e}{hint}"),
            );
        }
    };
    match compare_golden(&g, flight) {
        Err(e) => Verdict::error(&name, "golden", codes::GOLDEN_MISSING, loc, e),
        Ok(None) => {
            let mut v = Verdict::new(&name, "golden", codes::GOLDEN_MISMATCH, loc)
                .with_margin(tolerance_m, "m");
            v.message = format!("{shown} has no samples to compare");
            v
        }
        Ok(Some(d)) => {
            let mut v = Verdict::new(&name, "golden", codes::GOLDEN_MISMATCH, loc)
                .with_margin(tolerance_m - d.deviation_m, "m");
            v.worst_s = Some(d.t_s);
            v.witness = Some(Witness {
                vehicles: vec![d.entity.clone()],
                t_s: Some(d.t_s),
                position_m: Some(d.position_m),
                threat: None,
            });
            if v.outcome == Outcome::Fail {
                v.first_violation_s = first_exceeding(&g, flight, tolerance_m);
                v.message = format!(
                    "{} deviates from {shown} by {} m at t = {} s (tolerance {} m)",
                    d.entity,
                    fmt_num(d.deviation_m),
                    fmt_num(d.t_s),
                    fmt_num(tolerance_m)
                );
            } else {
                v.message = format!(
                    "matches {shown}: largest deviation {} m ({} at t = {} s)",
                    fmt_num(d.deviation_m),
                    d.entity,
                    fmt_num(d.t_s)
                );
            }
            v
        }
    }
}

fn first_exceeding(g: &Golden, flight: &Flight, tol: f64) -> Option<f64> {
    let mut first: Option<f64> = None;
    for e in &g.entities {
        let tk = Track::from_trajectory(flight.trajectory(&e.entity)?);
        if let Some(k) = (0..e.t_s.len()).find(|&k| {
            let p = tk.position(e.t_s[k]);
            (p[0] - e.x_m[k]).hypot(p[1] - e.y_m[k]) > tol
        }) {
            first = Some(first.map_or(e.t_s[k], |f: f64| f.min(e.t_s[k])));
        }
    }
    first
}
