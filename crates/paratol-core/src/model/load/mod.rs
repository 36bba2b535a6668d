//! Load a tolerance file and its robot into a [`Model`]: find the URDF, parse
//! the YAML (the parser gives line and column of a malformed or mistyped
//! value), then resolve every name against the tree (the line of a wrong name
//! is found by searching the text).

use std::path::{Path, PathBuf};

// Each part resolves one block of the tolerance file against the tree.
pub(super) mod closures;
pub(super) mod joints;
pub(super) mod keys;
pub(super) mod limits;
pub(super) mod links;
pub(super) mod patterns;
pub(super) mod platforms;
pub(super) mod workspace;

use super::sidecar::SidecarFile;
use super::text_input::{check_size, read_text, Input};
use super::{Model, Sources, Tree};
use crate::error::{suggestion, Error, Location, Result};
use joints::JointData;

/// Load a tolerance file and its robot. `robot` overrides the file's `robot:` key.
///
/// Robot lookup: `robot`, else the file's `robot:` (relative to the file's
/// folder), else `<stem>.urdf` beside the file, else `robot.urdf` beside it.
///
/// A file that says `extends: other.yaml` is merged over its base first (see
/// `docs/tolerance-file.md`, "Designs"); errors then name the file and line each value was written in.
pub fn load(sidecar: &Path, robot: Option<&Path>) -> Result<Model> {
    let text = read_text(sidecar, Input::Sidecar)?;
    if super::extends::has_extends(&text) {
        let doc = super::extends::read_chain(sidecar, text)?;
        return super::merged::load_doc(&doc, &[], robot);
    }
    load_text(&text, sidecar, robot)
}

/// [`load`] of a file already read, without `extends`.
pub(super) fn load_text(text: &str, sidecar: &Path, robot: Option<&Path>) -> Result<Model> {
    let file = parse(text, sidecar)?;
    let dir = sidecar.parent().unwrap_or(Path::new(""));
    let urdf = find_robot(text, sidecar, robot, file.robot.as_deref(), dir)?;
    let tree = Tree::from_file(&urdf)?;
    resolve(file, text, sidecar, tree, urdf)
}

/// Same as [`load`], from texts (for tests). `sidecar_path` is used in
/// messages and for the robot lookup when `urdf` (text, path) is `None`.
pub fn load_from_str(
    sidecar_text: &str,
    sidecar_path: &Path,
    urdf: Option<(&str, &Path)>,
) -> Result<Model> {
    check_size(sidecar_path, Input::Sidecar, sidecar_text.len() as u64)?;
    let file = parse(sidecar_text, sidecar_path)?;
    let (tree, urdf_path) = match urdf {
        Some((text, path)) => (Tree::from_urdf_str(text, path)?, path.to_path_buf()),
        None => {
            let dir = sidecar_path.parent().unwrap_or(Path::new(""));
            let path = find_robot(sidecar_text, sidecar_path, None, file.robot.as_deref(), dir)?;
            (Tree::from_file(&path)?, path)
        }
    };
    resolve(file, sidecar_text, sidecar_path, tree, urdf_path)
}

/// Parse the YAML; an empty file (or only comments) is an empty tolerance file.
pub(super) fn parse(text: &str, path: &Path) -> Result<SidecarFile> {
    let blank = text
        .lines()
        .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#') || l.trim() == "---");
    if blank {
        return Ok(SidecarFile::default());
    }
    serde_yaml::from_str(text).map_err(|e| yaml_error(text, path, &e))
}

/// A parser error as the loader reports it: at its (refined) position, without
/// the parser's own "at line … column …", with a "did you mean" for a misspelt key.
pub(super) fn yaml_error(text: &str, path: &Path, e: &serde_yaml::Error) -> Error {
    let at = e.location().map(|l| Location {
        line: l.line(),
        column: l.column(),
    });
    let at = super::yaml::errors::refine(text, at, &e.to_string());
    let mut message = e.to_string();
    if let Some(cut) = message.rfind(" at line ").filter(|_| at.is_some()) {
        if message[cut..].split_whitespace().count() == 5 {
            message.truncate(cut);
        }
    }
    message.push_str(&unknown_name_hint(&message));
    Error::Sidecar {
        path: path.to_path_buf(),
        at,
        message: shortened(&message),
    }
}

