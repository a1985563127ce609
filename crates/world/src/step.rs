//! Actuation and stepping: the commands a robot takes (explicit joint torques and an implicit
//! joint servo) and [`World::step`], one control tick in named stages.
//!
//! # One tick
//! 1. [`World::actuate`]: the joint servo (if set) is Rapier's implicit joint spring and damper
//!    on each DoF, `τ_fb = k_p (q_ref − q⁺) + k_d (q̇_ref − q̇⁺)`, backward Euler, stable for any
//!    gain. The explicit joint torque `τ` (with the servo's `k_d q̇_ref`) goes where it costs
//!    least. On a joint with a spring (`k_p > 0`) it moves the spring's rest, to
//!    `q_ref + (τ + k_d q̇_ref) / k_p`: the spring then applies `k_p (q_ref − q⁺) + τ + k_d q̇_ref`,
//!    the same generalised force in exact arithmetic, and no link body is touched. (Rapier
//!    reprocesses every body touched through a mutable accessor at the next step: a list it
//!    regrows and a joint re-selection, 1 µs of a 29 µs tick on the default cell.) On a joint
//!    without one it becomes a body torque pair (`+τ a` on the child link, `−τ a` on the parent,
//!    `a` the joint axis in world axes; prismatic joints: a force pair at one point);
//! 2. [`World::integrate`]: Rapier steps (`dt`, `substeps` solver iterations);
//! 3. [`World::sense`]: the measurements are read (see `sensing`): joint states, every grasp
//!    (both estimates of its wrench and its closure), the object, the contacts, and the
//!    divergence checks.

use loadshare_dynamics::JointType;
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::RigidBodySet;

use crate::convert::to_glam;
use crate::error::WorldError;
use crate::multibody::SimRobot;
use crate::spec::RobotHandle;
use crate::world::World;

impl World {
    /// Sets robot `robot`'s explicit joint torques (N·m; N for prismatic joints), model order,
    /// for the next step and every step after until changed.
    /// Errors when `tau` has the wrong length or a non-finite entry.
    pub fn set_torques(&mut self, robot: RobotHandle, tau: &[f64]) -> Result<(), WorldError> {
        let r = &mut self.robots[robot.0];
        r.check_vector("tau", tau)?;
        r.tau_cmd.copy_from_slice(tau);
        Ok(())
    }

    /// Sets robot `robot`'s joint servo: Rapier's implicit spring (stiffness `kp`, N·m/rad, rest
    /// `q_ref`) and damper (`kd`, N·m·s/rad) on each DoF, plus the explicit `kd · q̇_ref`, so the
    /// servo torque is `k_p (q_ref − q⁺) + k_d (q̇_ref − q̇⁺)` evaluated implicitly (module docs).
    /// A zero gain disables that part on that joint. Gains must be finite and ≥ 0; every vector
    /// has the robot's number of joints.
    pub fn set_servo(
        &mut self,
        robot: RobotHandle,
        q_ref: &[f64],
        qd_ref: &[f64],
        kp: &[f64],
        kd: &[f64],
    ) -> Result<(), WorldError> {
        let r = &mut self.robots[robot.0];
        r.check_vector("q_ref", q_ref)?;
        r.check_vector("qd_ref", qd_ref)?;
        r.check_vector("kp", kp)?;
        r.check_vector("kd", kd)?;
        for (k, (&p, &d)) in kp.iter().zip(kd).enumerate() {
            if p < 0.0 || d < 0.0 {
                return Err(WorldError::BadValue {
                    robot: r.name.clone(),
                    joint: r.model.joints[k].name.clone(),
                    argument: if p < 0.0 { "kp" } else { "kd" },
                    value: p.min(d),
                });
            }
        }
        r.q_ref.copy_from_slice(q_ref);
        r.qd_ref.copy_from_slice(qd_ref);
        r.kp.copy_from_slice(kp);
        r.kd.copy_from_slice(kd);
        Ok(())
    }

    /// Applies the commands, steps Rapier by `dt`, and measures (module docs). Errors when the
    /// simulation diverges: a non-finite state, a grasp opened beyond the tolerance, or a joint
    /// beyond its speed limit; the error names the tick.
    pub fn step(&mut self) -> Result<(), WorldError> {
        self.actuate()?;
        self.integrate();
        self.tick += 1;
        self.time += self.settings.dt;
        self.sense()
    }

