//! Tests of `loadshare::plan`: the object's quintic/slerp trajectory against finite differences
//! of itself and its defining values; the grip-motion formulas against finite differences of
//! the grip pose; each arm's planned `(q, q̇, q̈)` against the dynamics crate's forward
//! kinematics, Jacobian and drift (UR5-class arms on either side of the object, one with a
//! rotated base, and a Panda); that the whole-run `Plan` of a cell spec is those per-tick
//! states; the typed errors (the planner's own, and the spec errors for what the planner used to
//! check itself); and that the per-tick path allocates nothing (counted per thread with a
//! global allocator, so parallel tests do not interfere).

use std::path::PathBuf;

use loadshare::dynamics::{
    Data, DiffKinError, Geometry, IkError, Model, Placement, ReferenceFrame, exp3,
    forward_kinematics, frame_jacobian, frame_jdot_qd, frame_placement,
    joint_acceleration_from_frame_acceleration, log3, rotation_deviation,
};
use loadshare::plan::{
    ArmPlanner, ArmSettings, ArmState, GripMotion, ObjectSample, ObjectTrajectory, Plan, PlanError,
    quintic_scaling,
};
use loadshare::scenario::{ArmBuilder, CellBuilder, SpecError, Waypoint, Waypoints};
use loadshare::world::ObjectMass;
use nalgebra::{DVector, Matrix3, Vector3, Vector6};

// ---------------------------------------------------------------------------------------------
// Allocation counting (per thread, so parallel tests do not interfere).

use alloc_counter::allocations_in;

// ---------------------------------------------------------------------------------------------
// Helpers.

fn urdf(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/urdf")
        .join(name)
}

fn rot(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    exp3(&(axis.normalize() * angle))
}

fn rot_z(angle: f64) -> Matrix3<f64> {
    rot(Vector3::z(), angle)
}

fn deviation_from_rotation(r: &Matrix3<f64>) -> f64 {
    rotation_deviation(r)
}

/// `|Δp| + |log3(R_a R_bᵀ)|` (m + rad).
fn pose_distance(a: &Placement, b: &Placement) -> f64 {
    (a.translation - b.translation).norm() + log3(&(a.rotation * b.rotation.transpose())).norm()
}

fn waypoint(t: f64, position: [f64; 3], rotation: Matrix3<f64>) -> Waypoint {
    Waypoint {
        t,
        position: Vector3::from(position),
        rotation,
        pivot: None,
    }
}

/// The trajectory through valid `waypoints`.
fn trajectory(waypoints: Vec<Waypoint>) -> ObjectTrajectory {
    ObjectTrajectory::new(&Waypoints::new(waypoints).unwrap())
}

/// Three waypoints with uneven durations (0.8 s, 1.7 s), general rotation axes, starting at
/// t = 0.5 s.
fn general_trajectory() -> ObjectTrajectory {
    let r0 = rot(Vector3::new(0.3, -0.5, 0.8), 0.4);
    let r1 = rot(Vector3::new(-0.2, 0.9, 0.1), 1.1) * r0;
    let r2 = rot(Vector3::new(0.7, 0.1, -0.4), 2.5) * r1;
    trajectory(vec![
        waypoint(0.5, [0.1, -0.2, 0.5], r0),
        waypoint(1.3, [0.25, 0.05, 0.62], r1),
        waypoint(3.0, [-0.1, 0.1, 0.4], r2),
    ])
}

/// Times strictly inside the segments of `general_trajectory`, away from the waypoints by more
/// than any finite-difference step used below.
const INSIDE: [f64; 8] = [0.55, 0.7, 0.9, 1.25, 1.35, 2.0, 2.6, 2.95];

/// The UR5 cell: object centre at (0, 0, 0.5), lifted 0.1 m and turned 0.3 rad about z over
/// 1 s. `ur5_a` at (−0.6, 0, 0) with the world's axes grips at (−0.15, 0, 0) in the object
/// with tool z along object +x; `ur5_b` at (+0.6, 0, 0) turned by π about z grips at
/// (+0.15, 0, 0) with tool z along −x; optionally a Panda at (0, −0.5, 0) turned by π/2 grips
/// the −y face at (0, −0.1, 0) with tool z along +y. Tool x is world +z for all three (the
/// scenario module's `forward_grip`).
fn lift_and_turn_waypoints() -> Vec<Waypoint> {
    vec![
        waypoint(0.0, [0.0, 0.0, 0.5], Matrix3::identity()),
        waypoint(1.0, [0.0, 0.0, 0.6], rot_z(0.3)),
    ]
}

fn lift_and_turn() -> ObjectTrajectory {
    trajectory(lift_and_turn_waypoints())
}

/// Columns: tool x = base +z, tool y = base −y, tool z = base +x.
fn forward_grip_rotation() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0)
}

fn ur5_builder(name: &str, side: f64) -> ArmBuilder {
    let model = Model::from_urdf_file(urdf("ur5.urdf"), &Default::default()).unwrap();
    let turn = if side < 0.0 {
        0.0
    } else {
        std::f64::consts::PI
    };
    let base = Placement {
        rotation: rot_z(turn),
        translation: Vector3::new(0.6 * side, 0.0, 0.0),
    };
    // The grip's world orientation at the start is base rotation · forward grip (object = 1).
    let grip = Placement {
        rotation: rot_z(turn) * forward_grip_rotation(),
        translation: Vector3::new(0.15 * side, 0.0, 0.0),
    };
    let h = std::f64::consts::FRAC_PI_2;
    ArmBuilder::new(name, model, "tool0", grip)
        .base(base)
        .seed(vec![0.0, -h, h, 0.0, h, 0.0])
}

fn ur5_arm(name: &str, side: f64) -> ArmPlanner {
    ArmPlanner::new(&ur5_builder(name, side).build().unwrap())
}

