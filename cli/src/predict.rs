//! `sortie predict FILE [--format text|json|csv] [--out DIR]`: the [B] Brownian-bridge 4-D
//! prediction of every `predict` block, without flying the vehicles (issue 14, item 3).
//!
//! For each block: the planned (smoothed, timed) path, the A* figures (nodes expanded, pushed,
//! jump points), the predicted arrival `arrival_time_s` (departure + the §2.4 timing law's
//! t_total) beside the spec's `to … at` time, the bridge mean μ(t) and variance σ²(t) per
//! instant, the per-instant probability grids, the altitude marginals, the Monte Carlo samples,
//! [`TRAJECTORIES`] continuous sampled trajectories (Fig. 10, drawn step by step from the bridge
//! by `engine::predict::sample_path`, with their truncation counts), the RMSE-vs-n curve (Fig. 8) and
//! the audit of every instant (`engine::predict::report`): normalisation errors, the mass of the
//! output pdf outside the reachable set, samples outside it, and the bridge mass the truncation
//! cut; their maxima.
//!
//! Decisions:
//! * `--format` is the form of stdout: `text` (default) a summary per block, `json` the whole
//!   document ([`document`]), `csv` the per-instant table (the `NAME-instants.csv` file of
//!   every block, with a `prediction` column first).
//! * `--out DIR` writes, per block `NAME`: `NAME.json` (the document of that block),
//!   `NAME-path.csv`, `NAME-instants.csv`, `NAME-grids.csv` (long form, one row per cell with
//!   positive mass: `t_s,i,j,x_m,y_m,p`; cell centres), `NAME-altitude.csv`, `NAME-samples.csv`,
//!   `NAME-trajectories.csv`, `NAME-rmse.csv`; each atomically, then `manifest.json` last (as
//!   `sortie run --out`). `sortie run --out` writes the same files for the predictions of the
//!   flown mission (into its own manifest).
//! * Exit 0 when every block predicts, 3 when the engine refuses one (message on stderr), 2 for
//!   a spec that does not compile.

use serde_json::{Value, json};
use sortie_compiler::Exit;
use sortie_engine::plan::{self, Plan};
use sortie_engine::predict::PredictionOutput;
use sortie_engine::predict::report::{self, InstantAudit};
use sortie_engine::predict::sample_path::{self, SampledPath};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// How many continuous sampled trajectories are exported ([B] Fig. 10 shows 20).
pub const TRAJECTORIES: usize = 20;
/// Their time step, s.
pub const TRAJECTORY_STEP_S: f64 = 1.0;

#[derive(Debug, clap::Args)]
pub struct PredictArgs {
    /// The .mission file with `predict` blocks; `-` reads standard input.
    #[arg(value_name = "FILE")]
    pub file: String,
    /// The form of stdout: a `text` summary, the `json` document, or the `csv` per-instant table.
    #[arg(long, value_enum, default_value_t = PredictFormat::Text)]
    pub format: PredictFormat,
    /// Write the prediction's files (JSON document, path, grids, altitude, samples,
    /// trajectories, RMSE curve) into this directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PredictFormat {
    Text,
    Json,
    Csv,
}

/// One block's prediction with its audit and trajectories.
#[derive(Debug)]
pub struct Predicted {
    pub out: PredictionOutput,
    pub audit: Vec<InstantAudit>,
    pub trajectories: Vec<SampledPath>,
}

impl Predicted {
    pub fn new(plan: &Plan, p: &plan::Prediction, out: PredictionOutput) -> Predicted {
        let audit = report::audit(plan, p, &out);
        let trajectories =
            sample_path::sample_paths(plan, p, &out, TRAJECTORIES, TRAJECTORY_STEP_S);
        Predicted {
            out,
            audit,
            trajectories,
        }
    }
    fn max(&self, f: fn(&InstantAudit) -> f64) -> f64 {
        self.audit.iter().map(f).fold(0.0, f64::max)
    }
}

