//! The exact position of a node in a YAML text, by its path: the text is
//! walked with serde and an error is raised at the node sought, whose location
//! the parser gives (flow or block style, quoted keys, anchors, comments all
//! as the parser sees them). Used only on the error path: one parse per call.

use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use crate::error::Location;
use crate::model::yaml::emit::Role;
use crate::model::yaml::tree::Seg;

const MARK: &str = "\u{0}paratol-seek-mark\u{0}";

/// Where the node at `path` (its key, or its value) starts in `text`, 1-based.
pub fn position(text: &str, path: &[Seg], role: Role) -> Option<Location> {
    let e = Seek { path, role }
        .deserialize(serde_yaml::Deserializer::from_str(text))
        .err()?;
    if !e.to_string().contains(MARK) {
        return None;
    }
    e.location().map(|l| Location {
        line: l.line(),
        column: l.column(),
    })
}

#[derive(Clone, Copy)]
struct Seek<'a> {
    path: &'a [Seg],
    role: Role,
}

impl<'de> DeserializeSeed<'de> for Seek<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl Seek<'_> {
    /// At the node (path used up): raise the mark, so the parser locates it.
    fn here<E: de::Error>(&self) -> Result<(), E> {
        if self.path.is_empty() {
            Err(E::custom(MARK))
        } else {
            Ok(())
        }
    }
}

macro_rules! scalar_visits {
    ($($f:ident: $t:ty),*) => {$(
        fn $f<E: de::Error>(self, _: $t) -> Result<(), E> {
            self.here()
        }
    )*};
}

impl<'de> Visitor<'de> for Seek<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "any YAML value")
    }
    scalar_visits!(visit_bool: bool, visit_i64: i64, visit_u64: u64, visit_f64: f64, visit_str: &str);
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        self.here()
    }
    fn visit_none<E: de::Error>(self) -> Result<(), E> {
        self.here()
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        self.here()?;
        let (Seg::Index(want), rest) = (&self.path[0], &self.path[1..]) else {
            return Ok(());
        };
        for _ in 0..*want {
            if seq.next_element::<IgnoredAny>()?.is_none() {
                return Ok(());
            }
        }
        let role = self.role;
        seq.next_element_seed(Seek { path: rest, role })?;
        Ok(())
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        self.here()?;
        let (Seg::Key(want), rest) = (&self.path[0], &self.path[1..]) else {
            return Ok(());
        };
        let probe = KeyProbe {
            want,
            mark: rest.is_empty() && self.role == Role::Key,
        };
        while let Some(hit) = map.next_key_seed(probe)? {
            if hit {
                let role = self.role;
                return map.next_value_seed(Seek { path: rest, role });
            }
            map.next_value::<IgnoredAny>()?;
        }
        Ok(())
    }
}

/// Reads a key: is it the one wanted? Raises the mark there when the key itself is sought.
#[derive(Clone, Copy)]
struct KeyProbe<'a> {
    want: &'a str,
    mark: bool,
}

impl<'de> DeserializeSeed<'de> for KeyProbe<'_> {
    type Value = bool;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<bool, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for KeyProbe<'_> {
    type Value = bool;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a key")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<bool, E> {
        let hit = v == self.want;
        if hit && self.mark {
            return Err(E::custom(MARK));
        }
        Ok(hit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(text: &str, path: &[Seg], role: Role) -> Option<(usize, usize)> {
        position(text, path, role).map(|l| (l.line, l.column))
    }

    #[test]
    fn keys_values_and_list_items_are_found_in_either_style() {
        let text = "# c\njoints:\n  \"a\": {clearance: [1, 2 um]}\n  b:\n    - x\n    - y\n";
        let k = |s: &str| Seg::Key(s.into());
        assert_eq!(at(text, &[k("joints"), k("a")], Role::Key), Some((3, 3)));
        assert_eq!(at(text, &[k("joints"), k("a")], Role::Value), Some((3, 8)));
        let path = [k("joints"), k("a"), k("clearance"), Seg::Index(1)];
        assert_eq!(at(text, &path, Role::Value), Some((3, 24)));
        let path = [k("joints"), k("b"), Seg::Index(1)];
        assert_eq!(at(text, &path, Role::Value), Some((6, 7)));
        assert_eq!(at(text, &[k("joints"), k("c")], Role::Key), None);
    }
}
