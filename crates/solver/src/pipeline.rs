//! The one entry point of the load distribution, [`LoadSolver`]: solve a [`LoadProblem`] with any
//! [`LoadMethod`] (or any back-end behind the small traits [`ReducedQpSolver`] and
//! [`FullQpSolver`]) and get, whatever the method, a [`LoadOutcome`]: the optimal
//! [`LoadDistribution`] or the typed [`Infeasibility`].
//!
//! * Zero-internal-force back-ends ([`ReducedQpSolver`]): reduction (Choi–Lee eq. 3–17) → α from
//!   the back-end (eq. 18) → torques and wrenches (eq. 4, 5, 8, 10). The reduction's exact checks
//!   decide infeasibility and name its cause.
//! * Full-formulation back-ends ([`FullQpSolver`]): `h_i` from the back-end (eq. 9) → grip
//!   wrenches, torques, cost (eq. 4, 5, 8) and the shares along F
//!   ([`crate::split_along_resultant`]).
//!
//! The workspace (reduced problem, back-end scratch, solution buffers) is reused: after a first
//! call with a given problem shape the exact method allocates nothing.

use crate::backend::{FullQpSolver, FullStatus, ReducedQpSolver, ReducedStatus};
use crate::clarabel::ClarabelSettings;
use crate::clarabel_reduced::ClarabelReducedSolver;
use crate::error::SolverError;
use crate::full_qp::ClarabelFullSolver;
use crate::infeasibility::{AlphaBoundSource, Infeasibility, ShareLimit, TorqueBound};
use crate::knapsack::KnapsackSolver;
use crate::method::LoadMethod;
use crate::problem::LoadProblem;
use crate::pseudo_inverse::PseudoInverseSolver;
use crate::reduction::{ReducedProblem, ReductionOptions};
use crate::resultant_split::{ResultantSplit, split_along_resultant};
use crate::transfer::reference_to_grip;
use nalgebra::{DVector, Vector6};

/// Settings of [`LoadSolver::with_method`]: the reduction's (zero-internal-force methods) and
/// Clarabel's (the `clarabel-*` methods); each method reads only its own.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolverSettings {
    /// The reduction (eq. 16 tolerance): `exact`, `clarabel-reduced`.
    pub reduction: ReductionOptions,
    /// Clarabel: `clarabel-reduced`, `clarabel-full`.
    pub clarabel: ClarabelSettings,
}

/// Absolute tolerance (in share units) for reporting an α bound as active.
pub const ACTIVE_SHARE_TOL: f64 = 1e-12;

/// Which bounds of eq. 17 are active for one robot at the solution.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActiveBounds {
    /// `Some(source)` if `α_i = α_i,min` (within [`ACTIVE_SHARE_TOL`]): the share limit 0 of
    /// eq. 11, or the joint whose torque bound is tight (eq. 14).
    pub at_min: Option<AlphaBoundSource>,
    /// `Some(source)` if `α_i = α_i,max`: the share limit 1, or the joint whose bound is tight.
    pub at_max: Option<AlphaBoundSource>,
}

/// A torque bound (eq. 7) violated by a distribution (only back-ends that ignore the bounds,
/// [`FullQpSolver::respects_bounds`], produce any).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundViolation {
    /// Robot index.
    pub robot: usize,
    /// Joint index.
    pub joint: usize,
    /// Which bound.
    pub bound: TorqueBound,
    /// The torque τ_ij.
    pub torque: f64,
    /// The bound's value.
    pub limit: f64,
    /// |τ_ij − limit| (> 0).
    pub excess: f64,
}

