//! The world against the dynamics crate: the two physics models must agree (mass matrix,
//! static hold, open-loop tracking), and the grip-wrench sensing must read a known wrench.

use loadshare_dynamics::{
    Data, ExternalWrench, FrameId, Geometry, Model, Placement, UrdfOptions, crba,
    forward_kinematics, frame_placement, gravity, rnea,
};
use std::sync::Arc;

use loadshare_world::{
    Body, GraspHandle, GraspSpec, Object, ObjectMass, RobotHandle, RobotSpec, World, WorldBuilder,
    WorldError, WorldSettings,
};
use nalgebra::{Matrix3, Matrix4, Rotation3, Vector3, Vector6};
use rand::{Rng, SeedableRng, rngs::StdRng};

fn asset(name: &str) -> String {
    format!("{}/../../assets/urdf/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn ur5() -> Arc<Model> {
    Arc::new(Model::from_urdf_file(asset("ur5.urdf"), &Default::default()).unwrap())
}

fn panda() -> Arc<Model> {
    Arc::new(
        Model::from_urdf_file(asset("panda.urdf"), &Default::default())
            .unwrap()
            .reduced_at_zero(&["panda_finger_joint1", "panda_finger_joint2"])
            .unwrap(),
    )
}

/// A UR5 pose away from singularities with the tool horizontal, in front of the base.
const Q_UR5: [f64; 6] = [0.2, -1.2, 1.5, -0.3, 1.4, 0.3];

fn no_ground() -> WorldSettings {
    WorldSettings {
        ground: None,
        ..WorldSettings::default()
    }
}

/// A builder whose object is out of every test's way: a 1 kg, 5 cm sphere 100 m up, 100 m
/// aside. It falls freely (4.5 s to the ground, longer than any test here runs) and touches
/// nothing.
fn parked_object(settings: WorldSettings) -> WorldBuilder {
    let sphere = Object::new(Geometry::Sphere { radius: 0.05 }, ObjectMass::Mass(1.0)).unwrap();
    let pose = Placement {
        rotation: Matrix3::identity(),
        translation: Vector3::new(100.0, 0.0, 100.0),
    };
    WorldBuilder::new(settings, sphere, pose)
}

/// One arm `arm` at the origin, at `q0`, next to the parked object.
fn one_arm(model: Arc<Model>, q0: &[f64], settings: WorldSettings) -> (World, RobotHandle) {
    let mut b = parked_object(settings);
    let arm = b.robot(RobotSpec {
        name: "arm".into(),
        model,
        base: Placement::identity(),
        q0: q0.to_vec(),
    });
    (b.build().unwrap(), arm)
}

fn random_q(model: &Model, rng: &mut StdRng) -> Vec<f64> {
    model
        .joints
        .iter()
        .map(|j| {
            let (lo, hi) = (j.limits.lower.max(-3.0), j.limits.upper.min(3.0));
            rng.random_range(lo..hi)
        })
        .collect()
}

#[test]
fn rapier_mass_matrix_equals_crba() {
    let mut rng = StdRng::seed_from_u64(7);
    for model in [ur5(), panda()] {
        let n = model.nv();
        let (mut world, arm) = one_arm(model.clone(), &vec![0.0; n], no_ground());
        let mut data = Data::new(&model);
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            world.set_joint_state(arm, &q, &vec![0.0; n]).unwrap();
            let m = world.rapier_mass_matrix(arm).unwrap();
            let d = crba(&model, &mut data, &q).unwrap().clone();
            let err = (&m - &d).amax() / d.amax();
            // Two independent O(n) algorithms in f64 (Rapier: Jᵀ M J over body Jacobians with
            // the inertia re-diagonalised into principal axes; ours: CRBA): rounding only.
            assert!(
                err < 1e-10,
                "{}: relative error {err:e} at q = {q:?}",
                model.name
            );
        }
    }
}

