//! Ready-made cells used by the integration tests, the examples and the scenario generator:
//! two UR5-class arms facing each other across a box, optionally with a Panda gripping the box
//! from the side.
//!
//! # Geometry (world frame, z up, m)
//! * Robot `ur5_a`: base at `(−s/2, 0, 0)`, axes aligned with the world.
//! * Robot `ur5_b`: base at `(+s/2, 0, 0)`, rotated by π about z. Its base is therefore the image
//!   of `ur5_a`'s under the rotation `Rz(π)` about the world z axis, so the same joint vector `q`
//!   puts its tool at the `Rz(π)` image of `ur5_a`'s tool: the cell is symmetric under `Rz(π)`.
//! * The box (solid cuboid, dimensions `(gap, depth, depth)`) has its centre at `(0, 0, h)`.
//!   `ur5_a`'s `tool0` is at `(−gap/2, 0, h)` with its z axis along +x (pointing into the box),
//!   `ur5_b`'s at `(+gap/2, 0, h)` pointing along −x. The joint vector comes from inverse
//!   kinematics (`loadshare_dynamics::inverse_kinematics`) to 1e-10.
//! * Optional `panda`: base at `(0, −p, 0)` rotated by +π/2 about z (its x axis along world +y),
//!   fingers locked at 0 (`Model::reduced_at_zero`), `panda_hand_tcp` at `(0, −depth/2, h)`
//!   pointing along +y into the box's side face.

use std::path::Path;

use loadshare_dynamics::{IkError, IkSettings, Model, ModelError, Placement, inverse_kinematics};
use nalgebra::{DVector, Matrix3, Vector3};
use thiserror::Error;

use crate::cell::{CellError, CellRobot, CooperativeCell};

/// Why a scenario could not be built.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// A URDF did not load (or a lock failed).
    #[error("robot model")]
    Model(#[from] ModelError),
    /// The bridge rejected a robot.
    #[error("cell")]
    Cell(#[from] CellError),
    /// No joint configuration reaches the grip pose.
    #[error("robot `{robot}`: no inverse-kinematics solution for the grip pose")]
    Unreachable {
        /// Robot name.
        robot: String,
        /// The last IK error.
        #[source]
        source: IkError,
    },
}

/// A cell holding a box, and the joint configuration (one per robot) at which every grip frame
/// is on the box.
#[derive(Debug, Clone)]
pub struct BoxCell {
    /// The robots (order: `ur5_a`, `ur5_b`, then `panda` if present).
    pub cell: CooperativeCell,
    /// Joint positions per robot (rad, model joint order) at the grasp.
    pub q: Vec<DVector<f64>>,
    /// Box centre (world, m): the object's reference point.
    pub centre: Vector3<f64>,
    /// Box dimensions along world x, y, z (m).
    pub dims: Vector3<f64>,
}

/// Rotation by `angle` (rad) about the world z axis.
pub fn rot_z(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Inertia (kg·m², about the centre, box axes) of a solid cuboid of mass `mass` (kg) and edge
/// lengths `dims` (m): `m/12 · diag(b² + c², a² + c², a² + b²)`.
pub fn cuboid_inertia(mass: f64, dims: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b, c) = (dims.x * dims.x, dims.y * dims.y, dims.z * dims.z);
    Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * (mass / 12.0)
}

/// Grip pose in the robot's base frame whose z axis is the base +x (horizontal, pointing away
/// from the base) and x axis the base +z, at `position` (base frame, m).
fn forward_grip(position: Vector3<f64>) -> Placement {
    Placement {
        // columns: tool x = +z, tool y = −y, tool z = +x (det +1).
        rotation: Matrix3::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0),
        translation: position,
    }
}

