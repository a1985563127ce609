//! The friction load distribution (issue #16): two robots hold a box by pressing pads on
//! opposite faces. Every quantity compared is recomputed here from the problem's matrices
//! (`wrench_transfer`, the pads' rotations and corners), not read back from the solver, and the
//! independent check is Caron, Pham & Nakamura's closed-form contact wrench cone (ICRA 2015).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const G: f64 = 9.81;
/// Half-width of the box along x: the pads sit at x = ±W.
const W: f64 = 0.15;

/// The pad at +x (robot 0, inward normal −x) or at −x (robot 1, normal +x), rectangle edges
/// along z (a) and y (b).
fn pad(side: f64, mu: f64, margin: f64, f_min: f64) -> PadContact {
    PadContact::from_normal(
        Vector3::new(-side, 0.0, 0.0),
        Vector3::z(),
        [0.04, 0.03],
        mu,
        margin,
        f_min,
    )
    .unwrap()
}

/// A "robot" whose six joints are the six components of its pad wrench (J = I, τ = F_i),
/// unbounded, unit weights, no bias: the cost is Σ ‖F_i‖².
fn identity_robot(side: f64) -> RobotTerms {
    RobotTerms::unbounded(
        DMatrix::identity(6, 6),
        Vector3::new(side * W, 0.0, 0.0),
        DVector::zeros(6),
    )
}

fn box_state(mass: f64, acceleration: Vector3<f64>) -> ObjectState {
    let mut s = ObjectState::at_rest(mass, Matrix3::from_diagonal_element(0.05 * mass.max(0.1)));
    s.acceleration = acceleration;
    s
}

fn two_pad_problem(
    mass: f64,
    acc: Vector3<f64>,
    mu: f64,
    margin: f64,
    f_min: f64,
) -> FrictionProblem {
    FrictionProblem::new(
        box_state(mass, acc),
        Vector3::new(0.0, 0.0, -G),
        vec![identity_robot(1.0), identity_robot(-1.0)],
        vec![pad(1.0, mu, margin, f_min), pad(-1.0, mu, margin, f_min)],
    )
    .unwrap()
}

/// Consistency of an optimal distribution, recomputed from the problem: Σ R_i F_i = F, the
/// pad wrench is the corners' wrench, the torques are u + Jᵀ F within bounds, every corner in
/// its margined cone. Tolerances: Clarabel's 1e-10 feasibility tolerance is relative to the
/// data's scale (forces ~ 10–200 N here), so residuals ≤ 1e-9 × (1 + ‖F‖) and cone slack
/// ≥ −1e-8 × (1 + normal force) hold with a margin of 10–100.
fn check_consistency(problem: &FrictionProblem, d: &FrictionDistribution) {
    let f = problem.wrench();
    let scale = 1.0 + f.norm();
    let mut sum = Vector6::zeros();
    for (i, (r, (p, rep))) in problem
        .robots()
        .iter()
        .zip(problem.pads().iter().zip(&d.pads))
        .enumerate()
    {
        // The pad wrench from the corner forces, recomputed: [R Σ c; R Σ p × c].
        let (mut fp, mut mp) = (Vector3::zeros(), Vector3::zeros());
        for (c, pc) in rep.corner_forces.iter().zip(p.corners()) {
            fp += c;
            mp += pc.cross(c);
            let slack = p.planned_mu() * c.z - c.xy().norm();
            assert!(
                slack >= -1e-8 * (1.0 + rep.normal_force),
                "pad {i}: corner outside cone, slack {slack}"
            );
        }
        let fw = p.rotation * fp;
        let mw = p.rotation * mp;
        let wrench = Vector6::new(fw.x, fw.y, fw.z, mw.x, mw.y, mw.z);
        assert!(
            (wrench - rep.wrench).norm() <= 1e-9 * scale,
            "pad {i}: wrench {wrench} vs {}",
            rep.wrench
        );
        assert!((rep.normal_force - fp.z).abs() <= 1e-9 * scale);
        assert!(rep.normal_force >= p.min_normal_force - 1e-9 * scale);
        sum += wrench_transfer(&r.offset) * wrench;
        let tau = &r.bias + r.jacobian.transpose() * wrench;
        assert!((&tau - &d.torques[i]).norm() <= 1e-9 * scale);
        for j in 0..r.dof() {
            assert!(
                tau[j] <= r.tau_max[j] + 1e-9 * scale,
                "robot {i} joint {j}: {} > {}",
                tau[j],
                r.tau_max[j]
            );
            assert!(
                tau[j] >= r.tau_min[j] - 1e-9 * scale,
                "robot {i} joint {j}: {} < {}",
                tau[j],
                r.tau_min[j]
            );
        }
    }
    assert!(
        (sum - f).norm() <= 1e-9 * scale,
        "Σ R_i F_i = {sum}, F = {f}"
    );
    assert!((d.resultant - f).norm() <= 1e-9 * scale);
}

