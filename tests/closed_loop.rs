//! The closed loop: the planned torques carry the object in the Rapier world.

use loadshare::records::RunStatus;
use loadshare::run::run;
use loadshare::scenario::{ArmBuilder, CellSpec, Feedback, ScenarioError, UrdfSource, load_str};
use loadshare::summary::summarize;
use nalgebra::Vector3;

#[path = "support/two_ur5.rs"]
mod two_ur5;
use two_ur5::{box_cell, left_arm, lift_and_turn, right_arm, two_ur5};

/// Figures measured on a validated run (`loadshare run <scenario> --json`, release build, on
/// the commit that set these bounds). The acceptance bounds are 3× these: a regression of a
/// few times fails, while the platform-to-platform spread of a deterministic simulation
/// (libm, FMA) is far below 3×.
struct Measured {
    /// `max_position_error_m`.
    position: f64,
    /// `max_orientation_error_rad`.
    orientation: f64,
    /// `max_grip_wrench_error_rel` (the whole run: `settle` is 0).
    grip: f64,
    /// `feedback_share`.
    feedback: f64,
}

/// The default scenario, measured: 9.45 µm, 17.0 µrad, 0.16 %, 7.5e-5 without Rapier's relax
/// pass (the default since issue #12's second session; with it 8.3 µm, 17.5 µrad, 0.25 %,
/// 9.0e-5; before issue #12: 10.3 µm, 18.7 µrad, 1.44 % after 50 ms, 4.5e-4). The position
/// bound stays on the lower 8.3 µm of before (3× it holds 9.45 µm): a bound is tightened,
/// never loosened.
const DEFAULT_MEASURED: Measured = Measured {
    position: 8.303e-6,
    orientation: 1.702e-5,
    grip: 0.001581,
    feedback: 7.469e-5,
};

/// A validated plan against what was measured on it: tracking, grip wrench error and feedback
/// share within 3× the measured figures, every tick run, no clamp, no contact.
fn assert_validated(config: &CellSpec, m: &Measured) -> loadshare::summary::Summary {
    let out = run(config, |_, _| {}).unwrap();
    let s = summarize(&out.records, &out.status, config.settle());
    let name = config.name();
    eprintln!(
        "{name}: position {:e} m, orientation {:e} rad, grip {:e}, feedback {:e}",
        s.max_position_error,
        s.max_orientation_error,
        s.max_grip_wrench_error_rel,
        s.feedback_share
    );
    assert_eq!(out.status, RunStatus::Completed, "{name}");
    assert_eq!(s.ticks, config.ticks());
    for (what, got, measured) in [
        ("max position error", s.max_position_error, m.position),
        (
            "max orientation error",
            s.max_orientation_error,
            m.orientation,
        ),
        ("max grip wrench error", s.max_grip_wrench_error_rel, m.grip),
        ("feedback share", s.feedback_share, m.feedback),
    ] {
        assert!(
            got <= 3.0 * measured,
            "{name}: {what} {got:e} is more than 3× the measured {measured:e}"
        );
    }
    assert_eq!(s.torque_clamps, 0, "{name}");
    assert_eq!(s.contact_ticks, 0, "{name}: {:?}", s.contact_pairs);
    s
}

#[test]
fn two_ur5_lift_and_turn() {
    let config = two_ur5(2.0);
    assert_eq!(config.ticks(), 2000);
    // Measured (this test's `--nocapture` output, 4 PGS iterations, 0.1 s pre-roll, the whole
    // run): 5.8 µm, 11.3 µrad, 0.18 %, 7.3e-5 (before issue #12: 6.4 µm, 13.0 µrad, 0.84 % after
    // 50 ms, 3.3e-4).
    // Without the relax pass (the default since): 6.4 µm, 11.2 µrad, 0.14 %, 6.6e-5; the
    // position bound stays on the lower 5.8 µm.
    let m = Measured {
        position: 5.757e-6,
        orientation: 1.117e-5,
        grip: 0.001383,
        feedback: 6.645e-5,
    };
    assert_validated(&config, &m);
}

fn scenario_path(name: &str) -> std::path::PathBuf {
    format!(
        "{}/assets/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    )
    .into()
}

fn scenario(name: &str) -> CellSpec {
    loadshare::scenario::load_file(&scenario_path(name)).unwrap()
}

/// Shipped scenario `name` with its text edited by `edit` (each `(from, to)` replaced once,
/// and required to be there).
fn scenario_edited(name: &str, edits: &[(&str, &str)]) -> CellSpec {
    load_edited(name, edits).unwrap()
}

/// [`scenario_edited`]'s load, with the scenario error of an edit that makes it invalid.
fn load_edited(name: &str, edits: &[(&str, &str)]) -> Result<CellSpec, ScenarioError> {
    let path = scenario_path(name);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "`{from}` is not in {name}.toml");
        text = text.replacen(from, to, 1);
    }
    let dir = path.parent().unwrap().to_path_buf();
    load_str(
        &text,
        &path.display().to_string(),
        &UrdfSource::Directory(dir),
    )
}

#[test]
fn default_scenario_validates() {
    let config = loadshare::scenario::load_default().unwrap();
    assert_validated(&config, &DEFAULT_MEASURED);
}

#[test]
fn two_pandas_carry_a_box() {
    let config = scenario("two_panda_carry");
    assert_eq!(config.arms()[0].dof(), 7, "fingers locked out");
    // Measured: 18.9 µm, 34.2 µrad, 0.42 %, 2.0e-4 (before issue #12: 29.1 µm, 31.2 µrad,
    // 0.51 % after 50 ms, 3.3e-4). The orientation bound stays on the lower 31.2 µrad of
    // before (3× it still holds 34.2 µrad): a bound is tightened, never loosened.
    // Without the relax pass (the default since): 18.8 µm, 34.7 µrad, 0.424 %, 2.05e-4; the
    // orientation, grip and feedback bounds stay on the lower figures with it.
    let m = Measured {
        position: 1.885e-5,
        orientation: 3.124e-5,
        grip: 0.004211,
        feedback: 2.047e-4,
    };
    assert_validated(&config, &m);
}

#[test]
fn three_arms_carry_a_plate() {
    let config = scenario("three_arm_plate");
    // Measured: 7.5 µm, 12.5 µrad, 0.20 %, 1.0e-4 (before issue #12: 6.4 µm, 13.2 µrad, 0.56 %
    // after 50 ms, 3.0e-4). The position bound stays on the lower 6.4 µm of before.
    // Without the relax pass (the default since): 8.7 µm, 12.7 µrad, 0.15 %, 9.5e-5; the
    // position and orientation bounds stay on the lower figures of before.
    let m = Measured {
        position: 6.422e-6,
        orientation: 1.246e-5,
        grip: 0.001517,
        feedback: 9.506e-5,
    };
    let s = assert_validated(&config, &m);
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
    let s = summarize(r, &out.status, config.settle());
    assert_eq!(
        s.torque_clamps, 0,
        "the 5 % margin leaves room for the feedback"
    );
    // Measured 0.47 % over the whole run (`loadshare run saturating_wrist.toml --json`; 0.55 %
    // with Rapier's relax pass, 0.67 % after 50 ms before issue #12): 3× that.
    assert!(
        s.max_grip_wrench_error_rel <= 3.0 * 0.004684,
        "{}",
        s.max_grip_wrench_error_rel
    );
}

