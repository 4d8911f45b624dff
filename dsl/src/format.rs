//! The canonical formatter.
//!
//! Layout: 2-space indent, one entry per line, one space between tokens, `a .. b` ranges,
//! `(a, b)` tuples, binary operators spaced (` + `, ` ^ `), parentheses only where precedence
//! needs them, a blank line around every block item and between groups of settings, rules and
//! checks. Numbers and units print exactly as written.
//!
//! Comments: every comment of [`Mission::comments`] is printed. A comment that stood on its own
//! line is printed on its own line before the first entry that followed it (indented like that
//! entry); a comment that trailed code is appended to the formatted line of the last entry that
//! started before it. So nothing is ever dropped; a trailing comment may move to the end of the
//! line of the entry it followed when one source line held several entries.
//! [`format_source`] re-parses its output and refuses (rather than lose or reorder a comment) if
//! the comments did not survive.

use crate::ast::*;
use crate::{SyntaxError, parse};

/// Why [`format_source`] refused.
#[derive(Debug, Clone, PartialEq)]
pub enum FormatError {
    /// The source does not parse.
    Syntax(Vec<SyntaxError>),
    /// Formatting would change the tree or lose a comment (a bug in the formatter; the file is
    /// left alone).
    NotPreserved(String),
}

impl std::fmt::Display for FormatError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FormatError::Syntax(errs) => {
                write!(f, "the file does not parse")?;
                if let Some(e) = errs.first() {
                    write!(f, ": {} at byte {}", e.message, e.span.start)?;
                }
                Ok(())
            }
            FormatError::NotPreserved(why) => {
                write!(f, "formatting would not preserve the file: {why}")
            }
        }
    }
}

impl std::error::Error for FormatError {}

/// Parse and format, keeping every comment. Fails instead of losing anything.
pub fn format_source(src: &str) -> Result<String, FormatError> {
    let parsed = parse(src);
    let Some(ast) = parsed.ast else {
        return Err(FormatError::Syntax(parsed.errors));
    };
    let out = format(&ast);
    let re = parse(&out);
    let Some(back) = re.ast else {
        return Err(FormatError::NotPreserved(format!(
            "the output does not parse: {}",
            re.errors.first().map_or("?", |e| e.message.as_str())
        )));
    };
    let texts = |m: &Mission| {
        m.comments
            .iter()
            .map(|c| c.text.clone())
            .collect::<Vec<_>>()
    };
    if texts(&back) != texts(&ast) {
        return Err(FormatError::NotPreserved(
            "a comment would be lost or reordered".into(),
        ));
    }
    let (mut a, mut b) = (ast, back);
    a.erase_spans();
    b.erase_spans();
    // `own_line` may legitimately change (a trailing comment after an entry that moved).
    a.comments.clear();
    b.comments.clear();
    if a != b {
        return Err(FormatError::NotPreserved(
            "the formatted text parses to a different mission".into(),
        ));
    }
    Ok(out)
}

/// Print a mission in canonical layout, comments included.
pub fn format(ast: &Mission) -> String {
    let mut f = Fmt {
        lines: vec![],
        indent: 0,
    };
    f.mission(ast);
    f.render(&ast.comments)
}

const WIDTH: usize = 100;

#[derive(Debug)]
struct Line {
    indent: usize,
    text: String,
    /// Source offset of the node printed on this line (comments are placed relative to it).
    anchor: u32,
    /// A closing `}` / `]`: comments placed before it belong inside, one level deeper.
    closing: bool,
    blank_before: bool,
}

struct Fmt {
    lines: Vec<Line>,
    indent: usize,
}

impl Fmt {
    fn push(&mut self, text: String, anchor: u32) {
        self.lines.push(Line {
            indent: self.indent,
            text,
            anchor,
            closing: false,
            blank_before: false,
        });
    }

    fn close(&mut self, text: &str, span: Span) {
        self.lines.push(Line {
            indent: self.indent,
            text: text.to_string(),
            anchor: span.end.saturating_sub(1),
            closing: true,
            blank_before: false,
        });
    }

