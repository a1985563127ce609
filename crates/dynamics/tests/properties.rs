//! Property tests of the dynamics algorithms on random models: random trees of 1–8 joints
//! (revolute, continuous, prismatic; axes x, y, z, −x/−y/−z and general), random placements,
//! random positive-definite body inertias (satisfying the triangle inequality), random states
//! and gravity. Each property relates two *different* algorithms or an algorithm and a finite
//! difference of another, so none of them holds by construction.
//!
//! Tolerances: all quantities are O(1)–O(100) in SI units here (masses 0.1–5 kg, lengths
//! ≤ 0.5 m per joint, speeds ≤ 2 rad/s); the reason for each bound is given at the assertion.

use loadshare_dynamics::*;
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3, Vector6};
use proptest::prelude::*;
use std::f64::consts::PI;

const N_MAX: usize = 8;

#[derive(Clone, Debug)]
struct JointSpec {
    kind: u8,
    axis: u8,
    axis_vec: [f64; 3],
    rpy: [f64; 3],
    xyz: [f64; 3],
    parent: f64,
    mass: f64,
    com: [f64; 3],
    moments: [f64; 3],
    inertia_rpy: [f64; 3],
    frame_rpy: [f64; 3],
    frame_xyz: [f64; 3],
}

fn joint_spec() -> impl Strategy<Value = JointSpec> {
    let kin = (
        0u8..3,
        0u8..7,
        prop::array::uniform3(-1.0..1.0f64),
        prop::array::uniform3(-PI..PI),
        prop::array::uniform3(-0.5..0.5f64),
        0.0..1.0f64,
    );
    let dynamic = (
        0.1..5.0f64,
        prop::array::uniform3(-0.3..0.3f64),
        prop::array::uniform3(0.002..0.2f64),
        prop::array::uniform3(-PI..PI),
        prop::array::uniform3(-PI..PI),
        prop::array::uniform3(-0.3..0.3f64),
    );
    (kin, dynamic).prop_map(
        |(
            (kind, axis, axis_vec, rpy, xyz, parent),
            (mass, com, moments, inertia_rpy, frame_rpy, frame_xyz),
        )| JointSpec {
            kind,
            axis,
            axis_vec,
            rpy,
            xyz,
            parent,
            mass,
            com,
            moments,
            inertia_rpy,
            frame_rpy,
            frame_xyz,
        },
    )
}

