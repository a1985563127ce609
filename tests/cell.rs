//! Cross-crate integration tests: real URDF arms (assets/urdf) placed in one world through the
//! bridge (`loadshare::cell`), solved by the Choi–Lee solver, and checked against independent
//! paths: the dynamics crate's external-wrench RNEA, the object's Newton–Euler equations
//! recomputed by hand, finite differences of forward kinematics, and Clarabel on the full
//! formulation (eq. 9).

use std::path::PathBuf;

#[path = "support/fixtures.rs"]
mod fixtures;

use fixtures::{BoxCell, cuboid_inertia, rot_z, two_ur5_box, two_ur5_panda_box};
use loadshare::cell::{CellError, CellRobot, CooperativeCell, JointState};
use loadshare::dynamics::{Data, ExternalWrench, Geometry, Model, Placement, rnea};
use loadshare::scenario::{ArmBuilder, CellBuilder, SpecError, Waypoint};
use loadshare::solver::{
    AlphaBoundSource, Infeasibility, LoadDistribution, LoadMethod, LoadOutcome, LoadProblem,
    LoadSolver, ObjectState, SolverSettings, TorqueBound,
};
use loadshare::world::ObjectMass;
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
    cell: &CooperativeCell,
    states: &States,
    object: &ObjectState,
    centre: &Vector3<f64>,
    problem: &LoadProblem,
    d: &LoadDistribution,
) {
    // FK and RNEA need a robot's workspace: work on copies of the cell's robots.
    let mut robots = cell.robots().to_vec();
    // Σ α = 1 (eq. 11, 18). Rounding of a sum of ≤ 3 shares: measured ≤ 1.1e-16.
    let sum: f64 = d.alpha.iter().sum();
    assert!((sum - 1.0).abs() < 1e-12, "sum alpha = {sum}");
    // Object Newton–Euler (eq. 2, 6): Σ R_i F_i = F, with r_i from FK (not from the terms).
    let f_obj = newton_euler(object, &G);
    let mut total = Vector6::zeros();
    for (i, robot) in robots.iter_mut().enumerate() {
        let grip = robot.grip_placement(&states.q[i]).unwrap();
        let r = grip.translation - centre;
        let fi = d.grip_wrenches[i];
        let f = fi.fixed_rows::<3>(0).into_owned();
        let m = fi.fixed_rows::<3>(3) + r.cross(&f);
        total += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
    }
    // Rounding only (F_i = R_i⁻¹ α_i F and back): measured ≤ 2.6e-16 relative; 1e-9 leaves
    // room for worse-conditioned grasps.
    let scale = 1.0 + f_obj.amax();
    assert!(
        (total - f_obj).amax() < 1e-9 * scale,
        "sum R_i F_i = {total:?} but F = {f_obj:?}"
    );
    for (i, robot) in robots.iter().enumerate() {
        // τ_i = rnea(q, q̇, q̈, g_base, [F_i in base axes at the grip frame]) — the dynamics
        // crate's external-wrench path, wrench rotated by hand.
        let rt = robot.base().rotation.transpose();
        let fi = d.grip_wrenches[i];
        let fb = rt * fi.fixed_rows::<3>(0);
        let mb = rt * fi.fixed_rows::<3>(3);
        let ext = ExternalWrench {
            frame: robot.grip_frame(),
            wrench: Vector6::new(fb.x, fb.y, fb.z, mb.x, mb.y, mb.z),
        };
        let mut data = Data::new(robot.model());
        let tau = rnea(
            robot.model(),
            &mut data,
            &states.q[i],
            &states.qd[i],
            &states.qdd[i],
            &(rt * G),
            &[ext],
        )
        .unwrap()
        .clone();
        // Two evaluations of the same τ (u + Jᵀ F_i against RNEA with the wrench), rounding
        // only: measured ≤ 7.9e-16 relative; bound 1e-9.
        let t = &d.torques[i];
        let tscale = 1.0 + tau.amax();
        assert!(
            (t - &tau).amax() < 1e-9 * tscale,
            "robot {}: solver tau {t:?} vs rnea with grip wrench {tau:?}",
            robot.name()
        );
        // Torque bounds (eq. 7), up to the rounding of a torque on its bound (measured
        // overshoot ≤ 1.3e-16 relative; slack 1e-9).
        let r = &problem.robots()[i];
        for j in 0..t.len() {
            assert!(
                t[j] <= r.tau_max[j] + 1e-9 * (1.0 + r.tau_max[j].abs())
                    && t[j] >= r.tau_min[j] - 1e-9 * (1.0 + r.tau_min[j].abs()),
                "robot {} joint {j}: tau {} outside [{}, {}]",
                robot.name(),
                t[j],
                r.tau_min[j],
                r.tau_max[j]
            );
        }
    }
    // Exact (zero internal force) optimum ≥ full optimum (internal forces allowed, eq. 9), up
    // to Clarabel's duality-gap tolerance (1e-10 in `ClarabelSettings::default`): slack
    // 1e-6 relative + 1e-9 absolute (measured: the full optimum is 48–91 % cheaper here).
    let mut full = LoadSolver::with_method(LoadMethod::ClarabelFull, &SolverSettings::default());
    let full = full
        .solve(problem)
        .unwrap()
        .optimal()
        .expect("eq. 9 is feasible whenever eq. 18 is (it is a relaxation)")
        .clone();
    assert!(
        full.cost <= d.cost * (1.0 + 1e-6) + 1e-9,
        "full optimum {} > zero-internal-force optimum {}",
        full.cost,
        d.cost
    );
    // The weighted pseudo-inverse is the same objective without torque bounds: its cost is a
    // lower bound of the full optimum, and equal to it when it violates no bound; both up to
    // Clarabel's tolerance as above (measured ≤ 8.5e-16 relative apart when equal).
    let mut pinv = LoadSolver::with_method(LoadMethod::PseudoInverse, &SolverSettings::default());
    let pinv = pinv.solve(problem).unwrap().optimal().unwrap().clone();
    let pc = pinv.cost;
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
    // A least-squares solve meeting G F_stack = F exactly in exact arithmetic: measured
    // residual ≤ 7.3e-16 relative.
    let total = pinv
        .reference_wrenches
        .iter()
        .fold(Vector6::zeros(), |acc, h| acc + h);
    let balance_residual = (total - problem.wrench()).norm();
    assert!(balance_residual < 1e-9 * (1.0 + f_obj.amax()));
}