    fn render(self, comments: &[Comment]) -> String {
        let n = self.lines.len();
        let mut before: Vec<Vec<&Comment>> = vec![vec![]; n + 1];
        let mut trailing: Vec<Vec<&Comment>> = vec![vec![]; n];
        for c in comments {
            let trail_to = if c.own_line {
                None
            } else {
                self.lines.iter().rposition(|l| l.anchor < c.span.start)
            };
            match trail_to {
                Some(i) => trailing[i].push(c),
                None => {
                    let i = self
                        .lines
                        .iter()
                        .position(|l| l.anchor >= c.span.end)
                        .unwrap_or(n);
                    before[i].push(c);
                }
            }
        }
        let mut out = String::new();
        let pad = |out: &mut String, k: usize| out.extend(std::iter::repeat_n("  ", k));
        for (i, line) in self.lines.iter().enumerate() {
            if line.blank_before {
                out.push('\n');
            }
            for c in &before[i] {
                pad(&mut out, line.indent + usize::from(line.closing));
                out.push_str(&c.text);
                out.push('\n');
            }
            pad(&mut out, line.indent);
            out.push_str(&line.text);
            for c in &trailing[i] {
                out.push_str("  ");
                out.push_str(&c.text);
            }
            out.push('\n');
        }
        for c in &before[n] {
            out.push_str(&c.text);
            out.push('\n');
        }
        out
    }

    // -------------------------------------------------------------------------------- items

    fn mission(&mut self, m: &Mission) {
        self.push(
            format!("mission {} {{", string(&m.name.node)),
            m.name.span.start,
        );
        self.indent += 1;
        let mut prev: Option<&Item> = None;
        for item in &m.items {
            let first = self.lines.len();
            self.item(item);
            if let (Some(p), Some(l)) = (prev, self.lines.get_mut(first)) {
                l.blank_before = is_block(p) || is_block(item) || group(p) != group(item);
            }
            prev = Some(item);
        }
        self.indent -= 1;
        self.close("}", m.span);
    }

