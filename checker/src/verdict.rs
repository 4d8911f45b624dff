//! What a check produces: a [`Report`] of [`Verdict`]s, each with its [`Witness`], and the run
//! [`Manifest`] every rendered output carries.

use serde::{Deserialize, Serialize};
use sortie_engine::plan::SourceLoc;

/// The checker's version, quoted in every manifest.
pub const SORTIE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Pass, fail, or could not be decided (missing data, unreadable golden file, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Pass,
    Fail,
    /// The check could not be evaluated; counts as not holding.
    Error,
    /// The certified interval of the robustness contains 0 or could not be narrowed to the
    /// documented tolerance within the refinement budget; counts as not holding.
    Inconclusive,
    /// A rule whose window holds no flight of its vehicles (and the rule does not say
    /// `vacuous ok`); counts as not holding.
    NotEvaluable,
    /// A signal the rule reads is NaN or infinite somewhere in its window; a failure of its own
    /// kind, never a pass.
    NotFinite,
}

impl Outcome {
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Pass => "pass",
            Outcome::Fail => "fail",
            Outcome::Error => "error",
            Outcome::Inconclusive => "inconclusive",
            Outcome::NotEvaluable => "not_evaluable",
            Outcome::NotFinite => "not_finite",
        }
    }
}

/// Who, where and why at the decisive instant.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Witness {
    /// The vehicles (or entities) involved, e.g. both members of a separation pair.
    pub vehicles: Vec<String>,
    /// Time of the witness instant, s.
    pub t_s: Option<f64>,
    /// Position of the (first) vehicle at that instant, m.
    pub position_m: Option<[f64; 2]>,
    /// The threat term (or hard zone) that dominated, where one did.
    pub threat: Option<String>,
}

/// Another place in the spec that explains a verdict (e.g. the binding waypoint window).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Related {
    pub message: String,
    pub loc: Option<SourceLoc>,
}

/// The verdict on one rule or one built-in property check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// Rule name, or the property's name (`separation`, `golden`, …).
    pub name: String,
    /// `rule`, or the property (`no_incursion`, `separation`, `reachability`, `normalisation`,
    /// `golden`).
    pub kind: String,
    /// Stable diagnostic code (P0xxx), see `docs/properties.md`.
    pub code: String,
    pub outcome: Outcome,
    /// Robustness: positive = holds with that margin, negative = violated by that much, in `unit`.
    pub margin: Option<f64>,
    /// Unit of `margin`: `m`, `s`, `m/s`, `rad`, `/km^2`, `/km^2*s`, `1`.
    pub unit: String,
    /// Where the margin is unbounded (a vacuous pass), that in words; `margin` is then absent.
    /// Margins are always finite numbers otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin_unbounded: Option<String>,
    /// The certified interval `[lower, upper]` of the robustness when it is not exact (a rule
    /// reading distances between samples, PTEM, non-linear expressions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin_bounds: Option<[f64; 2]>,
    /// The tolerance the interval was refined to (in `unit`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// The refinement budget, in words.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<String>,
    pub first_violation_s: Option<f64>,
    /// The instant of the smallest margin.
    pub worst_s: Option<f64>,
    pub witness: Option<Witness>,
    /// One sentence a person reads.
    pub message: String,
    /// The rule or check in the `.mission` file.
    pub loc: Option<SourceLoc>,
    pub related: Vec<Related>,
}

impl Verdict {
    /// Whether this verdict lets CI pass.
    pub fn holds(&self) -> bool {
        self.outcome == Outcome::Pass
    }

    pub(crate) fn new(name: &str, kind: &str, code: &str, loc: Option<SourceLoc>) -> Self {
        Verdict {
            name: name.to_string(),
            kind: kind.to_string(),
            code: code.to_string(),
            outcome: Outcome::Pass,
            margin: None,
            margin_unbounded: None,
            margin_bounds: None,
            tolerance: None,
            budget: None,
            unit: String::new(),
            first_violation_s: None,
            worst_s: None,
            witness: None,
            message: String::new(),
            loc,
            related: Vec::new(),
        }
    }

    pub(crate) fn error(
        name: &str,
        kind: &str,
        code: &str,
        loc: Option<SourceLoc>,
        message: String,
    ) -> Self {
        let mut v = Verdict::new(name, kind, code, loc);
        v.outcome = Outcome::Error;
        v.message = message;
        v
    }

