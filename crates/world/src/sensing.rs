//! Sensing after a step: joint states (with the servo's torque and the overspeed check), the
//! grasps (their closure and both estimates of each grip wrench), the object's state, and the
//! contacts outside the modelled chain.
//!
//! # The grip wrench, twice
//! * **From the grasp joint** (body 1 = the link, body 2 = the object): Rapier's `impulses` are
//!   the last substep's impulse on body 1 in the constraint's own coordinates. The linear rows
//!   are along frame 1's axes, about frame 1's origin; the robot pushes the object with the
//!   opposite, `f = −R₁ λ_lin / h` (`h = dt / substeps`). The angular rows constrain the vector
//!   part of `q₁⁻¹ q₂`: their Jacobian is Rapier's `diff_conj1_2_tr(q₁, q₂)` (≈ ½ R₁ when the
//!   grasp is closed, hence "twice the moment"), so `m = −B λ_ang / h` with that exact `B`
//!   (signed like `q₁·q₂`). The moment is about the object-side frame, the grasp point.
//! * **From the arm's dynamics** (`dynamics_estimate`, when
//!   [`crate::WorldSettings::arm_dynamics_estimate`] is on): `J_iᵀ F_i = τ_applied −
//!   rnea(q⁻, q̇⁻, (q̇⁺ − q̇⁻)/dt)` (Choi–Lee eq. 1), solved as `(J Jᵀ) F = J b`.

use loadshare_dynamics::{Placement, log3};
use nalgebra::{Vector3, Vector6};

use crate::convert::{angular_constraint_basis, from_glam, pose_from_glam, quaternion_from_glam};
use crate::dynamics_estimate::ArmStep;
use crate::error::WorldError;
use crate::measurement::{Body, Contact, GraspMeasurement, ObjectMeasurement};
use crate::world::World;

/// Position and angle between two world placements (m, rad): `‖t_a − t_b‖` and
/// `‖log(R_aᵀ R_b)‖`.
fn closure_error(a: &Placement, b: &Placement) -> (f64, f64) {
    let d = (a.translation - b.translation).norm();
    let angle = log3(&(a.rotation.transpose() * b.rotation)).norm();
    (d, angle)
}

impl World {
    /// Stage 3 of a step: every robot's joints, every grasp, the object, the contacts.
    pub(crate) fn sense(&mut self) -> Result<(), WorldError> {
        for r in 0..self.robots.len() {
            self.read_joints(r)?;
        }
        if !self.grasps.is_empty() {
            // The object's placement, converted once for every grasp.
            let world_from_object = pose_from_glam(self.bodies[self.object_body].position());
            for g in 0..self.grasps.len() {
                self.measure_grasp(g, &world_from_object)?;
            }
        }
        let (dt, substeps) = (self.settings.dt, self.settings.substeps);
        for pad in &mut self.pads {
            pad.sense(
                &self.narrow_phase,
                &self.bodies,
                &self.colliders,
                (self.object_body, self.object_collider),
                dt,
                substeps,
            );
        }
        self.check_object()?;
        self.update_contacts();
        Ok(())
    }

