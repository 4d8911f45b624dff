//! `sortie merge OUT PARTS...`: combine the parts that `sortie sweep … --shard K/N` and
//! `sortie check … --runs N --shard K/N` wrote into exactly the bytes the single-machine
//! command writes (`sortie_campaign::shard`, issue 11). `OUT` `-` is stdout.
//!
//! Exit codes: as the merged command (a Monte Carlo check: 0 PASS, 1 FAIL or INCONCLUSIVE; a
//! sweep: 0); 2 parts that do not make one campaign (of different sweeps, a shard missing or
//! twice), with the reason; 3 a part that cannot be read.

use sortie_compiler::Exit;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Where to write the merged output (`-`: stdout).
    #[arg(value_name = "OUT")]
    pub out: String,
    /// The parts, one per shard, in any order.
    #[arg(value_name = "PARTS", required = true)]
    pub parts: Vec<String>,
}

pub fn run(args: MergeArgs) -> ExitCode {
    let mut parts = Vec::new();
    for p in &args.parts {
        if *p == args.out {
            eprintln!("error: `{p}` is both the output and a part; it would be overwritten");
            return Exit::Spec.into();
        }
        match std::fs::read_to_string(p) {
            Ok(t) => parts.push((p.clone(), t)),
            Err(e) => {
                eprintln!("error: cannot read {p}: {e}");
                return Exit::Io.into();
            }
        }
    }
    match sortie_campaign::shard::merge(&parts) {
        Ok(m) => {
            let w = crate::sweep::write_out(Some(&args.out), &m.output);
            let verdict = match m.passed {
                Some(false) => Exit::Violation,
                _ => Exit::Ok,
            };
            w.max(verdict).into()
        }
        Err(e) => {
            eprintln!("error: cannot merge: {e}");
            Exit::Spec.into()
        }
    }
}
