//! The readable one-pose report of `analyze --at`.

use paratol::model::Model;
use paratol::problem::SourceSet;
use paratol::sweep::{ErrorBound, PoseRecord};

fn um(v: f64) -> String {
    format!("{:.4} µm", v * 1e6)
}

fn urad(v: f64) -> String {
    format!("{:.4} µrad", v * 1e6)
}

fn wrench(w: &nalgebra::Vector6<f64>) -> String {
    format!(
        "m = ({:.4e}, {:.4e}, {:.4e}) N·m, f = ({:.4e}, {:.4e}, {:.4e}) N",
        w[0], w[1], w[2], w[3], w[4], w[5]
    )
}

/// The worst-case configuration: the variables that are not zero, largest first,
/// in µm / µrad.
fn worst_case(b: &ErrorBound) -> String {
    let mut v: Vec<(&String, f64)> = b
        .names
        .iter()
        .zip(&b.worst)
        .map(|(n, &x)| (n, x))
        .filter(|(_, x)| x.abs() > 1e-12)
        .collect();
    v.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    v.iter()
        .take(16)
        .map(|(n, x)| {
            let angle = n.ends_with(":RX")
                || n.ends_with(":RY")
                || n.ends_with(":RZ")
                || n.starts_with("passive:");
            format!("      {n:<44} {}", if angle { urad(*x) } else { um(*x) })
        })
        .collect::<Vec<_>>()
        .join("\n")
}

pub fn print_pose(model: &Model, r: &PoseRecord, set: SourceSet, at: &str) {
    out!("pose {at} (sources: {})", set.name());
    let Some(a) = &r.analysis else {
        let res = r.assembly.as_ref().map_or(String::new(), |a| {
            format!(
                ": residual {:.3e} m, {:.3e} rad",
                a.residual_m, a.residual_rad
            )
        });
        out!("  unreachable: the nominal closures cannot be solved here{res}");
        return;
    };
    if let Some(asm) = &r.assembly {
        let q: Vec<String> = model
            .actuated()
            .iter()
            .filter_map(|&j| {
                model.tree.joints[j].q_index.map(|i| {
                    let joint = &model.tree.joints[j];
                    format!("{} = {:.6} {}", joint.name, asm.q[i], joint.kind.unit())
                })
            })
            .collect();
        out!(
            "  nominal assembly: residual {:.2e} m, {:.2e} rad; {}",
            asm.residual_m,
            asm.residual_rad,
            q.join(", ")
        );
    }
    out!(
        "  assembly margin t* = {} ({}) — {}",
        a.assembly_margin,
        a.assembly_status,
        if a.assembles {
            "assembles with rigid links"
        } else {
            "does NOT assemble with rigid links"
        }
    );
    out!(
        "  minimum assembly energy E* = {:.6e} J ({})",
        a.energy,
        a.energy_status
    );
    if let Some(h) = &a.held {
        out!(
            "  held elastic state: ½(δe − δe_exact)ᵀK(δe − δe_exact) ≤ {:.3e} J (proven); \
             the bounds below are certified for that state (pose status {})",
            h.state_error,
            a.status()
        );
    }
    out!(
        "  platform wrench (closures on the platform): {}",
        wrench(&a.platform_wrench)
    );
    out!(
        "  paper's Eq. (26) w_p:                        {}",
        wrench(&a.paper_wrench)
    );
    for (c, w) in model.closures.iter().zip(&a.closure_wrenches) {
        if w.amax() > 0.0 {
            out!("    closure {:<28} {}", c.name, wrench(w));
        }
    }
    for (link, s) in &a.beam_stress {
        out!(
            "  beam {:<30} peak von Mises {:.4} MPa",
            model.tree.links[*link].name,
            s * 1e-6
        );
    }
    let in_unit: fn(f64) -> String = urad;
    let bounds = [
        ("orientation", &a.orientation, in_unit),
        ("position", &a.position, um),
    ];
    for (what, b, unit) in bounds {
        out!(
            "  max {what} error: {} ≤ max ≤ {} ({}, {} SOCPs)",
            unit(b.lb),
            unit(b.ub),
            b.status,
            b.socps
        );
        if !b.worst.is_empty() {
            out!("    worst case, largest variables:\n{}", worst_case(b));
        }
    }
    if !a.effectors.is_empty() {
        out!("  per end effector (the bounds above are the maxima over them):");
    }
    for e in &a.effectors {
        let (o, p) = (&e.orientation, &e.position);
        out!(
            "    {:<24} orientation {} ≤ max ≤ {} ({}); position {} ≤ max ≤ {} ({})",
            e.name,
            urad(o.lb),
            urad(o.ub),
            o.status,
            um(p.lb),
            um(p.ub),
            p.status
        );
    }
    if let Some(w) = &a.worst {
        print_worst(w, in_unit);
    }
    let t = &a.timings;
    out!(
        "  time: model {:.2} ms, assembly {:.2} ms, energy {:.2} ms, orientation {:.2} ms, position {:.2} ms",
        t.model * 1e3,
        t.assembly * 1e3,
        t.energy * 1e3,
        t.orientation * 1e3,
        t.position * 1e3
    );
}

/// The worst case over the geometric-error box at one pose (the figures above are the
/// single draw's).
fn print_worst(w: &paratol::analysis::worst::WorstPose, in_unit: fn(f64) -> String) {
    let m = &w.margin;
    out!(
        "  worst case over the geometric-error box (the figures above are the single draw):\n    \
         t*_max in [{}, {}] ({}, {} solves, {} faces) — every robot assembles: {}",
        m.lb,
        m.ub,
        m.status,
        m.socps,
        m.faces,
        m.every_robot().name()
    );
    let covers = paratol::report::results_worst::error_robots(w);
    for (what, b, unit) in [
        ("orientation", &w.orientation, in_unit),
        ("position", &w.position, um as fn(f64) -> String),
    ] {
        out!(
            "    max {what} error over the {}: {} ≤ max ≤ {} ({}, {} SOCPs)",
            covers.replace('_', " "),
            unit(b.lb),
            unit(b.ub),
            b.status,
            b.socps
        );
    }
    out!(
        "    worst robot written out by --out as worst_robot.yaml ({:.2} s)",
        w.seconds
    );
}
