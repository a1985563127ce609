//! The internal component of a set of grip wrenches, under two documented metrics.
//!
//! "Internal force" means different things in different papers:
//!
//! * **Euclidean (minimum-norm) definition** — [`InternalMetric::Euclidean`]: the internal part
//!   of stacked grip wrenches F is its orthogonal projection onto ker G,
//!   `F_int = (I − G⁺G) F`, and `F − F_int = G⁺(G F)` is the minimum-norm set of grip wrenches
//!   with the same resultant. The metric is the plain Euclidean norm of the stacked
//!   [f (N); m (N·m)] vectors, so it depends on the length unit (N and N·m are mixed).
//! * **Stiffness-weighted definition** (Mercorelli, Theorem 1 and eq. 15–16) —
//!   [`InternalMetric::StiffnessWeighted`]: `F_int = (I − K Gᵀ (G K Gᵀ)⁻¹ G) F` for the grasp
//!   stiffness K (symmetric positive definite, n × n). This is the *oblique* projector onto
//!   ker G along im(K Gᵀ): it is idempotent, annihilates K Gᵀ y, and is orthogonal in the
//!   compliance metric ⟨x, y⟩ = xᵀ K⁻¹ y (K⁻¹P is symmetric), i.e. `F − F_int` is the set of
//!   grip wrenches with the same resultant and the least elastic energy ½ FᵀK⁻¹F. Its
//!   `metric_norm` is √(F_intᵀ K⁻¹ F_int) (√(2·energy), √J when K is in N/m and N·m/rad).
//!   For K = c·I both definitions coincide.
//! * **Choi–Lee's zero-internal-force split** (section 3, eq. 10): h_i = α_i F_res with α_i ≥ 0
//!   (every robot's wrench at the reference point is a non-negative multiple of the resultant;
//!   nothing cancels). That is a third notion. A Choi–Lee solution F_i = R_i⁻¹ α_i F_res has
//!   **in general a non-zero internal part under both projectors above**: with all offsets
//!   r_i = 0 the Euclidean part is ((α_i − 1/l) F_res)_i, zero only for the equal split; with
//!   offsets it is zero iff there is a y with α_i F_res = R_i R_iᵀ y for every i. The
//!   stiffness-weighted part is zero iff F ∈ im(K Gᵀ); for the (α-dependent) block stiffness
//!   K_i = α_i R_i⁻¹ R_i⁻ᵀ it vanishes for every Choi–Lee split with α_i > 0. The report below
//!   gives all three measures; tests/internal_forces.rs checks each statement.
//!
//! All wrenches are in the world frame, force first, at the grip points (see the `grasp` module).
//!
//! The per-step path is [`InternalForceProjector::project_into`]: the projector is built once
//! from G (and K) and stores G (6 × n) and Z (n × 6, Z = G⁺ or K Gᵀ (G K Gᵀ)⁻¹), so that
//! P F = F − Z (G F) costs about 24 n flops (12 n for y = G F, 12 n for Z y) and allocates
//! nothing.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn, Vector3, Vector6};

use crate::error::GraspError;
use crate::grasp::{
    GraspContactModel, GraspMatrix, check_spd, check_stacked, grasp_apply, weighted_right_inverse,
};
use crate::resultant_split::split_along_resultant;
use crate::transfer::grip_to_reference;

/// Which definition of "internal" a projector implements (module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InternalMetric {
    /// I − G⁺G, orthogonal in the Euclidean metric.
    Euclidean,
    /// I − K Gᵀ (G K Gᵀ)⁻¹ G (Mercorelli eq. 16 without the trailing K J), orthogonal in the
    /// K⁻¹ metric.
    StiffnessWeighted,
}

/// A projector onto ker G, built once, applied many times without allocating.
#[derive(Clone, Debug)]
pub struct InternalForceProjector {
    metric: InternalMetric,
    wrench_dim: usize,
    g: DMatrix<f64>,
    z: DMatrix<f64>,
    k_chol: Option<Cholesky<f64, Dyn>>,
}

impl InternalForceProjector {
    /// The Euclidean projector I − G⁺G onto ker G (G⁺ truncated at the grasp's rank tolerance).
    pub fn euclidean(grasp: &GraspMatrix) -> Self {
        Self {
            metric: InternalMetric::Euclidean,
            wrench_dim: grasp.wrench_dim(),
            g: grasp.matrix().clone(),
            z: grasp.pseudo_inverse_matrix().clone(),
            k_chol: None,
        }
    }

