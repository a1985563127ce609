//! The human-readable Display text of the load-distribution errors ([`SolverError`]) and
//! infeasibility reasons ([`Infeasibility`], whole sentences, by index and through [`Names`]):
//! they name robot, joint (and Jacobian row) in words, and never leak Rust Debug output
//! (`Some(0)`, `Joint { joint: 2, bound: Max }`).
//!
//! Where possible the error is produced by the real validation / reduction path, not built by hand.

use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Vector3, Vector6};

const W: f64 = 19.62; // weight of a 2 kg object, N
const D: f64 = 0.5; // half distance between the grips, m

/// A "robot" whose 6 joints are the grip wrench components: J = I, so τ = F_i + u.
fn direct_robot(offset: Vector3<f64>) -> RobotTerms {
    RobotTerms::unbounded(DMatrix::identity(6, 6), offset, DVector::zeros(6))
}

/// Two direct robots gripping at ±D along y; F = lift the weight W. For robot 0 (r = (0, D, 0)),
/// `V F = R⁻¹F = (0, 0, W, −D W, 0, 0)`: joint 2 carries `α W`, joint 3 carries `−α D W`.
fn pair() -> (Vector6<f64>, Vec<RobotTerms>) {
    let f = Vector6::new(0.0, 0.0, W, 0.0, 0.0, 0.0);
    let robots = vec![
        direct_robot(Vector3::new(0.0, D, 0.0)),
        direct_robot(Vector3::new(0.0, -D, 0.0)),
    ];
    (f, robots)
}

/// No Debug leaks: Option wrappers, enum struct syntax, Debug variant names.
fn assert_no_debug(text: &str) {
    for bad in [
        "Some(",
        "None",
        "Joint {",
        "Share",
        "TorqueBound",
        "Min,",
        "Max }",
        "bound:",
        "RobotField",
        "ObjectField",
    ] {
        assert!(!text.contains(bad), "Debug output `{bad}` in: {text}");
    }
}

fn assert_contains_all(text: &str, words: &[&str]) {
    for w in words {
        assert!(text.contains(w), "`{w}` missing in: {text}");
    }
    assert_no_debug(text);
}

fn build_err(robots: Vec<RobotTerms>) -> SolverError {
    let (f, _) = pair();
    LoadProblem::from_wrench(f, robots).expect_err("invalid robot data must be rejected")
}

fn infeasibility(robots: Vec<RobotTerms>) -> Infeasibility {
    let (f, _) = pair();
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let mut solver = LoadSolver::new();
    solver
        .solve(&p)
        .unwrap()
        .infeasibility()
        .cloned()
        .expect("infeasible")
}

#[test]
fn bounds_reversed_names_robot_and_joint() {
    let (_, mut robots) = pair();
    robots[0].tau_min[3] = 50.0;
    robots[0].tau_max[3] = 28.0;
    let text = build_err(robots).to_string();
    assert_contains_all(
        &text,
        &["robot 0, joint 3: tau_min = 50 exceeds tau_max = 28"],
    );
}

#[test]
fn non_finite_jacobian_names_row_and_joint() {
    let (_, mut robots) = pair();
    robots[1].jacobian[(2, 3)] = f64::NAN;
    let err = build_err(robots);
    assert!(matches!(
        err,
        SolverError::NonFinite {
            robot: 1,
            field: RobotField::Jacobian,
            index: 3,
            row: Some(2),
            ..
        }
    ));
    assert_contains_all(
        &err.to_string(),
        &["robot 1: jacobian[row 2, joint 3] is NaN"],
    );
}

#[test]
fn non_finite_vectors_name_joint_or_component() {
    let (_, mut robots) = pair();
    robots[0].tau_min[4] = f64::NAN;
    let text = build_err(robots).to_string();
    assert_contains_all(&text, &["robot 0, joint 4: tau_min is NaN", "-inf"]);
    assert!(!text.contains("index"), "{text}");

    let (_, mut robots) = pair();
    robots[1].tau_max[0] = f64::NEG_INFINITY;
    let text = build_err(robots).to_string();
    assert_contains_all(&text, &["robot 1, joint 0: tau_max is -inf", "+inf"]);

    let (_, mut robots) = pair();
    robots[1].bias[5] = f64::INFINITY;
    let text = build_err(robots).to_string();
    assert_contains_all(&text, &["robot 1, joint 5: bias torque u is inf"]);

    let (_, mut robots) = pair();
    robots[0].offset.z = f64::NAN;
    let text = build_err(robots).to_string();
    assert_contains_all(&text, &["robot 0: offset z (component 2) is NaN"]);
    assert!(!text.contains("joint"), "an offset is not a joint: {text}");
}

