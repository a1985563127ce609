//! The coupled load distribution (issue #15): robots with several grips sharing joints.
//! Every quantity the tests compare against is recomputed here from the problem's matrices
//! (`torque_map`, `wrench_transfer`), not read back from the solver.

mod ld_common;

use ld_common::random_problem;
use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A dual-arm robot: joint 0 the shared waist, joints 1..=n_a arm A (grip 0), the next n_b arm
/// B (grip 1). Random Jacobians in [−1, 1] (zero columns for the other arm), offsets in
/// [−0.5, 0.5]³, u ∈ [−5, 5], weights in [0.1, 3]. Bounds around the torques at reference shares
/// (s_a, s_b), widths `tightness` × the joint's load, infinite with probability 0.3 per side.
fn torso_robot(
    rng: &mut StdRng,
    f: &Vector6<f64>,
    n_a: usize,
    n_b: usize,
    shares: (f64, f64),
    tightness: f64,
    jitter: f64,
) -> MultiGripRobot {
    let n = 1 + n_a + n_b;
    let mut ja = DMatrix::zeros(6, n);
    let mut jb = DMatrix::zeros(6, n);
    for c in 0..n {
        for r in 0..6 {
            if c <= n_a {
                ja[(r, c)] = rng.random_range(-1.0..1.0);
            }
            if c == 0 || c > n_a {
                jb[(r, c)] = rng.random_range(-1.0..1.0);
            }
        }
    }
    let ra = Vector3::from_fn(|_, _| rng.random_range(-0.5..0.5));
    let rb = Vector3::from_fn(|_, _| rng.random_range(-0.5..0.5));
    let u = DVector::from_fn(n, |_, _| rng.random_range(-5.0..5.0));
    let w = DVector::from_fn(n, |_, _| rng.random_range(0.1..3.0));
    let va = torque_map(&ja, &ra) * f;
    let vb = torque_map(&jb, &rb) * f;
    let mut tmin = DVector::zeros(n);
    let mut tmax = DVector::zeros(n);
    for j in 0..n {
        // With probability 0.3 the joint's own reference shares move by up to ±jitter (which can
        // make the instance infeasible).
        let (da, db) = if jitter > 0.0 && rng.random_bool(0.3) {
            (
                rng.random_range(-jitter..jitter),
                rng.random_range(-jitter..jitter),
            )
        } else {
            (0.0, 0.0)
        };
        let centre = u[j] + (shares.0 + da) * va[j] + (shares.1 + db) * vb[j];
        let scale = (va[j].abs() + vb[j].abs()) * tightness;
        tmax[j] = if rng.random_bool(0.3) {
            f64::INFINITY
        } else {
            centre + scale * rng.random_range(0.0..1.0)
        };
        tmin[j] = if rng.random_bool(0.3) {
            f64::NEG_INFINITY
        } else {
            centre - scale * rng.random_range(0.0..1.0)
        };
    }
    MultiGripRobot {
        grips: vec![
            GripTerms {
                jacobian: ja,
                offset: ra,
            },
            GripTerms {
                jacobian: jb,
                offset: rb,
            },
        ],
        bias: u,
        tau_min: tmin,
        tau_max: tmax,
        weights: w,
    }
}

fn random_wrench(rng: &mut StdRng) -> Vector6<f64> {
    Vector6::from_fn(|k, _| {
        if k < 3 {
            rng.random_range(-20.0..20.0)
        } else {
            rng.random_range(-5.0..5.0)
        }
    })
}

/// A random coupled instance: one dual-arm torso robot (1 + 3 + 4 joints), and with probability
/// ½ a second robot with one grip (a 6-joint arm), so l = 2 or 3 grips.
fn random_coupled(seed: u64) -> CoupledProblem {
    random_coupled_jittered(seed, 0.0)
}

/// [`random_coupled`] with the torso's per-joint reference shares jittered (see `torso_robot`):
/// a mix of feasible and infeasible instances.
fn random_coupled_jittered(seed: u64, jitter: f64) -> CoupledProblem {
    let mut rng = StdRng::seed_from_u64(seed);
    let f = random_wrench(&mut rng);
    let tightness = [0.05, 0.2, 0.5, 2.0][rng.random_range(0..4)];
    let extra = rng.random_bool(0.5);
    let (sa, sb) = if extra { (0.3, 0.3) } else { (0.5, 0.5) };
    let mut robots = vec![torso_robot(&mut rng, &f, 3, 4, (sa, sb), tightness, jitter)];
    if extra {
        let single = random_problem(seed.wrapping_add(1000), 1);
        let mut r: MultiGripRobot = single.robots()[0].clone().into();
        // Its bounds around the share 0.4 of this F (random_problem drew another F).
        let v = torque_map(&r.grips[0].jacobian, &r.grips[0].offset) * f;
        for j in 0..r.dof() {
            let centre = r.bias[j] + 0.4 * v[j];
            r.tau_max[j] = centre + v[j].abs() * tightness * rng.random_range(0.0..1.0);
            r.tau_min[j] = centre - v[j].abs() * tightness * rng.random_range(0.0..1.0);
        }
        robots.push(r);
    }
    CoupledProblem::from_wrench(f, robots).expect("generated problem is valid")
}

/// `V_k F` per global grip, computed here (eq. 5): `J_kᵀ R_k⁻¹ F`.
fn unit_torques(p: &CoupledProblem) -> Vec<DVector<f64>> {
    p.grips()
        .iter()
        .map(|g| {
            let grip = &p.robots()[g.robot].grips[g.grip];
            torque_map(&grip.jacobian, &grip.offset) * p.wrench()
        })
        .collect()
}

