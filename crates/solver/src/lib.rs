//! loadshare-solver: the Choi–Lee optimal load distribution for several robots rigidly grasping
//! one object, reference solvers on Clarabel, and the grasp's internal-force subspaces
//! (Mercorelli). It takes matrices, not URDFs: it does not depend on loadshare-dynamics.
//!
//! # Load distribution (Choi–Lee)
//! Build a [`LoadProblem`] (the object's wrench F and each robot's Jacobian, offset, bias torque,
//! bounds and weights, validated once), then solve it with the one entry point:
//!
//! ```
//! # use loadshare_solver::*;
//! # use nalgebra::{DMatrix, DVector, Vector3, Vector6};
//! # let robot = |y: f64| RobotTerms::unbounded(DMatrix::identity(6, 6), Vector3::new(0.0, y, 0.0),
//! #     DVector::zeros(6));
//! # let problem = LoadProblem::from_wrench(Vector6::new(0.0, 0.0, 19.62, 0.0, 0.0, 0.0),
//! #     vec![robot(0.5), robot(-0.5)]).unwrap();
//! let mut solver = LoadSolver::with_method(LoadMethod::ClarabelFull, &SolverSettings::default());
//! match solver.solve(&problem)? {
//!     LoadOutcome::Optimal(d) => println!("shares {:?}, cost {}", d.alpha, d.cost),
//!     LoadOutcome::Infeasible(why) => println!("{why}"), // or why.describe(&names)
//! }
//! # Ok::<(), SolverError>(())
//! ```
//!
//! Every method returns the same [`LoadOutcome`]: a [`LoadDistribution`] (shares, torques,
//! reference and grip wrenches, cost, …) or a typed [`Infeasibility`] that carries every number
//! of its explanation and renders it, naming robots and joints through [`Names`]. The methods are
//! back-ends behind two small traits, [`ReducedQpSolver`] (after the reduction to the shares α,
//! eq. 3–18) and [`FullQpSolver`] (the full formulation, eq. 9).
//!
//! # Robots with several grips (the coupled distribution, issue #15)
//! A robot whose grips share joints (a dual-arm torso) is a [`MultiGripRobot`] of
//! [`GripTerms`] in a [`CoupledProblem`]; [`CoupledSolver`] solves the zero-internal-force QP in
//! the per-grip shares α (Choi–Lee eq. 12–18 generalised, derivation in the `coupled` module
//! docs and `docs/coupled_distribution.md`) with the same [`LoadMethod`]s, exactly by a dense
//! active-set QP, and by today's knapsack when every robot has one grip. It returns a
//! [`CoupledOutcome`]: a [`CoupledDistribution`] or a [`CoupledInfeasibility`] naming robot,
//! joint, bound and the grips that load the joint ([`GripNames`]).
//!
//! # Pads held by friction (issue #16)
//! Robots pressing flat rectangular pads on the object ([`PadContact`]: pad frame, half-sizes,
//! μ, safety margin, minimum normal force) in a [`FrictionProblem`]; [`FrictionSolver`] minimises
//! Choi–Lee's torque cost (eq. 8) with each pad's four corner forces in their margined Coulomb
//! cones (second-order cones, Clarabel), the Newton–Euler equation and the torque bounds. It
//! returns a [`FrictionOutcome`]: a [`FrictionDistribution`] (per pad: normal force, friction
//! margins, centre of pressure, the squeeze) or a [`FrictionInfeasibility`] naming the binding
//! cones and joints and the minimum μ that would work ([`MinFriction`]). See
//! `docs/friction_distribution.md`.
//!
//! # Grasp and internal forces (Mercorelli)
//! [`GraspMatrix`], the internal-force projectors ([`InternalForceProjector`],
//! [`internal_force_report`]), the linearised model's reachable subspaces ([`LinearisedModel`])
//! and the [`Subspace`] algebra they need.
//!
//! # Errors
//! [`SolverError`] (load distribution) and [`GraspError`] (grasp code) name the robot, joint,
//! contact or input at fault; each message is complete in itself (no error here has a
//! `source()`).