    /// Robot `r`'s joint state after the step, the servo's generalised force over it, and the
    /// divergence checks (non-finite state, overspeed).
    fn read_joints(&mut self, r: usize) -> Result<(), WorldError> {
        // The step that just ran, counted from 0 (`self.tick` already counts it).
        let (tick, time) = (self.tick - 1, self.time);
        let dt = self.settings.dt;
        let factor = self.settings.overspeed_factor;
        let robot = &mut self.robots[r];
        let n = robot.model.nv();
        let mb = robot.multibody(&self.multibody_joints)?;
        let v = mb.generalized_velocity();
        for i in 0..n {
            let q = robot.coordinate(robot.link(mb, i)?, i);
            let dof = robot.dofs[i];
            let qd = v[dof];
            // The servo's generalised force over the step: Rapier's implicit spring and damper
            // sit in the augmented mass matrix that both the free motion and the constraint
            // impulses go through, so they act on the final velocity q̇⁺:
            // k_p (q_ref − q⁻) − (k_p dt + k_d) q̇⁺ + k_d q̇_ref = k_p (q_ref − q⁺) + k_d (q̇_ref − q̇⁺).
            let (kp, kd) = (robot.kp[i], robot.kd[i]);
            robot.tau_servo[i] = kp * (robot.q_ref[i] - robot.q_prev[i]) - (kp * dt + kd) * qd
                + kd * robot.qd_ref[i];
            robot.tau_applied[i] = robot.tau_cmd[i] + robot.tau_servo[i];
            robot.q[i] = q;
            robot.qd[i] = qd;
            let joint = &robot.model.joints[i];
            if !(q.is_finite() && qd.is_finite()) {
                return Err(WorldError::NonFinite {
                    tick,
                    time,
                    what: format!("robot `{}` joint `{}` state", robot.name, joint.name),
                });
            }
            let limit = robot.speed_limit[i] * factor;
            if qd.abs() > limit {
                return Err(WorldError::Overspeed {
                    tick,
                    time,
                    robot: robot.name.clone(),
                    joint: joint.name.clone(),
                    speed: qd.abs(),
                    limit,
                });
            }
        }
        Ok(())
    }

    /// World placements of grasp `g`'s two frames: on the link and on the object.
    pub(crate) fn grasp_frames(&self, g: usize) -> (Placement, Placement) {
        let world_from_object = pose_from_glam(self.bodies[self.object_body].position());
        self.grasp_frames_at(g, &world_from_object)
    }

    /// [`World::grasp_frames`] with the object's world placement given.
    fn grasp_frames_at(&self, g: usize, world_from_object: &Placement) -> (Placement, Placement) {
        let gr = &self.grasps[g];
        let world_from_link = pose_from_glam(self.bodies[gr.link_body].position());
        (
            world_from_link.compose(&gr.link_from_grip),
            world_from_object.compose(&gr.object_from_grip),
        )
    }

    /// Grasp `g`'s closure error now (m, rad).
    pub(crate) fn grasp_closure(&self, g: usize) -> (f64, f64) {
        let (a, b) = self.grasp_frames(g);
        closure_error(&a, &b)
    }

    /// Grasp `g`'s measurement after the step (module docs), and the divergence checks
    /// (non-finite wrench or closure, grasp opened).
    fn measure_grasp(&mut self, g: usize, world_from_object: &Placement) -> Result<(), WorldError> {
        let (link_frame, object_frame) = self.grasp_frames_at(g, world_from_object);
        let (distance, angle) = closure_error(&link_frame, &object_frame);
        let h = self.params.dt / self.params.num_solver_iterations as f64;
        let gr = &self.grasps[g];
        let imp = self
            .impulse_joints
            .get(gr.joint)
            .ok_or_else(|| WorldError::GraspJoint {
                robot: self.robots[gr.robot.0].name.clone(),
            })?
            .impulses;
        let r1 = link_frame.rotation;
        let f = r1 * Vector3::new(-imp[0], -imp[1], -imp[2]) / h;
        let m = angular_constraint_basis(&link_frame.rotation, &object_frame.rotation)
            * Vector3::new(-imp[3], -imp[4], -imp[5])
            / h;
        let wrench_joint = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        let wrench_dynamics = self.dynamics_wrench(g)?;
        // The step that just ran, counted from 0 (`self.tick` already counts it).
        let (tick, time) = (self.tick - 1, self.time);
        let tol = self.settings.grasp_tolerance;
        let gr = &mut self.grasps[g];
        gr.measurement = GraspMeasurement {
            wrench_joint,
            wrench_dynamics,
            closure_distance: distance,
            closure_angle: angle,
        };
        let robot = &self.robots[gr.robot.0];
        if !(wrench_joint.iter().all(|x| x.is_finite())
            && distance.is_finite()
            && angle.is_finite())
        {
            return Err(WorldError::NonFinite {
                tick,
                time,
                what: format!("robot `{}`'s grasp", robot.name),
            });
        }
        if distance > tol || angle > tol {
            return Err(WorldError::GraspOpened {
                tick,
                time,
                robot: robot.name.clone(),
                distance,
                angle,
                tolerance: tol,
            });
        }
        Ok(())
    }

