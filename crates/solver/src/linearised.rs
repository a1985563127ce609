//! Mercorelli's linearised model of a general manipulation system (eq. 4–8) and its
//! reachable contact-force and internal-force subspaces (Proposition 2, Definition 3,
//! Theorem 1, eq. 15–17).
//!
//! # Model
//! q ∈ ℝ^{nq} joint positions, u ∈ ℝ^d object pose (d = 6: [position; small rotation] at the
//! reference point, world frame), t ∈ ℝ^{nc} stacked contact forces **exerted on the object**
//! (for rigid grasps: our stacked grip wrenches, force first, see the `grasp` module).
//! Contacts are visco-elastic, t = K (ʰc − ᵒc) + B (ʰċ − ᵒċ) (eq. 1), with ʰċ = J q̇ and
//! ᵒċ = Gᵀ u̇ (eq. 2), so J (nc × nq) is the contact Jacobian of all arms (world-aligned, at the
//! contact points, linear rows first per contact) and G (d × nc) is the grasp matrix. The
//! dynamics are M_h q̈ + Q_h = −Jᵀ t + τ and M_o ü + Q_o = G t + w (eq. 3). Linearised at an
//! equilibrium, neglecting gravity and the variation of J and G (eq. 4–7), with
//! x = [δq; δu; δq̇; δu̇] ∈ ℝ^{2N}, N = nq + d:
//!
//! ```text
//!   ẋ = A x + B_τ δτ + B_w δw,   A = [0 I; L_k L_b],  L_k = −M⁻¹P_k,  L_b = −M⁻¹P_b,
//!   M = diag(M_h, M_o),  W = [Jᵀ; −G],  P_k = W K Wᵀ,  P_b = W B Wᵀ,
//!   B_τ = [0; 0; M_h⁻¹; 0],  B_w = [0; 0; 0; M_o⁻¹],
//!   δt = C_t x,  C_t = [K J, −K Gᵀ, B J, −B Gᵀ]                              (eq. 8)
//! ```
//!
//! # What is computed, and what holds
//! The statements; the derivations are in `docs/linearised.md`, and tests/mercorelli.rs checks
//! each one numerically.
//! * `min 𝓘(A, im B_τ)` (Krylov, [`Subspace::min_invariant`]) and the reachable contact forces
//!   **by definition**, R_t,τ = C_t · min 𝓘(A, im B_τ)
//!   ([`LinearisedModel::reachable_contact_forces`]).
//! * Proposition 2's closed form min 𝓘(K Gᵀ M_o⁻¹ G, im K J)
//!   ([`LinearisedModel::proposition2_contact_forces`]) equals the definition when B = βK;
//!   without proportionality the definition is in general larger (and contains it).
//! * R_ii = R_t,τ ∩ ker G (Definition 3, [`LinearisedModel::reachable_internal_forces`]) and
//!   Theorem 1's im((I − K Gᵀ (G K Gᵀ)⁻¹ G) K J)
//!   ([`LinearisedModel::theorem1_internal_forces`]) coincide when B = βK and ker Gᵀ = 0 (the
//!   paper's proof step (13) is not valid as written; the inclusions (9) and (10) hold for the
//!   reasons given in the note). Without B ∝ K, (9) is still observed, equality fails in general.
//! * E_ii = (I − K Gᵀ (G K Gᵀ)⁻¹ G) C_t (eq. 15), Q_k (eq. 16), Q_β (eq. 17): E_ii =
//!   [Q_k 0 Q_β 0] when B = βK, not in general; "im Q_k = im Q_β when im K = im B" is false in
//!   general, true for B ∝ K.
//!
//! Units: q in rad or m, u in [m; rad], t in [N; N·m], K in [N/m; N·m/rad], B in
//! [N·s/m; N·m·s/rad], M_h, M_o in kg / kg·m². Everything here allocates; none of it is a
//! per-step path.

use nalgebra::DMatrix;

use crate::error::GraspError;
use crate::grasp::{GraspMatrix, check_matrix, check_spd, weighted_right_inverse};
use crate::subspace::{
    KRYLOV_RANK_TOLERANCE, SUBSPACE_ANGLE_TOLERANCE, SUBSPACE_RANK_TOLERANCE, Subspace,
    subspace_numerical_rank,
};

