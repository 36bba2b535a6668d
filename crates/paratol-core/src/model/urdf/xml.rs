//! What `urdf-rs` does not give: the line of a malformed URDF (it re-serialises
//! the text before parsing, so its positions are not the file's), and the
//! URDF+ `<constraint>` elements it drops (mit-biomimetics/URDF-Parser syntax).
//! A small scan of the raw text, not a full XML parser: it only has to find
//! the first error of a file that `urdf-rs` already rejected, and read a few
//! flat elements of files it accepted.

/// A URDF+ loop constraint: two points, one on each link, that coincide
/// (`type="position"`), or two frames that coincide (any other type).
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfConstraint {
    pub name: String,
    /// The `type` attribute as written (`position`, …).
    pub kind: String,
    /// Predecessor link and the point's `xyz` / `rpy` in its frame.
    pub predecessor: (String, [f64; 3], [f64; 3]),
    /// Successor link and the point's `xyz` / `rpy` in its frame.
    pub successor: (String, [f64; 3], [f64; 3]),
    /// 1-based line of the `<constraint` tag.
    pub line: usize,
}

/// A `<mimic>` joint: its value is `multiplier · leader + offset` in the robot,
/// a coupling the tolerance model does not express (it treats the joint as free).
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    pub joint: String,
    pub leader: String,
    pub multiplier: f64,
    pub offset: f64,
}

/// 1-based line of byte offset `pos` in `text`.
pub fn line_at(text: &str, pos: usize) -> usize {
    text[..pos.min(text.len())].matches('\n').count() + 1
}

/// The first well-formedness error of an XML text: (line, what is wrong).
/// Tags must nest and close, attributes must be quoted, comments must end,
/// and numeric attributes of URDF elements (`xyz`, `rpy`, limits) must parse.
pub fn first_error(text: &str) -> Option<(usize, String)> {
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut pos = 0;
    let bytes = text.as_bytes();
    while let Some(rel) = text[pos..].find('<') {
        let start = pos + rel;
        let line = line_at(text, start);
        let rest = &text[start..];
        let skip = |open: &str, close: &str| -> Result<usize, (usize, String)> {
            rest[open.len()..]
                .find(close)
                .map(|e| start + open.len() + e + close.len())
                .ok_or((line, format!("`{open}` is never closed by `{close}`")))
        };
        let next = if rest.starts_with("<!--") {
            skip("<!--", "-->")
        } else if rest.starts_with("<![CDATA[") {
            skip("<![CDATA[", "]]>")
        } else if rest.starts_with("<?") {
            skip("<?", "?>")
        } else if rest.starts_with("<!") {
            skip("<!", ">")
        } else {
            tag(text, start, &mut stack)
        };
        match next {
            Ok(p) => pos = p,
            Err(e) => return Some(e),
        }
        if pos >= bytes.len() {
            break;
        }
    }
    stack
        .last()
        .map(|(name, line)| (*line, format!("element `<{name}>` is never closed")))
}

/// One start or end tag at `start`; returns the offset after it.
fn tag(
    text: &str,
    start: usize,
    stack: &mut Vec<(String, usize)>,
) -> Result<usize, (usize, String)> {
    let line = line_at(text, start);
    let mut quote: Option<char> = None;
    let mut end = None;
    for (i, c) in text[start + 1..].char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), '<') => {
                return Err((
                    line,
                    "`<` inside an attribute value (a quote is missing?)".into(),
                ))
            }
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '<') => {
                return Err((
                    line_at(text, start + 1 + i),
                    "a new tag starts before the previous one ends with `>`".into(),
                ))
            }
            (None, '>') => {
                end = Some(start + 1 + i);
                break;
            }
            _ => {}
        }
    }
    let end = end.ok_or((line, "tag is never closed with `>`".to_string()))?;
    let body = &text[start + 1..end];
    if let Some(name) = body.strip_prefix('/') {
        let name = name.trim();
        let encloses = stack.iter().any(|(open, _)| open == name);
        return match stack.pop() {
            Some((open, _)) if open == name => Ok(end + 1),
            // `</robot>` while `<link>` is open: the error is the unclosed `<link>`.
            Some((open, at)) if encloses => Err((
                at,
                format!("element `<{open}>` is never closed (`</{name}>` on line {line} ends its parent)"),
            )),
            Some((open, at)) => Err((
                line,
                format!("`</{name}>` closes `<{open}>` opened on line {at}"),
            )),
            None => Err((line, format!("`</{name}>` closes nothing"))),
        };
    }
    let self_closing = body.ends_with('/');
    let body = body.trim_end_matches('/');
    let name: String = body.chars().take_while(|c| !c.is_whitespace()).collect();
    if name.is_empty() {
        return Err((line, "a tag without a name".into()));
    }
    attributes(&body[name.len()..], line)?;
    if !self_closing {
        stack.push((name, line));
    }
    Ok(end + 1)
}

/// Attribute syntax `key="value"`, and the numeric URDF attributes.
fn attributes(s: &str, line: usize) -> Result<(), (usize, String)> {
    for (key, value) in attribute_pairs(s).map_err(|m| (line, m))? {
        let numeric = matches!(
            key.as_str(),
            "xyz" | "rpy" | "lower" | "upper" | "effort" | "velocity" | "multiplier" | "offset"
        );
        if numeric {
            if let Some(bad) = value.split_whitespace().find(|t| t.parse::<f64>().is_err()) {
                return Err((
                    line,
                    format!("attribute `{key}=\"{value}\"`: `{bad}` is not a number"),
                ));
            }
        }
    }
    Ok(())
}

