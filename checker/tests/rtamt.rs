//! Cross-check with a peer tool: RTAMT (pip package `rtamt`, discrete-time offline monitor,
//! driven by the test-only script `tests/rtamt/cross.py`) on generated rules and signals.
//!
//! Cases: a fixed pseudo-random corpus of 400 formula trees (depth ≤ 3) over three signals
//! that are linear between samples — `x(a)`, `y(b)`, `speed(a)` — sampled once a second on
//! [0, 40 s], with every operator (not, and, or, implies, always, eventually, until,
//! historically, once, since) and whole-second windows `[a, b]`, 0 ≤ a ≤ 2, 1 ≤ b − a ≤ 3,
//! judged at t = 20 s (every window of every depth stays inside the trace).
//!
//! What must agree, exactly:
//! * Discrete time: RTAMT's robustness at the sample 20 equals Sortie's sample-instant
//!   semantics (`sortie_checker::stl::evaluate`) there, to 1e-9, for every formula. One
//!   difference of definition is translated, not hidden: RTAMT's discrete `φ until ψ` asks φ
//!   on `[t, t')` (strict), Sortie's on `[t, t']` — the same in dense time (φ is continuous),
//!   not at samples — so Sortie's `φ until ψ` is written `φ until (ψ and φ)` for RTAMT (equal
//!   by definition), and `since` likewise.
//! * Dense time (the checker's verdicts, `check_rule` on `always [20 s, 20 s] φ`): the dense
//!   robustness is an extremum over a superset of the instants the discrete one sees, and at
//!   the samples Boolean operators on atoms agree. So, with `B` a Boolean combination of
//!   atoms (exact at the samples):
//!   - built from `B` with only `always` / `historically` / `and` above it: dense ≤ discrete;
//!     with only `eventually` / `once` / `or`: dense ≥ discrete;
//!   - when moreover every `B` under a min-type operator is a conjunction of atoms (a
//!     max-type one: a disjunction), the extremum of a min (max) of lines between samples is
//!     at a sample, so dense = discrete;
//!   - nothing is claimed for formulas mixing min- and max-type operators above atoms, or with
//!     `until` / `since` (there the dense value may be on either side).
//!
//! Needs `python3` with `rtamt` (`.ci/run` installs it). Without them the test fails when `CI`
//! is set and says it skipped otherwise.

mod common;

use sortie_checker::{Outcome, check_rule, stl};
use sortie_engine::plan::*;
use sortie_engine::trajectory::{EntityKind, Trajectory};
use std::path::Path;
use std::process::Command;

const N: usize = 41;
const AT: usize = 20;
const CASES: usize = 400;

struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

/// The signals: `xa`, `yb` (m) and `sp` (m/s) at t = 0, 1, …, 40 s.
struct Signals {
    xa: Vec<f64>,
    yb: Vec<f64>,
    sp: Vec<f64>,
}

fn signals(r: &mut Lcg) -> Signals {
    let mut walk = |lo: f64, hi: f64, step: f64| {
        let mut v = lo + (hi - lo) * r.next();
        (0..N)
            .map(|_| {
                let now = v;
                v = (v + step * (2.0 * r.next() - 1.0)).clamp(lo, hi);
                now
            })
            .collect::<Vec<f64>>()
    };
    Signals {
        xa: walk(-100.0, 100.0, 40.0),
        yb: walk(-100.0, 100.0, 40.0),
        sp: walk(10.0, 40.0, 8.0),
    }
}

fn atom(r: &mut Lcg) -> Formula {
    let (lhs, unit, c) = match r.below(3) {
        0 => (Signal::X("a".into()), Unit::Metre, -80.0 + 160.0 * r.next()),
        1 => (Signal::Y("b".into()), Unit::Metre, -80.0 + 160.0 * r.next()),
        _ => (
            Signal::Speed("a".into()),
            Unit::MetrePerSecond,
            15.0 + 20.0 * r.next(),
        ),
    };
    let op = [CmpOp::Lt, CmpOp::Le, CmpOp::Gt, CmpOp::Ge][r.below(4)];
    Formula::Compare {
        lhs,
        op,
        rhs: Signal::Const(c),
        unit,
    }
}

fn formula(r: &mut Lcg, depth: usize) -> Formula {
    if depth == 0 || r.below(4) == 0 {
        return atom(r);
    }
    let bx = Box::new;
    let a = r.below(3) as f64;
    let window = Some(Window {
        start_s: a,
        end_s: a + 1.0 + r.below(3) as f64,
    });
    let d = depth - 1;
    match r.below(10) {
        0 => Formula::Not(bx(formula(r, d))),
        1 => Formula::And(bx(formula(r, d)), bx(formula(r, d))),
        2 => Formula::Or(bx(formula(r, d)), bx(formula(r, d))),
        3 => Formula::Implies(bx(formula(r, d)), bx(formula(r, d))),
        4 => Formula::Always {
            window,
            body: bx(formula(r, d)),
        },
        5 => Formula::Eventually {
            window,
            body: bx(formula(r, d)),
        },
        6 => Formula::Historically {
            window,
            body: bx(formula(r, d)),
        },
        7 => Formula::Once {
            window,
            body: bx(formula(r, d)),
        },
        8 => Formula::Until {
            window,
            lhs: bx(formula(r, d)),
            rhs: bx(formula(r, d)),
        },
        _ => Formula::Since {
            window,
            lhs: bx(formula(r, d)),
            rhs: bx(formula(r, d)),
        },
    }
}