pub fn run(args: PredictArgs) -> ExitCode {
    if args.out.is_some() {
        super::interrupt::install();
    }
    let (_source, plan) = match sortie_compiler::load_and_compile(&args.file) {
        Ok(ok) => ok,
        Err(code) => return code,
    };
    if plan.predictions.is_empty() {
        eprintln!(
            "error: mission \"{}\" has no `predict` block: nothing to predict",
            plan.name
        );
        return Exit::Spec.into();
    }
    let mut all = Vec::new();
    let n = plan.predictions.len();
    for (k, p) in plan.predictions.iter().enumerate() {
        let spinner = crate::progress::Progress::spinner(if n > 1 {
            format!("predicting {} (block {} of {n})", p.name, k + 1)
        } else {
            format!("predicting {}", p.name)
        });
        let predicted = sortie_engine::predict(&plan, p);
        spinner.finish();
        match predicted {
            Ok(out) => all.push(Predicted::new(&plan, p, out)),
            Err(e) => {
                eprintln!("error: cannot predict `{}`: {e}", p.name);
                return Exit::Io.into();
            }
        }
    }
    if let Some(dir) = &args.out {
        let written = std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))
            .and_then(|()| remove_manifest(dir))
            .and_then(|()| {
                let mut files = Vec::new();
                for p in &all {
                    files.extend(write_files(dir, p)?);
                }
                write_manifest(dir, &plan, &files)
            });
        if let Err(e) = written {
            eprintln!("error: {e}");
            return Exit::Io.into();
        }
    }
    let text = match args.format {
        PredictFormat::Text => all.iter().map(summary_text).collect::<String>(),
        PredictFormat::Json => {
            let doc = json!({
                "mission": plan.name,
                "seed": plan.seed,
                "predictions": all.iter().map(document).collect::<Vec<_>>(),
            });
            let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
            s.push('\n');
            s
        }
        PredictFormat::Csv => {
            let mut s = String::from("prediction,");
            s.push_str(INSTANT_HEADER);
            for p in &all {
                for row in instant_rows(p) {
                    let _ = writeln!(s, "{},{row}", p.out.name);
                }
            }
            s
        }
    };
    super::print_stdout(&text).into()
}

fn remove_manifest(dir: &Path) -> Result<(), String> {
    let manifest = dir.join(crate::run::MANIFEST);
    match std::fs::remove_file(&manifest) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("cannot remove {}: {e}", manifest.display())),
    }
}

