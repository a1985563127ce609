//! Cross-crate integration tests: real URDF arms (assets/urdf) placed in one world through the
//! bridge (`loadshare::cell`), solved by the Choi–Lee solver, and checked against independent
//! paths: the dynamics crate's external-wrench RNEA, the object's Newton–Euler equations
//! recomputed by hand, finite differences of forward kinematics, and Clarabel on the full
//! formulation (eq. 9).

use std::path::PathBuf;

use loadshare::cell::{CellError, CellRobot, CooperativeCell, JointState};
use loadshare::dynamics::{ExternalWrench, Model, Placement, rnea};
use loadshare::fixtures::{BoxCell, cuboid_inertia, rot_z, two_ur5_box, two_ur5_panda_box};
use loadshare::solver::{
    AlphaBoundSource, Infeasibility, LoadDistribution, LoadOutcome, LoadProblem, LoadSolver,
    ObjectState, ReferenceQpSettings, TorqueBound, solve_full_clarabel, weighted_pseudo_inverse,
};
use nalgebra::{DVector, Matrix3, Vector3, Vector6};
use proptest::prelude::*;

const G: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

fn urdf(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/urdf")
        .join(name)
}

/// Standard geometry: bases 1.2 m apart, box 0.3 × 0.2 × 0.2 m centred 0.5 m up; the Panda's
/// base 0.5 m from the box axis.
fn ur5_pair() -> BoxCell {
    two_ur5_box(&urdf("ur5.urdf"), 1.2, 0.3, 0.2, 0.5).expect("two-UR5 scenario")
}

fn three_robots() -> BoxCell {
    two_ur5_panda_box(
        &urdf("ur5.urdf"),
        &urdf("panda.urdf"),
        1.2,
        0.3,
        0.2,
        0.5,
        0.5,
    )
    .expect("two UR5 + Panda scenario")
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Owned joint states.
struct States {
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    qdd: Vec<Vec<f64>>,
}

impl States {
    fn at_rest(q: &[DVector<f64>]) -> Self {
        Self {
            q: q.iter().map(|v| v.as_slice().to_vec()).collect(),
            qd: q.iter().map(|v| vec![0.0; v.len()]).collect(),
            qdd: q.iter().map(|v| vec![0.0; v.len()]).collect(),
        }
    }
    fn views(&self) -> Vec<JointState<'_>> {
        (0..self.q.len())
            .map(|i| JointState {
                q: &self.q[i],
                qd: &self.qd[i],
                qdd: &self.qdd[i],
            })
            .collect()
    }
}

