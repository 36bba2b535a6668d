//! The text of the starter tolerance file. Lengths in mm, small lengths in µm,
//! angles in rad (mrad for tolerances); every name double-quoted so that any
//! URDF name is valid YAML. Templates are comments; the live keys are exactly
//! what `check` needs, so the file loads as written.

use std::fmt::Write as _;

use super::detect::{Detection, KindHint};
use super::{PlatformReason, Proposal, ProposedClosure};
use crate::kin::assemble::rpy;
use crate::model::{ClosureKind, JointKind, JointRole, PlatformCoord};

/// A YAML double-quoted scalar (JSON strings are valid YAML).
fn q(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| format!("\"{s}\""))
}

/// `v` with at most `decimals` decimals, trailing zeros dropped, no `-0`.
pub fn num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// 1, 2 or 5 times a power of ten, nearest `x` (> 0).
fn nice(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    let k = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    k * p
}

fn kind_name(k: ClosureKind) -> &'static str {
    k.name()
}

fn why(c: &ProposedClosure) -> String {
    let found = match &c.candidate.detection {
        Detection::Gepetto => "Gepetto name pair `closedloop…A/B`".to_string(),
        Detection::Closing => "onshape-to-robot/placo name pair `closing_<name>_1/_2`".into(),
        Detection::Constraint { name, line } => {
            format!("URDF+ <constraint name=\"{name}\"> on line {line}")
        }
        Detection::Asked { distance } => format!(
            "asked for with --close ({} mm apart at q = 0: the assembly closes it)",
            num(distance * 1e3, 3)
        ),
        Detection::Gazebo { name, line } => {
            format!("SDF <joint name=\"{name}\"> in a <gazebo> block, line {line}")
        }
        Detection::Coincident { distance, angle } => format!(
            "leaf frames {} um apart at q = 0, orientations {} mrad apart",
            num(distance * 1e6, 3),
            num(angle * 1e3, 3)
        ),
    };
    let kind = match (c.candidate.hint, c.kind) {
        (KindHint::Point, _) => "point: the convention constrains the origins only",
        (KindHint::Weld, _) => "weld: the convention or the geometry says the frames coincide",
        (KindHint::Either, ClosureKind::Weld) => {
            "weld: the frames can coincide in orientation too and welding removes no motion of the platform (or of the links)"
        }
        (KindHint::Either, _) => {
            "point: a weld would not assemble or would remove a platform motion"
        }
        (KindHint::Given(_), k) => match k {
            ClosureKind::Revolute => "a revolute cut: the SDF type is `revolute`",
            ClosureKind::Point => "a point: the SDF type is `ball`",
            ClosureKind::Prismatic => "a prismatic cut: the SDF type is `prismatic`",
            _ => "a weld: the SDF type is `fixed`",
        },
    };
    format!("{found}; {kind}")
}

fn header(out: &mut String, p: &Proposal, urdf_name: &str) {
    let m = &p.mobility;
    let opt = |v: Option<usize>| v.map_or("n/a".into(), |v| v.to_string());
    let _ = writeln!(
        out,
        "# Tolerance file written by `paratol init` from {urdf_name} (robot `{}`).",
        p.robot
    );
    let _ = writeln!(
        out,
        "# A starting point: every choice below is a proposal to review. Units: SI unless written."
    );
    if p.converged {
        let _ = writeln!(out, "# Initial pose: the loops close from q = 0 in {} iterations (residual {:.1e} m, {:.1e} rad).", p.iterations, p.residual_m, p.residual_rad);
    } else {
        let _ = writeln!(
            out,
            "# WARNING: the loops do not close from q = 0 (residual {:.3e} m, {:.3e} rad): fix the",
            p.residual_m, p.residual_rad
        );
        let _ = writeln!(
            out,
            "# closures below or give workspace.initial joint values near an assembled pose."
        );
    }
    let _ = writeln!(
        out,
        "# Mobility there: dof {} (joint motions that keep every closure), platform mobility {}",
        m.dof,
        opt(m.mobility)
    );
    let _ = writeln!(out, "# with the actuators free, {} with the proposed actuators locked; {} idle motions, {} redundant closure rows.", opt(m.locked_mobility), opt(m.idle_dof), m.redundant_rows);
    let _ = writeln!(
        out,
        "# Characteristic length {} mm (the span of the frames at the initial pose below, as `check` reports it).",
        num(p.length * 1e3, 3)
    );
    for w in &p.warnings {
        let _ = writeln!(out, "# warning: {w}");
    }
}