/// `message` with every `quoted` name cut to 40 characters (a key of 200 kB is not echoed
/// whole; docs/tolerance-file.md, limits).
fn shortened(message: &str) -> String {
    const SHOWN: usize = 40;
    let parts: Vec<String> = message
        .split('`')
        .enumerate()
        .map(|(i, part)| match part.char_indices().nth(SHOWN) {
            Some((cut, _)) if i % 2 == 1 => format!("{}…", &part[..cut]),
            _ => part.to_string(),
        })
        .collect();
    parts.join("`")
}

/// "; did you mean `x`?" for serde's "unknown field/variant `y`, expected one of `x`, …".
fn unknown_name_hint(message: &str) -> String {
    let Some(start) = ["unknown field `", "unknown variant `"]
        .iter()
        .find_map(|p| message.find(p).map(|i| i + p.len()))
    else {
        return String::new();
    };
    let rest = &message[start..];
    let Some(end) = rest.find('`') else {
        return String::new();
    };
    let name = &rest[..end];
    let expected: Vec<&str> = rest[end + 1..].split('`').skip(1).step_by(2).collect();
    suggestion(name, expected)
}

/// The URDF path, or an error naming every path tried. `key` (the `robot:`
/// value) is relative to `key_dir`, the folder of the file that wrote it.
pub(super) fn find_robot(
    text: &str,
    sidecar: &Path,
    robot: Option<&Path>,
    key: Option<&str>,
    key_dir: &Path,
) -> Result<PathBuf> {
    let dir = sidecar.parent().unwrap_or(Path::new(""));
    let tried: Vec<PathBuf> = match (robot, key) {
        (Some(r), _) => vec![r.to_path_buf()],
        (None, Some(k)) => vec![key_dir.join(k)],
        (None, None) => {
            let stem = sidecar
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned());
            let mut v: Vec<PathBuf> = stem
                .map(|s| dir.join(format!("{s}.urdf")))
                .into_iter()
                .collect();
            v.push(dir.join("robot.urdf"));
            v.dedup();
            v
        }
    };
    if let Some(found) = tried.iter().find(|p| p.is_file()) {
        return Ok(found.clone());
    }
    let list: Vec<String> = tried.iter().map(|p| format!("`{}`", p.display())).collect();
    let how = if robot.is_some() {
        "the path given with --robot"
    } else if key.is_some() {
        "the `robot:` key, relative to the folder of the file or variant table that wrote it"
    } else {
        "beside the tolerance file; add `robot: PATH` or pass --robot"
    };
    Err(Error::Sidecar {
        path: sidecar.to_path_buf(),
        at: key.and_then(|_| locate(text, &["robot"])),
        message: format!("robot file not found; tried {} ({how})", list.join(", ")),
    })
}

/// Resolution context: the file's text and path (for messages) and the tree.
pub(super) struct Ctx<'a> {
    pub text: &'a str,
    pub path: &'a Path,
    pub tree: &'a Tree,
}

impl Ctx<'_> {
    /// An error located at the last of `keys` found in order in the text.
    pub fn err(&self, keys: &[&str], message: impl Into<String>) -> Error {
        Error::Sidecar {
            path: self.path.to_path_buf(),
            at: locate(self.text, keys),
            message: message.into(),
        }
    }

    /// The first of `names` used as a key in the file (for aliases such as `name_mot`).
    pub fn key_used<'k>(&self, names: &[&'k str]) -> &'k str {
        names
            .iter()
            .find(|n| find_token(self.text, 0, n).is_some())
            .copied()
            .unwrap_or(names[0])
    }
}

