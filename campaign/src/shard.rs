//! Campaigns across machines (issue 11): `--shard K/N` flies a stable share of a sweep's or a
//! Monte Carlo check's runs and writes a *part*; `sortie merge OUT PARTS...` combines the parts
//! of one campaign into exactly the bytes the single-machine run writes.
//!
//! Shard K of N flies the runs r with r mod N = K − 1: a share that depends only on (K, N) and
//! the run count, so every machine of a job array can compute its own. A part is JSON: the
//! whole job (the spec's source, the command's options), the shard, and one record per run,
//! lossless (floats round-trip exactly; a Monte Carlo score is kept as its bits, since it may
//! be NaN). Merging checks that every part is of the same job and that the shards 1..N are
//! there once each, sorts the records by run, and renders them as the single-machine command
//! does, so probabilistic verdicts are recomputed from the merged counts.

use serde::{Deserialize, Serialize};

use crate::mc::{self, RunOutcome};
use crate::sweep::{self, Format, Per, RunRecord, Sweep};

/// Shard K of N (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub k: u64,
    pub n: u64,
}

impl Shard {
    /// `K/N` with 1 ≤ K ≤ N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}`: expected K/N, e.g. `--shard 2/8`"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: K is not a whole number"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: N is not a whole number"))?;
        if n == 0 {
            return Err(format!("`{s}`: N must be at least 1"));
        }
        if k == 0 || k > n {
            return Err(format!(
                "`{s}`: shard K of N needs 1 <= K <= N (here K = {k}, N = {n})"
            ));
        }
        Ok(Shard { k, n })
    }

    /// This shard's runs among `0..total`.
    pub fn runs(&self, total: u64) -> Vec<u64> {
        (self.k - 1..total).step_by(self.n as usize).collect()
    }
}

/// What was run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Job {
    Sweep {
        sweep: Sweep,
        format: Format,
        per: Per,
    },
    MonteCarlo {
        file: String,
        source: String,
        runs: u64,
        /// `text` or `json`.
        format: String,
    },
}

/// A Monte Carlo run's outcome, lossless.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutcomeRecord {
    pub run: u64,
    pub seed: u64,
    pub success: Vec<bool>,
    /// `f64::to_bits` of each score (NaN when a verdict has no margin).
    pub score_bits: Vec<u64>,
    pub broken: Vec<String>,
}

impl From<&RunOutcome> for OutcomeRecord {
    fn from(o: &RunOutcome) -> Self {
        OutcomeRecord {
            run: o.run,
            seed: o.seed,
            success: o.success.clone(),
            score_bits: o.score.iter().map(|s| s.to_bits()).collect(),
            broken: o.broken.clone(),
        }
    }
}

impl From<&OutcomeRecord> for RunOutcome {
    fn from(o: &OutcomeRecord) -> Self {
        RunOutcome {
            run: o.run,
            seed: o.seed,
            success: o.success.clone(),
            score: o.score_bits.iter().map(|b| f64::from_bits(*b)).collect(),
            broken: o.broken.clone(),
        }
    }
}

/// The records of a part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Records {
    Sweep(Vec<RunRecord>),
    MonteCarlo(Vec<OutcomeRecord>),
}

/// One shard's output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// Format version (1).
    pub sortie_part: u32,
    pub shard: Shard,
    pub total_runs: u64,
    pub job: Job,
    pub records: Records,
}

impl Part {
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string(self).expect("a part serialises");
        s.push('\n');
        s
    }
}

/// The merged output.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The bytes the single-machine command writes.
    pub output: String,
    /// For a Monte Carlo check: whether it passed (the exit code); `None` for a sweep.
    pub passed: Option<bool>,
}

/// Why parts cannot be merged: the reason, naming the part.
fn differs(a: &Job, b: &Job) -> Option<String> {
    match (a, b) {
        (Job::Sweep { .. }, Job::MonteCarlo { .. })
        | (Job::MonteCarlo { .. }, Job::Sweep { .. }) => {
            Some("one is a sweep, the other a Monte Carlo check".into())
        }
        (
            Job::Sweep {
                sweep: x,
                format: fx,
                per: px,
            },
            Job::Sweep {
                sweep: y,
                format: fy,
                per: py,
            },
        ) => {
            if x.file != y.file {
                Some(format!("the spec differs: `{}` vs `{}`", x.file, y.file))
            } else if x.source != y.source {
                Some(format!(
                    "the spec `{}` was changed between the runs (its text differs)",
                    x.file
                ))
            } else if x.sets != y.sets {
                let show = |s: &Sweep| {
                    s.sets
                        .iter()
                        .map(|t| format!("--set {}={}", t.path, t.values.join(",")))
                        .collect::<Vec<_>>()
                        .join(" ")
                };
                Some(format!(
                    "the --set values differ: `{}` vs `{}`",
                    show(x),
                    show(y)
                ))
            } else if x.seeds != y.seeds {
                Some(format!("--seeds differs: {} vs {}", x.seeds, y.seeds))
            } else if fx != fy || px != py {
                Some(format!(
                    "the output format differs: {fx:?}/{px:?} vs {fy:?}/{py:?}"
                ))
            } else {
                None
            }
        }
        (
            Job::MonteCarlo {
                file: fa,
                source: sa,
                runs: ra,
                format: ta,
            },
            Job::MonteCarlo {
                file: fb,
                source: sb,
                runs: rb,
                format: tb,
            },
        ) => {
            if fa != fb {
                Some(format!("the spec differs: `{fa}` vs `{fb}`"))
            } else if sa != sb {
                Some(format!(
                    "the spec `{fa}` was changed between the runs (its text differs)"
                ))
            } else if ra != rb {
                Some(format!("--runs differs: {ra} vs {rb}"))
            } else if ta != tb {
                Some(format!("the output format differs: {ta} vs {tb}"))
            } else {
                None
            }
        }
    }
}

