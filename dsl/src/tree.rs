//! Tree assembly shared by the two readers (pest's builder in `parse.rs` and the hand-written
//! `descent.rs`): how operator chains fold and how a clause becomes a value is written once, so
//! the readers can differ only in how they find the pieces.

use crate::ast::{Formula, Param, Span, Value, Window};

/// `a implies b implies c` is `a implies (b implies c)`. `parts` is not empty.
pub(crate) fn fold_implies(parts: Vec<Formula>) -> Formula {
    let mut it = parts.into_iter().rev();
    let mut acc = it.next().expect("an operand");
    for lhs in it {
        let s = lhs.span().join(acc.span());
        acc = Formula::Implies(Box::new(lhs), Box::new(acc), s);
    }
    acc
}

/// `a or b or c` (`or`) or `a and b and c` (`!or`), left-associative. `parts` is not empty.
pub(crate) fn fold_left(parts: Vec<Formula>, or: bool) -> Formula {
    let mut it = parts.into_iter();
    let mut acc = it.next().expect("an operand");
    for rhs in it {
        let s = acc.span().join(rhs.span());
        acc = if or {
            Formula::Or(Box::new(acc), Box::new(rhs), s)
        } else {
            Formula::And(Box::new(acc), Box::new(rhs), s)
        };
    }
    acc
}

/// `a until[w1] b until[w2] c` is `a until[w1] (b until[w2] c)` (`since` alike); `ops[k]`
/// (`true` for `since`, and its window) sits between `operands[k]` and `operands[k + 1]`.
/// `operands` is not empty.
pub(crate) fn fold_until(
    mut operands: Vec<Formula>,
    mut ops: Vec<(bool, Option<Window>)>,
) -> Formula {
    let mut acc = operands.pop().expect("an operand");
    while let Some(lhs) = operands.pop() {
        let (since, window) = ops.pop().unwrap_or((false, None));
        let s = lhs.span().join(acc.span());
        let (lhs, rhs) = (Box::new(lhs), Box::new(acc));
        acc = if since {
            Formula::Since {
                lhs,
                window,
                rhs,
                span: s,
            }
        } else {
            Formula::Until {
                lhs,
                window,
                rhs,
                span: s,
            }
        };
    }
    acc
}

/// A clause's value: its head alone, the head with sub-params ([`Value::With`]), or the
/// sub-params alone ([`Value::Params`]); spanning head and sub-params, or empty at `end` (the
/// clause's end) when there are neither.
pub(crate) fn clause_value(head: Option<Value>, subs: Vec<Param>, end: u32) -> Value {
    let first = head
        .as_ref()
        .map(Value::span)
        .or(subs.first().map(|s| s.span));
    let last = subs
        .last()
        .map(|s| s.span)
        .or(head.as_ref().map(Value::span));
    let vspan = match (first, last) {
        (Some(a), Some(b)) => a.join(b),
        _ => Span { start: end, end },
    };
    match head {
        Some(h) if subs.is_empty() => h,
        Some(h) => Value::With(Box::new(h), subs, vspan),
        None => Value::Params(subs, vspan),
    }
}

/// Sub-params as a [`Value::Params`] spanning them (`area`, `well-clear`), or `empty` when there
/// are none.
pub(crate) fn params_value(subs: Vec<Param>, empty: Span) -> Value {
    let vspan = match (subs.first(), subs.last()) {
        (Some(f), Some(l)) => f.span.join(l.span),
        _ => empty,
    };
    Value::Params(subs, vspan)
}

/// A prefix temporal operator.
#[derive(Clone, Copy)]
pub(crate) enum Prefix {
    Not,
    Always,
    Eventually,
    Historically,
    Once,
}

/// `prefix body`, spanning the prefix (at `pspan`) and the body.
pub(crate) fn prefixed(
    prefix: Prefix,
    window: Option<Window>,
    pspan: Span,
    body: Formula,
) -> Formula {
    let span = pspan.join(body.span());
    let body = Box::new(body);
    match prefix {
        Prefix::Not => Formula::Not(body, span),
        Prefix::Always => Formula::Always { window, body, span },
        Prefix::Eventually => Formula::Eventually { window, body, span },
        Prefix::Historically => Formula::Historically { window, body, span },
        Prefix::Once => Formula::Once { window, body, span },
    }
}