pub(super) fn resolve(
    mut file: SidecarFile,
    text: &str,
    path: &Path,
    tree: Tree,
    urdf: PathBuf,
) -> Result<Model> {
    let mut warnings = Vec::new();
    // The tree grows twice (Extended-URDF joint types, then cut joints): each stage reads
    // the file against the tree as it is so far.
    fn at<'a>(text: &'a str, path: &'a Path, tree: &'a Tree) -> Ctx<'a> {
        Ctx { text, path, tree }
    }
    let expanded = super::ext_joints::expand(&at(text, path, &tree), &file, &mut warnings)?;
    let tree = expanded.unwrap_or(tree);
    file.closures = patterns::expand(&at(text, path, &tree), &file)?;
    let cut = closures::add_cuts(&at(text, path, &tree), &file)?;
    let tree = cut.unwrap_or(tree);
    let cx = Ctx {
        text,
        path,
        tree: &tree,
    };
    limits::lengths(&cx, &file)?;
    let base = closures::base(&cx, file.base.as_deref())?;
    let mut platforms = match &file.platform {
        Some(list) => platforms::platforms(&cx, &list.0)?,
        None => Vec::new(),
    };
    let extra_platforms = platforms.split_off(platforms.len().min(1));
    let platform = platforms.pop();
    let closures = closures::closures(&cx, &file)?;
    let JointData {
        roles,
        clearance,
        stiffness,
        geometric_error,
        geometric_bounds,
        seed,
        groups: joint_groups,
    } = joints::joints(&cx, &file, &mut warnings)?;
    let (beams, link_groups) = links::beams(&cx, &file.links)?;
    // Joint entries, then link entries, then closure clearances (file order in each).
    let (closure_groups, joint_groups): (Vec<_>, Vec<_>) = joint_groups
        .into_iter()
        .partition(|g| g.kind == super::groups::GroupKind::Closure);
    let groups = [joint_groups, link_groups, closure_groups].concat();
    limits::beams(&cx, &beams)?;
    let workspace = workspace::workspace(&cx, file.workspace.as_ref(), &roles, &mut warnings)?;
    if platform.is_none()
        && workspace
            .axes
            .iter()
            .any(|a| matches!(a, super::GridAxis::Platform(..)))
    {
        return Err(cx.err(
            &["workspace", "prescribe"],
            "workspace.prescribe sets platform coordinates, but the file names no `platform:`; \
             add the frame whose coordinates are prescribed",
        ));
    }
    let gaps = workspace::gaps(file.branch_and_bound.as_ref());
    let requirements = workspace::requirements(file.requirements.as_ref());
    let mut model = Model {
        base,
        platform,
        extra_platforms,
        closures,
        roles,
        clearance,
        joint_stiffness: stiffness,
        geometric_error,
        geometric_bounds,
        population: population_spec(file.geometric_errors),
        beams,
        groups,
        workspace,
        gaps,
        requirements,
        seed,
        sources: Sources {
            sidecar: path.to_path_buf(),
            urdf,
        },
        warnings,
        tree,
        length: 1.0,
        closure_tolerance: super::ClosureTolerance::default_for(1.0),
    };
    model.length = super::placements::characteristic_length(&model);
    let couplings = super::couplings::closures(&at(text, path, &model.tree), &model)?;
    model.closures.extend(couplings);
    let play = motor_play_warnings(&model);
    model.warnings.extend(play);
    let default = super::ClosureTolerance::default_for(model.length);
    let spec = file.closure_tolerance.unwrap_or_default();
    model.closure_tolerance = super::ClosureTolerance {
        length: spec.length.unwrap_or(default.length),
        angle: spec.angle.unwrap_or(default.angle),
    };
    Ok(model)
}