/// RTAMT's concrete syntax.
fn rtamt(f: &Formula) -> String {
    let w = |w: &Option<Window>| {
        let w = w.unwrap();
        format!("[{},{}]", w.start_s, w.end_s)
    };
    match f {
        Formula::Compare { lhs, op, rhs, .. } => {
            let v = match lhs {
                Signal::X(_) => "xa",
                Signal::Y(_) => "yb",
                _ => "sp",
            };
            let Signal::Const(c) = rhs else {
                unreachable!()
            };
            let op = match op {
                CmpOp::Lt => "<",
                CmpOp::Le => "<=",
                CmpOp::Gt => ">",
                CmpOp::Ge => ">=",
            };
            format!("({v} {op} {c:?})")
        }
        Formula::Not(g) => format!("(not {})", rtamt(g)),
        Formula::And(a, b) => format!("({} and {})", rtamt(a), rtamt(b)),
        Formula::Or(a, b) => format!("({} or {})", rtamt(a), rtamt(b)),
        Formula::Implies(a, b) => format!("({} -> {})", rtamt(a), rtamt(b)),
        Formula::Always { window, body } => format!("(always{} {})", w(window), rtamt(body)),
        Formula::Eventually { window, body } => {
            format!("(eventually{} {})", w(window), rtamt(body))
        }
        Formula::Historically { window, body } => {
            format!("(historically{} {})", w(window), rtamt(body))
        }
        Formula::Once { window, body } => format!("(once{} {})", w(window), rtamt(body)),
        // RTAMT's discrete `until` / `since` are strict (φ on [t, t') / (t', t]), Sortie's
        // are not (φ on [t, t']); the same thing in dense time, not at samples. Sortie's
        // `φ until ψ` is RTAMT's `φ until (ψ and φ)`, exactly.
        Formula::Until { window, lhs, rhs } => {
            let (l, r) = (rtamt(lhs), rtamt(rhs));
            format!("({l} until{} ({r} and {l}))", w(window))
        }
        Formula::Since { window, lhs, rhs } => {
            let (l, r) = (rtamt(lhs), rtamt(rhs));
            format!("({l} since{} ({r} and {l}))", w(window))
        }
    }
}

/// Which ordering between the dense and the discrete robustness the formula guarantees.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Claim {
    Equal,
    DenseBelow,
    DenseAbove,
    None,
}

/// `Some(is_conjunction_or_atom, is_disjunction_or_atom)` for a Boolean combination of atoms.
fn boolean(f: &Formula) -> Option<(bool, bool)> {
    match f {
        Formula::Compare { .. } => Some((true, true)),
        Formula::Not(g) => boolean(g).map(|(c, d)| {
            let atom = matches!(**g, Formula::Compare { .. });
            (atom && c, atom && d)
        }),
        Formula::And(a, b) => {
            let (x, y) = (boolean(a)?, boolean(b)?);
            Some((x.0 && y.0, false))
        }
        Formula::Or(a, b) => {
            let (x, y) = (boolean(a)?, boolean(b)?);
            Some((false, x.1 && y.1))
        }
        Formula::Implies(a, b) => {
            let (x, y) = (boolean(a)?, boolean(b)?);
            let neg_atom = matches!(**a, Formula::Compare { .. });
            Some((false, neg_atom && y.1 && x.1))
        }
        _ => None,
    }
}

/// The claim for `f`: `min` says whether the operators above the Boolean layer are min-type.
fn claim(f: &Formula) -> Claim {
    fn walk(f: &Formula, min: bool, exact: &mut bool) -> bool {
        if let Some((conj, disj)) = boolean(f) {
            *exact &= if min { conj } else { disj };
            return true;
        }
        match f {
            Formula::And(a, b) if min => walk(a, min, exact) && walk(b, min, exact),
            Formula::Or(a, b) if !min => walk(a, min, exact) && walk(b, min, exact),
            Formula::Always { body, .. } | Formula::Historically { body, .. } if min => {
                walk(body, min, exact)
            }
            Formula::Eventually { body, .. } | Formula::Once { body, .. } if !min => {
                walk(body, min, exact)
            }
            _ => false,
        }
    }
    if boolean(f).is_some() {
        return Claim::Equal;
    }
    for (min, side) in [(true, Claim::DenseBelow), (false, Claim::DenseAbove)] {
        let mut exact = true;
        if walk(f, min, &mut exact) {
            return if exact { Claim::Equal } else { side };
        }
    }
    Claim::None
}