/// The UR5's tool0 in its base_link frame at `q`, by hand: Universal Robots' published DH table
/// for the UR5 (standard DH, `T_i = Rot_z(θ_i) Trans_z(d_i) Trans_x(a_i) Rot_x(α_i)`, θ_i = q_i),
/// with d = (0.089159, 0, 0, 0.10915, 0.09465, 0.0823) m, a = (0, −0.425, −0.39225, 0, 0, 0) m,
/// α = (π/2, 0, 0, π/2, −π/2, 0). ROS's base_link is the DH base turned by π about z, and
/// tool0 is the DH flange frame. Nothing here comes from the URDF or the dynamics crate.
fn ur5_tool0_by_dh(q: &[f64; 6]) -> Placement {
    use std::f64::consts::{FRAC_PI_2, PI};
    let d = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823];
    let a = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0];
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let mut t = Rotation3::from_axis_angle(&Vector3::z_axis(), PI).to_homogeneous();
    for i in 0..6 {
        let (st, ct) = q[i].sin_cos();
        let (sa, ca) = alpha[i].sin_cos();
        #[rustfmt::skip]
        let ti = Matrix4::new(
            ct, -st * ca,  st * sa, a[i] * ct,
            st,  ct * ca, -ct * sa, a[i] * st,
            0.0,      sa,       ca,      d[i],
            0.0,     0.0,      0.0,       1.0,
        );
        t *= ti;
    }
    Placement {
        rotation: t.fixed_view::<3, 3>(0, 0).into_owned(),
        translation: t.fixed_view::<3, 1>(0, 3).into_owned(),
    }
}

#[test]
fn rapier_kinematics_equals_forward_kinematics() {
    let model = ur5();
    let (world, arm) = one_arm(model.clone(), &Q_UR5, no_ground());
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &Q_UR5).unwrap();
    // Rapier's link poses (its own multibody forward kinematics, after the set-up step) against
    // the dynamics crate's, frame by frame.
    for f in (0..model.frames.len()).map(FrameId::new) {
        let ours = frame_placement(&model, &data, f).unwrap();
        let theirs = world.frame_pose(arm, f).unwrap();
        // Two products of ≤ 8 rigid transforms in f64.
        assert!((ours.translation - theirs.translation).amax() < 1e-12);
        assert!((ours.rotation - theirs.rotation).amax() < 1e-12);
    }
    // Both against the hand-computed DH pose of tool0. The URDF's origins are the DH lengths as
    // printed and its rpy angles π/2 to 16 digits, so only rounding separates them: ≤ 14 rigid
    // products in f64, measured 2.2e-16 on both; 1e-13 is that with a margin.
    let tool = model.frame_id("tool0").unwrap();
    let dh = ur5_tool0_by_dh(&Q_UR5);
    for (who, x) in [
        ("dynamics", frame_placement(&model, &data, tool).unwrap()),
        ("Rapier", world.frame_pose(arm, tool).unwrap()),
    ] {
        let dt = (x.translation - dh.translation).amax();
        let dr = (x.rotation - dh.rotation).amax();
        assert!(
            dt < 1e-13 && dr < 1e-13,
            "{who}: {dt:e} m, {dr:e} off the DH pose"
        );
    }
}

#[test]
fn static_hold_with_gravity_torques() {
    let model = ur5();
    let mut data = Data::new(&model);
    let g = WorldSettings::default().gravity;
    let tau = gravity(&model, &mut data, &Q_UR5, &g).unwrap().clone();
    let (mut world, arm) = one_arm(model, &Q_UR5, no_ground());
    world.set_torques(arm, tau.as_slice()).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        world.step().unwrap();
        let q = world.joint_positions(arm);
        for (a, b) in q.iter().zip(&Q_UR5) {
            worst = worst.max((a - b).abs());
        }
    }
    // The issue's bound: 2 s at 1 kHz with τ = G(q) and no feedback drifts under 1e-6 rad.
    assert!(worst < 1e-6, "drift {worst:e} rad");
}

/// A brisk joint trajectory: q(t) = q0 + A sin(ω t) per joint.
fn brisk(t: f64, q0: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let amp = [0.3, 0.25, 0.3, 0.4, 0.4, 0.5];
    let w = [3.0, 2.5, 3.5, 4.0, 4.5, 5.0];
    let q = (0..6).map(|k| q0[k] + amp[k] * (w[k] * t).sin()).collect();
    let qd = (0..6).map(|k| amp[k] * w[k] * (w[k] * t).cos()).collect();
    let qdd = (0..6)
        .map(|k| -amp[k] * w[k] * w[k] * (w[k] * t).sin())
        .collect();
    (q, qd, qdd)
}

