//! The solver of the coupled load distribution ([`CoupledSolver`]), its result
//! ([`CoupledOutcome`]: a [`CoupledDistribution`] or a [`CoupledInfeasibility`]) and the
//! infeasibility text (derivation: the `coupled` module and `docs/coupled_distribution.md`).
//!
//! # Methods
//! * [`LoadMethod::Exact`]: if every robot has one grip, today's pipeline ([`LoadSolver`],
//!   reduction + knapsack, O(l log l)); otherwise the coupled QP in α (eq. 18 generalised) by the
//!   dense active-set solver (`active_set` module): a phase 1 (an LP minimising the largest
//!   violation t of the torque rows, with `Σα = 1`, `0 ≤ α ≤ 1` kept hard) from the previous
//!   tick's α, then the QP from the phase-1 point; or, when the previous optimum's working set
//!   still gives a feasible face minimiser, straight from there (warm start). Allocation-free
//!   after warm-up.
//! * [`LoadMethod::ClarabelReduced`]: Clarabel on the same QP in α (the reference).
//! * [`LoadMethod::ClarabelFull`]: eq. 9 extended to shared joints: variables every grip wrench
//!   `F_k`, `Σ_k R_k F_k = F`, `τ_r = u_r + Σ_{k∈r} J_kᵀ F_k`, the torque bounds, cost
//!   `Σ τ_rᵀQ_rτ_r`; internal forces allowed, no `0 ≤ α ≤ 1`.
//! * [`LoadMethod::PseudoInverse`]: the same without the torque bounds, in the variables
//!   `h_k = R_k F_k` as today's baseline (`pseudo_inverse` module: minimum-norm `h` when
//!   singular); the bounds it violates are listed.
//!
//! Eq. 16 (a joint no grip loads, `(V_k F)_j = 0` for every grip k of its robot) is decided
//! exactly, with the reduction's degeneracy tolerance, for the zero-internal-force methods.
//!
//! # Tolerances of the exact method
//! Torque rows are scaled to unit norm in α, so the feasibility tolerance is in share units:
//! phase 1 declares the problem infeasible when the least achievable largest violation exceeds
//! [`COUPLED_FEASIBILITY_TOL`] = 1e-12 (the reduction's [`crate::ACTIVE_SHARE_TOL`]).

use crate::active_set::{ActiveSet, DenseQp, QpStop};
use crate::clarabel::run_clarabel;
use crate::coupled::CoupledProblem;
use crate::error::SolverError;
use crate::infeasibility::{AlphaBoundSource, Fixed, Infeasibility, Names, TorqueBound, v4};
use crate::method::LoadMethod;
use crate::pipeline::{BoundViolation, LoadOutcome, LoadSolver, SolverSettings};
use crate::pseudo_inverse::solve_wrench_kkt;
use crate::resultant_split::split_along_resultant;
use crate::transfer::{
    grip_to_reference, reference_to_grip, wrench_transfer, wrench_transfer_inverse,
};
use nalgebra::{DMatrix, DVector, Vector6};
use std::fmt;

/// Phase-1 infeasibility threshold of the exact method, in share units (module docs).
pub const COUPLED_FEASIBILITY_TOL: f64 = 1e-12;

/// One constraint of the coupled QP in α, written as `g(α) ≤ 0` (or `= 0` for the sum).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoupledConstraint {
    /// `Σ α_k − 1 = 0` (eq. 11).
    Sum,
    /// `−α_k ≤ 0` (eq. 11), k the global grip index.
    ShareMin {
        /// Global grip index.
        grip: usize,
    },
    /// `α_k − 1 ≤ 0` (eq. 11).
    ShareMax {
        /// Global grip index.
        grip: usize,
    },
    /// Joint j of robot r at a torque bound (eq. 13): `τ_rj − (τ_max)_j ≤ 0` or
    /// `(τ_min)_j − τ_rj ≤ 0`, `τ_rj = u_rj + Σ_{k∈r} α_k (V_k F)_j`.
    Torque {
        /// Robot index.
        robot: usize,
        /// Joint index.
        joint: usize,
        /// Which bound.
        bound: TorqueBound,
    },
}

/// An active constraint at the optimum and its multiplier: KKT stationarity reads
/// `∇Φ(α) = λ η − Σ μ_c ∇g_c` with `μ_c ≥ 0` ([`CoupledConstraint`] for `g_c`), λ the
/// [`CoupledDistribution::multiplier`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveConstraint {
    /// The constraint.
    pub constraint: CoupledConstraint,
    /// μ_c ≥ 0 (units of Φ per unit of g).
    pub multiplier: f64,
}

/// An optimal coupled distribution. Frames: world; wrenches force first. Indexed by global grip
/// (robot by robot, [`CoupledProblem::grips`]) or by robot, as stated per field.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CoupledDistribution {
    /// Method that produced it.
    pub backend: &'static str,
    /// Per grip: α_k (zero-internal-force methods, Σ = 1), or, for the full formulation, the
    /// shares along F of `h_k` ([`split_along_resultant`]), empty when F = 0.
    pub alpha: Vec<f64>,
    /// λ of `Σ α = 1` (zero-internal-force methods), convention of [`ActiveConstraint`].
    pub multiplier: Option<f64>,
    /// Per robot: `τ_r = u_r + Σ_{k∈r} J_kᵀ F_k` (N·m or N).
    pub torques: Vec<DVector<f64>>,
    /// Per grip: `h_k = R_k F_k` at the reference point (`α_k F` with zero internal force).
    pub reference_wrenches: Vec<Vector6<f64>>,
    /// Per grip: `F_k` on the object at the grip point (`α_k R_k⁻¹ F` with zero internal force).
    pub grip_wrenches: Vec<Vector6<f64>>,
    /// Φ = Σ_r τ_rᵀ Q_r τ_r (eq. 8), from the torques.
    pub cost: f64,
    /// Active constraints with multipliers (exact method; empty for the others).
    pub active: Vec<ActiveConstraint>,
    /// Torque bounds violated (pseudo-inverse only).
    pub violations: Vec<BoundViolation>,
    /// F (eq. 2).
    pub wrench: Vector6<f64>,
}

