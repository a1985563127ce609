//! Typed errors of the crate: [`SolverError`] for the load distribution (Choi–Lee) and
//! [`GraspError`] for the grasp, internal-force, subspace and linearised-model code
//! (Mercorelli). This module depends on no other module of the crate.
//!
//! # Load distribution
//! Bad input is rejected at the boundary, when a [`crate::LoadProblem`] is built or one of its
//! robots is replaced, so the hot path ([`crate::LoadSolver::solve`]) never sees malformed data.
//! Every variant names the robot (0-based index in the problem) and, where it applies, the joint
//! (0-based column of the robot's Jacobian) at fault.
//!
//! Infeasibility of the load distribution (Choi–Lee eq. 16–18) is *not* an error: it is an answer,
//! reported as [`crate::Infeasibility`] inside a successful result.

pub(crate) use loadshare_numfmt::Num;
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
    ///
    /// Display: `robot 1: jacobian[row 2, joint 3] is NaN (must be finite)`,
    /// `robot 0: offset z (component 2) is inf (must be finite)`,
    /// `robot 0, joint 3: tau_min is NaN (tau_min may be -inf, but not NaN or +inf)`.
    #[error(fmt = fmt_non_finite)]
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
        "robot {robot}, joint {joint}: weight {} must be strictly positive (Q_i is positive definite, eq. 8)",
        Num(*weight)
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
    #[error(
        "robot {robot}, joint {joint}: tau_min = {} exceeds tau_max = {}",
        Num(*tau_min),
        Num(*tau_max)
    )]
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
    ///
    /// Display: `object: inertia[row 1, col 2] is NaN (must be finite)`,
    /// `object: gravity z (component 2) is inf (must be finite)`, `object: mass is NaN …`.
    #[error(fmt = fmt_non_finite_object)]
    NonFiniteObject {
        /// Offending field.
        field: ObjectField,
        /// Component index (row-major `3 * row + col` for the inertia).
        index: usize,
        /// The bad value.
        value: f64,
    },
    /// Negative object mass.
    #[error("object: mass {} is negative", Num(*mass))]
    NegativeMass {
        /// The mass (kg).
        mass: f64,
    },
    /// The inertia tensor is not symmetric (beyond a relative 1e-9 of its largest entry).
    #[error(
        "object: inertia is not symmetric: I[{row}][{col}] - I[{col}][{row}] = {}",
        Num(*difference)
    )]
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
        "object: inertia is singular or not positive definite (eigenvalues {} .. {})",
        Num(*min_eigenvalue),
        Num(*max_eigenvalue)
    )]
    InertiaNotPositiveDefinite {
        /// Smallest eigenvalue (kg·m²).
        min_eigenvalue: f64,
        /// Largest eigenvalue (kg·m²).
        max_eigenvalue: f64,
    },
    /// A computed quantity (the wrench F, V_i F, a_i, b_i, c_i) overflowed to ±∞ or NaN although
    /// the inputs were finite.
    ///
    /// Display: `robot 1: a_i (eq. 12) is not finite (inf); the inputs are too large`, or without
    /// the robot prefix for a quantity of the whole problem.
    #[error(fmt = fmt_non_finite_result)]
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
    /// A reduced-QP back-end that is not an oracle ([`crate::ReducedQpSolver::is_oracle`])
    /// declared infeasible a problem the exact reduction found feasible.
    #[error(
        "back-end {backend} reports infeasible a problem whose reduction (eq. 14-17) is feasible"
    )]
    BackendDisagrees {
        /// Back-end name.
        backend: &'static str,
    },
    /// A robot of a coupled problem ([`crate::MultiGripRobot`]) has no grip.
    #[error("robot {robot}: has no grip (a multi-grip robot needs at least one)")]
    NoGrips {
        /// Robot index.
        robot: usize,
    },
    /// A grip Jacobian of a multi-grip robot is not 6 × n_r (6 rows, linear first; one column
    /// per joint of the robot, n_r = the columns of its grip 0, zero columns for the joints that
    /// do not move the grip).
    #[error(
        "robot {robot}, grip {grip}: the jacobian is {rows}x{cols}, expected 6x{expected_cols} \
         (linear rows first, one column per joint of the robot)"
    )]
    GripJacobianShape {
        /// Robot index.
        robot: usize,
        /// Grip index within the robot.
        grip: usize,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
        /// n_r.
        expected_cols: usize,
    },
    /// NaN or ±∞ in a grip's Jacobian or offset ([`crate::GripTerms`]).
    ///
    /// Display: `robot 0, grip 1: jacobian[row 2, joint 3] is NaN (must be finite)`,
    /// `robot 0, grip 1: offset z (component 2) is inf (must be finite)`.
    #[error(
        "robot {robot}, grip {grip}: {}",
        match (field, row) {
            (RobotField::Jacobian, Some(row)) => format!("jacobian[row {row}, joint {index}] is {value} (must be finite)"),
            _ => format!("{field} {} (component {index}) is {value} (must be finite)", component_name(*index, false)),
        }
    )]
    GripNonFinite {
        /// Robot index.
        robot: usize,
        /// Grip index within the robot.
        grip: usize,
        /// [`RobotField::Jacobian`] or [`RobotField::Offset`].
        field: RobotField,
        /// Jacobian: the joint (column); offset: the component 0..3.
        index: usize,
        /// Jacobian: the row 0..6; `None` for the offset.
        row: Option<usize>,
        /// The bad value.
        value: f64,
    },
    /// A grip index passed to an accessor is out of range.
    #[error("robot {robot}: grip {grip} does not exist (the robot has {count} grips)")]
    GripIndex {
        /// Robot index.
        robot: usize,
        /// The grip index asked for.
        grip: usize,
        /// Number of grips of the robot.
        count: usize,
    },
    /// An in-place update ([`crate::CoupledProblem::set_robot`]) would change the problem's
    /// shape (number of grips of a robot), which the grip numbering depends on.
    #[error(
        "robot {robot}: has {expected} grips, the replacement has {found} (build a new problem to change the grips)"
    )]
    GripCountChanged {
        /// Robot index.
        robot: usize,
        /// Grips before.
        expected: usize,
        /// Grips of the replacement.
        found: usize,
    },
    /// A friction problem ([`crate::FrictionProblem`]) needs one pad per robot.
    #[error("the friction problem has {robots} robots but {pads} pads (one pad per robot)")]
    PadCount {
        /// Robots given.
        robots: usize,
        /// Pads given.
        pads: usize,
    },
    /// A pad's field is NaN or infinite, or outside its range (`rule` states the range).
    ///
    /// Display: `robot 1, pad: mu = -0.5 is invalid (must be finite and > 0)`.
    #[error("robot {robot}, pad: {field}{} = {} is invalid (must be {rule})", match index { Some(i) => format!("[{i}]"), None => String::new() }, Num(*value))]
    InvalidPad {
        /// Robot index (its one pad).
        robot: usize,
        /// Offending field.
        field: PadField,
        /// Component (half-size 0/1; rotation row-major 3·row + col), if the field has several.
        index: Option<usize>,
        /// The bad value.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// A pad's rotation is not a rotation: `‖RᵀR − I‖_max` or `|det R − 1|` exceeds 1e-9.
    #[error(
        "robot {robot}, pad: rotation is not orthonormal with det +1 (max |RᵀR - I| = {}, det = {})",
        Num(*orthonormality_error),
        Num(*determinant)
    )]
    PadRotationInvalid {
        /// Robot index.
        robot: usize,
        /// `max_kl |(RᵀR − I)_kl|`.
        orthonormality_error: f64,
        /// `det R`.
        determinant: f64,
    },
    /// The active-set solver of the coupled QP did not terminate within its iteration limit
    /// (cycling on a degenerate vertex; never observed, reported instead of looping).
    #[error(
        "the coupled active-set solver stopped after {iterations} iterations without an optimum"
    )]
    ActiveSetStalled {
        /// Iterations used.
        iterations: usize,
    },
}

