//! Problem data of the Choi–Lee optimal load distribution: the object, the robots, and the
//! resultant wrench F (Choi–Lee eq. 1–8).
//!
//! # Conventions (stated once, used everywhere in the load-distribution modules)
//!
//! * **Frames.** Every vector and matrix is expressed in the *world* frame. Wrenches are stacked
//!   *force first*: `[f (N); m (N·m)]`.
//! * **Reference point.** The object's reference point is its centre of mass. Its inertia `I` is
//!   taken about the centre of mass, in world axes.
//! * **The resultant wrench** (Choi–Lee eq. 2). `F` is the wrench the robots together apply
//!   **on** the object, at the reference point:
//!
//!   `F = [ m (p̈ − g_vec) ; I ω̇ + ω × (I ω) ]`,
//!
//!   where `g_vec` is the gravity *vector* (e.g. `[0, 0, −9.81]` m/s² with z up). The paper writes
//!   `M p̈ + M g = F` with `g` meaning the upward-pointing gravitational acceleration; with the
//!   gravity vector the sign flips, which is what is implemented. A static object held against
//!   gravity needs `F = [0, 0, m·9.81, 0, 0, 0]`.
//! * **Robot i** (Choi–Lee eq. 1, 5): `D q̈ + H + G + J_iᵀ F_i = τ_i`, where `F_i` is the wrench
//!   robot i applies **on** the object at its grip point (world axes, force first) and `J_i` is the
//!   6 × n_i grip Jacobian, world-aligned at the grip point, linear rows first (so that `J_i q̇` is
//!   `[v_grip; ω]`). `u_i = D q̈ + H + G` is the bias torque (eq. 5), known from the trajectory.
//! * **Grip offset** `r_i` = grip point − reference point, world frame, metres (eq. 3).
//! * **Torque bounds** (eq. 7) `τ_min ≤ τ_i ≤ τ_max` per joint and per instant; `−∞` / `+∞` mean
//!   "no bound".
//! * **Weights** (eq. 8) `Q_i = diag(w_i1, …, w_in)`, every `w_ij > 0`. (The paper's
//!   `diag{w_i1^n, …}` is a typo for `diag{w_i1, …}`.) Robots may have different n_i; the paper
//!   assumes n_i = 6 for convenience only.

use crate::error::{ObjectField, RobotField, SolverError};
use nalgebra::{DMatrix, DVector, Matrix3, SymmetricEigen, Vector3, Vector6};

/// The object's state at one instant (Choi–Lee eq. 2). World frame, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectState {
    /// Mass m (kg), ≥ 0.
    pub mass: f64,
    /// Inertia tensor about the centre of mass, world axes (kg·m²): symmetric positive definite.
    pub inertia: Matrix3<f64>,
    /// Linear acceleration p̈ of the centre of mass (m/s²).
    pub acceleration: Vector3<f64>,
    /// Angular velocity ω (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// Angular acceleration ω̇ (rad/s²).
    pub angular_acceleration: Vector3<f64>,
}

impl ObjectState {
    /// An object at rest (p̈ = ω = ω̇ = 0).
    pub fn at_rest(mass: f64, inertia: Matrix3<f64>) -> Self {
        Self {
            mass,
            inertia,
            acceleration: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }

    /// The resultant wrench F the robots must apply on the object at its centre of mass
    /// (Choi–Lee eq. 2, sign convention of the module docs):
    /// `F = [m (p̈ − g_vec); I ω̇ + ω × (I ω)]`, world frame, force first (N, N·m).
    pub fn required_wrench(&self, gravity: &Vector3<f64>) -> Vector6<f64> {
        let force = self.mass * (self.acceleration - gravity);
        let iw = self.inertia * self.angular_velocity;
        let moment = self.inertia * self.angular_acceleration + self.angular_velocity.cross(&iw);
        Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z)
    }

