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

use loadshare_dynamics::{Model, Placement, forward_kinematics, frame_placement};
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
use crate::object::Object;
use crate::settings::WorldSettings;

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
    pub(crate) object: Option<(Object, RigidBodyHandle)>,
    pub(crate) grasps: Vec<SimGrasp>,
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
    /// set up a state, not during a closed-chain run.
    pub fn set_joint_state(
        &mut self,
        robot: usize,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), WorldError> {
        self.check_robot(robot)?;
        self.check_vector(robot, "q", q)?;
        self.check_vector(robot, "qd", qd)?;
        let rb = &mut self.robots[robot];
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
        if let Some((_, h)) = self.object {
            let b = &mut self.bodies[h];
            b.set_linvel(to_glam(velocity), true);
            b.set_angvel(to_glam(angular_velocity), true);
        }
    }

    pub(crate) fn check_robot(&self, robot: usize) -> Result<(), WorldError> {
        if robot < self.robots.len() {
            Ok(())
        } else {
            Err(WorldError::RobotIndex {
                index: robot,
                count: self.robots.len(),
            })
        }
    }

    /// `v` has robot `robot`'s number of joints and finite entries.
    pub(crate) fn check_vector(
        &self,
        robot: usize,
        argument: &'static str,
        v: &[f64],
    ) -> Result<(), WorldError> {
        let r = &self.robots[robot];
        if v.len() != r.model.nv() {
            return Err(WorldError::Length {
                robot: r.name.clone(),
                argument,
                expected: r.model.nv(),
                got: v.len(),
            });
        }
        if let Some((k, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(WorldError::BadValue {
                robot: r.name.clone(),
                joint: r.model.joints[k].name.clone(),
                argument,
                value,
            });
        }
        Ok(())
    }

    // ---------------------------------------------------------------- accessors

    /// Settings in force.
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// Steps taken (the zero-length set-up step is not counted).
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of robots.
    pub fn num_robots(&self) -> usize {
        self.robots.len()
    }

    /// Robot `robot`'s name.
    pub fn robot_name(&self, robot: usize) -> Option<&str> {
        self.robots.get(robot).map(|r| r.name.as_str())
    }

    /// Robot `robot`'s model.
    pub fn robot_model(&self, robot: usize) -> Option<&Model> {
        self.robots.get(robot).map(|r| &*r.model)
    }

    /// Joint positions after the last step (rad, m; model order).
    pub fn joint_positions(&self, robot: usize) -> Option<&[f64]> {
        self.robots.get(robot).map(|r| r.q.as_slice())
    }

    /// Joint velocities after the last step (rad/s, m/s).
    pub fn joint_velocities(&self, robot: usize) -> Option<&[f64]> {
        self.robots.get(robot).map(|r| r.qd.as_slice())
    }

    /// The servo's generalised force over the last step (N·m, N; see `step`).
    pub fn servo_torques(&self, robot: usize) -> Option<&[f64]> {
        self.robots.get(robot).map(|r| r.tau_servo.as_slice())
    }

    /// Everything applied at the joints over the last step: explicit torques plus servo.
    pub fn applied_torques(&self, robot: usize) -> Option<&[f64]> {
        self.robots.get(robot).map(|r| r.tau_applied.as_slice())
    }

    /// The object's mass properties.
    pub fn object(&self) -> Option<&Object> {
        self.object.as_ref().map(|(o, _)| o)
    }

    /// Number of grasps.
    pub fn num_grasps(&self) -> usize {
        self.grasps.len()
    }

    /// Grasp `g`'s robot index.
    pub fn grasp_robot(&self, g: usize) -> Option<usize> {
        self.grasps.get(g).map(|x| x.robot)
    }

    /// Grasp `g`'s measurement after the last step.
    pub fn grasp(&self, g: usize) -> Option<&GraspMeasurement> {
        self.grasps.get(g).map(|x| &x.measurement)
    }

    /// Contacts after the last step (see [`Contact`]).
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Collider pairs the narrow phase tracks (near each other per the broad phase), and how
    /// many of them touch: a diagnostic of the collision-detection cost.
    pub fn contact_pair_counts(&self) -> (usize, usize) {
        let mut tracked = 0;
        let mut touching = 0;
        for pair in self.narrow_phase.contact_graph().interactions() {
            tracked += 1;
            if pair
                .find_deepest_contact()
                .is_some_and(|(_, c)| c.dist <= 0.0)
            {
                touching += 1;
            }
        }
        (tracked, touching)
    }

    /// Things noticed while building (mesh geometry not simulated, …).
    pub fn diagnostics(&self) -> &[String] {
        &self.diagnostics
    }

    /// World placement of robot `robot`'s frame `frame` (index into its model's frames) from
    /// Rapier's bodies (not from the dynamics crate).
    pub fn frame_pose(&self, robot: usize, frame: usize) -> Option<Placement> {
        let r = self.robots.get(robot)?;
        let f = r.model.frames.get(frame)?;
        let body = f.parent_joint.map_or(r.base_body, |i| r.bodies[i]);
        let p = pose_from_glam(self.bodies[body].position());
        Some(p.compose(&f.placement))
    }

    /// Rapier's joint-space mass matrix of robot `robot` at its current configuration,
    /// rebuilt from the multibody's augmented mass (`M + dt·damping + dt²·k + armature` with
    /// `dt = 0` and no armature: exactly `M`), model joint order (kg·m², …).
    pub fn rapier_mass_matrix(&mut self, robot: usize) -> Result<DMatrix<f64>, WorldError> {
        self.check_robot(robot)?;
        let r = &self.robots[robot];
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

    /// Robot `robot`'s frame `frame` grip pose from the dynamics crate's forward kinematics at
    /// the current joint positions, world (used to cross-check Rapier's kinematics).
    pub fn model_frame_pose(
        &mut self,
        robot: usize,
        frame: usize,
    ) -> Result<Placement, WorldError> {
        self.check_robot(robot)?;
        let r = &mut self.robots[robot];
        let n = r.model.nv();
        let err = |name: &str| WorldError::Length {
            robot: name.to_string(),
            argument: "q",
            expected: n,
            got: n,
        };
        forward_kinematics(&r.model, &mut r.data, &r.q).map_err(|_| err(&r.name))?;
        let x = frame_placement(&r.model, &r.data, frame).map_err(|_| err(&r.name))?;
        Ok(r.base.compose(&x))
    }

    /// Rotation helper for tests and callers that hold a glam-free API: the object's
    /// orientation as a quaternion `[w, x, y, z]` from a rotation matrix.
    pub fn quaternion_of(rotation: &Matrix3<f64>) -> [f64; 4] {
        let q = quaternion_from_glam(rotation_to_glam(rotation));
        [q.w, q.i, q.j, q.k]
    }
}