    /// The stiffness-weighted projector I − K Gᵀ (G K Gᵀ)⁻¹ G (Mercorelli eq. 15–16).
    ///
    /// `k` is the grasp stiffness (n × n, symmetric positive definite; block-diagonal per
    /// contact in Mercorelli, but any SPD matrix is accepted). Errors: wrong shape, non-finite,
    /// not symmetric, not positive definite (naming the first contact whose diagonal block
    /// fails), or an indeterminate grasp (G K Gᵀ singular).
    pub fn stiffness_weighted(grasp: &GraspMatrix, k: &DMatrix<f64>) -> Result<Self, GraspError> {
        let n = grasp.num_columns();
        check_spd("stiffness K", k, n, Some(grasp.wrench_dim()))?;
        if grasp.indeterminate() {
            return Err(GraspError::IndeterminateGrasp {
                rank: grasp.rank(),
                rows: 6,
            });
        }
        let g = grasp.matrix();
        let z = weighted_right_inverse(g, k).ok_or(GraspError::IndeterminateGrasp {
            rank: grasp.rank(),
            rows: 6,
        })?;
        Ok(Self {
            metric: InternalMetric::StiffnessWeighted,
            wrench_dim: grasp.wrench_dim(),
            g: g.clone(),
            z,
            k_chol: Some(
                k.clone()
                    .cholesky()
                    .ok_or(GraspError::NotPositiveDefinite {
                        input: "stiffness K",
                        contact: None,
                    })?,
            ),
        })
    }

    /// The definition this projector implements.
    pub fn metric(&self) -> InternalMetric {
        self.metric
    }

    /// Dimension n of the stacked grip-wrench vector.
    pub fn dim(&self) -> usize {
        self.g.ncols()
    }

    /// The projector as an explicit n × n matrix P = I − Z G (allocates; for analysis/tests).
    pub fn matrix(&self) -> DMatrix<f64> {
        let n = self.dim();
        DMatrix::identity(n, n) - &self.z * &self.g
    }

    /// out = P x for stacked grip wrenches x (length n, world frame, force first per contact).
    /// Allocates nothing. Errors on a wrong length or a non-finite entry of `x`.
    pub fn project_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), GraspError> {
        let n = self.dim();
        check_stacked("stacked grip wrenches", x, n)?;
        if out.len() != n {
            return Err(GraspError::Dimension {
                input: "output buffer",
                expected_rows: n,
                expected_cols: 1,
                rows: out.len(),
                cols: 1,
            });
        }
        let y = grasp_apply(&self.g, x.iter().copied());
        for (i, o) in out.iter_mut().enumerate() {
            let mut s = x[i];
            for (r, &yr) in y.iter().enumerate() {
                s -= self.z[(i, r)] * yr;
            }
            *o = s;
        }
        Ok(())
    }

    /// Rigid-grasp convenience: out_i = (P F)_i for per-robot grip wrenches F_i. Allocates
    /// nothing. Errors if the grasp is not rigid, on a count mismatch or non-finite entries.
    pub fn project_grip_wrenches_into(
        &self,
        wrenches: &[Vector6<f64>],
        out: &mut [Vector6<f64>],
    ) -> Result<(), GraspError> {
        if self.wrench_dim != GraspContactModel::Rigid.wrench_dim() {
            return Err(GraspError::Dimension {
                input: "grip wrenches (projector is for point contacts, 3 per contact)",
                expected_rows: self.wrench_dim,
                expected_cols: self.dim() / self.wrench_dim,
                rows: 6,
                cols: wrenches.len(),
            });
        }
        let l = self.dim() / 6;
        if wrenches.len() != l {
            return Err(GraspError::ContactCount {
                input: "grip wrenches",
                expected: l,
                found: wrenches.len(),
            });
        }
        if out.len() != l {
            return Err(GraspError::ContactCount {
                input: "output buffer",
                expected: l,
                found: out.len(),
            });
        }
        for (i, w) in wrenches.iter().enumerate() {
            for (j, &v) in w.iter().enumerate() {
                if !v.is_finite() {
                    return Err(GraspError::NonFinite {
                        input: "grip wrenches",
                        row: 6 * i + j,
                        col: 0,
                        value: v,
                    });
                }
            }
        }
        let y = grasp_apply(&self.g, wrenches.iter().flat_map(|w| w.iter().copied()));
        for (i, (o, w)) in out.iter_mut().zip(wrenches).enumerate() {
            for j in 0..6 {
                let row = 6 * i + j;
                let mut s = w[j];
                for (r, &yr) in y.iter().enumerate() {
                    s -= self.z[(row, r)] * yr;
                }
                o[j] = s;
            }
        }
        Ok(())
    }

    /// P x as a new vector (allocates).
    pub fn project(&self, x: &[f64]) -> Result<DVector<f64>, GraspError> {
        let mut out = DVector::zeros(self.dim());
        self.project_into(x, out.as_mut_slice())?;
        Ok(out)
    }

    /// The norm in which this projector is orthogonal: ‖x‖₂ (Euclidean) or √(xᵀK⁻¹x)
    /// (stiffness-weighted). Allocates.
    pub fn metric_norm(&self, x: &[f64]) -> Result<f64, GraspError> {
        check_stacked("stacked grip wrenches", x, self.dim())?;
        let v = DVector::from_column_slice(x);
        Ok(match &self.k_chol {
            None => v.norm(),
            Some(c) => v.dot(&c.solve(&v)).max(0.0).sqrt(),
        })
    }
}

