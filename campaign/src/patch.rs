//! Run instances without compiling again: where each uncertain value lands in the Plan, and
//! the range over which the compiler accepts it (issue 11, speed).
//!
//! Lowering the spec again for every run costs 3 × the flight and check. Instead, when a model
//! is built, each uncertain value is located in the compiled Plan by *differential lowering*:
//! the spec is lowered with the value set to other points of its support (the support's ends,
//! for a normal ±8.5 sd, which no draw from a 53-bit uniform passes, and two interior points),
//! and the Plans are compared leaf by leaf. The Plan fields that change are the value's
//! *locations*; each must be an exact affine function of the value as the compiler reads it
//! (`a·q + b` reproducing every probe bit for bit: in practice `a = 1, b = 0`), touched by no
//! other uncertain value, with the rest of the Plan unchanged in shape. A run then patches a
//! clone of the nominal Plan at those locations.
//!
//! The limits: the compiler accepts or refuses a value; the probes at the support's ends say
//! whether every draw is accepted (the compiler's limits on one number are intervals: inside
//! the area, within the speed limits, positive). When an end is refused, the accepted range is
//! found by bisection between the nominal value and that end, and a draw outside the verified
//! range is made the slow way (written into the spec and lowered again), so it is reported
//! with the compiler's own diagnostic and the run index. Limits that join two values (a
//! minimum below a maximum) are probed at the corners of the verified box; a refused corner
//! sends every run the slow way. So are values whose locations are not exact (a derived
//! field), and Plans that do not survive the JSON round trip the patch uses.
//!
//! Oracle: `campaign/tests/patch.rs` makes the same runs both ways and compares Plans.

use serde_json::Value as Json;
use sortie_plan::{Distribution, Plan};

use crate::draw::Drawn;

/// How a run's Plan is made.
#[derive(Debug, Clone)]
pub enum Instances {
    /// Patch the nominal Plan.
    Patch(Patcher),
    /// Write the draws into the spec and lower it again; the reason is for reports.
    Lower { reason: String },
}

/// One location of an uncertain value in the Plan's JSON form: `leaf = a·q + b`.
#[derive(Debug, Clone)]
pub struct Location {
    pub pointer: String,
    pub a: f64,
    pub b: f64,
}

/// The patch of one uncertain value.
#[derive(Debug, Clone)]
pub struct Slot {
    pub locations: Vec<Location>,
    /// The verified range of the compiled value `q` (both ends accepted by the compiler).
    pub lo: f64,
    pub hi: f64,
}

/// The nominal Plan as JSON and each value's slot.
#[derive(Debug, Clone)]
pub struct Patcher {
    pub nominal: Json,
    pub slots: Vec<Slot>,
}

impl Patcher {
    /// The Plan with the draws `xs` (one per uncertain value; `q(i, x)` the value the compiler
    /// reads for draw `x` of value `i`), or `None` when a draw lies outside its verified range
    /// (make that run the slow way).
    pub fn patch(&self, xs: &[Drawn], q: &dyn Fn(usize, Drawn) -> f64) -> Option<Plan> {
        if self
            .slots
            .iter()
            .zip(xs)
            .any(|(s, x)| !(s.lo <= x.value && x.value <= s.hi))
        {
            return None;
        }
        let mut j = self.nominal.clone();
        for (i, (s, x)) in self.slots.iter().zip(xs).enumerate() {
            let q = q(i, *x);
            for l in &s.locations {
                let leaf = j.pointer_mut(&l.pointer)?;
                *leaf = Json::from(l.a * q + l.b);
            }
        }
        serde_json::from_value(j).ok()
    }
}

/// The leaves where two JSON trees differ (`Err` when their shapes differ).
fn diff(a: &Json, b: &Json, at: &mut String, out: &mut Vec<(String, f64, f64)>) -> Result<(), ()> {
    match (a, b) {
        (Json::Number(x), Json::Number(y)) => {
            if x != y {
                let (Some(x), Some(y)) = (x.as_f64(), y.as_f64()) else {
                    return Err(());
                };
                if x.to_bits() != y.to_bits() {
                    out.push((at.clone(), x, y));
                }
            }
            Ok(())
        }
        (Json::Array(xs), Json::Array(ys)) => {
            if xs.len() != ys.len() {
                return Err(());
            }
            for (i, (x, y)) in xs.iter().zip(ys).enumerate() {
                let n = at.len();
                at.push('/');
                at.push_str(&i.to_string());
                diff(x, y, at, out)?;
                at.truncate(n);
            }
            Ok(())
        }
        (Json::Object(xs), Json::Object(ys)) => {
            if xs.len() != ys.len() {
                return Err(());
            }
            for (k, x) in xs {
                let y = ys.get(k).ok_or(())?;
                let n = at.len();
                at.push('/');
                at.push_str(&k.replace('~', "~0").replace('/', "~1"));
                diff(x, y, at, out)?;
                at.truncate(n);
            }
            Ok(())
        }
        (x, y) if x == y => Ok(()),
        _ => Err(()),
    }
}

