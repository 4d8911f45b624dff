//! The lowering context: the diagnostic sink, block readers and value converters.
//!
//! Every converter returns `Option` and pushes a diagnostic when it returns `None`, so a caller
//! goes on with the next setting and one run reports every mistake.

use crate::limits::floors::{ANGLE_MAX_RAD, LENGTH_MAX_M};
use crate::units::{self, Dim, did_you_mean};
use crate::{Code, Diagnostic, Span, error};
use sortie_dsl::{Ident, Param, Value};

pub struct Cx<'s> {
    pub diags: Vec<Diagnostic>,
    pub src: &'s str,
    /// Byte offset of the start of each line (for `SourceLoc`s without rescanning the text).
    line_starts: Vec<usize>,
    /// What the Plan may cost ([`crate::limits`]).
    pub limits: crate::limits::Limits,
    /// Where each value the work estimate depends on was written.
    pub culprits: std::collections::HashMap<crate::limits::Culprit, Span>,
    /// The path of every value that may be uncertain, by its span ([`crate::paths`]).
    pub dist_paths: std::collections::HashMap<sortie_dsl::Span, String>,
    /// The uncertain values read so far: span, distribution (SI), nominal value.
    pub uncertain: Vec<(sortie_dsl::Span, sortie_plan::Distribution, f64)>,
}

impl std::fmt::Debug for Cx<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cx")
            .field("diags", &self.diags.len())
            .finish()
    }
}

pub fn sp(s: sortie_dsl::Span) -> Span {
    s.into()
}

/// A block's params by key, with unknown and repeated keys already reported.
#[derive(Debug)]
pub struct Block<'a> {
    params: Vec<&'a Param>,
    pub span: Span,
}

impl<'a> Block<'a> {
    /// Index params without reporting (when another reader already reported on them).
    pub fn quiet(params: &'a [Param]) -> Block<'a> {
        Block {
            params: params.iter().collect(),
            span: params.first().map(|p| sp(p.span)).unwrap_or_default(),
        }
    }

    pub fn get(&self, key: &str) -> Option<&'a Param> {
        self.params.iter().copied().find(|p| p.key.node == key)
    }
    pub fn value(&self, key: &str) -> Option<&'a Value> {
        self.get(key).map(|p| &p.value)
    }
    /// Every param with this key, in order (for repeatable keys).
    pub fn all<'b>(&'b self, key: &'b str) -> impl Iterator<Item = &'a Param> + 'b {
        self.params
            .iter()
            .copied()
            .filter(move |p| p.key.node == key)
    }
    pub fn has(&self, key: &str) -> bool {
        self.get(key).is_some()
    }
}

/// A converted number with the span it came from.
#[derive(Debug, Clone, Copy)]
pub struct Q {
    pub v: f64,
    pub span: Span,
}

impl<'s> Cx<'s> {
    pub fn new(src: &'s str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(src.match_indices('\n').map(|(i, _)| i + 1));
        Cx {
            diags: Vec::new(),
            src,
            line_starts,
            limits: crate::limits::Limits::default(),
            culprits: std::collections::HashMap::new(),
            dist_paths: std::collections::HashMap::new(),
            uncertain: Vec::new(),
        }
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = crate::diagnostic::clamp_to_char_boundary(self.src, offset);
        let line = self.line_starts.partition_point(|&s| s <= offset).max(1);
        let start = self.line_starts[line - 1];
        let col = self
            .src
            .get(start..offset)
            .map_or(offset - start, |t| t.chars().count())
            + 1;
        (line, col)
    }