    /// F (eq. 2) of this object under `gravity`, both validated ([`Self::validate`]) and F
    /// checked finite: what every problem's constructor and `set_object` take.
    pub(crate) fn checked_wrench(
        &self,
        gravity: &Vector3<f64>,
    ) -> Result<Vector6<f64>, SolverError> {
        self.validate(gravity)?;
        let wrench = self.required_wrench(gravity);
        check_wrench(&wrench, true)?;
        Ok(wrench)
    }

    /// Validate the object and the gravity vector: finite numbers, m ≥ 0, inertia symmetric
    /// (relative 1e-9) and positive definite (smallest eigenvalue > 1e-12 × largest).
    pub fn validate(&self, gravity: &Vector3<f64>) -> Result<(), SolverError> {
        check_finite3(ObjectField::Gravity, gravity)?;
        if !self.mass.is_finite() {
            return Err(SolverError::NonFiniteObject {
                field: ObjectField::Mass,
                index: 0,
                value: self.mass,
            });
        }
        if self.mass < 0.0 {
            return Err(SolverError::NegativeMass { mass: self.mass });
        }
        for r in 0..3 {
            for c in 0..3 {
                let v = self.inertia[(r, c)];
                if !v.is_finite() {
                    return Err(SolverError::NonFiniteObject {
                        field: ObjectField::Inertia,
                        index: 3 * r + c,
                        value: v,
                    });
                }
            }
        }
        check_finite3(ObjectField::Acceleration, &self.acceleration)?;
        check_finite3(ObjectField::AngularVelocity, &self.angular_velocity)?;
        check_finite3(ObjectField::AngularAcceleration, &self.angular_acceleration)?;
        let scale = self.inertia.amax();
        let mut worst = (0, 1, 0.0_f64);
        for r in 0..3 {
            for c in (r + 1)..3 {
                let d = self.inertia[(r, c)] - self.inertia[(c, r)];
                if d.abs() > worst.2.abs() {
                    worst = (r, c, d);
                }
            }
        }
        if worst.2.abs() > 1e-9 * scale {
            return Err(SolverError::InertiaNotSymmetric {
                row: worst.0,
                col: worst.1,
                difference: worst.2,
            });
        }
        let sym = (self.inertia + self.inertia.transpose()) * 0.5;
        // Every inertia that is clearly positive definite is settled without a decomposition
        // (`clearly_definite`); the iterative decomposition gives the verdict, and the
        // eigenvalues the error reports, otherwise.
        if clearly_definite(&sym) {
            return Ok(());
        }
        let eig = SymmetricEigen::new(sym).eigenvalues;
        let (lo, hi) = (eig.min(), eig.max());
        if !(hi > 0.0 && lo > 1e-12 * hi) {
            return Err(SolverError::InertiaNotPositiveDefinite {
                min_eigenvalue: lo,
                max_eigenvalue: hi,
            });
        }
        Ok(())
    }
}

/// A symmetric 3 × 3 matrix whose smallest eigenvalue is certainly above 1e-6 of its largest
/// (so above `ObjectState::validate`'s 1e-12), from the coefficients of its characteristic
/// polynomial `λ³ − t λ² + e λ − d` (`t` the trace, `e` the sum of the principal 2 × 2 minors,
/// `d` the determinant): when `t, e, d > 0` every eigenvalue is positive (the polynomial is
/// negative for `λ ≤ 0`), and then `λ_min = d / (λ_mid λ_max) ≥ d / e` and `λ_max ≤ t`. So
/// `d > 2·10⁻⁶ t e` gives `λ_min > 2·10⁻⁶ λ_max`; the extra `10⁻¹² t³` covers the rounding of
/// `d`, `t` and `e` (a few ulp of `t³`). `false` says nothing: the caller decides then.
fn clearly_definite(a: &Matrix3<f64>) -> bool {
    let t = a[(0, 0)] + a[(1, 1)] + a[(2, 2)];
    let minor = |i: usize, j: usize| a[(i, i)] * a[(j, j)] - a[(i, j)] * a[(j, i)];
    let e = minor(0, 1) + minor(0, 2) + minor(1, 2);
    let d = a.determinant();
    t > 0.0 && e > 0.0 && d > 2e-6 * t * e + 1e-12 * t * t * t
}

