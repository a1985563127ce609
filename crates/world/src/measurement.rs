//! What the world reports: the object's state, each grasp's measurement, and the contacts
//! outside the modelled closed chain (with the bodies they name).

use nalgebra::{Matrix3, Vector3, Vector6};

/// What a collider belongs to, for contact reports.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Body {
    /// A link of a robot (URDF link name).
    Link {
        /// Robot name.
        robot: String,
        /// URDF link name.
        link: String,
    },
    /// The carried object.
    Object,
    /// The ground plane.
    Ground,
}

impl std::fmt::Display for Body {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Body::Link { robot, link } => write!(f, "robot `{robot}` link `{link}`"),
            Body::Object => write!(f, "the object"),
            Body::Ground => write!(f, "the ground"),
        }
    }
}

/// A contact that is not part of the modelled closed chain (arm–arm, arm–object away from the
/// grip, anything–ground). Rapier resolves it physically; the world reports it.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// One body.
    pub a: Body,
    /// The other.
    pub b: Body,
    /// Penetration depth of the deepest point (m, ≥ 0: touching or overlapping).
    pub depth: f64,
}

/// What the world measures at one grasp after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GraspMeasurement {
    /// The grip wrench from the grasp joint's constraint impulse: robot on object, world axes,
    /// moment about the grasp point on the object, `[f (N); m (N·m)]`.
    pub wrench_joint: Vector6<f64>,
    /// The same wrench from the arm's own dynamics: `J_iᵀ F_i = τ_applied − (D q̈ + H + G)`
    /// (Choi–Lee eq. 1) with `q̈ = (q̇⁺ − q̇⁻)/dt` from the simulated velocities, solved in least
    /// squares (`F = (J Jᵀ)⁻¹ J b`) for redundant arms. `None` where `J Jᵀ` is exactly
    /// singular (at a kinematic singularity the torques do not determine the wrench) or when
    /// [`crate::WorldSettings::arm_dynamics_estimate`] is off.
    pub wrench_dynamics: Option<Vector6<f64>>,
    /// Distance between the grip frame origin on the link and its grasp point on the object (m).
    pub closure_distance: f64,
    /// Angle between the two frames (rad).
    pub closure_angle: f64,
}

impl GraspMeasurement {
    /// Before the first step: no wrench, a closed grasp.
    pub(crate) fn zero() -> Self {
        Self {
            wrench_joint: Vector6::zeros(),
            wrench_dynamics: None,
            closure_distance: 0.0,
            closure_angle: 0.0,
        }
    }
}

/// The object's state: pose of the object frame (centre of mass), world; velocities of the
/// centre of mass, world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectMeasurement {
    /// Position of the centre of mass (m).
    pub position: Vector3<f64>,
    /// Orientation object → world.
    pub rotation: Matrix3<f64>,
    /// Orientation as a unit quaternion `[w, x, y, z]`.
    pub quaternion: [f64; 4],
    /// Linear velocity of the centre of mass (m/s).
    pub velocity: Vector3<f64>,
    /// Angular velocity (rad/s).
    pub angular_velocity: Vector3<f64>,
}