    /// Grasp `g`'s grip wrench from its arm's dynamics over the step (`dynamics_estimate`), or
    /// `None` when the setting is off or `J Jᵀ` is singular.
    fn dynamics_wrench(&mut self, g: usize) -> Result<Option<Vector6<f64>>, WorldError> {
        if !self.settings.arm_dynamics_estimate {
            return Ok(None);
        }
        let (dt, gravity) = (self.settings.dt, self.settings.gravity);
        let (ri, frame) = (self.grasps[g].robot, self.grasps[g].frame);
        let robot = &mut self.robots[ri.0];
        let step = ArmStep {
            q_prev: &robot.q_prev,
            qd_prev: &robot.qd_prev,
            qd: &robot.qd,
            tau_applied: &robot.tau_applied,
        };
        robot
            .estimator
            .estimate(
                &robot.model,
                frame,
                &robot.world_from_base,
                &gravity,
                dt,
                &step,
            )
            .map_err(|e| WorldError::Dynamics {
                robot: robot.name.clone(),
                what: e.to_string(),
            })
    }

    /// The object's state after the step is finite.
    fn check_object(&self) -> Result<(), WorldError> {
        // Rapier's own values (the ones `object_state` converts, without the conversion).
        let b = &self.bodies[self.object_body];
        if !(b.position().translation.is_finite()
            && b.linvel().is_finite()
            && b.angvel().is_finite())
        {
            return Err(WorldError::NonFinite {
                tick: self.tick - 1,
                time: self.time,
                what: "the object's state".into(),
            });
        }
        Ok(())
    }

    /// The contacts after the step that are not part of the chain (see [`Contact`]).
    pub(crate) fn update_contacts(&mut self) {
        self.contacts.clear();
        for pair in self.narrow_phase.contact_graph().interactions() {
            let Some((_, contact)) = pair.find_deepest_contact() else {
                continue;
            };
            if contact.dist > 0.0 {
                continue;
            }
            // A pad's contacts with the object are its grasp, not an unplanned contact.
            if self
                .pads
                .iter()
                .any(|p| p.collider == pair.collider1 || p.collider == pair.collider2)
            {
                continue;
            }
            // Every collider the world inserts has its owner (see `builder`).
            let (a, b) = (&self.owners[&pair.collider1], &self.owners[&pair.collider2]);
            // Same-arm pairs are filtered by Rapier (multibody self-contacts off); pairs of one
            // robot's links can still come through the fixed base: skip them.
            if let (Body::Link { robot: ra, .. }, Body::Link { robot: rb, .. }) = (a, b)
                && ra == rb
            {
                continue;
            }
            self.contacts.push(Contact {
                a: a.clone(),
                b: b.clone(),
                depth: -contact.dist,
            });
        }
    }

    /// The object's state after the last step (see [`ObjectMeasurement`]).
    pub fn object_state(&self) -> ObjectMeasurement {
        let b = &self.bodies[self.object_body];
        let pose = b.position();
        let q = quaternion_from_glam(pose.rotation);
        ObjectMeasurement {
            position: from_glam(pose.translation),
            rotation: q.to_rotation_matrix().into_inner(),
            quaternion: [q.w, q.i, q.j, q.k],
            velocity: from_glam(b.linvel()),
            angular_velocity: from_glam(b.angvel()),
        }
    }
}
