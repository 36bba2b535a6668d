//! Which tolerance to change: the contribution of each tolerance group
//! ([`crate::model::groups`]) to the worst-case orientation error, position error and
//! assembly margin of a swept design.
//!
//! # What is computed
//!
//! Scale group g's tolerances by s_g (clearance bounds and geometric-error screws).
//! Its contribution to a figure F is `s_g ∂F/∂s_g` at s = 1: the change of F per relative
//! change of the group's tolerances, in F's unit (a contribution of 3 µm to a 10 µm
//! position bound: tightening the group by 10 % lowers the bound by about 0.3 µm). The
//! share is contribution / F.
//!
//! F is a maximum over the grid, and at each pose a maximum over directions; both are
//! handled by the envelope (Danskin) argument: where the maximiser is unique the
//! derivative of a maximum is the derivative of the maximised function at the maximiser.
//! So the worst pose of the sweep is kept, and there, with v* the worst error vector
//! found by the certified bound and û = v*/‖v*‖,
//! `h(s) = max_{x ∈ S(s)} û·v(x)` — the support function, one convex SOCP — obeys
//! h ≤ F and h = F at s = 1 (to the bound's gap), hence ∂F/∂s_g = ∂h/∂s_g. The assembly
//! margin t* is itself the value of a convex SOCP.
//!
//! # Why central differences of tightly solved convex values, not the duals
//!
//! Both are exact for a convex value that is differentiable. The difference is chosen:
//! 1. outside the assembly zone (sources `all`) the set S holds the energy solution
//!    δe*(s), which moves with s through the *argmin* of the energy problem: a dual
//!    sensitivity zᵀ(∂A x − ∂b) of the support SOCP misses that term, and getting it
//!    from duals needs the derivative of the energy problem's KKT system. Re-solving the
//!    energy problem at s ± ε includes it exactly;
//! 2. the problems the bound solves are row-reduced, have their passive motions
//!    eliminated and are rescaled for the solver: re-building them through the same code
//!    differentiates exactly the problem whose value the bound certifies, with no second
//!    derivation of ∂A, ∂b through those maps to keep in step;
//! 3. at a degenerate optimum the interior-point dual is one subgradient among many,
//!    whereas the backward and forward differences are both reported
//!    ([`Contribution::backward`], [`Contribution::forward`]): where they differ the
//!    figure has a kink in that group and the central value is their mean.
//!
//! The step is ε = [`STEP`] (relative): h and t* are solved to [`at_pose::TIGHT`]
//! relative accuracy, so rounding adds ~1e-12/1e-3 = 1e-9 of F to a contribution, while
//! the truncation error of a central difference is O(ε²) = 1e-6 of the curvature term.
//! Cost: 2 re-solves per group with tolerances and per distinct worst pose (one assembly
//! SOCP, one energy solve outside the assembly zone, one support SOCP per error figure),
//! against thousands of SOCPs for the sweep.
//!
//! # Checks
//!
//! The problems are positively homogeneous of degree 1 in (clearances, geometric errors)
//! together: scaling every tolerance by λ scales S, δe* and the error vectors by λ. So the
//! error contributions sum to h(û) ≈ F when the groups hold every tolerance (Euler); a
//! closure mismatch left by a CAD export (`closure_tolerance`) is a geometric error of no
//! group, and [`FigureSensitivity::sum`] then falls short by its part. t* is homogeneous
//! of degree 0 (degree −1 in the clearances, +1 in the geometric errors): its
//! contributions sum to 0. `tests/contributors.rs` checks both, and each contribution
//! against central differences of full certified re-runs with the group scaled by 1 ± 1 %.

pub mod at_pose;
#[cfg(feature = "plots")]
pub mod chart;
mod differences;
pub mod table;
mod types;
mod worst;

use crate::analysis::PoseSettings;
use crate::analysis::Robot;
use crate::kin::{forward_kinematics, Data};
use crate::sweep::SweepResult;
use crate::Result;

pub use table::{csv_text, read_csv, rows, write_csv, ContributorRow, CSV_HEADER};
pub use types::{
    Contribution, Contributions, Figure, FigureOutcome, FigureSensitivity, GroupContribution,
};

/// Relative step ε of the central differences: s = 1 ± ε.
pub const STEP: f64 = 1e-3;

/// The contributions of every tolerance group of `robot.model` to the figures of `sweep`
/// (run
/// with `settings`, whose source set is used). Only the worst poses are re-solved: per
/// group with tolerances and per distinct worst pose, two scaled re-solves.
pub fn contributions(
    robot: &Robot,
    sweep: &SweepResult,
    settings: &PoseSettings,
) -> Result<Contributions> {
    // The scaled models share the layout: scaling changes values, not which sources exist.
    let (model, layout) = (&robot.model, &robot.layout);
    let mut figures: Vec<FigureSensitivity> = Figure::ALL
        .iter()
        .map(|&f| worst::worst(f, sweep, model))
        .collect();
    let mut groups: Vec<GroupContribution> = model
        .groups
        .iter()
        .map(|g| GroupContribution {
            group: g.name.clone(),
            kind: g.kind,
            members: g.members.clone(),
            has_tolerances: g.has_tolerances(),
            clearances: !g.clearance.is_empty(),
            orientation: None,
            position: None,
            assembly_margin: None,
        })
        .collect();
    let tight = at_pose::tight(settings);
    let mut socps = 0;
    let mut poses: Vec<usize> = figures.iter().filter_map(|f| f.pose).collect();
    poses.sort_unstable();
    poses.dedup();
    for p in poses {
        let at: Vec<usize> = (0..figures.len())
            .filter(|&k| {
                figures[k].pose == Some(p) && figures[k].outcome == FigureOutcome::Computed
            })
            .collect();
        if at.is_empty() {
            continue;
        }
        let Some(assembly) = sweep.records[p].assembly.as_ref() else {
            continue;
        };
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, &assembly.q);
        worst::sharpen(model, layout, &data, &tight, &mut figures, &at, &mut socps)?;
        let at: Vec<usize> = at
            .into_iter()
            .filter(|&k| figures[k].outcome == FigureOutcome::Computed)
            .collect();
        let asked: Vec<(Figure, Option<[f64; 3]>, usize)> = at
            .iter()
            .map(|&k| (figures[k].figure, figures[k].direction, figures[k].effector))
            .collect();
        let values = differences::scaled_values(model, layout, &data, &tight, &asked, &mut socps)?;
        for (i, &k) in at.iter().enumerate() {
            differences::finish(&mut figures[k], &mut groups, &values, i);
        }
    }
    for f in &figures {
        if f.outcome == FigureOutcome::Zero {
            groups
                .iter_mut()
                .for_each(|g| g.set(f.figure, Some(Contribution::ZERO)));
        }
    }
    Ok(Contributions {
        sources: settings.sources.name().to_string(),
        step: STEP,
        figures,
        groups,
        socps,
    })
}
