//! The coupled load distribution: robots with several grips that share joints (issue #15), e.g.
//! a dual-arm robot in one URDF whose torso joint `waist` carries both arms. This module holds
//! the problem ([`CoupledProblem`]); the solver is [`crate::CoupledSolver`], its exact back-end
//! the dense active-set QP of the `active_set` module. The derivation is also written out in
//! `docs/coupled_distribution.md`.
//!
//! # From one grip per robot to several (Choi–Lee eq. 5, 8, 10–18 generalised)
//! Conventions are those of the `problem` module (world frame, wrenches force first, `F_k` the
//! wrench grip k applies **on** the object at its grip point). Number the grips of all robots
//! k = 0 … l−1, robot by robot, grip by grip (the *global* grip index); robot r has `n_r` joints
//! and the grips `grips(r)`. Grip k's Jacobian `J_k` is 6 × n_r over **all** of robot r's
//! joints (zero columns for the joints that do not move grip k), world-aligned at grip k's
//! point, linear rows first, and `r_k` is its offset from the reference point.
//!
//! * **Eq. 1, 5** become `τ_r = u_r + Σ_{k∈grips(r)} J_kᵀ F_k = u_r + Σ_{k∈grips(r)} V_k h_k`,
//!   `V_k = J_kᵀ R_k⁻¹`, `h_k = R_k F_k` (eq. 3, 4): a joint shared by two grips carries both.
//! * **Eq. 6**: `Σ_k h_k = F`. **Eq. 10–11** (zero internal force): `h_k = α_k F`,
//!   `Σ α_k = 1`, `0 ≤ α_k ≤ 1`.
//! * **Eq. 12** becomes `τ_r = u_r + M_r α_(r)`, `M_r = [V_k F]_{k∈grips(r)}` (n_r × |grips(r)|),
//!   so `Φ = Σ_r τ_rᵀ Q_r τ_r = ½ αᵀ H α + cᵀ α + Σ_r u_rᵀ Q_r u_r` with
//!   `H = 2 Σ_r M_rᵀ Q_r M_r` (block diagonal, one block per robot) and
//!   `c_(r) = 2 M_rᵀ Q_r u_r`. For one grip per robot, `H = 2A` and `c = Bᵀ` of eq. 12.
//! * **Eq. 13** becomes, per joint j of robot r, one *general* linear inequality over the
//!   robot's shares, `(τ_min − u_r)_j ≤ Σ_{k∈grips(r)} α_k (V_k F)_j ≤ (τ_max − u_r)_j`: it no
//!   longer reduces to an interval of one share (eq. 14–15), so the problem no longer separates
//!   into the knapsack of eq. 18. Eq. 16 survives: a joint with `(V_k F)_j = 0` for every grip k
//!   of its robot (decided with the reduction's degeneracy tolerance, `reduction` module) carries
//!   no load and needs `(τ_min)_j ≤ u_j ≤ (τ_max)_j`.
//! * **Eq. 18** becomes `min ½ αᵀHα + cᵀα` s.t. `ηᵀα = 1`, `0 ≤ α ≤ 1` and the joint rows. The
//!   knapsack of eq. 18 is exactly the block-diagonal special case with 1 × 1 blocks, where
//!   each joint row involves a single share.
//!
//! # Convexity, and when H is only semidefinite
//! `H = 2 Σ_r M_rᵀ Q_r M_r` with `Q_r` positive definite is positive semidefinite (it is a Gram
//! matrix: `αᵀHα = 2 Σ_r ‖Q_r^{1/2} M_r α_(r)‖²`), so the problem is a convex QP over a
//! polytope (bounded by the box `0 ≤ α ≤ 1`): an optimum exists whenever the constraints are
//! feasible, and its cost is unique. H is singular exactly when some `M_r` has dependent columns:
//! a grip with `V_k F = 0` (F = 0, or F in the kernel of `V_k`: Choi–Lee's "a_i strictly
//! positive" fails, as in the reduction's docs), or two grips of one robot whose `V_k F` are
//! parallel (e.g. both arms' torques on the joints they share only, with all arm joints moving
//! neither grip). Then α need not be unique (the torques are); the active-set solver handles the
//! semidefinite case (directions of zero curvature, `active_set` module).
//!
//! # Typos in the paper that matter here
//! Those of the reduction (eq. 3, 8, 12, 14, 17; `reduction` module). Eq. 12's `A = diag(a_i)`
//! "positive definite" claim is the one the coupled problem cannot use at all: H is not
//! diagonal and, generically for a shared joint, only semidefinite on subsets of grips.