fn check_finite3(field: ObjectField, v: &Vector3<f64>) -> Result<(), SolverError> {
    for (index, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(SolverError::NonFiniteObject {
                field,
                index,
                value,
            });
        }
    }
    Ok(())
}

/// One robot's terms at one instant (Choi–Lee eq. 1, 3, 5, 7, 8). World frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotTerms {
    /// Grip Jacobian J_i, 6 × n_i, world-aligned at the grip point, linear rows first (eq. 1).
    pub jacobian: DMatrix<f64>,
    /// Grip offset r_i = grip point − object reference point, world frame (m) (eq. 3).
    pub offset: Vector3<f64>,
    /// Bias torque u_i = D q̈ + H + G, one entry per joint (N·m or N) (eq. 5).
    pub bias: DVector<f64>,
    /// Lower torque bounds (eq. 7); −∞ allowed.
    pub tau_min: DVector<f64>,
    /// Upper torque bounds (eq. 7); +∞ allowed.
    pub tau_max: DVector<f64>,
    /// Diagonal of Q_i (eq. 8); every entry finite and > 0.
    pub weights: DVector<f64>,
}

impl RobotTerms {
    /// A robot with unit weights and no torque bounds.
    pub fn unbounded(jacobian: DMatrix<f64>, offset: Vector3<f64>, bias: DVector<f64>) -> Self {
        let n = jacobian.ncols();
        Self {
            jacobian,
            offset,
            bias,
            tau_min: DVector::from_element(n, f64::NEG_INFINITY),
            tau_max: DVector::from_element(n, f64::INFINITY),
            weights: DVector::from_element(n, 1.0),
        }
    }

    /// Number of joints n_i (columns of the Jacobian).
    pub fn dof(&self) -> usize {
        self.jacobian.ncols()
    }

    /// `max_kj |(J_i)_kj|`, the largest magnitude in the Jacobian (of finite, validated
    /// entries: the same value as nalgebra's `amax`, in one plain pass over the storage; the
    /// maximum does not depend on the order).
    fn jacobian_max(&self) -> f64 {
        self.jacobian
            .as_slice()
            .iter()
            .fold(0.0, |m: f64, x| if x.abs() > m { x.abs() } else { m })
    }

    /// Validate this robot's data; `robot` is its index, used in the error.
    pub fn validate(&self, robot: usize) -> Result<(), SolverError> {
        let (rows, n) = self.jacobian.shape();
        if rows != 6 {
            return Err(SolverError::JacobianRows { robot, rows });
        }
        if n == 0 {
            return Err(SolverError::NoJoints { robot });
        }
        check_joint_lengths(
            robot,
            n,
            [&self.bias, &self.tau_min, &self.tau_max, &self.weights],
        )?;
        for joint in 0..n {
            for row in 0..6 {
                let value = self.jacobian[(row, joint)];
                if !value.is_finite() {
                    return Err(SolverError::NonFinite {
                        robot,
                        field: RobotField::Jacobian,
                        index: joint,
                        row: Some(row),
                        value,
                    });
                }
            }
        }
        for (index, &value) in self.offset.iter().enumerate() {
            if !value.is_finite() {
                return Err(SolverError::NonFinite {
                    robot,
                    field: RobotField::Offset,
                    index,
                    row: None,
                    value,
                });
            }
        }
        check_joint_values(
            robot,
            [&self.bias, &self.tau_min, &self.tau_max, &self.weights],
        )
    }
}

/// The per-joint vectors `[u, τ_min, τ_max, w]` of robot `robot` (eq. 5, 7, 8) have `n` entries
/// each (shared by [`RobotTerms::validate`] and the multi-grip robots of the coupled problem).
pub(crate) fn check_joint_lengths(
    robot: usize,
    n: usize,
    vectors: [&DVector<f64>; 4],
) -> Result<(), SolverError> {
    let fields = [
        RobotField::Bias,
        RobotField::TauMin,
        RobotField::TauMax,
        RobotField::Weights,
    ];
    for (field, v) in fields.into_iter().zip(vectors) {
        if v.len() != n {
            return Err(SolverError::DimensionMismatch {
                robot,
                field,
                expected: n,
                found: v.len(),
            });
        }
    }
    Ok(())
}