/// An optimal load distribution, whatever the method, and everything derived from it. Plain
/// vectors, so the CLI can serialise it. Frames: world; wrenches force first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadDistribution {
    /// Back-end that produced it ([`ReducedQpSolver::name`], [`FullQpSolver::name`]).
    pub backend: &'static str,
    /// The shares. Zero-internal-force back-ends: α_i (eq. 10), Σ α_i = 1. Full-formulation
    /// back-ends: β_i = h_iᵀF/FᵀF along F ([`crate::split_along_resultant`]), and empty when
    /// F = 0 (every component exactly 0): there is no load to share, the shares along F are
    /// undefined (the zero-internal-force α still weights the bias terms then, eq. 12).
    pub alpha: Vec<f64>,
    /// λ, the multiplier of Σ α = 1 (KKT of eq. 18), if the back-end gives it.
    pub multiplier: Option<f64>,
    /// Joint torques τ_i = V_i h_i + u_i (eq. 5; = α_i V_i F + u_i with eq. 10), per robot
    /// (N·m or N).
    pub torques: Vec<DVector<f64>>,
    /// h_i: robot i's wrench at the reference point (world), α_i F (eq. 10) for the
    /// zero-internal-force back-ends.
    pub reference_wrenches: Vec<Vector6<f64>>,
    /// F_i = R_i⁻¹ h_i (eq. 4): robot i's wrench on the object at its grip point (world).
    pub grip_wrenches: Vec<Vector6<f64>>,
    /// Φ = Σ τ_iᵀ Q_i τ_i (eq. 8), computed from the torques.
    pub cost: f64,
    /// The active α bounds per robot (zero-internal-force back-ends; empty otherwise).
    pub active: Vec<ActiveBounds>,
    /// The torque bounds the distribution violates (back-ends that ignore them; empty
    /// otherwise).
    pub violations: Vec<BoundViolation>,
    /// F (eq. 2).
    pub wrench: Vector6<f64>,
}

impl LoadDistribution {
    /// The split of the reference-point wrenches along F, `h_i = β_i F + e_i`, with the
    /// internal wrench `e_i` ([`split_along_resultant`]). Allocates.
    pub fn resultant_split(&self) -> ResultantSplit {
        split_along_resultant(&self.reference_wrenches, &self.wrench)
    }

    /// Fill from the shares `alpha` (eq. 10); `reduced` must be the reduction of `problem`
    /// (as left by [`ReducedProblem::reduce`]) and `alpha` have one entry per robot, else this
    /// panics on an index. Allocates only when the problem's shape changed.
    fn fill(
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
        self.violations.clear();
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

    /// Fill from the reference-point wrenches `h_i` of a full-formulation back-end (eq. 9):
    /// `F_i = R_i⁻¹ h_i` (eq. 4), `τ_i = J_iᵀ F_i + u_i` (eq. 1, 5), Φ (eq. 8), the shares along F,
    /// and, if `list_violations`, the violated torque bounds. Allocates.
    fn fill_from_wrenches(
        &mut self,
        problem: &LoadProblem,
        wrenches: &[Vector6<f64>],
        backend: &'static str,
        list_violations: bool,
    ) {
        self.backend = backend;
        self.multiplier = None;
        self.wrench = *problem.wrench();
        self.reference_wrenches.clear();
        self.reference_wrenches.extend_from_slice(wrenches);
        self.grip_wrenches.clear();
        self.torques.clear();
        self.active.clear();
        self.violations.clear();
        let mut cost = 0.0;
        for (r, h) in problem.robots().iter().zip(wrenches) {
            let g = reference_to_grip(&r.offset, h);
            let t = r.jacobian.tr_mul(&g) + &r.bias;
            cost += t.dot(&r.weights.component_mul(&t));
            self.grip_wrenches.push(g);
            self.torques.push(t);
        }
        self.cost = cost;
        self.alpha.clear();
        // F = 0: shares along F are undefined (see the field doc); leave `alpha` empty.
        if self.wrench.iter().any(|&x| x != 0.0) {
            self.alpha = split_along_resultant(wrenches, &self.wrench).shares;
        }
        if !list_violations {
            return;
        }
        for (i, (r, t)) in problem.robots().iter().zip(&self.torques).enumerate() {
            for j in 0..r.dof() {
                if t[j] > r.tau_max[j] {
                    self.violations.push(BoundViolation {
                        robot: i,
                        joint: j,
                        bound: TorqueBound::Max,
                        torque: t[j],
                        limit: r.tau_max[j],
                        excess: t[j] - r.tau_max[j],
                    });
                } else if t[j] < r.tau_min[j] {
                    self.violations.push(BoundViolation {
                        robot: i,
                        joint: j,
                        bound: TorqueBound::Min,
                        torque: t[j],
                        limit: r.tau_min[j],
                        excess: r.tau_min[j] - t[j],
                    });
                }
            }
        }
    }
}

/// Result of [`LoadSolver::solve`], the same for every method: infeasibility is an answer
/// (eq. 16–18), not an error. Borrows the solver's buffers (clone what must outlive the next
/// solve).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadOutcome<'a> {
    /// The optimal distribution.
    Optimal(&'a LoadDistribution),
    /// No admissible distribution; the reason (with robot, joint, bound and margins).
    Infeasible(&'a Infeasibility),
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
    pub fn infeasibility(self) -> Option<&'a Infeasibility> {
        match self {
            LoadOutcome::Optimal(_) => None,
            LoadOutcome::Infeasible(r) => Some(r),
        }
    }
}

/// The back-end of a [`LoadSolver`].
enum Backend {
    /// The default, held by value so that the hot path dispatches statically.
    Exact(KnapsackSolver),
    Reduced(Box<dyn ReducedQpSolver + Send>),
    Full(Box<dyn FullQpSolver + Send>),
}

impl Backend {
    fn name(&self) -> &'static str {
        match self {
            Backend::Exact(b) => b.name(),
            Backend::Reduced(b) => b.name(),
            Backend::Full(b) => b.name(),
        }
    }
}

