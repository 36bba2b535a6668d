//! `paratol init URDF [--out SIDECAR] [--force]`: write a starter tolerance file
//! (the library proposes and renders it; this only picks the path and writes it
//! whole, never over an existing file unless asked).

use std::path::{Component, Path, PathBuf};

use anyhow::{bail, Context};

use paratol::init::{propose_closing, yaml};
use paratol::model::Tree;

use super::Outcome;

/// `to` relative to folder `from` (both made absolute first); `to` itself when
/// they share no prefix.
fn relative(from: &Path, to: &Path) -> PathBuf {
    let (Ok(from), Ok(to)) = (std::path::absolute(from), std::path::absolute(to)) else {
        return to.to_path_buf();
    };
    fn norm(p: &Path) -> Vec<Component<'_>> {
        let mut v: Vec<Component> = Vec::new();
        for c in p.components() {
            match c {
                Component::CurDir => {}
                Component::ParentDir if matches!(v.last(), Some(Component::Normal(_))) => {
                    v.pop();
                }
                c => v.push(c),
            }
        }
        v
    }
    let (f, t) = (norm(&from), norm(&to));
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return to;
    }
    let mut rel = PathBuf::new();
    for _ in common..f.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c.as_os_str());
    }
    rel
}

pub fn run(urdf: &Path, out: Option<&Path>, force: bool, close: &[String]) -> Outcome {
    let pairs = close
        .iter()
        .map(|c| match c.split_once('~') {
            Some((a, b)) if !a.is_empty() && !b.is_empty() => Ok((a.to_string(), b.to_string())),
            _ => Err(anyhow::anyhow!(
                "--close `{c}`: expected two frame names as A~B"
            )),
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let text = std::fs::read_to_string(urdf)
        .with_context(|| format!("{}: cannot read", urdf.display()))?;
    let tree = Tree::from_urdf_str(&text, urdf)?;
    let target = out.map_or_else(|| urdf.with_extension("yaml"), Path::to_path_buf);
    if target.exists() && !force {
        bail!(
            "{}: already exists; pass --force to replace it, or --out another path",
            target.display()
        );
    }
    let folder = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let robot = relative(folder, urdf);
    let urdf_name = urdf.file_name().map_or_else(
        || urdf.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let proposal = propose_closing(tree, &text, &pairs).map_err(|e| anyhow::anyhow!("{e}"))?;
    let body = yaml::render(&proposal, &robot.to_string_lossy(), &urdf_name);
    paratol::report::write_atomic(&target, body.as_bytes())?;
    let m = &proposal.mobility;
    let opt = |v: Option<usize>| v.map_or("n/a".to_string(), |v| v.to_string());
    out!(
        "wrote {}: {} closures, platform {}, {} actuated; dof {}, mobility {}, locked {}{}",
        target.display(),
        proposal.closures.len(),
        proposal
            .platform
            .as_ref()
            .map_or("none".into(), |(l, _)| format!(
                "`{}`",
                proposal.model.tree.links[*l].name
            )),
        proposal.actuated.len(),
        m.dof,
        opt(m.mobility),
        opt(m.locked_mobility),
        if proposal.converged {
            ""
        } else {
            "; WARNING: the loops do not close from q = 0"
        }
    );
    Ok(proposal.converged)
}
