//! `--at x=-100mm,z=-500mm`: a pose given by the grid's coordinates, with units (parsed by
//! the library, [`paratol::sweep::at::parse_at`]).

use paratol::kin::Prescribed;
use paratol::model::Model;

/// Parse `--at` against the model's workspace axes (every axis must be given once).
pub fn parse_at(model: &Model, text: &str) -> anyhow::Result<(Vec<f64>, Vec<Prescribed>)> {
    Ok(paratol::sweep::at::parse_at(model, text)?)
}
