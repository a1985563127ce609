//! Linear subspaces of ℝⁿ represented by orthonormal bases, and the operations the
//! internal-force analysis (Mercorelli, Definition 3 and Theorem 1) needs: numerical rank,
//! orthonormal basis of a column span, orthogonal complement, sum, intersection, principal
//! angles, inclusion and equality tests, and the minimal A-invariant subspace containing im B
//! (Basile–Marro's `min 𝓘(A, im B)`, computed as an orthonormalised Krylov sequence).
//!
//! # Numerics
//! * **Rank** (`rel_tol`): a singular value σ counts when σ > `rel_tol` · σ_max of the matrix
//!   whose span is taken (default [`SUBSPACE_RANK_TOLERANCE`]). A matrix whose largest singular
//!   value is zero (or which has no columns) spans the zero subspace.
//! * **Angles** (`angle_tol`, radians): two directions are "the same" when the sine of their
//!   principal angle is ≤ `angle_tol` (default [`SUBSPACE_ANGLE_TOLERANCE`]). Small angles are
//!   computed from sines (SVD of (I − UUᵀ)V) and large ones from cosines (SVD of UᵀV), so both
//!   are accurate to about machine precision (Knyazev & Argentati, SIAM J. Sci. Comput. 2002).
//! * **SVD**: every singular value decomposition here is a one-sided Jacobi SVD
//!   ([`subspace_thin_svd`]). nalgebra 0.35's Golub–Kahan SVD was found to return a
//!   factorisation with a reconstruction error of 8e-5 on a well-scaled 11 × 7 matrix of rank 5
//!   (two orthonormal bases side by side) — the open upstream bug dimforge/nalgebra#1172
//!   ("SVD: occasional failure to decompose", reproduced there on 0.35.0, also for full-rank
//!   input when singular vectors are requested); the Jacobi method is slower but accurate to about
//!   machine precision relative to ‖A‖ (Demmel & Veselić, SIAM J. Matrix Anal. Appl. 1992).
//!
//! Every operation is pure and allocates; none of them is meant for a per-step hot path.

use nalgebra::{DMatrix, DVector};

use crate::error::GraspError;

/// Default relative rank tolerance (σ > tol · σ_max), see the module documentation.
pub const SUBSPACE_RANK_TOLERANCE: f64 = 1e-9;
/// Default angle tolerance (radians, compared with sin θ), see the module documentation.
pub const SUBSPACE_ANGLE_TOLERANCE: f64 = 1e-6;
/// Default Krylov deflation tolerance for [`Subspace::min_invariant`]: a new direction is kept
/// when its component orthogonal to the directions found so far exceeds `tol · ‖A‖_F`.
pub const KRYLOV_RANK_TOLERANCE: f64 = 1e-9;

/// A linear subspace of ℝⁿ, stored as an n × k matrix with orthonormal columns (k = dimension;
/// k = 0 is the zero subspace).
#[derive(Clone, Debug, PartialEq)]
pub struct Subspace {
    basis: DMatrix<f64>,
}

/// Thin SVD m = L diag(σ) Rᵀ by one-sided (Hestenes) Jacobi rotations: returns
/// (L: rows × k, σ: k values in decreasing order, R: cols × k) with k = min(rows, cols).
/// Columns of L (resp. R for a wide matrix) that belong to σ = 0 are zero vectors.
pub fn subspace_thin_svd(m: &DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>, DMatrix<f64>) {
    if m.nrows() >= m.ncols() {
        jacobi_tall(m)
    } else {
        let (l, s, r) = jacobi_tall(&m.transpose());
        (r, s, l)
    }
}

