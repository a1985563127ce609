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
//! * `coupled/exact_torso`: the coupled exact solve ([`CoupledSolver`], active set) of one
//!   dual-arm torso robot (8 joints: the shared waist + 3 + 4 arm joints; 2 grips), the full hot
//!   path (assembly, warm-started QP, recovery); `coupled/separable_two_arms`: the same solver on
//!   two independent arms of the same size (4 and 4 joints, each its own waist copy; 2 grips),
//!   which takes today's knapsack path; `coupled/active_set_two_arms`: that separable instance
//!   through the active set (shortcut off), for the cost of the QP itself.
//!
//! * `friction/two_pads_tick`: the friction distribution ([`FrictionSolver`], issue #16) of two
//!   6-joint robots holding a 2 kg box by pads on opposite faces (SOCP: 24 corner-force
//!   variables, 8 cones, finite torque bounds), one tick with the default settings: the dense
//!   interior-point method (`friction_dense`, tolerance 1e-10);
//!   `friction/two_pads_tick_clarabel`: the same tick on Clarabel (`dense_ipm: false`, data
//!   overwritten in Clarabel with `update_*`, no rebuild; the path before the dense method);
//!   `friction/two_pads_tick_tol1e-8`: the Clarabel tick at Clarabel's default 1e-8;
//!   `friction/two_pads_rebuild`: a fresh Clarabel solver per tick (setup included);
//!   `friction/cwc_qp_clarabel_solve`: the smaller formulation for comparison, Clarabel's
//!   `solve` alone on the 6-D pad-wrench QP with Caron's 16-row CWC per pad (12 variables,
//!   linear cones; built once here, not a crate API).
//!
//! Run: `cargo bench -p loadshare-solver --bench solver --
//! --warm-up-time 1 --measurement-time 3` (`-- coupled` for the coupled group only).

use clarabel::solver::IPSolver;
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

/// The dual-arm torso instance of the `coupled` benches (8 joints, 2 grips) and its separable
/// counterpart (two 4-joint arms, each with a copy of the waist column).
fn torso_instances(seed: u64) -> (CoupledProblem, CoupledProblem) {
    let mut rng = StdRng::seed_from_u64(seed);
    let f = Vector6::new(3.0, -2.0, 25.0, 0.5, 1.0, -0.3);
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
    let (ra, rb) = (Vector3::new(0.1, 0.3, 0.0), Vector3::new(0.1, -0.3, 0.0));
    let u = DVector::from_fn(n, |_, _| rng.random_range(-2.0..2.0));
    let w = DVector::from_fn(n, |_, _| rng.random_range(0.5..2.0));
    let va = torque_map(&ja, &ra) * f;
    let vb = torque_map(&jb, &rb) * f;
    // Bounds around the torques at the shares (0.5, 0.5), some tight enough to bind.
    let mut tmin = DVector::zeros(n);
    let mut tmax = DVector::zeros(n);
    for j in 0..n {
        let centre = u[j] + 0.5 * (va[j] + vb[j]);
        let width = 0.5 * (va[j].abs() + vb[j].abs());
        tmax[j] = centre + width * rng.random_range(0.05..2.0);
        tmin[j] = centre - width * rng.random_range(0.05..2.0);
    }
    let torso = MultiGripRobot {
        grips: vec![
            GripTerms {
                jacobian: ja.clone(),
                offset: ra,
            },
            GripTerms {
                jacobian: jb.clone(),
                offset: rb,
            },
        ],
        bias: u.clone(),
        tau_min: tmin.clone(),
        tau_max: tmax.clone(),
        weights: w.clone(),
    };
    let coupled = CoupledProblem::from_wrench(f, vec![torso]).expect("valid");
    // Two independent arms of the same size: joints [waist, a1..a3] and [waist copy, b2..b4]
    // (4 + 4 = 8 joints, as the torso), each waist copy carrying half the bias; bounds around
    // each arm's own torques at the share 0.5, widths as above.
    let mut arm = |cols: [usize; 4], j: &DMatrix<f64>, r: Vector3<f64>| {
        let jac = j.select_columns(&cols);
        let v = torque_map(&jac, &r) * f;
        let bias = DVector::from_iterator(
            4,
            cols.iter().map(|&c| if c == 0 { 0.5 * u[0] } else { u[c] }),
        );
        let width = |k: usize| 0.5 * v[k].abs();
        let tau_max = DVector::from_fn(4, |k, _| {
            bias[k] + 0.5 * v[k] + width(k) * rng.random_range(0.05..2.0)
        });
        let tau_min = DVector::from_fn(4, |k, _| {
            bias[k] + 0.5 * v[k] - width(k) * rng.random_range(0.05..2.0)
        });
        MultiGripRobot {
            grips: vec![GripTerms {
                jacobian: jac,
                offset: r,
            }],
            bias,
            tau_min,
            tau_max,
            weights: DVector::from_iterator(4, cols.iter().map(|&c| w[c])),
        }
    };
    let arms = vec![arm([0, 1, 2, 3], &ja, ra), arm([0, 5, 6, 7], &jb, rb)];
    let separable = CoupledProblem::from_wrench(f, arms).expect("valid");
    (coupled, separable)
}

