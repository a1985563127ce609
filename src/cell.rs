//! The bridge from per-robot dynamics (`loadshare-dynamics`, one robot in its own base frame) to
//! the load-distribution problem (`loadshare-solver`, everything in one world frame).
//!
//! # Frames and units
//! * **World frame**: the cell's frame. The solver works in it: object state, gravity vector,
//!   grip Jacobians `J_i`, grip offsets `r_i`, wrenches `F`, `F_i`, `h_i` (Choi–Lee eq. 1–8).
//! * **Base frame of robot i**: the frame the dynamics crate calls "world" for that robot (the
//!   URDF root link). [`CellRobot::base`] is the placement *world ← base*:
//!   `x_world = R_base x_base + t_base` (m; `R_base` orthonormal, det +1).
//! * Units: SI (m, kg, s, rad, N, N·m). Wrenches are stacked force first `[f; m]`.
//!
//! # What is computed (per robot i, at joint state (q, q̇, q̈))
//! * `J_i = blockdiag(R_base, R_base) J_i^base`, with `J_i^base` the grip frame's
//!   `LocalWorldAligned` Jacobian from the dynamics crate (base axes, at the grip frame origin,
//!   linear rows first). So `J_i q̇ = [v_grip; ω]` in world axes (Choi–Lee eq. 1).
//! * `r_i = p_grip − p_ref` (eq. 3), world, where `p_grip = R_base p_grip^base + t_base`.
//! * `u_i = D(q) q̈ + H(q, q̇) + G(q)` (eq. 5) = `rnea(q, q̇, q̈, g_base)` with the gravity vector
//!   expressed in the base frame, `g_base = R_baseᵀ g_world` (no external wrench).
//! * torque bounds (eq. 7) and weights (eq. 8) are copied from [`CellRobot`].
//!
//! The inverse bridge ([`CellRobot::grip_wrench_in_base`]) turns the solver's `F_i`
//! (world axes, at the grip point, applied **by** robot i **on** the object) into an
//! [`ExternalWrench`] for that robot's RNEA: `[R_baseᵀ f; R_baseᵀ m]` at the grip frame origin
//! (the moment is about the same point, so only the axes change). Then
//! `rnea(q, q̇, q̈, g_base, [that wrench]) = u_i + J_iᵀ F_i = τ_i` (Choi–Lee eq. 1).
//!
//! # Example
//! ```
//! use loadshare::cell::{CooperativeCell, JointState};
//! use loadshare::solver::{LoadSolver, ObjectState};
//! use nalgebra::{Matrix3, Vector3};
//!
//! let spec = loadshare::scenario::load_default()?; // two UR5-class arms and a box
//! let mut cell = CooperativeCell::new(&spec);
//! let q = [0.0, -1.2, 1.5, -0.3, 1.57, 0.0];
//! let zero = [0.0; 6];
//! let state = JointState { q: &q, qd: &zero, qdd: &zero };
//! let reference = Vector3::new(0.0, 0.0, 0.5); // object centre of mass, world (m)
//! let object = ObjectState::at_rest(2.0, Matrix3::identity() * 0.01);
//! let g = Vector3::new(0.0, 0.0, -9.81);
//! let problem = cell.problem(object, &reference, &g, &[state, state])?;
//! let mut solver = LoadSolver::new();
//! let share = solver.solve(&problem)?.optimal().map(|d| d.alpha.clone());
//! assert_eq!(share.map(|a| a.len()), Some(2));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use loadshare_dynamics::{
    Data, DimensionError, ExternalWrench, FrameId, Model, Placement, ReferenceFrame,
    forward_kinematics, frame_jacobian, frame_placement, rnea,
};
use loadshare_solver::{
    CoupledProblem, GripNames, GripTerms, LoadProblem, MultiGripRobot, Names, ObjectState,
    RobotTerms, SolverError,
};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use thiserror::Error;

use crate::scenario::{ArmSpec, CellSpec};

