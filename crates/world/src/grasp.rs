//! The grasps: each a Rapier fixed impulse joint between the link that carries a robot's grip
//! frame and the object (Rapier refuses a multibody joint that closes a loop).

use loadshare_dynamics::{FrameId, Placement};
use rapier3d_f64::prelude::{
    FixedJointBuilder, ImpulseJointHandle, ImpulseJointSet, RigidBodyHandle,
};

use crate::convert::pose_to_glam;
use crate::error::WorldError;
use crate::measurement::GraspMeasurement;
use crate::multibody::SimRobot;
use crate::spec::RobotHandle;

/// The body that carries robot `robot`'s frame `frame` and the frame's placement in it (the
/// grasp's or the pad's attachment). Errors when `frame` is not a frame of the robot's model, or
/// is welded to its fixed base: a grip there would make a fixed–fixed joint, whose impulses are
/// not the wrench's components (and which cannot move the object), or a pad that cannot press.
pub(crate) fn grip_carrier(
    robot: &SimRobot,
    frame: FrameId,
) -> Result<(RigidBodyHandle, Placement), WorldError> {
    let f = robot
        .model
        .frames
        .get(frame.index())
        .ok_or_else(|| WorldError::FrameIndex {
            robot: robot.name.clone(),
            index: frame.index(),
            count: robot.model.frames.len(),
        })?;
    let Some(carrier) = f.parent_joint else {
        return Err(WorldError::GripOnBase {
            robot: robot.name.clone(),
            frame: f.name.clone(),
        });
    };
    Ok((robot.bodies[carrier], f.placement))
}

/// A grasp in the world.
#[derive(Clone, Debug)]
pub(crate) struct SimGrasp {
    /// The robot.
    pub(crate) robot: RobotHandle,
    /// Grip frame of the robot's model.
    pub(crate) frame: FrameId,
    /// The fixed impulse joint (body 1 the link, body 2 the object).
    pub(crate) joint: ImpulseJointHandle,
    /// The robot's body that carries the grip frame (joint body 1).
    pub(crate) link_body: RigidBodyHandle,
    /// Grip frame in the carrying joint frame (= link body frame).
    pub(crate) link_from_grip: Placement,
    /// Grip frame pose in the object frame (joint body 2's local frame).
    pub(crate) object_from_grip: Placement,
    /// After the last step (see `sensing`).
    pub(crate) measurement: GraspMeasurement,
}

impl SimGrasp {
    /// Welds robot `robot` (handle `handle`)'s frame `frame` to the object's body `object` at
    /// `grip_in_object`. Errors when `frame` is not a frame of the robot's model or is welded
    /// to its fixed base.
    pub(crate) fn attach(
        joints: &mut ImpulseJointSet,
        handle: RobotHandle,
        robot: &SimRobot,
        frame: FrameId,
        object: RigidBodyHandle,
        grip_in_object: Placement,
    ) -> Result<SimGrasp, WorldError> {
        let (link_body, link_from_grip) = grip_carrier(robot, frame)?;
        // Body 1 = the arm's link, body 2 = the object: with a multibody link on one side
        // the impulses are the wrench components (see `sensing`).
        let joint = FixedJointBuilder::new()
            .local_frame1(pose_to_glam(&link_from_grip))
            .local_frame2(pose_to_glam(&grip_in_object))
            .contacts_enabled(false);
        let joint = joints.insert(link_body, object, joint, true);
        Ok(SimGrasp {
            robot: handle,
            frame,
            joint,
            link_body,
            link_from_grip,
            object_from_grip: grip_in_object,
            measurement: GraspMeasurement::zero(),
        })
    }
}
