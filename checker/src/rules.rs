//! Evaluating a spec's `rule`s over a flight, in continuous time.
//!
//! The flight's model is the one the checker assumes everywhere: positions (and speed,
//! altitude) linear between samples, headings held. Every comparison ("atom") becomes a
//! piecewise-linear robustness signal, or a certified *envelope* of one — a lower and an upper
//! piecewise-linear bound — and the formula is evaluated exactly on those by
//! [`crate::dense`] (Donzé–Ferrère–Maler 2013). Two evaluations, one on the lower bounds (at
//! positive polarity; upper at negative: `not`, left of `implies`) and one on the upper, give a
//! certified interval `[lo, hi]` of the rule's robustness.
//!
//! * **Exact atoms** — affine in `x`, `y`, `speed`, `alt`, `heading`, `t` and constants: the
//!   signal is piecewise linear itself, `lo = hi` with no tolerance at all.
//! * **Distance** (`dist` to a point or another vehicle, affine combinations): on each piece the
//!   distance is the norm of an affine vector, convex — its chord is an upper bound, its
//!   one-sided tangents and its closest approach (closed form) lower bounds. Closest approaches
//!   are vertices, so `always dist(a, b) >= d` and `eventually dist(…) <= d` are exact; where a
//!   crossing with another atom decides, pieces are split there until the interval is within
//!   [`RULE_TOL`].
//! * **PTEM** (`ptem(u)`): per piece, certified bounds of every term (exact for fixed or
//!   constant-velocity Gaussians with fixed σ, see [`crate::threat_bound`]), and the chord of
//!   the point values widened by `|f''|·h²/8`. Pieces are split by branch and bound until the
//!   atom's extremes, and then the rule's interval, are within [`RULE_PTEM_REL_TOL`] × fr.
//! * **Anything else** (products of signals, functions, `region`, `exposure`): interval
//!   arithmetic over each piece, split where the rule's value is decided, to [`RULE_TOL`].
//!
//! Refinement is bounded ([`MAX_SPLITS`] splits per atom, [`MAX_PASSES`] passes); when the
//! interval is still wider than the tolerance the verdict is `inconclusive` with the interval
//! (never a pass). A NaN or infinite value of any signal is a `not finite` failure naming the
//! time; a rule whose window holds no flight of its vehicles is `not evaluable` unless the rule
//! says `vacuous ok`.

use crate::codes;
use crate::dense::{self, Col, Pl};
use crate::stl::{self, unit_label};
use crate::threat_bound::ThreatBounds;
use crate::track::{Track, merge_times};
use crate::verdict::{Outcome, Verdict, Witness};
use sortie_engine::plan::{BinOp, CmpOp, Formula, Func, Place, Plan, Rule, Signal};
use sortie_engine::trajectory::Flight;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Absolute tolerance (per m²) of the certified PTEM maximum in `check no_incursion`, relative
/// to `fr`: reported margins are conservative by at most this much.
pub const PTEM_REL_TOL: f64 = 1e-6;

/// Tolerance of a rule's certified robustness interval when an atom reads a PTEM, relative to
/// `fr` (2.5e-6 /km² for the dissertation's fr = 0.025 /km²).
pub const RULE_PTEM_REL_TOL: f64 = 1e-4;

/// Tolerance of a rule's certified robustness interval for every other atom, in the margin's
/// unit (m, s, m/s, rad, 1). Exact atoms have none.
pub const RULE_TOL: f64 = 1e-6;

/// Refinement budget: at most this many piece splits per atom ...
pub const MAX_SPLITS: usize = 200_000;
/// ... and this many evaluate-and-refine passes per rule.
pub const MAX_PASSES: usize = 200;

/// The budget as reports state it.
pub fn budget_text() -> String {
    format!("{MAX_SPLITS} splits per atom, {MAX_PASSES} refinement passes")
}

/// A bound that stands for "unknown" in an envelope (kept finite so line arithmetic stays exact).
const BIG: f64 = 1e300;

fn walk_signals<'f>(f: &'f Formula, out: &mut Vec<&'f Signal>) {
    let mut atoms = Vec::new();
    collect_atoms(f, &mut atoms);
    for a in atoms {
        if let Formula::Compare { lhs, rhs, .. } = a {
            out.push(lhs);
            out.push(rhs);
        }
    }
}

/// Entities a signal mentions, in order.
pub(crate) fn signal_entities<'s>(s: &'s Signal, out: &mut Vec<&'s str>) {
    match s {
        Signal::Const(_) | Signal::Time => {}
        Signal::Ptem(u)
        | Signal::Region(u)
        | Signal::Speed(u)
        | Signal::Heading(u)
        | Signal::Exposure(u)
        | Signal::X(u)
        | Signal::Y(u)
        | Signal::Alt(u) => out.push(u),
        Signal::Dist(a, p) => {
            out.push(a);
            if let Place::Entity(b) = p {
                out.push(b);
            }
        }
        Signal::Neg(a) => signal_entities(a, out),
        Signal::Bin(_, a, b) => {
            signal_entities(a, out);
            signal_entities(b, out);
        }
        Signal::Call(_, args) => args.iter().for_each(|a| signal_entities(a, out)),
    }
}

fn uses_ptem(s: &Signal, out: &mut Vec<String>) {
    match s {
        Signal::Ptem(u) | Signal::Region(u) | Signal::Exposure(u) => out.push(u.clone()),
        Signal::Neg(a) => uses_ptem(a, out),
        Signal::Bin(_, a, b) => {
            uses_ptem(a, out);
            uses_ptem(b, out);
        }
        Signal::Call(_, args) => args.iter().for_each(|a| uses_ptem(a, out)),
        _ => {}
    }
}

