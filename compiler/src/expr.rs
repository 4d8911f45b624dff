//! Dimension checking and lowering of expressions (motion laws and rule signals).
//!
//! One walk serves both [`sortie_plan::Expr`] (laws of `t`) and [`sortie_plan::Signal`] (rule
//! signals): the tree shape is shared through [`Node`], and a *leaf resolver* handles what only
//! one of them knows (signal calls such as `dist(a, b)`, names such as `fr`). Constants are
//! folded, so `2 * 3 km` lowers to `Const(6000)` and a literal overflow is caught.

use crate::cx::{Cx, compatible, sp};
use crate::units::{Dim, did_you_mean};
use crate::{Code, Span, error};
use sortie_dsl::Expr as E;
use sortie_plan::{BinOp, Func};

/// The tree shapes plan::Expr and plan::Signal share.
pub trait Node: Sized {
    fn konst(v: f64) -> Self;
    fn time() -> Self;
    fn neg(a: Self) -> Self;
    fn bin(op: BinOp, a: Self, b: Self) -> Self;
    fn call(f: Func, args: Vec<Self>) -> Self;
    fn as_const(&self) -> Option<f64>;
}

/// `Node` for a type with the variants `Const`, `Time`, `Neg`, `Bin` and `Call` (both
/// `plan::Expr` and `plan::Signal`; the impls would otherwise be written twice).
macro_rules! impl_node {
    ($t:ty) => {
        impl Node for $t {
            fn konst(v: f64) -> Self {
                Self::Const(v)
            }
            fn time() -> Self {
                Self::Time
            }
            fn neg(a: Self) -> Self {
                Self::Neg(Box::new(a))
            }
            fn bin(op: BinOp, a: Self, b: Self) -> Self {
                Self::Bin(op, Box::new(a), Box::new(b))
            }
            fn call(f: Func, args: Vec<Self>) -> Self {
                Self::Call(f, args)
            }
            fn as_const(&self) -> Option<f64> {
                if let Self::Const(c) = self {
                    Some(*c)
                } else {
                    None
                }
            }
        }
    };
}

impl_node!(sortie_plan::Expr);
impl_node!(sortie_plan::Signal);

/// A lowered expression with its dimension.
#[derive(Debug, Clone)]
pub struct Typed<N> {
    pub node: N,
    pub dim: Dim,
    pub span: Span,
}

pub const FUNCTIONS: &[(&str, Func)] = &[
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("atan2", Func::Atan2),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("sqrt", Func::Sqrt),
    ("abs", Func::Abs),
    ("min", Func::Min),
    ("max", Func::Max),
    ("clamp", Func::Clamp),
];

/// What a leaf resolver says about a node.
pub enum Leaf<N> {
    /// Not mine: use the default handling.
    Pass,
    /// Handled (or reported, when `None`).
    Done(Option<Typed<N>>),
}

pub type Resolver<'r, N> = dyn FnMut(&mut Cx<'_>, &E) -> Leaf<N> + 'r;