#[test]
fn static_hold_squeezes_exactly_m_g_over_two_mu_prime() {
    // Why the least-torque squeeze is the smallest one that keeps the cones: with J = I the cost
    // is Σ ‖F_i‖². The x-balance makes both normal forces equal (n), the tangential forces add up
    // to m g, so every feasible point has n ≥ max_i ‖t_i‖ / μ' ≥ m g / (2 μ') (the pad's force is
    // in the μ' cone because its corners' are) and Σ ‖t_i‖² ≥ (m g)² / 2. The symmetric point
    // n = m g / (2 μ'), t_i = m g / 2, zero pad moments (equal corners) reaches both lower bounds
    // at once, so it is the optimum: squeezing harder only adds n² to the cost. The cost is
    // strictly convex in the wrenches, so the normal force is unique.
    let (mass, mu, margin) = (2.0, 0.5, 0.1);
    let problem = two_pad_problem(mass, Vector3::zeros(), mu, margin, 1.0);
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    let d = solver.solve(&problem).unwrap().optimal().unwrap().clone();
    check_consistency(&problem, &d);
    let mu_p = mu / (1.0 + margin);
    let predicted = mass * G / (2.0 * mu_p);
    for (i, rep) in d.pads.iter().enumerate() {
        // 1e-6 relative: the cone is active, and the interior-point solution is within
        // gap/multiplier ≈ 1e-10 × 400 / 20 N of the boundary (a few 1e-9 N): 1e-6 leaves 1e4.
        assert!(
            rep.normal_force >= predicted * (1.0 - 1e-9),
            "pad {i}: {} < {predicted}",
            rep.normal_force
        );
        assert!(
            (rep.normal_force - predicted).abs() <= 1e-6 * predicted,
            "pad {i}: normal {} vs {predicted}",
            rep.normal_force
        );
        // The cone is tight: the margin w.r.t. μ' is ~0, w.r.t. μ it is (μ − μ') c_z > 0 at every
        // corner (the smallest corner normal force is at least 0 …).
        assert!(
            rep.friction_margin.abs() <= 1e-6 * predicted,
            "margin {}",
            rep.friction_margin
        );
        assert!(rep.true_friction_margin >= -1e-9);
        // The squeeze is the internal part: the normal force is entirely internal (the
        // resultant has no x force), n · f_int = n.
        assert!((rep.internal_normal_force - rep.normal_force).abs() <= 1e-6 * predicted);
        // Centre of pressure at the pad centre (no pad moment at the optimum), 1e-6 m.
        assert!(
            rep.centre_of_pressure[0].abs() <= 1e-6 && rep.centre_of_pressure[1].abs() <= 1e-6,
            "{:?}",
            rep.centre_of_pressure
        );
    }
    // The internal part equals the crate's Euclidean projector's, 1e-9 × scale.
    let offsets: Vec<_> = problem.robots().iter().map(|r| r.offset).collect();
    let grasp = GraspMatrix::rigid(&offsets).unwrap();
    let proj = InternalForceProjector::euclidean(&grasp);
    let wrenches: Vec<_> = d.pads.iter().map(|p| p.wrench).collect();
    let mut out = vec![Vector6::zeros(); 2];
    proj.project_grip_wrenches_into(&wrenches, &mut out)
        .unwrap();
    for (o, rep) in out.iter().zip(&d.pads) {
        assert!((o - rep.internal_wrench).norm() <= 1e-9 * (1.0 + predicted));
    }
    println!(
        "static hold: normal forces {:.9} {:.9} N, predicted {predicted:.9} N, {} iterations",
        d.pads[0].normal_force, d.pads[1].normal_force, d.iterations
    );
}

#[test]
fn min_normal_force_binds_when_friction_needs_less() {
    // μ large: m g / (2 μ') = 2 × 9.81 / 2 / 2 ≈ 4.9 N < f_min = 30 N, so the normal force is
    // exactly f_min (the same argument: any larger squeeze only adds cost). 1e-6 relative as above.
    let problem = two_pad_problem(2.0, Vector3::zeros(), 2.0, 0.0, 30.0);
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    let d = solver.solve(&problem).unwrap().optimal().unwrap().clone();
    check_consistency(&problem, &d);
    for rep in &d.pads {
        assert!(
            (rep.normal_force - 30.0).abs() <= 1e-6 * 30.0,
            "{}",
            rep.normal_force
        );
        assert!(rep.friction_margin > 0.0);
    }
}

