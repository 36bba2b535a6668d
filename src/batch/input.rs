//! The designs of a batch, in their stable order: design files as given on the command
//! line, then the rows of the variant table. Each arrives loaded (or with its load error,
//! which becomes its `input_error` row) with the bytes its input hash covers.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use super::shard::Shard;
use crate::model::digest::sha256_hex;

use crate::error::{Error, Result};
use crate::model::design::{DesignSpec, SharedInputs};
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
    /// Every byte the design's results depend on (the tolerance text as merged, the URDF):
    /// the input hash covers these. For a design outside the shard being run, only what
    /// identifies it in the batch id (see [`design_inputs_in`]).
    pub input: Vec<u8>,
    /// What identifies the design in the batch id, alike in every shard: its input's
    /// SHA-256 for a design file; for a table row, that of its base file's input hash and
    /// its override cells (so no shard merges the other shards' rows).
    pub identity: String,
    /// Where the model is loaded from, on first use.
    spec: Option<DesignSpec>,
    /// Boxed: a [`Model`] is large, and a table of 100 000 designs holds one slot each.
    model: OnceLock<Box<std::result::Result<Model, Error>>>,
    /// The command line's population choices and source sets, applied to the model when
    /// it is loaded ([`apply_request`]).
    request: Option<Box<Request>>,
}

/// What the command line asks of every design beyond its file: `--geometric-errors`,
/// `--draws`, `--seed` and the source sets, checked against each design's model.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    pub population: crate::model::PopulationOverride,
    pub sets: Vec<crate::problem::SourceSet>,
}

impl Request {
    /// The model with the command line's population choices, or the usage error of a
    /// combination that does not make sense (mode `worst` or `draws` with clearances
    /// only, `draws` without a number of robots, …), naming the design's file.
    fn apply(&self, mut m: Model) -> std::result::Result<Model, Error> {
        m.apply_population(&self.population);
        crate::analysis::worst::check_request(&m, &self.sets)?;
        super::population_run::check_request(&m, &self.sets)?;
        Ok(m)
    }
}

impl DesignInput {
    /// A design whose model (or load error) is already at hand.
    pub fn loaded(
        name: String,
        file: String,
        variant_row: Option<usize>,
        model: std::result::Result<Model, Error>,
        input: Vec<u8>,
    ) -> DesignInput {
        DesignInput {
            name,
            file,
            variant_row,
            identity: sha256_hex(&input),
            input,
            spec: None,
            model: OnceLock::from(Box::new(model)),
            request: None,
        }
    }

    /// The loaded model, or why it could not be loaded; loaded on first use, so a
    /// design `--resume` takes from its folder, or one of another shard, costs no load.
    pub fn model(&self) -> &std::result::Result<Model, Error> {
        self.model.get_or_init(|| {
            let model = match &self.spec {
                Some(spec) => spec.load(),
                None => Err(Error::Usage(format!("design `{}`: no input", self.name))),
            };
            Box::new(match &self.request {
                Some(r) => model.and_then(|m| r.apply(m)),
                None => model,
            })
        })
    }
}

/// The designs of `paratol batch FILES… [--variants TABLE]`, in batch order: the design
/// files (`extends:` chains merged), then the table's rows
/// ([`crate::model::design::design_specs`]). A problem of the command line (a table that
/// cannot be read, two designs of one name) is an error for the whole batch; a problem of
/// one design is that design's [`DesignInput::model`] error.
pub fn design_inputs(files: &[PathBuf], variants: Option<&Path>) -> Result<Vec<DesignInput>> {
    design_inputs_in(files, variants, Shard::WHOLE)
}