fn coupled_benches(c: &mut Criterion) {
    let (coupled, separable) = torso_instances(21);
    let settings = SolverSettings::default();
    let mut g = c.benchmark_group("coupled");
    let mut exact = CoupledSolver::with_method(LoadMethod::Exact, &settings);
    let d = exact.solve(&coupled).unwrap().optimal().cloned();
    let d = d.expect("bench instance is feasible");
    // The instance binds torque bounds (the QP is more than the unconstrained face), one of
    // them the shared waist's or an arm's.
    let binding = d
        .active
        .iter()
        .filter(|c| matches!(c.constraint, CoupledConstraint::Torque { .. }));
    assert!(
        binding.count() > 0,
        "no torque bound active: {:?}",
        d.active
    );
    g.bench_function("exact_torso", |b| {
        b.iter(|| {
            let out = exact.solve(black_box(&coupled)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });
    let mut knap = CoupledSolver::with_method(LoadMethod::Exact, &settings);
    assert!(
        knap.solve(&separable).unwrap().optimal().is_some(),
        "bench instance is feasible"
    );
    g.bench_function("separable_two_arms", |b| {
        b.iter(|| {
            let out = knap.solve(black_box(&separable)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });
    let mut qp = CoupledSolver::with_method(LoadMethod::Exact, &settings);
    qp.set_separable_shortcut(false);
    g.bench_function("active_set_two_arms", |b| {
        b.iter(|| {
            let out = qp.solve(black_box(&separable)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });
    let mut cold = CoupledSolver::with_method(LoadMethod::Exact, &settings);
    g.bench_function("exact_torso_cold", |b| {
        b.iter(|| {
            cold.reset_warm_start();
            let out = cold.solve(black_box(&coupled)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });
    g.finish();
}

/// The friction bench instance: a 2 kg box accelerating (0.3 m/s² along y, 0.4 up), held at
/// x = ±0.15 m by two 8 × 6 cm pads (μ = 0.6, margin 0.1, f_min = 2 N) of two 6-joint robots
/// with random well-conditioned Jacobians and bounds of ±80 N·m.
fn friction_instance() -> FrictionProblem {
    let mut rng = StdRng::seed_from_u64(5);
    let mut robot = |side: f64| {
        let mut j = DMatrix::from_fn(6, 6, |_, _| rng.random_range(-1.0..1.0));
        for k in 0..6 {
            j[(k, k)] += 2.0;
        }
        let mut r = RobotTerms::unbounded(
            j,
            Vector3::new(side * 0.15, 0.0, 0.0),
            DVector::from_fn(6, |_, _| rng.random_range(-2.0..2.0)),
        );
        r.tau_min = DVector::from_element(6, -80.0);
        r.tau_max = DVector::from_element(6, 80.0);
        r
    };
    let robots = vec![robot(1.0), robot(-1.0)];
    let pad = |side: f64| {
        PadContact::from_normal(
            Vector3::new(-side, 0.0, 0.0),
            Vector3::z(),
            [0.04, 0.03],
            0.6,
            0.1,
            2.0,
        )
        .expect("valid pad")
    };
    let mut object = ObjectState::at_rest(2.0, nalgebra::Matrix3::from_diagonal_element(0.02));
    object.acceleration = Vector3::new(0.0, 0.3, 0.4);
    FrictionProblem::new(
        object,
        Vector3::new(0.0, 0.0, -9.81),
        robots,
        vec![pad(1.0), pad(-1.0)],
    )
    .expect("valid friction problem")
}

fn friction_benches(c: &mut Criterion) {
    let problem = friction_instance();
    let mut g = c.benchmark_group("friction");
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    assert!(
        solver.solve(&problem).unwrap().optimal().is_some(),
        "bench instance is feasible"
    );
    g.bench_function("two_pads_tick", |b| {
        b.iter(|| {
            let out = solver.solve(black_box(&problem)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });
    let clarabel_only = FrictionSettings {
        dense_ipm: false,
        ..FrictionSettings::default()
    };
    let mut solver_cl = FrictionSolver::new(clarabel_only);
    assert!(solver_cl.solve(&problem).unwrap().optimal().is_some());
    eprintln!(
        "friction bench instance: {} dense iterations, {} Clarabel iterations",
        solver.iterations(),
        solver_cl.iterations()
    );
    g.bench_function("two_pads_tick_clarabel", |b| {
        b.iter(|| {
            let out = solver_cl.solve(black_box(&problem)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });
    let loose = FrictionSettings {
        clarabel: ClarabelSettings {
            tolerance: 1e-8,
            ..ClarabelSettings::default()
        },
        ..FrictionSettings::default()
    };
    let mut solver8 = FrictionSolver::new(FrictionSettings {
        dense_ipm: false,
        ..loose
    });
    g.bench_function("two_pads_tick_tol1e-8", |b| {
        b.iter(|| {
            let out = solver8.solve(black_box(&problem)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });
    g.bench_function("two_pads_rebuild", |b| {
        b.iter(|| {
            let mut s = FrictionSolver::new(clarabel_only);
            let out = s.solve(black_box(&problem)).unwrap();
            black_box(out.optimal().map(|d| d.cost))
        })
    });
    let mut cwc = cwc_qp(&problem);
    cwc.solve();
    eprintln!("CWC QP: {} Clarabel iterations", cwc.solution.iterations);
    g.bench_function("cwc_qp_clarabel_solve", |b| {
        b.iter(|| {
            cwc.solve();
            black_box(cwc.solution.obj_val)
        })
    });
    g.finish();
}

/// The 6-D formulation: variables the pad wrenches F_i (world), cost Σ τᵀQτ, Σ R_i F_i = F,
/// torque bounds, and per pad Caron et al.'s CWC rows (pyramidal corners, μ'/√2: the inner
/// approximation of the corner cones) plus the minimum normal force.
fn cwc_qp(problem: &FrictionProblem) -> clarabel::solver::DefaultSolver<f64> {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, SupportedConeT};
    let robots = problem.robots();
    let nx = 6 * robots.len();
    let mut p = DMatrix::zeros(nx, nx);
    let mut q = vec![0.0; nx];
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut b = Vec::new();
    for k in 0..6 {
        let mut row = vec![0.0; nx];
        for (i, r) in robots.iter().enumerate() {
            let ri = wrench_transfer(&r.offset);
            for c in 0..6 {
                row[6 * i + c] = ri[(k, c)];
            }
        }
        rows.push(row);
        b.push(problem.wrench()[k]);
    }
    for (i, (r, pad)) in robots.iter().zip(problem.pads()).enumerate() {
        let jt = r.jacobian.transpose();
        let qd = DMatrix::from_diagonal(&r.weights);
        p.view_mut((6 * i, 6 * i), (6, 6))
            .copy_from(&(jt.transpose() * &qd * &jt * 2.0));
        let g = jt.transpose() * &qd * &r.bias * 2.0;
        q[6 * i..6 * i + 6].copy_from_slice(g.as_slice());
        for j in 0..r.dof() {
            for (sign, lim) in [(1.0, r.tau_max[j]), (-1.0, r.tau_min[j])] {
                if lim.is_finite() {
                    let mut row = vec![0.0; nx];
                    for c in 0..6 {
                        row[6 * i + c] = sign * jt[(j, c)];
                    }
                    rows.push(row);
                    b.push(sign * (lim - r.bias[j]));
                }
            }
        }
        let (x, y, mu) = (
            pad.half_size[0],
            pad.half_size[1],
            pad.planned_mu() / 2f64.sqrt(),
        );
        let mut u = vec![
            [-1.0, 0.0, -mu, 0.0, 0.0, 0.0],
            [1.0, 0.0, -mu, 0.0, 0.0, 0.0],
            [0.0, -1.0, -mu, 0.0, 0.0, 0.0],
            [0.0, 1.0, -mu, 0.0, 0.0, 0.0],
            [0.0, 0.0, -y, -1.0, 0.0, 0.0],
            [0.0, 0.0, -y, 1.0, 0.0, 0.0],
            [0.0, 0.0, -x, 0.0, -1.0, 0.0],
            [0.0, 0.0, -x, 0.0, 1.0, 0.0],
        ];
        for s1 in [-1.0, 1.0] {
            for s2 in [-1.0, 1.0] {
                u.push([s1 * y, s2 * x, -mu * (x + y), -s1 * mu, -s2 * mu, -1.0]);
                u.push([s1 * y, s2 * x, -mu * (x + y), s1 * mu, s2 * mu, 1.0]);
            }
        }
        u.push([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]);
        let rt = pad.rotation.transpose();
        for (k, uk) in u.iter().enumerate() {
            let mut row = vec![0.0; nx];
            for c in 0..6 {
                // Pad-frame wrench = blockdiag(Rᵀ, Rᵀ) F_i.
                let (blk, cc) = (c / 3, c % 3);
                row[6 * i + c] = (0..3).map(|m| uk[3 * blk + m] * rt[(m, cc)]).sum();
            }
            rows.push(row);
            b.push(if k == 16 { -pad.min_normal_force } else { 0.0 });
        }
    }
    let a = DMatrix::from_fn(rows.len(), nx, |r, c| rows[r][c]);
    let csc = |m: &DMatrix<f64>, upper: bool| {
        let mut colptr = vec![0];
        let (mut rv, mut nz) = (Vec::new(), Vec::new());
        for c in 0..m.ncols() {
            for r in 0..m.nrows() {
                if (!upper || r <= c) && m[(r, c)] != 0.0 {
                    rv.push(r);
                    nz.push(m[(r, c)]);
                }
            }
            colptr.push(rv.len());
        }
        CscMatrix::new(m.nrows(), m.ncols(), colptr, rv, nz)
    };
    let cones = [
        SupportedConeT::ZeroConeT(6),
        SupportedConeT::NonnegativeConeT(b.len() - 6),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .expect("valid settings");
    DefaultSolver::new(&csc(&p, true), &q, &csc(&a, false), &b, &cones, settings)
        .expect("valid CWC QP")
}

criterion_group!(solver_benches, benches, coupled_benches, friction_benches);
criterion_main!(solver_benches);