/// A warning per actuated joint whose play along its axis is a rotation of 1 rad or more, or
/// a slide of the robot's characteristic length or more: the `axial_rotation: 10 rad` that
/// never binds on a passive joint is 10 rad of backlash on a motor.
fn motor_play_warnings(model: &Model) -> Vec<String> {
    model
        .actuated()
        .into_iter()
        .filter_map(|j| {
            let joint = &model.tree.joints[j];
            let c = model.clearance[j].as_ref()?;
            let (rot, slide) = match *c {
                super::Clearance::Axisymmetric {
                    axial_rotation,
                    axial_translation,
                    ..
                } => (axial_rotation, axial_translation),
                super::Clearance::Box(b) => (b[2], b[5]),
                super::Clearance::Ball {
                    axial_rotation,
                    radius,
                    ..
                } => (axial_rotation, radius),
            };
            let (value, unit, limit) = if joint.kind.is_rotational() {
                (rot, "rad", 1.0)
            } else {
                (slide, "m", model.length)
            };
            (value >= limit).then(|| {
                format!(
                    "actuated joint `{}` has {value} {unit} of play along its axis: on a motor \
                     that is backlash, and the error bounds will be that large; a large \
                     `axial_rotation` only never binds on a passive joint",
                    joint.name
                )
            })
        })
        .collect()
}

/// Where `keys` occur one after the other in `text` (each as a whole name,
/// outside comments): the position of the last one found, 1-based.
pub fn locate(text: &str, keys: &[&str]) -> Option<Location> {
    let mut from = 0;
    let mut found = None;
    for key in keys.iter().filter(|k| !k.is_empty()) {
        match find_token(text, from, key) {
            Some(pos) => {
                from = pos + key.len();
                found = Some(pos);
            }
            None => break,
        }
    }
    let pos = found?;
    let line_start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
    Some(Location {
        line: text[..pos].matches('\n').count() + 1,
        column: text[line_start..pos].chars().count() + 1,
    })
}

/// Byte offset of the first whole-name occurrence of `key` at or after `from`.
/// One forward pass: the start of the current line and whether a comment has
/// begun on it are carried along, so a long one-line (flow style) file with many
/// near misses costs no more than a scan.
fn find_token(text: &str, from: usize, key: &str) -> Option<usize> {
    let is_name = |c: char| c.is_alphanumeric() || matches!(c, '_' | '-' | '.');
    let mut start = from;
    let mut line_start = text[..from].rfind('\n').map_or(0, |i| i + 1);
    let (mut scanned, mut comment) = (line_start, false);
    while let Some(rel) = text.get(start..)?.find(key) {
        let pos = start + rel;
        let end = pos + key.len();
        if let Some(nl) = text[scanned..pos].rfind('\n') {
            (line_start, scanned, comment) = (scanned + nl + 1, scanned + nl + 1, false);
        }
        if !comment {
            let line = &text[line_start..pos];
            let lead = line.trim_start_matches([' ', '\t']).starts_with('#');
            let from = scanned.saturating_sub(1).max(line_start);
            comment = lead || text[from..pos].contains(" #");
        }
        scanned = pos;
        let before = text[..pos].chars().next_back();
        let after = text[end..].chars().next();
        if !before.is_some_and(is_name) && !after.is_some_and(is_name) && !comment {
            return Some(pos);
        }
        start = end;
    }
    None
}

/// `geometric_errors:` as the analyses read it (defaults: one draw, seed 0, uniform).
fn population_spec(g: Option<super::sidecar::GeomSettings>) -> super::PopulationSpec {
    let g = g.unwrap_or_default();
    super::PopulationSpec {
        mode: g.mode,
        draws: g.draws,
        distribution: g.distribution,
        seed: g.seed,
        error_draws: g.error_draws,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_names_are_cut_in_messages() {
        let long = "k".repeat(200_000);
        let m = shortened(&format!("unknown field `{long}`, expected one of `a`"));
        assert_eq!(
            m,
            format!("unknown field `{}…`, expected one of `a`", "k".repeat(40))
        );
    }

    #[test]
    fn locate_follows_keys_in_order_and_skips_comments() {
        let text = "# joints: j1\njoints:\n  j10: {}\n  \"j1\": {clearance: [1, 2]}\n";
        let at = locate(text, &["joints", "j1"]).unwrap();
        assert_eq!((at.line, at.column), (4, 4));
        assert_eq!(locate(text, &["nope"]), None);
    }

    #[test]
    fn unknown_field_gets_a_suggestion() {
        let m =
            "unknown field `radial_rotaton`, expected one of `radial_rotation`, `axial_rotation`";
        assert!(unknown_name_hint(m).contains("`radial_rotation`"));
    }
}