/// The wrench the robots must apply on the object at its centre (Choi–Lee eq. 2, gravity
/// vector convention), recomputed here by hand.
fn newton_euler(o: &ObjectState, g: &Vector3<f64>) -> Vector6<f64> {
    let f = o.mass * (o.acceleration - g);
    let m = o.inertia * o.angular_acceleration
        + o.angular_velocity.cross(&(o.inertia * o.angular_velocity));
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// Checks every identity on an optimal solution; returns nothing, panics with context.
fn check_solution(
    cell: &mut CooperativeCell,
    states: &States,
    object: &ObjectState,
    centre: &Vector3<f64>,
    problem: &LoadProblem,
    d: &LoadDistribution,
) {
    let l = cell.robots.len();
    // Σ α = 1 (eq. 11, 18).
    let sum: f64 = d.alpha.iter().sum();
    assert!((sum - 1.0).abs() < 1e-12, "sum alpha = {sum}");
    // Object Newton–Euler (eq. 2, 6): Σ R_i F_i = F, with r_i from FK (not from the terms).
    let f_obj = newton_euler(object, &G);
    let mut total = Vector6::zeros();
    for i in 0..l {
        let grip = cell.robots[i].grip_placement(&states.q[i]).unwrap();
        let r = grip.translation - centre;
        let fi = d.grip_wrenches[i];
        let f = fi.fixed_rows::<3>(0).into_owned();
        let m = fi.fixed_rows::<3>(3) + r.cross(&f);
        total += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
    }
    let scale = 1.0 + f_obj.amax();
    assert!(
        (total - f_obj).amax() < 1e-9 * scale,
        "sum R_i F_i = {total:?} but F = {f_obj:?}"
    );
    for i in 0..l {
        let robot = &mut cell.robots[i];
        // τ_i = rnea(q, q̇, q̈, g_base, [F_i in base axes at the grip frame]) — the dynamics
        // crate's external-wrench path, wrench rotated by hand.
        let rt = robot.base.rotation.transpose();
        let fi = d.grip_wrenches[i];
        let fb = rt * fi.fixed_rows::<3>(0);
        let mb = rt * fi.fixed_rows::<3>(3);
        let ext = ExternalWrench {
            frame: robot.grip_frame,
            wrench: Vector6::new(fb.x, fb.y, fb.z, mb.x, mb.y, mb.z),
        };
        let tau = rnea(
            &robot.model,
            &mut robot.data,
            &states.q[i],
            &states.qd[i],
            &states.qdd[i],
            &(rt * G),
            &[ext],
        )
        .unwrap()
        .clone();
        let t = &d.torques[i];
        let tscale = 1.0 + tau.amax();
        assert!(
            (t - &tau).amax() < 1e-9 * tscale,
            "robot {}: solver tau {t:?} vs rnea with grip wrench {tau:?}",
            robot.name
        );
        // Torque bounds (eq. 7).
        let r = &problem.robots()[i];
        for j in 0..t.len() {
            assert!(
                t[j] <= r.tau_max[j] + 1e-9 * (1.0 + r.tau_max[j].abs())
                    && t[j] >= r.tau_min[j] - 1e-9 * (1.0 + r.tau_min[j].abs()),
                "robot {} joint {j}: tau {} outside [{}, {}]",
                robot.name,
                t[j],
                r.tau_min[j],
                r.tau_max[j]
            );
        }
    }
    // Exact (zero internal force) optimum ≥ full optimum (internal forces allowed, eq. 9).
    let full = solve_full_clarabel(problem, &ReferenceQpSettings::default()).unwrap();
    let full = full
        .optimal()
        .expect("eq. 9 is feasible whenever eq. 18 is (it is a relaxation)");
    assert!(
        full.cost <= d.cost * (1.0 + 1e-6) + 1e-9,
        "full optimum {} > zero-internal-force optimum {}",
        full.cost,
        d.cost
    );
    // The weighted pseudo-inverse is the same objective without torque bounds: its cost is a
    // lower bound of the full optimum, and equal to it when it violates no bound.
    let pinv = weighted_pseudo_inverse(problem).unwrap();
    let pc = pinv.distribution.cost;
    assert!(
        pc <= full.cost * (1.0 + 1e-6) + 1e-9,
        "pinv {pc} > full {}",
        full.cost
    );
    if pinv.violations.is_empty() {
        assert!(
            rel_close(pc, full.cost, 1e-6),
            "pinv {pc} vs full {}",
            full.cost
        );
    }
    assert!(pinv.balance_residual < 1e-9 * (1.0 + f_obj.amax()));
}

/// At share `alpha` of robot `i` (grip wrench `α R_i⁻¹ F`, r_i from FK), the external-wrench
/// RNEA puts joint `joint` exactly on `bound` and keeps every joint within its bounds.
#[allow(clippy::too_many_arguments)]
fn check_binding(
    cell: &mut CooperativeCell,
    states: &States,
    object: &ObjectState,
    centre: &Vector3<f64>,
    i: usize,
    alpha: f64,
    joint: usize,
    bound: TorqueBound,
) {
    let f = newton_euler(object, &G);
    let robot = &mut cell.robots[i];
    let grip = robot.grip_placement(&states.q[i]).unwrap();
    let r = grip.translation - centre;
    let fl = f.fixed_rows::<3>(0) * alpha;
    let ml = f.fixed_rows::<3>(3) * alpha - r.cross(&fl);
    let fi = Vector6::new(fl.x, fl.y, fl.z, ml.x, ml.y, ml.z);
    let tau = robot
        .torques_with_grip_wrench(
            &JointState {
                q: &states.q[i],
                qd: &states.qd[i],
                qdd: &states.qdd[i],
            },
            &G,
            &fi,
        )
        .unwrap()
        .clone();
    let limit = match bound {
        TorqueBound::Max => robot.tau_max[joint],
        TorqueBound::Min => robot.tau_min[joint],
    };
    let name = &robot.model.joints[joint].name;
    assert!(
        rel_close(tau[joint], limit, 1e-9),
        "{} {name}: tau {} vs bound {limit}",
        robot.name,
        tau[joint]
    );
    for j in 0..tau.len() {
        let slack = 1e-9 * (1.0 + robot.tau_max[j].abs());
        assert!(
            tau[j] <= robot.tau_max[j] + slack && tau[j] >= robot.tau_min[j] - slack,
            "{} joint {j}: {} outside bounds at alpha_max",
            robot.name,
            tau[j]
        );
    }
}

fn box_object(mass: f64, dims: &Vector3<f64>) -> ObjectState {
    ObjectState::at_rest(mass, cuboid_inertia(mass, dims))
}

#[test]
fn scenario_tools_are_at_the_grip_points() {
    let mut s = ur5_pair();
    // Expected poses, written by hand from the module docs' geometry.
    let za = Vector3::new(1.0, 0.0, 0.0);
    let pa = Vector3::new(-0.15, 0.0, 0.5);
    let pb = Vector3::new(0.15, 0.0, 0.5);
    let xa = s.cell.robots[0].grip_placement(s.q[0].as_slice()).unwrap();
    let xb = s.cell.robots[1].grip_placement(s.q[1].as_slice()).unwrap();
    assert!((xa.translation - pa).amax() < 1e-9, "{:?}", xa.translation);
    assert!((xb.translation - pb).amax() < 1e-9, "{:?}", xb.translation);
    assert!((xa.rotation.column(2) - za).amax() < 1e-9);
    assert!((xb.rotation.column(2) + za).amax() < 1e-9);
    // Midway.
    assert!(((xa.translation + xb.translation) / 2.0 - s.centre).amax() < 1e-9);
    let mut t = three_robots();
    let xp = t.cell.robots[2].grip_placement(t.q[2].as_slice()).unwrap();
    assert!((xp.translation - Vector3::new(0.0, -0.1, 0.5)).amax() < 1e-9);
    assert!((xp.rotation.column(2) - Vector3::y()).amax() < 1e-9);
}

#[test]
fn world_jacobian_matches_finite_differences_of_world_fk() {
    let mut t = three_robots();
    let dirs: [f64; 7] = [0.3, -0.7, 0.5, 1.1, -0.4, 0.9, -0.2];
    for (i, robot) in t.cell.robots.iter_mut().enumerate() {
        let n = robot.dof();
        let q = t.q[i].as_slice().to_vec();
        let qd: Vec<f64> = dirs[..n].to_vec();
        let zeros = vec![0.0; n];
        let terms = robot
            .terms(
                &JointState {
                    q: &q,
                    qd: &qd,
                    qdd: &zeros,
                },
                &t.centre,
                &G,
            )
            .unwrap();
        let v = &terms.jacobian * DVector::from_vec(qd.clone());
        let h = 1e-6;
        let shift = |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + s * b).collect() };
        let xp = robot.grip_placement(&shift(h)).unwrap();
        let xm = robot.grip_placement(&shift(-h)).unwrap();
        let lin = (xp.translation - xm.translation) / (2.0 * h);
        // ω from (R(+h) R(−h)ᵀ − I)/(2h) ≈ [ω]×.
        let w = (xp.rotation * xm.rotation.transpose() - Matrix3::identity()) / (2.0 * h);
        let ang = Vector3::new(
            w[(2, 1)] - w[(1, 2)],
            w[(0, 2)] - w[(2, 0)],
            w[(1, 0)] - w[(0, 1)],
        ) / 2.0;
        for k in 0..3 {
            assert!(
                (v[k] - lin[k]).abs() < 1e-7,
                "{}: lin {v:?} vs {lin:?}",
                robot.name
            );
            assert!(
                (v[3 + k] - ang[k]).abs() < 1e-7,
                "{}: ang {v:?} vs {ang:?}",
                robot.name
            );
        }
        // Offset = grip position (world) − reference point.
        let x = robot.grip_placement(&q).unwrap();
        assert!((terms.offset - (x.translation - t.centre)).amax() < 1e-14);
        // Bounds default to ±effort.
        for (j, joint) in robot.model.joints.iter().enumerate() {
            assert_eq!(terms.tau_max[j], joint.limits.effort);
            assert_eq!(terms.tau_min[j], -joint.limits.effort);
        }
    }
}

