//! Text → AST. The only module that sees pest: it turns `Pair<Rule>` into [`crate::ast`] nodes,
//! copying byte spans into the dsl's own [`Span`], and pest errors into [`SyntaxError`]s.
//!
//! [`parse`] first tries the hand-written reader (`descent.rs`), which gives a tree only where
//! this module would give the same one; otherwise (a syntax error, a tree too deep, anything it
//! does not vouch for) pest parses the file and its result — tree or errors — is the answer.
//! [`parse_pest`] is the pest path alone, the reference `parse` is tested against.

use pest::Parser as _;
use pest::iterators::Pair;

use crate::ast::{
    BinOp, Bound, Check, CmpOp, Comment, Dist, DistKind, Expect, Expr, Formula, Guidance, Ident,
    Item, Law, LawVar, Map, MapEntry, Mission, Number, Param, Phase, Predict, ProbBody, ProbBound,
    ProbRule, Property, Quantity, Selection, Span, Spanned, Str, Strategy, Target, TargetEntry,
    Team, TeamKind, Terrain, Threat, ThreatKind, Timed, Uav, UavEntry, Value, Window, Zone,
    ZoneShape,
};
use crate::tree;
use crate::{Parsed, SyntaxError};

#[derive(pest_derive::Parser)]
#[grammar = "mission.pest"]
struct MissionParser;

/// Brackets nested deeper than this are refused before pest runs (pest recurses per bracket).
pub const MAX_NESTING: usize = 64;
/// Expression and formula trees deeper than this are refused (the formatter and `Drop` recurse).
pub const MAX_TREE_DEPTH: usize = 128;

pub(crate) fn parse(src: &str) -> Parsed {
    parse_with(src, true).0
}

/// The pest parse alone (the reference [`parse`] must equal).
pub(crate) fn parse_pest(src: &str) -> Parsed {
    parse_with(src, false).0
}

/// The parse, and whether the hand-written reader made the tree (for the differential tests).
pub(crate) fn parse_with(src: &str, descent: bool) -> (Parsed, bool) {
    if src.len() > u32::MAX as usize / 2 {
        return (
            fail(SyntaxError {
                span: Span::new(0, 0),
                message: "file too large".into(),
                expected: vec![],
                hint: Some("split the mission; spans are 32-bit byte offsets".into()),
                related: None,
            }),
            false,
        );
    }
    // The scan runs first: it refuses nesting deeper than MAX_NESTING, which bounds the
    // recursion of both readers.
    let (comments, scan_err) = scan(src);
    if let Some(e) = scan_err {
        return (fail(e), false);
    }
    let fast = if descent {
        crate::descent::parse(src)
    } else {
        None
    };
    let used_descent = fast.is_some();
    let (mut mission, errors) = match fast {
        Some(mission) => (mission, vec![]),
        None => {
            let pairs = match MissionParser::parse(Rule::mission, src) {
                Ok(p) => p,
                Err(e) => return (fail(convert_error(src, e)), false),
            };
            let mut b = Builder { errors: vec![] };
            let mission_pair = pairs.into_iter().next().expect("mission rule matched");
            (b.mission(mission_pair), b.errors)
        }
    };
    // The mission rule's span runs to EOI (past trailing comments); end it at its `}` so the
    // formatter can tell comments inside the block from comments after it.
    if let Some(close) = last_brace_outside(src, &comments) {
        mission.span.end = close as u32 + 1;
    }
    mission.comments = comments;
    let parsed = if errors.is_empty() {
        Parsed {
            ast: Some(mission),
            errors: vec![],
        }
    } else {
        Parsed { ast: None, errors }
    };
    (parsed, used_descent)
}

fn last_brace_outside(src: &str, comments: &[Comment]) -> Option<usize> {
    // Comments are sorted by position: walk them backwards alongside the braces.
    let mut cs = comments.iter().rev().peekable();
    src.bytes()
        .enumerate()
        .rev()
        .filter(|&(_, b)| b == b'}')
        .map(|(i, _)| i)
        .find(|&i| {
            while cs.peek().is_some_and(|c| c.span.start as usize > i) {
                cs.next();
            }
            !cs.peek().is_some_and(|c| c.span.range().contains(&i))
        })
}

fn fail(e: SyntaxError) -> Parsed {
    Parsed {
        ast: None,
        errors: vec![e],
    }
}

// ------------------------------------------------------------------------------------------------
// Comment scan and nesting guard
// ------------------------------------------------------------------------------------------------

/// Collect comments (outside strings) and refuse bracket nesting deeper than [`MAX_NESTING`].
fn scan(src: &str) -> (Vec<Comment>, Option<SyntaxError>) {
    let bytes = src.as_bytes();
    let mut comments = vec![];
    let mut depth = 0usize;
    let mut i = 0;
    let mut line_start = 0;
    while i < bytes.len() {
        let c = bytes[i];
        match c {
            b'\n' => {
                line_start = i + 1;
                i += 1;
            }
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                    if bytes[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                i += 1;
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') || bytes.get(i + 1) == Some(&b'*') => {
                let start = i;
                let block = bytes[i + 1] == b'*';
                if block {
                    i += 2;
                    while i < bytes.len() && !(bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/'))
                    {
                        i += 1;
                    }
                    i = (i + 2).min(bytes.len());
                } else {
                    while i < bytes.len() && bytes[i] != b'\n' {
                        i += 1;
                    }
                }
                let own_line = src[line_start..start].trim().is_empty();
                // Comments are ASCII-delimited, so slicing at these byte offsets is on char
                // boundaries.
                let text = src[start..i].trim_end().to_string();
                comments.push(Comment {
                    text,
                    own_line,
                    span: Span::new(start, i),
                });
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return (
                        comments,
                        Some(SyntaxError {
                            span: Span::new(i, i + 1),
                            message: format!("brackets nested deeper than {MAX_NESTING}"),
                            expected: vec![],
                            hint: Some("simplify the expression or split it".into()),
                            related: None,
                        }),
                    );
                }
                i += 1;
            }
            b')' | b']' | b'}' => {
                depth = depth.saturating_sub(1);
                i += 1;
            }
            _ => i += 1,
        }
    }
    (comments, None)
}

// ------------------------------------------------------------------------------------------------
// Errors
// ------------------------------------------------------------------------------------------------