fn panda_builder() -> ArmBuilder {
    let turn = std::f64::consts::FRAC_PI_2;
    let base = Placement {
        rotation: rot_z(turn),
        translation: Vector3::new(0.0, -0.5, 0.0),
    };
    let grip = Placement {
        rotation: rot_z(turn) * forward_grip_rotation(),
        translation: Vector3::new(0.0, -0.1, 0.0),
    };
    ArmBuilder::new(
        "panda",
        Model::from_urdf_file(urdf("panda.urdf"), &Default::default()).unwrap(),
        "panda_hand_tcp",
        grip,
    )
    .lock("panda_finger_joint1", 0.0)
    .lock("panda_finger_joint2", 0.0)
    .base(base)
    .seed(vec![0.0, 0.5, 0.0, -2.0, 0.0, 2.5, -0.785])
}

fn panda_arm() -> ArmPlanner {
    ArmPlanner::new(&panda_builder().build().unwrap())
}

/// A cell of `arms` (to build into a spec) carrying a 3 kg box along `waypoints` at `dt` for `duration` s.
fn cell_builder(
    arms: Vec<ArmBuilder>,
    waypoints: Vec<Waypoint>,
    dt: f64,
    duration: f64,
) -> CellBuilder {
    let mut cell = CellBuilder::new(
        "plan_test",
        Geometry::Box {
            size: Vector3::new(0.3, 0.2, 0.2),
        },
        ObjectMass::Mass(3.0),
    )
    .dt(dt)
    .duration(duration);
    for a in arms {
        cell = cell.arm(a);
    }
    for w in waypoints {
        cell = cell.waypoint(w);
    }
    cell
}

/// Independent evaluation of an arm's state: world grip pose by forward kinematics, world
/// `J q̇` and `J q̈ + J̇ q̇` from the dynamics crate's Jacobian and drift (base axes rotated
/// into world axes).
struct Check {
    data: Data,
}

impl Check {
    fn new(arm: &ArmPlanner) -> Self {
        Self {
            data: Data::new(arm.model()),
        }
    }