/// The buffers of a [`LoadSolver`], apart from its back-end.
#[derive(Default)]
struct Workspace {
    reduced: ReducedProblem,
    alpha: Vec<f64>,
    wrenches: Vec<Vector6<f64>>,
    solution: LoadDistribution,
    /// The buffer of a sum reason's per-robot list while no reason holds it.
    spare_limits: Vec<ShareLimit>,
    no_distribution: Option<Infeasibility>,
    iterations: Option<u32>,
}

impl Workspace {
    /// The zero-internal-force pipeline with a reduced-QP back-end ([`LoadSolver::solve`]).
    #[inline]
    fn solve_reduced<B: ReducedQpSolver + ?Sized>(
        &mut self,
        backend: &mut B,
        problem: &LoadProblem,
        options: &ReductionOptions,
    ) -> Result<LoadOutcome<'_>, SolverError> {
        self.reduced
            .reduce_reusing(problem, options, &mut self.spare_limits)?;
        let oracle = backend.is_oracle();
        if let (Some(reason), false) = (&self.reduced.infeasibility, oracle) {
            return Ok(LoadOutcome::Infeasible(reason));
        }
        self.alpha.resize(problem.num_robots(), 0.0);
        let status = backend.solve_reduced(&self.reduced, &mut self.alpha)?;
        self.iterations = backend.iterations();
        match (status, &self.reduced.infeasibility) {
            (ReducedStatus::Optimal { multiplier }, _) => {
                self.solution.fill(
                    problem,
                    &self.reduced,
                    &self.alpha,
                    multiplier,
                    backend.name(),
                );
                Ok(LoadOutcome::Optimal(&self.solution))
            }
            (ReducedStatus::Infeasible, Some(reason)) => Ok(LoadOutcome::Infeasible(reason)),
            (ReducedStatus::Infeasible, None) if oracle => {
                let reason = self.no_distribution.insert(Infeasibility::NoDistribution {
                    backend: backend.name(),
                });
                Ok(LoadOutcome::Infeasible(reason))
            }
            (ReducedStatus::Infeasible, None) => Err(SolverError::BackendDisagrees {
                backend: backend.name(),
            }),
        }
    }

    /// The full-formulation pipeline ([`LoadSolver::solve`]).
    fn solve_full(
        &mut self,
        backend: &mut (dyn FullQpSolver + Send),
        problem: &LoadProblem,
    ) -> Result<LoadOutcome<'_>, SolverError> {
        self.wrenches.resize(problem.num_robots(), Vector6::zeros());
        let status = backend.solve_full(problem, &mut self.wrenches)?;
        self.iterations = backend.iterations();
        match status {
            FullStatus::Optimal => {
                self.solution.fill_from_wrenches(
                    problem,
                    &self.wrenches,
                    backend.name(),
                    !backend.respects_bounds(),
                );
                Ok(LoadOutcome::Optimal(&self.solution))
            }
            FullStatus::Infeasible => {
                let reason = self.no_distribution.insert(Infeasibility::NoDistribution {
                    backend: backend.name(),
                });
                Ok(LoadOutcome::Infeasible(reason))
            }
        }
    }
}

