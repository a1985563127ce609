//! Inverse kinematics of one frame by damped least squares (Levenberg–Marquardt; Wampler 1986,
//! Nakamura & Hanafusa 1986; see Buss, "Introduction to inverse kinematics with Jacobian
//! transpose, pseudoinverse and damped least squares methods", 2004, eq. 11).
//!
//! With the frame's world-aligned Jacobian `J` (6 × n, see `jacobian.rs`) and the pose error
//! `e = [p* − p; log3(R* Rᵀ)]` (m, rad; world axes: the translation still to go and the rotation
//! vector that takes the current orientation onto the target) and its Jacobian
//! `J_e = [J_v; J_r⁻¹(e_R) J_ω]` (see `current_error`), each iteration tries
//! `Δq = J_eᵀ (J_e J_eᵀ + λ² 1)⁻¹ e` (scaled down to `max_step` in ∞-norm) and clamps `q + Δq` into
//! the joint limits. It stops when `|e| ≤ tolerance`. It is a local method: from far away, or
//! through singular configurations, it may stop at a stationary point (`J_eᵀ e = 0`, `e ≠ 0`)
//! and report [`IkError::NotConverged`].

use crate::data::{Data, DimensionError, check_dims, check_frame};
use crate::jacobian::{ReferenceFrame, frame_jacobian, jacobian_gram};
use crate::kinematics::frame_placement;
use crate::model::{FrameId, Model};
use crate::placement::Placement;
use crate::so3::{log3, skew};
use nalgebra::{DVector, Matrix3, Matrix6, Vector3, Vector6};
use thiserror::Error;

/// Settings of [`inverse_kinematics`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    /// Iteration cap.
    pub max_iterations: usize,
    /// Convergence threshold on the pose error norm `|[Δp (m); Δθ (rad)]|`.
    pub tolerance: f64,
    /// Damping `λ` of the least-squares step (units of the error: larger is more robust near
    /// singularities, slower near the solution). Must be ≥ 0.
    pub damping: f64,
    /// Largest joint step per iteration (rad or m, ∞-norm); the step is scaled down to it.
    pub max_step: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            max_iterations: 500,
            tolerance: 1e-10,
            damping: 1e-3,
            max_step: 0.5,
        }
    }
}