/// A human name for what a grammar rule stands for, used in "expected …" lists.
fn describe(r: Rule) -> Option<&'static str> {
    use Rule as R;
    Some(match r {
        R::EOI => "end of file",
        R::kw_mission => "`mission \"name\" { … }`",
        R::string => "a string in double quotes",
        R::map | R::kw_map => "`map`",
        R::target | R::kw_target => "`target`",
        R::intruder | R::kw_intruder => "`intruder`",
        R::uav | R::kw_uav => "`uav`",
        R::team | R::kw_team => "`team`",
        R::terrain | R::kw_terrain => "`terrain`",
        R::predict | R::kw_predict => "`predict`",
        R::rule | R::kw_rule => "`rule`",
        R::check | R::kw_check => "`check`",
        R::setting | R::area_setting | R::area_kw => "a setting such as `seed 7`",
        R::threat | R::kw_threat => "`threat`",
        R::zone | R::kw_zone => "`zone`",
        R::threat_kind => "a threat kind (`gaussian` or `uniform`)",
        R::polygon | R::polygon_kw => "`polygon [...]`",
        R::circle | R::circle_kw => "`circle center (x, y) radius r`",
        R::strategy => {
            "a guidance strategy (tps, sch, sim, point-search, gradient, virtual-target, standoff, cmommt)"
        }
        R::team_kind => {
            "a team kind (cooperative-tracking, rendezvous, standoff, observation, hierarchy)"
        }
        R::property => {
            "a property (no-incursion, separation, reachability, normalisation, golden, inside-area, well-clear)"
        }
        R::guidance | R::kw_guidance => "`guidance`",
        R::law | R::law_var => "a motion law such as `speed(t) = …`",
        R::phase | R::kw_from => "`from T { … }`",
        R::param | R::ident | R::multi_key => "a name",
        R::number | R::unsigned => "a number",
        R::quantity | R::quantity_u => "a quantity such as `72 km/h`",
        R::unit => "a unit",
        R::range => "a range `a .. b`",
        R::tuple | R::paren => "`(`",
        R::list => "a list `[…]`",
        R::block => "`{`",
        R::timed => "`value at time`",
        R::led_value => "a value",
        R::expr | R::product | R::unary | R::power | R::call | R::neg => "an expression",
        R::add_op | R::mul_op => "an operator",
        R::formula | R::f_or | R::f_and | R::f_until | R::f_unary | R::f_paren | R::compare => {
            "a formula"
        }
        R::cmp_op => "a comparison (`<`, `<=`, `>`, `>=`)",
        R::kw_and => "`and`",
        R::kw_or => "`or`",
        R::kw_implies => "`implies`",
        R::until_op | R::kw_until => "`until`",
        R::prefix | R::kw_not | R::kw_always | R::kw_eventually => {
            "`not`, `always` or `eventually`"
        }
        R::window => "a window `[a, b]`",
        R::selection => "`(all)` or `([a, b])`",
        R::bound => "a bound such as `>= 250 m`",
        R::waypoint => "a waypoint `(x, y)`",
        R::step_count => "a step count such as `1 step`",
        _ => return None,
    })
}

/// Known unit spellings, for hints.
pub const UNITS: &str =
    "m, km, ft, nmi, s, min, h, deg, rad, m/s, km/h, kt, m/s^2, deg/s, /s, /km^2, /m^2, m^2/s";

fn convert_error(src: &str, e: pest::error::Error<Rule>) -> SyntaxError {
    use pest::error::{ErrorVariant, InputLocation};
    let pos = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let mut expected: Vec<String> = match &e.variant {
        ErrorVariant::ParsingError { positives, .. } => positives
            .iter()
            .filter_map(|r| describe(*r))
            .map(str::to_string)
            .collect(),
        ErrorVariant::CustomError { message } => vec![message.clone()],
    };
    expected.sort();
    expected.dedup();
    // The offending token: up to the next whitespace or bracket.
    let rest = &src[pos..];
    let tok_len = rest
        .char_indices()
        .find(|(_, c)| c.is_whitespace() || "()[]{},".contains(*c))
        .map(|(i, _)| i)
        .unwrap_or(rest.len());
    let tok_len = if tok_len == 0 {
        rest.chars().next().map_or(0, char::len_utf8)
    } else {
        tok_len
    };
    let mut span = Span::new(pos, pos + tok_len);
    let found = if pos >= src.len() {
        "end of file".to_string()
    } else {
        format!("`{}`", &src[pos..pos + tok_len])
    };
    let before = src[..pos].trim_end();
    // The two tokens before the error, for the "misspelled unit" heuristics.
    let mut back = before
        .rsplit(|c: char| c.is_whitespace() || "()[]{},".contains(c))
        .filter(|w| !w.is_empty());
    let prev_word = back.next().unwrap_or("");
    let prev_prev = back.next().unwrap_or("");
    let is_number = |w: &str| !w.is_empty() && w.parse::<f64>().is_ok();
    let unitish = |w: &str| {
        w.chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '/')
    };
    let line_of = |a: usize, b: usize| !src[a.min(b)..a.max(b)].contains('\n');
    // Whether a whole word is a unit, by the grammar's own `unit` rule (so `deg/s` before a stray
    // token is never blamed).
    let is_unit = |w: &str| {
        MissionParser::parse(Rule::unit, w)
            .ok()
            .and_then(|mut p| p.next())
            .is_some_and(|p| p.as_span().end() == w.len())
    };
    let tok = &src[pos..pos + tok_len];
    // `led_value` ("a value") stands for the alternatives that start with a number or a tuple.
    let is_value_list = expected.iter().any(|x| x == "a value")
        || (expected.iter().any(|x| x.starts_with("a range")) && expected.len() > 4);
    if is_value_list {
        expected = vec!["a value".to_string()];
    }
    let mut hint = None;
    let mut related = None;
    let mut message = if expected.is_empty() {
        format!("unexpected {found}")
    } else if is_value_list {
        format!("expected a value after `{prev_word}`, found {found}")
    } else {
        format!("expected {}, found {found}", join_or(&expected))
    };
    // Where `prev_word` is: a bracket or comma may follow it.
    let prev_start = before.rfind(prev_word).unwrap_or(before.len());
    let prev_end = prev_start + prev_word.len();
    // The word before the error, with the offending token when nothing separates them
    // (`m/s^2km` fails as a whole, after `m` was read as a key).
    let glued =
        prev_end == pos && tok.starts_with(|c: char| c.is_alphanumeric() || "/^".contains(c));
    let word_end = if glued { pos + tok_len } else { prev_end };
    let word = &src[prev_start..word_end];
    // A character the language uses nowhere outside strings and comments.
    let stray = tok.chars().next().filter(|c| STRAY.contains(*c));
    let foreign = foreign_unit_before(src, pos + tok_len);
    if let (None, Some((num, w, ws))) = (stray, foreign) {
        // `speed 90 kmh`, `radius 1.5 mi`, `12 deg/sec`: a unit the language does not have,
        // wherever the parser finally stumbled (often a line later).
        message = format!("`{w}` is not a unit (after {num})");
        span = Span::new(ws, ws + w.len());
        hint = Some(foreign_hint(num, w));
        // What the parser expected after the misread word says nothing about the unit.
        expected.clear();
    } else if let Some(c) = stray {
        message = format!("unexpected `{c}`");
        span = Span::new(pos, pos + c.len_utf8());
        hint = Some(if c == ';' {
            "entries are separated by newlines (or commas), not `;`".into()
        } else {
            format!("`{c}` is not part of the .mission language outside strings and comments")
        });
    } else if is_number(prev_word) && line_of(before.len(), pos) && unitish(tok) && !is_unit(tok) {
        // `72 kmh`: a number followed by a word that is not a unit.
        if src[pos + tok_len..].starts_with('(') {
            // `2 sin(t / 1 s)`: a call after a number, not a unit.
            message = format!("expected an operator between `{prev_word}` and `{tok}(…)`");
            hint = Some(format!("multiply with `*`: `{prev_word} * {tok}(…)`"));
        } else {
            message = format!("`{tok}` is not a unit (after {prev_word})");
            hint = Some(unit_hint(src, before.len() - prev_word.len(), prev_word));
        }
    } else if is_number(prev_prev)
        && unitish(prev_word)
        && !is_unit(word)
        && line_of(prev_start, pos)
        && prev_start > 0
    {
        // `speed 72 kmh .. 180 km/h`: the word after the number was taken as the next key.
        span = Span::new(prev_start, word_end);
        if src[word_end..].starts_with('(') {
            // `2 sin(t / 1 s)`: a call after a number, not a unit.
            message = format!("expected an operator between `{prev_prev}` and `{word}(…)`");
            hint = Some(format!("multiply with `*`: `{prev_prev} * {word}(…)`"));
            expected.clear();
        } else {
            message = format!("`{word}` is not a unit (after {prev_prev})");
            let num_at = before[..prev_start].trim_end().len() - prev_prev.len();
            hint = Some(unit_hint(src, num_at, prev_prev));
        }
    } else if tok.starts_with('=') && expected.iter().any(|x| x.contains("comparison")) {
        hint = Some("rules compare with `<`, `<=`, `>`, `>=`".into());
    } else if tok.starts_with('"') {
        hint = Some("a string ends with `\"` on the same line".into());
    } else if pos >= src.len() {
        hint = Some("the file ends early: is a `}` missing?".into());
    } else if tok.starts_with('}') && is_value_list {
        hint = Some("a key needs a value before the block closes".into());
    }
    // A block keyword where it cannot stand, or the end of the file: point at the `{` that was
    // not closed where its indentation says it should be.
    if foreign.is_none()
        && stray.is_none()
        && (pos >= src.len() || BLOCK_KEYWORDS.contains(&tok))
        && let Some((open, why)) = unclosed_opener(src, pos)
    {
        let (line, head) = line_of_offset(src, open);
        related = Some((Span::new(open, open + 1), format!("this `{{` {why}")));
        hint = Some(format!(
            "is a `}}` missing? add the one that closes `{head}` (line {line})"
        ));
    }
    // A misspelled keyword: the nearest of the expected ones.
    if hint.is_none()
        && pos < src.len()
        && let Some(k) = nearest_keyword(tok, &expected)
    {
        hint = Some(format!("did you mean `{k}`?"));
    }
    SyntaxError {
        span,
        message,
        expected,
        hint,
        related,
    }
}