/// τ_r = u_r + Σ_{k∈r} α_k V_k F and Φ, computed here.
fn torques_and_cost(p: &CoupledProblem, alpha: &[f64]) -> (Vec<DVector<f64>>, f64) {
    let vf = unit_torques(p);
    let mut cost = 0.0;
    let torques = p
        .robots()
        .iter()
        .enumerate()
        .map(|(r, robot)| {
            let mut t = robot.bias.clone();
            for k in p.grip_range(r) {
                t += &vf[k] * alpha[k];
            }
            cost += t.dot(&robot.weights.component_mul(&t));
            t
        })
        .collect();
    (torques, cost)
}

fn solver(method: LoadMethod) -> CoupledSolver {
    CoupledSolver::with_method(method, &SolverSettings::default())
}

fn exact_active_set() -> CoupledSolver {
    let mut s = solver(LoadMethod::Exact);
    s.set_separable_shortcut(false);
    s
}

fn rel(x: f64, y: f64) -> f64 {
    (x - y).abs() / 1f64.max(x.abs()).max(y.abs())
}

/// The KKT conditions of the coupled QP at the exact solution, from the problem's matrices:
/// primal feasibility, stationarity `∇Φ = λη − Σ μ_c ∇g_c`, μ ≥ 0, complementary slackness.
/// Returns a description of the first failure.
fn kkt_failure(p: &CoupledProblem, d: &CoupledDistribution) -> Option<String> {
    let l = p.num_grips();
    let vf = unit_torques(p);
    let (torques, _) = torques_and_cost(p, &d.alpha);
    let sum: f64 = d.alpha.iter().sum();
    // Σα = 1 is a working constraint of every iterate: rounding of l ≤ 3 terms, a few ulps.
    if (sum - 1.0).abs() > 1e-14 {
        return Some(format!("sum alpha = {sum}"));
    }
    for (k, &a) in d.alpha.iter().enumerate() {
        // The box rows are unit rows: feasible to the phase-1 tolerance (1e-12 share units).
        if !(-COUPLED_FEASIBILITY_TOL..=1.0 + COUPLED_FEASIBILITY_TOL).contains(&a) {
            return Some(format!("alpha[{k}] = {a}"));
        }
    }
    for (r, robot) in p.robots().iter().enumerate() {
        for j in 0..robot.dof() {
            let t = torques[r][j];
            // A torque row is feasible to 1e-12 share units times the row's norm ‖(V_k F)_j‖,
            // plus the rounding of τ (|u| + Σ|α v|) · 1e-15.
            let norm: f64 = p
                .grip_range(r)
                .map(|k| vf[k][j].powi(2))
                .sum::<f64>()
                .sqrt();
            let slack = 1e-12 * norm + 1e-14 * (1.0 + robot.bias[j].abs() + norm);
            if t > robot.tau_max[j] + slack || t < robot.tau_min[j] - slack {
                return Some(format!(
                    "robot {r} joint {j}: torque {t} outside [{}, {}]",
                    robot.tau_min[j], robot.tau_max[j]
                ));
            }
        }
    }
    // ∇Φ_k = 2 Σ_j q_j τ_j (V_k F)_j.
    let lambda = d.multiplier.expect("exact gives λ");
    let mut residual = vec![0.0; l];
    let mut scale = lambda.abs();
    for (k, g) in p.grips().iter().enumerate() {
        let robot = &p.robots()[g.robot];
        let grad: f64 = (0..robot.dof())
            .map(|j| 2.0 * robot.weights[j] * torques[g.robot][j] * vf[k][j])
            .sum();
        residual[k] = grad - lambda;
        scale = scale.max(grad.abs());
    }
    for act in &d.active {
        if act.multiplier < 0.0 {
            return Some(format!("negative multiplier {act:?}"));
        }
        match act.constraint {
            CoupledConstraint::ShareMin { grip } => {
                residual[grip] -= act.multiplier;
                // Complementary slackness: an active share limit holds to 1e-12 (as above).
                if d.alpha[grip].abs() > COUPLED_FEASIBILITY_TOL {
                    return Some(format!("{act:?} but alpha = {}", d.alpha[grip]));
                }
            }
            CoupledConstraint::ShareMax { grip } => {
                residual[grip] += act.multiplier;
                if (d.alpha[grip] - 1.0).abs() > COUPLED_FEASIBILITY_TOL {
                    return Some(format!("{act:?} but alpha = {}", d.alpha[grip]));
                }
            }
            CoupledConstraint::Torque {
                robot,
                joint,
                bound,
            } => {
                let sign = if bound == TorqueBound::Max { 1.0 } else { -1.0 };
                let r = &p.robots()[robot];
                let limit = if sign > 0.0 {
                    r.tau_max[joint]
                } else {
                    r.tau_min[joint]
                };
                let norm: f64 = p
                    .grip_range(robot)
                    .map(|k| vf[k][joint].powi(2))
                    .sum::<f64>()
                    .sqrt();
                // Tight to the feasibility tolerance, as above.
                let gap = (torques[robot][joint] - limit).abs();
                if gap > 1e-12 * norm + 1e-14 * (1.0 + limit.abs()) {
                    return Some(format!(
                        "{act:?} but torque {} vs {limit}",
                        torques[robot][joint]
                    ));
                }
                for k in p.grip_range(robot) {
                    residual[k] += act.multiplier * sign * vf[k][joint];
                    scale = scale.max((act.multiplier * vf[k][joint]).abs());
                }
            }
            CoupledConstraint::Sum => return Some("the sum listed as active".into()),
        }
    }
    // Stationarity to 1e-11 relative to the largest term: the solver's multipliers come from one
    // triangular solve on Gram–Schmidt bases of O(1)-conditioned rows (rounding ~1e-15 · cond);
    // 1e-11 leaves four orders of margin for ill-conditioned random working sets.
    let worst = residual.iter().fold(0.0_f64, |a, r| a.max(r.abs()));
    if worst > 1e-11 * scale.max(1.0) {
        return Some(format!(
            "stationarity residual {worst:e} (scale {scale:e}): {residual:?}"
        ));
    }
    None
}

