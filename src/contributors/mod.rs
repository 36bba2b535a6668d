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
pub mod table;

use rayon::prelude::*;
use serde::Serialize;

use crate::kin::{forward_kinematics, Data};
use crate::linear::Layout;
use crate::model::{scaled, GroupKind, Model};
use crate::problem::ErrorPart;
use crate::solve::BoundStatus;
use crate::sweep::{PoseAnalysis, PoseSettings, SweepResult};
use crate::Result;
use at_pose::{scaled_pose, support_value, tight, Failure};

pub use table::{csv_text, top_contributor, write_csv, CSV_HEADER};

/// Relative step ε of the central differences: s = 1 ± ε.
pub const STEP: f64 = 1e-3;

/// The figures a group contributes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Figure {
    /// Max orientation error UB, rad.
    Orientation,
    /// Max position error UB, m.
    Position,
    /// Max assembly margin t* (dimensionless).
    AssemblyMargin,
}

impl Figure {
    pub const ALL: [Figure; 3] = [
        Figure::Orientation,
        Figure::Position,
        Figure::AssemblyMargin,
    ];

    /// `orientation`, `position`, `assembly_margin` (the names of `TopContributor`).
    pub fn name(self) -> &'static str {
        match self {
            Figure::Orientation => "orientation",
            Figure::Position => "position",
            Figure::AssemblyMargin => "assembly_margin",
        }
    }

    fn part(self) -> Option<ErrorPart> {
        match self {
            Figure::Orientation => Some(ErrorPart::Orientation),
            Figure::Position => Some(ErrorPart::Position),
            Figure::AssemblyMargin => None,
        }
    }
}

/// Whether a figure's contributions were computed.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "outcome", content = "why")]
pub enum FigureOutcome {
    /// Every group's contribution computed.
    Computed,
    /// The figure is zero (t* = 0, or an error bound within its gap of 0): every
    /// contribution is 0.
    Zero,
    /// No reachable pose gives the figure.
    NoPose,
    /// The worst pose's bound is not certified: its maximiser is not known well enough.
    NotCertified(String),
    /// The figure is +∞ (t* = ∞ or a singular pose): no derivative.
    Infinite,
    /// A re-solve at a scaled tolerance failed.
    Failed(String),
}

/// One figure: its value, where it occurs, and how its contributions came out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FigureSensitivity {
    pub figure: Figure,
    /// F: the certified UB (errors) or t* at the worst pose.
    pub value: Option<f64>,
    /// Index of the worst pose in the sweep's records.
    pub pose: Option<usize>,
    /// Its grid coordinates (results.csv names, SI).
    pub at: Vec<(String, f64)>,
    /// û, the worst direction (base axes; errors only).
    pub direction: Option<[f64; 3]>,
    /// The value differentiated at s = 1: h(û) (≈ F within the gap) or t*.
    pub support: Option<f64>,
    /// Σ of the contributions (Euler: = `support` for errors when every tolerance is in a
    /// group, 0 for t*).
    pub sum: Option<f64>,
    pub outcome: FigureOutcome,
}

/// One group's contribution to one figure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Contribution {
    /// s ∂F/∂s (central difference), in the figure's unit.
    pub value: f64,
    /// value / F (0 when F = 0).
    pub share: f64,
    /// The one-sided differences (F(1) − F(1 − ε))/ε and (F(1 + ε) − F(1))/ε: equal to
    /// `value` where F is smooth in the group, apart at a kink.
    pub backward: f64,
    pub forward: f64,
}

/// One group's contributions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupContribution {
    pub group: String,
    pub kind: GroupKind,
    pub members: Vec<String>,
    /// False for a group without clearance or geometric error (stiffness only): its
    /// contributions are 0 by definition.
    pub has_tolerances: bool,
    pub orientation: Option<Contribution>,
    pub position: Option<Contribution>,
    pub assembly_margin: Option<Contribution>,
}

impl GroupContribution {
    pub fn of(&self, f: Figure) -> Option<&Contribution> {
        match f {
            Figure::Orientation => self.orientation.as_ref(),
            Figure::Position => self.position.as_ref(),
            Figure::AssemblyMargin => self.assembly_margin.as_ref(),
        }
    }

    fn set(&mut self, f: Figure, c: Option<Contribution>) {
        match f {
            Figure::Orientation => self.orientation = c,
            Figure::Position => self.position = c,
            Figure::AssemblyMargin => self.assembly_margin = c,
        }
    }
}

/// The contributions of one design and source set (the rows of `contributors.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Contributions {
    /// `all` or `clearances`.
    pub sources: String,
    /// ε of the central differences.
    pub step: f64,
    /// In [`Figure::ALL`] order.
    pub figures: Vec<FigureSensitivity>,
    /// In the model's group order.
    pub groups: Vec<GroupContribution>,
    /// SOCPs solved for the contributions.
    pub socps: usize,
}