/// A joint in an infeasibility certificate of the coupled problem.
#[derive(Debug, Clone, PartialEq)]
pub struct JointConflict {
    /// Robot index.
    pub robot: usize,
    /// Joint index.
    pub joint: usize,
    /// The bound it cannot keep.
    pub bound: TorqueBound,
    /// The bound's value (N·m or N).
    pub limit: f64,
    /// Its torque at the least-violating shares (beyond `limit`).
    pub torque: f64,
    /// Its weight in the certificate (the phase-1 multipliers, summing to 1 over the joints).
    pub weight: f64,
    /// The global indices of the grips whose `J_kᵀ R_k⁻¹ F` loads this joint (non-zero entry).
    pub grips: Vec<usize>,
}

/// Why the coupled zero-internal-force distribution has no solution, or a method found none.
#[derive(Debug, Clone, PartialEq)]
pub enum CoupledInfeasibility {
    /// Every robot has one grip: the reason of today's reduction ([`Infeasibility`]; robots are
    /// grips).
    Separable(Infeasibility),
    /// Eq. 16: no grip loads joint j of robot r (`(V_k F)_j = 0` for every grip of r), and its
    /// bias torque is outside the bounds.
    BiasOutsideBounds {
        /// Robot.
        robot: usize,
        /// Joint.
        joint: usize,
        /// `u_rj`.
        bias: f64,
        /// `(τ_min)_j`.
        tau_min: f64,
        /// `(τ_max)_j`.
        tau_max: f64,
        /// Which bound is violated.
        violated: TorqueBound,
    },
    /// No shares keep every joint within its bounds: the least achievable largest violation of
    /// the (unit-scaled) torque rows is `violation` > 0 (share units), and these joints, with
    /// these grips at their share limits, certify it (the phase-1 LP's active rows with positive
    /// multipliers: a Farkas combination).
    TorqueConflict {
        /// Least largest violation (share units).
        violation: f64,
        /// The joints of the certificate.
        joints: Vec<JointConflict>,
        /// Share limits of the certificate ([`CoupledConstraint::ShareMin`] / `ShareMax`).
        share_limits: Vec<CoupledConstraint>,
    },
    /// A method found no distribution (Clarabel's certificate; no joint named).
    NoDistribution {
        /// The method.
        backend: &'static str,
    },
}

/// Names of robots, joints and grips for [`CoupledInfeasibility::describe`].
pub trait GripNames: Names {
    /// Name of grip `grip` (index within the robot) of robot `robot`.
    fn grip(&self, robot: usize, grip: usize) -> Option<&str>;
}

impl GripNames for crate::infeasibility::Indices {
    fn grip(&self, _robot: usize, _grip: usize) -> Option<&str> {
        None
    }
}

/// The text of a [`CoupledInfeasibility`] with names ([`CoupledInfeasibility::describe`]).
pub struct CoupledDescribe<'a, N: ?Sized> {
    reason: &'a CoupledInfeasibility,
    problem: Option<&'a CoupledProblem>,
    names: &'a N,
}

impl CoupledInfeasibility {
    /// The text of this reason, robots, joints and grips named by `names`; `problem` (the one
    /// solved) maps global grip indices to robot and grip for the names (without it grips are
    /// written `#k`, global).
    pub fn describe<'a, N: GripNames + ?Sized>(
        &'a self,
        problem: Option<&'a CoupledProblem>,
        names: &'a N,
    ) -> CoupledDescribe<'a, N> {
        CoupledDescribe {
            reason: self,
            problem,
            names,
        }
    }
}

impl fmt::Display for CoupledInfeasibility {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.describe(None, &crate::infeasibility::Indices).fmt(f)
    }
}

impl<N: GripNames + ?Sized> CoupledDescribe<'_, N> {
    fn robot(&self, f: &mut fmt::Formatter<'_>, r: usize) -> fmt::Result {
        match self.names.robot(r) {
            Some(name) => write!(f, "robot `{name}`"),
            None => write!(f, "robot `#{r}`"),
        }
    }
    fn joint(&self, f: &mut fmt::Formatter<'_>, r: usize, j: usize) -> fmt::Result {
        match self.names.joint(r, j) {
            Some(name) => write!(f, "joint `{name}`"),
            None => write!(f, "joint `#{j}`"),
        }
    }
    fn grip(&self, f: &mut fmt::Formatter<'_>, k: usize) -> fmt::Result {
        let at = self.problem.and_then(|p| p.grips().get(k).copied());
        match at.and_then(|g| self.names.grip(g.robot, g.grip)) {
            Some(name) => write!(f, "`{name}`"),
            None => match at {
                Some(g) => write!(f, "`#{}`", g.grip),
                None => write!(f, "`#{k}`"),
            },
        }
    }
}

