//! Values with units, as a user writes them in a tolerance file or on the
//! command line: a bare number (SI) or `"<number> <unit>"` (the space is
//! optional: `29um`). Every use site states the [`Kind`] of quantity it
//! expects, and a unit of another kind is an error (`29 um` is not an angle).

use std::f64::consts::PI;

/// The physical quantity a value stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// m
    Length,
    /// rad
    Angle,
    /// N/m
    LinearStiffness,
    /// N·m/rad
    AngularStiffness,
    /// N (also N·m/m and N/rad, the off-diagonal blocks of a 6 × 6 stiffness)
    Force,
    /// Pa
    Pressure,
    /// J
    Energy,
    /// a pure number
    Dimensionless,
}

impl Kind {
    /// "a length", "an angle", … for messages.
    pub fn noun(self) -> &'static str {
        match self {
            Kind::Length => "a length",
            Kind::Angle => "an angle",
            Kind::LinearStiffness => "a linear stiffness",
            Kind::AngularStiffness => "an angular stiffness",
            Kind::Force => "a force",
            Kind::Pressure => "a pressure",
            Kind::Energy => "an energy",
            Kind::Dimensionless => "a pure number",
        }
    }

    /// The SI unit, for messages.
    pub fn si_unit(self) -> &'static str {
        match self {
            Kind::Length => "m",
            Kind::Angle => "rad",
            Kind::LinearStiffness => "N/m",
            Kind::AngularStiffness => "N·m/rad",
            Kind::Force => "N",
            Kind::Pressure => "Pa",
            Kind::Energy => "J",
            Kind::Dimensionless => "",
        }
    }

    /// The largest magnitude (SI) a value of this kind may have, where that does
    /// not depend on the robot: angles [`MAX_ANGLE`], stiffnesses, forces,
    /// pressures, energies and pure numbers [`MAX_MATERIAL`]. Lengths are judged
    /// against the robot's size once the URDF is read (`None` here).
    pub fn limit(self) -> Option<f64> {
        match self {
            Kind::Length => None,
            Kind::Angle => Some(MAX_ANGLE),
            _ => Some(MAX_MATERIAL),
        }
    }

    /// The unit names accepted for this kind, for messages.
    pub fn unit_names(self) -> Vec<&'static str> {
        UNITS
            .iter()
            .filter(|u| u.kind == self)
            .map(|u| u.name)
            .collect()
    }
}

/// One accepted unit: its spelling, its kind and its size in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    pub kind: Kind,
    pub factor: f64,
}

const fn u(name: &'static str, kind: Kind, factor: f64) -> Unit {
    Unit { name, kind, factor }
}

const DEG: f64 = PI / 180.0;

/// The largest angle (rad) a value may have: a thousand turns. Joint values of
/// continuous joints may wind several turns and "10 rad" is the usual spelling of a
/// free axial rotation; beyond 1000 turns an angle is a typo or a generated
/// overflow (at 2000π rad a double still resolves 1e-12 rad, far below any gap).
pub const MAX_ANGLE: f64 = 2000.0 * PI;

/// The largest stiffness, force, pressure or energy (SI) a value may have. The
/// stiffest material (diamond) has E ≈ 1.2e12 Pa and a steel block of 1 m² over
/// 1 nm is 2e20 N/m; 1e30 leaves ten orders above that for "rigid" and keeps every
/// product with the lengths and angles above inside the range of a double.
pub const MAX_MATERIAL: f64 = 1e30;

/// Every accepted spelling. `u` and `µ` (and the Greek `μ`) both mean micro.
const UNITS: &[Unit] = &[
    u("m", Kind::Length, 1.0),
    u("cm", Kind::Length, 1e-2),
    u("mm", Kind::Length, 1e-3),
    u("um", Kind::Length, 1e-6),
    u("µm", Kind::Length, 1e-6),
    u("μm", Kind::Length, 1e-6),
    u("nm", Kind::Length, 1e-9),
    u("rad", Kind::Angle, 1.0),
    u("mrad", Kind::Angle, 1e-3),
    u("urad", Kind::Angle, 1e-6),
    u("µrad", Kind::Angle, 1e-6),
    u("μrad", Kind::Angle, 1e-6),
    u("deg", Kind::Angle, DEG),
    u("°", Kind::Angle, DEG),
    u("arcmin", Kind::Angle, DEG / 60.0),
    u("arcsec", Kind::Angle, DEG / 3600.0),
    u("N/m", Kind::LinearStiffness, 1.0),
    u("kN/m", Kind::LinearStiffness, 1e3),
    u("N/mm", Kind::LinearStiffness, 1e3),
    u("kN/mm", Kind::LinearStiffness, 1e6),
    u("N/um", Kind::LinearStiffness, 1e6),
    u("N/µm", Kind::LinearStiffness, 1e6),
    u("N*m/rad", Kind::AngularStiffness, 1.0),
    u("Nm/rad", Kind::AngularStiffness, 1.0),
    u("N.m/rad", Kind::AngularStiffness, 1.0),
    u("N·m/rad", Kind::AngularStiffness, 1.0),
    u("kN*m/rad", Kind::AngularStiffness, 1e3),
    u("N*mm/rad", Kind::AngularStiffness, 1e-3),
    u("N*m/deg", Kind::AngularStiffness, 1.0 / DEG),
    u("Nm/deg", Kind::AngularStiffness, 1.0 / DEG),
    u("N*m/mrad", Kind::AngularStiffness, 1e3),
    u("N", Kind::Force, 1.0),
    u("kN", Kind::Force, 1e3),
    u("mN", Kind::Force, 1e-3),
    u("N/rad", Kind::Force, 1.0),
    u("Pa", Kind::Pressure, 1.0),
    u("kPa", Kind::Pressure, 1e3),
    u("MPa", Kind::Pressure, 1e6),
    u("GPa", Kind::Pressure, 1e9),
    u("N/mm^2", Kind::Pressure, 1e6),
    u("J", Kind::Energy, 1.0),
    u("kJ", Kind::Energy, 1e3),
    u("mJ", Kind::Energy, 1e-3),
    u("uJ", Kind::Energy, 1e-6),
    u("µJ", Kind::Energy, 1e-6),
    u("%", Kind::Dimensionless, 1e-2),
];

