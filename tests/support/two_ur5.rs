//! The two-UR5 lift-and-turn cell built in code (the shared fixture of the closed-loop and
//! report tests): two UR5-class arms facing each other across a 0.3 × 0.2 × 0.2 m, 3 kg box.
#![allow(dead_code)]

use std::sync::Arc;

use loadshare::dynamics::Geometry;
use loadshare::dynamics::{Model, Placement, urdf_rpy_to_rotation};
use loadshare::scenario::{ArmBuilder, CellBuilder, CellSpec, Waypoint};
use loadshare::world::ObjectMass;
use nalgebra::{Matrix3, Vector3};

pub fn asset(name: &str) -> String {
    format!("{}/assets/urdf/{name}", env!("CARGO_MANIFEST_DIR"))
}

pub fn rz(a: f64) -> Matrix3<f64> {
    urdf_rpy_to_rotation([0.0, 0.0, a])
}

pub fn waypoint(t: f64, xyz: [f64; 3], yaw: f64) -> Waypoint {
    Waypoint {
        t,
        position: Vector3::from(xyz),
        rotation: rz(yaw),
        pivot: None,
    }
}

/// The left UR5 of the two-UR5 cell: base at (−0.6, 0, 0), gripping the box's −x face.
pub fn left_arm() -> ArmBuilder {
    let ur5 = Arc::new(Model::from_urdf_file(asset("ur5.urdf"), &Default::default()).unwrap());
    let grip = Placement {
        // tool x = object +z, tool y = object −y, tool z = object +x (into the box).
        rotation: Matrix3::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0),
        translation: Vector3::new(-0.15, 0.0, 0.0),
    };
    ArmBuilder::new("left", ur5, "tool0", grip)
        .base(Placement {
            rotation: Matrix3::identity(),
            translation: Vector3::new(-0.6, 0.0, 0.0),
        })
        .seed(ur5_seed())
}

/// [`left_arm`] under another name (same base, grip and seed).
pub fn left_arm_named(name: &str) -> ArmBuilder {
    let ur5 = Arc::new(Model::from_urdf_file(asset("ur5.urdf"), &Default::default()).unwrap());
    let left = left_arm().build().unwrap();
    ArmBuilder::new(name, ur5, "tool0", *left.grip_in_object())
        .base(*left.base())
        .seed(ur5_seed())
}

/// The right UR5: base at (0.6, 0, 0) turned by π about z, gripping the box's +x face.
pub fn right_arm() -> ArmBuilder {
    let ur5 = Arc::new(Model::from_urdf_file(asset("ur5.urdf"), &Default::default()).unwrap());
    let grip = Placement {
        // tool x = object +z, tool y = object +y, tool z = object −x.
        rotation: Matrix3::new(0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0),
        translation: Vector3::new(0.15, 0.0, 0.0),
    };
    ArmBuilder::new("right", ur5, "tool0", grip)
        .base(Placement {
            rotation: rz(std::f64::consts::PI),
            translation: Vector3::new(0.6, 0.0, 0.0),
        })
        .seed(ur5_seed())
}

/// The elbow-up IK seed of both UR5s.
pub fn ur5_seed() -> Vec<f64> {
    vec![0.0, -1.2, 1.5, -0.3, std::f64::consts::FRAC_PI_2, 0.0]
}

/// The two-UR5 cell's box (0.3 × 0.2 × 0.2 m, `mass` kg) and duration, without arms or
/// waypoints.
pub fn box_cell(duration: f64, mass: f64) -> CellBuilder {
    CellBuilder::new(
        "two_ur5_lift_turn",
        Geometry::Box {
            size: Vector3::new(0.3, 0.2, 0.2),
        },
        ObjectMass::Mass(mass),
    )
    .duration(duration)
}

/// The lift and turn with the box's start offset by `offset` (m): lift 10 cm and turn 0.3
/// rad about z in 1.5 s, hold 0.5 s.
pub fn lift_and_turn(b: CellBuilder, offset: [f64; 3]) -> CellBuilder {
    let at = |z: f64| [offset[0], offset[1], offset[2] + z];
    b.waypoint(waypoint(0.0, at(0.5), 0.0))
        .waypoint(waypoint(1.5, at(0.6), 0.3))
        .waypoint(waypoint(2.0, at(0.6), 0.3))
}

/// Two UR5-class arms facing each other across a 0.3 × 0.2 × 0.2 m, 3 kg box: lift 10 cm
/// and turn 0.3 rad about z in 1.5 s, hold 0.5 s. Every other setting at its default (settle
/// 0.05 s, 5 % torque margin, exact method, stop when infeasible).
pub fn two_ur5_builder(duration: f64) -> CellBuilder {
    lift_and_turn(box_cell(duration, 3.0), [0.0; 3])
        .arm(left_arm())
        .arm(right_arm())
}

/// [`two_ur5_builder`], built.
pub fn two_ur5(duration: f64) -> CellSpec {
    two_ur5_builder(duration).build().unwrap()
}
