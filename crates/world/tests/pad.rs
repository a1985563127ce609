//! Friction pads (issue #16): a free box held between two pads by squeezing alone, in Rapier,
//! with the contact model of `ContactSettings::FRICTION_GRASP`, and the pads' contact wrenches
//! read back from the contact manifolds.
//!
//! The rig: two 1-DoF pushers (a prismatic joint along the world x axis, a 1 kg rod) face each
//! other across a 2 kg box (0.3 × 0.2 × 0.2 m, no ground); each carries a pad (8 × 8 cm) whose
//! face touches the box's ±x face at t = 0; a constant joint force `N` pushes each pad into the
//! box. With friction μ the box hangs still when `2 μ N ≥ m g` and slides down otherwise.

use std::sync::Arc;

use loadshare_dynamics::{Geometry, Model, Placement, urdf_rpy_to_rotation};
use loadshare_world::{
    ContactSettings, Object, ObjectMass, PadSpec, RobotSpec, World, WorldBuilder, WorldSettings,
};
use nalgebra::Vector3;

const PUSHER: &str = r#"<robot name="pusher">
  <link name="base"/>
  <link name="rod"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="rod"/>
    <axis xyz="1 0 0"/><limit lower="-0.1" upper="0.1" effort="1000" velocity="10"/></joint>
  <link name="pad"/>
  <joint name="pad_joint" type="fixed"><parent link="rod"/><child link="pad"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/></joint>
</robot>"#;

const MASS: f64 = 2.0;
const MU: f64 = 0.5;
const G: f64 = 9.81;
const HALF_X: f64 = 0.15;
/// One substep: the friction reading (the last substep's tangent impulse) is then the step's.
const SUBSTEPS: usize = 1;

struct Rig {
    world: World,
    pads: [loadshare_world::PadHandle; 2],
    robots: [loadshare_world::RobotHandle; 2],
}

/// The rig with each pusher pressing `squeeze` (N).
fn rig(squeeze: f64) -> Rig {
    rig_with(squeeze, ContactSettings::FRICTION_GRASP)
}

/// The rig with contact model `contacts` and one iteration of Rapier's relax pass (what
/// `ContactSettings::FRICTION_GRASP` asks for).
fn rig_with(squeeze: f64, contacts: ContactSettings) -> Rig {
    let model = Arc::new(Model::from_urdf_str(PUSHER, &Default::default()).unwrap());
    let pad_frame = model.frame_id("pad").unwrap();
    let settings = WorldSettings {
        ground: None,
        substeps: SUBSTEPS,
        pgs_iterations: 1,
        stabilization_iterations: 1,
        contacts,
        arm_dynamics_estimate: false,
        ..WorldSettings::default()
    };
    let object = Object::new(
        Geometry::Box {
            size: Vector3::new(2.0 * HALF_X, 0.2, 0.2),
        },
        ObjectMass::Mass(MASS),
    )
    .unwrap();
    let centre = Placement {
        rotation: nalgebra::Matrix3::identity(),
        translation: Vector3::new(0.0, 0.0, 0.5),
    };
    let mut b = WorldBuilder::new(settings, object, centre);
    let mut robots = Vec::new();
    let mut pads = Vec::new();
    for (side, yaw) in [(-1.0, 0.0), (1.0, std::f64::consts::PI)] {
        // Each base faces the box: its x axis (the slide) points at it.
        let base = Placement {
            rotation: urdf_rpy_to_rotation([0.0, 0.0, yaw]),
            translation: Vector3::new(side * HALF_X, 0.0, 0.5),
        };
        let robot = b.robot(RobotSpec {
            name: format!("pusher_{}", if side < 0.0 { "left" } else { "right" }),
            model: Arc::clone(&model),
            base,
            q0: vec![0.0],
        });
        // The pad frame in the object frame: on the ±x face, z into the box.
        let grip_in_object = Placement {
            rotation: urdf_rpy_to_rotation([0.0, 0.0, yaw])
                * urdf_rpy_to_rotation([0.0, std::f64::consts::FRAC_PI_2, 0.0]),
            translation: Vector3::new(side * HALF_X, 0.0, 0.0),
        };
        pads.push(b.pad(PadSpec {
            robot,
            frame: pad_frame,
            grip_in_object,
            half_size: [0.04, 0.04],
            thickness: 0.01,
            friction: MU,
        }));
        robots.push(robot);
    }
    let mut world = b.build().unwrap();
    for &r in &robots {
        world.set_torques(r, &[squeeze]).unwrap();
        world.set_servo(r, &[0.0], &[0.0], &[0.0], &[0.0]).unwrap();
    }
    Rig {
        world,
        pads: [pads[0], pads[1]],
        robots: [robots[0], robots[1]],
    }
}

