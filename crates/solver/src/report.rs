//! A method-independent report in plain arrays ([`LoadReport`]) and [`solve_with_method`], which
//! runs one [`LoadMethod`] on a problem.

use crate::clarabel::ReferenceQpSettings;
use crate::clarabel_reduced::ClarabelReducedSolver;
use crate::error::SolverError;
use crate::full_qp::{FullOutcome, solve_full_clarabel};
use crate::method::LoadMethod;
use crate::pipeline::{ActiveBounds, LoadDistribution, LoadOutcome, LoadSolver};
use crate::problem::LoadProblem;
use crate::pseudo_inverse::{BoundViolation, weighted_pseudo_inverse};
use crate::reduction::{
    Infeasibility, ReducedProblem, ReducedQpSolver, ReducedStatus, ReductionOptions,
};
use crate::wrench_distribution::{WrenchDistribution, split_along_resultant};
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
    /// `pseudo-inverse`: the shares β_i = h_iᵀF/FᵀF along F ([`crate::wrench_distribution`]).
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
    /// e_i = h_i − β_i F, the non-α-split part ([`crate::wrench_distribution`]); zero for
    /// Choi–Lee solutions.
    pub internal: Vec<[f64; 6]>,
    /// `sqrt(Σ ‖e_i‖²)`.
    pub internal_norm: f64,
    /// λ of Σα = 1 (zero-internal-force methods).
    pub multiplier: Option<f64>,
    /// The reduction's reason for infeasibility (zero-internal-force methods), if any. For
    /// `clarabel-reduced`, Clarabel decides `optimal`; a reason together with `optimal = true`
    /// would mean Clarabel and the exact reduction disagree.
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

impl LoadReport {
    fn empty(method: LoadMethod, problem: &LoadProblem) -> Self {
        Self {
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
        }
    }

    fn with_zero_internal(mut self, d: &LoadDistribution) -> Self {
        let split = split_along_resultant(&d.reference_wrenches, &d.wrench);
        self.optimal = true;
        self.alpha = d.alpha.clone();
        self.torques = d.torques.iter().map(|t| t.as_slice().to_vec()).collect();
        self.cost = Some(d.cost);
        self.reference_wrenches = d.reference_wrenches.iter().map(arr6).collect();
        self.grip_wrenches = d.grip_wrenches.iter().map(arr6).collect();
        self.internal = split.internal.iter().map(arr6).collect();
        self.internal_norm = split.internal_norm;
        self.multiplier = d.multiplier;
        self.active = d.active.clone();
        self
    }

    fn with_wrenches(mut self, d: &WrenchDistribution) -> Self {
        self.optimal = true;
        // F = 0: shares along F are undefined (see the field doc); leave `alpha` empty.
        if self.wrench.iter().any(|&x| x != 0.0) {
            self.alpha = d.split.shares.clone();
        }
        self.torques = d.torques.iter().map(|t| t.as_slice().to_vec()).collect();
        self.cost = Some(d.cost);
        self.reference_wrenches = d.reference_wrenches.iter().map(arr6).collect();
        self.grip_wrenches = d.grip_wrenches.iter().map(arr6).collect();
        self.internal = d.split.internal.iter().map(arr6).collect();
        self.internal_norm = d.split.internal_norm;
        self
    }
}

/// Run one method on `problem` and report in plain arrays (see [`LoadReport`]).
pub fn solve_with_method(
    problem: &LoadProblem,
    method: LoadMethod,
    settings: &ReferenceQpSettings,
) -> Result<LoadReport, SolverError> {
    let report = LoadReport::empty(method, problem);
    match method {
        LoadMethod::Exact => {
            let mut solver = LoadSolver::new();
            Ok(match solver.solve(problem)? {
                LoadOutcome::Optimal(d) => report.with_zero_internal(d),
                LoadOutcome::Infeasible(reason) => LoadReport {
                    infeasibility: Some(reason),
                    ..report
                },
            })
        }
        LoadMethod::ClarabelReduced => {
            let reduced = ReducedProblem::new(problem, &ReductionOptions::default())?;
            let mut backend = ClarabelReducedSolver {
                settings: *settings,
                iterations: 0,
            };
            let mut alpha = vec![0.0; problem.num_robots()];
            let status = backend.solve_reduced(&reduced, &mut alpha)?;
            let report = LoadReport {
                infeasibility: reduced.infeasibility,
                iterations: Some(backend.iterations),
                ..report
            };
            Ok(match status {
                ReducedStatus::Optimal { multiplier } => {
                    let mut d = LoadDistribution::default();
                    d.fill(problem, &reduced, &alpha, multiplier, backend.name());
                    report.with_zero_internal(&d)
                }
                ReducedStatus::Infeasible => report,
            })
        }
        LoadMethod::ClarabelFull => Ok(match solve_full_clarabel(problem, settings)? {
            FullOutcome::Optimal {
                distribution,
                iterations,
            } => LoadReport {
                iterations: Some(iterations),
                ..report
            }
            .with_wrenches(&distribution),
            FullOutcome::Infeasible { iterations } => LoadReport {
                iterations: Some(iterations),
                ..report
            },
        }),
        LoadMethod::PseudoInverse => {
            let p = weighted_pseudo_inverse(problem)?;
            Ok(LoadReport {
                violations: p.violations.clone(),
                ..report
            }
            .with_wrenches(&p.distribution))
        }
    }
}