    pub fn push(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    /// Index `params` by key. `known` lists every accepted key; `repeatable` keys may appear
    /// more than once (read them with [`Cx::all`]).
    pub fn block<'a>(
        &mut self,
        what: &str,
        span: Span,
        params: &'a [Param],
        known: &[&str],
    ) -> Block<'a> {
        self.block_rep(what, span, params, known, &[])
    }

    /// [`Cx::block`] where the `repeatable` keys may be given several times.
    pub fn block_rep<'a>(
        &mut self,
        what: &str,
        span: Span,
        params: &'a [Param],
        known: &[&str],
        repeatable: &[&str],
    ) -> Block<'a> {
        let mut seen: Vec<&'a Param> = Vec::new();
        for p in params {
            let key = p.key.node.as_str();
            if !known.contains(&key) {
                let mut d = error!(
                    Code::UnknownKeyword,
                    sp(p.key.span),
                    "unknown setting `{key}` in {what}"
                );
                d = match did_you_mean(key, known.iter().copied()) {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None => d.with_hint(format!("{what} accepts: {}", known.join(", "))),
                };
                self.push(d);
                continue;
            }
            if let Some(first) = seen
                .iter()
                .find(|q| q.key.node == key)
                .filter(|_| !repeatable.contains(&key))
            {
                self.push(
                    error!(
                        Code::DuplicateSetting,
                        sp(p.key.span),
                        "`{key}` is given twice in {what}"
                    )
                    .with_label(sp(first.key.span), "first given here")
                    .with_hint("remove one of them"),
                );
                continue;
            }
            seen.push(p);
        }
        Block { params: seen, span }
    }

    /// The value of a required key, or an `E0106` at the block.
    pub fn require<'a>(
        &mut self,
        b: &Block<'a>,
        key: &str,
        what: &str,
        example: &str,
    ) -> Option<&'a Value> {
        let v = b.value(key);
        if v.is_none() {
            self.push(
                error!(Code::Missing, b.span, "{what} needs `{key}`"; hint: "add e.g. `{example}`"),
            );
        }
        v
    }

    // --------------------------------------------------------------------------------------
    // Scalars
    // --------------------------------------------------------------------------------------

    fn finite(&mut self, v: f64, span: Span) -> Option<f64> {
        if v.is_finite() {
            Some(v)
        } else {
            self.push(error!(Code::NotFinite, span, "this number is not finite"; hint: "write a finite number"));
            None
        }
    }

    /// A quantity of dimension `want`, converted to SI. A bare number is accepted only when
    /// `want` is dimensionless.
    pub fn quantity(&mut self, v: &Value, want: Dim, what: &str) -> Option<Q> {
        match v {
            Value::Number(n) => {
                let span = sp(n.span);
                // A bare zero is zero in every unit: `velocity (0, 10 m/s)`.
                if want.is_none() || n.value() == 0.0 {
                    let x = self.finite(n.value(), span)?;
                    return Some(Q { v: x, span });
                }
                self.push(
                    error!(
                        Code::MissingUnit,
                        span, "{what} needs a unit: expected {want}, found a bare number"
                    )
                    .with_label(span, format!("add a unit of {want}"))
                    .with_hint(bare_number_hint(&n.text, n.value(), want)),
                );
                None
            }
            Value::Quantity(q) => {
                let span = sp(q.span);
                let unit = self.unit(&q.unit.node, sp(q.unit.span))?;
                if !compatible(unit.dim, want) {
                    self.push(mismatch(span, want, unit.dim, what));
                    return None;
                }
                let x = unit.to_si(self.finite(q.number.value(), sp(q.number.span))?);
                let x = self.finite(x, span)?;
                Some(Q { v: x, span })
            }
            Value::Dist(d) => self.distribution(d, want, what),
            other => {
                self.push(error!(
                    Code::DimensionMismatch,
                    sp(other.span()),
                    "{what}: expected {}, found {}",
                    want,
                    describe(other)
                ));
                None
            }
        }
    }

    /// An uncertain value: every argument checked as a quantity of dimension `want`; the
    /// distribution (SI) is recorded with the value's span, the nominal value returned (mean,
    /// midpoint, the mean clamped into a truncation, the first choice).
    fn distribution(&mut self, d: &sortie_dsl::Dist, want: Dim, what: &str) -> Option<Q> {
        use sortie_dsl::DistKind as K;
        use sortie_plan::Distribution as D;
        let span = sp(d.span);
        let (arity, form): (Option<usize>, &str) = match d.kind.node {
            K::Normal => (Some(2), "normal(mean, sd)"),
            K::Uniform => (Some(2), "uniform(lo, hi)"),
            K::TruncNormal => (Some(4), "truncnormal(mean, sd, lo, hi)"),
            K::Choice => (None, "choice(a, b, …)"),
        };
        if let Some(n) = arity
            && d.args.len() != n
        {
            self.push(
                error!(
                    Code::BadDistribution,
                    span,
                    "`{}` takes {n} arguments, found {}",
                    d.kind.node.as_str(),
                    d.args.len()
                )
                .with_hint(format!("write `{form}`")),
            );
            return None;
        }
        let names: &[&str] = match d.kind.node {
            K::Normal => &["mean", "standard deviation"],
            K::Uniform => &["lower bound", "upper bound"],
            K::TruncNormal => &["mean", "standard deviation", "lower bound", "upper bound"],
            K::Choice => &[],
        };
        let mut qs = Vec::with_capacity(d.args.len());
        for (i, a) in d.args.iter().enumerate() {
            let label = names.get(i).copied().unwrap_or("choice");
            qs.push(self.quantity(a, want, &format!("the {label} of {what}")));
        }
        let qs: Vec<Q> = qs.into_iter().collect::<Option<_>>()?;
        let v: Vec<f64> = qs.iter().map(|q| q.v).collect();
        let bad = |cx: &mut Self, at: Span, msg: String| {
            cx.push(
                error!(Code::BadDistribution, at, "{}", msg).with_hint(format!("write `{form}`")),
            );
            None
        };
        let (dist, nominal) = match d.kind.node {
            K::Normal | K::TruncNormal if v[1] <= 0.0 => {
                return bad(
                    self,
                    qs[1].span,
                    "the standard deviation must be positive".into(),
                );
            }
            K::Uniform if v[0] >= v[1] => {
                return bad(
                    self,
                    span,
                    "the lower bound must be below the upper bound".into(),
                );
            }
            K::TruncNormal if v[2] >= v[3] => {
                return bad(
                    self,
                    span,
                    "the lower bound must be below the upper bound".into(),
                );
            }
            K::Normal => (
                D::Normal {
                    mean: v[0],
                    sd: v[1],
                },
                v[0],
            ),
            K::Uniform => (D::Uniform { lo: v[0], hi: v[1] }, 0.5 * (v[0] + v[1])),
            K::TruncNormal => (
                D::TruncNormal {
                    mean: v[0],
                    sd: v[1],
                    lo: v[2],
                    hi: v[3],
                },
                v[0].clamp(v[2], v[3]),
            ),
            K::Choice => (D::Choice { values: v.clone() }, v[0]),
        };
        if !self.dist_paths.contains_key(&d.span) {
            self.push(
                error!(
                    Code::UncertainNotHere,
                    span, "{what} cannot be uncertain"
                )
                .with_hint("distributions stand for mission parameters (settings, map, vehicles, targets, teams); write a number here"),
            );
            return None;
        }
        if !self.uncertain.iter().any(|(s, _, _)| *s == d.span) {
            self.uncertain.push((d.span, dist, nominal));
        }
        Some(Q { v: nominal, span })
    }

    pub fn unit(&mut self, text: &str, span: Span) -> Option<units::Unit> {
        match units::parse_unit(text) {
            Ok(u) => Some(u),
            Err(e) => {
                let mut d = error!(Code::UnknownUnit, span, "unknown unit `{}`", text);
                let hint = did_you_mean(text, units::COMMON_UNITS.iter().copied())
                    .or_else(|| did_you_mean(&e.atom, units::known_atoms()));
                d = match hint {
                    Some(h) => d.with_hint(format!("did you mean `{h}`?")),
                    None => d.with_hint(format!(
                        "units are built from {}",
                        units::known_atoms().collect::<Vec<_>>().join(", ")
                    )),
                };
                self.push(d);
                None
            }
        }
    }

    /// A strictly positive quantity.
    pub fn positive(&mut self, v: &Value, want: Dim, what: &str) -> Option<Q> {
        let q = self.quantity(v, want, what)?;
        if q.v > 0.0 {
            Some(q)
        } else {
            self.push(error!(Code::NotPositive, q.span, "{what} must be positive"));
            None
        }
    }

    /// `q` unless its magnitude is below the resolution `floor` (SI, stated in `unit`), which is
    /// an `E0505` ([`crate::limits::floors`]). Zero passes: it is checked where it matters.
    pub fn at_least(&mut self, q: Q, floor: f64, what: &str, unit: &str) -> Option<Q> {
        if q.v == 0.0 || q.v.abs() >= floor {
            return Some(q);
        }
        self.push(
            error!(
                Code::Resolution,
                q.span,
                "{what} ({:e} {unit}) is below the resolution floor of {floor:e} {unit}",
                q.v
            )
            .with_hint("a value this small is almost always a typo in the exponent or the unit"),
        );
        None
    }

    /// `q` unless its magnitude is above `ceiling` (SI, stated in `unit`): an `E0505`.
    pub fn at_most(&mut self, q: Q, ceiling: f64, what: &str, unit: &str) -> Option<Q> {
        if q.v.abs() <= ceiling {
            return Some(q);
        }
        self.push(
            error!(
                Code::Resolution,
                q.span, "{what} ({:e} {unit}) is above the ceiling of {ceiling:e} {unit}", q.v
            )
            .with_hint("a value this large is almost always a typo in the exponent or the unit"),
        );
        None
    }

    /// A non-negative quantity.
    pub fn non_negative(&mut self, v: &Value, want: Dim, what: &str) -> Option<Q> {
        let q = self.quantity(v, want, what)?;
        if q.v >= 0.0 {
            Some(q)
        } else {
            self.push(error!(
                Code::OutOfRange,
                q.span, "{what} must not be negative"
            ));
            None
        }
    }

    /// A dimensionless number in `[lo, hi]`.
    pub fn number_in(&mut self, v: &Value, lo: f64, hi: f64, what: &str) -> Option<Q> {
        let q = self.quantity(v, Dim::NONE, what)?;
        if q.v >= lo && q.v <= hi {
            Some(q)
        } else {
            self.push(error!(
                Code::OutOfRange,
                q.span, "{what} must lie in [{lo}, {hi}], found {}", q.v
            ));
            None
        }
    }

    /// A whole number in `[lo, hi]`.
    pub fn integer(&mut self, v: &Value, lo: u64, hi: u64, what: &str) -> Option<u64> {
        let q = self.quantity(v, Dim::NONE, what)?;
        if q.v.fract() == 0.0 && q.v >= lo as f64 && q.v <= hi as f64 {
            Some(q.v as u64)
        } else {
            self.push(error!(
                Code::OutOfRange,
                q.span, "{what} must be a whole number in [{lo}, {hi}]"
            ));
            None
        }
    }

    /// An angle given as `heading` (math angle) or `bearing` (clockwise from north) → math angle.
    pub fn heading(&mut self, b: &Block<'_>, what: &str) -> Option<f64> {
        match (b.get("heading"), b.get("bearing")) {
            (Some(h), Some(br)) => {
                self.push(
                    error!(Code::DuplicateSetting, sp(br.key.span), "{what} has both `heading` and `bearing`")
                        .with_label(sp(h.key.span), "heading given here")
                        .with_hint("keep one: `heading` is from +x counter-clockwise, `bearing` clockwise from north"),
                );
                None
            }
            (Some(h), None) => self
                .quantity(&h.value, Dim::ANGLE, "a heading")
                .and_then(|q| self.at_most(q, ANGLE_MAX_RAD, "the heading", "rad"))
                .map(|q| q.v),
            (None, Some(br)) => self
                .quantity(&br.value, Dim::ANGLE, "a bearing")
                .and_then(|q| self.at_most(q, ANGLE_MAX_RAD, "the bearing", "rad"))
                .map(|q| bearing_to_heading(q.v)),
            (None, None) => {
                self.push(error!(Code::Missing, b.span, "{what} needs a `heading` (or `bearing`)"; hint: "add e.g. `heading 60 deg`"));
                None
            }
        }
    }

    // --------------------------------------------------------------------------------------
    // Structured values
    // --------------------------------------------------------------------------------------

    /// `(x, y)` with both components of dimension `want` (lengths within
    /// [`LENGTH_MAX_M`](crate::limits::floors::LENGTH_MAX_M)).
    pub fn point(&mut self, v: &Value, want: Dim, what: &str) -> Option<([f64; 2], Span)> {
        let items = self.tuple(v, 2, what)?;
        let x = self.quantity(&items[0], want, what);
        let y = self.quantity(&items[1], want, what);
        let (x, y) = if want == Dim::LENGTH {
            (
                x.and_then(|q| self.at_most(q, LENGTH_MAX_M, what, "m")),
                y.and_then(|q| self.at_most(q, LENGTH_MAX_M, what, "m")),
            )
        } else {
            (x, y)
        };
        Some(([x?.v, y?.v], sp(v.span())))
    }

    /// `(x, y, z)` lengths.
    pub fn point3(&mut self, v: &Value, what: &str) -> Option<[f64; 3]> {
        let items = self.tuple(v, 3, what)?;
        let q: Vec<Option<Q>> = items
            .iter()
            .map(|i| self.quantity(i, Dim::LENGTH, what))
            .collect();
        Some([q[0]?.v, q[1]?.v, q[2]?.v])
    }

    pub fn tuple<'a>(&mut self, v: &'a Value, n: usize, what: &str) -> Option<&'a [Value]> {
        match v {
            Value::Tuple(items, span) if items.len() == n => Some(items),
            Value::Tuple(items, span) => {
                self.push(error!(
                    Code::DimensionMismatch,
                    sp(*span),
                    "{what}: expected {n} components, found {}",
                    items.len()
                ));
                None
            }
            other => {
                let shape = if n == 2 { "(x, y)" } else { "(x, y, z)" };
                self.push(error!(
                    Code::DimensionMismatch,
                    sp(other.span()),
                    "{what}: expected a point {shape}, found {}",
                    describe(other)
                ));
                None
            }
        }
    }

    /// `a .. b` with both ends of dimension `want`; reports `a >= b` (or `a > b` when `allow_equal`).
    pub fn range(&mut self, v: &Value, want: Dim, what: &str, allow_equal: bool) -> Option<(Q, Q)> {
        let Value::Range(a, b, span) = v else {
            self.push(error!(
                Code::DimensionMismatch,
                sp(v.span()),
                "{what}: expected a range `a .. b`, found {}",
                describe(v)
            ));
            return None;
        };
        let lo = self.quantity(a, want, what);
        let hi = self.quantity(b, want, what);
        let (lo, hi) = (lo?, hi?);
        if want == Dim::LENGTH {
            let l = self.at_most(lo, LENGTH_MAX_M, what, "m");
            let h = self.at_most(hi, LENGTH_MAX_M, what, "m");
            l.zip(h)?;
        }
        if lo.v > hi.v || (lo.v == hi.v && !allow_equal) {
            self.push(
                error!(
                    Code::EmptyRange,
                    sp(*span),
                    "{what} is empty: the lower end is not below the upper end"
                )
                .with_label(lo.span, "lower end")
                .with_label(hi.span, "upper end")
                .with_hint("write the range as `low .. high`"),
            );
            return None;
        }
        Some((lo, hi))
    }

    pub fn ident<'a>(&mut self, v: &'a Value, what: &str) -> Option<&'a Ident> {
        match v {
            Value::Ident(i) => Some(i),
            other => {
                self.push(error!(
                    Code::DimensionMismatch,
                    sp(other.span()),
                    "{what}: expected a name, found {}",
                    describe(other)
                ));
                None
            }
        }
    }

    /// A name from a fixed set of keywords.
    pub fn keyword<'a>(&mut self, v: &'a Value, choices: &[&str], what: &str) -> Option<&'a str> {
        let i = self.ident(v, what)?;
        if choices.contains(&i.node.as_str()) {
            return Some(i.node.as_str());
        }
        let mut d = error!(
            Code::UnknownKeyword,
            sp(i.span),
            "unknown {what} `{}`",
            i.node
        );
        d = match did_you_mean(&i.node, choices.iter().copied()) {
            Some(s) => d.with_hint(format!("did you mean `{s}`?")),
            None => d.with_hint(format!("expected one of: {}", choices.join(", "))),
        };
        self.push(d);
        None
    }

    /// The list items of `[a, b, …]`.
    pub fn list<'a>(&mut self, v: &'a Value, what: &str) -> Option<&'a [Value]> {
        match v {
            Value::List(items, _) => Some(items),
            other => {
                self.push(error!(
                    Code::DimensionMismatch,
                    sp(other.span()),
                    "{what}: expected a list `[…]`, found {}",
                    describe(other)
                ));
                None
            }
        }
    }
}