/// Which field of a pad contact ([`crate::PadContact`]) an error refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PadField {
    /// The pad frame's rotation (pad frame → world, column 2 the inward normal).
    Rotation,
    /// The half-sizes (a, b) of the rectangle along the pad's x and y axes (m).
    HalfSize,
    /// The friction coefficient μ.
    Mu,
    /// The safety margin (planned cone μ' = μ / (1 + margin)).
    Margin,
    /// The minimum normal force (N).
    MinNormalForce,
}

impl std::fmt::Display for PadField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PadField::Rotation => "rotation",
            PadField::HalfSize => "half_size",
            PadField::Mu => "mu",
            PadField::Margin => "margin",
            PadField::MinNormalForce => "min_normal_force",
        })
    }
}

/// Errors of the grasp / internal-force / linearised-model code. Each names the offending
/// input (and contact, row, column where it applies).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GraspError {
    /// A grasp needs at least one contact.
    #[error("grasp has no contacts (need at least one grip offset)")]
    NoContacts,
    /// A grip offset has a NaN or infinite component.
    #[error(
        "grip offset r_{contact} of contact {contact}: component {axis} is not finite ({value})"
    )]
    NonFiniteOffset {
        /// Contact (robot) index, 0-based.
        contact: usize,
        /// "x", "y" or "z".
        axis: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A matrix or vector has the wrong shape.
    #[error("{input}: expected a {expected_rows}×{expected_cols} matrix, got {rows}×{cols}")]
    Dimension {
        /// Name of the input.
        input: &'static str,
        /// Expected rows.
        expected_rows: usize,
        /// Expected columns.
        expected_cols: usize,
        /// Actual rows.
        rows: usize,
        /// Actual columns.
        cols: usize,
    },
    /// The number of grip wrenches does not match the number of contacts.
    #[error("{input}: expected {expected} entries (one per contact), got {found}")]
    ContactCount {
        /// Name of the input.
        input: &'static str,
        /// Number of contacts of the grasp.
        expected: usize,
        /// Number given.
        found: usize,
    },
    /// A NaN or infinite entry.
    #[error("{input}: entry ({row}, {col}) is not finite ({value})")]
    NonFinite {
        /// Name of the input.
        input: &'static str,
        /// Row (for a stacked vector: the component index).
        row: usize,
        /// Column (0 for a vector).
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A matrix that must be symmetric is not (|a_ij − a_ji| > 1e-9 · max|a|).
    #[error(
        "{input}: not symmetric, entries ({row}, {col}) and ({col}, {row}) differ by {difference}"
    )]
    NotSymmetric {
        /// Name of the input.
        input: &'static str,
        /// Row of the worst pair.
        row: usize,
        /// Column of the worst pair.
        col: usize,
        /// |a_ij − a_ji|.
        difference: f64,
    },
    /// A matrix that must be symmetric positive definite is not (Cholesky fails).
    #[error("{input}: not positive definite{}", match contact { Some(c) => format!(" (diagonal block of contact {c})"), None => String::new() })]
    NotPositiveDefinite {
        /// Name of the input.
        input: &'static str,
        /// The contact whose diagonal block fails, when it can be named.
        contact: Option<usize>,
    },
    /// G K Gᵀ is singular: the grasp is indeterminate (ker Gᵀ ≠ 0), so the stiffness-weighted
    /// projector and Theorem 1 of Mercorelli are undefined.
    #[error(
        "G K Gᵀ is singular: the grasp is indeterminate (rank G = {rank} < {rows}); the stiffness-weighted projector needs ker Gᵀ = 0"
    )]
    IndeterminateGrasp {
        /// Numerical rank of G.
        rank: usize,
        /// Rows of G.
        rows: usize,
    },
    /// An input matrix has no rows or no columns where at least one is needed.
    #[error("{input} is empty (no rows or no columns)")]
    Empty {
        /// Name of the input.
        input: &'static str,
    },
    /// A rank tolerance that is negative, NaN or infinite.
    #[error("rank tolerance must be finite and non-negative, got {value}")]
    InvalidTolerance {
        /// The offending value.
        value: f64,
    },
    /// Two subspaces (or a subspace and a vector/matrix) live in spaces of different dimension.
    #[error("subspace dimension mismatch: ambient dimension {left} vs {right}")]
    AmbientMismatch {
        /// Ambient dimension of the left operand.
        left: usize,
        /// Ambient dimension of the right operand.
        right: usize,
    },
}

