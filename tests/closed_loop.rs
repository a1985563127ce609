//! The closed loop: the planned torques carry the object in the Rapier world.

use loadshare::dynamics::Geometry;
use loadshare::run::{RunStatus, run};
use loadshare::scenario::RunConfig;
use loadshare::summary::summarize;
use loadshare::world::{Object, ObjectMass};
use nalgebra::Vector3;

#[path = "support/two_ur5.rs"]
mod two_ur5;
use two_ur5::{two_ur5, waypoint};

#[test]
fn two_ur5_lift_and_turn() {
    let config = two_ur5(2.0);
    let out = run(&config, |_, _| {}).unwrap();
    let s = summarize(&out.records, &out.status, config.settle);
    eprintln!("{s:#?}");
    assert_eq!(out.status, RunStatus::Completed);
    assert_eq!(s.ticks, 2000);
    assert!(s.max_position_error <= 1e-3, "{}", s.max_position_error);
    assert!(
        s.max_orientation_error <= 1e-3,
        "{}",
        s.max_orientation_error
    );
    assert!(
        s.max_grip_wrench_error_rel <= 0.05,
        "{}",
        s.max_grip_wrench_error_rel
    );
    assert!(s.feedback_share <= 0.1, "{}", s.feedback_share);
    assert_eq!(s.torque_clamps, 0);
    assert_eq!(s.contact_ticks, 0, "{:?}", s.contact_pairs);
}