#[test]
fn too_heavy_stops_with_robot_joint_and_time() {
    let config = scenario("too_heavy");
    let out = run(&config, |_, _| {}).unwrap();
    match &out.status {
        RunStatus::Infeasible {
            tick,
            time,
            text: reason,
            ..
        } => {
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
    let far = lift_and_turn(box_cell(0.1, 3.0), [5.0, 0.0, 0.0])
        .arm(left_arm())
        .arm(right_arm())
        .build()
        .unwrap();
    match run(&far, |_, _| {}) {
        Err(RunError::Plan(e)) => {
            let text = e.to_string();
            assert!(text.contains("left") && text.contains("t = 0"), "{text}");
        }
        other => panic!("expected a planning error, got {other:?}"),
    }
    // Unknown grip frame: refused when the cell is described, naming the key and the frame.
    let right = right_arm();
    let e = two_ur5::lift_and_turn(box_cell(0.1, 3.0), [0.0; 3])
        .arm(left_arm())
        .arm(ArmBuilder::new(
            "right",
            std::sync::Arc::new(
                loadshare::dynamics::Model::from_urdf_file(
                    two_ur5::asset("ur5.urdf"),
                    &Default::default(),
                )
                .unwrap(),
            ),
            "no_such_frame",
            *right.clone().build().unwrap().grip_in_object(),
        ))
        .build()
        .unwrap_err();
    assert_eq!(e.key, "robot[1].grip_frame");
    assert!(e.to_string().contains("no_such_frame"), "{e}");
    // A base inside the other robot: both arms at the left one's base, grip and seed.
    let twin = lift_and_turn(box_cell(0.1, 3.0), [0.0; 3])
        .arm(left_arm())
        .arm(two_ur5::left_arm_named("right"))
        .build()
        .unwrap();
    match run(&twin, |_, _| {}) {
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
            let config = box_cell(0.6, mass)
                .arm(left_arm())
                .arm(right_arm())
                .waypoint(two_ur5::waypoint(0.0, [0.0, 0.0, 0.5], 0.0))
                .waypoint(two_ur5::waypoint(0.5, [0.0, 0.0, 0.5 + lift], yaw))
                .waypoint(two_ur5::waypoint(0.6, [0.0, 0.0, 0.5 + lift], yaw))
                .build()
                .unwrap();
            let out = run(&config, |_, _| {}).unwrap();
            prop_assert_eq!(&out.status, &RunStatus::Completed);
            let r = &out.records;
            let g = *config.gravity();
            let mut worst: f64 = 0.0;
            for k in (0..r.len()).filter(|&k| r.ticks[k].t > config.settle()) {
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
    let config = scenario_edited(
        "two_ur5_lift_turn",
        &[("kp = 200.0", "kp = 0.0"), ("kd = 5.0", "kd = 0.0")],
    );
    assert!(
        config
            .arms()
            .iter()
            .all(|a| a.kp().iter().chain(a.kd()).all(|&g| g == 0.0))
    );
    let out = run(&config, |_, _| {}).unwrap();
    match &out.status {
        RunStatus::Diverged { tick, time, reason } => {
            assert!(*tick > 100, "diverged too early: tick {tick}");
            assert_eq!(
                out.records.len(),
                *tick,
                "every tick before the stop is recorded"
            );
            assert!((time - (*tick + 1) as f64 * config.dt()).abs() < 1e-9);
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
    let heavy = [("mass = 8.0", "mass = 14.0")];
    let config = scenario_edited("saturating_wrist", &heavy);
    let stopped = run(&config, |_, _| {}).unwrap();
    assert!(
        matches!(stopped.status, RunStatus::Infeasible { .. }),
        "{:?}",
        stopped.status
    );
    let config = scenario_edited(
        "saturating_wrist",
        &[
            heavy[0],
            (
                "on_infeasible = \"stop\"",
                "on_infeasible = \"pseudo-inverse\"",
            ),
        ],
    );
    let out = run(&config, |_, _| {}).unwrap();
    let s = summarize(&out.records, &out.status, config.settle());
    assert!(s.infeasible_ticks > 0, "{s:?}");
    assert!(!matches!(out.status, RunStatus::Infeasible { .. }));
    assert!(s.ticks > stopped.records.len());
}

/// The grip-wrench figures of one run: (first-tick error, whole-run error), joint reading.
fn grip_errors(config: &CellSpec) -> (f64, f64) {
    let out = run(config, |_, _| {}).unwrap();
    assert_eq!(out.status, RunStatus::Completed, "{}", config.name());
    let s = summarize(&out.records, &out.status, config.settle());
    eprintln!(
        "{}: first tick {:e}, whole run {:e}",
        config.name(),
        s.first_tick_grip_wrench_error_rel,
        s.max_grip_wrench_error_rel
    );
    (
        s.first_tick_grip_wrench_error_rel,
        s.max_grip_wrench_error_rel,
    )
}

/// Issue #12's acceptance: every shipped scenario that runs (`too_heavy` stops at tick 0 by
/// design and records nothing) starts converged, thanks to the pre-roll, and its grip wrenches
/// stay within 0.5 % of the plan over the whole run (`settle` is 0). The bounds are the goals
/// (1 % first tick, 0.5 % over the run) and 3× the measured figures, whichever is tighter. The
/// pad carry meets them with its `feedback = "external"`
/// (`a_pad_carry_follows_the_plan_only_without_the_servos_squeeze`).
#[test]
fn shipped_scenarios_start_converged_and_stay_converged() {
    // (scenario, measured first-tick error, measured whole-run error), from this test's
    // `--nocapture` output (release build, 4 PGS iterations, no relax pass, 0.1 s pre-roll).
    let measured: [(&str, f64, f64); 7] = [
        ("two_arm_pad_carry", 8.5e-4, 2.47e-3),
        ("torso_two_arm_carry", 8.6e-5, 9.67e-4),
        ("two_ur5_lift_turn", 6.7e-5, 1.58e-3),
        ("two_ur5_meshed", 6.7e-5, 1.58e-3),
        ("three_arm_plate", 9.2e-5, 1.52e-3),
        ("two_panda_carry", 3.9e-4, 4.24e-3),
        ("saturating_wrist", 2.4e-4, 4.68e-3),
    ];
    for (name, first, whole) in measured {
        let (got_first, got_whole) = grip_errors(&scenario(name));
        assert!(
            got_first <= (3.0 * first).min(0.01),
            "{name}: first-tick grip wrench error {got_first:e} (measured {first:e})"
        );
        assert!(
            got_whole <= (3.0 * whole).min(0.005),
            "{name}: grip wrench error over the run {got_whole:e} (measured {whole:e})"
        );
    }
}

/// Issue #12: a friction carry's grip wrenches follow the plan only without the servo's squeeze
/// (README "Feedback"). The pads slip about 30 µm over the box; the whole servo
/// (`feedback = "joint"`) pulls the arms against each other through the box to undo it, an
/// internal wrench, and the grip wrenches are 2.4 % off the plan over the run (measured);
/// `external` (the shipped setting) cancels that part: 0.25 % (measured). The bounds: joint
/// above 1 % (0.4× its measured figure), external under the 0.5 % goal, and at least 4× apart.
#[test]
fn a_pad_carry_follows_the_plan_only_without_the_servos_squeeze() {
    let external = scenario("two_arm_pad_carry");
    assert_eq!(external.feedback(), Feedback::External);
    let joint = scenario_edited(
        "two_arm_pad_carry",
        &[("feedback = \"external\"", "feedback = \"joint\"")],
    );
    assert_eq!(joint.feedback(), Feedback::Joint);
    let (_, e) = grip_errors(&external);
    let (_, j) = grip_errors(&joint);
    assert!(e < 0.005, "external: {e:e} over the run");
    assert!(
        j > 0.01 && j > 4.0 * e,
        "joint: {j:e} against external {e:e}"
    );
}

/// Issue #12: the planned centre of pressure keeps the pad's `cop_margin` (0.1 of the 4 cm
/// half-size by default) inside its edges on every tick (the plan's corners are inset), and
/// that margin is what lets `external` feedback hold the carry: with `cop_margin = 0` the plan
/// loads each pad on its upper edge (measured 40.0 mm of 40), the pad rocks on it once the
/// servo no longer holds it, and the run stops with status `slip` (measured at t = 0.084 s).
#[test]
fn the_pads_centre_of_pressure_keeps_its_margin() {
    let config = scenario("two_arm_pad_carry");
    let out = run(&config, |_, _| {}).unwrap();
    assert_eq!(out.status, RunStatus::Completed);
    let inner = 0.9 * 0.04;
    let mut widest = 0.0_f64;
    for k in 0..out.records.len() {
        for i in 0..2 {
            let p = out.records.pad(k, i).expect("a pad run records its pads");
            widest = widest.max(p.plan_centre_of_pressure[0].abs());
            widest = widest.max(p.plan_centre_of_pressure[1].abs());
        }
    }
    // 1e-9 m: the solver's tolerance on the corner forces, on a lever of 4 cm.
    assert!(
        widest <= inner + 1e-9,
        "planned centre of pressure at {widest} m"
    );
    // The plan uses the room it has (the pressure goes up to the inset edge: measured 36.0 mm).
    assert!(
        widest > 0.9 * inner,
        "planned centre of pressure only {widest} m"
    );

    let at_the_edge = scenario_edited(
        "two_arm_pad_carry",
        &[
            (
                "min_normal_force = 5.0 }",
                "min_normal_force = 5.0, cop_margin = 0.0 }",
            ),
            (
                "min_normal_force = 5.0 }",
                "min_normal_force = 5.0, cop_margin = 0.0 }",
            ),
        ],
    );
    let out = run(&at_the_edge, |_, _| {}).unwrap();
    assert!(
        matches!(out.status, RunStatus::Slip { .. }),
        "cop_margin = 0 with external feedback: {:?}",
        out.status
    );
}

/// Rapier's relax pass (`stabilization_iterations = 1`, its own default) moves the grip
/// wrenches away from the plan: on `saturating_wrist` the whole-run error is 0.55 % with it and
/// 0.47 % without (the default), and the arm-dynamics estimate, which does not read the joint
/// impulses, moves the same way (0.89 % against 0.78 %). Both must stay measurably worse with
/// the pass, by more than 5 % of the default's figure, or the default has lost its reason.
#[test]
fn the_relax_pass_moves_the_grip_wrenches_off_the_plan() {
    let default = scenario("saturating_wrist");
    assert_eq!(default.stabilization_iterations(), 0);
    let relaxed = scenario_edited(
        "saturating_wrist",
        &[(
            "pre_roll = 0.1",
            "pre_roll = 0.1\nstabilization_iterations = 1",
        )],
    );
    let figures = |config: &CellSpec| {
        let out = run(config, |_, _| {}).unwrap();
        assert_eq!(out.status, RunStatus::Completed);
        let s = summarize(&out.records, &out.status, config.settle());
        (
            s.max_grip_wrench_error_rel,
            s.max_grip_wrench_error_rel_dynamics,
        )
    };
    let (joint, dynamics) = figures(&default);
    let (joint_relaxed, dynamics_relaxed) = figures(&relaxed);
    eprintln!(
        "saturating_wrist: joint {joint:e} / relaxed {joint_relaxed:e}, arm dynamics {dynamics:e} / relaxed {dynamics_relaxed:e}"
    );
    assert!(joint_relaxed > 1.05 * joint && dynamics_relaxed > 1.05 * dynamics);
}

/// Without the pre-roll the run starts from the exact planned state and the first ticks' grip
/// wrenches are far off the plan while the constraint impulses build up: the start transient
/// the pre-roll removes.
#[test]
fn without_the_pre_roll_the_start_transient_returns() {
    // Measured first-tick errors without the pre-roll (4 PGS iterations): default 10.1 %,
    // three_arm_plate 15.1 %, two_panda_carry 11.4 %, saturating_wrist 22.4 %. The default's
    // 10.1 % is too close to 10 % for a bound there: it is held to > 5 %, still 70× its
    // first-tick error with the pre-roll.
    for (name, above) in [
        ("two_ur5_lift_turn", 0.05),
        ("three_arm_plate", 0.10),
        ("two_panda_carry", 0.10),
        ("saturating_wrist", 0.10),
    ] {
        let config = scenario_edited(name, &[("pre_roll = 0.1", "pre_roll = 0.0")]);
        assert_eq!(config.pre_roll_ticks(), 0);
        let (first, _) = grip_errors(&config);
        assert!(
            first > above,
            "{name}: without the pre-roll the first tick is only {first:e} off"
        );
    }
}

/// Rapier's default of one PGS iteration leaves the grasp welds under-converged: on the default
/// scenario the grip wrench error over the run is 1.44 % with one iteration and 0.16 % with the
/// default four (measured, no relax pass), so one iteration must be at least 3× worse.
#[test]
fn one_pgs_iteration_is_measurably_worse_than_the_default() {
    let default = loadshare::scenario::load_default().unwrap();
    assert_eq!(default.pgs_iterations(), 4);
    let one = scenario_edited(
        "two_ur5_lift_turn",
        &[("pgs_iterations = 4", "pgs_iterations = 1")],
    );
    let (_, with_default) = grip_errors(&default);
    let (_, with_one) = grip_errors(&one);
    assert!(
        with_one > 3.0 * with_default,
        "one PGS iteration {with_one:e} vs the default {with_default:e}"
    );
}

/// Issue #17: the collision groups keep the pairs that cannot meet (links of one arm, a grasping
/// link and the object) out of the narrow phase. The default cell tracked 41 pairs before them.
/// Measured: 8, with the ground a bounded slab (19 with the ground a half-space, which the
/// broad phase pairs with every moving body; 41 before the collision groups).
const PAIRS_MEASURED: usize = 8;

#[test]
fn the_default_cell_tracks_only_pairs_that_can_meet() {
    let spec = loadshare::scenario::load_default().unwrap();
    let mut runner = loadshare::run::Runner::new(&spec).unwrap();
    let mut most = 0;
    while runner.tick().unwrap() == loadshare::run::TickOutcome::Running {
        most = most.max(runner.world().tracked_pairs());
    }
    eprintln!("most pairs tracked in a tick: {most}");
    assert!(most <= PAIRS_MEASURED, "{most} pairs tracked");
}

/// Issue #14: the shipped meshed description resolves every `package://` collision mesh (STL,
/// COLLADA and OBJ) through the scenario's `package_dirs`, the world builds their hulls, and
/// the run carries the box as the cylinder arms do, with no false contact.
#[test]
fn the_meshed_arms_resolve_their_meshes_and_carry_the_box() {
    use loadshare::dynamics::Geometry;
    let config = scenario("two_ur5_meshed");
    for arm in config.arms() {
        let m = arm.model();
        assert_eq!(m.collisions.len(), 7, "{}", arm.name());
        for c in &m.collisions {
            match &c.geometry {
                Geometry::Mesh { resolved, .. } => {
                    assert!(
                        resolved.is_some(),
                        "{}: {} not resolved",
                        arm.name(),
                        c.link
                    )
                }
                other => panic!("{}: {} is {other:?}", arm.name(), c.link),
            }
        }
        assert!(m.diagnostics.is_empty(), "{:?}", m.diagnostics);
    }
    // The world built a hull of every mesh (an unreadable one would be a diagnostic).
    let runner = loadshare::run::Runner::new(&config).unwrap();
    assert!(
        runner.world().diagnostics().is_empty(),
        "{:?}",
        runner.world().diagnostics()
    );
    drop(runner);
    // The same figures as the default scenario within 3× (the hulls sit inside the cylinders).
    assert_validated(&config, &DEFAULT_MEASURED);
}

/// Issue #13: a streaming run (the CLI's) hands its records to its sinks in chunks and keeps
/// none: the chunks are exactly the in-memory run's records, the arm-dynamics estimate across
/// a chunk boundary included (it steps from the previous chunk's last tick), and the summary's
/// accumulator gives the in-memory summary. The default run's 2,500 ticks: nine boundaries
/// (chunks of 256 ticks), the last chunk shorter.
#[test]
fn a_streaming_run_records_what_the_in_memory_run_records() {
    use loadshare::records::{History, RecordSink};
    use loadshare::run::{CHUNK_TICKS, Runner, TickOutcome};
    use loadshare::summary::SummaryAccumulator;
    let config = scenario("two_ur5_lift_turn");
    assert!(config.ticks() > 2 * CHUNK_TICKS && !config.ticks().is_multiple_of(CHUNK_TICKS));
    let whole = run(&config, |_, _| {}).unwrap();

    struct Both {
        history: History,
        summary: SummaryAccumulator,
        chunks: Vec<usize>,
        held: usize,
    }
    impl RecordSink for Both {
        fn record(&mut self, chunk: &loadshare::Records) {
            self.chunks.push(chunk.len());
            self.held = self.held.max(chunk.len());
            self.history.record(chunk);
            self.summary.record(chunk);
        }
    }
    let mut sink = Both {
        history: History::new(usize::MAX),
        summary: SummaryAccumulator::new(config.settle()),
        chunks: Vec::new(),
        held: 0,
    };
    let mut runner = Runner::streaming(&config, &mut sink).unwrap();
    while runner.tick().unwrap() == TickOutcome::Running {
        assert!(runner.records().len() <= CHUNK_TICKS);
    }
    let end = runner.finish();
    assert_eq!(end.status, whole.status);
    assert!(end.records.is_empty(), "the streaming run kept its ticks");
    let full = config.ticks() / CHUNK_TICKS;
    let mut expected = vec![CHUNK_TICKS; full];
    expected.push(config.ticks() - full * CHUNK_TICKS);
    assert_eq!(sink.chunks, expected);
    let streamed = sink.history.into_records(&end.records);
    let w = &whole.records;
    assert_eq!(streamed.stride, 1);
    assert_eq!(streamed.ticks.len(), w.ticks.len());
    for (a, b) in streamed.ticks.iter().zip(&w.ticks) {
        // Everything but the solve's wall time, which differs between any two runs.
        assert_eq!((a.t, a.clamps, a.contacts), (b.t, b.clamps, b.contacts));
        assert_eq!(a.internal_measured_euclidean, b.internal_measured_euclidean);
    }
    assert_eq!(streamed.object, w.object);
    assert_eq!(streamed.arms, w.arms);
    // Grasp rows bit for bit, NaN-aware (an estimate is NaN where J Jᵀ is singular).
    for (k, (a, b)) in streamed.grasps.iter().zip(&w.grasps).enumerate() {
        let same = |x: &nalgebra::Vector6<f64>, y: &nalgebra::Vector6<f64>| {
            x.iter()
                .zip(y.iter())
                .all(|(u, v)| u.to_bits() == v.to_bits())
        };
        assert!(
            same(&a.measured_dynamics, &b.measured_dynamics)
                && same(&a.measured, &b.measured)
                && same(&a.planned, &b.planned),
            "grasp row {k}"
        );
    }
    let s_stream = sink.summary.finish(&end.records, &end.status);
    let s_whole = summarize(&whole.records, &whole.status, config.settle());
    assert_eq!(s_stream.ticks, s_whole.ticks);
    assert_eq!(s_stream.max_position_error, s_whole.max_position_error);
    assert_eq!(s_stream.rms_position_error, s_whole.rms_position_error);
    assert_eq!(
        s_stream.max_grip_wrench_error_rel,
        s_whole.max_grip_wrench_error_rel
    );
    assert_eq!(
        s_stream.max_grip_wrench_error_rel_dynamics,
        s_whole.max_grip_wrench_error_rel_dynamics
    );
    assert_eq!(
        s_stream.first_tick_grip_wrench_error_rel,
        s_whole.first_tick_grip_wrench_error_rel
    );
    assert_eq!(
        s_stream.max_internal_measured_euclidean,
        s_whole.max_internal_measured_euclidean
    );
    assert_eq!(s_stream.max_closure, s_whole.max_closure);
    // The sums of squares are taken per chunk and arm, in another order than the whole's:
    // equal to rounding (1e-12 relative is 10⁴ ulp, far above the ~10 of the reordering).
    assert!(
        (s_stream.feedback_share - s_whole.feedback_share).abs() <= 1e-12 * s_whole.feedback_share,
        "{} vs {}",
        s_stream.feedback_share,
        s_whole.feedback_share
    );
}

/// `torso_two_arm_carry` (issue #15), measured: 6.16 µm, 26.9 µrad, 0.097 %, 2.75e-4 without
/// Rapier's relax pass, the default since (6.39 µm, 26.9 µrad, 0.097 %, 2.8e-4 with it; with the
/// arms' gains on the waist too, 236 µrad: its 0.7 Hz servo mode rang; the scenario's waist
/// gains damp it).
const TORSO_MEASURED: Measured = Measured {
    position: 6.161e-6,
    orientation: 2.693e-5,
    grip: 9.672e-4,
    feedback: 2.751e-4,
};

/// Issue #15: one robot with two grips (two UR5-class arms on one waist) carries the box
/// through the closed loop, with the coupled distribution, as the other shipped scenarios do:
/// tracking, grip wrench error (each grip's grasp joint against the plan) and feedback share.
#[test]
fn one_robot_with_two_grips_carries_the_box() {
    let config = scenario("torso_two_arm_carry");
    assert_eq!(config.arms().len(), 1);
    assert_eq!(config.arms()[0].grips().len(), 2);
    let s = assert_validated(&config, &TORSO_MEASURED);
    // Both grips are recorded, named, and each carries half the box at rest (symmetric cell).
    let out = run(&config.clone().with_max_ticks(1), |_, _| {}).unwrap();
    let names: Vec<&str> = out.records.grips.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["left", "right"]);
    for k in 0..2 {
        let a = out.records.grasp(0, k).alpha;
        // The symmetric static split, to the solver's precision (1e-9: the planned
        // configurations are mirror images only to the IK tolerance, 1e-10).
        assert!((a - 0.5).abs() < 1e-9, "grip {k}: α = {a}");
    }
    assert!(s.first_tick_grip_wrench_error_rel < 0.01);
}

/// The solver's object state of a trajectory sample (as the run builds it).
fn object_state_of(
    spec: &CellSpec,
    s: &loadshare::plan::ObjectSample,
) -> loadshare::solver::ObjectState {
    let o = spec.object();
    loadshare::solver::ObjectState {
        mass: o.mass(),
        inertia: s.rotation * o.inertia() * s.rotation.transpose(),
        acceleration: s.acceleration,
        angular_velocity: s.angular_velocity,
        angular_acceleration: s.angular_acceleration,
    }
}

/// Issue #15: with the shared joint (the waist) locked, no joint carries both grips, and the
/// coupled distribution of the one robot is the separable one of Choi–Lee's reduction (each
/// grip a robot): the same shares to 1e-12, and the robot's torque the sum of the two
/// separable ones (each holds the shared bias `u` once).
#[test]
fn coupled_is_separable_when_the_shared_joints_are_locked() {
    use loadshare::cell::{CooperativeCell, JointState};
    use loadshare::solver::{
        CoupledOutcome, CoupledSolver, LoadMethod, LoadOutcome, LoadProblem, LoadSolver,
        RobotTerms, SolverSettings,
    };
    let spec = scenario_edited(
        "torso_two_arm_carry",
        &[
            (
                "effort_scale = 1.0",
                "effort_scale = 1.0\nlock = { waist = 0.0 }",
            ),
            ("q_seed = [0.0, 0.0, -1.2", "q_seed = [0.0, -1.2"),
            // The waist's own gains go with it.
            ("kp = [4000.0, 200.0", "kp = [200.0"),
            ("kd = [200.0, 5.0", "kd = [5.0"),
        ],
    );
    assert_eq!(spec.arms()[0].dof(), 12);
    let plan = loadshare::plan::Plan::new(&spec).unwrap();
    let mut cell = CooperativeCell::new(&spec);
    let g = *spec.gravity();
    let settings = SolverSettings::default();
    let mut coupled = CoupledSolver::with_method(LoadMethod::Exact, &settings);
    let mut separable = LoadSolver::with_method(LoadMethod::Exact, &settings);
    let mut compared = 0;
    for k in (0..=plan.ticks()).step_by(100) {
        let s = plan.sample(k);
        let arm = plan.arm(0);
        let state = [JointState {
            q: arm.q(k),
            qd: arm.qd(k),
            qdd: arm.qdd(k),
        }];
        let obj = object_state_of(&spec, s);
        let cp = cell
            .coupled_problem(obj.clone(), &s.position, &g, &state)
            .unwrap();
        assert!(!cp.is_separable(), "one robot with two grips");
        let robot = &cp.robots()[0];
        let terms: Vec<RobotTerms> = robot
            .grips
            .iter()
            .map(|grip| RobotTerms {
                jacobian: grip.jacobian.clone(),
                offset: grip.offset,
                bias: robot.bias.clone(),
                tau_min: robot.tau_min.clone(),
                tau_max: robot.tau_max.clone(),
                weights: robot.weights.clone(),
            })
            .collect();
        let sp = LoadProblem::new(obj, g, terms).unwrap();
        let CoupledOutcome::Optimal(c) = coupled.solve(&cp).unwrap() else {
            panic!("tick {k}: coupled infeasible");
        };
        let c = c.clone();
        let LoadOutcome::Optimal(d) = separable.solve(&sp).unwrap() else {
            panic!("tick {k}: separable infeasible");
        };
        for i in 0..2 {
            assert!(
                (c.alpha[i] - d.alpha[i]).abs() <= 1e-12,
                "tick {k} grip {i}: α {} vs {}",
                c.alpha[i],
                d.alpha[i]
            );
        }
        let sum = &d.torques[0] + &d.torques[1] - &robot.bias;
        let scale = sum.amax().max(1.0);
        // Torques are affine in α with O(100 N·m) terms: 1e-12 in α is ~1e-10 N·m.
        assert!(
            (&c.torques[0] - &sum).amax() <= 1e-9 * scale,
            "tick {k}: torques {} vs {}",
            c.torques[0],
            sum
        );
        compared += 1;
    }
    assert!(compared >= 20);
}

/// Issue #15: the coupled distribution's torques of the one robot are its inverse dynamics with
/// both grips' wrenches applied, computed independently by the external-wrench RNEA of the
/// model: `τ = u + J_leftᵀ F_left + J_rightᵀ F_right`; the waist's torque is the one both
/// grips load.
#[test]
fn the_torso_torque_is_the_inverse_dynamics_with_both_grip_wrenches() {
    use loadshare::cell::{CooperativeCell, JointState};
    use loadshare::dynamics::{Data, ExternalWrench, rnea};
    use loadshare::solver::{CoupledOutcome, CoupledSolver, LoadMethod, SolverSettings};
    let spec = scenario("torso_two_arm_carry");
    let arm = &spec.arms()[0];
    let plan = loadshare::plan::Plan::new(&spec).unwrap();
    let mut cell = CooperativeCell::new(&spec);
    let mut solver = CoupledSolver::with_method(LoadMethod::Exact, &SolverSettings::default());
    let mut data = Data::new(arm.model());
    let g = *spec.gravity();
    let g_base = arm.base().rotation.transpose() * g;
    let mut waist_loaded = false;
    for k in [0, 400, 800, 1200, 2000] {
        let s = plan.sample(k);
        let p = plan.arm(0);
        let state = [JointState {
            q: p.q(k),
            qd: p.qd(k),
            qdd: p.qdd(k),
        }];
        let cp = cell
            .coupled_problem(object_state_of(&spec, s), &s.position, &g, &state)
            .unwrap();
        let CoupledOutcome::Optimal(d) = solver.solve(&cp).unwrap() else {
            panic!("tick {k}: infeasible");
        };
        let rt = arm.base().rotation.transpose();
        let external: Vec<ExternalWrench> = arm
            .grips()
            .iter()
            .zip(&d.grip_wrenches)
            .map(|(grip, w)| {
                let f = rt * w.fixed_rows::<3>(0);
                let m = rt * w.fixed_rows::<3>(3);
                ExternalWrench {
                    frame: grip.frame(),
                    wrench: nalgebra::Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z),
                }
            })
            .collect();
        let tau = rnea(
            arm.model(),
            &mut data,
            p.q(k),
            p.qd(k),
            p.qdd(k),
            &g_base,
            &external,
        )
        .unwrap()
        .clone();
        let scale = tau.amax().max(1.0);
        // Two algorithms (RNEA's backward pass vs u + Jᵀ F) on the same numbers: 1e-12
        // relative is far above their rounding (~1e-15) and far below any modelling error.
        assert!(
            (&tau - &d.torques[0]).amax() <= 1e-12 * scale,
            "tick {k}: rnea {tau} vs distribution {}",
            d.torques[0]
        );
        // Without the grips' wrenches the waist holds only its own dynamics: the grips load it.
        let alone = rnea(
            arm.model(),
            &mut data,
            p.q(k),
            p.qd(k),
            p.qdd(k),
            &g_base,
            &[],
        )
        .unwrap()[0];
        waist_loaded |= (tau[0] - alone).abs() > 1e-3;
    }
    assert!(
        waist_loaded,
        "the grip wrenches never changed the waist torque"
    );
}

/// Issue #15: an infeasible tick of a multi-grip robot names the robot, the joint, the bound
/// and the grips that load the joint (a 60 kg box: each arm's wrist_1 at its lower bound).
#[test]
fn a_box_too_heavy_for_the_torso_names_joints_and_the_grips_loading_them() {
    let config = scenario_edited("torso_two_arm_carry", &[("mass = 3.0 ", "mass = 60.0 ")]);
    let out = run(&config, |_, _| {}).unwrap();
    match &out.status {
        RunStatus::Infeasible { tick, text, .. } => {
            assert_eq!(*tick, 0);
            for needle in [
                "robot `torso`",
                "joint `left_wrist_1_joint` at tau_min",
                "loaded by grip `left`",
                "joint `right_wrist_1_joint` at tau_min",
                "loaded by grip `right`",
            ] {
                assert!(text.contains(needle), "`{needle}` not in: {text}");
            }
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
}

/// Issue #15: mistakes in a robot's grips are scenario errors naming the key, its line and the
/// grip: an unknown frame, a grip named twice, one frame for two grips, both shapes of the
/// grip keys at once, and neither.
#[test]
fn grip_mistakes_name_the_grip_and_the_key() {
    let path = scenario_path("torso_two_arm_carry");
    let text = std::fs::read_to_string(&path).unwrap();
    let dir = UrdfSource::Directory(path.parent().unwrap().to_path_buf());
    let load = |t: &str| load_str(t, "torso.toml", &dir);
    let cases: [(&str, String, &[&str]); 5] = [
        (
            "unknown frame",
            text.replacen("frame = \"right_tool0\"", "frame = \"right_tool9\"", 1),
            &[
                "robot[0].grip[1].frame",
                "grip `right`",
                "no frame `right_tool9`",
            ],
        ),
        (
            "a grip named twice",
            text.replacen("name = \"right\"", "name = \"left\"", 1),
            &["robot[0].grip[1].name", "grip `left` is named twice"],
        ),
        (
            "one frame, two grips",
            text.replacen("frame = \"right_tool0\"", "frame = \"left_tool0\"", 1),
            &["robot[0].grip[1].frame", "already grip `left`'s"],
        ),
        (
            "grip_frame with grip tables",
            text.replacen(
                "effort_scale = 1.0",
                "effort_scale = 1.0\ngrip_frame = \"left_tool0\"",
                1,
            ),
            &[
                "robot[0].grip_frame",
                "names each grip's frame in its table",
            ],
        ),
        (
            "no grip",
            text.split("[[robot.grip]]").next().unwrap().to_string()
                + &text[text.find("[[waypoint]]").unwrap()..],
            &["robot[0].grip", "missing: `grip_frame` and `grip`"],
        ),
    ];
    for (what, t, needles) in cases {
        let e = load(&t).err().unwrap_or_else(|| panic!("{what}: accepted"));
        let msg = e.to_string();
        assert!(e.line > 0, "{what}: no line in {msg}");
        for n in needles {
            assert!(msg.contains(n), "{what}: `{n}` not in: {msg}");
        }
    }
}

/// Issue #12: mistakes in the feedback mode and the pads' centre-of-pressure margin are scenario
/// errors naming the key and its line: an unknown mode, `external` on a robot with two grips
/// (which robot, how many), and a margin outside [0, 1).
#[test]
fn feedback_and_cop_margin_mistakes_name_the_key() {
    let pad = "min_normal_force = 5.0 }";
    // (what, scenario, (from, to), what the message must name)
    type Case<'a> = (&'a str, &'a str, (&'a str, &'a str), &'a [&'a str]);
    let cases: [Case; 4] = [
        (
            "unknown mode",
            "two_arm_pad_carry",
            ("feedback = \"external\"", "feedback = \"sideways\""),
            &[
                "controller.feedback",
                "unknown `sideways` (joint, external)",
            ],
        ),
        (
            "external with two grips",
            "torso_two_arm_carry",
            ("[controller]\n", "[controller]\nfeedback = \"external\"\n"),
            &[
                "controller.feedback",
                "`external` needs one grip per robot; robot `torso` has 2",
            ],
        ),
        (
            "a margin of 1",
            "two_arm_pad_carry",
            (pad, "min_normal_force = 5.0, cop_margin = 1.0 }"),
            &["robot[0].pad.cop_margin", "1 must be in [0, 1)"],
        ),
        (
            "a negative margin",
            "two_arm_pad_carry",
            (pad, "min_normal_force = 5.0, cop_margin = -0.1 }"),
            &["robot[0].pad.cop_margin", "-0.1 must be in [0, 1)"],
        ),
    ];
    for (what, name, edit, needles) in cases {
        let e = load_edited(name, &[edit])
            .err()
            .unwrap_or_else(|| panic!("{what}: accepted"));
        let msg = e.to_string();
        eprintln!("{what}: {msg}");
        assert!(e.line > 0, "{what}: no line in {msg}");
        for n in needles {
            assert!(msg.contains(n), "{what}: `{n}` not in: {msg}");
        }
    }
}

/// Issue #16: two arms carry the box between friction pads, no weld (`two_arm_pad_carry`): the
/// planned squeeze holds it through the lift and turn. Measured (issue #12's settings: friction
/// in both Rapier passes, `cop_margin` 0.1, `external` feedback): 28 µm, 160 µrad, slip
/// 0.034 mm, twist 0.011 mrad, pad forces within 0.06 % of the plan (of the largest), moments
/// 0.25 %. The bounds: slip ≤ 0.5 mm, tracking ≤ 1 mm and 1 mrad, pad normal forces
/// within 5 % of the plan, the measured forces inside the true friction cone on every tick.
#[test]
fn two_arms_carry_the_box_between_pads_by_friction() {
    let config = scenario("two_arm_pad_carry");
    let out = run(&config, |_, _| {}).unwrap();
    assert_eq!(out.status, RunStatus::Completed);
    let s = summarize(&out.records, &out.status, config.settle());
    eprintln!(
        "pads: position {:e} m, orientation {:e} rad, slip {:e} m, twist {:e} rad, force {:e}",
        s.max_position_error,
        s.max_orientation_error,
        s.max_closure.0,
        s.max_closure.1,
        s.max_grip_force_error_rel
    );
    assert!(s.max_position_error <= 1e-3 && s.max_orientation_error <= 1e-3);
    assert!(s.max_closure.0 <= 5e-4, "slip {} m", s.max_closure.0);
    assert_eq!(s.contact_ticks, 0, "{:?}", s.contact_pairs);
    let r = &out.records;
    let mu = 0.8;
    let mut least_margin = f64::INFINITY;
    for k in 0..r.len() {
        let o = &r.object[k];
        let q = o.sim_quaternion;
        let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q[0], q[1], q[2], q[3],
        ));
        for (i, arm) in config.arms().iter().enumerate() {
            let g = r.grasp(k, i);
            // The pad's inward normal in the world: the grip frame's z on the object.
            let n = rot * arm.grip_in_object().rotation.column(2).into_owned();
            let (fp, fm) = (
                g.planned.fixed_rows::<3>(0).into_owned(),
                g.measured.fixed_rows::<3>(0).into_owned(),
            );
            let (np, nm) = (fp.dot(&n), fm.dot(&n));
            assert!(nm > 0.0, "tick {k} pad {i}: no pressure");
            assert!(
                (nm - np).abs() <= 0.05 * np,
                "tick {k} pad {i}: normal {nm} vs plan {np}"
            );
            let tangential = (fm - n * nm).norm();
            least_margin = least_margin.min(mu * nm - tangential);
        }
    }
    // The measured force of each pad (its corners' sum) inside the true cone, with room.
    assert!(
        least_margin > 0.0,
        "a pad left its friction cone: margin {least_margin} N"
    );
    eprintln!("least friction margin of the measured pad forces: {least_margin} N");
    // The summary's pad figures say the same: inside the cone (measured 20.5 N), normal forces
    // within 5 % of the plan (measured 0.043 %), slip the grasp closure's.
    let p = s.pads.expect("a pad run has pad figures");
    assert!(p.min_friction_margin > 0.0 && p.min_planned_friction_margin > 0.0);
    assert!(p.max_normal_force_error_rel <= 0.05, "{p:?}");
    assert_eq!(p.max_slip, s.max_closure.0);
}

/// Issue #16: pads too slippery for the torque bounds are infeasible at the first tick, and the
/// diagnostic names the robots' pad cones, the smallest friction coefficient that would do
/// (μ_min ≈ 0.048 for the given 0.02, margins kept), which then works, and the joints at their
/// torque bounds there.
#[test]
fn pads_too_slippery_stop_naming_the_minimum_friction() {
    let config = scenario("pads_too_slippery");
    let out = run(&config, |_, _| {}).unwrap();
    let RunStatus::Infeasible { tick, text, .. } = &out.status else {
        panic!("expected infeasible, got {:?}", out.status);
    };
    assert_eq!(*tick, 0);
    // What binds besides the cones: at the smallest μ, both arms' shoulder-lift joints at
    // tau_max and wrist-1 joints at tau_min (the squeeze they can give).
    for needle in [
        "robot `left`",
        "robot `right`",
        "friction cone",
        "smallest friction coefficient",
        "at their torque bounds",
        "robot `left` joint `shoulder_lift_joint` at tau_max",
        "robot `right` joint `wrist_1_joint` at tau_min",
    ] {
        assert!(text.contains(needle), "`{needle}` not in: {text}");
    }
    // The μ it names, read back from the text, holds the box at rest (5 % above it: the search
    // is to 1e-4, the run's first ticks move).
    let at = text.find("mu = ").unwrap() + 5;
    let mu: f64 = text[at..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(mu > 0.02 && mu < 0.2, "μ_min = {mu}");
    let enough = scenario_edited(
        "pads_too_slippery",
        &[
            ("mu = 0.02", &format!("mu = {}", 1.05 * mu)),
            ("mu = 0.02", &format!("mu = {}", 1.05 * mu)),
        ],
    )
    .with_max_ticks(5);
    let ok = run(&enough, |_, _| {}).unwrap();
    assert!(
        !matches!(ok.status, RunStatus::Infeasible { .. }),
        "μ = {} is still infeasible",
        1.05 * mu
    );
}

/// Issue #16: the slip check fires. `two_arm_pad_carry` slips 0.031 mm over the run; with a
/// `slip_limit` of 10 µm the run stops with status `slip`, naming the pad, at the tick where a
/// pad passed the limit, with every tick up to it recorded.
#[test]
fn a_pad_slipping_beyond_the_limit_stops_the_run() {
    let config = scenario_edited(
        "two_arm_pad_carry",
        &[("pre_roll = 0.1 ", "pre_roll = 0.1\nslip_limit = 1e-5 ")],
    );
    assert_eq!(config.slip_limit(), 1e-5);
    let out = run(&config, |_, _| {}).unwrap();
    let RunStatus::Slip { tick, reason, .. } = &out.status else {
        panic!("expected slip, got {:?}", out.status);
    };
    assert!(
        reason.contains("pad `left`") || reason.contains("pad `right`"),
        "{reason}"
    );
    assert!(
        reason.contains("beyond the slip_limit of 0.01 mm"),
        "{reason}"
    );
    // The tick that slipped is the last recorded, and the slip there is past the limit.
    assert_eq!(out.records.len(), tick + 1);
    let last = out.records.len() - 1;
    let worst = (0..2)
        .map(|i| out.records.grasp(last, i).closure_distance)
        .fold(0.0_f64, f64::max);
    assert!(worst > 1e-5, "slip {worst} m at the stop");
    // Earlier ticks were within it (the slip counts from the clock's start, after the
    // pre-roll).
    assert!(last > 0, "stopped at the first tick");
    let before = (0..2)
        .map(|i| out.records.grasp(last - 1, i).closure_distance)
        .fold(0.0_f64, f64::max);
    assert!(before <= 1e-5, "slip {before} m before the stop");
}

/// Issue #16: the slip check fires on a grasp that is feasible on paper but planned without a
/// safety margin (`pads_shaken_without_margin`: margin 0, a 3 cm shake at 1.8 g). Every tick
/// solves, the planned pad forces reach the cone's edge (least planned margin ≈ 0), and the
/// box slides past the 0.5 mm limit during a downward stroke faster than gravity (measured:
/// stop at tick 523, t = 0.524 s, slip 0.514 mm). The same shake planned with the shipped margin
/// of 0.25 completes (measured: slip 0.093 mm).
#[test]
fn a_margin_holds_the_shake_that_slips_without_it() {
    let config = scenario("pads_shaken_without_margin");
    let out = run(&config, |_, _| {}).unwrap();
    let RunStatus::Slip { tick, time, reason } = &out.status else {
        panic!("expected slip, got {:?}", out.status);
    };
    assert!(
        reason.contains("beyond the slip_limit of 0.5 mm"),
        "{reason}"
    );
    // The shake starts at t = 0.2 s: the hold before it does not slip.
    assert!(*tick > 200 && *time > 0.2, "stopped at tick {tick}");
    let s = summarize(&out.records, &out.status, config.settle());
    assert_eq!(s.infeasible_ticks, 0, "feasible on paper");
    let p = s.pads.expect("pad figures");
    // On the cone's edge: 1e-6 N is the solver's tolerance on ~10 N forces.
    assert!(p.min_planned_friction_margin.abs() < 1e-6, "{p:?}");
    assert!(p.max_slip > 5e-4);

    let margined = scenario_edited(
        "pads_shaken_without_margin",
        &[
            ("margin = 0.0,", "margin = 0.25,"),
            ("margin = 0.0,", "margin = 0.25,"),
        ],
    );
    let out = run(&margined, |_, _| {}).unwrap();
    assert_eq!(out.status, RunStatus::Completed);
    let s = summarize(&out.records, &out.status, margined.settle());
    let p = s.pads.expect("pad figures");
    eprintln!("the shake with margin 0.25: {p}");
    // The margin keeps 0.2 μ f_n in reserve; the pads slip 0.093 mm, under the limit.
    assert!(p.min_planned_friction_margin > 0.5, "{p:?}");
    assert!(p.max_slip < 5e-4, "{p:?}");

    // What holds it is the servo's internal part too (README "Feedback"): without it
    // (`feedback = "external"`) the margined shake slips past the limit (measured at
    // t = 0.361 s).
    let external = scenario_edited(
        "pads_shaken_without_margin",
        &[
            ("margin = 0.0,", "margin = 0.25,"),
            ("margin = 0.0,", "margin = 0.25,"),
            ("[controller]\n", "[controller]\nfeedback = \"external\"\n"),
        ],
    );
    let out = run(&external, |_, _| {}).unwrap();
    assert!(
        matches!(out.status, RunStatus::Slip { .. }),
        "the margined shake with external feedback: {:?}",
        out.status
    );
}

proptest::proptest! {
    // Each case is a whole closed-loop run (about 1–2 s of simulation at ~1 ms a tick).
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(8))]

    /// Issue #16: whenever the planner finds the pad carry feasible with a safety margin of at
    /// least 0.2, Rapier's friction contacts hold it: no slip past the 0.5 mm limit. Over the
    /// box's mass, the pads' μ and margin, and the lift-and-turn (up to 15 cm and 0.5 rad in
    /// 0.6–1.5 s: peaks up to 2.4 m/s² and 5.5 rad/s²).
    #[test]
    fn a_pad_carry_planned_with_a_margin_does_not_slip(
        mass in 1.0f64..5.0,
        mu in 0.5f64..1.2,
        margin in 0.2f64..0.6,
        rise in 0.0f64..0.15,
        turn in -0.5f64..0.5,
        duration in 0.6f64..1.5,
    ) {
        let pad = format!("mu = {mu}, margin = {margin},");
        let config = scenario_edited(
            "two_arm_pad_carry",
            &[
                ("mass = 3.0 ", &format!("mass = {mass} ")),
                ("mu = 0.8, margin = 0.25,", &pad),
                ("mu = 0.8, margin = 0.25,", &pad),
                ("duration = 2.5 ", &format!("duration = {} ", duration + 0.3)),
                (
                    "t = 1.5\nxyz = [0.0, 0.0, 0.65]\nrpy = [0.0, 0.0, 0.4]",
                    &format!("t = {duration}\nxyz = [0.0, 0.0, {}]\nrpy = [0.0, 0.0, {turn}]", 0.5 + rise),
                ),
                (
                    "t = 2.5\nxyz = [0.0, 0.0, 0.65]\nrpy = [0.0, 0.0, 0.4]",
                    &format!("t = {}\nxyz = [0.0, 0.0, {}]\nrpy = [0.0, 0.0, {turn}]", duration + 0.3, 0.5 + rise),
                ),
            ],
        );
        let out = run(&config, |_, _| {}).unwrap();
        // Only what the planner calls feasible is claimed.
        proptest::prop_assume!(!matches!(out.status, RunStatus::Infeasible { .. }));
        proptest::prop_assert_eq!(&out.status, &RunStatus::Completed);
        let s = summarize(&out.records, &out.status, config.settle());
        let p = s.pads.expect("pad figures");
        eprintln!("mass {mass:.2} kg, μ {mu:.2}, margin {margin:.2}, rise {rise:.3} m, turn {turn:.2} rad in {duration:.2} s: {p}");
        proptest::prop_assert!(p.max_slip <= 5e-4, "{}", p);
    }
}
