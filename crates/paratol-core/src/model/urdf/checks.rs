//! The URDF checks that `urdf-rs` does not make, each naming the line of the
//! element at fault: element counts, name lengths, position limits, the root
//! and the cycles of the joint graph.

use crate::model::urdf::lines::{at, UrdfLines};

/// Longest link or joint name (bytes): names are identifiers, a longer one is a
/// generated mistake, and every message quoting it would be as long.
pub const MAX_NAME_LEN: usize = 1024;

/// Most `<link>` (and most `<joint>`) elements a URDF may have, counted in one
/// pass before `urdf-rs` reads it: its parse grows faster than linearly (measured:
/// 0.56 s at 16 000 links, 3.1 s at 64 000), and the largest robots described in
/// URDF have a few hundred links.
pub const MAX_ELEMENTS: usize = 20_000;

/// An error when the text has more than [`MAX_ELEMENTS`] links or joints.
pub fn element_counts(lines: &UrdfLines) -> Result<(), String> {
    let (links, joints) = lines.counts();
    if links.max(joints) <= MAX_ELEMENTS {
        return Ok(());
    }
    Err(format!(
        "{links} links and {joints} joints; a URDF may have at most {MAX_ELEMENTS} of each"
    ))
}

/// A name longer than [`MAX_NAME_LEN`] is an error at its element's line.
pub fn name_length(what: &str, name: &str, line: Option<usize>) -> Result<(), String> {
    if name.len() <= MAX_NAME_LEN {
        return Ok(());
    }
    Err(format!(
        "{}{what} name {} is longer than {MAX_NAME_LEN} bytes",
        at(line),
        crate::error::quoted(name)
    ))
}

/// Position limits of a revolute or prismatic joint: `None` when the URDF gives
/// none (`urdf-rs` reads a missing `<limit>` as 0, 0), else finite with lower ≤ upper.
pub fn limits(
    joint: &str,
    lower: f64,
    upper: f64,
    line: Option<usize>,
) -> Result<Option<(f64, f64)>, String> {
    if !(lower.is_finite() && upper.is_finite()) {
        return Err(format!(
            "{}joint `{joint}` has limits lower = {lower}, upper = {upper}; both must be finite \
             numbers (drop `<limit>` or make the joint continuous for an unlimited joint)",
            at(line)
        ));
    }
    if lower > upper {
        return Err(format!(
            "{}joint `{joint}` has lower limit {lower} above its upper limit {upper}",
            at(line)
        ));
    }
    Ok((upper > lower).then_some((lower, upper)))
}

/// The error for a joint graph without exactly one root. `parent_of[l]` is the
/// joint whose child is link `l`; `joint_parent[j]` is joint `j`'s parent link.
pub fn root_error(
    names: (&[&str], &[&str]),
    parent_of: &[Option<usize>],
    joint_parent: &[usize],
    lines: &UrdfLines,
) -> String {
    let (links, joints) = names;
    if links.is_empty() {
        return format!(
            "{}the URDF has no `<link>`: a robot needs at least its base link",
            at(lines.robot())
        );
    }
    let roots: Vec<usize> = (0..links.len())
        .filter(|&l| parent_of[l].is_none())
        .collect();
    if roots.len() > 1 {
        let list: Vec<&str> = roots.iter().map(|&l| links[l]).collect();
        let shown = list.iter().take(10).copied().collect::<Vec<_>>().join(", ");
        let more = if list.len() > 10 { ", …" } else { "" };
        return format!(
            "{}{} root links ({shown}{more}); a URDF must have exactly one link without a \
             parent joint: attach `{}` to the tree",
            at(lines.link(links[roots[1]], 0)),
            list.len(),
            links[roots[1]]
        );
    }
    let start = match roots.first() {
        // One root, but some links are not below it: they hang from a cycle.
        Some(_) => unreached(parent_of, joint_parent, roots[0]),
        None => 0,
    };
    let cycle = cycle_from(start, parent_of, joint_parent);
    let list: Vec<&str> = cycle.iter().map(|&j| joints[j]).collect();
    format!(
        "{}the joints {} form a cycle (each one's parent link is the child of the next); a \
         URDF is a tree: cut the loop and name the cut in the tolerance file's `closures`",
        at(cycle.first().and_then(|&j| lines.joint(joints[j], 0))),
        list.iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// A link that is not below `root`: a link whose walk up the parents never meets it.
fn unreached(parent_of: &[Option<usize>], joint_parent: &[usize], root: usize) -> usize {
    // 0 unknown, 1 reaches the root, 2 does not; each link is settled once.
    let mut state = vec![0u8; parent_of.len()];
    state[root] = 1;
    for l in 0..parent_of.len() {
        let mut path = Vec::new();
        let mut k = l;
        while state[k] == 0 && path.len() <= parent_of.len() {
            path.push(k);
            state[k] = 3; // on the current path
            match parent_of[k] {
                Some(j) => k = joint_parent[j],
                None => break,
            }
        }
        let verdict = if state[k] == 1 { 1 } else { 2 };
        for p in path {
            state[p] = verdict;
        }
        if verdict == 2 {
            return l;
        }
    }
    0
}

/// The joints of the cycle reached by walking up the parents from `link`.
fn cycle_from(link: usize, parent_of: &[Option<usize>], joint_parent: &[usize]) -> Vec<usize> {
    let mut seen = vec![false; parent_of.len()];
    let mut k = link;
    while !seen[k] {
        seen[k] = true;
        match parent_of[k] {
            Some(j) => k = joint_parent[j],
            None => return Vec::new(),
        }
    }
    // k is on the cycle: collect its joints once around.
    let mut cycle = Vec::new();
    let first = k;
    while let Some(j) = parent_of[k] {
        cycle.push(j);
        k = joint_parent[j];
        if k == first || cycle.len() > parent_of.len() {
            break;
        }
    }
    cycle
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_must_be_finite_and_ordered() {
        assert_eq!(limits("j", -1.0, 1.0, None), Ok(Some((-1.0, 1.0))));
        assert_eq!(limits("j", 0.0, 0.0, None), Ok(None));
        let e = limits("j", f64::NAN, 1.0, Some(7)).unwrap_err();
        assert!(
            e.starts_with("line 7: joint `j`") && e.contains("finite"),
            "{e}"
        );
        let e = limits("j", 2.0, 1.0, Some(3)).unwrap_err();
        assert!(e.contains("lower limit 2 above its upper limit 1"), "{e}");
    }

    #[test]
    fn a_cycle_is_named_by_its_joints() {
        // Links a, b, c; j1: b → c and j2: c → b form a cycle beside the root a.
        let parent_of = [None, Some(1), Some(0)];
        let joint_parent = [1, 2];
        let e = root_error(
            (&["a", "b", "c"], &["j1", "j2"]),
            &parent_of,
            &joint_parent,
            &UrdfLines::default(),
        );
        assert!(
            e.contains("`j2`") && e.contains("`j1`") && e.contains("cycle"),
            "{e}"
        );
    }
}