/// At share `alpha` of robot `i` (grip wrench `α R_i⁻¹ F`, r_i from FK), the external-wrench
/// RNEA puts joint `joint` exactly on `bound` and keeps every joint within its bounds.
#[allow(clippy::too_many_arguments)]
fn check_binding(
    cell: &CooperativeCell,
    states: &States,
    object: &ObjectState,
    centre: &Vector3<f64>,
    i: usize,
    alpha: f64,
    joint: usize,
    bound: TorqueBound,
) {
    let f = newton_euler(object, &G);
    let mut robot = cell.robots()[i].clone();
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
        TorqueBound::Max => robot.tau_max()[joint],
        TorqueBound::Min => robot.tau_min()[joint],
    };
    let name = &robot.model().joints[joint].name;
    // α_max is where that joint's affine torque τ_j(α) meets its bound: rounding only,
    // measured ≤ 7.4e-16 relative (here and for the other joints' slack below).
    assert!(
        rel_close(tau[joint], limit, 1e-9),
        "{} {name}: tau {} vs bound {limit}",
        robot.name(),
        tau[joint]
    );
    for j in 0..tau.len() {
        let slack = 1e-9 * (1.0 + robot.tau_max()[j].abs());
        assert!(
            tau[j] <= robot.tau_max()[j] + slack && tau[j] >= robot.tau_min()[j] - slack,
            "{} joint {j}: {} outside bounds at alpha_max",
            robot.name(),
            tau[j]
        );
    }
}

fn box_object(mass: f64, dims: &Vector3<f64>) -> ObjectState {
    ObjectState::at_rest(mass, cuboid_inertia(mass, dims))
}