fn solve_ik(
    robot: &mut CellRobot,
    target: &Placement,
    seeds: &[Vec<f64>],
) -> Result<DVector<f64>, ScenarioError> {
    let settings = IkSettings {
        max_iterations: 2000,
        ..IkSettings::default()
    };
    let mut last = None;
    for seed in seeds {
        match inverse_kinematics(
            &robot.model,
            &mut robot.data,
            robot.grip_frame,
            target,
            seed,
            &settings,
        ) {
            Ok(q) => return Ok(q),
            Err(e) => last = Some(e),
        }
    }
    Err(ScenarioError::Unreachable {
        robot: robot.name.clone(),
        source: last.unwrap_or(IkError::InvalidSettings("no IK seed given")),
    })
}

/// Two UR5-class arms (`ur5_urdf`, grip frame `tool0`) with bases `separation` apart, holding a
/// box of edge lengths `(gap, depth, depth)` whose centre is at height `height` (module docs).
pub fn two_ur5_box(
    ur5_urdf: &Path,
    separation: f64,
    gap: f64,
    depth: f64,
    height: f64,
) -> Result<BoxCell, ScenarioError> {
    let model = Model::from_urdf_file(ur5_urdf, &Default::default())?;
    let base_a = Placement {
        rotation: Matrix3::identity(),
        translation: Vector3::new(-separation / 2.0, 0.0, 0.0),
    };
    let base_b = Placement {
        rotation: rot_z(std::f64::consts::PI),
        translation: Vector3::new(separation / 2.0, 0.0, 0.0),
    };
    let mut a = CellRobot::new("ur5_a", model.clone(), base_a, "tool0")?;
    let b = CellRobot::new("ur5_b", model, base_b, "tool0")?;
    let target_base = forward_grip(Vector3::new((separation - gap) / 2.0, 0.0, height));
    let h = std::f64::consts::FRAC_PI_2;
    let seeds = [
        vec![0.0, -h, h, 0.0, h, 0.0],
        vec![0.0, -1.0, 1.5, -0.5, h, 0.0],
        vec![0.3, -2.0, -1.5, 0.5, -h, 0.0],
        vec![0.0, -0.5, 0.5, 0.0, 0.0, 0.0],
    ];
    let q = solve_ik(&mut a, &target_base, &seeds)?;
    Ok(BoxCell {
        cell: CooperativeCell::new(vec![a, b]),
        q: vec![q.clone(), q],
        centre: Vector3::new(0.0, 0.0, height),
        dims: Vector3::new(gap, depth, depth),
    })
}

/// [`two_ur5_box`] plus a Panda (`panda_urdf`, fingers locked at 0, grip frame
/// `panda_hand_tcp`) with its base `panda_distance` from the box axis along −y, gripping the
/// box's −y face (module docs).
pub fn two_ur5_panda_box(
    ur5_urdf: &Path,
    panda_urdf: &Path,
    separation: f64,
    gap: f64,
    depth: f64,
    height: f64,
    panda_distance: f64,
) -> Result<BoxCell, ScenarioError> {
    let mut cell = two_ur5_box(ur5_urdf, separation, gap, depth, height)?;
    let panda = Model::from_urdf_file(panda_urdf, &Default::default())?
        .reduced_at_zero(&["panda_finger_joint1", "panda_finger_joint2"])?;
    let base = Placement {
        rotation: rot_z(std::f64::consts::FRAC_PI_2),
        translation: Vector3::new(0.0, -panda_distance, 0.0),
    };
    let mut p = CellRobot::new("panda", panda, base, "panda_hand_tcp")?;
    let target_base = forward_grip(Vector3::new(panda_distance - depth / 2.0, 0.0, height));
    let seeds = [
        vec![0.0, 0.5, 0.0, -2.0, 0.0, 2.5, -0.785],
        vec![0.0, 0.3, 0.0, -1.8, 0.0, 2.1, 0.785],
        vec![0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0],
        vec![0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785],
    ];
    let q = solve_ik(&mut p, &target_base, &seeds)?;
    cell.cell.robots.push(p);
    cell.q.push(q);
    Ok(cell)
}
