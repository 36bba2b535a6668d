//! `paratol check`: structure, assembled initial pose, mobility (DESIGN §7).

use std::path::Path;

use anyhow::bail;
use serde_json::json;

use paratol::graph;
use paratol::kin::jacobian::closure_mismatches;
use paratol::kin::numeric_zero::ROUNDING;
use paratol::kin::{mobility, Assembly, Data};
use paratol::linear::{Layout, SourceKind};
use paratol::model::{JointRole, Model};
use paratol::sweep::assemble_initial;

use super::graph::{describe, path_text};
use super::Outcome;

fn names(model: &Model, joints: &[usize]) -> Vec<String> {
    joints
        .iter()
        .map(|&j| model.tree.joints[j].name.clone())
        .collect()
}

pub fn run(sidecar: &Path, robot: Option<&Path>, as_json: bool) -> Outcome {
    let started = std::time::Instant::now();
    let model = super::load(sidecar, robot)?;
    let g = graph::build(&model);
    let mut data = Data::new(&model);
    let init = assemble_initial(&model, &mut data);
    if !init.converged {
        bail!(
            "{}: {}",
            sidecar.display(),
            not_closed(&model, &data, &init)
        );
    }
    let mob = mobility(&model, &data);
    let layout = Layout::new(&model);
    let count = |k: SourceKind| {
        layout
            .vars
            .iter()
            .chain(&layout.geometric)
            .filter(|s| s.kind == k)
            .count()
    };
    let mismatch = closure_mismatches(&model, &data);
    let mut warnings = model.warnings.clone();
    warnings.extend(mob.warnings.iter().map(|w| w.describe(&model)));
    if mob.locked_mobility.is_some_and(|m| m > 0) {
        warnings.push(format!(
            "with the actuators locked the platform can still move ({} directions): the robot is not controllable here",
            mob.locked_mobility.unwrap_or(0)
        ));
    }
    if model.platform.is_none() {
        warnings
            .push("no `platform:` in the tolerance file: `analyze` and `export` need one".into());
    }
    let ok = mob.locked_mobility.is_none_or(|m| m == 0);
    if as_json {
        let closures: Vec<_> = model
            .closures
            .iter()
            .zip(&g.closures)
            .map(|(c, p)| {
                json!({
                    "name": c.name, "a": c.a.name, "b": c.b.name,
                    "type": format!("{:?}", c.kind).to_lowercase(),
                    "role": p.role.describe(&g),
                    "path_a": names(&model, &p.path_a), "path_b": names(&model, &p.path_b),
                })
            })
            .collect();
        let q: serde_json::Map<String, serde_json::Value> = model
            .tree
            .q_joint
            .iter()
            .enumerate()
            .map(|(i, &j)| (model.tree.joints[j].name.clone(), json!(init.q[i])))
            .collect();
        let out = json!({
            "robot": model.tree.name,
            "urdf": model.sources.urdf.display().to_string(),
            "sidecar": model.sources.sidecar.display().to_string(),
            "links": model.tree.links.iter().map(|l| l.name.clone()).collect::<Vec<_>>(),
            "joints": model.tree.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
            "actuated": names(&model, &model.joints_with(JointRole::Actuated)),
            "passive": names(&model, &model.joints_with(JointRole::Passive)),
            "compliant": names(&model, &model.joints_with(JointRole::Compliant)),
            "fixed": names(&model, &model.joints_with(JointRole::Fixed)),
            "legs": g.legs.iter().map(|l| json!({"name": l.name, "roots": names(&model, &l.roots)})).collect::<Vec<_>>(),
            "closures": closures,
            "platform": model.platform.as_ref().map(|p| p.name.clone()),
            "platform_path": names(&model, &g.platform_path),
            "error_sources": {
                "geometric": count(SourceKind::Geometric),
                "clearance": count(SourceKind::Clearance),
                "flexibility": count(SourceKind::Flexibility),
                "elasticity": count(SourceKind::Elasticity),
                "passive": count(SourceKind::Passive),
            },
            "initial_pose": {
                "closure_residual_m": init.residual_m,
                "closure_residual_rad": init.residual_rad,
                "iterations": init.iterations,
                "dof": mob.dof,
                "mobility": mob.mobility,
                "locked_mobility": mob.locked_mobility,
                "redundant_rows": mob.redundant_rows,
                "idle_dof": mob.idle_dof,
                "idle_joints": names(&model, &mob.idle_joints),
                "closure_mismatch": mismatch,
                "closure_tolerance": {"length_m": model.closure_tolerance.length, "angle_rad": model.closure_tolerance.angle},
                "characteristic_length_m": model.length,
                "q": q,
            },
            "warnings": warnings,
            "elapsed_s": started.elapsed().as_secs_f64(),
        });
        out!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(ok);
    }
    let t = &model.tree;
    out!("robot `{}` from {}", t.name, model.sources.urdf.display());
    out!(
        "  {} links, {} joints ({} moving), base `{}`",
        t.links.len(),
        t.joints.len(),
        t.n_q,
        t.links[model.base].name
    );
    out!(
        "{}",
        describe(&model, &g)
            .trim_end()
            .lines()
            .map(|l| format!("  {l}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    for (label, role) in [
        ("actuated", JointRole::Actuated),
        ("passive", JointRole::Passive),
        ("compliant", JointRole::Compliant),
        ("fixed", JointRole::Fixed),
    ] {
        let js = model.joints_with(role);
        out!(
            "  {label:<9} ({:>2}): {}",
            js.len(),
            path_text(&model, &js).replace(" → ", ", ")
        );
    }
    out!(
        "  error sources: {} geometric, {} clearance, {} flexibility (beams), {} elasticity, {} passive motions",
        count(SourceKind::Geometric),
        count(SourceKind::Clearance),
        count(SourceKind::Flexibility),
        count(SourceKind::Elasticity),
        count(SourceKind::Passive)
    );
    out!(
        "initial pose: assembled in {} iterations, closure residual {:.2e} m, {:.2e} rad",
        init.iterations,
        init.residual_m,
        init.residual_rad
    );
    for m in mismatch
        .iter()
        .filter(|m| m.residual_m > 0.0 || m.residual_rad > 0.0)
    {
        if m.residual_m > ROUNDING * model.length || m.residual_rad > ROUNDING {
            out!(
                "  closure `{}` meets within the closure tolerance: {:.2e} m, {:.2e} rad left (a measured error at the cut)",
                m.closure, m.residual_m, m.residual_rad
            );
        }
    }
    let opt = |v: Option<usize>| v.map_or("n/a".to_string(), |v| v.to_string());
    out!(
        "  dof {}, mobility {} (actuators free), {} (locked), redundant closure rows {}, idle motions {}",
        mob.dof,
        opt(mob.mobility),
        opt(mob.locked_mobility),
        mob.redundant_rows,
        opt(mob.idle_dof)
    );
    if !mob.idle_joints.is_empty() {
        out!(
            "  idle joints (move without moving the platform): {}",
            names(&model, &mob.idle_joints).join(", ")
        );
    }
    for w in &warnings {
        out!("warning: {w}");
    }
    out!("checked in {:.3} s", started.elapsed().as_secs_f64());
    Ok(ok)
}

/// Why the initial assembly failed: each closure above the tolerance, its residual, and
/// what to do about it.
fn not_closed(model: &Model, data: &Data, init: &Assembly) -> String {
    let t = &model.closure_tolerance;
    let open: Vec<String> = closure_mismatches(model, data)
        .iter()
        .filter(|m| !m.within_tolerance)
        .map(|m| {
            format!(
                "`{}` residual {:.3e} m, {:.3e} rad",
                m.closure, m.residual_m, m.residual_rad
            )
        })
        .collect();
    let small = init.residual_m <= 1e-3 * model.length && init.residual_rad <= 1e-3;
    let what = if small {
        format!(
            "the loops are as closed as this geometry allows: if the frames come from CAD, \
             set `closure_tolerance: {{length: {:.1e} m, angle: {:.1e} rad}}` or more \
             (now {:.1e} m, {:.1e} rad); otherwise correct the closure frames or offsets",
            (init.residual_m * 2.0).max(t.length),
            (init.residual_rad * 2.0).max(t.angle),
            t.length,
            t.angle
        )
    } else {
        "check the closure frames and offsets, or give `workspace: initial:` joint values \
         near an assembled pose"
            .to_string()
    };
    format!(
        "the closures do not meet at the initial configuration after {} iterations: {}; {what}",
        init.iterations,
        if open.is_empty() {
            "the actuators cannot reach their `workspace.initial` values".to_string()
        } else {
            open.join(", ")
        }
    )
}
