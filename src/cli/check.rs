//! `paratol check`: structure, assembled initial pose, mobility (docs/design.md §7).

use std::path::Path;

use paratol::graph;
use paratol::kin::assemble_initial;
use paratol::kin::numeric_zero::ROUNDING;
use paratol::kin::{mobility, Data};
use paratol::model::{JointRole, Model};
use paratol::report::check::{check_report, CheckReport};
use paratol::report::error_report::ErrorReport;
use paratol::report::frames::{frames_report, FramePose, FramesReport};

use super::graph::{describe, path_text};
use super::Outcome;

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
                "{} (`check --frames` shows where the frames are)",
                paratol::report::check_assembly::not_closed(&model, &data, &init)
            ),
        }
        .into());
    }
    let mob = mobility(&model, &data);
    let report = check_report(
        &model,
        &g,
        &data,
        &init,
        &mob,
        started.elapsed().as_secs_f64(),
    );
    let ok = report.failures.is_empty();
    if frames.is_some() {
        return Ok(ok);
    }
    if as_json {
        out!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&model, &g, &report);
    }
    Ok(ok)
}

fn print_text(model: &Model, g: &graph::Graph, r: &CheckReport) {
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
        describe(model, g)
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
            path_text(model, &js).replace(" → ", ", ")
        );
    }
    let e = &r.error_sources;
    out!(
        "  error sources: {} geometric, {} clearance, {} flexibility (beams), {} elasticity, {} passive motions",
        e.geometric, e.clearance, e.flexibility, e.elasticity, e.passive
    );
    let p = &r.initial_pose;
    out!(
        "initial pose: assembled in {} iterations, closure residual {:.2e} m, {:.2e} rad",
        p.iterations,
        p.closure_residual_m,
        p.closure_residual_rad
    );
    for m in p
        .closure_mismatch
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
        p.dof,
        opt(p.mobility),
        opt(p.locked_mobility),
        p.redundant_rows,
        opt(p.idle_dof)
    );
    if let Some(n) = p.redundant_actuators.filter(|&n| n > 0) {
        out!(
            "  redundant actuation: {} actuators for {} platform degrees of freedom, {n} redundant \
             (every actuator is held, with its play, in every analysis)",
            r.actuated.len(),
            opt(p.mobility)
        );
    }
    if !p.idle_joints.is_empty() {
        out!(
            "  idle joints (move without moving the platform): {}",
            p.idle_joints.join(", ")
        );
    }
    for w in &r.warnings {
        out!("warning: {w}");
    }
    out!("checked in {:.3} s", r.elapsed_s);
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
            "  mismatch: o_b − o_a = ({:.6}, {:.6}, {:.6}) mm, distance {:.3e} m, orientations {:.3e} rad apart{}; \
             closure rows: {:.3e} m, {:.3e} rad",
            o[0], o[1], o[2], c.distance_m, c.angle_rad,
            if c.constrained { "" } else { " (not all constrained by this closure kind)" },
            c.residual_m, c.residual_rad
        );
    }
    for f in &r.frames {
        out!("{}", pose_line("frame", f));
    }
}
