//! `sortie explain CODE`: the documentation of a compile diagnostic (E/W codes, from the
//! compiler) or of a property verdict (P codes, from the checker).
//!
//! `sortie explain FILE --vehicle NAME [--at T | --from A --to B] [--format text|json]`: each
//! guidance decision of that vehicle, with its state, factors, rule and admissible ranges
//! ([`crate::decisions`], `docs/explain.md`).

use crate::decisions::{self, Select};
use sortie_compiler::{Code, Exit};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// A diagnostic code such as E0202, a property code such as P0004, or with `--vehicle` a
    /// .mission file (`-` reads standard input).
    #[arg(value_name = "CODE|FILE")]
    pub code: String,
    /// Explain this vehicle's guidance decisions in a flight of FILE.
    #[arg(long, value_name = "NAME")]
    pub vehicle: Option<String>,
    /// Only the decision in force at this time (e.g. `600`, `600 s`, `10 min`).
    #[arg(long, value_name = "T", value_parser = decisions::parse_time, conflicts_with_all = ["from", "to"])]
    pub at: Option<f64>,
    /// Only the decisions at or after this time.
    #[arg(long, value_name = "A", value_parser = decisions::parse_time)]
    pub from: Option<f64>,
    /// Only the decisions at or before this time.
    #[arg(long, value_name = "B", value_parser = decisions::parse_time)]
    pub to: Option<f64>,
    /// Output form of the decisions.
    #[arg(long, value_enum, default_value_t = ExplainFormat::Text)]
    pub format: ExplainFormat,
    /// Explain run K of the spec's Monte Carlo campaign (its draws and its seed).
    #[arg(long, value_name = "K")]
    pub run_index: Option<u64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExplainFormat {
    Text,
    Json,
}

pub fn run(args: ExplainArgs) -> ExitCode {
    if let Some(vehicle) = &args.vehicle {
        return explain_vehicle(&args, vehicle);
    }
    if args.at.is_some() || args.from.is_some() || args.to.is_some() || args.run_index.is_some() {
        eprintln!(
            "error: `--at`, `--from`, `--to` and `--run-index` explain a vehicle's decisions: add `--vehicle NAME` (and give a .mission file)"
        );
        return Exit::Spec.into();
    }
    match Code::from_code(&args.code) {
        Some(code) => {
            let body: Vec<&str> = code
                .doc()
                .lines()
                .map(|l| l.strip_prefix(' ').unwrap_or(l))
                .collect();
            let text = format!("# {code}: {}\n\n{}\n", code.summary(), body.join("\n"));
            super::print_stdout(&text).into()
        }
        None if sortie_checker::codes::explain(&args.code).is_some() => {
            let doc = sortie_checker::codes::explain(&args.code).unwrap_or_default();
            super::print_stdout(&doc).into()
        }
        None => {
            eprintln!(
                "error: unknown code `{}` (compile codes look like E0202, see docs/diagnostics.md; property codes like P0004, see docs/properties.md; to explain a flight: sortie explain FILE --vehicle NAME)",
                args.code
            );
            Exit::Spec.into()
        }
    }
}

fn explain_vehicle(args: &ExplainArgs, vehicle: &str) -> ExitCode {
    let (_, plan) = match crate::montecarlo::load_run(&args.code, args.run_index) {
        Ok(ok) => ok,
        Err(code) => return code,
    };
    if !plan.vehicles.iter().any(|v| v.name == vehicle) {
        return decisions::unknown_vehicle(&plan, vehicle).into();
    }
    let sel = match (args.at, args.from, args.to) {
        (Some(t), _, _) => Select::At(t),
        (None, None, None) => Select::All,
        (None, a, b) => Select::Between(a.unwrap_or(f64::NEG_INFINITY), b.unwrap_or(f64::INFINITY)),
    };
    let flight = match crate::run::fly(&plan) {
        Ok(f) => f,
        Err(code) => return code.into(),
    };
    let Some(traj) = flight.trajectories.iter().find(|t| t.entity == vehicle) else {
        return decisions::unknown_vehicle(&plan, vehicle).into();
    };
    let e = match decisions::explain(&plan, traj, sel) {
        Ok(e) => e,
        Err(msg) => {
            eprintln!("error: {msg}");
            return Exit::Io.into();
        }
    };
    let text = match args.format {
        ExplainFormat::Text => decisions::text(&e),
        ExplainFormat::Json => match serde_json::to_string_pretty(&e) {
            Ok(mut s) => {
                s.push('\n');
                s
            }
            Err(err) => {
                eprintln!("error: internal: cannot serialise the explanation: {err}");
                return Exit::Io.into();
            }
        },
    };
    super::print_stdout(&text).into()
}
