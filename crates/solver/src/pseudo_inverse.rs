//! The classic weighted pseudo-inverse load distribution (no torque bounds), a baseline for the
//! Choi–Lee solution.
//!
//! It solves eq. 9 *without* the torque bounds (eq. 7): `min Σ τ_iᵀ Q_i τ_i`,
//! `τ_i = V_i h_i + u_i` (eq. 5), s.t. `Σ h_i = F` (eq. 6), internal forces allowed. With
//! `x = [h_1; …; h_l]`, `P = blockdiag(2 V_iᵀQ_iV_i)`, `q_i = 2 V_iᵀQ_iu_i`, `G = [I … I]`, the
//! optimum is given by the normal (KKT) equations `[P Gᵀ; G 0] [x; ν] = [−q; F]`. They are
//! always consistent (the cost is a sum of squares, bounded below). They are solved by full-pivot
//! LU, or, if singular, by the symmetric-eigendecomposition pseudo-inverse (eigenvalues below
//! 1e-12 × the largest dropped), so that redundant or deficient robots (n_i < 6, singular J_i)
//! still give an optimal (minimum-norm) solution; the KKT residual is checked either way. When all
//! `V_iᵀQ_iV_i` are invertible and u = 0 this is the textbook
//! `h_i = W_i⁻¹ (Σ_k W_k⁻¹)⁻¹ F`, `W_i = V_iᵀQ_iV_i`. As a [`FullQpSolver`] back-end it
//! [ignores the bounds](FullQpSolver::respects_bounds): the pipeline lists those it violates.

use crate::backend::{FullQpSolver, FullStatus};
use crate::error::SolverError;
use crate::full_qp::full_quadratic;
use crate::problem::LoadProblem;
use nalgebra::{DMatrix, DVector, Vector6};

/// The weighted pseudo-inverse distribution (module docs), a [`FullQpSolver`] back-end.
#[derive(Debug, Clone, Copy, Default)]
pub struct PseudoInverseSolver;

impl FullQpSolver for PseudoInverseSolver {
    fn name(&self) -> &'static str {
        "pseudo-inverse"
    }

    fn solve_full(
        &mut self,
        problem: &LoadProblem,
        wrenches: &mut [Vector6<f64>],
    ) -> Result<FullStatus, SolverError> {
        let sol = solve_normal_equations(problem)?;
        for (i, h) in wrenches.iter_mut().enumerate() {
            *h = Vector6::from_column_slice(&sol.as_slice()[6 * i..6 * i + 6]);
        }
        Ok(FullStatus::Optimal)
    }

    fn respects_bounds(&self) -> bool {
        false
    }
}

/// The solution `[x; ν]` of the normal (KKT) equations of the unbounded problem (module docs).
fn solve_normal_equations(problem: &LoadProblem) -> Result<DVector<f64>, SolverError> {
    let l = problem.num_robots();
    let (p, q, _) = full_quadratic(problem);
    solve_wrench_kkt(&p, &q, problem.wrench(), l)
}

/// The normal (KKT) equations `[P Gᵀ; G 0] [x; ν] = [−q; F]` of `min ½ xᵀPx + qᵀx` over
/// `x = [h_1; …; h_l]` s.t. `Σ h_i = F` (`G = [I … I]`), solved as in the module docs (full-pivot
/// LU, else the minimum-norm solution); shared with the coupled distribution's pseudo-inverse.
pub(crate) fn solve_wrench_kkt(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    wrench: &Vector6<f64>,
    l: usize,
) -> Result<DVector<f64>, SolverError> {
    let n = 6 * l;
    let mut k = DMatrix::zeros(n + 6, n + 6);
    k.view_mut((0, 0), (n, n)).copy_from(p);
    for i in 0..l {
        for c in 0..6 {
            k[(n + c, 6 * i + c)] = 1.0;
            k[(6 * i + c, n + c)] = 1.0;
        }
    }
    let mut rhs = DVector::zeros(n + 6);
    rhs.rows_mut(0, n).copy_from(&(-q));
    rhs.rows_mut(n, 6).copy_from(wrench);
    // Full-pivot LU first; if the KKT matrix is singular (P singular on ker G: redundant wrench
    // directions of equal cost), the minimum-norm solution from the symmetric eigendecomposition
    // K = U Λ Uᵀ, eigenvalues below 1e-12 max|λ| dropped. (nalgebra's SVD solve was seen to return
    // a wrong solution, residual 0.3, on a well-conditioned 18 × 18 KKT matrix, so it is not used.)
    let residual_ok = |x: &DVector<f64>| {
        let r = (&k * x - &rhs).norm();
        r <= 1e-9 * (k.norm() * x.norm() + rhs.norm())
    };
    let sol = match k.clone().full_piv_lu().solve(&rhs) {
        Some(x) if x.iter().all(|v| v.is_finite()) && residual_ok(&x) => x,
        _ => {
            let eig = k.clone().symmetric_eigen();
            let cut = 1e-12 * eig.eigenvalues.amax();
            let ut_rhs = eig.eigenvectors.transpose() * &rhs;
            let scaled = DVector::from_iterator(
                n + 6,
                ut_rhs
                    .iter()
                    .zip(eig.eigenvalues.iter())
                    .map(|(&c, &e)| if e.abs() > cut { c / e } else { 0.0 }),
            );
            let x = &eig.eigenvectors * scaled;
            if !(x.iter().all(|v| v.is_finite()) && residual_ok(&x)) {
                return Err(SolverError::NonFiniteResult {
                    robot: None,
                    quantity: "pseudo-inverse KKT solution (eq. 9 without bounds)",
                    value: (&k * &x - &rhs).norm(),
                });
            }
            x
        }
    };
    Ok(sol)
}
