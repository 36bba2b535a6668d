//! `extends: other.yaml`: a tolerance file written as changes to another.
//! The chain is read file by file (each path relative to the folder of the
//! file naming it) and merged from the root base up: maps key by key,
//! recursively; lists, scalars and `null` replace what the base says. Every
//! node keeps the file it was written in (its [`Origin`]), so an error names
//! that file and line (see `merged`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::text_input::{read_text, Input};
use super::yaml::emit::Role;
use super::yaml::seek::position;
use super::yaml::tree::{Node, Origin, Scalar, Seg, Value};
use crate::error::{Error, Result};

/// Longest chain of `extends` (files in it, the design file included). Real
/// designs stack a few layers (family, variant, local change).
pub const MAX_EXTENDS: usize = 64;

/// One file of the chain: its path (as reached) and text.
#[derive(Debug, Clone)]
pub struct Source {
    pub path: PathBuf,
    pub text: String,
}

/// A merged document and the files it was merged from (`sources[0]` is the
/// design file, each next one the base of the one before).
#[derive(Debug, Clone)]
pub struct Doc {
    pub root: Node,
    pub sources: Vec<Source>,
}

/// Does the text have a top-level `extends` key? A text that does not parse
/// says no: the plain loader then reports its error as it always has.
pub fn has_extends(text: &str) -> bool {
    text.contains("extends")
        && crate::model::yaml::tree::parse(text, Origin::File(0))
            .is_ok_and(|n| n.get("extends").is_some())
}

/// Read the design file `path` (already read as `text`) and its chain of bases, merged.
pub fn read_chain(path: &Path, text: String) -> Result<Doc> {
    let mut sources: Vec<Source> = Vec::new();
    let mut roots: Vec<Node> = Vec::new();
    let mut ids: Vec<PathBuf> = Vec::new();
    let mut next = Some((path.to_path_buf(), Some(text)));
    while let Some((file, text)) = next.take() {
        let id = std::fs::canonicalize(&file).unwrap_or_else(|_| file.clone());
        if let Some(first) = ids.iter().position(|p| *p == id) {
            let names: Vec<String> = sources[first..]
                .iter()
                .map(|s| format!("`{}`", s.path.display()))
                .chain([format!("`{}`", file.display())])
                .collect();
            return Err(at_extends(
                sources.last(),
                format!("extends: a cycle: {}", names.join(" extends ")),
            ));
        }
        if sources.len() >= MAX_EXTENDS {
            return Err(at_extends(
                sources.last(),
                format!("extends: more than {MAX_EXTENDS} files in one chain"),
            ));
        }
        let text = match text {
            Some(t) => t,
            None => read_text(&file, Input::Sidecar).map_err(|e| match e {
                Error::Io { source, .. } => at_extends(
                    sources.last(),
                    format!("extends: cannot read `{}`: {source}", file.display()),
                ),
                other => other,
            })?,
        };
        let i = sources.len();
        let mut root = crate::model::yaml::tree::parse(&text, Origin::File(i))
            .map_err(|e| unreadable(&text, &file, &e))?;
        let source = Source { path: file, text };
        let parent = take_extends(&mut root, &source)?;
        next = parent.map(|rel| {
            let dir = source.path.parent().unwrap_or(Path::new(""));
            (dir.join(rel), None)
        });
        sources.push(source);
        roots.push(root);
        ids.push(id);
    }
    let mut root = roots.pop().unwrap_or_else(|| Node::map(Origin::File(0)));
    while let Some(over) = roots.pop() {
        root = merge(root, over);
    }
    Ok(Doc { root, sources })
}

/// The error of a file that is not a YAML document: the one the loader gives
/// the file alone (it reads in order and may stop at a wrong key before the
/// syntax error), unless that is a missing key, which a base may leave to the
/// file extending it.
fn unreadable(text: &str, path: &Path, e: &serde_yaml::Error) -> Error {
    let tree = super::load::yaml_error(text, path, e);
    let Err(alone) = super::load::parse(text, path) else {
        return tree;
    };
    // The plain loader knows no `extends`: its complaint about it is not the error.
    if alone.to_string().contains("unknown field `extends`") {
        return tree;
    }
    let (
        Error::Sidecar {
            at: Some(a),
            message,
            ..
        },
        Error::Sidecar { at: Some(t), .. },
    ) = (&alone, &tree)
    else {
        return tree;
    };
    if (a.line, a.column) <= (t.line, t.column) && !message.contains("missing field") {
        alone
    } else {
        tree
    }
}

