//! Closed-form oracles (planar arms), inverse kinematics, differential kinematics and input
//! validation.

use loadshare_dynamics::*;
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3, Vector6};
use proptest::prelude::*;

/// Heap allocations of this thread so far, to check that the algorithms allocate nothing after
/// `Data::new` (tests run on parallel threads, hence the per-thread count).
fn allocations() -> usize {
    alloc_counter::thread_allocations()
}

const L1: f64 = 0.7;
const L2: f64 = 0.45;
const LC1: f64 = 0.3;
const LC2: f64 = 0.2;
const M1: f64 = 2.0;
const M2: f64 = 1.3;
const I1: f64 = 0.025;
const I2: f64 = 0.015;

/// A planar 2R arm in the x–y plane (axes +z), rods with centres of mass on the links.
fn two_r() -> Model {
    let urdf = format!(
        r#"<robot name="two_r">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="10" velocity="5"/></joint>
  <link name="l1"><inertial><origin xyz="{LC1} 0 0"/><mass value="{M1}"/>
    <inertia ixx="0.01" iyy="0.02" izz="{I1}" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="{L1} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="10" velocity="5"/></joint>
  <link name="l2"><inertial><origin xyz="{LC2} 0 0"/><mass value="{M2}"/>
    <inertia ixx="0.005" iyy="0.012" izz="{I2}" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="tip_joint" type="fixed"><parent link="l2"/><child link="tip"/>
    <origin xyz="{L2} 0 0"/></joint>
  <link name="tip"/>
</robot>"#
    );
    Model::from_urdf_str(&urdf, &Default::default()).expect("2R arm")
}

