//! `check --frames`: where the platform and the closure frames are at a pose,
//! and how far apart each closure's two frames are. Base frame, SI (m, rad).

use serde::Serialize;

use crate::error::{suggestion, Error, Result};
use crate::kin::assemble::rpy;
use crate::kin::screw::pose_difference;
use crate::kin::Data;
use crate::model::{Frame, Model};

/// A frame's placement in the base frame.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FramePose {
    /// The name as given (link, joint, or the tolerance file's frame name).
    pub name: String,
    /// The link the frame is attached to.
    pub link: String,
    /// Origin in base coordinates (m).
    pub position_m: [f64; 3],
    /// Roll, pitch, yaw (URDF convention R = Rz(yaw) Ry(pitch) Rx(roll)), rad.
    pub rpy_rad: [f64; 3],
    /// Rotation matrix R_0F, rows (columns are the frame's axes in base coordinates).
    pub rotation: [[f64; 3]; 3],
}

/// Both frames of one closure and their mismatch.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ClosureFrames {
    pub name: String,
    /// `weld`, `point`, `revolute` or `prismatic`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub a: FramePose,
    pub b: FramePose,
    /// o_b − o_a in base coordinates (m).
    pub offset_m: [f64; 3],
    /// |o_b − o_a| (m).
    pub distance_m: f64,
    /// Angle of R_0a⁻¹ R_0b (rad); a point closure does not constrain it.
    pub angle_rad: f64,
    /// True when the closure constrains the whole relative rotation (weld, prismatic).
    pub constrained: bool,
    /// The closure's own residual rows (a revolute cut leaves its spin free, a prismatic
    /// one its slide): the norms of the translation rows (m) and rotation rows (rad).
    pub residual_m: f64,
    pub residual_rad: f64,
}

/// The `check --frames` report.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FramesReport {
    /// True when the pose is the assembled initial pose; false when the closures
    /// did not meet and the pose is the assembly solve's last iterate.
    pub assembled: bool,
    pub platform: Option<FramePose>,
    pub closures: Vec<ClosureFrames>,
    /// Frames asked for by name that are neither the platform nor a closure frame.
    pub frames: Vec<FramePose>,
}

/// The placement of `f` at the pose `data` holds.
pub fn frame_pose(model: &Model, data: &Data, f: &Frame) -> FramePose {
    let t = data.frame(f);
    let r = t.rotation.to_rotation_matrix();
    let m = r.matrix();
    let a = rpy(&t.rotation);
    let o = t.translation.vector;
    FramePose {
        name: f.name.clone(),
        link: model.tree.links[f.link].name.clone(),
        position_m: [o.x, o.y, o.z],
        rpy_rad: [a.x, a.y, a.z],
        rotation: [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]),
    }
}

/// Every closure's two frames and mismatch at the pose `data` holds.
pub fn closure_frames(model: &Model, data: &Data) -> Vec<ClosureFrames> {
    let r = crate::kin::jacobian::closure_residual(model, data);
    model
        .closures
        .iter()
        .zip(crate::kin::jacobian::closure_mismatch(model, &r))
        .map(|(c, (residual_m, residual_rad))| {
            let d = pose_difference(&data.frame(&c.a), &data.frame(&c.b));
            let offset = [d[3], d[4], d[5]];
            ClosureFrames {
                name: c.name.clone(),
                kind: c.kind.name(),
                a: frame_pose(model, data, &c.a),
                b: frame_pose(model, data, &c.b),
                offset_m: offset,
                distance_m: d.fixed_rows::<3>(3).norm(),
                angle_rad: d.fixed_rows::<3>(0).norm(),
                constrained: c.kind.angular_rows() == 3,
                residual_m,
                residual_rad,
            }
        })
        .collect()
}

/// A link or joint name as a frame (a joint's frame is its child link's).
fn named_frame(model: &Model, name: &str) -> Option<Frame> {
    let tree = &model.tree;
    let link = tree
        .link_index(name)
        .or_else(|| tree.joint_index(name).map(|j| tree.joints[j].child))?;
    Some(Frame {
        name: name.to_string(),
        ..model.link_frame(link)
    })
}

/// The report at the pose `data` holds. With `names` empty: the platform and every
/// closure; otherwise only what is named (a closure by its name or either frame's
/// name, the platform by its name, any link or joint). An unknown name is an error.
pub fn frames_report(
    model: &Model,
    data: &Data,
    names: &[String],
    assembled: bool,
) -> Result<FramesReport> {
    let all = closure_frames(model, data);
    let platform = model.platform.as_ref().map(|p| frame_pose(model, data, p));
    if names.is_empty() {
        return Ok(FramesReport {
            assembled,
            platform,
            closures: all,
            // The end effectors after the first (docs/tolerance-file.md).
            frames: (model.extra_platforms.iter())
                .map(|p| frame_pose(model, data, p))
                .collect(),
        });
    }
    let mut report = FramesReport {
        assembled,
        platform: None,
        closures: Vec::new(),
        frames: Vec::new(),
    };
    for name in names {
        let in_closure =
            |c: &ClosureFrames| c.name == *name || c.a.name == *name || c.b.name == *name;
        let hits: Vec<&ClosureFrames> = all.iter().filter(|c| in_closure(c)).collect();
        let is_platform = platform.as_ref().is_some_and(|p| p.name == *name);
        if let Some(p) = model.extra_platforms.iter().find(|p| p.name == *name) {
            report.frames.push(frame_pose(model, data, p));
            continue;
        }
        if is_platform {
            report.platform = platform.clone();
        }
        for c in &hits {
            if !report.closures.iter().any(|k| k.name == c.name) {
                report.closures.push((*c).clone());
            }
        }
        if hits.is_empty() && !is_platform {
            let f = named_frame(model, name).ok_or_else(|| {
                let tree = &model.tree;
                let known = tree
                    .links
                    .iter()
                    .map(|l| l.name.as_str())
                    .chain(tree.joints.iter().map(|j| j.name.as_str()));
                Error::Usage(format!(
                    "--frames: no link, joint or closure named `{name}`{}",
                    suggestion(name, known)
                ))
            })?;
            report.frames.push(frame_pose(model, data, &f));
        }
    }
    Ok(report)
}