    fn item(&mut self, item: &Item) {
        match item {
            Item::Setting(p) => self.param(p),
            Item::Map(m) => {
                self.push("map {".into(), m.span.start);
                self.indent += 1;
                for e in &m.entries {
                    match e {
                        MapEntry::Param(p) => self.param(p),
                        MapEntry::Threat(t) => {
                            let kind = match t.kind.node {
                                ThreatKind::Gaussian => "gaussian",
                                ThreatKind::Uniform => "uniform",
                            };
                            self.block(format!("threat {} {kind}", t.name.node), &t.params, t.span);
                        }
                        MapEntry::Zone(z) => {
                            let mut s = format!("zone {}", z.name.node);
                            match z.shape.node {
                                ZoneShape::Polygon => s.push_str(" polygon"),
                                ZoneShape::Circle => s.push_str(" circle"),
                            }
                            for p in &z.params {
                                if p.key.node == "vertices" && z.shape.node == ZoneShape::Polygon {
                                    s.push(' ');
                                    s.push_str(&value(&p.value));
                                } else {
                                    s.push(' ');
                                    s.push_str(&param_inline(p));
                                }
                            }
                            self.push(s, z.span.start);
                        }
                    }
                }
                self.indent -= 1;
                self.close("}", m.span);
            }
            Item::Target(t) | Item::Intruder(t) => {
                let kw = if matches!(item, Item::Target(_)) {
                    "target"
                } else {
                    "intruder"
                };
                self.push(format!("{kw} {} {{", t.name.node), t.span.start);
                self.indent += 1;
                for e in &t.entries {
                    match e {
                        TargetEntry::Param(p) => self.param(p),
                        TargetEntry::Law(l) => self.law(l),
                        TargetEntry::Phase(ph) => {
                            self.push(format!("from {} {{", value(&ph.from)), ph.span.start);
                            self.indent += 1;
                            for l in &ph.laws {
                                self.law(l);
                            }
                            self.indent -= 1;
                            self.close("}", ph.span);
                        }
                    }
                }
                self.indent -= 1;
                self.close("}", t.span);
            }
            Item::Uav(u) => {
                self.push(format!("uav {} {{", u.name.node), u.span.start);
                self.indent += 1;
                for e in &u.entries {
                    match e {
                        UavEntry::Param(p) => self.param(p),
                        UavEntry::Guidance(g) => self.block(
                            format!("guidance {}", g.strategy.node.as_str()),
                            &g.params,
                            g.span,
                        ),
                    }
                }
                self.indent -= 1;
                self.close("}", u.span);
            }
            Item::Team(t) => self.block(
                format!("team {} {}", t.name.node, t.kind.node.as_str()),
                &t.params,
                t.span,
            ),
            Item::Terrain(t) => self.block("terrain".into(), &t.params, t.span),
            Item::Predict(p) => self.block(format!("predict {}", p.name.node), &p.params, p.span),
            Item::Rule(r) => self.push(
                format!(
                    "rule {}: {}{}",
                    r.name.node,
                    formula(&r.formula),
                    if r.vacuous_ok.is_some() {
                        " vacuous ok"
                    } else {
                        ""
                    }
                ),
                r.span.start,
            ),
            Item::Expect(e) => {
                let mut s = format!(
                    "expect {}",
                    if e.violation.node {
                        "violation"
                    } else {
                        "pass"
                    }
                );
                if let Some(n) = &e.name {
                    s.push(' ');
                    s.push_str(&n.node);
                }
                if let Some(t) = &e.at {
                    s.push_str(&format!(" at {}", value(t)));
                    if let Some(w) = &e.within {
                        s.push_str(&format!(" within {}", value(w)));
                    }
                }
                self.push(s, e.span.start)
            }
            Item::Check(c) => {
                let mut s = format!("check {}", c.property.node.as_str());
                match &c.selection {
                    Some(Selection::All(_)) => s.push_str("(all)"),
                    Some(Selection::Named(names, _)) => {
                        let names: Vec<&str> = names.iter().map(|n| n.node.as_str()).collect();
                        s.push_str(&format!("([{}])", names.join(", ")));
                    }
                    None => {}
                }
                if let Some(b) = &c.bound {
                    s.push_str(&format!(" {} {}", b.op.node.as_str(), value(&b.value)));
                }
                if let Some(p) = &c.path {
                    s.push(' ');
                    s.push_str(&string(&p.node));
                }
                for p in &c.params {
                    s.push(' ');
                    s.push_str(&param_inline(p));
                }
                if let Some(p) = &c.probability {
                    s.push_str(&format!(
                        " with probability {} {}",
                        p.op.node.as_str(),
                        p.threshold.text
                    ));
                }
                self.push(s, c.span.start);
            }
            Item::ProbRule(r) => {
                let body = match &r.body {
                    ProbBody::P {
                        formula: f,
                        op,
                        threshold,
                    } => format!("P({}) {} {}", formula(f), op.node.as_str(), threshold.text),
                    ProbBody::Quantile {
                        q,
                        rule,
                        op,
                        value: v,
                    } => format!(
                        "quantile {} of margin({}) {} {}",
                        q.text,
                        rule.node,
                        op.node.as_str(),
                        value(v)
                    ),
                };
                self.push(format!("rule {}: {body}", r.name.node), r.span.start);
            }
        }
    }

    fn block(&mut self, head: String, params: &[Param], span: Span) {
        self.push(format!("{head} {{"), span.start);
        self.indent += 1;
        for p in params {
            self.param(p);
        }
        self.indent -= 1;
        self.close("}", span);
    }

    fn law(&mut self, l: &Law) {
        let var = match l.var.node {
            LawVar::Speed => "speed",
            LawVar::Heading => "heading",
        };
        self.push(
            format!("{var}({}) = {}", l.arg.node, expr(&l.expr)),
            l.span.start,
        );
    }

