//! The URDF checks that `urdf-rs` does not make, each naming the line of the
//! element at fault: name lengths, position limits, the root and the cycles
//! of the joint graph, and a line for `urdf-rs`'s own parse errors (which
//! carry none) found by scanning the raw XML for the construct it names.

use super::urdf_lines::{at, line_at, UrdfLines};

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

/// The line of the construct a `urdf-rs` parse error names: a start/end tag that
/// does not nest, a number attribute that does not read, an unknown joint type,
/// an element missing a required part. `None` when none is found.
pub fn parse_error_line(text: &str, message: &str) -> Option<usize> {
    // The XML reader's own errors give their line ("Parse error; Line: 3, Column: …").
    if let Some(n) = between(message, "Line: ", ",").and_then(|n| n.trim().parse().ok()) {
        return Some(n);
    }
    if let Some(pos) = nesting_error(text) {
        return Some(line_at(text, pos));
    }
    let named = between(message, "`", "`");
    if message.contains("unknown variant") {
        let v = named?;
        return [format!("\"{v}\""), format!("'{v}'")]
            .iter()
            .filter_map(|q| text.find(q.as_str()))
            .min()
            .map(|p| line_at(text, p));
    }
    if message.contains("missing field") {
        return missing_part(text, named?).map(|p| line_at(text, p));
    }
    if message.contains("No elements found") {
        // Nothing but declarations and comments: the element is missing at the end.
        return Some(line_at(text, text.trim_end().len()));
    }
    bad_number(text).map(|p| line_at(text, p))
}

fn between<'m>(s: &'m str, open: &str, close: &str) -> Option<&'m str> {
    let start = s.find(open)? + open.len();
    let len = s[start..].find(close)?;
    Some(&s[start..start + len])
}

/// Start tags in document order: (byte offset, tag text), comments and declarations skipped.
fn tags(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut i = 0;
    std::iter::from_fn(move || loop {
        let rel = text.get(i..)?.find('<')?;
        let start = i + rel;
        let close = if text[start..].starts_with("<!--") {
            "-->"
        } else {
            ">"
        };
        let end = text[start + 1..]
            .find(close)
            .map_or(text.len(), |e| start + 1 + e + close.len());
        i = end;
        let tag = &text[start..end];
        if !tag.starts_with("<!") && !tag.starts_with("<?") {
            return Some((start, tag));
        }
    })
}

fn tag_name(tag: &str) -> &str {
    let t = tag.trim_start_matches('<').trim_start_matches('/');
    let end = t
        .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
        .unwrap_or(t.len());
    &t[..end]
}

/// Offset of the first tag that breaks the nesting (an end tag that closes
/// another element, or an element left open at the end).
fn nesting_error(text: &str) -> Option<usize> {
    let mut stack: Vec<(usize, &str)> = Vec::new();
    for (pos, tag) in tags(text) {
        if !tag.ends_with('>') {
            return Some(pos);
        }
        let name = tag_name(tag);
        if tag.starts_with("</") {
            match stack.pop() {
                Some((_, open)) if open == name => {}
                _ => return Some(pos),
            }
        } else if !tag.ends_with("/>") {
            stack.push((pos, name));
        }
    }
    stack.first().map(|&(pos, _)| pos)
}

/// Attributes `urdf-rs` reads as numbers (or lists of numbers).
const NUMERIC: &[&str] = &[
    "xyz",
    "rpy",
    "lower",
    "upper",
    "effort",
    "velocity",
    "value",
    "radius",
    "length",
    "size",
    "scale",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "damping",
    "friction",
    "rgba",
    "multiplier",
    "offset",
    "rising",
    "falling",
    "k_position",
    "k_velocity",
    "soft_lower_limit",
    "soft_upper_limit",
];

/// Attributes that are vectors of a fixed length.
const VECTORS: &[(&str, usize)] = &[
    ("xyz", 3),
    ("rpy", 3),
    ("size", 3),
    ("scale", 3),
    ("rgba", 4),
];

/// Offset of the first numeric attribute whose value does not read as numbers,
/// or a vector attribute with the wrong number of elements.
fn bad_number(text: &str) -> Option<usize> {
    for (pos, tag) in tags(text) {
        for key in NUMERIC {
            let Some(v) = attr(tag, key) else { continue };
            let count = VECTORS.iter().find(|(k, _)| k == key).map(|(_, n)| *n);
            let wrong_count = count.is_some_and(|n| v.split_whitespace().count() != n);
            if wrong_count || v.split_whitespace().any(|x| x.parse::<f64>().is_err()) {
                return Some(pos);
            }
        }
    }
    None
}

/// Elements that must carry attribute `field`, and elements that must contain
/// a child element `field`; offset of the first one without it.
fn missing_part(text: &str, field: &str) -> Option<usize> {
    let needs_attr: &[&str] = match field {
        "name" => &["robot", "link", "joint"],
        "type" => &["joint"],
        "link" => &["parent", "child"],
        "filename" => &["mesh"],
        "size" => &["box"],
        "radius" => &["cylinder", "sphere"],
        "length" => &["cylinder"],
        "xyz" => &["axis"],
        _ => &[],
    };
    let mut open_joint: Option<(usize, bool)> = None;
    for (pos, tag) in tags(text) {
        let name = tag_name(tag);
        if !tag.starts_with("</") && needs_attr.contains(&name) && attr(tag, field).is_none() {
            return Some(pos);
        }
        // A joint's required children (parent, child).
        match (name, tag.starts_with("</")) {
            ("joint", false) if tag.ends_with("/>") => {
                if matches!(field, "parent" | "child") {
                    return Some(pos);
                }
            }
            ("joint", false) => open_joint = Some((pos, false)),
            ("joint", true) => {
                if let Some((p, false)) = open_joint.take() {
                    if matches!(field, "parent" | "child") {
                        return Some(p);
                    }
                }
            }
            (n, false) if n == field => {
                if let Some(j) = open_joint.as_mut() {
                    j.1 = true;
                }
            }
            _ => {}
        }
    }
    None
}

/// The value of `key="…"` in a start tag.
fn attr<'t>(tag: &'t str, key: &str) -> Option<&'t str> {
    let mut from = 0;
    while let Some(rel) = tag.get(from..)?.find(key) {
        let pos = from + rel;
        from = pos + key.len();
        if !tag[..pos].ends_with(char::is_whitespace) {
            continue;
        }
        let Some(rest) = tag[from..].trim_start().strip_prefix('=') else {
            continue;
        };
        let rest = rest.trim_start();
        let Some(q) = rest.chars().next().filter(|c| *c == '"' || *c == '\'') else {
            continue;
        };
        return rest[1..].find(q).map(|e| &rest[1..1 + e]);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_errors_get_the_line_of_their_construct() {
        let nest = "<robot name=\"r\">\n<link name=\"a\">\n</lnk>\n</robot>";
        assert_eq!(
            parse_error_line(nest, "Elements not properly nested"),
            Some(3)
        );
        let num = "<robot name=\"r\">\n<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\">\n\
                   <origin xyz=\"0 x 0\"/></joint></robot>";
        assert_eq!(
            parse_error_line(num, "custom: invalid float literal"),
            Some(4)
        );
        let kind = "<robot name=\"r\">\n<joint name=\"j\" type=\"hinge\"/></robot>";
        assert_eq!(parse_error_line(kind, "unknown variant `hinge`"), Some(2));
        let part = "<robot name=\"r\">\n<joint name=\"j\" type=\"fixed\">\n<child link=\"a\"/>\n\
                    </joint></robot>";
        assert_eq!(parse_error_line(part, "missing field `parent`"), Some(2));
    }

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
