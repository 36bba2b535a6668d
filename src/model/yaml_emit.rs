//! Writing a [`Node`] tree back as YAML text, in block style with every key,
//! value and list start at a position of its own, and a table of those
//! positions: the loader reads the merged document from this text, and an
//! error the parser (or a name check) reports at a position of it is traced
//! back to the node, hence to the file and line the value was written in.
//!
//! The canonical form (for the design's input hash) is the same text with the
//! keys of every map sorted, except where the order means something (the grid
//! axes of `workspace.prescribe` and `workspace.actuators`), and no anchors.

use super::yaml_tree::{Node, Scalar, Seg, Value};

/// Whether a position holds a map key or the value under it (a list's value
/// position is its first `-`; a map's, the anchor after its key).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Key,
    Value,
}

/// One position of the emitted text (1-based line and column) and the node there.
#[derive(Debug, Clone)]
pub struct Token {
    pub line: usize,
    pub column: usize,
    pub path: Vec<Seg>,
    pub role: Role,
}

/// The emitted text and its positions, in text order.
pub struct Emitted {
    pub text: String,
    pub tokens: Vec<Token>,
}

impl Emitted {
    /// The token at `line:column`, or the last one before it.
    pub fn token_at(&self, line: usize, column: usize) -> Option<&Token> {
        let i = self
            .tokens
            .partition_point(|t| (t.line, t.column) <= (line, column));
        i.checked_sub(1).map(|i| &self.tokens[i])
    }
}

/// The text the loader reads, with its token table.
pub fn emit(root: &Node) -> Emitted {
    let mut e = Emitter::new(false);
    e.root(root);
    Emitted {
        text: e.out,
        tokens: e.tokens,
    }
}

/// The canonical text of a document (sorted keys, see the module comment).
pub fn canonical(root: &Node) -> String {
    let mut e = Emitter::new(true);
    e.root(root);
    e.out
}

struct Emitter {
    out: String,
    line: usize,
    line_start: usize,
    tokens: Vec<Token>,
    path: Vec<Seg>,
    anchors: usize,
    canonical: bool,
}

impl Emitter {
    fn new(canonical: bool) -> Emitter {
        Emitter {
            out: String::new(),
            line: 1,
            line_start: 0,
            tokens: Vec::new(),
            path: Vec::new(),
            anchors: 0,
            canonical,
        }
    }

    fn mark(&mut self, role: Role) {
        let column = self.out[self.line_start..].chars().count() + 1;
        self.tokens.push(Token {
            line: self.line,
            column,
            path: self.path.clone(),
            role,
        });
    }

    fn newline(&mut self) {
        self.out.push('\n');
        self.line += 1;
        self.line_start = self.out.len();
    }

    fn indent(&mut self, col: usize) {
        self.out.extend(std::iter::repeat_n(' ', col));
    }

    fn root(&mut self, root: &Node) {
        match &root.value {
            Value::Map(m) if !m.is_empty() => self.entries(m, 0),
            Value::Seq(s) if !s.is_empty() => self.items(s, 0),
            _ => {
                self.mark(Role::Value);
                self.out.push_str(&flow(root));
                self.newline();
            }
        }
    }

    /// Keys whose order is part of the meaning (the grid's axis order).
    fn ordered(&self) -> bool {
        let keys: Vec<String> = self.path.iter().map(|s| s.to_string()).collect();
        matches!(
            keys.iter()
                .map(String::as_str)
                .collect::<Vec<_>>()
                .as_slice(),
            ["workspace", "prescribe"] | ["workspace", "actuators"]
        )
    }

    /// The entries of a non-empty map, each on a line of its own at `col`.
    fn entries(&mut self, map: &[(String, Node)], col: usize) {
        let mut order: Vec<&(String, Node)> = map.iter().collect();
        if self.canonical && !self.ordered() {
            order.sort_by(|a, b| a.0.cmp(&b.0));
        }
        for (k, v) in order {
            self.indent(col);
            self.path.push(Seg::Key(k.clone()));
            self.mark(Role::Key);
            self.out.push_str(&quote(k));
            self.out.push(':');
            if let Value::Seq(s) = &v.value {
                if !s.is_empty() {
                    self.newline();
                    self.indent(col + 2);
                    self.items(s, col + 2);
                    self.path.pop();
                    continue;
                }
            }
            self.out.push(' ');
            self.value(v, col);
            self.path.pop();
        }
    }