/// [`design_inputs`] for one shard: the table is read whole (linear in its size), but
/// only the shard's designs are merged and hashed (each base file is hashed once). A row
/// of another shard keeps only its name, place and [`DesignInput::identity`].
pub fn design_inputs_in(
    files: &[PathBuf],
    variants: Option<&Path>,
    shard: Shard,
) -> Result<Vec<DesignInput>> {
    let specs = crate::model::design::design_specs(files, variants)?;
    let mut bases: HashMap<PathBuf, String> = HashMap::new();
    let mut shared = SharedInputs::default();
    let inputs: Vec<DesignInput> = specs
        .into_iter()
        .enumerate()
        .map(|(i, mut spec)| {
            if spec.variant_row.is_none() {
                let mut d = from_spec_in(spec, &mut shared);
                d.identity = sha256_hex(&d.input);
                return d;
            }
            let base = bases
                .entry(spec.file.clone())
                .or_insert_with(|| base_hash(&spec.file))
                .clone();
            let mut id = format!("table row\nbase {base}\n").into_bytes();
            id.extend(spec.override_text());
            let identity = sha256_hex(&id);
            if shard.holds(i) {
                spec.share_base(&mut shared);
                let mut d = from_spec_in(spec, &mut shared);
                d.identity = identity;
                return d;
            }
            // Never loaded (another shard computes it): neither its input nor its spec is
            // kept.
            DesignInput {
                name: spec.name,
                file: spec.file.display().to_string(),
                variant_row: spec.variant_row,
                input: Vec::new(),
                identity,
                spec: None,
                model: OnceLock::new(),
                request: None,
            }
        })
        .collect();
    check_names(&inputs)?;
    Ok(inputs)
}

/// The input hash of a base file alone (or its error's text).
fn base_hash(file: &Path) -> String {
    let spec = DesignSpec::file(file.to_path_buf());
    spec.input_hash().unwrap_or_else(|e| e.to_string())
}

/// One design spec, loaded on first use; its input the spec's canonical input text (the
/// file's raw bytes when that cannot be built: the design is then an input error anyway).
pub fn from_spec(spec: DesignSpec) -> DesignInput {
    from_spec_in(spec, &mut SharedInputs::default())
}

/// [`from_spec`], the files it reads shared with the other designs of the run.
fn from_spec_in(spec: DesignSpec, shared: &mut SharedInputs) -> DesignInput {
    let input = spec.input_text_in(shared).unwrap_or_else(|_| {
        crate::model::text_input::read_bytes(&spec.file, crate::model::text_input::Input::Sidecar)
            .unwrap_or_default()
    });
    DesignInput {
        name: spec.name.clone(),
        file: spec.file.display().to_string(),
        variant_row: spec.variant_row,
        identity: sha256_hex(&input),
        input,
        spec: Some(spec),
        model: OnceLock::new(),
        request: None,
    }
}

/// The command line's request over every design: applied when each model is loaded (a
/// model loaded already is updated now), and part of each design's input and identity,
/// so its hash, `--resume` and the batch id tell runs with other choices apart.
pub fn apply_request(inputs: &mut [DesignInput], request: &Request) {
    let tag = format!("\n# command line: {:?}\n", request.population);
    for d in inputs {
        if let Some(slot) = d.model.get_mut() {
            let taken = std::mem::replace(slot.as_mut(), Err(Error::Usage(String::new())));
            **slot = taken.and_then(|m| request.apply(m));
        }
        // A row of another shard (no spec, no model) is never loaded: no request kept.
        if d.spec.is_some() || d.model.get().is_some() {
            d.request = Some(Box::new(request.clone()));
        }
        if !request.population.is_empty() {
            d.input.extend_from_slice(tag.as_bytes());
            d.identity = sha256_hex(format!("{}{tag}", d.identity).as_bytes());
        }
    }
}

/// Names that cannot be a design folder, or that collide with the batch's own files.
const RESERVED: [&str; 5] = crate::report::atomic::set::BATCH_FILES;

/// The check every design name passes, wherever it is read from (a file name, a table, a
/// shard's batch.json): a plain folder name ([`crate::model::design::check_name`]) that is
/// not one of the batch's own files.
pub fn check_name(name: &str) -> std::result::Result<(), String> {
    crate::model::design::check_name(name)?;
    if RESERVED.contains(&name) {
        return Err(format!(
            "the design name {} is one of the batch's own files ({})",
            crate::error::quoted(name),
            RESERVED.join(", ")
        ));
    }
    Ok(())
}

/// Every design name is a plain folder name and no two designs share one: checked before
/// any work, since each design's results go to `DIR/<name>/`.
pub fn check_names(inputs: &[DesignInput]) -> Result<()> {
    let mut seen: HashMap<&str, &DesignInput> = HashMap::with_capacity(inputs.len());
    for d in inputs {
        let n = d.name.as_str();
        if let Err(m) = check_name(n) {
            return Err(Error::Usage(format!("{}: {m}", place(d))));
        }
        if let Some(first) = seen.insert(n, d) {
            return Err(Error::Usage(format!(
                "two designs are named {} ({} and {}); each design needs its own name, \
                 its results go to DIR/<name>/",
                crate::error::quoted(n),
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
