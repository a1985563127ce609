//! Hand-worked unit tests of the Choi–Lee load distribution (problem data, reduction, exact
//! solver, closed form, infeasibility reports, validation errors).
//!
//! Tolerances (each with its reason beside it): hand-worked values come from a few f64
//! operations on numbers of order 1 (shares, offsets D = 0.5 m) to W ≈ 20 N, so the exact
//! solver's results match them to a few ulps, relative to `1 + |x|` in [`close`]; Clarabel's
//! (tolerance 1e-10 of its scaled data, `ClarabelSettings::default`) to about 1e-9 relative.

use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

const W: f64 = 19.62; // weight of a 2 kg object, N
const D: f64 = 0.5; // half distance between the grips, m

/// A "robot" whose 6 joints are the grip wrench components: J = I, so τ = F_i + u.
fn direct_robot(offset: Vector3<f64>) -> RobotTerms {
    RobotTerms::unbounded(DMatrix::identity(6, 6), offset, DVector::zeros(6))
}

/// Two identical direct robots gripping at ±D along y; F = lift the weight W.
fn symmetric_pair() -> (Vector6<f64>, Vec<RobotTerms>) {
    let f = Vector6::new(0.0, 0.0, W, 0.0, 0.0, 0.0);
    let robots = vec![
        direct_robot(Vector3::new(0.0, D, 0.0)),
        direct_robot(Vector3::new(0.0, -D, 0.0)),
    ];
    (f, robots)
}

/// The distribution of `method` on `p` through the one entry point ([`LoadSolver::with_method`],
/// default settings), if it finds one.
fn solve_with(p: &LoadProblem, method: LoadMethod) -> Option<LoadDistribution> {
    LoadSolver::with_method(method, &SolverSettings::default())
        .solve(p)
        .unwrap()
        .optimal()
        .cloned()
}

/// The pseudo-inverse distribution (eq. 9 without bounds), which always exists.
fn pseudo_inverse(p: &LoadProblem) -> LoadDistribution {
    solve_with(p, LoadMethod::PseudoInverse).expect("the pseudo-inverse always solves")
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn required_wrench_eq2_by_hand() {
    let object = ObjectState {
        mass: 2.0,
        inertia: Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)),
        acceleration: Vector3::new(1.0, 0.0, 0.0),
        angular_velocity: Vector3::new(1.0, 1.0, 0.0),
        angular_acceleration: Vector3::new(0.0, 0.0, 1.0),
    };
    let f = object.required_wrench(&Vector3::new(0.0, 0.0, -9.81));
    // force m (p̈ − g) = 2 (1, 0, 9.81); moment Iω̇ + ω × Iω = (0,0,3) + (1,1,0)×(1,2,0) = (0,0,4).
    let expected = Vector6::new(2.0, 0.0, 19.62, 0.0, 0.0, 4.0);
    // A few products of small integers and 9.81: rounding ~1e-15 of 20.
    assert!((f - expected).norm() < 1e-12, "{f}");
    let p = LoadProblem::new(
        object,
        Vector3::new(0.0, 0.0, -9.81),
        vec![direct_robot(Vector3::zeros())],
    )
    .unwrap();
    // The same computation, through LoadProblem::new.
    assert!((p.wrench() - expected).norm() < 1e-12);
}

#[test]
fn transfer_matrices_eq3_eq4_eq5() {
    let r = Vector3::new(0.3, -0.2, 0.7);
    let rm = wrench_transfer(&r);
    let ri = wrench_transfer_inverse(&r);
    // R_i R_i⁻¹ = I: each entry is r_k − r_k or a product with 0/1, exact up to one rounding.
    assert!((rm * ri - Matrix6::identity()).norm() < 1e-14);
    let grip = Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3);
    let h = grip_to_reference(&r, &grip);
    // moment about the reference point: m + r × f
    let f = Vector3::new(1.0, 2.0, 3.0);
    let m = Vector3::new(0.1, 0.2, 0.3) + r.cross(&f);
    // Closed form, matrix product and definition: one cross product of O(1) numbers each, ~1
    // ulp apart.
    assert!((h - Vector6::new(1.0, 2.0, 3.0, m.x, m.y, m.z)).norm() < 1e-14);
    assert!((rm * grip - h).norm() < 1e-14);
    assert!((reference_to_grip(&r, &h) - grip).norm() < 1e-14);
    // V_i F computed by the reduction equals J_iᵀ R_i⁻¹ F formed explicitly.
    let j = DMatrix::from_fn(6, 4, |a, b| ((a * 7 + b * 3) % 5) as f64 - 2.0);
    let robot = RobotTerms::unbounded(j.clone(), r, DVector::zeros(4));
    let fw = Vector6::new(0.5, -1.0, 9.0, 0.2, 0.0, -0.3);
    let p = LoadProblem::from_wrench(fw, vec![robot]).unwrap();
    let red = ReducedProblem::new(&p, &ReductionOptions::default()).unwrap();
    let v = torque_map(&j, &r);
    // J (entries ≤ 2) times R⁻¹F (≤ 9): sums of six products of O(10) values in two orders;
    // 1e-12 ≈ 100 ulps of 40.
    assert!((v * fw - &red.vf[0]).norm() < 1e-12);
}

