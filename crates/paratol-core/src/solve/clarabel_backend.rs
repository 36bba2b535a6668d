//! The Clarabel wrapper: a [`Session`] holds one solver built on the scaled data and
//! can re-solve with a new q (no re-factorisation of the structure, no allocation);
//! [`solve`] is the one-shot form.

use super::check::check_problem;
use super::scaling::Scaling;
use super::{Solution, SolveSettings};
use crate::error::{Error, Result};
use crate::problem::{Cone, ConicProblem, Csc};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, SupportedConeT};

/// Solves `problem` with Clarabel after scaling it (see [`scaling`](super::scaling)).
///
/// `Err` only for a malformed problem or invalid settings; a solve that does not
/// converge returns its [`Status`](super::Status) in the solution.
pub fn solve(problem: &ConicProblem, settings: &SolveSettings) -> Result<Solution> {
    check_problem(problem)?;
    let mut session = Session::new(problem, Scaling::new(problem), settings)?;
    let mut out = Solution::empty(problem.n(), problem.m());
    session.solve_into(&mut out);
    Ok(out)
}

/// Our CSC as Clarabel's (the bench solves exported problems with it directly).
pub fn to_clarabel_csc(c: &Csc) -> CscMatrix<f64> {
    CscMatrix::new(
        c.m,
        c.n,
        c.colptr.clone(),
        c.rowval.clone(),
        c.nzval.clone(),
    )
}

/// Our cones as Clarabel's, empty blocks dropped.
pub fn to_clarabel_cones(cones: &[Cone]) -> Vec<SupportedConeT<f64>> {
    cones
        .iter()
        .filter(|c| c.dim() > 0)
        .map(|c| match *c {
            Cone::Zero(d) => SupportedConeT::ZeroConeT(d),
            Cone::Nonneg(d) => SupportedConeT::NonnegativeConeT(d),
            Cone::Soc(d) => SupportedConeT::SecondOrderConeT(d),
        })
        .collect()
}

/// One Clarabel solver on the scaled data of a problem, reusable with new q vectors.
pub struct Session {
    solver: DefaultSolver<f64>,
    scaling: Scaling,
    /// βAD, m × n: the constraint matrix as the solver sees it.
    a_scaled: Csc,
    /// βb, length m.
    b_scaled: Vec<f64>,
    cones: Vec<Cone>,
    q_scaled: Vec<f64>,
}

impl Session {
    /// Builds the solver for `problem` (checked) with the given scaling, with presolve
    /// off so that [`Self::set_q`] is always allowed.
    pub fn new(problem: &ConicProblem, scaling: Scaling, settings: &SolveSettings) -> Result<Self> {
        settings.validate()?;
        Session::with_clarabel(problem, scaling, settings.to_clarabel())
    }

    /// [`Self::new`] with Clarabel's settings as given (`to_clarabel` or
    /// `to_clarabel_support` of validated [`SolveSettings`]).
    pub(crate) fn with_clarabel(
        problem: &ConicProblem,
        scaling: Scaling,
        clarabel_settings: clarabel::solver::DefaultSettings<f64>,
    ) -> Result<Self> {
        check_problem(problem)?;
        let (p_scaled, a_scaled, b_scaled) = scaling.scale_data(problem);
        let mut q_scaled = vec![0.0; problem.n()];
        scaling.scale_q(&problem.q, &mut q_scaled);
        let solver = DefaultSolver::new(
            &to_clarabel_csc(&p_scaled),
            &q_scaled,
            &to_clarabel_csc(&a_scaled),
            &b_scaled,
            &to_clarabel_cones(&problem.cones),
            clarabel_settings,
        )
        .map_err(|e| Error::Problem {
            field: "clarabel".into(),
            message: e.to_string(),
        })?;
        Ok(Session {
            solver,
            scaling,
            a_scaled,
            b_scaled,
            cones: problem.cones.clone(),
            q_scaled,
        })
    }

    /// Replaces q (SI, length n) for the next solve.
    pub fn set_q(&mut self, q: &[f64]) -> Result<()> {
        if q.len() != self.q_scaled.len() {
            return Err(Error::Problem {
                field: "q".into(),
                message: format!("expected length {}, found {}", self.q_scaled.len(), q.len()),
            });
        }
        self.scaling.scale_q(q, &mut self.q_scaled);
        self.solver
            .update_q(&self.q_scaled)
            .map_err(|e| Error::Problem {
                field: "q".into(),
                message: format!("clarabel refused the update: {e}"),
            })
    }

    /// Solves and writes the SI solution into `out` (made by [`Solution::empty`]).
    pub fn solve_into(&mut self, out: &mut Solution) {
        self.solver.solve();
        self.scaling.unscale_into(&self.solver.solution, out);
    }

    /// The scaling in use.
    pub fn scaling(&self) -> &Scaling {
        &self.scaling
    }

    /// Clarabel's last solution, in scaled units (y, z', s').
    pub fn scaled_solution(&self) -> &clarabel::solver::DefaultSolution<f64> {
        &self.solver.solution
    }

    /// βAD (m × n), βb (length m) and the cones: the scaled constraints.
    pub fn scaled_constraints(&self) -> (&Csc, &[f64], &[Cone]) {
        (&self.a_scaled, &self.b_scaled, &self.cones)
    }

    /// α D q as last set (length n).
    pub fn scaled_q(&self) -> &[f64] {
        &self.q_scaled
    }
}