/// Keywords that open an item or a block: seeing one where it cannot stand usually means the
/// block before it was not closed.
const BLOCK_KEYWORDS: &[&str] = &[
    "uav", "target", "map", "rule", "check", "team", "predict", "terrain", "intruder", "zone",
    "threat", "guidance", "expect",
];

/// Unit spellings people write that the language does not have: (spelling, the unit to write,
/// how many of that unit one of the spelling is).
const FOREIGN_UNITS: &[(&str, &str, f64)] = &[
    ("kmh", "km/h", 1.0),
    ("kph", "km/h", 1.0),
    ("kmph", "km/h", 1.0),
    ("km/hr", "km/h", 1.0),
    ("mph", "km/h", 1.609344),
    ("mi", "km", 1.609344),
    ("mile", "km", 1.609344),
    ("miles", "km", 1.609344),
    ("sec", "s", 1.0),
    ("secs", "s", 1.0),
    ("second", "s", 1.0),
    ("seconds", "s", 1.0),
    ("mins", "min", 1.0),
    ("minute", "min", 1.0),
    ("minutes", "min", 1.0),
    ("hr", "h", 1.0),
    ("hrs", "h", 1.0),
    ("hour", "h", 1.0),
    ("hours", "h", 1.0),
    ("meter", "m", 1.0),
    ("meters", "m", 1.0),
    ("metre", "m", 1.0),
    ("metres", "m", 1.0),
    ("kilometers", "km", 1.0),
    ("kilometres", "km", 1.0),
    ("feet", "ft", 1.0),
    ("foot", "ft", 1.0),
    ("knot", "kt", 1.0),
    ("knots", "kt", 1.0),
    ("kts", "kt", 1.0),
    ("kn", "kt", 1.0),
    ("nm", "nmi", 1.0),
    ("degree", "deg", 1.0),
    ("degrees", "deg", 1.0),
    ("degs", "deg", 1.0),
    ("deg/sec", "deg/s", 1.0),
    ("m/sec", "m/s", 1.0),
    ("mps", "m/s", 1.0),
    ("m/s2", "m/s^2", 1.0),
    ("m/s/s", "m/s^2", 1.0),
];

fn foreign(w: &str) -> Option<(&'static str, f64)> {
    FOREIGN_UNITS
        .iter()
        .find(|(f, _, _)| f.eq_ignore_ascii_case(w))
        .map(|(_, u, k)| (*u, *k))
}

/// The last `NUMBER WORD` pair on the line of `end` or the line before, ending by `end`, whose
/// word is a unit spelling the language does not have: (number, word, word's offset).
fn foreign_unit_before(src: &str, end: usize) -> Option<(&str, &str, usize)> {
    let end = end.min(src.len());
    let line_start = src[..end].rfind('\n').map_or(0, |i| i + 1);
    let from = src[..line_start.saturating_sub(1)]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let is_sep = |c: char| c.is_whitespace() || "()[]{},".contains(c);
    let mut toks: Vec<(usize, &str)> = vec![];
    let mut i = from;
    for (k, c) in src[from..end].char_indices() {
        let at = from + k;
        if is_sep(c) {
            if at > i {
                toks.push((i, &src[i..at]));
            }
            i = at + c.len_utf8();
        }
    }
    if end > i {
        toks.push((i, &src[i..end]));
    }
    toks.windows(2)
        .rev()
        .find(|w| {
            let (a, b) = (w[0], w[1]);
            a.1.parse::<f64>().is_ok()
                && !src[a.0..b.0].contains('\n')
                && !src[from..a.0].contains("//")
                && foreign(b.1).is_some()
        })
        .map(|w| (w[0].1, w[1].1, w[1].0))
}