#[test]
fn symmetric_pair_shares_half_each() {
    let (f, robots) = symmetric_pair();
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let mut solver = LoadSolver::new();
    let d = solver.solve(&p).unwrap().optimal().expect("feasible");
    assert!(
        // ½ by symmetry, one knapsack quotient: a few ulps.
        close(d.alpha[0], 0.5, 1e-14) && close(d.alpha[1], 0.5, 1e-14),
        "{:?}",
        d.alpha
    );
    // τ_1 = ½ R_1⁻¹ F = ½ [0, 0, W, −D W, 0, 0]; τ_2 = ½ [0, 0, W, D W, 0, 0].
    let t1 = DVector::from_vec(vec![0.0, 0.0, W / 2.0, -D * W / 2.0, 0.0, 0.0]);
    let t2 = DVector::from_vec(vec![0.0, 0.0, W / 2.0, D * W / 2.0, 0.0, 0.0]);
    // τ = α (V F) + u with V F of O(W): ~1 ulp of 20 per entry.
    assert!((&d.torques[0] - t1).norm() < 1e-12);
    assert!((&d.torques[1] - t2).norm() < 1e-12);
    // a_i = W² (1 + D²), Φ = a/4 + a/4.
    let a = W * W * (1.0 + D * D);
    // Φ and λ ~ W² ≈ 500: sums of a few squares, a few ulps relative (1e-13 ≈ 500 ε).
    assert!(close(d.cost, a / 2.0, 1e-13));
    assert!(close(d.multiplier.unwrap(), a, 1e-13)); // λ = 2 a α
    // h_i = α F and F_i = α R_i⁻¹ F: one product per entry of O(W) numbers.
    assert!((d.reference_wrenches[0] - f / 2.0).norm() < 1e-12);
    assert!(
        (d.grip_wrenches[1] - Vector6::new(0.0, 0.0, W / 2.0, D * W / 2.0, 0.0, 0.0)).norm()
            < 1e-12
    );
    assert_eq!(d.active[0], ActiveBounds::default());
}

#[test]
fn tight_bound_on_one_robot() {
    let (f, mut robots) = symmetric_pair();
    robots[0].tau_max[2] = 0.3 * W; // lifting force of robot 0 at most 0.3 W
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let mut solver = LoadSolver::new();
    let d = solver.solve(&p).unwrap().optimal().expect("feasible");
    assert!(
        // α_max = 0.3 W / W (eq. 14), one quotient; the other share is 1 − 0.3: a few ulps.
        close(d.alpha[0], 0.3, 1e-14) && close(d.alpha[1], 0.7, 1e-14),
        "{:?}",
        d.alpha
    );
    // At its bound: τ = α·W with α = 0.3 W / W, rounding twice.
    assert!(close(d.torques[0][2], 0.3 * W, 1e-14));
    assert_eq!(
        d.active[0].at_max,
        Some(AlphaBoundSource::Joint {
            joint: 2,
            bound: TorqueBound::Max,
            limit: 0.3 * W
        })
    );
    assert_eq!(d.active[0].at_min, None);
    assert_eq!(d.active[1], ActiveBounds::default());
    let a = W * W * (1.0 + D * D);
    // Φ and λ ~ W² as above.
    assert!(close(d.multiplier.unwrap(), 2.0 * a * 0.7, 1e-13));
    assert!(close(d.cost, a * (0.09 + 0.49), 1e-13));
}

#[test]
fn closed_form_agrees_on_the_hand_cases() {
    for tight in [None, Some(0.3), Some(0.8)] {
        let (f, mut robots) = symmetric_pair();
        if let Some(t) = tight {
            robots[1].tau_max[2] = t * W;
        }
        let p = LoadProblem::from_wrench(f, robots).unwrap();
        let mut exact = LoadSolver::new();
        let a0 = exact.solve(&p).unwrap().optimal().unwrap().alpha.clone();
        let mut cf = LoadSolver::with_backend(TwoRobotClosedForm);
        let a1 = cf.solve(&p).unwrap().optimal().unwrap().alpha.clone();
        // Closed form (eq. 23) and knapsack: the same clamped quotient in another order, a few
        // ulps; and the hand value likewise.
        assert!(close(a0[0], a1[0], 1e-14) && close(a0[1], a1[1], 1e-14));
        let expected = tight.map_or(0.5, |t: f64| t.min(0.5));
        assert!(close(a0[1], expected, 1e-14), "{a0:?}");
    }
}

