//! `requirements:` values that read a population (docs/tolerance-file.md,
//! "Requirements"): a limit that may name the quantile of the robots it applies to
//! (`max_position_error: {limit: 20 um, quantile: 99 %}`), and `yield: 99 %`.

use std::fmt;

use serde::de::{self, Deserializer, MapAccess, Visitor};
#[cfg(test)]
use serde::de::{DeserializeSeed, IntoDeserializer};

use crate::model::sidecar::values::KindSeed;
use crate::model::units::{Kind, Quantity, Sign};

/// A limit on a figure: `20 um`, or `{limit: 20 um, quantile: 99 %}` (then met when, with
/// 95 % confidence, that fraction of the robots stays within the limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitSpec {
    /// SI.
    pub limit: f64,
    /// A fraction in (0, 1), or None (every robot).
    pub quantile: Option<f64>,
}

/// A fraction in (0, 1] (`99 %`, `0.99`), named `what` in messages.
fn fraction(q: &Quantity, what: &str, open_top: bool) -> Result<f64, String> {
    let x = q.si(Kind::Dimensionless)?;
    let ok = x > 0.0 && (x < 1.0 || (!open_top && x == 1.0));
    if ok {
        Ok(x)
    } else {
        let range = if open_top { "(0, 1)" } else { "(0, 1]" };
        Err(format!(
            "{what}: {} is not a fraction in {range}; write e.g. `99 %` or 0.99",
            q.text
        ))
    }
}

struct LimitVisitor(Kind);

impl LimitVisitor {
    fn scalar<E: de::Error>(&self, q: Result<Quantity, String>) -> Result<LimitSpec, E> {
        let q = q.map_err(E::custom)?;
        let limit = KindSeed::new(self.0, Sign::NonNegative)
            .apply(&q)
            .map_err(E::custom)?;
        Ok(LimitSpec {
            limit,
            quantile: None,
        })
    }
}

impl<'de> Visitor<'de> for LimitVisitor {
    type Value = LimitSpec;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "a {} (a number in SI or a string such as `20 um`), or {{limit: …, quantile: 99 %}}",
            self.0.noun()
        )
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<LimitSpec, E> {
        self.scalar(Quantity::bare(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<LimitSpec, E> {
        self.scalar(Quantity::bare(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<LimitSpec, E> {
        self.scalar(Quantity::bare(v as f64))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<LimitSpec, E> {
        self.scalar(Quantity::parse(v))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<LimitSpec, A::Error> {
        let (mut limit, mut quantile) = (None, None);
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "limit" => {
                    limit = Some(map.next_value_seed(KindSeed::new(self.0, Sign::NonNegative))?)
                }
                "quantile" => {
                    let q: Quantity = map.next_value()?;
                    quantile = Some(fraction(&q, "quantile", true).map_err(de::Error::custom)?);
                }
                other => {
                    return Err(de::Error::custom(format!(
                        "unknown key `{other}`: a limit has `limit` and `quantile`"
                    )))
                }
            }
        }
        let limit = limit.ok_or_else(|| de::Error::custom("missing `limit`"))?;
        Ok(LimitSpec { limit, quantile })
    }
}

fn limit<'de, D: Deserializer<'de>>(d: D, kind: Kind) -> Result<Option<LimitSpec>, D::Error> {
    d.deserialize_any(LimitVisitor(kind)).map(Some)
}

/// A position-error limit.
pub fn length_limit<'de, D: Deserializer<'de>>(d: D) -> Result<Option<LimitSpec>, D::Error> {
    limit(d, Kind::Length)
}

/// An orientation-error limit.
pub fn angle_limit<'de, D: Deserializer<'de>>(d: D) -> Result<Option<LimitSpec>, D::Error> {
    limit(d, Kind::Angle)
}

/// An energy limit.
pub fn energy_limit<'de, D: Deserializer<'de>>(d: D) -> Result<Option<LimitSpec>, D::Error> {
    limit(d, Kind::Energy)
}

/// `yield:` — the fraction of the robots that must meet the other requirements.
pub fn yield_fraction<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    let q: Quantity = serde::Deserialize::deserialize(d)?;
    fraction(&q, "yield", false)
        .map(Some)
        .map_err(de::Error::custom)
}

/// A [`LimitSpec`] read from a YAML text (tests).
#[cfg(test)]
fn parse(text: &str, kind: Kind) -> Result<LimitSpec, String> {
    let v: serde_yaml::Value = serde_yaml::from_str(text).map_err(|e| e.to_string())?;
    let d = v.into_deserializer();
    DeserializeSeed::deserialize(SeedOf(kind), d).map_err(|e| e.to_string())
}

#[cfg(test)]
struct SeedOf(Kind);

#[cfg(test)]
impl<'de> DeserializeSeed<'de> for SeedOf {
    type Value = LimitSpec;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<LimitSpec, D::Error> {
        d.deserialize_any(LimitVisitor(self.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_limit_is_a_value_or_a_limit_with_its_quantile() {
        let plain = parse("20 um", Kind::Length).unwrap();
        assert!((plain.limit - 2e-5).abs() < 1e-18 && plain.quantile.is_none());
        let q = parse("{limit: 20 um, quantile: 99 %}", Kind::Length).unwrap();
        assert!((q.limit - 2e-5).abs() < 1e-18);
        assert!((q.quantile.unwrap() - 0.99).abs() < 1e-15);
        let e = parse("{limit: 20 um, quantile: 100 %}", Kind::Length).unwrap_err();
        assert!(e.contains("(0, 1)"), "{e}");
        let e = parse("{limit: 1 rad}", Kind::Length).unwrap_err();
        assert!(e.contains("length") || e.contains("rad"), "{e}");
        let e = parse("{quantile: 0.9}", Kind::Length).unwrap_err();
        assert!(e.contains("missing `limit`"), "{e}");
        let e = parse("{limit: 1 um, level: 0.9}", Kind::Length).unwrap_err();
        assert!(e.contains("unknown key `level`"), "{e}");
    }
}
