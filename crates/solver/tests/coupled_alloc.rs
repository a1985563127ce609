//! The coupled exact solve allocates nothing after warm-up: `CoupledSolver::solve` (assembly,
//! phase 1, active set, recovery, and an infeasibility certificate) performs zero heap
//! allocations across changing data of the same shape, for a coupled problem (dual-arm torso)
//! and for a separable one (the knapsack path). Uses the counting global allocator (this test
//! binary holds a single test, so no other test thread allocates meanwhile).

mod ld_common;

use ld_common::random_problem;
use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A dual-arm robot (waist + 3 + 4 joints, 2 grips) plus a 6-joint single-grip robot; data
/// drawn from `seed`, bounds from a fixed generator so some instances bind the waist and some
/// are infeasible.
fn torso_problem(seed: u64) -> CoupledProblem {
    let mut rng = StdRng::seed_from_u64(seed);
    let f = Vector6::from_fn(|k, _| {
        if k < 3 {
            rng.random_range(-20.0..20.0)
        } else {
            rng.random_range(-5.0..5.0)
        }
    });
    let n = 8;
    let mut ja = DMatrix::zeros(6, n);
    let mut jb = DMatrix::zeros(6, n);
    for c in 0..n {
        for r in 0..6 {
            if c <= 3 {
                ja[(r, c)] = rng.random_range(-1.0..1.0);
            }
            if c == 0 || c > 3 {
                jb[(r, c)] = rng.random_range(-1.0..1.0);
            }
        }
    }
    let (ra, rb) = (Vector3::new(0.2, 0.3, 0.0), Vector3::new(0.2, -0.3, 0.0));
    let va = torque_map(&ja, &ra) * f;
    let vb = torque_map(&jb, &rb) * f;
    let u = DVector::from_fn(n, |_, _| rng.random_range(-2.0..2.0));
    let mut tmin = DVector::zeros(n);
    let mut tmax = DVector::zeros(n);
    for j in 0..n {
        let shift = if rng.random_bool(0.2) {
            rng.random_range(-0.5..0.5)
        } else {
            0.0
        };
        let centre = u[j] + (0.35 + shift) * va[j] + 0.35 * vb[j];
        let width = 0.3 * (va[j].abs() + vb[j].abs());
        tmax[j] = centre + width * rng.random_range(0.0..1.0);
        tmin[j] = centre - width * rng.random_range(0.0..1.0);
    }
    let torso = MultiGripRobot {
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
        weights: DVector::from_element(n, 1.0),
    };
    let mut other: MultiGripRobot = random_problem(seed + 500, 1).robots()[0].clone().into();
    let v = torque_map(&other.grips[0].jacobian, &other.grips[0].offset) * f;
    for j in 0..other.dof() {
        let centre = other.bias[j] + 0.3 * v[j];
        other.tau_max[j] = centre + v[j].abs();
        other.tau_min[j] = centre - v[j].abs();
    }
    CoupledProblem::from_wrench(f, vec![torso, other]).expect("valid")
}

#[test]
fn coupled_solve_allocates_nothing_after_warm_up() {
    // Same shape throughout: the single robot's joint count is fixed by its seed.
    let base = torso_problem(1);
    let mut rng = StdRng::seed_from_u64(3);
    let coupled: Vec<CoupledProblem> = (0..60)
        .map(|k| {
            let mut p = torso_problem(100 + k);
            // Keep the second robot's shape of `base` (replace it by base's, biases jittered).
            let mut r = base.robots()[1].clone();
            r.bias
                .iter_mut()
                .for_each(|u| *u += rng.random_range(-0.2..0.2));
            let torso = p.robots()[0].clone();
            p = CoupledProblem::from_wrench(*p.wrench(), vec![torso, r]).unwrap();
            p
        })
        .collect();
    let lp = random_problem(1, 4);
    let separable: Vec<CoupledProblem> = (0..20)
        .map(|k| {
            let mut p = lp.clone();
            p.set_wrench(lp.wrench() * (0.5 + 0.05 * k as f64)).unwrap();
            CoupledProblem::from(&p)
        })
        .collect();
    // One solver per shape (a shape change may reallocate the per-robot torque vectors).
    let settings = SolverSettings::default();
    let mut coupled_solver = CoupledSolver::with_method(LoadMethod::Exact, &settings);
    let mut separable_solver = CoupledSolver::with_method(LoadMethod::Exact, &settings);
    let runs = [
        (&mut coupled_solver, &coupled),
        (&mut separable_solver, &separable),
    ];
    for (solver, problems) in runs {
        for p in problems.iter() {
            solver.solve(p).unwrap(); // warm-up (grows every buffer to the largest need)
        }
    }
    let (mut optimal, mut infeasible) = (0, 0);
    // (Buffers of the in-place update below, allocated before counting.)
    let mut tick = coupled[0].clone();
    let mut spare = tick.robots()[0].clone();
    // This thread's allocations only: the solve runs here, and the test harness's own thread
    // may allocate meanwhile on a loaded machine (CI saw 4 once with the global count).
    let before = alloc_counter::thread_allocations();
    let runs = [
        (&mut coupled_solver, &coupled),
        (&mut separable_solver, &separable),
    ];
    for (solver, problems) in runs {
        for p in problems.iter() {
            match solver.solve(p).unwrap() {
                CoupledOutcome::Optimal(_) => optimal += 1,
                CoupledOutcome::Infeasible(_) => infeasible += 1,
            }
        }
    }
    // The per-tick update in place: refill the robot's buffers and swap them in with
    // `set_robot` (validation only; the previous data comes back to be refilled next tick).
    for p in &coupled {
        let src = &p.robots()[0];
        for (g, s) in spare.grips.iter_mut().zip(&src.grips) {
            g.jacobian.copy_from(&s.jacobian);
            g.offset = s.offset;
        }
        spare.bias.copy_from(&src.bias);
        spare.tau_min.copy_from(&src.tau_min);
        spare.tau_max.copy_from(&src.tau_max);
        spare.weights.copy_from(&src.weights);
        spare = tick.set_robot(0, spare).unwrap();
        tick.set_wrench(*p.wrench()).unwrap();
        coupled_solver.solve(&tick).unwrap();
    }
    let after = alloc_counter::thread_allocations();
    assert!(
        optimal > 10 && infeasible > 5,
        "{optimal} optimal, {infeasible} infeasible: both paths must run"
    );
    assert_eq!(
        after - before,
        0,
        "solve allocated {} times",
        after - before
    );
}