/// Largest joint error (rad) of 1 s of open-loop tracking of `brisk` with τ from our RNEA, with
/// or without its velocity terms.
fn open_loop_error(with_velocity_terms: bool) -> f64 {
    let model = ur5();
    let mut data = Data::new(&model);
    let settings = no_ground();
    let g = settings.gravity;
    let (q0, qd0, _) = brisk(0.0, &Q_UR5);
    let (mut world, arm) = one_arm(model.clone(), &q0, settings);
    world.set_joint_state(arm, &q0, &qd0).unwrap();
    let dt = settings.dt;
    let zero = [0.0; 6];
    let mut worst: f64 = 0.0;
    for k in 0..1000 {
        let t = k as f64 * dt;
        // τ at mid-step: Rapier's step is semi-implicit Euler, the torque acts over [t, t + dt].
        let (q, qd, qdd) = brisk(t + 0.5 * dt, &Q_UR5);
        let qd_used: &[f64] = if with_velocity_terms { &qd } else { &zero };
        let tau = rnea(&model, &mut data, &q, qd_used, &qdd, &g, &[])
            .unwrap()
            .clone();
        world.set_torques(arm, tau.as_slice()).unwrap();
        if world.step().is_err() {
            // Diverged (overspeed): as bad as it gets.
            return f64::INFINITY;
        }
        let (qp, _, _) = brisk(t + dt, &Q_UR5);
        let qs = world.joint_positions(arm);
        for (a, b) in qs.iter().zip(&qp) {
            worst = worst.max((a - b).abs());
        }
    }
    worst
}

#[test]
fn open_loop_tracking_with_inverse_dynamics() {
    let good = open_loop_error(true);
    // Speeds up to 2.5 rad/s, accelerations up to 12 rad/s². Rapier treats the Coriolis terms
    // semi-implicitly (an O(dt) difference in q̈: 0.5 % per step at 2 rad/s, measured), and
    // open loop lets it accumulate: 2.2e-2 rad over 1 s measured. 0.05 rad bounds that;
    // dropping the velocity terms of τ (a model that disagrees on them) must be far worse.
    assert!(good < 0.05, "open-loop tracking error {good:e} rad");
    let bad = open_loop_error(false);
    assert!(
        bad > 5.0 * good,
        "without velocity terms {bad:e} vs {good:e}"
    );
}

/// A joint with a servo spring takes its explicit torque through the spring's rest
/// (`q_ref + (τ + k_d q̇_ref) / k_p`, `step.rs`), a joint without one as body loads. Both must
/// give the same motion: 0.5 s of `brisk`'s open-loop torques, with the damper `k_d` and a
/// moving `q̇_ref` on every joint, once with a negligible spring `k_p = 1e-9` (the rest path; its
/// own force, 1e-9 × ~1 rad, is 1e-10 of the torques) and once with none (the body loads). An
/// error in the rest (a sign, the `k_d q̇_ref` term) moves the arm by 1e-2 rad or more; the two
/// agree to 2.4e-13 rad (measured; dropping the `k_d q̇_ref` term from the rest: 0.5 rad).
#[test]
fn a_torque_through_the_spring_rest_moves_the_arm_as_body_loads_do() {
    let model = ur5();
    let settings = no_ground();
    let g = settings.gravity;
    let (q0, qd0, _) = brisk(0.0, &Q_UR5);
    let run = |kp: f64| {
        let (mut world, arm) = one_arm(model.clone(), &q0, settings);
        world.set_joint_state(arm, &q0, &qd0).unwrap();
        let mut data = Data::new(&model);
        let mut path = Vec::new();
        for k in 0..500 {
            let t = k as f64 * settings.dt;
            let (q, qd, qdd) = brisk(t + 0.5 * settings.dt, &Q_UR5);
            let tau = rnea(&model, &mut data, &q, &qd, &qdd, &g, &[])
                .unwrap()
                .clone();
            world.set_torques(arm, tau.as_slice()).unwrap();
            let (q1, qd1, _) = brisk(t + settings.dt, &Q_UR5);
            world
                .set_servo(arm, &q1, &qd1, &[kp; 6], &[2.0; 6])
                .unwrap();
            world.step().unwrap();
            path.extend_from_slice(world.joint_positions(arm));
        }
        path
    };
    let (sprung, loaded) = (run(1e-9), run(0.0));
    let worst = sprung
        .iter()
        .zip(&loaded)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f64, f64::max);
    // The damper and the torques do move the arm (the comparison is not of two rests).
    let moved = (loaded[loaded.len() - 6] - q0[0]).abs();
    eprintln!("the two paths differ by {worst:e} rad; the arm moved {moved:e} rad");
    // 1e-11 rad: 40× the measured 2.4e-13 (the negligible spring's own pull and rounding).
    assert!(worst < 1e-11, "the two paths differ by {worst:e} rad");
    assert!(moved > 1e-2, "the arm moved only {moved:e} rad");
}