#[test]
fn two_ur5_symmetric_box_shares_half_and_identical_torques() {
    let mut s = ur5_pair();
    let states = States::at_rest(&s.q);
    for mass in [2.0, 3.5, 5.0] {
        let object = box_object(mass, &s.dims);
        let problem = s
            .cell
            .problem(object.clone(), &s.centre, &G, &states.views())
            .unwrap();
        let mut solver = LoadSolver::new();
        let d = match solver.solve(&problem).unwrap() {
            LoadOutcome::Optimal(d) => d.clone(),
            LoadOutcome::Infeasible(r) => panic!("{mass} kg box infeasible: {r}"),
        };
        assert!(
            (d.alpha[0] - 0.5).abs() < 1e-9 && (d.alpha[1] - 0.5).abs() < 1e-9,
            "{:?}",
            d.alpha
        );
        // Rz(π) symmetry with the same q: identical joint torques.
        assert!((&d.torques[0] - &d.torques[1]).amax() < 1e-9 * (1.0 + d.torques[0].amax()));
        // The box's weight is really carried: each arm pushes up with half of m g.
        assert!(rel_close(d.grip_wrenches[0][2], mass * 9.81 / 2.0, 1e-9));
        check_solution(&mut s.cell, &states, &object, &s.centre, &problem, &d);
    }
}

