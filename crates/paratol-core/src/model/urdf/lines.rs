//! Lines of a URDF's `<link>` and `<joint>` elements, found in one pass over
//! the raw XML, so that every tree error (a missing link, two parents, a
//! cycle, two roots, a bad limit) names the line of the element at fault.
//! `urdf-rs` keeps no positions; a search per error would make the checks
//! quadratic on a large file.

use std::collections::HashMap;

/// Element lines by name, 1-based, in document order (a repeated name has several).
#[derive(Debug, Default)]
pub struct UrdfLines {
    links: HashMap<String, Vec<usize>>,
    joints: HashMap<String, Vec<usize>>,
    robot: Option<usize>,
}

impl UrdfLines {
    /// Scan `text` once. Only direct children of `<robot>` count (what `urdf-rs`
    /// reads); comments, and the `<joint>` children of `<transmission>` or
    /// `<gazebo>` elements, are skipped: they name joints, they are not joints.
    pub fn new(text: &str) -> UrdfLines {
        let mut out = UrdfLines::default();
        let b = text.as_bytes();
        let (mut i, mut line, mut depth) = (0usize, 1usize, 0usize);
        while i < b.len() {
            if b[i] == b'\n' {
                line += 1;
            }
            if b[i] != b'<' {
                i += 1;
                continue;
            }
            let close: &[u8] = if b[i..].starts_with(b"<!--") {
                b"-->"
            } else {
                b">"
            };
            let end = find(b, i + 1, close).map_or(b.len(), |e| e + close.len());
            let tag = &text[i..end];
            if tag.starts_with("</") {
                depth = depth.saturating_sub(1);
            } else if !tag.starts_with("<!") && !tag.starts_with("<?") {
                if depth == 0 && tag_is(tag, "<robot") {
                    out.robot.get_or_insert(line);
                }
                if depth == 1 {
                    let map = if tag_is(tag, "<link") {
                        Some(&mut out.links)
                    } else if tag_is(tag, "<joint") {
                        Some(&mut out.joints)
                    } else {
                        None
                    };
                    if let (Some(map), Some(name)) = (map, attribute(tag, "name")) {
                        map.entry(name.to_string()).or_default().push(line);
                    }
                }
                depth += usize::from(!tag.ends_with("/>"));
            }
            line += count_newlines(&b[i..end]);
            i = end;
        }
        out
    }

    /// Numbers of `<link>` and `<joint>` elements.
    pub fn counts(&self) -> (usize, usize) {
        let n = |m: &HashMap<String, Vec<usize>>| m.values().map(Vec::len).sum();
        (n(&self.links), n(&self.joints))
    }

    /// Line of the `<robot>` element.
    pub fn robot(&self) -> Option<usize> {
        self.robot
    }

    /// Line of the `n`-th (0-based) `<link name="…">` with this name.
    pub fn link(&self, name: &str, n: usize) -> Option<usize> {
        self.links.get(name).and_then(|v| v.get(n)).copied()
    }

    /// Line of the `n`-th (0-based) `<joint name="…">` with this name.
    pub fn joint(&self, name: &str, n: usize) -> Option<usize> {
        self.joints.get(name).and_then(|v| v.get(n)).copied()
    }
}

/// `"line N: "` or nothing, for the start of a message.
pub fn at(line: Option<usize>) -> String {
    line.map(|l| format!("line {l}: ")).unwrap_or_default()
}

/// 1-based line of byte offset `pos` (clamped to the text).
pub fn line_at(text: &str, pos: usize) -> usize {
    count_newlines(&text.as_bytes()[..pos.min(text.len())]) + 1
}

fn count_newlines(b: &[u8]) -> usize {
    b.iter().filter(|&&c| c == b'\n').count()
}

fn find(b: &[u8], from: usize, needle: &[u8]) -> Option<usize> {
    b.get(from..)?
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|p| p + from)
}

/// `tag` starts with `name` followed by the end of the name.
fn tag_is(tag: &str, name: &str) -> bool {
    tag.strip_prefix(name)
        .and_then(|r| r.chars().next())
        .is_some_and(|c| c.is_whitespace() || c == '>' || c == '/')
}

/// The value of `key="…"` (or `'…'`) in a start tag.
fn attribute<'t>(tag: &'t str, key: &str) -> Option<&'t str> {
    let mut from = 0;
    while let Some(rel) = tag[from..].find(key) {
        let pos = from + rel;
        from = pos + key.len();
        let before_ok = tag[..pos]
            .chars()
            .next_back()
            .is_some_and(char::is_whitespace);
        let rest = tag[from..].trim_start();
        let Some(rest) = rest.strip_prefix('=').map(str::trim_start) else {
            continue;
        };
        let Some(quote) = rest.chars().next().filter(|c| *c == '"' || *c == '\'') else {
            continue;
        };
        if !before_ok {
            continue;
        }
        let value = &rest[1..];
        return value.find(quote).map(|end| &value[..end]);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_are_found_by_name_outside_comments_and_transmissions() {
        let text = "<robot name=\"r\">\n<!-- <link name=\"a\"/>\n -->\n<link name=\"a\"/>\n\
                    <joint name='j' type=\"fixed\">\n</joint>\n<transmission name=\"t\">\n\
                    <joint name=\"j\"/>\n</transmission>\n<link\n name=\"a\"/>\n</robot>";
        let l = UrdfLines::new(text);
        assert_eq!(l.link("a", 0), Some(4));
        assert_eq!(l.link("a", 1), Some(10));
        assert_eq!(l.joint("j", 0), Some(5));
        assert_eq!(l.joint("j", 1), None);
        assert_eq!(l.link("r", 0), None);
        assert_eq!(line_at(text, text.find("<joint").unwrap()), 5);
    }
}