/// The object hangs from the UR5 `arm`'s tool0 at rest; τ = G + Jᵀ F holds it.
struct Hanging {
    world: World,
    arm: RobotHandle,
    grasp: GraspHandle,
    object: Object,
    /// The planned grip wrench (robot on object, world axes, about the grasp point).
    wrench: Vector6<f64>,
}

fn hanging() -> Hanging {
    let model = ur5();
    let mut data = Data::new(&model);
    let settings = no_ground();
    let g = settings.gravity;
    let tool = model.frame_id("tool0").unwrap();
    forward_kinematics(&model, &mut data, &Q_UR5).unwrap();
    let x_tool = frame_placement(&model, &data, tool).unwrap();
    // The box's centre 6 cm in front of the tool face and off its axis by (−2, −3) cm (tool
    // axes): gravity makes a moment about the grip. The box (±10, ±5, ±5 cm) clears the tool.
    let grip_in_object = Placement {
        rotation: Matrix3::identity(),
        translation: Vector3::new(0.02, 0.03, -0.06),
    };
    let object_pose = x_tool.compose(&grip_in_object.inverse());
    let object = Object::new(
        Geometry::Box {
            size: Vector3::new(0.2, 0.1, 0.1),
        },
        ObjectMass::Mass(2.0),
    )
    .unwrap();
    // Robot on object at the grip (world axes): f = −m g, m = −r × m g, r = COM − grip.
    let f = -object.mass() * g;
    let r = object_pose.translation - x_tool.translation;
    let m = -r.cross(&(object.mass() * g));
    let wrench = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
    let ext = ExternalWrench {
        frame: tool,
        wrench,
    };
    let zero = [0.0; 6];
    let tau = rnea(&model, &mut data, &Q_UR5, &zero, &zero, &g, &[ext])
        .unwrap()
        .clone();
    let mut b = WorldBuilder::new(settings, object.clone(), object_pose);
    let arm = b.robot(RobotSpec {
        name: "arm".into(),
        model,
        base: Placement::identity(),
        q0: Q_UR5.to_vec(),
    });
    let grasp = b.grasp(GraspSpec {
        robot: arm,
        frame: tool,
        grip_in_object,
    });
    let mut world = b.build().unwrap();
    world.set_torques(arm, tau.as_slice()).unwrap();
    Hanging {
        world,
        arm,
        grasp,
        object,
        wrench,
    }
}

#[test]
fn hanging_object_reads_its_weight_and_moment() {
    let Hanging {
        mut world,
        arm,
        grasp,
        object,
        wrench: planned,
    } = hanging();
    // Open loop the hanging arm is an unstable equilibrium (the grasp's small compliance
    // shifts it): a stiff implicit servo on the planned q makes it stable, so the state
    // settles and the sensors can be read at rest. Its torque is part of τ_applied.
    let kp = [500.0; 6];
    let kd = [20.0; 6];
    world.set_servo(arm, &Q_UR5, &[0.0; 6], &kp, &kd).unwrap();
    for _ in 0..3000 {
        world.step().unwrap();
    }
    let m = *world.grasp(grasp);
    let o = world.object_state();
    // It hangs still.
    assert!(
        o.velocity.norm() < 1e-6 && o.angular_velocity.norm() < 1e-6,
        "{o:?}"
    );
    // The known answer from the object's statics in the simulated state: the robot carries the
    // weight, f = −m g, and its moment about the grip origin on the link, m = −(c − p) × m g.
    let g = world.settings().gravity;
    // About the grasp point on the object (the joint's frame 2: Rapier's impulse moment is
    // about it; the link's frame 1 is within closure_distance of it).
    let p = o.position + o.rotation * Vector3::new(0.02, 0.03, -0.06);
    let f = -object.mass() * g;
    let mm = -(o.position - p).cross(&(object.mass() * g));
    let expected = Vector6::new(f.x, f.y, f.z, mm.x, mm.y, mm.z);
    let rel = |w: &Vector6<f64>| {
        (
            (w.fixed_rows::<3>(0) - expected.fixed_rows::<3>(0)).norm() / f.norm(),
            (w.fixed_rows::<3>(3) - expected.fixed_rows::<3>(3)).norm() / mm.norm(),
        )
    };
    let (jf, jm) = rel(&m.wrench_joint);
    let (df, dm) = rel(&m.wrench_dynamics.expect("estimated every step by default"));
    // At rest both estimates are the static wrench up to the solver's residual (1e-6, the issue).
    assert!(
        jf < 1e-6 && jm < 1e-6,
        "joint estimate off: {jf:e} {jm:e}: {m:?}"
    );
    assert!(
        df < 1e-6 && dm < 1e-6,
        "dynamics estimate off: {df:e} {dm:e}: {m:?}"
    );
    // The fixed joint is an impulse constraint: it holds the grasp to g·dt² in position and
    // α·dt² in angle (α the object's angular acceleration under the gravity moment), 1e-5 m
    // and 1.5e-4 rad here, so the wrench differs from the planned one (nominal geometry) by
    // about that angle, relative.
    assert!(m.closure_distance < 5e-5 && m.closure_angle < 5e-4, "{m:?}");
    let off = (m.wrench_joint - planned).norm() / planned.norm();
    assert!(off < 5e-4, "measured vs planned: {off:e}");
}