    fn world(&mut self, arm: &ArmPlanner, s: &ArmState) -> GripMotion {
        let m = arm.model();
        let f = arm.grip_frame();
        let rb = arm.base().rotation;
        forward_kinematics(m, &mut self.data, s.q.as_slice()).unwrap();
        let x = frame_placement(m, &self.data, f).unwrap();
        let j = frame_jacobian(
            m,
            &mut self.data,
            s.q.as_slice(),
            f,
            None,
            ReferenceFrame::LocalWorldAligned,
        )
        .unwrap()
        .clone();
        let drift = frame_jdot_qd(m, &mut self.data, s.q.as_slice(), s.qd.as_slice(), f).unwrap();
        let to_world = |x: Vector6<f64>| {
            let l = rb * x.fixed_rows::<3>(0);
            let a = rb * x.fixed_rows::<3>(3);
            Vector6::new(l.x, l.y, l.z, a.x, a.y, a.z)
        };
        GripMotion {
            pose: arm.base().compose(&x),
            twist: to_world(Vector6::from_column_slice((&j * &s.qd).as_slice())),
            acceleration: to_world(Vector6::from_column_slice((&j * &s.qdd).as_slice()) + drift),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Object trajectory.

#[test]
fn quintic_scaling_boundary_values_and_derivatives() {
    // Polynomials with small integer coefficients evaluated at 0 and 1: exact in floating
    // point.
    assert_eq!(quintic_scaling(0.0), (0.0, 0.0, 0.0));
    assert_eq!(quintic_scaling(1.0), (1.0, 0.0, 0.0));
    // Symmetry s(1 − τ) = 1 − s(τ), and s(½) = ½.
    assert!(
        (quintic_scaling(0.5).0 - 0.5).abs() < 1e-15,
        "one rounding of 0.5"
    );
    let h = 1e-5;
    for tau in [0.1, 0.3, 0.5, 0.77, 0.95] {
        let (s, ds, dds) = quintic_scaling(tau);
        let (sp, dsp, _) = quintic_scaling(tau + h);
        let (sm, dsm, _) = quintic_scaling(tau - h);
        // Both sides are a few roundings of numbers ≤ 10 in magnitude summing to ≤ 1: 1e-15.
        assert!((quintic_scaling(1.0 - tau).0 - (1.0 - s)).abs() < 1e-15);
        // Central differences: truncation h²/6·max|s'''| = h²/6·60 = 1e-9 (for ds) and
        // h²/6·max|s''''| = h²/6·360 = 6e-9 (for dds); rounding ε/h ≈ 1e-11.
        assert!(((sp - sm) / (2.0 * h) - ds).abs() < 2e-9, "ds at {tau}");
        assert!(((dsp - dsm) / (2.0 * h) - dds).abs() < 1e-8, "dds at {tau}");
    }
}

#[test]
fn exp3_inverts_log3() {
    for (axis, angle) in [
        (Vector3::new(1.0, 2.0, 3.0), 0.7),
        (Vector3::new(-0.3, 0.1, 0.2), 3.0),
        (Vector3::new(0.0, 0.0, 1.0), 1e-9),
        (Vector3::new(0.5, -0.5, 0.1), 1e-3),
    ] {
        let phi = axis.normalize() * angle;
        let r = exp3(&phi);
        // A few roundings of 3 × 3 products and of sin/cos: 1e-15 absolute.
        // Rounding only: the entries of the [φ]² term reach |φ|²·(1 − cos θ)/θ² ≈ 2 (θ = 3),
        // so a few ulps of 2, 1e-15; bounds 1e-14 (RᵀR sums three such products).
        assert!(deviation_from_rotation(&r) < 1e-14, "{phi}");
        assert!((log3(&r) - phi).norm() < 1e-14, "{phi}");
        // exp([φ]) φ = φ (the axis is fixed).
        assert!((r * phi - phi).norm() < 1e-14, "{phi}");
    }
    assert_eq!(exp3(&Vector3::zeros()), Matrix3::identity());
}

#[test]
fn waypoints_are_hit_exactly_and_held_outside() {
    let traj = general_trajectory();
    assert_eq!(traj.start(), 0.5);
    assert_eq!(traj.end(), 3.0);
    assert_eq!(traj.duration(), 2.5);
    for w in traj.waypoints() {
        let s = traj.sample(w.t);
        // At a waypoint's time τ = 0 exactly (or the hold after the last): s = ṡ = s̈ = 0,
        // exp3(0) = 1, so the stored values come back bit for bit.
        assert_eq!(s.t, w.t);
        assert_eq!(s.position, w.position);
        assert_eq!(s.rotation, w.rotation);
        assert_eq!(s.velocity, Vector3::zeros());
        assert_eq!(s.acceleration, Vector3::zeros());
        assert_eq!(s.angular_velocity, Vector3::zeros());
        assert_eq!(s.angular_acceleration, Vector3::zeros());
    }
    // Approaching a waypoint from the left lands on it: τ = 1 − 1e-9 gives s = 1 − O(1e-26),
    // so only the rounding of R_k exp(θ) vs R_{k+1} (a few 1e-16) remains.
    let w = traj.waypoints();
    for k in 1..w.len() {
        let s = traj.sample(w[k].t - 1e-9 * (w[k].t - w[k - 1].t));
        assert!((s.position - w[k].position).norm() < 1e-14);
        assert!((s.rotation - w[k].rotation).amax() < 1e-14);
        // ṡ ~ 30 (1e-9)² / T: far below 1e-12.
        assert!(s.velocity.norm() < 1e-12 && s.angular_velocity.norm() < 1e-12);
    }
    let first = w[0];
    let last = w[w.len() - 1];
    for (t, held) in [
        (-10.0, first),
        (0.0, first),
        (3.5, last),
        (f64::INFINITY, last),
    ] {
        let s = traj.sample(t);
        assert_eq!(s, ObjectSample::at_rest(t, &held), "t = {t}");
    }
    // NaN: documented to rest at the first waypoint (never a panic).
    let s = traj.sample(f64::NAN);
    assert!(s.t.is_nan() && s.position == first.position && s.velocity == Vector3::zeros());
    // A single waypoint is a hold everywhere.
    let single = trajectory(vec![first]);
    assert_eq!(single.duration(), 0.0);
    for t in [-1.0, 0.5, 7.0] {
        assert_eq!(single.sample(t), ObjectSample::at_rest(t, &first));
    }
}

#[test]
fn sample_derivatives_match_finite_differences() {
    let traj = general_trajectory();
    // h = 1e-5 s: central-difference truncation h²/6·|x'''|. Here |Δp| ≤ 0.4 m, |θ| ≤ 2.5 rad
    // and T ≥ 0.8 s, so |p'''| ≤ 0.4·60/0.8³ ≈ 47 m/s³ and |ω''| ≤ 2.5·60/0.8³ ≈ 290 rad/s³,
    // |p''''|, |ω'''| ≤ 2.5·360/0.8⁴ ≈ 2200: truncation ≤ 1e-10·2200/6 ≈ 4e-8 at worst for the
    // second derivatives, 5e-9 for the first; rounding ε·|x|/h ≈ 1e-10. Tolerances: 1e-8 for
    // velocities, 1e-7 for accelerations.
    let h = 1e-5;
    for &t in &INSIDE {
        let s = traj.sample(t);
        let (sp, sm) = (traj.sample(t + h), traj.sample(t - h));
        let v_fd = (sp.position - sm.position) / (2.0 * h);
        let a_fd = (sp.velocity - sm.velocity) / (2.0 * h);
        assert!((v_fd - s.velocity).norm() < 1e-8, "v at {t}");
        assert!((a_fd - s.acceleration).norm() < 1e-7, "a at {t}");
        // Second difference of p for a as well (checks a against p itself), with a larger step
        // h₂ = 1e-4 s since rounding grows as 4ε|p|/h₂² ≈ 3e-8: truncation h₂²/12·|p''''|
        // with |p''''| ≤ 0.4·360/0.8⁴ ≈ 350 m/s⁴ gives 3e-7. Tolerance 1e-6.
        let h2 = 1e-4;
        let (sp2, sm2) = (traj.sample(t + h2), traj.sample(t - h2));
        let a_fd2 = (sp2.position - 2.0 * s.position + sm2.position) / (h2 * h2);
        assert!(
            (a_fd2 - s.acceleration).norm() < 1e-6,
            "a (2nd diff) at {t}"
        );
        // ω from the rotation: log3(R(t+h) R(t−h)ᵀ)/(2h) (world axes).
        let w_fd = log3(&(sp.rotation * sm.rotation.transpose())) / (2.0 * h);
        assert!((w_fd - s.angular_velocity).norm() < 1e-8, "ω at {t}");
        let wd_fd = (sp.angular_velocity - sm.angular_velocity) / (2.0 * h);
        assert!((wd_fd - s.angular_acceleration).norm() < 1e-7, "ω̇ at {t}");
        // Products of rotations with exp3: a few 1e-16.
        assert!(deviation_from_rotation(&s.rotation) < 1e-14, "R at {t}");
        assert!(s.velocity.norm() > 1e-3, "a non-trivial test point");
    }
}

#[test]
fn rotation_is_slerp_about_a_fixed_axis() {
    let traj = general_trajectory();
    let w = traj.waypoints();
    let theta = log3(&(w[1].rotation.transpose() * w[2].rotation));
    for t in [1.4, 2.1, 2.9] {
        let s = traj.sample(t);
        let (scale, _, _) = quintic_scaling((t - w[1].t) / (w[2].t - w[1].t));
        // R_kᵀ R = exp(s θ): the relative rotation is a fraction s of θ about θ's axis (log3
        // and exp3 roundings: 1e-14).
        let rel = log3(&(w[1].rotation.transpose() * s.rotation));
        assert!((rel - theta * scale).norm() < 1e-14, "t = {t}");
        // ω is along R_k θ in the world.
        let axis = w[1].rotation * theta.normalize();
        assert!((s.angular_velocity - axis * s.angular_velocity.dot(&axis)).norm() < 1e-14);
    }
}

#[test]
fn bad_waypoints_are_typed_errors() {
    let ok = waypoint(0.0, [0.0, 0.0, 0.5], Matrix3::identity());
    // (waypoints, key at fault, what the message says about the value at fault)
    let cases: Vec<(Vec<Waypoint>, &str, &str)> = vec![
        (vec![], "waypoint", "at least one"),
        (
            vec![ok, waypoint(0.0, [0.1, 0.0, 0.5], rot_z(0.2))],
            "waypoint[1].t",
            "t = 0 s is not after",
        ),
        (
            vec![ok, waypoint(-1.0, [0.1, 0.0, 0.5], rot_z(0.2))],
            "waypoint[1].t",
            "t = -1 s is not after",
        ),
        (
            vec![ok, waypoint(f64::NAN, [0.0; 3], Matrix3::identity())],
            "waypoint[1].t",
            "NaN is not finite",
        ),
        (
            vec![waypoint(
                0.0,
                [0.0, f64::INFINITY, 0.0],
                Matrix3::identity(),
            )],
            "waypoint[0].xyz",
            "entry 1 (inf) is not a finite number",
        ),
        // Rz(30°) written with three digits (cos 30° ≈ 0.866): RᵀR is off by 4e-5, not a rotation
        // at 1e-9.
        (
            vec![
                ok,
                waypoint(
                    1.0,
                    [0.0; 3],
                    Matrix3::new(0.866, -0.5, 0.0, 0.5, 0.866, 0.0, 0.0, 0.0, 1.0),
                ),
            ],
            "waypoint[1].rpy",
            "orthonormal",
        ),
        // A reflection: orthonormal but det −1.
        (
            vec![waypoint(
                0.0,
                [0.0; 3],
                Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)),
            )],
            "waypoint[0].rpy",
            "orthonormal",
        ),
    ];
    for (wps, key, text) in cases {
        match Waypoints::new(wps.clone()) {
            Err(e) => {
                assert_eq!(e.key, key, "{e}");
                assert!(e.message.contains(text), "{e}");
                assert!(e.to_string().contains(key), "{e}");
            }
            Ok(w) => panic!("expected a SpecError for `{key}`, got {w:?}"),
        }
        // A cell reports the same key.
        let arm = ur5_builder("ur5_a", -1.0);
        let e = cell_builder(vec![arm], wps, 1e-3, 1.0).build().unwrap_err();
        assert_eq!(e.key, key, "{e}");
    }
    // Three valid waypoints, the third out of order: `waypoint[2].t`.
    let e = Waypoints::new(vec![
        ok,
        waypoint(1.0, [0.0; 3], Matrix3::identity()),
        waypoint(0.5, [0.0; 3], Matrix3::identity()),
    ])
    .unwrap_err();
    assert_eq!(e.key, "waypoint[2].t", "{e}");
    assert!(
        e.message.contains("0.5 s") && e.message.contains("1 s"),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------------
// Grip motion.

#[test]
fn grip_motion_matches_finite_differences_of_the_grip_pose() {
    let traj = general_trajectory();
    let grip = Placement {
        rotation: rot(Vector3::new(1.0, 1.0, 0.0), 0.6),
        translation: Vector3::new(-0.15, 0.05, 0.1),
    };
    let base = Placement {
        rotation: rot(Vector3::new(0.2, 0.1, 1.0), 2.0),
        translation: Vector3::new(0.4, -0.3, 0.1),
    };
    // Same bounds as the object's test with |r| ≈ 0.19 m adding |ω|²·|r|-type terms of the
    // same order: 1e-8 (velocities), 1e-7 (accelerations).
    let h = 1e-5;
    for &t in &INSIDE {
        let g = GripMotion::of_object(&traj.sample(t), &grip);
        let gp = GripMotion::of_object(&traj.sample(t + h), &grip);
        let gm = GripMotion::of_object(&traj.sample(t - h), &grip);
        // The pose is the composition X_object · G (the same products: a few roundings of
        // unit-size numbers, below 1e-15).
        let expected = traj.sample(t).placement().compose(&grip);
        assert!(pose_distance(&g.pose, &expected) < 1e-15);
        let v_fd = (gp.pose.translation - gm.pose.translation) / (2.0 * h);
        let w_fd = log3(&(gp.pose.rotation * gm.pose.rotation.transpose())) / (2.0 * h);
        let a_fd = (gp.twist - gm.twist) / (2.0 * h);
        assert!(
            (v_fd - g.twist.fixed_rows::<3>(0)).norm() < 1e-8,
            "v at {t}"
        );
        assert!(
            (w_fd - g.twist.fixed_rows::<3>(3)).norm() < 1e-8,
            "ω at {t}"
        );
        assert!((a_fd - g.acceleration).norm() < 1e-7, "a at {t}");
        // In a fixed base: the pose is X_base⁻¹ X and the vectors keep their length and turn
        // by R_baseᵀ (so R_base maps them back: rounding only).
        let b = g.in_base(&base);
        assert!(pose_distance(&base.compose(&b.pose), &g.pose) < 1e-15);
        let back = |x: &Vector6<f64>| {
            let l = base.rotation * x.fixed_rows::<3>(0);
            let a = base.rotation * x.fixed_rows::<3>(3);
            Vector6::new(l.x, l.y, l.z, a.x, a.y, a.z)
        };
        assert!((back(&b.twist) - g.twist).norm() < 1e-15);
        assert!((back(&b.acceleration) - g.acceleration).norm() < 1e-14);
    }
}

// ---------------------------------------------------------------------------------------------
// Arm planners.

/// Run the cell of `arms` through `lift_and_turn` (and 20 ticks of hold after it) at `dt`, one
/// `ArmPlanner::start`/`step` per tick, checking every tick, and return the largest Newton
/// iteration count any arm needed. The whole-run `Plan` of the same cell spec is checked to
/// hold exactly those states and samples.
fn run_and_check(arms: Vec<ArmBuilder>, dt: f64) -> usize {
    let spec = cell_builder(arms, lift_and_turn_waypoints(), dt, 1.0 + 20.0 * dt)
        .build()
        .unwrap();
    let traj = ObjectTrajectory::new(spec.waypoints());
    let n_ticks = spec.ticks();
    assert_eq!(n_ticks, (traj.duration() / dt).round() as usize + 20);
    let whole = Plan::new(&spec).unwrap();
    assert_eq!(whole.ticks(), n_ticks);
    let mut arms: Vec<ArmPlanner> = spec.arms().iter().map(ArmPlanner::new).collect();
    let mut checks: Vec<Check> = arms.iter().map(Check::new).collect();
    let mut history: Vec<Vec<ArmState>> = vec![Vec::new(); arms.len()];
    let mut max_iterations = 0;
    for tick in 0..=n_ticks {
        let t = tick as f64 * dt;
        let sample = traj.sample(t);
        // The plan samples the same times (t_0 = 0), with the same planners: bit for bit.
        assert_eq!(whole.sample(tick), &sample, "tick {tick}");
        for arm in arms.iter_mut() {
            if tick == 0 {
                arm.start(&sample).unwrap();
            } else {
                arm.step(&sample, dt).unwrap();
            }
        }
        for (i, arm) in arms.iter().enumerate() {
            let state = arm.state().unwrap();
            let planned_arm = whole.arm(i);
            assert_eq!(
                planned_arm.q(tick),
                state.q.as_slice(),
                "{} tick {tick}",
                arm.name()
            );
            assert_eq!(
                planned_arm.qd(tick),
                state.qd.as_slice(),
                "{} tick {tick}",
                arm.name()
            );
            assert_eq!(
                planned_arm.qdd(tick),
                state.qdd.as_slice(),
                "{} tick {tick}",
                arm.name()
            );
            let planned = GripMotion::of_object(&sample, arm.grip_in_object());
            let got = checks[i].world(arm, state);
            // IK stops at |[Δp; Δθ]| ≤ 1e-10, so the pose distance (|Δp| + |Δθ| ≤ √2·1e-10)
            // is far below 1e-9.
            let d = pose_distance(&got.pose, &planned.pose);
            assert!(d < 1e-9, "{} t = {t}: pose off by {d:e}", arm.name());
            // Linear solves with J (σ_min ≳ 0.01 here): residual ≈ ε·κ(J)·|q̇| ≲ 1e-13.
            let e = (got.twist - planned.twist).norm();
            assert!(e < 1e-9, "{} t = {t}: twist off by {e:e}", arm.name());
            let e = (got.acceleration - planned.acceleration).norm();
            assert!(
                e < 1e-8,
                "{} t = {t}: acceleration off by {e:e}",
                arm.name()
            );
            if tick > 0 {
                assert_eq!(arm.fallbacks(), 0, "{} fell back at t = {t}", arm.name());
                max_iterations = max_iterations.max(arm.last_iterations());
            }
            history[i].push(state.clone());
        }
        if t > traj.end() {
            // Holding: the arms stop. The object's twist and acceleration are exactly zero
            // after the last waypoint, so q̇ and q̈ solve zero right-hand sides: zero up to
            // rounding (bound 1e-12).
            for arm in &arms {
                let s = arm.state().unwrap();
                assert!(s.qd.norm() < 1e-12 && s.qdd.norm() < 1e-12);
            }
        }
    }
    // q̇ and q̈ against differences of the planned q and q̇ across ticks, five-point stencil
    // x'(t) ≈ (x(t−2dt) − 8x(t−dt) + 8x(t+dt) − x(t+2dt))/(12 dt), truncation dt⁴/30·|x⁽⁵⁾|.
    // * 6 joints: q is the IK solution at each tick (Newton ends ~1e-16 from the pose), so only
    //   the truncation counts: measured 2.7e-11 (q̇) and 3.4e-10 (q̈) at dt = 1e-3, scaling as
    //   dt⁴ (|q⁽⁵⁾| ≲ 1e3 rad/s⁵); bounds 1e-9 and 1e-8 at 1 kHz. Rounding, ~2ε|q|/dt ≈ 1e-12,
    //   is below both.
    // * Redundant arms: the Newton correction is minimum-norm, so q's null-space part is the
    //   prediction q + q̇ dt + ½ q̈ dt², a second-order integration of q̇ with local error
    //   dt³/6·|q'''|: the differences are then O(dt²), measured 1.4e-6 and 1.8e-6 at 1 kHz;
    //   bound 1e-5 (dt/1e-3)². (With the minimum-norm acceleration instead of the derivative
    //   of q̇, q̈ is 0.6 rad/s² off here.)
    let s4 = (dt / 1e-3).powi(4);
    let s2 = (dt / 1e-3).powi(2);
    let waypoint_times: Vec<f64> = traj.waypoints().iter().map(|w| w.t).collect();
    let d5 = |x: [&DVector<f64>; 4]| (x[0] - x[1] * 8.0 + x[2] * 8.0 - x[3]) / (12.0 * dt);
    for (i, h) in history.iter().enumerate() {
        let redundant = if arms[i].model().nv() > 6 { 1.0 } else { 0.0 };
        let tol_qd = 1e-9 * s4 + redundant * 1e-5 * s2;
        let tol_qdd = 1e-8 * s4 + redundant * 1e-5 * s2;
        for k in 2..h.len() - 2 {
            // A waypoint inside the window: the jerk jumps there (q is C² only), and the
            // differences are not bounded by the smooth-function truncation.
            let t = k as f64 * dt;
            if waypoint_times.iter().any(|&tw| (t - tw).abs() < 2.5 * dt) {
                continue;
            }
            let qd_fd = d5([&h[k - 2].q, &h[k - 1].q, &h[k + 1].q, &h[k + 2].q]);
            let qdd_fd = d5([&h[k - 2].qd, &h[k - 1].qd, &h[k + 1].qd, &h[k + 2].qd]);
            let e = (qd_fd - &h[k].qd).amax();
            assert!(e < tol_qd, "arm {i} tick {k}: q̇ vs FD of q off by {e:e}");
            let e = (qdd_fd - &h[k].qdd).amax();
            assert!(e < tol_qdd, "arm {i} tick {k}: q̈ vs FD of q̇ off by {e:e}");
        }
        assert!(h[h.len() / 2].qd.amax() > 0.01, "the arm moves");
    }
    max_iterations
}

#[test]
fn ur5_pair_and_panda_track_the_object_at_1khz() {
    let arms = vec![
        ur5_builder("ur5_a", -1.0),
        ur5_builder("ur5_b", 1.0),
        panda_builder(),
    ];
    let iterations = run_and_check(arms, 1e-3);
    // Measured: one Newton iteration per tick from the second-order prediction.
    assert!(iterations <= 1, "{iterations} Newton iterations");
}

#[test]
fn ur5_tracks_at_100hz() {
    // A coarser tick: the prediction is ~dt³|q'''|/6 ≈ 1e-5 off, and one quadratically
    // convergent iteration takes that to ~1e-10·(curvature): measured one iteration per tick
    // here too; the bound leaves one more for the borderline.
    let iterations = run_and_check(vec![ur5_builder("ur5_a", -1.0)], 1e-2);
    assert!(iterations <= 2, "{iterations} Newton iterations");
}

/// The Panda's q̈ is the time derivative of its minimum-norm q̇, not the minimum-norm
/// acceleration J⁺(a − J̇ q̇) (which satisfies the same task identity, checked by
/// `run_and_check`, but differs in the null space): so the differences test above is not
/// vacuous for it.
#[test]
fn panda_acceleration_is_not_the_minimum_norm_one() {
    let traj = lift_and_turn();
    let mut arm = panda_arm();
    let mut data = Data::new(arm.model());
    arm.start(&traj.sample(0.0)).unwrap();
    let mut largest: f64 = 0.0;
    let dt = 1e-3;
    for k in 1..=1000 {
        let sample = traj.sample(k as f64 * dt);
        let base = arm.grip_motion(&sample);
        let s = arm.step(&sample, dt).unwrap().clone();
        let min_norm = joint_acceleration_from_frame_acceleration(
            arm.model(),
            &mut data,
            s.q.as_slice(),
            s.qd.as_slice(),
            arm.grip_frame(),
            &base.acceleration,
            None,
            1e-6,
        )
        .unwrap();
        largest = largest.max((min_norm - &s.qdd).amax());
    }
    // Measured: 0.64 rad/s² (max over the joints and ticks), far above the differences
    // test's 1e-5.
    assert!(
        largest > 1e-3,
        "min-norm q̈ within {largest:e} of the derivative"
    );
}

#[test]
fn start_picks_the_seeded_branch_and_default_seed_is_range_midpoint() {
    let traj = lift_and_turn();
    let sample = traj.sample(0.0);
    let mut a = ur5_arm("ur5_a", -1.0);
    let s = a.start(&sample).unwrap();
    // The seed's elbow (joint 2) sign is kept.
    assert!(s.q[2] > 0.0, "{}", s.q);
    // At rest: q̇ = q̈ = 0 up to the solve's rounding of a zero right-hand side (exactly 0) and
    // of the drift at q̇ = 0 (exactly 0).
    assert_eq!(s.qd, DVector::zeros(6));
    assert_eq!(s.qdd, DVector::zeros(6));
    // No seed given: the spec resolves it to the joint range midpoints, and the planner
    // starts from it.
    let spec = ArmBuilder::new(
        "p",
        Model::from_urdf_file(urdf("panda.urdf"), &Default::default()).unwrap(),
        "panda_hand_tcp",
        Placement::identity(),
    )
    .lock("panda_finger_joint1", 0.0)
    .lock("panda_finger_joint2", 0.0)
    .build()
    .unwrap();
    let panda = spec.model();
    assert_eq!(panda.nv(), 7, "fingers locked");
    let p = ArmPlanner::new(&spec);
    for (k, j) in panda.joints.iter().enumerate() {
        assert_eq!(p.seed()[k], 0.5 * (j.limits.lower + j.limits.upper));
    }
    assert_eq!(p.seed(), spec.seed());
    assert_eq!(p.name(), "p");
    assert_eq!(p.grip_frame(), panda.frame_id("panda_hand_tcp").unwrap());
    assert_eq!(p.state(), None);
}

#[test]
fn step_allocates_nothing() {
    let mut arms = [ur5_arm("ur5_a", -1.0), ur5_arm("ur5_b", 1.0), panda_arm()];
    let traj = lift_and_turn();
    let first = traj.sample(0.0);
    for arm in arms.iter_mut() {
        arm.start(&first).unwrap();
    }
    let dt = 1e-3;
    for k in 1..10 {
        let sample = traj.sample(k as f64 * dt);
        for arm in arms.iter_mut() {
            arm.step(&sample, dt).unwrap();
        }
    }
    let mut ok = true;
    let n = allocations_in(|| {
        for k in 10..300 {
            let sample = traj.sample(k as f64 * dt);
            for arm in arms.iter_mut() {
                ok &= arm.step(&sample, dt).is_ok();
            }
        }
    });
    assert!(ok);
    assert_eq!(n, 0, "allocations in 290 ticks of three arms");
    let traj = general_trajectory();
    let mut sum = 0.0;
    let n = allocations_in(|| {
        for &t in &INSIDE {
            sum += traj.sample(t).position.x;
        }
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "allocations in ObjectTrajectory::sample");
}

// ---------------------------------------------------------------------------------------------
// Errors.

#[test]
fn unreachable_pose_names_robot_and_time() {
    // The object 5 m away: out of the UR5's ~0.9 m reach.
    let far = trajectory(vec![waypoint(0.25, [5.0, 0.0, 0.5], Matrix3::identity())]);
    let mut a = ur5_arm("ur5_a", -1.0);
    match a.start(&far.sample(0.25)) {
        Err(e @ PlanError::Unreachable { .. }) => {
            let PlanError::Unreachable { robot, t, source } = &e else {
                unreachable!()
            };
            assert_eq!(robot, "ur5_a");
            assert_eq!(*t, 0.25);
            assert!(matches!(source, IkError::NotConverged { frame, .. } if frame == "tool0"));
            let text = e.to_string();
            assert!(
                text.contains("ur5_a") && text.contains("t = 0.25 s"),
                "{text}"
            );
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
    assert_eq!(a.state(), None);

    // Moving out of reach during the trajectory: the failing tick is named and the last good
    // state is kept.
    let away = trajectory(vec![
        waypoint(0.0, [0.0, 0.0, 0.5], Matrix3::identity()),
        waypoint(1.0, [3.0, 0.0, 0.5], Matrix3::identity()),
    ]);
    let mut a = ur5_arm("ur5_a", -1.0);
    a.start(&away.sample(0.0)).unwrap();
    let dt = 1e-2;
    let mut failed = None;
    for k in 1..=100 {
        let t = k as f64 * dt;
        let before = a.state().unwrap().clone();
        if let Err(e) = a.step(&away.sample(t), dt) {
            assert_eq!(a.state(), Some(&before), "state kept on error");
            failed = Some((t, e));
            break;
        }
    }
    match failed {
        Some((t, PlanError::Unreachable { robot, t: te, .. })) => {
            assert_eq!(robot, "ur5_a");
            assert_eq!(te, t);
            assert!(t > 0.0 && t < 1.0, "{t}");
        }
        other => panic!("expected Unreachable during the move, got {other:?}"),
    }
}

#[test]
fn singular_configuration_names_robot_and_time() {
    let model = Model::from_urdf_file(urdf("ur5.urdf"), &Default::default()).unwrap();
    let tool = model.frame_id("tool0").unwrap();
    // wrist_2 = 0 aligns the wrist_1 and wrist_3 axes: σ_min(J) = 0.
    let q = [0.3, -1.0, 1.2, -0.4, 0.0, 0.7];
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &q).unwrap();
    let tool_world = frame_placement(&model, &data, tool).unwrap();
    // Object frame = tool frame; base = world.
    let traj = trajectory(vec![Waypoint {
        t: 2.0,
        position: tool_world.translation,
        rotation: tool_world.rotation,
        pivot: None,
    }]);
    let mut a = ArmPlanner::new(
        &ArmBuilder::new("wrist", model, "tool0", Placement::identity())
            .seed(q.to_vec())
            .build()
            .unwrap(),
    );
    match a.start(&traj.sample(2.0)) {
        Err(e @ PlanError::Singular { .. }) => {
            let text = e.to_string();
            assert!(text.contains("wrist") && text.contains("t = 2 s"), "{text}");
            let PlanError::Singular { source, .. } = e else {
                unreachable!()
            };
            match source {
                DiffKinError::Singular {
                    frame,
                    sigma_min,
                    threshold,
                } => {
                    assert_eq!(frame, "tool0");
                    assert_eq!(threshold, ArmSettings::default().singular_threshold);
                    // Exactly aligned axes: σ_min is rounding, ≲ 1e-8 (√ of ε-level
                    // eigenvalue).
                    assert!(sigma_min < 1e-7, "{sigma_min}");
                }
                other => panic!("{other:?}"),
            }
        }
        other => panic!("expected Singular, got {other:?}"),
    }
}

#[test]
fn construction_and_call_errors_are_typed() {
    let model = Model::from_urdf_file(urdf("ur5.urdf"), &Default::default()).unwrap();
    let id = Placement::identity();
    let arm = |frame: &str| ArmBuilder::new("a", model.clone(), frame, id);
    let squashed = Placement {
        rotation: Matrix3::identity() * 1.001,
        translation: Vector3::zeros(),
    };
    // What the planner relies on is checked once, by the arm's spec: (arm, key, what the
    // message names). Alone the key is `robot.…`; as the second robot of a cell, `robot[1].…`.
    let cases: Vec<(ArmBuilder, &str, Vec<&str>)> = vec![
        (
            arm("no_such_frame"),
            "grip_frame",
            vec!["no_such_frame", &model.name],
        ),
        (
            arm("tool0").seed(vec![0.0; 5]),
            "q_seed",
            vec!["5 entries", "6 joints"],
        ),
        (
            arm("tool0").seed(vec![0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0]),
            "q_seed",
            vec!["entry 2 (NaN) is not a finite number"],
        ),
        (arm("tool0").base(squashed), "base", vec!["orthonormal"]),
        (
            ArmBuilder::new("a", model.clone(), "tool0", squashed),
            "grip",
            vec!["orthonormal"],
        ),
    ];
    for (builder, key, names) in cases {
        let e: SpecError = builder.clone().build().unwrap_err();
        assert_eq!(e.key, format!("robot.{key}"), "{e}");
        for n in &names {
            assert!(e.message.contains(n), "{e}: does not name {n}");
        }
        let e = cell_builder(
            vec![ur5_builder("ur5_a", -1.0), builder],
            lift_and_turn_waypoints(),
            1e-3,
            1.0,
        )
        .build()
        .unwrap_err();
        assert_eq!(e.key, format!("robot[1].{key}"), "{e}");
        assert!(e.to_string().contains(&e.key), "{e}");
    }

    let bad = ArmSettings {
        singular_threshold: f64::NAN,
        ..ArmSettings::default()
    };
    let a = ArmPlanner::new(&arm("tool0").build().unwrap());
    assert!(matches!(
        a.clone().with_settings(bad),
        Err(PlanError::InvalidSettings { .. })
    ));
    let mut a = a;
    let sample = lift_and_turn().sample(0.0);
    assert!(matches!(
        a.step(&sample, 1e-3),
        Err(PlanError::NotStarted { robot, .. }) if robot == "a"
    ));
    let mut nan = sample;
    nan.velocity.x = f64::NAN;
    assert!(matches!(
        a.start(&nan),
        Err(PlanError::NonFiniteSample { .. })
    ));
}

/// Issue #15: a robot with two grips (`torso_two_arm_carry`: two UR5-class arms on one waist,
/// 13 joints) is planned with the grips' equations stacked: at every sampled tick each grip
/// frame is at its planned pose, `J_k q̇` is its planned twist and `J_k q̈ + J̇_k q̇` its planned
/// acceleration, for both grips at once; and the waist (shared by both) turns with the box.
#[test]
fn a_robot_with_two_grips_keeps_both_on_the_object() {
    use loadshare::dynamics::{
        Data, ReferenceFrame, frame_jacobian, frame_jdot_qd, frame_placement,
    };
    use loadshare::plan::{GripMotion, Plan};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenarios/torso_two_arm_carry.toml");
    let spec = loadshare::scenario::load_file(&path).unwrap();
    assert_eq!(spec.arms().len(), 1);
    let arm = &spec.arms()[0];
    assert_eq!(arm.grips().len(), 2);
    assert_eq!(arm.dof(), 13);
    let plan = Plan::new(&spec).unwrap();
    let mut data = Data::new(arm.model());
    let ticks = plan.ticks();
    for k in (0..=ticks).step_by(125) {
        let s = plan.sample(k);
        let (q, qd, qdd) = (plan.arm(0).q(k), plan.arm(0).qd(k), plan.arm(0).qdd(k));
        for g in arm.grips() {
            let m = GripMotion::of_object(s, g.grip_in_object()).in_base(arm.base());
            frame_jacobian(
                arm.model(),
                &mut data,
                q,
                g.frame(),
                None,
                ReferenceFrame::LocalWorldAligned,
            )
            .unwrap();
            let x = frame_placement(arm.model(), &data, g.frame()).unwrap();
            let j = data.jacobian.clone();
            // IK converged to 1e-10 (the step tolerance): position and rotation.
            assert!(
                (x.translation - m.pose.translation).norm() < 1e-9,
                "tick {k} {}",
                g.name()
            );
            assert!(
                (x.rotation - m.pose.rotation).norm() < 1e-9,
                "tick {k} {}",
                g.name()
            );
            let qd_v = nalgebra::DVector::from_column_slice(qd);
            let qdd_v = nalgebra::DVector::from_column_slice(qdd);
            // J q̇ = twist: the solve of a well-conditioned 12 × 13 system, to 1e-9.
            let twist_err =
                (&j * &qd_v - nalgebra::DVector::from_column_slice(m.twist.as_slice())).norm();
            assert!(
                twist_err < 1e-9,
                "tick {k} {}: twist error {twist_err:e}",
                g.name()
            );
            let drift = frame_jdot_qd(arm.model(), &mut data, q, qd, g.frame()).unwrap();
            let acc_err = (&j * &qdd_v + nalgebra::DVector::from_column_slice(drift.as_slice())
                - nalgebra::DVector::from_column_slice(m.acceleration.as_slice()))
            .norm();
            assert!(
                acc_err < 1e-8,
                "tick {k} {}: acceleration error {acc_err:e}",
                g.name()
            );
        }
    }
    // The waist shares the turn: it moves (minimum-norm redundancy gives it part of the 0.4 rad).
    let waist_end = plan.arm(0).q(ticks)[0];
    eprintln!("waist at the end: {waist_end} rad");
    assert!(
        waist_end.abs() > 0.05,
        "the waist stayed at {waist_end} rad"
    );
}

/// A waypoint with a `pivot` makes the segment before it a rigid turn about the rotation's axis
/// through the pivot (issue #15: what a waist gives the box it holds): every sample keeps its
/// distance to the pivot axis, the velocity and acceleration are the time derivatives of the
/// position (central differences), and a waypoint whose position the turn does not reach is
/// refused naming the key.
#[test]
fn a_turn_about_a_pivot_keeps_the_object_on_its_circle() {
    let c = Vector3::new(0.0, 0.0, 0.5);
    let p0 = Vector3::new(0.45, 0.2, 0.9);
    let r1 = rot_z(0.4);
    let p1 = c + r1 * (p0 - c);
    let mut w1 = waypoint(1.5, p1.into(), r1);
    w1.pivot = Some(c);
    let traj = trajectory(vec![waypoint(0.0, p0.into(), Matrix3::identity()), w1]);
    let radius = |p: &Vector3<f64>| ((p - c).x.powi(2) + (p - c).y.powi(2)).sqrt();
    let h = 1e-5;
    for k in 1..30 {
        let t = 1.5 * k as f64 / 30.0;
        let s = traj.sample(t);
        // On the circle: the same distance to the axis and the same height (1e-12 m: rounding).
        assert!((radius(&s.position) - radius(&p0)).abs() < 1e-12, "t = {t}");
        assert!((s.position.z - p0.z).abs() < 1e-12, "t = {t}");
        let (a, b) = (traj.sample(t - h), traj.sample(t + h));
        // Central differences: O(h²) ≈ 1e-10 of the (m/s, m/s²)-sized terms, plus rounding
        // ε/h ≈ 1e-11 (velocity) and ε/h² ≈ 1e-6 (acceleration).
        let v = (b.position - a.position) / (2.0 * h);
        assert!(
            (v - s.velocity).norm() < 1e-8,
            "t = {t}: v {v} vs {}",
            s.velocity
        );
        let acc = (b.velocity - a.velocity) / (2.0 * h);
        assert!(
            (acc - s.acceleration).norm() < 1e-7,
            "t = {t}: a {acc} vs {}",
            s.acceleration
        );
    }
    assert!((traj.sample(1.5).position - p1).norm() < 1e-15);
    // A waypoint the turn does not reach.
    let mut bad = waypoint(1.5, (p1 + Vector3::new(0.0, 0.0, 1e-3)).into(), r1);
    bad.pivot = Some(c);
    let e = Waypoints::new(vec![waypoint(0.0, p0.into(), Matrix3::identity()), bad]).unwrap_err();
    assert!(e.to_string().contains("waypoint[1].pivot"), "{e}");
}