/// A value as written, checked for a finite number and a known unit but not
/// yet against a kind (for values whose kind depends on a joint's type).
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// The number as written, before the unit's factor.
    pub number: f64,
    pub unit: Option<Unit>,
    /// The text as written, for messages and for finding it in the file.
    pub text: String,
}

impl Quantity {
    /// A bare number (SI); NaN and infinities are rejected.
    pub fn bare(number: f64) -> Result<Quantity, String> {
        if !number.is_finite() {
            return Err(format!("`{number}` is not a finite number"));
        }
        // `{:e}` beyond the ordinary range: `1e300` and not its 301 digits.
        let text = if number != 0.0 && !(1e-5..1e16).contains(&number.abs()) {
            format!("{number:e}")
        } else {
            number.to_string()
        };
        Ok(Quantity {
            number,
            unit: None,
            text,
        })
    }

    /// Parse `"<number> <unit>"`, `"<number><unit>"` or a bare number.
    /// One pass over the text: the number is the longest prefix that reads as
    /// a decimal float (see [`number_len`]), the rest is the unit.
    pub fn parse(text: &str) -> Result<Quantity, String> {
        let t = text.trim();
        let split = number_len(t);
        let number: f64 = match t[..split].parse() {
            Ok(x) if split > 0 => x,
            _ => {
                return Err(format!(
                    "{} is not a value: expected a number, optionally followed by a unit \
                     (e.g. `29 um`, `1 deg`, `60 GPa`)",
                    quoted(t)
                ))
            }
        };
        if !number.is_finite() {
            return Err(format!("{} is not a finite number", quoted(t)));
        }
        let name = t[split..].trim();
        if name.is_empty() {
            return Ok(Quantity {
                number,
                unit: None,
                text: t.to_string(),
            });
        }
        let unit = UNITS
            .iter()
            .find(|u| u.name == name)
            .copied()
            .ok_or_else(|| {
                let hint = crate::error::suggestion(name, UNITS.iter().map(|u| u.name));
                format!("unknown unit {} in {}{hint}", quoted(name), quoted(t))
            })?;
        Ok(Quantity {
            number,
            unit: Some(unit),
            text: t.to_string(),
        })
    }

    /// The value in SI units, if the unit is of the `expected` kind (bare numbers always are),
    /// finite after the unit's factor and within the kind's [`Kind::limit`].
    pub fn si(&self, expected: Kind) -> Result<f64, String> {
        let v = match self.unit {
            None => self.number,
            Some(u) if u.kind == expected => self.number * u.factor,
            Some(u) => {
                return Err(format!(
                    "{} is {}, expected {} (units: {})",
                    quoted(&self.text),
                    u.kind.noun(),
                    expected.noun(),
                    expected.unit_names().join(", ")
                ))
            }
        };
        if !v.is_finite() {
            return Err(format!(
                "{} overflows: it is beyond the range of a number in SI ({:e} {})",
                quoted(&self.text),
                f64::MAX,
                expected.si_unit()
            ));
        }
        match expected.limit() {
            Some(limit) if v.abs() > limit => Err(format!(
                "{} is {}, beyond any sensible {} (at most {limit:.4e} {} in magnitude)",
                quoted(&self.text),
                format_si(v, expected),
                expected
                    .noun()
                    .trim_start_matches("an ")
                    .trim_start_matches("a "),
                expected.si_unit()
            )),
            _ => Ok(v),
        }
    }
}

/// `v` with its SI unit, for messages.
fn format_si(v: f64, kind: Kind) -> String {
    format!("{v:e} {}", kind.si_unit())
}