/// Name of component `index` of a 3-vector (`x`, `y`, `z`) or of a wrench (force first).
fn component_name(index: usize, wrench: bool) -> &'static str {
    const XYZ: [&str; 3] = ["x", "y", "z"];
    const WRENCH: [&str; 6] = [
        "force x", "force y", "force z", "moment x", "moment y", "moment z",
    ];
    if wrench {
        WRENCH.get(index).copied().unwrap_or("?")
    } else {
        XYZ.get(index).copied().unwrap_or("?")
    }
}

/// Display of [`SolverError::NonFinite`]: names robot, joint (and Jacobian row) in words.
fn fmt_non_finite(
    robot: &usize,
    field: &RobotField,
    index: &usize,
    row: &Option<usize>,
    value: &f64,
    f: &mut std::fmt::Formatter<'_>,
) -> std::fmt::Result {
    match (field, row) {
        (RobotField::Jacobian, Some(row)) => write!(
            f,
            "robot {robot}: jacobian[row {row}, joint {index}] is {value} (must be finite)"
        ),
        (RobotField::Jacobian, None) => write!(
            f,
            "robot {robot}: jacobian column of joint {index} holds {value} (must be finite)"
        ),
        (RobotField::Offset, _) => write!(
            f,
            "robot {robot}: offset {} (component {index}) is {value} (must be finite)",
            component_name(*index, false)
        ),
        (RobotField::TauMin, _) => write!(
            f,
            "robot {robot}, joint {index}: tau_min is {value} (tau_min may be -inf, but not NaN or +inf)"
        ),
        (RobotField::TauMax, _) => write!(
            f,
            "robot {robot}, joint {index}: tau_max is {value} (tau_max may be +inf, but not NaN or -inf)"
        ),
        (RobotField::Bias | RobotField::Weights, _) => write!(
            f,
            "robot {robot}, joint {index}: {field} is {value} (must be finite)"
        ),
    }
}

