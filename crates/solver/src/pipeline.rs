//! The load-distribution pipeline [`LoadSolver`]: reduction (Choi–Lee eq. 3–17) → reduced-QP
//! back-end (eq. 18) → torques and wrenches (eq. 4, 5, 8, 10), with a reusable workspace.

use crate::error::SolverError;
use crate::knapsack::KnapsackSolver;
use crate::problem::LoadProblem;
use crate::reduction::{
    AlphaBoundSource, Infeasibility, ReducedProblem, ReducedQpSolver, ReducedStatus,
    ReductionOptions,
};
use nalgebra::{DVector, Vector6};

/// Absolute tolerance (in share units) for reporting an α bound as active.
pub const ACTIVE_SHARE_TOL: f64 = 1e-12;

/// Which bounds of eq. 17 are active for one robot at the solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ActiveBounds {
    /// `Some(source)` if `α_i = α_i,min` (within [`ACTIVE_SHARE_TOL`]): the share limit 0 of
    /// eq. 11, or the joint whose torque bound is tight (eq. 14).
    pub at_min: Option<AlphaBoundSource>,
    /// `Some(source)` if `α_i = α_i,max`: the share limit 1, or the joint whose bound is tight.
    pub at_max: Option<AlphaBoundSource>,
}

/// A zero-internal-force load distribution (Choi–Lee eq. 10, 18) and everything derived from it.
/// Plain vectors, so the CLI can serialise it. Frames: world; wrenches force first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadDistribution {
    /// Back-end that produced α.
    pub backend: &'static str,
    /// The shares α_i (eq. 10), Σ α_i = 1.
    pub alpha: Vec<f64>,
    /// λ, the multiplier of Σ α = 1 (KKT of eq. 18), if the back-end gives it.
    pub multiplier: Option<f64>,
    /// Joint torques τ_i = α_i V_i F + u_i (eq. 5, 10), per robot (N·m or N).
    pub torques: Vec<DVector<f64>>,
    /// h_i = α_i F (eq. 10): robot i's wrench at the reference point (world).
    pub reference_wrenches: Vec<Vector6<f64>>,
    /// F_i = R_i⁻¹ h_i (eq. 4): robot i's wrench on the object at its grip point (world).
    pub grip_wrenches: Vec<Vector6<f64>>,
    /// Φ = Σ τ_iᵀ Q_i τ_i (eq. 8), computed from the torques.
    pub cost: f64,
    /// The active α bounds per robot.
    pub active: Vec<ActiveBounds>,
    /// F (eq. 2).
    pub wrench: Vector6<f64>,
}

impl LoadDistribution {
    /// Fill from the shares `alpha` (eq. 10); `reduced` must be the reduction of `problem`
    /// (as left by [`ReducedProblem::reduce`]) and `alpha` have one entry per robot, else this
    /// panics on an index. Allocates only when the problem's shape changed.
    pub fn fill(
        &mut self,
        problem: &LoadProblem,
        reduced: &ReducedProblem,
        alpha: &[f64],
        multiplier: Option<f64>,
        backend: &'static str,
    ) {
        let l = problem.num_robots();
        self.backend = backend;
        self.multiplier = multiplier;
        self.wrench = reduced.wrench;
        self.alpha.clear();
        self.alpha.extend_from_slice(alpha);
        self.reference_wrenches.resize(l, Vector6::zeros());
        self.grip_wrenches.resize(l, Vector6::zeros());
        self.active.resize(l, ActiveBounds::default());
        self.torques.truncate(l);
        // Shapes first (the only place that may allocate), so the numeric loop below has no
        // calls and keeps its accumulators in registers.
        for (i, robot) in problem.robots().iter().enumerate() {
            let n = robot.dof();
            if i == self.torques.len() {
                self.torques.push(DVector::zeros(n));
            } else if self.torques[i].len() != n {
                self.torques[i] = DVector::zeros(n);
            }
        }
        let mut cost = 0.0;
        for (i, robot) in problem.robots().iter().enumerate() {
            let x = alpha[i];
            let tau = self.torques[i].as_mut_slice();
            let vf = reduced.vf[i].as_slice();
            let mut robot_cost = 0.0;
            for (((t, &v), &u), &w) in tau
                .iter_mut()
                .zip(vf)
                .zip(robot.bias.as_slice())
                .zip(robot.weights.as_slice())
            {
                let torque = x * v + u; // eq. 5, 10
                *t = torque;
                robot_cost += w * torque * torque; // eq. 8
            }
            cost += robot_cost;
            self.reference_wrenches[i] = reduced.wrench * x;
            self.grip_wrenches[i] = reduced.grip_unit[i] * x;
            let (lo, hi) = (reduced.alpha_min[i], reduced.alpha_max[i]);
            let at_min = (x <= lo + ACTIVE_SHARE_TOL).then_some(reduced.lower_source[i]);
            let at_max = (x >= hi - ACTIVE_SHARE_TOL).then_some(reduced.upper_source[i]);
            self.active[i] = ActiveBounds { at_min, at_max };
        }
        self.cost = cost;
    }
}

