//! The hot path allocates nothing: after a warm-up call, `LoadSolver::solve` (reduction, exact
//! solve, recovery) performs zero heap allocations, also across changing data of the same shape.
//! Uses a counting global allocator (this test binary only).

mod ld_common;

use ld_common::random_problem;
use loadshare_solver::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

#[test]
fn solve_allocates_nothing_after_warm_up() {
    // Problems of one shape (4 robots, fixed joint counts) with different data: the bounds of
    // one random problem, different wrenches and bias torques.
    let base = random_problem(1, 4);
    let mut rng = StdRng::seed_from_u64(5);
    let same_shape: Vec<LoadProblem> = (0..40)
        .map(|k| {
            let mut p = base.clone();
            let scale = if k == 0 {
                1.0
            } else {
                rng.random_range(0.2..1.5)
            };
            p.set_wrench(base.wrench() * scale).unwrap();
            for i in 0..4 {
                let mut r = p.robot(i).unwrap().clone();
                r.bias
                    .iter_mut()
                    .for_each(|u| *u += rng.random_range(-0.5..0.5));
                p.set_robot(i, r).unwrap();
            }
            p
        })
        .collect();
    let mut solver = LoadSolver::new();
    let mut feasible = 0;
    for p in &same_shape {
        solver.solve(p).unwrap(); // warm-up (grows buffers to the largest need)
    }
    let before = alloc_counter::allocations();
    for p in &same_shape {
        if solver.solve(p).unwrap().optimal().is_some() {
            feasible += 1;
        }
    }
    let after = alloc_counter::allocations();
    assert!(
        feasible > 0,
        "no feasible instance exercised the recovery path"
    );
    assert_eq!(
        after - before,
        0,
        "solve allocated {} times",
        after - before
    );
}