#[test]
fn wrong_force_moves_the_object() {
    // The same set-up without the Jᵀ F part: the arm only holds itself, the object falls and
    // drags the arm down — the sensing must then see a different wrench (the test above could
    // otherwise pass with any constant).
    let Hanging {
        mut world,
        arm,
        grasp,
        wrench: expected,
        ..
    } = hanging();
    let model = ur5();
    let mut data = Data::new(&model);
    let g = world.settings().gravity;
    let tau = gravity(&model, &mut data, &Q_UR5, &g).unwrap().clone();
    world.set_torques(arm, tau.as_slice()).unwrap();
    for _ in 0..50 {
        world.step().unwrap();
    }
    let o = world.object_state();
    assert!(o.velocity.z < -1e-3, "the object should sag: {o:?}");
    let m = world.grasp(grasp);
    assert!((m.wrench_joint - expected).norm() > 0.1 * expected.norm());
}

#[test]
fn bad_input_is_a_typed_error() {
    let model = ur5();
    let mut b = parked_object(no_ground());
    b.robot(RobotSpec {
        name: "arm".into(),
        model: model.clone(),
        base: Placement::identity(),
        q0: vec![0.0; 5],
    });
    assert!(matches!(b.build(), Err(WorldError::Length { .. })));

    // One UR5 at Q_UR5 holding a small sphere at `object_at` by its frame `frame`.
    let sphere_grasp = |frame: FrameId, object_at: Vector3<f64>| {
        let sphere = Object::new(Geometry::Sphere { radius: 0.05 }, ObjectMass::Mass(1.0)).unwrap();
        let pose = Placement {
            rotation: Matrix3::identity(),
            translation: object_at,
        };
        let mut b = WorldBuilder::new(no_ground(), sphere, pose);
        let arm = b.robot(RobotSpec {
            name: "arm".into(),
            model: model.clone(),
            base: Placement::identity(),
            q0: Q_UR5.to_vec(),
        });
        b.grasp(GraspSpec {
            robot: arm,
            frame,
            grip_in_object: Placement::identity(),
        });
        b.build()
    };
    let frame = |name: &str| model.frame_id(name).unwrap();
    // A frame index past the model's frames.
    let past = model.frames.len();
    assert!(matches!(
        sphere_grasp(FrameId::new(past), Vector3::zeros()),
        Err(WorldError::FrameIndex { ref robot, index, .. }) if robot == "arm" && index == past
    ));
    // A grip frame on the fixed base.
    assert!(matches!(
        sphere_grasp(frame("base_link"), Vector3::zeros()),
        Err(WorldError::GripOnBase { .. })
    ));
    // A grasp that is not closed at t = 0.
    assert!(matches!(
        sphere_grasp(frame("tool0"), Vector3::new(2.0, 0.0, 0.0)),
        Err(WorldError::GraspNotClosed { ref robot, .. }) if robot == "arm"
    ));

    // A base inside another robot.
    let mut b = parked_object(no_ground());
    for name in ["a", "b"] {
        b.robot(RobotSpec {
            name: name.into(),
            model: model.clone(),
            base: Placement {
                rotation: Matrix3::identity(),
                translation: Vector3::new(0.0, 0.0, if name == "a" { 0.0 } else { 0.05 }),
            },
            q0: Q_UR5.to_vec(),
        });
    }
    match b.build() {
        Err(WorldError::InitialOverlap { a, b, .. }) => {
            assert!(
                a.contains("robot `a`") || b.contains("robot `a`"),
                "{a} / {b}"
            );
        }
        other => panic!("expected an overlap, got {other:?}"),
    }
}