/// The linearised manipulation system of Mercorelli eq. 4–8 (immutable once built).
#[derive(Clone, Debug)]
pub struct LinearisedModel {
    j: DMatrix<f64>,
    g: DMatrix<f64>,
    k: DMatrix<f64>,
    b: DMatrix<f64>,
    m_o_inv: DMatrix<f64>,
    a: DMatrix<f64>,
    b_tau: DMatrix<f64>,
    b_w: DMatrix<f64>,
    c_t: DMatrix<f64>,
}

impl LinearisedModel {
    /// Builds A, B_τ, B_w, C_t (eq. 6–8) from J (nc × nq), G (d × nc), K and B (nc × nc,
    /// SPD), M_h (nq × nq, SPD) and M_o (d × d, SPD). Errors name the offending input.
    pub fn new(
        j: &DMatrix<f64>,
        g: &DMatrix<f64>,
        k: &DMatrix<f64>,
        b: &DMatrix<f64>,
        m_h: &DMatrix<f64>,
        m_o: &DMatrix<f64>,
    ) -> Result<Self, GraspError> {
        let (nc, nq) = j.shape();
        let d = g.nrows();
        if nc == 0 || nq == 0 {
            return Err(GraspError::Empty {
                input: "Jacobian J",
            });
        }
        if d == 0 {
            return Err(GraspError::Empty {
                input: "grasp matrix G",
            });
        }
        check_matrix("Jacobian J", j, nc, nq)?;
        check_matrix("grasp matrix G", g, d, nc)?;
        check_spd("stiffness K", k, nc, None)?;
        check_spd("damping B", b, nc, None)?;
        check_spd("hand inertia M_h", m_h, nq, None)?;
        check_spd("object inertia M_o", m_o, d, None)?;
        let nn = nq + d;
        let mut m = DMatrix::zeros(nn, nn);
        m.view_mut((0, 0), (nq, nq)).copy_from(m_h);
        m.view_mut((nq, nq), (d, d)).copy_from(m_o);
        let m_chol = m.cholesky().ok_or(GraspError::NotPositiveDefinite {
            input: "M = diag(M_h, M_o)",
            contact: None,
        })?;
        let mut w = DMatrix::zeros(nn, nc); // W = [Jᵀ; −G]
        w.view_mut((0, 0), (nq, nc)).copy_from(&j.transpose());
        w.view_mut((nq, 0), (d, nc)).copy_from(&(-g));
        let p_k = &w * k * w.transpose();
        let p_b = &w * b * w.transpose();
        let l_k = -m_chol.solve(&p_k);
        let l_b = -m_chol.solve(&p_b);
        let mut a = DMatrix::zeros(2 * nn, 2 * nn);
        a.view_mut((0, nn), (nn, nn))
            .copy_from(&DMatrix::identity(nn, nn));
        a.view_mut((nn, 0), (nn, nn)).copy_from(&l_k);
        a.view_mut((nn, nn), (nn, nn)).copy_from(&l_b);
        let m_h_inv = m_h
            .clone()
            .cholesky()
            .ok_or(GraspError::NotPositiveDefinite {
                input: "hand inertia M_h",
                contact: None,
            })?
            .inverse();
        let m_o_inv = m_o
            .clone()
            .cholesky()
            .ok_or(GraspError::NotPositiveDefinite {
                input: "object inertia M_o",
                contact: None,
            })?
            .inverse();
        let mut b_tau = DMatrix::zeros(2 * nn, nq);
        b_tau.view_mut((nn, 0), (nq, nq)).copy_from(&m_h_inv);
        let mut b_w = DMatrix::zeros(2 * nn, d);
        b_w.view_mut((nn + nq, 0), (d, d)).copy_from(&m_o_inv);
        let mut c_t = DMatrix::zeros(nc, 2 * nn);
        let gt = g.transpose();
        c_t.view_mut((0, 0), (nc, nq)).copy_from(&(k * j));
        c_t.view_mut((0, nq), (nc, d)).copy_from(&(-(k * &gt)));
        c_t.view_mut((0, nn), (nc, nq)).copy_from(&(b * j));
        c_t.view_mut((0, nn + nq), (nc, d)).copy_from(&(-(b * &gt)));
        Ok(Self {
            j: j.clone(),
            g: g.clone(),
            k: k.clone(),
            b: b.clone(),
            m_o_inv,
            a,
            b_tau,
            b_w,
            c_t,
        })
    }

