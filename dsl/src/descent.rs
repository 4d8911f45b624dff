//! Text → AST without pest: a hand-written recursive-descent reading of `mission.pest`, rule for
//! rule, for speed (the compiler benchmark's 1 MB spec parses ~7× faster than with pest).
//!
//! The contract is narrow: [`parse`] returns `Some(tree)` only where pest's parse (plus the
//! builder in `parse.rs`) gives exactly that tree, spans included; anything else — a syntax
//! error, an expression deeper than the builder accepts, a case this reader does not vouch for —
//! is `None`, and the caller runs pest, whose result (tree or errors) is then the answer. So
//! pest stays the definition of the language and the only source of syntax errors, and this
//! reader can only make a parse faster, never change it. `dsl/tests/props.rs` checks that
//! `parse` equals the pest-only parse on generated missions, the corpus and mutations of it, and
//! that this reader accepts every file of the corpus.
//!
//! How it mirrors pest (the parts that decide spans):
//! - Each function is one grammar rule, takes the position where pest would try it and returns
//!   the node with the position where pest's match ends. Functions have no side effects, so an
//!   ordered choice `a | b` is "try `a`, else `b`" and PEG's backtracking comes for free.
//! - Between the elements of a non-atomic sequence pest skips whitespace and comments
//!   ([`P::skip`]). A skip before an optional (`?`) or repeated (`*`) element that matches
//!   nothing stays consumed, so such a rule's span runs on over the trivia after its last token
//!   (`waypoint`, `zone`, `check`, `speed_sub`, a single `v at t`, …); the skip before a further
//!   repetition that fails is undone. [`P::opt`] and [`P::rep`] do exactly that.
//! - Expressions and formulas use the builder's "tight" spans (up to the last token): their
//!   functions return both ends, `(node, pest end, last token end)`.
//! - The builder refuses trees deeper than [`MAX_TREE_DEPTH`]; the same depths are counted
//!   here and a tree near the limit gives up (the builder's error then comes from the pest run).

use crate::ast::{
    BinOp, Bound, Check, CmpOp, Expr, Formula, Guidance, Ident, Item, Law, LawVar, Map, MapEntry,
    Mission, Number, Param, Phase, Predict, Property, Quantity, Rule, Selection, Span, Spanned,
    Str, Strategy, Target, TargetEntry, Team, TeamKind, Terrain, Threat, ThreatKind, Timed, Uav,
    UavEntry, Value, Window, Zone, ZoneShape,
};
use crate::parse::MAX_TREE_DEPTH;
use crate::tree::{self, Prefix};

/// Depth at which this reader gives up; below the builder's limit, so that every tree the
/// builder refuses is refused here first.
const LIMIT: usize = MAX_TREE_DEPTH - 4;

/// The mission, when this reader vouches for it. Comments are not collected (`parse.rs` scans
/// for them) and the span runs from 0 to the end of the text, as pest's `mission` rule does.
pub(crate) fn parse(src: &str) -> Option<Mission> {
    // Uncertain values and probabilistic rules (issue 11) are read by pest only: a text that
    // may hold one is not vouched for. A false alarm (the word in a comment or a name) only
    // costs the pest parse.
    if may_be_uncertain(src) {
        return None;
    }
    let mut p = P {
        s: src,
        b: src.as_bytes(),
        aborted: false,
    };
    let m = p.mission();
    if p.aborted { None } else { m }
}

/// Whether `src` may hold a distribution (`normal(`, …), a `P(` or `quantile` rule, or a
/// `with probability` check.
fn may_be_uncertain(src: &str) -> bool {
    [
        "normal",
        "truncnormal",
        "uniform",
        "choice",
        "P",
        "quantile",
        "probability",
    ]
    .iter()
    .any(|w| {
        src.match_indices(w).any(|(at, _)| {
            let rest = src[at + w.len()..].trim_start_matches([' ', '\t']);
            let prev_ok = at == 0 || !ident_char(src.as_bytes()[at - 1]);
            prev_ok && (rest.starts_with('(') || *w == "quantile" || *w == "probability")
        })
    })
}

/// A match: the node and where pest's match of the rule ends.
type M<T> = Option<(T, usize)>;
/// An expression or formula match: node, pest end, end of its last token.
type E<T> = Option<(T, usize, usize)>;

struct P<'a> {
    s: &'a str,
    b: &'a [u8],
    /// Set when this reader will not vouch for the result (depth limit).
    aborted: bool,
}

#[inline]
fn ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// Two-word keys (`multi_key`), in the grammar's order.
const MULTI_KEYS: [(&str, &str); 17] = [
    ("turn", "rate"),
    ("dynamics", "step"),
    ("estimation", "period"),
    ("heading", "points"),
    ("speed", "points"),
    ("search", "points"),
    ("formation", "angle"),
    ("radius", "step"),
    ("gradient", "threshold"),
    ("small", "disk"),
    ("phase", "gain"),
    ("predictive", "range"),
    ("vertical", "accel"),
    ("output", "step"),
    ("pdf", "subset"),
    ("lost", "at"),
    ("communication", "range"),
];

const RESERVED: [&str; 11] = [
    "guidance", "threat", "zone", "map", "target", "uav", "terrain", "predict", "rule", "check",
    "mission",
];

const CLAUSE_WORDS: [&str; 11] = [
    "start",
    "response",
    "sensor",
    "link",
    "estimator",
    "collision",
    "grid",
    "peak",
    "disk",
    "kd",
    "smoothing",
];

impl<'a> P<'a> {
    // ---------------------------------------------------------------------------- lexical

    #[inline]
    fn at(&self, i: usize) -> u8 {
        self.b.get(i).copied().unwrap_or(0)
    }

    #[inline]
    fn starts(&self, i: usize, lit: &[u8]) -> bool {
        self.b.get(i..i + lit.len()) == Some(lit)
    }

    #[inline]
    fn lit(&self, i: usize, lit: &[u8]) -> Option<usize> {
        self.starts(i, lit).then_some(i + lit.len())
    }

    #[inline]
    fn byte(&self, i: usize, c: u8) -> Option<usize> {
        (self.at(i) == c).then_some(i + 1)
    }

    /// `word ~ !ident_char` (the grammar's keywords).
    #[inline]
    fn kw(&self, i: usize, word: &[u8]) -> Option<usize> {
        let e = self.lit(i, word)?;
        (!ident_char(self.at(e))).then_some(e)
    }

    /// `(w1 | w2 | …) ~ !ident_char`: the first alternative that matches, then the check (PEG
    /// does not retry another alternative when the check fails).
    fn kw_of(&self, i: usize, words: &[&str], no_hyphen: bool) -> Option<usize> {
        let w = words.iter().find(|w| self.starts(i, w.as_bytes()))?;
        let e = i + w.len();
        let c = self.at(e);
        (!(ident_char(c) || (no_hyphen && c == b'-'))).then_some(e)
    }

    /// `WHITESPACE*`: spaces, tabs, line breaks, `//` and `/* */` comments. An unterminated
    /// `/*` is not whitespace (pest's rule fails there), so the skip stops at its `/`.
    fn skip(&self, mut i: usize) -> usize {
        let b = self.b;
        while i < b.len() {
            match b[i] {
                b' ' | b'\t' | b'\n' | b'\r' => i += 1,
                b'/' if b.get(i + 1) == Some(&b'/') => {
                    i += 2;
                    while i < b.len() && b[i] != b'\n' {
                        i += 1;
                    }
                }
                b'/' if b.get(i + 1) == Some(&b'*') => match self.s[i + 2..].find("*/") {
                    Some(k) => i += 2 + k + 2,
                    None => return i,
                },
                _ => return i,
            }
        }
        i
    }