#[test]
fn knapsack_hand_cases() {
    let mut bp = KnapsackWorkspace::default();
    let mut x = [0.0; 2];
    // α1² + 3 α2²: α = (3/4, 1/4), λ = 2 · 1 · 3/4.
    let lam = solve_quadratic_knapsack(
        &[1.0, 3.0],
        &[0.0, 0.0],
        &[0.0, 0.0],
        &[1.0, 1.0],
        &mut bp,
        &mut x,
    )
    .unwrap();
    // Knapsack hand cases: exact rational answers (3/4, 1/4, 2/3, …) reached by one quotient
    // and the residual pass, so within 1e-15 of 1 + |x| (~4 ulps).
    assert!(close(x[0], 0.75, 1e-15) && close(x[1], 0.25, 1e-15) && close(lam, 1.5, 1e-15));
    // Linear robot 0 (a = 0, b = ½) and quadratic robot 1: φ = ½α0 + (1−α0)² → α0 = ¾, λ = ½.
    let lam = solve_quadratic_knapsack(
        &[0.0, 1.0],
        &[0.5, 0.0],
        &[0.0, 0.0],
        &[1.0, 1.0],
        &mut bp,
        &mut x,
    )
    .unwrap();
    assert!(
        // Exact rational answer, as above.
        close(x[0], 0.75, 1e-15) && close(x[1], 0.25, 1e-15) && close(lam, 0.5, 1e-15),
        "{x:?} {lam}"
    );
    // Two free robots (a = b = 0) share in proportion to their widths: [0, 1] and [0, 0.5].
    let lam = solve_quadratic_knapsack(
        &[0.0, 0.0],
        &[0.0, 0.0],
        &[0.0, 0.0],
        &[1.0, 0.5],
        &mut bp,
        &mut x,
    )
    .unwrap();
    // Exact rational answer, as above.
    assert!(close(x[0], 2.0 / 3.0, 1e-15) && close(x[1], 1.0 / 3.0, 1e-15) && lam == 0.0);
    // Linear costs with different slopes: the cheaper robot takes all it can.
    let lam = solve_quadratic_knapsack(
        &[0.0, 0.0],
        &[1.0, 2.0],
        &[0.0, 0.0],
        &[0.6, 1.0],
        &mut bp,
        &mut x,
    )
    .unwrap();
    assert!(
        // Exact rational answer, as above.
        close(x[0], 0.6, 1e-15) && close(x[1], 0.4, 1e-15) && lam == 2.0,
        "{x:?} {lam}"
    );
    // Infeasible sums.
    assert!(
        solve_quadratic_knapsack(
            &[1.0, 1.0],
            &[0.0, 0.0],
            &[0.0, 0.0],
            &[0.4, 0.5],
            &mut bp,
            &mut x
        )
        .is_none()
    );
    assert!(
        solve_quadratic_knapsack(
            &[1.0, 1.0],
            &[0.0, 0.0],
            &[0.6, 0.5],
            &[1.0, 1.0],
            &mut bp,
            &mut x
        )
        .is_none()
    );
    // Σα_min = 1 exactly: the lower bounds are the answer.
    let lam = solve_quadratic_knapsack(
        &[1.0, 2.0],
        &[0.0, 0.0],
        &[0.25, 0.75],
        &[1.0, 1.0],
        &mut bp,
        &mut x,
    )
    .unwrap();
    // λ at or below both lower breakpoints (0.5 and 3.0), up to one rounding.
    assert!(x == [0.25, 0.75] && lam <= 0.5 + 1e-15 && lam <= 3.0);
}

#[test]
fn zero_wrench_splits_evenly_and_keeps_bias() {
    let (_, mut robots) = symmetric_pair();
    robots[0].bias = DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0, 2.0, 0.0]);
    let p = LoadProblem::from_wrench(Vector6::zeros(), robots).unwrap();
    let mut solver = LoadSolver::new();
    let d = solver.solve(&p).unwrap().optimal().unwrap();
    assert_eq!(solver_red_degenerate(&p), vec![6, 6]);
    // F = 0: α = ½ from the width-proportional split of the step robots, Φ = 1 + 4: both a
    // single rounding away.
    assert!(close(d.alpha[0], 0.5, 1e-15));
    assert!(close(d.cost, 5.0, 1e-15));
    assert_eq!(d.torques[0][4], 2.0);
}

fn solver_red_degenerate(p: &LoadProblem) -> Vec<usize> {
    ReducedProblem::new(p, &ReductionOptions::default())
        .unwrap()
        .degenerate
}

#[test]
fn single_robot_carries_everything() {
    let (f, robots) = symmetric_pair();
    let p = LoadProblem::from_wrench(f, vec![robots[0].clone()]).unwrap();
    let mut solver = LoadSolver::new();
    let d = solver.solve(&p).unwrap().optimal().unwrap();
    assert_eq!(d.alpha, vec![1.0]);
    assert!((d.reference_wrenches[0] - f).norm() == 0.0);
}

#[test]
fn robots_with_different_joint_counts() {
    // Robot 0: 3 joints acting on (fz, mx, my) only; robot 1: 6 direct joints.
    let mut j = DMatrix::zeros(6, 3);
    j[(2, 0)] = 1.0;
    j[(3, 1)] = 1.0;
    j[(4, 2)] = 1.0;
    let r0 = RobotTerms::unbounded(j, Vector3::new(0.0, D, 0.0), DVector::zeros(3));
    let r1 = direct_robot(Vector3::new(0.0, -D, 0.0));
    let f = Vector6::new(0.0, 0.0, W, 0.0, 0.0, 0.0);
    let p = LoadProblem::from_wrench(f, vec![r0, r1]).unwrap();
    let mut solver = LoadSolver::new();
    let d = solver.solve(&p).unwrap().optimal().unwrap();
    // Both see |V F| = W√(1 + D²) per unit share: symmetric again.
    // Symmetric again: one knapsack quotient, a few ulps; τ = −α D W likewise.
    assert!(close(d.alpha[0], 0.5, 1e-14));
    assert_eq!(d.torques[0].len(), 3);
    assert!(close(d.torques[0][1], -D * W / 2.0, 1e-14));
}

#[test]
fn infeasible_bias_outside_bounds_eq16() {
    let (f, mut robots) = symmetric_pair();
    robots[0].bias[0] = 5.0; // (V F)_0 = f_x = 0 for this F
    robots[0].tau_max[0] = 1.0;
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let mut solver = LoadSolver::new();
    let r = solver
        .solve(&p)
        .unwrap()
        .infeasibility()
        .cloned()
        .expect("infeasible");
    assert_eq!(
        r,
        Infeasibility::BiasOutsideBounds {
            robot: 0,
            joint: 0,
            bias: 5.0,
            tau_min: f64::NEG_INFINITY,
            tau_max: 1.0,
            violated: TorqueBound::Max
        }
    );
}