    /// As [`LinearisedModel::new`] with G taken from a [`GraspMatrix`] (d = 6).
    pub fn from_grasp(
        grasp: &GraspMatrix,
        j: &DMatrix<f64>,
        k: &DMatrix<f64>,
        b: &DMatrix<f64>,
        m_h: &DMatrix<f64>,
        m_o: &DMatrix<f64>,
    ) -> Result<Self, GraspError> {
        Self::new(j, grasp.matrix(), k, b, m_h, m_o)
    }

    /// Number of joints nq.
    pub fn num_joints(&self) -> usize {
        self.j.ncols()
    }

    /// Object pose dimension d.
    pub fn object_dim(&self) -> usize {
        self.g.nrows()
    }

    /// Stacked contact-force dimension nc.
    pub fn num_contact_forces(&self) -> usize {
        self.j.nrows()
    }

    /// Dynamic matrix A (eq. 6–7), 2N × 2N.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// Input matrix B_τ (eq. 6), 2N × nq.
    pub fn b_tau(&self) -> &DMatrix<f64> {
        &self.b_tau
    }

    /// Disturbance matrix B_w (eq. 6), 2N × d.
    pub fn b_w(&self) -> &DMatrix<f64> {
        &self.b_w
    }

    /// Contact-force output matrix C_t (eq. 8), nc × 2N.
    pub fn c_t(&self) -> &DMatrix<f64> {
        &self.c_t
    }

    /// β with B = βK if the damping is proportional to the stiffness
    /// (‖B − βK‖_F ≤ 1e-9 ‖B‖_F for the least-squares β), else `None`.
    pub fn damping_ratio(&self) -> Option<f64> {
        let beta = self.b.dot(&self.k) / self.k.dot(&self.k);
        let res = (&self.b - &self.k * beta).norm();
        (res <= 1e-9 * self.b.norm()).then_some(beta)
    }

    /// min 𝓘(A, im B_τ), the reachable state subspace (Proposition 1), in ℝ^{2N}
    /// (original coordinates x = [δq; δu; δq̇; δu̇]).
    ///
    /// Computed on the balanced pair (T A T⁻¹, T B_τ), T = diag(I_N, I_N/ω), ω = √‖L_k‖_F:
    /// Krylov subspaces commute with similarity (min 𝓘(TAT⁻¹, T im B) = T min 𝓘(A, im B)),
    /// and balancing keeps the rank decisions meaningful when stiff contacts make ‖L_k‖ ≫ 1
    /// (without it, K ≈ 1e10 N/m on a 10 g object loses directions).
    pub fn min_invariant_subspace(&self) -> Result<Subspace, GraspError> {
        let (q_s, omega) = self.balanced_min_invariant()?;
        let nn = self.a.nrows() / 2;
        let mut q = q_s;
        q.rows_mut(nn, nn).scale_mut(omega); // T⁻¹ Q_s
        Ok(Subspace::span_full_rank(&q))
    }

    /// Orthonormal basis Q_s of min 𝓘(T A T⁻¹, T im B_τ) and ω (see
    /// [`LinearisedModel::min_invariant_subspace`]).
    fn balanced_min_invariant(&self) -> Result<(DMatrix<f64>, f64), GraspError> {
        let nn = self.a.nrows() / 2;
        let lk_norm = self.a.view((nn, 0), (nn, nn)).norm();
        let omega = if lk_norm > 0.0 { lk_norm.sqrt() } else { 1.0 };
        let mut a_s = self.a.clone();
        a_s.view_mut((0, nn), (nn, nn)).scale_mut(omega);
        a_s.view_mut((nn, 0), (nn, nn)).scale_mut(1.0 / omega);
        let mut b_s = self.b_tau.clone();
        b_s.rows_mut(nn, nn).scale_mut(1.0 / omega);
        let q_s = Subspace::min_invariant(&a_s, &b_s, KRYLOV_RANK_TOLERANCE)?;
        Ok((q_s.basis().clone(), omega))
    }

