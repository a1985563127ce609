//! Random load-distribution instances shared by the property tests (seeded, reproducible).
#![allow(dead_code)]

use loadshare_solver::*;
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Random problem: l robots with n_i in 3..=8 joints, random J ∈ [−1, 1], offsets in
/// [−0.5, 0.5]³, F with forces in [−20, 20] N and moments in [−5, 5] N·m, u ∈ [−5, 5],
/// weights in [0.1, 3]. Bounds: each robot gets a reference share s_i; each joint's bounds are
/// placed around the torque at that share with random widths (scaled by a per-instance
/// tightness from 0.02 to 2), infinite with probability 0.3 each side, and with probability 0.1
/// the joint's own reference share is shifted (which can empty the robot's interval). This gives a
/// mix of feasible instances with active torque bounds and infeasible ones of every kind.
pub fn random_problem(seed: u64, l: usize) -> LoadProblem {
    let mut rng = StdRng::seed_from_u64(seed);
    let f = Vector6::from_fn(|k, _| {
        if k < 3 {
            rng.random_range(-20.0..20.0)
        } else {
            rng.random_range(-5.0..5.0)
        }
    });
    let tightness: f64 = [0.02, 0.1, 0.5, 2.0][rng.random_range(0..4)];
    let mut robots = Vec::with_capacity(l);
    for _ in 0..l {
        let n = rng.random_range(3..=8);
        let j = DMatrix::from_fn(6, n, |_, _| rng.random_range(-1.0..1.0));
        let r = Vector3::from_fn(|_, _| rng.random_range(-0.5..0.5));
        let u = DVector::from_fn(n, |_, _| rng.random_range(-5.0..5.0));
        let w = DVector::from_fn(n, |_, _| rng.random_range(0.1..3.0));
        let vf = torque_map(&j, &r) * f;
        let s: f64 = rng.random_range(0.0..(2.0 / l as f64).min(1.0));
        let mut tmin = DVector::zeros(n);
        let mut tmax = DVector::zeros(n);
        for k in 0..n {
            let sk = if rng.random_bool(0.1) {
                s + rng.random_range(-0.3..0.3)
            } else {
                s
            };
            let centre = sk * vf[k] + u[k];
            let scale = vf[k].abs() * tightness;
            tmax[k] = if rng.random_bool(0.3) {
                f64::INFINITY
            } else {
                centre + scale * rng.random_range(0.0..1.0)
            };
            tmin[k] = if rng.random_bool(0.3) {
                f64::NEG_INFINITY
            } else {
                centre - scale * rng.random_range(0.0..1.0)
            };
        }
        robots.push(RobotTerms {
            jacobian: j,
            offset: r,
            bias: u,
            tau_min: tmin,
            tau_max: tmax,
            weights: w,
        });
    }
    LoadProblem::from_wrench(f, robots).expect("generated problem is valid")
}

/// Random knapsack data (eq. 18) with l robots: a_i ∈ [0.01, 10] or exactly 0 (probability
/// `p_linear`), b_i ∈ [−5, 5], nested bounds in [0, 1].
pub fn random_knapsack(seed: u64, l: usize, p_linear: f64) -> [Vec<f64>; 4] {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut a = vec![0.0; l];
    let mut b = vec![0.0; l];
    let mut lo = vec![0.0; l];
    let mut hi = vec![0.0; l];
    for i in 0..l {
        a[i] = if rng.random_bool(p_linear) {
            0.0
        } else {
            rng.random_range(0.01..10.0)
        };
        b[i] = rng.random_range(-5.0..5.0);
        let x: f64 = rng.random_range(0.0..1.0);
        let y: f64 = rng.random_range(0.0..1.0);
        // Sometimes a point interval, sometimes the full [0, 1].
        match rng.random_range(0..8) {
            0 => (lo[i], hi[i]) = (x, x),
            1 => (lo[i], hi[i]) = (0.0, 1.0),
            _ => (lo[i], hi[i]) = (x.min(y), x.max(y)),
        }
    }
    [a, b, lo, hi]
}

/// |x − y| ≤ tol · max(1, |x|, |y|).
pub fn rel_close(x: f64, y: f64, tol: f64) -> bool {
    (x - y).abs() <= tol * 1f64.max(x.abs()).max(y.abs())
}