/// A robot with a random full-rank 6 × n Jacobian (entries in [−1, 1] plus 2 I on the top
/// square), random bias, weights, and bounds `±limit` around zero (or infinite).
fn random_robot(rng: &mut StdRng, side: f64, n: usize, limit: f64) -> RobotTerms {
    let mut j = DMatrix::from_fn(6, n, |_, _| rng.random_range(-1.0..1.0));
    for k in 0..6.min(n) {
        j[(k, k)] += 2.0;
    }
    let mut r = RobotTerms::unbounded(
        j,
        Vector3::new(
            side * W,
            rng.random_range(-0.02..0.02),
            rng.random_range(-0.02..0.02),
        ),
        DVector::from_fn(n, |_, _| rng.random_range(-2.0..2.0)),
    );
    r.weights = DVector::from_fn(n, |_, _| rng.random_range(0.2..3.0));
    r.tau_min = DVector::from_element(n, -limit);
    r.tau_max = DVector::from_element(n, limit);
    r
}

/// A tilted pad (normal mostly ∓x, slightly tilted), random μ.
fn random_pad(rng: &mut StdRng, side: f64, mu: f64) -> PadContact {
    let n = Vector3::new(
        -side,
        rng.random_range(-0.1..0.1),
        rng.random_range(-0.1..0.1),
    );
    let e = Vector3::new(
        rng.random_range(-0.2..0.2),
        rng.random_range(-1.0..1.0),
        1.0,
    );
    PadContact::from_normal(n, e, [0.05, 0.03], mu, 0.2, 2.0).unwrap()
}

fn random_problem(seed: u64, limit: f64) -> FrictionProblem {
    random_problem_mu(seed, limit, 1.0)
}

/// [`random_problem`] with every μ multiplied by `boost`.
fn random_problem_mu(seed: u64, limit: f64, boost: f64) -> FrictionProblem {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut s = box_state(
        3.0,
        Vector3::new(
            0.0,
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ),
    );
    s.angular_acceleration = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
    let mu = boost * rng.random_range(0.5..1.0);
    FrictionProblem::new(
        s,
        Vector3::new(0.0, 0.0, -G),
        vec![
            random_robot(&mut rng, 1.0, 7, limit),
            random_robot(&mut rng, -1.0, 6, limit),
        ],
        vec![
            random_pad(&mut rng, 1.0, mu),
            random_pad(&mut rng, -1.0, mu),
        ],
    )
    .unwrap()
}

#[test]
fn kkt_consistency_random_bounded_instances() {
    // Each instance twice: unbounded, then with joint j bounded at ±(|τ*_j| + 5) N·m around the
    // unbounded optimum τ*, except the most loaded joint, bounded at 0.97 |τ*_j|: that bound
    // must bind (or the instance turns infeasible).
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    let (mut solved, mut active) = (0, 0);
    for seed in 0..20 {
        // μ doubled (1–2): with μ in 0.5–1 three instances in four are friction-limited, and a 3 %
        // cut of one joint's torque makes them infeasible (checked against Caron's CWC).
        let free = random_problem_mu(seed, f64::INFINITY, 2.0);
        let d = solver.solve(&free).unwrap().optimal().unwrap().clone();
        check_consistency(&free, &d);
        let mut robots = free.robots().to_vec();
        let mut worst = (0, 0, 0.0f64);
        for (i, (r, t)) in robots.iter_mut().zip(&d.torques).enumerate() {
            for j in 0..r.dof() {
                r.tau_max[j] = t[j].abs() + 5.0;
                r.tau_min[j] = -(t[j].abs() + 5.0);
                if t[j].abs() > worst.2 {
                    worst = (i, j, t[j].abs());
                }
            }
        }
        let (wi, wj, wt) = worst;
        let limit = 0.97 * wt;
        robots[wi].tau_max[wj] = limit;
        robots[wi].tau_min[wj] = -limit;
        let problem =
            FrictionProblem::from_wrench(*free.wrench(), robots, free.pads().to_vec()).unwrap();
        if let FrictionOutcome::Optimal(d) = solver.solve(&problem).unwrap() {
            let d = d.clone();
            check_consistency(&problem, &d);
            solved += 1;
            // Active: within 1e-6 × limit of it (the interior-point solution is ~1e-9 × scale
            // inside).
            if limit - d.torques[wi][wj].abs() <= 1e-6 * limit {
                active += 1;
            }
        }
    }
    println!(
        "{solved} of 20 feasible with the most loaded joint at 0.97 x its free torque, {active} with it active"
    );
    assert!(
        solved >= 15 && active == solved,
        "{solved} feasible, {active} active"
    );
}

