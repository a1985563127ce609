//! The simulated cell ([`World`]): fixed-base URDF arms as Rapier multibodies, one free object,
//! and fixed impulse joints for the grasps; explicit Rapier sets and one pipeline, no global
//! state. Built by [`crate::WorldBuilder`]; stepped and actuated in `step`, measured in
//! `sensing`.
//!
//! # Frames and units
//! * **World frame**: z up, SI units (m, kg, s, rad, N, N·m). Every pose, twist and wrench the
//!   world returns is in world axes unless its doc says otherwise.
//! * **Robot base frame**: the URDF root link, placed in the world by the robot's `base`
//!   (`x_world = R_base x_base + t_base`). Rapier body `i` of a robot carries the frame of model
//!   joint `i` (see `multibody`).
//! * **Joint coordinates**: model joint order; rad or m; Rapier's coordinate is the model's
//!   `q_i` (same sign, same zero).
//! * **Grip wrench** `F_i = [f; m]`: what robot `i` applies **on the object**, world axes, moment
//!   about the grasp point (the solver's convention, Choi–Lee eq. 1–3), see
//!   [`crate::GraspMeasurement`].

use std::collections::HashMap;

use loadshare_dynamics::{FrameId, Placement};
use nalgebra::{DMatrix, Matrix3, Vector3};
use rapier3d_f64::prelude::{
    BroadPhaseBvh, CCDSolver, ColliderHandle, ColliderSet, ImpulseJointSet, IntegrationParameters,
    IslandManager, MultibodyJointSet, NarrowPhase, PhysicsPipeline, RigidBodyHandle, RigidBodySet,
    SoftBodySet,
};

use crate::convert::{pose_from_glam, quaternion_from_glam, rotation_to_glam, to_glam};
use crate::error::WorldError;
use crate::grasp::SimGrasp;
use crate::measurement::{Body, Contact, GraspMeasurement};
use crate::multibody::SimRobot;
use crate::settings::WorldSettings;
use crate::spec::{GraspHandle, RobotHandle};

/// The simulated cell (module docs).
pub struct World {
    pub(crate) settings: WorldSettings,
    pub(crate) params: IntegrationParameters,
    pub(crate) pipeline: PhysicsPipeline,
    pub(crate) islands: IslandManager,
    pub(crate) broad_phase: BroadPhaseBvh,
    pub(crate) narrow_phase: NarrowPhase,
    pub(crate) bodies: RigidBodySet,
    pub(crate) colliders: ColliderSet,
    pub(crate) impulse_joints: ImpulseJointSet,
    pub(crate) multibody_joints: MultibodyJointSet,
    pub(crate) soft_bodies: SoftBodySet,
    pub(crate) ccd: CCDSolver,
    pub(crate) robots: Vec<SimRobot>,
    /// The object's body.
    pub(crate) object_body: RigidBodyHandle,
    pub(crate) grasps: Vec<SimGrasp>,
    /// Friction pads (issue #16).
    pub(crate) pads: Vec<crate::pad::SimPad>,
    /// The object's collider.
    pub(crate) object_collider: ColliderHandle,
    /// What each collider belongs to.
    pub(crate) owners: HashMap<ColliderHandle, Body>,
    /// Contacts after the last step.
    pub(crate) contacts: Vec<Contact>,
    pub(crate) diagnostics: Vec<String>,
    /// Steps taken (the zero-length set-up step is not counted).
    pub(crate) tick: u64,
    /// Simulated time (s).
    pub(crate) time: f64,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("settings", &self.settings)
            .field("robots", &self.robots.len())
            .field("grasps", &self.grasps.len())
            .field("tick", &self.tick)
            .finish_non_exhaustive()
    }
}

impl World {
    /// Teleports robot `robot` to joint positions `q` and velocities `qd` (model order), runs
    /// Rapier's forward kinematics and moves its bodies. The grasps are not re-closed: use it to
    /// set up a state, not during a closed-chain run. Errors when a vector has the wrong length
    /// or a non-finite entry.
    pub fn set_joint_state(
        &mut self,
        robot: RobotHandle,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), WorldError> {
        let rb = &mut self.robots[robot.0];
        rb.check_vector("q", q)?;
        rb.check_vector("qd", qd)?;
        let n = rb.model.nv();
        let mb = rb.multibody_mut(&mut self.multibody_joints)?;
        let mut disp = vec![0.0; mb.ndofs()];
        for i in 0..n {
            let current = rb.coordinate(rb.link(mb, i)?, i);
            disp[rb.dofs[i]] = q[i] - current;
        }
        mb.apply_displacements(&disp);
        {
            let mut v = mb.generalized_velocity_mut();
            for i in 0..n {
                v[rb.dofs[i]] = qd[i];
            }
        }
        mb.forward_kinematics(&self.bodies, false);
        mb.update_rigid_bodies(&mut self.bodies, true);
        rb.q.copy_from_slice(q);
        rb.qd.copy_from_slice(qd);
        rb.q_prev.copy_from_slice(q);
        rb.qd_prev.copy_from_slice(qd);
        Ok(())
    }

