//! Designs for a batch: tolerance files, and the rows of a variant table, each
//! a [`DesignSpec`] that loads into a [`Model`] and hashes its inputs.
//!
//! ```no_run
//! use std::path::{Path, PathBuf};
//! # fn main() -> paratol_core::Result<()> {
//! let files = [PathBuf::from("../../tolerances/irsbot2.yaml")];
//! let specs = paratol_core::model::design::design_specs(&files, Some(Path::new("variants.csv")))?;
//! for spec in &specs {
//!     // A bad row is that design's error only: report it and go on.
//!     match spec.load() {
//!         Ok(model) => println!("{}: {} joints, inputs {}", spec.name, model.tree.joints.len(), spec.input_hash()?),
//!         Err(e) => println!("{}: {e}", spec.name),
//!     }
//! }
//! # Ok(())
//! # }
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::extends::{self, Doc};
use super::merged::{self, CellRef};
use super::text_input::{read_text, Input};
use super::variants::{read_table, Table};
use super::yaml::tree::Origin;
use super::{var_path, Model};
use crate::error::{quoted, Error, Location, Result};

/// One design: a name (its folder in a batch), the tolerance file it is
/// read from and, for a variant-table row, the row's overrides.
#[derive(Debug, Clone)]
pub struct DesignSpec {
    /// Unique in a batch and usable as a folder name (see [`check_name`]).
    pub name: String,
    /// The design file, or the base file of a variant row.
    pub file: PathBuf,
    /// For a variant row: its line in the table (1-based; the header is line 1).
    pub variant_row: Option<usize>,
    variant: Option<Variant>,
    /// The base file's `extends` chain, merged, when read once for every row of a table
    /// ([`SharedInputs`]); None: read by this design itself.
    base: Option<Arc<Doc>>,
}

/// The files the designs of a batch are read from, each read once in a run: a variant
/// table's base file with its `extends` chain (merged once, each row's overrides then
/// applied to a copy) and the URDFs. So every design of the run sees the same bytes of a
/// file, and a table of 10 000 rows over one base parses that base once, not per row. A
/// file that cannot be read is not kept: each design then reads it itself and reports
/// its own error, as it would alone.
#[derive(Debug, Default)]
pub struct SharedInputs {
    chains: HashMap<PathBuf, Option<Arc<Doc>>>,
    urdfs: HashMap<PathBuf, Arc<[u8]>>,
}

impl SharedInputs {
    /// The merged chain of the base file `file`, read on first use.
    fn chain(&mut self, file: &Path) -> Option<Arc<Doc>> {
        self.chains
            .entry(file.to_path_buf())
            .or_insert_with(|| {
                let text = read_text(file, Input::Sidecar).ok()?;
                extends::read_chain(file, text).ok().map(Arc::new)
            })
            .clone()
    }

    /// The bytes of the URDF `path`, read on first use.
    fn urdf(&mut self, path: &Path) -> Result<Arc<[u8]>> {
        if let Some(bytes) = self.urdfs.get(path) {
            return Ok(bytes.clone());
        }
        let bytes: Arc<[u8]> = super::text_input::read_bytes(path, Input::Urdf)?.into();
        self.urdfs.insert(path.to_path_buf(), bytes.clone());
        Ok(bytes)
    }
}

/// What a variant row adds to its base file.
#[derive(Debug, Clone)]
struct Variant {
    table: PathBuf,
    /// Where the row starts (its `design` cell).
    at: Location,
    /// The non-empty cells of path columns, left to right: (header, text, position).
    cells: Vec<(String, String, Location)>,
    /// A problem of the row found while listing the designs (no base to use).
    problem: Option<String>,
}

/// The designs of a batch: the design files first (name = file stem), then the
/// rows of `variants` (each based on its `base` cell, relative to the table's
/// folder, or else on the single design file given).
///
/// Errors (for the whole batch, not one design): a table that cannot be read or
/// is not a well-formed table (see `variants`), a design name that is empty, not
/// usable as a folder name, or given twice, and a table without a `base`
/// column given with other than exactly one design file. Everything about a
/// row's values is that design's error, from [`DesignSpec::load`].
pub fn design_specs(files: &[PathBuf], variants: Option<&Path>) -> Result<Vec<DesignSpec>> {
    let mut specs: Vec<DesignSpec> = Vec::new();
    // Each name's place in `specs`: a table of 100 000 rows is checked in linear time.
    let mut names: HashMap<String, usize> = HashMap::new();
    for file in files {
        let name = file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        check_name(&name)
            .map_err(|m| Error::Usage(format!("design file `{}`: {m}", file.display())))?;
        if let Some(&other) = names.get(&name) {
            return Err(Error::Usage(format!(
                "two designs are named `{name}`: `{}` and `{}` (a design file's name is its stem); rename one",
                specs[other].file.display(),
                file.display()
            )));
        }
        names.insert(name.clone(), specs.len());
        specs.push(DesignSpec {
            name,
            file: file.clone(),
            variant_row: None,
            variant: None,
            base: None,
        });
    }
    if let Some(path) = variants {
        let table = read_table(path)?;
        rows(&table, files, &mut specs, &mut names)?;
    }
    Ok(specs)
}