fn asset(name: &str) -> Model {
    Model::from_urdf_file(
        format!("{}/../../assets/urdf/{name}", env!("CARGO_MANIFEST_DIR")),
        &Default::default(),
    )
    .expect("asset loads")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Textbook 2R dynamics (Spong, Hutchinson & Vidyasagar, *Robot Modeling and Control*,
    /// §7.4.2; gravity along −y): D, C (Christoffel form), G and FK/Jacobian of the tip.
    #[test]
    fn two_r_matches_closed_form(q1 in -3.0..3.0f64, q2 in -3.0..3.0f64,
                                 v1 in -2.0..2.0f64, v2 in -2.0..2.0f64,
                                 a1 in -2.0..2.0f64, a2 in -2.0..2.0f64) {
        let m = two_r();
        let mut d = Data::new(&m);
        let g = Vector3::new(0.0, -9.81, 0.0);
        let (q, qd, qdd) = ([q1, q2], [v1, v2], [a1, a2]);
        let (c2, s2) = (q2.cos(), q2.sin());
        let d11 = M1 * LC1 * LC1 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * c2) + I1 + I2;
        let d12 = M2 * (LC2 * LC2 + L1 * LC2 * c2) + I2;
        let d22 = M2 * LC2 * LC2 + I2;
        let dm = DMatrix::from_row_slice(2, 2, &[d11, d12, d12, d22]);
        let h = -M2 * L1 * LC2 * s2;
        let cm = DMatrix::from_row_slice(2, 2, &[h * v2, h * (v1 + v2), -h * v1, 0.0]);
        let gn = 9.81;
        let g1 = (M1 * LC1 + M2 * L1) * gn * q1.cos() + M2 * LC2 * gn * (q1 + q2).cos();
        let g2 = M2 * LC2 * gn * (q1 + q2).cos();
        let gv = DVector::from_column_slice(&[g1, g2]);
        // Same quantities by different arithmetic: 1e-12 relative to O(1) values.
        let tol = 1e-12;
        prop_assert!((crba(&m, &mut d, &q).unwrap() - &dm).norm() < tol);
        prop_assert!((coriolis_matrix(&m, &mut d, &q, &qd).unwrap() - &cm).norm() < tol);
        prop_assert!((gravity(&m, &mut d, &q, &g).unwrap() - &gv).norm() < tol * 10.0);
        let tau = &dm * DVector::from_column_slice(&qdd) + &cm * DVector::from_column_slice(&qd) + &gv;
        prop_assert!((rnea(&m, &mut d, &q, &qd, &qdd, &g, &[]).unwrap() - &tau).norm() < tol * 10.0);
        let tip = m.frame_id("tip").unwrap();
        forward_kinematics(&m, &mut d, &q).unwrap();
        let x = frame_placement(&m, &d, tip).unwrap();
        let (c1, s1, c12, s12) = (q1.cos(), q1.sin(), (q1 + q2).cos(), (q1 + q2).sin());
        let p = Vector3::new(L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0.0);
        prop_assert!((x.translation - p).norm() < tol);
        prop_assert!((x.rotation - Rotation3::from_axis_angle(&Vector3::z_axis(), q1 + q2).matrix()).norm() < tol);
        let j = frame_jacobian(&m, &mut d, &q, tip, None, ReferenceFrame::LocalWorldAligned).unwrap();
        let expected = DMatrix::from_row_slice(6, 2, &[
            -L1 * s1 - L2 * s12, -L2 * s12,
            L1 * c1 + L2 * c12, L2 * c12,
            0.0, 0.0,
            0.0, 0.0,
            0.0, 0.0,
            1.0, 1.0,
        ]);
        prop_assert!((j - expected).norm() < tol);
        // Drift: tip acceleration with q̈ = 0 is −ω² r for each link's contribution.
        let jd = frame_jdot_qd(&m, &mut d, &q, &qd, tip).unwrap();
        let w1 = v1;
        let w12 = v1 + v2;
        let acc = Vector3::new(
            -L1 * c1 * w1 * w1 - L2 * c12 * w12 * w12,
            -L1 * s1 * w1 * w1 - L2 * s12 * w12 * w12,
            0.0,
        );
        prop_assert!((jd.fixed_rows::<3>(0) - acc).norm() < tol * 10.0);
        prop_assert!(jd.fixed_rows::<3>(3).norm() < tol);
        // ABA solves D q̈ = τ − C q̇ − G.
        let qdd_fd = aba(&m, &mut d, &q, &qd, tau.as_slice(), &g).unwrap();
        prop_assert!((qdd_fd - DVector::from_column_slice(&qdd)).norm() < 1e-9);
    }

    /// IK on the UR5 asset: a pose reached by a random regular configuration is found again
    /// from a perturbed start, within the limits, to the tolerance.
    #[test]
    fn ik_reaches_reachable_ur5_poses(qs in prop::collection::vec(-2.5..2.5f64, 6),
                                      dq in prop::collection::vec(-0.1..0.1f64, 6)) {
        let m = asset("ur5.urdf");
        let mut d = Data::new(&m);
        let tool = m.frame_id("tool0").unwrap();
        // Local method: the target configuration must be regular (at a singular one, e.g. the
        // elbow straight, a start nearby can sit on a stationary point Jᵀ e = 0 with e ≠ 0).
        let j = frame_jacobian(&m, &mut d, &qs, tool, None, ReferenceFrame::LocalWorldAligned).unwrap().clone();
        prop_assume!(smallest_singular_value(&j) > 0.05);
        forward_kinematics(&m, &mut d, &qs).unwrap();
        let target = frame_placement(&m, &d, tool).unwrap();
        let q0: Vec<f64> = qs.iter().zip(&dq).map(|(a, b)| a + b).collect();
        let settings = IkSettings::default();
        let q = inverse_kinematics(&m, &mut d, tool, &target, &q0, &settings).unwrap();
        for (qi, j) in q.iter().zip(&m.joints) {
            prop_assert!(*qi >= j.limits.lower && *qi <= j.limits.upper);
        }
        forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
        let x = frame_placement(&m, &d, tool).unwrap();
        // The stopping rule is |[Δp; Δθ]| ≤ tolerance (1e-10).
        prop_assert!(pose_error(&target, &x).norm() <= settings.tolerance);
    }

    /// Differential kinematics on the UR5 (6 DoF): J q̇ reproduces the twist, J q̈ + J̇ q̇ the
    /// acceleration, away from singularities.
    #[test]
    fn diffkin_inverts_jacobian_ur5(q in prop::collection::vec(-2.5..2.5f64, 6),
                                    qd in prop::collection::vec(-1.0..1.0f64, 6),
                                    t in prop::array::uniform6(-1.0..1.0f64)) {
        let m = asset("ur5.urdf");
        let mut d = Data::new(&m);
        let tool = m.frame_id("tool0").unwrap();
        let twist = Vector6::from_row_slice(&t);
        let j = frame_jacobian(&m, &mut d, &q, tool, None, ReferenceFrame::LocalWorldAligned).unwrap().clone();
        let sigma = smallest_singular_value(&j);
        prop_assume!(sigma > 1e-3);
        let v = joint_velocity_from_twist(&m, &mut d, &q, tool, &twist, None, 1e-6).unwrap();
        // Residual of a linear solve: ε·cond(J)·|v| with cond ≤ |J|/1e-3.
        prop_assert!((&j * &v - twist).norm() <= 1e-11 * (1.0 + v.norm()) / sigma);
        let a = joint_acceleration_from_frame_acceleration(&m, &mut d, &q, &qd, tool, &twist, None, 1e-6).unwrap();
        let drift = frame_jdot_qd(&m, &mut d, &q, &qd, tool).unwrap();
        prop_assert!((&j * &a + drift - twist).norm() <= 1e-11 * (1.0 + a.norm()) / sigma);
    }

    /// Redundant arm (Panda's 7 arm joints + 2 fingers; the hand frame is moved by 7): the
    /// weighted pseudo-inverse solution equals the KKT solution of
    /// min q̇ᵀ W q̇ subject to J q̇ = v (an independent linear system).
    #[test]
    fn weighted_pseudo_inverse_is_weighted_min_norm(q in prop::collection::vec(-1.5..1.5f64, 9),
                                                    w in prop::collection::vec(0.2..5.0f64, 9),
                                                    t in prop::array::uniform6(-1.0..1.0f64)) {
        let m = asset("panda.urdf");
        let n = m.nv();
        let mut d = Data::new(&m);
        let hand = m.frame_id("panda_hand").unwrap();
        let mut q = q;
        clamp_to_limits(&m, &mut q);
        let twist = Vector6::from_row_slice(&t);
        let j = frame_jacobian(&m, &mut d, &q, hand, None, ReferenceFrame::LocalWorldAligned).unwrap().clone();
        let sigma_min = smallest_singular_value(&j);
        prop_assume!(sigma_min > 1e-3);
        let sigma_max = j.clone().svd(false, false).singular_values.max();
        let v = joint_velocity_from_twist(&m, &mut d, &q, hand, &twist, Some(&w), 1e-6).unwrap();
        let mut kkt = DMatrix::zeros(n + 6, n + 6);
        for i in 0..n {
            kkt[(i, i)] = w[i];
        }
        kkt.view_mut((0, n), (n, 6)).copy_from(&j.transpose());
        kkt.view_mut((n, 0), (6, n)).copy_from(&j);
        let mut rhs = DVector::zeros(n + 6);
        rhs.rows_mut(n, 6).copy_from(&twist);
        let sol = kkt.lu().solve(&rhs).unwrap();
        // Both solves lose accuracy with the conditioning of J W⁻¹ Jᵀ, at most
        // κ(J)²·(w_max/w_min): bound 1e-14 times that (≥ 100 ulps of headroom).
        let w_ratio = w.iter().cloned().fold(0.0, f64::max) / w.iter().cloned().fold(f64::INFINITY, f64::min);
        let kappa = sigma_max / sigma_min;
        let tol = 1e-14 * kappa * kappa * w_ratio;
        prop_assert!((&v - sol.rows(0, n)).norm() <= tol * (1.0 + v.norm()), "{} vs {}", v, sol.rows(0, n));
        prop_assert!((&j * &v - twist).norm() <= tol * (1.0 + v.norm()));
    }
}

