//! Joint roles (`actuated`, `compliant`) and per-joint tolerances
//! (`clearance`, `stiffness`, `geometric_error`) resolved to tree indices.

use nalgebra::{Matrix3, Matrix6, Vector6};

use crate::error::Result;
use crate::model::groups::{EntryPicks, GroupKind, ToleranceGroup};
use crate::model::load::keys::Keys;
use crate::model::load::Ctx;
use crate::model::rng::SplitMix64;
use crate::model::sidecar::{ClearanceSpec, GeomErrorSpec, JointSpec, SidecarFile, StiffnessSpec};
use crate::model::{align_z, Clearance, GeomBounds, JointRole};

/// Per-joint results, indexed like `tree.joints`.
pub(super) struct JointData {
    pub roles: Vec<JointRole>,
    pub clearance: Vec<Option<Clearance>>,
    /// 6 × 6 in the aligned joint frame.
    pub stiffness: Vec<Option<Matrix6<f64>>>,
    /// Screws in the URDF joint frame.
    pub geometric_error: Vec<Option<Vector6<f64>>>,
    /// The bounds behind a sampled `geometric_error`, same frame.
    pub geometric_bounds: Vec<Option<GeomBounds>>,
    pub seed: Option<u64>,
    /// One group per `joints:` entry (file order), then one per closure clearance.
    pub groups: Vec<ToleranceGroup>,
}

pub(super) fn joints(
    cx: &Ctx,
    file: &SidecarFile,
    warnings: &mut Vec<String>,
) -> Result<JointData> {
    let tree = cx.tree;
    let n = tree.joints.len();
    let mut roles = actuated(cx, &file.actuated)?;
    // The intermediate axes of an Extended-URDF multi-axis joint are not addressable:
    // the file names the URDF joint, whose name the chain's last axis carries.
    let joint_names: Vec<&str> = tree
        .joints
        .iter()
        .map(|j| match &j.group {
            Some(g) if !g.is_named() => "",
            _ => j.name.as_str(),
        })
        .collect();
    let link_names: Vec<&str> = tree.links.iter().map(|l| l.name.as_str()).collect();
    let entries = &file.joints.0;
    let keys = Keys::new(
        cx,
        ("joints", "joint"),
        entries.iter().map(|(k, _)| k.as_str()).collect(),
        &joint_names,
        ("link", &link_names),
    )?;
    let pick = |j: usize, property: &str, has: &dyn Fn(&JointSpec) -> bool| {
        keys.pick(cx, j, joint_names[j], property, |e| has(&entries[e].1))
    };
    let seed = file.geometric_errors.map(|g| g.seed);
    let file_distribution = file.geometric_errors.unwrap_or_default().distribution;
    let mut rng = SplitMix64::new(seed.unwrap_or(0));
    let mut sampled = false;
    let mut drawn = 0;
    let mut data = JointData {
        roles: Vec::new(),
        clearance: vec![None; n],
        stiffness: vec![None; n],
        geometric_error: vec![None; n],
        geometric_bounds: vec![None; n],
        seed,
        groups: Vec::new(),
    };
    let mut picks = vec![EntryPicks::default(); entries.len()];
    for j in 0..n {
        let name = joint_names[j];
        if name.is_empty() {
            continue;
        }
        if let Some(e) = pick(j, "compliant", &|s| s.compliant.is_some())? {
            picks[e].touch(j);
            if entries[e].1.compliant == Some(true) {
                let why = match roles[j] {
                    JointRole::Actuated => Some("is actuated"),
                    JointRole::Fixed => Some("is a fixed joint"),
                    _ => None,
                };
                if let Some(why) = why {
                    return Err(cx.err(
                        &["joints", keys.keys[e], "compliant"],
                        format!("joint `{name}` {why}; `compliant: true` is for passive joints (flexures)"),
                    ));
                }
                roles[j] = JointRole::Compliant;
            }
        }
        if let Some(e) = pick(j, "clearance", &|s| s.clearance.is_some())? {
            picks[e].touch(j);
            picks[e].clearance.push(j);
            data.clearance[j] = entries[e].1.clearance.map(clearance);
        }
        if let Some(e) = pick(j, "stiffness", &|s| s.stiffness.is_some())? {
            picks[e].touch(j);
            data.stiffness[j] = entries[e]
                .1
                .stiffness
                .as_ref()
                .map(|k| aligned_stiffness(cx, j, k));
        }
        if let Some(e) = pick(j, "geometric_error", &|s| s.geometric_error.is_some())? {
            picks[e].touch(j);
            // Where `spread` puts a multi-axis joint's mounting error.
            picks[e].geometric_error.push(first_axis(tree, j));
            data.geometric_error[j] = entries[e].1.geometric_error.map(|g| match g {
                GeomErrorSpec::Fixed(v) => Vector6::from(v),
                GeomErrorSpec::Bounds {
                    min,
                    max,
                    distribution,
                } => {
                    sampled = true;
                    data.geometric_bounds[j] = Some(GeomBounds {
                        min: Vector6::from(min),
                        max: Vector6::from(max),
                        distribution: distribution.unwrap_or(file_distribution),
                        draw_order: drawn,
                    });
                    drawn += 1;
                    // The single draw stays uniform whatever the distribution: it is the
                    // robot every earlier run of the file analysed.
                    Vector6::from_fn(|i, _| rng.uniform(min[i], max[i]))
                }
            });
        }
        if roles[j] == JointRole::Compliant && data.stiffness[j].is_none() {
            warnings.push(format!(
                "joint `{name}` is compliant but has no stiffness: it behaves as a rigid joint"
            ));
        }
    }
    crate::model::ext_joints::spread(
        cx,
        &mut roles,
        &data.clearance,
        &mut data.geometric_error,
        &mut data.geometric_bounds,
    )?;
    let names: Vec<&str> = tree.joints.iter().map(|j| j.name.as_str()).collect();
    for (p, (key, _)) in picks.into_iter().zip(entries) {
        data.groups.push(p.group(key, GroupKind::Joint, &names));
    }
    for c in &file.closures {
        if let Some(spec) = c.clearance {
            let name = crate::model::load::closures::closure_name(c);
            let j = tree.joint_index(&format!("{name}{}", crate::model::load::closures::CUT));
            let j = j.expect("the loader made the cut joint");
            data.clearance[j] = Some(clearance(spec));
            data.groups.push(ToleranceGroup {
                name: format!("closure:{name}"),
                kind: GroupKind::Closure,
                members: vec![name],
                clearance: vec![j],
                geometric_error: Vec::new(),
            });
        }
    }
    if sampled && data.seed.is_none() {
        data.seed = Some(0);
    }
    data.roles = roles;
    Ok(data)
}