/// The designs of a table's rows, appended to `specs`.
fn rows(
    table: &Table,
    files: &[PathBuf],
    specs: &mut Vec<DesignSpec>,
    names: &mut HashMap<String, usize>,
) -> Result<()> {
    let design = table.column("design").unwrap_or(0);
    let base = table.column("base");
    if base.is_none() && files.len() != 1 {
        return Err(Error::Usage(format!(
            "{}: the table has no `base` column, so its rows change the design file given with it; \
             give exactly one design file ({} given), or add a `base` column",
            table.path.display(),
            files.len()
        )));
    }
    let dir = table.path.parent().unwrap_or(Path::new(""));
    for row in &table.rows {
        let cell = &row.cells[design];
        let err = |m: String| Error::Sidecar {
            path: table.path.clone(),
            at: Some(cell.at),
            message: m,
        };
        check_name(&cell.text).map_err(|m| err(format!("design: {m}")))?;
        if let Some(other) = names.get(&cell.text).map(|&i| &specs[i]) {
            let first = match other.variant_row {
                Some(line) => format!("line {line}"),
                None => format!("the design file `{}`", other.file.display()),
            };
            return Err(err(format!(
                "design {} is already the name of {first}; names must be unique",
                quoted(&cell.text)
            )));
        }
        let (file, problem) = match base.map(|b| &row.cells[b].text).filter(|t| !t.is_empty()) {
            Some(b) => (dir.join(b), None),
            None if files.len() == 1 => (files[0].clone(), None),
            None => (
                PathBuf::new(),
                Some(format!(
                    "the `base` cell is empty and {} design files were given; name the base file",
                    files.len()
                )),
            ),
        };
        let cells = (0..table.headers.len())
            .filter(|&c| c != design && Some(c) != base && !row.cells[c].text.is_empty())
            .map(|c| {
                let cell = &row.cells[c];
                (table.headers[c].text.clone(), cell.text.clone(), cell.at)
            })
            .collect();
        names.insert(cell.text.clone(), specs.len());
        specs.push(DesignSpec {
            name: cell.text.clone(),
            file,
            variant_row: Some(row.line()),
            variant: Some(Variant {
                table: table.path.clone(),
                at: cell.at,
                cells,
                problem,
            }),
            base: None,
        });
    }
    Ok(())
}

/// Longest design name (bytes): a folder name, with room for the suffixes
/// the writers add (file systems allow 255).
pub const MAX_NAME_BYTES: usize = 200;

/// A design name must be a plain folder name: not empty, not `.`-led (no `.`,
/// `..` or hidden names, which the output writers use for their temporary
/// folders), no `/` or `\`, no control characters, at most [`MAX_NAME_BYTES`].
pub fn check_name(name: &str) -> std::result::Result<(), String> {
    let why = if name.is_empty() {
        "is empty"
    } else if name.starts_with('.') {
        "starts with `.` (`.`, `..` and hidden names are not design folders)"
    } else if name.contains(['/', '\\']) {
        "contains `/` or `\\`; it names a folder, not a path"
    } else if name.chars().any(char::is_control) {
        "contains a control character"
    } else if name.len() > MAX_NAME_BYTES {
        "is longer than 200 bytes"
    } else if name != name.trim() {
        "starts or ends with white space"
    } else {
        return Ok(());
    };
    Err(format!(
        "the design name {} {why}; a name must be usable as a folder name",
        quoted(name)
    ))
}

impl DesignSpec {
    /// The design of one tolerance file (named by its stem).
    pub fn file(file: PathBuf) -> DesignSpec {
        DesignSpec {
            name: file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            file,
            variant_row: None,
            variant: None,
            base: None,
        }
    }

    /// The row's override cells as `header = text` lines (empty for a design file).
    pub fn override_text(&self) -> Vec<u8> {
        let cells = self.variant.as_ref().map_or(&[][..], |v| &v.cells[..]);
        let mut out = Vec::new();
        for (header, text, _) in cells {
            out.extend(
                format!(
                    "{} = {}\n",
                    crate::model::yaml::emit::quote(header),
                    crate::model::yaml::emit::quote(text)
                )
                .as_bytes(),
            );
        }
        out
    }

    /// The model: `extends` chain merged, the row's overrides applied, read by the
    /// loader every command uses. Errors name the file and line a bad value was
    /// written in, or the table, line and column of a bad override.
    pub fn load(&self) -> Result<Model> {
        if self.variant.is_none() {
            return super::load(&self.file, None);
        }
        let (doc, cells) = self.document()?;
        merged::load_doc(&doc, &cells, None)
    }