/// Names a resolver accepts besides `t` (for "did you mean").
pub fn lower<N: Node + Clone>(
    cx: &mut Cx<'_>,
    e: &E,
    leaf: &mut Resolver<'_, N>,
    names: &[&str],
) -> Option<Typed<N>> {
    if let Leaf::Done(r) = leaf(cx, e) {
        return r;
    }
    let span = sp(e.span());
    match e {
        E::Number(n) => {
            let v = n.value();
            if !v.is_finite() {
                cx.push(error!(Code::NotFinite, span, "this number is not finite"));
                return None;
            }
            Some(Typed {
                node: N::konst(v),
                dim: Dim::NONE,
                span,
            })
        }
        E::Quantity(q) => {
            let unit = cx.unit(&q.unit.node, sp(q.unit.span))?;
            let v = unit.to_si(q.number.value());
            if !v.is_finite() {
                cx.push(error!(Code::NotFinite, span, "this number is not finite"));
                return None;
            }
            Some(Typed {
                node: N::konst(v),
                dim: unit.dim,
                span,
            })
        }
        E::Ident(i) if i.node == "t" => Some(Typed {
            node: N::time(),
            dim: Dim::TIME,
            span,
        }),
        E::Ident(i) => {
            let mut cands: Vec<&str> = vec!["t"];
            cands.extend_from_slice(names);
            let mut d = error!(
                Code::UnknownName,
                span, "unknown name `{}` in this expression", i.node
            );
            d = match did_you_mean(&i.node, cands.iter().copied()) {
                Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                None => d.with_hint(format!("the names known here are: {}", cands.join(", "))),
            };
            cx.push(d);
            None
        }
        E::Tuple(_, _) => {
            cx.push(error!(Code::DimensionMismatch, span, "a point is not allowed here"; hint: "points are arguments of `dist`"));
            None
        }
        E::Neg(a, _) => {
            let a = lower(cx, a, leaf, names)?;
            let node = match a.node.as_const() {
                Some(c) => N::konst(-c),
                None => N::neg(a.node),
            };
            Some(Typed {
                node,
                dim: a.dim,
                span,
            })
        }
        E::Bin(op, a, b, _) => {
            let a = lower(cx, a, leaf, names);
            let b = lower(cx, b, leaf, names);
            let (a, b) = (a?, b?);
            bin(cx, *op, a, b, span)
        }
        E::Call(name, args, _) => {
            let Some(&(_, f)) = FUNCTIONS.iter().find(|(n, _)| *n == name.node) else {
                let mut d = error!(
                    Code::UnknownKeyword,
                    sp(name.span),
                    "unknown function `{}`",
                    name.node
                );
                let fs: Vec<&str> = FUNCTIONS.iter().map(|f| f.0).collect();
                d = match did_you_mean(&name.node, fs.iter().copied()) {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None => d.with_hint(format!("functions: {}", fs.join(", "))),
                };
                cx.push(d);
                return None;
            };
            if args.len() != f.arity() {
                cx.push(error!(
                    Code::BadArgument,
                    span,
                    "`{}` takes {} argument{}, found {}",
                    name.node,
                    f.arity(),
                    if f.arity() == 1 { "" } else { "s" },
                    args.len()
                ));
                return None;
            }
            let lowered: Vec<Option<Typed<N>>> =
                args.iter().map(|a| lower(cx, a, leaf, names)).collect();
            let args: Vec<Typed<N>> = lowered.into_iter().collect::<Option<_>>()?;
            call(cx, f, &name.node, args, span)
        }
    }
}

fn fold<N: Node>(op: BinOp, a: f64, b: f64) -> f64 {
    match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => a / b,
        BinOp::Pow => a.powf(b),
    }
}

fn bin<N: Node>(
    cx: &mut Cx<'_>,
    op: sortie_dsl::BinOp,
    a: Typed<N>,
    b: Typed<N>,
    span: Span,
) -> Option<Typed<N>> {
    use sortie_dsl::BinOp as B;
    let (pop, dim) = match op {
        B::Add | B::Sub => {
            if !compatible(a.dim, b.dim) {
                cx.push(
                    error!(
                        Code::DimensionMismatch,
                        b.span,
                        "cannot {} {} and {}",
                        if op == B::Add { "add" } else { "subtract" },
                        a.dim,
                        b.dim
                    )
                    .with_label(a.span, format!("this is {}", a.dim))
                    .with_label(b.span, format!("this is {}", b.dim))
                    .with_hint("both sides of `+` and `-` need the same dimension"),
                );
                return None;
            }
            // Compatible dimensions differ at most in the angle exponent: keep the angle.
            let dim = if a.dim.angle != 0 { a.dim } else { b.dim };
            (if op == B::Add { BinOp::Add } else { BinOp::Sub }, dim)
        }
        B::Mul => (BinOp::Mul, overflow(cx, a.dim.checked_mul(b.dim), span)?),
        B::Div => (BinOp::Div, overflow(cx, a.dim.checked_div(b.dim), span)?),
        B::Pow => {
            if !compatible(b.dim, Dim::NONE) {
                cx.push(error!(
                    Code::BadExponent,
                    b.span, "an exponent must be dimensionless, found {}", b.dim
                ));
                return None;
            }
            if compatible(a.dim, Dim::NONE) {
                (BinOp::Pow, Dim::NONE)
            } else {
                let Some(n) = b.node.as_const() else {
                    cx.push(error!(Code::BadExponent, b.span, "the exponent of {} must be a constant", a.dim; hint: "write a whole number, e.g. `^2`"));
                    return None;
                };
                if n.fract() != 0.0 || n.abs() > 8.0 {
                    cx.push(error!(
                        Code::BadExponent,
                        b.span, "the exponent of {} must be a whole number, found {n}", a.dim
                    ));
                    return None;
                }
                (BinOp::Pow, overflow(cx, a.dim.powi(n as i32), span)?)
            }
        }
    };
    let node = match (a.node.as_const(), b.node.as_const()) {
        (Some(x), Some(y)) => {
            let v = fold::<N>(pop, x, y);
            if !v.is_finite() {
                cx.push(error!(
                    Code::NotFinite,
                    span, "this expression of constants is not finite ({v})"
                ));
                return None;
            }
            N::konst(v)
        }
        _ => N::bin(pop, a.node, b.node),
    };
    Some(Typed { node, dim, span })
}

