//! The full formulation (Choi–Lee eq. 9) on Clarabel: variables all `h_i` (6l), minimise
//! `Σ τ_iᵀ Q_i τ_i`, `τ_i = V_i h_i + u_i`, subject to `Σ h_i = F` and the torque bounds;
//! internal forces allowed, and no `0 ≤ α ≤ 1`. Its data and result (`full_quadratic`,
//! [`WrenchDistribution`]) are in [`crate::wrench_distribution`], shared with the
//! pseudo-inverse baseline.

use crate::clarabel::{ReferenceQpSettings, run_clarabel};
use crate::error::SolverError;
use crate::problem::LoadProblem;
use crate::wrench_distribution::{WrenchDistribution, full_quadratic};
use nalgebra::DMatrix;

/// Result of the full formulation (eq. 9).
#[derive(Debug, Clone, PartialEq)]
pub enum FullOutcome {
    /// Optimal; the distribution and Clarabel's iteration count.
    Optimal {
        /// The optimum.
        distribution: WrenchDistribution,
        /// Clarabel iterations.
        iterations: u32,
    },
    /// Clarabel found eq. 9 infeasible.
    Infeasible {
        /// Clarabel iterations.
        iterations: u32,
    },
}

impl FullOutcome {
    /// The distribution, if optimal.
    pub fn optimal(&self) -> Option<&WrenchDistribution> {
        match self {
            FullOutcome::Optimal { distribution, .. } => Some(distribution),
            FullOutcome::Infeasible { .. } => None,
        }
    }
}

/// Clarabel on the full formulation (Choi–Lee eq. 9), see module docs. Infinite torque bounds
/// are skipped.
pub fn solve_full_clarabel(
    problem: &LoadProblem,
    settings: &ReferenceQpSettings,
) -> Result<FullOutcome, SolverError> {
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
    let run = run_clarabel("full", &p, q.as_slice(), &a, &b, 6, settings)?;
    if run.infeasible {
        return Ok(FullOutcome::Infeasible {
            iterations: run.iterations,
        });
    }
    Ok(FullOutcome::Optimal {
        distribution: WrenchDistribution::from_stacked(problem, &run.x),
        iterations: run.iterations,
    })
}
