//! The `.mission` abstract syntax tree.
//!
//! Shape: a [`Mission`] is a name plus a list of top-level [`Item`]s. Items are typed where the
//! compiler needs to know *what* a thing is (a threat and its [`ThreatKind`], a zone and its
//! [`ZoneShape`], a guidance block and its [`Strategy`], a team and its [`TeamKind`], a rule's
//! [`Formula`], a check's [`Property`]); everything inside a block is a list of generic
//! [`Param`]s — `key value` — so the grammar stays regular and the compiler decides which keys a
//! block accepts (and reports unknown ones at their span).
//!
//! Invariants:
//! - **The dsl knows nothing about units.** A [`Quantity`] is the number text as written plus the
//!   unit text as written (`72 km/h`, `0.00002 /s`, `-2 m/s^2`); the compiler converts.
//! - **Every node the compiler may report on carries a [`Span`]** (byte offsets into the source):
//!   identifiers, numbers, units, values, expressions, formulas, params, items.
//! - Parentheses are not nodes: the formatter re-inserts them from operator precedence.
//! - Comments are kept on the [`Mission`] (with spans) so the formatter can put them back.
//!
//! Comparing two trees "modulo spans" (as the round-trip property does): call
//! [`Mission::erase_spans`] on both and compare with `==`.

use serde::{Deserialize, Serialize};

/// A byte range `[start, end)` in the source text.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord, Serialize, Deserialize,
)]
pub struct Span {
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub const DUMMY: Span = Span { start: 0, end: 0 };

    pub fn new(start: usize, end: usize) -> Span {
        Span {
            start: start as u32,
            end: end as u32,
        }
    }

    /// The smallest span covering both.
    pub fn join(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// A node with its span.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Spanned<T> {
    pub node: T,
    pub span: Span,
}

impl<T> Spanned<T> {
    pub fn new(node: T, span: Span) -> Self {
        Spanned { node, span }
    }
}

/// An identifier (names of entities, keys, bare-word values such as `cw`, `all`, `A2`).
/// Keys written as two words (`turn rate`, `dynamics step`) are stored with one space.
pub type Ident = Spanned<String>;

/// A string literal's contents (escapes resolved: `\"` and `\\`).
pub type Str = Spanned<String>;

// ------------------------------------------------------------------------------------------------
// Mission and items
// ------------------------------------------------------------------------------------------------

/// One `.mission` file: `mission "name" { items }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mission {
    pub name: Str,
    pub items: Vec<Item>,
    /// Every comment of the source, in order (the formatter re-attaches them by position).
    pub comments: Vec<Comment>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Comment {
    /// The full text including its delimiters (`// …` or `/* … */`), trailing spaces removed.
    pub text: String,
    /// `true` when nothing but whitespace precedes it on its line (it is printed on its own line
    /// before the next node); otherwise it trails the node before it on the same line.
    pub own_line: bool,
    pub span: Span,
}

/// A top-level item of the mission block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Item {
    /// `seed 7`, `area x -40 km .. 40 km, y -40 km .. 40 km`, `duration 60 min`, `step 3 s`,
    /// `dynamics step 0.1 s`, `estimation period 3 s` (the key tells which).
    Setting(Param),
    /// `map { … }`
    Map(Map),
    /// `target NAME { … }`
    Target(Target),
    /// `intruder NAME { … }`: non-cooperative traffic, written and flown like a target (same
    /// entries) but never tracked; vehicles keep well clear of it.
    Intruder(Target),
    /// `uav NAME { … }`
    Uav(Uav),
    /// `team NAME KIND { … }`
    Team(Team),
    /// `terrain { peak … }`
    Terrain(Terrain),
    /// `predict NAME { … }`
    Predict(Predict),
    /// `rule NAME: FORMULA`
    Rule(Rule),
    /// `expect violation NAME [at T [within TOL]]`, `expect pass [NAME]`
    Expect(Expect),
    /// `check PROPERTY …`
    Check(Check),
    /// `rule NAME: P(FORMULA) >= p` or `rule NAME: quantile q of margin(RULE) >= v`: decided
    /// over Monte Carlo runs (issue 11).
    ProbRule(ProbRule),
}

