//! Magnitudes that are absurd for the robot at hand, rejected at load with the
//! file, line and key, before any analysis sees them. Angles, stiffnesses and
//! the other kinds have fixed limits checked while parsing ([`Kind::limit`]);
//! lengths are judged here against the robot's extent, which needs the URDF.
//!
//! Why: a clearance of 1.7e308 m or an initial joint value of 1e200 does not
//! fail, it makes the mobility SVD or the branch and bound run for ever.

use crate::error::{quoted, Result};
use crate::model::load::Ctx;
use crate::model::sidecar::{ClearanceSpec, GeomErrorSpec, GridSpec, SidecarFile};
use crate::model::units::{Kind, Quantity};
use crate::model::urdf::checks::MAX_NAME_LEN;
use crate::model::{Beam, Model, Tree};

/// How many robot extents a length may span: a prescribed coordinate, a clearance
/// or an offset a thousand times the robot's size is a unit mistake or garbage.
pub const EXTENTS: f64 = 1e3;

/// The robot's extent (m): the sum of its joint-origin distances and prismatic
/// strokes, an upper bound on the distance between any two of its frames at
/// q = 0 plus the travel of its slides. 1 m when the URDF has no length at all
/// (every joint at its parent's origin).
pub fn extent(tree: &Tree) -> f64 {
    let e: f64 = tree
        .joints
        .iter()
        .map(|j| {
            let stroke = match (j.kind, j.limits) {
                (crate::model::JointKind::Prismatic, Some((lo, hi))) => lo.abs().max(hi.abs()),
                _ => 0.0,
            };
            j.origin.translation.vector.norm() + stroke
        })
        .sum();
    if e > 0.0 && e.is_finite() {
        e
    } else {
        1.0
    }
}

impl Model {
    /// The largest length (m) a value given for this robot may have:
    /// [`EXTENTS`] × its [`extent`].
    pub fn length_limit(&self) -> f64 {
        EXTENTS * extent(&self.tree)
    }
}

/// Every name of the file no longer than a URDF name may be
/// ([`MAX_NAME_LEN`]), so that no message or lookup works on a 10 MB name.
fn name_lengths(cx: &Ctx, file: &SidecarFile) -> Result<()> {
    let mut names: Vec<(&str, &str)> = Vec::new();
    names.extend(file.base.iter().map(|n| ("base", n.as_str())));
    if let Some(list) = &file.platform {
        names.extend(list.0.iter().map(|n| ("platform", n.as_str())));
    }
    for c in &file.closures {
        let parts = [Some(&c.a), Some(&c.b), c.name.as_ref()];
        names.extend(
            parts
                .into_iter()
                .flatten()
                .map(|n| ("closures", n.as_str())),
        );
    }
    for (a, b) in &file.closed_loop {
        names.extend([("closed_loop", a.as_str()), ("closed_loop", b.as_str())]);
    }
    let actuated = cx.key_used(&["actuated", "name_mot"]);
    names.extend(file.actuated.iter().map(|n| (actuated, n.as_str())));
    for (key, spec) in &file.links.0 {
        let to = [
            spec.to.as_ref(),
            spec.beam.as_ref().and_then(|b| b.to.as_ref()),
        ];
        names.extend(to.into_iter().flatten().map(|n| ("links", n.as_str())));
        names.push(("links", key));
    }
    names.extend(file.joints.0.iter().map(|(k, _)| ("joints", k.as_str())));
    if let Some(w) = &file.workspace {
        let actuators = w.actuators.iter().flat_map(|a| a.0.iter());
        names.extend(actuators.map(|(n, _)| ("workspace", n.as_str())));
        names.extend(w.initial.0.iter().map(|(n, _)| ("workspace", n.as_str())));
    }
    match names.iter().find(|(_, n)| n.len() > MAX_NAME_LEN) {
        Some((section, n)) => Err(cx.err(
            &[section, n],
            format!(
                "{section}: the name {} is longer than {MAX_NAME_LEN} bytes, the longest a URDF \
                 link or joint may have",
                quoted(n)
            ),
        )),
        None => Ok(()),
    }
}