impl<N: GripNames + ?Sized> fmt::Display for CoupledDescribe<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.reason {
            CoupledInfeasibility::Separable(reason) => reason.describe(self.names).fmt(f),
            &CoupledInfeasibility::BiasOutsideBounds {
                robot,
                joint,
                bias,
                tau_min,
                tau_max,
                violated,
            } => {
                self.robot(f, robot)?;
                f.write_str(", ")?;
                self.joint(f, robot, joint)?;
                write!(
                    f,
                    ": torque {} N·m is outside [{}, {}] whatever the shares: no grip loads it \
                     ({violated} violated, eq. 16)",
                    v4(bias),
                    v4(tau_min),
                    v4(tau_max)
                )
            }
            CoupledInfeasibility::TorqueConflict {
                violation,
                joints,
                share_limits,
            } => {
                write!(
                    f,
                    "no shares of the load keep every joint within its torque bounds (eq. 13; \
                     at best the worst row is missed by {} in share units): ",
                    v4(*violation)
                )?;
                for (i, c) in joints.iter().enumerate() {
                    if i > 0 {
                        f.write_str("; ")?;
                    }
                    self.robot(f, c.robot)?;
                    f.write_str(", ")?;
                    self.joint(f, c.robot, c.joint)?;
                    write!(
                        f,
                        " at {} = {} N·m (torque {} N·m, loaded by grip{} ",
                        c.bound,
                        Fixed(c.limit, 2),
                        v4(c.torque),
                        if c.grips.len() == 1 { "" } else { "s" }
                    )?;
                    for (n, &k) in c.grips.iter().enumerate() {
                        if n > 0 {
                            f.write_str(", ")?;
                        }
                        self.grip(f, k)?;
                    }
                    f.write_str(")")?;
                }
                for c in share_limits {
                    let (k, limit) = match *c {
                        CoupledConstraint::ShareMin { grip } => (grip, 0),
                        CoupledConstraint::ShareMax { grip } => (grip, 1),
                        _ => continue,
                    };
                    f.write_str("; with grip ")?;
                    self.grip(f, k)?;
                    write!(f, " at its share limit {limit} (eq. 11)")?;
                }
                Ok(())
            }
            CoupledInfeasibility::NoDistribution { backend } => write!(
                f,
                "method `{backend}` found no distribution within the torque bounds"
            ),
        }
    }
}

/// Result of [`CoupledSolver::solve`]; borrows the solver's buffers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoupledOutcome<'a> {
    /// The optimal distribution.
    Optimal(&'a CoupledDistribution),
    /// No admissible distribution, and why.
    Infeasible(&'a CoupledInfeasibility),
}

impl<'a> CoupledOutcome<'a> {
    /// The distribution, if optimal.
    pub fn optimal(self) -> Option<&'a CoupledDistribution> {
        match self {
            CoupledOutcome::Optimal(d) => Some(d),
            CoupledOutcome::Infeasible(_) => None,
        }
    }

    /// The reason, if infeasible.
    pub fn infeasibility(self) -> Option<&'a CoupledInfeasibility> {
        match self {
            CoupledOutcome::Optimal(_) => None,
            CoupledOutcome::Infeasible(r) => Some(r),
        }
    }
}

/// The coupled QP in α assembled from a [`CoupledProblem`] (module docs of `coupled`).
#[derive(Debug, Clone, Default)]
struct Assembly {
    /// `R_k⁻¹ F` per grip.
    grip_unit: Vec<Vector6<f64>>,
    /// `V_k F` per grip, flat: grip k's n_r entries at `vf_start[k]..`, degenerate entries 0.
    vf: Vec<f64>,
    vf_start: Vec<usize>,
    /// The QP: row 0 the sum, rows 1..=l the share minima, l+1..=2l the maxima, then torque rows.
    qp: DenseQp,
    tags: Vec<CoupledConstraint>,
    /// Each row's scale s (row = ∇g / s).
    scale: Vec<f64>,
    /// Σ_r u_rᵀ Q_r u_r.
    constant: f64,
}

impl Assembly {
    /// Build from `p`; returns the first eq. 16 violation, if any (the rows are still built).
    fn build(
        &mut self,
        p: &CoupledProblem,
        tol: f64,
    ) -> Result<Option<CoupledInfeasibility>, SolverError> {
        let l = p.num_grips();
        let f = *p.wrench();
        self.grip_unit.clear();
        self.vf.clear();
        self.vf_start.clear();
        for robot in p.robots() {
            let n = robot.dof();
            for g in &robot.grips {
                let unit = reference_to_grip(&g.offset, &f);
                self.grip_unit.push(unit);
                self.vf_start.push(self.vf.len());
                let jac = g.jacobian.as_slice();
                for col in jac.chunks_exact(6).take(n) {
                    let (mut w, mut scale) = (0.0, 0.0);
                    for k in 0..6 {
                        w += col[k] * unit[k];
                        scale += (col[k] * unit[k]).abs();
                    }
                    // eq. 16 degeneracy, as the reduction decides it.
                    self.vf.push(if w.abs() <= tol * scale { 0.0 } else { w });
                }
            }
        }
        let qp = &mut self.qp;
        qp.reset(l);
        self.tags.clear();
        self.scale.clear();
        self.constant = 0.0;
        qp.push_row(std::iter::repeat_n(1.0, l), 1.0, true);
        self.tags.push(CoupledConstraint::Sum);
        self.scale.push(1.0);
        for k in 0..l {
            qp.push_row((0..l).map(|i| if i == k { -1.0 } else { 0.0 }), 0.0, false);
            self.tags.push(CoupledConstraint::ShareMin { grip: k });
            self.scale.push(1.0);
        }
        for k in 0..l {
            qp.push_row((0..l).map(|i| if i == k { 1.0 } else { 0.0 }), 1.0, false);
            self.tags.push(CoupledConstraint::ShareMax { grip: k });
            self.scale.push(1.0);
        }
        let mut bias_violation = None;
        for (r, robot) in p.robots().iter().enumerate() {
            let grips = p.grip_range(r);
            let n = robot.dof();
            for j in 0..n {
                let (u, q) = (robot.bias[j], robot.weights[j]);
                self.constant += q * u * u;
                let coef = |k: usize| self.vf[self.vf_start[k] + j];
                // H = 2 Σ M_rᵀ Q_r M_r, c = 2 M_rᵀ Q_r u_r.
                for a in grips.clone() {
                    let va = coef(a);
                    qp.c[a] += 2.0 * q * u * va;
                    for b in grips.clone() {
                        qp.h[a + b * l] += 2.0 * q * va * coef(b);
                    }
                }
                let norm = grips.clone().map(|k| coef(k).powi(2)).sum::<f64>().sqrt();
                let (lo, hi) = (robot.tau_min[j], robot.tau_max[j]);
                if norm == 0.0 {
                    if bias_violation.is_none() && (u < lo || u > hi) {
                        bias_violation = Some(CoupledInfeasibility::BiasOutsideBounds {
                            robot: r,
                            joint: j,
                            bias: u,
                            tau_min: lo,
                            tau_max: hi,
                            violated: if u < lo {
                                TorqueBound::Min
                            } else {
                                TorqueBound::Max
                            },
                        });
                    }
                    continue;
                }
                let row = |sign: f64| {
                    let g = grips.clone();
                    (0..l).map(move |i| {
                        if g.contains(&i) {
                            sign * coef(i) / norm
                        } else {
                            0.0
                        }
                    })
                };
                if hi.is_finite() {
                    qp.push_row(row(1.0), (hi - u) / norm, false);
                    self.tags.push(CoupledConstraint::Torque {
                        robot: r,
                        joint: j,
                        bound: TorqueBound::Max,
                    });
                    self.scale.push(norm);
                }
                if lo.is_finite() {
                    qp.push_row(row(-1.0), -(lo - u) / norm, false);
                    self.tags.push(CoupledConstraint::Torque {
                        robot: r,
                        joint: j,
                        bound: TorqueBound::Min,
                    });
                    self.scale.push(norm);
                }
            }
        }
        let total = self.constant + qp.h.iter().chain(&qp.c).sum::<f64>();
        if !total.is_finite() {
            return Err(SolverError::NonFiniteResult {
                robot: None,
                quantity: "coupled QP data H, c (eq. 12 generalised)",
                value: total,
            });
        }
        Ok(bias_violation)
    }

