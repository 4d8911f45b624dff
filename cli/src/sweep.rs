//! `sortie sweep FILE --set PATH=V1,V2,... [--set ...] [--seeds N] [-j THREADS]
//! [--format table|csv|json] [--per run|point] [-o OUT] [--plot METRIC] [--shard K/N]`:
//! a parameter sweep by `sortie_campaign::sweep` (issue 11).
//!
//! Exit codes: 0 the sweep was flown (a sweep reports, it does not judge: failing runs are in
//! the table); 2 a bad spec, path, value or option (the diagnostic is at the argument); 3 an
//! I/O failure or a run the engine cannot fly.

use sortie_campaign::shard::{Job, Part, Records, Shard};
use sortie_campaign::sweep::{self, Format, Per, Sweep, SweepError};
use sortie_compiler::Exit;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The .mission file.
    #[arg(value_name = "FILE")]
    pub file: String,
    /// A parameter and its values, by the spec's own names: `map.fr=0.005/km^2,0.01/km^2`,
    /// `uav.hawk.speed.max=40m/s,50m/s`, `seed=1,2,3`. Repeat for a cartesian product.
    #[arg(long = "set", value_name = "PATH=V1,V2,...", required = true)]
    pub sets: Vec<String>,
    /// Seeds per point: the point's seed s, s + 1, …, s + N − 1.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seeds: u64,
    /// Threads (default: all cores). The output is the same bytes for any count.
    #[arg(short = 'j', long = "jobs", value_name = "THREADS")]
    pub jobs: Option<usize>,
    #[arg(long, value_enum, default_value_t = SweepFormat::Table)]
    pub format: SweepFormat,
    /// CSV: one row per run (default) or per point.
    #[arg(long, value_enum, default_value_t = SweepPer::Run)]
    pub per: SweepPer,
    /// Write the output here instead of stdout.
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    pub out: Option<String>,
    /// Also write an SVG of this metric (`pass`, `alpha.exposure`, `clear.margin`, …) against
    /// the first `--set` parameter, to `--plot-out`.
    #[arg(long, value_name = "METRIC")]
    pub plot: Option<String>,
    /// Where `--plot` writes (default `sweep.svg`).
    #[arg(long, value_name = "FILE", default_value = "sweep.svg")]
    pub plot_out: String,
    /// Fly only shard K of N (runs r with r mod N = K − 1) and write a part for `sortie merge`.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
}

pub fn parse_shard(s: &str) -> Result<Shard, String> {
    Shard::parse(s)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepFormat {
    Table,
    Csv,
    Json,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepPer {
    Run,
    Point,
}

/// A thread pool of `jobs` threads (None: the global pool).
pub fn pool(jobs: Option<usize>) -> Result<Option<rayon::ThreadPool>, Exit> {
    match jobs {
        Some(0) => {
            eprintln!("error: `-j 0`: at least one thread");
            Err(Exit::Spec)
        }
        Some(j) => match rayon::ThreadPoolBuilder::new().num_threads(j).build() {
            Ok(p) => Ok(Some(p)),
            Err(e) => {
                eprintln!("error: cannot start {j} threads: {e}");
                Err(Exit::Io)
            }
        },
        None => Ok(None),
    }
}

/// Write `text` to `out` (atomically: a temporary file renamed) or stdout.
pub fn write_out(out: Option<&str>, text: &str) -> Exit {
    match out {
        None | Some("-") => crate::print_stdout(text),
        Some(path) => crate::falsify::write_file(std::path::Path::new(path), text),
    }
}

/// The bar of `sortie sweep` (kept here under its old name for callers of `sweep::Progress`).
pub use crate::progress::Progress;

pub fn run(args: SweepArgs) -> ExitCode {
    sweep_main(args).into()
}

fn sweep_main(args: SweepArgs) -> Exit {
    if args.seeds == 0 {
        eprintln!("error: `--seeds 0`: at least one seed");
        return Exit::Spec;
    }
    let (source, _plan) = match sortie_compiler::load_and_compile_exit(&args.file) {
        Ok(ok) => ok,
        Err(e) => return e,
    };
    let sets = match sweep::resolve(&source.text, &args.sets) {
        Ok(s) => s,
        Err(diags) => {
            for d in diags {
                sortie_compiler::render_to_stderr(
                    std::slice::from_ref(&d.diagnostic),
                    "command line",
                    &d.arg,
                );
            }
            return Exit::Spec;
        }
    };
    if args.seeds > 1 && sets.iter().any(|s| s.path == "seed") {
        eprintln!(
            "error: `--set seed=…` and `--seeds {}` both choose the seeds; give one",
            args.seeds
        );
        return Exit::Spec;
    }
    let sw = Sweep {
        file: source.name.clone(),
        source: source.text.clone(),
        sets,
        seeds: args.seeds,
    };
    let format = match args.format {
        SweepFormat::Table => Format::Table,
        SweepFormat::Csv => Format::Csv,
        SweepFormat::Json => Format::Json,
    };
    let per = match args.per {
        SweepPer::Run => Per::Run,
        SweepPer::Point => Per::Point,
    };
    let pool = match pool(args.jobs) {
        Ok(p) => p,
        Err(e) => return e,
    };
    let golden_dir = std::path::Path::new(&args.file)
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default();
    let total = sw.runs();
    let runs: Vec<u64> = match args.shard {
        Some(s) => s.runs(total),
        None => (0..total).collect(),
    };
    let progress = Progress::bar(runs.len() as u64, "runs");
    let job = || -> Result<Vec<sweep::RunRecord>, SweepError> {
        let plans = sweep::compile_points(&sw)?;
        sweep::fly_runs(&sw, &plans, &runs, &golden_dir, &|| progress.tick())
    };
    let flown = match &pool {
        Some(p) => p.install(job),
        None => job(),
    };
    progress.finish();
    let records = match flown {
        Ok(r) => r,
        Err(SweepError::Point {
            point,
            source: text,
            diagnostics,
        }) => {
            let values: Vec<String> = sw
                .sets
                .iter()
                .zip(sw.values(point))
                .map(|(s, v)| format!("{}={v}", s.path))
                .collect();
            eprintln!(
                "error: {}: point {point} ({}) is not a valid mission:",
                sw.file,
                values.join(", ")
            );
            sortie_compiler::render_to_stderr(&diagnostics, &sw.file, &text);
            return Exit::Spec;
        }
        Err(SweepError::Fly { run, message }) => {
            eprintln!("error: {}: cannot fly run {run}: {message}", sw.file);
            return Exit::Io;
        }
    };
    if let Some(shard) = args.shard {
        let part = Part {
            sortie_part: 1,
            shard,
            total_runs: total,
            job: Job::Sweep {
                sweep: sw,
                format,
                per,
            },
            records: Records::Sweep(records),
        };
        if args.plot.is_some() {
            eprintln!("note: `--plot` is drawn by `sortie merge`'s output, not by a shard");
        }
        return write_out(args.out.as_deref(), &part.to_json());
    }
    let mut worst = Exit::Ok;
    if let Some(metric) = &args.plot {
        match sweep::plot(&sw, &records, metric) {
            Ok(svg) => worst = worst.max(write_out(Some(&args.plot_out), &svg)),
            Err(e) => {
                eprintln!("error: {e}");
                return Exit::Spec;
            }
        }
    }
    worst.max(write_out(
        args.out.as_deref(),
        &sweep::render(&sw, &records, format, per),
    ))
}
