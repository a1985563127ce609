//! Reduced models (locked joints): agreement with Pinocchio's `buildReducedModel`, and
//! properties checked with an independent forward kinematics written here.

#[path = "fixtures/reference.rs"]
mod reference;

use loadshare_dynamics::{Axis, FrameKind, Inertia, JointType, Model, ModelError, Placement};
use nalgebra::{Matrix3, Matrix6, Rotation3, Unit, Vector3};
use proptest::prelude::*;
use reference::{case, compare_model, fixture};
use serde_json::Value;

fn load(name: &str) -> Model {
    Model::from_urdf_file(fixture(name), &Default::default()).unwrap()
}

fn locks(c: &Value) -> Vec<(String, f64)> {
    c["lock"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| (l[0].as_str().unwrap().to_string(), l[1].as_f64().unwrap()))
        .collect()
}

#[test]
fn reduced_models_match_pinocchio() {
    let r = reference::reference();
    for (name, urdf) in [
        ("tree_reduced", "tree.urdf"),
        ("panda_fingers_locked", "panda_erd.urdf"),
        ("panda_fingers_and_joint4_locked", "panda_erd.urdf"),
        ("asset_panda_arm7", "../../../../assets/urdf/panda.urdf"),
    ] {
        let c = case(&r, name);
        let l = locks(c);
        let l: Vec<(&str, f64)> = l.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let m = load(urdf).reduced(&l).unwrap();
        compare_model(&m, c);
    }
}

#[test]
fn locking_nothing_is_the_identity() {
    let m = load("tree.urdf");
    assert_eq!(m.reduced(&[]).unwrap(), m);
}

#[test]
fn locking_everything_welds_all_mass_to_the_world() {
    let m = load("tree.urdf");
    let names: Vec<&str> = m.joint_names().collect();
    let r = m.reduced_at_zero(&names).unwrap();
    assert_eq!(r.nv(), 0);
    assert!((r.universe_inertia.mass - m.total_mass()).abs() < 1e-12);
    assert!(r.frames.iter().all(|f| f.parent_joint.is_none()));
    assert_eq!(r.frames.len(), m.frames.len());
    assert!(r.frames.iter().all(|f| f.kind != FrameKind::Joint));
}

#[test]
fn reduced_at_zero_clamps_into_limits() {
    let m = load("panda_erd.urdf");
    let r = m
        .reduced_at_zero(&["panda_joint4", "panda_finger_joint1"])
        .unwrap();
    // panda_joint4's range is [-3.0718, -0.0698]: 0 clamps to -0.0698
    let direct = m
        .reduced(&[("panda_joint4", -0.0698), ("panda_finger_joint1", 0.0)])
        .unwrap();
    assert_eq!(r, direct);
    assert!(r.diagnostics.iter().any(|d| d.element == "panda_joint4"));
    let names: Vec<&str> = r.joint_names().collect();
    assert_eq!(
        names,
        [
            "panda_joint1",
            "panda_joint2",
            "panda_joint3",
            "panda_joint5",
            "panda_joint6",
            "panda_joint7",
            "panda_finger_joint2"
        ]
    );
    assert_eq!(r.subtree_end, [7, 7, 7, 7, 7, 7, 7]);
    assert_eq!(r.joints[3].parent, Some(2));
}

#[test]
fn errors() {
    let m = load("tree.urdf");
    match m.reduced(&[("r_elbw", 0.0)]).unwrap_err() {
        ModelError::UnknownJoint { name, hint, .. } => {
            assert_eq!(name, "r_elbw");
            assert!(hint.contains("r_elbow"), "{hint}");
        }
        e => panic!("{e}"),
    }
    // a fixed joint is not a moving joint
    assert!(matches!(
        m.reduced(&[("r_tool_fixed", 0.0)]).unwrap_err(),
        ModelError::UnknownJoint { .. }
    ));
    assert!(matches!(
        m.reduced(&[("r_elbow", 0.0), ("r_elbow", 0.1)]).unwrap_err(),
        ModelError::DuplicateLock { joint } if joint == "r_elbow"
    ));
    assert!(matches!(
        m.reduced(&[("r_elbow", f64::NAN)]).unwrap_err(),
        ModelError::NonFiniteLock { joint, .. } if joint == "r_elbow"
    ));
    assert!(matches!(
        m.reduced_at_zero(&["nope"]).unwrap_err(),
        ModelError::UnknownJoint { .. }
    ));
}