    /// Does grip k load joint j of its robot?
    fn loads(&self, k: usize, j: usize) -> bool {
        self.vf[self.vf_start[k] + j] != 0.0
    }
}

/// The method of a [`CoupledSolver`].
enum CoupledBackend {
    Exact,
    ClarabelReduced,
    ClarabelFull,
    PseudoInverse,
}

/// The coupled load-distribution solver (module docs): one [`LoadMethod`], reusable buffers,
/// and [`Self::solve`].
///
/// ```
/// # use loadshare_solver::*;
/// # use nalgebra::{DMatrix, DVector, Vector3, Vector6};
/// // A torso robot: joint 0 (the waist) moves both grips, joint 1 only grip 0, joint 2 only grip 1.
/// let mut ja = DMatrix::zeros(6, 3);
/// let mut jb = DMatrix::zeros(6, 3);
/// (ja[(2, 0)], ja[(2, 1)], jb[(2, 0)], jb[(2, 2)]) = (1.0, 1.0, 0.5, 0.5);
/// let mut robot = MultiGripRobot::unbounded(
///     vec![
///         GripTerms { jacobian: ja, offset: Vector3::new(0.0, 0.3, 0.0) },
///         GripTerms { jacobian: jb, offset: Vector3::new(0.0, -0.3, 0.0) },
///     ],
///     DVector::zeros(3),
/// );
/// robot.weights[2] = 4.0; // arm 1's joint is expensive: unbounded, α_0 = 1/3 (waist 13.3)
/// robot.tau_max[0] = 12.0; // the shared waist's bound couples the two shares
/// let problem = CoupledProblem::from_wrench(Vector6::new(0.0, 0.0, 20.0, 0.0, 0.0, 0.0),
///     vec![robot])?;
/// let mut solver = CoupledSolver::with_method(LoadMethod::Exact, &SolverSettings::default());
/// match solver.solve(&problem)? {
///     CoupledOutcome::Optimal(d) => {
///         // waist torque 20 α_0 + 10 α_1 = 10 + 10 α_0 ≤ 12
///         assert!((d.alpha[0] - 0.2).abs() < 1e-12);
///     }
///     CoupledOutcome::Infeasible(why) => panic!("{why}"),
/// }
/// # Ok::<(), SolverError>(())
/// ```
pub struct CoupledSolver {
    method: LoadMethod,
    backend: CoupledBackend,
    settings: SolverSettings,
    /// Use today's knapsack pipeline when every robot has one grip (exact method only).
    separable_shortcut: bool,
    separable: LoadSolver,
    separable_problem: Option<crate::problem::LoadProblem>,
    assembly: Assembly,
    phase1: DenseQp,
    phase1_state: ActiveSet,
    state: ActiveSet,
    /// The previous optimum's working set (tags) and α, for the warm start.
    warm_tags: Vec<CoupledConstraint>,
    warm_alpha: Vec<f64>,
    solution: CoupledDistribution,
    reason: Option<CoupledInfeasibility>,
    /// Spare buffers of a [`CoupledInfeasibility::TorqueConflict`] while no reason holds them.
    spare_joints: Vec<JointConflict>,
    spare_grips: Vec<Vec<usize>>,
    spare_shares: Vec<CoupledConstraint>,
    spare_limits: Vec<crate::infeasibility::ShareLimit>,
    iterations: Option<u32>,
    warm_started: bool,
    active_bounds: Vec<crate::pipeline::ActiveBounds>,
}

impl fmt::Debug for CoupledSolver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CoupledSolver")
            .field("method", &self.method)
            .field("separable_shortcut", &self.separable_shortcut)
            .finish_non_exhaustive()
    }
}

impl CoupledSolver {
    /// A solver for `method`, reading from `settings` what the method uses (the reduction's
    /// degeneracy tolerance, Clarabel's settings).
    pub fn with_method(method: LoadMethod, settings: &SolverSettings) -> Self {
        let backend = match method {
            LoadMethod::Exact => CoupledBackend::Exact,
            LoadMethod::ClarabelReduced => CoupledBackend::ClarabelReduced,
            LoadMethod::ClarabelFull => CoupledBackend::ClarabelFull,
            LoadMethod::PseudoInverse => CoupledBackend::PseudoInverse,
        };
        Self {
            method,
            backend,
            settings: *settings,
            separable_shortcut: true,
            separable: LoadSolver::with_method(LoadMethod::Exact, settings),
            separable_problem: None,
            assembly: Assembly::default(),
            phase1: DenseQp::default(),
            phase1_state: ActiveSet::default(),
            state: ActiveSet::default(),
            warm_tags: Vec::new(),
            warm_alpha: Vec::new(),
            solution: CoupledDistribution::default(),
            reason: None,
            spare_joints: Vec::new(),
            spare_grips: Vec::new(),
            spare_shares: Vec::new(),
            spare_limits: Vec::new(),
            iterations: None,
            warm_started: false,
            active_bounds: Vec::new(),
        }
    }

