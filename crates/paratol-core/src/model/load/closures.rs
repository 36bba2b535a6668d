//! Frames, the base link and the closures of a tolerance file.

use nalgebra::{Isometry3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{suggestion, Result};
use crate::model::load::Ctx;
use crate::model::sidecar::{ClosureSpec, ClosureType, OffsetSpec, SidecarFile};
use crate::model::{align_z, Closure, ClosureKind, Frame, Tree};

/// Resolve a frame name: a link (its frame), or a joint (its child link's
/// frame, i.e. at the joint origin). `keys` locate the name in the file.
pub(super) fn frame(
    cx: &Ctx,
    name: &str,
    keys: &[&str],
    offset: Option<&OffsetSpec>,
) -> Result<Frame> {
    let tree = cx.tree;
    let link = match (tree.link_index(name), tree.joint_index(name)) {
        (Some(l), Some(j)) if tree.joints[j].child != l => {
            return Err(cx.err(
                keys,
                format!(
                    "frame `{name}` is ambiguous: it is a link, and also a joint whose frame is \
                     link `{}`; rename one of them in the URDF",
                    tree.links[tree.joints[j].child].name
                ),
            ))
        }
        (Some(l), _) => l,
        (None, Some(j)) => tree.joints[j].child,
        (None, None) => {
            let names = tree
                .links
                .iter()
                .map(|l| l.name.as_str())
                .chain(tree.joints.iter().map(|j| j.name.as_str()));
            return Err(cx.err(
                keys,
                format!(
                    "no link or joint named `{name}` in robot `{}`{}",
                    tree.name,
                    suggestion(name, names)
                ),
            ));
        }
    };
    let o = offset.copied().unwrap_or_default();
    Ok(Frame {
        name: name.to_string(),
        link,
        offset: Isometry3::from_parts(
            Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
            UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]),
        ),
    })
}

/// The base link: the URDF root unless named; another link must hang from
/// the root through fixed joints only.
pub(super) fn base(cx: &Ctx, name: Option<&str>) -> Result<usize> {
    let Some(name) = name else { return Ok(0) };
    let keys = ["base", name];
    let tree = cx.tree;
    let l = tree.link_index(name).ok_or_else(|| {
        cx.err(
            &keys,
            format!("base: no link named `{name}`{}", tree.suggest_link(name)),
        )
    })?;
    if let Some(&j) = tree
        .chain_to(l)
        .iter()
        .find(|&&j| tree.joints[j].kind.is_moving())
    {
        return Err(cx.err(
            &keys,
            format!(
                "base link `{name}` moves relative to the URDF root `{}` (joint `{}` is not \
                 fixed); the base must be the root or fixed to it",
                tree.links[0].name, tree.joints[j].name
            ),
        ));
    }
    Ok(l)
}

/// Suffix of the cut joint (and link) that carries a closure's clearance.
pub(super) const CUT: &str = "~cut";

/// The name of a `closures:` entry: its `name`, else `a~b`.
pub(super) fn closure_name(c: &ClosureSpec) -> String {
    c.name.clone().unwrap_or_else(|| format!("{}~{}", c.a, c.b))
}

/// One `closures:` entry as a closure (frame `a` as written; `cut` not applied).
fn closure_entry(cx: &Ctx, c: &ClosureSpec) -> Result<Closure> {
    let a = frame(cx, &c.a, &["closures", &c.a], c.offset_a.as_ref())?;
    let b = frame(cx, &c.b, &["closures", &c.a, &c.b], c.offset_b.as_ref())?;
    let mut made = closure(cx, closure_name(c), a, b, c.kind)?;
    if let Some(v) = c.axis {
        made.axis = axis(cx, &made, v, &["closures", &c.a, "axis"])?;
    }
    Ok(made)
}