#[test]
fn scenario_tools_are_at_the_grip_points() {
    let s = ur5_pair();
    let mut robots = s.cell.robots().to_vec();
    // Expected poses, written by hand from the module docs' geometry. The fixture's IK stops
    // at |[Δp; Δθ]| ≤ 1e-10, so every pose below is within 1e-9 (m, and per rotation entry);
    // measured ≤ 1e-12.
    let za = Vector3::new(1.0, 0.0, 0.0);
    let pa = Vector3::new(-0.15, 0.0, 0.5);
    let pb = Vector3::new(0.15, 0.0, 0.5);
    let xa = robots[0].grip_placement(s.q[0].as_slice()).unwrap();
    let xb = robots[1].grip_placement(s.q[1].as_slice()).unwrap();
    assert!((xa.translation - pa).amax() < 1e-9, "{:?}", xa.translation);
    assert!((xb.translation - pb).amax() < 1e-9, "{:?}", xb.translation);
    assert!((xa.rotation.column(2) - za).amax() < 1e-9);
    assert!((xb.rotation.column(2) + za).amax() < 1e-9);
    // Midway.
    assert!(((xa.translation + xb.translation) / 2.0 - s.centre).amax() < 1e-9);
    let t = three_robots();
    let mut robots = t.cell.robots().to_vec();
    let xp = robots[2].grip_placement(t.q[2].as_slice()).unwrap();
    assert!((xp.translation - Vector3::new(0.0, -0.1, 0.5)).amax() < 1e-9);
    assert!((xp.rotation.column(2) - Vector3::y()).amax() < 1e-9);
    // Each arm's spec says the same: its grip frame at the grasp q is the box frame (at the
    // centre, world-aligned) composed with the spec's grip pose, and its IK seed is that q.
    let object = Placement {
        rotation: Matrix3::identity(),
        translation: t.centre,
    };
    for (i, (arm, robot)) in t.arms.iter().zip(robots.iter_mut()).enumerate() {
        let x = robot.grip_placement(t.q[i].as_slice()).unwrap();
        let want = object.compose(arm.grip_in_object());
        assert!(
            (x.translation - want.translation).amax() < 1e-9
                && (x.rotation - want.rotation).amax() < 1e-9,
            "{}: grip at {x:?}, spec says {want:?}",
            arm.name()
        );
        assert_eq!(arm.seed(), t.q[i].as_slice(), "{}", arm.name());
        assert_eq!(robot.name(), arm.name());
    }
}

#[test]
fn world_jacobian_matches_finite_differences_of_world_fk() {
    let t = three_robots();
    let dirs: [f64; 7] = [0.3, -0.7, 0.5, 1.1, -0.4, 0.9, -0.2];
    let mut robots = t.cell.robots().to_vec();
    for (i, robot) in robots.iter_mut().enumerate() {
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
        // Central differences with h = 1e-6: truncation h²/6·|x'''| plus rounding ε/h ≈ 1e-10;
        // measured ≤ 7.8e-11 (linear) and 3.4e-10 (angular, whose R(+h)R(−h)ᵀ − I estimate
        // adds an O(h²|ω|³) term); bound 1e-7.
        for k in 0..3 {
            assert!(
                (v[k] - lin[k]).abs() < 1e-7,
                "{}: lin {v:?} vs {lin:?}",
                robot.name()
            );
            assert!(
                (v[3 + k] - ang[k]).abs() < 1e-7,
                "{}: ang {v:?} vs {ang:?}",
                robot.name()
            );
        }
        // Offset = grip position (world) − reference point: the same FK and subtraction,
        // measured exactly equal (bound 1e-14).
        let x = robot.grip_placement(&q).unwrap();
        assert!((terms.offset - (x.translation - t.centre)).amax() < 1e-14);
        // Bounds default to ±effort (the fixture bridges with torque margin 0).
        for (j, joint) in robot.model().joints.iter().enumerate() {
            assert_eq!(terms.tau_max[j], joint.limits.effort);
            assert_eq!(terms.tau_min[j], -joint.limits.effort);
        }
    }
}