/// `v`'s head value (if any) and its inline params: `start (x, y) heading …` is
/// `(Some((x, y)), [heading …])`, `sensor range … noise …` is `(None, [range …, noise …])`.
pub fn head_and_params(v: &Value) -> (Option<&Value>, &[Param]) {
    match v {
        Value::With(h, p, _) => (Some(h), p),
        Value::Params(p, _) | Value::Block(p, _) => (None, p),
        other => (Some(other), &[]),
    }
}

/// Math angle from a bearing (clockwise from north): ψ = π/2 − β, wrapped to (−π, π].
pub fn bearing_to_heading(b: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // One remainder, not repeated subtraction: `bearing 1e20 deg` must not loop (work bounded
    // for every input). The result is in [-π, π); map -π to π for (−π, π].
    let h = std::f64::consts::FRAC_PI_2 - b;
    if h > -PI && h <= PI {
        return h; // in range: the same bits as before
    }
    // One turn off: the same subtraction the loop did (same bits).
    if h > PI && h - TAU > -PI {
        return h - TAU;
    }
    if h <= -PI && h + TAU <= PI {
        return h + TAU;
    }
    let h = (h + PI).rem_euclid(TAU) - PI;
    if h <= -PI { h + TAU } else { h }
}

/// Radians are dimensionless in SI: an angle and a plain number are interchangeable once
/// checked (a bare literal where an angle belongs is caught before, as `E0203`).
pub fn compatible(a: Dim, b: Dim) -> bool {
    a.length == b.length && a.time == b.time
}

