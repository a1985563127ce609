//! Typed errors of the world crate. Every variant names the robot, joint, frame or tick at fault.
//!
//! Display rule: each message carries its whole cause (a dynamics-crate message is rendered into
//! [`WorldError::Dynamics`]'s text), and no variant has a `source()`, so a caller printing the
//! chain prints each cause once.

use thiserror::Error;

/// What can go wrong building or stepping a [`crate::World`].
#[derive(Debug, Error, Clone, PartialEq)]
pub enum WorldError {
    /// A setting is unusable (non-positive time step, zero substeps, NaN gravity, …).
    #[error("world settings: {0}")]
    InvalidSettings(String),
    /// The object description is unusable.
    #[error("object: {0}")]
    InvalidObject(String),
    /// Two robots share a name.
    #[error("two robots are called `{robot}`")]
    DuplicateRobot {
        /// The name.
        robot: String,
    },
    /// A grasp names a robot handle that is not one of this builder's.
    #[error("robot handle {index} out of range: the builder has {count} robots")]
    RobotIndex {
        /// Given index.
        index: usize,
        /// Number of robots.
        count: usize,
    },
    /// A robot model has a joint whose body has no mass in a subtree without mass: Rapier's
    /// mass matrix would be singular.
    #[error("robot `{robot}`: the bodies carried by joint `{joint}` have no mass or inertia")]
    Massless {
        /// Robot name.
        robot: String,
        /// Joint name.
        joint: String,
    },
    /// A robot model without a moving joint (nothing to simulate or actuate).
    #[error("robot `{robot}`: the model has no moving joint")]
    NoJoints {
        /// Robot name.
        robot: String,
    },
    /// A per-joint vector has the wrong length.
    #[error("robot `{robot}`: `{argument}` has length {got}, expected {expected}")]
    Length {
        /// Robot name.
        robot: String,
        /// Argument.
        argument: &'static str,
        /// Expected (the robot's number of joints).
        expected: usize,
        /// Given.
        got: usize,
    },
    /// A per-joint value is NaN or infinite (or a gain is negative).
    #[error("robot `{robot}`, joint `{joint}`: `{argument}` = {value} is not usable")]
    BadValue {
        /// Robot name.
        robot: String,
        /// Joint name.
        joint: String,
        /// Argument.
        argument: &'static str,
        /// The value.
        value: f64,
    },
    /// Rapier did not build or keep the arm as one multibody (a joint it refused, a link it
    /// lost): a bug of the world crate or of Rapier, not of the input.
    #[error("robot `{robot}`: Rapier did not keep the arm as one multibody")]
    Multibody {
        /// Robot name.
        robot: String,
    },
    /// Rapier lost a grasp's fixed joint: a bug of the world crate or of Rapier.
    #[error("robot `{robot}`: Rapier lost the grasp joint")]
    GraspJoint {
        /// Robot name.
        robot: String,
    },
    /// The dynamics crate refused the arm-dynamics wrench estimate's inputs: a bug of the world
    /// crate (it passes the model's own lengths and the grasp's frame).
    #[error("robot `{robot}`: the arm-dynamics wrench estimate failed: {what}")]
    Dynamics {
        /// Robot name.
        robot: String,
        /// The dynamics crate's message.
        what: String,
    },
    /// A grasp's frame index is not an index into the robot's model frames.
    #[error("robot `{robot}`: frame index {index} out of range: the model has {count} frames")]
    FrameIndex {
        /// Robot name.
        robot: String,
        /// Given index.
        index: usize,
        /// Number of frames of the model.
        count: usize,
    },
    /// The grip frame is welded to the robot's fixed base: no joint moves it.
    #[error(
        "robot `{robot}`: grip frame `{frame}` is welded to the fixed base (no joint moves it)"
    )]
    GripOnBase {
        /// Robot name.
        robot: String,
        /// Frame name.
        frame: String,
    },
    /// At t = 0 the grip frame is not where the grasp puts it on the object.
    #[error(
        "robot `{robot}`: the grasp at `{frame}` is not closed at t = 0 (position error \
         {distance:.3e} m, angle {angle:.3e} rad; tolerance {tolerance:e}): the initial q must \
         put the grip frame on its grasp pose"
    )]
    GraspNotClosed {
        /// Robot name.
        robot: String,
        /// Grip frame.
        frame: String,
        /// Position error (m).
        distance: f64,
        /// Angle error (rad).
        angle: f64,
        /// Tolerance used on both (m, rad).
        tolerance: f64,
    },
    /// Bodies overlap at t = 0 (for instance a base inside another robot).
    #[error("at t = 0 {a} {}", if *depth > 1e-9 {
        format!("overlaps {b} by {} m", loadshare_numfmt::significant(*depth, 3))
    } else {
        format!("touches {b} (they coincide or meet at a face)")
    })]
    InitialOverlap {
        /// One body.
        a: String,
        /// The other.
        b: String,
        /// Penetration depth (m).
        depth: f64,
    },
    /// The simulation produced a non-finite state.
    #[error("tick {tick} (t = {time:.4} s): the simulation diverged: {what} is not finite")]
    NonFinite {
        /// Tick index (the step that produced it, counted from 0).
        tick: u64,
        /// Simulated time after the step (s).
        time: f64,
        /// What went non-finite.
        what: String,
    },
    /// A grasp opened by more than the tolerance.
    #[error(
        "tick {tick} (t = {time:.4} s): robot `{robot}`'s grasp opened by {distance:.3e} m / \
         {angle:.3e} rad (tolerance {tolerance:e})"
    )]
    GraspOpened {
        /// Tick index.
        tick: u64,
        /// Time (s).
        time: f64,
        /// Robot name.
        robot: String,
        /// Position error (m).
        distance: f64,
        /// Angle error (rad).
        angle: f64,
        /// Tolerance (m and rad).
        tolerance: f64,
    },
    /// A joint moves faster than its speed limit allows (times the settings' factor).
    #[error(
        "tick {tick} (t = {time:.4} s): robot `{robot}`, joint `{joint}` moves at {speed:.3} \
         (limit {limit:.3} rad/s or m/s)"
    )]
    Overspeed {
        /// Tick index.
        tick: u64,
        /// Time (s).
        time: f64,
        /// Robot name.
        robot: String,
        /// Joint name.
        joint: String,
        /// |q̇| (rad/s or m/s).
        speed: f64,
        /// The limit that was exceeded.
        limit: f64,
    },
}