/// One-sided Jacobi on a tall matrix (rows ≥ cols): W = A V with orthogonal columns.
fn jacobi_tall(a: &DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>, DMatrix<f64>) {
    let (rows, n) = a.shape();
    let mut w = a.clone();
    let mut v = DMatrix::<f64>::identity(n, n);
    for _sweep in 0..80 {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for i in 0..rows {
                    let (x, y) = (w[(i, p)], w[(i, q)]);
                    alpha += x * x;
                    beta += y * y;
                    gamma += x * y;
                }
                if gamma == 0.0 || gamma.abs() <= 1e-15 * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for i in 0..rows {
                    let (x, y) = (w[(i, p)], w[(i, q)]);
                    w[(i, p)] = c * x - s * y;
                    w[(i, q)] = s * x + c * y;
                }
                for i in 0..n {
                    let (x, y) = (v[(i, p)], v[(i, q)]);
                    v[(i, p)] = c * x - s * y;
                    v[(i, q)] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let norms: Vec<f64> = (0..n).map(|j| w.column(j).norm()).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
    let mut l = DMatrix::zeros(rows, n);
    let mut r = DMatrix::zeros(n, n);
    let mut sigma = Vec::with_capacity(n);
    for (c, &j) in order.iter().enumerate() {
        let s = norms[j];
        sigma.push(s);
        if s > 0.0 {
            l.set_column(c, &(w.column(j) / s));
        }
        r.set_column(c, &v.column(j));
    }
    (l, sigma, r)
}

/// Numerical rank of `m`: the number of singular values σ > `rel_tol` · σ_max.
pub fn subspace_numerical_rank(m: &DMatrix<f64>, rel_tol: f64) -> usize {
    subspace_orthonormal_basis(m, rel_tol).ncols()
}

/// An orthonormal basis of the column span im(`m`) (left singular vectors of the singular
/// values σ > `rel_tol` · σ_max). Returns an `m.nrows()` × r matrix, r = numerical rank.
fn subspace_orthonormal_basis(m: &DMatrix<f64>, rel_tol: f64) -> DMatrix<f64> {
    let n = m.nrows();
    if m.ncols() == 0 || n == 0 {
        return DMatrix::zeros(n, 0);
    }
    let (l, sigma, _) = subspace_thin_svd(m);
    let sigma_max = sigma.first().cloned().unwrap_or(0.0);
    if sigma_max.is_nan() || sigma_max <= 0.0 {
        return DMatrix::zeros(n, 0);
    }
    let r = sigma.iter().filter(|&&s| s > rel_tol * sigma_max).count();
    l.columns(0, r).into_owned()
}

/// Orthonormal basis of the orthogonal complement of im(U) for U with orthonormal columns:
/// the last n − k columns of the orthogonal factor Q of the Householder QR of [U  Iₙ]
/// (the first k columns of Q span im U because U has full column rank; Householder Q is
/// orthogonal to machine precision).
fn complement_of_orthonormal(u: &DMatrix<f64>) -> DMatrix<f64> {
    let n = u.nrows();
    let k = u.ncols().min(n);
    if k == n {
        return DMatrix::zeros(n, 0);
    }
    let mut m = DMatrix::zeros(n, k + n);
    m.columns_mut(0, k).copy_from(&u.columns(0, k));
    m.columns_mut(k, n).fill_with_identity();
    let q = m.qr().q(); // n × n
    q.columns(k, n - k).into_owned()
}

impl Subspace {
    /// The zero subspace of ℝⁿ.
    pub fn zero(ambient_dim: usize) -> Self {
        Self {
            basis: DMatrix::zeros(ambient_dim, 0),
        }
    }

    /// The whole space ℝⁿ.
    pub fn full(ambient_dim: usize) -> Self {
        Self {
            basis: DMatrix::identity(ambient_dim, ambient_dim),
        }
    }

    /// The column span im(`m`), with the relative rank tolerance `rel_tol`.
    pub fn span(m: &DMatrix<f64>, rel_tol: f64) -> Self {
        Self {
            basis: subspace_orthonormal_basis(m, rel_tol),
        }
    }

    /// The column span of `m`, assumed to have full column rank: an orthonormal basis with
    /// `m.ncols()` columns (the leading left singular vectors) whatever the conditioning of
    /// `m`; only exactly zero singular values are dropped (= [`Subspace::span`] with
    /// `rel_tol` = 0).
    pub fn span_full_rank(m: &DMatrix<f64>) -> Self {
        Self::span(m, 0.0)
    }

    /// The kernel ker(`m`) ⊂ ℝ^{ncols}: the orthogonal complement of im(`mᵀ`) (rank decided
    /// with `rel_tol`).
    pub fn kernel(m: &DMatrix<f64>, rel_tol: f64) -> Self {
        Self::span(&m.transpose(), rel_tol).orthogonal_complement()
    }

    /// Orthonormal basis (n × dim).
    pub fn basis(&self) -> &DMatrix<f64> {
        &self.basis
    }

    /// Dimension of the subspace.
    pub fn dim(&self) -> usize {
        self.basis.ncols()
    }

    /// Dimension n of the ambient space ℝⁿ.
    pub fn ambient_dim(&self) -> usize {
        self.basis.nrows()
    }

    /// The orthogonal projector UUᵀ onto the subspace (n × n).
    pub fn projector(&self) -> DMatrix<f64> {
        &self.basis * self.basis.transpose()
    }

    /// The orthogonal complement in ℝⁿ.
    pub fn orthogonal_complement(&self) -> Self {
        Self {
            basis: complement_of_orthonormal(&self.basis),
        }
    }

    fn check_ambient(&self, other: &Self) -> Result<(), GraspError> {
        if self.ambient_dim() != other.ambient_dim() {
            return Err(GraspError::AmbientMismatch {
                left: self.ambient_dim(),
                right: other.ambient_dim(),
            });
        }
        Ok(())
    }

    /// Euclidean distance of `v` from the subspace, ‖(I − UUᵀ)v‖.
    pub fn distance(&self, v: &DVector<f64>) -> Result<f64, GraspError> {
        if v.len() != self.ambient_dim() {
            return Err(GraspError::AmbientMismatch {
                left: self.ambient_dim(),
                right: v.len(),
            });
        }
        let c = self.basis.transpose() * v;
        Ok((v - &self.basis * c).norm())
    }

    /// The image M·S of the subspace under the linear map `m` (columns of M·U, rank decided
    /// with `rel_tol` relative to the largest singular value of M·U).
    pub fn image(&self, m: &DMatrix<f64>, rel_tol: f64) -> Result<Self, GraspError> {
        if m.ncols() != self.ambient_dim() {
            return Err(GraspError::AmbientMismatch {
                left: self.ambient_dim(),
                right: m.ncols(),
            });
        }
        Ok(Self::span(&(m * &self.basis), rel_tol))
    }

    /// The sum S + T = im [U V].
    pub fn sum(&self, other: &Self, rel_tol: f64) -> Result<Self, GraspError> {
        self.check_ambient(other)?;
        let mut m = DMatrix::zeros(self.ambient_dim(), self.dim() + other.dim());
        m.columns_mut(0, self.dim()).copy_from(&self.basis);
        m.columns_mut(self.dim(), other.dim())
            .copy_from(&other.basis);
        Ok(Self::span(&m, rel_tol))
    }

    /// The intersection S ∩ T: the directions V·y of T whose sine of angle to S is
    /// ≤ `angle_tol` (right singular vectors of (I − UUᵀ)V with singular value ≤ `angle_tol`).
    pub fn intersection(&self, other: &Self, angle_tol: f64) -> Result<Self, GraspError> {
        self.check_ambient(other)?;
        let n = self.ambient_dim();
        if self.dim() == 0 || other.dim() == 0 {
            return Ok(Self::zero(n));
        }
        let (u, v) = (&self.basis, &other.basis);
        let mut p = v - u * (u.transpose() * v);
        p -= u * (u.transpose() * &p); // second Gram–Schmidt pass
        // Thin SVD of an n × q matrix with n ≥ q (V has orthonormal columns): R is q × q.
        let (_, sigma, r) = subspace_thin_svd(&p);
        let mut cols = Vec::new();
        for (i, &s) in sigma.iter().enumerate() {
            if s <= angle_tol {
                cols.push(r.column(i).into_owned());
            }
        }
        if cols.is_empty() {
            return Ok(Self::zero(n));
        }
        let y = DMatrix::from_columns(&cols);
        // V·y already has orthonormal columns; re-orthonormalise against round-off.
        Ok(Self::span(&(v * y), 0.5))
    }

    /// Principal angles θ₁ ≤ … ≤ θ_k (radians), k = min(dim S, dim T), between S and T.
    /// Small angles come from the sines, large ones from the cosines (module documentation).
    pub fn principal_angles(&self, other: &Self) -> Result<Vec<f64>, GraspError> {
        self.check_ambient(other)?;
        // Let U span the larger subspace, so that every direction of V has a partner.
        let (u, v) = if self.dim() >= other.dim() {
            (&self.basis, &other.basis)
        } else {
            (&other.basis, &self.basis)
        };
        let k = v.ncols();
        if k == 0 {
            return Ok(Vec::new());
        }
        let mut cosines = subspace_thin_svd(&(u.transpose() * v)).1;
        cosines.sort_by(|a, b| b.total_cmp(a)); // decreasing cosine = increasing angle
        let mut p = v - u * (u.transpose() * v);
        p -= u * (u.transpose() * &p);
        let mut sines = subspace_thin_svd(&p).1;
        sines.sort_by(|a, b| a.total_cmp(b)); // increasing sine = increasing angle
        let mut angles = Vec::with_capacity(k);
        for i in 0..k {
            let s = sines.get(i).cloned().unwrap_or(0.0).clamp(0.0, 1.0);
            let c = cosines.get(i).cloned().unwrap_or(0.0).clamp(0.0, 1.0);
            angles.push(if s * s <= 0.5 { s.asin() } else { c.acos() });
        }
        angles.sort_by(|a, b| a.total_cmp(b));
        Ok(angles)
    }

    /// Largest principal angle between S and T (0 if either is the zero subspace).
    pub fn largest_principal_angle(&self, other: &Self) -> Result<f64, GraspError> {
        Ok(self.principal_angles(other)?.last().cloned().unwrap_or(0.0))
    }

    /// Whether T ⊆ S: every direction of T has sine of angle to S ≤ `angle_tol`, i.e.
    /// ‖(I − UUᵀ)V‖₂ ≤ `angle_tol`.
    pub fn contains(&self, other: &Self, angle_tol: f64) -> Result<bool, GraspError> {
        Ok(self.containment_gap(other)? <= angle_tol)
    }

    /// ‖(I − UUᵀ)V‖₂ for S = im U, T = im V: the sine of the largest angle between a
    /// direction of T and the subspace S (0 iff T ⊆ S; 0 if T = 0).
    pub fn containment_gap(&self, other: &Self) -> Result<f64, GraspError> {
        self.check_ambient(other)?;
        if other.dim() == 0 {
            return Ok(0.0);
        }
        let (u, v) = (&self.basis, &other.basis);
        let p = v - u * (u.transpose() * v);
        Ok(subspace_thin_svd(&p).1.first().cloned().unwrap_or(0.0))
    }

    /// Equality test: same dimension and largest principal angle ≤ `angle_tol`.
    pub fn approx_eq(&self, other: &Self, angle_tol: f64) -> Result<bool, GraspError> {
        self.check_ambient(other)?;
        Ok(self.dim() == other.dim() && self.largest_principal_angle(other)? <= angle_tol)
    }

    /// The minimal A-invariant subspace containing im B, `min 𝓘(A, im B)` =
    /// im [B, AB, A²B, …, Aⁿ⁻¹B] (Mercorelli, Proposition 1; Basile–Marro).
    ///
    /// Computed by a block Arnoldi iteration with deflation: start from an orthonormal basis of
    /// im B (rank tolerance `tol` relative to σ_max(B)); repeatedly multiply the newest block
    /// by A, orthogonalise against all directions found so far (two Gram–Schmidt passes) and
    /// keep the new directions whose singular value exceeds `tol · ‖A‖_F`; stop when no new
    /// direction appears. The result is A-invariant up to that tolerance.
    pub fn min_invariant(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) -> Result<Self, GraspError> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(GraspError::Dimension {
                input: "A (min-invariant subspace)",
                expected_rows: n,
                expected_cols: n,
                rows: a.nrows(),
                cols: a.ncols(),
            });
        }
        if b.nrows() != n {
            return Err(GraspError::Dimension {
                input: "B (min-invariant subspace)",
                expected_rows: n,
                expected_cols: b.ncols(),
                rows: b.nrows(),
                cols: b.ncols(),
            });
        }
        let mut q = subspace_orthonormal_basis(b, tol);
        let mut newest = q.clone();
        let a_norm = a.norm();
        while newest.ncols() > 0 && q.ncols() < n {
            let mut z = a * &newest;
            z -= &q * (q.transpose() * &z);
            z -= &q * (q.transpose() * &z);
            let (u, sigma, _) = subspace_thin_svd(&z);
            let keep = sigma.iter().filter(|&&s| s > tol * a_norm).count();
            if keep == 0 {
                break;
            }
            newest = u.columns(0, keep).into_owned();
            // Guard against round-off drift: re-orthogonalise the new block against q.
            newest -= &q * (q.transpose() * &newest);
            newest = subspace_orthonormal_basis(&newest, 0.5);
            if newest.ncols() == 0 {
                break;
            }
            let mut grown = DMatrix::zeros(n, q.ncols() + newest.ncols());
            grown.columns_mut(0, q.ncols()).copy_from(&q);
            grown
                .columns_mut(q.ncols(), newest.ncols())
                .copy_from(&newest);
            q = grown;
        }
        Ok(Self { basis: q })
    }
}