    /// Canonical bytes of every input the results depend on: the URDF's bytes,
    /// the merged tolerance document in canonical form (keys sorted except the
    /// grid's axes, whose order is the grid's; comments, layout, quoting and
    /// the split between files do not count, any value does), and the row's
    /// override cells. Paths are not part of it: a design moved keeps its hash.
    pub fn input_text(&self) -> Result<Vec<u8>> {
        self.input_text_in(&mut SharedInputs::default())
    }

    /// A variant row's base chain taken from `shared` (read there once for every row of
    /// the table), for [`Self::input_text_in`] and [`Self::load`]; a design file, or a
    /// row whose base cannot be read, keeps reading its own.
    pub fn share_base(&mut self, shared: &mut SharedInputs) {
        let usable = self.variant.as_ref().is_some_and(|v| v.problem.is_none());
        if usable {
            self.base = shared.chain(&self.file);
        }
    }

    /// [`Self::input_text`], the URDF's bytes read once per run in `shared`.
    pub fn input_text_in(&self, shared: &mut SharedInputs) -> Result<Vec<u8>> {
        let (doc, cells) = self.document()?;
        let urdf_path = merged::urdf_of(&doc, &cells)?;
        let urdf = shared.urdf(&urdf_path)?;
        let tolerances = crate::model::yaml::emit::canonical(&doc.root);
        let mut out = b"paratol design inputs v1\n".to_vec();
        out.extend(format!("urdf {}\n", urdf.len()).as_bytes());
        out.extend_from_slice(&urdf);
        out.extend(format!("\ntolerances {}\n", tolerances.len()).as_bytes());
        out.extend(tolerances.as_bytes());
        let overrides = self.variant.as_ref().map_or(&[][..], |v| &v.cells[..]);
        out.extend(format!("overrides {}\n", overrides.len()).as_bytes());
        for (header, text, _) in overrides {
            let line = format!(
                "{} = {}\n",
                crate::model::yaml::emit::quote(header),
                crate::model::yaml::emit::quote(text)
            );
            out.extend(line.as_bytes());
        }
        Ok(out)
    }

    /// [`Self::input_text`] hashed: 64 hex digits of its SHA-256, the same on every
    /// platform and Rust version.
    pub fn input_hash(&self) -> Result<String> {
        Ok(super::digest::sha256_hex(&self.input_text()?))
    }

    /// The merged document with the row's overrides, and the cells they came from.
    fn document(&self) -> Result<(Doc, Vec<CellRef>)> {
        if let Some(p) = self.variant.as_ref().and_then(|v| v.problem.as_ref()) {
            return Err(self.row_error(p.clone()));
        }
        let mut doc = match &self.base {
            Some(base) => Doc::clone(base),
            None => self.own_chain()?,
        };
        let Some(v) = &self.variant else {
            return Ok((doc, Vec::new()));
        };
        let mut refs = Vec::new();
        for (header, text, at) in &v.cells {
            let cell = CellRef {
                table: v.table.clone(),
                at: *at,
                header: header.clone(),
                design: self.name.clone(),
            };
            let origin = Origin::Cell(refs.len());
            let path = var_path::parse(header).map_err(|m| cell.error(m))?;
            let value = crate::model::yaml::tree::parse(text, origin)
                .map_err(|e| cell.error(format!("{} is not a value: {e}", quoted(text))))?;
            var_path::apply(&mut doc.root, &path, &value, origin).map_err(|m| cell.error(m))?;
            refs.push(cell);
        }
        Ok((doc, refs))
    }

    /// The design's file (a row's base) and its `extends` chain, read and merged.
    fn own_chain(&self) -> Result<Doc> {
        let text = match read_text(&self.file, Input::Sidecar) {
            Ok(t) => t,
            Err(Error::Io { source, .. }) if self.variant.is_some() => {
                return Err(self.row_error(format!(
                    "cannot read the base file `{}`: {source}",
                    self.file.display()
                )))
            }
            Err(e) => return Err(e),
        };
        extends::read_chain(&self.file, text)
    }

    fn row_error(&self, message: String) -> Error {
        let v = self.variant.as_ref();
        Error::Sidecar {
            path: v.map_or_else(|| self.file.clone(), |v| v.table.clone()),
            at: v.map(|v| v.at),
            message: format!("design `{}`: {message}", self.name),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_must_be_folder_names() {
        for bad in ["", ".", "..", ".hidden", "a/b", "a\\b", "a\u{7}b", " a"] {
            assert!(check_name(bad).is_err(), "{bad:?}");
        }
        assert!(check_name("bearing P4 × flexure-2").is_ok());
    }
}
