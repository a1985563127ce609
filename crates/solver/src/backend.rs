//! The two small traits behind which the back-ends of [`crate::LoadSolver`] plug in (as
//! Clarabel's direct solvers plug in behind one trait):
//!
//! * [`ReducedQpSolver`]: a solver of the reduced QP in the shares α (Choi–Lee eq. 18), run
//!   after the reduction (eq. 3–17) on its data `a_i, b_i, α_min, α_max`. The pipeline recovers
//!   the torques and wrenches from α (eq. 4, 5, 8, 10). Built in: [`crate::KnapsackSolver`]
//!   (exact), [`crate::ClarabelReducedSolver`], [`crate::TwoRobotClosedForm`].
//! * [`FullQpSolver`]: a solver of the full formulation (eq. 9, internal forces allowed), which
//!   writes every robot's wrench `h_i` at the reference point; the pipeline recovers grip wrenches,
//!   torques, cost and the shares along F. Built in: [`crate::ClarabelFullSolver`],
//!   [`crate::PseudoInverseSolver`] (eq. 9 without the torque bounds).
//!
//! A back-end only solves; deciding and explaining infeasibility is the pipeline's (the
//! reduction's exact checks for the zero-internal-force back-ends).

use crate::error::SolverError;
use crate::problem::LoadProblem;
use crate::reduction::ReducedProblem;
use nalgebra::Vector6;

/// Outcome of a reduced-QP back-end (Choi–Lee eq. 18).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReducedStatus {
    /// Solved; α was written. `multiplier` is the Lagrange multiplier λ of `Σ α = 1`, in the
    /// convention `2 a_i α_i + b_i − λ ∈ −N_[α_min, α_max](α_i)` (KKT), if the back-end knows it.
    Optimal {
        /// λ.
        multiplier: Option<f64>,
    },
    /// The back-end found eq. 18 infeasible.
    Infeasible,
}

/// A solver of the reduced QP (Choi–Lee eq. 18): pluggable back-end of [`crate::LoadSolver`].
pub trait ReducedQpSolver {
    /// Short name for reports (e.g. "exact", "clarabel-reduced").
    fn name(&self) -> &'static str;

    /// Solve `min Σ a_i α_i² + b_i α_i  s.t.  Σ α_i = 1, α_min ≤ α ≤ α_max` on `reduced`'s data
    /// (ignoring [`ReducedProblem::infeasibility`]: the back-end decides for itself), writing the
    /// minimiser into `alpha` (length l).
    fn solve_reduced(
        &mut self,
        reduced: &ReducedProblem,
        alpha: &mut [f64],
    ) -> Result<ReducedStatus, SolverError>;

    /// Iterations of the last solve, for an iterative back-end (Clarabel); `None` otherwise.
    fn iterations(&self) -> Option<u32> {
        None
    }

    /// True for an independent oracle (Clarabel): the pipeline runs it on every problem and its
    /// verdict is the outcome, also where it differs from the reduction's (near the boundary of
    /// feasibility, within the oracle's tolerance); [`crate::LoadSolver::reduced`] keeps the
    /// reduction's own verdict for comparison. False (the default) for the exact back-ends: the
    /// reduction decides, they are not run on an infeasible reduction, and one that finds no
    /// solution of a feasible reduction is [`SolverError::BackendDisagrees`].
    fn is_oracle(&self) -> bool {
        false
    }
}

/// Outcome of a full-formulation back-end (Choi–Lee eq. 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FullStatus {
    /// Solved; the wrenches were written.
    Optimal,
    /// The back-end certifies that eq. 9 has no solution (no wrenches `h_i` with `Σ h_i = F`
    /// keep every joint within its torque bounds, even with internal forces).
    Infeasible,
}

/// A solver of the full formulation (Choi–Lee eq. 9, internal forces allowed): pluggable
/// back-end of [`crate::LoadSolver`].
pub trait FullQpSolver {
    /// Short name for reports (e.g. "clarabel-full").
    fn name(&self) -> &'static str;

    /// Solve for every robot's wrench `h_i` at the reference point (world frame, force first,
    /// eq. 3, 6), written into `wrenches` (length l).
    fn solve_full(
        &mut self,
        problem: &LoadProblem,
        wrenches: &mut [Vector6<f64>],
    ) -> Result<FullStatus, SolverError>;

    /// False for a back-end that ignores the torque bounds (eq. 7), e.g. the pseudo-inverse: the
    /// pipeline then lists the bounds its distribution violates. True (the default) otherwise.
    fn respects_bounds(&self) -> bool {
        true
    }

    /// Iterations of the last solve, for an iterative back-end (Clarabel); `None` otherwise.
    fn iterations(&self) -> Option<u32> {
        None
    }
}