pub fn mismatch(span: Span, want: Dim, found: Dim, what: &str) -> Diagnostic {
    let mut d = error!(
        Code::DimensionMismatch,
        span, "expected {want}, found {found}"
    )
    .with_label(span, format!("this is {}", article(found)));
    d = d.with_hint(format!(
        "{what} takes {}, e.g. in {}",
        article(want),
        example_unit(want)
    ));
    d
}

fn article(d: Dim) -> String {
    let s = d.to_string();
    if s.starts_with("a ") {
        s
    } else if s.starts_with(['a', 'e', 'i', 'o', 'u']) {
        format!("an {s}")
    } else {
        format!("a {s}")
    }
}

/// The hint for a bare number where a quantity of `want` belongs: the number in the dimension's
/// base unit as written (a bare `1500` for a radius is most likely metres, never silently
/// kilometres), and where the number is large, the same value in the larger unit.
pub fn bare_number_hint(text: &str, v: f64, want: Dim) -> String {
    let short = |x: f64| {
        let s = format!("{x:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    let (base, big): (&str, Option<(&str, f64)>) = match want {
        Dim::LENGTH => ("m", Some(("km", 1000.0))),
        Dim::TIME => ("s", Some(("min", 60.0))),
        Dim::ANGLE => ("deg", None),
        Dim::SPEED => ("m/s", None),
        Dim::ACCEL => ("m/s^2", None),
        Dim::TURN_RATE => ("deg/s", None),
        Dim::DENSITY => ("/km^2", None),
        Dim::RATE => ("/s", None),
        _ => return format!("write e.g. `{text} {}`", example_unit(want)),
    };
    match big {
        Some((u, k)) if v.abs() >= k => format!(
            "write `{text} {base}` or `{} {u}`: a bare number has no unit",
            short(v / k)
        ),
        _ => format!("write e.g. `{text} {base}`: a bare number has no unit"),
    }
}

pub fn example_unit(d: Dim) -> String {
    match d {
        Dim::LENGTH => "km".into(),
        Dim::TIME => "s".into(),
        Dim::ANGLE => "deg".into(),
        Dim::SPEED => "km/h".into(),
        Dim::ACCEL => "m/s^2".into(),
        Dim::TURN_RATE => "deg/s".into(),
        Dim::DENSITY => "/km^2".into(),
        Dim::RATE => "/s".into(),
        other => other.si_unit(),
    }
}

pub fn describe(v: &Value) -> &'static str {
    match v {
        Value::Number(_) => "a number",
        Value::Quantity(_) => "a quantity",
        Value::Ident(_) => "a name",
        Value::Str(_) => "a string",
        Value::Tuple(..) => "a tuple",
        Value::List(..) => "a list",
        Value::Range(..) => "a range",
        Value::Timed(..) => "a timed value",
        Value::With(..) | Value::Params(..) => "settings",
        Value::Block(..) => "a block",
        Value::Dist(_) => "a distribution",
    }
}

/// `Option<Option<T>>` read as "absent, or present and valid": absent → `Some(None)`, present and
/// valid → `Some(Some(x))`, present but reported → `None`.
pub trait Lift<T> {
    fn lift(self) -> Option<Option<T>>;
}

impl<T> Lift<T> for Option<Option<T>> {
    fn lift(self) -> Option<Option<T>> {
        match self {
            None => Some(None),
            Some(None) => None,
            Some(Some(x)) => Some(Some(x)),
        }
    }
}