#[test]
fn infeasible_sums_and_empty_interval() {
    let mut solver = LoadSolver::new();
    // Σ α_max = 0.4 + 0.4 < 1.
    let (f, mut robots) = symmetric_pair();
    robots[0].tau_max[2] = 0.4 * W;
    robots[1].tau_max[2] = 0.4 * W;
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    match solver.solve(&p).unwrap().infeasibility().cloned() {
        Some(Infeasibility::SumMaxBelowOne {
            sum,
            margin,
            limits,
        }) => {
            // Sums of two bound quotients (a few ulps); a margin 1 − Σ loses the leading digit, hence
            // 1e-13.
            assert!(close(sum, 0.8, 1e-14) && close(margin, 0.2, 1e-13));
            // Each robot's α_max and the joint bound behind it, with its value.
            for l in &limits {
                // One quotient 0.4 W / W.
                assert!(close(l.alpha, 0.4, 1e-14));
                assert_eq!(
                    l.source,
                    AlphaBoundSource::Joint {
                        joint: 2,
                        bound: TorqueBound::Max,
                        limit: 0.4 * W
                    }
                );
            }
            assert_eq!(limits.len(), 2);
        }
        other => panic!("{other:?}"),
    }
    // Σ α_min = 0.6 + 0.6 > 1.
    let (f, mut robots) = symmetric_pair();
    robots[0].tau_min[2] = 0.6 * W;
    robots[1].tau_min[2] = 0.6 * W;
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    match solver.solve(&p).unwrap().infeasibility().cloned() {
        Some(Infeasibility::SumMinAboveOne {
            sum,
            margin,
            limits,
        }) => {
            // As for Σ α_max above.
            assert!(close(sum, 1.2, 1e-14) && close(margin, 0.2, 1e-13));
            let alpha: Vec<f64> = limits.iter().map(|l| l.alpha).collect();
            assert!(close(alpha[0], 0.6, 1e-14) && close(alpha[1], 0.6, 1e-14));
        }
        other => panic!("{other:?}"),
    }
    // Robot 1: lift ≥ 0.6 W (joint 2) but roll moment τ_3 = D W α ≤ 0.5 D W (joint 3).
    let (f, mut robots) = symmetric_pair();
    robots[1].tau_min[2] = 0.6 * W;
    robots[1].tau_max[3] = 0.5 * D * W;
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    match solver.solve(&p).unwrap().infeasibility().cloned() {
        Some(Infeasibility::EmptyInterval {
            robot,
            alpha_min,
            alpha_max,
            margin,
            lower,
            upper,
        }) => {
            assert_eq!(robot, 1);
            // Two bound quotients (0.6 W / W, 0.5 D W / D W).
            assert!(close(alpha_min, 0.6, 1e-14) && close(alpha_max, 0.5, 1e-14));
            assert_eq!(margin, alpha_min - alpha_max);
            assert_eq!(
                lower,
                AlphaBoundSource::Joint {
                    joint: 2,
                    bound: TorqueBound::Min,
                    limit: 0.6 * W
                }
            );
            assert_eq!(
                upper,
                AlphaBoundSource::Joint {
                    joint: 3,
                    bound: TorqueBound::Max,
                    limit: 0.5 * D * W
                }
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn validation_errors_name_robot_and_joint() {
    let (f, robots) = symmetric_pair();
    let with = |edit: &dyn Fn(&mut RobotTerms)| {
        let mut rs = robots.clone();
        edit(&mut rs[1]);
        LoadProblem::from_wrench(f, rs).unwrap_err()
    };
    assert_eq!(
        with(&|r| r.weights[3] = 0.0),
        SolverError::NonPositiveWeight {
            robot: 1,
            joint: 3,
            weight: 0.0
        }
    );
    assert_eq!(
        with(&|r| {
            r.tau_min[4] = 2.0;
            r.tau_max[4] = 1.0
        }),
        SolverError::BoundsReversed {
            robot: 1,
            joint: 4,
            tau_min: 2.0,
            tau_max: 1.0
        }
    );
    assert!(matches!(
        with(&|r| r.tau_min[2] = f64::INFINITY),
        SolverError::NonFinite {
            robot: 1,
            field: RobotField::TauMin,
            index: 2,
            ..
        }
    ));
    assert!(matches!(
        with(&|r| r.tau_max[2] = f64::NAN),
        SolverError::NonFinite {
            robot: 1,
            field: RobotField::TauMax,
            index: 2,
            ..
        }
    ));
    assert!(matches!(
        with(&|r| r.bias[5] = f64::INFINITY),
        SolverError::NonFinite {
            robot: 1,
            field: RobotField::Bias,
            index: 5,
            ..
        }
    ));
    assert!(matches!(
        with(&|r| r.jacobian[(4, 1)] = f64::NAN),
        SolverError::NonFinite {
            robot: 1,
            field: RobotField::Jacobian,
            index: 1,
            row: Some(4),
            ..
        }
    ));
    assert_eq!(
        with(&|r| r.bias = DVector::zeros(5)),
        SolverError::DimensionMismatch {
            robot: 1,
            field: RobotField::Bias,
            expected: 6,
            found: 5
        }
    );
    assert_eq!(
        with(&|r| r.jacobian = DMatrix::zeros(5, 6)),
        SolverError::JacobianRows { robot: 1, rows: 5 }
    );
    assert_eq!(
        LoadProblem::from_wrench(f, vec![]).unwrap_err(),
        SolverError::NoRobots
    );
    let mut p = LoadProblem::from_wrench(f, robots.clone()).unwrap();
    let mut bad = robots[0].clone();
    bad.weights[0] = -1.0;
    assert_eq!(
        p.set_robot(0, bad).unwrap_err(),
        SolverError::NonPositiveWeight {
            robot: 0,
            joint: 0,
            weight: -1.0
        }
    );
    assert!(p.set_robot(0, robots[0].clone()).is_ok());
    let g = Vector3::new(0.0, 0.0, -9.81);
    let obj = ObjectState::at_rest(-1.0, Matrix3::identity());
    assert_eq!(
        LoadProblem::new(obj, g, robots.clone()).unwrap_err(),
        SolverError::NegativeMass { mass: -1.0 }
    );
    let obj = ObjectState::at_rest(1.0, Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0)));
    assert!(matches!(
        LoadProblem::new(obj, g, robots.clone()).unwrap_err(),
        SolverError::InertiaNotPositiveDefinite { .. }
    ));
    let mut inertia = Matrix3::identity();
    inertia[(0, 2)] = 0.1;
    let obj = ObjectState::at_rest(1.0, inertia);
    assert!(matches!(
        LoadProblem::new(obj, g, robots.clone()).unwrap_err(),
        SolverError::InertiaNotSymmetric { row: 0, col: 2, .. }
    ));
    let obj = ObjectState::at_rest(1.0, Matrix3::identity());
    assert!(matches!(
        LoadProblem::new(obj, Vector3::new(0.0, f64::NAN, 0.0), robots).unwrap_err(),
        SolverError::NonFiniteObject {
            field: ObjectField::Gravity,
            index: 1,
            ..
        }
    ));
}

#[test]
fn eq16_degenerate_joints_agree_with_clarabel() {
    let settings = ClarabelSettings::default();
    // (V F)_0 = f_x = 0: joint 0 of robot 0 carries only its bias u_0.
    for (bias, tau_max, feasible) in [(5.0, 1.0, false), (0.5, 1.0, true)] {
        let (f, mut robots) = symmetric_pair();
        robots[0].bias[0] = bias;
        robots[0].tau_max[0] = tau_max;
        robots[1].tau_max[2] = 0.4 * W; // make robot 0 carry ≥ 0.6 W
        let p = LoadProblem::from_wrench(f, robots).unwrap();
        let mut solver = LoadSolver::new();
        let exact = solver
            .solve(&p)
            .unwrap()
            .optimal()
            .map(|d| (d.cost, d.alpha.clone()));
        assert_eq!(exact.is_some(), feasible);
        assert_eq!(solver.reduced().degenerate[0], 4); // R⁻¹F = (0, 0, W, −D W, 0, 0)
        let share = solve_share_qp_clarabel(&p, &settings).unwrap();
        assert_eq!(share.infeasible, !feasible);
        let mut alpha = vec![0.0; 2];
        let status = ClarabelReducedSolver::default()
            .solve_reduced(solver.reduced(), &mut alpha)
            .unwrap();
        assert_eq!(status == ReducedStatus::Infeasible, !feasible);
        if let Some((cost, a)) = exact {
            // Exact: α_0 at its bound 1 − 0.4 (one rounding); Clarabel's share QP: ~1e-9 relative in
            // cost (module docs), so 1e-8; the hand cost is a few roundings of W² terms.
            assert!(close(a[0], 0.6, 1e-14), "{a:?}");
            assert!(close(cost, share.cost, 1e-8), "{cost} vs {}", share.cost);
            // u_0 = 0.5 adds 0.5² to the Choi–Lee cost (the degenerate joint carries no load).
            let a0 = W * W * (1.0 + D * D);
            assert!(close(cost, a0 * (0.36 + 0.16) + 0.25, 1e-13));
        }
    }
}

#[test]
fn full_formulation_and_pseudo_inverse_on_the_symmetric_pair() {
    let settings = ClarabelSettings::default();
    let (f, robots) = symmetric_pair();
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    // Unbounded, u = 0: the optimum of eq. 9 minimises Σ ‖R_i⁻¹ h_i‖² s.t. h_1 + h_2 = F. With
    // internal forces allowed it is cheaper than the α-split: the two robots can trade moment
    // about x (an internal wrench) to cancel the r × f terms.
    let cmp = restriction_cost(&p, &settings).unwrap();
    let pinv = pseudo_inverse(&p);
    assert!(pinv.violations.is_empty());
    let full = cmp.full.as_ref().unwrap();
    // Clarabel's full optimum (tolerance 1e-10 of data scaled by W² ≈ 400 in the cost): ~1e-8
    // relative; 1e-7 for the full-formulation quantities below (costs, ratio, internal moments).
    assert!(close(full.cost, pinv.cost, 1e-7));
    // Hand solution: F_i = R_i⁻¹ h_i = [f_i; m_i − r_i × f_i]; by symmetry f_i = F_f / 2 and the
    // moments m_1 + m_2 = 0 with m_i = r_i × f_i make every grip moment zero:
    // Φ = 2 ‖(0, 0, W/2)‖² = W²/2.
    assert!(close(full.cost, W * W / 2.0, 1e-7), "{}", full.cost);
    let z = cmp.zero_internal_cost.unwrap();
    // Exact zero-internal optimum: a few roundings of W² terms.
    assert!(close(z, W * W * (1.0 + D * D) / 2.0, 1e-13));
    assert!(close(cmp.ratio.unwrap(), 1.0 + D * D, 1e-7));
    // Nothing to carry and no bias: both optima cost 0, and 0/0 is defined as 1 (the
    // restriction costs nothing) whatever rounding Clarabel's optimum carries.
    let (_, still) = symmetric_pair();
    let zero = LoadProblem::from_wrench(Vector6::zeros(), still).unwrap();
    let cmp0 = restriction_cost(&zero, &settings).unwrap();
    assert_eq!(cmp0.zero_internal_cost, Some(0.0));
    assert_eq!(cmp0.ratio, Some(1.0));
    // The internal wrench of the full optimum: ±(r_i × f_i) about x, i.e. (0,0,0, ±D W/2, 0, 0).
    let split = full.resultant_split();
    assert!(close(split.internal[0][3].abs(), D * W / 2.0, 1e-7));
    assert!(close(
        split.internal_norm,
        (2.0f64).sqrt() * D * W / 2.0,
        1e-7
    ));
    // The pseudo-inverse ignores bounds: it reports which ones it violates.
    let (f, mut robots) = symmetric_pair();
    for r in robots.iter_mut() {
        r.tau_max[2] = 0.55 * W;
    }
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let pinv = pseudo_inverse(&p);
    assert!(pinv.violations.is_empty()); // 0.5 W lift each is within 0.55 W
    let (f, mut robots) = symmetric_pair();
    robots[0].tau_max[2] = 0.3 * W;
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let pinv = pseudo_inverse(&p);
    assert_eq!(pinv.violations.len(), 1);
    assert_eq!((pinv.violations[0].robot, pinv.violations[0].joint), (0, 2));
    // Pseudo-inverse: an LU solve of the KKT system, residual checked to 1e-9 relative.
    assert!(close(pinv.violations[0].excess, 0.2 * W, 1e-9));
}

#[test]
fn every_method_by_name() {
    for m in LoadMethod::ALL {
        assert_eq!(LoadMethod::from_name(m.name()), Some(m));
    }
    assert_eq!(LoadMethod::from_name("simplex"), None);
    let (f, mut robots) = symmetric_pair();
    robots[0].tau_max[2] = 0.3 * W;
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let r: Vec<LoadDistribution> = LoadMethod::ALL
        .iter()
        .map(|&m| solve_with(&p, m).unwrap_or_else(|| panic!("{} infeasible", m.name())))
        .collect();
    assert!(r.iter().all(|x| x.wrench[2] == W));
    for (d, m) in r.iter().zip(LoadMethod::ALL) {
        assert_eq!(d.backend, m.name());
    }
    // exact: one quotient (a few ulps); clarabel-reduced: its tolerance 1e-10 gives ~1e-9
    // relative in shares and cost.
    assert!(close(r[0].alpha[0], 0.3, 1e-14) && close(r[1].alpha[0], 0.3, 1e-8));
    assert!(close(r[0].cost, r[1].cost, 1e-8));
    let internal_norm = |d: &LoadDistribution| d.resultant_split().internal_norm;
    // An α-split has no internal wrench: rounding of β_i = h_iᵀF/FᵀF times ‖F‖ ≈ 20
    // (exact), and Clarabel's α in h_i = α_i F (clarabel-reduced).
    assert!(internal_norm(&r[0]) <= 1e-12 && internal_norm(&r[1]) <= 1e-9);
    assert!(r[2].cost <= r[0].cost);
    // Clarabel respects a bound to its feasibility tolerance in scaled data (1e-7 N here).
    assert!(r[2].torques[0][2] <= 0.3 * W + 1e-7);
    assert!(internal_norm(&r[2]) > 1.0); // the full optimum uses internal moments
    // The unbounded pseudo-inverse is a lower bound of the full optimum, up to Clarabel's cost
    // accuracy (~1e-9 relative of Φ ≈ 500).
    assert!(r[3].cost <= r[2].cost + 1e-7 && r[3].violations.len() == 1);
    assert_eq!(r[0].torques.len(), 2);
    let g0 = r[0].grip_wrenches[0];
    // F_0 = α R_0⁻¹ F, one product per entry of O(W) numbers.
    assert!((g0 - Vector6::new(0.0, 0.0, 0.3 * W, -0.3 * D * W, 0.0, 0.0)).norm() < 1e-12);
    // Infeasible: exact and clarabel-reduced say so with the reduction's reason; the full
    // formulation may still be feasible (it has no 0 ≤ α ≤ 1 and allows internal wrenches).
    let (f, mut robots) = symmetric_pair();
    robots[0].tau_max[2] = 0.4 * W;
    robots[1].tau_max[2] = 0.4 * W;
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    for m in [LoadMethod::Exact, LoadMethod::ClarabelReduced] {
        let mut solver = LoadSolver::with_method(m, &SolverSettings::default());
        let reason = solver.solve(&p).unwrap().infeasibility().cloned();
        assert!(
            matches!(reason, Some(Infeasibility::SumMaxBelowOne { .. })),
            "{}: {reason:?}",
            m.name()
        );
        // Clarabel confirmed the reduction's verdict on its own.
        assert_eq!(
            solver.iterations().is_some(),
            m == LoadMethod::ClarabelReduced
        );
    }
    // Lift 0.4 W + 0.4 W < W: no distribution at all can hold the object.
    let mut full = LoadSolver::with_method(LoadMethod::ClarabelFull, &SolverSettings::default());
    assert_eq!(
        full.solve(&p).unwrap().infeasibility(),
        Some(&Infeasibility::NoDistribution {
            backend: "clarabel-full"
        })
    );
}

#[test]
fn overflow_in_the_reduction_is_a_typed_error() {
    let (f, mut robots) = symmetric_pair();
    robots[1].weights[0] = 1e300;
    robots[1].bias[0] = 1e10; // c_1 = 1e300 · 1e20 overflows
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let err = LoadSolver::new().solve(&p).unwrap_err();
    assert_eq!(
        err,
        SolverError::NonFiniteResult {
            robot: Some(1),
            quantity: "c_i (eq. 12)",
            value: f64::INFINITY
        }
    );
}

#[test]
fn reused_solver_handles_shape_changes() {
    // Problems of different robot counts and joint counts through one workspace give the same
    // answers as fresh solvers.
    let (f, robots) = symmetric_pair();
    let mut three = robots.clone();
    let mut j = DMatrix::zeros(6, 3);
    j[(2, 0)] = 1.0;
    j[(3, 1)] = 1.0;
    j[(4, 2)] = 1.0;
    three.push(RobotTerms::unbounded(
        j,
        Vector3::new(D, 0.0, 0.0),
        DVector::zeros(3),
    ));
    let problems = [
        LoadProblem::from_wrench(f, three.clone()).unwrap(),
        LoadProblem::from_wrench(f, robots.clone()).unwrap(),
        LoadProblem::from_wrench(f, vec![three[2].clone(), robots[0].clone()]).unwrap(),
        LoadProblem::from_wrench(f, three).unwrap(),
    ];
    let mut reused = LoadSolver::new();
    for p in &problems {
        let a = reused.solve(p).unwrap().optimal().unwrap().clone();
        let b = LoadSolver::new()
            .solve(p)
            .unwrap()
            .optimal()
            .unwrap()
            .clone();
        assert_eq!(a, b);
        assert_eq!(a.torques.len(), p.num_robots());
        for (t, r) in a.torques.iter().zip(p.robots()) {
            assert_eq!(t.len(), r.dof());
        }
    }
}

#[test]
fn knapsack_mismatched_lengths_return_none_without_panic() {
    // Release builds used to index out of bounds (the lengths were only debug-asserted).
    let mut ws = KnapsackWorkspace::default();
    let two = [1.0, 1.0];
    let zero2 = [0.0, 0.0];
    let one = [1.0];
    let three = [1.0, 1.0, 1.0];
    for (a, b, lo, hi, n_alpha) in [
        (&two[..], &one[..], &zero2[..], &two[..], 2), // b short
        (&two[..], &zero2[..], &one[..], &two[..], 2), // lo short
        (&two[..], &zero2[..], &zero2[..], &three[..], 2), // hi long
        (&two[..], &zero2[..], &zero2[..], &two[..], 1), // alpha short
        (&two[..], &zero2[..], &zero2[..], &two[..], 3), // alpha long
        (&one[..], &zero2[..], &zero2[..], &two[..], 2), // a short
    ] {
        let mut alpha = vec![7.0; n_alpha];
        let r = solve_quadratic_knapsack(a, b, lo, hi, &mut ws, &mut alpha);
        assert_eq!(
            r,
            None,
            "lengths {} {} {} {} {n_alpha}",
            a.len(),
            b.len(),
            lo.len(),
            hi.len()
        );
        assert!(alpha.iter().all(|&x| x == 7.0), "alpha written: {alpha:?}");
    }
    // The same workspace still solves a well-formed problem afterwards (α = ½, ½, λ = 1).
    let mut alpha = [0.0; 2];
    let lam = solve_quadratic_knapsack(&two, &zero2, &zero2, &two, &mut ws, &mut alpha);
    assert_eq!(lam, Some(1.0));
    assert_eq!(alpha, [0.5, 0.5]);
}

#[test]
fn zero_wrench_full_and_pinv_report_no_shares() {
    // F = 0 with a bias on robot 0: there is no load to share, so β_i = h_iᵀF/FᵀF is undefined.
    let (_, mut robots) = symmetric_pair();
    robots[0].bias = DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0, 2.0, 0.0]);
    let p = LoadProblem::from_wrench(Vector6::zeros(), robots.clone()).unwrap();
    for method in [LoadMethod::ClarabelFull, LoadMethod::PseudoInverse] {
        let r = solve_with(&p, method).unwrap_or_else(|| panic!("{}", method.name()));
        assert!(r.alpha.is_empty(), "{}: {:?}", method.name(), r.alpha);
        assert_eq!(r.torques.len(), 2);
        // With no share along F, all of h_i is internal: e_i = h_i, and Σ h_i = F = 0.
        assert_eq!(
            r.resultant_split().internal,
            r.reference_wrenches,
            "{}",
            method.name()
        );
        let sum: f64 = (0..6)
            .map(|k| (r.reference_wrenches[0][k] + r.reference_wrenches[1][k]).abs())
            .sum();
        // F = 0, so Σ h_i = 0 to the methods' balance accuracy: the pseudo-inverse's KKT residual
        // (1e-9 relative), Clarabel's feasibility tolerance in its scaling (bias torques ~2 N·m).
        assert!(sum < 1e-6, "{}: Σ h_i = {sum}", method.name());
    }
    // The zero-internal-force methods keep their α (it weights only the bias terms, eq. 12).
    let r = solve_with(&p, LoadMethod::Exact).unwrap();
    assert!(r.alpha.len() == 2);
    // Σα = 1 to the residual pass (a few ulps).
    assert!(close(r.alpha.iter().sum::<f64>(), 1.0, 1e-14));
    // Control: with F ≠ 0 the full/pinv methods do report shares along F, summing to 1.
    let (f, _) = symmetric_pair();
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    for method in [LoadMethod::ClarabelFull, LoadMethod::PseudoInverse] {
        let r = solve_with(&p, method).unwrap();
        assert_eq!(r.alpha.len(), 2, "{}", method.name());
        assert!(
            // Σβ_i = (Σh_i)ᵀF/FᵀF = 1 to the balance accuracy of Clarabel and the pseudo-inverse
            // (as above).
            close(r.alpha.iter().sum::<f64>(), 1.0, 1e-6),
            "{:?}",
            r.alpha
        );
    }
}