fn scenario(name: &str) -> RunConfig {
    let path = format!(
        "{}/assets/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    loadshare::scenario::load_file(std::path::Path::new(&path)).unwrap()
}

/// The acceptance figures for a validated plan (each bound with its reason):
/// tracking ≤ 1 mm and ≤ 1 mrad, grip wrench error ≤ 5 % after settling, feedback share ≤ 0.1,
/// no clamp, no contact.
fn assert_validated(config: &RunConfig) -> loadshare::summary::Summary {
    let out = run(config, |_, _| {}).unwrap();
    let s = summarize(&out.records, &out.status, config.settle);
    assert_eq!(out.status, RunStatus::Completed, "{}", config.name);
    assert_eq!(s.ticks, (config.duration / config.dt).round() as usize);
    assert!(
        s.max_position_error <= 1e-3,
        "{}: {}",
        config.name,
        s.max_position_error
    );
    assert!(
        s.max_orientation_error <= 1e-3,
        "{}: {}",
        config.name,
        s.max_orientation_error
    );
    assert!(
        s.max_grip_wrench_error_rel <= 0.05,
        "{}: {}",
        config.name,
        s.max_grip_wrench_error_rel
    );
    assert!(
        s.feedback_share <= 0.1,
        "{}: {}",
        config.name,
        s.feedback_share
    );
    assert_eq!(s.torque_clamps, 0, "{}", config.name);
    assert_eq!(s.contact_ticks, 0, "{}: {:?}", config.name, s.contact_pairs);
    s
}

#[test]
fn default_scenario_validates() {
    let config = loadshare::scenario::load_default().unwrap();
    assert_validated(&config);
}

#[test]
fn two_pandas_carry_a_box() {
    let config = scenario("two_panda_carry");
    assert_eq!(config.robots[0].model.nv(), 7, "fingers locked out");
    assert_validated(&config);
}

#[test]
fn three_arms_carry_a_plate() {
    let config = scenario("three_arm_plate");
    let s = assert_validated(&config);
    assert!(s.max_internal_planned_stiffness.is_some());
}

#[test]
fn saturating_wrist_moves_alpha_off_the_optimum() {
    let config = scenario("saturating_wrist");
    let out = run(&config, |_, _| {}).unwrap();
    let r = &out.records;
    assert_eq!(out.status, RunStatus::Completed);
    // Equal shares while at rest (symmetric cell, the optimum of eq. 18 without active bounds).
    let at_rest = r.ticks.iter().position(|t| t.t >= 0.4).unwrap();
    let a = r.grasp(at_rest, 1).alpha;
    assert!((a - 0.5).abs() < 1e-9, "alpha at rest {a}");
    // During the lift the right wrist's bound is active: its share drops well below ½.
    let min_right = (0..r.len())
        .map(|k| r.grasp(k, 1).alpha)
        .fold(1.0, f64::min);
    assert!(min_right < 0.47, "α_right only fell to {min_right}");
    let s = summarize(r, &out.status, config.settle);
    assert_eq!(
        s.torque_clamps, 0,
        "the 5 % margin leaves room for the feedback"
    );
    assert!(s.max_grip_wrench_error_rel <= 0.05);
}

#[test]
fn too_heavy_stops_with_robot_joint_and_time() {
    let config = scenario("too_heavy");
    let out = run(&config, |_, _| {}).unwrap();
    match &out.status {
        RunStatus::Infeasible { tick, time, reason } => {
            assert_eq!(*tick, 0);
            assert_eq!(*time, 0.0);
            assert!(
                reason.contains("robot `left`") && reason.contains("wrist_1_joint"),
                "{reason}"
            );
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    use loadshare::run::RunError;
    // Unreachable start: the object 5 m away.
    let mut config = two_ur5(0.1);
    for w in &mut config.waypoints {
        w.position.x += 5.0;
    }
    match run(&config, |_, _| {}) {
        Err(RunError::Plan(e)) => {
            let text = e.to_string();
            assert!(text.contains("left") && text.contains("t = 0"), "{text}");
        }
        other => panic!("expected a planning error, got {other:?}"),
    }
    // Unknown grip frame.
    let mut config = two_ur5(0.1);
    config.robots[1].grip_frame = "no_such_frame".into();
    let e = run(&config, |_, _| {}).unwrap_err();
    assert!(e.to_string().contains("no_such_frame"), "{e}");
    // A base inside the other robot: both bases at the same spot.
    let mut config = two_ur5(0.1);
    config.robots[1].base.translation = config.robots[0].base.translation;
    config.robots[1].base.rotation = config.robots[0].base.rotation;
    config.robots[1].grip_in_object = config.robots[0].grip_in_object;
    config.robots[1].q_seed = config.robots[0].q_seed.clone();
    match run(&config, |_, _| {}) {
        Err(RunError::World(e)) => assert!(e.to_string().contains("overlaps"), "{e}"),
        other => panic!("expected an overlap, got {other:?}"),
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

        /// Random box masses and lifts within reach: once settled, the measured grip forces add
        /// up to the object's m (p̈ − g) (Newton for the object; the impulse readings are
        /// independent of the plan).
        #[test]
        fn grip_forces_sum_to_the_objects_newton_force(
            mass in 0.5f64..6.0,
            lift in -0.05f64..0.1,
            yaw in -0.3f64..0.3,
        ) {
            let mut config = two_ur5(0.6);
            config.object = Object::new(
                Geometry::Box { size: Vector3::new(0.3, 0.2, 0.2) },
                ObjectMass::Mass(mass),
            ).unwrap();
            config.waypoints = vec![
                waypoint(0.0, [0.0, 0.0, 0.5], 0.0),
                waypoint(0.5, [0.0, 0.0, 0.5 + lift], yaw),
                waypoint(0.6, [0.0, 0.0, 0.5 + lift], yaw),
            ];
            let out = run(&config, |_, _| {}).unwrap();
            prop_assert_eq!(&out.status, &RunStatus::Completed);
            let r = &out.records;
            let g = config.gravity;
            let mut worst: f64 = 0.0;
            for k in (0..r.len()).filter(|&k| r.ticks[k].t > config.settle) {
                let sum: Vector3<f64> = (0..r.num_grasps())
                    .map(|i| r.grasp(k, i).measured.fixed_rows::<3>(0).into_owned())
                    .sum();
                // The simulated object's acceleration is the planned one up to tracking error;
                // use the plan's (exact) p̈.
                let expected = mass * (r.object[k].plan_acceleration - g);
                worst = worst.max((sum - expected).norm() / (mass * 9.81));
            }
            // The grip readings follow the plan to ~1 % (see the acceptance test); Newton's
            // sum must hold to the same order: 2 % of the weight.
            prop_assert!(worst < 0.02, "worst relative error {}", worst);
        }
    }
}

#[test]
fn without_feedback_the_chain_drifts_and_the_run_stops_naming_the_tick() {
    // Feed-forward alone (k_p = k_d = 0): the closed chain drifts off the plan until a joint
    // overspeeds (measured at t ≈ 1.5 s). The run stops there with the tick named and keeps
    // everything recorded up to it.
    let mut config = loadshare::scenario::load_default().unwrap();
    for r in &mut config.robots {
        r.kp.iter_mut().for_each(|k| *k = 0.0);
        r.kd.iter_mut().for_each(|k| *k = 0.0);
    }
    let out = run(&config, |_, _| {}).unwrap();
    match &out.status {
        RunStatus::Diverged { tick, time, reason } => {
            assert!(*tick > 100, "diverged too early: tick {tick}");
            assert_eq!(
                out.records.len(),
                *tick,
                "every tick before the stop is recorded"
            );
            assert!((time - (*tick + 1) as f64 * config.dt).abs() < 1e-9);
            assert!(reason.contains(&format!("tick {tick}")), "{reason}");
        }
        other => panic!("expected a divergence, got {other:?}"),
    }
}

#[test]
fn an_infeasible_tick_can_be_bridged_by_the_clamped_pseudo_inverse() {
    // The saturating-wrist cell with a heavier box: the lift is infeasible within the bounds
    // for a while. With on_infeasible = pseudo-inverse the run goes on, counting those ticks,
    // and the actuators saturate (clamps counted) instead of the run stopping.
    let mut config = scenario("saturating_wrist");
    config.object = Object::new(
        Geometry::Box {
            size: Vector3::new(0.3, 0.2, 0.2),
        },
        ObjectMass::Mass(14.0),
    )
    .unwrap();
    let stopped = run(&config, |_, _| {}).unwrap();
    assert!(
        matches!(stopped.status, RunStatus::Infeasible { .. }),
        "{:?}",
        stopped.status
    );
    config.on_infeasible = loadshare::scenario::OnInfeasible::PseudoInverse;
    let out = run(&config, |_, _| {}).unwrap();
    let s = summarize(&out.records, &out.status, config.settle);
    assert!(s.infeasible_ticks > 0, "{s:?}");
    assert!(!matches!(out.status, RunStatus::Infeasible { .. }));
    assert!(s.ticks > stopped.records.len());
}