/// The first axis of the multi-axis chain that joint `j` ends (`j` itself otherwise):
/// where [`crate::model::ext_joints::spread`] moves the geometric error the file gives `j`.
fn first_axis(tree: &crate::model::Tree, j: usize) -> usize {
    let Some(g) = tree.joints[j].group.as_ref().filter(|g| g.is_last()) else {
        return j;
    };
    let mut first = j;
    for _ in 1..g.len {
        match tree.links[tree.joints[first].parent].parent_joint {
            Some(up) => first = up,
            None => break,
        }
    }
    first
}

/// Roles from the URDF kinds and the `actuated` (alias `name_mot`) list.
fn actuated(cx: &Ctx, names: &[String]) -> Result<Vec<JointRole>> {
    let tree = cx.tree;
    let mut roles: Vec<JointRole> = tree
        .joints
        .iter()
        .map(|j| match j.kind.is_moving() {
            true => JointRole::Passive,
            false => JointRole::Fixed,
        })
        .collect();
    let key = cx.key_used(&["actuated", "name_mot"]);
    for (name, written) in crate::model::load::keys::expand_joint_patterns(cx, key, names)? {
        let name = &name;
        let keys = [key, written.as_str()];
        let Some(j) = tree.joint_index(name) else {
            return Err(cx.err(
                &keys,
                format!("{key}: no joint named `{name}`{}", tree.suggest_joint(name)),
            ));
        };
        if let Some(g) = &tree.joints[j].group {
            return Err(cx.err(
                &keys,
                format!(
                    "{key}: joint `{name}` is made {} by `joint_type`; a multi-axis joint cannot be \
                     actuated (actuate a revolute or prismatic joint)",
                    g.kind.label()
                ),
            ));
        }
        match roles[j] {
            JointRole::Fixed => {
                return Err(cx.err(
                    &keys,
                    format!("{key}: joint `{name}` is fixed in the URDF; only moving joints can be actuated"),
                ))
            }
            JointRole::Actuated => {
                return Err(cx.err(&keys, format!("{key}: joint `{name}` is listed twice")))
            }
            _ => roles[j] = JointRole::Actuated,
        }
    }
    Ok(roles)
}

fn clearance(c: ClearanceSpec) -> Clearance {
    match c {
        ClearanceSpec::Axisymmetric(crate::model::sidecar::specs::AxiClearance {
            radial_rotation,
            axial_rotation,
            ball: Some(radius),
            ..
        }) => Clearance::Ball {
            radial_rotation,
            axial_rotation,
            radius,
        },
        ClearanceSpec::Axisymmetric(a) => Clearance::Axisymmetric {
            radial_rotation: a.radial_rotation,
            axial_rotation: a.axial_rotation,
            radial_translation: a.radial_translation,
            axial_translation: a.axial_translation,
        },
        ClearanceSpec::Box(b) => Clearance::Box(b),
    }
}

/// A joint stiffness in the aligned frame. A full matrix is given in the URDF
/// joint frame: K_al = Nᵀ K N with N = blockdiag(R, R), R = aligned → URDF.
fn aligned_stiffness(cx: &Ctx, j: usize, k: &StiffnessSpec) -> Matrix6<f64> {
    match k {
        StiffnessSpec::Diagonal(d) => Matrix6::from_diagonal(&Vector6::from(*d)),
        StiffnessSpec::Axisymmetric(a) => {
            let (rr, ra) = (a.radial_rotation, a.axial_rotation);
            let (tr, ta) = (a.radial_translation, a.axial_translation);
            Matrix6::from_diagonal(&Vector6::new(rr, rr, ra, tr, tr, ta))
        }
        StiffnessSpec::Matrix(k_urdf) => {
            let r: Matrix3<f64> = align_z(&cx.tree.joints[j].axis).into_inner();
            let mut n = Matrix6::zeros();
            n.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
            n.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
            let k_al = n.transpose() * k_urdf.as_ref() * n;
            (k_al + k_al.transpose()) * 0.5
        }
    }
}
