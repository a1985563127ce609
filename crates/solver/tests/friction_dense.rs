//! The dense interior-point path of [`FrictionSolver`] (the default) against Clarabel solving
//! each instance from scratch (`dense_ipm: false`, a fresh solver), on random instances: two
//! and three pads, 6- and 7-joint robots, tilted pads, random μ, bounds some of which bind,
//! random minimum normal forces.

use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const G: f64 = 9.81;

fn random_robot(rng: &mut StdRng, at: Vector3<f64>, n: usize) -> RobotTerms {
    let mut j = DMatrix::from_fn(6, n, |_, _| rng.random_range(-1.0..1.0));
    for k in 0..6.min(n) {
        j[(k, k)] += 2.0;
    }
    let mut r = RobotTerms::unbounded(
        j,
        at,
        DVector::from_fn(n, |_, _| rng.random_range(-2.0..2.0)),
    );
    r.weights = DVector::from_fn(n, |_, _| rng.random_range(0.2..3.0));
    r
}

/// Pads on the faces x = ±0.15 (two pads) or at 120° around the z axis (three pads), slightly
/// tilted normals pointing inward.
fn random_problem(rng: &mut StdRng, l: usize) -> FrictionProblem {
    let mut s = ObjectState::at_rest(
        rng.random_range(0.5..5.0),
        Matrix3::from_diagonal_element(0.05),
    );
    s.acceleration = Vector3::from_fn(|_, _| rng.random_range(-1.5..1.5));
    s.angular_acceleration = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
    let mu = rng.random_range(0.4..1.5);
    let mut robots = Vec::new();
    let mut pads = Vec::new();
    for i in 0..l {
        let angle = 2.0 * std::f64::consts::PI * i as f64 / l as f64;
        let out = Vector3::new(angle.cos(), angle.sin(), 0.0);
        let at = out * 0.15 + Vector3::from_fn(|_, _| rng.random_range(-0.02..0.02));
        let n = -out + Vector3::from_fn(|_, _| rng.random_range(-0.1..0.1));
        let dof = if rng.random_bool(0.5) { 6 } else { 7 };
        robots.push(random_robot(rng, at, dof));
        pads.push(
            PadContact::from_normal(
                n,
                Vector3::new(
                    rng.random_range(-0.2..0.2),
                    rng.random_range(-0.5..0.5),
                    1.0,
                ),
                [rng.random_range(0.0..0.06), rng.random_range(0.0..0.04)],
                mu,
                rng.random_range(0.0..0.3),
                rng.random_range(0.0..5.0),
            )
            .unwrap(),
        );
    }
    FrictionProblem::new(s, Vector3::new(0.0, 0.0, -G), robots, pads).unwrap()
}

fn clarabel_from_scratch(p: &FrictionProblem) -> Option<FrictionDistribution> {
    let mut s = FrictionSolver::new(FrictionSettings {
        dense_ipm: false,
        ..FrictionSettings::default()
    });
    s.solve(p).unwrap().optimal().cloned()
}

#[test]
fn dense_path_matches_clarabel_from_scratch() {
    let mut rng = StdRng::seed_from_u64(2026);
    // One solver for every instance: shape changes (l, dofs, bounds) and the reuse are tested.
    let mut dense = FrictionSolver::new(FrictionSettings::default());
    let (mut compared, mut fallbacks, mut infeasible) = (0, 0, 0);
    let (mut worst_cost, mut worst_wrench, mut worst_tau) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut iters = Vec::new();
    for k in 0..400 {
        let l = if k % 4 == 3 { 3 } else { 2 };
        let free = random_problem(&mut rng, l);
        // Bounds: around the unbounded optimum, one joint cut to 0.9–1.0 of its free torque.
        let problem = if k % 2 == 1 {
            let Some(d) = clarabel_from_scratch(&free) else {
                continue;
            };
            let mut robots = free.robots().to_vec();
            for (r, t) in robots.iter_mut().zip(&d.torques) {
                for j in 0..r.dof() {
                    r.tau_max[j] = t[j].abs() + rng.random_range(0.5..10.0);
                    r.tau_min[j] = -(t[j].abs() + rng.random_range(0.5..10.0));
                }
            }
            let i = rng.random_range(0..l);
            let j = rng.random_range(0..robots[i].dof());
            let cut = rng.random_range(0.9..1.0) * d.torques[i][j].abs();
            robots[i].tau_max[j] = cut;
            robots[i].tau_min[j] = -cut;
            FrictionProblem::from_wrench(*free.wrench(), robots, free.pads().to_vec()).unwrap()
        } else {
            free
        };
        let reference = clarabel_from_scratch(&problem);
        let out = dense.solve(&problem).unwrap();
        match (reference, out) {
            (Some(r), FrictionOutcome::Optimal(d)) => {
                compared += 1;
                if d.backend != FrictionBackend::Dense {
                    fallbacks += 1;
                    continue;
                }
                iters.push(d.iterations);
                // Cost to 1e-7 relative: both solves stop at a duality gap ≤ 1e-10 × max(1,
                // |objective|) (the objective is Φ minus the constant Σ uᵀQu, of the order of
                // Φ here), so each cost is within ~1e-10 relative of the optimum; 1e-7 leaves
                // three orders of magnitude for the objective/Φ ratio and rounding.
                let rel = (d.cost - r.cost).abs() / r.cost.abs().max(1.0);
                worst_cost = worst_cost.max(rel);
                assert!(
                    rel <= 1e-7,
                    "instance {k}: cost {} vs Clarabel {}",
                    d.cost,
                    r.cost
                );
                // Wrenches and torques: unique (n_i ≥ 6, full-rank J_i, strictly convex in the
                // wrenches); a cost error δ moves them by O(√(δ / curvature)), i.e. up to ~1e-5
                // relative for δ ~ 1e-10 relative (seen: 1.5e-6 and 3.3e-6): 1e-5 × (1 + ‖F‖).
                let scale = 1.0 + problem.wrench().norm();
                for (a, b) in d.pads.iter().zip(&r.pads) {
                    let e = (a.wrench - b.wrench).norm() / scale;
                    worst_wrench = worst_wrench.max(e);
                    assert!(
                        e <= 1e-5,
                        "instance {k}: wrench {} vs {}",
                        a.wrench,
                        b.wrench
                    );
                }
                for (a, b) in d.torques.iter().zip(&r.torques) {
                    let e = (a - b).norm() / scale;
                    worst_tau = worst_tau.max(e);
                    assert!(e <= 1e-5, "instance {k}: torques differ by {e}");
                }
            }
            (None, FrictionOutcome::Infeasible(_)) => infeasible += 1,
            (r, o) => panic!(
                "instance {k}: Clarabel optimal {}, dense path optimal {}",
                r.is_some(),
                o.optimal().is_some()
            ),
        }
    }
    iters.sort_unstable();
    println!(
        "{compared} optimal compared ({fallbacks} fell back to Clarabel), {infeasible} infeasible; \
         worst relative cost {worst_cost:.2e}, wrench {worst_wrench:.2e}, torque {worst_tau:.2e}; \
         dense iterations median {} max {}",
        iters[iters.len() / 2],
        iters[iters.len() - 1]
    );
    assert!(compared >= 250, "{compared}");
    // The dense method must carry the hot path: at most 2 % fallbacks (4 of 358 seen: stalls
    // before even the relaxed tolerance, when every corner of a pad slides; Clarabel solves
    // those, so the answer is right either way, only slower).
    assert!(
        fallbacks * 50 <= compared,
        "{fallbacks} fallbacks of {compared}"
    );
}