    /// Stage 1: remembers each robot's state before the step, and turns its commands into
    /// implicit servo springs and dampers, whose rests carry the sprung joints' explicit
    /// torques, and body torque pairs for the joints without a spring (module docs).
    ///
    /// Each link body's force and torque are summed first ([`SimRobot::body_loads`]) and then
    /// set with one mutable access per body: Rapier records every mutable access to a body as a
    /// change to process at the next step. The sums run in joint order from zero, the order in
    /// which Rapier's own `add_torque` calls accumulated them, so the bits are the same. The
    /// fixed base body is left alone: Rapier ignores forces on a fixed body.
    fn actuate(&mut self) -> Result<(), WorldError> {
        for robot in &mut self.robots {
            let n = robot.model.nv();
            robot.q_prev.copy_from_slice(&robot.q);
            robot.qd_prev.copy_from_slice(&robot.qd);
            // Body loads only for the joints without a spring, and once more to clear them
            // when none is left (module docs).
            let explicit = (0..n).any(|i| robot.loaded_rest(i).is_none());
            if explicit || robot.bodies_loaded {
                robot.body_loads(&self.bodies);
                for (i, &h) in robot.bodies.iter().enumerate() {
                    let b = &mut self.bodies[h];
                    b.reset_forces(false);
                    b.reset_torques(false);
                    b.add_force(robot.body_force[i], false);
                    b.add_torque(robot.body_torque[i], false);
                }
                robot.bodies_loaded = explicit;
            }
            let mb = robot.multibody_mut(&mut self.multibody_joints)?;
            for i in 0..n {
                let dof = robot.dofs[i];
                mb.damping_mut()[dof] = robot.kd[i];
                mb.link_mut(robot.links[i])
                    .ok_or_else(|| robot.lost())?
                    .joint
                    .set_spring(
                        robot.axes[i],
                        robot.kp[i],
                        robot.loaded_rest(i).unwrap_or(robot.q_ref[i]),
                    );
            }
        }
        Ok(())
    }

    /// Stage 2: one Rapier step of `params.dt` (`dt`, or zero for the set-up step).
    pub(crate) fn integrate(&mut self) {
        let gravity = to_glam(&self.settings.gravity);
        self.pipeline.step(
            gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}

impl SimRobot {
    /// The rest at which joint `i`'s servo spring applies its explicit torque too,
    /// `q_ref + (τ + k_d q̇_ref) / k_p` (module docs, stage 1): `None` for a joint without a
    /// spring (`k_p = 0`), or with a `k_p` so small that the rest overflows; such a joint takes
    /// its torque as body loads ([`SimRobot::body_loads`]).
    fn loaded_rest(&self, i: usize) -> Option<f64> {
        let kp = self.kp[i];
        let rest = self.q_ref[i] + (self.tau_cmd[i] + self.kd[i] * self.qd_ref[i]) / kp;
        (kp > 0.0 && rest.is_finite()).then_some(rest)
    }

    /// Fills [`SimRobot::body_force`] and [`SimRobot::body_torque`] from the commands (module
    /// docs, stage 1), for the joints without a [`SimRobot::loaded_rest`] (the others take their
    /// torque through their spring's rest): joint `i`'s explicit torque
    /// `τ_i + k_d,i q̇_ref,i` as `+τ a` on its body
    /// and `−τ a` on its parent's (`a` the joint axis in world axes; the base's share is
    /// dropped, see [`World::actuate`]), a prismatic joint's as a force pair at the joint origin
    /// (each with its moment about that body's centre of mass, as Rapier's
    /// `add_force_at_point` computes it).
    fn body_loads(&mut self, bodies: &RigidBodySet) {
        self.body_force.fill(Vector::ZERO);
        self.body_torque.fill(Vector::ZERO);
        for i in 0..self.model.nv() {
            if self.loaded_rest(i).is_some() {
                // Through the spring's rest instead.
                continue;
            }
            let joint = &self.model.joints[i];
            let tau = self.tau_cmd[i] + self.kd[i] * self.qd_ref[i];
            let pose = bodies[self.bodies[i]].position();
            let axis_world = pose.rotation * self.axis_in_joint[i];
            match joint.joint_type {
                JointType::Prismatic => {
                    // A force pair at one point (the joint origin): no couple on the
                    // ancestors' DoFs.
                    let point = pose.translation;
                    let f = axis_world * tau;
                    let com = bodies[self.bodies[i]].center_of_mass();
                    self.body_force[i] += f;
                    self.body_torque[i] += (point - com).cross(f);
                    if let Some(p) = joint.parent {
                        let com = bodies[self.bodies[p]].center_of_mass();
                        self.body_force[p] += -f;
                        self.body_torque[p] += (point - com).cross(-f);
                    }
                }
                _ => {
                    self.body_torque[i] += axis_world * tau;
                    if let Some(p) = joint.parent {
                        self.body_torque[p] += -(axis_world * tau);
                    }
                }
            }
        }
    }
}
