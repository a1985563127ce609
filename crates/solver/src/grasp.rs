//! The grasp matrix G of l contacts on one object, its kernel (internal forces) and the
//! grasp predicates of Mercorelli (Definitions 1 and 2).
//!
//! # Convention (ours, and how it maps to the papers)
//! All vectors are in the **world frame**. A grip wrench F_i = [f_i; m_i] is the wrench robot
//! (contact) i applies **on the object**, force first (N), moment second (N·m), taken at the
//! grip point p_i = p_ref + r_i, where r_i (m) is the grip offset from the object reference
//! point (the centre of mass). The stacked grip wrenches F = [F_1; …; F_l] are mapped to the
//! resultant wrench at the reference point by
//!
//! ```text
//!   G F = Σ_i R_i F_i,   R_i = [ I₃ 0 ; S(r_i) I₃ ]      (Choi–Lee eq. 3 and 6,
//!                                                      crate::wrench_transfer)
//! ```
//!
//! with S(r) the cross-product matrix, S(r)x = r × x. So for a **rigid grasp** G = [R_1 … R_l]
//! is 6 × 6l; for a **point contact with friction** only a force is transmitted and
//! G_i = [I₃; S(r_i)] (6 × 3), G is 6 × 3l.
//!
//! Mercorelli (eq. 2–3) defines G by the contact kinematics ᵒċ = Gᵀ u̇ and uses G t in the
//! object's dynamics M_o ü + Q_o = G t + w, with t the contact forces exerted **on the object**.
//! With the object twist u̇ = [v; ω] (linear first, at the reference point) our Gᵀ gives
//! R_iᵀ [v; ω] = [v + ω × r_i; ω], the velocity of the grip frame, so **our G is Mercorelli's
//! G** (d = 6, and his t is our stacked F). Choi–Lee's h_i = R_i F_i are the robots' wrenches
//! at the reference point (eq. 3), and eq. 6 is G F = Σ h_i.
//!
//! # Rank tolerance
//! Rank decisions (kernel, left kernel, pseudo-inverse) count a singular value σ of G when
//! σ > `tol` · σ_max, with `tol` = [`GRASP_RANK_TOLERANCE`] unless set with
//! [`GraspMatrix::with_tolerance`]. A rigid grasp always has rank 6 (each R_i is invertible),
//! so it is never indeterminate and ker G has dimension 6(l − 1).

use nalgebra::{DMatrix, Vector3, Vector6};

use crate::error::GraspError;
use crate::subspace::{Subspace, subspace_thin_svd};
use crate::transfer::wrench_transfer;

/// Default relative rank tolerance of G (σ > tol · σ_max counts). Offsets given to about 12
/// significant digits still decide collinearity correctly with this margin.
pub const GRASP_RANK_TOLERANCE: f64 = 1e-9;

/// The contact model of every contact of a grasp.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GraspContactModel {
    /// Rigid grasp: a full wrench [f; m] (6 components) is transmitted, G_i = R_i.
    Rigid,
    /// Point contact with friction: a force f (3 components) is transmitted,
    /// G_i = [I₃; S(r_i)].
    PointWithFriction,
}

impl GraspContactModel {
    /// Number of wrench components transmitted per contact (6 or 3).
    pub fn wrench_dim(self) -> usize {
        match self {
            GraspContactModel::Rigid => 6,
            GraspContactModel::PointWithFriction => 3,
        }
    }
}

/// The grasp matrix G (6 × n, n = l · wrench_dim) of l contacts, with its SVD-derived
/// kernel, left kernel and pseudo-inverse. Immutable once built.
#[derive(Clone, Debug)]
pub struct GraspMatrix {
    model: GraspContactModel,
    offsets: Vec<Vector3<f64>>,
    g: DMatrix<f64>,
    rank: usize,
    pinv: DMatrix<f64>,
    /// The row space's orthonormal basis (n × rank), from the SVD.
    row_space: DMatrix<f64>,
    /// ker G, computed on first use: its basis is n × (n − rank), and the orthogonal
    /// complement costs O(n³), which a run with hundreds of robots must not pay at set-up
    /// (the projectors need only G and G⁺).
    kernel: std::sync::OnceLock<DMatrix<f64>>,
    left_kernel: DMatrix<f64>,
}

impl GraspMatrix {
    /// Rigid grasps at offsets r_i (world frame, m): G = [R_1 … R_l], 6 × 6l.
    pub fn rigid(offsets: &[Vector3<f64>]) -> Result<Self, GraspError> {
        Self::new(GraspContactModel::Rigid, offsets, GRASP_RANK_TOLERANCE)
    }

