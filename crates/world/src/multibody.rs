//! Each robot as one Rapier multibody: a fixed base body, one dynamic body per model joint
//! (body frame = joint frame, so the model's inertias and collision placements are used as they
//! are), one single-DoF multibody joint per model joint, and the links' colliders.
//!
//! Rapier body `i` of a robot carries the frame of model joint `i` (the URDF child link frame at
//! `q_i = 0`); the Rapier multibody joint of model joint `i` has its one free axis along the
//! model's joint axis, so Rapier's coordinate is the model's `q_i` (same sign, same zero).

use std::collections::HashMap;
use std::sync::Arc;

use loadshare_dynamics::{Data, JointType, Model, Placement, forward_kinematics};
use nalgebra::Vector3;
use rapier3d_f64::dynamics::{Multibody, MultibodyLink};
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::{
    ColliderHandle, ColliderSet, GenericJointBuilder, JointAxesMask, MultibodyIndex,
    MultibodyJointSet, RigidBodyHandle, RigidBodySet,
};

use crate::collider::shape_collider;
use crate::convert::{pose_to_glam, to_glam};
use crate::dynamics_estimate::ArmDynamicsEstimator;
use crate::error::WorldError;
use crate::measurement::Body;
use crate::rigid_body::{dynamic_body, fixed_body};
use crate::settings::MeshCollision;
use crate::spec::RobotSpec;

/// Speed used for joints whose URDF gives no velocity limit (rad/s or m/s).
const DEFAULT_SPEED_LIMIT: f64 = 100.0;

/// A robot in the world: its Rapier bodies and multibody, its commands and its measured state.
#[derive(Clone, Debug)]
pub(crate) struct SimRobot {
    pub(crate) name: String,
    pub(crate) model: Arc<Model>,
    /// Buffers of the arm-dynamics grip-wrench estimate.
    pub(crate) estimator: ArmDynamicsEstimator,
    /// World ← base placement.
    pub(crate) world_from_base: Placement,
    /// Rapier body of each model joint (joint frame = body frame).
    pub(crate) bodies: Vec<RigidBodyHandle>,
    pub(crate) base_body: RigidBodyHandle,
    pub(crate) multibody: MultibodyIndex,
    /// Multibody link id of each joint (read after the zero-length step, [`SimRobot::finish`]).
    pub(crate) links: Vec<usize>,
    /// Generalised-coordinate index of each joint in the multibody (idem).
    pub(crate) dofs: Vec<usize>,
    /// Rapier spatial axis of each joint's free DoF (0 = linear x, 3 = angular x).
    pub(crate) axes: Vec<usize>,
    /// Speed limit used by the overspeed check (rad/s or m/s).
    pub(crate) speed_limit: Vec<f64>,
    /// Each joint's axis in its own frame (= its body's frame), Rapier's vector type.
    pub(crate) axis_in_joint: Vec<Vector>,
    /// Actuation buffer, one per link body (model joint order): the user force that the next
    /// step applies (N, world axes).
    pub(crate) body_force: Vec<Vector>,
    /// Actuation buffer, one per link body: the user torque that the next step applies (N·m,
    /// world axes, about the body's centre of mass).
    pub(crate) body_torque: Vec<Vector>,
    /// Whether the link bodies carry user forces from the last actuation (a joint without a
    /// servo spring takes its torque as body loads, `World::actuate`).
    pub(crate) bodies_loaded: bool,
    // Commands.
    pub(crate) tau_cmd: Vec<f64>,
    pub(crate) kp: Vec<f64>,
    pub(crate) kd: Vec<f64>,
    pub(crate) q_ref: Vec<f64>,
    pub(crate) qd_ref: Vec<f64>,
    // State (after the last step) and the state before it.
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) q_prev: Vec<f64>,
    pub(crate) qd_prev: Vec<f64>,
    // What was applied over the last step.
    pub(crate) tau_servo: Vec<f64>,
    pub(crate) tau_applied: Vec<f64>,
    // Buffers of the arm-dynamics wrench estimate.
}

/// Robot `name`'s model `model` is unusable for Rapier when a joint's whole subtree has no mass
/// (prismatic) or neither mass nor inertia (revolute): Rapier's mass matrix would be singular.
fn check_mass(name: &str, model: &Model) -> Result<(), WorldError> {
    for (i, j) in model.joints.iter().enumerate() {
        let subtree_mass: f64 = (i..model.subtree_end[i])
            .map(|k| model.bodies[k].mass)
            .sum();
        let subtree_inertia: f64 = (i..model.subtree_end[i])
            .map(|k| model.bodies[k].inertia.trace())
            .sum();
        // NaN masses are rejected by the loader; `<= 0` is "no mass".
        let massless = match j.joint_type {
            JointType::Prismatic => subtree_mass <= 0.0,
            _ => subtree_mass <= 0.0 && subtree_inertia <= 0.0,
        };
        if massless {
            return Err(WorldError::Massless {
                robot: name.to_string(),
                joint: j.name.clone(),
            });
        }
    }
    Ok(())
}