    /// The method.
    pub fn method(&self) -> LoadMethod {
        self.method
    }

    /// Whether the exact method hands a problem whose robots all have one grip to today's
    /// knapsack pipeline ([`LoadSolver`], O(l log l)); on by default. Off, the active-set QP
    /// solves it too (the tests compare the two).
    pub fn set_separable_shortcut(&mut self, on: bool) {
        self.separable_shortcut = on;
    }

    /// Iterations of the last solve: active-set iterations (phase 1 + phase 2) for the exact
    /// method on a coupled problem, Clarabel's for the Clarabel methods, `None` otherwise.
    pub fn iterations(&self) -> Option<u32> {
        self.iterations
    }

    /// True if the last exact solve started from the previous optimum's working set.
    pub fn warm_started(&self) -> bool {
        self.warm_started
    }

    /// Forget the previous tick (the next exact solve starts cold).
    pub fn reset_warm_start(&mut self) {
        self.warm_tags.clear();
        self.warm_alpha.clear();
    }

    /// Solve one instant (module docs).
    pub fn solve(&mut self, problem: &CoupledProblem) -> Result<CoupledOutcome<'_>, SolverError> {
        self.iterations = None;
        self.warm_started = false;
        self.recycle_reason();
        match self.backend {
            CoupledBackend::Exact if self.separable_shortcut && problem.is_separable() => {
                self.solve_separable(problem)
            }
            CoupledBackend::Exact => self.solve_exact(problem),
            CoupledBackend::ClarabelReduced => self.solve_clarabel_reduced(problem),
            CoupledBackend::ClarabelFull => self.solve_full(problem, true),
            CoupledBackend::PseudoInverse => self.solve_full(problem, false),
        }
    }

    /// Give the buffers of the previous reason back to the spares.
    fn recycle_reason(&mut self) {
        if self.reason.is_none() {
            return;
        }
        match self.reason.take() {
            Some(CoupledInfeasibility::TorqueConflict {
                mut joints,
                mut share_limits,
                ..
            }) => {
                for mut j in joints.drain(..) {
                    j.grips.clear();
                    self.spare_grips.push(std::mem::take(&mut j.grips));
                }
                self.spare_joints = joints;
                share_limits.clear();
                self.spare_shares = share_limits;
            }
            Some(CoupledInfeasibility::Separable(
                Infeasibility::SumMaxBelowOne { mut limits, .. }
                | Infeasibility::SumMinAboveOne { mut limits, .. },
            )) => {
                limits.clear();
                self.spare_limits = limits;
            }
            _ => {}
        }
    }

    fn infeasible(
        &mut self,
        reason: CoupledInfeasibility,
    ) -> Result<CoupledOutcome<'_>, SolverError> {
        Ok(CoupledOutcome::Infeasible(self.reason.insert(reason)))
    }

    /// Today's pipeline (every robot one grip).
    fn solve_separable(
        &mut self,
        problem: &CoupledProblem,
    ) -> Result<CoupledOutcome<'_>, SolverError> {
        problem.sync_load_problem(&mut self.separable_problem);
        let Some(lp) = self.separable_problem.as_ref() else {
            unreachable!("a separable problem converts")
        };
        match self.separable.solve(lp)? {
            LoadOutcome::Infeasible(reason) => {
                // Copy the reason, reusing the list buffer of a sum reason.
                let copy = match reason {
                    Infeasibility::SumMaxBelowOne {
                        sum,
                        margin,
                        limits,
                    } => {
                        let mut l = std::mem::take(&mut self.spare_limits);
                        l.extend_from_slice(limits);
                        Infeasibility::SumMaxBelowOne {
                            sum: *sum,
                            margin: *margin,
                            limits: l,
                        }
                    }
                    Infeasibility::SumMinAboveOne {
                        sum,
                        margin,
                        limits,
                    } => {
                        let mut l = std::mem::take(&mut self.spare_limits);
                        l.extend_from_slice(limits);
                        Infeasibility::SumMinAboveOne {
                            sum: *sum,
                            margin: *margin,
                            limits: l,
                        }
                    }
                    other => other.clone(),
                };
                return Ok(CoupledOutcome::Infeasible(
                    self.reason.insert(CoupledInfeasibility::Separable(copy)),
                ));
            }
            LoadOutcome::Optimal(d) => {
                let s = &mut self.solution;
                s.backend = d.backend;
                s.alpha.clone_from(&d.alpha);
                s.multiplier = d.multiplier;
                clone_vectors(&mut s.torques, &d.torques);
                s.reference_wrenches.clone_from(&d.reference_wrenches);
                s.grip_wrenches.clone_from(&d.grip_wrenches);
                s.cost = d.cost;
                s.violations.clear();
                s.wrench = d.wrench;
                self.active_bounds.clone_from(&d.active);
            }
        }
        // The multipliers of the active bounds, from the reduced data (eq. 12, 14).
        let reduced = self.separable.reduced();
        let s = &mut self.solution;
        s.active.clear();
        let lambda = s.multiplier.unwrap_or(0.0);
        for (i, act) in self.active_bounds.iter().enumerate() {
            // Stationarity of robot i: 2 a_i α_i + b_i − λ = −Σ μ ∂g/∂α_i.
            let dphi = 2.0 * reduced.a[i] * s.alpha[i] + reduced.b[i] - lambda;
            for (src, lower) in [(act.at_min, true), (act.at_max, false)] {
                let Some(src) = src else { continue };
                let (constraint, dg) = match src {
                    AlphaBoundSource::Share if lower => {
                        (CoupledConstraint::ShareMin { grip: i }, -1.0)
                    }
                    AlphaBoundSource::Share => (CoupledConstraint::ShareMax { grip: i }, 1.0),
                    AlphaBoundSource::Joint { joint, bound, .. } => {
                        let w = reduced.vf[i][joint];
                        let dg = if bound == TorqueBound::Max { w } else { -w };
                        (
                            CoupledConstraint::Torque {
                                robot: i,
                                joint,
                                bound,
                            },
                            dg,
                        )
                    }
                };
                let mu = if dg != 0.0 { -dphi / dg } else { 0.0 };
                if mu >= 0.0 || act.at_min.is_none() || act.at_max.is_none() {
                    s.active.push(ActiveConstraint {
                        constraint,
                        multiplier: mu.max(0.0),
                    });
                    break;
                }
            }
        }
        Ok(CoupledOutcome::Optimal(&self.solution))
    }

    /// The exact coupled method: phase 1 + active-set QP (module docs).
    fn solve_exact(&mut self, problem: &CoupledProblem) -> Result<CoupledOutcome<'_>, SolverError> {
        let tol = self.settings.reduction.degeneracy_tol;
        if let Some(reason) = self.assembly.build(problem, tol)? {
            self.warm_tags.clear();
            return self.infeasible(reason);
        }
        let l = problem.num_grips();
        let qp = &self.assembly.qp;
        let m = qp.rows();
        let max_iter = 20 * (m + l) + 100;
        // Warm start: the previous optimum's working set, if its face minimiser is feasible.
        let mut warm = false;
        if self.warm_alpha.len() == l && !self.warm_tags.is_empty() {
            self.state.working.clear();
            for tag in &self.warm_tags {
                if let Some(i) = self.assembly.tags.iter().position(|t| t == tag) {
                    self.state.working.push(i);
                }
            }
            warm = self.state.try_face(qp, COUPLED_FEASIBILITY_TOL);
        }
        let mut iterations = 0;
        if !warm {
            // Start: the previous α (it satisfies Σ = 1 and the box) or the uniform split.
            let alpha0 = &mut self.warm_alpha;
            if alpha0.len() != l {
                alpha0.clear();
                alpha0.resize(l, 1.0 / l as f64);
            }
            let mut t0 = 0.0_f64;
            for i in (1 + 2 * l)..m {
                t0 = t0.max(qp.residual(i, alpha0));
            }
            if t0 > 0.0 {
                // Phase 1: min t over (α, t) s.t. Σα = 1, box, row_i·α − t ≤ b_i, −t ≤ 0.
                let p1 = &mut self.phase1;
                p1.reset(l + 1);
                p1.c[l] = 1.0;
                for i in 0..m {
                    let relaxed = i > 2 * l;
                    let extra = if relaxed { -1.0 } else { 0.0 };
                    let row = &qp.a[i * l..(i + 1) * l];
                    p1.push_row(row.iter().copied().chain([extra]), qp.b[i], qp.equality[i]);
                }
                let t_row =
                    p1.push_row((0..=l).map(|i| if i == l { -1.0 } else { 0.0 }), 0.0, false);
                let st = &mut self.phase1_state;
                st.x.clear();
                st.x.extend_from_slice(alpha0);
                st.x.push(t0);
                st.working.clear();
                st.working.push(0);
                for (k, &a0) in alpha0.iter().enumerate() {
                    if a0 == 0.0 {
                        st.working.push(1 + k);
                    } else if a0 == 1.0 {
                        st.working.push(1 + l + k);
                    }
                }
                if st.solve(p1, max_iter) == QpStop::Stalled {
                    return Err(SolverError::ActiveSetStalled {
                        iterations: st.iterations,
                    });
                }
                iterations += st.iterations;
                let t = st.x[l];
                if t > COUPLED_FEASIBILITY_TOL {
                    self.warm_tags.clear();
                    self.iterations = Some(iterations as u32);
                    return self.conflict(problem, t);
                }
                // Phase 2 from the phase-1 point and its working set (the t row dropped).
                self.state.x.clear();
                self.state.x.extend_from_slice(&st.x[..l]);
                self.state.working.clear();
                self.state
                    .working
                    .extend(st.working.iter().copied().filter(|&w| w != t_row));
            } else {
                self.state.x.clear();
                self.state.x.extend_from_slice(alpha0);
                self.state.working.clear();
                self.state.working.push(0);
                for (k, &a0) in alpha0.iter().enumerate() {
                    if a0 <= 0.0 {
                        self.state.working.push(1 + k);
                    } else if a0 >= 1.0 {
                        self.state.working.push(1 + l + k);
                    }
                }
            }
        }
        let st = &mut self.state;
        if warm && st.face_is_optimal(qp) {
            // The previous active set is still optimal: done after one factorisation.
        } else if st.solve(qp, max_iter) == QpStop::Stalled {
            return Err(SolverError::ActiveSetStalled {
                iterations: st.iterations,
            });
        }
        iterations += st.iterations;
        self.iterations = Some(iterations as u32);
        self.warm_started = warm;
        // Remember the working set and α for the next tick.
        self.warm_tags.clear();
        self.warm_tags
            .extend(st.working.iter().map(|&w| self.assembly.tags[w]));
        self.warm_alpha.clear();
        self.warm_alpha.extend_from_slice(&st.x);
        self.fill_from_alpha(problem);
        Ok(CoupledOutcome::Optimal(&self.solution))
    }

    /// The certificate of phase 1 (t > tolerance): its working rows with positive multipliers.
    fn conflict(
        &mut self,
        problem: &CoupledProblem,
        violation: f64,
    ) -> Result<CoupledOutcome<'_>, SolverError> {
        let l = problem.num_grips();
        let st = &self.phase1_state;
        let a = &self.assembly;
        let mut joints = std::mem::take(&mut self.spare_joints);
        let mut shares = std::mem::take(&mut self.spare_shares);
        let total: f64 = st
            .working
            .iter()
            .zip(&st.multipliers)
            .filter(|&(&w, _)| w > 2 * l && w < a.tags.len())
            .map(|(_, &mu)| mu.max(0.0))
            .sum();
        for (&w, &mu) in st.working.iter().zip(&st.multipliers) {
            if mu <= 1e-12 || mu.is_nan() || w >= a.tags.len() {
                continue;
            }
            match a.tags[w] {
                CoupledConstraint::Torque {
                    robot,
                    joint,
                    bound,
                } => {
                    let r = &problem.robots()[robot];
                    let mut grips = self.spare_grips.pop().unwrap_or_default();
                    let mut torque = r.bias[joint];
                    for k in problem.grip_range(robot) {
                        torque += st.x[k] * a.vf[a.vf_start[k] + joint];
                        if a.loads(k, joint) {
                            grips.push(k);
                        }
                    }
                    let limit = match bound {
                        TorqueBound::Min => r.tau_min[joint],
                        TorqueBound::Max => r.tau_max[joint],
                    };
                    joints.push(JointConflict {
                        robot,
                        joint,
                        bound,
                        limit,
                        torque,
                        weight: if total > 0.0 { mu / total } else { 0.0 },
                        grips,
                    });
                }
                c @ (CoupledConstraint::ShareMin { .. } | CoupledConstraint::ShareMax { .. }) => {
                    shares.push(c)
                }
                CoupledConstraint::Sum => {}
            }
        }
        self.infeasible(CoupledInfeasibility::TorqueConflict {
            violation,
            joints,
            share_limits: shares,
        })
    }

    /// Torques, wrenches, cost and active constraints from α = `self.state.x`.
    fn fill_from_alpha(&mut self, problem: &CoupledProblem) {
        let a = &self.assembly;
        let st = &self.state;
        let s = &mut self.solution;
        let alpha = &st.x;
        s.backend = "exact";
        s.alpha.clear();
        s.alpha.extend_from_slice(alpha);
        s.wrench = *problem.wrench();
        fill_zero_internal(s, problem, a, alpha);
        s.active.clear();
        s.multiplier = None;
        for (&w, &mu) in st.working.iter().zip(&st.multipliers) {
            // Internal: g + Σ μ_w row_w = 0, row_w = ∇g_c / s_c, so μ_c = μ_w / s_c; the sum
            // row's μ is −λ.
            match a.tags[w] {
                CoupledConstraint::Sum => s.multiplier = Some(-mu),
                constraint => s.active.push(ActiveConstraint {
                    constraint,
                    multiplier: mu / a.scale[w],
                }),
            }
        }
    }

    /// Clarabel on the coupled QP in α (the reference).
    fn solve_clarabel_reduced(
        &mut self,
        problem: &CoupledProblem,
    ) -> Result<CoupledOutcome<'_>, SolverError> {
        let tol = self.settings.reduction.degeneracy_tol;
        if let Some(reason) = self.assembly.build(problem, tol)? {
            return self.infeasible(reason);
        }
        let a = &self.assembly;
        let qp = &a.qp;
        let (l, m) = (qp.n, qp.rows());
        let p = DMatrix::from_column_slice(l, l, &qp.h);
        let amat = DMatrix::from_row_slice(m, l, &qp.a);
        let run = run_clarabel(
            "coupled-reduced",
            &p,
            &qp.c,
            &amat,
            &qp.b,
            1,
            &self.settings.clarabel,
        )?;
        self.iterations = Some(run.iterations);
        if run.infeasible {
            return self.infeasible(CoupledInfeasibility::NoDistribution {
                backend: "clarabel-reduced",
            });
        }
        let s = &mut self.solution;
        s.backend = "clarabel-reduced";
        s.alpha.clone_from(&run.x);
        s.wrench = *problem.wrench();
        // Clarabel's KKT: Px + q + Aᵀz = 0, so z_0 = −λ (as the reduced back-end).
        s.multiplier = Some(-run.z[0]);
        s.active.clear();
        fill_zero_internal(s, problem, a, &run.x);
        Ok(CoupledOutcome::Optimal(&self.solution))
    }

    /// The full formulation on Clarabel (`bounded`) or the pseudo-inverse (module docs).
    fn solve_full(
        &mut self,
        problem: &CoupledProblem,
        bounded: bool,
    ) -> Result<CoupledOutcome<'_>, SolverError> {
        let l = problem.num_grips();
        let n = 6 * l;
        // Quadratic data in the variables x = [y_0; …; y_{l−1}]: y_k = F_k (Clarabel) or
        // h_k = R_k F_k (pseudo-inverse), with the torque maps T_k = J_kᵀ (for F_k) or
        // V_k = J_kᵀ R_k⁻¹ (for h_k): τ_r = u_r + Σ_{k∈r} T_k y_k, P_(ab) = 2 T_bᵀ Q_r T_a.
        let maps: Vec<DMatrix<f64>> = problem
            .grips()
            .iter()
            .map(|g| {
                let grip = &problem.robots()[g.robot].grips[g.grip];
                if bounded {
                    grip.jacobian.transpose()
                } else {
                    let v = grip.jacobian.transpose() * wrench_transfer_inverse(&grip.offset);
                    DMatrix::from_iterator(v.nrows(), 6, v.iter().copied())
                }
            })
            .collect();
        let mut p = DMatrix::zeros(n, n);
        let mut q = DVector::zeros(n);
        for (r, robot) in problem.robots().iter().enumerate() {
            let w = DMatrix::from_diagonal(&robot.weights);
            for a in problem.grip_range(r) {
                let qa = &w * &maps[a];
                q.rows_mut(6 * a, 6)
                    .copy_from(&(qa.transpose() * &robot.bias * 2.0));
                for b in problem.grip_range(r) {
                    let blk = maps[b].transpose() * &qa * 2.0;
                    p.view_mut((6 * b, 6 * a), (6, 6)).copy_from(&blk);
                }
            }
        }
        let mut ys = vec![Vector6::zeros(); l];
        let backend;
        if bounded {
            backend = "clarabel-full";
            let mut rows: Vec<(usize, usize, f64, f64)> = Vec::new();
            for (r, robot) in problem.robots().iter().enumerate() {
                for j in 0..robot.dof() {
                    if robot.tau_max[j].is_finite() {
                        rows.push((r, j, 1.0, robot.tau_max[j] - robot.bias[j]));
                    }
                    if robot.tau_min[j].is_finite() {
                        rows.push((r, j, -1.0, -(robot.tau_min[j] - robot.bias[j])));
                    }
                }
            }
            let mut a = DMatrix::zeros(6 + rows.len(), n);
            let mut b = vec![0.0; 6 + rows.len()];
            // Σ_k R_k F_k = F.
            for (k, g) in problem.grips().iter().enumerate() {
                let rk = wrench_transfer(&problem.robots()[g.robot].grips[g.grip].offset);
                a.view_mut((0, 6 * k), (6, 6)).copy_from(&rk);
            }
            b[..6].copy_from_slice(problem.wrench().as_slice());
            for (row, &(r, j, sign, rhs)) in rows.iter().enumerate() {
                for k in problem.grip_range(r) {
                    for c in 0..6 {
                        a[(6 + row, 6 * k + c)] = sign * maps[k][(j, c)];
                    }
                }
                b[6 + row] = rhs;
            }
            let run = run_clarabel(
                "coupled-full",
                &p,
                q.as_slice(),
                &a,
                &b,
                6,
                &self.settings.clarabel,
            )?;
            self.iterations = Some(run.iterations);
            if run.infeasible {
                return self.infeasible(CoupledInfeasibility::NoDistribution { backend });
            }
            for (k, y) in ys.iter_mut().enumerate() {
                *y = Vector6::from_column_slice(&run.x[6 * k..6 * k + 6]);
            }
        } else {
            backend = "pseudo-inverse";
            let sol = solve_wrench_kkt(&p, &q, problem.wrench(), l)?;
            for (k, y) in ys.iter_mut().enumerate() {
                *y = Vector6::from_column_slice(&sol.as_slice()[6 * k..6 * k + 6]);
            }
        }
        let s = &mut self.solution;
        s.backend = backend;
        s.multiplier = None;
        s.active.clear();
        s.violations.clear();
        s.wrench = *problem.wrench();
        s.grip_wrenches.clear();
        s.reference_wrenches.clear();
        for (g, y) in problem.grips().iter().zip(&ys) {
            let offset = problem.robots()[g.robot].grips[g.grip].offset;
            let (fk, hk) = if bounded {
                (*y, grip_to_reference(&offset, y))
            } else {
                (reference_to_grip(&offset, y), *y)
            };
            s.grip_wrenches.push(fk);
            s.reference_wrenches.push(hk);
        }
        s.torques.clear();
        s.cost = 0.0;
        for (r, robot) in problem.robots().iter().enumerate() {
            let mut t = robot.bias.clone();
            for k in problem.grip_range(r) {
                let g = &robot.grips[k - problem.grip_range(r).start];
                t += g.jacobian.tr_mul(&s.grip_wrenches[k]);
            }
            s.cost += t.dot(&robot.weights.component_mul(&t));
            if !bounded {
                for j in 0..robot.dof() {
                    let (lo, hi) = (robot.tau_min[j], robot.tau_max[j]);
                    let (bound, limit) = if t[j] > hi {
                        (TorqueBound::Max, hi)
                    } else if t[j] < lo {
                        (TorqueBound::Min, lo)
                    } else {
                        continue;
                    };
                    s.violations.push(BoundViolation {
                        robot: r,
                        joint: j,
                        bound,
                        torque: t[j],
                        limit,
                        excess: (t[j] - limit).abs(),
                    });
                }
            }
            s.torques.push(t);
        }
        s.alpha.clear();
        if s.wrench.iter().any(|&x| x != 0.0) {
            s.alpha = split_along_resultant(&s.reference_wrenches, &s.wrench).shares;
        }
        Ok(CoupledOutcome::Optimal(&self.solution))
    }
}

