//! Closure patterns: a `closures:` entry whose `a` is a glob pattern (`*`, `?`)
//! stands for one closure per frame that `a` matches; the text each wildcard of
//! `a` matched fills the same wildcard of `b` (and of `name`, when it has them):
//! `{a: "leg*_tip", b: "platform_leg*"}` pairs `leg1_tip` with `platform_leg1`,
//! `leg2_tip` with `platform_leg2`, … The top-level `closing_frames: TYPE` asks
//! for the onshape-to-robot / placo convention: every `closing_<name>_1` frame
//! closes on `closing_<name>_2`, as `{a: "closing_*_1", b: "closing_*_2", type: TYPE}`.

use crate::error::Result;
use crate::model::load::keys::is_pattern;
use crate::model::load::Ctx;
use crate::model::sidecar::{ClosureSpec, SidecarFile};

/// The file's closure entries with every pattern entry expanded, in file order
/// (each pattern's closures in tree order of frame `a`), then the `closing_frames` pairs.
pub(super) fn expand(cx: &Ctx, file: &SidecarFile) -> Result<Vec<ClosureSpec>> {
    let mut out = Vec::new();
    for c in &file.closures {
        if c.gazebo.is_some() {
            out.extend(crate::model::gazebo::expand(cx, c)?);
        } else if c.a.is_empty() || c.b.is_empty() {
            return Err(cx.err(
                &["closures"],
                "closures: an entry needs both `a` and `b` (two frames), or `gazebo: NAME` (an SDF \
                 joint of the URDF's <gazebo> blocks)",
            ));
        } else if is_pattern(&c.a) || is_pattern(&c.b) {
            out.extend(expand_one(cx, c, "closures")?);
        } else {
            out.push(c.clone());
        }
    }
    if let Some(kind) = file.closing_frames {
        let rule = ClosureSpec {
            a: "closing_*_1".into(),
            b: "closing_*_2".into(),
            kind,
            offset_a: None,
            offset_b: None,
            name: None,
            axis: None,
            clearance: None,
            gazebo: None,
        };
        out.extend(expand_one(cx, &rule, "closing_frames")?);
    }
    Ok(out)
}

/// Frame names of the tree (links, then joints not already named as links).
fn frame_names<'a>(cx: &Ctx<'a>) -> Vec<&'a str> {
    let tree = cx.tree;
    let mut names: Vec<&str> = tree.links.iter().map(|l| l.name.as_str()).collect();
    for j in &tree.joints {
        if !names.contains(&j.name.as_str()) {
            names.push(j.name.as_str());
        }
    }
    names
}

fn expand_one(cx: &Ctx, c: &ClosureSpec, key: &str) -> Result<Vec<ClosureSpec>> {
    let wild = |s: &str| s.chars().filter(|&ch| ch == '*' || ch == '?').count();
    let at = [key, c.a.as_str()];
    if wild(&c.b) != wild(&c.a) {
        return Err(cx.err(
            &at,
            format!(
                "{key}: `b: {}` has {} wildcards but `a: {}` has {}; each wildcard of `b` takes \
                 the text matched by the same wildcard of `a`",
                c.b,
                wild(&c.b),
                c.a,
                wild(&c.a)
            ),
        ));
    }
    let names = frame_names(cx);
    let mut out = Vec::new();
    for name in &names {
        let Some(caps) = captures(&c.a, name) else {
            continue;
        };
        let b = fill(&c.b, &caps);
        if !names.contains(&b.as_str()) {
            return Err(cx.err(
                &at,
                format!(
                    "{key}: `{name}` matches `a: {}`, but its partner `{b}` (from `b: {}`) is \
                     no link or joint of the robot",
                    c.a, c.b
                ),
            ));
        }
        let mut one = c.clone();
        one.a = name.to_string();
        one.b = b;
        one.name = c.name.as_ref().map(|n| fill(n, &caps));
        out.push(one);
    }
    if out.is_empty() {
        return Err(cx.err(
            &at,
            format!("{key}: pattern `{}` matches no link or joint", c.a),
        ));
    }
    Ok(out)
}

/// The texts the wildcards of `pattern` match in `name` (`*` shortest first), or None.
pub fn captures(pattern: &str, name: &str) -> Option<Vec<String>> {
    fn go(p: &[char], n: &[char], out: &mut Vec<String>) -> bool {
        match p.split_first() {
            None => n.is_empty(),
            Some(('*', rest)) => (0..=n.len()).any(|k| {
                out.push(n[..k].iter().collect());
                go(rest, &n[k..], out) || {
                    out.pop();
                    false
                }
            }),
            Some(('?', rest)) => {
                let Some((first, tail)) = n.split_first() else {
                    return false;
                };
                out.push(first.to_string());
                go(rest, tail, out) || {
                    out.pop();
                    false
                }
            }
            Some((c, rest)) => n.first() == Some(c) && go(rest, &n[1..], out),
        }
    }
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    let mut out = Vec::new();
    go(&p, &n, &mut out).then_some(out)
}

/// `pattern` with its wildcards replaced, in order, by `caps` (extra wildcards kept).
fn fill(pattern: &str, caps: &[String]) -> String {
    let mut k = 0;
    let mut out = String::new();
    for ch in pattern.chars() {
        if (ch == '*' || ch == '?') && k < caps.len() {
            out.push_str(&caps[k]);
            k += 1;
        } else {
            out.push(ch);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn captures_follow_the_wildcards() {
        assert_eq!(captures("leg*_tip", "leg12_tip"), Some(vec!["12".into()]));
        assert_eq!(
            captures("closing_*_1", "closing_knee_a_1"),
            Some(vec!["knee_a".into()])
        );
        assert_eq!(captures("l?g*", "leg2"), Some(vec!["e".into(), "2".into()]));
        assert_eq!(captures("leg*_tip", "leg1_top"), None);
        assert_eq!(fill("platform_leg*", &["3".into()]), "platform_leg3");
    }
}
