//! `paratol export`: one pose's conic problem as JSON on stdout (docs/design.md §7),
//! so anyone can re-solve it with another solver.

use std::path::Path;

use anyhow::{bail, Context};

use paratol::analysis::parts::{assembly_margin, elastic_state, ElasticState, PoseSettings};
use paratol::kin::Data;
use paratol::kin::{assemble_at, assemble_initial};
use paratol::linear::{linear_model, Layout};
use paratol::problem::{self, ErrorPart, SourceSet};

use super::{coords::parse_at, Outcome, ProblemKind, Sources};

/// Which pose and which end effector to export.
pub struct Request<'a> {
    /// `--at`; None: the initial pose of the file's `workspace.initial`.
    pub at: Option<&'a str>,
    /// `--effector`: needed for an error problem when `platform:` names several frames.
    pub effector: Option<&'a str>,
}

pub fn run(
    sidecar: &Path,
    robot: Option<&Path>,
    request: Request,
    kind: ProblemKind,
    sources: Sources,
) -> Outcome {
    let model = super::load(sidecar, robot)?;
    if model.platform.is_none() && matches!(kind, ProblemKind::Orientation | ProblemKind::Position)
    {
        bail!(
            "{}: no `platform:` in the tolerance file; add the frame whose pose error is reported",
            sidecar.display()
        );
    }
    let sources = match sources {
        Sources::All => SourceSet::All,
        Sources::Clearances => SourceSet::Clearances,
        Sources::Both => {
            bail!("export prints one problem: use --sources all or --sources clearances")
        }
    };
    let effector = effector(&model, sidecar, request.effector, kind)?;
    let mut data = Data::new(&model);
    let (a, pose) = match request.at {
        Some(at) => {
            let (_, prescribed) = parse_at(&model, at)?;
            (
                assemble_at(&model, &mut data, &prescribed),
                format!("--at {at}"),
            )
        }
        None => (
            assemble_initial(&model, &mut data),
            "the initial pose".to_string(),
        ),
    };
    if !a.converged {
        bail!(
            "{pose}: the pose is unreachable (closure residual {:.3e} m, {:.3e} rad)",
            a.residual_m,
            a.residual_rad
        );
    }
    // The pose of the assembly (assemble_initial leaves `data` where its solve stopped).
    paratol::kin::forward_kinematics(&model, &mut data, &a.q);
    let layout = Layout::new(&model);
    let lin = linear_model(&model, &data, &layout);
    let lin = match lin.effectors() {
        1 => lin,
        _ => lin.at_effector(effector),
    };
    let json = match kind {
        ProblemKind::Assembly => {
            serde_json::to_value(problem::assembly(&model, &layout, &lin, sources).problem)?
        }
        ProblemKind::Energy => {
            serde_json::to_value(problem::energy(&model, &layout, &lin, sources).problem)?
        }
        ProblemKind::Orientation | ProblemKind::Position => {
            let settings = PoseSettings::new(sources);
            let margin = assembly_margin(&model, &layout, &lin, &settings)?;
            let state = if margin.assembles() {
                ElasticState::rigid(&layout, lin.closure.nrows())
            } else {
                elastic_state(&model, &layout, &lin, &settings)?
            };
            let part = if kind == ProblemKind::Orientation {
                ErrorPart::Orientation
            } else {
                ErrorPart::Position
            };
            let me = problem::max_error(&model, &layout, &lin, sources, part, state.held.as_ref());
            let mut v = serde_json::to_value(&me.problem)?;
            v["symmetric"] = serde_json::json!(me.symmetric);
            // What is not a variable: the held state (outside the assembly zone) and the
            // passive motions the closures fix, so a re-solve can be read back.
            let held: serde_json::Map<String, serde_json::Value> = me
                .held_values()
                .into_iter()
                .map(|(k, x)| (k, serde_json::json!(x)))
                .collect();
            v["held"] = serde_json::Value::Object(held);
            // The proven bound on ½(δe − δe_exact)ᵀK(δe − δe_exact) of that state, J.
            if let Some(h) = &state.held {
                v["energy_state_error_J"] = serde_json::json!(h.state_error);
            }
            v["eliminated_passive"] = serde_json::json!(me.eliminated());
            v
        }
    };
    out!(
        "{}",
        serde_json::to_string(&json).context("cannot print the problem")?
    );
    Ok(true)
}

/// The end effector an error problem is taken at: the only one, or `--effector`'s (an
/// index of `Model::platforms`). Several frames and no `--effector` is a usage error.
fn effector(
    model: &paratol::model::Model,
    sidecar: &Path,
    name: Option<&str>,
    kind: ProblemKind,
) -> anyhow::Result<usize> {
    let names: Vec<&str> = model.platforms().iter().map(|p| p.name.as_str()).collect();
    let error_problem = matches!(kind, ProblemKind::Orientation | ProblemKind::Position);
    match name {
        Some(n) => names.iter().position(|p| *p == n).with_context(|| {
            format!(
                "--effector {n}: not an end effector of {} (its `platform:` names {})",
                sidecar.display(),
                names.join(", ")
            )
        }),
        None if error_problem && names.len() > 1 => bail!(
            "{}: `platform:` names {} end effectors ({}); choose the one whose problem is \
             printed with --effector NAME",
            sidecar.display(),
            names.len(),
            names.join(", ")
        ),
        None => Ok(0),
    }
}
