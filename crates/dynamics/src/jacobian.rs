//! Frame Jacobians (6 × n, **linear rows first, then angular**).
//!
//! Column `k` of the Jacobian of a point `p` attached to frame `f` is, for a joint `k` supporting
//! the frame (Featherstone eq. 8.10, Pinocchio's `computeFrameJacobian`):
//! - revolute/continuous, world axis `a_k` through the joint origin `o_k`:
//!   `[a_k × (p − o_k); a_k]`,
//! - prismatic: `[a_k; 0]`,
//!
//! and zero for joints not supporting the frame. With `ReferenceFrame::LocalWorldAligned` the
//! rows are in world axes (the velocity of `p` and the angular velocity, both in the world frame);
//! with `ReferenceFrame::Local` both blocks are rotated into the frame's own axes, `Rᵀ`.

use crate::data::{Data, DimensionError, check_dims, check_frame};
use crate::joint::{Axis, JointType};
use crate::kinematics::{frame_world_placement, support_chain, support_kinematics};
use crate::model::{FrameId, Model};
use nalgebra::{DMatrix, DVectorView, Matrix6, Vector3, Vector6};

/// The axes in which a frame Jacobian (or a wrench, twist, acceleration) is expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// At the frame origin (or the offset point), axes of the world frame
    /// (Pinocchio's `LOCAL_WORLD_ALIGNED`).
    LocalWorldAligned,
    /// At the frame origin (or the offset point), axes of the frame itself (Pinocchio's `LOCAL`).
    Local,
}

/// Forward kinematics of the joints supporting `frame` from `q`, then its Jacobian into
/// `data.jacobian` (6 × n, linear rows first). `point_offset` (m) is a point given in the
/// *frame's own axes* relative to the frame origin (`None`: the origin). Only the supporting
/// joints' placements in `data.world_from_joint` are updated.
pub fn frame_jacobian<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    frame: FrameId,
    point_offset: Option<Vector3<f64>>,
    reference: ReferenceFrame,
) -> Result<&'a DMatrix<f64>, DimensionError> {
    check_dims(model, data, &[("q", q.len())])?;
    check_frame(model, frame)?;
    support_kinematics(model, data, q, frame);
    fill_jacobian(model, data, frame, point_offset, reference);
    Ok(&data.jacobian)
}

/// The frame Jacobian from the joint placements of the last `forward_kinematics` (no
/// recomputation); same conventions as [`frame_jacobian`].
pub fn frame_jacobian_from_fk<'a>(
    model: &Model,
    data: &'a mut Data,
    frame: FrameId,
    point_offset: Option<Vector3<f64>>,
    reference: ReferenceFrame,
) -> Result<&'a DMatrix<f64>, DimensionError> {
    check_dims(model, data, &[])?;
    check_frame(model, frame)?;
    support_chain(model, data, frame);
    fill_jacobian(model, data, frame, point_offset, reference);
    Ok(&data.jacobian)
}

/// Fill `data.jacobian` from `data.support` and `data.world_from_joint`.
fn fill_jacobian(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    point_offset: Option<Vector3<f64>>,
    reference: ReferenceFrame,
) {
    let of = frame_world_placement(model, data, frame);
    let p = match point_offset {
        Some(o) => of.act_point(&o),
        None => of.translation,
    };
    let jac = data.jacobian.as_mut_slice();
    jac.fill(0.0);
    for &k in &data.support {
        let j = &model.joints[k];
        let x = &data.world_from_joint[k];
        let a = match j.axis {
            Axis::X => x.rotation.column(0).into_owned(),
            Axis::Y => x.rotation.column(1).into_owned(),
            Axis::Z => x.rotation.column(2).into_owned(),
            Axis::Other(v) => x.rotation * v,
        };
        let (mut lin, mut ang) = match j.joint_type {
            JointType::Prismatic => (a, Vector3::zeros()),
            _ => (a.cross(&(p - x.translation)), a),
        };
        if reference == ReferenceFrame::Local {
            lin = of.rotation.tr_mul(&lin);
            ang = of.rotation.tr_mul(&ang);
        }
        let col = &mut jac[6 * k..6 * k + 6];
        col[0] = lin.x;
        col[1] = lin.y;
        col[2] = lin.z;
        col[3] = ang.x;
        col[4] = ang.y;
        col[5] = ang.z;
    }
}