impl Item {
    pub fn span(&self) -> Span {
        match self {
            Item::Setting(p) => p.span,
            Item::Map(m) => m.span,
            Item::Target(t) | Item::Intruder(t) => t.span,
            Item::Uav(u) => u.span,
            Item::Team(t) => t.span,
            Item::Terrain(t) => t.span,
            Item::Predict(p) => p.span,
            Item::Rule(r) => r.span,
            Item::Check(c) => c.span,
            Item::Expect(e) => e.span,
            Item::ProbRule(r) => r.span,
        }
    }
}

/// `map { fmax …  fr …  collision radius …  threat …  zone … }`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Map {
    pub entries: Vec<MapEntry>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum MapEntry {
    /// `fmax 0.0001 /km^2`, `fr 0.005 /km^2`, `collision radius 250 m form 1d`.
    Param(Param),
    Threat(Threat),
    Zone(Zone),
}

/// `threat NAME gaussian { mean … sigma … rotation … velocity … active … }` or
/// `threat NAME uniform { x a .. b  y c .. d  active … }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Threat {
    pub name: Ident,
    pub kind: Spanned<ThreatKind>,
    pub params: Vec<Param>,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ThreatKind {
    Gaussian,
    Uniform,
}

/// `zone NAME polygon [(x, y), …] [margin m] [active a .. b]` or
/// `zone NAME circle center (x, y) radius r [margin m] [active a .. b]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Zone {
    pub name: Ident,
    pub shape: Spanned<ZoneShape>,
    /// For a polygon: `vertices` (a [`Value::List`] of points), then `margin` and `active` if
    /// written. For a circle: `center`, `radius`, then `margin` and `active` if written.
    pub params: Vec<Param>,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ZoneShape {
    Polygon,
    Circle,
}

/// `target NAME { start …  speed(t) = …  heading(t) = …  from 800 s { … }  waypoints [...] }`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Target {
    pub name: Ident,
    pub entries: Vec<TargetEntry>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TargetEntry {
    /// `start (x, y) heading H`, `waypoints [(x, y) at t, …]`, …
    Param(Param),
    /// `speed(t) = EXPR` / `heading(t) = EXPR` (the law of the first phase, from 0 s).
    Law(Law),
    /// `from T { laws }`: laws that apply from T until the next phase.
    Phase(Phase),
}

/// `speed(t) = EXPR` or `heading(t) = EXPR`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Law {
    pub var: Spanned<LawVar>,
    /// The bound variable (always `t` today; kept for its span).
    pub arg: Ident,
    pub expr: Expr,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LawVar {
    Speed,
    Heading,
}

/// `from 800 s { speed(t) = …  heading(t) = … }`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Phase {
    pub from: Value,
    pub laws: Vec<Law>,
    pub span: Span,
}

/// `uav NAME { start …  speed a .. b  accel a .. b  turn rate …  response …  sensor …  link …
/// estimator …  guidance STRATEGY { … } }`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Uav {
    pub name: Ident,
    pub entries: Vec<UavEntry>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum UavEntry {
    Param(Param),
    Guidance(Guidance),
}

/// `guidance STRATEGY { name value … }`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Guidance {
    pub strategy: Spanned<Strategy>,
    pub params: Vec<Param>,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Strategy {
    Tps,
    Sch,
    Sim,
    PointSearch,
    Gradient,
    VirtualTarget,
    Standoff,
    Cmommt,
}

impl Strategy {
    pub const ALL: [Strategy; 8] = [
        Strategy::Tps,
        Strategy::Sch,
        Strategy::Sim,
        Strategy::PointSearch,
        Strategy::Gradient,
        Strategy::VirtualTarget,
        Strategy::Standoff,
        Strategy::Cmommt,
    ];

