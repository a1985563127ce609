//! Forward kinematics: the world placement of every joint frame and of any named frame.
//!
//! `oMi = oM_parent · placement_i · J_i(q_i)` (Featherstone eq. 4.2, with `J_i` the joint
//! transform of `spatial.rs`), visiting joints in model order (parents first).

use crate::data::{Data, DimensionError, check_dims, check_frame};
use crate::fused::dispatch;
use crate::joint::{chain_placement, joint_local_placement_sc};
use crate::model::{FrameId, Model};
use crate::placement::Placement;
use crate::so3::sin_cos_slice_f;

/// Forward kinematics: fills `data.world_from_joint` (world placement of every joint frame,
/// m and rotation matrices) for the configuration `q`
/// (rad or m, model joint order).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DimensionError> {
    check_dims(model, data, &[("q", q.len())])?;
    placements(model, data, q);
    Ok(())
}

dispatch! {
    /// Every joint's world placement into `data.world_from_joint` (dimensions checked).
    fn placements / placements_avx2_fma(model: &Model, data: &mut Data, q: &[f64]) = placements_body
}

/// `oMi` of every joint (module docs); `F`: the AVX2/FMA build's arithmetic
/// ([`crate::fused`], [`chain_placement`]). The sines and cosines first, in one vectorisable
/// pass off the placement chain, then [`chain_placements`] over every joint.
#[inline(always)]
pub(crate) fn placements_body<const F: bool>(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.joints.len();
    sin_cos_slice_f::<F>(&q[..n], &mut data.sin_cos[..n]);
    chain_placements::<F>(model, &mut data.world_from_joint, &data.sin_cos, q, 0..n);
}

/// `oMi = oM_parent · placement_i · J_i(q_i)` for `joints`, visited parents first (each
/// joint's parent already placed, or earlier in `joints`), from the sines and cosines
/// `sin_cos`. The parent's placement stays in registers when it is the joint placed just
/// before (a serial chain), instead of a store and a reload on the chain.
#[inline(always)]
fn chain_placements<const F: bool>(
    model: &Model,
    world: &mut [Placement],
    sin_cos: &[(f64, f64)],
    q: &[f64],
    joints: impl Iterator<Item = usize>,
) {
    let mut prev = Placement::identity();
    let mut prev_i = usize::MAX;
    for i in joints {
        let j = &model.joints[i];
        let (s, c) = sin_cos[i];
        let x = match j.parent {
            // By value: a reference to `prev` would keep it in memory.
            Some(p) => {
                let parent = if p == prev_i { prev } else { world[p] };
                chain_placement::<F>(j, &parent, q[i], s, c)
            }
            None => joint_local_placement_sc::<F>(j, q[i], s, c),
        };
        world[i] = x;
        prev = x;
        prev_i = i;
    }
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
    support_placements(model, data, q);
}

dispatch! {
    /// The world placements of the joints in `data.support` (filled, leaf first).
    fn support_placements / support_placements_avx2_fma(
        model: &Model,
        data: &mut Data,
        q: &[f64],
    ) = support_placements_body
}

/// [`placements_body`] for the joints of `data.support` only (root first; every supporting
/// joint's parent supports the frame too). The sines and cosines of all joints are computed
/// (one vectorisable pass; as cheap as those of the supporting joints alone).
#[inline(always)]
fn support_placements_body<const F: bool>(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.joints.len();
    sin_cos_slice_f::<F>(&q[..n], &mut data.sin_cos[..n]);
    let joints = data.support.iter().rev().copied();
    chain_placements::<F>(model, &mut data.world_from_joint, &data.sin_cos, q, joints);
}

/// Fill `data.support` with the joints supporting `frame`, leaf first (no kinematics; frame
/// index already checked; `data.support` has capacity n, so this never allocates).
#[inline]
pub(crate) fn support_chain(model: &Model, data: &mut Data, frame: FrameId) {
    data.support.clear();
    data.support.extend(model.support(frame));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fused::testing::{Build, builds_agree};

    /// Every joint's world placement (rotation and translation entries; O(1)), the
    /// AVX2/FMA and portable builds: the same to 1e-14 (`builds_agree`), a chain of up to 9
    /// rotations of a few roundings of ~1e-16 each. Also for the supporting joints alone
    /// (the last joint's link frame), through `frame_jacobian`.
    #[test]
    fn simd_and_portable_builds_agree() {
        let flat = |d: &Data| -> Vec<f64> {
            d.world_from_joint
                .iter()
                .flat_map(|x| x.rotation.iter().chain(x.translation.iter()).copied())
                .collect()
        };
        builds_agree("forward_kinematics", 1e-14, |m, d, s, b| {
            match b {
                Build::Portable => placements_body::<false>(m, d, &s.q),
                // SAFETY: `builds_agree` runs the AVX2/FMA build only where the CPU has
                // AVX2 and FMA.
                #[cfg(target_arch = "x86_64")]
                Build::Fused => unsafe { placements_avx2_fma(m, d, &s.q) },
                _ => forward_kinematics(m, d, &s.q).unwrap(),
            }
            flat(d)
        });
        builds_agree("support_kinematics", 1e-14, |m, d, s, b| {
            let last = &m.joints[m.nv() - 1].child_link;
            let frame = m.frame_id(last).unwrap();
            support_chain(m, d, frame);
            match b {
                Build::Portable => support_placements_body::<false>(m, d, &s.q),
                // SAFETY: `builds_agree` runs the AVX2/FMA build only where the CPU has
                // AVX2 and FMA.
                #[cfg(target_arch = "x86_64")]
                Build::Fused => unsafe { support_placements_avx2_fma(m, d, &s.q) },
                _ => {
                    crate::frame_jacobian(
                        m,
                        d,
                        &s.q,
                        frame,
                        None,
                        crate::ReferenceFrame::LocalWorldAligned,
                    )
                    .unwrap();
                }
            }
            flat(d)
        });
    }
}