    /// Point contacts with friction at offsets r_i: G = [G_1 … G_l], G_i = [I₃; S(r_i)], 6 × 3l.
    pub fn point_contacts(offsets: &[Vector3<f64>]) -> Result<Self, GraspError> {
        Self::new(
            GraspContactModel::PointWithFriction,
            offsets,
            GRASP_RANK_TOLERANCE,
        )
    }

    /// Same grasp with another relative rank tolerance (σ > tol · σ_max counts).
    pub fn with_tolerance(&self, tolerance: f64) -> Result<Self, GraspError> {
        Self::new(self.model, &self.offsets, tolerance)
    }

    /// General constructor.
    pub fn new(
        model: GraspContactModel,
        offsets: &[Vector3<f64>],
        tolerance: f64,
    ) -> Result<Self, GraspError> {
        if offsets.is_empty() {
            return Err(GraspError::NoContacts);
        }
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(GraspError::InvalidTolerance { value: tolerance });
        }
        for (i, r) in offsets.iter().enumerate() {
            for (axis, &v) in ["x", "y", "z"].iter().zip(r.iter()) {
                if !v.is_finite() {
                    return Err(GraspError::NonFiniteOffset {
                        contact: i,
                        axis,
                        value: v,
                    });
                }
            }
        }
        let w = model.wrench_dim();
        let n = w * offsets.len();
        let mut g = DMatrix::zeros(6, n);
        for (i, r) in offsets.iter().enumerate() {
            let ri = wrench_transfer(r);
            g.view_mut((0, w * i), (6, w)).copy_from(&ri.columns(0, w));
        }
        // Thin SVD G = L diag(σ) Rᵀ (one-sided Jacobi, see crate::subspace).
        let (l, sigma, r) = subspace_thin_svd(&g);
        let sigma_max = sigma.first().cloned().unwrap_or(0.0);
        let rank = sigma.iter().filter(|&&s| s > tolerance * sigma_max).count();
        let mut pinv = DMatrix::zeros(n, 6);
        for (k, &s) in sigma.iter().enumerate().take(rank) {
            pinv += r.column(k) * l.column(k).transpose() / s;
        }
        let row_space = r.columns(0, rank).into_owned(); // n × rank, orthonormal
        let col_space = l.columns(0, rank).into_owned(); // 6 × rank
        let left_kernel = Subspace::span(&col_space, 0.5)
            .orthogonal_complement()
            .basis()
            .clone();
        Ok(Self {
            model,
            offsets: offsets.to_vec(),
            g,
            rank,
            pinv,
            row_space,
            kernel: std::sync::OnceLock::new(),
            left_kernel,
        })
    }

    /// Wrench components per contact (6 rigid, 3 point).
    pub fn wrench_dim(&self) -> usize {
        self.model.wrench_dim()
    }

    /// Columns of G (stacked contact-wrench dimension, l · wrench_dim).
    pub fn num_columns(&self) -> usize {
        self.g.ncols()
    }

    /// G itself (6 × n): stacked grip wrenches → resultant at the reference point.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.g
    }

    /// Numerical rank of G.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Moore–Penrose pseudo-inverse G⁺ (n × 6), truncated at the rank tolerance. G⁺w is the
    /// minimum-Euclidean-norm set of grip wrenches with resultant w (when w ∈ im G).
    pub fn pseudo_inverse_matrix(&self) -> &DMatrix<f64> {
        &self.pinv
    }

    /// Orthonormal basis of ker G (n × (n − rank)): the internal forces of Mercorelli
    /// (Definition 2 and section 3), stacked grip wrenches with zero resultant.
    /// Computed on the first call (O(n³) in the stacked dimension n; nothing else needs it).
    pub fn kernel_basis(&self) -> &DMatrix<f64> {
        self.kernel.get_or_init(|| {
            Subspace::span(&self.row_space, 0.5)
                .orthogonal_complement()
                .basis()
                .clone()
        })
    }

    /// Orthonormal basis of ker Gᵀ (6 × (6 − rank)): object twists that move no contact.
    pub fn left_kernel_basis(&self) -> &DMatrix<f64> {
        &self.left_kernel
    }

    /// Mercorelli Definition 2: graspable iff ker G ≠ 0 (internal forces exist).
    pub fn graspable(&self) -> bool {
        // dim ker G = n − rank: no basis needed.
        self.g.ncols() > self.rank
    }

    /// Mercorelli Definition 1: indeterminate iff ker Gᵀ ≠ 0.
    pub fn indeterminate(&self) -> bool {
        self.left_kernel.ncols() > 0
    }

    /// Resultant wrench G F at the reference point (world frame, force first) of stacked grip
    /// wrenches `stacked` (length n).
    pub fn resultant(&self, stacked: &[f64]) -> Result<Vector6<f64>, GraspError> {
        check_stacked("stacked grip wrenches", stacked, self.num_columns())?;
        Ok(grasp_apply(&self.g, stacked.iter().copied()))
    }
}

