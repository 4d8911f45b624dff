//! Factor values as the numbers they are (issue 16): a guidance update records each factor's
//! value with the rule that prints it ([`FactorValue`]), and the text exists only when someone
//! reads it (a trajectory file, `sortie explain`, a report, a comparison). The rules are the
//! `format!` specs the call sites used when factors were text (`{:.6}`, `{:.4}` of a heading in
//! degrees, `({:.0}, {:.0})`, …), so the text is byte for byte what they wrote: the number kept is
//! the one they formatted (a heading's degrees, a density's km⁻² value, already converted), and
//! printing it again with the same spec gives the same digits.
//!
//! [`super::Decisions`] stores a one-byte rule id per value. A fixed-point number is stored as
//! the digits it prints (N = x·10^p as a varint, 1–6 B), where one product decides them
//! (see `decimal`: never within rounding error of a printed half); otherwise, and for scientific
//! notation, as its 8-byte `f64` in the decisions' number column. Counts, ratios and words take
//! one to a few bytes. A number read back ([`super::Factors::values`]) is the `f64` nearest its
//! printed digits, so it prints what the recorded one printed, not necessarily with its bits.

use serde::{Serialize, Serializer};
use std::borrow::Cow;
use std::fmt;

/// One factor of a guidance update: its name and value.
pub type Factor = (&'static str, FactorValue<'static>);

/// How one number of a factor value is printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NumFmt {
    /// `{:.p$}`: fixed point, `p` decimals.
    Fixed(u8),
    /// `{:.p$e}`: scientific, `p` decimals.
    Exp(u8),
    /// `{:.p$} m`: fixed point and the unit after a space.
    FixedMetres(u8),
}

/// How the numbers of a [`FactorValue::List`] are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ListLayout {
    /// `a,b,c`.
    Comma,
    /// Pairs `x;y`, joined by `,`: `x1;y1,x2;y2`.
    SemiPairs,
    /// Arcs `[a, b]`, joined by ` u ` (an angle set in degrees, [`crate::AngleSet::describe`]).
    Arcs,
}

/// A factor value: numbers with the rule that prints them, or text.
#[derive(Debug, Clone, PartialEq)]
pub enum FactorValue<'a> {
    /// One number.
    Num(f64, NumFmt),
    /// `(a, b)`, each printed by the rule.
    Point([f64; 2], NumFmt),
    /// Numbers laid out by `ListLayout`, each printed by the rule.
    List(ListLayout, NumFmt, Cow<'a, [f64]>),
    /// An integer (a count, an index), printed by `Display`.
    Int(i64),
    /// `a/b` (so many of so many).
    Ratio(u64, u64),
    /// A word or a name.
    Text(Cow<'a, str>),
}

impl FactorValue<'static> {
    /// `{:.p$}` of `v`.
    pub fn fixed(v: f64, p: u8) -> FactorValue<'static> {
        FactorValue::Num(v, NumFmt::Fixed(p))
    }
    /// `{:.p$}` of `rad` in degrees.
    pub fn deg(rad: f64, p: u8) -> FactorValue<'static> {
        FactorValue::Num(rad.to_degrees(), NumFmt::Fixed(p))
    }
    /// `{:.p$e}` of `v`.
    pub fn exp(v: f64, p: u8) -> FactorValue<'static> {
        FactorValue::Num(v, NumFmt::Exp(p))
    }
    /// `({:.p$}, {:.p$})` of a point.
    pub fn point(p: [f64; 2], prec: u8) -> FactorValue<'static> {
        FactorValue::Point(p, NumFmt::Fixed(prec))
    }
    /// A count.
    pub fn count(n: usize) -> FactorValue<'static> {
        FactorValue::Int(i64::try_from(n).expect("a count below 2⁶³"))
    }
    /// `a/b`.
    pub fn ratio(a: usize, b: usize) -> FactorValue<'static> {
        FactorValue::Ratio(a as u64, b as u64)
    }
    /// Numbers `{:.p$}` joined by `,`.
    pub fn list(v: Vec<f64>, p: u8) -> FactorValue<'static> {
        FactorValue::List(ListLayout::Comma, NumFmt::Fixed(p), Cow::Owned(v))
    }
}