#[test]
fn non_finite_object_data_names_entry() {
    let (_, robots) = pair();
    let mut object = ObjectState::at_rest(2.0, nalgebra::Matrix3::identity());
    object.inertia[(1, 2)] = f64::NAN;
    let err = LoadProblem::new(object, Vector3::new(0.0, 0.0, -9.81), robots.clone())
        .expect_err("NaN inertia");
    assert_contains_all(&err.to_string(), &["object: inertia[row 1, col 2] is NaN"]);

    let object = ObjectState::at_rest(2.0, nalgebra::Matrix3::identity());
    let err = LoadProblem::new(
        object,
        Vector3::new(0.0, 0.0, f64::INFINITY),
        robots.clone(),
    )
    .expect_err("infinite gravity");
    assert_contains_all(
        &err.to_string(),
        &["object: gravity z (component 2) is inf"],
    );

    let mut wrench = Vector6::zeros();
    wrench[4] = f64::NAN;
    let err = LoadProblem::from_wrench(wrench, robots).expect_err("NaN wrench");
    assert_contains_all(
        &err.to_string(),
        &["object: wrench moment y (component 4) is NaN"],
    );
}

#[test]
fn non_finite_result_prints_robot_index_not_option() {
    // Finite, valid weights so large that a_i = (V F)ᵀ Q (V F) = 1e307 W² overflows (eq. 12).
    let (f, mut robots) = pair();
    robots[1].weights = DVector::from_element(6, 1e307);
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let err = LoadSolver::new()
        .solve(&p)
        .expect_err("a_i overflows to inf");
    assert!(matches!(
        err,
        SolverError::NonFiniteResult { robot: Some(1), .. }
    ));
    let text = err.to_string();
    assert_contains_all(&text, &["robot 1: ", "a_i (eq. 12) is not finite (inf)"]);
    assert!(text.starts_with("robot 1: "), "{text}");

    // A quantity of the whole problem: no robot prefix at all.
    let text = SolverError::NonFiniteResult {
        robot: None,
        quantity: "resultant wrench F (eq. 2)",
        value: f64::INFINITY,
    }
    .to_string();
    assert_contains_all(&text, &["resultant wrench F (eq. 2) is not finite (inf)"]);
    assert!(!text.contains("robot"), "{text}");
}

/// Robot and joint names for `describe`: robot i is `arm{i}`, joint j `j{j}`; `None` beyond two
/// robots (so the index is printed).
struct TestNames;

impl Names for TestNames {
    fn robot(&self, robot: usize) -> Option<&str> {
        ["arm0", "arm1"].get(robot).copied()
    }
    fn joint(&self, robot: usize, joint: usize) -> Option<&str> {
        let names = ["j0", "j1", "j2", "j3", "j4", "j5"];
        (robot < 2).then(|| names.get(joint).copied()).flatten()
    }
}

#[test]
fn empty_interval_names_the_joints_and_bounds_in_words() {
    // Robot 0: joint 2's tau_min forces α ≥ 0.7; joint 3 (τ = −α D W) with tau_min = −0.4 D W
    // forces α ≤ 0.4.
    let (_, mut robots) = pair();
    robots[0].tau_min[2] = 0.7 * W;
    robots[0].tau_min[3] = -0.4 * D * W;
    let reason = infeasibility(robots);
    let Infeasibility::EmptyInterval {
        robot,
        alpha_min,
        alpha_max,
        margin,
        lower,
        upper,
    } = reason
    else {
        panic!("expected an empty interval, got {reason:?}");
    };
    assert_eq!(robot, 0);
    // The reason carries every number of the report: both ends, what sets them (with the
    // bounds' values), and the margin.
    assert_eq!(margin, alpha_min - alpha_max);
    assert_eq!(
        (lower, upper),
        (
            AlphaBoundSource::Joint {
                joint: 2,
                bound: TorqueBound::Min,
                limit: 0.7 * W
            },
            AlphaBoundSource::Joint {
                joint: 3,
                bound: TorqueBound::Min,
                limit: -0.4 * D * W
            }
        )
    );
    let text = reason.to_string();
    assert_eq!(
        text,
        format!(
            "robot `#0`: alpha_min = {alpha_min:.4} (joint `#2` at tau_min = {:.2} N·m) > \
             alpha_max = {alpha_max:.4} (joint `#3` at tau_min = {:.2} N·m) (eq. 17)",
            0.7 * W,
            -0.4 * D * W
        )
    );
    assert_contains_all(&text, &["alpha_min = 0.7000", "alpha_max = 0.4000"]);
    // With names.
    assert_eq!(
        reason.describe(&TestNames).to_string(),
        "robot `arm0`: alpha_min = 0.7000 (joint `j2` at tau_min = 13.73 N·m) > alpha_max = \
         0.4000 (joint `j3` at tau_min = -3.92 N·m) (eq. 17)"
    );

    // An end set by the share limit of eq. 11 is named as such.
    let text = Infeasibility::EmptyInterval {
        robot: 1,
        alpha_min: 0.2,
        alpha_max: 0.1,
        margin: 0.1,
        lower: AlphaBoundSource::Share,
        upper: AlphaBoundSource::Joint {
            joint: 4,
            bound: TorqueBound::Max,
            limit: 2.5,
        },
    }
    .to_string();
    assert_eq!(
        text,
        "robot `#1`: alpha_min = 0.2000 (the share limit (eq. 11)) > alpha_max = 0.1000 \
         (joint `#4` at tau_max = 2.50 N·m) (eq. 17)"
    );
    assert_no_debug(&text);
}