/// What can go wrong in the bridge. Every variant names the robot (by its cell name).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CellError {
    /// A joint state vector (q, q̇, q̈) has the wrong length.
    #[error("robot `{robot}`: `{argument}` has length {got}, expected {expected}")]
    Length {
        /// Robot name.
        robot: String,
        /// Argument name.
        argument: &'static str,
        /// Expected length (the robot's number of joints).
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A joint state entry is NaN or infinite.
    #[error("robot `{robot}`: `{argument}`[{index}] = {value} is not finite")]
    NonFinite {
        /// Robot name.
        robot: String,
        /// Argument name.
        argument: &'static str,
        /// Entry index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The dynamics crate rejected an input.
    #[error("robot `{robot}`: dynamics")]
    Dynamics {
        /// Robot name.
        robot: String,
        /// The underlying error.
        #[source]
        source: DimensionError,
    },
    /// The number of joint states differs from the number of robots.
    #[error("{got} joint states given for a cell of {expected} robots")]
    StateCount {
        /// Robots in the cell.
        expected: usize,
        /// States given.
        got: usize,
    },
    /// The problem to refill has a different number of robots than the cell.
    #[error("the problem has {got} robots but the cell has {expected}")]
    ProblemRobotCount {
        /// Robots in the cell.
        expected: usize,
        /// Robots in the problem.
        got: usize,
    },
    /// The solver rejected the assembled problem.
    #[error("load-distribution problem")]
    Solver(#[from] SolverError),
}

/// One robot's joint state (model joint order): `q` (rad, m), `qd` (rad/s, m/s),
/// `qdd` (rad/s², m/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState<'a> {
    /// Positions.
    pub q: &'a [f64],
    /// Velocities.
    pub qd: &'a [f64],
    /// Accelerations.
    pub qdd: &'a [f64],
}

/// One fixed-base arm of the cell: its spec (name, shared model, base placement, grip frame:
/// read from it, not copied field by field), its own dynamics workspace, and the torque bounds
/// (Choi–Lee eq. 7) and weights (eq. 8) the solver sees.
#[derive(Debug, Clone)]
pub struct CellRobot {
    arm: ArmSpec,
    data: Data,
    tau_min: DVector<f64>,
    tau_max: DVector<f64>,
    weights: DVector<f64>,
}

/// Wraps a dynamics error with the name of the robot it came from.
fn dynamics_error(robot: &str) -> impl FnOnce(DimensionError) -> CellError + '_ {
    move |source| CellError::Dynamics {
        robot: robot.to_string(),
        source,
    }
}

impl CellRobot {
    /// The bridge for `arm`: the solver sees its torque bounds scaled by
    /// `1 − torque_margin` (the rest is left to the feedback; `torque_margin` in [0, 0.5)).
    pub fn new(arm: &ArmSpec, torque_margin: f64) -> Self {
        let keep = 1.0 - torque_margin;
        let scaled = |v: &[f64]| DVector::from_iterator(v.len(), v.iter().map(|t| t * keep));
        Self {
            arm: arm.clone(),
            data: Data::new(arm.model()),
            tau_min: scaled(arm.tau_min()),
            tau_max: scaled(arm.tau_max()),
            weights: DVector::from_column_slice(arm.weights()),
        }
    }

    /// Name used in every error and report.
    pub fn name(&self) -> &str {
        self.arm.name()
    }

    /// The robot's model (its own base frame).
    pub fn model(&self) -> &Model {
        self.arm.model()
    }

    /// *World ← base* placement (`x_world = rotation · x_base + translation`, m).
    pub fn base(&self) -> &Placement {
        self.arm.base()
    }

    /// The grip frame of `model()`.
    pub fn grip_frame(&self) -> FrameId {
        self.arm.grip_frame()
    }

    /// Lower torque bounds the solver sees (N·m or N).
    pub fn tau_min(&self) -> &DVector<f64> {
        &self.tau_min
    }

    /// Upper torque bounds the solver sees (N·m or N).
    pub fn tau_max(&self) -> &DVector<f64> {
        &self.tau_max
    }

    /// Diagonal of Q_i (eq. 8).
    pub fn weights(&self) -> &DVector<f64> {
        &self.weights
    }