/// The leaf frames that nearly meet, as comments with the `--close` that closes each.
fn near_misses(out: &mut String, p: &Proposal) {
    if p.near_misses.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "# Leaf frames that could close a loop but are apart at q = 0, nearest first; to close"
    );
    let _ = writeln!(
        out,
        "# one, run `paratol init` again with `--close A~B` (the assembly brings them together):"
    );
    for (a, b, d) in &p.near_misses {
        let _ = writeln!(out, "#   --close {a}~{b}   ({} mm apart)", num(d * 1e3, 3));
    }
}

fn closures(out: &mut String, p: &Proposal) {
    near_misses(out, p);
    if p.closures.is_empty() {
        let _ = writeln!(out, "# No closure found: no `closedloop…A/B` or `closing_…_1/_2` names, no URDF+ <constraint>,");
        let _ = writeln!(
            out,
            "# no two leaf frames at the same place at q = 0. Add the loop cuts by hand, e.g."
        );
        let _ = writeln!(out, "#   - {{a: LINK_OR_JOINT, b: LINK_OR_JOINT, type: point, offset_a: {{xyz: [0 mm, 0 mm, 0 mm]}}}}");
        let _ = writeln!(out, "closures: []");
        return;
    }
    let _ = writeln!(out, "closures:");
    for c in &p.closures {
        let _ = writeln!(out, "  # {}", why(c));
        if let Detection::Gazebo { name, .. } = &c.candidate.detection {
            let _ = writeln!(out, "  - {{gazebo: {}}}", q(name));
            continue;
        }
        let mut line = format!(
            "  - {{a: {}, b: {}, type: {}",
            q(&c.candidate.a),
            q(&c.candidate.b),
            kind_name(c.kind)
        );
        for (key, off) in [
            ("offset_a", &c.candidate.offset_a),
            ("offset_b", &c.candidate.offset_b),
        ] {
            if *off != nalgebra::Isometry3::identity() {
                let t = off.translation.vector * 1e3;
                let r = rpy(&off.rotation);
                let _ = write!(
                    line,
                    ", {key}: {{xyz: [{} mm, {} mm, {} mm], rpy: [{} rad, {} rad, {} rad]}}",
                    num(t.x, 6),
                    num(t.y, 6),
                    num(t.z, 6),
                    num(r.x, 12),
                    num(r.y, 12),
                    num(r.z, 12)
                );
            }
        }
        let _ = writeln!(out, "{line}}}");
    }
}

fn platform_and_actuators(out: &mut String, p: &Proposal) {
    let tree = &p.model.tree;
    match &p.platform {
        Some((l, reason)) => {
            let why = match reason {
                PlatformReason::Named => "its name reads as an end effector".to_string(),
                PlatformReason::ClosureTarget(n) => format!("the rigid body where {n} closure frames meet"),
                PlatformReason::DeepestLeaf => "the leaf link farthest from the base (no link is named like a platform and no body carries two closure frames)".into(),
            };
            let _ = writeln!(
                out,
                "# platform: {why}; name the frame whose pose error matters."
            );
            let _ = writeln!(out, "platform: {}", q(&tree.links[*l].name));
        }
        None => {
            let _ = writeln!(
                out,
                "# platform: no moving link found; add `platform: LINK` before `analyze`."
            );
        }
    }
    let _ = writeln!(out, "# actuated: joints named as motors first, then those nearest the root, whose locking lowers the platform mobility, until it is 0.");
    let names: Vec<String> = p
        .actuated
        .iter()
        .map(|&j| q(&tree.joints[j].name))
        .collect();
    let _ = writeln!(out, "actuated: [{}]", names.join(", "));
}