/// Caron, Pham & Nakamura (2015), the contact wrench cone of a rectangle of half-sizes (X, Y)
/// with **pyramidal** friction μ at its corners, in the contact frame (z normal), wrench
/// (f_x, f_y, f_z, τ_x, τ_y, τ_z) about the centre: `U w ≤ 0`, 16 rows (their eq. 15–16:
/// |f_x|, |f_y| ≤ μ f_z; |τ_x| ≤ Y f_z; |τ_y| ≤ X f_z; τ_min ≤ τ_z ≤ τ_max with
/// τ_min = −μ(X+Y) f_z + |Y f_x − μ τ_x| + |X f_y − μ τ_y| and
/// τ_max = μ(X+Y) f_z − |Y f_x + μ τ_x| − |X f_y + μ τ_y|).
fn cwc_rows(x: f64, y: f64, mu: f64) -> Vec<[f64; 6]> {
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
    // τ_z ≥ τ_min: for each sign pair (s1, s2): s1 (Y f_x − μ τ_x) + s2 (X f_y − μ τ_y)
    //   − μ (X+Y) f_z − τ_z ≤ 0.
    // τ_z ≤ τ_max: s1 (Y f_x + μ τ_x) + s2 (X f_y + μ τ_y) − μ (X+Y) f_z + τ_z ≤ 0.
    for s1 in [-1.0, 1.0] {
        for s2 in [-1.0, 1.0] {
            u.push([s1 * y, s2 * x, -mu * (x + y), -s1 * mu, -s2 * mu, -1.0]);
            u.push([s1 * y, s2 * x, -mu * (x + y), s1 * mu, s2 * mu, 1.0]);
        }
    }
    u
}

fn cwc_max_violation(pad: &PadContact, w_pad: &Vector6<f64>, mu: f64) -> f64 {
    cwc_rows(pad.half_size[0], pad.half_size[1], mu)
        .iter()
        .map(|r| (0..6).map(|k| r[k] * w_pad[k]).sum::<f64>())
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn cwc_transcription_contains_pyramid_corner_wrenches_and_is_tight() {
    // Check of the check: every wrench of four corner forces in their friction *pyramids* is in
    // the closed-form CWC (Caron's theorem, one direction), and the CWC's rows are tight (each is
    // reached, max row value ≈ 0 for some corner forces), so the transcription is neither too
    // small nor loose. 1e-12 × scale: only rounding.
    let mut rng = StdRng::seed_from_u64(7);
    let pad = pad(1.0, 0.6, 0.0, 0.0);
    let mu = 0.6;
    let mut best = [f64::NEG_INFINITY; 16];
    for _ in 0..20000 {
        let mut w = Vector6::zeros();
        for p in pad.corners() {
            let fz: f64 = rng.random_range(0.0..10.0);
            // Pyramid: |f_x|, |f_y| ≤ μ f_z; sample the boundary often so the rows are reached.
            let pick = |r: &mut StdRng| match r.random_range(0..3) {
                0 => mu * fz,
                1 => -mu * fz,
                _ => r.random_range(-mu * fz..=mu * fz),
            };
            let c = Vector3::new(
                pick(&mut rng),
                pick(&mut rng),
                fz * (rng.random_range(0..4) as f64).min(1.0),
            );
            let c = Vector3::new(
                c.x.clamp(-mu * c.z, mu * c.z),
                c.y.clamp(-mu * c.z, mu * c.z),
                c.z,
            );
            let m = p.cross(&c);
            w += Vector6::new(c.x, c.y, c.z, m.x, m.y, m.z);
        }
        for (k, r) in cwc_rows(pad.half_size[0], pad.half_size[1], mu)
            .iter()
            .enumerate()
        {
            let v: f64 = (0..6).map(|i| r[i] * w[i]).sum();
            let scale = 1.0 + w.norm();
            assert!(
                v <= 1e-12 * scale,
                "row {k}: {v} > 0 for pyramid wrench {w}"
            );
            best[k] = best[k].max(v / scale);
        }
    }
    // Tightness: every row comes within 1e-9 of 0 on some sample with corners at the pyramid's
    // edges (the sampler puts each tangential component on its bound 2/3 of the time).
    for (k, b) in best.iter().enumerate() {
        assert!(*b >= -1e-9, "row {k} never tight (best {b})");
    }
}

/// The same distribution problem with the CWC of pyramidal friction μ_cwc as linear
/// constraints (variables: the pad wrenches F_i, world), solved directly with Clarabel here:
/// an independent formulation. Returns the cost Σ τᵀ Q τ, or None if infeasible.
fn cwc_cost(problem: &FrictionProblem, mu_scale: f64) -> Option<f64> {
    let robots = problem.robots();
    let pads = problem.pads();
    let l = robots.len();
    let nx = 6 * l;
    let mut p = DMatrix::zeros(nx, nx);
    let mut q = vec![0.0; nx];
    let mut a_rows: Vec<Vec<f64>> = Vec::new();
    let mut b = Vec::new();
    // Σ R_i F_i = F.
    for k in 0..6 {
        let mut row = vec![0.0; nx];
        for (i, r) in robots.iter().enumerate() {
            let ri = wrench_transfer(&r.offset);
            for c in 0..6 {
                row[6 * i + c] = ri[(k, c)];
            }
        }
        a_rows.push(row);
        b.push(problem.wrench()[k]);
    }
    for (i, (r, pad)) in robots.iter().zip(pads).enumerate() {
        let jt = r.jacobian.transpose();
        let qd = DMatrix::from_diagonal(&r.weights);
        let h = jt.transpose() * &qd * &jt * 2.0;
        p.view_mut((6 * i, 6 * i), (6, 6)).copy_from(&h);
        let g = jt.transpose() * &qd * &r.bias * 2.0;
        for c in 0..6 {
            q[6 * i + c] = g[c];
        }
        for j in 0..r.dof() {
            for (sign, lim) in [(1.0, r.tau_max[j]), (-1.0, r.tau_min[j])] {
                if lim.is_finite() {
                    let mut row = vec![0.0; nx];
                    for c in 0..6 {
                        row[6 * i + c] = sign * jt[(j, c)];
                    }
                    a_rows.push(row);
                    b.push(sign * (lim - r.bias[j]));
                }
            }
        }
        // Pad frame wrench = blockdiag(Rᵀ, Rᵀ) F_i.
        let mut t = DMatrix::zeros(6, 6);
        t.view_mut((0, 0), (3, 3))
            .copy_from(&pad.rotation.transpose());
        t.view_mut((3, 3), (3, 3))
            .copy_from(&pad.rotation.transpose());
        let mut rows = cwc_rows(
            pad.half_size[0],
            pad.half_size[1],
            pad.planned_mu() * mu_scale,
        );
        rows.push([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]);
        for (k, u) in rows.iter().enumerate() {
            let mut row = vec![0.0; nx];
            for c in 0..6 {
                row[6 * i + c] = (0..6).map(|m| u[m] * t[(m, c)]).sum();
            }
            a_rows.push(row);
            b.push(if k == 16 { -pad.min_normal_force } else { 0.0 });
        }
    }
    let a = DMatrix::from_fn(a_rows.len(), nx, |r, c| a_rows[r][c]);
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
        .unwrap();
    let mut s =
        DefaultSolver::new(&csc(&p, true), &q, &csc(&a, false), &b, &cones, settings).unwrap();
    s.solve();
    match s.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            // Cost from the wrenches (eq. 8), not Clarabel's objective.
            let x = &s.solution.x;
            let mut cost = 0.0;
            for (i, r) in robots.iter().enumerate() {
                let f = DVector::from_column_slice(&x[6 * i..6 * i + 6]);
                let tau = &r.bias + r.jacobian.transpose() * f;
                cost += tau
                    .iter()
                    .zip(r.weights.iter())
                    .map(|(t, w)| w * t * t)
                    .sum::<f64>();
            }
            Some(cost)
        }
        _ => None,
    }
}