use crate::error::{RobotField, SolverError};
use crate::problem::{
    LoadProblem, ObjectLoad, ObjectState, RobotTerms, check_joint_lengths, check_joint_values,
};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};

/// One grip of a multi-grip robot (Choi–Lee eq. 1, 3 for a grip k). World frame.
#[derive(Debug, Clone, PartialEq)]
pub struct GripTerms {
    /// `J_k`, 6 × n_r over all of the robot's joints (zero columns for joints that do not move
    /// this grip), world-aligned at the grip point, linear rows first (eq. 1).
    pub jacobian: DMatrix<f64>,
    /// Offset `r_k` = grip point − object reference point, world frame (m) (eq. 3).
    pub offset: Vector3<f64>,
}

/// A robot with one or more grips sharing its joints (module docs). Per-joint data as in
/// [`RobotTerms`] (eq. 5, 7, 8).
#[derive(Debug, Clone, PartialEq)]
pub struct MultiGripRobot {
    /// The grips, each with a 6 × n_r Jacobian.
    pub grips: Vec<GripTerms>,
    /// Bias torque `u_r = D q̈ + H + G`, n_r entries (eq. 5).
    pub bias: DVector<f64>,
    /// Lower torque bounds (eq. 7); −∞ allowed.
    pub tau_min: DVector<f64>,
    /// Upper torque bounds (eq. 7); +∞ allowed.
    pub tau_max: DVector<f64>,
    /// Diagonal of `Q_r` (eq. 8); every entry finite and > 0.
    pub weights: DVector<f64>,
}

impl MultiGripRobot {
    /// A robot with these grips, unit weights and no torque bounds; n_r is taken from the first
    /// grip's Jacobian (0 if there is none; validation rejects a robot without grips).
    pub fn unbounded(grips: Vec<GripTerms>, bias: DVector<f64>) -> Self {
        let n = grips.first().map_or(0, |g| g.jacobian.ncols());
        Self {
            grips,
            bias,
            tau_min: DVector::from_element(n, f64::NEG_INFINITY),
            tau_max: DVector::from_element(n, f64::INFINITY),
            weights: DVector::from_element(n, 1.0),
        }
    }

    /// Number of joints n_r (the columns of grip 0's Jacobian; 0 without grips).
    pub fn dof(&self) -> usize {
        self.grips.first().map_or(0, |g| g.jacobian.ncols())
    }

    /// Validate this robot; `robot` is its index, used in the errors. Every grip's Jacobian must
    /// be 6 × n_r (n_r ≥ 1), every number finite, and the per-joint data as for
    /// [`RobotTerms::validate`].
    pub fn validate(&self, robot: usize) -> Result<(), SolverError> {
        let Some(first) = self.grips.first() else {
            return Err(SolverError::NoGrips { robot });
        };
        let n = first.jacobian.ncols();
        for (grip, g) in self.grips.iter().enumerate() {
            let (rows, cols) = g.jacobian.shape();
            if rows != 6 || cols != n || n == 0 {
                if grip == 0 && rows == 6 && n == 0 {
                    return Err(SolverError::NoJoints { robot });
                }
                return Err(SolverError::GripJacobianShape {
                    robot,
                    grip,
                    rows,
                    cols,
                    expected_cols: n,
                });
            }
        }
        check_joint_lengths(
            robot,
            n,
            [&self.bias, &self.tau_min, &self.tau_max, &self.weights],
        )?;
        for (grip, g) in self.grips.iter().enumerate() {
            for joint in 0..n {
                for row in 0..6 {
                    let value = g.jacobian[(row, joint)];
                    if !value.is_finite() {
                        return Err(SolverError::GripNonFinite {
                            robot,
                            grip,
                            field: RobotField::Jacobian,
                            index: joint,
                            row: Some(row),
                            value,
                        });
                    }
                }
            }
            for (index, &value) in g.offset.iter().enumerate() {
                if !value.is_finite() {
                    return Err(SolverError::GripNonFinite {
                        robot,
                        grip,
                        field: RobotField::Offset,
                        index,
                        row: None,
                        value,
                    });
                }
            }
        }
        check_joint_values(
            robot,
            [&self.bias, &self.tau_min, &self.tau_max, &self.weights],
        )
    }
}

