//! Whether a friction distribution's internal part (the squeeze) lies in the **reachable
//! internal-force subspace** of Mercorelli's Theorem 1 (issue #16).
//!
//! # The subspace (Mercorelli, Theorem 1 and eq. 16)
//! With the grasp matrix `G = [R_1 … R_l]` (6 × 6l, `R_i` = [`crate::wrench_transfer`] of the
//! pad centre's offset, Choi–Lee eq. 3, 6), the stacked hand Jacobian
//! `J = blockdiag(J_1, …, J_l)` (6l × Σ n_i, each `J_i` world-aligned at the pad centre,
//! `τ_i = u_i + J_iᵀ F_i`) and a grasp stiffness `K` proportional to the damping `B`,
//! Theorem 1 states
//!
//! `R_ii,τ = im((I − K Gᵀ (G K Gᵀ)⁻¹ G) K J)`
//!
//! (the paper's notation; its proof has typos, the statement is re-derived here). A
//! [`crate::FrictionProblem`] carries no grasp stiffness; the check uses **K = I** (any
//! `K = kI`, and then `B = βI` satisfies the hypothesis), under which the projector is the
//! Euclidean one `I − G⁺G` that [`crate::PadReport::internal_wrench`] already uses
//! (`InternalForceProjector::euclidean`). World frame, force first, N and N·m mixed in the one
//! Euclidean norm of the stacked `[f; m]` (the crate's convention for the internal part).
//!
//! # The membership test (derived)
//! Let `P = I − Gᵀ(GGᵀ)⁻¹G` (so `P Gᵀ = 0`, `P s = s` for `s ∈ ker G`). For an internal part
//! `s ∈ ker G`: `s ∈ im(P J)` ⇔ `s ∈ im J + im Gᵀ`. (⇒: `P J x = J x − Gᵀ (GGᵀ)⁻¹ G J x`.
//! ⇐: `s = J x + Gᵀ y` gives `s = P s = P J x`.) So the **residual** is the Euclidean distance
//! of `s` from `im [J  Gᵀ]`, i.e. the norm of its component in `ker Jᵀ ∩ ker G` (the internal
//! forces no joint torque produces: τ does not see them). When every `J_i` has full row rank 6,
//! `im J = ℝ^{6l}`: every internal force is reachable and the residual is exactly 0 (this path
//! allocates nothing; it is decided by `σ_min(J_i) > JACOBIAN_FULL_RANK_RATIO · σ_max(J_i)` from
//! the eigenvalues of `J_i J_iᵀ`). Otherwise the span is computed with the crate's Jacobi SVD
//! (`Subspace::span`, rank tolerance [`crate::SUBSPACE_RANK_TOLERANCE`]; this path allocates).
//!
//! # The tolerance
//! Reachable iff `residual ≤ REACHABILITY_TOL · ‖s‖` ([`REACHABILITY_TOL`] = 1e-6) or `s = 0`.
//! Why 1e-6: the internal part comes from an interior-point solution accurate to about 1e-9
//! relative (tolerance 1e-10) and the span's basis to about 1e-12, so a reachable squeeze shows
//! a relative residual of 1e-9 or less; an unreachable one shows the fraction of the squeeze
//! that no torque produces, O(1) in the tests.

use crate::friction::FrictionProblem;
use crate::subspace::{SUBSPACE_RANK_TOLERANCE, Subspace};
use crate::transfer::wrench_transfer;
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

/// Relative tolerance of the reachability verdict: reachable iff the residual is at most this
/// times the internal part's norm (module docs for why 1e-6).
pub const REACHABILITY_TOL: f64 = 1e-6;

/// `J_i` counts as full row rank (fast path, every internal force reachable) when
/// `σ_min / σ_max` exceeds this; below it the exact span is computed.
const JACOBIAN_FULL_RANK_RATIO: f64 = 1e-6;