/// The solver sees each arm's bounds scaled by `1 − torque_margin`: given to the robot
/// (`CellRobot::new`) or taken from the cell's spec (`CooperativeCell::new`).
#[test]
fn torque_margin_scales_the_bounds_the_solver_sees() {
    let t = three_robots();
    let check = |robot: &CellRobot, margin: f64| {
        let keep = 1.0 - margin;
        for (j, joint) in robot.model().joints.iter().enumerate() {
            // The same product as the bridge's: exact.
            assert_eq!(robot.tau_max()[j], joint.limits.effort * keep);
            assert_eq!(robot.tau_min()[j], -joint.limits.effort * keep);
        }
    };
    for arm in &t.arms {
        check(&CellRobot::new(arm, 0.05), 0.05);
    }
    let mut cell = CellBuilder::new(
        "margin",
        Geometry::Box { size: t.dims },
        ObjectMass::Mass(3.0),
    )
    .torque_margin(0.2)
    .waypoint(Waypoint {
        t: 0.0,
        position: t.centre,
        rotation: Matrix3::identity(),
        pivot: None,
    })
    .duration(0.01);
    for b in &t.builders {
        cell = cell.arm(b.clone());
    }
    let spec = cell.build().unwrap();
    let bridged = CooperativeCell::new(&spec);
    assert_eq!(bridged.robots().len(), 3);
    for (robot, arm) in bridged.robots().iter().zip(spec.arms()) {
        assert_eq!(robot.name(), arm.name());
        assert_eq!(robot.weights().as_slice(), arm.weights());
        check(robot, 0.2);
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
        // Exact symmetry broken only by rounding: measured |α − ½| ≤ 2.2e-16, torque
        // difference ≤ 4e-16 relative, vertical force ≤ 3.9e-16 relative; bounds 1e-9.
        assert!(
            (d.alpha[0] - 0.5).abs() < 1e-9 && (d.alpha[1] - 0.5).abs() < 1e-9,
            "{:?}",
            d.alpha
        );
        // Rz(π) symmetry with the same q: identical joint torques.
        assert!((&d.torques[0] - &d.torques[1]).amax() < 1e-9 * (1.0 + d.torques[0].amax()));
        // The box's weight is really carried: each arm pushes up with half of m g.
        assert!(rel_close(d.grip_wrenches[0][2], mass * 9.81 / 2.0, 1e-9));
        check_solution(&s.cell, &states, &object, &s.centre, &problem, &d);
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
    check_solution(&s.cell, &states, &object, &s.centre, &problem, &d);
}

#[test]
fn three_robots_with_different_dof() {
    let mut t = three_robots();
    assert_eq!(
        t.cell
            .robots()
            .iter()
            .map(CellRobot::dof)
            .collect::<Vec<_>>(),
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
    check_solution(&t.cell, &states, &object, &t.centre, &problem, &d);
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
        LoadOutcome::Infeasible(r) => r.clone(),
        LoadOutcome::Optimal(d) => panic!("{mass} kg box should be infeasible, got {:?}", d.alpha),
    };
    let reduced = solver.reduced().clone();
    let text = reason.describe(&s.cell).to_string();
    assert!(
        matches!(reason, Infeasibility::SumMaxBelowOne { .. }),
        "{reason:?}"
    );
    for i in 0..2 {
        let AlphaBoundSource::Joint { joint, bound, .. } = reduced.upper_source[i] else {
            panic!(
                "robot {i}: alpha_max not set by a joint: {:?}",
                reduced.upper_source[i]
            );
        };
        let robot = &s.cell.robots()[i];
        let jname = robot.model().joints[joint].name.clone();
        assert!(
            text.contains(robot.name()) && text.contains(&jname),
            "{text}"
        );
        assert!(
            jname.starts_with("wrist"),
            "binding joint {jname} is not a wrist joint"
        );
        let a = reduced.alpha_max[i];
        check_binding(&s.cell, &states, &object, &s.centre, i, a, joint, bound);
        // Relax that bound (the same arm described with that joint unbounded): the largest
        // share must grow.
        let (mut lo, mut hi) = (s.arms[i].tau_min().to_vec(), s.arms[i].tau_max().to_vec());
        lo[joint] = f64::NEG_INFINITY;
        hi[joint] = f64::INFINITY;
        let relaxed = s.builders[i].clone().torque_bounds(lo, hi).build().unwrap();
        let mut robots = s.cell.robots().to_vec();
        robots[i] = CellRobot::new(&relaxed, 0.0);
        let mut relaxed_cell = CooperativeCell::from_robots(robots);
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

/// `arm` validated as the second robot of a cell whose first one is valid: the error it gives,
/// whose key must name that robot (`robot[1].…`).
fn second_robot_error(model: &Model, arm: ArmBuilder) -> SpecError {
    let ok = ArmBuilder::new("first", model.clone(), "tool0", Placement::identity());
    let e = CellBuilder::new(
        "errors",
        Geometry::Box {
            size: Vector3::new(0.3, 0.2, 0.2),
        },
        ObjectMass::Mass(3.0),
    )
    .arm(ok)
    .arm(arm)
    .waypoint(Waypoint {
        t: 0.0,
        position: Vector3::new(0.0, 0.0, 0.5),
        rotation: Matrix3::identity(),
        pivot: None,
    })
    .duration(0.01)
    .build()
    .unwrap_err();
    assert!(e.key.starts_with("robot[1]."), "{e}");
    e
}

/// What the bridge used to check (grip frame, base, weights) is checked once by the arm's spec,
/// with the key at fault; the bridge's own errors (joint states) name the robot.
#[test]
fn bridge_errors_name_the_robot() {
    let model = Model::from_urdf_file(urdf("ur5.urdf"), &Default::default()).unwrap();
    let unknown = || {
        ArmBuilder::new(
            "left",
            model.clone(),
            "no_such_frame",
            Placement::identity(),
        )
    };
    let err = unknown().build().unwrap_err();
    assert_eq!(err.key, "robot.grip_frame", "{err}");
    assert!(
        err.message.contains("no_such_frame") && err.message.contains(&model.name),
        "{err}"
    );
    let err = second_robot_error(&model, unknown());
    assert_eq!(err.key, "robot[1].grip_frame", "{err}");
    assert!(err.to_string().contains("no_such_frame"), "{err}");
    let bad_base = Placement {
        rotation: Matrix3::identity() * 2.0,
        translation: Vector3::zeros(),
    };
    let skew =
        || ArmBuilder::new("skew", model.clone(), "tool0", Placement::identity()).base(bad_base);
    let err = skew().build().unwrap_err();
    assert_eq!(err.key, "robot.base", "{err}");
    assert!(err.message.contains("orthonormal"), "{err}");
    assert_eq!(second_robot_error(&model, skew()).key, "robot[1].base");
    // Weights of the wrong length (the bridge used to find them at the first terms).
    let short = || {
        ArmBuilder::new("right", model.clone(), "tool0", Placement::identity())
            .weights(vec![1.0; 4])
    };
    let err = short().build().unwrap_err();
    assert_eq!(err.key, "robot.weights", "{err}");
    assert!(
        err.message.contains("4 entries") && err.message.contains("6 joints"),
        "{err}"
    );
    assert_eq!(second_robot_error(&model, short()).key, "robot[1].weights");

    let right = ArmBuilder::new("right", model.clone(), "tool0", Placement::identity())
        .build()
        .unwrap();
    let mut r = CellRobot::new(&right, 0.0);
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
    let mut cell = CooperativeCell::from_robots(vec![r]);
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
    let mut one = CooperativeCell::from_robots(vec![s.cell.robots()[0].clone()]);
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
    // Base of robot B is robot A's rotated by π about z (scenario geometry): the fixture builds
    // B's base with the same `rot_z(π)`, so only the products' rounding (measured ≤ 7.4e-17)
    // separates them; bound 1e-15.
    let (ra, rb) = (s.cell.robots()[0].base(), s.cell.robots()[1].base());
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
        let mut robots = cell.robots().to_vec();
        let states = States {
            q: (0..2).map(|i| (0..6).map(|j| s.q[i][j] + dq[6 * i + j]).collect()).collect(),
            qd: (0..2).map(|i| qd[6 * i..6 * i + 6].to_vec()).collect(),
            qdd: (0..2).map(|i| qdd[6 * i..6 * i + 6].to_vec()).collect(),
        };
        let pa = robots[0].grip_placement(&states.q[0]).unwrap().translation;
        let pb = robots[1].grip_placement(&states.q[1]).unwrap().translation;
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
                check_solution(&cell, &states, &object, &centre, &problem, &d);
            }
            LoadOutcome::Infeasible(r) => {
                let r = r.clone();
                let red = solver.reduced();
                match r {
                    Infeasibility::SumMaxBelowOne { sum, .. } => {
                        prop_assert!(sum < 1.0);
                        // The same sum, recomputed: measured exactly equal.
                        prop_assert!((red.alpha_max.iter().sum::<f64>() - sum).abs() < 1e-12);
                        let red = red.clone();
                        for i in 0..2 {
                            if let AlphaBoundSource::Joint { joint, bound, .. } = red.upper_source[i] {
                                check_binding(&cell, &states, &object, &centre, i, red.alpha_max[i], joint, bound);
                            }
                        }
                    }
                    Infeasibility::EmptyInterval { robot, alpha_min, alpha_max, .. } => {
                        prop_assert!(alpha_min > alpha_max);
                        prop_assert_eq!(red.alpha_min[robot], alpha_min);
                    }
                    other => prop_assert!(!other.describe(&cell).to_string().is_empty()),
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
        let mut robots = cell.robots().to_vec();
        let q: Vec<f64> = (0..6).map(|j| s.q[0][j] + dq[j]).collect();
        let states = States { q: vec![q.clone(), q], qd: vec![qd.clone(), qd], qdd: vec![qdd.clone(), qdd] };
        let pa = robots[0].grip_placement(&states.q[0]).unwrap().translation;
        let pb = robots[1].grip_placement(&states.q[1]).unwrap().translation;
        let centre = (pa + pb) / 2.0;
        // The Rz(π) images cancel up to rounding: measured ≤ 3.5e-17.
        prop_assert!(centre.x.abs() < 1e-12 && centre.y.abs() < 1e-12);
        let mut object = box_object(mass, &s.dims);
        object.acceleration = Vector3::new(0.0, 0.0, az);
        object.angular_velocity = Vector3::new(0.0, 0.0, wz);
        object.angular_acceleration = Vector3::new(0.0, 0.0, wdz);
        let problem = cell.problem(object.clone(), &centre, &G, &states.views()).unwrap();
        let mut solver = LoadSolver::new();
        if let LoadOutcome::Optimal(d) = solver.solve(&problem).unwrap() {
            let d = d.clone();
            // Exact symmetry up to rounding: measured |α − ½| ≤ 1e-15, torque difference
            // ≤ 6.1e-16 relative; bounds 1e-9.
            prop_assert!((d.alpha[0] - 0.5).abs() < 1e-9, "{:?}", d.alpha);
            let scale = 1.0 + d.torques[0].amax();
            prop_assert!((&d.torques[0] - &d.torques[1]).amax() < 1e-9 * scale);
            check_solution(&cell, &states, &object, &centre, &problem, &d);
        } else {
            // Symmetric infeasibility: both robots have the same largest share (up to rounding,
            // as for the shares above).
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
            check_solution(&cell, &states, &object, &t.centre, &problem, &d);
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
    let torso = ArmBuilder::new("torso", model.clone(), "left_tool", Placement::identity())
        .base(base)
        .build()
        .unwrap();
    // Also with a torque margin: (1 − margin)·∞ is still ∞.
    for margin in [0.0, 0.05] {
        let r = CellRobot::new(&torso, margin);
        for &j in &unbounded {
            assert_eq!(r.tau_max()[j], f64::INFINITY);
            assert_eq!(r.tau_min()[j], f64::NEG_INFINITY);
        }
    }
    let mut r = CellRobot::new(&torso, 0.0);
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
        r.grip_frame(),
        None,
        loadshare::dynamics::ReferenceFrame::LocalWorldAligned,
    )
    .unwrap()
    .clone();
    let mut six = nalgebra::Matrix6::zeros();
    six.fixed_view_mut::<3, 3>(0, 0).copy_from(&rot);
    six.fixed_view_mut::<3, 3>(3, 3).copy_from(&rot);
    // The same products in another order: measured 1.1e-16; bound 1e-14.
    assert!((&terms.jacobian - six * jb).amax() < 1e-14);
    // u = G(q) computed with the gravity vector in base axes.
    let gb = loadshare::dynamics::gravity(&model, &mut data, &q, &(rot.transpose() * G))
        .unwrap()
        .clone();
    // RNEA at rest against the gravity routine: measured exactly equal; bound 1e-12.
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
    let s = ur5_pair();
    for i in 0..2 {
        let mut robot = s.cell.robots()[i].clone();
        let mut data = Data::new(robot.model());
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
        // The file was written by `examples/make_problem.rs` from this fixture, printed with
        // full precision: measured exactly equal (Jacobian, offset, u); bounds 1e-9 (1e-8
        // relative for u) allow the file to be regenerated on another platform's libm.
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
            robot.model(),
            &mut data,
            &q,
            robot.grip_frame(),
            None,
            loadshare::dynamics::ReferenceFrame::LocalWorldAligned,
        )
        .unwrap()
        .clone();
        let ab = robot.base().rotation.transpose() * acc;
        let rhs = DVector::from_vec(vec![ab.x, ab.y, ab.z, 0.0, 0.0, 0.0]);
        let qdd = jb.lu().solve(&rhs).expect("non-singular grasp");
        let gb = robot.base().rotation.transpose() * G;
        let u = rnea(robot.model(), &mut data, &q, &z, qdd.as_slice(), &gb, &[])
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
                robot.model().joints[j].limits.effort
            );
        }
    }
}