/// Runs `steps` steps at a constant squeeze; the box's drop (m).
fn hold(rig: &mut Rig, steps: usize, squeeze: f64) -> f64 {
    let z0 = rig.world.object_state().position.z;
    for _ in 0..steps {
        for &r in &rig.robots {
            rig.world.set_torques(r, &[squeeze]).unwrap();
        }
        rig.world.step().unwrap();
    }
    z0 - rig.world.object_state().position.z
}

/// Twice the minimum squeeze holds the box: it does not slide (slip and drop ≤ 0.1 mm over
/// 0.5 s), each pad's measured normal force is the squeeze and its friction carries half the
/// weight, and the force each pad applies on the object points into it and up.
#[test]
fn a_squeeze_above_the_minimum_holds_the_box_by_friction() {
    let n_min = MASS * G / (2.0 * MU);
    let squeeze = 2.0 * n_min;
    let mut rig = rig(squeeze);
    let drop = hold(&mut rig, 500, squeeze);
    // Measured ~0.01 mm (the contact softness settling); the POC's bound, 0.1 mm, is 5 × its
    // worst slip.
    assert!(drop.abs() < 1e-4, "the box dropped {drop} m");
    for (k, &p) in rig.pads.iter().enumerate() {
        let m = *rig.world.pad(p);
        eprintln!("pad {k}: {m:?}");
        assert!(m.points > 0, "pad {k} lost contact");
        // Static: the pad transmits the joint force (1 %: the pusher's own rod is massless
        // along x in equilibrium; what is left is the softness's settling).
        assert!(
            (m.normal_force - squeeze).abs() < 0.01 * squeeze,
            "pad {k}: normal force {} for a squeeze of {squeeze}",
            m.normal_force
        );
        // Friction lifts the box; inside the cone with room to spare (each pad's share of the
        // weight is statically indeterminate: a vertical shear between the pads is an
        // internal force, so only the sum is fixed, below).
        assert!(m.wrench[2] > 0.0, "pad {k}: vertical force {}", m.wrench[2]);
        // Measured 0.70 on the pad that carries more (the split is the solver's choice,
        // `a_held_box_does_not_creep`); 0.5 each for an even split.
        let ratio = m.tangential_force / (MU * m.normal_force);
        assert!(ratio < 0.75, "pad {k}: friction ratio {ratio}");
        // Pressing into the box: the left pad pushes +x, the right −x.
        let sign = if k == 0 { 1.0 } else { -1.0 };
        assert!(
            sign * m.wrench[0] > 0.99 * squeeze,
            "pad {k}: {:?}",
            m.wrench
        );
        // The centre of pressure is inside the pad (half-size 4 cm). Where inside is the
        // solver's choice here, like the split of the weight (`a_held_box_does_not_creep`):
        // measured 1.5 cm off the centre with friction in both of Rapier's passes, 0.3 cm with
        // friction in the relax pass only.
        assert!(m.centre_of_pressure.norm() < 0.03, "pad {k}: {:?}", m);
        assert!(m.slip < 1e-4, "pad {k}: slip {} m", m.slip);
    }
    // Together the pads carry the weight (1 %: the box is at rest, up to the contact
    // softness's settling).
    let lift: f64 = rig.pads.iter().map(|&p| rig.world.pad(p).wrench[2]).sum();
    assert!(
        (lift - MASS * G).abs() < 0.01 * MASS * G,
        "the pads lift {lift} N"
    );
    // No unplanned contact: pad–object contacts are the grasp.
    assert!(
        rig.world.contacts().is_empty(),
        "{:?}",
        rig.world.contacts()
    );
}

