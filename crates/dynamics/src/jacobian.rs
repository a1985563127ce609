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
use crate::model::Model;
use nalgebra::{DMatrix, Vector3};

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
    frame: usize,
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
    frame: usize,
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
    frame: usize,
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
