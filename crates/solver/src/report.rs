//! Transitional: a method-independent report in plain arrays ([`LoadReport`]) and
//! [`solve_with_method`], kept only until `loadshare::run` calls [`LoadSolver::with_method`]
//! itself (then delete this module). Both are a thin layer over [`LoadSolver`], the one entry
//! point; new code should use it directly.

use crate::clarabel::ClarabelSettings;
use crate::error::SolverError;
use crate::infeasibility::Infeasibility;
use crate::method::LoadMethod;
use crate::pipeline::{ActiveBounds, BoundViolation, LoadOutcome, LoadSolver, SolverSettings};
use crate::problem::LoadProblem;
use nalgebra::Vector6;

/// A method-independent result in plain arrays (for serialisation by the CLI). World frame,
/// wrenches force first.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadReport {
    /// The method used.
    pub method: LoadMethod,
    /// True if a distribution was found (optimal), false if the method found none (infeasible).
    pub optimal: bool,
    /// For `exact`/`clarabel-reduced`: the shares α_i (eq. 10). For `clarabel-full` and
    /// `pseudo-inverse`: the shares β_i = h_iᵀF/FᵀF along F ([`crate::split_along_resultant`]).
    /// Empty if infeasible (`optimal = false`), and also empty for
    /// `clarabel-full`/`pseudo-inverse` when F = 0
    /// (every component exactly 0): there is no load to share, the shares along F are undefined,
    /// and the whole `h_i` is reported in `internal`. (The zero-internal-force methods still
    /// report their α, which for F = 0 only weights the bias terms, eq. 12.)
    pub alpha: Vec<f64>,
    /// τ_i per robot (eq. 5). Empty if infeasible.
    pub torques: Vec<Vec<f64>>,
    /// Φ (eq. 8); `None` if infeasible.
    pub cost: Option<f64>,
    /// F (eq. 2), at the reference point.
    pub wrench: [f64; 6],
    /// h_i at the reference point (eq. 3, 6).
    pub reference_wrenches: Vec<[f64; 6]>,
    /// F_i at the grip points (eq. 4): apply the grasp modules' projectors to these.
    pub grip_wrenches: Vec<[f64; 6]>,
    /// e_i, the internal wrench ([`crate::split_along_resultant`]); zero for
    /// Choi–Lee solutions.
    pub internal: Vec<[f64; 6]>,
    /// `sqrt(Σ ‖e_i‖²)`.
    pub internal_norm: f64,
    /// λ of Σα = 1 (zero-internal-force methods).
    pub multiplier: Option<f64>,
    /// The reduction's reason for infeasibility (zero-internal-force methods), if any.
    pub infeasibility: Option<Infeasibility>,
    /// Active α bounds per robot (zero-internal-force methods, when optimal).
    pub active: Vec<ActiveBounds>,
    /// Violated torque bounds (`pseudo-inverse` only; the others respect them).
    pub violations: Vec<BoundViolation>,
    /// Clarabel iterations (Clarabel methods).
    pub iterations: Option<u32>,
}

fn arr6(v: &Vector6<f64>) -> [f64; 6] {
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// Run one method on `problem` through [`LoadSolver::with_method`] and report in plain arrays
/// (see [`LoadReport`]). Transitional (module docs).
pub fn solve_with_method(
    problem: &LoadProblem,
    method: LoadMethod,
    settings: &ClarabelSettings,
) -> Result<LoadReport, SolverError> {
    let settings = SolverSettings {
        clarabel: *settings,
        ..SolverSettings::default()
    };
    let mut solver = LoadSolver::with_method(method, &settings);
    let mut report = LoadReport {
        method,
        optimal: false,
        alpha: Vec::new(),
        torques: Vec::new(),
        cost: None,
        wrench: arr6(problem.wrench()),
        reference_wrenches: Vec::new(),
        grip_wrenches: Vec::new(),
        internal: Vec::new(),
        internal_norm: 0.0,
        multiplier: None,
        infeasibility: None,
        active: Vec::new(),
        violations: Vec::new(),
        iterations: None,
    };
    let outcome = match solver.solve(problem)? {
        LoadOutcome::Optimal(d) => Ok(d.clone()),
        LoadOutcome::Infeasible(reason) => Err(reason.clone()),
    };
    match outcome {
        Ok(d) => {
            let split = d.resultant_split();
            report.optimal = true;
            report.alpha = d.alpha.clone();
            report.torques = d.torques.iter().map(|t| t.as_slice().to_vec()).collect();
            report.cost = Some(d.cost);
            report.reference_wrenches = d.reference_wrenches.iter().map(arr6).collect();
            report.grip_wrenches = d.grip_wrenches.iter().map(arr6).collect();
            report.internal = split.internal.iter().map(arr6).collect();
            report.internal_norm = split.internal_norm;
            report.multiplier = d.multiplier;
            report.active = d.active.clone();
            report.violations = d.violations.clone();
            // An oracle's solution may come with the reduction's reason (near the boundary).
            if matches!(method, LoadMethod::Exact | LoadMethod::ClarabelReduced) {
                report.infeasibility = solver.reduced().infeasibility.clone();
            }
        }
        // No reduction behind this verdict (a full-formulation back-end, or an oracle that
        // found none of a feasible reduction).
        Err(Infeasibility::NoDistribution { .. }) => {}
        Err(reason) => report.infeasibility = Some(reason),
    }
    report.iterations = solver.iterations();
    Ok(report)
}