#[test]
fn active_set_matches_the_knapsack_on_separable_instances() {
    let (mut feasible, mut infeasible) = (0, 0);
    for seed in 0..400 {
        let l = 2 + (seed as usize % 5);
        let lp = random_problem(seed, l);
        let cp = CoupledProblem::from(&lp);
        assert!(cp.is_separable());
        let mut knap = solver(LoadMethod::Exact);
        let mut qp = exact_active_set();
        let a = knap.solve(&cp).unwrap().optimal().cloned();
        let b = qp.solve(&cp).unwrap().optimal().cloned();
        match (a, b) {
            (Some(a), Some(b)) => {
                feasible += 1;
                assert_eq!(a.backend, "exact");
                for k in 0..l {
                    // Both exact: α agrees to 1e-12 (the knapsack's breakpoint solve and the
                    // active set's face solve differ by rounding, ~1e-15 · the conditioning of
                    // the free robots' 1/(2a_i); the random a_i ∈ [~0.1, ~1e3]).
                    assert!(
                        (a.alpha[k] - b.alpha[k]).abs() <= 1e-12,
                        "seed {seed} grip {k}: knapsack {:?} vs active set {:?}",
                        a.alpha,
                        b.alpha
                    );
                }
                // Costs from the same torques: 1e-12 relative.
                assert!(
                    rel(a.cost, b.cost) <= 1e-12,
                    "seed {seed}: {} vs {}",
                    a.cost,
                    b.cost
                );
                assert_eq!(kkt_failure(&cp, &b), None, "seed {seed}");
                assert_eq!(kkt_failure(&cp, &a), None, "seed {seed} (knapsack)");
            }
            (None, None) => infeasible += 1,
            (a, b) => panic!("seed {seed}: knapsack {a:?} vs active set {b:?}"),
        }
    }
    // Both kinds exercised.
    assert!(
        feasible > 50 && infeasible > 50,
        "{feasible} feasible, {infeasible} infeasible"
    );
}

#[test]
fn coupled_exact_matches_clarabel_on_shared_torso_instances() {
    let mut exact = solver(LoadMethod::Exact);
    let mut clar = solver(LoadMethod::ClarabelReduced);
    let (mut feasible, mut coupled_active) = (0, 0);
    for seed in 0..300 {
        // Every third instance jittered (some infeasible: both must say so).
        let p = random_coupled_jittered(seed, if seed % 3 == 0 { 0.6 } else { 0.0 });
        assert!(!p.is_separable());
        let a = exact.solve(&p).unwrap().optimal().cloned();
        let b = clar.solve(&p).unwrap().optimal().cloned();
        match (a, b) {
            (Some(a), Some(b)) => {
                feasible += 1;
                if a.active.iter().any(|c| {
                    matches!(
                        c.constraint,
                        CoupledConstraint::Torque {
                            robot: 0,
                            joint: 0,
                            ..
                        }
                    )
                }) {
                    coupled_active += 1;
                }
                assert_eq!(kkt_failure(&p, &a), None, "seed {seed}");
                // Clarabel stops at gap and feasibility 1e-10 (ClarabelSettings::default): its
                // cost is within ~1e-10 relative of the optimum and may undercut it only through
                // its 1e-10 row infeasibility (measured over these 300 instances: at most 1.7e-11
                // relative either way). 1e-9 relative: margin 50×.
                assert!(
                    rel(a.cost, b.cost) <= 1e-9,
                    "seed {seed}: {} vs {}",
                    a.cost,
                    b.cost
                );
                assert!(
                    a.cost <= b.cost + 1e-9 * b.cost.abs().max(1.0),
                    "seed {seed}"
                );
                // α: Clarabel's iterate sits within its 1e-10 feasibility of the active rows and
                // its gap bounds the distance along the face: ‖Δα‖ ≲ sqrt(2·gap/λ_min(H)) with
                // λ_min(H) ≳ 1e-2 here (every grip loads joints of its own, so H is definite);
                // measured at most 3e-9. 1e-7: margin 30×.
                for k in 0..p.num_grips() {
                    assert!(
                        (a.alpha[k] - b.alpha[k]).abs() <= 1e-7,
                        "seed {seed}: {:?} vs {:?}",
                        a.alpha,
                        b.alpha
                    );
                }
            }
            (None, None) => {}
            (a, b) => panic!("seed {seed}: exact {a:?} vs clarabel {b:?}"),
        }
    }
    assert!(feasible > 60, "only {feasible} feasible");
    assert!(
        coupled_active > 5,
        "the shared waist bound was active in only {coupled_active}"
    );
}

