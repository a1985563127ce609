//! Typed errors of the load-distribution part of the crate (Choi–Lee).
//!
//! Bad input is rejected at the boundary, when a [`crate::LoadProblem`] is built or one of its
//! robots is replaced, so the hot path ([`crate::LoadSolver::solve`]) never sees malformed data.
//! Every variant names the robot (0-based index in the problem) and, where it applies, the joint
//! (0-based column of the robot's Jacobian) at fault.
//!
//! Infeasibility of the load distribution (Choi–Lee eq. 16–18) is *not* an error: it is an answer,
//! reported as [`crate::Infeasibility`] inside a successful result.

use thiserror::Error;

/// Which field of a robot's data an error refers to (Choi–Lee eq. 1, 5, 7, 8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotField {
    /// The grip Jacobian J_i (6 × n_i).
    Jacobian,
    /// The grip offset r_i (3-vector, world frame, m).
    Offset,
    /// The bias torque u_i = D q̈ + H + G (eq. 5), N·m or N per joint.
    Bias,
    /// The lower torque bound τ_min (eq. 7).
    TauMin,
    /// The upper torque bound τ_max (eq. 7).
    TauMax,
    /// The diagonal of the weight matrix Q_i (eq. 8).
    Weights,
}

impl std::fmt::Display for RobotField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RobotField::Jacobian => "jacobian",
            RobotField::Offset => "offset",
            RobotField::Bias => "bias torque u",
            RobotField::TauMin => "tau_min",
            RobotField::TauMax => "tau_max",
            RobotField::Weights => "weights",
        })
    }
}

/// Which field of the object's data an error refers to (Choi–Lee eq. 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectField {
    /// Mass m (kg).
    Mass,
    /// Inertia about the centre of mass, world frame (kg·m²).
    Inertia,
    /// Linear acceleration p̈ of the centre of mass, world frame (m/s²).
    Acceleration,
    /// Angular velocity ω, world frame (rad/s).
    AngularVelocity,
    /// Angular acceleration ω̇, world frame (rad/s²).
    AngularAcceleration,
    /// The gravity vector g_vec, world frame (m/s²), e.g. [0, 0, −9.81].
    Gravity,
    /// A directly given resultant wrench F (force first, world frame, at the reference point).
    Wrench,
}

impl std::fmt::Display for ObjectField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ObjectField::Mass => "mass",
            ObjectField::Inertia => "inertia",
            ObjectField::Acceleration => "acceleration",
            ObjectField::AngularVelocity => "angular_velocity",
            ObjectField::AngularAcceleration => "angular_acceleration",
            ObjectField::Gravity => "gravity",
            ObjectField::Wrench => "wrench",
        })
    }
}

