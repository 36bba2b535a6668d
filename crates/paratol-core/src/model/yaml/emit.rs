//! Writing a [`Node`] tree back as YAML text, in block style with every key,
//! value and list start at a position of its own, and a table of those
//! positions: the loader reads the merged document from this text, and an
//! error the parser (or a name check) reports at a position of it is traced
//! back to the node, hence to the file and line the value was written in.
//!
//! The canonical form (for the design's input hash) is the same text with the
//! keys of every map sorted, except where the order means something (the grid
//! axes of `workspace.prescribe` and `workspace.actuators`), and no anchors.

use crate::model::yaml::tree::{Node, Scalar, Seg, Value};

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
    /// The node, in [`Emitted::steps`] (`None`: the root).
    node: Option<usize>,
    pub role: Role,
}

/// The emitted text and its positions, in text order.
pub struct Emitted {
    pub text: String,
    pub tokens: Vec<Token>,
    /// Each node below the root: its parent's step and its own (paths are rebuilt
    /// from these on demand, so a large document costs one key per node, not a path).
    steps: Vec<(Option<usize>, Seg)>,
}

impl Emitted {
    /// The token at `line:column`, or the last one before it.
    pub fn token_at(&self, line: usize, column: usize) -> Option<&Token> {
        let i = self
            .tokens
            .partition_point(|t| (t.line, t.column) <= (line, column));
        i.checked_sub(1).map(|i| &self.tokens[i])
    }

    /// The path from the root to a token's node.
    pub fn path(&self, token: &Token) -> Vec<Seg> {
        let mut path = Vec::new();
        let mut at = token.node;
        while let Some(i) = at {
            path.push(self.steps[i].1.clone());
            at = self.steps[i].0;
        }
        path.reverse();
        path
    }
}

/// The text the loader reads, with its token table.
pub fn emit(root: &Node) -> Emitted {
    let mut e = Emitter::new(false);
    e.root(root);
    Emitted {
        text: e.out,
        tokens: e.tokens,
        steps: e.steps,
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
    /// The steps of the nodes written so far, and those of the current path.
    steps: Vec<(Option<usize>, Seg)>,
    path: Vec<usize>,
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
            steps: Vec::new(),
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
            node: self.path.last().copied(),
            role,
        });
    }

    /// Go down one step (a key or an index).
    fn push(&mut self, seg: Seg) {
        self.steps.push((self.path.last().copied(), seg));
        self.path.push(self.steps.len() - 1);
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
        let key = |i: usize| match self.path.get(i).map(|&s| &self.steps[s].1) {
            Some(Seg::Key(k)) => k.as_str(),
            _ => "",
        };
        self.path.len() == 2 && key(0) == "workspace" && matches!(key(1), "prescribe" | "actuators")
    }

    /// The entries of a non-empty map, each on a line of its own at `col`.
    fn entries(&mut self, map: &[(String, Node)], col: usize) {
        let mut order: Vec<&(String, Node)> = map.iter().collect();
        if self.canonical && !self.ordered() {
            order.sort_by(|a, b| a.0.cmp(&b.0));
        }
        for (k, v) in order {
            self.indent(col);
            self.push(Seg::Key(k.clone()));
            self.mark(Role::Key);
            self.out.push_str(&quote(k));
            self.out.push(':');
            match &v.value {
                Value::Seq(s) if !s.is_empty() => {
                    self.newline();
                    self.indent(col + 2);
                    self.items(s, col + 2);
                }
                Value::Scalar(Scalar::Null) => self.empty(),
                _ => {
                    self.out.push(' ');
                    self.value(v, col);
                }
            }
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
            self.push(Seg::Index(i));
            match &n.value {
                Value::Seq(s) if !s.is_empty() => {
                    self.out.push_str("- ");
                    self.items(s, col + 2)
                }
                Value::Scalar(Scalar::Null) => {
                    self.out.push('-');
                    self.empty()
                }
                _ => {
                    self.out.push_str("- ");
                    self.value(n, col)
                }
            }
            self.path.pop();
        }
    }

    /// A null, written as nothing after `key:` or `-` (the parser marks it just
    /// after). The loader reads an empty value where a list or a map is expected as
    /// an empty one, and `key:` is how files say "nothing", so every null is
    /// written so (an explicit `null` then reads as an empty value would).
    fn empty(&mut self) {
        self.mark(Role::Value);
        self.newline();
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
mod tests;
