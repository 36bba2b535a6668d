//! Structure-aware URDF generator: a random tree of links and joints, then
//! mutations of the structure (missing links, cycles, two roots, duplicate
//! names, bad types, NaN and huge origins and limits, xacro leftovers) and of
//! the text (truncation, a stray end tag, invalid characters).

use paratol::model::rng::SplitMix64;

use super::{pick, spoil, Rng};

/// A generated robot: its text and the names a tolerance file may refer to.
pub struct Robot {
    pub text: String,
    pub links: Vec<String>,
    pub joints: Vec<String>,
}

const TYPES: &[&str] = &["revolute", "continuous", "prismatic", "fixed"];
const BAD_TYPES: &[&str] = &["floating", "planar", "spherical", "hinge", ""];

/// A number attribute: mostly ordinary, sometimes NaN, infinite, huge or not a number.
fn number(r: &mut SplitMix64) -> String {
    if !spoil(r, 6) {
        return format!("{:.3}", r.uniform(-1.0, 1.0));
    }
    match r.below(7) {
        0 => "nan".into(),
        1 => "inf".into(),
        2 => "-1e308".into(),
        3 => "1.7e308".into(),
        4 => "x".into(),
        5 => "1e-320".into(),
        6 => "9".repeat(r.below(400) + 1),
        _ => format!("{:.3}", r.uniform(-1.0, 1.0)),
    }
}

fn triple(r: &mut SplitMix64) -> String {
    let n = if spoil(r, 30) { r.below(5) } else { 3 };
    (0..n).map(|_| number(r)).collect::<Vec<_>>().join(" ")
}

/// A robot of 1..=`max_links` links.
pub fn robot(r: &mut SplitMix64, max_links: usize) -> Robot {
    let n = 1 + r.below(max_links);
    let mut links: Vec<String> = (0..n).map(|i| format!("l{i}")).collect();
    if spoil(r, 20) {
        links[n - 1] = format!("l{}", "x".repeat(r.below(3000)));
    }
    let mut joints: Vec<String> = Vec::new();
    let mut body = String::new();
    for (i, l) in links.iter().enumerate().skip(1) {
        let parent = if spoil(r, 25) {
            // A cycle or a missing link.
            pick(r, &links).clone()
        } else {
            links[r.below(i)].clone()
        };
        let parent = if spoil(r, 40) {
            format!("{parent}_missing")
        } else {
            parent
        };
        let kind = if spoil(r, 30) {
            pick(r, BAD_TYPES)
        } else {
            pick(r, TYPES)
        };
        let name = if spoil(r, 40) && !joints.is_empty() {
            pick(r, &joints).clone()
        } else {
            format!("j{i}")
        };
        let origin = if r.below(4) == 0 {
            String::new()
        } else {
            format!("<origin xyz=\"{}\" rpy=\"{}\"/>", triple(r), triple(r))
        };
        let axis = match r.below(10) {
            0 => String::new(),
            1 if spoil(r, 1) => "<axis xyz=\"0 0 0\"/>".into(),
            2 => format!("<axis xyz=\"{}\"/>", triple(r)),
            _ => pick(
                r,
                &[
                    "<axis xyz=\"0 0 1\"/>",
                    "<axis xyz=\"1 0 0\"/>",
                    "<axis xyz=\"0 1 0\"/>",
                ],
            )
            .to_string(),
        };
        let limit = match r.below(6) {
            0 => String::new(),
            1 if spoil(r, 1) => format!(
                "<limit lower=\"{}\" upper=\"{}\" effort=\"1\" velocity=\"1\"/>",
                number(r),
                number(r)
            ),
            _ => "<limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/>".into(),
        };
        body.push_str(&format!(
            "  <joint name=\"{name}\" type=\"{kind}\">\n    <parent link=\"{parent}\"/><child link=\"{l}\"/>\n    {origin}{axis}{limit}\n  </joint>\n"
        ));
        joints.push(name);
    }
    let mut decl: Vec<String> = links
        .iter()
        .map(|l| format!("  <link name=\"{l}\"/>\n"))
        .collect();
    match r.below(12) {
        _ if !spoil(r, 1) => {}
        0 => decl.push("  <link name=\"stray_root\"/>\n".into()),
        1 if !decl.is_empty() => {
            let k = r.below(decl.len());
            decl.remove(k);
        }
        2 => decl.push(decl[0].clone()),
        _ => {}
    }
    let mut text = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"fuzz\">\n{}{body}",
        decl.concat()
    );
    if r.below(10) == 0 {
        text.push_str("  <transmission name=\"t\"><joint name=\"j1\"/></transmission>\n  <!-- <joint name=\"c\"/> -->\n");
    }
    text.push_str("</robot>\n");
    Robot {
        text: mutate_text(r, text),
        links,
        joints,
    }
}

/// Text-level damage, now and then.
fn mutate_text(r: &mut SplitMix64, mut t: String) -> String {
    if !spoil(r, 4) {
        return t;
    }
    match r.below(8) {
        0 => {
            let cut = r.below(t.len() + 1);
            while !t.is_char_boundary(cut.min(t.len())) {
                t.pop();
            }
            t.truncate(cut.min(t.len()));
        }
        1 => t = t.replacen("</joint>", "</jiont>", 1),
        2 => t = t.replacen("xyz=\"", "xyz=\"${len} ", 1),
        3 => t = t.replacen("<link", "<xacro:macro name=\"m\"/><link", 1),
        4 => t = t.replacen("<robot", "<robot\u{0}", 1),
        5 => t = t.replacen("name=\"l0\"", "name=\"l0\" name=\"l1\"", 1),
        6 => t = t.replacen("type=\"", "type=\"\u{e9}", 1),
        _ => {}
    }
    t
}