    fn param(&mut self, p: &Param) {
        match &p.value {
            Value::Block(params, span) => self.block(p.key.node.clone(), params, *span),
            Value::List(items, span)
                if 2 * self.indent + param_inline(p).len() > WIDTH && !items.is_empty() =>
            {
                self.push(format!("{} [", p.key.node), p.span.start);
                self.indent += 1;
                for it in items {
                    self.push(format!("{},", value(it)), it.span().start);
                }
                self.indent -= 1;
                self.close("]", *span);
            }
            _ => self.push(param_inline(p), p.span.start),
        }
    }
}

fn is_block(i: &Item) -> bool {
    !matches!(
        i,
        Item::Setting(_) | Item::Rule(_) | Item::ProbRule(_) | Item::Check(_) | Item::Expect(_)
    )
}

fn group(i: &Item) -> u8 {
    match i {
        Item::Setting(_) => 0,
        Item::Rule(_) | Item::ProbRule(_) => 2,
        Item::Check(_) => 3,
        Item::Expect(_) => 4,
        _ => 1,
    }
}

fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        if c == '"' || c == '\\' {
            out.push('\\');
        }
        out.push(c);
    }
    out.push('"');
    out
}

/// `key value` on one line.
fn param_inline(p: &Param) -> String {
    match &p.value {
        Value::Params(subs, _) => format!("{} {}", p.key.node, subs_inline(&p.key.node, subs)),
        _ => format!("{} {}", p.key.node, value(&p.value)),
    }
}

/// Sub-params: `x a .. b, y c .. d` (axes and `response` take commas), else space-separated.
fn subs_inline(parent: &str, subs: &[Param]) -> String {
    let axis = |k: &str| matches!(k, "x" | "y" | "z");
    let mut s = String::new();
    for (i, p) in subs.iter().enumerate() {
        if i > 0 {
            let comma = parent == "response" || (axis(&subs[i - 1].key.node) && axis(&p.key.node));
            s.push_str(if comma { ", " } else { " " });
        }
        s.push_str(&param_inline(p));
    }
    s
}

fn value(v: &Value) -> String {
    match v {
        Value::Number(n) => n.text.clone(),
        Value::Quantity(q) => quantity(q),
        Value::Ident(i) => i.node.clone(),
        Value::Str(s) => string(&s.node),
        Value::Tuple(items, _) => format!(
            "({})",
            items.iter().map(value).collect::<Vec<_>>().join(", ")
        ),
        Value::List(items, _) => format!(
            "[{}]",
            items.iter().map(value).collect::<Vec<_>>().join(", ")
        ),
        Value::Range(a, b, _) => format!("{} .. {}", value(a), value(b)),
        Value::Timed(keys, _) => keys
            .iter()
            .map(|k| format!("{} at {}", value(&k.value), value(&k.at)))
            .collect::<Vec<_>>()
            .join(", "),
        Value::With(head, subs, _) => {
            let mut s = value(head);
            for p in subs {
                s.push(' ');
                s.push_str(&param_inline(p));
            }
            s
        }
        Value::Params(subs, _) => subs_inline("", subs),
        Value::Block(params, _) => {
            // Only reached for a block nested inside an inline value; print it on one line.
            let inner: Vec<String> = params.iter().map(param_inline).collect();
            format!("{{ {} }}", inner.join("  "))
        }
        Value::Dist(d) => format!(
            "{}({})",
            d.kind.node.as_str(),
            d.args.iter().map(value).collect::<Vec<_>>().join(", ")
        ),
    }
}

fn quantity(q: &Quantity) -> String {
    format!("{} {}", q.number.text, q.unit.node)
}

// ------------------------------------------------------------------------------------------------
// Expressions and formulas
// ------------------------------------------------------------------------------------------------

