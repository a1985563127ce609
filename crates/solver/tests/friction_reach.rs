//! Mercorelli's Theorem 1 check of the friction distribution's squeeze (issue #16): whether the
//! internal part lies in the reachable internal-force subspace `im((I − G⁺G) J)` (K = I).
//! The expected residuals are derived here from the geometry, not read back from the solver.

use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};

const G: f64 = 9.81;
const W: f64 = 0.15;

fn pad(side: f64) -> PadContact {
    PadContact::from_normal(
        Vector3::new(-side, 0.0, 0.0),
        Vector3::z(),
        [0.04, 0.03],
        0.5,
        0.1,
        1.0,
    )
    .unwrap()
}

/// A robot at x = side · W whose Jacobian is `jacobian` (τ = Jᵀ F_i), unbounded, no bias.
fn robot(side: f64, jacobian: DMatrix<f64>) -> RobotTerms {
    let n = jacobian.ncols();
    RobotTerms::unbounded(
        jacobian,
        Vector3::new(side * W, 0.0, 0.0),
        DVector::zeros(n),
    )
}

/// J = I (6 joints): every pad wrench component is a joint torque.
fn full() -> DMatrix<f64> {
    DMatrix::identity(6, 6)
}

/// 5 joints, none of which sees the pad's world x force (row 0 of J is zero): the push along
/// the pads' normals (±x) is carried by the structure, no torque produces it.
fn no_x() -> DMatrix<f64> {
    let mut j = DMatrix::zeros(6, 5);
    for r in 1..6 {
        j[(r, r - 1)] = 1.0;
    }
    j
}

fn problem(j0: DMatrix<f64>, j1: DMatrix<f64>) -> FrictionProblem {
    let mut object = ObjectState::at_rest(2.0, Matrix3::from_diagonal_element(0.1));
    object.acceleration = Vector3::zeros();
    FrictionProblem::new(
        object,
        Vector3::new(0.0, 0.0, -G),
        vec![robot(1.0, j0), robot(-1.0, j1)],
        vec![pad(1.0), pad(-1.0)],
    )
    .unwrap()
}

#[test]
fn squeeze_between_opposite_pads_is_reachable() {
    // Full-rank J_i: im J = ℝ¹², so R_ii = ker G and the residual is exactly 0 (fast path).
    let p = problem(full(), full());
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    let d = solver.solve(&p).unwrap().optimal().unwrap().clone();
    let r = d.squeeze_reachability;
    assert!(d.pads[0].internal_normal_force > 10.0, "a real squeeze");
    assert_eq!(r.verdict, Reachability::Reachable);
    assert_eq!(r.residual, 0.0);
    assert_eq!(r.unreachable_dim, 0);
    assert_eq!(r.tolerance, REACHABILITY_TOL);
    assert!((r.internal_norm - d.internal_norm).abs() <= 1e-12 * d.internal_norm);
}

#[test]
fn squeeze_against_a_passive_stop_is_reachable() {
    // Robot 0 cannot push along x (rank-deficient J_0, general path), robot 1 can: it pushes
    // the object into robot 0's structure, so the squeeze is still reachable (im J + im Gᵀ
    // holds (e_x, e_x) from Gᵀ and (0, e_x) from J_1, hence (e_x, 0)): ker Jᵀ ∩ ker G = 0.
    let p = problem(no_x(), full());
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    let d = solver.solve(&p).unwrap().optimal().unwrap().clone();
    let r = d.squeeze_reachability;
    assert_eq!(r.unreachable_dim, 0);
    assert_eq!(r.verdict, Reachability::Reachable);
    // Relative residual ≤ 1e-9: the span's basis is exact to ~1e-12, the residual is rounding.
    assert!(r.relative_residual <= 1e-9, "{r:?}");
}

#[test]
fn structural_squeeze_is_not_reachable() {
    // Neither robot's torques see the x force: ker Jᵀ = span{e_x at pad 0, e_x at pad 1} and its
    // intersection with ker G is the pure squeeze d = (e_x, −e_x)/√2 (forces along the line of
    // the offsets, no moment). The cost does not see the squeeze, which only the cones bound
    // from below. A squeeze of n (N, pad 0 pushes along −x, pad 1 along +x) has the component
    // d·s = −√2 n outside R_ii, so the residual is √2 n.
    let p = problem(no_x(), no_x());
    let n = 30.0;
    let s = [
        Vector6::new(-n, 0.0, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(n, 0.0, 0.0, 0.0, 0.0, 0.0),
    ];
    let r = squeeze_reachability(&p, &s);
    assert_eq!(r.unreachable_dim, 1);
    assert_eq!(r.verdict, Reachability::NotReachable);
    assert!((r.residual - 2f64.sqrt() * n).abs() <= 1e-9 * n, "{r:?}");
    assert!((r.relative_residual - 1.0).abs() <= 1e-9);
    // A tangential internal pair (opposite vertical forces ±5 N, each pad's moment m_y = 5 W
    // cancelling r_i × f_i, so it is in ker G) is reachable: the z and m_y rows of J see it.
    let t = [
        Vector6::new(0.0, 0.0, 5.0, 0.0, 5.0 * W, 0.0),
        Vector6::new(0.0, 0.0, -5.0, 0.0, 5.0 * W, 0.0),
    ];
    let rt = squeeze_reachability(&p, &t);
    assert_eq!(rt.verdict, Reachability::Reachable, "{rt:?}");
    // And the solver reports the same on its own optimum: it must squeeze (the hold needs a
    // normal force ≥ m g / (2 μ')), and all of that squeeze is structural.
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    let d = solver.solve(&p).unwrap().optimal().unwrap().clone();
    let r = d.squeeze_reachability;
    let sq = d.pads[0].internal_normal_force;
    assert!(
        sq >= 2.0 * G / (2.0 * 0.5 / 1.1) * (1.0 - 1e-6),
        "squeeze {sq}"
    );
    assert_eq!(r.verdict, Reachability::NotReachable);
    assert_eq!(r.unreachable_dim, 1);
    // The x components of the two pads' internal forces are −n_0 and +n_1 (n_0 = n_1 by the
    // x-balance): residual |−n_0 − n_1| / √2.
    let expect = (d.pads[0].internal_wrench[0] - d.pads[1].internal_wrench[0]).abs() / 2f64.sqrt();
    assert!(
        (r.residual - expect).abs() <= 1e-9 * expect,
        "{r:?} vs {expect}"
    );
}
