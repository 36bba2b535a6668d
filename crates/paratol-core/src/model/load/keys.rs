//! Keys of the `joints:` and `links:` maps: exact names or glob patterns
//! (`*` any run of characters, `?` one character). Per property, an exact
//! name beats a pattern; two patterns giving the same property to one item
//! are an error naming both; a pattern that matches nothing is an error.

use std::collections::HashMap;

use crate::error::{quoted, suggestion, Result};
use crate::model::load::Ctx;
use crate::model::urdf::checks::MAX_NAME_LEN;

/// Most glob patterns one section may hold: each is matched against every name,
/// so this bounds that work at (patterns × names); real files have a handful.
pub const MAX_PATTERNS: usize = 1000;

/// Does `name` match the glob `pattern` (`*` any run of characters, `?` one
/// character, nothing else special)?
pub fn glob_match(pattern: &str, name: &str) -> bool {
    wildmatch::WildMatch::new(pattern).matches(name)
}

pub fn is_pattern(key: &str) -> bool {
    key.contains(['*', '?'])
}

/// The items each key selects: itself for an exact name, every match for a pattern.
pub(super) struct Keys<'k> {
    pub section: &'static str,
    pub what: &'static str,
    pub keys: Vec<&'k str>,
    /// For each item, the entries that select it, in file order (the inverse of `items`).
    by_item: Vec<Vec<usize>>,
}

impl<'k> Keys<'k> {
    /// Match `keys` against `names` (the tree's joints or links, by index).
    /// `other` names the other section's items, to say "this is a link".
    pub fn new(
        cx: &Ctx,
        (section, what): (&'static str, &'static str),
        keys: Vec<&'k str>,
        names: &[&str],
        other: (&str, &[&str]),
    ) -> Result<Keys<'k>> {
        if let Some(long) = keys.iter().find(|k| k.len() > MAX_NAME_LEN) {
            return Err(cx.err(
                &[section],
                format!(
                    "{section}: key {} is longer than {MAX_NAME_LEN} bytes, the longest name a URDF may have",
                    quoted(long)
                ),
            ));
        }
        let patterns = keys.iter().filter(|k| is_pattern(k)).count();
        if patterns > MAX_PATTERNS {
            return Err(cx.err(
                &[section],
                format!("{section}: {patterns} patterns, more than {MAX_PATTERNS}; name the {what}s or use fewer patterns"),
            ));
        }
        let index: HashMap<&str, usize> = names.iter().enumerate().map(|(i, n)| (*n, i)).collect();
        let mut by_item = vec![Vec::new(); names.len()];
        for (e, key) in keys.iter().enumerate() {
            let hits: Vec<usize> = if is_pattern(key) {
                (0..names.len())
                    .filter(|&i| glob_match(key, names[i]))
                    .collect()
            } else {
                index.get(key).copied().into_iter().collect()
            };
            for &i in &hits {
                by_item[i].push(e);
            }
            if hits.is_empty() {
                let message = if is_pattern(key) {
                    format!("{section}: pattern {} matches no {what}", quoted(key))
                } else if other.1.contains(key) {
                    format!(
                        "{section}: `{key}` is a {}, not a {what}; put it under `{}s:`",
                        other.0, other.0
                    )
                } else {
                    let hint = suggestion(key, names.iter().copied());
                    format!("{section}: no {what} named {}{hint}", quoted(key))
                };
                return Err(cx.err(&[section, key], message));
            }
        }
        Ok(Keys {
            section,
            what,
            keys,
            by_item,
        })
    }

    /// The entry (index into the keys) that gives `property` to `item`, if any:
    /// the exact key if it has the property, else the only pattern that has it.
    pub fn pick(
        &self,
        cx: &Ctx,
        item: usize,
        item_name: &str,
        property: &str,
        has: impl Fn(usize) -> bool,
    ) -> Result<Option<usize>> {
        let givers: Vec<usize> = self.by_item[item]
            .iter()
            .copied()
            .filter(|&e| has(e))
            .collect();
        if let Some(&exact) = givers.iter().find(|&&e| !is_pattern(self.keys[e])) {
            return Ok(Some(exact));
        }
        match givers.as_slice() {
            [] => Ok(None),
            [one] => Ok(Some(*one)),
            [first, second, ..] => Err(cx.err(
                &[self.section, self.keys[*second]],
                format!(
                    "{}: {} `{item_name}` gets `{property}` from both `{}` and `{}`; give it once \
                     (an exact name beats a pattern)",
                    self.section, self.what, self.keys[*first], self.keys[*second]
                ),
            )),
        }
    }
}

/// A list of joint names in which glob patterns (`*`, `?`) stand for every moving joint
/// they match, in tree order: (joint name, the entry as written). A pattern that matches
/// no moving joint is an error at its entry.
pub(super) fn expand_joint_patterns(
    cx: &crate::model::load::Ctx,
    key: &str,
    names: &[String],
) -> crate::error::Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    for name in names {
        if !is_pattern(name) {
            out.push((name.clone(), name.clone()));
            continue;
        }
        let found: Vec<(String, String)> = cx
            .tree
            .joints
            .iter()
            .filter(|j| j.kind.is_moving() && j.group.is_none() && glob_match(name, &j.name))
            .map(|j| (j.name.clone(), name.clone()))
            .collect();
        if found.is_empty() {
            return Err(cx.err(
                &[key, name],
                format!("{key}: pattern `{name}` matches no moving joint"),
            ));
        }
        out.extend(found);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::glob_match;

    #[test]
    fn globs_match_like_a_shell() {
        assert!(glob_match("leg?_inner_*", "leg1_inner_a"));
        assert!(glob_match("leg?_inner_*", "leg2_inner_"));
        assert!(!glob_match("leg?_inner_*", "leg10_inner_a"));
        assert!(glob_match("*", ""));
        assert!(glob_match("a*b*c", "axxbyyc"));
        assert!(!glob_match("a*b*c", "axxbyy"));
        assert!(!glob_match("j?", "j"));
    }
}