#[test]
fn full_formulation_costs_no_more_than_the_zero_internal_force_optimum() {
    let mut exact = solver(LoadMethod::Exact);
    let mut full = solver(LoadMethod::ClarabelFull);
    let mut pinv = solver(LoadMethod::PseudoInverse);
    let mut compared = 0;
    for seed in 0..120 {
        let p = random_coupled(seed);
        let Some(a) = exact.solve(&p).unwrap().optimal().cloned() else {
            continue;
        };
        let b = full
            .solve(&p)
            .unwrap()
            .optimal()
            .cloned()
            .expect("a zero-internal-force solution is feasible for eq. 9");
        compared += 1;
        // Internal forces allowed can only lower the cost: ≤ exact up to Clarabel's 1e-10 gap
        // (1e-8 relative margin).
        assert!(
            b.cost <= a.cost * (1.0 + 1e-8) + 1e-9,
            "seed {seed}: full {} > exact {}",
            b.cost,
            a.cost
        );
        // Its torques are u + Σ J_kᵀ F_k (recomputed here), its wrenches balance F to Clarabel's
        // 1e-10 feasibility (scaled by |F| ≤ 40).
        let mut sum = Vector6::zeros();
        for (k, g) in p.grips().iter().enumerate() {
            sum += wrench_transfer(&p.robots()[g.robot].grips[g.grip].offset) * b.grip_wrenches[k];
        }
        assert!(
            (sum - p.wrench()).amax() <= 1e-7,
            "seed {seed}: Σ R_k F_k − F = {}",
            (sum - p.wrench()).amax()
        );
        // The pseudo-inverse ignores the bounds: no more than the bounded full formulation.
        let c = pinv.solve(&p).unwrap().optimal().cloned().unwrap();
        assert!(
            c.cost <= b.cost * (1.0 + 1e-8) + 1e-9,
            "seed {seed}: pinv {} > full {}",
            c.cost,
            b.cost
        );
        for v in &c.violations {
            let r = &p.robots()[v.robot];
            let t = c.torques[v.robot][v.joint];
            assert!(t > r.tau_max[v.joint] || t < r.tau_min[v.joint]);
        }
    }
    assert!(compared > 30, "only {compared} compared");
}

/// Unbounded problem: the pseudo-inverse and Clarabel's full formulation agree (same optimum,
/// eq. 9 without active bounds), to Clarabel's tolerance.
#[test]
fn pseudo_inverse_equals_clarabel_full_without_bounds() {
    for seed in 0..20 {
        let mut rng = StdRng::seed_from_u64(seed);
        let f = random_wrench(&mut rng);
        let mut r = torso_robot(&mut rng, &f, 3, 4, (0.5, 0.5), 1.0, 0.0);
        r.tau_min.fill(f64::NEG_INFINITY);
        r.tau_max.fill(f64::INFINITY);
        let p = CoupledProblem::from_wrench(f, vec![r]).unwrap();
        let a = solver(LoadMethod::PseudoInverse)
            .solve(&p)
            .unwrap()
            .optimal()
            .cloned()
            .unwrap();
        let b = solver(LoadMethod::ClarabelFull)
            .solve(&p)
            .unwrap()
            .optimal()
            .cloned()
            .unwrap();
        assert!(a.violations.is_empty());
        // Clarabel's 1e-10 gap, relative.
        assert!(
            rel(a.cost, b.cost) <= 1e-7,
            "seed {seed}: {} vs {}",
            a.cost,
            b.cost
        );
    }
}

/// A deterministic dual-arm case: 1 waist + 1 + 1 arm joints, F a pure 20 N lift, both grips
/// loading the waist (τ_w = 20 α_A + 10 α_B = 10 + 10 α_A). A waist bound below its torque at
/// the free optimum moves α off that optimum, and the separable treatment (each grip its own
/// copy of the waist, the knapsack) violates the shared bound.
fn waist_case(waist_max: f64) -> CoupledProblem {
    let f = Vector6::new(0.0, 0.0, 20.0, 0.0, 0.0, 0.0);
    let mut ja = DMatrix::zeros(6, 3);
    let mut jb = DMatrix::zeros(6, 3);
    ja[(2, 0)] = 1.0; // waist, under grip A: τ_waist = α_A · 20
    jb[(2, 0)] = 0.5; // waist, under grip B: τ_waist = α_B · 10
    ja[(2, 1)] = 1.0; // arm A joint
    jb[(2, 2)] = 0.5; // arm B joint
    let robot = MultiGripRobot {
        grips: vec![
            GripTerms {
                jacobian: ja,
                offset: Vector3::zeros(),
            },
            GripTerms {
                jacobian: jb,
                offset: Vector3::zeros(),
            },
        ],
        bias: DVector::zeros(3),
        tau_min: DVector::from_element(3, f64::NEG_INFINITY),
        tau_max: DVector::from_vec(vec![waist_max, f64::INFINITY, f64::INFINITY]),
        weights: DVector::from_vec(vec![1.0, 1.0, 4.0]),
    };
    CoupledProblem::from_wrench(f, vec![robot]).unwrap()
}