    /// Sets the object's velocity: `velocity` of the centre of mass (m/s) and
    /// `angular_velocity` (rad/s), world axes (for a run that starts in motion).
    pub fn set_object_velocity(
        &mut self,
        velocity: &Vector3<f64>,
        angular_velocity: &Vector3<f64>,
    ) {
        let b = &mut self.bodies[self.object_body];
        b.set_linvel(to_glam(velocity), true);
        b.set_angvel(to_glam(angular_velocity), true);
    }

    /// Sets the tick count and the simulated time back to zero, keeping the state: after a
    /// pre-roll (steps that settle a static hold before the run's clock starts), the run's
    /// first step is tick 1 at `t = dt`, and divergence errors count from there.
    pub fn restart_clock(&mut self) {
        self.tick = 0;
        self.time = 0.0;
        // A pad's slip counts from here: where the pads sit on the object now.
        for pad in &mut self.pads {
            pad.restart_slip(&self.bodies, self.object_body);
        }
    }

    /// Steps taken since the world was built or its clock restarted.
    pub fn ticks(&self) -> u64 {
        self.tick
    }

    /// Collider pairs Rapier's narrow phase tracks now (its contact graph's edges): the pairs
    /// the broad phase found close and the collision groups let through (`filter` module).
    pub fn tracked_pairs(&self) -> usize {
        self.narrow_phase.contact_graph().interactions().count()
    }

    /// Stage 2 alone: one Rapier step (`PhysicsPipeline::step`) with the commands of the last
    /// [`World::step`], without actuating, sensing or counting the tick: the bare cost of
    /// Rapier's pipeline, for benchmarks (`cargo bench --bench tick`, `rapier_step_two_ur5`).
    /// Every measurement is stale until the next [`World::step`].
    pub fn step_rapier_only(&mut self) {
        self.integrate();
    }

    // ---------------------------------------------------------------- accessors

    /// Settings in force.
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// Joint positions after the last step (rad, m; model order).
    pub fn joint_positions(&self, robot: RobotHandle) -> &[f64] {
        &self.robots[robot.0].q
    }

    /// Joint velocities after the last step (rad/s, m/s).
    pub fn joint_velocities(&self, robot: RobotHandle) -> &[f64] {
        &self.robots[robot.0].qd
    }

    /// The servo's generalised force over the last step (N·m, N; see `step`).
    pub fn servo_torques(&self, robot: RobotHandle) -> &[f64] {
        &self.robots[robot.0].tau_servo
    }

    /// Everything applied at the joints over the last step: explicit torques plus servo.
    pub fn applied_torques(&self, robot: RobotHandle) -> &[f64] {
        &self.robots[robot.0].tau_applied
    }

    /// Grasp `grasp`'s measurement after the last step.
    pub fn grasp(&self, grasp: GraspHandle) -> &GraspMeasurement {
        &self.grasps[grasp.0].measurement
    }

    /// Pad `pad`'s measurement after the last step (contact wrench, normal force, centre of
    /// pressure, slip: [`crate::PadMeasurement`]).
    pub fn pad(&self, pad: crate::PadHandle) -> &crate::PadMeasurement {
        &self.pads[pad.0].measurement
    }

    /// Contacts after the last step (see [`Contact`]): pad–object contacts are the grasp, not
    /// in the list.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Things noticed while building (mesh geometry not simulated, …).
    pub fn diagnostics(&self) -> &[String] {
        &self.diagnostics
    }

    /// World placement of robot `robot`'s frame `frame` (of its model) from Rapier's bodies
    /// (not from the dynamics crate). Errors when `frame` is not a frame of that model.
    pub fn frame_pose(&self, robot: RobotHandle, frame: FrameId) -> Result<Placement, WorldError> {
        let r = &self.robots[robot.0];
        let f = r.model.frame(frame).ok_or_else(|| WorldError::FrameIndex {
            robot: r.name.clone(),
            index: frame.index(),
            count: r.model.frames.len(),
        })?;
        let body = f.parent_joint.map_or(r.base_body, |i| r.bodies[i]);
        let p = pose_from_glam(self.bodies[body].position());
        Ok(p.compose(&f.placement))
    }

    /// Rapier's joint-space mass matrix of robot `robot` at its current configuration,
    /// rebuilt from the multibody's augmented mass (`M + dt·damping + dt²·k + armature` with
    /// `dt = 0` and no armature: exactly `M`), model joint order (kg·m², …).
    pub fn rapier_mass_matrix(&mut self, robot: RobotHandle) -> Result<DMatrix<f64>, WorldError> {
        let r = &self.robots[robot.0];
        let n = r.model.nv();
        let mb = r.multibody_mut(&mut self.multibody_joints)?;
        // Re-runs FK and assembles the mass matrix with dt = 0 (no kinematic DoF here, so the
        // factorisation is in natural order).
        let _ = mb.dof_inverse_inertia(&self.bodies);
        let lu = mb.inv_augmented_mass();
        let mut m = lu.l() * lu.u();
        lu.p().inv_permute_rows(&mut m);
        Ok(DMatrix::from_fn(n, n, |a, b| m[(r.dofs[a], r.dofs[b])]))
    }

    /// Rotation helper for tests and callers that hold a glam-free API: the object's
    /// orientation as a quaternion `[w, x, y, z]` from a rotation matrix.
    pub fn quaternion_of(rotation: &Matrix3<f64>) -> [f64; 4] {
        let q = quaternion_from_glam(rotation_to_glam(rotation));
        [q.w, q.i, q.j, q.k]
    }
}