impl From<RobotTerms> for MultiGripRobot {
    /// Choi–Lee's robot i: one grip.
    fn from(r: RobotTerms) -> Self {
        Self {
            grips: vec![GripTerms {
                jacobian: r.jacobian,
                offset: r.offset,
            }],
            bias: r.bias,
            tau_min: r.tau_min,
            tau_max: r.tau_max,
            weights: r.weights,
        }
    }
}

/// Where a global grip index points: robot, grip within the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GripRef {
    /// Robot index.
    pub robot: usize,
    /// Grip index within the robot.
    pub grip: usize,
}

/// A validated coupled load-distribution problem (module docs): F (eq. 2) and robots with one
/// or more grips. Immutable except through validating setters, so the solvers can trust it.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledProblem {
    load: ObjectLoad,
    robots: Vec<MultiGripRobot>,
    /// Global grip index → (robot, grip).
    grips: Vec<GripRef>,
    /// First global grip index of each robot, and l at the end (robots + 1 entries).
    first_grip: Vec<usize>,
}

impl CoupledProblem {
    /// Build and validate from the object's state and gravity (F by eq. 2, as
    /// [`LoadProblem::new`]).
    pub fn new(
        object: ObjectState,
        gravity: Vector3<f64>,
        robots: Vec<MultiGripRobot>,
    ) -> Result<Self, SolverError> {
        Self::build(ObjectLoad::from_object(object, gravity)?, robots)
    }

    /// Build and validate from a directly given F (as [`LoadProblem::from_wrench`]).
    pub fn from_wrench(
        wrench: Vector6<f64>,
        robots: Vec<MultiGripRobot>,
    ) -> Result<Self, SolverError> {
        Self::build(ObjectLoad::from_wrench(wrench)?, robots)
    }

    fn build(load: ObjectLoad, robots: Vec<MultiGripRobot>) -> Result<Self, SolverError> {
        if robots.is_empty() {
            return Err(SolverError::NoRobots);
        }
        let mut grips = Vec::new();
        let mut first_grip = Vec::with_capacity(robots.len() + 1);
        for (robot, r) in robots.iter().enumerate() {
            r.validate(robot)?;
            first_grip.push(grips.len());
            grips.extend((0..r.grips.len()).map(|grip| GripRef { robot, grip }));
        }
        first_grip.push(grips.len());
        Ok(Self {
            load,
            robots,
            grips,
            first_grip,
        })
    }

    /// The resultant wrench F (eq. 2): world frame, at the reference point, force first.
    pub fn wrench(&self) -> &Vector6<f64> {
        self.load.wrench()
    }

    /// The object state and gravity vector, if the problem was built from them.
    pub fn object(&self) -> Option<(&ObjectState, &Vector3<f64>)> {
        self.load.object()
    }

    /// The robots.
    pub fn robots(&self) -> &[MultiGripRobot] {
        &self.robots
    }

    /// Robot `r`.
    pub fn robot(&self, r: usize) -> Result<&MultiGripRobot, SolverError> {
        self.robots.get(r).ok_or(SolverError::RobotIndex {
            robot: r,
            count: self.robots.len(),
        })
    }

    /// Number of robots.
    pub fn num_robots(&self) -> usize {
        self.robots.len()
    }

    /// Number of grips l over all robots (the length of α).
    pub fn num_grips(&self) -> usize {
        self.grips.len()
    }

    /// Global grip index → robot and grip within the robot (module docs).
    pub fn grips(&self) -> &[GripRef] {
        &self.grips
    }

