//! Frames, the base link and the closures of a tolerance file.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::load::Ctx;
use super::sidecar::{ClosureType, OffsetSpec, SidecarFile};
use super::{Closure, ClosureKind, Frame};
use crate::error::{suggestion, Result};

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

/// `closures:` followed by the Extended-URDF `closed_loop:` + `type:` pairs.
pub(super) fn closures(cx: &Ctx, file: &SidecarFile) -> Result<Vec<Closure>> {
    let mut out = Vec::new();
    for c in &file.closures {
        let a = frame(cx, &c.a, &["closures", &c.a], c.offset_a.as_ref())?;
        let b = frame(cx, &c.b, &["closures", &c.a, &c.b], c.offset_b.as_ref())?;
        let name = c.name.clone().unwrap_or_else(|| format!("{}~{}", c.a, c.b));
        out.push(closure(cx, name, a, b, c.kind)?);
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
            return Err(super::duplicate_closure::error(cx, file, i, &c.name));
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
    };
    Ok(Closure { name, a, b, kind })
}