fn overflow(cx: &mut Cx<'_>, d: Option<Dim>, span: Span) -> Option<Dim> {
    if d.is_none() {
        cx.push(error!(
            Code::BadExponent,
            span, "the dimension of this expression is out of range"
        ));
    }
    d
}

fn call<N: Node>(
    cx: &mut Cx<'_>,
    f: Func,
    name: &str,
    args: Vec<Typed<N>>,
    span: Span,
) -> Option<Typed<N>> {
    let bad = |cx: &mut Cx<'_>, a: &Typed<N>, need: &str| {
        cx.push(
            error!(
                Code::BadArgument,
                a.span, "`{name}` needs {need}, found {}", a.dim
            )
            .with_label(a.span, format!("this is {}", a.dim))
            .with_hint(if a.dim.time != 0 && a.dim.length == 0 {
                "multiply a time by a rate to make it dimensionless, e.g. `0.002 /s * t`"
                    .to_string()
            } else {
                format!(
                    "divide by a reference value, e.g. `x / 1 {}`",
                    crate::cx::example_unit(a.dim)
                )
            }),
        );
    };
    let dim = match f {
        Func::Sin | Func::Cos | Func::Tan => {
            if !compatible(args[0].dim, Dim::NONE) {
                bad(cx, &args[0], "an angle or a dimensionless argument");
                return None;
            }
            Dim::NONE
        }
        Func::Exp | Func::Ln => {
            if !compatible(args[0].dim, Dim::NONE) {
                bad(cx, &args[0], "a dimensionless argument");
                return None;
            }
            Dim::NONE
        }
        Func::Sqrt => match args[0].dim.sqrt() {
            Some(d) => d,
            None => {
                bad(cx, &args[0], "an argument whose dimension is a square");
                return None;
            }
        },
        Func::Abs => args[0].dim,
        Func::Atan2 | Func::Min | Func::Max | Func::Clamp => {
            for a in &args[1..] {
                if !compatible(a.dim, args[0].dim) {
                    cx.push(
                        error!(
                            Code::DimensionMismatch,
                            a.span,
                            "`{name}` needs arguments of one dimension: {} and {}",
                            args[0].dim,
                            a.dim
                        )
                        .with_label(args[0].span, format!("this is {}", args[0].dim)),
                    );
                    return None;
                }
            }
            if f == Func::Atan2 {
                Dim::ANGLE
            } else {
                args[0].dim
            }
        }
    };
    let consts: Option<Vec<f64>> = args.iter().map(|a| a.node.as_const()).collect();
    let node = match consts {
        Some(c) => {
            let e =
                sortie_plan::Expr::Call(f, c.into_iter().map(sortie_plan::Expr::Const).collect());
            let v = e.eval(0.0);
            if !v.is_finite() {
                cx.push(error!(
                    Code::NotFinite,
                    span, "`{name}` of these constants is not finite ({v})"
                ));
                return None;
            }
            N::konst(v)
        }
        None => N::call(f, args.into_iter().map(|a| a.node).collect()),
    };
    Some(Typed { node, dim, span })
}