// Load distribution (Choi–Lee).
mod active_set;
mod backend;
mod clarabel;
mod clarabel_reduced;
mod coupled;
mod coupled_solver;
mod friction;
mod friction_dense;
mod friction_reach;
mod friction_solver;
mod full_qp;
mod infeasibility;
mod knapsack;
mod method;
mod pipeline;
mod problem;
mod pseudo_inverse;
mod reduction;
mod restriction;
mod resultant_split;
mod share_qp;
mod transfer;
mod two_robot;

// Grasp and internal forces (Mercorelli).
mod grasp;
mod internal;
mod linearised;
mod subspace;

mod error;

// The problem.
pub use problem::{LoadProblem, ObjectState, RobotTerms};
// The one entry point, its settings and its result.
pub use clarabel::ClarabelSettings;
pub use method::LoadMethod;
pub use pipeline::{
    ACTIVE_SHARE_TOL, ActiveBounds, BoundViolation, LoadDistribution, LoadOutcome, LoadSolver,
    SolverSettings,
};
pub use reduction::{ReducedProblem, ReductionOptions, alpha_sum_tolerance};
pub use resultant_split::{ResultantSplit, split_along_resultant};
// Why there is no distribution, and its text.
pub use infeasibility::{
    AlphaBoundSource, Describe, Indices, Infeasibility, Names, ShareLimit, TorqueBound,
};
// Robots with several grips sharing joints: the coupled distribution (issue #15).
pub use coupled::{CoupledProblem, GripRef, GripTerms, MultiGripRobot};
pub use coupled_solver::{
    ActiveConstraint, COUPLED_FEASIBILITY_TOL, CoupledConstraint, CoupledDescribe,
    CoupledDistribution, CoupledInfeasibility, CoupledOutcome, CoupledSolver, GripNames,
    JointConflict,
};
// Pads held by friction (issue #16): the friction-cone distribution.
pub use friction::{FrictionProblem, PadContact};
pub use friction_reach::{
    REACHABILITY_TOL, Reachability, SqueezeReachability, squeeze_reachability,
};
pub use friction_solver::{
    BindingConstraint, CERTIFICATE_WEIGHT_TOL, FrictionBackend, FrictionConstraint,
    FrictionDescribe, FrictionDistribution, FrictionInfeasibility, FrictionOutcome,
    FrictionSettings, FrictionSolver, MinFriction, PadReport,
};
// Back-ends.
pub use backend::{FullQpSolver, FullStatus, ReducedQpSolver, ReducedStatus};
pub use clarabel_reduced::ClarabelReducedSolver;
pub use full_qp::ClarabelFullSolver;
pub use knapsack::{KnapsackSolver, KnapsackWorkspace, solve_quadratic_knapsack};
pub use pseudo_inverse::PseudoInverseSolver;
pub use two_robot::{TwoRobotCase, TwoRobotClosedForm, TwoRobotSolution, two_robot_closed_form};
// Oracles and comparisons.
pub use restriction::{RestrictionCost, restriction_cost, restriction_ratio};
pub use share_qp::{ShareQpSolution, solve_share_qp_clarabel};
// Moving wrenches between grip and reference points (eq. 3–5).
pub use transfer::{
    cross_matrix, grip_to_reference, reference_to_grip, torque_map, wrench_transfer,
    wrench_transfer_inverse,
};

// Grasp and internal forces.
pub use grasp::{GRASP_RANK_TOLERANCE, GraspContactModel, GraspMatrix};
pub use internal::{
    InternalComponent, InternalForceProjector, InternalForceReport, InternalMetric,
    internal_force_report,
};
pub use linearised::LinearisedModel;
pub use subspace::{
    KRYLOV_RANK_TOLERANCE, SUBSPACE_ANGLE_TOLERANCE, SUBSPACE_RANK_TOLERANCE, Subspace,
    subspace_numerical_rank, subspace_thin_svd,
};

// Errors.
pub use error::{GraspError, ObjectField, PadField, RobotField, SolverError};