    /// The global indices of robot `r`'s grips (`first..first + count`); empty for an unknown
    /// robot.
    pub fn grip_range(&self, r: usize) -> std::ops::Range<usize> {
        match (self.first_grip.get(r), self.first_grip.get(r + 1)) {
            (Some(&a), Some(&b)) => a..b,
            _ => 0..0,
        }
    }

    /// The global index of grip `grip` of robot `robot`.
    pub fn grip_index(&self, robot: usize, grip: usize) -> Result<usize, SolverError> {
        let r = self.robot(robot)?;
        if grip >= r.grips.len() {
            return Err(SolverError::GripIndex {
                robot,
                grip,
                count: r.grips.len(),
            });
        }
        Ok(self.first_grip[robot] + grip)
    }

    /// True if every robot has exactly one grip: the problem is Choi–Lee's, separable into the
    /// knapsack of eq. 18.
    pub fn is_separable(&self) -> bool {
        self.robots.iter().all(|r| r.grips.len() == 1)
    }

    /// Total number of joints Σ n_r.
    pub fn total_dof(&self) -> usize {
        self.robots.iter().map(MultiGripRobot::dof).sum()
    }

    /// Replace robot `r` after validating it (same number of grips, so the grip numbering is
    /// kept); returns the previous data so that a control loop can refill its buffers and swap
    /// them back without allocating (the per-tick hot path, as [`LoadProblem::set_robot`]).
    pub fn set_robot(
        &mut self,
        r: usize,
        robot: MultiGripRobot,
    ) -> Result<MultiGripRobot, SolverError> {
        let old = self.robot(r)?;
        if old.grips.len() != robot.grips.len() {
            return Err(SolverError::GripCountChanged {
                robot: r,
                expected: old.grips.len(),
                found: robot.grips.len(),
            });
        }
        robot.validate(r)?;
        Ok(std::mem::replace(&mut self.robots[r], robot))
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

    /// The equivalent [`LoadProblem`] if every robot has one grip ([`Self::is_separable`]),
    /// else `None`. Allocates.
    pub fn to_load_problem(&self) -> Option<LoadProblem> {
        if !self.is_separable() {
            return None;
        }
        let robots = self.robots.iter().map(single_grip_terms).collect();
        Some(LoadProblem::from_validated(self.load.clone(), robots))
    }

    /// Write this (separable) problem into `target`, reusing its buffers when the shapes agree
    /// (no allocation on the per-tick path), rebuilding it otherwise.
    pub(crate) fn sync_load_problem(&self, target: &mut Option<LoadProblem>) {
        let same_shape = target.as_ref().is_some_and(|p| {
            p.num_robots() == self.robots.len()
                && p.robots()
                    .iter()
                    .zip(&self.robots)
                    .all(|(a, b)| a.dof() == b.dof())
        });
        if !same_shape {
            *target = self.to_load_problem();
            return;
        }
        if let Some(p) = target {
            p.refill_validated(&self.load, |i, t| {
                let r = &self.robots[i];
                let g = &r.grips[0];
                t.jacobian.copy_from(&g.jacobian);
                t.offset = g.offset;
                t.bias.copy_from(&r.bias);
                t.tau_min.copy_from(&r.tau_min);
                t.tau_max.copy_from(&r.tau_max);
                t.weights.copy_from(&r.weights);
            });
        }
    }
}

fn single_grip_terms(r: &MultiGripRobot) -> RobotTerms {
    RobotTerms {
        jacobian: r.grips[0].jacobian.clone(),
        offset: r.grips[0].offset,
        bias: r.bias.clone(),
        tau_min: r.tau_min.clone(),
        tau_max: r.tau_max.clone(),
        weights: r.weights.clone(),
    }
}

impl From<&LoadProblem> for CoupledProblem {
    /// Choi–Lee's problem as a coupled one: each robot one grip (already validated).
    fn from(p: &LoadProblem) -> Self {
        let robots: Vec<MultiGripRobot> = p
            .robots()
            .iter()
            .cloned()
            .map(MultiGripRobot::from)
            .collect();
        let l = robots.len();
        Self {
            load: p.load().clone(),
            robots,
            grips: (0..l).map(|robot| GripRef { robot, grip: 0 }).collect(),
            first_grip: (0..=l).collect(),
        }
    }
}