#[test]
fn shared_waist_bound_moves_the_shares() {
    let free = waist_case(f64::INFINITY);
    let mut s = solver(LoadMethod::Exact);
    let d0 = s.solve(&free).unwrap().optimal().cloned().unwrap();
    assert_eq!(kkt_failure(&free, &d0), None);
    // Closed form with the waist free: τ_w = 10 + 10α, τ_a = 20α, τ_b = 10(1−α) with weight 4:
    // Φ' = 20(10 + 10α) + 800α − 800(1−α) = 1800α − 600 = 0 → α = 1/3.
    let alpha_free = 1.0 / 3.0;
    assert!((d0.alpha[0] - alpha_free).abs() < 1e-14, "{:?}", d0.alpha); // rounding of one solve
    // Waist torque there: 13.33; bound it at 12 → α_A ≤ 0.2, the new optimum (convex).
    let bound = waist_case(12.0);
    let d1 = s.solve(&bound).unwrap().optimal().cloned().unwrap();
    assert_eq!(kkt_failure(&bound, &d1), None);
    assert!((d1.alpha[0] - 0.2).abs() < 1e-14, "{:?}", d1.alpha);
    assert!(
        (d1.alpha[0] - d0.alpha[0]).abs() > 0.05,
        "the bound must matter"
    );
    assert!(d1.active.iter().any(|c| c.constraint
        == CoupledConstraint::Torque {
            robot: 0,
            joint: 0,
            bound: TorqueBound::Max
        }
        && c.multiplier > 0.0));
    assert!(d1.cost > d0.cost);
    // The separable treatment: each grip a robot with its own copy of the waist (bound 12
    // each) gives the knapsack answer α_A = 1000/2600 (Φ_A = 800α², Φ_B = 500(1−α)²), whose
    // combined waist torque 13.85 breaks the shared bound.
    let g = &bound.robots()[0];
    let split: Vec<RobotTerms> = (0..2)
        .map(|k| RobotTerms {
            jacobian: g.grips[k].jacobian.clone(),
            offset: g.grips[k].offset,
            bias: g.bias.clone(),
            tau_min: g.tau_min.clone(),
            tau_max: g.tau_max.clone(),
            weights: g.weights.clone(),
        })
        .collect();
    let lp = LoadProblem::from_wrench(*bound.wrench(), split).unwrap();
    let sep = LoadSolver::new()
        .solve(&lp)
        .unwrap()
        .optimal()
        .cloned()
        .unwrap();
    let (t, _) = torques_and_cost(&bound, &sep.alpha);
    assert!(
        t[0][0] > 12.0 + 1.0,
        "separable waist torque {} within the bound",
        t[0][0]
    );
}

#[test]
fn torso_torque_is_bias_plus_both_grip_wrenches() {
    let mut s = solver(LoadMethod::Exact);
    let mut checked = 0;
    for seed in 0..60 {
        let p = random_coupled(seed);
        let Some(d) = s.solve(&p).unwrap().optimal().cloned() else {
            continue;
        };
        checked += 1;
        let robot = &p.robots()[0];
        let mut tau = robot.bias.clone();
        for (k, g) in robot.grips.iter().enumerate() {
            // F_k = α_k R_k⁻¹ F, computed here.
            let fk = wrench_transfer_inverse(&g.offset) * p.wrench() * d.alpha[k];
            // Against the solver's grip wrench: the closed-form R⁻¹ vs the matrix, rounding.
            assert!((fk - d.grip_wrenches[k]).amax() <= 1e-12 * (1.0 + fk.amax()));
            tau += g.jacobian.transpose() * fk;
        }
        // Sums of ≤ 14 products of O(10) numbers: 1e-12 relative.
        let err = (&tau - &d.torques[0]).amax();
        assert!(err <= 1e-12 * (1.0 + tau.amax()), "seed {seed}: {err:e}");
        // The waist (joint 0) carries both grips.
        assert!(
            robot.grips[0].jacobian.column(0).amax() > 0.0
                && robot.grips[1].jacobian.column(0).amax() > 0.0
        );
        // Σ_k h_k = F (eq. 6): Σα = 1 to rounding.
        let h: Vector6<f64> = d.reference_wrenches.iter().sum();
        assert!((h - p.wrench()).amax() <= 1e-13 * (1.0 + p.wrench().amax()));
    }
    assert!(checked > 10);
}

struct Named;
impl Names for Named {
    fn robot(&self, r: usize) -> Option<&str> {
        ["dual", "helper"].get(r).copied()
    }
    fn joint(&self, r: usize, j: usize) -> Option<&str> {
        (r == 0).then(|| ["waist", "a1", "b1"][j])
    }
}
impl GripNames for Named {
    fn grip(&self, r: usize, g: usize) -> Option<&str> {
        (r == 0).then(|| ["left_hand", "right_hand"][g])
    }
}