/// The Gram matrix `J W⁻¹ Jᵀ = Σ_c w⁻¹_c J_c J_cᵀ` (6 × 6, no allocation) of a 6 × n Jacobian
/// with columns `J_c`, `inv_weights` the diagonal of `W⁻¹` (`None`: all ones, `J Jᵀ`). It is the
/// matrix of the weighted pseudo-inverse `J⁺ = W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹` (Nakamura 1991 §4.3), of the
/// damped least-squares step (`J Jᵀ + λ² 1`, Buss 2004 eq. 11), of `σ_min(J)² = λ_min(J Jᵀ)`,
/// and of the least-squares wrench `(J Jᵀ) F = J b`. Summed column by column in column order,
/// so every caller gets the same bits. A matrix without 6 rows, or `inv_weights` of the wrong
/// length, gives NaN.
pub fn jacobian_gram(jacobian: &DMatrix<f64>, inv_weights: Option<&[f64]>) -> Matrix6<f64> {
    let n = jacobian.ncols();
    if jacobian.nrows() != 6 || inv_weights.is_some_and(|w| w.len() != n) {
        return Matrix6::from_element(f64::NAN);
    }
    let mut a = Matrix6::<f64>::zeros();
    for c in 0..n {
        let col = jacobian.fixed_view::<6, 1>(0, c);
        match inv_weights {
            Some(w) => a += col * col.transpose() * w[c],
            None => a += col * col.transpose(),
        }
    }
    a
}

/// The least-squares wrench of a joint torque: `F = (J Jᵀ)⁻¹ J b`, the `F` that minimises
/// `‖Jᵀ F − b‖` (exact for an invertible 6 × 6 `J`), for a 6 × n Jacobian `jacobian` and `b` of
/// length n (`τ = Jᵀ F` maps a wrench at the Jacobian's point, in its axes, to joint torques:
/// Choi–Lee eq. 1). `None` where `J Jᵀ` is exactly singular (at a kinematic singularity the
/// torques do not determine the wrench), or on a wrong shape. Allocates nothing.
pub fn least_squares_wrench(jacobian: &DMatrix<f64>, b: &[f64]) -> Option<Vector6<f64>> {
    let n = jacobian.ncols();
    if jacobian.nrows() != 6 || b.len() != n {
        return None;
    }
    let b = DVectorView::from_slice(b, n);
    // `row · b` as `rowᵀ b`: the same sum, without the transposed copy `dot` would need.
    let jb = Vector6::from_fn(|r, _| jacobian.row(r).tr_dot(&b));
    jacobian_gram(jacobian, None).lu().solve(&jb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    /// `least_squares_wrench` recovers the wrench behind `b = Jᵀ F` (6 and 7 columns), and says
    /// `None` for a singular `J Jᵀ` or a wrong length.
    #[test]
    fn the_least_squares_wrench_inverts_the_transposed_jacobian() {
        let f = Vector6::new(3.0, -1.0, 12.0, 0.4, -0.7, 0.05);
        for n in [6usize, 7] {
            let j = DMatrix::from_fn(6, n, |r, c| {
                f64::from(r == c) + 0.2 * ((r + 2 * c) as f64).sin()
            });
            let b = j.transpose() * DVector::from_column_slice(f.as_slice());
            let got = least_squares_wrench(&j, b.as_slice()).unwrap();
            // 1e-12 relative: one 6 × 6 LU solve of a matrix conditioned ~10.
            assert!(
                (got - f).norm() <= 1e-12 * f.norm(),
                "n = {n}: {got} vs {f}"
            );
            assert!(least_squares_wrench(&j, &b.as_slice()[1..]).is_none());
        }
        assert!(least_squares_wrench(&DMatrix::zeros(6, 6), &[1.0; 6]).is_none());
    }

    #[test]
    fn gram_is_bitwise_the_row_dot_products() {
        // The Gram matrix the world crate and `smallest_singular_value` formed as row dot
        // products: the same sums in the same order, so the same bits (n = 6, 7, 9 columns:
        // nalgebra's unrolled dot only differs from sequential sums for 8+ rows, not columns).
        for n in [6usize, 7, 9] {
            let j = DMatrix::from_fn(6, n, |r, c| ((r * 7 + c * 3) as f64 * 0.37).sin() * 1.3);
            let rows = Matrix6::from_fn(|r, c| j.row(r).dot(&j.row(c)));
            let g = jacobian_gram(&j, None);
            assert!(
                g.iter()
                    .zip(rows.iter())
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
            let w = vec![1.0; n];
            assert_eq!(jacobian_gram(&j, Some(&w)), g);
        }
        assert!(jacobian_gram(&DMatrix::zeros(5, 6), None)[(0, 0)].is_nan());
    }
}
