//! Flexible link segments (`links:`): a circular beam or an explicit 6 × 6
//! stiffness, from the link frame origin to the origin of a child joint.

use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::error::Result;
use crate::model::beam::cantilever_stiffness;
use crate::model::groups::{EntryPicks, GroupKind, ToleranceGroup};
use crate::model::load::keys::Keys;
use crate::model::load::Ctx;
use crate::model::sidecar::values::Ordered;
use crate::model::sidecar::{LinkSpec, StiffnessSpec};
use crate::model::{Beam, Section};

/// The beams, indexed like `tree.links`, and one (tolerance-free) group per entry.
pub(super) fn beams(
    cx: &Ctx,
    links: &Ordered<String, LinkSpec>,
) -> Result<(Vec<Option<Beam>>, Vec<ToleranceGroup>)> {
    let tree = cx.tree;
    let link_names: Vec<&str> = tree.links.iter().map(|l| l.name.as_str()).collect();
    let joint_names: Vec<&str> = tree.joints.iter().map(|j| j.name.as_str()).collect();
    let entries = &links.0;
    let keys = Keys::new(
        cx,
        ("links", "link"),
        entries.iter().map(|(k, _)| k.as_str()).collect(),
        &link_names,
        ("joint", &joint_names),
    )?;
    let mut out = vec![None; tree.links.len()];
    let mut picks = vec![EntryPicks::default(); entries.len()];
    for (l, slot) in out.iter_mut().enumerate() {
        let Some(e) = keys.pick(cx, l, link_names[l], "a beam or stiffness", |_| true)? else {
            continue;
        };
        picks[e].touch(l);
        *slot = Some(beam(cx, l, keys.keys[e], &entries[e].1)?);
    }
    let groups = picks
        .into_iter()
        .zip(entries)
        .map(|(p, (key, _))| p.group(key, GroupKind::Link, &link_names))
        .collect();
    Ok((out, groups))
}

fn beam(cx: &Ctx, l: usize, key: &str, spec: &LinkSpec) -> Result<Beam> {
    let tree = cx.tree;
    let name = &tree.links[l].name;
    let fail = |what: &str, message: String| cx.err(&["links", key, what], message);
    let to_name = match (&spec.to, spec.beam.as_ref().and_then(|b| b.to.as_ref())) {
        (Some(a), Some(b)) if a != b => {
            return Err(fail(
                "to",
                format!("link `{name}`: `to` is given twice (`{a}` and `{b}`)"),
            ))
        }
        (Some(a), _) | (None, Some(a)) => Some(a),
        (None, None) => None,
    };
    let children = &tree.links[l].child_joints;
    let child_list = || {
        let v: Vec<&str> = children
            .iter()
            .map(|&j| tree.joints[j].name.as_str())
            .collect();
        v.join(", ")
    };
    let to = match (to_name, children.as_slice()) {
        (_, []) => {
            return Err(fail(
                key,
                format!("link `{name}` has no child joint: a beam ends at a child joint's origin"),
            ))
        }
        (Some(t), _) => *children
            .iter()
            .find(|&&j| tree.joints[j].name == *t)
            .ok_or_else(|| {
                fail(
                    "to",
                    format!(
                        "link `{name}`: `to: {t}` is not one of its child joints ({})",
                        child_list()
                    ),
                )
            })?,
        (None, [only]) => *only,
        (None, _) => {
            return Err(fail(
                key,
                format!(
                "link `{name}` has {} child joints ({}); say which one ends the beam with `to:`",
                children.len(),
                child_list()
            ),
            ))
        }
    };
    let tip = tree.joints[to].origin.translation.vector;
    let urdf_length = tip.norm();
    if urdf_length < 1e-12 {
        return Err(fail(
            key,
            format!(
                "link `{name}`: the beam to joint `{}` has zero length (the joint origin is at the \
                 link frame origin)",
                tree.joints[to].name
            ),
        ));
    }
    let tip_frame = Isometry3::from_parts(Translation3::from(tip), x_along(&(tip / urdf_length)));
    let (length, stiffness, section) = match (&spec.beam, &spec.stiffness) {
        (Some(b), None) => {
            if b.poisson >= 0.5 {
                return Err(fail(
                    "poisson",
                    format!("link `{name}`: poisson {} is not below 0.5", b.poisson),
                ));
            }
            let length = b.length.unwrap_or(urdf_length);
            let k = cantilever_stiffness(length, b.radius, b.young, b.poisson);
            let s = Section {
                radius: b.radius,
                young: b.young,
                poisson: b.poisson,
            };
            (length, k, Some(s))
        }
        (None, Some(StiffnessSpec::Matrix(k))) => (urdf_length, **k, None),
        (None, Some(_)) => {
            return Err(fail(
                "stiffness",
                format!(
                "link `{name}`: a link stiffness is a full 6 × 6 matrix in the tip frame (6 rows)"
            ),
            ))
        }
        (Some(_), Some(_)) => {
            return Err(fail(
                key,
                format!("link `{name}`: give either `beam` or `stiffness`, not both"),
            ))
        }
        (None, None) => {
            return Err(fail(
                key,
                format!("link `{name}`: expected `beam` or `stiffness`"),
            ))
        }
    };
    Ok(Beam {
        to,
        length,
        tip: tip_frame,
        stiffness,
        section,
    })
}

/// A rotation whose x axis is the unit vector `d` (the smallest one from x).
fn x_along(d: &Vector3<f64>) -> UnitQuaternion<f64> {
    Rotation3::rotation_between(&Vector3::x(), d)
        .map(|r| UnitQuaternion::from_rotation_matrix(&r))
        .unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
        })
}
