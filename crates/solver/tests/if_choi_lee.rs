//! The internal-force report attached to real Choi–Lee solutions (the exact load-distribution
//! solver of this crate): the resultant is F, Choi–Lee's parallelism residual is zero, the
//! Euclidean internal part equals an independent least-squares oracle (and is non-zero for
//! unequal offsets), and the stiffness-weighted part vanishes for K_i = α_i R_i⁻¹ R_i⁻ᵀ.

use loadshare_solver::{
    LoadProblem, LoadSolver, RobotTerms, internal_force_report, wrench_transfer_inverse,
};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// ker G basis for rigid grasps built from R_i⁻¹ (F_1 = R_1⁻¹e_k, F_i = −R_i⁻¹e_k), and the
/// Euclidean projection x ↦ N (NᵀN)⁻¹ Nᵀ x.
fn euclidean_oracle(offsets: &[Vector3<f64>], x: &DVector<f64>) -> DVector<f64> {
    let l = offsets.len();
    let mut n = DMatrix::zeros(6 * l, 6 * (l - 1));
    let r1 = wrench_transfer_inverse(&offsets[0]);
    for (i, r) in offsets.iter().enumerate().skip(1) {
        let ri = wrench_transfer_inverse(r);
        for k in 0..6 {
            let c = 6 * (i - 1) + k;
            n.view_mut((0, c), (6, 1)).copy_from(&r1.column(k));
            n.view_mut((6 * i, c), (6, 1)).copy_from(&(-ri.column(k)));
        }
    }
    let ntn = n.transpose() * &n;
    &n * ntn.cholesky().unwrap().solve(&(n.transpose() * x))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn report_on_choi_lee_solutions(seed in any::<u64>(), l in 2usize..5) {
        let mut rng = StdRng::seed_from_u64(seed);
        let robots: Vec<RobotTerms> = (0..l)
            .map(|_| {
                let n = rng.random_range(6..8);
                let j = DMatrix::from_fn(6, n, |_, _| rng.random_range(-1.0..1.0));
                let r = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                let u = DVector::from_fn(n, |_, _| rng.random_range(-5.0..5.0));
                RobotTerms::unbounded(j, r, u)
            })
            .collect();
        let offsets: Vec<_> = robots.iter().map(|r| r.offset).collect();
        let f = Vector6::from_fn(|_, _| rng.random_range(-20.0..20.0));
        let problem = LoadProblem::from_wrench(f, robots).unwrap();
        let mut solver = LoadSolver::new();
        let outcome = solver.solve(&problem).unwrap();
        let dist = outcome.optimal().expect("unbounded problem is feasible");
        let rep = internal_force_report(&offsets, &dist.grip_wrenches, None).unwrap();
        // F ∈ [−20, 20]⁶ N, offsets ≤ √3 m: the resultant Σ R_i F_i and the parallelism residual are
        // sums of a few O(‖F‖) products of exact α-splits; rounding is ~1e-15 ‖F‖, 1e-9 relative is loose.
        prop_assert!((rep.resultant - f).norm() < 1e-9 * (1.0 + f.norm()));
        prop_assert!(rep.choi_lee_residual < 1e-9 * (1.0 + f.norm()));
        let x = DVector::from_iterator(6 * l, dist.grip_wrenches.iter().flat_map(|w| w.iter().cloned()));
        let oracle = euclidean_oracle(&offsets, &x);
        let got = DVector::from_iterator(6 * l, rep.euclidean.per_contact.iter().flat_map(|w| w.iter().cloned()));
        // Oracle: normal equations NᵀN (condition ≤ ~1e4 for these offsets, so ~1e-12 relative)
        // against the Jacobi-SVD projector (~1e-15): 1e-9 leaves three orders of margin.
        prop_assert!((&got - &oracle).norm() < 1e-9 * (1.0 + oracle.norm()));
        prop_assert!((rep.euclidean.norm - oracle.norm()).abs() < 1e-9 * (1.0 + oracle.norm()));
        // Stiffness chosen from the solution's own shares: zero internal part when all α_i > 0.
        // K_i = α_i R_i⁻¹ R_i⁻ᵀ must be safely positive definite: skip shares below 1e-6.
        if dist.alpha.iter().all(|&a| a > 1e-6) {
            let mut k = DMatrix::zeros(6 * l, 6 * l);
            for (i, (r, a)) in offsets.iter().zip(&dist.alpha).enumerate() {
                let ri = wrench_transfer_inverse(r);
                k.view_mut((6 * i, 6 * i), (6, 6)).copy_from(&(ri * ri.transpose() * *a));
            }
            let rep_k = internal_force_report(&offsets, &dist.grip_wrenches, Some(&k)).unwrap();
            let sw = rep_k.stiffness_weighted.unwrap();
            // G K Gᵀ is factored with K scaled by α_i ≥ 1e-6 (condition up to ~1e8 ε-relative error
            // ~1e-8 of ‖F‖), hence 1e-8 here rather than 1e-9.
            prop_assert!(sw.norm < 1e-8 * (1.0 + f.norm()), "{}", sw.norm);
        }
    }
}

/// Two robots holding a bar at ±(a, 0, 0) with identical arms: the optimal split is equal by
/// symmetry, and the Euclidean internal part is the pair of opposite grip moments ∓(0, a w/2, 0)
/// derived in tests/internal_forces.rs (hand_example_bar_equal_split).
#[test]
fn symmetric_bar_solution() {
    let (a, w) = (0.4, 30.0);
    let j = DMatrix::<f64>::identity(6, 6);
    let robots = vec![
        RobotTerms::unbounded(j.clone(), Vector3::new(-a, 0.0, 0.0), DVector::zeros(6)),
        RobotTerms::unbounded(j, Vector3::new(a, 0.0, 0.0), DVector::zeros(6)),
    ];
    let offsets: Vec<_> = robots.iter().map(|r| r.offset).collect();
    let f = Vector6::new(0.0, 0.0, w, 0.0, 0.0, 0.0);
    let problem = LoadProblem::from_wrench(f, robots).unwrap();
    let mut solver = LoadSolver::new();
    let dist = solver.solve(&problem).unwrap().optimal().unwrap().clone();
    assert!(
        // ½ by symmetry; the exact solver returns it to a few ulps, 1e-9 is loose.
        (dist.alpha[0] - 0.5).abs() < 1e-9,
        "alpha = {:?}",
        dist.alpha
    );
    let rep = internal_force_report(&offsets, &dist.grip_wrenches, None).unwrap();
    let e = &rep.euclidean.per_contact;
    // Grip wrenches ≤ 15 N, 6 N·m through the Jacobi-SVD projector (~1e-15 relative): 1e-9
    // absolute is ample.
    assert!((e[0] - Vector6::new(0.0, 0.0, 0.0, 0.0, -a * w / 2.0, 0.0)).norm() < 1e-9);
    assert!((e[1] - Vector6::new(0.0, 0.0, 0.0, 0.0, a * w / 2.0, 0.0)).norm() < 1e-9);
}