impl FactorValue<'_> {
    /// The text, borrowed where it is text.
    pub fn to_text(&self) -> Cow<'_, str> {
        match self {
            FactorValue::Text(s) => Cow::Borrowed(s),
            v => Cow::Owned(v.to_string()),
        }
    }
    /// The value as one number, where it is one (a count as its `f64`).
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            FactorValue::Num(v, _) => Some(v),
            FactorValue::Int(n) => Some(n as f64),
            _ => None,
        }
    }
}

impl From<&'static str> for FactorValue<'static> {
    fn from(s: &'static str) -> FactorValue<'static> {
        FactorValue::Text(Cow::Borrowed(s))
    }
}

impl From<String> for FactorValue<'static> {
    fn from(s: String) -> FactorValue<'static> {
        FactorValue::Text(Cow::Owned(s))
    }
}

fn write_num(f: &mut fmt::Formatter<'_>, v: f64, r: NumFmt) -> fmt::Result {
    match r {
        NumFmt::Fixed(p) => write!(f, "{:.*}", p as usize, v),
        NumFmt::Exp(p) => write!(f, "{:.*e}", p as usize, v),
        NumFmt::FixedMetres(p) => write!(f, "{:.*} m", p as usize, v),
    }
}

impl fmt::Display for FactorValue<'_> {
    /// The text the call site wrote when factors were text.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FactorValue::Num(v, r) => write_num(f, *v, *r),
            FactorValue::Point([a, b], r) => {
                f.write_str("(")?;
                write_num(f, *a, *r)?;
                f.write_str(", ")?;
                write_num(f, *b, *r)?;
                f.write_str(")")
            }
            FactorValue::List(ListLayout::Comma, r, v) => {
                for (k, &x) in v.iter().enumerate() {
                    if k > 0 {
                        f.write_str(",")?;
                    }
                    write_num(f, x, *r)?;
                }
                Ok(())
            }
            FactorValue::List(ListLayout::SemiPairs, r, v) => {
                for (k, xy) in v.chunks(2).enumerate() {
                    if k > 0 {
                        f.write_str(",")?;
                    }
                    write_num(f, xy[0], *r)?;
                    if let Some(&y) = xy.get(1) {
                        f.write_str(";")?;
                        write_num(f, y, *r)?;
                    }
                }
                Ok(())
            }
            FactorValue::List(ListLayout::Arcs, r, v) => {
                for (k, ab) in v.chunks(2).enumerate() {
                    if k > 0 {
                        f.write_str(" u ")?;
                    }
                    f.write_str("[")?;
                    write_num(f, ab[0], *r)?;
                    if let Some(&b) = ab.get(1) {
                        f.write_str(", ")?;
                        write_num(f, b, *r)?;
                    }
                    f.write_str("]")?;
                }
                Ok(())
            }
            FactorValue::Int(n) => write!(f, "{n}"),
            FactorValue::Ratio(a, b) => write!(f, "{a}/{b}"),
            FactorValue::Text(s) => f.write_str(s),
        }
    }
}

impl Serialize for FactorValue<'_> {
    /// As its text (a JSON string), written without an intermediate `String`.
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        match self {
            FactorValue::Text(s) => ser.serialize_str(s),
            v => ser.collect_str(v),
        }
    }
}

// The stored form, in `Decisions`' byte buffer: a rule id byte per value, then (for a list) the
// count of its numbers, (for fixed-point digits, an integer, a ratio, text) its payload as
// LEB128 varints; numbers kept as `f64` go to the decisions' number column.

/// Numeric rule ids are `layout · 30 + kind · 10 + precision`, below 150.
const MAX_PREC: u8 = 9;
const TAG_INT: u8 = 250;
const TAG_RATIO: u8 = 251;
/// Text interned in the decisions' name table (words the engine gives as `&'static str`).
const TAG_INTERNED: u8 = 252;
/// Text inline: its length and UTF-8 bytes.
const TAG_INLINE: u8 = 253;