/// The verdict of [`SqueezeReachability`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reachability {
    /// The internal part lies in Theorem 1's reachable subspace (within [`REACHABILITY_TOL`]).
    #[default]
    Reachable,
    /// It has a component in `ker Jᵀ ∩ ker G` that no joint torque produces.
    NotReachable,
}

/// Whether the squeeze lies in Mercorelli's Theorem 1 reachable internal-force subspace
/// (K = I; module docs for the test and the tolerance).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SqueezeReachability {
    /// The verdict.
    pub verdict: Reachability,
    /// Euclidean distance of the stacked internal part `s = (I − G⁺G) F` from
    /// `R_ii = im((I − G⁺G) J)` (mixed N and N·m, the internal part's norm).
    pub residual: f64,
    /// `residual / ‖s‖` (0 when s = 0).
    pub relative_residual: f64,
    /// `‖s‖`.
    pub internal_norm: f64,
    /// `dim(ker Jᵀ ∩ ker G)`: the internal directions no torque reaches (0 when every `J_i`
    /// has full row rank).
    pub unreachable_dim: usize,
    /// The relative tolerance used ([`REACHABILITY_TOL`]).
    pub tolerance: f64,
}

fn full_row_rank(j: &DMatrix<f64>) -> bool {
    if j.nrows() != 6 || j.ncols() < 6 {
        return false;
    }
    let mut jjt = Matrix6::zeros();
    for r in 0..6 {
        for c in 0..=r {
            let mut s = 0.0;
            for k in 0..j.ncols() {
                s += j[(r, k)] * j[(c, k)];
            }
            jjt[(r, c)] = s;
            jjt[(c, r)] = s;
        }
    }
    let ev = jjt.symmetric_eigenvalues();
    let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    hi > 0.0 && lo > JACOBIAN_FULL_RANK_RATIO * JACOBIAN_FULL_RANK_RATIO * hi
}

/// The Theorem 1 check of the stacked internal part `internal[i]` (pad i's part of
/// `(I − G⁺G) F`, world, pad centre) for `problem`'s robots (module docs).
pub fn squeeze_reachability(
    problem: &FrictionProblem,
    internal: &[Vector6<f64>],
) -> SqueezeReachability {
    let robots = problem.robots();
    let norm = internal
        .iter()
        .map(|w| w.norm_squared())
        .sum::<f64>()
        .sqrt();
    let mut out = SqueezeReachability {
        verdict: Reachability::Reachable,
        residual: 0.0,
        relative_residual: 0.0,
        internal_norm: norm,
        unreachable_dim: 0,
        tolerance: REACHABILITY_TOL,
    };
    if robots.iter().all(|r| full_row_rank(&r.jacobian)) {
        return out;
    }
    // M = [J  Gᵀ] (6l × (Σ n_i + 6)); residual = dist(s, im M).
    let l = robots.len();
    let n: usize = robots.iter().map(|r| r.dof()).sum();
    let mut m = DMatrix::zeros(6 * l, n + 6);
    let mut col = 0;
    for (i, r) in robots.iter().enumerate() {
        m.view_mut((6 * i, col), (6, r.dof()))
            .copy_from(&r.jacobian);
        col += r.dof();
        m.view_mut((6 * i, n), (6, 6))
            .copy_from(&wrench_transfer(&r.offset).transpose());
    }
    let span = Subspace::span(&m, SUBSPACE_RANK_TOLERANCE);
    let s = DVector::from_iterator(6 * l, internal.iter().flat_map(|w| w.iter().copied()));
    out.unreachable_dim = 6 * l - span.dim();
    out.residual = span.distance(&s).unwrap_or(f64::NAN);
    out.relative_residual = if norm > 0.0 { out.residual / norm } else { 0.0 };
    if !(norm == 0.0 || out.residual <= REACHABILITY_TOL * norm) {
        out.verdict = Reachability::NotReachable;
    }
    out
}