fn write_manifest(dir: &Path, plan: &Plan, files: &[String]) -> Result<(), String> {
    let doc = json!({"mission": plan.name, "seed": plan.seed, "complete": true, "files": files});
    let mut text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
    text.push('\n');
    let path = dir.join(crate::run::MANIFEST);
    super::fmt::write_atomically(&path, text.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The human summary of one block.
pub fn summary_text(p: &Predicted) -> String {
    let o = &p.out;
    let mut s = format!(
        "prediction \"{}\": departure {} s, predicted arrival {:.2} s (spec: {} s)\n",
        o.name, o.departure_s, o.arrival_s, o.scheduled_arrival_s
    );
    let _ = writeln!(
        s,
        "  path: horizontal {:.1} m ({:+.2} % over the straight line {:.1} m), 3-D {:.1} m, {} points; A* expanded {} nodes, pushed {}, {} jump points",
        o.horizontal_length_m,
        100.0 * (o.horizontal_length_m / o.straight_line_m - 1.0),
        o.straight_line_m,
        o.length_m,
        o.path.len(),
        o.search.expanded,
        o.search.pushed,
        o.search.jump_points
    );
    let _ = writeln!(
        s,
        "  {} instants: max normalisation error {:.3e}, max mass outside the reachable set {:.3e}, max bridge mass cut {:.3e}",
        o.instants.len(),
        p.max(|a| a.normalisation_error.max(a.altitude_normalisation_error)),
        p.max(|a| a.mass_outside_reachable),
        p.max(|a| a.bridge_mass_cut)
    );
    let rmse: Vec<String> = o
        .rmse
        .iter()
        .map(|r| format!("{}: {:.2e}", r.n, r.rmse))
        .collect();
    let _ = writeln!(s, "  RMSE vs n: {}", rmse.join(", "));
    s
}

fn point(q: &sortie_engine::predict::Point4) -> Value {
    json!({"t_s": q.t_s, "x_m": q.x_m, "y_m": q.y_m, "z_m": q.z_m})
}

/// The JSON document of one block (stable field names; documented in `docs/predict.md`).
pub fn document(p: &Predicted) -> Value {
    let o = &p.out;
    let g = &o.grid;
    let instants: Vec<Value> = o
        .instants
        .iter()
        .zip(&p.audit)
        .map(|(i, a)| {
            json!({
                "t_s": i.t_s,
                "mean_m": i.mu_m,
                "sigma_m": i.sigma_m,
                "variance_m2": i.sigma_m * i.sigma_m,
                "strs": i.strs,
                "mass_in_omega": i.mass_in_omega,
                "window_mass": i.window_mass,
                "normalisation_error": a.normalisation_error,
                "altitude_normalisation_error": a.altitude_normalisation_error,
                "mass_outside_reachable": a.mass_outside_reachable,
                "samples_outside_reachable": a.samples_outside_reachable,
                "bridge_mass_cut": a.bridge_mass_cut,
                "cells": i.cells.iter().map(|c| json!({
                    "i": c.i, "j": c.j, "x_m": g.cx(c.i as usize), "y_m": g.cy(c.j as usize), "p": c.mass,
                })).collect::<Vec<_>>(),
                "altitude": i.altitude,
                "samples": i.samples,
            })
        })
        .collect();
    json!({
        "name": o.name,
        "grid": o.grid,
        "start_m": o.start_m,
        "goal_m": o.goal_m,
        "departure_s": o.departure_s,
        "arrival_time_s": o.arrival_s,
        "scheduled_arrival_s": o.scheduled_arrival_s,
        "horizontal_length_m": o.horizontal_length_m,
        "straight_line_m": o.straight_line_m,
        "excess_length_pct": 100.0 * (o.horizontal_length_m / o.straight_line_m - 1.0),
        "length_3d_m": o.length_m,
        "astar": {
            "nodes_expanded": o.search.expanded,
            "nodes_pushed": o.search.pushed,
            "jump_points": o.search.jump_points,
            "voxels": o.search.voxels,
            "cost_m": o.search.cost_m,
            "raised_points": o.search.raised_points,
        },
        "path": o.path.iter().map(point).collect::<Vec<_>>(),
        "expected": o.expected.iter().map(point).collect::<Vec<_>>(),
        "instants": instants,
        "max_normalisation_error": p.max(|a| a.normalisation_error.max(a.altitude_normalisation_error)),
        "mass_outside_reachable": {
            "max": p.max(|a| a.mass_outside_reachable),
            "per_instant": p.audit.iter().map(|a| json!({"t_s": a.t_s, "mass": a.mass_outside_reachable})).collect::<Vec<_>>(),
        },
        "max_bridge_mass_cut": p.max(|a| a.bridge_mass_cut),
        "rmse": o.rmse,
        "trajectories": p.trajectories.iter().map(|t| t.points.iter().map(|q| [q.t_s, q.x_m, q.y_m, q.z_m]).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "trajectory_truncation": p.trajectories.iter().map(|t| json!({"rejected": t.rejected, "fallbacks": t.fallbacks, "outside": t.outside})).collect::<Vec<_>>(),
    })
}

const INSTANT_HEADER: &str = "t_s,mean_x_m,mean_y_m,mean_z_m,sigma_m,variance_m2,mass_in_omega,normalisation_error,altitude_normalisation_error,mass_outside_reachable,samples_outside_reachable,bridge_mass_cut,cells\n";

fn instant_rows(p: &Predicted) -> Vec<String> {
    p.out
        .instants
        .iter()
        .zip(&p.audit)
        .map(|(i, a)| {
            format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                i.t_s,
                i.mu_m[0],
                i.mu_m[1],
                i.mu_m[2],
                i.sigma_m,
                i.sigma_m * i.sigma_m,
                i.mass_in_omega,
                a.normalisation_error,
                a.altitude_normalisation_error,
                a.mass_outside_reachable,
                a.samples_outside_reachable,
                a.bridge_mass_cut,
                i.cells.len()
            )
        })
        .collect()
}

/// Write the files of one block into `dir` (atomically each); their names.
pub fn write_files(dir: &Path, p: &Predicted) -> Result<Vec<String>, String> {
    let o = &p.out;
    let g = &o.grid;
    let mut files: Vec<(String, String)> = Vec::new();
    let mut doc = serde_json::to_string_pretty(&document(p)).map_err(|e| e.to_string())?;
    doc.push('\n');
    files.push((format!("{}.json", o.name), doc));
    let mut path = String::from("t_s,x_m,y_m,z_m\n");
    for q in &o.path {
        let _ = writeln!(path, "{},{},{},{}", q.t_s, q.x_m, q.y_m, q.z_m);
    }
    files.push((format!("{}-path.csv", o.name), path));
    let mut inst = String::from(INSTANT_HEADER);
    for row in instant_rows(p) {
        let _ = writeln!(inst, "{row}");
    }
    files.push((format!("{}-instants.csv", o.name), inst));
    let (mut grids, mut alt, mut samples) = (
        String::from("t_s,i,j,x_m,y_m,p\n"),
        String::from("t_s,bin,z_lower_m,z_upper_m,p\n"),
        String::from("t_s,sample,x_m,y_m,z_m\n"),
    );
    for i in &o.instants {
        for c in &i.cells {
            let _ = writeln!(
                grids,
                "{},{},{},{},{},{}",
                i.t_s,
                c.i,
                c.j,
                g.cx(c.i as usize),
                g.cy(c.j as usize),
                c.mass
            );
        }
        let a = &i.altitude;
        for (k, m) in a.masses.iter().enumerate() {
            let lo = a.z_lower_m + k as f64 * a.bin_m;
            let _ = writeln!(alt, "{},{k},{lo},{},{m}", i.t_s, lo + a.bin_m);
        }
        for (k, s) in i.samples.iter().enumerate() {
            let _ = writeln!(samples, "{},{k},{},{},{}", i.t_s, s[0], s[1], s[2]);
        }
    }
    files.push((format!("{}-grids.csv", o.name), grids));
    files.push((format!("{}-altitude.csv", o.name), alt));
    files.push((format!("{}-samples.csv", o.name), samples));
    let mut tr = String::from("trajectory,t_s,x_m,y_m,z_m\n");
    for (k, t) in p.trajectories.iter().enumerate() {
        for q in &t.points {
            let _ = writeln!(tr, "{k},{},{},{},{}", q.t_s, q.x_m, q.y_m, q.z_m);
        }
    }
    files.push((format!("{}-trajectories.csv", o.name), tr));
    let mut rmse = String::from("n,rmse,expected\n");
    for r in &o.rmse {
        let _ = writeln!(rmse, "{},{},{}", r.n, r.rmse, r.expected);
    }
    files.push((format!("{}-rmse.csv", o.name), rmse));
    let mut names = Vec::new();
    for (name, text) in files {
        let path = dir.join(&name);
        super::fmt::write_atomically(&path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        names.push(name);
    }
    Ok(names)
}

/// The files of every prediction of a flown mission (for `sortie run --out`).
pub fn write_flight_predictions(
    dir: &Path,
    plan: &Plan,
    flight: &sortie_engine::Flight,
) -> Result<Vec<String>, String> {
    let mut names = Vec::new();
    for out in &flight.predictions {
        let Some(p) = plan.predictions.iter().find(|p| p.name == out.name) else {
            continue;
        };
        let pred = Predicted::new(plan, p, out.clone());
        names.extend(write_files(dir, &pred)?);
    }
    Ok(names)
}