/// Every name of the file against [`MAX_NAME_LEN`], every length against
/// [`EXTENTS`] × the robot's extent.
pub(super) fn lengths(cx: &Ctx, file: &SidecarFile) -> Result<()> {
    name_lengths(cx, file)?;
    let limit = EXTENTS * extent(cx.tree);
    let check = |keys: &[&str], v: f64| -> Result<()> {
        if v.abs() <= limit {
            return Ok(());
        }
        Err(cx.err(
            keys,
            format!(
                "{}: {v:e} m is beyond any sensible length for this robot (at most {limit:.3e} m, \
                 a thousand times its extent of {:.3e} m); is the unit right?",
                keys.join("."),
                limit / EXTENTS
            ),
        ))
    };
    for c in &file.closures {
        for (side, o) in [("offset_a", &c.offset_a), ("offset_b", &c.offset_b)] {
            for &v in o.iter().flat_map(|o| o.xyz.iter()) {
                check(&["closures", &c.a, side, "xyz"], v)?;
            }
        }
    }
    for (key, spec) in &file.joints.0 {
        match &spec.clearance {
            Some(ClearanceSpec::Axisymmetric(a)) => {
                let (r, a_) = (a.radial_translation, a.axial_translation);
                check(&["joints", key, "clearance", "radial_translation"], r)?;
                check(&["joints", key, "clearance", "axial_translation"], a_)?;
            }
            Some(ClearanceSpec::Box(b)) => {
                for &v in &b[3..] {
                    check(&["joints", key, "clearance"], v)?;
                }
            }
            None => {}
        }
        let screws: Vec<&[f64; 6]> = match &spec.geometric_error {
            Some(GeomErrorSpec::Fixed(v)) => vec![v],
            Some(GeomErrorSpec::Bounds { min, max, .. }) => vec![min, max],
            None => Vec::new(),
        };
        for &v in screws.iter().flat_map(|s| s[3..].iter()) {
            check(&["joints", key, "geometric_error"], v)?;
        }
    }
    for (key, spec) in &file.links.0 {
        if let Some(b) = &spec.beam {
            check(&["links", key, "radius"], b.radius)?;
            if let Some(l) = b.length {
                check(&["links", key, "length"], l)?;
            }
        }
    }
    if let Some(g) = file.branch_and_bound.and_then(|b| b.position_gap) {
        check(&["branch_and_bound", "position_gap"], g)?;
    }
    workspace(cx, file, &check)
}

/// Prescribed x, y, z and the values of prismatic joints (angles are bounded at parse).
fn workspace(
    cx: &Ctx,
    file: &SidecarFile,
    check: &dyn Fn(&[&str], f64) -> Result<()>,
) -> Result<()> {
    let Some(w) = &file.workspace else {
        return Ok(());
    };
    let grid_values = |g: &GridSpec| -> Vec<Quantity> {
        match g {
            GridSpec::Value(q) => vec![q.clone()],
            GridSpec::Range { from, to, step } => vec![from.clone(), to.clone(), step.clone()],
        }
    };
    let is_slide = |name: &str| {
        cx.tree
            .joint_index(name)
            .is_some_and(|j| cx.tree.joints[j].kind == crate::model::JointKind::Prismatic)
    };
    // A value of the wrong kind is reported where the kind is known (`load::workspace`).
    let length = |q: &Quantity| q.si(Kind::Length).ok();
    for (key, g) in w.prescribe.iter().flat_map(|p| p.0.iter()) {
        let name = format!("{key:?}").to_lowercase();
        if matches!(name.as_str(), "x" | "y" | "z") {
            for v in grid_values(g).iter().filter_map(length) {
                check(&["workspace", "prescribe", &name], v)?;
            }
        }
    }
    for (name, g) in w.actuators.iter().flat_map(|a| a.0.iter()) {
        if is_slide(name) {
            for v in grid_values(g).iter().filter_map(length) {
                check(&["workspace", "actuators", name], v)?;
            }
        }
    }
    for (name, q) in &w.initial.0 {
        if let Some(v) = length(q).filter(|_| is_slide(name)) {
            check(&["workspace", "initial", name], v)?;
        }
    }
    Ok(())
}

/// A beam whose 6 × 6 stiffness is not finite and positive on its diagonal
/// (a radius or modulus so small or large that the section constants under- or
/// overflow) is an error naming the link.
pub(super) fn beams(cx: &Ctx, beams: &[Option<Beam>]) -> Result<()> {
    for (l, b) in beams.iter().enumerate() {
        let Some(b) = b else { continue };
        let k = &b.stiffness;
        let ok = k.iter().all(|v| v.is_finite()) && (0..6).all(|i| k[(i, i)] > 0.0);
        if !ok {
            let name = &cx.tree.links[l].name;
            return Err(cx.err(
                &["links", name],
                format!(
                    "link `{name}`: its stiffness is not a finite positive matrix in double \
                     precision (diagonal {:?}); check the radius, modulus and length",
                    (0..6).map(|i| k[(i, i)]).collect::<Vec<_>>()
                ),
            ));
        }
    }
    Ok(())
}
