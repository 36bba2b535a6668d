//! The designs of a batch, in their stable order: design files as given on the command
//! line, then the rows of the variant table. Each arrives loaded (or with its load error,
//! which becomes its `input_error` row) with the bytes its input hash covers.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::model::design::DesignSpec;
use crate::model::Model;

/// One design of a batch.
#[derive(Debug)]
pub struct DesignInput {
    /// The design's name: its folder `DIR/<name>/` and the `design` column.
    pub name: String,
    /// The design file, or the variant table's base file, as given on the command line.
    pub file: String,
    /// The row's line in the variant table, 1-based, the header being line 1 (None for
    /// a design file).
    pub variant_row: Option<usize>,
    /// The loaded model, or why it could not be loaded.
    pub model: std::result::Result<Model, Error>,
    /// Every byte the design's results depend on (the tolerance text as merged, the URDF):
    /// the input hash covers these.
    pub input: Vec<u8>,
}

/// The designs of `paratol batch FILES… [--variants TABLE]`, in batch order: the design
/// files (`extends:` chains merged), then the table's rows
/// ([`crate::model::design::design_specs`]). A problem of the command line (a table that
/// cannot be read, two designs of one name) is an error for the whole batch; a problem of
/// one design is that design's [`DesignInput::model`] error.
pub fn design_inputs(files: &[PathBuf], variants: Option<&Path>) -> Result<Vec<DesignInput>> {
    let specs = crate::model::design::design_specs(files, variants)?;
    let inputs: Vec<DesignInput> = specs.iter().map(from_spec).collect();
    check_names(&inputs)?;
    Ok(inputs)
}

/// One design spec loaded; its input the spec's canonical input text (the file's raw
/// bytes when that cannot be built: the design is then an input error anyway).
pub fn from_spec(spec: &DesignSpec) -> DesignInput {
    let model = spec.load();
    let input = spec
        .input_text()
        .unwrap_or_else(|_| std::fs::read(&spec.file).unwrap_or_default());
    DesignInput {
        name: spec.name.clone(),
        file: spec.file.display().to_string(),
        variant_row: spec.variant_row,
        model,
        input,
    }
}

/// The command line's `--geometric-errors` / `--draws` / `--seed` over every loaded
/// design; the choices join each design's input, so its hash (and `--resume`) tells them
/// apart.
pub fn apply_population(inputs: &mut [DesignInput], o: &crate::model::PopulationOverride) {
    if o.is_empty() {
        return;
    }
    for d in inputs {
        if let Ok(m) = &mut d.model {
            m.apply_population(o);
            d.input
                .extend_from_slice(format!("\n# command line: {o:?}\n").as_bytes());
        }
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
        Some(r) => format!("{}, table line {r}", d.file),
        None => d.file.clone(),
    }
}