    /// Number of joints n_i.
    pub fn dof(&self) -> usize {
        self.arm.model().nv()
    }

    /// World placement of the grip frame at `q` (forward kinematics, then `base · oMf`).
    pub fn grip_placement(&mut self, q: &[f64]) -> Result<Placement, CellError> {
        self.check_len("q", q)?;
        forward_kinematics(self.arm.model(), &mut self.data, q)
            .map_err(dynamics_error(self.arm.name()))?;
        let x = frame_placement(self.arm.model(), &self.data, self.arm.grip_frame())
            .map_err(dynamics_error(self.arm.name()))?;
        Ok(self.arm.base().compose(&x))
    }

    /// Gravity vector in this robot's base frame, `R_baseᵀ g_world` (m/s²).
    pub fn gravity_in_base(&self, gravity_world: &Vector3<f64>) -> Vector3<f64> {
        self.arm.base().rotation.tr_mul(gravity_world)
    }

    /// Fill `out` with this robot's solver terms (module docs) at `state`, for the object
    /// reference point `reference` (world, m) and gravity `gravity_world` (m/s²). `out`'s buffers
    /// are reused when they already have the right shape (no allocation then).
    pub fn terms_into(
        &mut self,
        state: &JointState<'_>,
        reference: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
        out: &mut RobotTerms,
    ) -> Result<(), CellError> {
        self.check_len("q", state.q)?;
        self.check_len("qd", state.qd)?;
        self.check_len("qdd", state.qdd)?;
        let frame = self.arm.grip_frame();
        out.offset = self.grip_jacobian_into(state.q, frame, reference, &mut out.jacobian)?;
        self.bias_into(state, gravity_world, &mut out.bias)?;
        copy_into(&mut out.tau_min, &self.tau_min);
        copy_into(&mut out.tau_max, &self.tau_max);
        copy_into(&mut out.weights, &self.weights);
        Ok(())
    }

    /// Grip frame `frame`'s Jacobian at `q` into `out` (6 × n, world axes, at the grip origin,
    /// linear rows first; reallocated only when its shape is wrong), and the grip offset from
    /// the object reference point `reference` (world, m).
    fn grip_jacobian_into(
        &mut self,
        q: &[f64],
        frame: FrameId,
        reference: &Vector3<f64>,
        out: &mut DMatrix<f64>,
    ) -> Result<Vector3<f64>, CellError> {
        let n = self.dof();
        let r = self.arm.base().rotation;
        frame_jacobian(
            self.arm.model(),
            &mut self.data,
            q,
            frame,
            None,
            ReferenceFrame::LocalWorldAligned,
        )
        .map_err(dynamics_error(self.arm.name()))?;
        let x = frame_placement(self.arm.model(), &self.data, frame)
            .map_err(dynamics_error(self.arm.name()))?;
        if out.shape() != (6, n) {
            *out = DMatrix::zeros(6, n);
        }
        for k in 0..n {
            let jb = self.data.jacobian.column(k);
            let lin = r * Vector3::new(jb[0], jb[1], jb[2]);
            let ang = r * Vector3::new(jb[3], jb[4], jb[5]);
            let mut col = out.column_mut(k);
            col[0] = lin.x;
            col[1] = lin.y;
            col[2] = lin.z;
            col[3] = ang.x;
            col[4] = ang.y;
            col[5] = ang.z;
        }
        Ok(self.arm.base().act_point(&x.translation) - reference)
    }

    /// The bias torque `u = D q̈ + H + G` (eq. 5) at `state` into `out`.
    fn bias_into(
        &mut self,
        state: &JointState<'_>,
        gravity_world: &Vector3<f64>,
        out: &mut DVector<f64>,
    ) -> Result<(), CellError> {
        let g_base = self.gravity_in_base(gravity_world);
        let tau = rnea(
            self.arm.model(),
            &mut self.data,
            state.q,
            state.qd,
            state.qdd,
            &g_base,
            &[],
        )
        .map_err(dynamics_error(self.arm.name()))?;
        copy_into(out, tau);
        Ok(())
    }