/// Errors of the load-distribution solvers (problem validation, reference back-ends).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolverError {
    /// The problem has no robot.
    #[error("the load distribution problem has no robot")]
    NoRobots,
    /// A robot index passed to an accessor is out of range.
    #[error("robot {robot} does not exist (the problem has {count} robots)")]
    RobotIndex {
        /// The index asked for.
        robot: usize,
        /// Number of robots in the problem.
        count: usize,
    },
    /// A robot has no joint (its Jacobian has no column).
    #[error("robot {robot}: the jacobian has no column (a robot needs at least one joint)")]
    NoJoints {
        /// Robot index.
        robot: usize,
    },
    /// The Jacobian does not have 6 rows (linear rows first, then angular).
    #[error("robot {robot}: the jacobian has {rows} rows, expected 6 (linear rows first)")]
    JacobianRows {
        /// Robot index.
        robot: usize,
        /// Rows found.
        rows: usize,
    },
    /// A per-joint vector does not have n_i entries (n_i = number of Jacobian columns).
    #[error("robot {robot}: {field} has {found} entries, expected {expected} (one per joint)")]
    DimensionMismatch {
        /// Robot index.
        robot: usize,
        /// Offending field.
        field: RobotField,
        /// n_i.
        expected: usize,
        /// Length found.
        found: usize,
    },
    /// NaN or ±∞ in a robot field where only finite numbers are allowed. For the torque bounds,
    /// NaN is never allowed, −∞ is allowed only in τ_min and +∞ only in τ_max.
    #[error(
        "robot {robot}, {field}, index {index}: value {value} is not allowed (NaN, or an infinity where none may be)"
    )]
    NonFinite {
        /// Robot index.
        robot: usize,
        /// Offending field.
        field: RobotField,
        /// Joint index (for the Jacobian: the column; the row is in `row`; for the offset: the
        /// component 0..3).
        index: usize,
        /// For the Jacobian, the row (0..6) of the bad entry; `None` for vectors.
        row: Option<usize>,
        /// The bad value.
        value: f64,
    },
    /// A weight w_ij of Q_i = diag(w_i1, …) (eq. 8) is not strictly positive.
    #[error(
        "robot {robot}, joint {joint}: weight {weight} must be strictly positive (Q_i is positive definite, eq. 8)"
    )]
    NonPositiveWeight {
        /// Robot index.
        robot: usize,
        /// Joint index.
        joint: usize,
        /// The weight.
        weight: f64,
    },
    /// τ_min > τ_max for a joint (eq. 7).
    #[error("robot {robot}, joint {joint}: tau_min = {tau_min} exceeds tau_max = {tau_max}")]
    BoundsReversed {
        /// Robot index.
        robot: usize,
        /// Joint index.
        joint: usize,
        /// Lower bound.
        tau_min: f64,
        /// Upper bound.
        tau_max: f64,
    },
    /// NaN or ±∞ in the object data or the gravity vector.
    #[error("object: {field}, index {index}: value {value} is not finite")]
    NonFiniteObject {
        /// Offending field.
        field: ObjectField,
        /// Component index (row-major `3 * row + col` for the inertia).
        index: usize,
        /// The bad value.
        value: f64,
    },
    /// Negative object mass.
    #[error("object: mass {mass} is negative")]
    NegativeMass {
        /// The mass (kg).
        mass: f64,
    },
    /// The inertia tensor is not symmetric (beyond a relative 1e-9 of its largest entry).
    #[error("object: inertia is not symmetric: I[{row}][{col}] - I[{col}][{row}] = {difference}")]
    InertiaNotSymmetric {
        /// Row of the worst pair.
        row: usize,
        /// Column of the worst pair.
        col: usize,
        /// `I[row][col] − I[col][row]`.
        difference: f64,
    },
    /// The inertia tensor is singular or not positive definite: its smallest eigenvalue is not
    /// above 1e-12 times its largest (or the largest is not positive).
    #[error(
        "object: inertia is singular or not positive definite (eigenvalues {min_eigenvalue} .. {max_eigenvalue})"
    )]
    InertiaNotPositiveDefinite {
        /// Smallest eigenvalue (kg·m²).
        min_eigenvalue: f64,
        /// Largest eigenvalue (kg·m²).
        max_eigenvalue: f64,
    },
    /// A computed quantity (the wrench F, V_i F, a_i, b_i, c_i) overflowed to ±∞ or NaN although
    /// the inputs were finite.
    #[error("robot {robot:?}: {quantity} is not finite ({value}); inputs are too large")]
    NonFiniteResult {
        /// Robot index, if the quantity belongs to one robot.
        robot: Option<usize>,
        /// Name of the quantity.
        quantity: &'static str,
        /// The value.
        value: f64,
    },
    /// A back-end was asked to solve a problem shape it does not handle (e.g. the two-robot
    /// closed form with l ≠ 2).
    #[error("{backend}: cannot solve a problem with {robots} robots")]
    UnsupportedRobotCount {
        /// Back-end name.
        backend: &'static str,
        /// Number of robots.
        robots: usize,
    },
    /// Clarabel refused the problem data or settings.
    #[error("clarabel ({problem}): setup failed: {message}")]
    ClarabelSetup {
        /// Which reference problem ("reduced", "reduced-torque", "full").
        problem: &'static str,
        /// Clarabel's message.
        message: String,
    },
    /// Clarabel stopped without a solution or an infeasibility certificate.
    #[error("clarabel ({problem}): stopped with status {status} after {iterations} iterations")]
    ClarabelFailed {
        /// Which reference problem.
        problem: &'static str,
        /// Clarabel's status, formatted.
        status: String,
        /// Iterations used.
        iterations: u32,
    },
    /// A reduced-QP back-end declared infeasible a problem the exact reduction found feasible.
    #[error(
        "back-end {backend} reports infeasible a problem whose reduction (eq. 14-17) is feasible"
    )]
    BackendDisagrees {
        /// Back-end name.
        backend: &'static str,
    },
}