// ------------------------------------------------- independent forward kinematics (test-only)

fn motion(j: &loadshare_dynamics::Joint, q: f64) -> Placement {
    let axis = match j.axis {
        Axis::X => Vector3::x(),
        Axis::Y => Vector3::y(),
        Axis::Z => Vector3::z(),
        Axis::Other(v) => v,
    };
    match j.joint_type {
        JointType::Prismatic => Placement {
            rotation: Matrix3::identity(),
            translation: axis * q,
        },
        _ => Placement {
            rotation: Rotation3::from_axis_angle(&Unit::new_normalize(axis), q).into_inner(),
            translation: Vector3::zeros(),
        },
    }
}

/// World placement of every joint frame at `q`.
fn fk(m: &Model, q: &[f64]) -> Vec<Placement> {
    let mut out: Vec<Placement> = Vec::with_capacity(m.nv());
    for (i, j) in m.joints.iter().enumerate() {
        let parent = j.parent.map_or(Placement::identity(), |p| out[p]);
        out.push(parent.compose(&j.placement).compose(&motion(j, q[i])));
    }
    out
}

fn frame_world(m: &Model, joint_world: &[Placement], f: usize) -> Placement {
    let fr = &m.frames[f];
    fr.parent_joint
        .map_or(Placement::identity(), |p| joint_world[p])
        .compose(&fr.placement)
}

/// 6×6 spatial inertia (linear rows first) about the world origin, in world axes.
fn world_spatial(y: &Inertia, x: &Placement) -> Matrix6<f64> {
    let c = x.rotation * y.com + x.translation;
    let ic = x.rotation * y.inertia * x.rotation.transpose();
    let cx = c.cross_matrix();
    let mut s = Matrix6::zeros();
    s.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * y.mass));
    s.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cx * y.mass));
    s.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx * y.mass));
    s.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(ic - cx * cx * y.mass));
    s
}

fn total_world_inertia(m: &Model, joint_world: &[Placement]) -> Matrix6<f64> {
    let mut s = world_spatial(&m.universe_inertia, &Placement::identity());
    for (b, x) in m.bodies.iter().zip(joint_world) {
        s += world_spatial(b, x);
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Locking any subset of joints at any values: every frame is where the full model puts it
    /// with those values, and the total spatial inertia (about the world origin) is unchanged.
    #[test]
    fn reduced_model_is_the_full_model_at_the_locked_values(
        robot in 0usize..2,
        mask in prop::collection::vec(any::<bool>(), 9),
        q in prop::collection::vec(-2.0f64..2.0, 9),
    ) {
        let m = load(["tree.urdf", "panda_erd.urdf"][robot]);
        let n = m.nv();
        let q = &q[..n];
        let locked: Vec<(&str, f64)> = (0..n)
            .filter(|&i| mask[i])
            .map(|i| (m.joints[i].name.as_str(), q[i]))
            .collect();
        let r = m.reduced(&locked).unwrap();
        prop_assert_eq!(r.nv(), n - locked.len());
        let q_kept: Vec<f64> = (0..n).filter(|&i| !mask[i]).map(|i| q[i]).collect();
        let full = fk(&m, q);
        let red = fk(&r, &q_kept);
        prop_assert_eq!(r.frames.len(), m.frames.len());
        for (f, fr) in m.frames.iter().enumerate() {
            let g = r.frames.iter().position(|x| x.name == fr.name
                && (x.kind == fr.kind || (fr.kind == FrameKind::Joint && x.kind == FrameKind::FixedJoint)))
                .unwrap();
            let a = frame_world(&m, &full, f);
            let b = frame_world(&r, &red, g);
            prop_assert!((a.rotation - b.rotation).norm() < 1e-12, "{}", fr.name);
            prop_assert!((a.translation - b.translation).norm() < 1e-12, "{}", fr.name);
        }
        let s_full = total_world_inertia(&m, &full);
        let s_red = total_world_inertia(&r, &red);
        prop_assert!((s_full - s_red).norm() < 1e-11 * (1.0 + s_full.norm()));
        prop_assert!((r.total_mass() - m.total_mass()).abs() < 1e-12);
        // tree invariants of the reduced model
        for (i, j) in r.joints.iter().enumerate() {
            if let Some(p) = j.parent {
                prop_assert!(p < i && r.subtree_end[p] >= r.subtree_end[i]);
            }
            prop_assert!(r.subtree_end[i] > i);
        }
    }
}