/// y = G x for a 6 × n grasp matrix `g` and the n entries of x, without checks (the caller
/// has checked the length) and without allocating; zero entries of x are skipped.
pub(crate) fn grasp_apply(g: &DMatrix<f64>, x: impl IntoIterator<Item = f64>) -> Vector6<f64> {
    let mut y = Vector6::zeros();
    for (c, xc) in x.into_iter().enumerate() {
        if xc != 0.0 {
            for r in 0..6 {
                y[r] += g[(r, c)] * xc;
            }
        }
    }
    y
}

/// Z = W Gᵀ (G W Gᵀ)⁻¹ (n × d) for a d × n matrix G and an SPD weight W (n × n); `None` when
/// the Cholesky factorisation of G W Gᵀ fails (G without full row rank). I − Z G is the
/// projector onto ker G along im(W Gᵀ), orthogonal in the W⁻¹ metric (Mercorelli eq. 15–17
/// with W = K or W = B). Computed as ((G W Gᵀ)⁻¹ (W Gᵀ)ᵀ)ᵀ, using the symmetry of G W Gᵀ.
pub(crate) fn weighted_right_inverse(g: &DMatrix<f64>, w: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let wgt = w * g.transpose(); // n × d
    let chol = (g * &wgt).cholesky()?; // d × d, SPD when G has full row rank
    Some(chol.solve(&wgt.transpose()).transpose())
}

pub(crate) fn check_stacked(input: &'static str, x: &[f64], n: usize) -> Result<(), GraspError> {
    if x.len() != n {
        return Err(GraspError::Dimension {
            input,
            expected_rows: n,
            expected_cols: 1,
            rows: x.len(),
            cols: 1,
        });
    }
    for (i, &v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(GraspError::NonFinite {
                input,
                row: i,
                col: 0,
                value: v,
            });
        }
    }
    Ok(())
}

/// Checks shape and finiteness of a matrix input.
pub(crate) fn check_matrix(
    input: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), GraspError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(GraspError::Dimension {
            input,
            expected_rows: rows,
            expected_cols: cols,
            rows: m.nrows(),
            cols: m.ncols(),
        });
    }
    for c in 0..cols {
        for r in 0..rows {
            let v = m[(r, c)];
            if !v.is_finite() {
                return Err(GraspError::NonFinite {
                    input,
                    row: r,
                    col: c,
                    value: v,
                });
            }
        }
    }
    Ok(())
}

/// Checks that `m` (n × n, finite) is symmetric (|a_ij − a_ji| ≤ 1e-9 · max|a|) and positive
/// definite (Cholesky). When `block` is given, each diagonal block of that size is tested
/// first so that the failing contact can be named.
pub(crate) fn check_spd(
    input: &'static str,
    m: &DMatrix<f64>,
    n: usize,
    block: Option<usize>,
) -> Result<(), GraspError> {
    check_matrix(input, m, n, n)?;
    let scale = m.amax();
    let mut worst = (0usize, 0usize, 0.0f64);
    for c in 0..n {
        for r in 0..c {
            let d = (m[(r, c)] - m[(c, r)]).abs();
            if d > worst.2 {
                worst = (r, c, d);
            }
        }
    }
    if worst.2 > 1e-9 * scale {
        return Err(GraspError::NotSymmetric {
            input,
            row: worst.0,
            col: worst.1,
            difference: worst.2,
        });
    }
    if let Some(b) = block
        && b > 0
        && n.is_multiple_of(b)
    {
        for i in 0..n / b {
            let blk = m.view((b * i, b * i), (b, b)).into_owned();
            if blk.cholesky().is_none() {
                return Err(GraspError::NotPositiveDefinite {
                    input,
                    contact: Some(i),
                });
            }
        }
    }
    if n > 0 && m.clone().cholesky().is_none() {
        return Err(GraspError::NotPositiveDefinite {
            input,
            contact: None,
        });
    }
    Ok(())
}
