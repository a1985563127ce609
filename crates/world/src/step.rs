//! Actuation and stepping: the commands a robot takes (explicit joint torques and an implicit
//! joint servo) and [`World::step`], one control tick in named stages.
//!
//! # One tick
//! 1. [`World::actuate`]: the commanded joint torques become body torque pairs (`+τ a` on the
//!    child link, `−τ a` on the parent, `a` the joint axis in world axes; prismatic joints: a
//!    force pair at one point), and the joint servo (if set) is Rapier's implicit joint spring
//!    and damper on each DoF, `τ_fb = k_p (q_ref − q⁺) + k_d (q̇_ref − q̇⁺)`, backward Euler,
//!    stable for any gain;
//! 2. [`World::integrate`]: Rapier steps (`dt`, `substeps` solver iterations);
//! 3. [`World::sense`]: the measurements are read (see `sensing`): joint states, every grasp
//!    (both estimates of its wrench and its closure), the object, the contacts, and the
//!    divergence checks.

use loadshare_dynamics::JointType;

use crate::convert::to_glam;
use crate::error::WorldError;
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

    /// Stage 1: remembers each robot's state before the step, and turns its commands into body
    /// torque pairs and implicit servo springs and dampers (module docs).
    fn actuate(&mut self) -> Result<(), WorldError> {
        for robot in &mut self.robots {
            let n = robot.model.nv();
            robot.q_prev.copy_from_slice(&robot.q);
            robot.qd_prev.copy_from_slice(&robot.qd);
            for &h in robot.bodies.iter().chain(std::iter::once(&robot.base_body)) {
                let b = &mut self.bodies[h];
                b.reset_forces(false);
                b.reset_torques(false);
            }
            for i in 0..n {
                let joint = &robot.model.joints[i];
                let tau = robot.tau_cmd[i] + robot.kd[i] * robot.qd_ref[i];
                let child = robot.bodies[i];
                let parent = joint.parent.map_or(robot.base_body, |p| robot.bodies[p]);
                let pose = *self.bodies[child].position();
                let axis_world = pose.rotation * to_glam(&joint.axis.vector());
                match joint.joint_type {
                    JointType::Prismatic => {
                        // A force pair at one point (the joint origin): no couple on the
                        // ancestors' DoFs.
                        let point = pose.translation;
                        self.bodies[child].add_force_at_point(axis_world * tau, point, false);
                        self.bodies[parent].add_force_at_point(-(axis_world * tau), point, false);
                    }
                    _ => {
                        self.bodies[child].add_torque(axis_world * tau, false);
                        self.bodies[parent].add_torque(-(axis_world * tau), false);
                    }
                }
            }
            let mb = robot.multibody_mut(&mut self.multibody_joints)?;
            for i in 0..n {
                let dof = robot.dofs[i];
                mb.damping_mut()[dof] = robot.kd[i];
                mb.link_mut(robot.links[i])
                    .ok_or_else(|| robot.lost())?
                    .joint
                    .set_spring(robot.axes[i], robot.kp[i], robot.q_ref[i]);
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