    /// The spelling in `.mission` files (matches `plan::Guidance::strategy_name`).
    pub fn as_str(self) -> &'static str {
        match self {
            Strategy::Tps => "tps",
            Strategy::Sch => "sch",
            Strategy::Sim => "sim",
            Strategy::PointSearch => "point-search",
            Strategy::Gradient => "gradient",
            Strategy::VirtualTarget => "virtual-target",
            Strategy::Standoff => "standoff",
            Strategy::Cmommt => "cmommt",
        }
    }

    pub fn from_name(s: &str) -> Option<Strategy> {
        Strategy::ALL.into_iter().find(|k| k.as_str() == s)
    }
}

/// `team NAME KIND { members [a, b] … }`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Team {
    pub name: Ident,
    pub kind: Spanned<TeamKind>,
    pub params: Vec<Param>,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TeamKind {
    /// `cooperative-tracking` (Ch. 8)
    CooperativeTracking,
    /// `rendezvous` (Ch. 9)
    Rendezvous,
    /// `standoff` (\[D\] §3.2)
    Standoff,
    /// `observation` (\[D\] §4.2, CMOMMT)
    Observation,
    /// `hierarchy` (\[D\] §4.1: hexagon tiles, sub-team leaders, task auction)
    Hierarchy,
}

impl TeamKind {
    pub const ALL: [TeamKind; 5] = [
        TeamKind::CooperativeTracking,
        TeamKind::Rendezvous,
        TeamKind::Standoff,
        TeamKind::Observation,
        TeamKind::Hierarchy,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            TeamKind::CooperativeTracking => "cooperative-tracking",
            TeamKind::Rendezvous => "rendezvous",
            TeamKind::Standoff => "standoff",
            TeamKind::Observation => "observation",
            TeamKind::Hierarchy => "hierarchy",
        }
    }

    pub fn from_name(s: &str) -> Option<TeamKind> {
        TeamKind::ALL.into_iter().find(|k| k.as_str() == s)
    }
}

/// `terrain { peak (x, y) height h extent (sx, sy) … }`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Terrain {
    pub params: Vec<Param>,
    pub span: Span,
}

/// `predict NAME { from (x, y, z) at t  to (x, y, z) at t  cruise …  … }`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Predict {
    pub name: Ident,
    pub params: Vec<Param>,
    pub span: Span,
}

// ------------------------------------------------------------------------------------------------
// Params and values
// ------------------------------------------------------------------------------------------------

/// `key value`: the generic entry of every block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub key: Ident,
    pub value: Value,
    pub span: Span,
}

/// The value of a [`Param`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Value {
    /// A bare number: `7`, `50`, `1e-6`, `-3.5`.
    Number(Number),
    /// A number with a unit: `72 km/h`.
    Quantity(Quantity),
    /// A bare word: `convoy`, `cw`, `position`, `1d`.
    Ident(Ident),
    /// `"text"`
    Str(Str),
    /// `(a, b)` or `(a, b, c)`: points and vectors.
    Tuple(Vec<Value>, Span),
    /// `[a, b, …]`
    List(Vec<Value>, Span),
    /// `a .. b`
    Range(Box<Value>, Box<Value>, Span),
    /// `v at t, v at t, …` (one or more, comma-separated): keyframes, timed waypoints,
    /// `from (x, y, z) at t`.
    Timed(Vec<Timed>, Span),
    /// A head value followed by inline sub-params on the same entry:
    /// `start (x, y) alt 100 m heading 60 deg speed 40 m/s`, a waypoint
    /// `(x, y) within 500 m between 10 min .. 20 min`, `estimator position window 50`.
    With(Box<Value>, Vec<Param>, Span),
    /// Inline sub-params only: `sensor range 2 km noise 50 m`, `area x a .. b, y c .. d`.
    Params(Vec<Param>, Span),
    /// `{ params }`
    Block(Vec<Param>, Span),
    /// An uncertain value: `normal(3 km, 200 m)`, `uniform(a, b)`, `truncnormal(m, sd, lo, hi)`,
    /// `choice(a, b, …)` (arguments are numbers or quantities; arity is the compiler's).
    Dist(Dist),
}