/// The points a value is probed at: its support's ends (for a normal ±8.5 sd) and two interior
/// points, the ends first; every value of a `choice`.
pub fn probe_points(dist: &Distribution) -> Vec<Drawn> {
    let plain = |value| Drawn {
        value,
        choice: None,
    };
    match dist {
        Distribution::Choice { values } => values
            .iter()
            .enumerate()
            .map(|(i, v)| Drawn {
                value: *v,
                choice: Some(i),
            })
            .collect(),
        _ => {
            let (lo, hi) = support(dist);
            vec![
                plain(lo),
                plain(hi),
                plain(lo + 0.3 * (hi - lo)),
                plain(lo + 0.7 * (hi - lo)),
            ]
        }
    }
}

/// Where a value's draws can fall (SI).
pub fn support(dist: &Distribution) -> (f64, f64) {
    match dist {
        Distribution::Normal { mean, sd } => (mean - 8.5 * sd, mean + 8.5 * sd),
        Distribution::Uniform { lo, hi } | Distribution::TruncNormal { lo, hi, .. } => (*lo, *hi),
        Distribution::Choice { values } => (
            values.iter().copied().fold(f64::INFINITY, f64::min),
            values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ),
    }
}

type Diff = Vec<(String, f64, f64)>;

/// Build the patcher. `lower(xs)` makes the instance with the draws `xs` the slow way (written
/// into the spec, lowered again) and gives its Plan's JSON form, or `None` when the compiler
/// refuses them; `q(i, x)` is the value the compiler reads for draw `x` of value `i`.
pub fn build(
    nominal: &Plan,
    q: &dyn Fn(usize, Drawn) -> f64,
    lower: &dyn Fn(&[Drawn]) -> Option<Json>,
) -> Instances {
    let slow = |reason: String| Instances::Lower { reason };
    let values = &nominal.uncertainty.values;
    let Ok(mut nominal_json) = serde_json::to_value(nominal) else {
        return slow("the Plan does not serialise".into());
    };
    // The instance Plans carry no distributions (the values are numbers in them).
    if let Some(u) = nominal_json.get_mut("uncertainty")
        && let Some(v) = u.get_mut("values")
    {
        *v = Json::Array(Vec::new());
    }
    let Ok(back) = serde_json::from_value::<Plan>(nominal_json.clone()) else {
        return slow("the Plan does not survive a JSON round trip".into());
    };
    let mut stripped = nominal.clone();
    stripped.uncertainty.values.clear();
    if back != stripped {
        return slow("the Plan does not survive a JSON round trip (a non-finite value)".into());
    }
    let x0: Vec<Drawn> = values
        .iter()
        .map(|u| Drawn {
            value: u.nominal,
            choice: match &u.dist {
                Distribution::Choice { .. } => Some(0),
                _ => None,
            },
        })
        .collect();
    // The nominal instance as the slow path makes it must be the nominal Plan.
    match lower(&x0) {
        Some(j) if j == nominal_json => {}
        _ => return slow("the nominal instance differs from the nominal Plan".into()),
    }
    let shape = |j: &Json, path: &str| -> Result<Diff, String> {
        let mut d = Vec::new();
        diff(&nominal_json, j, &mut String::new(), &mut d)
            .map_err(|()| format!("`{path}` changes the Plan's shape"))?;
        Ok(d)
    };
    let mut slots = Vec::with_capacity(values.len());
    let mut touched: Vec<String> = Vec::new();
    for (i, u) in values.iter().enumerate() {
        let is_choice = matches!(u.dist, Distribution::Choice { .. });
        let (mut lo, mut hi) = support(&u.dist);
        let mut samples: Vec<(f64, Diff)> = Vec::new();
        let points = probe_points(&u.dist);
        for (k, &point) in points.iter().enumerate() {
            // The interior probes stand inside the verified range (known once the ends are).
            let x = if k >= 2 && !is_choice {
                Drawn {
                    value: lo + if k == 2 { 0.3 } else { 0.7 } * (hi - lo),
                    choice: None,
                }
            } else {
                point
            };
            let mut xs = x0.clone();
            xs[i] = x;
            let x = match lower(&xs) {
                Some(j) => {
                    match shape(&j, &u.path) {
                        Ok(d) => samples.push((q(i, x), d)),
                        Err(e) => return slow(e),
                    }
                    continue;
                }
                None if k < 2 && !is_choice => x,
                None => return slow(format!("`{}`: a draw inside the range is refused", u.path)),
            };
            // An end is refused: bisect for the accepted range on that side.
            let edge = bisect(&x0, i, u.nominal, x.value, lower);
            if k == 0 {
                lo = edge;
            } else {
                hi = edge;
            }
            let mut xs = x0.clone();
            xs[i].value = edge;
            match lower(&xs).map(|j| shape(&j, &u.path)) {
                Some(Ok(d)) => samples.push((q(i, xs[i]), d)),
                Some(Err(e)) => return slow(e),
                None => return slow(format!("`{}`: no accepted range", u.path)),
            }
        }
        // The locations: every leaf that moved at some probe, affine in q at every probe.
        let mut pointers: Vec<String> = samples
            .iter()
            .flat_map(|(_, d)| d.iter().map(|(p, _, _)| p.clone()))
            .collect();
        pointers.sort();
        pointers.dedup();
        let mut locations = Vec::new();
        for p in pointers {
            let leaf0 = nominal_json
                .pointer(&p)
                .and_then(Json::as_f64)
                .unwrap_or(f64::NAN);
            let mut pts: Vec<(f64, f64)> = vec![(q(i, x0[i]), leaf0)];
            pts.extend(samples.iter().map(|(qk, d)| {
                let leaf = d
                    .iter()
                    .find(|(ptr, _, _)| *ptr == p)
                    .map_or(leaf0, |(_, _, y)| *y);
                (*qk, leaf)
            }));
            let exact = |a: f64, b: f64| {
                pts.iter()
                    .all(|(q, l)| (a * q + b).to_bits() == l.to_bits())
            };
            let (a, b) = if exact(1.0, 0.0) {
                (1.0, 0.0)
            } else {
                let (qa, la) = pts[0];
                let Some(&(qb, lb)) = pts.iter().find(|(q, _)| *q != qa) else {
                    return slow(format!("`{}` has a single probe", u.path));
                };
                let a = (lb - la) / (qb - qa);
                let b = la - a * qa;
                if !exact(a, b) {
                    return slow(format!(
                        "`{}` feeds a Plan field that is not a plain copy ({p})",
                        u.path
                    ));
                }
                (a, b)
            };
            if touched.contains(&p) {
                return slow(format!("two uncertain values feed the Plan field {p}"));
            }
            touched.push(p.clone());
            locations.push(Location { pointer: p, a, b });
        }
        slots.push(Slot { locations, lo, hi });
    }
    let patcher = Patcher {
        nominal: nominal_json,
        slots,
    };
    // Joint limits: the corners of the verified box (up to 6 values: 64 lowerings), each of
    // which must patch to exactly the Plan lowering gives.
    if !values.is_empty() {
        if values.len() > 6 {
            return slow("more than 6 uncertain values: joint limits are not probed".into());
        }
        for mask in 0u32..(1 << values.len()) {
            let xs: Vec<Drawn> = patcher
                .slots
                .iter()
                .enumerate()
                .map(|(i, s)| match &values[i].dist {
                    // A choice's corners: its first and last values.
                    Distribution::Choice { values: vs } => {
                        let k = if mask & (1 << i) != 0 {
                            vs.len() - 1
                        } else {
                            0
                        };
                        Drawn {
                            value: vs[k],
                            choice: Some(k),
                        }
                    }
                    _ => Drawn {
                        value: if mask & (1 << i) != 0 { s.hi } else { s.lo },
                        choice: None,
                    },
                })
                .collect();
            let Some(j) = lower(&xs) else {
                return slow("a limit joins two uncertain values (a corner is refused)".into());
            };
            match patcher.patch(&xs, q) {
                Some(plan) if serde_json::to_value(&plan).ok().as_ref() == Some(&j) => {}
                _ => return slow("the values interact in the Plan (a corner differs)".into()),
            }
        }
    }
    Instances::Patch(patcher)
}

/// The accepted end between `good` (accepted) and `bad` (refused), to 1e-9 relative.
fn bisect(
    x0: &[Drawn],
    i: usize,
    mut good: f64,
    mut bad: f64,
    lower: &dyn Fn(&[Drawn]) -> Option<Json>,
) -> f64 {
    for _ in 0..60 {
        let mid = 0.5 * (good + bad);
        if mid == good || mid == bad || (bad - good).abs() <= 1e-9 * good.abs().max(1e-300) {
            break;
        }
        let mut xs = x0.to_vec();
        xs[i].value = mid;
        if lower(&xs).is_some() {
            good = mid;
        } else {
            bad = mid;
        }
    }
    good
}