/// Check the KKT conditions of eq. 18 at (α, λ); returns a description of the first failure.
pub fn kkt_violation(
    a: &[f64],
    b: &[f64],
    lo: &[f64],
    hi: &[f64],
    alpha: &[f64],
    lambda: f64,
) -> Option<String> {
    let sum: f64 = alpha.iter().sum();
    // Σα = 1 after the solver's residual pass: a few ulps for l ≤ 12 (the feasibility tolerance
    // of eq. 18 is 4 l ε ≈ 1e-14); 1e-12 leaves margin.
    if (sum - 1.0).abs() > 1e-12 {
        return Some(format!("sum alpha = {sum}"));
    }
    for i in 0..a.len() {
        let x = alpha[i];
        // The solver clamps every α into its interval: only the rounding of a clamp (~1 ulp of O(1)).
        if x < lo[i] - 1e-15 || x > hi[i] + 1e-15 {
            return Some(format!("alpha[{i}] = {x} outside [{}, {}]", lo[i], hi[i]));
        }
        let g = 2.0 * a[i] * x + b[i] - lambda;
        // KKT gradient 2 a α + b − λ: 1e-9 relative to its terms, generous for the exact solvers
        // (knapsack, closed form: rounding ~1e-15) this checks.
        let scale = 1e-9 * (1.0 + lambda.abs() + b[i].abs() + 2.0 * a[i]);
        // "At a bound" within 1e-12 in share units: the same scale as ACTIVE_SHARE_TOL.
        let at_lo = x <= lo[i] + 1e-12;
        let at_hi = x >= hi[i] - 1e-12;
        let ok = match (at_lo, at_hi) {
            (true, true) => true,
            (true, false) => g >= -scale,
            (false, true) => g <= scale,
            (false, false) => g.abs() <= scale,
        };
        if !ok {
            return Some(format!(
                "robot {i}: gradient {g} at alpha {x} in [{}, {}] (lambda {lambda})",
                lo[i], hi[i]
            ));
        }
    }
    None
}

/// Exhaustive active-set enumeration of eq. 18 (a_i > 0 for robots set free): each robot at its
/// lower bound, at its upper bound, or free; returns the best feasible cost Σ a α² + b α.
pub fn brute_force_cost(a: &[f64], b: &[f64], lo: &[f64], hi: &[f64]) -> Option<f64> {
    let l = a.len();
    let mut best: Option<f64> = None;
    let mut code = vec![0u8; l];
    let total = 3usize.pow(l as u32);
    let mut alpha = vec![0.0; l];
    for mut c in 0..total {
        for slot in code.iter_mut() {
            *slot = (c % 3) as u8;
            c /= 3;
        }
        let (mut rest, mut ws, mut wb) = (1.0, 0.0, 0.0);
        let mut valid = true;
        for i in 0..l {
            match code[i] {
                0 => rest -= lo[i],
                1 => rest -= hi[i],
                _ => {
                    if a[i] <= 0.0 {
                        valid = false;
                    }
                    ws += 0.5 / a[i];
                    wb += 0.5 * b[i] / a[i];
                }
            }
        }
        if !valid {
            continue;
        }
        // No free robot: the fixed shares must sum to 1 themselves (to rounding, as above).
        if ws == 0.0 && rest.abs() > 1e-12 {
            continue;
        }
        let lambda = if ws > 0.0 { (rest + wb) / ws } else { 0.0 };
        for i in 0..l {
            alpha[i] = match code[i] {
                0 => lo[i],
                1 => hi[i],
                _ => (lambda - b[i]) * 0.5 / a[i],
            };
            // A free robot's stationary point must lie in its interval, up to the rounding of λ.
            if alpha[i] < lo[i] - 1e-12 || alpha[i] > hi[i] + 1e-12 {
                valid = false;
            }
        }
        if !valid {
            continue;
        }
        let cost: f64 = (0..l).map(|i| (a[i] * alpha[i] + b[i]) * alpha[i]).sum();
        best = Some(best.map_or(cost, |x: f64| x.min(cost)));
    }
    best
}

/// The distribution of `method` on `p` through the one entry point ([`LoadSolver::with_method`],
/// default settings), if it finds one.
pub fn solve_with(p: &LoadProblem, method: LoadMethod) -> Option<LoadDistribution> {
    LoadSolver::with_method(method, &SolverSettings::default())
        .solve(p)
        .unwrap()
        .optimal()
        .cloned()
}

/// `‖Σ h_i − F‖`: how far a distribution's reference-point wrenches are from balancing F (eq. 6).
pub fn balance_residual(p: &LoadProblem, d: &LoadDistribution) -> f64 {
    let total = d
        .reference_wrenches
        .iter()
        .fold(Vector6::zeros(), |acc, h| acc + h);
    (total - p.wrench()).norm()
}
