//! Ready-made cells for the integration tests and the examples (test support, not library API:
//! include it with `#[path = "support/fixtures.rs"] mod fixtures;`, or
//! `#[path = "../tests/support/fixtures.rs"]` from an example): two UR5-class arms facing each
//! other across a box, optionally with a Panda gripping the box from the side.
//!
//! Each robot is described once, as a validated [`ArmSpec`] (built by an [`ArmBuilder`], whose
//! IK seed is the grasp configuration found here), and bridged into a [`CooperativeCell`] with
//! torque margin 0, so the solver sees the URDF bounds ±effort unscaled.
//!
//! # Geometry (world frame, z up, m)
//! * Robot `ur5_a`: base at `(−s/2, 0, 0)`, axes aligned with the world.
//! * Robot `ur5_b`: base at `(+s/2, 0, 0)`, rotated by π about z. Its base is therefore the image
//!   of `ur5_a`'s under the rotation `Rz(π)` about the world z axis, so the same joint vector `q`
//!   puts its tool at the `Rz(π)` image of `ur5_a`'s tool: the cell is symmetric under `Rz(π)`.
//! * The box (solid cuboid, dimensions `(gap, depth, depth)`) has its centre at `(0, 0, h)`, its
//!   frame aligned with the world. `ur5_a`'s `tool0` is at `(−gap/2, 0, h)` with its z axis
//!   along +x (pointing into the box), `ur5_b`'s at `(+gap/2, 0, h)` pointing along −x; both
//!   tool x axes along world +z. The joint vector comes from inverse kinematics
//!   (`loadshare_dynamics::inverse_kinematics`) to 1e-10.
//! * Optional `panda`: base at `(0, −p, 0)` rotated by +π/2 about z (its x axis along world +y),
//!   fingers locked at 0 (`ArmBuilder::lock`), `panda_hand_tcp` at `(0, −depth/2, h)` pointing
//!   along +y into the box's side face.
#![allow(dead_code)]

use std::path::Path;
use std::sync::Arc;

use loadshare::cell::{CellRobot, CooperativeCell};
use loadshare::dynamics::{
    Data, IkError, IkSettings, Model, ModelError, Placement, inverse_kinematics,
};
use loadshare::scenario::{ArmBuilder, ArmSpec, SpecError};
use nalgebra::{DVector, Matrix3, Vector3};
use thiserror::Error;