fn rot(rpy: &[f64; 3]) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix()
}

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Build a model: joint 0 is a root; joint i > 0 is a root with probability 0.1, otherwise its
/// parent is uniform among 0..i. Every joint carries one frame at a random placement; frame
/// `n` is welded to the world.
fn build_model(specs: &[JointSpec]) -> Model {
    let mut joints = Vec::new();
    let mut bodies = Vec::new();
    let mut frames = Vec::new();
    for (i, s) in specs.iter().enumerate() {
        let parent = if i == 0 || s.parent < 0.1 {
            None
        } else {
            Some(
                (((s.parent - 0.1) / 0.9) * i as f64)
                    .floor()
                    .min((i - 1) as f64) as usize,
            )
        };
        let general = v3(&s.axis_vec);
        let axis = match s.axis {
            0 => Axis::X,
            1 => Axis::Y,
            2 => Axis::Z,
            3 => Axis::Other(-Vector3::x()),
            4 => Axis::Other(-Vector3::z()),
            _ if general.norm() > 0.1 => Axis::Other(general.normalize()),
            _ => Axis::Other(Vector3::new(1.0, 1.0, 1.0).normalize()),
        };
        let joint_type = match s.kind {
            0 => JointType::Revolute,
            1 => JointType::Continuous,
            _ => JointType::Prismatic,
        };
        joints.push(Joint {
            name: format!("j{i}"),
            joint_type,
            parent,
            placement: Placement {
                rotation: rot(&s.rpy),
                translation: v3(&s.xyz),
            },
            axis,
            limits: JointLimits {
                lower: -PI,
                upper: PI,
                velocity: f64::INFINITY,
                effort: f64::INFINITY,
            },
            damping: 0.0,
            friction: 0.0,
            child_link: format!("l{i}"),
            mimic_of: None,
        });
        // Principal moments from positive second moments (s_x, s_y, s_z): I_xx = s_y + s_z, …
        // satisfy the triangle inequality and are positive definite.
        let m = v3(&s.moments);
        let principal = Matrix3::from_diagonal(&Vector3::new(m.y + m.z, m.x + m.z, m.x + m.y));
        let r = rot(&s.inertia_rpy);
        bodies.push(Inertia {
            mass: s.mass,
            com: v3(&s.com),
            inertia: r * principal * r.transpose(),
        });
        frames.push(Frame {
            name: format!("f{i}"),
            kind: FrameKind::Link,
            parent_joint: Some(i),
            placement: Placement {
                rotation: rot(&s.frame_rpy),
                translation: v3(&s.frame_xyz),
            },
        });
    }
    frames.push(Frame {
        name: "world_frame".into(),
        kind: FrameKind::Link,
        parent_joint: None,
        placement: Placement {
            rotation: rot(&[0.1, 0.2, 0.3]),
            translation: Vector3::new(0.1, -0.2, 0.3),
        },
    });
    let n = joints.len();
    let mut subtree_end: Vec<usize> = (1..=n).collect();
    for i in (0..n).rev() {
        if let Some(p) = joints[i].parent {
            subtree_end[p] = subtree_end[p].max(subtree_end[i]);
        }
    }
    // Start from a loaded one-link model so that fields this test does not care about (and
    // fields added later) keep valid values, then install the random tree.
    let mut model = Model::from_urdf_str(
        r#"<robot name="random"><link name="base"/></robot>"#,
        &Default::default(),
    )
    .expect("one-link URDF");
    model.joints = joints;
    model.bodies = bodies;
    model.universe_inertia = Inertia::zero();
    model.subtree_end = subtree_end;
    model.frames = frames;
    model
}

#[derive(Clone, Debug)]
struct Case {
    model: Model,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    gravity: Vector3<f64>,
    wrench: Vector6<f64>,
    frame: FrameId,
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::collection::vec(joint_spec(), 1..=N_MAX),
        prop::collection::vec(-PI..PI, N_MAX),
        prop::collection::vec(-2.0..2.0f64, N_MAX),
        prop::collection::vec(-2.0..2.0f64, N_MAX),
        prop::array::uniform3(-10.0..10.0f64),
        prop::array::uniform6(-5.0..5.0f64),
        0usize..=N_MAX,
    )
        .prop_map(|(specs, q, qd, qdd, g, w, frame)| {
            let n = specs.len();
            let model = build_model(&specs);
            Case {
                frame: FrameId::new(frame.min(model.frames.len() - 1)),
                model,
                q: q[..n].to_vec(),
                qd: qd[..n].to_vec(),
                qdd: qdd[..n].to_vec(),
                gravity: v3(&g),
                wrench: Vector6::from_row_slice(&w),
            }
        })
}

fn dv(x: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(x)
}

fn axpy(x: &[f64], h: f64, d: &[f64]) -> Vec<f64> {
    x.iter().zip(d).map(|(a, b)| a + h * b).collect()
}

fn frame_pose(model: &Model, data: &mut Data, q: &[f64], frame: FrameId) -> Placement {
    forward_kinematics(model, data, q).unwrap();
    frame_placement(model, data, frame).unwrap()
}

/// Kinetic energy ½ q̇ᵀ D(q) q̇ (J) from CRBA, potential energy −Σ m_k g·c_k (J) from FK.
fn energies(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], g: &Vector3<f64>) -> (f64, f64) {
    let v = dv(qd);
    let ke = 0.5 * v.dot(&(crba(model, data, q).unwrap() * &v));
    forward_kinematics(model, data, q).unwrap();
    let pe: f64 = model
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| -b.mass * g.dot(&data.world_from_joint[i].act_point(&b.com)))
        .sum();
    (ke, pe)
}

