//! Graphviz text of the tree with the closures drawn as dashed edges.

use super::Graph;
use crate::model::{JointRole, Model};

fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// `digraph` of the links (nodes) and joints (edges, labelled with name and role);
/// closures are dashed, undirected-looking edges labelled with their type.
pub fn dot(model: &Model, graph: &Graph) -> String {
    let tree = &model.tree;
    let mut out = format!(
        "digraph {} {{\n  rankdir=TB;\n  node [shape=box, fontsize=10];\n",
        quote(&tree.name)
    );
    let platform = model.platform.as_ref().map(|p| p.link);
    for (i, l) in tree.links.iter().enumerate() {
        let mut attrs = Vec::new();
        if i == model.base {
            attrs.push("style=bold".to_string());
        }
        if Some(i) == platform {
            attrs.push("style=filled, fillcolor=lightblue".to_string());
        }
        if let Some(leg) = graph.leg_of_link[i] {
            attrs.push(format!("tooltip={}", quote(&graph.legs[leg].name)));
        }
        out += &format!("  {} [{}];\n", quote(&l.name), attrs.join(", "));
    }
    for (j, joint) in tree.joints.iter().enumerate() {
        let role = match model.roles[j] {
            JointRole::Actuated => "actuated",
            JointRole::Passive => "passive",
            JointRole::Compliant => "compliant",
            JointRole::Fixed => "fixed",
        };
        let style = if model.roles[j] == JointRole::Actuated {
            ", penwidth=2"
        } else {
            ""
        };
        out += &format!(
            "  {} -> {} [label={}{style}];\n",
            quote(&tree.links[joint.parent].name),
            quote(&tree.links[joint.child].name),
            quote(&format!("{} ({role})", joint.name)),
        );
    }
    for (c, paths) in model.closures.iter().zip(&graph.closures) {
        let kind = c.kind.name();
        out += &format!(
            "  {} -> {} [style=dashed, dir=none, color=red, constraint=false, label={}];\n",
            quote(&tree.links[c.a.link].name),
            quote(&tree.links[c.b.link].name),
            quote(&format!(
                "{} {kind}: {}",
                c.name,
                paths.role.describe(graph)
            )),
        );
    }
    out + "}\n"
}