    /// This robot's terms for the coupled distribution (issue #15; a robot with several grips):
    /// one [`GripTerms`] per grip (its Jacobian over all of the robot's joints, world axes at
    /// the grip point, and its offset from `reference`), the robot's bias torque `u` (eq. 5),
    /// bounds and weights, into `out` (buffers reused when the shapes match).
    pub fn grip_terms_into(
        &mut self,
        state: &JointState<'_>,
        reference: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
        out: &mut MultiGripRobot,
    ) -> Result<(), CellError> {
        self.check_len("q", state.q)?;
        self.check_len("qd", state.qd)?;
        self.check_len("qdd", state.qdd)?;
        let n = self.dof();
        let grips = self.arm.grips().len();
        out.grips.resize_with(grips, || GripTerms {
            jacobian: DMatrix::zeros(6, n),
            offset: Vector3::zeros(),
        });
        for k in 0..grips {
            let frame = self.arm.grips()[k].frame();
            let o = &mut out.grips[k];
            o.offset = self.grip_jacobian_into(state.q, frame, reference, &mut o.jacobian)?;
        }
        self.bias_into(state, gravity_world, &mut out.bias)?;
        copy_into(&mut out.tau_min, &self.tau_min);
        copy_into(&mut out.tau_max, &self.tau_max);
        copy_into(&mut out.weights, &self.weights);
        Ok(())
    }

    /// This robot's solver terms (allocating version of [`Self::terms_into`]).
    pub fn terms(
        &mut self,
        state: &JointState<'_>,
        reference: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
    ) -> Result<RobotTerms, CellError> {
        let n = self.dof();
        let mut out =
            RobotTerms::unbounded(DMatrix::zeros(6, n), Vector3::zeros(), DVector::zeros(n));
        self.terms_into(state, reference, gravity_world, &mut out)?;
        Ok(out)
    }

    /// The inverse bridge: the solver's grip wrench `F_i` (world axes, at the grip point, applied
    /// by this robot on the object) as an [`ExternalWrench`] at the grip frame in base axes,
    /// `[R_baseᵀ f; R_baseᵀ m]`, for this robot's `rnea`.
    pub fn grip_wrench_in_base(&self, grip_wrench_world: &Vector6<f64>) -> ExternalWrench {
        let rt = self.arm.base().rotation.transpose();
        let f = rt * grip_wrench_world.fixed_rows::<3>(0);
        let m = rt * grip_wrench_world.fixed_rows::<3>(3);
        ExternalWrench {
            frame: self.arm.grip_frame(),
            wrench: Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z),
        }
    }

    /// Joint torques τ_i from the robot's own RNEA with the grip wrench as external wrench:
    /// `rnea(q, q̇, q̈, g_base, [F_i in base]) = D q̈ + H + G + J_iᵀ F_i` (Choi–Lee eq. 1), N·m.
    pub fn torques_with_grip_wrench(
        &mut self,
        state: &JointState<'_>,
        gravity_world: &Vector3<f64>,
        grip_wrench_world: &Vector6<f64>,
    ) -> Result<&DVector<f64>, CellError> {
        self.check_len("q", state.q)?;
        self.check_len("qd", state.qd)?;
        self.check_len("qdd", state.qdd)?;
        let w = self.grip_wrench_in_base(grip_wrench_world);
        let g_base = self.gravity_in_base(gravity_world);
        let name = self.arm.name();
        rnea(
            self.arm.model(),
            &mut self.data,
            state.q,
            state.qd,
            state.qdd,
            &g_base,
            &[w],
        )
        .map_err(dynamics_error(name))
    }

    fn check_len(&self, argument: &'static str, v: &[f64]) -> Result<(), CellError> {
        let n = self.dof();
        if v.len() != n {
            return Err(CellError::Length {
                robot: self.arm.name().to_string(),
                argument,
                expected: n,
                got: v.len(),
            });
        }
        if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(CellError::NonFinite {
                robot: self.arm.name().to_string(),
                argument,
                index,
                value,
            });
        }
        Ok(())
    }
}

fn copy_into(dst: &mut DVector<f64>, src: &DVector<f64>) {
    if dst.len() != src.len() {
        *dst = src.clone();
    } else {
        dst.copy_from(src);
    }
}