#[test]
fn soc_corner_model_against_caron_cwc() {
    // Inclusions (per corner): the disc ‖c_t‖ ≤ μ' c_z lies inside the square |c_x|, |c_y| ≤ μ' c_z
    // (the pyramid of μ'), and the pyramid of μ'/√2 lies inside the disc. Summed over the
    // corners: CWC(μ'/√2) ⊆ {SOC-corner pad wrenches} ⊆ CWC(μ'). Hence
    //  (a) every optimal SOC-corner pad wrench satisfies the CWC(μ') rows;
    //  (b) cost_CWC(μ') ≤ cost_SOC ≤ cost_CWC(μ'/√2) (a relaxation costs less, a restriction more).
    // Tolerances: (a) rows ≤ 1e-8 × (1 + ‖w‖) (the corner cones hold to ~1e-9, rows sum 4
    // corners); (b) 1e-8 relative (both solves are 1e-10-accurate on costs of 10³–10⁴).
    let mut checked = 0;
    let mut strict = 0;
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    for seed in 0..15 {
        let problem = random_problem(100 + seed, 80.0);
        let Some(d) = solver.solve(&problem).unwrap().optimal() else {
            continue;
        };
        let d = d.clone();
        for (pad, rep) in problem.pads().iter().zip(&d.pads) {
            let v = cwc_max_violation(pad, &rep.pad_frame_wrench, pad.planned_mu());
            assert!(
                v <= 1e-8 * (1.0 + rep.wrench.norm()),
                "seed {seed}: SOC wrench outside CWC(μ') by {v}"
            );
        }
        let outer = cwc_cost(&problem, 1.0).expect("CWC(μ') is a relaxation of a feasible problem");
        assert!(
            outer <= d.cost * (1.0 + 1e-8),
            "seed {seed}: CWC(μ') {outer} > SOC {}",
            d.cost
        );
        if let Some(inner) = cwc_cost(&problem, 1.0 / 2f64.sqrt()) {
            assert!(
                d.cost <= inner * (1.0 + 1e-8),
                "seed {seed}: SOC {} > CWC(μ'/√2) {inner}",
                d.cost
            );
            if inner > d.cost * (1.0 + 1e-6) && d.cost > outer * (1.0 + 1e-6) {
                strict += 1;
            }
        }
        checked += 1;
        println!(
            "seed {seed}: cost CWC(mu') {outer:.6} <= SOC {:.6} <= CWC(mu'/sqrt2) {:?}",
            d.cost,
            cwc_cost(&problem, 1.0 / 2f64.sqrt())
        );
    }
    assert!(checked >= 10, "only {checked} feasible instances");
    // The sandwich is not vacuous: on some instances friction binds and both gaps are real.
    assert!(
        strict >= 3,
        "only {strict} instances with strict inequalities"
    );
}