/// An error at the `extends:` value of `source` (the file that named the culprit).
fn at_extends(source: Option<&Source>, message: String) -> Error {
    match source {
        Some(s) => Error::Sidecar {
            path: s.path.clone(),
            at: position(&s.text, &[Seg::Key("extends".into())], Role::Value),
            message,
        },
        None => Error::Usage(message),
    }
}

/// Remove the top-level `extends` of a file and return it (a path).
fn take_extends(root: &mut Node, source: &Source) -> Result<Option<String>> {
    let Value::Map(entries) = &mut root.value else {
        return Ok(None);
    };
    let Some(i) = entries.iter().position(|(k, _)| k == "extends") else {
        return Ok(None);
    };
    let (_, value) = entries.remove(i);
    match value.value {
        Value::Scalar(Scalar::Str(s)) if !s.trim().is_empty() => Ok(Some(s)),
        _ => Err(Error::Sidecar {
            path: source.path.clone(),
            at: position(&source.text, &[Seg::Key("extends".into())], Role::Value),
            message: "extends: expected the path of the base tolerance file \
                      (relative to this file's folder), e.g. `extends: base.yaml`"
                .into(),
        }),
    }
}

/// `over` written over `base`: maps merged key by key (base order, then the
/// new keys in `over`'s order), anything else replaced.
pub fn merge(base: Node, over: Node) -> Node {
    match (base.value, over.value) {
        (Value::Map(mut entries), Value::Map(changes)) => {
            let mut index: HashMap<String, usize> = entries
                .iter()
                .enumerate()
                .map(|(i, (k, _))| (k.clone(), i))
                .collect();
            for (k, v) in changes {
                match index.get(&k) {
                    Some(&i) => {
                        let old = std::mem::replace(&mut entries[i].1, Node::map(v.origin));
                        entries[i].1 = merge(old, v);
                    }
                    None => {
                        index.insert(k.clone(), entries.len());
                        entries.push((k, v));
                    }
                }
            }
            Node {
                value: Value::Map(entries),
                origin: over.origin,
            }
        }
        (_, value) => Node {
            value,
            origin: over.origin,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_repeated_extends_is_reported_as_repeated() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.yaml");
        let text = "extends: a.yaml\nplatform: p\nextends: b.yaml\n".to_string();
        std::fs::write(&p, &text).unwrap();
        let e = read_chain(&p, text).unwrap_err().to_string();
        assert!(e.contains("d.yaml:3:") && e.contains("extends"), "{e}");
        assert!(!e.contains("unknown field"), "{e}");
    }

    #[test]
    fn maps_merge_key_by_key_and_the_rest_is_replaced() {
        let base = crate::model::yaml::tree::parse(
            "a: {x: 1, y: [1, 2], z: {p: 1}}\nb: 2\n",
            Origin::File(1),
        )
        .unwrap();
        let over =
            crate::model::yaml::tree::parse("a: {y: [3], z: {q: 2}, w: 4}\n", Origin::File(0))
                .unwrap();
        let m = merge(base, over);
        let want = crate::model::yaml::tree::parse(
            "a: {x: 1, y: [3], z: {p: 1, q: 2}, w: 4}\nb: 2\n",
            Origin::File(0),
        )
        .unwrap();
        let strip = |n: &Node| super::super::yaml::emit::canonical(n);
        assert_eq!(strip(&m), strip(&want));
        let a = m.get("a").unwrap();
        assert_eq!(a.get("x").unwrap().origin, Origin::File(1));
        assert_eq!(a.get("y").unwrap().origin, Origin::File(0));
        assert_eq!(
            a.get("z").unwrap().get("p").unwrap().origin,
            Origin::File(1)
        );
        assert_eq!(m.get("b").unwrap().origin, Origin::File(1));
    }
}