/// Ticks (up to `limit`) that a free UR5 holding `Q_UR5` under gravity survives with the
/// default gains (kp = 200 N·m/rad, kd = 5 N·m·s/rad), applied explicitly (torque from the
/// state at the start of the tick) or through Rapier's implicit joint servo.
fn survives(implicit: bool, limit: usize) -> (usize, f64) {
    let model = ur5();
    let mut data = Data::new(&model);
    let settings = no_ground();
    let g = settings.gravity;
    let tau_g = gravity(&model, &mut data, &Q_UR5, &g).unwrap().clone();
    let (mut world, arm) = one_arm(model, &Q_UR5, settings);
    // Start 0.05 rad off on every joint so that the feedback has work to do.
    let q0: Vec<f64> = Q_UR5.iter().map(|q| q + 0.05).collect();
    world.set_joint_state(arm, &q0, &[0.0; 6]).unwrap();
    let (kp, kd) = ([200.0; 6], [5.0; 6]);
    if implicit {
        world.set_torques(arm, tau_g.as_slice()).unwrap();
        world.set_servo(arm, &Q_UR5, &[0.0; 6], &kp, &kd).unwrap();
    }
    for k in 0..limit {
        if !implicit {
            let q = world.joint_positions(arm).to_vec();
            let qd = world.joint_velocities(arm).to_vec();
            let tau: Vec<f64> = (0..6)
                .map(|j| tau_g[j] + kp[j] * (Q_UR5[j] - q[j]) - kd[j] * qd[j])
                .collect();
            world.set_torques(arm, &tau).unwrap();
        }
        if world.step().is_err() {
            return (k, f64::INFINITY);
        }
    }
    let q = world.joint_positions(arm);
    let err = q
        .iter()
        .zip(&Q_UR5)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    (limit, err)
}

#[test]
fn explicit_pd_diverges_where_the_implicit_servo_holds() {
    // The wrist links' inertia is ~1e-4 kg·m²: kd·dt / I ≫ 2, so explicit damping overshoots
    // and diverges within a few ticks at dt = 1 ms (measured: the overspeed check trips).
    let (explicit, _) = survives(false, 2000);
    assert!(explicit < 100, "explicit PD survived {explicit} ticks");
    // Backward Euler is stable for any gain: the implicit servo holds 2 s and pulls the arm
    // back from 0.05 rad off towards the set point. On the shoulder (I ≈ 2 kg·m²) these gains
    // give ω ≈ 10 rad/s and ζ ≈ 0.12, so the error decays as e^(−ζωt): to ~4e-3 rad after 2 s
    // (measured 6e-3); 0.01 rad checks that it decays rather than rings on.
    let (implicit, err) = survives(true, 2000);
    assert_eq!(implicit, 2000);
    assert!(err < 0.01, "implicit servo left {err:e} rad");
}

#[test]
fn contacts_outside_the_chain_are_reported() {
    // A UR5 without torques collapses under gravity onto the ground plane: the contact is
    // reported (link and ground named), not silently resolved.
    let model = ur5();
    // A collapsing arm spins its wrist past the speed limit before it lands (7.0 rad/s
    // against 6.28 at 0.21 s, without Rapier's relax pass): the overspeed check is not what
    // this test is about, so it is widened.
    let settings = WorldSettings {
        overspeed_factor: 10.0,
        ..WorldSettings::default()
    };
    let (mut world, _) = one_arm(model, &Q_UR5, settings);
    assert!(world.contacts().is_empty(), "{:?}", world.contacts());
    let mut seen = None;
    for _ in 0..3000 {
        if let Err(e) = world.step() {
            eprintln!("stopped: {e}");
            break;
        }
        if let Some(c) = world.contacts().first() {
            seen = Some(c.clone());
            break;
        }
    }
    let c = seen.expect("the falling arm touches the ground within 3 s");
    assert!(
        (c.a == Body::Ground) != (c.b == Body::Ground),
        "one side is the ground: {c:?}"
    );
    let link = if c.a == Body::Ground { &c.b } else { &c.a };
    assert!(
        matches!(link, Body::Link { robot, .. } if robot == "arm"),
        "{c:?}"
    );
    assert!(c.depth >= 0.0);
}

