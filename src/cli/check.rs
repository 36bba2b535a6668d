//! `paratol check`: structure, assembled initial pose, mobility (DESIGN §7).

use std::path::Path;

use serde_json::json;

use paratol::graph;
use paratol::kin::{mobility, AssemblyOptions, Data};
use paratol::linear::{Layout, SourceKind};
use paratol::model::{JointRole, Model};
use paratol::report::error_report::ErrorReport;
use paratol::report::frames::{
    closure_frames, frames_report, ClosureFrames, FramePose, FramesReport,
};
use paratol::sweep::assemble_initial;

use super::graph::{describe, path_text};
use super::Outcome;

fn names(model: &Model, joints: &[usize]) -> Vec<String> {
    joints
        .iter()
        .map(|&j| model.tree.joints[j].name.clone())
        .collect()
}

/// `check`, and with `--json` one JSON object on stdout whatever happens: the
/// report, or `{"error", "file", "line", "column"}` when the input is bad (exit 2).
pub fn run(
    sidecar: &Path,
    robot: Option<&Path>,
    as_json: bool,
    frames: Option<&[String]>,
) -> Outcome {
    let result = check(sidecar, robot, as_json, frames);
    if let (Err(e), true) = (&result, as_json) {
        let message = e
            .chain()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(": ");
        let report = match e.downcast_ref::<paratol::Error>() {
            Some(err) => ErrorReport::from_error(err, message),
            None => ErrorReport::other(message, Some(sidecar.display().to_string())),
        };
        out!("{}", serde_json::to_string_pretty(&report)?);
    }
    result
}

/// The closures that do not meet after a failed assembly, worst first, as
/// "closure `name` (kind): residual d m, a rad" (at most five).
fn not_meeting(model: &Model, data: &Data) -> String {
    let tol = AssemblyOptions::default().tolerance;
    let mut c = closure_frames(model, data);
    c.retain(|c| c.distance_m > tol || (c.constrained && c.angle_rad > tol));
    c.sort_by(|x, y| {
        let worst = |c: &ClosureFrames| {
            c.distance_m
                .max(if c.constrained { c.angle_rad } else { 0.0 })
        };
        worst(y).total_cmp(&worst(x))
    });
    let shown: Vec<String> = c
        .iter()
        .take(5)
        .map(|c| {
            let angle = if c.constrained {
                format!(", {:.3e} rad", c.angle_rad)
            } else {
                String::new()
            };
            format!(
                "closure `{}` ({}): residual {:.3e} m{angle}",
                c.name, c.kind, c.distance_m
            )
        })
        .collect();
    let more = c.len().saturating_sub(5);
    let tail = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    format!("{}{tail}", shown.join("; "))
}

fn check(
    sidecar: &Path,
    robot: Option<&Path>,
    as_json: bool,
    frames: Option<&[String]>,
) -> Outcome {
    let started = std::time::Instant::now();
    let model = super::load(sidecar, robot)?;
    let g = graph::build(&model);
    let mut data = Data::new(&model);
    let init = assemble_initial(&model, &mut data);
    if let Some(names) = frames {
        let report = frames_report(&model, &data, names, init.converged)?;
        if as_json {
            out!("{}", serde_json::to_string_pretty(&report)?);
        } else {
            print_frames(&report);
        }
        if init.converged {
            return Ok(true);
        }
    }
    if !init.converged {
        return Err(paratol::Error::Assembly {
            path: sidecar.to_path_buf(),
            message: format!(
                "the closures do not meet at the initial configuration after {} iterations: {}; \
                 check the closure frames and offsets (`check --frames` shows where they are), \
                 or give `workspace: initial:` joint values near an assembled pose",
                init.iterations,
                not_meeting(&model, &data)
            ),
        }
        .into());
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
    let mut warnings = model.warnings.clone();
    if mob.locked_mobility.is_some_and(|m| m > 0) {
        warnings.push(format!(
            "with the actuators locked the platform can still move ({} directions): the robot is not controllable here",
            mob.locked_mobility.unwrap_or(0)
        ));
    }
    let idle_actuated: Vec<usize> = mob
        .idle_joints
        .iter()
        .copied()
        .filter(|&j| model.roles[j] == JointRole::Actuated)
        .collect();
    if !idle_actuated.is_empty() {
        warnings.push(format!(
            "actuated joint(s) {} idle: they move while every closure holds and the platform \
             stays still, so they drive nothing; a closure between the wrong frames, or a \
             missing one, leaves a leg open",
            names(&model, &idle_actuated)
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if model.platform.is_none() {
        warnings
            .push("no `platform:` in the tolerance file: `analyze` and `export` need one".into());
    }
    let ok = mob.locked_mobility.is_none_or(|m| m == 0) && idle_actuated.is_empty();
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
                "idle_actuated": names(&model, &idle_actuated),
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

fn pose_line(label: &str, f: &FramePose) -> String {
    let p = f.position_m.map(|v| v * 1e3);
    let r = f.rpy_rad;
    let m = f.rotation;
    format!(
        "  {label} `{}` (link `{}`): x {:.6} y {:.6} z {:.6} mm; roll {:.9} pitch {:.9} yaw {:.9} rad\n    \
         R = [[{:.9}, {:.9}, {:.9}], [{:.9}, {:.9}, {:.9}], [{:.9}, {:.9}, {:.9}]]",
        f.name, f.link, p[0], p[1], p[2], r[0], r[1], r[2],
        m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]
    )
}

/// The `--frames` text: base frame, mm and rad.
fn print_frames(r: &FramesReport) {
    if r.assembled {
        out!("frames at the assembled initial pose (base frame):");
    } else {
        out!("frames where the assembly solve stopped (the closures do NOT meet; base frame):");
    }
    if let Some(p) = &r.platform {
        out!("{}", pose_line("platform", p));
    }
    for c in &r.closures {
        out!("closure `{}` ({}):", c.name, c.kind);
        out!("{}", pose_line("a", &c.a));
        out!("{}", pose_line("b", &c.b));
        let o = c.offset_m.map(|v| v * 1e3);
        out!(
            "  mismatch: o_b − o_a = ({:.6}, {:.6}, {:.6}) mm, distance {:.3e} m, orientations {:.3e} rad apart{}",
            o[0], o[1], o[2], c.distance_m, c.angle_rad,
            if c.constrained { "" } else { " (not constrained by a point closure)" }
        );
    }
    for f in &r.frames {
        out!("{}", pose_line("frame", f));
    }
}