#[test]
fn split_along_tiny_resultant_does_not_underflow() {
    // FᵀF = 1e-340 underflows to 0, but F ≠ 0: the split must still be 0.3 / 0.7.
    let f = Vector6::new(0.0, 0.0, 1e-170, 0.0, 0.0, 0.0);
    let h = [f * 0.3, f * 0.7];
    let s = split_along_resultant(&h, &f);
    assert!(
        // β from the scaled F (F/max|F|): a few roundings of O(1) numbers, no underflow.
        close(s.shares[0], 0.3, 1e-15) && close(s.shares[1], 0.7, 1e-15),
        "{:?}",
        s.shares
    );
    // e_i ~ ε · ‖h_i‖ ≈ 1e-16 · 1e-170.
    assert!(s.internal_norm <= 1e-185, "{}", s.internal_norm);
    // F = 0 exactly: shares stay 0 (documented), e_i = h_i.
    let h = [Vector6::repeat(1.0), Vector6::repeat(-1.0)];
    let s = split_along_resultant(&h, &Vector6::zeros());
    assert_eq!(s.shares, vec![0.0, 0.0]);
    assert_eq!(s.internal, h.to_vec());
}

#[test]
fn split_counts_a_negative_share_as_internal() {
    // h_1 = 2F, h_2 = −F: both parallel to F and summing to F, but robot 2 pushes against the
    // load and robot 1 carries twice of it: F of robot 1's wrench is cancelled by robot 2's,
    // the internal force of Choi–Lee eq. 10–11 (α_i ≥ 0). All of h_2 is internal, none of h_1.
    let f = Vector6::new(1.0, -2.0, 9.0, 0.3, 0.0, -0.5);
    let s = split_along_resultant(&[f * 2.0, -f], &f);
    // 1e-15: β_i = h_iᵀF/FᵀF, a few roundings of O(1) numbers.
    assert!(close(s.shares[0], 2.0, 1e-15) && close(s.shares[1], -1.0, 1e-15));
    assert!(
        // h_1 − β_1 F with β_1 = 2 up to a few ulps: ~1e-15 of ‖F‖.
        s.internal[0].norm() <= 1e-14 * f.norm(),
        "{}",
        s.internal[0]
    );
    assert_eq!(s.internal[1], -f);
    assert_eq!(s.largest_internal, f.norm());
    // The internal-force report's Choi–Lee measure is the same one (grip wrenches at r = 0).
    let rep = internal_force_report(&[Vector3::zeros(); 2], &[f * 2.0, -f], None).unwrap();
    assert_eq!(rep.choi_lee_residual, f.norm());
}