/// The load-distribution solver (module docs): one method or back-end, a reusable workspace,
/// and [`Self::solve`].
///
/// ```
/// # use loadshare_solver::*;
/// # use nalgebra::{DMatrix, DVector, Vector3, Vector6};
/// let robot = |y: f64| RobotTerms::unbounded(DMatrix::identity(6, 6), Vector3::new(0.0, y, 0.0),
///     DVector::zeros(6));
/// let problem = LoadProblem::from_wrench(Vector6::new(0.0, 0.0, 19.62, 0.0, 0.0, 0.0),
///     vec![robot(0.5), robot(-0.5)]).unwrap();
/// let mut solver = LoadSolver::with_method(LoadMethod::Exact, &SolverSettings::default());
/// match solver.solve(&problem).unwrap() {
///     LoadOutcome::Optimal(d) => assert!((d.alpha[0] - 0.5).abs() < 1e-12),
///     LoadOutcome::Infeasible(why) => panic!("{why}"),
/// }
/// ```
pub struct LoadSolver {
    options: ReductionOptions,
    backend: Backend,
    work: Workspace,
}

impl std::fmt::Debug for LoadSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadSolver")
            .field("backend", &self.backend.name())
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl Default for LoadSolver {
    fn default() -> Self {
        Self::new()
    }
}

impl LoadSolver {
    /// The exact solver (`LoadMethod::Exact`: reduction + quadratic knapsack) with the default
    /// reduction options.
    pub fn new() -> Self {
        Self::from_backend(Backend::Exact(KnapsackSolver::new()))
    }

    /// A solver for `method` (the one entry point for every method), reading from `settings`
    /// what the method uses.
    pub fn with_method(method: LoadMethod, settings: &SolverSettings) -> Self {
        let mut solver = match method {
            LoadMethod::Exact => Self::new(),
            LoadMethod::ClarabelReduced => {
                Self::with_backend(ClarabelReducedSolver::new(settings.clarabel))
            }
            LoadMethod::ClarabelFull => {
                Self::with_full_backend(ClarabelFullSolver::new(settings.clarabel))
            }
            LoadMethod::PseudoInverse => Self::with_full_backend(PseudoInverseSolver),
        };
        solver.options = settings.reduction;
        solver
    }

    /// A zero-internal-force solver with the given reduced-QP back-end (e.g.
    /// [`crate::TwoRobotClosedForm`]) and the default reduction options.
    pub fn with_backend<B: ReducedQpSolver + Send + 'static>(backend: B) -> Self {
        Self::from_backend(Backend::Reduced(Box::new(backend)))
    }

    /// A solver with the given full-formulation back-end (eq. 9).
    pub fn with_full_backend<B: FullQpSolver + Send + 'static>(backend: B) -> Self {
        Self::from_backend(Backend::Full(Box::new(backend)))
    }

    fn from_backend(backend: Backend) -> Self {
        Self {
            options: ReductionOptions::default(),
            backend,
            work: Workspace::default(),
        }
    }

    /// The back-end's name (`exact`, `clarabel-reduced`, …).
    pub fn backend_name(&self) -> &'static str {
        self.backend.name()
    }

    /// The reduced problem of the last solve (eq. 12–17); empty for a full-formulation back-end,
    /// which does not reduce.
    pub fn reduced(&self) -> &ReducedProblem {
        &self.work.reduced
    }

    /// Iterations of the last solve, for an iterative back-end (Clarabel), also when it found the
    /// problem infeasible; `None` otherwise.
    pub fn iterations(&self) -> Option<u32> {
        self.work.iterations
    }

    /// Solve one instant with the solver's back-end (module docs).
    ///
    /// Zero-internal-force back-ends: the reduction's exact checks decide infeasibility and name
    /// its cause; a back-end that finds no solution of a feasible reduction yields
    /// [`SolverError::BackendDisagrees`]. An [oracle](ReducedQpSolver::is_oracle) decides for
    /// itself: its solution is the outcome even where the reduction says infeasible (then
    /// [`Self::reduced`] holds the reduction's reason), and where it finds none of a feasible
    /// reduction the reason is [`Infeasibility::NoDistribution`]. Full-formulation back-ends
    /// decide for themselves ([`Infeasibility::NoDistribution`]).
    #[inline]
    pub fn solve(&mut self, problem: &LoadProblem) -> Result<LoadOutcome<'_>, SolverError> {
        self.work.iterations = None;
        match &mut self.backend {
            Backend::Exact(backend) => self.work.solve_reduced(backend, problem, &self.options),
            Backend::Reduced(backend) => {
                self.work
                    .solve_reduced(backend.as_mut(), problem, &self.options)
            }
            Backend::Full(backend) => self.work.solve_full(backend.as_mut(), problem),
        }
    }
}
