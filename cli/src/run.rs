//! `sortie run FILE [--out DIR] [--format csv|json]`: compile, fly, write one trajectory file per
//! entity, print a summary.
//!
//! Decisions:
//! * `--format` picks both the trajectory file format written under `--out` and the summary on
//!   stdout: `csv` (default) writes `DIR/<entity>.csv` and prints a table; `json` writes
//!   `DIR/<entity>.json` and prints `{"mission", "seed", "vehicles": [...], "targets": [...]}`,
//!   plus `"teams": [...]` (team figures of merit, e.g. CMOMMT's metric A) when a team reports any.
//! * A JSON trajectory file carries the vehicle's `decisions`: per guidance update its state and
//!   `factors` (name, value). A `cooperative-tracking` member's factors include, for every
//!   member's disk in member order ([Z] §8.1): `r_p_m` (radius, m, comma-separated),
//!   `disk_centre_m` (centre, `x;y` m, comma-separated), `r_min_m`, `f_min_per_km2`, `d_min_m`,
//!   then `J_t`, `grad_J` and `radii_updated` (`teams/coop.rs` lists them).
//! * The mission's `predict` blocks get the files of `sortie predict --out` ([`crate::predict`]).
//! * Every file is written atomically (temporary sibling + rename), so an interrupted run never
//!   leaves a half-written trajectory; the manifest is written last. SIGINT and SIGTERM remove
//!   the temporary file in flight and exit 130 / 143 ([`super::interrupt`]): an interrupted
//!   run leaves no temporary file and no manifest. Interrupted while flying (before anything is
//!   written), it leaves `DIR` as it was (absent, or the previous run's complete output).
//! * A spec with a strategy the engine cannot fly yet is refused with exit 3 (sortie cannot do
//!   what was asked), never flown as something else.

use serde::Serialize;
use sortie_compiler::Exit;
use sortie_engine::plan::Plan;
use sortie_engine::trajectory::{EntityKind, Flight, TeamSummary, Trajectory};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The .mission file to fly; `-` reads standard input.
    #[arg(value_name = "FILE")]
    pub file: String,
    /// Write one trajectory file per vehicle and target into this directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Trajectory file format, and the form of the summary on stdout.
    #[arg(long, value_enum, default_value_t = RunFormat::Csv)]
    pub format: RunFormat,
    /// Fly run K of the spec's Monte Carlo campaign (its draws and its seed), bit for bit as
    /// `sortie check FILE --runs …` flew it.
    #[arg(long, value_name = "K")]
    pub run_index: Option<u64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RunFormat {
    Csv,
    Json,
}

pub fn run(args: RunArgs) -> ExitCode {
    if args.out.is_some() {
        // SIGINT/SIGTERM: remove the temporary file in flight, exit 130/143 (no manifest).
        super::interrupt::install();
    }
    let (_, plan) = match crate::montecarlo::load_run(&args.file, args.run_index) {
        Ok(ok) => ok,
        Err(code) => return code,
    };
    let flight = match fly(&plan) {
        Ok(f) => f,
        Err(code) => return code.into(),
    };
    if let Some(dir) = &args.out
        && let Err(e) = write_trajectories(dir, &plan, &flight, args.format)
    {
        eprintln!("error: {e}");
        return Exit::Io.into();
    }
    let text = match args.format {
        RunFormat::Csv => summary_text(&flight),
        RunFormat::Json => match serde_json::to_string_pretty(&RunSummary::of(&flight)) {
            Ok(mut s) => {
                s.push('\n');
                s
            }
            Err(e) => {
                eprintln!("error: internal: cannot serialise the summary: {e}");
                return Exit::Io.into();
            }
        },
    };
    super::print_stdout(&text).into()
}

/// Fly a compiled plan; an engine refusal is printed and becomes exit 3.
pub fn fly(plan: &Plan) -> Result<Flight, Exit> {
    let spinner = crate::progress::Progress::spinner(format!("flying {}", plan.name));
    let flown = sortie_engine::fly(plan);
    spinner.finish();
    flown.map_err(|e| {
        eprintln!("error: cannot fly mission \"{}\": {e}", plan.name);
        Exit::Io
    })
}

/// Write `DIR/<entity>.<ext>` for every trajectory, each atomically.
/// The file `run --out` writes last, listing every file of a complete run.
pub const MANIFEST: &str = "manifest.json";

