//! The two-UR5 lift-and-turn cell built in code (the shared fixture of the closed-loop and
//! report tests): two UR5-class arms facing each other across a 0.3 × 0.2 × 0.2 m, 3 kg box.
#![allow(dead_code)]

use loadshare::dynamics::{Model, Placement, urdf_rpy_to_rotation};
use loadshare::scenario::{OnInfeasible, RobotConfig, RunConfig, Waypoint};
use loadshare::solver::LoadMethod;
use loadshare::world::{Object, ObjectMass, ObjectShape};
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
    }
}

/// Two UR5-class arms facing each other across a 0.3 × 0.2 × 0.2 m, 3 kg box: lift 10 cm
/// and turn 0.3 rad about z in 1.5 s, hold 0.5 s.
pub fn two_ur5(duration: f64) -> RunConfig {
    let ur5 = Model::from_urdf_file(asset("ur5.urdf"), &Default::default()).unwrap();
    let left_grip = Placement {
        // tool x = object +z, tool y = object −y, tool z = object +x (into the box).
        rotation: Matrix3::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0),
        translation: Vector3::new(-0.15, 0.0, 0.0),
    };
    let right_grip = Placement {
        // tool x = object +z, tool y = object +y, tool z = object −x.
        rotation: Matrix3::new(0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0),
        translation: Vector3::new(0.15, 0.0, 0.0),
    };
    let seed = vec![0.0, -1.2, 1.5, -0.3, std::f64::consts::FRAC_PI_2, 0.0];
    let mut left = RobotConfig::new(
        "left",
        ur5.clone(),
        Placement {
            rotation: Matrix3::identity(),
            translation: Vector3::new(-0.6, 0.0, 0.0),
        },
        "tool0",
        left_grip,
    );
    left.q_seed = Some(seed.clone());
    let mut right = RobotConfig::new(
        "right",
        ur5,
        Placement {
            rotation: rz(std::f64::consts::PI),
            translation: Vector3::new(0.6, 0.0, 0.0),
        },
        "tool0",
        right_grip,
    );
    right.q_seed = Some(seed);
    RunConfig {
        name: "two_ur5_lift_turn".into(),
        dt: 1e-3,
        substeps: 1,
        duration,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        ground: Some(0.0),
        settle: 0.05,
        object: Object::new(
            ObjectShape::Box {
                size: Vector3::new(0.3, 0.2, 0.2),
            },
            ObjectMass::Mass(3.0),
        )
        .unwrap(),
        robots: vec![left, right],
        waypoints: vec![
            waypoint(0.0, [0.0, 0.0, 0.5], 0.0),
            waypoint(1.5, [0.0, 0.0, 0.6], 0.3),
            waypoint(2.0, [0.0, 0.0, 0.6], 0.3),
        ],
        method: LoadMethod::Exact,
        on_infeasible: OnInfeasible::Stop,
        contact_stiffness: None,
        torque_margin: 0.05,
    }
}
