//! URDF loading: agreement with Pinocchio (joint order, placements, merged inertias, frames,
//! limits), the documented conventions, and one test per error kind.

#[path = "fixtures/reference.rs"]
mod reference;

use loadshare_dynamics::{Axis, FrameKind, JointType, Model, ModelError, UrdfLimits, UrdfOptions};
use nalgebra::{Matrix3, Matrix6, Vector3};
use proptest::prelude::*;
use reference::{case, compare_model, fixture};

fn load(name: &str) -> Model {
    Model::from_urdf_file(fixture(name), &Default::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn err(urdf: &str) -> ModelError {
    match Model::from_urdf_str(urdf, &Default::default()) {
        Ok(m) => panic!("expected an error, loaded {} joints", m.nv()),
        Err(e) => e,
    }
}

/// A robot with links `a`, `b` and one joint `j` (a→b) with the given type and inner XML.
fn one_joint(jtype: &str, inner: &str) -> String {
    format!(
        r#"<robot name="r"><link name="a"/><link name="b"/>
           <joint name="j" type="{jtype}"><parent link="a"/><child link="b"/>{inner}</joint>
           </robot>"#
    )
}

/// A robot whose link `b` (child of revolute `j`) has the given `<inertial>` body.
fn with_inertial(inertial: &str) -> String {
    one_joint(
        "revolute",
        r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
    )
    .replace(
        r#"<link name="b"/>"#,
        &format!(r#"<link name="b"><inertial>{inertial}</inertial></link>"#),
    )
}

// ---------------------------------------------------------------- agreement with Pinocchio

#[test]
fn tree_matches_pinocchio() {
    let r = reference::reference();
    compare_model(&load("tree.urdf"), case(&r, "tree"));
}

#[test]
fn panda_matches_pinocchio() {
    let r = reference::reference();
    compare_model(&load("panda_erd.urdf"), case(&r, "panda"));
}

#[test]
fn project_assets_match_pinocchio() {
    // assets/urdf/ (if an asset changes, rerun tests/fixtures/make_model_reference.py)
    let r = reference::reference();
    for name in ["asset_ur5", "asset_planar_3r", "asset_dual_arm_torso"] {
        let c = case(&r, name);
        let path = fixture(c["urdf"].as_str().unwrap());
        let m = Model::from_urdf_file(&path, &Default::default()).unwrap_or_else(|e| panic!("{e}"));
        compare_model(&m, c);
        assert!(
            m.diagnostics.is_empty(),
            "{name}: the assets use no meshes or mimics: {:?}",
            m.diagnostics
        );
    }
}

#[test]
fn joint_order_is_depth_first_by_joint_name() {
    // Independent of Pinocchio: r_finger_a's child link sorts after r_finger_b's, but the
    // joint names decide; the file lists the joints in shuffled order.
    let m = load("tree.urdf");
    let names: Vec<&str> = m.joint_names().collect();
    assert_eq!(
        names,
        [
            "torso_yaw",
            "l_shoulder",
            "l_elbow",
            "l_wrist",
            "r_shoulder",
            "r_elbow",
            "r_wrist",
            "r_finger_a",
            "r_finger_b"
        ]
    );
    for (i, j) in m.joints.iter().enumerate() {
        if let Some(p) = j.parent {
            assert!(p < i, "parent before child");
        }
    }
}

#[test]
fn subtree_end_matches_ancestry() {
    for name in ["tree.urdf", "panda_erd.urdf"] {
        let m = load(name);
        let n = m.nv();
        let is_ancestor = |a: usize, mut d: usize| loop {
            if d == a {
                return true;
            }
            match m.joints[d].parent {
                Some(p) => d = p,
                None => return false,
            }
        };
        for i in 0..n {
            let descendants: Vec<usize> = (0..n).filter(|&d| is_ancestor(i, d)).collect();
            let expected: Vec<usize> = (i..m.subtree_end[i]).collect();
            assert_eq!(descendants, expected, "{name}: subtree of joint {i}");
        }
    }
}

#[test]
fn frames_exist_for_every_link_and_joint() {
    let m = load("tree.urdf");
    let text = std::fs::read_to_string(fixture("tree.urdf")).unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    for l in &robot.links {
        let f = &m.frames[m.find_frame(&l.name).unwrap()];
        assert_eq!(f.kind, FrameKind::Link, "{}", l.name);
    }
    for j in &robot.joints {
        let kind = if j.joint_type == urdf_rs::JointType::Fixed {
            FrameKind::FixedJoint
        } else {
            FrameKind::Joint
        };
        assert!(
            m.frames.iter().any(|f| f.name == j.name && f.kind == kind),
            "{}",
            j.name
        );
    }
    assert_eq!(m.frames.len(), robot.links.len() + robot.joints.len());
    assert_eq!(m.root_link, "base");
}

#[test]
fn axes_are_specialised_only_when_exactly_positive_unit() {
    let m = load("tree.urdf");
    let axis = |n: &str| m.joints[m.find_joint(n).unwrap()].axis;
    assert_eq!(axis("torso_yaw"), Axis::Z); // written "0 0 2"
    assert_eq!(axis("l_elbow"), Axis::X);
    assert_eq!(axis("r_shoulder"), Axis::Y);
    assert_eq!(axis("r_elbow"), Axis::Other(Vector3::new(0.0, -1.0, 0.0)));
    let s = 0.5f64.sqrt();
    match axis("r_wrist") {
        Axis::Other(v) => assert!((v - Vector3::new(s, s, 0.0)).norm() < 1e-15),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        m.joints[m.find_joint("r_wrist").unwrap()].joint_type,
        JointType::Continuous
    );
    assert_eq!(
        m.joints[m.find_joint("r_finger_a").unwrap()].joint_type,
        JointType::Prismatic
    );
}

#[test]
fn total_mass_is_sum_of_link_masses() {
    for name in ["tree.urdf", "panda_erd.urdf"] {
        let m = load(name);
        let text = std::fs::read_to_string(fixture(name)).unwrap();
        let robot = urdf_rs::read_from_string(&text).unwrap();
        let sum: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
        assert!((m.total_mass() - sum).abs() < 1e-12, "{name}");
    }
}

// ---------------------------------------------------------------- limits, mimic, geometry

#[test]
fn limits_semantics() {
    let m = load("tree.urdf");
    let lim = |n: &str| m.joints[m.find_joint(n).unwrap()].limits;
    // revolute with a full <limit>
    let l = lim("r_elbow");
    assert_eq!(
        (l.lower, l.upper, l.effort, l.velocity),
        (-2.5, 0.3, 40.0, 3.0)
    );
    // continuous without <limit>: nothing bounded (urdf-rs alone would say effort 0)
    let l = lim("r_wrist");
    assert_eq!(l.lower, f64::NEG_INFINITY);
    assert_eq!(l.upper, f64::INFINITY);
    assert_eq!(l.effort, f64::INFINITY);
    assert_eq!(l.velocity, f64::INFINITY);
    // continuous with <limit effort velocity>: kept; position still unbounded
    let l = lim("l_elbow");
    assert_eq!((l.effort, l.velocity), (30.0, 2.5));
    assert_eq!((l.lower, l.upper), (f64::NEG_INFINITY, f64::INFINITY));
    let j = &m.joints[m.find_joint("r_elbow").unwrap()];
    assert_eq!((j.damping, j.friction), (0.5, 0.1));
}

#[test]
fn limit_without_effort_or_velocity_is_unbounded() {
    let m = Model::from_urdf_str(
        &one_joint("revolute", r#"<limit lower="-1" upper="2"/>"#),
        &Default::default(),
    )
    .unwrap();
    let l = m.joints[0].limits;
    assert_eq!((l.lower, l.upper), (-1.0, 2.0));
    assert_eq!((l.effort, l.velocity), (f64::INFINITY, f64::INFINITY));
}

#[test]
fn revolute_without_limit_loads_unbounded_with_diagnostic() {
    let m = Model::from_urdf_str(&one_joint("revolute", ""), &Default::default()).unwrap();
    let l = m.joints[0].limits;
    assert_eq!(
        (l.lower, l.upper, l.effort, l.velocity),
        (
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::INFINITY,
            f64::INFINITY
        )
    );
    assert!(
        m.diagnostics
            .iter()
            .any(|d| d.element == "j" && d.message.contains("<limit>"))
    );
}

#[test]
fn missing_lower_upper_follow_the_urdf_version() {
    let urdf = one_joint(
        "prismatic",
        r#"<limit upper="0.5" effort="3" velocity="1"/>"#,
    );
    let m = Model::from_urdf_str(&urdf, &Default::default()).unwrap();
    assert_eq!(
        (m.joints[0].limits.lower, m.joints[0].limits.upper),
        (0.0, 0.5)
    );
    assert!(
        m.diagnostics
            .iter()
            .any(|d| d.element == "j" && d.message.contains("lower"))
    );
    let m = Model::from_urdf_str(
        &urdf.replace(r#"name="r""#, r#"name="r" version="1.2""#),
        &Default::default(),
    )
    .unwrap();
    assert_eq!(m.joints[0].limits.lower, f64::NEG_INFINITY);
}

#[test]
fn mimic_joints_load_independently_with_diagnostic() {
    let m = load("tree.urdf");
    let a = &m.joints[m.find_joint("r_finger_a").unwrap()];
    assert_eq!(a.mimic_of.as_deref(), Some("r_finger_b"));
    assert!(
        m.joints[m.find_joint("r_finger_b").unwrap()]
            .mimic_of
            .is_none()
    );
    assert!(
        m.diagnostics
            .iter()
            .any(|d| d.element == "r_finger_a" && d.message.contains("mimic"))
    );
}

#[test]
fn package_meshes_do_not_stop_loading() {
    let m = load("panda_erd.urdf");
    let mesh_diags: Vec<_> = m
        .diagnostics
        .iter()
        .filter(|d| d.message.contains("package://"))
        .collect();
    // one diagnostic per <mesh> of the file (a visual and a collision mesh for each of links
    // 0..7, the hand and the two fingers: 20)
    let text = std::fs::read_to_string(fixture("panda_erd.urdf")).unwrap();
    assert_eq!(mesh_diags.len(), text.matches("<mesh ").count());
    assert_eq!(mesh_diags.len(), 20);
    assert!(mesh_diags.iter().any(|d| d.element == "panda_link3"));
}

#[test]
fn relative_meshes_resolve_against_the_file_directory() {
    let dir = std::env::temp_dir().join(format!("loadshare-mesh-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(dir.join("meshes/present.stl"), b"solid x\nendsolid x\n").unwrap();
    let urdf = r#"<robot name="r">
        <link name="a"><visual><geometry><mesh filename="meshes/present.stl"/></geometry></visual></link>
        <link name="b"><collision><geometry><mesh filename="meshes/absent.stl" scale="1 1 1"/></geometry></collision></link>
        <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#;
    std::fs::write(dir.join("r.urdf"), urdf).unwrap();
    let m = Model::from_urdf_file(dir.join("r.urdf"), &Default::default()).unwrap();
    let meshes: Vec<_> = m
        .diagnostics
        .iter()
        .filter(|d| d.message.contains("mesh"))
        .collect();
    assert_eq!(meshes.len(), 1, "{meshes:?}");
    assert_eq!(meshes[0].element, "b");
    assert!(meshes[0].message.contains("absent.stl"));
    // From a string there is no directory: both are unresolved.
    let m = Model::from_urdf_str(urdf, &Default::default()).unwrap();
    assert_eq!(
        m.diagnostics
            .iter()
            .filter(|d| d.message.contains("mesh"))
            .count(),
        2
    );
    // ... unless one is given.
    let m = Model::from_urdf_str(
        urdf,
        &loadshare_dynamics::UrdfOptions {
            mesh_dir: Some(std::path::PathBuf::from(&dir)),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(
        m.diagnostics
            .iter()
            .filter(|d| d.message.contains("mesh"))
            .count(),
        1
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn lookup_by_name() {
    let m = load("tree.urdf");
    assert_eq!(m.find_joint("l_wrist").unwrap(), 3);
    let f = m.find_frame("r_tool").unwrap();
    assert_eq!(m.frames[f].kind, FrameKind::Link);
    assert_eq!(m.frames[f].parent_joint, m.joint_index("r_wrist"));
    match m.find_frame("r_tol").unwrap_err() {
        ModelError::UnknownFrame { name, hint, .. } => {
            assert_eq!(name, "r_tol");
            assert!(hint.contains("r_tool"), "{hint}");
        }
        e => panic!("{e}"),
    }
    // a fixed joint is a frame, not a joint
    assert!(m.find_frame("r_tool_fixed").is_ok());
    let e = m.find_joint("r_tool_fixed").unwrap_err();
    assert!(matches!(e, ModelError::UnknownJoint { .. }));
    assert!(e.to_string().contains("r_tool_fixed") && e.to_string().contains("tree"));
}

// ---------------------------------------------------------------- inertials, independently

/// 6×6 spatial inertia about the frame origin, `[m E, -m c×; m c×, I_c - m c× c×]` (angular
/// rows second), from mass, centre of mass and inertia about it.
fn spatial(mass: f64, com: Vector3<f64>, ic: Matrix3<f64>) -> Matrix6<f64> {
    let cx = com.cross_matrix();
    let mut s = Matrix6::zeros();
    s.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * mass));
    s.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cx * mass));
    s.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx * mass));
    s.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(ic - cx * cx * mass));
    s
}

/// Spatial inertia of a body given in frame B, expressed in frame A (`x_a = R x_b + t`):
/// `Xᵀ S X` with the motion transform X from A to B, i.e. `S_a = X* S_b X`.
fn spatial_in_parent(r: &Matrix3<f64>, t: &Vector3<f64>, s: &Matrix6<f64>) -> Matrix6<f64> {
    // Motion transform from A coordinates to B coordinates: v_b = [Rᵀ, -Rᵀ t×; 0, Rᵀ] v_a
    // with v = [linear; angular].
    let rt = r.transpose();
    let mut x = Matrix6::zeros();
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    x.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-rt * t.cross_matrix()));
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
    x.transpose() * s * x
}

fn rpy(r: f64, p: f64, y: f64) -> Matrix3<f64> {
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry = Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz = Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

#[test]
fn inertial_rpy_rotates_the_tensor() {
    // yaw 90°: the tensor written in inertial axes has ixx=1, iyy=2; in link axes x and y swap.
    let m = Model::from_urdf_str(
        &with_inertial(
            r#"<origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/><mass value="2"/>
           <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="2.5"/>"#,
        ),
        &Default::default(),
    )
    .unwrap();
    let b = &m.bodies[0];
    assert_eq!(b.mass, 2.0);
    assert!((b.com - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15);
    let expected = Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 2.5));
    assert!((b.inertia - expected).norm() < 1e-14, "{}", b.inertia);
}

#[test]
fn missing_inertial_is_massless_and_missing_inertia_is_a_point_mass() {
    let m = Model::from_urdf_str(&one_joint("continuous", ""), &Default::default()).unwrap();
    assert_eq!(m.bodies[0].mass, 0.0);
    assert_eq!(m.bodies[0].inertia, Matrix3::zeros());
    let m = Model::from_urdf_str(
        &with_inertial(r#"<origin xyz="0 0 1"/><mass value="3"/>"#),
        &Default::default(),
    )
    .unwrap();
    assert_eq!(m.bodies[0].mass, 3.0);
    assert_eq!(m.bodies[0].inertia, Matrix3::zeros());
    assert!(
        m.diagnostics
            .iter()
            .any(|d| d.element == "b" && d.message.contains("point mass"))
    );
    // <inertia> with only the diagonal: off-diagonal terms 0, with a diagnostic
    let m = Model::from_urdf_str(
        &with_inertial(r#"<mass value="3"/><inertia ixx="1" iyy="2" izz="2.5"/>"#),
        &Default::default(),
    )
    .unwrap();
    assert_eq!(
        m.bodies[0].inertia,
        Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 2.5))
    );
    assert!(
        m.diagnostics
            .iter()
            .any(|d| d.element == "b" && d.message.contains("ixy, ixz, iyz"))
    );
}

#[test]
fn inertia_exactly_on_the_triangle_bound_loads() {
    // A thin disc: ixx + iyy == izz.
    let m = Model::from_urdf_str(
        &with_inertial(
            r#"<mass value="1"/><inertia ixx="0.25" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.5"/>"#,
        ),
        &Default::default(),
    );
    assert!(m.is_ok());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Merging links through fixed joints (random origins and inertial frames) gives the same
    /// 6×6 spatial inertia as summing each link's spatial inertia transformed into the joint
    /// frame — an independent formula (6×6 congruence) from the loader's COM/parallel-axis one.
    #[test]
    fn fixed_joint_merge_equals_sum_of_spatial_inertias(
        origins in prop::collection::vec(
            (prop::array::uniform3(-1.0f64..1.0), prop::array::uniform3(-3.2f64..3.2)), 3),
        inertials in prop::collection::vec(
            (0.0f64..5.0, prop::array::uniform3(-0.5f64..0.5), prop::array::uniform3(-3.2f64..3.2),
             prop::array::uniform3(0.01f64..1.0)), 4),
    ) {
        // b --j (revolute)--> c0 --f0--> c1 --f1--> c2, and c0 --f2--> c3 (a small tree)
        let link = |name: &str, k: usize| {
            let (m, xyz, r, d) = inertials[k];
            // principal moments from box-like dims (always satisfy the triangle inequality)
            let (ix, iy, iz) = (d[1]*d[1] + d[2]*d[2], d[0]*d[0] + d[2]*d[2], d[0]*d[0] + d[1]*d[1]);
            format!(r#"<link name="{name}"><inertial><origin xyz="{} {} {}" rpy="{} {} {}"/>
                <mass value="{m}"/><inertia ixx="{ix}" ixy="0" ixz="0" iyy="{iy}" iyz="0" izz="{iz}"/>
                </inertial></link>"#, xyz[0], xyz[1], xyz[2], r[0], r[1], r[2])
        };
        let fixed = |name: &str, p: &str, c: &str, k: usize| {
            let (xyz, r) = origins[k];
            format!(r#"<joint name="{name}" type="fixed"><parent link="{p}"/><child link="{c}"/>
                <origin xyz="{} {} {}" rpy="{} {} {}"/></joint>"#,
                xyz[0], xyz[1], xyz[2], r[0], r[1], r[2])
        };
        let urdf = format!(
            r#"<robot name="p"><link name="b"/>{}{}{}{}
            <joint name="j" type="revolute"><parent link="b"/><child link="c0"/><axis xyz="0 0 1"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>{}{}{}</robot>"#,
            link("c0", 0), link("c1", 1), link("c2", 2), link("c3", 3),
            fixed("f0", "c0", "c1", 0), fixed("f1", "c1", "c2", 1), fixed("f2", "c0", "c3", 2));
        let m = Model::from_urdf_str(&urdf, &Default::default()).unwrap();
        prop_assert_eq!(m.nv(), 1);
        // Placement of each link in the joint frame.
        let pose = |k: usize| { let (x, r) = origins[k]; (rpy(r[0], r[1], r[2]), Vector3::from(x)) };
        let (r0, t0) = pose(0);
        let (r1, t1) = pose(1);
        let (r2, t2) = pose(2);
        let link_poses = [
            (Matrix3::identity(), Vector3::zeros()),
            (r0, t0),
            (r0 * r1, r0 * t1 + t0),
            (r2, t2),
        ];
        let mut expected = Matrix6::zeros();
        for (k, (rl, tl)) in link_poses.iter().enumerate() {
            let (mass, xyz, r, d) = inertials[k];
            let ri = rpy(r[0], r[1], r[2]);
            let principal = Matrix3::from_diagonal(&Vector3::new(
                d[1]*d[1] + d[2]*d[2], d[0]*d[0] + d[2]*d[2], d[0]*d[0] + d[1]*d[1]));
            let s_link = spatial(mass, Vector3::from(xyz), ri * principal * ri.transpose());
            expected += spatial_in_parent(rl, tl, &s_link);
        }
        let b = &m.bodies[0];
        let got = spatial(b.mass, b.com, b.inertia);
        prop_assert!((got - expected).norm() <= 1e-12 * (1.0 + expected.norm()),
            "diff {:e}", (got - expected).norm());
        // frames of the fixed links are where the chain puts them
        let c2 = &m.frames[m.find_frame("c2").unwrap()];
        prop_assert!((c2.placement.rotation - link_poses[2].0).norm() < 1e-12);
        prop_assert!((c2.placement.translation - link_poses[2].1).norm() < 1e-12);
    }

    /// Bad input never panics: any truncation or single-byte corruption of a valid URDF
    /// either loads or returns an error.
    #[test]
    fn corrupted_urdf_never_panics(cut in 0usize..7000, pos in 0usize..7000, byte in 0u8..128) {
        let text = std::fs::read_to_string(fixture("tree.urdf")).unwrap();
        let mut bytes = text.into_bytes();
        let p = pos % bytes.len();
        bytes[p] = byte;
        bytes.truncate(cut.max(1) % bytes.len() + 1);
        let s = String::from_utf8_lossy(&bytes);
        let _ = Model::from_urdf_str(&s, &Default::default());
    }
}

// ---------------------------------------------------------------- one test per error kind

#[test]
fn error_io_names_the_file() {
    let e = Model::from_urdf_file("/nonexistent/robot.urdf", &Default::default()).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/robot.urdf"));
}

#[test]
fn error_in_file_names_the_file_and_the_element() {
    let path = std::env::temp_dir().join(format!("loadshare-bad-{}.urdf", std::process::id()));
    std::fs::write(&path, one_joint("floating", "")).unwrap();
    let e = Model::from_urdf_file(&path, &Default::default()).unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert!(matches!(e, ModelError::InFile { .. }));
    assert!(matches!(e.cause(), ModelError::UnsupportedJointType { joint, .. } if joint == "j"));
    let msg = e.to_string();
    assert!(
        msg.contains(&path.display().to_string()) && msg.contains("\"j\""),
        "{msg}"
    );
}

#[test]
fn error_xml_syntax() {
    let e = err(r#"<robot name="r"><link name="a"></robot>"#);
    assert!(matches!(e, ModelError::Xml { .. }), "{e}");
    assert!(matches!(err("not xml at all"), ModelError::Xml { .. }));
    // malformed attribute names (RustyXML reads `"0"0iyy=` as an attribute `0iyy`)
    let urdf = with_inertial(
        r#"<mass value="1"/><inertia ixx="1" ixy="0" ixz="0"0iyy="1" iyz="0" izz="1"/>"#,
    );
    match err(&urdf) {
        ModelError::Xml { message } => {
            assert!(
                message.contains("0iyy") && message.contains("link \"b\""),
                "{message}"
            );
        }
        e => panic!("{e}"),
    }
    assert!(matches!(err(""), ModelError::Xml { .. }));
}

#[test]
fn error_not_a_robot() {
    assert!(matches!(err("<sdf/>"), ModelError::NotARobot { found } if found == "sdf"));
}

#[test]
fn error_missing_elements_and_attributes() {
    let cases = [
        (
            one_joint("revolute", "").replace(r#"<parent link="a"/>"#, ""),
            "joint \"j\"",
            "<parent",
        ),
        (
            one_joint("revolute", "").replace(r#"<child link="b"/>"#, "<child/>"),
            "joint \"j\"",
            "<child",
        ),
        (
            one_joint("revolute", "").replace(r#" type="revolute""#, ""),
            "joint \"j\"",
            "type",
        ),
        (
            one_joint("revolute", r#"<axis/>"#),
            "joint \"j\" <axis>",
            "xyz",
        ),
        (
            one_joint("revolute", r#"<mimic/>"#),
            "joint \"j\" <mimic>",
            "joint",
        ),
        (
            with_inertial(r#"<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#),
            "link \"b\" <inertial>",
            "<mass",
        ),
        (
            r#"<robot name="r"><link/></robot>"#.to_string(),
            "<link> #1",
            "name",
        ),
        (
            r#"<robot name="r"><link name="a"/><joint type="fixed"/></robot>"#.to_string(),
            "<joint> #1",
            "name",
        ),
    ];
    for (urdf, element, what) in cases {
        match err(&urdf) {
            ModelError::Missing {
                element: e,
                what: w,
            } => {
                assert!(e.starts_with(element), "{e}");
                assert!(w.contains(what), "{w}");
            }
            e => panic!("{urdf}: {e}"),
        }
    }
}

#[test]
fn error_invalid_numbers_name_the_element() {
    let cases = [
        (one_joint("revolute", r#"<origin xyz="0 NaN 0"/>"#), "joint \"j\" <origin>", "xyz"),
        (one_joint("revolute", r#"<origin xyz="0 0"/>"#), "joint \"j\" <origin>", "xyz"),
        (one_joint("revolute", r#"<origin rpy="0 0 inf"/>"#), "joint \"j\" <origin>", "rpy"),
        (one_joint("revolute", r#"<limit lower="a" upper="1" effort="1" velocity="1"/>"#),
            "joint \"j\" <limit>", "lower"),
        (one_joint("fixed", r#"<limit lower="NaN"/>"#), "joint \"j\" <limit>", "lower"),
        (with_inertial(r#"<mass value="inf"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#),
            "link \"b\" <inertial> <mass>", "value"),
        (with_inertial(r#"<mass value="1"/><inertia ixx="1" ixy="x" ixz="0" iyy="1" iyz="0" izz="1"/>"#),
            "link \"b\" <inertial> <inertia>", "ixy"),
        (one_joint("revolute", "").replace(r#"<link name="a"/>"#,
            r#"<link name="a"><visual><geometry><box size="1 nan 1"/></geometry></visual></link>"#),
            "link \"a\" <visual> <geometry> <box>", "size"),
    ];
    for (urdf, element, attribute) in cases {
        match err(&urdf) {
            ModelError::InvalidNumber {
                element: e,
                attribute: a,
                ..
            } => {
                assert_eq!((e.as_str(), a.as_str()), (element, attribute), "{urdf}");
            }
            e => panic!("{urdf}: {e}"),
        }
    }
}

#[test]
fn urdf_1_1_quaternion_origins() {
    // 90° about z as a quaternion (x y z w)
    let h = 0.5f64.sqrt();
    let urdf = one_joint(
        "continuous",
        &format!(r#"<origin xyz="1 0 0" quat_xyzw="0 0 {h} {h}"/>"#),
    )
    .replace(r#"name="r""#, r#"name="r" version="1.1""#);
    let m = Model::from_urdf_str(&urdf, &Default::default()).unwrap();
    let expected = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    assert!((m.joints[0].placement.rotation - expected).norm() < 1e-12);
    let both = urdf.replace("quat_xyzw", r#"rpy="0 0 0" quat_xyzw"#);
    assert!(matches!(err(&both),
        ModelError::InvalidNumber { element, attribute, .. }
            if element == "joint \"j\" <origin>" && attribute == "quat_xyzw"));
}

#[test]
fn error_no_links() {
    assert!(matches!(err(r#"<robot name="r"/>"#), ModelError::NoLinks { robot } if robot == "r"));
}

#[test]
fn error_duplicate_names() {
    let urdf = one_joint("fixed", "").replace(r#"<link name="b"/>"#, r#"<link name="a"/>"#);
    assert!(matches!(err(&urdf), ModelError::DuplicateLink { name } if name == "a"));
    let urdf = one_joint("fixed", "").replace(
        "</robot>",
        r#"<link name="c"/><joint name="j" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#,
    );
    assert!(matches!(err(&urdf), ModelError::DuplicateJoint { name } if name == "j"));
}

#[test]
fn error_unknown_parent_or_child_link() {
    let urdf = one_joint("fixed", "").replace(r#"<parent link="a"/>"#, r#"<parent link="x"/>"#);
    assert!(matches!(err(&urdf),
        ModelError::UnknownLink { joint, role: "parent", link } if joint == "j" && link == "x"));
    let urdf = one_joint("fixed", "").replace(r#"<child link="b"/>"#, r#"<child link="y"/>"#);
    assert!(matches!(err(&urdf),
        ModelError::UnknownLink { role: "child", link, .. } if link == "y"));
}

#[test]
fn error_link_with_two_parents() {
    let urdf = one_joint("fixed", "").replace(
        "</robot>",
        r#"<link name="c"/><joint name="k" type="fixed"><parent link="c"/><child link="b"/></joint></robot>"#,
    );
    match err(&urdf) {
        ModelError::MultipleParents {
            link,
            first,
            second,
        } => {
            assert_eq!(
                (link.as_str(), first.as_str(), second.as_str()),
                ("b", "j", "k")
            );
        }
        e => panic!("{e}"),
    }
}

#[test]
fn error_two_roots() {
    let urdf = one_joint("fixed", "").replace("</robot>", r#"<link name="z"/></robot>"#);
    match err(&urdf) {
        ModelError::MultipleRoots {
            count,
            first,
            second,
        } => {
            assert_eq!((count, first.as_str(), second.as_str()), (2, "a", "z"));
        }
        e => panic!("{e}"),
    }
}

#[test]
fn error_cycles() {
    // every link has a parent: no root at all
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    assert!(matches!(err(urdf), ModelError::Cycle { .. }));
    // a root, plus a loop not connected to it
    let urdf = r#"<robot name="r"><link name="root"/><link name="c"/><link name="d"/>
        <joint name="cd" type="revolute"><parent link="c"/><child link="d"/></joint>
        <joint name="dc" type="fixed"><parent link="d"/><child link="c"/></joint></robot>"#;
    match err(urdf) {
        ModelError::Cycle { joint, .. } => assert!(joint == "cd" || joint == "dc"),
        e => panic!("{e}"),
    }
    // a self-loop
    let urdf = r#"<robot name="r"><link name="root"/><link name="c"/>
        <joint name="cc" type="fixed"><parent link="c"/><child link="c"/></joint></robot>"#;
    assert!(matches!(err(urdf), ModelError::Cycle { joint, .. } if joint == "cc"));
}

#[test]
fn error_unsupported_joint_types() {
    for t in ["floating", "planar", "spherical", "banana"] {
        match err(&one_joint(t, "")) {
            ModelError::UnsupportedJointType { joint, joint_type } => {
                assert_eq!((joint.as_str(), joint_type.as_str()), ("j", t));
            }
            e => panic!("{t}: {e}"),
        }
    }
}

#[test]
fn error_zero_axis() {
    for t in ["revolute", "continuous", "prismatic"] {
        let e = err(&one_joint(t, r#"<axis xyz="0 0 0"/>"#));
        assert!(
            matches!(e, ModelError::ZeroAxis { joint } if joint == "j"),
            "{t}"
        );
    }
    // a fixed joint's axis is irrelevant
    assert!(
        Model::from_urdf_str(
            &one_joint("fixed", r#"<axis xyz="0 0 0"/>"#),
            &Default::default()
        )
        .is_ok()
    );
}

#[test]
fn error_lower_above_upper() {
    for t in ["revolute", "prismatic"] {
        let e = err(&one_joint(
            t,
            r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#,
        ));
        assert!(
            matches!(e, ModelError::InvalidLimits { ref joint, lower, upper }
                if joint == "j" && lower == 1.0 && upper == -1.0),
            "{t}: {e}"
        );
    }
    // continuous joints ignore lower/upper
    let m = Model::from_urdf_str(
        &one_joint(
            "continuous",
            r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#,
        ),
        &Default::default(),
    )
    .unwrap();
    assert_eq!(m.joints[0].limits.upper, f64::INFINITY);
}

#[test]
fn error_negative_effort_or_velocity() {
    let e = err(&one_joint(
        "revolute",
        r#"<limit lower="-1" upper="1" effort="-2" velocity="1"/>"#,
    ));
    assert!(matches!(e, ModelError::NegativeLimit { which: "effort", value, .. } if value == -2.0));
    let e = err(&one_joint(
        "continuous",
        r#"<limit effort="2" velocity="-1"/>"#,
    ));
    assert!(matches!(
        e,
        ModelError::NegativeLimit {
            which: "velocity",
            ..
        }
    ));
}

#[test]
fn mimic_of_unknown_joint_is_only_a_diagnostic() {
    // Pinocchio loads such files (example-robot-data's alex_psyonic_hands.urdf has them).
    let m = Model::from_urdf_str(
        &one_joint("continuous", r#"<mimic joint="nope"/>"#),
        &Default::default(),
    )
    .unwrap();
    assert_eq!(m.joints[0].mimic_of.as_deref(), Some("nope"));
    assert!(
        m.diagnostics
            .iter()
            .any(|d| d.element == "j" && d.message.contains("names no joint"))
    );
}

#[test]
fn error_negative_mass() {
    let e = err(&with_inertial(
        r#"<mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#,
    ));
    assert!(matches!(e, ModelError::NegativeMass { link, mass } if link == "b" && mass == -1.0));
}

#[test]
fn error_inertia_not_positive_semidefinite() {
    // diagonal positive, but the off-diagonal term makes an eigenvalue negative (1 - 2 = -1)
    let e = err(&with_inertial(
        r#"<mass value="1"/><inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/>"#,
    ));
    match e {
        ModelError::InertiaNotPositive { link, moments } => {
            assert_eq!(link, "b");
            assert!((moments[0] + 1.0).abs() < 1e-12, "{moments:?}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn lenient_inertia_loads_with_a_diagnostic() {
    let urdf = with_inertial(
        r#"<mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="3e-6"/>"#,
    );
    assert!(matches!(err(&urdf), ModelError::InertiaTriangle { .. }));
    let lenient = UrdfOptions {
        strict_inertia: false,
        ..UrdfOptions::default()
    };
    let m = Model::from_urdf_str(&urdf, &lenient).unwrap();
    assert_eq!(m.bodies[0].inertia[(2, 2)], 3e-6);
    assert!(
        m.diagnostics
            .iter()
            .any(|d| d.element == "b" && d.message.contains("triangle"))
    );
    // negative mass stays an error
    let urdf = with_inertial(r#"<mass value="-1"/>"#);
    assert!(matches!(
        Model::from_urdf_str(&urdf, &lenient).unwrap_err(),
        ModelError::NegativeMass { .. }
    ));
}

#[test]
fn error_inertia_triangle_inequality() {
    let e = err(&with_inertial(
        r#"<mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.3"/>"#,
    ));
    // Numbers for people, not Rust's debug form of the array.
    let msg = e.to_string();
    assert!(msg.contains("moments 0.1, 0.1, 0.3 kg·m²"), "{msg}");
    assert!(matches!(e, ModelError::InertiaTriangle { link, .. } if link == "b"),);
    // just outside the documented relative tolerance (1e-6 of the trace) fails, inside loads
    let on = |izz: f64| {
        with_inertial(&format!(
            r#"<mass value="1"/><inertia ixx="0.25" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="{izz}"/>"#
        ))
    };
    assert!(Model::from_urdf_str(&on(0.5 * (1.0 + 0.5e-6)), &Default::default()).is_ok());
    assert!(matches!(
        err(&on(0.5 * (1.0 + 3e-6))),
        ModelError::InertiaTriangle { .. }
    ));
}

// ---------------------------------------------------------------- manual sweep (not in CI)

/// Every example-robot-data URDF that Pinocchio loads must load here and agree with it.
/// Manual: `make_model_reference.py --erd /tmp/erd.json`, then
/// `LOADSHARE_ERD_REFERENCE=/tmp/erd.json cargo test --release -p loadshare-dynamics --test
/// urdf_loading -- --ignored example_robot_data_sweep --nocapture`.
#[test]
#[ignore = "needs LOADSHARE_ERD_REFERENCE (generated with Pinocchio; URDFs not in the repo)"]
fn example_robot_data_sweep() {
    let path = std::env::var("LOADSHARE_ERD_REFERENCE").expect("LOADSHARE_ERD_REFERENCE");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut compared = 0;
    let mut failures = Vec::new();
    for c in r["cases"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let file = c["urdf"].as_str().unwrap();
        let mut result = Model::from_urdf_file(file, &Default::default());
        if let Err(e) = &result
            && matches!(
                e.cause(),
                ModelError::InertiaNotPositive { .. } | ModelError::InertiaTriangle { .. }
            )
        {
            println!("{name}: strict: {e}");
            let lenient = UrdfOptions {
                strict_inertia: false,
                ..UrdfOptions::default()
            };
            result = Model::from_urdf_file(file, &lenient);
        }
        if let Some(pin_err) = c.get("pinocchio_error") {
            println!(
                "{name}: Pinocchio rejects it ({pin_err}); loadshare: {:?}",
                result.err().map(|e| e.to_string())
            );
            continue;
        }
        let mut m = match result {
            Ok(m) => m,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        let locks: Vec<(String, f64)> = c["lock"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| (l[0].as_str().unwrap().to_string(), l[1].as_f64().unwrap()))
            .collect();
        if !locks.is_empty() {
            let l: Vec<(&str, f64)> = locks.iter().map(|(n, v)| (n.as_str(), *v)).collect();
            m = m.reduced(&l).unwrap();
        }
        if let Err(e) = std::panic::catch_unwind(|| compare_model(&m, c)) {
            failures.push(format!("{name}: {:?}", e.downcast_ref::<String>()));
            continue;
        }
        compared += 1;
        println!(
            "{name}: {} joints, {} frames, {} diagnostics: agrees",
            m.nv(),
            m.frames.len(),
            m.diagnostics.len()
        );
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(compared > 0);
}

#[test]
fn single_link_robot_has_no_degree_of_freedom() {
    let m = Model::from_urdf_str(
        r#"<robot name="r"><link name="a"><inertial><mass value="2"/>
           <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#,
        &Default::default(),
    )
    .unwrap();
    assert_eq!((m.nv(), m.frames.len(), m.root_link.as_str()), (0, 1, "a"));
    assert_eq!((m.universe_inertia.mass, m.moving_mass()), (2.0, 0.0));
    assert!(m.subtree_end.is_empty());
}

// ---------------------------------------------------------------- limits and magnitude bounds

fn with_limits(limits: UrdfLimits) -> UrdfOptions {
    UrdfOptions {
        limits,
        ..UrdfOptions::default()
    }
}

/// `<robot>` with one link and `levels` more nested `<a>` elements (ignored by the loader):
/// the document is `levels + 1` deep.
fn nested(levels: usize) -> String {
    format!(
        r#"<robot name="n"><link name="base"/>{}{}</robot>"#,
        "<a>".repeat(levels),
        "</a>".repeat(levels)
    )
}

#[test]
fn depth_limit_is_exact_and_checked_before_parsing() {
    let max = UrdfLimits::default().max_depth;
    assert_eq!(max, 32);
    assert!(Model::from_urdf_str(&nested(max - 1), &Default::default()).is_ok());
    match err(&nested(max)) {
        ModelError::TooDeep {
            limit,
            element,
            line,
        } => assert_eq!((limit, element.as_str(), line), (max, "a", 1)),
        e => panic!("{e}"),
    }
    // What is not an element does not count: comments, CDATA, processing instructions, the
    // DOCTYPE, self-closing tags, `>` and `/>` inside attribute values.
    let tricky = format!(
        "<?xml version=\"1.0\"?>\n<!DOCTYPE robot [<!ELEMENT robot ANY>]>\n<robot name=\"n\">\n\
         <!-- {} -->\n<link name=\"base\"><visual><geometry><box size=\"1 1 1\"/></geometry>\
         </visual></link><a x=\"/>\" y='<b>'>{}</a>\n</robot>",
        "<c>".repeat(100),
        "<d/>".repeat(100)
    );
    match Model::from_urdf_str(&tricky, &Default::default()) {
        Ok(m) => assert_eq!(m.root_link, "base"),
        // RustyXML may refuse the DOCTYPE or `<` in an attribute value; what must not happen
        // is a depth error.
        Err(e) => assert!(!matches!(e, ModelError::TooDeep { .. }), "{e}"),
    }
    // A million levels: refused by the byte scan (a parser would take minutes and gigabytes).
    let e = err(&nested(1_000_000));
    assert!(matches!(e, ModelError::TooDeep { limit: 32, .. }), "{e}");
    // The limit can be raised.
    let deep = with_limits(UrdfLimits {
        max_depth: 100,
        ..UrdfLimits::default()
    });
    assert!(Model::from_urdf_str(&nested(max), &deep).is_ok());
}

#[test]
fn size_node_and_joint_limits_name_the_limit_and_the_value() {
    let urdf = one_joint("continuous", "");
    let small = |limits: UrdfLimits| Model::from_urdf_str(&urdf, &with_limits(limits));
    let d = UrdfLimits::default();
    assert!(small(d).is_ok());
    match small(UrdfLimits {
        max_bytes: 100,
        ..d
    }) {
        Err(ModelError::TooLarge { limit, found }) => {
            assert_eq!((limit, found), (100, urdf.len() as u64));
        }
        r => panic!("{:?}", r.map(|m| m.nv())),
    }
    // robot, 2 links, joint, parent, child = 6 elements; 3 + 2 + 1 + 1 = 7 attributes (names,
    // type, links): 13 nodes.
    assert!(small(UrdfLimits { max_nodes: 13, ..d }).is_ok());
    assert!(matches!(
        small(UrdfLimits { max_nodes: 12, ..d }),
        Err(ModelError::TooManyNodes { limit: 12, line: 2 })
    ));
    match small(UrdfLimits { max_joints: 0, ..d }) {
        Err(e @ ModelError::TooMany { .. }) => {
            assert!(matches!(
                e,
                ModelError::TooMany {
                    what: "joint",
                    limit: 0,
                    found: 1
                }
            ));
            assert!(e.to_string().contains("max_joints"), "{e}");
        }
        r => panic!("{:?}", r.map(|m| m.nv())),
    }
    // Links are limited to one more than joints (a tree), so a flood of links is refused too.
    let links = format!(
        r#"<robot name="r">{}</robot>"#,
        (0..12)
            .map(|i| format!(r#"<link name="l{i}"/>"#))
            .collect::<String>()
    );
    assert!(matches!(
        Model::from_urdf_str(
            &links,
            &with_limits(UrdfLimits {
                max_joints: 10,
                ..d
            })
        ),
        Err(ModelError::TooMany {
            what: "link",
            limit: 11,
            found: 12
        })
    ));
}

#[test]
fn file_size_is_checked_before_reading() {
    let path = std::env::temp_dir().join(format!("loadshare-big-{}.urdf", std::process::id()));
    std::fs::write(&path, one_joint("continuous", "")).unwrap();
    let options = with_limits(UrdfLimits {
        max_bytes: 10,
        ..UrdfLimits::default()
    });
    let e = Model::from_urdf_file(&path, &options).unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert!(
        matches!(e.cause(), ModelError::TooLarge { limit: 10, .. }),
        "{e}"
    );
    assert!(e.to_string().contains(&path.display().to_string()), "{e}");
}

#[test]
fn magnitude_bounds_name_the_element_and_attribute() {
    let inertia = r#"<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#;
    let cases = [
        (
            with_inertial(&format!(r#"<origin xyz="1e200 0 0"/><mass value="1"/>{inertia}"#)),
            "link \"b\" <inertial> <origin>",
            "xyz",
        ),
        (
            with_inertial(&format!(r#"<mass value="1e308"/>{inertia}"#)),
            "link \"b\" <inertial> <mass>",
            "value",
        ),
        (
            with_inertial(
                r#"<mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1e308" iyz="1e308" izz="1e308"/>"#,
            ),
            "link \"b\" <inertial> <inertia>",
            "iyy",
        ),
        (
            one_joint("revolute", r#"<origin xyz="0 -2e6 0"/>"#),
            "joint \"j\" <origin>",
            "xyz",
        ),
        (
            one_joint("continuous", r#"<axis xyz="1e200 1e200 0"/>"#),
            "joint \"j\" <axis>",
            "xyz",
        ),
        (
            one_joint("revolute", "").replace(
                r#"<link name="a"/>"#,
                r#"<link name="a"><collision><geometry><sphere radius="1e7"/></geometry></collision></link>"#,
            ),
            "link \"a\" <collision> <geometry> <sphere>",
            "radius",
        ),
    ];
    for (urdf, element, attribute) in cases {
        match err(&urdf) {
            ref e @ ModelError::OutOfRange {
                element: ref el,
                attribute: ref a,
                ..
            } => {
                assert_eq!((el.as_str(), a.as_str()), (element, attribute), "{urdf}");
                assert!(e.to_string().contains("|x| <= 1e"), "{e}");
            }
            e => panic!("{urdf}: {e}"),
        }
    }
    // On the bound loads; limits may be "unlimited" sentinels of any finite size.
    let at_bound = with_inertial(&format!(
        r#"<origin xyz="1e6 -1e6 0"/><mass value="1e9"/>{inertia}"#
    ))
    .replace(
        r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        r#"<limit lower="-1e16" upper="1e16" effort="1e30" velocity="1e30"/>"#,
    );
    let m = Model::from_urdf_str(&at_bound, &Default::default()).unwrap();
    assert_eq!(
        (m.joints[0].limits.lower, m.joints[0].limits.effort),
        (-1e16, 1e30)
    );
}

/// Issue #14: `<visual>`s are loaded for the replay: placed like collisions (through fixed
/// joints onto the carrying joint), coloured by an inline `<color>` or a named `<material>` of
/// the robot, and skipped with a diagnostic, never an error, when they cannot be read.
#[test]
fn visuals_are_loaded_placed_and_coloured() {
    let urdf = r#"<robot name="v">
  <material name="blue"><color rgba="0.1 0.2 0.9 1"/></material>
  <material name="texture_only"><texture filename="t.png"/></material>
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <visual name="body"><origin xyz="0 0 0.5"/><geometry><box size="0.1 0.2 0.3"/></geometry><material name="blue"/></visual>
    <visual><geometry><cylinder radius="0.05" length="0.4"/></geometry><material name="red"><color rgba="1.5 0 0 0.5"/></material></visual>
    <visual><geometry><sphere radius="0.1"/></geometry><material name="texture_only"/></visual>
    <visual><geometry><capsule radius="0.1" length="0.2"/></geometry></visual>
    <visual><origin xyz="0 0 0"/></visual>
  </link>
  <link name="tool">
    <visual><geometry><sphere radius="0.02"/></geometry><material name="unknown"/></visual>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz="0 0 1"/></joint>
</robot>"#;
    let m = Model::from_urdf_str(urdf, &Default::default()).unwrap();
    assert_eq!(m.visuals.len(), 4, "{:?}", m.visuals);
    let body = &m.visuals[0];
    assert_eq!(
        (body.link.as_str(), body.name.as_deref()),
        ("arm", Some("body"))
    );
    assert_eq!(body.parent_joint, Some(0));
    assert_eq!(body.placement.translation, Vector3::new(0.0, 0.0, 0.5));
    assert_eq!(body.rgba, Some([0.1, 0.2, 0.9, 1.0]));
    // Inline colour wins over the name, entries clamped to 0…1.
    assert_eq!(m.visuals[1].rgba, Some([1.0, 0.0, 0.0, 0.5]));
    // A material without a colour, and an unknown name, give none.
    assert_eq!(m.visuals[2].rgba, None);
    let tool = &m.visuals[3];
    assert_eq!((tool.link.as_str(), tool.parent_joint), ("tool", Some(0)));
    assert_eq!(tool.placement.translation, Vector3::new(0.0, 0.0, 1.0));
    assert_eq!(tool.rgba, None);
    // The capsule and the visual without geometry are skipped with a diagnostic each.
    let skipped: Vec<&str> = m
        .diagnostics
        .iter()
        .filter(|d| d.message.starts_with("<visual>"))
        .map(|d| d.message.as_str())
        .collect();
    assert_eq!(skipped.len(), 2, "{skipped:?}");
    assert!(
        skipped[0].contains("<capsule> is not supported"),
        "{skipped:?}"
    );
    assert!(skipped[1].contains("without a shape"), "{skipped:?}");
    // A locked joint keeps each visual on its carrier (as collisions).
    let locked = m.reduced(&[("j", 0.0)]).unwrap();
    assert_eq!(locked.visuals.len(), 4);
    assert!(locked.visuals.iter().all(|v| v.parent_joint.is_none()));
}