/// Display of [`SolverError::NonFiniteObject`].
fn fmt_non_finite_object(
    field: &ObjectField,
    index: &usize,
    value: &f64,
    f: &mut std::fmt::Formatter<'_>,
) -> std::fmt::Result {
    match field {
        ObjectField::Mass => write!(f, "object: mass is {value} (must be finite)"),
        ObjectField::Inertia => write!(
            f,
            "object: inertia[row {}, col {}] is {value} (must be finite)",
            index / 3,
            index % 3
        ),
        ObjectField::Wrench => write!(
            f,
            "object: wrench {} (component {index}) is {value} (must be finite)",
            component_name(*index, true)
        ),
        _ => write!(
            f,
            "object: {field} {} (component {index}) is {value} (must be finite)",
            component_name(*index, false)
        ),
    }
}

/// Display of [`SolverError::NonFiniteResult`]: the robot prefix only when there is a robot.
fn fmt_non_finite_result(
    robot: &Option<usize>,
    quantity: &&'static str,
    value: &f64,
    f: &mut std::fmt::Formatter<'_>,
) -> std::fmt::Result {
    if let Some(robot) = robot {
        write!(f, "robot {robot}: ")?;
    }
    write!(
        f,
        "{quantity} is not finite ({value}); the inputs are too large"
    )
}
