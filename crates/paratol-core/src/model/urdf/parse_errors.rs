//! A line for `urdf-rs`'s own parse errors, which carry none: found by
//! scanning the raw XML for the construct the message names (a tag that does
//! not nest, a number that does not read, an unknown joint type, an element
//! missing a required part). Runs only after a failed parse; linear.

use crate::model::urdf::lines::line_at;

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
}
