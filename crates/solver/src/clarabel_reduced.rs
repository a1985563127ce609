//! Clarabel on the reduced QP (Choi–Lee eq. 18), as a [`ReducedQpSolver`] back-end: an
//! independent oracle for the exact solver on the same data (a_i, b_i, α_min, α_max).

use crate::backend::{ReducedQpSolver, ReducedStatus};
use crate::clarabel::{ClarabelSettings, run_clarabel};
use crate::error::SolverError;
use crate::reduction::ReducedProblem;
use nalgebra::{DMatrix, DVector};

/// Clarabel on the reduced QP (Choi–Lee eq. 18): `min ½ αᵀ(2A)α + Bα` s.t. `ηᵀα = 1`,
/// `α ≤ α_max`, `−α ≤ −α_min`. A [`ReducedQpSolver`] back-end and an independent oracle of the
/// exact one ([`ReducedQpSolver::is_oracle`]); allocates (reference only).
#[derive(Debug, Clone, Copy, Default)]
pub struct ClarabelReducedSolver {
    /// Clarabel settings.
    pub settings: ClarabelSettings,
    /// Iterations of the last solve.
    pub iterations: u32,
}

impl ClarabelReducedSolver {
    /// A back-end with these settings.
    pub fn new(settings: ClarabelSettings) -> Self {
        Self {
            settings,
            iterations: 0,
        }
    }
}

impl ReducedQpSolver for ClarabelReducedSolver {
    fn name(&self) -> &'static str {
        "clarabel-reduced"
    }

    fn solve_reduced(
        &mut self,
        r: &ReducedProblem,
        alpha: &mut [f64],
    ) -> Result<ReducedStatus, SolverError> {
        let l = r.len();
        let p = DMatrix::from_diagonal(&DVector::from_iterator(l, r.a.iter().map(|a| 2.0 * a)));
        let mut a = DMatrix::zeros(1 + 2 * l, l);
        let mut b = vec![0.0; 1 + 2 * l];
        b[0] = 1.0;
        for i in 0..l {
            a[(0, i)] = 1.0;
            a[(1 + i, i)] = 1.0;
            b[1 + i] = r.alpha_max[i];
            a[(1 + l + i, i)] = -1.0;
            b[1 + l + i] = -r.alpha_min[i];
        }
        let run = run_clarabel("reduced", &p, &r.b, &a, &b, 1, &self.settings)?;
        self.iterations = run.iterations;
        if run.infeasible {
            return Ok(ReducedStatus::Infeasible);
        }
        alpha.copy_from_slice(&run.x);
        // Clarabel's KKT: Px + q + Aᵀz = 0, so z_0 = −λ in our convention.
        Ok(ReducedStatus::Optimal {
            multiplier: Some(-run.z[0]),
        })
    }

    fn iterations(&self) -> Option<u32> {
        Some(self.iterations)
    }

    fn is_oracle(&self) -> bool {
        true
    }
}