/// The distribution of an uncertain value, as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dist {
    pub kind: Spanned<DistKind>,
    pub args: Vec<Value>,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DistKind {
    Normal,
    Uniform,
    TruncNormal,
    Choice,
}

impl DistKind {
    pub const ALL: [DistKind; 4] = [
        DistKind::Normal,
        DistKind::Uniform,
        DistKind::TruncNormal,
        DistKind::Choice,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            DistKind::Normal => "normal",
            DistKind::Uniform => "uniform",
            DistKind::TruncNormal => "truncnormal",
            DistKind::Choice => "choice",
        }
    }

    pub fn from_name(s: &str) -> Option<DistKind> {
        DistKind::ALL.into_iter().find(|k| k.as_str() == s)
    }
}

impl Value {
    pub fn span(&self) -> Span {
        match self {
            Value::Number(n) => n.span,
            Value::Quantity(q) => q.span,
            Value::Ident(i) | Value::Str(i) => i.span,
            Value::Tuple(_, s)
            | Value::List(_, s)
            | Value::Range(_, _, s)
            | Value::Timed(_, s)
            | Value::With(_, _, s)
            | Value::Params(_, s)
            | Value::Block(_, s) => *s,
            Value::Dist(d) => d.span,
        }
    }
}

/// `value at time`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timed {
    pub value: Value,
    pub at: Value,
    pub span: Span,
}

/// A number exactly as written (`0.00002` stays `0.00002`). In values the sign is part of the
/// text (`-40`); in expressions a leading minus is [`Expr::Neg`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Number {
    pub text: String,
    pub span: Span,
}

impl Number {
    /// The value as `f64` (huge literals become ±inf; the compiler reports them).
    pub fn value(&self) -> f64 {
        self.text.parse().unwrap_or(f64::NAN)
    }
}

/// `number unit`, both as written: `72 km/h`, `0.00002 /s`, `-2 m/s^2`, `1 step`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Quantity {
    pub number: Number,
    pub unit: Spanned<String>,
    pub span: Span,
}

// ------------------------------------------------------------------------------------------------
// Expressions (motion laws of `t`, and rule signals)
// ------------------------------------------------------------------------------------------------

/// One expression type serves motion laws (`1000 m/s * (sin(0.00002 /s * t) + 0.022)`) and rule
/// signals (`dist(hawk, convoy)`, `ptem(hawk)`, `A2`, `fr`). Calls are by name; the compiler
/// knows which names are functions of `t` (sin, cos, … clamp) and which are signals (ptem,
/// region, dist, speed, heading, exposure, x, y, alt).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Expr {
    Number(Number),
    Quantity(Quantity),
    /// `t`, an entity name, `A1`/`A2`/`A3`, `fr`, `fmax`.
    Ident(Ident),
    /// `(a, b)`: a point, e.g. `dist(hawk, (0 km, 30 km))`.
    Tuple(Vec<Expr>, Span),
    /// `-e`
    Neg(Box<Expr>, Span),
    Bin(BinOp, Box<Expr>, Box<Expr>, Span),
    /// `name(args)`
    Call(Ident, Vec<Expr>, Span),
}