    /// Reachable contact forces by definition, R_t,τ = C_t · min 𝓘(A, im B_τ) (Proposition 2,
    /// left-hand side), in ℝ^{nc}. Evaluated as (C_t T⁻¹) · Q_s in the balanced coordinates.
    pub fn reachable_contact_forces(&self) -> Result<Subspace, GraspError> {
        let (q_s, omega) = self.balanced_min_invariant()?;
        let nn = self.a.nrows() / 2;
        let mut c_s = self.c_t.clone();
        c_s.columns_mut(nn, nn).scale_mut(omega); // C_t T⁻¹
        Ok(Subspace::span(&(c_s * q_s), SUBSPACE_RANK_TOLERANCE))
    }

    /// Proposition 2's closed form min 𝓘(K Gᵀ M_o⁻¹ G, im K J) (valid for B ∝ K).
    pub fn proposition2_contact_forces(&self) -> Result<Subspace, GraspError> {
        let op = &self.k * self.g.transpose() * &self.m_o_inv * &self.g;
        Subspace::min_invariant(&op, &(&self.k * &self.j), KRYLOV_RANK_TOLERANCE)
    }

    /// ker G ⊂ ℝ^{nc} (rank tolerance [`SUBSPACE_RANK_TOLERANCE`]).
    pub fn grasp_kernel(&self) -> Subspace {
        Subspace::kernel(&self.g, SUBSPACE_RANK_TOLERANCE)
    }

    /// Reachable internal forces by Definition 3: R_t,τ ∩ ker G.
    pub fn reachable_internal_forces(&self) -> Result<Subspace, GraspError> {
        self.reachable_contact_forces()?
            .intersection(&self.grasp_kernel(), SUBSPACE_ANGLE_TOLERANCE)
    }

    /// The stiffness-weighted projector P_K = I − K Gᵀ (G K Gᵀ)⁻¹ G (nc × nc). Errors if
    /// G K Gᵀ is singular (indeterminate grasp, ker Gᵀ ≠ 0).
    pub fn stiffness_projector(&self) -> Result<DMatrix<f64>, GraspError> {
        weighted_projector(&self.g, &self.k, SUBSPACE_RANK_TOLERANCE)
    }

    /// Q_k = (I − K Gᵀ (G K Gᵀ)⁻¹ G) K J (eq. 16), nc × nq.
    pub fn q_k(&self) -> Result<DMatrix<f64>, GraspError> {
        Ok(self.stiffness_projector()? * &self.k * &self.j)
    }

    /// Q_β = (I − B Gᵀ (G B Gᵀ)⁻¹ G) B J (eq. 17), nc × nq.
    pub fn q_beta(&self) -> Result<DMatrix<f64>, GraspError> {
        Ok(weighted_projector(&self.g, &self.b, SUBSPACE_RANK_TOLERANCE)? * &self.b * &self.j)
    }

    /// E_ii = (I − K Gᵀ (G K Gᵀ)⁻¹ G) C_t (eq. 15), nc × 2N: the regulated internal-force
    /// output e_ii = E_ii x.
    pub fn e_ii(&self) -> Result<DMatrix<f64>, GraspError> {
        Ok(self.stiffness_projector()? * &self.c_t)
    }

    /// Theorem 1's subspace im((I − K Gᵀ (G K Gᵀ)⁻¹ G) K J) = im Q_k.
    pub fn theorem1_internal_forces(&self) -> Result<Subspace, GraspError> {
        Ok(Subspace::span(&self.q_k()?, SUBSPACE_RANK_TOLERANCE))
    }
}

/// I − W Gᵀ (G W Gᵀ)⁻¹ G for SPD W; errors if G has deficient row rank.
fn weighted_projector(
    g: &DMatrix<f64>,
    w: &DMatrix<f64>,
    rank_tol: f64,
) -> Result<DMatrix<f64>, GraspError> {
    let d = g.nrows();
    let rank = subspace_numerical_rank(&g.transpose(), rank_tol);
    if rank < d {
        return Err(GraspError::IndeterminateGrasp { rank, rows: d });
    }
    let z = weighted_right_inverse(g, w).ok_or(GraspError::IndeterminateGrasp { rank, rows: d })?;
    let n = g.ncols();
    Ok(DMatrix::identity(n, n) - z * g)
}
