//! Better positions for the YAML errors whose parser position is not the
//! mistake: a repeated key is reported at the start of its mapping (the
//! repeat is what the user must delete), a second document at none.

use crate::error::Location;

/// The position to report for a parse error `message` that the parser put at `at`.
pub fn refine(text: &str, at: Option<Location>, message: &str) -> Option<Location> {
    if message.contains("more than one document") {
        return second_document(text).or(at);
    }
    let Some(start) = at else { return at };
    let key = between(message, "duplicate field `", "`")
        .map(str::to_string)
        .or_else(|| {
            let k = between(message, "key ", " appears twice")?;
            // Debug of a String key is quoted; of an enum key, its variant name.
            Some(
                match k.strip_prefix('"').and_then(|k| k.strip_suffix('"')) {
                    Some(inner) => inner.to_string(),
                    None => k.to_lowercase(),
                },
            )
        });
    match key {
        Some(key) => repeat_of(text, start, &key).or(at),
        None => at,
    }
}

fn between<'m>(s: &'m str, open: &str, close: &str) -> Option<&'m str> {
    let i = s.find(open)? + open.len();
    let n = s[i..].find(close)?;
    Some(&s[i..i + n])
}

/// The first line that starts a second document: a `---` after content or after
/// an earlier `---`, content after a `...` end marker, or content indented less
/// than the first line of content (the parser reads it as a new document).
fn second_document(text: &str) -> Option<Location> {
    let (mut started, mut ended) = (false, false);
    let mut first_indent = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_end();
        let here = Some(Location {
            line: i + 1,
            column: 1,
        });
        if t == "---" || t.starts_with("--- ") {
            if started {
                return here;
            }
            started = true;
        } else if t == "..." {
            ended = true;
        } else if !(t.trim().is_empty() || t.trim_start().starts_with('#') || t.starts_with('%')) {
            let indent = t.len() - t.trim_start().len();
            if ended || indent < *first_indent.get_or_insert(indent) {
                return here;
            }
            started = true;
        }
    }
    None
}

/// Byte offset of a 1-based line and column (columns count characters).
fn offset(text: &str, at: Location) -> Option<usize> {
    let line_start = if at.line <= 1 {
        0
    } else {
        text.match_indices('\n').nth(at.line - 2)?.0 + 1
    };
    let line = &text[line_start..];
    let col = line
        .char_indices()
        .nth(at.column.saturating_sub(1))
        .map_or(line.len(), |(i, _)| i);
    Some(line_start + col)
}

fn location(text: &str, pos: usize) -> Location {
    let before = &text[..pos];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    Location {
        line: before.matches('\n').count() + 1,
        column: before[line_start..].chars().count() + 1,
    }
}

/// The second occurrence of `key` as a key of the mapping that starts at `start`.
fn repeat_of(text: &str, start: Location, key: &str) -> Option<Location> {
    let pos = offset(text, start)?;
    let pos = if text[pos..].starts_with('{') {
        flow_repeat(text, pos, key)?
    } else {
        block_repeat(text, pos, start.column - 1, key)?
    };
    Some(location(text, pos))
}

/// `s` starts with `key` (bare or quoted) followed by `:`.
fn is_key(s: &str, key: &str) -> bool {
    let rest = [("\"", "\""), ("'", "'"), ("", "")]
        .iter()
        .find_map(|(o, c)| s.strip_prefix(o)?.strip_prefix(key)?.strip_prefix(c));
    rest.is_some_and(|r| r.trim_start().starts_with(':'))
}

/// Block style: the keys sit at `column` (0-based) on the lines from `pos` on,
/// until a line indented less ends the mapping.
fn block_repeat(text: &str, pos: usize, column: usize, key: &str) -> Option<usize> {
    let mut seen = 0;
    let mut line_start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
    let mut first = true;
    while line_start < text.len() {
        let end = text[line_start..]
            .find('\n')
            .map_or(text.len(), |i| line_start + i);
        let line = &text[line_start..end];
        let indent = line.chars().take_while(|c| *c == ' ').count();
        let body = line.trim_start();
        let blank = body.is_empty() || body.starts_with('#');
        if !blank && indent < column && !first {
            return None;
        }
        // The first line may hold "- " before the mapping's first key.
        let at_key = if first {
            line.char_indices().nth(column).map(|(i, _)| &line[i..])
        } else {
            (indent == column).then_some(body)
        };
        if let Some(k) = at_key.filter(|k| is_key(k, key)) {
            seen += 1;
            if seen == 2 {
                return Some(end - k.len());
            }
        }
        first = false;
        line_start = end + 1;
    }
    None
}

/// Flow style: the keys at depth 1 of the `{…}` opening at `pos`.
fn flow_repeat(text: &str, pos: usize, key: &str) -> Option<usize> {
    let (mut depth, mut seen, mut quote) = (0usize, 0, None::<char>);
    let mut expect_key = false;
    for (i, c) in text[pos..].char_indices() {
        let abs = pos + i;
        if let Some(q) = quote {
            quote = (c != q).then_some(q);
            continue;
        }
        match c {
            '{' | '[' => {
                depth += 1;
                expect_key = depth == 1;
                continue;
            }
            '}' | ']' => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return None;
                }
            }
            ',' if depth == 1 => {
                expect_key = true;
                continue;
            }
            _ => {}
        }
        if expect_key && !c.is_whitespace() {
            expect_key = false;
            if is_key(&text[abs..], key) {
                seen += 1;
                if seen == 2 {
                    return Some(abs);
                }
            }
        }
        if c == '"' || c == '\'' {
            quote = Some(c);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(line: usize, column: usize) -> Option<Location> {
        Some(Location { line, column })
    }

    #[test]
    fn a_repeated_key_is_reported_at_the_repeat() {
        let text = "robot: a\njoints:\n  robot: {}\nplatform: b\nrobot: c\n";
        let l = refine(text, at(1, 1), "duplicate field `robot`").unwrap();
        assert_eq!((l.line, l.column), (5, 1));
        let text = "joints:\n  a: {}\n  b: {}\n  \"a\": {}\n";
        let l = refine(text, at(2, 3), "joints: key \"a\" appears twice").unwrap();
        assert_eq!((l.line, l.column), (4, 3));
        let text = "closures:\n  - {a: x, b: {a: 1}, a: y}\n";
        let l = refine(text, at(2, 5), "closures[0]: duplicate field `a`").unwrap();
        assert_eq!((l.line, l.column), (2, 23));
        let text = "closures:\n  - a: x\n    b: y\n    a: z\n";
        let l = refine(text, at(2, 5), "duplicate field `a`").unwrap();
        assert_eq!((l.line, l.column), (4, 5));
    }

    #[test]
    fn a_second_document_is_located() {
        let text = "---\n# c\nplatform: x\n\n--- \nplatform: y\n";
        let l = refine(text, None, "more than one document is not supported").unwrap();
        assert_eq!(l.line, 5);
        let l = refine("---\n---\nplatform: x\n", None, "more than one document").unwrap();
        assert_eq!(l.line, 2);
        let l = refine("a: 1\n...\n# c\nb: 2\n", None, "more than one document").unwrap();
        assert_eq!(l.line, 4);
        let l = refine("  a: 1\n  b: 2\nc: 3\n", None, "more than one document").unwrap();
        assert_eq!(l.line, 3);
    }
}