fn expr_prec(e: &Expr) -> u8 {
    match e {
        Expr::Bin(BinOp::Add | BinOp::Sub, ..) => 1,
        Expr::Bin(BinOp::Mul | BinOp::Div, ..) => 2,
        Expr::Neg(..) => 3,
        Expr::Bin(BinOp::Pow, ..) => 4,
        _ => 5,
    }
}

fn expr_paren(e: &Expr, parens: bool) -> String {
    if parens {
        format!("({})", expr(e))
    } else {
        expr(e)
    }
}

pub(crate) fn expr(e: &Expr) -> String {
    match e {
        Expr::Number(n) => n.text.clone(),
        Expr::Quantity(q) => quantity(q),
        Expr::Ident(i) => i.node.clone(),
        Expr::Tuple(items, _) => format!(
            "({})",
            items.iter().map(expr).collect::<Vec<_>>().join(", ")
        ),
        Expr::Neg(inner, _) => format!("-{}", expr_paren(inner, expr_prec(inner) < 3)),
        Expr::Call(name, args, _) => {
            format!(
                "{}({})",
                name.node,
                args.iter().map(expr).collect::<Vec<_>>().join(", ")
            )
        }
        Expr::Bin(op, a, b, _) => {
            let p = expr_prec(e);
            let (lp, rp) = if *op == BinOp::Pow {
                (expr_prec(a) < 5, expr_prec(b) < 3)
            } else {
                (expr_prec(a) < p, expr_prec(b) <= p)
            };
            format!(
                "{} {} {}",
                expr_paren(a, lp),
                op.as_str(),
                expr_paren(b, rp)
            )
        }
    }
}

fn formula_prec(f: &Formula) -> u8 {
    match f {
        Formula::Implies(..) => 1,
        Formula::Or(..) => 2,
        Formula::And(..) => 3,
        Formula::Until { .. } | Formula::Since { .. } => 4,
        Formula::Not(..)
        | Formula::Always { .. }
        | Formula::Eventually { .. }
        | Formula::Historically { .. }
        | Formula::Once { .. } => 5,
        Formula::Compare { .. } => 6,
    }
}

fn formula_paren(f: &Formula, parens: bool) -> String {
    if parens {
        format!("({})", formula(f))
    } else {
        formula(f)
    }
}

fn window(w: &Option<Window>) -> String {
    match w {
        Some(w) => format!(" [{}, {}]", value(&w.start), value(&w.end)),
        None => String::new(),
    }
}

pub(crate) fn formula(f: &Formula) -> String {
    match f {
        Formula::Compare { lhs, op, rhs, .. } => {
            format!("{} {} {}", expr(lhs), op.node.as_str(), expr(rhs))
        }
        Formula::Not(b, _) => format!("not {}", formula_paren(b, formula_prec(b) < 5)),
        Formula::Always {
            window: w, body, ..
        } => {
            format!(
                "always{} {}",
                window(w),
                formula_paren(body, formula_prec(body) < 5)
            )
        }
        Formula::Eventually {
            window: w, body, ..
        } => {
            format!(
                "eventually{} {}",
                window(w),
                formula_paren(body, formula_prec(body) < 5)
            )
        }
        Formula::Historically {
            window: w, body, ..
        } => {
            format!(
                "historically{} {}",
                window(w),
                formula_paren(body, formula_prec(body) < 5)
            )
        }
        Formula::Once {
            window: w, body, ..
        } => {
            format!(
                "once{} {}",
                window(w),
                formula_paren(body, formula_prec(body) < 5)
            )
        }
        Formula::Since {
            lhs,
            window: w,
            rhs,
            ..
        } => format!(
            "{} since{} {}",
            formula_paren(lhs, formula_prec(lhs) <= 4),
            window(w),
            formula_paren(rhs, formula_prec(rhs) < 4)
        ),
        Formula::Implies(a, b, _) => {
            format!(
                "{} implies {}",
                formula_paren(a, formula_prec(a) <= 1),
                formula_paren(b, formula_prec(b) < 1)
            )
        }
        Formula::Or(a, b, _) => {
            format!(
                "{} or {}",
                formula_paren(a, formula_prec(a) < 2),
                formula_paren(b, formula_prec(b) <= 2)
            )
        }
        Formula::And(a, b, _) => {
            format!(
                "{} and {}",
                formula_paren(a, formula_prec(a) < 3),
                formula_paren(b, formula_prec(b) <= 3)
            )
        }
        Formula::Until {
            lhs,
            window: w,
            rhs,
            ..
        } => format!(
            "{} until{} {}",
            formula_paren(lhs, formula_prec(lhs) <= 4),
            window(w),
            formula_paren(rhs, formula_prec(rhs) < 4)
        ),
    }
}

