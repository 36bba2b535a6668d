//! Link and joint indices by name, so that resolving the names of a tolerance
//! file costs O(1) per name instead of a scan of the tree (quadratic on a
//! file that names every joint of a large robot).

use std::collections::HashMap;

use crate::model::tree::{Joint, Link};

/// Name → index maps of a [`crate::model::Tree`], built once with it.
#[derive(Debug, Clone, Default)]
pub struct TreeNames {
    links: HashMap<String, usize>,
    joints: HashMap<String, usize>,
}

impl TreeNames {
    pub fn new(links: &[Link], joints: &[Joint]) -> TreeNames {
        TreeNames {
            links: index(links.iter().map(|l| l.name.as_str())),
            joints: index(joints.iter().map(|j| j.name.as_str())),
        }
    }

    /// The index of link `name` in `items` (the tree's links). The tree is built
    /// once and never changed; should its public fields be edited, a map that no
    /// longer matches falls back to a scan.
    pub fn link<T>(
        &self,
        name: &str,
        items: &[T],
        name_of: impl Fn(&T) -> &String,
    ) -> Option<usize> {
        checked(&self.links, name, items, name_of)
    }

    /// The index of joint `name`, checked like [`TreeNames::link`].
    pub fn joint<T>(
        &self,
        name: &str,
        items: &[T],
        name_of: impl Fn(&T) -> &String,
    ) -> Option<usize> {
        checked(&self.joints, name, items, name_of)
    }
}

fn index<'a>(names: impl Iterator<Item = &'a str>) -> HashMap<String, usize> {
    let mut map = HashMap::new();
    for (i, n) in names.enumerate() {
        map.entry(n.to_string()).or_insert(i);
    }
    map
}

/// The map's answer when it still describes `items` (same length, the hit's name
/// agrees), else a scan.
fn checked<T>(
    map: &HashMap<String, usize>,
    name: &str,
    items: &[T],
    name_of: impl Fn(&T) -> &String,
) -> Option<usize> {
    match map.get(name) {
        Some(&i) if items.get(i).is_some_and(|t| name_of(t) == name) => Some(i),
        None if map.len() == items.len() => None,
        _ => items.iter().position(|t| name_of(t) == name),
    }
}