    /// The verdict when the engine could not fly the spec ([`crate::codes::NOT_FLOWN`]): an
    /// error of kind `flight`, so the report does not hold and CI fails. `reason` is the engine's
    /// message.
    /// A compile diagnostic of a spec that did not compile, so that JSON, JUnit and SARIF carry
    /// every one of them at its line and column (kind `compile`, the diagnostic's code). An
    /// error does not hold; a warning holds (it never fails a file alone) and is still written,
    /// as a SARIF result of level `warning`.
    pub fn compile(
        code: &str,
        is_error: bool,
        message: String,
        loc: Option<SourceLoc>,
        related: Vec<Related>,
    ) -> Verdict {
        let mut v = Verdict::new(&format!("compile {code}"), "compile", code, loc);
        v.outcome = if is_error {
            Outcome::Error
        } else {
            Outcome::Pass
        };
        v.message = message;
        v.related = related;
        v
    }

    pub fn not_flown(reason: &str) -> Verdict {
        Verdict::error(
            "flight",
            "flight",
            crate::codes::NOT_FLOWN,
            None,
            format!("not flown: {reason}"),
        )
    }

    /// Set outcome from the margin's sign: a margin of exactly 0 holds for `>=`-style
    /// properties; callers with strict properties decide before calling this.
    pub(crate) fn with_margin(mut self, margin: f64, unit: &str) -> Self {
        self.margin = Some(margin);
        self.unit = unit.to_string();
        self.outcome = if margin >= 0.0 {
            Outcome::Pass
        } else {
            Outcome::Fail
        };
        self.sanitize();
        self
    }

    /// Keep non-finite numbers out of every output: a NaN margin is a failure of its own kind
    /// (never a pass); an infinite one is dropped from `margin` and said in words in
    /// `margin_unbounded`.
    pub fn sanitize(&mut self) {
        if let Some(m) = self.margin
            && !m.is_finite()
        {
            self.margin = None;
            if m.is_nan() {
                self.outcome = Outcome::NotFinite;
                self.margin_unbounded = Some("not a number".into());
            } else {
                self.margin_unbounded = Some(if m > 0.0 {
                    "+inf: unbounded above".into()
                } else {
                    "-inf: unbounded below".into()
                });
            }
        }
        if let Some([a, b]) = self.margin_bounds
            && !(a.is_finite() && b.is_finite())
        {
            self.margin_bounds = None;
        }
        for t in [
            &mut self.first_violation_s,
            &mut self.worst_s,
            &mut self.tolerance,
        ] {
            if t.is_some_and(|x| !x.is_finite()) {
                *t = None;
            }
        }
    }
}

/// Everything checked for one mission run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub mission: String,
    pub seed: u64,
    pub verdicts: Vec<Verdict>,
}

impl Report {
    /// True when every rule and property holds (the CLI's exit code 0).
    pub fn all_hold(&self) -> bool {
        self.verdicts.iter().all(Verdict::holds)
    }
    /// The verdicts that do not hold.
    pub fn failures(&self) -> impl Iterator<Item = &Verdict> {
        self.verdicts.iter().filter(|v| !v.holds())
    }
}

/// One checked `.mission` file, as the renderers take it.
#[derive(Debug, Clone)]
pub struct CheckedFile<'a> {
    /// The path as the user gave it (quoted verbatim in reports and SARIF).
    pub path: &'a str,
    /// The spec's bytes hash, see [`spec_hash`].
    pub spec_hash: String,
    pub report: &'a Report,
}

impl<'a> CheckedFile<'a> {
    /// From the spec's source bytes (hashed with [`spec_hash`]).
    pub fn from_source(path: &'a str, source: &[u8], report: &'a Report) -> Self {
        CheckedFile {
            path,
            spec_hash: spec_hash(source),
            report,
        }
    }
}

/// The run manifest every output carries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub sortie_version: String,
    pub specs: Vec<ManifestEntry>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestEntry {
    pub file: String,
    pub spec_hash: String,
    pub seed: u64,
}

impl Manifest {
    pub fn of(files: &[CheckedFile<'_>]) -> Self {
        Manifest {
            sortie_version: SORTIE_VERSION.to_string(),
            specs: files
                .iter()
                .map(|f| ManifestEntry {
                    file: f.path.to_string(),
                    spec_hash: f.spec_hash.clone(),
                    seed: f.report.seed,
                })
                .collect(),
        }
    }
}

/// Stable hash of a spec's bytes: FNV-1a 64, printed as `fnv1a64:` and 16 hex digits. Not
/// cryptographic — it identifies which spec text a report came from, nothing more.
pub fn spec_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        assert_eq!(spec_hash(b""), "fnv1a64:cbf29ce484222325");
        assert_eq!(spec_hash(b"a"), "fnv1a64:af63dc4c8601ec8c");
    }
}