/// `dst` ← `src` element-wise, reusing `dst`'s vectors when their lengths agree.
fn clone_vectors(dst: &mut Vec<DVector<f64>>, src: &[DVector<f64>]) {
    dst.truncate(src.len());
    for (i, v) in src.iter().enumerate() {
        if i < dst.len() {
            if dst[i].len() == v.len() {
                dst[i].copy_from(v);
            } else {
                dst[i] = v.clone();
            }
        } else {
            dst.push(v.clone());
        }
    }
}

/// Torques `τ_r = u_r + Σ_k α_k V_k F`, wrenches `h_k = α_k F`, `F_k = α_k R_k⁻¹ F` and Φ, for
/// shares α (reusing `s`'s buffers when shapes agree).
fn fill_zero_internal(
    s: &mut CoupledDistribution,
    p: &CoupledProblem,
    a: &Assembly,
    alpha: &[f64],
) {
    let f = *p.wrench();
    s.violations.clear();
    s.reference_wrenches.clear();
    s.grip_wrenches.clear();
    for (k, &x) in alpha.iter().enumerate() {
        s.reference_wrenches.push(f * x);
        s.grip_wrenches.push(a.grip_unit[k] * x);
    }
    s.torques.truncate(p.num_robots());
    let mut cost = 0.0;
    for (r, robot) in p.robots().iter().enumerate() {
        let n = robot.dof();
        if r == s.torques.len() {
            s.torques.push(DVector::zeros(n));
        } else if s.torques[r].len() != n {
            s.torques[r] = DVector::zeros(n);
        }
        let t = &mut s.torques[r];
        t.copy_from(&robot.bias);
        for k in p.grip_range(r) {
            let vf = &a.vf[a.vf_start[k]..a.vf_start[k] + n];
            for (tj, &v) in t.iter_mut().zip(vf) {
                *tj += alpha[k] * v;
            }
        }
        cost += t
            .iter()
            .zip(robot.weights.iter())
            .map(|(&x, &w)| w * x * x)
            .sum::<f64>();
    }
    s.cost = cost;
}
