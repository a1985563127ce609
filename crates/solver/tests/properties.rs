//! Property tests of the Choi–Lee load distribution against independent oracles: Clarabel on the
//! reduced QP (eq. 18), Clarabel on the un-reduced share problem (eq. 13), Clarabel on the full
//! formulation (eq. 9), exhaustive active-set enumeration, and the KKT conditions.

mod ld_common;

use ld_common::*;
use loadshare_solver::*;
use proptest::prelude::*;

/// 256 cases from a fixed seed, so CI runs are reproducible (set `PROPTEST_RNG_SEED` to explore).
fn config() -> ProptestConfig {
    let seed = std::env::var("PROPTEST_RNG_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x10AD_5EED);
    ProptestConfig {
        cases: 256,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..ProptestConfig::default()
    }
}

/// Torque bounds hold up to rounding of τ = α V F + u.
fn torques_within_bounds(
    p: &LoadProblem,
    torques: &[nalgebra::DVector<f64>],
    tol: f64,
) -> Result<(), String> {
    for (i, (r, t)) in p.robots().iter().zip(torques).enumerate() {
        for j in 0..r.dof() {
            let slack = tol * (1.0 + t[j].abs() + r.bias[j].abs());
            if t[j] > r.tau_max[j] + slack || t[j] < r.tau_min[j] - slack {
                return Err(format!(
                    "robot {i} joint {j}: tau {} outside [{}, {}]",
                    t[j], r.tau_min[j], r.tau_max[j]
                ));
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    /// Every exact solution satisfies Σα = 1, the α bounds, the torque bounds, the KKT conditions
    /// with the returned λ, and its torque-level cost equals the reduced cost (eq. 8 = eq. 12).
    #[test]
    fn exact_solutions_are_feasible_and_satisfy_kkt(seed in any::<u64>(), l in 1usize..=6) {
        let p = random_problem(seed, l);
        let mut solver = LoadSolver::new();
        let outcome = solver.solve(&p).unwrap();
        if let LoadOutcome::Optimal(d) = outcome {
            let d = d.clone();
            let r = solver.reduced();
            // Σα = 1 to the solver's residual pass (a few ulps for l ≤ 6; eq. 18's own tolerance is
            // 4 l ε ≈ 5e-15).
            prop_assert!((d.alpha.iter().sum::<f64>() - 1.0).abs() <= 1e-12);
            for i in 0..l {
                prop_assert!(d.alpha[i] >= r.alpha_min[i] && d.alpha[i] <= r.alpha_max[i]);
                prop_assert!(d.alpha[i] >= 0.0 && d.alpha[i] <= 1.0);
                // h_i = α_i F is one product per component: 1 ulp of ‖F‖ (≤ 35 N here).
                prop_assert!((d.reference_wrenches[i] - p.wrench() * d.alpha[i]).norm() <= 1e-12 * (1.0 + p.wrench().norm()));
                let h = grip_to_reference(&p.robots()[i].offset, &d.grip_wrenches[i]);
                // R_i (α R_i⁻¹ F) = α F: two closed-form cross products with offsets ≤ 0.9 m, rounding
                // ~1e-15 relative; 1e-10 is loose.
                prop_assert!((h - d.reference_wrenches[i]).norm() <= 1e-10 * (1.0 + h.norm()));
            }
            // τ = α V F + u exactly at a bound when that bound is active: one rounding of α (eq. 14's
            // quotient) times |V F| ≤ ~20, relative to |τ| + |u|.
            torques_within_bounds(&p, &d.torques, 1e-9).map_err(TestCaseError::fail)?;
            let kkt = kkt_violation(&r.a, &r.b, &r.alpha_min, &r.alpha_max, &d.alpha, d.multiplier.unwrap());
            prop_assert!(kkt.is_none(), "{:?}", kkt);
            // eq. 8 from the torques vs eq. 12 from (a, b, c): the same quantity summed two ways; the
            // expanded form loses ~cond digits when a α² + b α + c cancels, 1e-10 covers it.
            prop_assert!(rel_close(d.cost, r.cost(&d.alpha), 1e-10), "{} vs {}", d.cost, r.cost(&d.alpha));
        }
    }

    /// The exact solver and Clarabel agree on the reduced QP (eq. 18) and on the share problem
    /// written before the reduction (eq. 13): same verdict, same cost to 1e-8 relative.
    #[test]
    fn exact_matches_clarabel(seed in any::<u64>(), l in 1usize..=5) {
        let p = random_problem(seed, l);
        let mut solver = LoadSolver::new();
        let exact = solver.solve(&p).unwrap().optimal().map(|d| d.cost);
        let reduced = solver.reduced().clone();
        let mut alpha = vec![0.0; l];
        let mut clarabel = ClarabelReducedSolver::default();
        let status = clarabel.solve_reduced(&reduced, &mut alpha).unwrap();
        let share = solve_share_qp_clarabel(&p, &ClarabelSettings::default()).unwrap();
        match exact {
            Some(cost) => {
                prop_assert!(matches!(status, ReducedStatus::Optimal { .. }), "clarabel: {:?}", status);
                let cc = reduced.cost(&alpha);
                // Clarabel stops at gap/feasibility tolerance 1e-10 (ClarabelSettings::default); the cost
                // inherits ~1e-9 relative: 1e-8 (the module doc's figure).
                prop_assert!(rel_close(cost, cc, 1e-8), "exact {} clarabel {}", cost, cc);
                prop_assert!(!share.infeasible);
                prop_assert!(rel_close(cost, share.cost, 1e-8), "exact {} share-qp {}", cost, share.cost);
            }
            None => {
                prop_assert_eq!(status, ReducedStatus::Infeasible);
                prop_assert!(share.infeasible, "share QP solved an instance the reduction calls infeasible: {:?}", solver.reduced().infeasibility);
            }
        }
    }

    /// The zero-internal-force optimum never beats the full formulation (eq. 9), whose optimum in
    /// turn never beats the unbounded pseudo-inverse; every full optimum balances F and respects
    /// the bounds; eq. 9 infeasible implies eq. 18 infeasible.
    #[test]
    fn exact_never_beats_full_formulation(seed in any::<u64>(), l in 2usize..=3) {
        let p = random_problem(seed, l);
        let cmp = restriction_cost(&p, &ClarabelSettings::default()).unwrap();
        let pinv = solve_with(&p, LoadMethod::PseudoInverse).expect("the pseudo-inverse always solves");
        // The pseudo-inverse checks its KKT residual to 1e-9 relative before returning (module
        // pseudo_inverse), so Σ h_i = F to that order.
        prop_assert!(balance_residual(&p, &pinv) <= 1e-9 * (1.0 + p.wrench().norm()));
        match (&cmp.full, cmp.zero_internal_cost) {
            (Some(full), z) => {
                let total = full.reference_wrenches.iter().fold(nalgebra::Vector6::zeros(), |s, h| s + h);
                // Clarabel enforces Σ h_i = F to its feasibility tolerance (1e-10) in its own scaling
                // of the data; 1e-7 relative to ‖F‖ allows for that scaling.
                prop_assert!((total - p.wrench()).norm() <= 1e-7 * (1.0 + p.wrench().norm()));
                torques_within_bounds(&p, &full.torques, 1e-7).map_err(TestCaseError::fail)?;
                prop_assert!(((full.resultant_split().shares.iter().sum::<f64>() - 1.0).abs() <= 1e-6) || p.wrench().norm() == 0.0);
                // Costs: Clarabel's optimum within ~1e-9 relative of the true one (gap 1e-10), so the
                // orderings hold to 1e-8 relative; pinv = full (no violated bound) to 1e-7 (two independent
                // solves, one of them Clarabel's).
                if let Some(z) = z {
                    prop_assert!(z >= full.cost - 1e-8 * z.max(1.0), "exact {} < full {}", z, full.cost);
                }
                prop_assert!(pinv.cost <= full.cost + 1e-8 * full.cost.max(1.0));
                if pinv.violations.is_empty() {
                    prop_assert!(rel_close(pinv.cost, full.cost, 1e-7));
                }
            }
            (None, z) => prop_assert!(z.is_none(), "full infeasible but exact feasible"),
        }
    }

    /// The two-robot closed form (eq. 19–23) equals the general solver: same verdict, same α
    /// (unique when a_1 + a_2 > 0), same cost — on random problems and on raw knapsack data with
    /// linear robots (a_i = 0).
    #[test]
    fn closed_form_equals_general_solver(seed in any::<u64>()) {
        let p = random_problem(seed, 2);
        let mut exact = LoadSolver::new();
        let e = exact.solve(&p).unwrap().optimal().cloned();
        let mut cf = LoadSolver::with_backend(TwoRobotClosedForm);
        let c = cf.solve(&p).unwrap().optimal().cloned();
        prop_assert_eq!(e.is_some(), c.is_some());
        if let (Some(e), Some(c)) = (e, c) {
            // Closed form (eq. 23) and knapsack compute the same clamped quotient in a different order:
            // a few ulps of O(1) shares, 1e-12 leaves margin; costs likewise.
            prop_assert!((e.alpha[0] - c.alpha[0]).abs() <= 1e-12, "{:?} vs {:?}", e.alpha, c.alpha);
            prop_assert!(rel_close(e.cost, c.cost, 1e-12));
        }
        let [a, b, lo, hi] = random_knapsack(seed, 2, 0.3);
        let mut bp = KnapsackWorkspace::default();
        let mut x = [0.0; 2];
        let lam = solve_quadratic_knapsack(&a, &b, &lo, &hi, &mut bp, &mut x);
        let cfs = two_robot_closed_form([a[0], a[1]], [b[0], b[1]], [lo[0], lo[1]], [hi[0], hi[1]]);
        prop_assert_eq!(lam.is_some(), cfs.is_some());
        if let (Some(lam), Some(s)) = (lam, cfs) {
            let cost = |y: &[f64]| (0..2).map(|i| (a[i] * y[i] + b[i]) * y[i]).sum::<f64>();
            // Same optimum by two exact algorithms (rounding only, as above).
            prop_assert!(rel_close(cost(&x), cost(&s.alpha), 1e-12), "{:?} vs {:?}", x, s.alpha);
            if a[0] + a[1] > 0.0 {
                prop_assert!((x[0] - s.alpha[0]).abs() <= 1e-12);
            }
            prop_assert!(kkt_violation(&a, &b, &lo, &hi, &x, lam).is_none());
            prop_assert!(kkt_violation(&a, &b, &lo, &hi, &s.alpha, s.multiplier).is_none(), "{:?}", kkt_violation(&a, &b, &lo, &hi, &s.alpha, s.multiplier));
        }
    }

    /// The knapsack solver equals exhaustive active-set enumeration (a_i > 0, l ≤ 5) and
    /// satisfies KKT.
    #[test]
    fn knapsack_equals_brute_force(seed in any::<u64>(), l in 1usize..=5) {
        let [a, b, lo, hi] = random_knapsack(seed, l, 0.0);
        let mut bp = KnapsackWorkspace::default();
        let mut x = vec![0.0; l];
        let lam = solve_quadratic_knapsack(&a, &b, &lo, &hi, &mut bp, &mut x);
        let brute = brute_force_cost(&a, &b, &lo, &hi);
        prop_assert_eq!(lam.is_some(), brute.is_some());
        if let (Some(lam), Some(best)) = (lam, brute) {
            let cost: f64 = (0..l).map(|i| (a[i] * x[i] + b[i]) * x[i]).sum();
            // Brute force evaluates λ by its own closed form (a different summation): 1e-10 relative.
            prop_assert!(rel_close(cost, best, 1e-10), "knapsack {} brute {}", cost, best);
            prop_assert!(kkt_violation(&a, &b, &lo, &hi, &x, lam).is_none());
        }
    }

    /// With linear robots (a_i = 0), ties and point intervals, the knapsack solver still matches
    /// Clarabel on eq. 18 and satisfies KKT; l up to 12.
    #[test]
    fn knapsack_with_linear_robots_matches_clarabel(seed in any::<u64>(), l in 1usize..=12) {
        let [a, mut b, lo, hi] = random_knapsack(seed, l, 0.4);
        if seed % 3 == 0 {
            // ties: many equal breakpoints
            for v in b.iter_mut() { *v = (*v).round(); }
        }
        let mut bp = KnapsackWorkspace::default();
        let mut x = vec![0.0; l];
        let lam = solve_quadratic_knapsack(&a, &b, &lo, &hi, &mut bp, &mut x);
        let reduced = ReducedProblem {
            a: a.clone(), b: b.clone(), c: vec![0.0; l], alpha_min: lo.clone(), alpha_max: hi.clone(),
            ..ReducedProblem::default()
        };
        let mut y = vec![0.0; l];
        let status = ClarabelReducedSolver::default().solve_reduced(&reduced, &mut y).unwrap();
        match lam {
            Some(lam) => {
                let solved = matches!(status, ReducedStatus::Optimal { .. });
                prop_assert!(solved, "clarabel: {:?}", status);
                prop_assert!(kkt_violation(&a, &b, &lo, &hi, &x, lam).is_none(), "{:?}", kkt_violation(&a, &b, &lo, &hi, &x, lam));
                // Clarabel's 1e-10 tolerance gives ~1e-9 relative in cost (as above).
                prop_assert!(rel_close(reduced.cost(&x), reduced.cost(&y), 1e-8), "{} vs {}", reduced.cost(&x), reduced.cost(&y));
            }
            None => prop_assert_eq!(status, ReducedStatus::Infeasible),
        }
    }
}

/// Regression: a well-conditioned 2-robot instance on which an SVD-based KKT solve returned
/// a pseudo-inverse distribution off balance by 0.33 N (found by the property test above).
#[test]
fn pseudo_inverse_regression_balances_the_wrench() {
    let p = random_problem(6145234059802286651, 2);
    let pinv = solve_with(&p, LoadMethod::PseudoInverse).unwrap();
    let residual = balance_residual(&p, &pinv);
    // The pseudo-inverse's own KKT residual check (1e-9 relative); the regression was 0.33 N.
    assert!(residual <= 1e-9 * (1.0 + p.wrench().norm()), "{residual}");
}

/// Robots with fewer joints than wrench components (n_i = 2, l = 3): the KKT matrix of the
/// pseudo-inverse is singular (P is singular on ker G); the eigen fallback still balances F and,
/// with no bounds, matches Clarabel on the full formulation.
#[test]
fn pseudo_inverse_with_deficient_robots() {
    use nalgebra::{DMatrix, DVector, Vector3, Vector6};
    let robots: Vec<RobotTerms> = (0..3)
        .map(|i| {
            let j = DMatrix::from_fn(6, 2, |r, c| {
                ((r * 5 + c * 3 + i * 7) % 11) as f64 / 11.0 - 0.4
            });
            let off = Vector3::new(0.1 * i as f64, -0.2, 0.05);
            RobotTerms::unbounded(j, off, DVector::from_vec(vec![0.3, -0.1 * i as f64]))
        })
        .collect();
    let p = LoadProblem::from_wrench(Vector6::new(1.0, -2.0, 9.0, 0.3, 0.1, -0.2), robots).unwrap();
    let pinv = solve_with(&p, LoadMethod::PseudoInverse).unwrap();
    let residual = balance_residual(&p, &pinv);
    // Eigen fallback, checked against its KKT residual to 1e-9 relative (‖F‖ ≈ 9 N).
    assert!(residual <= 1e-9, "{residual}");
    let full = solve_with(&p, LoadMethod::ClarabelFull).expect("unbounded problem is feasible");
    assert!(
        // Without bounds both solve the same QP; P is singular here (flat directions of equal
        // cost), where an interior-point optimum is least accurate: 1e-6 relative.
        rel_close(full.cost, pinv.cost, 1e-6),
        "{} vs {}",
        full.cost,
        pinv.cost
    );
}

/// The generator is not vacuous: over 300 seeds it yields feasible and infeasible instances of
/// several kinds, and active torque bounds; Clarabel's verdict matches the exact one on all.
#[test]
fn generator_covers_feasible_infeasible_and_active_cases() {
    let mut solver = LoadSolver::new();
    let (mut feasible, mut empty, mut sums, mut joint_active) = (0, 0, 0, 0);
    for seed in 0..300u64 {
        let p = random_problem(seed, 2 + (seed % 3) as usize);
        match solver.solve(&p).unwrap() {
            LoadOutcome::Optimal(d) => {
                feasible += 1;
                if d.active.iter().any(|a| {
                    matches!(a.at_min, Some(AlphaBoundSource::Joint { .. }))
                        || matches!(a.at_max, Some(AlphaBoundSource::Joint { .. }))
                }) {
                    joint_active += 1;
                }
            }
            LoadOutcome::Infeasible(Infeasibility::EmptyInterval { .. }) => empty += 1,
            LoadOutcome::Infeasible(_) => sums += 1,
        }
    }
    eprintln!("feasible {feasible} empty {empty} sums {sums} joint_active {joint_active}");
    assert!(feasible >= 60, "feasible {feasible}");
    assert!(empty >= 20, "empty intervals {empty}");
    assert!(sums >= 20, "sum infeasibility {sums}");
    assert!(joint_active >= 20, "active joint bounds {joint_active}");
}