/// `key="value"` pairs of a tag body (after its name).
fn attribute_pairs(s: &str) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    let mut rest = s.trim_start();
    while !rest.is_empty() {
        let eq = rest
            .find('=')
            .ok_or_else(|| format!("attribute `{}` has no `=\"value\"`", rest.trim()))?;
        let key = rest[..eq].trim().to_string();
        if key.is_empty() || key.contains(char::is_whitespace) {
            return Err(format!("malformed attribute near `{}`", rest.trim()));
        }
        let after = rest[eq + 1..].trim_start();
        let q = after
            .chars()
            .next()
            .filter(|c| *c == '"' || *c == '\'')
            .ok_or_else(|| format!("attribute `{key}`: the value must be quoted"))?;
        let close = after[1..]
            .find(q)
            .ok_or_else(|| format!("attribute `{key}`: unterminated quote"))?;
        out.push((key, after[1..1 + close].to_string()));
        rest = after[close + 2..].trim_start();
    }
    Ok(out)
}

/// The value of attribute `key` in the tag starting at `start` (offset of `<`).
pub(crate) fn attribute(text: &str, start: usize, key: &str) -> Option<String> {
    let end = start + text[start..].find('>')?;
    let body = text[start + 1..end].trim_end_matches('/');
    let name_len = body.find(char::is_whitespace).unwrap_or(body.len());
    attribute_pairs(&body[name_len..])
        .ok()?
        .into_iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v)
}

pub(crate) fn triple(s: Option<String>) -> [f64; 3] {
    let v: Vec<f64> = s
        .unwrap_or_default()
        .split_whitespace()
        .filter_map(|t| t.parse().ok())
        .collect();
    if v.len() == 3 {
        [v[0], v[1], v[2]]
    } else {
        [0.0; 3]
    }
}

/// The `<constraint>` elements of a URDF+ file (none in a plain URDF).
pub fn constraints(text: &str) -> Vec<UrdfConstraint> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(rel) = text[from..].find("<constraint") {
        let start = from + rel;
        let Some(close_rel) = text[start..].find("</constraint>") else {
            break;
        };
        let block_end = start + close_rel;
        let side = |tag: &str| -> Option<(String, [f64; 3], [f64; 3])> {
            let s = start + text[start..block_end].find(&format!("<{tag}"))?;
            let link = attribute(text, s, "link")?;
            let e = s + text[s..block_end].find(&format!("</{tag}>")).unwrap_or(0);
            let o = text[s..e.max(s)].find("<origin").map(|k| s + k);
            let xyz = triple(o.and_then(|o| attribute(text, o, "xyz")));
            let rpy = triple(o.and_then(|o| attribute(text, o, "rpy")));
            Some((link, xyz, rpy))
        };
        if let (Some(predecessor), Some(successor)) = (side("predecessor"), side("successor")) {
            out.push(UrdfConstraint {
                name: attribute(text, start, "name")
                    .unwrap_or_else(|| format!("constraint{}", out.len() + 1)),
                kind: attribute(text, start, "type").unwrap_or_default(),
                predecessor,
                successor,
                line: line_at(text, start),
            });
        }
        from = block_end + 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_error_names_the_line() {
        let ok = "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n<!-- <a> -->\n<link name=\"b\"/>\n</robot>\n";
        assert_eq!(first_error(ok), None);
        let unclosed = "<robot name=\"r\">\n<link name=\"b\">\n</robot>\n";
        let (line, m) = first_error(unclosed).unwrap();
        assert_eq!(line, 2, "{m}");
        assert!(m.contains("<link>") && m.contains("line 3"), "{m}");
        let crossed = "<robot>\n<a>\n</b>\n</robot>";
        let (line, m) = first_error(crossed).unwrap();
        assert_eq!(line, 3, "{m}");
        assert!(m.contains("`</b>` closes `<a>` opened on line 2"), "{m}");
        let quote = "<robot name=\"r\">\n\n<link name=\"b/>\n<link name=\"c\"/>\n</robot>";
        assert_eq!(first_error(quote).unwrap().0, 3);
        let number =
            "<robot name=\"r\">\n<joint name=\"j\">\n<origin xyz=\"0 1,5 0\"/>\n</joint></robot>";
        let (line, m) = first_error(number).unwrap();
        assert_eq!(line, 3);
        assert!(m.contains("`1,5`"), "{m}");
        assert_eq!(first_error("<robot>\n<link name=\"a\"/>").unwrap().0, 1);
    }

    #[test]
    fn constraints_are_read_from_the_raw_text() {
        let t = "<robot name=\"f\">\n<constraint name=\"c1\" type=\"position\">\n\
                 <predecessor link=\"l3\"><origin xyz=\"0.3 0 0\"/></predecessor>\n\
                 <successor link=\"l2\"><origin xyz=\"0.2 0 0\"/></successor>\n</constraint></robot>";
        let c = constraints(t);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].name, "c1");
        assert_eq!(c[0].kind, "position");
        assert_eq!(c[0].predecessor, ("l3".into(), [0.3, 0.0, 0.0], [0.0; 3]));
        assert_eq!(c[0].successor.0, "l2");
        assert_eq!(c[0].line, 2);
    }
}