#[test]
fn two_ur5_moving_box_identities() {
    let mut s = ur5_pair();
    let mut states = States::at_rest(&s.q);
    states.qd[0] = vec![0.2, -0.3, 0.4, 0.1, -0.2, 0.3];
    states.qd[1] = vec![-0.1, 0.2, -0.3, 0.2, 0.1, -0.2];
    states.qdd[0] = vec![0.5, -0.4, 0.3, -0.6, 0.2, 0.1];
    states.qdd[1] = vec![-0.3, 0.6, -0.2, 0.4, -0.5, 0.3];
    let mut object = box_object(4.0, &s.dims);
    object.acceleration = Vector3::new(0.3, -0.2, 1.0);
    object.angular_velocity = Vector3::new(0.1, -0.4, 0.2);
    object.angular_acceleration = Vector3::new(-0.5, 0.3, 0.8);
    let problem = s
        .cell
        .problem(object.clone(), &s.centre, &G, &states.views())
        .unwrap();
    let mut solver = LoadSolver::new();
    let d = solver.solve(&problem).unwrap().optimal().unwrap().clone();
    check_solution(&mut s.cell, &states, &object, &s.centre, &problem, &d);
}

#[test]
fn three_robots_with_different_dof() {
    let mut t = three_robots();
    assert_eq!(
        t.cell.robots.iter().map(CellRobot::dof).collect::<Vec<_>>(),
        vec![6, 6, 7]
    );
    let mut states = States::at_rest(&t.q);
    states.qd[2] = vec![0.1, -0.2, 0.3, 0.1, -0.1, 0.2, 0.05];
    states.qdd[2] = vec![0.2, 0.1, -0.3, 0.4, 0.1, -0.2, 0.3];
    let mut object = box_object(3.0, &t.dims);
    object.acceleration = Vector3::new(0.0, 0.5, 0.8);
    let problem = t
        .cell
        .problem(object.clone(), &t.centre, &G, &states.views())
        .unwrap();
    assert_eq!(problem.total_dof(), 19);
    let mut solver = LoadSolver::new();
    let d = solver.solve(&problem).unwrap().optimal().unwrap().clone();
    assert_eq!(d.alpha.len(), 3);
    assert!(d.alpha.iter().all(|&a| (0.0..=1.0).contains(&a)));
    check_solution(&mut t.cell, &states, &object, &t.centre, &problem, &d);
}

/// Box too heavy for the arms: infeasible, and the binding joint named by the reduction really
/// saturates (its torque, recomputed by the external-wrench RNEA at the largest admissible share,
/// equals its bound; with that bound removed the robot's largest share grows).
#[test]
fn too_heavy_box_is_infeasible_and_names_the_saturating_joint() {
    let mut s = ur5_pair();
    let states = States::at_rest(&s.q);
    let mass = 60.0;
    let object = box_object(mass, &s.dims);
    let problem = s
        .cell
        .problem(object.clone(), &s.centre, &G, &states.views())
        .unwrap();
    let mut solver = LoadSolver::new();
    let reason = match solver.solve(&problem).unwrap() {
        LoadOutcome::Infeasible(r) => r,
        LoadOutcome::Optimal(d) => panic!("{mass} kg box should be infeasible, got {:?}", d.alpha),
    };
    let reduced = solver.reduced().clone();
    let text = s.cell.explain(&reason, &reduced);
    assert!(
        matches!(reason, Infeasibility::SumMaxBelowOne { .. }),
        "{reason:?}"
    );
    for i in 0..2 {
        let AlphaBoundSource::Joint { joint, bound } = reduced.upper_source[i] else {
            panic!(
                "robot {i}: alpha_max not set by a joint: {:?}",
                reduced.upper_source[i]
            );
        };
        let robot = &mut s.cell.robots[i];
        let jname = robot.model.joints[joint].name.clone();
        assert!(
            text.contains(&robot.name) && text.contains(&jname),
            "{text}"
        );
        assert!(
            jname.starts_with("wrist"),
            "binding joint {jname} is not a wrist joint"
        );
        let a = reduced.alpha_max[i];
        check_binding(&mut s.cell, &states, &object, &s.centre, i, a, joint, bound);
        // Relax that bound: the largest share must grow.
        let mut relaxed_cell = s.cell.clone();
        relaxed_cell.robots[i].tau_max[joint] = f64::INFINITY;
        relaxed_cell.robots[i].tau_min[joint] = f64::NEG_INFINITY;
        let p2 = relaxed_cell
            .problem(object.clone(), &s.centre, &G, &states.views())
            .unwrap();
        let mut s2 = LoadSolver::new();
        let _ = s2.solve(&p2).unwrap();
        assert!(
            s2.reduced().alpha_max[i] > a,
            "relaxing {jname} did not raise alpha_max"
        );
    }
    // A 3 kg box is fine with the same configuration.
    let light = s
        .cell
        .problem(box_object(3.0, &s.dims), &s.centre, &G, &states.views())
        .unwrap();
    assert!(LoadSolver::new().solve(&light).unwrap().optimal().is_some());
}

