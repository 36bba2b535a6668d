//! Elements of a URDF that `urdf-rs` does not read and `paratol init` uses: the joints a
//! ROS `<transmission>` drives (motors), and the SDF `<joint>` elements of a `<gazebo>`
//! block, the usual ROS way to close a loop in simulation (docs/tolerance-file.md,
//! "Gazebo loop joints"). A scan of the raw text, comments blanked first.

use crate::model::urdf::xml::{attribute, line_at, triple};

/// An SDF joint inside `<gazebo>`: `parent` and `child` links, the joint frame `pose`
/// (x y z roll pitch yaw) in the child link's frame, `axis` in the joint frame.
#[derive(Debug, Clone, PartialEq)]
pub struct GazeboJoint {
    pub name: String,
    /// `revolute`, `ball`, `fixed`, … as written.
    pub kind: String,
    pub parent: String,
    pub child: String,
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
    pub axis: [f64; 3],
    /// 1-based line of the `<joint` tag.
    pub line: usize,
}

/// The placement `xyz` then roll-pitch-yaw (URDF and SDF convention).
pub fn placement(xyz: [f64; 3], rpy: [f64; 3]) -> nalgebra::Isometry3<f64> {
    nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(xyz[0], xyz[1], xyz[2]),
        nalgebra::UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// `text` with every `<!-- … -->` replaced by spaces (offsets and lines kept).
fn uncommented(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(a) = rest.find("<!--") {
        out.push_str(&rest[..a]);
        let tail = &rest[a..];
        let end = tail.find("-->").map_or(tail.len(), |e| e + 3);
        out.extend(
            tail[..end]
                .chars()
                .map(|c| if c == '\n' { '\n' } else { ' ' }),
        );
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

/// The byte ranges of the blocks `<tag …>…</tag>` of `text`.
fn blocks(text: &str, tag: &str) -> Vec<(usize, usize)> {
    let (open, close) = (format!("<{tag}"), format!("</{tag}>"));
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(rel) = text[from..].find(&open) {
        let start = from + rel;
        let next = text[start + open.len()..].chars().next();
        if !matches!(next, Some(c) if c.is_whitespace() || c == '>') {
            from = start + open.len();
            continue;
        }
        let Some(end_rel) = text[start..].find(&close) else {
            break;
        };
        out.push((start, start + end_rel));
        from = start + end_rel + close.len();
    }
    out
}

/// The text of the first `<tag>…</tag>` inside `text[from..to]`, trimmed.
fn element_text(text: &str, from: usize, to: usize, tag: &str) -> Option<String> {
    let body = &text[from..to];
    let open = format!("<{tag}");
    let s = body.find(&open)?;
    let gt = s + body[s..].find('>')?;
    let e = body[gt..].find(&format!("</{tag}>"))?;
    Some(body[gt + 1..gt + e].trim().to_string())
}

/// The joints that a `<transmission>` block names (ROS control: a motor drives them).
pub fn transmission_joints(text: &str) -> Vec<String> {
    let text = uncommented(text);
    let mut out = Vec::new();
    for (a, b) in blocks(&text, "transmission") {
        let mut from = a;
        while let Some(rel) = text[from..b].find("<joint") {
            let at = from + rel;
            if let Some(name) = attribute(&text, at, "name") {
                if !out.contains(&name) {
                    out.push(name);
                }
            }
            from = at + 6;
        }
    }
    out
}

/// The SDF `<joint>` elements of the `<gazebo>` blocks (those with a parent and a child).
pub fn gazebo_joints(text: &str) -> Vec<GazeboJoint> {
    let text = uncommented(text);
    let mut out = Vec::new();
    for (a, b) in blocks(&text, "gazebo") {
        for (s, e) in blocks(&text[a..b], "joint") {
            let (s, e) = (a + s, a + e);
            let (Some(parent), Some(child)) = (
                element_text(&text, s, e, "parent"),
                element_text(&text, s, e, "child"),
            ) else {
                continue;
            };
            let pose: Vec<f64> = element_text(&text, s, e, "pose")
                .unwrap_or_default()
                .split_whitespace()
                .filter_map(|t| t.parse().ok())
                .collect();
            let pose = if pose.len() == 6 { pose } else { vec![0.0; 6] };
            let axis = element_text(&text, s, e, "axis")
                .and_then(|_| {
                    let at = s + text[s..e].find("<axis")?;
                    let end = at + text[at..e].find("</axis>")?;
                    element_text(&text, at, end, "xyz")
                })
                .map_or([0.0, 0.0, 1.0], |v| triple(Some(v)));
            out.push(GazeboJoint {
                name: attribute(&text, s, "name")
                    .unwrap_or_else(|| format!("gazebo_joint{}", out.len() + 1)),
                kind: attribute(&text, s, "type").unwrap_or_default(),
                parent,
                child,
                xyz: [pose[0], pose[1], pose[2]],
                rpy: [pose[3], pose[4], pose[5]],
                axis,
                line: line_at(&text, s),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gazebo_joints_and_transmissions_are_read_from_the_raw_text() {
        let t = "<robot name=\"r\">\n<!-- <gazebo><joint name=\"x\" type=\"ball\"><parent>a</parent>\
                 <child>b</child></joint></gazebo> -->\n<gazebo>\n  <joint name=\"loop\" type=\"revolute\">\n\
                 <parent>l1</parent><child>l2</child><pose>0 0 0.1 0 0 1.5</pose>\n\
                 <axis><xyz>0 1 0</xyz></axis></joint>\n</gazebo>\n<transmission name=\"t\">\
                 <joint name=\"m1\"><hardwareInterface>x</hardwareInterface></joint></transmission></robot>";
        let g = gazebo_joints(t);
        assert_eq!(g.len(), 1, "{g:?}");
        assert_eq!(
            (g[0].name.as_str(), g[0].kind.as_str()),
            ("loop", "revolute")
        );
        assert_eq!((g[0].parent.as_str(), g[0].child.as_str()), ("l1", "l2"));
        assert_eq!(
            (g[0].xyz, g[0].rpy, g[0].axis),
            ([0.0, 0.0, 0.1], [0.0, 0.0, 1.5], [0.0, 1.0, 0.0])
        );
        assert_eq!(g[0].line, 4);
        assert_eq!(transmission_joints(t), vec!["m1".to_string()]);
    }
}