fn num_tag(layout: u8, r: NumFmt) -> Option<u8> {
    let (kind, p) = match r {
        NumFmt::Fixed(p) => (0, p),
        NumFmt::Exp(p) => (1, p),
        NumFmt::FixedMetres(p) => (2, p),
    };
    (p <= MAX_PREC).then_some(layout * 30 + kind * 10 + p)
}

fn num_rule(tag: u8) -> (u8, NumFmt) {
    let (layout, kind, p) = (tag / 30, (tag % 30) / 10, tag % 10);
    let r = match kind {
        0 => NumFmt::Fixed(p),
        1 => NumFmt::Exp(p),
        _ => NumFmt::FixedMetres(p),
    };
    (layout, r)
}

const LAYOUT_ONE: u8 = 0;
const LAYOUT_POINT: u8 = 1;

fn list_code(l: ListLayout) -> u8 {
    match l {
        ListLayout::Comma => 2,
        ListLayout::SemiPairs => 3,
        ListLayout::Arcs => 4,
    }
}

fn list_layout(code: u8) -> ListLayout {
    match code {
        2 => ListLayout::Comma,
        3 => ListLayout::SemiPairs,
        _ => ListLayout::Arcs,
    }
}

fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let b = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

fn get_varint(bytes: &mut &[u8]) -> u64 {
    let mut v = 0u64;
    let mut shift = 0;
    loop {
        let (&b, rest) = bytes.split_first().expect("a stored varint");
        *bytes = rest;
        v |= u64::from(b & 0x7f) << shift;
        if b & 0x80 == 0 {
            return v;
        }
        shift += 7;
    }
}

fn put_inline(out: &mut Vec<u8>, s: &str) {
    out.push(TAG_INLINE);
    put_varint(out, s.len() as u64);
    out.extend_from_slice(s.as_bytes());
}

/// Append `v` to the stored form: its rule and payload to `bytes`, its numbers to `nums`;
/// `intern` gives the id of a word kept in the name table (`None`: keep text inline).
pub(super) fn encode(
    v: &FactorValue<'_>,
    bytes: &mut Vec<u8>,
    nums: &mut Vec<f64>,
    intern: Option<&mut dyn FnMut(&str) -> u32>,
) {
    let (layout, r, xs): (u8, NumFmt, &[f64]) = match v {
        FactorValue::Num(x, r) => (LAYOUT_ONE, *r, std::slice::from_ref(x)),
        FactorValue::Point(p, r) => (LAYOUT_POINT, *r, &p[..]),
        FactorValue::List(l, r, xs) => (list_code(*l), *r, xs),
        FactorValue::Int(n) => {
            bytes.push(TAG_INT);
            // Zigzag: small magnitudes of either sign take one byte.
            put_varint(bytes, ((n << 1) ^ (n >> 63)) as u64);
            return;
        }
        FactorValue::Ratio(a, b) => {
            bytes.push(TAG_RATIO);
            put_varint(bytes, *a);
            put_varint(bytes, *b);
            return;
        }
        FactorValue::Text(s) => {
            match (s, intern) {
                (Cow::Borrowed(s), Some(intern)) => {
                    let id = intern(s);
                    bytes.push(TAG_INTERNED);
                    put_varint(bytes, u64::from(id));
                }
                (s, _) => put_inline(bytes, s),
            }
            return;
        }
    };
    let count = |bytes: &mut Vec<u8>| {
        if layout >= 2 {
            put_varint(bytes, xs.len() as u64);
        }
    };
    // Fixed point: the printed digits as varints, where every number's digits are certain.
    if let Some(tag) = decimal_tag(layout, r) {
        let p = precision(r);
        // Written in place and taken back if a number's digits are not certain (no list of
        // digits allocated per value: issue 16, the swarm's decisions).
        let start = bytes.len();
        bytes.push(tag);
        count(bytes);
        if xs.iter().all(|&x| match decimal(x, p) {
            Some(d) => {
                put_varint(bytes, d);
                true
            }
            None => false,
        }) {
            return;
        }
        bytes.truncate(start);
    }
    match num_tag(layout, r) {
        Some(tag) => {
            bytes.push(tag);
            count(bytes);
            nums.extend_from_slice(xs);
        }
        None => put_inline(bytes, &v.to_string()),
    }
}