/// Every `NUMBER WORD` on one line (outside comments and strings) whose word is a unit spelling
/// the language does not have (`90 kmh`, `1.5 mi`): (the word's span, message, hint). Such a
/// text can parse (`radius 1.5 mi ccw` reads `mi` as the next setting), so the compiler uses
/// this to replace the diagnostics of the misread with the one the user needs.
pub fn foreign_unit_uses(src: &str) -> Vec<(Span, String, String)> {
    let mut out = vec![];
    let mut offset = 0;
    for line in src.split_inclusive('\n') {
        // Cut a `//` comment that is not inside a string.
        let mut code_end = line.len();
        let mut in_str = false;
        let lb = line.as_bytes();
        for k in 0..lb.len() {
            match lb[k] {
                b'"' => in_str = !in_str,
                b'/' if !in_str && k + 1 < lb.len() && lb[k + 1] == b'/' => {
                    code_end = k;
                    break;
                }
                _ => {}
            }
        }
        let code = &line[..code_end];
        let is_sep = |c: char| c.is_whitespace() || "()[]{},".contains(c);
        let mut toks: Vec<(usize, &str)> = vec![];
        let mut i = 0;
        for (k, c) in code.char_indices() {
            if is_sep(c) {
                if k > i {
                    toks.push((i, &code[i..k]));
                }
                i = k + c.len_utf8();
            }
        }
        if code.len() > i {
            toks.push((i, &code[i..]));
        }
        for w in toks.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a.1.parse::<f64>().is_ok() && foreign(b.1).is_some() && !code[..a.0].contains('"') {
                let at = offset + b.0;
                out.push((
                    Span::new(at, at + b.1.len()),
                    format!("`{}` is not a unit (after {})", b.1, a.1),
                    foreign_hint(a.1, b.1),
                ));
            }
        }
        offset += line.len();
    }
    out
}