/// The per-joint values `[u, τ_min, τ_max, w]` of robot `robot` (equal lengths, checked by
/// [`check_joint_lengths`]): finite bias, τ_min ∈ [−∞, ∞), τ_max ∈ (−∞, ∞], τ_min ≤ τ_max,
/// finite w > 0 (eq. 5, 7, 8).
pub(crate) fn check_joint_values(
    robot: usize,
    [bias, tau_min, tau_max, weights]: [&DVector<f64>; 4],
) -> Result<(), SolverError> {
    let n = bias.len();
    for joint in 0..n {
        let bad = |field, value| SolverError::NonFinite {
            robot,
            field,
            index: joint,
            row: None,
            value,
        };
        let u = bias[joint];
        if !u.is_finite() {
            return Err(bad(RobotField::Bias, u));
        }
        let lo = tau_min[joint];
        if lo.is_nan() || lo == f64::INFINITY {
            return Err(bad(RobotField::TauMin, lo));
        }
        let hi = tau_max[joint];
        if hi.is_nan() || hi == f64::NEG_INFINITY {
            return Err(bad(RobotField::TauMax, hi));
        }
        if lo > hi {
            return Err(SolverError::BoundsReversed {
                robot,
                joint,
                tau_min: lo,
                tau_max: hi,
            });
        }
        let w = weights[joint];
        if !w.is_finite() {
            return Err(bad(RobotField::Weights, w));
        }
        if w <= 0.0 {
            return Err(SolverError::NonPositiveWeight {
                robot,
                joint,
                weight: w,
            });
        }
    }
    Ok(())
}

/// What the object asks of the grasp: the resultant wrench F (Choi–Lee eq. 2), checked, and,
/// when F was computed from them, the object's state and the gravity vector (world, m/s²). One
/// value for the separable ([`LoadProblem`]) and the coupled ([`crate::CoupledProblem`])
/// problems.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ObjectLoad {
    object: Option<(ObjectState, Vector3<f64>)>,
    wrench: Vector6<f64>,
}

impl ObjectLoad {
    /// F by eq. 2 from the object's state and gravity ([`ObjectState::checked_wrench`]).
    pub(crate) fn from_object(
        object: ObjectState,
        gravity: Vector3<f64>,
    ) -> Result<Self, SolverError> {
        let wrench = object.checked_wrench(&gravity)?;
        Ok(Self {
            object: Some((object, gravity)),
            wrench,
        })
    }

    /// A directly given F (world frame, at the reference point, force first).
    pub(crate) fn from_wrench(wrench: Vector6<f64>) -> Result<Self, SolverError> {
        check_wrench(&wrench, false)?;
        Ok(Self {
            object: None,
            wrench,
        })
    }

    /// F (eq. 2).
    pub(crate) fn wrench(&self) -> &Vector6<f64> {
        &self.wrench
    }

    /// The object state and gravity vector, if F was computed from them.
    pub(crate) fn object(&self) -> Option<(&ObjectState, &Vector3<f64>)> {
        self.object.as_ref().map(|(o, g)| (o, g))
    }

    /// Overwrite with `other`, in place (no allocation when both hold an object state).
    pub(crate) fn copy_from(&mut self, other: &ObjectLoad) {
        self.wrench = other.wrench;
        match (&other.object, &mut self.object) {
            (Some((o, g)), Some((mine, gm))) => {
                mine.clone_from(o);
                *gm = *g;
            }
            (Some((o, g)), slot) => *slot = Some((o.clone(), *g)),
            (None, slot) => *slot = None,
        }
    }
}

/// A validated load-distribution problem: the resultant wrench F (Choi–Lee eq. 2) and l ≥ 1
/// robots (eq. 1–8). Immutable except through validating setters, so solvers can trust it.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadProblem {
    load: ObjectLoad,
    robots: Vec<RobotTerms>,
    /// max |(J_i)_kj| per robot, cached at validation (a bound used by the reduction's
    /// degeneracy test, eq. 16).
    jacobian_max: Vec<f64>,
}

