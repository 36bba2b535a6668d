//! `paratol graph`: legs, closures with their two paths, the platform path;
//! `--dot` for Graphviz.

use std::path::Path;

use paratol::graph::{self, Graph};
use paratol::model::Model;

use super::Outcome;

/// Joint names of a path, `a → b → c`, or `(none)`.
pub fn path_text(model: &Model, path: &[usize]) -> String {
    if path.is_empty() {
        return "(none)".into();
    }
    path.iter()
        .map(|&j| model.tree.joints[j].name.as_str())
        .collect::<Vec<_>>()
        .join(" → ")
}

/// The readable description of the legs and loops.
pub fn describe(model: &Model, g: &Graph) -> String {
    let mut out = String::new();
    for leg in &g.legs {
        out += &format!(
            "{}: starts with {}\n",
            leg.name,
            path_text(model, &leg.roots).replace(" → ", ", ")
        );
    }
    for (k, (c, p)) in model.closures.iter().zip(&g.closures).enumerate() {
        let kind = format!("{:?}", c.kind).to_lowercase();
        out += &format!(
            "loop {} `{}` ({kind}, {}): {} ↔ {}\n    path a: {}\n    path b: {}\n",
            k + 1,
            c.name,
            p.role.describe(g),
            c.a.name,
            c.b.name,
            path_text(model, &p.path_a),
            path_text(model, &p.path_b),
        );
        if !p.common.is_empty() {
            out += &format!("    shared: {}\n", path_text(model, &p.common));
        }
    }
    if let Some(p) = &model.platform {
        out += &format!(
            "platform `{}`: {}\n",
            p.name,
            path_text(model, &g.platform_path)
        );
    }
    for p in &model.extra_platforms {
        let path = graph::path_from_base(model, p.link);
        out += &format!("end effector `{}`: {}\n", p.name, path_text(model, &path));
    }
    out
}

pub fn run(sidecar: &Path, robot: Option<&Path>, dot: bool) -> Outcome {
    let model = super::load(sidecar, robot)?;
    let g = graph::build(&model);
    if dot {
        out!("{}", graph::dot::dot(&model, &g).trim_end_matches('\n'));
    } else {
        out!("{}", describe(&model, &g).trim_end_matches('\n'));
    }
    Ok(true)
}
