//! Units and dimensions.
//!
//! A [`Dim`] is a vector of integer exponents over three base dimensions: length, time and
//! angle. Angle is kept as its own base (although SI treats the radian as dimensionless) so that
//! `heading 60` without a unit, or a length where a heading belongs, is caught; the trigonometric
//! functions accept either an angle or a dimensionless argument, so both `sin(30 deg)` and
//! `sin(0.00002 /s * t)` check. Densities (`/km^2`) are the dimension length⁻².
//!
//! A unit is written as a product of atoms with integer powers, separated by `*` or `/`, with an
//! optional leading `/`: `m`, `km/h`, `m/s^2`, `/km^2`, `deg/s`, `m^2/s`. [`parse_unit`] gives its
//! factor to SI and its dimension; the Plan stores every value in SI (m, s, rad, per m²).

use std::fmt;

/// Exponents of length, time and angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Dim {
    pub length: i8,
    pub time: i8,
    pub angle: i8,
}

impl Dim {
    pub const NONE: Dim = Dim {
        length: 0,
        time: 0,
        angle: 0,
    };
    pub const LENGTH: Dim = Dim {
        length: 1,
        time: 0,
        angle: 0,
    };
    pub const TIME: Dim = Dim {
        length: 0,
        time: 1,
        angle: 0,
    };
    pub const ANGLE: Dim = Dim {
        length: 0,
        time: 0,
        angle: 1,
    };
    pub const SPEED: Dim = Dim {
        length: 1,
        time: -1,
        angle: 0,
    };
    pub const ACCEL: Dim = Dim {
        length: 1,
        time: -2,
        angle: 0,
    };
    pub const TURN_RATE: Dim = Dim {
        length: 0,
        time: -1,
        angle: 1,
    };
    pub const RATE: Dim = Dim {
        length: 0,
        time: -1,
        angle: 0,
    };
    pub const DENSITY: Dim = Dim {
        length: -2,
        time: 0,
        angle: 0,
    };
    pub const AREA: Dim = Dim {
        length: 2,
        time: 0,
        angle: 0,
    };
    pub const DIFFUSION: Dim = Dim {
        length: 2,
        time: -1,
        angle: 0,
    };
    /// Exposure ∫ f dt.
    pub const EXPOSURE: Dim = Dim {
        length: -2,
        time: 1,
        angle: 0,
    };

    pub fn is_none(self) -> bool {
        self == Dim::NONE
    }

    pub fn checked_mul(self, o: Dim) -> Option<Dim> {
        Some(Dim {
            length: self.length.checked_add(o.length)?,
            time: self.time.checked_add(o.time)?,
            angle: self.angle.checked_add(o.angle)?,
        })
    }

    pub fn checked_div(self, o: Dim) -> Option<Dim> {
        self.checked_mul(o.powi(-1)?)
    }

    pub fn powi(self, n: i32) -> Option<Dim> {
        let f = |e: i8| i8::try_from(i32::from(e).checked_mul(n)?).ok();
        Some(Dim {
            length: f(self.length)?,
            time: f(self.time)?,
            angle: f(self.angle)?,
        })
    }

    /// The square root, when every exponent is even.
    pub fn sqrt(self) -> Option<Dim> {
        let h = |e: i8| (e % 2 == 0).then_some(e / 2);
        Some(Dim {
            length: h(self.length)?,
            time: h(self.time)?,
            angle: h(self.angle)?,
        })
    }

    /// A dimensionless value or an angle (what `sin`, `cos`, `tan` accept).
    pub fn is_angle_like(self) -> bool {
        self == Dim::NONE || self == Dim::ANGLE
    }

    /// The SI unit of this dimension, e.g. `m/s^2`, `/m^2`, `rad/s`.
    pub fn si_unit(self) -> String {
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (sym, e) in [("m", self.length), ("s", self.time), ("rad", self.angle)] {
            let (side, e) = if e > 0 { (&mut num, e) } else { (&mut den, -e) };
            match e {
                0 => {}
                1 => side.push(sym.to_string()),
                _ => side.push(format!("{sym}^{e}")),
            }
        }
        match (num.is_empty(), den.is_empty()) {
            (true, true) => "1".into(),
            (false, true) => num.join("*"),
            (true, false) => format!("/{}", den.join("/")),
            (false, false) => format!("{}/{}", num.join("*"), den.join("/")),
        }
    }
}

impl fmt::Display for Dim {
    /// The dimension's name where it has one ("speed", "density"), else its SI unit.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match *self {
            Dim::NONE => "a dimensionless number",
            Dim::LENGTH => "length",
            Dim::TIME => "time",
            Dim::ANGLE => "angle",
            Dim::SPEED => "speed",
            Dim::ACCEL => "acceleration",
            Dim::TURN_RATE => "turn rate",
            Dim::RATE => "rate (/s)",
            Dim::DENSITY => "density",
            Dim::AREA => "area",
            Dim::DIFFUSION => "diffusion (m^2/s)",
            Dim::EXPOSURE => "exposure (density·time)",
            other => return write!(f, "a quantity in {}", other.si_unit()),
        };
        f.write_str(name)
    }
}

/// One unit atom: spelling, factor to SI, dimension.
const ATOMS: &[(&str, f64, Dim)] = &[
    ("m", 1.0, Dim::LENGTH),
    ("km", 1000.0, Dim::LENGTH),
    ("cm", 0.01, Dim::LENGTH),
    ("ft", 0.3048, Dim::LENGTH),
    ("nmi", 1852.0, Dim::LENGTH),
    ("s", 1.0, Dim::TIME),
    ("ms", 0.001, Dim::TIME),
    ("min", 60.0, Dim::TIME),
    ("h", 3600.0, Dim::TIME),
    ("rad", 1.0, Dim::ANGLE),
    ("deg", std::f64::consts::PI / 180.0, Dim::ANGLE),
    ("kt", 1852.0 / 3600.0, Dim::SPEED),
];

