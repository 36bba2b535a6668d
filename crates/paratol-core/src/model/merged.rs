//! Loading a merged document (an `extends` chain, variant overrides) with the
//! loader every file goes through. The merged tree is written out as one YAML
//! text with a table of positions (`yaml::emit`); the loader parses and checks
//! that text as it would a file, and each located error is traced back: the
//! position gives the node, the node the file it was written in (then its
//! exact position there, `yaml::seek`) or the variant-table cell that set it.
//! Messages are the loader's own, so a value is judged the same wherever it is
//! written.

use std::path::{Path, PathBuf};

use super::extends::Doc;
use super::load;
use super::yaml::emit::{emit, Emitted, Role};
use super::yaml::seek::position;
use super::yaml::tree::{Origin, Seg};
use super::{Model, Tree};
use crate::error::{Error, Location, Result};

/// A cell of a variant table that set part of the document: where it is, for messages.
#[derive(Debug, Clone)]
pub struct CellRef {
    pub table: PathBuf,
    /// The cell's position in the table (1-based line and column).
    pub at: Location,
    pub header: String,
    pub design: String,
}

impl CellRef {
    /// An error of this cell: the table, line and column, the design and the column header.
    pub fn error(&self, message: impl std::fmt::Display) -> Error {
        Error::Sidecar {
            path: self.table.clone(),
            at: Some(self.at),
            message: format!(
                "design `{}`, column `{}`: {message}",
                self.design, self.header
            ),
        }
    }
}

/// Load `doc` (with `cells` the variant cells its `Origin::Cell`s index).
/// A single file with no overrides is read exactly as [`load::load`] reads it.
pub fn load_doc(doc: &Doc, cells: &[CellRef], robot: Option<&Path>) -> Result<Model> {
    let top = &doc.sources[0];
    if doc.sources.len() == 1 && cells.is_empty() {
        return load::load_text(&top.text, &top.path, robot);
    }
    let emitted = emit(&doc.root);
    let back = Trace {
        doc,
        cells,
        emitted: &emitted,
    };
    let text = &emitted.text;
    let file = load::parse(text, &top.path).map_err(|e| back.error(e))?;
    let urdf = robot_path(doc, cells, &emitted, robot, file.robot.as_deref())
        .map_err(|e| back.error(e))?;
    let tree = Tree::from_file(&urdf)?;
    load::resolve(file, text, &top.path, tree, urdf).map_err(|e| back.error(e))
}

/// The URDF of a merged document: `robot:` relative to the folder of the file
/// (or table) that wrote it; else the lookup beside the design file.
fn robot_path(
    doc: &Doc,
    cells: &[CellRef],
    emitted: &Emitted,
    robot: Option<&Path>,
    key: Option<&str>,
) -> Result<PathBuf> {
    let top = &doc.sources[0].path;
    let writer = match doc.root.get("robot").map(|n| n.origin) {
        Some(Origin::File(i)) => doc.sources[i].path.as_path(),
        Some(Origin::Cell(c)) => cells[c].table.as_path(),
        None => top.as_path(),
    };
    let dir = writer.parent().unwrap_or(Path::new(""));
    load::find_robot(&emitted.text, top, robot, key, dir)
}

/// The URDF a merged document names, for the input hash (no error location needed).
pub fn urdf_of(doc: &Doc, cells: &[CellRef]) -> Result<PathBuf> {
    let emitted = emit(&doc.root);
    let key = match doc.root.get("robot").map(|n| &n.value) {
        Some(super::yaml::tree::Value::Scalar(super::yaml::tree::Scalar::Str(s))) => {
            Some(s.as_str())
        }
        _ => None,
    };
    let back = Trace {
        doc,
        cells,
        emitted: &emitted,
    };
    robot_path(doc, cells, &emitted, None, key).map_err(|e| back.error(e))
}

/// Traces an error located in the emitted text back to where the value was written.
struct Trace<'a> {
    doc: &'a Doc,
    cells: &'a [CellRef],
    emitted: &'a Emitted,
}

impl Trace<'_> {
    fn error(&self, e: Error) -> Error {
        let top = &self.doc.sources[0].path;
        let Error::Sidecar { path, at, message } = e else {
            return e;
        };
        let Some(at) = at.filter(|_| path == *top) else {
            return Error::Sidecar { path, at, message };
        };
        let Some(token) = self.emitted.token_at(at.line, at.column) else {
            return Error::Sidecar {
                path,
                at: None,
                message,
            };
        };
        let path = self.emitted.path(token);
        let origin = self
            .doc
            .root
            .at(&path)
            .map_or(Origin::File(0), |n| n.origin);
        match origin {
            Origin::Cell(c) => self.cells[c].error(message),
            Origin::File(i) => {
                let source = &self.doc.sources[i];
                let mut written = where_written(&source.text, &path, token.role);
                // A name check locates the name's text, inside its quotes (every string
                // of the emitted text is quoted); do the same in the file.
                let inside = (at.line, at.column) == (token.line, token.column + 1);
                if let Some(w) = written.as_mut().filter(|_| inside) {
                    if matches!(char_at(&source.text, *w), Some('"' | '\'')) {
                        w.column += 1;
                    }
                }
                Error::Sidecar {
                    path: source.path.clone(),
                    at: written,
                    message,
                }
            }
        }
    }
}

/// The position of a node in its file; when the node is not there as such
/// (it cannot be, but a wrong position is worse than a near one), its key, then
/// its nearest written ancestor.
fn where_written(text: &str, path: &[Seg], role: Role) -> Option<Location> {
    (0..=path.len()).rev().find_map(|n| {
        let role = if n == path.len() { role } else { Role::Key };
        position(text, &path[..n], role)
    })
}

/// The character at a 1-based line and column of `text`.
fn char_at(text: &str, at: Location) -> Option<char> {
    let line = text.split('\n').nth(at.line.checked_sub(1)?)?;
    line.chars().nth(at.column.checked_sub(1)?)
}
