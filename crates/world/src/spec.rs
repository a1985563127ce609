//! What the world is built from: one [`RobotSpec`] per robot and one [`GraspSpec`] per grasp.

use loadshare_dynamics::{Model, Placement};

/// One robot to put in the world.
#[derive(Clone, Debug)]
pub struct RobotSpec {
    /// Name used in every error and report.
    pub name: String,
    /// The model (locked joints already removed, see `Model::reduced`).
    pub model: Model,
    /// World ← base placement.
    pub base: Placement,
    /// Initial joint positions (model order, rad or m).
    pub q0: Vec<f64>,
}

/// One grasp: robot `robot`'s frame `frame` held at `grip_in_object` (the grip frame's pose in
/// the object frame) by a fixed joint.
#[derive(Clone, Debug)]
pub struct GraspSpec {
    /// Robot index (order of [`crate::WorldBuilder::robot`]).
    pub robot: usize,
    /// Frame name of the robot's model.
    pub frame: String,
    /// Grip frame pose in the object frame.
    pub grip_in_object: Placement,
}
