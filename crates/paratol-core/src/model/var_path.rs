//! Paths of a variant table's columns: where in the tolerance document a
//! cell's value goes, e.g. `joints/leg?_inner_*/clearance/radial_rotation`.
//!
//! * Segments are separated by `/` and are the document's keys as written
//!   (no quotes), or list indices from 0 (`stiffness/2`).
//! * A segment equal to a key present is that key, even when the key is a
//!   pattern itself (`joints/leg?_inner_e?`).
//! * Otherwise a segment with `*` or `?` is a glob over the keys present (over
//!   the indices, for a list): every match gets the value, and no match is an
//!   error.
//! * Otherwise a key absent from the document is added (with the maps above
//!   it): `joints/pass1/stiffness` gives `pass1` a stiffness the base does not.
//! * `\/`, `\\`, `\*` and `\?` stand for those characters in a key (a joint
//!   named `arm/j1`; a new pattern key `leg\?_new_\*`).
//!
//! The cell's value replaces the whole value at the path (a list, a map, a scalar).

use super::load::keys::glob_match;
use super::yaml::tree::{Node, Origin, Scalar, Value};
use crate::error::quoted;

/// One segment: its text (escapes removed) and whether it is a glob.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Segment {
    pub text: String,
    pub glob: bool,
}

/// Parse a column header into segments.
pub fn parse(header: &str) -> Result<Vec<Segment>, String> {
    let mut segs = Vec::new();
    let mut text = String::new();
    let (mut glob, mut escaped_glob) = (false, false);
    let mut chars = header.chars();
    let mut done = |text: &mut String, glob: &mut bool, escaped: &mut bool| {
        if text.is_empty() {
            return Err(format!(
                "empty segment in path {}: segments are keys or list indices separated by one `/`",
                quoted(header)
            ));
        }
        if *glob && *escaped {
            return Err(format!(
                "segment {} mixes a pattern (`*`, `?`) with escaped `\\*` or `\\?`",
                quoted(text)
            ));
        }
        segs.push(Segment {
            text: std::mem::take(text),
            glob: std::mem::take(glob),
        });
        *escaped = false;
        Ok(())
    };
    while let Some(c) = chars.next() {
        match c {
            '/' => done(&mut text, &mut glob, &mut escaped_glob)?,
            '\\' => match chars.next() {
                Some(e @ ('/' | '\\')) => text.push(e),
                Some(e @ ('*' | '?')) => {
                    escaped_glob = true;
                    text.push(e);
                }
                _ => {
                    return Err(format!(
                        "path {}: `\\` escapes only `/`, `\\`, `*` and `?`",
                        quoted(header)
                    ))
                }
            },
            '*' | '?' => {
                glob = true;
                text.push(c);
            }
            c => text.push(c),
        }
    }
    done(&mut text, &mut glob, &mut escaped_glob)?;
    if segs[0].text == "extends" {
        return Err("`extends` cannot be changed by a variant table; use the `base` column".into());
    }
    Ok(segs)
}

/// Set `value` at every place `path` selects in `node`; how many places.
/// `origin` marks the maps the path adds. An error says what the path met.
pub fn apply(
    node: &mut Node,
    path: &[Segment],
    value: &Node,
    origin: Origin,
) -> Result<usize, String> {
    apply_at(node, path, value, origin, &mut Vec::new())
}

fn apply_at(
    node: &mut Node,
    path: &[Segment],
    value: &Node,
    origin: Origin,
    done: &mut Vec<String>,
) -> Result<usize, String> {
    let Some((seg, rest)) = path.split_first() else {
        *node = value.clone();
        return Ok(1);
    };
    if node.value == Value::Scalar(Scalar::Null) {
        *node = Node::map(origin);
    }
    let here = if done.is_empty() {
        "the document".to_string()
    } else {
        format!("`{}`", done.join("/"))
    };
    let targets = targets(node, seg, &here, origin)?;
    let mut count = 0;
    for i in targets {
        let (key, child) = match &mut node.value {
            Value::Map(entries) => (entries[i].0.clone(), &mut entries[i].1),
            Value::Seq(items) => (i.to_string(), &mut items[i]),
            Value::Scalar(_) => unreachable_scalar()?,
        };
        done.push(key);
        count += apply_at(child, rest, value, origin, done)?;
        done.pop();
    }
    Ok(count)
}