    /// `hspace = (" " | "\t")*`
    #[inline]
    fn hspace(&self, mut i: usize) -> usize {
        while matches!(self.at(i), b' ' | b'\t') {
            i += 1;
        }
        i
    }

    /// `e?` in a non-atomic sequence after a match ending at `prev`: the skip stays consumed
    /// when `e` fails.
    #[inline]
    fn opt<T>(&mut self, prev: usize, f: fn(&mut Self, usize) -> M<T>) -> (Option<T>, usize) {
        let i = self.skip(prev);
        match f(self, i) {
            Some((x, e)) => (Some(x), e),
            None => (None, i),
        }
    }

    /// `e*` in a non-atomic sequence after a match ending at `prev`: the first skip stays, the
    /// skip before a failed further repetition is undone.
    fn rep<T>(&mut self, prev: usize, f: fn(&mut Self, usize) -> M<T>) -> (Vec<T>, usize) {
        let mut end = self.skip(prev);
        let mut cur = end;
        let mut out = vec![];
        while let Some((x, e)) = f(self, cur) {
            out.push(x);
            end = e;
            cur = self.skip(e);
        }
        (out, end)
    }

    fn spanned(&self, s: usize, e: usize) -> Ident {
        Spanned::new(self.s[s..e].to_string(), Span::new(s, e))
    }

    fn ident_end(&self, i: usize) -> Option<usize> {
        let c = self.at(i);
        if !(c.is_ascii_alphabetic() || c == b'_') {
            return None;
        }
        let mut j = i + 1;
        loop {
            let c = self.at(j);
            if ident_char(c) {
                j += 1;
            } else if c == b'-' && self.at(j + 1).is_ascii_alphabetic() {
                j += 2;
            } else {
                return Some(j);
            }
        }
    }

    fn ident(&mut self, i: usize) -> M<Ident> {
        let e = self.ident_end(i)?;
        Some((self.spanned(i, e), e))
    }

    /// `dim_word = ASCII_DIGIT ~ "d" ~ !ident_char`
    fn dim_word_end(&self, i: usize) -> Option<usize> {
        (self.at(i).is_ascii_digit() && self.at(i + 1) == b'd' && !ident_char(self.at(i + 2)))
            .then_some(i + 2)
    }

    /// `word = dim_word | ident`, as an identifier.
    fn word(&mut self, i: usize) -> M<Value> {
        let e = self.dim_word_end(i).or_else(|| self.ident_end(i))?;
        Some((Value::Ident(self.spanned(i, e)), e))
    }

    fn digits(&self, i: usize) -> Option<usize> {
        let mut j = i;
        while self.at(j).is_ascii_digit() {
            j += 1;
        }
        (j > i).then_some(j)
    }

    /// `digits ~ ("." ~ digits)? ~ (^"e" ~ ("+" | "-")? ~ digits)?`
    fn unsigned_end(&self, i: usize) -> Option<usize> {
        let mut j = self.digits(i)?;
        if self.at(j) == b'.'
            && let Some(k) = self.digits(j + 1)
        {
            j = k;
        }
        if matches!(self.at(j), b'e' | b'E') {
            let k = if matches!(self.at(j + 1), b'+' | b'-') {
                j + 2
            } else {
                j + 1
            };
            if let Some(k) = self.digits(k) {
                j = k;
            }
        }
        Some(j)
    }

    /// `number = "-"? ~ unsigned_body`
    fn number_end(&self, i: usize) -> Option<usize> {
        let j = if self.at(i) == b'-' { i + 1 } else { i };
        self.unsigned_end(j)
    }

    /// `unit_atom ~ ("^" ~ ASCII_DIGIT+)?`
    fn unit_factor(&self, i: usize) -> Option<usize> {
        let j = match self.at(i) {
            b'k' if matches!(self.at(i + 1), b'm' | b't') => i + 2,
            b'm' if self.starts(i + 1, b"in") => i + 3,
            b'm' | b's' | b'h' => i + 1,
            b'd' => self.lit(i, b"deg")?,
            b'f' => self.lit(i, b"ft")?,
            b'r' => self.lit(i, b"rad")?,
            b'n' => self.lit(i, b"nmi")?,
            _ => return None,
        };
        if self.at(j) == b'^'
            && let Some(k) = self.digits(j + 1)
        {
            return Some(k);
        }
        Some(j)
    }

    /// `unit = (unit_factor ~ ("/" ~ unit_factor)* | ("/" ~ unit_factor)+) ~ !ident_char`
    fn unit_end(&self, i: usize) -> Option<usize> {
        let mut j = match self.unit_factor(i) {
            Some(j) => j,
            None => {
                let j = self.byte(i, b'/')?;
                self.unit_factor(j)?
            }
        };
        while self.at(j) == b'/'
            && let Some(k) = self.unit_factor(j + 1)
        {
            j = k;
        }
        (!ident_char(self.at(j))).then_some(j)
    }

    /// `number_rule ~ hspace ~ unit_rule` (`quantity`, `quantity_u`, `step_count`).
    fn quantity_with(
        &self,
        i: usize,
        number: fn(&Self, usize) -> Option<usize>,
        unit: fn(&Self, usize) -> Option<usize>,
    ) -> M<Quantity> {
        let n = number(self, i)?;
        let u = self.hspace(n);
        let e = unit(self, u)?;
        let q = Quantity {
            number: Number {
                text: self.s[i..n].to_string(),
                span: Span::new(i, n),
            },
            unit: self.spanned(u, e),
            span: Span::new(i, e),
        };
        Some((q, e))
    }

    /// `scalar = quantity | number`
    fn scalar(&mut self, i: usize) -> M<Value> {
        if let Some((q, e)) = self.quantity_with(i, Self::number_end, Self::unit_end) {
            return Some((Value::Quantity(q), e));
        }
        let e = self.number_end(i)?;
        let n = Number {
            text: self.s[i..e].to_string(),
            span: Span::new(i, e),
        };
        Some((Value::Number(n), e))
    }

    /// `string = "\"" ~ (("\\" ~ ("\"" | "\\")) | (!("\"" | "\\" | "\n") ~ ANY))* ~ "\""`
    fn string(&mut self, i: usize) -> M<Str> {
        let mut j = self.byte(i, b'"')?;
        let mut out = String::new();
        let mut run = j;
        loop {
            match *self.b.get(j)? {
                b'"' => break,
                b'\\' if matches!(self.at(j + 1), b'"' | b'\\') => {
                    out.push_str(&self.s[run..j]);
                    run = j + 1;
                    j += 2;
                }
                b'\\' | b'\n' => return None,
                _ => j += 1,
            }
        }
        out.push_str(&self.s[run..j]);
        Some((Spanned::new(out, Span::new(i, j + 1)), j + 1))
    }

    // ---------------------------------------------------------------------------- values

    /// `tuple = "(" ~ scalar ~ ("," ~ scalar)* ~ ")"`
    fn tuple(&mut self, i: usize) -> M<Value> {
        let j = self.byte(i, b'(')?;
        let j = self.skip(j);
        let (first, mut j) = self.scalar(j)?;
        // Most tuples are points (x, y): sized for two, not grown from one to four (a
        // 10,000-threat map holds 20,000 of them: issue 16).
        let mut items = Vec::with_capacity(2);
        items.push(first);
        loop {
            let k = self.skip(j);
            let Some(k) = self.byte(k, b',') else { break };
            let k = self.skip(k);
            let Some((v, e)) = self.scalar(k) else { break };
            items.push(v);
            j = e;
        }
        let j = self.skip(j);
        let e = self.byte(j, b')')?;
        Some((Value::Tuple(items, Span::new(i, e)), e))
    }