/// The cut frame of a closure, in frame `a`: z turned onto the shared axis
/// (revolute, prismatic), else frame `a` itself.
fn cut_turn(c: &Closure) -> Isometry3<f64> {
    let r = match c.kind {
        ClosureKind::Revolute | ClosureKind::Prismatic => align_z(&c.axis),
        _ => Rotation3::identity(),
    };
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// The tree with a cut joint for every closure that has a `clearance`: a fixed
/// joint under frame `a`'s link, at the cut frame, which carries the play (so the
/// clearance enters the analyses as a joint clearance does). `None` without any.
pub(super) fn add_cuts(cx: &Ctx, file: &SidecarFile) -> Result<Option<Tree>> {
    let mut tree: Option<Tree> = None;
    for c in file.closures.iter().filter(|c| c.clearance.is_some()) {
        let current = tree.as_ref().unwrap_or(cx.tree);
        let here = Ctx {
            text: cx.text,
            path: cx.path,
            tree: current,
        };
        let made = closure_entry(&here, c)?;
        let name = format!("{}{CUT}", made.name);
        let origin = made.a.offset * cut_turn(&made);
        let next = crate::model::ext_joints::add_cut(current, &name, made.a.link, origin)
            .map_err(|m| cx.err(&["closures", &c.a, "clearance"], m))?;
        tree = Some(next);
    }
    Ok(tree)
}

/// `closures:` followed by the Extended-URDF `closed_loop:` + `type:` pairs.
pub(super) fn closures(cx: &Ctx, file: &SidecarFile) -> Result<Vec<Closure>> {
    let mut out = Vec::new();
    for c in &file.closures {
        let mut made = closure_entry(cx, c)?;
        if c.clearance.is_some() {
            // Frame a, seen from the cut joint's link (the cut frame).
            let cut = cx.tree.link_index(&format!("{}{CUT}", made.name));
            made.a.link = cut.expect("add_cuts made the cut link");
            made.a.offset = cut_turn(&made).inverse();
        }
        out.push(made);
    }
    let types = &file.closed_loop_type;
    if !types.is_empty() && types.len() != file.closed_loop.len() {
        return Err(cx.err(
            &["type"],
            format!(
                "`type` lists {} closure types but `closed_loop` has {} pairs; give one per pair \
                 (`6d` = weld, `3d` = point)",
                types.len(),
                file.closed_loop.len()
            ),
        ));
    }
    for (i, (na, nb)) in file.closed_loop.iter().enumerate() {
        let a = frame(cx, na, &["closed_loop", na], None)?;
        let b = frame(cx, nb, &["closed_loop", na, nb], None)?;
        let kind = types.get(i).copied().unwrap_or_default();
        out.push(closure(cx, format!("{na}~{nb}"), a, b, kind)?);
    }
    let mut names = std::collections::HashSet::new();
    for (i, c) in out.iter().enumerate() {
        if !names.insert(c.name.as_str()) {
            return Err(crate::model::duplicate_closure::error(cx, file, i, &c.name));
        }
    }
    Ok(out)
}

fn closure(cx: &Ctx, name: String, a: Frame, b: Frame, kind: ClosureType) -> Result<Closure> {
    if a.link == b.link {
        return Err(cx.err(
            &[&a.name, &b.name],
            format!(
                "closure `{name}` joins link `{}` to itself; a closure joins frames on two \
                 different links",
                cx.tree.links[a.link].name
            ),
        ));
    }
    let kind = match kind {
        ClosureType::Weld => ClosureKind::Weld,
        ClosureType::Point => ClosureKind::Point,
        ClosureType::Revolute => ClosureKind::Revolute,
        ClosureType::Prismatic => ClosureKind::Prismatic,
    };
    Ok(Closure {
        name,
        a,
        b,
        kind,
        axis: Vector3::z_axis(),
        coupling: None,
    })
}

/// The `axis:` of a revolute or prismatic closure, normalised.
fn axis(cx: &Ctx, c: &Closure, v: [f64; 3], keys: &[&str]) -> Result<Unit<Vector3<f64>>> {
    if !matches!(c.kind, ClosureKind::Revolute | ClosureKind::Prismatic) {
        return Err(cx.err(
            keys,
            format!(
                "closure `{}`: `axis` is for `type: revolute` or `prismatic`, not {:?}",
                c.name, c.kind
            ),
        ));
    }
    let v = Vector3::from(v);
    let n = v.norm();
    if !(n.is_finite() && n > 0.0) {
        return Err(cx.err(
            keys,
            format!(
                "closure `{}`: axis {:?} is not a direction; give a non-zero vector in frame `a`",
                c.name,
                [v.x, v.y, v.z]
            ),
        ));
    }
    Ok(Unit::new_normalize(v))
}
