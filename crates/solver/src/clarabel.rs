//! Clarabel (interior point, pure Rust) plumbing shared by the reference solvers: settings,
//! dense-to-CSC conversion and one solve with its status mapped.
//!
//! Clarabel minimises `½ xᵀPx + qᵀx` s.t. `Ax + s = b`, `s ∈ K`; P is passed upper triangular.
//! Its `Solved`/`AlmostSolved` map to optimal, `PrimalInfeasible`/`AlmostPrimalInfeasible` to
//! infeasible, anything else to [`SolverError::ClarabelFailed`]. The callers recompute costs from
//! the returned torques (Choi–Lee eq. 8), never from Clarabel's objective.

use crate::error::SolverError;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DMatrix;

/// Settings of the Clarabel back-ends ([`crate::ClarabelReducedSolver`],
/// [`crate::ClarabelFullSolver`]) and of the share-QP oracle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClarabelSettings {
    /// Absolute and relative duality-gap and feasibility tolerance (Clarabel's `tol_gap_abs`,
    /// `tol_gap_rel`, `tol_feas`). Default 1e-10, tighter than Clarabel's 1e-8 so that costs can
    /// be compared to 1e-8 relative.
    pub tolerance: f64,
    /// Iteration limit. Default 200.
    pub max_iter: u32,
}

impl Default for ClarabelSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            max_iter: 200,
        }
    }
}

/// Clarabel's settings for `s`: quiet, the tolerance on the gap and the feasibility, the
/// iteration limit, structural zeros kept (Clarabel's default). `presolve` off keeps every row
/// as given (the friction tick overwrites its data in place, so the pattern must not change).
pub(crate) fn clarabel_settings(s: &ClarabelSettings, presolve: bool) -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(s.tolerance)
        .tol_gap_rel(s.tolerance)
        .tol_feas(s.tolerance)
        .max_iter(s.max_iter)
        .presolve_enable(presolve)
        .input_sparse_dropzeros(false)
        .build()
        .expect("static Clarabel settings are valid")
}

/// Dense column-major matrix to Clarabel CSC, dropping exact zeros; `upper` keeps only the upper
/// triangle (for P).
fn to_csc(m: &DMatrix<f64>, upper: bool) -> CscMatrix<f64> {
    let (rows, cols) = m.shape();
    let mut colptr = Vec::with_capacity(cols + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for c in 0..cols {
        let end = if upper { (c + 1).min(rows) } else { rows };
        for r in 0..end {
            let v = m[(r, c)];
            if v != 0.0 {
                rowval.push(r);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// Outcome of a Clarabel solve: status and primal/dual vectors.
pub(crate) struct ClarabelRun {
    pub(crate) infeasible: bool,
    pub(crate) x: Vec<f64>,
    pub(crate) z: Vec<f64>,
    pub(crate) iterations: u32,
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn run_clarabel(
    problem: &'static str,
    p: &DMatrix<f64>,
    q: &[f64],
    a: &DMatrix<f64>,
    b: &[f64],
    n_eq: usize,
    settings: &ClarabelSettings,
) -> Result<ClarabelRun, SolverError> {
    let pc = to_csc(p, true);
    let ac = to_csc(a, false);
    let mut cones = vec![SupportedConeT::ZeroConeT(n_eq)];
    if b.len() > n_eq {
        cones.push(SupportedConeT::NonnegativeConeT(b.len() - n_eq));
    }
    let mut solver = DefaultSolver::new(&pc, q, &ac, b, &cones, clarabel_settings(settings, true))
        .map_err(|e| SolverError::ClarabelSetup {
            problem,
            message: e.to_string(),
        })?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(ClarabelRun {
            infeasible: false,
            x: sol.x.clone(),
            z: sol.z.clone(),
            iterations: sol.iterations,
        }),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(ClarabelRun {
            infeasible: true,
            x: Vec::new(),
            z: Vec::new(),
            iterations: sol.iterations,
        }),
        status => Err(SolverError::ClarabelFailed {
            problem,
            status: status.to_string(),
            iterations: sol.iterations,
        }),
    }
}
