//! Probabilistic rules and checks (issue 11): `rule r: P(φ) >= p`,
//! `rule q: quantile 0.05 of margin(clear) >= 0.001 /km^2`, `check … with probability >= p`,
//! and the mission's `confidence`. They are decided over Monte Carlo runs by `sortie-campaign`;
//! here they are checked and lowered to [`plan::ProbRule`]s, each an event a run satisfies or
//! not and the probability it must reach.

use super::{Frame, Names, rules, source_loc};
use crate::cx::{Cx, sp};
use crate::units::Dim;
use crate::{Code, error};
use sortie_dsl as ast;
use sortie_plan as plan;

/// A probability threshold in [0, 1], or an `E0703` at it.
fn probability(cx: &mut Cx<'_>, n: &ast::Number, what: &str) -> Option<f64> {
    let v = n.value();
    if (0.0..=1.0).contains(&v) {
        Some(v)
    } else {
        cx.push(
            error!(
                Code::BadProbability,
                sp(n.span),
                "{what} must lie in [0, 1], found {}",
                n.text
            )
            .with_hint("write a probability such as `0.99` (not a percentage)"),
        );
        None
    }
}

/// `P(event) op p` as "P(success) >= threshold": `<=`/`<` flip the event.
fn ge_form(op: ast::CmpOp, p: f64) -> (bool, f64) {
    match op {
        ast::CmpOp::Ge | ast::CmpOp::Gt => (false, p),
        ast::CmpOp::Le | ast::CmpOp::Lt => (true, 1.0 - p),
    }
}

fn text(cx: &Cx<'_>, s: ast::Span) -> String {
    cx.src
        .get(s.start as usize..s.end as usize)
        .unwrap_or("")
        .trim()
        .to_string()
}

/// The dimension of a rule's robustness: that of its first comparison.
fn robustness_dim(f: &plan::Formula) -> Option<Dim> {
    use plan::Formula as F;
    match f {
        F::Compare { unit, .. } => Some(match unit {
            plan::Unit::Dimensionless => Dim::NONE,
            plan::Unit::Metre => Dim::LENGTH,
            plan::Unit::Second => Dim::TIME,
            plan::Unit::MetrePerSecond => Dim::SPEED,
            plan::Unit::Radian => Dim::ANGLE,
            plan::Unit::PerSquareMetre => Dim::DENSITY,
            plan::Unit::PerSquareMetreSecond => Dim::EXPOSURE,
        }),
        F::Not(a) => robustness_dim(a),
        F::And(a, b) | F::Or(a, b) | F::Implies(a, b) => {
            robustness_dim(a).or_else(|| robustness_dim(b))
        }
        F::Always { body, .. }
        | F::Eventually { body, .. }
        | F::Historically { body, .. }
        | F::Once { body, .. } => robustness_dim(body),
        F::Until { lhs, rhs, .. } | F::Since { lhs, rhs, .. } => {
            robustness_dim(lhs).or_else(|| robustness_dim(rhs))
        }
    }
}

/// `rule NAME: P(φ) op p` or `rule NAME: quantile q of margin(r) op v`.
pub(super) fn prob_rule(
    cx: &mut Cx<'_>,
    frame: &Frame,
    names: &Names,
    rules_out: &[plan::Rule],
    r: &ast::ProbRule,
) -> Option<plan::ProbRule> {
    let loc = source_loc(cx, r.span);
    let written = text(cx, r.span);
    match &r.body {
        ast::ProbBody::P {
            formula,
            op,
            threshold,
        } => {
            let p = probability(cx, threshold, "the probability threshold");
            let inner = ast::Rule {
                name: r.name.clone(),
                formula: formula.clone(),
                vacuous_ok: None,
                span: r.span,
            };
            let rule = rules::rule(cx, frame, names, &inner);
            let (negate, threshold) = ge_form(op.node, p?);
            Some(plan::ProbRule {
                name: r.name.node.clone(),
                event: plan::ProbEvent::Formula {
                    rule: rule?,
                    negate,
                },
                threshold,
                text: written,
                loc,
            })
        }
        ast::ProbBody::Quantile { q, rule, op, value } => {
            let qv = q.value();
            let q_ok = if qv > 0.0 && qv < 1.0 {
                Some(qv)
            } else {
                cx.push(
                    error!(
                        Code::BadProbability,
                        sp(q.span),
                        "a quantile must lie in (0, 1), found {}",
                        q.text
                    )
                    .with_hint("write e.g. `quantile 0.05 of margin(clear) >= 0 m`"),
                );
                None
            };
            let Some(target) = rules_out.iter().find(|x| x.name == rule.node) else {
                let known = rules_out.iter().map(|x| x.name.as_str());
                let mut d = error!(
                    Code::UnknownName,
                    sp(rule.span),
                    "no rule named `{}`",
                    rule.node
                );
                if let Some(h) = crate::units::did_you_mean(&rule.node, known) {
                    d = d.with_hint(format!("did you mean `{h}`?"));
                }
                cx.push(d);
                return None;
            };
            let dim = robustness_dim(&target.formula).unwrap_or(Dim::NONE);
            let v = cx.quantity(value, dim, "the quantile's bound");
            let qv = q_ok?;
            let v = v?;
            // Q_q ≥ v ⇔ P(margin < v) ≤ q ⇔ P(margin ≥ v) ≥ 1 − q; Q_q ≤ v ⇔ P(margin ≤ v) ≥ q.
            let (at_least, threshold) = match op.node {
                ast::CmpOp::Ge | ast::CmpOp::Gt => (true, 1.0 - qv),
                ast::CmpOp::Le | ast::CmpOp::Lt => (false, qv),
            };
            Some(plan::ProbRule {
                name: r.name.node.clone(),
                event: plan::ProbEvent::Margin {
                    rule: rule.node.clone(),
                    value: v.v,
                    at_least,
                },
                threshold,
                text: written,
                loc,
            })
        }
    }
}

/// `check … with probability op p`.
pub(super) fn prob_check(
    cx: &mut Cx<'_>,
    frame: &Frame,
    names: &Names,
    c: &ast::Check,
    pb: &ast::ProbBound,
) -> Option<plan::ProbRule> {
    let p = probability(cx, &pb.threshold, "the probability threshold");
    let plain = ast::Check {
        probability: None,
        ..c.clone()
    };
    let check = rules::check(cx, frame, names, &plain);
    let p = p?;
    if matches!(pb.op.node, ast::CmpOp::Le | ast::CmpOp::Lt) {
        cx.push(
            error!(
                Code::BadProbability,
                sp(pb.op.span),
                "a check holds with probability at least p"
            )
            .with_hint("write `with probability >= p`"),
        );
        return None;
    }
    Some(plan::ProbRule {
        name: format!("check {}", c.property.node.as_str()),
        event: plan::ProbEvent::Check { check: check? },
        threshold: p,
        text: text(cx, c.span),
        loc: source_loc(cx, c.span),
    })
}

/// `confidence 0.99`: in (0, 1).
pub(super) fn confidence(cx: &mut Cx<'_>, v: &ast::Value) -> Option<f64> {
    let q = cx.quantity(v, Dim::NONE, "the confidence")?;
    if q.v > 0.0 && q.v < 1.0 {
        Some(q.v)
    } else {
        cx.push(
            error!(
                Code::BadProbability,
                q.span, "the confidence must lie in (0, 1), found {}", q.v
            )
            .with_hint("write e.g. `confidence 0.95`"),
        );
        None
    }
}