/// Static hold where the normal-force joint (joint 0 = the x force, J = I) is bounded by
/// `n_max`: the hold needs m g / (2 μ') ≤ n_max, so μ_min = (1 + margin) m g / (2 n_max).
fn bounded_hold(mu: f64, margin: f64, n_max: f64) -> FrictionProblem {
    let mut robots = vec![identity_robot(1.0), identity_robot(-1.0)];
    for r in &mut robots {
        r.tau_min[0] = -n_max;
        r.tau_max[0] = n_max;
    }
    FrictionProblem::new(
        box_state(2.0, Vector3::zeros()),
        Vector3::new(0.0, 0.0, -G),
        robots,
        vec![pad(1.0, mu, margin, 0.5), pad(-1.0, mu, margin, 0.5)],
    )
    .unwrap()
}

#[test]
fn infeasible_hold_reports_minimum_mu_and_what_binds() {
    let (margin, n_max) = (0.1, 15.0);
    let analytic = (1.0 + margin) * 2.0 * G / (2.0 * n_max);
    // 0.37: the threshold scale 1/0.37 ≈ 2.7 is not a doubling point of the search's bracket.
    let problem = bounded_hold(0.37 * analytic, margin, n_max);
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    let why = solver
        .solve(&problem)
        .unwrap()
        .infeasibility()
        .unwrap()
        .clone();
    let text = why.to_string();
    println!("{text}");
    let MinFriction::Found {
        mu, scale, solves, ..
    } = &why.min_friction
    else {
        panic!("no μ found: {text}")
    };
    // The search is accurate to 1e-4 relative (s_hi / s_lo ≤ 1 + 1e-4), plus Clarabel's
    // 1e-10-level fuzz at the threshold: 2e-4 relative against the closed form.
    assert!(
        (mu[0] - analytic).abs() <= 2e-4 * analytic,
        "μ_min {} vs analytic {analytic}",
        mu[0]
    );
    assert!((scale - 1.0 / 0.37).abs() <= 2e-4 / 0.37, "scale {scale}");
    println!("μ_min {} (analytic {analytic}), {solves} solves", mu[0]);
    // Feasible at μ_min (1 + 1e-3), infeasible at μ_min (1 − 1e-3).
    for (factor, feasible) in [(1.0 + 1e-3, true), (1.0 - 1e-3, false)] {
        let p = bounded_hold(mu[0] * factor, margin, n_max);
        let out = solver.solve(&p).unwrap();
        assert_eq!(out.optimal().is_some(), feasible, "factor {factor}");
        if let Some(d) = out.optimal() {
            let d = d.clone();
            check_consistency(&p, &d);
        }
    }
    // What binds: the cones of both pads and the normal-force joint 0 of each robot (robot 0's
    // pad pushes along −x: tau_min; robot 1's along +x: tau_max).
    let binds =
        |c: &dyn Fn(&FrictionConstraint) -> bool| why.binding.iter().any(|b| c(&b.constraint));
    for robot in 0..2 {
        assert!(
            binds(&|c| matches!(c, FrictionConstraint::Cone { robot: r, .. } if *r == robot)),
            "{text}"
        );
    }
    assert!(
        binds(&|c| matches!(
            c,
            FrictionConstraint::Torque {
                robot: 0,
                joint: 0,
                bound: TorqueBound::Min,
                ..
            }
        )),
        "{text}"
    );
    assert!(
        binds(&|c| matches!(
            c,
            FrictionConstraint::Torque {
                robot: 1,
                joint: 0,
                bound: TorqueBound::Max,
                ..
            }
        )),
        "{text}"
    );
    // Nothing else: no other joint, no minimum normal force (0.5 N ≪ the needed squeeze).
    for b in &why.binding {
        match b.constraint {
            FrictionConstraint::Torque { joint, .. } => assert_eq!(joint, 0, "{text}"),
            FrictionConstraint::MinNormalForce { .. } => panic!("{text}"),
            FrictionConstraint::Cone { .. } => {}
        }
    }
    // Exactly the two pushing bounds (the opposite bounds of joint 0 are slack).
    let torques = why
        .binding
        .iter()
        .filter(|b| matches!(b.constraint, FrictionConstraint::Torque { .. }))
        .count();
    assert_eq!(torques, 2, "{text}");
    let sum: f64 = why.binding.iter().map(|b| b.weight).sum();
    assert!(sum <= 1.0 + 1e-12 && sum > 0.9, "weights {sum}");
    // Names render.
    struct Named;
    impl Names for Named {
        fn robot(&self, r: usize) -> Option<&str> {
            Some(["left", "right"][r])
        }
        fn joint(&self, _: usize, j: usize) -> Option<&str> {
            (j == 0).then_some("push_x")
        }
    }
    let named = why.describe(&Named).to_string();
    assert!(
        named.contains("robot `left`, joint `push_x` at tau_min = -15.00"),
        "{named}"
    );
    assert!(named.contains("robot `right`, pad corner"), "{named}");
    assert!(named.contains("smallest friction coefficient"), "{named}");
}

