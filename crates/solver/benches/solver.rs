//! Benchmarks of the Choi–Lee load distribution.
//!
//! * `exact/l=L`: the exact reduced-QP solve (quadratic knapsack, eq. 18) on prebuilt reduced
//!   data, L = 2, 3, 10, 100, 1000 robots (6 joints each);
//! * `build+exact/l=2`: building the reduced problem (eq. 3–17) from the robots' matrices and
//!   solving it exactly, recovering τ_i, h_i, F_i, Φ — the full hot path of [`LoadSolver::solve`];
//! * `closed_form/l=2`: the two-robot closed form (eq. 19–23) on reduced data, and
//!   `build+closed_form/l=2` through `LoadSolver`;
//! * `clarabel_reduced/l=L`, `clarabel_full/l=L` for L = 2, 3 with 6-joint robots, with the
//!   reference settings ([`ClarabelSettings::default`]: tolerances 1e-10, not Clarabel's 1e-8),
//!   including problem setup (Clarabel has no warm start here); `clarabel_full/l=2` solves the
//!   same instance as `build+exact/l=2`.
//!
//! Run: `cargo bench -p loadshare-solver --bench solver --
//! --warm-up-time 1 --measurement-time 3`.

use criterion::{Criterion, criterion_group, criterion_main};
use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::hint::black_box;

/// A feasible random problem: l robots with 6 joints, every robot's bounds bracket the share 1/l
/// (so Σα_min ≤ 1 ≤ Σα_max), many of them tight enough to be active.
fn feasible_problem(seed: u64, l: usize) -> LoadProblem {
    let mut rng = StdRng::seed_from_u64(seed);
    let f = Vector6::from_fn(|k, _| {
        if k < 3 {
            rng.random_range(-20.0..20.0)
        } else {
            rng.random_range(-5.0..5.0)
        }
    });
    let share = 1.0 / l as f64;
    let robots = (0..l)
        .map(|_| {
            let n = 6;
            let j = DMatrix::from_fn(6, n, |_, _| rng.random_range(-1.0..1.0));
            let r = Vector3::from_fn(|_, _| rng.random_range(-0.5..0.5));
            let u = DVector::from_fn(n, |_, _| rng.random_range(-5.0..5.0));
            let w = DVector::from_fn(n, |_, _| rng.random_range(0.1..3.0));
            let vf = torque_map(&j, &r) * f;
            let mut tmin = DVector::zeros(n);
            let mut tmax = DVector::zeros(n);
            for k in 0..n {
                let centre = share * vf[k] + u[k];
                let width = vf[k].abs() * share;
                tmax[k] = centre + width * rng.random_range(0.05..3.0);
                tmin[k] = centre - width * rng.random_range(0.05..3.0);
            }
            RobotTerms {
                jacobian: j,
                offset: r,
                bias: u,
                tau_min: tmin,
                tau_max: tmax,
                weights: w,
            }
        })
        .collect();
    LoadProblem::from_wrench(f, robots).expect("valid")
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("exact");
    for l in [2usize, 3, 10, 100, 1000] {
        let p = feasible_problem(7, l);
        let reduced = ReducedProblem::new(&p, &ReductionOptions::default()).unwrap();
        assert!(reduced.infeasibility.is_none());
        let mut solver = KnapsackSolver::new();
        let mut alpha = vec![0.0; l];
        g.bench_function(format!("l={l}"), |b| {
            b.iter(|| {
                solver
                    .solve_reduced(black_box(&reduced), &mut alpha)
                    .unwrap();
                black_box(alpha[0])
            })
        });
    }
    g.finish();

    let p2 = feasible_problem(11, 2);
    let mut solver = LoadSolver::new();
    assert!(solver.solve(&p2).unwrap().optimal().is_some());
    c.bench_function("build+exact/l=2", |b| {
        b.iter(|| {
            let out = solver.solve(black_box(&p2)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });
    let reduced2 = ReducedProblem::new(&p2, &ReductionOptions::default()).unwrap();
    c.bench_function("closed_form/l=2", |b| {
        b.iter(|| {
            let r = black_box(&reduced2);
            black_box(two_robot_closed_form(
                [r.a[0], r.a[1]],
                [r.b[0], r.b[1]],
                [r.alpha_min[0], r.alpha_min[1]],
                [r.alpha_max[0], r.alpha_max[1]],
            ))
        })
    });
    let mut cf = LoadSolver::with_backend(TwoRobotClosedForm);
    c.bench_function("build+closed_form/l=2", |b| {
        b.iter(|| {
            let out = cf.solve(black_box(&p2)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });

    let settings = ClarabelSettings::default();
    for l in [2usize, 3] {
        // l = 2: the same instance as `build+exact/l=2`, so the two can be compared directly.
        let p = if l == 2 {
            p2.clone()
        } else {
            feasible_problem(13, l)
        };
        let reduced = ReducedProblem::new(&p, &ReductionOptions::default()).unwrap();
        let mut alpha = vec![0.0; l];
        let mut cr = ClarabelReducedSolver::new(settings);
        let mut full = ClarabelFullSolver::new(settings);
        let mut wrenches = vec![Vector6::zeros(); l];
        c.bench_function(&format!("clarabel_reduced/l={l}"), |b| {
            b.iter(|| {
                black_box(cr.solve_reduced(black_box(&reduced), &mut alpha).unwrap());
            })
        });
        c.bench_function(&format!("clarabel_full/l={l}"), |b| {
            b.iter(|| black_box(full.solve_full(black_box(&p), &mut wrenches).unwrap()))
        });
    }
}

criterion_group!(solver_benches, benches);
criterion_main!(solver_benches);
