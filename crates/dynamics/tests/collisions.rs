//! Collision geometry: shapes and placements loaded from the URDF (checked against the numbers
//! written in the assets and against forward kinematics), carried through reduced models, and
//! the typed errors of bad geometry.

use loadshare_dynamics::{
    Collision, Data, Geometry, Model, ModelError, Placement, forward_kinematics, frame_placement,
};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::FRAC_PI_2;
use std::f64::consts::FRAC_PI_4;

fn asset_path(name: &str) -> String {
    format!("{}/../../assets/urdf/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn asset(name: &str) -> Model {
    Model::from_urdf_file(asset_path(name), &Default::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A URDF `<origin xyz rpy>` written out independently of the loader (nalgebra's
/// `from_euler_angles` is the same fixed-axis X-Y-Z convention, `R = Rz(y) Ry(p) Rx(r)`).
fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Placement {
    Placement {
        rotation: Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner(),
        translation: Vector3::from(xyz),
    }
}

/// World pose of a collision shape after `forward_kinematics`: `oM_joint · placement`.
fn world_pose(data: &Data, c: &Collision) -> Placement {
    match c.parent_joint {
        Some(i) => data.world_from_joint[i].compose(&c.placement),
        None => c.placement,
    }
}

fn distance(a: &Placement, b: &Placement) -> f64 {
    (a.rotation - b.rotation).norm() + (a.translation - b.translation).norm()
}

/// A few configurations inside the joint limits, away from 0 (a deterministic spread).
fn configurations(model: &Model) -> Vec<Vec<f64>> {
    (0..5)
        .map(|k| {
            model
                .joints
                .iter()
                .enumerate()
                .map(|(i, j)| {
                    let s = (1.3 * i as f64 + 0.7 * k as f64 + 0.4).sin();
                    let (lo, hi) = (j.limits.lower.max(-3.0), j.limits.upper.min(3.0));
                    lo + (hi - lo) * 0.5 * (1.0 + s)
                })
                .collect()
        })
        .collect()
}

/// Every `<collision>` of a link, as written in the URDF (origin, shape), for hand checks.
struct Written {
    link: &'static str,
    origin: Placement,
    geometry: Geometry,
}

fn cylinder(radius: f64, length: f64) -> Geometry {
    Geometry::Cylinder { radius, length }
}

fn boxed(x: f64, y: f64, z: f64) -> Geometry {
    Geometry::Box {
        size: Vector3::new(x, y, z),
    }
}

fn ur5_written() -> Vec<Written> {
    let o = |xyz, rpy| origin(xyz, rpy);
    vec![
        Written {
            link: "base_link",
            origin: o([0.0, 0.0, 0.0445], [0.0; 3]),
            geometry: cylinder(0.075, 0.089),
        },
        Written {
            link: "shoulder_link",
            origin: o([0.0; 3], [0.0; 3]),
            geometry: cylinder(0.06, 0.15),
        },
        Written {
            link: "upper_arm_link",
            origin: o([0.0, 0.0, 0.2125], [0.0; 3]),
            geometry: cylinder(0.06, 0.425),
        },
        Written {
            link: "forearm_link",
            origin: o([0.0, 0.0, 0.196125], [0.0; 3]),
            geometry: cylinder(0.05, 0.39225),
        },
        Written {
            link: "wrist_1_link",
            origin: o([0.0, 0.093, 0.0], [0.0; 3]),
            geometry: cylinder(0.045, 0.12),
        },
        Written {
            link: "wrist_2_link",
            origin: o([0.0, 0.0, 0.09465], [FRAC_PI_2, 0.0, 0.0]),
            geometry: cylinder(0.045, 0.12),
        },
        Written {
            link: "wrist_3_link",
            origin: o([0.0, 0.06505, 0.0], [FRAC_PI_2, 0.0, 0.0]),
            geometry: cylinder(0.0375, 0.0345),
        },
    ]
}

fn panda_written() -> Vec<Written> {
    let o = |xyz, rpy| origin(xyz, rpy);
    vec![
        Written {
            link: "panda_link0",
            origin: o([-0.03, 0.0, 0.07], [0.0; 3]),
            geometry: boxed(0.22, 0.16, 0.14),
        },
        Written {
            link: "panda_link1",
            origin: o([0.0, 0.0, -0.1], [0.0; 3]),
            geometry: cylinder(0.06, 0.2),
        },
        Written {
            link: "panda_link2",
            origin: o([0.0, -0.1, 0.0], [FRAC_PI_2, 0.0, 0.0]),
            geometry: cylinder(0.06, 0.2),
        },
        Written {
            link: "panda_link3",
            origin: o([0.0, 0.0, -0.06], [0.0; 3]),
            geometry: cylinder(0.06, 0.12),
        },
        Written {
            link: "panda_link4",
            origin: o([-0.04, 0.1, 0.0], [FRAC_PI_2, 0.0, 0.0]),
            geometry: cylinder(0.055, 0.2),
        },
        Written {
            link: "panda_link5",
            origin: o([0.0, 0.04, -0.13], [0.0; 3]),
            geometry: boxed(0.09, 0.12, 0.26),
        },
        Written {
            link: "panda_link6",
            origin: o([0.044, 0.0, 0.0], [0.0, FRAC_PI_2, 0.0]),
            geometry: cylinder(0.05, 0.12),
        },
        Written {
            link: "panda_link7",
            origin: o([0.0, 0.0, 0.05], [0.0; 3]),
            geometry: cylinder(0.045, 0.1),
        },
        Written {
            link: "panda_hand",
            origin: o([0.0, 0.0, 0.03], [0.0; 3]),
            geometry: boxed(0.05, 0.2, 0.06),
        },
        Written {
            link: "panda_leftfinger",
            origin: o([0.0, 0.01, 0.027], [0.0; 3]),
            geometry: boxed(0.02, 0.015, 0.054),
        },
        Written {
            link: "panda_rightfinger",
            origin: o([0.0, -0.01, 0.027], [0.0; 3]),
            geometry: boxed(0.02, 0.015, 0.054),
        },
    ]
}

/// The loaded collisions are the URDF's, in link traversal order, and each sits at its link
/// frame's world pose times the written `<origin>`, at every configuration tried.
fn check_against_urdf(model: &Model, written: &[Written]) {
    assert_eq!(model.collisions.len(), written.len());
    let mut data = Data::new(model);
    for q in configurations(model) {
        forward_kinematics(model, &mut data, &q).unwrap();
        for (c, w) in model.collisions.iter().zip(written) {
            assert_eq!(c.link, w.link);
            assert_eq!(c.name, None, "the assets name no <collision>");
            // Exact: the loader copies the parsed numbers.
            assert_eq!(c.geometry, w.geometry, "{}", c.link);
            let link_frame = frame_placement(model, &data, model.find_frame(w.link).unwrap())
                .unwrap()
                .compose(&w.origin);
            // 1e-12: a few compositions of unit-scale rotations and sub-metre translations
            // (rounding ~1e-16 each); a wrong origin or carrier is off by ≥ 1e-3.
            let d = distance(&world_pose(&data, c), &link_frame);
            assert!(d < 1e-12, "{} at q = {q:?}: {d}", c.link);
        }
    }
}

#[test]
fn ur5_collisions_are_the_urdf_ones() {
    let m = asset("ur5.urdf");
    check_against_urdf(&m, &ur5_written());
    // The base is welded to the world; each other link is carried by its own joint.
    let carriers: Vec<_> = m.collisions.iter().map(|c| c.parent_joint).collect();
    assert_eq!(
        carriers,
        [None, Some(0), Some(1), Some(2), Some(3), Some(4), Some(5)]
    );
}

#[test]
fn ur5_upper_arm_at_zero_by_hand() {
    // At q = 0: shoulder_pan at z = 0.089159, shoulder_lift 0.13585 along y and turned
    // +pi/2 about y, so the collision origin (0, 0, 0.2125) in the upper arm frame is
    // 0.2125 along world +x, and the cylinder axis (shape z) is world +x.
    let m = asset("ur5.urdf");
    let mut data = Data::new(&m);
    forward_kinematics(&m, &mut data, &[0.0; 6]).unwrap();
    let c = &m.collisions[2];
    assert_eq!(c.link, "upper_arm_link");
    let pose = world_pose(&data, c);
    // 1e-12: one rotation by pi/2 (cos(pi/2) ≈ 6e-17) and two additions.
    assert!((pose.translation - Vector3::new(0.2125, 0.13585, 0.089159)).norm() < 1e-12);
    assert!((pose.rotation * Vector3::z() - Vector3::x()).norm() < 1e-12);
    // The base cylinder is in the world frame, 0.0445 m up.
    assert_eq!(
        m.collisions[0].placement.translation,
        Vector3::new(0.0, 0.0, 0.0445)
    );
}

#[test]
fn panda_collisions_are_the_urdf_ones() {
    let m = asset("panda.urdf");
    check_against_urdf(&m, &panda_written());
    let carriers: Vec<_> = m.collisions.iter().map(|c| c.parent_joint).collect();
    // link0 welded to the world, links 1..7 on joints 0..6, the hand (behind two fixed
    // joints) on joint 6, the fingers on joints 7 and 8.
    assert_eq!(
        carriers,
        [
            None,
            Some(0),
            Some(1),
            Some(2),
            Some(3),
            Some(4),
            Some(5),
            Some(6),
            Some(6),
            Some(7),
            Some(8)
        ]
    );
}

#[test]
fn panda_hand_placement_folds_the_fixed_joints() {
    // panda_joint8 (z 0.107) then panda_hand_joint (yaw -pi/4), then the collision origin
    // (z 0.03): in joint 7's frame the box is 0.137 m along z, turned -pi/4 about z.
    let m = asset("panda.urdf");
    let hand = &m.collisions[8];
    assert_eq!(
        (hand.link.as_str(), hand.parent_joint),
        ("panda_hand", Some(6))
    );
    let (s, c) = (-FRAC_PI_4).sin_cos();
    let rz = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
    // 1e-15: two compositions with the identity and one rotation of (0, 0, z).
    assert!((hand.placement.translation - Vector3::new(0.0, 0.0, 0.137)).norm() < 1e-15);
    assert!((hand.placement.rotation - rz).norm() < 1e-15);
}

#[test]
fn every_asset_keeps_every_collision() {
    for name in [
        "ur5.urdf",
        "panda.urdf",
        "planar_3r.urdf",
        "dual_arm_torso.urdf",
    ] {
        let text = std::fs::read_to_string(asset_path(name)).unwrap();
        let m = asset(name);
        assert_eq!(
            m.collisions.len(),
            text.matches("<collision>").count(),
            "{name}"
        );
        assert!(!m.collisions.is_empty(), "{name}");
        // Links in traversal order: the collisions' links appear in `Model::links` order.
        let order: Vec<usize> = m
            .collisions
            .iter()
            .map(|c| m.links.iter().position(|l| l.name == c.link).unwrap())
            .collect();
        assert!(order.windows(2).all(|w| w[0] <= w[1]), "{name}: {order:?}");
    }
}

#[test]
fn reduced_panda_keeps_every_collision_in_place() {
    let full = asset("panda.urdf");
    let fingers = ["panda_finger_joint1", "panda_finger_joint2"];
    for (reduced, lock) in [
        (full.reduced_at_zero(&fingers).unwrap(), [0.0, 0.0]),
        (
            full.reduced(&[(fingers[0], 0.03), (fingers[1], 0.01)])
                .unwrap(),
            [0.03, 0.01],
        ),
    ] {
        assert_eq!(reduced.nv(), 7);
        assert_eq!(reduced.collisions.len(), full.collisions.len());
        // The fingers' shapes now hang from joint 7 (index 6); the others keep their joint.
        let carriers: Vec<_> = reduced.collisions.iter().map(|c| c.parent_joint).collect();
        assert_eq!(
            carriers,
            [
                None,
                Some(0),
                Some(1),
                Some(2),
                Some(3),
                Some(4),
                Some(5),
                Some(6),
                Some(6),
                Some(6),
                Some(6)
            ]
        );
        let mut data_full = Data::new(&full);
        let mut data_reduced = Data::new(&reduced);
        for q in configurations(&reduced) {
            let mut q_full = q.clone();
            q_full.extend(lock);
            forward_kinematics(&full, &mut data_full, &q_full).unwrap();
            forward_kinematics(&reduced, &mut data_reduced, &q).unwrap();
            for (a, b) in full.collisions.iter().zip(&reduced.collisions) {
                assert_eq!(
                    (&a.link, &a.name, &a.geometry),
                    (&b.link, &b.name, &b.geometry)
                );
                // 1e-12: the same products regrouped (X_lock folded into the placement);
                // a finger displaced by its lock value would be off by ≥ 0.01 m.
                let d = distance(&world_pose(&data_full, a), &world_pose(&data_reduced, b));
                assert!(d < 1e-12, "{} lock {lock:?} q {q:?}: {d}", a.link);
            }
        }
    }
}

// ---------------------------------------------------------------- bad geometry, meshes

/// Two links `a` → `b` (continuous joint `j`), `b` with the given `<collision>` body.
fn with_collision(collision: &str) -> String {
    format!(
        r#"<robot name="r"><link name="a"/><link name="b"><collision>{collision}</collision></link>
           <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#
    )
}

fn err(urdf: &str) -> ModelError {
    match Model::from_urdf_str(urdf, &Default::default()) {
        Ok(m) => panic!("expected an error, loaded {:?}", m.collisions),
        Err(e) => e,
    }
}

#[test]
fn non_positive_dimensions_are_typed_errors_naming_the_link() {
    for (shape, attribute) in [
        (r#"<cylinder radius="-0.1" length="1"/>"#, "radius"),
        (r#"<cylinder radius="0.1" length="0"/>"#, "length"),
        (r#"<sphere radius="-1e-9"/>"#, "radius"),
        (r#"<box size="1 -0.0 1"/>"#, "size"),
    ] {
        let urdf = with_collision(&format!("<geometry>{shape}</geometry>"));
        match err(&urdf) {
            ModelError::NonPositiveDimension {
                link, attribute: a, ..
            } => assert_eq!((link.as_str(), a), ("b", attribute), "{shape}"),
            e => panic!("{shape}: {e}"),
        }
    }
    // ... and so does the message.
    let e = err(&with_collision(
        r#"<geometry><sphere radius="0"/></geometry>"#,
    ));
    assert!(e.to_string().contains("link \"b\""), "{e}");
}

#[test]
fn non_finite_dimensions_are_invalid_numbers_naming_the_link() {
    for (shape, attribute) in [
        (r#"<box size="1 NaN 1"/>"#, "size"),
        (r#"<cylinder radius="inf" length="1"/>"#, "radius"),
        (r#"<box size="1 1"/>"#, "size"),
    ] {
        let urdf = with_collision(&format!("<geometry>{shape}</geometry>"));
        match err(&urdf) {
            ModelError::InvalidNumber {
                element,
                attribute: a,
                ..
            } => {
                assert!(element.starts_with("link \"b\" <collision>"), "{element}");
                assert_eq!(a, attribute);
            }
            e => panic!("{shape}: {e}"),
        }
    }
}

#[test]
fn missing_geometry_is_a_typed_error_naming_the_link() {
    for (body, what) in [
        ("", "<geometry>"),
        ("<geometry/>", "shape"),
        (r#"<geometry><cylinder radius="1"/></geometry>"#, "length"),
        ("<geometry><mesh/></geometry>", "filename"),
    ] {
        match err(&with_collision(body)) {
            ModelError::Missing { element, what: w } => {
                assert!(element.starts_with("link \"b\" <collision>"), "{element}");
                assert!(w.contains(what), "{body}: {w}");
            }
            e => panic!("{body}: {e}"),
        }
    }
}

#[test]
fn unsupported_shapes_are_skipped_with_a_diagnostic() {
    let urdf = with_collision(r#"<geometry><capsule radius="0.1" length="1"/></geometry>"#);
    let m = Model::from_urdf_str(&urdf, &Default::default()).unwrap();
    assert!(m.collisions.is_empty());
    assert!(
        m.diagnostics
            .iter()
            .any(|d| d.element == "b" && d.message.contains("capsule"))
    );
}

#[test]
fn first_shape_origin_and_name_are_read() {
    let urdf = with_collision(
        r#"<origin xyz="1 2 3"/><geometry><sphere radius="0.5"/><box size="1 1 1"/></geometry>"#,
    )
    .replace("<collision>", r#"<collision name="bumper">"#);
    let m = Model::from_urdf_str(&urdf, &Default::default()).unwrap();
    assert_eq!(m.collisions.len(), 1);
    let c = &m.collisions[0];
    assert_eq!(c.name.as_deref(), Some("bumper"));
    assert_eq!(c.geometry, Geometry::Sphere { radius: 0.5 });
    assert_eq!(
        (c.parent_joint, c.placement.translation),
        (Some(0), Vector3::new(1.0, 2.0, 3.0))
    );
    assert!(
        m.diagnostics
            .iter()
            .any(|d| d.message.contains("only the first"))
    );
}

#[test]
fn unresolvable_mesh_loads_unresolved_with_the_diagnostic() {
    let urdf = with_collision(
        r#"<geometry><mesh filename="package://arm/meshes/b.stl" scale="0.001 0.001 0.001"/></geometry>"#,
    );
    let m = Model::from_urdf_str(&urdf, &Default::default()).unwrap();
    assert_eq!(
        m.collisions[0].geometry,
        Geometry::Mesh {
            filename: "package://arm/meshes/b.stl".into(),
            scale: Vector3::repeat(0.001),
            resolved: None,
        }
    );
    let diags: Vec<_> = m
        .diagnostics
        .iter()
        .filter(|d| d.message.contains("mesh"))
        .collect();
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0].element, "b");
    assert!(diags[0].message.contains("package://"));
    // Without scale: 1 1 1.
    let urdf = with_collision(r#"<geometry><mesh filename="meshes/b.stl"/></geometry>"#);
    let m = Model::from_urdf_str(&urdf, &Default::default()).unwrap();
    assert!(matches!(&m.collisions[0].geometry,
        Geometry::Mesh { scale, resolved: None, .. } if *scale == Vector3::repeat(1.0)));
}

#[test]
fn mesh_found_on_disk_is_resolved() {
    let dir = std::env::temp_dir().join(format!("loadshare-collision-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(dir.join("meshes/b.stl"), b"solid x\nendsolid x\n").unwrap();
    let urdf = with_collision(r#"<geometry><mesh filename="meshes/b.stl"/></geometry>"#);
    std::fs::write(dir.join("r.urdf"), &urdf).unwrap();
    let m = Model::from_urdf_file(dir.join("r.urdf"), &Default::default());
    std::fs::remove_dir_all(&dir).unwrap();
    let m = m.unwrap();
    assert!(matches!(&m.collisions[0].geometry,
        Geometry::Mesh { resolved: Some(p), .. } if *p == dir.join("meshes/b.stl")));
    assert!(m.diagnostics.iter().all(|d| !d.message.contains("mesh")));
}

#[test]
fn package_mesh_collisions_of_a_published_urdf_load() {
    // example-robot-data's Panda: mesh collisions for links 0..7 and the hand (package://,
    // unresolved), four boxes per finger.
    let path = format!(
        "{}/tests/fixtures/panda_erd.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let m = Model::from_urdf_file(&path, &Default::default()).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(m.collisions.len(), text.matches("<collision>").count());
    let meshes = m
        .collisions
        .iter()
        .filter(|c| matches!(c.geometry, Geometry::Mesh { resolved: None, .. }))
        .count();
    let boxes = m
        .collisions
        .iter()
        .filter(|c| matches!(c.geometry, Geometry::Box { .. }))
        .count();
    assert_eq!((meshes, boxes), (9, 8));
}