    /// The items of a non-empty list; the first `-` at the current position (column `col`).
    fn items(&mut self, seq: &[Node], col: usize) {
        for (i, n) in seq.iter().enumerate() {
            if i > 0 {
                self.indent(col);
            }
            self.mark(Role::Value);
            self.out.push_str("- ");
            self.path.push(Seg::Index(i));
            match &n.value {
                Value::Seq(s) if !s.is_empty() => self.items(s, col + 2),
                _ => self.value(n, col),
            }
            self.path.pop();
        }
    }

    /// A value after `key: ` or `- `: scalars and empty collections inline, a map
    /// on the lines below (at `col + 2`) after an anchor that marks its start.
    fn value(&mut self, n: &Node, col: usize) {
        self.mark(Role::Value);
        match &n.value {
            Value::Map(m) if !m.is_empty() => {
                if !self.canonical {
                    self.anchors += 1;
                    self.out.push_str(&format!("&m{}", self.anchors));
                }
                self.newline();
                self.entries(m, col + 2);
            }
            _ => {
                self.out.push_str(&flow(n));
                self.newline();
            }
        }
    }
}

/// A scalar or an empty collection on one line.
fn flow(n: &Node) -> String {
    match &n.value {
        Value::Map(_) => "{}".into(),
        Value::Seq(_) => "[]".into(),
        Value::Scalar(s) => scalar(s),
    }
}

/// A scalar as YAML reads it back with the same type and value.
pub fn scalar(s: &Scalar) -> String {
    match s {
        Scalar::Null => "null".into(),
        Scalar::Bool(b) => b.to_string(),
        Scalar::Int(i) => i.to_string(),
        Scalar::UInt(u) => u.to_string(),
        Scalar::Float(f) if f.is_nan() => ".nan".into(),
        Scalar::Float(f) if f.is_infinite() => if *f > 0.0 { ".inf" } else { "-.inf" }.into(),
        // Debug prints the shortest text that parses back to the same double.
        Scalar::Float(f) => format!("{f:?}"),
        Scalar::Str(t) => quote(t),
    }
}

/// A double-quoted YAML string; characters YAML would not keep as written
/// (controls, line and paragraph separators, BOM, non-characters) are escaped.
pub fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control()
                || matches!(
                    c,
                    '\u{2028}' | '\u{2029}' | '\u{feff}' | '\u{fffe}' | '\u{ffff}'
                ) =>
            {
                out.push_str(&format!("\\u{:04X}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::super::yaml_tree::{parse, Origin};
    use super::*;

    const DOC: &str =
        "b: {y: [1, [2, 3]], x: []}\na: 'q\"\\\\ \u{2028}'\nc:\n  - {k: 1e-5}\n  - .inf\nd: {}\n";

    #[test]
    fn emitted_text_reads_back_to_the_same_tree() {
        let n = parse(DOC, Origin::File(0)).unwrap();
        let e = emit(&n);
        assert_eq!(parse(&e.text, Origin::File(0)).unwrap(), n, "{}", e.text);
        // The canonical text differs from the emitted one only in order.
        let c = canonical(&n);
        assert!(c.starts_with("\"a\":"), "{c}");
        let back = parse(&c, Origin::File(0)).unwrap();
        assert_eq!(back.get("c"), n.get("c"));
    }

    #[test]
    fn every_node_has_a_position_of_its_own() {
        let n = parse(DOC, Origin::File(0)).unwrap();
        let e = emit(&n);
        let mut seen = std::collections::HashSet::new();
        for t in &e.tokens {
            assert!(
                seen.insert((t.line, t.column)),
                "{t:?} twice in\n{}",
                e.text
            );
        }
        let y1 = [Seg::Key("b".into()), Seg::Key("y".into()), Seg::Index(1)];
        let t = e.tokens.iter().find(|t| t.path == y1).unwrap();
        assert_eq!(e.token_at(t.line, t.column).unwrap().path, y1);
    }
}