/// Write one file per entity into `dir`, each atomically, and then — last — `manifest.json`
/// naming them. The manifest of an earlier run is removed first, so a run interrupted (SIGINT,
/// SIGTERM, kill -9, a full disk) leaves a directory without a manifest: clearly incomplete.
/// Readers of `--out` directories should require the manifest.
pub fn write_trajectories(
    dir: &Path,
    plan: &Plan,
    flight: &Flight,
    format: RunFormat,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let manifest = dir.join(MANIFEST);
    match std::fs::remove_file(&manifest) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(format!("cannot remove {}: {e}", manifest.display())),
    }
    let mut files = Vec::new();
    for tr in &flight.trajectories {
        let (ext, bytes) = match format {
            RunFormat::Csv => (
                "csv",
                sortie_checker::trajectory_file::csv_string(tr).into_bytes(),
            ),
            RunFormat::Json => {
                let mut s = serde_json::to_string_pretty(tr).map_err(|e| e.to_string())?;
                s.push('\n');
                ("json", s.into_bytes())
            }
        };
        let name = format!("{}.{ext}", tr.entity);
        let path = dir.join(&name);
        super::fmt::write_atomically(&path, &bytes)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        files.push(name);
    }
    // The predictions' files, as `sortie predict --out` writes them.
    files.extend(crate::predict::write_flight_predictions(dir, plan, flight)?);
    let doc = serde_json::json!({
        "mission": flight.mission,
        "seed": flight.seed,
        "complete": true,
        "files": files,
    });
    let mut text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
    text.push('\n');
    super::fmt::write_atomically(&manifest, text.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", manifest.display()))
}

/// The JSON summary of a run (stable field names).
#[derive(Debug, Serialize)]
pub struct RunSummary<'a> {
    pub mission: &'a str,
    pub seed: u64,
    pub vehicles: Vec<VehicleLine<'a>>,
    pub targets: Vec<TargetLine<'a>>,
    /// Team figures of merit (e.g. an observation team's metric `A`, Eq. D-31); omitted when
    /// no team reports any.
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    pub teams: &'a [TeamSummary],
}

#[derive(Debug, Serialize)]
pub struct VehicleLine<'a> {
    pub name: &'a str,
    pub strategy: &'a str,
    /// ∫ f dt, f in km⁻², t in s.
    pub exposure: f64,
    /// exposure / flight time.
    pub exposure_mean: f64,
    pub length_m: f64,
    pub end_time_s: f64,
    pub time_in_proximity_s: Option<f64>,
    pub finished: bool,
    /// Lost mid-mission (a `lost at` hierarchy member); serialised only when true.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub lost: bool,
    /// ∫ f dt along the tracked target's path over the flight (TELR = exposure / this).
    pub target_exposure: Option<f64>,
    /// Samples recorded in A3 (the restricted region).
    pub samples_in_a3: usize,
}

#[derive(Debug, Serialize)]
pub struct TargetLine<'a> {
    pub name: &'a str,
    pub length_m: f64,
    pub end_time_s: f64,
}

fn path_length(tr: &Trajectory) -> f64 {
    let (x, y) = (tr.samples.xs(), tr.samples.ys());
    x.windows(2)
        .zip(y.windows(2))
        .map(|(x, y)| (x[1] - x[0]).hypot(y[1] - y[0]))
        .sum()
}

impl<'a> RunSummary<'a> {
    pub fn of(flight: &'a Flight) -> Self {
        let a3 = |name: &str| {
            flight.trajectory(name).map_or(0, |t| {
                t.samples
                    .iter()
                    .filter(|s| s.region == sortie_engine::Region::A3)
                    .count()
            })
        };
        RunSummary {
            mission: &flight.mission,
            seed: flight.seed,
            vehicles: flight
                .summaries
                .iter()
                .map(|s| VehicleLine {
                    name: &s.name,
                    strategy: &s.strategy,
                    exposure: s.exposure,
                    exposure_mean: s.exposure_mean,
                    length_m: s.length_m,
                    end_time_s: s.end_time_s,
                    time_in_proximity_s: s.time_in_proximity_s,
                    finished: s.finished,
                    lost: s.lost,
                    target_exposure: s.target_exposure,
                    samples_in_a3: a3(&s.name),
                })
                .collect(),
            targets: flight
                .trajectories
                .iter()
                .filter(|t| t.kind == EntityKind::Target)
                .map(|t| TargetLine {
                    name: &t.entity,
                    length_m: path_length(t),
                    end_time_s: t.samples.last().map_or(0.0, |s| s.t_s),
                })
                .collect(),
            teams: &flight.teams,
        }
    }
}

/// The human-readable summary table.
pub fn summary_text(flight: &Flight) -> String {
    let s = RunSummary::of(flight);
    let mut out = format!("mission \"{}\" (seed {})\n", s.mission, s.seed);
    out.push_str(&format!(
        "  {:<12} {:<15} {:>12} {:>12} {:>11} {:>10} {:>8}\n",
        "vehicle", "strategy", "exposure", "mean /km²", "length km", "end s", "done"
    ));
    for v in &s.vehicles {
        out.push_str(&format!(
            "  {:<12} {:<15} {:>12.6} {:>12.3e} {:>11.3} {:>10.1} {:>8}\n",
            v.name,
            v.strategy,
            v.exposure,
            v.exposure_mean,
            v.length_m / 1000.0,
            v.end_time_s,
            if v.lost {
                "lost"
            } else if v.finished {
                "yes"
            } else {
                "no"
            }
        ));
    }
    for t in &s.targets {
        out.push_str(&format!(
            "  target {:<12} length {:.3} km\n",
            t.name,
            t.length_m / 1000.0
        ));
    }
    out
}