impl Contributions {
    pub fn figure(&self, f: Figure) -> &FigureSensitivity {
        &self.figures[Figure::ALL.iter().position(|&x| x == f).unwrap_or(0)]
    }
}

/// The contributions of every tolerance group of `model` to the figures of `sweep` (run
/// with `settings`, whose source set is used). Only the worst poses are re-solved: per
/// group with tolerances and per distinct worst pose, two scaled re-solves.
pub fn contributions(
    model: &Model,
    sweep: &SweepResult,
    settings: &PoseSettings,
) -> Result<Contributions> {
    let mut figures: Vec<FigureSensitivity> = Figure::ALL
        .iter()
        .map(|&f| worst(f, sweep, model))
        .collect();
    let mut groups: Vec<GroupContribution> = model
        .groups
        .iter()
        .map(|g| GroupContribution {
            group: g.name.clone(),
            kind: g.kind,
            members: g.members.clone(),
            has_tolerances: g.has_tolerances(),
            orientation: None,
            position: None,
            assembly_margin: None,
        })
        .collect();
    let layout = Layout::new(model);
    let tight = tight(settings);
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
        sharpen(model, &layout, &data, &tight, &mut figures, &at, &mut socps)?;
        let at: Vec<usize> = at
            .into_iter()
            .filter(|&k| figures[k].outcome == FigureOutcome::Computed)
            .collect();
        let asked: Vec<(Figure, Option<[f64; 3]>)> = at
            .iter()
            .map(|&k| (figures[k].figure, figures[k].direction))
            .collect();
        let values = scaled_values(model, &layout, &data, &tight, &asked, &mut socps)?;
        for (i, &k) in at.iter().enumerate() {
            finish(&mut figures[k], &mut groups, &values, i);
        }
    }
    for f in &figures {
        if f.outcome == FigureOutcome::Zero {
            let zero = Contribution {
                value: 0.0,
                share: 0.0,
                backward: 0.0,
                forward: 0.0,
            };
            groups.iter_mut().for_each(|g| g.set(f.figure, Some(zero)));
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

/// Replaces the error figures' directions (among `at`) by [`at_pose::refine_direction`]'s.
fn sharpen(
    model: &Model,
    layout: &Layout,
    data: &Data,
    settings: &PoseSettings,
    figures: &mut [FigureSensitivity],
    at: &[usize],
    socps: &mut usize,
) -> Result<()> {
    let needs = |f: &FigureSensitivity| f.figure.part().is_some() && f.direction.is_some();
    if !at.iter().any(|&k| needs(&figures[k])) {
        return Ok(());
    }
    let base = match scaled_pose(model.clone(), layout, data, settings, socps)? {
        Ok(b) => b,
        Err(e) => {
            for &k in at {
                figures[k].outcome =
                    FigureOutcome::Failed(format!("at the unscaled tolerances: {e}"));
            }
            return Ok(());
        }
    };
    for &k in at {
        let (Some(part), Some(u)) = (figures[k].figure.part(), figures[k].direction) else {
            continue;
        };
        match at_pose::refine_direction(&base, layout, settings, part, u, socps)? {
            Ok((u, _)) => figures[k].direction = Some(u),
            Err(e) => figures[k].outcome = FigureOutcome::Failed(e.to_string()),
        }
    }
    Ok(())
}

/// Per job (base, then group × (1 − ε, 1 + ε)), the value of each asked figure.
struct Values {
    base: Vec<std::result::Result<f64, Failure>>,
    /// Per model group: None without tolerances, else (at 1 − ε, at 1 + ε).
    scaled: Vec<Option<[Vec<std::result::Result<f64, Failure>>; 2]>>,
}

/// Re-solves the asked figures at s = 1 and with each group scaled by 1 ± [`STEP`].
fn scaled_values(
    model: &Model,
    layout: &Layout,
    data: &Data,
    settings: &PoseSettings,
    asked: &[(Figure, Option<[f64; 3]>)],
    socps: &mut usize,
) -> Result<Values> {
    let mut jobs: Vec<(usize, f64)> = vec![(usize::MAX, 1.0)];
    for (g, group) in model.groups.iter().enumerate() {
        if group.has_tolerances() {
            jobs.push((g, 1.0 - STEP));
            jobs.push((g, 1.0 + STEP));
        }
    }
    let out: Vec<Result<(Vec<std::result::Result<f64, Failure>>, usize)>> = jobs
        .par_iter()
        .map(|&(g, factor)| {
            let m = scaled(model, g, factor);
            let mut n = 0;
            let values = match scaled_pose(m, layout, data, settings, &mut n)? {
                Err(f) => vec![Err(f); asked.len()],
                Ok(s) => {
                    let mut v = Vec::with_capacity(asked.len());
                    for &(figure, dir) in asked {
                        v.push(match (figure.part(), dir) {
                            (Some(part), Some(u)) => {
                                support_value(&s, layout, settings, part, u, &mut n)?
                            }
                            _ if s.margin.is_finite() => Ok(s.margin),
                            _ => Err(Failure::Margin(format!("t* = {}", s.margin))),
                        });
                    }
                    v
                }
            };
            Ok((values, n))
        })
        .collect();
    let mut results = Vec::with_capacity(out.len());
    for r in out {
        let (v, n) = r?;
        *socps += n;
        results.push(v);
    }
    let mut it = results.into_iter();
    let base = it.next().unwrap_or_default();
    let scaled = model
        .groups
        .iter()
        .map(|group| {
            group.has_tolerances().then(|| {
                let lo = it.next().unwrap_or_default();
                let hi = it.next().unwrap_or_default();
                [lo, hi]
            })
        })
        .collect();
    Ok(Values { base, scaled })
}

/// Fills the contributions of figure `f` (the `i`-th asked at its pose).
fn finish(f: &mut FigureSensitivity, groups: &mut [GroupContribution], values: &Values, i: usize) {
    let value = f.value.unwrap_or(f64::NAN);
    let h0 = match &values.base[i] {
        Ok(h) => *h,
        Err(e) => {
            f.outcome = FigureOutcome::Failed(format!("at the unscaled tolerances: {e}"));
            return;
        }
    };
    let mut made = Vec::with_capacity(groups.len());
    for s in &values.scaled {
        let Some([lo, hi]) = s else {
            made.push(Contribution {
                value: 0.0,
                share: 0.0,
                backward: 0.0,
                forward: 0.0,
            });
            continue;
        };
        let (lo, hi) = match (&lo[i], &hi[i]) {
            (Ok(a), Ok(b)) => (*a, *b),
            (Err(e), _) | (_, Err(e)) => {
                f.outcome = FigureOutcome::Failed(format!("with a group scaled: {e}"));
                return;
            }
        };
        let c = (hi - lo) / (2.0 * STEP);
        made.push(Contribution {
            value: c,
            share: if value != 0.0 { c / value } else { 0.0 },
            backward: (h0 - lo) / STEP,
            forward: (hi - h0) / STEP,
        });
    }
    f.support = Some(h0);
    f.sum = Some(made.iter().map(|c| c.value).sum());
    for (g, c) in groups.iter_mut().zip(made) {
        g.set(f.figure, Some(c));
    }
}

/// The figure's worst pose in the sweep and whether its contributions can be computed.
fn worst(figure: Figure, sweep: &SweepResult, model: &Model) -> FigureSensitivity {
    let value_of = |a: &PoseAnalysis| match figure {
        Figure::Orientation => a.orientation.ub,
        Figure::Position => a.position.ub,
        Figure::AssemblyMargin => a.assembly_margin,
    };
    let mut best: Option<(usize, f64)> = None;
    for (i, r) in sweep.records.iter().enumerate() {
        let Some(a) = r.analysis.as_ref() else {
            continue;
        };
        let v = value_of(a);
        if !v.is_nan() && best.is_none_or(|(_, b)| v > b) {
            best = Some((i, v));
        }
    }
    let mut out = FigureSensitivity {
        figure,
        value: None,
        pose: None,
        at: Vec::new(),
        direction: None,
        support: None,
        sum: None,
        outcome: FigureOutcome::NoPose,
    };
    let Some((i, v)) = best else {
        return out;
    };
    let a = sweep.records[i].analysis.as_ref().expect("analysed pose");
    out.value = Some(v);
    out.pose = Some(i);
    out.at = sweep
        .columns
        .iter()
        .cloned()
        .zip(sweep.records[i].coords.iter().copied())
        .collect();
    out.outcome = if v.is_infinite() {
        FigureOutcome::Infinite
    } else {
        FigureOutcome::Computed
    };
    let bound = match figure {
        Figure::Orientation => &a.orientation,
        Figure::Position => &a.position,
        Figure::AssemblyMargin => {
            if v == 0.0 {
                out.outcome = FigureOutcome::Zero;
            }
            return out;
        }
    };
    if out.outcome != FigureOutcome::Computed {
        return out;
    }
    if bound.status != BoundStatus::Certified {
        out.outcome = FigureOutcome::NotCertified(bound.status.to_string());
        return out;
    }
    let gap = match figure {
        Figure::Orientation => model.gaps.orientation,
        _ => model.gaps.position,
    };
    let w = bound.vector;
    let norm = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if v <= gap || !(norm > 0.0) {
        out.outcome = FigureOutcome::Zero;
    } else {
        out.direction = Some(w.map(|c| c / norm));
    }
    out
}