/// Byte length of the longest prefix of `t` that is a decimal float as Rust
/// reads it: sign, digits with an optional point, an optional exponent; or
/// `inf`, `infinity`, `nan` (any case), which the caller rejects as not finite.
/// Linear in the prefix: a long run of digits followed by letters costs one pass.
pub fn number_len(t: &str) -> usize {
    let b = t.as_bytes();
    let mut i = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    for word in ["infinity", "inf", "nan"] {
        let end = i + word.len();
        if b.len() >= end && b[i..end].eq_ignore_ascii_case(word.as_bytes()) {
            return end;
        }
    }
    let digits = |from: usize| b[from..].iter().take_while(|c| c.is_ascii_digit()).count();
    let int = digits(i);
    i += int;
    let mut frac = 0;
    if b.get(i) == Some(&b'.') {
        frac = digits(i + 1);
        if int + frac > 0 {
            i += 1 + frac;
        }
    }
    if int + frac == 0 {
        return 0;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(b.get(i + 1), Some(b'+' | b'-')));
        let exp = digits(i + 1 + sign);
        if exp > 0 {
            i += 1 + sign + exp;
        }
    }
    i
}

/// `` `text` `` for a message, shortened to its first 40 characters when longer
/// (a message quoting a 10 MB value is not a message).
pub fn quoted(text: &str) -> String {
    crate::error::quoted(text)
}

/// Parse a value of the given kind to SI: `parse_si("29 um", Kind::Length) = 2.9e-5`.
pub fn parse_si(text: &str, kind: Kind) -> Result<f64, String> {
    Quantity::parse(text)?.si(kind)
}

/// A sign constraint checked together with the unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    Any,
    NonNegative,
    Positive,
}

impl Sign {
    /// `Ok(v)` when `v` satisfies the constraint, else a message quoting `text`.
    pub fn check(self, v: f64, text: &str) -> Result<f64, String> {
        match self {
            Sign::NonNegative if v < 0.0 => Err(format!("`{text}` is negative, expected ≥ 0")),
            Sign::Positive if v <= 0.0 => Err(format!("`{text}` is not positive, expected > 0")),
            _ => Ok(v),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spellings_convert_to_si() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1.0);
        assert!(close(parse_si("29 um", Kind::Length).unwrap(), 2.9e-5));
        assert!(close(parse_si("29um", Kind::Length).unwrap(), 2.9e-5));
        assert!(close(parse_si("-400 mm", Kind::Length).unwrap(), -0.4));
        assert!(close(
            parse_si("1e8 N*m/rad", Kind::AngularStiffness).unwrap(),
            1e8
        ));
        assert!(close(parse_si("3e-3m", Kind::Length).unwrap(), 3e-3));
        assert!(close(parse_si("180 deg", Kind::Angle).unwrap(), PI));
        assert!(close(parse_si("0.5", Kind::Angle).unwrap(), 0.5));
    }

    #[test]
    fn the_number_is_the_longest_float_prefix() {
        assert_eq!(number_len("1.5e3mm"), 5);
        assert_eq!(number_len("-.5 deg"), 3);
        assert_eq!(number_len("2e"), 1);
        assert_eq!(number_len("2e+"), 1);
        assert_eq!(number_len("7."), 2);
        assert_eq!(number_len("."), 0);
        assert_eq!(number_len("+Infinity m"), 9);
        assert_eq!(number_len("mm"), 0);
        assert!((parse_si("1.5e3mm", Kind::Length).unwrap() - 1.5).abs() < 1e-15);
        let e = parse_si("2e", Kind::Length).unwrap_err();
        assert!(e.contains("unknown unit `e`"), "{e}");
        assert!(parse_si("1e309 m", Kind::Length)
            .unwrap_err()
            .contains("not a finite"));
    }

    #[test]
    fn overflow_and_absurd_magnitudes_are_named() {
        let e = parse_si("1e300 GPa", Kind::Pressure).unwrap_err();
        assert!(e.contains("`1e300 GPa` overflows"), "{e}");
        let e = parse_si("1e31", Kind::LinearStiffness).unwrap_err();
        assert!(e.contains("beyond any sensible linear stiffness"), "{e}");
        let e = parse_si("1e4 rad", Kind::Angle).unwrap_err();
        assert!(e.contains("beyond any sensible angle"), "{e}");
        assert!(parse_si("10 rad", Kind::Angle).is_ok());
        assert!(parse_si("1e12 N/m", Kind::LinearStiffness).is_ok());
        // Lengths are judged against the robot once it is known.
        assert!(parse_si("1e300 m", Kind::Length).is_ok());
    }

    #[test]
    fn wrong_kind_unknown_unit_and_nan_are_named() {
        let e = parse_si("29 um", Kind::Angle).unwrap_err();
        assert!(e.contains("is a length, expected an angle"), "{e}");
        let e = parse_si("29 umm", Kind::Length).unwrap_err();
        assert!(
            e.contains("unknown unit `umm`") && e.contains("did you mean"),
            "{e}"
        );
        assert!(parse_si("nan", Kind::Length).is_err());
        assert!(parse_si("inf mm", Kind::Length).is_err());
        assert!(parse_si("mm", Kind::Length).is_err());
    }
}