/// Merge parts (named for messages) into the single-machine output.
pub fn merge(parts: &[(String, String)]) -> Result<Merged, String> {
    if parts.is_empty() {
        return Err("no parts to merge".into());
    }
    let mut parsed: Vec<(String, Part)> = Vec::new();
    for (name, text) in parts {
        let p: Part = serde_json::from_str(text)
            .map_err(|e| format!("`{name}` is not a part written by `--shard` ({e})"))?;
        if p.sortie_part != 1 {
            return Err(format!(
                "`{name}`: part format {} (this sortie reads 1)",
                p.sortie_part
            ));
        }
        parsed.push((name.clone(), p));
    }
    let (first_name, first) = &parsed[0];
    for (name, p) in &parsed[1..] {
        if let Some(why) = differs(&first.job, &p.job) {
            return Err(format!(
                "`{name}` is not a part of the same campaign as `{first_name}`: {why}"
            ));
        }
        if p.shard.n != first.shard.n {
            return Err(format!(
                "`{name}` is shard {}/{} but `{first_name}` is shard {}/{}: the parts were split differently",
                p.shard.k, p.shard.n, first.shard.k, first.shard.n
            ));
        }
        if p.total_runs != first.total_runs {
            return Err(format!(
                "`{name}` counts {} runs, `{first_name}` {}",
                p.total_runs, first.total_runs
            ));
        }
    }
    let n = first.shard.n;
    let mut seen: Vec<Option<&str>> = vec![None; n as usize];
    for (name, p) in &parsed {
        let slot = &mut seen[(p.shard.k - 1) as usize];
        if let Some(other) = slot {
            return Err(format!(
                "shard {}/{n} is given twice: `{other}` and `{name}`",
                p.shard.k
            ));
        }
        *slot = Some(name);
    }
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| format!("{}/{n}", k + 1))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "missing shard{} {}",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", ")
        ));
    }
    let total = first.total_runs;
    // Each part must hold exactly its shard's runs.
    for (name, p) in &parsed {
        let want = p.shard.runs(total);
        let got: Vec<u64> = match &p.records {
            Records::Sweep(rs) => rs.iter().map(|r| r.run).collect(),
            Records::MonteCarlo(rs) => rs.iter().map(|r| r.run).collect(),
        };
        if got != want {
            return Err(format!(
                "`{name}` does not hold the runs of shard {}/{n} ({} records, {} expected)",
                p.shard.k,
                got.len(),
                want.len()
            ));
        }
    }
    match &first.job {
        Job::Sweep { sweep, format, per } => {
            let mut runs: Vec<RunRecord> = parsed
                .iter()
                .flat_map(|(_, p)| match &p.records {
                    Records::Sweep(rs) => rs.clone(),
                    Records::MonteCarlo(_) => Vec::new(),
                })
                .collect();
            runs.sort_by_key(|r| r.run);
            if runs.len() as u64 != total {
                return Err("the parts' records are not of a sweep".into());
            }
            Ok(Merged {
                output: sweep::render(sweep, &runs, *format, *per),
                passed: None,
            })
        }
        Job::MonteCarlo {
            file,
            source,
            format,
            ..
        } => {
            let mut outcomes: Vec<RunOutcome> = parsed
                .iter()
                .flat_map(|(_, p)| match &p.records {
                    Records::MonteCarlo(rs) => rs.iter().map(RunOutcome::from).collect(),
                    Records::Sweep(_) => Vec::new(),
                })
                .collect();
            outcomes.sort_by_key(|o| o.run);
            if outcomes.len() as u64 != total {
                return Err("the parts' records are not of a Monte Carlo check".into());
            }
            let compiled = sortie_compiler::compile(source);
            let Some(plan) = compiled.plan else {
                return Err(format!("the spec `{file}` in the parts does not compile"));
            };
            let c = mc::summarise(&plan, &outcomes, plan.uncertainty.confidence, "fixed");
            let output = if format == "json" {
                mc::render_json(&c)
            } else {
                mc::render_text(&c, file)
            };
            Ok(Merged {
                output,
                passed: Some(c.passed()),
            })
        }
    }
}