#[test]
fn minimum_mu_far_above_the_given_one() {
    // The given μ is 1/150 of the needed one: the doubling reaches scale 256, then bisects. Same
    // closed form and 2e-4 tolerance as above.
    let (margin, n_max) = (0.1, 15.0);
    let analytic = (1.0 + margin) * 2.0 * G / (2.0 * n_max);
    let problem = bounded_hold(analytic / 150.0, margin, n_max);
    let mut solver = FrictionSolver::new(FrictionSettings::default());
    let why = solver
        .solve(&problem)
        .unwrap()
        .infeasibility()
        .unwrap()
        .clone();
    let MinFriction::Found { mu, solves, .. } = &why.min_friction else {
        panic!("{why}")
    };
    println!("μ_min {} (analytic {analytic}), {solves} solves", mu[0]);
    assert!(
        (mu[0] - analytic).abs() <= 2e-4 * analytic,
        "{} vs {analytic}",
        mu[0]
    );
    // The solver is usable afterwards (rebuilt): the feasible hold solves.
    let ok = bounded_hold(analytic * 1.01, margin, n_max);
    let d = solver.solve(&ok).unwrap().optimal().unwrap().clone();
    check_consistency(&ok, &d);
}

#[test]
fn no_squeeze_no_hold() {
    // With the internal part forced to zero (F = G⁺ F: each pad carries m g / 2 upwards and
    // presses with nothing), a pad hold is infeasible for every finite μ: a tangential force
    // needs a normal force. The same problem with the squeeze allowed is feasible.
    let problem = two_pad_problem(2.0, Vector3::zeros(), 1.0, 0.0, 0.0);
    let mut free = FrictionSolver::new(FrictionSettings::default());
    assert!(free.solve(&problem).unwrap().optimal().is_some());
    let mut none = FrictionSolver::new(FrictionSettings {
        zero_internal_force: true,
        ..Default::default()
    });
    let why = none
        .solve(&problem)
        .unwrap()
        .infeasibility()
        .unwrap()
        .clone();
    println!("{why}");
    assert!(why.zero_internal_force);
    assert!(
        matches!(why.min_friction, MinFriction::NotFound { .. }),
        "{why}"
    );
    assert!(
        why.binding
            .iter()
            .any(|b| matches!(b.constraint, FrictionConstraint::Cone { .. })),
        "{why}"
    );
    assert!(why.to_string().contains("no squeeze"));
}