#[test]
fn infeasible_shared_waist_names_robot_joint_bound_and_grips() {
    // τ_w = 10 + 10 α_A ∈ [10, 20]; demand τ_w ≥ 25: impossible, the waist's tau_min conflicts.
    let mut p = waist_case(f64::INFINITY);
    let mut r = p.robots()[0].clone();
    r.tau_min[0] = 25.0;
    p.set_robot(0, r).unwrap();
    let mut s = solver(LoadMethod::Exact);
    let reason = s
        .solve(&p)
        .unwrap()
        .infeasibility()
        .cloned()
        .expect("infeasible");
    match &reason {
        CoupledInfeasibility::TorqueConflict {
            violation, joints, ..
        } => {
            assert!(*violation > 0.0);
            assert_eq!(joints.len(), 1, "{joints:?}");
            let j = &joints[0];
            assert_eq!((j.robot, j.joint, j.bound), (0, 0, TorqueBound::Min));
            assert_eq!(j.grips, vec![0, 1]);
            assert_eq!(j.limit, 25.0);
            // The least-violating shares put the waist at its maximum, 20 (α_A = 1).
            assert!((j.torque - 20.0).abs() < 1e-12, "{}", j.torque);
            // A single joint carries the whole certificate.
            assert!((j.weight - 1.0).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    let text = reason.describe(Some(&p), &Named).to_string();
    for needle in [
        "robot `dual`",
        "joint `waist`",
        "tau_min = 25.00",
        "`left_hand`",
        "`right_hand`",
        "eq. 13",
    ] {
        assert!(text.contains(needle), "{needle} missing in: {text}");
    }
    // Clarabel agrees there is none.
    assert!(
        solver(LoadMethod::ClarabelReduced)
            .solve(&p)
            .unwrap()
            .infeasibility()
            .is_some()
    );
    // With internal forces the grips can push against each other: eq. 9 is feasible.
    assert!(
        solver(LoadMethod::ClarabelFull)
            .solve(&p)
            .unwrap()
            .optimal()
            .is_some()
    );

    // A joint no grip loads (arm B's joint with a zero Jacobian column) and its bias outside the
    // bounds: eq. 16, named, with no grip.
    let mut q = waist_case(f64::INFINITY);
    let mut r = q.robots()[0].clone();
    r.grips[1].jacobian[(2, 2)] = 0.0;
    r.bias[2] = 2.0;
    r.tau_max[2] = 1.0;
    q.set_robot(0, r).unwrap();
    let reason = s
        .solve(&q)
        .unwrap()
        .infeasibility()
        .cloned()
        .expect("infeasible");
    assert!(
        matches!(
            reason,
            CoupledInfeasibility::BiasOutsideBounds {
                robot: 0,
                joint: 2,
                violated: TorqueBound::Max,
                ..
            }
        ),
        "{reason:?}"
    );
    let text = reason.describe(Some(&q), &Named).to_string();
    assert!(
        text.contains("joint `b1`") && text.contains("no grip loads it"),
        "{text}"
    );
}

#[test]
fn random_infeasible_certificates_name_loaded_joints() {
    let mut s = solver(LoadMethod::Exact);
    let mut clar = solver(LoadMethod::ClarabelReduced);
    let mut seen = 0;
    for seed in 0..300 {
        let p = random_coupled_jittered(seed, 0.6);
        let Some(reason) = s.solve(&p).unwrap().infeasibility().cloned() else {
            continue;
        };
        // Clarabel finds none either (it would otherwise contradict the certificate).
        assert!(
            clar.solve(&p).unwrap().infeasibility().is_some(),
            "seed {seed}: {reason}"
        );
        if let CoupledInfeasibility::TorqueConflict {
            joints, violation, ..
        } = &reason
        {
            seen += 1;
            assert!(*violation > COUPLED_FEASIBILITY_TOL);
            assert!(!joints.is_empty());
            let vf = unit_torques(&p);
            let total: f64 = joints.iter().map(|j| j.weight).sum();
            assert!((total - 1.0).abs() < 1e-9, "weights sum {total}"); // LP duals, rounding
            for j in joints {
                let r = &p.robots()[j.robot];
                // Beyond its bound at the least-violating shares.
                match j.bound {
                    TorqueBound::Max => assert!(j.torque > r.tau_max[j.joint]),
                    TorqueBound::Min => assert!(j.torque < r.tau_min[j.joint]),
                }
                let loaders: Vec<usize> = p
                    .grip_range(j.robot)
                    .filter(|&k| vf[k][j.joint] != 0.0)
                    .collect();
                assert_eq!(j.grips, loaders, "seed {seed}");
            }
            assert!(!reason.to_string().is_empty());
        }
    }
    assert!(seen > 10, "only {seen} torque conflicts");
}

/// Semidefinite H: (a) a grip whose Jacobian is zero (V_k F = 0: its share costs nothing and
/// loads nothing), (b) two grips of one robot with identical Jacobians and offsets (dependent
/// columns of M_r). The exact solver reaches Clarabel's cost and satisfies KKT.
#[test]
fn semidefinite_hessians_are_solved_exactly() {
    let mut compared = 0;
    for seed in 0..40 {
        let mut rng = StdRng::seed_from_u64(seed);
        let f = random_wrench(&mut rng);
        let mut r = torso_robot(&mut rng, &f, 3, 4, (0.5, 0.5), 0.5, 0.0);
        if seed % 2 == 0 {
            r.grips[1].jacobian.fill(0.0);
        } else {
            r.grips[1] = r.grips[0].clone();
        }
        // Bounds around the torques at the shares (0.4, 0.3) of the modified grips (the other
        // robot, unbounded, takes the rest), widths up to half the joint's load.
        let va = torque_map(&r.grips[0].jacobian, &r.grips[0].offset) * f;
        let vb = torque_map(&r.grips[1].jacobian, &r.grips[1].offset) * f;
        for j in 0..r.dof() {
            let centre = r.bias[j] + 0.4 * va[j] + 0.3 * vb[j];
            let width = 0.5 * (va[j].abs() + vb[j].abs());
            r.tau_max[j] = centre + width * rng.random_range(0.0..1.0);
            r.tau_min[j] = centre - width * rng.random_range(0.0..1.0);
        }
        let single = random_problem(seed + 77, 1);
        let mut other: MultiGripRobot = single.robots()[0].clone().into();
        other.tau_min.fill(f64::NEG_INFINITY);
        other.tau_max.fill(f64::INFINITY);
        let p = CoupledProblem::from_wrench(f, vec![r, other]).unwrap();
        let a = solver(LoadMethod::Exact)
            .solve(&p)
            .unwrap()
            .optimal()
            .cloned();
        let b = solver(LoadMethod::ClarabelReduced)
            .solve(&p)
            .unwrap()
            .optimal()
            .cloned();
        match (a, b) {
            (Some(a), Some(b)) => {
                assert_eq!(kkt_failure(&p, &a), None, "seed {seed}");
                // Clarabel's 1e-10 gap (see above).
                assert!(
                    rel(a.cost, b.cost) <= 1e-7,
                    "seed {seed}: {} vs {}",
                    a.cost,
                    b.cost
                );
                compared += 1;
            }
            (None, None) => {}
            (a, b) => panic!("seed {seed}: {a:?} vs {b:?}"),
        }
    }
    assert!(compared > 20, "only {compared} feasible");
    // F = 0: H = 0 and c = 0, every feasible α is optimal, the cost is Σ uᵀQu whatever α.
    let p = random_coupled(5);
    let mut robots = p.robots().to_vec();
    for r in &mut robots {
        r.tau_min.fill(f64::NEG_INFINITY);
        r.tau_max.fill(f64::INFINITY);
    }
    let p = CoupledProblem::from_wrench(Vector6::zeros(), robots).unwrap();
    let d = solver(LoadMethod::Exact)
        .solve(&p)
        .unwrap()
        .optimal()
        .cloned()
        .unwrap();
    let c: f64 = p
        .robots()
        .iter()
        .map(|r| r.bias.dot(&r.weights.component_mul(&r.bias)))
        .sum();
    // τ = u exactly (every V_k F is 0): the same sums in another order, a few ulps.
    assert!(rel(d.cost, c) <= 1e-15, "{} vs {c}", d.cost);
    assert_eq!(kkt_failure(&p, &d), None);
}

#[test]
fn warm_start_reuses_the_working_set_and_gives_the_cold_answer() {
    let base = random_coupled(3);
    let mut warm = solver(LoadMethod::Exact);
    let mut cold = solver(LoadMethod::Exact);
    let mut rng = StdRng::seed_from_u64(9);
    let (mut solved, mut warm_hits) = (0, 0);
    for _ in 0..50 {
        let mut p = base.clone();
        p.set_wrench(base.wrench() * rng.random_range(0.98..1.02))
            .unwrap();
        let a = warm.solve(&p).unwrap().optimal().cloned();
        let hit = warm.warm_started();
        cold.reset_warm_start();
        let b = cold.solve(&p).unwrap().optimal().cloned();
        if let (Some(a), Some(b)) = (a, b) {
            solved += 1;
            warm_hits += hit as usize;
            for k in 0..p.num_grips() {
                // Same optimum from two starts; unique (H definite here) to rounding.
                assert!(
                    (a.alpha[k] - b.alpha[k]).abs() <= 1e-12,
                    "{:?} vs {:?}",
                    a.alpha,
                    b.alpha
                );
            }
        }
    }
    assert!(
        solved > 10,
        "base instance should be feasible nearby ({solved})"
    );
    assert!(
        warm_hits * 2 > solved,
        "warm start used {warm_hits} of {solved} times"
    );
}

#[test]
fn validation_names_robot_grip_and_field() {
    let good = waist_case(f64::INFINITY).robots()[0].clone();
    let f = Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
    let mut bad = good.clone();
    bad.grips[1].jacobian = DMatrix::zeros(6, 2);
    assert_eq!(
        CoupledProblem::from_wrench(f, vec![bad]).unwrap_err(),
        SolverError::GripJacobianShape {
            robot: 0,
            grip: 1,
            rows: 6,
            cols: 2,
            expected_cols: 3
        }
    );
    let mut bad = good.clone();
    bad.grips[1].offset.z = f64::NAN;
    let err = CoupledProblem::from_wrench(f, vec![good.clone(), bad]).unwrap_err();
    assert!(
        matches!(
            err,
            SolverError::GripNonFinite {
                robot: 1,
                grip: 1,
                field: RobotField::Offset,
                index: 2,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(
        err.to_string().starts_with("robot 1, grip 1: offset z"),
        "{err}"
    );
    let mut bad = good.clone();
    bad.grips[0].jacobian[(4, 2)] = f64::INFINITY;
    let err = CoupledProblem::from_wrench(f, vec![bad]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "robot 0, grip 0: jacobian[row 4, joint 2] is inf (must be finite)"
    );
    let mut bad = good.clone();
    bad.grips.clear();
    assert_eq!(
        CoupledProblem::from_wrench(f, vec![bad]).unwrap_err(),
        SolverError::NoGrips { robot: 0 }
    );
    let mut bad = good.clone();
    bad.weights = DVector::from_element(2, 1.0);
    assert!(matches!(
        CoupledProblem::from_wrench(f, vec![bad]).unwrap_err(),
        SolverError::DimensionMismatch {
            robot: 0,
            field: RobotField::Weights,
            expected: 3,
            found: 2
        }
    ));
    let mut bad = good.clone();
    bad.weights[1] = 0.0;
    assert!(matches!(
        CoupledProblem::from_wrench(f, vec![bad]).unwrap_err(),
        SolverError::NonPositiveWeight {
            robot: 0,
            joint: 1,
            ..
        }
    ));
    assert_eq!(
        CoupledProblem::from_wrench(f, vec![]).unwrap_err(),
        SolverError::NoRobots
    );
    let mut p = CoupledProblem::from_wrench(f, vec![good.clone()]).unwrap();
    let mut fewer = good.clone();
    fewer.grips.pop();
    assert_eq!(
        p.set_robot(0, fewer).unwrap_err(),
        SolverError::GripCountChanged {
            robot: 0,
            expected: 2,
            found: 1
        }
    );
    assert!(matches!(
        p.set_robot(1, good.clone()),
        Err(SolverError::RobotIndex { robot: 1, count: 1 })
    ));
    assert_eq!(p.grip_index(0, 1).unwrap(), 1);
    assert!(matches!(
        p.grip_index(0, 2),
        Err(SolverError::GripIndex {
            robot: 0,
            grip: 2,
            count: 2
        })
    ));
    // From an object state, as LoadProblem::new.
    let obj = ObjectState::at_rest(2.0, nalgebra::Matrix3::identity());
    let g = Vector3::new(0.0, 0.0, -9.81);
    let q = CoupledProblem::new(obj.clone(), g, vec![good]).unwrap();
    assert_eq!(*q.wrench(), obj.required_wrench(&g));
}

/// On one-grip robots the coupled full-formulation methods are today's: the pseudo-inverse gives
/// the same wrenches as `LoadSolver`'s (the same KKT system in `h`, so to rounding: 1e-9 relative
/// for a solve of a well-conditioned 6(l+1) system), and Clarabel's full formulation the same
/// cost (variables F_k instead of h_k, same optimum; 1e-9 relative, as above).
#[test]
fn full_methods_on_separable_problems_match_load_solver() {
    let settings = SolverSettings::default();
    let mut compared = 0;
    for seed in 0..40 {
        let lp = random_problem(seed, 2 + seed as usize % 3);
        let cp = CoupledProblem::from(&lp);
        let mut old = LoadSolver::with_method(LoadMethod::PseudoInverse, &settings);
        let a = old.solve(&lp).unwrap().optimal().cloned().unwrap();
        let b = solver(LoadMethod::PseudoInverse)
            .solve(&cp)
            .unwrap()
            .optimal()
            .cloned()
            .unwrap();
        assert!(
            rel(a.cost, b.cost) <= 1e-9,
            "seed {seed}: {} vs {}",
            a.cost,
            b.cost
        );
        for (x, y) in a.grip_wrenches.iter().zip(&b.grip_wrenches) {
            assert!((x - y).amax() <= 1e-9 * (1.0 + x.amax()), "seed {seed}");
        }
        assert_eq!(a.violations.len(), b.violations.len(), "seed {seed}");
        let mut old = LoadSolver::with_method(LoadMethod::ClarabelFull, &settings);
        let a = old.solve(&lp).unwrap().optimal().cloned();
        let b = solver(LoadMethod::ClarabelFull)
            .solve(&cp)
            .unwrap()
            .optimal()
            .cloned();
        match (a, b) {
            (Some(a), Some(b)) => {
                compared += 1;
                assert!(
                    rel(a.cost, b.cost) <= 1e-9,
                    "seed {seed}: {} vs {}",
                    a.cost,
                    b.cost
                );
            }
            (None, None) => {}
            (a, b) => panic!("seed {seed}: {a:?} vs {b:?}"),
        }
    }
    assert!(compared > 10, "only {compared}");
}

#[test]
fn conversions_between_load_and_coupled_problems_round_trip() {
    let lp = random_problem(4, 3);
    let cp = CoupledProblem::from(&lp);
    assert_eq!(cp.num_grips(), 3);
    assert_eq!(cp.to_load_problem().unwrap(), lp);
    assert!(random_coupled(1).to_load_problem().is_none());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// On random coupled instances the exact solution satisfies KKT, and the active set run cold
    /// gives the same cost as the warm solver (1e-12 relative: both exact).
    #[test]
    fn coupled_kkt_holds(seed in 0u64..100_000) {
        let p = random_coupled(seed);
        let mut s = solver(LoadMethod::Exact);
        if let Some(d) = s.solve(&p).unwrap().optimal().cloned() {
            prop_assert_eq!(kkt_failure(&p, &d), None);
            let (_, cost) = torques_and_cost(&p, &d.alpha);
            prop_assert!(rel(cost, d.cost) <= 1e-12);
        }
    }
}

/// Two multi-grip robots (l = 4), and on every third instance a third grip on the first robot
/// (moving the waist and arm A's joints but one): exact vs Clarabel, verdict, KKT and cost
/// (tolerances as in `coupled_exact_matches_clarabel_on_shared_torso_instances`). A 20 000-instance
/// run of this and of the separable comparison found no mismatch.
#[test]
fn several_multi_grip_robots_and_three_grips_match_clarabel() {
    let mut exact = solver(LoadMethod::Exact);
    let mut clar = solver(LoadMethod::ClarabelReduced);
    let (mut feasible, mut infeasible) = (0, 0);
    for seed in 0..400u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let f = random_wrench(&mut rng);
        let t = [0.05, 0.2, 0.5, 2.0][rng.random_range(0..4)];
        let j = [0.0, 0.3, 0.6][rng.random_range(0..3)];
        let mut r1 = torso_robot(&mut rng, &f, 2, 3, (0.25, 0.25), t, j);
        let r2 = torso_robot(&mut rng, &f, 3, 1, (0.25, 0.25), t, j);
        if seed % 3 == 0 {
            let mut g = r1.grips[0].clone();
            g.jacobian.column_mut(1).fill(0.0);
            g.offset.x += 0.1;
            r1.grips.push(g);
        }
        let p = CoupledProblem::from_wrench(f, vec![r1, r2]).unwrap();
        let a = exact.solve(&p).unwrap().optimal().cloned();
        let b = clar.solve(&p).unwrap().optimal().cloned();
        match (a, b) {
            (Some(a), Some(b)) => {
                feasible += 1;
                assert_eq!(kkt_failure(&p, &a), None, "seed {seed}");
                assert!(
                    rel(a.cost, b.cost) <= 1e-9,
                    "seed {seed}: {} vs {}",
                    a.cost,
                    b.cost
                );
            }
            (None, None) => infeasible += 1,
            (a, b) => panic!("seed {seed}: exact {a:?} vs clarabel {b:?}"),
        }
    }
    assert!(
        feasible > 100 && infeasible > 50,
        "{feasible} feasible, {infeasible} infeasible"
    );
}