#[test]
fn clarabel_oracle_decides_for_itself_at_the_boundary() {
    // Robot 1 may lift at most −1e-20 W: its interval [0, −1e-20] is empty (eq. 17) by far less
    // than Clarabel's tolerance, and Clarabel solves the reduced QP with α_1 ≈ 0. The exact
    // method says infeasible; clarabel-reduced, an independent oracle, gives its own verdict,
    // with the reduction's reason kept beside it.
    let (f, mut robots) = symmetric_pair();
    robots[1].tau_max[2] = -1e-20 * W;
    let p = LoadProblem::from_wrench(f, robots).unwrap();
    let reason = LoadSolver::new()
        .solve(&p)
        .unwrap()
        .infeasibility()
        .cloned();
    assert!(
        matches!(reason, Some(Infeasibility::EmptyInterval { robot: 1, .. })),
        "{reason:?}"
    );
    let mut clarabel =
        LoadSolver::with_method(LoadMethod::ClarabelReduced, &SolverSettings::default());
    let d = clarabel.solve(&p).unwrap().optimal().cloned();
    let d = d.expect("Clarabel solves within its tolerance");
    // Clarabel's tolerance 1e-10 in share units: ~1e-9 in α.
    assert!(
        close(d.alpha[0], 1.0, 1e-8) && d.alpha[1].abs() < 1e-8,
        "{:?}",
        d.alpha
    );
    assert_eq!(clarabel.reduced().infeasibility, reason);
}
