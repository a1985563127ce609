//! What the zero-internal-force restriction costs: Φ of the Choi–Lee optimum (eq. 18) against
//! Φ of the full optimum (eq. 9, internal forces allowed).

use crate::clarabel::ClarabelSettings;
use crate::error::SolverError;
use crate::method::LoadMethod;
use crate::pipeline::{LoadDistribution, LoadSolver, SolverSettings};
use crate::problem::LoadProblem;

/// What the zero-internal-force restriction costs on one problem: Φ of the Choi–Lee optimum
/// (eq. 18) against Φ of the full optimum (eq. 9).
#[derive(Debug, Clone, PartialEq)]
pub struct RestrictionCost {
    /// Φ of the exact zero-internal-force optimum, if feasible.
    pub zero_internal_cost: Option<f64>,
    /// Φ of the full optimum, if feasible.
    pub full_cost: Option<f64>,
    /// [`restriction_ratio`] of the two costs.
    pub ratio: Option<f64>,
    /// The full optimum (with its internal wrench), if feasible.
    pub full: Option<LoadDistribution>,
}

/// `zero_internal_cost / full_cost` (≥ 1 up to solver tolerance) if both exist and
/// `full_cost > 0`; 1 if the zero-internal cost is 0 (then so is the full one, which relaxes it:
/// 0/0, the restriction costs nothing, e.g. a problem with nothing to carry; Clarabel's optimum
/// may be a rounding error above 0); `None` if a cost is missing, or the full cost is 0 and the
/// other is not (unbounded).
pub fn restriction_ratio(zero_internal_cost: Option<f64>, full_cost: Option<f64>) -> Option<f64> {
    match (zero_internal_cost, full_cost) {
        (Some(0.0), Some(_)) => Some(1.0),
        (Some(z), Some(f)) if f > 0.0 => Some(z / f).filter(|r| r.is_finite()),
        _ => None,
    }
}

/// Solve both eq. 18 (exact) and eq. 9 (Clarabel) and compare their optima.
pub fn restriction_cost(
    problem: &LoadProblem,
    settings: &ClarabelSettings,
) -> Result<RestrictionCost, SolverError> {
    let mut exact = LoadSolver::new();
    let zero_internal_cost = exact.solve(problem)?.optimal().map(|d| d.cost);
    let settings = SolverSettings {
        clarabel: *settings,
        ..SolverSettings::default()
    };
    let mut full_solver = LoadSolver::with_method(LoadMethod::ClarabelFull, &settings);
    let full = full_solver.solve(problem)?.optimal().cloned();
    let full_cost = full.as_ref().map(|d| d.cost);
    Ok(RestrictionCost {
        zero_internal_cost,
        full_cost,
        ratio: restriction_ratio(zero_internal_cost, full_cost),
        full,
    })
}