/// Result of [`LoadSolver::solve`]: infeasibility is an answer (eq. 16–18), not an error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadOutcome<'a> {
    /// The optimal zero-internal-force distribution.
    Optimal(&'a LoadDistribution),
    /// No admissible distribution; the reason (with robot, joint, bound and margins).
    Infeasible(Infeasibility),
}

impl<'a> LoadOutcome<'a> {
    /// The distribution, if optimal.
    pub fn optimal(self) -> Option<&'a LoadDistribution> {
        match self {
            LoadOutcome::Optimal(d) => Some(d),
            LoadOutcome::Infeasible(_) => None,
        }
    }

    /// The reason, if infeasible.
    pub fn infeasibility(self) -> Option<Infeasibility> {
        match self {
            LoadOutcome::Optimal(_) => None,
            LoadOutcome::Infeasible(r) => Some(r),
        }
    }
}

/// The Choi–Lee load-distribution solver with a reusable workspace (reduced problem, back-end
/// scratch, solution buffers): after the first call with a given problem shape, [`Self::solve`]
/// allocates nothing with the default exact back-end.
#[derive(Debug, Clone, Default)]
pub struct LoadSolver<B: ReducedQpSolver = KnapsackSolver> {
    /// Reduction options (eq. 16 tolerance).
    pub options: ReductionOptions,
    backend: B,
    reduced: ReducedProblem,
    alpha: Vec<f64>,
    solution: LoadDistribution,
}

impl LoadSolver<KnapsackSolver> {
    /// The exact solver (quadratic knapsack back-end).
    pub fn new() -> Self {
        Self::default()
    }
}

impl<B: ReducedQpSolver> LoadSolver<B> {
    /// A solver with the given reduced-QP back-end (e.g. [`crate::ClarabelReducedSolver`]).
    pub fn with_backend(backend: B) -> Self {
        Self {
            options: ReductionOptions::default(),
            backend,
            reduced: ReducedProblem::default(),
            alpha: Vec::new(),
            solution: LoadDistribution::default(),
        }
    }

    /// The reduced problem of the last call (eq. 12–17).
    pub fn reduced(&self) -> &ReducedProblem {
        &self.reduced
    }

    /// The back-end.
    pub fn backend(&mut self) -> &mut B {
        &mut self.backend
    }

    /// Solve one instant: reduce (eq. 3–17), and if the reduction is feasible solve eq. 18 with
    /// the back-end and recover τ_i, h_i, F_i, Φ (eq. 4, 5, 8, 10). The reduction's exact checks
    /// decide infeasibility; a back-end that disagrees yields [`SolverError::BackendDisagrees`].
    pub fn solve(&mut self, problem: &LoadProblem) -> Result<LoadOutcome<'_>, SolverError> {
        self.reduced.reduce(problem, &self.options)?;
        if let Some(reason) = self.reduced.infeasibility {
            return Ok(LoadOutcome::Infeasible(reason));
        }
        self.alpha.resize(problem.num_robots(), 0.0);
        match self.backend.solve_reduced(&self.reduced, &mut self.alpha)? {
            ReducedStatus::Optimal { multiplier } => {
                self.solution.fill(
                    problem,
                    &self.reduced,
                    &self.alpha,
                    multiplier,
                    self.backend.name(),
                );
                Ok(LoadOutcome::Optimal(&self.solution))
            }
            ReducedStatus::Infeasible => Err(SolverError::BackendDisagrees {
                backend: self.backend.name(),
            }),
        }
    }
}