#[test]
fn ik_respects_limits_and_reports_non_convergence() {
    let m = two_r();
    let mut d = Data::new(&m);
    let tip = m.frame_id("tip").unwrap();
    // Out of reach (|p| > L1 + L2): the arm stretches towards it and gives up.
    let target = Placement {
        rotation: Matrix3::identity(),
        translation: Vector3::new(2.0, 0.0, 0.0),
    };
    let settings = IkSettings {
        max_iterations: 50,
        ..IkSettings::default()
    };
    match inverse_kinematics(&m, &mut d, tip, &target, &[0.3, 0.2], &settings) {
        Err(IkError::NotConverged {
            iterations,
            residual,
            frame,
        }) => {
            assert_eq!(iterations, 50);
            assert_eq!(frame, "tip");
            // At best the arm is stretched along x: the distance left is 2 − (L1 + L2).
            assert!(residual >= 2.0 - (L1 + L2) - 1e-9, "residual {residual}");
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
    // A start outside the limits is clamped into them; every iterate stays inside.
    let target = Placement {
        rotation: *Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5).matrix(),
        translation: Vector3::new(
            L1 * 0.2f64.cos() + L2 * 0.5f64.cos(),
            L1 * 0.2f64.sin() + L2 * 0.5f64.sin(),
            0.0,
        ),
    };
    let q = inverse_kinematics(
        &m,
        &mut d,
        tip,
        &target,
        &[5.0, -5.0],
        &IkSettings::default(),
    )
    .unwrap();
    assert!(
        (q[0] - 0.2).abs() < 1e-8 && (q[1] - 0.3).abs() < 1e-8,
        "{q}"
    );
    let bad = IkSettings {
        damping: -1.0,
        ..IkSettings::default()
    };
    assert!(matches!(
        inverse_kinematics(&m, &mut d, tip, &target, &[0.0, 0.0], &bad),
        Err(IkError::InvalidSettings(_))
    ));
}

#[test]
fn singular_configuration_is_a_typed_error() {
    let m = asset("ur5.urdf");
    let mut d = Data::new(&m);
    let tool = m.frame_id("tool0").unwrap();
    // wrist_2 = 0 aligns the wrist_1 and wrist_3 axes: a wrist singularity.
    let q = [0.3, -1.0, 1.2, -0.4, 0.0, 0.7];
    let twist = Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.0);
    match joint_velocity_from_twist(&m, &mut d, &q, tool, &twist, None, 1e-6) {
        Err(DiffKinError::Singular {
            sigma_min,
            threshold,
            frame,
        }) => {
            assert!(sigma_min < 1e-9, "{sigma_min}");
            assert_eq!(threshold, 1e-6);
            assert_eq!(frame, "tool0");
        }
        other => panic!("expected Singular, got {other:?}"),
    }
    // The planar 2R tip has only 2 joints: no 6-D twist can be followed.
    let m2 = two_r();
    let mut d2 = Data::new(&m2);
    let tip = m2.frame_id("tip").unwrap();
    assert!(matches!(
        joint_velocity_from_twist(&m2, &mut d2, &[0.1, 0.2], tip, &twist, None, 1e-6),
        Err(DiffKinError::Singular { sigma_min, .. }) if sigma_min == 0.0
    ));
    assert!(matches!(
        joint_velocity_from_twist(
            &m,
            &mut d,
            &[0.3, -1.0, 1.2, -0.4, 0.9, 0.7],
            tool,
            &twist,
            Some(&[1.0, 1.0, -1.0, 1.0, 1.0, 1.0]),
            1e-6
        ),
        Err(DiffKinError::InvalidWeight { index: 2, .. })
    ));
}