/// The internal component of a set of grip wrenches under one definition.
#[derive(Clone, Debug, PartialEq)]
pub struct InternalComponent {
    /// Which definition.
    pub metric: InternalMetric,
    /// Internal grip wrench of each robot (world frame, at its grip point, [N; N·m]).
    pub per_contact: Vec<Vector6<f64>>,
    /// Euclidean norm of the stacked internal part.
    pub norm: f64,
    /// Norm in which the projector is orthogonal (Euclidean: = `norm`; stiffness-weighted:
    /// √(F_intᵀ K⁻¹ F_int)).
    pub metric_norm: f64,
}

/// Internal-force diagnostics of a set of rigid-grasp grip wrenches (e.g. a Choi–Lee
/// solution F_i = R_i⁻¹ α_i F).
#[derive(Clone, Debug, PartialEq)]
pub struct InternalForceReport {
    /// Resultant at the reference point, G F = Σ R_i F_i (world frame, [N; N·m]).
    pub resultant: Vector6<f64>,
    /// Euclidean definition, (I − G⁺G) F.
    pub euclidean: InternalComponent,
    /// Stiffness-weighted definition (I − KGᵀ(GKGᵀ)⁻¹G) F, when a stiffness K was given.
    pub stiffness_weighted: Option<InternalComponent>,
    /// Choi–Lee's notion (eq. 10–11): the largest internal wrench max_i ‖e_i‖ of the split of
    /// h_i = R_i F_i along the resultant G F ([`split_along_resultant`]): the distance of h_i from
    /// the non-negative multiples of G F (‖h_i‖ when G F = 0). Zero iff every h_i is a
    /// non-negative multiple of the resultant. Euclidean norm of [N; N·m].
    pub choi_lee_residual: f64,
}

/// Internal components of rigid-grasp grip wrenches `grip_wrenches` (one per robot, world
/// frame, force first, at the grip points offset by `offsets` from the reference point) under
/// the Euclidean definition, under the stiffness-weighted definition if `stiffness`
/// (6l × 6l SPD) is given, and Choi–Lee's parallelism residual. Builds G and the projectors
/// (allocates); for per-step use build an [`InternalForceProjector`] once instead.
pub fn internal_force_report(
    offsets: &[Vector3<f64>],
    grip_wrenches: &[Vector6<f64>],
    stiffness: Option<&DMatrix<f64>>,
) -> Result<InternalForceReport, GraspError> {
    let grasp = GraspMatrix::rigid(offsets)?;
    if grip_wrenches.len() != offsets.len() {
        return Err(GraspError::ContactCount {
            input: "grip wrenches",
            expected: offsets.len(),
            found: grip_wrenches.len(),
        });
    }
    let stacked: Vec<f64> = grip_wrenches
        .iter()
        .flat_map(|w| w.iter().cloned())
        .collect();
    let resultant = grasp.resultant(&stacked)?;
    let component = |p: &InternalForceProjector| -> Result<InternalComponent, GraspError> {
        let v = p.project(&stacked)?;
        let per_contact = (0..offsets.len())
            .map(|i| Vector6::from_iterator(v.rows(6 * i, 6).iter().cloned()))
            .collect();
        Ok(InternalComponent {
            metric: p.metric(),
            per_contact,
            norm: v.norm(),
            metric_norm: p.metric_norm(v.as_slice())?,
        })
    };
    let euclidean = component(&InternalForceProjector::euclidean(&grasp))?;
    let stiffness_weighted = match stiffness {
        Some(k) => Some(component(&InternalForceProjector::stiffness_weighted(
            &grasp, k,
        )?)?),
        None => None,
    };
    let h: Vec<Vector6<f64>> = offsets
        .iter()
        .zip(grip_wrenches)
        .map(|(r, f)| grip_to_reference(r, f))
        .collect();
    let choi_lee_residual = split_along_resultant(&h, &resultant).largest_internal;
    Ok(InternalForceReport {
        resultant,
        euclidean,
        stiffness_weighted,
        choi_lee_residual,
    })
}