/// Why a fixture could not be built.
#[derive(Debug, Error)]
pub enum FixtureError {
    /// A URDF did not load.
    #[error("robot model")]
    Model(#[from] ModelError),
    /// An arm did not validate.
    #[error("arm spec")]
    Spec(#[from] SpecError),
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
    /// The arms, validated (order: `ur5_a`, `ur5_b`, then `panda` if present); each one's IK
    /// seed is its entry of [`BoxCell::q`].
    pub arms: Vec<ArmSpec>,
    /// The builders the arms came from (same order), to derive variants (other bounds,
    /// weights, base) with the builder's setters.
    pub builders: Vec<ArmBuilder>,
    /// The bridge of the arms, torque margin 0 (bounds ±effort).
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

/// Rotation of a grip whose z axis is the base +x (horizontal, pointing away from the base) and
/// x axis the base +z. Columns: tool x = +z, tool y = −y, tool z = +x (det +1).
fn forward_grip_rotation() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0)
}

/// The grasp configuration of `builder`'s arm: its grip frame at `grip_in_base` (*base ← grip*)
/// by damped IK from the first of `seeds` that converges; returns the builder seeded with it
/// and the validated arm.
fn grasp(
    builder: ArmBuilder,
    grip_in_base: &Placement,
    seeds: &[Vec<f64>],
) -> Result<(ArmBuilder, ArmSpec, DVector<f64>), FixtureError> {
    let arm = builder.clone().build()?;
    let mut data = Data::new(arm.model());
    let settings = IkSettings {
        max_iterations: 2000,
        ..IkSettings::default()
    };
    let mut last = None;
    for seed in seeds {
        match inverse_kinematics(
            arm.model(),
            &mut data,
            arm.grip_frame(),
            grip_in_base,
            seed,
            &settings,
        ) {
            Ok(q) => {
                let builder = builder.seed(q.as_slice().to_vec());
                let arm = builder.clone().build()?;
                return Ok((builder, arm, q));
            }
            Err(e) => last = Some(e),
        }
    }
    Err(FixtureError::Unreachable {
        robot: arm.name().to_string(),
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
) -> Result<BoxCell, FixtureError> {
    let model = Arc::new(Model::from_urdf_file(ur5_urdf, &Default::default())?);
    let turn = rot_z(std::f64::consts::PI);
    let a = ArmBuilder::new(
        "ur5_a",
        Arc::clone(&model),
        "tool0",
        Placement {
            rotation: forward_grip_rotation(),
            translation: Vector3::new(-gap / 2.0, 0.0, 0.0),
        },
    )
    .base(Placement {
        rotation: Matrix3::identity(),
        translation: Vector3::new(-separation / 2.0, 0.0, 0.0),
    });
    let b = ArmBuilder::new(
        "ur5_b",
        model,
        "tool0",
        Placement {
            rotation: turn * forward_grip_rotation(),
            translation: Vector3::new(gap / 2.0, 0.0, 0.0),
        },
    )
    .base(Placement {
        rotation: turn,
        translation: Vector3::new(separation / 2.0, 0.0, 0.0),
    });
    // Both grips in their own base frame (the same pose, by the Rz(π) symmetry).
    let grip_in_base = Placement {
        rotation: forward_grip_rotation(),
        translation: Vector3::new((separation - gap) / 2.0, 0.0, height),
    };
    let h = std::f64::consts::FRAC_PI_2;
    let seeds = [
        vec![0.0, -h, h, 0.0, h, 0.0],
        vec![0.0, -1.0, 1.5, -0.5, h, 0.0],
        vec![0.3, -2.0, -1.5, 0.5, -h, 0.0],
        vec![0.0, -0.5, 0.5, 0.0, 0.0, 0.0],
    ];
    let (a, arm_a, q) = grasp(a, &grip_in_base, &seeds)?;
    let b = b.seed(q.as_slice().to_vec());
    let arm_b = b.clone().build()?;
    let arms = vec![arm_a, arm_b];
    Ok(BoxCell {
        cell: bridge(&arms),
        arms,
        builders: vec![a, b],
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
) -> Result<BoxCell, FixtureError> {
    let mut cell = two_ur5_box(ur5_urdf, separation, gap, depth, height)?;
    let turn = rot_z(std::f64::consts::FRAC_PI_2);
    let p = ArmBuilder::new(
        "panda",
        Model::from_urdf_file(panda_urdf, &Default::default())?,
        "panda_hand_tcp",
        Placement {
            rotation: turn * forward_grip_rotation(),
            translation: Vector3::new(0.0, -depth / 2.0, 0.0),
        },
    )
    .lock("panda_finger_joint1", 0.0)
    .lock("panda_finger_joint2", 0.0)
    .base(Placement {
        rotation: turn,
        translation: Vector3::new(0.0, -panda_distance, 0.0),
    });
    let grip_in_base = Placement {
        rotation: forward_grip_rotation(),
        translation: Vector3::new(panda_distance - depth / 2.0, 0.0, height),
    };
    let seeds = [
        vec![0.0, 0.5, 0.0, -2.0, 0.0, 2.5, -0.785],
        vec![0.0, 0.3, 0.0, -1.8, 0.0, 2.1, 0.785],
        vec![0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0],
        vec![0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785],
    ];
    let (p, arm_p, q) = grasp(p, &grip_in_base, &seeds)?;
    cell.arms.push(arm_p);
    cell.builders.push(p);
    cell.q.push(q);
    cell.cell = bridge(&cell.arms);
    Ok(cell)
}

/// The cell of `arms` with torque margin 0 (the solver sees ±effort).
pub fn bridge(arms: &[ArmSpec]) -> CooperativeCell {
    CooperativeCell::from_robots(arms.iter().map(|a| CellRobot::new(a, 0.0)).collect())
}