#[test]
fn bad_dimensions_are_typed_errors() {
    let m = asset("ur5.urdf");
    let mut d = Data::new(&m);
    let g = Vector3::new(0.0, 0.0, -9.81);
    let q = [0.0; 6];
    let short = [0.0; 5];
    assert!(matches!(
        rnea(&m, &mut d, &q, &short, &q, &g, &[]),
        Err(DimensionError::Length {
            argument: "qd",
            expected: 6,
            got: 5,
            ..
        })
    ));
    assert!(matches!(
        aba(&m, &mut d, &q, &q, &short, &g),
        Err(DimensionError::Length {
            argument: "tau",
            ..
        })
    ));
    assert!(matches!(
        crba(&m, &mut d, &short),
        Err(DimensionError::Length { argument: "q", .. })
    ));
    let nf = m.frames.len();
    assert!(matches!(
        frame_jacobian(&m, &mut d, &q, FrameId::new(nf), None, ReferenceFrame::Local),
        Err(DimensionError::Frame { index, count, .. }) if index == nf && count == nf
    ));
    assert!(matches!(
        rnea(
            &m,
            &mut d,
            &q,
            &q,
            &q,
            &g,
            &[ExternalWrench {
                frame: FrameId::new(nf + 3),
                wrench: Vector6::zeros()
            }]
        ),
        Err(DimensionError::Frame { .. })
    ));
    let other = two_r();
    let mut d2 = Data::new(&other);
    assert!(matches!(
        forward_kinematics(&m, &mut d2, &q),
        Err(DimensionError::DataMismatch {
            data: 2,
            expected: 6,
            ..
        })
    ));
    // A frame welded to the world has a zero Jacobian and zero drift.
    let base = m.frame_id("base_link").unwrap();
    assert_eq!(
        frame_jacobian(
            &m,
            &mut d,
            &q,
            base,
            None,
            ReferenceFrame::LocalWorldAligned
        )
        .unwrap()
        .norm(),
        0.0
    );
    assert_eq!(
        frame_jdot_qd(&m, &mut d, &q, &q, base).unwrap(),
        Vector6::zeros()
    );
}