impl Expr {
    pub fn span(&self) -> Span {
        match self {
            Expr::Number(n) => n.span,
            Expr::Quantity(q) => q.span,
            Expr::Ident(i) => i.span,
            Expr::Tuple(_, s) | Expr::Neg(_, s) | Expr::Bin(_, _, _, s) | Expr::Call(_, _, s) => *s,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    /// Right-associative, binds tighter than unary minus: `-x^2 = -(x^2)`.
    Pow,
}

impl BinOp {
    pub fn as_str(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Rules
// ------------------------------------------------------------------------------------------------

/// `rule NAME: FORMULA`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rule {
    pub name: Ident,
    pub formula: Formula,
    /// `vacuous ok` after the formula: a window holding no flight passes vacuously.
    pub vacuous_ok: Option<Span>,
    pub span: Span,
}

/// A bounded temporal formula. Precedence, loosest first: `implies` (right-assoc), `or`, `and`,
/// `until` (right-assoc), then the prefix operators `not`, `always`, `eventually`, which bind to
/// the tightest formula after them (`always φ and ψ` is `(always φ) and ψ`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Formula {
    /// `lhs op rhs`
    Compare {
        lhs: Expr,
        op: Spanned<CmpOp>,
        rhs: Expr,
        span: Span,
    },
    Not(Box<Formula>, Span),
    And(Box<Formula>, Box<Formula>, Span),
    Or(Box<Formula>, Box<Formula>, Span),
    Implies(Box<Formula>, Box<Formula>, Span),
    /// `always [a, b] φ` (window optional: the whole flight).
    Always {
        window: Option<Window>,
        body: Box<Formula>,
        span: Span,
    },
    /// `eventually [a, b] φ`
    Eventually {
        window: Option<Window>,
        body: Box<Formula>,
        span: Span,
    },
    /// `φ until [a, b] ψ`
    Until {
        lhs: Box<Formula>,
        window: Option<Window>,
        rhs: Box<Formula>,
        span: Span,
    },
    /// `historically [a, b] φ` (past time: φ over `[t − b, t − a]`; no window: since the start)
    Historically {
        window: Option<Window>,
        body: Box<Formula>,
        span: Span,
    },
    /// `once [a, b] φ` (past time: φ somewhere in `[t − b, t − a]`)
    Once {
        window: Option<Window>,
        body: Box<Formula>,
        span: Span,
    },
    /// `φ since [a, b] ψ` (past time)
    Since {
        lhs: Box<Formula>,
        window: Option<Window>,
        rhs: Box<Formula>,
        span: Span,
    },
}

impl Formula {
    pub fn span(&self) -> Span {
        match self {
            Formula::Compare { span, .. }
            | Formula::Not(_, span)
            | Formula::And(_, _, span)
            | Formula::Or(_, _, span)
            | Formula::Implies(_, _, span)
            | Formula::Always { span, .. }
            | Formula::Eventually { span, .. }
            | Formula::Until { span, .. }
            | Formula::Historically { span, .. }
            | Formula::Once { span, .. }
            | Formula::Since { span, .. } => *span,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
}

impl CmpOp {
    pub fn as_str(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
        }
    }
}

/// `[a, b]`, relative to the time the formula is evaluated at. `a`, `b` are numbers or
/// quantities ([`Value::Number`] / [`Value::Quantity`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Window {
    pub start: Value,
    pub end: Value,
    pub span: Span,
}

// ------------------------------------------------------------------------------------------------
// Checks
// ------------------------------------------------------------------------------------------------

/// `check no-incursion(all)`, `check separation([a, b]) >= 250 m well-clear dmod … tau … hmd …`,
/// `check reachability`, `check normalisation within 1e-6`, `check golden "path" within 1 m`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Expect {
    /// `violation` (true) or `pass` (false).
    pub violation: Spanned<bool>,
    /// The verdict's name as reports print it; `None`: every verdict (`expect pass`).
    pub name: Option<Spanned<String>>,
    /// `at T`: the first violation's time.
    pub at: Option<Value>,
    /// `within TOL` after `at T`.
    pub within: Option<Value>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    pub property: Spanned<Property>,
    /// `(all)` or `([a, b])`.
    pub selection: Option<Selection>,
    /// `>= 250 m`
    pub bound: Option<Bound>,
    /// The golden file path.
    pub path: Option<Str>,
    /// Trailing params: `within 1 m`, `well-clear dmod 1 km tau 35 s hmd 1 km`.
    pub params: Vec<Param>,
    /// `with probability >= 0.999`: decided over Monte Carlo runs (issue 11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probability: Option<ProbBound>,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Property {
    NoIncursion,
    Separation,
    Reachability,
    Normalisation,
    Golden,
    /// `check inside-area [(sel)] [margin 100 m]`: every vehicle stays inside the mission area.
    InsideArea,
    /// `check well-clear [(sel)] [dmod … tau … hmd …]`: vehicles stay well clear of intruders.
    WellClear,
}

impl Property {
    pub const ALL: [Property; 7] = [
        Property::NoIncursion,
        Property::Separation,
        Property::Reachability,
        Property::Normalisation,
        Property::Golden,
        Property::InsideArea,
        Property::WellClear,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Property::NoIncursion => "no-incursion",
            Property::Separation => "separation",
            Property::Reachability => "reachability",
            Property::Normalisation => "normalisation",
            Property::Golden => "golden",
            Property::InsideArea => "inside-area",
            Property::WellClear => "well-clear",
        }
    }