fn joints(out: &mut String, p: &Proposal) {
    let tree = &p.model.tree;
    let moving: Vec<usize> = tree.q_joint.clone();
    if moving.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "\n# Every moving joint, with templates: uncomment and set the values of your design."
    );
    let _ = writeln!(
        out,
        "# clearance and stiffness: axial = along the joint axis, radial = across it;"
    );
    let _ = writeln!(out, "# geometric_error: a screw [RX RY RZ TX TY TZ] in the URDF joint frame (or {{min: [..], max: [..]}}).");
    let _ = writeln!(out, "joints:");
    for j in moving {
        let joint = &tree.joints[j];
        let kind = match joint.kind {
            JointKind::Revolute => "revolute, values in rad",
            JointKind::Continuous => "continuous, values in rad",
            JointKind::Prismatic => "prismatic, values in m",
            JointKind::Fixed => "fixed",
        };
        let role = if p.model.roles[j] == JointRole::Actuated {
            "actuated"
        } else {
            "passive"
        };
        let _ = writeln!(out, "  {}:  # {kind}, {role}", q(&joint.name));
        let _ = writeln!(out, "    compliant: false");
        let _ = writeln!(out, "    # clearance: {{radial_rotation: 0 mrad, axial_rotation: 0 mrad, radial_translation: 0 um, axial_translation: 0 um}}");
        let _ = writeln!(out, "    # stiffness: {{radial_rotation: 1e5 N*m/rad, axial_rotation: 1e5 N*m/rad, radial_translation: 1e8 N/m, axial_translation: 1e8 N/m}}");
        let _ = writeln!(
            out,
            "    # geometric_error: [0 mrad, 0 mrad, 0 mrad, 0 um, 0 um, 0 um]"
        );
    }
}

/// Most poses of the grid `init` writes: every analysis visits each, so a starter file
/// must run in seconds.
pub const MAX_POSES: usize = 100;

/// Values per prescribed axis: 5 (−h, −h/2, 0, h/2, h) while the grid stays within
/// [`MAX_POSES`], else 3 (−h, 0, h), else 1 (the initial value), the first axes kept
/// widest; the product is at most [`MAX_POSES`].
pub fn axis_counts(axes: usize) -> Vec<usize> {
    let mut counts = vec![1usize; axes];
    for target in [3, 5] {
        for i in 0..axes {
            let mut trial = counts.clone();
            trial[i] = target;
            if trial.iter().product::<usize>() <= MAX_POSES {
                counts = trial;
            }
        }
    }
    counts
}