/// The children of `node` that `seg` selects (indices of its entries or items);
/// a literal key absent from a map is added (an empty map, to be filled).
fn targets(
    node: &mut Node,
    seg: &Segment,
    here: &str,
    origin: Origin,
) -> Result<Vec<usize>, String> {
    Ok(match &mut node.value {
        Value::Map(entries) => {
            if let Some(i) = entries.iter().position(|(k, _)| *k == seg.text) {
                vec![i]
            } else if seg.glob {
                let hits: Vec<usize> = (0..entries.len())
                    .filter(|&i| glob_match(&seg.text, &entries[i].0))
                    .collect();
                if hits.is_empty() {
                    return Err(format!(
                        "pattern {} matches no key of {here} (keys: {})",
                        quoted(&seg.text),
                        key_list(entries)
                    ));
                }
                hits
            } else {
                entries.push((seg.text.clone(), Node::map(origin)));
                vec![entries.len() - 1]
            }
        }
        Value::Seq(items) => {
            let n = items.len();
            let hits: Vec<usize> = if seg.glob {
                (0..n)
                    .filter(|i| glob_match(&seg.text, &i.to_string()))
                    .collect()
            } else {
                seg.text
                    .parse::<usize>()
                    .ok()
                    .filter(|&i| i < n)
                    .into_iter()
                    .collect()
            };
            if hits.is_empty() {
                return Err(format!(
                    "{here} is a list of {n} items; expected an index from 0 to {}, found {}",
                    n.saturating_sub(1),
                    quoted(&seg.text)
                ));
            }
            hits
        }
        Value::Scalar(_) => {
            return Err(format!(
                "{here} is a single value, so {} cannot address a part of it",
                quoted(&seg.text)
            ))
        }
    })
}

/// The first keys of a map, for a message.
fn key_list(entries: &[(String, Node)]) -> String {
    const SHOWN: usize = 12;
    let mut list: Vec<String> = entries
        .iter()
        .take(SHOWN)
        .map(|(k, _)| k.chars().take(40).collect())
        .collect();
    if entries.len() > SHOWN {
        list.push(format!("… and {} more", entries.len() - SHOWN));
    }
    if list.is_empty() {
        return "none".into();
    }
    list.join(", ")
}

/// A scalar has no children (matched above); kept as an error, not a panic.
fn unreachable_scalar<T>() -> Result<T, String> {
    Err("internal: a path step into a single value".into())
}

#[cfg(test)]
mod tests {
    use super::super::yaml::emit::canonical;
    use super::super::yaml::tree::parse as yaml;
    use super::*;

    fn set(doc: &str, path: &str, value: &str) -> Result<String, String> {
        let mut n = yaml(doc, Origin::File(0)).unwrap();
        let v = yaml(value, Origin::Cell(0)).unwrap();
        apply(&mut n, &parse(path)?, &v, Origin::Cell(0))?;
        Ok(canonical(&n))
    }

    fn same(a: &str) -> String {
        canonical(&yaml(a, Origin::File(0)).unwrap())
    }

    #[test]
    fn every_path_form_sets_what_it_names() {
        let doc = "j:\n  \"a?\": {c: 1}\n  ab: {c: 2}\n  x: {s: [1, 2, 3]}\n";
        let got = set(doc, "j/a?/c", "5").unwrap();
        assert_eq!(
            got,
            same("j: {\"a?\": {c: 5}, ab: {c: 2}, x: {s: [1, 2, 3]}}")
        );
        let got = set(doc, "j/a*/c", "5").unwrap();
        assert_eq!(
            got,
            same("j: {\"a?\": {c: 5}, ab: {c: 5}, x: {s: [1, 2, 3]}}")
        );
        let got = set(doc, "j/x/s/1", "9 um").unwrap();
        assert_eq!(
            got,
            same("j: {\"a?\": {c: 1}, ab: {c: 2}, x: {s: [1, 9 um, 3]}}")
        );
        let got = set(doc, "j/x/s", "[4]").unwrap();
        assert_eq!(got, same("j: {\"a?\": {c: 1}, ab: {c: 2}, x: {s: [4]}}"));
        let got = set(doc, "j/n\\/m/k/c", "1").unwrap();
        assert!(got.contains("\"n/m\":"), "{got}");
        assert!(set(doc, "j/z*/c", "1")
            .unwrap_err()
            .contains("matches no key of `j`"));
        assert!(set(doc, "j/x/s/3", "1")
            .unwrap_err()
            .contains("list of 3 items"));
        assert!(set(doc, "j/ab/c/d", "1")
            .unwrap_err()
            .contains("single value"));
        assert!(parse("j//c").is_err() && parse("extends").is_err() && parse("a\\b").is_err());
    }
}
