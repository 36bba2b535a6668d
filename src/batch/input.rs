//! The designs of a batch, in their stable order: design files as given on the command
//! line, then the rows of the variant table. Each arrives loaded (or with its load error,
//! which becomes its `input_error` row) with the bytes its input hash covers.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::model::Model;

/// One design of a batch.
#[derive(Debug)]
pub struct DesignInput {
    /// The design's name: its folder `DIR/<name>/` and the `design` column.
    pub name: String,
    /// The design file, or the variant table's base file, as given on the command line.
    pub file: String,
    /// 1-based data row of the variant table (None for a design file).
    pub variant_row: Option<usize>,
    /// The loaded model, or why it could not be loaded.
    pub model: std::result::Result<Model, Error>,
    /// Every byte the design's results depend on (the tolerance text as merged, the URDF):
    /// the input hash covers these.
    pub input: Vec<u8>,
}

/// The designs of `paratol batch FILES… [--variants TABLE]`, in batch order.
///
/// The one place where design files become [`DesignInput`]s: plain tolerance files,
/// each loaded by [`crate::model::load()`] with its own robot. Variant tables need the
/// design specs of `model::design`; until they are wired here a table is a usage error.
pub fn design_inputs(files: &[PathBuf], variants: Option<&Path>) -> Result<Vec<DesignInput>> {
    if let Some(table) = variants {
        return Err(Error::Usage(format!(
            "{}: variant tables are not supported by this build of paratol batch",
            table.display()
        )));
    }
    let inputs: Vec<DesignInput> = files.iter().map(|f| plain_design(f)).collect();
    check_names(&inputs)?;
    Ok(inputs)
}

/// A design file as it is: named by its file stem, its input the file's bytes and its
/// robot's (both length-prefixed, so the pair is unambiguous).
pub fn plain_design(file: &Path) -> DesignInput {
    let name = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let model = crate::model::load(file, None);
    let mut input = Vec::new();
    let mut part = |label: &str, bytes: &[u8]| {
        input.extend_from_slice(label.as_bytes());
        input.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        input.extend_from_slice(bytes);
    };
    part("sidecar", &std::fs::read(file).unwrap_or_default());
    if let Ok(m) = &model {
        part("urdf", &std::fs::read(&m.sources.urdf).unwrap_or_default());
    }
    DesignInput {
        name,
        file: file.display().to_string(),
        variant_row: None,
        model,
        input,
    }
}

/// Names that cannot be a design folder, or that collide with the batch's own files.
const RESERVED: [&str; 5] = [
    "batch.csv",
    "batch.json",
    "timings.csv",
    "report.html",
    "report.md",
];

/// Every design name is a plain folder name and no two designs share one: checked before
/// any work, since each design's results go to `DIR/<name>/`.
pub fn check_names(inputs: &[DesignInput]) -> Result<()> {
    let mut seen: std::collections::HashMap<&str, &DesignInput> = Default::default();
    for d in inputs {
        let n = d.name.as_str();
        let bad = n.is_empty()
            || n.starts_with('.')
            || n.contains(['/', '\\', '\0'])
            || RESERVED.contains(&n);
        if bad {
            return Err(Error::Usage(format!(
                "{}: the design name {} cannot name its output folder (it must be a plain \
                 folder name, not starting with `.`, and not one of {})",
                place(d),
                crate::error::quoted(n),
                RESERVED.join(", ")
            )));
        }
        if let Some(first) = seen.insert(n, d) {
            return Err(Error::Usage(format!(
                "two designs are named `{n}` ({} and {}); each design needs its own name, \
                 its results go to DIR/{n}/",
                place(first),
                place(d)
            )));
        }
    }
    Ok(())
}

/// `file` or `file, row N`, for messages.
pub fn place(d: &DesignInput) -> String {
    match d.variant_row {
        Some(r) => format!("{}, row {r}", d.file),
        None => d.file.clone(),
    }
}