/// Several fixed-base arms rigidly grasping one object, in one world frame.
#[derive(Debug, Clone)]
pub struct CooperativeCell {
    robots: Vec<CellRobot>,
}

impl CooperativeCell {
    /// The cell of `spec`'s arms (spec order = the solver's robot order), the solver's bounds
    /// scaled by `1 − spec.torque_margin()`.
    pub fn new(spec: &CellSpec) -> Self {
        Self::from_robots(
            spec.arms()
                .iter()
                .map(|a| CellRobot::new(a, spec.torque_margin()))
                .collect(),
        )
    }

    /// A cell of these robots (solver order).
    pub fn from_robots(robots: Vec<CellRobot>) -> Self {
        Self { robots }
    }

    /// The robots, in the solver's robot order.
    pub fn robots(&self) -> &[CellRobot] {
        &self.robots
    }

    /// The robots, mutably (their workspaces: [`CellRobot::grip_placement`],
    /// [`CellRobot::terms`], …).
    pub fn robots_mut(&mut self) -> &mut [CellRobot] {
        &mut self.robots
    }

    /// Every robot's solver terms (module docs) for the joint states `states` (one per robot),
    /// object reference point `reference` (world, m; the object's centre of mass, see the
    /// solver's conventions) and gravity `gravity_world` (m/s²), into `out` (buffers reused when
    /// the shapes match; `out` is resized to the number of robots).
    pub fn terms_into(
        &mut self,
        states: &[JointState<'_>],
        reference: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
        out: &mut Vec<RobotTerms>,
    ) -> Result<(), CellError> {
        if states.len() != self.robots.len() {
            return Err(CellError::StateCount {
                expected: self.robots.len(),
                got: states.len(),
            });
        }
        out.truncate(self.robots.len());
        for (i, (robot, state)) in self.robots.iter_mut().zip(states).enumerate() {
            if i == out.len() {
                out.push(robot.terms(state, reference, gravity_world)?);
            } else {
                robot.terms_into(state, reference, gravity_world, &mut out[i])?;
            }
        }
        Ok(())
    }

    /// The Choi–Lee problem (eq. 1–8) at one instant: the object's state `object` (world, about
    /// its centre of mass `reference`, m), gravity `gravity_world` (m/s²), and each robot's
    /// joint state.
    pub fn problem(
        &mut self,
        object: ObjectState,
        reference: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
        states: &[JointState<'_>],
    ) -> Result<LoadProblem, CellError> {
        let mut terms = Vec::with_capacity(self.robots.len());
        self.terms_into(states, reference, gravity_world, &mut terms)?;
        Ok(LoadProblem::new(object, *gravity_world, terms)?)
    }

    /// Refill an existing problem for a new instant (same robots) without allocating: each
    /// robot's terms are written into `scratch`, swapped into the problem with
    /// `LoadProblem::set_robot` (validated), and the previous terms are kept as the next
    /// scratch. `scratch` may start empty (it is then filled by the first swap).
    pub fn update_problem(
        &mut self,
        problem: &mut LoadProblem,
        scratch: &mut Vec<RobotTerms>,
        object: ObjectState,
        reference: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
        states: &[JointState<'_>],
    ) -> Result<(), CellError> {
        if states.len() != self.robots.len() {
            return Err(CellError::StateCount {
                expected: self.robots.len(),
                got: states.len(),
            });
        }
        if problem.num_robots() != self.robots.len() {
            return Err(CellError::ProblemRobotCount {
                expected: self.robots.len(),
                got: problem.num_robots(),
            });
        }
        if scratch.len() != self.robots.len() {
            scratch.clear();
            scratch.extend(problem.robots().iter().cloned());
        }
        self.swap_terms_into(scratch, reference, gravity_world, states, |i, fresh| {
            problem.set_robot(i, fresh)
        })?;
        problem.set_object(object, *gravity_world)?;
        Ok(())
    }

    /// Writes each robot's terms at `states` into `scratch` (one per robot, sized by the
    /// caller) and swaps them into a problem through `set` (its validating per-robot setter:
    /// `LoadProblem::set_robot`, `FrictionProblem::set_robot`), keeping the problem's previous
    /// terms as the next scratch: no allocation.
    pub fn swap_terms_into(
        &mut self,
        scratch: &mut [RobotTerms],
        reference: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
        states: &[JointState<'_>],
        mut set: impl FnMut(usize, RobotTerms) -> Result<RobotTerms, SolverError>,
    ) -> Result<(), CellError> {
        for (i, (robot, state)) in self.robots.iter_mut().zip(states).enumerate() {
            robot.terms_into(state, reference, gravity_world, &mut scratch[i])?;
            let fresh = std::mem::replace(
                &mut scratch[i],
                RobotTerms {
                    jacobian: DMatrix::zeros(0, 0),
                    offset: Vector3::zeros(),
                    bias: DVector::zeros(0),
                    tau_min: DVector::zeros(0),
                    tau_max: DVector::zeros(0),
                    weights: DVector::zeros(0),
                },
            );
            scratch[i] = set(i, fresh)?;
        }
        Ok(())
    }
}

impl CooperativeCell {
    /// The coupled problem (issue #15: robots with several grips sharing joints) at one instant,
    /// as [`CooperativeCell::problem`] is the separable one.
    pub fn coupled_problem(
        &mut self,
        object: ObjectState,
        reference: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
        states: &[JointState<'_>],
    ) -> Result<CoupledProblem, CellError> {
        if states.len() != self.robots.len() {
            return Err(CellError::StateCount {
                expected: self.robots.len(),
                got: states.len(),
            });
        }
        let mut robots = Vec::with_capacity(self.robots.len());
        for (robot, state) in self.robots.iter_mut().zip(states) {
            let mut out = MultiGripRobot::unbounded(Vec::new(), DVector::zeros(0));
            robot.grip_terms_into(state, reference, gravity_world, &mut out)?;
            robots.push(out);
        }
        Ok(CoupledProblem::new(object, *gravity_world, robots)?)
    }

    /// Refills `problem` for a new instant (the same robots and grips), through `scratch`
    /// (swapped with the problem's robots by the validating `CoupledProblem::set_robot`).
    pub fn update_coupled_problem(
        &mut self,
        problem: &mut CoupledProblem,
        scratch: &mut Vec<MultiGripRobot>,
        object: ObjectState,
        reference: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
        states: &[JointState<'_>],
    ) -> Result<(), CellError> {
        if states.len() != self.robots.len() || problem.num_robots() != self.robots.len() {
            return Err(CellError::StateCount {
                expected: self.robots.len(),
                got: states.len().min(problem.num_robots()),
            });
        }
        if scratch.len() != self.robots.len() {
            scratch.clear();
            scratch.extend(problem.robots().iter().cloned());
        }
        for (i, (robot, state)) in self.robots.iter_mut().zip(states).enumerate() {
            robot.grip_terms_into(state, reference, gravity_world, &mut scratch[i])?;
            let fresh = std::mem::replace(
                &mut scratch[i],
                MultiGripRobot::unbounded(Vec::new(), DVector::zeros(0)),
            );
            scratch[i] = problem.set_robot(i, fresh)?;
        }
        problem.set_object(object, *gravity_world)?;
        Ok(())
    }
}

/// Grips named for the coupled solver's diagnostics (`CoupledInfeasibility::describe`).
impl GripNames for CooperativeCell {
    fn grip(&self, robot: usize, grip: usize) -> Option<&str> {
        let arm = &self.robots.get(robot)?.arm;
        arm.grips().get(grip).map(|g| g.name())
    }
}

/// Robots and joints named for the solver's diagnostics (`Infeasibility::describe`).
impl Names for CooperativeCell {
    fn robot(&self, robot: usize) -> Option<&str> {
        self.robots.get(robot).map(|r| r.name())
    }

    fn joint(&self, robot: usize, joint: usize) -> Option<&str> {
        let model = self.robots.get(robot)?.model();
        model.joints.get(joint).map(|j| j.name.as_str())
    }
}