fn workspace(out: &mut String, p: &Proposal) {
    let tree = &p.model.tree;
    let _ = writeln!(out, "\nworkspace:");
    if let (Some(t), false) = (&p.platform_pose, p.prescribe.is_empty()) {
        let o = t.translation.vector * 1e3;
        let a = rpy(&t.rotation);
        let counts = axis_counts(p.prescribe.len());
        let poses: usize = counts.iter().product();
        let sizes: Vec<String> = counts.iter().map(|c| c.to_string()).collect();
        let _ = writeln!(out, "  # platform at the initial pose: x {} mm, y {} mm, z {} mm, roll {} rad, pitch {} rad, yaw {} rad",
            num(o.x, 3), num(o.y, 3), num(o.z, 3), num(a.x, 6), num(a.y, 6), num(a.z, 6));
        let _ = writeln!(out, "  # a grid of ±5% of the characteristic length (±50 mrad) around it, in the directions it can move:");
        let _ = writeln!(out, "  # {poses} poses ({}; at most {MAX_POSES} by default, axes left at one value are fixed at the", sizes.join(" × "));
        let _ = writeln!(
            out,
            "  # initial pose). Widen the ranges or refine the steps once a first run is checked."
        );
        let _ = writeln!(out, "  prescribe:");
        let h = nice(0.05 * p.length * 1e3);
        for (c, &count) in p.prescribe.iter().zip(&counts) {
            let idx = PlatformCoord::ALL.iter().position(|x| x == c).unwrap_or(0);
            let (centre, half, unit) = if c.is_angle() {
                (a[idx - 3] * 1e3, 50.0, "mrad")
            } else {
                (o[idx], h, "mm")
            };
            let centre = (centre * 1e3).round() / 1e3;
            let _ = match count {
                1 => writeln!(out, "    {}: {} {unit}", c.name(), num(centre, 6)),
                n => writeln!(
                    out,
                    "    {}: {{from: {} {unit}, to: {} {unit}, step: {} {unit}}}",
                    c.name(),
                    num(centre - half, 6),
                    num(centre + half, 6),
                    num(2.0 * half / (n - 1) as f64, 6)
                ),
            };
        }
    }
    // Values to the closure tolerance's resolution (the precision at which the loops are
    // closed; below it a value is the solve's noise), zeros left out: an initial value only
    // selects the assembly mode, the loops are closed again from it.
    let tol = p.model.closure_tolerance;
    let initial: Vec<String> = tree
        .q_joint
        .iter()
        .enumerate()
        .filter_map(|(i, &j)| {
            let v = p.q[i];
            let name = q(&tree.joints[j].name);
            let rotational = tree.joints[j].kind.is_rotational();
            let digits = decimals(&tol, rotational);
            if rotational {
                let s = num(v, digits);
                (s != "0").then(|| format!("{name}: {s} rad"))
            } else {
                let s = num(v * 1e3, digits);
                (s != "0").then(|| format!("{name}: {s} mm"))
            }
        })
        .collect();
    let _ = writeln!(
        out,
        "  # the assembled initial configuration, to the closure tolerance ({} um, {} urad; joints",
        num(tol.length * 1e6, 3),
        num(tol.angle * 1e6, 3)
    );
    let _ = writeln!(out, "  # at 0 omitted): selects the assembly mode");
    let _ = writeln!(out, "  initial: {{{}}}", initial.join(", "));
}

/// Decimals of an `initial:` value: the resolution of the closure tolerance `tol`, in rad
/// for a rotation, in mm for a slide.
fn decimals(tol: &crate::model::ClosureTolerance, rotational: bool) -> usize {
    let step = if rotational {
        tol.angle
    } else {
        tol.length * 1e3
    };
    (-step.log10()).ceil().max(0.0) as usize
}

/// The joint value `v` (rad, or m for a slide) as `check` loads it back from the written
/// `initial:` (rounded to the closure tolerance's decimals in the file's unit): `init`
/// measures the robot at these values, so its characteristic length is the one `check`
/// computes.
pub fn as_written(tol: &crate::model::ClosureTolerance, rotational: bool, v: f64) -> f64 {
    let d = decimals(tol, rotational);
    if rotational {
        format!("{v:.d$}").parse().unwrap_or(v)
    } else {
        format!("{:.d$}", v * 1e3)
            .parse::<f64>()
            .map_or(v, |mm| mm * 1e-3)
    }
}

/// The whole file. `robot` is the URDF path as the file should name it (relative
/// to the file's folder); `urdf_name` is for the header.
pub fn render(p: &Proposal, robot: &str, urdf_name: &str) -> String {
    let mut out = String::new();
    header(&mut out, p, urdf_name);
    let _ = writeln!(out, "robot: {}\n", q(robot));
    platform_and_actuators(&mut out, p);
    out.push('\n');
    closures(&mut out, p);
    joints(&mut out, p);
    workspace(&mut out, p);
    out
}