#[test]
fn bad_pads_are_typed_errors() {
    let robots = || vec![identity_robot(1.0), identity_robot(-1.0)];
    let f = Vector6::new(0.0, 0.0, 19.62, 0.0, 0.0, 0.0);
    let ok = pad(1.0, 0.5, 0.1, 1.0);
    assert_eq!(
        FrictionProblem::from_wrench(f, robots(), vec![ok]).unwrap_err(),
        SolverError::PadCount { robots: 2, pads: 1 }
    );
    let mut bad = ok;
    bad.mu = -0.5;
    let e = FrictionProblem::from_wrench(f, robots(), vec![ok, bad]).unwrap_err();
    assert!(
        matches!(
            e,
            SolverError::InvalidPad {
                robot: 1,
                field: PadField::Mu,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(
        e.to_string(),
        "robot 1, pad: mu = -0.5 is invalid (must be finite and > 0)"
    );
    let mut bad = ok;
    bad.half_size[1] = f64::NAN;
    let e = FrictionProblem::from_wrench(f, robots(), vec![bad, ok]).unwrap_err();
    assert!(
        matches!(
            e,
            SolverError::InvalidPad {
                robot: 0,
                field: PadField::HalfSize,
                index: Some(1),
                ..
            }
        ),
        "{e}"
    );
    let mut bad = ok;
    bad.rotation[(0, 2)] = 1.1;
    let e = FrictionProblem::from_wrench(f, robots(), vec![ok, bad]).unwrap_err();
    assert!(
        matches!(e, SolverError::PadRotationInvalid { robot: 1, .. }),
        "{e}"
    );
    let mut bad = ok;
    bad.margin = f64::INFINITY;
    assert!(matches!(
        FrictionProblem::from_wrench(f, robots(), vec![ok, bad]).unwrap_err(),
        SolverError::InvalidPad {
            field: PadField::Margin,
            ..
        }
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Static/dynamic two-pad hold, box acceleration in the pads' plane (y, z), J = I, torques
    /// unbounded: always feasible; every cone respected; each normal force is
    /// max(f_min, m ‖a − g‖ / (2 μ')) (the argument of the static test with the tangential
    /// resultant m (a − g) instead of m g; a has no x component, so both normal forces are
    /// equal and the pads' tangential forces are equal halves). 1e-6 relative as in the static
    /// test.
    #[test]
    fn two_pad_hold_normal_force_scales(
        mass in 0.1f64..20.0,
        mu in 0.2f64..1.5,
        margin in 0.0f64..0.5,
        ay in -3.0f64..3.0,
        az in -3.0f64..3.0,
        f_min in 0.0f64..5.0,
    ) {
        let acc = Vector3::new(0.0, ay, az);
        let problem = two_pad_problem(mass, acc, mu, margin, f_min);
        let mut solver = FrictionSolver::new(FrictionSettings::default());
        let d = solver.solve(&problem).unwrap().optimal().unwrap().clone();
        check_consistency(&problem, &d);
        let mu_p = mu / (1.0 + margin);
        let tangential = mass * (acc - Vector3::new(0.0, 0.0, -G)).norm();
        let predicted = f_min.max(tangential / (2.0 * mu_p));
        for rep in &d.pads {
            prop_assert!((rep.normal_force - predicted).abs() <= 1e-6 * predicted,
                "normal {} vs predicted {predicted}", rep.normal_force);
            prop_assert!(rep.friction_margin >= -1e-8 * (1.0 + predicted));
        }
    }

    /// Dynamic hold with a full 3-D box acceleration (also along the pads' normals), f_min = 0,
    /// J = I, unbounded: feasible ⇒ every cone kept; the x-balance n_1 − n_0 = m a_x holds (the
    /// pad at −x pushes +x); the normals add up to at least m ‖a_t − g_t‖ / μ' (each pad's
    /// tangential force is at most μ' n_i and they add up to the tangential resultant); and
    /// the problem is homogeneous in m (F ∝ m, u = 0, no bound, f_min = 0), so doubling the mass
    /// doubles every normal force. Tolerances 1e-6 relative (as above) and 1e-9 × scale for the
    /// balance (Clarabel's feasibility tolerance).
    #[test]
    fn dynamic_hold_balance_bound_and_mass_scaling(
        mass in 0.1f64..10.0,
        mu in 0.2f64..1.5,
        margin in 0.0f64..0.5,
        ax in -3.0f64..3.0,
        ay in -3.0f64..3.0,
        az in -3.0f64..3.0,
    ) {
        let acc = Vector3::new(ax, ay, az);
        let mut solver = FrictionSolver::new(FrictionSettings::default());
        let p1 = two_pad_problem(mass, acc, mu, margin, 0.0);
        let d1 = solver.solve(&p1).unwrap().optimal().unwrap().clone();
        check_consistency(&p1, &d1);
        let p2 = two_pad_problem(2.0 * mass, acc, mu, margin, 0.0);
        let d2 = solver.solve(&p2).unwrap().optimal().unwrap().clone();
        check_consistency(&p2, &d2);
        let mu_p = mu / (1.0 + margin);
        let total = mass * (acc - Vector3::new(0.0, 0.0, -G));
        let scale = 1.0 + total.norm();
        let (n0, n1) = (d1.pads[0].normal_force, d1.pads[1].normal_force);
        prop_assert!((n1 - n0 - mass * ax).abs() <= 1e-9 * scale, "n1 − n0 = {} vs m a_x = {}", n1 - n0, mass * ax);
        let bound = total.yz().norm() / mu_p;
        prop_assert!(n0 + n1 >= bound * (1.0 - 1e-6), "n0 + n1 = {} < {bound}", n0 + n1);
        for (a, b) in d1.pads.iter().zip(&d2.pads) {
            prop_assert!((b.normal_force - 2.0 * a.normal_force).abs() <= 1e-6 * (1.0 + b.normal_force),
                "2m: {} vs 2 × {}", b.normal_force, a.normal_force);
        }
    }
}