/// The 12 triangles of the box `[lo, hi]` (two per face; orientation does not matter to the
/// convex hull or the decomposition).
fn box_triangles(lo: [f32; 3], hi: [f32; 3]) -> Vec<[[f32; 3]; 3]> {
    let c = |i: u8| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ]
    .iter()
    .flat_map(|f| [[c(f[0]), c(f[1]), c(f[2])], [c(f[0]), c(f[2]), c(f[3])]])
    .collect()
}

/// `tris` as a binary STL: an 80-byte header, the count, 50 bytes a triangle (zero normal).
fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        stl.extend_from_slice(&[0u8; 12]);
        for x in t.iter().flatten() {
            stl.extend_from_slice(&x.to_le_bytes());
        }
        stl.extend_from_slice(&[0u8; 2]);
    }
    stl
}

#[test]
fn stl_collision_meshes_collide_and_missing_meshes_are_diagnosed() {
    // A one-joint pendulum whose bob's collision shape is an STL cube (binary, on disk next to
    // the URDF) and a second link whose mesh is missing: the cube must hit the ground when the
    // pendulum falls, and the missing mesh is a diagnostic, not an error.
    let dir = std::env::temp_dir().join(format!("loadshare-world-stl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stl = binary_stl(&box_triangles([-0.5; 3], [0.5; 3]));
    std::fs::write(dir.join("cube.stl"), &stl).unwrap();
    let urdf = r#"<robot name="pendulum">
      <link name="base"/>
      <link name="bob">
        <inertial><origin xyz="0.35 0 0"/><mass value="1"/>
          <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
        <collision><origin xyz="0.35 0 0"/>
          <geometry><mesh filename="cube.stl" scale="0.1 0.1 0.1"/></geometry></collision>
      </link>
      <link name="tag">
        <inertial><mass value="0.01"/>
          <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
        <collision><geometry><mesh filename="missing.stl"/></geometry></collision>
      </link>
      <joint name="swing" type="continuous"><parent link="base"/><child link="bob"/>
        <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/></joint>
      <joint name="tag_joint" type="fixed"><parent link="bob"/><child link="tag"/>
        <origin xyz="0.1 0 0"/></joint>
    </robot>"#;
    let options = UrdfOptions {
        mesh_dir: Some(dir.clone()),
        ..UrdfOptions::default()
    };
    let model = Arc::new(Model::from_urdf_str(urdf, &options).unwrap());
    let (mut world, _) = one_arm(model, &[0.0], WorldSettings::default());
    assert_eq!(world.diagnostics().len(), 1, "{:?}", world.diagnostics());
    assert!(world.diagnostics()[0].contains("missing.stl"));
    let mut hit = None;
    for _ in 0..2000 {
        world.step().unwrap();
        if let Some(c) = world.contacts().first() {
            hit = Some(c.clone());
            break;
        }
    }
    let c = hit.expect("the STL cube reaches the ground (its lowest point is 5 cm below it)");
    let link = if c.a == Body::Ground { &c.b } else { &c.a };
    assert!(
        matches!(link, Body::Link { link, .. } if link == "bob"),
        "{c:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The collision groups (decided once when the world is built, `filter` module) keep every pair
/// that can really touch: one arm swung through the other is reported, naming both robots,
/// while the links of one arm, which overlap at every joint, never are.
#[test]
fn an_arm_swung_through_the_other_is_reported() {
    let model = ur5();
    let mut b = parked_object(no_ground());
    // Upright (shoulder lift −π/2, wrist 1 −π/2): nothing overlaps at t = 0.
    let upright = [
        0.0,
        -std::f64::consts::FRAC_PI_2,
        0.0,
        -std::f64::consts::FRAC_PI_2,
        0.0,
        0.0,
    ];
    let a = b.robot(RobotSpec {
        name: "a".into(),
        model: Arc::clone(&model),
        base: Placement::identity(),
        q0: upright.to_vec(),
    });
    let other_base = Placement {
        rotation: Matrix3::identity(),
        translation: Vector3::new(0.0, 0.5, 0.0),
    };
    b.robot(RobotSpec {
        name: "b".into(),
        model: Arc::clone(&model),
        base: other_base,
        q0: upright.to_vec(),
    });
    let mut world = b.build().unwrap();
    world.step().unwrap();
    assert!(world.contacts().is_empty(), "{:?}", world.contacts());
    // Arm `a` laid out horizontally towards `b` (every joint at 0 but the pan): its upper arm
    // and forearm (0.43 m + 0.39 m) pass through `b`'s column 0.5 m away.
    let mut through = [0.0; 6];
    through[0] = std::f64::consts::FRAC_PI_2;
    let mut seen = None;
    for pan in [through[0], -through[0], 0.0, std::f64::consts::PI] {
        through[0] = pan;
        world.set_joint_state(a, &through, &[0.0; 6]).unwrap();
        let _ = world.step();
        if let Some(c) = world.contacts().iter().find(|c| {
            matches!((&c.a, &c.b), (Body::Link { robot: ra, .. }, Body::Link { robot: rb, .. })
                if ra != rb)
        }) {
            seen = Some(c.clone());
            break;
        }
    }
    let c = seen.expect("arm `a` swung through arm `b` touches it");
    assert!(c.depth > 0.0, "{c:?}");
    for contact in world.contacts() {
        if let (Body::Link { robot: ra, .. }, Body::Link { robot: rb, .. }) =
            (&contact.a, &contact.b)
        {
            assert_ne!(ra, rb, "a same-arm pair is reported: {contact:?}");
        }
    }
}

/// Issue #14: a concave mesh (a U: two prongs on a base) as a convex hull fills its notch, so a
/// ball resting in the notch overlaps it at t = 0; as a convex decomposition the notch stays
/// open and the same world builds.
#[test]
fn a_convex_decomposition_keeps_a_concave_mesh_open() {
    use loadshare_world::MeshCollision;
    let dir = std::env::temp_dir().join(format!("loadshare-world-u-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Three boxes (min, max) in the link frame, 12 triangles each, as one binary STL.
    let boxes = [
        ([-0.15, -0.05, 0.0], [-0.05, 0.05, 0.2]),
        ([0.05, -0.05, 0.0], [0.15, 0.05, 0.2]),
        ([-0.15, -0.05, -0.05], [0.15, 0.05, 0.0]),
    ];
    let tris: Vec<_> = boxes
        .iter()
        .flat_map(|&(lo, hi)| box_triangles(lo, hi))
        .collect();
    let stl = binary_stl(&tris);
    std::fs::write(dir.join("u.stl"), &stl).unwrap();
    let urdf = r#"<robot name="u">
      <link name="base"/>
      <link name="jaw">
        <inertial><mass value="1"/>
          <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
        <collision><geometry><mesh filename="u.stl"/></geometry></collision>
      </link>
      <joint name="j" type="revolute"><parent link="base"/><child link="jaw"/>
        <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
    </robot>"#;
    let options = UrdfOptions {
        mesh_dir: Some(dir.clone()),
        ..UrdfOptions::default()
    };
    let model = Arc::new(Model::from_urdf_str(urdf, &options).unwrap());
    // A 2 cm ball in the middle of the notch: 3 cm from each prong, 8 cm above the base.
    let ball = Object::new(Geometry::Sphere { radius: 0.02 }, ObjectMass::Mass(0.1)).unwrap();
    let pose = Placement {
        rotation: Matrix3::identity(),
        translation: Vector3::new(0.0, 0.0, 0.4),
    };
    let build = |meshes: MeshCollision| {
        let settings = WorldSettings {
            mesh_collision: meshes,
            ..no_ground()
        };
        let mut b = WorldBuilder::new(settings, ball.clone(), pose);
        b.robot(RobotSpec {
            name: "arm".into(),
            model: Arc::clone(&model),
            base: Placement::identity(),
            q0: vec![0.0],
        });
        b.build()
    };
    match build(MeshCollision::ConvexHull) {
        Err(WorldError::InitialOverlap { .. }) => {}
        other => panic!("the hull fills the notch: expected an overlap, got {other:?}"),
    }
    let world = build(MeshCollision::ConvexDecomposition).expect("the notch stays open");
    assert!(world.diagnostics().is_empty(), "{:?}", world.diagnostics());
    let _ = std::fs::remove_dir_all(&dir);
}