#[test]
fn hot_paths_allocate_nothing() {
    for (file, frame) in [("ur5.urdf", "tool0"), ("panda.urdf", "panda_hand")] {
        let m = asset(file);
        let n = m.nv();
        let f = m.frame_id(frame).unwrap();
        let mut d = Data::new(&m);
        let g = Vector3::new(0.0, 0.0, -9.81);
        let q: Vec<f64> = (0..n).map(|i| 0.1 * i as f64 - 0.3).collect();
        let v: Vec<f64> = (0..n).map(|i| 0.2 - 0.05 * i as f64).collect();
        let ext = [ExternalWrench {
            frame: f,
            wrench: Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3),
        }];
        let before = allocations();
        for _ in 0..3 {
            forward_kinematics(&m, &mut d, &q).unwrap();
            frame_placement(&m, &d, f).unwrap();
            frame_jacobian(
                &m,
                &mut d,
                &q,
                f,
                Some(Vector3::new(0.0, 0.0, 0.1)),
                ReferenceFrame::Local,
            )
            .unwrap();
            frame_jacobian_from_fk(&m, &mut d, f, None, ReferenceFrame::LocalWorldAligned).unwrap();
            frame_jdot_qd(&m, &mut d, &q, &v, f).unwrap();
            rnea(&m, &mut d, &q, &v, &v, &g, &ext).unwrap();
            gravity(&m, &mut d, &q, &g).unwrap();
            nonlinear(&m, &mut d, &q, &v, &g).unwrap();
            crba(&m, &mut d, &q).unwrap();
            coriolis_matrix(&m, &mut d, &q, &v).unwrap();
            aba(&m, &mut d, &q, &v, &v, &g).unwrap();
        }
        assert_eq!(
            allocations() - before,
            0,
            "{file}: the algorithms allocated"
        );
    }
}

/// `smallest_singular_value` on Jacobians built with known singular values
/// (`J = U [diag(s) 0] Vᵀ`, U and V random orthogonal), including nearly singular ones, where
/// the singularity check matters most.
#[test]
fn smallest_singular_value_matches_constructed_spectrum() {
    let mut seed = 7u64;
    let mut rnd = move || {
        // xorshift64*: deterministic, no dependency.
        seed ^= seed >> 12;
        seed ^= seed << 25;
        seed ^= seed >> 27;
        (seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for (n, s_min) in [(6, 1e-1), (6, 1e-4), (7, 1e-6), (9, 3e-3)] {
        let u = DMatrix::from_fn(6, 6, |_, _| rnd()).qr().q();
        let v = DMatrix::from_fn(n, n, |_, _| rnd()).qr().q();
        let mut s = DMatrix::zeros(6, n);
        let values = [2.0, 1.5, 1.0, 0.7, 0.3, s_min];
        for (k, &x) in values.iter().enumerate() {
            s[(k, k)] = x;
        }
        let j = &u * s * v.transpose();
        let got = smallest_singular_value(&j);
        assert!(
            (got - s_min).abs() <= 1e-9,
            "n = {n}: σ_min = {got:e}, constructed {s_min:e}"
        );
    }
    // Fewer than 6 joints: never full row rank.
    assert_eq!(
        smallest_singular_value(&DMatrix::from_element(6, 5, 1.0)),
        0.0
    );
}
