//! What the energy solution says about loads: the wrench through each closure and on
//! the platform, the paper's Eq. (23)–(26) figure, and the peak stress in each beam.

use nalgebra::{DMatrix, DVector, Vector3, Vector6};

use crate::graph::{Graph, LoopRole};
use crate::kin::Data;
use crate::linear::{Layout, LinearModel, SourceKind};
use crate::model::{beam::peak_von_mises, Model};

/// Moves a wrench [m; f] given at point `from` to point `to` (base axes).
pub fn wrench_at(w: &Vector6<f64>, from: &Vector3<f64>, to: &Vector3<f64>) -> Vector6<f64> {
    let f = w.fixed_rows::<3>(3).into_owned();
    let m = w.fixed_rows::<3>(0).into_owned() + (from - to).cross(&f);
    Vector6::new(m.x, m.y, m.z, f.x, f.y, f.z)
}

/// Per-closure wrenches from the duals of the closure rows (Clarabel: Px + q + Aᵀz = 0,
/// so the dual of `δx_a − δx_b = …` is the wrench side a exerts on side b).
pub fn closure_wrenches(
    model: &Model,
    lin: &LinearModel,
    duals: &DVector<f64>,
) -> Vec<Vector6<f64>> {
    model
        .closures
        .iter()
        .zip(&lin.closure_offsets)
        .zip(&lin.closure_selection)
        .map(|((c, &row), sel)| {
            // Row i of the closure is s_i · [δθ; δp]: its dual z_i is the wrench
            // component along s_i, so the wrench is Sᵀ z (identity for a weld).
            let z = duals.rows(row, c.kind.rows());
            Vector6::from_iterator((sel.transpose() * z).iter().copied())
        })
        .collect()
}

/// Sum of the wrenches that the closures with one end on the platform body exert
/// on the platform, at the platform origin.
pub fn platform_wrench(
    model: &Model,
    graph: &Graph,
    lin: &LinearModel,
    w: &[Vector6<f64>],
) -> Vector6<f64> {
    let Some(p) = &model.platform else {
        return Vector6::zeros();
    };
    let body = crate::graph::rigid_body(model, p.link);
    let mut total = Vector6::zeros();
    for (k, c) in model.closures.iter().enumerate() {
        if !matches!(
            graph.closures[k].role,
            LoopRole::LegToPlatform(_) | LoopRole::PlatformToBase
        ) {
            continue;
        }
        let sign = match (body[c.a.link], body[c.b.link]) {
            (false, true) => 1.0,
            (true, false) => -1.0,
            _ => continue,
        };
        total += wrench_at(&(w[k] * sign), &lin.closure_points[k], &lin.platform_point);
    }
    total
}

/// The paper's Eqs. (23)–(26): for each leg's end-effector path,
/// w = (M K⁻¹ Mᵀ)⁻¹ M δ for the link flexibilities and the joint elasticities on it,
/// summed over the legs at the platform origin. Pseudo-inverse where M K⁻¹ Mᵀ is singular.
pub fn paper_wrench(
    model: &Model,
    graph: &Graph,
    data: &Data,
    layout: &Layout,
    elastic: &DVector<f64>,
) -> Vector6<f64> {
    let Some(p) = &model.platform else {
        return Vector6::zeros();
    };
    if elastic.amax() == 0.0 {
        return Vector6::zeros();
    }
    let o_p = data.frame(p).translation.vector;
    let body = crate::graph::rigid_body(model, p.link);
    // One end-effector frame (its link) per leg.
    let mut ends: Vec<usize> = Vec::new();
    if graph.leg_of_link[p.link].is_some() {
        ends.push(p.link);
    }
    for (k, c) in model.closures.iter().enumerate() {
        if let LoopRole::LegToPlatform(leg) = graph.closures[k].role {
            let link = if body[c.a.link] { c.b.link } else { c.a.link };
            if graph.leg_of_link[p.link] != Some(leg)
                && !ends.iter().any(|&l| graph.leg_of_link[l] == Some(leg))
            {
                ends.push(link);
            }
        }
    }
    let mut total = Vector6::zeros();
    for link in ends {
        for kind in [SourceKind::Flexibility, SourceKind::Elasticity] {
            let on_path: Vec<usize> = layout
                .of_kind(kind)
                .filter(|&i| layout.vars[i].moves(model, link))
                .collect();
            if on_path.is_empty() {
                continue;
            }
            let mut m = DMatrix::zeros(6, 6 * on_path.len());
            let mut kinv = DMatrix::zeros(6 * on_path.len(), 6 * on_path.len());
            let mut d = DVector::zeros(6 * on_path.len());
            for (k, &i) in on_path.iter().enumerate() {
                let s = layout.vars[i];
                m.view_mut((0, 6 * k), (6, 6))
                    .copy_from(&s.block(model, data, &o_p));
                let stiff = match kind {
                    SourceKind::Flexibility => model.beams[s.at].as_ref().map(|b| b.stiffness),
                    _ => model.joint_stiffness[s.at],
                }
                .expect("elastic source has a stiffness");
                let inv = stiff.try_inverse().unwrap_or_else(nalgebra::Matrix6::zeros);
                kinv.view_mut((6 * k, 6 * k), (6, 6)).copy_from(&inv);
                d.rows_mut(6 * k, 6)
                    .copy_from(&elastic.rows(layout.offsets[i], 6));
            }
            let c = &m * &kinv * m.transpose();
            let cinv = c
                .clone()
                .pseudo_inverse(1e-12 * c.norm())
                .unwrap_or_else(|_| DMatrix::zeros(6, 6));
            let w = cinv * (&m * d);
            total += Vector6::from_iterator(w.iter().copied());
        }
    }
    total
}

pub fn beam_stress(model: &Model, layout: &Layout, elastic: &DVector<f64>) -> Vec<(usize, f64)> {
    layout
        .of_kind(SourceKind::Flexibility)
        .filter_map(|i| {
            let s = layout.vars[i];
            let beam = model.beams[s.at].as_ref()?;
            beam.section?;
            let d = Vector6::from_iterator(elastic.rows(layout.offsets[i], 6).iter().copied());
            Some((s.at, peak_von_mises(beam, &d)))
        })
        .collect()
}