#[test]
fn bias_outside_bounds_says_which_bound() {
    // (V F)_0 = f_x = 0 for this F: joint 0 of robot 1 carries only its bias.
    let (_, mut robots) = pair();
    robots[1].bias[0] = 5.0;
    robots[1].tau_max[0] = 1.0;
    let reason = infeasibility(robots);
    let text = reason.to_string();
    assert_eq!(
        text,
        "robot `#1`, joint `#0`: torque 5.0000 N·m is outside [-inf, 1.0000] whatever its \
         share (tau_max violated, eq. 16)"
    );
    assert_no_debug(&text);
    assert_eq!(
        reason.describe(&TestNames).to_string(),
        "robot `arm1`, joint `j0`: torque 5.0000 N·m is outside [-inf, 1.0000] whatever its \
         share (tau_max violated, eq. 16)"
    );

    let (_, mut robots) = pair();
    robots[0].bias[1] = -5.0;
    robots[0].tau_min[1] = -2.0;
    let text = infeasibility(robots).to_string();
    assert_eq!(
        text,
        "robot `#0`, joint `#1`: torque -5.0000 N·m is outside [-2.0000, inf] whatever its \
         share (tau_min violated, eq. 16)"
    );
    assert_no_debug(&text);
}

#[test]
fn sum_infeasibilities_are_plain_words() {
    // Each robot can carry at most 0.3 W on joint 2: Σ α_max = 0.6 < 1.
    let (_, mut robots) = pair();
    for r in &mut robots {
        r.tau_max[2] = 0.3 * W;
    }
    let reason = infeasibility(robots);
    let Infeasibility::SumMaxBelowOne {
        sum,
        margin,
        limits,
    } = &reason
    else {
        panic!("expected Σ α_max < 1, got {reason:?}");
    };
    // Every robot's largest share and what sets it travel with the reason.
    assert_eq!(
        (*sum, *margin),
        (limits[0].alpha + limits[1].alpha, 1.0 - sum)
    );
    for limit in limits {
        assert_eq!(
            limit.source,
            AlphaBoundSource::Joint {
                joint: 2,
                bound: TorqueBound::Max,
                limit: 0.3 * W
            }
        );
    }
    let each = "alpha_max = 0.3000 (joint `#2` at tau_max = 5.89 N·m)";
    let text = reason.to_string();
    assert_eq!(
        text,
        format!(
            "the robots can carry at most 0.6000 of the load (sum of alpha_max < 1, short by \
             0.4000): robot `#0` {each}; robot `#1` {each}"
        )
    );
    assert_no_debug(&text);
    assert!(
        reason
            .describe(&TestNames)
            .to_string()
            .ends_with("robot `arm0` alpha_max = 0.3000 (joint `j2` at tau_max = 5.89 N·m); robot `arm1` alpha_max = 0.3000 (joint `j2` at tau_max = 5.89 N·m)")
    );

    // Each robot must carry at least 0.6 W: Σ α_min = 1.2 > 1.
    let (_, mut robots) = pair();
    for r in &mut robots {
        r.tau_min[2] = 0.6 * W;
    }
    let reason = infeasibility(robots);
    assert!(matches!(reason, Infeasibility::SumMinAboveOne { .. }));
    let each = "alpha_min = 0.6000 (joint `#2` at tau_min = 11.77 N·m)";
    let text = reason.to_string();
    assert_eq!(
        text,
        format!(
            "the robots' smallest shares add up to 1.2000 > 1 (over by 0.2000): robot `#0` \
             {each}; robot `#1` {each}"
        )
    );
    assert_no_debug(&text);
}

#[test]
fn no_distribution_and_extreme_numbers() {
    let text = Infeasibility::NoDistribution {
        backend: "clarabel-full",
    }
    .to_string();
    assert_eq!(
        text,
        "method `clarabel-full` found no distribution within the torque bounds"
    );
    // Huge and tiny values are written in scientific notation, never as hundreds of digits.
    let text = Infeasibility::BiasOutsideBounds {
        robot: 0,
        joint: 1,
        bias: 1e300,
        tau_min: -2e-7,
        tau_max: 1.0,
        violated: TorqueBound::Max,
    }
    .to_string();
    assert_eq!(
        text,
        "robot `#0`, joint `#1`: torque 1.0000e300 N·m is outside [-2.0000e-7, 1.0000] \
         whatever its share (tau_max violated, eq. 16)"
    );
}

#[test]
fn torque_bound_display() {
    assert_eq!(TorqueBound::Min.to_string(), "tau_min");
    assert_eq!(TorqueBound::Max.to_string(), "tau_max");
}