#[cfg(test)]
mod tests {
    use crate::{Item, format, format_source, parse};

    /// The rule line of `mission "m" { rule r: SRC }` after formatting.
    #[track_caller]
    fn rule(src: &str) -> String {
        let out = format_source(&format!("mission \"m\" {{\n  rule r: {src}\n}}\n")).unwrap();
        out.lines()
            .nth(1)
            .unwrap()
            .trim_start()
            .trim_start_matches("rule r: ")
            .to_string()
    }

    #[test]
    fn parentheses_only_where_precedence_needs_them() {
        assert_eq!(rule("((a) - (b)) - c < 1"), "a - b - c < 1");
        assert_eq!(rule("a - (b - c) < 1"), "a - (b - c) < 1");
        assert_eq!(rule("-x^2 < 1"), "-x ^ 2 < 1");
        assert_eq!(rule("(-x)^2 < 1"), "(-x) ^ 2 < 1");
        assert_eq!(rule("2^-1 < 1"), "2 ^ -1 < 1");
        assert_eq!(rule("a^(b^c) < 1"), "a ^ b ^ c < 1");
        assert_eq!(rule("(a^b)^c < 1"), "(a ^ b) ^ c < 1");
        assert_eq!(rule("2 m^2 < 1"), "2 m^2 < 1");
        assert_eq!(rule("(2 m)^2 < 1"), "2 m ^ 2 < 1");
        assert_eq!(rule("not (a < 1 and b < 2)"), "not (a < 1 and b < 2)");
        assert_eq!(
            rule("(a < 1 or b < 2) and c < 3"),
            "(a < 1 or b < 2) and c < 3"
        );
        assert_eq!(
            rule("(a < 1 implies b < 2) implies c < 3"),
            "(a < 1 implies b < 2) implies c < 3"
        );
        assert_eq!(
            rule("a < 1 implies (b < 2 implies c < 3)"),
            "a < 1 implies b < 2 implies c < 3"
        );
        assert_eq!(rule("always[0 s,1 s](a<1)"), "always [0 s, 1 s] a < 1");
        assert_eq!(rule("(x + 1) * 2 < 3"), "(x + 1) * 2 < 3");
    }

    #[test]
    fn comments_keep_their_place() {
        let src = "// head\nmission \"m\" {\n  seed 7 // why seven\n  // before map\n  map {\n    fr 1 /km^2\n    // last in map\n  } /* after */\n}\n// tail\n";
        let out = format_source(src).unwrap();
        assert_eq!(
            out,
            "// head\nmission \"m\" {\n  seed 7  // why seven\n\n  // before map\n  map {\n    fr 1 /km^2\n    // last in map\n  }  /* after */\n}\n// tail\n"
        );
        let m = parse(src).ast.unwrap();
        let kinds: Vec<bool> = m.comments.iter().map(|c| c.own_line).collect();
        assert_eq!(kinds, [true, false, true, true, false, true]);
        assert!(matches!(m.items[0], Item::Setting(_)));
        assert_eq!(format(&m), out);
    }

    #[test]
    fn comment_markers_inside_strings_are_text() {
        let src = "mission \"a // b /* c\" {\n  check golden \"x//y\" within 1 m\n}\n";
        let m = parse(src).ast.unwrap();
        assert!(m.comments.is_empty());
        assert_eq!(format_source(src).unwrap(), src);
    }
}
