//! The full formulation (Choi–Lee eq. 9) on Clarabel, as a [`FullQpSolver`] back-end: variables
//! all `h_i` (6l), minimise `Σ τ_iᵀ Q_i τ_i`, `τ_i = V_i h_i + u_i`, subject to `Σ h_i = F` and
//! the torque bounds; internal forces allowed, and no `0 ≤ α ≤ 1`. Also the quadratic data of
//! eq. 9 (`full_quadratic`), shared with the pseudo-inverse baseline.

use crate::backend::{FullQpSolver, FullStatus};
use crate::clarabel::{ClarabelSettings, run_clarabel};
use crate::error::SolverError;
use crate::problem::LoadProblem;
use crate::transfer::torque_map;
use nalgebra::{DMatrix, DVector, Vector6};

/// The block data of eq. 9: `P = blockdiag(2 V_iᵀ Q_i V_i)`, `q_i = 2 V_iᵀ Q_i u_i` over
/// `x = [h_1; …; h_l]`, and the explicit `V_i` (eq. 5).
pub(crate) fn full_quadratic(
    problem: &LoadProblem,
) -> (DMatrix<f64>, DVector<f64>, Vec<DMatrix<f64>>) {
    let l = problem.num_robots();
    let mut p = DMatrix::zeros(6 * l, 6 * l);
    let mut q = DVector::zeros(6 * l);
    let mut vs = Vec::with_capacity(l);
    for (i, r) in problem.robots().iter().enumerate() {
        let v = torque_map(&r.jacobian, &r.offset);
        let qv = DMatrix::from_diagonal(&r.weights) * &v;
        let vqv = v.transpose() * &qv * 2.0;
        p.view_mut((6 * i, 6 * i), (6, 6)).copy_from(&vqv);
        let g = qv.transpose() * &r.bias * 2.0;
        q.rows_mut(6 * i, 6).copy_from(&g);
        vs.push(DMatrix::from_iterator(v.nrows(), 6, v.iter().copied()));
    }
    (p, q, vs)
}

/// Clarabel on the full formulation (Choi–Lee eq. 9), see module docs. Infinite torque bounds
/// are skipped. Allocates (reference only).
#[derive(Debug, Clone, Copy, Default)]
pub struct ClarabelFullSolver {
    /// Clarabel settings.
    pub settings: ClarabelSettings,
    /// Iterations of the last solve.
    pub iterations: u32,
}

impl ClarabelFullSolver {
    /// A back-end with these settings.
    pub fn new(settings: ClarabelSettings) -> Self {
        Self {
            settings,
            iterations: 0,
        }
    }
}

impl FullQpSolver for ClarabelFullSolver {
    fn name(&self) -> &'static str {
        "clarabel-full"
    }

    fn solve_full(
        &mut self,
        problem: &LoadProblem,
        wrenches: &mut [Vector6<f64>],
    ) -> Result<FullStatus, SolverError> {
        let l = problem.num_robots();
        let (p, q, vs) = full_quadratic(problem);
        let mut rows: Vec<(usize, usize, f64, f64)> = Vec::new(); // (robot, joint, sign, rhs)
        for (i, r) in problem.robots().iter().enumerate() {
            for j in 0..r.dof() {
                if r.tau_max[j].is_finite() {
                    rows.push((i, j, 1.0, r.tau_max[j] - r.bias[j]));
                }
                if r.tau_min[j].is_finite() {
                    rows.push((i, j, -1.0, -(r.tau_min[j] - r.bias[j])));
                }
            }
        }
        let mut a = DMatrix::zeros(6 + rows.len(), 6 * l);
        let mut b = vec![0.0; 6 + rows.len()];
        for i in 0..l {
            for k in 0..6 {
                a[(k, 6 * i + k)] = 1.0;
            }
        }
        b[..6].copy_from_slice(problem.wrench().as_slice());
        for (row, &(i, j, sign, rhs)) in rows.iter().enumerate() {
            for k in 0..6 {
                a[(6 + row, 6 * i + k)] = sign * vs[i][(j, k)];
            }
            b[6 + row] = rhs;
        }
        let run = run_clarabel("full", &p, q.as_slice(), &a, &b, 6, &self.settings)?;
        self.iterations = run.iterations;
        if run.infeasible {
            return Ok(FullStatus::Infeasible);
        }
        for (i, h) in wrenches.iter_mut().enumerate() {
            *h = Vector6::from_column_slice(&run.x[6 * i..6 * i + 6]);
        }
        Ok(FullStatus::Optimal)
    }

    fn iterations(&self) -> Option<u32> {
        Some(self.iterations)
    }
}