/// Why inverse kinematics failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum IkError {
    /// The iteration cap was reached (the target may be out of reach or outside the limits).
    #[error(
        "inverse kinematics of frame `{frame}` did not converge in {iterations} iterations \
         (pose error {residual:e})"
    )]
    NotConverged {
        /// Frame name.
        frame: String,
        /// Iterations done.
        iterations: usize,
        /// Final error norm `|[Δp; Δθ]|`.
        residual: f64,
    },
    /// Wrong input size or frame index.
    #[error(transparent)]
    Dimension(#[from] DimensionError),
    /// A setting is not usable (negative damping, non-positive step, NaN, …).
    #[error("invalid IK setting: {0}")]
    InvalidSettings(&'static str),
}

/// The world-aligned pose error `[p* − p; log3(R* Rᵀ)]` of a placement `x` w.r.t. a target.
pub fn pose_error(target: &Placement, x: &Placement) -> Vector6<f64> {
    let dp = target.translation - x.translation;
    let dr = log3(&(target.rotation * x.rotation.transpose()));
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// Joint positions putting frame `frame` at the world placement `target`, starting from `q0`
/// and staying within the joint position limits (each iterate is clamped into them).
///
/// Returns the joint vector (it and one step buffer are allocated once; the iterations
/// allocate nothing) or
/// [`IkError::NotConverged`] with the last residual. `data` is used as workspace.
pub fn inverse_kinematics(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    target: &Placement,
    q0: &[f64],
    settings: &IkSettings,
) -> Result<DVector<f64>, IkError> {
    check_dims(model, data, &[("q0", q0.len())])?;
    check_frame(model, frame)?;
    if !settings.damping.is_finite() || settings.damping < 0.0 {
        return Err(IkError::InvalidSettings("damping must be finite and ≥ 0"));
    }
    if settings.max_step.is_nan() || settings.max_step <= 0.0 {
        return Err(IkError::InvalidSettings("max_step must be > 0"));
    }
    if settings.tolerance.is_nan() || settings.tolerance < 0.0 {
        return Err(IkError::InvalidSettings("tolerance must be ≥ 0"));
    }
    let n = model.nv();
    let mut q = DVector::from_column_slice(q0);
    let mut step = DVector::zeros(n);
    clamp_to_limits(model, q.as_mut_slice());
    let lambda2 = settings.damping * settings.damping;
    let mut e = current_error(model, data, q.as_slice(), frame, target)?;
    let mut residual = e.norm();
    for _ in 0..settings.max_iterations {
        if residual <= settings.tolerance {
            return Ok(q);
        }
        // Error Jacobian at q (left in data.jacobian by current_error).
        let j = &data.jacobian;
        // (J_e J_eᵀ + λ² 1) y = e, then Δq = J_eᵀ y (6×6 system: no allocation).
        let mut a = jacobian_gram(j, None);
        for d in 0..6 {
            a[(d, d)] += lambda2.max(1e-300);
        }
        let y = match a.cholesky() {
            Some(ch) => ch.solve(&e),
            // Exactly singular and undamped: regularise this step only.
            None => match (a + Matrix6::identity() * 1e-12).cholesky() {
                Some(ch) => ch.solve(&e),
                None => break,
            },
        };
        let mut step_max: f64 = 0.0;
        for c in 0..n {
            let dq = j.fixed_view::<6, 1>(0, c).dot(&y);
            step[c] = dq;
            step_max = step_max.max(dq.abs());
        }
        let scale = if step_max > settings.max_step {
            settings.max_step / step_max
        } else {
            1.0
        };
        for c in 0..n {
            q[c] += scale * step[c];
        }
        clamp_to_limits(model, q.as_mut_slice());
        e = current_error(model, data, q.as_slice(), frame, target)?;
        residual = e.norm();
    }
    if residual <= settings.tolerance {
        return Ok(q);
    }
    Err(IkError::NotConverged {
        frame: model.frames[frame].name.clone(),
        iterations: settings.max_iterations,
        residual,
    })
}

/// Pose error `e` at `q`; leaves in `data.jacobian` the Jacobian of `−e` with respect to `q`:
/// `[J_v; J_r⁻¹(e_R) J_ω]`, with `J_r⁻¹(r) = 1 + ½ [r] + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [r]²`
/// the inverse right Jacobian of SO(3) (Chirikjian, *Stochastic Models, Information Theory,
/// and Lie Groups* vol. 2, eq. 10.86), since `d/dt log3(R* Rᵀ) = −J_r⁻¹ ω` for a world angular
/// velocity `ω`. (With the plain `J_ω` the step need not be a descent direction for large
/// orientation errors.)
fn current_error(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    target: &Placement,
) -> Result<Vector6<f64>, IkError> {
    frame_jacobian(
        model,
        data,
        q,
        frame,
        None,
        ReferenceFrame::LocalWorldAligned,
    )?;
    let x = frame_placement(model, data, frame)?;
    let e = pose_error(target, &x);
    let r = Vector3::new(e[3], e[4], e[5]);
    let theta = r.norm();
    let coefficient = if theta < 1e-4 {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        let (s, c) = theta.sin_cos();
        1.0 / (theta * theta) - (1.0 + c) / (2.0 * theta * s.max(1e-12))
    };
    let k = skew(&r);
    let jr_inv = Matrix3::identity() + k * 0.5 + (k * k) * coefficient;
    for col in data.jacobian.column_iter_mut() {
        let w = Vector3::new(col[3], col[4], col[5]);
        let w2 = jr_inv * w;
        let mut col = col;
        col[3] = w2.x;
        col[4] = w2.y;
        col[5] = w2.z;
    }
    Ok(e)
}

/// Clamp each joint position into `[lower, upper]` (no-op for unbounded joints).
pub fn clamp_to_limits(model: &Model, q: &mut [f64]) {
    for (qi, j) in q.iter_mut().zip(&model.joints) {
        *qi = qi.max(j.limits.lower).min(j.limits.upper);
    }
}