fn vee_rotation_rate(dr: &Matrix3<f64>, r: &Matrix3<f64>) -> Vector3<f64> {
    // ω̂ = Ṙ Rᵀ (world angular velocity); take the skew part's vector.
    let w = dr * r.transpose();
    Vector3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    ) * 0.5
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// D(q) is symmetric positive definite, and each column is RNEA's response to a unit q̈
    /// (no gravity, no velocity): two independent algorithms.
    #[test]
    fn mass_matrix_spd_and_matches_rnea(c in case()) {
        let (m, n) = (&c.model, c.q.len());
        let mut d = Data::new(m);
        let dm = crba(m, &mut d, &c.q).unwrap().clone();
        prop_assert!((&dm - dm.transpose()).norm() <= 1e-12 * (1.0 + dm.norm()));
        let eig = dm.clone().symmetric_eigen();
        // Every body has mass ≥ 0.1 kg and principal moments ≥ 0.004 kg·m², and each joint
        // moves its own body, so D is positive definite (the eigenvalue is strictly positive;
        // 1e-12 is far above round-off on a matrix of norm ≤ ~1e3).
        prop_assert!(eig.eigenvalues.min() > 1e-12 * dm.norm(), "eigenvalues {}", eig.eigenvalues);
        let zero = vec![0.0; n];
        let g0 = Vector3::zeros();
        for k in 0..n {
            let mut e = zero.clone();
            e[k] = 1.0;
            let col = rnea(m, &mut d, &c.q, &zero, &e, &g0, &[]).unwrap().clone();
            // Same arithmetic size on both sides: 1e-10 relative is ~1e5 ulps of headroom.
            prop_assert!((col - dm.column(k)).norm() <= 1e-10 * (1.0 + dm.norm()));
        }
    }

    /// RNEA = D q̈ + C q̇ + G, with C from the Coriolis-matrix algorithm and G from `gravity`;
    /// and `nonlinear` = C q̇ + G.
    #[test]
    fn rnea_is_d_qdd_plus_c_qd_plus_g(c in case()) {
        let m = &c.model;
        let mut d = Data::new(m);
        let tau = rnea(m, &mut d, &c.q, &c.qd, &c.qdd, &c.gravity, &[]).unwrap().clone();
        let dm = crba(m, &mut d, &c.q).unwrap().clone();
        let cm = coriolis_matrix(m, &mut d, &c.q, &c.qd).unwrap().clone();
        let g = gravity(m, &mut d, &c.q, &c.gravity).unwrap().clone();
        let h = nonlinear(m, &mut d, &c.q, &c.qd, &c.gravity).unwrap().clone();
        let rhs = &dm * dv(&c.qdd) + &cm * dv(&c.qd) + &g;
        // Sums of O(100) terms computed in different orders: 1e-10 relative to the magnitudes.
        let scale = 1.0 + tau.norm() + dm.norm() + cm.norm() + g.norm();
        prop_assert!((&tau - rhs).norm() <= 1e-10 * scale, "{} vs {}", tau, &dm * dv(&c.qdd) + &cm * dv(&c.qd) + &g);
        prop_assert!((h - (&cm * dv(&c.qd) + &g)).norm() <= 1e-10 * scale);
    }

    /// Ḋ − 2C is skew-symmetric, Ḋ by central differences of CRBA along q̇.
    #[test]
    fn d_dot_minus_two_c_is_skew(c in case()) {
        let m = &c.model;
        let mut d = Data::new(m);
        let h = 1e-6;
        let dp = crba(m, &mut d, &axpy(&c.q, h, &c.qd)).unwrap().clone();
        let dmn = crba(m, &mut d, &axpy(&c.q, -h, &c.qd)).unwrap().clone();
        let ddot = (dp - dmn) / (2.0 * h);
        let cm = coriolis_matrix(m, &mut d, &c.q, &c.qd).unwrap().clone();
        let nmat = &ddot - 2.0 * &cm;
        // Central difference: truncation O(h²)·|D'''| ≈ 1e-12·O(100), round-off
        // ε·|D|/h ≈ 1e-16·1e3/1e-6 = 1e-7: bound 1e-6 relative to |Ḋ| + |C| + 1.
        let scale = 1.0 + ddot.norm() + cm.norm();
        prop_assert!((&nmat + nmat.transpose()).norm() <= 1e-6 * scale, "{}", nmat);
    }

    /// C is the Christoffel-symbol Coriolis matrix (the one Pinocchio computes):
    /// `C_ij = Σ_k ½ (∂D_ij/∂q_k + ∂D_ik/∂q_j − ∂D_jk/∂q_i) q̇_k`, with ∂D/∂q_k by central
    /// differences of CRBA. (Skew-symmetry of Ḋ − 2C alone does not fix C.)
    #[test]
    fn coriolis_is_christoffel(c in case()) {
        let (m, n) = (&c.model, c.q.len());
        let mut d = Data::new(m);
        let h = 1e-6;
        let dd: Vec<DMatrix<f64>> = (0..n)
            .map(|k| {
                let mut e = vec![0.0; n];
                e[k] = 1.0;
                let p = crba(m, &mut d, &axpy(&c.q, h, &e)).unwrap().clone();
                let q = crba(m, &mut d, &axpy(&c.q, -h, &e)).unwrap().clone();
                (p - q) / (2.0 * h)
            })
            .collect();
        let christoffel = DMatrix::from_fn(n, n, |i, j| {
            (0..n)
                .map(|k| 0.5 * (dd[k][(i, j)] + dd[j][(i, k)] - dd[i][(j, k)]) * c.qd[k])
                .sum::<f64>()
        });
        let cm = coriolis_matrix(m, &mut d, &c.q, &c.qd).unwrap().clone();
        // Same finite-difference error budget as the skew test (round-off ε·|D|/h ≈ 1e-7).
        prop_assert!((&cm - &christoffel).norm() <= 1e-6 * (1.0 + cm.norm()), "{} vs {}", cm, christoffel);
    }

    /// The frame Jacobian (both reference frames, with and without a point offset) equals
    /// central finite differences of forward kinematics.
    #[test]
    fn jacobian_matches_fk_differences(c in case(), off in prop::array::uniform3(-0.3..0.3f64)) {
        let (m, n) = (&c.model, c.q.len());
        let mut d = Data::new(m);
        let off = v3(&off);
        let x0 = frame_pose(m, &mut d, &c.q, c.frame);
        let h = 1e-6;
        let mut fd = DMatrix::zeros(6, n);
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            let xp = frame_pose(m, &mut d, &axpy(&c.q, h, &e), c.frame);
            let xm = frame_pose(m, &mut d, &axpy(&c.q, -h, &e), c.frame);
            let lin = (xp.act_point(&off) - xm.act_point(&off)) / (2.0 * h);
            let ang = vee_rotation_rate(&((xp.rotation - xm.rotation) / (2.0 * h)), &x0.rotation);
            fd.fixed_view_mut::<3, 1>(0, k).copy_from(&lin);
            fd.fixed_view_mut::<3, 1>(3, k).copy_from(&ang);
        }
        let lwa = frame_jacobian(m, &mut d, &c.q, c.frame, Some(off), ReferenceFrame::LocalWorldAligned).unwrap().clone();
        // Central differences of O(1) functions: truncation O(h²) ≈ 1e-12, round-off
        // ε/h ≈ 1e-10: 1e-7 absolute is ample and still catches any wrong column.
        prop_assert!((&lwa - &fd).norm() <= 1e-7 * (1.0 + fd.norm()), "J {} FD {}", lwa, fd);
        let local = frame_jacobian(m, &mut d, &c.q, c.frame, Some(off), ReferenceFrame::Local).unwrap().clone();
        let rt = x0.rotation.transpose();
        let mut fd_local = fd.clone();
        for k in 0..n {
            let l = rt * fd.fixed_view::<3, 1>(0, k);
            let a = rt * fd.fixed_view::<3, 1>(3, k);
            fd_local.fixed_view_mut::<3, 1>(0, k).copy_from(&l);
            fd_local.fixed_view_mut::<3, 1>(3, k).copy_from(&a);
        }
        prop_assert!((&local - &fd_local).norm() <= 1e-7 * (1.0 + fd.norm()));
        // The no-recompute variant after forward kinematics gives the same matrix.
        forward_kinematics(m, &mut d, &c.q).unwrap();
        let again = frame_jacobian_from_fk(m, &mut d, c.frame, None, ReferenceFrame::LocalWorldAligned).unwrap().clone();
        let origin = frame_jacobian(m, &mut d, &c.q, c.frame, None, ReferenceFrame::LocalWorldAligned).unwrap().clone();
        prop_assert!((again - origin).norm() <= 1e-14 * (1.0 + fd.norm()));
    }

    /// J̇ q̇ (the drift) equals the central difference of J(q) q̇ along q(t) = q + t q̇.
    #[test]
    fn jdot_qd_matches_difference_of_j_qd(c in case()) {
        let m = &c.model;
        let mut d = Data::new(m);
        let h = 1e-6;
        let qd = dv(&c.qd);
        let jp = frame_jacobian(m, &mut d, &axpy(&c.q, h, &c.qd), c.frame, None, ReferenceFrame::LocalWorldAligned).unwrap() * &qd;
        let jm = frame_jacobian(m, &mut d, &axpy(&c.q, -h, &c.qd), c.frame, None, ReferenceFrame::LocalWorldAligned).unwrap() * &qd;
        let fd = (jp - jm) / (2.0 * h);
        let drift = frame_jdot_qd(m, &mut d, &c.q, &c.qd, c.frame).unwrap();
        // As for the Jacobian, with |q̇| ≤ 2·√8 scaling the differenced quantity: 1e-6.
        prop_assert!((DVector::from_column_slice(drift.as_slice()) - &fd).norm() <= 1e-6 * (1.0 + fd.norm()), "{} vs {}", drift, fd);
    }

    /// ABA inverts RNEA: FD(q, q̇, ID(q, q̇, q̈)) = q̈.
    #[test]
    fn aba_inverts_rnea(c in case()) {
        let m = &c.model;
        let mut d = Data::new(m);
        let tau = rnea(m, &mut d, &c.q, &c.qd, &c.qdd, &c.gravity, &[]).unwrap().clone();
        let qdd = aba(m, &mut d, &c.q, &c.qd, tau.as_slice(), &c.gravity).unwrap().clone();
        let dm = crba(m, &mut d, &c.q).unwrap().clone();
        let eig = dm.symmetric_eigen().eigenvalues;
        let cond = eig.max() / eig.min();
        // Solving D q̈ = τ − H − G loses a factor cond(D) of accuracy: error ≲ ε·cond·|τ|/λmin.
        // Bound with 1e4 ulps of headroom.
        let bound = 1e-12 * cond * (1.0 + dv(&c.qdd).norm() + tau.norm() / eig.min());
        prop_assert!((&qdd - dv(&c.qdd)).norm() <= bound, "{} vs {:?} (cond {cond})", qdd, c.qdd);
    }

    /// External wrenches: rnea with F at a frame = rnea without + Jᵀ F (J world-aligned at the
    /// frame origin), i.e. F is what the robot applies to the environment.
    #[test]
    fn external_wrench_adds_jt_f(c in case()) {
        let m = &c.model;
        let mut d = Data::new(m);
        let free = rnea(m, &mut d, &c.q, &c.qd, &c.qdd, &c.gravity, &[]).unwrap().clone();
        let ext = [ExternalWrench { frame: c.frame, wrench: c.wrench }];
        let with = rnea(m, &mut d, &c.q, &c.qd, &c.qdd, &c.gravity, &ext).unwrap().clone();
        let j = frame_jacobian(m, &mut d, &c.q, c.frame, None, ReferenceFrame::LocalWorldAligned).unwrap().clone();
        let expected = free + j.transpose() * c.wrench;
        prop_assert!((&with - &expected).norm() <= 1e-10 * (1.0 + expected.norm()));
    }

    /// Without gravity or torque, ABA's motion conserves CRBA's kinetic energy ½ q̇ᵀ D q̇
    /// (RK4, dt = 1 ms, 100 steps).
    #[test]
    fn kinetic_energy_conserved_by_aba_rk4(c in case()) {
        let (m, n) = (&c.model, c.q.len());
        let mut d = Data::new(m);
        let g0 = Vector3::zeros();
        let zero = vec![0.0; n];
        let (e0, _) = energies(m, &mut d, &c.q, &c.qd, &g0);
        let mut q = dv(&c.q);
        let mut v = dv(&c.qd);
        let dt = 1e-3;
        let mut max_acc: f64 = 0.0;
        for _ in 0..100 {
            let mut f = |q: &DVector<f64>, v: &DVector<f64>| {
                aba(m, &mut d, q.as_slice(), v.as_slice(), &zero, &g0).unwrap().clone()
            };
            let a1 = f(&q, &v);
            let a2 = f(&(&q + &v * (dt / 2.0)), &(&v + &a1 * (dt / 2.0)));
            let v2 = &v + &a1 * (dt / 2.0);
            let a3 = f(&(&q + &v2 * (dt / 2.0)), &(&v + &a2 * (dt / 2.0)));
            let v3_ = &v + &a2 * (dt / 2.0);
            let a4 = f(&(&q + &v3_ * dt), &(&v + &a3 * dt));
            let v4 = &v + &a3 * dt;
            max_acc = max_acc.max(a1.norm());
            q += (&v + &v2 * 2.0 + &v3_ * 2.0 + &v4) * (dt / 6.0);
            v += (&a1 + &a2 * 2.0 + &a3 * 2.0 + &a4) * (dt / 6.0);
        }
        let (e1, _) = energies(m, &mut d, q.as_slice(), v.as_slice(), &g0);
        // RK4's energy error over T = 0.1 s is O(T·dt⁴·|q⁽⁵⁾|); with accelerations up to
        // `max_acc` the local time scale is τ = |q̇|/|q̈|, giving a relative drift
        // ~ T·dt⁴/τ⁵. Bound: 1e-7 relative plus that estimate (a wrong ABA or CRBA term drifts
        // by O(1) here).
        let tau_s = (dv(&c.qd).norm() + 1e-3) / (max_acc + 1e-3);
        let est = 0.1 * dt.powi(4) / tau_s.min(1.0).powi(5);
        prop_assert!((e1 - e0).abs() <= (1e-7 + 10.0 * est) * (e0 + 1e-9), "E0 {e0} E1 {e1} (max |q̈| {max_acc})");
    }

    /// Power balance: q̇ᵀ τ = d/dt (kinetic + potential energy) along the motion through
    /// (q, q̇) with acceleration q̈, where τ = RNEA(q, q̇, q̈, g); the derivative by central
    /// differences of the energies at q(±h) = q ± h q̇ + h²/2 q̈, q̇(±h) = q̇ ± h q̈.
    #[test]
    fn power_balance(c in case()) {
        let m = &c.model;
        let mut d = Data::new(m);
        let tau = rnea(m, &mut d, &c.q, &c.qd, &c.qdd, &c.gravity, &[]).unwrap().clone();
        let power = dv(&c.qd).dot(&tau);
        let h = 1e-5;
        let at = |s: f64| {
            let q: Vec<f64> = c.q.iter().zip(&c.qd).zip(&c.qdd).map(|((q, v), a)| q + s * v + 0.5 * s * s * a).collect();
            let v = axpy(&c.qd, s, &c.qdd);
            (q, v)
        };
        let (qp, vp) = at(h);
        let (qm, vm) = at(-h);
        let (kp, pp) = energies(m, &mut d, &qp, &vp, &c.gravity);
        let (km, pm) = energies(m, &mut d, &qm, &vm, &c.gravity);
        let de = (kp + pp - km - pm) / (2.0 * h);
        // The path matches the true motion to O(h³), so the difference quotient is exact to
        // O(h²) ≈ 1e-10 (times third derivatives of O(100)); round-off ε·|E|/h ≈ 1e-16·1e3/1e-5
        // = 1e-8. Bound 1e-6 relative to the power scale.
        let scale = 1.0 + dv(&c.qd).norm() * tau.norm() + kp.abs() + pp.abs();
        prop_assert!((power - de).abs() <= 1e-6 * scale, "q̇ᵀτ {power} dE/dt {de}");
    }
}