    /// `range = scalar ~ ".." ~ scalar`
    fn range(&mut self, i: usize) -> M<Value> {
        let (a, j) = self.scalar(i)?;
        let j = self.skip(j);
        let j = self.lit(j, b"..")?;
        let j = self.skip(j);
        let (b, e) = self.scalar(j)?;
        Some((Value::Range(Box::new(a), Box::new(b), Span::new(i, e)), e))
    }

    /// `tuple | scalar`
    fn tuple_or_scalar(&mut self, i: usize) -> M<Value> {
        self.tuple(i).or_else(|| self.scalar(i))
    }

    /// `hspace ~ kw_at ~ hspace ~ scalar`: the time of a keyframe.
    fn at_time(&mut self, i: usize) -> M<Value> {
        let j = self.hspace(i);
        let j = self.kw(j, b"at")?;
        let j = self.hspace(j);
        self.scalar(j)
    }

    /// `timed = (tuple | scalar) ~ hspace ~ kw_at ~ hspace ~ scalar`
    fn timed(&mut self, i: usize) -> M<Timed> {
        let (value, j) = self.tuple_or_scalar(i)?;
        let (at, e) = self.at_time(j)?;
        Some((
            Timed {
                value,
                at,
                span: Span::new(i, e),
            },
            e,
        ))
    }

    /// `led_value = tuple ~ timed_tail? | scalar ~ (timed_tail | range_tail)?`
    fn led_value(&mut self, i: usize) -> M<Value> {
        let (head, j, may_range) = match self.tuple(i) {
            Some((t, j)) => (t, j, false),
            None => {
                let (s, j) = self.scalar(i)?;
                (s, j, true)
            }
        };
        // timed_tail = hspace ~ kw_at ~ hspace ~ scalar ~ timed_more
        if let Some((at, j)) = self.at_time(j) {
            let first = Timed {
                span: head.span().join(at.span()),
                value: head,
                at,
            };
            let mut keys = vec![first];
            // timed_more = WHITESPACE* ~ ("," ~ &(tuple | scalar) ~ timed)*  (the lookahead is
            // implied by `timed`)
            let mut end = self.skip(j);
            loop {
                let k = self.skip(end);
                let Some(k) = self.byte(k, b',') else { break };
                let k = self.skip(k);
                let Some((t, e)) = self.timed(k) else { break };
                keys.push(t);
                end = e;
            }
            return Some((Value::Timed(keys, Span::new(i, end)), end));
        }
        if may_range {
            // range_tail = WHITESPACE* ~ ".." ~ scalar
            let k = self.skip(j);
            if let Some(k) = self.lit(k, b"..") {
                let k = self.skip(k);
                if let Some((b, e)) = self.scalar(k) {
                    return Some((
                        Value::Range(Box::new(head), Box::new(b), Span::new(i, e)),
                        e,
                    ));
                }
            }
        }
        Some((head, j))
    }

    /// `waypoint = tuple ~ (sub_within ~ scalar)? ~ (sub_between ~ range)?`
    fn waypoint(&mut self, i: usize) -> M<Value> {
        let (head, j) = self.tuple(i)?;
        let mut subs = vec![];
        let mut end = self.skip(j);
        if let Some(k) = self.kw(end, b"within") {
            let v = self.skip(k);
            if let Some((v, e)) = self.scalar(v) {
                subs.push(self.sub_of(end, k, v));
                end = e;
            }
        }
        end = self.skip(end);
        if let Some(k) = self.kw(end, b"between") {
            let v = self.skip(k);
            if let Some((v, e)) = self.range(v) {
                subs.push(self.sub_of(end, k, v));
                end = e;
            }
        }
        if subs.is_empty() {
            Some((head, end))
        } else {
            Some((Value::With(Box::new(head), subs, Span::new(i, end)), end))
        }
    }

    /// A waypoint's sub-param: key `src[k0..k1]` (span key ∪ value, as the builder joins them).
    fn sub_of(&self, k0: usize, k1: usize, value: Value) -> Param {
        let key = self.spanned(k0, k1);
        let span = key.span.join(value.span());
        Param { key, value, span }
    }

    /// `list_item = timed | waypoint | range | dim_word | scalar | string | ident`
    fn list_item(&mut self, i: usize) -> M<Value> {
        if let Some((t, e)) = self.timed(i) {
            let span = t.span;
            return Some((Value::Timed(vec![t], span), e));
        }
        if let Some(r) = self.waypoint(i) {
            return Some(r);
        }
        if let Some(r) = self.range(i) {
            return Some(r);
        }
        if let Some(e) = self.dim_word_end(i) {
            return Some((Value::Ident(self.spanned(i, e)), e));
        }
        if let Some(r) = self.scalar(i) {
            return Some(r);
        }
        if let Some((s, e)) = self.string(i) {
            return Some((Value::Str(s), e));
        }
        let (id, e) = self.ident(i)?;
        Some((Value::Ident(id), e))
    }

    /// `list = "[" ~ (list_item ~ ("," ~ list_item)* ~ ","?)? ~ "]"`
    fn list(&mut self, i: usize) -> M<Value> {
        let mut j = self.byte(i, b'[')?;
        j = self.skip(j);
        let mut items = vec![];
        if let Some((v, e)) = self.list_item(j) {
            items.push(v);
            j = e;
            loop {
                let k = self.skip(j);
                let Some(k) = self.byte(k, b',') else { break };
                let k = self.skip(k);
                let Some((v, e)) = self.list_item(k) else {
                    break;
                };
                items.push(v);
                j = e;
            }
            let k = self.skip(j);
            j = self.byte(k, b',').unwrap_or(k);
        }
        let j = self.skip(j);
        let e = self.byte(j, b']')?;
        Some((Value::List(items, Span::new(i, e)), e))
    }

    /// `block = "{" ~ params ~ "}"`
    fn block(&mut self, i: usize) -> M<Value> {
        let (params, e) = self.braced(i, Self::param)?;
        Some((Value::Block(params, Span::new(i, e)), e))
    }

    /// `value = dim_word | led_value | list | string | block | ident`
    fn value(&mut self, i: usize) -> M<Value> {
        if let Some(e) = self.dim_word_end(i) {
            return Some((Value::Ident(self.spanned(i, e)), e));
        }
        match self.at(i) {
            b'[' => self.list(i),
            b'"' => self.string(i).map(|(s, e)| (Value::Str(s), e)),
            b'{' => self.block(i),
            b'(' | b'-' | b'0'..=b'9' => self.led_value(i),
            _ => self.ident(i).map(|(id, e)| (Value::Ident(id), e)),
        }
    }

    /// `"{" ~ (entry ~ ","?)* ~ "}"` (`params` and the typed blocks' entry lists).
    fn braced<T>(&mut self, i: usize, entry: fn(&mut Self, usize) -> M<T>) -> M<Vec<T>> {
        self.braced_sized(i, entry, false)
    }

    /// [`P::braced`]; with `long`, a list that reaches 64 entries reserves one entry per line
    /// of the rest of the text (a map of 10,000 threats, one per line, is then allocated once
    /// instead of doubled fourteen times: issue 16). Only the capacity differs.
    fn braced_sized<T>(
        &mut self,
        i: usize,
        entry: fn(&mut Self, usize) -> M<T>,
        long: bool,
    ) -> M<Vec<T>> {
        let mut j = self.byte(i, b'{')?;
        let mut out = vec![];
        loop {
            j = self.skip(j);
            if self.aborted {
                return None;
            }
            let Some((x, e)) = entry(self, j) else { break };
            if long && out.len() == 64 {
                let lines = self.b[e..].iter().filter(|&&c| c == b'\n').count();
                out.reserve(lines.min(1 << 16));
            }
            out.push(x);
            j = self.skip(e);
            if self.at(j) == b',' {
                j += 1;
            }
        }
        let e = self.byte(j, b'}')?;
        Some((out, e))
    }

