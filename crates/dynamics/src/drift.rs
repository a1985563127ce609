//! The drift `J̇(q, q̇) q̇` of a frame: its classical acceleration when `q̈ = 0` (no gravity),
//! world-aligned, linear part first — Pinocchio's `getFrameClassicalAcceleration(...,
//! LOCAL_WORLD_ALIGNED)` after `forwardKinematics(q, v, 0)`.
//!
//! Velocity/acceleration recursion (Featherstone eq. 5.7 with `q̈ = 0`) over the joints
//! supporting the frame, in joint frames: `v_i = X_i⁻¹ v_λ + S_i q̇_i`,
//! `a_i = X_i⁻¹ a_λ + v_i × S_i q̇_i`. At the frame (`X_f` its placement in its joint frame):
//! `v_f = X_f⁻¹ v_i`, `a_f = X_f⁻¹ a_i`, and the classical acceleration of the frame origin is
//! `[a_f,lin + ω_f × v_f,lin; a_f,ang]` (the spatial acceleration is not the acceleration of a
//! point: Featherstone §2.11), rotated into world axes.

use crate::data::{Data, DimensionError, check_dims, check_frame};
use crate::joint::{joint_local_placement, joint_motion};
use crate::kinematics::support_kinematics;
use crate::model::{FrameId, Model};
use crate::motion::Motion;
use nalgebra::Vector6;

/// `J̇ q̇` (m/s², rad/s²) of frame `frame`: classical acceleration of its origin at `(q, q̇)` with
/// `q̈ = 0`, world axes, `[linear; angular]`. Also updates the supporting joints' placements,
/// velocities and accelerations in `data`. Frames welded to the world give zero.
pub fn frame_jdot_qd(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame: FrameId,
) -> Result<Vector6<f64>, DimensionError> {
    check_dims(model, data, &[("q", q.len()), ("qd", qd.len())])?;
    check_frame(model, frame)?;
    support_kinematics(model, data, q, frame);
    for s in (0..data.support.len()).rev() {
        let i = data.support[s];
        let j = &model.joints[i];
        let li = joint_local_placement(j, q[i]);
        data.parent_from_joint[i] = li;
        let vj = joint_motion(j, qd[i]);
        let (v, a) = match j.parent {
            Some(p) => {
                let v = li.act_inv_motion(&data.velocity_in_joint[p]) + vj;
                (
                    v,
                    li.act_inv_motion(&data.acceleration_in_joint[p]) + v.cross(&vj),
                )
            }
            None => (vj, Motion::zero()),
        };
        data.velocity_in_joint[i] = v;
        data.acceleration_in_joint[i] = a;
    }
    let fr = &model.frames[frame];
    let Some(i) = fr.parent_joint else {
        return Ok(Vector6::zeros());
    };
    let vf = fr.placement.act_inv_motion(&data.velocity_in_joint[i]);
    let af = fr.placement.act_inv_motion(&data.acceleration_in_joint[i]);
    let lin = af.linear + vf.angular.cross(&vf.linear);
    let r = data.world_from_joint[i].rotation * fr.placement.rotation;
    let lw = r * lin;
    let aw = r * af.angular;
    Ok(Vector6::new(lw.x, lw.y, lw.z, aw.x, aw.y, aw.z))
}