impl LoadProblem {
    /// Build and validate a problem from the object's state, the gravity vector (world, m/s²) and
    /// the robots. F is computed by Choi–Lee eq. 2 (see [`ObjectState::required_wrench`]).
    pub fn new(
        object: ObjectState,
        gravity: Vector3<f64>,
        robots: Vec<RobotTerms>,
    ) -> Result<Self, SolverError> {
        let mut p = Self {
            load: ObjectLoad::from_object(object, gravity)?,
            robots,
            jacobian_max: Vec::new(),
        };
        p.validate_robots()?;
        Ok(p)
    }

    /// Build and validate a problem from a directly given resultant wrench F (world frame, at the
    /// reference point, force first; the quantity of Choi–Lee eq. 2 and 6).
    pub fn from_wrench(wrench: Vector6<f64>, robots: Vec<RobotTerms>) -> Result<Self, SolverError> {
        let mut p = Self {
            load: ObjectLoad::from_wrench(wrench)?,
            robots,
            jacobian_max: Vec::new(),
        };
        p.validate_robots()?;
        Ok(p)
    }

    fn validate_robots(&mut self) -> Result<(), SolverError> {
        if self.robots.is_empty() {
            return Err(SolverError::NoRobots);
        }
        for (i, r) in self.robots.iter().enumerate() {
            r.validate(i)?;
        }
        self.jacobian_max = self.robots.iter().map(RobotTerms::jacobian_max).collect();
        Ok(())
    }

    /// A problem from parts already validated by the same rules (the coupled problem's
    /// single-grip robots, [`crate::CoupledProblem`]); `jacobian_max` is recomputed.
    pub(crate) fn from_validated(load: ObjectLoad, robots: Vec<RobotTerms>) -> Self {
        let jacobian_max = robots.iter().map(RobotTerms::jacobian_max).collect();
        Self {
            load,
            robots,
            jacobian_max,
        }
    }

    /// Overwrite F and the robots' data in place with values validated by the same rules (same
    /// shapes: no allocation); `fill(i, robot)` writes robot i. Refreshes the cached
    /// `jacobian_max`.
    pub(crate) fn refill_validated(
        &mut self,
        load: &ObjectLoad,
        mut fill: impl FnMut(usize, &mut RobotTerms),
    ) {
        self.load.copy_from(load);
        for (i, (r, m)) in self
            .robots
            .iter_mut()
            .zip(&mut self.jacobian_max)
            .enumerate()
        {
            fill(i, r);
            *m = r.jacobian_max();
        }
    }

    /// `max_kj |(J_i)_kj|` of robot i's Jacobian (cached when the robot was validated).
    pub fn jacobian_max(&self, i: usize) -> f64 {
        self.jacobian_max[i]
    }

    /// The resultant wrench F (eq. 2): world frame, at the reference point, force first.
    pub fn wrench(&self) -> &Vector6<f64> {
        self.load.wrench()
    }

    /// The object state and gravity vector, if the problem was built from them.
    pub fn object(&self) -> Option<(&ObjectState, &Vector3<f64>)> {
        self.load.object()
    }

    /// F and the object state together (the coupled problem's view of this one).
    pub(crate) fn load(&self) -> &ObjectLoad {
        &self.load
    }

    /// The robots.
    pub fn robots(&self) -> &[RobotTerms] {
        &self.robots
    }

    /// Robot `i`.
    pub fn robot(&self, i: usize) -> Result<&RobotTerms, SolverError> {
        self.robots.get(i).ok_or(SolverError::RobotIndex {
            robot: i,
            count: self.robots.len(),
        })
    }

    /// Number of robots l.
    pub fn num_robots(&self) -> usize {
        self.robots.len()
    }

    /// Total number of joints Σ n_i.
    pub fn total_dof(&self) -> usize {
        self.robots.iter().map(RobotTerms::dof).sum()
    }