    // ---------------------------------------------------------------------------- params

    /// `key = multi_key | !reserved ~ ident`
    fn key(&mut self, i: usize) -> M<Ident> {
        // multi_key: the first alternative whose words match, then `!ident_char`.
        for (a, b) in MULTI_KEYS {
            if !self.starts(i, a.as_bytes()) {
                continue;
            }
            let j = self.hspace(i + a.len());
            if !self.starts(j, b.as_bytes()) {
                continue;
            }
            let e = j + b.len();
            if ident_char(self.at(e)) {
                break;
            }
            let mut key = String::with_capacity(a.len() + 1 + b.len());
            key.push_str(&self.s[i..i + a.len()]);
            if j > i + a.len() {
                key.push(' ');
            }
            key.push_str(&self.s[j..e]);
            return Some((Spanned::new(key, Span::new(i, e)), e));
        }
        if self.kw_of(i, &RESERVED, true).is_some() {
            return None;
        }
        self.ident(i)
    }

    /// `param = &(ASCII_ALPHA | "_") ~ (&clause_word ~ (clauses) | key ~ value)`
    fn param(&mut self, i: usize) -> M<Param> {
        let c = self.at(i);
        if !(c.is_ascii_alphabetic() || c == b'_') {
            return None;
        }
        if self.kw_of(i, &CLAUSE_WORDS, false).is_some()
            && let Some(r) = self.clause(i)
        {
            return Some(r);
        }
        self.key_value(i)
    }

    /// `key ~ value`
    fn key_value(&mut self, i: usize) -> M<Param> {
        let (key, j) = self.key(i)?;
        let j = self.skip(j);
        let (value, e) = self.value(j)?;
        Some((
            Param {
                key,
                value,
                span: Span::new(i, e),
            },
            e,
        ))
    }

    /// `kw ~ v` with the sub-key one of `kws` (`!ident_char` after it) and the value read by `v`.
    fn sub_with(
        &mut self,
        i: usize,
        kws: &[&str],
        v: fn(&mut Self, usize) -> M<Value>,
    ) -> M<Param> {
        let k = self.kw_of(i, kws, false)?;
        let j = self.skip(k);
        let (value, e) = v(self, j)?;
        let param = Param {
            key: self.spanned(i, k),
            value,
            span: Span::new(i, e),
        };
        Some((param, e))
    }