#[test]
fn bridge_errors_name_the_robot() {
    let model = Model::from_urdf_file(urdf("ur5.urdf"), &Default::default()).unwrap();
    let err = CellRobot::new(
        "left",
        model.clone(),
        Placement::identity(),
        "no_such_frame",
    )
    .unwrap_err();
    assert!(
        matches!(&err, CellError::UnknownFrame { robot, frame, .. } if robot == "left" && frame == "no_such_frame")
    );
    assert!(err.to_string().contains("left") && err.to_string().contains("no_such_frame"));
    let bad_base = Placement {
        rotation: Matrix3::identity() * 2.0,
        translation: Vector3::zeros(),
    };
    assert!(matches!(
        CellRobot::new("skew", model.clone(), bad_base, "tool0"),
        Err(CellError::InvalidBase { robot, .. }) if robot == "skew"
    ));
    let mut r = CellRobot::new("right", model, Placement::identity(), "tool0").unwrap();
    let z5 = [0.0; 5];
    let z6 = [0.0; 6];
    let e = r
        .terms(
            &JointState {
                q: &z6,
                qd: &z5,
                qdd: &z6,
            },
            &Vector3::zeros(),
            &G,
        )
        .unwrap_err();
    assert!(
        matches!(&e, CellError::Length { robot, argument: "qd", expected: 6, got: 5 } if robot == "right"),
        "{e}"
    );
    let nan = [0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0];
    let e = r
        .terms(
            &JointState {
                q: &nan,
                qd: &z6,
                qdd: &z6,
            },
            &Vector3::zeros(),
            &G,
        )
        .unwrap_err();
    assert!(
        matches!(&e, CellError::NonFinite { robot, argument: "q", index: 1, .. } if robot == "right"),
        "{e}"
    );
    r.weights = DVector::from_element(4, 1.0);
    let e = r
        .terms(
            &JointState {
                q: &z6,
                qd: &z6,
                qdd: &z6,
            },
            &Vector3::zeros(),
            &G,
        )
        .unwrap_err();
    assert!(
        matches!(
            &e,
            CellError::Length {
                argument: "weights",
                ..
            }
        ),
        "{e}"
    );
    let mut cell = CooperativeCell::new(vec![r]);
    let e = cell
        .problem(
            ObjectState::at_rest(1.0, Matrix3::identity()),
            &Vector3::zeros(),
            &G,
            &[],
        )
        .unwrap_err();
    assert!(matches!(
        e,
        CellError::StateCount {
            expected: 1,
            got: 0
        }
    ));
}

/// Refilling the terms reuses their buffers; `update_problem` gives the same problem as a
/// fresh build.
#[test]
fn terms_buffers_are_reused_and_update_matches_fresh_build() {
    let mut s = ur5_pair();
    let states = States::at_rest(&s.q);
    let mut out = Vec::new();
    s.cell
        .terms_into(&states.views(), &s.centre, &G, &mut out)
        .unwrap();
    let ptr = out[0].jacobian.as_ptr();
    let bptr = out[1].bias.as_ptr();
    let mut moved = States::at_rest(&s.q);
    moved.qd[0] = vec![0.5; 6];
    s.cell
        .terms_into(&moved.views(), &s.centre, &G, &mut out)
        .unwrap();
    assert_eq!(ptr, out[0].jacobian.as_ptr());
    assert_eq!(bptr, out[1].bias.as_ptr());
    let object = box_object(2.0, &s.dims);
    let mut problem = s
        .cell
        .problem(object.clone(), &s.centre, &G, &states.views())
        .unwrap();
    let mut scratch = Vec::new();
    let mut o2 = object.clone();
    o2.acceleration = Vector3::new(0.0, 0.0, 1.5);
    s.cell
        .update_problem(
            &mut problem,
            &mut scratch,
            o2.clone(),
            &s.centre,
            &G,
            &moved.views(),
        )
        .unwrap();
    let fresh = s.cell.problem(o2, &s.centre, &G, &moved.views()).unwrap();
    assert_eq!(problem, fresh);
    // A problem of another cell size is refused.
    let mut one = CooperativeCell::new(vec![s.cell.robots[0].clone()]);
    let e = one
        .update_problem(
            &mut problem,
            &mut scratch,
            object,
            &s.centre,
            &G,
            &moved.views()[..1],
        )
        .unwrap_err();
    assert!(
        matches!(
            e,
            CellError::ProblemRobotCount {
                expected: 1,
                got: 2
            }
        ),
        "{e}"
    );
    // Base of robot B is robot A's rotated by π about z (scenario geometry).
    let (ra, rb) = (&s.cell.robots[0].base, &s.cell.robots[1].base);
    assert!((rot_z(std::f64::consts::PI) * ra.rotation - rb.rotation).amax() < 1e-15);
    assert!((rot_z(std::f64::consts::PI) * ra.translation - rb.translation).amax() < 1e-15);
}