    /// Replace robot `i` after validating the new data; returns the previous terms so a control
    /// loop can refill their buffers and swap them back without allocating.
    pub fn set_robot(&mut self, i: usize, robot: RobotTerms) -> Result<RobotTerms, SolverError> {
        if i >= self.robots.len() {
            return Err(SolverError::RobotIndex {
                robot: i,
                count: self.robots.len(),
            });
        }
        robot.validate(i)?;
        self.jacobian_max[i] = robot.jacobian_max();
        Ok(std::mem::replace(&mut self.robots[i], robot))
    }

    /// Replace the object state and gravity (recomputes F by eq. 2).
    pub fn set_object(
        &mut self,
        object: ObjectState,
        gravity: Vector3<f64>,
    ) -> Result<(), SolverError> {
        self.load = ObjectLoad::from_object(object, gravity)?;
        Ok(())
    }

    /// Replace F directly (forgets the object state).
    pub fn set_wrench(&mut self, wrench: Vector6<f64>) -> Result<(), SolverError> {
        self.load = ObjectLoad::from_wrench(wrench)?;
        Ok(())
    }
}

pub(crate) fn check_wrench(w: &Vector6<f64>, computed: bool) -> Result<(), SolverError> {
    for (index, &value) in w.iter().enumerate() {
        if !value.is_finite() {
            return Err(if computed {
                SolverError::NonFiniteResult {
                    robot: None,
                    quantity: "resultant wrench F (eq. 2)",
                    value,
                }
            } else {
                SolverError::NonFiniteObject {
                    field: ObjectField::Wrench,
                    index,
                    value,
                }
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// `clearly_definite` is sound: on random symmetric matrices `R diag(d) Rᵀ`, definite or
        /// not, over six decades of eigenvalue, it holds only where nalgebra's decomposition puts
        /// the smallest eigenvalue above 1e-6 of the largest; and it holds on every inertia
        /// conditioned better than 1e-2 (a box or cylinder of any proportions up to 10:1).
        #[test]
        fn clearly_definite_holds_only_for_well_conditioned_definite_matrices(
            d in prop::array::uniform3(-1e3..1e3f64),
            scale in prop::array::uniform3(-3i32..3),
            axis in prop::array::uniform3(-1.0..1.0f64),
            angle in -3.0..3.0f64,
        ) {
            let d = Vector3::from_fn(|i, _| d[i] * 10f64.powi(scale[i]));
            let r = nalgebra::Rotation3::new(Vector3::from(axis) * angle).into_inner();
            let a = r * Matrix3::from_diagonal(&d) * r.transpose();
            let a = (a + a.transpose()) * 0.5;
            let eig = SymmetricEigen::new(a).eigenvalues;
            let (lo, hi) = (eig.min(), eig.max());
            if clearly_definite(&a) {
                prop_assert!(hi > 0.0 && lo > 1e-6 * hi, "lo {lo}, hi {hi}");
            }
            if hi > 0.0 && lo > 1e-2 * hi {
                prop_assert!(clearly_definite(&a), "lo {lo}, hi {hi}");
            }
        }
    }

    #[test]
    fn a_clearly_definite_inertia_passes_and_a_flat_one_is_named() {
        let ok = ObjectState {
            mass: 3.0,
            inertia: Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)),
            acceleration: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        };
        let g = Vector3::new(0.0, 0.0, -9.81);
        assert!(ok.validate(&g).is_ok());
        // A rod with no inertia about its axis: `clearly_definite` cannot settle it, the
        // iterative decomposition names its eigenvalues.
        let r = nalgebra::Rotation3::new(Vector3::new(0.3, -0.2, 0.5)).into_inner();
        let flat = ObjectState {
            inertia: r * Matrix3::from_diagonal(&Vector3::new(0.0, 0.03, 0.03)) * r.transpose(),
            ..ok
        };
        assert!(matches!(
            flat.validate(&g),
            // The decomposition's largest eigenvalue: 0.03 to a few ulp of the entries.
            Err(SolverError::InertiaNotPositiveDefinite { max_eigenvalue, .. })
                if (max_eigenvalue - 0.03).abs() < 1e-12
        ));
    }
}
