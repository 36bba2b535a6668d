//! Tolerance groups: the units a designer changes in a tolerance file. One group per
//! `joints:` entry (its key as written, possibly a pattern matching several joints), per
//! `links:` entry, and per closure with a `clearance:`.
//!
//! A group's *tolerances* are the clearances and the geometric errors it gave (a sampled
//! geometric error is `min + u (max − min)` with the draw u fixed by the seed, so scaling
//! the bounds by s scales the sampled screw by s). Stiffnesses (`stiffness:`, `beam:`) are
//! not tolerances: a `links:` entry, or a `joints:` entry that only makes a joint compliant,
//! has no tolerance and its contribution is zero by definition. Per property an exact key
//! beats a pattern, so a group holds exactly the (joint, property) pairs its entry gave.

use super::Model;

/// Which section of the tolerance file a group comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GroupKind {
    /// A `joints:` entry.
    Joint,
    /// A `links:` entry (stiffness only: no tolerance).
    Link,
    /// A closure's `clearance:` (carried by the cut joint `<closure>~cut`).
    Closure,
}

impl GroupKind {
    pub fn name(self) -> &'static str {
        match self {
            GroupKind::Joint => "joint",
            GroupKind::Link => "link",
            GroupKind::Closure => "closure",
        }
    }
}

/// One tolerance group of a model.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct ToleranceGroup {
    /// The key as written in the file (`leg?_inner_*`), or `closure:<name>`.
    pub name: String,
    pub kind: GroupKind,
    /// Names of the joints (or links) the entry gave any property to, in tree order.
    pub members: Vec<String>,
    /// Joint indices whose clearance set the entry gave.
    pub clearance: Vec<usize>,
    /// Joint indices whose geometric error the entry gave (for a multi-axis joint, the
    /// chain's first axis, where the loader puts the mounting error).
    pub geometric_error: Vec<usize>,
}

impl ToleranceGroup {
    /// Whether the group holds any tolerance (a clearance or a geometric error).
    pub fn has_tolerances(&self) -> bool {
        !self.clearance.is_empty() || !self.geometric_error.is_empty()
    }
}

/// `model` with the tolerances of group `group` multiplied by `factor` (> 0): every
/// bound of the clearance sets the group gave, and every geometric-error screw it gave.
/// The structure (variables, layout, roles) is unchanged. An index out of range returns
/// the model unchanged.
pub fn scaled(model: &Model, group: usize, factor: f64) -> Model {
    scaled_tolerances(model, group, factor, factor)
}

/// [`scaled`] with separate factors for the group's clearances and its geometric errors.
pub fn scaled_tolerances(model: &Model, group: usize, clearance: f64, geometric: f64) -> Model {
    let mut out = model.clone();
    let Some(g) = model.groups.get(group) else {
        return out;
    };
    for &j in &g.clearance {
        if let Some(c) = out.clearance[j].as_mut() {
            *c = c.scaled(clearance);
        }
    }
    for &j in &g.geometric_error {
        if let Some(l) = out.geometric_error[j].as_mut() {
            *l *= geometric;
        }
        if let Some(b) = out.geometric_bounds[j].as_mut() {
            *b = b.scaled(geometric);
        }
    }
    out
}

/// Per-entry record the loader fills while it resolves a `joints:` or `links:` map.
#[derive(Debug, Clone, Default)]
pub(super) struct EntryPicks {
    /// Items (joint or link indices) the entry gave anything to.
    pub items: Vec<usize>,
    pub clearance: Vec<usize>,
    pub geometric_error: Vec<usize>,
}

impl EntryPicks {
    pub fn touch(&mut self, item: usize) {
        if self.items.last() != Some(&item) {
            self.items.push(item);
        }
    }

    /// The group of entry `key`, member names looked up in `names`.
    pub fn group(self, key: &str, kind: GroupKind, names: &[&str]) -> ToleranceGroup {
        ToleranceGroup {
            name: key.to_string(),
            kind,
            members: self.items.iter().map(|&i| names[i].to_string()).collect(),
            clearance: self.clearance,
            geometric_error: self.geometric_error,
        }
    }
}