/// Half the minimum squeeze cannot hold the box: it slides down between the pads (more than
/// 5 mm in 60 ms: with friction μ N per pad it falls at g / 2, 8.8 mm), and the measured
/// friction is the sliding friction μ N.
#[test]
fn without_enough_squeeze_the_box_slides() {
    let n_min = MASS * G / (2.0 * MU);
    let squeeze = 0.5 * n_min;
    let mut rig = rig(squeeze);
    let drop = hold(&mut rig, 60, squeeze);
    assert!(drop > 5e-3, "the box dropped only {drop} m");
    // Not free fall (17.7 mm in 60 ms): friction brakes it.
    assert!(drop < 0.015, "the box fell freely: {drop} m");
    for (k, &p) in rig.pads.iter().enumerate() {
        let m = *rig.world.pad(p);
        eprintln!("sliding pad {k}: {m:?}");
        let ratio = m.tangential_force / (MU * m.normal_force);
        // Sliding: the friction is at the cone (5 %: the solver's cone projection).
        assert!(
            (ratio - 1.0).abs() < 0.05,
            "pad {k}: friction ratio {ratio}"
        );
        assert!(m.slip > 5e-3, "pad {k}: slip {} m", m.slip);
    }
}

/// The contact softness is what keeps a pad on the box's surface: with Rapier's default (30 Hz,
/// made for games) the squeezed pads sink millimetres into the box (the experiment of issue #16
/// saw 6–16 mm under a turning load), with `FRICTION_GRASP`'s 300 Hz, ζ = 1 they stay within
/// microns. Measured on this static hold: 4.5 µm against 0.41 mm.
#[test]
fn the_friction_grasp_contact_model_keeps_the_pads_on_the_surface() {
    let squeeze = 2.0 * MASS * G / (2.0 * MU);
    let mut sink = Vec::new();
    for contacts in [ContactSettings::FRICTION_GRASP, ContactSettings::RAPIER] {
        let mut rig = rig_with(squeeze, contacts);
        hold(&mut rig, 300, squeeze);
        // Each pusher's travel past the face it started on: the pad's penetration.
        let travel = rig
            .robots
            .iter()
            .map(|&r| rig.world.joint_positions(r)[0])
            .fold(0.0_f64, f64::max);
        sink.push(travel);
    }
    eprintln!(
        "pad travel into the box: friction grasp {} m, Rapier's default {} m",
        sink[0], sink[1]
    );
    // Bounds at about 3× / a third of the measured figures.
    assert!(
        sink[0] < 1.5e-5,
        "FRICTION_GRASP: the pads sank {} m",
        sink[0]
    );
    assert!(
        sink[1] > 1.5e-4,
        "Rapier's default: the pads sank only {} m",
        sink[1]
    );
}

/// A held box does not creep. Nothing opposes a slow slide of a friction grasp but friction
/// itself, so a solver that lets the pads move over the object a little every step would show
/// it as a drop that goes on. With `FRICTION_GRASP` the box settles in the first 0.5 s (the
/// contact softness, about 6 µm measured) and then moves by less than 1 nm in 1.5 s more
/// (measured: 0). This rig holds still with friction in Rapier's relax pass only as well; what
/// friction in both passes changes shows on an arm carry, whose joints move the pads
/// (`ContactSettings::friction_in_bias_pass`, `docs/measurements/issue-12/pads_stop24.md`).
///
/// How the free rig splits the weight between its pads is the solver's choice: a vertical shear
/// between the pads is an internal force, and this rig's pads cannot choose it (each is fixed in
/// rotation, moved only by its joint's squeeze). Measured 0.70 / 0.30 with the centre of pressure
/// 1.5 cm off the pad centre; an arm's pad has the shear its joints apply.
#[test]
fn a_held_box_does_not_creep() {
    let squeeze = 2.0 * MASS * G / (2.0 * MU);
    let mut rig = rig(squeeze);
    let settle = hold(&mut rig, 500, squeeze);
    let creep = hold(&mut rig, 1500, squeeze);
    let lifts: Vec<f64> = rig
        .pads
        .iter()
        .map(|&p| rig.world.pad(p).wrench[2])
        .collect();
    eprintln!("settled {settle} m, then {creep} m in 1.5 s; lifts {lifts:?} N");
    // 2 × the 6 µm measured: the softness's settling under the 2 kg box.
    assert!(settle.abs() < 1.2e-5, "the box settled {settle} m");
    // 1 nm: measured 0 (the box is at rest to the bit once settled).
    assert!(creep.abs() < 1e-9, "the box crept {creep} m after settling");
    // The split is free, the sum is not (1 %, as above).
    assert!(
        (lifts[0] + lifts[1] - MASS * G).abs() < 0.01 * MASS * G,
        "{lifts:?}"
    );
}
