//! A YAML document as a tree that remembers where each node was written: the
//! form `extends:` merges and variant tables override before the merged
//! document is read as a tolerance file (see `extends`, `merged`).
//!
//! Scalars keep their YAML type (a quoted `"10"` stays a string, a plain `10`
//! a number), so the merged document reads exactly as its parts would.

use std::collections::HashSet;
use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};

/// One step of a path from the document's root: a map key or a list index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    Key(String),
    Index(usize),
}

impl fmt::Display for Seg {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Seg::Key(k) => write!(f, "{k}"),
            Seg::Index(i) => write!(f, "{i}"),
        }
    }
}

/// Where a node was written: a file of the `extends` chain (0 = the design
/// file itself), or a cell of a variant table (index into the design's cells).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    File(usize),
    Cell(usize),
}

/// A scalar with its YAML type.
#[derive(Debug, Clone, PartialEq)]
pub enum Scalar {
    Null,
    Bool(bool),
    Int(i64),
    UInt(u64),
    Float(f64),
    Str(String),
}

#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Scalar(Scalar),
    Seq(Vec<Node>),
    /// Keys in the order written, each once.
    Map(Vec<(String, Node)>),
}

/// A value and where it was written. For a map, `origin` is the last file that
/// wrote its key; its entries keep their own origins.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub value: Value,
    pub origin: Origin,
}

impl Node {
    pub fn map(origin: Origin) -> Node {
        Node {
            value: Value::Map(Vec::new()),
            origin,
        }
    }

    /// The entry `key` of a map node.
    pub fn get(&self, key: &str) -> Option<&Node> {
        match &self.value {
            Value::Map(m) => m.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    /// The node at `path`, if there is one.
    pub fn at(&self, path: &[Seg]) -> Option<&Node> {
        let Some((first, rest)) = path.split_first() else {
            return Some(self);
        };
        let child = match (&self.value, first) {
            (Value::Map(_), Seg::Key(k)) => self.get(k),
            (Value::Seq(s), Seg::Index(i)) => s.get(*i),
            _ => None,
        };
        child?.at(rest)
    }
}

/// Parse one YAML document; an empty one (or only comments) is an empty map.
/// Errors are the parser's, with its location; a key given twice is an error
/// ("key \"x\" appears twice", as the tolerance file's own maps say it).
pub fn parse(text: &str, origin: Origin) -> Result<Node, serde_yaml::Error> {
    let blank = text
        .lines()
        .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#') || l.trim() == "---");
    if blank {
        return Ok(Node::map(origin));
    }
    NodeSeed(origin).deserialize(serde_yaml::Deserializer::from_str(text))
}

#[derive(Clone, Copy)]
struct NodeSeed(Origin);

impl<'de> DeserializeSeed<'de> for NodeSeed {
    type Value = Node;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Node, D::Error> {
        d.deserialize_any(self)
    }
}

/// Keys are read as the text written (`01` stays `01`), as struct fields and names read them.
struct KeySeed;

impl<'de> DeserializeSeed<'de> for KeySeed {
    type Value = String;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        d.deserialize_str(KeySeed)
    }
}

impl<'de> Visitor<'de> for KeySeed {
    type Value = String;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a key")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<String, E> {
        Ok(v.to_string())
    }
}

impl NodeSeed {
    fn scalar(self, s: Scalar) -> Node {
        Node {
            value: Value::Scalar(s),
            origin: self.0,
        }
    }
}

impl<'de> Visitor<'de> for NodeSeed {
    type Value = Node;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a YAML value")
    }
    fn visit_bool<E: de::Error>(self, v: bool) -> Result<Node, E> {
        Ok(self.scalar(Scalar::Bool(v)))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Node, E> {
        Ok(self.scalar(Scalar::Int(v)))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Node, E> {
        Ok(self.scalar(Scalar::UInt(v)))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Node, E> {
        Ok(self.scalar(Scalar::Float(v)))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<Node, E> {
        Ok(self.scalar(Scalar::Str(v.to_string())))
    }
    fn visit_unit<E: de::Error>(self) -> Result<Node, E> {
        Ok(self.scalar(Scalar::Null))
    }
    fn visit_none<E: de::Error>(self) -> Result<Node, E> {
        Ok(self.scalar(Scalar::Null))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
        let mut out = Vec::new();
        while let Some(n) = seq.next_element_seed(self)? {
            out.push(n);
        }
        Ok(Node {
            value: Value::Seq(out),
            origin: self.0,
        })
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
        let mut out: Vec<(String, Node)> = Vec::new();
        // Small maps (nearly all) are checked for a repeat by a scan; large ones by hash.
        const SCAN: usize = 16;
        let mut seen: HashSet<String> = HashSet::new();
        while let Some(k) = map.next_key_seed(KeySeed)? {
            let repeat = if out.len() < SCAN {
                out.iter().any(|(o, _)| *o == k)
            } else {
                if seen.is_empty() {
                    seen.extend(out.iter().map(|(o, _)| o.clone()));
                }
                !seen.insert(k.clone())
            };
            if repeat {
                return Err(de::Error::custom(format!("key {k:?} appears twice")));
            }
            let v = map.next_value_seed(self)?;
            out.push((k, v));
        }
        Ok(Node {
            value: Value::Map(out),
            origin: self.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalars_keep_their_yaml_type_and_keys_their_text() {
        let n = parse("a: 01\n01: [1e-5, '10', ~, true, -3]\n", Origin::File(0)).unwrap();
        assert_eq!(
            n.get("a").unwrap().value,
            Value::Scalar(Scalar::Str("01".into()))
        );
        let Value::Seq(s) = &n.get("01").unwrap().value else {
            panic!()
        };
        let kinds: Vec<&Value> = s.iter().map(|n| &n.value).collect();
        assert_eq!(
            kinds,
            [
                &Value::Scalar(Scalar::Float(1e-5)),
                &Value::Scalar(Scalar::Str("10".into())),
                &Value::Scalar(Scalar::Null),
                &Value::Scalar(Scalar::Bool(true)),
                &Value::Scalar(Scalar::Int(-3)),
            ]
        );
        assert_eq!(
            parse("# only\n", Origin::File(0)).unwrap(),
            Node::map(Origin::File(0))
        );
    }

    #[test]
    fn a_repeated_key_is_an_error_at_its_map() {
        let e = parse("j:\n  a: 1\n  a: 2\n", Origin::File(0)).unwrap_err();
        assert!(e.to_string().contains("key \"a\" appears twice"), "{e}");
        assert!(e.location().is_some());
    }
}