fn flight(s: &Signals) -> sortie_engine::trajectory::Flight {
    let mk = |name: &str, pos: &dyn Fn(usize) -> [f64; 2]| Trajectory {
        entity: name.into(),
        kind: EntityKind::Vehicle,
        samples: (0..N)
            .map(|k| {
                let mut smp = common::sample(k as f64, pos(k));
                smp.speed_mps = s.sp[k];
                smp
            })
            .collect(),
        decisions: Default::default(),
    };
    common::flight(vec![
        mk("a", &|k| [s.xa[k], 0.0]),
        mk("b", &|k| [0.0, s.yb[k]]),
    ])
}

/// RTAMT's robustness at sample `AT` of every case, or why it could not be had.
fn run_rtamt(cases: &[(Formula, Signals)]) -> Result<(Vec<Option<f64>>, String), String> {
    let dir = std::env::temp_dir().join(format!("sortie-rtamt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let corpus = serde_json::json!({
        "cases": cases.iter().map(|(f, s)| serde_json::json!({
            "spec": rtamt(f),
            "vars": {"xa": s.xa, "yb": s.yb, "sp": s.sp},
            "at": AT,
        })).collect::<Vec<_>>()
    });
    let (cin, cout) = (dir.join("corpus.json"), dir.join("out.json"));
    std::fs::write(&cin, corpus.to_string()).map_err(|e| e.to_string())?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/rtamt/cross.py");
    let out = Command::new("python3")
        .arg(&script)
        .arg(&cin)
        .arg(&cout)
        .output()
        .map_err(|e| format!("cannot run python3: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cross.py failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cout).map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
    std::fs::remove_dir_all(&dir).ok();
    let rho = v["rho"]
        .as_array()
        .ok_or("no rho")?
        .iter()
        .map(serde_json::Value::as_f64)
        .collect();
    Ok((rho, v["version"].as_str().unwrap_or("?").to_string()))
}

fn rtamt_available() -> bool {
    Command::new("python3")
        .args(["-c", "import rtamt"])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn rtamt_agrees_at_the_samples_and_bounds_the_dense_robustness() {
    if !rtamt_available() {
        assert!(
            std::env::var_os("CI").is_none(),
            "python3 with rtamt is missing (.ci/run installs it: pip install rtamt)"
        );
        eprintln!("skipped: python3 with rtamt is not installed (pip install rtamt)");
        return;
    }
    let mut r = Lcg(20261221);
    let cases: Vec<(Formula, Signals)> = (0..CASES)
        .map(|_| {
            let f = formula(&mut r, 3);
            (f, signals(&mut r))
        })
        .collect();
    let (peer, version) = run_rtamt(&cases).unwrap();
    let times: Vec<f64> = (0..N).map(|k| k as f64).collect();
    let plan = common::plan(vec![], vec![]);
    let mut counts = std::collections::BTreeMap::new();
    for (i, ((f, s), want)) in cases.iter().zip(&peer).enumerate() {
        let want = want.unwrap_or_else(|| panic!("case {i}: RTAMT gave no value for {}", rtamt(f)));
        let mut sig = |x: &Signal| -> Result<Vec<f64>, String> {
            Ok(match x {
                Signal::X(_) => s.xa.clone(),
                Signal::Y(_) => s.yb.clone(),
                Signal::Speed(_) => s.sp.clone(),
                _ => unreachable!(),
            })
        };
        let discrete = stl::evaluate(f, &times, &mut sig).unwrap().rho[AT];
        assert!(
            (discrete - want).abs() <= 1e-9 * want.abs().max(1.0),
            "case {i}: sortie's sample-instant robustness {discrete}, RTAMT {version} {want}: {}",
            rtamt(f)
        );
        let at20 = Formula::Always {
            window: Some(Window {
                start_s: AT as f64,
                end_s: AT as f64,
            }),
            body: Box::new(f.clone()),
        };
        let v = check_rule(&plan, &flight(s), &common::rule("r", at20, 1));
        assert!(
            matches!(v.outcome, Outcome::Pass | Outcome::Fail),
            "case {i}: {v:?}"
        );
        let dense = v.margin.unwrap();
        let tol = 1e-9 * want.abs().max(1.0);
        let c = claim(f);
        let ok = match c {
            Claim::Equal => (dense - want).abs() <= tol,
            Claim::DenseBelow => dense <= want + tol,
            Claim::DenseAbove => dense >= want - tol,
            Claim::None => true,
        };
        assert!(
            ok,
            "case {i}: dense {dense}, discrete {want}, claim {c:?}: {}",
            rtamt(f)
        );
        *counts.entry(format!("{c:?}")).or_insert(0usize) += 1;
    }
    println!(
        "rtamt {version}: {CASES} cases agree at the samples; dense claims checked: {counts:?}"
    );
}
