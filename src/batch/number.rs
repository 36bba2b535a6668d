//! JSON for figures that may be infinite: a finite number is a JSON number, ±∞ and NaN
//! are the strings `inf`, `-inf`, `nan` (JSON has no such numbers, and `null` would read
//! back as "no value"), so a row written and read back is the same row.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A number or one of the three words.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum Text {
    Number(f64),
    Word(String),
}

fn to_text(v: f64) -> Text {
    if v.is_finite() {
        Text::Number(v)
    } else {
        Text::Word(crate::report::results::num(v))
    }
}

fn from_text<E: serde::de::Error>(t: Text) -> Result<f64, E> {
    match t {
        Text::Number(v) => Ok(v),
        Text::Word(w) => match w.as_str() {
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            "nan" => Ok(f64::NAN),
            _ => Err(E::custom(format!(
                "expected a number, `inf`, `-inf` or `nan`, found `{w}`"
            ))),
        },
    }
}

/// For `f64` fields: `#[serde(with = "crate::batch::number")]`.
pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    to_text(*v).serialize(s)
}

pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    from_text(Text::deserialize(d)?)
}

/// For `Option<f64>` fields: `#[serde(with = "crate::batch::number::option")]`.
pub mod option {
    use super::*;

    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        v.map(to_text).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Option::<Text>::deserialize(d)?.map(from_text).transpose()
    }
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize, Debug, PartialEq)]
    struct Row {
        #[serde(with = "super::option")]
        a: Option<f64>,
        #[serde(with = "super")]
        b: f64,
    }

    #[test]
    fn infinite_values_and_shortest_digits_round_trip() {
        for (a, b) in [
            (Some(f64::INFINITY), 0.1 + 0.2),
            (None, f64::NEG_INFINITY),
            (Some(2.4183877544568376e-4), 1e-300),
        ] {
            let text = serde_json::to_string(&Row { a, b }).unwrap();
            let back: Row = serde_json::from_str(&text).unwrap();
            assert_eq!(back, Row { a, b }, "{text}");
        }
        let text = serde_json::to_string(&Row {
            a: Some(f64::INFINITY),
            b: 1.5,
        })
        .unwrap();
        assert_eq!(text, r#"{"a":"inf","b":1.5}"#);
        assert!(serde_json::from_str::<Row>(r#"{"a":"big","b":1}"#).is_err());
    }
}