/// Every unit atom Sortie knows (for hints and docs).
pub fn known_atoms() -> impl Iterator<Item = &'static str> {
    ATOMS.iter().map(|a| a.0)
}

/// Spellings offered as "did you mean" candidates for a whole unknown unit.
pub const COMMON_UNITS: &[&str] = &[
    "m", "km", "ft", "nmi", "s", "min", "h", "deg", "rad", "m/s", "km/h", "kt", "m/s^2", "/km^2",
    "/m^2", "deg/s", "rad/s", "/s", "m^2/s",
];

/// A parsed unit: `v * num / den` is `v` in SI. Numerator and denominator are kept apart so
/// that `144 km/h` is exactly `144 * 1000 / 3600 = 40` m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub num: f64,
    pub den: f64,
    pub dim: Dim,
}

impl Unit {
    /// `v` in this unit, converted to SI.
    pub fn to_si(&self, v: f64) -> f64 {
        v * self.num / self.den
    }
}

/// Why a unit did not parse.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnitError {
    /// The offending atom (or the whole text when it is malformed).
    pub atom: String,
}

/// Parse a unit such as `km/h`, `m/s^2`, `/km^2`, `deg/s`.
pub fn parse_unit(text: &str) -> Result<Unit, UnitError> {
    let text: String = text.chars().filter(|c| !c.is_whitespace()).collect();
    let bad = || UnitError { atom: text.clone() };
    if text.is_empty() {
        return Err(bad());
    }
    let (mut num, mut den) = (1.0_f64, 1.0_f64);
    let mut dim = Dim::NONE;
    let mut rest = text.as_str();
    let mut sign = 1;
    if let Some(r) = rest.strip_prefix('/') {
        sign = -1;
        rest = r;
    }
    loop {
        let end = rest.find(['*', '/', '·']).unwrap_or(rest.len());
        let (atom_text, tail) = rest.split_at(end);
        let (name, power) = match atom_text.split_once('^') {
            Some((n, p)) => (n, p.parse::<i32>().map_err(|_| bad())?),
            None => (atom_text, 1),
        };
        if !(-8..=8).contains(&power) {
            return Err(bad());
        }
        let Some(&(_, f, d)) = ATOMS.iter().find(|a| a.0 == name) else {
            return Err(UnitError {
                atom: name.to_string(),
            });
        };
        let p = power * sign;
        if p > 0 {
            num *= f.powi(p);
        } else {
            den *= f.powi(-p);
        }
        dim = d.powi(p).and_then(|d| dim.checked_mul(d)).ok_or_else(bad)?;
        if tail.is_empty() {
            break;
        }
        let mut chars = tail.chars();
        sign = match chars.next() {
            Some('/') => -1,
            _ => 1,
        };
        rest = chars.as_str();
        if rest.is_empty() {
            return Err(bad());
        }
    }
    Ok(Unit { num, den, dim })
}

/// Levenshtein distance (for "did you mean" hints).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The candidate closest to `name` within a distance that makes a typo plausible.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (name.chars().count() / 3)
        .max(1)
        .max(if name.len() > 2 { 2 } else { 1 });
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| (edit_distance(&name.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, c)| (*d, *c))
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn si(v: f64, u: &str) -> (f64, Dim) {
        let u = parse_unit(u).unwrap();
        (u.to_si(v), u.dim)
    }

    #[test]
    fn conversions_to_si() {
        let (v, d) = si(144.0, "km/h");
        assert_eq!(v, 40.0);
        assert_eq!(d, Dim::SPEED);
        let (v, d) = si(0.005, "/km^2");
        assert!((v - 5e-9).abs() < 1e-24);
        assert_eq!(d, Dim::DENSITY);
        assert_eq!(si(2.0, "m/s^2").1, Dim::ACCEL);
        let (v, d) = si(10.0, "deg/s");
        assert!((v - 10f64.to_radians()).abs() < 1e-15);
        assert_eq!(d, Dim::TURN_RATE);
        assert_eq!(si(1.0, "/s").1, Dim::RATE);
        assert_eq!(si(1.0, "kt").0, 1852.0 / 3600.0);
        assert_eq!(si(1.0, "m^2/s").1, Dim::DIFFUSION);
        assert_eq!(si(3.0, "min"), (180.0, Dim::TIME));
        assert_eq!(si(1.0, "nmi").0, 1852.0);
    }

    #[test]
    fn bad_units() {
        assert_eq!(parse_unit("kmh").unwrap_err().atom, "kmh");
        assert!(parse_unit("m/").is_err());
        assert!(parse_unit("").is_err());
        assert!(parse_unit("m^x").is_err());
        assert!(parse_unit("m^99").is_err());
    }

    #[test]
    fn names_and_hints() {
        assert_eq!(Dim::SPEED.to_string(), "speed");
        assert_eq!(
            Dim::LENGTH.checked_mul(Dim::ACCEL).unwrap().to_string(),
            "a quantity in m^2/s^2"
        );
        assert_eq!(did_you_mean("convoi", ["convoy", "hawk"]), Some("convoy"));
        assert_eq!(did_you_mean("zzz", ["convoy", "hawk"]), None);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }
}