    fn alt_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["alt"], Self::scalar)
    }
    fn dir_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["heading", "bearing"], Self::scalar)
    }
    /// `speed_sub = speed_kw ~ scalar ~ !".."` (the skip before the lookahead is part of it).
    fn speed_sub(&mut self, i: usize) -> M<Param> {
        let (mut p, e) = self.sub_with(i, &["speed"], Self::scalar)?;
        let e = self.skip(e);
        if self.starts(e, b"..") {
            return None;
        }
        p.span = Span::new(i, e);
        Some((p, e))
    }
    fn heading_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["heading"], Self::scalar)
    }
    /// `heading_sub ~ ","?`
    fn heading_sub_comma(&mut self, i: usize) -> M<Param> {
        let (p, e) = self.heading_sub(i)?;
        let k = self.skip(e);
        Some((p, self.byte(k, b',').unwrap_or(k)))
    }
    fn range_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["range"], Self::scalar)
    }
    fn noise_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["noise"], Self::scalar)
    }
    fn step_count_or_scalar(&mut self, i: usize) -> M<Value> {
        fn step_unit(p: &P<'_>, i: usize) -> Option<usize> {
            let e = p.lit(i, b"steps").or_else(|| p.lit(i, b"step"))?;
            (!ident_char(p.at(e))).then_some(e)
        }
        match self.quantity_with(i, Self::number_end, step_unit) {
            Some((q, e)) => Some((Value::Quantity(q), e)),
            None => self.scalar(i),
        }
    }
    fn delay_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["delay"], Self::step_count_or_scalar)
    }
    fn count_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["window", "batch", "noise", "q"], Self::scalar)
    }
    fn radius_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["radius"], Self::scalar)
    }
    fn form_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["form"], Self::word)
    }
    fn xyz_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["x", "y", "z"], Self::range)
    }
    /// `","? ~ xyz_sub` (the repeated part of `area` and `grid`).
    fn comma_xyz_sub(&mut self, i: usize) -> M<Param> {
        let j = self.byte(i, b',').unwrap_or(i);
        let j = self.skip(j);
        self.xyz_sub(j)
    }
    fn height_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["height"], Self::scalar)
    }
    fn extent_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["extent"], Self::tuple)
    }
    fn disk_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["init", "min", "max", "overlap"], Self::scalar)
    }
    fn towards_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["towards"], Self::scalar)
    }
    fn away_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["away"], Self::scalar)
    }
    fn s_alpha_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["alpha"], Self::scalar)
    }
    fn s_iter_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["iterations"], Self::scalar)
    }
    fn center_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["center"], Self::tuple)
    }
    fn active_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["active"], Self::range)
    }
    fn margin_sub(&mut self, i: usize) -> M<Param> {
        self.sub_with(i, &["margin"], Self::scalar)
    }
    /// `sub_param = sub_key ~ value`, `sub_key = ("within" | …) ~ !(ident_char | "-")`
    fn sub_param(&mut self, i: usize) -> M<Param> {
        let k = self.kw_of(i, &["within", "dmod", "tau", "hmd", "margin"], true)?;
        let j = self.skip(k);
        let (value, e) = self.value(j)?;
        let param = Param {
            key: self.spanned(i, k),
            value,
            span: Span::new(i, e),
        };
        Some((param, e))
    }

    /// `xyz_sub ~ (","? ~ xyz_sub)*` after the keyword ending at `k`.
    fn xyz_subs(&mut self, k: usize) -> Option<(Vec<Param>, usize)> {
        let j = self.skip(k);
        let (first, e) = self.xyz_sub(j)?;
        let (more, e) = self.rep(e, Self::comma_xyz_sub);
        let mut subs = vec![first];
        subs.extend(more);
        Some((subs, e))
    }

    /// The clauses (`start`, `response`, …): a keyword, an optional head, fixed sub-params; as
    /// the builder's `clause` turns them into a param.
    fn clause(&mut self, i: usize) -> M<Param> {
        let w = self.kw_of(i, &CLAUSE_WORDS, false)?;
        let word = &self.b[i..w];
        let mut head = None;
        let mut subs = vec![];
        let end;
        match word {
            b"start" => {
                let j = self.skip(w);
                let (t, e) = self.tuple(j)?;
                head = Some(t);
                let (a, e) = self.opt(e, Self::alt_sub);
                let (d, e) = self.opt(e, Self::dir_sub);
                let (s, e) = self.opt(e, Self::speed_sub);
                subs.extend([a, d, s].into_iter().flatten());
                end = e;
            }
            b"response" => {
                let (h, e) = self.opt(w, Self::heading_sub_comma);
                let (s, e) = self.opt(e, Self::speed_sub);
                subs.extend([h, s].into_iter().flatten());
                end = e;
            }
            b"sensor" => {
                let (r, e) = self.opt(w, Self::range_sub);
                let (n, e) = self.opt(e, Self::noise_sub);
                subs.extend([r, n].into_iter().flatten());
                end = e;
            }
            b"link" => {
                let (r, e) = self.opt(w, Self::range_sub);
                let (d, e) = self.opt(e, Self::delay_sub);
                subs.extend([r, d].into_iter().flatten());
                end = e;
            }
            b"estimator" => {
                let j = self.skip(w);
                let (h, e) = self.word(j)?;
                head = Some(h);
                let (c, e) = self.rep(e, Self::count_sub);
                subs.extend(c);
                end = e;
            }
            b"collision" => {
                let j = self.skip(w);
                let (r, e) = self.radius_sub(j)?;
                let (f, e) = self.opt(e, Self::form_sub);
                subs.push(r);
                subs.extend(f);
                end = e;
            }
            b"grid" => {
                let (s, e) = self.xyz_subs(w)?;
                subs = s;
                end = e;
            }
            b"peak" => {
                let j = self.skip(w);
                let (t, e) = self.tuple(j)?;
                head = Some(t);
                let j = self.skip(e);
                let (h, e) = self.height_sub(j)?;
                let j = self.skip(e);
                let (x, e) = self.extent_sub(j)?;
                subs.extend([h, x]);
                end = e;
            }
            b"disk" => {
                let j = self.skip(w);
                let (id, e) = self.ident(j)?;
                head = Some(Value::Ident(id));
                let (d, e) = self.rep(e, Self::disk_sub);
                subs = d;
                end = e;
            }
            b"kd" => {
                let (t, e) = self.opt(w, Self::towards_sub);
                let (a, e) = self.opt(e, Self::away_sub);
                subs.extend([t, a].into_iter().flatten());
                end = e;
            }
            b"smoothing" => {
                let (a, e) = self.opt(w, Self::s_alpha_sub);
                let (n, e) = self.opt(e, Self::s_iter_sub);
                subs.extend([a, n].into_iter().flatten());
                end = e;
            }
            _ => return None,
        }
        let span = Span::new(i, end);
        let value = tree::clause_value(head, subs, span.end);
        let key = self.spanned(i, w);
        Some((Param { key, value, span }, end))
    }

    // ---------------------------------------------------------------------------- items

    /// `mission = SOI ~ kw_mission ~ string ~ "{" ~ item* ~ "}" ~ EOI`
    fn mission(&mut self) -> Option<Mission> {
        let i = self.skip(0);
        let i = self.kw(i, b"mission")?;
        let i = self.skip(i);
        let (name, i) = self.string(i)?;
        let i = self.skip(i);
        let mut i = self.byte(i, b'{')?;
        let mut items = vec![];
        loop {
            i = self.skip(i);
            if self.aborted {
                return None;
            }
            let Some((it, e)) = self.item(i) else { break };
            items.push(it);
            i = e;
        }
        let i = self.byte(i, b'}')?;
        let i = self.skip(i);
        (i == self.b.len()).then(|| Mission {
            name,
            items,
            comments: vec![],
            span: Span::new(0, self.b.len()),
        })
    }

    /// `item = map | target | intruder | uav | team | terrain | predict | rule | check |
    /// area_setting | setting`
    fn item(&mut self, i: usize) -> M<Item> {
        let alternatives: [fn(&mut Self, usize) -> M<Item>; 11] = [
            Self::map,
            Self::target,
            Self::intruder,
            Self::uav,
            Self::team,
            Self::terrain,
            Self::predict,
            Self::rule,
            Self::check,
            Self::area_setting,
            Self::setting,
        ];
        alternatives.into_iter().find_map(|f| f(self, i))
    }

    fn map(&mut self, i: usize) -> M<Item> {
        let j = self.kw(i, b"map")?;
        let j = self.skip(j);
        let (entries, e) = self.braced_sized(j, Self::map_entry, true)?;
        Some((
            Item::Map(Map {
                entries,
                span: Span::new(i, e),
            }),
            e,
        ))
    }

    /// `map_entry = threat | zone | param`
    fn map_entry(&mut self, i: usize) -> M<MapEntry> {
        if let Some((t, e)) = self.threat(i) {
            return Some((MapEntry::Threat(t), e));
        }
        if let Some((z, e)) = self.zone(i) {
            return Some((MapEntry::Zone(z), e));
        }
        let (p, e) = self.param(i)?;
        Some((MapEntry::Param(p), e))
    }

    /// `threat = kw_threat ~ ident ~ threat_kind ~ "{" ~ params ~ "}"`
    fn threat(&mut self, i: usize) -> M<Threat> {
        let j = self.kw(i, b"threat")?;
        let j = self.skip(j);
        let (name, j) = self.ident(j)?;
        let j = self.skip(j);
        let k = self.kw_of(j, &["gaussian", "uniform"], false)?;
        let kind = if self.b[j] == b'g' {
            ThreatKind::Gaussian
        } else {
            ThreatKind::Uniform
        };
        let kind = Spanned::new(kind, Span::new(j, k));
        let j = self.skip(k);
        let (params, e) = self.braced(j, Self::param)?;
        Some((
            Threat {
                name,
                kind,
                params,
                span: Span::new(i, e),
            },
            e,
        ))
    }

    /// `zone = kw_zone ~ ident ~ (polygon | circle) ~ margin_sub? ~ active_sub?`
    fn zone(&mut self, i: usize) -> M<Zone> {
        let j = self.kw(i, b"zone")?;
        let j = self.skip(j);
        let (name, j) = self.ident(j)?;
        let j = self.skip(j);
        let mut params = vec![];
        let (shape, e) = if let Some(k) = self.kw(j, b"polygon") {
            // polygon = polygon_kw ~ list: the list is the param `vertices`.
            let l = self.skip(k);
            let (list, e) = self.list(l)?;
            let kspan = Span::new(j, k);
            params.push(Param {
                key: Spanned::new("vertices".into(), kspan),
                span: kspan.join(list.span()),
                value: list,
            });
            (Spanned::new(ZoneShape::Polygon, kspan), e)
        } else {
            // circle = circle_kw ~ center_sub ~ radius_sub
            let k = self.kw(j, b"circle")?;
            let c = self.skip(k);
            let (center, e) = self.center_sub(c)?;
            let r = self.skip(e);
            let (radius, e) = self.radius_sub(r)?;
            params.extend([center, radius]);
            (Spanned::new(ZoneShape::Circle, Span::new(j, k)), e)
        };
        let (margin, e) = self.opt(e, Self::margin_sub);
        params.extend(margin);
        let (active, e) = self.opt(e, Self::active_sub);
        params.extend(active);
        Some((
            Zone {
                name,
                shape,
                params,
                span: Span::new(i, e),
            },
            e,
        ))
    }

    /// `target = kw_target ~ ident ~ "{" ~ (target_entry ~ ","?)* ~ "}"`
    fn target(&mut self, i: usize) -> M<Item> {
        let j = self.kw(i, b"target")?;
        let j = self.skip(j);
        let (name, j) = self.ident(j)?;
        let j = self.skip(j);
        let (entries, e) = self.braced(j, Self::target_entry)?;
        Some((
            Item::Target(Target {
                name,
                entries,
                span: Span::new(i, e),
            }),
            e,
        ))
    }

    /// `intruder = kw_intruder ~ ident ~ "{" ~ (target_entry ~ ","?)* ~ "}"`
    fn intruder(&mut self, i: usize) -> M<Item> {
        let j = self.kw(i, b"intruder")?;
        let j = self.skip(j);
        let (name, j) = self.ident(j)?;
        let j = self.skip(j);
        let (entries, e) = self.braced(j, Self::target_entry)?;
        Some((
            Item::Intruder(Target {
                name,
                entries,
                span: Span::new(i, e),
            }),
            e,
        ))
    }

    /// `target_entry = law | phase | param`
    fn target_entry(&mut self, i: usize) -> M<TargetEntry> {
        if let Some((l, e)) = self.law(i) {
            return Some((TargetEntry::Law(l), e));
        }
        if let Some((p, e)) = self.phase(i) {
            return Some((TargetEntry::Phase(p), e));
        }
        let (p, e) = self.param(i)?;
        Some((TargetEntry::Param(p), e))
    }

    /// `law = law_var ~ "(" ~ ident ~ ")" ~ "=" ~ expr`,
    /// `law_var = @{ ("speed" | "heading") ~ &(hspace ~ "(") }`
    fn law(&mut self, i: usize) -> M<Law> {
        let (var, v) = if self.starts(i, b"speed") {
            (LawVar::Speed, i + 5)
        } else if self.starts(i, b"heading") {
            (LawVar::Heading, i + 7)
        } else {
            return None;
        };
        let j = self.hspace(v);
        let j = self.byte(j, b'(')?;
        let j = self.skip(j);
        let (arg, j) = self.ident(j)?;
        let j = self.skip(j);
        let j = self.byte(j, b')')?;
        let j = self.skip(j);
        let j = self.byte(j, b'=')?;
        let j = self.skip(j);
        let (expr, e, _) = self.expr(j, 0)?;
        Some((
            Law {
                var: Spanned::new(var, Span::new(i, v)),
                arg,
                expr,
                span: Span::new(i, e),
            },
            e,
        ))
    }

    /// `phase = kw_from ~ scalar ~ "{" ~ law* ~ "}"`
    fn phase(&mut self, i: usize) -> M<Phase> {
        let j = self.kw(i, b"from")?;
        let j = self.skip(j);
        let (from, j) = self.scalar(j)?;
        let j = self.skip(j);
        let j = self.byte(j, b'{')?;
        let (laws, j) = self.rep(j, Self::law);
        let j = self.skip(j);
        let e = self.byte(j, b'}')?;
        Some((
            Phase {
                from,
                laws,
                span: Span::new(i, e),
            },
            e,
        ))
    }

    /// `uav = kw_uav ~ ident ~ "{" ~ ((guidance | param) ~ ","?)* ~ "}"`
    fn uav(&mut self, i: usize) -> M<Item> {
        let j = self.kw(i, b"uav")?;
        let j = self.skip(j);
        let (name, j) = self.ident(j)?;
        let j = self.skip(j);
        let (entries, e) = self.braced(j, Self::uav_entry)?;
        Some((
            Item::Uav(Uav {
                name,
                entries,
                span: Span::new(i, e),
            }),
            e,
        ))
    }

    fn uav_entry(&mut self, i: usize) -> M<UavEntry> {
        if let Some((g, e)) = self.guidance(i) {
            return Some((UavEntry::Guidance(g), e));
        }
        let (p, e) = self.param(i)?;
        Some((UavEntry::Param(p), e))
    }

    /// `guidance = kw_guidance ~ strategy ~ "{" ~ params ~ "}"`
    fn guidance(&mut self, i: usize) -> M<Guidance> {
        let j = self.kw(i, b"guidance")?;
        let j = self.skip(j);
        let names = Strategy::ALL.map(|s| s.as_str());
        let k = self.kw_of(j, &names, true)?;
        let strategy = Strategy::from_name(&self.s[j..k])?;
        let l = self.skip(k);
        let (params, e) = self.braced(l, Self::param)?;
        Some((
            Guidance {
                strategy: Spanned::new(strategy, Span::new(j, k)),
                params,
                span: Span::new(i, e),
            },
            e,
        ))
    }

    /// `team = kw_team ~ ident ~ team_kind ~ "{" ~ params ~ "}"`
    fn team(&mut self, i: usize) -> M<Item> {
        let j = self.kw(i, b"team")?;
        let j = self.skip(j);
        let (name, j) = self.ident(j)?;
        let j = self.skip(j);
        let names = TeamKind::ALL.map(|s| s.as_str());
        let k = self.kw_of(j, &names, true)?;
        let kind = TeamKind::from_name(&self.s[j..k])?;
        let l = self.skip(k);
        let (params, e) = self.braced(l, Self::param)?;
        Some((
            Item::Team(Team {
                name,
                kind: Spanned::new(kind, Span::new(j, k)),
                params,
                span: Span::new(i, e),
            }),
            e,
        ))
    }

    /// `terrain = kw_terrain ~ "{" ~ params ~ "}"`
    fn terrain(&mut self, i: usize) -> M<Item> {
        let j = self.kw(i, b"terrain")?;
        let j = self.skip(j);
        let (params, e) = self.braced(j, Self::param)?;
        Some((
            Item::Terrain(Terrain {
                params,
                span: Span::new(i, e),
            }),
            e,
        ))
    }

    /// `predict = kw_predict ~ ident ~ "{" ~ params ~ "}"`
    fn predict(&mut self, i: usize) -> M<Item> {
        let j = self.kw(i, b"predict")?;
        let j = self.skip(j);
        let (name, j) = self.ident(j)?;
        let j = self.skip(j);
        let (params, e) = self.braced(j, Self::param)?;
        Some((
            Item::Predict(Predict {
                name,
                params,
                span: Span::new(i, e),
            }),
            e,
        ))
    }

    /// `rule = kw_rule ~ ident ~ ":" ~ formula ~ vacuous_ok?`, `vacuous_ok = kw_vacuous ~ kw_ok`
    fn rule(&mut self, i: usize) -> M<Item> {
        let j = self.kw(i, b"rule")?;
        let j = self.skip(j);
        let (name, j) = self.ident(j)?;
        let j = self.skip(j);
        let j = self.byte(j, b':')?;
        let j = self.skip(j);
        let (formula, mut e, _) = self.formula(j, 0)?;
        let mut vacuous_ok = None;
        let v = self.skip(e);
        if let Some(k) = self.kw(v, b"vacuous") {
            let o = self.skip(k);
            if let Some(end) = self.kw(o, b"ok") {
                vacuous_ok = Some(Span::new(v, end));
                e = end;
            }
        }
        Some((
            Item::Rule(Rule {
                name,
                formula,
                vacuous_ok,
                span: Span::new(i, e),
            }),
            e,
        ))
    }

    /// `check = kw_check ~ property ~ selection? ~ bound? ~ string? ~ (well_clear | sub_param)*`
    fn check(&mut self, i: usize) -> M<Item> {
        let j = self.kw(i, b"check")?;
        let j = self.skip(j);
        let names = Property::ALL.map(|s| s.as_str());
        let k = self.kw_of(j, &names, true)?;
        let property = Property::from_name(&self.s[j..k])?;
        let (selection, e) = self.opt(k, Self::selection);
        let (bound, e) = self.opt(e, Self::bound);
        let (path, e) = self.opt(e, Self::string);
        let (params, e) = self.rep(e, Self::check_param);
        Some((
            Item::Check(Check {
                property: Spanned::new(property, Span::new(j, k)),
                selection,
                bound,
                path,
                params,
                probability: None,
                span: Span::new(i, e),
            }),
            e,
        ))
    }

    /// `well_clear | sub_param`
    fn check_param(&mut self, i: usize) -> M<Param> {
        self.well_clear(i).or_else(|| self.sub_param(i))
    }

    /// `well_clear = well_clear_kw ~ sub_param*`
    fn well_clear(&mut self, i: usize) -> M<Param> {
        let k = self.kw(i, b"well-clear")?;
        let (subs, e) = self.rep(k, Self::sub_param);
        let span = Span::new(i, e);
        let key = self.spanned(i, k);
        let value = tree::params_value(subs, span);
        Some((Param { key, value, span }, e))
    }

    /// `selection = "(" ~ (kw_all | "[" ~ (ident ~ ("," ~ ident)*)? ~ "]") ~ ")"`
    fn selection(&mut self, i: usize) -> M<Selection> {
        let j = self.byte(i, b'(')?;
        let j = self.skip(j);
        let (all, names, j) = if let Some(k) = self.kw(j, b"all") {
            (true, vec![], k)
        } else {
            let mut k = self.byte(j, b'[')?;
            k = self.skip(k);
            let mut names = vec![];
            if let Some((id, e)) = self.ident(k) {
                names.push(id);
                k = e;
                loop {
                    let c = self.skip(k);
                    let Some(c) = self.byte(c, b',') else { break };
                    let c = self.skip(c);
                    let Some((id, e)) = self.ident(c) else { break };
                    names.push(id);
                    k = e;
                }
            }
            let k = self.skip(k);
            (false, names, self.byte(k, b']')?)
        };
        let j = self.skip(j);
        let e = self.byte(j, b')')?;
        let span = Span::new(i, e);
        let sel = if all {
            Selection::All(span)
        } else {
            Selection::Named(names, span)
        };
        Some((sel, e))
    }

    /// `cmp_op = "<=" | ">=" | "<" | ">"`
    fn cmp_op(&mut self, i: usize) -> M<Spanned<CmpOp>> {
        let (op, e) = match (self.at(i), self.at(i + 1)) {
            (b'<', b'=') => (CmpOp::Le, i + 2),
            (b'>', b'=') => (CmpOp::Ge, i + 2),
            (b'<', _) => (CmpOp::Lt, i + 1),
            (b'>', _) => (CmpOp::Gt, i + 1),
            _ => return None,
        };
        Some((Spanned::new(op, Span::new(i, e)), e))
    }

    /// `bound = cmp_op ~ scalar`
    fn bound(&mut self, i: usize) -> M<Bound> {
        let (op, j) = self.cmp_op(i)?;
        let j = self.skip(j);
        let (value, e) = self.scalar(j)?;
        Some((
            Bound {
                op,
                value,
                span: Span::new(i, e),
            },
            e,
        ))
    }

    /// `area_setting = area_kw ~ xyz_sub ~ (","? ~ xyz_sub)*`
    fn area_setting(&mut self, i: usize) -> M<Item> {
        let k = self.kw(i, b"area")?;
        let (subs, e) = self.xyz_subs(k)?;
        let span = Span::new(i, e);
        Some((
            Item::Setting(Param {
                key: self.spanned(i, k),
                value: tree::params_value(subs, span),
                span,
            }),
            e,
        ))
    }

    /// `setting = !kw_team ~ key ~ value`
    fn setting(&mut self, i: usize) -> M<Item> {
        // `expect …` is pest's (an expectation, tried before settings): not vouched for here.
        if self.kw(i, b"team").is_some() || self.kw(i, b"expect").is_some() {
            return None;
        }
        let (p, e) = self.key_value(i)?;
        Some((Item::Setting(p), e))
    }

    // ---------------------------------------------------------------------------- expressions
    //
    // Depths are the builder's (`parse.rs`, `Builder::expr`): one per rule visited, plus the
    // length of a chain and the number of prefix minus signs.

    fn too_deep(&mut self, depth: usize) -> bool {
        if depth > LIMIT {
            self.aborted = true;
        }
        self.aborted
    }

    /// `expr = product ~ (add_op ~ product)*`
    fn expr(&mut self, i: usize, d: usize) -> E<Expr> {
        self.chain(i, d, b'+', b'-', Self::product, BinOp::Add, BinOp::Sub)
    }

    /// `product = unary ~ (mul_op ~ unary)*`
    fn product(&mut self, i: usize, d: usize) -> E<Expr> {
        self.chain(i, d, b'*', b'/', Self::unary, BinOp::Mul, BinOp::Div)
    }

    /// A left-associative chain `operand ~ ((o1 | o2) ~ operand)*`.
    #[allow(clippy::too_many_arguments)]
    fn chain(
        &mut self,
        i: usize,
        d: usize,
        o1: u8,
        o2: u8,
        operand: fn(&mut Self, usize, usize) -> E<Expr>,
        b1: BinOp,
        b2: BinOp,
    ) -> E<Expr> {
        if self.too_deep(d) {
            return None;
        }
        let (mut acc, pe, mut te) = operand(self, i, d + 1)?;
        let mut end = self.skip(pe);
        let mut cur = end;
        let mut n = 0;
        loop {
            let c = self.at(cur);
            if c != o1 && c != o2 {
                break;
            }
            let j = self.skip(cur + 1);
            let Some((rhs, pe, te2)) = operand(self, j, d + 1) else {
                break;
            };
            n += 1;
            if self.too_deep(d + n) {
                return None;
            }
            let op = if c == o1 { b1 } else { b2 };
            let s = acc.span().join(rhs.span());
            acc = Expr::Bin(op, Box::new(acc), Box::new(rhs), s);
            end = pe;
            te = te2;
            cur = self.skip(pe);
        }
        Some((acc, end, te))
    }

    /// `unary = neg* ~ power`
    fn unary(&mut self, i: usize, d: usize) -> E<Expr> {
        if self.too_deep(d) {
            return None;
        }
        let mut negs = vec![];
        let mut j = i;
        if self.at(j) == b'-' {
            negs.push(j);
            j += 1;
            loop {
                let k = self.skip(j);
                if self.at(k) != b'-' {
                    break;
                }
                negs.push(k);
                j = k + 1;
            }
        }
        if self.too_deep(d + negs.len()) {
            return None;
        }
        let j = self.skip(j);
        let (mut e, pe, te) = self.power(j, d + negs.len() + 1)?;
        for &s in negs.iter().rev() {
            let sp = Span::new(s, s + 1).join(e.span());
            e = Expr::Neg(Box::new(e), sp);
        }
        Some((e, pe, te))
    }

    /// `power = primary ~ ("^" ~ unary)?`
    fn power(&mut self, i: usize, d: usize) -> E<Expr> {
        if self.too_deep(d) {
            return None;
        }
        let (base, pe, te) = self.primary(i, d + 1)?;
        let j = self.skip(pe);
        if self.at(j) == b'^' {
            let k = self.skip(j + 1);
            if let Some((exp, pe2, te2)) = self.unary(k, d + 1) {
                let e = Expr::Bin(BinOp::Pow, Box::new(base), Box::new(exp), Span::new(i, te2));
                return Some((e, pe2, te2));
            }
        }
        Some((base, j, te))
    }

    /// `primary = quantity_u | unsigned | call | paren | ident`
    fn primary(&mut self, i: usize, d: usize) -> E<Expr> {
        if self.too_deep(d) {
            return None;
        }
        if let Some((q, e)) = self.quantity_with(i, Self::unsigned_end, Self::unit_end) {
            return Some((Expr::Quantity(q), e, e));
        }
        if let Some(e) = self.unsigned_end(i) {
            let n = Number {
                text: self.s[i..e].to_string(),
                span: Span::new(i, e),
            };
            return Some((Expr::Number(n), e, e));
        }
        if let Some(e) = self.ident_end(i) {
            // call = ident ~ "(" ~ (expr ~ ("," ~ expr)*)? ~ ")"
            let j = self.skip(e);
            if self.at(j) == b'('
                && let Some((args, end)) = self.args(j + 1, d + 1, true)
            {
                let name = self.spanned(i, e);
                return Some((Expr::Call(name, args, Span::new(i, end)), end, end));
            }
            if self.aborted {
                return None;
            }
            return Some((Expr::Ident(self.spanned(i, e)), e, e));
        }
        // paren = "(" ~ expr ~ ("," ~ expr)* ~ ")"
        let j = self.byte(i, b'(')?;
        let (mut items, end) = self.args(j, d + 1, false)?;
        if items.len() == 1 {
            Some((items.pop().expect("one item"), end, end))
        } else {
            Some((Expr::Tuple(items, Span::new(i, end)), end, end))
        }
    }

    /// After `(`: `expr ~ ("," ~ expr)*` (optional when `may_be_empty`), then `)`.
    fn args(&mut self, i: usize, d: usize, may_be_empty: bool) -> Option<(Vec<Expr>, usize)> {
        let mut j = self.skip(i);
        let mut items = vec![];
        match self.expr(j, d) {
            Some((e, pe, _)) => {
                items.push(e);
                j = pe;
                loop {
                    let k = self.skip(j);
                    let Some(k) = self.byte(k, b',') else { break };
                    let k = self.skip(k);
                    let Some((e, pe, _)) = self.expr(k, d) else {
                        break;
                    };
                    items.push(e);
                    j = pe;
                }
            }
            None if may_be_empty && !self.aborted => {}
            None => return None,
        }
        let j = self.skip(j);
        let e = self.byte(j, b')')?;
        Some((items, e))
    }

    // ---------------------------------------------------------------------------- formulas

    /// `formula = f_or ~ (kw_implies ~ f_or)*`, right-associative.
    fn formula(&mut self, i: usize, d: usize) -> E<Formula> {
        let (parts, pe, te) = self.formula_chain(i, d, b"implies", Self::f_or)?;
        if self.too_deep(d + parts.len()) {
            return None;
        }
        Some((tree::fold_implies(parts), pe, te))
    }

    /// `f_or = f_and ~ (kw_or ~ f_and)*`
    fn f_or(&mut self, i: usize, d: usize) -> E<Formula> {
        let (parts, pe, te) = self.formula_chain(i, d, b"or", Self::f_and)?;
        if self.too_deep(d + parts.len()) {
            return None;
        }
        Some((tree::fold_left(parts, true), pe, te))
    }

    /// `f_and = f_until ~ (kw_and ~ f_until)*`
    fn f_and(&mut self, i: usize, d: usize) -> E<Formula> {
        let (parts, pe, te) = self.formula_chain(i, d, b"and", Self::f_until)?;
        if self.too_deep(d + parts.len()) {
            return None;
        }
        Some((tree::fold_left(parts, false), pe, te))
    }

    /// `operand ~ (kw ~ operand)*`: the operands (each at depth `d + 1`).
    fn formula_chain(
        &mut self,
        i: usize,
        d: usize,
        kw: &[u8],
        operand: fn(&mut Self, usize, usize) -> E<Formula>,
    ) -> Option<(Vec<Formula>, usize, usize)> {
        if self.too_deep(d) {
            return None;
        }
        let (first, pe, mut te) = operand(self, i, d + 1)?;
        let mut parts = vec![first];
        let mut end = self.skip(pe);
        let mut cur = end;
        while let Some(k) = self.kw(cur, kw) {
            let j = self.skip(k);
            let Some((f, pe, te2)) = operand(self, j, d + 1) else {
                break;
            };
            parts.push(f);
            end = pe;
            te = te2;
            cur = self.skip(pe);
        }
        if self.aborted {
            return None;
        }
        Some((parts, end, te))
    }

    /// `f_until = f_unary ~ (until_op ~ f_unary)*`, `until_op = (kw_until | kw_since) ~
    /// window?`; right-associative.
    fn f_until(&mut self, i: usize, d: usize) -> E<Formula> {
        if self.too_deep(d) {
            return None;
        }
        let (first, pe, mut te) = self.f_unary(i, d + 1)?;
        let mut operands = vec![first];
        let mut windows = vec![];
        let mut end = self.skip(pe);
        let mut cur = end;
        loop {
            let (since, k) = match self.kw(cur, b"until") {
                Some(k) => (false, k),
                None => match self.kw(cur, b"since") {
                    Some(k) => (true, k),
                    None => break,
                },
            };
            let (w, j) = self.opt(k, Self::window);
            let j = self.skip(j);
            let Some((f, pe, te2)) = self.f_unary(j, d + 1) else {
                break;
            };
            operands.push(f);
            windows.push((since, w));
            end = pe;
            te = te2;
            cur = self.skip(pe);
        }
        if self.too_deep(d + operands.len()) {
            return None;
        }
        Some((tree::fold_until(operands, windows), end, te))
    }

    /// `window = "[" ~ scalar ~ "," ~ scalar ~ "]"`
    fn window(&mut self, i: usize) -> M<Window> {
        let j = self.byte(i, b'[')?;
        let j = self.skip(j);
        let (start, j) = self.scalar(j)?;
        let j = self.skip(j);
        let j = self.byte(j, b',')?;
        let j = self.skip(j);
        let (end, j) = self.scalar(j)?;
        let j = self.skip(j);
        let e = self.byte(j, b']')?;
        Some((
            Window {
                start,
                end,
                span: Span::new(i, e),
            },
            e,
        ))
    }

    /// `prefix = kw_not | kw_always ~ window? | kw_eventually ~ window? | kw_historically ~
    /// window? | kw_once ~ window?`: (kind, window, span).
    fn prefix(&mut self, i: usize) -> M<(Prefix, Option<Window>, Span)> {
        if let Some(k) = self.kw(i, b"not") {
            return Some(((Prefix::Not, None, Span::new(i, k)), k));
        }
        let (kind, k) = if let Some(k) = self.kw(i, b"always") {
            (Prefix::Always, k)
        } else if let Some(k) = self.kw(i, b"eventually") {
            (Prefix::Eventually, k)
        } else if let Some(k) = self.kw(i, b"historically") {
            (Prefix::Historically, k)
        } else {
            (Prefix::Once, self.kw(i, b"once")?)
        };
        let (w, e) = self.opt(k, Self::window);
        Some(((kind, w, Span::new(i, e)), e))
    }

    /// `f_unary = prefix* ~ f_atom`, `f_atom = compare | f_paren`
    fn f_unary(&mut self, i: usize, d: usize) -> E<Formula> {
        if self.too_deep(d) {
            return None;
        }
        let mut prefixes = vec![];
        let mut j = i;
        if let Some((p, e)) = self.prefix(i) {
            prefixes.push(p);
            j = e;
            loop {
                let k = self.skip(j);
                let Some((p, e)) = self.prefix(k) else { break };
                prefixes.push(p);
                j = e;
            }
        }
        let n = prefixes.len();
        if self.too_deep(d + n) {
            return None;
        }
        let j = self.skip(j);
        let (mut body, pe, te) = match self.compare(j, d + n + 1) {
            Some(r) => r,
            None if self.aborted => return None,
            None => self.f_paren(j, d + n + 1)?,
        };
        for (kind, window, pspan) in prefixes.into_iter().rev() {
            body = tree::prefixed(kind, window, pspan, body);
        }
        Some((body, pe, te))
    }

    /// `f_paren = "(" ~ formula ~ ")"`: the inner formula (parentheses are not nodes).
    fn f_paren(&mut self, i: usize, d: usize) -> E<Formula> {
        if self.too_deep(d) {
            return None;
        }
        let j = self.byte(i, b'(')?;
        let j = self.skip(j);
        let (f, pe, _) = self.formula(j, d + 1)?;
        let j = self.skip(pe);
        let e = self.byte(j, b')')?;
        Some((f, e, e))
    }

    /// `compare = expr ~ cmp_op ~ expr`
    fn compare(&mut self, i: usize, d: usize) -> E<Formula> {
        if self.too_deep(d) {
            return None;
        }
        let (lhs, pe, _) = self.expr(i, d + 1)?;
        let j = self.skip(pe);
        let (op, j) = self.cmp_op(j)?;
        let j = self.skip(j);
        let (rhs, pe, te) = self.expr(j, d + 1)?;
        let span = Span::new(i, te);
        Some((Formula::Compare { lhs, op, rhs, span }, pe, te))
    }
}