/// The number written with at most 6 significant digits and no trailing zeros.
// `max(..).min(..)`, not `clamp`: a NaN exponent becomes −10 here, where `clamp` would keep NaN.
#[allow(clippy::manual_clamp)]
fn short(x: f64) -> String {
    let s = format!(
        "{:.*}",
        (5 - x.abs().log10().floor().max(-10.0).min(5.0) as i32).max(0) as usize,
        x
    );
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn foreign_hint(num: &str, w: &str) -> String {
    let (unit, k) = foreign(w).expect("a foreign unit");
    let v: f64 = num.parse().unwrap_or(0.0);
    if k == 1.0 {
        format!("write `{num} {unit}`; known units: {UNITS}")
    } else {
        format!(
            "{num} {w} is {} {unit}: write `{} {unit}` ({w} is not a unit of the language); known units: {UNITS}",
            short(v * k),
            short(v * k)
        )
    }
}

/// The hint for an unknown unit after the number at `num_at`: the spelling's own unit when it
/// is a known foreign one, else a unit of the dimension the key before the number takes.
fn unit_hint(src: &str, num_at: usize, num: &str) -> String {
    // The offset is computed back from the number's end; keep it on a character boundary.
    let mut num_at = num_at.min(src.len());
    while !src.is_char_boundary(num_at) {
        num_at -= 1;
    }
    let line_start = src[..num_at].rfind('\n').map_or(0, |i| i + 1);
    let key = src[line_start..num_at]
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .rev()
        .find(|w| w.chars().next().is_some_and(|c| c.is_ascii_alphabetic()))
        .unwrap_or("");
    let unit = match key {
        "speed" | "velocity" | "vmin" | "vmax" | "vthres" => "km/h",
        "rate" | "turn" => "deg/s",
        "accel" => "m/s^2",
        "heading" | "bearing" | "hdc" | "angle" | "rotation" => "deg",
        "duration" | "step" | "period" | "at" | "within" | "window" | "delay" | "from" | "to"
        | "replan" => "s",
        "fr" | "fmax" | "density" => "/km^2",
        "diffusion" => "m^2/s",
        _ => "m",
    };
    format!("units attach to numbers, e.g. `{num} {unit}`; known units: {UNITS}")
}

/// `(line, text of the line up to and including the brace)` of byte offset `at`.
fn line_of_offset(src: &str, at: usize) -> (usize, String) {
    let line = src[..at].matches('\n').count() + 1;
    let start = src[..at].rfind('\n').map_or(0, |i| i + 1);
    (line, src[start..=at].trim().to_string())
}

/// Indentation (leading spaces and tabs) of the line holding `at`.
fn indent_at(src: &str, at: usize) -> usize {
    let start = src[..at.min(src.len())].rfind('\n').map_or(0, |i| i + 1);
    src[start..]
        .chars()
        .take_while(|c| *c == ' ' || *c == '\t')
        .count()
}

/// The `{` most likely left unclosed before `pos`: the first whose `}` sits at another
/// indentation than its line (the `}` that closed it belonged to an outer block), else the
/// innermost open one when the token at `pos` is indented no deeper than its line (a new item
/// where the block's own entries belong), else at the end of the file the innermost open one.
/// Strings and `//` comments are skipped.
fn unclosed_opener(src: &str, pos: usize) -> Option<(usize, String)> {
    let b = src.as_bytes();
    let mut stack: Vec<usize> = vec![];
    let mut i = 0;
    let end = pos.min(src.len());
    while i < end {
        match b[i] {
            b'"' => {
                i += 1;
                while i < end && b[i] != b'"' && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if i + 1 < end && b[i + 1] == b'/' => {
                while i < end && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'{' => stack.push(i),
            b'}' => {
                let open = stack.pop()?;
                let line_start = src[..i].rfind('\n').map_or(0, |k| k + 1);
                let first_on_line = src[line_start..i].trim().is_empty();
                if first_on_line && indent_at(src, i) != indent_at(src, open) {
                    let (line, _) = line_of_offset(src, i);
                    return Some((
                        open,
                        format!(
                            "is closed only by the `}}` at line {line}, indented as an outer block's"
                        ),
                    ));
                }
            }
            _ => {}
        }
        i += 1;
    }
    let &open = stack.last()?;
    if pos >= src.len() || indent_at(src, pos) <= indent_at(src, open) {
        Some((open, "is never closed".to_string()))
    } else {
        None
    }
}

/// The expected keyword nearest to `tok` (edit distance at most a third of its length, at
/// least 1), from the backquoted names and parenthesised lists of `expected`.
fn nearest_keyword(tok: &str, expected: &[String]) -> Option<String> {
    if tok.is_empty()
        || !tok
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        return None;
    }
    let mut cands: Vec<String> = vec![];
    for e in expected {
        for (k, part) in e.split('`').enumerate() {
            if k % 2 == 1 {
                cands.push(part.to_string());
            }
        }
        if let (Some(a), Some(b)) = (e.find('('), e.rfind(')')) {
            cands.extend(e[a + 1..b].split(", ").map(str::to_string));
        }
    }
    let max = (tok.chars().count() / 3).max(1);
    cands
        .into_iter()
        .filter(|c| {
            c.chars()
                .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
        })
        .map(|c| (edit_distance(tok, &c), c))
        .filter(|(d, c)| *d > 0 && *d <= max && c != tok)
        .min()
        .map(|(_, c)| c)
}

/// Levenshtein distance over characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Characters that appear in no token of the grammar (only inside strings and comments).
const STRAY: &str = ";!@#$%&|~?'`";

fn join_or(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {}", init.join(", "), last),
    }
}

// ------------------------------------------------------------------------------------------------
// Pairs → AST
// ------------------------------------------------------------------------------------------------

struct Builder {
    errors: Vec<SyntaxError>,
}

impl Builder {
    #[inline]
    fn span(&self, p: &Pair<'_, Rule>) -> Span {
        let s = p.as_span();
        Span::new(s.start(), s.end())
    }

    /// The span of a pair ending at its last token. pest keeps the whitespace and comments it
    /// skipped before a failed trailing `?`/`*` inside a rule's span; expressions and formulas
    /// (what diagnostics underline) use this instead, so an underline never runs over the
    /// blank lines and comments after them. Items and entries keep their pest spans, which the
    /// formatter uses to place comments.
    fn tight_span(&self, p: &Pair<'_, Rule>) -> Span {
        Span::new(p.as_span().start(), tight_end(p))
    }

    fn ident(&self, p: &Pair<'_, Rule>) -> Ident {
        Spanned::new(p.as_str().to_string(), self.span(p))
    }

    fn too_deep(&mut self, span: Span) {
        if self
            .errors
            .iter()
            .any(|e| e.message.starts_with("expression nested"))
        {
            return;
        }
        self.errors.push(SyntaxError {
            span,
            message: format!("expression nested deeper than {MAX_TREE_DEPTH} levels"),
            expected: vec![],
            hint: Some("split it into simpler rules or laws".into()),
            related: None,
        });
    }

    fn mission(&mut self, p: Pair<'_, Rule>) -> Mission {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let _kw = inner.next();
        let name = self.string(inner.next().expect("mission name"));
        let mut items = vec![];
        for it in inner {
            if it.as_rule() == Rule::EOI {
                continue;
            }
            items.push(self.item(it));
        }
        Mission {
            name,
            items,
            comments: vec![],
            span,
        }
    }

    fn string(&mut self, p: Pair<'_, Rule>) -> Str {
        let span = self.span(&p);
        let body = p.into_inner().next().map_or("", |b| b.as_str());
        let mut out = String::with_capacity(body.len());
        let mut chars = body.chars();
        while let Some(c) = chars.next() {
            if c == '\\' {
                if let Some(n) = chars.next() {
                    out.push(n);
                }
            } else {
                out.push(c);
            }
        }
        Spanned::new(out, span)
    }

    fn item(&mut self, p: Pair<'_, Rule>) -> Item {
        let span = self.span(&p);
        match p.as_rule() {
            Rule::map => {
                let entries = p.into_inner().skip(1).map(|e| self.map_entry(e)).collect();
                Item::Map(Map { entries, span })
            }
            Rule::target => Item::Target(self.target(p)),
            Rule::intruder => Item::Intruder(self.target(p)),
            Rule::uav => {
                let mut inner = p.into_inner().skip(1);
                let name = self.ident(&inner.next().expect("name"));
                let entries = inner
                    .map(|e| match e.as_rule() {
                        Rule::guidance => UavEntry::Guidance(self.guidance(e)),
                        _ => UavEntry::Param(self.param(e)),
                    })
                    .collect();
                Item::Uav(Uav {
                    name,
                    entries,
                    span,
                })
            }
            Rule::team => {
                let mut inner = p.into_inner().skip(1);
                let name = self.ident(&inner.next().expect("name"));
                let k = inner.next().expect("kind");
                let kind = Spanned::new(
                    TeamKind::from_name(k.as_str()).expect("grammar admits only known kinds"),
                    self.span(&k),
                );
                let params = inner.map(|e| self.param(e)).collect();
                Item::Team(Team {
                    name,
                    kind,
                    params,
                    span,
                })
            }
            Rule::terrain => {
                let params = p.into_inner().skip(1).map(|e| self.param(e)).collect();
                Item::Terrain(Terrain { params, span })
            }
            Rule::predict => {
                let mut inner = p.into_inner().skip(1);
                let name = self.ident(&inner.next().expect("name"));
                let params = inner.map(|e| self.param(e)).collect();
                Item::Predict(Predict { name, params, span })
            }
            Rule::rule => {
                let mut inner = p.into_inner().skip(1);
                let name = self.ident(&inner.next().expect("name"));
                let formula = self.formula(inner.next().expect("formula"), 0);
                let vacuous_ok = inner.next().map(|v| self.span(&v));
                Item::Rule(Rule_ {
                    name,
                    formula,
                    vacuous_ok,
                    span,
                })
            }
            Rule::check => Item::Check(self.check(p)),
            Rule::expect => {
                let mut inner = p.into_inner().skip(1);
                let k = inner.next().expect("violation or pass");
                let violation = Spanned::new(k.as_str() == "violation", self.span(&k));
                let mut e = Expect {
                    violation,
                    name: None,
                    at: None,
                    within: None,
                    span,
                };
                for q in inner {
                    match q.as_rule() {
                        Rule::expect_name => e.name = Some(self.ident(&q)),
                        _ => {
                            // expect_at = kw_at ~ scalar ~ (sub_within ~ scalar)?
                            let mut vs = q
                                .into_inner()
                                .filter(|x| !matches!(x.as_rule(), Rule::kw_at | Rule::sub_within));
                            e.at = vs.next().map(|v| self.value(v));
                            e.within = vs.next().map(|v| self.value(v));
                        }
                    }
                }
                Item::Expect(e)
            }
            Rule::prob_rule => {
                let mut inner = p.into_inner().skip(1);
                let name = self.ident(&inner.next().expect("name"));
                let body = inner.next().expect("body");
                let body = match body.as_rule() {
                    Rule::prob_p => {
                        let mut bi = body.into_inner().skip(1);
                        let formula = self.formula(bi.next().expect("formula"), 0);
                        let op = self.cmp_op(bi.next().expect("op"));
                        let threshold = self.number(&bi.next().expect("threshold"));
                        ProbBody::P {
                            formula,
                            op,
                            threshold,
                        }
                    }
                    _ => {
                        let mut bi = body.into_inner().skip(1);
                        let q = self.number(&bi.next().expect("q"));
                        let mut bi = bi.skip(2);
                        let rule = self.ident(&bi.next().expect("rule"));
                        let op = self.cmp_op(bi.next().expect("op"));
                        let value = self.value(bi.next().expect("value"));
                        ProbBody::Quantile { q, rule, op, value }
                    }
                };
                Item::ProbRule(ProbRule { name, body, span })
            }
            Rule::area_setting => {
                let mut inner = p.into_inner();
                let kw = inner.next().expect("area");
                let subs: Vec<Param> = inner.map(|e| self.sub(e)).collect();
                Item::Setting(Param {
                    key: self.ident(&kw),
                    value: tree::params_value(subs, span),
                    span,
                })
            }
            _ => Item::Setting(self.param(p)),
        }
    }

    /// A `target` or an `intruder` (the same entries).
    fn target(&mut self, p: Pair<'_, Rule>) -> Target {
        let span = self.span(&p);
        let mut inner = p.into_inner().skip(1);
        let name = self.ident(&inner.next().expect("name"));
        let entries = inner
            .map(|e| match e.as_rule() {
                Rule::law => TargetEntry::Law(self.law(e)),
                Rule::phase => TargetEntry::Phase(self.phase(e)),
                _ => TargetEntry::Param(self.param(e)),
            })
            .collect();
        Target {
            name,
            entries,
            span,
        }
    }

    fn map_entry(&mut self, e: Pair<'_, Rule>) -> MapEntry {
        match e.as_rule() {
            Rule::threat => MapEntry::Threat(self.threat(e)),
            Rule::zone => MapEntry::Zone(self.zone(e)),
            _ => MapEntry::Param(self.param(e)),
        }
    }

    fn threat(&mut self, p: Pair<'_, Rule>) -> Threat {
        let span = self.span(&p);
        let mut inner = p.into_inner().skip(1);
        let name = self.ident(&inner.next().expect("name"));
        let k = inner.next().expect("kind");
        let kind = Spanned::new(
            if k.as_str() == "gaussian" {
                ThreatKind::Gaussian
            } else {
                ThreatKind::Uniform
            },
            self.span(&k),
        );
        let params = inner.map(|e| self.param(e)).collect();
        Threat {
            name,
            kind,
            params,
            span,
        }
    }

    fn zone(&mut self, p: Pair<'_, Rule>) -> Zone {
        let span = self.span(&p);
        let mut inner = p.into_inner().skip(1);
        let name = self.ident(&inner.next().expect("name"));
        let shape_pair = inner.next().expect("shape");
        let mut sp = shape_pair.into_inner();
        let kw = sp.next().expect("shape keyword");
        let mut params = vec![];
        let shape = if kw.as_rule() == Rule::polygon_kw {
            let list = sp.next().expect("vertices");
            let lspan = self.span(&list);
            let value = self.value(list);
            params.push(Param {
                key: Spanned::new("vertices".into(), self.span(&kw)),
                value,
                span: self.span(&kw).join(lspan),
            });
            ZoneShape::Polygon
        } else {
            params.extend(sp.map(|e| self.sub(e)));
            ZoneShape::Circle
        };
        params.extend(inner.map(|e| self.sub(e)));
        Zone {
            name,
            shape: Spanned::new(shape, self.span(&kw)),
            params,
            span,
        }
    }

    fn law(&mut self, p: Pair<'_, Rule>) -> Law {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let v = inner.next().expect("var");
        let var = Spanned::new(
            if v.as_str() == "speed" {
                LawVar::Speed
            } else {
                LawVar::Heading
            },
            self.span(&v),
        );
        let arg = self.ident(&inner.next().expect("arg"));
        let expr = self.expr(inner.next().expect("expr"), 0);
        Law {
            var,
            arg,
            expr,
            span,
        }
    }

    fn phase(&mut self, p: Pair<'_, Rule>) -> Phase {
        let span = self.span(&p);
        let mut inner = p.into_inner().skip(1);
        let from = self.value(inner.next().expect("from"));
        let laws = inner.map(|e| self.law(e)).collect();
        Phase { from, laws, span }
    }

    fn guidance(&mut self, p: Pair<'_, Rule>) -> Guidance {
        let span = self.span(&p);
        let mut inner = p.into_inner().skip(1);
        let s = inner.next().expect("strategy");
        let strategy = Spanned::new(
            Strategy::from_name(s.as_str()).expect("grammar admits only known strategies"),
            self.span(&s),
        );
        let params = inner.map(|e| self.param(e)).collect();
        Guidance {
            strategy,
            params,
            span,
        }
    }

    fn check(&mut self, p: Pair<'_, Rule>) -> Check {
        let span = self.span(&p);
        let mut inner = p.into_inner().skip(1);
        let pr = inner.next().expect("property");
        let property = Spanned::new(
            Property::from_name(pr.as_str()).expect("known property"),
            self.span(&pr),
        );
        let mut check = Check {
            property,
            selection: None,
            bound: None,
            path: None,
            params: vec![],
            probability: None,
            span,
        };
        for e in inner {
            match e.as_rule() {
                Rule::selection => {
                    let sspan = self.span(&e);
                    let mut names = vec![];
                    let mut all = false;
                    for n in e.into_inner() {
                        if n.as_rule() == Rule::kw_all {
                            all = true;
                        } else {
                            names.push(self.ident(&n));
                        }
                    }
                    check.selection = Some(if all {
                        Selection::All(sspan)
                    } else {
                        Selection::Named(names, sspan)
                    });
                }
                Rule::bound => {
                    let bspan = self.span(&e);
                    let mut bi = e.into_inner();
                    let op = self.cmp_op(bi.next().expect("op"));
                    let value = self.value(bi.next().expect("value"));
                    check.bound = Some(Bound {
                        op,
                        value,
                        span: bspan,
                    });
                }
                Rule::string => check.path = Some(self.string(e)),
                Rule::with_probability => {
                    let pspan = self.span(&e);
                    let mut pi = e.into_inner().skip(2);
                    let op = self.cmp_op(pi.next().expect("op"));
                    let threshold = self.number(&pi.next().expect("threshold"));
                    check.probability = Some(ProbBound {
                        op,
                        threshold,
                        span: pspan,
                    });
                }
                Rule::well_clear => {
                    let wspan = self.span(&e);
                    let mut wi = e.into_inner();
                    let kw = wi.next().expect("well-clear");
                    let subs: Vec<Param> = wi.map(|s| self.sub(s)).collect();
                    check.params.push(Param {
                        key: self.ident(&kw),
                        value: tree::params_value(subs, wspan),
                        span: wspan,
                    });
                }
                _ => check.params.push(self.sub(e)),
            }
        }
        check
    }

    fn cmp_op(&mut self, p: Pair<'_, Rule>) -> Spanned<CmpOp> {
        let op = match p.as_str() {
            "<" => CmpOp::Lt,
            "<=" => CmpOp::Le,
            ">" => CmpOp::Gt,
            _ => CmpOp::Ge,
        };
        Spanned::new(op, self.span(&p))
    }

    /// A `param` pair (generic `key value`, or a clause).
    fn param(&mut self, p: Pair<'_, Rule>) -> Param {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let first = inner.next().expect("param content");
        match first.as_rule() {
            Rule::start_clause
            | Rule::response_clause
            | Rule::sensor_clause
            | Rule::link_clause
            | Rule::estimator_clause
            | Rule::collision_clause
            | Rule::grid_clause
            | Rule::peak_clause
            | Rule::disk_clause
            | Rule::kd_clause
            | Rule::smoothing_clause => self.clause(first),
            Rule::multi_key | Rule::ident => {
                let key = if first.as_rule() == Rule::multi_key {
                    // Two words with spaces or tabs between (`multi_key`): stored with one space,
                    // built in one allocation.
                    let text = first.as_str();
                    let (a, b) = text.split_once([' ', '\t']).unwrap_or((text, ""));
                    let b = b.trim_start_matches([' ', '\t']);
                    let mut key = String::with_capacity(a.len() + 1 + b.len());
                    key.push_str(a);
                    if !b.is_empty() {
                        key.push(' ');
                        key.push_str(b);
                    }
                    Spanned::new(key, self.span(&first))
                } else {
                    self.ident(&first)
                };
                let value = self.value(inner.next().expect("value"));
                Param { key, value, span }
            }
            _ => unreachable!("param alternatives"),
        }
    }

    /// Clauses: a keyword, an optional head value, then fixed sub-params.
    fn clause(&mut self, p: Pair<'_, Rule>) -> Param {
        let span = self.span(&p);
        let kind = p.as_rule();
        let mut inner = p.into_inner();
        let kw = inner.next().expect("clause keyword");
        let key = self.ident(&kw);
        let has_head = matches!(
            kind,
            Rule::start_clause | Rule::estimator_clause | Rule::peak_clause | Rule::disk_clause
        );
        let head = if has_head {
            let h = inner.next().expect("head");
            Some(
                if h.as_rule() == Rule::ident || h.as_rule() == Rule::dim_word {
                    Value::Ident(self.ident(&h))
                } else {
                    self.value(h)
                },
            )
        } else {
            None
        };
        let subs: Vec<Param> = inner.map(|e| self.sub(e)).collect();
        let value = tree::clause_value(head, subs, span.end);
        Param { key, value, span }
    }

    /// A fixed sub-param pair: `<kw> value`.
    fn sub(&mut self, p: Pair<'_, Rule>) -> Param {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let kw = inner.next().expect("sub key");
        let v = inner.next().expect("sub value");
        let value = if v.as_rule() == Rule::ident || v.as_rule() == Rule::dim_word {
            Value::Ident(self.ident(&v))
        } else {
            self.value(v)
        };
        Param {
            key: self.ident(&kw),
            value,
            span,
        }
    }

    fn number(&mut self, p: &Pair<'_, Rule>) -> Number {
        Number {
            text: p.as_str().to_string(),
            span: self.span(p),
        }
    }

    fn quantity(&mut self, p: Pair<'_, Rule>) -> Quantity {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let n = inner.next().expect("number");
        let u = inner.next().expect("unit");
        Quantity {
            number: self.number(&n),
            unit: self.ident(&u),
            span,
        }
    }

    fn value(&mut self, p: Pair<'_, Rule>) -> Value {
        let span = self.span(&p);
        match p.as_rule() {
            Rule::number | Rule::unsigned => Value::Number(self.number(&p)),
            Rule::quantity | Rule::quantity_u | Rule::step_count => {
                Value::Quantity(self.quantity(p))
            }
            Rule::ident | Rule::dim_word => Value::Ident(self.ident(&p)),
            Rule::string => Value::Str(self.string(p)),
            Rule::tuple => Value::Tuple(p.into_inner().map(|e| self.value(e)).collect(), span),
            Rule::list => Value::List(p.into_inner().map(|e| self.value(e)).collect(), span),
            Rule::range => {
                let mut inner = p.into_inner();
                let a = self.value(inner.next().expect("start"));
                let b = self.value(inner.next().expect("end"));
                Value::Range(Box::new(a), Box::new(b), span)
            }
            Rule::led_value => {
                let mut inner = p.into_inner();
                let head = self.value(inner.next().expect("head"));
                match inner.next() {
                    None => head,
                    Some(tail) if tail.as_rule() == Rule::range_tail => {
                        let end = tail.into_inner().next().expect("range end");
                        Value::Range(Box::new(head), Box::new(self.value(end)), span)
                    }
                    Some(tail) => {
                        // `timed_tail`: `at`, the first time, then `timed_more`.
                        let mut ti = tail.into_inner();
                        let _at = ti.next();
                        let at = self.value(ti.next().expect("time"));
                        let first = Timed {
                            span: head.span().join(at.span()),
                            value: head,
                            at,
                        };
                        let more = ti.next().expect("timed_more").into_inner();
                        let mut keys = Vec::with_capacity(1);
                        keys.push(first);
                        keys.extend(more.map(|e| self.timed(e)));
                        Value::Timed(keys, span)
                    }
                }
            }
            Rule::timed => Value::Timed(vec![self.timed(p)], span),
            Rule::waypoint => {
                let mut inner = p.into_inner();
                let head = self.value(inner.next().expect("point"));
                let mut subs = vec![];
                while let Some(kw) = inner.next() {
                    let v = self.value(inner.next().expect("sub value"));
                    let sspan = self.span(&kw).join(v.span());
                    subs.push(Param {
                        key: self.ident(&kw),
                        value: v,
                        span: sspan,
                    });
                }
                if subs.is_empty() {
                    head
                } else {
                    Value::With(Box::new(head), subs, span)
                }
            }
            Rule::block => Value::Block(p.into_inner().map(|e| self.param(e)).collect(), span),
            Rule::dist => {
                let mut inner = p.into_inner();
                let k = inner.next().expect("kind");
                let kind = Spanned::new(
                    DistKind::from_name(k.as_str()).expect("known distribution"),
                    self.span(&k),
                );
                let args = inner.map(|e| self.value(e)).collect();
                Value::Dist(Dist { kind, args, span })
            }
            r => unreachable!("not a value: {r:?}"),
        }
    }

    fn timed(&mut self, p: Pair<'_, Rule>) -> Timed {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let value = self.value(inner.next().expect("value"));
        let _at = inner.next();
        let at = self.value(inner.next().expect("time"));
        Timed { value, at, span }
    }

    // -------------------------------------------------------------------------------- expressions

    fn expr(&mut self, p: Pair<'_, Rule>, depth: usize) -> Expr {
        let span = self.tight_span(&p);
        if depth > MAX_TREE_DEPTH {
            self.too_deep(span);
            return Expr::Number(Number {
                text: "0".into(),
                span,
            });
        }
        match p.as_rule() {
            Rule::expr | Rule::product => {
                let mut inner = p.into_inner();
                let mut acc = self.expr(inner.next().expect("operand"), depth + 1);
                let mut n = 0;
                while let Some(op) = inner.next() {
                    let rhs = self.expr(inner.next().expect("operand"), depth + 1);
                    n += 1;
                    if depth + n > MAX_TREE_DEPTH {
                        self.too_deep(span);
                        return acc;
                    }
                    let op = match op.as_str() {
                        "+" => BinOp::Add,
                        "-" => BinOp::Sub,
                        "*" => BinOp::Mul,
                        _ => BinOp::Div,
                    };
                    let s = acc.span().join(rhs.span());
                    acc = Expr::Bin(op, Box::new(acc), Box::new(rhs), s);
                }
                acc
            }
            Rule::unary => {
                let parts: Vec<Pair<'_, Rule>> = p.into_inner().collect();
                let negs: Vec<Span> = parts
                    .iter()
                    .filter(|x| x.as_rule() == Rule::neg)
                    .map(|x| self.span(x))
                    .collect();
                if depth + negs.len() > MAX_TREE_DEPTH {
                    self.too_deep(span);
                    return Expr::Number(Number {
                        text: "0".into(),
                        span,
                    });
                }
                let last = parts.into_iter().last().expect("power");
                let mut e = self.expr(last, depth + negs.len() + 1);
                for s in negs.into_iter().rev() {
                    let sp = s.join(e.span());
                    e = Expr::Neg(Box::new(e), sp);
                }
                e
            }
            Rule::power => {
                let mut inner = p.into_inner();
                let base = self.expr(inner.next().expect("base"), depth + 1);
                match inner.next() {
                    Some(exp) => {
                        let exp = self.expr(exp, depth + 1);
                        Expr::Bin(BinOp::Pow, Box::new(base), Box::new(exp), span)
                    }
                    None => base,
                }
            }
            Rule::paren => {
                let mut items: Vec<Expr> =
                    p.into_inner().map(|e| self.expr(e, depth + 1)).collect();
                if items.len() == 1 {
                    items.pop().expect("one")
                } else {
                    Expr::Tuple(items, span)
                }
            }
            Rule::call => {
                let mut inner = p.into_inner();
                let name = self.ident(&inner.next().expect("name"));
                let args = inner.map(|e| self.expr(e, depth + 1)).collect();
                Expr::Call(name, args, span)
            }
            Rule::quantity_u => Expr::Quantity(self.quantity(p)),
            Rule::unsigned => Expr::Number(self.number(&p)),
            Rule::ident => Expr::Ident(self.ident(&p)),
            r => unreachable!("not an expression: {r:?}"),
        }
    }

    // -------------------------------------------------------------------------------- formulas

    fn window(&mut self, p: Pair<'_, Rule>) -> Window {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let start = self.value(inner.next().expect("start"));
        let end = self.value(inner.next().expect("end"));
        Window { start, end, span }
    }

    fn formula(&mut self, p: Pair<'_, Rule>, depth: usize) -> Formula {
        let span = self.tight_span(&p);
        let dummy = |span| Formula::Compare {
            lhs: Expr::Number(Number {
                text: "0".into(),
                span,
            }),
            op: Spanned::new(CmpOp::Lt, span),
            rhs: Expr::Number(Number {
                text: "0".into(),
                span,
            }),
            span,
        };
        if depth > MAX_TREE_DEPTH {
            self.too_deep(span);
            return dummy(span);
        }
        match p.as_rule() {
            // Right-associative chains: fold from the right.
            Rule::formula => {
                let parts: Vec<Formula> = p
                    .into_inner()
                    .filter(|x| x.as_rule() != Rule::kw_implies)
                    .map(|x| self.formula(x, depth + 1))
                    .collect();
                if depth + parts.len() > MAX_TREE_DEPTH {
                    self.too_deep(span);
                    return dummy(span);
                }
                tree::fold_implies(parts)
            }
            Rule::f_or | Rule::f_and => {
                let kind = p.as_rule();
                let parts: Vec<Formula> = p
                    .into_inner()
                    .filter(|x| !matches!(x.as_rule(), Rule::kw_or | Rule::kw_and))
                    .map(|x| self.formula(x, depth + 1))
                    .collect();
                if depth + parts.len() > MAX_TREE_DEPTH {
                    self.too_deep(span);
                    return dummy(span);
                }
                tree::fold_left(parts, kind == Rule::f_or)
            }
            Rule::f_until => {
                let mut operands = vec![];
                let mut windows = vec![];
                for x in p.into_inner() {
                    if x.as_rule() == Rule::until_op {
                        let mut xi = x.into_inner();
                        let since = xi.next().is_some_and(|k| k.as_rule() == Rule::kw_since);
                        windows.push((
                            since,
                            xi.find(|w| w.as_rule() == Rule::window)
                                .map(|w| self.window(w)),
                        ));
                    } else {
                        operands.push(self.formula(x, depth + 1));
                    }
                }
                if depth + operands.len() > MAX_TREE_DEPTH {
                    self.too_deep(span);
                    return dummy(span);
                }
                tree::fold_until(operands, windows)
            }
            Rule::f_unary => {
                let parts: Vec<Pair<'_, Rule>> = p.into_inner().collect();
                let n = parts.len() - 1;
                if depth + n > MAX_TREE_DEPTH {
                    self.too_deep(span);
                    return dummy(span);
                }
                let mut parts = parts.into_iter();
                let prefixes: Vec<Pair<'_, Rule>> = parts.by_ref().take(n).collect();
                let mut body = self.formula(parts.next().expect("atom"), depth + n + 1);
                for pre in prefixes.into_iter().rev() {
                    let pspan = self.span(&pre);
                    let mut pi = pre.into_inner();
                    let kw = pi.next().expect("prefix keyword");
                    let window = pi.next().map(|w| self.window(w));
                    let prefix = match kw.as_rule() {
                        Rule::kw_not => tree::Prefix::Not,
                        Rule::kw_always => tree::Prefix::Always,
                        Rule::kw_historically => tree::Prefix::Historically,
                        Rule::kw_once => tree::Prefix::Once,
                        _ => tree::Prefix::Eventually,
                    };
                    body = tree::prefixed(prefix, window, pspan, body);
                }
                body
            }
            Rule::f_paren => self.formula(p.into_inner().next().expect("inner"), depth + 1),
            Rule::compare => {
                let mut inner = p.into_inner();
                let lhs = self.expr(inner.next().expect("lhs"), depth + 1);
                let op = self.cmp_op(inner.next().expect("op"));
                let rhs = self.expr(inner.next().expect("rhs"), depth + 1);
                Formula::Compare { lhs, op, rhs, span }
            }
            r => unreachable!("not a formula: {r:?}"),
        }
    }
}

/// `ast::Rule` and pest's `Rule` share a name; pest's wins in this module.
type Rule_ = crate::ast::Rule;

/// End of a pair's last non-trivia byte (see `Builder::tight_span`): a forward scan with the
/// language's lexical rules (strings with `\"`/`\\` escapes, `//` to end of line, `/* */`).
fn tight_end(p: &Pair<'_, Rule>) -> usize {
    let text = p.as_str().as_bytes();
    let (mut k, mut last) = (0, 0);
    while k < text.len() {
        match text[k] {
            b' ' | b'\t' | b'\r' | b'\n' => k += 1,
            b'/' if text.get(k + 1) == Some(&b'/') => {
                while k < text.len() && text[k] != b'\n' {
                    k += 1;
                }
            }
            b'/' if text.get(k + 1) == Some(&b'*') => {
                k += 2;
                while k < text.len() && !(text[k] == b'*' && text.get(k + 1) == Some(&b'/')) {
                    k += 1;
                }
                k = (k + 2).min(text.len());
            }
            b'"' => {
                k += 1;
                while k < text.len() && text[k] != b'"' {
                    k += if text[k] == b'\\' { 2 } else { 1 };
                }
                k = (k + 1).min(text.len());
                last = k;
            }
            _ => {
                k += 1;
                last = k;
            }
        }
    }
    p.as_span().start() + last
}
