//! Differential kinematics for trajectories: joint velocities and accelerations that make a
//! frame follow a given twist and acceleration.
//!
//! With the frame's world-aligned Jacobian `J` (6 × n, linear rows first, at the frame origin):
//! - velocity: `J q̇ = v`, so `q̇ = J⁻¹ v` for a 6-DoF arm and, for a redundant arm (n > 6), the
//!   weighted minimum-norm solution `q̇ = W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹ v` (minimises `q̇ᵀ W q̇`; Whitney
//!   1969, Nakamura 1991 §4.3) with `W = diag(weights)`;
//! - acceleration: differentiating, `J q̈ + J̇ q̇ = a`, so `q̈ = J⁻¹ (a − J̇ q̇)` (or the same
//!   weighted pseudo-inverse), `a` the frame's classical acceleration and `J̇ q̇` the drift of
//!   `drift.rs`.
//!
//! Before solving, the singularity check computes `σ_min(J)` (the smallest of its six singular
//! values) and returns [`DiffKinError::Singular`] when it is below the threshold.
//!
//! These functions allocate a few small matrices per call (an SVD of J); they are not meant
//! for inner loops of the dynamics.

use crate::data::{Data, DimensionError, check_dims, check_frame};
use crate::drift::frame_jdot_qd;
use crate::jacobian::{ReferenceFrame, frame_jacobian, jacobian_gram};
use crate::model::{FrameId, Model};
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
use thiserror::Error;

/// Why differential kinematics failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DiffKinError {
    /// `σ_min(J)` is under the threshold: the frame cannot move in some direction.
    #[error(
        "Jacobian of frame `{frame}` is singular: smallest singular value {sigma_min:e} < \
         threshold {threshold:e}"
    )]
    Singular {
        /// Frame name.
        frame: String,
        /// The smallest singular value of the 6 × n Jacobian (0 when fewer than 6 joints move
        /// the frame).
        sigma_min: f64,
        /// The threshold it was compared with.
        threshold: f64,
    },
    /// A joint weight is not positive and finite.
    #[error("weight {index} of the weighted pseudo-inverse is {value}, must be > 0 and finite")]
    InvalidWeight {
        /// Joint index.
        index: usize,
        /// The weight given.
        value: f64,
    },
    /// Wrong input size or frame index.
    #[error(transparent)]
    Dimension(#[from] DimensionError),
}

/// Smallest singular value of a 6 × n Jacobian (0 if n < 6: it cannot have full row rank),
/// as `sqrt(λ_min(J Jᵀ))` from the symmetric eigen-decomposition of the 6 × 6 Gram matrix.
/// (nalgebra 0.35's SVD can be inaccurate on nearly rank-deficient input — dimforge/nalgebra
/// #1172 — which is exactly where a singularity check matters; the symmetric eigen-solver is
/// backward stable, so σ_min carries an absolute error of about `ε σ_max² / σ_min`, far below
/// any useful singularity threshold.)
pub fn smallest_singular_value(jacobian: &DMatrix<f64>) -> f64 {
    if jacobian.ncols() < jacobian.nrows() || jacobian.nrows() != 6 {
        return 0.0;
    }
    let lambda = jacobian_gram(jacobian, None).symmetric_eigenvalues().min();
    lambda.max(0.0).sqrt()
}

/// Joint velocities `q̇` (rad/s, m/s) that give frame `frame` the twist `twist = [v; ω]`
/// (m/s, rad/s; world axes, `v` the velocity of the frame origin) at configuration `q`:
/// `q̇ = J⁻¹ v` (6 DoF) or `W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹ v` with `W = diag(weights)` (all ones when
/// `None`) for redundant arms. Fails with [`DiffKinError::Singular`] when
/// `σ_min(J) < singular_threshold`.
pub fn joint_velocity_from_twist(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    twist: &Vector6<f64>,
    weights: Option<&[f64]>,
    singular_threshold: f64,
) -> Result<DVector<f64>, DiffKinError> {
    check_dims(model, data, &[("q", q.len())])?;
    check_frame(model, frame)?;
    if let Some(w) = weights {
        check_dims(model, data, &[("weights", w.len())])?;
    }
    frame_jacobian(
        model,
        data,
        q,
        frame,
        None,
        ReferenceFrame::LocalWorldAligned,
    )?;
    solve(
        model,
        &data.jacobian,
        frame,
        twist,
        weights,
        singular_threshold,
    )
}

/// Joint accelerations `q̈` (rad/s², m/s²) that give frame `frame` the classical acceleration
/// `acceleration = [a; α]` (m/s², rad/s²; world axes, `a` the acceleration of the frame
/// origin) at `(q, q̇)`: `q̈ = J⁻¹ (acceleration − J̇ q̇)` (6 DoF) or the weighted pseudo-inverse
/// as in [`joint_velocity_from_twist`] (its minimum-`q̈ᵀ W q̈` solution, no null-space term).
#[allow(clippy::too_many_arguments)]
pub fn joint_acceleration_from_frame_acceleration(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame: FrameId,
    acceleration: &Vector6<f64>,
    weights: Option<&[f64]>,
    singular_threshold: f64,
) -> Result<DVector<f64>, DiffKinError> {
    check_dims(model, data, &[("q", q.len()), ("qd", qd.len())])?;
    check_frame(model, frame)?;
    if let Some(w) = weights {
        check_dims(model, data, &[("weights", w.len())])?;
    }
    let drift = frame_jdot_qd(model, data, q, qd, frame)?;
    frame_jacobian(
        model,
        data,
        q,
        frame,
        None,
        ReferenceFrame::LocalWorldAligned,
    )?;
    solve(
        model,
        &data.jacobian,
        frame,
        &(acceleration - drift),
        weights,
        singular_threshold,
    )
}

/// Solve `J x = b` by `W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹ b` after the singularity check.
fn solve(
    model: &Model,
    j: &DMatrix<f64>,
    frame: FrameId,
    b: &Vector6<f64>,
    weights: Option<&[f64]>,
    threshold: f64,
) -> Result<DVector<f64>, DiffKinError> {
    let n = j.ncols();
    let mut inv_w = DVector::from_element(n, 1.0);
    if let Some(w) = weights {
        for (index, &value) in w.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(DiffKinError::InvalidWeight { index, value });
            }
            inv_w[index] = 1.0 / value;
        }
    }
    let sigma_min = smallest_singular_value(j);
    // A NaN Jacobian (NaN input) is rejected too.
    if sigma_min.is_nan() || sigma_min < threshold {
        return Err(DiffKinError::Singular {
            frame: model.frames[frame].name.clone(),
            sigma_min,
            threshold,
        });
    }
    if n == 6 {
        // Square and non-singular: the weights do not matter.
        let jm = Matrix6::from_iterator(j.iter().copied());
        if let Some(x) = jm.lu().solve(b) {
            return Ok(DVector::from_column_slice(x.as_slice()));
        }
    }
    let y = jacobian_gram(j, Some(inv_w.as_slice()))
        .cholesky()
        .map(|ch| ch.solve(b))
        .ok_or_else(|| DiffKinError::Singular {
            frame: model.frames[frame].name.clone(),
            sigma_min,
            threshold,
        })?;
    Ok(DVector::from_fn(n, |c, _| {
        inv_w[c] * j.fixed_view::<6, 1>(0, c).dot(&y)
    }))
}