fn precision(r: NumFmt) -> u8 {
    match r {
        NumFmt::Fixed(p) | NumFmt::Exp(p) | NumFmt::FixedMetres(p) => p,
    }
}

/// Decimal rule ids (fixed point only) are `150 + layout · 20 + kind · 10 + precision`, 150–249.
const TAG_DECIMAL: u8 = 150;

fn decimal_tag(layout: u8, r: NumFmt) -> Option<u8> {
    let (kind, p) = match r {
        NumFmt::Fixed(p) => (0, p),
        NumFmt::FixedMetres(p) => (1, p),
        NumFmt::Exp(_) => return None,
    };
    (p <= MAX_PREC).then_some(TAG_DECIMAL + layout * 20 + kind * 10 + p)
}

const POW10: [f64; 10] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];

/// The digits `{:.p$}` prints for `x`, as `N · 2 + (x negative)` with `N` the printed number
/// times 10^p, where one product decides them: y = x·10^p (10^p exact, so y is within
/// |y|·2⁻⁵³ of the exact product), |y| < 2⁴⁰, and y farther than |y|·2⁻⁵² from a half-integer,
/// so the exact product rounds to the same integer as y. Near a half-integer (the printed
/// digits could go either way) or out of range: `None`, and the `f64` is kept.
fn decimal(x: f64, p: u8) -> Option<u64> {
    let y = (x * POW10[p as usize]).abs();
    // Also refuses NaN.
    if !(y < (1u64 << 40) as f64) {
        return None;
    }
    if (y.fract() - 0.5).abs() <= y * f64::EPSILON {
        return None;
    }
    Some(((y.round() as u64) << 1) | u64::from(x.is_sign_negative()))
}

/// A number from its stored digits: the `f64` nearest N·10^-p (N < 2⁴⁰, so N is exact and the
/// division is correctly rounded, well within half a unit of the p-th decimal: it prints the
/// same digits as the number recorded).
fn from_decimal(d: u64, p: u8) -> f64 {
    let x = (d >> 1) as f64 / POW10[p as usize];
    if d & 1 == 1 { -x } else { x }
}

