//! Forward kinematics: the world placement of every joint frame and of any named frame.
//!
//! `oMi = oM_parent · placement_i · J_i(q_i)` (Featherstone eq. 4.2, with `J_i` the joint
//! transform of `spatial.rs`), visiting joints in model order (parents first).

use crate::data::{Data, DimensionError, check_dims, check_frame};
use crate::joint::{joint_local_placement, joint_world_placement};
use crate::model::{FrameId, Model};
use crate::placement::Placement;

/// Forward kinematics: fills `data.world_from_joint` (world placement of every joint frame,
/// m and rotation matrices) for the configuration `q`
/// (rad or m, model joint order).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DimensionError> {
    check_dims(model, data, &[("q", q.len())])?;
    for (i, j) in model.joints.iter().enumerate() {
        data.world_from_joint[i] = match j.parent {
            Some(p) => joint_world_placement(j, &data.world_from_joint[p], q[i]),
            None => joint_local_placement(j, q[i]),
        };
    }
    Ok(())
}

/// World placement of frame `frame` from the joint placements of the last forward kinematics
/// (`oMf = oMi · iMf`; frames welded to the world return their fixed placement).
pub fn frame_placement(
    model: &Model,
    data: &Data,
    frame: FrameId,
) -> Result<Placement, DimensionError> {
    check_dims(model, data, &[])?;
    check_frame(model, frame)?;
    Ok(frame_world_placement(model, data, frame))
}

/// `oMf` from `data.world_from_joint` (frame index already checked).
#[inline]
pub(crate) fn frame_world_placement(model: &Model, data: &Data, frame: FrameId) -> Placement {
    let f = &model.frames[frame];
    match f.parent_joint {
        Some(i) => data.world_from_joint[i].compose(&f.placement),
        None => f.placement,
    }
}

/// Fill `data.support` with the joints supporting `frame` (leaf first) and compute their world
/// placements only (the other joints' placements are left untouched).
/// Preconditions (checked by callers): dimensions and frame index valid.
pub(crate) fn support_kinematics(model: &Model, data: &mut Data, q: &[f64], frame: FrameId) {
    support_chain(model, data, frame);
    for s in (0..data.support.len()).rev() {
        let i = data.support[s];
        let j = &model.joints[i];
        data.world_from_joint[i] = match j.parent {
            Some(p) => joint_world_placement(j, &data.world_from_joint[p], q[i]),
            None => joint_local_placement(j, q[i]),
        };
    }
}

/// Fill `data.support` with the joints supporting `frame`, leaf first (no kinematics; frame
/// index already checked; `data.support` has capacity n, so this never allocates).
#[inline]
pub(crate) fn support_chain(model: &Model, data: &mut Data, frame: FrameId) {
    data.support.clear();
    data.support.extend(model.support(frame));
}