/// The two local frames of joint `joint`'s Rapier multibody joint. Rapier's free axis is the
/// joint frames' x axis: turn x onto the model axis on both sides, so
/// `body_to_parent = P · R_a · Rot_x(q) · R_aᵀ = P · Rot(axis, q)` (`P` the joint placement in
/// its parent).
fn joint_frames(joint: &loadshare_dynamics::Joint) -> (Placement, Placement) {
    let axis = joint.axis.vector();
    let align = nalgebra::Rotation3::rotation_between(&Vector3::x(), &axis)
        .unwrap_or_else(|| {
            // axis = −x: any half turn about an axis orthogonal to x.
            nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
        })
        .into_inner();
    let frame1 = Placement {
        rotation: joint.placement.rotation * align,
        translation: joint.placement.translation,
    };
    let frame2 = Placement {
        rotation: align,
        translation: Vector3::zeros(),
    };
    (frame1, frame2)
}

impl SimRobot {
    /// Robot `spec` in the Rapier sets: bodies at the pose of `q0` (from the dynamics crate's
    /// forward kinematics; Rapier's multibody FK replaces them at the first step, these only
    /// keep the broad phase sensible), multibody joints, and the colliders of its URDF
    /// collision geometry (a mesh that cannot be read is skipped with a diagnostic).
    pub(crate) fn build(
        spec: RobotSpec,
        meshes: MeshCollision,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        multibody_joints: &mut MultibodyJointSet,
        owners: &mut HashMap<ColliderHandle, Body>,
        diagnostics: &mut Vec<String>,
    ) -> Result<SimRobot, WorldError> {
        let RobotSpec {
            name,
            model,
            base,
            q0,
        } = spec;
        let n = model.nv();
        if n == 0 {
            return Err(WorldError::NoJoints { robot: name });
        }
        let length_error = |name: String| WorldError::Length {
            robot: name,
            argument: "q0",
            expected: n,
            got: q0.len(),
        };
        if q0.len() != n {
            return Err(length_error(name));
        }
        if let Some((k, &value)) = q0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(WorldError::BadValue {
                robot: name,
                joint: model.joints[k].name.clone(),
                argument: "q0",
                value,
            });
        }
        check_mass(&name, &model)?;
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &q0).map_err(|_| length_error(name.clone()))?;
        let base_body = fixed_body(bodies, &base);
        let mut handles = Vec::with_capacity(n);
        for (i, joint) in model.joints.iter().enumerate() {
            let b = &model.bodies[i];
            let world_from_joint = base.compose(&data.world_from_joint[i]);
            let h = dynamic_body(bodies, &world_from_joint, b.mass, &b.com, &b.inertia);
            handles.push(h);
            let parent = joint.parent.map_or(base_body, |p| handles[p]);
            let (frame1, frame2) = joint_frames(joint);
            let locked = match joint.joint_type {
                JointType::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
                JointType::Revolute | JointType::Continuous => JointAxesMask::LOCKED_REVOLUTE_AXES,
            };
            let generic = GenericJointBuilder::new(locked)
                .local_frame1(pose_to_glam(&frame1))
                .local_frame2(pose_to_glam(&frame2))
                .contacts_enabled(false)
                .build();
            multibody_joints
                .insert(parent, h, generic, true)
                .ok_or_else(|| WorldError::Multibody {
                    robot: name.clone(),
                })?;
        }
        // Colliders from the URDF collision geometry, in the carrying joint's frame.
        for c in &model.collisions {
            let parent = c.parent_joint.map_or(base_body, |i| handles[i]);
            let builder = match shape_collider(&c.geometry, &c.placement, meshes) {
                Ok(b) => b,
                Err(why) => {
                    diagnostics.push(format!(
                        "robot `{name}`, link `{}`: {why}; its contacts are not reported",
                        c.link
                    ));
                    continue;
                }
            };
            let h = colliders.insert_with_parent(builder, parent, bodies);
            owners.insert(
                h,
                Body::Link {
                    robot: name.clone(),
                    link: c.link.clone(),
                },
            );
        }
        let multibody = multibody_joints
            .rigid_body_link(base_body)
            .ok_or_else(|| WorldError::Multibody {
                robot: name.clone(),
            })?
            .multibody;
        // No contacts between links of one arm (base included), from the very first step:
        // a pair the narrow phase has already seen is not re-filtered.
        multibody_joints
            .get_multibody_mut(multibody)
            .ok_or_else(|| WorldError::Multibody {
                robot: name.clone(),
            })?
            .set_self_contacts_enabled(false);
        let speed_limit = model
            .joints
            .iter()
            .map(|j| {
                if j.limits.velocity.is_finite() {
                    j.limits.velocity
                } else {
                    DEFAULT_SPEED_LIMIT
                }
            })
            .collect();
        let axes = model
            .joints
            .iter()
            .map(|j| match j.joint_type {
                JointType::Prismatic => 0,
                _ => 3,
            })
            .collect();
        Ok(SimRobot {
            name,
            estimator: ArmDynamicsEstimator::new(&model),
            world_from_base: base,
            bodies: handles,
            base_body,
            multibody,
            links: vec![0; n],
            dofs: vec![0; n],
            axes,
            speed_limit,
            axis_in_joint: model
                .joints
                .iter()
                .map(|j| to_glam(&j.axis.vector()))
                .collect(),
            body_force: vec![Vector::ZERO; n],
            body_torque: vec![Vector::ZERO; n],
            bodies_loaded: false,
            tau_cmd: vec![0.0; n],
            kp: vec![0.0; n],
            kd: vec![0.0; n],
            q_ref: q0.clone(),
            qd_ref: vec![0.0; n],
            q: q0.clone(),
            qd: vec![0.0; n],
            q_prev: q0.clone(),
            qd_prev: vec![0.0; n],
            tau_servo: vec![0.0; n],
            tau_applied: vec![0.0; n],
            model,
        })
    }

    /// After the zero-length step (Rapier has fixed the multibody root then): reads each joint's
    /// link id and DoF index, checks that the multibody has exactly the model's DoFs, and zeroes
    /// Rapier's default joint damping.
    pub(crate) fn finish(&mut self, joints: &mut MultibodyJointSet) -> Result<(), WorldError> {
        for i in 0..self.model.nv() {
            self.links[i] = joints
                .rigid_body_link(self.bodies[i])
                .ok_or_else(|| self.lost())?
                .id;
        }
        let mb = self.multibody_mut(joints)?;
        for i in 0..self.model.nv() {
            let dof = mb
                .link(self.links[i])
                .ok_or_else(|| self.lost())?
                .assembly_id();
            self.dofs[i] = dof;
        }
        // Rapier gives every angular DoF a damping of 0.1 by default: the model has none.
        mb.damping_mut().fill(0.0);
        if mb.ndofs() != self.model.nv() {
            return Err(self.lost());
        }
        Ok(())
    }

    /// `v` has this robot's number of joints and finite entries (`argument` names it).
    pub(crate) fn check_vector(&self, argument: &'static str, v: &[f64]) -> Result<(), WorldError> {
        if v.len() != self.model.nv() {
            return Err(WorldError::Length {
                robot: self.name.clone(),
                argument,
                expected: self.model.nv(),
                got: v.len(),
            });
        }
        if let Some((k, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(WorldError::BadValue {
                robot: self.name.clone(),
                joint: self.model.joints[k].name.clone(),
                argument,
                value,
            });
        }
        Ok(())
    }

    /// The error for a Rapier multibody that is not the one built for this robot.
    pub(crate) fn lost(&self) -> WorldError {
        WorldError::Multibody {
            robot: self.name.clone(),
        }
    }

    /// This robot's multibody.
    pub(crate) fn multibody<'a>(
        &self,
        joints: &'a MultibodyJointSet,
    ) -> Result<&'a Multibody, WorldError> {
        joints
            .get_multibody(self.multibody)
            .ok_or_else(|| self.lost())
    }

    /// This robot's multibody, mutable.
    pub(crate) fn multibody_mut<'a>(
        &self,
        joints: &'a mut MultibodyJointSet,
    ) -> Result<&'a mut Multibody, WorldError> {
        joints
            .get_multibody_mut(self.multibody)
            .ok_or_else(|| self.lost())
    }

    /// Model joint `i`'s link in this robot's multibody `mb`.
    pub(crate) fn link<'a>(
        &self,
        mb: &'a Multibody,
        i: usize,
    ) -> Result<&'a MultibodyLink, WorldError> {
        mb.link(self.links[i]).ok_or_else(|| self.lost())
    }

    /// The Rapier coordinate of model joint `i` in its link (rad or m).
    pub(crate) fn coordinate(&self, link: &MultibodyLink, i: usize) -> f64 {
        link.joint.coords()[self.axes[i]]
    }
}