/// Read one value back from the stored form, advancing `bytes` and `nums`; `name` reads the
/// name table.
pub(super) fn decode<'a>(
    bytes: &mut &'a [u8],
    nums: &mut &'a [f64],
    name: impl Fn(u32) -> &'a str,
) -> FactorValue<'a> {
    let all: &'a [u8] = bytes;
    let (&tag, rest) = all.split_first().expect("a stored factor value");
    *bytes = rest;
    let mut take = |n: usize| -> &'a [f64] {
        let all: &'a [f64] = nums;
        let (xs, rest) = all.split_at(n);
        *nums = rest;
        xs
    };
    match tag {
        TAG_INT => {
            let z = get_varint(bytes);
            FactorValue::Int(((z >> 1) as i64) ^ -((z & 1) as i64))
        }
        TAG_RATIO => {
            let a = get_varint(bytes);
            FactorValue::Ratio(a, get_varint(bytes))
        }
        TAG_INTERNED => {
            let id = u32::try_from(get_varint(bytes)).expect("a name id");
            FactorValue::Text(Cow::Borrowed(name(id)))
        }
        TAG_INLINE => {
            let n = get_varint(bytes) as usize;
            let all: &'a [u8] = bytes;
            let (s, rest) = all.split_at(n);
            *bytes = rest;
            let s = std::str::from_utf8(s).expect("factor text is stored from `str`s");
            FactorValue::Text(Cow::Borrowed(s))
        }
        TAG_DECIMAL..TAG_INT => {
            let k = tag - TAG_DECIMAL;
            let (layout, p) = (k / 20, k % 10);
            let r = if (k % 20) / 10 == 0 {
                NumFmt::Fixed(p)
            } else {
                NumFmt::FixedMetres(p)
            };
            let mut next = || from_decimal(get_varint(bytes), p);
            match layout {
                LAYOUT_ONE => FactorValue::Num(next(), r),
                LAYOUT_POINT => {
                    let a = next();
                    FactorValue::Point([a, next()], r)
                }
                l => {
                    let n = get_varint(bytes) as usize;
                    let xs: Vec<f64> = (0..n).map(|_| from_decimal(get_varint(bytes), p)).collect();
                    FactorValue::List(list_layout(l), r, Cow::Owned(xs))
                }
            }
        }
        _ => {
            let (layout, r) = num_rule(tag);
            match layout {
                LAYOUT_ONE => FactorValue::Num(take(1)[0], r),
                LAYOUT_POINT => {
                    let p = take(2);
                    FactorValue::Point([p[0], p[1]], r)
                }
                l => {
                    let n = get_varint(bytes) as usize;
                    FactorValue::List(list_layout(l), r, Cow::Borrowed(take(n)))
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every value goes through the stored form and comes back equal, rule and bits.
    #[test]
    fn stored_form_round_trips() {
        let vals: Vec<FactorValue<'static>> = vec![
            FactorValue::fixed(3953.799481234, 6),
            FactorValue::fixed(-0.0, 3),
            FactorValue::fixed(f64::NAN, 4),
            FactorValue::exp(1.234e-9, 9),
            FactorValue::Num(12.5, NumFmt::FixedMetres(0)),
            FactorValue::point([-1.5, 2.5], 0),
            FactorValue::list(vec![1.0, 2.0, 3.0], 6),
            FactorValue::List(ListLayout::Arcs, NumFmt::Fixed(3), vec![-30.0, 90.0].into()),
            FactorValue::List(ListLayout::SemiPairs, NumFmt::Fixed(3), vec![].into()),
            FactorValue::Int(-70000),
            FactorValue::Int(i64::MIN),
            FactorValue::Int(i64::MAX),
            FactorValue::ratio(300, 7),
            "YES".into(),
            String::from("t3 · ünïcode").into(),
            FactorValue::fixed(1.0, 12), // past the rule ids: kept as its text
        ];
        let mut names: Vec<String> = vec![];
        let mut bytes = vec![];
        let mut nums = vec![];
        for v in &vals {
            let mut intern = |s: &str| {
                names.push(s.to_string());
                (names.len() - 1) as u32
            };
            encode(v, &mut bytes, &mut nums, Some(&mut intern));
        }
        let (mut b, mut n) = (&bytes[..], &nums[..]);
        for v in &vals {
            let got = decode(&mut b, &mut n, |id| names[id as usize].as_str());
            assert_eq!(got.to_string(), v.to_string());
            match (v, &got) {
                // Scientific (and NaN): the bits; fixed point: the digits (the text above).
                (FactorValue::Num(x, r), FactorValue::Num(y, s)) => {
                    let exact = matches!(r, NumFmt::Exp(_)) || x.is_nan();
                    assert!(
                        r == s && (!exact || x.to_bits() == y.to_bits()),
                        "{v:?} {got:?}"
                    )
                }
                (FactorValue::Num(..), FactorValue::Text(_)) => {}
                (FactorValue::List(l, r, _), FactorValue::List(m, s, _)) => {
                    assert!(l == m && r == s)
                }
                (FactorValue::Point(_, r), FactorValue::Point(_, s)) => assert_eq!(r, s),
                _ => assert_eq!(&got, v),
            }
        }
        assert!(b.is_empty() && n.is_empty());
    }

    /// forall x, p ≤ 9: the digits stored for `{:.p$}` of x print what std's `{:.p$}` prints
    /// for x itself (a deterministic sweep over magnitudes, decimal ties, and raw bits).
    #[test]
    fn stored_digits_print_as_std_prints_the_number() {
        let mut xs: Vec<f64> = vec![0.0, -0.0, 0.5, 1.5, 2.5, -2.5, 0.125, 1e-12, -1e-12, 0.0005];
        let mut z: u64 = 0x9E37_79B9_7F4A_7C15;
        for k in 0..20_000 {
            z = z
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (z >> 11) as f64 / (1u64 << 53) as f64;
            let x = match k % 4 {
                0 => (u - 0.5) * 10f64.powi((k / 4 % 16) - 4),
                // Near a printed half: m + 0.5 units of the last decimal, nudged by ulps.
                1 => {
                    let p = k / 4 % 10;
                    let m = (z >> 40) as f64;
                    let h = (m + 0.5) / 10f64.powi(p);
                    f64::from_bits(h.to_bits().wrapping_add((z & 7).wrapping_sub(3)))
                }
                2 => f64::from_bits(z),
                _ => ((z >> 20) as f64) / 1000.0,
            };
            xs.push(x);
        }
        let mut decimals = 0;
        for &x in &xs {
            for p in 0..=9u8 {
                let v = FactorValue::fixed(x, p);
                let (mut bytes, mut nums) = (vec![], vec![]);
                encode(&v, &mut bytes, &mut nums, None);
                decimals += usize::from(nums.is_empty());
                let got = decode(&mut &bytes[..], &mut &nums[..], |_| "").to_string();
                assert_eq!(
                    got,
                    format!("{:.*}", p as usize, x),
                    "x = {x:e} ({:#x}), p = {p}",
                    x.to_bits()
                );
            }
        }
        // Most numbers are stored as digits, not as their 8 bytes.
        assert!(
            decimals > xs.len() * 10 / 2,
            "{decimals} of {}",
            xs.len() * 10
        );
    }

    /// The rules print what the `format!` specs they stand for print (literal specs here).
    #[test]
    fn rules_print_as_the_literal_specs() {
        for x in [
            0.0,
            -0.0,
            1e-7,
            0.5,
            2.5,
            -3953.7994815,
            1e300,
            f64::INFINITY,
            123456.0005,
        ] {
            assert_eq!(FactorValue::fixed(x, 0).to_string(), format!("{x:.0}"));
            assert_eq!(FactorValue::fixed(x, 1).to_string(), format!("{x:.1}"));
            assert_eq!(FactorValue::fixed(x, 3).to_string(), format!("{x:.3}"));
            assert_eq!(FactorValue::fixed(x, 4).to_string(), format!("{x:.4}"));
            assert_eq!(FactorValue::fixed(x, 6).to_string(), format!("{x:.6}"));
            assert_eq!(FactorValue::exp(x, 6).to_string(), format!("{x:.6e}"));
            assert_eq!(FactorValue::exp(x, 9).to_string(), format!("{x:.9e}"));
            assert_eq!(
                FactorValue::Num(x, NumFmt::FixedMetres(0)).to_string(),
                format!("{x:.0} m")
            );
            assert_eq!(
                FactorValue::deg(x, 4).to_string(),
                format!("{:.4}", x.to_degrees())
            );
            assert_eq!(
                FactorValue::point([x, -x], 0).to_string(),
                format!("({:.0}, {:.0})", x, -x)
            );
        }
        assert_eq!(
            FactorValue::List(
                ListLayout::SemiPairs,
                NumFmt::Fixed(3),
                vec![1.0, 2.0, 3.0, 4.0].into()
            )
            .to_string(),
            "1.000;2.000,3.000;4.000"
        );
        assert_eq!(
            FactorValue::List(
                ListLayout::Arcs,
                NumFmt::Fixed(3),
                vec![1.0, 2.0, 3.0, 4.0].into()
            )
            .to_string(),
            "[1.000, 2.000] u [3.000, 4.000]"
        );
        assert_eq!(FactorValue::ratio(3, 9).to_string(), "3/9");
        assert_eq!(FactorValue::count(17).to_string(), "17");
    }
}
