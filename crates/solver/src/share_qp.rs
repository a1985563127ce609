//! The share-QP oracle: the zero-internal-force problem solved by Clarabel *before* the reduction
//! of Choi–Lee eq. 14–17. Variables α, cost eq. 12 with `V_i` formed explicitly, constraints
//! eq. 11, 13 (`τ_min − u ≤ α_i V_i F ≤ τ_max − u`, infinite bounds skipped) and `Σ α = 1`.
//! It checks the bound derivation of eq. 14–17, including eq. 16.

use crate::clarabel::{ClarabelSettings, run_clarabel};
use crate::error::SolverError;
use crate::problem::LoadProblem;
use crate::transfer::torque_map;
use nalgebra::{DMatrix, DVector};

/// Zero-internal-force distribution computed by Clarabel before the reduction (see module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ShareQpSolution {
    /// α (eq. 10); empty if infeasible.
    pub alpha: Vec<f64>,
    /// τ_i = α_i V_i F + u_i; empty if infeasible.
    pub torques: Vec<DVector<f64>>,
    /// Φ (eq. 8) from the torques; NaN if infeasible.
    pub cost: f64,
    /// Clarabel found the problem infeasible.
    pub infeasible: bool,
    /// Clarabel iterations.
    pub iterations: u32,
}

/// Clarabel on the zero-internal-force problem in α, written from eq. 5, 8, 10, 11, 13 without
/// the interval reduction of eq. 14–17 (module docs).
pub fn solve_share_qp_clarabel(
    problem: &LoadProblem,
    settings: &ClarabelSettings,
) -> Result<ShareQpSolution, SolverError> {
    let l = problem.num_robots();
    let f = problem.wrench();
    let vfs: Vec<DVector<f64>> = problem
        .robots()
        .iter()
        .map(|r| torque_map(&r.jacobian, &r.offset) * f)
        .collect();
    let mut p = DMatrix::zeros(l, l);
    let mut q = vec![0.0; l];
    let mut rows: Vec<(usize, f64, f64)> = Vec::new(); // (robot, coefficient, rhs)
    for (i, (r, vf)) in problem.robots().iter().zip(&vfs).enumerate() {
        let qvf = r.weights.component_mul(vf);
        p[(i, i)] = 2.0 * vf.dot(&qvf);
        q[i] = 2.0 * r.bias.dot(&qvf);
        rows.push((i, 1.0, 1.0)); // α ≤ 1 (eq. 11)
        rows.push((i, -1.0, 0.0)); // −α ≤ 0
        for j in 0..r.dof() {
            if r.tau_max[j].is_finite() {
                rows.push((i, vf[j], r.tau_max[j] - r.bias[j]));
            }
            if r.tau_min[j].is_finite() {
                rows.push((i, -vf[j], -(r.tau_min[j] - r.bias[j])));
            }
        }
    }
    let mut a = DMatrix::zeros(1 + rows.len(), l);
    let mut b = vec![0.0; 1 + rows.len()];
    b[0] = 1.0;
    for i in 0..l {
        a[(0, i)] = 1.0;
    }
    for (k, &(i, coef, rhs)) in rows.iter().enumerate() {
        a[(1 + k, i)] = coef;
        b[1 + k] = rhs;
    }
    // Clarabel drops all-zero rows of A only through presolve of infinite b; a zero row with a
    // negative rhs (eq. 16 violated) is a genuine infeasibility it must detect.
    let run = run_clarabel("reduced-torque", &p, &q, &a, &b, 1, settings)?;
    if run.infeasible {
        return Ok(ShareQpSolution {
            alpha: Vec::new(),
            torques: Vec::new(),
            cost: f64::NAN,
            infeasible: true,
            iterations: run.iterations,
        });
    }
    let mut cost = 0.0;
    let torques: Vec<DVector<f64>> = problem
        .robots()
        .iter()
        .zip(&vfs)
        .zip(&run.x)
        .map(|((r, vf), &x)| {
            let t = vf * x + &r.bias;
            cost += t.dot(&r.weights.component_mul(&t));
            t
        })
        .collect();
    Ok(ShareQpSolution {
        alpha: run.x,
        torques,
        cost,
        infeasible: false,
        iterations: run.iterations,
    })
}
