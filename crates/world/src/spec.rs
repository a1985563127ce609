//! What the world is built from — one [`RobotSpec`] per robot and one [`GraspSpec`] per grasp —
//! and the typed handles the builder returns for them ([`RobotHandle`], [`GraspHandle`]), which
//! the world's accessors take (as Rapier's `RigidBodyHandle` indexes a `RigidBodySet`).

use std::sync::Arc;

use loadshare_dynamics::{FrameId, Model, Placement};

/// A robot of a world, returned by [`crate::WorldBuilder::robot`]. The world's robot
/// accessors index with it: a handle from another builder is a bug of the caller (they panic
/// when it is out of range, as indexing a Rapier set with a foreign handle does).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RobotHandle(pub(crate) usize);

/// A grasp of a world, returned by [`crate::WorldBuilder::grasp`]; taken by
/// [`crate::World::grasp`] (same rule as [`RobotHandle`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GraspHandle(pub(crate) usize);

/// One robot to put in the world.
#[derive(Clone, Debug)]
pub struct RobotSpec {
    /// Name used in every error and report.
    pub name: String,
    /// The model (locked joints already removed, see `Model::reduced`), shared with the other
    /// stages (the world keeps the `Arc`, it does not copy the model).
    pub model: Arc<Model>,
    /// World ← base placement: a rigid transform, which the caller has validated (the scenario
    /// checks `rigid_deviation() <= RIGID_TOLERANCE`); the world does not re-check it.
    pub base: Placement,
    /// Initial joint positions (model order, rad or m).
    pub q0: Vec<f64>,
}

/// One grasp: robot `robot`'s frame `frame` held at `grip_in_object` (the grip frame's pose in
/// the object frame) by a fixed joint.
#[derive(Clone, Debug)]
pub struct GraspSpec {
    /// The robot.
    pub robot: RobotHandle,
    /// The grip frame of the robot's model (already resolved from its name, e.g. by
    /// `Model::frame_id`).
    pub frame: FrameId,
    /// Grip frame pose in the object frame.
    pub grip_in_object: Placement,
}