    pub fn from_name(s: &str) -> Option<Property> {
        Property::ALL.into_iter().find(|k| k.as_str() == s)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Selection {
    /// `(all)`
    All(Span),
    /// `([a, b])`
    Named(Vec<Ident>, Span),
}

/// `with probability >= 0.999` after a check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbBound {
    pub op: Spanned<CmpOp>,
    pub threshold: Number,
    pub span: Span,
}

/// `rule NAME: P(FORMULA) >= p` / `rule NAME: quantile q of margin(RULE) >= v`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbRule {
    pub name: Ident,
    pub body: ProbBody,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ProbBody {
    /// `P(formula) op p`
    P {
        formula: Formula,
        op: Spanned<CmpOp>,
        threshold: Number,
    },
    /// `quantile q of margin(rule) op value`
    Quantile {
        q: Number,
        rule: Ident,
        op: Spanned<CmpOp>,
        value: Value,
    },
}

/// `>= 250 m`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    pub op: Spanned<CmpOp>,
    pub value: Value,
    pub span: Span,
}

// ------------------------------------------------------------------------------------------------
// Comparing modulo spans
// ------------------------------------------------------------------------------------------------

impl Mission {
    /// Set every span in the tree (and the comments') to [`Span::DUMMY`], so two trees can be
    /// compared modulo layout.
    pub fn erase_spans(&mut self) {
        self.erase();
    }
}

/// Internal: zero every span of a node.
trait Erase {
    fn erase(&mut self);
}

impl Erase for Span {
    fn erase(&mut self) {
        *self = Span::DUMMY;
    }
}
impl<T> Erase for Spanned<T> {
    fn erase(&mut self) {
        self.span = Span::DUMMY;
    }
}
impl<T: Erase> Erase for Vec<T> {
    fn erase(&mut self) {
        self.iter_mut().for_each(Erase::erase);
    }
}
impl<T: Erase> Erase for Option<T> {
    fn erase(&mut self) {
        if let Some(x) = self {
            x.erase();
        }
    }
}
impl<T: Erase> Erase for Box<T> {
    fn erase(&mut self) {
        (**self).erase();
    }
}

macro_rules! erase_struct {
    ($($ty:ty { $($field:ident),* };)*) => {$(
        impl Erase for $ty {
            fn erase(&mut self) {
                $( self.$field.erase(); )*
            }
        }
    )*};
}

erase_struct! {
    Mission { name, items, comments, span };
    Comment { span };
    Map { entries, span };
    Threat { name, kind, params, span };
    Zone { name, shape, params, span };
    Target { name, entries, span };
    Law { var, arg, expr, span };
    Phase { from, laws, span };
    Uav { name, entries, span };
    Guidance { strategy, params, span };
    Team { name, kind, params, span };
    Terrain { params, span };
    Predict { name, params, span };
    Param { key, value, span };
    Timed { value, at, span };
    Number { span };
    Quantity { number, unit, span };
    Rule { name, formula, vacuous_ok, span };
    Window { start, end, span };
    Check { property, selection, bound, path, params, probability, span };
    Expect { violation, name, at, within, span };
    Bound { op, value, span };
    ProbBound { op, threshold, span };
    ProbRule { name, body, span };
    Dist { kind, args, span };
}