proptest! {
    // 256 cases; each runs Clarabel on the full formulation (eq. 9) besides the exact solver,
    // yet the whole test takes well under a second in release mode.
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// Random joint perturbations around the grasp, joint velocities/accelerations, box masses
    /// and object accelerations of the two-UR5 cell: every identity of `check_solution` holds
    /// on optimal instants; on infeasible ones the reduction's reason is consistent
    /// (Σ α_max < 1 or an empty interval). The reference point is the midpoint of the two grip
    /// points (the identities hold for any reference point).
    #[test]
    fn two_ur5_cell_identities(
        dq in proptest::collection::vec(-0.3f64..0.3, 12),
        qd in proptest::collection::vec(-1.0f64..1.0, 12),
        qdd in proptest::collection::vec(-2.0f64..2.0, 12),
        mass in 0.5f64..50.0,
        acc in proptest::array::uniform3(-3.0f64..3.0),
        omega in proptest::array::uniform3(-1.0f64..1.0),
        omega_dot in proptest::array::uniform3(-2.0f64..2.0),
    ) {
        let s = PAIR.with(|p| p.clone());
        let mut cell = s.cell;
        let states = States {
            q: (0..2).map(|i| (0..6).map(|j| s.q[i][j] + dq[6 * i + j]).collect()).collect(),
            qd: (0..2).map(|i| qd[6 * i..6 * i + 6].to_vec()).collect(),
            qdd: (0..2).map(|i| qdd[6 * i..6 * i + 6].to_vec()).collect(),
        };
        let pa = cell.robots[0].grip_placement(&states.q[0]).unwrap().translation;
        let pb = cell.robots[1].grip_placement(&states.q[1]).unwrap().translation;
        let centre = (pa + pb) / 2.0;
        let mut object = box_object(mass, &s.dims);
        object.acceleration = Vector3::from(acc);
        object.angular_velocity = Vector3::from(omega);
        object.angular_acceleration = Vector3::from(omega_dot);
        let problem = cell.problem(object.clone(), &centre, &G, &states.views()).unwrap();
        let mut solver = LoadSolver::new();
        let outcome = solver.solve(&problem).unwrap();
        match outcome {
            LoadOutcome::Optimal(d) => {
                let d = d.clone();
                check_solution(&mut cell, &states, &object, &centre, &problem, &d);
            }
            LoadOutcome::Infeasible(r) => {
                let red = solver.reduced();
                match r {
                    Infeasibility::SumMaxBelowOne { sum, .. } => {
                        prop_assert!(sum < 1.0);
                        prop_assert!((red.alpha_max.iter().sum::<f64>() - sum).abs() < 1e-12);
                        let red = red.clone();
                        for i in 0..2 {
                            if let AlphaBoundSource::Joint { joint, bound } = red.upper_source[i] {
                                check_binding(&mut cell, &states, &object, &centre, i, red.alpha_max[i], joint, bound);
                            }
                        }
                    }
                    Infeasibility::EmptyInterval { robot, alpha_min, alpha_max, .. } => {
                        prop_assert!(alpha_min > alpha_max);
                        prop_assert_eq!(red.alpha_min[robot], alpha_min);
                    }
                    other => prop_assert!(!cell.explain(&other, red).is_empty()),
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// Rz(π)-symmetric instants of the two-UR5 cell: both arms in the same random joint state
    /// (bases related by Rz(π)), object motion along / about the z axis (invariant under Rz(π)):
    /// the optimum shares equally and the two arms' joint torques are identical.
    #[test]
    fn symmetric_instants_share_equally(
        dq in proptest::collection::vec(-0.3f64..0.3, 6),
        qd in proptest::collection::vec(-1.0f64..1.0, 6),
        qdd in proptest::collection::vec(-2.0f64..2.0, 6),
        mass in 0.5f64..8.0,
        az in -3.0f64..3.0,
        wz in -1.0f64..1.0,
        wdz in -2.0f64..2.0,
    ) {
        let s = PAIR.with(|p| p.clone());
        let mut cell = s.cell;
        let q: Vec<f64> = (0..6).map(|j| s.q[0][j] + dq[j]).collect();
        let states = States { q: vec![q.clone(), q], qd: vec![qd.clone(), qd], qdd: vec![qdd.clone(), qdd] };
        let pa = cell.robots[0].grip_placement(&states.q[0]).unwrap().translation;
        let pb = cell.robots[1].grip_placement(&states.q[1]).unwrap().translation;
        let centre = (pa + pb) / 2.0;
        prop_assert!(centre.x.abs() < 1e-12 && centre.y.abs() < 1e-12);
        let mut object = box_object(mass, &s.dims);
        object.acceleration = Vector3::new(0.0, 0.0, az);
        object.angular_velocity = Vector3::new(0.0, 0.0, wz);
        object.angular_acceleration = Vector3::new(0.0, 0.0, wdz);
        let problem = cell.problem(object.clone(), &centre, &G, &states.views()).unwrap();
        let mut solver = LoadSolver::new();
        if let LoadOutcome::Optimal(d) = solver.solve(&problem).unwrap() {
            let d = d.clone();
            prop_assert!((d.alpha[0] - 0.5).abs() < 1e-9, "{:?}", d.alpha);
            let scale = 1.0 + d.torques[0].amax();
            prop_assert!((&d.torques[0] - &d.torques[1]).amax() < 1e-9 * scale);
            check_solution(&mut cell, &states, &object, &centre, &problem, &d);
        } else {
            // Symmetric infeasibility: both robots have the same largest share.
            let red = solver.reduced();
            prop_assert!((red.alpha_max[0] - red.alpha_max[1]).abs() < 1e-9);
        }
    }

    /// Random instants of the three-robot cell (n = 6, 6, 7): the identities of
    /// `check_solution` on optimal instants.
    #[test]
    fn three_robot_cell_identities(
        dq in proptest::collection::vec(-0.2f64..0.2, 19),
        qd in proptest::collection::vec(-1.0f64..1.0, 19),
        qdd in proptest::collection::vec(-2.0f64..2.0, 19),
        mass in 0.5f64..10.0,
        acc in proptest::array::uniform3(-3.0f64..3.0),
        omega in proptest::array::uniform3(-1.0f64..1.0),
        omega_dot in proptest::array::uniform3(-2.0f64..2.0),
    ) {
        let t = TRIO.with(|p| p.clone());
        let mut cell = t.cell;
        let offs = [0usize, 6, 12, 19];
        let states = States {
            q: (0..3).map(|i| (offs[i]..offs[i + 1]).map(|k| t.q[i][k - offs[i]] + dq[k]).collect()).collect(),
            qd: (0..3).map(|i| qd[offs[i]..offs[i + 1]].to_vec()).collect(),
            qdd: (0..3).map(|i| qdd[offs[i]..offs[i + 1]].to_vec()).collect(),
        };
        let mut object = box_object(mass, &t.dims);
        object.acceleration = Vector3::from(acc);
        object.angular_velocity = Vector3::from(omega);
        object.angular_acceleration = Vector3::from(omega_dot);
        let problem = cell.problem(object.clone(), &t.centre, &G, &states.views()).unwrap();
        let mut solver = LoadSolver::new();
        if let LoadOutcome::Optimal(d) = solver.solve(&problem).unwrap() {
            let d = d.clone();
            check_solution(&mut cell, &states, &object, &t.centre, &problem, &d);
        }
    }
}

thread_local! {
    static PAIR: BoxCell = ur5_pair();
    static TRIO: BoxCell = three_robots();
}

/// A URDF joint without an effort limit gets infinite torque bounds (never zero), and the
/// solver accepts them; a base rotated about an arbitrary axis still gives a world Jacobian
/// equal to blockdiag(R, R) times the base-frame one.
#[test]
fn missing_effort_limits_are_infinite_bounds() {
    let model = Model::from_urdf_file(urdf("dual_arm_torso.urdf"), &Default::default()).unwrap();
    let unbounded: Vec<usize> = (0..model.nv())
        .filter(|&j| model.joints[j].limits.effort.is_infinite())
        .collect();
    assert!(
        !unbounded.is_empty(),
        "the asset has a joint without effort limit"
    );
    let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
    let angle: f64 = 0.7;
    let k = loadshare::dynamics::skew(&axis);
    let rot = Matrix3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos());
    let base = Placement {
        rotation: rot,
        translation: Vector3::new(0.2, -0.1, 0.3),
    };
    let mut r = CellRobot::new("torso", model.clone(), base, "left_tool").unwrap();
    for &j in &unbounded {
        assert_eq!(r.tau_max[j], f64::INFINITY);
        assert_eq!(r.tau_min[j], f64::NEG_INFINITY);
    }
    let q: Vec<f64> = (0..model.nv()).map(|j| 0.1 * j as f64 - 0.3).collect();
    let z = vec![0.0; model.nv()];
    let terms = r
        .terms(
            &JointState {
                q: &q,
                qd: &z,
                qdd: &z,
            },
            &Vector3::zeros(),
            &G,
        )
        .unwrap();
    // Base-frame Jacobian from the dynamics crate directly.
    let mut data = loadshare::dynamics::Data::new(&model);
    let jb = loadshare::dynamics::frame_jacobian(
        &model,
        &mut data,
        &q,
        r.grip_frame,
        None,
        loadshare::dynamics::ReferenceFrame::LocalWorldAligned,
    )
    .unwrap()
    .clone();
    let mut six = nalgebra::Matrix6::zeros();
    six.fixed_view_mut::<3, 3>(0, 0).copy_from(&rot);
    six.fixed_view_mut::<3, 3>(3, 3).copy_from(&rot);
    assert!((&terms.jacobian - six * jb).amax() < 1e-14);
    // u = G(q) computed with the gravity vector in base axes.
    let gb = loadshare::dynamics::gravity(&model, &mut data, &q, &(rot.transpose() * G))
        .unwrap()
        .clone();
    assert!((&terms.bias - gb).amax() < 1e-12);
    let problem = LoadProblem::new(
        ObjectState::at_rest(1.0, Matrix3::identity() * 0.01),
        G,
        vec![terms],
    );
    assert!(problem.is_ok(), "{problem:?}");
}

/// The committed `assets/scenarios/two_ur5_box.json` (written by `examples/make_problem.rs`) is
/// what the bridge gives today: Jacobians and offsets at the IK grasp, and u = rnea(q, 0, q̈)
/// with q̈ solved here independently (LU of the 6 × 6 base-frame Jacobian, J q̈ = a, q̇ = 0)
/// for the box's upward acceleration in the file.
#[test]
fn committed_scenario_file_matches_the_bridge() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/two_ur5_box.json");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let num = |v: &serde_json::Value| v.as_f64().unwrap();
    let acc = Vector3::new(
        num(&doc["object"]["acceleration"][0]),
        num(&doc["object"]["acceleration"][1]),
        num(&doc["object"]["acceleration"][2]),
    );
    assert!(acc.z > 0.0, "the scenario is a lift");
    let mut s = ur5_pair();
    for i in 0..2 {
        let robot = &mut s.cell.robots[i];
        let q = s.q[i].as_slice().to_vec();
        let z = vec![0.0; 6];
        let t = robot
            .terms(
                &JointState {
                    q: &q,
                    qd: &z,
                    qdd: &z,
                },
                &s.centre,
                &G,
            )
            .unwrap();
        let file = &doc["robots"][i];
        for r in 0..6 {
            for c in 0..6 {
                let want = num(&file["jacobian"][r][c]);
                assert!(
                    (t.jacobian[(r, c)] - want).abs() < 1e-9,
                    "robot {i} J[{r}][{c}]"
                );
            }
        }
        for k in 0..3 {
            assert!((t.offset[k] - num(&file["offset"][k])).abs() < 1e-9);
        }
        let jb = loadshare::dynamics::frame_jacobian(
            &robot.model,
            &mut robot.data,
            &q,
            robot.grip_frame,
            None,
            loadshare::dynamics::ReferenceFrame::LocalWorldAligned,
        )
        .unwrap()
        .clone();
        let ab = robot.base.rotation.transpose() * acc;
        let rhs = DVector::from_vec(vec![ab.x, ab.y, ab.z, 0.0, 0.0, 0.0]);
        let qdd = jb.lu().solve(&rhs).expect("non-singular grasp");
        let gb = robot.base.rotation.transpose() * G;
        let u = rnea(
            &robot.model,
            &mut robot.data,
            &q,
            &z,
            qdd.as_slice(),
            &gb,
            &[],
        )
        .unwrap()
        .clone();
        for j in 0..6 {
            let want = num(&file["u"][j]);
            assert!(
                (u[j] - want).abs() < 1e-8 * (1.0 + want.abs()),
                "robot {i} u[{j}]: {} vs {want}",
                u[j]
            );
            assert_eq!(
                num(&file["tau_max"][j]),
                robot.model.joints[j].limits.effort
            );
        }
    }
}