/// Interval arithmetic on `[lo, hi]` enclosures.
fn iv_bin(op: BinOp, a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    if a.0 == a.1 && b.0 == b.1 {
        let v = match op {
            BinOp::Add => a.0 + b.0,
            BinOp::Sub => a.0 - b.0,
            BinOp::Mul => a.0 * b.0,
            BinOp::Div => a.0 / b.0,
            BinOp::Pow => a.0.powf(b.0),
        };
        return (v, v);
    }
    let corners = |f: &dyn Fn(f64, f64) -> f64| {
        let c = [f(a.0, b.0), f(a.0, b.1), f(a.1, b.0), f(a.1, b.1)];
        if c.iter().any(|v| v.is_nan()) {
            return (f64::NEG_INFINITY, f64::INFINITY);
        }
        (
            c.iter().copied().fold(f64::INFINITY, f64::min),
            c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    match op {
        BinOp::Add => (a.0 + b.0, a.1 + b.1),
        BinOp::Sub => (a.0 - b.1, a.1 - b.0),
        BinOp::Mul => corners(&|x, y| x * y),
        BinOp::Div if b.0 > 0.0 || b.1 < 0.0 => corners(&|x, y| x / y),
        // x^y = exp(y ln x) is bilinear in (y, ln x) for x > 0: extremes at the corners.
        BinOp::Pow if a.0 > 0.0 => corners(&|x, y| x.powf(y)),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

fn iv_call(func: Func, a: &[(f64, f64)]) -> (f64, f64) {
    if a.iter().all(|v| v.0 == v.1) {
        let v = |k: usize| a[k].0;
        let x = match func {
            Func::Sin => v(0).sin(),
            Func::Cos => v(0).cos(),
            Func::Tan => v(0).tan(),
            Func::Atan2 => v(0).atan2(v(1)),
            Func::Exp => v(0).exp(),
            Func::Ln => v(0).ln(),
            Func::Sqrt => v(0).sqrt(),
            Func::Abs => v(0).abs(),
            Func::Min => v(0).min(v(1)),
            Func::Max => v(0).max(v(1)),
            Func::Clamp => v(0).max(v(1)).min(v(2)),
        };
        return (x, x);
    }
    match func {
        Func::Exp => (a[0].0.exp(), a[0].1.exp()),
        Func::Ln => (a[0].0.ln(), a[0].1.ln()),
        Func::Sqrt => (a[0].0.sqrt(), a[0].1.sqrt()),
        Func::Abs if a[0].0 >= 0.0 => a[0],
        Func::Abs if a[0].1 <= 0.0 => (-a[0].1, -a[0].0),
        Func::Abs => (0.0, (-a[0].0).max(a[0].1)),
        Func::Min => (a[0].0.min(a[1].0), a[0].1.min(a[1].1)),
        Func::Max => (a[0].0.max(a[1].0), a[0].1.max(a[1].1)),
        Func::Clamp => (
            a[0].0.max(a[1].0).min(a[2].0),
            a[0].1.max(a[1].1).min(a[2].1),
        ),
        Func::Sin | Func::Cos => (-1.0, 1.0),
        Func::Atan2 => (-std::f64::consts::PI, std::f64::consts::PI),
        Func::Tan => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

/// A signal that is linear on every piece between samples (or held).
#[derive(Debug, Clone, PartialEq)]
enum Basic {
    X(String),
    Y(String),
    Speed(String),
    Alt(String),
    Heading(String),
    Time,
    Dist(String, Place),
    Ptem(String),
}

impl Basic {
    fn nonlinear(&self) -> bool {
        matches!(self, Basic::Dist(..) | Basic::Ptem(_))
    }
}

/// `c0 + Σ c·basic`.
#[derive(Debug, Clone, Default)]
struct Lin {
    c0: f64,
    terms: Vec<(f64, Basic)>,
}

impl Lin {
    fn scale(mut self, k: f64) -> Lin {
        self.c0 *= k;
        for t in &mut self.terms {
            t.0 *= k;
        }
        self
    }
    fn add(mut self, o: Lin) -> Lin {
        self.c0 += o.c0;
        self.terms.extend(o.terms);
        self
    }
    fn constant(&self) -> Option<f64> {
        self.terms.is_empty().then_some(self.c0)
    }
}

fn linear(s: &Signal) -> Option<Lin> {
    let b = |b: Basic| {
        Some(Lin {
            c0: 0.0,
            terms: vec![(1.0, b)],
        })
    };
    match s {
        Signal::Const(c) => Some(Lin {
            c0: *c,
            terms: vec![],
        }),
        Signal::Time => b(Basic::Time),
        Signal::X(u) => b(Basic::X(u.clone())),
        Signal::Y(u) => b(Basic::Y(u.clone())),
        Signal::Speed(u) => b(Basic::Speed(u.clone())),
        Signal::Alt(u) => b(Basic::Alt(u.clone())),
        Signal::Heading(u) => b(Basic::Heading(u.clone())),
        Signal::Dist(a, p) => b(Basic::Dist(a.clone(), p.clone())),
        Signal::Ptem(u) => b(Basic::Ptem(u.clone())),
        Signal::Neg(a) => Some(linear(a)?.scale(-1.0)),
        Signal::Bin(op, a, c) => {
            let (la, lc) = (linear(a)?, linear(c)?);
            match op {
                BinOp::Add => Some(la.add(lc)),
                BinOp::Sub => Some(la.add(lc.scale(-1.0))),
                BinOp::Mul => match (la.constant(), lc.constant()) {
                    (Some(k), _) => Some(lc.scale(k)),
                    (_, Some(k)) => Some(la.scale(k)),
                    _ => None,
                },
                BinOp::Div => match lc.constant() {
                    Some(k) if k != 0.0 && k.is_finite() => Some(la.scale(1.0 / k)),
                    _ => None,
                },
                BinOp::Pow => None,
            }
        }
        Signal::Region(_) | Signal::Exposure(_) | Signal::Call(..) => None,
    }
}

/// Robustness of an atom as `Lin` in report units, when it is affine in basics.
fn atom_lin(atom: &Formula) -> Option<Lin> {
    let Formula::Compare { lhs, op, rhs, unit } = atom else {
        return None;
    };
    let k = stl::unit_scale(*unit);
    let d = linear(lhs)?.add(linear(rhs)?.scale(-1.0));
    Some(if matches!(op, CmpOp::Lt | CmpOp::Le) {
        d.scale(-k)
    } else {
        d.scale(k)
    })
}

/// A line on a leaf `[a, b]` by its end values.
#[derive(Debug, Clone, Copy)]
struct Ln(f64, f64);

impl Ln {
    fn add(self, o: Ln) -> Ln {
        Ln(self.0 + o.0, self.1 + o.1)
    }
    fn scale(self, k: f64) -> Ln {
        Ln(self.0 * k, self.1 * k)
    }
    fn finite(self) -> bool {
        self.0.is_finite() && self.1.is_finite()
    }
}

/// At most four lines, inline (an envelope side has one to four: a constant bound, the chord
/// shifted by its error bound, and a distance's two tangents), so that a leaf allocates nothing.
#[derive(Debug, Clone, Copy, Default)]
struct Lines {
    n: u8,
    l: [Ln; 4],
}

impl Lines {
    fn one(l: Ln) -> Self {
        let mut s = Lines::default();
        s.push(l);
        s
    }
    fn push(&mut self, l: Ln) {
        assert!(self.n < 4, "an envelope side has at most four lines");
        self.l[self.n as usize] = l;
        self.n += 1;
    }
    fn as_slice(&self) -> &[Ln] {
        &self.l[..self.n as usize]
    }
    fn retain_finite(&mut self) {
        let mut k = Lines::default();
        for l in self.as_slice() {
            if l.finite() {
                k.push(*l);
            }
        }
        *self = k;
    }
}

impl Default for Ln {
    fn default() -> Self {
        Ln(0.0, 0.0)
    }
}

/// One piece of an envelope: on `[a, b]` the atom lies above the max of `lo` and below the min
/// of `hi`; `pa`, `pb` are its point values at the ends (one-sided), when known.
#[derive(Debug, Clone)]
struct Leaf {
    a: f64,
    b: f64,
    lo: Lines,
    hi: Lines,
    pa: f64,
    pb: f64,
}

impl Leaf {
    /// One side's lines, and its vertex times on `[a, b]` (unsorted): the ends and every
    /// pairwise crossing of its lines (at most 2 + 6). No lines: an unbounded side.
    fn vertex_times(&self, lower: bool) -> (&[Ln], [f64; 8], usize) {
        let lines: &[Ln] = if lower {
            self.lo.as_slice()
        } else {
            self.hi.as_slice()
        };
        let (a, b) = (self.a, self.b);
        let mut ts = [0.0f64; 8];
        ts[0] = a;
        ts[1] = b;
        let mut n = 2;
        for i in 0..lines.len() {
            for j in i + 1..lines.len() {
                let (d0, d1) = (lines[i].0 - lines[j].0, lines[i].1 - lines[j].1);
                if (d0 < 0.0 && d1 > 0.0) || (d0 > 0.0 && d1 < 0.0) {
                    let t = a + (b - a) * (d0 / (d0 - d1));
                    if t > a && t < b {
                        ts[n] = t;
                        n += 1;
                    }
                }
            }
        }
        (lines, ts, n)
    }
    /// One side's envelope value at `t` in `[a, b]`.
    #[inline]
    fn value(&self, lines: &[Ln], lower: bool, t: f64) -> f64 {
        if lines.is_empty() {
            return if lower { -BIG } else { BIG };
        }
        let (a, b) = (self.a, self.b);
        let w = if b > a { (t - a) / (b - a) } else { 0.0 };
        let vals = lines.iter().map(|l| l.0 + (l.1 - l.0) * w);
        let v = if lower {
            vals.fold(f64::NEG_INFINITY, f64::max)
        } else {
            vals.fold(f64::INFINITY, f64::min)
        };
        v.clamp(-BIG, BIG)
    }
    /// One side's envelope on `[a, b]` as vertices `(t, v)`, handed to `out` in time order.
    fn env_each(&self, lower: bool, mut out: impl FnMut(f64, f64)) {
        let (lines, mut ts, n) = self.vertex_times(lower);
        let ts = &mut ts[..n];
        ts.sort_by(f64::total_cmp);
        for &t in ts.iter() {
            out(t, self.value(lines, lower, t));
        }
    }
    fn env(&self, lower: bool, out: &mut Pl) {
        self.env_each(lower, |t, v| out.push(t, v));
    }
    /// (min, max) of one side's envelope: its values at the vertices, in any order (no sort).
    fn range(&self, lower: bool) -> (f64, f64) {
        let (lines, ts, n) = self.vertex_times(lower);
        let mut r = (f64::INFINITY, f64::NEG_INFINITY);
        for &t in &ts[..n] {
            let v = self.value(lines, lower, t);
            r = (r.0.min(v), r.1.max(v));
        }
        r
    }
    fn width(&self) -> f64 {
        let (l, h) = (self.range(true), self.range(false));
        (h.1 - l.0).max(0.0)
    }
}

/// Why an atom could not give a value.
#[derive(Debug, Clone)]
enum AtomErr {
    Unevaluable(String),
    NotFinite { t: f64, why: String },
}

impl From<String> for AtomErr {
    fn from(s: String) -> Self {
        AtomErr::Unevaluable(s)
    }
}

/// An atom's evaluation on one range: exact, or leaves of an envelope.
#[derive(Debug, Clone)]
enum State {
    Exact(Pl),
    Leaves(Vec<Leaf>),
}

/// Everything a rule needs, resolved once.
struct Context<'a> {
    flight: &'a Flight,
    tracks: BTreeMap<String, &'a Track>,
    bounds: ThreatBounds<'a>,
    fr_per_m2: f64,
    /// Fallback time base for atoms that mention no entity (the first trajectory's sample
    /// times), read from the samples only when such an atom asks.
    clock: std::cell::OnceCell<Arc<Vec<f64>>>,
    /// Per atom (by address) and requested range: its state.
    states: RefCell<BTreeMap<(usize, u64, u64), State>>,
    splits: RefCell<BTreeMap<usize, usize>>,
    /// Cumulative exposure bounds per vehicle: `(t, lower, upper)` at its samples.
    exposure: RefCell<BTreeMap<String, ExposureBounds>>,
    /// [`Self::increasing`] by column address (the columns outlive the context).
    increasing: RefCell<BTreeMap<usize, bool>>,
    /// Sample columns by (vehicle, is-speed).
    columns: RefCell<BTreeMap<(String, bool), SampleColumn>>,
}

/// A vehicle's cumulative exposure bounds `(t, lower, upper)` at its samples.
type ExposureBounds = Vec<(f64, f64, f64)>;
/// A vehicle's speed or heading column, shared by the atoms that read it.
type SampleColumn = std::rc::Rc<Vec<f64>>;

fn atom_entities(atom: &Formula) -> Vec<String> {
    let mut ents = Vec::new();
    if let Formula::Compare { lhs, rhs, .. } = atom {
        signal_entities(lhs, &mut ents);
        signal_entities(rhs, &mut ents);
    }
    let mut seen: Vec<String> = Vec::new();
    for e in ents {
        if !seen.iter().any(|s| s == e) {
            seen.push(e.to_string());
        }
    }
    seen
}

fn reads_ptem(atom: &Formula) -> bool {
    let mut ps = Vec::new();
    if let Formula::Compare { lhs, rhs, .. } = atom {
        uses_ptem(lhs, &mut ps);
        uses_ptem(rhs, &mut ps);
    }
    !ps.is_empty()
}

impl<'a> Context<'a> {
    fn track(&self, name: &str) -> Result<&'a Track, String> {
        self.tracks
            .get(name)
            .copied()
            .ok_or_else(|| format!("no trajectory for `{name}` in the flight"))
    }

    /// The first trajectory's sample times (shared with its track when the rule reads it).
    fn clock(&self) -> &Arc<Vec<f64>> {
        self.clock.get_or_init(|| {
            let Some(tr) = self.flight.trajectories.first() else {
                return Arc::new(Vec::new());
            };
            if let Some(tk) = self.tracks.get(&tr.entity) {
                return tk.t.clone();
            }
            Arc::new(tr.samples.ts().to_vec())
        })
    }

    /// The span of the flight of an atom's entities (union of their sample spans).
    fn domain(&self, ents: &[String]) -> Option<(f64, f64)> {
        if ents.is_empty() {
            let c = self.clock();
            return Some((*c.first()?, *c.last()?));
        }
        let mut d: Option<(f64, f64)> = None;
        for e in ents {
            let tk = self.tracks.get(e)?;
            let (a, b) = (*tk.t.first()?, *tk.t.last()?);
            d = Some(d.map_or((a, b), |(x, y)| (x.min(a), y.max(b))));
        }
        d
    }

    /// The sample times of an atom's entities within `[lo, hi]`, with `lo` and `hi` themselves
    /// (sorted, without repeats). A range of a track's own column when `lo` and `hi` are sample
    /// times of the one time base the entities share (no copy).
    fn base(&self, ents: &[String], lo: f64, hi: f64) -> Col {
        let lists: Vec<&Arc<Vec<f64>>> = if ents.is_empty() {
            vec![self.clock()]
        } else {
            ents.iter()
                .filter_map(|e| self.tracks.get(e).map(|t| &t.t))
                .collect()
        };
        if let Some(&one) = lists.first()
            && lists[1..]
                .iter()
                .all(|l| Arc::ptr_eq(l, one) || l.as_slice() == one.as_slice())
            && self.increasing(one)
        {
            let i0 = one.partition_point(|&t| t < lo);
            let i1 = one.partition_point(|&t| t <= hi);
            if i0 < i1 && one[i0] == lo && one[i1 - 1] == hi {
                return Col::range(one, i0, i1);
            }
        }
        let lists: Vec<&[f64]> = lists.iter().map(|l| l.as_slice()).collect();
        let mut out = Vec::new();
        let clip = |l: &[f64]| {
            let i0 = l.partition_point(|&t| t <= lo);
            let i1 = l.partition_point(|&t| t < hi);
            l[i0..i1.max(i0)].to_vec()
        };
        let merged = if lists.len() == 1 && lo <= lists[0][0] && hi >= *lists[0].last().unwrap() {
            lists[0].to_vec()
        } else {
            let clipped: Vec<Vec<f64>> = lists.iter().map(|l| clip(l)).collect();
            let refs: Vec<&[f64]> = clipped.iter().map(|v| v.as_slice()).collect();
            merge_times(&refs)
        };
        if merged.first() != Some(&lo) {
            out.push(lo);
        }
        out.extend(merged.into_iter().filter(|t| *t >= lo && *t <= hi));
        if out.last() != Some(&hi) {
            out.push(hi);
        }
        out.dedup();
        out.into()
    }

    /// Whether a time column strictly increases (then [`Self::base`] may share it), cached.
    fn increasing(&self, col: &Arc<Vec<f64>>) -> bool {
        let key = Arc::as_ptr(col) as usize;
        if let Some(&b) = self.increasing.borrow().get(&key) {
            return b;
        }
        let b = col.windows(2).all(|w| w[0] < w[1]);
        self.increasing.borrow_mut().insert(key, b);
        b
    }

    /// A column of a vehicle's samples (`speed` when `speed`, else `alt`), cached.
    fn sample_col(&self, u: &str, speed: bool) -> Result<std::rc::Rc<Vec<f64>>, String> {
        let key = (u.to_string(), speed);
        if let Some(c) = self.columns.borrow().get(&key) {
            return Ok(c.clone());
        }
        let tr = self
            .flight
            .trajectory(u)
            .ok_or_else(|| format!("no trajectory for `{u}` in the flight"))?;
        let col: Vec<f64> = tr
            .samples
            .iter()
            .map(|s| {
                if speed { Some(s.speed_mps) } else { s.z_m }
                    .ok_or_else(|| format!("`{u}` has no altitude (a 2-D mission)"))
            })
            .collect::<Result<_, _>>()?;
        let col = std::rc::Rc::new(col);
        self.columns.borrow_mut().insert(key, col.clone());
        Ok(col)
    }

    /// A basic signal at `t`, on the piece that starts at `anchor` (held values from there).
    fn basic_at(&self, b: &Basic, t: f64, anchor: f64) -> Result<f64, String> {
        Ok(match b {
            Basic::Time => t,
            Basic::X(u) => self.track(u)?.position(t)[0],
            Basic::Y(u) => self.track(u)?.position(t)[1],
            Basic::Speed(u) => {
                let tk = self.track(u)?;
                tk.resample(&self.sample_col(u, true)?, &[t])[0]
            }
            Basic::Alt(u) => {
                let tk = self.track(u)?;
                tk.resample(&self.sample_col(u, false)?, &[t])[0]
            }
            Basic::Heading(u) => {
                let tk = self.track(u)?;
                let k = tk.t.partition_point(|&s| s <= anchor).saturating_sub(1);
                self.flight
                    .trajectory(u)
                    .and_then(|tr| tr.samples.get(k))
                    .map_or(f64::NAN, |s| s.heading_rad)
            }
            Basic::Dist(a, p) => {
                let r = self.rel(a, p, t)?;
                crate::geometry::norm(r[0], r[1])
            }
            Basic::Ptem(u) => self.bounds.value(self.track(u)?.position(t), t),
        })
    }

    fn rel(&self, a: &str, p: &Place, t: f64) -> Result<[f64; 2], String> {
        let pa = self.track(a)?.position(t);
        let pb = match p {
            Place::Entity(b) => self.track(b)?.position(t),
            Place::Point(q) => *q,
        };
        Ok([pa[0] - pb[0], pa[1] - pb[1]])
    }

    /// A basic's column on a grid (continuous basics only), handed to `f`: borrowed from the
    /// track when the grid is (a range of) its sample times.
    fn basic_col(&self, b: &Basic, grid: &[f64], f: &mut dyn FnMut(&[f64])) -> Result<(), String> {
        match b {
            Basic::Time => f(grid),
            Basic::X(u) => {
                let tk = self.track(u)?;
                f(&tk.resample_cow(&tk.x, grid))
            }
            Basic::Y(u) => {
                let tk = self.track(u)?;
                f(&tk.resample_cow(&tk.y, grid))
            }
            Basic::Speed(u) | Basic::Alt(u) => {
                let tk = self.track(u)?;
                let col = self.sample_col(u, matches!(b, Basic::Speed(_)))?;
                f(&tk.resample_cow(&col, grid))
            }
            _ => f(&grid
                .iter()
                .map(|&t| self.basic_at(b, t, t))
                .collect::<Result<Vec<f64>, _>>()?),
        }
        Ok(())
    }

    /// Exact atom on `[lo, hi]`.
    fn exact(&self, lin: &Lin, ents: &[String], lo: f64, hi: f64) -> Result<Pl, String> {
        let g = self.base(ents, lo, hi);
        let held = lin
            .terms
            .iter()
            .any(|(_, b)| matches!(b, Basic::Heading(_)));
        if !held {
            // `c0 + Σ c·basic`, one pass per term over borrowed columns, on the shared times.
            let mut v: Vec<f64> = Vec::new();
            for (k, (c, b)) in lin.terms.iter().enumerate() {
                self.basic_col(b, &g, &mut |col| {
                    if k == 0 {
                        v = col.iter().map(|y| lin.c0 + c * y).collect();
                    } else {
                        for (x, y) in v.iter_mut().zip(col) {
                            *x += c * y;
                        }
                    }
                })?;
            }
            if lin.terms.is_empty() {
                v = vec![lin.c0; g.len()];
            }
            return Ok(Pl::on(g, v));
        }
        let val = |t: f64, anchor: f64| -> Result<f64, String> {
            let mut s = lin.c0;
            for (c, b) in &lin.terms {
                s += c * self.basic_at(b, t, anchor)?;
            }
            Ok(s)
        };
        let mut out = Pl::with_capacity(2 * g.len());
        if g.len() == 1 {
            out.push(g[0], val(g[0], g[0])?);
        }
        for k in 0..g.len().saturating_sub(1) {
            out.push(g[k], val(g[k], g[k])?);
            out.push(g[k + 1], val(g[k + 1], g[k])?);
        }
        Ok(out)
    }

    /// Leaf boundaries of a non-exact atom: its base times plus every closest approach of the
    /// distances it reads.
    fn leaf_times(
        &self,
        atom: &Formula,
        ents: &[String],
        lo: f64,
        hi: f64,
    ) -> Result<Vec<f64>, String> {
        let mut g = self.base(ents, lo, hi).to_vec();
        let mut ds = Vec::new();
        if let Formula::Compare { lhs, rhs, .. } = atom {
            dists(lhs, &mut ds);
            dists(rhs, &mut ds);
        }
        let mut extra = Vec::new();
        for (a, p) in &ds {
            for k in 0..g.len().saturating_sub(1) {
                let (r0, r1) = (self.rel(a, p, g[k])?, self.rel(a, p, g[k + 1])?);
                let (s, _) = crate::geometry::closest_approach(r0, r1);
                if s > 0.0 && s < 1.0 {
                    extra.push(g[k] + s * (g[k + 1] - g[k]));
                }
            }
        }
        if !extra.is_empty() {
            g.extend(extra);
            g.sort_by(f64::total_cmp);
            g.dedup();
        }
        Ok(g)
    }

    /// The envelope of a non-linear basic on a leaf: (point values, chord error down/up, lower
    /// and upper constant bounds, tangent lines (lower bounds) for a distance).
    fn nonlinear_leaf(&self, b: &Basic, a: f64, e: f64) -> Result<NlLeaf, String> {
        let h = e - a;
        match b {
            Basic::Dist(x, p) => {
                let (ra, rb) = (self.rel(x, p, a)?, self.rel(x, p, e)?);
                let fa = crate::geometry::norm(ra[0], ra[1]);
                let fb = crate::geometry::norm(rb[0], rb[1]);
                let (_, dmin) = crate::geometry::closest_approach(ra, rb);
                let mut nl = NlLeaf {
                    fa,
                    fb,
                    dlo: f64::INFINITY,
                    dhi: 0.0,
                    lb: dmin.min(fa).min(fb),
                    ub: fa.max(fb),
                    tangents: None,
                };
                if h > 0.0 {
                    let dr = [(rb[0] - ra[0]) / h, (rb[1] - ra[1]) / h];
                    let sp = crate::geometry::norm(dr[0], dr[1]);
                    let da = if fa > 0.0 {
                        (ra[0] * dr[0] + ra[1] * dr[1]) / fa
                    } else {
                        sp
                    };
                    let db = if fb > 0.0 {
                        (rb[0] * dr[0] + rb[1] * dr[1]) / fb
                    } else {
                        -sp
                    };
                    nl.dlo = ((db - da).max(0.0) * h / 4.0) * (1.0 + 1e-9) + 1e-12 * fa.max(fb);
                    // One-sided tangents of a convex function lie below it (shaved for rounding).
                    let shave = 1e-12 * fa.max(fb);
                    nl.tangents = Some([
                        Ln(fa - shave, fa + da * h - shave),
                        Ln(fb - db * h - shave, fb - shave),
                    ]);
                }
                Ok(nl)
            }
            Basic::Ptem(u) => {
                let tk = self.track(u)?;
                let (p0, p1) = (tk.position(a), tk.position(e));
                let lb = self.bounds.leaf(p0, p1, a, e, a, e);
                let d = lb.m2 * h * h / 8.0;
                Ok(NlLeaf {
                    fa: lb.fa,
                    fb: lb.fb,
                    dlo: d,
                    dhi: d,
                    lb: lb.lower.min(lb.fa).min(lb.fb),
                    ub: lb.upper.max(lb.fa).max(lb.fb),
                    tangents: None,
                })
            }
            _ => unreachable!("linear basic"),
        }
    }

    /// An affine atom's leaf.
    fn lin_leaf(&self, lin: &Lin, a: f64, b: f64) -> Result<Leaf, String> {
        let mut e = Ln(lin.c0, lin.c0);
        // The non-linear terms (inline up to four: a leaf allocates nothing).
        let mut buf = [(0.0, NlLeaf::default()); 4];
        let (mut k, mut more) = (0usize, Vec::new());
        for (c, bs) in &lin.terms {
            if bs.nonlinear() {
                let x = (*c, self.nonlinear_leaf(bs, a, b)?);
                if k < buf.len() {
                    buf[k] = x;
                    k += 1;
                } else {
                    more.push(x);
                }
            } else {
                e = e.add(Ln(self.basic_at(bs, a, a)?, self.basic_at(bs, b, a)?).scale(*c));
            }
        }
        let nls = || buf[..k].iter().chain(more.iter());
        let mut pa = e.0;
        let mut pb = e.1;
        for (c, n) in nls() {
            pa += c * n.fa;
            pb += c * n.fb;
        }
        let mut lo = Lines::default();
        let mut hi = Lines::default();
        if k == 1 {
            let (c, n) = &buf[0];
            let chord = Ln(n.fa, n.fb);
            let mut nlo = Lines::one(Ln(n.lb, n.lb));
            let mut nhi = Lines::one(Ln(n.ub, n.ub));
            if n.dlo.is_finite() {
                nlo.push(chord.add(Ln(-n.dlo, -n.dlo)));
            }
            if n.dhi.is_finite() {
                nhi.push(chord.add(Ln(n.dhi, n.dhi)));
            }
            if let Some(ts) = n.tangents {
                ts.into_iter().for_each(|l| nlo.push(l));
            }
            let (below, above) = if *c >= 0.0 { (nlo, nhi) } else { (nhi, nlo) };
            below
                .as_slice()
                .iter()
                .for_each(|l| lo.push(e.add(l.scale(*c))));
            above
                .as_slice()
                .iter()
                .for_each(|l| hi.push(e.add(l.scale(*c))));
        } else {
            let mut chord = e;
            let (mut dl, mut dh) = (0.0, 0.0);
            let (mut cl, mut ch) = (e, e);
            for (c, n) in nls() {
                chord = chord.add(Ln(n.fa, n.fb).scale(*c));
                if *c >= 0.0 {
                    dl += c * n.dlo;
                    dh += c * n.dhi;
                    cl = cl.add(Ln(n.lb, n.lb).scale(*c));
                    ch = ch.add(Ln(n.ub, n.ub).scale(*c));
                } else {
                    dl += -c * n.dhi;
                    dh += -c * n.dlo;
                    cl = cl.add(Ln(n.ub, n.ub).scale(*c));
                    ch = ch.add(Ln(n.lb, n.lb).scale(*c));
                }
            }
            lo.push(cl);
            hi.push(ch);
            if dl.is_finite() {
                lo.push(chord.add(Ln(-dl, -dl)));
            }
            if dh.is_finite() {
                hi.push(chord.add(Ln(dh, dh)));
            }
        }
        lo.retain_finite();
        hi.retain_finite();
        Ok(Leaf {
            a,
            b,
            lo,
            hi,
            pa,
            pb,
        })
    }

    /// A general atom's leaf by interval arithmetic.
    fn generic_leaf(&self, atom: &Formula, a: f64, b: f64) -> Result<Leaf, String> {
        let Formula::Compare { lhs, op, rhs, unit } = atom else {
            return Err("not a comparison".into());
        };
        let k = stl::unit_scale(*unit);
        let sign = if matches!(op, CmpOp::Lt | CmpOp::Le) {
            -k
        } else {
            k
        };
        let (l, r) = (self.iv(lhs, a, b)?, self.iv(rhs, a, b)?);
        let d = iv_bin(BinOp::Sub, l, r);
        let (mut x, mut y) = if sign >= 0.0 {
            (d.0 * sign, d.1 * sign)
        } else {
            (d.1 * sign, d.0 * sign)
        };
        if !(x.is_finite()) {
            x = -BIG;
        }
        if !(y.is_finite()) {
            y = BIG;
        }
        let pt = |t: f64| -> Result<f64, String> {
            Ok(sign * (self.pt(lhs, t, a)? - self.pt(rhs, t, a)?))
        };
        let (pa, pb) = (pt(a)?, pt(b)?);
        // The point values are inside the enclosure; keep it no wider than needed there.
        Ok(Leaf {
            a,
            b,
            lo: Lines::one(Ln(x.min(pa).min(pb), x.min(pa).min(pb))),
            hi: Lines::one(Ln(y.max(pa).max(pb), y.max(pa).max(pb))),
            pa,
            pb,
        })
    }

    /// Point value of a signal at `t` on the piece starting at `anchor`.
    fn pt(&self, s: &Signal, t: f64, anchor: f64) -> Result<f64, String> {
        Ok(match s {
            Signal::Const(c) => *c,
            Signal::Region(u) => {
                let f = self.basic_at(&Basic::Ptem(u.clone()), t, anchor)?;
                f64::from(self.bounds.classify(f).index())
            }
            Signal::Exposure(u) => {
                let (l, h) = self.exposure_at(u, t)?;
                0.5 * (l + h)
            }
            Signal::Neg(a) => -self.pt(a, t, anchor)?,
            Signal::Bin(op, a, b) => op.apply(self.pt(a, t, anchor)?, self.pt(b, t, anchor)?),
            Signal::Call(f, args) => {
                let v: Vec<f64> = args
                    .iter()
                    .map(|a| self.pt(a, t, anchor))
                    .collect::<Result<_, _>>()?;
                if v.len() != f.arity() {
                    return Err(format!("{f:?} takes {} argument(s)", f.arity()));
                }
                f.apply(&v)
            }
            _ => {
                let b = linear(s)
                    .and_then(|l| l.terms.into_iter().next())
                    .map(|x| x.1)
                    .ok_or_else(|| "unsupported signal".to_string())?;
                self.basic_at(&b, t, anchor)?
            }
        })
    }

    /// Enclosure of a signal over `[a, b]` (inside one piece).
    fn iv(&self, s: &Signal, a: f64, b: f64) -> Result<(f64, f64), String> {
        let ends = |x: f64, y: f64| (x.min(y), x.max(y));
        Ok(match s {
            Signal::Const(c) => (*c, *c),
            Signal::Time => (a, b),
            Signal::X(_)
            | Signal::Y(_)
            | Signal::Speed(_)
            | Signal::Alt(_)
            | Signal::Heading(_) => ends(self.pt(s, a, a)?, self.pt(s, b, a)?),
            Signal::Dist(x, p) => {
                let n = self.nonlinear_leaf(&Basic::Dist(x.clone(), p.clone()), a, b)?;
                (n.lb, n.ub)
            }
            Signal::Ptem(u) => {
                let n = self.nonlinear_leaf(&Basic::Ptem(u.clone()), a, b)?;
                (n.lb, n.ub)
            }
            Signal::Region(u) => {
                let n = self.nonlinear_leaf(&Basic::Ptem(u.clone()), a, b)?;
                let c = |f: f64| f64::from(self.bounds.classify(f).index());
                (c(n.lb), c(n.ub))
            }
            Signal::Exposure(u) => {
                let (l, _) = self.exposure_at(u, a)?;
                let (_, h) = self.exposure_at(u, b)?;
                (l, h)
            }
            Signal::Neg(x) => {
                let (l, h) = self.iv(x, a, b)?;
                (-h, -l)
            }
            Signal::Bin(op, x, y) => iv_bin(*op, self.iv(x, a, b)?, self.iv(y, a, b)?),
            Signal::Call(f, args) => {
                let v: Vec<(f64, f64)> = args
                    .iter()
                    .map(|x| self.iv(x, a, b))
                    .collect::<Result<_, _>>()?;
                if v.len() != f.arity() {
                    return Err(format!("{f:?} takes {} argument(s)", f.arity()));
                }
                let r = iv_call(*f, &v);
                if r.0.is_nan() || r.1.is_nan() {
                    (f64::NEG_INFINITY, f64::INFINITY)
                } else {
                    r
                }
            }
        })
    }

    /// Certified bounds of `∫_{t_first}^{t} ptem(u)` (the `exposure` signal): integrated over
    /// the vehicle's pieces split in 16, each with its certified PTEM range.
    fn exposure_at(&self, u: &str, t: f64) -> Result<(f64, f64), String> {
        let tk = self.track(u)?;
        let mut cache = self.exposure.borrow_mut();
        let tab = cache.entry(u.to_string()).or_insert_with(|| {
            let mut tab = vec![(tk.t[0], 0.0, 0.0)];
            let (mut lo, mut hi) = (0.0, 0.0);
            for k in 0..tk.t.len().saturating_sub(1) {
                let (t0, t1) = (tk.t[k], tk.t[k + 1]);
                let (p0, p1) = (tk.position(t0), tk.position(t1));
                for j in 0..16 {
                    let a = t0 + (t1 - t0) * j as f64 / 16.0;
                    let b = t0 + (t1 - t0) * (j + 1) as f64 / 16.0;
                    let lb = self.bounds.leaf(p0, p1, t0, t1, a, b);
                    lo += lb.lower * (b - a);
                    hi += lb.upper * (b - a);
                    tab.push((b, lo, hi));
                }
            }
            tab
        });
        let i = tab.partition_point(|e| e.0 <= t);
        if i == 0 {
            return Ok((0.0, 0.0));
        }
        let (ta, la, _) = tab[i - 1];
        if ta == t || i >= tab.len() {
            let e = tab[i - 1];
            return Ok((e.1, e.2));
        }
        Ok((la, tab[i].2))
    }

    fn make_leaf(&self, atom: &Formula, lin: &Option<Lin>, a: f64, b: f64) -> Result<Leaf, String> {
        match lin {
            Some(l) => self.lin_leaf(l, a, b),
            None => self.generic_leaf(atom, a, b),
        }
    }

    /// Build (or fetch) an atom's state on `[lo, hi]` and return one side of it.
    fn atom_pl(&self, atom: &Formula, lower: bool, lo: f64, hi: f64) -> Result<Pl, AtomErr> {
        let ents = atom_entities(atom);
        let Some((l, h)) = self.domain(&ents) else {
            return Err(AtomErr::Unevaluable("no samples".into()));
        };
        let (lo, hi) = (lo.max(l), hi.min(h));
        if lo > hi {
            return Ok(Pl::default());
        }
        let key = (atom as *const Formula as usize, lo.to_bits(), hi.to_bits());
        if !self.states.borrow().contains_key(&key) {
            let st = self.build(atom, &ents, lo, hi)?;
            self.states.borrow_mut().insert(key, st);
        }
        let states = self.states.borrow();
        Ok(match &states[&key] {
            State::Exact(p) => p.clone(),
            State::Leaves(ls) => {
                // A side has 2 to 8 vertices per leaf (a distance's lower side ≈ 4): reserve
                // enough not to grow (untouched capacity costs no page).
                let mut p = Pl::with_capacity(6 * ls.len() + 2);
                for leaf in ls {
                    leaf.env(lower, &mut p);
                }
                p
            }
        })
    }

    fn build(&self, atom: &Formula, ents: &[String], lo: f64, hi: f64) -> Result<State, AtomErr> {
        let lin = atom_lin(atom);
        if let Some(l) = &lin
            && !l.terms.iter().any(|t| t.1.nonlinear())
        {
            let mut p = self.exact(l, ents, lo, hi)?;
            if let Some(i) = p.v.iter().position(|v| !v.is_finite()) {
                return Err(self.not_finite(atom, p.t[i], p.v[i]));
            }
            // Shared: each evaluation of the rule takes it without a copy.
            p.share();
            return Ok(State::Exact(p));
        }
        let g = self.leaf_times(atom, ents, lo, hi)?;
        let mut leaves = Vec::with_capacity(g.len());
        if g.len() == 1 {
            leaves.push(self.make_leaf(atom, &lin, g[0], g[0])?);
        }
        for k in 0..g.len().saturating_sub(1) {
            leaves.push(self.make_leaf(atom, &lin, g[k], g[k + 1])?);
        }
        for lf in &leaves {
            for (t, v) in [(lf.a, lf.pa), (lf.b, lf.pb)] {
                if !v.is_finite() {
                    return Err(self.not_finite(atom, t, v));
                }
            }
        }
        let tol = self.atom_tol(atom);
        let key = atom as *const Formula as usize;
        self.prerefine(atom, &lin, &mut leaves, tol, key)?;
        Ok(State::Leaves(leaves))
    }

    fn atom_tol(&self, atom: &Formula) -> f64 {
        if reads_ptem(atom) {
            let k = match atom {
                Formula::Compare { unit, .. } => stl::unit_scale(*unit),
                _ => 1.0,
            };
            RULE_PTEM_REL_TOL * self.fr_per_m2.abs().max(f64::MIN_POSITIVE) * k
        } else {
            RULE_TOL
        }
    }

    fn not_finite(&self, atom: &Formula, t: f64, v: f64) -> AtomErr {
        // The flight's own data first.
        for e in atom_entities(atom) {
            if let Some(tr) = self.flight.trajectory(&e)
                && let Some(s) = tr.samples.iter().find(|s| {
                    ![s.t_s, s.x_m, s.y_m, s.speed_mps, s.heading_rad]
                        .iter()
                        .all(|x| x.is_finite())
                })
            {
                let w = |x: f64| {
                    if x.is_nan() {
                        "not a number".to_string()
                    } else if x.is_infinite() {
                        "infinite".to_string()
                    } else {
                        crate::render::fmt_num(x)
                    }
                };
                return AtomErr::NotFinite {
                    t: if s.t_s.is_finite() { s.t_s } else { t },
                    why: format!(
                        "the flight's state of `{e}` is not finite there (x {}, y {}, speed {}, heading {})",
                        w(s.x_m),
                        w(s.y_m),
                        w(s.speed_mps),
                        w(s.heading_rad)
                    ),
                };
            }
        }
        let what = if v.is_nan() {
            "not a number"
        } else {
            "infinite"
        };
        AtomErr::NotFinite {
            t,
            why: format!(
                "the comparison's value is {what} there (an operation outside its domain: a square root or logarithm of a negative number, a division by zero, an overflow)"
            ),
        }
    }

    /// Split leaves until the atom's minimum and maximum over the range are certified within
    /// `tol` (branch and bound on both ends), within the split budget.
    fn prerefine(
        &self,
        atom: &Formula,
        lin: &Option<Lin>,
        leaves: &mut Vec<Leaf>,
        tol: f64,
        key: usize,
    ) -> Result<(), AtomErr> {
        for _round in 0..64 {
            let ranges: Vec<((f64, f64), (f64, f64))> = leaves
                .iter()
                .map(|l| (l.range(true), l.range(false)))
                .collect();
            let m_up = ranges.iter().map(|r| r.1.0).fold(f64::INFINITY, f64::min);
            let m_lo = ranges
                .iter()
                .map(|r| r.0.1)
                .fold(f64::NEG_INFINITY, f64::max);
            let marks: Vec<bool> = leaves
                .iter()
                .zip(&ranges)
                .map(|(l, r)| {
                    // The bound test first: `splittable` costs two more envelope scans.
                    (r.0.0 < m_up - tol * 0.5 || r.1.1 > m_lo + tol * 0.5) && splittable(l)
                })
                .collect();
            if !marks.iter().any(|m| *m) {
                break;
            }
            let n_marked = marks.iter().filter(|m| **m).count();
            if !self.charge(key, n_marked) {
                break;
            }
            let old = std::mem::take(leaves);
            for (l, m) in old.into_iter().zip(marks) {
                if m {
                    let mid = 0.5 * (l.a + l.b);
                    leaves.push(self.leaf_checked(atom, lin, l.a, mid)?);
                    leaves.push(self.leaf_checked(atom, lin, mid, l.b)?);
                } else {
                    leaves.push(l);
                }
            }
        }
        Ok(())
    }

    fn leaf_checked(
        &self,
        atom: &Formula,
        lin: &Option<Lin>,
        a: f64,
        b: f64,
    ) -> Result<Leaf, AtomErr> {
        let l = self.make_leaf(atom, lin, a, b)?;
        for (t, v) in [(l.a, l.pa), (l.b, l.pb)] {
            if !v.is_finite() {
                return Err(self.not_finite(atom, t, v));
            }
        }
        Ok(l)
    }

    /// Take `n` splits from an atom's budget.
    fn charge(&self, key: usize, n: usize) -> bool {
        let mut s = self.splits.borrow_mut();
        let used = s.entry(key).or_insert(0);
        if *used + n > MAX_SPLITS {
            return false;
        }
        *used += n;
        true
    }

    /// Split the leaves of `atom` (every range it was evaluated on) around `t`. Whether any was.
    fn split_at(&self, atom: &Formula, t: f64) -> Result<bool, AtomErr> {
        let ptr = atom as *const Formula as usize;
        let lin = atom_lin(atom);
        let keys: Vec<_> = self
            .states
            .borrow()
            .keys()
            .filter(|k| k.0 == ptr)
            .copied()
            .collect();
        let mut any = false;
        for key in keys {
            let mut states = self.states.borrow_mut();
            let Some(State::Leaves(ls)) = states.get_mut(&key) else {
                continue;
            };
            let i = ls.partition_point(|l| l.b < t);
            let mut targets: Vec<usize> = Vec::new();
            for j in [i.wrapping_sub(1), i, i + 1] {
                if j < ls.len() && splittable(&ls[j]) {
                    targets.push(j);
                }
            }
            if targets.is_empty() || !self.charge(ptr, 3 * targets.len()) {
                continue;
            }
            let old = std::mem::take(ls);
            drop(states);
            let mut new = Vec::with_capacity(old.len() + 8);
            for (j, l) in old.into_iter().enumerate() {
                if !targets.contains(&j) {
                    new.push(l);
                    continue;
                }
                let mut cuts = vec![l.a, 0.5 * (l.a + l.b), l.b];
                if t > l.a && t < l.b {
                    cuts = vec![l.a, 0.5 * (l.a + t), t, 0.5 * (t + l.b), l.b];
                }
                for w in cuts.windows(2) {
                    if w[1] > w[0] {
                        new.push(self.leaf_checked(atom, &lin, w[0], w[1])?);
                    }
                }
                any = true;
            }
            if let Some(State::Leaves(ls)) = self.states.borrow_mut().get_mut(&key) {
                *ls = new;
            }
        }
        Ok(any)
    }

    /// The widest leaf of any non-exact atom (for the verdict's explanation).
    fn exact_only(&self) -> bool {
        self.states
            .borrow()
            .values()
            .all(|s| matches!(s, State::Exact(_)))
    }
}

fn splittable(l: &Leaf) -> bool {
    l.b - l.a > 1e-9 * l.a.abs().max(1.0) && l.width() > 0.0
}

/// Envelope data of a non-linear basic on a leaf.
#[derive(Debug, Clone, Copy, Default)]
struct NlLeaf {
    fa: f64,
    fb: f64,
    /// The basic lies within `[chord − dlo, chord + dhi]`.
    dlo: f64,
    dhi: f64,
    lb: f64,
    ub: f64,
    tangents: Option<[Ln; 2]>,
}

fn dists(s: &Signal, out: &mut Vec<(String, Place)>) {
    match s {
        Signal::Dist(a, p) => out.push((a.clone(), p.clone())),
        Signal::Neg(a) => dists(a, out),
        Signal::Bin(_, a, b) => {
            dists(a, out);
            dists(b, out);
        }
        Signal::Call(_, args) => args.iter().for_each(|a| dists(a, out)),
        _ => {}
    }
}

/// The certified result of evaluating a rule.
struct Judged {
    lo: f64,
    hi: f64,
    tol: f64,
    lower: dense::Node,
    upper: dense::Node,
}

/// Check one rule against a flight.
pub fn check_rule(plan: &Plan, flight: &Flight, rule: &Rule) -> Verdict {
    let mut tracks_cache = BTreeMap::new();
    check_rule_with(plan, flight, rule, &mut tracks_cache)
}

pub(crate) fn check_rule_with(
    plan: &Plan,
    flight: &Flight,
    rule: &Rule,
    cache: &mut BTreeMap<String, Track>,
) -> Verdict {
    let err = |m: String| {
        Verdict::error(
            &rule.name,
            "rule",
            codes::RULE_UNEVALUABLE,
            Some(rule.loc),
            m,
        )
    };
    let mut signals = Vec::new();
    walk_signals(&rule.formula, &mut signals);
    let mut names = Vec::new();
    for s in &signals {
        signal_entities(s, &mut names);
    }
    names.sort_unstable();
    names.dedup();
    for n in &names {
        if cache.contains_key(*n) {
            continue;
        }
        match flight.trajectory(n) {
            Some(tr) if !tr.samples.is_empty() => {
                cache.insert(n.to_string(), Track::from_trajectory(tr));
            }
            Some(_) => return err(format!("`{n}` has no samples in the flight")),
            None => {
                return err(format!(
                    "rule `{}` mentions `{n}`, which the flight does not contain",
                    rule.name
                ));
            }
        }
    }
    let cache: &BTreeMap<String, Track> = cache;
    let tracks: BTreeMap<String, &Track> =
        names.iter().map(|n| (n.to_string(), &cache[*n])).collect();
    let Some(first) = flight.trajectories.first() else {
        return err("the flight has no trajectories".into());
    };
    // Mission start: the first sample of the rule's entities (of the flight if it has none).
    let t0 = if tracks.is_empty() {
        first.samples.first().map(|s| s.t_s)
    } else {
        tracks
            .values()
            .filter_map(|t| t.t.first().copied())
            .reduce(f64::min)
    };
    let Some(t0) = t0 else {
        return err("the flight has no samples".into());
    };
    if !t0.is_finite() {
        return not_finite_verdict(
            rule,
            t0,
            "the flight's first sample time is not finite".into(),
        );
    }
    let ctx = Context {
        flight,
        tracks,
        bounds: ThreatBounds::new(&plan.map),
        fr_per_m2: plan.map.fr_per_m2,
        clock: std::cell::OnceCell::new(),
        states: RefCell::new(BTreeMap::new()),
        increasing: RefCell::new(BTreeMap::new()),
        splits: RefCell::new(BTreeMap::new()),
        exposure: RefCell::new(BTreeMap::new()),
        columns: RefCell::new(BTreeMap::new()),
    };
    match judge(&ctx, &rule.formula, t0) {
        Ok(Some(j)) => verdict_from(rule, &ctx, &j, t0),
        Ok(None) => not_evaluable(rule, &ctx, t0),
        Err(AtomErr::Unevaluable(m)) => err(m),
        Err(AtomErr::NotFinite { t, why }) => not_finite_verdict(rule, t, why),
    }
}

fn judge(ctx: &Context<'_>, f: &Formula, t0: f64) -> Result<Option<Judged>, AtomErr> {
    let ents: Vec<String> = ctx.tracks.keys().cloned().collect();
    let Some(span) = ctx.domain(&ents) else {
        return Ok(None);
    };
    let mut tol: f64 = 0.0;
    let mut atoms = Vec::new();
    collect_atoms(f, &mut atoms);
    for a in &atoms {
        tol = tol.max(ctx.atom_tol(a));
    }
    let mut passes = 0;
    loop {
        let mut cb_lo = |a: &Formula, lower: bool, lo: f64, hi: f64| ctx.atom_pl(a, lower, lo, hi);
        let lower = dense::evaluate(f, t0, t0, span, true, &mut cb_lo)?;
        let Some(rl) = lower.pl.right(t0) else {
            return Ok(None);
        };
        if ctx.exact_only() {
            return Ok(Some(Judged {
                lo: rl,
                hi: rl,
                tol: 0.0,
                upper: lower.clone(),
                lower,
            }));
        }
        let mut cb_hi = |a: &Formula, lower: bool, lo: f64, hi: f64| ctx.atom_pl(a, lower, lo, hi);
        let upper = dense::evaluate(f, t0, t0, span, false, &mut cb_hi)?;
        let rh = upper.pl.right(t0).unwrap_or(rl);
        passes += 1;
        if rh - rl <= tol || passes >= MAX_PASSES {
            return Ok(Some(Judged {
                lo: rl,
                hi: rh,
                tol,
                lower,
                upper,
            }));
        }
        let (ca, ct) = dense::critical(f, &lower, t0);
        let (cb, cu) = dense::critical(f, &upper, t0);
        let mut any = false;
        for a in &atoms {
            for t in [ct, cu] {
                any |= ctx.split_at(a, t)?;
            }
        }
        let _ = (ca, cb);
        if !any {
            return Ok(Some(Judged {
                lo: rl,
                hi: rh,
                tol,
                lower,
                upper,
            }));
        }
    }
}

fn collect_atoms<'f>(f: &'f Formula, out: &mut Vec<&'f Formula>) {
    match f {
        Formula::Compare { .. } => out.push(f),
        Formula::Not(g)
        | Formula::Always { body: g, .. }
        | Formula::Eventually { body: g, .. }
        | Formula::Historically { body: g, .. }
        | Formula::Once { body: g, .. } => collect_atoms(g, out),
        Formula::And(a, b)
        | Formula::Or(a, b)
        | Formula::Implies(a, b)
        | Formula::Until { lhs: a, rhs: b, .. }
        | Formula::Since { lhs: a, rhs: b, .. } => {
            collect_atoms(a, out);
            collect_atoms(b, out);
        }
    }
}

fn not_finite_verdict(rule: &Rule, t: f64, why: String) -> Verdict {
    let mut v = Verdict::new(&rule.name, "rule", codes::RULE_NOT_FINITE, Some(rule.loc));
    v.outcome = Outcome::NotFinite;
    v.first_violation_s = t.is_finite().then_some(t);
    v.worst_s = v.first_violation_s;
    v.message = format!(
        "rule `{}` cannot hold: signal not finite at t = {} s, because {why}",
        rule.name,
        crate::render::fmt_num(t)
    );
    v
}

/// Where the rule's first temporal window lies, for the not-evaluable message.
fn first_window(f: &Formula) -> Option<(String, f64, f64)> {
    match f {
        Formula::Always { window, .. } => window.map(|w| ("always".into(), w.start_s, w.end_s)),
        Formula::Eventually { window, .. } => {
            window.map(|w| ("eventually".into(), w.start_s, w.end_s))
        }
        Formula::Until { window, .. } => window.map(|w| ("until".into(), w.start_s, w.end_s)),
        Formula::Historically { window, .. } => {
            window.map(|w| ("historically".into(), -w.end_s, -w.start_s))
        }
        Formula::Once { window, .. } => window.map(|w| ("once".into(), -w.end_s, -w.start_s)),
        Formula::Since { window, .. } => window.map(|w| ("since".into(), -w.end_s, -w.start_s)),
        Formula::Not(g) => first_window(g),
        _ => None,
    }
}

fn not_evaluable(rule: &Rule, ctx: &Context<'_>, t0: f64) -> Verdict {
    let mut ents: Vec<&str> = ctx.tracks.keys().map(|s| s.as_str()).collect();
    ents.dedup();
    let span = ctx.domain(&ents.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    let flown = match (span, ents.is_empty()) {
        (Some((a, b)), false) => format!(
            "{} flew from {} s to {} s",
            ents.iter()
                .map(|e| format!("`{e}`"))
                .collect::<Vec<_>>()
                .join(", "),
            crate::render::fmt_num(a),
            crate::render::fmt_num(b)
        ),
        (Some((a, b)), true) => format!(
            "the flight runs from {} s to {} s",
            crate::render::fmt_num(a),
            crate::render::fmt_num(b)
        ),
        _ => "there is no flight".into(),
    };
    let reason = match first_window(&rule.formula) {
        Some((op, a, b)) => format!(
            "its `{op}` window [{} s, {} s] (from t = {} s) holds no flight: {flown}",
            crate::render::fmt_num(t0 + a.min(b)),
            crate::render::fmt_num(t0 + a.max(b)),
            crate::render::fmt_num(t0)
        ),
        None => format!("its windows hold no flight: {flown}"),
    };
    let mut v = Verdict::new(
        &rule.name,
        "rule",
        codes::RULE_NOT_EVALUABLE,
        Some(rule.loc),
    );
    if rule.vacuous_ok {
        v.outcome = Outcome::Pass;
        v.margin_unbounded = Some("+inf: holds vacuously (`vacuous ok`)".into());
        v.message = format!(
            "rule `{}` holds vacuously (margin unbounded, `vacuous ok`): {reason}",
            rule.name
        );
        v.code = codes::RULE_VIOLATED.into();
    } else {
        v.outcome = Outcome::NotEvaluable;
        v.message = format!(
            "rule `{}` is not evaluable: {reason} (write `vacuous ok` after the rule to accept that)",
            rule.name
        );
    }
    v
}

fn verdict_from(rule: &Rule, ctx: &Context<'_>, j: &Judged, t0: f64) -> Verdict {
    let f = &rule.formula;
    let (atom, tw) = dense::critical(f, &j.lower, t0);
    let mut v = Verdict::new(&rule.name, "rule", codes::RULE_VIOLATED, Some(rule.loc));
    if let Formula::Compare { unit, .. } = atom {
        v.unit = unit_label(*unit).to_string();
    }
    let width = j.hi - j.lo;
    let slack = 1e-12 * j.lo.abs().max(j.hi.abs());
    // A rule decided by a PTEM atom must meet its documented tolerance or be inconclusive; any
    // other rule is decided when its certified interval excludes 0 (the message then says that
    // the interval is wider than the tolerance).
    // (The atom that decides is the one whose tolerance counts.)
    let strict = reads_ptem(atom);
    let narrow = width <= j.tol + slack;
    let decided = narrow || (!strict && (j.lo > 0.0 || j.hi < 0.0));
    v.outcome = if !decided {
        Outcome::Inconclusive
    } else if j.lo > 0.0 {
        Outcome::Pass
    } else if j.hi < 0.0 {
        Outcome::Fail
    } else if j.lo == 0.0 && j.hi == 0.0 {
        if stl::zero_holds(atom) {
            Outcome::Pass
        } else {
            Outcome::Fail
        }
    } else {
        Outcome::Inconclusive
    };
    // The certified lower end: a pass holds by at least this much, a failure may be this bad.
    let margin = j.lo;
    v.margin = Some(margin);
    if j.tol > 0.0 || width > 0.0 {
        v.margin_bounds = Some([j.lo, j.hi]);
        v.tolerance = Some(j.tol);
        v.budget = Some(budget_text());
    }
    v.worst_s = Some(tw);
    let witness_at = |atom: &Formula, t: f64| {
        let mut w = Witness {
            t_s: Some(t),
            ..Witness::default()
        };
        if let Formula::Compare { lhs, rhs, .. } = atom {
            let seen = atom_entities(atom);
            w.vehicles = seen.clone();
            if let Some(first) = seen.first().and_then(|e| ctx.tracks.get(e).copied()) {
                w.position_m = Some(first.position(t));
                let mut ps = Vec::new();
                uses_ptem(lhs, &mut ps);
                uses_ptem(rhs, &mut ps);
                if let Some(u) = ps.first().and_then(|u| ctx.tracks.get(u).copied()) {
                    w.threat = ctx
                        .bounds
                        .dominant_term(u.position(t), t)
                        .map(|(n, _)| n.to_string());
                }
            }
        }
        w
    };
    let u = crate::render::fmt_num;
    match v.outcome {
        Outcome::Fail => {
            let (fatom, tf) = refine_first_violation(ctx, f, t0, j).unwrap_or((atom, tw));
            v.first_violation_s = Some(tf);
            v.witness = Some(witness_at(fatom, tf));
            v.message = format!(
                "rule `{}` is violated: margin {} {} at t = {} s",
                rule.name,
                u(margin),
                v.unit,
                u(tw)
            );
        }
        Outcome::Pass => {
            v.witness = Some(witness_at(atom, tw));
            v.message = format!(
                "rule `{}` holds with margin {} {}",
                rule.name,
                u(margin),
                v.unit
            );
        }
        _ => {
            v.code = codes::RULE_INCONCLUSIVE.into();
            v.witness = Some(witness_at(atom, tw));
            v.message = format!(
                "rule `{}` is inconclusive: its robustness lies in [{}, {}] {}, which {} (tolerance {} {}, budget {})",
                rule.name,
                u(j.lo),
                u(j.hi),
                v.unit,
                if decided {
                    "contains 0"
                } else {
                    "could not be narrowed to the tolerance"
                },
                u(j.tol),
                v.unit,
                budget_text()
            );
        }
    }
    if v.outcome != Outcome::Inconclusive && width > 0.0 {
        v.message.push_str(&format!(
            " (certified to within {} {}{})",
            u(width),
            v.unit,
            if narrow {
                String::new()
            } else {
                format!(
                    "; wider than the tolerance {} {}: refinement budget exhausted",
                    u(j.tol),
                    v.unit
                )
            }
        ));
    }
    v
}

/// The first violation, its envelope refined around it until the instant the body is
/// possibly violated (lower bounds) and certainly violated (upper bounds) agree to 1e-6 s, within
/// the budget; the certain one is reported.
fn refine_first_violation<'f>(
    ctx: &Context<'_>,
    f: &'f Formula,
    t0: f64,
    j: &Judged,
) -> Option<(&'f Formula, f64)> {
    let mut hi = first_violation(f, &j.upper, t0)?;
    if !matches!(f, Formula::Always { .. }) || ctx.exact_only() {
        return Some(hi);
    }
    let ents: Vec<String> = ctx.tracks.keys().cloned().collect();
    let span = ctx.domain(&ents)?;
    let mut lo = first_violation(f, &j.lower, t0)?;
    let mut atoms = Vec::new();
    collect_atoms(f, &mut atoms);
    let Formula::Always { body, .. } = f else {
        return Some(hi);
    };
    let (mut nl, mut nu) = (j.lower.clone(), j.upper.clone());
    for _ in 0..60 {
        if (hi.1 - lo.1).abs() <= 1e-6 {
            break;
        }
        let mut any = false;
        for a in &atoms {
            for t in [lo.1, hi.1] {
                any |= ctx.split_at(a, t).ok()?;
            }
        }
        // The body's value at those instants is decided by an atom at another instant when
        // the body is temporal (a window, an until / since): refine there too, on both sides
        // (splitting only at the violation's instant left the two ends 2 ms apart).
        for node in [&nl, &nu] {
            for t in [lo.1, hi.1] {
                let (a, ts) = dense::critical(body, &node.children[0], t);
                if matches!(a, Formula::Compare { .. }) {
                    any |= ctx.split_at(a, ts).ok()?;
                }
            }
        }
        if !any {
            break;
        }
        let mut cb = |a: &Formula, lower: bool, l: f64, h: f64| ctx.atom_pl(a, lower, l, h);
        nl = dense::evaluate(f, t0, t0, span, true, &mut cb).ok()?;
        nu = dense::evaluate(f, t0, t0, span, false, &mut cb).ok()?;
        lo = first_violation(f, &nl, t0)?;
        hi = first_violation(f, &nu, t0)?;
    }
    Some(hi)
}

/// First violation of a top-level `always [a, b] φ` (the first instant its body is below 0,
/// clipped to the window, exact on the piecewise-linear body); otherwise the critical instant.
fn first_violation<'f>(f: &'f Formula, node: &dense::Node, t0: f64) -> Option<(&'f Formula, f64)> {
    let Formula::Always { window, body } = f else {
        let (a, t) = dense::critical(f, node, t0);
        return Some((a, t));
    };
    let (a, b) = window.map_or((0.0, f64::INFINITY), |w| (w.start_s, w.end_s));
    let c = &node.children[0];
    let (lo, hi) = (t0 + a, t0 + b);
    let p = c.signal();
    let i0 = p.t.partition_point(|&s| s < lo);
    let mut prev: Option<(f64, f64)> = p.right(lo).map(|v| (lo, v)).or(None);
    if let Some((t, v)) = prev
        && v < 0.0
    {
        return Some((dense::critical(body, c, t).0, t));
    }
    for i in i0..p.len() {
        let (t, v) = (p.t[i], p.v[i]);
        if t > hi {
            break;
        }
        if v < 0.0 {
            let tc = match prev {
                Some((tp, vp)) if t > tp && vp >= 0.0 => tp + (t - tp) * (vp / (vp - v)),
                _ => t,
            };
            let tc = tc.clamp(lo, hi);
            return Some((dense::critical(body, c, t).0, tc));
        }
        prev = Some((t, v));
    }
    let (a, t) = dense::critical(f, node, t0);
    Some((a, t.clamp(lo, hi.max(lo))))
}