impl Erase for Item {
    fn erase(&mut self) {
        match self {
            Item::Setting(p) => p.erase(),
            Item::Map(m) => m.erase(),
            Item::Target(t) | Item::Intruder(t) => t.erase(),
            Item::Uav(u) => u.erase(),
            Item::Team(t) => t.erase(),
            Item::Terrain(t) => t.erase(),
            Item::Predict(p) => p.erase(),
            Item::Rule(r) => r.erase(),
            Item::Check(c) => c.erase(),
            Item::Expect(e) => e.erase(),
            Item::ProbRule(r) => r.erase(),
        }
    }
}
impl Erase for MapEntry {
    fn erase(&mut self) {
        match self {
            MapEntry::Param(p) => p.erase(),
            MapEntry::Threat(t) => t.erase(),
            MapEntry::Zone(z) => z.erase(),
        }
    }
}
impl Erase for TargetEntry {
    fn erase(&mut self) {
        match self {
            TargetEntry::Param(p) => p.erase(),
            TargetEntry::Law(l) => l.erase(),
            TargetEntry::Phase(p) => p.erase(),
        }
    }
}
impl Erase for UavEntry {
    fn erase(&mut self) {
        match self {
            UavEntry::Param(p) => p.erase(),
            UavEntry::Guidance(g) => g.erase(),
        }
    }
}
impl Erase for Value {
    fn erase(&mut self) {
        match self {
            Value::Number(n) => n.erase(),
            Value::Quantity(q) => q.erase(),
            Value::Ident(i) | Value::Str(i) => i.erase(),
            Value::Tuple(v, s) | Value::List(v, s) => {
                v.erase();
                s.erase();
            }
            Value::Range(a, b, s) => {
                a.erase();
                b.erase();
                s.erase();
            }
            Value::Timed(v, s) => {
                v.erase();
                s.erase();
            }
            Value::With(h, p, s) => {
                h.erase();
                p.erase();
                s.erase();
            }
            Value::Params(p, s) | Value::Block(p, s) => {
                p.erase();
                s.erase();
            }
            Value::Dist(d) => d.erase(),
        }
    }
}
impl Erase for Expr {
    fn erase(&mut self) {
        match self {
            Expr::Number(n) => n.erase(),
            Expr::Quantity(q) => q.erase(),
            Expr::Ident(i) => i.erase(),
            Expr::Tuple(v, s) => {
                v.erase();
                s.erase();
            }
            Expr::Neg(e, s) => {
                e.erase();
                s.erase();
            }
            Expr::Bin(_, a, b, s) => {
                a.erase();
                b.erase();
                s.erase();
            }
            Expr::Call(f, a, s) => {
                f.erase();
                a.erase();
                s.erase();
            }
        }
    }
}
impl Erase for Formula {
    fn erase(&mut self) {
        match self {
            Formula::Compare { lhs, op, rhs, span } => {
                lhs.erase();
                op.erase();
                rhs.erase();
                span.erase();
            }
            Formula::Not(f, s) => {
                f.erase();
                s.erase();
            }
            Formula::And(a, b, s) | Formula::Or(a, b, s) | Formula::Implies(a, b, s) => {
                a.erase();
                b.erase();
                s.erase();
            }
            Formula::Always { window, body, span }
            | Formula::Eventually { window, body, span }
            | Formula::Historically { window, body, span }
            | Formula::Once { window, body, span } => {
                window.erase();
                body.erase();
                span.erase();
            }
            Formula::Until {
                lhs,
                window,
                rhs,
                span,
            }
            | Formula::Since {
                lhs,
                window,
                rhs,
                span,
            } => {
                lhs.erase();
                window.erase();
                rhs.erase();
                span.erase();
            }
        }
    }
}
impl Erase for ProbBody {
    fn erase(&mut self) {
        match self {
            ProbBody::P {
                formula,
                op,
                threshold,
            } => {
                formula.erase();
                op.erase();
                threshold.erase();
            }
            ProbBody::Quantile { q, rule, op, value } => {
                q.erase();
                rule.erase();
                op.erase();
                value.erase();
            }
        }
    }
}
impl Erase for Selection {
    fn erase(&mut self) {
        match self {
            Selection::All(s) => s.erase(),
            Selection::Named(v, s) => {
                v.erase();
                s.erase();
            }
        }
    }
}
